//! The file's shape as serde sees it, every value with its span.

use super::{InitialCondition, Problem, Scenario, TimeGrid, check_semantics};
use crate::model::{Derivative, Derivatives, Dof, LinearModel, Output, Rational, VelocityLaw};
use serde::Deserialize;
use std::ops::Range;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: Spanned<String>,
    dof: Spanned<i64>,
    output: Spanned<String>,
    g: Option<Spanned<f64>>,
    time: Spanned<RawTime>,
    velocity: Spanned<RawVelocity>,
    derivatives: Spanned<RawDerivatives>,
    initial: Spanned<RawInitial>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTime {
    start: Spanned<f64>,
    end: Spanned<f64>,
    samples: Spanned<i64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVelocity {
    law: Spanned<String>,
    v0: Option<Spanned<f64>>,
    v1: Option<Spanned<f64>>,
    t_half: Option<Spanned<f64>>,
    accel: Option<Spanned<f64>>,
    t_scale: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRational {
    num: Spanned<Vec<Spanned<f64>>>,
    den: Option<Spanned<Vec<Spanned<f64>>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)] // the keys are the paper's symbols
struct RawDerivatives {
    X_u: Option<Spanned<RawRational>>,
    X_w: Option<Spanned<RawRational>>,
    Z_u: Option<Spanned<RawRational>>,
    Z_w: Option<Spanned<RawRational>>,
    M_u: Option<Spanned<RawRational>>,
    M_w: Option<Spanned<RawRational>>,
    M_q: Option<Spanned<RawRational>>,
    M_wdot: Option<Spanned<RawRational>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInitial {
    output: Option<Spanned<Vec<Spanned<f64>>>>,
    state: Option<Spanned<RawState>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawState {
    // optional here so that one message can name every missing component (serde
    // names only the first)
    u: Option<Spanned<f64>>,
    w: Option<Spanned<f64>>,
    theta: Option<Spanned<f64>>,
    q: Option<Spanned<f64>>,
}

/// "`a`", "`a` and `b`", "`a`, `b` and `c`".
fn and_list(items: &[&str]) -> String {
    let quoted: Vec<String> = items.iter().map(|i| format!("`{i}`")).collect();
    match quoted.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
        None => String::new(),
    }
}

fn at(key: impl Into<String>, span: Range<usize>, message: impl Into<String>) -> Problem {
    Problem {
        key: key.into(),
        span: Some(span),
        message: message.into(),
    }
}

/// A finite number, or a problem at its span.
fn num(key: &str, v: &Spanned<f64>) -> Result<f64, Problem> {
    let x = *v.get_ref();
    if x.is_finite() {
        Ok(x)
    } else {
        Err(at(
            key,
            v.span(),
            format!("must be a finite number (got {x})"),
        ))
    }
}

fn nums(key: &str, v: &Spanned<Vec<Spanned<f64>>>) -> Result<Vec<f64>, Problem> {
    v.get_ref()
        .iter()
        .enumerate()
        .map(|(i, x)| num(&format!("{key}[{i}]"), x))
        .collect()
}

/// The dotted key at a byte offset, from the text: the last `[table]` header above
/// it, and — when the offset lies inside an inline table's value — that line's key.
/// (serde's errors give a span but not the path.)
fn key_at(text: &str, offset: usize) -> String {
    let offset = offset.min(text.len());
    let line_start = text[..offset].rfind('\n').map(|i| i + 1).unwrap_or(0);
    let line_end = text[offset..]
        .find('\n')
        .map(|i| offset + i)
        .unwrap_or(text.len());
    let line = &text[line_start..line_end];
    let mut path = Vec::new();
    if line.trim_start().starts_with('[') {
        // a table's own span (e.g. a missing field): the header on this line
        return line
            .trim()
            .trim_matches(|c| c == '[' || c == ']')
            .trim()
            .to_string();
    }
    if let Some(h) = text[..line_start]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('[') && !l.starts_with("[["))
    {
        path.push(h.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    }
    if let Some(eq) = line.find('=') {
        let key = line[..eq].trim();
        if offset >= line_start + eq && !key.is_empty() && !key.starts_with('#') {
            path.push(key.to_string());
            // (empty where the offset is on the `=` itself)
            path.extend(inner_path(
                line.get(eq + 1..offset - line_start).unwrap_or(""),
            ));
        }
    }
    path.join(".")
}

/// The keys and array indices that lead from a value's start to its end (`text`, a
/// line's value up to the offset): `{ num = [-0.1, "a"` gives `num[1]`, so that a
/// bad element inside an inline table is named, not only the line's key (which
/// had named `derivatives.X_u` for a string among its `num`).
fn inner_path(text: &str) -> Vec<String> {
    // one frame per open `{` or `[`: the key last set in a table, the index in an array
    enum Frame {
        Table(Option<String>),
        Array(usize),
    }
    let mut stack: Vec<Frame> = Vec::new();
    let (mut word, mut in_string) = (String::new(), false);
    for c in text.chars() {
        if in_string {
            in_string = c != '"';
            continue;
        }
        match c {
            '"' => in_string = true,
            '{' => stack.push(Frame::Table(None)),
            '[' => stack.push(Frame::Array(0)),
            '}' | ']' => _ = stack.pop(),
            ',' => match stack.last_mut() {
                Some(Frame::Array(i)) => *i += 1,
                // the next key begins
                Some(Frame::Table(key)) => *key = None,
                None => {}
            },
            '=' => {
                if let Some(Frame::Table(key)) = stack.last_mut() {
                    *key = Some(word.trim().to_string());
                }
            }
            _ => {}
        }
        if c.is_alphanumeric() || c == '_' {
            word.push(c);
        } else if c != ' ' {
            word.clear();
        }
    }
    let mut path: Vec<String> = Vec::new();
    for frame in stack {
        match frame {
            Frame::Table(Some(key)) => path.push(key),
            Frame::Table(None) => {}
            Frame::Array(i) => match path.last_mut() {
                Some(last) => last.push_str(&format!("[{i}]")),
                None => path.push(format!("[{i}]")),
            },
        }
    }
    path
}

/// serde's "expected …" in the words of the file format rather than of Rust's types
/// ("expected struct RawRational" had reached the user).
fn plain_types(message: &str) -> String {
    const WORDS: [(&str, &str); 9] = [
        (
            "expected struct RawRational",
            "expected a table { num = [...], den = [...] }",
        ),
        (
            "expected struct RawState",
            "expected a table { u, w, theta, q }",
        ),
        ("expected struct ", "expected a table"),
        ("expected i64", "expected an integer"),
        ("expected u64", "expected an integer"),
        ("expected usize", "expected an integer"),
        ("expected f64", "expected a number"),
        ("expected a sequence", "expected an array [...]"),
        ("invalid type: map", "invalid type: table"),
    ];
    let mut out = message.to_string();
    for (rust, plain) in WORDS {
        if let Some(at) = out.find(rust) {
            // a struct's name runs to the end of its word
            let end = if rust == "expected struct " {
                out[at + rust.len()..]
                    .find(|c: char| !c.is_alphanumeric() && c != '_')
                    .map_or(out.len(), |e| at + rust.len() + e)
            } else {
                at + rust.len()
            };
            out.replace_range(at..end, plain);
        }
    }
    out
}

/// serde's message names the field (`missing field `end``, `unknown field `foo``);
/// the span places it.
fn serde_problem(e: toml::de::Error, text: &str) -> Problem {
    let span = e.span();
    let mut key = span
        .as_ref()
        .map(|s| key_at(text, s.start))
        .unwrap_or_default();
    let msg = plain_types(e.message().trim());
    // "unknown field `X`" / "missing field `X`": append the field to the table's path.
    for pat in ["unknown field `", "missing field `"] {
        if let Some(rest) = msg.strip_prefix(pat)
            && let Some(end) = rest.find('`')
        {
            let field = &rest[..end];
            if !key.ends_with(field) {
                key = if key.is_empty() {
                    field.to_string()
                } else {
                    format!("{key}.{field}")
                };
            }
        }
    }
    Problem {
        key,
        span,
        message: msg,
    }
}

pub(super) fn parse(text: &str) -> Result<Scenario, Problem> {
    let raw: RawScenario = toml::from_str(text).map_err(|e| serde_problem(e, text))?;

    let dof = match *raw.dof.get_ref() {
        2 => Dof::Two,
        3 => Dof::Three,
        other => {
            return Err(at(
                "dof",
                raw.dof.span(),
                format!("must be 2 or 3 (got {other})"),
            ));
        }
    };
    let output = match raw.output.get_ref().as_str() {
        "u" => Output::U,
        "w" => Output::W,
        "theta" => Output::Theta,
        other => {
            return Err(at(
                "output",
                raw.output.span(),
                format!("must be \"u\", \"w\" or \"theta\" (got \"{other}\")"),
            ));
        }
    };
    let g = match &raw.g {
        Some(g) => {
            let x = num("g", g)?;
            if x <= 0.0 {
                return Err(at("g", g.span(), format!("must be > 0 (got {x})")));
            }
            x
        }
        None => 32.2,
    };

    let rt = raw.time.get_ref();
    let start = num("time.start", &rt.start)?;
    let end = num("time.end", &rt.end)?;
    if end <= start {
        return Err(at(
            "time.end",
            rt.end.span(),
            format!("must be greater than time.start ({end} ≤ {start})"),
        ));
    }
    let samples = *rt.samples.get_ref();
    if samples < 2 || samples > TimeGrid::MAX_SAMPLES as i64 {
        return Err(at(
            "time.samples",
            rt.samples.span(),
            format!("must be in 2 ..= {} (got {samples})", TimeGrid::MAX_SAMPLES),
        ));
    }
    let time = TimeGrid {
        start,
        end,
        samples: samples as usize,
    };

    let law = parse_law(&raw.velocity)?;

    let rd = raw.derivatives.get_ref();
    let entries: [(Derivative, &Option<Spanned<RawRational>>); 8] = [
        (Derivative::Xu, &rd.X_u),
        (Derivative::Xw, &rd.X_w),
        (Derivative::Zu, &rd.Z_u),
        (Derivative::Zw, &rd.Z_w),
        (Derivative::Mu, &rd.M_u),
        (Derivative::Mw, &rd.M_w),
        (Derivative::Mq, &rd.M_q),
        (Derivative::Mwdot, &rd.M_wdot),
    ];
    let mut derivatives = Derivatives::default();
    let mut spans = Vec::new();
    for (d, entry) in entries {
        if let Some(r) = entry {
            let key = format!("derivatives.{}", d.key());
            let rr = r.get_ref();
            let n = nums(&format!("{key}.num"), &rr.num)?;
            if n.is_empty() {
                return Err(at(
                    format!("{key}.num"),
                    rr.num.span(),
                    "needs at least one coefficient",
                ));
            }
            let den = match &rr.den {
                Some(dn) => {
                    let v = nums(&format!("{key}.den"), dn)?;
                    if v.is_empty() || v.iter().all(|&c| c == 0.0) {
                        return Err(at(
                            format!("{key}.den"),
                            dn.span(),
                            "needs at least one non-zero coefficient",
                        ));
                    }
                    v
                }
                None => vec![1.0],
            };
            spans.push((d, r.span()));
            derivatives.set(d, Rational { num: n, den });
        }
    }

    let ri = raw.initial.get_ref();
    let initial = match (&ri.output, &ri.state) {
        (Some(_), Some(_)) | (None, None) => {
            return Err(at(
                "initial",
                raw.initial.span(),
                "give exactly one of `output = [y, y', …]` and `state = { u, w, theta, q }`",
            ));
        }
        (Some(y), None) => InitialCondition::Output(nums("initial.output", y)?),
        (None, Some(state)) => {
            let s = state.get_ref();
            let parts = [("u", &s.u), ("w", &s.w), ("theta", &s.theta), ("q", &s.q)];
            let missing: Vec<&str> = parts
                .iter()
                .filter(|(_, v)| v.is_none())
                .map(|(k, _)| *k)
                .collect();
            if !missing.is_empty() {
                return Err(at(
                    "initial.state",
                    state.span(),
                    format!(
                        "missing {}: the state needs all of u, w, theta and q",
                        and_list(&missing)
                    ),
                ));
            }
            let mut x = [0.0; 4];
            for (slot, (k, v)) in x.iter_mut().zip(parts) {
                if let Some(v) = v {
                    *slot = num(&format!("initial.state.{k}"), v)?;
                }
            }
            InitialCondition::State(x)
        }
    };

    let scenario = Scenario {
        name: raw.name.get_ref().clone(),
        model: LinearModel {
            dof,
            g,
            law,
            derivatives,
        },
        output,
        time,
        initial,
    };
    // The shared checks; place their finding at the matching key's span.
    check_semantics(&scenario).map_err(|mut p| {
        if p.span.is_none() {
            p.span = span_of(&raw, &p.key, &spans);
        }
        p
    })?;
    Ok(scenario)
}

/// The span of a key that a check after parsing names (the analysis's `time.start`,
/// `initial.output`), for its line; `None` where the text does not parse.
pub(super) fn key_span(text: &str, key: &str) -> Option<Range<usize>> {
    let raw: RawScenario = toml::from_str(text).ok()?;
    match key {
        "time.start" => Some(raw.time.get_ref().start.span()),
        "initial.output" => raw
            .initial
            .get_ref()
            .output
            .as_ref()
            .map(|o| o.span())
            .or(Some(raw.initial.span())),
        _ => span_of(&raw, key, &[]),
    }
}

fn span_of(
    raw: &RawScenario,
    key: &str,
    spans: &[(Derivative, Range<usize>)],
) -> Option<Range<usize>> {
    if let Some(rest) = key.strip_prefix("derivatives.") {
        let name = rest.split('.').next()?;
        let d = Derivative::from_key(name)?;
        return spans.iter().find(|(x, _)| *x == d).map(|(_, s)| s.clone());
    }
    if key.starts_with("velocity") {
        let v = raw.velocity.get_ref();
        let field = match key {
            "velocity.t_half" => v.t_half.as_ref().map(|s| s.span()),
            "velocity.t_scale" => v.t_scale.as_ref().map(|s| s.span()),
            _ => None,
        };
        return field.or(Some(raw.velocity.span()));
    }
    if key.starts_with("initial") {
        return Some(raw.initial.span());
    }
    if key.starts_with("time") {
        return Some(raw.time.span());
    }
    None
}

fn parse_law(v: &Spanned<RawVelocity>) -> Result<VelocityLaw, Problem> {
    let rv = v.get_ref();
    let given: [(&str, &Option<Spanned<f64>>); 5] = [
        ("v0", &rv.v0),
        ("v1", &rv.v1),
        ("t_half", &rv.t_half),
        ("accel", &rv.accel),
        ("t_scale", &rv.t_scale),
    ];
    type Build = fn(&[f64]) -> VelocityLaw;
    let (law_keys, build): (&[&str], Build) = match rv.law.get_ref().as_str() {
        "hyperbolic" => (&["v0", "v1", "t_half"], |x| VelocityLaw::Hyperbolic {
            v0: x[0],
            v1: x[1],
            t_half: x[2],
        }),
        "linear" => (&["v0", "accel"], |x| VelocityLaw::Linear {
            v0: x[0],
            accel: x[1],
        }),
        "tanh" => (&["v0", "v1", "t_scale"], |x| VelocityLaw::Tanh {
            v0: x[0],
            v1: x[1],
            t_scale: x[2],
        }),
        other => {
            return Err(at(
                "velocity.law",
                rv.law.span(),
                format!("must be \"hyperbolic\", \"linear\" or \"tanh\" (got \"{other}\")"),
            ));
        }
    };
    let law_name = rv.law.get_ref();
    for (k, val) in given {
        if let Some(x) = val
            && !law_keys.contains(&k)
        {
            return Err(at(
                format!("velocity.{k}"),
                x.span(),
                format!(
                    "is not a parameter of the {law_name} law (it takes {})",
                    law_keys.join(", ")
                ),
            ));
        }
    }
    let mut values = Vec::new();
    for k in law_keys {
        let (_, val) = given.iter().find(|(name, _)| name == k).expect("known key");
        match val {
            Some(x) => values.push(num(&format!("velocity.{k}"), x)?),
            None => {
                return Err(at(
                    format!("velocity.{k}"),
                    v.span(),
                    format!("missing: the {law_name} law needs {}", law_keys.join(", ")),
                ));
            }
        }
    }
    Ok(build(&values))
}

fn fmt_f64(x: f64) -> String {
    // Debug formatting round-trips and always shows a decimal point or exponent.
    format!("{x:?}")
}

fn fmt_list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|&x| fmt_f64(x)).collect();
    format!("[{}]", items.join(", "))
}

pub(super) fn to_toml(s: &Scenario) -> String {
    let mut out = String::new();
    let name = toml::Value::String(s.name.clone()).to_string();
    out.push_str(&format!("name = {name}\n"));
    out.push_str(&format!("dof = {}\n", s.model.dof.number()));
    out.push_str(&format!("output = \"{}\"\n", s.output.name()));
    out.push_str(&format!("g = {}\n\n", fmt_f64(s.model.g)));
    out.push_str("[time]\n");
    out.push_str(&format!("start = {}\n", fmt_f64(s.time.start)));
    out.push_str(&format!("end = {}\n", fmt_f64(s.time.end)));
    out.push_str(&format!("samples = {}\n\n", s.time.samples));
    out.push_str("[velocity]\n");
    out.push_str(&format!("law = \"{}\"\n", s.model.law.name()));
    match s.model.law {
        VelocityLaw::Hyperbolic { v0, v1, t_half } => out.push_str(&format!(
            "v0 = {}\nv1 = {}\nt_half = {}\n",
            fmt_f64(v0),
            fmt_f64(v1),
            fmt_f64(t_half)
        )),
        VelocityLaw::Linear { v0, accel } => out.push_str(&format!(
            "v0 = {}\naccel = {}\n",
            fmt_f64(v0),
            fmt_f64(accel)
        )),
        VelocityLaw::Tanh { v0, v1, t_scale } => out.push_str(&format!(
            "v0 = {}\nv1 = {}\nt_scale = {}\n",
            fmt_f64(v0),
            fmt_f64(v1),
            fmt_f64(t_scale)
        )),
    }
    out.push_str("\n[derivatives]\n");
    for d in Derivative::ALL {
        let r = s.model.derivatives.get(d);
        if r.is_zero() {
            continue;
        }
        if r.den.len() == 1 && r.den[0] == 1.0 {
            out.push_str(&format!("{} = {{ num = {} }}\n", d.key(), fmt_list(&r.num)));
        } else {
            out.push_str(&format!(
                "{} = {{ num = {}, den = {} }}\n",
                d.key(),
                fmt_list(&r.num),
                fmt_list(&r.den)
            ));
        }
    }
    out.push_str("\n[initial]\n");
    match &s.initial {
        InitialCondition::Output(y) => out.push_str(&format!("output = {}\n", fmt_list(y))),
        InitialCondition::State(x) => out.push_str(&format!(
            "state = {{ u = {}, w = {}, theta = {}, q = {} }}\n",
            fmt_f64(x[0]),
            fmt_f64(x[1]),
            fmt_f64(x[2]),
            fmt_f64(x[3])
        )),
    }
    out
}

//! Scenario files (`../shared/spec/scenario.md`): parsing with positions, and checks.
//!
//! The file is read with serde + toml into a raw form whose fields keep their spans
//! (`toml::Spanned`), so every check — serde's own (unknown key, wrong type, missing
//! key) and ours (non-finite numbers, ranges, laws, vanishing denominators) — reports
//! the file, the dotted key and the line. Internally tagged and flattened serde enums
//! would lose spans, so the velocity law is a plain struct checked by hand.

mod raw;

use crate::model::{Derivative, Derivatives, Dof, LinearModel, Output, Rational, VelocityLaw};
use std::fmt;
use std::path::Path;

/// Uniform time grid, both ends included.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeGrid {
    pub start: f64,
    pub end: f64,
    pub samples: usize,
}

impl TimeGrid {
    pub const MAX_SAMPLES: usize = 1_000_000;

    pub fn step(&self) -> f64 {
        (self.end - self.start) / (self.samples - 1) as f64
    }

    /// t_j, computed so that the last point is exactly `end`.
    pub fn t(&self, j: usize) -> f64 {
        if j + 1 == self.samples {
            self.end
        } else {
            self.start + (self.end - self.start) * (j as f64) / ((self.samples - 1) as f64)
        }
    }

    pub fn times(&self) -> Vec<f64> {
        (0..self.samples).map(|j| self.t(j)).collect()
    }

    /// The spacing of f64 numbers at the window's farthest time, over the step.
    pub fn resolution(&self) -> f64 {
        let far = self.start.abs().max(self.end.abs());
        let next = f64::from_bits(far.to_bits() + 1);
        (next - far) / self.step().abs()
    }

    /// A warning where [`Self::resolution`] exceeds [`TIME_RESOLUTION`].
    pub fn resolution_warning(&self) -> Option<String> {
        let r = self.resolution();
        (self.samples > 1 && r > TIME_RESOLUTION).then(|| {
            format!(
                "time.start = {} s, time.end = {} s: this far from t = 0 consecutive \
                 floating-point times are {:.1e} s apart, {r:.1e} of the grid step: the \
                 grid, the clocks and the exact response lose about that relative \
                 precision (on a paper case the clocks were 2e-8 of their size off at \
                 1e7 s, 4e-8 at 1e8 s; the exact integral stops near 1e12 s); the \
                 velocity laws are meant for a window near t = 0",
                self.start,
                self.end,
                r * self.step().abs(),
            )
        })
    }
}

/// The largest spacing of floating-point times, as a fraction of the grid step, at
/// which a window is taken without a warning. Measured on the 2-DOF u case at
/// constant V (so that shifting the window changes nothing but the arithmetic):
/// against the same window at t = 0 the clocks were off by 2e-11 of their size at
/// 1e4 s (spacing 6e-11 of the step), 9e-10 at 1e6 s (4e-9), 2.2e-8 at 1e7 s (6e-8:
/// above their 1e-8 tolerance) and 4e-8 at 1e8 s (5e-7), the exact response by 5e-9
/// and 3e-8 of its maximum at 1e7 and 1e8 s.
pub const TIME_RESOLUTION: f64 = 1e-8;

/// How the initial condition is given.
#[derive(Clone, Debug, PartialEq)]
pub enum InitialCondition {
    /// y, y', …, y^(n−1) of the output at `time.start`.
    Output(Vec<f64>),
    /// The physical state (u, w, θ, q) at `time.start`.
    State([f64; 4]),
}

/// One transition to analyse.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    pub name: String,
    pub model: LinearModel,
    pub output: Output,
    pub time: TimeGrid,
    pub initial: InitialCondition,
}

/// A bad scenario: what, where (key and line), in which file.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub struct ScenarioError {
    pub file: String,
    /// Dotted key, e.g. `velocity.t_half`; empty for the file as a whole.
    pub key: String,
    /// 1-based line and column, when the error comes from a file.
    pub line: Option<usize>,
    pub column: Option<usize>,
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(c) = self.column {
                write!(f, ":{c}")?;
            }
        }
        if self.key.is_empty() {
            write!(f, ": {}", self.message)
        } else {
            write!(f, ": key `{}`: {}", self.key, self.message)
        }
    }
}

/// A check failure before it is placed in a file: key and message (and span, if any).
#[derive(Clone, Debug)]
pub(crate) struct Problem {
    pub key: String,
    pub span: Option<std::ops::Range<usize>>,
    pub message: String,
}

impl Problem {
    pub(crate) fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            span: None,
            message: message.into(),
        }
    }
}

/// The largest scenario file read (bytes): a scenario is a few kB, a 1000-term
/// polynomial some 20 kB.
pub const MAX_FILE_BYTES: u64 = 4 << 20;

impl Scenario {
    /// Reads and checks a scenario file (at most [`MAX_FILE_BYTES`]: `/dev/zero` given
    /// as a scenario had been read until memory ran out).
    pub fn from_file(path: &Path) -> Result<Self, ScenarioError> {
        use std::io::Read;
        let label = path.display().to_string();
        let failure = |line: Option<usize>, column: Option<usize>, message: String| ScenarioError {
            file: label.clone(),
            key: String::new(),
            line,
            column,
            message,
        };
        let mut text = Vec::new();
        std::fs::File::open(path)
            .and_then(|f| f.take(MAX_FILE_BYTES + 1).read_to_end(&mut text))
            .map_err(|e| failure(None, None, format!("cannot read the file: {e}")))?;
        if text.len() as u64 > MAX_FILE_BYTES {
            return Err(failure(
                None,
                None,
                format!(
                    "larger than {} MiB: not a scenario file (they are a few kB)",
                    MAX_FILE_BYTES >> 20
                ),
            ));
        }
        let text = String::from_utf8(text).map_err(|e| {
            // where the first bad byte is, as line and column
            let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
            let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
            let column =
                good.len() - good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1) + 1;
            failure(
                Some(line),
                Some(column),
                "not UTF-8 text: invalid bytes here".to_string(),
            )
        })?;
        Self::from_toml_str(&text, &label)
    }

    /// Parses and checks scenario text; `file` names it in messages.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, ScenarioError> {
        raw::parse(text).map_err(|p| locate(p, text, file))
    }

    /// An error found after parsing (by the analysis) about `key` of the scenario
    /// file `text`, placed at the key's line.
    pub fn error_at_key(text: &str, file: &str, key: &str, message: String) -> ScenarioError {
        let p = Problem {
            key: key.into(),
            span: raw::key_span(text, key),
            message,
        };
        locate(p, text, file)
    }

    /// Re-checks a scenario built or edited in memory (the explorer's sliders):
    /// the same rules as for a file, without line numbers.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        check_semantics(self).map_err(|p| ScenarioError {
            file: "(edited scenario)".into(),
            key: p.key,
            line: None,
            column: None,
            message: p.message,
        })
    }

    pub fn order(&self) -> usize {
        self.model.order(self.output)
    }

    /// Notes on settings that have no effect (2-DOF derivatives that Eq. 4.15 drops),
    /// on a window so far from t = 0 that its times lose precision, and on a schedule
    /// that flies backwards.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        w.extend(self.time.resolution_warning());
        w.extend(self.reverse_flight_warning());
        if self.model.dof == Dof::Two {
            for d in Derivative::ALL {
                if !d.used_in_two_dof() && !self.model.derivatives.get(d).is_zero() {
                    w.push(format!(
                        "derivatives.{} is set but plays no part with dof = 2 (Eq. 4.15)",
                        d.key()
                    ));
                }
            }
        }
        w
    }

    /// V(t) < 0 somewhere on the window: the derivatives are still the rational
    /// functions' values there, but a transition schedule that flies backwards is
    /// most likely a sign slip (a linear law's accel, a tanh law's v1), and fits like
    /// Table 1's are made for 0 ≤ V. Every law is monotone on the window (the
    /// hyperbolic law's pole is refused in it), so V is least at one of its ends.
    fn reverse_flight_warning(&self) -> Option<String> {
        let law = &self.model.law;
        let (t0, t1) = (self.time.start, self.time.end);
        let (v0, v1) = (law.eval_f64(t0), law.eval_f64(t1));
        if !(v0 < 0.0 || v1 < 0.0) {
            return None;
        }
        let (t_min, v_min) = if v0 <= v1 { (t0, v0) } else { (t1, v1) };
        let from = law
            .times_of(num_complex::Complex64::new(0.0, 0.0), 0.0, 0.0)
            .into_iter()
            .map(|t| t.re)
            .find(|t| (t0..=t1).contains(t));
        let span = match from {
            Some(tz) if v0 < 0.0 => format!("from t = {t0} s to t = {tz:.3} s"),
            Some(tz) => format!("from t = {tz:.3} s to t = {t1} s"),
            None => "on the whole window".to_string(),
        };
        Some(format!(
            "velocity: V(t) is negative {span} (V = {v_min:.4} ft/s at t = {t_min} s): \
             the aircraft flies backwards there; the derivatives are evaluated as their \
             formulas give, but check the schedule's signs"
        ))
    }

    /// The scenario as TOML text in the file format (for the explorer's save).
    pub fn to_toml(&self) -> String {
        raw::to_toml(self)
    }
}

/// Line and column (1-based) of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text.as_bytes()[..offset];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let col = before.iter().rev().take_while(|&&b| b != b'\n').count() + 1;
    (line, col)
}

fn locate(p: Problem, text: &str, file: &str) -> ScenarioError {
    let (line, column) = match &p.span {
        Some(s) => {
            let (l, c) = line_col(text, s.start);
            (Some(l), Some(c))
        }
        None => (None, None),
    };
    let (mut key, mut message) = (p.key, p.message);
    // toml names neither the duplicate nor its full path: the key is the token at the
    // span, under the table the error names
    if message.starts_with("duplicate key")
        && let Some(token) = p.span.as_ref().and_then(|s| key_at(text, s.start))
    {
        key = if key.is_empty() || key == token {
            token
        } else {
            format!("{key}.{token}")
        };
        message = "given twice (a key may appear once)".into();
    }
    ScenarioError {
        file: file.to_string(),
        key,
        line,
        column,
        message,
    }
}

/// The TOML key that starts at byte `at` of `text`: a bare key, or a quoted one
/// without its quotes.
fn key_at(text: &str, at: usize) -> Option<String> {
    let rest = text.get(at..)?;
    let rest = rest.trim_start_matches('[').trim_start();
    let token = if let Some(q) = rest.strip_prefix('"') {
        q.split('"').next()?
    } else {
        let end = rest
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.'))
            .unwrap_or(rest.len());
        &rest[..end]
    };
    (!token.is_empty()).then(|| token.to_string())
}

fn finite(key: &str, x: f64) -> Result<f64, Problem> {
    finite_at(|| key.to_owned(), x)
}

/// [`finite`] with the key built only for the message: the checks run on every
/// recompute (edits from the explorer included), and formatting the keys of every
/// coefficient was 1 % of the 3-DOF recompute.
fn finite_at(key: impl FnOnce() -> String, x: f64) -> Result<f64, Problem> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(Problem::new(
            key(),
            format!("must be a finite number (got {x})"),
        ))
    }
}

/// The checks that do not depend on the file's syntax, shared by files and edits.
pub(crate) fn check_semantics(s: &Scenario) -> Result<(), Problem> {
    finite("g", s.model.g)?;
    if s.model.g <= 0.0 {
        return Err(Problem::new(
            "g",
            format!("must be > 0 (got {})", s.model.g),
        ));
    }
    let t = s.time;
    finite("time.start", t.start)?;
    finite("time.end", t.end)?;
    if t.end <= t.start {
        return Err(Problem::new(
            "time.end",
            format!("must be greater than time.start ({} ≤ {})", t.end, t.start),
        ));
    }
    // the grid t_j = start + (end − start) j/(samples − 1) must not overflow
    if !((t.end - t.start) * (t.samples.max(2) - 1) as f64).is_finite() {
        return Err(Problem::new(
            "time.end",
            format!(
                "the window from {:.3e} s to {:.3e} s is too long to be sampled in floating \
                 point",
                t.start, t.end
            ),
        ));
    }
    if !(2..=TimeGrid::MAX_SAMPLES).contains(&t.samples) {
        return Err(Problem::new(
            "time.samples",
            format!(
                "must be in 2 ..= {} (got {})",
                TimeGrid::MAX_SAMPLES,
                t.samples
            ),
        ));
    }
    check_law(&s.model.law, t)?;
    for d in Derivative::ALL {
        check_rational(d, s.model.derivatives.get(d), &s.model.law, t)?;
    }
    match &s.initial {
        InitialCondition::Output(y) => {
            let n = s.order();
            if y.len() != n {
                return Err(Problem::new(
                    "initial.output",
                    format!(
                        "needs {n} values (y … y^({})) for the order-{n} {} equation, got {}",
                        n - 1,
                        s.output.name(),
                        y.len()
                    ),
                ));
            }
            for (i, &v) in y.iter().enumerate() {
                finite_at(|| format!("initial.output[{i}]"), v)?;
            }
        }
        InitialCondition::State(x) => {
            for (i, &v) in x.iter().enumerate() {
                finite_at(
                    || format!("initial.state.{}", crate::model::STATE_NAMES[i]),
                    v,
                )?;
            }
        }
    }
    Ok(())
}

fn check_law(law: &VelocityLaw, t: TimeGrid) -> Result<(), Problem> {
    match *law {
        VelocityLaw::Hyperbolic { v0, v1, t_half } => {
            finite("velocity.v0", v0)?;
            finite("velocity.v1", v1)?;
            finite("velocity.t_half", t_half)?;
            if t_half == 0.0 {
                return Err(Problem::new("velocity.t_half", "must not be 0"));
            }
            let pole = -t_half;
            if pole >= t.start && pole <= t.end {
                return Err(Problem::new(
                    "velocity.t_half",
                    format!(
                        "V = v0 + (v1 − v0) t/(t_half + t) is singular at t = {pole}, inside the window [{}, {}]",
                        t.start, t.end
                    ),
                ));
            }
        }
        VelocityLaw::Linear { v0, accel } => {
            finite("velocity.v0", v0)?;
            finite("velocity.accel", accel)?;
        }
        VelocityLaw::Tanh { v0, v1, t_scale } => {
            finite("velocity.v0", v0)?;
            finite("velocity.v1", v1)?;
            finite("velocity.t_scale", t_scale)?;
            if t_scale == 0.0 {
                return Err(Problem::new("velocity.t_scale", "must not be 0"));
            }
        }
    }
    Ok(())
}

/// Number of probes of a denominator over the velocity range; a sign change or an
/// exact zero between probes is refined by bisection.
const DENOMINATOR_PROBES: usize = 4096;

fn check_rational(
    d: Derivative,
    r: &Rational,
    law: &VelocityLaw,
    t: TimeGrid,
) -> Result<(), Problem> {
    let key = format!("derivatives.{}", d.key());
    if r.num.is_empty() {
        return Err(Problem::new(
            format!("{key}.num"),
            "needs at least one coefficient",
        ));
    }
    if r.den.is_empty() {
        return Err(Problem::new(
            format!("{key}.den"),
            "needs at least one coefficient",
        ));
    }
    for (i, &c) in r.num.iter().enumerate() {
        finite_at(|| format!("{key}.num[{i}]"), c)?;
    }
    for (i, &c) in r.den.iter().enumerate() {
        finite_at(|| format!("{key}.den[{i}]"), c)?;
    }
    if r.den.iter().all(|&c| c == 0.0) {
        return Err(Problem::new(format!("{key}.den"), "is identically zero"));
    }
    let vanishes = |tz: f64| {
        Problem::new(
            format!("{key}.den"),
            format!(
                "the denominator vanishes on the schedule at t ≈ {tz:.6} s (V ≈ {:.6} ft/s)",
                law.eval_f64(tz)
            ),
        )
    };
    match r.den.iter().rposition(|&c| c != 0.0) {
        Some(0) => return Ok(()),
        // c₀ + c₁V: its one zero V* = −c₀/c₁ is on the schedule iff it lies between
        // V(start) and V(end) (V is monotone on the window for every law), without the
        // probes below (4096 of them had been 1 % of a 3-DOF recompute)
        Some(1) => {
            let root = -r.den[0] / r.den[1];
            let (v0, v1) = (law.eval_f64(t.start), law.eval_f64(t.end));
            if !(root >= v0.min(v1) && root <= v0.max(v1)) {
                return Ok(());
            }
            let above = |x: f64| law.eval_f64(x) > root;
            let start_side = above(t.start);
            return Err(vanishes(bisect(t.start, t.end, |m| above(m) == start_side)));
        }
        _ => {}
    }
    // V is monotone on the window for every law, so probing t probes the V range.
    let mut prev: Option<(f64, f64)> = None;
    let mut before_prev: Option<(f64, f64)> = None;
    for i in 0..=DENOMINATOR_PROBES {
        let ti = t.start + (t.end - t.start) * i as f64 / DENOMINATOR_PROBES as f64;
        let q = r.denominator_f64(law.eval_f64(ti));
        if q == 0.0 || !q.is_finite() {
            return Err(vanishes(ti));
        }
        if let Some((tp, qp)) = prev
            && qp.signum() != q.signum()
        {
            let side = |m: f64| r.denominator_f64(law.eval_f64(m)).signum() == qp.signum();
            return Err(vanishes(bisect(tp, ti, side)));
        }
        // a zero it touches without a sign change (den = (1 − V/100)²): at each local
        // minimum of |den| over the probes, the extremum from the sign of the exact
        // dden/dV, where |den| is at rounding level of its terms
        if let (Some((t0, q0)), Some((_, q1))) = (before_prev, prev)
            && q1.abs() < q0.abs()
            && q1.abs() <= q.abs()
            && let Some(tz) = touching_zero(r, law, t0, ti)
        {
            return Err(vanishes(tz));
        }
        before_prev = prev;
        prev = Some((ti, q));
    }
    Ok(())
}

/// The point between `a` and `b` where `on_a_side` turns false, to 60 halvings
/// (below the rounding of t on any window).
fn bisect(mut a: f64, mut b: f64, on_a_side: impl Fn(f64) -> bool) -> f64 {
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if on_a_side(m) {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// Where the denominator has an extremum between t0 and t1 (its V-derivative changes
/// sign) at which it is zero to the rounding of its terms (|den| ≤ 1e-12 Σ |c_k V^k|).
fn touching_zero(r: &Rational, law: &VelocityLaw, t0: f64, t1: f64) -> Option<f64> {
    let slope = |t: f64| {
        let v = law.eval_f64(t);
        r.den
            .iter()
            .enumerate()
            .skip(1)
            .rev()
            .fold(0.0, |acc, (k, &c)| acc * v + k as f64 * c)
    };
    let (s0, s1) = (slope(t0), slope(t1));
    if !(s0.signum() != s1.signum() && s0.is_finite() && s1.is_finite()) {
        return None;
    }
    let tz = bisect(t0, t1, |m| slope(m).signum() == s0.signum());
    let v = law.eval_f64(tz);
    let scale: f64 = r
        .den
        .iter()
        .enumerate()
        .map(|(k, c)| (c * v.powi(k as i32)).abs())
        .sum();
    (r.denominator_f64(v).abs() <= 1e-12 * scale).then_some(tz)
}

impl Scenario {
    /// Builds the default Table 1 derivatives (2-DOF or 3-DOF with M_w row (i)).
    pub fn table1_derivatives(mw_row_i: bool) -> Derivatives {
        let mut d = Derivatives::default();
        d.set(Derivative::Xu, Rational::constant(-0.2));
        d.set(Derivative::Zw, Rational::polynomial(vec![-0.1, -0.004]));
        d.set(
            Derivative::Zu,
            Rational {
                num: vec![0.0, -0.25],
                den: vec![10.0, 1.0],
            },
        );
        d.set(Derivative::Mq, Rational::polynomial(vec![-0.1, -0.0034]));
        d.set(Derivative::Mu, Rational::polynomial(vec![0.015, -0.0001]));
        if mw_row_i {
            // −M_w = (−0.02 + 0.00025 V)(V/150)
            d.set(
                Derivative::Mw,
                Rational::polynomial(vec![0.0, 0.02 / 150.0, -0.00025 / 150.0]),
            );
        } else {
            // −M_w = 0.005 + 0.015 (V/150)^2
            d.set(
                Derivative::Mw,
                Rational::polynomial(vec![-0.005, 0.0, -0.015 / 22500.0]),
            );
        }
        d
    }
}

#[cfg(test)]
mod tests;

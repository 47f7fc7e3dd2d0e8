//! A plain-text digest of a solved scenario for the terminal (`vtol summary`).
//!
//! What an engineer reads first about a transition, before the JSON or the explorer:
//! the equation's order and window, the characteristic roots at both ends, the
//! singular, transition and complex turning points, how far each approximation is
//! from the exact response, and the warnings. `vtol summary assets/scenarios/*.toml`
//! reproduces the README's table of the paper's cases. It reads the [`Solution`]
//! only; the numbers are those of the export (the errors as in the response view's
//! legend: RMS(approximation − exact)/RMS(exact) where both exist).

use crate::analysis::{Solution, relative_rms_error};
use num_complex::Complex64 as C64;
use std::fmt::Write;

/// The digest of `sol`, solved from the scenario file `file` (its name heads it).
pub fn text(sol: &Solution, file: &str) -> String {
    let mut out = String::new();
    let name = if sol.name.is_empty() {
        String::new()
    } else {
        format!(" — {}", sol.name)
    };
    _ = writeln!(out, "{file}{name}");
    let var = sol.output.map_or("?", |o| o.name());
    let dof = sol
        .dof
        .map_or(String::new(), |d| format!(" (dof {})", d.number()));
    let (t0, t1) = (
        sol.t.first().copied().unwrap_or(0.0),
        sol.t.last().copied().unwrap_or(0.0),
    );
    let step = if sol.len() > 1 {
        (t1 - t0) / (sol.len() - 1) as f64
    } else {
        0.0
    };
    _ = writeln!(
        out,
        "  equation    order {} in {var}{dof}; t = {} … {} s, {} samples, step {} s",
        sol.order,
        secs(t0),
        secs(t1),
        sol.len(),
        // (to 1e-9 s: a million samples over a minute are 6e-5 s apart)
        decimals_trimmed(step, 9)
    );
    if let (Some(v0), Some(v1)) = (sol.velocity.first(), sol.velocity.last()) {
        _ = writeln!(out, "  velocity    V = {} → {} ft/s", num(*v0), num(*v1));
    }
    roots_lines(&mut out, sol);
    events_lines(&mut out, sol);
    errors_lines(&mut out, sol);
    if sol.warnings.is_empty() {
        _ = writeln!(out, "  warnings    none");
    } else {
        for (i, w) in sol.warnings.iter().enumerate() {
            let head = if i == 0 { "warnings" } else { "" };
            for (l, line) in wrap(w, WIDTH - INDENT).iter().enumerate() {
                let head = if l == 0 { head } else { "" };
                _ = writeln!(out, "  {head:<11} {}{line}", if l == 0 { "" } else { "  " });
            }
        }
    }
    out
}

/// The roots at the first and last samples (or where the equation is singular there,
/// that it has none).
fn roots_lines(out: &mut String, sol: &Solution) {
    let ends = [0, sol.len().saturating_sub(1)];
    for (i, &j) in ends.iter().enumerate() {
        if sol.is_empty() || (i == 1 && j == 0) {
            break;
        }
        let head = if i == 0 { "roots [1/s]" } else { "" };
        let at = format!("at t = {} s:", secs(sol.t[j]));
        let list = match sol.roots.get(j).and_then(Option::as_ref) {
            Some(r) => roots_text(r),
            None => "none (the equation is singular there)".into(),
        };
        _ = writeln!(out, "  {head:<11} {at} {list}");
    }
}

/// The singular, transition and complex turning points, one line each, in time order
/// within each kind.
fn events_lines(out: &mut String, sol: &Solution) {
    let mut lines: Vec<(&str, String)> = Vec::new();
    for sp in &sol.singular_points {
        lines.push((
            "singular",
            format!(
                "t = {} s: branch {} passes through ∞ (residue {})",
                secs(sp.t),
                sp.branch,
                // an integer at a simple zero of det O (export.md)
                if (sp.residue - sp.residue.round()).abs() < 1e-6 {
                    format!("{:.0}", sp.residue)
                } else {
                    num(sp.residue)
                }
            ),
        ));
    }
    for tr in &sol.transition_points {
        let how = if tr.real_to_complex {
            "two real roots become a complex pair"
        } else {
            "a complex pair becomes two real roots"
        };
        lines.push((
            "transition",
            format!(
                "t = {} s: branches {} and {} meet at k = {} ({how})",
                secs(tr.t),
                tr.branches.0,
                tr.branches.1,
                complex_text(tr.root)
            ),
        ));
    }
    for ct in &sol.complex_turning_points {
        lines.push((
            "turning",
            format!(
                "t* = {} s: branches {} and {} nearly meet (η = {})",
                complex_text(ct.t),
                ct.branches.0,
                ct.branches.1,
                num(ct.eta)
            ),
        ));
    }
    if lines.is_empty() {
        _ = writeln!(
            out,
            "  events      no singular, transition or complex turning points"
        );
    }
    let mut last = "";
    for (kind, line) in lines {
        let head = if kind == last { "" } else { kind };
        last = kind;
        _ = writeln!(out, "  {head:<11} {line}");
    }
}

/// Each approximation's relative RMS error, and where it is null on part of the
/// window, on how much.
fn errors_lines(out: &mut String, sol: &Solution) {
    let r = &sol.responses;
    let exact_n = r.exact.iter().flatten().count();
    if exact_n == 0 {
        _ = writeln!(out, "  errors      none: the exact response has no samples");
        return;
    }
    let named = [
        ("frozen", &r.frozen),
        ("fast", &r.fast),
        ("composite", &r.composite),
        ("composite γ = 1", &r.composite_gamma1),
        ("bridged", &r.bridged),
    ];
    _ = writeln!(
        out,
        "  errors      RMS(approximation − exact)/RMS(exact), where both exist:"
    );
    for (name, y) in named {
        let both = y
            .iter()
            .zip(&r.exact)
            .filter(|(a, e)| a.is_some() && e.is_some())
            .count();
        let line = match relative_rms_error(y, &r.exact) {
            Some(e) if both == exact_n => num(e),
            Some(e) => {
                let null = 100.0 * (exact_n - both) as f64 / exact_n as f64;
                // (a few samples next to a singular point: a tenth of a per cent)
                let share = if null < 1.0 {
                    format!("{null:.1}")
                } else {
                    format!("{null:.0}")
                };
                format!("{:<9} (null on {share} % of the window)", num(e))
            }
            None => "null".into(),
        };
        let share = if name == "bridged" && sol.bridged_fraction > 0.0 {
            format!(
                " (the state equations integrated over {:.0} % of the window)",
                100.0 * sol.bridged_fraction
            )
        } else {
            String::new()
        };
        _ = writeln!(out, "              {name:<16} {line}{share}");
    }
    if exact_n < sol.len()
        && let Some(j) = r.exact.iter().position(Option::is_none)
    {
        _ = writeln!(
            out,
            "              (the exact response is null from t = {} s on)",
            secs(sol.t[j])
        );
    }
}

/// The text's width in characters, and where a warning's lines start.
const WIDTH: usize = 100;
const INDENT: usize = 14;

/// `text` cut into lines of at most `width` characters at spaces (a longer word
/// stands on its own line).
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = vec![String::new()];
    for word in text.split(' ') {
        let last = lines.last_mut().expect("one line at least");
        if !last.is_empty() && last.chars().count() + 1 + word.chars().count() > width {
            lines.push(word.to_string());
        } else {
            if !last.is_empty() {
                last.push(' ');
            }
            last.push_str(word);
        }
    }
    lines
}

/// Roots as a list, each conjugate pair once as a ± bi.
fn roots_text(r: &[C64]) -> String {
    let mut parts = Vec::new();
    for (i, k) in r.iter().enumerate() {
        let has_conj = |z: C64| r.iter().enumerate().any(|(m, w)| m != i && *w == z.conj());
        if k.im < 0.0 && has_conj(*k) {
            continue;
        }
        if k.im > 0.0 && has_conj(*k) {
            parts.push(format!("{} ± {}i", num(k.re), num(k.im)));
        } else {
            parts.push(complex_text(*k));
        }
    }
    parts.join(", ")
}

fn complex_text(z: C64) -> String {
    if z.im == 0.0 {
        return num(z.re);
    }
    let sign = if z.im < 0.0 { '-' } else { '+' };
    format!("{} {sign} {}i", num(z.re), num(z.im.abs()))
}

/// A time in seconds to 1e-4 s, trailing zeros dropped (60, 16.3601).
fn secs(x: f64) -> String {
    decimals_trimmed(x, 4)
}

/// `x` to `p` decimals, trailing zeros dropped.
fn decimals_trimmed(x: f64, p: usize) -> String {
    let s = format!("{x:.p$}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// Three significant digits; e-notation outside 1e-3 ≤ |x| < 1e4 (the frozen
/// solution's errors reach 1e14 on the paper's cases).
fn num(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    if !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if !(1e-3..1e4).contains(&a) {
        return format!("{x:.2e}");
    }
    let decimals = (2 - a.log10().floor() as i32).clamp(0, 6) as usize;
    format!("{x:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    fn solved(name: &str) -> Solution {
        let path = format!("{}/assets/scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
        crate::analysis::solve(&Scenario::from_file(path.as_ref()).unwrap()).unwrap()
    }

    #[test]
    fn numbers_keep_three_significant_digits() {
        assert_eq!(num(0.095_63), "0.0956");
        assert_eq!(num(0.674_4), "0.674");
        assert_eq!(num(16.36), "16.4");
        assert_eq!(num(1234.4), "1234");
        assert_eq!(num(15_561.0), "1.56e4");
        assert_eq!(secs(60.0), "60");
        assert_eq!(secs(16.360_09), "16.3601");
        assert_eq!(secs(-0.000_01), "0");
        assert_eq!(num(-0.52), "-0.520");
        assert_eq!(num(8.3e12), "8.30e12");
        assert_eq!(num(1.4e-11), "1.40e-11");
        assert_eq!(num(0.0), "0");
    }

    #[test]
    fn warnings_wrap_at_spaces() {
        let w = wrap("aaa bbb ccc dddddddd e", 7);
        assert_eq!(w, ["aaa bbb", "ccc", "dddddddd", "e"]);
        assert!(wrap("", 7) == [""]);
    }

    #[test]
    fn a_conjugate_pair_is_listed_once() {
        let r = [
            C64::new(-0.5, 0.0),
            C64::new(0.25, 0.75),
            C64::new(0.25, -0.75),
            C64::new(1.0, -2.0),
        ];
        assert_eq!(roots_text(&r), "-0.500, 0.250 ± 0.750i, 1.00 - 2.00i");
    }

    #[test]
    fn the_3dof_u_summary_names_its_events_and_errors() {
        let sol = solved("table1-3dof-u-mw1.toml");
        let s = text(&sol, "u.toml");
        assert!(s.starts_with("u.toml — "), "{s}");
        assert!(s.contains("order 4 in u (dof 3)"), "{s}");
        // the paper's singular point 800/70 s and the transition point of Eq. 4.26
        assert!(s.contains("singular    t = 11.4286 s: branch 2"), "{s}");
        assert!(s.contains("transition  t = 16.36"), "{s}");
        // the composite's error, computed here on its own from the responses
        let r = &sol.responses;
        let (mut d2, mut e2) = (0.0, 0.0);
        for (a, e) in r.composite.iter().zip(&r.exact) {
            if let (Some(a), Some(e)) = (a, e) {
                d2 += (a - e) * (a - e);
                e2 += e * e;
            }
        }
        let want = format!("composite        {}", num((d2 / e2).sqrt()));
        assert!(s.contains(&want), "{want} not in {s}");
        // γ = 1 is null next to the singular point: the share of the window is said
        assert!(
            s.contains("composite γ = 1  0.989     (null on 0.1 %"),
            "{s}"
        );
        // the composite's null share, counted here, and the bridge windows' share of
        // the window, from their ends
        let exact_n = r.exact.iter().flatten().count();
        let null = r
            .composite
            .iter()
            .zip(&r.exact)
            .filter(|(a, e)| a.is_none() && e.is_some())
            .count();
        let share = 100.0 * null as f64 / exact_n as f64;
        let want = format!(
            "{:<9} (null on {share:.1} % of the window)",
            num((d2 / e2).sqrt())
        );
        assert!(s.contains(&want), "{want} not in {s}");
        let (t0, t1) = (sol.t[0], sol.t[sol.len() - 1]);
        let bridged: f64 = sol.bridge_windows.iter().map(|(a, b)| b - a).sum();
        let want = format!(
            "integrated over {:.0} % of the window",
            100.0 * bridged / (t1 - t0)
        );
        assert!(s.contains(&want), "{want} not in {s}");
    }

    #[test]
    fn the_2dof_w_summary_has_no_events() {
        let s = text(&solved("table1-2dof-w.toml"), "w.toml");
        assert!(s.contains("order 1 in w (dof 2)"), "{s}");
        assert!(
            s.contains("no singular, transition or complex turning points"),
            "{s}"
        );
        assert!(s.contains("warnings    none"), "{s}");
    }
}

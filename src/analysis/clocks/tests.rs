use super::*;
use crate::analysis::fixtures::{WITH_EVENTS, shipped};
use crate::analysis::quadrature::{GAUSS_LEGENDRE_7, Nodes};
use std::f64::consts::TAU;

const GAUSS7_UNIT: Nodes<7> = GAUSS_LEGENDRE_7.on_unit();
/// 7-point Gauss–Legendre (degree 13), the reference for the per-interval rules.
const GAUSS7: Rule = Rule {
    x: &GAUSS7_UNIT.x,
    w: &GAUSS7_UNIT.w,
    ends: false,
};

/// Largest |difference| over branches of (Δτ, Δ ln A, Δ ln γ), skipping Δ ln A of
/// the branches in `skip` (the coalescing pair: carried by ln γ instead).
fn max_diff(a: &Deltas, b: &Deltas, n: usize, skip: (usize, usize)) -> f64 {
    let mut m = 0.0f64;
    for i in 0..n {
        let pairs = [(a[i].0, b[i].0), (a[i].1, b[i].1), (a[i].2, b[i].2)];
        for (c, (x, y)) in pairs.into_iter().enumerate() {
            if c == 1 && (i == skip.0 || i == skip.1) {
                continue;
            }
            match (x, y) {
                (Some(x), Some(y)) => m = m.max((x - y).norm()),
                (None, None) => {}
                _ => m = f64::INFINITY,
            }
        }
    }
    m
}

/// Per interval of every event window on the four shipped cases with events:
/// the rule [`rule_for`] picks against 7-point Gauss. Where it picks Lobatto-4
/// (≥ LOBATTO_STEPS from the event) its deviation must stay below 1e-11 an
/// interval: a window's ≤ 50 intervals then add < 1e-9, the error a step of the
/// grid rules at the window's edge (measured: 6e-12 at transitions, 2e-13 with a
/// pole subtracted at singular points).
#[test]
fn lobatto_against_gauss7() {
    // worst[window kind][rule]: kind 0 transition, 1 singular; rule 0 Gauss5, 1 Lobatto4
    let mut worst = [[0.0f64; 2]; 2];
    let mut far = 0;
    for name in WITH_EVENTS {
        let sc = shipped(name);
        let dec = Decoupler::new(&sc.model, sc.output);
        let t = sc.time.times();
        let s = Samples::compute(&dec, &t).expect("samples");
        let ev = super::super::events::find(&dec, &s, &t);
        let h = t[1] - t[0];
        for j in 0..t.len() - 1 {
            let (kind, te) = match ev.window_of(j, &t) {
                None => continue,
                Some(EventRef::Transition(e)) => (0, ev.transitions[e].point.t),
                Some(EventRef::Singular(e)) => (1, ev.singulars[e].point.t),
            };
            if !rule_for(t[j], t[j + 1], te, h).ends {
                continue;
            }
            far += 1;
            let run = |rule: &Rule| match ev.window_of(j, &t) {
                Some(EventRef::Transition(e)) => {
                    sigma_interval(&dec, &s, &ev, &t, j, (&ev.transitions[e], None), rule).unwrap()
                }
                Some(EventRef::Singular(e)) => {
                    gl_interval(&dec, &s, &t, j, Some(&ev.singulars[e]), rule).unwrap()
                }
                None => unreachable!(),
            };
            let skip = match ev.window_of(j, &t) {
                Some(EventRef::Transition(e)) => ev.transitions[e].point.branches,
                _ => (usize::MAX, usize::MAX),
            };
            let reference = run(&GAUSS7);
            for (r, rule) in [&GAUSS5, &LOBATTO4].into_iter().enumerate() {
                let d = max_diff(&run(rule), &reference, s.n, skip);
                worst[kind][r] = worst[kind][r].max(d);
            }
        }
    }
    println!(
        "worst per-interval |rule − Gauss7| beyond {LOBATTO_STEPS} steps ({far} intervals): \
         transitions Gauss5 {:.1e} Lobatto4 {:.1e}; singular points Gauss5 {:.1e} Lobatto4 {:.1e}",
        worst[0][0], worst[0][1], worst[1][0], worst[1][1]
    );
    assert!(far > 100, "only {far} intervals took Lobatto4");
    for (kind, w) in ["transition", "singular"].iter().zip(&worst) {
        assert!(w[1] < 1e-11, "{kind} windows: Lobatto4 off by {:.1e}", w[1]);
    }
}

/// Both series against the library on their whole range.
#[test]
fn atan_and_atanh_series_match_the_library() {
    type Function = fn(f64) -> f64;
    let series: [(Function, Function, &str); 2] = [
        (atan_small, f64::atan, "atan"),
        (atanh_small, f64::atanh, "atanh"),
    ];
    for (small, exact, name) in series {
        let mut worst = 0.0f64;
        for k in -1000..=1000 {
            let x = SMALL_TURN * f64::from(k) / 1000.0;
            worst = worst.max((small(x) - exact(x)).abs());
        }
        assert!(
            worst <= 2.0 * f64::EPSILON * SMALL_TURN,
            "off {name} by {worst:.1e}"
        );
    }
}

/// The continued Ln F_k stays on the principal one (its argument modulo 2π) at
/// every sample: the turns and the modulus ratios summed step by step do not
/// drift off it.
#[test]
fn continued_arg_fk_is_the_principal_one_mod_2pi() {
    for name in [
        "table1-3dof-u-mw1",
        "table1-3dof-theta-mw1",
        "table1-2dof-u",
    ] {
        let sc = shipped(name);
        let dec = Decoupler::new(&sc.model, sc.output);
        let t = sc.time.times();
        let s = Samples::compute(&dec, &t).expect("samples");
        let ev = super::super::events::find(&dec, &s, &t);
        let ln = unwrap_ln_fk(&dec, &s, &ev, &t);
        let (mut worst, mut worst_abs) = (0.0f64, 0.0f64);
        let mut count = 0;
        for (j, row) in ln.iter().enumerate() {
            let Some(p) = &s.partials[j] else { continue };
            for i in 0..s.n {
                let Some(v) = row[i] else { continue };
                let fk = p[i].fk;
                let off = (v.im - fk.im.atan2(fk.re)) / TAU;
                worst = worst.max((off - off.round()).abs() * TAU);
                worst_abs = worst_abs.max((v.re - 0.5 * fk.norm_sqr().ln()).abs());
                count += 1;
            }
        }
        println!(
            "{name}: continued Ln F_k vs principal: arg (mod 2π) {worst:.1e} rad, \
             ln|F_k| {worst_abs:.1e} over {count} values"
        );
        assert!(count > 1000, "{name}: {count} values");
        // each step adds a rounding (~1e-16) to the continued values: 2000 steps
        // drift by ~1e-14, and 1e-12 leaves room without hiding a wrong step
        // (a wrong turn is ≥ 2π, a wrong ratio's atanh ≥ 1e-5 on these grids)
        assert!(
            worst < 1e-12,
            "{name}: continued arg off the principal by {worst:.1e} rad"
        );
        assert!(
            worst_abs < 1e-12,
            "{name}: continued ln|F_k| off ½ ln|F_k|² by {worst_abs:.1e}"
        );
    }
}

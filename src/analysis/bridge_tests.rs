//! Complex turning points and the bridged approximation against closed forms and
//! independent computations.
//!
//! The constructed case: 2-DOF u with X_u = −½, M_q = −1 and g M_u = d(t) with V = t,
//! so F = k(k + ½)(k + 1) + d(t) and disc F = 1/16 − 27 d², zero exactly where
//! d = ±d*, d* = 1/√432. With d(t) = d* − δ − κ (t − 10)² the pair at 0 and −½ nearly
//! meets at t = 10 and turns back (a near miss): disc = 0 at t* = 10 ± i √(δ/κ)
//! (d = d* there; the d = −d* zeros are real and outside the window), with the double
//! root k₁ = (−3 + √3)/6, the zero of F_k.
//!
//! Tolerances, and why:
//! - t* to 1e-8 (the issue's bound): Newton on a simple zero converges to ~1e-13.
//! - k* to 1e-7: the mean of two roots split by ~√(rounding) cancels to first order.
//! - η to 1e-6: the reference is a midpoint rule in s with 2·10⁵ steps, error
//!   ~ h^{3/2} at the √ endpoint, ~1e-8.
//! - bridged = exact to 1e-8 inside a window that starts at time.start: both are the
//!   same equations from the same state at DOP853's tolerance.

use super::fixtures::{G, every, scenario, shipped, solve_text};
use super::*;
use crate::model::{Derivative, Derivatives, Dof, Output, Rational, VelocityLaw};
use crate::scenario::{InitialCondition, Scenario};
use num_complex::Complex64 as C64;

fn d_star() -> f64 {
    (1.0 / 432.0f64).sqrt()
}

fn near_miss(delta: f64, kappa: f64, end: f64, samples: usize) -> Scenario {
    let ds = d_star();
    let mut d = Derivatives::default();
    d.set(Derivative::Xu, Rational::constant(-0.5));
    d.set(Derivative::Mq, Rational::constant(-1.0));
    // d(V) = (d* − δ − 100κ) + 20κ V − κ V²
    d.set(
        Derivative::Mu,
        Rational::polynomial(vec![
            (ds - delta - 100.0 * kappa) / G,
            20.0 * kappa / G,
            -kappa / G,
        ]),
    );
    scenario(
        Dof::Two,
        Output::U,
        VelocityLaw::Linear {
            v0: 0.0,
            accel: 1.0,
        },
        d,
        (0.0, end, samples),
        InitialCondition::Output(vec![1.0, 0.0, 0.0]),
    )
}

/// A near miss that levels off: d = d* − δ − κu²/(1 + λu²), u = V − t_m, V = t.
/// disc = 0 where d = d*: t* = t_m ± i √(δ/(κ + λδ)); d never reaches −d* when
/// κ/λ < 2d* − δ, so there is no other zero on or near the real axis (the pole of
/// d is at t_m ± i/√λ).
fn leveled_near_miss(delta: f64, kappa: f64, lambda: f64, tm: f64, end: f64) -> Scenario {
    let ds = d_star();
    // (A + B u²)/(1 + λu²) with A = d* − δ, B = λA − κ, expanded in V
    let a = ds - delta;
    let b = lambda * a - kappa;
    let poly = |a0: f64, b0: f64| vec![a0 + b0 * tm * tm, -2.0 * b0 * tm, b0];
    let mut d = Derivatives::default();
    d.set(Derivative::Xu, Rational::constant(-0.5));
    d.set(Derivative::Mq, Rational::constant(-1.0));
    d.set(
        Derivative::Mu,
        Rational {
            num: poly(a / G, b / G),
            den: poly(1.0, lambda),
        },
    );
    let samples = (end / 0.03).round() as usize + 1;
    scenario(
        Dof::Two,
        Output::U,
        VelocityLaw::Linear {
            v0: 0.0,
            accel: 1.0,
        },
        d,
        (0.0, end, samples),
        InitialCondition::Output(vec![1.0, 0.0, 0.0]),
    )
}

#[test]
fn complex_turning_point_of_a_leveled_near_miss_is_found_in_closed_form() {
    let k1 = (-3.0 + 3f64.sqrt()) / 6.0;
    for (delta, kappa, lambda, tm) in [(0.00667, 0.006, 0.1, 10.0), (0.002, 0.005, 0.1, 25.0)] {
        let sol = solve(&leveled_near_miss(delta, kappa, lambda, tm, 40.0)).expect("solves");
        assert!(sol.transition_points.is_empty());
        let want = C64::new(tm, (delta / (kappa + lambda * delta)).sqrt());
        assert_eq!(
            sol.complex_turning_points.len(),
            1,
            "{:?}",
            sol.complex_turning_points
        );
        let p = &sol.complex_turning_points[0];
        assert!((p.t - want).norm() < 1e-8, "t* {} vs {want}", p.t);
        assert!((p.root - C64::new(k1, 0.0)).norm() < 1e-7, "k* {}", p.root);
    }
}

#[test]
fn complex_turning_point_of_a_near_miss_is_found_in_closed_form() {
    let k1 = (-3.0 + 3f64.sqrt()) / 6.0;
    for (delta, kappa) in [(0.0005, 0.0005), (0.003125, 0.0005), (0.0012, 0.0002)] {
        let sol = solve(&near_miss(delta, kappa, 20.0, 667)).expect("solves");
        assert!(
            sol.transition_points.is_empty(),
            "a near miss, not a transition"
        );
        let want = C64::new(10.0, (delta / kappa).sqrt());
        assert_eq!(
            sol.complex_turning_points.len(),
            1,
            "δ={delta}: {:?}",
            sol.complex_turning_points
        );
        let p = &sol.complex_turning_points[0];
        assert!((p.t - want).norm() < 1e-8, "t* {} vs {want}", p.t);
        assert!((p.root - C64::new(k1, 0.0)).norm() < 1e-7, "k* {}", p.root);
        // the pair that meets: the two real roots near 0 and −½ on the real axis
        let j = sol.t.iter().position(|&t| t >= 10.0).unwrap();
        let r = sol.roots[j].as_ref().unwrap();
        let (a, b) = p.branches;
        assert!((r[a].re - k1).abs() < 0.2 && (r[b].re - k1).abs() < 0.2);
        assert!(r[a].im == 0.0 && r[b].im == 0.0);
    }
}

/// η by a midpoint rule in s along t = 10 + i s, the pair followed by Newton on the
/// closed-form cubic from its two real roots at t = 10.
fn eta_by_midpoint(delta: f64, kappa: f64) -> f64 {
    let ds = d_star();
    let y = (delta / kappa).sqrt();
    let f = |k: C64, d: C64| {
        (
            (k * k * k + 1.5 * k * k + 0.5 * k + d),
            3.0 * k * k + 3.0 * k + 0.5,
        )
    };
    let d_at = |s: f64| {
        let z = C64::new(0.0, s);
        C64::new(ds - delta, 0.0) - kappa * z * z
    };
    let newton = |mut k: C64, d: C64| {
        for _ in 0..50 {
            let (p, dp) = f(k, d);
            let st = p / dp;
            k -= st;
            if st.norm() < 1e-15 {
                break;
            }
        }
        k
    };
    let k1 = (-3.0 + 3f64.sqrt()) / 6.0;
    let g = (2.0 * delta / 3f64.sqrt()).sqrt();
    let mut ka = newton(C64::new(k1 + g, 0.0), d_at(0.0));
    let mut kb = newton(C64::new(k1 - g, 0.0), d_at(0.0));
    let steps = 200_000;
    let h = y / steps as f64;
    let mut sum = C64::new(0.0, 0.0);
    for m in 0..steps {
        let s = (m as f64 + 0.5) * h;
        let d = d_at(s);
        // predict with the √ law: the pair's offsets from k₁ shrink like √(y − s)
        let shrink = ((y - s) / (y - s + h)).sqrt();
        ka = newton(k1 + (ka - k1) * shrink, d);
        kb = newton(k1 + (kb - k1) * shrink, d);
        sum += (ka - kb) * 0.5 * C64::new(0.0, h);
    }
    sum.im.abs()
}

#[test]
fn eta_agrees_with_a_direct_quadrature() {
    for (delta, kappa) in [(0.0005, 0.0005), (0.003125, 0.0005)] {
        let sol = solve(&near_miss(delta, kappa, 20.0, 667)).expect("solves");
        let p = &sol.complex_turning_points[0];
        let want = eta_by_midpoint(delta, kappa);
        assert!(
            (p.eta - want).abs() < 1e-6 * want.max(1.0),
            "η {} vs {want}",
            p.eta
        );
        // the Gauss–Legendre panel count is converged
        let s = near_miss(delta, kappa, 20.0, 667);
        let dec = Decoupler::new(&s.model, s.output);
        let smp = samples::Samples::compute(&dec, &sol.t).unwrap();
        let (e64, _, _) = turning::strength(&dec, &smp, &sol.t, p.t, 64).unwrap();
        assert!((e64 - p.eta).abs() < 1e-9, "{e64} vs {}", p.eta);
    }
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

#[test]
fn bridged_is_exact_inside_a_window_from_the_start_and_repairs_the_near_miss() {
    for tm in [6.0, 10.0, 20.0] {
        let s = leveled_near_miss(0.00667, 0.006, 0.1, tm, 40.0);
        let sol = solve(&s).expect("solves");
        assert!(sol.complex_turning_points[0].eta <= bridge::ETA_BRIDGE);
        assert_eq!(sol.bridge_windows.len(), 1, "{:?}", sol.bridge_windows);
        let (ta, tb) = sol.bridge_windows[0];
        assert!(ta < tm && tb > tm);
        let eb = relative_rms_error(&sol.responses.bridged, &sol.responses.exact).unwrap();
        let ec = relative_rms_error(&sol.responses.composite, &sol.responses.exact).unwrap();
        eprintln!(
            "t_m = {tm}: windows {:?} fraction {} bridged {eb} composite {ec}",
            sol.bridge_windows, sol.bridged_fraction
        );
        assert!(eb <= 0.05, "bridged RMS {eb} (composite {ec})");
        assert!(eb < ec, "bridging must help: {eb} vs composite {ec}");
        assert!(
            sol.bridged_fraction <= 2.0 / 3.0,
            "{}",
            sol.bridged_fraction
        );
        if tm == 6.0 {
            // the mixing zone reaches back to time.start: the window starts from the
            // exact initial state, so inside it `bridged` is the exact response
            assert_eq!(ta, sol.t[0], "{:?}", sol.bridge_windows);
            let exact = every(&sol.responses.exact);
            let scale = max_abs(&exact);
            for (j, &t) in sol.t.iter().enumerate() {
                if t <= tb {
                    let b = sol.responses.bridged[j].expect("finite in the window");
                    assert!(
                        (b - exact[j]).abs() <= 1e-8 * scale,
                        "t={t}: {b} vs {}",
                        exact[j]
                    );
                }
            }
        }
    }
}

#[test]
fn leaving_and_reentering_the_composite_at_one_instant_is_the_identity() {
    // Output derivatives from the composite's terms at t_j, then the c_i re-fixed
    // from them with the clocks referred to t_j: every later term is unchanged.
    let s = shipped("table1-2dof-u");
    let dec = Decoupler::new(&s.model, s.output);
    let sol = solve(&s).expect("solves");
    let smp = samples::Samples::compute(&dec, &sol.t).unwrap();
    let n = sol.order;
    for j in [150usize, 700, 1400] {
        let y = bridge::output_derivatives(&sol, &smp, &sol.c_composite, j, 0).unwrap();
        let c = bridge::refit(&sol, &smp, j, &y).unwrap();
        for jj in [j, j + 37, j + 300] {
            let old: f64 = bridge::terms(&sol, &sol.c_composite, jj, 0).unwrap()[..n]
                .iter()
                .map(|z| z.re)
                .sum();
            let new: f64 = bridge::terms(&sol, &c, jj, j).unwrap()[..n]
                .iter()
                .map(|z| z.re)
                .sum();
            assert!(
                (old - new).abs() <= 1e-9 * (1.0 + old.abs()),
                "j={j} → {jj}: {old} vs {new}"
            );
        }
    }
}

#[test]
fn composite_stretches_reuse_the_sums_exponentials_to_rounding() {
    // After a window the bridged response is Σ c_i A_i e^{τ_i(t) − τ_i(t_ref)}; it
    // takes e^{τ_i(t)} from the sums (approx::fill) times e^{−τ_i(t_ref)} instead of
    // one exponential a term. Against the exponential of the difference: the same to
    // 1e-12 of the term sizes (the phases Im τ reach ~100 rad here, whose rounding
    // the product carries: ~1e-14), and exactly that where no exponential is stored.
    let s = shipped("table1-3dof-u-mw1");
    let dec = Decoupler::new(&s.model, s.output);
    let sol = solve(&s).expect("solves");
    let smp = samples::Samples::compute(&dec, &sol.t).unwrap();
    let ev = events::find(&dec, &smp, &sol.t);
    let ig = clocks::integrate(&dec, &smp, &ev, &sol.t);
    let init = exact::initial_state(&s, &dec).unwrap();
    let mut again = sol.clone();
    let stored = approx::fill(&mut again, &smp, &ig, &ev, &init.y0, &dec);
    let n = sol.order;
    assert_eq!(stored.0.len(), sol.t.len());
    // what is stored is e^τ of the exported clocks
    let mut reused = 0;
    for (row, clk) in stored.0.iter().zip(&sol.clocks) {
        for i in 0..n {
            if row[i].re.is_nan() {
                continue;
            }
            let tau = clk[i].expect("a clock where an exponential was taken");
            assert_eq!(row[i], approx::exp_c(tau));
            reused += 1;
        }
    }
    assert!(reused > 3 * sol.t.len(), "{reused} exponentials stored");
    let c = &sol.c_composite;
    let missing = [C64::new(f64::NAN, f64::NAN); decouple::MAX_ORDER];
    for jr in [700usize, 1300] {
        let tr: [C64; decouple::MAX_ORDER] =
            std::array::from_fn(|i| sol.clocks[jr].get(i).copied().flatten().unwrap_or_default());
        let inv_ref = tr.map(|z| approx::exp_c(-z));
        for j in (jr..sol.t.len()).step_by(23) {
            let direct = bridge::terms(&sol, c, j, jr).unwrap();
            let from_sums = bridge::Stored {
                e_tau: &stored.0[j],
                inv_ref: &inv_ref,
            };
            let reusing = bridge::terms_from(&sol, &c[..n], j, &tr, Some(from_sums)).unwrap();
            let size: f64 = direct[..n].iter().map(|z| z.norm()).sum();
            for i in 0..n {
                assert!(
                    (reusing[i] - direct[i]).norm() <= 1e-12 * size,
                    "t = {} from {}: {} vs {}",
                    sol.t[j],
                    sol.t[jr],
                    reusing[i],
                    direct[i]
                );
            }
            let none_stored = bridge::Stored {
                e_tau: &missing,
                inv_ref: &inv_ref,
            };
            let fallback = bridge::terms_from(&sol, &c[..n], j, &tr, Some(none_stored)).unwrap();
            assert_eq!(fallback[..n], direct[..n]);
        }
    }
}

#[test]
fn bridged_is_the_composite_where_nothing_needs_bridging() {
    // No transition point and no complex turning point with η ≤ ½: no window, and
    // `bridged` is the composite sample for sample.
    for name in ["table1-2dof-u", "table1-2dof-theta", "table1-2dof-w"] {
        let sol = solve(&shipped(name)).expect("solves");
        assert!(sol.transition_points.is_empty());
        assert!(
            sol.complex_turning_points
                .iter()
                .all(|p| p.eta > bridge::ETA_BRIDGE)
        );
        assert!(sol.bridge_windows.is_empty());
        assert_eq!(sol.bridged_fraction, 0.0);
        assert_eq!(sol.responses.bridged, sol.responses.composite, "{name}");
    }
}

#[test]
fn bridged_meets_the_issue_target_on_the_shipped_cases_with_turning_points() {
    // RMS ≤ 0.05 with at most two thirds integrated (issue 5); measured 2e-4 … 0.049.
    for name in [
        "table1-3dof-u-mw1",
        "table1-3dof-u-mw2",
        "table1-3dof-theta-mw1",
        "table1-3dof-u-mw1-caption20",
    ] {
        let sol = solve(&shipped(name)).expect("solves");
        assert!(!sol.bridge_windows.is_empty(), "{name}");
        let e = relative_rms_error(&sol.responses.bridged, &sol.responses.exact).unwrap();
        assert!(e <= 0.05, "{name}: bridged RMS {e}");
        assert!(
            sol.bridged_fraction <= 2.0 / 3.0,
            "{name}: {}",
            sol.bridged_fraction
        );
        // windows are disjoint, sorted and inside the time window
        for w in sol.bridge_windows.windows(2) {
            assert!(w[0].1 < w[1].0);
        }
        for &(a, b) in &sol.bridge_windows {
            assert!(a < b && a >= sol.t[0] && b <= *sol.t.last().unwrap());
        }
        // every reported turning point is a zero of the discriminant, off the axis
        let s = shipped(name);
        let dec = Decoupler::new(&s.model, s.output);
        for p in &sol.complex_turning_points {
            assert!(p.t.im > 0.0 && p.t.im <= turning::MAX_IM);
            let (d, dd) = turning::disc_at(&dec, p.t).unwrap();
            assert!(
                d.norm() <= 1e-8 * dd.norm().max(1.0),
                "{name}: disc {d} at {}",
                p.t
            );
        }
    }
}

/// Bridge windows apart by a step or two are one (an unseen 3-DOF w case with X_w
/// and M_ẇ, tanh law): on 4001 samples its window had split into [0, 10.33] and
/// [10.35, 23.62], the composite took over for the step between, and the second
/// window started from the composite's state — the bridged response then differed
/// from the 1001-sample grid's by 3.4e-5 of its peak. Now both grids have one window,
/// with edges within 0.05 s, and their bridged responses agree to 1e-5 of the peak at
/// the shared samples (measured 1.1e-6).
#[test]
fn bridge_windows_a_step_apart_are_merged_on_every_grid() {
    const TEXT: &str = r#"
name = "3-DOF w with X_w and M_wdot"
dof = 3
output = "w"
[time]
start = 0.0
end = 40.0
samples = SAMPLES
[velocity]
law = "tanh"
v0 = 10.0
v1 = 160.0
t_scale = 8.0
[derivatives]
X_u = { num = [-0.2] }
Z_w = { num = [-0.1, -0.004] }
M_q = { num = [-0.1, -0.0034] }
M_u = { num = [0.015, -0.0001] }
Z_u = { num = [0.0, -0.25], den = [10.0, 1.0] }
M_w = { num = [-0.005, 0.0, -6.666666666666667e-07] }
X_w = { num = [0.02, 0.0001] }
M_wdot = { num = [-0.002, -1e-05] }
[initial]
output = [0.0, 1.0, 0.0, 0.0]
"#;
    let (coarse, fine) = (solve_text(TEXT, 1001), solve_text(TEXT, 4001));
    assert_eq!(
        coarse.bridge_windows.len(),
        1,
        "{:?}",
        coarse.bridge_windows
    );
    assert_eq!(fine.bridge_windows.len(), 1, "{:?}", fine.bridge_windows);
    let (a, b) = (coarse.bridge_windows[0], fine.bridge_windows[0]);
    assert!(
        (a.0 - b.0).abs() < 0.05 && (a.1 - b.1).abs() < 0.05,
        "{a:?} {b:?}"
    );
    let peak = max_abs(&every(&fine.responses.exact));
    for (j, y) in coarse.responses.bridged.iter().enumerate() {
        let (Some(y), Some(z)) = (y, fine.responses.bridged[4 * j]) else {
            continue;
        };
        assert!(
            (y - z).abs() <= 1e-5 * peak,
            "t = {}: {y} vs {z}",
            coarse.t[j]
        );
    }
}

/// An unseen 3-DOF u case with a rational M_ẇ: a transition point at 0.56 s, then a
/// slow real root near zero beside a complex pair of period 10–20 s while V sweeps
/// on a 10 s scale. Its one turning-point window ended at 1.86 s and `bridged` then
/// drifted to RMS 0.52; the stretch where the adiabatic ratio exceeds
/// [`bridge::EPS_OPEN`] is now integrated too (measured 0.0017 with 0.38 of the time
/// integrated; the bound leaves room for the grid, not for the old drift).
const RATIONAL_MWDOT: &str = r#"
name = "3-DOF u with a rational M_wdot"
dof = 3
output = "u"
[time]
start = 0.0
end = 60.0
samples = SAMPLES
[velocity]
law = "hyperbolic"
v0 = 0.0
v1 = 150.0
t_half = 10.0
[derivatives]
X_u = { num = [-0.2] }
Z_w = { num = [-0.1, -0.004], den = [1.0, 0.001] }
Z_u = { num = [0.0, -0.25], den = [10.0, 1.0] }
M_q = { num = [-0.1, -0.0034] }
M_u = { num = [0.015, -0.0001] }
M_w = { num = [0.0, 0.00013333333333333334, -1.6666666666666667e-06] }
M_wdot = { num = [-0.3, 0.002], den = [1.0, 0.01] }
X_w = { num = [0.0, 0.001], den = [1.0, 0.02] }
[initial]
output = [0.0, 1.0, 0.0, 0.0]
"#;

#[test]
fn bridged_integrates_where_the_time_scales_are_not_separated() {
    let sol = solve_text(RATIONAL_MWDOT, 2001);
    let e = relative_rms_error(&sol.responses.bridged, &sol.responses.exact).unwrap();
    assert!(e <= 0.01, "bridged RMS {e}");
    assert!(sol.bridged_fraction <= 0.5, "{}", sol.bridged_fraction);
    // a window reaches well past the transition point's mixing zone, and inside it
    // the ratio rose above EPS_OPEN, while where the composite is used it stays
    // below it
    let sc = Scenario::from_toml_str(&RATIONAL_MWDOT.replace("SAMPLES", "2001"), "c.toml")
        .expect("valid");
    let dec = Decoupler::new(&sc.model, sc.output);
    let s = samples::Samples::compute(&dec, &sol.t).expect("samples");
    let inside = |j: usize| {
        sol.bridge_windows
            .iter()
            .any(|&(a, b)| a <= sol.t[j] && sol.t[j] <= b)
    };
    let eps = |j: usize| bridge::adiabatic_ratio(&s, j).unwrap();
    let last = sol.bridge_windows.last().unwrap().1;
    assert!(last > 10.0, "{:?}", sol.bridge_windows);
    assert!((0..sol.t.len()).any(|j| inside(j) && sol.t[j] > 3.0 && eps(j) > bridge::EPS_OPEN));
    for j in (0..sol.t.len()).filter(|&j| !inside(j)) {
        assert!(
            eps(j) <= bridge::EPS_OPEN,
            "t = {}: ε = {}",
            sol.t[j],
            eps(j)
        );
    }
}

/// The adiabatic ratio from the exact rates −F_t/F_k against central differences
/// of the roots on a fine grid (h = 3e-3 s), at samples of the 3-DOF u case where
/// the difference has converged: where steps h and 2h agree to 4e-6 relative (the
/// truncation of step h is a third of that gap; next to the singular point at
/// 11.43 s, where a root goes through infinity, they do not, and the sample is left).
#[test]
fn adiabatic_ratio_is_the_gaps_rate_over_its_square() {
    let mut sc = shipped("table1-3dof-u-mw1");
    sc.time.samples = 20001;
    let dec = Decoupler::new(&sc.model, sc.output);
    let t = sc.time.times();
    let s = samples::Samples::compute(&dec, &t).expect("samples");
    let h = t[1] - t[0];
    let ratio = |j: usize, step: usize| -> Option<f64> {
        let (lo, mid, hi) = (s.roots[j - step]?, s.roots[j]?, s.roots[j + step]?);
        let mut e = 0.0f64;
        for a in 0..s.n {
            for b in a + 1..s.n {
                let g = mid[a] - mid[b];
                let dg = ((hi[a] - hi[b]) - (lo[a] - lo[b])) / (2.0 * h * step as f64);
                e = e.max(dg.norm() / g.norm_sqr());
            }
        }
        Some(e)
    };
    let mut checked = 0;
    for j in (500..t.len() - 2).step_by(700) {
        let (Some(want), Some(coarse)) = (ratio(j, 1), ratio(j, 2)) else {
            continue;
        };
        if (want - coarse).abs() > 4e-6 * want {
            continue;
        }
        let got = bridge::adiabatic_ratio(&s, j).unwrap();
        assert!(
            (got - want).abs() <= 2e-6 * want,
            "t = {}: {got} vs {want}",
            t[j]
        );
        checked += 1;
    }
    assert!(checked >= 20, "{checked}");
}

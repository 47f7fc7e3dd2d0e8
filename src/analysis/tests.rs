//! The whole pipeline against independent truths: closed forms (Eq. 4.10/4.14,
//! Eq. 4.21, a cubic with a closed-form discriminant, constant coefficients), the
//! scalar equation integrated on its own, and invariants.
//!
//! Tolerances, and why:
//! - `EXACT_REL` 1e-8: the issue's bound for the exact response; DOP853 at rtol 1e-11
//!   meets it with two digits to spare.
//! - `CLOCK_REL` 1e-8: the issue's bound for the clock quadrature (fourth-order
//!   Hermite at h = 0.03 s leaves ~1e-10).
//! - `CONSTANT_REL` 1e-9: for constant coefficients every approximation is exact; the
//!   residue is the integrator's error.

use super::fixtures::{every, scenario, shipped, solve_text};
use super::*;
use crate::model::{Derivative, Derivatives, Dof, Output, Rational, VelocityLaw};
use crate::scenario::{InitialCondition, Scenario, TimeGrid};

/// V = 150 t/(10 + t), the law of Eqs. 4.18–4.26.
const PAPER_LAW: VelocityLaw = VelocityLaw::Hyperbolic {
    v0: 0.0,
    v1: 150.0,
    t_half: 10.0,
};

const EXACT_REL: f64 = 1e-8;
const CLOCK_REL: f64 = 1e-8;
const CONSTANT_REL: f64 = 1e-9;

/// Whether one of the solution's warnings contains `text`.
fn warns(sol: &Solution, text: &str) -> bool {
    sol.warnings.iter().any(|w| w.contains(text))
}

/// max |exact|: the scale the approximations' errors are measured against.
fn exact_peak(sol: &Solution) -> f64 {
    every(&sol.responses.exact)
        .iter()
        .fold(0.0f64, |m, y| m.max(y.abs()))
}

/// The largest |bridged − exact| where both exist.
fn bridged_off(sol: &Solution) -> f64 {
    sol.responses
        .bridged
        .iter()
        .zip(&sol.responses.exact)
        .filter_map(|(b, e)| Some((b.as_ref()? - e.as_ref()?).abs()))
        .fold(0.0f64, f64::max)
}

fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

#[test]
fn eq_4_10_exact_and_composite_equal_eq_4_14() {
    // y' = (1 − εt)/(1 + εt) y, y(0) = 1, as a 2-DOF w equation with V = t and
    // Z_w(V) = (1 − εV)/(1 + εV). Exact solution (Eq. 4.14): e^{−t}(1 + εt)^{2/ε}.
    // For a first-order equation the multiple-scales solution is exact (Sec. 2.2).
    let eps = 0.1;
    let mut d = Derivatives::default();
    d.set(
        Derivative::Zw,
        Rational {
            num: vec![1.0, -eps],
            den: vec![1.0, eps],
        },
    );
    let s = scenario(
        Dof::Two,
        Output::W,
        VelocityLaw::Linear {
            v0: 0.0,
            accel: 1.0,
        },
        d,
        (0.0, 40.0, 801),
        InitialCondition::Output(vec![1.0]),
    );
    let sol = solve(&s).expect("solves");
    let exact: Vec<f64> = sol
        .t
        .iter()
        .map(|&t| (-t + (2.0 / eps) * (1.0 + eps * t).ln()).exp())
        .collect();
    assert!(max_rel(&every(&sol.responses.exact), &exact) < EXACT_REL);
    for (name, approx) in [
        ("fast", &sol.responses.fast),
        ("composite", &sol.responses.composite),
        ("composite_gamma1", &sol.responses.composite_gamma1),
    ] {
        let a: Vec<f64> = approx.iter().map(|x| x.expect("finite")).collect();
        let e = max_rel(&a, &exact);
        assert!(e < EXACT_REL, "{name}: {e}");
    }
    // the clock is the closed-form integral −t + (2/ε) ln(1 + εt)
    for (j, &t) in sol.t.iter().enumerate() {
        let tau = sol.clocks[j][0].expect("clock");
        let want = -t + (2.0 / eps) * (1.0 + eps * t).ln();
        assert!(
            (tau.re - want).abs() <= CLOCK_REL * want.abs().max(1.0),
            "t={t}"
        );
        assert_eq!(tau.im, 0.0);
    }
    // the frozen solution is e^{t} (root +1 at t = 0): wrong, as the paper says
    let frozen_end = sol
        .responses
        .frozen
        .last()
        .copied()
        .flatten()
        .expect("frozen");
    assert!((frozen_end - 40f64.exp()).abs() < 1e-6 * 40f64.exp());
}

#[test]
fn eq_4_21_two_dof_w() {
    // w = e^{−0.7t}(1 + 0.1t)^6, the closed form of Eq. 4.21.
    let s = shipped("table1-2dof-w");
    let sol = solve(&s).expect("solves");
    let exact: Vec<f64> = sol
        .t
        .iter()
        .map(|&t| (-0.7 * t).exp() * (1.0 + 0.1 * t).powi(6))
        .collect();
    assert!(max_rel(&every(&sol.responses.exact), &exact) < EXACT_REL);
    let comp: Vec<f64> = sol.responses.composite.iter().map(|x| x.unwrap()).collect();
    assert!(max_rel(&comp, &exact) < EXACT_REL);
    let w: Vec<f64> = every(&sol.state[1]);
    assert!(max_rel(&w, &exact) < EXACT_REL, "state.w is the plunge");
}

fn constant_scenario(output: Output, initial: InitialCondition) -> Scenario {
    let mut d = Scenario::table1_derivatives(false);
    d.set(Derivative::Mwdot, Rational::constant(-0.002));
    d.set(Derivative::Xw, Rational::constant(0.01));
    scenario(
        Dof::Three,
        output,
        VelocityLaw::Linear {
            v0: 90.0,
            accel: 0.0,
        },
        d,
        (0.0, 30.0, 601),
        initial,
    )
}

#[test]
fn constant_coefficients_every_approximation_is_exact() {
    // With V fixed the system is stationary: frozen, fast and composite all equal the
    // exact solution (Sec. 4.1: linear scales give exact solutions).
    for output in [Output::U, Output::W, Output::Theta] {
        let s = constant_scenario(
            output,
            InitialCondition::Output(vec![0.3, -0.1, 0.05, 0.02]),
        );
        let sol = solve(&s).expect("solves");
        let ex = &every(&sol.responses.exact);
        for (name, approx) in sol.responses.approximations() {
            let a: Vec<f64> = approx.iter().map(|x| x.expect("finite")).collect();
            let e = max_rel(&a, ex);
            assert!(e < CONSTANT_REL, "{}: {name} off by {e}", output.name());
        }
    }
}

#[test]
fn constant_coefficients_exact_response_matches_matrix_exponential() {
    let x0 = [1.0, -0.5, 0.02, 0.01];
    let s = constant_scenario(Output::U, InitialCondition::State(x0));
    let sol = solve(&s).expect("solves");
    let a = s.model.a_value(0.0);
    let m = nalgebra::Matrix4::from_fn(|i, j| a[i][j]);
    let x = nalgebra::Vector4::from_column_slice(&x0);
    for (j, &t) in sol.t.iter().enumerate().step_by(50) {
        let want = (m * t).exp() * x;
        for i in 0..4 {
            let x = every(&sol.state[i]);
            let scale = x.iter().fold(0.0f64, |q, v| q.max(v.abs()));
            assert!(
                (x[j] - want[i]).abs() <= EXACT_REL * scale,
                "state {i} at t={t}: {} vs {}",
                x[j],
                want[i]
            );
        }
    }
}

#[test]
fn scalar_equation_integrated_alone_reproduces_the_state_space_output() {
    // Integrate y^(n) = −Σ a_j(t) y^(j) with the decoupled coefficients evaluated at
    // the integrator's own times: it must give the same output as x' = A x.
    for (name, start) in [
        ("table1-2dof-u", None),
        ("table1-2dof-theta", None),
        ("table1-3dof-u-mw2", None),
        // past their singular points, where the coefficients exist throughout
        ("table1-3dof-u-mw1", Some(12.0)),
        ("table1-3dof-theta-mw1", Some(15.5)),
    ] {
        let mut s = shipped(name);
        if let Some(t0) = start {
            s.time.start = t0;
        }
        let sol = solve(&s).expect("solves");
        let dec = Decoupler::new(&s.model, s.output);
        let n = dec.order();
        let InitialCondition::Output(y0) = &s.initial else {
            unreachable!("shipped scenarios give output initial conditions")
        };
        let mut init = [0.0; 4];
        init[..n].copy_from_slice(y0);
        let mut y = vec![0.0; sol.t.len()];
        ode::integrate(
            |t, z: &[f64; 4]| {
                let e = dec.at(t).expect("regular");
                let mut dz = [0.0; 4];
                dz[..n - 1].copy_from_slice(&z[1..n]);
                dz[n - 1] = -(0..n).map(|j| e.a[j] * z[j]).sum::<f64>();
                dz
            },
            s.time.start,
            init,
            &sol.t,
            exact::TOLERANCE,
            |j, z| y[j] = z[0],
        )
        .expect("integrates");
        let e = max_rel(&y, &every(&sol.responses.exact));
        assert!(e < 1e-7, "{name}: scalar vs state space {e}");
    }
}

/// Every transition point of the shipped cases is a double root to rounding: F and
/// F_k vanish at (k_c, t_c) relative to the size of their terms. The mean of the two
/// roots solved at t_c, which was exported before, is off by up to 6e-10 there and
/// leaves |F_k| ~ 1e-10 of the scale; the polished root leaves ~1e-16.
/// An approximation that overflows is null from there on and says so in a warning
/// with the time: started at t = 0.01 s, next to the singular point at t = 0, the
/// 3-DOF u M_w (i) coefficients are huge and the frozen solution overflows within
/// the window. The shipped cases warn of nothing of the kind.
#[test]
fn an_overflowing_approximation_is_named_in_a_warning() {
    let mut s = shipped("table1-3dof-u-mw1");
    s.time.start = 0.01;
    s.time.end = 12.0;
    s.time.samples = 1200;
    let sol = solve(&s).expect("solves");
    let first_null = sol.responses.frozen.iter().position(|y| y.is_none());
    let j = first_null.expect("the frozen solution overflows here");
    // a genuine blow-up: the frozen sum grows without bound up to the null (it is
    // e₁ᵀ exp(C (t − t₀)) Y₀, huge here, not null for another reason)
    let before = sol.responses.frozen[j - 1].expect("finite before");
    assert!(before.abs() > 1e100, "frozen before the null: {before}");
    let w: Vec<&String> = sol
        .warnings
        .iter()
        .filter(|w| w.contains("frozen"))
        .collect();
    assert_eq!(w.len(), 1, "{:?}", sol.warnings);
    assert!(w[0].contains(&format!("{:.6}", sol.t[j])), "{}", w[0]);
    for case in [
        "table1-2dof-u",
        "table1-3dof-u-mw1",
        "table1-3dof-theta-mw1",
    ] {
        let sol = solve(&shipped(case)).expect("solves");
        assert!(!warns(&sol, "overflows"), "{case}: {:?}", sol.warnings);
    }
}

#[test]
fn transition_points_are_double_roots_to_rounding() {
    use super::fixtures::WITH_EVENTS;
    let mut checked = 0;
    for case in WITH_EVENTS {
        let s = shipped(case);
        let sol = solve(&s).expect("solves");
        let dec = Decoupler::new(&s.model, s.output);
        for tp in &sol.transition_points {
            let e = dec.at(tp.t).expect("regular at t_c");
            let a: Vec<num_complex::Complex64> = e.a[..e.n]
                .iter()
                .map(|&x| num_complex::Complex64::new(x, 0.0))
                .collect();
            let (f, fk) = roots::double_root_residuals(&a, e.n, tp.root);
            // F at t_c moves by F_t times t_c's own error (~1e-15 s)
            assert!(f <= 1e-13, "{case} t_c {}: |F| = {f} of the scale", tp.t);
            assert!(
                fk <= 1e-13,
                "{case} t_c {}: |F_k| = {fk} of the scale",
                tp.t
            );
            checked += 1;
        }
    }
    assert!(checked >= 5, "{checked} transition points checked");
}

#[test]
fn transition_point_of_a_cubic_with_closed_form_discriminant() {
    // 2-DOF u with X_u = −0.5, M_q = −1 constant and g M_u = 0.01 + 0.001 V, V = t:
    // F = k(k + ½)(k + 1) + a₀(t). Two real roots meet where F_k = 0,
    // k₁ = (−3 + √3)/6, at a₀* = −k₁(k₁ + ½)(k₁ + 1), i.e. t_c = (a₀* − 0.01)/0.001.
    let mut d = Derivatives::default();
    d.set(Derivative::Xu, Rational::constant(-0.5));
    d.set(Derivative::Mq, Rational::constant(-1.0));
    d.set(
        Derivative::Mu,
        Rational::polynomial(vec![0.01 / 32.2, 0.001 / 32.2]),
    );
    let s = scenario(
        Dof::Two,
        Output::U,
        VelocityLaw::Linear {
            v0: 0.0,
            accel: 1.0,
        },
        d,
        (0.0, 60.0, 1201),
        InitialCondition::Output(vec![1.0, 0.0, 0.0]),
    );
    let sol = solve(&s).expect("solves");
    let k1 = (-3.0 + 3f64.sqrt()) / 6.0;
    let a0 = -k1 * (k1 + 0.5) * (k1 + 1.0);
    let tc = (a0 - 0.01) / 0.001;
    assert_eq!(
        sol.transition_points.len(),
        1,
        "{:?}",
        sol.transition_points
    );
    let tp = &sol.transition_points[0];
    assert!((tp.t - tc).abs() < 1e-6, "t_c {} vs {tc}", tp.t);
    // the double root is the zero of F_k, polished to rounding (the mean of the two
    // roots at t_c, before, was off by ~1e-9)
    assert!(
        (tp.root.re - k1).abs() < 1e-14 && tp.root.im == 0.0,
        "k_c {} vs {k1}",
        tp.root
    );
    assert!(tp.real_to_complex);
    // the composite is null or finite, never NaN, next to it
    for v in sol.responses.composite.iter().flatten() {
        assert!(v.is_finite());
    }
}

#[test]
fn singular_point_of_the_three_dof_u_equation() {
    // M_w row (i) vanishes at V = 80 ft/s: t_s = 800/70 with V = 150t/(10 + t).
    let s = shipped("table1-3dof-u-mw1");
    let sol = solve(&s).expect("solves");
    assert_eq!(sol.singular_points.len(), 1);
    let sp = &sol.singular_points[0];
    assert!((sp.t - 800.0 / 70.0).abs() < 1e-9, "t_s = {}", sp.t);
    assert_eq!(
        sp.residue,
        sp.residue.round(),
        "integer residue, got {}",
        sp.residue
    );
    // the approximations are carried through: finite values on both sides
    let after = sol.t.iter().position(|&t| t > sp.t + 0.5).unwrap();
    assert!(sol.responses.composite[after].is_some());
}

/// export.md: for `composite_gamma1`, (∂F/∂k)^{−1/2} of every branch is continued
/// along t + i0 through a singular point. Each finite branch's ∂F/∂k holds the
/// factor k_i − k_p of the pole branch k_p ≈ r/(t − t_s), so its argument turns by π
/// there and its (∂F/∂k)^{−1/2} by a quarter turn, the same way for both roots of a
/// complex pair; the pole branch's term turns by a quarter turn too. A sum that was
/// real before t_s (no transition point before it: the terms of a pair conjugate)
/// is therefore imaginary after it: its real part, the reported value, is zero up to
/// the next transition point, where the pair's (∂F/∂k)^{−1/2} turn again. (The
/// shipped reference of the 3-DOF u case has it at ≤ 1e-30 there.) The paper's two
/// 3-DOF u cases with M_w row (i) are such: t_s = 11.43 s before t_c = 16.36 s, and
/// t_s = 22.86 s before t_c = 30.37 s with V = 150 t/(20 + t). The code before this
/// test summed a pair as 2 Re of one term, also where the turn had made the terms
/// no longer conjugate: values of the size of the response there (up to 14 on the
/// first case), and on an unseen back-transition from 150 to 10 ft/s an RMS error
/// 1.84 times the response's where the convention's is 1.0.
#[test]
fn past_a_singular_point_the_gamma1_sum_is_imaginary_until_the_next_transition() {
    let cases = [
        shipped("table1-3dof-u-mw1"),
        shipped("table1-3dof-u-mw1-caption20"),
    ];
    for s in &cases {
        let sol = solve(s).expect("solves");
        let [sp] = &sol.singular_points[..] else {
            panic!("{}: one singular point expected", s.name)
        };
        let next_tc = sol
            .transition_points
            .iter()
            .map(|tr| tr.t)
            .find(|&tc| tc > sp.t)
            .unwrap_or(f64::INFINITY);
        let peak = exact_peak(&sol);
        let g1 = &sol.responses.composite_gamma1;
        let (mut zero, mut before) = (0, 0.0f64);
        for (j, &t) in sol.t.iter().enumerate() {
            let Some(y) = g1[j] else { continue };
            if t < sp.t - 0.5 {
                before = before.max(y.abs());
            } else if t > sp.t + 0.1 && t < next_tc - 0.1 {
                // rounding of the pair's two terms cancelling: ~1e-16 of the terms
                assert!(
                    y.abs() <= 1e-12 * peak,
                    "{} t = {t}: γ = 1 sum {y:e} (peak of the response {peak})",
                    s.name
                );
                zero += 1;
            }
        }
        assert!(zero > 100, "{}: {zero} samples checked", s.name);
        // (before t_s the sum is real and of the response's size)
        assert!(before > 0.05 * peak, "{}: {before} before t_s", s.name);
    }
}

#[test]
fn branches_are_continuous_on_the_paper_cases() {
    // No swaps: each step of a branch is at most a few times its neighbouring steps,
    // except at a singular point (a pole) and a transition point (√ behaviour).
    for name in [
        "table1-2dof-u",
        "table1-3dof-u-mw1",
        "table1-3dof-u-mw2",
        "table1-3dof-theta-mw1",
    ] {
        let sol = solve(&shipped(name)).expect("solves");
        let h = sol.t[1] - sol.t[0];
        let near_event = |t: f64| {
            sol.singular_points
                .iter()
                .any(|p| (p.t - t).abs() < 3.0 * h)
                || sol
                    .transition_points
                    .iter()
                    .any(|p| (p.t - t).abs() < 3.0 * h)
        };
        for i in 0..sol.order {
            let k: Vec<_> = sol.roots.iter().map(|r| r.as_ref().unwrap()[i]).collect();
            for j in 2..k.len() - 2 {
                if near_event(sol.t[j]) {
                    continue;
                }
                let step = (k[j + 1] - k[j]).norm();
                let before = (k[j] - k[j - 1]).norm();
                let after = (k[j + 2] - k[j + 1]).norm();
                assert!(
                    step <= 3.0 * before.max(after) + 1e-9,
                    "{name}: branch {i} jumps at t={}: {step} vs {before}, {after}",
                    sol.t[j]
                );
            }
        }
    }
}

#[test]
fn grid_roots_are_polished_to_machine_precision() {
    // Backward error: each root k is an exact root of F with coefficients moved by
    // |F(k)| / Σ|a_j||k|^j relatively. Horner's own rounding is ~2n ε of that sum,
    // so a root polished to the last bit gives ≤ 2n ε; 16 ε (n ≤ 4) leaves a factor
    // of two. A Newton run stopped one step early leaves ~1e-10 or more.
    use num_complex::Complex64 as C64;
    let mut checked = 0usize;
    for name in [
        "table1-2dof-u",
        "table1-2dof-w",
        "table1-3dof-u-mw1",
        "table1-3dof-u-mw2",
        "table1-3dof-theta-mw1",
    ] {
        let sol = solve(&shipped(name)).expect("solves");
        for (j, (coef, roots)) in sol.coefficients.iter().zip(&sol.roots).enumerate() {
            let (Some(a), Some(r)) = (coef, roots) else {
                continue;
            };
            for &k in r.iter() {
                let (mut p, mut scale) = (C64::new(1.0, 0.0), 1.0);
                for &aj in a.iter().rev() {
                    p = p * k + aj;
                    scale = scale * k.norm() + aj.abs();
                }
                let backward = p.norm() / scale;
                assert!(
                    backward <= 16.0 * f64::EPSILON,
                    "{name} t={}: root {k} has backward error {backward:.1e}",
                    sol.t[j]
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 30_000, "only {checked} roots checked");
}

#[test]
fn composite_follows_the_two_dof_cases_to_a_few_per_cent() {
    for name in ["table1-2dof-u", "table1-2dof-theta"] {
        let sol = solve(&shipped(name)).expect("solves");
        let e = relative_rms_error(&sol.responses.composite, &sol.responses.exact).unwrap();
        assert!(e < 0.03, "{name}: composite RMS error {e}");
        let g1 = relative_rms_error(&sol.responses.composite_gamma1, &sol.responses.exact).unwrap();
        assert!(g1 > e, "γ of Eq. 2.13 must improve on γ = 1 ({g1} vs {e})");
    }
}

#[test]
fn singular_start_is_a_clear_error() {
    let mut s = shipped("table1-3dof-u-mw1");
    s.time.start = 0.0;
    match solve(&s) {
        Err(e @ AnalysisError::SingularAtStart { t, det_rel, .. }) => {
            assert_eq!(t, 0.0);
            // M_w = 0 at V = 0: det O vanishes there exactly, and the message says how
            // singular O is and what to do instead
            assert!(det_rel < decouple::SINGULAR_REL_DET, "det_rel {det_rel}");
            let m = e.to_string();
            assert!(
                m.contains("Hadamard bound") && m.contains("initial.state"),
                "{m}"
            );
        }
        other => panic!("expected SingularAtStart, got {other:?}"),
    }
    // the state form needs no O⁻¹: the same start solves, without approximations
    s.initial = InitialCondition::State([0.0, 1.0, 0.0, 0.0]);
    let sol = solve(&s).expect("the state form solves from a singular start");
    assert!(every(&sol.responses.exact).iter().all(|y| y.is_finite()));
    assert!(
        warns(&sol, "time.start = 0 s is a singular point"),
        "{:?}",
        sol.warnings
    );
    // the start is a singular point (export.md's example lists 0.0), and so is the
    // zero of −0.2 + 0.0175 t (Eq. 4.26's p_4 factor), t = 80/7
    let ts: Vec<f64> = sol.singular_points.iter().map(|p| p.t).collect();
    assert_eq!(ts.len(), 2, "{ts:?}");
    assert_eq!(ts[0], 0.0);
    assert!((ts[1] - 80.0 / 7.0).abs() < 1e-9, "{ts:?}");
    // ∫_start k dt does not exist from t_s (the pole branch's diverges): no clocks;
    // `bridged` starts from the state and re-fixes its constants at its first
    // window's far edge, where it reads the clocks as differences (it had been null
    // from there, 47 % of the window: RMS now 4.6e-4)
    assert!(sol.clocks.iter().all(|r| r.iter().all(Option::is_none)));
    let nulls = sol.responses.bridged.iter().filter(|y| y.is_none()).count();
    assert!(nulls <= 3, "bridged null at {nulls} samples");
    let e = relative_rms_error(&sol.responses.bridged, &sol.responses.exact).expect("an error");
    assert!(e <= 0.05, "bridged RMS error {e:.3e}");
}

/// From hover (V = 0 and Z_u = 0 at t = 0) the 3-DOF w equation's first two rows
/// c₀ = e_w and c₁ = (Z_u, Z_w, 0, V) are parallel: det O is exactly zero, the
/// elimination meets a zero pivot, and det O / Hadamard's bound came out NaN — a
/// message that said "|det O| is NaN of its Hadamard bound", and a singular point
/// the sign-change scan missed. Both now see the 0.
/// Table 1's M_u = 0.015 − 0.0001 V vanishes at the paper's cruise speed V = 150
/// ft/s, and the 2-DOF θ equation's det O is a multiple of M_u (θ couples to the
/// rest only through M_u u): every 2-DOF θ back-transition that starts from 150 ft/s
/// is singular at its start. Its output initial conditions are refused with the way
/// out (initial.state, or a later start), which then solve.
#[test]
fn a_two_dof_theta_back_transition_from_cruise_is_singular_at_its_start() {
    let mut s = shipped("table1-2dof-theta");
    s.model.law = VelocityLaw::Linear {
        v0: 150.0,
        accel: -2.5,
    };
    s.time.start = 0.0;
    match solve(&s) {
        Err(e @ AnalysisError::SingularAtStart { t, .. }) => {
            assert_eq!(t, 0.0);
            assert!(e.to_string().contains("initial.state"), "{e}");
        }
        other => panic!("expected SingularAtStart, got {other:?}"),
    }
    let mut state = s.clone();
    state.initial = InitialCondition::State([1.0, 0.0, 0.0, 0.0]);
    assert!(solve(&state).is_ok());
    let mut later = s;
    later.time.start = 0.5;
    assert!(solve(&later).is_ok());
}

#[test]
fn an_exactly_singular_start_is_a_zero_not_a_nan() {
    let mut s = scenario(
        Dof::Three,
        Output::W,
        PAPER_LAW,
        Scenario::table1_derivatives(false),
        (0.0, 30.0, 1501),
        InitialCondition::Output(vec![0.0, 1.0, 0.0, 0.0]),
    );
    let dec = Decoupler::new(&s.model, s.output);
    assert_eq!(dec.det_rel(0.0), 0.0);
    let e = solve(&s).expect_err("the output form cannot be mapped at a singular start");
    let m = e.to_string();
    assert!(!m.contains("NaN") && m.contains("0.0e0"), "{m}");
    s.initial = InitialCondition::State([0.0, 1.0, 0.0, 0.0]);
    let sol = solve(&s).expect("the state form solves");
    let ts: Vec<f64> = sol.singular_points.iter().map(|p| p.t).collect();
    assert_eq!(ts, [0.0]);
    // the same instant as the last sample of a window that ends there (Z_u without
    // its pole at V = −10, which the schedule now reaches)
    s.model
        .derivatives
        .set(Derivative::Zu, Rational::polynomial(vec![0.0, -0.025]));
    s.time = TimeGrid {
        start: -3.0,
        end: 0.0,
        samples: 301,
    };
    let sol = solve(&s).expect("solves up to the singular point");
    let ts: Vec<f64> = sol.singular_points.iter().map(|p| p.t).collect();
    assert_eq!(ts, [0.0]);
}

/// A singular point exactly on a grid sample: M_w = (V/150)(0.02 − 0.02 V/75) is zero
/// at V = 75, t = 10 s, which the 601-sample grid on [1, 61] hits (t_90 = 10 exactly).
/// The clocks' log term ρ ln|t − t_s| was ±∞ on the two intervals that meet there,
/// and the approximations were null from t_s on (509 samples). Now the running sum
/// stays finite and must agree, at the common end t = 61, with the 602-sample grid
/// that misses t_s: clocks to 1e-8 relative (each grid's quadrature is good to
/// ~1e-9, test `clocks_match_a_closed_form`), the composite to 1e-6 of max |exact|.
#[test]
fn a_singular_point_on_a_grid_sample_is_carried_through() {
    let mut d = Scenario::table1_derivatives(true);
    d.set(
        Derivative::Mw,
        Rational::polynomial(vec![0.0, 0.02 / 150.0, -0.02 / 150.0 / 75.0]),
    );
    let solve_on = |samples: usize| {
        let s = scenario(
            Dof::Three,
            Output::U,
            PAPER_LAW,
            d.clone(),
            (1.0, 61.0, samples),
            InitialCondition::State([1.0, 0.0, 0.0, 0.0]),
        );
        solve(&s).expect("solves")
    };
    let (on, off) = (solve_on(601), solve_on(602));
    assert_eq!(on.t[90], 10.0);
    for sol in [&on, &off] {
        let ts: Vec<f64> = sol.singular_points.iter().map(|p| p.t).collect();
        assert_eq!(ts.len(), 1, "{ts:?}");
        assert!((ts[0] - 10.0).abs() < 1e-9, "{ts:?}");
        assert!(!warns(sol, "could not be carried"), "{:?}", sol.warnings);
    }
    // the pole branch's clock is infinite at t_s itself: null there, finite around
    let pole = on.singular_points[0].branch;
    assert!(on.clocks[90][pole].is_none());
    assert!(on.clocks[89][pole].is_some() && on.clocks[91][pole].is_some());
    let (a, b) = (on.clocks.last().unwrap(), off.clocks.last().unwrap());
    for i in 0..4 {
        let (x, y) = (
            a[i].expect("clock at the end"),
            b[i].expect("clock at the end"),
        );
        assert!((x - y).norm() <= 1e-8 * y.norm(), "branch {i}: {x} vs {y}");
    }
    let scale = exact_peak(&off);
    let (x, y) = (
        on.responses
            .composite
            .last()
            .unwrap()
            .expect("composite at the end"),
        off.responses
            .composite
            .last()
            .unwrap()
            .expect("composite at the end"),
    );
    assert!((x - y).abs() <= 1e-6 * scale, "{x} vs {y}");
}

/// A singular point within rounding of a grid sample (an unseen grid of the 3-DOF u
/// case: t_1000 = 11.428571428571429 on [1, 21.857142857142858] with 2001 samples,
/// t_s located two rounding steps below it). The decoupling refuses that sample, so
/// it had no roots, and the clock of every branch was unset from there to the end
/// (the approximations null at 1002 samples). Now t_s is put on the refused sample:
/// nulls only next to it, and at the common end the approximations agree with the
/// 2000-sample grid that misses t_s (to 1e-9 of max |exact|; measured 9e-13).
#[test]
fn a_singular_point_within_rounding_of_a_sample_is_put_on_it() {
    let text = shipped_text(
        "table1-3dof-u-mw1",
        &[
            ("end = 60.0", "end = 21.857142857142858"),
            ("samples = 2001", "samples = SAMPLES"),
        ],
    );
    let (on, off) = (solve_text(&text, 2001), solve_text(&text, 2000));
    assert!(on.coefficients[1000].is_none(), "the sample is not refused");
    let ts: Vec<f64> = on.singular_points.iter().map(|p| p.t).collect();
    assert_eq!(ts, [on.t[1000]]);
    assert!(!warns(&on, "could not be carried"), "{:?}", on.warnings);
    let scale = exact_peak(&off);
    for (name, a, b) in [
        ("fast", &on.responses.fast, &off.responses.fast),
        (
            "composite",
            &on.responses.composite,
            &off.responses.composite,
        ),
    ] {
        let nulls = a.iter().filter(|y| y.is_none()).count();
        assert!(nulls <= 5, "{name}: {nulls} nulls");
        let (x, y) = (
            a.last().unwrap().expect("at the end"),
            b.last().unwrap().expect("at the end"),
        );
        assert!((x - y).abs() <= 1e-9 * scale, "{name}: {x} vs {y}");
    }
}

/// A transition point on a grid sample, and one on time.end (an unseen 2-DOF u case,
/// t_c = 46.901143 s from a quick hyperbolic law; the grids put a sample within
/// rounding of it). On the sample, (∂F/∂k)^{−1/2} made the composite 1.4e3× max
/// |exact| there; at the end, the scan saw no change of realness over the last step,
/// so the point went unreported and the bridged response had no window: 32× max
/// |exact| off. Now the sample on the double root is null in the composite and γ = 1
/// sums, and the point at the end is reported and bridged.
#[test]
fn a_transition_point_on_a_sample_or_on_time_end_is_held() {
    let text = shipped_text(
        "table1-2dof-u",
        &[
            ("start = 0.0", "start = 40.0"),
            ("end = 60.0", "end = END"),
            ("t_half = 10.0", "t_half = 0.5"),
        ],
    );
    let tc = 46.90114306151756;
    for (end, on) in [(53.80228612303512, 1000), (tc, 2000)] {
        let sol = solve_text(&text.replace("END", &end.to_string()), 2001);
        assert!((sol.t[on] - tc).abs() < 1e-12, "sample {on}: {}", sol.t[on]);
        let found: Vec<f64> = sol.transition_points.iter().map(|p| p.t).collect();
        assert!(
            found.len() == 1 && (found[0] - tc).abs() < 1e-6,
            "end {end}: {found:?}"
        );
        let scale = exact_peak(&sol);
        assert!(sol.responses.composite[on].is_none(), "end {end}");
        assert!(sol.responses.composite_gamma1[on].is_none(), "end {end}");
        let spike = sol
            .responses
            .composite
            .iter()
            .flatten()
            .fold(0.0f64, |m, y| m.max(y.abs()));
        assert!(spike <= 10.0 * scale, "end {end}: {spike} vs {scale}");
        let off = bridged_off(&sol);
        assert!(off <= 1e-6 * scale, "end {end}: bridged {off} off");
    }
}

/// Coefficients far beyond any aircraft (M_u = 1e150, an absurd slider value): the
/// matrix exponential of the frozen approximation did not return (the program hung
/// in its squaring loop). Now the frozen approximation is null with a warning that
/// says why, and the rest is solved.
#[test]
fn absurd_coefficients_leave_the_frozen_approximation_null_without_hanging() {
    let text = shipped_text(
        "table1-2dof-u",
        &[
            (
                "M_u = { num = [0.015, -0.0001] }",
                "M_u = { num = [1e150] }",
            ),
            ("samples = 2001", "samples = SAMPLES"),
        ],
    );
    let sol = solve_text(&text, 201);
    assert!(sol.responses.frozen.iter().all(Option::is_none));
    assert!(
        warns(&sol, "the frozen approximation is null"),
        "{:?}",
        sol.warnings
    );
}

/// A grid of 3 samples (an unseen 2-DOF w case: k = Z_w(V(t)), so τ = ∫ Z_w dt has a
/// closed form). The grid rules' error checks need neighbouring samples it does not
/// have, and the two 37.6 s intervals took the Hermite rule unchecked: τ came out
/// 3.2e-3 off. Grids this short are now integrated adaptively throughout (1e-12
/// relative to 1 + |τ|; measured 1.5e-14), and warned of as sparse.
#[test]
fn a_three_sample_grid_integrates_its_clocks_adaptively() {
    const TEXT: &str = r#"
name = "three samples"
dof = 2
output = "w"
[time]
start = 17.41
end = 92.603
samples = SAMPLES
[velocity]
law = "hyperbolic"
v0 = 15.535079219808
v1 = 171.71717287955252
t_half = 13.656516246323276
[derivatives]
X_u = { num = [-0.37044959774260033, -0.0001512255240964113] }
Z_w = { num = [-0.17694968413581355, -0.0028339013007118406] }
M_q = { num = [-0.06582954466971222, -0.0048031418203012665] }
M_u = { num = [0.01009768953432845, -0.00014848650951633326] }
[initial]
output = [-0.389434743241575]
"#;
    let (z0, z1) = (-0.17694968413581355, -0.0028339013007118406);
    let (v0, v1, th) = (15.535079219808, 171.71717287955252, 13.656516246323276);
    // ∫ z0 + z1 (v0 + (v1 − v0) t/(th + t)) dt, with ∫ t/(th + t) dt = t − th ln(th + t)
    let big = |t: f64| (z0 + z1 * v0) * t + z1 * (v1 - v0) * (t - th * (th + t).ln());
    let sol = solve_text(TEXT, 3);
    for (j, &t) in sol.t.iter().enumerate() {
        let tau = sol.clocks[j][0].expect("clock").re;
        let want = big(t) - big(17.41);
        assert!(
            (tau - want).abs() <= 1e-12 * (1.0 + want.abs()),
            "t = {t}: {tau} vs {want}"
        );
    }
    assert!(warns(&sol, "samples are far apart"), "{:?}", sol.warnings);
    // the count the warning suggests is enough for it to go away
    let w = sol
        .warnings
        .iter()
        .find(|w| w.contains("far apart"))
        .unwrap();
    let want: usize = w
        .rsplit("use at least ")
        .next()
        .and_then(|x| x.split(' ').next())
        .and_then(|x| x.parse().ok())
        .expect("a sample count");
    let enough = solve_text(TEXT, want);
    assert!(
        !warns(&enough, "far apart"),
        "{want} samples: {:?}",
        enough.warnings
    );
}

/// A derivative whose polynomial overflows f64 (X_u = 1e-3 Σ V^m to m = 49, about
/// 1e106 at V = 150, its time derivatives infinite): O's rows overflow, and det O /
/// Hadamard's bound came out 0 there, read as a singular point on every sample from
/// 0.96 s on (1969, each with residue 0). Now no singular point is made of it, and a
/// warning says the model overflows from where it does.
#[test]
fn an_overflowing_model_is_warned_of_not_made_singular_points() {
    let terms = vec!["1e-3"; 50].join(", ");
    let x_u = format!("X_u = {{ num = [{terms}] }}");
    let text = shipped_text(
        "table1-2dof-u",
        &[
            ("X_u = { num = [-0.2] }", &x_u),
            ("samples = 2001", "samples = 401"),
        ],
    );
    let sc = Scenario::from_toml_str(&text, "case.toml").expect("valid");
    let sol = solve(&sc).expect("solves");
    assert!(
        sol.singular_points.is_empty(),
        "{:?}",
        sol.singular_points.len()
    );
    assert!(
        warns(&sol, "the model overflows at t ="),
        "{:?}",
        sol.warnings
    );
}

/// The 3-DOF u case on 2 and 3 samples (h = 59 s and 29.5 s, t_s = 11.43 s): samples
/// within one step of a singular point are null, and on these grids that was every
/// sample, time.start too, with no word. The step in that rule is now at most 0.1 s,
/// and the sample at time.start is no longer taken for a transition point 15 s away:
/// every approximation starts at the initial value, and the grid is warned of.
#[test]
fn a_grid_of_two_or_three_samples_keeps_its_approximations() {
    let text = shipped_text(
        "table1-3dof-u-mw1",
        &[
            ("samples = 2001", "samples = SAMPLES"),
            (
                "output = [0.0, 1.0, 0.0, 0.0]",
                "output = [0.5, 1.0, 0.0, 0.0]",
            ),
        ],
    );
    for samples in [2, 3] {
        let sol = solve_text(&text, samples);
        let r = &sol.responses;
        for (name, y) in [
            ("fast", &r.fast),
            ("composite", &r.composite),
            ("composite_gamma1", &r.composite_gamma1),
        ] {
            assert!(
                y.iter().all(Option::is_some),
                "{samples} samples, {name}: {y:?}"
            );
            let y0 = y[0].unwrap();
            assert!(
                (y0 - 0.5).abs() < 1e-9,
                "{samples} samples, {name} at start: {y0}"
            );
        }
        assert!(warns(&sol, "samples are far apart"), "{:?}", sol.warnings);
    }
}

/// A window that ends 1e-3 s before a transition point (the unseen 2-DOF u case of
/// `a_transition_point_on_a_sample_or_on_time_end_is_held`): the point is outside the
/// window and not reported, but the window's last seconds are in its mixing zone,
/// where the composite was 6× max |exact| off and the bridged response with it (no
/// window to bridge). Now the point is bridged from inside: the bridged response
/// follows the exact one.
#[test]
fn a_transition_point_just_past_time_end_is_bridged() {
    let text = shipped_text(
        "table1-2dof-u",
        &[
            ("start = 0.0", "start = 40.0"),
            ("end = 60.0", "end = 46.90014306151756"),
            ("t_half = 10.0", "t_half = 0.5"),
        ],
    );
    let sol = solve_text(&text, 2001);
    assert!(sol.transition_points.is_empty());
    assert!(!sol.bridge_windows.is_empty());
    let scale = exact_peak(&sol);
    let off = bridged_off(&sol);
    assert!(off <= 1e-6 * scale, "bridged {off} off (scale {scale})");
}

/// Two singular points 6e-5 s apart, inside one 0.03 s step (M_w = 0.1000001 −
/// 0.002000001 V + 1e-5 V², zero at V = 100 and 100.0001): det O changes sign twice
/// between two samples, and they are found as one point with residue 2.02, which no
/// apparent singularity has. That is now said: a warning names the residue and asks
/// for more samples (a single pole's residue is an integer, so no shipped case warns).
#[test]
fn two_singular_points_inside_one_step_are_warned_of() {
    let text = shipped_text(
        "table1-3dof-u-mw1",
        &[(
            "M_w = { num = [0.0, 1.3333333333333333e-4, -1.6666666666666667e-6] }",
            "M_w = { num = [0.1000001, -0.002000001, 1e-5] }",
        )],
    );
    let sol = solve_text(&text, 2001);
    assert!(warns(&sol, "not an integer"), "{:?}", sol.warnings);
    let sol = solve_text(
        &text.replace("[0.1000001, -0.002000001, 1e-5]", "[0.1, -0.003, 1e-5]"),
        2001,
    );
    assert!(!warns(&sol, "not an integer"), "{:?}", sol.warnings);
}

#[test]
fn impulse_response_follows_the_exact_one() {
    // Eq. 4.27 against the scalar equation integrated from y = y' = 0, y'' = 1 at the
    // impulse time t_i = 10 s, over the next 30 s: the composite's few-per-cent
    // accuracy carries over (measured 1.5 %).
    let s = shipped("table1-2dof-u");
    let sol = solve(&s).expect("solves");
    let dec = Decoupler::new(&s.model, s.output);
    let i = sol.t.iter().position(|&t| t >= 10.0).unwrap();
    let obs: Vec<f64> = sol.t[i..].iter().copied().filter(|&t| t <= 40.0).collect();
    let mut exact = vec![0.0; obs.len()];
    ode::integrate(
        |t, z: &[f64; 3]| {
            let e = dec.at(t).expect("regular");
            [z[1], z[2], -(e.a[0] * z[0] + e.a[1] * z[1] + e.a[2] * z[2])]
        },
        sol.t[i],
        [0.0, 0.0, 1.0],
        &obs,
        exact::TOLERANCE,
        |j, z| exact[j] = z[0],
    )
    .expect("integrates");
    let approx: Vec<Option<f64>> = (0..obs.len())
        .map(|j| sol.impulse_response(i, i + j))
        .collect();
    let exact: Vec<Option<f64>> = exact.into_iter().map(Some).collect();
    let e = relative_rms_error(&approx, &exact).expect("finite");
    assert!(e < 0.05, "impulse response RMS error {e}");
    assert!(
        sol.impulse_response(i, i - 1).is_none(),
        "nothing before the impulse"
    );
}

/// An exact response that overflows inside the window: w' = 30 w, w = e^{30 t}, leaves
/// f64 at t = ln(f64::MAX)/30 ≈ 23.66 s. The solve still succeeds; the exact response
/// is e^{30 t} (to the integrator's 1e-8) up to where the integration stopped, null
/// from there on, and a warning says where.
#[test]
fn an_exact_response_that_blows_up_stops_with_a_warning() {
    let mut d = Derivatives::default();
    d.set(Derivative::Zw, Rational::constant(30.0));
    let s = scenario(
        Dof::Two,
        Output::W,
        VelocityLaw::Linear {
            v0: 10.0,
            accel: 1.0,
        },
        d,
        (0.0, 40.0, 801),
        InitialCondition::Output(vec![1.0]),
    );
    let sol = solve(&s).expect("a blow-up is not an error");
    let ex = &sol.responses.exact;
    let reached = ex.iter().take_while(|y| y.is_some()).count();
    assert!(
        ex[reached..].iter().all(Option::is_none),
        "null only from the stop on"
    );
    let t_overflow = f64::MAX.ln() / 30.0;
    let (t_last, t_null) = (sol.t[reached - 1], sol.t[reached]);
    assert!(
        t_last < t_overflow && t_null > 20.0,
        "stopped between {t_last} and {t_null}"
    );
    for (y, &t) in ex.iter().zip(&sol.t).take(reached) {
        let want = (30.0 * t).exp();
        assert!(
            (y.unwrap() - want).abs() <= 1e-8 * want,
            "t = {t}: {y:?} vs {want}"
        );
    }
    let warning = sol
        .warnings
        .iter()
        .find(|w| w.contains("exact response stops at t = "))
        .unwrap_or_else(|| panic!("no warning in {:?}", sol.warnings));
    let t_stop: f64 = warning["the exact response stops at t = ".len()..]
        .split(' ')
        .next()
        .and_then(|x| x.parse().ok())
        .expect("the warning gives the time");
    assert!(t_last <= t_stop && t_stop <= t_null, "{warning}");
    // the export writes null there, and the state stops with the output
    let v = crate::export::to_json(&sol);
    assert!(v["responses"]["exact"][reached].is_null());
    assert!(v["state"]["w"][reached].is_null() && v["state"]["w"][reached - 1].is_number());
}

/// Derivatives shaped like Table 1's: the given polynomials in V, and Z_u = z V/(10 + V).
fn table1_shaped(polynomials: &[(Derivative, &[f64])], z: f64) -> Derivatives {
    let mut d = Derivatives::default();
    for &(k, num) in polynomials {
        d.set(k, Rational::polynomial(num.to_vec()));
    }
    d.set(
        Derivative::Zu,
        Rational {
            num: vec![0.0, z],
            den: vec![10.0, 1.0],
        },
    );
    d
}

/// A transition in 0.1 s (V = 150 tanh(t / 0.05)): four transition points, two of
/// them 1.7e-3 s apart inside one 0.015 s grid step, and a singular point, all within
/// 0.25 s. Before that step was followed on finer steps, the grid saw three
/// transition points (one of them 2e-3 s off), the amplitude of one branch was lost
/// at the step and the composite was null for the rest of the window (1995 of 2001
/// samples). Now the four are found where a 1e-5 s grid finds them (to 1e-6 s) and
/// the composite is null only next to the singular point.
#[test]
fn a_quick_transition_s_amplitudes_are_carried_through_it() {
    use Derivative::*;
    let d = table1_shaped(
        &[
            (Xu, &[-0.2]),
            (Zw, &[-0.1, -0.004]),
            (Mq, &[-0.1, -0.0034]),
            (Mu, &[0.015, -0.0001]),
            (Mw, &[-0.005, 0.0, -6.6667e-7]),
        ],
        -0.25,
    );
    let case = |end: f64, samples: usize| {
        let s = scenario(
            Dof::Three,
            Output::Theta,
            VelocityLaw::Tanh {
                v0: 0.0,
                v1: 150.0,
                t_scale: 0.05,
            },
            d.clone(),
            (0.0, end, samples),
            InitialCondition::State([0.0, 0.0, 0.01, 0.0]),
        );
        solve(&s).expect("solves")
    };
    let sol = case(30.0, 2001);
    let fine = case(0.3, 30001);
    let times = |s: &Solution| -> Vec<f64> { s.transition_points.iter().map(|p| p.t).collect() };
    let (found, truth) = (times(&sol), times(&fine));
    assert_eq!(found.len(), 4, "{found:?}");
    assert_eq!(truth.len(), 4, "{truth:?}");
    for (a, b) in found.iter().zip(&truth) {
        assert!((a - b).abs() < 1e-6, "{found:?} against {truth:?}");
    }
    let h = sol.t[1] - sol.t[0];
    let ts = sol.singular_points[0].t;
    let unexplained = sol
        .t
        .iter()
        .zip(&sol.responses.composite)
        .filter(|(t, y)| y.is_none() && (*t - ts).abs() >= approx::singular_null_reach(h))
        .count();
    assert_eq!(unexplained, 0, "{:?}", sol.warnings);
    assert!(!warns(&sol, "could not be carried"), "{:?}", sol.warnings);
}

/// An amplitude that cannot be carried past some instant (removed here past 10 s, as
/// the quick transition above lost one before its grid step was resolved) makes the
/// sums that need it null from there, and a warning must say so, with where, why and
/// how many samples (it used to be silent). The shipped cases get no such warning.
#[test]
fn an_approximation_null_past_the_events_says_so() {
    let sc = shipped("table1-3dof-u-mw1");
    let dec = decouple::Decoupler::new(&sc.model, sc.output);
    let t = sc.time.times();
    let s = samples::Samples::compute(&dec, &t).expect("samples");
    let ev = events::find(&dec, &s, &t);
    let mut ig = clocks::integrate(&dec, &s, &ev, &t);
    let cut = t
        .iter()
        .position(|&x| x >= 10.0)
        .expect("10 s in the window");
    for row in &mut ig.ln_a[cut..] {
        row[1] = None;
    }
    let init = exact::initial_state(&sc, &dec).expect("initial state");
    let mut sol = Solution {
        t: t.clone(),
        ..Default::default()
    };
    approx::fill(&mut sol, &s, &ig, &ev, &init.y0, &dec);
    let h = t[1] - t[0];
    let ts = ev
        .singular_points()
        .next()
        .expect("a singular point")
        .point
        .t;
    let unexplained = t
        .iter()
        .zip(&sol.responses.composite)
        .filter(|(t, y)| y.is_none() && (*t - ts).abs() >= approx::singular_null_reach(h))
        .count();
    assert!(
        unexplained > 1000,
        "the cut left {unexplained} nulls of the composite"
    );
    let w = sol
        .warnings
        .iter()
        .find(|w| w.starts_with("the composite approximation is null at"))
        .unwrap_or_else(|| panic!("no warning in {:?}", sol.warnings));
    assert!(
        w.contains("amplitude of branch 1")
            && w.contains(&format!(
                "null at {unexplained} samples from t = {:.6} s",
                t[cut]
            )),
        "{w}"
    );
    // the fast sum needs no amplitude: null only next to the singular point
    assert!(
        t.iter()
            .zip(&sol.responses.fast)
            .all(|(t, y)| y.is_some() || (*t - ts).abs() < approx::singular_null_reach(h))
    );
    for name in [
        "table1-2dof-u",
        "table1-3dof-u-mw1",
        "table1-3dof-theta-mw1",
        "table1-3dof-u-mw1-caption20",
    ] {
        let sol = solve(&shipped(name)).expect("solves");
        assert!(
            !warns(&sol, "could not be carried"),
            "{name}: {:?}",
            sol.warnings
        );
    }
}

/// A 3-DOF w case whose pair (0, 2) turns complex at 0.85 s and real again at 2.90 s
/// (then a third transition at 5.96 s, singular points at 3.31 and 5.47 s). Which
/// branch continues which root through a transition was left to root matching at
/// the double root: the 801- and 3201-sample grids chose differently at 2.90 s, and
/// as the pair entered from two real roots with different clocks, the composite
/// differed between the grids by the size of the exact response. With the t + i0
/// rule (Im k > 0 on the complex side ⇔ the larger real root on the real side) the
/// grids agree: within 1e-3 of max |exact| at the shared samples (measured 4e-5,
/// the coarse grid's quadrature next to the events).
#[test]
fn transitions_are_oriented_the_same_on_every_grid() {
    let mut d = Derivatives::default();
    d.set(Derivative::Xu, Rational::constant(-0.2));
    d.set(Derivative::Zw, Rational::polynomial(vec![-0.08, -0.003]));
    d.set(
        Derivative::Zu,
        Rational {
            num: vec![0.0, -0.27],
            den: vec![10.0, 1.0],
        },
    );
    d.set(Derivative::Mq, Rational::polynomial(vec![-0.13, -0.0037]));
    d.set(Derivative::Mu, Rational::polynomial(vec![0.015, -0.000126]));
    d.set(
        Derivative::Mw,
        Rational::polynomial(vec![-0.005, 0.0, -0.015 / 22500.0]),
    );
    d.set(Derivative::Mwdot, Rational::constant(-0.0004));
    let solve_on = |samples: usize| {
        let s = scenario(
            Dof::Three,
            Output::W,
            VelocityLaw::Tanh {
                v0: 5.0,
                v1: 140.0,
                t_scale: 4.0,
            },
            d.clone(),
            (0.0, 45.0, samples),
            InitialCondition::State([-0.5, 0.0, 0.05, 0.0]),
        );
        solve(&s).expect("solves")
    };
    let (coarse, fine) = (solve_on(801), solve_on(3201));
    for sol in [&coarse, &fine] {
        assert_eq!(sol.transition_points.len(), 3);
        for tp in &sol.transition_points {
            let (a, b) = tp.branches;
            let j = sol.t.partition_point(|&t| t < tp.t);
            let (before, after) = (sol.roots[j - 1].unwrap(), sol.roots[j].unwrap());
            let (re_side, im_side) = if before[a].im == 0.0 {
                (before, after)
            } else {
                (after, before)
            };
            let larger = if re_side[a].re >= re_side[b].re { a } else { b };
            let upper = if im_side[a].im > 0.0 { a } else { b };
            assert_eq!(larger, upper, "transition at {}", tp.t);
        }
    }
    let scale = exact_peak(&fine);
    let mut worst = 0.0f64;
    for (j, y) in coarse.responses.composite.iter().enumerate() {
        if let (Some(x), Some(z)) = (y, fine.responses.composite[4 * j]) {
            worst = worst.max((x - z).abs() / scale);
        }
    }
    assert!(
        worst <= 1e-3,
        "the grids' composites differ by {worst} of max |exact|"
    );
}

/// Table 1's 3-DOF u case (M_w row (i)) on [start, end] with `samples`, from the
/// state (1, 0, 0, 0) (the output form is singular near t = 0).
fn mw1_on(start: f64, end: f64, samples: usize) -> Solution {
    let mut s = shipped("table1-3dof-u-mw1");
    s.time = TimeGrid {
        start,
        end,
        samples,
    };
    s.initial = InitialCondition::State([1.0, 0.0, 0.0, 0.0]);
    solve(&s).expect("solves")
}

/// The largest |τ_coarse − τ_fine| / max(1, |τ_fine|) over the coarse grid's samples
/// (the fine grid has m× the steps on the same window, so sample j is its sample
/// mj), and where.
fn clock_disagreement(coarse: &Solution, fine: &Solution) -> (f64, f64) {
    grid_disagreement(coarse, fine, |s| &s.clocks, 0.0)
}

/// The largest |x_coarse − x_fine| / max(1, |x_fine|) of one per-branch quantity
/// over the coarse grid's samples (nested grids) more than `skip` of its steps from
/// every event of the fine grid, and where.
fn grid_disagreement(
    coarse: &Solution,
    fine: &Solution,
    rows: fn(&Solution) -> &Vec<Row<Option<num_complex::Complex64>>>,
    skip: f64,
) -> (f64, f64) {
    let m = (fine.len() - 1) / (coarse.len() - 1);
    assert_eq!(m * (coarse.len() - 1), fine.len() - 1, "nested grids");
    let h = coarse.t[1] - coarse.t[0];
    let events: Vec<f64> = fine
        .transition_points
        .iter()
        .map(|p| p.t)
        .chain(fine.singular_points.iter().map(|p| p.t))
        .collect();
    let mut worst = (0.0f64, 0.0);
    for (j, row) in rows(coarse).iter().enumerate() {
        if events.iter().any(|&e| (coarse.t[j] - e).abs() < skip * h) {
            continue;
        }
        for (c, x) in row.iter().enumerate() {
            if let (Some(x), Some(y)) = (x, rows(fine)[m * j][c]) {
                let e = (x - y).norm() / y.norm().max(1.0);
                if e > worst.0 {
                    worst = (e, coarse.t[j]);
                }
            }
        }
    }
    worst
}

/// The case from 0.2 s, 0.2 s after its singular point at t = 0, on a coarse
/// 0.075 s grid: the pole branch falls from 4.6 to 1.9 over the first steps, which
/// the grid's Hermite rule does not resolve (its clock was 1.5e-4 off a 4× finer
/// grid's, and stayed off). Where the rule's estimated error is above `HERMITE_TOL`
/// the interval is now integrated by Gauss–Legendre at solved nodes: the grids agree
/// to 1e-6 relative (measured 5e-8; the fine grid's own error is below 1e-9).
#[test]
fn an_unresolved_root_is_integrated_at_solved_nodes() {
    let (coarse, fine) = (mw1_on(0.2, 30.2, 401), mw1_on(0.2, 30.2, 1601));
    let (e, t) = clock_disagreement(&coarse, &fine);
    assert!(e <= 1e-6, "clocks differ by {e:.2e} at t = {t}");
}

/// A quick tanh transition (V = 5 → 150 ft/s, t_scale 2 s) seen through the 3-DOF w
/// equation: two roots pass within ~0.1 of each other at t ≈ 1.18 s (a complex
/// turning point 0.014 s off the real axis), inside one step of a 0.074 s grid. One
/// 5-point Gauss rule over that interval left the clocks 6.8e-6 off a 4× finer
/// grid's; bisecting where the halves disagree brings it to 8.4e-9 against a 16×
/// finer grid (bound: the issue's 1e-8 relative). (A 4× finer grid is itself
/// 1.3e-8 off: each of its regular intervals is held to `HERMITE_TOL`, 2e-9, and a
/// few next to the near-miss come close to it.) The interval lies in the window of
/// the pair's own transition point, 0.8 s later, where the cubic of (k_a − k_b)²
/// finds it.
#[test]
fn a_near_miss_inside_one_step_is_integrated_adaptively() {
    let on = |samples: usize| {
        let mut s = shipped("table1-3dof-u-mw1");
        s.output = Output::W;
        s.model.law = VelocityLaw::Tanh {
            v0: 5.0,
            v1: 150.0,
            t_scale: 2.0,
        };
        s.time = TimeGrid {
            start: 1.0,
            end: 60.0,
            samples,
        };
        s.initial = InitialCondition::State([1.0, 0.5, 0.01, 0.0]);
        solve(&s).expect("solves")
    };
    let (coarse, fine) = (on(801), on(12801));
    let (e, t) = clock_disagreement(&coarse, &fine);
    assert!(e <= CLOCK_REL, "clocks differ by {e:.2e} at t = {t}");
}

/// Table 1's 3-DOF θ equation on a quick tanh schedule (V = 150 tanh t ft/s): two
/// roots pass 0.011 s off the real axis at t ≈ 0.683 s, 0.72 steps of a 0.015 s grid,
/// inside the window of the singular point at 0.327 s. The window's fixed rule
/// there left the clocks 2.0e-7 off an 8× finer grid's; the interval, found by the
/// cubic of (k_a − k_b)², is now bisected on the integrands less their pole parts:
/// bound 1e-7, measured 4.9e-8, all of it from the first interval (a complex pair
/// that turns fast towards its transition point 0.072 s after the start; the window
/// rule there is 4.4e-8 off, the rest of the grid within 1e-8).
#[test]
fn a_near_miss_inside_a_singular_points_window_is_integrated_adaptively() {
    let on = |samples: usize| {
        let mut s = shipped("table1-3dof-theta-mw1");
        s.model.law = VelocityLaw::Tanh {
            v0: 0.0,
            v1: 150.0,
            t_scale: 1.0,
        };
        s.time = TimeGrid {
            start: 0.0,
            end: 3.0,
            samples,
        };
        s.initial = InitialCondition::Output(vec![0.0, 1.0, 0.0, 0.0]);
        solve(&s).expect("solves")
    };
    let (coarse, fine) = (on(201), on(1601));
    assert_eq!(
        coarse.singular_points.len(),
        2,
        "{:?}",
        coarse.singular_points
    );
    let (e, t) = clock_disagreement(&coarse, &fine);
    assert!(e <= 1e-7, "clocks differ by {e:.2e} at t = {t}");
}

/// Table 1's 3-DOF θ case on a 0.6 s grid (101 samples): the windows of the
/// transition point at 3.15 s and the singular point at 4.23 s overlap, and the
/// interval ending 0.03 s before the pole (k = −36 there) had been integrated as
/// part of the transition's window, the pole not taken out: the clocks were 1.6e-2
/// off a 4× finer grid's. The nearer event's window now decides: 5.6e-7 (bound
/// 1e-5; h⁴ of the grid rules at this step leaves ~1e-7 elsewhere).
#[test]
fn overlapping_event_windows_take_the_nearer_event() {
    let on = |samples: usize| {
        let mut s = shipped("table1-3dof-theta-mw1");
        s.time.samples = samples;
        solve(&s).expect("solves")
    };
    let (coarse, fine) = (on(101), on(401));
    let (e, t) = clock_disagreement(&coarse, &fine);
    assert!(e <= 1e-5, "clocks differ by {e:.2e} at t = {t}");
}

/// The same case from 0.01 s, on 1001 samples (h ≈ 0.06 s): the singular point at
/// t = 0 lies a sixth of a step before the window, where no grid or Gauss rule
/// integrates k ~ ρ/t (the clocks were 9e-4 off a 4× finer grid's). A sign change
/// of det O within 24 steps beyond either end is now an event of the clocks, its
/// pole part integrated exactly as inside; it is not reported (only t = 80/7 is).
/// The grids agree to 1e-7 (measured 5e-9), and the composite exists from the
/// first sample.
#[test]
fn a_singular_point_just_before_the_window_is_taken_out() {
    let (coarse, fine) = (mw1_on(0.01, 60.0, 1001), mw1_on(0.01, 60.0, 4001));
    for sol in [&coarse, &fine] {
        let ts: Vec<f64> = sol.singular_points.iter().map(|p| p.t).collect();
        assert_eq!(ts.len(), 1, "{ts:?}");
        assert!((ts[0] - 80.0 / 7.0).abs() < 1e-9, "{ts:?}");
        assert!(sol.responses.composite[0].is_some());
    }
    let (e, t) = clock_disagreement(&coarse, &fine);
    assert!(e <= 1e-7, "clocks differ by {e:.2e} at t = {t}");
}

/// Back from forward flight (V = 150 → 0, tanh): the 2-DOF θ equation's det O is
/// M_u = 0.015 − 0.0001 V, zero at time.start to rounding (−1.7e-18), not exactly:
/// the first sample is refused and the singular point found at ~1e-15 s. The warning
/// must still say that time.start is a singular point (it said "no roots").
#[test]
fn a_start_singular_to_rounding_is_named_as_such() {
    let mut s = shipped("table1-2dof-theta");
    s.model.law = VelocityLaw::Tanh {
        v0: 150.0,
        v1: 0.0,
        t_scale: 15.0,
    };
    s.initial = InitialCondition::State([1.0, 0.0, 0.0, 0.0]);
    let sol = solve(&s).expect("solves");
    assert!(sol.coefficients[0].is_none());
    assert!(
        warns(&sol, "time.start = 0 s is a singular point"),
        "{:?}",
        sol.warnings
    );
    assert!(sol.singular_points.iter().any(|p| p.t.abs() < 1e-9));
}

/// Found by the property test once exact zeros were drawn: a 3-DOF u case whose
/// characteristic polynomial has the roots 0 and ~5e-15 throughout (M_u = Z_u = 0,
/// X_u = 0). Before the zero roots were split off it failed ("roots could not be
/// found"); after, the complex turning-point search ran for hours: root following
/// bisected to depth 12 against a zero separation, and η's adaptive quadrature never
/// agreed over a path whose labels swap. Both are bounded now; the scenario solves,
/// with the repeated-roots warning and without turning points.
#[test]
fn near_repeated_zero_roots_do_not_stall_the_turning_point_search() {
    let mut d = Derivatives::default();
    d.set(
        Derivative::Xw,
        Rational::polynomial(vec![0.0, 0.005408233726775647, -0.32632858158691375]),
    );
    d.set(
        Derivative::Zw,
        Rational::polynomial(vec![0.0, 0.0, 2.9919162680068895e-5]),
    );
    d.set(Derivative::Mw, Rational::constant(0.0046038734763415605));
    d.set(
        Derivative::Mq,
        Rational::polynomial(vec![
            -0.04036381944737311,
            0.592142573160304,
            -9.209562144741159e-5,
        ]),
    );
    let s = scenario(
        Dof::Three,
        Output::U,
        VelocityLaw::Linear {
            v0: 35.336170128014224,
            accel: 1.5429725895848312,
        },
        d,
        (4.774026622626588, 34.525818100592495, 181),
        InitialCondition::State([0.618, -0.264, -0.486, 0.844]),
    );
    let sol = solve(&s).expect("solves");
    assert!(sol.complex_turning_points.is_empty());
    assert!(
        warns(&sol, "repeated characteristic roots"),
        "{:?}",
        sol.warnings
    );
}

/// A window started at a transition point (Table 1's 3-DOF u case from t_c =
/// 16.3601237 s): the two roots at time.start are 4e-5 apart relative, the c_i's
/// Vandermonde system is ill-conditioned and the composite meaningless (it differed
/// by 92× max |exact| between two grids). A warning says so; the shipped cases,
/// which start away from their transition points, get none.
#[test]
fn a_window_started_at_a_transition_point_is_warned_about() {
    let sol = mw1_on(16.3601237, 46.3601237, 2001);
    let warning = sol
        .warnings
        .iter()
        .find(|w| w.contains("nearly coincide at time.start"))
        .unwrap_or_else(|| panic!("no warning in {:?}", sol.warnings));
    // the gap it names is the closest pair's among the exported roots at time.start
    let shown: f64 = warning
        .split("| = ")
        .nth(1)
        .and_then(|x| x.split(' ').next())
        .and_then(|x| x.parse().ok())
        .expect("the warning gives the gap");
    let r = sol.roots[0].expect("roots at time.start");
    let mut gap = f64::INFINITY;
    for i in 0..r.len() {
        for j in 0..i {
            gap = gap.min((r[i] - r[j]).norm() / r[i].norm().max(r[j].norm()).max(1.0));
        }
    }
    assert!(
        (shown - gap).abs() <= 0.05 * gap,
        "shown {shown}, roots give {gap}"
    );
    for name in super::fixtures::WITH_EVENTS {
        let sol = solve(&shipped(name)).expect("solves");
        assert!(
            !warns(&sol, "nearly coincide"),
            "{name}: {:?}",
            sol.warnings
        );
    }
}

/// The 3-DOF w case with the paper's schedule and M_q = −0.1 − c/((V − 60)² + 16)
/// (a resonance at V = 60 ± 4i ft/s), solved over (start, end, samples): its roots
/// cross the real axis in tight pairs near 6–7 s.
fn resonant_mq_w(c: f64) -> impl Fn(f64, f64, usize) -> Solution {
    resonant_mq(Output::W, c)
}

/// [`resonant_mq_w`] for any output.
fn resonant_mq(output: Output, c: f64) -> impl Fn(f64, f64, usize) -> Solution {
    let mut derivatives = shipped("table1-3dof-u-mw1").model.derivatives;
    *derivatives.get_mut(Derivative::Mq) = Rational {
        num: vec![-361.6 - c, 12.0, -0.1],
        den: vec![3616.0, -120.0, 1.0],
    };
    move |start: f64, end: f64, samples: usize| {
        let sc = scenario(
            Dof::Three,
            output,
            PAPER_LAW,
            derivatives.clone(),
            (start, end, samples),
            InitialCondition::Output(vec![0.0, 1.0, 0.0, 0.0]),
        );
        solve(&sc).expect("solves")
    }
}

/// Every time of `truth` has a transition point of `sol` within 1e-6 s (the issue's
/// bound; the refinement reaches ~1e-14 s).
fn assert_transitions_found(sol: &Solution, truth: &[f64]) {
    let found: Vec<f64> = sol.transition_points.iter().map(|p| p.t).collect();
    for &tc in truth {
        let nearest = found
            .iter()
            .map(|&x| (x - tc).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 1e-6, "{tc} found {nearest:.1e} s off: {found:?}");
    }
}

/// Two transition points 8.8e-4 s apart, in one step of a 0.03 s and of a 0.015 s
/// grid: a complex pair lands on the real axis at 6.8864 s and one of its roots
/// leaves it with a third at 6.8873 s (3-DOF w, the paper's schedule, M_q with a
/// resonance at V = 60 ± 4i ft/s). Across that step the realness pattern changes
/// without a conjugate pair on either side; before, each grid reported one
/// transition point at a grid sample (6.8705 s, 6.8853 s), missed the other, paired
/// different branches after it, and the two grids' clocks differed by 56. Now both
/// are found on either grid, to 1e-6 s of a 1e-4 s grid on which they lie apart (the
/// refinement reaches ~1e-14 s: the tolerance is the issue's), with the same
/// branches, clocks that agree between the grids to 1e-7 (9e-9 measured: the coarser
/// grid's quadrature error), and a warning that names them.
#[test]
fn two_transition_points_in_one_grid_step_are_both_found() {
    let case = resonant_mq_w(8.0);
    let fine = case(6.8, 7.1, 3001);
    let truth: Vec<f64> = fine.transition_points.iter().map(|p| p.t).collect();
    assert_eq!(truth.len(), 4, "fine grid: {truth:?}");
    // apart on the fine grid (h = 1e-4 s), within one step of the coarse ones
    assert!(truth[1] - truth[0] < 1e-3 && truth[1] - truth[0] > 2e-4);
    let coarse = [case(1.0, 60.0, 2001), case(1.0, 60.0, 4001)];
    for sol in &coarse {
        assert_transitions_found(sol, &truth[..2]);
        assert!(
            warns(sol, "6.886399 s and 6.887283 s"),
            "no warning: {:?}",
            sol.warnings
        );
    }
    let branches = |sol: &Solution| -> Vec<(usize, usize)> {
        sol.transition_points.iter().map(|p| p.branches).collect()
    };
    assert_eq!(branches(&coarse[0]), branches(&coarse[1]));
    let mut worst = 0.0f64;
    for (j, row) in coarse[0].clocks.iter().enumerate() {
        let other = &coarse[1].clocks[2 * j];
        for i in 0..coarse[0].order {
            if let (Some(Some(a)), Some(Some(b))) = (row.get(i).copied(), other.get(i).copied()) {
                worst = worst.max((a - b).norm() / a.norm().max(1.0));
            }
        }
    }
    assert!(
        worst < 1e-7,
        "clocks differ between the grids by {worst:.1e}"
    );
}

/// The clocks across that step. Each of its pieces is integrated in σ about the
/// transition point at one of its ends, with the roots half-way between the points
/// solved from the followed path; before, the step was integrated in σ about the
/// nearer point alone, the other's √ left inside a Gauss piece, and the clocks came
/// out 1e-5 off (relative) on every grid that keeps the two in one step. Here a
/// 0.01 s grid on [6.8, 7.1] against a 1e-4 s grid that separates them: agreement
/// to 1e-8 relative, the issue's quadrature bound (measured 2e-9; 1.45e-5 on the old
/// code).
#[test]
fn clocks_across_two_transition_points_in_one_step_match_a_grid_that_separates_them() {
    let case = resonant_mq_w(8.0);
    let (coarse, fine) = (case(6.8, 7.1, 31), case(6.8, 7.1, 3001));
    assert_eq!(coarse.transition_points.len(), fine.transition_points.len());
    let (e, t) = clock_disagreement(&coarse, &fine);
    assert!(e <= 1e-8, "clocks differ by {e:.2e} at t = {t}");
}

/// The same case on a 0.02 s grid whose last interval, [7.08, 7.1], starts 1.4
/// steps after the transition point at 7.0525 s, which is 0.059 s after another. Its
/// window had been cut to 1.3 steps on both sides (0.45 of the way to the other
/// point, also on the side where there is none), and the grid rules' check of the
/// last interval had no stencil: the Hermite rule took k ~ √(t − t_c) there and the
/// clocks ended 8.3e-7 off a 1e-4 s grid's. Each side of a window is now cut only by
/// an event on that side, and the last interval is checked by the mirrored
/// one-sided rule: bound 5e-8 (measured 1.8e-8, from the 0.02 s step that holds two
/// transition points).
#[test]
fn a_transition_point_just_before_the_grids_end_is_integrated_in_its_window() {
    let case = resonant_mq_w(8.0);
    let (coarse, fine) = (case(6.8, 7.1, 16), case(6.8, 7.1, 3001));
    let (e, t) = clock_disagreement(&coarse, &fine);
    assert!(e <= 5e-8, "clocks differ by {e:.2e} at t = {t}");
}

/// A complex pair that lands on the real axis at 6.6656 s and leaves it again at
/// 6.6783 s, both inside one 0.0295 s grid step (the resonant case with c = 1.343): the step's ends
/// show the same realness, so nothing at the samples tells, and both points had been
/// missed. The squared gap (k_a − k_b)² of the pair, analytic through both, dips
/// through zero between the samples; its cubic Hermite interpolant from the exact
/// k' says so, the step is followed on finer steps, and both points are found where
/// a 1e-4 s grid finds them (to 1e-6 s), with the warning.
#[test]
fn a_pair_that_turns_real_and_back_within_one_grid_step_is_found() {
    let case = resonant_mq_w(1.343);
    let truth: Vec<f64> = case(6.6, 6.75, 1501)
        .transition_points
        .iter()
        .map(|p| p.t)
        .collect();
    assert_eq!(truth.len(), 2, "fine grid: {truth:?}");
    let sol = case(1.0, 60.0, 2001);
    let h = sol.t[1] - sol.t[0];
    // one grid step holds both
    let step = |x: f64| ((x - sol.t[0]) / h).floor();
    assert_eq!(step(truth[0]), step(truth[1]), "{truth:?}");
    assert_transitions_found(&sol, &truth);
    assert!(
        warns(&sol, &format!("{:.6} s and {:.6} s", truth[0], truth[1])),
        "{:?}",
        sol.warnings
    );
}

/// A real root passes through a complex pair (a complex turning point 0.0033 s off
/// the axis at 24.959 s, η = 9e-6) on a 0.059 s grid. The roots move by about their
/// separation within the step, and the grid's matching swapped the real root with one
/// of the pair: the swap read as a transition point at 24.9667 s that no finer grid
/// has, and the branches after it were paired differently from a finer grid's. The
/// step's realness change is unclear (no conjugate pair on either side), so it is
/// followed on finer steps, which put the grid's branches back in order even though
/// the path holds no transition. The transition points are then those of a 20× finer
/// grid (to 1e-6 s), with no other.
#[test]
fn a_real_root_passing_a_complex_pair_is_not_a_transition_point() {
    let times = |s: &Solution| -> Vec<f64> { s.transition_points.iter().map(|p| p.t).collect() };
    let coarse = real_root_past_complex_pair(1001);
    let truth = times(&real_root_past_complex_pair(20001));
    assert_eq!(truth.len(), 4, "{truth:?}");
    assert_eq!(times(&coarse).len(), truth.len(), "{:?}", times(&coarse));
    assert_transitions_found(&coarse, &truth);
}

/// The case above on `samples`: 3-DOF w, V = 4t from t = 1 s to 60 s, a real root
/// passing a complex pair at t ≈ 24.96 s, 0.18 s before the pair's transition point.
fn real_root_past_complex_pair(samples: usize) -> Solution {
    use Derivative::*;
    let d = table1_shaped(
        &[
            (Xu, &[-0.11122903037321302]),
            (Zw, &[-0.14971365564510047, -0.002648496556847402]),
            (Mq, &[-0.05373187298005965, -0.0034767852247039833]),
            (Mu, &[0.016454289329934133, -0.00014733117420658457]),
            (Mw, &[0.0, 0.00012330267784806803, -1.0438296863929858e-06]),
        ],
        -0.15567130244948518,
    );
    let s = scenario(
        Dof::Three,
        Output::W,
        VelocityLaw::Linear {
            v0: 0.0,
            accel: 4.0,
        },
        d,
        (1.0, 60.0, samples),
        InitialCondition::Output(vec![0.0, 0.0, 0.0, 1.0]),
    );
    solve(&s).expect("solves")
}

/// The same near-miss seen by the clocks: it lies inside the window of the pair's
/// transition point (3 steps before it on a 0.059 s grid), where the fixed Gauss
/// rules in σ had no error control: the clocks were 7.4e-6 off a 4× finer grid's
/// from there on. The interval is now found by the cubic of (k_a − k_b)² and
/// bisected: 1.7e-8 against a 16× finer grid (whose own error is ~3e-9), bound 1e-7
/// against the 4× finer one.
#[test]
fn a_near_miss_inside_a_transition_window_is_integrated_adaptively() {
    let (coarse, fine) = (
        real_root_past_complex_pair(1001),
        real_root_past_complex_pair(4001),
    );
    let (e, t) = clock_disagreement(&coarse, &fine);
    assert!(e <= 1e-7, "clocks differ by {e:.2e} at t = {t}");
}

/// `d` on V = 2.5 t ft/s over [0, 60] s with `samples`, from y' = 1 (the others 0).
fn on_ramp(dof: Dof, output: Output, d: &Derivatives, samples: usize) -> Solution {
    let mut s = scenario(
        dof,
        output,
        VelocityLaw::Linear {
            v0: 0.0,
            accel: 2.5,
        },
        d.clone(),
        (0.0, 60.0, samples),
        InitialCondition::Output(vec![]),
    );
    let mut y0 = vec![0.0; s.order()];
    y0[1] = 1.0;
    s.initial = InitialCondition::Output(y0);
    solve(&s).expect("solves")
}

/// 2-DOF θ with M_u = 1e-6 (V − 75)², which touches zero at V = 75 ft/s (t = 30 s
/// on V = 2.5t): det O ∝ M_u has a double zero there and does not change sign. The
/// sign-change scan had found it only on a grid with a sample on t = 30 (1201
/// samples, 0.05 s), and on 1200 samples reported no singular point while the
/// coefficients blew up. Now both grids report it, refined on the sign of d det O/dt
/// to 1e-9 s of 30 (the issue's bound), with its residue 2 (an apparent
/// singularity: det O ~ (t − 30)²), and carry the approximations through it
/// (non-null but for the samples next to it).
#[test]
fn a_double_zero_of_det_o_is_a_singular_point_on_any_grid() {
    use Derivative::*;
    let mut d = Derivatives::default();
    d.set(Xu, Rational::constant(-0.2));
    d.set(Zw, Rational::polynomial(vec![-0.1, -0.004]));
    d.set(Mq, Rational::polynomial(vec![-0.1, -0.0034]));
    d.set(Mu, Rational::polynomial(vec![0.005625, -1.5e-4, 1e-6]));
    for samples in [1200, 1201] {
        let sol = on_ramp(Dof::Two, Output::Theta, &d, samples);
        let sp = &sol.singular_points;
        assert_eq!(sp.len(), 1, "{samples} samples: {sp:?}");
        assert!((sp[0].t - 30.0).abs() < 1e-9, "{samples} samples: {sp:?}");
        assert_eq!(sp[0].residue, 2.0, "{samples} samples: {sp:?}");
        let nulls = sol
            .responses
            .composite
            .iter()
            .filter(|y| y.is_none())
            .count();
        assert!(
            nulls <= 3,
            "{samples} samples: composite null at {nulls} samples"
        );
    }
}

/// 3-DOF θ with M_w = 0.002 − 4e-5 V, which crosses zero at V = 50 ft/s (t = 20 s):
/// det O has a triple zero there, and two roots pass through infinity as a
/// conjugate pair, k ≈ (1.5 ± 0.87i)/(t − 20) (complex exponents). That point had
/// been dropped (no offset within 0.01 h of it decoupled, so no residues were
/// measured) and, on a grid with no sample on it, the clocks carried across it with
/// only the real part of the pole taken out. Now it is reported on both grids, with
/// a warning that the approximations are not carried past it, and they are null
/// from there on both.
#[test]
fn a_singular_point_with_complex_exponents_stops_the_approximations_with_a_warning() {
    use Derivative::*;
    let mut d = Derivatives::default();
    d.set(Xu, Rational::polynomial(vec![-0.2, 0.002]));
    d.set(Zw, Rational::polynomial(vec![-0.1, -0.004]));
    d.set(Mq, Rational::polynomial(vec![0.05, -0.002]));
    d.set(Mu, Rational::polynomial(vec![0.01, -0.0002]));
    d.set(Zu, Rational::polynomial(vec![0.0, -0.02]));
    d.set(Mw, Rational::polynomial(vec![0.002, -4e-5]));
    for samples in [1200, 1201] {
        let sol = on_ramp(Dof::Three, Output::Theta, &d, samples);
        let sp = &sol.singular_points;
        assert_eq!(sp.len(), 1, "{samples} samples: {sp:?}");
        // a triple zero is flat: located to ~1e-4 s by its sign change
        assert!((sp[0].t - 20.0).abs() < 1e-3, "{samples} samples: {sp:?}");
        assert!(
            warns(&sol, "complex"),
            "{samples} samples: {:?}",
            sol.warnings
        );
        for (j, y) in sol.responses.composite.iter().enumerate() {
            let t = sol.t[j];
            if t > 20.1 {
                assert!(
                    y.is_none(),
                    "{samples} samples: composite at t = {t}: {y:?}"
                );
            } else if t < 19.9 {
                assert!(y.is_some(), "{samples} samples: composite null at t = {t}");
            }
        }
    }
}

/// 3-DOF u with X_w = 2 ft/s per ft/s and M_wdot = −2 − 0.002 V: after the
/// singular point at t = 1.2257 s the pole branch comes down from +∞ and passes a
/// small real root about 0.02 away within ~0.005 s; two real roots cannot pass each
/// other, so the pole branch settles near 0 and the small root becomes the fast one
/// (−251 at t = 30 s). Left to the chordal matching the two were joined the other way
/// on most grids (right on 401 and 2401 samples only), and the clocks differed by 5e3
/// between grids. Now the real roots keep their order from sample to sample where
/// no pole can pass, and the step that holds the pole is followed from both ends to
/// t_s ∓ δ: every grid from 401 to 4801 samples gives the same branches, and the
/// clocks of 1201 and 4801 samples agree to 1e-6 relative (measured 1.8e-7: the
/// near-miss is 0.1 of a 0.025 s step).
#[test]
fn a_pole_branch_passing_a_real_root_keeps_the_real_order_on_every_grid() {
    let on = |samples: usize| {
        let mut s = shipped("table1-3dof-u-mw1");
        s.model
            .derivatives
            .set(Derivative::Xw, Rational::constant(2.0));
        s.model
            .derivatives
            .set(Derivative::Mwdot, Rational::polynomial(vec![-2.0, -0.002]));
        s.model.derivatives.set(
            Derivative::Mw,
            Rational::polynomial(vec![-0.005, 0.0, -6.666666666666667e-07]),
        );
        s.time = TimeGrid {
            start: 0.5,
            end: 30.0,
            samples,
        };
        s.initial = InitialCondition::Output(vec![-1.0, 1.0, 0.0, 0.0]);
        solve(&s).expect("solves")
    };
    let fast_column = |sol: &Solution| -> usize {
        let last = sol
            .roots
            .last()
            .and_then(|r| r.as_ref())
            .expect("roots at the end");
        (0..sol.order)
            .min_by(|&a, &b| last[a].re.total_cmp(&last[b].re))
            .expect("a root")
    };
    let fine = on(4801);
    assert_eq!(fine.singular_points.len(), 1, "{:?}", fine.singular_points);
    let pole = fine.singular_points[0].branch;
    // the fast root at the end is not the pole branch
    assert_ne!(fast_column(&fine), pole);
    for samples in [401, 601, 801, 1201, 1601, 2401] {
        let sol = on(samples);
        assert_eq!(fast_column(&sol), fast_column(&fine), "{samples} samples");
    }
    let (e, t) = clock_disagreement(&on(1201), &fine);
    assert!(e <= 1e-6, "clocks differ by {e:.2e} at t = {t}");
}

/// [`grid_disagreement`] of the amplitudes A_i, away from the events (A blows up at
/// a transition point and has a pole or zero at a singular point).
fn amplitude_disagreement(coarse: &Solution, fine: &Solution) -> (f64, f64) {
    grid_disagreement(coarse, fine, |s| &s.amplitudes, 1.5)
}

/// Table 1's 3-DOF θ case on 81 and 101 samples (0.75 s, 0.6 s steps), where the
/// windows of its transition points at 1.13 s and 3.15 s end in intervals nearer its
/// singular point at 4.23 s. Those intervals carry ln A, not the pair's ln γ, and the
/// ln γ of the earlier window was left standing: the window of the pair's next
/// transition point (18.52 s) took it up 1.5 s before it, and the pair's amplitudes
/// came out −1.6 and −0.13 times a finer grid's from there on (agreement 3.0 and
/// 8.4). ln γ now lives only inside a window of its pair: the grids agree to 1e-3
/// (measured 6e-5 and 1.4e-5, the coarse grids' own error).
#[test]
fn a_pairs_ln_gamma_lives_only_inside_its_transition_windows() {
    let on = |samples: usize| {
        let mut s = shipped("table1-3dof-theta-mw1");
        s.time.samples = samples;
        solve(&s).expect("solves")
    };
    let fine = on(401);
    for samples in [81, 101] {
        let (e, t) = amplitude_disagreement(&on(samples), &fine);
        assert!(
            e <= 1e-3,
            "{samples} samples: amplitudes differ by {e:.2e} at t = {t}"
        );
    }
}

/// The same case from t = 0.5 s on 31 samples (1.98 s steps): the transition point
/// t_c = 3.1454 s and the singular point t_s = 4.2283 s share the step
/// [2.48, 4.47]. Read off the step's ends, the pair's orientation had compared the
/// real roots after the pole branch had wrapped through ∞ (two branches swapped from
/// there on: clocks 1.5 off a fine grid's) and t_c was not reported. The step is now
/// followed from both ends to t_s ∓ δ, t_c oriented and found on that path (to 1e-6 s
/// of a 0.1 s grid's), and the interval's clocks integrated in two parts, in σ about
/// t_c and in t about t_s, with the pole parts taken out: the clocks agree with a 20×
/// finer grid to 1e-4 (measured 3.3e-6; coarse-grid error) and the amplitudes to
/// 1e-2 (measured 2.8e-3).
#[test]
fn a_transition_point_in_a_singular_points_grid_step_is_found_and_integrated() {
    let on = |samples: usize| {
        let mut s = shipped("table1-3dof-theta-mw1");
        s.time = TimeGrid {
            start: 0.5,
            end: 60.0,
            samples,
        };
        s.initial = InitialCondition::State([0.0, -0.5, 0.01, 0.01]);
        solve(&s).expect("solves")
    };
    let (coarse, fine) = (on(31), on(601));
    assert_eq!(coarse.transition_points.len(), 3);
    assert_agrees_with_finer_grid(&coarse, &fine, 3, (1e-4, 1e-2));
}

/// The coarse grid finds the `count` transition points of the fine one (to 1e-6 s),
/// and its clocks and amplitudes agree with the fine grid's within `bounds`.
fn assert_agrees_with_finer_grid(
    coarse: &Solution,
    fine: &Solution,
    count: usize,
    bounds: (f64, f64),
) {
    let truth: Vec<f64> = fine.transition_points.iter().map(|p| p.t).collect();
    assert_eq!(truth.len(), count, "fine grid: {truth:?}");
    assert_transitions_found(coarse, &truth);
    let (e, t) = clock_disagreement(coarse, fine);
    assert!(e <= bounds.0, "clocks differ by {e:.2e} at t = {t}");
    let (e, t) = amplitude_disagreement(coarse, fine);
    assert!(e <= bounds.1, "amplitudes differ by {e:.2e} at t = {t}");
}

/// The case of [`real_root_past_complex_pair`] on 201 samples (0.295 s steps): the
/// complex pair passes the real root while complex and lands on the real axis below
/// it, at t_c = 25.137 s, 0.05 s before a sample. Read
/// off the step's ends, the real roots had been matched by distance (the passed root
/// took the nearer of the pair's new roots): the transition point was placed
/// 0.17 s early, two branches swapped from there on (clocks 1.4 off a 4× finer
/// grid's, amplitudes 27). A step with a transition point is now followed on finer
/// steps. Its interval is integrated adaptively in σ ([`clocks`]), and Ln F_k is
/// continued through the followed points (from the ends alone the turn of its
/// argument had gone to the wrong branch, and one amplitude changed sign). Bounds:
/// the transition points to 1e-6 s, the clocks to 1e-5 (measured 4e-7) and the
/// amplitudes to 1e-4 (measured 5.9e-6) of the finer grid's.
#[test]
fn a_pair_landing_next_to_the_root_it_passed_keeps_the_branches_of_a_finer_grid() {
    let on = real_root_past_complex_pair;
    assert_agrees_with_finer_grid(&on(201), &on(801), 4, (1e-5, 1e-4));
}

/// The two transition points 8.8e-4 s apart of the resonant M_q case (3-DOF w), in
/// one step of 0.01 s and of 0.15 s grids: the pieces of the step between them had
/// fixed 5-point rules in σ, which left the pairs' amplitudes 1e-5 off a grid that
/// separates them (0.3 s window, 31 samples) and 2e-3 off on the whole window
/// (401 samples against 1601). The pieces are now integrated adaptively: 4e-7 and
/// 1.5e-6 (bounds 2e-6 and 2e-5).
#[test]
fn amplitudes_across_two_transition_points_in_one_step_match_a_grid_that_separates_them() {
    let case = resonant_mq_w(8.0);
    for ((start, end), (n_coarse, n_fine), bound) in [
        ((6.8, 7.1), (31, 3001), 2e-6),
        ((1.0, 60.0), (401, 1601), 2e-5),
    ] {
        let (coarse, fine) = (case(start, end, n_coarse), case(start, end, n_fine));
        let (e, t) = amplitude_disagreement(&coarse, &fine);
        assert!(
            e <= bound,
            "{n_coarse} samples: amplitudes differ by {e:.2e} at t = {t}"
        );
    }
}

/// Table 1's 3-DOF θ case with X_u × 2.74447 (an unseen case; the product in f64:
/// the decimal −0.548894 puts the nodes elsewhere and misses it): its pair turns complex
/// at 6.55210 s and back at 6.55439 s, 2.3e-3 s apart in one 0.03 s step of 2001
/// samples. Bisecting the σ piece from the first point towards it, a node 3.7e-14 s
/// from t_c met the pair rounded into one real double root: ½ F_kt/F_k read 1.4e15
/// (it is ~5e7 i there), the pair's ln γ came out 272 too large, and the composite
/// 1e117 from 6.57 s on, on 2001 samples only (1001 and 3001 were right). A piece
/// whose nodes do not resolve the pair now keeps the estimate of the nodes that do:
/// the amplitudes agree with 4001 samples' to 1e-4 (measured 2.4e-6, at 21.6 s: the
/// grid's own error), and the composite stays within its other grids' 0.95 max |exact|.
#[test]
fn a_pair_rounded_into_one_root_at_a_node_does_not_enter_its_amplitude() {
    let on = |samples: usize| {
        let mut s = shipped("table1-3dof-theta-mw1");
        s.model
            .derivatives
            .set(Derivative::Xu, Rational::constant(-0.2 * 2.74447));
        s.time.samples = samples;
        solve(&s).expect("solves")
    };
    let (sol, fine) = (on(2001), on(4001));
    let close: Vec<f64> = sol.transition_points.iter().map(|p| p.t).collect();
    assert!(
        close.windows(2).any(|w| w[1] - w[0] < 3e-3),
        "two transition points within one step: {close:?}"
    );
    let (e, t) = amplitude_disagreement(&sol, &fine);
    assert!(e <= 1e-4, "amplitudes differ by {e:.2e} at t = {t}");
    let max = |v: &[Option<f64>]| v.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let ratio = max(&sol.responses.composite) / max(&sol.responses.exact);
    assert!(ratio < 1.0, "max |composite| / max |exact| = {ratio:.3e}");
}

/// Table 1's 3-DOF u case with M_w row (ii), its window moved so that a sample falls
/// on the transition point (t_c = 5.0758913 s, the 200th step of 0.025 s; an unseen
/// case). The σ piece from that sample, which is t_c, bisected into nodes where the
/// pair is rounded into one root, and the pair's amplitude was lost from there on:
/// the composite was null at 2200 of the 2401 samples (warned as "could not be
/// carried"). The piece now keeps the estimate of its resolved nodes: at most a
/// sample null next to t_c, and the composite within 1e-6 of max |exact| of the grid
/// moved by 1e-9 s (measured 2.4e-9).
#[test]
fn a_transition_point_on_a_sample_does_not_lose_the_pairs_amplitude() {
    let on = |shift: f64| {
        let mut s = shipped("table1-3dof-u-mw2");
        s.time = TimeGrid {
            start: 0.07589133104410628 + shift,
            end: 60.075891331044105 + shift,
            samples: 2401,
        };
        solve(&s).expect("solves")
    };
    let (sol, moved) = (on(0.0), on(1e-9));
    let tc = sol.transition_points[0].t;
    assert!(
        sol.t.iter().any(|&x| (x - tc).abs() < 1e-12),
        "t_c = {tc} on a sample"
    );
    let nulls = sol
        .responses
        .composite
        .iter()
        .filter(|x| x.is_none())
        .count();
    assert!(nulls <= 1, "composite null at {nulls} samples");
    let scale = sol
        .responses
        .exact
        .iter()
        .flatten()
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let worst = sol
        .responses
        .composite
        .iter()
        .zip(&moved.responses.composite)
        .filter_map(|(a, b)| Some((a.as_ref()? - b.as_ref()?).abs()))
        .fold(0.0f64, f64::max);
    assert!(
        worst <= 1e-6 * scale,
        "composite moves by {:.2e}",
        worst / scale
    );
}

/// Table 1's 3-DOF u case (i) started 1e-9 s before its singular point t_s = 80/7 s
/// (from the state; an unseen case). The first interval was cut at t_s into a piece
/// of 1e-9 s whose nodes lay where O is numerically singular, so it had no clocks,
/// and the fast and composite approximations were null at 1999 of 2001 samples,
/// `bridged` from the end of its window on (58 %, unwarned). That interval is now
/// integrated whole ([`clocks`]' `SPLIT_MIN`): the approximations are null only next
/// to t_s, `bridged` nowhere, and the errors are those of the same case started
/// 1e-6 s before t_s, whose piece was long enough (within 1e-3; measured < 1e-6).
#[test]
fn a_singular_point_a_hair_after_time_start_leaves_the_approximations_carried() {
    let on = |before: f64| {
        let mut s = shipped("table1-3dof-u-mw1");
        s.time.start = 80.0 / 7.0 - before;
        s.initial = InitialCondition::State([0.0, 1.0, 0.0, 0.0]);
        solve(&s).expect("solves")
    };
    let (hair, far) = (on(1e-9), on(1e-6));
    let ts = hair.singular_points[0].t;
    assert!(ts - hair.t[0] < 2e-9, "t_s = {ts}, start {}", hair.t[0]);
    let r = &hair.responses;
    for (name, v) in [
        ("fast", &r.fast),
        ("composite", &r.composite),
        ("composite_gamma1", &r.composite_gamma1),
        ("bridged", &r.bridged),
    ] {
        let nulls = v.iter().filter(|x| x.is_none()).count();
        assert!(nulls <= 3, "{name}: null at {nulls} samples");
    }
    let rms = |s: &Solution, v: &[Option<f64>]| {
        relative_rms_error(v, &s.responses.exact).expect("an error")
    };
    for (a, b) in [
        (&hair.responses.composite, &far.responses.composite),
        (&hair.responses.bridged, &far.responses.bridged),
    ] {
        let (ea, eb) = (rms(&hair, a), rms(&far, b));
        assert!((ea - eb).abs() <= 1e-3, "RMS error {ea:.5} against {eb:.5}");
    }
}

/// A pair that is complex for only part of one grid step, its two transition points
/// 0.1 s and 0.38 s apart, on the resonant M_q case: w on 241 samples (0.25 s steps:
/// (k_a − k_b)² fell from 0.15, and its cubic Hermite dipped only to 0.018, above
/// zero) and u on 61 samples (1 s steps: from 0.08 at a slope of −0.59 a step, and
/// the cubic, bent up by the far end, stayed at 0.05). Both pairs were missed. A dip
/// within a quarter of the smaller end value, or an end's tangent that reaches zero
/// inside the step, now has the step followed: every transition point of a 2001-sample
/// grid is found (to 1e-6 s), with no other.
#[test]
fn a_pair_complex_for_part_of_a_long_step_is_found() {
    for (output, samples) in [(Output::W, 241), (Output::U, 61)] {
        let case = resonant_mq(output, 8.0);
        let truth: Vec<f64> = case(1.0, 60.0, 2001)
            .transition_points
            .iter()
            .map(|p| p.t)
            .collect();
        let coarse = case(1.0, 60.0, samples);
        assert_eq!(
            coarse.transition_points.len(),
            truth.len(),
            "{output:?}: {truth:?}"
        );
        assert_transitions_found(&coarse, &truth);
    }
}

/// The resonant M_q case seen through θ on 61 samples (1 s steps): its transition
/// points at 6.93 s and 7.06 s lie just past a step over which F_k of the coalescing
/// pair turns by more than π. Read off the step's ends, Ln F_k went to the wrong
/// branch and the pair's amplitudes changed sign from there on (agreement with a 4×
/// finer grid 2.0). Such a step is now cut in eight for the continuation: 1e-2
/// (measured 2.5e-3, the coarse grid's own error).
#[test]
fn ln_fk_is_continued_inside_a_step_over_which_it_turns_far() {
    let case = resonant_mq(Output::Theta, 8.0);
    let (coarse, fine) = (case(1.0, 60.0, 61), case(1.0, 60.0, 241));
    let (e, t) = amplitude_disagreement(&coarse, &fine);
    assert!(e <= 1e-2, "amplitudes differ by {e:.2e} at t = {t}");
}

/// Table 1's 3-DOF θ case on 31 and 61 samples (2 s and 1 s steps): the transition
/// point t_c = 3.15 s lies in the step before the singular point t_s = 4.23 s, so the
/// interval that holds t_c (integrated in σ about it) lies in t_s's window too. Its
/// fixed σ rule had integrated the pole branch's k ~ ρ/(t − t_s) as it stands: the
/// clock was 6.2e-4 off a 601-sample grid's at t = 4 s, 0.23 s before t_s. Taking
/// t_s's pole parts out of the transition window's intervals brought it to 8e-6;
/// the interval is now also integrated adaptively, which alone meets the bound here
/// (the pole parts still come out of the fixed rules' intervals): 1e-5 (measured
/// 2.2e-6 and 1.3e-6).
#[test]
fn a_transition_window_next_to_a_singular_point_takes_its_pole_out() {
    let on = |samples: usize| {
        let mut s = shipped("table1-3dof-theta-mw1");
        s.time.samples = samples;
        solve(&s).expect("solves")
    };
    let fine = on(601);
    for samples in [31, 61] {
        let (e, t) = clock_disagreement(&on(samples), &fine);
        assert!(
            e <= 1e-5,
            "{samples} samples: clocks differ by {e:.2e} at t = {t}"
        );
    }
}

/// A shipped scenario's text with each `(line, replacement)` edit made (every line
/// must be there once), for the tests of unseen variants of the paper's cases.
fn shipped_text(name: &str, edits: &[(&str, &str)]) -> String {
    let path = format!(
        "{}/assets/scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut text = std::fs::read_to_string(path).expect("shipped scenario");
    for (line, with) in edits {
        assert_eq!(text.matches(line).count(), 1, "{name}: `{line}`");
        text = text.replacen(line, with, 1);
    }
    text
}

/// A near-miss of two real roots on an unseen 3-DOF θ case (linear law, M_ẇ set): the
/// complex turning point t* = 1.032 + 0.038i (η = 4e-4) lies 2.5 steps of its
/// 0.0148 s grid off the axis. There d ln A/dt ~ 1/F_k² peaks more sharply than k
/// bends, the test on k's resolution let the intervals pass, and the four-point rule
/// left the pair's amplitudes 7.1e-4 off the 2× finer grid's (from the near-miss
/// to the end; the coarser grids around it agreed better). The intervals whose ln A
/// is not resolved are now refined too: agreement 1e-5 (measured 5e-7).
#[test]
fn amplitudes_through_a_sharp_near_miss_of_two_roots_agree_with_a_finer_grid() {
    const TEXT: &str = r#"
name = "near-miss"
dof = 3
output = "theta"
[time]
start = 0.5
end = 6.4
samples = SAMPLES
[velocity]
law = "linear"
v0 = 13.448
accel = 2.392
[derivatives]
X_u = { num = [-0.1756383099346092] }
Z_w = { num = [-0.18203432079713866, -0.004788655532279347] }
Z_u = { num = [-0.033408389349860235] }
M_q = { num = [-0.129071830859355, -0.003109064301930582] }
M_u = { num = [0.028006116805211888, -0.0001683341328285835] }
M_w = { num = [0.0, 0.0001229731066844804, -1.925699922497115e-06] }
M_wdot = { num = [0.00068] }
[initial]
output = [0.0, 1.0, 0.0, 0.0]
"#;
    let on = |samples: usize| solve_text(TEXT, samples);
    let (coarse, fine) = (on(401), on(801));
    let near = coarse
        .complex_turning_points
        .iter()
        .find(|p| (p.t.re - 1.032).abs() < 1e-3)
        .expect("the near-miss is found");
    assert!(near.t.im < 0.04 && near.eta < 1e-3, "{near:?}");
    let (e, t) = amplitude_disagreement(&coarse, &fine);
    assert!(e <= 1e-5, "amplitudes differ by {e:.2e} at t = {t}");
}

/// An unseen 3-DOF u case whose transition point t_c = 0.541 s lies one 0.0398 s
/// step after time.start and whose singular point t_s = 0.920 s 9.5 steps after it:
/// the two windows meet between them, and the two intervals of t_c's window 5 steps
/// before t_s took the pole branch's k ~ ρ/(t − t_s) on the fixed rule, pole and
/// all. Its clock came out 3.6e-8 off a 4× finer grid's from there on; with the pole
/// parts of a singular point within a window's reach taken out there as well, the
/// grids agree to the clocks' 1e-8 (measured 4.8e-9).
#[test]
fn a_pole_next_to_a_transition_window_has_its_pole_parts_taken_out_there() {
    const TEXT: &str = r#"
name = "pole next to a transition window"
dof = 3
output = "u"
[time]
start = 0.5
end = 2.09
samples = SAMPLES
[velocity]
law = "hyperbolic"
v0 = 9.348
v1 = 177.170
t_half = 5.187
[derivatives]
X_u = { num = [-0.39036066127010827] }
Z_w = { num = [0.17765162285282352, -0.003482018508218331] }
Z_u = { num = [0.0, -0.30469525622005517], den = [12.911397705664793, 1.0] }
M_q = { num = [-0.23892501966277707, -0.007653750654677309] }
M_u = { num = [0.02253173239753591, -8.161039917902313e-05] }
M_w = { num = [0.0, 7.198463539790017e-05, -2.0790813056721316e-06] }
[initial]
output = [0.0, 1.0, 0.0, 0.0]
"#;
    let on = |samples: usize| solve_text(TEXT, samples);
    let (coarse, fine) = (on(41), on(161));
    assert_transitions_found(&coarse, &[0.541_293_094_539]);
    assert_eq!(coarse.singular_points.len(), 1);
    let (e, t) = clock_disagreement(&coarse, &fine);
    assert!(e <= 1e-8, "clocks differ by {e:.2e} at t = {t}");
}

/// An unseen 3-DOF u case (M_ẇ set) on 0.1 s steps: branches 0 and 2 nearly meet at
/// t* = 2.967 + 0.087i (η = 4e-3) while branch 2 heads for its pole at t_s = 3.850,
/// inside t_s's window. The window's check for a near-miss fitted no zero to the
/// interval (the pole branch bends away), the fixed rule took it, and branch 0's
/// amplitude came out 3.4e-4 off a 4× finer grid's from there on. The grid rules'
/// own checks now run on the window's branches that have no event of their own, and
/// this interval is refined: agreement 1e-5 (measured 5e-7; the clocks 4.7e-8 →
/// 3.8e-9).
#[test]
fn a_near_miss_with_a_pole_branch_inside_its_window_is_refined() {
    const TEXT: &str = r#"
name = "near-miss before a pole"
dof = 3
output = "u"
[time]
start = 0.0
end = 6.0
samples = SAMPLES
[velocity]
law = "hyperbolic"
v0 = 1.716
v1 = 105.564
t_half = 22.758
[derivatives]
X_u = { num = [-0.3337748806595149] }
Z_w = { num = [-0.15558603463621679, -0.005469194753857458] }
Z_u = { num = [0.0, -0.43186561761527875], den = [11.800570505395312, 1.0] }
M_q = { num = [-0.24561479831893182, -0.0077529090677400155] }
M_u = { num = [0.020703774982831807, -0.0002123675574806483] }
M_w = { num = [0.0, 7.473659930069557e-05, -3.838179479321148e-06] }
M_wdot = { num = [0.00071] }
[initial]
output = [0.0, 1.0, 0.0, 0.0]
"#;
    let on = |samples: usize| solve_text(TEXT, samples);
    let (coarse, fine) = (on(61), on(241));
    assert!(
        coarse
            .singular_points
            .iter()
            .any(|p| (p.t - 3.849_664).abs() < 1e-5),
        "{:?}",
        coarse.singular_points
    );
    let (e, t) = amplitude_disagreement(&coarse, &fine);
    assert!(e <= 1e-5, "amplitudes differ by {e:.2e} at t = {t}");
    let (e, t) = clock_disagreement(&coarse, &fine);
    assert!(e <= 1e-8, "clocks differ by {e:.2e} at t = {t}");
}

/// An unseen 3-DOF θ case whose near-miss t* = 1.116 + 0.031i (η = 9e-4) lies 8
/// steps of 0.0145 s after time.start: d ln A/dt rises steeply over the first
/// interval already, where the ln A check had no stencil (it wanted t_{j−1}) and the
/// one-sided rule went unchecked. The pair's amplitude came out 1.3e-5 off a 4×
/// finer grid's (the coarser grids of the same window agreed to 1e-9). The check
/// now takes the five samples nearest the interval at the grid's ends: 1e-6
/// (measured 3.4e-7).
#[test]
fn the_first_interval_has_its_ln_a_checked_too() {
    const TEXT: &str = r#"
name = "near-miss after the start"
dof = 3
output = "theta"
[time]
start = 1.0
end = 1.58
samples = SAMPLES
[velocity]
law = "linear"
v0 = 13.654
accel = 2.361
[derivatives]
X_u = { num = [-0.9312728284279302] }
Z_w = { num = [-0.2004153755246689, -0.0026570947004877707] }
Z_u = { num = [-0.04600417268579951] }
M_q = { num = [-0.25455327225747365, -0.005703418269237606] }
M_u = { num = [0.0604252108536847, -0.0003354787127513934] }
M_w = { num = [0.0, 0.00013802557663289395, -6.694003695520075e-06] }
[initial]
output = [0.0, 1.0, 0.0, 0.0]
"#;
    let on = |samples: usize| solve_text(TEXT, samples);
    let (coarse, fine) = (on(41), on(161));
    assert!(
        coarse
            .complex_turning_points
            .iter()
            .any(|p| (p.t.re - 1.1155).abs() < 1e-3 && p.t.im < 0.04),
        "{:?}",
        coarse.complex_turning_points
    );
    let (e, t) = amplitude_disagreement(&coarse, &fine);
    assert!(e <= 1e-6, "amplitudes differ by {e:.2e} at t = {t}");
}

/// A window far from t = 0 (an unseen 2-DOF u case at constant V = 80 ft/s, so that
/// moving the window changes nothing but the arithmetic). At 1e4 s the clocks agree
/// with the window at t = 0 to 1e-8 and nothing is said; at 1e8 s the times are
/// spaced 5e-7 of the step apart, the clocks and the exact response are off by more
/// than their 1e-8 tolerances (measured 4e-8 and 3e-8), and a warning says why.
#[test]
fn a_window_far_from_t_0_loses_precision_and_says_so() {
    let at = |start: &str, end: &str| {
        let text = shipped_text(
            "table1-2dof-u",
            &[
                ("start = 0.0", start),
                ("end = 60.0", end),
                ("v0 = 0.0", "v0 = 80.0"),
                ("v1 = 150.0", "v1 = 80.0"),
            ],
        );
        solve_text(&text, 2001)
    };
    let base = at("start = 0.0", "end = 60.0");
    assert!(!warns(&base, "floating-point times"), "{:?}", base.warnings);
    // the largest clock difference relative to the largest clock
    let clock_err = |s: &Solution| {
        let (mut d, mut m) = (0.0f64, 0.0f64);
        for (a, b) in s.clocks.iter().zip(&base.clocks) {
            for (x, y) in a.iter().zip(b.iter()) {
                if let (Some(x), Some(y)) = (x, y) {
                    d = d.max((x - y).norm());
                    m = m.max(y.norm());
                }
            }
        }
        d / m
    };
    let near = at("start = 10000.0", "end = 10060.0");
    assert!(!warns(&near, "floating-point times"), "{:?}", near.warnings);
    assert!(clock_err(&near) < 1e-8, "{:.1e}", clock_err(&near));

    let far = at("start = 100000000.0", "end = 100000060.0");
    assert!(warns(&far, "floating-point times"), "{:?}", far.warnings);
    assert!(clock_err(&far) > 1e-8, "{:.1e}", clock_err(&far));
    let exact_err = max_rel(&every(&far.responses.exact), &every(&base.responses.exact));
    assert!(exact_err > 1e-8, "{exact_err:.1e}");
}

/// A window that ends on a singular point reports it. Found by a sweep of unseen
/// scenarios: where det O's zero was located a rounding step past the last sample
/// (which the decoupling had refused), it fell outside the window and was dropped,
/// and the pole branch's clock at the end stayed finite and arbitrary.
#[test]
fn a_window_ending_on_a_singular_point_reports_it() {
    // (the sweep's case: a linear deceleration, the 3-DOF w equation, t_s ≈ 17.539 s)
    let text = r#"
name = "decelerating, 3-DOF w"
dof = 3
output = "w"
[time]
start = 12.161188705189812
end = 20.0
samples = 401
[velocity]
law = "linear"
v0 = 104.50709151644031
accel = -1.0556865630138996
[derivatives]
X_u = { num = [-0.14414631897942934] }
Z_w = { num = [0.3744753278756424, 0.0014089977019740819] }
M_q = { num = [-0.36195490092370564, 0.004101817565875073, 4.090226283224564e-05] }
M_u = { num = [0.01733409689387767, -0.0001897652535038717] }
Z_u = { num = [0.1376832600851298, -0.0010365456547006037, 7.92452719249029e-06] }
M_w = { num = [-0.007542374722899561, 2.7159302306882224e-05, 5.176190379045953e-07] }
[initial]
output = [-0.2, 0.035, 0.006, -0.0003]
"#;
    let mut sc = Scenario::from_toml_str(text, "end-on-singular.toml").expect("parses");
    let wide = solve(&sc).expect("solves");
    let ts = wide.singular_points[0].t;
    assert!((ts - 17.538991831032973).abs() < 1e-6, "t_s = {ts}");
    let mut missed = Vec::new();
    for samples in [101, 201, 301, 401, 501, 801, 1001, 2001] {
        sc.time.end = ts;
        sc.time.samples = samples;
        let sol = solve(&sc).expect("solves");
        let last = sol.t.len() - 1;
        match sol.singular_points.first() {
            Some(sp) => {
                assert!(
                    (sp.t - ts).abs() <= 1e-9,
                    "{samples}: {} against {ts}",
                    sp.t
                );
                assert!(
                    sol.clocks[last].get(sp.branch).is_some_and(|c| c.is_none()),
                    "{samples}: the pole branch has a clock at the singular point"
                );
            }
            None => missed.push(samples),
        }
    }
    assert!(
        missed.is_empty(),
        "t_s = {ts} s not reported with samples {missed:?}"
    );
}

/// The clocks across a singular point in a long grid step are the same on any grid.
/// Found by a sweep of unseen scenarios: a 3-DOF θ case on a 0.83 s tanh schedule,
/// t_s = 1.99 s in the first step of a 7- to 31-sample grid; the fixed rule on that
/// step (cut at t_s) left every clock after it 1e-2 off a 601-sample grid's, whatever
/// the step. Tolerance 1e-7 of max(1, |τ|): the grids' own clocks agree to ~2e-8 here
/// (601 against 2401 samples), on a schedule this fast.
#[test]
fn clocks_across_a_singular_point_in_a_long_step_do_not_depend_on_the_grid() {
    const TEXT: &str = r#"
name = "quick tanh, 3-DOF θ"
dof = 3
output = "theta"
g = 9.81
[time]
start = 0.0
end = 65.1362
samples = SAMPLES
[velocity]
law = "tanh"
v0 = 181.23939391266043
v1 = 13.216789607449119
t_scale = 0.8266268796738405
[derivatives]
X_u = { num = [0.14585589290946419, 0.00047697896390819445, 4.504152764360447e-06] }
Z_w = { num = [0.1649846586103662] }
M_q = { num = [-0.4065699411558541, 0.0006263112323456336, 7.423674632680683e-06] }
M_u = { num = [0.011827077069128791, 6.680664183367681e-05] }
Z_u = { num = [0.07962565414634032, 0.0007729150561686059, -4.250636270063401e-06] }
M_w = { num = [0.008987269898127344] }
M_wdot = { num = [-0.0025442806988581995, -6.880245196375431e-06] }
X_w = { num = [0.011725449914427994] }
[initial]
state = { u = -0.35, w = 0.74, theta = 0.00076, q = 0.0089 }
"#;
    let fine = solve_text(TEXT, 601);
    let ts = fine.singular_points[0].t;
    assert!((1.9..2.1).contains(&ts), "t_s = {ts}");
    for samples in [7, 13, 31] {
        let coarse = solve_text(TEXT, samples);
        assert!(coarse.t[1] > ts, "t_s is in the first step");
        let every = coarse.clocks.iter().all(|r| r.iter().all(Option::is_some));
        assert!(every, "{samples} samples: a clock is missing");
        let (e, t) = clock_disagreement(&coarse, &fine);
        assert!(
            e <= 1e-7,
            "{samples} samples: clocks {e:.1e} off the 601-sample grid's at t = {t} s"
        );
    }
}

/// initial.output next to a singular point is mapped through an ill-conditioned
/// O(time.start)⁻¹: the user is told how far off that leaves the initial state. (A
/// sweep's 3-DOF θ case, its window started 1e-6 s after t_s, had x0 1.2e-8 off,
/// 50-digit arithmetic for the check, against the exact response's 1e-8, and said
/// nothing.)
#[test]
fn an_ill_conditioned_initial_output_is_warned_of() {
    const TEXT: &str = r#"
name = "θ next to a singular point"
dof = 3
output = "theta"
[time]
start = 11.691956345236783
end = 63.921
samples = 401
[velocity]
law = "tanh"
v0 = 8.327744698926335
v1 = 113.67116813776663
t_scale = 12.29242131794362
[derivatives]
X_u = { num = [-0.09573469255848349] }
Z_w = { num = [-0.4204107494896282] }
M_q = { num = [-0.33154118417233003, -0.0010129145996754998, -1.6224694941136947e-05] }
M_u = { num = [-0.01560764286043162, 0.00014206455836702944] }
Z_u = { num = [-0.08867354084750075, 0.00045389001660142475] }
M_w = { num = [-0.0048861028036093455, -3.462433033589204e-05, -2.3030896116592033e-07] }
X_w = { num = [0.02613674179914557, -0.00043147728352896635, -3.020380936815257e-06] }
[initial]
output = [1.0, 0.0, 0.0, 0.0]
"#;
    let warned = |sc: &Scenario| {
        let sol = solve(sc).expect("solves");
        sol.warnings
            .iter()
            .find(|w| w.starts_with("initial.output is mapped"))
            .cloned()
    };
    let mut sc = Scenario::from_toml_str(TEXT, "near-singular.toml").expect("parses");
    let w = warned(&sc).expect("a warning 1e-6 s after t_s");
    let cond: f64 = w
        .split("condition number is ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|c| c.parse().ok())
        .unwrap_or_else(|| panic!("no condition number in {w}"));
    // the bound it states covers the 1.2e-8 measured
    assert!(cond * f64::EPSILON >= 1.2e-8, "{w}");
    // a second later the warning goes; the state form needs no solve
    sc.time.start += 1.0;
    assert_eq!(warned(&sc), None, "1 s after t_s");
    sc.time.start -= 1.0;
    sc.initial = InitialCondition::State([0.0, 0.0, 0.0, 1.0]);
    assert_eq!(warned(&sc), None, "initial.state");
    // and none of the shipped cases warns
    for name in [
        "table1-3dof-u-mw1",
        "table1-3dof-theta-mw1",
        "table1-2dof-u",
    ] {
        assert_eq!(warned(&shipped(name)), None, "{name}");
    }
}

/// An output that does not see the whole state (an unseen sweep's 3-DOF u with
/// M_w ≡ 0 and Z_u ≡ 0: w drives neither u, θ nor q; and 3-DOF w at V ≡ 0, where
/// Z_u(0) = 0 and V q vanish, so w' = Z_w w alone): det O is zero everywhere, the
/// order-n equation exists nowhere. Every sample had been listed as a singular point,
/// with the advice to start the window after one. Now the rank of O says what
/// happens — u obeys a 3rd-order equation, w a 1st-order one (the exact ranks of
/// these models) — with state initial values the exact response is still computed,
/// and with output ones the refusal says to give the state.
#[test]
fn an_output_that_misses_part_of_the_state_has_no_equation_and_says_so() {
    let mw1 = "M_w = { num = [0.0, 1.3333333333333333e-4, -1.6666666666666667e-6] }";
    let zu = "Z_u = { num = [0.0, -0.25], den = [10.0, 1.0] }";
    let state = "state = { u = 1.0, w = 0.5, theta = 0.0, q = 0.0 }";
    let u_blind = shipped_text("table1-3dof-u-mw1", &[(mw1, ""), (zu, "")]);
    let w_hover = shipped_text(
        "table1-3dof-u-mw1",
        &[
            ("output = \"u\"", "output = \"w\""),
            (
                "law = \"hyperbolic\"\nv0 = 0.0\nv1 = 150.0\nt_half = 10.0",
                "law = \"linear\"\nv0 = 0.0\naccel = 0.0",
            ),
        ],
    );
    for (text, output, rank) in [(&u_blind, "u", 3), (&w_hover, "w", 1)] {
        let with_state = text.replace("output = [0.0, 1.0, 0.0, 0.0]", state);
        let sc = Scenario::from_toml_str(&with_state, "case.toml").expect("valid");
        let sol = solve(&sc).expect("solves with the state given");
        assert!(sol.singular_points.is_empty(), "{output}");
        assert!(sol.transition_points.is_empty(), "{output}");
        let note = format!("has rank {rank} of 4 throughout the window");
        assert!(warns(&sol, &note), "{output}: {:?}", sol.warnings);
        assert!(!warns(&sol, "singular point"), "{:?}", sol.warnings);
        assert!(sol.coefficients.iter().all(Option::is_none));
        assert!(sol.responses.composite.iter().all(Option::is_none));
        let exact = every(&sol.responses.exact);
        assert_eq!(
            exact.len(),
            sol.t.len(),
            "{output}: the exact response is whole"
        );
        assert!(exact.iter().all(|y| y.is_finite()));
        // the output form is refused with what to do instead
        let sc = Scenario::from_toml_str(text, "case.toml").expect("valid");
        match solve(&sc) {
            Err(e @ AnalysisError::NoEquation { .. }) => {
                assert_eq!(
                    e,
                    AnalysisError::NoEquation {
                        output,
                        order: 4,
                        rank,
                        start: 1.0,
                        end: 60.0
                    }
                );
                assert!(e.to_string().contains("give `initial.state`"), "{e}");
            }
            other => panic!("{output}: {other:?}"),
        }
    }
    // a model whose det O only has zeros is no such case: the shipped M_w (i) case
    // has its singular point at 800/70 s, and so does the same case from t = 0 on
    let dec_of =
        |sc: &Scenario| Decoupler::new(&sc.model, sc.output).identically_singular(0.0, 60.0);
    assert_eq!(dec_of(&shipped("table1-3dof-u-mw1")), None);
    let sc = Scenario::from_toml_str(&u_blind, "case.toml").expect("valid");
    assert_eq!(dec_of(&sc), Some(3));
}

/// Every derivative zero (an unseen 2-DOF u case): u''' = 0, the triple root 0 all
/// along. A transition point had been reported at time.end (the pair is double
/// there, as at every sample) and a warning that two roots coalesce there; a root
/// double all along has no transition. A transition that does fall on time.end is
/// still held (`a_transition_point_on_a_sample_or_on_time_end_is_held`).
#[test]
fn a_root_that_is_double_all_along_has_no_transition_point() {
    let mut text = shipped_text("table1-2dof-u", &[("samples = 2001", "samples = SAMPLES")]);
    for line in [
        "X_u = { num = [-0.2] }",
        "M_q = { num = [-0.1, -0.0034] }",
        "M_u = { num = [0.015, -0.0001] }",
    ] {
        assert_eq!(text.matches(line).count(), 1, "{line}");
        text = text.replace(line, "");
    }
    let sol = solve_text(&text, 201);
    assert!(
        sol.transition_points.is_empty(),
        "{:?}",
        sol.transition_points
    );
    assert!(!warns(&sol, "coalesce at time.end"), "{:?}", sol.warnings);
    assert!(
        sol.roots
            .iter()
            .flatten()
            .all(|r| r.iter().all(|k| k.norm() == 0.0))
    );
}

/// Dynamics too fast for any grid the format allows over the window (an unseen
/// case at V ≈ 1e5 ft/s: roots −370 ± 25820i 1/s over 10 s): the coarse-grid
/// warning had asked for 1175426 samples, above the limit of 1 000 000. It now says
/// how short a window that limit resolves, and that window is long enough.
#[test]
fn the_coarse_grid_warning_never_asks_for_more_samples_than_allowed() {
    let text = shipped_text(
        "table1-2dof-u",
        &[
            ("end = 60.0", "end = END"),
            (
                "M_q = { num = [-0.1, -0.0034] }",
                "M_q = { num = [-0.1, -1.0] }",
            ),
            ("samples = 2001", "samples = SAMPLES"),
        ],
    );
    let sol = solve_text(&text.replace("END", "3000.0"), 401);
    let w = sol
        .warnings
        .iter()
        .find(|w| w.contains("far apart"))
        .expect("a coarse grid");
    assert!(w.contains("above the limit of 1000000"), "{w}");
    let most: f64 = w
        .rsplit("shorten the window to ")
        .next()
        .and_then(|x| x.split(' ').next())
        .and_then(|x| x.parse().ok())
        .expect("a window length");
    // (the start is 0: that length is the end)
    let sc = Scenario::from_toml_str(
        &text
            .replace("END", &most.to_string())
            .replace("SAMPLES", "1000000"),
        "case.toml",
    )
    .expect("valid");
    let probe = samples::Samples::compute(&Decoupler::new(&sc.model, sc.output), &sc.time.times())
        .expect("roots");
    assert!(
        probe.coarse_grid_warning(&sc.time.times()).is_none(),
        "{most} s"
    );
}

/// Coefficients beyond f64's reach for the root finder (an unseen case: X_u =
/// −1e-200, M_u = 1e-300, so a₀ ≈ 3e-299 and roots of size 1e-150): the message had
/// said only that the roots could not be found; it now shows the polynomial.
#[test]
fn a_root_finder_failure_shows_the_polynomial() {
    let text = shipped_text(
        "table1-2dof-u",
        &[
            ("X_u = { num = [-0.2] }", "X_u = { num = [-1e-200] }"),
            (
                "M_u = { num = [0.015, -0.0001] }",
                "M_u = { num = [1e-300] }",
            ),
        ],
    );
    let sc = Scenario::from_toml_str(&text, "case.toml").expect("valid");
    match solve(&sc) {
        Err(e @ AnalysisError::RootsFailed { .. }) => {
            let m = e.to_string();
            assert!(m.contains("a₀ … a_(n−1) = [3.22e-299"), "{m}");
        }
        // (a root finder that copes is better still)
        Ok(sol) => assert!(sol.roots[0].is_some()),
        Err(other) => panic!("{other}"),
    }
}

/// A bridge window from time.start starts from the exact initial state, so inside it
/// the bridged response is the exact one: taken from the exact integral rather than
/// integrated a second time (which had left it 1e-13 of max |exact| off, and cost a
/// DOP853 run over up to half the span), and its far edge refits the c_i from the
/// exact state there.
#[test]
fn a_bridge_window_from_time_start_is_the_exact_response() {
    for name in ["table1-3dof-u-mw2", "table1-3dof-theta-mw1"] {
        let sol = solve(&shipped(name)).expect("solves");
        let (a, b) = sol.bridge_windows[0];
        assert_eq!(a, sol.t[0], "{name}: the first window starts at {a}");
        let inside: Vec<usize> = (0..sol.t.len()).filter(|&j| sol.t[j] <= b).collect();
        assert!(inside.len() > 100, "{name}: window [{a}, {b}]");
        for &j in &inside {
            let (y, e) = (sol.responses.bridged[j], sol.responses.exact[j]);
            assert_eq!(y, e, "{name}: t = {}", sol.t[j]);
        }
        // past the far edge the refitted composite goes on from the exact state
        let jb = inside[inside.len() - 1];
        let scale = exact_peak(&sol);
        let (y, e) = (sol.responses.bridged[jb + 1], sol.responses.exact[jb + 1]);
        let off = (y.expect("bridged past the edge") - e.expect("exact")).abs();
        assert!(off <= 1e-2 * scale, "{name}: {off:.3e} off past the edge");
    }
}

/// A reverse 2-DOF u transition (168 → 22 ft/s) in which a complex pair splits into
/// two real roots and one of them then meets the third real root at t = 2.68 s (an
/// independent implementation's sweep found it: its composite error past that point
/// was 0.43 with the other branch taking +iω, 0.57 with this program's choice).
const NEW_PAIR_FROM_A_SPLIT_ONE: &str = r#"
name = "reverse hyperbolic"
dof = 2
output = "u"
[time]
start = 0.0
end = 41.597
samples = SAMPLES
[velocity]
law = "hyperbolic"
v0 = 168.1363578221952
v1 = 21.8716109419573
t_half = 18.072527937414293
[derivatives]
X_u = { num = [-0.1681310102193208] }
Z_w = { num = [-0.07495934002918159, -0.0029983736011672635] }
M_q = { num = [-0.07950369797287714, -0.002703125731077822] }
M_u = { num = [0.017446845130464173, -0.00011631230086976117] }
[initial]
state = { u = -0.563, w = -0.609, theta = -0.223, q = 0.031 }
"#;

/// The composite of `sc`, with the two branches of its transition point at `tc`
/// trading columns past it (the other branch taking +iω) when `flip` is `Some`, and
/// back from the transition point given there (where the pair turns real again, so
/// that each real root continues as before): the pipeline of [`solve`] up to the
/// approximations, with the choice injected.
fn composite_with_choice(sc: &Scenario, tc: f64, flip: Option<f64>) -> Vec<Option<f64>> {
    let dec = decouple::Decoupler::new(&sc.model, sc.output);
    let t = sc.time.times();
    let mut s = samples::Samples::compute(&dec, &t).unwrap();
    let ev = events::find(&dec, &s, &t);
    let near = |x: f64| {
        ev.transitions
            .iter()
            .find(|tr| (tr.point.t - x).abs() < 1e-3)
            .map(|tr| (tr.point.t, tr.point.branches))
    };
    if let Some(back) = flip {
        let (tc, (a, b)) = near(tc).expect("the transition point");
        let mut at = vec![tc];
        at.extend(near(back).map(|p| p.0));
        for x in at {
            s.swap_from(t.partition_point(|&y| y < x), a, b);
            // and on the finer path the step holding the point was followed on
            for r in &mut s.resolved {
                for (_, k) in r.path.iter_mut().filter(|(y, _)| *y > x) {
                    k.swap(a, b);
                }
            }
        }
    }
    let ev = events::find(&dec, &s, &t);
    let ig = clocks::integrate(&dec, &s, &ev, &t);
    let init = exact::initial_state(sc, &dec).unwrap();
    let ex = exact::integrate_state(&sc.model, &init.x0, &t, sc.time.start);
    let mut sol = Solution {
        order: dec.order(),
        t,
        ..Default::default()
    };
    sol.responses.exact = ex.x[sc.output.state_index()].clone();
    approx::fill(&mut sol, &s, &ig, &ev, &init.y0, &dec);
    sol.responses.composite
}

#[test]
fn the_other_choice_of_plus_i_omega_is_warned_of_where_it_moves_the_composite() {
    // The choice of which branch of a new pair takes +iω, injected into the pipeline:
    // it leaves the composite alone where both branches' terms are real before t_c,
    // and where one is not, the warning says so with a bound on the change. Checked
    // on every real → complex transition of the shipped cases and on the reverse case
    // an independent sweep found.
    let text = NEW_PAIR_FROM_A_SPLIT_ONE.replace("SAMPLES", "1250");
    let reverse = Scenario::from_toml_str(&text, "reverse.toml").unwrap();
    let cases = [
        (shipped("table1-3dof-u-mw1"), 16.3601, 0.0),
        (shipped("table1-3dof-u-mw2"), 5.0759, 0.0),
        (shipped("table1-3dof-u-mw1-caption20"), 30.3688, 0.0),
        // a complex excursion: flipped until the pair turns real again at 3.1454 s
        (shipped("table1-3dof-theta-mw1"), 1.1285, 3.1454),
        // its third transition: branch 2's term has a phase (|Im w| 1.5e-5 of max
        // |exact|), the change stays ~1e-5, below what is noted
        (shipped("table1-3dof-theta-mw1"), 18.5165, 0.0),
        (reverse, 2.6814, 0.0),
    ];
    let mut noted = 0;
    for (sc, tc, back) in &cases {
        let sol = solve(sc).unwrap();
        let peak = exact_peak(&sol);
        let a = composite_with_choice(sc, *tc, None);
        let b = composite_with_choice(sc, *tc, Some(*back));
        // the plain pipeline is the solve's, bit for bit
        assert_eq!(a, sol.responses.composite);
        let moved = a
            .iter()
            .zip(&b)
            .filter_map(|(x, y)| Some((x.as_ref()? - y.as_ref()?).abs()))
            .fold(0.0f64, f64::max)
            / peak;
        let tp = sol
            .transition_points
            .iter()
            .find(|p| (p.t - tc).abs() < 1e-3);
        let head = format!("transition point at t = {:.6} s", tp.expect("reported").t);
        let warning = sol.warnings.iter().find(|w| w.contains(&head));
        assert_eq!(warning.is_some(), moved > 1e-3, "at {tc}: moved {moved:e}");
        if let Some(w) = warning {
            noted += 1;
            let by: f64 = w
                .split("by up to ")
                .nth(1)
                .and_then(|r| r.split(' ').next())
                .and_then(|x| x.parse().ok())
                .expect("the bound in the warning");
            // a bound, and a fair one (stated to two digits)
            assert!(
                moved <= by * 1.05 && by <= 3.0 * moved,
                "{moved} vs {by}: {w}"
            );
        }
    }
    assert_eq!(noted, 1);
}

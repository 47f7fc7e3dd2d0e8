use super::census::{POLE_MARGIN, Piece, Zeros};
use super::strength::is_double_root;
use super::*;
use crate::analysis::fixtures::{WITH_EVENTS, monic_from_roots, shipped};
use std::f64::consts::TAU;

/// The tanh poles' warning: only where they lie in the strip (π t_scale/2 ≤ 3 s)
/// and near the window (within 10 t_scale), not for a constant V, and on a solve
/// it reaches the warnings.
#[test]
fn the_tanh_poles_are_warned_of_where_they_reach_the_strip() {
    let tanh = |t_scale: f64| VelocityLaw::Tanh {
        v0: 10.0,
        v1: 120.0,
        t_scale,
    };
    let w = law_pole_warning(&tanh(0.01), 0.0, 10.0).expect("poles at 0.016i");
    assert!(w.contains("0.016i") && w.contains("0.031i"), "{w}");
    assert!(law_pole_warning(&tanh(1.0), 5.0, 60.0).is_some());
    // above the strip, or far from the window
    assert!(law_pole_warning(&tanh(3.0), 0.0, 60.0).is_none());
    assert!(law_pole_warning(&tanh(1.0), 20.0, 60.0).is_none());
    // a constant V (v0 = v1) has no poles, where its t_scale would put them
    let constant = VelocityLaw::Tanh {
        v0: 60.0,
        v1: 60.0,
        t_scale: 1.0,
    };
    assert!(law_pole_warning(&constant, 0.0, 40.0).is_none());
    let hyperbolic = shipped("table1-2dof-u").model.law;
    assert!(law_pole_warning(&hyperbolic, 0.0, 60.0).is_none());
    let mut s = shipped("table1-2dof-u");
    s.model.law = tanh(0.5);
    let sol = crate::analysis::solve(&s).expect("solves");
    assert!(
        sol.warnings
            .iter()
            .any(|w| w.contains("tanh schedule has poles")),
        "{:?}",
        sol.warnings
    );
}

/// The double-root test tells a double root, polished from the mean of the pair
/// that meets there, from the critical point between two distinct roots that the
/// same polish reaches from another pair's mean.
#[test]
fn a_double_root_is_told_from_the_critical_point_of_a_close_pair() {
    let kd = C64::new(-0.47, 0.31);
    // a double root, and a distinct pair 0.04 apart
    let r = [kd, kd, C64::new(0.8, 0.0), C64::new(0.84, 0.0)];
    let a = monic_from_roots(&r);
    let at_double = roots::polish_double_root(&a, 4, kd + C64::new(2e-4, -3e-4))
        .expect("polish converges to the double root");
    assert!((at_double - kd).norm() < 1e-12, "polished to {at_double}");
    assert!(is_double_root(&a, 4, at_double));
    let critical = roots::polish_double_root(&a, 4, C64::new(0.82, 0.0))
        .expect("polish converges to the critical point");
    assert!((critical - kd).norm() > 1.0, "reached {critical}");
    assert!(
        !is_double_root(&a, 4, critical),
        "{critical} taken for a double root"
    );
}

#[test]
fn sylvester_discriminant_equals_the_product_of_root_differences() {
    // F = (k − r₀)(k − r₁)(k − r₂)(k − r₃) with complex roots
    let r = [
        C64::new(-0.3, 0.2),
        C64::new(0.7, -0.1),
        C64::new(-1.2, 0.5),
        C64::new(0.1, 1.1),
    ];
    for n in 2..=4 {
        let a = monic_from_roots(&r[..n]);
        let zero = vec![C64::new(0.0, 0.0); n];
        let (d, _) = discriminant(&a, &zero, n).unwrap();
        let (ds, _) = sylvester_discriminant(&a, &zero, n).unwrap();
        let mut want = C64::new(1.0, 0.0);
        for i in 0..n {
            for j in i + 1..n {
                want *= (r[i] - r[j]) * (r[i] - r[j]);
            }
        }
        for got in [d, ds] {
            assert!(
                (got - want).norm() < 1e-12 * want.norm().max(1.0),
                "n={n}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn closed_form_discriminants_equal_sylvester_with_their_derivatives() {
    // arbitrary complex coefficients and derivatives, every term of each form live
    let a = [
        C64::new(0.31, -0.12),
        C64::new(-0.83, 0.44),
        C64::new(1.7, 0.25),
        C64::new(-0.52, -0.9),
    ];
    let da = [
        C64::new(0.2, 0.61),
        C64::new(-1.1, 0.05),
        C64::new(0.37, -0.48),
        C64::new(0.9, 0.3),
    ];
    for n in 2..=4 {
        let (v, d) = discriminant(&a, &da, n).unwrap();
        let (vs, ds) = sylvester_discriminant(&a, &da, n).unwrap();
        assert!(
            (v - vs).norm() < 1e-12 * vs.norm().max(1.0),
            "n={n}: {v} vs {vs}"
        );
        assert!(
            (d - ds).norm() < 1e-12 * ds.norm().max(1.0),
            "n={n}: {d} vs {ds}"
        );
    }
}

#[test]
fn discriminant_derivative_matches_a_difference_quotient() {
    let a = [C64::new(0.3, 0.1), C64::new(-0.2, 0.4), C64::new(0.5, -0.3)];
    let da = [C64::new(0.7, -0.2), C64::new(0.1, 0.3), C64::new(-0.4, 0.6)];
    let (_, dd) = discriminant(&a, &da, 3).unwrap();
    let h = 1e-6;
    let shift = |s: f64| -> C64 {
        let b: Vec<C64> = a.iter().zip(&da).map(|(x, y)| x + y * s).collect();
        discriminant(&b, &[C64::new(0.0, 0.0); 3], 3).unwrap().0
    };
    let fd = (shift(h) - shift(-h)) / (2.0 * h);
    assert!((dd - fd).norm() < 1e-8, "{dd} vs {fd}");
}

/// Where the roots settle (the end of a quick tanh schedule, V within 1e-12 of
/// 150 ft/s from t ≈ 30 s) the gaps between them are constant but for rounding,
/// whose wiggles had each been taken for a near-miss: ~100 minima, 300 futile
/// Newton runs and 22 ms at 3201 samples. They are no seeds now, while a real
/// near-miss of the same schedule (t ≈ 1.18 s) still is.
#[test]
fn rounding_in_settled_gaps_seeds_nothing() {
    let on = |start: f64, end: f64| {
        let mut sc = quick_tanh(crate::model::Output::W);
        sc.time.start = start;
        sc.time.end = end;
        sc.time.samples = 3201;
        let dec = Decoupler::new(&sc.model, sc.output);
        let t = sc.time.times();
        let s = Samples::compute(&dec, &t).unwrap();
        seeds(&s, &t)
    };
    let settled = on(30.0, 40.0);
    assert!(settled.is_empty(), "{} seed groups", settled.len());
    let early = on(1.0, 1.5);
    assert!(
        early.iter().any(|g| g
            .fits
            .iter()
            .any(|z| (z - C64::new(1.1847, 0.0141)).norm() < 1e-3)),
        "{early:?}"
    );
}

/// Table 1's 3-DOF equations on the linear law V = 5 + 2.5 t, with M_q =
/// −0.1 − 8 / ((V − 60)² + 16): a pole of A(t) where V = 60 ± 4i, at
/// t = 22 + 1.6i inside the census strip (of order 12 in det O⁶ · disc F for θ).
fn complex_pole_mq(output: crate::model::Output) -> crate::scenario::Scenario {
    let law = crate::model::VelocityLaw::Linear {
        v0: 5.0,
        accel: 2.5,
    };
    let mut sc = variant("table1-3dof-theta-mw1", output, law, 0.0, 1201);
    *sc.model.derivatives.get_mut(crate::model::Derivative::Mq) = crate::model::Rational {
        num: vec![-369.6, 12.0, -0.1],
        den: vec![3616.0, -120.0, 1.0],
    };
    sc.name = format!("complex pole of M_q, {}", output.name());
    sc
}

/// A shipped case with another output and schedule, over [start, 60] s.
fn variant(
    case: &str,
    output: crate::model::Output,
    law: crate::model::VelocityLaw,
    start: f64,
    samples: usize,
) -> crate::scenario::Scenario {
    let mut sc = shipped(case);
    sc.output = output;
    sc.model.law = law;
    sc.time.start = start;
    sc.time.end = 60.0;
    sc.time.samples = samples;
    sc
}

/// A pole of A(t) inside the strip lowers the argument principle's count by its
/// order: the census measures it (12 here) and adds it back. Before, this case's
/// census counted 17 − 12 = 5 zeros where the seeds had found 7, located none,
/// and 10 turning points (two of them 12 s from the pole, η 0.19 and 0.10) were
/// not reported.
#[test]
fn a_pole_of_a_in_the_strip_is_measured_and_counted_back() {
    let sc = complex_pole_mq(crate::model::Output::Theta);
    let dec = Decoupler::new(&sc.model, sc.output);
    let mut census = Census::new(&dec, dec.order());
    let (lo, hi) = census.strip(0.0, 60.0).expect("the strip");
    assert_eq!(
        (lo, hi),
        (C64::new(0.0, CENSUS_BOTTOM), C64::new(60.0, MAX_IM))
    );
    assert_eq!(census.poles.len(), 1, "{:?}", census.poles);
    let (p, order) = census.poles[0];
    assert!((p - C64::new(22.0, 1.6)).norm() < 1e-12, "{p}");
    assert_eq!(order, 12);
    // a square around it alone: no zeros, once the pole is added back
    let r = C64::new(0.05, 0.05);
    assert_eq!(census.count(p - r, p + r), Some(0));
    let found = search_of(&sc).points;
    assert_eq!(found.len(), 17, "{found:?}");
    for z in [C64::new(15.544, 0.849), C64::new(34.943, 0.559)] {
        assert!(
            found.iter().any(|q| (q.t - z).norm() < 1e-3),
            "{z}: {found:?}"
        );
    }
}

/// A start at t = 0 puts the tanh law's poles (t = iπ t_scale (k + ½)) on the
/// strip's left edge, where the census had stopped for good; the edge now moves
/// off them by [`POLE_MARGIN`].
#[test]
fn a_pole_on_the_strip_edge_moves_the_edge() {
    let sc = quicker_tanh_from_zero(crate::model::Output::U);
    let dec = Decoupler::new(&sc.model, sc.output);
    let mut census = Census::new(&dec, dec.order());
    let (lo, hi) = census.strip(0.0, 60.0).expect("the strip");
    assert_eq!(
        (lo, hi),
        (C64::new(POLE_MARGIN, CENSUS_BOTTOM), C64::new(60.0, MAX_IM))
    );
    assert!(census.poles.is_empty());
    assert!(census.count(lo, hi).is_some(), "the moved edge is walked");
    // the edge through the pole cannot be
    assert_eq!(census.count(C64::new(0.0, CENSUS_BOTTOM), hi), None);
}

/// What the census counts but cannot locate is said, not dropped: on the quick
/// tanh schedule with t_scale = 1 s from t = 0, dozens of zeros crowd the law's
/// poles at Re t = 0 (29 for the w equation) and the census stops short of them;
/// on the shipped cases nothing is missing.
#[test]
fn zeros_counted_but_not_located_are_warned_of() {
    let sc = quicker_tanh_from_zero(crate::model::Output::W);
    let got = search_of(&sc);
    let u = got.unlocated.expect("some are not located");
    assert!(u.counted > u.located as i64, "{u:?}");
    let in_strip = got.points.iter().filter(|p| p.t.im > CENSUS_BOTTOM).count();
    assert_eq!(in_strip + got.without_eta.len(), u.located, "{u:?}");
    let solved = crate::analysis::solve(&sc).unwrap();
    let said = format!("the census counts {} complex turning points", u.counted);
    assert!(
        solved.warnings.iter().any(|w| w.contains(&said)),
        "{:?}",
        solved.warnings
    );
    for case in WITH_EVENTS {
        assert!(search_of(&shipped(case)).warnings().is_empty(), "{case}");
    }
}

/// [`search`] on a scenario's grid.
fn search_of(sc: &crate::scenario::Scenario) -> Search {
    let dec = Decoupler::new(&sc.model, sc.output);
    let t = sc.time.times();
    let s = Samples::compute(&dec, &t).unwrap();
    let ev = crate::analysis::events::find(&dec, &s, &t);
    search(&dec, &s, &ev, &t)
}

/// [`quick_tanh`] quicker (t_scale 1 s) and from t = 0: the law's poles at
/// t = iπ (k + ½) lie on the census strip's left edge.
fn quicker_tanh_from_zero(output: crate::model::Output) -> crate::scenario::Scenario {
    let mut sc = quick_tanh(output);
    sc.model.law = crate::model::VelocityLaw::Tanh {
        v0: 5.0,
        v1: 150.0,
        t_scale: 1.0,
    };
    sc.time.start = 0.0;
    sc
}

/// Table 1's 3-DOF u decoupler, with the quick tanh schedule of the unseen cases
/// (V = 5 → 150 ft/s, t_scale 2 s) and output `output`.
fn quick_tanh(output: crate::model::Output) -> crate::scenario::Scenario {
    let law = crate::model::VelocityLaw::Tanh {
        v0: 5.0,
        v1: 150.0,
        t_scale: 2.0,
    };
    let mut sc = variant("table1-3dof-u-mw1", output, law, 1.0, 801);
    sc.name = format!("quick tanh, {}", output.name());
    sc
}

/// The census's first moment on a function with known zeros: the rectangle
/// 0 < Re z < 4, 0 < Im z < 2 around D = (z − z₁)(z − z₂)(z − z₃), z₃ outside,
/// walked in steps of 0.1 along edges put together as the census does (the
/// bottom edge from its prefixes with `until`, the top and left edges reversed).
/// The count is exact and the sum of the zeros inside is the quadrature's: its
/// fourth order leaves 7e-11 here, where the zeros are 0.3–0.6 from the edges.
#[test]
fn a_contour_piece_counts_and_sums_the_zeros_inside() {
    let zs = [C64::new(1.3, 0.6), C64::new(2.9, 1.4), C64::new(5.0, 1.0)];
    let log_d = |z: C64| zs.iter().map(|&w| (z - w).ln()).sum::<C64>();
    let rate = |z: C64| zs.iter().map(|&w| 1.0 / (z - w)).sum::<C64>();
    let edge = |a: C64, b: C64| {
        let steps = (roots::abs(b - a) / 0.1).round() as usize;
        let mut p = Piece::default();
        for k in 0..steps {
            let z0 = a + (b - a) * (k as f64 / steps as f64);
            let z1 = a + (b - a) * ((k + 1) as f64 / steps as f64);
            // the principal logs differ by less than π over a step this short
            let mut dlog = log_d(z1) - log_d(z0);
            dlog.im -= TAU * (dlog.im / TAU).round();
            p = p.then(Piece::step(z1 - z0, dlog, rate(z0), rate(z1)));
        }
        p
    };
    let c = |x: f64, y: f64| C64::new(x, y);
    let long_bottom = edge(c(-1.0, 0.0), c(4.0, 0.0));
    let bottom = edge(c(-1.0, 0.0), c(0.0, 0.0)).until(long_bottom);
    let contour = bottom
        .then(edge(c(4.0, 0.0), c(4.0, 2.0)))
        .then(edge(c(0.0, 2.0), c(4.0, 2.0)).reversed())
        .then(edge(c(0.0, 0.0), c(0.0, 2.0)).reversed());
    let zeros = Zeros::inside(&contour, c(0.0, 0.0)).expect("a whole number of turns");
    assert_eq!(zeros.count, 2);
    let err = roots::abs(zeros.sum - (zs[0] + zs[1]));
    assert!(
        err < 1e-8,
        "sum {} vs {}: {err:.1e}",
        zeros.sum,
        zs[0] + zs[1]
    );
    // and the contour closes: log |D| comes back, dz sums to zero
    assert!(contour.dlog.re.abs() < 1e-12 && roots::abs(contour.dz) < 1e-12);
}

/// The census's turn along a segment against the sum of principal values over
/// 4000 or more steps (an independent count: each step turns far less than π). On
/// this edge, 0.085 s above a zero of the quick tanh θ case, the principal value
/// of one step had read 5.84 rad as −0.44, and the counts of the rectangles on
/// either side were off by one.
///
/// On the decelerating 3-DOF u case, a step from 58.5 to 59 s had passed 0.01 s
/// over two zeros (the transition points 58.661 and 58.832 s) and read their −2π
/// as 0, so the strip counted a zero that is none ([`CENSUS_REACH`]).
#[test]
fn census_turns_match_a_fine_sum_of_principal_values() {
    let mut decelerating = shipped("table1-3dof-u-mw1");
    decelerating.model.law = crate::model::VelocityLaw::Linear {
        v0: 150.0,
        accel: -2.5,
    };
    let cases = [
        (
            quick_tanh(crate::model::Output::Theta),
            vec![
                (C64::new(2.84375, 1.505), C64::new(2.3828125, 1.505)),
                (C64::new(2.84375, 0.01), C64::new(2.84375, 1.505)),
                (C64::new(1.0, 3.0), C64::new(60.0, 3.0)),
            ],
        ),
        (
            decelerating,
            vec![
                (C64::new(58.5, 0.01), C64::new(59.0, 0.01)),
                (C64::new(0.0, 0.01), C64::new(60.0, 0.01)),
            ],
        ),
    ];
    for (sc, edges) in &cases {
        let dec = Decoupler::new(&sc.model, sc.output);
        let mut census = Census::new(&dec, dec.order());
        for &(z0, z1) in edges {
            let coarse = census.piece(z0, z1).expect("no zero on the edge").dlog.im;
            let power = (2 * dec.order() - 2) as i32;
            let cleared = |z: C64| {
                let c = dec.coefficients_and_det(z).unwrap();
                discriminant(&c.a, &c.da, dec.order()).unwrap().0 * c.det.powi(power)
            };
            // steps of ≤ 1.5 ms: ≤ 1 rad each for det O⁶ 0.01 s over a zero
            let steps = 4000.max((roots::abs(z1 - z0) / 1.5e-3) as usize);
            let (mut fine, mut v0) = (0.0, cleared(z0));
            for k in 1..=steps {
                let v1 = cleared(z0 + (z1 - z0) * (k as f64 / steps as f64));
                fine += (v1 / v0).arg();
                v0 = v1;
            }
            assert!(
                (coarse - fine).abs() < 1e-9,
                "{z0} → {z1}: {coarse} vs {fine}"
            );
        }
    }
}

/// The census against the zeros themselves: on every shipped case with events,
/// the strip holds exactly as many zeros of det O^{2n−2} · disc F as complex
/// turning points are reported above its bottom edge — including those the
/// seeded search alone had missed on the paper's own cases (3-DOF θ: 4.99 + 0.65i
/// and 15.81 + 0.62i; 3-DOF u: 12.33 + 0.57i, next to 12.32 + 1.59i), and those
/// of the quick tanh schedule (seven for its w equation; the seeds found three).
#[test]
fn the_census_count_equals_the_turning_points_reported() {
    let mut cases: Vec<crate::scenario::Scenario> =
        WITH_EVENTS.iter().map(|c| shipped(c)).collect();
    cases.push(quick_tanh(crate::model::Output::W));
    cases.push(quick_tanh(crate::model::Output::Theta));
    // 17 zeros around and away from a pole of A(t) for θ; for u, 14, of which 13
    // had been found before the rectangles' moments seeded Newton within cells
    cases.push(complex_pole_mq(crate::model::Output::Theta));
    cases.push(complex_pole_mq(crate::model::Output::U));
    for sc in &cases {
        let dec = Decoupler::new(&sc.model, sc.output);
        let t = sc.time.times();
        let s = Samples::compute(&dec, &t).unwrap();
        let ev = crate::analysis::events::find(&dec, &s, &t);
        let found = find(&dec, &s, &ev, &t);
        let (t0, t1) = (t[0], t[t.len() - 1]);
        let mut census = Census::new(&dec, dec.order());
        let (lo, hi) = census.strip(t0, t1).expect("the strip");
        let count = census.count(lo, hi).expect("counted");
        let above = found.iter().filter(|p| p.t.im > CENSUS_BOTTOM).count() as i64;
        assert_eq!(count, above, "{}: {found:?}", sc.name);
        if sc
            .name
            .contains("3-DOF, output u, M_w row (i), V = 150 t/(10 + t)")
        {
            assert!(
                found
                    .iter()
                    .any(|p| (p.t - C64::new(12.327, 0.574)).norm() < 1e-3)
            );
        }
    }
}

/// The interpolated η against the refined direct quadrature (64 adaptive panels)
/// on the shipped cases with turning points, where it must not need the fallback: to
/// 1e-8 relative (the interpolant's series is cut where its tail is 1e-6,
/// [`super::strength::CHEB_TAIL`], which moves η by ~1e-9; at 1e-9 it had held 1e-9).
#[test]
fn interpolated_eta_agrees_with_the_refined_quadrature_on_shipped_cases() {
    let mut checked = 0;
    for case in WITH_EVENTS {
        let sc = shipped(case);
        let dec = Decoupler::new(&sc.model, sc.output);
        let t = sc.time.times();
        let s = Samples::compute(&dec, &t).unwrap();
        let ev = crate::analysis::events::find(&dec, &s, &t);
        for p in find(&dec, &s, &ev, &t) {
            let (e64, br, k64) = strength(&dec, &s, &t, p.t, 64).unwrap();
            let (e, br_s, k) = strength_smooth(&dec, &s, &t, p.t)
                .unwrap_or_else(|| panic!("{case}: fallback at {}", p.t));
            assert!(
                (e - e64).abs() <= 1e-8 * e64,
                "{case} {}: {e} vs {e64}",
                p.t
            );
            assert_eq!(br, br_s, "{case} {}", p.t);
            // both polish the double root, whichever path reached it: they agree
            // to rounding (the Aberth means they start from differ by ~1e-9)
            assert!(
                (k - k64).norm() <= 1e-13 * (1.0 + k.norm()),
                "{case} {}: {k} vs {k64}",
                p.t
            );
            // and k* is a double root at t*: F and F_k vanish there relative to
            // the size of their terms (the rounding of t* moves F by ~F_t 1e-15)
            let eq = dec.at::<C64>(p.t).unwrap();
            let (f, fk) = roots::double_root_residuals(&eq.a, eq.n, k);
            assert!(f <= 1e-13, "{case} {}: |F| = {f} of the scale", p.t);
            assert!(fk <= 1e-12, "{case} {}: |F_k| = {fk} of the scale", p.t);
            assert_eq!(p.root, k);
            assert_eq!(p.eta, e);
            checked += 1;
        }
    }
    assert_eq!(checked, 15);
}

//! The decoupling against the paper's printed equations, derived by hand from
//! Table 1 with V = 150 t/(10 + t). Where the scan's numbers differ from what Table 1
//! implies, the test says so and checks the derivation, never the misprint.

use super::*;
use crate::model::{Dof, LinearModel, VelocityLaw};
use crate::scenario::Scenario;

fn table1(dof: Dof, mw_row_i: bool) -> LinearModel {
    LinearModel {
        dof,
        g: 32.2,
        law: VelocityLaw::Hyperbolic {
            v0: 0.0,
            v1: 150.0,
            t_half: 10.0,
        },
        derivatives: Scenario::table1_derivatives(mw_row_i),
    }
}

/// Relative agreement for quantities computed two ways in double precision.
const TIGHT: f64 = 1e-11;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1e-12)
}

#[test]
fn eq_4_18_two_dof_u() {
    // (1 + 0.1t)u''' + (0.3 + 0.081t)u'' + (0.02 + 0.0122t)u' + 0.483u = 0.
    // The paper prints 0.48 for g M_u(0) = 32.2 · 0.015 = 0.483, and "u'''" twice
    // (the second term is u''; scenario.md notes it).
    let m = table1(Dof::Two, true);
    let d = Decoupler::new(&m, Output::U);
    assert_eq!(d.order(), 3);
    for t in [0.0, 1.0, 7.5, 20.0, 55.0] {
        let e = d.at(t).expect("regular");
        let p3 = 1.0 + 0.1 * t;
        let want = [0.483 / p3, (0.02 + 0.0122 * t) / p3, (0.3 + 0.081 * t) / p3];
        for j in 0..3 {
            assert!(
                close(e.a[j], want[j], TIGHT),
                "t={t} a{j}: {} vs {}",
                e.a[j],
                want[j]
            );
        }
        // da/dt of a₀ = 0.483/(1 + 0.1t)
        assert!(close(e.da[0], -0.0483 / (p3 * p3), TIGHT), "t={t}");
    }
}

#[test]
fn eq_4_19_two_dof_theta_with_its_misprint() {
    // Derived from Eq. 4.17 with Table 1 (M_u'/M_u = −1/(10+t), M_q' = −5.1/(10+t)²):
    // (1+0.1t)²θ''' + (0.4+0.081t)(1+0.1t)θ'' + (0.081 + 0.0203t + 0.00122t²)θ'
    //   + 0.483(1+0.1t)θ = 0.
    // The scan prints 0.0183t in the θ' coefficient: a misprint (0.0203 follows).
    let m = table1(Dof::Two, true);
    let d = Decoupler::new(&m, Output::Theta);
    for t in [0.0, 2.0, 10.0, 33.0] {
        let e = d.at(t).expect("regular");
        let p = 1.0 + 0.1 * t;
        let want = [
            0.483 / p,
            (0.081 + 0.0203 * t + 0.00122 * t * t) / (p * p),
            (0.4 + 0.081 * t) / p,
        ];
        for j in 0..3 {
            assert!(
                close(e.a[j], want[j], TIGHT),
                "t={t} a{j}: {} vs {}",
                e.a[j],
                want[j]
            );
        }
        let misprint = (0.081 + 0.0183 * t + 0.00122 * t * t) / (p * p);
        if t > 0.0 {
            assert!(
                !close(e.a[1], misprint, 1e-3),
                "the printed 0.0183 must not fit"
            );
        }
    }
}

#[test]
fn eq_4_20_two_dof_w() {
    let m = table1(Dof::Two, true);
    let d = Decoupler::new(&m, Output::W);
    assert_eq!(d.order(), 1);
    for t in [0.0, 3.0, 40.0] {
        let e = d.at(t).expect("regular");
        let want = (0.1 + 0.07 * t) / (1.0 + 0.1 * t);
        assert!(close(e.a[0], want, TIGHT));
    }
}

/// Table 1's derivatives with their exact time derivatives, by hand, for Eq. 4.23.
struct Hand {
    xu: f64,
    zw: f64,
    zu: f64,
    mq: f64,
    mq1: f64,
    mu: f64,
    mu1: f64,
    mw: f64,
    mw1: f64,
    v: f64,
}

fn hand(t: f64) -> Hand {
    let v = 150.0 * t / (10.0 + t);
    let v1 = 1500.0 / (10.0 + t).powi(2);
    let mw = -(-0.02 + 0.00025 * v) * v / 150.0;
    let mw1 = -(0.00025 * v / 150.0 + (-0.02 + 0.00025 * v) / 150.0) * v1;
    Hand {
        xu: -0.2,
        zw: -(0.1 + 0.004 * v),
        zu: -0.25 * v / (10.0 + v),
        mq: -(0.1 + 0.0034 * v),
        mq1: -0.0034 * v1,
        mu: -0.015 * (-1.0 + v / 150.0),
        mu1: -0.015 * v1 / 150.0,
        mw,
        mw1,
        v,
    }
}

#[test]
fn eq_4_23_three_dof_u_leading_coefficients() {
    // X_u is constant in Table 1, so Eq. 4.23's a₃ and a₂ reduce to
    // a₃ = −(X_u + Z_w + M_q + M_w'/M_w),
    // a₂ = X_uZ_w + Z_wM_q + M_qX_u − V M_w − M_q' + (M_w'/M_w)(X_u + M_q).
    let m = table1(Dof::Three, true);
    let d = Decoupler::new(&m, Output::U);
    for t in [1.0, 5.0, 14.0, 30.0, 59.0] {
        let e = d.at(t).expect("regular");
        let h = hand(t);
        let r = h.mw1 / h.mw;
        let a3 = -(h.xu + h.zw + h.mq + r);
        let a2 = h.xu * h.zw + h.zw * h.mq + h.mq * h.xu - h.v * h.mw - h.mq1 + r * (h.xu + h.mq);
        assert!(close(e.a[3], a3, 1e-10), "t={t}: a3 {} vs {a3}", e.a[3]);
        assert!(close(e.a[2], a2, 1e-10), "t={t}: a2 {} vs {a2}", e.a[2]);
        // Eq. 4.23's u' and u coefficients have no terms in V' although the plunge
        // equation carries V q: printed with X_u' = 0 its u coefficient reads
        // a₀ = g(Z_u M_w − Z_w M_u − (M_w'/M_w) M_u − M_u'), which does not follow
        // from Table 1 (off by 10–40 %). The derived a₀, a₁ are checked instead by
        // integrating the scalar equation alone (analysis::tests).
        let a0_printed = 32.2 * (h.zu * h.mw - h.zw * h.mu - r * h.mu - h.mu1);
        if t < 20.0 {
            // (late in the transition V' is small and the omission matters less)
            assert!(
                !close(e.a[0], a0_printed, 0.05),
                "t={t}: a0 {} vs {a0_printed}",
                e.a[0]
            );
        }
    }
}

#[test]
fn eq_4_26_factors_of_p4_and_p3() {
    // p₄ = (10+16t)(10+t)³(−0.2+0.0175t)t and
    // p₃ = (2 − 1.35t − 0.232t² + 0.02643t³)(10+16t)(10+t)², so a₃ = p₃/p₄ =
    // (2 − 1.35t − 0.232t² + 0.02643t³)/((10+t)(−0.2+0.0175t)t). The printed cubic
    // is rounded to 3–4 digits: 2e-3 relative.
    let m = table1(Dof::Three, true);
    let d = Decoupler::new(&m, Output::U);
    for t in [2.0, 6.0, 20.0, 45.0] {
        let e = d.at(t).expect("regular");
        let printed = (2.0 - 1.35 * t - 0.232 * t * t + 0.02643 * t.powi(3))
            / ((10.0 + t) * (-0.2 + 0.0175 * t) * t);
        assert!(
            close(e.a[3], printed, 2e-3),
            "t={t}: {} vs {printed}",
            e.a[3]
        );
    }
    // p₄'s factor (−0.2 + 0.0175t) vanishes at t = 0.2/0.0175 = 11.4286 — the singular
    // point the text names: det O changes sign there.
    let ts = 0.2 / 0.0175;
    assert!(d.det_rel(ts - 1e-3).signum() != d.det_rel(ts + 1e-3).signum());
    assert!(d.at(ts).is_err(), "det O must vanish at t = {ts}");
}

#[test]
fn misprints_of_eq_4_26_lower_coefficients_are_not_followed() {
    // Eq. 4.26's p₂, p₁, p₀ do not follow from Table 1 (nor from Eq. 4.23's p₂): the
    // derived a_j (checked by integrating the scalar equation alone) differ from the
    // printed p_j/p₄ by far more than the rounding of the printed digits:
    // a₂ at t = 1: −0.146 vs printed −0.274; a₀ at t = 30: 0.105 vs 0.077.
    let m = table1(Dof::Three, true);
    let d = Decoupler::new(&m, Output::U);
    let p4 = |t: f64| (10.0 + 16.0 * t) * (10.0 + t).powi(3) * (-0.2 + 0.0175 * t) * t;
    let t: f64 = 1.0;
    let p2 = (60.0 + 13.7 * t - 10.4875 * t * t + 4.19 * t.powi(3) - 0.9988 * t.powi(4)
        + 0.058 * t.powi(5))
        * (10.0 + 16.0 * t);
    let e = d.at(t).expect("regular");
    assert!(
        !close(e.a[2], p2 / p4(t), 0.3),
        "a2 {} vs printed {}",
        e.a[2],
        p2 / p4(t)
    );
    let t: f64 = 30.0;
    let p0 = 3.22
        * (10.0 + t)
        * (30.3 + 23.07 * t - 15.7 * t * t - 1.4573 * t.powi(3)
            + 0.0034 * t.powi(4)
            + 0.0095 * t.powi(5));
    let e = d.at(t).expect("regular");
    assert!(
        !close(e.a[0], p0 / p4(t), 0.2),
        "a0 {} vs printed {}",
        e.a[0],
        p0 / p4(t)
    );
    // … while the leading coefficient agrees there to the printed digits
    let p3 = (2.0 - 1.35 * t - 0.232 * t * t + 0.02643 * t.powi(3))
        * (10.0 + 16.0 * t)
        * (10.0 + t).powi(2);
    assert!(close(e.a[3], p3 / p4(t), 2e-3));
}

#[test]
fn constant_coefficients_reduce_to_eq_4_24() {
    // With constant derivatives (V fixed: linear law with accel = 0) Eq. 4.23 becomes
    // Eq. 4.24: the characteristic polynomial of A.
    let mut m = table1(Dof::Three, false);
    m.law = VelocityLaw::Linear {
        v0: 80.0,
        accel: 0.0,
    };
    let d = Decoupler::new(&m, Output::U);
    let e = d.at(3.0).expect("regular");
    let a = m.a_value(3.0);
    let mat = nalgebra::Matrix4::from_fn(|i, j| a[i][j]);
    // Characteristic polynomial coefficients via Faddeev–LeVerrier.
    let mut mk = nalgebra::Matrix4::<f64>::zeros();
    let mut c = [0.0; 5];
    c[4] = 1.0;
    for k in 1..=4 {
        mk = mat * mk + nalgebra::Matrix4::identity() * c[5 - k];
        c[4 - k] = -(mat * mk).trace() / k as f64;
    }
    for j in 0..4 {
        assert!(close(e.a[j], c[j], 1e-10), "a{j}: {} vs {}", e.a[j], c[j]);
    }
}

#[test]
fn batched_equations_are_the_single_ones_bit_for_bit() {
    // Every shipped scenario on its grid, and the 3-DOF M_w (i) u equation on a grid
    // through its singular point t = 0 (a lane that fails beside lanes that do not);
    // 2001 samples leave a remainder of 1 after the batches of 4.
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenarios");
    let mut checked = 0;
    for entry in std::fs::read_dir(dir).expect("assets/scenarios") {
        let path = entry.expect("entry").path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let s = Scenario::from_file(&path).expect("shipped scenario parses");
        let d = Decoupler::new(&s.model, s.output);
        let t = s.time.times();
        let batched = d.at_all(&t);
        assert_eq!(batched.len(), t.len());
        for (&tj, b) in t.iter().zip(&batched) {
            assert_eq!(*b, d.at(tj), "{} at t = {tj}", path.display());
        }
        checked += 1;
    }
    assert!(checked >= 7, "only {checked} scenarios found");

    let m = table1(Dof::Three, true);
    let d = Decoupler::new(&m, Output::U);
    let t: Vec<f64> = (0..23).map(|j| -0.5 + 0.05 * j as f64).collect();
    let batched = d.at_all(&t);
    assert!(batched.iter().any(|b| b.is_err()), "t = 0 is singular");
    assert!(batched.iter().any(|b| b.is_ok()));
    for (&tj, b) in t.iter().zip(&batched) {
        assert_eq!(*b, d.at(tj), "t = {tj}");
    }
}

/// `solve_small` against nalgebra's LU on a system whose first column forces pivot
/// swaps, for every order; `None` for an exactly singular O and for one whose
/// determinant is below the decoupling's relative threshold.
#[test]
fn solve_small_against_nalgebra_and_its_singular_test() {
    let m = [
        [0.1, 2.0, -1.0, 0.5],
        [-3.0, 0.2, 1.0, 1.0],
        [0.5, -1.0, 4.0, -2.0],
        [7.0, 1.0, 0.3, 2.0],
    ];
    let b = [1.0, -2.0, 0.5, 3.0];
    for n in 1..=4 {
        let x = solve_small(m, b, n).expect("regular");
        let mm = nalgebra::DMatrix::from_fn(n, n, |i, j| m[i][j]);
        let want = mm
            .lu()
            .solve(&nalgebra::DVector::from_fn(n, |i, _| b[i]))
            .unwrap();
        for i in 0..n {
            assert!(
                (x[i] - want[i]).abs() <= 1e-14 * want.amax().max(1.0),
                "n {n}, x{i}"
            );
        }
    }
    // rows 2 and 3 equal: exactly singular
    let mut s = m;
    s[2] = s[1];
    assert!(solve_small(s, b, 4).is_none());
    // row 3 = row 1 + 1e-15·e₀: det ~1e-15 of its Hadamard bound, below 1e-13
    let mut s = m;
    s[3] = s[1];
    s[3][0] += 1e-15;
    assert!(solve_small(s, b, 4).is_none());
    // the same nudge at 1e-9 is regular again
    s[3][0] = m[1][0] + 1e-9;
    assert!(solve_small(s, b, 4).is_some());
    // the bound is over the rows, as the decoupling's over the rows c_k of O: here
    // det / Π‖row‖ = 1e-6 (regular) while det / Π‖column‖ = 1e-14 (the column
    // bound refused the start of a stiff 3-DOF u scenario whose O the decoupling
    // had accepted)
    let mut m2 = [[0.0; MAX_ORDER]; MAX_ORDER];
    m2[0][0] = 1.0;
    m2[0][1] = 1e6;
    m2[1][1] = 1e-8;
    let x = solve_small(m2, [3.0, 2e-8, 0.0, 0.0], 2).expect("regular by the row bound");
    assert!(
        (x[1] - 2.0).abs() <= 1e-15 && (x[0] - (3.0 - 2e6)).abs() <= 1e-14 * 2e6,
        "{x:?}"
    );
}

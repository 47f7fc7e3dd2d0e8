//! The four approximations of export.md, with the c_i fixed by the initial
//! conditions at time.start (Σ c_i A_i(t₀) k_i(t₀)^m = y^(m)(t₀), m < n).
//!
//! - frozen: the constant-coefficient solution with F frozen at t₀, computed as
//!   e₁ᵀ exp(C (t − t₀)) Y₀ with the companion matrix C (also right for repeated roots);
//! - fast: Σ c_i e^{τ_i};
//! - composite: Σ c_i A_i e^{τ_i}, A_i = (∂F/∂k)^{−1/2} γ_i (Eq. 2.12, γ of Eq. 2.13);
//! - composite_gamma1: Σ c_i (∂F/∂k)^{−1/2} e^{τ_i}.

use super::clocks::Integrals;
use super::decouple::{Decoupler, MAX_ORDER};
use super::events::Events;
use super::samples::Samples;
use super::solution::Solution;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64 as C64;

/// Samples closer than this many steps to a singular point are reported as null:
/// the pole branch's terms are there dominated by rounding.
pub const SINGULAR_NULL_STEPS: f64 = 1.0;

fn vandermonde(k: &[C64], amp: &[C64], y0: &[f64], n: usize) -> Option<Vec<C64>> {
    let mut m = DMatrix::<C64>::zeros(n, n);
    for j in 0..n {
        let mut p = amp[j];
        for r in 0..n {
            m[(r, j)] = p;
            p *= k[j];
        }
    }
    let rhs = DVector::from_iterator(n, y0[..n].iter().map(|&y| C64::new(y, 0.0)));
    let c = m.clone().lu().solve(&rhs)?;
    // reject an ill-conditioned fit (repeated roots at the start)
    let resid = (&m * &c - &rhs).norm();
    let ok = c.iter().all(|z| z.re.is_finite() && z.im.is_finite())
        && resid <= 1e-8 * (1.0 + rhs.norm());
    ok.then(|| c.iter().copied().collect())
}

pub fn fill(
    sol: &mut Solution,
    s: &Samples,
    ig: &Integrals,
    ev: &Events,
    y0: &[f64; MAX_ORDER],
    _dec: &Decoupler,
) {
    let n = s.n;
    let len = sol.t.len();
    sol.clocks = ig.tau.iter().map(|r| r[..n].to_vec()).collect();
    sol.amplitudes = ig
        .ln_a
        .iter()
        .map(|r| r[..n].iter().map(|x| x.map(|z| z.exp())).collect())
        .collect();
    sol.responses.frozen = frozen(s, y0, &sol.t);
    let none = vec![None; len];
    let (Some(k0), Some(a0)) = (s.roots.first().copied().flatten(), sol.amplitudes.first()) else {
        sol.warnings
            .push("no roots at time.start: approximations unavailable".into());
        sol.responses.fast = none.clone();
        sol.responses.composite = none.clone();
        sol.responses.composite_gamma1 = none;
        return;
    };
    let ones = vec![C64::new(1.0, 0.0); n];
    let a0: Option<Vec<C64>> = a0.iter().copied().collect();
    let c_fast = vandermonde(&k0[..n], &ones, y0, n);
    let c_comp = a0.and_then(|a| vandermonde(&k0[..n], &a, y0, n));
    if c_fast.is_none() || c_comp.is_none() {
        sol.warnings.push(
            "repeated characteristic roots at time.start: the c_i of the multiple-scales \
             approximations cannot be fixed"
                .into(),
        );
    }
    let h = if len > 1 { sol.t[1] - sol.t[0] } else { 1.0 };
    let near_singular = |tj: f64| {
        ev.singulars
            .iter()
            .any(|e| (tj - e.point.t).abs() < SINGULAR_NULL_STEPS * h)
    };
    // Branches that are an exact conjugate pair from the start (and never meet another
    // branch) carry conjugate clocks, amplitudes and c_i: their sum is 2 Re of one.
    let k_start = &k0[..n];
    let in_transition = |i: usize| {
        ev.transitions
            .iter()
            .any(|tr| tr.point.branches.0 == i || tr.point.branches.1 == i)
    };
    let mut weight = [1.0f64; MAX_ORDER];
    for i in 0..n {
        if k_start[i].im > 0.0
            && !in_transition(i)
            && let Some(j) = (0..n).find(|&j| {
                j != i && k_start[j] == k_start[i].conj() && weight[j] == 1.0 && !in_transition(j)
            })
        {
            weight[i] = 2.0;
            weight[j] = 0.0;
        }
    }
    let mut fast = Vec::with_capacity(len);
    let mut comp = Vec::with_capacity(len);
    let mut g1 = Vec::with_capacity(len);
    let zero = C64::new(0.0, 0.0);
    for j in 0..len {
        if near_singular(sol.t[j]) {
            fast.push(None);
            comp.push(None);
            g1.push(None);
            continue;
        }
        let (mut yf, mut yc, mut yg) = (Some(0.0), Some(0.0), Some(0.0));
        for i in 0..n {
            if weight[i] == 0.0 {
                continue;
            }
            let w = weight[i];
            let Some(tau) = ig.tau[j][i] else {
                yf = None;
                yc = None;
                yg = None;
                continue;
            };
            let e_tau = tau.exp();
            if let Some(c) = &c_fast {
                yf = yf.map(|y| y + w * (c[i] * e_tau).re);
            }
            match (&c_comp, sol.amplitudes[j][i]) {
                (Some(c), Some(a)) => yc = yc.map(|y| y + w * (c[i] * a * e_tau).re),
                _ => yc = None,
            }
            match (&c_comp, ig.ln_fk[j][i]) {
                (Some(c), Some(lf)) => yg = yg.map(|y| y + w * (c[i] * (tau - 0.5 * lf).exp()).re),
                _ => yg = None,
            }
        }
        if c_fast.is_none() {
            yf = None;
        }
        if c_comp.is_none() {
            yc = None;
            yg = None;
        }
        let _ = zero;
        let fin = |y: Option<f64>| y.filter(|v| v.is_finite());
        fast.push(fin(yf));
        comp.push(fin(yc));
        g1.push(fin(yg));
    }
    sol.c_fast = c_fast.unwrap_or_default();
    sol.c_composite = c_comp.unwrap_or_default();
    sol.responses.fast = fast;
    sol.responses.composite = comp;
    sol.responses.composite_gamma1 = g1;
}

/// e₁ᵀ exp(C (t_j − t₀)) Y₀, stepping with exp(C h) on the uniform grid.
fn frozen(s: &Samples, y0: &[f64; MAX_ORDER], t: &[f64]) -> Vec<Option<f64>> {
    let n = s.n;
    let len = t.len();
    let Some(Some(eq)) = s.eq.first() else {
        return vec![None; len];
    };
    let mut c = DMatrix::<f64>::zeros(n, n);
    for r in 0..n - 1 {
        c[(r, r + 1)] = 1.0;
    }
    for j in 0..n {
        c[(n - 1, j)] = -eq.a[j];
    }
    let h = if len > 1 { t[1] - t[0] } else { 0.0 };
    let step = (c * h).exp();
    let mut y = DVector::from_iterator(n, y0[..n].iter().copied());
    let mut out = Vec::with_capacity(len);
    for _ in 0..len {
        out.push(Some(y[0]).filter(|v| v.is_finite()));
        y = &step * y;
    }
    out
}

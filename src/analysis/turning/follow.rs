//! The roots continued into complex time along a segment, Newton from the tangent
//! prediction, sub-stepped where a root would move too far towards another.

use crate::analysis::decouple::{Decoupler, MAX_ORDER};
use crate::analysis::roots::{self, Roots};
use crate::analysis::samples::{Samples, point_at, rates};
use num_complex::Complex64 as C64;

/// Roots on a branch with their rates dk/dt: the rates predict the next point.
pub(super) type Followed = (Roots, Roots);

/// The roots at complex t matched to the predictions `pred`, with their rates
/// dk/dt = −F_t/F_k.
pub fn roots_at(dec: &Decoupler, t: C64, pred: &Roots) -> Option<Followed> {
    let eq = dec.at::<C64>(t).ok()?;
    let r = roots::solve_matched_complex(&eq.a, eq.n, pred)?;
    Some((r, complex_rates(&eq.a, &eq.da, eq.n, &r)))
}

/// dk_i/dt = −F_t/F_k at the roots of the monic F with complex coefficients `a` and
/// t-derivatives `da` (zero where F_k vanishes or the quotient is not finite: the
/// prediction is then the point itself).
fn complex_rates(a: &[C64], da: &[C64], n: usize, r: &Roots) -> Roots {
    let mut dk = [C64::new(0.0, 0.0); MAX_ORDER];
    for i in 0..n {
        let k = r[i];
        // Horner for F_k = n k^{n−1} + Σ j a_j k^{j−1} and F_t = Σ a_j' k^j
        let (mut fk, mut ft) = (C64::new(n as f64, 0.0), da[n - 1]);
        for j in (1..n).rev() {
            fk = fk * k + j as f64 * a[j];
            ft = ft * k + da[j - 1];
        }
        let q = -ft / fk;
        if q.re.is_finite() && q.im.is_finite() {
            dk[i] = q;
        }
    }
    dk
}

/// The roots followed from `from` (at t0) to t1 along the segment, sub-stepping where
/// a root would move more than a third of the way to its nearest neighbour. Newton
/// starts from the tangent k + (t1 − t0) dk/dt: from the point itself it took ~5
/// iterations a root between the nodes of η's interpolation.
pub(super) fn follow(
    dec: &Decoupler,
    n: usize,
    t0: C64,
    from: &Followed,
    t1: C64,
    depth: u32,
) -> Option<Followed> {
    let (k0, dk0) = from;
    let mut pred = *k0;
    for i in 0..n {
        let p = k0[i] + dk0[i] * (t1 - t0);
        if p.re.is_finite() && p.im.is_finite() {
            pred[i] = p;
        }
    }
    let r = roots_at(dec, t1, &pred)?;
    let mut ok = true;
    for i in 0..n {
        let mut sep = f64::INFINITY;
        for j in 0..n {
            if j != i {
                sep = sep.min(roots::abs(k0[i] - k0[j]));
            }
        }
        // a root repeated exactly (k = 0 twice, with derivatives zeroed) has no
        // neighbour distance to measure against: bisecting for it only multiplied
        // the solves, 2^depth of them
        if sep > 1e-12 * (1.0 + roots::abs(k0[i])) && roots::abs(r.0[i] - k0[i]) > sep / 3.0 {
            ok = false;
        }
    }
    if ok || depth == 0 {
        return Some(r);
    }
    let mid = 0.5 * (t0 + t1);
    let rm = follow(dec, n, t0, from, mid, depth - 1)?;
    follow(dec, n, mid, &rm, t1, depth - 1)
}

/// Roots on the real axis at x, in the grid's branch order, with their rates.
pub(super) fn real_roots_at(dec: &Decoupler, s: &Samples, t: &[f64], x: f64) -> Option<Followed> {
    let len = t.len();
    if len == 0 {
        return None;
    }
    let h = if len > 1 { t[1] - t[0] } else { 1.0 };
    let j = (((x - t[0]) / h).round().max(0.0) as usize).min(len - 1);
    let pred = s.roots[j]?;
    if (x - t[j]).abs() < 1e-12 {
        return Some((pred, rates(s.partials[j].as_ref()?, s.n)));
    }
    point_at(dec, x, &pred).map(|p| (p.roots, rates(&p.partials, s.n)))
}

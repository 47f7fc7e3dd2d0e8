//! The grid rules away from events — the Hermite rule for τ, the four-point rule for
//! ln A — with the error estimates that send an interval the grid does not resolve
//! to adaptive quadrature instead.

use super::*;
use crate::analysis::decouple::MAX_ORDER;
use crate::analysis::events::SingularEvent;
use crate::analysis::roots::{self, Roots};
use crate::analysis::samples::Samples;
use num_complex::Complex64 as C64;

/// What the grid rules read at one sample: F_t/F_k (k' = −F_t/F_k) and d ln A/dt,
/// NaN where the sample has no equation (and d ln A/dt also where not finite).
#[derive(Clone, Copy)]
pub(super) struct GridRow {
    pub(super) q: [C64; MAX_ORDER],
    pub(super) g: [C64; MAX_ORDER],
}

pub(super) const NAN: C64 = C64::new(f64::NAN, f64::NAN);

/// The grid rows around interval j, t_{j−3} ..= t_{j+4}, each computed once as the
/// sweep reaches it (the stencils read every row several times).
pub(super) struct Ring([GridRow; 8]);

impl Ring {
    pub(super) fn new() -> Self {
        let blank = GridRow {
            q: [NAN; MAX_ORDER],
            g: [NAN; MAX_ORDER],
        };
        Ring([blank; 8])
    }
    /// Sample k's row (the caller keeps k within the eight rows held).
    pub(super) fn at(&self, k: usize) -> &GridRow {
        &self.0[k & 7]
    }
    /// (written in place: a row built on the stack and copied in had its copy
    /// stall on the loads of the pieces just stored, perf)
    pub(super) fn fill(&mut self, s: &Samples, k: usize) {
        grid_row_into(s, k, &mut self.0[k & 7]);
    }
}

/// Sample j's [`GridRow`].
pub(super) fn grid_row(s: &Samples, j: usize) -> GridRow {
    let mut row = GridRow {
        q: [NAN; MAX_ORDER],
        g: [NAN; MAX_ORDER],
    };
    grid_row_into(s, j, &mut row);
    row
}

/// Sample j's [`GridRow`] into `row`.
pub(super) fn grid_row_into(s: &Samples, j: usize, row: &mut GridRow) {
    row.q = [NAN; MAX_ORDER];
    row.g = [NAN; MAX_ORDER];
    let (Some(Some(p)), Some(Some(r))) = (s.partials.get(j), s.roots.get(j)) else {
        return;
    };
    for i in 0..s.n {
        // the second root of an exact conjugate pair has the conjugate partials, so
        // conjugating gives the same values as the arithmetic (it is sign-symmetric)
        if let Some(m) = roots::earlier_conjugate(r, i) {
            row.q[i] = row.q[m].conj();
            row.g[i] = row.g[m].conj();
            continue;
        }
        row.q[i] = p[i].ft / p[i].fk;
        let g = g_amp_of(&p[i]);
        if finite(g) {
            row.g[i] = g;
        }
    }
}

/// Largest estimated error of the Hermite rule on one interval (absolute, in τ)
/// accepted from the grid; above it the interval is integrated by adaptive 5-point
/// Gauss–Legendre with the roots solved at its nodes ([`adaptive_interval`]). Where
/// the grid does not resolve a root — a pole just before time.start, k falling from
/// 5.7 to 2.9 over the first two 0.075 s steps; two roots passing within ~0.1 of
/// each other (a complex turning point 0.014 s off the real axis, a 0.074 s grid) —
/// the estimate reaches 3e-5 and the clocks were 1e-4 off a finer grid's. At 1e-8
/// the accepted intervals' errors still added up to 1.3e-8 on Table 1's 3-DOF θ
/// case (against a 16× finer grid); at 2e-9 it is 2.7e-9, for 17 of its 2000
/// intervals refined (0.16 ms of its 3.6 ms recompute; 4 intervals and 0.06 ms on
/// the 3-DOF u case).
pub(super) const HERMITE_TOL: f64 = 2e-9;

/// Whether the Hermite rule's error on [t_j, t_{j+1}] is estimated above
/// [`HERMITE_TOL`], from the sample values alone: against the four-point rule
/// h/24 (−k₋₁ + 13k₀ + 13k₁ − k₂), whose error constant is 11/720 to the Hermite
/// rule's 1/720 (both times h⁵ k⁗, opposite signs), the difference is 12× the
/// Hermite error; one-sided at the grid's ends, against h/24 (9k₀ + 19k₁ − 5k₂ + k₃)
/// (19/720), 20×, or its mirror h/24 (k₋₂ − 5k₋₁ + 19k₀ + 9k₁) on the last interval
/// (which had no check: a transition point 1.4 steps before the grid's end left its
/// clock 8e-7 off). `false` where the stencil lacks a sample.
#[inline(always)] // (out of line once it had a second caller: 1.5 % of a 3-DOF recompute)
pub(super) fn unresolved(s: &Samples, j: usize, i: usize, h: f64, dk: C64) -> bool {
    let k = |m: usize| s.roots.get(m).and_then(|r| r.as_ref()).map(|r| r[i]);
    let (Some(k0), Some(k1)) = (k(j), k(j + 1)) else {
        return false;
    };
    let (rule, ratio) = match (j.checked_sub(1).and_then(k), k(j + 2)) {
        (Some(km), Some(k2)) => (h / 24.0 * (-km + 13.0 * k0 + 13.0 * k1 - k2), 12.0),
        _ => match (k(j + 2), k(j + 3)) {
            (Some(k2), Some(k3)) => (h / 24.0 * (9.0 * k0 + 19.0 * k1 - 5.0 * k2 + k3), 20.0),
            // the grid's last interval: the mirror rule
            _ => match (j.checked_sub(2).and_then(k), j.checked_sub(1).and_then(k)) {
                (Some(kmm), Some(km)) => (h / 24.0 * (kmm - 5.0 * km + 19.0 * k0 + 9.0 * k1), 20.0),
                _ => return false,
            },
        },
    };
    let bound = ratio * HERMITE_TOL;
    (dk - rule).norm_sqr() > bound * bound
}

/// Largest estimated error of the four-point rule for Δ ln A on one interval (the
/// relative error it leaves in A) accepted from the grid. The accepted intervals'
/// errors add up to 1e-7 – 5e-7 of A on the shipped 3-DOF cases (against 8× finer
/// grids); at this bound one interval alone stays below that sum, and 2 of the 2000
/// intervals of the 3-DOF u case are refined (at 2e-9, the clocks' bound, 135 were,
/// for amplitudes 10× closer to the finer grid's).
pub(super) const LN_A_TOL: f64 = 1e-7;

/// Whether the four-point rule's error for Δ ln A on [t_j, t_{j+1}], c h⁵ g⁗ with
/// g = d ln A/dt, is estimated above [`LN_A_TOL`]: c = 11/720 for the centred rule,
/// 19/720 for the one-sided ones on the grid's first and last intervals, and g⁗ from
/// the fourth difference of the five samples nearest the interval (t_{j−1} …
/// t_{j+3}, shifted inwards at the grid's ends). [`unresolved`] watches k alone, and
/// where two roots nearly meet g ~ 1/F_k² peaks far more sharply than k bends: a
/// complex turning point 0.038 s off the axis (η = 4e-4, a 0.0147 s grid) passed
/// its test, and the amplitude of one branch came out 6.4e-4 off, six times the
/// disagreement of the coarser grids around it. `false` where a value of the
/// stencil is not finite, or the grid has fewer than five samples.
#[inline(always)] // (out of line with its two callers, like [`unresolved`]: 2 % by perf)
pub(super) fn ln_a_unresolved(ring: &Ring, j: usize, i: usize, len: usize, h: f64) -> bool {
    if len < 5 {
        return false;
    }
    let first = j.saturating_sub(1).min(len - 5);
    let g = |m: usize| ring.at(first + m).g[i];
    let d4 = g(0) - 4.0 * g(1) + 6.0 * g(2) - 4.0 * g(3) + g(4);
    let centred = j >= 1 && j + 2 < len;
    let c = if centred { 11.0 / 720.0 } else { 19.0 / 720.0 };
    let bound = LN_A_TOL / (c * h);
    finite(d4) && d4.norm_sqr() > bound * bound
}

/// Δτ of branch i over one grid interval by the Hermite rule, h/2 (k₀ + k₁) +
/// h²/12 (k₁' − k₀'), with k' = −q (q = F_t/F_k from the grid rows).
#[inline(always)]
pub(super) fn hermite_dk(r0: &Roots, r1: &Roots, q0: &Roots, q1: &Roots, i: usize, h: f64) -> C64 {
    0.5 * h * (r0[i] + r1[i]) + h * h / 12.0 * (q1[i] - q0[i])
}

/// Whether the grid rules' checks ([`unresolved`] on k, [`ln_a_unresolved`] on ln A)
/// fail on an event window's interval for a branch other than those `skip`ped —
/// the pair of a transition (k − k_c ~ √(t − t_c)) and the branch with a pole —
/// whose integrands are smooth there unless the grid does not resolve them. A
/// near-miss of a pole branch with another 0.087 s off the axis, 8.5 steps of
/// 0.1 s before the pole, escaped [`near_coalescence`] (its cubic of (k_a − k_b)²
/// from the interval's ends put no zero near it: the pole branch bends away), and
/// the other branch's amplitude came out 3.4e-4 off the grids around it.
pub(super) fn unresolved_besides(
    s: &Samples,
    ring: &Ring,
    j: usize,
    len: usize,
    h: f64,
    skip: &[bool; MAX_ORDER],
) -> bool {
    let (Some(r0), Some(r1)) = (s.roots[j].as_ref(), s.roots[j + 1].as_ref()) else {
        return false;
    };
    let (q0, q1) = (&ring.at(j).q, &ring.at(j + 1).q);
    (0..s.n).filter(|&i| !skip[i]).any(|i| {
        let dk = hermite_dk(r0, r1, q0, q1, i, h);
        (finite(dk) && unresolved(s, j, i, h, dk)) || ln_a_unresolved(ring, j, i, len, h)
    })
}

/// The branches [`unresolved_besides`] leaves out in a transition window's interval:
/// the pairs whose windows hold it and the branch of a singular point's pole.
pub(super) fn skip_in_window(
    carried: &[bool; MAX_ORDER],
    pole: Option<&SingularEvent>,
) -> [bool; MAX_ORDER] {
    let mut skip = *carried;
    if let Some(sp) = pole {
        skip[sp.point.branch] = true;
    }
    skip
}

/// One interval with both samples present and no event: the Hermite rule for τ and
/// the four-point rule for ln A (centred when j − 1 and j + 2 have finite values).
/// `false`, with nothing added, where a branch's Hermite error estimate is above
/// [`HERMITE_TOL`] or its four-point estimate for ln A above [`LN_A_TOL`]: the grid
/// does not resolve k, or ln A, there.
#[inline] // (inlined into [`integrate`], its one caller, as when the two shared a file)
pub(super) fn regular_interval(
    s: &Samples,
    ring: &Ring,
    j: usize,
    len: usize,
    h: f64,
    tau: &mut Row,
    ln_a: &mut Row,
) -> bool {
    let (Some(r0), Some(r1)) = (s.roots[j].as_ref(), s.roots[j + 1].as_ref()) else {
        return true;
    };
    let (row0, row1) = (ring.at(j), ring.at(j + 1));
    let rowm = (j >= 1).then(|| ring.at(j - 1));
    let row2 = (j + 2 < len).then(|| ring.at(j + 2));
    let mut dks = [C64::new(0.0, 0.0); MAX_ORDER];
    for i in 0..s.n {
        let dk = hermite_dk(r0, r1, &row0.q, &row1.q, i, h);
        if unresolved(s, j, i, h, dk) || ln_a_unresolved(ring, j, i, len, h) {
            return false;
        }
        dks[i] = dk;
    }
    for i in 0..s.n {
        let dk = dks[i];
        tau[i] = tau[i].map(|x| x + dk).filter(|x| finite(*x));
        let (f0, f1) = (row0.g[i], row1.g[i]);
        let fm = rowm.map_or(NAN, |r| r.g[i]);
        let f2 = row2.map_or(NAN, |r| r.g[i]);
        let da = if !(finite(f0) && finite(f1)) {
            None
        } else if finite(fm) && finite(f2) {
            Some(h / 24.0 * (-fm + 13.0 * f0 + 13.0 * f1 - f2))
        } else {
            // one-sided at the ends of the grid or of the data
            let g_at = |k: usize, i: usize| -> Option<C64> {
                let g = if k + 2 >= j && k <= j + 3 {
                    ring.at(k).g[i]
                } else {
                    grid_row(s, k).g[i]
                };
                finite(g).then_some(g)
            };
            four_point(&g_at, j, i, len, h)
        };
        ln_a[i] = ln_a[i].zip(da).map(|(a, b)| a + b).filter(|x| finite(*x));
    }
    true
}

/// Grids with fewer samples than this integrate every interval adaptively (at
/// solved nodes, with error control): the grid rules' error checks need stencils of
/// neighbouring samples that such grids do not have, or steps so long that the
/// fixed rules of the event windows are far from their error (an unseen 2-DOF w case
/// on 3 samples, where τ = ∫ Z_w dt is known in closed form, came out 3.2e-3 off; a
/// 3-DOF case on 5 samples 5.7e-2, its composite 9.7× max |exact|). The cost is a
/// few root solves an interval on at most this many intervals.
pub(super) const SHORT_GRID: usize = 64;

/// ∫ over [t_j, t_{j+1}] of a grid function by the four-point rule (one-sided at
/// the ends of the grid or of the data).
pub(super) fn four_point(
    g: &impl Fn(usize, usize) -> Option<C64>,
    j: usize,
    i: usize,
    len: usize,
    h: f64,
) -> Option<C64> {
    let f0 = g(j, i)?;
    let f1 = g(j + 1, i)?;
    let fm = if j >= 1 { g(j - 1, i) } else { None };
    let f2 = if j + 2 < len { g(j + 2, i) } else { None };
    Some(match (fm, f2) {
        (Some(fm), Some(f2)) => h / 24.0 * (-fm + 13.0 * f0 + 13.0 * f1 - f2),
        (None, Some(f2)) => match if j + 3 < len { g(j + 3, i) } else { None } {
            Some(f3) => h / 24.0 * (9.0 * f0 + 19.0 * f1 - 5.0 * f2 + f3),
            None => 0.5 * h * (f0 + f1),
        },
        (Some(fm), None) => match if j >= 2 { g(j - 2, i) } else { None } {
            Some(fmm) => h / 24.0 * (fmm - 5.0 * fm + 19.0 * f0 + 9.0 * f1),
            None => 0.5 * h * (f0 + f1),
        },
        (None, None) => 0.5 * h * (f0 + f1),
    })
}

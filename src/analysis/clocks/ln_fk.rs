//! Ln ∂F/∂k at every sample, its argument continued from sample to sample: the
//! γ = 1 amplitude (∂F/∂k)^{−1/2} and ln A = ln γ − ½ Ln F_k read it.

use super::*;
use crate::analysis::decouple::{Decoupler, MAX_ORDER};
use crate::analysis::events::Events;
use crate::analysis::roots::{self};
use crate::analysis::samples::{Samples, point_at};
use num_complex::Complex64 as C64;
use std::f64::consts::{PI, TAU};

/// `raw` moved by the multiple of 2π that brings it nearest `target` (only where
/// the turn over a step is not small: the first sample, a large turn, a singular
/// point crossed; elsewhere the continuation adds [`atan_small`] of the turn).
pub(super) fn nearest_branch(raw: f64, target: f64) -> f64 {
    if (target - raw).abs() < PI {
        return raw;
    }
    raw + TAU * ((target - raw) / TAU).round()
}

/// Largest |Im/Re| of F_k(t_j) conj F_k(t_prev) for which the turn of arg F_k over
/// the step is taken from [`atan_small`] (|turn| ≤ atan(1/16) ≈ 0.062 rad; the
/// steps of the shipped cases are far smaller) instead of from the principal atan2.
pub(super) const SMALL_TURN: f64 = 1.0 / 16.0;

/// x + x³ Σ c_m x^{2m} (m = 0 … 6), the odd series of [`atan_small`] and
/// [`atanh_small`]. The polynomial in y = x² is evaluated by Estrin's scheme
/// (dependency depth 4 instead of Horner's 7: this runs for every branch at every
/// sample).
#[inline]
pub(super) fn odd_series(x: f64, c: &[f64; 7]) -> f64 {
    let y = x * x;
    let y2 = y * y;
    let y4 = y2 * y2;
    let p01 = c[0] + c[1] * y;
    let p23 = c[2] + c[3] * y;
    let p45 = c[4] + c[5] * y;
    let p = (p01 + y2 * p23) + y4 * (p45 + y2 * c[6]);
    x + x * y * p
}

/// atan x for |x| ≤ [`SMALL_TURN`]: the Taylor series to x^15, truncation
/// x^17/17 ≤ 5e-21 |x| (below the rounding of the sum), odd like atan.
#[inline]
pub(super) fn atan_small(x: f64) -> f64 {
    const C: [f64; 7] = [
        -1.0 / 3.0,
        1.0 / 5.0,
        -1.0 / 7.0,
        1.0 / 9.0,
        -1.0 / 11.0,
        1.0 / 13.0,
        -1.0 / 15.0,
    ];
    odd_series(x, &C)
}

/// atanh x for |x| ≤ [`SMALL_TURN`]: the same series with every sign +, truncation
/// below x^17/17 · 1.004 ≤ 5e-21 |x|.
#[inline]
pub(super) fn atanh_small(x: f64) -> f64 {
    const C: [f64; 7] = [
        1.0 / 3.0,
        1.0 / 5.0,
        1.0 / 7.0,
        1.0 / 9.0,
        1.0 / 11.0,
        1.0 / 13.0,
        1.0 / 15.0,
    ];
    odd_series(x, &C)
}

/// F_k of every branch at the inner points of a followed step, in order.
pub(super) type FollowedFk = Vec<(f64, [C64; MAX_ORDER])>;

/// Parts a step is cut into where F_k turns by more than a quarter turn over it.
pub(super) const TURN_PARTS: usize = 8;

/// F_k of every branch at the [`TURN_PARTS`] − 1 inner points of [t_{j−1}, t_j], the
/// roots solved from the cubic Hermite predictions of the step's ends (`None` where
/// a solve fails). On a 1 s grid two transition points 0.14 s apart just past a step
/// had turned F_k of a complex pair by more than π over it: read off its ends, the
/// argument went to the wrong branch and the pair's amplitudes changed sign.
pub(super) fn step_fks(dec: &Decoupler, s: &Samples, t: &[f64], j: usize) -> Option<FollowedFk> {
    let n = s.n;
    let (ta, tb) = (t[j - 1], t[j]);
    let a = Knot::new(Param::Time, ta, s.roots[j - 1]?, &s.partials[j - 1]?, n);
    let b = Knot::new(Param::Time, tb, s.roots[j]?, &s.partials[j]?, n);
    (1..TURN_PARTS)
        .map(|m| {
            let u = m as f64 / TURN_PARTS as f64;
            let x = ta + u * (tb - ta);
            let p = point_at(dec, x, &Knot::predict(&a, &b, u, n))?;
            Some((x, std::array::from_fn(|i| p.partials[i].fk)))
        })
        .collect()
}

/// Ln F_k at every sample, continued sample to sample. The argument is carried by
/// the turn over each step, arg(F_k(t_j) conj F_k(t_prev)), by the series while it is
/// small: no atan2 at most samples (each step adds a rounding, ~1e-16 rad, so the
/// continued argument drifts ~1e-14 over the grid from the principal-value route).
/// Else (the first sample, a large turn, a singular point crossed) the principal
/// argument is moved to the branch nearest the continuation.
///
/// A step that was followed on finer steps ([`Samples::resolved`]: it holds a
/// transition point) is unwrapped through F_k at the followed points: there F_k of
/// the pair passes through 0, its argument turns by ±π/2 at t_c, and whatever else
/// moves fast in the step adds to that. Read off the step's ends alone, the turn
/// went to the wrong branch on a 0.3 s grid (a complex pair that had just passed a
/// third root landed on the real axis 0.05 s before the step's end): the amplitude of
/// one branch changed sign from there on against finer grids.
pub(super) fn unwrap_ln_fk(dec: &Decoupler, s: &Samples, ev: &Events, t: &[f64]) -> Vec<Row> {
    let n = s.n;
    let mut out: Vec<Row> = vec![[None; MAX_ORDER]; t.len()];
    // per followed step (ending at sample j + 1): F_k at its inner points, in order
    let inner: Vec<(usize, FollowedFk)> = s
        .resolved
        .iter()
        .map(|r| {
            let pts = r.path[..r.path.len().saturating_sub(1)]
                .iter()
                .filter_map(|(x, k)| {
                    let eq = dec.at(*x).ok()?;
                    let mut fk = [C64::new(0.0, 0.0); MAX_ORDER];
                    for i in 0..n {
                        fk[i] = roots::partials(&eq.a, &eq.da, n, k[i]).fk;
                    }
                    Some((*x, fk))
                })
                .collect();
            (r.j + 1, pts)
        })
        .collect();
    let crossed_turn = |tp: f64, tj: f64, i: usize| -> Option<f64> {
        let mut turn = None;
        if ev.singulars.is_empty() {
            return turn;
        }
        for sp in &ev.singulars {
            if tp < sp.point.t && sp.point.t < tj {
                *turn.get_or_insert(0.0) -= sp.res_lnfk[i] * PI;
            }
        }
        turn
    };
    // per branch: (t, Ln F_k, F_k) at its last sample with a value
    let mut prev: [Option<(f64, C64, C64)>; MAX_ORDER] = [None; MAX_ORDER];
    for (j, row) in out.iter_mut().enumerate() {
        let (Some(p), Some(r)) = (&s.partials[j], &s.roots[j]) else {
            continue;
        };
        // the first root of an exact conjugate pair that root i belongs to
        let pair = |i: usize| roots::earlier_conjugate(r, i);
        // principal arg F_k: by conjugation for the second root of an exact pair (its
        // F_k is the exact conjugate), without atan2 where F_k is real (a real root)
        let principal = |i: usize| -> f64 {
            let (sign, fk) = match pair(i) {
                Some(m) => (-1.0, p[m].fk),
                None => (1.0, p[i].fk),
            };
            sign * if fk.im == 0.0 {
                if fk.re > 0.0 {
                    fk.im
                } else {
                    PI.copysign(fk.im)
                }
            } else {
                fk.im.atan2(fk.re)
            }
        };
        let mut res = [0.0f64; MAX_ORDER];
        // F_k inside the step from the previous sample, solved where a branch turns
        // too far over it to read off its ends
        let mut within: Option<Option<FollowedFk>> = None;
        let followed = inner.iter().find(|(end, _)| *end == j).map(|x| &x.1);
        for i in 0..n {
            let fk = p[i].fk;
            let fk2 = fk.norm_sqr();
            if !(finite(fk) && fk2 > 0.0) {
                continue;
            }
            let re = match (pair(i), prev[i]) {
                (Some(m), _) if res[m] != 0.0 => res[m],
                // ln|F_k| continued like the argument: ½ ln(|F_k|²/|F_k,prev|²) =
                // atanh x, x = (|F_k|² − |F_k,prev|²)/(|F_k|² + |F_k,prev|²)
                (_, Some((_, lp, fkp))) => {
                    let fkp2 = fkp.norm_sqr();
                    let x = (fk2 - fkp2) / (fk2 + fkp2);
                    if x.abs() <= SMALL_TURN {
                        lp.re + atanh_small(x)
                    } else {
                        0.5 * fk2.ln()
                    }
                }
                _ => 0.5 * fk2.ln(),
            };
            res[i] = re;
            let im = match prev[i] {
                None => principal(i),
                Some((mut tp, mut lp, mut fkp)) => {
                    // through the inner points of a followed step first, or of a step
                    // over which F_k turns by more than a quarter turn
                    let z = fk * fkp.conj();
                    let wide = !(z.re > 0.0 && z.im.abs() <= z.re)
                        && followed.is_none()
                        && j >= 1
                        && tp == t[j - 1]
                        && crossed_turn(tp, t[j], i).is_none();
                    let solved = if wide {
                        within
                            .get_or_insert_with(|| step_fks(dec, s, t, j))
                            .as_ref()
                    } else {
                        None
                    };
                    for &(x, fks) in followed.or(solved).map_or(&[][..], |v| v) {
                        let fx = fks[i];
                        if !(finite(fx) && fx.norm_sqr() > 0.0) {
                            continue;
                        }
                        let target = lp.im + crossed_turn(tp, x, i).unwrap_or(0.0);
                        let im = nearest_branch(fx.im.atan2(fx.re), target);
                        (tp, lp, fkp) = (x, C64::new(lp.re, im), fx);
                    }
                    let crossed = crossed_turn(tp, t[j], i);
                    let z = fk * fkp.conj();
                    if crossed.is_none() && z.re > 0.0 && z.im.abs() <= SMALL_TURN * z.re {
                        lp.im + atan_small(z.im / z.re)
                    } else {
                        // across a singular point arg F_k turns by −mπ (along t + i0)
                        nearest_branch(principal(i), lp.im + crossed.unwrap_or(0.0))
                    }
                }
            };
            let v = C64::new(re, im);
            row[i] = Some(v);
            prev[i] = Some((t[j], v, fk));
        }
    }
    out
}

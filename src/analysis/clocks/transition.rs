//! A transition point's window: the integrands in σ, t = t_c ± σ², where the pair's
//! k − k_c ~ √(t − t_c) is smooth; in pieces cut at every transition point inside
//! an interval.

use super::*;
use crate::analysis::decouple::{Decoupler, MAX_ORDER};
use crate::analysis::events::{Events, SingularEvent, Transition};
use crate::analysis::roots::{Partials, Roots};
use crate::analysis::samples::{Samples, point_at};
use num_complex::Complex64 as C64;

/// The most transition points one grid interval is split at (more fall back to the
/// nearer event's split alone).
pub(super) const MAX_SPLITS: usize = 4;

/// One piece of a window's interval for [`sigma_interval`]: [p, q] with the roots at
/// both ends, integrated in σ about `tc` (one of its ends, or the window's event).
#[derive(Clone, Copy)]
pub(super) struct SigmaPiece {
    pub(super) p: f64,
    pub(super) kp: Roots,
    pub(super) q: f64,
    pub(super) kq: Roots,
    pub(super) tc: f64,
    /// The partials at p and at q (`None` at t_c itself, where F_k = 0 for the pair).
    pub(super) pp: Option<[Partials; MAX_ORDER]>,
    pub(super) pq: Option<[Partials; MAX_ORDER]>,
    /// The coalescing pair where t_c is an end of the piece.
    pub(super) pair: Option<(usize, usize)>,
}

/// The pieces of [t_j, t_{j+1}] for [`sigma_interval`]: the whole, about the
/// window's t_c, where no transition point lies inside; else cut at each transition
/// point t_c,m inside and half-way between neighbouring ones, every piece about the
/// t_c,m at one of its ends, so that each √(t − t_c,m) sits at a piece's end where
/// σ smooths it. (Two points 9e-4 s apart in one step had left the second √ inside a
/// piece: the clocks 1e-5 off a finer grid's.) The roots half-way are solved from the
/// path the step was followed on ([`Samples::resolved`]); `None` where that fails.
pub(super) fn sigma_pieces(
    dec: &Decoupler,
    s: &Samples,
    ev: &Events,
    t: &[f64],
    j: usize,
    tr: &Transition,
) -> Option<([SigmaPiece; 2 * MAX_SPLITS], usize)> {
    let (ta, tb) = (t[j], t[j + 1]);
    let (ra, rb) = (s.roots[j]?, s.roots[j + 1]?);
    let whole = SigmaPiece {
        p: ta,
        kp: ra,
        q: tb,
        kq: rb,
        tc: tr.point.t,
        pp: s.partials[j],
        pq: s.partials[j + 1],
        pair: None,
    };
    let mut pieces = [whole; 2 * MAX_SPLITS];
    let mut inside: [&Transition; MAX_SPLITS] = [tr; MAX_SPLITS];
    let mut count = 0;
    for e in ev
        .transitions
        .iter()
        .filter(|e| ta < e.point.t && e.point.t < tb)
    {
        if count == MAX_SPLITS {
            count = 0;
            break;
        }
        inside[count] = e;
        count += 1;
    }
    let inside = &mut inside[..count];
    inside.sort_by(|x, y| x.point.t.total_cmp(&y.point.t));
    if count > 1
        && let Some(split) = split_at_all(dec, s, j, &whole, inside)
    {
        return Some(split);
    }
    // none inside, one, too many, or no roots half-way: the window's own t_c
    if !(ta < tr.point.t && tr.point.t < tb) {
        return Some((pieces, 1));
    }
    let pair = Some(tr.point.branches);
    pieces[0] = SigmaPiece {
        q: tr.point.t,
        kq: tr.roots_at,
        pq: None,
        pair,
        ..whole
    };
    pieces[1] = SigmaPiece {
        p: tr.point.t,
        kp: tr.roots_at,
        pp: None,
        pair,
        ..whole
    };
    Some((pieces, 2))
}

/// [`sigma_pieces`] cut at every transition point `inside` (in order) and half-way
/// between them.
pub(super) fn split_at_all(
    dec: &Decoupler,
    s: &Samples,
    j: usize,
    whole: &SigmaPiece,
    inside: &[&Transition],
) -> Option<([SigmaPiece; 2 * MAX_SPLITS], usize)> {
    let path = &s.resolved.iter().find(|r| r.j == j)?.path;
    let mut pieces = [*whole; 2 * MAX_SPLITS];
    let (mut p, mut kp, mut pp) = (whole.p, whole.kp, whole.pp);
    let mut m = 0;
    for (c, e) in inside.iter().enumerate() {
        let tc = e.point.t;
        let pair = Some(e.point.branches);
        pieces[m] = SigmaPiece {
            p,
            kp,
            pp,
            q: tc,
            kq: e.roots_at,
            pq: None,
            tc,
            pair,
        };
        let (q, kq, pq) = match inside.get(c + 1) {
            None => (whole.q, whole.kq, whole.pq),
            Some(next) => {
                let half = 0.5 * (tc + next.point.t);
                // the followed path's nearest point predicts the roots half-way
                let pred = path
                    .iter()
                    .min_by(|x, y| (x.0 - half).abs().total_cmp(&(y.0 - half).abs()))?
                    .1;
                let pt = point_at(dec, half, &pred)?;
                (half, pt.roots, Some(pt.partials))
            }
        };
        pieces[m + 1] = SigmaPiece {
            p: tc,
            kp: e.roots_at,
            pp: None,
            q,
            kq,
            pq,
            tc,
            pair,
        };
        m += 2;
        (p, kp, pp) = (q, kq, pq);
    }
    Some((pieces, m))
}

/// (Δτ, Δ ln A, Δ ln γ) over a transition window's interval by [`adaptive_sums`] in
/// σ on each of its [`sigma_pieces`]: the whole interval about the window's t_c
/// where none lies inside, else pieces each about the t_c at one of its ends (whose
/// pair's ln A is left out there, [`Piece::pair`]),
/// less the pole parts of a singular point `pole` near it, added back exactly. There
/// the pair's √ meets whatever else moves fast, which the fixed rules do not
/// resolve: on a 0.3 s grid a complex pair that had just passed a third root landed
/// on the real axis 0.05 s before the step's end, and the fixed rule left that
/// root's amplitude 22 % off; two transition points 9e-4 s apart in a 0.15 s step
/// left the pairs' amplitudes 2e-3 off. The knot at t_c has no rates (the pair is
/// k_c ± c σ there): predictions next to it are linear in σ. `None` where a node has
/// no solution.
pub(super) fn sigma_pieces_adaptive(
    dec: &Decoupler,
    s: &Samples,
    ev: &Events,
    t: &[f64],
    j: usize,
    (tr, pole): (&Transition, Option<&SingularEvent>),
) -> Option<Deltas> {
    let n = s.n;
    let (pieces, count) = sigma_pieces(dec, s, ev, t, j, tr)?;
    let mut sums = [[C64::new(0.0, 0.0); MAX_ORDER]; 3];
    for piece in &pieces[..count] {
        let tc = piece.tc;
        let side = if 0.5 * (piece.p + piece.q) >= tc {
            1.0
        } else {
            -1.0
        };
        let param = Param::Sigma { tc, side };
        let knot = |x: f64, k: Roots, p: Option<[Partials; MAX_ORDER]>| {
            let sig = (x - tc).abs().sqrt();
            match p {
                Some(p) => Knot::new(param, sig, k, &p, n),
                None => Knot {
                    x: sig,
                    k,
                    dk: [C64::new(f64::NAN, f64::NAN); MAX_ORDER],
                },
            }
        };
        let (a, b) = (
            knot(piece.p, piece.kp, piece.pp),
            knot(piece.q, piece.kq, piece.pq),
        );
        let part = adaptive_sums(dec, (param, pole, piece.pair), &a, &b, n)?;
        for c in 0..3 {
            for i in 0..n {
                sums[c][i] += part[c][i];
            }
        }
    }
    let (ta, tb) = (t[j], t[j + 1]);
    let [dk, da, dg] = sums;
    Some(deltas(n, |i| {
        let [pk, pa, pg] = pole.map_or([C64::new(0.0, 0.0); 3], |e| pole_integrals(e, ta, tb, i));
        (dk[i] + pk, da[i] + pa, Some(dg[i] + pg))
    }))
}

/// Gauss quadrature ([`Rule`]) in σ, t = t_c ± σ², on the pieces of [t_j, t_{j+1}]
/// ([`sigma_pieces`]). Returns (Δτ, Δ ln A, Δ ln γ) per branch. A rule with `ends`
/// needs the interval whole, about a t_c outside it (its endpoints are samples).
pub(super) fn sigma_interval(
    dec: &Decoupler,
    s: &Samples,
    ev: &Events,
    t: &[f64],
    j: usize,
    (tr, pole): (&Transition, Option<&SingularEvent>),
    rule: &Rule,
) -> Option<Deltas> {
    let n = s.n;
    let (pieces, count) = sigma_pieces(dec, s, ev, t, j, tr)?;
    let rule = if count > 1 { &GAUSS5 } else { rule };
    let mut acc = [[C64::new(0.0, 0.0); 3]; MAX_ORDER];
    for &SigmaPiece {
        p, kp, q, kq, tc, ..
    } in &pieces[..count]
    {
        let mid = 0.5 * (p + q);
        let side = if mid >= tc { 1.0 } else { -1.0 };
        let sp = (p - tc).abs().sqrt();
        let sq = (q - tc).abs().sqrt();
        for (node, (x, &w)) in rule.x.iter().zip(rule.w).enumerate() {
            let (sig, roots, partials) = match rule.sample(node, j) {
                Some(js) => (if js == j { sp } else { sq }, s.roots[js]?, s.partials[js]?),
                None => {
                    let sig = sp + (sq - sp) * x;
                    let tn = tc + side * sig * sig;
                    let frac = if sq != sp {
                        (sig - sp) / (sq - sp)
                    } else {
                        0.5
                    };
                    let mut pred = kp;
                    for i in 0..n {
                        pred[i] = kp[i] + (kq[i] - kp[i]) * frac;
                    }
                    let pt = point_at(dec, tn, &pred)?;
                    (sig, pt.roots, pt.partials)
                }
            };
            let dt_dsig = 2.0 * side * sig;
            let jac = w * (sq - sp) * dt_dsig;
            let r = pole.map_or(0.0, |e| 1.0 / (tc + side * sig * sig - e.point.t));
            for i in 0..n {
                let q = &partials[i];
                let [pk, pa, pg] = pole.map_or([0.0; 3], |e| residues(e, i));
                acc[i][0] += jac * (roots[i] - pk * r);
                acc[i][1] += jac * (g_amp_of(q) - pa * r);
                acc[i][2] += jac * (g_gamma_of(q) - pg * r);
            }
        }
    }
    let (ta, tb) = (t[j], t[j + 1]);
    Some(deltas(n, |i| {
        let [pk, pa, pg] = pole.map_or([C64::new(0.0, 0.0); 3], |e| pole_integrals(e, ta, tb, i));
        (acc[i][0] + pk, acc[i][1] + pa, Some(acc[i][2] + pg))
    }))
}

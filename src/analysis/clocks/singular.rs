//! A singular point's window: the pole parts q − ρ/(t − t_s) taken out and
//! integrated exactly (ρ ln|t − t_s|, continued along t + i0), also where a
//! transition point shares the interval.

use super::*;
use crate::analysis::decouple::{Decoupler, MAX_ORDER};
use crate::analysis::events::{SingularEvent, Transition};
use crate::analysis::roots::Roots;
use crate::analysis::samples::{Point, Samples, point_at};
use num_complex::Complex64 as C64;
use std::f64::consts::PI;

/// The residues at t_s of branch i's k, d ln A/dt and d ln γ/dt (ln γ = ln A +
/// ½ Ln F_k: the last is the second's plus half that of d ln F_k/dt).
pub(super) fn residues(sp: &SingularEvent, i: usize) -> [f64; 3] {
    [
        sp.res_k[i],
        sp.res_lna[i],
        sp.res_lna[i] + 0.5 * sp.res_lnfk[i],
    ]
}

/// [`residues`] ρ integrated as ρ/(t − t_s) over [ta, tb]: ρ (ln|tb − t_s| −
/// ln|ta − t_s|), and −iπρ where the interval crosses t_s (export.md's t + i0).
pub(super) fn pole_integrals(sp: &SingularEvent, ta: f64, tb: f64, i: usize) -> [C64; 3] {
    let ts = sp.point.t;
    let log = ln_abs_or_zero(tb - ts) - ln_abs_or_zero(ta - ts);
    let cross = if ta <= ts && ts < tb { 1.0 } else { 0.0 };
    residues(sp, i).map(|rho| C64::new(rho * log, -PI * rho * cross))
}

/// (Δτ, Δ ln A, Δ ln γ) over a grid interval that holds both a transition point t_c
/// and a singular point t_s (a step wider than their distance): cut half-way
/// between them at t_m, the part with t_c integrated in σ about it (two pieces, t_c
/// at an end of each), the part with t_s in t (cut at t_s, as [`gl_interval`] does),
/// all on the integrands less their pole parts at t_s, which are added back
/// integrated exactly. (The transition's own rule had integrated the pole branch's
/// k ~ ρ/(t − t_s) in σ: on a 2 s grid of the 3-DOF θ case with t_c = 3.15 and
/// t_s = 4.23 in one step its clock came out 1.8 − 3.1i off a fine grid's.) d ln γ/dt
/// has the residue of d ln A/dt plus half that of d ln F_k/dt (ln γ = ln A + ½ Ln F_k).
/// The roots at t_m are solved from the path the step was followed on
/// ([`Samples::resolved`]); `None` where that or a node fails.
pub(super) fn shared_interval(
    dec: &Decoupler,
    s: &Samples,
    t: &[f64],
    j: usize,
    tr: &Transition,
    sp: &SingularEvent,
) -> Option<Deltas> {
    let n = s.n;
    let (ta, tb) = (t[j], t[j + 1]);
    let (tc, ts) = (tr.point.t, sp.point.t);
    let (ra, rb) = (s.roots[j]?, s.roots[j + 1]?);
    let tm = 0.5 * (tc + ts);
    let path = &s.resolved.iter().find(|r| r.j == j)?.path;
    let pred = path
        .iter()
        .min_by(|x, y| (x.0 - tm).abs().total_cmp(&(y.0 - tm).abs()))?
        .1;
    let km = point_at(dec, tm, &pred)?.roots;
    let mut acc = [[C64::new(0.0, 0.0); 3]; MAX_ORDER];
    let mut add = |jac: f64, tn: f64, p: &Point| {
        let r = 1.0 / (tn - ts);
        for i in 0..n {
            let q = &p.partials[i];
            let [pk, pa, pg] = residues(sp, i);
            acc[i][0] += jac * (p.roots[i] - pk * r);
            acc[i][1] += jac * (g_amp_of(q) - pa * r);
            acc[i][2] += jac * (g_gamma_of(q) - pg * r);
        }
    };
    let ((pc, kpc), (qc, kqc), (ps, kps), (qs, kqs)) = if tc < ts {
        ((ta, ra), (tm, km), (tm, km), (tb, rb))
    } else {
        ((tm, km), (tb, rb), (ta, ra), (tm, km))
    };
    // the part with t_c: in σ, t = t_c ± σ², from each end to t_c
    for (end, kend) in [(pc, kpc), (qc, kqc)] {
        let side = if end >= tc { 1.0 } else { -1.0 };
        let se = (end - tc).abs().sqrt();
        for (x, &w) in GAUSS5.x.iter().zip(GAUSS5.w) {
            let sig = se * x;
            let tn = tc + side * sig * sig;
            let mut pred = tr.roots_at;
            for i in 0..n {
                pred[i] = tr.roots_at[i] + (kend[i] - tr.roots_at[i]) * x;
            }
            // dt = 2 side σ dσ: forward in t on either side, the weight is 2σ dσ
            add(w * se * 2.0 * sig, tn, &point_at(dec, tn, &pred)?);
        }
    }
    // the part with t_s: in t, cut at t_s, the pole branch predicted ~ 1/(t − t_s)
    // from the end on its side
    let pole = sp.point.branch;
    for (lo, hi) in [(ps, ts), (ts, qs)] {
        for (x, &w) in GAUSS5.x.iter().zip(GAUSS5.w) {
            let tn = lo + (hi - lo) * x;
            let u = (tn - ps) / (qs - ps);
            let mut pred = kps;
            for i in 0..n {
                pred[i] = kps[i] + (kqs[i] - kps[i]) * u;
            }
            let (te, ke) = if tn < ts { (ps, kps) } else { (qs, kqs) };
            pred[pole] = ke[pole] * ((te - ts) / (tn - ts));
            add(w * (hi - lo), tn, &point_at(dec, tn, &pred)?);
        }
    }
    Some(deltas(n, |i| {
        let [pk, pa, pg] = pole_integrals(sp, ta, tb, i);
        (acc[i][0] + pk, acc[i][1] + pa, Some(acc[i][2] + pg))
    }))
}

/// (Δτ, Δ ln A) over a singular point's window interval [t_j, t_{j+1}] that does not
/// hold t_s, by [`adaptive_sums`] in t on the integrands less their pole parts, which
/// are added back integrated exactly (as [`gl_interval`] does): where
/// [`near_coalescence`] finds the fixed rule unable to resolve k (a windows reaches
/// up to [`events::WINDOW_STEPS`] steps, and a near-miss 0.7 steps off the axis 0.35 s
/// after a singular point had left the clocks 1.8e-7 off). The interval that holds
/// t_s goes to [`singular_holding_adaptive`]. `None` where a node has no solution,
/// and for an interval with t_s at an end (the fixed rule's, whose nodes are off it).
pub(super) fn singular_adaptive(
    dec: &Decoupler,
    s: &Samples,
    t: &[f64],
    j: usize,
    sp: &SingularEvent,
) -> Option<Deltas> {
    let n = s.n;
    let (ta, tb, ts) = (t[j], t[j + 1], sp.point.t);
    if ta < ts && ts < tb {
        return singular_holding_adaptive(dec, s, t, j, sp);
    }
    if ta <= ts && ts <= tb {
        return None;
    }
    let a = Knot::new(Param::Time, ta, s.roots[j]?, &s.partials[j]?, n);
    let b = Knot::new(Param::Time, tb, s.roots[j + 1]?, &s.partials[j + 1]?, n);
    let [dk, da, _] = adaptive_sums(dec, (Param::Time, Some(sp), None), &a, &b, n)?;
    Some(deltas(n, |i| {
        let [pk, pa, _] = pole_integrals(sp, ta, tb, i);
        (dk[i] + pk, da[i] + pa, None)
    }))
}

/// (Δτ, Δ ln A) over the interval [t_j, t_{j+1}] that holds t_s, where the grid does
/// not resolve it: [`adaptive_sums`] on the integrands less their pole parts over
/// [t_j, t_s − δ] and [t_s + δ, t_{j+1}], the pole branch predicted by its (t − t_s) k;
/// across [t_s − δ, t_s + δ] the regular parts' mean at its ends times 2δ (O(δ³)); the
/// pole parts integrated exactly. (The fixed rule, the interval cut at t_s, had left
/// the clocks of a 3-DOF θ case on 7 to 31 samples, a 0.83 s tanh schedule and t_s in
/// the first 2–10 s step, 1e-2 off, whatever the step.) δ is [`HOLDING_GAP`] or a
/// thousandth of the step, ten times that where the decoupling refuses it (next to a
/// zero of det O of higher order), up to a twentieth of the step.
pub(super) fn singular_holding_adaptive(
    dec: &Decoupler,
    s: &Samples,
    t: &[f64],
    j: usize,
    sp: &SingularEvent,
) -> Option<Deltas> {
    let n = s.n;
    let (ta, tb, ts) = (t[j], t[j + 1], sp.point.t);
    let (ra, rb) = (s.roots[j]?, s.roots[j + 1]?);
    let a = Knot::new(Param::Time, ta, ra, &s.partials[j]?, n);
    let b = Knot::new(Param::Time, tb, rb, &s.partials[j + 1]?, n);
    let pole = sp.point.branch;
    // the roots at x next to t_s, the pole branch scaled by 1/(t − t_s) from the end
    // sample on its side
    let near = |x: f64, te: f64, re: Roots| {
        let mut pred = re;
        pred[pole] = re[pole] * ((te - ts) / (x - ts));
        point_at(dec, x, &pred)
    };
    let first = HOLDING_GAP.min(1e-3 * (tb - ta));
    let (delta, pl, pr) = [first, 10.0 * first, 100.0 * first]
        .into_iter()
        .filter(|&d| d < 0.05 * (tb - ta))
        .find_map(|delta| Some((delta, near(ts - delta, ta, ra)?, near(ts + delta, tb, rb)?)))?;
    let l = Knot::new(Param::Time, ts - delta, pl.roots, &pl.partials, n);
    let r = Knot::new(Param::Time, ts + delta, pr.roots, &pr.partials, n);
    let piece = (Param::Time, Some(sp), None);
    let [lk, la, _] = adaptive_sums_predicted(dec, piece, &a, &l, n, true)?;
    let [rk, r_a, _] = adaptive_sums_predicted(dec, piece, &r, &b, n, true)?;
    Some(deltas(n, |i| {
        // the regular parts at t_s ∓ δ, and the rate of k's
        let regular = |p: &Point, k: &Knot, d: f64| {
            (
                p.roots[i] - sp.res_k[i] / d,
                k.dk[i] + sp.res_k[i] / (d * d),
                g_amp_of(&p.partials[i]) - sp.res_lna[i] / d,
            )
        };
        let ((kl, dl, al), (kr, dr, ar)) = (regular(&pl, &l, -delta), regular(&pr, &r, delta));
        // the trapezoid across t_s, with its end correction for k (O(δ⁵)), without
        // for ln A (O(δ³), ≤ 1e-9 of its second derivative)
        let middle_k = delta * (kl + kr) - (delta * delta / 3.0) * (dr - dl);
        let [pk, pa, _] = pole_integrals(sp, ta, tb, i);
        (
            lk[i] + rk[i] + middle_k + pk,
            la[i] + r_a[i] + delta * (al + ar) + pa,
            None,
        )
    }))
}

/// The half-width δ (s) of the gap across t_s that [`singular_holding_adaptive`]
/// bridges by a trapezoid, at most a thousandth of the step: nearer t_s the
/// decoupling is too ill-conditioned for the regular parts k − ρ/(t − t_s), which
/// came out 2e-8 off at δ = 4e-8 s on a 0.04 s step (2e-12 at 4e-5 s, against the
/// fixed rule on a step it resolves).
pub(super) const HOLDING_GAP: f64 = 1e-3;

//! The fast clocks τ_{1i} = ∫ k_i dt and the slow amplitudes of Eq. 2.12.
//!
//! Per branch, three quantities are carried along the grid:
//!
//! - τ_i, integrated with the Hermite rule h/2 (k₀ + k₁) + h²/12 (k₀' − k₁') (k' is
//!   exact: −F_t/F_k), fourth order;
//! - ln A_i, A_i = (∂F/∂k)^{−1/2} γ_i, from d ln A/dt = ½ F_kk F_t / F_k² with the
//!   four-point rule h/24 (−f₋₁ + 13 f₀ + 13 f₁ − f₂), fourth order;
//! - Ln ∂F/∂k, its argument continued by the turn over each step (the γ = 1
//!   amplitude).
//!
//! Close to an event the integrands are not smooth and the grid rules are replaced on
//! the event's window by Gauss quadrature per grid interval with the roots solved at
//! the nodes: 5-point Gauss–Legendre within 2 steps of the event, 4-point
//! Gauss–Lobatto (the endpoints are the grid samples: two solves, not five) beyond:
//!
//! - at a transition point t_c, k − k_c ~ √(t − t_c): substituting t = t_c ± σ²
//!   makes every integrand smooth in σ. There ½ F_kk F_t / F_k² ~ 1/(t − t_c) is not
//!   integrable (the amplitude blows up), so the two coalescing branches carry
//!   ln γ = ∫ ½ ∂_tF_k / F_k dt (integrable, ~ (t − t_c)^{−1/2}) and
//!   ln A = ln γ − ½ Ln F_k;
//! - at a singular point t_s an integrand q with residue ρ is integrated as
//!   q − ρ/(t − t_s) (regular) plus ρ ln|t − t_s|, continued along t + i0: −iπρ
//!   after t_s (export.md's convention).
//!
//! The parts, one module each: [`grid`] (the grid rules and their error checks),
//! [`ln_fk`] (Ln F_k continued), [`adaptive`] (Gauss–Legendre with error control
//! where the grid does not resolve an integrand), [`windows`] (the event windows'
//! fixed rules), [`transition`] (in σ next to t_c) and [`singular`] (the pole parts
//! at t_s); [`integrate`] here walks the grid and picks one for each interval.

mod adaptive;
mod grid;
mod ln_fk;
mod singular;
mod transition;
mod windows;

use super::decouple::{Decoupler, MAX_ORDER};
use super::events::{self, EventRef, Events, SingularEvent};
use super::roots::Partials;
use super::samples::{Point, Samples};
use adaptive::*;
use grid::*;
use ln_fk::*;
use num_complex::Complex64 as C64;
use singular::*;
use transition::*;
use windows::*;

type Row = [Option<C64>; MAX_ORDER];

/// Per-sample, per-branch integrals.
#[derive(Clone, Debug)]
pub struct Integrals {
    pub tau: Vec<Row>,
    pub ln_a: Vec<Row>,
    pub ln_fk: Vec<Row>,
}

/// ½ F_kk F_t / F_k²: d ln A_i / dt.
#[inline]
pub fn g_amp(p: &Point, i: usize) -> C64 {
    g_amp_of(&p.partials[i])
}

#[inline]
fn g_amp_of(q: &Partials) -> C64 {
    0.5 * q.fkk * q.ft / (q.fk * q.fk)
}

/// ½ ∂_tF_k / F_k: d ln γ_i / dt (Eq. 2.13).
#[inline]
fn g_gamma_of(q: &Partials) -> C64 {
    0.5 * q.fkt / q.fk
}

#[inline]
fn finite(z: C64) -> bool {
    z.re.is_finite() && z.im.is_finite()
}

pub fn integrate(dec: &Decoupler, s: &Samples, ev: &Events, t: &[f64]) -> Integrals {
    let n = s.n;
    let len = t.len();
    let none: Row = [None; MAX_ORDER];
    let ln_fk = unwrap_ln_fk(dec, s, ev, t);
    let mut out = Integrals {
        tau: vec![none; len],
        ln_a: vec![none; len],
        ln_fk,
    };
    // from the first sample with an equation: time.start itself, unless it is a
    // singular point (then the approximations fixed there are null, but `bridged`,
    // which re-fixes its constants at a window's far edge, reads the clocks from
    // there on as differences)
    let Some(j0) = (0..len).find(|&j| s.point(j).is_some()) else {
        return out;
    };
    let h = if len > 1 { t[1] - t[0] } else { 1.0 };

    // --- the cumulative integrals -----------------------------------------------
    let mut tau = [Some(C64::new(0.0, 0.0)); MAX_ORDER];
    let mut ln_a: [Option<C64>; MAX_ORDER] =
        std::array::from_fn(|i| out.ln_fk[j0][i].map(|l| -0.5 * l));
    // ln γ for a coalescing branch inside a transition window
    let mut ln_g: [Option<C64>; MAX_ORDER] = [None; MAX_ORDER];
    out.tau[j0][..n].copy_from_slice(&tau[..n]);
    out.ln_a[j0][..n].copy_from_slice(&ln_a[..n]);
    let mut ring = Ring::new();
    for k in j0..(j0 + 4).min(len) {
        ring.fill(s, k);
    }
    let short = len < SHORT_GRID;
    for j in j0..len.saturating_sub(1) {
        // per interval: where windows overlap, the nearer event's
        let window = ev.window_of(j, t);
        // ln γ is carried only inside a transition's window: a window whose last
        // intervals were the nearer singular point's (which carries ln A) had left
        // its pair's ln γ behind, and the next window of the same pair took it up
        // (a 0.15 s grid of the 3-DOF θ case: that pair's amplitudes came out
        // −1.56 and −0.13 times a finer grid's from 1.5 s before t_c = 18.52 on)
        if ln_g.iter().any(Option::is_some) {
            let carried = pairs_in_windows(ev, j);
            for i in 0..n {
                if !carried[i] {
                    ln_g[i] = None;
                }
            }
        }
        if j + 4 < len {
            ring.fill(s, j + 4);
        }
        match window {
            None => {
                if s.partials[j].is_none() || s.partials[j + 1].is_none() {
                    // a sample with no equation: bridge it with Gauss–Legendre
                    let d = gl_interval(dec, s, t, j, None, &GAUSS5);
                    add_deltas(&d, n, &mut tau, &mut ln_a);
                } else if short || !regular_interval(s, &ring, j, len, h, &mut tau, &mut ln_a) {
                    // the grid does not resolve k here: adaptive Gauss–Legendre
                    let d = adaptive_interval(dec, s, t, j);
                    add_deltas(&d, n, &mut tau, &mut ln_a);
                }
                store(&mut out, j + 1, &tau, &ln_a);
            }
            Some(EventRef::Transition(e)) => {
                let tr = &ev.transitions[e];
                // every pair whose window holds the interval carries ln γ, also where
                // another transition's is the nearer (two in one grid step)
                let carried = pairs_in_windows(ev, j);
                for i in (0..n).filter(|&i| carried[i]) {
                    if ln_g[i].is_none() {
                        ln_g[i] = ln_a[i].zip(out.ln_fk[j][i]).map(|(la, lf)| la + 0.5 * lf);
                    }
                }
                let rule = rule_for(t[j], t[j + 1], tr.point.t, h);
                let inside = |x: f64| t[j] < x && x < t[j + 1];
                let shared = ev
                    .singulars
                    .iter()
                    .find(|sp| inside(tr.point.t) && inside(sp.point.t));
                // a singular point whose window holds the interval too, or that is
                // within a window's reach of it: its pole parts are taken out (a 2 s
                // grid of the 3-DOF θ case, t_c = 3.15 in the step before t_s = 4.23:
                // the pole branch's clock was 2.5e-2 off; an unseen 3-DOF u case with
                // t_c 1 step after time.start and t_s 9.5 steps after t_c, where the
                // windows meet between them: the fixed rule's two intervals 5 steps
                // before t_s left the pole branch's clock 3.6e-8 off)
                let reach = events::WINDOW_STEPS * h;
                let pole = ev
                    .singulars
                    .iter()
                    .filter(|sp| {
                        let ts = sp.point.t;
                        events::holds(sp.window, j)
                            || (t[j] - reach <= ts && ts <= t[j + 1] + reach)
                    })
                    .min_by(|a, b| {
                        let d = |e: &SingularEvent| (e.point.t - tr.point.t).abs();
                        d(a).total_cmp(&d(b))
                    });
                // integrated adaptively in σ (in pieces cut at each transition point
                // inside, [`sigma_pieces_adaptive`]) where the interval holds one, or
                // where [`near_coalescence`] finds the fixed rule unable to resolve k
                let held = ev.transitions.iter().any(|e| inside(e.point.t));
                let d = match shared {
                    Some(sp) => shared_interval(dec, s, t, j, tr, sp),
                    None => (held
                        || short
                        || near_coalescence(s, &ring, ev, t, j, None)
                        || unresolved_besides(
                            s,
                            &ring,
                            j,
                            len,
                            h,
                            &skip_in_window(&carried, pole),
                        ))
                    .then(|| sigma_pieces_adaptive(dec, s, ev, t, j, (tr, pole)))
                    .flatten()
                    .or_else(|| sigma_interval(dec, s, ev, t, j, (tr, pole), rule)),
                };
                for i in 0..n {
                    let (dk, da, dg) = d.map(|d| d[i]).unwrap_or((None, None, None));
                    tau[i] = tau[i].zip(dk).map(|(x, y)| x + y);
                    if carried[i] {
                        ln_g[i] = ln_g[i].zip(dg).map(|(x, y)| x + y);
                        ln_a[i] = ln_g[i]
                            .zip(out.ln_fk[j + 1][i])
                            .map(|(lg, lf)| lg - 0.5 * lf);
                    } else {
                        ln_a[i] = ln_a[i].zip(da).map(|(x, y)| x + y);
                    }
                }
                store(&mut out, j + 1, &tau, &ln_a);
                // leave the window: if ln A at its edge is missing, carry ln γ; a branch
                // still in another pair's window keeps carrying it
                let still = pairs_in_windows(ev, j + 1);
                for i in (0..n).filter(|&i| carried[i] && !still[i]) {
                    if ln_a[i].is_none() {
                        ln_a[i] = ln_g[i].zip(out.ln_fk[j + 1][i]).map(|(g, f)| g - 0.5 * f);
                    }
                    ln_g[i] = None;
                }
            }
            Some(EventRef::Singular(e)) => {
                let sp = &ev.singulars[e];
                let rule = rule_for(t[j], t[j + 1], sp.point.t, h);
                let mut pole_branch = [false; MAX_ORDER];
                pole_branch[sp.point.branch] = true;
                let d = (short
                    || near_coalescence(s, &ring, ev, t, j, Some((sp.point.branch, sp.point.t)))
                    || unresolved_besides(s, &ring, j, len, h, &pole_branch))
                .then(|| singular_adaptive(dec, s, t, j, sp))
                .flatten()
                .or_else(|| gl_interval(dec, s, t, j, Some(sp), rule));
                add_deltas(&d, n, &mut tau, &mut ln_a);
                // inside a transition's window too: its pair's ln γ follows
                // from ln A = ln γ − ½ Ln F_k
                for tr in &ev.transitions {
                    if events::holds(tr.window, j) {
                        let (a, b) = tr.point.branches;
                        for i in [a, b] {
                            ln_g[i] = ln_a[i]
                                .zip(out.ln_fk[j + 1][i])
                                .map(|(la, lf)| la + 0.5 * lf);
                        }
                    }
                }
                if sp.complex_exponents && t[j] <= sp.point.t && sp.point.t <= t[j + 1] {
                    // not carried past it (see the event's warning)
                    tau = [None; MAX_ORDER];
                    ln_a = [None; MAX_ORDER];
                }
                store(&mut out, j + 1, &tau, &ln_a);
                withdraw_at_singular(&mut out, j + 1, t, sp);
            }
        }
    }
    out
}

/// The branches of the transitions whose windows hold interval j (the pairs that
/// carry ln γ there).
fn pairs_in_windows(ev: &Events, j: usize) -> [bool; MAX_ORDER] {
    let mut pairs = [false; MAX_ORDER];
    for tr in ev
        .transitions
        .iter()
        .filter(|tr| events::holds(tr.window, j))
    {
        pairs[tr.point.branches.0] = true;
        pairs[tr.point.branches.1] = true;
    }
    pairs
}

/// (∫ k_i, ∫ d ln A_i/dt, ∫ d ln γ_i/dt) per branch over one piece.
type PieceSums = [[C64; MAX_ORDER]; 3];

/// τ and ln A advanced by an interval's (Δτ, Δ ln A); a missing Δ (or interval)
/// leaves the branch missing from there on.
fn add_deltas(d: &Option<Deltas>, n: usize, tau: &mut Row, ln_a: &mut Row) {
    for i in 0..n {
        let (dk, da, _) = d.map(|d| d[i]).unwrap_or((None, None, None));
        tau[i] = tau[i].zip(dk).map(|(x, y)| x + y);
        ln_a[i] = ln_a[i].zip(da).map(|(x, y)| x + y);
    }
}

/// ln|x|, and 0 for x = 0: a singular point on a grid sample t_j = t_s. The two
/// intervals that meet there then add −ρ ln h and +ρ ln h, which is the log term
/// ρ (ln|t_{j+1} − t_s| − ln|t_{j−1} − t_s|) of the pair (0 for the even grid), and
/// the running sum stays finite; the value stored at t_s itself, the finite part
/// only, is withdrawn (see [`withdraw_at_singular`]).
fn ln_abs_or_zero(x: f64) -> f64 {
    if x == 0.0 { 0.0 } else { x.abs().ln() }
}

/// At a sample that is the singular point itself, the clock and ln A of a branch
/// with a residue are infinite: `None` there, while the running sums carry on.
fn withdraw_at_singular(out: &mut Integrals, j: usize, t: &[f64], sp: &SingularEvent) {
    if t[j] != sp.point.t {
        return;
    }
    for i in 0..MAX_ORDER {
        if sp.res_k[i] != 0.0 {
            out.tau[j][i] = None;
        }
        if sp.res_lna[i] != 0.0 {
            out.ln_a[j][i] = None;
        }
    }
}

fn store(out: &mut Integrals, j: usize, tau: &Row, ln_a: &Row) {
    out.tau[j] = *tau;
    out.ln_a[j] = *ln_a;
}

type Deltas = [(Option<C64>, Option<C64>, Option<C64>); MAX_ORDER];

#[cfg(test)]
mod tests;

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

use super::decouple::{Decoupler, MAX_ORDER};
use super::events::{self, EventRef, Events, SingularEvent, Transition};
use super::quadrature::{GAUSS_LEGENDRE_5, GAUSS_LOBATTO_4, Nodes};
use super::roots::{self, Partials, Roots};
use super::samples::{Point, Samples, point_at, rates};
use num_complex::Complex64 as C64;
use std::f64::consts::{PI, TAU};

type Row = [Option<C64>; MAX_ORDER];

/// Per-sample, per-branch integrals.
#[derive(Clone, Debug)]
pub struct Integrals {
    pub tau: Vec<Row>,
    pub ln_a: Vec<Row>,
    pub ln_fk: Vec<Row>,
}

/// A quadrature rule on [0, 1]. With `ends`, the first and last nodes are 0 and 1
/// and their values are read from the grid samples instead of solved for.
pub(crate) struct Rule {
    x: &'static [f64],
    w: &'static [f64],
    ends: bool,
}

impl Rule {
    /// The grid sample that node `node` of interval [t_j, t_{j+1}] falls on (its ends,
    /// for a rule with `ends`), or `None` where the roots must be solved.
    fn sample(&self, node: usize, j: usize) -> Option<usize> {
        match node {
            0 if self.ends => Some(j),
            _ if self.ends && node == self.x.len() - 1 => Some(j + 1),
            _ => None,
        }
    }
}

const GAUSS5_UNIT: Nodes<5> = GAUSS_LEGENDRE_5.on_unit();
const LOBATTO4_UNIT: Nodes<4> = GAUSS_LOBATTO_4.on_unit();

/// 5-point Gauss–Legendre (degree 9): the rule next to an event, and where a
/// sample is missing.
const GAUSS5: Rule = Rule {
    x: &GAUSS5_UNIT.x,
    w: &GAUSS5_UNIT.w,
    ends: false,
};

/// 4-point Gauss–Lobatto (nodes 0, ½ ∓ √5/10, 1; weights 1/12, 5/12; degree 5):
/// the endpoints are grid samples, so an interval costs two root solves instead of
/// five. Used from [`LOBATTO_STEPS`] grid steps from the event on.
const LOBATTO4: Rule = Rule {
    x: &LOBATTO4_UNIT.x,
    w: &LOBATTO4_UNIT.w,
    ends: true,
};

/// Distance from the event (in grid steps, from the interval's nearer end) from which
/// an event window's interval takes [`LOBATTO4`] instead of [`GAUSS5`]. Measured on
/// the four shipped cases with events (per interval, against 7-point Gauss–Legendre,
/// the test `lobatto_against_gauss7`): at ≥ 2 steps Lobatto-4 is within 6e-12 of it
/// at transitions (1e-12 from 6 steps on) and 2e-13 at singular points, as close as
/// 5-point Gauss gets nearer in (~1e-12, the √ and 1/t behaviour) and far below the
/// grid rules' ~1e-9 a step at the window's edge. (5-point Lobatto met 1e-15 for a
/// third more root solves; 3-point, Simpson, only 2e-8.)
const LOBATTO_STEPS: f64 = 2.0;

/// The rule for interval [ta, tb] of a window around an event at `te`.
fn rule_for(ta: f64, tb: f64, te: f64, h: f64) -> &'static Rule {
    let d = if ta <= te && te <= tb {
        0.0
    } else {
        (ta - te).abs().min((tb - te).abs()) / h.abs()
    };
    if d >= LOBATTO_STEPS {
        &LOBATTO4
    } else {
        &GAUSS5
    }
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

/// `raw` moved by the multiple of 2π that brings it nearest `target` (only where
/// the turn over a step is not small: the first sample, a large turn, a singular
/// point crossed; elsewhere the continuation adds [`atan_small`] of the turn).
fn nearest_branch(raw: f64, target: f64) -> f64 {
    if (target - raw).abs() < PI {
        return raw;
    }
    raw + TAU * ((target - raw) / TAU).round()
}

/// Largest |Im/Re| of F_k(t_j) conj F_k(t_prev) for which the turn of arg F_k over
/// the step is taken from [`atan_small`] (|turn| ≤ atan(1/16) ≈ 0.062 rad; the
/// steps of the shipped cases are far smaller) instead of from the principal atan2.
const SMALL_TURN: f64 = 1.0 / 16.0;

/// x + x³ Σ c_m x^{2m} (m = 0 … 6), the odd series of [`atan_small`] and
/// [`atanh_small`]. The polynomial in y = x² is evaluated by Estrin's scheme
/// (dependency depth 4 instead of Horner's 7: this runs for every branch at every
/// sample).
#[inline]
fn odd_series(x: f64, c: &[f64; 7]) -> f64 {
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
fn atan_small(x: f64) -> f64 {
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
fn atanh_small(x: f64) -> f64 {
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
type FollowedFk = Vec<(f64, [C64; MAX_ORDER])>;

/// Parts a step is cut into where F_k turns by more than a quarter turn over it.
const TURN_PARTS: usize = 8;

/// F_k of every branch at the [`TURN_PARTS`] − 1 inner points of [t_{j−1}, t_j], the
/// roots solved from the cubic Hermite predictions of the step's ends (`None` where
/// a solve fails). On a 1 s grid two transition points 0.14 s apart just past a step
/// had turned F_k of a complex pair by more than π over it: read off its ends, the
/// argument went to the wrong branch and the pair's amplitudes changed sign.
fn step_fks(dec: &Decoupler, s: &Samples, t: &[f64], j: usize) -> Option<FollowedFk> {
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
fn unwrap_ln_fk(dec: &Decoupler, s: &Samples, ev: &Events, t: &[f64]) -> Vec<Row> {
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

/// What the grid rules read at one sample: F_t/F_k (k' = −F_t/F_k) and d ln A/dt,
/// NaN where the sample has no equation (and d ln A/dt also where not finite).
#[derive(Clone, Copy)]
struct GridRow {
    q: [C64; MAX_ORDER],
    g: [C64; MAX_ORDER],
}

const NAN: C64 = C64::new(f64::NAN, f64::NAN);

/// The grid rows around interval j, t_{j−3} ..= t_{j+4}, each computed once as the
/// sweep reaches it (the stencils read every row several times).
struct Ring([GridRow; 8]);

impl Ring {
    fn new() -> Self {
        let blank = GridRow {
            q: [NAN; MAX_ORDER],
            g: [NAN; MAX_ORDER],
        };
        Ring([blank; 8])
    }
    /// Sample k's row (the caller keeps k within the eight rows held).
    fn at(&self, k: usize) -> &GridRow {
        &self.0[k & 7]
    }
    /// (written in place: a row built on the stack and copied in had its copy
    /// stall on the loads of the pieces just stored, perf)
    fn fill(&mut self, s: &Samples, k: usize) {
        grid_row_into(s, k, &mut self.0[k & 7]);
    }
}

/// Sample j's [`GridRow`].
fn grid_row(s: &Samples, j: usize) -> GridRow {
    let mut row = GridRow {
        q: [NAN; MAX_ORDER],
        g: [NAN; MAX_ORDER],
    };
    grid_row_into(s, j, &mut row);
    row
}

/// Sample j's [`GridRow`] into `row`.
fn grid_row_into(s: &Samples, j: usize, row: &mut GridRow) {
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
    if len == 0 || s.point(0).is_none() {
        return out;
    }
    let h = if len > 1 { t[1] - t[0] } else { 1.0 };

    // --- the cumulative integrals -----------------------------------------------
    let mut tau = [Some(C64::new(0.0, 0.0)); MAX_ORDER];
    let mut ln_a: [Option<C64>; MAX_ORDER] =
        std::array::from_fn(|i| out.ln_fk[0][i].map(|l| -0.5 * l));
    // ln γ for a coalescing branch inside a transition window
    let mut ln_g: [Option<C64>; MAX_ORDER] = [None; MAX_ORDER];
    out.tau[0][..n].copy_from_slice(&tau[..n]);
    out.ln_a[0][..n].copy_from_slice(&ln_a[..n]);
    let mut ring = Ring::new();
    for k in 0..4.min(len) {
        ring.fill(s, k);
    }
    let short = len < SHORT_GRID;
    for j in 0..len.saturating_sub(1) {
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
const HERMITE_TOL: f64 = 2e-9;

/// Whether the Hermite rule's error on [t_j, t_{j+1}] is estimated above
/// [`HERMITE_TOL`], from the sample values alone: against the four-point rule
/// h/24 (−k₋₁ + 13k₀ + 13k₁ − k₂), whose error constant is 11/720 to the Hermite
/// rule's 1/720 (both times h⁵ k⁗, opposite signs), the difference is 12× the
/// Hermite error; one-sided at the grid's ends, against h/24 (9k₀ + 19k₁ − 5k₂ + k₃)
/// (19/720), 20×, or its mirror h/24 (k₋₂ − 5k₋₁ + 19k₀ + 9k₁) on the last interval
/// (which had no check: a transition point 1.4 steps before the grid's end left its
/// clock 8e-7 off). `false` where the stencil lacks a sample.
#[inline(always)] // (out of line once it had a second caller: 1.5 % of a 3-DOF recompute)
fn unresolved(s: &Samples, j: usize, i: usize, h: f64, dk: C64) -> bool {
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
const LN_A_TOL: f64 = 1e-7;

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
fn ln_a_unresolved(ring: &Ring, j: usize, i: usize, len: usize, h: f64) -> bool {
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
fn hermite_dk(r0: &Roots, r1: &Roots, q0: &Roots, q1: &Roots, i: usize, h: f64) -> C64 {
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
fn unresolved_besides(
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
fn skip_in_window(carried: &[bool; MAX_ORDER], pole: Option<&SingularEvent>) -> [bool; MAX_ORDER] {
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
fn regular_interval(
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
const SHORT_GRID: usize = 64;

/// Absolute error goal of [`adaptive_interval`] on one grid interval, for Δτ and
/// Δ ln A alike: a hundredth of [`HERMITE_TOL`], so a refined interval is no worse
/// than the resolved ones around it.
const ADAPTIVE_TOL: f64 = 1e-10;

/// Levels of bisection [`adaptive_interval`] may use (pieces down to h/2¹²).
const ADAPTIVE_DEPTH: u32 = 12;

/// Bisections [`adaptive_interval`] may make on one interval (11 root solves
/// each). Where the integrand is not smooth at any scale the grid offers — a pole
/// of k a hair off the interval — the halves never agree, and depth alone let one
/// interval cost 2¹² bisections: random scenarios of the property test took 4×
/// their time. The near-miss of the tests needs 23 on its worst interval, the
/// shipped cases 1.
const ADAPTIVE_BISECTIONS: u32 = 64;

/// The variable a piece of an interval is integrated in: t itself, or, in a
/// transition's window, σ with t = t_c + side·σ² (σ ≥ 0, side the piece's side of
/// t_c), in which the integrands are smooth through the √(t − t_c) of the pair.
#[derive(Clone, Copy)]
enum Param {
    Time,
    Sigma { tc: f64, side: f64 },
}

impl Param {
    fn t(self, x: f64) -> f64 {
        match self {
            Param::Time => x,
            Param::Sigma { tc, side } => tc + side * x * x,
        }
    }

    /// dt/dx.
    fn dt(self, x: f64) -> f64 {
        match self {
            Param::Time => 1.0,
            Param::Sigma { side, .. } => 2.0 * side * x,
        }
    }
}

/// One end of a piece of an interval that the grid does not resolve: its place x
/// in the piece's [`Param`], the branch-ordered roots and their rates dk/dx
/// (k' = −F_t/F_k times dt/dx).
#[derive(Clone, Copy)]
struct Knot {
    x: f64,
    k: Roots,
    dk: Roots,
}

impl Knot {
    fn new(param: Param, x: f64, k: Roots, p: &[Partials; MAX_ORDER], n: usize) -> Self {
        let mut dk = rates(p, n);
        let dt = param.dt(x);
        for d in &mut dk[..n] {
            *d *= dt;
        }
        Knot { x, k, dk }
    }

    /// The roots at the fraction u of the piece [a, b], by cubic Hermite
    /// interpolation of both ends' values and rates (by linear interpolation where a
    /// rate is not finite): the predictions the root solver matches branches to.
    fn predict(a: &Knot, b: &Knot, u: f64, n: usize) -> Roots {
        let h = b.x - a.x;
        let mut p = a.k;
        for i in 0..n {
            let cubic = hermite((a.k[i], a.dk[i]), (b.k[i], b.dk[i]), h, u);
            p[i] = if finite(cubic) {
                cubic
            } else {
                a.k[i] + (b.k[i] - a.k[i]) * u
            };
        }
        p
    }
}

/// The cubic Hermite interpolant at the fraction u of a piece `h` long, from the
/// value and rate at each end.
fn hermite((va, ra): (C64, C64), (vb, rb): (C64, C64), h: f64, u: f64) -> C64 {
    let (u2, u3) = (u * u, u * u * u);
    va * (2.0 * u3 - 3.0 * u2 + 1.0)
        + ra * (h * (u3 - 2.0 * u2 + u))
        + vb * (-2.0 * u3 + 3.0 * u2)
        + rb * (h * (u3 - u2))
}

/// (∫ k_i, ∫ d ln A_i/dt, ∫ d ln γ_i/dt) per branch over one piece.
type PieceSums = [[C64; MAX_ORDER]; 3];

/// [`Piece::gauss5`] on [a, b], then on its halves, bisecting where they disagree by
/// more than the piece's share of [`ADAPTIVE_TOL`]: the sums over [a, b], less the
/// `pole` parts ρ/(t − t_s) of a singular point outside it (its window's integrands).
/// Each bisection point is solved from the cubic Hermite prediction of its piece's
/// ends, so branches keep their order through a near-miss that linear predictions
/// would confuse. `None` without a solution at some node; at the depth limit or out
/// of [`ADAPTIVE_BISECTIONS`] without agreement the best estimate is kept.
fn adaptive_sums(
    dec: &Decoupler,
    (param, pole, pair): (Param, Option<&SingularEvent>, Option<(usize, usize)>),
    a: &Knot,
    b: &Knot,
    n: usize,
) -> Option<PieceSums> {
    adaptive_sums_predicted(dec, (param, pole, pair), a, b, n, false)
}

/// [`adaptive_sums`], the pole branch of `pole` predicted by its (t − t_s) k where
/// `pole_predict` ([`Piece::predict`]).
fn adaptive_sums_predicted(
    dec: &Decoupler,
    (param, pole, pair): (Param, Option<&SingularEvent>, Option<(usize, usize)>),
    a: &Knot,
    b: &Knot,
    n: usize,
    pole_predict: bool,
) -> Option<PieceSums> {
    let mut acc = [[C64::new(0.0, 0.0); MAX_ORDER]; 3];
    let mut budget = ADAPTIVE_BISECTIONS;
    let mut piece = Piece {
        dec,
        param,
        pole,
        pair,
        n,
        pole_predict,
        budget: &mut budget,
        acc: &mut acc,
    };
    let whole = piece.gauss5(a, b)?;
    piece.bisect(a, b, whole, ADAPTIVE_TOL, ADAPTIVE_DEPTH)?;
    Some(acc)
}

/// (Δτ, Δ ln A) over [t_j, t_{j+1}] where the grid does not resolve k (a pole just
/// outside the window, a near-miss of two roots a little off the real axis), by
/// [`adaptive_sums`] in t. Without a solution at some node the plain rule is used.
fn adaptive_interval(dec: &Decoupler, s: &Samples, t: &[f64], j: usize) -> Option<Deltas> {
    let n = s.n;
    let (Some(ra), Some(pa), Some(rb), Some(pb)) =
        (s.roots[j], s.partials[j], s.roots[j + 1], s.partials[j + 1])
    else {
        return gl_interval(dec, s, t, j, None, &GAUSS5);
    };
    let a = Knot::new(Param::Time, t[j], ra, &pa, n);
    let b = Knot::new(Param::Time, t[j + 1], rb, &pb, n);
    let Some([dk, da, _]) = adaptive_sums(dec, (Param::Time, None, None), &a, &b, n) else {
        return gl_interval(dec, s, t, j, None, &GAUSS5);
    };
    Some(deltas(n, |i| (dk[i], da[i], None)))
}

/// Per branch (Δτ, Δ ln A, Δ ln γ) from `f`, each `None` where not finite.
fn deltas(n: usize, f: impl Fn(usize) -> (C64, C64, Option<C64>)) -> Deltas {
    let fin = |z: C64| Some(z).filter(|z| finite(*z));
    let mut out: Deltas = [(None, None, None); MAX_ORDER];
    for (i, o) in out.iter_mut().enumerate().take(n) {
        let (k, a, g) = f(i);
        *o = (fin(k), fin(a), g.and_then(fin));
    }
    out
}

/// The state of one [`adaptive_sums`]: what is integrated, where the sums go and
/// what is left to spend.
struct Piece<'a, 'm> {
    dec: &'a Decoupler<'m>,
    param: Param,
    pole: Option<&'a SingularEvent>,
    /// A coalescing pair whose t_c is an end of the piece: its d ln A/dt ~ 1/(t − t_c)
    /// is not integrable there (the pair carries ln γ), and is left out (zero).
    pair: Option<(usize, usize)>,
    n: usize,
    /// The pole branch predicted by the Hermite interpolant of (t − t_s) k, smooth
    /// where k ~ ρ/(t − t_s) is not (a piece with t_s at an end).
    pole_predict: bool,
    budget: &'a mut u32,
    acc: &'a mut PieceSums,
}

impl Piece<'_, '_> {
    /// The roots at the fraction u of [a, b] ([`Knot::predict`]; the pole branch by
    /// its (t − t_s) k where [`Piece::pole_predict`]).
    fn predict(&self, a: &Knot, b: &Knot, u: f64) -> Roots {
        let mut p = Knot::predict(a, b, u, self.n);
        if let (true, Some(sp), Param::Time) = (self.pole_predict, self.pole, self.param) {
            let (i, ts) = (sp.point.branch, sp.point.t);
            // w = (t − t_s) k and dw/dt = k + (t − t_s) dk/dt at both ends
            let w = |k: &Knot| {
                (
                    C64::new(k.x - ts, 0.0) * k.k[i],
                    k.k[i] + (k.x - ts) * k.dk[i],
                )
            };
            let h = b.x - a.x;
            let k = hermite(w(a), w(b), h, u) / (a.x + u * h - ts);
            if finite(k) {
                p[i] = k;
            }
        }
        p
    }

    /// 5-point Gauss–Legendre over the piece [a, b], the roots solved at its nodes
    /// from the Hermite predictions.
    fn gauss5(&self, a: &Knot, b: &Knot) -> Option<PieceSums> {
        let n = self.n;
        let h = b.x - a.x;
        let mut sums = [[C64::new(0.0, 0.0); MAX_ORDER]; 3];
        for (u, &w) in GAUSS5.x.iter().zip(GAUSS5.w) {
            let x = a.x + u * h;
            let tn = self.param.t(x);
            let p = point_at(self.dec, tn, &self.predict(a, b, *u))?;
            let jac = w * h * self.param.dt(x);
            for i in 0..n {
                let q = &p.partials[i];
                let (mut k, mut g, mut gg) = (p.roots[i], g_amp_of(q), g_gamma_of(q));
                if let Some(sp) = self.pole {
                    let r = 1.0 / (tn - sp.point.t);
                    let [pk, pa, pg] = residues(sp, i);
                    k -= pk * r;
                    g -= pa * r;
                    gg -= pg * r;
                }
                if self.pair.is_some_and(|(a, b)| i == a || i == b) {
                    g = C64::new(0.0, 0.0);
                }
                sums[0][i] += jac * k;
                sums[1][i] += jac * g;
                sums[2][i] += jac * gg;
            }
        }
        Some(sums)
    }

    /// Adds to the sums the integral over [a, b], of which `whole` is the one-piece
    /// estimate.
    fn bisect(&mut self, a: &Knot, b: &Knot, whole: PieceSums, tol: f64, depth: u32) -> Option<()> {
        let n = self.n;
        *self.budget = self.budget.saturating_sub(1);
        let xm = 0.5 * (a.x + b.x);
        let pm = point_at(self.dec, self.param.t(xm), &self.predict(a, b, 0.5))?;
        let m = Knot::new(self.param, xm, pm.roots, &pm.partials, n);
        let left = self.gauss5(a, &m)?;
        let right = self.gauss5(&m, b)?;
        let mut diff = 0.0f64;
        for (c, w) in whole.iter().enumerate() {
            for i in 0..n {
                diff = diff.max((left[c][i] + right[c][i] - w[i]).norm());
            }
        }
        if diff <= tol || depth == 0 || *self.budget == 0 || !diff.is_finite() {
            for c in 0..3 {
                for i in 0..n {
                    self.acc[c][i] += left[c][i] + right[c][i];
                }
            }
            return Some(());
        }
        self.bisect(a, &m, left, 0.5 * tol, depth - 1)?;
        self.bisect(&m, b, right, 0.5 * tol, depth - 1)
    }
}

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

/// ∫ over [t_j, t_{j+1}] of a grid function by the four-point rule (one-sided at
/// the ends of the grid or of the data).
fn four_point(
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

type Deltas = [(Option<C64>, Option<C64>, Option<C64>); MAX_ORDER];

/// Gauss quadrature ([`Rule`]) over [t_j, t_{j+1}] in t, with the pole parts at a
/// singular point taken out and integrated exactly. Returns (Δτ, Δ ln A, —) per
/// branch.
fn gl_interval(
    dec: &Decoupler,
    s: &Samples,
    t: &[f64],
    j: usize,
    sing: Option<&SingularEvent>,
    rule: &Rule,
) -> Option<Deltas> {
    let n = s.n;
    let (ta, tb) = (t[j], t[j + 1]);
    let h = tb - ta;
    let ra = s.roots[j];
    let rb = s.roots[j + 1];
    let base: Roots = ra.or(rb)?;
    let mut acc_k = [C64::new(0.0, 0.0); MAX_ORDER];
    let mut acc_a = [C64::new(0.0, 0.0); MAX_ORDER];
    // the interval that holds t_s in two pieces, so that no node falls on it (the
    // middle node of a step centred on a double zero of det O did, and the clocks
    // stopped there)
    let split = sing.map(|sp| sp.point.t).filter(|&ts| ta < ts && ts < tb);
    let rule = if split.is_some() { &GAUSS5 } else { rule };
    let pieces = match split {
        Some(ts) => [(ta, ts), (ts, tb)],
        None => [(ta, tb); 2],
    };
    let nodes = pieces[..if split.is_some() { 2 } else { 1 }]
        .iter()
        .flat_map(|&(p, q)| {
            rule.x
                .iter()
                .zip(rule.w)
                .enumerate()
                .map(move |(node, (x, w))| (node, p + x * (q - p), w * (q - p)))
        });
    for (node, tn, wh) in nodes {
        let (tn, roots, partials) = match rule.sample(node, j) {
            Some(js) => (t[js], s.roots[js]?, s.partials[js]?),
            None => {
                let x = (tn - ta) / h;
                let mut pred = base;
                for i in 0..n {
                    pred[i] = match (ra, rb) {
                        (Some(a), Some(b)) => a[i] + (b[i] - a[i]) * x,
                        _ => base[i],
                    };
                }
                if let Some(sp) = sing {
                    // the pole branch scales like 1/(t − t_s) from the endpoint on its side
                    let i = sp.point.branch;
                    let (te, re) = if tn < sp.point.t { (ta, ra) } else { (tb, rb) };
                    if let Some(re) = re {
                        pred[i] = re[i] * ((te - sp.point.t) / (tn - sp.point.t));
                    }
                }
                let p = point_at(dec, tn, &pred)?;
                (tn, p.roots, p.partials)
            }
        };
        for i in 0..n {
            let mut k = roots[i];
            let mut ga = g_amp_of(&partials[i]);
            if let Some(sp) = sing {
                let d = tn - sp.point.t;
                k -= sp.res_k[i] / d;
                ga -= sp.res_lna[i] / d;
            }
            acc_k[i] += wh * k;
            acc_a[i] += wh * ga;
        }
    }
    Some(deltas(n, |i| {
        let [pk, pa, _] = sing.map_or([C64::new(0.0, 0.0); 3], |sp| pole_integrals(sp, ta, tb, i));
        (acc_k[i] + pk, acc_a[i] + pa, None)
    }))
}

/// The most transition points one grid interval is split at (more fall back to the
/// nearer event's split alone).
const MAX_SPLITS: usize = 4;

/// One piece of a window's interval for [`sigma_interval`]: [p, q] with the roots at
/// both ends, integrated in σ about `tc` (one of its ends, or the window's event).
#[derive(Clone, Copy)]
struct SigmaPiece {
    p: f64,
    kp: Roots,
    q: f64,
    kq: Roots,
    tc: f64,
    /// The partials at p and at q (`None` at t_c itself, where F_k = 0 for the pair).
    pp: Option<[Partials; MAX_ORDER]>,
    pq: Option<[Partials; MAX_ORDER]>,
    /// The coalescing pair where t_c is an end of the piece.
    pair: Option<(usize, usize)>,
}

/// The pieces of [t_j, t_{j+1}] for [`sigma_interval`]: the whole, about the
/// window's t_c, where no transition point lies inside; else cut at each transition
/// point t_c,m inside and half-way between neighbouring ones, every piece about the
/// t_c,m at one of its ends, so that each √(t − t_c,m) sits at a piece's end where
/// σ smooths it. (Two points 9e-4 s apart in one step had left the second √ inside a
/// piece: the clocks 1e-5 off a finer grid's.) The roots half-way are solved from the
/// path the step was followed on ([`Samples::resolved`]); `None` where that fails.
fn sigma_pieces(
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
fn split_at_all(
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
fn sigma_pieces_adaptive(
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
fn sigma_interval(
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

/// The residues at t_s of branch i's k, d ln A/dt and d ln γ/dt (ln γ = ln A +
/// ½ Ln F_k: the last is the second's plus half that of d ln F_k/dt).
fn residues(sp: &SingularEvent, i: usize) -> [f64; 3] {
    [
        sp.res_k[i],
        sp.res_lna[i],
        sp.res_lna[i] + 0.5 * sp.res_lnfk[i],
    ]
}

/// [`residues`] ρ integrated as ρ/(t − t_s) over [ta, tb]: ρ (ln|tb − t_s| −
/// ln|ta − t_s|), and −iπρ where the interval crosses t_s (export.md's t + i0).
fn pole_integrals(sp: &SingularEvent, ta: f64, tb: f64, i: usize) -> [C64; 3] {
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
fn shared_interval(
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

/// How close (in steps) to a window's interval a zero of a pair's (k_a − k_b)²
/// must come for [`near_coalescence`].
const NEAR_STEPS: f64 = 1.0;

/// Whether two branches may coalesce within [`NEAR_STEPS`] of the window's interval
/// [t_j, t_{j+1}] in complex t: a complex turning point so close to the real axis
/// that the window's fixed rules, whose nodes are a fraction of a step apart, do not
/// resolve k there. (On a 0.059 s grid a real root passing a complex pair 0.0033 s
/// off the axis, inside a transition's window, left every later clock 7e-6 off a
/// finer grid's; the transition's own pair can have one too, 0.014 s off the axis
/// and 0.8 s before its transition point on a quick tanh schedule.) The test is on
/// the cubic Hermite interpolant p(u), u ∈ [0, 1], of each pair's (k_a − k_b)²,
/// which is analytic there and about linear near its zero (the rates are the exact
/// k'): a zero within δ of u shows as |p(u)| ≤ δ |p'(u)|, checked at u = 0, ¼, …, 1
/// (the nearest check point is within ⅛ of the zero's real part). Not tested: a
/// pair within [`NEAR_STEPS`] + 1 steps of one of its own transition points (that
/// point is the zero, and σ smooths it), and the pairs of a `pole` branch (its
/// branch and t_s) as near t_s (their cubic does not follow k ~ ρ/(t − t_s); on
/// Table 1's 3-DOF u case they flagged the five intervals around t_s). Most pairs are
/// settled by bounds from the Hermite basis: |p| ≥ dist(0, [p(0), p(1)]) − 4/27
/// (|p'(0)| + |p'(1)|) and |p'| ≤ 1.5 |p(1) − p(0)| + |p'(0)| + |p'(1)| on [0, 1].
fn near_coalescence(
    s: &Samples,
    ring: &Ring,
    ev: &Events,
    t: &[f64],
    j: usize,
    pole: Option<(usize, f64)>,
) -> bool {
    let h = t[j + 1] - t[j];
    let reach = (NEAR_STEPS + 1.0) * h;
    let own_point_near = |a: usize, b: usize| {
        ev.transitions.iter().any(|tr| {
            let (x, y) = tr.point.branches;
            let tc = tr.point.t;
            ((x, y) == (a, b) || (y, x) == (a, b)) && t[j] - reach <= tc && tc <= t[j + 1] + reach
        })
    };
    let n = s.n;
    let (Some(ra), Some(rb)) = (s.roots[j], s.roots[j + 1]) else {
        return false;
    };
    // k' = −F_t/F_k, from the grid rows
    let (qa, qb) = (&ring.at(j).q, &ring.at(j + 1).q);
    for a in 0..n {
        for b in a + 1..n {
            let pole_near = pole.is_some_and(|(p, ts)| {
                (p == a || p == b) && t[j] - reach <= ts && ts <= t[j + 1] + reach
            });
            if pole_near || own_point_near(a, b) {
                continue;
            }
            let (e0, e1) = (ra[a] - ra[b], rb[a] - rb[b]);
            let (f0, f1) = (e0 * e0, e1 * e1);
            let (g0, g1) = (
                -2.0 * h * e0 * (qa[a] - qa[b]),
                -2.0 * h * e1 * (qb[a] - qb[b]),
            );
            if !(finite(g0) && finite(g1)) {
                continue;
            }
            let (ag0, ag1) = (roots::abs(g0), roots::abs(g1));
            let basis = (4.0 / 27.0) * (ag0 + ag1);
            let slope = 1.5 * roots::abs(f1 - f0) + ag0 + ag1;
            if segment_distance(f0, f1) - basis > NEAR_STEPS * slope {
                continue;
            }
            let (c2, c3) = (3.0 * (f1 - f0) - 2.0 * g0 - g1, 2.0 * (f0 - f1) + g0 + g1);
            for u in [0.0, 0.25, 0.5, 0.75, 1.0] {
                let p = f0 + u * (g0 + u * (c2 + u * c3));
                let dp = g0 + u * (2.0 * c2 + 3.0 * u * c3);
                if p.norm_sqr() <= NEAR_STEPS * NEAR_STEPS * dp.norm_sqr() {
                    return true;
                }
            }
        }
    }
    false
}

/// The distance from 0 to the segment [p, q] of the complex plane.
fn segment_distance(p: C64, q: C64) -> f64 {
    let d = q - p;
    let l2 = d.norm_sqr();
    if !(l2 > 0.0) {
        return roots::abs(p);
    }
    let u = (-(p.re * d.re + p.im * d.im) / l2).clamp(0.0, 1.0);
    roots::abs(p + d * u)
}

/// (Δτ, Δ ln A) over a singular point's window interval [t_j, t_{j+1}] that does not
/// hold t_s, by [`adaptive_sums`] in t on the integrands less their pole parts, which
/// are added back integrated exactly (as [`gl_interval`] does): where
/// [`near_coalescence`] finds the fixed rule unable to resolve k (a windows reaches
/// up to [`events::WINDOW_STEPS`] steps, and a near-miss 0.7 steps off the axis 0.35 s
/// after a singular point had left the clocks 1.8e-7 off). The interval that holds
/// t_s goes to [`singular_holding_adaptive`]. `None` where a node has no solution,
/// and for an interval with t_s at an end (the fixed rule's, whose nodes are off it).
fn singular_adaptive(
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
fn singular_holding_adaptive(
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
const HOLDING_GAP: f64 = 1e-3;

#[cfg(test)]
mod tests {
    use super::super::fixtures::{WITH_EVENTS, shipped};
    use super::super::quadrature::GAUSS_LEGENDRE_7;
    use super::*;

    const GAUSS7_UNIT: Nodes<7> = GAUSS_LEGENDRE_7.on_unit();
    /// 7-point Gauss–Legendre (degree 13), the reference for the per-interval rules.
    const GAUSS7: Rule = Rule {
        x: &GAUSS7_UNIT.x,
        w: &GAUSS7_UNIT.w,
        ends: false,
    };

    /// Largest |difference| over branches of (Δτ, Δ ln A, Δ ln γ), skipping Δ ln A of
    /// the branches in `skip` (the coalescing pair: carried by ln γ instead).
    fn max_diff(a: &Deltas, b: &Deltas, n: usize, skip: (usize, usize)) -> f64 {
        let mut m = 0.0f64;
        for i in 0..n {
            let pairs = [(a[i].0, b[i].0), (a[i].1, b[i].1), (a[i].2, b[i].2)];
            for (c, (x, y)) in pairs.into_iter().enumerate() {
                if c == 1 && (i == skip.0 || i == skip.1) {
                    continue;
                }
                match (x, y) {
                    (Some(x), Some(y)) => m = m.max((x - y).norm()),
                    (None, None) => {}
                    _ => m = f64::INFINITY,
                }
            }
        }
        m
    }

    /// Per interval of every event window on the four shipped cases with events:
    /// the rule [`rule_for`] picks against 7-point Gauss. Where it picks Lobatto-4
    /// (≥ LOBATTO_STEPS from the event) its deviation must stay below 1e-11 an
    /// interval: a window's ≤ 50 intervals then add < 1e-9, the error a step of the
    /// grid rules at the window's edge (measured: 6e-12 at transitions, 2e-13 with a
    /// pole subtracted at singular points).
    #[test]
    fn lobatto_against_gauss7() {
        // worst[window kind][rule]: kind 0 transition, 1 singular; rule 0 Gauss5, 1 Lobatto4
        let mut worst = [[0.0f64; 2]; 2];
        let mut far = 0;
        for name in WITH_EVENTS {
            let sc = shipped(name);
            let dec = Decoupler::new(&sc.model, sc.output);
            let t = sc.time.times();
            let s = Samples::compute(&dec, &t).expect("samples");
            let ev = super::super::events::find(&dec, &s, &t);
            let h = t[1] - t[0];
            for j in 0..t.len() - 1 {
                let (kind, te) = match ev.window_of(j, &t) {
                    None => continue,
                    Some(EventRef::Transition(e)) => (0, ev.transitions[e].point.t),
                    Some(EventRef::Singular(e)) => (1, ev.singulars[e].point.t),
                };
                if !rule_for(t[j], t[j + 1], te, h).ends {
                    continue;
                }
                far += 1;
                let run = |rule: &Rule| match ev.window_of(j, &t) {
                    Some(EventRef::Transition(e)) => {
                        sigma_interval(&dec, &s, &ev, &t, j, (&ev.transitions[e], None), rule)
                            .unwrap()
                    }
                    Some(EventRef::Singular(e)) => {
                        gl_interval(&dec, &s, &t, j, Some(&ev.singulars[e]), rule).unwrap()
                    }
                    None => unreachable!(),
                };
                let skip = match ev.window_of(j, &t) {
                    Some(EventRef::Transition(e)) => ev.transitions[e].point.branches,
                    _ => (usize::MAX, usize::MAX),
                };
                let reference = run(&GAUSS7);
                for (r, rule) in [&GAUSS5, &LOBATTO4].into_iter().enumerate() {
                    let d = max_diff(&run(rule), &reference, s.n, skip);
                    worst[kind][r] = worst[kind][r].max(d);
                }
            }
        }
        println!(
            "worst per-interval |rule − Gauss7| beyond {LOBATTO_STEPS} steps ({far} intervals): \
             transitions Gauss5 {:.1e} Lobatto4 {:.1e}; singular points Gauss5 {:.1e} Lobatto4 {:.1e}",
            worst[0][0], worst[0][1], worst[1][0], worst[1][1]
        );
        assert!(far > 100, "only {far} intervals took Lobatto4");
        for (kind, w) in ["transition", "singular"].iter().zip(&worst) {
            assert!(w[1] < 1e-11, "{kind} windows: Lobatto4 off by {:.1e}", w[1]);
        }
    }

    /// Both series against the library on their whole range.
    #[test]
    fn atan_and_atanh_series_match_the_library() {
        type Function = fn(f64) -> f64;
        let series: [(Function, Function, &str); 2] = [
            (atan_small, f64::atan, "atan"),
            (atanh_small, f64::atanh, "atanh"),
        ];
        for (small, exact, name) in series {
            let mut worst = 0.0f64;
            for k in -1000..=1000 {
                let x = SMALL_TURN * f64::from(k) / 1000.0;
                worst = worst.max((small(x) - exact(x)).abs());
            }
            assert!(
                worst <= 2.0 * f64::EPSILON * SMALL_TURN,
                "off {name} by {worst:.1e}"
            );
        }
    }

    /// The continued Ln F_k stays on the principal one (its argument modulo 2π) at
    /// every sample: the turns and the modulus ratios summed step by step do not
    /// drift off it.
    #[test]
    fn continued_arg_fk_is_the_principal_one_mod_2pi() {
        for name in [
            "table1-3dof-u-mw1",
            "table1-3dof-theta-mw1",
            "table1-2dof-u",
        ] {
            let sc = shipped(name);
            let dec = Decoupler::new(&sc.model, sc.output);
            let t = sc.time.times();
            let s = Samples::compute(&dec, &t).expect("samples");
            let ev = super::super::events::find(&dec, &s, &t);
            let ln = unwrap_ln_fk(&dec, &s, &ev, &t);
            let (mut worst, mut worst_abs) = (0.0f64, 0.0f64);
            let mut count = 0;
            for (j, row) in ln.iter().enumerate() {
                let Some(p) = &s.partials[j] else { continue };
                for i in 0..s.n {
                    let Some(v) = row[i] else { continue };
                    let fk = p[i].fk;
                    let off = (v.im - fk.im.atan2(fk.re)) / TAU;
                    worst = worst.max((off - off.round()).abs() * TAU);
                    worst_abs = worst_abs.max((v.re - 0.5 * fk.norm_sqr().ln()).abs());
                    count += 1;
                }
            }
            println!(
                "{name}: continued Ln F_k vs principal: arg (mod 2π) {worst:.1e} rad, \
                 ln|F_k| {worst_abs:.1e} over {count} values"
            );
            assert!(count > 1000, "{name}: {count} values");
            // each step adds a rounding (~1e-16) to the continued values: 2000 steps
            // drift by ~1e-14, and 1e-12 leaves room without hiding a wrong step
            // (a wrong turn is ≥ 2π, a wrong ratio's atanh ≥ 1e-5 on these grids)
            assert!(
                worst < 1e-12,
                "{name}: continued arg off the principal by {worst:.1e} rad"
            );
            assert!(
                worst_abs < 1e-12,
                "{name}: continued ln|F_k| off ½ ln|F_k|² by {worst_abs:.1e}"
            );
        }
    }
}

//! The bridged approximation: the composite of Eq. 2.12 away from turning points,
//! the state equations integrated across them.
//!
//! The composite fails where two branches mix: at a real transition point
//! ((∂F/∂k)^{−1/2} blows up) and near a complex turning point close to the real axis
//! (η small: the mode the composite assigns the energy to is not the one the
//! solution follows). Away from them it is accurate; so:
//!
//! - **Windows.** Around every real transition point and every complex turning point
//!   with η ≤ [`ETA_BRIDGE`], at Re t*: each side extends along the real axis until
//!   ∫ |k_a − k_b|/2 dt = [`REACH`] (the pair's phase separation, the same measure as
//!   η, so a window is as wide as the mixing zone in the fast clock, not in seconds).
//!   Overlapping windows are merged; an edge within [`SINGULAR_MARGIN`] of a singular
//!   point is pushed past it (O(t) is nearly singular there, so neither the map from
//!   the output's derivatives to the state nor the re-fit of the c_i is well
//!   conditioned). Edges are snapped outward to grid samples.
//! - **Where the time scales are not separated**, with no turning point in sight:
//!   the expansion is one in the adiabatic ratio ε = |(k_a − k_b)'|/|k_a − k_b|² of
//!   each pair, and where ε is not small the composite drifts however it is fixed
//!   (a 3-DOF u case with a rational M_ẇ: a slow real root near zero next to a
//!   complex pair of period 10–20 s while V sweeps on a 10 s scale, bridged RMS
//!   0.52 from the end of its one window on). A stretch where ε rises above
//!   [`EPS_OPEN`] is a window too, from and to where it is below [`EPS_EDGE`].
//! - **Into a window** (t_a): the approximation's output derivatives
//!   y^(m) = Re Σ c_i A_i e^{τ_i} B_{m,i} with B_m = k^m + m k^{m−1} L + ½m(m−1) k^{m−2} k'
//!   (L = d ln A_i/dt, k' = −F_t/F_k: the composite's own derivatives to first order
//!   in the slow scale, one order better than the plain Vandermonde k^m), mapped to the
//!   state with O(t_a)⁻¹. A window starting at time.start takes the initial state.
//! - **Across it**: x' = A(t) x with DOP853 at the exact response's tolerance, y = c₀x.
//!   From time.start that is the exact response itself, which is taken as it is
//!   (where it reached t_b) rather than integrated a second time.
//! - **Out of it** (t_b): Y = O(t_b) x(t_b), and the c_i re-fixed from
//!   Σ c_i A_i(t_b) B_{m,i}(t_b) = Y_m; then y = Re Σ c_i A_i(t) e^{τ_i(t) − τ_i(t_b)}
//!   (clocks referred to t_b, so no e^{τ(t_b)} overflows). The same B is used both
//!   ways, so leaving and re-entering the composite at one instant is the identity.

use super::approx::{ClockExponentials, exp_c, fit_coefficients, singular_null_reach};
use super::clocks::g_amp;
use super::decouple::{Decoupler, MAX_ORDER, solve_small};
use super::events::Events;
use super::exact::{Initial, TOLERANCE, state_rhs};
use super::ode;
use super::roots::Partials;
use super::samples::Samples;
use super::solution::{ComplexTurningPoint, Solution};
use crate::model::LinearModel;
use nalgebra::DMatrix;
use num_complex::Complex64 as C64;

/// Complex turning points with η at most this are bridged (η ≳ 1: the composite is
/// safe there).
pub const ETA_BRIDGE: f64 = 0.5;
/// Each side of a window: ∫ |k_a − k_b|/2 dt along the real axis.
pub const REACH: f64 = 2.0;
/// A window edge closer than this (s) to a singular point is pushed past it.
pub const SINGULAR_MARGIN: f64 = 1.0;
/// Where the composite is not trusted and the state equations are integrated
/// instead, in windows of their own ([`unseparated`]): a stretch where the
/// [`adiabatic_ratio`] rises above this.
///
/// The two thresholds, from 133 shipped and unseen scenarios (the 131 A/B ones
/// and two rational M_ẇ cases; bridged RMS error): a window over every ratio
/// above 0.1 changed eleven, ten for the better (a rational M_ẇ case 0.52 → 0.008,
/// another 0.14 → 0.004, the largest initial values 0.148 → 0.002) but the
/// caption's 3-DOF u case had 0.78 of its time integrated and another went 0.015 →
/// 0.023; with 0.05, most of some cases was integrated and one with no turning
/// point went 0.022 → 0.041; with 0.2 the rational case kept 0.075 and the
/// caption's case went 0.049 → 0.092. The hand-over back to the composite at a
/// window's far edge is itself an O(ε) error, so a window should open only where
/// the ratio is large and close only where it has fallen well below: open at 0.2,
/// close at 0.07, changed six, all for the better (0.52 → 0.0017 with 0.38 of the
/// time integrated, 0.14 → 0.0014, 0.148 → 0.0005, the caption's case 0.049 →
/// 0.044 with 0.54 integrated, a case over negative times 0.016 → exact, an
/// all-zero model's n-fold root from null to exact). The shipped cases' largest
/// ratio outside their windows is 0.085, and no other shipped case changed.
pub const EPS_OPEN: f64 = 0.2;
/// Where a window of [`EPS_OPEN`] ends: the ratio back below this.
pub const EPS_EDGE: f64 = 0.07;
/// Windows closer than this (s) are merged into one.
pub const MERGE_GAP: f64 = 1.0;

/// A point to bridge: its time on the real axis and the two branches that mix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Centre {
    pub t: f64,
    pub branches: (usize, usize),
}

/// The centres of the windows: real transition points and strong complex ones.
pub fn centres(ev: &Events, ctp: &[ComplexTurningPoint]) -> Vec<Centre> {
    let mut c: Vec<Centre> = ev
        .transitions
        .iter()
        .map(|tr| Centre {
            t: tr.point.t,
            branches: tr.point.branches,
        })
        .chain(ctp.iter().filter(|p| p.eta <= ETA_BRIDGE).map(|p| Centre {
            t: p.t.re,
            branches: p.branches,
        }))
        .collect();
    c.sort_by(|a, b| a.t.total_cmp(&b.t));
    c
}

/// Transition points just beyond either end of the window, where the end itself is
/// in their mixing zone: a pair that is real, or conjugate, at the end sample whose
/// squared gap D = (k_a − k_b)², continued linearly with its exact rate, vanishes
/// outside the window within [`REACH`] of phase separation (∫ |k_a − k_b|/2 dt ≈
/// |k_a − k_b| |Δt| / 3 for a gap ~ √(t_c − t)). Not events of the window (nothing is
/// reported of them), but bridged: a window ending 1e-3 s before a transition point
/// had its last seconds' composite 6× max |exact| off, the bridged response with it.
pub fn beyond_the_ends(s: &Samples, t: &[f64]) -> Vec<Centre> {
    let len = t.len();
    let mut out = Vec::new();
    if len < 2 {
        return out;
    }
    for (j, outward) in [(0, -1.0), (len - 1, 1.0)] {
        let Some(p) = s.point(j) else { continue };
        let mut best: Option<(f64, Centre)> = None;
        for a in 0..s.n {
            for b in a + 1..s.n {
                let (ka, kb) = (p.roots[a], p.roots[b]);
                let real = ka.im == 0.0 && kb.im == 0.0;
                if !(real || ka == kb.conj()) {
                    continue;
                }
                let g = ka - kb;
                let d = (g * g).re;
                let dd = (2.0 * g * (p.dk(a) - p.dk(b))).re;
                let x = -d / dd;
                let reach = g.norm() * x.abs() / 3.0;
                if x.is_finite() && x * outward > 0.0 && reach < REACH {
                    let c = Centre {
                        t: t[j] + x,
                        branches: (a, b),
                    };
                    if best.is_none_or(|(r, _)| reach < r) {
                        best = Some((reach, c));
                    }
                }
            }
        }
        out.extend(best.map(|(_, c)| c));
    }
    out
}

/// Grid index windows [ja, jb] (merged, sorted).
pub fn windows(
    s: &Samples,
    t: &[f64],
    centres: &[Centre],
    singular: &[f64],
) -> Vec<(usize, usize)> {
    let len = t.len();
    if len < 2 {
        return Vec::new();
    }
    let h = t[1] - t[0];
    let idx = |x: f64| (((x - t[0]) / h).round().max(0.0) as usize).min(len - 1);
    let mut w: Vec<(usize, usize)> = Vec::new();
    // |k_a − k_b|/2 of a pair at a sample, taken once (NaN until then: the values are
    // finite): each step of a walk reads two samples, and the centres of one pair
    // walk over the same ones
    let mut half_gaps: Vec<((usize, usize), Vec<f64>)> = Vec::new();
    for c in centres {
        let (a, b) = c.branches;
        let at = match half_gaps.iter().position(|(pair, _)| *pair == (a, b)) {
            Some(k) => k,
            None => {
                half_gaps.push(((a, b), vec![f64::NAN; len]));
                half_gaps.len() - 1
            }
        };
        let gap = &mut half_gaps[at].1;
        let mut f = |j: usize| -> f64 {
            if gap[j].is_nan() {
                gap[j] = s.roots[j]
                    .map(|r| 0.5 * super::roots::abs(r[a] - r[b]))
                    .filter(|v| v.is_finite())
                    .unwrap_or(0.0);
            }
            gap[j]
        };
        let jc = idx(c.t);
        let (mut lo, mut acc) = (jc, 0.0);
        while lo > 0 && acc < REACH {
            acc += 0.5 * h * (f(lo) + f(lo - 1));
            lo -= 1;
        }
        let (mut hi, mut acc) = (jc, 0.0);
        while hi + 1 < len && acc < REACH {
            acc += 0.5 * h * (f(hi) + f(hi + 1));
            hi += 1;
        }
        w.push((lo, hi));
    }
    w.extend(unseparated(s, t, &w));
    // push edges past singular points and merge, until nothing changes
    for _ in 0..8 {
        let before = w.clone();
        for win in w.iter_mut() {
            for &ts in singular {
                if (t[win.0] - ts).abs() < SINGULAR_MARGIN {
                    let x = ((ts - SINGULAR_MARGIN - t[0]) / h).floor().max(0.0) as usize;
                    win.0 = win.0.min(x);
                }
                if (t[win.1] - ts).abs() < SINGULAR_MARGIN {
                    let x =
                        (((ts + SINGULAR_MARGIN - t[0]) / h).ceil().max(0.0) as usize).min(len - 1);
                    win.1 = win.1.max(x);
                }
            }
        }
        w.sort();
        let mut merged: Vec<(usize, usize)> = Vec::new();
        for win in w {
            match merged.last_mut() {
                // overlapping, or apart by less than MERGE_GAP: a hand-off to the
                // composite for a step or two and back gains nothing and moved with
                // the grid (an unseen 3-DOF w case: one window on 1001 samples, two
                // 0.02 s apart on 4001, and the second started from the composite)
                Some(last) if t[win.0] - t[last.1] < MERGE_GAP => last.1 = last.1.max(win.1),
                _ => merged.push(win),
            }
        }
        w = merged;
        if w == before {
            break;
        }
    }
    w
}

/// The largest adiabatic ratio ε = |(k_a − k_b)'| / |k_a − k_b|² of a pair at
/// sample j, with k' = −F_t/F_k exact (`None` without an equation there). The
/// multiple-scales expansion is one in ε: its first neglected terms, and the modes'
/// coupling, are O(ε) relative (ε ~ (t − t_c)^{−3/2} next to a transition point,
/// where it fails outright). NaN or ∞ at an exact double root.
pub fn adiabatic_ratio(s: &Samples, j: usize) -> Option<f64> {
    adiabatic_ratio2(s, j).map(f64::sqrt)
}

/// ε² of [`adiabatic_ratio`]: the windows compare it with the squared thresholds,
/// no square root per pair (it runs at every sample outside the other windows).
#[inline]
fn adiabatic_ratio2(s: &Samples, j: usize) -> Option<f64> {
    let (roots, partials) = (s.roots[j].as_ref()?, s.partials[j].as_ref()?);
    Some(with_order!(s.n, N => ratio2_n::<N>(roots, partials)))
}

/// [`adiabatic_ratio2`] for a const order (the pairs' loops unroll).
#[inline]
fn ratio2_n<const N: usize>(roots: &[C64; MAX_ORDER], partials: &[Partials; MAX_ORDER]) -> f64 {
    let dk = super::samples::rates(partials, N);
    let mut e = 0.0f64;
    for a in 0..N {
        for b in a + 1..N {
            let g2 = (roots[a] - roots[b]).norm_sqr();
            let r = (dk[a] - dk[b]).norm_sqr() / (g2 * g2);
            // (NaN kept: `max` would drop it)
            e = if r.is_nan() { r } else { e.max(r) };
        }
    }
    e
}

/// Windows where the modes' time scales are not separated, outside the windows
/// `taken` already: each run of grid samples with [`adiabatic_ratio`] above
/// [`EPS_EDGE`] that reaches above [`EPS_OPEN`] somewhere (an exact double root, NaN,
/// counts as above both), widened by a sample on each side.
fn unseparated(s: &Samples, t: &[f64], taken: &[(usize, usize)]) -> Vec<(usize, usize)> {
    let len = t.len();
    let mut out = Vec::new();
    // (first sample, largest ε²) of the run under way
    let mut run: Option<(usize, f64)> = None;
    for j in 0..=len {
        let free = j < len && !taken.iter().any(|&(a, b)| a <= j && j <= b);
        let e = free
            .then(|| adiabatic_ratio2(s, j))
            .flatten()
            .map(|e| if e.is_nan() { f64::INFINITY } else { e })
            .filter(|&e| e > EPS_EDGE * EPS_EDGE);
        run = match (e, run) {
            (Some(e), None) => Some((j, e)),
            (Some(e), Some((a, peak))) => Some((a, peak.max(e))),
            (None, Some((a, peak))) => {
                if peak > EPS_OPEN * EPS_OPEN {
                    out.push((a.saturating_sub(1), j.min(len - 1)));
                }
                None
            }
            (None, None) => None,
        };
    }
    out
}

/// B_m of branch i at sample j (see the module doc); `None` where not finite.
pub(super) fn basis(s: &Samples, j: usize, i: usize, n: usize) -> Option<[C64; MAX_ORDER]> {
    let p = s.point(j)?;
    let k = p.roots[i];
    let l = g_amp(&p, i);
    let kd = p.dk(i);
    let mut b = [C64::new(0.0, 0.0); MAX_ORDER];
    let mut pw = [C64::new(1.0, 0.0); MAX_ORDER + 1];
    for m in 1..=n {
        pw[m] = pw[m - 1] * k;
    }
    for (m, bm) in b.iter_mut().enumerate().take(n) {
        let mf = m as f64;
        let mut v = pw[m];
        if m >= 1 {
            v += mf * pw[m - 1] * l;
        }
        if m >= 2 {
            v += 0.5 * mf * (mf - 1.0) * pw[m - 2] * kd;
        }
        *bm = v;
    }
    b.iter()
        .take(n)
        .all(|z| z.re.is_finite() && z.im.is_finite())
        .then_some(b)
}

/// The composite's terms c_i A_i(t_j) e^{τ_i(t_j) − τ_i(t_ref)}.
pub(super) fn terms(sol: &Solution, c: &[C64], j: usize, jr: usize) -> Option<[C64; MAX_ORDER]> {
    terms_from(
        sol,
        c.get(..sol.order)?,
        j,
        &reference_clocks(sol, jr)?,
        None,
    )
}

/// τ_i(t_ref) of every branch at sample `jr`, or `None` if one is missing.
fn reference_clocks(sol: &Solution, jr: usize) -> Option<[C64; MAX_ORDER]> {
    let mut tr = [C64::new(0.0, 0.0); MAX_ORDER];
    for (i, x) in tr.iter_mut().enumerate().take(sol.order) {
        *x = sol.clocks.get(jr)?.get(i).copied().flatten()?;
    }
    Some(tr)
}

/// The sums' e^{τ_i(t_j)} at one sample ([`ClockExponentials`]) and e^{−τ_i(t_ref)}:
/// with them a term is two products instead of an exponential (the bridged stage
/// 0.19 → 0.14 ms on table1-3dof-u-mw1, whose composite stretch after its window is
/// 956 samples).
#[derive(Clone, Copy)]
pub(super) struct Stored<'a> {
    pub e_tau: &'a [C64; MAX_ORDER],
    pub inv_ref: &'a [C64; MAX_ORDER],
}

/// [`terms`] with the reference clocks `tr` already read. A branch takes
/// e^{τ − τ_ref} from `stored` where both factors are inside [`REUSE_RANGE`] (near
/// overflow or underflow their product need not be); else branches whose amplitude
/// and referred clock are exactly conjugate to an earlier branch's (a conjugate
/// pair) reuse that branch's A e^{τ − τ_ref}, conjugated: one exponential per pair.
pub(super) fn terms_from(
    sol: &Solution,
    c: &[C64],
    j: usize,
    tr: &[C64; MAX_ORDER],
    stored: Option<Stored>,
) -> Option<[C64; MAX_ORDER]> {
    let n = c.len();
    let amp = sol.amplitudes.get(j)?;
    let clk = sol.clocks.get(j)?;
    let usable = |z: C64| REUSE_RANGE.contains(&z.norm_sqr());
    let mut ae = [C64::new(0.0, 0.0); MAX_ORDER];
    let mut arg = [C64::new(0.0, 0.0); MAX_ORDER];
    let mut a_of = [C64::new(0.0, 0.0); MAX_ORDER];
    let mut e = [C64::new(0.0, 0.0); MAX_ORDER];
    for i in 0..n {
        let a = amp.get(i).copied().flatten()?;
        let d = clk.get(i).copied().flatten()? - tr[i];
        let reused = stored
            .filter(|st| usable(st.e_tau[i]) && usable(st.inv_ref[i]))
            .map(|st| a * (st.e_tau[i] * st.inv_ref[i]));
        ae[i] = match reused {
            Some(x) => x,
            None => match (0..i).find(|&p| arg[p] == d.conj() && a_of[p] == a.conj()) {
                Some(p) => ae[p].conj(),
                None => a * exp_c(d),
            },
        };
        arg[i] = d;
        a_of[i] = a;
        e[i] = c[i] * ae[i];
        if !(e[i].re.is_finite() && e[i].im.is_finite()) {
            return None;
        }
    }
    Some(e)
}

/// |z|² of both factors of [`terms_from`]'s stored product, e^τ and e^{−τ(t_ref)}: within
/// e^{±320} each (1e±139), so that the product, within e^{±640}, neither overflows
/// nor leaves the normal range (e^{±708}).
const REUSE_RANGE: std::ops::Range<f64> = 1e-278..1e278;

/// The approximation's y, y', … at sample j: Re Σ c_i A_i e^{τ_i − τ_i(t_ref)} B_{m,i}.
pub(super) fn output_derivatives(
    sol: &Solution,
    s: &Samples,
    c: &[C64],
    j: usize,
    jr: usize,
) -> Option<[f64; MAX_ORDER]> {
    let n = sol.order;
    let e = terms(sol, c, j, jr)?;
    let mut y = [0.0; MAX_ORDER];
    for (i, ei) in e.iter().enumerate().take(n) {
        let b = basis(s, j, i, n)?;
        for (ym, bm) in y.iter_mut().zip(&b).take(n) {
            *ym += (ei * bm).re;
        }
    }
    y.iter().all(|v| v.is_finite()).then_some(y)
}

/// The c_i at sample j from the output's derivatives there.
pub(super) fn refit(sol: &Solution, s: &Samples, j: usize, y: &[f64]) -> Option<Vec<C64>> {
    let n = sol.order;
    let mut m = DMatrix::<C64>::zeros(n, n);
    for i in 0..n {
        let a = sol.amplitudes.get(j)?.get(i).copied().flatten()?;
        let b = basis(s, j, i, n)?;
        for r in 0..n {
            m[(r, i)] = a * b[r];
        }
    }
    fit_coefficients(m, &y[..n])
}

/// The exact state at sample j, where the exact integral reached it.
fn exact_state(sol: &Solution, j: usize) -> Option<[f64; 4]> {
    let x: [Option<f64>; 4] = std::array::from_fn(|i| sol.state[i].get(j).copied().flatten());
    x.iter()
        .all(Option::is_some)
        .then(|| x.map(Option::unwrap_or_default))
}

/// Fills `responses.bridged`, `bridge_windows` and `bridged_fraction`.
pub fn fill(
    sol: &mut Solution,
    s: &Samples,
    ev: &Events,
    init: &Initial,
    model: &LinearModel,
    dec: &Decoupler,
    e_tau: &ClockExponentials,
) {
    let len = sol.t.len();
    let n = sol.order;
    let t = sol.t.clone();
    sol.bridged_fraction = 0.0;
    if len < 2 || n == 0 {
        sol.responses.bridged = sol.responses.composite.clone();
        return;
    }
    let h = t[1] - t[0];
    let sing: Vec<f64> = ev.singular_points().map(|e| e.point.t).collect();
    let mut cs = centres(ev, &sol.complex_turning_points);
    cs.extend(beyond_the_ends(s, &t));
    let wins = windows(s, &t, &cs, &sing);
    sol.bridge_windows = wins.iter().map(|&(a, b)| (t[a], t[b])).collect();
    let span = t[len - 1] - t[0];
    sol.bridged_fraction = if span > 0.0 {
        wins.iter().fold(0.0, |acc, &(a, b)| acc + (t[b] - t[a])) / span
    } else {
        0.0
    };
    let near_singular = |tj: f64| {
        sing.iter()
            .any(|&ts| (tj - ts).abs() < singular_null_reach(h))
    };
    let idx = dec.subsystem();
    let out_idx = sol.output.map(|o| o.state_index()).unwrap_or(idx[0]);

    let mut out: Vec<Option<f64>> = vec![None; len];
    let first = wins.first().map(|w| w.0).unwrap_or(len);
    out[..first].copy_from_slice(&sol.responses.composite[..first]);
    // the composite's constants and the sample its clocks are referred to
    let mut seg: Option<(Vec<C64>, usize)> =
        (!sol.c_composite.is_empty()).then(|| (sol.c_composite.clone(), 0));
    for (w, &(ja, jb)) in wins.iter().enumerate() {
        // the state at the near edge
        let x0: Option<[f64; 4]> = if ja == 0 {
            Some(init.x0)
        } else {
            seg.as_ref().and_then(|(c, jr)| {
                let y = output_derivatives(sol, s, c, ja, *jr)?;
                let xs = solve_small(dec.observability(t[ja]), y, n)?;
                let mut x = [0.0; 4];
                for (k, &i) in idx.iter().enumerate() {
                    x[i] = xs[k];
                }
                Some(x)
            })
        };
        seg = None;
        // The state at the far edge. A window from time.start starts from the exact
        // initial state, so up to that edge it is the exact response: taken from there
        // (where that reached the edge) instead of integrated again.
        let exact_edge: Option<[f64; 4]> = (ja == 0).then(|| exact_state(sol, jb)).flatten();
        let xb = if let Some(xb) = exact_edge {
            out[..=jb].copy_from_slice(&sol.state[out_idx][..=jb]);
            Some(xb)
        } else if let Some(x0) = x0 {
            let mut xb = None;
            let res = ode::integrate(
                state_rhs(model),
                t[ja],
                x0,
                &t[ja..=jb],
                TOLERANCE,
                |k, x| {
                    out[ja + k] = Some(x[out_idx]).filter(|v| v.is_finite());
                    if ja + k == jb {
                        xb = Some(*x);
                    }
                },
            );
            if res.is_err() {
                for v in out[ja..=jb].iter_mut() {
                    *v = None;
                }
                xb = None;
            }
            xb
        } else {
            None
        };
        // re-fix the c_i at the far edge
        if let Some(xb) = xb {
            let o = dec.observability(t[jb]);
            let mut y = [0.0; MAX_ORDER];
            for m in 0..n {
                y[m] = (0..n).map(|k| o[m][k] * xb[idx[k]]).sum();
            }
            seg = refit(sol, s, jb, &y).map(|c| (c, jb));
        }
        // the composite up to the next window
        let next = wins.get(w + 1).map(|x| x.0).unwrap_or(len);
        let Some((c, jr)) = &seg else {
            continue; // `out` is None there already
        };
        let Some(tr) = reference_clocks(sol, *jr).filter(|_| c.len() == n) else {
            continue;
        };
        let inv_ref: [C64; MAX_ORDER] = std::array::from_fn(|i| exp_c(-tr[i]));
        for j in jb + 1..next {
            if near_singular(t[j]) {
                continue;
            }
            let stored = e_tau.0.get(j).map(|e_tau| Stored {
                e_tau,
                inv_ref: &inv_ref,
            });
            out[j] = terms_from(sol, c, j, &tr, stored).and_then(|e| {
                let y: f64 = e[..n].iter().map(|z| z.re).sum();
                y.is_finite().then_some(y)
            });
        }
    }
    // (before the first window `bridged` is the composite, whose nulls its own
    // warnings give)
    sol.warnings
        .extend(null_warning(&t[first..], &out[first..], near_singular));
    sol.responses.bridged = out;
}

/// The warning for `bridged` null from its first window on at samples other than
/// those next to a singular point (`expected`, where the composite's own nulls are):
/// a t_s 1e-9 s after time.start had left it null on 58 % of the window, and a
/// start on t_s from the state (the composite null throughout, warned) on 47 %
/// after its first window, and nothing said so.
fn null_warning(t: &[f64], out: &[Option<f64>], expected: impl Fn(f64) -> bool) -> Option<String> {
    let mut nulls = t
        .iter()
        .zip(out)
        .filter(|(tj, y)| y.is_none() && !expected(**tj))
        .map(|(tj, _)| *tj);
    let first = nulls.next()?;
    Some(format!(
        "the bridged approximation is null at {} samples from t = {first:.6} s: past a \
         bridge window it continues with the composite, which could not be re-fixed or \
         carried there (or the state equations' integration across the window stopped)",
        1 + nulls.count()
    ))
}

#[cfg(test)]
mod tests {
    use super::null_warning;

    /// Counted from the first null that is not next to a singular point, those
    /// excluded; no warning where every null is one of them.
    #[test]
    fn bridged_nulls_away_from_singular_points_are_warned_of() {
        let t: Vec<f64> = (0..10).map(f64::from).collect();
        let mut out: Vec<Option<f64>> = t.iter().map(|&x| Some(x)).collect();
        out[2] = None;
        let near = |x: f64| (x - 2.0).abs() < 0.5;
        assert_eq!(null_warning(&t, &out, near), None);
        for y in &mut out[6..] {
            *y = None;
        }
        let w = null_warning(&t, &out, near).expect("a warning");
        assert!(w.contains("null at 4 samples from t = 6.000000 s"), "{w}");
        let w = null_warning(&t, &out, |_| false).expect("a warning");
        assert!(w.contains("null at 5 samples from t = 2.000000 s"), "{w}");
    }
}

//! Singular points (det O = 0) and transition points (two branches coalesce), located
//! between grid samples and refined, and the windows around them where the clocks
//! and amplitudes need a quadrature that knows the local behaviour.

use super::decouple::{Decoupler, MAX_ORDER};
use super::roots::{self, Roots};
use super::samples::{Point, RealnessStep, Samples, point_at, realness_step};
use super::solution::{RootBranch, SingularPoint, TransitionPoint};
use num_complex::Complex64 as C64;

/// Half-width of an event's window in grid steps: outside it, the 4th-order grid
/// rules meet 1e-9 per step next to a √(t − t_c) or 1/(t − t_s) behaviour
/// (error ≈ 0.09 (h/d)^5 per step at distance d).
pub const WINDOW_STEPS: f64 = 24.0;

#[derive(Clone, Debug)]
pub struct Transition {
    pub point: TransitionPoint,
    /// All roots at t_c, branch-ordered (the pair equal to the double root).
    pub roots_at: Roots,
    /// Grid index range [lo, hi] of the window (samples).
    pub window: (usize, usize),
}

#[derive(Clone, Debug)]
pub struct SingularEvent {
    pub point: SingularPoint,
    pub window: (usize, usize),
    /// Residues of k_i, d ln A_i/dt and d ln F_k/dt at t_s, per branch.
    pub res_k: [f64; MAX_ORDER],
    /// Two branches pass through infinity as a conjugate pair, k ≈ (ρ ± iμ)/(t − t_s)
    /// (the equation's exponents at t_s are complex: a triple zero of det O where a
    /// derivative crosses zero, say): e^τ ~ |t − t_s|^{ρ ± iμ} turns infinitely often
    /// there, and the clocks and amplitudes are not carried past it.
    pub complex_exponents: bool,
    pub res_lna: [f64; MAX_ORDER],
    pub res_lnfk: [f64; MAX_ORDER],
    /// t_s lies in the window. One just outside it (within [`WINDOW_STEPS`] of an
    /// end: a window started 0.01 s after a singular point) is not reported, but
    /// the clocks take its pole part out as they do inside, where a grid rule
    /// could not integrate k ~ ρ/(t − t_s) so close to t_s.
    pub in_window: bool,
}

impl Events {
    /// The singular points in the window (the ones reported).
    pub fn singular_points(&self) -> impl Iterator<Item = &SingularEvent> {
        self.singulars.iter().filter(|e| e.in_window)
    }
}

#[derive(Clone, Debug, Default)]
pub struct Events {
    pub transitions: Vec<Transition>,
    pub singulars: Vec<SingularEvent>,
    /// What the user should know about the events found (for the solution's warnings).
    pub warnings: Vec<String>,
}

impl Events {
    /// The event whose window contains interval [t_j, t_{j+1}]; where windows
    /// overlap, the event nearest the interval. (Transitions had always come first:
    /// on a 0.6 s grid of the 3-DOF θ case the interval ending 0.03 s before the
    /// singular point t = 4.23 fell in the window of the transition at 3.15, its
    /// pole was not taken out, and the pole branch's clock came out 7e-2 off.)
    pub fn window_of(&self, j: usize, t: &[f64]) -> Option<EventRef> {
        let distance = |te: f64| {
            let (ta, tb) = (t[j], t[j + 1]);
            if ta <= te && te <= tb {
                0.0
            } else {
                (ta - te).abs().min((tb - te).abs())
            }
        };
        let transitions = self
            .transitions
            .iter()
            .enumerate()
            .filter(|(_, e)| holds(e.window, j));
        let singulars = self
            .singulars
            .iter()
            .enumerate()
            .filter(|(_, e)| holds(e.window, j));
        transitions
            .map(|(i, e)| (distance(e.point.t), EventRef::Transition(i)))
            .chain(singulars.map(|(i, e)| (distance(e.point.t), EventRef::Singular(i))))
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .map(|(_, e)| e)
    }
}

/// Whether an event's window — grid intervals first..end — holds interval j.
pub fn holds(window: (usize, usize), j: usize) -> bool {
    j >= window.0 && j < window.1
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EventRef {
    Transition(usize),
    Singular(usize),
}

/// A root of f in [a, b] (f(a), f(b) of opposite signs) by the Illinois variant of
/// regula falsi: superlinear on smooth f, and the bracket always holds the root.
fn illinois(
    mut a: f64,
    mut fa: f64,
    mut b: f64,
    mut fb: f64,
    mut f: impl FnMut(f64) -> f64,
) -> f64 {
    let mut side = 0;
    for _ in 0..100 {
        if (b - a).abs() <= 1e-14 * a.abs().max(b.abs()).max(1.0) {
            break;
        }
        let mut x = b - fb * (b - a) / (fb - fa);
        if !(x > a.min(b) && x < a.max(b)) {
            x = 0.5 * (a + b);
        }
        let fx = f(x);
        if fx == 0.0 {
            return x;
        }
        if fx.signum() == fb.signum() {
            b = x;
            fb = fx;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = x;
            fa = fx;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    0.5 * (a + b)
}

fn is_real(z: C64) -> bool {
    z.im == 0.0
}

/// How far (s) a located singular point may lie from a sample the decoupling refused
/// to be put on it: the location tolerance for singular points.
const SNAP_TO_SAMPLE: f64 = 1e-9;

pub fn find(dec: &Decoupler, s: &Samples, t: &[f64]) -> Events {
    let n = s.n;
    let len = t.len();
    let h = if len > 1 { t[1] - t[0] } else { 1.0 };
    let mut ev = Events::default();
    if n < 2 && dec.order() >= 1 {
        // first-order equations have one root: no coalescence, and det O = 1.
        return ev;
    }

    // --- singular points: sign changes of det O / Hadamard --------------------
    let det: Vec<f64> = (0..len)
        .map(|j| match &s.eq[j] {
            Some(e) => e.det_rel,
            None => dec.det_rel(t[j]),
        })
        .collect();
    // where O's rows overflow nothing is known of det O: no zero is looked for there
    if let Some(j) = det.iter().position(|d| d.is_nan()) {
        let more = det.iter().filter(|d| d.is_nan()).count();
        ev.warnings.push(format!(
            "the model overflows at t = {:.6} s ({more} samples in all): the derivatives \
             or their time derivatives are not finite in f64 there, so the decoupled \
             equation has no coefficients or roots at those samples",
            t[j]
        ));
    }
    let mut sing_times = Vec::new();
    for j in 0..len.saturating_sub(1) {
        if det[j] == 0.0 {
            sing_times.push(t[j]);
        } else if det[j + 1] != 0.0
            && det[j].is_finite()
            && det[j + 1].is_finite()
            && det[j].signum() != det[j + 1].signum()
        {
            let ts = illinois(t[j], det[j], t[j + 1], det[j + 1], |x| dec.det_rel(x));
            sing_times.push(ts);
        }
    }
    // the loop above sees a zero at every sample but the last
    if len > 1 && det[len - 1] == 0.0 {
        sing_times.push(t[len - 1]);
    }
    sing_times.extend(touching_zeros(dec, &det, t));

    // --- transition points: the number of real roots changes -------------------
    let mut trans = Vec::new();
    let mut j = 0;
    while j + 1 < len {
        let (Some(ra), Some(rb)) = (s.roots[j], s.roots[j + 1]) else {
            j += 1;
            continue;
        };
        let resolved = s.resolved.iter().find(|r| r.j == j);
        if resolved.is_none() && sing_times.iter().any(|&x| x >= t[j] && x <= t[j + 1]) {
            j += 1;
            continue;
        }
        if let Some(res) = resolved {
            // two transition points or more in the step: each on its part of the path
            let first = trans.len();
            let mut from = (t[j], ra);
            for &(x, r) in &res.path {
                if let RealnessStep::Single(a, b) = realness_step(&from.1, &r, n)
                    && let Some(tp) = refine_transition(dec, n, from, (x, r), (a, b))
                {
                    trans.push(tp);
                }
                from = (x, r);
            }
            if let [(p, _), .., (q, _)] = &trans[first..] {
                let (ta, tb) = (p.t, q.t);
                ev.warnings.push(format!(
                    "the transition points at t = {ta:.6} s and {tb:.6} s are {:.1e} s apart, \
                     inside one grid step (h = {h:.1e} s): both were found by following \
                     the roots on finer steps, and the clocks are integrated piece by \
                     piece between them, but the sampled roots, the locus and the \
                     responses do not show what happens between them; more samples \
                     (h below {:.1e} s) separate them",
                    tb - ta,
                    tb - ta
                ));
            }
        } else if let Some(pair) = roots::realness_change(&ra, &rb, n)
            && let Some(tp) = refine_transition(dec, n, (t[j], ra), (t[j + 1], rb), pair)
        {
            trans.push(tp);
        }
        j += 1;
    }

    // a transition point on the last sample (within a hundredth of a step): the pair
    // is double there, so no change of realness shows over the last step; without
    // the event the bridged response had no window there (4× max |exact| off)
    if len >= 2
        && !trans.iter().any(|(p, _)| p.t >= t[len - 2])
        && let (Some(before), Some(last)) = (s.roots[len - 2], s.roots[len - 1])
        && let Some((_, (a, b))) = s.double_root_at_end(super::approx::transition_null_reach(h))
    {
        let kc = C64::new(0.5 * (last[a] + last[b]).re, 0.0);
        let mut roots_at = last;
        roots_at[a] = kc;
        roots_at[b] = kc;
        trans.push((
            TransitionPoint {
                t: t[len - 1],
                root: kc,
                branches: (a, b),
                real_to_complex: is_real(before[a]) && is_real(before[b]),
            },
            roots_at,
        ));
    }

    // --- windows ------------------------------------------------------------------
    let mut all: Vec<f64> = sing_times
        .iter()
        .copied()
        .chain(trans.iter().map(|x: &(TransitionPoint, Roots)| x.0.t))
        .collect();
    all.sort_by(f64::total_cmp);
    // each side reaches WINDOW_STEPS steps, or 0.45 of the way to the next event on
    // that side (a side with no event near is not cut short by one on the other: a
    // window cut to 1.3 steps past a transition point 0.059 s after another had left
    // the grid's last interval, 1.4 steps past it, to the grid rules, 8e-7 off)
    let window = |te: f64| -> (usize, usize) {
        let (mut before, mut after) = (WINDOW_STEPS * h, WINDOW_STEPS * h);
        for &o in &all {
            if o < te {
                before = before.min(0.45 * (te - o));
            } else if o > te {
                after = after.min(0.45 * (o - te));
            }
        }
        let (before, after) = (before.max(h), after.max(h));
        let lo = ((te - before - t[0]) / h).floor().max(0.0) as usize;
        let hi = (((te + after - t[0]) / h).ceil() as usize).min(len - 1);
        (lo.min(len - 1), hi)
    };
    for (p, roots_at) in trans {
        let w = window(p.t);
        ev.transitions.push(Transition {
            point: p,
            roots_at,
            window: w,
        });
    }
    // just outside either end: a sign change of det between the end sample and a
    // point WINDOW_STEPS steps beyond it, checked to be a zero of det (not a pole of
    // a derivative, which the scenario's checks cover only inside the window)
    if len > 1 {
        for (edge, beyond) in [
            (0, t[0] - WINDOW_STEPS * h),
            (len - 1, t[len - 1] + WINDOW_STEPS * h),
        ] {
            let (d0, d1) = (det[edge], dec.det_rel(beyond));
            if d0 != 0.0 && d1.is_finite() && d1 != 0.0 && d0.signum() != d1.signum() {
                let ts = illinois(t[edge], d0, beyond, d1, |x| dec.det_rel(x));
                if dec.det_rel(ts).abs() < super::decouple::SINGULAR_REL_DET {
                    sing_times.push(ts);
                }
            }
        }
    }
    // A sample that the decoupling refused (|det O| below its singular threshold)
    // next to a located zero is the singular point to within that threshold's
    // reach (~1e-13 of det O's time scale): t_s is put on it, so that the clocks
    // treat it as a singular point on a grid sample. (t_s two rounding steps off a
    // refused sample had left every clock past it unset: the sample had no roots,
    // and the interval rules around t_s need either roots or t_s at the sample. A
    // zero found just beyond an end sample the decoupling refused is that end's:
    // located 1e-15 s past time.end, it had been left out of the window.)
    for ts in sing_times.iter_mut() {
        let nearest = ((*ts - t[0]) / h).round();
        if nearest >= 0.0 && (nearest as usize) < len {
            let j = nearest as usize;
            if s.eq[j].is_none() && (t[j] - *ts).abs() <= SNAP_TO_SAMPLE {
                *ts = t[j];
            }
        }
    }
    sing_times.sort_by(f64::total_cmp);
    sing_times.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    for ts in sing_times {
        let w = window(ts);
        match singular_event(dec, s, t, ts, w) {
            Some(e) => {
                if e.complex_exponents && e.in_window {
                    ev.warnings.push(format!(
                        "at the singular point t = {ts:.6} s two roots have a pole as a \
                         conjugate pair, k ≈ (ρ ± iμ)/(t − t_s) (the equation's exponents \
                         there are complex, as where det O has a double or triple zero): e^τ \
                         turns without bound as t → t_s, so the clocks, amplitudes and \
                         multiple-scales approximations are not carried past it (null from \
                         there)"
                    ));
                }
                // an apparent singularity has an integer residue: one that is not is
                // two zeros of det O closer than the grid resolves, taken for one
                let r = e.res_k[e.point.branch];
                if e.in_window && !e.complex_exponents && (r - r.round()).abs() > 1e-3 {
                    ev.warnings.push(format!(
                        "the residue of the pole at the singular point t = {ts:.6} s is \
                         {r:.4}, not an integer: two singular points closer than the grid \
                         resolves were probably taken for one (h = {h:.1e} s), and the \
                         clocks and approximations past it are not to be trusted; more \
                         samples separate them"
                    ));
                }
                ev.singulars.push(e);
            }
            None if t.first().is_some_and(|&a| a <= ts) && t.last().is_some_and(|&b| ts <= b) => {
                ev.warnings.push(format!(
                    "det O vanishes at t = {ts:.6} s (a singular point of the decoupled \
                     equation), but no roots could be solved next to it to measure its \
                     residues: it is not reported, and the clocks and approximations past \
                     it are not to be trusted"
                ));
            }
            None => {}
        }
    }
    ev
}

/// Zeros of det O of even order, which it touches without changing sign (a
/// derivative like M_u = 1e-6 (V − 75)² that touches zero makes det O ~ (t − t_s)²;
/// the sign-change scan saw it only where a sample fell on t_s, so the singular point
/// came and went with the grid). Every local minimum of |det O / Hadamard| on the
/// grid whose parabola through its three samples dips to a tenth of it or through
/// zero is refined by Illinois on the sign of d det O/dt ([`Decoupler::det_slope`],
/// exact) and kept where det O / Hadamard is below the singular threshold there.
/// (Values alone would locate a double zero only to ~√ε of the time scale.)
fn touching_zeros(dec: &Decoupler, det: &[f64], t: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    for j in 1..det.len().saturating_sub(1) {
        let (a, b, c) = (det[j - 1], det[j], det[j + 1]);
        if b == 0.0 || a.signum() != b.signum() || c.signum() != b.signum() {
            continue;
        }
        if !(b.abs() < a.abs() && b.abs() <= c.abs()) {
            continue;
        }
        let curvature = a - 2.0 * b + c;
        let vertex = b - (c - a) * (c - a) / (8.0 * curvature);
        if !(vertex.abs() < 0.1 * b.abs() || vertex.signum() != b.signum()) {
            continue;
        }
        let (s0, s1) = (dec.det_slope(t[j - 1]), dec.det_slope(t[j + 1]));
        if !(s0.signum() != s1.signum() && s0.is_finite() && s1.is_finite()) {
            continue;
        }
        let ts = illinois(t[j - 1], s0, t[j + 1], s1, |x| dec.det_slope(x));
        if dec.det_rel(ts).abs() < super::decouple::SINGULAR_REL_DET {
            out.push(ts);
        }
    }
    out
}

/// Bisection on the sign of (k_a − k_b)² (positive for a real pair, negative for a
/// conjugate pair) with the roots at each trial time; then the double root.
fn refine_transition(
    dec: &Decoupler,
    n: usize,
    (t0, ra): (f64, Roots),
    (t1, rb): (f64, Roots),
    pair: (usize, usize),
) -> Option<(TransitionPoint, Roots)> {
    let (a, b) = pair;
    let d2 = |r: &Roots| ((r[a] - r[b]) * (r[a] - r[b])).re;
    let mut last: Option<Point> = None;
    let pred_at = |x: f64| -> Roots {
        let w = (x - t0) / (t1 - t0);
        let mut p = ra;
        for i in 0..n {
            p[i] = ra[i] + (rb[i] - ra[i]) * w;
        }
        p
    };
    let (fa, fb) = (d2(&ra), d2(&rb));
    let tc = illinois(t0, fa, t1, fb, |x| match point_at(dec, x, &pred_at(x)) {
        Some(p) => {
            let v = d2(&p.roots);
            last = Some(p);
            v
        }
        None => fa,
    });
    let p = point_at(dec, tc, &pred_at(tc)).or(last)?;
    let mean = C64::new(0.5 * (p.roots[a] + p.roots[b]).re, 0.0);
    let coef = p.eq.a.map(|x| C64::new(x, 0.0));
    let kc = roots::polish_double_root(&coef, n, mean).map_or(mean, |k| C64::new(k.re, 0.0));
    let mut roots_at = p.roots;
    roots_at[a] = kc;
    roots_at[b] = kc;
    Some((
        TransitionPoint {
            t: tc,
            root: kc,
            branches: (a.min(b), a.max(b)),
            real_to_complex: is_real(ra[a]),
        },
        roots_at,
    ))
}

/// The pole branch and the residues of the integrands at t_s, from (t − t_s) q(t)
/// averaged at t_s ± δ (the O(δ) regular parts cancel).
fn singular_event(
    dec: &Decoupler,
    s: &Samples,
    t: &[f64],
    ts: f64,
    window: (usize, usize),
) -> Option<SingularEvent> {
    let n = s.n;
    let h = if t.len() > 1 { t[1] - t[0] } else { 1.0 };
    // nearest valid samples on each side for predictions; a singular point at an end
    // of the window (time.start from hover, say) has one side only
    let before = (0..t.len())
        .rev()
        .find(|&j| t[j] < ts && s.roots[j].is_some());
    let after = (0..t.len()).find(|&j| t[j] > ts && s.roots[j].is_some());
    let rb = before.and_then(|j| s.roots[j]);
    let ra = after.and_then(|j| s.roots[j]);
    // pole branch: the largest |k| next to t_s
    let size = |x: usize| rb.map_or(0.0, |r| r[x].norm()) + ra.map_or(0.0, |r| r[x].norm());
    let branch = (0..n).max_by(|&x, &y| size(x).total_cmp(&size(y)))?;
    let eval = |x: f64, base: &Roots, tb: f64| -> Option<Point> {
        // predict the pole branch by r/(t − t_s) scaling, the others unchanged
        let mut pred = *base;
        pred[branch] = base[branch] * ((tb - ts) / (x - ts));
        point_at(dec, x, &pred)
    };
    // δ from 1e-5 h up: where det O has a higher-order zero (det ~ (t − t_s)³ at V = 0
    // in hover) the decoupling refuses the nearest offsets; up to h/2 (a triple zero
    // with det O / Hadamard ~ 2e-6 (t − t_s)³ is refused out to 0.01 h on a 0.05 s
    // grid, and the point had been dropped)
    let mut sides = (None, None);
    for scale in [1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 0.5] {
        let delta = scale * h.max(1e-3);
        let pm = before
            .zip(rb)
            .and_then(|(j, r)| eval(ts - delta, &r, t[j]))
            .map(|p| (p, -delta));
        let pp = after
            .zip(ra)
            .and_then(|(j, r)| eval(ts + delta, &r, t[j]))
            .map(|p| (p, delta));
        let done = (pm.is_some() || before.is_none()) && (pp.is_some() || after.is_none());
        sides = (pm, pp);
        if done {
            break;
        }
    }
    let (pm, pp) = sides;
    if pm.is_none() && pp.is_none() && before.is_some() && after.is_some() {
        return None;
    }
    let mut res_k = [0.0; MAX_ORDER];
    let mut res_lna = [0.0; MAX_ORDER];
    let mut res_lnfk = [0.0; MAX_ORDER];
    let mut complex_exponents = false;
    for i in 0..n {
        let q = |p: &Point| {
            let pa = p.partials[i];
            let dk = -pa.ft / pa.fk;
            let g_a = 0.5 * pa.fkk * pa.ft / (pa.fk * pa.fk);
            let dlnfk = (pa.fkk * dk + pa.fkt) / pa.fk;
            (p.roots[i], g_a, dlnfk)
        };
        // (t − t_s) q at t_s ∓ δ, averaged where both sides exist (the O(δ) regular
        // parts cancel), else the one side (O(δ) off, which the snap removes)
        // (an end of the window where neither offset decouples: no residues, but
        // nothing is carried across it either)
        let mut sum = [0.0; 3];
        let mut im_k = 0.0f64;
        let mut count = 0.0f64;
        for (p, d) in [&pm, &pp].into_iter().flatten() {
            let (k, g, l) = q(p);
            for (acc, x) in sum.iter_mut().zip([k, g, l]) {
                *acc += d * x.re;
            }
            // per side: the pair may trade columns across t_s
            im_k = im_k.max((d * k.im).abs());
            count += 1.0;
        }
        let count = count.max(1.0);
        // a real pole branch has Im (t − t_s) k → 0 (O(δ) from the regular part)
        complex_exponents |= im_k > COMPLEX_RESIDUE;
        res_k[i] = snap(sum[0] / count);
        res_lna[i] = snap(sum[1] / count);
        res_lnfk[i] = snap(sum[2] / count);
    }
    Some(SingularEvent {
        in_window: t.first().is_some_and(|&a| a <= ts) && t.last().is_some_and(|&b| ts <= b),
        point: SingularPoint {
            t: ts,
            branch,
            residue: res_k[branch],
        },
        window,
        res_k,
        res_lna,
        res_lnfk,
        complex_exponents,
    })
}

/// |Im (t − t_s) k| at t_s − δ or t_s + δ above which a branch's residue is complex
/// ([`SingularEvent::complex_exponents`]): a regular branch leaves δ |Im k| there
/// (δ is 1e-5 h where the decoupling allows it, h/2 at most), a real pole branch
/// O(δ²); the triple zero of det O that showed it has Im ρ = ±0.87.
const COMPLEX_RESIDUE: f64 = 0.05;

/// Residues of apparent singularities are multiples of ½; snap numerical noise.
fn snap(x: f64) -> f64 {
    let r = (2.0 * x).round() / 2.0;
    if (x - r).abs() < 1e-3 { r } else { x }
}

/// Branch polylines for the locus: the samples, plus points at t_c ± σ² close to
/// each transition point so the drawn branches meet at the double root, and a break
/// where a branch passes through infinity.
pub fn locus_branches(dec: &Decoupler, s: &Samples, ev: &Events, t: &[f64]) -> Vec<RootBranch> {
    let n = s.n;
    let h = if t.len() > 1 { t[1] - t[0] } else { 1.0 };
    let mut extra: Vec<(f64, Roots)> = Vec::new();
    for tr in &ev.transitions {
        let tc = tr.point.t;
        extra.push((tc, tr.roots_at));
        // σ from h/2 down geometrically: the √ shape is resolved to ~1e-3 h
        for side in [-1.0, 1.0] {
            let j_side = if side < 0.0 {
                ((tc - t[0]) / h).floor() as usize
            } else {
                (((tc - t[0]) / h).ceil() as usize).min(t.len() - 1)
            };
            let Some(rs) = s.roots[j_side] else { continue };
            let sig_end = (t[j_side] - tc).abs().sqrt();
            for m in 1..12 {
                let sig = sig_end * (m as f64 / 12.0);
                let x = tc + side * sig * sig;
                let mut pred = rs;
                for i in 0..n {
                    pred[i] = tr.roots_at[i] + (rs[i] - tr.roots_at[i]) * (sig / sig_end);
                }
                if let Some(p) = point_at(dec, x, &pred) {
                    extra.push((x, p.roots));
                }
            }
        }
    }
    // the extra points and the breaks, sorted once, merged into the (sorted) samples
    extra.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        // the grid's samples with roots, in order (read straight from the samples: a
        // table of them per branch first had cost a copy of each)
        let grid = t
            .iter()
            .zip(&s.roots)
            .filter_map(|(&tj, r)| r.map(|r| (tj, r[i])));
        let mut side: Vec<(f64, Option<C64>)> =
            extra.iter().map(|(x, r)| (*x, Some(r[i]))).collect();
        for sp in ev.singular_points() {
            if sp.point.branch == i {
                side.push((sp.point.t, None));
            }
        }
        side.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut points = Vec::with_capacity(t.len() + side.len());
        let mut q = side.into_iter().peekable();
        for (tt, k) in grid {
            while let Some(&(x, e)) = q.peek()
                && x < tt
            {
                points.push(e.map(|e| (x, e)));
                q.next();
            }
            points.push(Some((tt, k)));
        }
        points.extend(q.map(|(x, e)| e.map(|e| (x, e))));
        out.push(RootBranch { points });
    }
    out
}

//! The scalar equation and its root branches at every grid sample.

use super::AnalysisError;
use super::decouple::{Decoupler, EquationPoint, MAX_ORDER};
use super::roots::{self, Partials, Roots};
use num_complex::Complex64 as C64;

/// The equation, the branch-ordered roots and the partials of F at each root.
#[derive(Clone, Debug)]
pub struct Samples {
    pub n: usize,
    pub eq: Vec<Option<EquationPoint<f64>>>,
    pub roots: Vec<Option<Roots>>,
    pub partials: Vec<Option<[Partials; MAX_ORDER]>>,
    /// The grid steps that hold more than one transition point, followed on finer
    /// steps ([`Resolved`]), in grid order.
    pub resolved: Vec<Resolved>,
}

/// A grid step [t_j, t_{j+1}] that holds two transition points or more, with the
/// roots followed through it on finer steps, so that each step of `path` holds at
/// most one. Seen either because the roots change between real and complex across
/// it other than by one pair ([`RealnessStep::Unclear`]: a complex pair lands on the
/// real axis and one of its roots leaves it at once with a third), or because a
/// pair's squared gap dips through zero between its ends ([`hidden_crossing`]: a
/// pair real, or complex, only inside the step). The grid's branch order from
/// t_{j+1} on is the followed one.
#[derive(Clone, Debug)]
pub struct Resolved {
    pub j: usize,
    /// (t, roots), branch-ordered, from t_j to t_{j+1} (the grid's own roots at both).
    pub path: Vec<(f64, Roots)>,
}

/// How the roots change between real and complex from one instant to the next.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RealnessStep {
    /// No root changes.
    Same,
    /// One transition point: branches a and b are real on one side and an exact
    /// conjugate pair on the other.
    Single(usize, usize),
    /// Anything else: more than one transition point in between.
    Unclear,
}

pub fn realness_step(ra: &Roots, rb: &Roots, n: usize) -> RealnessStep {
    let real = |z: C64| z.im == 0.0;
    if (0..n).all(|i| real(ra[i]) == real(rb[i])) {
        return RealnessStep::Same;
    }
    let Some((a, b)) = roots::realness_change(ra, rb, n) else {
        return RealnessStep::Unclear;
    };
    let (re_side, im_side) = if real(ra[a]) { (ra, rb) } else { (rb, ra) };
    if real(re_side[a]) && real(re_side[b]) && im_side[a] == im_side[b].conj() {
        RealnessStep::Single(a, b)
    } else {
        RealnessStep::Unclear
    }
}

/// Parts a step is cut into where it holds two transition points or more
/// ([`Resolved`]).
const RESOLVE_PARTS: usize = 8;
/// Levels of cutting: down to h/8⁴ (7e-6 s on a 0.03 s grid; the closest pair of
/// transition points met, on a 3-DOF w case with a resonant M_q, is 9e-4 s apart).
const RESOLVE_DEPTH: u32 = 4;

/// Whether a pair's squared gap f = (k_a − k_b)² may change sign twice inside a step
/// whose ends show no change (a pair that turns real and back, or complex and back,
/// within the step: two transition points the ends cannot see). f is real for a real
/// pair and for a conjugate pair, analytic while the pair stays apart from the other
/// roots (it is a symmetric function of the pair, ∝ t − t_c through a transition),
/// and f' = 2 (k_a − k_b)(k_a' − k_b') is exact from k' = −F_t/F_k: its cubic
/// Hermite interpolant on the step dips through zero where f does, unless the two
/// zeros are so close that the dip, ~f'' g²/8 for zeros g apart, is below the
/// cubic's error ~h⁴ f⁗/384 — or the step is long for how fast the roots move. So a
/// cubic whose dip comes within [`NEAR_ZERO`] of zero counts too (the step is then
/// followed, which costs ~8 root solves where it holds nothing): on a 0.25 s grid of
/// a resonant M_q case, f fell from 0.15 to a dip of 0.018 in the cubic while the
/// pair was complex for 0.1 s of the step, and both transition points were missed.
/// A cubic that heads away from zero at both ends (f and f' of one sign at t_j, of
/// opposite signs at t_{j+1}) cannot reach it with its two turning points: that test
/// settles most steps without the cubic's minimum.
fn hidden_crossing(ra: &Roots, da: &Roots, rb: &Roots, db: &Roots, h: f64, n: usize) -> bool {
    with_order!(n, N => hidden_crossing_n::<N>(ra, da, rb, db, h))
}

/// [`hidden_crossing`] for order N, in real arithmetic: for a real pair x_a, x_b,
/// f = (x_a − x_b)²; for a conjugate pair y ± … with Im k_a = y, f = −4y².
#[inline]
fn hidden_crossing_n<const N: usize>(
    ra: &Roots,
    da: &Roots,
    rb: &Roots,
    db: &Roots,
    h: f64,
) -> bool {
    for a in 0..N {
        for b in a + 1..N {
            // (f, f'·h) at both ends, for a pair of one kind at both
            let (f0, g0, f1, g1) = if ra[a].im == 0.0 && ra[b].im == 0.0 {
                if !(rb[a].im == 0.0 && rb[b].im == 0.0) {
                    continue;
                }
                let (x0, x1) = (ra[a].re - ra[b].re, rb[a].re - rb[b].re);
                (
                    x0 * x0,
                    2.0 * x0 * (da[a].re - da[b].re) * h,
                    x1 * x1,
                    2.0 * x1 * (db[a].re - db[b].re) * h,
                )
            } else if ra[a].im != 0.0 && ra[a] == ra[b].conj() {
                if !(rb[a].im != 0.0 && rb[a] == rb[b].conj()) {
                    continue;
                }
                let (y0, y1) = (ra[a].im, rb[a].im);
                (
                    -4.0 * y0 * y0,
                    -8.0 * y0 * da[a].im * h,
                    -4.0 * y1 * y1,
                    -8.0 * y1 * db[a].im * h,
                )
            } else {
                continue;
            };
            // heading away from zero at both ends (or not finite): no crossing; and
            // p ≥ min(f0, f1) − (4/27)(|g0| + |g1|) on [0, 1] (the Hermite basis)
            if !(f0 * g0 < 0.0 || f1 * g1 > 0.0)
                || (1.0 - NEAR_ZERO) * f0.abs().min(f1.abs()) > (4.0 / 27.0) * (g0.abs() + g1.abs())
            {
                continue;
            }
            // either end's tangent reaching zero inside the step: on a 1 s grid f fell
            // from 0.08 at slope −0.59 a step (zero by the tangent 0.14 of the way in)
            // and the cubic, bent up by the far end, stayed at 0.05 while the pair was
            // complex for 0.38 s
            let tangent =
                (f0 * g0 < 0.0 && f0.abs() < g0.abs()) || (f1 * g1 > 0.0 && f1.abs() < g1.abs());
            if tangent || cubic_crosses(f0, g0, f1, g1) {
                return true;
            }
        }
    }
    false
}

/// The fraction of the smaller end value |f| within which the dip of the cubic of
/// [`hidden_crossing`] counts as a possible crossing.
const NEAR_ZERO: f64 = 0.25;

/// Whether the cubic Hermite interpolant p on [0, 1] with p(0) = f0, p'(0) = g0,
/// p(1) = f1, p'(1) = g1 (f0, f1 of one sign) comes inside within [`NEAR_ZERO`] ×
/// min(|f0|, |f1|) of zero, or takes the other sign.
fn cubic_crosses(f0: f64, g0: f64, f1: f64, g1: f64) -> bool {
    if !(f0 * f1 > 0.0 && g0.is_finite() && g1.is_finite()) {
        return false;
    }
    // p(s) = f0 + g0 s + c2 s² + c3 s³
    let c2 = -3.0 * f0 - 2.0 * g0 + 3.0 * f1 - g1;
    let c3 = 2.0 * f0 + g0 - 2.0 * f1 + g1;
    let p = |s: f64| f0 + s * (g0 + s * (c2 + s * c3));
    // its turning points: p'(s) = g0 + 2 c2 s + 3 c3 s² = 0
    let (qa, qb, qc) = (3.0 * c3, 2.0 * c2, g0);
    let mut turns = [f64::NAN; 2];
    if qa == 0.0 {
        turns[0] = -qc / qb;
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let r = disc.sqrt();
            turns = [(-qb - r) / (2.0 * qa), (-qb + r) / (2.0 * qa)];
        }
    }
    let margin = NEAR_ZERO * f0.abs().min(f1.abs());
    turns
        .iter()
        .any(|&s| s > 0.0 && s < 1.0 && p(s) * f0.signum() < margin)
}

/// The roots followed from (t0, r0) to t1 in [`RESOLVE_PARTS`] steps, each step
/// whose realness change is unclear, or whose ends may hide two transitions
/// ([`hidden_crossing`]), cut again, down to [`RESOLVE_DEPTH`] levels: the path after
/// t0 with the rates dk/dt at each instant, ending at t1, or `None` where a root
/// solve fails or a step stays unclear at the last level.
fn follow_fine(
    dec: &Decoupler,
    n: usize,
    start: (f64, Roots, Roots),
    t1: f64,
    depth: u32,
) -> Option<Vec<(f64, Roots, Roots)>> {
    let t0 = start.0;
    let part = (t1 - t0) / RESOLVE_PARTS as f64;
    let mut path = Vec::new();
    let mut from = start;
    let mut from_det = dec.det_rel(t0);
    for k in 1..=RESOLVE_PARTS {
        let xk = if k == RESOLVE_PARTS {
            t1
        } else {
            t0 + part * k as f64
        };
        let p = point_at(dec, xk, &from.1)?;
        let mut k = p.roots;
        let perm = keep_real_order(&from.1, &mut k, n, pole_possible(from_det, p.eq.det_rel));
        from_det = p.eq.det_rel;
        let to = (xk, k, permute(&rates(&p.partials, n), &perm, n));
        let unclear = realness_step(&from.1, &to.1, n) == RealnessStep::Unclear;
        if unclear || (depth > 0 && hidden_crossing(&from.1, &from.2, &to.1, &to.2, part, n)) {
            if depth == 0 {
                return None;
            }
            path.extend(follow_fine(dec, n, from, xk, depth - 1)?);
        } else {
            path.push(to);
        }
        from = *path.last()?;
    }
    Some(path)
}

/// The orientation rule of [`Samples::orient_transitions`] at one transition
/// between `ra` and `rb`: whether branches a and b must trade columns after it.
fn breaks_orientation(ra: &Roots, rb: &Roots, (a, b): (usize, usize)) -> bool {
    let (re_side, im_side) = if ra[a].im == 0.0 { (ra, rb) } else { (rb, ra) };
    let larger = if re_side[a].re >= re_side[b].re { a } else { b };
    let upper = if im_side[a].im > 0.0 { a } else { b };
    larger != upper
}

/// Everything at one instant off the grid.
#[derive(Clone, Copy, Debug)]
pub struct Point {
    pub eq: EquationPoint<f64>,
    pub roots: Roots,
    pub partials: [Partials; MAX_ORDER],
}

impl Point {
    /// dk_i/dt = −F_t/F_k.
    pub fn dk(&self, i: usize) -> C64 {
        -self.partials[i].ft / self.partials[i].fk
    }
}

/// dk_i/dt = −F_t/F_k of the first `n` roots.
pub fn rates(p: &[Partials; MAX_ORDER], n: usize) -> Roots {
    let mut dk = [C64::new(0.0, 0.0); MAX_ORDER];
    for i in 0..n {
        dk[i] = -p[i].ft / p[i].fk;
    }
    dk
}

pub fn partials_all(eq: &EquationPoint<f64>, r: &Roots) -> [Partials; MAX_ORDER] {
    let mut p = [ZERO_PARTIALS; MAX_ORDER];
    partials_into(eq, r, &mut p);
    p
}

const ZERO_PARTIALS: Partials = Partials {
    fk: C64::new(0.0, 0.0),
    fkk: C64::new(0.0, 0.0),
    ft: C64::new(0.0, 0.0),
    fkt: C64::new(0.0, 0.0),
};

/// [`partials_all`] into `p` (zero on entry past the first n), where a returned
/// table would be copied: the copy of one built on the stack stalled on the loads
/// of the pieces just stored (perf).
fn partials_into(eq: &EquationPoint<f64>, r: &Roots, p: &mut [Partials; MAX_ORDER]) {
    for i in 0..eq.n {
        // real coefficients: the partials at a conjugate root are the conjugates
        p[i] = match roots::earlier_conjugate(r, i) {
            Some(j) => Partials {
                fk: p[j].fk.conj(),
                fkk: p[j].fkk.conj(),
                ft: p[j].ft.conj(),
                fkt: p[j].fkt.conj(),
            },
            None => roots::partials(&eq.a, &eq.da, eq.n, r[i]),
        };
    }
}

/// The equation and roots at t, matched to the branch predictions `pred`.
pub fn point_at(dec: &Decoupler, t: f64, pred: &Roots) -> Option<Point> {
    let eq = dec.at(t).ok()?;
    let r = roots::solve_matched(&eq.a, eq.n, pred)?;
    Some(Point {
        partials: partials_all(&eq, &r),
        eq,
        roots: r,
    })
}

/// The order of the Adams–Bashforth slope that predicts the next sample's roots
/// (prediction error O(h^{q+1}) for order q). On the 3-DOF u grid Newton then needs
/// 1.46 evaluations a root from order 2, 1.18 from 3 and 1.10 from 4: most roots are
/// done after the first step. (The recompute gains only ~1 %: the polish is bound by
/// its bookkeeping more than by its evaluations.)
const AB_ORDER: usize = 4;

/// The Adams–Bashforth slope Σ β_m dk_{−m} over the `depth` newest rates of
/// `history` (order `depth`; the tangent for 1), so that k + h·slope predicts the
/// next sample. Sign-symmetric arithmetic: conjugate rates give conjugate slopes,
/// which keeps the predictions of a conjugate pair exact conjugates.
fn adams_bashforth(history: &[Roots; AB_ORDER], depth: usize, n: usize) -> Roots {
    const BETA: [&[f64]; 4] = [
        &[1.0],
        &[1.5, -0.5],
        &[23.0 / 12.0, -16.0 / 12.0, 5.0 / 12.0],
        &[55.0 / 24.0, -59.0 / 24.0, 37.0 / 24.0, -9.0 / 24.0],
    ];
    let beta = BETA[depth.clamp(1, AB_ORDER) - 1];
    let mut slope = [C64::new(0.0, 0.0); MAX_ORDER];
    for i in 0..n {
        for (m, &b) in beta.iter().enumerate() {
            slope[i] += history[m][i] * b;
        }
    }
    slope
}

/// Above this h·|k| on a tenth of the samples or more the grid does not resolve the
/// dynamics: a step then spans an e-fold or a radian of a mode, the grid rules are
/// far from their error, and roots that change fast between samples (a pole, two
/// roots passing) can be joined wrongly (a 5-sample 200 s window gave the pole of a
/// singular point to the wrong branch).
pub const COARSE_HK: f64 = 1.0;

impl Samples {
    /// A warning where the grid step is long against the roots (see [`COARSE_HK`]),
    /// with the number of samples that would bring h·|k| to a quarter.
    pub fn coarse_grid_warning(&self, t: &[f64]) -> Option<String> {
        let len = t.len();
        if len < 2 {
            return None;
        }
        let h = t[1] - t[0];
        let hk = |r: &Roots| r[..self.n].iter().map(|k| h * k.norm()).fold(0.0, f64::max);
        // the tenth of the samples with the fastest roots (not only the peak: the pole
        // of a singular point makes |k| unbounded at the samples next to it); counted
        // first, sorted only for the message
        // (squared moduli: no square roots on the common path)
        let (mut fast, mut all) = (0usize, 0usize);
        let bound = (COARSE_HK / h) * (COARSE_HK / h);
        for r in self.roots.iter().flatten() {
            let x = r[..self.n].iter().map(|k| k.norm_sqr()).fold(0.0, f64::max);
            if x.is_finite() {
                all += 1;
                fast += usize::from(x > bound);
            }
        }
        if all == 0 || fast * 10 < all {
            return None;
        }
        let mut v: Vec<f64> = self
            .roots
            .iter()
            .flatten()
            .map(hk)
            .filter(|x| x.is_finite())
            .collect();
        v.sort_by(f64::total_cmp);
        let p90 = v[(v.len() * 9) / 10];
        (p90 > COARSE_HK).then(|| {
            let span = t[len - 1] - t[0];
            let want = (span * p90 / h / 0.25).ceil() as u64 + 1;
            let max = crate::scenario::TimeGrid::MAX_SAMPLES as u64;
            // (beyond the scenario's limit the window must shrink instead)
            let remedy = if want <= max {
                format!("use at least {want} samples")
            } else {
                let most = span * (max - 1) as f64 / (want - 1) as f64;
                let most = if most >= 1e-2 {
                    format!("{most:.3}")
                } else {
                    format!("{most:.2e}")
                };
                format!(
                    "that would take {want} samples, above the limit of {max}: shorten the \
                     window to {most} s or less at {max} samples"
                )
            };
            format!(
                "the samples are far apart for these dynamics: h = {h:.3} s while the roots \
                 reach |k| = {:.3} 1/s on a tenth of them (h·|k| = {p90:.2}); the sampled \
                 responses and locus do not show what happens between samples, and where \
                 the roots change fast between them (at transition and singular points) \
                 the branches may be joined wrongly; {remedy}",
                p90 / h
            )
        })
    }

    /// The pair on a double root at the last sample (within `reach` s of it, by
    /// [`Self::double_root`]) that was not on one a step before: a transition point
    /// at time.end, which no change of realness shows. A root double all along (the
    /// triple root 0 of k³, every derivative zero) has none, and had been reported
    /// one there.
    pub fn double_root_at_end(&self, reach: f64) -> Option<(f64, (usize, usize))> {
        let len = self.roots.len();
        if len < 2 {
            return None;
        }
        let found = self.double_root(len - 1).filter(|&(d, _)| d < reach)?;
        (!self.double_root(len - 2).is_some_and(|(d, _)| d < reach)).then_some(found)
    }

    /// The distance (s) from t_j to the nearest double root of a pair, linearly
    /// extrapolated from D = (k_a − k_b)² and its exact rate (k' = −F_t/F_k; 0 where
    /// that rate is not finite: F_k = 0, on the double root itself), with the pair.
    /// `None` without roots, or for a single root.
    pub fn double_root(&self, j: usize) -> Option<(f64, (usize, usize))> {
        let (Some(r), Some(p)) = (self.roots.get(j)?.as_ref(), self.partials.get(j)?.as_ref())
        else {
            return None;
        };
        let n = self.n;
        let mut best: Option<(f64, (usize, usize))> = None;
        for a in 0..n {
            for b in a + 1..n {
                let g = r[a] - r[b];
                let dg = -p[a].ft / p[a].fk + p[b].ft / p[b].fk;
                let (d, dd) = ((g * g).norm(), (2.0 * g * dg).norm());
                let dist = if !dd.is_finite() {
                    0.0
                } else if dd > 0.0 {
                    d / dd
                } else {
                    f64::INFINITY
                };
                if best.is_none_or(|(x, _)| dist < x) {
                    best = Some((dist, (a, b)));
                }
            }
        }
        best
    }

    pub fn compute(dec: &Decoupler, t: &[f64]) -> Result<Self, AnalysisError> {
        let n = dec.order();
        let len = t.len();
        // (the partials written in place, and the equations read in place and stored
        // once at the end: a value built on the stack and pushed, or moved through the
        // loop, was copied in overlapping pieces that stalled the loads reading it
        // back; one entry pushed per sample, so entry j is sample j's)
        let mut rts: Vec<Option<Roots>> = Vec::with_capacity(len);
        let mut parts: Vec<Option<[Partials; MAX_ORDER]>> = Vec::with_capacity(len);
        let mut prev: Option<Roots> = None;
        let mut prev_det = 0.0f64;
        // dk at the last valid samples, newest first, on equal steps ending at prev_t:
        // the Adams–Bashforth predictor takes as many as it has (up to its order)
        let mut history: [Roots; AB_ORDER] = [[C64::new(0.0, 0.0); MAX_ORDER]; AB_ORDER];
        let mut depth = 0usize;
        let mut prev_t = t.first().copied().unwrap_or(0.0);
        let mut prev_h = f64::NAN;
        // the equations first, a lane batch at a time; the roots then follow in order
        let equations = dec.at_all(t);
        // steps whose ends may hide two transition points ([`hidden_crossing`])
        let mut hidden: Vec<usize> = Vec::new();
        for (j, (&tj, eq)) in t.iter().zip(&equations).enumerate() {
            let Ok(e) = eq else {
                rts.push(None);
                parts.push(None);
                // the next step is unequal: the history restarts there
                prev_h = f64::NAN;
                continue;
            };
            let h = tj - prev_t;
            let pred = match &prev {
                Some(r) => {
                    // on equal steps only: not across a sample with no equation
                    if !((h - prev_h).abs() <= 1e-9 * h.abs()) {
                        depth = depth.min(1);
                    }
                    predict(r, &adams_bashforth(&history, depth, n), n, h)
                }
                None => roots::initial_guess(&e.a.map(|x| C64::new(x, 0.0)), n),
            };
            let mut r =
                roots::solve_matched(&e.a, n, &pred).ok_or_else(|| AnalysisError::RootsFailed {
                    t: tj,
                    coefficients: e.a[..n].to_vec(),
                })?;
            if let Some(rp) = &prev {
                // a root can pass through ∞ only where det O vanishes in the step
                keep_real_order(rp, &mut r, n, pole_possible(prev_det, e.det_rel));
            }
            prev_det = e.det_rel;
            parts.push(None);
            let p = parts[j].insert([ZERO_PARTIALS; MAX_ORDER]);
            partials_into(e, &r, p);
            history.rotate_right(1);
            history[0] = rates(p, n);
            // the step from the previous sample, if it has roots: two transitions in it
            // that its ends do not show? (the rates are at hand here)
            if let Some(rp) = &prev
                && j > 0
                && rts[j - 1].is_some()
                && hidden_crossing(rp, &history[1], &r, &history[0], h, n)
            {
                hidden.push(j - 1);
            }
            depth = (depth + 1).min(AB_ORDER);
            prev_h = if prev.is_some() { h } else { f64::NAN };
            prev = Some(r);
            prev_t = tj;
            rts.push(Some(r));
        }
        let mut samples = Self {
            n,
            eq: equations.into_iter().map(Result::ok).collect(),
            roots: rts,
            partials: parts,
            resolved: Vec::new(),
        };
        samples.orient_transitions(dec, t, &hidden);
        Ok(samples)
    }

    /// Which branch continues which root through a transition point is left to root
    /// matching at a double root, where the prediction is poorest: it came out
    /// differently on different grids, and after a complex pair turns back into two
    /// real roots the choice matters (the pair's clocks then have different real
    /// parts if they entered from two real roots, and the composite moved by half its
    /// size between grids of 801 and 3201 samples). The choice is fixed here: the
    /// root with Im k > 0 on the complex side is the larger real root on the real
    /// side, in either direction. With (k_a − k_b)² ≈ D'·(t − t_c) that is the
    /// continuation along t + i0 where a pair returns to the real axis and along
    /// t − i0 where it leaves it, so that a root that enters a complex excursion as
    /// the larger real root leaves it as the larger one (t + i0 at both ends would
    /// swap them). The reference export of the paper's 3-DOF θ case, whose pair
    /// turns complex at 1.13 s and real at 3.15 s, makes the same choice: its clocks
    /// past 3.15 s differ by 0.1 under the other (export.md's "the reported real part
    /// does not depend on it" holds for one transition, not for such an excursion).
    /// A branch that breaks the rule trades columns with its partner from the sample
    /// after the transition to the end of the grid, so every branch stays
    /// continuous.
    ///
    /// A step that may hold two transition points — its realness change unclear, or
    /// `hidden` (from [`hidden_crossing`]) — is followed on finer steps
    /// ([`Self::resolve_step`]).
    fn orient_transitions(&mut self, dec: &Decoupler, t: &[f64], hidden: &[usize]) {
        let n = self.n;
        let len = self.roots.len();
        for j in 0..len.saturating_sub(1) {
            if let (Some(ea), Some(eb), Some(ra), Some(rb)) = (
                &self.eq[j],
                &self.eq[j + 1],
                &self.roots[j],
                &self.roots[j + 1],
            ) && ea.det_rel * eb.det_rel < 0.0
                && (!plain_pole_step(ra, rb, n) || realness_step(ra, rb, n) != RealnessStep::Same)
                && self.resolve_pole_step(dec, t, j)
            {
                // (the transition points on its path, if any, are oriented there)
                continue;
            }
            let (Some(ra), Some(rb)) = (self.roots[j], self.roots[j + 1]) else {
                continue;
            };
            match realness_step(&ra, &rb, n) {
                RealnessStep::Same => {
                    // (the test is symmetric in the branches: the swaps before this
                    // step, made at both of its ends, leave its answer as it was)
                    if hidden.binary_search(&j).is_ok() {
                        _ = self.resolve_step(dec, t, j);
                    }
                }
                RealnessStep::Single(a, b) => {
                    // followed on finer steps: which real root is which after a pair
                    // lands on the real axis next to a third is not plain from the
                    // step's ends (the pair can have passed the third while complex)
                    if !self.resolve_step(dec, t, j) && breaks_orientation(&ra, &rb, (a, b)) {
                        self.swap_from(j + 1, a, b);
                    }
                }
                RealnessStep::Unclear => _ = self.resolve_step(dec, t, j),
            }
        }
    }

    /// Follows grid step j on finer steps ([`follow_fine`]): the orientation rule at
    /// each transition point on the path, the grid's branches from t_{j+1} on in the
    /// followed order, and the path kept ([`Resolved`]) where it holds a transition.
    /// `false`, with nothing changed, where the follow fails.
    fn resolve_step(&mut self, dec: &Decoupler, t: &[f64], j: usize) -> bool {
        let n = self.n;
        let (Some(ra), Some(rb), Some(pa)) = (self.roots[j], self.roots[j + 1], &self.partials[j])
        else {
            return false;
        };
        let da = rates(pa, n);
        let Some(fine) = follow_fine(dec, n, (t[j], ra, da), t[j + 1], RESOLVE_DEPTH) else {
            return false;
        };
        let mut path: Vec<(f64, Roots)> = fine.into_iter().map(|(x, r, _)| (x, r)).collect();
        // the rule at each transition on the path
        let mut prev = ra;
        let mut transitions = 0;
        for m in 0..path.len() {
            if let RealnessStep::Single(a, b) = realness_step(&prev, &path[m].1, n) {
                transitions += 1;
                if breaks_orientation(&prev, &path[m].1, (a, b)) {
                    for step in &mut path[m..] {
                        step.1.swap(a, b);
                    }
                }
            }
            prev = path[m].1;
        }
        // the grid's roots at t_{j+1} in the followed order: also where the path holds
        // no transition, as where the grid's matching had swapped a real root with
        // one of a complex pair passing it (a complex turning point 0.003 s off the
        // axis, η = 9e-6, on a 0.059 s grid): the swap had read as a transition
        let Some(end) = path.last_mut() else {
            return false;
        };
        let order = roots::matching(&end.1, &rb, n);
        self.permute_from(j + 1, &order);
        end.1 = self.roots[j + 1].unwrap_or(end.1);
        if transitions > 0 {
            self.resolved.push(Resolved { j, path });
        }
        true
    }

    /// Grid step j holds a singular point (det O changes sign), where one branch
    /// passes through ∞ and the order rule of [`keep_real_order`] cannot tell it from
    /// a root passing near it: the roots are followed on finer steps (with that rule)
    /// from each end to t_s ∓ δ, where the pole branch is the largest on each side
    /// and the others have barely moved, and the grid's branches from t_{j+1} on are
    /// put in the order that joins them there. Left to the chordal matching, a pole
    /// branch that wrapped through ∞ and came down past a small real root within the
    /// step (3-DOF u, X_w = 2, M_wdot = −2, on 0.025–0.05 s grids) was joined to it
    /// the wrong way.
    ///
    /// A transition point on either side of t_s in the same step is oriented on the
    /// followed path, as [`Self::resolve_step`] does, and the path is kept
    /// ([`Resolved`]) for the events to locate it. Read off the step's ends, the rule
    /// had compared the pair's real roots after the pole branch had wrapped through
    /// ∞ (a 2 s grid of the 3-DOF θ case, t_c = 3.15 and t_s = 4.23 in one step: two
    /// branches swapped from there on, and the transition point was not reported).
    /// `false`, with nothing changed, where a follow fails or the path is unclear.
    fn resolve_pole_step(&mut self, dec: &Decoupler, t: &[f64], j: usize) -> bool {
        let n = self.n;
        let (Some(ra), Some(rb), Some(pa), Some(pb), Some(ea)) = (
            self.roots[j],
            self.roots[j + 1],
            self.partials[j],
            self.partials[j + 1],
            self.eq[j],
        ) else {
            return false;
        };
        // t_s by bisection on the sign of det O / Hadamard
        let sign = ea.det_rel.signum();
        let (mut a, mut b) = (t[j], t[j + 1]);
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            if dec.det_rel(m).signum() == sign {
                a = m;
            } else {
                b = m;
            }
        }
        let ts = 0.5 * (a + b);
        let h = t[j + 1] - t[j];
        for scale in [1e-4, 1e-3, 1e-2] {
            let d = scale * h;
            if ts - d <= t[j] || ts + d >= t[j + 1] {
                return false;
            }
            let path = |from: (f64, Roots, Roots), to: f64| {
                follow_fine(dec, n, from, to, RESOLVE_DEPTH)
                    .map(|p| p.into_iter().map(|(x, r, _)| (x, r)).collect::<Vec<_>>())
            };
            let (Some(left), Some(mut right)) = (
                path((t[j], ra, rates(&pa, n)), ts - d),
                path((t[j + 1], rb, rates(&pb, n)), ts + d),
            ) else {
                continue;
            };
            // the right side forward, from t_s + δ to t_{j+1}, in t_{j+1}'s labels
            right.reverse();
            right.push((t[j + 1], rb));
            let Some(&(_, kr)) = right.first() else {
                return false;
            };
            // the left side from t_j, each transition on it oriented
            let mut transitions = 0;
            let Some((mut path, kl, _)) =
                orient_along(ra, &left, [0, 1, 2, 3], n, &mut transitions)
            else {
                return false;
            };
            let (Some(p), Some(q)) = (largest(&kl, n), largest(&kr, n)) else {
                return false;
            };
            // the pole branches paired by fiat, the others by distance
            let (mut kl_fiat, mut kr_fiat) = (kl, kr);
            kl_fiat[p] = C64::new(0.0, 1e300);
            kr_fiat[q] = kl_fiat[p];
            let order = roots::matching(&kl_fiat, &kr_fiat, n);
            // the right side in the joined order, its transitions oriented too; the
            // first point across t_s must show the same realness (only the pole branch
            // has moved far), which is no transition
            let across = permute(&kr, &order, n);
            if realness_step(&kl, &across, n) != RealnessStep::Same {
                return false;
            }
            let Some((rest, _, total)) = orient_along(kl, &right, order, n, &mut transitions)
            else {
                return false;
            };
            if total[..n].iter().enumerate().any(|(i, &o)| i != o) {
                self.permute_from(j + 1, &total);
            }
            path.extend(rest);
            if transitions > 0 {
                self.resolved.push(Resolved { j, path });
            }
            return true;
        }
        false
    }

    /// Column i takes column `order[i]`'s values at samples `from..` (nothing to do,
    /// and no pass over the rest of the grid, for the identity).
    fn permute_from(&mut self, from: usize, order: &[usize; MAX_ORDER]) {
        let n = self.n;
        if order[..n].iter().enumerate().all(|(i, &o)| i == o) {
            return;
        }
        for j in from..self.roots.len() {
            if let Some(r) = self.roots[j].as_mut() {
                let old = *r;
                for i in 0..n {
                    r[i] = old[order[i]];
                }
            }
            if let Some(p) = self.partials[j].as_mut() {
                let old = *p;
                for i in 0..n {
                    p[i] = old[order[i]];
                }
            }
        }
    }

    /// Branches a and b trade columns at samples `from..`.
    pub(crate) fn swap_from(&mut self, from: usize, a: usize, b: usize) {
        let mut order = [0, 1, 2, 3];
        order.swap(a, b);
        self.permute_from(from, &order);
    }

    pub fn point(&self, j: usize) -> Option<Point> {
        Some(Point {
            eq: self.eq[j]?,
            roots: self.roots[j]?,
            partials: self.partials[j]?,
        })
    }
}

/// |det O / Hadamard| at a step's end below which a root may pass through ∞ in the
/// step even without a sign change of det O (a zero it only touches: ~1e-8 at the
/// samples next to one on a 0.05 s grid).
const POLE_DET_REL: f64 = 1e-6;

/// Two roots real at both ends of a step cannot pass each other without coalescing
/// (they would turn complex between), nor without passing through ∞ where det O
/// vanishes: their order is kept, the values at the step's end re-assigned among
/// them in the order they had at its start. Where a pole is possible in the step, a
/// root that may have wrapped through ∞ (its angle 2 atan k on the real projective
/// line moves more than π the short way round) is left out; roots complex at either
/// end always are. Left to the chordal matching, a pole branch that came down from
/// +∞ to 8 and passed a small real root 0.02 away within a step (3-DOF u, X_w = 2,
/// M_wdot = −2) was joined to it through ∞ on most grids, and the clocks differed by
/// 5e3 between grids.
fn keep_real_order(
    prev: &Roots,
    r: &mut Roots,
    n: usize,
    pole_possible: bool,
) -> [usize; MAX_ORDER] {
    use std::f64::consts::FRAC_PI_2;
    let mut perm = [0, 1, 2, 3];
    let mut idx = [0usize; MAX_ORDER];
    let mut m = 0;
    for i in 0..n {
        let (x0, x1) = (prev[i], r[i]);
        if x0.im != 0.0 || x1.im != 0.0 {
            continue;
        }
        if pole_possible && (x1.re.atan() - x0.re.atan()).abs() > FRAC_PI_2 {
            continue; // through ∞
        }
        idx[m] = i;
        m += 1;
    }
    if m < 2 {
        return perm;
    }
    let kept = (0..m).all(|x| {
        (x + 1..m).all(|y| {
            let (a, b) = (idx[x], idx[y]);
            (prev[a].re < prev[b].re) == (r[a].re < r[b].re)
        })
    });
    if kept {
        return perm;
    }
    // the same branches, ordered by their values at the start and at the end
    let mut by_start = idx;
    by_start[..m].sort_by(|&a, &b| prev[a].re.total_cmp(&prev[b].re));
    let mut by_end = idx;
    by_end[..m].sort_by(|&a, &b| r[a].re.total_cmp(&r[b].re));
    let old = *r;
    for k in 0..m {
        perm[by_start[k]] = by_end[k];
        r[by_start[k]] = old[by_end[k]];
    }
    perm
}

/// Whether a step that holds a pole shows it plainly: the largest root at both
/// ends is on one branch, real, and changes sign (it went through ∞). Anything else
/// (the pole branch came down past another root within the step) is followed
/// ([`Samples::resolve_pole_step`], ~0.05 ms, which the plain steps of the shipped
/// cases do not pay).
fn plain_pole_step(ra: &Roots, rb: &Roots, n: usize) -> bool {
    match (largest(ra, n), largest(rb, n)) {
        (Some(p), Some(q)) => {
            p == q && ra[p].im == 0.0 && rb[p].im == 0.0 && ra[p].re * rb[p].re < 0.0
        }
        _ => false,
    }
}

/// The points of `path` (after `start`, in the labels of their follow) in the order
/// `order` (new column i = the follow's column order[i]) with the orientation rule
/// of [`Samples::orient_transitions`] applied at each transition on it, counted in
/// `transitions`: the oriented path and its last roots. The comparison for the
/// first point is with `start`, which is already oriented. Returns the oriented
/// path, its last roots and the order they are in. `None` where a step of the path
/// holds more than one transition.
fn orient_along(
    start: Roots,
    path: &[(f64, Roots)],
    mut order: [usize; MAX_ORDER],
    n: usize,
    transitions: &mut usize,
) -> Option<OrientedPath> {
    let mut out = Vec::with_capacity(path.len());
    let mut prev = start;
    for &(x, r) in path {
        let mut cur = permute(&r, &order, n);
        match realness_step(&prev, &cur, n) {
            RealnessStep::Same => {}
            RealnessStep::Single(a, b) => {
                *transitions += 1;
                if breaks_orientation(&prev, &cur, (a, b)) {
                    order.swap(a, b);
                    cur = permute(&r, &order, n);
                }
            }
            RealnessStep::Unclear => return None,
        }
        out.push((x, cur));
        prev = cur;
    }
    Some((out, prev, order))
}

/// A path oriented by [`orient_along`]: its points, its last roots, and the order
/// of its follow they are in.
type OrientedPath = (Vec<(f64, Roots)>, Roots, [usize; MAX_ORDER]);

/// The branch with the largest |k| (the pole branch next to a singular point).
fn largest(k: &Roots, n: usize) -> Option<usize> {
    (0..n).max_by(|&x, &y| k[x].norm().total_cmp(&k[y].norm()))
}

/// Applies a branch permutation (new column i = old column `perm[i]`).
fn permute(v: &Roots, perm: &[usize; MAX_ORDER], n: usize) -> Roots {
    let mut out = *v;
    for i in 0..n {
        out[i] = v[perm[i]];
    }
    out
}

/// Whether a root may pass through ∞ between two instants with these det O / Hadamard.
fn pole_possible(d0: f64, d1: f64) -> bool {
    d0 * d1 <= 0.0 || d0.abs().min(d1.abs()) < POLE_DET_REL
}

/// Linear prediction from the slope, unless the step would carry a root more than a
/// quarter of the way to its nearest neighbour (near a double root the slope is
/// unbounded and the plain previous value predicts better).
pub fn predict(r: &Roots, dk: &Roots, n: usize, h: f64) -> Roots {
    with_order!(n, N => predict_n::<N>(r, dk, h))
}

#[inline]
fn predict_n<const N: usize>(r: &Roots, dk: &Roots, h: f64) -> Roots {
    let nearest2 = roots::nearest2(r, N);
    let mut p = *r;
    for i in 0..N {
        let step = dk[i] * h;
        if step.re.is_finite() && step.im.is_finite() && step.norm_sqr() < 0.0625 * nearest2[i] {
            p[i] = r[i] + step;
        }
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cubic test on quadratics, which the cubic Hermite interpolant reproduces:
    /// s² − s + c dips to c − ¼ between ends of c. (s − 0.4)(s − 0.6) (c = 0.24) dips
    /// through zero; c = 0.32 stays above zero by 0.07, within a quarter of the ends'
    /// 0.32 ([`NEAR_ZERO`]: counted); c = 0.34 by 0.09, more than a quarter of 0.34
    /// (not counted); and the negative of each (a conjugate pair's −4 (Im k)²) the
    /// same.
    #[test]
    fn the_cubic_test_sees_a_dip_through_or_near_zero_between_the_ends() {
        // (f0, f0', f1, f1') of s² − s + c
        let quad = |c: f64| (c, -1.0, c, 1.0);
        for sign in [1.0, -1.0] {
            for (c, counted) in [(0.24, true), (0.32, true), (0.34, false)] {
                let (f0, g0, f1, g1) = quad(c);
                assert_eq!(
                    cubic_crosses(sign * f0, sign * g0, sign * f1, sign * g1),
                    counted,
                    "c = {c}, sign {sign}"
                );
            }
        }
        // ends of opposite signs are a transition, not a hidden pair of them
        assert!(!cubic_crosses(0.1, -1.0, -0.1, -1.0));
    }

    /// Adams–Bashforth of order q integrates a polynomial k(t) of degree q exactly:
    /// k(t₀ + h) = k(t₀) + h Σ β_m k'(t₀ − m h). A wrong coefficient or a history
    /// read in the wrong order fails it; degree q + 1 must not be exact.
    #[test]
    fn adams_bashforth_is_exact_to_its_order() {
        let h = 0.1;
        for q in 1..=AB_ORDER {
            for degree in [q, q + 1] {
                // k(t) = (1 + 2i) t^degree, k' = degree (1 + 2i) t^(degree − 1)
                let c = C64::new(1.0, 2.0);
                let k = |t: f64| c * t.powi(degree as i32);
                let dk = |t: f64| c * (degree as f64) * t.powi(degree as i32 - 1);
                let t0 = 0.7;
                let mut history = [[C64::new(0.0, 0.0); MAX_ORDER]; AB_ORDER];
                for (m, row) in history.iter_mut().enumerate() {
                    row[0] = dk(t0 - m as f64 * h);
                }
                let predicted = k(t0) + adams_bashforth(&history, q, 1)[0] * h;
                let err = (predicted - k(t0 + h)).norm();
                if degree == q {
                    assert!(err <= 1e-14, "order {q}, degree {degree}: off by {err}");
                } else {
                    assert!(err > 1e-6, "order {q} exact beyond its degree");
                }
            }
        }
    }
}

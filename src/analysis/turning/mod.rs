//! Complex turning points: the zeros t* of the discriminant of F(k, t) off the real
//! axis, where two root branches continued into complex time coalesce. Close to the
//! real axis (small η) they mix the two modes as strongly as a real transition point
//! does, and the composite (which knows nothing of them) loses accuracy there.
//!
//! Technique:
//!
//! - **The discriminant from the coefficients.** disc_k F = (−1)^{n(n−1)/2} Res(F, F_k),
//!   a polynomial in the coefficients a_j(t), so it is analytic in t wherever the
//!   decoupling is (no branch choice is needed, unlike Π (k_i − k_j)² of continued
//!   roots), and its zeros are simple generically. It is evaluated by the closed forms
//!   for n = 2, 3, 4; the (2n−1)×(2n−1) Sylvester determinant is kept as their test
//!   oracle. Its t-derivative comes from the coefficient jets of [`Decoupler::at`] at
//!   complex t: both are taken in dual numbers (value, d/dt) over ℂ, seeded with
//!   (a_j, a_j').
//! - **Newton in complex t**, damped to at most [`MAX_STEP`] per iteration, from
//!   seeds at every local minimum t_m of a gap |k_a − k_b| along the real axis (each
//!   minimum once): the zeros of quadratics fitted to (k_a − k_b)² around t_m (exact
//!   for a pair that just misses coalescing), and, only for a minimum none of whose
//!   fits converged, t_m + i·{0.3, 1, 2.5} s. The closest fits of all minima run
//!   first; a seed next to a zero already found is skipped and a run heading for one
//!   is stopped, so each zero costs about one run. Zeros are deduplicated; those on
//!   the real axis (the transition points, known from the start) are dropped. A
//!   minimum no deeper than rounding (where the roots settle) is no seed.
//! - **A census by the argument principle** ([`Census`]). Seeds from the real axis
//!   miss zeros that lie in the Newton basins of others (on the paper's own 3-DOF
//!   cases, four with η ≈ 0.1–0.16). The zeros of det O^{2n−2} · disc F (analytic
//!   through the singular points) inside the strip Re t ∈ window, Im t ∈ [0.01, 3]
//!   are counted from its argument along the boundary, stepped so that no step can
//!   hide a turn (the principal value checked against the integral of D'/D); where
//!   the count exceeds the zeros found, the strip is bisected by counts down to
//!   small cells and deflated Newton finds the rest. ~0.3 ms for the count on the
//!   3-DOF cases, ~0.3 ms more per zero it has to find.
//! - **Which branches, and η.** The roots are followed from the real axis at Re t*
//!   up the vertical segment to t*; the two that meet there name the pair (a, b).
//!   η = |Im ∫_{Re t*}^{t*} (k_a − k_b)/2 dt|. The roots are solved only at
//!   Chebyshev–Lobatto points in Im t (16, doubled to 32 or 64 until the series
//!   converges), where P = (k_a − k_b)²/(t* − t) is interpolated: a symmetric function
//!   of the pair, P is analytic at t* and where the pair nearly meets on the path (the
//!   near-singularities of k_a − k_b itself). With t = Re t* + i(Im t* − σ²),
//!   k_a − k_b = σ √(i P), and σ² √(i P) is integrated adaptively on the interpolant
//!   (no root solves), the √ kept continuous and checked against the roots at every
//!   node. Where the series does not converge (a third root near the pair makes P
//!   itself nearly singular) or the check fails, η falls back to the direct
//!   quadrature: 8-point Gauss–Legendre panels in σ (the integrand σ (k_a − k_b) is
//!   smooth in σ, k_a − k_b ~ √(t* − t)), bisected where their halves disagree, the
//!   sign of k_a − k_b kept continuous through (k_a − k_b)/σ.
//!
//! The parts, one module each: [`discriminant`] (disc F and its rate), [`seeds`]
//! (Newton on it from the real axis), [`census`] (the count and the zeros the seeds
//! missed), [`follow`] (roots continued into complex t) and [`strength`] (η); this
//! module runs the search ([`search`]) and says what it could not do.

mod census;
mod discriminant;
mod follow;
mod seeds;
mod strength;

use super::decouple::Decoupler;
use super::events::Events;
use super::roots::{self, Roots};
use super::samples::Samples;
use super::solution::ComplexTurningPoint;
use crate::model::VelocityLaw;
use census::{CENSUS_BOTTOM, CENSUS_BUDGET, Census};
pub use discriminant::{disc_at, discriminant, sylvester_discriminant};
pub use follow::roots_at;
use num_complex::Complex64 as C64;
pub use seeds::{MAX_STEP, newton};
use seeds::{Newton, newton_avoiding, seeds};
use strength::strength_smooth;
pub use strength::{CHEB_MAX, CHEB_N, CHEB_TAIL, ETA_PANELS, ETA_TOL, strength};

/// The largest Im t* reported (the 3 s).
pub const MAX_IM: f64 = 3.0;
/// Zeros with |Im t*| below this are real transition points, not reported here.
pub const MIN_IM: f64 = 1e-6;

/// The complex turning points of a solved grid, sorted by Re t* ([`search`]'s).
pub fn find(dec: &Decoupler, s: &Samples, ev: &Events, t: &[f64]) -> Vec<ComplexTurningPoint> {
    search(dec, s, ev, t).points
}

/// Zeros the census counted but did not locate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unlocated {
    pub counted: i64,
    pub located: usize,
    /// Its evaluation budget ran out (else Newton did not converge in their cells).
    pub budget_spent: bool,
}

/// What [`search`] found, and what it knows it missed.
#[derive(Clone, Debug, Default)]
pub struct Search {
    pub points: Vec<ComplexTurningPoint>,
    /// The census counted more zeros in the strip than were located.
    pub unlocated: Option<Unlocated>,
    /// Zeros located whose η could not be computed (so not reported).
    pub without_eta: Vec<C64>,
}

impl Search {
    /// The warnings for what was missed, if anything.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(u) = self.unlocated {
            let missing = u.counted - u.located as i64;
            let rest = if missing == 1 {
                "the other one is not reported".to_string()
            } else {
                format!("the other {missing} are not reported")
            };
            let why = if u.budget_spent {
                format!(
                    "before its {CENSUS_BUDGET} evaluations ran out (such crowds form around \
                     the poles of A(t), as on a very quick tanh schedule)"
                )
            } else {
                "(Newton did not converge to the rest in their cells)".to_string()
            };
            out.push(format!(
                "the census counts {} complex turning points (zeros of the discriminant \
                 with {CENSUS_BOTTOM} ≤ Im t ≤ {MAX_IM} s over the window) and located {} {why}: \
                 {rest}",
                u.counted, u.located
            ));
        }
        if !self.without_eta.is_empty() {
            let at: Vec<String> = self
                .without_eta
                .iter()
                .map(|z| format!("{:.3}{:+.3}i", z.re, z.im))
                .collect();
            out.push(format!(
                "η could not be computed for the complex turning point(s) at t* = {}: \
                 they are not reported",
                at.join(", ")
            ));
        }
        out
    }
}

/// How many pole columns' widths (t_scale) from the window the tanh schedule's poles
/// may lie for [`law_pole_warning`]: tanh(t/t_scale) is within 2e-9 of ±1 at 10.
const POLE_REACH: f64 = 10.0;

/// A warning where the tanh schedule's poles, t = iπ t_scale (m + ½) on Re t = 0,
/// lie in or next to the turning points' strip (Im t ≤ [`MAX_IM`], Re t within
/// [`POLE_REACH`] t_scale of the window): the discriminant's zeros crowd around them
/// and repeat every iπ t_scale, so the census cannot hold them all and those the seeds
/// find depend on the grid (t_scale = 0.01 s from t = 0: one point on 1001 and 2001
/// samples, at different places, none on 4001).
pub fn law_pole_warning(law: &VelocityLaw, start: f64, end: f64) -> Option<String> {
    // (v0 = v1 is a constant V: the poles' residues vanish, and there are none)
    let VelocityLaw::Tanh { v0, v1, t_scale } = *law else {
        return None;
    };
    if v0 == v1 {
        return None;
    }
    let first = std::f64::consts::FRAC_PI_2 * t_scale.abs();
    let off = if start <= 0.0 && 0.0 <= end {
        0.0
    } else {
        start.abs().min(end.abs())
    };
    (first <= MAX_IM && off <= POLE_REACH * t_scale.abs()).then(|| {
        format!(
            "the tanh schedule has poles at t = ±iπ·t_scale·(m + ½) = {first:.3}i, {:.3}i, … \
             (Re t = 0, {off:.3} s from the window), around which the complex turning points \
             crowd and repeat every {:.3}i: those listed near them depend on the grid and are \
             not all there are",
            3.0 * first,
            2.0 * first
        )
    })
}

/// The complex turning points of a solved grid, sorted by Re t*, with what is known
/// to be missing.
///
/// Newton runs from every minimum's fitted seeds first; a minimum's blind seeds run
/// only where none of its fitted seeds converged (a pair that misses coalescing by
/// much, where the quadratic is no guide). A seed next to a zero already found is not
/// run, and a run heading for one is stopped ([`newton_avoiding`]): each zero costs
/// about one Newton run. The transition points count as found from the start. The
/// [`Census`] then completes the set.
pub fn search(dec: &Decoupler, s: &Samples, ev: &Events, t: &[f64]) -> Search {
    let n = s.n;
    let len = t.len();
    if n < 2 || len < 3 || repeated_throughout(s) {
        return Search::default();
    }
    let (t0, t1) = (t[0], t[len - 1]);
    let groups = seeds(s, t);
    // every zero found, real and complex, and the conjugates (Newton may approach either)
    let mut known: Vec<C64> = ev
        .transitions
        .iter()
        .map(|tr| C64::new(tr.point.t, 0.0))
        .collect();
    let mut found: Vec<C64> = Vec::new();
    // a converged zero: known from now on, and found if it is in the strip
    let accept = |z: C64, known: &mut Vec<C64>, found: &mut Vec<C64>| {
        // a real polynomial's zeros come in conjugate pairs: report Im t* > 0
        let z = if z.im < 0.0 { z.conj() } else { z };
        known.push(z);
        known.push(z.conj());
        if !(z.re >= t0 && z.re <= t1 && z.im > MIN_IM && z.im <= MAX_IM) {
            return;
        }
        if ev
            .transitions
            .iter()
            .any(|tr| (C64::new(tr.point.t, 0.0) - z).norm() < 1e-6)
        {
            return;
        }
        if !found
            .iter()
            .any(|w| (w - z).norm() <= 1e-6 * (1.0 + z.norm()))
        {
            found.push(z);
        }
    };
    let run = |seed: C64, known: &mut Vec<C64>, found: &mut Vec<C64>| -> bool {
        if known.iter().any(|&z| roots::abs(seed - z) < SEED_SKIP) {
            return true;
        }
        match newton_avoiding(dec, seed, known) {
            Newton::Converged(z) => accept(z, known, found),
            Newton::Known => {}
            Newton::Failed => return false,
        }
        true
    };
    // fitted seeds, nearest their minimum first; once a minimum has a converged seed
    // its far ones (a fit's other, spurious root) are not run
    let mut fits: Vec<(f64, usize, C64)> = Vec::new();
    for (g, grp) in groups.iter().enumerate() {
        for &seed in &grp.fits {
            fits.push((roots::abs(seed - grp.blind[0].re), g, seed));
        }
    }
    fits.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut tried: Vec<C64> = Vec::new();
    let mut fresh = |seed: C64| {
        let new = !tried
            .iter()
            .any(|&z| roots::abs(seed - z) <= 1e-9 * (1.0 + roots::abs(seed)));
        tried.push(seed);
        new
    };
    let mut resolved = vec![false; groups.len()];
    for (dist, g, seed) in fits {
        if (resolved[g] && dist > FIT_FAR) || !fresh(seed) {
            continue;
        }
        resolved[g] |= run(seed, &mut known, &mut found);
    }
    for (g, _) in groups.iter().zip(&resolved).filter(|(_, done)| !**done) {
        for &seed in &g.blind {
            if known.iter().any(|&z| roots::abs(seed - z) < BLIND_SKIP) || !fresh(seed) {
                continue;
            }
            run(seed, &mut known, &mut found);
        }
    }
    let unlocated = Census::new(dec, n).complete(t0, t1, &mut known, &mut found, &accept);
    // (Re, then Im: the tanh law's periodic images share their Re t*)
    found.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    let mut out = Search {
        unlocated,
        ..Default::default()
    };
    for z in found {
        match strength_smooth(dec, s, t, z).or_else(|| strength(dec, s, t, z, ETA_PANELS)) {
            Some((eta, branches, root)) => out.points.push(ComplexTurningPoint {
                t: z,
                root,
                eta,
                branches,
            }),
            None => out.without_eta.push(z),
        }
    }
    out
}

/// Two roots exactly equal at the first, middle and last samples with roots: the
/// discriminant vanishes identically (k = 0 twice where a₀ = a₁ = 0, every derivative
/// of a mode zeroed), so every t is a coalescence and there are no isolated turning
/// points to find.
fn repeated_throughout(s: &Samples) -> bool {
    let rows: Vec<&Roots> = s.roots.iter().flatten().collect();
    let Some(last) = rows.len().checked_sub(1) else {
        return false;
    };
    [0, last / 2, last].iter().all(|&j| {
        let r = rows[j];
        (0..s.n).any(|i| (0..i).any(|m| r[i] == r[m]))
    })
}

/// A fitted seed farther than this (s) from its minimum is not run once another seed
/// of the minimum has converged: it is the fit's other root, which on the shipped
/// cases only ever led (after 13–34 iterations) to a zero found from elsewhere.
const FIT_FAR: f64 = 1.0;
/// A blind seed closer than this (s) to a zero already found is not run: on the
/// shipped cases every such run went to that zero or to another already found.
const BLIND_SKIP: f64 = 2.0;

/// A seed closer than this (s) to a zero already found is not run: Newton from it
/// would find that zero again.
const SEED_SKIP: f64 = 0.05;

#[cfg(test)]
mod tests;

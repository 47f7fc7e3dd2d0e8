//! Newton on the discriminant in complex t, and its seeds from the real axis: the
//! local minima of the gaps |k_a − k_b| along the grid, with quadratics fitted to
//! (k_a − k_b)² around each.

use super::MAX_IM;
use super::discriminant::disc_at;
use crate::analysis::decouple::Decoupler;
use crate::analysis::roots;
use crate::analysis::samples::Samples;
use num_complex::Complex64 as C64;

/// Newton's step limit (s): keeps an iterate from jumping to a far zero or a pole.
pub const MAX_STEP: f64 = 0.5;

/// Newton on the discriminant from `t0`; `Some` only when converged.
pub fn newton(dec: &Decoupler, t0: C64) -> Option<C64> {
    match newton_avoiding(dec, t0, &[]) {
        Newton::Converged(z) => Some(z),
        _ => None,
    }
}

/// How a Newton run ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Newton {
    Converged(C64),
    /// Heading for one of the zeros it was told are known: the rest of the run would
    /// only find that zero again.
    Known,
    Failed,
}

/// Newton on the discriminant from `t0`, given up as soon as it is clearly converging
/// to one of `known`: once the full Newton step s is below [`KNOWN_STEP`] and the new
/// iterate lies within s/2 of a known zero (in the quadratic regime the iterate is
/// within O(s²) of its limit, so that limit is within ~s of the known zero — another
/// zero that close is a near-double zero the deduplication would merge anyway).
pub(super) fn newton_avoiding(dec: &Decoupler, t0: C64, known: &[C64]) -> Newton {
    let mut t = t0;
    for _ in 0..80 {
        let Some((d, dd)) = disc_at(dec, t) else {
            return Newton::Failed;
        };
        if d == C64::new(0.0, 0.0) {
            return Newton::Converged(t);
        }
        let mut step = d / dd;
        if !(step.re.is_finite() && step.im.is_finite()) {
            return Newton::Failed;
        }
        let s = roots::abs(step);
        if s > MAX_STEP {
            step *= MAX_STEP / s;
        }
        t -= step;
        // quadratic convergence: the error after this step is O(s²), far below 1e-9
        if s <= 1e-10 * (1.0 + roots::abs(t)) {
            return Newton::Converged(t);
        }
        if t.im.abs() > 3.0 * MAX_IM {
            return Newton::Failed;
        }
        if s < KNOWN_STEP && known.iter().any(|&z| roots::abs(t - z) <= 0.5 * s) {
            return Newton::Known;
        }
    }
    Newton::Failed
}

/// Below this Newton step (s) an iterate next to a known zero is taken to be
/// converging to it (see [`newton_avoiding`]).
const KNOWN_STEP: f64 = 0.05;

/// Newton seeds from one local minimum t_m of one gap |k_a − k_b| on the real axis.
#[derive(Clone, Debug, Default)]
pub(super) struct Seeds {
    /// Zeros of quadratics fitted to (k_a − k_b)² around t_m, over ±1, ±8, ±32 samples.
    pub(super) fits: Vec<C64>,
    /// t_m + i·{0.3, 1, 2.5}: for a pair whose quadratic fit misses.
    pub(super) blind: Vec<C64>,
}

/// Seeds for Newton from the local minima of the gaps along the real axis. Minima
/// that repeat one already listed (a conjugate pair has equal gaps to a third root)
/// are listed once.
pub(super) fn seeds(s: &Samples, t: &[f64]) -> Vec<Seeds> {
    let n = s.n;
    let len = t.len();
    let mut out: Vec<Seeds> = Vec::new();
    let same = |x: C64, y: C64| roots::abs(x - y) <= 1e-9 * (1.0 + roots::abs(x));
    // |k_a − k_b|² of every pair (its minima are those of the gap, without a square
    // root per sample), pair by pair, filled in one pass over the roots; NaN where a
    // sample has no roots: every comparison with it fails
    let pairs: Vec<(usize, usize)> = (0..n)
        .flat_map(|a| (a + 1..n).map(move |b| (a, b)))
        .collect();
    let mut gaps: Vec<f64> = vec![f64::NAN; pairs.len() * len];
    for (j, r) in s.roots.iter().enumerate() {
        if let Some(r) = r {
            for (p, &(a, b)) in pairs.iter().enumerate() {
                gaps[p * len + j] = (r[a] - r[b]).norm_sqr();
            }
        }
    }
    for (p, &(a, b)) in pairs.iter().enumerate() {
        let gap = &gaps[p * len..(p + 1) * len];
        for j in 1..len.saturating_sub(1) {
            let (g0, g1, g2) = (gap[j - 1], gap[j], gap[j + 1]);
            // (one branch, rarely taken: the tests combined without short-circuits)
            let minimum = (g1 < g0) & (g1 <= g2) & g0.is_finite() & g2.is_finite();
            if !minimum || rounding_level(gap, j) {
                continue;
            }
            let tm = t[j];
            let mut group = Seeds {
                fits: Vec::new(),
                blind: [0.3, 1.0, 2.5].map(|im| C64::new(tm, im)).to_vec(),
            };
            // quadratic through (k_a − k_b)² at j − m, j, j + m
            for m in [1usize, 8, 32] {
                if j < m || j + m >= len {
                    continue;
                }
                let sq = |jj: usize| s.roots[jj].map(|r| (r[a] - r[b]) * (r[a] - r[b]));
                let (Some(gm), Some(g0), Some(gp)) = (sq(j - m), sq(j), sq(j + m)) else {
                    continue;
                };
                let hm = t[j + m] - t[j];
                // g(τ) ≈ g0 + c1 τ + c2 τ², τ = t − t_m
                let c1 = (gp - gm) / (2.0 * hm);
                let c2 = (gp - 2.0 * g0 + gm) / (2.0 * hm * hm);
                if c2.norm() == 0.0 {
                    continue;
                }
                let disc = (c1 * c1 - 4.0 * c2 * g0).sqrt();
                for z in [(-c1 + disc) / (2.0 * c2), (-c1 - disc) / (2.0 * c2)] {
                    let seed = C64::new(tm, 0.0) + z;
                    if seed.re.is_finite() && seed.im.is_finite() && seed.im.abs() <= 2.0 * MAX_IM {
                        group.fits.push(C64::new(seed.re, seed.im.abs().max(1e-3)));
                    }
                }
            }
            let repeat = out.iter().any(|g| {
                same(g.blind[0], group.blind[0])
                    && g.fits.len() == group.fits.len()
                    && g.fits.iter().zip(&group.fits).all(|(&x, &y)| same(x, y))
            });
            if !repeat {
                out.push(group);
            }
        }
    }
    out
}

/// Samples each side over which a local minimum of a gap must be deeper than
/// [`MIN_DEPTH`].
const DEPTH_SPAN: usize = 8;

/// Relative depth below which a local minimum of |k_a − k_b|² is rounding, not a
/// near-miss. A zero at t* = x + iy makes the squared gap ~ c((t − x)² + y²), of
/// relative depth (8h)²/y² over [`DEPTH_SPAN`] steps: ≥ 2.6e-8 even for y = 3 s
/// (the largest reported) on a 10⁶-sample grid of 60 s. Where the roots settle (V
/// constant at the end of a tanh schedule) the gaps are constant to ~1e-15, and
/// their rounding had made ~100 minima at 3201 samples, each a futile Newton run
/// from three blind seeds: 22 ms of a 27 ms recompute.
const MIN_DEPTH: f64 = 1e-9;

/// The local minimum of `gap` at j is no deeper than rounding over
/// [`DEPTH_SPAN`] samples each side (fewer where the grid or the data end).
fn rounding_level(gap: &[f64], j: usize) -> bool {
    let side = |dir: isize| -> f64 {
        let mut last = f64::NAN;
        for m in 1..=DEPTH_SPAN as isize {
            let Some(&g) = j.checked_add_signed(dir * m).and_then(|i| gap.get(i)) else {
                break;
            };
            if !g.is_finite() {
                break;
            }
            last = g;
        }
        last
    };
    let depth = side(-1).min(side(1)) - gap[j];
    !(depth > MIN_DEPTH * gap[j])
}

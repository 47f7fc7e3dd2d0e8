//! Adaptive Gauss–Legendre over one grid interval, with the roots solved at the
//! nodes from Hermite predictions of the interval's ends: where the grid does not
//! resolve k or ln A, and (in σ) in the event windows.

use super::*;
use crate::analysis::decouple::{Decoupler, MAX_ORDER};
use crate::analysis::events::SingularEvent;
use crate::analysis::roots::{self, Partials, Roots};
use crate::analysis::samples::{Samples, point_at, rates};
use num_complex::Complex64 as C64;

/// Absolute error goal of [`adaptive_interval`] on one grid interval, for Δτ and
/// Δ ln A alike: a hundredth of [`HERMITE_TOL`], so a refined interval is no worse
/// than the resolved ones around it.
pub(super) const ADAPTIVE_TOL: f64 = 1e-10;

/// Levels of bisection [`adaptive_interval`] may use (pieces down to h/2¹²).
pub(super) const ADAPTIVE_DEPTH: u32 = 12;

/// Bisections [`adaptive_interval`] may make on one interval (11 root solves
/// each). Where the integrand is not smooth at any scale the grid offers — a pole
/// of k a hair off the interval — the halves never agree, and depth alone let one
/// interval cost 2¹² bisections: random scenarios of the property test took 4×
/// their time. The near-miss of the tests needs 23 on its worst interval, the
/// shipped cases 1.
pub(super) const ADAPTIVE_BISECTIONS: u32 = 64;

/// The variable a piece of an interval is integrated in: t itself, or, in a
/// transition's window, σ with t = t_c + side·σ² (σ ≥ 0, side the piece's side of
/// t_c), in which the integrands are smooth through the √(t − t_c) of the pair.
#[derive(Clone, Copy)]
pub(super) enum Param {
    Time,
    Sigma { tc: f64, side: f64 },
}

impl Param {
    pub(super) fn t(self, x: f64) -> f64 {
        match self {
            Param::Time => x,
            Param::Sigma { tc, side } => tc + side * x * x,
        }
    }

    /// dt/dx.
    pub(super) fn dt(self, x: f64) -> f64 {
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
pub(super) struct Knot {
    pub(super) x: f64,
    pub(super) k: Roots,
    pub(super) dk: Roots,
}

impl Knot {
    #[inline]
    pub(super) fn new(param: Param, x: f64, k: Roots, p: &[Partials; MAX_ORDER], n: usize) -> Self {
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
    pub(super) fn predict(a: &Knot, b: &Knot, u: f64, n: usize) -> Roots {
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
pub(super) fn hermite((va, ra): (C64, C64), (vb, rb): (C64, C64), h: f64, u: f64) -> C64 {
    let (u2, u3) = (u * u, u * u * u);
    va * (2.0 * u3 - 3.0 * u2 + 1.0)
        + ra * (h * (u3 - 2.0 * u2 + u))
        + vb * (-2.0 * u3 + 3.0 * u2)
        + rb * (h * (u3 - u2))
}

/// [`Piece::gauss5`] on [a, b], then on its halves, bisecting where they disagree by
/// more than the piece's share of [`ADAPTIVE_TOL`]: the sums over [a, b], less the
/// `pole` parts ρ/(t − t_s) of a singular point outside it (its window's integrands).
/// Each bisection point is solved from the cubic Hermite prediction of its piece's
/// ends, so branches keep their order through a near-miss that linear predictions
/// would confuse. `None` without a solution at some node; at the depth limit or out
/// of [`ADAPTIVE_BISECTIONS`] without agreement the best estimate is kept.
pub(super) fn adaptive_sums(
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
pub(super) fn adaptive_sums_predicted(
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
    let whole = piece.gauss5(a, b).ok()?;
    piece.bisect(a, b, whole, ADAPTIVE_TOL, ADAPTIVE_DEPTH)?;
    Some(acc)
}

/// (Δτ, Δ ln A) over [t_j, t_{j+1}] where the grid does not resolve k (a pole just
/// outside the window, a near-miss of two roots a little off the real axis), by
/// [`adaptive_sums`] in t. Without a solution at some node the plain rule is used.
pub(super) fn adaptive_interval(
    dec: &Decoupler,
    s: &Samples,
    t: &[f64],
    j: usize,
) -> Option<Deltas> {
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
pub(super) fn deltas(n: usize, f: impl Fn(usize) -> (C64, C64, Option<C64>)) -> Deltas {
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
pub(super) struct Piece<'a, 'm> {
    pub(super) dec: &'a Decoupler<'m>,
    pub(super) param: Param,
    pub(super) pole: Option<&'a SingularEvent>,
    /// A coalescing pair whose t_c is an end of the piece: its d ln A/dt ~ 1/(t − t_c)
    /// is not integrable there (the pair carries ln γ), and is left out (zero).
    pub(super) pair: Option<(usize, usize)>,
    pub(super) n: usize,
    /// The pole branch predicted by the Hermite interpolant of (t − t_s) k, smooth
    /// where k ~ ρ/(t − t_s) is not (a piece with t_s at an end).
    pub(super) pole_predict: bool,
    pub(super) budget: &'a mut u32,
    pub(super) acc: &'a mut PieceSums,
}

/// Why [`Piece::gauss5`] gave no sums.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Unread {
    /// The roots at a node could not be solved.
    Solve,
    /// A node met the `pair` closer than [`PAIR_RESOLVED`]: its integrands there are
    /// rounding, not values.
    Pair,
}

/// The closest the coalescing `pair` of a σ piece may come at a node, relative to
/// 1 + |k|, for its integrands to be read there. Polished roots of a nearly double
/// root are good only to ~ε/gap, so F_k of the pair carries a relative error ~ε/gap²
/// (1e-4 at this bound), and once rounding closes the gap (the two become one real
/// double root) F_k is rounding itself: bisecting towards t_c on an unseen 3-DOF θ
/// case with two transition points 2.3e-3 s apart in one 0.03 s step (X_u × 2.74447
/// on Table 1's), a node 3.7e-14 s from t_c read ½ F_kt/F_k = 1.4e15 where it is
/// ~5e7 i, the pair's ln γ came out 272 too large, and the composite 1e117 from there
/// on; with a sample on t_c (Table 1's 3-DOF u (ii), window moved) the piece from it
/// failed and the composite was null for the rest of the window. The shipped cases'
/// nodes keep the pair ≥ 4.5e-4 apart; a piece whose nodes would not is left to the
/// estimate of its parent's, which did ([`Piece::bisect`]).
pub(super) const PAIR_RESOLVED: f64 = 1e-6;

impl Piece<'_, '_> {
    /// The roots at the fraction u of [a, b] ([`Knot::predict`]; the pole branch by
    /// its (t − t_s) k where [`Piece::pole_predict`]).
    pub(super) fn predict(&self, a: &Knot, b: &Knot, u: f64) -> Roots {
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
    /// [`Unread`] where a root solve fails, or the pair is not resolved at a node.
    pub(super) fn gauss5(&self, a: &Knot, b: &Knot) -> Result<PieceSums, Unread> {
        let n = self.n;
        let h = b.x - a.x;
        let mut sums = [[C64::new(0.0, 0.0); MAX_ORDER]; 3];
        for (u, &w) in GAUSS5.x.iter().zip(GAUSS5.w) {
            let x = a.x + u * h;
            let tn = self.param.t(x);
            let p = point_at(self.dec, tn, &self.predict(a, b, *u)).ok_or(Unread::Solve)?;
            if let Some((pa, pb)) = self.pair
                && roots::abs(p.roots[pa] - p.roots[pb])
                    < PAIR_RESOLVED * (1.0 + roots::abs(p.roots[pa]))
            {
                return Err(Unread::Pair);
            }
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
        Ok(sums)
    }

    /// Adds one piece's sums to the accumulated ones.
    fn add(&mut self, sums: &PieceSums) {
        for c in 0..3 {
            for i in 0..self.n {
                self.acc[c][i] += sums[c][i];
            }
        }
    }

    /// Adds to the sums the integral over [a, b], of which `whole` is the one-piece
    /// estimate.
    pub(super) fn bisect(
        &mut self,
        a: &Knot,
        b: &Knot,
        whole: PieceSums,
        tol: f64,
        depth: u32,
    ) -> Option<()> {
        let n = self.n;
        *self.budget = self.budget.saturating_sub(1);
        let xm = 0.5 * (a.x + b.x);
        let pm = point_at(self.dec, self.param.t(xm), &self.predict(a, b, 0.5))?;
        let m = Knot::new(self.param, xm, pm.roots, &pm.partials, n);
        // halves whose nodes come so near t_c that the pair is not resolved leave
        // the piece to its one-piece estimate, from nodes where it is
        let (left, right) = match (self.gauss5(a, &m), self.gauss5(&m, b)) {
            (Ok(l), Ok(r)) => (l, r),
            (Err(Unread::Pair), _) | (_, Err(Unread::Pair)) => {
                self.add(&whole);
                return Some(());
            }
            _ => return None,
        };
        let mut diff = 0.0f64;
        for (c, w) in whole.iter().enumerate() {
            for i in 0..n {
                diff = diff.max((left[c][i] + right[c][i] - w[i]).norm());
            }
        }
        if diff <= tol || depth == 0 || *self.budget == 0 || !diff.is_finite() {
            // (the halves summed first, as the sums always were)
            let both = std::array::from_fn(|c| std::array::from_fn(|i| left[c][i] + right[c][i]));
            self.add(&both);
            return Some(());
        }
        self.bisect(a, &m, left, 0.5 * tol, depth - 1)?;
        self.bisect(&m, b, right, 0.5 * tol, depth - 1)
    }
}

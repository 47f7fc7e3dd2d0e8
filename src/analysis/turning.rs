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

use super::decouple::{Decoupler, MAX_ORDER};
use super::events::Events;
use super::quadrature::{GAUSS_LEGENDRE_4, GAUSS_LEGENDRE_8};
use super::roots::{self, Roots};
use super::samples::{Samples, point_at, rates};
use super::solution::ComplexTurningPoint;
use crate::model::VelocityLaw;
use num_complex::Complex64 as C64;
use std::f64::consts::TAU;

/// The largest Im t* reported (the 3 s).
pub const MAX_IM: f64 = 3.0;
/// Zeros with |Im t*| below this are real transition points, not reported here.
pub const MIN_IM: f64 = 1e-6;
/// Newton's step limit (s): keeps an iterate from jumping to a far zero or a pole.
pub const MAX_STEP: f64 = 0.5;
/// Gauss–Legendre panels (8 nodes each) in σ for η before adaptive refinement. The
/// integrand can have a near-singularity on the path (a third root passing close to
/// one of the pair): one panel let the bisection test accept a wrong value there
/// (2e-2 on table1-3dof-u-mw1 at t* ≈ 12.32 + 1.58i); from two, η agrees with 64
/// refined panels to ≤ 3e-11 relative on all shipped cases (the former fixed 32 × 5
/// nodes were off by 1.5e-4 at that point).
pub const ETA_PANELS: usize = 2;
/// A panel of η's quadrature is accepted when its two halves agree with it to this
/// fraction of the whole integral (pro rata in σ).
pub const ETA_TOL: f64 = 1e-7;
/// The deepest bisection of a panel.
const ETA_DEPTH: u32 = 12;

/// η's panels: 8-point Gauss–Legendre, checked by its 4-point rule.
const GL_X: [f64; 8] = GAUSS_LEGENDRE_8.x;
const GL_W: [f64; 8] = GAUSS_LEGENDRE_8.w;
const GL4_X: [f64; 4] = GAUSS_LEGENDRE_4.x;
const GL4_W: [f64; 4] = GAUSS_LEGENDRE_4.w;

/// A dual number over ℂ: a value and its t-derivative.
#[derive(Clone, Copy, Debug)]
struct Dual {
    v: C64,
    d: C64,
}

impl Dual {
    fn new(v: C64, d: C64) -> Self {
        Self { v, d }
    }
    fn c(x: f64) -> Self {
        Self::new(C64::new(x, 0.0), C64::new(0.0, 0.0))
    }
    fn add(self, o: Self) -> Self {
        Self::new(self.v + o.v, self.d + o.d)
    }
    fn sub(self, o: Self) -> Self {
        Self::new(self.v - o.v, self.d - o.d)
    }
    fn mul(self, o: Self) -> Self {
        Self::new(self.v * o.v, self.d * o.v + self.v * o.d)
    }
    fn div(self, o: Self) -> Self {
        Self::new(self.v / o.v, (self.d * o.v - self.v * o.d) / (o.v * o.v))
    }
    fn scale(self, s: f64) -> Self {
        Self::new(self.v * s, self.d * s)
    }
}

/// disc_k F and its t-derivative for the monic F of degree n with coefficients
/// a₀ … a_{n−1} and their derivatives. `None` for n < 2 (no discriminant zeros).
///
/// The closed forms for n = 2, 3, 4 (the only orders a decoupling produces), in dual
/// numbers so the t-derivative comes with the value: about a tenth of the work of the
/// Sylvester elimination ([`sylvester_discriminant`]), which they equal.
pub fn discriminant(a: &[C64], da: &[C64], n: usize) -> Option<(C64, C64)> {
    let c = |j: usize| Dual::new(a[j], da[j]);
    let det = match n {
        2 => {
            // k² + b k + c: b² − 4c
            let (b, c0) = (c(1), c(0));
            b.mul(b).sub(c0.scale(4.0))
        }
        3 => {
            // k³ + b k² + c k + d: b²c² − 4c³ − 4b³d − 27d² + 18bcd
            let (b, cc, d) = (c(2), c(1), c(0));
            let bb = b.mul(b);
            let cc2 = cc.mul(cc);
            let t1 = bb.mul(cc2);
            let t2 = cc2.mul(cc).scale(4.0);
            let t3 = bb.mul(b).mul(d).scale(4.0);
            let t4 = d.mul(d).scale(27.0);
            let t5 = b.mul(cc).mul(d).scale(18.0);
            t1.sub(t2).sub(t3).sub(t4).add(t5)
        }
        4 => {
            // k⁴ + b k³ + c k² + d k + e, grouped in powers of e
            let (b, cc, d, e) = (c(3), c(2), c(1), c(0));
            let b2 = b.mul(b);
            let c2 = cc.mul(cc);
            let d2 = d.mul(d);
            let bd = b.mul(d);
            let bc = b.mul(cc);
            // e²: −27b⁴ + 144b²c − 128c² − 192bd
            let e2 = b2
                .mul(b2)
                .scale(-27.0)
                .add(b2.mul(cc).scale(144.0))
                .sub(c2.scale(128.0))
                .sub(bd.scale(192.0));
            // e¹: 16c⁴ − 4b²c³ + 18b³cd − 80bc²d + 144cd² − 6b²d²
            let e1 = c2
                .mul(c2)
                .scale(16.0)
                .sub(b2.mul(c2).mul(cc).scale(4.0))
                .add(b2.mul(bc).mul(d).scale(18.0))
                .sub(bc.mul(cc).mul(d).scale(80.0))
                .add(cc.mul(d2).scale(144.0))
                .sub(b2.mul(d2).scale(6.0));
            // e⁰: d²(b²c² − 4c³ − 4b³d − 27d² + 18bcd), the cubic's discriminant
            let e0 = d2.mul(
                b2.mul(c2)
                    .sub(c2.mul(cc).scale(4.0))
                    .sub(b2.mul(bd).scale(4.0))
                    .sub(d2.scale(27.0))
                    .add(bc.mul(d).scale(18.0)),
            );
            e.mul(e)
                .mul(e)
                .scale(256.0)
                .add(e2.mul(e).mul(e))
                .add(e1.mul(e))
                .add(e0)
        }
        _ => return sylvester_discriminant(a, da, n),
    };
    (det.v.re.is_finite() && det.v.im.is_finite() && det.d.re.is_finite() && det.d.im.is_finite())
        .then_some((det.v, det.d))
}

/// disc_k F and its t-derivative as (−1)^{n(n−1)/2} × the Sylvester determinant of F
/// and F_k, by elimination in dual numbers: the general construction, kept as the
/// oracle the closed forms of [`discriminant`] are tested against.
pub fn sylvester_discriminant(a: &[C64], da: &[C64], n: usize) -> Option<(C64, C64)> {
    if !(2..=MAX_ORDER).contains(&n) {
        return None;
    }
    // F: coefficients of k^n … k^0; F_k: of k^{n−1} … k^0.
    let mut f = [Dual::c(0.0); MAX_ORDER + 1];
    f[0] = Dual::c(1.0);
    for p in 0..n {
        f[n - p] = Dual::new(a[p], da[p]);
    }
    let mut fk = [Dual::c(0.0); MAX_ORDER];
    for (i, slot) in fk.iter_mut().enumerate().take(n) {
        // coefficient of k^{n−1−i} in F_k: (n − i) × coefficient of k^{n−i} in F
        *slot = f[i].scale((n - i) as f64);
    }
    let size = 2 * n - 1;
    let mut m = [[Dual::c(0.0); 2 * MAX_ORDER - 1]; 2 * MAX_ORDER - 1];
    for r in 0..n - 1 {
        for (i, fi) in f.iter().enumerate().take(n + 1) {
            m[r][r + i] = *fi;
        }
    }
    for r in 0..n {
        for (i, gi) in fk.iter().enumerate().take(n) {
            m[n - 1 + r][r + i] = *gi;
        }
    }
    // det by Gaussian elimination with partial pivoting on the values
    let mut det = Dual::c(1.0);
    for k in 0..size {
        let mut p = k;
        for i in k + 1..size {
            if m[i][k].v.l1_norm() > m[p][k].v.l1_norm() {
                p = i;
            }
        }
        if m[p][k].v == C64::new(0.0, 0.0) {
            return Some((C64::new(0.0, 0.0), C64::new(0.0, 0.0)));
        }
        if p != k {
            m.swap(p, k);
            det = det.scale(-1.0);
        }
        let piv = m[k][k];
        det = det.mul(piv);
        let pivot_row = m[k];
        for row in m[k + 1..size].iter_mut() {
            let fct = row[k].div(piv);
            for (x, &pk) in row[k..size].iter_mut().zip(&pivot_row[k..size]) {
                *x = x.sub(fct.mul(pk));
            }
        }
    }
    let sign = if (n * (n - 1) / 2).is_multiple_of(2) {
        1.0
    } else {
        -1.0
    };
    let det = det.scale(sign);
    (det.v.re.is_finite() && det.v.im.is_finite() && det.d.re.is_finite() && det.d.im.is_finite())
        .then_some((det.v, det.d))
}

/// disc_k F(·, t) and d/dt at complex t.
pub fn disc_at(dec: &Decoupler, t: C64) -> Option<(C64, C64)> {
    let eq = dec.at::<C64>(t).ok()?;
    discriminant(&eq.a, &eq.da, eq.n)
}

/// Newton on the discriminant from `t0`; `Some` only when converged.
pub fn newton(dec: &Decoupler, t0: C64) -> Option<C64> {
    match newton_avoiding(dec, t0, &[]) {
        Newton::Converged(z) => Some(z),
        _ => None,
    }
}

/// How a Newton run ended.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Newton {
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
fn newton_avoiding(dec: &Decoupler, t0: C64, known: &[C64]) -> Newton {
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

/// Roots on a branch with their rates dk/dt: the rates predict the next point.
type Followed = (Roots, Roots);

/// The roots at complex t matched to the predictions `pred`, with their rates
/// dk/dt = −F_t/F_k.
pub fn roots_at(dec: &Decoupler, t: C64, pred: &Roots) -> Option<Followed> {
    let eq = dec.at::<C64>(t).ok()?;
    let r = roots::solve_matched_complex(&eq.a, eq.n, pred)?;
    Some((r, complex_rates(&eq.a, &eq.da, eq.n, &r)))
}

/// dk_i/dt = −F_t/F_k at the roots of the monic F with complex coefficients `a` and
/// t-derivatives `da` (zero where F_k vanishes or the quotient is not finite: the
/// prediction is then the point itself).
fn complex_rates(a: &[C64], da: &[C64], n: usize, r: &Roots) -> Roots {
    let mut dk = [C64::new(0.0, 0.0); MAX_ORDER];
    for i in 0..n {
        let k = r[i];
        // Horner for F_k = n k^{n−1} + Σ j a_j k^{j−1} and F_t = Σ a_j' k^j
        let (mut fk, mut ft) = (C64::new(n as f64, 0.0), da[n - 1]);
        for j in (1..n).rev() {
            fk = fk * k + j as f64 * a[j];
            ft = ft * k + da[j - 1];
        }
        let q = -ft / fk;
        if q.re.is_finite() && q.im.is_finite() {
            dk[i] = q;
        }
    }
    dk
}

/// The roots followed from `from` (at t0) to t1 along the segment, sub-stepping where
/// a root would move more than a third of the way to its nearest neighbour. Newton
/// starts from the tangent k + (t1 − t0) dk/dt: from the point itself it took ~5
/// iterations a root between the nodes of η's interpolation.
fn follow(
    dec: &Decoupler,
    n: usize,
    t0: C64,
    from: &Followed,
    t1: C64,
    depth: u32,
) -> Option<Followed> {
    let (k0, dk0) = from;
    let mut pred = *k0;
    for i in 0..n {
        let p = k0[i] + dk0[i] * (t1 - t0);
        if p.re.is_finite() && p.im.is_finite() {
            pred[i] = p;
        }
    }
    let r = roots_at(dec, t1, &pred)?;
    let mut ok = true;
    for i in 0..n {
        let mut sep = f64::INFINITY;
        for j in 0..n {
            if j != i {
                sep = sep.min(roots::abs(k0[i] - k0[j]));
            }
        }
        // a root repeated exactly (k = 0 twice, with derivatives zeroed) has no
        // neighbour distance to measure against: bisecting for it only multiplied
        // the solves, 2^depth of them
        if sep > 1e-12 * (1.0 + roots::abs(k0[i])) && roots::abs(r.0[i] - k0[i]) > sep / 3.0 {
            ok = false;
        }
    }
    if ok || depth == 0 {
        return Some(r);
    }
    let mid = 0.5 * (t0 + t1);
    let rm = follow(dec, n, t0, from, mid, depth - 1)?;
    follow(dec, n, mid, &rm, t1, depth - 1)
}

/// Roots on the real axis at x, in the grid's branch order, with their rates.
fn real_roots_at(dec: &Decoupler, s: &Samples, t: &[f64], x: f64) -> Option<Followed> {
    let len = t.len();
    if len == 0 {
        return None;
    }
    let h = if len > 1 { t[1] - t[0] } else { 1.0 };
    let j = (((x - t[0]) / h).round().max(0.0) as usize).min(len - 1);
    let pred = s.roots[j]?;
    if (x - t[j]).abs() < 1e-12 {
        return Some((pred, rates(s.partials[j].as_ref()?, s.n)));
    }
    point_at(dec, x, &pred).map(|p| (p.roots, rates(&p.partials, s.n)))
}

/// The most root solves of one [`Path`] (each also scans the points before it). A
/// path whose roots jump, so that the bisection never agrees, stops there and η is
/// not given: an exactly repeated root (two zero roots when derivatives are zeroed)
/// had run 2 × 2¹² panels of 16 solves, each scanning all the earlier ones — hours.
/// The shipped cases need at most a few hundred.
const PATH_BUDGET: usize = 4096;

/// The roots along the vertical path t(σ) = Re t* + i(Im t* − σ²), at the σ
/// evaluated so far, each with the oriented k_a − k_b once the pair is known.
struct Path<'d, 'm> {
    dec: &'d Decoupler<'m>,
    n: usize,
    x: f64,
    y: f64,
    pts: Vec<(f64, Followed, C64)>,
}

impl Path<'_, '_> {
    fn at(&self, sig: f64) -> C64 {
        C64::new(self.x, self.y - sig * sig)
    }

    /// The roots at σ, followed from the nearest σ already evaluated (so the labels
    /// stay those of the real axis), and that point's oriented difference.
    fn roots(&self, sig: f64) -> Option<(Followed, C64)> {
        let &(s0, r0, d0) = self
            .pts
            .iter()
            .min_by(|p, q| (p.0 - sig).abs().total_cmp(&(q.0 - sig).abs()))?;
        let r = follow(self.dec, self.n, self.at(s0), &r0, self.at(sig), 12)?;
        Some((r, d0 / s0))
    }

    /// σ (k_a − k_b) at σ, with the sign of k_a − k_b continuous in (k_a − k_b)/σ
    /// from the nearest evaluated point (the two may swap labels where they are close).
    fn integrand(&mut self, sig: f64, (a, b): (usize, usize)) -> Option<C64> {
        if self.pts.len() >= PATH_BUDGET {
            return None;
        }
        let (r, q_near) = self.roots(sig)?;
        let mut d = r.0[a] - r.0[b];
        let q = d / sig;
        if (q - q_near).norm() > (q + q_near).norm() {
            d = -d;
        }
        self.pts.push((sig, r, d));
        Some(sig * d)
    }

    /// Σ w f over the Gauss–Legendre nodes of [lo, hi].
    fn panel(&mut self, lo: f64, hi: f64, pair: (usize, usize)) -> Option<C64> {
        let (c, h) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        let mut sum = C64::new(0.0, 0.0);
        // from the top (nearest the points already evaluated) down
        for q in (0..GL_X.len()).rev() {
            sum += h * GL_W[q] * self.integrand(c + h * GL_X[q], pair)?;
        }
        Some(sum)
    }

    /// ∫ over [lo, hi], whose Gauss–Legendre value is `whole`: accepted when the two
    /// halves agree with it to `tol` per unit σ, else each half refined.
    fn adapt(
        &mut self,
        lo: f64,
        hi: f64,
        whole: C64,
        pair: (usize, usize),
        tol: f64,
        depth: u32,
    ) -> Option<C64> {
        let mid = 0.5 * (lo + hi);
        let upper = self.panel(mid, hi, pair)?;
        let lower = self.panel(lo, mid, pair)?;
        if (upper + lower - whole).norm() <= tol * (hi - lo) || depth == 0 {
            return Some(upper + lower);
        }
        Some(
            self.adapt(mid, hi, upper, pair, tol, depth - 1)?
                + self.adapt(lo, mid, lower, pair, tol, depth - 1)?,
        )
    }
}

/// η and the pair for a zero t*: follows the roots up the vertical segment from the
/// real axis over `panels` equal panels in σ, then refines each panel adaptively (see
/// [`ETA_TOL`]). Returns (η, (a, b), double root).
pub fn strength(
    dec: &Decoupler,
    s: &Samples,
    t: &[f64],
    tstar: C64,
    panels: usize,
) -> Option<(f64, (usize, usize), C64)> {
    let n = s.n;
    let x = tstar.re;
    let y = tstar.im;
    if y.is_nan() || y <= 0.0 || n < 2 || panels == 0 {
        return None;
    }
    let r0 = real_roots_at(dec, s, t, x)?;
    let smax = y.sqrt();
    let mut path = Path {
        dec,
        n,
        x,
        y,
        pts: vec![(smax, r0, C64::new(0.0, 0.0))],
    };
    // the nodes of the equal panels, from √y (real axis) down to 0 (t*)
    let pw = smax / panels as f64;
    let mut nodes: Vec<(f64, f64)> = Vec::with_capacity(panels * GL_X.len());
    for p in (0..panels).rev() {
        let (lo, hi) = (p as f64 * pw, (p + 1) as f64 * pw);
        for q in (0..GL_X.len()).rev() {
            nodes.push((
                0.5 * (lo + hi) + 0.5 * (hi - lo) * GL_X[q],
                0.5 * (hi - lo) * GL_W[q],
            ));
        }
    }
    let mut prev_t = C64::new(x, 0.0);
    let mut prev = r0;
    let mut along: Vec<Followed> = Vec::with_capacity(nodes.len());
    for &(sig, _) in &nodes {
        let tt = path.at(sig);
        let r = follow(dec, n, prev_t, &prev, tt, 12)?;
        along.push(r);
        prev = r;
        prev_t = tt;
    }
    // at t* itself: the closest pair names the branches
    let eq_star = dec.at::<C64>(tstar).ok()?;
    let rstar = roots::solve_matched_complex(&eq_star.a, n, &prev.0)?;
    let (a, b) = closest_pair(&rstar, n);
    let kstar = roots::polish_double_root(&eq_star.a, n, 0.5 * (rstar[a] + rstar[b]))?;
    // the oriented differences along the first pass, from the real axis down
    path.pts[0].2 = r0.0[a] - r0.0[b];
    let mut q_prev = (r0.0[a] - r0.0[b]) / smax;
    let mut sums = vec![C64::new(0.0, 0.0); panels];
    for (m, (r, &(sig, w))) in along.iter().zip(&nodes).enumerate() {
        let mut d = r.0[a] - r.0[b];
        let q = d / sig;
        if (q - q_prev).norm() > (q + q_prev).norm() {
            d = -d;
        }
        q_prev = d / sig;
        path.pts.push((sig, *r, d));
        sums[panels - 1 - m / GL_X.len()] += w * sig * d;
    }
    let tol = ETA_TOL * sums.iter().sum::<C64>().norm() / smax;
    let mut integral = C64::new(0.0, 0.0);
    for p in (0..panels).rev() {
        let (lo, hi) = (p as f64 * pw, (p + 1) as f64 * pw);
        // 4-point Gauss–Legendre on the same panel: where it agrees with the 8-point
        // value to `tol`, that value is good to ~tol² (its error is about the square
        // of the 4-point one for an integrand analytic around the panel)
        let (c, h) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        let mut coarse = C64::new(0.0, 0.0);
        for q in (0..GL4_X.len()).rev() {
            coarse += h * GL4_W[q] * path.integrand(c + h * GL4_X[q], (a, b))?;
        }
        integral += if (coarse - sums[p]).norm() <= tol * (hi - lo) {
            sums[p]
        } else {
            path.adapt(lo, hi, sums[p], (a, b), tol, ETA_DEPTH)?
        };
    }
    // ∫ (k_a − k_b)/2 dt with dt = −2iσ dσ from σ = √y to 0: i ∫₀^√y σ (k_a − k_b) dσ
    let eta = (C64::new(0.0, 1.0) * integral).im.abs();
    eta.is_finite().then_some((eta, (a, b), kstar))
}

/// Chebyshev–Lobatto intervals in u = Im t on [0, Im t*] at which the roots are solved
/// for [`strength_smooth`] first; doubled (the old nodes are among the new) up to
/// [`CHEB_MAX`] where the series has not converged. On table1-3dof-u-mw1 the tails at
/// 12 are 2e-5, 2e-7, 5e-4, 2e-7 and 7e-12 (four of the five points go on to 24,
/// where three are ≤ 3e-12 and one, 1.5e-9, goes on to 48: 5e-14). Started at 16,
/// the series that 24 nodes settle took 32.
pub const CHEB_N: usize = 12;
/// The most Chebyshev–Lobatto intervals before [`strength`] takes over.
pub const CHEB_MAX: usize = 48;
/// The Chebyshev series of P = (k_a − k_b)²/(t* − t) is accepted when its last three
/// coefficients are below this fraction of its largest one. Accepted series gave η
/// within 8e-13 relative of 64 refined direct panels on all 11 shipped turning
/// points; the floor of the tail is ~1e-13 (it was 5e-11 before P(t*) was computed
/// at the polished double root).
pub const CHEB_TAIL: f64 = 1e-9;
/// Relative tolerance of the quadrature of √(i P) on the interpolant, per unit σ of
/// the scale √|P|max · Im t*^{3/2}. It bounds the difference between a panel's
/// 8-point rule and its halves', and the halves (accepted) are far more accurate
/// than that: at 1e-8 η moved by ≤ 3e-11 relative from 1e-10 on the 109 turning
/// points of the shipped and unseen cases, and table1-3dof-u-mw1 evaluates the
/// interpolant 623 times instead of 803 (no root solves; looser bounds save few
/// more: 587 at 1e-6, where η moves by 1e-7).
const SMOOTH_TOL: f64 = 1e-8;
/// Equal panels in σ the quadrature on the interpolant starts from: each is split
/// once at least (its two halves checked against it), so 4 had cost ≥ 108
/// evaluations of the interpolant's √ where 2 cost ≥ 54; η moved by ≤ 1.5e-13
/// relative on the shipped and unseen cases.
const SMOOTH_PANELS: usize = 2;

/// Σ c_k T_k(s) by Clenshaw's recurrence, at `M` points at once. One recurrence is
/// latency-bound (each step waits for the last, ~50 steps for η's interpolants):
/// run in lockstep, the points' chains overlap. Each point's arithmetic is the
/// single recurrence's, in the same order.
fn clenshaw_many<const M: usize>(c: &[C64], s: [f64; M]) -> [C64; M] {
    let zero = C64::new(0.0, 0.0);
    let (mut b1, mut b2) = ([zero; M], [zero; M]);
    for &ck in c[1..].iter().rev() {
        for q in 0..M {
            let b0 = ck + 2.0 * s[q] * b1[q] - b2[q];
            b2[q] = b1[q];
            b1[q] = b0;
        }
    }
    std::array::from_fn(|q| c[0] + s[q] * b1[q] - b2[q])
}

/// Σ c_k T_k(s) at one point.
fn clenshaw(c: &[C64], s: f64) -> C64 {
    clenshaw_many(c, [s])[0]
}

/// √z on the principal branch, without the polar form `C64::sqrt` goes through.
#[inline]
fn csqrt(z: C64) -> C64 {
    let r = roots::abs(z);
    let re = (0.5 * (r + z.re)).max(0.0).sqrt();
    let im = (0.5 * (r - z.re)).max(0.0).sqrt();
    C64::new(re, if z.im < 0.0 { -im } else { im })
}

/// The integrand σ (k_a − k_b) = σ² w(σ), w = √(i P(t(σ))), of η on the Chebyshev
/// interpolant of P, with the sign of the square root kept continuous from point to
/// point (left to right in σ).
struct Smooth<'c> {
    c: &'c [C64],
    y: f64,
    /// (σ, w) at the ends of the accepted panels, ascending: where the continuous
    /// branch is known, for the check against the nodes.
    ends: Vec<(f64, C64)>,
}

impl Smooth<'_> {
    /// The Chebyshev variable s of the interpolant at σ (u = Im t = y − σ²).
    fn s_of(&self, sig: f64) -> f64 {
        1.0 - 2.0 * sig * sig / self.y
    }

    /// w = √(i P) from P, its sign continued from `prev`.
    fn branch(p: C64, prev: C64) -> C64 {
        let w = csqrt(C64::new(-p.im, p.re));
        if (w - prev).norm_sqr() > (w + prev).norm_sqr() {
            -w
        } else {
            w
        }
    }

    /// w at σ, its sign continued from `prev`.
    fn w(&self, sig: f64, prev: C64) -> C64 {
        Self::branch(clenshaw(self.c, self.s_of(sig)), prev)
    }

    /// Σ over the 8 Gauss–Legendre nodes of [lo, hi] (ascending), from w(lo) = `w_lo`:
    /// the sum and w(hi). The interpolant is evaluated at the nine points at once.
    fn panel(&self, lo: f64, hi: f64, w_lo: C64) -> (C64, C64) {
        let (c, h) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        let sig: [f64; 9] = std::array::from_fn(|q| if q < 8 { c + h * GL_X[q] } else { hi });
        let p = clenshaw_many(self.c, sig.map(|x| self.s_of(x)));
        let mut w = w_lo;
        let mut sum = C64::new(0.0, 0.0);
        for q in 0..GL_X.len() {
            w = Self::branch(p[q], w);
            sum += h * GL_W[q] * sig[q] * sig[q] * w;
        }
        (sum, Self::branch(p[8], w))
    }

    /// ∫ over [lo, hi] whose panel value is `whole`, bisected until the halves agree
    /// with it to `tol` per unit σ: the integral and w(hi).
    fn adapt(
        &mut self,
        lo: f64,
        hi: f64,
        w_lo: C64,
        whole: C64,
        tol: f64,
        depth: u32,
    ) -> (C64, C64) {
        let mid = 0.5 * (lo + hi);
        let (l, w_mid) = self.panel(lo, mid, w_lo);
        let (r, w_hi) = self.panel(mid, hi, w_mid);
        if (l + r - whole).norm() <= tol * (hi - lo) || depth == 0 {
            self.ends.push((mid, w_mid));
            self.ends.push((hi, w_hi));
            return (l + r, w_hi);
        }
        let (l, w_mid) = self.adapt(lo, mid, w_lo, l, tol, depth - 1);
        let (r, w_hi) = self.adapt(mid, hi, w_mid, r, tol, depth - 1);
        (l + r, w_hi)
    }
}

/// The two of the first `n` roots closest together: at t* the pair that coalesces
/// (the first such pair on a tie).
fn closest_pair(r: &Roots, n: usize) -> (usize, usize) {
    let mut best = (0, 1);
    let mut bd = f64::INFINITY;
    for i in 0..n {
        for j in i + 1..n {
            let d = roots::abs(r[i] - r[j]);
            if d < bd {
                bd = d;
                best = (i, j);
            }
        }
    }
    best
}

/// Whether k, a zero of F_k, is a root of F too (to 1e-10 of F's terms there): a
/// double root, not the critical point between two distinct roots (the closest pair
/// next to t* can be another pair than the one that meets at t*).
fn is_double_root(a: &[C64], n: usize, k: C64) -> bool {
    roots::double_root_residuals(a, n, k).0 <= 1e-10
}

/// P(t*) = lim (k_a − k_b)²/(t* − t) = 8 F_t/F_kk at the double root k (from
/// F ≈ ½ F_kk (k − k*)² + F_t (t − t*)), polished by [`roots::polish_double_root`].
fn p_at_double_root(a: &[C64], da: &[C64], n: usize, k: C64) -> Option<C64> {
    let (mut ft, mut pw) = (C64::new(0.0, 0.0), C64::new(1.0, 0.0));
    for &dj in &da[..n] {
        ft += dj * pw;
        pw *= k;
    }
    let p = 8.0 * ft / roots::fk_fkk(a, n, k).1;
    (p.re.is_finite() && p.im.is_finite()).then_some(p)
}

/// η and the pair for a zero t* by interpolating the pair instead of integrating
/// root solves: `None` where the interpolant is not trusted (the caller falls back to
/// [`strength`]).
///
/// P(t) = (k_a − k_b)²/(t* − t) is a symmetric function of the pair, so it is analytic
/// wherever the pair stays apart from the other roots — at t* (a simple zero of the
/// numerator, divided out: P(t*) = 8 F_t/F_kk at the double root) and at a near-miss
/// of the pair itself on the path, where k_a − k_b is nearly singular and the direct
/// quadrature needed ~300 root solves (table1-3dof-u-mw1, t* ≈ 12.32 + 1.58i). It is
/// interpolated at Chebyshev–Lobatto points in u = Im t on [0, Im t*] (the ends are
/// free: the grid's roots and t*), doubled from [`CHEB_N`] until the last three
/// Chebyshev coefficients fall below [`CHEB_TAIL`] of the largest. η = |Im i ∫₀^√y σ²
/// √(i P) dσ| is then integrated adaptively on the interpolant, where an evaluation
/// costs no root solve, and the continuous √ is checked against k_a − k_b at every
/// node.
fn strength_smooth(
    dec: &Decoupler,
    s: &Samples,
    t: &[f64],
    tstar: C64,
) -> Option<(f64, (usize, usize), C64)> {
    let n = s.n;
    let (x, y) = (tstar.re, tstar.im);
    if y.is_nan() || y <= 0.0 || n < 2 {
        return None;
    }
    let r0 = real_roots_at(dec, s, t, x)?;
    let eq_star = dec.at::<C64>(tstar).ok()?;
    let u_of =
        |m: usize, j: usize| 0.5 * y * (1.0 + (j as f64 * std::f64::consts::PI / m as f64).cos());
    // roots at the Lobatto nodes j = 0 (t*) … m (real axis); [0] unused until known
    let mut followed: Vec<Followed> = Vec::new();
    let mut m = CHEB_N;
    while m <= CHEB_MAX {
        let mut next: Vec<Followed> = vec![r0; m + 1];
        let mut prev_t = C64::new(x, 0.0);
        let mut prev = r0;
        for j in (1..m).rev() {
            let tt = C64::new(x, u_of(m, j));
            let r = if !followed.is_empty() && j % 2 == 0 {
                followed[j / 2]
            } else {
                follow(dec, n, prev_t, &prev, tt, 12)?
            };
            next[j] = r;
            prev = r;
            prev_t = tt;
        }
        followed = next;
        let mut rs: Vec<Roots> = followed.iter().map(|f| f.0).collect();
        // at t* itself: the closest pair names the branches, and the double root is
        // polished from its mean at the node next to t* (y π²/4m² from it; the mean of
        // the pair is analytic there, so it is off by ~that times dk/dt). Aberth at t*
        // converges only linearly to the double root (~50 sweeps); it is the fallback.
        let (mut a, mut b) = closest_pair(&rs[1], n);
        let polished = roots::polish_double_root(&eq_star.a, n, 0.5 * (rs[1][a] + rs[1][b]))
            .filter(|&k| is_double_root(&eq_star.a, n, k));
        let kstar = match polished {
            Some(k) => k,
            None => {
                let mut z = rs[1];
                if !roots::aberth(&eq_star.a, n, &mut z) {
                    return None;
                }
                let rstar = roots::match_to(&rs[1], &z, n);
                (a, b) = closest_pair(&rstar, n);
                roots::polish_double_root(&eq_star.a, n, 0.5 * (rstar[a] + rstar[b]))?
            }
        };
        // (rs[0] is read only for the pair's difference there, which is 0)
        rs[0] = rs[1];
        rs[0][a] = kstar;
        rs[0][b] = kstar;
        let p_star = p_at_double_root(&eq_star.a, &eq_star.da, n, kstar)?;
        let d: Vec<C64> = rs.iter().map(|r| r[a] - r[b]).collect();
        let mut p: Vec<C64> = (0..=m)
            .map(|j| d[j] * d[j] / C64::new(0.0, y - u_of(m, j)))
            .collect();
        p[0] = p_star;
        // Chebyshev coefficients in s = 2u/y − 1 (s_j = cos(jπ/m)), by DCT-I with the
        // cosines from the recurrence T_{k+1} = 2 s T_k − T_{k−1}
        let mut c = vec![C64::new(0.0, 0.0); m + 1];
        for (j, &pj) in p.iter().enumerate() {
            let sj = (j as f64 * std::f64::consts::PI / m as f64).cos();
            let wj = if j == 0 || j == m { 0.5 } else { 1.0 };
            let (mut t0, mut t1) = (1.0, sj);
            for ck in c.iter_mut() {
                *ck += wj * t0 * pj;
                let t2 = 2.0 * sj * t1 - t0;
                t0 = t1;
                t1 = t2;
            }
        }
        for (k, ck) in c.iter_mut().enumerate() {
            *ck *= if k == 0 || k == m {
                1.0 / m as f64
            } else {
                2.0 / m as f64
            };
        }
        let cmax = c.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let tail = c[m - 2..].iter().map(|z| z.norm()).fold(0.0, f64::max);
        if !(cmax.is_finite() && cmax > 0.0) {
            return None;
        }
        if tail > CHEB_TAIL * cmax {
            m *= 2;
            continue;
        }
        // the integral over SMOOTH_PANELS equal panels in σ, from t* down
        let smax = y.sqrt();
        let mut sm = Smooth {
            c: &c,
            y,
            ends: Vec::with_capacity(64),
        };
        let mut w = sm.w(0.0, C64::new(1.0, 0.0));
        sm.ends.push((0.0, w));
        let scale = csqrt(C64::new(0.0, cmax)).norm() * smax * smax * smax;
        let tol = SMOOTH_TOL * scale / smax;
        let pw = smax / SMOOTH_PANELS as f64;
        let mut integral = C64::new(0.0, 0.0);
        for k in 0..SMOOTH_PANELS {
            let (lo, hi) = (k as f64 * pw, (k + 1) as f64 * pw);
            let (whole, _) = sm.panel(lo, hi, w);
            let (part, w_hi) = sm.adapt(lo, hi, w, whole, tol, ETA_DEPTH);
            integral += part;
            w = w_hi;
        }
        // the continuous √ must agree with the followed roots, up to one overall sign
        // (σ_j continued from the nearest panel end below it)
        // (the interpolant at the nodes eight at a time: the checks are independent)
        let sigs: Vec<f64> = (1..=m).map(|j| (y - u_of(m, j)).max(0.0).sqrt()).collect();
        let mut p_nodes: Vec<C64> = Vec::with_capacity(m);
        for chunk in sigs.chunks(8) {
            let s8: [f64; 8] = std::array::from_fn(|q| sm.s_of(chunk[q.min(chunk.len() - 1)]));
            p_nodes.extend_from_slice(&clenshaw_many(&c, s8)[..chunk.len()]);
        }
        let mut sign = 0.0;
        let mut e = 0;
        for j in 1..=m {
            let sig = sigs[j - 1];
            while e + 1 < sm.ends.len() && sm.ends[e + 1].0 <= sig {
                e += 1;
            }
            let wj = Smooth::branch(p_nodes[j - 1], sm.ends[e].1);
            let q = d[j] / (sig * wj);
            let sj = if (q - 1.0).norm() < 1e-6 {
                1.0
            } else if (q + 1.0).norm() < 1e-6 {
                -1.0
            } else {
                return None;
            };
            if sign == 0.0 {
                sign = sj;
            } else if sj != sign {
                return None;
            }
        }
        let eta = (C64::new(0.0, 1.0) * integral).im.abs();
        return eta.is_finite().then_some((eta, (a, b), kstar));
    }
    None
}

/// Newton seeds from one local minimum t_m of one gap |k_a − k_b| on the real axis.
#[derive(Clone, Debug, Default)]
struct Seeds {
    /// Zeros of quadratics fitted to (k_a − k_b)² around t_m, over ±1, ±8, ±32 samples.
    fits: Vec<C64>,
    /// t_m + i·{0.3, 1, 2.5}: for a pair whose quadratic fit misses.
    blind: Vec<C64>,
}

/// Seeds for Newton from the local minima of the gaps along the real axis. Minima
/// that repeat one already listed (a conjugate pair has equal gaps to a third root)
/// are listed once.
fn seeds(s: &Samples, t: &[f64]) -> Vec<Seeds> {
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

/// Bottom of the census rectangle (s): zeros closer to the real axis are the sharp
/// near-misses whose gap minima seed them (and the transition points lie on it).
const CENSUS_BOTTOM: f64 = 0.01;
/// The most arg det O^{2n−2} disc F may turn over one accepted step of the contour.
const CENSUS_TURN: f64 = std::f64::consts::FRAC_PI_4;
/// The longest step along the contour (s). The steps are bounded by
/// [`CENSUS_REACH`] and checked by [`Census::step_log`]; this cap only keeps a step
/// on a line far from every zero finite. At 0.5 s the top line (Im t = 3 s) took a
/// step every 0.5 s: 308 evaluations on table1-3dof-u-mw1, now 150, with the same
/// counts and turning points on the shipped, unseen, pole and quick-tanh cases (and
/// more located within the budget on a quick tanh, t_scale = 1 s: 11 of 22, had 8).
const CENSUS_STEP: f64 = 8.0;
/// A step of the contour reaches at most this multiple of |D/D'| at its start (the
/// distance to a lone simple zero). The end values alone had let a 0.5 s step pass
/// 0.01 s over two zeros 0.17 s apart and read their −2π as 0: the rates at its ends
/// nearly cancel, and so do the zeros' parts of the change in log |D|.
const CENSUS_REACH: f64 = 1.0;
/// Below this step (s) the contour is taken to pass through a zero: no count.
const CENSUS_MIN_STEP: f64 = 1e-7;
/// Evaluations the census may spend (≈ 1 µs each); beyond, it stops where it is.
const CENSUS_BUDGET: usize = 4000;
/// Where a rectangle is cut, as fractions of its side: the middle, or off it where
/// a zero lies on the cut (the count along it fails).
const SPLITS: [f64; 3] = [0.5, 0.5 + 0.0618, 0.5 - 0.0854];
/// Columns of the strip this wide (s) are searched by [`Census::locate`].
const CENSUS_COLUMN: f64 = 0.5;
/// Cells of this size (s, in Re and Im) are not bisected further: Newton runs from
/// their centre.
const CENSUS_CELL: f64 = 0.25;
/// An edge of the strip closer than this (s) to a pole of A(t) is moved inwards to
/// this distance from it (a start at t = 0 puts the tanh law's poles on the left
/// edge); the zeros in the sliver left out are not counted.
const POLE_MARGIN: f64 = 1e-3;
/// The half-side (s) of the square whose winding measures a pole's order, at most.
const POLE_RADIUS: f64 = 1e-2;

/// Takes a converged zero: into `known` (with its conjugate), and into `found`
/// where it lies in the strip.
type Accept<'f> = dyn Fn(C64, &mut Vec<C64>, &mut Vec<C64>) + 'f;

/// The census of the complex turning points in the strip, after the seeded search.
///
/// The seeds come from the real axis, and Newton from them goes where its basins
/// lead: on unseen cases a zero with η = 0.013, 0.57 s off the axis between two
/// transition points, lay in their basins and was found only by chance. The argument
/// principle counts the zeros of det O^{2n−2} · disc F — analytic through the
/// singular points, where disc F has poles of order 2n − 2 — inside Re t ∈ window,
/// Im t ∈ [[`CENSUS_BOTTOM`], [`MAX_IM`]]. Where a column of the strip holds one zero
/// more than were found, its contour's first moment less the zeros found places it
/// (to ~1e-2 s on the shipped and unseen cases) and deflated Newton runs from there;
/// otherwise (or where that Newton run fails) the column is bisected (one new
/// contour per split: counts and moments are additive), down to cells of
/// [`CENSUS_CELL`] where deflated Newton runs from the centre. Poles of A(t) itself
/// at complex t (the tanh law's, and where V(t) is a zero of a derivative's
/// denominator) would lower the counts: their orders are measured once
/// ([`Self::strip`]) and added back in every count and moment, and an edge passing
/// next to one is moved off it. The census never reports a zero that is none: each
/// is a converged Newton run.
struct Census<'a, 'm> {
    dec: &'a Decoupler<'m>,
    n: usize,
    evals: usize,
    /// Poles of A(t) inside the strip, with the order of D's pole there.
    poles: Vec<(C64, i64)>,
}

impl<'a, 'm> Census<'a, 'm> {
    fn new(dec: &'a Decoupler<'m>, n: usize) -> Self {
        Census {
            dec,
            n,
            evals: 0,
            poles: Vec::new(),
        }
    }

    /// disc F, its logarithmic derivative and det O at t.
    fn value(&mut self, t: C64) -> Option<CensusValue> {
        self.evals += 1;
        if self.evals > CENSUS_BUDGET {
            return None;
        }
        let c = self.dec.coefficients_and_det(t)?;
        let (d, dd) = discriminant(&c.a, &c.da, self.n)?;
        let v = CensusValue {
            d,
            rate: dd / d,
            det: c.det,
            det_rate: c.det_rate,
        };
        let ok = |z: C64| z.re.is_finite() && z.im.is_finite() && z != C64::new(0.0, 0.0);
        let finite = |z: C64| z.re.is_finite() && z.im.is_finite();
        (ok(d) && ok(c.det) && finite(v.rate) && finite(self.log_rate(&v))).then_some(v)
    }

    /// (d/dt) log det O^{2n−2} · disc F at a value.
    fn log_rate(&self, v: &CensusValue) -> C64 {
        v.rate + (2 * self.n - 2) as f64 * v.det_rate
    }

    /// The change of log det O^{2n−2} · disc F over one step from `v0` to `v1` in
    /// direction `dir` (unit), of length h, its argument continued, or `None` if the
    /// step is too long to tell. The change of log disc F — its argument unwrapped against the
    /// prediction — must agree with the trapezoid of its rate h/2 (D'/D)·dir, as a
    /// complex number, to [`CENSUS_TURN`]; so must log det O's with its power (the
    /// principal value alone had read one edge's 5.84 rad as −0.44). What the end
    /// values cannot see, two zeros passed in one step, [`CENSUS_REACH`] keeps out.
    fn step_log(&self, v0: &CensusValue, v1: &CensusValue, dir: C64, h: f64) -> Option<C64> {
        let power = (2 * self.n - 2) as f64;
        // the change of log of `ratio`'s numerator over its denominator, continued
        // by the prediction, and how far from it
        let unwrapped = |ratio: C64, predicted: C64| {
            let principal = ratio.arg();
            let turn = principal + TAU * ((predicted.im - principal) / TAU).round();
            let change = C64::new(roots::abs(ratio).ln(), turn);
            (change, roots::abs(change - predicted))
        };
        let predicted_d = 0.5 * h * (v0.rate + v1.rate) * dir;
        let predicted_det = 0.5 * h * (v0.det_rate + v1.det_rate) * dir;
        let (log_d, err_d) = unwrapped(v1.d / v0.d, predicted_d);
        let (log_det, err_det) = unwrapped(v1.det / v0.det, predicted_det);
        let ok = err_d <= CENSUS_TURN
            && predicted_d.im.abs() <= std::f64::consts::PI
            && power * err_det <= CENSUS_TURN
            && power * predicted_det.im.abs() <= std::f64::consts::PI;
        ok.then_some(log_d + power * log_det)
    }

    /// Walks the segment z0 → z1 in steps short enough for [`Self::step_log`]
    /// (halved where one is not, doubled up to [`CENSUS_STEP`] after one that is),
    /// handing `visit` each accepted point's distance from z0 and the [`Piece`] from
    /// z0 to it; returns the whole segment's piece.
    fn walk(&mut self, z0: C64, z1: C64, mut visit: impl FnMut(f64, Piece)) -> Option<Piece> {
        let len = roots::abs(z1 - z0);
        let dir = (z1 - z0) / len;
        let mut v0 = self.value(z0)?;
        visit(0.0, Piece::default());
        let (mut s, mut h) = (0.0, CENSUS_STEP.min(len));
        let mut total = Piece::default();
        while s < len {
            // no farther than the nearest zero is likely to be (|D/D'|, Newton's
            // estimate): the end values cannot see two zeros passed in one step
            let h_now = h
                .min(len - s)
                .min(CENSUS_REACH / roots::abs(self.log_rate(&v0)));
            let z = if s + h_now >= len {
                z1
            } else {
                z0 + dir * (s + h_now)
            };
            let v1 = self.value(z)?;
            let Some(dlog) = self.step_log(&v0, &v1, dir, h_now) else {
                h = 0.5 * h_now;
                if h < CENSUS_MIN_STEP {
                    return None;
                }
                continue;
            };
            let (r0, r1) = (self.log_rate(&v0), self.log_rate(&v1));
            total = total.then(Piece::step(dir * h_now, dlog, r0, r1));
            s += h_now;
            v0 = v1;
            visit(s, total);
            h = (2.0 * h_now).min(CENSUS_STEP);
        }
        Some(total)
    }

    /// The [`Piece`] of the segment z0 → z1.
    fn piece(&mut self, z0: C64, z1: C64) -> Option<Piece> {
        self.walk(z0, z1, |_, _| {})
    }

    /// The zeros inside the rectangle with corners lo, hi (none on its edges).
    fn count(&mut self, lo: C64, hi: C64) -> Option<i64> {
        self.zeros(lo, hi).map(|z| z.count)
    }

    /// The zeros inside the rectangle with corners lo, hi: how many, and their sum.
    fn zeros(&mut self, lo: C64, hi: C64) -> Option<Zeros> {
        let (b, d) = (C64::new(hi.re, lo.im), C64::new(lo.re, hi.im));
        let contour = self
            .piece(lo, b)?
            .then(self.piece(b, hi)?)
            .then(self.piece(hi, d)?)
            .then(self.piece(d, lo)?);
        self.zeros_inside(&contour, lo, hi)
    }

    /// Finds the zeros the count says `found` lacks in the strip (each converged
    /// zero goes to `accept`); [`Unlocated`] where some are still missing at the end.
    ///
    /// The strip's bottom and top edges are traced once, left to right, keeping
    /// every accepted point with its [`Piece`] from the line's start ([`Line`]); a
    /// column [x_a, x_b] of the strip then costs its two vertical edges (each traced
    /// once and kept) and one evaluation per end on each line
    /// ([`Self::locate_columns`]).
    fn complete(
        &mut self,
        t0: f64,
        t1: f64,
        known: &mut Vec<C64>,
        found: &mut Vec<C64>,
        accept: &Accept<'_>,
    ) -> Option<Unlocated> {
        if !(t1 > t0) {
            return None;
        }
        let (lo, hi) = self.strip(t0, t1)?;
        let (x0, x1, y0, y1) = (lo.re, hi.re, lo.im, hi.im);
        let bottom = self.trace_line(y0, x0, x1)?;
        let top = self.trace_line(y1, x0, x1)?;
        let mut strip = Strip {
            bottom,
            top,
            sides: Vec::new(),
        };
        let zeros = self.column(&mut strip, x0, x1)?;
        self.locate_columns(&mut strip, x0, x1, zeros, known, found, accept);
        let located = found
            .iter()
            .filter(|z| z.re > x0 && z.re < x1 && z.im > y0 && z.im < y1)
            .count();
        (zeros.count > located as i64).then_some(Unlocated {
            counted: zeros.count,
            located,
            budget_spent: self.evals > CENSUS_BUDGET,
        })
    }

    /// The census rectangle over the window [t0, t1]: Im t ∈ [[`CENSUS_BOTTOM`],
    /// [`MAX_IM`]], each edge that passes within [`POLE_MARGIN`] of a pole of A(t)
    /// moved inwards off it; the order of every pole inside is measured into
    /// `self.poles`. `None` where a pole's order cannot be measured (the counts would
    /// be off by it).
    fn strip(&mut self, t0: f64, t1: f64) -> Option<(C64, C64)> {
        // the strip, its edges moved off the poles of A(t) next to them
        let m = POLE_MARGIN;
        let mut candidates: Vec<C64> = Vec::new();
        for p in self
            .dec
            .model()
            .complex_pole_candidates(CENSUS_BOTTOM - m, MAX_IM + m)
        {
            // (two derivatives with one denominator give the same candidate twice)
            let new = !candidates.iter().any(|&q| roots::abs(q - p) < 1e-9);
            if new && p.re >= t0 - m && p.re <= t1 + m {
                candidates.push(p);
            }
        }
        let (mut x0, mut x1, mut y0, mut y1) = (t0, t1, CENSUS_BOTTOM, MAX_IM);
        for p in &candidates {
            if (p.re - t0).abs() < m {
                x0 = x0.max(p.re + m);
            }
            if (p.re - t1).abs() < m {
                x1 = x1.min(p.re - m);
            }
            if (p.im - CENSUS_BOTTOM).abs() < m {
                y0 = y0.max(p.im + m);
            }
            if (p.im - MAX_IM).abs() < m {
                y1 = y1.min(p.im - m);
            }
        }
        if !(x1 > x0 && y1 > y0) {
            return None;
        }
        let inside: Vec<C64> = candidates
            .iter()
            .copied()
            .filter(|p| p.re > x0 && p.re < x1 && p.im > y0 && p.im < y1)
            .collect();
        for (j, &p) in inside.iter().enumerate() {
            let nearest = inside
                .iter()
                .enumerate()
                .filter(|&(k, _)| k != j)
                .map(|(_, &q)| roots::abs(q - p))
                .chain([p.re - x0, x1 - p.re, p.im - y0, y1 - p.im])
                .fold(f64::INFINITY, f64::min);
            let r = POLE_RADIUS.min(nearest / 3.0);
            let corner = C64::new(r, r);
            // the square around it holds no zero (a zero that close would be a
            // cancellation): its winding is minus the pole's order
            let w = self.count(p - corner, p + corner)?;
            if w < 0 {
                self.poles.push((p, -w));
            }
        }
        Some((C64::new(x0, y0), C64::new(x1, y1)))
    }

    /// The zeros in the rectangle lo–hi from the contour's winding and moment
    /// (`contour` starting at lo), with the poles of A(t) inside added back: the
    /// argument principle counts zeros less poles (with their orders).
    fn zeros_inside(&self, contour: &Piece, lo: C64, hi: C64) -> Option<Zeros> {
        let mut z = Zeros::inside(contour, lo)?;
        for &(p, order) in &self.poles {
            if p.re > lo.re && p.re < hi.re && p.im > lo.im && p.im < hi.im {
                z.count += order;
                z.sum += p * order as f64;
            }
        }
        Some(z)
    }

    /// Traces arg det O^{2n−2} · disc F along Im t = y from x0 to x1.
    fn trace_line(&mut self, y: f64, x0: f64, x1: f64) -> Option<Line> {
        let mut pts = Vec::new();
        self.walk(C64::new(x0, y), C64::new(x1, y), |s, piece| {
            pts.push(LinePoint { x: x0 + s, piece })
        })?;
        // the last point is x1 itself (the walk ends on it; x0 + s may round)
        if let Some(last) = pts.last_mut() {
            last.x = x1;
        }
        Some(Line { y, pts })
    }

    /// The piece of `line` from its left end to x.
    fn line_prefix(&mut self, line: &Line, x: f64) -> Option<Piece> {
        let k = line.pts.partition_point(|p| p.x <= x).saturating_sub(1);
        let p = line.pts[k];
        if p.x == x {
            return Some(p.piece);
        }
        Some(
            p.piece
                .then(self.piece(C64::new(p.x, line.y), C64::new(x, line.y))?),
        )
    }

    /// The piece of `line` from xa to xb (xa < xb).
    fn line_piece(&mut self, line: &Line, xa: f64, xb: f64) -> Option<Piece> {
        let (a, b) = (self.line_prefix(line, xa)?, self.line_prefix(line, xb)?);
        Some(a.until(b))
    }

    /// The piece up the vertical edge at x, traced once.
    fn side(&mut self, strip: &mut Strip, x: f64) -> Option<Piece> {
        if let Some(&(_, v)) = strip.sides.iter().find(|(sx, _)| *sx == x) {
            return Some(v);
        }
        let v = self.piece(C64::new(x, strip.bottom.y), C64::new(x, strip.top.y))?;
        strip.sides.push((x, v));
        Some(v)
    }

    /// The zeros in the column xa < Re t < xb of the strip: how many, and their sum.
    fn column(&mut self, strip: &mut Strip, xa: f64, xb: f64) -> Option<Zeros> {
        let bottom = self.line_piece(&strip.bottom, xa, xb)?;
        let top = self.line_piece(&strip.top, xa, xb)?;
        let right = self.side(strip, xb)?;
        let left = self.side(strip, xa)?;
        let contour = bottom
            .then(right)
            .then(top.reversed())
            .then(left.reversed());
        let (lo, hi) = (C64::new(xa, strip.bottom.y), C64::new(xb, strip.top.y));
        self.zeros_inside(&contour, lo, hi)
    }

    /// Finds the zeros the column x_a < Re t < x_b holds (`zeros`) and `found` lacks:
    /// one short, from the column's moment; else by bisecting it in Re, down to
    /// [`CENSUS_COLUMN`], and those by [`Self::locate`].
    fn locate_columns(
        &mut self,
        strip: &mut Strip,
        xa: f64,
        xb: f64,
        zeros: Zeros,
        known: &mut Vec<C64>,
        found: &mut Vec<C64>,
        accept: &Accept<'_>,
    ) {
        let (y0, y1) = (strip.bottom.y, strip.top.y);
        let (lo, hi) = (C64::new(xa, y0), C64::new(xb, y1));
        if self.settled_by_moment(lo, hi, zeros, known, found, accept) {
            return;
        }
        let count = zeros.count;
        if xb - xa <= CENSUS_COLUMN {
            self.locate(lo, hi, zeros, known, found, accept);
            return;
        }
        // a zero on the cut leaves no count: cut a little off the middle instead
        for f in SPLITS {
            let mid = xa + f * (xb - xa);
            if let Some(left) = self.column(strip, xa, mid) {
                let right = Zeros {
                    count: count - left.count,
                    sum: zeros.sum - left.sum,
                };
                self.locate_columns(strip, xa, mid, left, known, found, accept);
                self.locate_columns(strip, mid, xb, right, known, found, accept);
                return;
            }
        }
    }

    /// Whether the rectangle lo–hi, holding `zeros`, needs no more search: `found`
    /// has them all, or lacks one and the rectangle's first moment less the zeros
    /// found placed it (to the quadrature's accuracy, ~1e-2 s on the shipped cases)
    /// well enough for deflated Newton to converge to it inside.
    fn settled_by_moment(
        &mut self,
        lo: C64,
        hi: C64,
        zeros: Zeros,
        known: &mut Vec<C64>,
        found: &mut Vec<C64>,
        accept: &Accept<'_>,
    ) -> bool {
        let within = |z: &C64| z.re > lo.re && z.re < hi.re && z.im > lo.im && z.im < hi.im;
        let (mut have, mut sum) = (0, C64::new(0.0, 0.0));
        for z in found.iter().filter(|z| within(z)) {
            have += 1;
            sum += z;
        }
        if zeros.count <= have {
            return true;
        }
        if zeros.count > have + 1 {
            return false;
        }
        self.newton_into(zeros.sum - sum, lo, hi, known, found, accept)
    }

    /// Deflated Newton from `seed`; a zero it converges to inside the rectangle
    /// lo–hi (or whose conjugate lies there) goes to `accept`. Only such a zero: the
    /// others are counted elsewhere.
    fn newton_into(
        &mut self,
        seed: C64,
        lo: C64,
        hi: C64,
        known: &mut Vec<C64>,
        found: &mut Vec<C64>,
        accept: &Accept<'_>,
    ) -> bool {
        let Newton::Converged(z) = self.newton_deflated(seed, known) else {
            return false;
        };
        let z = if z.im < 0.0 { z.conj() } else { z };
        let inside = z.re > lo.re && z.re < hi.re && z.im > lo.im && z.im < hi.im;
        if inside {
            accept(z, known, found);
        }
        inside
    }

    /// Bisects the rectangle lo–hi, holding `zeros`, until each part is settled by
    /// its moment ([`Self::settled_by_moment`]) or is a cell of [`CENSUS_CELL`], where
    /// deflated Newton runs from the centre (then the quarter points) until the cell
    /// has its zeros.
    fn locate(
        &mut self,
        lo: C64,
        hi: C64,
        zeros: Zeros,
        known: &mut Vec<C64>,
        found: &mut Vec<C64>,
        accept: &Accept<'_>,
    ) {
        let count = zeros.count;
        let within = |z: C64| z.re > lo.re && z.re < hi.re && z.im > lo.im && z.im < hi.im;
        let short = |found: &Vec<C64>| count > found.iter().filter(|z| within(**z)).count() as i64;
        if self.settled_by_moment(lo, hi, zeros, known, found, accept) {
            return;
        }
        let (w, h) = (hi.re - lo.re, hi.im - lo.im);
        if w <= CENSUS_CELL && h <= CENSUS_CELL {
            for (fx, fy) in [
                (0.5, 0.5),
                (0.25, 0.25),
                (0.75, 0.25),
                (0.25, 0.75),
                (0.75, 0.75),
            ] {
                let seed = C64::new(lo.re + fx * w, lo.im + fy * h);
                self.newton_into(seed, lo, hi, known, found, accept);
                if !short(found) {
                    return;
                }
            }
            return;
        }
        for f in SPLITS {
            let (first, second) = if w >= h {
                let mid = lo.re + f * w;
                ((lo, C64::new(mid, hi.im)), (C64::new(mid, lo.im), hi))
            } else {
                let mid = lo.im + f * h;
                ((lo, C64::new(hi.re, mid)), (C64::new(lo.re, mid), hi))
            };
            if let Some(z1) = self.zeros(first.0, first.1) {
                let z2 = Zeros {
                    count: count - z1.count,
                    sum: zeros.sum - z1.sum,
                };
                self.locate(first.0, first.1, z1, known, found, accept);
                self.locate(second.0, second.1, z2, known, found, accept);
                return;
            }
        }
    }

    /// Newton on disc F / Π (t − z) over the `known` zeros, which are then no fixed
    /// points: the census's search inside a cell that holds a zero not yet found
    /// (each iteration counts against [`CENSUS_BUDGET`]).
    fn newton_deflated(&mut self, t0: C64, known: &[C64]) -> Newton {
        let mut t = t0;
        for _ in 0..40 {
            self.evals += 1;
            if self.evals > CENSUS_BUDGET {
                return Newton::Failed;
            }
            let Some((d, dd)) = disc_at(self.dec, t) else {
                return Newton::Failed;
            };
            if d == C64::new(0.0, 0.0) {
                return Newton::Converged(t);
            }
            let mut log_d = dd / d;
            for &z in known {
                log_d -= 1.0 / (t - z);
            }
            let mut step = 1.0 / log_d;
            if !(step.re.is_finite() && step.im.is_finite()) {
                return Newton::Failed;
            }
            let s = roots::abs(step);
            if s > CENSUS_CELL {
                step *= CENSUS_CELL / s;
            }
            t -= step;
            if s <= 1e-10 * (1.0 + roots::abs(t)) {
                return Newton::Converged(t);
            }
        }
        Newton::Failed
    }
}

/// The number of zeros a closed contour's total turn (radians) stands for, or
/// `None` where it is not close to a whole number of turns.
fn winding(total: f64) -> Option<i64> {
    let w = total / TAU;
    ((w - w.round()).abs() < 0.1).then(|| w.round() as i64)
}

/// A point of a traced [`Line`], with the piece from the line's left end.
#[derive(Clone, Copy)]
struct LinePoint {
    x: f64,
    piece: Piece,
}

/// A traced path of the census, for D = det O^{2n−2} · disc F: the change of log D
/// along it (its imaginary part the turn, which counts zeros) and
/// ∫ (log D − log D(start)) dz (which places them). Pieces concatenate, so a closed
/// contour is put together from traced edges without evaluating D again.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Piece {
    integral: C64,
    dz: C64,
    dlog: C64,
}

impl Piece {
    /// One straight step dz over which log D changes by `dlog`, with (d/dz) log D
    /// `rate0`, `rate1` at its ends: ∫ log D dz by the trapezoid with the
    /// end-derivative correction (fourth order).
    fn step(dz: C64, dlog: C64, rate0: C64, rate1: C64) -> Piece {
        Piece {
            integral: dz * dlog * 0.5 + dz * dz * (rate0 - rate1) / 12.0,
            dz,
            dlog,
        }
    }

    /// This path followed by `next`, which starts where it ends.
    fn then(self, next: Piece) -> Piece {
        Piece {
            integral: self.integral + next.integral + self.dlog * next.dz,
            dz: self.dz + next.dz,
            dlog: self.dlog + next.dlog,
        }
    }

    /// The same path walked backwards.
    fn reversed(self) -> Piece {
        Piece {
            integral: self.dlog * self.dz - self.integral,
            dz: -self.dz,
            dlog: -self.dlog,
        }
    }

    /// The rest of `longer` (which starts with this path) after this path.
    fn until(self, longer: Piece) -> Piece {
        let dz = longer.dz - self.dz;
        Piece {
            integral: longer.integral - self.integral - self.dlog * dz,
            dz,
            dlog: longer.dlog - self.dlog,
        }
    }
}

/// The zeros of D inside a closed contour: how many, and their sum.
#[derive(Clone, Copy, Debug)]
struct Zeros {
    count: i64,
    sum: C64,
}

impl Zeros {
    /// From a closed contour's piece, starting at z0. The count is the winding of
    /// log D; the sum is the first moment (1/2πi)∮ z D'/D dz, which by parts is
    /// z0 · count − (1/2πi)∮ log D dz (log D continued from z0, where it comes back
    /// raised by 2πi · count).
    fn inside(contour: &Piece, z0: C64) -> Option<Zeros> {
        let count = winding(contour.dlog.im)?;
        let two_pi_i = C64::new(0.0, TAU);
        Some(Zeros {
            count,
            sum: z0 * count as f64 - contour.integral / two_pi_i,
        })
    }
}

/// disc F at a point of the census, with its D'/D, det O, and the log rate of both.
#[derive(Clone, Copy)]
struct CensusValue {
    d: C64,
    rate: C64,
    det: C64,
    /// (d/dt) log det O.
    det_rate: C64,
}

/// A horizontal edge of the census strip, traced once.
struct Line {
    y: f64,
    pts: Vec<LinePoint>,
}

/// The census strip: its traced bottom and top, and the vertical edges traced so
/// far (x, its piece upwards).
struct Strip {
    bottom: Line,
    top: Line,
    sides: Vec<(f64, Piece)>,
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
mod tests {
    use super::super::fixtures::{WITH_EVENTS, monic_from_roots, shipped};
    use super::*;

    /// The tanh poles' warning: only where they lie in the strip (π t_scale/2 ≤ 3 s)
    /// and near the window (within 10 t_scale), not for a constant V, and on a solve
    /// it reaches the warnings.
    #[test]
    fn the_tanh_poles_are_warned_of_where_they_reach_the_strip() {
        let tanh = |t_scale: f64| VelocityLaw::Tanh {
            v0: 10.0,
            v1: 120.0,
            t_scale,
        };
        let w = law_pole_warning(&tanh(0.01), 0.0, 10.0).expect("poles at 0.016i");
        assert!(w.contains("0.016i") && w.contains("0.031i"), "{w}");
        assert!(law_pole_warning(&tanh(1.0), 5.0, 60.0).is_some());
        // above the strip, or far from the window
        assert!(law_pole_warning(&tanh(3.0), 0.0, 60.0).is_none());
        assert!(law_pole_warning(&tanh(1.0), 20.0, 60.0).is_none());
        // a constant V (v0 = v1) has no poles, where its t_scale would put them
        let constant = VelocityLaw::Tanh {
            v0: 60.0,
            v1: 60.0,
            t_scale: 1.0,
        };
        assert!(law_pole_warning(&constant, 0.0, 40.0).is_none());
        let hyperbolic = shipped("table1-2dof-u").model.law;
        assert!(law_pole_warning(&hyperbolic, 0.0, 60.0).is_none());
        let mut s = shipped("table1-2dof-u");
        s.model.law = tanh(0.5);
        let sol = super::super::solve(&s).expect("solves");
        assert!(
            sol.warnings
                .iter()
                .any(|w| w.contains("tanh schedule has poles")),
            "{:?}",
            sol.warnings
        );
    }

    /// The double-root test tells a double root, polished from the mean of the pair
    /// that meets there, from the critical point between two distinct roots that the
    /// same polish reaches from another pair's mean.
    #[test]
    fn a_double_root_is_told_from_the_critical_point_of_a_close_pair() {
        let kd = C64::new(-0.47, 0.31);
        // a double root, and a distinct pair 0.04 apart
        let r = [kd, kd, C64::new(0.8, 0.0), C64::new(0.84, 0.0)];
        let a = monic_from_roots(&r);
        let at_double = roots::polish_double_root(&a, 4, kd + C64::new(2e-4, -3e-4))
            .expect("polish converges to the double root");
        assert!((at_double - kd).norm() < 1e-12, "polished to {at_double}");
        assert!(is_double_root(&a, 4, at_double));
        let critical = roots::polish_double_root(&a, 4, C64::new(0.82, 0.0))
            .expect("polish converges to the critical point");
        assert!((critical - kd).norm() > 1.0, "reached {critical}");
        assert!(
            !is_double_root(&a, 4, critical),
            "{critical} taken for a double root"
        );
    }

    #[test]
    fn sylvester_discriminant_equals_the_product_of_root_differences() {
        // F = (k − r₀)(k − r₁)(k − r₂)(k − r₃) with complex roots
        let r = [
            C64::new(-0.3, 0.2),
            C64::new(0.7, -0.1),
            C64::new(-1.2, 0.5),
            C64::new(0.1, 1.1),
        ];
        for n in 2..=4 {
            let a = monic_from_roots(&r[..n]);
            let zero = vec![C64::new(0.0, 0.0); n];
            let (d, _) = discriminant(&a, &zero, n).unwrap();
            let (ds, _) = sylvester_discriminant(&a, &zero, n).unwrap();
            let mut want = C64::new(1.0, 0.0);
            for i in 0..n {
                for j in i + 1..n {
                    want *= (r[i] - r[j]) * (r[i] - r[j]);
                }
            }
            for got in [d, ds] {
                assert!(
                    (got - want).norm() < 1e-12 * want.norm().max(1.0),
                    "n={n}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn closed_form_discriminants_equal_sylvester_with_their_derivatives() {
        // arbitrary complex coefficients and derivatives, every term of each form live
        let a = [
            C64::new(0.31, -0.12),
            C64::new(-0.83, 0.44),
            C64::new(1.7, 0.25),
            C64::new(-0.52, -0.9),
        ];
        let da = [
            C64::new(0.2, 0.61),
            C64::new(-1.1, 0.05),
            C64::new(0.37, -0.48),
            C64::new(0.9, 0.3),
        ];
        for n in 2..=4 {
            let (v, d) = discriminant(&a, &da, n).unwrap();
            let (vs, ds) = sylvester_discriminant(&a, &da, n).unwrap();
            assert!(
                (v - vs).norm() < 1e-12 * vs.norm().max(1.0),
                "n={n}: {v} vs {vs}"
            );
            assert!(
                (d - ds).norm() < 1e-12 * ds.norm().max(1.0),
                "n={n}: {d} vs {ds}"
            );
        }
    }

    #[test]
    fn discriminant_derivative_matches_a_difference_quotient() {
        let a = [C64::new(0.3, 0.1), C64::new(-0.2, 0.4), C64::new(0.5, -0.3)];
        let da = [C64::new(0.7, -0.2), C64::new(0.1, 0.3), C64::new(-0.4, 0.6)];
        let (_, dd) = discriminant(&a, &da, 3).unwrap();
        let h = 1e-6;
        let shift = |s: f64| -> C64 {
            let b: Vec<C64> = a.iter().zip(&da).map(|(x, y)| x + y * s).collect();
            discriminant(&b, &[C64::new(0.0, 0.0); 3], 3).unwrap().0
        };
        let fd = (shift(h) - shift(-h)) / (2.0 * h);
        assert!((dd - fd).norm() < 1e-8, "{dd} vs {fd}");
    }

    /// Where the roots settle (the end of a quick tanh schedule, V within 1e-12 of
    /// 150 ft/s from t ≈ 30 s) the gaps between them are constant but for rounding,
    /// whose wiggles had each been taken for a near-miss: ~100 minima, 300 futile
    /// Newton runs and 22 ms at 3201 samples. They are no seeds now, while a real
    /// near-miss of the same schedule (t ≈ 1.18 s) still is.
    #[test]
    fn rounding_in_settled_gaps_seeds_nothing() {
        let on = |start: f64, end: f64| {
            let mut sc = quick_tanh(crate::model::Output::W);
            sc.time.start = start;
            sc.time.end = end;
            sc.time.samples = 3201;
            let dec = Decoupler::new(&sc.model, sc.output);
            let t = sc.time.times();
            let s = Samples::compute(&dec, &t).unwrap();
            seeds(&s, &t)
        };
        let settled = on(30.0, 40.0);
        assert!(settled.is_empty(), "{} seed groups", settled.len());
        let early = on(1.0, 1.5);
        assert!(
            early.iter().any(|g| g
                .fits
                .iter()
                .any(|z| (z - C64::new(1.1847, 0.0141)).norm() < 1e-3)),
            "{early:?}"
        );
    }

    /// Table 1's 3-DOF equations on the linear law V = 5 + 2.5 t, with M_q =
    /// −0.1 − 8 / ((V − 60)² + 16): a pole of A(t) where V = 60 ± 4i, at
    /// t = 22 + 1.6i inside the census strip (of order 12 in det O⁶ · disc F for θ).
    fn complex_pole_mq(output: crate::model::Output) -> crate::scenario::Scenario {
        let law = crate::model::VelocityLaw::Linear {
            v0: 5.0,
            accel: 2.5,
        };
        let mut sc = variant("table1-3dof-theta-mw1", output, law, 0.0, 1201);
        *sc.model.derivatives.get_mut(crate::model::Derivative::Mq) = crate::model::Rational {
            num: vec![-369.6, 12.0, -0.1],
            den: vec![3616.0, -120.0, 1.0],
        };
        sc.name = format!("complex pole of M_q, {}", output.name());
        sc
    }

    /// A shipped case with another output and schedule, over [start, 60] s.
    fn variant(
        case: &str,
        output: crate::model::Output,
        law: crate::model::VelocityLaw,
        start: f64,
        samples: usize,
    ) -> crate::scenario::Scenario {
        let mut sc = shipped(case);
        sc.output = output;
        sc.model.law = law;
        sc.time.start = start;
        sc.time.end = 60.0;
        sc.time.samples = samples;
        sc
    }

    /// A pole of A(t) inside the strip lowers the argument principle's count by its
    /// order: the census measures it (12 here) and adds it back. Before, this case's
    /// census counted 17 − 12 = 5 zeros where the seeds had found 7, located none,
    /// and 10 turning points (two of them 12 s from the pole, η 0.19 and 0.10) were
    /// not reported.
    #[test]
    fn a_pole_of_a_in_the_strip_is_measured_and_counted_back() {
        let sc = complex_pole_mq(crate::model::Output::Theta);
        let dec = Decoupler::new(&sc.model, sc.output);
        let mut census = Census::new(&dec, dec.order());
        let (lo, hi) = census.strip(0.0, 60.0).expect("the strip");
        assert_eq!(
            (lo, hi),
            (C64::new(0.0, CENSUS_BOTTOM), C64::new(60.0, MAX_IM))
        );
        assert_eq!(census.poles.len(), 1, "{:?}", census.poles);
        let (p, order) = census.poles[0];
        assert!((p - C64::new(22.0, 1.6)).norm() < 1e-12, "{p}");
        assert_eq!(order, 12);
        // a square around it alone: no zeros, once the pole is added back
        let r = C64::new(0.05, 0.05);
        assert_eq!(census.count(p - r, p + r), Some(0));
        let found = search_of(&sc).points;
        assert_eq!(found.len(), 17, "{found:?}");
        for z in [C64::new(15.544, 0.849), C64::new(34.943, 0.559)] {
            assert!(
                found.iter().any(|q| (q.t - z).norm() < 1e-3),
                "{z}: {found:?}"
            );
        }
    }

    /// A start at t = 0 puts the tanh law's poles (t = iπ t_scale (k + ½)) on the
    /// strip's left edge, where the census had stopped for good; the edge now moves
    /// off them by [`POLE_MARGIN`].
    #[test]
    fn a_pole_on_the_strip_edge_moves_the_edge() {
        let sc = quicker_tanh_from_zero(crate::model::Output::U);
        let dec = Decoupler::new(&sc.model, sc.output);
        let mut census = Census::new(&dec, dec.order());
        let (lo, hi) = census.strip(0.0, 60.0).expect("the strip");
        assert_eq!(
            (lo, hi),
            (C64::new(POLE_MARGIN, CENSUS_BOTTOM), C64::new(60.0, MAX_IM))
        );
        assert!(census.poles.is_empty());
        assert!(census.count(lo, hi).is_some(), "the moved edge is walked");
        // the edge through the pole cannot be
        assert_eq!(census.count(C64::new(0.0, CENSUS_BOTTOM), hi), None);
    }

    /// What the census counts but cannot locate is said, not dropped: on the quick
    /// tanh schedule with t_scale = 1 s from t = 0, dozens of zeros crowd the law's
    /// poles at Re t = 0 (29 for the w equation) and the census stops short of them;
    /// on the shipped cases nothing is missing.
    #[test]
    fn zeros_counted_but_not_located_are_warned_of() {
        let sc = quicker_tanh_from_zero(crate::model::Output::W);
        let got = search_of(&sc);
        let u = got.unlocated.expect("some are not located");
        assert!(u.counted > u.located as i64, "{u:?}");
        let in_strip = got.points.iter().filter(|p| p.t.im > CENSUS_BOTTOM).count();
        assert_eq!(in_strip + got.without_eta.len(), u.located, "{u:?}");
        let solved = crate::analysis::solve(&sc).unwrap();
        let said = format!("the census counts {} complex turning points", u.counted);
        assert!(
            solved.warnings.iter().any(|w| w.contains(&said)),
            "{:?}",
            solved.warnings
        );
        for case in WITH_EVENTS {
            assert!(search_of(&shipped(case)).warnings().is_empty(), "{case}");
        }
    }

    /// [`search`] on a scenario's grid.
    fn search_of(sc: &crate::scenario::Scenario) -> Search {
        let dec = Decoupler::new(&sc.model, sc.output);
        let t = sc.time.times();
        let s = Samples::compute(&dec, &t).unwrap();
        let ev = super::super::events::find(&dec, &s, &t);
        search(&dec, &s, &ev, &t)
    }

    /// [`quick_tanh`] quicker (t_scale 1 s) and from t = 0: the law's poles at
    /// t = iπ (k + ½) lie on the census strip's left edge.
    fn quicker_tanh_from_zero(output: crate::model::Output) -> crate::scenario::Scenario {
        let mut sc = quick_tanh(output);
        sc.model.law = crate::model::VelocityLaw::Tanh {
            v0: 5.0,
            v1: 150.0,
            t_scale: 1.0,
        };
        sc.time.start = 0.0;
        sc
    }

    /// Table 1's 3-DOF u decoupler, with the quick tanh schedule of the unseen cases
    /// (V = 5 → 150 ft/s, t_scale 2 s) and output `output`.
    fn quick_tanh(output: crate::model::Output) -> crate::scenario::Scenario {
        let law = crate::model::VelocityLaw::Tanh {
            v0: 5.0,
            v1: 150.0,
            t_scale: 2.0,
        };
        let mut sc = variant("table1-3dof-u-mw1", output, law, 1.0, 801);
        sc.name = format!("quick tanh, {}", output.name());
        sc
    }

    /// The census's first moment on a function with known zeros: the rectangle
    /// 0 < Re z < 4, 0 < Im z < 2 around D = (z − z₁)(z − z₂)(z − z₃), z₃ outside,
    /// walked in steps of 0.1 along edges put together as the census does (the
    /// bottom edge from its prefixes with `until`, the top and left edges reversed).
    /// The count is exact and the sum of the zeros inside is the quadrature's: its
    /// fourth order leaves 7e-11 here, where the zeros are 0.3–0.6 from the edges.
    #[test]
    fn a_contour_piece_counts_and_sums_the_zeros_inside() {
        let zs = [C64::new(1.3, 0.6), C64::new(2.9, 1.4), C64::new(5.0, 1.0)];
        let log_d = |z: C64| zs.iter().map(|&w| (z - w).ln()).sum::<C64>();
        let rate = |z: C64| zs.iter().map(|&w| 1.0 / (z - w)).sum::<C64>();
        let edge = |a: C64, b: C64| {
            let steps = (roots::abs(b - a) / 0.1).round() as usize;
            let mut p = Piece::default();
            for k in 0..steps {
                let z0 = a + (b - a) * (k as f64 / steps as f64);
                let z1 = a + (b - a) * ((k + 1) as f64 / steps as f64);
                // the principal logs differ by less than π over a step this short
                let mut dlog = log_d(z1) - log_d(z0);
                dlog.im -= TAU * (dlog.im / TAU).round();
                p = p.then(Piece::step(z1 - z0, dlog, rate(z0), rate(z1)));
            }
            p
        };
        let c = |x: f64, y: f64| C64::new(x, y);
        let long_bottom = edge(c(-1.0, 0.0), c(4.0, 0.0));
        let bottom = edge(c(-1.0, 0.0), c(0.0, 0.0)).until(long_bottom);
        let contour = bottom
            .then(edge(c(4.0, 0.0), c(4.0, 2.0)))
            .then(edge(c(0.0, 2.0), c(4.0, 2.0)).reversed())
            .then(edge(c(0.0, 0.0), c(0.0, 2.0)).reversed());
        let zeros = Zeros::inside(&contour, c(0.0, 0.0)).expect("a whole number of turns");
        assert_eq!(zeros.count, 2);
        let err = roots::abs(zeros.sum - (zs[0] + zs[1]));
        assert!(
            err < 1e-8,
            "sum {} vs {}: {err:.1e}",
            zeros.sum,
            zs[0] + zs[1]
        );
        // and the contour closes: log |D| comes back, dz sums to zero
        assert!(contour.dlog.re.abs() < 1e-12 && roots::abs(contour.dz) < 1e-12);
    }

    /// The census's turn along a segment against the sum of principal values over
    /// 4000 or more steps (an independent count: each step turns far less than π). On
    /// this edge, 0.085 s above a zero of the quick tanh θ case, the principal value
    /// of one step had read 5.84 rad as −0.44, and the counts of the rectangles on
    /// either side were off by one.
    ///
    /// On the decelerating 3-DOF u case, a step from 58.5 to 59 s had passed 0.01 s
    /// over two zeros (the transition points 58.661 and 58.832 s) and read their −2π
    /// as 0, so the strip counted a zero that is none ([`CENSUS_REACH`]).
    #[test]
    fn census_turns_match_a_fine_sum_of_principal_values() {
        let mut decelerating = shipped("table1-3dof-u-mw1");
        decelerating.model.law = crate::model::VelocityLaw::Linear {
            v0: 150.0,
            accel: -2.5,
        };
        let cases = [
            (
                quick_tanh(crate::model::Output::Theta),
                vec![
                    (C64::new(2.84375, 1.505), C64::new(2.3828125, 1.505)),
                    (C64::new(2.84375, 0.01), C64::new(2.84375, 1.505)),
                    (C64::new(1.0, 3.0), C64::new(60.0, 3.0)),
                ],
            ),
            (
                decelerating,
                vec![
                    (C64::new(58.5, 0.01), C64::new(59.0, 0.01)),
                    (C64::new(0.0, 0.01), C64::new(60.0, 0.01)),
                ],
            ),
        ];
        for (sc, edges) in &cases {
            let dec = Decoupler::new(&sc.model, sc.output);
            let mut census = Census::new(&dec, dec.order());
            for &(z0, z1) in edges {
                let coarse = census.piece(z0, z1).expect("no zero on the edge").dlog.im;
                let power = (2 * dec.order() - 2) as i32;
                let cleared = |z: C64| {
                    let c = dec.coefficients_and_det(z).unwrap();
                    discriminant(&c.a, &c.da, dec.order()).unwrap().0 * c.det.powi(power)
                };
                // steps of ≤ 1.5 ms: ≤ 1 rad each for det O⁶ 0.01 s over a zero
                let steps = 4000.max((roots::abs(z1 - z0) / 1.5e-3) as usize);
                let (mut fine, mut v0) = (0.0, cleared(z0));
                for k in 1..=steps {
                    let v1 = cleared(z0 + (z1 - z0) * (k as f64 / steps as f64));
                    fine += (v1 / v0).arg();
                    v0 = v1;
                }
                assert!(
                    (coarse - fine).abs() < 1e-9,
                    "{z0} → {z1}: {coarse} vs {fine}"
                );
            }
        }
    }

    /// The census against the zeros themselves: on every shipped case with events,
    /// the strip holds exactly as many zeros of det O^{2n−2} · disc F as complex
    /// turning points are reported above its bottom edge — including those the
    /// seeded search alone had missed on the paper's own cases (3-DOF θ: 4.99 + 0.65i
    /// and 15.81 + 0.62i; 3-DOF u: 12.33 + 0.57i, next to 12.32 + 1.59i), and those
    /// of the quick tanh schedule (seven for its w equation; the seeds found three).
    #[test]
    fn the_census_count_equals_the_turning_points_reported() {
        let mut cases: Vec<crate::scenario::Scenario> =
            WITH_EVENTS.iter().map(|c| shipped(c)).collect();
        cases.push(quick_tanh(crate::model::Output::W));
        cases.push(quick_tanh(crate::model::Output::Theta));
        // 17 zeros around and away from a pole of A(t) for θ; for u, 14, of which 13
        // had been found before the rectangles' moments seeded Newton within cells
        cases.push(complex_pole_mq(crate::model::Output::Theta));
        cases.push(complex_pole_mq(crate::model::Output::U));
        for sc in &cases {
            let dec = Decoupler::new(&sc.model, sc.output);
            let t = sc.time.times();
            let s = Samples::compute(&dec, &t).unwrap();
            let ev = super::super::events::find(&dec, &s, &t);
            let found = find(&dec, &s, &ev, &t);
            let (t0, t1) = (t[0], t[t.len() - 1]);
            let mut census = Census::new(&dec, dec.order());
            let (lo, hi) = census.strip(t0, t1).expect("the strip");
            let count = census.count(lo, hi).expect("counted");
            let above = found.iter().filter(|p| p.t.im > CENSUS_BOTTOM).count() as i64;
            assert_eq!(count, above, "{}: {found:?}", sc.name);
            if sc
                .name
                .contains("3-DOF, output u, M_w row (i), V = 150 t/(10 + t)")
            {
                assert!(
                    found
                        .iter()
                        .any(|p| (p.t - C64::new(12.327, 0.574)).norm() < 1e-3)
                );
            }
        }
    }

    /// The interpolated η against the refined direct quadrature (64 adaptive panels)
    /// on the shipped cases with turning points, where it must not need the fallback.
    #[test]
    fn interpolated_eta_agrees_with_the_refined_quadrature_on_shipped_cases() {
        let mut checked = 0;
        for case in WITH_EVENTS {
            let sc = shipped(case);
            let dec = Decoupler::new(&sc.model, sc.output);
            let t = sc.time.times();
            let s = Samples::compute(&dec, &t).unwrap();
            let ev = super::super::events::find(&dec, &s, &t);
            for p in find(&dec, &s, &ev, &t) {
                let (e64, br, k64) = strength(&dec, &s, &t, p.t, 64).unwrap();
                let (e, br_s, k) = strength_smooth(&dec, &s, &t, p.t)
                    .unwrap_or_else(|| panic!("{case}: fallback at {}", p.t));
                assert!(
                    (e - e64).abs() <= 1e-9 * e64,
                    "{case} {}: {e} vs {e64}",
                    p.t
                );
                assert_eq!(br, br_s, "{case} {}", p.t);
                // both polish the double root, whichever path reached it: they agree
                // to rounding (the Aberth means they start from differ by ~1e-9)
                assert!(
                    (k - k64).norm() <= 1e-13 * (1.0 + k.norm()),
                    "{case} {}: {k} vs {k64}",
                    p.t
                );
                // and k* is a double root at t*: F and F_k vanish there relative to
                // the size of their terms (the rounding of t* moves F by ~F_t 1e-15)
                let eq = dec.at::<C64>(p.t).unwrap();
                let (f, fk) = roots::double_root_residuals(&eq.a, eq.n, k);
                assert!(f <= 1e-13, "{case} {}: |F| = {f} of the scale", p.t);
                assert!(fk <= 1e-12, "{case} {}: |F_k| = {fk} of the scale", p.t);
                assert_eq!(p.root, k);
                assert_eq!(p.eta, e);
                checked += 1;
            }
        }
        assert_eq!(checked, 15);
    }
}

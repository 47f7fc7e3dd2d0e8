//! η = |Im ∫_{Re t*}^{t*} (k_a − k_b)/2 dt| of a turning point: on a Chebyshev
//! interpolant of the pair's symmetric function P = (k_a − k_b)²/(t* − t) first
//! ([`strength_smooth`]), by direct Gauss–Legendre panels in σ where that is not
//! trusted ([`strength`]).

use super::follow::{Followed, follow, real_roots_at};
use crate::analysis::decouple::Decoupler;
use crate::analysis::quadrature::{GAUSS_LEGENDRE_4, GAUSS_LEGENDRE_8};
use crate::analysis::roots::{self, Roots};
use crate::analysis::samples::Samples;
use num_complex::Complex64 as C64;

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
/// 12 are 2e-5, 2e-7, 5e-4, 2e-7 and 7e-12: three of the five points stop there, two
/// go on to 24 (≤ 3e-12 and 1.5e-9). Started at 16, the series that 24 nodes settle
/// took 32.
pub const CHEB_N: usize = 12;
/// The most Chebyshev–Lobatto intervals before [`strength`] takes over.
pub const CHEB_MAX: usize = 48;
/// The Chebyshev series of P = (k_a − k_b)²/(t* − t) is accepted when its last three
/// coefficients are below this fraction of its largest one. η is ∫ √(i P): a
/// relative error ε in P moves it by about ε/2, and less where the tail is smooth in
/// σ. At 1e-6 η moved by ≤ 7e-9 relative from 1e-9 on the 131 shipped and unseen
/// scenarios of the A/B set (and agrees with 64 refined direct panels to 1e-8 on the
/// shipped cases), η's purpose (η ≤ 0.5 opens a bridge window; it is shown to four
/// digits) needs far less, and table1-3dof-u-mw1 solves the roots at 48 fewer
/// complex t (the turning points 15 % faster). At 1e-9 the accepted series had
/// agreed to 8e-13; the floor of the tail is ~1e-13 (it was 5e-11 before P(t*) was
/// computed at the polished double root).
pub const CHEB_TAIL: f64 = 1e-6;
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
pub(super) fn is_double_root(a: &[C64], n: usize, k: C64) -> bool {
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
pub(super) fn strength_smooth(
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

//! The solve of a O = −c_n for a and a' together, branch-free.
//!
//! Oᵀ and −c_nᵀ are known to first order in t: (M₀ + εM₁)(x₀ + εx₁) = r₀ + εr₁.
//! Gaussian elimination with partial pivoting on these first-order jets gives
//! x₀ = M₀⁻¹ r₀ and x₁ = M₀⁻¹ (r₁ − M₁ x₀) in one pass, with det M₀ from the
//! pivots. The pivot row is brought up by compare-and-swap on every row below
//! (the largest |M₀[i][k]| ends in row k, as in partial pivoting), written with a
//! lane-wise select instead of a branch, so the same code solves one real or complex
//! instant, or several real instants in the lanes of [`Lanes`] (where each lane
//! pivots on its own values).

use crate::model::{Field, LANES, Lanes};
use num_complex::Complex64;

/// A [`Field`] whose values can be compared and chosen between lane by lane.
pub trait Pivot: Field {
    type Mask: Copy;
    /// |self| > |other| (per lane).
    fn larger(self, other: Self) -> Self::Mask;
    /// `a` where `m` holds, else `b` (per lane).
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
}

/// One instant: a plain comparison (by |x| for f64, which the lanes must match bit
/// for bit, and by |z|² for ℂ) and a plain choice.
macro_rules! scalar_pivot {
    ($t:ty, $size:ident) => {
        impl Pivot for $t {
            type Mask = bool;
            #[inline(always)]
            fn larger(self, other: Self) -> bool {
                self.$size() > other.$size()
            }
            #[inline(always)]
            fn select(m: bool, a: Self, b: Self) -> Self {
                if m { a } else { b }
            }
        }
    };
}

scalar_pivot!(f64, abs);
scalar_pivot!(Complex64, norm_sqr);

impl Pivot for Lanes {
    type Mask = [bool; LANES];
    #[inline(always)]
    fn larger(self, other: Self) -> Self::Mask {
        std::array::from_fn(|i| self.0[i].abs() > other.0[i].abs())
    }
    #[inline(always)]
    fn select(m: Self::Mask, a: Self, b: Self) -> Self {
        Lanes(std::array::from_fn(|i| if m[i] { a.0[i] } else { b.0[i] }))
    }
}

/// (M₀, M₁, r₀, r₁) of (M₀ + εM₁) x = r₀ + εr₁.
pub type FirstOrderSystem<T, const NO: usize> = ([[T; NO]; NO], [[T; NO]; NO], [T; NO], [T; NO]);

/// The first-order solution of (M₀ + εM₁) x = r₀ + εr₁: (x₀, x₁, det M₀). A zero
/// pivot gives non-finite x (the caller's singularity test sees it).
#[inline(always)]
pub fn solve_first_order<T: Pivot, const NO: usize>(
    m0: [[T; NO]; NO],
    m1: [[T; NO]; NO],
    r0: [T; NO],
    r1: [T; NO],
) -> ([T; NO], [T; NO], T) {
    let (x0, x1, det, _) = solve_first_order_with_det_rate(m0, m1, r0, r1);
    (x0, x1, det)
}

/// [`solve_first_order`] with (d/dε) ln det(M₀ + εM₁) = Σ p_k'/p_k over the pivots
/// (the row swaps do not depend on ε). Inlined, the callers that drop it pay nothing.
#[inline(always)]
pub fn solve_first_order_with_det_rate<T: Pivot, const NO: usize>(
    m0: [[T; NO]; NO],
    m1: [[T; NO]; NO],
    r0: [T; NO],
    r1: [T; NO],
) -> ([T; NO], [T; NO], T, T) {
    let (mut v, mut d, mut bv, mut bd) = (m0, m1, r0, r1);
    let mut det = T::one();
    let mut det_rate = T::zero();
    let mut inv = [T::zero(); NO];
    for k in 0..NO {
        for i in k + 1..NO {
            let swap = v[i][k].larger(v[k][k]);
            for j in k..NO {
                let (a, b) = (v[k][j], v[i][j]);
                v[k][j] = T::select(swap, b, a);
                v[i][j] = T::select(swap, a, b);
                let (a, b) = (d[k][j], d[i][j]);
                d[k][j] = T::select(swap, b, a);
                d[i][j] = T::select(swap, a, b);
            }
            let (a, b) = (bv[k], bv[i]);
            bv[k] = T::select(swap, b, a);
            bv[i] = T::select(swap, a, b);
            let (a, b) = (bd[k], bd[i]);
            bd[k] = T::select(swap, b, a);
            bd[i] = T::select(swap, a, b);
            det = T::select(swap, -det, det);
        }
        let p = v[k][k];
        det *= p;
        inv[k] = T::one() / p;
        det_rate += d[k][k] * inv[k];
        // d(1/p) = −p' / p²
        let inv_d = -(d[k][k] * inv[k] * inv[k]);
        for i in k + 1..NO {
            // the multiplier f = M[i][k] / M[k][k], to first order
            let fv = v[i][k] * inv[k];
            let fd = d[i][k] * inv[k] + v[i][k] * inv_d;
            for j in k + 1..NO {
                v[i][j] -= fv * v[k][j];
                d[i][j] -= fv * d[k][j] + fd * v[k][j];
            }
            bv[i] -= fv * bv[k];
            bd[i] -= fv * bd[k] + fd * bv[k];
        }
    }
    let mut xv = [T::zero(); NO];
    let mut xd = [T::zero(); NO];
    for i in (0..NO).rev() {
        let (mut sv, mut sd) = (bv[i], bd[i]);
        for j in i + 1..NO {
            sv -= v[i][j] * xv[j];
            sd -= v[i][j] * xd[j] + d[i][j] * xv[j];
        }
        xv[i] = sv * inv[i];
        xd[i] = (sd - d[i][i] * xv[i]) * inv[i];
    }
    (xv, xd, det, det_rate)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// M(s) = M₀ + sM₁ and r(s) = r₀ + s r₁ in closed form; x(s) = M(s)⁻¹ r(s) is
    /// checked against x₀ and against the derivative from a central difference
    /// (step 1e-5: truncation ~1e-10, rounding ~1e-11 at these sizes), with a first
    /// column that forces every pivot choice to swap.
    fn system() -> FirstOrderSystem<f64, 4> {
        let m0 = [
            [0.1, 2.0, -1.0, 0.5],
            [-3.0, 0.2, 1.0, 1.0],
            [0.5, -1.0, 4.0, -2.0],
            [7.0, 1.0, 0.3, 2.0],
        ];
        let m1 = [
            [1.0, 0.5, 0.0, -0.2],
            [0.3, -1.0, 2.0, 0.0],
            [0.0, 0.7, -0.5, 1.0],
            [-1.0, 0.0, 0.4, 0.6],
        ];
        (m0, m1, [1.0, -2.0, 0.5, 3.0], [0.2, 0.0, -1.0, 0.4])
    }

    fn exact(s: f64) -> [f64; 4] {
        let (m0, m1, r0, r1) = system();
        let m = nalgebra::Matrix4::from_fn(|i, j| m0[i][j] + s * m1[i][j]);
        let r = nalgebra::Vector4::from_fn(|i, _| r0[i] + s * r1[i]);
        let x = m.lu().solve(&r).unwrap();
        [x[0], x[1], x[2], x[3]]
    }

    #[test]
    fn value_derivative_and_determinant_match_a_dense_solve() {
        let (m0, m1, r0, r1) = system();
        let (x0, x1, det) = solve_first_order(m0, m1, r0, r1);
        let want = exact(0.0);
        let (hi, lo) = (exact(1e-5), exact(-1e-5));
        for i in 0..4 {
            assert!((x0[i] - want[i]).abs() < 1e-13, "x0[{i}]");
            let fd = (hi[i] - lo[i]) / 2e-5;
            assert!((x1[i] - fd).abs() < 1e-8, "x1[{i}]: {} vs {fd}", x1[i]);
        }
        let det_want = nalgebra::Matrix4::from_fn(|i, j| m0[i][j]).determinant();
        assert!(
            (det - det_want).abs() < 1e-12 * det_want.abs(),
            "{det} vs {det_want}"
        );
        // the pivots' log rate is d ln det M(s)/ds (central difference as above)
        let (.., rate) = solve_first_order_with_det_rate(m0, m1, r0, r1);
        let det_at =
            |s: f64| nalgebra::Matrix4::from_fn(|i, j| m0[i][j] + s * m1[i][j]).determinant();
        let fd = (det_at(1e-5) - det_at(-1e-5)) / 2e-5 / det_want;
        assert!((rate - fd).abs() < 1e-8, "{rate} vs {fd}");
    }

    #[test]
    fn lanes_solve_each_lane_as_the_scalar_does() {
        let (m0, m1, r0, r1) = system();
        // lane l scales row l mod 4 of M₀ down, so the lanes pivot differently
        let lanes = |m: [[f64; 4]; 4], sc: bool| -> [[Lanes; 4]; 4] {
            std::array::from_fn(|i| {
                std::array::from_fn(|j| {
                    Lanes(std::array::from_fn(|l| {
                        m[i][j] * if sc && i == l % 4 { 1e-3 } else { 1.0 }
                    }))
                })
            })
        };
        let vec = |r: [f64; 4]| -> [Lanes; 4] { r.map(Lanes::splat) };
        let (x0, x1, det) = solve_first_order(lanes(m0, true), lanes(m1, false), vec(r0), vec(r1));
        for l in 0..LANES {
            let mut m0l = m0;
            m0l[l % 4] = m0l[l % 4].map(|x| x * 1e-3);
            let (s0, s1, sd) = solve_first_order(m0l, m1, r0, r1);
            for i in 0..4 {
                assert_eq!(x0[i].0[l], s0[i], "lane {l} x0[{i}]");
                assert_eq!(x1[i].0[l], s1[i], "lane {l} x1[{i}]");
            }
            assert_eq!(det.0[l], sd, "lane {l} det");
        }
    }
}

//! Several real instants at once: a [`Field`] whose every operation acts lane by lane.
//!
//! The decoupling runs the same branch-free jet arithmetic at every grid sample,
//! so evaluating [`LANES`] samples in the lanes of one value lets the compiler emit
//! vector instructions and shares the loop and plan overhead of the rows recursion
//! among them. The lane count is the target's vector width: four (two SSE2 or one
//! AVX2 register per operation), eight where AVX-512 is enabled (one register; on
//! this project's AVX-512 machine the decoupling + roots stage went from 0.65 to
//! 0.58 ms with eight, while an AVX2 build on the same machine gained nothing from
//! eight over four). Only
//! what that recursion needs is meaningful here: the per-lane arithmetic and
//! `tanh`. The scalar queries of [`Field`] (`magnitude`, `re`, …) answer for the
//! whole value (the largest lane, lane 0) and are not used to branch on a lane:
//! the pivoting solve that follows is done lane by lane in `f64`.
//!
//! Written by hand: `std::simd` is nightly-only, and the crates that wrap it for
//! stable (wide, …) would add a dependency for a dozen element-wise loops that
//! LLVM vectorises as written.

use super::jet::Field;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// The number of lanes of [`Lanes`]: one AVX-512 register of `f64`s where the build
/// has it (`target-cpu=native` on such a machine), else one AVX2 register's.
#[cfg(target_feature = "avx512f")]
pub const LANES: usize = 8;
/// The number of lanes of [`Lanes`]: one AVX2 register of `f64`s (two SSE2 ones).
#[cfg(not(target_feature = "avx512f"))]
pub const LANES: usize = 4;

/// [`LANES`] `f64`s operated on element-wise, aligned to a vector register.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(target_feature = "avx512f", repr(C, align(64)))]
#[cfg_attr(not(target_feature = "avx512f"), repr(C, align(32)))]
pub struct Lanes(pub [f64; LANES]);

impl Lanes {
    #[inline(always)]
    pub fn splat(x: f64) -> Self {
        Self([x; LANES])
    }

    #[inline(always)]
    fn map2(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        Self(std::array::from_fn(|i| f(self.0[i], o.0[i])))
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $atr:ident, $af:ident, $op:tt) => {
        impl $tr for Lanes {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                self.map2(o, |a, b| a $op b)
            }
        }
        impl $atr for Lanes {
            #[inline(always)]
            fn $af(&mut self, o: Self) {
                *self = self.map2(o, |a, b| a $op b);
            }
        }
    };
}

lane_op!(Add, add, AddAssign, add_assign, +);
lane_op!(Sub, sub, SubAssign, sub_assign, -);
lane_op!(Mul, mul, MulAssign, mul_assign, *);

impl Div for Lanes {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        self.map2(o, |a, b| a / b)
    }
}

impl Neg for Lanes {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self(self.0.map(|a| -a))
    }
}

impl Field for Lanes {
    #[inline(always)]
    fn zero() -> Self {
        Self::splat(0.0)
    }
    #[inline(always)]
    fn one() -> Self {
        Self::splat(1.0)
    }
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        Self::splat(x)
    }
    fn tanh(self) -> Self {
        Self(self.0.map(f64::tanh))
    }
    /// The largest lane's |x|.
    fn magnitude(self) -> f64 {
        self.0.iter().fold(0.0f64, |m, x| m.max(x.abs()))
    }
    /// The largest lane's x².
    fn norm_sqr(self) -> f64 {
        self.0.iter().fold(0.0f64, |m, x| m.max(x * x))
    }
    /// Every lane finite.
    fn is_finite(self) -> bool {
        self.0.iter().all(|x| x.is_finite())
    }
    /// Lane 0.
    fn re(self) -> f64 {
        self.0[0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Jet;

    /// Lane i of a jet expression over [`Lanes`] is the same expression over `f64`
    /// at lane i's input, bit for bit (the same operations in the same order).
    #[test]
    fn every_lane_is_the_scalar_computation() {
        let t: [f64; LANES] = std::array::from_fn(|i| [0.3, 1.7, -2.5, 40.0][i % 4] + i as f64);
        let f = |x: Jet<f64, 5>| (x * x - Jet::constant(3.0)) / (x + Jet::constant(10.0));
        let g = |x: Jet<Lanes, 5>| {
            (x * x - Jet::constant(Lanes::splat(3.0))) / (x + Jet::constant(Lanes::splat(10.0)))
        };
        let lanes = g(Jet::variable(Lanes(t))).tanh();
        for (i, &ti) in t.iter().enumerate() {
            let scalar = f(Jet::variable(ti)).tanh();
            for k in 0..5 {
                assert_eq!(lanes.c[k].0[i], scalar.c[k], "lane {i}, order {k}");
            }
        }
    }
}

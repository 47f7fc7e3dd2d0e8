//! Structural zeros: A(t) evaluated once over a two-valued field that only knows
//! whether a quantity is identically zero by construction.
//!
//! The decoupling multiplies jets of A's entries thousands of times per recompute;
//! most entries are structurally zero (θ' = q has a single term) or constant (−g),
//! and which ones depends on the scenario (a derivative left out is zero, a
//! polynomial of degree 0 is constant). Running the same [`LinearModel::a_jet`]
//! construction on [`Shape`] finds them exactly, with no second copy of the
//! equations and no numerical probing: an entry is `Zero` only if every operation
//! that built it had a structurally zero operand, so its value is 0 at every t.
//!
//! [`LinearModel::a_jet`]: super::LinearModel::a_jet

use super::jet::Field;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// Identically zero by construction, or possibly not.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    Zero,
    Nonzero,
}

impl Shape {
    fn or(self, o: Self) -> Self {
        if self == Shape::Zero && o == Shape::Zero {
            Shape::Zero
        } else {
            Shape::Nonzero
        }
    }

    fn and(self, o: Self) -> Self {
        if self == Shape::Zero || o == Shape::Zero {
            Shape::Zero
        } else {
            Shape::Nonzero
        }
    }
}

impl Add for Shape {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        self.or(o)
    }
}

impl Sub for Shape {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        self.or(o)
    }
}

impl Mul for Shape {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        self.and(o)
    }
}

impl Div for Shape {
    type Output = Self;
    /// 0/x is zero; x/0 is not (it is not finite), so only the numerator decides.
    fn div(self, _o: Self) -> Self {
        self
    }
}

impl Neg for Shape {
    type Output = Self;
    fn neg(self) -> Self {
        self
    }
}

impl AddAssign for Shape {
    fn add_assign(&mut self, o: Self) {
        *self = self.or(o);
    }
}

impl SubAssign for Shape {
    fn sub_assign(&mut self, o: Self) {
        *self = self.or(o);
    }
}

impl MulAssign for Shape {
    fn mul_assign(&mut self, o: Self) {
        *self = self.and(o);
    }
}

impl Field for Shape {
    fn zero() -> Self {
        Shape::Zero
    }
    fn one() -> Self {
        Shape::Nonzero
    }
    fn from_f64(x: f64) -> Self {
        if x == 0.0 {
            Shape::Zero
        } else {
            Shape::Nonzero
        }
    }
    fn tanh(self) -> Self {
        self
    }
    fn magnitude(self) -> f64 {
        match self {
            Shape::Zero => 0.0,
            Shape::Nonzero => 1.0,
        }
    }
    fn norm_sqr(self) -> f64 {
        self.magnitude()
    }
    fn is_finite(self) -> bool {
        true
    }
    fn re(self) -> f64 {
        self.magnitude()
    }
}

/// Per entry of the 4×4 A(t): not identically zero, and not constant in t.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sparsity {
    pub nonzero: [[bool; 4]; 4],
    pub varying: [[bool; 4]; 4],
}

impl super::LinearModel {
    /// Which entries of A(t) can be nonzero and which can vary, from the construction.
    pub fn sparsity(&self) -> Sparsity {
        let a = self.a_jet::<Shape, 2>(Shape::Nonzero);
        Sparsity {
            nonzero: std::array::from_fn(|i| {
                std::array::from_fn(|j| a[i][j].c.contains(&Shape::Nonzero))
            }),
            varying: std::array::from_fn(|i| {
                std::array::from_fn(|j| a[i][j].c[1] == Shape::Nonzero)
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::model::{Derivative as D, Derivatives, Dof, LinearModel, Rational, VelocityLaw};

    fn model(dof: Dof, law: VelocityLaw) -> LinearModel {
        let mut derivatives = Derivatives::default();
        derivatives.set(D::Xu, Rational::constant(-0.2));
        derivatives.set(D::Zw, Rational::polynomial(vec![-0.1, -0.004]));
        derivatives.set(D::Mu, Rational::polynomial(vec![0.015, -1e-4]));
        derivatives.set(D::Mq, Rational::polynomial(vec![-0.1, -0.0034]));
        LinearModel {
            dof,
            g: 32.2,
            law,
            derivatives,
        }
    }

    #[test]
    fn sparsity_agrees_with_values_at_random_times() {
        let law = VelocityLaw::Hyperbolic {
            v0: 0.0,
            v1: 150.0,
            t_half: 10.0,
        };
        for dof in [Dof::Two, Dof::Three] {
            let m = model(dof, law.clone());
            let s = m.sparsity();
            for t in [0.3, 4.7, 31.0] {
                let a = m.a_jet::<f64, 3>(t);
                for i in 0..4 {
                    for j in 0..4 {
                        let nz = a[i][j].c.iter().any(|&x| x != 0.0);
                        let var = a[i][j].c[1..].iter().any(|&x| x != 0.0);
                        // structural zeros are exact zeros; numerically nonzero is
                        // structurally nonzero (and the same for varying)
                        assert_eq!(s.nonzero[i][j], nz, "{dof:?} ({i},{j}) t={t}");
                        assert_eq!(s.varying[i][j], var, "{dof:?} ({i},{j}) t={t}");
                    }
                }
            }
            // X_u constant, −g constant, θ' = q constant
            assert!(s.nonzero[0][0] && !s.varying[0][0]);
            assert!(s.nonzero[0][2] && !s.varying[0][2]);
            assert!(!s.nonzero[2][0] && s.nonzero[2][3] && !s.varying[2][3]);
        }
        // a constant schedule makes every entry constant
        let m = model(
            Dof::Three,
            VelocityLaw::Linear {
                v0: 50.0,
                accel: 0.0,
            },
        );
        let s = m.sparsity();
        assert!(s.varying.iter().flatten().all(|&v| !v));
        // 3-DOF: w' = … + V q is there; M_w left out is zero
        assert!(s.nonzero[1][3] && !s.nonzero[3][1]);
    }
}

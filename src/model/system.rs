//! The linearised longitudinal equations as x' = A(t) x.
//!
//! State x = (u, w, θ, q) in ft/s, ft/s, rad, rad/s (paper Eq. 3.2):
//!
//! ```text
//! u' = X_u u + X_w w − g θ
//! w' = Z_u u + Z_w w + V q
//! θ' = q
//! q' = M_u u + M_w w + M_q q + M_ẇ w'
//! ```
//!
//! With two degrees of freedom (Eq. 4.15) the plunge decouples: w' = Z_w w, and
//! Z_u, M_w, X_w, M_ẇ and the V q coupling play no part.

use super::derivatives::{Derivative as D, Derivatives};
use super::jet::{Field, Jet};
use super::schedule::VelocityLaw;

pub const STATE_NAMES: [&str; 4] = ["u", "w", "theta", "q"];
pub const U: usize = 0;
pub const W: usize = 1;
pub const THETA: usize = 2;
pub const Q: usize = 3;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dof {
    Two,
    Three,
}

impl Dof {
    pub fn number(self) -> u32 {
        match self {
            Dof::Two => 2,
            Dof::Three => 3,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Output {
    U,
    W,
    Theta,
}

impl Output {
    pub fn name(self) -> &'static str {
        match self {
            Output::U => "u",
            Output::W => "w",
            Output::Theta => "theta",
        }
    }

    pub fn state_index(self) -> usize {
        match self {
            Output::U => U,
            Output::W => W,
            Output::Theta => THETA,
        }
    }

    pub fn unit(self) -> &'static str {
        match self {
            Output::U | Output::W => "ft/s",
            Output::Theta => "rad",
        }
    }
}

/// Everything that defines A(t).
#[derive(Clone, Debug, PartialEq)]
pub struct LinearModel {
    pub dof: Dof,
    pub g: f64,
    pub law: VelocityLaw,
    pub derivatives: Derivatives,
}

/// A(t) restricted to the states coupled with the output, entries as jets.
pub type JetMatrix<T, const N: usize> = [[Jet<T, N>; 4]; 4];

impl LinearModel {
    /// The states whose equations couple with `output`: the scalar equation's order
    /// is their number (2-DOF u, θ: 3; 2-DOF w: 1; 3-DOF: 4).
    pub fn subsystem(&self, output: Output) -> &'static [usize] {
        match (self.dof, output) {
            (Dof::Two, Output::W) => &[W],
            (Dof::Two, _) => &[U, THETA, Q],
            (Dof::Three, _) => &[U, W, THETA, Q],
        }
    }

    pub fn order(&self, output: Output) -> usize {
        self.subsystem(output).len()
    }

    /// The full 4×4 A(t) as jets (orders 0 … N − 1 exact).
    #[inline]
    pub fn a_jet<T: Field, const N: usize>(&self, t: T) -> JetMatrix<T, N> {
        let mut a = [[Jet::zero(); 4]; 4];
        self.a_jet_into(t, &mut a);
        a
    }

    /// [`Self::a_jet`] into a caller's matrix, which must be zero on entry (the
    /// structurally zero entries are not written): the hot path of the decoupling,
    /// which would otherwise zero and copy the matrix twice. Every call assigns the
    /// same entries (which depend on the model only), each before it is read, so a
    /// matrix it has filled can be passed again without zeroing.
    #[inline]
    pub fn a_jet_into<T: Field, const N: usize>(&self, t: T, a: &mut JetMatrix<T, N>) {
        let v = self.law.eval_time::<T, N>(t);
        let d = |k: D| self.derivatives.get(k).eval(&v);
        a[U][U] = d(D::Xu);
        a[U][THETA] = Jet::constant(T::from_f64(-self.g));
        a[THETA][Q] = Jet::constant(T::one());
        a[W][W] = d(D::Zw);
        match self.dof {
            Dof::Two => {
                a[Q][U] = d(D::Mu);
                a[Q][Q] = d(D::Mq);
            }
            Dof::Three => {
                a[U][W] = d(D::Xw);
                a[W][U] = d(D::Zu);
                a[W][Q] = v;
                a[Q][U] = d(D::Mu);
                a[Q][W] = d(D::Mw);
                a[Q][Q] = d(D::Mq);
                // the ẇ terms: skipped when M_ẇ is identically zero (most scenarios)
                if !self.derivatives.get(D::Mwdot).is_zero() {
                    let mwd = d(D::Mwdot);
                    let (zu, zw) = (a[W][U], a[W][W]);
                    a[Q][U] += mwd * zu;
                    a[Q][W] += mwd * zw;
                    a[Q][Q] += mwd * v;
                }
            }
        }
    }

    /// The complex times with lo ≤ Im t ≤ hi where A(t) may have a pole: those of
    /// V(t) (the tanh law's), and those where V(t) is a zero of a derivative's
    /// denominator. A candidate may be no pole at all (a zero cancels it, or the
    /// derivative does not reach the output's equation): the complex turning points'
    /// census measures each.
    pub fn complex_pole_candidates(&self, lo: f64, hi: f64) -> Vec<num_complex::Complex64> {
        let mut out = self.law.complex_poles(lo, hi);
        for d in D::ALL {
            let r = self.derivatives.get(d);
            if r.is_zero() {
                continue;
            }
            for v in r.denominator_roots() {
                out.extend(self.law.times_of(v, lo, hi));
            }
        }
        out
    }

    /// A(t) values only, for the integrator's right-hand side: the same
    /// construction on one-term jets. (Inlined into the right-hand side: returned,
    /// the matrix went through memory twice a stage.)
    #[inline]
    pub fn a_value(&self, t: f64) -> [[f64; 4]; 4] {
        let a = self.a_jet::<f64, 1>(t);
        std::array::from_fn(|i| std::array::from_fn(|j| a[i][j].value()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Rational;

    #[test]
    fn jet_and_value_agree() {
        let mut derivatives = Derivatives::default();
        derivatives.set(D::Xu, Rational::constant(-0.2));
        derivatives.set(D::Zw, Rational::polynomial(vec![-0.1, -0.004]));
        derivatives.set(
            D::Zu,
            Rational {
                num: vec![0.0, -0.25],
                den: vec![10.0, 1.0],
            },
        );
        derivatives.set(D::Mwdot, Rational::constant(-0.001));
        let m = LinearModel {
            dof: Dof::Three,
            g: 32.2,
            law: VelocityLaw::Hyperbolic {
                v0: 0.0,
                v1: 150.0,
                t_half: 10.0,
            },
            derivatives,
        };
        // entries against the equations in the module doc, by hand at t = 4 s
        let av = m.a_value(4.0);
        let v = 600.0 / 14.0;
        let zu = -0.25 * v / (10.0 + v);
        let zw = -0.1 - 0.004 * v;
        assert!((av[U][U] + 0.2).abs() < 1e-15);
        assert!((av[U][W] - 0.0).abs() < 1e-15, "X_w left out is zero");
        assert!((av[W][U] - zu).abs() < 1e-14);
        assert!(
            (av[Q][U] - (-0.001 * zu)).abs() < 1e-15,
            "M_u = 0 plus M_ẇ Z_u"
        );
        assert!((av[Q][W] - (-0.001 * zw)).abs() < 1e-15);
        assert!(
            (av[Q][Q] - (-0.001 * v)).abs() < 1e-14,
            "M_q = 0 plus M_ẇ V"
        );
        // the jet's first derivative of Z_u: −0.25·10 V'/(10+V)², V' = 1500/(10+t)²
        let aj = m.a_jet::<f64, 3>(4.0);
        let v1 = 1500.0 / 196.0;
        assert!((aj[W][U].derivative(1) - (-2.5 * v1 / (10.0 + v).powi(2))).abs() < 1e-14);
        // w' = … + V q with V = 150·4/14
        assert!((av[W][Q] - 600.0 / 14.0).abs() < 1e-12);
    }
}

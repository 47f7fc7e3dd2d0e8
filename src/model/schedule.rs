//! Velocity schedules V(t): the trim velocity through the transition.

use super::jet::{Field, Jet};

#[derive(Clone, Debug, PartialEq)]
pub enum VelocityLaw {
    /// V = v0 + (v1 − v0) t/(t_half + t) — the paper's 150 t/(10 + t).
    Hyperbolic { v0: f64, v1: f64, t_half: f64 },
    /// V = v0 + accel · t.
    Linear { v0: f64, accel: f64 },
    /// V = v0 + (v1 − v0) tanh(t / t_scale).
    Tanh { v0: f64, v1: f64, t_scale: f64 },
}

impl VelocityLaw {
    pub fn name(&self) -> &'static str {
        match self {
            VelocityLaw::Hyperbolic { .. } => "hyperbolic",
            VelocityLaw::Linear { .. } => "linear",
            VelocityLaw::Tanh { .. } => "tanh",
        }
    }

    /// V(t) as a jet in t.
    pub fn eval<T: Field, const N: usize>(&self, t: &Jet<T, N>) -> Jet<T, N> {
        match *self {
            VelocityLaw::Hyperbolic { v0, v1, t_half } => {
                let mut den = *t;
                den.c[0] += T::from_f64(t_half);
                let mut v = (*t / den).scale(T::from_f64(v1 - v0));
                v.c[0] += T::from_f64(v0);
                v
            }
            VelocityLaw::Linear { v0, accel } => {
                let mut v = t.scale(T::from_f64(accel));
                v.c[0] += T::from_f64(v0);
                v
            }
            VelocityLaw::Tanh { v0, v1, t_scale } => {
                let mut v = t
                    .scale(T::from_f64(1.0 / t_scale))
                    .tanh()
                    .scale(T::from_f64(v1 - v0));
                v.c[0] += T::from_f64(v0);
                v
            }
        }
    }

    /// V as a jet in the independent variable itself, at t: the same as
    /// `eval(&Jet::variable(t))`, with the hyperbolic law's Taylor coefficients in
    /// closed form (V = v1 − (v1 − v0) t_half / (t + t_half), and 1/x has the
    /// coefficients (−1)^k / x^{k+1}) instead of a jet division — it runs at every
    /// sample and quadrature node.
    #[inline]
    pub fn eval_time<T: Field, const N: usize>(&self, t: T) -> Jet<T, N> {
        match *self {
            VelocityLaw::Hyperbolic { v0, v1, t_half } => {
                let s = T::one() / (t + T::from_f64(t_half));
                let mut c = [T::zero(); N];
                // −(v1 − v0) t_half (−s)^k s
                let mut term = s * T::from_f64(-(v1 - v0) * t_half);
                for ck in c.iter_mut() {
                    *ck = term;
                    term *= -s;
                }
                c[0] += T::from_f64(v1);
                Jet { c }
            }
            _ => self.eval(&Jet::variable(t)),
        }
    }

    pub fn eval_f64(&self, t: f64) -> f64 {
        match *self {
            VelocityLaw::Hyperbolic { v0, v1, t_half } => v0 + (v1 - v0) * t / (t_half + t),
            VelocityLaw::Linear { v0, accel } => v0 + accel * t,
            VelocityLaw::Tanh { v0, v1, t_scale } => v0 + (v1 - v0) * (t / t_scale).tanh(),
        }
    }

    /// The time where the formula itself is singular, if any (t = −t_half).
    pub fn pole(&self) -> Option<f64> {
        match *self {
            VelocityLaw::Hyperbolic { t_half, .. } => Some(-t_half),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hyperbolic_derivatives_are_exact() {
        // V = 150 t/(10+t): V' = 1500/(10+t)^2, V'' = −3000/(10+t)^3
        let law = VelocityLaw::Hyperbolic {
            v0: 0.0,
            v1: 150.0,
            t_half: 10.0,
        };
        let v = law.eval(&Jet::<f64, 4>::variable(5.0));
        assert!((v.value() - 50.0).abs() < 1e-13);
        assert!((v.derivative(1) - 1500.0 / 225.0).abs() < 1e-12);
        assert!((v.derivative(2) + 3000.0 / 3375.0).abs() < 1e-12);
    }

    #[test]
    fn closed_form_in_time_equals_the_jet_construction() {
        for law in [
            VelocityLaw::Hyperbolic {
                v0: 12.0,
                v1: 150.0,
                t_half: 10.0,
            },
            VelocityLaw::Linear {
                v0: 5.0,
                accel: 2.5,
            },
        ] {
            for t in [0.0, 3.7, 41.0] {
                let a = law.eval_time::<f64, 6>(t);
                let b = law.eval(&Jet::<f64, 6>::variable(t));
                for k in 0..6 {
                    assert!(
                        (a.c[k] - b.c[k]).abs() <= 1e-14 * b.c[k].abs().max(1e-3),
                        "{law:?} t={t} k={k}: {} vs {}",
                        a.c[k],
                        b.c[k]
                    );
                }
            }
        }
    }

    #[test]
    fn tanh_law_value() {
        let law = VelocityLaw::Tanh {
            v0: 10.0,
            v1: 110.0,
            t_scale: 20.0,
        };
        let v = law.eval(&Jet::<f64, 3>::variable(7.0));
        assert!((v.value() - law.eval_f64(7.0)).abs() < 1e-12);
        let s = 1.0 - (0.35f64).tanh().powi(2);
        assert!((v.derivative(1) - 100.0 * s / 20.0).abs() < 1e-12);
    }
}

//! Velocity schedules V(t): the trim velocity through the transition.

use super::jet::{Field, Jet};
use num_complex::Complex64 as C64;
use std::f64::consts::PI;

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

    /// The poles of V(t) off the real axis with lo ≤ Im t ≤ hi (0 < lo): the tanh
    /// law's, at t = iπ t_scale (k + ½).
    pub fn complex_poles(&self, lo: f64, hi: f64) -> Vec<C64> {
        match *self {
            VelocityLaw::Tanh { t_scale, .. } => {
                // cosh is even: a negative t_scale (a decelerating law) has the same
                let period = PI * t_scale.abs();
                periodic(C64::new(0.0, 0.5 * period), period, lo, hi)
            }
            _ => Vec::new(),
        }
    }

    /// Every complex t with lo ≤ Im t ≤ hi where V(t) = v (the tanh law repeats with
    /// period iπ t_scale).
    pub fn times_of(&self, v: C64, lo: f64, hi: f64) -> Vec<C64> {
        let t = match *self {
            VelocityLaw::Hyperbolic { v0, v1, t_half } => t_half * (v - v0) / (v1 - v),
            VelocityLaw::Linear { v0, accel } => (v - v0) / accel,
            VelocityLaw::Tanh { v0, v1, t_scale } => {
                let base = t_scale * ((v - v0) / (v1 - v0)).atanh();
                return if base.re.is_finite() && base.im.is_finite() {
                    periodic(base, PI * t_scale.abs(), lo, hi)
                } else {
                    Vec::new()
                };
            }
        };
        if t.re.is_finite() && t.im.is_finite() && (lo..=hi).contains(&t.im) {
            vec![t]
        } else {
            Vec::new()
        }
    }
}

/// z + i·period·k for every integer k with lo ≤ Im ≤ hi (period > 0).
fn periodic(z: C64, period: f64, lo: f64, hi: f64) -> Vec<C64> {
    if !(period > 0.0) {
        return Vec::new();
    }
    let first = ((lo - z.im) / period).ceil();
    let last = ((hi - z.im) / period).floor();
    if !(first.is_finite() && last.is_finite()) || last - first > 1e3 {
        return Vec::new();
    }
    (first as i64..=last as i64)
        .map(|k| C64::new(z.re, z.im + period * k as f64))
        .collect()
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

    /// One law of each kind (the tanh law's t_scale short enough for two of its
    /// poles to lie below Im t = 3).
    fn laws() -> [VelocityLaw; 3] {
        [
            VelocityLaw::Hyperbolic {
                v0: 12.0,
                v1: 150.0,
                t_half: 10.0,
            },
            VelocityLaw::Linear {
                v0: 5.0,
                accel: 2.5,
            },
            VelocityLaw::Tanh {
                v0: 5.0,
                v1: 150.0,
                t_scale: 0.4,
            },
        ]
    }

    #[test]
    fn closed_form_in_time_equals_the_jet_construction() {
        for law in &laws() {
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

    /// The inverse against the law itself, and the tanh law's poles where
    /// cosh(t / t_scale) vanishes.
    #[test]
    fn times_of_a_velocity_are_where_the_law_takes_it() {
        let laws = laws();
        let v = C64::new(-10.0, 3.0);
        for law in &laws {
            let ts = law.times_of(v, 0.0, 3.0);
            assert!(!ts.is_empty(), "{law:?}");
            for t in ts {
                let back = law.eval::<C64, 1>(&Jet::variable(t)).value();
                assert!((back - v).norm() < 1e-10, "{law:?} at {t}: {back}");
                assert!((0.0..=3.0).contains(&t.im));
            }
        }
        // the tanh law takes v again every iπ·0.4 = 1.257i: two or three times here
        let ts = laws[2].times_of(v, 0.0, 3.0);
        assert!(ts.len() >= 2, "{ts:?}");
        for pair in ts.windows(2) {
            assert!((pair[1] - pair[0] - C64::new(0.0, PI * 0.4)).norm() < 1e-12);
        }
        let poles = laws[2].complex_poles(0.01, 3.0);
        assert_eq!(poles.len(), 2, "{poles:?}");
        for p in poles {
            assert!(
                (p.re).abs() < 1e-15 && ((p / 0.4).cosh()).norm() < 1e-12,
                "{p}"
            );
        }
        assert!(laws[0].complex_poles(0.01, 3.0).is_empty());
        let reversed = VelocityLaw::Tanh {
            v0: 150.0,
            v1: 5.0,
            t_scale: -0.4,
        };
        assert_eq!(
            reversed.complex_poles(0.01, 3.0),
            laws[2].complex_poles(0.01, 3.0)
        );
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

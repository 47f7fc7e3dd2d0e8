//! Stability derivatives as rational functions of the trim velocity V.

use super::jet::{Field, Jet};

/// value(V) = (num[0] + num[1] V + …) / (den[0] + den[1] V + …).
#[derive(Clone, Debug, PartialEq)]
pub struct Rational {
    pub num: Vec<f64>,
    pub den: Vec<f64>,
}

impl Rational {
    pub fn zero() -> Self {
        Self::polynomial(vec![0.0])
    }

    pub fn constant(c: f64) -> Self {
        Self::polynomial(vec![c])
    }

    pub fn polynomial(num: Vec<f64>) -> Self {
        Self {
            num,
            den: vec![1.0],
        }
    }

    /// True when the function is identically zero (its numerator is all zeros).
    pub fn is_zero(&self) -> bool {
        self.num.iter().all(|&c| c == 0.0)
    }

    fn has_unit_denominator(&self) -> bool {
        self.den.len() == 1 && self.den[0] == 1.0
    }

    /// Horner's rule on jets, starting from the two leading coefficients with a
    /// scaling (a constant times V costs N operations, not a full convolution).
    #[inline(always)]
    fn horner<T: Field, const N: usize>(coeffs: &[f64], v: &Jet<T, N>) -> Jet<T, N> {
        match coeffs {
            [] => Jet::zero(),
            [c0] => Jet::constant(T::from_f64(*c0)),
            [low @ .., c1, c2] => {
                let mut acc = v.scale(T::from_f64(*c2));
                acc.c[0] += T::from_f64(*c1);
                for &c in low.iter().rev() {
                    acc = acc.mul_jet(v);
                    acc.c[0] += T::from_f64(c);
                }
                acc
            }
        }
    }

    /// The function of V(t) as a jet in t. Inlined into A(t)'s construction: as a
    /// call, its jet came back through memory in 8-byte stores read as 16-byte
    /// loads, a store-forwarding stall per entry that cost a third of the rows'
    /// time (perf).
    #[inline(always)]
    pub fn eval<T: Field, const N: usize>(&self, v: &Jet<T, N>) -> Jet<T, N> {
        if self.num.len() == 1 && self.has_unit_denominator() {
            return Jet::constant(T::from_f64(self.num[0]));
        }
        let n = Self::horner(&self.num, v);
        if self.has_unit_denominator() {
            n
        } else {
            n / Self::horner(&self.den, v)
        }
    }

    pub fn eval_f64(&self, v: f64) -> f64 {
        let p = |c: &[f64]| c.iter().rev().fold(0.0, |acc, &x| acc * v + x);
        p(&self.num) / p(&self.den)
    }

    /// The denominator polynomial at V.
    pub fn denominator_f64(&self, v: f64) -> f64 {
        self.den.iter().rev().fold(0.0, |acc, &x| acc * v + x)
    }

    /// The zeros of the denominator in V (complex), from its companion matrix:
    /// where the function may have poles (nalgebra's real Schur form; the degree is
    /// that of the file's `den`, trailing zeros dropped).
    pub fn denominator_roots(&self) -> Vec<num_complex::Complex64> {
        let Some(top) = self.den.iter().rposition(|&c| c != 0.0) else {
            return Vec::new();
        };
        if top == 0 {
            return Vec::new();
        }
        let lead = self.den[top];
        let companion = nalgebra::DMatrix::<f64>::from_fn(top, top, |i, j| {
            if i + 1 == j {
                1.0
            } else if i == top - 1 {
                -self.den[j] / lead
            } else {
                0.0
            }
        });
        companion.complex_eigenvalues().iter().copied().collect()
    }
}

/// The stability derivatives the scenario format knows, in file spelling.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Derivative {
    Xu,
    Xw,
    Zu,
    Zw,
    Mu,
    Mw,
    Mq,
    Mwdot,
}

impl Derivative {
    pub const ALL: [Derivative; 8] = [
        Derivative::Xu,
        Derivative::Xw,
        Derivative::Zu,
        Derivative::Zw,
        Derivative::Mu,
        Derivative::Mw,
        Derivative::Mq,
        Derivative::Mwdot,
    ];

    /// The key in the scenario file.
    pub fn key(self) -> &'static str {
        match self {
            Derivative::Xu => "X_u",
            Derivative::Xw => "X_w",
            Derivative::Zu => "Z_u",
            Derivative::Zw => "Z_w",
            Derivative::Mu => "M_u",
            Derivative::Mw => "M_w",
            Derivative::Mq => "M_q",
            Derivative::Mwdot => "M_wdot",
        }
    }

    /// The SI-free unit the paper's units imply (ft, s, rad), for labels and sliders.
    pub fn unit(self) -> &'static str {
        match self {
            Derivative::Xu | Derivative::Xw | Derivative::Zu | Derivative::Zw | Derivative::Mq => {
                "1/s"
            }
            Derivative::Mu | Derivative::Mw => "rad/(ft·s)",
            Derivative::Mwdot => "rad/ft",
        }
    }

    /// Whether the 2-DOF model (Eq. 4.15) uses it.
    pub fn used_in_two_dof(self) -> bool {
        matches!(
            self,
            Derivative::Xu | Derivative::Zw | Derivative::Mu | Derivative::Mq
        )
    }

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn from_key(key: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|d| d.key() == key)
    }
}

/// All eight derivatives; one left out of a scenario is identically zero.
#[derive(Clone, Debug, PartialEq)]
pub struct Derivatives {
    pub values: [Rational; 8],
}

impl Default for Derivatives {
    fn default() -> Self {
        Self {
            values: std::array::from_fn(|_| Rational::zero()),
        }
    }
}

impl Derivatives {
    pub fn get(&self, d: Derivative) -> &Rational {
        &self.values[d.index()]
    }

    pub fn get_mut(&mut self, d: Derivative) -> &mut Rational {
        &mut self.values[d.index()]
    }

    pub fn set(&mut self, d: Derivative, r: Rational) {
        self.values[d.index()] = r;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (V² + 2V + 5)(V − 3) · 2 = 2V³ − 2V² − 2V − 30 (with a trailing zero that
    /// must not count): roots −1 ± 2i and 3.
    #[test]
    fn denominator_roots_are_its_zeros() {
        let r = Rational {
            num: vec![1.0],
            den: vec![-30.0, -2.0, -2.0, 2.0, 0.0],
        };
        let mut roots = r.denominator_roots();
        roots.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
        let want = [
            num_complex::Complex64::new(-1.0, -2.0),
            num_complex::Complex64::new(-1.0, 2.0),
            num_complex::Complex64::new(3.0, 0.0),
        ];
        assert_eq!(roots.len(), 3);
        for (z, w) in roots.iter().zip(want) {
            assert!((z - w).norm() < 1e-12, "{z} vs {w}");
        }
        assert!(
            Rational::polynomial(vec![1.0, 2.0])
                .denominator_roots()
                .is_empty()
        );
    }

    #[test]
    fn rational_jet_matches_value_and_slope() {
        // Z_u of Table 1: −0.25 V/(10 + V)
        let r = Rational {
            num: vec![0.0, -0.25],
            den: vec![10.0, 1.0],
        };
        let v = Jet::<f64, 3>::variable(30.0);
        let j = r.eval(&v);
        assert!((j.value() - (-0.25 * 30.0 / 40.0)).abs() < 1e-15);
        // d/dV = −0.25·10/(10+V)^2
        assert!((j.derivative(1) - (-2.5 / 1600.0)).abs() < 1e-15);
        assert!((r.eval_f64(30.0) - j.value()).abs() < 1e-15);
    }
}

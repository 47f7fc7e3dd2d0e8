//! Truncated Taylor series ("jets") for exact time derivatives.
//!
//! The decoupled scalar equation needs A(t) and its time derivatives up to order n
//! (n ≤ 4), and the multiple-scales amplitude needs one more. Every coefficient is a
//! rational function of V(t), so forward-mode Taylor arithmetic gives all of them
//! exactly (to rounding) in one pass — no finite differences, no per-case formulas.
//!
//! A `Jet<T, N>` holds the normalised Taylor coefficients `c[k] = f^(k)(t0) / k!`
//! truncated after order `N − 1`. Written by hand rather than taken from a crate
//! because the hot path wants fixed-size arrays of a const length, truncated
//! division and `tanh`, over both `f64` and `Complex64` (the complex-turning-point
//! search evaluates the same decoupling at complex t); num-dual's fixed types stop at
//! third derivatives and its dynamic ones allocate.

use num_complex::Complex64;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// The scalar field a jet is built over: `f64` on the real time axis, `Complex64`
/// for continuation into complex t.
pub trait Field:
    Copy
    + PartialEq
    + std::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + Send
    + Sync
    + 'static
{
    fn zero() -> Self;
    fn one() -> Self;
    fn from_f64(x: f64) -> Self;
    fn tanh(self) -> Self;
    /// A size for pivoting and tolerance tests.
    fn magnitude(self) -> f64;
    /// |x|², without a square root.
    fn norm_sqr(self) -> f64;
    fn is_finite(self) -> bool;
    /// The real part (the value itself on the real axis).
    fn re(self) -> f64;
}

impl Field for f64 {
    #[inline]
    fn zero() -> Self {
        0.0
    }
    #[inline]
    fn one() -> Self {
        1.0
    }
    #[inline]
    fn from_f64(x: f64) -> Self {
        x
    }
    #[inline]
    fn tanh(self) -> Self {
        f64::tanh(self)
    }
    #[inline]
    fn magnitude(self) -> f64 {
        self.abs()
    }
    #[inline]
    fn norm_sqr(self) -> f64 {
        self * self
    }
    #[inline]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline]
    fn re(self) -> f64 {
        self
    }
}

impl Field for Complex64 {
    #[inline]
    fn zero() -> Self {
        Complex64::new(0.0, 0.0)
    }
    #[inline]
    fn one() -> Self {
        Complex64::new(1.0, 0.0)
    }
    #[inline]
    fn from_f64(x: f64) -> Self {
        Complex64::new(x, 0.0)
    }
    #[inline]
    fn tanh(self) -> Self {
        Complex64::tanh(self)
    }
    /// √(re² + im²): `norm()` calls `hypot`, several times slower, and guards
    /// against an overflow these magnitudes never reach.
    #[inline]
    fn magnitude(self) -> f64 {
        Complex64::norm_sqr(&self).sqrt()
    }
    #[inline]
    fn norm_sqr(self) -> f64 {
        Complex64::norm_sqr(&self)
    }
    #[inline]
    fn is_finite(self) -> bool {
        self.re.is_finite() && self.im.is_finite()
    }
    #[inline]
    fn re(self) -> f64 {
        self.re
    }
}

/// A truncated Taylor series in t: `c[k] = f^(k)(t0) / k!`, k = 0 … N − 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet<T: Field, const N: usize> {
    pub c: [T; N],
}

impl<T: Field, const N: usize> Jet<T, N> {
    #[inline]
    pub fn constant(x: T) -> Self {
        let mut c = [T::zero(); N];
        c[0] = x;
        Self { c }
    }

    #[inline]
    pub fn zero() -> Self {
        Self { c: [T::zero(); N] }
    }

    /// The independent variable itself at t0: t0 + (t − t0).
    #[inline]
    pub fn variable(t0: T) -> Self {
        let mut c = [T::zero(); N];
        c[0] = t0;
        if N > 1 {
            c[1] = T::one();
        }
        Self { c }
    }

    #[inline]
    pub fn value(&self) -> T {
        self.c[0]
    }

    /// The k-th derivative at t0 (k! · c[k]).
    pub fn derivative(&self, k: usize) -> T {
        let mut f = 1.0;
        for j in 2..=k {
            f *= j as f64;
        }
        self.c[k] * T::from_f64(f)
    }

    /// d/dt of the series; the top coefficient is unknown after differentiation and
    /// is set to zero (callers track the valid order).
    #[inline]
    pub fn diff(&self) -> Self {
        let mut c = [T::zero(); N];
        for k in 0..N - 1 {
            c[k] = self.c[k + 1] * T::from_f64((k + 1) as f64);
        }
        Self { c }
    }

    #[inline]
    pub fn scale(&self, s: T) -> Self {
        let mut c = self.c;
        for x in &mut c {
            *x *= s;
        }
        Self { c }
    }

    /// Truncated product, Cauchy convolution.
    #[inline]
    pub fn mul_jet(&self, o: &Self) -> Self {
        let mut c = [T::zero(); N];
        for i in 0..N {
            let a = self.c[i];
            for j in 0..N - i {
                c[i + j] += a * o.c[j];
            }
        }
        Self { c }
    }

    /// Product accumulated into `acc`, only for the orders below `M` (the caller
    /// knows the higher ones are not valid anyway). A constant factor costs `M` ops.
    #[inline(always)]
    pub fn mul_add_trunc<const M: usize>(&self, o: &Self, o_constant: bool, acc: &mut Self) {
        if o_constant {
            let b = o.c[0];
            for k in 0..M.min(N) {
                acc.c[k] += self.c[k] * b;
            }
            return;
        }
        for i in 0..M.min(N) {
            let a = self.c[i];
            for j in 0..M.min(N) - i {
                acc.c[i + j] += a * o.c[j];
            }
        }
    }

    /// Truncated quotient. The caller guarantees `o.value() != 0`; a zero divisor
    /// gives non-finite coefficients, which every consumer checks.
    #[inline]
    pub fn div_jet(&self, o: &Self) -> Self {
        let mut q = [T::zero(); N];
        let inv = T::one() / o.c[0];
        for k in 0..N {
            let mut s = self.c[k];
            for j in 1..=k {
                s -= o.c[j] * q[k - j];
            }
            q[k] = s * inv;
        }
        Self { c: q }
    }

    /// tanh by the recurrence of y' = (1 − y²) x'.
    pub fn tanh(&self) -> Self {
        let mut y = [T::zero(); N];
        let mut s = [T::zero(); N]; // s = 1 − y²
        y[0] = self.c[0].tanh();
        s[0] = T::one() - y[0] * y[0];
        for k in 1..N {
            let mut acc = T::zero();
            for j in 1..=k {
                acc += T::from_f64(j as f64) * self.c[j] * s[k - j];
            }
            y[k] = acc * T::from_f64(1.0 / k as f64);
            // s_k = −Σ_{j=0..k} y_j y_{k−j}
            let mut yy = T::zero();
            for j in 0..=k {
                yy += y[j] * y[k - j];
            }
            s[k] = -yy;
        }
        Self { c: y }
    }

    /// Evaluate the Taylor polynomial at t0 + dt.
    pub fn eval_at(&self, dt: T) -> T {
        let mut acc = T::zero();
        for k in (0..N).rev() {
            acc = acc * dt + self.c[k];
        }
        acc
    }

    pub fn is_finite(&self) -> bool {
        self.c.iter().all(|x| x.is_finite())
    }

    /// Converts to a shorter jet (keeping the low orders).
    pub fn truncate<const M: usize>(&self) -> Jet<T, M> {
        let mut c = [T::zero(); M];
        for (k, x) in c.iter_mut().enumerate().take(N.min(M)) {
            *x = self.c[k];
        }
        Jet { c }
    }
}

impl<T: Field, const N: usize> Add for Jet<T, N> {
    type Output = Self;
    #[inline]
    fn add(mut self, o: Self) -> Self {
        for k in 0..N {
            self.c[k] += o.c[k];
        }
        self
    }
}

impl<T: Field, const N: usize> Sub for Jet<T, N> {
    type Output = Self;
    #[inline]
    fn sub(mut self, o: Self) -> Self {
        for k in 0..N {
            self.c[k] -= o.c[k];
        }
        self
    }
}

impl<T: Field, const N: usize> Neg for Jet<T, N> {
    type Output = Self;
    #[inline]
    fn neg(mut self) -> Self {
        for k in 0..N {
            self.c[k] = -self.c[k];
        }
        self
    }
}

impl<T: Field, const N: usize> Mul for Jet<T, N> {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        self.mul_jet(&o)
    }
}

impl<T: Field, const N: usize> Div for Jet<T, N> {
    type Output = Self;
    #[inline]
    fn div(self, o: Self) -> Self {
        self.div_jet(&o)
    }
}

impl<T: Field, const N: usize> AddAssign for Jet<T, N> {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        for k in 0..N {
            self.c[k] += o.c[k];
        }
    }
}

impl<T: Field, const N: usize> SubAssign for Jet<T, N> {
    #[inline]
    fn sub_assign(&mut self, o: Self) {
        for k in 0..N {
            self.c[k] -= o.c[k];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    type J = Jet<f64, 6>;

    #[test]
    fn product_and_quotient_match_closed_form_derivatives() {
        // f = t^2 / (1 + t) at t0 = 0.7: derivatives from the closed form
        // f = t − 1 + 1/(1+t), f^(k) = (−1)^k k! / (1+t)^{k+1} for k ≥ 2.
        let t0 = 0.7;
        let t = J::variable(t0);
        let f = (t * t) / (J::constant(1.0) + t);
        assert!((f.value() - t0 * t0 / (1.0 + t0)).abs() < 1e-15);
        assert!((f.derivative(1) - (1.0 - 1.0 / (1.0 + t0).powi(2))).abs() < 1e-14);
        let mut fact = 1.0;
        for k in 2..6 {
            fact *= k as f64;
            let exact = (-1f64).powi(k as i32) * fact / (1.0 + t0).powi(k as i32 + 1);
            let got = f.derivative(k);
            assert!(
                (got - exact).abs() < 1e-12 * exact.abs().max(1.0),
                "k={k}: {got} vs {exact}"
            );
        }
    }

    #[test]
    fn tanh_derivatives_match_closed_form() {
        // d/dx tanh = sech^2, d2 = −2 tanh sech^2, d3 = −2 sech^4 + 4 tanh^2 sech^2
        let x0 = 0.3;
        let y = J::variable(x0).tanh();
        let th = x0.tanh();
        let s2 = 1.0 - th * th;
        assert!((y.derivative(1) - s2).abs() < 1e-15);
        assert!((y.derivative(2) + 2.0 * th * s2).abs() < 1e-14);
        assert!((y.derivative(3) - (-2.0 * s2 * s2 + 4.0 * th * th * s2)).abs() < 1e-13);
    }

    #[test]
    fn diff_shifts_orders() {
        let t = J::variable(2.0);
        let f = t * t * t; // 3t^2, 6t, 6
        let d = f.diff();
        assert!((d.value() - 12.0).abs() < 1e-14);
        assert!((d.derivative(1) - 12.0).abs() < 1e-13);
        assert!((d.derivative(2) - 6.0).abs() < 1e-13);
    }

    #[test]
    fn complex_jet_evaluates_off_axis() {
        let t0 = Complex64::new(1.0, 0.5);
        let t = Jet::<Complex64, 4>::variable(t0);
        let f = Jet::constant(Complex64::new(1.0, 0.0)) / t;
        let exact1 = -1.0 / (t0 * t0);
        assert!((f.derivative(1) - exact1).norm() < 1e-14);
    }
}

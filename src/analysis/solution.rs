//! The solved scenario: the one thing the exporter, the renderer's views and the
//! explorer all read.

use super::decouple::MAX_ORDER;
use crate::model::{Dof, Output};
use num_complex::Complex64 as C64;

/// One value per root branch at one sample: a fixed array (no allocation per
/// sample — a solve stores four such tables of ~2000 rows) that reads as a slice of
/// the equation's order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row<T: Copy> {
    n: usize,
    v: [T; MAX_ORDER],
}

impl<T: Copy> Row<T> {
    /// The first `n` values of `v` (n ≤ 4).
    pub fn new(v: [T; MAX_ORDER], n: usize) -> Self {
        Self {
            n: n.min(MAX_ORDER),
            v,
        }
    }
}

impl<T: Copy> std::ops::Deref for Row<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        &self.v[..self.n]
    }
}

impl<'a, T: Copy> IntoIterator for &'a Row<T> {
    type Item = &'a T;
    type IntoIter = std::slice::Iter<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

/// A point where two root branches coalesce: a real pair turns into a conjugate pair
/// (or back) and the multiple-scales amplitude (∂F/∂k)^{−1/2} blows up.
#[derive(Clone, Debug, PartialEq)]
pub struct TransitionPoint {
    pub t: f64,
    /// The double root k_c.
    pub root: C64,
    /// The two branch columns that meet.
    pub branches: (usize, usize),
    /// Real pair → complex pair as t increases (false: complex → real).
    pub real_to_complex: bool,
}

/// A zero t* of the discriminant of F(k, t) off the real axis (0 < Im t* ≤ 3 s): two
/// branches, continued from the real axis up the vertical segment, coalesce there.
#[derive(Clone, Debug, PartialEq)]
pub struct ComplexTurningPoint {
    pub t: C64,
    /// The double root k* at t*.
    pub root: C64,
    /// η = |Im ∫_{Re t*}^{t*} (k_a − k_b)/2 dt|: small means strong mode mixing.
    pub eta: f64,
    /// The two branch columns (as on the real axis at Re t*) that meet.
    pub branches: (usize, usize),
}

/// A regular singular point of the scalar equation (det O = 0): one branch has a
/// simple pole k ≈ r/(t − t_s).
#[derive(Clone, Debug, PartialEq)]
pub struct SingularPoint {
    pub t: f64,
    /// The branch through infinity.
    pub branch: usize,
    /// Its residue r (an integer for an apparent singularity).
    pub residue: f64,
}

/// One root branch as a polyline for the locus: the grid samples plus extra samples
/// close to transition points, so the drawn branches meet at the double root.
/// `None` breaks the line (a pole at a singular point).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RootBranch {
    pub points: Vec<Option<(f64, C64)>>,
}

/// The output variable's responses on the grid; `None` where a value does not exist
/// (a singular point, a blow-up).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Responses {
    /// The integrated output; `None` from where the integration stopped (a blow-up).
    pub exact: Vec<Option<f64>>,
    pub frozen: Vec<Option<f64>>,
    pub fast: Vec<Option<f64>>,
    pub composite: Vec<Option<f64>>,
    pub composite_gamma1: Vec<Option<f64>>,
    /// The composite, with the state equations integrated across the bridge windows
    /// and the c_i re-fixed at each window's far edge.
    pub bridged: Vec<Option<f64>>,
}

impl Responses {
    /// The approximations with their export names.
    pub fn approximations(&self) -> [(&'static str, &Vec<Option<f64>>); 4] {
        [
            ("frozen", &self.frozen),
            ("fast", &self.fast),
            ("composite", &self.composite),
            ("composite_gamma1", &self.composite_gamma1),
        ]
    }
}

/// The largest finite |value| of a response (0 for none): the scale its errors and
/// the views' axes are measured against.
pub fn max_abs(v: &[Option<f64>]) -> f64 {
    v.iter().flatten().fold(
        0.0f64,
        |m, x| if x.is_finite() { m.max(x.abs()) } else { m },
    )
}

/// Relative RMS error of an approximation: RMS(approx − exact) / RMS(exact), both
/// over the samples where the two exist (an approximation that is null over part of
/// the window is judged on the rest, against the same part of the exact response).
/// The sums are taken in units of the largest |exact|, so that a response near
/// f64::MAX (a blow-up) does not overflow them; `None` where the ratio is not a
/// finite number.
pub fn relative_rms_error(approx: &[Option<f64>], exact: &[Option<f64>]) -> Option<f64> {
    let scale = max_abs(exact);
    if !(scale > 0.0 && scale.is_finite()) {
        return None;
    }
    let (mut d2, mut e2) = (0.0, 0.0);
    for (a, y) in approx.iter().zip(exact) {
        if let (Some(a), Some(y)) = (a, y) {
            let (a, y) = (a / scale, y / scale);
            d2 += (a - y) * (a - y);
            e2 += y * y;
        }
    }
    Some((d2 / e2).sqrt()).filter(|e| e.is_finite())
}

/// Everything computed for one scenario.
#[derive(Clone, Debug, Default)]
pub struct Solution {
    pub name: String,
    pub dof: Option<Dof>,
    pub output: Option<Output>,
    pub order: usize,
    pub t: Vec<f64>,
    pub velocity: Vec<f64>,
    /// a₀ … a_{n−1} per sample; `None` where the decoupling is singular.
    pub coefficients: Vec<Option<Row<f64>>>,
    /// Branch-ordered roots per sample (column i is branch i).
    pub roots: Vec<Option<Row<C64>>>,
    /// τ_{1i}(t) = ∫ k_i dt per sample and branch.
    pub clocks: Vec<Row<Option<C64>>>,
    /// The composite amplitude A_i = (∂F/∂k)^{−1/2} γ_i per sample and branch.
    pub amplitudes: Vec<Row<Option<C64>>>,
    /// The constants c_i of the composite (with A_i) and of the fast solution.
    pub c_composite: Vec<C64>,
    pub c_fast: Vec<C64>,
    pub responses: Responses,
    /// Exact physical state u, w, θ, q.
    pub state: [Vec<Option<f64>>; 4],
    pub transition_points: Vec<TransitionPoint>,
    pub singular_points: Vec<SingularPoint>,
    /// Zeros of the discriminant in complex t (0 < Im t* ≤ 3 s), by Re t*.
    pub complex_turning_points: Vec<ComplexTurningPoint>,
    /// [t_a, t_b] where `bridged` integrates the state equations.
    pub bridge_windows: Vec<(f64, f64)>,
    /// Σ (t_b − t_a) over the window length.
    pub bridged_fraction: f64,
    pub locus: Vec<RootBranch>,
    /// Things the user should know that are not errors.
    pub warnings: Vec<String>,
}

impl Solution {
    /// Samples of the time grid.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The approximate variable impulse response of Eq. 4.27 (with the composite
    /// amplitude of Eq. 2.12): ỹ(t, t_i), the response at sample `observe` to a unit
    /// impulse at sample `impulse` (y = … = y^(n−2) = 0, y^(n−1) = 1 just after it).
    /// `None` before the impulse, where it does not exist, or where the c_i cannot
    /// be fixed.
    pub fn impulse_response(&self, impulse: usize, observe: usize) -> Option<f64> {
        let c = self.impulse_coefficients(impulse)?;
        self.impulse_eval(&c, impulse, observe)
    }

    /// The c_j of an impulse at sample `impulse`: Σ c_j A_j(t_i) k_j^m = δ_{m, n−1}.
    pub fn impulse_coefficients(&self, impulse: usize) -> Option<Vec<C64>> {
        let n = self.order;
        if n == 0 {
            return None;
        }
        let roots = self.roots.get(impulse)?.as_ref()?;
        let amp = self.amplitudes.get(impulse)?;
        let mut m = nalgebra::DMatrix::<C64>::zeros(n, n);
        for j in 0..n {
            let a = amp[j]?;
            let mut p = C64::new(1.0, 0.0);
            for r in 0..n {
                m[(r, j)] = a * p;
                p *= roots[j];
            }
        }
        let mut rhs = nalgebra::DVector::<C64>::zeros(n);
        rhs[n - 1] = C64::new(1.0, 0.0);
        let c = m.lu().solve(&rhs)?;
        c.iter()
            .all(|z| z.re.is_finite() && z.im.is_finite())
            .then(|| c.iter().copied().collect())
    }

    /// ỹ(t_observe, t_impulse) from [`Self::impulse_coefficients`].
    pub fn impulse_eval(&self, c: &[C64], impulse: usize, observe: usize) -> Option<f64> {
        if observe < impulse || observe >= self.t.len() {
            return None;
        }
        let (tau_i, tau_t, amp_t) = (
            &self.clocks[impulse],
            &self.clocks[observe],
            &self.amplitudes[observe],
        );
        let mut y = C64::new(0.0, 0.0);
        for j in 0..self.order {
            y += c[j] * amp_t[j]? * (tau_t[j]? - tau_i[j]?).exp();
        }
        y.re.is_finite().then_some(y.re)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RMS of the differences where both exist (0.1 here) over RMS(exact) there (1,
    /// not the 10/13 of all four samples), the same for a response near f64::MAX
    /// (unscaled, its squares overflow to a NaN), and `None` where nothing can be
    /// compared.
    #[test]
    fn relative_rms_error_is_scale_free_and_never_nan() {
        let exact = [Some(1.0), Some(-1.0), Some(3.0), Some(-1.0)];
        let approx = [Some(1.1), Some(-0.9), None, Some(-1.1)];
        let e = relative_rms_error(&approx, &exact).unwrap();
        assert!((e - 0.1).abs() < 1e-14, "{e}");
        let big = 1e300;
        let exact_big = exact.map(|y| y.map(|y| y * big));
        let approx_big = approx.map(|y| y.map(|y| y * big));
        let e_big = relative_rms_error(&approx_big, &exact_big).unwrap();
        assert!((e_big - 0.1).abs() < 1e-14, "{e_big}");
        assert_eq!(relative_rms_error(&[None; 4], &exact), None);
        assert_eq!(relative_rms_error(&approx, &[None; 4]), None);
        assert_eq!(relative_rms_error(&approx, &[Some(0.0); 4]), None);
    }
}

//! The scalar equation and its root branches at every grid sample.

use super::AnalysisError;
use super::decouple::{Decoupler, EquationPoint, MAX_ORDER};
use super::roots::{self, Partials, Roots};
use num_complex::Complex64 as C64;

/// The equation, the branch-ordered roots and the partials of F at each root.
#[derive(Clone, Debug)]
pub struct Samples {
    pub n: usize,
    pub eq: Vec<Option<EquationPoint<f64>>>,
    pub roots: Vec<Option<Roots>>,
    pub partials: Vec<Option<[Partials; MAX_ORDER]>>,
}

/// Everything at one instant off the grid.
#[derive(Clone, Copy, Debug)]
pub struct Point {
    pub eq: EquationPoint<f64>,
    pub roots: Roots,
    pub partials: [Partials; MAX_ORDER],
}

impl Point {
    /// dk_i/dt = −F_t/F_k.
    pub fn dk(&self, i: usize) -> C64 {
        -self.partials[i].ft / self.partials[i].fk
    }
}

/// dk_i/dt = −F_t/F_k of the first `n` roots.
pub fn rates(p: &[Partials; MAX_ORDER], n: usize) -> Roots {
    let mut dk = [C64::new(0.0, 0.0); MAX_ORDER];
    for i in 0..n {
        dk[i] = -p[i].ft / p[i].fk;
    }
    dk
}

pub fn partials_all(eq: &EquationPoint<f64>, r: &Roots) -> [Partials; MAX_ORDER] {
    let zero = C64::new(0.0, 0.0);
    let mut p = [Partials {
        fk: zero,
        fkk: zero,
        ft: zero,
        fkt: zero,
    }; MAX_ORDER];
    for i in 0..eq.n {
        // real coefficients: the partials at a conjugate root are the conjugates
        p[i] = match roots::earlier_conjugate(r, i) {
            Some(j) => Partials {
                fk: p[j].fk.conj(),
                fkk: p[j].fkk.conj(),
                ft: p[j].ft.conj(),
                fkt: p[j].fkt.conj(),
            },
            None => roots::partials(&eq.a, &eq.da, eq.n, r[i]),
        };
    }
    p
}

/// The equation and roots at t, matched to the branch predictions `pred`.
pub fn point_at(dec: &Decoupler, t: f64, pred: &Roots) -> Option<Point> {
    let eq = dec.at(t).ok()?;
    let r = roots::solve_matched(&eq.a, eq.n, pred)?;
    Some(Point {
        partials: partials_all(&eq, &r),
        eq,
        roots: r,
    })
}

/// The order of the Adams–Bashforth slope that predicts the next sample's roots
/// (prediction error O(h^{q+1}) for order q). On the 3-DOF u grid Newton then needs
/// 1.46 evaluations a root from order 2, 1.18 from 3 and 1.10 from 4: most roots are
/// done after the first step. (The recompute gains only ~1 %: the polish is bound by
/// its bookkeeping more than by its evaluations.)
const AB_ORDER: usize = 4;

/// The Adams–Bashforth slope Σ β_m dk_{−m} over the `depth` newest rates of
/// `history` (order `depth`; the tangent for 1), so that k + h·slope predicts the
/// next sample. Sign-symmetric arithmetic: conjugate rates give conjugate slopes,
/// which keeps the predictions of a conjugate pair exact conjugates.
fn adams_bashforth(history: &[Roots; AB_ORDER], depth: usize, n: usize) -> Roots {
    const BETA: [&[f64]; 4] = [
        &[1.0],
        &[1.5, -0.5],
        &[23.0 / 12.0, -16.0 / 12.0, 5.0 / 12.0],
        &[55.0 / 24.0, -59.0 / 24.0, 37.0 / 24.0, -9.0 / 24.0],
    ];
    let beta = BETA[depth.clamp(1, AB_ORDER) - 1];
    let mut slope = [C64::new(0.0, 0.0); MAX_ORDER];
    for i in 0..n {
        for (m, &b) in beta.iter().enumerate() {
            slope[i] += history[m][i] * b;
        }
    }
    slope
}

impl Samples {
    pub fn compute(dec: &Decoupler, t: &[f64]) -> Result<Self, AnalysisError> {
        let n = dec.order();
        let len = t.len();
        let mut eqs = Vec::with_capacity(len);
        let mut rts: Vec<Option<Roots>> = Vec::with_capacity(len);
        let mut parts = Vec::with_capacity(len);
        let mut prev: Option<Roots> = None;
        // dk at the last valid samples, newest first, on equal steps ending at prev_t:
        // the Adams–Bashforth predictor takes as many as it has (up to its order)
        let mut history: [Roots; AB_ORDER] = [[C64::new(0.0, 0.0); MAX_ORDER]; AB_ORDER];
        let mut depth = 0usize;
        let mut prev_t = t.first().copied().unwrap_or(0.0);
        let mut prev_h = f64::NAN;
        // the equations first, four samples at a time; the roots then follow in order
        let equations = dec.at_all(t);
        for (&tj, eq) in t.iter().zip(equations) {
            let Ok(e) = eq else {
                eqs.push(None);
                rts.push(None);
                parts.push(None);
                // the next step is unequal: the history restarts there
                prev_h = f64::NAN;
                continue;
            };
            let h = tj - prev_t;
            let pred = match &prev {
                Some(r) => {
                    // on equal steps only: not across a sample with no equation
                    if !((h - prev_h).abs() <= 1e-9 * h.abs()) {
                        depth = depth.min(1);
                    }
                    predict(r, &adams_bashforth(&history, depth, n), n, h)
                }
                None => roots::initial_guess(&e.a.map(|x| C64::new(x, 0.0)), n),
            };
            let r =
                roots::solve_matched(&e.a, n, &pred).ok_or(AnalysisError::RootsFailed { t: tj })?;
            let p = partials_all(&e, &r);
            history.rotate_right(1);
            history[0] = rates(&p, n);
            depth = (depth + 1).min(AB_ORDER);
            prev_h = if prev.is_some() { h } else { f64::NAN };
            prev = Some(r);
            prev_t = tj;
            eqs.push(Some(e));
            rts.push(Some(r));
            parts.push(Some(p));
        }
        let mut samples = Self {
            n,
            eq: eqs,
            roots: rts,
            partials: parts,
        };
        samples.orient_transitions();
        Ok(samples)
    }

    /// Which branch continues which root through a transition point is left to root
    /// matching at a double root, where the prediction is poorest: it came out
    /// differently on different grids, and after a complex pair turns back into two
    /// real roots the choice matters (the pair's clocks then have different real
    /// parts if they entered from two real roots, and the composite moved by half its
    /// size between grids of 801 and 3201 samples). The choice is fixed here, as
    /// if the transition were passed along t + i0 (export.md's convention at singular
    /// points): with (k_a − k_b)² ≈ D'·(t − t_c) continued above t_c, the root with
    /// Im k > 0 on the complex side is the larger real root on the real side, in
    /// either direction. A branch that breaks the rule trades columns with its
    /// partner from the sample after the transition to the end of the grid, so every
    /// branch stays continuous.
    fn orient_transitions(&mut self) {
        let n = self.n;
        let len = self.roots.len();
        for j in 0..len.saturating_sub(1) {
            let (Some(ra), Some(rb)) = (self.roots[j], self.roots[j + 1]) else {
                continue;
            };
            let Some((a, b)) = roots::realness_change(&ra, &rb, n) else {
                continue;
            };
            let real = |z: C64| z.im == 0.0;
            // (the real side, the complex side) of the transition
            let (re_side, im_side) = if real(ra[a]) { (ra, rb) } else { (rb, ra) };
            if !(real(re_side[b]) && im_side[a] == im_side[b].conj()) {
                continue;
            }
            let larger = if re_side[a].re >= re_side[b].re { a } else { b };
            let upper = if im_side[a].im > 0.0 { a } else { b };
            if larger != upper {
                self.swap_from(j + 1, a, b);
            }
        }
    }

    /// Branches a and b trade columns at samples `from..`.
    fn swap_from(&mut self, from: usize, a: usize, b: usize) {
        for j in from..self.roots.len() {
            if let Some(r) = self.roots[j].as_mut() {
                r.swap(a, b);
            }
            if let Some(p) = self.partials[j].as_mut() {
                p.swap(a, b);
            }
        }
    }

    pub fn point(&self, j: usize) -> Option<Point> {
        Some(Point {
            eq: self.eq[j]?,
            roots: self.roots[j]?,
            partials: self.partials[j]?,
        })
    }
}

/// Linear prediction from the slope, unless the step would carry a root more than a
/// quarter of the way to its nearest neighbour (near a double root the slope is
/// unbounded and the plain previous value predicts better).
pub fn predict(r: &Roots, dk: &Roots, n: usize, h: f64) -> Roots {
    with_order!(n, N => predict_n::<N>(r, dk, h))
}

#[inline]
fn predict_n<const N: usize>(r: &Roots, dk: &Roots, h: f64) -> Roots {
    let nearest2 = roots::nearest2(r, N);
    let mut p = *r;
    for i in 0..N {
        let step = dk[i] * h;
        if step.re.is_finite() && step.im.is_finite() && step.norm_sqr() < 0.0625 * nearest2[i] {
            p[i] = r[i] + step;
        }
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Adams–Bashforth of order q integrates a polynomial k(t) of degree q exactly:
    /// k(t₀ + h) = k(t₀) + h Σ β_m k'(t₀ − m h). A wrong coefficient or a history
    /// read in the wrong order fails it; degree q + 1 must not be exact.
    #[test]
    fn adams_bashforth_is_exact_to_its_order() {
        let h = 0.1;
        for q in 1..=AB_ORDER {
            for degree in [q, q + 1] {
                // k(t) = (1 + 2i) t^degree, k' = degree (1 + 2i) t^(degree − 1)
                let c = C64::new(1.0, 2.0);
                let k = |t: f64| c * t.powi(degree as i32);
                let dk = |t: f64| c * (degree as f64) * t.powi(degree as i32 - 1);
                let t0 = 0.7;
                let mut history = [[C64::new(0.0, 0.0); MAX_ORDER]; AB_ORDER];
                for (m, row) in history.iter_mut().enumerate() {
                    row[0] = dk(t0 - m as f64 * h);
                }
                let predicted = k(t0) + adams_bashforth(&history, q, 1)[0] * h;
                let err = (predicted - k(t0 + h)).norm();
                if degree == q {
                    assert!(err <= 1e-14, "order {q}, degree {degree}: off by {err}");
                } else {
                    assert!(err > 1e-6, "order {q} exact beyond its degree");
                }
            }
        }
    }
}

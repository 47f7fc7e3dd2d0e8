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

impl Samples {
    pub fn compute(dec: &Decoupler, t: &[f64]) -> Result<Self, AnalysisError> {
        let n = dec.order();
        let len = t.len();
        let mut eqs = Vec::with_capacity(len);
        let mut rts: Vec<Option<Roots>> = Vec::with_capacity(len);
        let mut parts = Vec::with_capacity(len);
        let mut prev: Option<(Roots, Roots)> = None; // roots, dk
        // (t, dk) one valid sample further back, for the second-order predictor
        let mut prev_dk: Option<(f64, Roots)> = None;
        let mut prev_t = t.first().copied().unwrap_or(0.0);
        // the equations first, four samples at a time; the roots then follow in order
        let equations = dec.at_all(t);
        for (&tj, eq) in t.iter().zip(equations) {
            let Ok(e) = eq else {
                eqs.push(None);
                rts.push(None);
                parts.push(None);
                continue;
            };
            let pred = match &prev {
                Some((r, dk)) => {
                    // Adams–Bashforth 2 on dk/dt: an O(h³) prediction, so Newton
                    // usually needs one step fewer than from the O(h²) tangent
                    // (on equal steps only: not across a sample with no equation)
                    let h = tj - prev_t;
                    let slope = match &prev_dk {
                        Some((t0, d0)) if ((prev_t - t0) - h).abs() <= 1e-9 * h.abs() => {
                            std::array::from_fn(|i| 1.5 * dk[i] - 0.5 * d0[i])
                        }
                        _ => *dk,
                    };
                    predict(r, &slope, n, tj - prev_t)
                }
                None => roots::initial_guess(&e.a.map(|x| C64::new(x, 0.0)), n),
            };
            let r =
                roots::solve_matched(&e.a, n, &pred).ok_or(AnalysisError::RootsFailed { t: tj })?;
            let p = partials_all(&e, &r);
            let mut dk = [C64::new(0.0, 0.0); MAX_ORDER];
            for i in 0..n {
                dk[i] = -p[i].ft / p[i].fk;
            }
            prev_dk = prev.map(|(_, d)| (prev_t, d));
            prev = Some((r, dk));
            prev_t = tj;
            eqs.push(Some(e));
            rts.push(Some(r));
            parts.push(Some(p));
        }
        Ok(Self {
            n,
            eq: eqs,
            roots: rts,
            partials: parts,
        })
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
    match n {
        1 => predict_n::<1>(r, dk, h),
        2 => predict_n::<2>(r, dk, h),
        3 => predict_n::<3>(r, dk, h),
        _ => predict_n::<4>(r, dk, h),
    }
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

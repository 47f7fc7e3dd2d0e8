//! The exact response: the state equations integrated with DOP853 at tight
//! tolerance, from the initial state the scenario gives or implies.

use super::AnalysisError;
use super::decouple::{Decoupler, MAX_ORDER, solve_small};
use super::ode::{self, Tolerance};
use crate::model::LinearModel;
use crate::scenario::{InitialCondition, Scenario};

/// Per-step tolerance: rtol 1e-11 keeps the global error of the 60 s paper cases
/// below 1e-9 relative (measured against the reference at 1e-12), well inside 1e-8.
pub const TOLERANCE: Tolerance = Tolerance {
    rtol: 1e-11,
    atol: 1e-14,
};

/// The state at time.start and the output's y, y', … there.
#[derive(Clone, Debug)]
pub struct Initial {
    pub x0: [f64; 4],
    pub y0: [f64; MAX_ORDER],
    /// Why x0 is less accurate than the exact response's tolerance, if it is
    /// ([`MAX_INITIAL_ERROR`]).
    pub warning: Option<String>,
}

/// The relative error of x0 from `initial.output` (about ε times the condition number
/// of O(time.start)) above which the user is told: the exact response's tolerance is
/// 1e-8, and a window started 1e-6 s after a singular point had x0 1.2e-8 off
/// (condition number ~1e8; 50-digit arithmetic for the check), unannounced.
pub const MAX_INITIAL_ERROR: f64 = 1e-9;

/// Skeel's condition number ‖ |O⁻¹| |O| |x| ‖∞ / ‖x‖∞ of the solve O x = y for O's
/// leading n × n block: the bound on x's relative error per unit rounding of a
/// backward-stable solve, blind to the scales of O's rows (y, y′, y″, … have units
/// of their own: the 2-norm condition number had put the case above 500× too high).
fn condition_number(o: &[[f64; MAX_ORDER]; MAX_ORDER], x: &[f64], n: usize) -> f64 {
    let m = nalgebra::DMatrix::from_fn(n, n, |i, j| o[i][j]);
    let Some(inv) = m.clone().try_inverse() else {
        return f64::INFINITY;
    };
    let ax: Vec<f64> = (0..n)
        .map(|i| (0..n).map(|j| m[(i, j)].abs() * x[j].abs()).sum())
        .collect();
    let top = (0..n)
        .map(|i| (0..n).map(|k| inv[(i, k)].abs() * ax[k]).sum::<f64>())
        .fold(0.0f64, f64::max);
    let size = x[..n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if size > 0.0 { top / size } else { 1.0 }
}

/// Maps the scenario's initial condition to the state (through O(start)⁻¹ for the
/// output form) and to the output's derivatives.
pub fn initial_state(s: &Scenario, dec: &Decoupler) -> Result<Initial, AnalysisError> {
    let n = dec.order();
    let idx = dec.subsystem();
    let t0 = s.time.start;
    let o = dec.observability(t0);
    match &s.initial {
        InitialCondition::Output(y) => {
            let mut b = [0.0; MAX_ORDER];
            b[..n].copy_from_slice(&y[..n]);
            let xs = solve_small(o, b, n).ok_or_else(|| {
                let (t, output) = (t0, s.output.name());
                let det_rel = dec.det_rel(t0).abs();
                if !o[..n].iter().flatten().all(|x| x.is_finite()) || det_rel.is_nan() {
                    AnalysisError::OverflowAtStart { t, output }
                } else if det_rel >= super::decouple::SINGULAR_REL_DET {
                    // O is regular: the solution itself overflowed
                    AnalysisError::InitialOverflow { t, output }
                } else {
                    AnalysisError::SingularAtStart { t, output, det_rel }
                }
            })?;
            let mut x0 = [0.0; 4];
            for (k, &i) in idx.iter().enumerate() {
                x0[i] = xs[k];
            }
            let cond = condition_number(&o, &xs, n);
            let error = cond * f64::EPSILON;
            let warning = (error > MAX_INITIAL_ERROR).then(|| {
                format!(
                    "initial.output is mapped to the state through O(time.start)⁻¹, whose \
                     condition number is {cond:.1e} (time.start = {t0} s lies close to a \
                     singular point, or the output barely sees part of the state there): \
                     the initial state, and the exact response and the approximations \
                     with it, may be off by up to {error:.0e} of their size; give \
                     initial.state instead, or start the window farther from it"
                )
            });
            Ok(Initial { x0, y0: b, warning })
        }
        InitialCondition::State(x) => {
            let mut y0 = [0.0; MAX_ORDER];
            for k in 0..n {
                y0[k] = (0..n).map(|j| o[k][j] * x[idx[j]]).sum();
            }
            Ok(Initial {
                x0: *x,
                y0,
                warning: None,
            })
        }
    }
}

/// The exact state on the grid: u, w, θ, q per sample, `None` from the first sample
/// the integrator could not reach.
#[derive(Clone, Debug)]
pub struct StateResponse {
    pub x: [Vec<Option<f64>>; 4],
    /// Why the integration stopped before the end of the grid (a blow-up: the step
    /// size underflowed or the state overflowed), if it did.
    pub stopped: Option<ode::IntegrationError>,
}

/// u, w, θ, q on the grid `t` (t[0] = start). A solution that blows up inside the
/// window keeps its samples up to there: the rest of the solve (roots, clocks,
/// approximations) does not depend on it, and an absurd slider value should still
/// show where and how the response leaves every scale.
pub fn integrate_state(model: &LinearModel, x0: &[f64; 4], t: &[f64], t0: f64) -> StateResponse {
    let mut x: [Vec<Option<f64>>; 4] = std::array::from_fn(|_| vec![None; t.len()]);
    let stopped = ode::integrate(state_rhs(model), t0, *x0, t, TOLERANCE, |j, xj| {
        for i in 0..4 {
            x[i][j] = Some(xj[i]);
        }
    })
    .err();
    StateResponse { x, stopped }
}

/// x' = A(t) x, the right-hand side of the exact and the bridged integrations.
///
/// (Keeping A(t) of the previous call for the FSAL evaluation, at the same t as the
/// last stage, saves one model evaluation in 15 but cost as much in copying: measured,
/// and left out.)
pub(super) fn state_rhs(model: &LinearModel) -> impl FnMut(f64, &[f64; 4]) -> [f64; 4] + '_ {
    move |tt, x| {
        let a = model.a_value(tt);
        let mut dx = [0.0; 4];
        for i in 0..4 {
            dx[i] = a[i][0] * x[0] + a[i][1] * x[1] + a[i][2] * x[2] + a[i][3] * x[3];
        }
        dx
    }
}

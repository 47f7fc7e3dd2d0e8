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
            Ok(Initial { x0, y0: b })
        }
        InitialCondition::State(x) => {
            let mut y0 = [0.0; MAX_ORDER];
            for k in 0..n {
                y0[k] = (0..n).map(|j| o[k][j] * x[idx[j]]).sum();
            }
            Ok(Initial { x0: *x, y0 })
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

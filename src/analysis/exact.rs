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
            let xs = solve_small(o, b, n).ok_or(AnalysisError::SingularAtStart {
                t: t0,
                output: s.output.name(),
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

/// u, w, θ, q on the grid `t` (t[0] = start).
pub fn integrate_state(
    model: &LinearModel,
    x0: &[f64; 4],
    t: &[f64],
    t0: f64,
) -> Result<[Vec<f64>; 4], AnalysisError> {
    let mut out: [Vec<f64>; 4] = std::array::from_fn(|_| vec![0.0; t.len()]);
    ode::integrate(state_rhs(model), t0, *x0, t, TOLERANCE, |j, x| {
        for i in 0..4 {
            out[i][j] = x[i];
        }
    })?;
    Ok(out)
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

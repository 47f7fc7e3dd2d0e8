//! The numerics: from a scenario to the solved [`Solution`]. No GPU, no UI.
//!
//! Pipeline ([`solve`]): decoupling at every sample ([`decouple`]), root branches
//! ([`roots`]), singular and transition points ([`events`]), clocks and amplitudes
//! ([`clocks`]), the approximations ([`approx`]) and the exact integral ([`exact`],
//! on the DOP853 integrator of [`ode`]), the complex turning points ([`turning`]) and
//! the bridged approximation across them ([`bridge`]). The fixed quadrature rules
//! live in [`quadrature`], e^x and sin/cos in vector lanes in [`elementary`].

/// Evaluates `$call` with the const `$N` bound to the order `$n` (1 … 4; larger
/// takes 4, the largest order a decoupling produces), so that a routine generic in
/// its order runs with unrolled loops: `with_order!(n, N => predict_n::<N>(r, dk, h))`.
/// A two-parameter routine takes `{ N + 1 }` as its second.
macro_rules! with_order {
    ($n:expr, $N:ident => $call:expr) => {
        match $n {
            1 => {
                const $N: usize = 1;
                $call
            }
            2 => {
                const $N: usize = 2;
                $call
            }
            3 => {
                const $N: usize = 3;
                $call
            }
            _ => {
                const $N: usize = 4;
                $call
            }
        }
    };
}

pub mod approx;
pub mod bridge;
pub mod clocks;
pub mod decouple;
pub mod elementary;
pub mod events;
pub mod exact;
pub mod ode;
pub mod quadrature;
pub mod roots;
pub mod samples;
pub mod solution;
pub mod turning;

pub use decouple::{Decoupler, EquationPoint, Singular};
pub use solution::{
    ComplexTurningPoint, Responses, RootBranch, Row, SingularPoint, Solution, TransitionPoint,
    max_abs, relative_rms_error,
};

use crate::scenario::{InitialCondition, Scenario};

/// Why a scenario could not be solved. Each variant says where.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    #[error(
        "{} (window {start} … {end} s), and its initial values cannot fix the state; give \
         `initial.state` instead: the exact response is then computed",
        no_equation(output, *rank, *order)
    )]
    NoEquation {
        output: &'static str,
        order: usize,
        rank: usize,
        start: f64,
        end: f64,
    },
    #[error(
        "the decoupled {output} equation is singular at time.start = {t}: |det O| is \
         {det_rel:.1e} of its Hadamard bound (below {limit:.0e}, O is numerically singular), so \
         the output's initial conditions cannot be mapped to the state; start the window \
         elsewhere, or give `initial.state` instead",
        limit = decouple::SINGULAR_REL_DET
    )]
    SingularAtStart {
        t: f64,
        output: &'static str,
        /// |det O| / Hadamard's bound at t ([`Decoupler::det_rel`]).
        det_rel: f64,
    },
    #[error(
        "the model overflows at time.start = {t}: the rows of the decoupling of the \
         {output} equation are not finite there (a value near the largest f64 among g, \
         the derivatives and the velocity law)"
    )]
    OverflowAtStart { t: f64, output: &'static str },
    #[error(
        "the {output} output's initial values, mapped through O(time.start = {t})⁻¹, give a \
         state that is not finite (the values are too large for f64)"
    )]
    InitialOverflow { t: f64, output: &'static str },
    #[error(
        "the characteristic roots could not be found at t = {t}: neither Newton nor \
         Aberth's iteration converged on k^n + a_(n−1) k^(n−1) + … + a₀ with a₀ … a_(n−1) \
         = {coefficients:?} (where these span hundreds of orders of magnitude the roots' \
         powers leave f64's range)"
    )]
    RootsFailed { t: f64, coefficients: Vec<f64> },
    #[error("the scenario is invalid: {0}")]
    Invalid(String),
}

/// What an output that misses part of the state obeys ([`AnalysisError::NoEquation`]
/// and the warning of a solve from the state say it alike).
fn no_equation(output: &str, rank: usize, order: usize) -> String {
    format!(
        "the {output} output does not see the whole state: O = [c₀ … c_{{n−1}}] has rank \
         {rank} of {order} throughout the window, so {output} obeys an equation of order \
         {rank}, not the order-{order} equation this program decouples (some coupling of \
         the model is zero there)"
    )
}

/// The pipeline's stages, in order, with the names `vtol bench` prints.
pub const STAGES: [&str; 8] = [
    "decoupling+roots",
    "events",
    "clocks",
    "exact",
    "approximations",
    "turning points",
    "bridged",
    "locus+assembly",
];

/// Wall time of each of [`STAGES`] in one [`solve_timed`], in seconds.
pub type StageTimes = [f64; STAGES.len()];

/// Computes everything for a scenario.
pub fn solve(scenario: &Scenario) -> Result<Solution, AnalysisError> {
    solve_timed(scenario).map(|(sol, _)| sol)
}

/// [`solve`], timing each stage (a clock read per stage: tens of nanoseconds).
pub fn solve_timed(scenario: &Scenario) -> Result<(Solution, StageTimes), AnalysisError> {
    let mut times: StageTimes = [0.0; STAGES.len()];
    let mut clock = std::time::Instant::now();
    let mut lap = |stage: usize| {
        let now = std::time::Instant::now();
        times[stage] = (now - clock).as_secs_f64();
        clock = now;
    };
    scenario
        .validate()
        .map_err(|e| AnalysisError::Invalid(format!("key `{}`: {}", e.key, e.message)))?;
    let dec = Decoupler::new(&scenario.model, scenario.output);
    let grid = scenario.time;
    let t = grid.times();
    let mut sol = Solution {
        name: scenario.name.clone(),
        dof: Some(scenario.model.dof),
        output: Some(scenario.output),
        order: dec.order(),
        velocity: t.iter().map(|&x| scenario.model.law.eval_f64(x)).collect(),
        t,
        ..Default::default()
    };
    sol.warnings = scenario.warnings();

    let samples = samples::Samples::compute(&dec, &sol.t)?;
    sol.warnings.extend(samples.coarse_grid_warning(&sol.t));
    // no equation anywhere: O is singular at every sample and between them, which is
    // no set of singular points (it had listed every sample as one) but an output
    // that misses part of the state
    let rank = samples
        .eq
        .iter()
        .all(Option::is_none)
        .then(|| dec.identically_singular(grid.start, grid.end))
        .flatten();
    if let Some(rank) = rank {
        let (output, order) = (scenario.output.name(), dec.order());
        if matches!(scenario.initial, InitialCondition::Output(_)) {
            return Err(AnalysisError::NoEquation {
                output,
                order,
                rank,
                start: grid.start,
                end: grid.end,
            });
        }
        sol.warnings.push(format!(
            "{}; the coefficients, roots, clocks and approximations are null, the exact \
             response and state are computed",
            no_equation(output, rank, order)
        ));
    }
    lap(0);
    let ev = if rank.is_some() {
        events::Events::default()
    } else {
        events::find(&dec, &samples, &sol.t)
    };
    sol.warnings.extend(ev.warnings.iter().cloned());
    lap(1);
    let integrals = clocks::integrate(&dec, &samples, &ev, &sol.t);
    lap(2);
    let init = exact::initial_state(scenario, &dec)?;
    sol.warnings.extend(init.warning.clone());
    let ex = exact::integrate_state(&scenario.model, &init.x0, &sol.t, grid.start);
    if let Some(e) = &ex.stopped {
        sol.warnings.push(format!(
            "the exact response stops at t = {:.6} s, null from there: {e}",
            e.t()
        ));
    }
    sol.responses.exact = ex.x[scenario.output.state_index()].clone();
    sol.state = ex.x;
    lap(3);
    let e_tau = approx::fill(&mut sol, &samples, &integrals, &ev, &init.y0, &dec);
    lap(4);
    let search = turning::search(&dec, &samples, &ev, &sol.t);
    sol.warnings.extend(search.warnings());
    sol.warnings.extend(turning::law_pole_warning(
        &scenario.model.law,
        grid.start,
        grid.end,
    ));
    sol.complex_turning_points = search.points;
    lap(5);
    bridge::fill(
        &mut sol,
        &samples,
        &ev,
        &init,
        &scenario.model,
        &dec,
        &e_tau,
    );
    if samples.point(0).is_none() {
        // a singular time.start: export.md's clocks ∫_start^t k dt do not exist (the
        // pole branch's diverges), so neither they nor the amplitudes, referred to
        // the first sample with an equation for `bridged` above, are exported
        let none = Row::new([None; decouple::MAX_ORDER], sol.order);
        sol.clocks.iter_mut().for_each(|r| *r = none);
        sol.amplitudes.iter_mut().for_each(|r| *r = none);
    }
    lap(6);

    sol.coefficients = samples
        .eq
        .iter()
        .map(|e| e.as_ref().map(|e| Row::new(e.a, e.n)))
        .collect();
    sol.roots = samples
        .roots
        .iter()
        .map(|r| r.map(|r| Row::new(r, sol.order)))
        .collect();
    sol.locus = events::locus_branches(&dec, &samples, &ev, &sol.t);
    sol.transition_points = ev.transitions.iter().map(|e| e.point.clone()).collect();
    sol.singular_points = ev.singular_points().map(|e| e.point.clone()).collect();
    lap(7);
    Ok((sol, times))
}

#[cfg(test)]
pub(crate) mod fixtures;

#[cfg(test)]
mod tests;

#[cfg(test)]
mod bridge_tests;

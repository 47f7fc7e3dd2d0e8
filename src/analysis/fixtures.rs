//! Scenarios the analysis tests share: a scenario built from its parts, and the
//! shipped files of `assets/scenarios/`.

use crate::model::{Derivatives, Dof, LinearModel, Output, VelocityLaw};
use crate::scenario::{InitialCondition, Scenario, TimeGrid};

/// g of every test model (Table 1's 32.2 ft/s²).
pub const G: f64 = 32.2;

/// A scenario from its parts, on `time` = (start, end, samples).
pub fn scenario(
    dof: Dof,
    output: Output,
    law: VelocityLaw,
    derivatives: Derivatives,
    time: (f64, f64, usize),
    initial: InitialCondition,
) -> Scenario {
    Scenario {
        name: "test".into(),
        model: LinearModel {
            dof,
            g: G,
            law,
            derivatives,
        },
        output,
        time: TimeGrid {
            start: time.0,
            end: time.1,
            samples: time.2,
        },
        initial,
    }
}

/// `assets/scenarios/{name}.toml`.
pub fn shipped(name: &str) -> Scenario {
    let path = format!(
        "{}/assets/scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    Scenario::from_file(std::path::Path::new(&path)).expect("shipped scenario parses")
}

/// The shipped cases with transition or singular points (the others have none).
pub const WITH_EVENTS: [&str; 4] = [
    "table1-3dof-theta-mw1",
    "table1-3dof-u-mw1-caption20",
    "table1-3dof-u-mw1",
    "table1-3dof-u-mw2",
];

/// a₀ … a_{n−1} of the monic polynomial Π (k − r_i), ascending (the leading 1 left
/// out, as the solvers take it).
pub fn monic_from_roots(r: &[num_complex::Complex64]) -> Vec<num_complex::Complex64> {
    use num_complex::Complex64 as C64;
    let mut c = vec![C64::new(1.0, 0.0)];
    for &ri in r {
        let mut next = vec![C64::new(0.0, 0.0); c.len() + 1];
        for (p, &cp) in c.iter().enumerate() {
            next[p + 1] += cp;
            next[p] -= ri * cp;
        }
        c = next;
    }
    c.truncate(r.len());
    c
}

/// The values of a response that must exist at every sample (the exact response of
/// a scenario that does not blow up).
pub fn every(v: &[Option<f64>]) -> Vec<f64> {
    v.iter()
        .enumerate()
        .map(|(j, y)| y.unwrap_or_else(|| panic!("no value at sample {j}")))
        .collect()
}

/// Solves a scenario file's text with `samples = SAMPLES` set to `samples`.
pub fn solve_text(text: &str, samples: usize) -> super::Solution {
    let text = text.replace("SAMPLES", &samples.to_string());
    let sc = Scenario::from_toml_str(&text, "case.toml").expect("valid");
    super::solve(&sc).expect("solves")
}

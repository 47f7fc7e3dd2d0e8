//! Property tests: thousands of random valid scenarios through the whole pipeline,
//! and a fuzz-style test of the scenario parser (arbitrary bytes and mutations of the
//! shipped files). Deterministic: a fixed seed, no persistence files.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use vtol_transition::analysis::{AnalysisError, solve};
use vtol_transition::export::to_json;
use vtol_transition::model::{
    Derivative, Derivatives, Dof, LinearModel, Output, Rational, VelocityLaw,
};
use vtol_transition::scenario::{InitialCondition, Scenario, TimeGrid};

fn config(cases: u32) -> Config {
    Config {
        cases,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(0x5eed_7017),
        ..Config::default()
    }
}

fn coeff() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), -1.0..1.0f64, -0.01..0.01f64, -1e-4..1e-4f64]
}

/// A derivative: a random rational function of V, or (one draw in five) exactly
/// zero, so that whole sets of derivatives vanish together (the characteristic
/// polynomial k³ of a 2-DOF u equation with X_u = M_u = M_q = 0, which once failed).
fn rational() -> impl Strategy<Value = Rational> {
    prop_oneof![
        1 => Just(Rational::zero()),
        4 => (
            proptest::collection::vec(coeff(), 1..4),
            prop_oneof![
                3 => Just(vec![1.0]),
                1 => (1.0..20.0f64, 0.0..1.0f64).prop_map(|(a, b)| vec![a, b]),
            ],
        )
            .prop_map(|(num, den)| Rational { num, den }),
    ]
}

fn law() -> impl Strategy<Value = VelocityLaw> {
    prop_oneof![
        (0.0..20.0f64, 50.0..200.0f64, 2.0..30.0f64)
            .prop_map(|(v0, v1, t_half)| VelocityLaw::Hyperbolic { v0, v1, t_half }),
        (0.0..50.0f64, -1.0..5.0f64).prop_map(|(v0, accel)| VelocityLaw::Linear { v0, accel }),
        (0.0..20.0f64, 50.0..200.0f64, 2.0..30.0f64)
            .prop_map(|(v0, v1, t_scale)| VelocityLaw::Tanh { v0, v1, t_scale }),
    ]
}

/// The scenario of a drawn model (g = 32.2): the window from (start, length,
/// samples) and the initial condition from four numbers, as a physical state or as
/// the output's first n derivatives.
fn assemble(
    name: &str,
    (dof, law, drawn): (
        Dof,
        VelocityLaw,
        impl IntoIterator<Item = (Derivative, Rational)>,
    ),
    output: Output,
    (start, len, samples): (f64, f64, usize),
    init: &[f64],
    state_form: bool,
) -> Scenario {
    let mut derivatives = Derivatives::default();
    for (d, r) in drawn {
        derivatives.set(d, r);
    }
    let model = LinearModel {
        dof,
        g: 32.2,
        law,
        derivatives,
    };
    let n = model.order(output);
    let initial = if state_form {
        InitialCondition::State([init[0], init[1], init[2], init[3]])
    } else {
        InitialCondition::Output(init[..n].to_vec())
    };
    Scenario {
        name: name.into(),
        model,
        output,
        time: TimeGrid {
            start,
            end: start + len,
            samples,
        },
        initial,
    }
}

fn scenario() -> impl Strategy<Value = Scenario> {
    (
        prop_oneof![Just(Dof::Two), Just(Dof::Three)],
        prop_oneof![Just(Output::U), Just(Output::W), Just(Output::Theta)],
        law(),
        proptest::collection::vec(rational(), 8),
        (0.0..5.0f64, 2.0..60.0f64, 2usize..300),
        proptest::collection::vec(-1.0..1.0f64, 4),
        any::<bool>(),
    )
        .prop_map(|(dof, output, law, rats, window, init, state_form)| {
            let model = (dof, law, Derivative::ALL.into_iter().zip(rats));
            assemble("random", model, output, window, &init, state_form)
        })
}

proptest! {
    #![proptest_config(config(2000))]

    /// No panic; a result exports without NaN (JSON has no NaN: serde_json writes
    /// non-finite f64 as null, so check the numbers we wrote parse back finite);
    /// a failure is an `Err` with a message.
    #[test]
    fn random_scenarios_never_panic_or_emit_nan(s in scenario()) {
        prop_assume!(s.validate().is_ok());
        match solve(&s) {
            Ok(sol) => {
                let text = serde_json::to_string(&to_json(&sol)).expect("serialises");
                prop_assert!(!text.contains("NaN") && !text.contains("inf"));
                let v: serde_json::Value = serde_json::from_str(&text).expect("parses");
                prop_assert_eq!(v["t"].as_array().map(|a| a.len()), Some(s.time.samples));
                prop_assert_eq!(sol.responses.exact.len(), s.time.samples);
                // the terminal digest of the same solution: no panic, no NaN
                let digest = vtol_transition::summary::text(&sol, "random.toml");
                prop_assert!(digest.contains("order") && !digest.contains("NaN"), "{}", digest);
                // the views of the same solution build, with nothing infinite to draw
                // (missing values are NaN, drawn as gaps) and every axis's ticks
                // finite through its scale (a log scale's band from the data's peak)
                if let Err(e) = views_are_drawable(&sol) {
                    prop_assert!(false, "{}", e);
                }
                // an exact response that stops short (a blow-up) says where
                if sol.responses.exact.iter().any(Option::is_none) {
                    prop_assert!(
                        sol.warnings.iter().any(|w| w.contains("exact response stops")),
                        "{:?}", sol.warnings
                    );
                }
            }
            // from a physical state nothing needs O⁻¹, so a valid scenario must solve;
            // from the output form only a singular start, or an O singular throughout
            // (an output that misses part of the state), may refuse it
            Err(e) => {
                prop_assert!(!e.to_string().is_empty());
                let singular = matches!(
                    e,
                    AnalysisError::SingularAtStart { .. } | AnalysisError::NoEquation { .. }
                );
                prop_assert!(
                    singular && matches!(s.initial, InitialCondition::Output(_)),
                    "a valid scenario failed: {e}"
                );
            }
        }
    }
}

/// Every view of `sol` builds (a small impulse grid: the map's cost is its cells),
/// with no infinite value to draw and finite ticks on every scaled axis.
fn views_are_drawable(sol: &vtol_transition::analysis::Solution) -> Result<(), String> {
    use vtol_transition::render::{PanelContent, Scale};
    use vtol_transition::views::{View, ViewOptions, figure};
    let opts = ViewOptions {
        impulse_grid: 24,
        ..Default::default()
    };
    let ticks_ok = |scale: Scale, range: (f64, f64)| {
        scale
            .ticks(range, 5)
            .iter()
            .all(|(d, label)| d.is_finite() && !label.contains("NaN") && !label.contains("inf"))
    };
    fn no_inf(mut v: impl Iterator<Item = f64>) -> bool {
        v.all(|x| !x.is_infinite())
    }
    for v in View::ALL {
        for panel in figure(sol, v, &opts).panels {
            match panel.content {
                PanelContent::Surface3D(s) => {
                    let drawn = s.heights.iter().map(|&h| f64::from(h));
                    let path = s
                        .lines_3d
                        .iter()
                        .flat_map(|l| l.points.iter().map(|p| p[2]));
                    let z = vtol_transition::render::surface::height_range(&s);
                    if !no_inf(drawn) || !no_inf(path) {
                        return Err(format!("{v:?}: an infinite height, {:?}", s.z_axis));
                    }
                    if !ticks_ok(s.z_axis.scale, z) {
                        return Err(format!("{v:?}: surface ticks {:?} over {z:?}", s.z_axis));
                    }
                }
                PanelContent::Plot2D(p) => {
                    // the lines (the response strips on a signed log scale too) and
                    // the y ticks of the plot as laid out
                    if !no_inf(p.lines.iter().flat_map(|l| l.points.iter().map(|q| q[1]))) {
                        return Err(format!("{v:?}: an infinite point in {:?}", p.title));
                    }
                    let lay = vtol_transition::render::layout::layout_plot(
                        &p,
                        [0.0, 0.0, 900.0, 300.0],
                        None,
                    );
                    let labels_ok = lay.y_tick_labels.iter().all(|l| {
                        !(l.contains("NaN") || l.contains("inf")) && l.parse::<f64>().is_ok()
                    });
                    if !(lay.y_ticks.iter().all(|y| y.is_finite())
                        && lay.y_ticks.len() == lay.y_tick_labels.len()
                        && labels_ok)
                    {
                        return Err(format!(
                            "{v:?}: {:?} y ticks {:?} {:?} ({:?})",
                            p.title, lay.y_ticks, lay.y_tick_labels, p.y_axis
                        ));
                    }
                    if let Some(h) = &p.heatmap
                        && !no_inf(h.values.iter().map(|&x| f64::from(x)))
                    {
                        return Err(format!("{v:?}: an infinite cell in the impulse map"));
                    }
                    if let Some(cb) = &p.colorbar {
                        let range_ok = cb.range.0.is_finite() && cb.range.1.is_finite();
                        if !(range_ok && ticks_ok(cb.scale, cb.range)) {
                            return Err(format!("{v:?}: colour bar {cb:?}"));
                        }
                    }
                }
            }
        }
    }
    Ok(())
}

/// A·V + B with A, B drawn from the given ranges: a derivative that varies with V.
fn linear_in_v(
    b: std::ops::Range<f64>,
    a: std::ops::Range<f64>,
) -> impl Strategy<Value = Rational> {
    (b, a).prop_map(|(b, a)| Rational {
        num: vec![b, a],
        den: vec![1.0],
    })
}

/// Derivatives of a plausible tilt-wing (signs and sizes around Table 1's, each
/// varying with V, M_w through zero or not), so that most draws are stable enough to
/// compare and the 3-DOF equations are regular: the random scenarios of
/// [`scenario`] are mostly explosive there.
fn plausible() -> impl Strategy<Value = Scenario> {
    (
        (
            linear_in_v(-0.3..-0.02, -0.002..0.0),
            prop_oneof![
                Just(Rational::constant(0.0)),
                linear_in_v(-0.05..0.05, -1e-4..1e-4)
            ],
            prop_oneof![
                linear_in_v(-0.3..0.0, -0.005..0.0),
                (-0.5..0.0f64, 5.0..20.0f64).prop_map(|(a, d)| Rational {
                    num: vec![0.0, a / d],
                    den: vec![1.0, 1.0 / d]
                }),
            ],
            linear_in_v(-1.0..-0.05, -0.01..0.0),
        ),
        (
            linear_in_v(-1.0..-0.05, -0.01..0.0),
            linear_in_v(-0.02..0.02, -2e-4..2e-4),
            linear_in_v(-0.02..0.02, -1e-4..1e-4),
            prop_oneof![
                Just(Rational::constant(0.0)),
                linear_in_v(-0.005..0.0, -1e-5..0.0)
            ],
        ),
        prop_oneof![3 => Just(Dof::Three), 1 => Just(Dof::Two)],
        prop_oneof![Just(Output::U), Just(Output::W), Just(Output::Theta)],
        law(),
        (0.0..5.0f64, 10.0..40.0f64, 50usize..400),
        proptest::collection::vec(-1.0..1.0f64, 4),
        any::<bool>(),
    )
        .prop_map(
            |((xu, xw, zu, zw), (mq, mu, mw, mwd), dof, output, law, window, init, state_form)| {
                let drawn = [
                    (Derivative::Xu, xu),
                    (Derivative::Xw, xw),
                    (Derivative::Zu, zu),
                    (Derivative::Zw, zw),
                    (Derivative::Mq, mq),
                    (Derivative::Mu, mu),
                    (Derivative::Mw, mw),
                    (Derivative::Mwdot, mwd),
                ];
                let model = (dof, law, drawn);
                assemble("plausible", model, output, window, &init, state_form)
            },
        )
}

proptest! {
    #![proptest_config(config(200))]

    /// The decoupling is exact for any scenario, not only the paper's: y^(n) =
    /// −Σ a_j(t) y^(j), integrated on its own with the coefficients the decoupler
    /// gives at the integrator's times, reproduces the output of x' = A(t) x. Random
    /// laws, outputs, degrees of freedom and derivatives ([`plausible`]: X_w, M_wdot
    /// and a denominator included); skipped where the window holds a singular point
    /// (the scalar equation has no coefficients there) or where O(t) is so close to
    /// singular, or the solution so large, that the scalar equation is ill-conditioned.
    ///
    /// Tolerance 1e-6 of the largest |y|: both integrations run at rtol 1e-11, but a
    /// scalar equation whose det O passes near zero amplifies the error of its
    /// integration by 1/|det O|rel, kept above 1e-5 here.
    #[test]
    fn random_scalar_equations_reproduce_the_state_space_output(s in plausible()) {
        use vtol_transition::analysis::{Decoupler, exact, ode};
        prop_assume!(s.validate().is_ok() && s.time.samples >= 20);
        let Ok(sol) = solve(&s) else { return Ok(()) };
        prop_assume!(sol.singular_points.is_empty());
        let dec = Decoupler::new(&s.model, s.output);
        let n = dec.order();
        // well conditioned on the grid (and between: the samples are dense enough for
        // a smooth det O that stays this far from zero)
        let well = sol.t.iter().all(|&t| dec.at(t).is_ok_and(|e| e.det_rel.abs() > 1e-5));
        prop_assume!(well);
        // (a response that blows up inside the window is not this property's case)
        let exact: Option<Vec<f64>> = sol.responses.exact.iter().copied().collect();
        let Some(exact) = exact else { return Ok(()) };
        let scale = exact.iter().fold(0.0f64, |m, y| m.max(y.abs()));
        prop_assume!(scale > 1e-9 && scale < 1e12);
        let init = exact::initial_state(&s, &dec).expect("mapped once already");
        let mut y0 = [0.0; 4];
        y0[..n].copy_from_slice(&init.y0[..n]);
        let mut y = vec![f64::NAN; sol.t.len()];
        let mut failed = false;
        let run = ode::integrate(
            |t, z: &[f64; 4]| {
                let mut dz = [0.0; 4];
                match dec.at(t) {
                    Ok(e) => {
                        dz[..n - 1].copy_from_slice(&z[1..n]);
                        dz[n - 1] = -(0..n).map(|j| e.a[j] * z[j]).sum::<f64>();
                    }
                    Err(_) => failed = true,
                }
                dz
            },
            s.time.start,
            y0,
            &sol.t,
            exact::TOLERANCE,
            |j, z| y[j] = z[0],
        );
        prop_assume!(run.is_ok() && !failed);
        for (j, (a, b)) in y.iter().zip(&exact).enumerate() {
            prop_assert!(
                (a - b).abs() <= 1e-6 * scale,
                "t = {}: scalar {} vs state space {} (scale {})", sol.t[j], a, b, scale
            );
        }
    }
}

proptest! {
    #![proptest_config(config(200))]

    /// With V held constant every derivative is constant and the system stationary:
    /// frozen, fast, composite and composite with γ = 1 all equal the exact response
    /// (Sec. 4.1), for any plausible aircraft, output and initial condition. Skipped
    /// where repeated roots at the start leave the c_i unfixed, or the response is
    /// explosive or vanishing.
    ///
    /// Tolerance 1e-9 of the largest |y| (the issue's): the exact response is good to
    /// ~1e-11 relative, the modal sums to rounding times the conditioning of the
    /// Vandermonde system for the c_i, which random roots can raise.
    #[test]
    fn constant_speed_every_approximation_is_the_exact_response(
        s in plausible(),
        v in 0.0..150.0f64,
    ) {
        let mut s = s;
        s.model.law = VelocityLaw::Linear { v0: v, accel: 0.0 };
        prop_assume!(s.validate().is_ok());
        let Ok(sol) = solve(&s) else { return Ok(()) };
        prop_assume!(!sol.c_fast.is_empty() && !sol.c_composite.is_empty());
        let exact: Option<Vec<f64>> = sol.responses.exact.iter().copied().collect();
        let Some(exact) = exact else { return Ok(()) };
        let scale = exact.iter().fold(0.0f64, |m, y| m.max(y.abs()));
        prop_assume!(scale > 1e-9 && scale < 1e6);
        for (name, approx) in sol.responses.approximations() {
            for (j, (a, e)) in approx.iter().zip(&exact).enumerate() {
                let a = a.ok_or_else(|| TestCaseError::fail(format!("{name}: null at t = {}", sol.t[j])))?;
                prop_assert!(
                    (a - e).abs() <= 1e-9 * scale,
                    "{}: t = {}: {} vs exact {} (scale {})", name, sol.t[j], a, e, scale
                );
            }
        }
    }
}

const SHIPPED: [&str; 7] = [
    include_str!("../assets/scenarios/table1-2dof-u.toml"),
    include_str!("../assets/scenarios/table1-2dof-theta.toml"),
    include_str!("../assets/scenarios/table1-2dof-w.toml"),
    include_str!("../assets/scenarios/table1-3dof-u-mw1.toml"),
    include_str!("../assets/scenarios/table1-3dof-u-mw2.toml"),
    include_str!("../assets/scenarios/table1-3dof-theta-mw1.toml"),
    include_str!("../assets/scenarios/table1-3dof-u-mw1-caption20.toml"),
];

proptest! {
    #![proptest_config(config(3000))]

    #[test]
    fn parser_survives_arbitrary_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        let text = String::from_utf8_lossy(&bytes);
        if let Err(e) = Scenario::from_toml_str(&text, "fuzz.toml") {
            prop_assert!(e.to_string().starts_with("fuzz.toml"));
        }
    }

    /// Mutations of the shipped files: delete, duplicate or replace a span of bytes.
    #[test]
    fn parser_survives_mutations_of_shipped_files(
        which in 0usize..7,
        at in any::<prop::sample::Index>(),
        len in 0usize..40,
        kind in 0u8..3,
        junk in proptest::collection::vec(
            prop_oneof![Just(b'='), Just(b'['), Just(b']'), Just(b'"'), Just(b'\n'),
                        Just(b'-'), Just(b'.'), Just(b'e'), any::<u8>()], 0..20),
    ) {
        let src = SHIPPED[which].as_bytes();
        let i = at.index(src.len());
        let j = (i + len).min(src.len());
        let mut m = src[..i].to_vec();
        match kind {
            0 => {}
            1 => { m.extend_from_slice(&src[i..j]); m.extend_from_slice(&src[i..j]); }
            _ => m.extend_from_slice(&junk),
        }
        m.extend_from_slice(&src[j..]);
        let text = String::from_utf8_lossy(&m);
        match Scenario::from_toml_str(&text, "mutant.toml") {
            Ok(s) => {
                // whatever parses is valid by the same rules
                prop_assert!(s.validate().is_ok());
            }
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.starts_with("mutant.toml"), "{}", msg);
            }
        }
    }
}

//! Property tests: thousands of random valid scenarios through the whole pipeline,
//! and a fuzz-style test of the scenario parser (arbitrary bytes and mutations of the
//! shipped files). Deterministic: a fixed seed, no persistence files.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use vtol_transition::analysis::solve;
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

fn rational() -> impl Strategy<Value = Rational> {
    (
        proptest::collection::vec(coeff(), 1..4),
        prop_oneof![
            3 => Just(vec![1.0]),
            1 => (1.0..20.0f64, 0.0..1.0f64).prop_map(|(a, b)| vec![a, b]),
        ],
    )
        .prop_map(|(num, den)| Rational { num, den })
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
        .prop_map(
            |(dof, output, law, rats, (start, len, samples), init, state_form)| {
                let mut derivatives = Derivatives::default();
                for (d, r) in Derivative::ALL.into_iter().zip(rats) {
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
                    name: "random".into(),
                    model,
                    output,
                    time: TimeGrid {
                        start,
                        end: start + len,
                        samples,
                    },
                    initial,
                }
            },
        )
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
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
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

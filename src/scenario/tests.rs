use super::*;

const GOOD: &str = include_str!("../../assets/scenarios/table1-3dof-u-mw1.toml");

fn err(text: &str) -> ScenarioError {
    match Scenario::from_toml_str(text, "case.toml") {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e,
    }
}

#[test]
fn shipped_scenario_parses_and_round_trips() {
    let s = Scenario::from_toml_str(GOOD, "good.toml").expect("valid");
    assert_eq!(s.order(), 4);
    assert_eq!(s.time.samples, 2001);
    let again = Scenario::from_toml_str(&s.to_toml(), "again.toml").expect("round trip");
    assert_eq!(s, again);
}

#[test]
fn unknown_key_names_key_and_line() {
    let text = GOOD.replace("t_half = 10.0", "t_half = 10.0\nt_halff = 3.0");
    let e = err(&text);
    assert_eq!(e.key, "velocity.t_halff", "{e}");
    let line = text.lines().position(|l| l.starts_with("t_halff")).unwrap() + 1;
    assert_eq!(e.line, Some(line), "{e}");
}

/// toml reports a duplicate key as "duplicate key" under its table only (key `time`
/// for a second `time.end`, none at all at the top level): the key is now read from
/// the span, with its table.
#[test]
fn a_duplicate_key_is_named_with_its_table() {
    for (edit, key, starts) in [
        ("samples = 2001", "time.end", "end = 61.0"),
        ("dof = 3", "dof", "dof = 2"),
        (
            "X_u = { num = [-0.2] }",
            "derivatives.X_u",
            "X_u = { num = [-0.3] }",
        ),
    ] {
        let text = GOOD.replacen(edit, &format!("{edit}\n{starts}"), 1);
        let e = err(&text);
        assert_eq!(e.key, key, "{e}");
        let line = text.lines().position(|l| l.starts_with(starts)).unwrap() + 1;
        assert_eq!(e.line, Some(line), "{e}");
        assert!(e.message.contains("twice"), "{e}");
    }
}

#[test]
fn wrong_type_and_missing_key() {
    let e = err(&GOOD.replace("samples = 2001", "samples = \"many\""));
    assert!(e.key.contains("time.samples"), "{e}");
    assert!(e.line.is_some());
    let e = err(&GOOD.replace("end = 60.0\n", ""));
    assert_eq!(e.key, "time.end", "{e}");
}

#[test]
fn non_finite_and_ranges() {
    let e = err(&GOOD.replace("X_u = { num = [-0.2] }", "X_u = { num = [nan] }"));
    assert_eq!(e.key, "derivatives.X_u.num[0]", "{e}");
    let e = err(&GOOD.replace("samples = 2001", "samples = 1"));
    assert_eq!(e.key, "time.samples");
    let e = err(&GOOD.replace("end = 60.0", "end = 1.0"));
    assert_eq!(e.key, "time.end");
    let e = err(&GOOD.replace("end = 60.0", "end = inf"));
    assert_eq!(e.key, "time.end");
}

#[test]
fn initial_forms() {
    let e = err(&GOOD.replace("output = [0.0, 1.0, 0.0, 0.0]", "output = [0.0, 1.0]"));
    assert_eq!(e.key, "initial.output", "{e}");
    let e = err(&GOOD.replace(
        "output = [0.0, 1.0, 0.0, 0.0]",
        "output = [0.0, 1.0, 0.0, 0.0]\nstate = { u = 1.0, w = 0.0, theta = 0.0, q = 0.0 }",
    ));
    assert_eq!(e.key, "initial", "{e}");
    let e = err(&GOOD.replace("output = [0.0, 1.0, 0.0, 0.0]", ""));
    assert_eq!(e.key, "initial", "{e}");
}

#[test]
fn singular_law_and_vanishing_denominator() {
    let e = err(&GOOD.replace("t_half = 10.0", "t_half = -20.0"));
    assert_eq!(e.key, "velocity.t_half", "{e}");
    assert!(e.message.contains("singular"), "{e}");
    // den = 100 − V vanishes at V = 100 ft/s, inside 0 … 150.
    let e = err(&GOOD.replace("den = [10.0, 1.0]", "den = [100.0, -1.0]"));
    assert_eq!(e.key, "derivatives.Z_u.den", "{e}");
    assert!(e.message.contains("vanishes"), "{e}");
    assert!(e.message.contains("V ≈ 100.0000"), "{e}");
    // a linear denominator's zero V* against the window's range of V, from V(1 s) =
    // 150/11 ≈ 13.636 to V(60 s) = 900/7 ≈ 128.571 ft/s: refused just inside either
    // end (where V* is reached), accepted just outside
    for (v_star, inside) in [(13.6, false), (13.7, true), (128.5, true), (128.6, false)] {
        let den = format!("den = [{}, 1.0]", -v_star);
        let text = GOOD.replace("den = [10.0, 1.0]", &den);
        match Scenario::from_toml_str(&text, "case.toml") {
            Ok(_) => assert!(!inside, "V* = {v_star} accepted"),
            Err(e) => {
                assert!(inside, "V* = {v_star} refused: {e}");
                assert!(e.message.contains(&format!("V ≈ {v_star:.4}")), "{e}");
            }
        }
    }
    // den = (1 − V/100)² touches zero at V = 100 ft/s without changing sign (it had
    // been accepted, and the exact response then stopped there)
    let e = err(&GOOD.replace("den = [10.0, 1.0]", "den = [1.0, -0.02, 0.0001]"));
    assert_eq!(e.key, "derivatives.Z_u.den", "{e}");
    assert!(e.message.contains("vanishes"), "{e}");
    assert!(e.message.contains("V ≈ 100.0000"), "{e}");
    // (1 − V/100)² + 0.01 comes near zero and stays away: accepted
    let near = GOOD.replace("den = [10.0, 1.0]", "den = [1.01, -0.02, 0.0001]");
    assert!(Scenario::from_toml_str(&near, "case.toml").is_ok());
    // a key of another law
    let e = err(&GOOD.replace("t_half = 10.0", "t_half = 10.0\naccel = 2.0"));
    assert_eq!(e.key, "velocity.accel", "{e}");
}

/// A value of the wrong type is named in the file's words, not Rust's: "expected
/// struct RawRational", "expected i64" and "expected f64" had reached the user.
#[test]
fn wrong_types_are_named_in_the_file_format_s_words() {
    let cases = [
        ("dof = 3", "dof = \"three\"", "dof", "expected an integer"),
        (
            "samples = 2001",
            "samples = 2.5",
            "time.samples",
            "expected an integer",
        ),
        (
            "end = 60.0",
            "end = \"60\"",
            "time.end",
            "expected a number",
        ),
        (
            "X_u = { num = [-0.2] }",
            "X_u = -0.2",
            "derivatives.X_u",
            "expected a table { num = [...], den = [...] }",
        ),
        // inside an inline table: the key and the element, not only the line's key
        (
            "X_u = { num = [-0.2] }",
            "X_u = { num = 1.0 }",
            "derivatives.X_u.num",
            "expected an array [...]",
        ),
        (
            "X_u = { num = [-0.2] }",
            "X_u = { num = [-0.2, \"a\"] }",
            "derivatives.X_u.num[1]",
            "expected a number",
        ),
        (
            "X_u = { num = [-0.2] }",
            "X_u = { num = [-0.2], den = [1.0, \"b\"] }",
            "derivatives.X_u.den[1]",
            "expected a number",
        ),
        (
            "output = [0.0, 1.0, 0.0, 0.0]",
            "state = { u = 1.0, w = \"0\", theta = 0.0, q = 0.0 }",
            "initial.state.w",
            "expected a number",
        ),
    ];
    for (from, to, key, words) in cases {
        assert!(GOOD.contains(from), "{from}");
        let e = err(&GOOD.replace(from, to));
        assert_eq!(e.key, key, "{to}: {e}");
        assert!(e.message.contains(words), "{to}: {e}");
        for rust in ["struct", "Raw", "i64", "f64", "sequence"] {
            assert!(!e.message.contains(rust), "{to}: {e}");
        }
    }
}

/// Every missing component of `initial.state` is named at once (serde named only
/// the first: "missing field `w`").
#[test]
fn a_partial_initial_state_names_all_it_lacks() {
    let from = "output = [0.0, 1.0, 0.0, 0.0]";
    assert!(GOOD.contains(from));
    let e = err(&GOOD.replace(from, "state = { u = 1.0, theta = 0.1 }"));
    assert_eq!(e.key, "initial.state", "{e}");
    assert!(e.message.contains("missing `w` and `q`"), "{e}");
    let e = err(&GOOD.replace(from, "state = { q = 0.0 }"));
    assert!(e.message.contains("missing `u`, `w` and `theta`"), "{e}");
    // complete, it parses; a non-finite component is still named on its own
    let full = GOOD.replace(from, "state = { u = 1.0, w = 0.0, theta = 0.1, q = 0.0 }");
    assert!(Scenario::from_toml_str(&full, "case.toml").is_ok());
    let e = err(&GOOD.replace(from, "state = { u = nan, w = 0.0, theta = 0.1, q = 0.0 }"));
    assert_eq!(e.key, "initial.state.u", "{e}");
}

#[test]
fn message_names_file_key_and_line() {
    let e = err(&GOOD.replace("dof = 3", "dof = 5"));
    let text = e.to_string();
    assert!(text.starts_with("case.toml:"), "{text}");
    assert!(text.contains("`dof`"), "{text}");
    assert_eq!(e.line, Some(2));
}

/// The spacing of f64 times in the warning, against the binary exponent: 1e8 lies in
/// [2^26, 2^27), where consecutive doubles are 2^(26−52) apart; 1e4 in [2^13, 2^14).
#[test]
fn time_resolution_is_the_spacing_of_doubles_over_the_step() {
    let grid = |start: f64| TimeGrid {
        start,
        end: start + 60.0,
        samples: 2001,
    };
    let far = grid(1e8);
    assert_eq!(far.resolution(), 2f64.powi(26 - 52) / far.step());
    let near = grid(1e4);
    assert_eq!(near.resolution(), 2f64.powi(13 - 52) / near.step());
    assert!(far.resolution_warning().is_some());
    assert!(near.resolution_warning().is_none());
    // the message gives the spacing in seconds and as a fraction of the step
    let text = far.resolution_warning().unwrap();
    assert!(text.contains("1.5e-8 s apart"), "{text}");
    assert!(text.contains("5.0e-7 of the grid step"), "{text}");
}

/// A schedule that goes below V = 0 is warned of, with where; the paper's schedules
/// (from hover, V = 0 exactly at t = 0) and every shipped one are not.
#[test]
fn a_schedule_that_flies_backwards_is_warned_of() {
    use crate::analysis::fixtures::shipped;
    let negative = |s: &Scenario| s.warnings().into_iter().find(|w| w.contains("negative"));
    for name in [
        "table1-2dof-u",
        "table1-3dof-u-mw1",
        "table1-3dof-theta-mw1",
    ] {
        assert_eq!(negative(&shipped(name)), None, "{name}");
    }
    let with_law = |law: &str| {
        let text = GOOD.replace(
            "law = \"hyperbolic\"\nv0 = 0.0\nv1 = 150.0\nt_half = 10.0",
            law,
        );
        assert_ne!(text, GOOD, "the law's lines are in the shipped file");
        Scenario::from_toml_str(&text, "back.toml").unwrap()
    };
    // decelerating through hover: from 50 ft/s at 0.9 ft/s², V = 0 at t = 55.6 s
    // (not much further: Z_u's denominator 10 + V vanishes at V = −10 ft/s, an error)
    let s = with_law("law = \"linear\"\nv0 = 50.0\naccel = -0.9");
    let hit = negative(&s).expect("a warning");
    assert!(hit.contains("from t = 55.556 s to t = 60 s"), "{hit}");
    assert!(hit.contains("V = -4.0000 ft/s at t = 60 s"), "{hit}");
    // backwards from the start (V(1) = −3.95 ft/s), forward from t = 100 atanh(1/21)
    let s = with_law("law = \"tanh\"\nv0 = -5.0\nv1 = 100.0\nt_scale = 100.0");
    let hit = negative(&s).expect("a warning");
    let tz = 100.0 * (1.0f64 / 21.0).atanh();
    assert!(
        hit.contains(&format!("from t = 1 s to t = {tz:.3} s")),
        "{hit}"
    );
    // forward throughout, decelerating: no warning
    let s = with_law("law = \"linear\"\nv0 = 150.0\naccel = -2.0");
    assert_eq!(negative(&s), None);
}

//! The command line contract: exit codes, one clear message, the JSON schema.

use std::process::Command;

fn vtol() -> Command {
    Command::new(env!("CARGO_BIN_EXE_vtol"))
}

fn asset(name: &str) -> String {
    format!("{}/assets/scenarios/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// `vtol export` of a shipped scenario with text replacements (each must apply),
/// written as `name` in a fresh temporary folder.
fn export_edited(asset_name: &str, name: &str, edits: &[(&str, &str)]) -> std::process::Output {
    let dir = std::env::temp_dir().join(format!("vtol-cli-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    let mut text = std::fs::read_to_string(asset(asset_name)).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{asset_name} has no `{from}`");
        text = text.replace(from, to);
    }
    std::fs::write(&path, text).unwrap();
    let out = vtol()
        .args(["export", path.to_str().unwrap()])
        .output()
        .unwrap();
    // (left behind, every run of the suite had added seven folders to the temp dir)
    std::fs::remove_dir_all(&dir).ok();
    out
}

#[test]
fn export_writes_the_schema_without_nan() {
    let out = vtol()
        .args(["export", &asset("table1-3dof-u-mw1.toml")])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(!text.contains("NaN"));
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    for key in [
        "name",
        "dof",
        "output",
        "order",
        "t",
        "velocity",
        "coefficients",
        "roots",
        "clocks",
        "responses",
        "state",
        "transition_points",
        "singular_points",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    for key in ["exact", "frozen", "fast", "composite", "composite_gamma1"] {
        assert_eq!(v["responses"][key].as_array().unwrap().len(), 2001, "{key}");
    }
    assert_eq!(v["order"], 4);
    assert_eq!(v["roots"][0].as_array().unwrap().len(), 4);
    assert_eq!(v["singular_points"].as_array().unwrap().len(), 1);
}

#[test]
fn export_prints_the_analysis_warnings() {
    // started at t = 0.01, next to the singular point at t = 0, the frozen solution
    // of 3-DOF u M_w (i) overflows inside the window: the export succeeds, the JSON
    // carries the warning, and stderr prints it once, naming the file
    let out = export_edited(
        "table1-3dof-u-mw1.toml",
        "early.toml",
        &[
            ("start = 1.0", "start = 0.01"),
            ("end = 60.0", "end = 12.0"),
            ("samples = 2001", "samples = 1200"),
        ],
    );
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err.lines().filter(|l| l.contains("overflows")).collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(
        lines[0].starts_with("warning: ") && lines[0].contains("early.toml: the frozen"),
        "{err}"
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let warnings = v["warnings"].as_array().unwrap();
    assert!(warnings.iter().any(|w| {
        w.as_str()
            .unwrap()
            .contains("frozen approximation overflows")
    }));
}

#[test]
fn bad_scenario_exits_2_naming_file_key_and_line() {
    let out = export_edited(
        "table1-2dof-u.toml",
        "bad.toml",
        &[("samples = 2001", "samples = -3")],
    );
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.toml:") && err.contains("time.samples"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "one message: {err}");
    assert!(!err.contains("panicked"));
}

/// The analysis's errors about the file name its key and line too (they had no line).
#[test]
fn singular_start_exits_2_with_key_and_line() {
    let out = export_edited(
        "table1-3dof-u-mw1.toml",
        "singular.toml",
        &[("start = 1.0", "start = 0.0")],
    );
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    let line = line_of("table1-3dof-u-mw1.toml", "start = ");
    assert!(
        err.contains(&format!("singular.toml:{line}:")) && err.contains("key `time.start`"),
        "{err}"
    );
    assert!(err.contains("singular"), "{err}");
}

/// Initial values so large that the state they map to overflows: said so, at
/// `initial.output`'s line (the message had blamed a singular O, 9.3e-3 of its bound).
#[test]
fn overflowing_initial_values_exit_2_with_key_and_line() {
    let out = export_edited(
        "table1-3dof-u-mw1.toml",
        "huge.toml",
        &[(
            "output = [0.0, 1.0, 0.0, 0.0]",
            "output = [1e308, -1e308, 1e308, 1e308]",
        )],
    );
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    let line = line_of("table1-3dof-u-mw1.toml", "output = [");
    assert!(
        err.contains(&format!("huge.toml:{line}:")) && err.contains("key `initial.output`"),
        "{err}"
    );
    assert!(
        err.contains("not finite") && !err.contains("singular"),
        "{err}"
    );
}

/// An output that misses part of the state (M_w and Z_u zero in 3-DOF u: O has rank
/// 3 everywhere): its initial values cannot fix the state, exit 2 at
/// `initial.output`; given the state instead, the export runs (exit 0) and warns of
/// the rank once, with no singular points (each sample had been listed as one).
#[test]
fn an_output_blind_to_part_of_the_state_exits_2_or_warns() {
    let blind = [
        (
            "M_w = { num = [0.0, 1.3333333333333333e-4, -1.6666666666666667e-6] }",
            "",
        ),
        ("Z_u = { num = [0.0, -0.25], den = [10.0, 1.0] }", ""),
    ];
    let out = export_edited("table1-3dof-u-mw1.toml", "blind.toml", &blind);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    let line = line_of("table1-3dof-u-mw1.toml", "output = [");
    assert!(
        err.contains(&format!("blind.toml:{line}:"))
            && err.contains("key `initial.output`")
            && err.contains("rank 3 of 4"),
        "{err}"
    );
    let state = (
        "output = [0.0, 1.0, 0.0, 0.0]",
        "state = { u = 1.0, w = 0.0, theta = 0.0, q = 0.0 }",
    );
    let out = export_edited(
        "table1-3dof-u-mw1.toml",
        "blind-state.toml",
        &[blind[0], blind[1], state],
    );
    assert_eq!(out.status.code(), Some(0));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.matches("rank 3 of 4").count(), 1, "{err}");
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(json["singular_points"].as_array().map(Vec::len), Some(0));
    assert!(
        json["responses"]["exact"]
            .as_array()
            .unwrap()
            .iter()
            .all(|y| y.is_f64())
    );
}

/// A window whose grid would overflow: exit 2 at `time.end` (it had exported a
/// grid of nulls and warnings at t = inf).
#[test]
fn a_window_too_long_to_sample_exits_2() {
    let out = export_edited(
        "table1-2dof-u.toml",
        "long.toml",
        &[("end = 60.0", "end = 1e308")],
    );
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("key `time.end`") && err.contains("too long"),
        "{err}"
    );
}

/// The 1-based line of the first line of shipped scenario `name` containing `text`.
fn line_of(name: &str, text: &str) -> usize {
    let file = std::fs::read_to_string(asset(name)).unwrap();
    file.lines().position(|l| l.contains(text)).unwrap() + 1
}

#[test]
fn missing_file_and_bad_arguments() {
    let out = vtol()
        .args(["export", "/nonexistent/x.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/x.toml"));
    let out = vtol().args(["export"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn bench_prints_the_contract_line() {
    let out = vtol()
        .args(["bench", &asset("table1-2dof-u.toml"), "--repeat", "3"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let last = text.lines().last().unwrap();
    assert!(last.starts_with("recompute_ms median="), "{last}");
    assert!(last.contains(" min=") && last.contains(" max=") && last.ends_with("samples=2001"));
}

/// Arguments a sweep of bad input found unchecked: a repeat count that overflowed
/// the timing buffers (a panic with a backtrace) or ran for ever, `--repeat 0`
/// (silently once), a cursor that is not a time of the window, and a "scenario"
/// that never ends (`/dev/zero`, read until memory ran out). Each is now exit 2 with
/// a message that names the argument or the file.
#[test]
fn out_of_range_arguments_and_endless_files_exit_2() {
    for repeat in ["0", "18446744073709551615", "1000001"] {
        let out = vtol()
            .args(["bench", &asset("table1-2dof-u.toml"), "--repeat", repeat])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "--repeat {repeat}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("--repeat") && !err.contains("panicked"),
            "{err}"
        );
    }
    let png = std::env::temp_dir().join(format!("vtol-cursor-{}.png", std::process::id()));
    for cursor in ["NaN", "1e300", "-5"] {
        let out = vtol()
            .args(["render", &asset("table1-2dof-u.toml"), "--view", "locus"])
            .args([
                "--out",
                png.to_str().unwrap(),
                &format!("--cursor={cursor}"),
            ])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "--cursor {cursor}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("--cursor"));
        assert!(!png.exists(), "an image was written for --cursor {cursor}");
    }
    // the 2-DOF u equation is of order 3: branches 0 … 2
    let out = vtol()
        .args(["render", &asset("table1-2dof-u.toml"), "--view", "surface"])
        .args(["--out", png.to_str().unwrap(), "--mode", "3"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "--mode 3");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--mode 3") && err.contains("0 … 2"), "{err}");
    assert!(!png.exists(), "an image was written for --mode 3");
    if std::path::Path::new("/dev/zero").exists() {
        let out = vtol().args(["export", "/dev/zero"]).output().unwrap();
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("/dev/zero") && err.contains("not a scenario"),
            "{err}"
        );
    }
    let bad = std::env::temp_dir().join(format!("vtol-utf8-{}.toml", std::process::id()));
    std::fs::write(&bad, b"name = \"x\"\ndof = 2\nna\xffme = 1\n").unwrap();
    let out = vtol()
        .args(["export", bad.to_str().unwrap()])
        .output()
        .unwrap();
    std::fs::remove_file(&bad).ok();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(":3:3:") && err.contains("UTF-8"), "{err}");
}

#[test]
fn summary_prints_every_file_and_names_the_bad_one() {
    let out = vtol()
        .args(["summary", &asset("table1-2dof-u.toml")])
        .args(["/nonexistent/x.toml", &asset("table1-3dof-u-mw1.toml")])
        .output()
        .unwrap();
    // the good files are summarised on either side of the bad one, and the exit
    // status is that of the bad input
    assert_eq!(out.status.code(), Some(2));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("order 3 in u (dof 2)"), "{text}");
    assert!(text.contains("order 4 in u (dof 3)"), "{text}");
    assert!(text.contains("singular    t = 11.4286 s"), "{text}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("/nonexistent/x.toml") && !err.contains("panicked"),
        "{err}"
    );
    let out = vtol().arg("summary").output().unwrap();
    assert_eq!(out.status.code(), Some(2), "no file");
    let out = vtol()
        .args(["summary", &asset("table1-2dof-w.toml")])
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("warnings    none"));
}

//! Bad presets through the built binary: each error names the file, the line and column, the
//! key path and the offending text, and exits with status 2 — never a panic or a backtrace.
//! Divergence: the diverge-demo preset exits with status 3, with the cause in text and JSON.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use predicates::prelude::*;

const NOMINAL: &str = include_str!("../../presets/nominal.toml");

fn armlab() -> Command {
    let mut c = Command::cargo_bin("armlab").expect("the armlab binary is built");
    // A panic would print a backtrace with this set: the tests below would see it.
    c.env("RUST_BACKTRACE", "1");
    c
}

/// Writes `text` as `name` into a fresh temporary folder; returns the folder and the path.
fn preset_file(name: &str, text: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    (dir, path)
}

/// `text` with the value of `key` in `[table]` replaced by `value` (the rest of that line,
/// comment included, goes). Keeps the tests independent of the presets' tuned values.
fn set(text: &str, table: &str, key: &str, value: &str) -> String {
    let header = format!("[{table}]");
    let mut in_table = table.is_empty();
    let mut done = false;
    let mut out = String::new();
    for line in text.lines() {
        if line.starts_with('[') {
            in_table = line.split_whitespace().next() == Some(header.as_str());
        }
        let is_key = line
            .strip_prefix(key)
            .is_some_and(|r| r.trim_start().starts_with('='));
        if in_table && is_key && !done {
            out.push_str(&format!("{key} = {value}\n"));
            done = true;
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    assert!(done, "no {key} in [{table}]");
    out
}

/// `text` without the line of `key` in `[table]`.
fn unset(text: &str, table: &str, key: &str) -> String {
    let marked = set(text, table, key, "REMOVED");
    marked
        .lines()
        .filter(|l| *l != format!("{key} = REMOVED"))
        .map(|l| format!("{l}\n"))
        .collect()
}

/// Runs `armlab run <file>`, expects status 2 and returns stderr.
fn refused(path: &Path) -> String {
    let out = armlab().arg("run").arg(path).output().unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert!(
        out.stdout.is_empty(),
        "nothing on stdout for a refused preset"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!stderr.contains("backtrace"), "{stderr}");
    stderr
}

/// The 1-based line of the first line of `text` that starts with `start`.
fn line_of(text: &str, start: &str) -> usize {
    text.lines()
        .position(|l| l.starts_with(start))
        .unwrap_or_else(|| panic!("no line starts with {start:?}"))
        + 1
}

#[test]
fn toml_syntax_error_names_line_column_and_text() {
    let text = set(NOMINAL, "sim", "dt_s", "= 0.001");
    let (_d, path) = preset_file("syntax.toml", &text);
    let err = refused(&path);
    let line = line_of(&text, "dt_s = =");
    let want = format!("error: {}: line {line}, column 8: ", path.display());
    assert!(err.starts_with(&want), "{err}");
    assert!(err.contains("  | dt_s = = 0.001"), "{err}");
}

#[test]
fn unknown_key_suggests_the_nearest_valid_key() {
    let text =
        set(NOMINAL, "sim", "duration_s", "30.0").replace("duration_s = 30.0", "duraton_s = 30.0");
    let (_d, path) = preset_file("unknown.toml", &text);
    let err = refused(&path);
    let line = line_of(&text, "duraton_s");
    let want = format!(
        "error: {}: line {line}, column 1: sim.duraton_s: unknown key",
        path.display()
    );
    assert!(err.starts_with(&want), "{err}");
    assert!(err.contains("did you mean `sim.duration_s`?"), "{err}");
    assert!(err.contains("  | duraton_s = 30.0"), "{err}");
}

#[test]
fn unknown_table_suggests_the_nearest_table() {
    let text = NOMINAL.replace("[fuzzy]", "[fuzy]");
    let (_d, path) = preset_file("table.toml", &text);
    let err = refused(&path);
    let line = line_of(&text, "[fuzy]");
    assert!(
        err.contains(&format!("line {line}, column 2: fuzy: unknown key")),
        "{err}"
    );
    assert!(err.contains("did you mean `fuzzy`?"), "{err}");
}

#[test]
fn wrong_type_names_the_key_and_the_expected_type() {
    let text = set(NOMINAL, "plant", "m2", "\"heavy\"");
    let (_d, path) = preset_file("type.toml", &text);
    let err = refused(&path);
    let line = line_of(&text, "m2 = \"heavy\"");
    let want = format!(
        "error: {}: line {line}, column 6: plant.m2: invalid type: string \"heavy\", expected a number",
        path.display()
    );
    assert!(err.starts_with(&want), "{err}");
    assert!(err.contains("  | m2 = \"heavy\""), "{err}");
}

#[test]
fn missing_key_names_its_full_path_and_its_table() {
    let text = unset(NOMINAL, "plant", "m2");
    assert_eq!(text.lines().count() + 1, NOMINAL.lines().count());
    let (_d, path) = preset_file("missing.toml", &text);
    let err = refused(&path);
    let line = line_of(&text, "[plant]");
    let want = format!(
        "error: {}: line {line}, column 1: plant.m2: missing required key `m2` in [plant]",
        path.display()
    );
    assert!(err.starts_with(&want), "{err}");
    assert!(err.contains("  | [plant]"), "{err}");
}

#[test]
fn missing_top_level_table_is_named() {
    // The preset without its [fnn] table.
    let cut = NOMINAL.find("[fnn]").unwrap();
    let end = NOMINAL[cut..].find("\n[").map(|e| cut + e + 1).unwrap();
    let without = format!("{}{}", &NOMINAL[..cut], &NOMINAL[end..]);
    assert!(!without.contains("[fnn]") && without.contains("[measures]"));
    let (_d, path) = preset_file("nofnn.toml", &without);
    let err = refused(&path);
    assert!(
        err.contains("line 1, column 1: fnn: missing required key `fnn` at the top level"),
        "{err}"
    );
}

#[test]
fn array_of_the_wrong_length_is_refused() {
    let text = set(NOMINAL, "computed_torque", "kp", "[250, 280, 10]");
    let (_d, path) = preset_file("len.toml", &text);
    let err = refused(&path);
    let line = line_of(&text, "kp = ");
    assert!(
        err.contains(&format!(
            "line {line}, column 17: computed_torque.kp: invalid length 3"
        )),
        "{err}"
    );
}

#[test]
fn every_out_of_range_value_is_reported_together_with_its_line() {
    let mut text = NOMINAL.to_string();
    for (table, key, value) in [
        ("sim", "dt_s", "0.05"),
        ("sim", "duration_s", "nan"),
        ("plant", "m1", "-0.5"),
        ("plant", "j2", "-1.0"),
        ("plant", "tau_max", "inf"),
        ("fnn", "p", "16"),
        ("fnn", "width", "[0.7, 0.0]"),
    ] {
        text = set(&text, table, key, value);
    }
    let (_d, path) = preset_file("ranges.toml", &text);
    let err = refused(&path);
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("error: ")).collect();
    let expect = [
        (
            "dt_s",
            "sim.dt_s: 0.05 is out of range (allowed: 0 < dt_s <= 0.01)",
        ),
        (
            "duration_s",
            "sim.duration_s: NaN is not a finite number (allowed: 0 < duration_s <= 3600)",
        ),
        ("m1 = -0.5", "plant.m1: -0.5 is out of range (allowed: > 0)"),
        ("j2 = -1.0", "plant.j2: -1 is out of range (allowed: >= 0)"),
        (
            "tau_max",
            "plant.tau_max: inf is not a finite number (allowed: > 0)",
        ),
        (
            "p = 16",
            "fnn.p: 16 is out of range (allowed: 2 <= p <= 15)",
        ),
        ("width", "fnn.width[2]: 0 is out of range (allowed: > 0)"),
    ];
    assert_eq!(lines.len(), expect.len(), "{err}");
    for (start, msg) in expect {
        let line = line_of(&text, start);
        let hit = lines
            .iter()
            .find(|l| l.contains(msg))
            .unwrap_or_else(|| panic!("missing {msg:?} in\n{err}"));
        assert!(
            hit.starts_with(&format!("error: {}: line {line}, column ", path.display())),
            "{hit}"
        );
    }
    // In file order.
    let seen: Vec<usize> = lines
        .iter()
        .map(|l| {
            let rest = l.split(": line ").nth(1).unwrap();
            rest.split(',').next().unwrap().parse().unwrap()
        })
        .collect();
    let sorted = {
        let mut s = seen.clone();
        s.sort();
        s
    };
    assert_eq!(seen, sorted);
}

#[test]
fn missing_file_and_folder_are_refused_by_name() {
    let out = armlab()
        .args(["run", "no/such/preset.toml"])
        .assert()
        .code(2);
    let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(
        err.starts_with("error: no/such/preset.toml: no such file, and no built-in preset"),
        "{err}"
    );
    let dir = tempfile::tempdir().unwrap();
    armlab()
        .arg("run")
        .arg(dir.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains("not a file"));
}

#[test]
fn binary_garbage_is_refused_not_panicked_on() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("garbage.toml");
    std::fs::write(&path, [0xff, 0xfe, 0x00, 0x5b, 0x80]).unwrap();
    let err = refused(&path);
    assert!(
        err.contains("line 1, column 1: not UTF-8 text (byte 0 is 0xff)"),
        "{err}"
    );
    let (_d, path) = preset_file("empty.toml", "");
    let err = refused(&path);
    assert!(err.contains("missing required key `name`"), "{err}");
}

#[test]
fn bad_flag_is_status_2() {
    armlab()
        .args(["run", "nominal", "--no-such-flag"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--no-such-flag"));
}

#[test]
fn diverge_demo_diverges_with_status_3_and_the_other_runs_on() {
    let out = armlab()
        .args(["run", "presets/diverge-demo.toml"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3));
    let stdout = String::from_utf8(out.stdout).unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stdout.contains("fuzzy + FNN DIVERGED at t = 0.001 s: joint 1 speed"),
        "{stdout}"
    );
    assert!(stdout.contains("exceeds 1e3 rad/s"), "{stdout}");
    assert!(!stdout.contains("computed torque DIVERGED"), "{stdout}");
    // Fuzzy + FNN's measures are n/a, computed torque's are numbers.
    let rows: Vec<&str> = stdout.lines().collect();
    let ff = rows
        .iter()
        .position(|l| l.starts_with("fuzzy + FNN"))
        .unwrap();
    let ct = rows
        .iter()
        .position(|l| l.starts_with("computed torque"))
        .unwrap();
    // The four paper measures and tv.
    assert_eq!(rows[ff].matches("n/a").count(), 5, "{}", rows[ff]);
    assert_eq!(rows[ff + 1].matches("n/a").count(), 5, "{}", rows[ff + 1]);
    assert!(!rows[ct].contains("n/a"), "{}", rows[ct]);
    // The diagnostic names the controller, its time and cause (issue 13: no "see above").
    assert!(
        stderr.contains("error: fuzzy + FNN diverged at t = 0.001 s: "),
        "{stderr}"
    );
}

#[test]
fn diverge_demo_json_reports_status_and_nulls() {
    let out = armlab()
        .args(["run", "diverge-demo", "--json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ff = &v["controllers"]["fuzzy_fnn"];
    let ct = &v["controllers"]["computed_torque"];
    assert_eq!(ff["status"]["state"], "diverged");
    assert_eq!(ff["status"]["cause"]["kind"], "velocity");
    assert!((ff["status"]["t_s"].as_f64().unwrap() - 0.001).abs() < 1e-12);
    assert!(ff["msse"][0].is_null() && ff["mse"][1].is_null());
    assert_eq!(ct["status"]["state"], "ok");
    assert_eq!(ct["steps"], 30000);
    assert!(ct["msse"][0].as_f64().unwrap() > 0.0);
}

#[test]
fn a_good_preset_exits_0() {
    armlab()
        .args(["run", "nominal", "--json"])
        .assert()
        .code(0)
        .stdout(predicate::str::contains("\"state\": \"ok\""));
}

/// A preset where a command goes (`armlab case1-m2-7`) is clap's error, exit 2, with a tip that
/// names the two commands that take it; any other unknown word gets no tip.
#[test]
fn a_preset_in_place_of_a_command_gets_a_tip() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_armlab"))
        .arg("case1-m2-7")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("unrecognized subcommand 'case1-m2-7'"),
        "{err}"
    );
    assert!(
        err.contains("tip: to open a preset in the workbench: armlab tui case1-m2-7"),
        "{err}"
    );
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_armlab"))
        .arg("bogus")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!String::from_utf8_lossy(&out.stderr).contains("tip:"));
}

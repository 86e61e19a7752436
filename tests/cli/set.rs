//! `--set KEY=VALUE` overrides and `[lab] controllers` through the built binary: overrides go
//! through the registry's validation, a bad one is exit 2 naming the flag, and a preset runs the
//! controllers it names (JSON keys and CSV file names by controller).

use assert_cmd::Command;

const NOMINAL: &str = include_str!("../../presets/nominal.toml");

fn armlab() -> Command {
    let mut c = Command::cargo_bin("armlab").expect("the armlab binary is built");
    c.env("RUST_BACKTRACE", "1");
    c
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = armlab().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Runs with the arguments, expects exit 2, nothing on stdout, and returns stderr.
fn refused(args: &[&str]) -> String {
    let out = armlab().args(args).output().unwrap();
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(out.stdout.is_empty());
    assert!(!err.contains("panicked"), "{err}");
    err
}

#[test]
fn an_override_changes_the_run_and_the_reported_parameters() {
    let base = json(&["run", "nominal", "--json"]);
    let tuned = json(&[
        "run",
        "nominal",
        "--json",
        "--set",
        "plant.m2=3",
        "--set",
        "computed_torque.kp=[300, 280]",
        "--set",
        "computed_torque.kv[2]=40",
    ]);
    let p = &tuned["params"];
    assert_eq!(p["plant"]["m2"], 3.0);
    assert_eq!(
        p["computed_torque"]["kp"],
        serde_json::json!([300.0, 280.0])
    );
    assert_eq!(p["computed_torque"]["kv"][1], 40.0);
    assert_eq!(
        p["computed_torque"]["kv"][0],
        base["params"]["computed_torque"]["kv"][0]
    );
    let msse = |v: &serde_json::Value| v["controllers"]["computed_torque"]["msse"][0].as_f64();
    assert_ne!(msse(&base), msse(&tuned));
}

#[test]
fn bad_overrides_name_the_flag_and_the_cause() {
    for (arg, want) in [
        (
            "plant.m2=abc",
            "error: --set plant.m2=abc: expected a number",
        ),
        (
            "plant.m2=-1",
            "error: --set plant.m2=-1: plant.m2: -1 is out of range (allowed: > 0)",
        ),
        (
            "plant.mass=1",
            "error: --set plant.mass=1: unknown key plant.mass",
        ),
        ("plant.m2", "error: --set plant.m2: expected KEY=VALUE"),
        (
            "fnn.width=[1]",
            "error: --set fnn.width=[1]: expected an array of 2 numbers",
        ),
        (
            "sim.dt_s=nan",
            "error: --set sim.dt_s=nan: sim.dt_s: NaN is not a finite number",
        ),
        (
            "lab.controllers=lqr",
            "error: --set lab.controllers=lqr: unknown controller `lqr`",
        ),
        (
            "lab.controllers=pid,pid",
            "error: --set lab.controllers=pid,pid: lab.controllers: `pid` is listed twice",
        ),
        (
            "lab.controllers=[]",
            "error: --set lab.controllers=[]: lab.controllers: the set is empty",
        ),
        (
            "fuzzy.labels=8",
            "error: --set fuzzy.labels=8: fuzzy.labels: 8 is out of range (allowed: odd, 3 <= labels <= 99)",
        ),
    ] {
        let err = refused(&["run", "nominal", "--set", arg]);
        assert!(err.starts_with(want), "{arg}: {err}");
    }
}

#[test]
fn the_workbench_takes_the_same_overrides_and_refuses_bad_ones_before_the_terminal() {
    let err = refused(&["tui", "nominal", "--set", "plant.m2=abc"]);
    assert!(
        err.starts_with("error: --set plant.m2=abc: expected a number"),
        "{err}"
    );
    let err = refused(&["--set", "fuzzy.ge=0"]);
    assert!(err.contains("fuzzy.ge: 0 is out of range"), "{err}");
}

#[test]
fn a_preset_runs_the_controllers_it_names_in_the_one_order() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("two.toml");
    let text = NOMINAL.replacen(
        "\n[sim]",
        "\n[lab]\ncontrollers = [\"pid\", \"fuzzy\"]\n\n[sim]",
        1,
    );
    std::fs::write(&path, text).unwrap();
    let out = armlab()
        .args(["run", path.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let keys: Vec<&String> = v["controllers"].as_object().unwrap().keys().collect();
    assert_eq!(keys, ["fuzzy", "pid"], "display order, whatever the file's");
    let exp = dir.path().join("out");
    std::fs::create_dir(&exp).unwrap();
    armlab()
        .args([
            "run",
            path.to_str().unwrap(),
            "--export",
            exp.to_str().unwrap(),
        ])
        .assert()
        .success();
    let mut names: Vec<String> = std::fs::read_dir(&exp)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["two-fuzzy.csv", "two-pid.csv", "two.meta.json"]);
    // The fuzzy-only controller's CSV has no τfn columns; the PID's neither.
    let head = std::fs::read_to_string(exp.join("two-fuzzy.csv")).unwrap();
    assert!(
        head.lines()
            .next()
            .unwrap()
            .ends_with("tau2_nm,dq1_rad_s,dq2_rad_s,clamped1,clamped2")
    );
}

#[test]
fn an_unknown_controller_in_a_preset_is_located() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    let text = NOMINAL.replacen(
        "\n[sim]",
        "\n[lab]\ncontrollers = [\"fuzzy\", \"lqr\"]\n\n[sim]",
        1,
    );
    std::fs::write(&path, &text).unwrap();
    let err = refused(&["run", path.to_str().unwrap()]);
    let line = text
        .lines()
        .position(|l| l.starts_with("controllers"))
        .unwrap()
        + 1;
    assert!(
        err.contains(&format!(
            "line {line}, column 25: lab.controllers: unknown controller `lqr`"
        )),
        "{err}"
    );
}

/// `run --jobs`: one thread (lockstep) or several (controllers side by side) print the same
/// bytes, table and JSON; a count out of range is refused, naming the flag and the range.
#[test]
fn run_jobs_change_the_threads_not_the_results() {
    let four = r#"lab.controllers=["fuzzy_fnn","computed_torque","fuzzy","pid"]"#;
    let base = ["run", "nominal", "--set", "sim.duration_s=3", "--set", four];
    let out = |extra: &[&str]| {
        let o = armlab().args(base).args(extra).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        o.stdout
    };
    for json in [&[][..], &["--json"][..]] {
        let one = out(&[json, &["--jobs", "1"]].concat());
        assert!(!one.is_empty());
        for jobs in ["2", "4", "1024"] {
            assert_eq!(
                out(&[json, &["--jobs", jobs]].concat()),
                one,
                "--jobs {jobs}"
            );
        }
        assert_eq!(out(json), one, "the default --jobs");
    }
    for bad in ["0", "1025", "two", "-1"] {
        let err = refused(&["run", "nominal", &format!("--jobs={bad}")]);
        assert!(err.contains("--jobs"), "{err}");
    }
    assert!(refused(&["run", "nominal", "--jobs", "0"]).contains("1..=1024"));
    // An export records the lockstep steps, a recorded run replays as recorded.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let err = refused(&["run", "nominal", "--jobs", "2", "--export", d]);
    assert!(
        err.contains("'--jobs <J>' cannot be used with '--export <DIR>'"),
        "{err}"
    );
    assert_eq!(std::fs::read_dir(d).unwrap().count(), 0);
    let status = armlab()
        .args(["run", "nominal", "--set", "sim.duration_s=1", "--export", d])
        .output()
        .unwrap();
    assert!(status.status.success());
    let sidecar = dir.path().join("nominal.meta.json");
    let err = refused(&["run", sidecar.to_str().unwrap(), "--jobs", "2"]);
    assert!(
        err.contains("nominal.meta.json: a recorded run replays in lockstep"),
        "{err}"
    );
    assert!(err.contains("--jobs does not apply"), "{err}");
}

/// `run --json` prints the same object with `--export` as without, rule usage included; the
/// sidecar is the same either way (it carries no rule counts).
#[test]
fn an_exporting_run_prints_the_same_json_and_writes_the_same_sidecar() {
    let base = ["run", "nominal", "--set", "sim.duration_s=2"];
    let plain = json(&[&base[..], &["--json"]].concat());
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let (da, db) = (a.path().to_str().unwrap(), b.path().to_str().unwrap());
    let exported = json(&[&base[..], &["--json", "--export", da]].concat());
    assert_eq!(exported, plain);
    // Per joint: the rules that fired, and those that never did.
    assert!(
        plain["controllers"]["fuzzy_fnn"]["rules"][1]["fired"].is_array(),
        "{plain}"
    );
    let out = armlab().args(base).args(["--export", db]).output().unwrap();
    assert!(out.status.success());
    for f in [
        "nominal.meta.json",
        "nominal-fuzzy_fnn.csv",
        "nominal-computed_torque.csv",
    ] {
        let (x, y) = (a.path().join(f), b.path().join(f));
        assert_eq!(
            std::fs::read(&x).unwrap(),
            std::fs::read(&y).unwrap(),
            "{f}"
        );
    }
}

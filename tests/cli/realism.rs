//! The realism options (`[sensor]`, `[actuator]`) and tv through the built binary: bad values in
//! a preset are status 2 naming the file, line, key and range (NaN included); `run --json`
//! carries tv and the options only when set; and a noisy sweep row reproduces alone from the
//! command its summary prints.

use assert_cmd::Command;

fn armlab(dir: &std::path::Path) -> Command {
    let mut c = Command::cargo_bin("armlab").expect("the armlab binary is built");
    c.current_dir(dir);
    c
}

const NOMINAL: &str = include_str!("../../presets/nominal.toml");

#[test]
fn bad_realism_values_in_a_preset_name_file_line_key_and_range() {
    let dir = tempfile::tempdir().unwrap();
    for (table, line, key, range) in [
        (
            "[sensor]",
            "noise_rad = [nan, 0.0]",
            "sensor.noise_rad[1]",
            "0 <= noise_rad <= 1",
        ),
        (
            "[sensor]",
            "noise_rad = [0.0, 2.0]",
            "sensor.noise_rad[2]",
            "0 <= noise_rad <= 1",
        ),
        (
            "[sensor]",
            "delay_steps = 1001",
            "sensor.delay_steps",
            "0 <= delay_steps <= 1000",
        ),
        (
            "[sensor]",
            "seed = 9007199254740992",
            "sensor.seed",
            "<= 9007199254740991",
        ),
        (
            "[sensor]",
            "filter_hz = inf",
            "sensor.filter_hz",
            "0 <= filter_hz <= 1e6",
        ),
        (
            "[actuator]",
            "lag_s = -0.001",
            "actuator.lag_s",
            "0 <= lag_s <= 10",
        ),
        (
            "[actuator]",
            "lag_s = nan",
            "actuator.lag_s",
            "0 <= lag_s <= 10",
        ),
    ] {
        let text = format!("{NOMINAL}\n{table}\n{line}\n");
        let at = text.lines().count();
        let path = dir.path().join("bad.toml");
        std::fs::write(&path, &text).unwrap();
        let out = armlab(dir.path())
            .args(["run", "bad.toml"])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{line}: {err}");
        assert!(out.stdout.is_empty(), "{line}");
        assert!(err.contains("bad.toml"), "{line}: {err}");
        assert!(
            err.contains(&format!("line {at}")),
            "{line} (line {at}): {err}"
        );
        assert!(err.contains(key), "{line}: {err}");
        assert!(err.contains(range), "{line}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // A negative seed or a fractional delay is the wrong shape, named too.
    for (line, key) in [
        ("seed = -1", "sensor.seed"),
        ("delay_steps = 1.5", "sensor.delay_steps"),
    ] {
        std::fs::write(
            dir.path().join("bad.toml"),
            format!("{NOMINAL}\n[sensor]\n{line}\n"),
        )
        .unwrap();
        let out = armlab(dir.path())
            .args(["run", "bad.toml"])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{line}: {err}");
        assert!(
            err.contains(key) && err.contains("whole number"),
            "{line}: {err}"
        );
    }
}

#[test]
fn run_json_has_tv_and_the_options_only_when_set() {
    let dir = tempfile::tempdir().unwrap();
    let json = |set: &[&str]| -> serde_json::Value {
        let mut c = armlab(dir.path());
        c.args(["run", "nominal", "--json", "--set", "sim.duration_s=2"]);
        for s in set {
            c.args(["--set", s]);
        }
        let out = c.output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let ideal = json(&[]);
    assert!(ideal["params"].get("sensor").is_none());
    assert!(ideal["params"].get("actuator").is_none());
    let tv = |v: &serde_json::Value| {
        v["controllers"]["computed_torque"]["tv"][0]
            .as_f64()
            .unwrap()
    };
    assert!(tv(&ideal) > 0.0);
    let noisy = json(&["sensor.noise_rad=[1e-4,1e-4]", "actuator.lag_s=0.002"]);
    assert_eq!(noisy["params"]["sensor"]["noise_rad"][0], 1e-4);
    assert_eq!(noisy["params"]["actuator"]["lag_s"], 0.002);
    assert!(tv(&noisy) > tv(&ideal));
    // Not the paper's case any more.
    assert!(noisy["controllers"]["computed_torque"]["paper"].is_null());
    assert!(
        noisy["changed"]
            .as_array()
            .unwrap()
            .iter()
            .any(|c| c["key"] == "sensor.noise_rad")
    );
}

#[test]
fn a_noisy_sweep_gives_each_run_its_noise_and_a_row_reproduces_alone() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "sweep",
        "case1-m2-3",
        "--set",
        "sim.duration_s=1",
        "--set",
        "sensor.noise_rad=[1e-4,1e-4]",
        "--set",
        "sensor.filter_hz=50",
        "--samples",
        "2",
        "--dist",
        "plant.m2=uniform(2.999999,3)",
        "--controllers",
        "pid",
        "--out",
        "n.csv",
        "--json",
        "--quiet",
    ];
    let out = armlab(dir.path()).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let csv = std::fs::read_to_string(dir.path().join("n.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    let col = |name: &str| rows[0].iter().position(|c| *c == name).unwrap();
    let tv = col("pid_tv1_nm");
    // Two runs of all but the same plant: the noise is what differs.
    assert_ne!(rows[1][tv], rows[2][tv], "{csv}");
    let worst = &summary["controllers"]["pid"]["worst"];
    let set: Vec<&str> = worst["set"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect();
    assert!(set.iter().any(|s| s.starts_with("sensor.seed=")), "{set:?}");
    let mut c = armlab(dir.path());
    c.args(["run", "case1-m2-3", "--json"]);
    for s in &set {
        c.args(["--set", s]);
    }
    let alone: serde_json::Value = serde_json::from_slice(&c.output().unwrap().stdout).unwrap();
    let run = worst["run"].as_u64().unwrap() as usize;
    let got = alone["controllers"]["pid"]["tv"][0].as_f64().unwrap();
    assert_eq!(
        got,
        rows[run + 1][tv].parse::<f64>().unwrap(),
        "bit for bit"
    );
    let mse = alone["controllers"]["pid"]["mse"][0].as_f64().unwrap();
    assert_eq!(
        mse,
        rows[run + 1][col("pid_mse1_rad2")].parse::<f64>().unwrap()
    );
}

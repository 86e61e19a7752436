//! `armlab tune` through the built binary (issue 21): each method against a grid sweep of the
//! same two keys (the sweep is the referee), the history the same for `--jobs` 1 and 2, the
//! tuned preset reproducing its objective bit for bit under `armlab run`, bad flags, infeasible
//! candidates, `--resume` of a torn history, a real SIGINT/SIGTERM, and `figures --tune`.
//!
//! The case: fuzzy's Ge × Gde on case 1 (m2 = 3 kg) for 2 s at dt = 2 ms, msse over the last
//! 0.5 s, minimising msse + 1e-7·msat. The price of gain is the torque: past Ge ≈ 10³ the loop
//! chatters and msat climbs, so the optimum is inside the box (Ge ≈ 1.2·10³, Gde ≈ 4.4 on a
//! 31 × 31 grid), not at its corner.

use crate::files;
use crate::pty;

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use files::names;

fn bin() -> std::path::PathBuf {
    assert_cmd::cargo::cargo_bin("armlab")
}

/// The short case every test tunes.
const CASE: [&str; 7] = [
    "case1-m2-3",
    "--set",
    "sim.duration_s=2",
    "--set",
    "sim.dt_s=0.002",
    "--set",
    "measures.steady_window_s=0.5",
];

/// The keys, the controller and the objective.
const TUNE: [&str; 9] = [
    "--controller",
    "fuzzy",
    "--alone",
    "--vary",
    "fuzzy.ge=100:10000",
    "--vary",
    "fuzzy.gde=0.5:20",
    "--objective",
    "msse+1e-7*msat",
];

const WEIGHT: f64 = 1e-7;

fn armlab(dir: &Path, args: &[&str]) -> Output {
    Command::new(bin())
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap()
}

fn tune(dir: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["tune"];
    args.extend(CASE);
    args.extend(TUNE);
    args.extend(extra);
    armlab(dir, &args)
}

fn text(o: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn json(o: &Output) -> serde_json::Value {
    assert_eq!(o.status.code(), Some(0), "{}", text(o));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn worst(v: &serde_json::Value) -> f64 {
    let a = v.as_array().unwrap();
    a[0].as_f64().unwrap().max(a[1].as_f64().unwrap())
}

/// The grid sweep's best objective over `n` × `n` points (Ge on a log grid, as the tune
/// searches it).
fn grid_best(dir: &Path, n: usize) -> f64 {
    let ge: Vec<String> = (0..n)
        .map(|i| format!("{:?}", 100.0 * 100f64.powf(i as f64 / (n - 1) as f64)))
        .collect();
    let ge = format!("fuzzy.ge={}", ge.join(","));
    let gde = format!("fuzzy.gde=0.5:20:{n}");
    let mut args = vec!["sweep"];
    args.extend(CASE);
    args.extend(["--controllers", "fuzzy", "--vary", &ge, "--vary", &gde]);
    args.extend(["--out", "grid.csv", "--quiet"]);
    let o = armlab(dir, &args);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let mut r = csv::Reader::from_path(dir.join("grid.csv")).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let (s1, s2, t1, t2, st) = (
        col("fuzzy_msse1_rad"),
        col("fuzzy_msse2_rad"),
        col("fuzzy_msat1_n2m2"),
        col("fuzzy_msat2_n2m2"),
        col("fuzzy_status"),
    );
    let mut best = f64::INFINITY;
    let mut rows = 0;
    for rec in r.records() {
        let rec = rec.unwrap();
        rows += 1;
        if &rec[st] != "ok" {
            continue;
        }
        let f = |i: usize| rec[i].parse::<f64>().unwrap();
        best = best.min(f(s1).max(f(s2)) + WEIGHT * f(t1).max(f(t2)));
    }
    assert_eq!(rows, n * n);
    best
}

/// Each method comes within 2 % of the best point of a 25 × 25 grid sweep of the same keys,
/// within its budget of 150 evaluations (a sixth of the grid's 625 runs); the tuned preset runs
/// (`armlab run TUNED.toml`), carries how it was found, and reproduces the objective bit for bit.
#[test]
fn each_method_comes_within_2_percent_of_a_grid_sweeps_best_and_its_preset_reproduces_it() {
    let dir = tempfile::tempdir().unwrap();
    let referee = grid_best(dir.path(), 25);
    for method in ["nelder-mead", "cmaes", "pso"] {
        let out = format!("{method}.toml");
        let o = tune(
            dir.path(),
            &[
                "--method", method, "--budget", "150", "--out", &out, "--json",
            ],
        );
        let v = json(&o);
        let best = v["best"]["objective"].as_f64().unwrap();
        let evaluations = v["evaluations"].as_u64().unwrap();
        assert!(evaluations <= 150, "{method}: {evaluations} evaluations");
        assert!(
            best <= referee * 1.02,
            "{method}: best {best:e} after {evaluations} evaluations, grid {referee:e}"
        );
        let preset = std::fs::read_to_string(dir.path().join(&out)).unwrap();
        assert!(preset.starts_with("# armlab preset, found by armlab tune"));
        assert!(preset.contains(&format!("--method {method}")), "{preset}");
        let run = json(&armlab(dir.path(), &["run", &out, "--json"]));
        let fuzzy = &run["controllers"]["fuzzy"];
        let again = 0.0 + 1.0 * worst(&fuzzy["msse"]) + WEIGHT * worst(&fuzzy["msat"]);
        assert_eq!(
            again.to_bits(),
            best.to_bits(),
            "{method}: {again:e} vs {best:e}"
        );
    }
}

/// The history (and the tuned preset) is the same, byte for byte, for `--jobs` 1 and 2, for
/// each method. (A budget of 42: seven whole generations of CMA-ES's six.)
#[test]
fn the_history_is_the_same_for_jobs_1_and_2() {
    let dir = tempfile::tempdir().unwrap();
    for method in ["nelder-mead", "cmaes", "pso"] {
        let mut files = Vec::new();
        for jobs in ["1", "2"] {
            let (out, hist) = (
                format!("{method}-{jobs}.toml"),
                format!("{method}-{jobs}.csv"),
            );
            let o = tune(
                dir.path(),
                &[
                    "--method",
                    method,
                    "--budget",
                    "42",
                    "--seed",
                    "7",
                    "--jobs",
                    jobs,
                    "--out",
                    &out,
                    "--history",
                    &hist,
                    "--quiet",
                ],
            );
            assert_eq!(o.status.code(), Some(0), "{}", text(&o));
            let csv = std::fs::read_to_string(dir.path().join(&hist)).unwrap();
            let toml = std::fs::read_to_string(dir.path().join(&out)).unwrap();
            files.push((csv, toml));
        }
        assert_eq!(
            files[0].0.lines().count(),
            43,
            "{method}: 42 rows and the header"
        );
        assert!(files[0].0 == files[1].0, "{method}: the histories differ");
        assert!(
            files[0].1 == files[1].1,
            "{method}: the tuned presets differ"
        );
    }
}

/// Bad flags are refused with status 2 naming the flag, before anything is written.
#[test]
fn bad_flags_are_status_2_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&[&str], &str); 8] = [
        (&["--vary", "fuzzy.gee=1:2"], "--vary fuzzy.gee=1:2"),
        (&["--vary", "fuzzy.ge=50:10"], "LO must be below HI"),
        (&["--vary", "fuzzy.ge=50:50"], "--vary fuzzy.ge=50:50"),
        (
            &["--controller", "fuzzy", "--vary", "pid.kp[1]=1:100"],
            "--vary pid.kp[1]=1:100: pid.kp[1] is a key of pid, not of fuzzy",
        ),
        (&["--vary", "plant.m2=1:9"], "no controller's key"),
        (
            &["--vary", "fuzzy.ge=10:100", "--objective", "msse+"],
            "--objective msse+",
        ),
        (
            &["--vary", "fuzzy.ge=10:100", "--objective", "msse*2*msat"],
            "--objective msse*2*msat",
        ),
        (&["--vary", "fuzzy.ge=10:100", "--budget", "0"], "--budget"),
    ];
    for (args, want) in cases {
        let mut all = vec!["tune", "case1-m2-3"];
        all.extend(args);
        all.extend(["--out", "t.toml", "--history", "h.csv"]);
        let o = armlab(dir.path(), &all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(err.contains(want), "{args:?}: wanted {want:?} in {err}");
        assert!(
            names(dir.path()).is_empty(),
            "{args:?} wrote {:?}",
            names(dir.path())
        );
    }
}

/// Divergence (and, with `--no-clamp`, a clamped step) makes a candidate infeasible: the tune
/// goes on, the history says why, the best is a feasible one.
#[test]
fn divergence_and_clamping_make_candidates_infeasible_not_a_crash() {
    let dir = tempfile::tempdir().unwrap();
    let o = armlab(
        dir.path(),
        &[
            "tune",
            CASE[0],
            CASE[1],
            CASE[2],
            CASE[3],
            CASE[4],
            "--set",
            "limits.max_dq_rad_s=1.5",
            "--controller",
            "fuzzy",
            "--alone",
            "--vary",
            "fuzzy.ge=10:1000",
            "--vary",
            "fuzzy.gde=0.1:30",
            "--method",
            "pso",
            "--budget",
            "30",
            "--out",
            "d.toml",
            "--history",
            "d.csv",
            "--json",
        ],
    );
    let v = json(&o);
    let feasible = v["feasible"].as_u64().unwrap();
    assert!(feasible > 0 && feasible < 30, "{feasible} of 30 feasible");
    let csv = std::fs::read_to_string(dir.path().join("d.csv")).unwrap();
    assert!(
        csv.contains(",false,") && csv.contains("diverged at t = "),
        "{csv}"
    );
    let o = armlab(
        dir.path(),
        &[
            "tune",
            CASE[0],
            CASE[1],
            CASE[2],
            CASE[3],
            CASE[4],
            "--controller",
            "fuzzy",
            "--alone",
            "--vary",
            "fuzzy.ge=10:100",
            "--vary",
            "fuzzy.gde=30:100",
            "--no-clamp",
            "--budget",
            "30",
            "--out",
            "c.toml",
            "--history",
            "c.csv",
            "--quiet",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let csv = std::fs::read_to_string(dir.path().join("c.csv")).unwrap();
    assert!(csv.contains("steps (--no-clamp)"), "{csv}");
}

/// A history torn by a kill (its last line cut) continues with `--resume` to exactly the file
/// an uninterrupted tune writes; another tune's flags are refused.
#[test]
fn a_resumed_history_is_the_uninterrupted_one() {
    let dir = tempfile::tempdir().unwrap();
    let flags = |out: &'static str, hist: &'static str| {
        vec![
            "--method",
            "nelder-mead",
            "--budget",
            "40",
            "--out",
            out,
            "--history",
            hist,
            "--quiet",
        ]
    };
    let o = tune(dir.path(), &flags("a.toml", "a.csv"));
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let whole = std::fs::read(dir.path().join("a.csv")).unwrap();
    let mut torn = whole[..whole.len() * 2 / 3].to_vec();
    assert_ne!(torn.last(), Some(&b'\n'), "a torn last line");
    std::fs::write(dir.path().join("b.csv"), &torn).unwrap();
    std::fs::copy(
        dir.path().join("a.meta.json"),
        dir.path().join("b.meta.json"),
    )
    .unwrap();
    let mut other = flags("b.toml", "b.csv");
    other.extend(["--resume", "--seed", "3"]);
    let o = tune(dir.path(), &other);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("holds another tune"),
        "{}",
        text(&o)
    );
    let mut again = flags("b.toml", "b.csv");
    again.push("--resume");
    let o = tune(dir.path(), &again);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    torn = std::fs::read(dir.path().join("b.csv")).unwrap();
    assert!(torn == whole, "the resumed history differs");
    let (a, b) = (
        std::fs::read(dir.path().join("a.toml")).unwrap(),
        std::fs::read(dir.path().join("b.toml")).unwrap(),
    );
    assert!(a == b, "the tuned presets differ");
}

/// SIGINT and SIGTERM stop a tune with 130 and 143: the history holds complete rows in order,
/// its sidecar counts them, the best so far is written as the tuned preset, no part file is
/// left, and `--resume` finishes it to its budget.
#[test]
fn a_signal_keeps_the_best_so_far_and_the_complete_rows() {
    let dir = tempfile::tempdir().unwrap();
    for (signal, want) in [("-INT", 130), ("-TERM", 143)] {
        let (out, hist) = (format!("s{want}.toml"), format!("s{want}.csv"));
        let mut args = vec!["tune"];
        args.extend(CASE);
        args.extend(TUNE);
        args.extend(["--method", "pso", "--budget", "5000", "--jobs", "2"]);
        args.extend(["--out", &out, "--history", &hist]);
        let mut child = pty::default_signals_in(Command::new(bin()))
            .current_dir(dir.path())
            .args(&args)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let path = dir.path().join(&hist);
        let t0 = Instant::now();
        while std::fs::read_to_string(&path).map_or(0, |t| t.lines().count()) < 30 {
            assert!(t0.elapsed() < Duration::from_secs(120), "no rows appeared");
            std::thread::sleep(Duration::from_millis(5));
        }
        let killed = Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let status = child.wait().unwrap();
        let mut err = String::new();
        std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
        assert_eq!(status.code(), Some(want), "{signal}: {err}");
        let csv = std::fs::read_to_string(&path).unwrap();
        assert!(csv.ends_with('\n'), "complete rows only");
        let rows = csv.lines().count() - 1;
        assert!(rows < 5000, "the tune ended before the signal");
        for (i, line) in csv.lines().skip(1).enumerate() {
            assert!(
                line.starts_with(&format!("{i},")),
                "row {i} in order: {line}"
            );
        }
        let meta: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.path().join(format!("s{want}.meta.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(meta["rows"].as_u64(), Some(rows as u64));
        assert_eq!(meta["ended"].as_str(), Some("interrupted"));
        let best = meta["best"]["objective"].as_f64().unwrap();
        let preset = std::fs::read_to_string(dir.path().join(&out)).unwrap();
        let wrote = ryu::Buffer::new().format(best).to_string();
        assert!(preset.contains(&format!("= {wrote}\n")), "{preset}");
        assert!(
            names(dir.path()).iter().all(|n| !n.ends_with(".part")),
            "{:?}",
            names(dir.path())
        );
    }
}

/// `figures --tune` draws the objective and the keys' paths from a history and its sidecar, as
/// real PNG files.
#[test]
fn figures_of_a_tune_are_drawn_from_its_history() {
    let dir = tempfile::tempdir().unwrap();
    let o = tune(
        dir.path(),
        &[
            "--method",
            "cmaes",
            "--budget",
            "30",
            "--out",
            "t.toml",
            "--history",
            "h.csv",
            "--quiet",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    std::fs::create_dir(dir.path().join("figs")).unwrap();
    let o = armlab(
        dir.path(),
        &[
            "figures", "--tune", "h.csv", "--out", "figs", "--format", "png", "--size", "800x600",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let got = names(&dir.path().join("figs"));
    assert_eq!(got, ["h-objective.png", "h-paths.png"]);
    for n in got {
        let bytes = std::fs::read(dir.path().join("figs").join(&n)).unwrap();
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let info = decoder.read_info().unwrap().info().clone();
        assert_eq!((info.width, info.height), (800, 600), "{n}");
    }
    let o = armlab(
        dir.path(),
        &["figures", "--tune", "t.toml", "--out", "figs"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
}

/// A tune with the realism options on (issue 24: the new surfaces held): every candidate sees
/// the preset's seeded sensor noise, so the history is the same for `--jobs` 1 and 2, another
/// sensor seed gives another history, the objective may name tv, and the tuned preset (noise,
/// seed and lag carried in it) reproduces the reported objective bit for bit under `run`.
#[test]
fn a_tune_on_a_noisy_plant_is_reproducible_and_its_preset_carries_the_noise() {
    let dir = tempfile::tempdir().unwrap();
    let noisy = |seed: &str, jobs: &str, name: &str| {
        let mut args = vec!["tune"];
        args.extend(CASE);
        let seed = format!("sensor.seed={seed}");
        let (out, hist) = (format!("{name}.toml"), format!("{name}.csv"));
        args.extend([
            "--set",
            "sensor.noise_rad=[1e-4,1e-4]",
            "--set",
            &seed,
            "--set",
            "actuator.lag_s=0.002",
            "--controller",
            "fuzzy",
            "--alone",
            "--vary",
            "fuzzy.ge=100:10000",
            "--objective",
            "msse+1e-3*tv",
            "--method",
            "pso",
            "--budget",
            "24",
            "--seed",
            "3",
            "--jobs",
            jobs,
            "--out",
            &out,
            "--history",
            &hist,
            "--json",
        ]);
        let o = armlab(dir.path(), &args);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
        let csv = std::fs::read_to_string(dir.path().join(&hist)).unwrap();
        (json(&o), csv, out)
    };
    let (v1, h1, out) = noisy("5", "1", "a");
    let (_, h2, _) = noisy("5", "2", "b");
    let (_, h3, _) = noisy("6", "1", "c");
    assert!(h1 == h2, "the histories of --jobs 1 and 2 differ");
    assert!(h1 != h3, "another sensor seed gave the same history");
    assert!(h1.lines().next().unwrap().contains("tv1_nm"), "{h1}");
    let preset = std::fs::read_to_string(dir.path().join(&out)).unwrap();
    assert!(
        preset.contains("noise_rad") && preset.contains("lag_s"),
        "{preset}"
    );
    let best = v1["best"]["objective"].as_f64().unwrap();
    let run = json(&armlab(dir.path(), &["run", &out, "--json"]));
    let fuzzy = &run["controllers"]["fuzzy"];
    let again = 0.0 + 1.0 * worst(&fuzzy["msse"]) + 1e-3 * worst(&fuzzy["tv"]);
    assert_eq!(again.to_bits(), best.to_bits(), "{again:e} vs {best:e}");
}

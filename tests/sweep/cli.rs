//! `armlab sweep` through the built binary: expansion, ordering across jobs, reproduction by
//! `armlab run --set`, divergence rows, refusals of bad input, existing files, and the summary.
//! Short runs (`sim.duration_s` 1–2 s) keep the debug build fast.

use crate::files;

use std::path::{Path, PathBuf};

use armlab::sweep::spec::run_seed;
use assert_cmd::Command;
use files::names;

fn armlab(dir: &Path) -> Command {
    let mut c = Command::cargo_bin("armlab").expect("the armlab binary is built");
    c.current_dir(dir);
    c
}

/// `armlab sweep` on `preset` with `args`, short runs, writing `out` in `dir`.
fn sweep(dir: &Path, preset: &str, out: &str, args: &[&str]) -> assert_cmd::assert::Assert {
    armlab(dir)
        .args(["sweep", preset, "--set", "sim.duration_s=1", "--out", out])
        .args(args)
        .assert()
}

fn read(p: PathBuf) -> String {
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The CSV as a header and rows of fields.
fn table(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(text.as_bytes());
    let mut recs = rd
        .records()
        .map(|r| r.unwrap().iter().map(String::from).collect::<Vec<_>>());
    let header = recs.next().expect("a header");
    (header, recs.collect())
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

#[test]
fn a_grid_expands_row_major_with_one_row_per_run() {
    let dir = tempfile::tempdir().unwrap();
    sweep(
        dir.path(),
        "case1-m2-3",
        "g.csv",
        &[
            "--vary",
            "plant.m2=1:9:3",
            "--vary",
            "disturbance.b=0,150",
            "--quiet",
        ],
    )
    .success();
    let (h, rows) = table(&read(dir.path().join("g.csv")));
    assert_eq!(&h[..4], ["run", "seed", "plant.m2", "disturbance.b"]);
    assert_eq!(rows.len(), 6);
    let want = [(1, 0), (1, 150), (5, 0), (5, 150), (9, 0), (9, 150)];
    for (i, (r, (m2, b))) in rows.iter().zip(want).enumerate() {
        assert_eq!(r[0], i.to_string());
        assert_eq!(r[1], run_seed(0, i as u64).to_string(), "seed of run {i}");
        assert_eq!(r[2].parse::<f64>().unwrap(), f64::from(m2));
        assert_eq!(r[3].parse::<f64>().unwrap(), f64::from(b));
        for c in ["fuzzy_fnn_status", "computed_torque_status"] {
            assert_eq!(r[col(&h, c)], "ok");
        }
    }
    let meta: serde_json::Value =
        serde_json::from_str(&read(dir.path().join("g.meta.json"))).unwrap();
    assert_eq!(meta["runs"], 6);
    assert_eq!(meta["rows"], 6);
    assert_eq!(meta["complete"], true);
    assert_eq!(meta["spec"]["preset"], "case1-m2-3");
    assert_eq!(meta["spec"]["vary"][0]["values"][1], 5.0);
    assert_eq!(meta["armlab_version"], env!("CARGO_PKG_VERSION"));
    assert!(meta["started"].as_str().unwrap().ends_with('Z'));
    assert!(meta["finished"].as_str().unwrap().ends_with('Z'));
    assert_eq!(meta["base"]["sim"]["duration_s"], 1.0);
    assert_eq!(names(dir.path()), ["g.csv", "g.meta.json"]);
}

#[test]
fn monte_carlo_draws_are_seeded_and_within_their_laws() {
    let dir = tempfile::tempdir().unwrap();
    let args = |seed: &'static str| {
        vec![
            "--samples",
            "5",
            "--seed",
            seed,
            "--dist",
            "plant.m1=pct(±20)",
            "--dist",
            "plant.r2=uniform(0.7,0.9)",
            "--vary",
            "disturbance.b=0,100",
            "--jobs",
            "2",
            "--quiet",
        ]
    };
    sweep(dir.path(), "case1-m2-3", "a.csv", &args("42")).success();
    sweep(dir.path(), "case1-m2-3", "b.csv", &args("42")).success();
    sweep(dir.path(), "case1-m2-3", "c.csv", &args("43")).success();
    let a = read(dir.path().join("a.csv"));
    assert_eq!(
        a,
        read(dir.path().join("b.csv")),
        "the same seed, the same CSV"
    );
    let (h, rows) = table(&a);
    assert_eq!(&h[2..5], ["disturbance.b", "plant.m1", "plant.r2"]);
    assert_eq!(rows.len(), 10, "2 grid points × 5 samples");
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r[1], run_seed(42, i as u64).to_string());
        let b: f64 = r[2].parse().unwrap();
        assert_eq!(b, if i < 5 { 0.0 } else { 100.0 });
        let m1: f64 = r[3].parse().unwrap();
        assert!((0.32..=0.48).contains(&m1), "m1 = {m1} within ±20 % of 0.4");
        let r2: f64 = r[4].parse().unwrap();
        assert!((0.7..0.9).contains(&r2));
    }
    let m1s: Vec<&String> = rows.iter().map(|r| &r[3]).collect();
    assert!(m1s.windows(2).any(|w| w[0] != w[1]), "the draws differ");
    let (_, other) = table(&read(dir.path().join("c.csv")));
    assert_ne!(other[0][3], rows[0][3], "another seed, other draws");
}

#[test]
fn csvs_are_byte_identical_across_jobs() {
    let dir = tempfile::tempdir().unwrap();
    let mut outs = Vec::new();
    for jobs in ["1", "2", "3"] {
        let out = format!("j{jobs}.csv");
        sweep(
            dir.path(),
            "case1-m2-3",
            &out,
            &[
                "--vary",
                "plant.m2=1:9:7",
                "--samples",
                "2",
                "--dist",
                "plant.j1=normal(5,0.5)",
                "--jobs",
                jobs,
                "--quiet",
            ],
        )
        .success();
        outs.push(std::fs::read(dir.path().join(out)).unwrap());
    }
    assert_eq!(table(std::str::from_utf8(&outs[0]).unwrap()).1.len(), 14);
    assert!(outs[0] == outs[1] && outs[1] == outs[2]);
}

/// The value of `name` in row `r` as an f64 (None for an empty field).
fn f(h: &[String], r: &[String], name: &str) -> Option<f64> {
    let v = &r[col(h, name)];
    (!v.is_empty()).then(|| v.parse().unwrap())
}

/// Checks that `armlab run PRESET --set …` (the sweep's `--set` flags and the row's values)
/// gives the row's measures bit for bit.
fn assert_row_reproduces(dir: &Path, preset: &str, set: &[String], h: &[String], r: &[String]) {
    let mut c = armlab(dir);
    c.args(["run", preset, "--json"]);
    for s in set {
        c.args(["--set", s]);
    }
    let out = c.output().unwrap();
    let rep: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let kinds = rep["controllers"].as_object().unwrap();
    assert_eq!(kinds.len(), 2);
    for (kind, m) in kinds {
        for j in 0..2 {
            for (json, column) in [
                ("msse", format!("{kind}_msse{}_rad", j + 1)),
                ("mse", format!("{kind}_mse{}_rad2", j + 1)),
                ("msat", format!("{kind}_msat{}_n2m2", j + 1)),
                ("ts", format!("{kind}_ts{}_s", j + 1)),
            ] {
                let run = m[json][j].as_f64();
                let row = f(h, r, &column);
                assert_eq!(
                    run.map(f64::to_bits),
                    row.map(f64::to_bits),
                    "{column}: run {run:?}, row {row:?}"
                );
            }
            assert_eq!(
                m["clamped_steps"][j].as_u64().unwrap().to_string(),
                r[col(h, &format!("{kind}_clamped{}", j + 1))]
            );
        }
        assert_eq!(
            m["status"]["state"].as_str().unwrap(),
            r[col(h, &format!("{kind}_status"))]
        );
    }
}

#[test]
fn a_row_reproduces_with_armlab_run_set_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    sweep(
        dir.path(),
        "case2-b100",
        "r.csv",
        &[
            "--vary",
            "plant.m2=2.5,7.25",
            "--samples",
            "2",
            "--seed",
            "9",
            "--dist",
            "plant.r1=pct(±20)",
            "--dist",
            "fuzzy.ge=normal(45,3)",
            "--quiet",
        ],
    )
    .success();
    let (h, rows) = table(&read(dir.path().join("r.csv")));
    for r in [&rows[1], &rows[2]] {
        let mut set = vec!["sim.duration_s=1".to_string()];
        for key in ["plant.m2", "plant.r1", "fuzzy.ge"] {
            set.push(format!("{key}={}", r[col(&h, key)]));
        }
        assert_row_reproduces(dir.path(), "case2-b100", &set, &h, r);
    }
}

#[test]
fn the_summary_gives_the_reproducing_command_of_the_worst_point() {
    let dir = tempfile::tempdir().unwrap();
    let out = sweep(
        dir.path(),
        "case1-m2-3",
        "w.csv",
        &["--vary", "plant.m2=2,8", "--json"],
    )
    .success();
    let s: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    assert_eq!((s["rows"].as_u64(), s["runs"].as_u64()), (Some(2), Some(2)));
    let ct = &s["controllers"]["computed_torque"];
    assert_eq!(ct["ok"], 2);
    for k in ["min", "median", "p95", "max"] {
        assert!(ct["msse"][0][k].as_f64().unwrap() > 0.0, "{k}");
    }
    let claim = &s["ff_beats_ct_10x"];
    assert_eq!(claim["of"], 2);
    assert!(claim["share"].as_f64().unwrap() <= 1.0);
    // The worst point's --set list runs it alone, bit-identically.
    let worst = &s["controllers"]["fuzzy_fnn"]["worst"];
    let set: Vec<String> = worst["set"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    assert_eq!(set[0], "sim.duration_s=1");
    let (h, rows) = table(&read(dir.path().join("w.csv")));
    let r = &rows[worst["run"].as_u64().unwrap() as usize];
    assert_row_reproduces(dir.path(), "case1-m2-3", &set, &h, r);
    // The text form says the same.
    let text = sweep(
        dir.path(),
        "case1-m2-3",
        "w.csv",
        &["--vary", "plant.m2=2,8", "--force"],
    )
    .success();
    let text = String::from_utf8(text.get_output().stdout.clone()).unwrap();
    assert!(text.contains("worst fuzzy + FNN: run"), "{text}");
    assert!(
        text.contains("armlab run case1-m2-3 --set sim.duration_s=1 --set plant.m2="),
        "{text}"
    );
    assert!(
        text.contains("at least 10× below computed torque's"),
        "{text}"
    );
}

#[test]
fn a_diverged_run_is_a_row_not_an_abort() {
    let dir = tempfile::tempdir().unwrap();
    // fuzzy.gu = 1e8 with the torque limit lifted diverges (as presets/diverge-demo.toml does).
    let out = sweep(
        dir.path(),
        "case1-m2-3",
        "d.csv",
        &[
            "--set",
            "plant.tau_max=1e9",
            "--vary",
            "fuzzy.gu=300,1e8",
            "--json",
        ],
    )
    .success();
    let (h, rows) = table(&read(dir.path().join("d.csv")));
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0][col(&h, "fuzzy_fnn_status")], "ok");
    let r = &rows[1];
    assert_eq!(r[col(&h, "fuzzy_fnn_status")], "diverged");
    let t = f(&h, r, "fuzzy_fnn_diverged_t_s").unwrap();
    assert!(t > 0.0 && t < 1.0, "t = {t}");
    assert!(!r[col(&h, "fuzzy_fnn_cause")].is_empty());
    assert_eq!(
        f(&h, r, "fuzzy_fnn_msse1_rad"),
        None,
        "n/a is an empty field"
    );
    assert_eq!(r[col(&h, "computed_torque_status")], "ok");
    assert!(f(&h, r, "computed_torque_msse1_rad").is_some());
    let s: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    let ff = &s["controllers"]["fuzzy_fnn"];
    assert_eq!(
        (ff["ok"].as_u64(), ff["diverged"].as_u64()),
        (Some(1), Some(1))
    );
    assert_eq!(ff["first_diverged"]["run"], 1);
    assert_eq!(ff["first_diverged"]["values"]["fuzzy.gu"], 1e8);
    // And the diverge-demo preset itself, varied elsewhere.
    sweep(
        dir.path(),
        "diverge-demo",
        "demo.csv",
        &["--vary", "plant.m2=2,3", "--quiet"],
    )
    .success();
    let (h, rows) = table(&read(dir.path().join("demo.csv")));
    assert!(
        rows.iter()
            .all(|r| r[col(&h, "fuzzy_fnn_status")] == "diverged")
    );
}

/// Runs a sweep that must be refused: status 2, the message naming `flag`, nothing written.
fn refused(args: &[&str], flag: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out = armlab(dir.path())
        .args(["sweep", "case1-m2-3", "--out", "x.csv"])
        .args(args)
        .assert()
        .code(2);
    let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(err.contains(flag), "{args:?}: {err}");
    assert!(err.starts_with("error:"), "{args:?}: {err}");
    assert!(names(dir.path()).is_empty(), "{args:?} wrote files");
}

#[test]
fn bad_input_is_refused_naming_the_flag_and_nothing_is_written() {
    refused(
        &["--vary", "plant.mm2=1:9:9"],
        "--vary plant.mm2=1:9:9: unknown key",
    );
    refused(
        &["--vary", "plant.m2=0:9:10"],
        "0.0 is out of range for plant.m2",
    );
    refused(
        &["--vary", "plant.m2=1:9"],
        "--vary plant.m2=1:9: expected START:STOP:N",
    );
    refused(
        &["--vary", "plant.m2=a,b"],
        "--vary plant.m2=a,b: `a` is not a number",
    );
    refused(&["--vary", "computed_torque.kp=1,2"], "vary one element");
    refused(
        &["--samples", "3", "--dist", "plant.m1=gauss(1,2)"],
        "--dist plant.m1=gauss(1,2): unknown distribution",
    );
    refused(
        &["--samples", "3", "--dist", "plant.m1=uniform(2,1)"],
        "--dist plant.m1=uniform(2,1): uniform(a,b) needs a < b",
    );
    refused(
        &["--samples", "50", "--dist", "plant.m1=normal(0.4,1)"],
        "--dist plant.m1=normal(0.4,1): run",
    );
    refused(
        &["--vary", "plant.m2=1,2", "--set", "plant.m2=x"],
        "--set plant.m2=x: expected a number",
    );
    refused(
        &["--vary", "plant.m2=1,2", "--set", "plant.m1=-1"],
        "--set plant.m1=-1",
    );
    refused(
        &["--vary", "plant.m2=1,2", "--set", "plant.m2=3"],
        "plant.m2 is also set by --set plant.m2=3",
    );
    refused(
        &["--vary", "plant.m2=1,2", "--controllers", "lqr"],
        "--controllers lqr: unknown controller",
    );
    refused(&["--vary", "plant.m2=1,2", "--shard", "4/4"], "--shard 4/4");
    refused(&["--vary", "plant.m2=1,2", "--jobs", "0"], "--jobs");
    refused(&["--samples", "3"], "--dist");
    refused(&[], "nothing to sweep");
    refused(
        &["--vary", "sim.dt_s=0.001,0.5"],
        "--vary sim.dt_s=0.001,0.5: 0.5 is out of range",
    );
    // A folder that is not there.
    let dir = tempfile::tempdir().unwrap();
    let out = armlab(dir.path())
        .args(["sweep", "case1-m2-3", "--vary", "plant.m2=1,2"])
        .args(["--out", "nowhere/x.csv"])
        .assert()
        .code(2);
    let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(err.contains("no such folder"), "{err}");
    assert!(names(dir.path()).is_empty());
}

#[test]
fn an_existing_out_is_refused_without_resume_or_force() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("x.csv"), "mine\n").unwrap();
    let out = sweep(
        dir.path(),
        "case1-m2-3",
        "x.csv",
        &["--vary", "plant.m2=1,2"],
    )
    .code(2);
    let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(err.contains("x.csv: already exists"), "{err}");
    assert!(err.contains("--resume") && err.contains("--force"), "{err}");
    assert_eq!(read(dir.path().join("x.csv")), "mine\n");
    assert_eq!(names(dir.path()), ["x.csv"]);
    sweep(
        dir.path(),
        "case1-m2-3",
        "x.csv",
        &["--vary", "plant.m2=1,2", "--force", "--quiet"],
    )
    .success();
    assert_eq!(table(&read(dir.path().join("x.csv"))).1.len(), 2);
    assert_eq!(names(dir.path()), ["x.csv", "x.meta.json"]);
    // --resume of a finished sweep runs nothing and leaves it as it was.
    let before = read(dir.path().join("x.csv"));
    sweep(
        dir.path(),
        "case1-m2-3",
        "x.csv",
        &["--vary", "plant.m2=1,2", "--resume", "--quiet"],
    )
    .success();
    assert_eq!(read(dir.path().join("x.csv")), before);
}

#[test]
fn progress_goes_to_stderr_as_one_line_and_quiet_silences_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = sweep(
        dir.path(),
        "case1-m2-3",
        "p.csv",
        &["--vary", "plant.m2=1,2"],
    )
    .success();
    let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("armlab sweep: 2 runs in "), "{err}");
    let out = sweep(
        dir.path(),
        "case1-m2-3",
        "p.csv",
        &["--vary", "plant.m2=1,2", "--force", "--quiet"],
    )
    .success();
    assert!(out.get_output().stderr.is_empty());
    assert!(
        !out.get_output().stdout.is_empty(),
        "the summary stays on stdout"
    );
}

#[test]
fn the_map_reads_what_the_binary_wrote_and_enter_reproduces_the_row() {
    use armlab::app::map::MapState;
    use armlab::sweep::table::SweepTable;
    let dir = tempfile::tempdir().unwrap();
    sweep(
        dir.path(),
        "case1-m2-3",
        "m.csv",
        &[
            "--vary",
            "plant.m2=2,6",
            "--vary",
            "disturbance.b=0,100",
            "--quiet",
        ],
    )
    .success();
    let t = SweepTable::load(&dir.path().join("m.csv")).unwrap();
    assert_eq!(t.grid_size(), (2, 2));
    assert_eq!(t.rows.len(), 4);
    let mut s = MapState::new(&t);
    s.move_by(&t, 1, 1);
    let open = s.enter(&t).unwrap();
    assert_eq!(open.preset, "case1-m2-3");
    assert_eq!(
        open.set,
        ["sim.duration_s=1", "plant.m2=6.0", "disturbance.b=100.0"]
    );
    let (h, rows) = table(&read(dir.path().join("m.csv")));
    assert_row_reproduces(
        dir.path(),
        &open.preset,
        &open.set,
        &h,
        &rows[open.run as usize],
    );
    let missing = SweepTable::load(&dir.path().join("nothing.csv"))
        .unwrap_err()
        .to_string();
    assert!(missing.contains("nothing.meta.json"), "{missing}");
}

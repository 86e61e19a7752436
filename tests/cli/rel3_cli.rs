//! Issue 24 (reliability round 3), through the built binary: a writable `/dev/null` standard
//! output is not a closed one, a standard error that cannot be written never panics, numbers
//! in messages stay short, a duplicate key in an inline table is named by its whole path, an
//! overflowed measure fails `figures` and reads `overflow` in a sweep row, and `--vary` lists
//! are bounded.

use crate::pty;

use std::fs::File;
use std::path::Path;
use std::process::{Command, Output, Stdio};

use pty::{armlab, command};

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn dev_null_rw() -> File {
    File::options()
        .read(true)
        .write(true)
        .open("/dev/null")
        .unwrap()
}

/// `sh -c SCRIPT` with `$A` the binary, in `dir`.
fn sh(dir: &Path, script: &str) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg(script)
        .env("A", armlab())
        .current_dir(dir)
        .output()
        .unwrap()
}

/// The settings under which computed torque's msat overflows without a divergence.
fn heavy() -> Vec<String> {
    [
        "plant.j1=1e153",
        "plant.j2=1e153",
        "computed_torque.model.j1=1e153",
        "computed_torque.model.j2=1e153",
        "plant.tau_max=1e308",
        "sim.duration_s=0.05",
    ]
    .into_iter()
    .flat_map(|s| ["--set".to_string(), s.to_string()])
    .collect()
}

#[test]
fn a_writable_dev_null_stdout_is_not_a_closed_one() {
    let dir = tempfile::tempdir().unwrap();
    // As Python's subprocess.DEVNULL gives it: /dev/null opened for reading and writing.
    let out = command()
        .args([
            "run",
            "case1-m2-3",
            "--set",
            "sim.duration_s=0.1",
            "--export",
        ])
        .arg(dir.path())
        .stdout(dev_null_rw())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(dir.path().join("case1-m2-3-fuzzy_fnn.csv").is_file());
    let csv = dir.path().join("s.csv");
    let out = command()
        .args(["sweep", "case1-m2-3", "--set", "sim.duration_s=0.05"])
        .args(["--vary", "plant.m2=1:2:2", "--quiet", "--out"])
        .arg(&csv)
        .stdout(dev_null_rw())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 3);
    // The shell's `1<>/dev/null`, for every command.
    for cmd in ["paper", "frame case1-m2-3 --at 0.01", "fis nominal --out f"] {
        let out = sh(
            dir.path(),
            &format!("mkdir -p f; \"$A\" {cmd} 1<>/dev/null"),
        );
        assert_eq!(out.status.code(), Some(0), "{cmd}: {}", text(&out.stderr));
    }
    // A really closed one is still refused, before anything runs.
    let out = sh(dir.path(), "\"$A\" paper >&-");
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("standard output is closed"));
}

#[test]
fn a_sweep_with_an_unwritable_stderr_does_not_panic_and_prints_its_summary() {
    let dir = tempfile::tempdir().unwrap();
    for (n, quiet) in [(0, false), (1, true)] {
        let csv = dir.path().join(format!("s{n}.csv"));
        let mut c = command();
        c.args(["sweep", "case1-m2-3", "--set", "sim.duration_s=0.05"])
            .args(["--vary", "plant.m2=1:2:2", "--out"])
            .arg(&csv)
            .stderr(File::options().write(true).open("/dev/full").unwrap());
        if quiet {
            c.arg("--quiet");
        }
        let out = c.output().unwrap();
        assert_eq!(out.status.code(), Some(0));
        assert!(
            text(&out.stdout).contains("2 of 2 runs"),
            "{}",
            text(&out.stdout)
        );
    }
    // A stderr pipe closed by its reader: the same.
    let out = sh(
        dir.path(),
        "\"$A\" sweep case1-m2-3 --set sim.duration_s=0.05 --vary plant.m2=1:2:2 --out p.csv \
         2>&1 >out.txt | true; echo $? > rc.txt",
    );
    assert!(out.status.success());
    let rc = std::fs::read_to_string(dir.path().join("rc.txt")).unwrap();
    assert_ne!(rc.trim(), "101");
    // figures too.
    let out = command()
        .args([
            "figures",
            "case1-m2-3",
            "--set",
            "sim.duration_s=0.05",
            "--out",
        ])
        .arg(dir.path())
        .stderr(File::options().write(true).open("/dev/full").unwrap())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
}

#[test]
fn numbers_in_messages_are_short() {
    for (args, want) in [
        (vec!["frame", "case1-m2-3", "--at", "1e308"], "--at 1e308:"),
        (vec!["frame", "case1-m2-3", "--at=-1e-300"], "--at -1e-300:"),
        (
            vec!["sweep", "case1-m2-3", "--dist", "plant.m2=pct(±1e308)"],
            "(got 1e308)",
        ),
        (
            vec!["sweep", "case1-m2-3", "--dist", "plant.m2=uniform(1e300,1)"],
            "(got 1e300, 1)",
        ),
        (
            vec!["sweep", "case1-m2-3", "--dist", "plant.m2=normal(1,-1e300)"],
            "(got -1e300)",
        ),
    ] {
        let mut c = command();
        c.args(&args);
        if args[0] == "sweep" {
            c.args(["--samples", "2", "--out", "/nonexistent/x.csv"]);
        }
        let out = c.output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = text(&out.stderr);
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(err.len() < 200, "{args:?}: {err}");
    }
}

#[test]
fn a_duplicate_key_in_an_inline_table_is_named_by_its_path() {
    let dir = tempfile::tempdir().unwrap();
    let text0 = std::fs::read_to_string("presets/case1-m2-3.toml").unwrap();
    let block = "[computed_torque.model]  # what the controller believes: the paper's nominal \
                 arm\nm1 = 0.5\nm2 = 1.5\n";
    assert!(text0.contains(block));
    let t = text0.replace(block, "").replace(
        "[computed_torque]\n",
        "[computed_torque]\nmodel = { m1 = 0.5, m2 = 1.5, m1 = 0.6 }\n",
    );
    let p = dir.path().join("dup.toml");
    std::fs::write(&p, t).unwrap();
    let out = command().arg("run").arg(&p).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(
        err.contains("duplicate key `computed_torque.model.m1`"),
        "{err}"
    );
}

#[test]
fn an_overflowed_measure_fails_figures_and_reads_overflow_in_a_sweep_row() {
    let dir = tempfile::tempdir().unwrap();
    let out = command()
        .args(["figures", "nominal"])
        .args(heavy())
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(
        err.contains("computed torque: msat[1], msat[2] not a finite number (overflow"),
        "{err}"
    );
    let csv = dir.path().join("o.csv");
    let out = command()
        .args(["sweep", "nominal", "--quiet"])
        .args(heavy())
        .args(["--vary", "plant.m1=0.4,0.5", "--out"])
        .arg(&csv)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let mut r = csv::Reader::from_path(&csv).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    for row in r.records() {
        let row = row.unwrap();
        assert_eq!(&row[col("computed_torque_status")], "overflow", "{row:?}");
        assert_eq!(&row[col("computed_torque_cause")], "msat[1], msat[2]");
        assert_eq!(&row[col("fuzzy_fnn_status")], "ok");
    }
    // The row reproduces alone, status included: `run` exits 3 on it.
    let out = command()
        .args(["run", "nominal"])
        .args(heavy())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3));
}

#[test]
fn a_huge_vary_is_refused_up_front_and_a_long_list_is_checked_quickly() {
    let dir = tempfile::tempdir().unwrap();
    let (code, peak_kb, err) = pty::peak_rss(
        command()
            .args([
                "sweep",
                "case1-m2-3",
                "--vary",
                "plant.m2=1:9:1000000000",
                "--out",
            ])
            .arg(dir.path().join("x.csv")),
    );
    assert_eq!(code, Some(2));
    assert!(
        err.contains("N = 1000000000 is more than 1000000 values"),
        "{err}"
    );
    assert!(peak_kb < 64 * 1024, "peak {peak_kb} KB");
    assert!(!dir.path().join("x.csv").exists());
    // A long list (as long as one argument may be), one value listed twice at the end.
    let mut list: Vec<String> = (0..10_000)
        .map(|i| format!("{}", 1.0 + i as f64 * 1e-5))
        .collect();
    list.push("1".into());
    let arg = format!("plant.m2={}", list.join(","));
    let out = command()
        .args(["sweep", "case1-m2-3", "--vary", &arg, "--out"])
        .arg(dir.path().join("y.csv"))
        .stdout(Stdio::null())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("the value 1.0 is listed twice"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn many_very_short_runs_keep_memory_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let peak = |n: u32| {
        let (code, kb, err) = pty::peak_rss(
            command()
                .args([
                    "sweep",
                    "case1-m2-3",
                    "--set",
                    "sim.duration_s=0.002",
                    "--quiet",
                ])
                .args(["--jobs", "2", "--vary"])
                .arg(format!("plant.m2=1:9:{n}"))
                .arg("--out")
                .arg(dir.path().join(format!("r{n}.csv"))),
        );
        assert_eq!(code, Some(0), "{err}");
        kb
    };
    let small = peak(2_000);
    let large = peak(20_000);
    eprintln!("peak RSS: 2 000 runs {small} KB, 20 000 runs {large} KB");
    // Ten times the runs: what grows is the summary's values (8 measures of 8 bytes a run,
    // about 1.3 MB more here), not a backlog of rows.
    assert!(large < small + 4 * 1024, "{small} KB → {large} KB");
}

/// Starts a sweep of 400 runs of 1 s in `dir` (with `trap` the signals it ignores from the
/// start), waits until its CSV holds a few rows, sends `sig`, and returns the exit code, the
/// CSV's rows and the sidecar's row count.
fn signalled_sweep(dir: &Path, ignore: &str, sig: i32) -> (Option<i32>, usize, u64) {
    let stem = format!("s{sig}{}", ignore.len());
    let csv = dir.join(format!("{stem}.csv"));
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "trap '' {ignore} ; exec \"$A\" sweep case1-m2-3 --set sim.duration_s=1 \
             --vary plant.m2=1:2:400 --jobs 1 --quiet --out \"$1\""
        ))
        .arg("sh")
        .arg(&csv)
        .env("A", armlab())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let until = std::time::Instant::now() + pty::PATIENCE;
    while std::fs::read_to_string(&csv).map_or(0, |t| t.lines().count()) < 3 {
        assert!(std::time::Instant::now() < until, "no rows");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let pid = child.id() as libc::pid_t;
    if !ignore.is_empty() {
        // The ignored ones do nothing: the sweep runs on.
        for s in [libc::SIGINT, libc::SIGTERM] {
            assert_eq!(unsafe_kill(pid, s), 0);
        }
        std::thread::sleep(std::time::Duration::from_millis(300));
        assert!(
            child.try_wait().unwrap().is_none(),
            "an ignored signal stopped it"
        );
    }
    assert_eq!(unsafe_kill(pid, sig), 0);
    let code = child.wait().unwrap().code();
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count() - 1;
    let meta: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join(format!("{stem}.meta.json"))).unwrap(),
    )
    .unwrap();
    (code, rows, meta["rows"].as_u64().unwrap())
}

#[allow(unsafe_code)]
fn unsafe_kill(pid: libc::pid_t, sig: i32) -> i32 {
    // SAFETY: kill(2) on our own child's pid.
    unsafe { libc::kill(pid, sig) }
}

#[test]
fn a_sweep_exits_128_plus_n_and_its_sidecar_counts_the_rows() {
    let dir = tempfile::tempdir().unwrap();
    for (sig, want) in [
        (libc::SIGTERM, 143),
        (libc::SIGHUP, 129),
        (libc::SIGQUIT, 131),
        (libc::SIGINT, 130),
    ] {
        let (code, rows, meta_rows) = signalled_sweep(dir.path(), "", sig);
        assert_eq!(code, Some(want), "signal {sig}");
        assert_eq!(rows as u64, meta_rows, "signal {sig}");
        assert!(rows >= 2);
    }
    // SIGINT and SIGTERM ignored by the parent stay ignored; SIGQUIT still stops it.
    let (code, rows, meta_rows) = signalled_sweep(dir.path(), "INT TERM", libc::SIGQUIT);
    assert_eq!(code, Some(131));
    assert_eq!(rows as u64, meta_rows);
}

#[test]
fn a_tiny_dt_keeps_the_measures_memory_bounded_and_the_header_says_the_time() {
    // 5·10⁵ steps whose error falls at nearly every one: the measures' staircase held them all
    // (16 bytes a step, 4 joints: 32 MB more); it is bounded at 65 536 entries a joint now.
    let (code, kb, err) = pty::peak_rss(command().args([
        "run",
        "case1-m2-3",
        "--set",
        "sim.duration_s=0.0005",
        "--set",
        "sim.dt_s=1e-9",
    ]));
    assert_eq!(code, Some(0), "{err}");
    eprintln!("peak RSS of run at dt = 1e-9 s, 5·10⁵ steps: {kb} KB");
    assert!(kb < 32 * 1024, "peak {kb} KB");
    let out = command()
        .args(["frame", "case1-m2-3", "--set", "sim.duration_s=0.01"])
        .args(["--set", "sim.dt_s=1e-5", "--at", "0.01", "--size", "120x40"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let frame = text(&out.stdout);
    assert!(frame.contains("t 0.01000 / 0.01 s"), "{frame}");
}

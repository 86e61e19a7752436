//! Interrupting a sweep with a real signal and finishing it with `--resume`, through the built
//! binary; a resume whose spec differs from the sidecar's; shards joined by `sweep merge`.

use crate::files;
use crate::pty;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use files::names;

fn bin() -> std::path::PathBuf {
    assert_cmd::cargo::cargo_bin("armlab")
}

/// The sweep of these tests: 120 runs of 1 s.
const SWEEP: [&str; 6] = [
    "case1-m2-3",
    "--set",
    "sim.duration_s=1",
    "--vary",
    "plant.m2=1:9:120",
    "--quiet",
];

fn run(dir: &Path, out: &str, extra: &[&str]) -> std::process::Output {
    Command::new(bin())
        .current_dir(dir)
        .arg("sweep")
        .args(SWEEP)
        .args(["--out", out])
        .args(extra)
        .output()
        .unwrap()
}

fn rows(text: &str) -> usize {
    text.lines().count() - 1
}

/// Starts the sweep, sends `signal` once it has written a few rows, and checks what it leaves:
/// status 128 + n (130 for SIGINT, 143 for SIGTERM), a CSV of complete rows in order, the
/// sidecar saying so, no temporary file. The
/// sweep starts with default signal dispositions: one it inherited as ignored (a background
/// job's SIGINT) would stay ignored.
fn interrupt(dir: &Path, out: &str, signal: &str) -> usize {
    let mut child = pty::default_signals_in(Command::new(bin()))
        .current_dir(dir)
        .arg("sweep")
        .args(&SWEEP[..5]) // not --quiet: the interruption is reported
        .args(["--out", out, "--jobs", "2"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let path = dir.join(out);
    let t0 = Instant::now();
    loop {
        let n = std::fs::read_to_string(&path).map_or(0, |t| t.lines().count());
        if n >= 4 {
            break;
        }
        assert!(t0.elapsed() < Duration::from_secs(60), "no rows appeared");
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
    let want = match signal {
        "-INT" => 130,
        "-TERM" => 143,
        other => panic!("no status for {other}"),
    };
    assert_eq!(status.code(), Some(want), "{signal}: {err}");
    assert!(err.contains("interrupted after"), "{err}");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.ends_with('\n'), "complete rows only");
    let n = rows(&text);
    assert!((3..120).contains(&n), "{n} rows after {signal}");
    for (i, line) in text.lines().skip(1).enumerate() {
        assert!(
            line.starts_with(&format!("{i},")),
            "row {i} in order: {line}"
        );
    }
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("s.meta.json")).unwrap()).unwrap();
    assert_eq!(meta["rows"], n as u64);
    assert_eq!(meta["complete"], false);
    assert!(
        names(dir).iter().all(|f| !f.ends_with(".part")),
        "{:?}",
        names(dir)
    );
    n
}

#[test]
fn sigint_then_resume_gives_the_uninterrupted_csv() {
    let dir = tempfile::tempdir().unwrap();
    let whole = run(dir.path(), "whole.csv", &["--jobs", "2"]);
    assert!(whole.status.success());
    for signal in ["-INT", "-TERM"] {
        let _ = std::fs::remove_file(dir.path().join("s.csv"));
        let _ = std::fs::remove_file(dir.path().join("s.meta.json"));
        let before = interrupt(dir.path(), "s.csv", signal);
        // Without --resume the file is refused; with it only the missing runs run.
        assert_eq!(run(dir.path(), "s.csv", &[]).status.code(), Some(2));
        let r = run(dir.path(), "s.csv", &["--resume", "--jobs", "1", "--json"]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let summary: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
        assert_eq!(summary["rows"], 120);
        assert_eq!(summary["complete"], true);
        assert_eq!(
            std::fs::read(dir.path().join("s.csv")).unwrap(),
            std::fs::read(dir.path().join("whole.csv")).unwrap(),
            "{signal} after {before} rows, then --resume"
        );
        let meta: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join("s.meta.json")).unwrap())
                .unwrap();
        assert_eq!(
            (meta["rows"].as_u64(), meta["complete"].as_bool()),
            (Some(120), Some(true))
        );
    }
}

#[test]
fn a_row_cut_by_a_hard_kill_is_dropped_and_run_again() {
    let dir = tempfile::tempdir().unwrap();
    assert!(run(dir.path(), "whole.csv", &[]).status.success());
    let whole = std::fs::read_to_string(dir.path().join("whole.csv")).unwrap();
    // What a kill -9 in the middle of row 10 would leave: rows 0..9 and half of row 10.
    let cut: usize = whole.lines().take(11).map(|l| l.len() + 1).sum::<usize>() + 25;
    std::fs::write(dir.path().join("s.csv"), &whole[..cut]).unwrap();
    let meta = std::fs::read_to_string(dir.path().join("whole.meta.json")).unwrap();
    std::fs::write(dir.path().join("s.meta.json"), meta).unwrap();
    let r = run(dir.path(), "s.csv", &["--resume"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("s.csv")).unwrap(),
        whole
    );
}

#[test]
fn resume_refuses_another_spec_naming_the_difference() {
    let dir = tempfile::tempdir().unwrap();
    let short = [
        "sweep",
        "case1-m2-3",
        "--set",
        "sim.duration_s=1",
        "--vary",
        "plant.m2=1:9:3",
        "--out",
        "s.csv",
        "--quiet",
    ];
    let first = Command::new(bin())
        .current_dir(dir.path())
        .args(short)
        .output()
        .unwrap();
    assert!(first.status.success());
    let before = std::fs::read(dir.path().join("s.csv")).unwrap();
    for (change, want) in [
        (
            ["--vary", "plant.m2=1:9:4"],
            "--vary: plant.m2=1:9:3 (3 values) in the sidecar",
        ),
        (
            ["--set", "fuzzy.gu=200"],
            "--set: sim.duration_s=1 in the sidecar",
        ),
        (["--controllers", "fuzzy,pid"], "--controllers"),
        (["--shard", "0/2"], "--shard: none in the sidecar, 0/2 here"),
    ] {
        let mut args: Vec<&str> = short.to_vec();
        if change[0] == "--vary" {
            args[5] = change[1];
        } else {
            args.extend(change);
        }
        args.push("--resume");
        let r = Command::new(bin())
            .current_dir(dir.path())
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{err}");
        assert!(err.contains("--resume: s.csv holds another sweep"), "{err}");
        assert!(err.contains(want), "{change:?}: {err}");
        assert_eq!(std::fs::read(dir.path().join("s.csv")).unwrap(), before);
    }
    // Another base preset is a difference too.
    let r = Command::new(bin())
        .current_dir(dir.path())
        .args(["sweep", "case1-m2-7"])
        .args(&short[2..])
        .arg("--resume")
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("PRESET: case1-m2-3 in the sidecar"));
}

#[test]
fn shards_merged_equal_the_unsharded_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let mc = [
        "--samples",
        "3",
        "--seed",
        "5",
        "--dist",
        "plant.m1=pct(±20)",
        "--vary",
        "disturbance.b=0,50,100",
    ];
    let one = |out: &str, extra: &[&str]| {
        let o = Command::new(bin())
            .current_dir(dir.path())
            .args([
                "sweep",
                "case1-m2-3",
                "--set",
                "sim.duration_s=1",
                "--quiet",
            ])
            .args(mc)
            .args(["--out", out])
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    one("all.csv", &[]);
    for i in 0..4 {
        one(&format!("part{i}.csv"), &["--shard", &format!("{i}/4")]);
    }
    let part1 = std::fs::read_to_string(dir.path().join("part1.csv")).unwrap();
    let idx: Vec<&str> = part1
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(idx, ["1", "5"], "shard 1/4 of 9 runs");
    let merge = |inputs: &[&str], out: &str| {
        Command::new(bin())
            .current_dir(dir.path())
            .args(["sweep", "merge"])
            .args(inputs)
            .args(["--out", out])
            .output()
            .unwrap()
    };
    let m = merge(
        &["part2.csv", "part0.csv", "part3.csv", "part1.csv"],
        "merged.csv",
    );
    assert!(m.status.success(), "{}", String::from_utf8_lossy(&m.stderr));
    assert!(String::from_utf8_lossy(&m.stdout).contains("merged.csv: 9 of 9 runs"));
    assert_eq!(
        std::fs::read(dir.path().join("merged.csv")).unwrap(),
        std::fs::read(dir.path().join("all.csv")).unwrap()
    );
    let meta: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("merged.meta.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(meta["shard"], serde_json::Value::Null);
    assert_eq!(meta["complete"], true);
    // A missing shard, a shard twice, a file of another sweep: refused, nothing written.
    for (inputs, want) in [
        (
            &["part0.csv", "part1.csv", "part2.csv"][..],
            "run 3 of 9 is in none",
        ),
        (
            &[
                "part0.csv",
                "part1.csv",
                "part2.csv",
                "part3.csv",
                "part1.csv",
            ][..],
            "run 1 is in both",
        ),
        (&["part0.csv", "all.csv"][..], "run 0 is in both"),
    ] {
        let m = merge(inputs, "bad.csv");
        let err = String::from_utf8_lossy(&m.stderr);
        assert_eq!(m.status.code(), Some(2), "{err}");
        assert!(err.contains(want), "{inputs:?}: {err}");
        let files = names(dir.path());
        assert!(
            files
                .iter()
                .all(|f| !f.starts_with("bad") && !f.ends_with(".part")),
            "{files:?}"
        );
    }
    let o = Command::new(bin())
        .current_dir(dir.path())
        .args([
            "sweep",
            "case1-m2-3",
            "--set",
            "sim.duration_s=1",
            "--quiet",
        ])
        .args(["--vary", "plant.m2=1,2", "--out", "other.csv"])
        .output()
        .unwrap();
    assert!(o.status.success());
    let m = merge(&["part0.csv", "other.csv"], "bad.csv");
    assert_eq!(m.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&m.stderr).contains("is not of the same sweep"));
    // An existing --out is refused without --force.
    let m = merge(
        &["part0.csv", "part1.csv", "part2.csv", "part3.csv"],
        "merged.csv",
    );
    assert_eq!(m.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&m.stderr).contains("already exists"));
}

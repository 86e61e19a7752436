//! Issue 13, repro 2: an `armlab run --export` interrupted by a signal leaves no temporary
//! file behind and exits 128 + n; one killed with SIGKILL (which cannot be caught) leaves its
//! part files, and the next export into that folder removes them, never those of an export
//! still running.

use crate::pty;

use std::path::Path;
use std::process::Child;
use std::time::{Duration, Instant};

use armlab::signals::{SIGHUP, SIGINT, SIGQUIT, SIGTERM};
use pty::{PATIENCE, command, preset_with};

/// An hour-long run (3.6 M steps): its export is still being written when the signal comes.
fn long_preset(dir: &Path) -> String {
    let p = dir.join("long.toml");
    std::fs::write(&p, preset_with("case1-m2-3", &[("duration_s", "3600.0")])).unwrap();
    p.to_str().unwrap().to_string()
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn parts(dir: &Path) -> Vec<String> {
    names(dir)
        .into_iter()
        .filter(|n| n.starts_with(".armlab-") && n.ends_with(".part"))
        .collect()
}

/// Starts a long export into `out` and waits until its part files (those not in `other`) have
/// rows in them.
fn exporting(preset: &str, out: &Path, other: &[String]) -> Child {
    let mut child = command()
        .args(["run", preset, "--export", out.to_str().unwrap()])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::inherit())
        .spawn()
        .unwrap();
    let until = Instant::now() + PATIENCE;
    let ready = || {
        let sizes: Vec<u64> = parts(out)
            .iter()
            .filter(|n| !other.contains(n))
            .filter_map(|n| std::fs::metadata(out.join(n)).ok().map(|m| m.len()))
            .collect();
        !sizes.is_empty() && sizes.iter().all(|&s| s > 10_000)
    };
    while !ready() {
        if Instant::now() >= until {
            let _ = child.kill();
            let _ = child.wait();
            panic!("no part file appeared: {:?}", names(out));
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    child
}

fn signal(child: &Child, sig: i32) {
    let pid = rustix::process::Pid::from_raw(child.id() as i32).unwrap();
    let sig = rustix::process::Signal::from_named_raw(sig).unwrap();
    rustix::process::kill_process(pid, sig).unwrap();
}

fn wait(child: &mut Child) -> std::process::ExitStatus {
    let until = Instant::now() + PATIENCE;
    loop {
        if let Some(st) = child.try_wait().unwrap() {
            return st;
        }
        if Instant::now() >= until {
            let _ = child.kill();
            panic!("the run did not end");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn each_catchable_signal_removes_the_part_files_and_exits_128_plus_n() {
    let dir = tempfile::tempdir().unwrap();
    let preset = long_preset(dir.path());
    for sig in [SIGINT, SIGTERM, SIGHUP, SIGQUIT] {
        let out = dir.path().join(format!("out-{sig}"));
        std::fs::create_dir(&out).unwrap();
        let mut child = exporting(&preset, &out, &[]);
        signal(&child, sig);
        let st = wait(&mut child);
        assert_eq!(st.code(), Some(128 + sig), "signal {sig}: {st:?}");
        assert!(
            names(&out).is_empty(),
            "signal {sig} left {:?}",
            names(&out)
        );
    }
}

#[test]
fn after_a_kill_9_the_next_export_removes_the_stale_parts_but_not_a_running_exports() {
    let dir = tempfile::tempdir().unwrap();
    let preset = long_preset(dir.path());
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    // SIGKILL cannot be caught: its part files stay.
    let mut killed = exporting(&preset, &out, &[]);
    let killed_pid = killed.id();
    killed.kill().unwrap();
    let _ = killed.wait();
    let stale = parts(&out);
    assert_eq!(stale.len(), 2, "{stale:?}");
    assert!(
        stale
            .iter()
            .all(|n| n.starts_with(&format!(".armlab-{killed_pid}-")))
    );
    // Another export is under way in the same folder.
    let mut running = exporting(&preset, &out, &stale);
    let running_parts: Vec<String> = parts(&out)
        .into_iter()
        .filter(|n| !stale.contains(n))
        .collect();
    assert_eq!(running_parts.len(), 2);
    // A short export into the folder: the dead process's parts go, the running one's stay.
    let done = command()
        .args(["run", "nominal", "--set", "sim.duration_s=0.05", "--export"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(done.status.code(), Some(0), "{done:?}");
    let now = names(&out);
    for s in &stale {
        assert!(!now.contains(s), "stale {s} still there: {now:?}");
    }
    for r in &running_parts {
        assert!(
            now.contains(r),
            "a running export's {r} was removed: {now:?}"
        );
    }
    for f in [
        "nominal-computed_torque.csv",
        "nominal-fuzzy_fnn.csv",
        "nominal.meta.json",
    ] {
        assert!(now.contains(&f.to_string()), "{now:?}");
    }
    signal(&running, SIGTERM);
    assert_eq!(wait(&mut running).code(), Some(143));
    assert!(parts(&out).is_empty(), "{:?}", names(&out));
}

#[test]
fn a_run_without_export_interrupted_exits_128_plus_n() {
    let dir = tempfile::tempdir().unwrap();
    let preset = long_preset(dir.path());
    let mut child = command()
        .args(["run", &preset])
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The run takes minutes; its signal thread is up once the process runs its first steps,
    // which a readiness marker cannot show: wait until it has used some CPU.
    let until = Instant::now() + PATIENCE;
    while pty::cpu_ticks(child.id() as i32).unwrap_or(0) < 5 {
        assert!(Instant::now() < until);
        std::thread::sleep(Duration::from_millis(10));
    }
    signal(&child, SIGINT);
    let st = wait(&mut child);
    assert_eq!(st.code(), Some(130), "{st:?}");
}

/// A signal ignored when armlab starts (`trap '' TERM`, `nohup`) stays ignored: the export
/// goes on writing after SIGTERM, and a SIGINT then ends it cleanly with 130.
#[test]
fn a_signal_ignored_at_start_stays_ignored() {
    let dir = tempfile::tempdir().unwrap();
    let preset = long_preset(dir.path());
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let mut child = pty::default_signals_in(std::process::Command::new("sh"))
        .args(["-c", "trap '' TERM; exec \"$0\" run \"$1\" --export \"$2\""])
        .arg(pty::armlab())
        .arg(&preset)
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let written = |out: &Path| -> u64 {
        parts(out)
            .iter()
            .filter_map(|n| std::fs::metadata(out.join(n)).ok().map(|m| m.len()))
            .sum()
    };
    let until = Instant::now() + PATIENCE;
    while written(&out) < 100_000 {
        assert!(Instant::now() < until && child.try_wait().unwrap().is_none());
        std::thread::sleep(Duration::from_millis(10));
    }
    signal(&child, SIGTERM);
    // Still writing well after the signal (a handled SIGTERM ends it within milliseconds).
    let after = written(&out);
    while written(&out) < after + 2_000_000 {
        assert!(
            child.try_wait().unwrap().is_none(),
            "SIGTERM ended the run though it was ignored"
        );
        assert!(Instant::now() < until);
        std::thread::sleep(Duration::from_millis(10));
    }
    signal(&child, SIGINT);
    assert_eq!(wait(&mut child).code(), Some(130));
    assert!(names(&out).is_empty(), "{:?}", names(&out));
}

/// The signals that end a process, as a bit mask of `/proc/PID/status`'s `SigCgt` line (the
/// signals it catches).
fn caught(pid: u32) -> u64 {
    std::fs::read_to_string(format!("/proc/{pid}/status"))
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("SigCgt:"))
                .and_then(|h| u64::from_str_radix(h.trim(), 16).ok())
        })
        .unwrap_or(0)
}

/// `fis`, `figures` and `replay --export` catch the terminating signals as `run` does: each
/// signal, sent while the command is still simulating an hour-long run, ends it with 128 + n
/// (an exit of its own, not a death by the signal, which would leave part files if it came
/// while the files are written) and leaves the target folder as it was: empty.
#[test]
fn fis_figures_and_replay_catch_each_signal_and_leave_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let preset = long_preset(dir.path());
    // A sidecar whose run is an hour long: a 30 s export's, its duration edited.
    let short = dir.path().join("short");
    std::fs::create_dir(&short).unwrap();
    let st = command()
        .args(["run", "case1-m2-3", "--export", short.to_str().unwrap()])
        .stdout(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(st.success());
    let sidecar = short.join("case1-m2-3.meta.json");
    let mut meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&sidecar).unwrap()).unwrap();
    for key in ["params", "initial_params"] {
        meta[key]["sim"]["duration_s"] = serde_json::json!(3600.0);
    }
    let long_sidecar = dir.path().join("long.meta.json");
    std::fs::write(&long_sidecar, meta.to_string()).unwrap();
    let mask = |sig: i32| 1u64 << (sig - 1);
    for (what, args) in [
        ("fis", vec!["fis", &preset, "--at", "end"]),
        ("figures", vec!["figures", &preset]),
        (
            "replay",
            vec!["replay", long_sidecar.to_str().unwrap(), "--export"],
        ),
    ] {
        for sig in [SIGINT, SIGTERM, SIGHUP, SIGQUIT] {
            let out = dir.path().join(format!("{what}-{sig}"));
            std::fs::create_dir(&out).unwrap();
            let mut cmd = command();
            cmd.args(&args);
            if what != "replay" {
                cmd.arg("--out");
            }
            let mut child = cmd
                .arg(&out)
                .stdout(std::process::Stdio::null())
                .spawn()
                .unwrap();
            let until = Instant::now() + PATIENCE;
            let all = [SIGINT, SIGTERM, SIGHUP, SIGQUIT]
                .iter()
                .fold(0, |m, &s| m | mask(s));
            while caught(child.id()) & all != all {
                if Instant::now() >= until || child.try_wait().unwrap().is_some() {
                    let _ = child.kill();
                    panic!("{what}: the signals are not caught");
                }
                std::thread::sleep(Duration::from_millis(5));
            }
            signal(&child, sig);
            let st = wait(&mut child);
            assert_eq!(st.code(), Some(128 + sig), "{what}, signal {sig}: {st:?}");
            assert!(
                names(&out).is_empty(),
                "{what}, signal {sig} left {:?}",
                names(&out)
            );
        }
    }
}

/// The runs of the sweep the next test interrupts: 1 s each, one at a time, so that it is
/// still running when the signal comes (seconds in a debug build).
const SWEEP_RUNS: usize = 400;

/// `armlab sweep` of [`SWEEP_RUNS`] runs into `out`, started with default signal dispositions,
/// or with SIGINT ignored (as a non-interactive shell starts a background job) when
/// `ignore_sigint`.
#[allow(unsafe_code)]
fn sweeping(out: &Path, ignore_sigint: bool) -> Child {
    use std::os::unix::process::CommandExt as _;
    let mut cmd = command();
    cmd.args(["sweep", "case1-m2-3", "--set", "sim.duration_s=1", "--vary"])
        .arg(format!("plant.m2=1:9:{SWEEP_RUNS}"))
        .args(["--jobs", "1", "--out"])
        .arg(out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped());
    if ignore_sigint {
        // SAFETY: only signal(2) between fork and exec (after `command`'s defaults).
        unsafe {
            cmd.pre_exec(|| {
                libc::signal(libc::SIGINT, libc::SIG_IGN);
                Ok(())
            });
        }
    }
    cmd.spawn().unwrap()
}

/// The complete rows of a sweep CSV (lines after the header that end in a newline).
fn complete_rows(csv: &Path) -> usize {
    std::fs::read(csv).map_or(0, |b| {
        b.iter().filter(|&&c| c == b'\n').count().saturating_sub(1)
    })
}

/// Waits until `csv` holds `n` complete rows (the stop-flag handlers are in place by then).
fn wait_rows(child: &mut Child, csv: &Path, n: usize) {
    let until = Instant::now() + PATIENCE;
    while complete_rows(csv) < n {
        if Instant::now() >= until || child.try_wait().unwrap().is_some() {
            let _ = child.kill();
            panic!("the sweep wrote no rows");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Rows 0 … n − 1, in order, each whole; the sidecar's count and completeness agree.
fn assert_in_order(csv: &Path, complete: bool) -> usize {
    let text = std::fs::read_to_string(csv).unwrap();
    assert!(text.ends_with('\n'), "complete rows only");
    let n = text.lines().count() - 1;
    for (i, line) in text.lines().skip(1).enumerate() {
        assert!(
            line.starts_with(&format!("{i},")),
            "row {i} in order: {line}"
        );
    }
    let meta_file = csv.with_extension("meta.json");
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(meta_file).unwrap()).unwrap();
    assert_eq!(
        (meta["rows"].as_u64(), meta["complete"].as_bool()),
        (Some(n as u64), Some(complete))
    );
    n
}

/// The stderr of a child that has ended.
fn stderr_of(child: &mut Child) -> String {
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    err
}

/// `sweep` follows the signal policy of every command: a SIGINT that was ignored when it
/// started stays ignored, and the sweep runs to its end (status 0, every row); without the
/// inherited ignore, SIGINT stops it between two rows as documented (status 130, the complete
/// rows in order, the sidecar saying it is not complete).
#[test]
fn a_sweep_started_with_sigint_ignored_runs_through_it_and_stops_at_it_otherwise() {
    let dir = tempfile::tempdir().unwrap();
    let mask = |sig: i32| 1u64 << (sig - 1);

    let csv = dir.path().join("ignored.csv");
    let mut child = sweeping(&csv, true);
    wait_rows(&mut child, &csv, 3);
    let cgt = caught(child.id());
    assert_ne!(cgt & mask(SIGTERM), 0, "SIGTERM stops the sweep: caught");
    assert_eq!(
        cgt & mask(SIGINT),
        0,
        "SIGINT was ignored at start: not caught"
    );
    signal(&child, SIGINT);
    let at_signal = complete_rows(&csv);
    assert!(
        at_signal < SWEEP_RUNS,
        "the sweep ended before the signal came: not a test of it"
    );
    let st = wait(&mut child);
    let err = stderr_of(&mut child);
    assert_eq!(st.code(), Some(0), "{err}");
    assert!(!err.contains("interrupted"), "{err}");
    assert_eq!(assert_in_order(&csv, true), SWEEP_RUNS);

    let csv = dir.path().join("default.csv");
    let mut child = sweeping(&csv, false);
    wait_rows(&mut child, &csv, 3);
    assert_ne!(caught(child.id()) & mask(SIGINT), 0, "SIGINT caught");
    signal(&child, SIGINT);
    let st = wait(&mut child);
    let err = stderr_of(&mut child);
    assert_eq!(st.code(), Some(130), "{err}");
    assert!(err.contains("interrupted after"), "{err}");
    let n = assert_in_order(&csv, false);
    assert!((3..SWEEP_RUNS).contains(&n), "{n} rows");
    assert!(
        names(dir.path()).iter().all(|f| !f.ends_with(".part")),
        "{:?}",
        names(dir.path())
    );
}

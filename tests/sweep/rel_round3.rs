//! Issue 24 (reliability round 3), sweep files through the built binary: one `--resume` at a
//! time (the second refused naming the first's pid); `--force` replaces links instead of
//! writing through them, and never a device; outputs honour the umask; rows held to the
//! sweep's plan by `--resume`, `merge` and `figures --sweep`; a failed merge leaves nothing, a
//! failed resume cuts nothing, and blank lines at the end of a resumed CSV do not stay mid-file.

use std::os::unix::fs::{MetadataExt as _, PermissionsExt as _};
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn bin() -> std::path::PathBuf {
    assert_cmd::cargo::cargo_bin("armlab")
}

/// 6 runs of 0.2 s of `nominal`.
const SWEEP: [&str; 6] = [
    "nominal",
    "--set",
    "sim.duration_s=0.2",
    "--vary",
    "plant.m2=1:6:6",
    "--quiet",
];

fn sweep(dir: &Path, out: &str, extra: &[&str]) -> Output {
    Command::new(bin())
        .current_dir(dir)
        .arg("sweep")
        .args(SWEEP)
        .args(["--out", out])
        .args(extra)
        .output()
        .unwrap()
}

fn armlab(dir: &Path, args: &[&str]) -> Output {
    Command::new(bin())
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap()
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap()
}

#[test]
fn a_second_resume_on_one_file_is_refused_naming_the_first() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A long sweep: 400 runs of 1 s on one job.
    let long = [
        "sweep",
        "nominal",
        "--set",
        "sim.duration_s=1",
        "--vary",
        "plant.m2=1:9:400",
        "--quiet",
        "--jobs",
        "1",
        "--out",
        "l.csv",
    ];
    let mut first = Command::new(bin())
        .current_dir(d)
        .args(long)
        .arg("--resume")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let until = Instant::now() + Duration::from_secs(60);
    while std::fs::read_to_string(d.join("l.csv")).map_or(0, |t| t.lines().count()) < 3 {
        assert!(Instant::now() < until, "the first sweep wrote no row");
        std::thread::sleep(Duration::from_millis(20));
    }
    for extra in ["--resume", "--force"] {
        let second = armlab(d, &[&long[..], &[extra]].concat());
        assert_eq!(second.status.code(), Some(2), "{extra}");
        let e = err(&second);
        assert!(
            e.contains(&format!(
                "l.csv: another armlab sweep (pid {}) is writing it",
                first.id()
            )),
            "{e}"
        );
    }
    first.kill().unwrap();
    first.wait().unwrap();
    // The lock went with its process: the resume finishes the file, each run once.
    let o = armlab(d, &[&long[..], &["--resume"]].concat());
    assert!(o.status.success(), "{}", err(&o));
    let runs: Vec<u64> = read(&d.join("l.csv"))
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(runs, (0..400).collect::<Vec<_>>());
    let meta: serde_json::Value = serde_json::from_str(&read(&d.join("l.meta.json"))).unwrap();
    assert!(meta.get("pid").is_none(), "no pid once the sweep stopped");
}

#[test]
fn force_replaces_links_and_refuses_devices() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("target.csv"), "precious\n").unwrap();
    std::fs::write(d.join("hard.csv"), "precious too\n").unwrap();
    std::os::unix::fs::symlink("target.csv", d.join("s.csv")).unwrap();
    std::fs::hard_link(d.join("hard.csv"), d.join("h.csv")).unwrap();
    for out in ["s.csv", "h.csv"] {
        let o = sweep(d, out, &["--force"]);
        assert!(o.status.success(), "{out}: {}", err(&o));
        let m = std::fs::symlink_metadata(d.join(out)).unwrap();
        assert!(m.is_file() && m.nlink() == 1, "{out} is a file of its own");
        assert!(read(&d.join(out)).starts_with("run,seed,plant.m2,"));
    }
    assert_eq!(read(&d.join("target.csv")), "precious\n");
    assert_eq!(read(&d.join("hard.csv")), "precious too\n");
    // A link to a device is replaced too; a device itself never.
    std::os::unix::fs::symlink("/dev/full", d.join("full.csv")).unwrap();
    let o = sweep(d, "full.csv", &["--force"]);
    assert!(o.status.success(), "{}", err(&o));
    assert!(
        std::fs::symlink_metadata(d.join("full.csv"))
            .unwrap()
            .is_file()
    );
    let o = sweep(d, "/dev/full", &["--force"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err(&o).contains("/dev/full: not a regular file (a device, a FIFO or a socket)"),
        "{}",
        err(&o)
    );
    assert!(!Path::new("/dev/full.meta.json").exists());
    // --resume does not read through a link to a device either, and leaves its sidecar.
    std::fs::remove_file(d.join("full.csv")).unwrap();
    std::os::unix::fs::symlink("/dev/zero", d.join("full.csv")).unwrap();
    let before = read(&d.join("full.meta.json"));
    let o = sweep(d, "full.csv", &["--resume"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err(&o).contains("full.csv: a device, not a regular file"),
        "{}",
        err(&o)
    );
    assert_eq!(read(&d.join("full.meta.json")), before);
}

fn mode(p: &Path) -> u32 {
    std::fs::metadata(p).unwrap().permissions().mode() & 0o777
}

#[test]
fn sweep_and_merge_outputs_honour_the_umask() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let script = format!(
        "umask 027 && {b} sweep {s} --out a.csv --shard 0/2 && {b} sweep {s} --out b.csv \
         --shard 1/2 && {b} sweep merge a.csv b.csv --out m.csv > /dev/null",
        b = bin().display(),
        s = SWEEP.join(" ")
    );
    let ok = Command::new("sh")
        .current_dir(d)
        .args(["-c", &script])
        .status()
        .unwrap();
    assert!(ok.success());
    for f in ["a.csv", "a.meta.json", "m.csv", "m.meta.json"] {
        assert_eq!(mode(&d.join(f)), 0o640, "{f}");
    }
}

/// A whole sweep `a.csv` and its lines.
fn whole(d: &Path) -> Vec<String> {
    let o = sweep(d, "a.csv", &[]);
    assert!(o.status.success(), "{}", err(&o));
    read(&d.join("a.csv")).lines().map(String::from).collect()
}

fn write_lines(p: &Path, lines: &[String]) {
    std::fs::write(p, lines.join("\n") + "\n").unwrap();
}

#[test]
fn rows_not_of_the_plan_are_refused_by_resume_merge_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let lines = whole(d);
    std::fs::create_dir(d.join("figs")).unwrap();
    let field = |n: usize, col: usize, v: &str| {
        let mut l = lines.clone();
        let mut f: Vec<String> = l[n].split(',').map(String::from).collect();
        f[col] = v.into();
        l[n] = f.join(",");
        l
    };
    let cases = [
        (
            field(2, 1, "12345"),
            "line 3: seed 12345, but run 1 of this sweep has seed",
        ),
        (
            field(3, 2, "2.5"),
            "line 4: plant.m2 = 2.5, but run 2 of this sweep has plant.m2 = 3",
        ),
        (
            field(4, 0, "9"),
            "line 5: run 9 is beyond the sweep's 6 runs",
        ),
        (
            [&lines[..3], &lines[2..]].concat(),
            "line 4: run 1 again: a run is listed once, in order",
        ),
        (
            [&lines[..3], &lines[4..]].concat(),
            "line 4: run 3 where run 2 was due: the runs between are missing",
        ),
    ];
    let meta = read(&d.join("a.meta.json"));
    for (bad, want) in cases {
        write_lines(&d.join("a.csv"), &bad);
        let o = armlab(d, &["figures", "--sweep", "a.csv", "--out", "figs"]);
        assert_eq!(o.status.code(), Some(2), "{want}");
        assert!(
            err(&o).contains(&format!("a.csv: {want}")),
            "figures: {}",
            err(&o)
        );
        let o = armlab(d, &["tui", "--sweep", "a.csv"]);
        assert!(
            err(&o).contains(&format!("a.csv: {want}")),
            "tui: {}",
            err(&o)
        );
        // merge: no output left.
        std::fs::copy(d.join("a.meta.json"), d.join("b.meta.json")).unwrap();
        write_lines(&d.join("b.csv"), &bad);
        let o = armlab(d, &["sweep", "merge", "b.csv", "--out", "m.csv"]);
        assert_eq!(o.status.code(), Some(2), "{want}");
        assert!(
            err(&o).contains(&format!("b.csv: {want}")),
            "merge: {}",
            err(&o)
        );
        assert!(!d.join("m.csv").exists() && !d.join("m.meta.json").exists());
        assert!(
            std::fs::read_dir(d).unwrap().all(|e| !e
                .unwrap()
                .file_name()
                .to_string_lossy()
                .ends_with(".part"))
        );
        // --resume: refused, the file as it was.
        let o = sweep(d, "a.csv", &["--resume"]);
        assert_eq!(o.status.code(), Some(2), "{want}");
        assert!(
            err(&o).contains(&format!("a.csv: {want}")),
            "resume: {}",
            err(&o)
        );
        assert_eq!(read(&d.join("a.csv")), bad.join("\n") + "\n");
        assert_eq!(read(&d.join("a.meta.json")), meta);
    }
}

#[test]
fn a_resume_cuts_nothing_on_a_bad_header_and_keeps_no_blank_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let lines = whole(d);
    // A header half written (no line end): refused, not cut to nothing.
    let half = &lines[0][..20];
    std::fs::write(d.join("a.csv"), half).unwrap();
    let o = sweep(d, "a.csv", &["--resume"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(err(&o).contains("a.csv: holds no header"), "{}", err(&o));
    assert_eq!(read(&d.join("a.csv")), half);
    // Three rows then blank lines: the resumed file has none mid-file.
    std::fs::write(d.join("a.csv"), lines[..4].join("\n") + "\n\n\n").unwrap();
    let o = sweep(d, "a.csv", &["--resume"]);
    assert!(o.status.success(), "{}", err(&o));
    assert_eq!(read(&d.join("a.csv")), lines.join("\n") + "\n");
    // And with Windows line ends after the last row.
    std::fs::write(d.join("a.csv"), lines[..4].join("\n") + "\n\r\n\r\n").unwrap();
    let o = sweep(d, "a.csv", &["--resume"]);
    assert!(o.status.success(), "{}", err(&o));
    assert_eq!(read(&d.join("a.csv")), lines.join("\n") + "\n");
}

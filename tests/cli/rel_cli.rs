//! Issue 13, the headless command line against hostile input and broken descriptors, through
//! the built binary: unwritable stderr, closed stdout, no terminal, huge files, bytes that are
//! not text, control characters, tables given as arrays, numbers of any size.

use crate::pty;

use std::fs::File;
use std::io::Write as _;
use std::path::Path;
use std::process::{Command, Output, Stdio};

use pty::{command, preset_with};

fn run(args: &[&str]) -> Output {
    command().args(args).output().unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> String {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p.to_str().unwrap().to_string()
}

/// The `nominal` preset shortened to 0.05 s, with `edits`.
fn short(edits: &[(&str, &str)]) -> String {
    let mut e = vec![("duration_s", "0.05")];
    e.extend_from_slice(edits);
    preset_with("nominal", &e)
}

// ---- repro 5: an unwritable stderr never panics; results first, diagnostics after ----

#[test]
fn an_unwritable_stderr_is_not_a_panic() {
    let full = || File::options().write(true).open("/dev/full").unwrap();
    let out = command()
        .args(["run", "/nonexist"])
        .stderr(full())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    // A diverging run still prints its table on stdout, and exits 3.
    let out = command()
        .args(["run", "diverge-demo"])
        .stderr(full())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3), "{out:?}");
    assert!(text(&out.stdout).contains("fuzzy + FNN DIVERGED at t = 0.001 s"));
    // A bad flag: clap's own message goes to the full stderr, the status is still 2.
    let out = command().arg("--bogus").stderr(full()).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{out:?}");
}

#[test]
fn a_closed_pipe_on_stderr_is_not_a_panic() {
    for (args, code) in [
        (&["run", "/nonexist"][..], 2),
        (&["run", "diverge-demo"][..], 3),
    ] {
        let mut child = command()
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // The reader of stderr goes away before anything is written.
        drop(child.stderr.take());
        let out = child.wait_with_output().unwrap();
        assert_eq!(out.status.code(), Some(code), "{args:?}: {out:?}");
    }
}

#[test]
fn the_table_comes_first_and_the_diagnostic_after_it_names_the_cause() {
    // stdout and stderr on one pipe, as on a terminal.
    let out = Command::new("sh")
        .args(["-c", "\"$0\" run diverge-demo 2>&1"])
        .arg(pty::armlab())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3));
    let all = text(&out.stdout);
    let table = all.find("fuzzy + FNN DIVERGED").expect("the table");
    let diag = all
        .find("error: fuzzy + FNN diverged at t = 0.001 s: joint 1 speed")
        .expect("the diagnostic names controller, time and cause");
    assert!(table < diag, "{all}");
    assert!(!all.contains("see above"), "{all}");
}

// ---- repro 6: huge preset files are refused before they are read ----

#[test]
fn a_50_mb_preset_is_refused_with_its_size() {
    let dir = tempfile::tempdir().unwrap();
    // One 10 M-element array, as in the report.
    let mut head = short(&[]).replace("q_rad = [0.2, 0.2]", "q_rad = [");
    let cut = head.find("q_rad = [").unwrap() + "q_rad = [".len();
    let tail = head.split_off(cut);
    let mut f = File::create(dir.path().join("big.toml")).unwrap();
    f.write_all(head.as_bytes()).unwrap();
    let chunk = "0.2, ".repeat(100_000);
    for _ in 0..100 {
        f.write_all(chunk.as_bytes()).unwrap();
    }
    f.write_all(b"0.2]").unwrap();
    f.write_all(tail.as_bytes()).unwrap();
    drop(f);
    let len = std::fs::metadata(dir.path().join("big.toml"))
        .unwrap()
        .len();
    assert!(len > 50_000_000);
    let out = run(&["run", dir.path().join("big.toml").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(
        err.contains(&format!(
            "{len} bytes is too large for a preset (at most 1048576 bytes"
        )),
        "{err}"
    );
}

#[test]
fn a_4_gb_file_is_refused_without_reading_it() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("huge.toml");
    // Sparse: its size is 4 GiB, its blocks none.
    File::create(&p).unwrap().set_len(4 << 30).unwrap();
    let out = run(&["run", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("4294967296 bytes is too large for a preset"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn many_small_tables_within_the_limit_are_refused_quickly_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let mut t = short(&[]);
    for i in 0..60_000 {
        t.push_str(&format!("[t{i}]\n"));
    }
    assert!(t.len() < 1 << 20);
    let p = write(dir.path(), "tables.toml", t.as_bytes());
    let out = run(&["run", &p]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("t0: unknown key at the top level"),
        "{}",
        text(&out.stderr)
    );
}

// ---- repro 8: a closed stdout is status 2 ----

#[test]
fn a_closed_stdout_is_status_2_and_dev_null_is_not() {
    for cmd in ["paper", "run nominal", "--version"] {
        let out = Command::new("sh")
            .args(["-c", &format!("exec \"$0\" {cmd} >&-")])
            .arg(pty::armlab())
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{cmd}: {out:?}");
        assert!(
            text(&out.stderr).contains("error: standard output is closed"),
            "{}",
            text(&out.stderr)
        );
    }
    let out = Command::new("sh")
        .args(["-c", "exec \"$0\" paper >/dev/null"])
        .arg(pty::armlab())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{out:?}");
}

// ---- repro 9: no terminal; TUI flags only where they apply ----

#[test]
fn without_any_terminal_the_workbench_exits_2_and_writes_no_escape_code() {
    for args in [&[][..], &["tui", "nominal"][..], &["--fps", "10"][..]] {
        let dir = tempfile::tempdir().unwrap();
        let out_path = dir.path().join("out.txt");
        // setsid: a session of its own, with no controlling terminal; -w waits for it.
        let status = Command::new("setsid")
            .arg("-w")
            .arg(pty::armlab())
            .args(args)
            .stdin(Stdio::null())
            .stdout(File::create(&out_path).unwrap())
            .stderr(File::create(dir.path().join("err.txt")).unwrap())
            .status()
            .unwrap();
        assert_eq!(status.code(), Some(2), "{args:?}");
        let out = std::fs::read(&out_path).unwrap();
        let err = std::fs::read(dir.path().join("err.txt")).unwrap();
        assert!(out.is_empty(), "{:?}", text(&out));
        assert!(!err.contains(&0x1b), "{:?}", text(&err));
        assert!(
            text(&err).starts_with("error: no terminal: use `armlab run"),
            "{}",
            text(&err)
        );
    }
}

#[test]
fn tui_flags_before_a_subcommand_are_an_error() {
    for args in [
        &["--fps", "10", "run", "nominal"][..],
        &["--marker", "dot", "paper"][..],
        &["--set", "plant.m2=3", "run", "nominal"][..],
    ] {
        let out = run(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = text(&out.stderr);
        assert!(err.contains("cannot be used with"), "{err}");
        assert!(out.stdout.is_empty());
    }
    // On `run` itself they are unknown.
    let out = run(&["run", "nominal", "--fps", "10"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("--fps"));
}

// ---- repro 10: the place and the real cause ----

#[test]
fn bytes_that_are_not_utf8_are_located() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, Vec<u8>, &str); 4] = [
        // Bytes 10 (LF) and 13 (a lone CR) end lines 1 and 2; byte 128 is the first bad one.
        ("binary", (0u8..=255).collect(), "line 3, column 115"),
        (
            "latin1",
            b"name = \"x\"\n\n[plant]\nm2 = 3.0 # caf\xe9\n".to_vec(),
            "line 4, column 15",
        ),
        (
            "utf16",
            b"\xff\xfen\x00a\x00m\x00e\x00".to_vec(),
            "line 1, column 1",
        ),
        // A CR-only file: its lines are counted at each CR.
        (
            "cr-only",
            b"name = \"x\"\r\r[plant]\rm2 = 3.0 # \xe9\r".to_vec(),
            "line 4, column 12",
        ),
    ];
    for (name, bytes, at) in cases {
        let p = write(dir.path(), &format!("{name}.toml"), &bytes);
        let out = run(&["run", &p]);
        assert_eq!(out.status.code(), Some(2), "{name}");
        let err = text(&out.stderr);
        assert!(err.contains(at), "{name}: {err}");
        assert!(err.contains("not UTF-8 text (byte "), "{name}: {err}");
    }
}

#[test]
fn a_lone_cr_is_a_line_break_for_locating() {
    let dir = tempfile::tempdir().unwrap();
    // The TOML parser refuses a lone CR: the message points at it, at the end of line 1, and
    // shows line 1 alone, not the whole file as one line.
    let p = write(
        dir.path(),
        "cr.toml",
        b"name = \"x\"\r[sim]\rdt_s = 0.001\rduration_s = 30.0\r",
    );
    let out = run(&["run", &p]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(err.contains("line 1, column 11: carriage return"), "{err}");
    assert!(err.contains("\n  | name = \"x\"\n"), "{err}");
    assert!(!err.contains("[sim]"), "{err}");
}

#[test]
fn a_symlink_loop_is_reported_as_such_not_as_a_missing_file() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.toml");
    let b = dir.path().join("b.toml");
    std::os::unix::fs::symlink(&b, &a).unwrap();
    std::os::unix::fs::symlink(&a, &b).unwrap();
    let out = run(&["run", a.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(err.contains("os error 40"), "{err}");
    assert!(!err.contains("no such file"), "{err}");
}

#[test]
fn a_folder_that_cannot_be_searched_is_reported_as_permission_denied() {
    let dir = tempfile::tempdir().unwrap();
    let locked = dir.path().join("locked");
    std::fs::create_dir(&locked).unwrap();
    std::fs::write(locked.join("p.toml"), short(&[])).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(dir.path(), std::fs::Permissions::from_mode(0o755)).unwrap();
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o000)).unwrap();
    let target = locked.join("p.toml");
    let root = rustix::process::geteuid().is_root();
    let out = if root {
        // Root reads anything: drop to nobody for the run (util-linux setpriv).
        Command::new("setpriv")
            .args(["--reuid=65534", "--regid=65534", "--clear-groups"])
            .arg(pty::armlab())
            .args(["run", target.to_str().unwrap()])
            .output()
            .unwrap()
    } else {
        run(&["run", target.to_str().unwrap()])
    };
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o755)).unwrap();
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    let err = text(&out.stderr);
    assert!(err.contains("os error 13"), "{err}");
    assert!(!err.contains("no such file"), "{err}");
}

#[test]
fn a_duplicate_key_or_table_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let t = short(&[]).replace("m1 = 0.5            # kg", "m1 = 0.5\nm1 = 0.6");
    let p = write(dir.path(), "dup.toml", t.as_bytes());
    let err = text(&run(&["run", &p]).stderr);
    assert!(err.contains("duplicate key `plant.m1`"), "{err}");
    let t = format!("{}\n[plant]\nm1 = 1.0\n", short(&[]));
    let p = write(dir.path(), "dup2.toml", t.as_bytes());
    let err = text(&run(&["run", &p]).stderr);
    assert!(err.contains("duplicate key `plant`"), "{err}");
}

#[test]
fn a_date_time_is_called_a_date_time() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "date.toml",
        short(&[("m2", "1979-05-27")]).as_bytes(),
    );
    let out = run(&["run", &p]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(
        err.contains("plant.m2: invalid type: a date-time (1979-05-27), expected a number"),
        "{err}"
    );
    assert!(!err.contains("map"), "{err}");
    let out = run(&["run", "nominal", "--set", "plant.m2=1979-05-27"]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(
        err.contains("expected a number, found a date-time"),
        "{err}"
    );
}

// ---- repro 11: hostile bytes never reach the terminal ----

#[test]
fn control_characters_from_a_preset_are_escaped_in_messages_and_tables() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "esc.toml",
        b"name = \"x\"\nm2 = 3.0 \x1b]0;PWNED\x07\x1b[2J\n",
    );
    let out = run(&["run", &p]);
    assert_eq!(out.status.code(), Some(2));
    assert!(!out.stderr.contains(&0x1b) && !out.stderr.contains(&0x07));
    assert!(
        text(&out.stderr).contains("  | m2 = 3.0 \\u{1b}]0;PWNED\\u{7}\\u{1b}[2J"),
        "{}",
        text(&out.stderr)
    );
    // A name with escapes (TOML's \u001b) that validates: the table shows it escaped.
    let named = short(&[]).replace(
        "name = \"Nominal arm\"",
        "name = \"x\\u001b]0;PWNED\\u0007\\u009b2J\"",
    );
    let p = write(dir.path(), "named.toml", named.as_bytes());
    let out = run(&["run", &p]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let table = text(&out.stdout);
    assert!(
        table.contains("preset: x\\u{1b}]0;PWNED\\u{7}\\u{9b}2J ("),
        "{table}"
    );
    assert!(!table.contains('\u{1b}') && !table.contains('\u{9b}'));
    // JSON keeps the real name, escaped the JSON way.
    let out = run(&["run", &p, "--json"]);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["params"]["name"], "x\u{1b}]0;PWNED\u{7}\u{9b}2J");
    // A file name with a control character.
    let out = run(&["run", "no\u{1b}[2Jsuch.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(!out.stderr.contains(&0x1b));
    assert!(text(&out.stderr).contains("no\\u{1b}[2Jsuch.toml"));
    // A string value with control characters, in a type error.
    let p = write(
        dir.path(),
        "str.toml",
        short(&[("m2", "\"\\u001b[2J\"")]).as_bytes(),
    );
    let out = run(&["run", &p]);
    assert_eq!(out.status.code(), Some(2));
    assert!(!out.stderr.contains(&0x1b), "{}", text(&out.stderr));
}

// ---- repro 12: tables must be tables ----

#[test]
fn tables_given_as_arrays_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let base = short(&[]);
    let no_measures = {
        let (a, b) = (
            base.find("[measures]").unwrap(),
            base.find("[paper]").unwrap(),
        );
        format!("{}{}", &base[..a], &base[b..])
    };
    let cases = [
        (
            "sim",
            base.replace(
                "[sim]\ndt_s = 0.001\nduration_s = 0.05",
                "sim = [0.001, 30.0]",
            ),
        ),
        (
            "sim",
            base.replace(
                "[sim]\ndt_s = 0.001\nduration_s = 0.05",
                "sim = [0.001, 30.0, 99, 100]",
            ),
        ),
        ("limits", format!("limits = [1000.0, 1000.0]\n{base}")),
        ("measures", format!("measures = [0.5, 0.02]\n{no_measures}")),
    ];
    for (table, t) in cases {
        assert_ne!(t, base, "{table}: the edit applied");
        let p = write(dir.path(), &format!("{table}.toml"), t.as_bytes());
        let out = run(&["run", &p]);
        assert_eq!(out.status.code(), Some(2), "{table}");
        let err = text(&out.stderr);
        assert!(
            err.contains(&format!(
                "{table}: expected a table ([{table}]), found an array"
            )),
            "{table}: {err}"
        );
        assert!(!err.contains("joint 1"), "{err}");
    }
}

// ---- repro 14: huge values ----

/// `nominal` with inertias `j` (plant and model) and the torque limit lifted: computed torque
/// applies torques of about `j`, whose squares overflow from about 1e153 on.
fn heavy(j: &str) -> Vec<String> {
    [
        format!("plant.j1={j}"),
        format!("plant.j2={j}"),
        format!("computed_torque.model.j1={j}"),
        format!("computed_torque.model.j2={j}"),
        "plant.tau_max=1e308".to_string(),
        "sim.duration_s=0.05".to_string(),
    ]
    .into_iter()
    .flat_map(|s| ["--set".to_string(), s])
    .collect()
}

fn run_heavy(j: &str, json: bool) -> Output {
    let mut args = vec!["run".to_string(), "nominal".to_string()];
    args.extend(heavy(j));
    if json {
        args.push("--json".into());
    }
    command().args(&args).output().unwrap()
}

#[test]
fn huge_measures_print_in_scientific_form() {
    let out = run_heavy("1e150", false);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let table = text(&out.stdout);
    for line in table.lines() {
        assert!(line.chars().count() < 200, "{line}");
    }
    assert!(table.contains("e302") || table.contains("e303"), "{table}");
    let out = run(&["run", "nominal", "--set", "sim.dt_s=1e308"]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(err.contains("1e308 is out of range"), "{err}");
    assert!(err.len() < 200, "{err}");
    let out = run(&["run", "nominal", "--set", "plant.m2=1e300"]);
    let table = text(&out.stdout);
    assert!(table.contains("m2 = 1e300 kg"), "{table}");
    assert!(table.lines().all(|l| l.chars().count() < 200), "{table}");
}

#[test]
fn a_measure_that_overflows_is_status_overflow_and_exit_3() {
    let out = run_heavy("1e153", true);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ct = &json["controllers"]["computed_torque"];
    assert_eq!(ct["status"]["state"], "overflow", "{ct}");
    assert_eq!(
        ct["status"]["measures"],
        serde_json::json!(["msat[1]", "msat[2]"])
    );
    assert_eq!(ct["msat"], serde_json::json!([null, null]));
    assert_eq!(json["controllers"]["fuzzy_fnn"]["status"]["state"], "ok");
    let out = run_heavy("1e153", false);
    assert_eq!(out.status.code(), Some(3));
    assert!(text(&out.stdout).contains("computed torque OVERFLOW: msat[1], msat[2]"));
    assert!(
        text(&out.stderr).contains("error: computed torque: msat[1], msat[2] not a finite number"),
        "{}",
        text(&out.stderr)
    );
}

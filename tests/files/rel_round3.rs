//! Issue 24 (reliability round 3), through the built binary: a journal's stem never names a
//! file outside the folder chosen, nor reaches the terminal raw; journals, sweep sidecars and
//! sweep CSVs go through the one reading path (a FIFO is refused without blocking, a device or
//! a huge file without being read); journals hold only what the workbench can apply, and one cut
//! short replays up to its last whole line; `fuzzy.file_digest` is checked in any order and in
//! its form.

use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use armlab::files::journal::{Entry, Event, Header, VERSION, entry_line, header_line};

fn armlab(dir: &Path, args: &[&str]) -> Output {
    Command::new(assert_cmd::cargo::cargo_bin("armlab"))
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A journal of a short `nominal` run under `stem`, with `lines` after its header.
fn journal(stem: &str, lines: &[String]) -> String {
    let mut preset = armlab::preset::parse(armlab::preset::builtin("nominal").unwrap()).unwrap();
    preset.sim.duration_s = 0.2;
    let h = Header {
        armlab_journal: VERSION,
        armlab_version: env!("CARGO_PKG_VERSION").into(),
        source: "nominal".into(),
        stem: stem.into(),
        preset,
    };
    let mut t = header_line(&h);
    t.push('\n');
    for l in lines {
        t.push_str(l);
        t.push('\n');
    }
    t
}

fn end(k: u64) -> String {
    entry_line(&Entry {
        k,
        event: Event::End(true),
    })
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_journal_stem_that_leaves_the_folder_is_refused_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("out")).unwrap();
    let outside = d.join("elsewhere");
    std::fs::create_dir(&outside).unwrap();
    let abs = outside.join("x").display().to_string();
    for stem in ["../x", abs.as_str(), "..", "a/b", ""] {
        std::fs::write(d.join("s.jsonl"), journal(stem, &[end(50)])).unwrap();
        for force in [false, true] {
            let mut args = vec!["replay", "s.jsonl", "--export", "out"];
            if force {
                args.push("--force");
            }
            let o = armlab(d, &args);
            assert_eq!(o.status.code(), Some(2), "{stem:?}: {}", stderr(&o));
            let e = stderr(&o);
            assert!(e.contains("s.jsonl: line 1: stem"), "{stem:?}: {e}");
        }
        assert!(names(&d.join("out")).is_empty(), "{stem:?}");
        assert!(names(&outside).is_empty(), "{stem:?}");
        assert_eq!(names(d), ["elsewhere", "out", "s.jsonl"], "{stem:?}");
    }
}

#[test]
fn control_characters_of_a_stem_never_reach_the_terminal_raw() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("out")).unwrap();
    std::fs::write(d.join("s.jsonl"), journal("a\u{1b}[2Jb", &[end(50)])).unwrap();
    for args in [
        &["replay", "s.jsonl", "--export", "out"][..],
        &["replay", "s.jsonl"][..],
        &["tui", "--replay", "s.jsonl"][..],
    ] {
        let o = armlab(d, args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(
            !o.stderr.contains(&0x1b) && !o.stdout.contains(&0x1b),
            "{args:?}"
        );
        let e = stderr(&o);
        assert!(e.contains("a\\u{1b}[2Jb"), "{args:?}: {e}");
        assert!(e.contains("a control character"), "{e}");
    }
    assert!(names(&d.join("out")).is_empty());
}

/// Runs `args`, which must end within 10 s (a FIFO opened for reading would block forever).
fn within(dir: &Path, args: &[&str]) -> Output {
    let mut child = Command::new(assert_cmd::cargo::cargo_bin("armlab"))
        .current_dir(dir)
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let until = Instant::now() + Duration::from_secs(10);
    while child.try_wait().unwrap().is_none() {
        if Instant::now() > until {
            let _ = child.kill();
            panic!("{args:?} blocked");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn mkfifo(path: &Path) {
    let ok = Command::new("mkfifo").arg(path).status().unwrap().success();
    assert!(ok, "mkfifo");
}

/// A finished sweep `m.csv` (and `m.meta.json`) of 4 runs in `dir`.
fn sweep(dir: &Path) {
    let o = armlab(
        dir,
        &[
            "sweep",
            "nominal",
            "--set",
            "sim.duration_s=0.2",
            "--vary",
            "plant.m2=1:4:4",
            "--out",
            "m.csv",
            "--quiet",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn fifos_devices_and_huge_files_are_refused_before_they_are_read() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    sweep(d);
    let csv = std::fs::read(d.join("m.csv")).unwrap();
    let meta = std::fs::read(d.join("m.meta.json")).unwrap();
    let figures = ["figures", "--sweep", "m.csv", "--out", "figs"];
    std::fs::create_dir(d.join("figs")).unwrap();
    // The sidecar a FIFO, then a link to /dev/zero.
    std::fs::remove_file(d.join("m.meta.json")).unwrap();
    mkfifo(&d.join("m.meta.json"));
    for args in [
        &figures[..],
        &["tui", "--sweep", "m.csv"][..],
        &[
            "sweep",
            "nominal",
            "--set",
            "sim.duration_s=0.2",
            "--vary",
            "plant.m2=1:4:4",
        ][..],
    ] {
        let mut args = args.to_vec();
        if args[0] == "sweep" {
            args.extend(["--out", "m.csv", "--resume", "--quiet"]);
        }
        let o = within(d, &args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let e = stderr(&o);
        // Read (a named pipe, not a regular file) or, for --resume, a target (never replaced).
        assert!(e.contains("m.meta.json: ") && e.contains("FIFO"), "{e}");
    }
    std::fs::remove_file(d.join("m.meta.json")).unwrap();
    std::os::unix::fs::symlink("/dev/zero", d.join("m.meta.json")).unwrap();
    let o = within(d, &figures);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("m.meta.json: a device, not a regular file"),
        "{}",
        stderr(&o)
    );
    // The sidecar back; the CSV a FIFO, a device, a sparse 3 GB file.
    std::fs::remove_file(d.join("m.meta.json")).unwrap();
    std::fs::write(d.join("m.meta.json"), &meta).unwrap();
    std::fs::remove_file(d.join("m.csv")).unwrap();
    mkfifo(&d.join("m.csv"));
    let o = within(d, &figures);
    assert!(
        stderr(&o).contains("m.csv: a named pipe (FIFO), not a regular file"),
        "{}",
        stderr(&o)
    );
    std::fs::remove_file(d.join("m.csv")).unwrap();
    let f = std::fs::File::create(d.join("m.csv")).unwrap();
    f.set_len(3 << 30).unwrap();
    drop(f);
    let o = within(d, &figures);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("m.csv: 3221225472 bytes is too large for a sweep CSV"),
        "{e}"
    );
    std::fs::write(d.join("m.csv"), &csv).unwrap();
    assert_eq!(within(d, &figures).status.code(), Some(0));
    // A journal: a FIFO and a device, for replay and the workbench.
    mkfifo(&d.join("j.jsonl"));
    std::os::unix::fs::symlink("/dev/zero", d.join("z.jsonl")).unwrap();
    for (file, kind) in [("j.jsonl", "a named pipe (FIFO)"), ("z.jsonl", "a device")] {
        for args in [&["replay", file][..], &["tui", "--replay", file][..]] {
            let o = within(d, args);
            assert_eq!(o.status.code(), Some(2));
            let e = stderr(&o);
            assert!(
                e.contains(&format!("{file}: {kind}, not a regular file")),
                "{e}"
            );
        }
    }
}

#[test]
fn journal_events_the_workbench_cannot_apply_are_refused_with_their_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let set = |k: u64, s: &str| {
        entry_line(&Entry {
            k,
            event: Event::Set(s.into()),
        })
    };
    for (lines, want) in [
        (
            vec![set(10, "sim.dt_s=0.002")],
            "line 2: sim.dt_s=0.002: sim.dt_s is not tunable",
        ),
        (
            vec![set(0, "fnn.p=5"), end(9)],
            "line 2: fnn.p=5: fnn.p is not tunable",
        ),
        (
            vec![set(5, "fuzzy.gu=30"), set(20, "lab.controllers=pid")],
            "line 3: lab.controllers=pid: lab.controllers is not tunable",
        ),
        (
            vec![set(30, "fuzzy.labels=5")],
            "line 2: fuzzy.labels=5: fuzzy.labels is not tunable",
        ),
        (
            vec![set(30, "fuzzy.gu=30"), set(20, "fuzzy.gu=31")],
            "line 3: k = 20 after k = 30: steps only go forward",
        ),
    ] {
        std::fs::write(d.join("j.jsonl"), journal("nominal", &lines)).unwrap();
        for args in [
            &["replay", "j.jsonl"][..],
            &["tui", "--replay", "j.jsonl"][..],
        ] {
            let o = armlab(d, args);
            assert_eq!(o.status.code(), Some(2), "{want}");
            assert!(
                stderr(&o).contains(&format!("j.jsonl: {want}")),
                "{}",
                stderr(&o)
            );
        }
    }
    // A reset starts the steps again: k going back after it is the next run's.
    let reset = entry_line(&Entry {
        k: 100,
        event: Event::Reset(true),
    });
    let ok = journal(
        "nominal",
        &[
            set(30, "fuzzy.gu=30"),
            reset,
            set(20, "fuzzy.gu=31"),
            end(60),
        ],
    );
    std::fs::write(d.join("j.jsonl"), ok).unwrap();
    assert_eq!(armlab(d, &["replay", "j.jsonl"]).status.code(), Some(0));
}

#[test]
fn a_journal_cut_short_replays_up_to_its_last_whole_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let set = entry_line(&Entry {
        k: 40,
        event: Event::Set("fuzzy.gu=30".into()),
    });
    let whole = journal("nominal", &[set.clone(), end(120)]);
    // Cut in the middle of the `end` line, as a full disk leaves it.
    let cut = &whole[..whole.len() - 8];
    std::fs::write(d.join("cut.jsonl"), cut).unwrap();
    std::fs::write(d.join("upto.jsonl"), journal("nominal", &[set])).unwrap();
    let o = armlab(d, &["replay", "cut.jsonl", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("warning: cut.jsonl: line 3 is incomplete")
            && e.contains("replayed up to line 2"),
        "{e}"
    );
    // The same as the journal of its whole lines.
    let upto = armlab(d, &["replay", "upto.jsonl", "--json"]);
    assert_eq!(o.stdout, upto.stdout);
    assert!(upto.stderr.is_empty());
    // A cut header is nothing to replay.
    std::fs::write(d.join("h.jsonl"), &whole[..100]).unwrap();
    let o = armlab(d, &["replay", "h.jsonl"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("h.jsonl: line 1: not a journal header"),
        "{}",
        stderr(&o)
    );
    // A complete line that is wrong stays an error, last line or not.
    std::fs::write(
        d.join("bad.jsonl"),
        format!("{whole}{{\"k\":3,\"oops\":1}}"),
    )
    .unwrap();
    assert_eq!(armlab(d, &["replay", "bad.jsonl"]).status.code(), Some(2));
}

#[test]
fn a_fuzzy_file_digest_is_checked_in_any_order_and_in_its_form() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = armlab(d, &["fis", "nominal", "--out", "."]);
    assert!(o.status.success(), "{}", stderr(&o));
    let fis = "nominal-fuzzy.fis";
    let digest = armlab::preset::digest(&std::fs::read(d.join(fis)).unwrap());
    let file = format!("fuzzy.file={fis}");
    let run = |digest: &str| {
        armlab(
            d,
            &[
                "run",
                "nominal",
                "--set",
                "sim.duration_s=0.05",
                "--set",
                &file,
                "--set",
                digest,
            ],
        )
    };
    // Its own digest after the file: accepted.
    let own = format!("fuzzy.file_digest={digest}");
    assert_eq!(run(&own).status.code(), Some(0), "{}", stderr(&run(&own)));
    // Another digest after the file: the file is not the one it names.
    let o = run("fuzzy.file_digest=fnv1a64:0123456789abcdef");
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("the file has changed since it was recorded"),
        "{}",
        stderr(&o)
    );
    // Not a digest at all, given by --set or in a preset.
    let o = run("fuzzy.file_digest=junk");
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("\"junk\" is not a digest (allowed: fnv1a64: and 16 lowercase hex digits"),
        "{e}"
    );
    let preset = std::fs::read_to_string("presets/nominal.toml")
        .or_else(|_| {
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/presets/nominal.toml"))
        })
        .unwrap()
        .replace(
            "[fuzzy]",
            &format!("[fuzzy]\nfile = \"{fis}\"\nfile_digest = \"fnv1a64:XYZ\""),
        );
    std::fs::write(d.join("p.toml"), preset).unwrap();
    let o = armlab(d, &["run", "p.toml"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("p.toml: fuzzy.file: nominal-fuzzy.fis: fuzzy.file_digest: \"fnv1a64:XYZ\" is not a digest"), "{e}");
}

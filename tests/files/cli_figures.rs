//! `armlab figures` through the built binary: the file set of a preset and of --paper, and bad
//! input (a missing folder, a file for a folder, a file that exists, a bad size, a bad preset)
//! refused with status 2 and a message naming the cause, with nothing written and no temporary
//! file left.

use std::path::Path;

use assert_cmd::Command;
use predicates::prelude::*;

use crate::files;

use files::names;

fn armlab() -> Command {
    let mut c = Command::cargo_bin("armlab").expect("the armlab binary is built");
    c.env("RUST_BACKTRACE", "1");
    c
}

/// The nine figures of a run with fuzzy + FNN, in `render`'s order.
const FIGURES: [&str; 9] = [
    "positions",
    "error",
    "error-log",
    "torque",
    "learning",
    "surface",
    "fnn-memberships",
    "fnn-weights",
    "fnn-output",
];

fn sorted(mut v: Vec<String>) -> Vec<String> {
    v.sort();
    v
}

/// `<stem>-<figure>.<ext>` for every figure and extension, sorted.
fn figure_files(stem: &str, figures: &[&str], exts: &[&str]) -> Vec<String> {
    let mut v = vec![];
    for f in figures {
        for e in exts {
            v.push(format!("{stem}-{f}.{e}"));
        }
    }
    sorted(v)
}

fn no_leftovers(dir: &Path) {
    let left: Vec<String> = names(dir)
        .into_iter()
        .filter(|n| n.starts_with(".armlab-"))
        .collect();
    assert!(left.is_empty(), "temporary files left in {dir:?}: {left:?}");
}

/// A 4 s run of case1-m2-3 (debug builds are slow; the figures are the same kind).
const SHORT: [&str; 2] = ["--set", "sim.duration_s=4"];

#[test]
fn a_preset_gives_eighteen_files_and_refuses_to_clobber_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = armlab()
        .args([
            "figures",
            "case1-m2-3",
            "--format",
            "both",
            "--size",
            "800x600",
        ])
        .args(SHORT)
        .arg("--out")
        .arg(dir.path())
        .assert()
        .code(0)
        .get_output()
        .stdout
        .clone();
    let want = figure_files("case1-m2-3", &FIGURES, &["svg", "png"]);
    assert_eq!(names(dir.path()), want);
    assert_eq!(want.len(), 18);
    assert_eq!(
        String::from_utf8(out).unwrap().matches("wrote ").count(),
        18
    );
    for n in &want {
        let bytes = std::fs::read(dir.path().join(n)).unwrap();
        if n.ends_with(".png") {
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{n}");
        } else {
            assert!(bytes.starts_with(b"<svg"), "{n}");
        }
    }
    // Again: every file exists, nothing is replaced.
    let before = std::fs::read(dir.path().join("case1-m2-3-error.svg")).unwrap();
    armlab()
        .args([
            "figures",
            "case1-m2-3",
            "--format",
            "both",
            "--set",
            "sim.duration_s=2",
        ])
        .arg("--out")
        .arg(dir.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "already exists (use --force to replace it)",
        ));
    assert_eq!(
        std::fs::read(dir.path().join("case1-m2-3-error.svg")).unwrap(),
        before
    );
    // With --force, replaced (a shorter run draws a different figure).
    armlab()
        .args(["figures", "case1-m2-3", "--format", "svg", "--force"])
        .args(["--set", "sim.duration_s=2"])
        .arg("--out")
        .arg(dir.path())
        .assert()
        .code(0);
    assert_ne!(
        std::fs::read(dir.path().join("case1-m2-3-error.svg")).unwrap(),
        before
    );
    assert_eq!(names(dir.path()), want);
    no_leftovers(dir.path());
}

#[test]
fn a_set_without_fuzzy_fnn_has_no_fnn_figures() {
    let dir = tempfile::tempdir().unwrap();
    armlab()
        .args(["figures", "case2-b100", "--format", "png"])
        .args(SHORT)
        .args(["--set", "lab.controllers=computed_torque,pid"])
        .arg("--out")
        .arg(dir.path())
        .assert()
        .code(0);
    assert_eq!(
        names(dir.path()),
        figure_files("case2-b100", &FIGURES[..5], &["png"])
    );
}

#[test]
fn the_paper_gives_three_figure_sets_and_the_verdict_tables() {
    let dir = tempfile::tempdir().unwrap();
    armlab()
        .args(["figures", "--paper", "--format", "svg", "--size", "640x480"])
        .arg("--out")
        .arg(dir.path())
        .assert()
        .code(0);
    let mut want = vec!["tables.md".to_string()];
    for stem in ["case1-m2-3", "case1-m2-7", "case2-b100"] {
        want.extend(figure_files(stem, &FIGURES, &["svg"]));
    }
    // The paper's figure set: per case, controller and joint, the case's presets overlaid.
    for case in ["case1", "case2"] {
        for kind in armlab::sim::ControllerKind::ALL {
            for j in 1..=2 {
                want.push(format!("paper-{case}-{}-joint{j}.svg", kind.key()));
            }
        }
    }
    assert_eq!(names(dir.path()), sorted(want));
    let fig = std::fs::read_to_string(dir.path().join("paper-case2-fuzzy_fnn-joint2.svg")).unwrap();
    for label in [
        "Fuzzy + FNN, joint 2, Fig. 12",
        "b = 50",
        "b = 100 (Table 4)",
        "b = 150",
    ] {
        assert!(fig.contains(label), "{label}");
    }
    let md = std::fs::read_to_string(dir.path().join("tables.md")).unwrap();
    for t in ["## Table 2", "## Table 3", "## Table 4"] {
        assert!(md.contains(t), "{t}");
    }
    // A verdict row under each of the paper's two controllers in each table.
    assert_eq!(md.matches("\n| verdict |").count(), 6);
    assert!(md.contains("below the torque-limit bound"));
    // The four controllers are drawn.
    let svg = std::fs::read_to_string(dir.path().join("case1-m2-3-error.svg")).unwrap();
    for label in ["fuzzy + FNN", "computed torque", "fuzzy", "PID"] {
        assert!(svg.contains(label), "{label}");
    }
    no_leftovers(dir.path());
}

#[test]
fn bad_targets_are_refused_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing");
    armlab()
        .args(["figures", "case1-m2-3", "--out"])
        .arg(&missing)
        .assert()
        .code(2)
        .stdout("")
        .stderr(predicate::str::contains("no such folder"));
    assert!(!missing.exists());

    let file = dir.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    armlab()
        .args(["figures", "case1-m2-3", "--out"])
        .arg(&file)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("not a folder"));

    // One target exists: refused before running, nothing else written.
    let taken = dir.path().join("case1-m2-3-torque.svg");
    std::fs::write(&taken, "mine").unwrap();
    armlab()
        .args(["figures", "case1-m2-3", "--out"])
        .arg(dir.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "case1-m2-3-torque.svg: already exists",
        ));
    assert_eq!(std::fs::read_to_string(&taken).unwrap(), "mine");
    // tables.md is a target of --paper too.
    let other = tempfile::tempdir().unwrap();
    std::fs::write(other.path().join("tables.md"), "mine").unwrap();
    armlab()
        .args(["figures", "--paper", "--out"])
        .arg(other.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains("tables.md: already exists"));
    assert_eq!(names(other.path()), ["tables.md"]);
    // A target name taken by a folder is never replaced, even with --force.
    std::fs::create_dir(dir.path().join("case1-m2-3-error.svg")).unwrap();
    armlab()
        .args(["figures", "case1-m2-3", "--force", "--out"])
        .arg(dir.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains("is a folder"));
    assert_eq!(
        names(dir.path()),
        ["a-file", "case1-m2-3-error.svg", "case1-m2-3-torque.svg"]
    );
    no_leftovers(dir.path());
}

#[test]
fn bad_flags_and_presets_are_refused_with_status_2() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&[&str], &str); 7] = [
        (&["--size", "100x100"], "width 100 is out of range"),
        (&["--size", "big"], "no 'x' between width and height"),
        (&["--size", "1200x9000"], "height 9000 is out of range"),
        (&["--format", "gif"], "invalid value 'gif'"),
        (
            &["--set", "plant.m2=abc"],
            "--set plant.m2=abc: expected a number",
        ),
        (&["--set", "plant.mass=1"], "unknown key plant.mass"),
        (&["--paper"], "cannot be used with"),
    ];
    for (args, msg) in cases {
        armlab()
            .args(["figures", "case1-m2-3"])
            .args(args)
            .arg("--out")
            .arg(dir.path())
            .assert()
            .code(2)
            .stderr(predicate::str::contains(msg));
    }
    armlab()
        .args(["figures", "no-such-preset", "--out"])
        .arg(dir.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains("no such file"));
    armlab()
        .args(["figures", "--out"])
        .arg(dir.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains("required"));
    assert!(names(dir.path()).is_empty());
}

#[test]
fn a_diverged_run_is_drawn_with_status_3() {
    let dir = tempfile::tempdir().unwrap();
    armlab()
        .args([
            "figures",
            "diverge-demo",
            "--set",
            "sim.duration_s=1",
            "--out",
        ])
        .arg(dir.path())
        .assert()
        .code(3)
        .stderr(predicate::str::contains("fuzzy + FNN diverged at t ="));
    assert_eq!(names(dir.path()).len(), 9);
}

#[test]
fn a_sweep_csv_is_drawn_and_bad_ones_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("s.csv");
    armlab()
        .args([
            "sweep",
            "case1-m2-3",
            "--set",
            "sim.duration_s=1",
            "--quiet",
        ])
        .args(["--vary", "plant.m2=2:4:2", "--out"])
        .arg(&csv)
        .assert()
        .code(0);
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    armlab()
        .args(["figures", "--format", "png", "--sweep"])
        .arg(&csv)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(0);
    assert_eq!(
        names(&out),
        [
            "s-map-computed_torque.png",
            "s-map-fuzzy_fnn.png",
            "s-map-ratio.png"
        ]
    );
    // Again without --force: refused, nothing replaced.
    armlab()
        .args(["figures", "--format", "png", "--sweep"])
        .arg(&csv)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("already exists"));
    // A CSV without its sidecar, a missing one, and --sweep with a preset.
    let lone = dir.path().join("lone.csv");
    std::fs::copy(&csv, &lone).unwrap();
    let empty = tempfile::tempdir().unwrap();
    armlab()
        .args(["figures", "--sweep"])
        .arg(&lone)
        .arg("--out")
        .arg(empty.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains("lone.meta.json"));
    armlab()
        .args(["figures", "--sweep"])
        .arg(dir.path().join("nope.csv"))
        .arg("--out")
        .arg(empty.path())
        .assert()
        .code(2);
    armlab()
        .args(["figures", "case1-m2-3", "--sweep"])
        .arg(&csv)
        .arg("--out")
        .arg(empty.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains("cannot be used with"));
    assert!(names(empty.path()).is_empty());
    no_leftovers(&out);
}

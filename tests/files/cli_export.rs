//! `armlab run --export` through the built binary: no clobbering without --force, clear errors
//! with status 2 for missing, non-folder and unwritable targets, and never a partial file left.

use std::path::Path;

use assert_cmd::Command;
use predicates::prelude::*;

use crate::files;

use files::{NOMINAL_FILES, names};

fn armlab() -> Command {
    let mut c = Command::cargo_bin("armlab").expect("the armlab binary is built");
    c.env("RUST_BACKTRACE", "1");
    c
}

fn no_leftovers(dir: &Path) {
    let left: Vec<String> = names(dir)
        .into_iter()
        .filter(|n| n.starts_with(".armlab-"))
        .collect();
    assert!(left.is_empty(), "temporary files left in {dir:?}: {left:?}");
}

const FILES: [&str; 3] = NOMINAL_FILES;

#[test]
fn export_writes_three_files_and_nothing_else() {
    let dir = tempfile::tempdir().unwrap();
    armlab()
        .args(["run", "nominal", "--export"])
        .arg(dir.path())
        .assert()
        .code(0)
        .stdout(predicate::str::contains("wrote "));
    assert_eq!(names(dir.path()), FILES);
    let csv = std::fs::read_to_string(dir.path().join(FILES[1])).unwrap();
    let mut lines = csv.lines();
    assert!(lines.next().unwrap().starts_with("t_s,q1_rad,q2_rad"));
    assert_eq!(lines.count(), 30_000, "one row per step");
}

#[cfg(unix)]
#[test]
fn exported_files_get_an_ordinary_files_mode() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    armlab()
        .args(["run", "nominal", "--export"])
        .arg(dir.path())
        .assert()
        .code(0);
    // What the umask gives any new file here (the temporary files' default is owner-only).
    let probe = dir.path().join("probe");
    std::fs::write(&probe, "x").unwrap();
    let want = std::fs::metadata(&probe).unwrap().permissions().mode() & 0o777;
    for f in FILES {
        let mode = std::fs::metadata(dir.path().join(f))
            .unwrap()
            .permissions()
            .mode()
            & 0o777;
        assert_eq!(
            mode, want,
            "{f}: mode {mode:o}, an ordinary file gets {want:o}"
        );
    }
}

#[test]
fn existing_files_are_never_replaced_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let keep = dir.path().join(FILES[1]);
    std::fs::write(&keep, "precious\n").unwrap();
    armlab()
        .args(["run", "nominal", "--export"])
        .arg(dir.path())
        .assert()
        .code(2)
        .stdout("")
        .stderr(predicate::str::contains(format!(
            "{}: already exists (use --force to replace it)",
            keep.display()
        )));
    assert_eq!(std::fs::read_to_string(&keep).unwrap(), "precious\n");
    // Nothing else was written either: all or nothing.
    assert_eq!(names(dir.path()), [FILES[1]]);
}

#[test]
fn force_replaces_and_leaves_no_backup() {
    let dir = tempfile::tempdir().unwrap();
    for f in FILES {
        std::fs::write(dir.path().join(f), "old\n").unwrap();
    }
    armlab()
        .args(["run", "nominal", "--force", "--export"])
        .arg(dir.path())
        .assert()
        .code(0);
    assert_eq!(names(dir.path()), FILES);
    for f in FILES {
        assert_ne!(
            std::fs::read_to_string(dir.path().join(f)).unwrap(),
            "old\n"
        );
    }
}

#[test]
fn missing_folder_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("not-there");
    armlab()
        .args(["run", "nominal", "--export"])
        .arg(&target)
        .assert()
        .code(2)
        .stdout("")
        .stderr(format!(
            "error: export folder {}: no such folder\n",
            target.display()
        ));
    assert!(!target.exists());
    assert!(names(dir.path()).is_empty());
}

#[test]
fn a_file_as_folder_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("a-file");
    std::fs::write(&target, "x").unwrap();
    armlab()
        .args(["run", "nominal", "--export"])
        .arg(&target)
        .assert()
        .code(2)
        .stderr(format!(
            "error: export folder {}: not a folder\n",
            target.display()
        ));
}

/// A folder no file can be created in. Root ignores permission bits, so when a read-only
/// folder still takes a file, Linux's /sys (never writable by anyone) stands in.
fn unwritable_folder() -> (Option<tempfile::TempDir>, std::path::PathBuf) {
    use std::os::unix::fs::PermissionsExt as _;
    let dir = tempfile::tempdir().unwrap();
    let ro = dir.path().join("read-only");
    std::fs::create_dir(&ro).unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    if std::fs::write(ro.join("probe"), "x").is_err() {
        return (Some(dir), ro);
    }
    std::fs::remove_file(ro.join("probe")).unwrap();
    (None, std::path::PathBuf::from("/sys"))
}

#[test]
fn unwritable_folder_is_a_clear_error_and_leaves_nothing() {
    let (_keep, target) = unwritable_folder();
    let before = names(&target);
    armlab()
        .args(["run", "nominal", "--export"])
        .arg(&target)
        .assert()
        .code(2)
        .stdout("")
        .stderr(predicate::str::starts_with(format!(
            "error: export folder {}: cannot create a file there: permission denied",
            target.display()
        )))
        .stderr(predicate::str::contains("part").not());
    assert_eq!(names(&target), before);
}

#[test]
fn a_folder_in_the_way_fails_even_with_force_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let blocker = dir.path().join(FILES[2]);
    std::fs::create_dir(&blocker).unwrap();
    armlab()
        .args(["run", "nominal", "--force", "--export"])
        .arg(dir.path())
        .assert()
        .code(2)
        .stderr(format!(
            "error: {}: is a folder; not replacing it\n",
            blocker.display()
        ));
    assert_eq!(names(dir.path()), [FILES[2]]);
    no_leftovers(dir.path());
}

#[test]
fn a_diverged_run_still_exports_up_to_the_last_finite_sample() {
    let dir = tempfile::tempdir().unwrap();
    armlab()
        .args(["run", "diverge-demo", "--export"])
        .arg(dir.path())
        .assert()
        .code(3);
    let ff = std::fs::read_to_string(dir.path().join("diverge-demo-fuzzy_fnn.csv")).unwrap();
    // Header plus the one step taken before the divergence was detected.
    assert_eq!(ff.lines().count(), 2, "{ff}");
    assert!(!ff.contains("NaN") && !ff.contains("inf"), "{ff}");
    let ct = std::fs::read_to_string(dir.path().join("diverge-demo-computed_torque.csv")).unwrap();
    assert_eq!(ct.lines().count(), 30_001);
    let meta: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("diverge-demo.meta.json")).unwrap())
            .unwrap();
    assert_eq!(
        meta["controllers"]["fuzzy_fnn"]["status"]["state"],
        "diverged"
    );
    no_leftovers(dir.path());
}

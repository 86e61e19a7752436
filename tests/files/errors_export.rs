//! The export sink when a *later* file fails, after earlier ones were already put in place:
//! everything this export placed is taken back, files that --force moved aside are restored,
//! and no temporary `.armlab-*` file stays behind.

use std::path::Path;

use armlab::files::export::{CsvSink, ExportError, ExportPlan};
use armlab::preset;
use armlab::report::Report;
use armlab::sim::Lab;

use crate::files;

use files::{NOMINAL_FILES, names};

/// A short run of the nominal preset, streamed into a sink on `dir`; returns the sink ready to
/// finish and the report.
fn filled_sink(dir: &Path, force: bool) -> (CsvSink, Report) {
    let mut scn = preset::parse(preset::builtin("nominal").unwrap()).unwrap();
    scn.sim.duration_s = 0.05;
    let mut lab = Lab::new(scn);
    let kinds: Vec<_> = lab.kinds().collect();
    let plan = ExportPlan::new(dir, "nominal", &kinds);
    let mut sink = CsvSink::create(plan, force, &lab.signal_defs()).unwrap();
    let mut err = None;
    lab.run_to_end(|s| {
        if err.is_none() {
            err = sink.push(s).err();
        }
    });
    assert!(err.is_none());
    let rep = Report::new("nominal", &lab);
    (sink, rep)
}

#[test]
fn temporary_files_live_in_the_target_folder_until_finish() {
    let dir = tempfile::tempdir().unwrap();
    let (sink, rep) = filled_sink(dir.path(), false);
    let parts: Vec<String> = names(dir.path());
    assert_eq!(parts.len(), 2, "{parts:?}");
    assert!(
        parts
            .iter()
            .all(|n| n.starts_with(".armlab-") && n.ends_with(".part"))
    );
    let paths = sink.finish(&rep).unwrap();
    assert!(paths.iter().all(|p| p.is_file()));
    assert_eq!(names(dir.path()), NOMINAL_FILES);
}

#[test]
fn dropping_an_unfinished_sink_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let (sink, _rep) = filled_sink(dir.path(), false);
    drop(sink);
    assert!(names(dir.path()).is_empty());
}

#[test]
fn a_file_appearing_before_the_last_rename_undoes_the_first_two() {
    let dir = tempfile::tempdir().unwrap();
    let (sink, rep) = filled_sink(dir.path(), false);
    // Someone else writes the sidecar's name while the run was going.
    let meta = dir.path().join("nominal.meta.json");
    std::fs::write(&meta, "theirs\n").unwrap();
    match sink.finish(&rep) {
        Err(ExportError::Exists(p)) => assert_eq!(p, meta),
        other => panic!("expected Exists, got {other:?}"),
    }
    // Their file is untouched, ours are all gone, no temporary file left.
    assert_eq!(std::fs::read_to_string(&meta).unwrap(), "theirs\n");
    assert_eq!(names(dir.path()), ["nominal.meta.json"]);
}

#[test]
fn with_force_a_late_failure_restores_the_replaced_files() {
    let dir = tempfile::tempdir().unwrap();
    let ct = dir.path().join("nominal-computed_torque.csv");
    let ff = dir.path().join("nominal-fuzzy_fnn.csv");
    std::fs::write(&ct, "old ct\n").unwrap();
    std::fs::write(&ff, "old ff\n").unwrap();
    let (sink, rep) = filled_sink(dir.path(), true);
    // The sidecar's name becomes a folder, which even --force does not replace.
    let meta = dir.path().join("nominal.meta.json");
    std::fs::create_dir(&meta).unwrap();
    let err = sink.finish(&rep).unwrap_err();
    assert!(
        matches!(&err, ExportError::TargetIsDir(p) if *p == meta),
        "{err}"
    );
    assert_eq!(
        err.to_string(),
        format!("{}: is a folder; not replacing it", meta.display())
    );
    // The files --force had replaced are back as they were; nothing else is there.
    assert_eq!(std::fs::read_to_string(&ct).unwrap(), "old ct\n");
    assert_eq!(std::fs::read_to_string(&ff).unwrap(), "old ff\n");
    assert_eq!(names(dir.path()), NOMINAL_FILES);
}

#[test]
fn the_folder_vanishing_mid_run_is_an_error_not_a_panic() {
    let outer = tempfile::tempdir().unwrap();
    let dir = outer.path().join("gone");
    std::fs::create_dir(&dir).unwrap();
    let (sink, rep) = filled_sink(&dir, false);
    std::fs::remove_dir_all(&dir).unwrap();
    let err = sink.finish(&rep).unwrap_err();
    assert!(
        err.to_string().contains(&dir.display().to_string()),
        "{err}"
    );
    assert!(names(outer.path()).is_empty());
}

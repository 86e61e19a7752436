//! Record → replay, end to end: a workbench session driven through `update()` with journaling
//! on (changes, the compensator switch, a reset, an `e` export, quit), its journal written as
//! `tui --record` writes it, then `armlab replay` (and `armlab run` on the export's sidecar)
//! through the built binary: the same measures bit for bit, and CSV files equal to the `e`
//! export's.

use std::path::PathBuf;

use armlab::app::{Action, App, Config, Effect, update};
use armlab::files::journal::{self, Header};
use armlab::report::Report;
use assert_cmd::Command;

const CASE: &str = include_str!("../tui_fixture/case1-m2-3.toml");

/// Applies an action, carrying out effects as the event loop does; journal lines are kept.
fn drive(app: &mut App, a: Action, journal: &mut Vec<String>, exported: &mut Vec<PathBuf>) {
    let mut queue = vec![a];
    while let Some(a) = queue.pop() {
        for e in update(app, a) {
            match e {
                Effect::Record(line) => journal.push(line),
                Effect::Export(job) => {
                    let r = armlab::tui::effects::export(&job);
                    if let Ok(p) = &r {
                        exported.extend(p.iter().cloned());
                    }
                    queue.push(Action::ExportDone(r));
                }
                other => queue.extend(armlab::tui::perform(other)),
            }
        }
    }
}

fn armlab() -> Command {
    Command::cargo_bin("armlab").unwrap()
}

#[test]
fn a_recorded_session_replays_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let export_dir = dir.path().join("exports");
    let mut scn = armlab::preset::parse(CASE).unwrap();
    scn.sim.duration_s = 12.0;
    let config = Config {
        export_dir: export_dir.clone(),
        preset_dir: None,
        version: "test",
        recording: true,
    };
    // As `tui case1-m2-3 --set sim.duration_s=12 --record` opens it: against the built-in.
    let origin = armlab::preset::case::builtin_named("case1-m2-3").cloned();
    let mut app = App::with_origin(scn, origin, "case1-m2-3", "case1-m2-3", config);
    let header = Header {
        armlab_journal: journal::VERSION,
        armlab_version: "test".into(),
        source: app.source().to_string(),
        stem: app.stem().to_string(),
        preset: app.lab().scenario().clone(),
    };
    let (mut lines, mut exported) = (vec![journal::header_line(&header)], Vec::new());
    let mut go = |app: &mut App, a: Action| drive(app, a, &mut lines, &mut exported);
    go(&mut app, Action::Step { ms: 1500 });
    go(&mut app, Action::FocusTuning);
    go(&mut app, Action::Right); // fuzzy.ge × 1.1
    go(&mut app, Action::Step { ms: 1000 });
    go(&mut app, Action::ToggleCompensator);
    go(&mut app, Action::Step { ms: 700 });
    go(&mut app, Action::Reset);
    go(&mut app, Action::Step { ms: 2000 });
    go(&mut app, Action::Down);
    go(
        &mut app,
        Action::Nudge {
            up: true,
            big: true,
        },
    ); // fuzzy.gde × 2
    go(&mut app, Action::ToggleCompensator);
    go(&mut app, Action::Step { ms: 3333 });
    go(&mut app, Action::Export);
    go(&mut app, Action::Quit);
    go(&mut app, Action::DiscardAndLeave);
    assert!(app.quit);
    assert!(
        lines
            .iter()
            .any(|l| l.contains(r#""set":"fnn.enabled=false""#))
    );
    assert!(lines.iter().any(|l| l.contains(r#""reset":true"#)));
    assert!(lines.last().unwrap().contains(r#""end":true"#));
    let live = serde_json::to_value(Report::new(app.source(), app.lab())).unwrap();
    let file = dir.path().join("session.jsonl");
    std::fs::write(&file, lines.join("\n") + "\n").unwrap();

    // armlab replay: the same measures, bit for bit (JSON numbers print exactly).
    let out_dir = dir.path().join("replayed");
    std::fs::create_dir(&out_dir).unwrap();
    let out = armlab()
        .args(["replay", file.to_str().unwrap(), "--json", "--export"])
        .arg(&out_dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let replayed: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(replayed["controllers"], live["controllers"]);
    assert_eq!(replayed["params"], live["params"]);

    // Its CSV files equal the `e` export's, byte for byte.
    let csvs: Vec<&PathBuf> = exported
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "csv"))
        .collect();
    assert_eq!(csvs.len(), 2);
    for p in &csvs {
        let name = p
            .file_name()
            .unwrap()
            .to_str()
            .unwrap()
            .replace("-tuned", "");
        let again = std::fs::read(out_dir.join(&name)).unwrap();
        assert_eq!(std::fs::read(p).unwrap(), again, "{name}");
    }
    // The sidecars agree on where the run started and what changed when.
    let meta = |p: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let sidecar = exported
        .iter()
        .find(|p| p.to_string_lossy().ends_with(".meta.json"))
        .unwrap();
    let (a, b) = (meta(sidecar), meta(&out_dir.join("case1-m2-3.meta.json")));
    assert_eq!(a["changes"], b["changes"]);
    assert_eq!(a["initial_params"], b["initial_params"]);
    assert_eq!(
        a["changes"].as_array().unwrap().len(),
        2,
        "the changes since the reset"
    );

    // armlab run on the export's sidecar replays it too: the measures of the e export.
    let out = armlab()
        .args(["run", sidecar.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let from_sidecar: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(from_sidecar["controllers"], a["controllers"]);
}

#[test]
fn bad_journals_are_refused_by_line() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bad.jsonl");
    std::fs::write(&file, "{\"armlab_journal\":1}\n").unwrap();
    let out = armlab()
        .args(["replay", file.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.starts_with(&format!(
            "error: {}: line 1: not a journal header",
            file.display()
        )),
        "{err}"
    );
    let out = armlab()
        .args(["replay", "/no/such.jsonl"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    // --record never replaces a file.
    let taken = dir.path().join("taken.jsonl");
    std::fs::write(&taken, "x").unwrap();
    let out = armlab()
        .args(["tui", "nominal", "--record", taken.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("already exists"));
    assert_eq!(std::fs::read_to_string(&taken).unwrap(), "x");
}

/// `replay --export` streams like `run --export`: a run of more steps than the workbench keeps
/// (400 000) is written whole, and its CSV equals `run --export`'s byte for byte.
#[test]
fn replay_export_of_a_long_run_writes_every_step() {
    let dir = tempfile::tempdir().unwrap();
    let text = armlab::preset::builtin("case1-m2-3")
        .unwrap()
        .replacen("dt_s = 0.001\n", "dt_s = 0.0001\n", 1)
        .replacen("duration_s = 30.0\n", "duration_s = 40.01\n", 1)
        .replacen("[sim]\n", "[lab]\ncontrollers = [\"pid\"]\n\n[sim]\n", 1);
    let preset = dir.path().join("long.toml");
    std::fs::write(&preset, text).unwrap();
    let (ran, replayed) = (dir.path().join("ran"), dir.path().join("replayed"));
    std::fs::create_dir(&ran).unwrap();
    std::fs::create_dir(&replayed).unwrap();
    armlab()
        .arg("run")
        .arg(&preset)
        .arg("--export")
        .arg(&ran)
        .assert()
        .success();
    armlab()
        .arg("replay")
        .arg(ran.join("long.meta.json"))
        .arg("--export")
        .arg(&replayed)
        .assert()
        .success();
    let a = std::fs::read(ran.join("long-pid.csv")).unwrap();
    let b = std::fs::read(replayed.join("long-pid.csv")).unwrap();
    let rows = a.iter().filter(|&&c| c == b'\n').count() - 1;
    assert_eq!(rows, 400_100, "run --export rows");
    assert!(a == b, "replay --export differs from run --export");
    let meta: serde_json::Value =
        serde_json::from_slice(&std::fs::read(replayed.join("long.meta.json")).unwrap()).unwrap();
    assert_eq!(meta["steps"], 400_100);
}

//! The workbench's labels (issue 20 items 1 and 11) in rendered frames and in its effects: live
//! tuning and a sweep cell name the keys that differ from the preset and keep only the paper's
//! rows that still hold; the journal records the export files actually written; the leave
//! dialog names the file `s` writes.

use crate::screen::run_to;
use armlab::app::{Action, App, Config, Effect, Overlay, update};
use armlab::ui::theme::{ColorMode, Theme};
use armlab::ui::{self, Cache};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::symbols::Marker;

fn config(dir: &std::path::Path, recording: bool) -> Config {
    Config {
        export_dir: dir.join("exports"),
        preset_dir: Some(dir.join("presets")),
        version: "test",
        recording,
    }
}

fn builtin_app(dir: &std::path::Path, recording: bool) -> App {
    let l = armlab::preset::default_preset();
    App::open(l, config(dir, recording))
}

fn screen(app: &App, w: u16, h: u16) -> String {
    let area = Rect::new(0, 0, w, h);
    let mut buf = Buffer::empty(area);
    let theme = Theme::new(ColorMode::Mono, Marker::Braille);
    ui::render(app, &theme, &mut Cache::default(), area, &mut buf);
    armlab::ui::ansi::plain(&buf)
}

#[test]
fn a_live_gain_names_itself_and_hides_only_its_controllers_paper() {
    let d = tempfile::tempdir().unwrap();
    let mut a = builtin_app(d.path(), false);
    run_to(&mut a, 30.0);
    let before = screen(&a, 120, 40);
    assert!(
        before.contains("(1.000)") && before.contains("(80.00)"),
        "{before}"
    );
    armlab::tui::update_and_perform(&mut a, Action::FocusTuning);
    armlab::tui::update_and_perform(&mut a, Action::Right);
    let t = screen(&a, 120, 40);
    let header = t.lines().next().unwrap();
    assert!(
        header.contains("✎ fuzzy.ge") && header.contains("(preset 45)"),
        "{header}"
    );
    assert!(
        t.contains("paper: Table 2 in ( ), none for FF (keys changed)"),
        "{t}"
    );
    assert!(
        t.contains("(80.00)"),
        "computed torque's row still holds:\n{t}"
    );
    assert!(!t.contains("(1.000)"), "fuzzy + FNN's is hidden:\n{t}");
    // The export's report says the same.
    let job = update(&mut a, Action::Export)
        .into_iter()
        .find_map(|e| match e {
            Effect::Export(j) => Some(j),
            _ => None,
        })
        .unwrap();
    assert!(
        job.report
            .controllers
            .get(armlab::sim::ControllerKind::FuzzyFnn)
            .unwrap()
            .paper
            .is_none()
    );
    assert_eq!(job.report.changed[0].key, "fuzzy.ge");
}

#[test]
fn a_sweep_cell_opened_names_its_values_against_the_preset() {
    let d = tempfile::tempdir().unwrap();
    let mut a = builtin_app(d.path(), false);
    let loaded = armlab::tui::perform(Effect::LoadPoint {
        preset: "case1-m2-3".into(),
        set: vec!["plant.m2=9".into(), "disturbance.b=150".into()],
    })
    .unwrap();
    armlab::tui::update_and_perform(&mut a, loaded);
    run_to(&mut a, 30.0);
    let wide = screen(&a, 200, 50);
    let full = "✎ plant.m2 9 (preset 3), disturbance.b 150 (preset 0)";
    assert!(wide.lines().next().unwrap().contains(full), "{wide}");
    // At 120 columns the step count makes room for the whole mark; at 100 the mark drops the
    // preset's values before it drops the keys.
    let t = screen(&a, 120, 40);
    let header = t.lines().next().unwrap();
    assert!(
        header.ends_with(full) && !header.contains("step"),
        "{header}"
    );
    let narrow = screen(&a, 100, 30);
    let header = narrow.lines().next().unwrap();
    assert!(
        header.ends_with("✎ plant.m2 9, disturbance.b 150"),
        "{header}"
    );
    assert!(!t.contains("(2827)") && !t.contains("(80.00)"), "{t}");
    assert!(a.lab().scenario().paper.is_none());
}

#[test]
fn the_journal_records_the_export_files_actually_written() {
    let d = tempfile::tempdir().unwrap();
    let mut a = builtin_app(d.path(), true);
    run_to(&mut a, 0.5);
    armlab::tui::update_and_perform(&mut a, Action::FocusTuning);
    armlab::tui::update_and_perform(&mut a, Action::Right);
    for stem in [
        "case1-m2-3-tuned",
        "case1-m2-3-tuned-2",
        "case1-m2-3-tuned-3",
    ] {
        let effects = update(&mut a, Action::Export);
        assert!(
            !effects.iter().any(|e| matches!(e, Effect::Record(_))),
            "nothing is recorded before the files are written"
        );
        let job = effects
            .into_iter()
            .find(|e| matches!(e, Effect::Export(_)))
            .unwrap();
        let done = armlab::tui::perform(job).unwrap();
        let lines: Vec<String> = update(&mut a, done)
            .into_iter()
            .filter_map(|e| match e {
                Effect::Record(l) => Some(l),
                _ => None,
            })
            .collect();
        assert_eq!(lines.len(), 1, "{lines:?}");
        assert!(
            lines[0].contains(&format!("\"export\":\"{stem}\"")),
            "{}",
            lines[0]
        );
        assert!(d.path().join(format!("exports/{stem}.meta.json")).is_file());
    }
}

#[test]
fn the_leave_dialog_names_the_file_it_would_write() {
    let d = tempfile::tempdir().unwrap();
    let mut a = builtin_app(d.path(), false);
    armlab::tui::update_and_perform(&mut a, Action::FocusTuning);
    armlab::tui::update_and_perform(&mut a, Action::Right);
    armlab::tui::update_and_perform(&mut a, Action::Quit);
    assert!(matches!(a.view.overlay, Overlay::Leave { .. }));
    let t = screen(&a, 120, 40);
    let want = d.path().join("presets/case1-m2-3-tuned.toml");
    assert!(
        t.contains(&format!("s writes {}", want.display())) || t.contains("case1-m2-3-tuned.toml"),
        "{t}"
    );
    assert!(!t.contains("<stem>"), "{t}");
}

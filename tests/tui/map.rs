//! The robustness map inside the workbench (`armlab tui --sweep FILE.csv`): a sweep made by the
//! built binary, its map drawn as an overlay, moved through, and `Enter` on a cell opening that
//! point (the preset plus its `--set` overrides) in the workbench.

use armlab::app::{Action, App, Config, Effect, Overlay, update};
use armlab::sweep::table::SweepTable;
use armlab::ui::theme::{ColorMode, Theme};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::symbols::Marker;

fn sweep(dir: &std::path::Path) -> std::path::PathBuf {
    let out = dir.join("grid.csv");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_armlab"))
        .args([
            "sweep",
            "case1-m2-3",
            "--vary",
            "plant.m2=2:4:3",
            "--vary",
            "disturbance.b=0,100",
            "--set",
            "sim.duration_s=2",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    out
}

fn text(app: &App, w: u16, h: u16) -> String {
    let area = Rect::new(0, 0, w, h);
    let mut buf = Buffer::empty(area);
    let theme = Theme::new(ColorMode::Mono, Marker::Braille);
    armlab::ui::render(
        app,
        &theme,
        &mut armlab::ui::Cache::default(),
        area,
        &mut buf,
    );
    armlab::ui::ansi::plain(&buf)
}

#[test]
fn the_map_opens_a_point_in_the_workbench() {
    let dir = tempfile::tempdir().unwrap();
    let table = SweepTable::load(&sweep(dir.path())).unwrap();
    let base: armlab::sim::Scenario = serde_json::from_value(table.meta.base.clone()).unwrap();
    let config = Config {
        export_dir: dir.path().join("exports"),
        preset_dir: None,
        version: "test",
        recording: false,
    };
    let mut app = App::new(base, "case1-m2-3", "case1-m2-3", config);
    app.set_sweep(table);
    assert_eq!(app.view.overlay, Overlay::Map);
    let m =
        ratatui::crossterm::event::KeyEvent::from(ratatui::crossterm::event::KeyCode::Char('m'));
    assert_eq!(
        armlab::app::keymap::action_for(app.mode(), &m),
        Some(Action::MapMeasure),
        "letters go to the map"
    );
    let t = text(&app, 120, 40);
    assert!(t.contains("Robustness map"), "{t}");
    assert!(t.contains("plant.m2") && t.contains("disturbance.b"), "{t}");
    insta::assert_snapshot!("map_overlay_120x40", t);
    // Keys act on the map: the measure changes, the run behind does not reset.
    update(&mut app, Action::MapMeasure);
    update(&mut app, Action::Right);
    update(&mut app, Action::Right);
    update(&mut app, Action::Up);
    assert_eq!(app.view.overlay, Overlay::Map);
    let effects = update(&mut app, Action::Confirm);
    let [Effect::LoadPoint { preset, set }] = effects.as_slice() else {
        panic!("expected the point, got {effects:?}");
    };
    assert_eq!(preset, "case1-m2-3");
    let has = |k: &str, v: f64| {
        set.iter().any(|s| {
            s.split_once('=')
                .is_some_and(|(a, b)| a == k && b.parse::<f64>().ok() == Some(v))
        })
    };
    assert!(
        has("plant.m2", 4.0) && has("disturbance.b", 100.0),
        "{set:?}"
    );
    for e in effects {
        if let Some(a) = armlab::tui::perform(e) {
            update(&mut app, a);
        }
    }
    assert_eq!(app.lab().scenario().plant.m2, 4.0);
    assert_eq!(app.lab().scenario().disturbance.b, 100.0);
    assert_eq!(app.lab().scenario().sim.duration_s, 2.0);
    // The map stays at hand.
    update(&mut app, Action::OpenMap);
    assert_eq!(app.view.overlay, Overlay::Map);
    update(&mut app, Action::Back);
    assert_eq!(app.view.overlay, Overlay::None);
}

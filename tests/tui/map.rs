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
    sweep_of(
        dir,
        "grid.csv",
        &["plant.m2=2:4:3", "disturbance.b=0,100"],
        2,
    )
}

/// A grid sweep of case1-m2-3 over `vary`, each run `seconds` long, made by the built binary.
fn sweep_of(dir: &std::path::Path, name: &str, vary: &[&str], seconds: u32) -> std::path::PathBuf {
    let out = dir.join(name);
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_armlab"));
    cmd.args(["sweep", "case1-m2-3"]);
    for v in vary {
        cmd.args(["--vary", v]);
    }
    let status = cmd
        .args([
            "--set",
            &format!("sim.duration_s={seconds}"),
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

/// The workbench of the sweep in `file`: its base preset, the map open.
fn map_app(file: &std::path::Path) -> App {
    let table = SweepTable::load(file).unwrap();
    let base: armlab::sim::Scenario = serde_json::from_value(table.meta.base.clone()).unwrap();
    let config = Config {
        export_dir: std::env::temp_dir().join("armlab-tui-map-unused"),
        preset_dir: None,
        version: "test",
        recording: false,
    };
    let mut app = App::new(base, "case1-m2-3", "case1-m2-3", config);
    app.set_paused(true);
    app.set_sweep(table);
    app
}

/// Applies `action` and carries out its effects, as the workbench's loop does.
fn act(app: &mut App, action: Action) {
    armlab::tui::update_and_perform(app, action);
}

#[test]
fn esc_from_a_point_goes_back_to_the_map_with_its_selection() {
    let dir = tempfile::tempdir().unwrap();
    let file = sweep(dir.path());
    let mut app = map_app(&file);
    for a in [Action::Right, Action::Up, Action::MapJoint] {
        update(&mut app, a);
    }
    let before = app.sweep().unwrap().1.clone();
    assert_eq!(before.cursor, (1, 1));
    act(&mut app, Action::Confirm);
    // The point's run: m2 = 3, b = 100, in the workbench.
    assert_eq!(app.view.overlay, Overlay::None);
    assert_eq!(app.lab().scenario().plant.m2, 3.0);
    assert_eq!(app.lab().scenario().disturbance.b, 100.0);
    assert!(app.back_to_map());
    let footer = text(&app, 80, 24);
    let footer = footer.lines().last().unwrap();
    assert!(footer.contains("Esc map"), "{footer}");
    // Esc: back on the map, the same cell, measure and joint selected; nothing quits.
    let effects = update(&mut app, Action::Back);
    assert!(effects.is_empty(), "{effects:?}");
    assert!(!app.quit);
    assert_eq!(app.view.overlay, Overlay::Map);
    assert_eq!(app.sweep().unwrap().1, before);
    assert_eq!(app.lab().scenario().plant.m2, 3.0, "the point's run stays");
    // Esc on the map does what it did: closes it, over the point's run; Esc there quits.
    update(&mut app, Action::Back);
    assert_eq!(app.view.overlay, Overlay::None);
    assert!(!app.back_to_map() && !app.quit);
    update(&mut app, Action::Back);
    assert!(app.quit);
    // q in a point's run quits, as everywhere.
    let mut app = map_app(&file);
    act(&mut app, Action::Confirm);
    assert!(app.back_to_map());
    update(&mut app, Action::Quit);
    assert!(app.quit);
}

/// Every cell's value as the map prints it, and the y axis labels.
fn printed_values(app: &App) -> Vec<String> {
    let (table, state) = app.sweep().unwrap();
    let mut out: Vec<String> = state
        .cells(table)
        .iter()
        .flatten()
        .filter_map(|(c, _)| match c {
            armlab::sweep::table::MapCell::Value(v) => Some(armlab::fmt::short(*v)),
            _ => None,
        })
        .collect();
    let (xa, ya) = table.axes();
    for a in xa.into_iter().chain(ya) {
        out.extend(a.values.iter().map(|v| armlab::fmt::short(*v)));
    }
    out
}

/// The grid's rows of frame `t`: from the y key's name to the x key's name.
fn grid_rows(t: &str) -> Vec<&str> {
    t.lines()
        .skip_while(|l| !l.contains(" ↑"))
        .skip(1)
        .take_while(|l| !l.contains(" →"))
        .collect()
}

/// No number in the grid is cut: every token with a digit is a whole value or axis label.
fn assert_no_cut_number(app: &App, t: &str) {
    let whole = printed_values(app);
    for row in grid_rows(t) {
        let tokens = row.split(|c: char| {
            !(c.is_ascii_alphanumeric() || c == '.' || c == '-' || c == '+' || c == '∞')
        });
        for tok in tokens.filter(|s| s.chars().any(|c| c.is_ascii_digit())) {
            assert!(whole.iter().any(|w| w == tok), "{tok:?} is cut:\n{t}");
        }
    }
}

#[test]
fn a_3x3_map_fills_its_panel_with_its_values() {
    let dir = tempfile::tempdir().unwrap();
    let vary = ["plant.m2=1:9:3", "disturbance.b=0:150:3"];
    let mut app = map_app(&sweep_of(dir.path(), "m2-b.csv", &vary, 3));
    for (w, h) in [(80u16, 24u16), (120, 40)] {
        let t = text(&app, w, h);
        insta::assert_snapshot!(format!("map_3x3_{w}x{h}"), t.clone());
        assert_no_cut_number(&app, &t);
        // The cells reach across the panel: the top row's last cell ends near its border.
        let rows = grid_rows(&t);
        let top = rows.first().unwrap();
        let used = top.trim_end_matches(['│', ' ']).chars().count();
        assert!(used + 4 >= usize::from(w) - 2, "{used} of {w}:\n{t}");
        // And down it: the grid takes the rows the header and readout leave.
        assert!(
            rows.len() + 9 >= usize::from(h) - 2,
            "{} rows:\n{t}",
            rows.len()
        );
        if w == 120 {
            // Every value in its cell.
            for v in &printed_values(&app)[..9] {
                assert!(rows.iter().any(|r| r.contains(v.as_str())), "{v}:\n{t}");
            }
        }
    }
    // The ratio of msse: the cells below the paper's 10× are outlined, the legend says so.
    while app.sweep().unwrap().1.shown != armlab::app::map::Shown::Ratio {
        update(&mut app, Action::MapShown);
    }
    let t = text(&app, 120, 40);
    insta::assert_snapshot!("map_3x3_ratio_120x40", t.clone());
    let (table, state) = app.sweep().unwrap();
    let below = state
        .cells(table)
        .iter()
        .flatten()
        .filter(|(c, _)| state.below_claim(*c))
        .count();
    let outlines: usize = grid_rows(&t).iter().map(|r| r.matches('┌').count()).sum();
    assert_eq!(outlines, below, "{below} below 10×:\n{t}");
    assert!(t.contains("┌┐ the paper's 10× claim fails"), "{t}");
}

#[test]
fn a_larger_map_at_80x24_and_120x40() {
    let dir = tempfile::tempdir().unwrap();
    let vary = ["plant.m2=1:13:7", "disturbance.b=0:200:5"];
    let app = map_app(&sweep_of(dir.path(), "7x5.csv", &vary, 1));
    for (w, h) in [(80u16, 24u16), (120, 40)] {
        let t = text(&app, w, h);
        insta::assert_snapshot!(format!("map_7x5_{w}x{h}"), t.clone());
        assert_no_cut_number(&app, &t);
        assert!(grid_rows(&t).len() >= 5, "{t}");
    }
}

//! The layout grows with the terminal (issue 20, item 8): whole frames at 60×20, 80×24, 120×40
//! and 200×50 with two, four and five controllers, as insta snapshots, and what each must
//! show: every tuning key in view at 200×50, both joints on the same view (their own scales
//! where the rows hold them), `Tab` in the footer, the measures' units at 60×20.

use armlab::app::{Action, App, Config, Panel};
use armlab::sim::ControllerKind;
use armlab::ui::theme::{ColorMode, Theme};
use armlab::ui::{self, Cache};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::symbols::Marker;

const CASE: &str = include_str!("../tui_fixture/case1-m2-3.toml");

/// The fixture running `kinds`, paused after `seconds` of simulated time.
fn app(kinds: &[ControllerKind], seconds: f64) -> App {
    let mut scn = armlab::preset::parse(CASE).expect("fixture parses");
    scn.lab.controllers = kinds.to_vec();
    let config = Config {
        export_dir: std::env::temp_dir().join("armlab-tui-layout-unused"),
        preset_dir: None,
        version: "test",
        recording: false,
    };
    let mut a = App::new(scn, "case1-m2-3", "case1-m2-3", config);
    armlab::tui::update_and_perform(
        &mut a,
        Action::Tick {
            dt_wall_s: seconds,
            max_steps: u64::MAX,
        },
    );
    armlab::tui::update_and_perform(&mut a, Action::TogglePause);
    a
}

fn frame(app: &App, w: u16, h: u16) -> String {
    let area = Rect::new(0, 0, w, h);
    let mut buf = Buffer::empty(area);
    let theme = Theme::new(ColorMode::Mono, Marker::Braille);
    ui::render(app, &theme, &mut Cache::default(), area, &mut buf);
    ui::ansi::plain(&buf)
}

const TWO: &[ControllerKind] = &[ControllerKind::FuzzyFnn, ControllerKind::ComputedTorque];
const FOUR: &[ControllerKind] = &[
    ControllerKind::FuzzyFnn,
    ControllerKind::ComputedTorque,
    ControllerKind::Fuzzy,
    ControllerKind::Pid,
];

/// The view each joint's error chart names in its title.
fn joint_views(f: &str) -> Vec<&'static str> {
    let mut out = Vec::new();
    for j in ["Joint 1", "Joint 2"] {
        let line = f
            .lines()
            .find(|l| l.contains(&format!("{j} ● · e (rad)")) || l.contains(&format!("{j} · e")))
            .unwrap_or_else(|| panic!("no error chart of {j}:\n{f}"));
        let view = if line.contains("own scales") {
            "own"
        } else {
            "one"
        };
        out.push(view);
    }
    out
}

#[test]
fn two_controllers_at_every_size() {
    let a = app(TWO, 3.0);
    for (w, h) in [(60, 20), (80, 24), (120, 40), (200, 50)] {
        let f = frame(&a, w, h);
        insta::assert_snapshot!(format!("two_controllers_{w}x{h}"), f);
    }
}

#[test]
fn every_tuning_key_is_in_view_at_200x50() {
    let mut a = app(TWO, 3.0);
    update(&mut a, Action::FocusTuning);
    let f = frame(&a, 200, 50);
    let keys = a.tunables();
    assert!(keys.len() >= 20, "{}", keys.len());
    for k in &keys {
        let name = armlab::ui::text::short_key(k);
        assert!(f.contains(&format!("{name} ")), "{name} not in view:\n{f}");
    }
    assert!(!f.contains("more keys"), "{f}");
    // At 120×40 they do not all fit: the list says how many are out of sight.
    assert!(frame(&a, 120, 40).contains("more keys"));
}

fn update(a: &mut App, action: Action) {
    armlab::tui::update_and_perform(a, action);
}

#[test]
fn four_and_five_controllers_keep_each_joints_view() {
    let five = ControllerKind::ALL;
    assert_eq!(five.len(), 5);
    for (name, kinds) in [("four", FOUR), ("five", five)] {
        let a = app(kinds, 3.0);
        for (w, h) in [(60, 20), (80, 24), (120, 40), (200, 50)] {
            let f = frame(&a, w, h);
            insta::assert_snapshot!(format!("{name}_controllers_{w}x{h}"), f.clone());
            if w < 120 {
                continue;
            }
            let views = joint_views(&f);
            assert_eq!(views[0], views[1], "{name} at {w}x{h}:\n{f}");
            // Own scales for both wherever the rows hold them: four at 120×40, five at 200×50.
            if name == "four" || h >= 50 {
                assert_eq!(views, ["own", "own"], "{name} at {w}x{h}:\n{f}");
            }
        }
    }
}

#[test]
fn the_footer_names_tab_at_80x24() {
    let mut a = app(TWO, 3.0);
    for p in a.panels() {
        a.view.focus = p;
        let f = frame(&a, 80, 24);
        let footer = f.lines().last().unwrap_or_default();
        assert!(footer.contains("Tab panel"), "{p:?}: {footer}");
        assert!(
            footer.contains("? help") && footer.contains("q quit"),
            "{footer}"
        );
    }
}

#[test]
fn the_measures_keep_their_units_at_60x20() {
    for kinds in [TWO, FOUR] {
        let mut a = app(kinds, 3.0);
        a.view.focus = Panel::Metrics;
        let f = frame(&a, 60, 20);
        for unit in ["1e-4rad", "1e-3rad²", "N²m²", "ts s"] {
            assert!(f.contains(unit), "{unit} at 60x20:\n{f}");
        }
        insta::assert_snapshot!(format!("metrics_{}_controllers_60x20", kinds.len()), f);
    }
}

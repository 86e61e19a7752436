//! Whole frames of the workbench through ratatui's TestBackend, as insta snapshots. Deterministic:
//! simulated time only (ticks carry their wall time), a frozen preset (tests/tui_fixture), a
//! pinned version string. Snapshot text carries no colour, so the heatmap's colours are asserted
//! cell by cell below.

use armlab::app::{Action, App, Config};

/// Applies an action and carries out its effects, as the workbench's loop does.
fn update(app: &mut App, action: Action) {
    armlab::tui::update_and_perform(app, action);
}
use armlab::ui::heatmap::cell_of;
use armlab::ui::theme::{ColorMode, Theme, diverging};
use armlab::ui::{self, Cache};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::style::Color;
use ratatui::symbols::Marker;

const CASE: &str = include_str!("../tui_fixture/case1-m2-3.toml");
const DIVERGE: &str = include_str!("../tui_fixture/diverge-demo.toml");

fn app_of(text: &str, stem: &str) -> App {
    let scn = armlab::preset::parse(text).expect("fixture parses");
    let config = Config {
        export_dir: std::env::temp_dir().join("armlab-tui-snapshots-unused"),
        preset_dir: None,
        version: "test",
        recording: false,
    };
    App::new(scn, stem, stem, config)
}

fn app() -> App {
    app_of(CASE, "case1-m2-3")
}

fn colour() -> Theme {
    Theme::new(ColorMode::TrueColor, Marker::Braille)
}

fn mono() -> Theme {
    Theme::new(ColorMode::Mono, Marker::Braille)
}

fn draw(app: &App, theme: &Theme, w: u16, h: u16) -> Terminal<TestBackend> {
    let mut term = Terminal::new(TestBackend::new(w, h)).expect("test backend");
    let mut cache = Cache::default();
    term.draw(|f| {
        let area = f.area();
        ui::render(app, theme, &mut cache, area, f.buffer_mut());
    })
    .expect("draw");
    term
}

fn frame(app: &App, theme: &Theme, w: u16, h: u16) -> String {
    draw(app, theme, w, h).backend().to_string()
}

/// Runs `seconds` of simulated time at 1× real time, then pauses.
fn run_paused(app: &mut App, seconds: f64) {
    update(
        app,
        Action::Tick {
            dt_wall_s: seconds,
            max_steps: u64::MAX,
        },
    );
    update(app, Action::TogglePause);
}

#[test]
fn start_frame_80x24() {
    insta::assert_snapshot!(frame(&app(), &colour(), 80, 24));
}

#[test]
fn start_frame_120x40() {
    insta::assert_snapshot!(frame(&app(), &colour(), 120, 40));
}

#[test]
fn after_two_seconds_paused_120x40() {
    let mut a = app();
    run_paused(&mut a, 2.0);
    assert_eq!(a.lab().steps_taken(), 2000);
    insta::assert_snapshot!(frame(&a, &colour(), 120, 40));
}

#[test]
fn after_two_seconds_paused_120x40_no_color() {
    let mut a = app();
    run_paused(&mut a, 2.0);
    insta::assert_snapshot!(frame(&a, &mono(), 120, 40));
}

#[test]
fn after_two_seconds_paused_80x24() {
    let mut a = app();
    run_paused(&mut a, 2.0);
    insta::assert_snapshot!(frame(&a, &colour(), 80, 24));
}

#[test]
fn surface_tab_80x24_no_color() {
    let mut a = app();
    run_paused(&mut a, 2.0);
    update(&mut a, Action::FocusNext);
    insta::assert_snapshot!(frame(&a, &mono(), 80, 24));
}

#[test]
fn fnn_tab_80x24_after_eight_seconds() {
    let mut a = app();
    run_paused(&mut a, 8.0);
    // Errors → Rule surface → Rules → FNN.
    for _ in 0..3 {
        update(&mut a, Action::FocusNext);
    }
    assert_eq!(a.view.focus, armlab::app::Panel::Fnn);
    insta::assert_snapshot!(frame(&a, &colour(), 80, 24));
}

#[test]
fn help_overlay() {
    let mut a = app();
    update(&mut a, Action::ToggleHelp);
    insta::assert_snapshot!(frame(&a, &colour(), 120, 40));
}

#[test]
fn preset_picker() {
    let mut a = app();
    update(&mut a, Action::OpenPicker);
    update(&mut a, Action::Down);
    insta::assert_snapshot!(frame(&a, &colour(), 120, 40));
}

#[test]
fn tuning_panel_after_nudging_gu() {
    let mut a = app();
    run_paused(&mut a, 1.0);
    update(&mut a, Action::FocusTuning);
    update(&mut a, Action::Down);
    update(&mut a, Action::Down);
    assert_eq!(a.tunable().path(), "fuzzy.gu");
    update(
        &mut a,
        Action::Nudge {
            up: true,
            big: false,
        },
    );
    insta::assert_snapshot!("tuning_panel_80x24", frame(&a, &colour(), 80, 24));
    insta::assert_snapshot!("tuning_panel_120x40", frame(&a, &colour(), 120, 40));
}

#[test]
fn diverged_banner() {
    let mut a = app_of(DIVERGE, "diverge-demo");
    run_paused(&mut a, 0.5);
    assert!(a.any_diverged());
    insta::assert_snapshot!(frame(&a, &colour(), 120, 40));
}

#[test]
fn too_small() {
    insta::assert_snapshot!("too_small_59x20", frame(&app(), &colour(), 59, 20));
    insta::assert_snapshot!("too_small_40x10", frame(&app(), &colour(), 40, 10));
}

/// The plot rectangle of the heatmap: (x, y, width, height), found from the legend line.
fn heat_plot(buf: &Buffer) -> (u16, u16, u16, u16) {
    let area = buf.area;
    for y in 0..area.height {
        for x in 0..area.width {
            if buf[(x, y)].symbol() == "ė" && buf[(x + 1, y)].symbol() == "m" {
                if buf[(x + 3, y)].symbol() != "↑" {
                    continue;
                }
                // The plot starts one row below the legend, 7 columns right of it, and runs to
                // the panel's right border; its last row is above the x labels ("em (rad) →").
                let px = x + 7;
                let mut right = px;
                while buf[(right, y + 1)].symbol() != "│" {
                    right += 1;
                }
                let mut bottom = y + 1;
                while !(0..area.width).any(|c| buf[(c, bottom)].symbol() == "→") {
                    bottom += 1;
                }
                return (px, y + 1, right - px, bottom - (y + 1));
            }
        }
    }
    panic!("no heatmap legend found");
}

#[test]
fn heatmap_colours_run_blue_to_red_with_emd_up_and_em_right() {
    let a = app();
    let term = draw(&a, &colour(), 120, 40);
    let buf = term.backend().buffer();
    let (x, y, w, h) = heat_plot(buf);
    assert!(w > 20 && h > 5, "plot {w}×{h}");
    let bg = |cx: u16, cy: u16| buf[(cx, cy)].bg;
    let rgb = |u: f64| {
        let (r, g, b) = diverging(u);
        Color::Rgb(r, g, b)
    };
    // Bottom left: lowest em and lowest ėm → −Gu → blue. Top right: +Gu → red.
    assert_eq!(bg(x, y + h - 1), rgb(0.0));
    assert_eq!(bg(x + w - 1, y), rgb(1.0));
    // Top left and bottom right: em and ėm cancel → 0 → the neutral middle.
    assert_eq!(bg(x, y), rgb(0.5));
    assert_eq!(bg(x + w - 1, y + h - 1), rgb(0.5));
    // Along the middle row (ėm ≈ 0) the colour warms from left to right.
    let mid = y + h / 2;
    let red = |c: Color| match c {
        Color::Rgb(r, _, b) => i32::from(r) - i32::from(b),
        other => panic!("not rgb: {other:?}"),
    };
    assert!(red(bg(x + 1, mid)) < red(bg(x + w / 2, mid)));
    assert!(red(bg(x + w / 2, mid)) < red(bg(x + w - 2, mid)));
}

#[test]
fn heatmap_without_colour_uses_the_glyph_ramp() {
    let a = app();
    let term = draw(&a, &mono(), 120, 40);
    let buf = term.backend().buffer();
    let (x, y, w, h) = heat_plot(buf);
    assert_eq!(buf[(x, y + h - 1)].symbol(), "▁");
    assert_eq!(buf[(x + w - 1, y)].symbol(), "█");
    assert_eq!(buf[(x, y + h - 1)].bg, Color::Reset);
    // The 16-colour theme keeps the ramp and adds plain colours.
    let term = draw(&a, &Theme::new(ColorMode::Ansi16, Marker::Braille), 120, 40);
    let buf = term.backend().buffer();
    assert_eq!(buf[(x, y + h - 1)].symbol(), "▁");
    assert_eq!(buf[(x, y + h - 1)].fg, Color::Blue);
    assert_eq!(buf[(x + w - 1, y)].fg, Color::Red);
}

#[test]
fn operating_points_are_not_transposed() {
    let f = armlab::preset::parse(CASE).unwrap().ctl.fuzzy;
    let s = f.surface(21, 11);
    // Points at the centres of their cells (half a cell from either rounding edge), so the
    // cell is decided by the axes, not by how the last bit of a tie rounds. em at +half
    // range, ėm at −0.8 of its range: right of centre (column 15 of 0..20), low on screen
    // (row 9 of 0..10, counted from the top).
    assert_eq!(
        cell_of(&s, 0.5 * s.em_max, -0.8 * s.emd_max, 21, 11),
        Some((15, 9))
    );
    // And the other way round, left of centre and high: transposed axes would swap them.
    assert_eq!(
        cell_of(&s, -0.3 * s.em_max, 0.6 * s.emd_max, 21, 11),
        Some((7, 2))
    );
    // Far outside: clamped to the corner (top left = lowest em, highest ėm).
    assert_eq!(cell_of(&s, -1.0, 1e3, 21, 11), Some((0, 0)));
    assert_eq!(cell_of(&s, f64::NAN, 0.0, 21, 11), None);
}

/// What a frame shows is a function of the state alone. `render` takes the app by shared
/// reference, so it cannot step the simulation (the compiler sees to that); what it does
/// mutate is the cache of plot buffers and of the sampled rule surface, which the workbench
/// keeps from frame to frame. A frame drawn with that cache, warmed on other sizes, other
/// panels and other parameters, is the frame a fresh cache draws.
#[test]
fn a_frame_depends_on_the_state_not_on_the_cache() {
    let theme = colour();
    let render = |a: &App, cache: &mut Cache, w: u16, h: u16| {
        let area = ratatui::layout::Rect::new(0, 0, w, h);
        let mut buf = Buffer::empty(area);
        ui::render(a, &theme, cache, area, &mut buf);
        buf
    };
    let mut kept = Cache::default();
    let mut a = app();
    // Cells and their styles alike (the heatmap's colours are in the styles).
    let mut check = |a: &App, what: &str| {
        for (w, h) in [(120, 40), (80, 24), (200, 50), (30, 10), (120, 40)] {
            let fresh = render(a, &mut Cache::default(), w, h);
            let warm = render(a, &mut kept, w, h);
            assert!(
                warm == fresh,
                "{what} at {w}x{h}: the kept cache draws\n{}\ninstead of\n{}",
                ui::ansi::plain(&warm),
                ui::ansi::plain(&fresh)
            );
        }
    };
    check(&a, "t = 0");
    run_paused(&mut a, 0.3);
    check(&a, "t = 0.3 s");
    // Errors → Rule surface: the surface panel at every size.
    update(&mut a, Action::FocusNext);
    check(&a, "the surface focused");
    // Another surface: gu up by a nudge (the sampled surface must follow).
    update(&mut a, Action::FocusTuning);
    update(&mut a, Action::Down);
    update(&mut a, Action::Down);
    assert_eq!(a.tunable().path(), "fuzzy.gu");
    update(
        &mut a,
        Action::Nudge {
            up: true,
            big: false,
        },
    );
    check(&a, "gu nudged");
    update(&mut a, Action::Step { ms: 200 });
    check(&a, "after a step");
}

#[test]
fn help_overlay_80x24_shows_every_key() {
    // At 80×24 (and at 60×20) the help does not fit whole: scrolling through it shows every
    // key with its whole text (never cut), and the title says which part is shown.
    for (w, h) in [(80, 24), (60, 20)] {
        let mut a = app();
        update(&mut a, Action::ToggleHelp);
        let mut seen = String::new();
        for _ in 0..armlab::app::keymap::help_rows().count() {
            let f = frame(&a, &colour(), w, h);
            assert!(f.contains(" Keys ") && f.contains(" of "), "{f}");
            for line in f.lines() {
                // A help text cut would end its column with `…`.
                for col in line.split('│') {
                    assert!(!col.trim_end().ends_with('…'), "cut: {line}\n{f}");
                }
            }
            if seen.is_empty() {
                insta::assert_snapshot!(format!("help_overlay_{w}x{h}"), f.clone());
            }
            seen.push_str(&f);
            update(&mut a, Action::Down);
        }
        for b in armlab::app::keymap::help_rows() {
            let keys = armlab::app::keymap::keys_label(b);
            assert!(
                seen.contains(&format!(" {keys} ")),
                "{keys} missing at {w}x{h}"
            );
        }
        // Keys act on the help only: r does not reset the run behind it.
        update(
            &mut a,
            Action::Tick {
                dt_wall_s: 0.5,
                max_steps: u64::MAX,
            },
        );
        let k = a.lab().steps_taken();
        update(&mut a, Action::Reset);
        assert_eq!(a.lab().steps_taken(), k);
        assert!(matches!(a.view.overlay, armlab::app::Overlay::Help { .. }));
    }
}

fn four_controllers() -> App {
    use armlab::sim::ControllerKind::{ComputedTorque, Fuzzy, FuzzyFnn, Pid};
    let mut scn = armlab::preset::parse(CASE).expect("fixture parses");
    scn.lab.controllers = vec![FuzzyFnn, ComputedTorque, Fuzzy, Pid];
    let config = Config {
        export_dir: std::env::temp_dir().join("armlab-tui-snapshots-unused"),
        preset_dir: None,
        version: "test",
        recording: false,
    };
    App::new(scn, "case1-m2-3", "case1-m2-3", config)
}

#[test]
fn four_controllers_in_no_colour_and_16_colours() {
    let mut a = four_controllers();
    run_paused(&mut a, 3.0);
    let mono = frame(&a, &mono(), 120, 40);
    // Every controller has a legend of its own, with its own marker glyph without colour.
    for (glyph, name) in [("⣿", "FF"), ("▄", "CT"), ("•", "FZ"), ("▀", "PID")] {
        assert!(
            mono.contains(&format!("{glyph} {name}")),
            "{glyph} {name}:\n{mono}"
        );
    }
    insta::assert_snapshot!("four_controllers_120x40_no_color", mono);
    let ansi = Theme::new(ColorMode::Ansi16, Marker::Braille);
    insta::assert_snapshot!(
        "four_controllers_80x24_16_colours",
        frame(&a, &ansi, 80, 24)
    );
    // The measures table has a row pair per controller (named short when narrow).
    a.view.focus = armlab::app::Panel::Metrics;
    let f = frame(&a, &ansi, 80, 24);
    for k in a.lab().kinds() {
        let row = |name: &str| {
            f.lines()
                .any(|l| l.trim_start_matches(['"', '│']).starts_with(name))
        };
        assert!(row(k.label()) || row(k.short()), "{k:?}:\n{f}");
    }
}

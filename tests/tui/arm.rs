//! The arm panel (issue 20, item 9): every shown controller's links at the current t, the
//! desired pose as a ghost, a clamped joint marked, the tip's trail; snapshots at t = 0, 1 s
//! and the finished run with two and four controllers at 80×24 (its tab) and 120×40 (the
//! fuzzy column while it has focus), and the panel under extreme lengths and angles.

use crate::screen::{colour, mono, render, run_to, text};
use armlab::app::{App, Config, Panel};
use armlab::sim::ControllerKind::{self, ComputedTorque as CT, Fuzzy as FZ, FuzzyFnn as FF, Pid};
use armlab::sim::Scenario;
use armlab::ui::View;
use armlab::ui::theme::{ColorMode, Theme};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier};
use ratatui::symbols::Marker;

const CASE: &str = include_str!("../tui_fixture/case1-m2-3.toml");
const DIVERGE: &str = include_str!("../tui_fixture/diverge-demo.toml");

fn config() -> Config {
    Config {
        export_dir: std::env::temp_dir().join("armlab-tui-arm-unused"),
        preset_dir: None,
        version: "test",
        recording: false,
    }
}

fn app_of(mut scn: Scenario, kinds: &[ControllerKind]) -> App {
    scn.lab.controllers = kinds.to_vec();
    let mut app = App::new(scn, "case1-m2-3", "case1-m2-3", config());
    app.view.focus = Panel::Arm;
    app
}

fn case(kinds: &[ControllerKind]) -> App {
    app_of(armlab::preset::parse(CASE).unwrap(), kinds)
}

/// The arm panel alone in `rect` of a `w × h` buffer first filled with `X`.
fn panel_in(app: &App, theme: &Theme, rect: Rect, w: u16, h: u16) -> Buffer {
    let mut buf = Buffer::empty(Rect::new(0, 0, w, h));
    for (i, c) in buf.content.iter_mut().enumerate() {
        let (x, y) = ((i % usize::from(w)) as u16, (i / usize::from(w)) as u16);
        if !rect.contains((x, y).into()) {
            c.set_char('X');
        }
    }
    let view = View::new(app, theme);
    armlab::ui::arm::arm_panel(&view, true, rect, &mut buf);
    buf
}

/// Cells with `c` in `rect` of `buf`, with their foreground.
fn cells_with(buf: &Buffer, rect: Rect, c: &str) -> Vec<(u16, u16, Option<Color>)> {
    let mut out = Vec::new();
    for y in rect.top()..rect.bottom() {
        for x in rect.left()..rect.right() {
            let cell = &buf[(x, y)];
            if cell.symbol() == c {
                out.push((x, y, Some(cell.fg)));
            }
        }
    }
    out
}

/// The cells of `rect` showing `c` in the alarm style: bold, red.
fn alarms(buf: &Buffer, rect: Rect, c: &str) -> Vec<(u16, u16)> {
    let mut out = Vec::new();
    for y in rect.top()..rect.bottom() {
        for x in rect.left()..rect.right() {
            let cell = &buf[(x, y)];
            let bold = cell.modifier.contains(Modifier::BOLD);
            if cell.symbol() == c && bold && cell.fg == Color::Rgb(240, 70, 60) {
                out.push((x, y));
            }
        }
    }
    out
}

#[test]
fn snapshots_at_the_start_after_a_second_and_finished() {
    let sets: [(&str, &[ControllerKind], Theme); 2] = [
        ("two", &[FF, CT], colour()),
        ("four", &[FF, CT, FZ, Pid], mono()),
    ];
    for (name, kinds, theme) in sets {
        let mut app = case(kinds);
        for (when, t) in [("t0", 0.0), ("t1", 1.0), ("finished", 30.0)] {
            run_to(&mut app, t);
            for (w, h) in [(80, 24), (120, 40)] {
                let f = text(&render(&app, &theme, w, h));
                assert!(f.contains("Arm · r1 1 m, r2 0.8 m"), "{f}");
                insta::assert_snapshot!(format!("arm_{name}_{when}_{w}x{h}"), f);
            }
        }
        assert!(app.lab().finished());
    }
}

#[test]
fn every_controller_has_its_own_glyph_without_colour() {
    let mut app = case(&[FF, CT, FZ, Pid]);
    run_to(&mut app, 1.0);
    let f = text(&render(&app, &mono(), 80, 24));
    // The plot marker, the short name and the joint glyph of each, in the key.
    for key in ["⣿ FF ●", "▄ CT ■", "• FZ ▲", "▀ PID ◆"] {
        assert!(f.contains(key), "{key}:\n{f}");
    }
    // On the drawing, fuzzy + FNN's tip lies on top of the others (it is drawn last).
    assert!(f.contains('●') && f.contains('◎'), "{f}");
}

#[test]
fn the_desired_pose_is_a_ghost_apart_from_the_arm_at_the_start() {
    // At t = 0 the arm starts at q = (0.2, 0.2) while qd(0) = (0, 0.5): the ghost's dots and
    // tip show apart from the links, in the faint style.
    let app = case(&[FF, CT]);
    let rect = Rect::new(0, 0, 80, 20);
    let buf = panel_in(&app, &colour(), rect, 80, 20);
    let (drawing, _) = armlab::ui::arm::areas(rect).unwrap();
    let dots = cells_with(&buf, drawing, "·");
    assert!(dots.len() >= 5, "{}", text(&buf));
    let faint = Some(Color::Rgb(110, 110, 110));
    assert!(dots.iter().all(|d| d.2 == faint), "{dots:?}");
    assert_eq!(cells_with(&buf, drawing, "○").len(), 1, "{}", text(&buf));
}

#[test]
fn a_clamped_joint_is_marked_and_an_unclamped_one_is_not() {
    // Computed torque clamps in the opening transient of case 1 (tau_max 300 N·m).
    let mut app = case(&[FF, CT]);
    app.set_paused(true);
    let rect = Rect::new(2, 1, 70, 20);
    let marks = |app: &App| {
        let buf = panel_in(app, &colour(), rect, 80, 24);
        let (drawing, _) = armlab::ui::arm::areas(rect).unwrap();
        (alarms(&buf, drawing, "✂"), text(&buf))
    };
    let mut seen = 0;
    for _ in 0..3000 {
        app.advance(1);
        let now = app.lab().last_step().unwrap().get(CT).unwrap().clamped;
        let (m, f) = marks(&app);
        if now.iter().any(|c| *c) {
            // One mark per clamped joint (the elbow for joint 2, on link 1 for joint 1), over
            // any other controller's glyph there, and the key says which.
            let n = now.iter().filter(|c| **c).count();
            assert_eq!(m.len(), n, "{now:?} {m:?}\n{f}");
            for (j, c) in now.iter().enumerate() {
                assert_eq!(f.contains(&format!("✂j{}", j + 1)), *c, "{now:?}\n{f}");
            }
            seen += 1;
        } else {
            assert!(m.is_empty() && !f.contains("✂j"), "{m:?}\n{f}");
        }
    }
    assert!(seen > 0, "no clamped step in the first 3 s");
}

/// Scenarios at the edges: lengths 1e-3 and 1e3 either way, a diverged run, NaN angles, an
/// absurd reference.
fn extremes() -> Vec<(String, App)> {
    let mut out = Vec::new();
    for (r1, r2) in [(1e-3, 1e3), (1e3, 1e-3), (1e-3, 1e-3), (1e3, 1e3)] {
        let mut scn = armlab::preset::parse(CASE).unwrap();
        scn.plant.r1 = r1;
        scn.plant.r2 = r2;
        let mut app = app_of(scn, &[FF, CT, FZ, Pid]);
        run_to(&mut app, 0.5);
        out.push((format!("r1 {r1} r2 {r2}"), app));
    }
    let mut app = app_of(armlab::preset::parse(DIVERGE).unwrap(), &[FF, CT]);
    run_to(&mut app, 30.0);
    assert!(app.lab().any_diverged());
    out.push(("diverged".into(), app));
    let mut scn = armlab::preset::parse(CASE).unwrap();
    scn.initial.q_rad = [f64::NAN, 1e300];
    let mut app = app_of(scn, &[FF, CT]);
    run_to(&mut app, 0.1);
    out.push(("NaN angles".into(), app));
    let mut scn = armlab::preset::parse(CASE).unwrap();
    scn.trajectory.amplitude_rad = [1e300, -1e300];
    scn.trajectory.offset_rad = [f64::NAN, 0.0];
    out.push(("absurd reference".into(), app_of(scn, &[FF])));
    out
}

#[test]
fn extreme_lengths_and_angles_draw_inside_the_panel() {
    let rects = [
        Rect::new(0, 0, 1, 1),
        Rect::new(3, 2, 3, 3),
        Rect::new(5, 1, 6, 4),
        Rect::new(1, 1, 30, 8),
        Rect::new(10, 3, 60, 30),
        Rect::new(0, 0, 140, 45),
    ];
    for (name, app) in extremes() {
        for theme in [colour(), mono(), Theme::new(ColorMode::Ansi16, Marker::Dot)] {
            for rect in rects {
                let buf = panel_in(&app, &theme, rect, 150, 50);
                for (i, c) in buf.content.iter().enumerate() {
                    let (x, y) = ((i % 150) as u16, (i / 150) as u16);
                    if !rect.contains((x, y).into()) {
                        assert_eq!(c.symbol(), "X", "{name} {rect:?}: wrote ({x}, {y})");
                    }
                }
            }
        }
        for (w, h) in [(60, 20), (80, 24), (120, 40), (200, 50)] {
            let f = text(&render(&app, &mono(), w, h));
            assert!(f.contains("Arm"), "{name} {w}x{h}:\n{f}");
            assert!(
                !f.contains("NaN") && !f.contains("inf"),
                "{name} {w}x{h}:\n{f}"
            );
        }
    }
}

#[test]
fn the_long_link_fills_the_view_and_the_short_one_is_a_point() {
    let mut scn = armlab::preset::parse(CASE).unwrap();
    scn.plant.r1 = 1e-3;
    scn.plant.r2 = 1e3;
    let app = app_of(scn, &[FF]);
    let rect = Rect::new(0, 0, 40, 20);
    let buf = panel_in(&app, &mono(), rect, 40, 20);
    let f = text(&buf);
    assert!(f.contains("Arm · r1 0.001 m, r2 1000 m"), "{f}");
    // The tip at q = (0.2, 0.2): 1000 m at 0.4 rad, near the right edge of a ±1080 m view.
    let (drawing, _) = armlab::ui::arm::areas(rect).unwrap();
    let tips = cells_with(&buf, drawing, "●");
    assert!(!tips.is_empty(), "{f}");
    assert!(tips.iter().any(|(x, _, _)| *x >= 20), "{tips:?}\n{f}");
}

#[test]
fn the_arm_has_a_column_of_its_own_from_200_columns_on() {
    let mut app = case(&[FF, CT]);
    app.view.focus = Panel::Errors;
    run_to(&mut app, 1.0);
    for (w, h, has) in [
        (120, 40, false),
        (160, 45, false),
        (199, 45, false),
        (200, 50, true),
        (240, 60, true),
    ] {
        let f = text(&render(&app, &colour(), w, h));
        assert_eq!(f.contains("Arm · r1"), has, "{w}x{h}:\n{f}");
        // The plots and the fuzzy panels stay.
        assert!(
            f.contains("Joint 1") && f.contains("Rule surface"),
            "{w}x{h}:\n{f}"
        );
    }
    // Below that, the arm takes the fuzzy column while it has focus.
    app.view.focus = Panel::Arm;
    let f = text(&render(&app, &colour(), 120, 40));
    assert!(
        f.contains("Arm · r1") && !f.contains("Rule surface τf"),
        "{f}"
    );
}

#[test]
fn the_trail_follows_the_tip_and_a_reset_clears_it() {
    let mut app = case(&[FF]);
    run_to(&mut app, 3.0);
    let trail = app.session().trail();
    assert_eq!(trail.of(FF).count(), trail.capacity());
    let plant = app.lab().scenario().plant;
    let tips: Vec<[f64; 2]> = trail.of(FF).map(|q| plant.joint_positions(*q)[1]).collect();
    // The last sample is the tip at most 10 ms before now.
    let now = plant.joint_positions(app.lab().run(FF).unwrap().state().q.into())[1];
    let last = tips.last().unwrap();
    assert!(
        (last[0] - now[0]).hypot(last[1] - now[1]) < 0.05,
        "{last:?} {now:?}"
    );
    armlab::app::update(&mut app, armlab::app::Action::Reset);
    assert_eq!(app.session().trail().of(FF).count(), 0);
}

//! A reference run and the scope cursor (issue 20, items 2 and 10), through `update()` and the
//! rendered buffer: the reference outlives reset and tuning, its traces lie dim behind the live
//! ones (told apart by glyph and style at 16 colours and none), the measures gain ref and Δ %;
//! the cursor moves by a step, a sample and a second and reads every series out, with Δ against
//! the reference. Snapshots at t ≈ 0 and at the finished state, at 80×24 and 120×40.

use crate::screen::{render, run_to, text, theme};
use armlab::app::{Action, App, Config, CursorStep, ErrorView, Panel};
use armlab::sim::ControllerKind::{ComputedTorque as CT, FuzzyFnn as FF};
use armlab::ui::theme::ColorMode;
use ratatui::buffer::Buffer;
use ratatui::style::Modifier;

const CASE: &str = include_str!("../tui_fixture/case1-m2-3.toml");

fn update(app: &mut App, a: Action) {
    armlab::tui::update_and_perform(app, a);
}

fn app() -> App {
    let scn = armlab::preset::parse(CASE).unwrap();
    let config = Config {
        export_dir: std::env::temp_dir().join("armlab-tui-reference-unused"),
        preset_dir: None,
        version: "test",
        recording: false,
    };
    App::new(scn, "case1-m2-3", "case1-m2-3", config)
}

/// The preset's untouched run pinned (`B`), then fuzzy.ge doubled (`L` in the tuning panel),
/// reset, and run to the end: a tuned run against the preset's.
fn tuned_against_preset() -> App {
    let mut a = app();
    update(&mut a, Action::PinReference { preset: true });
    update(&mut a, Action::FocusTuning);
    update(
        &mut a,
        Action::Nudge {
            up: true,
            big: true,
        },
    );
    update(&mut a, Action::Reset);
    // Back on the errors (Tab from the tuning panel goes on to the arm's tab).
    a.view.focus = Panel::Errors;
    run_to(&mut a, 30.0);
    a
}

#[test]
fn the_reference_survives_reset_and_tuning_until_cleared() {
    let mut a = app();
    run_to(&mut a, 2.0);
    update(&mut a, Action::PinReference { preset: false });
    let pinned = a.reference().cloned().expect("pinned");
    assert!((pinned.t_end_s - 1.99).abs() < 1e-9, "{}", pinned.t_end_s);
    assert_eq!(pinned.measures.get(FF), Some(&a.lab().measures(FF)));
    update(&mut a, Action::FocusTuning);
    update(&mut a, Action::Right);
    update(&mut a, Action::Reset);
    run_to(&mut a, 1.0);
    assert_eq!(
        a.reference(),
        Some(&pinned),
        "kept through tuning and reset"
    );
    // Replaced by the next pin, gone with n.
    update(&mut a, Action::PinReference { preset: false });
    assert!((a.reference().unwrap().t_end_s - 0.99).abs() < 1e-9);
    update(&mut a, Action::ClearReference);
    assert!(a.reference().is_none());
}

#[test]
fn the_presets_run_is_the_untouched_run_to_its_end() {
    let mut a = app();
    update(&mut a, Action::FocusTuning);
    update(&mut a, Action::Right);
    run_to(&mut a, 0.5);
    update(&mut a, Action::PinReference { preset: true });
    let r = a.reference().unwrap();
    assert!((r.t_end_s - 29.99).abs() < 1e-9);
    // The same measures as the headless run of the preset.
    let mut lab = armlab::sim::Lab::new(armlab::preset::parse(CASE).unwrap());
    lab.run_to_end(|_| {});
    for k in [FF, CT] {
        assert_eq!(r.measures.get(k), Some(&lab.measures(k)), "{k:?}");
        assert_eq!(r.clamped.get(k), Some(&lab.clamped_steps(k)));
    }
}

#[test]
fn finished_with_a_reference_120x40() {
    let a = tuned_against_preset();
    insta::assert_snapshot!(text(&render(&a, &theme(ColorMode::TrueColor), 120, 40)));
}

#[test]
fn finished_with_a_reference_80x24() {
    let a = tuned_against_preset();
    insta::assert_snapshot!(text(&render(&a, &theme(ColorMode::TrueColor), 80, 24)));
}

#[test]
fn finished_with_a_reference_measures_tab_80x24() {
    let mut a = tuned_against_preset();
    a.view.focus = Panel::Metrics;
    insta::assert_snapshot!(text(&render(&a, &theme(ColorMode::TrueColor), 80, 24)));
}

#[test]
fn start_with_a_reference_120x40() {
    let mut a = app();
    update(&mut a, Action::PinReference { preset: true });
    update(&mut a, Action::TogglePause);
    insta::assert_snapshot!(text(&render(&a, &theme(ColorMode::TrueColor), 120, 40)));
}

#[test]
fn start_with_a_reference_80x24() {
    let mut a = app();
    update(&mut a, Action::PinReference { preset: true });
    update(&mut a, Action::TogglePause);
    insta::assert_snapshot!(text(&render(&a, &theme(ColorMode::TrueColor), 80, 24)));
}

#[test]
fn the_reference_shows_on_every_error_view() {
    let mut a = tuned_against_preset();
    for view in [ErrorView::Own, ErrorView::Shared, ErrorView::Log] {
        a.view.error_view = view;
        let t = text(&render(&a, &theme(ColorMode::TrueColor), 120, 40));
        let labels = t.matches("• ref").count();
        let want = if view == ErrorView::Own { 4 } else { 2 };
        assert_eq!(labels, want, "{view:?}:\n{t}");
    }
}

/// The cells of the error charts (the left column's first two panels) holding `glyph`.
fn chart_cells(buf: &Buffer, glyph: &str) -> Vec<(u16, u16)> {
    let mut out = Vec::new();
    for y in 1..20 {
        for x in 1..60 {
            if buf[(x, y)].symbol() == glyph {
                out.push((x, y));
            }
        }
    }
    out
}

#[test]
fn without_colours_the_reference_differs_by_glyph_and_dim() {
    let a = tuned_against_preset();
    for mode in [ColorMode::Mono, ColorMode::Ansi16] {
        let t = theme(mode);
        let buf = render(&a, &t, 120, 40);
        let dots = chart_cells(&buf, "•");
        assert!(dots.len() > 20, "{mode:?}: {} reference dots", dots.len());
        for &(x, y) in &dots {
            let c = &buf[(x, y)];
            assert!(c.modifier.contains(Modifier::DIM), "{mode:?} ({x}, {y})");
        }
        // The live traces keep their own glyphs, not dim: fuzzy + FNN braille, CT bars.
        let live = chart_cells(&buf, "▄");
        assert!(!live.is_empty());
        assert!(
            live.iter()
                .all(|&p| !buf[p].modifier.contains(Modifier::DIM))
        );
        if mode == ColorMode::Ansi16 {
            // In colour, a reference keeps its controller's colour, dimmed (computed torque's
            // reference lies under its live trace here: fuzzy.ge does not act on it).
            let fg: Vec<_> = dots.iter().map(|&p| buf[p].fg).collect();
            assert!(fg.contains(&t.series(FF).fg.unwrap()));
        }
    }
}

#[test]
fn the_measures_gain_ref_and_delta_per_cell() {
    let a = tuned_against_preset();
    let t = text(&render(&a, &theme(ColorMode::TrueColor), 200, 50));
    let head = t.lines().find(|l| l.contains("msse 1e-4rad")).unwrap();
    assert_eq!(head.matches(" ref ").count(), 5, "{head}");
    assert_eq!(head.matches("Δ %").count(), 5, "{head}");
    // The first row: live, ref and Δ % of msse, as the numbers say.
    let r = a.reference().unwrap().measures.get(FF).unwrap()[0]
        .msse
        .unwrap();
    let live = a.lab().measures(FF)[0].msse.unwrap();
    let row = t.lines().find(|l| l.contains("│fuzzy + FNN")).unwrap();
    let cells: Vec<&str> = row.split_whitespace().collect();
    let fmt =
        |v: f64| armlab::report::table::in_paper_units(armlab::sim::metrics::Measure::Msse, v);
    assert_eq!(
        &cells[4..6],
        &[fmt(live).as_str(), fmt(r).as_str()],
        "{row}"
    );
    let d = 100.0 * (live - r) / r;
    let shown: f64 = cells[6].trim_end_matches('%').parse().unwrap();
    assert!((shown - d).abs() <= 0.5, "{shown} vs {d}");
}

#[test]
fn the_cursor_moves_by_a_step_a_sample_and_a_second() {
    let mut a = app();
    run_to(&mut a, 12.0);
    update(&mut a, Action::ToggleCursor);
    assert_eq!(
        a.view.cursor,
        Some(11_990),
        "at the window's end, the last sample"
    );
    let mv = |a: &mut App, by, forward| update(a, Action::CursorMove { by, forward });
    mv(&mut a, CursorStep::Second, false);
    assert_eq!(a.view.cursor, Some(10_990));
    mv(&mut a, CursorStep::Step, false);
    assert_eq!(a.view.cursor, Some(10_989));
    // ← → by a plotted sample (10 steps), onto the samples.
    update(&mut a, Action::Left);
    assert_eq!(a.view.cursor, Some(10_980));
    update(&mut a, Action::Left);
    assert_eq!(a.view.cursor, Some(10_970));
    update(&mut a, Action::Right);
    assert_eq!(a.view.cursor, Some(10_980));
    mv(&mut a, CursorStep::Step, true);
    update(&mut a, Action::Right);
    assert_eq!(a.view.cursor, Some(10_990));
    // Not past the run's ends.
    for _ in 0..20 {
        mv(&mut a, CursorStep::Second, true);
    }
    assert_eq!(a.view.cursor, Some(11_999));
    for _ in 0..20 {
        mv(&mut a, CursorStep::Second, false);
    }
    assert_eq!(a.view.cursor, Some(0));
    // The window follows a cursor that leaves it.
    let (t0, _) = a.window();
    assert!(t0 <= 0.0, "{t0}");
    // Esc removes it, and does not quit; the tuning panel keeps its arrows.
    update(&mut a, Action::Back);
    assert!(a.view.cursor.is_none() && !a.quit);
    update(&mut a, Action::ToggleCursor);
    update(&mut a, Action::FocusTuning);
    let before = a.view.cursor;
    update(&mut a, Action::Right);
    assert_eq!(a.view.cursor, before, "→ tunes in the tuning panel");
    assert!(a.tuned());
}

#[test]
fn without_a_cursor_shift_arrows_are_arrows_as_before() {
    let mut a = app();
    run_to(&mut a, 20.0);
    let fwd = Action::CursorMove {
        by: CursorStep::Second,
        forward: false,
    };
    update(&mut a, fwd);
    assert!(
        a.view.pan_end_s.is_some(),
        "Shift-← scrolls back, as ← does"
    );
    assert!(a.view.cursor.is_none());
}

#[test]
fn the_cursor_reads_every_series_with_delta_against_the_reference() {
    let mut a = tuned_against_preset();
    update(&mut a, Action::ToggleCursor);
    for _ in 0..5 {
        update(
            &mut a,
            Action::CursorMove {
                by: CursorStep::Second,
                forward: false,
            },
        );
    }
    update(&mut a, Action::Left);
    let at = a.cursor_at().unwrap();
    assert!(at.exact);
    assert_eq!(at.k, 24_980);
    // The values are the step's, as the CSV export writes them.
    let (e, tau) = a.log().at(24_980, FF).unwrap();
    assert_eq!(at.values.get(FF).unwrap().e, e);
    assert_eq!(at.values.get(FF).unwrap().tau, tau);
    // On a plotted sample the reference's value is its sample's.
    let r = a.reference().unwrap();
    let sample = r.between(FF, 0, 24.975, 24.985).next().unwrap();
    assert_eq!(at.reference.get(FF).unwrap()[0], sample.1);
    let t = text(&render(&a, &theme(ColorMode::TrueColor), 120, 40));
    assert!(t.contains("cursor t = 24.980 s · k = 24980"), "{t}");
    let want = format!("e1 {}", armlab::fmt::sci_signed(e[0]));
    let delta = format!("Δ {}", armlab::fmt::sci_signed(e[0] - sample.1));
    let line = t.lines().find(|l| l.contains(&want)).expect(&want);
    assert!(line.contains(&delta), "{line} lacks {delta}");
}

fn cursor_app() -> App {
    let mut a = tuned_against_preset();
    update(&mut a, Action::ToggleCursor);
    for _ in 0..3 {
        update(
            &mut a,
            Action::CursorMove {
                by: CursorStep::Second,
                forward: false,
            },
        );
    }
    a
}

#[test]
fn cursor_readout_120x40() {
    insta::assert_snapshot!(text(&render(
        &cursor_app(),
        &theme(ColorMode::TrueColor),
        120,
        40
    )));
}

#[test]
fn cursor_readout_80x24_no_color() {
    insta::assert_snapshot!(text(&render(
        &cursor_app(),
        &theme(ColorMode::Mono),
        80,
        24
    )));
}

#[test]
fn cursor_readout_without_a_reference_120x40() {
    let mut a = app();
    run_to(&mut a, 3.0);
    update(&mut a, Action::ToggleCursor);
    update(&mut a, Action::Left);
    insta::assert_snapshot!(text(&render(&a, &theme(ColorMode::TrueColor), 120, 40)));
}

#[test]
fn the_presets_run_is_the_preset_as_read_not_its_set_values() {
    // `tui case1-m2-3 --set plant.m2=6`: `B` pins the preset's own m2 = 3 run, so the live
    // m2 = 6 run is compared against the preset, not against itself.
    let origin = armlab::preset::parse(CASE).unwrap();
    let mut set = origin.clone();
    set.plant.m2 = 6.0;
    let config = Config {
        export_dir: std::env::temp_dir().join("armlab-tui-reference-unused"),
        preset_dir: None,
        version: "test",
        recording: false,
    };
    let mut a = App::with_origin(
        set,
        Some(origin.clone()),
        "case1-m2-3",
        "case1-m2-3",
        config,
    );
    update(&mut a, Action::PinReference { preset: true });
    let mut lab = armlab::sim::Lab::new(origin);
    while lab.step().is_some() {}
    let r = a.reference().expect("pinned");
    for k in [FF, CT] {
        let want = lab.measures(k);
        let got = r.measures.get(k).expect("a controller of the preset");
        assert_eq!(format!("{got:?}"), format!("{want:?}"), "{k:?}");
    }
    run_to(&mut a, 30.0);
    let live = a.lab().measures(FF);
    let r = a.reference().unwrap().measures.get(FF).unwrap();
    assert_ne!(live[1].msat, r[1].msat, "m2 = 6 is not m2 = 3");
}

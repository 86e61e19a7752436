//! The workbench an engineer tunes with (issue 9), through `update()` and the rendered buffer:
//! errors on their own scales, scroll-back and zoom, the learning in the FNN panel, the
//! compensator switch, no number cut at any size, honest live measures, typed values, nothing
//! lost by accident, focus that means something.

use crate::screen::{colour, render, run_to, text};
use armlab::app::{Action, App, Config, ErrorView, Overlay, Panel};
use armlab::fmt;
use armlab::sim::ControllerKind::{self, ComputedTorque as CT, FuzzyFnn as FF};
use armlab::ui::theme::{ColorMode, Theme};
use ratatui::buffer::Buffer;
use ratatui::symbols::Marker;

const CASE: &str = include_str!("../tui_fixture/case1-m2-3.toml");

fn update(app: &mut App, a: Action) {
    armlab::tui::update_and_perform(app, a);
}

fn config() -> Config {
    Config {
        export_dir: std::env::temp_dir().join("armlab-tui-workbench-unused"),
        preset_dir: None,
        version: "test",
        recording: false,
    }
}

fn app_on(text: &str, stem: &str, kinds: Option<&[ControllerKind]>) -> App {
    let mut scn = armlab::preset::parse(text).unwrap();
    if let Some(k) = kinds {
        scn.lab.controllers = k.to_vec();
    }
    App::new(scn, stem, stem, config())
}

fn app() -> App {
    app_on(CASE, "case1-m2-3", None)
}

fn builtin(stem: &str, kinds: Option<&[ControllerKind]>) -> App {
    app_on(armlab::preset::builtin(stem).unwrap(), stem, kinds)
}

/// The rows (y) of the block whose title contains `title`: from its top border to its bottom.
fn block_rows(buf: &Buffer, title: &str) -> std::ops::Range<u16> {
    let t = text(buf);
    let lines: Vec<&str> = t.lines().collect();
    let top = lines
        .iter()
        .position(|l| l.contains(title))
        .unwrap_or_else(|| panic!("no block {title}:\n{t}"));
    let col = lines[top].find('┌').unwrap_or(0);
    let bottom = (top + 1..lines.len())
        .find(|&y| lines[y].get(col..).is_some_and(|r| r.starts_with('└')))
        .unwrap_or(lines.len() - 1);
    top as u16..bottom as u16 + 1
}

#[test]
fn fuzzy_fnn_error_spans_rows_of_its_own_at_120x40_after_20_s() {
    let mut a = app();
    run_to(&mut a, 20.0);
    assert_eq!(a.view.error_view, ErrorView::Own);
    let theme = colour();
    let buf = render(&a, &theme, 120, 40);
    let rows = block_rows(&buf, "Joint 1 ●");
    let ff = theme.series(FF).fg.unwrap();
    let mut ys: Vec<u16> = Vec::new();
    for y in rows {
        for x in 0..70 {
            let c = &buf[(x, y)];
            let braille = c
                .symbol()
                .chars()
                .next()
                .is_some_and(|ch| ('\u{2801}'..='\u{28ff}').contains(&ch));
            if braille && c.fg == ff && !ys.contains(&y) {
                ys.push(y);
            }
        }
    }
    assert!(ys.len() >= 3, "fuzzy + FNN's trace spans {} rows", ys.len());
    // The ratio readout names the factor.
    let t = text(&buf);
    assert!(t.contains("CT/FF 101×") || t.contains("CT/FF 1"), "{t}");
    let ratio = t.split("CT/FF ").nth(1).unwrap().split('×').next().unwrap();
    let r: f64 = ratio.trim().parse().unwrap();
    assert!((50.0..200.0).contains(&r), "{r}");
}

#[test]
fn three_views_and_fitted_ranges() {
    let mut a = app();
    run_to(&mut a, 20.0);
    let mut seen = Vec::new();
    for _ in 0..3 {
        seen.push(a.view.error_view);
        let t = text(&render(&a, &colour(), 120, 40));
        let name = match a.view.error_view {
            ErrorView::Own => "own scales",
            ErrorView::Shared => "one scale",
            ErrorView::Log => "log10 |e|",
        };
        assert!(t.contains(name), "{name}:\n{t}");
        update(&mut a, Action::CycleErrorView);
    }
    assert_eq!(seen, [ErrorView::Own, ErrorView::Shared, ErrorView::Log]);
    assert_eq!(a.view.error_view, ErrorView::Own);
    // Computed torque's joint-1 error runs offset from zero (its model is wrong): its own
    // strip's labels are not ±the same value.
    let t = text(&render(&a, &colour(), 120, 40));
    let ct_strip: Vec<&str> = t
        .lines()
        .skip_while(|l| !l.contains("Joint 1 ●"))
        .skip_while(|l| !l.contains("computed torque"))
        .take(4)
        .collect();
    let labels: Vec<f64> = ct_strip
        .iter()
        .filter_map(|l| l.split('│').nth(1))
        .filter_map(|s| s.trim().parse::<f64>().ok())
        .collect();
    assert!(labels.len() >= 2, "{ct_strip:?}");
    assert!(
        (labels[0] + labels[labels.len() - 1]).abs() > 1e-4,
        "{labels:?}"
    );
}

#[test]
fn scroll_back_reaches_the_transient_after_the_run() {
    let mut a = app();
    update(
        &mut a,
        Action::Tick {
            dt_wall_s: 1.0,
            max_steps: u64::MAX,
        },
    );
    // Running: ←/→ say how to scroll instead.
    update(&mut a, Action::Left);
    assert!(a.view.pan_end_s.is_none());
    assert!(a.view.status.as_ref().unwrap().text.contains("paused"));
    run_to(&mut a, 30.0);
    assert!(a.lab().finished());
    // The window ends at the last sample (t = 29.99 s: one every 10 ms).
    let (t0, t1) = a.window();
    assert!(
        (t1 - 29.99).abs() < 1e-9 && (t1 - t0 - 10.0).abs() < 1e-9,
        "{t0} {t1}"
    );
    for _ in 0..20 {
        update(&mut a, Action::Left);
    }
    let (t0, t1) = a.window();
    assert_eq!(
        t0, 0.0,
        "back to the start: the transient where ts is decided"
    );
    assert!((t1 - 10.0).abs() < 1e-9);
    // Zoom in to 1 s and look at the opening transient.
    for _ in 0..6 {
        update(&mut a, Action::ZoomIn);
    }
    assert_eq!(a.view.window_s, 1.0);
    let t = text(&render(&a, &colour(), 120, 40));
    assert!(t.contains("◀ back"), "{t}");
    // Zoom out to the whole run.
    for _ in 0..10 {
        update(&mut a, Action::ZoomOut);
    }
    assert_eq!(a.view.window_s, 30.0);
    assert_eq!(a.window(), (0.0, 30.0));
    // Forward again follows the run.
    for _ in 0..40 {
        update(&mut a, Action::Right);
    }
    assert!(a.view.pan_end_s.is_none());
}

#[test]
fn the_fnn_panel_shows_weights_signals_and_both_memberships_in_every_colour_mode() {
    let mut a = app();
    run_to(&mut a, 14.0);
    a.view.focus = Panel::Fnn;
    for mode in [
        ColorMode::Mono,
        ColorMode::Ansi16,
        ColorMode::Indexed256,
        ColorMode::TrueColor,
    ] {
        let theme = Theme::new(mode, Marker::Braille);
        for (w, h) in [(120, 40), (80, 24)] {
            let buf = render(&a, &theme, w, h);
            let t = text(&buf);
            let rows = block_rows(&buf, "▶ FNN");
            let panel: String = t
                .lines()
                .skip(rows.start as usize)
                .take(rows.len())
                .collect::<Vec<_>>()
                .join("\n");
            for want in [
                "w, firing",
                "max ",
                "min ",
                "τfn rad",
                "log|L|",
                "RMS/",
                "now",
                "t=0",
            ] {
                assert!(panel.contains(want), "{mode:?} {w}x{h}: {want}\n{panel}");
            }
            // Current memberships in Braille, t = 0's as dots: both drawn.
            assert!(panel.contains('•'), "{mode:?} {w}x{h}\n{panel}");
            assert!(
                panel
                    .chars()
                    .any(|c| ('\u{2801}'..='\u{28ff}').contains(&c)),
                "{mode:?} {w}x{h}"
            );
        }
    }
    // The x axis: the inputs visited, or with x the whole range.
    let narrow = text(&render(&a, &colour(), 120, 40));
    update(&mut a, Action::ToggleFnnRange);
    let wide = text(&render(&a, &colour(), 120, 40));
    assert!(narrow.contains("0.7·em (visited)") && wide.contains("0.7·em (all)"));
    // First against latest period, with the factor.
    let t = text(&render(&a, &colour(), 120, 40));
    assert!(
        t.contains("#1") && t.contains("→") && t.contains("×"),
        "{t}"
    );
}

#[test]
fn the_period_comes_from_the_trajectory() {
    let mut a = app();
    assert!((a.periods().period_s() - std::f64::consts::TAU).abs() < 1e-12);
    let mut scn = armlab::preset::parse(CASE).unwrap();
    scn.trajectory.omega_rad_s = [2.0, 2.0];
    a = App::new(scn, "x", "x", config());
    assert!((a.periods().period_s() - std::f64::consts::PI).abs() < 1e-12);
}

/// One period for every part: at ω = [2, 1] the reference repeats after 2π s (joint 1 twice),
/// and the workbench's RMS per period, the figures' learning curve and the trajectory agree.
#[test]
fn the_workbench_the_figures_and_the_trajectory_share_one_period() {
    let mut scn = armlab::preset::parse(CASE).unwrap();
    scn.trajectory.omega_rad_s = [2.0, 1.0];
    scn.sim.duration_s = 14.0;
    let period = scn.trajectory.period_s();
    assert!((period - std::f64::consts::TAU).abs() < 1e-12, "{period}");
    let a = App::new(scn.clone(), "x", "x", config());
    assert_eq!(a.periods().period_s(), period);
    let fig = armlab::figures::FigureData::from_lab_run(&scn, "x");
    assert_eq!(fig.period_s(), period);
    let curve = &fig.controllers[0].rms_per_period[0];
    assert!((curve[0].0 - period).abs() < 1e-9, "{curve:?}");
    assert!((curve[1].0 - 2.0 * period).abs() < 1e-9, "{curve:?}");
}

#[test]
fn the_compensator_switches_off_and_on_mid_run() {
    let mut a = app();
    run_to(&mut a, 5.0);
    assert!(!a.tuned());
    update(&mut a, Action::ToggleCompensator);
    assert!(!a.lab().scenario().ctl.fnn.enabled);
    assert!(a.tuned(), "the run counts as tuned");
    let t = text(&render(&a, &colour(), 120, 40));
    assert!(t.contains("FNN off") && t.contains("OFF (f)"), "{t}");
    a.advance(100);
    let step = a.lab().last_step().unwrap();
    let ff = step.get(FF).unwrap();
    assert_eq!(ff.signals[3], [0.0, 0.0], "τfn = 0 while off");
    update(&mut a, Action::ToggleCompensator);
    assert!(a.lab().scenario().ctl.fnn.enabled);
    a.advance(100);
    assert_ne!(
        a.lab().last_step().unwrap().get(FF).unwrap().signals[3],
        [0.0, 0.0]
    );
    assert_eq!(a.changes().len(), 2);
}

/// Every measure the measures panel shows: (text of the value, whether it is pending).
fn measures_text(a: &App) -> Vec<String> {
    let theme = Theme::new(ColorMode::Mono, Marker::Braille);
    let view = armlab::ui::View::new(a, &theme);
    let mut out = Vec::new();
    for kind in a.lab().kinds() {
        let m = a.lab().measures(kind);
        let c = a.lab().clamped_steps(kind);
        for j in 0..2 {
            let settling = view.is_settling(kind, j);
            for (v, k, steady) in [
                (m[j].msse, 1e4, true),
                (m[j].mse, 1e3, false),
                (m[j].msat, 1.0, false),
                (m[j].ts, 1.0, true),
            ] {
                if let Some(v) = v
                    && !(steady && settling)
                {
                    out.push(fmt::sig3(v * k));
                }
            }
            out.push(c[j].to_string());
        }
    }
    out
}

/// True when `want` appears in `hay` as a whole token (not part of a longer number).
fn whole(hay: &str, want: &str) -> bool {
    hay.match_indices(want).any(|(i, _)| {
        let before = hay[..i].chars().next_back();
        let after = hay[i + want.len()..].chars().next();
        let num = |c: Option<char>| c.is_some_and(|c| c.is_ascii_digit() || c == '.');
        !num(before) && !num(after)
    })
}

#[test]
fn no_measure_is_ever_cut_at_any_size() {
    let mut cases = Vec::new();
    for kinds in [None, Some(ControllerKind::ALL)] {
        let mut mid = builtin("case1-m2-7", kinds);
        run_to(&mut mid, 15.0);
        cases.push(("mid-run", mid));
        let mut end = builtin("case1-m2-7", kinds);
        run_to(&mut end, 30.0);
        cases.push(("finished", end));
    }
    for (state, mut a) in cases {
        a.view.focus = Panel::Metrics;
        let want = measures_text(&a);
        assert!(want.len() >= 10);
        for w in [60u16, 80, 100, 120, 160, 200] {
            for h in [20u16, 24, 30, 40, 50, 60] {
                for mode in [ColorMode::Mono, ColorMode::TrueColor] {
                    let buf = render(&a, &Theme::new(mode, Marker::Braille), w, h);
                    let t = text(&buf);
                    let rows = block_rows(&buf, "Measures so far");
                    let panel: String = t
                        .lines()
                        .skip(rows.start as usize)
                        .take(rows.len())
                        .collect::<Vec<_>>()
                        .join("\n");
                    for v in &want {
                        assert!(
                            whole(&panel, v),
                            "{state} {w}x{h} {mode:?}: {v} missing or cut\n{panel}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn live_msse_waits_for_a_steady_window_and_ends_equal_to_the_headless_run() {
    let mut a = app();
    run_to(&mut a, 10.4);
    let theme = colour();
    let view = armlab::ui::View::new(&a, &theme);
    assert!(view.is_settling(FF, 0) && view.is_settling(CT, 0));
    a.view.focus = Panel::Metrics;
    let t = text(&render(&a, &colour(), 120, 40));
    assert!(t.contains("settling"), "{t}");
    run_to(&mut a, 30.0);
    let view = armlab::ui::View::new(&a, &theme);
    assert!(!view.is_settling(FF, 0) && !view.is_settling(CT, 1));
    let mut lab = armlab::sim::Lab::new(armlab::preset::parse(CASE).unwrap());
    lab.run_to_end(|_| {});
    for k in [FF, CT] {
        assert_eq!(a.lab().measures(k), lab.measures(k));
    }
}

#[test]
fn a_tuned_plant_hides_the_papers_case_and_says_so() {
    let mut a = app();
    run_to(&mut a, 1.0);
    update(&mut a, Action::FocusTuning);
    for _ in 0..a.tunables().len() {
        if a.tunable().path() == "plant.m2" {
            break;
        }
        update(&mut a, Action::Down);
    }
    update(&mut a, Action::Confirm);
    assert!(matches!(a.view.overlay, Overlay::Input { .. }));
    for _ in 0..10 {
        update(&mut a, Action::TextBackspace);
    }
    update(&mut a, Action::TextKey('6'));
    update(&mut a, Action::Confirm);
    assert_eq!(a.lab().scenario().plant.m2, 6.0);
    assert_eq!(a.view.overlay, Overlay::None);
    let t = text(&render(&a, &colour(), 120, 40));
    assert!(t.contains("✎ plant.m2 6 (preset 3)"), "{t}");
    assert!(
        t.contains("paper hidden: plant.m2 6 (preset 3) is not the paper's case"),
        "{t}"
    );
    assert!(
        !t.contains("(80.00)"),
        "the paper's values are hidden:\n{t}"
    );
}

#[test]
fn typed_values_are_validated_and_located() {
    let mut a = app();
    update(&mut a, Action::FocusTuning);
    update(&mut a, Action::Confirm);
    let Overlay::Input { key, .. } = &a.view.overlay else {
        panic!("no input line");
    };
    assert_eq!(key.path(), "fuzzy.ge");
    for _ in 0..10 {
        update(&mut a, Action::TextBackspace);
    }
    for c in "-3".chars() {
        update(&mut a, Action::TextKey(c));
    }
    update(&mut a, Action::Confirm);
    let st = a.view.status.clone().unwrap();
    assert!(
        st.error && st.text.starts_with("fuzzy.ge refused") && st.text.contains("allowed: > 0"),
        "{}",
        st.text
    );
    assert!(
        matches!(a.view.overlay, Overlay::Input { .. }),
        "stays open to fix"
    );
    for _ in 0..2 {
        update(&mut a, Action::TextBackspace);
    }
    for c in "x1".chars() {
        update(&mut a, Action::TextKey(c));
    }
    update(&mut a, Action::Confirm);
    assert!(
        a.view
            .status
            .as_ref()
            .unwrap()
            .text
            .contains("expected a number")
    );
    update(&mut a, Action::Back);
    assert_eq!(a.view.overlay, Overlay::None);
    assert_eq!(a.lab().scenario().ctl.fuzzy.ge, a.preset().ctl.fuzzy.ge);
    // An exact value goes in exactly.
    update(&mut a, Action::Confirm);
    for _ in 0..10 {
        update(&mut a, Action::TextBackspace);
    }
    for c in "47.125".chars() {
        update(&mut a, Action::TextKey(c));
    }
    update(&mut a, Action::Confirm);
    assert_eq!(a.lab().scenario().ctl.fuzzy.ge, 47.125);
}

#[test]
fn nothing_is_lost_by_accident() {
    for leave in [Action::Quit, Action::Back, Action::Interrupt] {
        let mut a = app();
        update(&mut a, Action::FocusTuning);
        update(&mut a, Action::Right);
        assert!(a.unsaved());
        update(&mut a, leave.clone());
        assert!(!a.quit, "{leave:?} asks first");
        assert!(matches!(a.view.overlay, Overlay::Leave { .. }));
        // Keys act on the dialog only.
        update(&mut a, Action::Reset);
        update(&mut a, Action::TogglePause);
        assert!(!a.paused() && matches!(a.view.overlay, Overlay::Leave { .. }));
        update(&mut a, Action::Back);
        assert!(!a.quit && a.view.overlay == Overlay::None && a.unsaved());
        update(&mut a, leave);
        update(&mut a, Action::DiscardAndLeave);
        assert!(a.quit);
    }
    // A second Ctrl-C quits at once.
    let mut a = app();
    update(&mut a, Action::FocusTuning);
    update(&mut a, Action::Right);
    update(&mut a, Action::Interrupt);
    update(&mut a, Action::Interrupt);
    assert!(a.quit);
    // Without tuning, nothing to ask.
    let mut a = app();
    update(&mut a, Action::Quit);
    assert!(a.quit);
    // Saving answers the question and then quits; after a save, quitting does not ask.
    let dir = tempfile::tempdir().unwrap();
    let mut a = app();
    a.config.preset_dir = Some(dir.path().join("presets"));
    update(&mut a, Action::FocusTuning);
    update(&mut a, Action::Right);
    update(&mut a, Action::Quit);
    update(&mut a, Action::SaveAndLeave);
    assert!(a.quit);
    assert!(dir.path().join("presets/case1-m2-3-tuned.toml").is_file());
}

#[test]
fn saved_presets_never_clobber_and_run_from_t_0() {
    let dir = tempfile::tempdir().unwrap();
    let presets = dir.path().join("presets");
    let mut a = app();
    a.config.preset_dir = Some(presets.clone());
    run_to(&mut a, 2.0);
    update(&mut a, Action::FocusTuning);
    update(&mut a, Action::Right);
    update(&mut a, Action::ToggleCompensator);
    update(&mut a, Action::Save);
    update(&mut a, Action::Save);
    let first = presets.join("case1-m2-3-tuned.toml");
    let second = presets.join("case1-m2-3-tuned-2.toml");
    assert!(first.is_file() && second.is_file());
    assert!(
        a.view
            .status
            .as_ref()
            .unwrap()
            .text
            .contains("case1-m2-3-tuned-2.toml")
    );
    let text = std::fs::read_to_string(&first).unwrap();
    assert!(text.starts_with("# armlab preset, saved from the workbench\n# origin: case1-m2-3\n"));
    assert!(text.contains("#   fuzzy.ge: 45 -> 49.5\n"), "{text}");
    assert!(text.contains("#   fnn.enabled: true -> false"), "{text}");
    assert!(!a.unsaved());
    // The file is a preset: it loads, with the tuned values.
    let l = armlab::preset::load(first.to_str().unwrap()).unwrap();
    assert_eq!(l.scenario.ctl.fuzzy.ge, a.lab().scenario().ctl.fuzzy.ge);
    assert!(!l.scenario.ctl.fnn.enabled);
    // No temporary file stays.
    let names: Vec<_> = std::fs::read_dir(&presets)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn the_footer_shows_the_focused_panels_keys_and_z_zooms() {
    let mut a = app();
    let footer = |a: &App| {
        let t = text(&render(a, &colour(), 120, 40));
        t.lines().last().unwrap().to_string()
    };
    assert!(footer(&a).contains("v view"));
    update(&mut a, Action::FocusTuning);
    let f = footer(&a);
    assert!(
        f.contains("Enter type") && f.contains("u preset value") && !f.contains("v view"),
        "{f}"
    );
    a.view.focus = Panel::Fnn;
    assert!(footer(&a).contains("i input"));
    // z: the focused panel alone.
    update(&mut a, Action::ZoomPanel);
    let t = text(&render(&a, &colour(), 120, 40));
    assert!(
        t.contains("FNN · joint 1") && !t.contains("Measures so far"),
        "{t}"
    );
    update(&mut a, Action::ZoomPanel);
    let t = text(&render(&a, &colour(), 120, 40));
    assert!(t.contains("Measures so far"));
}

#[test]
fn finished_case1_m2_7_snapshots() {
    let mut a = builtin("case1-m2-7", None);
    run_to(&mut a, 30.0);
    let mono = Theme::new(ColorMode::Mono, Marker::Braille);
    insta::assert_snapshot!(
        "finished_case1_m2_7_120x40",
        text(&render(&a, &mono, 120, 40))
    );
    insta::assert_snapshot!(
        "finished_case1_m2_7_80x24",
        text(&render(&a, &mono, 80, 24))
    );
    a.view.focus = Panel::Metrics;
    insta::assert_snapshot!(
        "finished_case1_m2_7_80x24_metrics",
        text(&render(&a, &mono, 80, 24))
    );
}

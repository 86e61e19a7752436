//! The settling gate of the live measures (issue 20, item 3): walked step by step through the
//! real workbench, msse, ts and the CT/FF ratio never go back to `…` once shown, and the gate
//! the issue saw flicker (the window against the window without its first period, 3.72 s
//! shorter than a period) does flicker on the same accumulators, so the walk can tell.

use armlab::app::{Action, App, Config};
use armlab::sim::ControllerKind;
use armlab::ui::{ColorMode, Theme, View};

fn app(stem: &str, set: &str) -> App {
    let mut scn = armlab::preset::parse(armlab::preset::builtin(stem).unwrap()).unwrap();
    if !set.is_empty() {
        armlab::schema::Override::parse(set)
            .unwrap()
            .apply(&mut scn)
            .unwrap();
    }
    let config = Config {
        preset_dir: None,
        version: "test",
        ..Config::default()
    };
    App::new(scn, stem, stem, config)
}

/// What the live measures show of `kind`'s joint `j`: msse, ts, and (for joint j) the ratio.
fn shown(view: &View, kind: ControllerKind, j: usize) -> [String; 2] {
    let m = view.measures_of(kind)[j];
    [view.steady(kind, j, m.msse), view.steady(kind, j, m.ts)]
}

/// The gate before issue 20: the window's maximum against the window without its first
/// period (at most half the window), at this step alone.
fn old_gate_settling(app: &App, kind: ControllerKind, j: usize) -> bool {
    let lab = app.lab();
    let scn = lab.scenario();
    let dt = scn.sim.dt_s;
    let n = lab.steps_taken();
    let w = (scn.measures.steady_window_s / dt).round() as u64;
    if n < w {
        return true;
    }
    let p = ((scn.trajectory.period_s() / dt).round() as u64).min(w / 2);
    let acc = lab.run(kind).unwrap().accumulator(j);
    match (acc.suffix_max(n - w), acc.suffix_max(n - w + p)) {
        (Some(all), Some(rest)) => all > scn.measures.band_msse.max(1.0) * rest,
        _ => true,
    }
}

/// Walks the whole run one step (1 ms) at a time; returns, per controller and joint, the time
/// its values were released, and the times the old gate went back to settling after it had
/// released them.
fn walk(mut app: App) -> (Vec<(ControllerKind, usize, f64)>, Vec<f64>) {
    let theme = Theme::new(ColorMode::Mono, ratatui::symbols::Marker::Braille);
    let kinds: Vec<ControllerKind> = app.lab().kinds().collect();
    let mut released = Vec::new();
    let mut was_shown = vec![[false; 2]; kinds.len()];
    let mut ratio_shown = [false; 2];
    let mut old_released = vec![[false; 2]; kinds.len()];
    let mut old_back = Vec::new();
    while !app.lab().finished() {
        armlab::tui::update_and_perform(&mut app, Action::Step { ms: 1 });
        let t = app.lab().steps_taken() as f64 * app.lab().scenario().sim.dt_s;
        let view = View::new(&app, &theme);
        for (i, &kind) in kinds.iter().enumerate() {
            for j in 0..2 {
                let cells = shown(&view, kind, j);
                let settling = cells.iter().any(|c| c == "…");
                if was_shown[i][j] {
                    assert!(
                        !settling,
                        "{kind:?} j{j}: back to … at t = {t} s: {cells:?}"
                    );
                } else if !settling {
                    was_shown[i][j] = true;
                    released.push((kind, j, t));
                }
                let old = old_gate_settling(&app, kind, j);
                if old && old_released[i][j] {
                    old_back.push(t);
                }
                old_released[i][j] |= !old;
            }
        }
        for j in 0..2 {
            let r = view.ratio(j).is_some();
            assert!(!ratio_shown[j] || r, "ratio j{j}: back to … at t = {t} s");
            ratio_shown[j] |= r;
        }
    }
    // Every ratio was shown by the end (and, as asserted above, never hidden again).
    assert_eq!(ratio_shown, [true; 2], "the CT/FF ratio was shown");
    (released, old_back)
}

#[test]
fn once_shown_msse_and_ts_stay_shown_step_by_step() {
    let (released, old_back) = walk(app("case1-m2-3", ""));
    // Every joint of both controllers is released before the end, after the first window.
    assert_eq!(released.len(), 4, "{released:?}");
    for (kind, j, t) in &released {
        assert!((10.0..30.0).contains(t), "{kind:?} j{j} released at {t} s");
    }
    eprintln!("released: {released:?}");
    // The old gate, on the same run, went back to settling after releasing (the issue saw it
    // at t = 14, 17.5, 20, 24, 26.5, 29.99 s).
    assert!(!old_back.is_empty(), "the old gate did not flicker here");
    eprintln!(
        "old gate back to … {} times, first at {} s",
        old_back.len(),
        old_back[0]
    );
}

#[test]
fn with_every_controller_no_value_goes_back_to_settling() {
    let set = "lab.controllers=[fuzzy_fnn,computed_torque,fuzzy,pid,smc]";
    let (released, _) = walk(app("case2-b100", set));
    eprintln!("released: {released:?}");
    assert!(!released.is_empty());
}

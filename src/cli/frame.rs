//! `armlab frame PRESET`: the workbench as it looks, paused, at simulated time T, printed as
//! plain text or with ANSI colours, drawn by the same `ui` the workbench draws with.

use clap::ValueEnum as _;

use super::args::{ColorArg, FrameArgs, FrameView, PanelArg};
use super::load::load;
use super::out::{Exit, Failed, emit};
use crate::preset;

/// Parses `WxH` within 60x20 … 400x200.
pub fn parse_size(s: &str) -> Result<(u16, u16), String> {
    let bad = || format!("--size {s}: expected WxH, e.g. 120x40 (60x20 … 400x200)");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u16, u16) = (
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    );
    if !(60..=400).contains(&w) || !(20..=200).contains(&h) {
        return Err(bad());
    }
    Ok((w, h))
}

/// `armlab frame`.
pub fn frame(a: &FrameArgs) -> Result<Exit, Failed> {
    let (w, h) = parse_size(&a.size)?;
    let loaded = load(&a.preset, &a.set)?;
    let duration = loaded.scenario.sim.duration_s;
    let at = a.at;
    if !at.is_finite() || at < 0.0 || at > duration {
        return Err(Failed::Input(format!(
            "--at {}: outside the run (0 … {} s)",
            crate::fmt::num(at),
            crate::fmt::num(duration)
        )));
    }
    check_focus(&loaded, a.focus)?;
    let view = FrameView {
        w,
        h,
        color: a.color,
        focus: a.focus,
        joint: usize::from(a.joint.clamp(1, 2)) - 1,
    };
    let reference = match &a.reference {
        Some(r) => Some(reference_run(r, &a.reference_set, at)?),
        None => None,
    };
    let text = render_frame_with(&loaded, at, view, reference);
    Ok(emit(&text, Exit::Success))
}

/// `--reference PRESET` with its `--reference-set` overrides, run from t = 0 to `at` (or to its
/// own end, when shorter) by the workbench's engine. A bad preset or override is named with
/// the flag it came from.
fn reference_run(
    preset: &str,
    set: &[String],
    at: f64,
) -> Result<crate::app::reference::ReferenceRun, Failed> {
    let loaded = load(preset, set).map_err(|e| {
        let e = e.replace("--set ", "--reference-set ");
        Failed::Input(format!("--reference {preset}: {e}"))
    })?;
    let until = at.min(loaded.scenario.sim.duration_s);
    let with = if set.is_empty() {
        String::new()
    } else {
        format!(" with {}", set.join(", "))
    };
    let label = format!("{}{with} at t = {until:.1} s", loaded.stem);
    let label = crate::fmt::printable(&label).into_owned();
    Ok(crate::app::reference::ReferenceRun::run(
        label,
        loaded.scenario,
        until,
    ))
}

/// The name `--focus` gives a panel choice.
fn focus_name(p: PanelArg) -> String {
    p.to_possible_value()
        .map_or_else(String::new, |v| v.get_name().to_string())
}

/// Refuses a panel this controller set does not have (no rule surface without a fuzzy
/// controller, no FNN panel without fuzzy + FNN), as the workbench's Tab offers them.
fn check_focus(loaded: &preset::Loaded, focus: PanelArg) -> Result<(), Failed> {
    let panels = crate::app::panels_of(&loaded.scenario.lab.controllers);
    if panels.contains(&focus.panel()) {
        return Ok(());
    }
    let have: Vec<String> = panels
        .iter()
        .filter_map(|p| {
            PanelArg::value_variants()
                .iter()
                .find(|a| a.panel() == *p)
                .and_then(|a| a.to_possible_value())
                .map(|v| v.get_name().to_string())
        })
        .collect();
    let controllers: Vec<&str> = loaded
        .scenario
        .lab
        .controllers
        .iter()
        .map(|k| k.key())
        .collect();
    Err(Failed::Input(format!(
        "--focus {}: this run has no such panel (its controllers: {}; panels: {})",
        focus_name(focus),
        controllers.join(", "),
        have.join(", ")
    )))
}

/// The workbench on `loaded`, paused at simulated time `at`, drawn as `view` says: plain lines
/// for [`ColorArg::None`], otherwise ANSI SGR escapes from the same buffer.
pub fn render_frame(loaded: &preset::Loaded, at: f64, view: FrameView) -> String {
    render_frame_with(loaded, at, view, None)
}

/// [`render_frame`] with `reference` pinned (`--reference`).
pub fn render_frame_with(
    loaded: &preset::Loaded,
    at: f64,
    view: FrameView,
    reference: Option<crate::app::reference::ReferenceRun>,
) -> String {
    let FrameView {
        w,
        h,
        color,
        focus,
        joint,
    } = view;
    use crate::app::{App, Config};
    use crate::ui::{self, Cache, ColorMode, Theme};
    let mut app = App::open(loaded.clone(), Config::default());
    let n = (at / loaded.scenario.sim.dt_s).round() as u64;
    app.set_paused(true);
    app.view.focus = focus.panel();
    app.view.joint = joint;
    app.advance(n);
    if let Some(r) = reference {
        app.pin_reference(r);
    }
    let mode = match color {
        ColorArg::None => ColorMode::Mono,
        ColorArg::Ansi16 => ColorMode::Ansi16,
        ColorArg::Indexed256 => ColorMode::Indexed256,
        ColorArg::Truecolor => ColorMode::TrueColor,
    };
    let theme = Theme::new(mode, ratatui::symbols::Marker::Braille);
    let area = ratatui::layout::Rect::new(0, 0, w, h);
    let mut buf = ratatui::buffer::Buffer::empty(area);
    ui::render(&app, &theme, &mut Cache::default(), area, &mut buf);
    if color == ColorArg::None {
        crate::ui::ansi::plain(&buf)
    } else {
        crate::ui::ansi::sgr(&buf)
    }
}

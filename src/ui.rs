//! Pure rendering: an `&App` (through a per-frame [`View`]) into a [`Buffer`]. Nothing here
//! mutates the simulation or touches the terminal; [`Cache`] holds only reusable drawing buffers.
//!
//! The full layout (≥ 120×40):
//!
//! ```text
//! ┌ header: armlab · preset · t / T · speed · state · steps · tuned mark ──────────────────┐
//! │ [divergence banner, when a controller diverged]                                        │
//! │ ┌ joint 1 error ──────────────┐ ┌ rule surface τf(em, ėm) ┐                             │
//! │ ├ joint 2 error ──────────────┤ │  heatmap + points       │                             │
//! │ ├ torque (selected joint) ────┤ ├ FNN memberships ────────┤                             │
//! │ └─────────────────────────────┘ └─────────────────────────┘                             │
//! │ ┌ metrics (live | paper) ─────────────────┐ ┌ tuning ──────┐                            │
//! │ status line                                                                            │
//! │ footer: main keys                                                                      │
//! ```
//!
//! The compact layout (≥ 60×20): header, [banner], one tab per panel, a three-line summary of
//! every panel's key numbers, the focused panel, status, footer. Below 60×20: a notice.

pub mod ansi;
pub mod cursor;
pub mod fit;
pub mod heatmap;
pub mod map;
pub mod measures;
pub mod overlay;
pub mod plots;
pub mod reference;
pub mod rules;
pub mod text;
pub mod theme;

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Tabs, Widget};

use crate::app::{App, Overlay, Panel};
use crate::sim::metrics::JointMeasures;
use crate::sim::{ByController, ControllerKind};
pub use theme::{ColorMode, Theme};

/// The smallest usable terminal.
pub const MIN_SIZE: (u16, u16) = (60, 20);
/// From this size on, every panel is shown at once.
pub const FULL_SIZE: (u16, u16) = (120, 40);

/// What one frame shows, computed once per frame from the app.
pub struct View<'a> {
    /// The app.
    pub app: &'a App,
    /// The theme.
    pub theme: &'a Theme,
    /// Measures so far, by controller, per joint.
    pub measures: ByController<[JointMeasures; 2]>,
    /// Clamped steps, by controller, per joint.
    pub clamped: ByController<[u64; 2]>,
    /// Whether msse and ts of a controller's joint are still settling (see [`View::settling`]).
    pub settling: ByController<[bool; 2]>,
    /// The controllers the plots show, in display order.
    pub shown: Vec<ControllerKind>,
    /// The plot window [t0, t1] (s).
    pub window: (f64, f64),
    /// The plant and disturbance keys tuned away from the preset ([`App::plant_changes`]):
    /// when any is, the paper's values are not this run's.
    pub plant: Vec<String>,
}

impl<'a> View<'a> {
    /// The view of `app` now.
    pub fn new(app: &'a App, theme: &'a Theme) -> Self {
        let lab = app.lab();
        View {
            app,
            theme,
            measures: ByController::from_kinds(lab.kinds(), |k| lab.measures(k)),
            clamped: ByController::from_kinds(lab.kinds(), |k| lab.clamped_steps(k)),
            settling: ByController::from_kinds(lab.kinds(), |k| {
                [settling(app, k, 0), settling(app, k, 1)]
            }),
            shown: app.shown(),
            window: app.window(),
            plant: app.plant_changes(),
        }
    }

    /// msse or ts as text: `…` while settling, `n/a` when undefined.
    pub fn steady(&self, kind: ControllerKind, j: usize, v: Option<f64>) -> String {
        if self.is_settling(kind, j) && v.is_some() {
            "…".into()
        } else {
            crate::fmt::sci_opt(v)
        }
    }

    /// True while `kind`'s joint `j` is settling: its msse and ts are not shown yet.
    pub fn is_settling(&self, kind: ControllerKind, j: usize) -> bool {
        self.settling.get(kind).is_some_and(|s| s[j.min(1)])
    }

    /// The measures of `kind` (all n/a when it does not run).
    pub fn measures_of(&self, kind: ControllerKind) -> [JointMeasures; 2] {
        self.measures
            .get(kind)
            .copied()
            .unwrap_or([JointMeasures::default(); 2])
    }

    /// The clamp counts of `kind`.
    pub fn clamped_of(&self, kind: ControllerKind) -> [u64; 2] {
        self.clamped.get(kind).copied().unwrap_or([0; 2])
    }

    /// The running-msse ratio of joint `j`, computed torque over fuzzy + FNN, once both are
    /// settled.
    pub fn ratio(&self, j: usize) -> Option<f64> {
        use ControllerKind::{ComputedTorque as CT, FuzzyFnn as FF};
        if self.is_settling(CT, j) || self.is_settling(FF, j) {
            return None;
        }
        let (a, b) = (
            self.measures.get(CT)?[j].msse?,
            self.measures.get(FF)?[j].msse?,
        );
        (b > 0.0).then(|| a / b).filter(|r| r.is_finite())
    }

    /// `kind`'s record of the last step taken: what every readout shows (the history the plots
    /// draw samples every 10 ms, so its last sample can be older). `None` before the first step
    /// and for a stopped controller.
    pub fn now(&self, kind: ControllerKind) -> Option<&crate::sim::StepRecord> {
        self.app.lab().last_step().and_then(|s| s.get(kind))
    }

    /// The controller whose fuzzy inputs the surface and rule panels show: fuzzy + FNN while it
    /// runs, else the fuzzy controller alone; with the slots of its em, ėm and τf signals.
    pub fn fuzzy_source(&self) -> Option<(ControllerKind, [usize; 3])> {
        let lab = self.app.lab();
        // A fuzzy controller still running first: after fuzzy + FNN diverged, fuzzy's.
        let running = |k: ControllerKind| lab.run(k).is_some_and(|r| !r.diverged());
        let order = [ControllerKind::FuzzyFnn, ControllerKind::Fuzzy];
        order
            .into_iter()
            .find(|k| running(*k))
            .or_else(|| order.into_iter().find(|k| lab.has(*k)))
            .and_then(|k| {
                let defs = lab.run(k)?.controller().signals();
                let slot = |key: &str| defs.iter().position(|d| d.key == key);
                Some((k, [slot("em")?, slot("dem")?, slot("tau_f")?]))
            })
    }
}

/// Whether `kind`'s joint `j` is still settling: until the run is finished, its msse (the
/// largest |e| over the steady window [t − W, t]) is shown only once that window is steady,
/// that is, once the window's largest error is not more than `band_msse` (1.1×) above the
/// largest error of the window without its first trajectory period. While the opening
/// transient is still in the window, its maximum sits at the window's start and is far above
/// the rest: the msse would be the transient's, not the steady state's. (Asking for t − W ≥ ts
/// instead would not help: ts, taken against that same window's msse, always lies before it.)
pub fn settling(app: &App, kind: ControllerKind, j: usize) -> bool {
    let lab = app.lab();
    if lab.finished() {
        return false;
    }
    let Some(run) = lab.run(kind) else {
        return false;
    };
    let scn = lab.scenario();
    let dt = scn.sim.dt_s;
    let n = lab.steps_taken();
    let w = (scn.measures.steady_window_s / dt).round() as u64;
    if n < w {
        return true;
    }
    let p = ((scn.trajectory.period_s() / dt).round() as u64).min(w / 2);
    let acc = run.accumulator(j);
    let k0 = n - w;
    match (acc.suffix_max(k0), acc.suffix_max(k0 + p)) {
        (Some(all), Some(rest)) => all > scn.measures.band_msse.max(1.0) * rest,
        _ => true,
    }
}

/// Drawing buffers reused from frame to frame (plot points, the sampled surface).
#[derive(Default)]
pub struct Cache {
    /// Plot point buffers.
    pub plots: plots::PlotCache,
    /// The sampled rule surface.
    pub surface: heatmap::SurfaceCache,
}

/// Renders one whole frame of `app` into `buf`.
pub fn render(app: &App, theme: &Theme, cache: &mut Cache, area: Rect, buf: &mut Buffer) {
    if area.width < MIN_SIZE.0 || area.height < MIN_SIZE.1 {
        overlay::too_small(area, buf);
        return;
    }
    let view = View::new(app, theme);
    let banner = u16::from(app.any_diverged());
    let [header, banner_area, body, status, footer] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Length(banner),
        Constraint::Min(0),
        Constraint::Length(1),
        Constraint::Length(1),
    ])
    .areas(area);
    text::header(&view, header, buf);
    if banner > 0 {
        text::banner(&view, banner_area, buf);
    }
    if app.view.zoomed {
        // The focused panel alone, on the whole body.
        panel(&view, app.view.focus, cache, body, buf);
    } else if area.width >= FULL_SIZE.0 && area.height >= FULL_SIZE.1 {
        full(&view, cache, body, buf);
    } else {
        compact(&view, cache, body, buf);
    }
    text::status(&view, status, buf);
    text::footer(&view, footer, buf);
    match &app.view.overlay {
        Overlay::None => {}
        Overlay::Help { scroll } => {
            // The status line and the footer stay visible under the help.
            let above = Rect {
                height: area.height.saturating_sub(2),
                ..area
            };
            overlay::help(&view, *scroll, above, buf)
        }
        Overlay::Picker { entries, cursor } => overlay::picker(&view, entries, *cursor, area, buf),
        Overlay::Controllers { cursor } => overlay::controllers(&view, *cursor, area, buf),
        Overlay::Input { key, text } => overlay::input(&view, key, text, area, buf),
        Overlay::Leave { then } => overlay::leave(&view, then, area, buf),
        Overlay::Map => {
            if let Some((table, state)) = app.sweep() {
                let r = overlay::centred(area, area.width, area.height.saturating_sub(2));
                ratatui::widgets::Clear.render(r, buf);
                map::render(table, state, theme, r, buf);
            }
        }
    }
}

fn full(view: &View, cache: &mut Cache, body: Rect, buf: &mut Buffer) {
    // The measures table: a header, two rows per controller and a note, inside a border.
    let n = view.app.lab().kinds().count() as u16;
    let bottom_h = (2 * n + 4).max(9);
    let [top, bottom] =
        Layout::vertical([Constraint::Min(0), Constraint::Length(bottom_h)]).areas(body);
    let [left, right] =
        Layout::horizontal([Constraint::Percentage(60), Constraint::Percentage(40)]).areas(top);
    errors_column(view, cache, left, buf);
    let panels = view.app.panels();
    // The rule surface and the rule base share a place: the rules while they have focus
    // (Tab moves on to the FNN, which brings the surface back).
    let fuzzy = if view.app.view.focus == Panel::Rules {
        Panel::Rules
    } else {
        Panel::Surface
    };
    match (
        panels.contains(&Panel::Surface),
        panels.contains(&Panel::Fnn),
    ) {
        // The rule base needs the rows of both: it takes the column while it has focus.
        (true, true) if fuzzy == Panel::Rules && right.width < 100 => {
            panel(view, fuzzy, cache, right, buf)
        }
        (true, true) => {
            let [surf, fnn] =
                Layout::vertical([Constraint::Percentage(55), Constraint::Percentage(45)])
                    .areas(right);
            panel(view, fuzzy, cache, surf, buf);
            panel(view, Panel::Fnn, cache, fnn, buf);
        }
        (true, false) => panel(view, fuzzy, cache, right, buf),
        // No fuzzy controller runs: the torques get the room.
        _ => plots::torque_chart(view, &mut cache.plots, false, right, buf),
    }
    let [metrics, tuning] =
        Layout::horizontal([Constraint::Min(0), Constraint::Length(40)]).areas(bottom);
    panel(view, Panel::Metrics, cache, metrics, buf);
    panel(view, Panel::Tuning, cache, tuning, buf);
}

fn errors_column(view: &View, cache: &mut Cache, area: Rect, buf: &mut Buffer) {
    // The errors get the room (each controller a strip of its own); the torque a little less;
    // the time cursor's readout, when it is on, the rows under them.
    let area = cursor::reserve(view, area, buf);
    let [j1, j2, tau] = Layout::vertical([
        Constraint::Ratio(3, 8),
        Constraint::Ratio(3, 8),
        Constraint::Ratio(2, 8),
    ])
    .areas(area);
    let focused = view.app.view.focus == Panel::Errors;
    plots::error_chart(view, &mut cache.plots, 0, focused, j1, buf);
    plots::error_chart(view, &mut cache.plots, 1, focused, j2, buf);
    plots::torque_chart(view, &mut cache.plots, focused, tau, buf);
}

fn panel(view: &View, which: Panel, cache: &mut Cache, area: Rect, buf: &mut Buffer) {
    let focused = view.app.view.focus == which;
    match which {
        Panel::Errors => errors_column(view, cache, area, buf),
        Panel::Surface => heatmap::surface_panel(view, &mut cache.surface, focused, area, buf),
        Panel::Rules => rules::rules_panel(view, focused, area, buf),
        Panel::Fnn => plots::fnn_panel(view, &mut cache.plots, focused, area, buf),
        Panel::Metrics => measures::metrics(view, focused, area, buf),
        Panel::Tuning => text::tuning(view, focused, area, buf),
    }
}

fn compact(view: &View, cache: &mut Cache, body: Rect, buf: &mut Buffer) {
    let [tabs, summary, rest] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Length(3),
        Constraint::Min(0),
    ])
    .areas(body);
    let t = view.theme;
    let panels = view.app.panels();
    let titles = panels.iter().map(|p| p.title());
    let sel = panels
        .iter()
        .position(|&p| p == view.app.view.focus)
        .unwrap_or(0);
    Tabs::new(titles)
        .select(sel)
        .highlight_style(t.selected().patch(t.strong()))
        .divider("│")
        .render(tabs, buf);
    text::summary(view, summary, buf);
    panel(view, view.app.view.focus, cache, rest, buf);
}

/// A bordered block; the focused one is marked by style and a `▶` before its title.
pub fn block<'a>(view: &View, title: Line<'a>, focused: bool) -> Block<'a> {
    let t = view.theme;
    let (style, mark) = if focused {
        (t.focused(), "▶ ")
    } else {
        (t.border(), "")
    };
    let mut spans = vec![Span::styled(mark, style)];
    spans.extend(title.spans);
    Block::default()
        .borders(Borders::ALL)
        .border_style(style)
        .title(Line::from(spans))
        .title_style(Style::new())
}

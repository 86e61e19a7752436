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
//! every panel's key numbers, the focused panel, status, footer. Below 60×20: a notice. From
//! 160 columns the tuning list is a column of the body's height, and where the plots' row is
//! still 160 wide the arm takes a column on its right (below that, the fuzzy column while it
//! has focus). [`layout::areas`] computes every rectangle from the terminal's size; the
//! functions here hand each to its panel.

pub mod ansi;
pub mod arm;
pub mod cursor;
pub mod fit;
pub mod heatmap;
pub mod layout;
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

/// Whether `kind`'s joint `j` is still settling: until the run is finished, its msse and ts
/// wait for the session's [`SettleGate`](crate::app::settle::SettleGate) to release them (the
/// steady window clear of the opening transient, against a full period of the reference), and
/// once released they stay.
pub fn settling(app: &App, kind: ControllerKind, j: usize) -> bool {
    let lab = app.lab();
    !lab.finished() && lab.has(kind) && !app.session().settle().released(kind, j)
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
    let a = layout::areas(area, shape(&view));
    text::header(&view, a.header, buf);
    if a.banner.height > 0 {
        text::banner(&view, a.banner, buf);
    }
    match a.body {
        // The focused panel alone, on the whole body.
        layout::Body::Zoomed(body) => panel(&view, app.view.focus, cache, body, buf),
        layout::Body::Full(f) => full(&view, cache, &f, buf),
        layout::Body::Compact(c) => compact(&view, cache, &c, buf),
    }
    text::status(&view, a.status, buf);
    text::footer(&view, a.footer, buf);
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
        Overlay::Input { key, editor } => overlay::input(&view, key, editor, area, buf),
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

/// What the layout depends on in this frame.
fn shape(view: &View) -> layout::LayoutShape {
    let app = view.app;
    layout::LayoutShape {
        controllers: app.lab().kinds().count(),
        shown: view.shown.len(),
        own: app.view.error_view == crate::app::ErrorView::Own,
        banner: app.any_diverged(),
        zoomed: app.view.zoomed,
    }
}

fn full(view: &View, cache: &mut Cache, f: &layout::Full, buf: &mut Buffer) {
    errors_column(view, cache, f.errors, buf);
    let right = f.right;
    let arm_column = f.arm;
    if let Some(a) = arm_column {
        panel(view, Panel::Arm, cache, a, buf);
    }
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
        // The arm, with no column of its own, takes the fuzzy column while it has focus.
        _ if view.app.view.focus == Panel::Arm && arm_column.is_none() => {
            panel(view, Panel::Arm, cache, right, buf)
        }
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
    panel(view, Panel::Metrics, cache, f.metrics, buf);
    panel(view, Panel::Tuning, cache, f.tuning, buf);
}

fn errors_column(view: &View, cache: &mut Cache, areas: layout::ErrorAreas, buf: &mut Buffer) {
    // The time cursor's readout, when it is on, takes the rows under the charts.
    let whole = areas.joints[0].union(areas.torque);
    let rest = cursor::reserve(view, whole, buf);
    let areas = if rest == whole {
        areas
    } else {
        let own = view.app.view.error_view == crate::app::ErrorView::Own;
        layout::error_areas(rest, view.shown.len(), own)
    };
    let focused = view.app.view.focus == Panel::Errors;
    let [j1, j2] = areas.joints;
    plots::error_chart(view, &mut cache.plots, 0, focused, j1, buf);
    plots::error_chart(view, &mut cache.plots, 1, focused, j2, buf);
    plots::torque_chart(view, &mut cache.plots, focused, areas.torque, buf);
}

fn panel(view: &View, which: Panel, cache: &mut Cache, area: Rect, buf: &mut Buffer) {
    let focused = view.app.view.focus == which;
    match which {
        Panel::Errors => {
            let own = view.app.view.error_view == crate::app::ErrorView::Own;
            let areas = layout::error_areas(area, view.shown.len(), own);
            errors_column(view, cache, areas, buf)
        }
        Panel::Surface => heatmap::surface_panel(view, &mut cache.surface, focused, area, buf),
        Panel::Rules => rules::rules_panel(view, focused, area, buf),
        Panel::Fnn => plots::fnn_panel(view, &mut cache.plots, focused, area, buf),
        Panel::Metrics => measures::metrics(view, focused, area, buf),
        Panel::Tuning => text::tuning(view, focused, area, buf),
        Panel::Arm => arm::arm_panel(view, focused, area, buf),
    }
}

fn compact(view: &View, cache: &mut Cache, c: &layout::Compact, buf: &mut Buffer) {
    let t = view.theme;
    let panels = view.app.panels();
    let titles = panels.iter().map(|p| p.title());
    let sel = panels
        .iter()
        .position(|&p| p == view.app.view.focus)
        .unwrap_or(0);
    // Padded titles while they fit; at the narrowest sizes, closer together so every tab shows.
    let padded: usize = panels.iter().map(|p| p.title().len() + 3).sum();
    let pad = if padded <= usize::from(c.tabs.width) + 1 {
        " "
    } else {
        ""
    };
    Tabs::new(titles)
        .padding(pad, pad)
        .select(sel)
        .highlight_style(t.selected().patch(t.strong()))
        .divider("│")
        .render(c.tabs, buf);
    text::summary(view, c.summary, buf);
    panel(view, view.app.view.focus, cache, c.panel, buf);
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

//! How the workbench shows the session: the focused panel and what each panel shows, the plot
//! window, the open overlay, the status line. Nothing here changes the simulation; a new
//! session (another preset) keeps the user's choices of focus, joint and error view.

use super::map::MapState;
use crate::preset::{PresetEntry, Source};
use crate::schema::Key;
use crate::sim::{ByController, ControllerKind};
use crate::sweep::table::SweepTable;

/// The plot window (s of simulated time), until zoomed.
pub const WINDOW_S: f64 = 10.0;
/// The narrowest plot window (s).
pub const MIN_WINDOW_S: f64 = 1.0;

/// The panels, in focus order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Panel {
    /// Tracking errors and torques.
    Errors,
    /// The fuzzy rule surface.
    Surface,
    /// The fuzzy rule base: which rules fire, how strongly, what they say.
    Rules,
    /// The FNN memberships.
    Fnn,
    /// The measures table.
    Metrics,
    /// Live parameter tuning.
    Tuning,
    /// The arm itself: every controller's links, the desired pose, the tip's trail.
    Arm,
}

impl Panel {
    /// Every panel, in focus order.
    pub const ALL: [Panel; 7] = [
        Panel::Errors,
        Panel::Surface,
        Panel::Rules,
        Panel::Fnn,
        Panel::Metrics,
        Panel::Tuning,
        Panel::Arm,
    ];

    /// Title.
    pub fn title(self) -> &'static str {
        match self {
            Panel::Errors => "Errors",
            Panel::Surface => "Rule surface",
            Panel::Rules => "Rules",
            Panel::Fnn => "FNN",
            Panel::Metrics => "Metrics",
            Panel::Tuning => "Tuning",
            Panel::Arm => "Arm",
        }
    }
}

/// The panels a run of `controllers` has, in focus order: the rule surface and rules only when a
/// fuzzy controller runs, the FNN panel only when fuzzy + FNN does.
pub fn panels_of(controllers: &[ControllerKind]) -> Vec<Panel> {
    let has = |k: ControllerKind| controllers.contains(&k);
    let fuzzy = has(ControllerKind::FuzzyFnn) || has(ControllerKind::Fuzzy);
    Panel::ALL
        .into_iter()
        .filter(|p| match p {
            Panel::Surface | Panel::Rules => fuzzy,
            Panel::Fnn => has(ControllerKind::FuzzyFnn),
            _ => true,
        })
        .collect()
}

/// The open overlay, if any.
#[derive(Clone, Debug, PartialEq)]
pub enum Overlay {
    /// None open.
    None,
    /// The help, generated from the keymap, scrolled to this binding.
    Help {
        /// The first binding shown when not all fit.
        scroll: usize,
    },
    /// The preset picker.
    Picker {
        /// Entries: the folder's files first, then the built-ins they do not replace.
        entries: Vec<PresetEntry>,
        /// The selected entry.
        cursor: usize,
    },
    /// Which controllers the plots show.
    Controllers {
        /// The selected controller (an index into the lab's controllers).
        cursor: usize,
    },
    /// The tuning panel's input line for an exact value.
    Input {
        /// The key being set.
        key: Key,
        /// What has been typed, and where the cursor is.
        editor: super::editor::LineEditor,
    },
    /// The robustness map of the sweep (`tui --sweep`).
    Map,
    /// Unsaved tuning: save, discard or cancel before leaving.
    Leave {
        /// What leaving does once answered.
        then: Leave,
    },
}

impl Overlay {
    /// The mode keys act in while this overlay is open.
    pub fn mode(&self) -> Mode {
        match self {
            Overlay::None => Mode::Main,
            Overlay::Help { .. } => Mode::Help,
            Overlay::Picker { .. } => Mode::Picker,
            Overlay::Controllers { .. } => Mode::Controllers,
            Overlay::Input { .. } => Mode::Input,
            Overlay::Map => Mode::Map,
            Overlay::Leave { .. } => Mode::Leave,
        }
    }
}

/// Where keys act: the workbench itself, or the overlay open over it. Each binding of the
/// [`keymap`](crate::app::keymap) says which modes it applies to, and
/// [`update`](crate::app::update()) has one function per mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// No overlay: the panels.
    Main,
    /// The help overlay.
    Help,
    /// The preset picker.
    Picker,
    /// The controllers overlay.
    Controllers,
    /// The tuning panel's input line.
    Input,
    /// The robustness map.
    Map,
    /// The unsaved-tuning dialog.
    Leave,
}

impl Mode {
    /// Every mode.
    pub const ALL: [Mode; 7] = [
        Mode::Main,
        Mode::Help,
        Mode::Picker,
        Mode::Controllers,
        Mode::Input,
        Mode::Map,
        Mode::Leave,
    ];
}

/// What the workbench was about to do when it asked about unsaved tuning.
#[derive(Clone, Debug, PartialEq)]
pub enum Leave {
    /// Quit.
    Quit,
    /// Open another preset.
    Open(Source),
    /// Open a sweep's point: its preset with its overrides.
    OpenPoint {
        /// The preset.
        preset: String,
        /// The overrides.
        set: Vec<String>,
    },
}

/// How the error charts scale their traces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorView {
    /// Each controller's trace in a strip of its own, on its own fitted scale.
    Own,
    /// Every trace on one fitted scale.
    Shared,
    /// log10 |e| of every trace on one axis.
    Log,
}

impl ErrorView {
    /// The next one: own scales → shared scale → log10 |e| → own scales.
    pub fn next(self) -> Self {
        match self {
            ErrorView::Own => ErrorView::Shared,
            ErrorView::Shared => ErrorView::Log,
            ErrorView::Log => ErrorView::Own,
        }
    }
}

/// A message on the status line.
#[derive(Clone, Debug, PartialEq)]
pub struct StatusLine {
    /// The text.
    pub text: String,
    /// True for a failure.
    pub error: bool,
}

/// The view state: everything about how the session is shown, nothing about what it computes.
#[derive(Debug)]
pub struct ViewState {
    /// The focused panel (the visible tab in the compact layout).
    pub focus: Panel,
    /// The focused panel alone on the whole screen (`z`).
    pub zoomed: bool,
    /// The selected joint, 0 or 1.
    pub joint: usize,
    /// The FNN input shown, 0 (em) or 1 (ėm).
    pub fnn_input: usize,
    /// FNN panel: memberships over their whole range rather than the inputs visited.
    pub fnn_full_range: bool,
    /// How the error charts scale.
    pub error_view: ErrorView,
    /// Length of the plot window (s).
    pub window_s: f64,
    /// End of the plot window when scrolled back (s); `None` follows the run.
    pub pan_end_s: Option<f64>,
    /// Index into the tuning panel's parameters ([`App::tunables`](crate::app::App::tunables)).
    pub tune_sel: usize,
    /// The open overlay.
    pub overlay: Overlay,
    /// The status line.
    pub status: Option<StatusLine>,
    /// The time cursor on the plots, as a step index k (t = k·dt), when one is on (`m`).
    pub cursor: Option<u64>,
    /// The controllers the plots leave out.
    pub(super) hidden: ByController<()>,
    /// What to do once the pending save has succeeded (the leave dialog's "save").
    pub(super) after_save: Option<Leave>,
    /// The sweep given with `tui --sweep`, and where its map stands.
    pub(super) sweep: Option<Box<(SweepTable, MapState)>>,
    /// The run shown was opened from a map cell (`Enter`): `Esc` goes back to the map.
    pub(super) from_map: bool,
}

impl Default for ViewState {
    fn default() -> Self {
        ViewState {
            focus: Panel::Errors,
            zoomed: false,
            joint: 0,
            fnn_input: 0,
            fnn_full_range: false,
            error_view: ErrorView::Own,
            window_s: WINDOW_S,
            pan_end_s: None,
            tune_sel: 0,
            overlay: Overlay::None,
            status: None,
            cursor: None,
            hidden: ByController::new(),
            after_save: None,
            sweep: None,
            from_map: false,
        }
    }
}

impl ViewState {
    /// The view of another session: a fresh one that keeps the focus (when `panels` has it),
    /// the joint, the error view, the sweep and whether the run came from its map.
    pub(super) fn reopened(&mut self, panels: &[Panel]) -> ViewState {
        ViewState {
            focus: if panels.contains(&self.focus) {
                self.focus
            } else {
                Panel::Errors
            },
            joint: self.joint,
            error_view: self.error_view,
            sweep: self.sweep.take(),
            from_map: self.from_map,
            ..ViewState::default()
        }
    }

    /// The mode keys act in now.
    pub fn mode(&self) -> Mode {
        self.overlay.mode()
    }

    /// Puts `text` on the status line, with control characters escaped (file names and preset
    /// text in a message cannot write to the terminal).
    pub fn say(&mut self, text: impl Into<String>, error: bool) {
        let text: String = text.into();
        self.status = Some(StatusLine {
            text: crate::fmt::printable(&text).into_owned(),
            error,
        });
    }

    /// The plot window at simulated time `now` of a run of `duration_s`: [t0, t1] (s),
    /// following the run unless scrolled back.
    pub fn window(&self, now: f64, duration_s: f64) -> (f64, f64) {
        let end = self.pan_end_s.unwrap_or(now).min(now.max(self.window_s));
        let t1 = end.max(self.window_s.min(duration_s));
        (t1 - self.window_s, t1)
    }

    /// Scrolls the paused plots a quarter window back or forward from `now`; forward past
    /// `now` follows the run again.
    pub fn pan(&mut self, forward: bool, now: f64) {
        let end = self.pan_end_s.unwrap_or(now);
        let step = self.window_s / 4.0;
        let next = if forward { end + step } else { end - step };
        self.pan_end_s = if next >= now {
            None
        } else {
            Some(next.max(self.window_s.min(now)))
        };
    }

    /// Halves (`inward`) or doubles the plot window, between [`MIN_WINDOW_S`] and the run's
    /// `duration_s`.
    pub fn zoom(&mut self, inward: bool, duration_s: f64) {
        let whole = duration_s.max(MIN_WINDOW_S);
        self.window_s = if inward {
            (self.window_s / 2.0).max(MIN_WINDOW_S)
        } else {
            (self.window_s * 2.0).min(whole)
        };
    }

    /// Focuses the next (or previous) of `panels` after the focused one.
    pub fn cycle_focus(&mut self, panels: &[Panel], forward: bool) {
        let n = panels.len();
        let i = panels.iter().position(|&p| p == self.focus).unwrap_or(0);
        let step = if forward { 1 } else { n - 1 };
        self.focus = panels[(i + step) % n];
    }

    /// True when `kind` is left out of the plots.
    pub fn is_hidden(&self, kind: ControllerKind) -> bool {
        self.hidden.contains(kind)
    }

    /// Shows `kind` again, or leaves it out unless it is the last of `shown`; false when it
    /// stayed because it is the last.
    pub(super) fn toggle_hidden(&mut self, kind: ControllerKind, shown: usize) -> bool {
        if self.hidden.contains(kind) {
            self.hidden.remove(kind);
        } else if shown > 1 {
            self.hidden.insert(kind, ());
        } else {
            return false;
        }
        true
    }
}

/// The cursor one up (`up`) or down a list of `len`, wrapping around.
pub(super) fn wrap(cursor: usize, len: usize, up: bool) -> usize {
    if len == 0 {
        0
    } else if up {
        cursor.checked_sub(1).unwrap_or(len - 1)
    } else if cursor + 1 >= len {
        0
    } else {
        cursor + 1
    }
}

//! The workbench's state and the one function that changes it:
//! [`update`]`(&mut App, Action) -> Vec<Effect>`.
//!
//! Keys become [`Action`]s through the [`keymap`]; the wall clock enters as
//! [`Action::Tick`] (so tests drive simulated time exactly); the UI only reads an `&App`.
//! `update` does no I/O: what needs the world (an export, the preset folder, a preset file) it
//! returns as an [`Effect`], which the edge (`tui.rs`) carries out, feeding the result back in
//! as an action ([`Action::ExportDone`], [`Action::PresetsListed`], [`Action::PresetLoaded`]).

pub mod history;
pub mod keymap;
pub mod map;

use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::files::export::{ExportPlan, StepLog};
use crate::files::journal::{self, Event};
use crate::preset::{Entry, Loaded, Source};
use crate::report::Report;
use crate::schema::Key;
use crate::sim::fnn::Fnn;
use crate::sim::{ByController, ControllerKind, Lab, LabStep, Scenario};
use history::{PeriodRms, Sample, Trace};

/// Speed settings (× real time); one past the last index is "max".
pub const SPEEDS: [f64; 11] = [0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0];
/// The default speed index (1× real time).
pub const DEFAULT_SPEED: usize = 3;
/// Plot samples are taken every this many seconds of simulated time.
pub const SAMPLE_EVERY_S: f64 = 0.01;
/// The plot window (s of simulated time), until zoomed.
pub const WINDOW_S: f64 = 10.0;
/// The narrowest plot window (s).
pub const MIN_WINDOW_S: f64 = 1.0;
/// Samples the plot history keeps before it halves its resolution (the whole run stays).
pub const TRACE_CAP: usize = 8192;
/// The export history holds at most this many steps (the first ones of a very long run).
pub const MAX_RECORDS: usize = 400_000;
/// A nudge that would take a parameter below this magnitude (other than to exactly 0, which
/// only `b` reaches) is refused: halving forever would end in subnormals.
pub const TUNE_FLOOR: f64 = 1e-9;
/// A nudge that would take a parameter above this magnitude is refused: doubling forever would
/// end at infinity long after the physics stopped making sense.
pub const TUNE_CEILING: f64 = 1e12;
/// The most samples one tick may take whatever the speed: a safety net against a wall clock
/// that jumps (the edge adapts the budget it passes to the machine's speed).
pub const MAX_STEPS_PER_TICK: u64 = 2_000_000;

/// Everything a key, the clock or a finished effect can ask for.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// Quit (asks first when there is unsaved tuning).
    Quit,
    /// Ctrl-C: quit (asks first when there is unsaved tuning; a second one quits at once).
    Interrupt,
    /// Close the open overlay, otherwise quit.
    Back,
    /// Pause or resume.
    TogglePause,
    /// Step this many milliseconds of simulated time (at least one step).
    Step {
        /// Simulated milliseconds.
        ms: u32,
    },
    /// Next speed setting.
    Faster,
    /// Previous speed setting.
    Slower,
    /// Back to t = 0 with the current parameters.
    Reset,
    /// Open the preset picker.
    OpenPicker,
    /// Open the overlay that chooses which controllers the plots show.
    OpenControllers,
    /// Controllers overlay: show or hide the selected controller.
    ToggleShown,
    /// Open or close the help overlay.
    ToggleHelp,
    /// Focus the next panel.
    FocusNext,
    /// Focus the previous panel.
    FocusPrev,
    /// Focus the tuning panel.
    FocusTuning,
    /// Select joint 0 or 1.
    Joint(usize),
    /// Previous joint, parameter or overlay entry.
    Up,
    /// Next joint, parameter or overlay entry.
    Down,
    /// `←`: tuning: lower the selected parameter by 10 %; elsewhere (paused): back in time.
    Left,
    /// `→`: tuning: raise the selected parameter by 10 %; elsewhere (paused): forward in time.
    Right,
    /// Zoom the plot window in (half as long, down to 1 s).
    ZoomIn,
    /// Zoom the plot window out (twice as long, up to the whole run).
    ZoomOut,
    /// Errors: own scales → shared scale → log10 |e| → own scales.
    CycleErrorView,
    /// Switch fuzzy + FNN's compensator off or on (`fnn.enabled`).
    ToggleCompensator,
    /// FNN panel: the membership axis over the visited inputs, or the whole range.
    ToggleFnnRange,
    /// Save the current parameters as a preset (`presets/<stem>-tuned.toml`).
    Save,
    /// Show the focused panel alone, full screen, or back.
    ZoomPanel,
    /// Open the robustness map of the sweep given with `tui --sweep`.
    OpenMap,
    /// A character typed into the open input line or dialog.
    TextKey(char),
    /// Backspace in the open input line.
    TextBackspace,
    /// Tuning: raise (`up`) or lower the selected parameter by 10 % (`big`: ×2 or ÷2).
    Nudge {
        /// Raise rather than lower.
        up: bool,
        /// ×2 / ÷2 instead of ±10 %.
        big: bool,
    },
    /// Tuning: the selected parameter back to the preset's value.
    RestoreParam,
    /// FNN panel: switch between input 1 (em) and input 2 (ėm).
    ToggleInput,
    /// Export the run so far.
    Export,
    /// Overlay: open (picker) or toggle (controllers) the selected entry.
    Confirm,
    /// Text was pasted (bracketed paste): ignored, but said so, so that it does not run as keys.
    Pasted {
        /// Characters pasted.
        chars: usize,
    },
    /// Wall time passed: advance the simulation by `dt_wall_s` × speed, at most `max_steps` steps
    /// (also the step count per tick at "max" speed).
    Tick {
        /// Wall-clock seconds since the last tick.
        dt_wall_s: f64,
        /// Step budget of this tick.
        max_steps: u64,
    },
    /// An [`Effect::Export`] finished: the files written, or the whole message of its failure.
    ExportDone(Result<Vec<PathBuf>, String>),
    /// An [`Effect::ListPresets`] finished.
    PresetsListed(Vec<Entry>),
    /// An [`Effect::LoadPreset`] finished: the preset, or the whole message of its failure.
    PresetLoaded(Box<Result<Loaded, String>>),
    /// An [`Effect::SavePreset`] finished: the file written, or the whole message of its failure.
    PresetSaved(Result<PathBuf, String>),
    /// Something the edge has to say (a journal that cannot be written).
    Notice {
        /// The message.
        text: String,
        /// True for a failure.
        error: bool,
    },
}

/// What `update` asks the edge to do.
#[derive(Debug)]
pub enum Effect {
    /// Write the run so far as CSV files plus sidecar (on a worker thread), then
    /// [`Action::ExportDone`].
    Export(Box<ExportJob>),
    /// List the presets (the folder's files and the built-ins), then [`Action::PresetsListed`].
    ListPresets {
        /// The folder to list, if any.
        dir: Option<PathBuf>,
    },
    /// Read and validate a preset, then [`Action::PresetLoaded`].
    LoadPreset(Source),
    /// Read a preset (path or built-in stem) with `--set` overrides (a sweep's point), then
    /// [`Action::PresetLoaded`].
    LoadPoint {
        /// The preset as the sweep named it.
        preset: String,
        /// The point's overrides.
        set: Vec<String>,
    },
    /// Write preset text as `<dir>/<stem>.toml` (else `<stem>-2.toml`, …), never replacing a
    /// file, then [`Action::PresetSaved`].
    SavePreset {
        /// The folder (created when missing).
        dir: PathBuf,
        /// The file stem wanted.
        stem: String,
        /// The TOML text.
        text: String,
    },
    /// Append one line to the session journal (`--record`), if one is open.
    Record(String),
}

/// An export, as data: the log snapshot, where it goes, and what the sidecar says.
#[derive(Debug)]
pub struct ExportJob {
    /// The target folder (created when missing).
    pub dir: PathBuf,
    /// The file stem (the job picks `stem`, `stem-2`, … so nothing is overwritten).
    pub stem: String,
    /// The steps to write (a snapshot: the run goes on).
    pub log: StepLog,
    /// The sidecar's report.
    pub report: Report,
    /// The parameter changes of this run, with their steps, and the values it started with.
    pub changes: Vec<journal::Entry>,
    /// The parameters at t = 0 of this run.
    pub initial: Scenario,
    /// Rows written so far, for the status line.
    pub progress: Arc<AtomicU64>,
}

impl ExportJob {
    /// Carries the export out (blocking: file I/O). Never overwrites a file.
    pub fn run(&self) -> Result<Vec<PathBuf>, String> {
        std::fs::create_dir_all(&self.dir).map_err(|e| format!("{}: {e}", self.dir.display()))?;
        let plan = ExportPlan::unique(&self.dir, &self.stem, &self.log.kinds());
        let session = crate::files::export::Session {
            initial_params: &self.initial,
            changes: &self.changes,
        };
        self.log
            .export(plan, false, &self.report, Some(&session), &self.progress)
            .map_err(|e| e.to_string())
    }
}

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
}

impl Panel {
    /// Every panel, in focus order.
    pub const ALL: [Panel; 6] = [
        Panel::Errors,
        Panel::Surface,
        Panel::Rules,
        Panel::Fnn,
        Panel::Metrics,
        Panel::Tuning,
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
        }
    }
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
        entries: Vec<Entry>,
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
        /// What has been typed.
        text: String,
    },
    /// The robustness map of the sweep (`tui --sweep`).
    Map,
    /// Unsaved tuning: save, discard or cancel before leaving.
    Leave {
        /// What leaving does once answered.
        then: Leave,
    },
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

/// A message on the status line.
#[derive(Clone, Debug, PartialEq)]
pub struct Status {
    /// The text.
    pub text: String,
    /// True for a failure.
    pub error: bool,
}

/// Fixed settings of a workbench session.
#[derive(Clone, Debug)]
pub struct Config {
    /// Where `e` exports go.
    pub export_dir: PathBuf,
    /// The folder the picker lists (`presets/` of the current directory), if any.
    pub preset_dir: Option<PathBuf>,
    /// The version shown in the header (pinned in snapshot tests).
    pub version: &'static str,
    /// Whether changes go to a session journal (`--record`): then update returns
    /// [`Effect::Record`] lines.
    pub recording: bool,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            export_dir: PathBuf::from("exports"),
            preset_dir: Some(PathBuf::from("presets")),
            version: env!("CARGO_PKG_VERSION"),
            recording: false,
        }
    }
}

/// An export under way: its progress counter and the rows it will write.
#[derive(Clone, Debug)]
pub struct Exporting {
    /// Rows written so far.
    pub progress: Arc<AtomicU64>,
    /// Rows in all.
    pub rows: u64,
    /// Steps exported, and the steps run when it started.
    pub steps: (usize, u64),
}

impl Exporting {
    /// Done so far, 0 … 1.
    pub fn fraction(&self) -> f64 {
        if self.rows == 0 {
            1.0
        } else {
            self.progress.load(Ordering::Relaxed) as f64 / self.rows as f64
        }
    }
}

/// The workbench state.
pub struct App {
    lab: Lab,
    preset: Scenario,
    /// The preset's file stem (export names).
    pub stem: String,
    /// How the preset was named (path or built-in stem).
    pub source: String,
    fnn_initial: Option<Fnn>,
    history: Trace,
    periods: PeriodRms,
    log: StepLog,
    /// Paused by the user.
    pub paused: bool,
    /// Index into [`SPEEDS`]; `SPEEDS.len()` is max.
    pub speed_idx: usize,
    /// Simulated seconds per wall second over the last ticks (what "max" achieves).
    pub achieved_speed: f64,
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
    /// Index into [`App::tunables`].
    pub tune_sel: usize,
    /// The open overlay.
    pub overlay: Overlay,
    /// The status line.
    pub status: Option<Status>,
    /// Set when the workbench should end.
    pub quit: bool,
    /// Session settings.
    pub config: Config,
    hidden: ByController<()>,
    exporting: Option<Exporting>,
    /// The values at the last save (`w`); unsaved tuning is a difference from these.
    saved: Option<Scenario>,
    /// What to do once the pending save has succeeded.
    after_save: Option<Leave>,
    /// This run's parameter changes since t = 0, and its values at t = 0.
    changes: Vec<journal::Entry>,
    initial: Scenario,
    /// Recorded events still to apply (`tui --replay`), in order.
    replay: VecDeque<journal::Entry>,
    /// The sweep given with `tui --sweep`, and where its map stands.
    sweep: Option<Box<(crate::sweep::table::SweepTable, crate::app::map::MapState)>>,
    /// Set once the run since t = 0 has used a parameter that differs from the preset; only a
    /// reset (or restart) with every value back at the preset's clears it. See [`App::tuned`].
    tuned_since_reset: bool,
    step_debt: f64,
    lagging: bool,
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

impl App {
    /// A running workbench at t = 0 on `scenario`.
    pub fn new(scenario: Scenario, stem: &str, source: &str, config: Config) -> Self {
        // What the header shows of the preset (its name, stem and source) is shown with control
        // characters escaped: a preset cannot write escape codes to the terminal.
        let mut scenario = scenario;
        scenario.name = crate::fmt::printable(&scenario.name).into_owned();
        let stem = crate::fmt::printable(stem);
        let source = crate::fmt::printable(source);
        let dt = scenario.sim.dt_s;
        // Saturates for absurdly small dt; the trace's size is what matters and is bounded.
        let every = (SAMPLE_EVERY_S / dt).round();
        let sample_every = if every.is_finite() && every >= 1.0 {
            (every as u64).min(1 << 40)
        } else {
            1
        };
        let lab = Lab::new(scenario.clone());
        let kinds: Vec<ControllerKind> = lab.kinds().collect();
        let periods = PeriodRms::new(scenario.trajectory.period_s(), 64, kinds.iter().copied());
        let signals = lab.runs().map(|_, r| r.controller().signals());
        App {
            log: StepLog::new(dt, MAX_RECORDS, signals),
            fnn_initial: lab
                .has(ControllerKind::FuzzyFnn)
                .then(|| Fnn::new(&scenario.ctl.fnn)),
            lab,
            initial: scenario.clone(),
            preset: scenario,
            stem: stem.to_string(),
            source: source.to_string(),
            history: Trace::new(sample_every, TRACE_CAP),
            periods,
            paused: false,
            speed_idx: DEFAULT_SPEED,
            achieved_speed: 0.0,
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
            quit: false,
            config,
            hidden: ByController::new(),
            exporting: None,
            saved: None,
            after_save: None,
            changes: Vec::new(),
            replay: VecDeque::new(),
            sweep: None,
            tuned_since_reset: false,
            step_debt: 0.0,
            lagging: false,
        }
    }

    /// Queues a recorded session's events to be applied at their steps as the run goes on
    /// (`armlab tui --replay`).
    pub fn play(&mut self, entries: Vec<journal::Entry>) {
        self.replay = entries.into();
    }

    /// Takes a sweep's table for the robustness map, and opens the map.
    pub fn set_sweep(&mut self, table: crate::sweep::table::SweepTable) {
        let state = crate::app::map::MapState::new(&table);
        self.sweep = Some(Box::new((table, state)));
        self.overlay = Overlay::Map;
    }

    /// The sweep and its map's state, when one was given.
    pub fn sweep(&self) -> Option<&(crate::sweep::table::SweepTable, crate::app::map::MapState)> {
        self.sweep.as_deref()
    }

    /// Events of a replay still to come.
    pub fn replay_pending(&self) -> usize {
        self.replay.len()
    }

    /// The lab being run (stepped only by [`update`]).
    pub fn lab(&self) -> &Lab {
        &self.lab
    }

    /// The preset as loaded, before any tuning.
    pub fn preset(&self) -> &Scenario {
        &self.preset
    }

    /// The FNN as initialised, to draw beside the learned one (when fuzzy + FNN runs).
    pub fn fnn_initial(&self) -> Option<&Fnn> {
        self.fnn_initial.as_ref()
    }

    /// The plot history: the whole run so far, decimated.
    pub fn history(&self) -> &Trace {
        &self.history
    }

    /// RMS error per trajectory period.
    pub fn periods(&self) -> &PeriodRms {
        &self.periods
    }

    /// Every step so far, as an export writes it (at most [`MAX_RECORDS`]).
    pub fn log(&self) -> &StepLog {
        &self.log
    }

    /// The export under way, if any.
    pub fn exporting(&self) -> Option<&Exporting> {
        self.exporting.as_ref()
    }

    /// This run's parameter changes since t = 0, with their steps.
    pub fn changes(&self) -> &[journal::Entry] {
        &self.changes
    }

    /// The plot window now: [t0, t1] (s), following the run unless scrolled back.
    pub fn window(&self) -> (f64, f64) {
        let now = self.history.last().map_or(0.0, |s| s.t_s);
        let end = self.pan_end_s.unwrap_or(now).min(now.max(self.window_s));
        let t1 = end.max(self.window_s.min(self.lab.scenario().sim.duration_s));
        (t1 - self.window_s, t1)
    }

    /// True when the open overlay takes typed characters (the input line, the leave dialog):
    /// the edge then sends them as [`Action::TextKey`].
    pub fn wants_text(&self) -> bool {
        matches!(
            self.overlay,
            Overlay::Input { .. } | Overlay::Leave { .. } | Overlay::Map
        )
    }

    /// The controllers the plots show, in display order (every one that runs, unless hidden).
    pub fn shown(&self) -> Vec<ControllerKind> {
        self.lab
            .kinds()
            .filter(|k| !self.hidden.contains(*k))
            .collect()
    }

    /// The panels this run has ([`panels_of`] its controllers), in focus order: the rule surface only when a fuzzy controller
    /// runs, the FNN panel only when fuzzy + FNN does.
    pub fn panels(&self) -> Vec<Panel> {
        panels_of(&self.lab.kinds().collect::<Vec<_>>())
    }

    /// True when `kind` runs and is shown.
    pub fn is_shown(&self, kind: ControllerKind) -> bool {
        self.lab.has(kind) && !self.hidden.contains(kind)
    }

    /// The speed setting: `Some(× real time)`, or `None` for max.
    pub fn speed(&self) -> Option<f64> {
        SPEEDS.get(self.speed_idx).copied()
    }

    /// True when the last tick could not take every step the speed asked for (the step budget
    /// of a frame bound): simulated time runs slower than the setting, at
    /// [`App::achieved_speed`].
    pub fn lagging(&self) -> bool {
        self.lagging && self.running()
    }

    /// True while simulated time advances with the clock.
    pub fn running(&self) -> bool {
        !self.paused && !self.lab.finished()
    }

    /// The parameters the tuning panel offers: every live key of the controllers that run (in
    /// controller order), then the plant's and the disturbance's.
    pub fn tunables(&self) -> Vec<Key> {
        let mut keys: Vec<Key> = Key::tunables()
            .into_iter()
            .filter(|k| {
                let of = &k.param.controllers;
                of.is_empty() || of.iter().any(|c| self.lab.has(*c))
            })
            .collect();
        let group = |k: &Key| {
            k.param
                .controllers
                .iter()
                .filter_map(|c| ControllerKind::ALL.iter().position(|x| x == c))
                .min()
                .unwrap_or(usize::MAX)
        };
        keys.sort_by_key(group);
        keys
    }

    /// True when the run since t = 0 used tuned values, or the values now differ from the
    /// preset's: the header's `✎ tuned` and the `-tuned` export names. Sticky: restoring every
    /// value (`u`) after tuned steps ran keeps it, since those steps ran tuned; a reset with
    /// the preset's values (or opening a preset) clears it.
    pub fn tuned(&self) -> bool {
        self.tuned_since_reset || self.values_tuned()
    }

    /// True when any live parameter (the compensator switch included) differs from the
    /// preset's now.
    pub fn values_tuned(&self) -> bool {
        differs(self.lab.scenario(), &self.preset)
    }

    /// True when the values now differ from the preset's and from what was last saved: leaving
    /// would lose them, so the workbench asks first.
    pub fn unsaved(&self) -> bool {
        self.values_tuned()
            && self
                .saved
                .as_ref()
                .is_none_or(|s| differs(self.lab.scenario(), s))
    }

    /// The plant and disturbance keys whose values differ from the preset's, as
    /// `m2 = 6 kg`: when any does, the paper's numbers are not this run's case.
    pub fn plant_changes(&self) -> Vec<String> {
        crate::schema::all()
            .iter()
            .filter(|p| p.path.starts_with("plant.") || p.path.starts_with("disturbance."))
            .filter_map(|p| {
                let (now, was) = (p.get(self.lab.scenario()), p.get(&self.preset));
                (now != was).then(|| {
                    format!("{} = {now} {}", p.leaf(), p.unit)
                        .trim_end()
                        .to_string()
                })
            })
            .collect()
    }

    /// The selected tunable.
    pub fn tunable(&self) -> Key {
        let t = self.tunables();
        t[self.tune_sel.min(t.len() - 1)]
    }

    /// Whether any controller diverged.
    pub fn any_diverged(&self) -> bool {
        self.lab.any_diverged()
    }

    /// Takes up to `n` lockstep steps, recording each, and applying a replay's events at their
    /// steps.
    pub fn advance(&mut self, n: u64) -> u64 {
        let mut taken = 0;
        while taken < n {
            if self.replay_due() {
                continue;
            }
            let Some(step) = self.lab.step() else { break };
            record(&mut self.log, &mut self.history, &mut self.periods, step);
            taken += 1;
        }
        taken
    }

    /// Applies the replay's next event when it is due at this step; true when one was.
    fn replay_due(&mut self) -> bool {
        let k = self.lab.steps_taken();
        if self.replay.front().is_none_or(|e| e.k != k) || self.paused && self.replay_ended() {
            return false;
        }
        let Some(e) = self.replay.pop_front() else {
            return false;
        };
        match e.event {
            Event::Set(set) => {
                if let Err(m) = self.apply_set(&set, false) {
                    self.say(format!("replay: {m}"), true);
                }
            }
            Event::Reset(_) => self.restart(),
            Event::Open(scn) => {
                let replay = std::mem::take(&mut self.replay);
                self.load(Loaded {
                    source: self.source.clone(),
                    stem: self.stem.clone(),
                    scenario: *scn,
                    path: None,
                });
                self.replay = replay;
            }
            Event::Export(_) => {}
            Event::End(_) => {
                self.paused = true;
                self.say(
                    format!("replay: the recorded session ended here (k = {k})"),
                    false,
                );
                return false;
            }
        }
        true
    }

    fn replay_ended(&self) -> bool {
        matches!(
            self.replay.front(),
            Some(journal::Entry {
                event: Event::End(_),
                ..
            })
        )
    }

    fn restart(&mut self) {
        self.lab.reset();
        self.history.clear();
        self.periods.clear();
        self.log.clear();
        self.step_debt = 0.0;
        self.pan_end_s = None;
        self.changes.clear();
        self.initial = self.lab.scenario().clone();
        self.tuned_since_reset = self.values_tuned();
    }

    fn load(&mut self, l: Loaded) {
        let fresh = App::new(l.scenario, &l.stem, &l.source, self.config.clone());
        let keep = (
            self.paused,
            self.speed_idx,
            self.focus,
            self.joint,
            self.error_view,
        );
        let sweep = self.sweep.take();
        // An export of the previous preset still being written stays the one under way.
        let exporting = self.exporting.take();
        *self = fresh;
        self.sweep = sweep;
        self.exporting = exporting;
        (
            self.paused,
            self.speed_idx,
            self.focus,
            self.joint,
            self.error_view,
        ) = keep;
        if !self.panels().contains(&self.focus) {
            self.focus = Panel::Errors;
        }
    }

    fn say(&mut self, text: impl Into<String>, error: bool) {
        // File names and preset text in a message are shown with control characters escaped.
        let text: String = text.into();
        self.status = Some(Status {
            text: crate::fmt::printable(&text).into_owned(),
            error,
        });
    }

    fn record_effect(&self, event: Event) -> Vec<Effect> {
        if !self.config.recording {
            return Vec::new();
        }
        let e = journal::Entry {
            k: self.lab.steps_taken(),
            event,
        };
        vec![Effect::Record(journal::entry_line(&e))]
    }

    fn tick(&mut self, dt_wall_s: f64, max_steps: u64) {
        if !self.running() || dt_wall_s.is_nan() || dt_wall_s <= 0.0 {
            return;
        }
        let max_steps = max_steps.min(MAX_STEPS_PER_TICK);
        let dt = self.lab.scenario().sim.dt_s;
        let want = match self.speed() {
            Some(s) => {
                self.step_debt += s * dt_wall_s / dt;
                // A hair of tolerance, so that ten ticks of 0.1 step make one step.
                let n = (self.step_debt + 1e-9).floor();
                self.step_debt -= n;
                if n >= max_steps as f64 {
                    u64::MAX
                } else {
                    n as u64
                }
            }
            None => max_steps,
        };
        // The machine cannot keep up: drop the backlog rather than pile it up, and say so (the
        // header shows the speed reached).
        self.lagging = want > max_steps && self.speed().is_some();
        if want > max_steps {
            self.step_debt = 0.0;
        }
        let taken = self.advance(want.min(max_steps));
        let inst = taken as f64 * dt / dt_wall_s;
        self.achieved_speed = if self.achieved_speed > 0.0 {
            0.8 * self.achieved_speed + 0.2 * inst
        } else {
            inst
        };
    }

    fn nudge(&mut self, up: bool, big: bool) -> Vec<Effect> {
        let key = self.tunable();
        let Some(v) = key.number(self.lab.scenario()) else {
            return Vec::new();
        };
        let f = if big { 2.0 } else { 1.1 };
        // Only the disturbance gain is at home at 0 (no disturbance); it reaches 0 from below a
        // tenth of its default step.
        let may_be_zero = key.param.path == "disturbance.b";
        let new = if v == 0.0 {
            if up { default_step(key) } else { 0.0 }
        } else if up {
            v * f
        } else {
            let n = v / f;
            if may_be_zero && n.abs() < default_step(key) * 0.1 {
                0.0
            } else {
                n
            }
        };
        let why = if !new.is_finite() {
            Some("not a finite number".to_string())
        } else if new.abs() > TUNE_CEILING && new.abs() > v.abs() {
            Some(format!("above {}", fmt_value(TUNE_CEILING)))
        } else if new != 0.0 && new.abs() < TUNE_FLOOR && new.abs() < v.abs() {
            Some(format!("below {}", fmt_value(TUNE_FLOOR)))
        } else {
            None
        };
        match why {
            Some(why) => {
                self.refuse(key, &format!("{} is {why}", fmt_value(new)));
                Vec::new()
            }
            None => self.set_param(key, new),
        }
    }

    /// Applies `v` to `key` if the scenario stays valid; otherwise keeps the old value and says
    /// why.
    fn set_param(&mut self, key: Key, v: f64) -> Vec<Effect> {
        if !v.is_finite() {
            self.refuse(key, &format!("{v} is not a finite number"));
            return Vec::new();
        }
        // `{}` prints the shortest text that reads back as the same f64: journals and replays
        // carry the exact value.
        let set = format!("{}={v}", key.path());
        match self.apply_set(&set, true) {
            Ok(()) => {
                let preset = key.number(&self.preset).unwrap_or(f64::NAN);
                self.say(
                    format!(
                        "{} = {} {} (preset {})",
                        key.path(),
                        fmt_value(v),
                        key.param.unit,
                        fmt_value(preset)
                    ),
                    false,
                );
                self.record_effect(Event::Set(set))
            }
            Err(why) => {
                let why = why
                    .split_once(": ")
                    .map_or(why.as_str(), |(_, w)| w)
                    .to_string();
                self.refuse(key, &why);
                Vec::new()
            }
        }
    }

    /// Applies a `KEY=VALUE` change through the journal's own path (so a replay computes the
    /// same), notes it among this run's changes, and keeps the tuned mark right.
    fn apply_set(&mut self, set: &str, _user: bool) -> Result<(), String> {
        journal::apply_set(&mut self.lab, set)?;
        self.changes.push(journal::Entry {
            k: self.lab.steps_taken(),
            event: Event::Set(set.to_string()),
        });
        if self.values_tuned() {
            self.tuned_since_reset = true;
        } else if self.lab.steps_taken() == 0 {
            // Back at the preset before any step ran: nothing ran tuned.
            self.tuned_since_reset = false;
        }
        Ok(())
    }

    fn refuse(&mut self, key: Key, why: &str) {
        let now = key.number(self.lab.scenario()).unwrap_or(f64::NAN);
        self.say(
            format!(
                "{} refused: {why}; kept {} {}",
                key.path(),
                fmt_value(now),
                key.param.unit
            ),
            true,
        );
    }

    fn toggle_compensator(&mut self) -> Vec<Effect> {
        if !self.lab.has(ControllerKind::FuzzyFnn) {
            self.say("f: fuzzy + FNN does not run in this preset", false);
            return Vec::new();
        }
        let on = !self.lab.scenario().ctl.fnn.enabled;
        let set = format!("fnn.enabled={on}");
        match self.apply_set(&set, true) {
            Ok(()) => {
                self.say(
                    if on {
                        "FNN compensator on: τfn added to the reference, learning again"
                    } else {
                        "FNN compensator off: τfn = 0, nothing learns (the fuzzy controller alone)"
                    },
                    false,
                );
                self.record_effect(Event::Set(set))
            }
            Err(e) => {
                self.say(e, true);
                Vec::new()
            }
        }
    }

    fn export(&mut self) -> Vec<Effect> {
        if self.exporting.is_some() {
            self.say("an export is still being written: e ignored", false);
            return Vec::new();
        }
        if self.log.is_empty() {
            self.say("nothing to export yet: run or step first", true);
            return Vec::new();
        }
        let stem = if self.tuned() {
            format!("{}-tuned", self.stem)
        } else {
            self.stem.clone()
        };
        let progress = Arc::new(AtomicU64::new(0));
        self.exporting = Some(Exporting {
            progress: progress.clone(),
            rows: self.log.rows(),
            steps: (self.log.len(), self.lab.steps_taken()),
        });
        self.say("exporting…", false);
        let mut out = self.record_effect(Event::Export(stem.clone()));
        out.push(Effect::Export(Box::new(ExportJob {
            dir: self.config.export_dir.clone(),
            stem,
            log: self.log.clone(),
            report: Report::new(&self.source, &self.lab),
            changes: self.changes.clone(),
            initial: self.initial.clone(),
            progress,
        })));
        out
    }

    fn export_done(&mut self, result: Result<Vec<PathBuf>, String>) {
        let Some(job) = self.exporting.take() else {
            return;
        };
        match result {
            Ok(paths) => {
                let (n, total) = job.steps;
                let t = n.saturating_sub(1) as f64 * self.lab.scenario().sim.dt_s;
                let shown = paths
                    .first()
                    .and_then(|p| {
                        let name = p.file_name()?.to_string_lossy().into_owned();
                        let stem = name.rsplit_once('-').map(|(s, _)| s.to_string())?;
                        Some(p.with_file_name(format!("{stem}-*.csv")))
                    })
                    .unwrap_or_default();
                let text = if (n as u64) < total {
                    // The history is full: the CSVs hold the first steps only, while the
                    // sidecar's measures (from the live lab) cover the whole run so far.
                    format!(
                        "exported the first {n} of {total} steps (t ≤ {t:.3} s; history full; \
                         the .meta.json measures are of all {total}) to {} + .meta.json",
                        shown.display()
                    )
                } else {
                    format!(
                        "exported {n} steps (t ≤ {t:.3} s) to {} + .meta.json",
                        shown.display()
                    )
                };
                self.say(text, false);
            }
            Err(e) => self.say(format!("export failed: {e}"), true),
        }
    }

    /// The preset file `w` writes: the current parameters in the preset schema, with comments
    /// naming the origin, armlab's version and every changed key (old → new). The paper's
    /// numbers go when the plant or the disturbance differ from the origin's case.
    pub fn preset_text(&self) -> String {
        let mut scn = self.lab.scenario().clone();
        let plant = self.plant_changes();
        let mut head = vec![
            "# armlab preset, saved from the workbench".to_string(),
            format!(
                "# origin: {}",
                crate::fmt::printable(&self.source).into_owned()
            ),
            format!("# armlab {}", self.config.version),
        ];
        let changed: Vec<String> = crate::schema::all()
            .iter()
            .filter_map(|p| {
                let (now, was) = (p.get(&scn), p.get(&self.preset));
                (now != was).then(|| format!("#   {}: {was} -> {now}", p.path))
            })
            .collect();
        if changed.is_empty() {
            head.push("# changed: nothing (the origin's values)".into());
        } else {
            head.push("# changed:".into());
            head.extend(changed);
        }
        if !plant.is_empty() && scn.paper.is_some() {
            head.push(format!(
                "# the origin's [paper] numbers are left out: they are of its own case, not of {}",
                plant.join(", ")
            ));
            scn.paper = None;
        }
        scn.name = format!("{} (tuned)", scn.name.trim_end_matches(" (tuned)"));
        let body = toml::to_string(&scn).unwrap_or_else(|e| format!("# cannot write: {e}\n"));
        format!("{}\n\n{body}", head.join("\n"))
    }

    fn save(&mut self) -> Vec<Effect> {
        let Some(dir) = self.config.preset_dir.clone() else {
            self.after_save = None;
            self.say("save: this session has no preset folder", true);
            return Vec::new();
        };
        let stem = format!("{}-tuned", self.stem.trim_end_matches("-tuned"));
        self.say("saving…", false);
        vec![Effect::SavePreset {
            dir,
            stem,
            text: self.preset_text(),
        }]
    }

    fn saved_as(&mut self, r: Result<PathBuf, String>) -> Vec<Effect> {
        match r {
            Ok(path) => {
                self.saved = Some(self.lab.scenario().clone());
                self.say(
                    format!(
                        "saved the current parameters as {} (armlab run {} replays them from t = 0)",
                        path.display(),
                        path.display()
                    ),
                    false,
                );
                match self.after_save.take() {
                    Some(then) => self.leave(then),
                    None => Vec::new(),
                }
            }
            Err(e) => {
                self.after_save = None;
                self.say(format!("save failed: {e}"), true);
                Vec::new()
            }
        }
    }

    /// Quits or opens another preset, asking first when there is unsaved tuning.
    fn leave_or_ask(&mut self, then: Leave) -> Vec<Effect> {
        if self.unsaved() {
            self.overlay = Overlay::Leave { then };
            Vec::new()
        } else {
            self.leave(then)
        }
    }

    fn leave(&mut self, then: Leave) -> Vec<Effect> {
        self.overlay = Overlay::None;
        match then {
            Leave::Quit => {
                let out = self.record_effect(Event::End(true));
                self.quit = true;
                out
            }
            Leave::Open(source) => vec![Effect::LoadPreset(source)],
            Leave::OpenPoint { preset, set } => vec![Effect::LoadPoint { preset, set }],
        }
    }

    fn open_picker(&mut self, entries: Vec<Entry>) {
        let cursor = entries
            .iter()
            .position(|e| match &e.source {
                Source::Builtin(s) => *s == self.stem,
                Source::File(p) => p.file_stem().is_some_and(|s| s == self.stem.as_str()),
            })
            .unwrap_or(0);
        self.overlay = Overlay::Picker { entries, cursor };
    }

    fn confirm_picker(&mut self) -> Vec<Effect> {
        let Overlay::Picker { entries, cursor } = &self.overlay else {
            return Vec::new();
        };
        let Some(entry) = entries.get(*cursor).cloned() else {
            return Vec::new();
        };
        self.overlay = Overlay::None;
        self.leave_or_ask(Leave::Open(entry.source))
    }

    fn preset_loaded(&mut self, result: Result<Loaded, String>) -> Vec<Effect> {
        match result {
            Ok(l) => {
                let source = l.source.clone();
                let scn = l.scenario.clone();
                self.load(l);
                self.say(format!("opened {source}"), false);
                self.record_effect(Event::Open(Box::new(scn)))
            }
            Err(msg) => {
                let first = msg.lines().next().unwrap_or("").to_string();
                self.say(format!("cannot open: {first}"), true);
                Vec::new()
            }
        }
    }

    fn toggle_shown(&mut self, cursor: usize) {
        let kinds: Vec<ControllerKind> = self.lab.kinds().collect();
        let Some(&kind) = kinds.get(cursor) else {
            return;
        };
        if self.hidden.contains(kind) {
            self.hidden.remove(kind);
        } else if self.shown().len() > 1 {
            self.hidden.insert(kind, ());
        } else {
            self.say("at least one controller stays shown", false);
        }
    }

    fn pan(&mut self, forward: bool) {
        if self.running() {
            self.say("←/→ scroll back through the run when paused (Space)", false);
            return;
        }
        let now = self.history.last().map_or(0.0, |s| s.t_s);
        let end = self.pan_end_s.unwrap_or(now);
        let step = self.window_s / 4.0;
        let next = if forward { end + step } else { end - step };
        self.pan_end_s = if next >= now {
            None
        } else {
            Some(next.max(self.window_s.min(now)))
        };
    }

    fn zoom(&mut self, inward: bool) {
        let whole = self.lab.scenario().sim.duration_s.max(MIN_WINDOW_S);
        self.window_s = if inward {
            (self.window_s / 2.0).max(MIN_WINDOW_S)
        } else {
            (self.window_s * 2.0).min(whole)
        };
    }

    fn confirm_input(&mut self) -> Vec<Effect> {
        let Overlay::Input { key, text } = &self.overlay else {
            return Vec::new();
        };
        let (key, text) = (*key, text.trim().to_string());
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => {
                let before = key.number(self.lab.scenario());
                let out = self.set_param(key, v);
                if key.number(self.lab.scenario()) != before || Some(v) == before {
                    self.overlay = Overlay::None;
                }
                out
            }
            _ => {
                self.say(
                    format!(
                        "{} = {} refused: expected a number (allowed: {}); Esc cancels",
                        key.path(),
                        crate::fmt::printable(&text).into_owned(),
                        key.param.allowed()
                    ),
                    true,
                );
                Vec::new()
            }
        }
    }
}

/// True when any live key differs between `a` and `b`.
fn differs(a: &Scenario, b: &Scenario) -> bool {
    crate::schema::all()
        .iter()
        .filter(|p| p.live)
        .any(|p| p.get(a) != p.get(b))
}

/// One lockstep step into the export log, the period RMS and the plot history.
fn record(log: &mut StepLog, history: &mut Trace, periods: &mut PeriodRms, step: &LabStep) {
    log.push(step);
    let sample = Sample::from_step(step);
    periods.push(&sample);
    history.offer(step.k, || sample);
}

/// The step a nudge takes from 0.
fn default_step(key: Key) -> f64 {
    match key.param.path.as_str() {
        "disturbance.b" => 10.0,
        p if p.starts_with("fnn.eta") => 1e-3,
        _ => 1.0,
    }
}

/// A parameter value with four significant figures.
pub fn fmt_value(v: f64) -> String {
    crate::fmt::sig4(v)
}

fn wrap(cursor: usize, len: usize, up: bool) -> usize {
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

/// Applies one action and returns what the edge must do. The only place the workbench state
/// changes; no I/O here.
pub fn update(app: &mut App, action: Action) -> Vec<Effect> {
    // Results of effects first: they arrive whatever is open.
    match action {
        Action::ExportDone(r) => {
            app.export_done(r);
            return Vec::new();
        }
        Action::PresetsListed(entries) => {
            app.open_picker(entries);
            return Vec::new();
        }
        Action::PresetLoaded(r) => return app.preset_loaded(*r),
        Action::PresetSaved(r) => return app.saved_as(r),
        Action::Notice { text, error } => {
            app.say(text, error);
            return Vec::new();
        }
        // The clock runs whatever is open.
        Action::Tick {
            dt_wall_s,
            max_steps,
        } => {
            app.tick(dt_wall_s, max_steps);
            return Vec::new();
        }
        _ => {}
    }
    // While an overlay is open, keys act on the overlay only.
    let n_kinds = app.lab.kinds().count();
    match &mut app.overlay {
        Overlay::None => {}
        Overlay::Help { scroll } => {
            match action {
                Action::ToggleHelp | Action::Back | Action::Quit => app.overlay = Overlay::None,
                Action::Up => *scroll = scroll.saturating_sub(1),
                Action::Down => *scroll = (*scroll + 1).min(keymap::KEYMAP.len() - 1),
                Action::Interrupt => return app.leave_or_ask(Leave::Quit),
                _ => {}
            }
            return Vec::new();
        }
        Overlay::Picker { entries, cursor } => {
            match action {
                Action::Back | Action::OpenPicker | Action::Quit => app.overlay = Overlay::None,
                Action::Up | Action::Down => {
                    *cursor = wrap(*cursor, entries.len(), action == Action::Up)
                }
                Action::Confirm => return app.confirm_picker(),
                Action::Interrupt => return app.leave_or_ask(Leave::Quit),
                _ => {}
            }
            return Vec::new();
        }
        Overlay::Controllers { cursor } => {
            match action {
                Action::Back | Action::OpenControllers | Action::Quit => {
                    app.overlay = Overlay::None
                }
                Action::Up | Action::Down => *cursor = wrap(*cursor, n_kinds, action == Action::Up),
                Action::Confirm | Action::ToggleShown | Action::TogglePause => {
                    let c = *cursor;
                    app.toggle_shown(c);
                }
                Action::Interrupt => return app.leave_or_ask(Leave::Quit),
                _ => {}
            }
            return Vec::new();
        }
        Overlay::Input { text, .. } => {
            match action {
                Action::TextKey(c) if text.chars().count() < 40 => text.push(c),
                Action::TextBackspace => {
                    text.pop();
                }
                Action::Confirm => return app.confirm_input(),
                Action::Back => {
                    app.overlay = Overlay::None;
                    app.say("input cancelled", false);
                }
                Action::Interrupt => {
                    app.overlay = Overlay::None;
                    return app.leave_or_ask(Leave::Quit);
                }
                _ => {}
            }
            return Vec::new();
        }
        Overlay::Map => {
            let Some(sw) = app.sweep.as_deref_mut() else {
                app.overlay = Overlay::None;
                return Vec::new();
            };
            let (table, state) = (&sw.0, &mut sw.1);
            match action {
                Action::Up => state.move_by(table, 0, 1),
                Action::Down => state.move_by(table, 0, -1),
                Action::Left => state.move_by(table, -1, 0),
                Action::Right => state.move_by(table, 1, 0),
                Action::TextKey('m') => state.next_measure(),
                Action::TextKey('j') => state.toggle_joint(),
                Action::TextKey('c') => state.next_shown(table),
                Action::TextKey('l') => state.toggle_log(),
                Action::Confirm => {
                    if let Some(p) = state.enter(table) {
                        app.overlay = Overlay::None;
                        return app.leave_or_ask(Leave::OpenPoint {
                            preset: p.preset,
                            set: p.set,
                        });
                    }
                }
                Action::Back | Action::TextKey('q') => app.overlay = Overlay::None,
                Action::Interrupt => return app.leave_or_ask(Leave::Quit),
                _ => {}
            }
            return Vec::new();
        }
        Overlay::Leave { then } => {
            let then = then.clone();
            return match action {
                Action::TextKey('s' | 'S') => {
                    app.after_save = Some(then);
                    app.overlay = Overlay::None;
                    app.save()
                }
                Action::TextKey('d' | 'D') => app.leave(then),
                // A second Ctrl-C quits at once.
                Action::Interrupt => app.leave(Leave::Quit),
                Action::TextKey('c' | 'C') | Action::Back => {
                    app.overlay = Overlay::None;
                    app.say("cancelled: still here, tuning kept", false);
                    Vec::new()
                }
                _ => Vec::new(),
            };
        }
    }
    let tuning = app.focus == Panel::Tuning;
    match action {
        Action::Quit | Action::Back | Action::Interrupt => return app.leave_or_ask(Leave::Quit),
        Action::TogglePause => {
            app.paused = !app.paused;
            app.step_debt = 0.0;
            if !app.paused {
                app.pan_end_s = None;
            }
        }
        Action::Step { ms } => {
            let dt = app.lab.scenario().sim.dt_s;
            let n = ((f64::from(ms) * 1e-3 / dt).round() as u64).clamp(1, MAX_STEPS_PER_TICK);
            app.paused = true;
            app.advance(n);
        }
        Action::Faster => app.speed_idx = (app.speed_idx + 1).min(SPEEDS.len()),
        Action::Slower => app.speed_idx = app.speed_idx.saturating_sub(1),
        Action::Reset => {
            let out = app.record_effect(Event::Reset(true));
            app.restart();
            app.say("reset to t = 0", false);
            return out;
        }
        Action::OpenPicker => {
            return vec![Effect::ListPresets {
                dir: app.config.preset_dir.clone(),
            }];
        }
        Action::OpenControllers => app.overlay = Overlay::Controllers { cursor: 0 },
        Action::ToggleHelp => app.overlay = Overlay::Help { scroll: 0 },
        Action::FocusNext | Action::FocusPrev => {
            let panels = app.panels();
            let n = panels.len();
            let i = panels.iter().position(|&p| p == app.focus).unwrap_or(0);
            let step = if action == Action::FocusNext {
                1
            } else {
                n - 1
            };
            app.focus = panels[(i + step) % n];
        }
        Action::FocusTuning => app.focus = Panel::Tuning,
        Action::Joint(j) => app.joint = j.min(1),
        Action::Up | Action::Down => {
            if tuning {
                let n = app.tunables().len();
                app.tune_sel = wrap(app.tune_sel.min(n - 1), n, action == Action::Up);
            } else {
                app.joint = usize::from(action == Action::Down);
            }
        }
        Action::Left | Action::Right if tuning => {
            return app.nudge(action == Action::Right, false);
        }
        Action::Left | Action::Right => app.pan(action == Action::Right),
        Action::Nudge { up, big } => {
            if tuning {
                return app.nudge(up, big);
            }
            app.say("tuning: press t (or Tab to the tuning panel) first", false);
        }
        Action::RestoreParam => {
            if tuning {
                let key = app.tunable();
                if let Some(v) = key.number(&app.preset) {
                    return app.set_param(key, v);
                }
            }
        }
        Action::ZoomIn | Action::ZoomOut => app.zoom(action == Action::ZoomIn),
        Action::CycleErrorView => {
            app.error_view = match app.error_view {
                ErrorView::Own => ErrorView::Shared,
                ErrorView::Shared => ErrorView::Log,
                ErrorView::Log => ErrorView::Own,
            }
        }
        Action::ToggleCompensator => return app.toggle_compensator(),
        Action::ToggleFnnRange => app.fnn_full_range = !app.fnn_full_range,
        Action::ToggleInput => app.fnn_input = 1 - app.fnn_input.min(1),
        Action::Save => return app.save(),
        Action::ZoomPanel => app.zoomed = !app.zoomed,
        Action::OpenMap => {
            if app.sweep.is_some() {
                app.overlay = Overlay::Map;
            } else {
                app.say("no sweep to map: armlab tui --sweep FILE.csv", false);
            }
        }
        Action::Export => return app.export(),
        Action::Confirm => {
            if tuning {
                let key = app.tunable();
                let now = key.number(app.lab.scenario()).unwrap_or(0.0);
                app.overlay = Overlay::Input {
                    key,
                    text: format!("{now}"),
                };
            }
        }
        Action::Pasted { chars } => app.say(
            format!("paste ignored ({chars} characters): the workbench takes keys only"),
            false,
        ),
        Action::ToggleShown | Action::TextKey(_) | Action::TextBackspace => {}
        Action::Tick { .. }
        | Action::ExportDone(_)
        | Action::PresetsListed(_)
        | Action::PresetLoaded(_)
        | Action::PresetSaved(_)
        | Action::Notice { .. } => {}
    }
    Vec::new()
}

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

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::export::{ExportPlan, StepLog};
use crate::params::Key;
use crate::presets::{Entry, Loaded, Source};
use crate::report::Report;
use crate::sim::fnn::Fnn;
use crate::sim::{ByController, ControllerKind, Lab, LabStep, Scenario};
use history::{PeriodRms, Ring, Sample};

/// Speed settings (× real time); one past the last index is "max".
pub const SPEEDS: [f64; 11] = [0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0];
/// The default speed index (1× real time).
pub const DEFAULT_SPEED: usize = 3;
/// Plot samples are taken every this many seconds of simulated time.
pub const SAMPLE_EVERY_S: f64 = 0.01;
/// The plot window (s of simulated time).
pub const WINDOW_S: f64 = 10.0;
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
    /// Quit.
    Quit,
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
    /// Rows written so far, for the status line.
    pub progress: Arc<AtomicU64>,
}

impl ExportJob {
    /// Carries the export out (blocking: file I/O). Never overwrites a file.
    pub fn run(&self) -> Result<Vec<PathBuf>, String> {
        std::fs::create_dir_all(&self.dir).map_err(|e| format!("{}: {e}", self.dir.display()))?;
        let plan = ExportPlan::unique(&self.dir, &self.stem, &self.log.kinds());
        self.log
            .export(plan, false, &self.report, &self.progress)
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
    /// The FNN memberships.
    Fnn,
    /// The measures table.
    Metrics,
    /// Live parameter tuning.
    Tuning,
}

impl Panel {
    /// Every panel, in focus order.
    pub const ALL: [Panel; 5] = [
        Panel::Errors,
        Panel::Surface,
        Panel::Fnn,
        Panel::Metrics,
        Panel::Tuning,
    ];

    /// Title.
    pub fn title(self) -> &'static str {
        match self {
            Panel::Errors => "Errors",
            Panel::Surface => "Rule surface",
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
    /// The help, generated from the keymap.
    Help,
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
}

impl Default for Config {
    fn default() -> Self {
        Config {
            export_dir: PathBuf::from("exports"),
            preset_dir: Some(PathBuf::from("presets")),
            version: env!("CARGO_PKG_VERSION"),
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
    history: Ring<Sample>,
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
    /// The selected joint, 0 or 1.
    pub joint: usize,
    /// The FNN input shown, 0 (em) or 1 (ėm).
    pub fnn_input: usize,
    /// Index into [`App::tunables`].
    pub tune_sel: usize,
    /// The open overlay.
    pub overlay: Overlay,
    /// The status line.
    pub status: Option<Status>,
    /// Set when the user asked to quit.
    pub quit: bool,
    /// Session settings.
    pub config: Config,
    hidden: ByController<()>,
    exporting: Option<Exporting>,
    /// Set once the run since t = 0 has used a parameter that differs from the preset; only a
    /// reset (or restart) with every value back at the preset's clears it. See [`App::tuned`].
    tuned_since_reset: bool,
    step_debt: f64,
    sample_every: u64,
    lagging: bool,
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
        // Saturates for absurdly small dt; the ring's size is what matters and is bounded.
        let every = (SAMPLE_EVERY_S / dt).round();
        let sample_every = if every.is_finite() && every >= 1.0 {
            (every as u64).min(1 << 40)
        } else {
            1
        };
        let cap = (WINDOW_S / (sample_every as f64 * dt))
            .round()
            .clamp(2.0, 4096.0) as usize;
        let lab = Lab::new(scenario.clone());
        let kinds: Vec<ControllerKind> = lab.kinds().collect();
        let periods = PeriodRms::new(std::f64::consts::TAU, 64, kinds.iter().copied());
        let signals = lab.runs().map(|_, r| r.controller().signals());
        App {
            log: StepLog::new(dt, MAX_RECORDS, signals),
            fnn_initial: lab
                .has(ControllerKind::FuzzyFnn)
                .then(|| Fnn::new(&scenario.fnn)),
            lab,
            preset: scenario,
            stem: stem.to_string(),
            source: source.to_string(),
            history: Ring::new(cap),
            periods,
            paused: false,
            speed_idx: DEFAULT_SPEED,
            achieved_speed: 0.0,
            focus: Panel::Errors,
            joint: 0,
            fnn_input: 0,
            tune_sel: 0,
            overlay: Overlay::None,
            status: None,
            quit: false,
            config,
            hidden: ByController::new(),
            exporting: None,
            tuned_since_reset: false,
            step_debt: 0.0,
            sample_every,
            lagging: false,
        }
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

    /// Decimated samples for the plots (the last [`WINDOW_S`]).
    pub fn history(&self) -> &Ring<Sample> {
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

    /// The controllers the plots show, in display order (every one that runs, unless hidden).
    pub fn shown(&self) -> Vec<ControllerKind> {
        self.lab
            .kinds()
            .filter(|k| !self.hidden.contains(*k))
            .collect()
    }

    /// The panels this run has, in focus order: the rule surface only when a fuzzy controller
    /// runs, the FNN panel only when fuzzy + FNN does.
    pub fn panels(&self) -> Vec<Panel> {
        let fuzzy = self.lab.has(ControllerKind::FuzzyFnn) || self.lab.has(ControllerKind::Fuzzy);
        Panel::ALL
            .into_iter()
            .filter(|p| match p {
                Panel::Surface => fuzzy,
                Panel::Fnn => self.lab.has(ControllerKind::FuzzyFnn),
                _ => true,
            })
            .collect()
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
                let of = k.param.controllers;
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

    /// True when any parameter differs from the preset's now.
    pub fn values_tuned(&self) -> bool {
        Key::tunables()
            .iter()
            .any(|k| k.number(self.lab.scenario()) != k.number(&self.preset))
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

    /// Takes up to `n` lockstep steps, recording each.
    pub fn advance(&mut self, n: u64) -> u64 {
        let mut taken = 0;
        while taken < n {
            let Some(step) = self.lab.step() else { break };
            record(
                &mut self.log,
                &mut self.history,
                &mut self.periods,
                self.sample_every,
                step,
            );
            taken += 1;
        }
        taken
    }

    fn restart(&mut self) {
        self.lab.reset();
        self.history.clear();
        self.periods.clear();
        self.log.clear();
        self.step_debt = 0.0;
        self.tuned_since_reset = self.values_tuned();
    }

    fn load(&mut self, l: Loaded) {
        let fresh = App::new(l.scenario, &l.stem, &l.source, self.config.clone());
        let keep = (self.paused, self.speed_idx, self.focus, self.joint);
        // An export of the previous preset still being written stays the one under way.
        let exporting = self.exporting.take();
        *self = fresh;
        (self.paused, self.speed_idx, self.focus, self.joint) = keep;
        self.exporting = exporting;
    }

    fn say(&mut self, text: impl Into<String>, error: bool) {
        // File names and preset text in a message are shown with control characters escaped.
        let text: String = text.into();
        self.status = Some(Status {
            text: crate::fmt::printable(&text).into_owned(),
            error,
        });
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

    fn nudge(&mut self, up: bool, big: bool) {
        let key = self.tunable();
        let Some(v) = key.number(self.lab.scenario()) else {
            return;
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
            Some(why) => self.refuse(key, &format!("{} is {why}", fmt_value(new))),
            None => self.set_param(key, new),
        }
    }

    /// Applies `v` to `key` if the scenario stays valid; otherwise keeps the old value and says
    /// why.
    fn set_param(&mut self, key: Key, v: f64) {
        if !v.is_finite() {
            self.refuse(key, &format!("{v} is not a finite number"));
            return;
        }
        let mut copy = self.lab.scenario().clone();
        if let Err(e) = key.set_number(&mut copy, v) {
            self.refuse(key, &e);
            return;
        }
        if let Some(problem) = crate::preset::validate(&copy).into_iter().next() {
            self.refuse(key, &problem.to_string());
            return;
        }
        self.lab.retune(&copy);
        if self.values_tuned() {
            self.tuned_since_reset = true;
        } else if self.lab.steps_taken() == 0 {
            // Back at the preset before any step ran: nothing ran tuned.
            self.tuned_since_reset = false;
        }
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
        vec![Effect::Export(Box::new(ExportJob {
            dir: self.config.export_dir.clone(),
            stem,
            log: self.log.clone(),
            report: Report::new(&self.source, &self.lab),
            progress,
        }))]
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
        vec![Effect::LoadPreset(entry.source)]
    }

    fn preset_loaded(&mut self, result: Result<Loaded, String>) {
        match result {
            Ok(l) => {
                let source = l.source.clone();
                self.load(l);
                self.say(format!("opened {source}"), false);
            }
            Err(msg) => {
                let first = msg.lines().next().unwrap_or("").to_string();
                self.say(format!("cannot open: {first}"), true);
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
}

/// One lockstep step into the export log, the period RMS and (every `sample_every` steps) the
/// plot history.
fn record(
    log: &mut StepLog,
    history: &mut Ring<Sample>,
    periods: &mut PeriodRms,
    sample_every: u64,
    step: &LabStep,
) {
    log.push(step);
    let sample = Sample::from_step(step);
    periods.push(&sample);
    if step.k.is_multiple_of(sample_every) {
        history.push(sample);
    }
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
        Action::PresetLoaded(r) => {
            app.preset_loaded(*r);
            return Vec::new();
        }
        _ => {}
    }
    // Overlays take the keys they understand first.
    let n_kinds = app.lab.kinds().count();
    match (&mut app.overlay, &action) {
        (Overlay::Help, Action::ToggleHelp | Action::Back) => {
            app.overlay = Overlay::None;
            return Vec::new();
        }
        (Overlay::Picker { .. } | Overlay::Controllers { .. }, Action::Back)
        | (Overlay::Picker { .. }, Action::OpenPicker)
        | (Overlay::Controllers { .. }, Action::OpenControllers) => {
            app.overlay = Overlay::None;
            return Vec::new();
        }
        (Overlay::Picker { entries, cursor }, Action::Up | Action::Down) => {
            *cursor = wrap(*cursor, entries.len(), action == Action::Up);
            return Vec::new();
        }
        (Overlay::Controllers { cursor }, Action::Up | Action::Down) => {
            *cursor = wrap(*cursor, n_kinds, action == Action::Up);
            return Vec::new();
        }
        (Overlay::Picker { .. }, Action::Confirm) => return app.confirm_picker(),
        (
            Overlay::Controllers { cursor },
            Action::Confirm | Action::ToggleShown | Action::TogglePause,
        ) => {
            let c = *cursor;
            app.toggle_shown(c);
            return Vec::new();
        }
        _ => {}
    }
    match action {
        Action::Quit | Action::Back => app.quit = true,
        Action::TogglePause => {
            app.paused = !app.paused;
            app.step_debt = 0.0;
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
            app.restart();
            app.say("reset to t = 0", false);
        }
        Action::OpenPicker => {
            return vec![Effect::ListPresets {
                dir: app.config.preset_dir.clone(),
            }];
        }
        Action::OpenControllers => app.overlay = Overlay::Controllers { cursor: 0 },
        Action::ToggleShown => {}
        Action::ToggleHelp => app.overlay = Overlay::Help,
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
            if app.focus == Panel::Tuning {
                let n = app.tunables().len();
                app.tune_sel = wrap(app.tune_sel.min(n - 1), n, action == Action::Up);
            } else {
                app.joint = usize::from(action == Action::Down);
            }
        }
        Action::Nudge { up, big } => {
            if app.focus == Panel::Tuning {
                app.nudge(up, big);
            } else {
                app.say("tuning: press t (or Tab to the tuning panel) first", false);
            }
        }
        Action::RestoreParam => {
            if app.focus == Panel::Tuning {
                let key = app.tunable();
                if let Some(v) = key.number(&app.preset) {
                    app.set_param(key, v);
                }
            }
        }
        Action::ToggleInput => app.fnn_input = 1 - app.fnn_input.min(1),
        Action::Export => return app.export(),
        Action::Confirm => {}
        Action::Pasted { chars } => app.say(
            format!("paste ignored ({chars} characters): the workbench takes keys only"),
            false,
        ),
        Action::Tick {
            dt_wall_s,
            max_steps,
        } => app.tick(dt_wall_s, max_steps),
        Action::ExportDone(_) | Action::PresetsListed(_) | Action::PresetLoaded(_) => {}
    }
    Vec::new()
}

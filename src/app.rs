//! The workbench's state and the one function that changes it: [`update`]`(&mut App, Action)`.
//!
//! Keys become [`Action`]s through the [`keymap`]; the wall clock enters as
//! [`Action::Tick`] (so tests drive simulated time exactly); the UI only reads an `&App`.

pub mod history;
pub mod keymap;

use std::path::{Path, PathBuf};

use crate::export::{CsvSink, ExportPlan};
use crate::report::Report;
use crate::sim::fnn::Fnn;
use crate::sim::{ControllerKind, Lab, LabStep, RunStatus, Scenario, Tunable};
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

/// Everything a key (or the clock) can ask for.
#[derive(Clone, Copy, Debug, PartialEq)]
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
    /// Previous joint, parameter or picker entry.
    Up,
    /// Next joint, parameter or picker entry.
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
    /// Picker: open the selected entry.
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
    /// In focus order.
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

    fn index(self) -> usize {
        Panel::ALL.iter().position(|&p| p == self).unwrap_or(0)
    }
}

/// Where a preset comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum PresetSource {
    /// A built-in stem.
    Builtin(&'static str),
    /// A file.
    File(PathBuf),
}

/// One entry of the preset picker.
#[derive(Clone, Debug, PartialEq)]
pub struct PickerEntry {
    /// What the list shows.
    pub label: String,
    /// What opening it loads.
    pub source: PresetSource,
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
        /// Entries: presets/ files first, then the built-ins.
        entries: Vec<PickerEntry>,
        /// The selected entry.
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

/// The workbench state.
pub struct App {
    /// The lab being run (read by the UI, stepped only here).
    pub lab: Lab,
    /// The preset as loaded, before any tuning.
    pub preset: Scenario,
    /// The preset's file stem (export names).
    pub stem: String,
    /// How the preset was named (path or built-in stem).
    pub source: String,
    /// The FNN as initialised, to draw under the learned one.
    pub fnn_initial: Fnn,
    /// Decimated samples for the plots (the last [`WINDOW_S`]).
    pub history: Ring<Sample>,
    /// RMS error per trajectory period.
    pub periods: PeriodRms,
    /// Every step so far, for export (at most [`MAX_RECORDS`]).
    pub records: Vec<LabStep>,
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
    /// Index into [`Tunable::ALL`].
    pub tune_sel: usize,
    /// The open overlay.
    pub overlay: Overlay,
    /// The status line.
    pub status: Option<Status>,
    /// Set when the user asked to quit.
    pub quit: bool,
    /// Session settings.
    pub config: Config,
    /// Set once the run since t = 0 has used a parameter that differs from the preset; only a
    /// reset (or restart) with every value back at the preset's clears it. See [`App::tuned`].
    tuned_since_reset: bool,
    step_debt: f64,
    sample_every: u64,
}

impl App {
    /// A paused-or-running workbench at t = 0 on `scenario`.
    pub fn new(scenario: Scenario, stem: &str, source: &str, config: Config) -> Self {
        let dt = scenario.sim.dt_s;
        let sample_every = ((SAMPLE_EVERY_S / dt).round() as u64).max(1);
        let cap = ((WINDOW_S / (sample_every as f64 * dt)).round() as usize).max(2);
        let periods = (scenario.sim.duration_s / std::f64::consts::TAU).ceil() as usize + 1;
        let records = (scenario.sim.steps() as usize).min(MAX_RECORDS);
        App {
            lab: Lab::new(scenario.clone()),
            fnn_initial: Fnn::new(&scenario.fnn),
            preset: scenario,
            stem: stem.to_string(),
            source: source.to_string(),
            history: Ring::new(cap),
            periods: PeriodRms::new(std::f64::consts::TAU, periods.min(64)),
            records: Vec::with_capacity(records),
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
            tuned_since_reset: false,
            step_debt: 0.0,
            sample_every,
        }
    }

    /// The speed setting: `Some(× real time)`, or `None` for max.
    pub fn speed(&self) -> Option<f64> {
        SPEEDS.get(self.speed_idx).copied()
    }

    /// True while simulated time advances with the clock.
    pub fn running(&self) -> bool {
        !self.paused && !self.lab.finished()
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
        Tunable::ALL
            .iter()
            .any(|p| p.get(self.lab.scenario()) != p.get(&self.preset))
    }

    /// The selected tunable.
    pub fn tunable(&self) -> Tunable {
        Tunable::ALL[self.tune_sel.min(Tunable::ALL.len() - 1)]
    }

    /// Whether either controller diverged.
    pub fn any_diverged(&self) -> bool {
        ControllerKind::ALL
            .iter()
            .any(|&k| matches!(self.lab.status(k), RunStatus::Diverged { .. }))
    }

    /// Takes up to `n` lockstep steps, recording each.
    pub fn advance(&mut self, n: u64) -> u64 {
        let mut taken = 0;
        while taken < n {
            let Some(step) = self.lab.step() else { break };
            self.record(&step);
            taken += 1;
        }
        taken
    }

    fn record(&mut self, step: &LabStep) {
        if self.records.len() < MAX_RECORDS {
            self.records.push(*step);
        }
        let k = step
            .fuzzy_fnn
            .or(step.computed_torque)
            .map(|r| r.k)
            .unwrap_or(0);
        let Some(sample) = Sample::from_step(step, self.lab.ff.controller.signals()) else {
            return;
        };
        self.periods.push(sample.t_s, &sample.e);
        if k.is_multiple_of(self.sample_every) {
            self.history.push(sample);
        }
    }

    fn restart(&mut self, scenario: Scenario) {
        self.lab = Lab::new(scenario);
        self.history.clear();
        self.periods.clear();
        self.records.clear();
        self.step_debt = 0.0;
        self.tuned_since_reset = self.values_tuned();
    }

    fn load(&mut self, scenario: Scenario, stem: &str, source: &str) {
        let fresh = App::new(scenario, stem, source, self.config.clone());
        let keep = (self.paused, self.speed_idx, self.focus, self.joint);
        *self = fresh;
        (self.paused, self.speed_idx, self.focus, self.joint) = keep;
    }

    fn say(&mut self, text: impl Into<String>, error: bool) {
        self.status = Some(Status {
            text: text.into(),
            error,
        });
    }

    fn tick(&mut self, dt_wall_s: f64, max_steps: u64) {
        if !self.running() || dt_wall_s.is_nan() || dt_wall_s <= 0.0 {
            return;
        }
        let dt = self.lab.scenario().sim.dt_s;
        let want = match self.speed() {
            Some(s) => {
                self.step_debt += s * dt_wall_s / dt;
                // A hair of tolerance, so that ten ticks of 0.1 step make one step.
                let n = (self.step_debt + 1e-9).floor();
                self.step_debt -= n;
                n as u64
            }
            None => max_steps,
        };
        if want > max_steps {
            // The machine cannot keep up: drop the backlog rather than pile it up.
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
        let p = self.tunable();
        let v = p.get(self.lab.scenario());
        let f = if big { 2.0 } else { 1.1 };
        let new = if v == 0.0 {
            if up { default_step(p) } else { 0.0 }
        } else if up {
            v * f
        } else {
            let n = v / f;
            if p == Tunable::B && n.abs() < 1.0 {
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
            Some(why) => self.refuse(p, &format!("{} is {why}", fmt_value(new))),
            None => self.set_param(p, new),
        }
    }

    /// Applies `v` to `p` if the scenario stays valid; otherwise keeps the old value and says why.
    fn set_param(&mut self, p: Tunable, v: f64) {
        if !v.is_finite() {
            self.refuse(p, &format!("{v} is not a finite number"));
            return;
        }
        let mut copy = self.lab.scenario().clone();
        p.set(&mut copy, v);
        if let Some(problem) = crate::preset::validate(&copy).into_iter().next() {
            self.refuse(p, &problem.to_string());
            return;
        }
        self.lab.tune(p, v);
        if self.values_tuned() {
            self.tuned_since_reset = true;
        } else if self.lab.steps_taken() == 0 {
            // Back at the preset before any step ran: nothing ran tuned.
            self.tuned_since_reset = false;
        }
        let preset = p.get(&self.preset);
        self.say(
            format!(
                "{} = {} {} (preset {})",
                p.key(),
                fmt_value(v),
                p.unit(),
                fmt_value(preset)
            ),
            false,
        );
    }

    fn refuse(&mut self, p: Tunable, why: &str) {
        let now = p.get(self.lab.scenario());
        self.say(
            format!(
                "{} refused: {why}; kept {} {}",
                p.key(),
                fmt_value(now),
                p.unit()
            ),
            true,
        );
    }

    fn export(&mut self) {
        if self.records.is_empty() {
            self.say("nothing to export yet: run or step first", true);
            return;
        }
        let dir = self.config.export_dir.clone();
        if let Err(e) = std::fs::create_dir_all(&dir) {
            self.say(format!("export failed: {}: {e}", dir.display()), true);
            return;
        }
        let stem = if self.tuned() {
            format!("{}-tuned", self.stem)
        } else {
            self.stem.clone()
        };
        let plan = ExportPlan::unique(&dir, &stem);
        let shown = plan.dir.join(format!("{}-*.csv", plan.stem));
        let result = CsvSink::create(plan, false).and_then(|mut sink| {
            for s in &self.records {
                sink.push(s)?;
            }
            sink.finish(&Report::new(&self.source, &self.lab))
        });
        match result {
            Ok(_) => {
                let t = self
                    .records
                    .last()
                    .and_then(|s| s.fuzzy_fnn.or(s.computed_torque))
                    .map(|r| r.t_s)
                    .unwrap_or(0.0);
                let n = self.records.len();
                let total = self.lab.steps_taken();
                let text = if (n as u64) < total {
                    // The history is full: the CSVs hold the first steps only, while the sidecar's
                    // measures (from the live lab) cover the whole run so far. Say so.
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

    fn open_picker(&mut self) {
        let mut entries = Vec::new();
        if let Some(dir) = &self.config.preset_dir {
            entries.extend(list_presets(dir));
        }
        for (stem, _) in crate::preset::BUILTIN {
            entries.push(PickerEntry {
                label: format!("{stem} (built-in)"),
                source: PresetSource::Builtin(stem),
            });
        }
        let cursor = entries
            .iter()
            .position(|e| match &e.source {
                PresetSource::Builtin(s) => *s == self.stem,
                PresetSource::File(_) => false,
            })
            .unwrap_or(0);
        self.overlay = Overlay::Picker { entries, cursor };
    }

    fn confirm_picker(&mut self) {
        let Overlay::Picker { entries, cursor } = &self.overlay else {
            return;
        };
        let Some(entry) = entries.get(*cursor).cloned() else {
            return;
        };
        self.overlay = Overlay::None;
        let loaded = match &entry.source {
            PresetSource::Builtin(stem) => crate::preset::builtin(stem)
                .ok_or_else(|| format!("{stem}: no such built-in preset"))
                .and_then(|t| {
                    crate::preset::parse(t).map_err(|e| crate::cli::preset_message(stem, &e))
                })
                .map(|s| (s, stem.to_string(), stem.to_string())),
            PresetSource::File(p) => {
                let arg = p.to_string_lossy().into_owned();
                crate::cli::load_preset(&arg).map(|l| (l.scenario, l.stem, l.source))
            }
        };
        match loaded {
            Ok((scn, stem, source)) => {
                self.load(scn, &stem, &source);
                self.say(format!("opened {source}"), false);
            }
            Err(msg) => {
                let first = msg.lines().next().unwrap_or("").to_string();
                self.say(format!("cannot open: {first}"), true);
            }
        }
    }
}

/// The `*.toml` files of `dir`, sorted; none when it cannot be read.
pub fn list_presets(dir: &Path) -> Vec<PickerEntry> {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| PickerEntry {
            label: p.display().to_string(),
            source: PresetSource::File(p),
        })
        .collect()
}

fn default_step(p: Tunable) -> f64 {
    match p {
        Tunable::B => 10.0,
        Tunable::EtaW | Tunable::EtaM | Tunable::EtaSigma => 1e-3,
        _ => 1.0,
    }
}

/// A parameter value with four significant figures.
pub fn fmt_value(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.3e}")
    } else {
        let digits = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
        format!("{v:.digits$}")
    }
}

/// Applies one action. The only place the workbench state changes.
pub fn update(app: &mut App, action: Action) {
    // Overlays take the keys they understand first.
    match (&mut app.overlay, action) {
        (Overlay::Help, Action::ToggleHelp | Action::Back) => {
            app.overlay = Overlay::None;
            return;
        }
        (Overlay::Picker { .. }, Action::Back | Action::OpenPicker) => {
            app.overlay = Overlay::None;
            return;
        }
        (Overlay::Picker { entries, cursor }, Action::Up) => {
            *cursor = cursor
                .checked_sub(1)
                .unwrap_or(entries.len().saturating_sub(1));
            return;
        }
        (Overlay::Picker { entries, cursor }, Action::Down) => {
            *cursor = if *cursor + 1 >= entries.len() {
                0
            } else {
                *cursor + 1
            };
            return;
        }
        (Overlay::Picker { .. }, Action::Confirm) => {
            app.confirm_picker();
            return;
        }
        _ => {}
    }
    match action {
        Action::Quit => app.quit = true,
        Action::Back => app.quit = true,
        Action::TogglePause => {
            app.paused = !app.paused;
            app.step_debt = 0.0;
        }
        Action::Step { ms } => {
            let dt = app.lab.scenario().sim.dt_s;
            let n = ((f64::from(ms) * 1e-3 / dt).round() as u64).max(1);
            app.paused = true;
            app.advance(n);
        }
        Action::Faster => app.speed_idx = (app.speed_idx + 1).min(SPEEDS.len()),
        Action::Slower => app.speed_idx = app.speed_idx.saturating_sub(1),
        Action::Reset => {
            let scn = app.lab.scenario().clone();
            app.restart(scn);
            app.say("reset to t = 0", false);
        }
        Action::OpenPicker => app.open_picker(),
        Action::ToggleHelp => app.overlay = Overlay::Help,
        Action::FocusNext => app.focus = Panel::ALL[(app.focus.index() + 1) % Panel::ALL.len()],
        Action::FocusPrev => {
            app.focus = Panel::ALL[(app.focus.index() + Panel::ALL.len() - 1) % Panel::ALL.len()]
        }
        Action::FocusTuning => app.focus = Panel::Tuning,
        Action::Joint(j) => app.joint = j.min(1),
        Action::Up => {
            if app.focus == Panel::Tuning {
                app.tune_sel = app
                    .tune_sel
                    .checked_sub(1)
                    .unwrap_or(Tunable::ALL.len() - 1);
            } else {
                app.joint = 0;
            }
        }
        Action::Down => {
            if app.focus == Panel::Tuning {
                app.tune_sel = (app.tune_sel + 1) % Tunable::ALL.len();
            } else {
                app.joint = 1;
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
                let p = app.tunable();
                let v = p.get(&app.preset);
                app.set_param(p, v);
            }
        }
        Action::ToggleInput => app.fnn_input = 1 - app.fnn_input.min(1),
        Action::Export => app.export(),
        Action::Confirm => {}
        Action::Pasted { chars } => app.say(
            format!("paste ignored ({chars} characters): the workbench takes keys only"),
            false,
        ),
        Action::Tick {
            dt_wall_s,
            max_steps,
        } => app.tick(dt_wall_s, max_steps),
    }
}

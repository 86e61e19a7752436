//! The simulation session: the lab on its preset, what the run has recorded (the step log, the
//! plot history, the RMS per period), the tuning (changes since t = 0, what was saved, the tuned
//! mark), a replay's queue, the export under way, and the [`Clock`] that paces it all.

use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use super::action::ExportJob;
use super::history::{PeriodLog, PlotSample, PlotTrace};
use super::settle::SettleGate;
use super::trail::ArmTrail;
use crate::files::export::StepLog;
use crate::files::journal::{self, Event};
use crate::preset::Case;
use crate::report::Report;
use crate::schema::Key;
use crate::sim::fnn::Fnn;
use crate::sim::{ControllerKind, Lab, LabStep, Scenario};

/// Speed settings (× real time); one past the last index is "max".
pub const SPEEDS: [f64; 11] = [0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0];
/// The default speed index (1× real time).
pub const DEFAULT_SPEED: usize = 3;
/// Plot samples are taken every this many seconds of simulated time.
pub const SAMPLE_EVERY_S: f64 = 0.01;
/// Samples the plot history keeps before it halves its resolution (the whole run stays).
pub const TRACE_CAP: usize = 8192;
/// The export history holds at most this many steps (the first ones of a very long run).
pub const MAX_RECORDS: usize = 400_000;
/// The most samples one tick may take whatever the speed: a safety net against a wall clock
/// that jumps (the edge adapts the budget it passes to the machine's speed).
pub const MAX_STEPS_PER_TICK: u64 = 2_000_000;

/// How simulated time follows the wall clock: the pause, the speed setting, the steps owed and
/// the speed reached.
///
/// Speed and pause belong to the session, not to the view. They decide which steps run and
/// when, which the view never does: a tick turns wall time × speed into steps owed, a replay
/// pauses the run where its recording ended (and applies its events only while running), and
/// `running()` gates the clock for the edge. The view only decides how those steps are drawn.
/// Like the user's view choices they outlive the session's preset: opening another one keeps
/// the pause and the speed, and starts the owed steps and the speed reached afresh.
#[derive(Clone, Debug)]
pub struct Clock {
    /// Paused by the user (or by the end of a replay).
    pub paused: bool,
    /// Index into [`SPEEDS`]; `SPEEDS.len()` is max.
    pub speed_idx: usize,
    /// Simulated seconds per wall second over the last ticks (what "max" achieves).
    achieved_speed: f64,
    /// Fractional steps owed to the wall clock.
    step_debt: f64,
    /// The last tick could not take every step the speed asked for.
    lagging: bool,
}

impl Clock {
    fn new() -> Self {
        Clock {
            paused: false,
            speed_idx: DEFAULT_SPEED,
            achieved_speed: 0.0,
            step_debt: 0.0,
            lagging: false,
        }
    }

    /// The same pause and speed, nothing owed and nothing reached yet.
    fn carried(&self) -> Self {
        Clock {
            paused: self.paused,
            speed_idx: self.speed_idx,
            ..Clock::new()
        }
    }

    /// The speed setting: `Some(× real time)`, or `None` for max.
    pub fn speed(&self) -> Option<f64> {
        SPEEDS.get(self.speed_idx).copied()
    }

    /// Simulated seconds per wall second over the last ticks.
    pub fn achieved_speed(&self) -> f64 {
        self.achieved_speed
    }

    /// Pause ↔ run; nothing stays owed.
    pub fn toggle_pause(&mut self) {
        self.paused = !self.paused;
        self.step_debt = 0.0;
    }

    /// The next speed setting (up to max).
    pub fn faster(&mut self) {
        self.speed_idx = (self.speed_idx + 1).min(SPEEDS.len());
    }

    /// The previous speed setting.
    pub fn slower(&mut self) {
        self.speed_idx = self.speed_idx.saturating_sub(1);
    }

    /// The steps of `dt` a tick of `dt_wall_s` takes at the speed set, at most `max_steps`
    /// (every one at "max"). When the machine cannot keep up, the backlog is dropped rather
    /// than piled up, and the clock says it lags.
    fn steps_due(&mut self, dt_wall_s: f64, dt: f64, max_steps: u64) -> u64 {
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
        self.lagging = want > max_steps && self.speed().is_some();
        if want > max_steps {
            self.step_debt = 0.0;
        }
        want.min(max_steps)
    }

    /// Notes that a tick of `dt_wall_s` took `taken` steps of `dt`.
    fn took(&mut self, taken: u64, dt: f64, dt_wall_s: f64) {
        let inst = taken as f64 * dt / dt_wall_s;
        self.achieved_speed = if self.achieved_speed > 0.0 {
            0.8 * self.achieved_speed + 0.2 * inst
        } else {
            inst
        };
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

/// The simulation session: one preset run in the lab, and everything recorded of it.
#[derive(Debug)]
pub struct Session {
    lab: Lab,
    preset: Scenario,
    /// The preset as read, before `--set` or a sweep cell's values: what [`Session::case`]
    /// is taken against.
    origin: Scenario,
    /// What the lab's scenario is against `origin`, kept up to date with every change.
    case: Case,
    stem: String,
    source: String,
    fnn_initial: Option<Fnn>,
    history: PlotTrace,
    periods: PeriodLog,
    trail: ArmTrail,
    log: StepLog,
    /// Which joints' msse and ts the live measures show yet.
    settle: SettleGate,
    /// This run's parameter changes since t = 0, and its values at t = 0.
    changes: Vec<journal::Entry>,
    initial: Scenario,
    /// The values at the last save (`w`); unsaved tuning is a difference from these.
    saved: Option<Scenario>,
    /// Set once the run since t = 0 has used a parameter that differs from the preset; only a
    /// reset (or restart) with every value back at the preset's clears it. See
    /// [`Session::tuned`].
    tuned_since_reset: bool,
    /// Recorded events still to apply (`tui --replay`), in order.
    replay: VecDeque<journal::Entry>,
    exporting: Option<Exporting>,
    clock: Clock,
}

impl Session {
    /// A running session at t = 0 on `scenario`. What the header shows of the preset (its name,
    /// stem and source) is kept with control characters escaped: a preset cannot write escape
    /// codes to the terminal.
    /// `origin` is the preset as read when `scenario` was changed from it (`None`: it is
    /// `scenario`); the scenario's `[paper]` is made its own case's.
    pub fn new(scenario: Scenario, origin: Option<Scenario>, stem: &str, source: &str) -> Self {
        let mut scenario = scenario;
        scenario.name = crate::fmt::printable(&scenario.name).into_owned();
        let origin = origin.unwrap_or_else(|| scenario.clone());
        crate::preset::case::settle(&mut scenario, &origin);
        let case = Case::of(&scenario, &origin);
        let dt = scenario.sim.dt_s;
        let sample_every = sample_every(dt);
        let lab = Lab::new(scenario.clone());
        let kinds: Vec<ControllerKind> = lab.kinds().collect();
        let period = scenario.trajectory.period_s();
        let periods = PeriodLog::new(period, 64, kinds.iter().copied());
        let signals = lab.signal_defs();
        let trail = ArmTrail::new(kinds.iter().copied(), sample_every, dt);
        Session {
            log: StepLog::new(dt, MAX_RECORDS, signals),
            settle: SettleGate::new(&lab),
            fnn_initial: lab
                .has(ControllerKind::FuzzyFnn)
                .then(|| Fnn::new(&scenario.ctl.fnn)),
            lab,
            initial: scenario.clone(),
            preset: scenario,
            origin,
            case,
            stem: crate::fmt::printable(stem).into_owned(),
            source: crate::fmt::printable(source).into_owned(),
            history: PlotTrace::new(sample_every, TRACE_CAP),
            periods,
            trail,
            changes: Vec::new(),
            saved: None,
            tuned_since_reset: false,
            replay: VecDeque::new(),
            exporting: None,
            clock: Clock::new(),
        }
    }

    /// Takes over from `old` what outlives a preset: the clock's pause and speed, and an
    /// export of the previous preset still being written (it stays the one under way).
    pub(super) fn carry_over(&mut self, old: &mut Session) {
        self.clock = old.clock.carried();
        self.exporting = old.exporting.take();
    }

    /// The lab being run.
    pub fn lab(&self) -> &Lab {
        &self.lab
    }

    /// The preset as loaded, before any tuning.
    pub fn preset(&self) -> &Scenario {
        &self.preset
    }

    /// The preset as read, before `--set` or a sweep cell's values (what the case is taken
    /// against, and the run `B` pins).
    pub fn origin(&self) -> &Scenario {
        &self.origin
    }

    /// The preset's file stem (export names).
    pub fn stem(&self) -> &str {
        &self.stem
    }

    /// How the preset was named (path or built-in stem).
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The FNN as initialised, to draw beside the learned one (when fuzzy + FNN runs).
    pub fn fnn_initial(&self) -> Option<&Fnn> {
        self.fnn_initial.as_ref()
    }

    /// The plot history: the whole run so far, decimated.
    pub fn history(&self) -> &PlotTrace {
        &self.history
    }

    /// Simulated time of the last plotted sample (0 before the first).
    pub fn now_s(&self) -> f64 {
        self.history.last().map_or(0.0, |s| s.t_s)
    }

    /// RMS error per trajectory period.
    pub fn periods(&self) -> &PeriodLog {
        &self.periods
    }

    /// Each controller's joint angles over the last [`TRAIL_S`](super::trail::TRAIL_S) s.
    pub fn trail(&self) -> &ArmTrail {
        &self.trail
    }

    /// Every step so far, as an export writes it (at most [`MAX_RECORDS`]).
    pub fn log(&self) -> &StepLog {
        &self.log
    }

    /// This run's parameter changes since t = 0, with their steps.
    pub fn changes(&self) -> &[journal::Entry] {
        &self.changes
    }

    /// The export under way, if any.
    pub fn exporting(&self) -> Option<&Exporting> {
        self.exporting.as_ref()
    }

    /// The clock.
    pub fn clock(&self) -> &Clock {
        &self.clock
    }

    /// The clock, to pause or change the speed (through [`update`](crate::app::update())).
    pub(super) fn clock_mut(&mut self) -> &mut Clock {
        &mut self.clock
    }

    /// True while simulated time advances with the wall clock.
    pub fn running(&self) -> bool {
        !self.clock.paused && !self.lab.finished()
    }

    /// True when the last tick could not take every step the speed asked for: simulated time
    /// runs slower than the setting.
    pub fn lagging(&self) -> bool {
        self.clock.lagging && self.running()
    }

    /// The steps a tick of `dt_wall_s` owes, at most `max_steps` (see [`Clock`]).
    pub(super) fn steps_due(&mut self, dt_wall_s: f64, max_steps: u64) -> u64 {
        let dt = self.lab.scenario().sim.dt_s;
        self.clock.steps_due(dt_wall_s, dt, max_steps)
    }

    /// Notes that a tick of `dt_wall_s` took `taken` steps of `dt`.
    pub(super) fn took(&mut self, taken: u64, dt: f64, dt_wall_s: f64) {
        self.clock.took(taken, dt, dt_wall_s);
    }

    /// Queues a recorded session's events, to be applied at their steps.
    pub fn play(&mut self, entries: Vec<journal::Entry>) {
        self.replay = entries.into();
    }

    /// Events of a replay still to come.
    pub fn replay_pending(&self) -> usize {
        self.replay.len()
    }

    /// The replay's whole queue, taken out (to survive a reload).
    pub(super) fn take_replay(&mut self) -> VecDeque<journal::Entry> {
        std::mem::take(&mut self.replay)
    }

    /// Puts a replay's queue back.
    pub(super) fn put_replay(&mut self, replay: VecDeque<journal::Entry>) {
        self.replay = replay;
    }

    /// The replay's next event, taken, when it is due at this step. While paused, the end of
    /// the recording is never due (the run stays where the recording ended).
    pub(super) fn due_event(&mut self) -> Option<journal::Entry> {
        let k = self.lab.steps_taken();
        if self.replay.front().is_none_or(|e| e.k != k) || self.clock.paused && self.replay_ended()
        {
            return None;
        }
        self.replay.pop_front()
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

    /// One lockstep step, recorded into the export log, the period RMS and the plot history;
    /// false when the run is over.
    pub(super) fn step(&mut self) -> bool {
        let Some(step) = self.lab.step() else {
            return false;
        };
        record(&mut self.log, &mut self.history, &mut self.periods, step);
        self.trail.offer(step);
        self.settle.after_step(&self.lab);
        true
    }

    /// Which joints' msse and ts the live measures show yet (see [`SettleGate`]).
    pub fn settle(&self) -> &SettleGate {
        &self.settle
    }

    /// Back to t = 0 with the current parameters: the record starts again, and the tuned mark
    /// holds only when those parameters differ from the preset's.
    pub(super) fn restart(&mut self) {
        self.lab.reset();
        self.history.clear();
        self.periods.clear();
        self.trail.clear();
        self.log.clear();
        self.settle.clear();
        self.clock.step_debt = 0.0;
        self.changes.clear();
        self.initial = self.lab.scenario().clone();
        self.tuned_since_reset = self.values_tuned();
    }

    /// Applies a `KEY=VALUE` change through the journal's own path (so a replay computes the
    /// same), notes it among this run's changes, and keeps the tuned mark right.
    pub(super) fn apply_set(&mut self, set: &str) -> Result<(), String> {
        journal::apply_set(&mut self.lab, set, &self.origin).map_err(|e| e.to_string())?;
        self.case = Case::of(self.lab.scenario(), &self.origin);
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

    /// Notes that the current values were saved.
    pub(super) fn mark_saved(&mut self) {
        self.saved = Some(self.lab.scenario().clone());
    }

    /// What the run's values are against the preset as read: the keys that differ, and the
    /// paper's numbers of this case ([`Case::of`]).
    pub fn case(&self) -> &Case {
        &self.case
    }

    /// The preset file `w` writes: the current parameters in the preset schema, with comments
    /// naming the origin, armlab's `version` and every changed key (old → new). The paper's
    /// numbers are those of the current values' case ([`Case`]), none when it has none.
    pub fn preset_text(&self, version: &str) -> String {
        let mut scn = self.lab.scenario().clone();
        let mut head = vec![
            "# armlab preset, saved from the workbench".to_string(),
            format!(
                "# origin: {}",
                crate::fmt::printable(&self.source).into_owned()
            ),
            format!("# armlab {version}"),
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
        if self.origin.paper.is_some() && scn.paper != self.origin.paper {
            head.push(match &scn.paper {
                None => format!(
                    "# the origin's [paper] numbers are left out: they are of its own case, not of {}",
                    self.case.summary()
                ),
                Some(p) => format!(
                    "# [paper] is this case's (Table {}), the rows of the controllers whose keys are the paper's",
                    p.table.map_or("-".into(), |t| t.to_string())
                ),
            });
        }
        scn.name = format!("{} (tuned)", scn.name.trim_end_matches(" (tuned)"));
        let body = toml::to_string(&scn).unwrap_or_else(|e| format!("# cannot write: {e}\n"));
        format!("{}\n\n{body}", head.join("\n"))
    }

    /// Starts an export of the log so far into `dir` as `stem`: the job for the edge, with the
    /// session's report, changes and initial values; the session notes it is under way.
    pub(super) fn start_export(&mut self, dir: PathBuf, stem: String) -> ExportJob {
        let progress = Arc::new(AtomicU64::new(0));
        self.exporting = Some(Exporting {
            progress: progress.clone(),
            rows: self.log.rows(),
            steps: (self.log.len(), self.lab.steps_taken()),
        });
        ExportJob {
            dir,
            stem,
            log: self.log.clone(),
            report: Report::new(&self.source, &self.lab).with_changes(self.case.changes.clone()),
            changes: self.changes.clone(),
            initial: self.initial.clone(),
            progress,
        }
    }

    /// The export under way, now finished.
    pub(super) fn finish_export(&mut self) -> Option<Exporting> {
        self.exporting.take()
    }
}

/// Steps between plotted samples at step `dt` (s): [`SAMPLE_EVERY_S`] of simulated time, at
/// least one step. Saturates for absurdly small dt; the trace's size is what matters and is
/// bounded.
pub(super) fn sample_every(dt: f64) -> u64 {
    let every = (SAMPLE_EVERY_S / dt).round();
    if every.is_finite() && every >= 1.0 {
        (every as u64).min(1 << 40)
    } else {
        1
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
fn record(log: &mut StepLog, history: &mut PlotTrace, periods: &mut PeriodLog, step: &LabStep) {
    log.push(step);
    let sample = PlotSample::from_step(step);
    periods.push(&sample);
    history.offer(step.k, || sample);
}

//! The workbench state: [`App`] holds the fixed [`Config`], the simulation [`Session`] and the
//! [`ViewState`] of it, and offers the UI one read API over both. Stepping the session (ticks,
//! single steps, a replay's events) is here too, since a replay may open a preset or speak.

use std::path::PathBuf;

use super::action::Effect;
use super::history::{PeriodLog, PlotTrace};
use super::map::MapState;
use super::session::{Exporting, MAX_STEPS_PER_TICK, Session};
use super::view::{Mode, Overlay, Panel, ViewState, panels_of};
use crate::files::export::StepLog;
use crate::files::journal::{self, Event};
use crate::preset::Loaded;
use crate::schema::Key;
use crate::sim::fnn::Fnn;
use crate::sim::{ControllerKind, Lab, Scenario};
use crate::sweep::table::SweepTable;

/// What a replay's queue did at a step ([`App::advance`]).
enum Due {
    /// No event was due.
    Nothing,
    /// An event was applied; another may be due at the same step.
    Applied,
    /// The recording ended here: the run pauses at this step.
    End,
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

/// The workbench state: the session, how it is shown, and the settings it was started with.
#[derive(Debug)]
pub struct App {
    /// Session settings.
    pub config: Config,
    /// The simulation session (changed only through [`update`](crate::app::update()), and
    /// [`App::advance`] for headless frames).
    session: Session,
    /// How the session is shown.
    pub view: ViewState,
    /// Set when the workbench should end.
    pub quit: bool,
    /// The reference run pinned to compare against (see [`App::reference`]): it outlives
    /// resets, tuning and other presets.
    pub(super) reference: Option<Box<super::reference::ReferenceRun>>,
}

impl App {
    /// A running workbench at t = 0 on `scenario`, taken as its own preset.
    pub fn new(scenario: Scenario, stem: &str, source: &str, config: Config) -> Self {
        App::with_origin(scenario, None, stem, source, config)
    }

    /// A running workbench at t = 0 on `scenario`, changed from the preset `origin` (as read,
    /// before `--set` or a sweep cell's values; `None`: `scenario` is the preset).
    pub fn with_origin(
        scenario: Scenario,
        origin: Option<Scenario>,
        stem: &str,
        source: &str,
        config: Config,
    ) -> Self {
        App {
            config,
            session: Session::new(scenario, origin, stem, source),
            view: ViewState::default(),
            quit: false,
            reference: None,
        }
    }

    /// A running workbench at t = 0 on a loaded preset, its overrides against its origin.
    pub fn open(l: Loaded, config: Config) -> Self {
        App::with_origin(l.scenario, l.origin, &l.stem, &l.source, config)
    }

    /// Queues a recorded session's events to be applied at their steps as the run goes on
    /// (`armlab tui --replay`).
    pub fn play(&mut self, entries: Vec<journal::Entry>) {
        self.session.play(entries);
    }

    /// Takes a sweep's table for the robustness map, and opens the map.
    pub fn set_sweep(&mut self, table: SweepTable) {
        let state = MapState::new(&table);
        self.view.sweep = Some(Box::new((table, state)));
        self.view.overlay = Overlay::Map;
    }

    /// Pauses or resumes outside [`update`](crate::app::update()) (headless frames, tests):
    /// unlike Space it leaves the steps owed and the plot window alone.
    pub fn set_paused(&mut self, paused: bool) {
        self.session.clock_mut().paused = paused;
    }

    /// The simulation session.
    pub fn session(&self) -> &Session {
        &self.session
    }

    pub(super) fn session_mut(&mut self) -> &mut Session {
        &mut self.session
    }

    /// The mode keys act in now (the open overlay's, else the workbench's).
    pub fn mode(&self) -> Mode {
        self.view.mode()
    }

    /// The sweep and its map's state, when one was given.
    pub fn sweep(&self) -> Option<&(SweepTable, MapState)> {
        self.view.sweep.as_deref()
    }

    /// True when the run shown was opened from a cell of the sweep's map (`Enter`) and no
    /// overlay is open: `Esc` goes back to the map, its cursor where it was.
    pub fn back_to_map(&self) -> bool {
        self.view.from_map && self.view.sweep.is_some() && self.view.overlay == Overlay::None
    }

    /// Events of a replay still to come.
    pub fn replay_pending(&self) -> usize {
        self.session.replay_pending()
    }

    /// The lab being run (stepped only by [`update`](crate::app::update())).
    pub fn lab(&self) -> &Lab {
        self.session.lab()
    }

    /// The preset as loaded, before any tuning.
    pub fn preset(&self) -> &Scenario {
        self.session.preset()
    }

    /// The preset's file stem (export names).
    pub fn stem(&self) -> &str {
        self.session.stem()
    }

    /// How the preset was named (path or built-in stem).
    pub fn source(&self) -> &str {
        self.session.source()
    }

    /// The FNN as initialised, to draw beside the learned one (when fuzzy + FNN runs).
    pub fn fnn_initial(&self) -> Option<&Fnn> {
        self.session.fnn_initial()
    }

    /// The plot history: the whole run so far, decimated.
    pub fn history(&self) -> &PlotTrace {
        self.session.history()
    }

    /// RMS error per trajectory period.
    pub fn periods(&self) -> &PeriodLog {
        self.session.periods()
    }

    /// Every step so far, as an export writes it (at most
    /// [`MAX_RECORDS`](crate::app::MAX_RECORDS)).
    pub fn log(&self) -> &StepLog {
        self.session.log()
    }

    /// The export under way, if any.
    pub fn exporting(&self) -> Option<&Exporting> {
        self.session.exporting()
    }

    /// This run's parameter changes since t = 0, with their steps.
    pub fn changes(&self) -> &[journal::Entry] {
        self.session.changes()
    }

    /// The plot window now: [t0, t1] (s), following the run unless scrolled back.
    pub fn window(&self) -> (f64, f64) {
        let duration_s = self.lab().scenario().sim.duration_s;
        self.view.window(self.session.now_s(), duration_s)
    }

    /// The controllers the plots show, in display order (every one that runs, unless hidden).
    pub fn shown(&self) -> Vec<ControllerKind> {
        self.lab()
            .kinds()
            .filter(|k| !self.view.is_hidden(*k))
            .collect()
    }

    /// The panels this run has ([`panels_of`] its controllers), in focus order: the rule
    /// surface only when a fuzzy controller runs, the FNN panel only when fuzzy + FNN does.
    pub fn panels(&self) -> Vec<Panel> {
        panels_of(&self.lab().kinds().collect::<Vec<_>>())
    }

    /// True when `kind` runs and is shown.
    pub fn is_shown(&self, kind: ControllerKind) -> bool {
        self.lab().has(kind) && !self.view.is_hidden(kind)
    }

    /// Paused by the user (or by the end of a replay).
    pub fn paused(&self) -> bool {
        self.session.clock().paused
    }

    /// Index into [`SPEEDS`](crate::app::SPEEDS); `SPEEDS.len()` is max.
    pub fn speed_idx(&self) -> usize {
        self.session.clock().speed_idx
    }

    /// The speed setting: `Some(× real time)`, or `None` for max.
    pub fn speed(&self) -> Option<f64> {
        self.session.clock().speed()
    }

    /// Simulated seconds per wall second over the last ticks (what "max" achieves).
    pub fn achieved_speed(&self) -> f64 {
        self.session.clock().achieved_speed()
    }

    /// True when the last tick could not take every step the speed asked for (the step budget
    /// of a frame bound): simulated time runs slower than the setting, at
    /// [`App::achieved_speed`].
    pub fn lagging(&self) -> bool {
        self.session.lagging()
    }

    /// True while simulated time advances with the clock.
    pub fn running(&self) -> bool {
        self.session.running()
    }

    /// The parameters the tuning panel offers: every live key of the controllers that run (in
    /// controller order), then the plant's and the disturbance's.
    pub fn tunables(&self) -> Vec<Key> {
        self.session.tunables()
    }

    /// The selected tunable.
    pub fn tunable(&self) -> Key {
        let t = self.tunables();
        t[self.view.tune_sel.min(t.len() - 1)]
    }

    /// See [`Session::tuned`].
    pub fn tuned(&self) -> bool {
        self.session.tuned()
    }

    /// See [`Session::values_tuned`].
    pub fn values_tuned(&self) -> bool {
        self.session.values_tuned()
    }

    /// See [`Session::unsaved`].
    pub fn unsaved(&self) -> bool {
        self.session.unsaved()
    }

    /// See [`Session::case`].
    pub fn case(&self) -> &crate::preset::Case {
        self.session.case()
    }

    /// The preset file `w` writes (see [`Session::preset_text`]).
    pub fn preset_text(&self) -> String {
        self.session.preset_text(self.config.version)
    }

    /// Whether any controller diverged.
    pub fn any_diverged(&self) -> bool {
        self.lab().any_diverged()
    }

    /// Takes up to `n` lockstep steps, recording each, and applying a replay's events at their
    /// steps. The end of a replay's recording stops it there, whatever is left of `n`: the run
    /// pauses at the recorded end step, with the recorded measures.
    pub fn advance(&mut self, n: u64) -> u64 {
        let mut taken = 0;
        while taken < n {
            match self.replay_due() {
                Due::Applied => continue,
                Due::End => break,
                Due::Nothing => {}
            }
            if !self.session.step() {
                break;
            }
            taken += 1;
        }
        taken
    }

    /// Applies the replay's next event when it is due at this step.
    fn replay_due(&mut self) -> Due {
        let Some(e) = self.session.due_event() else {
            return Due::Nothing;
        };
        match e.event {
            Event::Set(set) => {
                if let Err(m) = self.session.apply_set(&set) {
                    self.say(format!("replay: {m}"), true);
                }
            }
            Event::Reset(_) => self.restart(),
            Event::Open(scn) => {
                let replay = self.session.take_replay();
                self.load(Loaded {
                    source: self.source().to_string(),
                    stem: self.stem().to_string(),
                    scenario: *scn,
                    path: None,
                    origin: None,
                });
                self.session.put_replay(replay);
            }
            Event::Export(_) => {}
            Event::End(_) => {
                let k = self.lab().steps_taken();
                self.session.clock_mut().paused = true;
                self.say(
                    format!("replay: the recorded session ended here (k = {k})"),
                    false,
                );
                return Due::End;
            }
        }
        Due::Applied
    }

    /// Wall time passed: the steps the clock owes, at most `max_steps`.
    pub(super) fn tick(&mut self, dt_wall_s: f64, max_steps: u64) {
        if !self.running() || dt_wall_s.is_nan() || dt_wall_s <= 0.0 {
            return;
        }
        let max_steps = max_steps.min(MAX_STEPS_PER_TICK);
        let dt = self.lab().scenario().sim.dt_s;
        let due = self.session.steps_due(dt_wall_s, max_steps);
        let taken = self.advance(due);
        // Of the session now running: a replay may have opened another preset meanwhile.
        self.session.took(taken, dt, dt_wall_s);
    }

    /// Back to t = 0 with the current parameters, the plots following the run again.
    pub(super) fn restart(&mut self) {
        self.session.restart();
        self.view.pan_end_s = None;
    }

    /// A new session on `l`, keeping the clock's settings, an export under way, and the
    /// view's choices (see [`ViewState::reopened`]).
    pub(super) fn load(&mut self, l: Loaded) {
        let mut session = Session::new(l.scenario, l.origin, &l.stem, &l.source);
        session.carry_over(&mut self.session);
        self.session = session;
        self.view = self.view.reopened(&self.panels());
        self.quit = false;
    }

    pub(super) fn say(&mut self, text: impl Into<String>, error: bool) {
        self.view.say(text, error);
    }

    /// The journal line of `event` at this step, when the session is recorded.
    pub(super) fn record_effect(&self, event: Event) -> Vec<Effect> {
        if !self.config.recording {
            return Vec::new();
        }
        let e = journal::Entry {
            k: self.lab().steps_taken(),
            event,
        };
        vec![Effect::Record(journal::entry_line(&e))]
    }
}

/// The reference run ([`super::reference`]): pinned, replaced and cleared here.
impl App {
    /// The pinned reference, if any.
    pub fn reference(&self) -> Option<&super::reference::ReferenceRun> {
        self.reference.as_deref()
    }

    /// Pins `r` as the reference (replacing any), outside [`update`](crate::app::update())
    /// too: `armlab frame --reference` pins a run of its own.
    pub fn pin_reference(&mut self, r: super::reference::ReferenceRun) {
        self.reference = Some(Box::new(r));
    }

    /// `b`: the run so far as the reference; `B` (`preset`): the preset's untouched run, from
    /// t = 0 to its end.
    pub(super) fn pin(&mut self, preset: bool) {
        let t = self.session().now_s();
        let r = if preset {
            // The preset as read: before `--set`, a sweep cell's values and any tuning.
            let label = format!("{} untouched, to its end", self.stem());
            let scn = self.session.origin().clone();
            let end = scn.sim.duration_s;
            super::reference::ReferenceRun::run(label, scn, end)
        } else {
            let how = if self.tuned() {
                "as tuned"
            } else {
                "as loaded"
            };
            let label = format!("{} {how} at t = {t:.1} s", self.stem());
            super::reference::ReferenceRun::of_lab(label, self.lab(), self.history())
        };
        let said = format!(
            "reference pinned: {} (n clears it)",
            crate::fmt::printable(&r.label)
        );
        self.pin_reference(r);
        self.say(said, false);
    }

    /// `n`: no reference any more.
    pub(super) fn clear_reference(&mut self) {
        if self.reference.take().is_some() {
            self.say("reference cleared", false);
        } else {
            self.say(
                "no reference pinned (b pins this run, B the preset's)",
                false,
            );
        }
    }
}

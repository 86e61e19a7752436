//! The Lab: a set of controllers stepped in lockstep on identical plants, one record per
//! controller per step. A controller that diverges stops at that step and is marked; the others
//! run on. Per sample, the reference, the disturbance's time terms and each state's
//! trigonometry are computed once and shared by the controller and its plant's RK4 stages.

use std::fmt;

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use super::controller::{Controller, Sample, Signals};
use super::integrator::{ArmState, StepStart, rk4_steps_with};
use super::kind::{ByController, ControllerKind};
use super::metrics::{JointAccumulator, JointMeasures};
use super::plant::{Trig, clamp_torque};
use super::realism::{Lag, Sensor};
use super::scenario::Scenario;

/// Samples reserved up front in each measure accumulator.
const RESERVED_SAMPLES: u64 = 1 << 16;

/// One sample of one controller: the state at t_k and the torque held over [t_k, t_k + dt].
/// The sample index and time are the [`LabStep`]'s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepRecord {
    /// q (rad).
    pub q: [f64; 2],
    /// q̇ (rad/s).
    pub dq: [f64; 2],
    /// e = qd − q (rad).
    pub e: [f64; 2],
    /// Applied (clamped) torque (N·m).
    pub tau: [f64; 2],
    /// Whether each joint's torque was clamped this step.
    pub clamped: [bool; 2],
    /// The controller's named signals at this sample, in the order of its
    /// [`Controller::signals`]; unused slots are 0.
    pub signals: Signals,
}

/// Why a run was stopped.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum DivergenceCause {
    /// The controller asked for a torque that is not a finite number.
    NonFiniteTorque {
        /// Joint 1 or 2.
        joint: usize,
    },
    /// The fuzzy controller's law is undefined at the joint's inputs: an imported controller
    /// none of whose rules fires there.
    NoRuleFires {
        /// Joint 1 or 2.
        joint: usize,
        /// em (rad).
        em: f64,
        /// ėm (rad/s).
        dem: f64,
    },
    /// The integrated state is not finite.
    NonFiniteState,
    /// A joint velocity left the accepted range.
    Velocity {
        /// Joint 1 or 2.
        joint: usize,
        /// The offending |q̇| (rad/s).
        value: f64,
        /// The limit (rad/s).
        limit: f64,
    },
    /// A joint angle left the accepted range.
    Position {
        /// Joint 1 or 2.
        joint: usize,
        /// The offending |q| (rad).
        value: f64,
        /// The limit (rad).
        limit: f64,
    },
    /// The FNN's weights, centres or widths are no longer finite.
    NonFiniteLearning,
}

impl fmt::Display for DivergenceCause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DivergenceCause::NonFiniteTorque { joint } => {
                write!(f, "joint {joint} torque is not finite")
            }
            DivergenceCause::NoRuleFires { joint, em, dem } => write!(
                f,
                "joint {joint}: no rule of the fuzzy controller fires at em = {em:.3e} rad, \
                 ėm = {dem:.3e} rad/s (its output is undefined there)"
            ),
            DivergenceCause::NonFiniteState => write!(f, "state is not finite"),
            DivergenceCause::Velocity {
                joint,
                value,
                limit,
            } => write!(
                f,
                "joint {joint} speed {value:.3e} rad/s exceeds {limit:.0e} rad/s"
            ),
            DivergenceCause::Position {
                joint,
                value,
                limit,
            } => write!(
                f,
                "joint {joint} angle {value:.3e} rad exceeds {limit:.0e} rad"
            ),
            DivergenceCause::NonFiniteLearning => write!(f, "FNN parameters are not finite"),
        }
    }
}

/// Where a run stands.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "state", rename_all = "snake_case")]
pub enum RunStatus {
    /// Still stepping, or finished normally.
    Ok,
    /// Stopped at `t_s` for `cause`.
    Diverged {
        /// Time of the step that failed (s).
        t_s: f64,
        /// Why.
        cause: DivergenceCause,
    },
}

/// One controller on its own copy of the plant, with its measures.
#[derive(Debug)]
pub struct Run {
    controller: Box<dyn Controller>,
    state: ArmState,
    metrics: [JointAccumulator; 2],
    clamped_steps: [u64; 2],
    status: RunStatus,
    /// What the controller measures the arm through (`None`: the true state, on time).
    sensor: Option<Sensor>,
    /// The drive's lag (`None`: the clamped command is applied as it is).
    lag: Option<Lag>,
}

impl Run {
    fn new(kind: ControllerKind, scn: &Scenario) -> Self {
        // Enough for every paper case (30 000 samples) so stepping never allocates there; longer
        // runs grow the staircases as they need (rarely: they hold only falling records).
        let cap = (scn.sim.steps() + 1).min(RESERVED_SAMPLES) as usize;
        let dt = scn.sim.dt_s;
        Run {
            controller: kind.build(&scn.ctl, &scn.context()),
            state: initial_state(scn),
            metrics: [
                JointAccumulator::new(dt, cap),
                JointAccumulator::new(dt, cap),
            ],
            clamped_steps: [0; 2],
            status: RunStatus::Ok,
            sensor: Sensor::new(&scn.sensor, dt),
            lag: Lag::new(&scn.actuator, dt),
        }
    }

    fn reset(&mut self, scn: &Scenario) {
        self.controller.reset();
        self.state = initial_state(scn);
        for m in &mut self.metrics {
            m.clear();
        }
        self.clamped_steps = [0; 2];
        self.status = RunStatus::Ok;
        if let Some(s) = &mut self.sensor {
            s.reset();
        }
        if let Some(l) = &mut self.lag {
            l.reset();
        }
    }

    /// The controller.
    pub fn controller(&self) -> &dyn Controller {
        self.controller.as_ref()
    }

    /// The plant state at the current time.
    pub fn state(&self) -> &ArmState {
        &self.state
    }

    /// Ok or diverged.
    pub fn status(&self) -> RunStatus {
        self.status
    }

    /// True once diverged.
    pub fn diverged(&self) -> bool {
        matches!(self.status, RunStatus::Diverged { .. })
    }

    /// Steps in which each joint's torque was clamped.
    pub fn clamped_steps(&self) -> [u64; 2] {
        self.clamped_steps
    }

    /// Samples taken (up to the divergence, for a diverged run).
    pub fn samples(&self) -> u64 {
        self.metrics[0].samples()
    }

    /// The measures so far; all "n/a" for a diverged run.
    pub fn measures(&self, scn: &Scenario) -> [JointMeasures; 2] {
        if self.diverged() {
            return [JointMeasures::default(); 2];
        }
        [
            self.metrics[0].measures(&scn.measures),
            self.metrics[1].measures(&scn.measures),
        ]
    }

    /// One joint's measure accumulator (for live displays that ask it more than the measures).
    pub fn accumulator(&self, joint: usize) -> &JointAccumulator {
        &self.metrics[joint.min(1)]
    }

    /// The controller's half of one sample: the torque, the record (into `out`) and the
    /// measures; fills `start` for the plant's integration. Returns false once stopped (the
    /// record is then dropped).
    #[inline]
    fn sample(
        &mut self,
        ctx: &StepContext<'_>,
        out: &mut StepRecord,
        start: &mut StepStart,
    ) -> bool {
        if self.diverged() {
            return false;
        }
        let scn = ctx.scenario;
        let t = ctx.t;
        let trig = Trig::of(&self.state.q);
        let requested = match &mut self.sensor {
            // The ideal sensor: the controller sees the true state and shares its trigonometry
            // with the plant's first RK4 stage.
            None => self.controller.torque(&Sample {
                t,
                state: &self.state,
                trig: &trig,
                reference: ctx.reference,
            }),
            Some(sensor) => {
                let seen = sensor.measure(&self.state);
                self.controller.torque(&Sample {
                    t,
                    state: &seen,
                    trig: &Trig::of(&seen.q),
                    reference: ctx.reference,
                })
            }
        };
        if let Some(i) = (0..2).find(|&i| !requested[i].is_finite()) {
            let cause = match self.controller.undefined_at(i) {
                Some((em, dem)) => DivergenceCause::NoRuleFires {
                    joint: i + 1,
                    em,
                    dem,
                },
                None => DivergenceCause::NonFiniteTorque { joint: i + 1 },
            };
            self.diverge(t, cause);
            return false;
        }
        let (commanded, clamped) = clamp_torque(&requested, scn.plant.tau_max);
        // The controller learns what its drive accepted (the clamped command: anti-windup);
        // the plant and the measures get what the drive applies.
        self.controller.applied(&commanded, clamped);
        let tau = match &mut self.lag {
            None => commanded,
            Some(lag) => lag.apply(&commanded),
        };
        let e: Vector2<f64> = ctx.reference.q - self.state.q;
        out.q = self.state.q.into();
        out.dq = self.state.dq.into();
        out.e = e.into();
        out.tau = tau.into();
        out.clamped = clamped;
        self.controller.signal_values(&mut out.signals);
        for i in 0..2 {
            self.metrics[i].push(e[i], tau[i]);
            self.clamped_steps[i] += u64::from(clamped[i]);
        }
        *start = StepStart {
            state: self.state,
            trig,
            tau,
        };
        true
    }

    /// The plant's half: takes the integrated state and checks it.
    #[inline]
    fn advance(&mut self, ctx: &StepContext<'_>, state: ArmState) {
        self.state = state;
        if let Some(cause) = self.check(ctx.scenario) {
            self.diverge(ctx.t + ctx.scenario.sim.dt_s, cause);
        }
    }

    #[inline]
    fn check(&self, scn: &Scenario) -> Option<DivergenceCause> {
        let s = &self.state;
        let (lq, ldq) = (scn.limits.max_q_rad, scn.limits.max_dq_rad_s);
        // The common case in one branch: every value finite and inside its limit (a NaN fails
        // every comparison). Anything else takes the ordered checks below, which name the cause.
        let inside = |v: f64, limit: f64| (v.abs() <= limit) & (v.abs() < f64::INFINITY);
        if inside(s.q[0], lq) & inside(s.q[1], lq) & inside(s.dq[0], ldq) & inside(s.dq[1], ldq) {
            return if self.controller.is_finite() {
                None
            } else {
                Some(DivergenceCause::NonFiniteLearning)
            };
        }
        self.check_slow(scn)
    }

    #[cold]
    fn check_slow(&self, scn: &Scenario) -> Option<DivergenceCause> {
        let s = &self.state;
        if !(s.q.iter().chain(s.dq.iter()).all(|v| v.is_finite())) {
            return Some(DivergenceCause::NonFiniteState);
        }
        for i in 0..2 {
            let (v, limit) = (s.dq[i].abs(), scn.limits.max_dq_rad_s);
            if v > limit {
                return Some(DivergenceCause::Velocity {
                    joint: i + 1,
                    value: v,
                    limit,
                });
            }
            let (v, limit) = (s.q[i].abs(), scn.limits.max_q_rad);
            if v > limit {
                return Some(DivergenceCause::Position {
                    joint: i + 1,
                    value: v,
                    limit,
                });
            }
        }
        if !self.controller.is_finite() {
            return Some(DivergenceCause::NonFiniteLearning);
        }
        None
    }

    fn diverge(&mut self, t_s: f64, cause: DivergenceCause) {
        self.status = RunStatus::Diverged { t_s, cause };
    }
}

/// What every controller shares at one sample.
struct StepContext<'a> {
    scenario: &'a Scenario,
    t: f64,
    reference: &'a super::trajectory::Reference,
}

/// The most controllers a Lab runs: one of each kind.
const KINDS: usize = ControllerKind::ALL.len();
const _: () = assert!(
    KINDS <= 8,
    "Lab::step integrates at most 8 plants side by side: add arms to its integrate! list"
);

fn initial_state(scn: &Scenario) -> ArmState {
    ArmState {
        q: Vector2::from(scn.initial.q_rad),
        dq: Vector2::from(scn.initial.dq_rad_s),
    }
}

/// The records of one lockstep sample: its index and time, the reference, and one record per
/// controller still running (a stopped controller has none).
#[derive(Clone, Debug, PartialEq)]
pub struct LabStep {
    /// Sample index k.
    pub k: u64,
    /// t_k = k·dt (s).
    pub t_s: f64,
    /// qd, the desired position (rad).
    pub q_ref: [f64; 2],
    /// The records, by controller.
    pub records: ByController<StepRecord>,
}

impl LabStep {
    /// The record of one controller.
    pub fn get(&self, kind: ControllerKind) -> Option<&StepRecord> {
        self.records.get(kind)
    }
}

const EMPTY_RECORD: StepRecord = StepRecord {
    q: [0.0; 2],
    dq: [0.0; 2],
    e: [0.0; 2],
    tau: [0.0; 2],
    clamped: [false; 2],
    signals: [[0.0; 2]; super::controller::MAX_SIGNALS],
};

/// A set of controllers on identical plants, stepped together.
#[derive(Debug)]
pub struct Lab {
    scenario: Scenario,
    k: u64,
    n: u64,
    runs: ByController<Run>,
    last: LabStep,
    /// Scratch of one step: what each running plant brings to the joint integration.
    starts: [StepStart; KINDS],
}

impl Lab {
    /// A lab at t = 0 for `scenario` (taken as given; validate presets before), running the
    /// controllers its `[lab]` names (at least one: an empty set runs the paper's two).
    pub fn new(scenario: Scenario) -> Self {
        let kinds = Lab::kinds_of(&scenario);
        let runs = ByController::from_kinds(kinds.iter().copied(), |k| Run::new(k, &scenario));
        let last = LabStep {
            k: 0,
            t_s: 0.0,
            q_ref: [0.0; 2],
            records: runs.map(|_, _| EMPTY_RECORD),
        };
        Lab {
            k: 0,
            n: scenario.sim.steps(),
            runs,
            last,
            starts: [StepStart::ZERO; KINDS],
            scenario,
        }
    }

    /// The controllers a lab of `scenario` runs, in the order its `[lab]` names them (the
    /// paper's two when it names none).
    pub fn kinds_of(scenario: &Scenario) -> Vec<ControllerKind> {
        if scenario.lab.controllers.is_empty() {
            ControllerKind::PAPER.to_vec()
        } else {
            scenario.lab.controllers.clone()
        }
    }

    /// The scenario being run, with any tuning applied.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The controllers run, in display order.
    pub fn kinds(&self) -> impl Iterator<Item = ControllerKind> + '_ {
        self.runs.kinds()
    }

    /// True when `kind` runs here.
    pub fn has(&self, kind: ControllerKind) -> bool {
        self.runs.contains(kind)
    }

    /// The run of one controller.
    pub fn run(&self, kind: ControllerKind) -> Option<&Run> {
        self.runs.get(kind)
    }

    /// Every run, by controller.
    pub fn runs(&self) -> &ByController<Run> {
        &self.runs
    }

    /// The named signals each controller reports (what an export's signal columns are).
    pub fn signal_defs(&self) -> ByController<&'static [super::controller::SignalDef]> {
        self.runs.map(|_, r| r.controller().signals())
    }

    /// The controller of `kind` as its concrete type `C`, when it runs here.
    pub fn controller<C: Controller>(&self, kind: ControllerKind) -> Option<&C> {
        self.runs
            .get(kind)
            .and_then(|r| r.controller.as_any().downcast_ref::<C>())
    }

    /// Steps taken so far (the next sample index).
    pub fn steps_taken(&self) -> u64 {
        self.k
    }

    /// Total steps N.
    pub fn total_steps(&self) -> u64 {
        self.n
    }

    /// Simulated time of the next sample (s).
    pub fn time_s(&self) -> f64 {
        self.k as f64 * self.scenario.sim.dt_s
    }

    /// The records of the last sample taken (`None` before the first).
    pub fn last_step(&self) -> Option<&LabStep> {
        (self.k > 0).then_some(&self.last)
    }

    /// True when all N samples were taken, or every controller diverged.
    pub fn finished(&self) -> bool {
        self.k >= self.n || self.runs.values().all(Run::diverged)
    }

    /// True when any controller diverged.
    pub fn any_diverged(&self) -> bool {
        self.runs.values().any(Run::diverged)
    }

    /// One lockstep sample; `None` once finished.
    pub fn step(&mut self) -> Option<&LabStep> {
        if self.finished() {
            return None;
        }
        let k = self.k;
        let dt = self.scenario.sim.dt_s;
        let t = k as f64 * dt;
        let reference = self.scenario.trajectory.at(t);
        let load = self.scenario.disturbance.over_step(t, dt);
        let ctx = StepContext {
            scenario: &self.scenario,
            t,
            reference: &reference,
        };
        self.last.k = k;
        self.last.t_s = t;
        self.last.q_ref = reference.q.into();
        // Every controller samples first; then all plants are integrated together, stage by
        // stage (independent dependency chains side by side: the CPU overlaps them); then each
        // new state is checked. Per plant the arithmetic is exactly `rk4_step_with`'s.
        let mut kinds = [ControllerKind::FuzzyFnn; KINDS];
        let mut n = 0;
        for (kind, run) in self.runs.iter_mut() {
            // A stopped controller's record is gone for good.
            let Some(rec) = self.last.records.get_mut(kind) else {
                continue;
            };
            if run.sample(&ctx, rec, &mut self.starts[n]) {
                kinds[n] = kind;
                n += 1;
            } else {
                self.last.records.remove(kind);
            }
        }
        let plant = &self.scenario.plant;
        // One arm per plant count, so each count is integrated by its own unrolled code.
        macro_rules! integrate {
            ($($n:literal)+) => {
                match n {
                    0 => {}
                    $($n => {
                        let starts: &[StepStart; $n] =
                            self.starts.first_chunk().expect("n <= KINDS");
                        let new = rk4_steps_with(plant, &load, dt, starts);
                        for (&kind, state) in kinds.iter().zip(new) {
                            if let Some(run) = self.runs.get_mut(kind) {
                                run.advance(&ctx, state);
                            }
                        }
                    })+
                    _ => unreachable!("a lab runs at most {KINDS} controllers"),
                }
            };
        }
        integrate!(1 2 3 4 5 6 7 8);
        self.k += 1;
        Some(&self.last)
    }

    /// Steps to the end, handing every lockstep sample to `sink`.
    pub fn run_to_end(&mut self, mut sink: impl FnMut(&LabStep)) {
        while let Some(s) = self.step() {
            sink(s);
        }
    }

    /// Status of one controller (Ok for one that does not run here).
    pub fn status(&self, kind: ControllerKind) -> RunStatus {
        self.runs.get(kind).map_or(RunStatus::Ok, Run::status)
    }

    /// Measures of one controller so far (all n/a for one that does not run here).
    pub fn measures(&self, kind: ControllerKind) -> [JointMeasures; 2] {
        self.runs
            .get(kind)
            .map_or([JointMeasures::default(); 2], |r| {
                r.measures(&self.scenario)
            })
    }

    /// Clamped-step counts of one controller.
    pub fn clamped_steps(&self, kind: ControllerKind) -> [u64; 2] {
        self.runs.get(kind).map_or([0; 2], Run::clamped_steps)
    }

    /// Takes the parameters of `scenario` from the next step on: the plant, the disturbance,
    /// the limits and every controller's gains and rates. What the controllers learned, the
    /// states and the measures so far are kept. The sample time, the length of the run, the
    /// initial state, the controller set, the sensor and the actuator are the running ones
    /// (they need a new Lab).
    pub fn retune(&mut self, scenario: &Scenario) {
        let keep = (
            self.scenario.sim,
            self.scenario.initial,
            self.scenario.lab.clone(),
            self.scenario.sensor,
            self.scenario.actuator,
        );
        self.scenario = scenario.clone();
        (
            self.scenario.sim,
            self.scenario.initial,
            self.scenario.lab,
            self.scenario.sensor,
            self.scenario.actuator,
        ) = keep;
        let ctx = self.scenario.context();
        for (kind, run) in self.runs.iter_mut() {
            kind.retune(run.controller.as_mut(), &self.scenario.ctl, &ctx);
        }
    }

    /// Back to t = 0 with the current parameters (every controller's [`Controller::reset`]).
    pub fn reset(&mut self) {
        self.k = 0;
        for (kind, run) in self.runs.iter_mut() {
            run.reset(&self.scenario);
            self.last.records.insert(kind, EMPTY_RECORD);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lab of every kind on the paper's case 1, m2 = 3 kg, `seconds` long.
    fn every_kind(seconds: f64) -> Lab {
        let mut s = crate::preset::parse(crate::preset::builtin("case1-m2-3").expect("built in"))
            .expect("parses");
        s.sim.duration_s = seconds;
        s.lab.controllers = ControllerKind::ALL.to_vec();
        Lab::new(s)
    }

    #[test]
    fn every_kind_runs_and_every_plant_advances() {
        let mut lab = every_kind(0.5);
        lab.run_to_end(|_| {});
        for kind in ControllerKind::ALL {
            let run = lab.run(*kind).expect("every kind runs");
            assert_eq!(run.samples(), lab.total_steps(), "{kind}");
            assert!(!run.diverged(), "{kind}: {:?}", run.status());
            // The plant moved from q(0).
            assert_ne!(
                run.state().q,
                Vector2::from(lab.scenario().initial.q_rad),
                "{kind}"
            );
        }
    }

    #[test]
    fn a_controller_steps_the_same_alone_as_among_all_kinds() {
        let mut all = every_kind(0.3);
        let mut records: Vec<ByController<StepRecord>> = Vec::new();
        all.run_to_end(|s| records.push(s.records.clone()));
        for &kind in ControllerKind::ALL {
            let mut s = all.scenario().clone();
            s.lab.controllers = vec![kind];
            let mut alone = Lab::new(s);
            let mut k = 0;
            alone.run_to_end(|s| {
                assert_eq!(s.get(kind), records[k].get(kind), "{kind} at step {k}");
                k += 1;
            });
            assert_eq!(k, records.len());
        }
    }
}

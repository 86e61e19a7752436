//! The Lab: both controllers stepped in lockstep on identical plants, one record per controller
//! per step. A controller that diverges stops at that step and is marked; the other runs on.

use std::fmt;

use nalgebra::Vector2;
use serde::Serialize;

use super::controller::Controller;
use super::controller::computed_torque::ComputedTorque;
use super::controller::fuzzy_fnn::FuzzyFnn;
use super::integrator::{ArmState, rk4_step};
use super::metrics::{JointAccumulator, JointMeasures};
use super::plant::clamp_torque;
use super::scenario::Scenario;
use super::trajectory::Reference;

/// Samples reserved up front in each measure accumulator.
const RESERVED_SAMPLES: u64 = 1 << 16;

/// Which controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// The computed-torque baseline.
    ComputedTorque,
    /// The proposed fuzzy + FNN structure.
    FuzzyFnn,
}

impl ControllerKind {
    /// Both, in display order.
    pub const ALL: [ControllerKind; 2] = [ControllerKind::FuzzyFnn, ControllerKind::ComputedTorque];

    /// The machine name used in files and JSON (`computed_torque`, `fuzzy_fnn`).
    pub fn key(self) -> &'static str {
        match self {
            ControllerKind::ComputedTorque => "computed_torque",
            ControllerKind::FuzzyFnn => "fuzzy_fnn",
        }
    }

    /// The human name.
    pub fn label(self) -> &'static str {
        match self {
            ControllerKind::ComputedTorque => "computed torque",
            ControllerKind::FuzzyFnn => "fuzzy + FNN",
        }
    }
}

/// One sample of one controller: the state at t_k and the torque held over [t_k, t_k + dt].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepRecord {
    /// Sample index k.
    pub k: u64,
    /// t_k = k·dt (s).
    pub t_s: f64,
    /// q (rad).
    pub q: [f64; 2],
    /// q̇ (rad/s).
    pub dq: [f64; 2],
    /// qd, the desired position (rad).
    pub q_ref: [f64; 2],
    /// e = qd − q (rad).
    pub e: [f64; 2],
    /// Applied (clamped) torque (N·m).
    pub tau: [f64; 2],
    /// Whether each joint's torque was clamped this step.
    pub clamped: [bool; 2],
    /// The FNN output added to the reference (rad), fuzzy + FNN only.
    pub tau_fn: Option<[f64; 2]>,
}

/// Why a run was stopped.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum DivergenceCause {
    /// The controller asked for a torque that is not a finite number.
    NonFiniteTorque {
        /// Joint 1 or 2.
        joint: usize,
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
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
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
#[derive(Clone, Debug)]
pub struct Run<C> {
    /// The controller.
    pub controller: C,
    /// The plant state at the current time.
    pub state: ArmState,
    /// Measures per joint.
    pub metrics: [JointAccumulator; 2],
    /// Steps in which each joint's torque was clamped.
    pub clamped_steps: [u64; 2],
    /// Ok or diverged.
    pub status: RunStatus,
    /// The last record produced.
    pub last: Option<StepRecord>,
}

impl<C: Controller> Run<C> {
    fn new(controller: C, scn: &Scenario) -> Self {
        // Enough for every paper case (30 000 samples) so stepping never allocates there; longer
        // runs grow the staircases as they need (rarely: they hold only falling records).
        let cap = (scn.sim.steps() + 1).min(RESERVED_SAMPLES) as usize;
        let dt = scn.sim.dt_s;
        Run {
            controller,
            state: initial_state(scn),
            metrics: [
                JointAccumulator::new(dt, cap),
                JointAccumulator::new(dt, cap),
            ],
            clamped_steps: [0; 2],
            status: RunStatus::Ok,
            last: None,
        }
    }

    /// True once diverged.
    pub fn diverged(&self) -> bool {
        matches!(self.status, RunStatus::Diverged { .. })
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

    fn step(&mut self, k: u64, r: &Reference, scn: &Scenario) -> Option<StepRecord> {
        if self.diverged() {
            return None;
        }
        let dt = scn.sim.dt_s;
        let t = k as f64 * dt;
        let requested = self.controller.torque(t, &self.state, r);
        if let Some(i) = (0..2).find(|&i| !requested[i].is_finite()) {
            self.diverge(t, DivergenceCause::NonFiniteTorque { joint: i + 1 });
            return None;
        }
        let (tau, clamped) = clamp_torque(&requested, scn.plant.tau_max);
        let e: Vector2<f64> = r.q - self.state.q;
        let rec = StepRecord {
            k,
            t_s: t,
            q: self.state.q.into(),
            dq: self.state.dq.into(),
            q_ref: r.q.into(),
            e: e.into(),
            tau: tau.into(),
            clamped,
            tau_fn: self.controller.tau_fn(),
        };
        for i in 0..2 {
            self.metrics[i].push(e[i], tau[i]);
            self.clamped_steps[i] += u64::from(clamped[i]);
        }
        self.last = Some(rec);
        self.state = rk4_step(&scn.plant, &scn.disturbance, t, dt, &self.state, &tau);
        if let Some(cause) = self.check(scn) {
            self.diverge(t + dt, cause);
        }
        Some(rec)
    }

    fn check(&self, scn: &Scenario) -> Option<DivergenceCause> {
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

fn initial_state(scn: &Scenario) -> ArmState {
    ArmState {
        q: Vector2::from(scn.initial.q_rad),
        dq: Vector2::from(scn.initial.dq_rad_s),
    }
}

/// The records of one lockstep step; `None` for a controller that has stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LabStep {
    /// Computed torque's record.
    pub computed_torque: Option<StepRecord>,
    /// Fuzzy + FNN's record.
    pub fuzzy_fnn: Option<StepRecord>,
}

impl LabStep {
    /// The record of one controller.
    pub fn get(&self, kind: ControllerKind) -> Option<&StepRecord> {
        match kind {
            ControllerKind::ComputedTorque => self.computed_torque.as_ref(),
            ControllerKind::FuzzyFnn => self.fuzzy_fnn.as_ref(),
        }
    }
}

/// Both controllers on identical plants, stepped together.
#[derive(Clone, Debug)]
pub struct Lab {
    scenario: Scenario,
    k: u64,
    n: u64,
    /// The baseline.
    pub ct: Run<ComputedTorque>,
    /// The proposed structure.
    pub ff: Run<FuzzyFnn>,
}

impl Lab {
    /// A lab at t = 0 for `scenario` (taken as given; validate presets before).
    pub fn new(scenario: Scenario) -> Self {
        let ct = ComputedTorque::new(&scenario.computed_torque, &scenario.plant);
        let ff = FuzzyFnn::new(&scenario.fuzzy, &scenario.fnn, scenario.sim.dt_s);
        Lab {
            ct: Run::new(ct, &scenario),
            ff: Run::new(ff, &scenario),
            k: 0,
            n: scenario.sim.steps(),
            scenario,
        }
    }

    /// The scenario being run, with any tuning applied.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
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

    /// True when all N samples were taken, or both controllers diverged.
    pub fn finished(&self) -> bool {
        self.k >= self.n || (self.ct.diverged() && self.ff.diverged())
    }

    /// One lockstep sample; `None` once finished.
    pub fn step(&mut self) -> Option<LabStep> {
        if self.finished() {
            return None;
        }
        let k = self.k;
        let r = self
            .scenario
            .trajectory
            .at(k as f64 * self.scenario.sim.dt_s);
        let out = LabStep {
            computed_torque: self.ct.step(k, &r, &self.scenario),
            fuzzy_fnn: self.ff.step(k, &r, &self.scenario),
        };
        self.k += 1;
        Some(out)
    }

    /// Steps to the end, handing every lockstep sample to `sink`.
    pub fn run_to_end(&mut self, mut sink: impl FnMut(&LabStep)) {
        while let Some(s) = self.step() {
            sink(&s);
        }
    }

    /// Status of one controller.
    pub fn status(&self, kind: ControllerKind) -> RunStatus {
        match kind {
            ControllerKind::ComputedTorque => self.ct.status,
            ControllerKind::FuzzyFnn => self.ff.status,
        }
    }

    /// Measures of one controller so far.
    pub fn measures(&self, kind: ControllerKind) -> [JointMeasures; 2] {
        match kind {
            ControllerKind::ComputedTorque => self.ct.measures(&self.scenario),
            ControllerKind::FuzzyFnn => self.ff.measures(&self.scenario),
        }
    }

    /// Clamped-step counts of one controller.
    pub fn clamped_steps(&self, kind: ControllerKind) -> [u64; 2] {
        match kind {
            ControllerKind::ComputedTorque => self.ct.clamped_steps,
            ControllerKind::FuzzyFnn => self.ff.clamped_steps,
        }
    }

    /// Last record of one controller.
    pub fn last(&self, kind: ControllerKind) -> Option<&StepRecord> {
        match kind {
            ControllerKind::ComputedTorque => self.ct.last.as_ref(),
            ControllerKind::FuzzyFnn => self.ff.last.as_ref(),
        }
    }

    /// Changes one parameter while running; the controllers and plants see it from the next step.
    pub fn tune(&mut self, param: Tunable, value: f64) {
        param.set(&mut self.scenario, value);
        let s = &self.scenario;
        self.ct.controller.kp = Vector2::from(s.computed_torque.kp);
        self.ct.controller.kv = Vector2::from(s.computed_torque.kv);
        self.ff.controller.fuzzy = s.fuzzy;
        self.ff.controller.fnn_params = s.fnn;
    }
}

/// The parameters that can be tuned while a run goes on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Tunable {
    /// Fuzzy input scaling of em.
    Ge,
    /// Fuzzy input scaling of ėm.
    Gde,
    /// Fuzzy output scaling.
    Gu,
    /// Normalised FNN rate of the weights.
    EtaW,
    /// Normalised FNN rate of the centres.
    EtaM,
    /// Normalised FNN rate of the widths.
    EtaSigma,
    /// Computed-torque kp, joint 1.
    Kp1,
    /// Computed-torque kp, joint 2.
    Kp2,
    /// Computed-torque kv, joint 1.
    Kv1,
    /// Computed-torque kv, joint 2.
    Kv2,
    /// True payload mass m2 (both plants).
    M2,
    /// Disturbance gain b.
    B,
}

impl Tunable {
    /// Every tunable, in display order.
    pub const ALL: [Tunable; 12] = [
        Tunable::Ge,
        Tunable::Gde,
        Tunable::Gu,
        Tunable::EtaW,
        Tunable::EtaM,
        Tunable::EtaSigma,
        Tunable::Kp1,
        Tunable::Kp2,
        Tunable::Kv1,
        Tunable::Kv2,
        Tunable::M2,
        Tunable::B,
    ];

    /// The preset key path.
    pub fn key(self) -> &'static str {
        match self {
            Tunable::Ge => "fuzzy.ge",
            Tunable::Gde => "fuzzy.gde",
            Tunable::Gu => "fuzzy.gu",
            Tunable::EtaW => "fnn.eta_w",
            Tunable::EtaM => "fnn.eta_m",
            Tunable::EtaSigma => "fnn.eta_sigma",
            Tunable::Kp1 => "computed_torque.kp[1]",
            Tunable::Kp2 => "computed_torque.kp[2]",
            Tunable::Kv1 => "computed_torque.kv[1]",
            Tunable::Kv2 => "computed_torque.kv[2]",
            Tunable::M2 => "plant.m2",
            Tunable::B => "disturbance.b",
        }
    }

    /// The unit, for display.
    pub fn unit(self) -> &'static str {
        match self {
            Tunable::Ge => "1/rad",
            Tunable::Gde => "s/rad",
            Tunable::Gu => "N·m",
            Tunable::EtaW | Tunable::EtaM | Tunable::EtaSigma => "",
            Tunable::Kp1 | Tunable::Kp2 => "1/s²",
            Tunable::Kv1 | Tunable::Kv2 => "1/s",
            Tunable::M2 => "kg",
            Tunable::B => "N·m·s/rad²",
        }
    }

    /// Its value in `s`.
    pub fn get(self, s: &Scenario) -> f64 {
        match self {
            Tunable::Ge => s.fuzzy.ge,
            Tunable::Gde => s.fuzzy.gde,
            Tunable::Gu => s.fuzzy.gu,
            Tunable::EtaW => s.fnn.eta_w,
            Tunable::EtaM => s.fnn.eta_m,
            Tunable::EtaSigma => s.fnn.eta_sigma,
            Tunable::Kp1 => s.computed_torque.kp[0],
            Tunable::Kp2 => s.computed_torque.kp[1],
            Tunable::Kv1 => s.computed_torque.kv[0],
            Tunable::Kv2 => s.computed_torque.kv[1],
            Tunable::M2 => s.plant.m2,
            Tunable::B => s.disturbance.b,
        }
    }

    /// Sets its value in `s`.
    pub fn set(self, s: &mut Scenario, v: f64) {
        let slot = match self {
            Tunable::Ge => &mut s.fuzzy.ge,
            Tunable::Gde => &mut s.fuzzy.gde,
            Tunable::Gu => &mut s.fuzzy.gu,
            Tunable::EtaW => &mut s.fnn.eta_w,
            Tunable::EtaM => &mut s.fnn.eta_m,
            Tunable::EtaSigma => &mut s.fnn.eta_sigma,
            Tunable::Kp1 => &mut s.computed_torque.kp[0],
            Tunable::Kp2 => &mut s.computed_torque.kp[1],
            Tunable::Kv1 => &mut s.computed_torque.kv[0],
            Tunable::Kv2 => &mut s.computed_torque.kv[1],
            Tunable::M2 => &mut s.plant.m2,
            Tunable::B => &mut s.disturbance.b,
        };
        *slot = v;
    }
}

//! L runs of a sweep stepped together: the `Lab`'s step for the paper's two controllers on L
//! lanes. Per lane, the reference, the disturbance, both controllers and both plants are the
//! scalar operations in their order; what the scalar Lab does per run and branches on (the
//! fuzzy table, the clamps, the measures, the divergence checks) is done per lane on the lane's
//! own values with the scalar code itself. A controller that diverges on a lane stops there,
//! as in the Lab; its lane goes on computing on benign values (its initial state, fresh
//! networks), masked, until every lane of the batch has finished.

use nalgebra::Vector2;

use super::arm::{
    ArmLanes, CtLanes, LoadLanes, Pair, PlantLanes, RefLanes, TrigLanes, gather, rk4,
};
use super::network::{FnnLanes, TeachGains};
use super::simd::Lane;
use crate::sim::controller::computed_torque::ComputedTorque;
use crate::sim::fastmath::lane_math::sin_cos_lanes;
use crate::sim::fnn::Fnn;
use crate::sim::fuzzy::FuzzyParams;
use crate::sim::lab::{DivergenceCause, RunStatus};
use crate::sim::metrics::JointAccumulator;
use crate::sim::plant::clamp_torque;
use crate::sim::{ControllerKind, Scenario};

/// What one controller of one run ends with: the Lab's `Run` without its controller.
#[derive(Clone, Debug)]
pub struct LaneOutcome {
    /// Per joint, the measure accumulators.
    pub metrics: [JointAccumulator; 2],
    /// Per joint, steps whose torque was clamped.
    pub clamped: [u64; 2],
    /// Ok, or when and why it stopped.
    pub status: RunStatus,
}

impl LaneOutcome {
    fn new(scn: &Scenario) -> Self {
        let cap = (scn.sim.steps() + 1).min(1 << 16) as usize;
        let acc = || JointAccumulator::new(scn.sim.dt_s, cap);
        LaneOutcome {
            metrics: [acc(), acc()],
            clamped: [0; 2],
            status: RunStatus::Ok,
        }
    }
}

/// The fuzzy + FNN controller on L lanes (`FuzzyFnn::torque`, FNN on, `update = before`).
struct FfLanes<V> {
    laws: Vec<FuzzyParams>,
    k: [V; 2],
    dt: V,
    prev: Pair<V>,
    prev2: Pair<V>,
    fnn: [FnnLanes<V>; 2],
}

impl<V: Lane> FfLanes<V> {
    fn new(lanes: &[&Scenario]) -> Self {
        let lane = |i: usize| lanes[i];
        let gains = |i: usize| {
            let s = lane(i);
            let f = &s.ctl.fuzzy;
            (
                s.ctl.fnn,
                TeachGains {
                    k1: f.k1(),
                    k2: f.k2(),
                    dt: s.sim.dt_s,
                },
            )
        };
        let z = V::splat(0.0);
        FfLanes {
            laws: (0..V::L).map(|i| lane(i).ctl.fuzzy.clone()).collect(),
            k: [
                gather(|i| lane(i).ctl.fuzzy.k1()),
                gather(|i| lane(i).ctl.fuzzy.k2()),
            ],
            dt: gather(|i| lane(i).sim.dt_s),
            prev: [z; 2],
            prev2: [z; 2],
            fnn: [FnnLanes::new(gains), FnnLanes::new(gains)],
        }
    }

    /// τ = τf per joint; lanes outside `live` are fed zeros (they learn nothing).
    #[inline(always)]
    fn torque(&mut self, r: &RefLanes<V>, x: &ArmLanes<V>, live: V) -> Pair<V> {
        let z = V::splat(0.0);
        let mut tau = [z; 2];
        for i in 0..2 {
            let e = live.select(r.q[i] - x.q[i], z);
            let de = live.select(r.dq[i] - x.dq[i], z);
            let tfn = self.prev[i];
            let em = e + tfn;
            let dem = de + (tfn - self.prev2[i]) / self.dt;
            let (mut ems, mut dems) = ([0.0; 4], [0.0; 4]);
            em.store(&mut ems);
            dem.store(&mut dems);
            let tau_f = gather(|j| self.laws[j].eval(ems[j], dems[j]));
            let l = self.k[0] * e + self.k[1] * de;
            let before = self.fnn[i].step(em, dem, l);
            self.prev2[i] = live.select(tfn, z);
            self.prev[i] = live.select(before, z);
            tau[i] = tau_f;
        }
        tau
    }

    /// `FuzzyFnn::is_finite` of each lane.
    fn finite(&self) -> [bool; 4] {
        let nets = self.fnn.each_ref().map(|f| lanes_of(f.finite));
        let prev = self.prev.map(lanes_of);
        [0, 1, 2, 3].map(|i| {
            nets.iter().all(|m| m[i].to_bits() != 0) && prev.iter().all(|v| v[i].is_finite())
        })
    }

    /// Lane i's networks as new (a stopped controller's lane, kept finite).
    fn reset_lane(&mut self, i: usize, fresh: &Fnn) {
        for f in &mut self.fnn {
            f.reset_lane(i, fresh);
        }
    }
}

enum LaneLaw<V> {
    FuzzyFnn(Box<FfLanes<V>>),
    ComputedTorque(CtLanes<V>),
}

/// One controller on L lanes, with its plants.
struct KindLanes<V> {
    kind: ControllerKind,
    law: LaneLaw<V>,
    arm: ArmLanes<V>,
    out: Vec<LaneOutcome>,
    alive: [bool; 4],
}

/// L runs in lockstep.
pub struct Batch<'a, V> {
    lanes: Vec<&'a Scenario>,
    k: u64,
    n: [u64; 4],
    dt: V,
    traj: [Pair<V>; 4],
    b: V,
    loaded: bool,
    initial: ArmLanes<V>,
    plant: PlantLanes<V>,
    kinds: Vec<KindLanes<V>>,
}

impl<'a, V: Lane> Batch<'a, V> {
    /// A batch of `runs` (1 ..= L scenarios that [`super::supports`] and share a shape,
    /// [`super::same_shape`]); lanes past them repeat the last, masked from the start.
    pub fn new(runs: &'a [Scenario]) -> Self {
        let lanes: Vec<&Scenario> = (0..V::L).map(|i| &runs[i.min(runs.len() - 1)]).collect();
        let lane = |i: usize| lanes[i];
        let t = |get: fn(&Scenario) -> [f64; 2]| [0, 1].map(|j| gather::<V>(|i| get(lane(i))[j]));
        let traj = [
            t(|s| s.trajectory.amplitude_rad),
            t(|s| s.trajectory.omega_rad_s),
            t(|s| s.trajectory.phase_rad),
            t(|s| s.trajectory.offset_rad),
        ];
        let initial = ArmLanes {
            q: t(|s| s.initial.q_rad),
            dq: t(|s| s.initial.dq_rad_s),
        };
        let mut n = [0; 4];
        for (i, v) in n.iter_mut().enumerate().take(V::L) {
            *v = if i < runs.len() {
                lane(i).sim.steps()
            } else {
                0
            };
        }
        let kinds = crate::sim::Lab::kinds_of(&runs[0])
            .into_iter()
            .map(|kind| KindLanes {
                kind,
                law: law_of(kind, &lanes),
                arm: initial,
                out: lanes.iter().map(|s| LaneOutcome::new(s)).collect(),
                alive: [true; 4],
            })
            .collect();
        Batch {
            k: 0,
            n,
            dt: gather(|i| lane(i).sim.dt_s),
            traj,
            b: gather(|i| lane(i).disturbance.b),
            loaded: lanes.iter().any(|s| s.disturbance.b != 0.0),
            initial,
            plant: PlantLanes::of(|i| lane(i).plant),
            kinds,
            lanes,
        }
    }
}

fn law_of<V: Lane>(kind: ControllerKind, lanes: &[&Scenario]) -> LaneLaw<V> {
    let lane = |i: usize| lanes[i];
    match kind {
        ControllerKind::FuzzyFnn => LaneLaw::FuzzyFnn(Box::new(FfLanes::new(lanes))),
        _ => {
            let ct = |i: usize| {
                let s = lane(i);
                ComputedTorque::new(&s.ctl.computed_torque, &s.plant)
            };
            let cts: Vec<ComputedTorque> = (0..V::L).map(ct).collect();
            CtLanes {
                kp: [0, 1].map(|j| gather(|i| cts[i].kp()[j])),
                kv: [0, 1].map(|j| gather(|i| cts[i].kv()[j])),
                model: PlantLanes::of(|i| *cts[i].model()),
            }
            .into()
        }
    }
}

impl<V> From<CtLanes<V>> for LaneLaw<V> {
    fn from(c: CtLanes<V>) -> Self {
        LaneLaw::ComputedTorque(c)
    }
}

impl<V: Lane> Batch<'_, V> {
    /// True once every lane took its N samples or lost every controller.
    pub fn finished(&self) -> bool {
        (0..V::L).all(|i| self.k >= self.n[i] || self.kinds.iter().all(|c| !c.alive[i]))
    }

    /// The outcomes of the real lanes, per lane in order, per kind in the runs' order.
    pub fn into_outcomes(self, runs: usize) -> Vec<Vec<(ControllerKind, LaneOutcome)>> {
        let mut per: Vec<Vec<(ControllerKind, LaneOutcome)>> =
            (0..runs).map(|_| Vec::new()).collect();
        for c in self.kinds {
            for (i, o) in c.out.into_iter().take(runs).enumerate() {
                per[i].push((c.kind, o));
            }
        }
        per
    }

    /// The reference of every lane at t (`Trajectory::at`).
    #[inline(always)]
    fn reference(&self, t: V) -> RefLanes<V> {
        let [a, w, ph, off] = &self.traj;
        let z = V::splat(0.0);
        let mut r = RefLanes {
            q: [z; 2],
            dq: [z; 2],
            ddq: [z; 2],
        };
        for i in 0..2 {
            let (s, c) = sin_cos_lanes(w[i] * t + ph[i]);
            r.q[i] = off[i] + a[i] * s;
            r.dq[i] = a[i] * w[i] * c;
            r.ddq[i] = -a[i] * w[i] * w[i] * s;
        }
        r
    }

    /// One lockstep sample of every lane; false once finished.
    #[inline(always)]
    pub fn step(&mut self) -> bool {
        if self.finished() {
            return false;
        }
        let t = V::splat(self.k as f64) * self.dt;
        let r = self.reference(t);
        let load = self
            .loaded
            .then(|| LoadLanes::over_step(self.b, t, self.dt));
        for c in 0..self.kinds.len() {
            self.step_kind(c, &r, load.as_ref());
        }
        self.k += 1;
        true
    }

    /// Which lanes of controller `c` take this sample.
    fn live(&self, c: usize) -> [bool; 4] {
        let mut live = [false; 4];
        for (i, l) in live.iter_mut().enumerate().take(V::L) {
            *l = self.kinds[c].alive[i] && self.k < self.n[i];
        }
        live
    }

    #[inline(always)]
    fn step_kind(&mut self, c: usize, r: &RefLanes<V>, load: Option<&LoadLanes<V>>) {
        let live = self.live(c);
        let mask = gather::<V>(|i| f64::from_bits(if live[i] { u64::MAX } else { 0 }));
        let kl = &mut self.kinds[c];
        let trig0 = TrigLanes::of(&kl.arm.q);
        let req = match &mut kl.law {
            LaneLaw::FuzzyFnn(ff) => ff.torque(r, &kl.arm, mask),
            LaneLaw::ComputedTorque(ct) => ct.torque(r, &kl.arm, &trig0),
        };
        let tau = self.sample(c, r, &req, &live);
        let kl = &mut self.kinds[c];
        let new = rk4(&self.plant, load, self.dt, &kl.arm, &trig0, &tau);
        self.advance(c, new, &live);
    }

    /// The controller's half of the sample on each live lane, as `Run::sample`: the torque
    /// checked, clamped and measured. Returns the torques to hold (0 on the other lanes).
    fn sample(&mut self, c: usize, r: &RefLanes<V>, req: &Pair<V>, live: &[bool; 4]) -> Pair<V> {
        let mut tau = [[0.0; 4]; 2];
        let kl = &mut self.kinds[c];
        let (req, rq, q) = (req.map(lanes_of), r.q.map(lanes_of), kl.arm.q.map(lanes_of));
        for i in (0..V::L).filter(|&i| live[i]) {
            let scn = self.lanes[i];
            let requested = Vector2::new(req[0][i], req[1][i]);
            if let Some(j) = (0..2).find(|&j| !requested[j].is_finite()) {
                let t_s = self.k as f64 * scn.sim.dt_s;
                let cause = DivergenceCause::NonFiniteTorque { joint: j + 1 };
                kl.out[i].status = RunStatus::Diverged { t_s, cause };
                kl.alive[i] = false;
                continue;
            }
            let (t, clamped) = clamp_torque(&requested, scn.plant.tau_max);
            let o = &mut kl.out[i];
            for j in 0..2 {
                o.metrics[j].push(rq[j][i] - q[j][i], t[j]);
                o.clamped[j] += u64::from(clamped[j]);
                tau[j][i] = t[j];
            }
        }
        [V::load(&tau[0]), V::load(&tau[1])]
    }
}

impl<V: Lane> Batch<'_, V> {
    /// The plant's half on each live lane, as `Run::advance`: the new state checked. Lanes
    /// that stopped (now or before) are set back to their initial state.
    fn advance(&mut self, c: usize, new: ArmLanes<V>, live: &[bool; 4]) {
        let kl = &mut self.kinds[c];
        let mut keep = [0.0; 4];
        let (nq, ndq) = (new.q.map(lanes_of), new.dq.map(lanes_of));
        let finite = match &kl.law {
            LaneLaw::FuzzyFnn(ff) => ff.finite(),
            LaneLaw::ComputedTorque(_) => [true; 4],
        };
        for i in 0..V::L {
            if !(live[i] && kl.alive[i]) {
                continue;
            }
            let scn = self.lanes[i];
            let (q, dq) = ([nq[0][i], nq[1][i]], [ndq[0][i], ndq[1][i]]);
            let finite = finite[i];
            if let Some(cause) = check(scn, q, dq, finite) {
                let t_s = self.k as f64 * scn.sim.dt_s + scn.sim.dt_s;
                kl.out[i].status = RunStatus::Diverged { t_s, cause };
                kl.alive[i] = false;
            } else {
                keep[i] = f64::from_bits(u64::MAX);
            }
        }
        for i in (0..V::L).filter(|&i| live[i] && !kl.alive[i]) {
            if let LaneLaw::FuzzyFnn(ff) = &mut kl.law {
                ff.reset_lane(i, &Fnn::new(&self.lanes[i].ctl.fnn));
            }
        }
        let keep = V::load(&keep);
        let pick = |a: &Pair<V>, b: &Pair<V>| [keep.select(a[0], b[0]), keep.select(a[1], b[1])];
        kl.arm = ArmLanes {
            q: pick(&new.q, &self.initial.q),
            dq: pick(&new.dq, &self.initial.dq),
        };
    }
}

/// The lanes of `v` (the first L of 4).
#[inline(always)]
fn lanes_of<V: Lane>(v: V) -> [f64; 4] {
    let mut a = [0.0; 4];
    v.store(&mut a);
    a
}

/// `Run::check` and `Run::check_slow` on one lane's new state.
fn check(scn: &Scenario, q: [f64; 2], dq: [f64; 2], finite: bool) -> Option<DivergenceCause> {
    let (lq, ldq) = (scn.limits.max_q_rad, scn.limits.max_dq_rad_s);
    let inside = |v: f64, limit: f64| (v.abs() <= limit) & (v.abs() < f64::INFINITY);
    if inside(q[0], lq) & inside(q[1], lq) & inside(dq[0], ldq) & inside(dq[1], ldq) {
        return (!finite).then_some(DivergenceCause::NonFiniteLearning);
    }
    if !(q.iter().chain(dq.iter()).all(|v| v.is_finite())) {
        return Some(DivergenceCause::NonFiniteState);
    }
    for i in 0..2 {
        let (v, limit) = (dq[i].abs(), ldq);
        if v > limit {
            return Some(DivergenceCause::Velocity {
                joint: i + 1,
                value: v,
                limit,
            });
        }
        let (v, limit) = (q[i].abs(), lq);
        if v > limit {
            return Some(DivergenceCause::Position {
                joint: i + 1,
                value: v,
                limit,
            });
        }
    }
    (!finite).then_some(DivergenceCause::NonFiniteLearning)
}

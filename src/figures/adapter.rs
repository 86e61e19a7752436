//! The one place that runs a Lab for the figures, and the streaming reducers it uses: a min–max
//! decimator (peaks and clamped spikes survive, never a point per step is kept) and an RMS per
//! trajectory period at the full sample rate.

use super::{ControllerData, FigureData, FnnData, OpPoint, POINTS_PER_SERIES, PaperCase, Trace};
use crate::sim::controller::fuzzy_fnn::FuzzyFnn;
use crate::sim::fnn::Fnn;
use crate::sim::lab::{LabStep, StepRecord};
use crate::sim::metrics::PeriodRms;
use crate::sim::{ControllerKind, Lab, RunStatus, Scenario};

/// Min–max decimation of a stream of samples: the samples are cut into buckets of a fixed number
/// of steps (about one per pixel column) and each bucket keeps its smallest and largest value, in
/// time order, so peaks and one-step spikes survive. The opening twentieth of the run (the
/// transient, where the clamps are) gets buckets ten times finer, so a zoom on it stays sharp:
/// about `max_points` × 1.45 points in all. Streaming: memory is the output only.
#[derive(Clone, Debug)]
pub struct MinMaxDecimator {
    bucket: u64,
    opening_bucket: u64,
    opening_steps: u64,
    seen: u64,
    n: u64,
    min: (f64, f64),
    max: (f64, f64),
    out: Vec<(f64, f64)>,
}

impl MinMaxDecimator {
    /// A decimator for `total_steps` samples that keeps about `max_points` over the run (two per
    /// bucket), plus the finer opening.
    pub fn new(total_steps: u64, max_points: usize) -> Self {
        let buckets = (max_points / 2).max(1) as u64;
        let bucket = total_steps.div_ceil(buckets).max(1);
        let opening_bucket = (bucket / 10).max(1);
        MinMaxDecimator {
            bucket,
            opening_bucket,
            opening_steps: total_steps / 20,
            seen: 0,
            n: 0,
            min: (0.0, f64::INFINITY),
            max: (0.0, f64::NEG_INFINITY),
            out: Vec::with_capacity(max_points * 3 / 2 + 4),
        }
    }

    /// Adds the sample (t, v); non-finite values are skipped.
    #[inline]
    pub fn push(&mut self, t: f64, v: f64) {
        if !v.is_finite() {
            return;
        }
        if v < self.min.1 {
            self.min = (t, v);
        }
        if v > self.max.1 {
            self.max = (t, v);
        }
        self.n += 1;
        self.seen += 1;
        let size = if self.seen <= self.opening_steps {
            self.opening_bucket
        } else {
            self.bucket
        };
        if self.n >= size {
            self.flush();
        }
    }

    fn flush(&mut self) {
        if self.n > 0 {
            let (a, b) = if self.min.0 <= self.max.0 {
                (self.min, self.max)
            } else {
                (self.max, self.min)
            };
            self.out.push(a);
            if b != a {
                self.out.push(b);
            }
        }
        self.n = 0;
        self.min = (0.0, f64::INFINITY);
        self.max = (0.0, f64::NEG_INFINITY);
    }

    /// The decimated trace.
    pub fn finish(mut self) -> Trace {
        self.flush();
        Trace { points: self.out }
    }
}

/// Decimation of the 2-D operating path (em, ėm) by distance: a sample is kept when it lies more
/// than `eps` from the last kept one, measured in units of the fuzzy input universe (Ge·em,
/// Gde·ėm), so fast transients keep their shape and a settled loop costs few points. When the
/// budget fills, `eps` doubles and the kept points are thinned again, so the count stays bounded.
#[derive(Clone, Debug)]
struct PathDecimator {
    scale: (f64, f64),
    eps: f64,
    max_points: usize,
    last: Option<OpPoint>,
    out: Vec<OpPoint>,
}

impl PathDecimator {
    fn new(scale: (f64, f64), max_points: usize) -> Self {
        let ok = |s: f64| if s.is_finite() && s > 0.0 { s } else { 1.0 };
        PathDecimator {
            scale: (ok(scale.0), ok(scale.1)),
            eps: 4e-3,
            max_points: max_points.max(16),
            last: None,
            out: Vec::with_capacity(max_points + 1),
        }
    }

    fn far(&self, a: &OpPoint, b: &OpPoint) -> bool {
        let dx = (a.em - b.em) * self.scale.0;
        let dy = (a.dem - b.dem) * self.scale.1;
        dx.hypot(dy) > self.eps
    }

    fn push(&mut self, p: OpPoint) {
        if !(p.em.is_finite() && p.dem.is_finite()) {
            return;
        }
        let keep = match self.out.last() {
            None => true,
            Some(q) => self.far(&p, q),
        };
        self.last = Some(p);
        if !keep {
            return;
        }
        self.out.push(p);
        while self.out.len() > self.max_points {
            self.eps *= 2.0;
            let old = std::mem::take(&mut self.out);
            for q in old {
                if self.out.last().is_none_or(|r| self.far(&q, r)) {
                    self.out.push(q);
                }
            }
        }
    }

    fn finish(mut self) -> Vec<OpPoint> {
        if let Some(p) = self.last
            && self.out.last().is_none_or(|q| q.t_s != p.t_s)
        {
            self.out.push(p);
        }
        self.out
    }
}

/// The learning curve of one signal: its RMS over each trajectory period
/// ([`crate::sim::metrics::PeriodRms`]) as (t at the period's end, RMS) points. A trailing
/// partial period counts when it holds at least half a period of samples.
#[derive(Clone, Debug)]
pub struct RmsCurve {
    acc: PeriodRms,
    dt_s: f64,
    last_t: f64,
    out: Vec<(f64, f64)>,
}

impl RmsCurve {
    /// A curve over periods of `period_s`, samples `dt_s` apart.
    pub fn new(period_s: f64, dt_s: f64) -> Self {
        RmsCurve {
            acc: PeriodRms::new(period_s),
            dt_s,
            last_t: 0.0,
            out: Vec::new(),
        }
    }

    /// Adds the sample e at time t (s).
    #[inline]
    pub fn push(&mut self, t: f64, e: f64) {
        if let Some((index, rms)) = self.acc.push(t, e) {
            self.out
                .push(((index + 1) as f64 * self.acc.period_s(), rms));
        }
        self.last_t = t;
    }

    /// (t at the period's end in s, RMS), one per period.
    pub fn finish(mut self) -> Vec<(f64, f64)> {
        let full = self.acc.period_s() / self.dt_s;
        if let Some(rms) = self.acc.open()
            && self.acc.open_samples() as f64 >= 0.5 * full
        {
            self.out.push((self.last_t + self.dt_s, rms));
        }
        self.out
    }
}

/// Per-controller reducers.
struct ControllerCollect {
    q: [MinMaxDecimator; 2],
    e: [MinMaxDecimator; 2],
    tau: [MinMaxDecimator; 2],
    clamped: [Vec<f64>; 2],
    rms: [RmsCurve; 2],
}

impl ControllerCollect {
    fn new(n: u64, period: f64, dt: f64) -> Self {
        let d = || series_decimator(n);
        ControllerCollect {
            q: [d(), d()],
            e: [d(), d()],
            tau: [d(), d()],
            clamped: [Vec::new(), Vec::new()],
            rms: [RmsCurve::new(period, dt), RmsCurve::new(period, dt)],
        }
    }

    fn push(&mut self, t: f64, r: &StepRecord) {
        for i in 0..2 {
            self.q[i].push(t, r.q[i]);
            self.e[i].push(t, r.e[i]);
            self.tau[i].push(t, r.tau[i]);
            self.rms[i].push(t, r.e[i]);
            if r.clamped[i] {
                self.clamped[i].push(t);
            }
        }
    }

    fn finish(self, kind: ControllerKind, status: RunStatus) -> ControllerData {
        let [q0, q1] = self.q;
        let [e0, e1] = self.e;
        let [t0, t1] = self.tau;
        let [r0, r1] = self.rms;
        ControllerData {
            key: kind.key().to_string(),
            label: kind.label().to_string(),
            q: [q0.finish(), q1.finish()],
            e: [e0.finish(), e1.finish()],
            tau: [t0.finish(), t1.finish()],
            clamped_s: self.clamped,
            rms_per_period: [r0.finish(), r1.finish()],
            diverged_at_s: match status {
                RunStatus::Ok => None,
                RunStatus::Diverged { t_s, .. } => Some(t_s),
            },
        }
    }
}

/// Which of the paper's cases a scenario reproduces: the built-in preset whose case it is
/// ([`crate::preset::Case::builtin`], every key of the run and of the paper's two controllers
/// equal), case 1 for the payload presets (Figs. 5–8), case 2 for the disturbance ones
/// (Figs. 9–12).
fn paper_case(scn: &Scenario) -> Option<PaperCase> {
    let stem = crate::preset::Case::of(scn, scn).builtin?;
    if stem.starts_with("case1-") {
        Some(PaperCase::Payload)
    } else if stem.starts_with("case2-") {
        Some(PaperCase::Disturbance)
    } else {
        None
    }
}

/// Where fuzzy + FNN's em, ėm and τfn sit in its [`StepRecord::signals`], looked up by key in
/// the controller's own signal list so a reordering there cannot mix them up.
fn fnn_signal_slots(lab: &Lab) -> Option<[usize; 3]> {
    let defs = lab.run(ControllerKind::FuzzyFnn)?.controller().signals();
    let slot = |key: &str| defs.iter().position(|d| d.key == key);
    Some([slot("em")?, slot("dem")?, slot("tau_fn")?])
}

/// A decimator for one series of a run of `total_steps` samples.
fn series_decimator(total_steps: u64) -> MinMaxDecimator {
    MinMaxDecimator::new(total_steps, POINTS_PER_SERIES)
}

/// The reducers of what fuzzy + FNN adds: τfn and the operating path (em, ėm) per joint, where
/// its signals sit, and the two networks at t = 0. Without fuzzy + FNN in the Lab they stay empty.
struct FnnCollect {
    /// Where em, ėm and τfn sit in fuzzy + FNN's signals.
    slots: Option<[usize; 3]>,
    /// The networks at t = 0, joint 1 and 2.
    initial: Option<[Fnn; 2]>,
    /// τfn per joint.
    tau_fn: [MinMaxDecimator; 2],
    /// The operating path per joint.
    op: [PathDecimator; 2],
}

impl FnnCollect {
    /// The reducers for `lab`, about to run `total_steps` samples of `scn`.
    fn new(lab: &Lab, scn: &Scenario, total_steps: u64) -> Self {
        let universe = (scn.ctl.fuzzy.ge, scn.ctl.fuzzy.gde);
        let path = || PathDecimator::new(universe, 2 * POINTS_PER_SERIES);
        FnnCollect {
            slots: fnn_signal_slots(lab),
            initial: lab
                .controller::<FuzzyFnn>(ControllerKind::FuzzyFnn)
                .map(|c| c.fnn().clone()),
            tau_fn: [series_decimator(total_steps), series_decimator(total_steps)],
            op: [path(), path()],
        }
    }

    /// Adds fuzzy + FNN's signals of one sample, if it has a record there.
    fn push(&mut self, step: &LabStep) {
        let (Some([em, dem, tfn]), Some(r)) = (self.slots, step.get(ControllerKind::FuzzyFnn))
        else {
            return;
        };
        for i in 0..2 {
            self.tau_fn[i].push(step.t_s, r.signals[tfn][i]);
            self.op[i].push(OpPoint {
                t_s: step.t_s,
                em: r.signals[em][i],
                dem: r.signals[dem][i],
            });
        }
    }

    /// The fuzzy + FNN data, with the fuzzy controller and the networks at the end of `lab`'s
    /// run; none without fuzzy + FNN.
    fn finish(self, lab: &Lab) -> Option<FnnData> {
        let [f0, f1] = self.tau_fn;
        let [o0, o1] = self.op;
        match (
            self.initial,
            lab.controller::<FuzzyFnn>(ControllerKind::FuzzyFnn),
        ) {
            (Some(initial), Some(ff)) => Some(FnnData {
                fuzzy: ff.fuzzy().clone(),
                operating: [o0.finish(), o1.finish()],
                tau_fn: [f0.finish(), f1.finish()],
                initial,
                last: ff.fnn().clone(),
            }),
            _ => None,
        }
    }
}

impl FigureData {
    /// Runs `scn` to the end in a [`Lab`] (every controller of its set, 1 to
    /// [`super::MAX_CONTROLLERS`]) and collects what the figures need, decimated to about
    /// [`POINTS_PER_SERIES`] points per series on the fly. The fuzzy + FNN internals
    /// ([`FigureData::fnn`]) are there when fuzzy + FNN is in the set. `stem` names the files.
    /// All Lab access of the figures is here.
    pub fn from_lab_run(scn: &Scenario, stem: &str) -> FigureData {
        Self::from_lab(scn, stem).0
    }

    /// [`FigureData::from_lab_run`], and the lab at the end of the run (its measures and
    /// statuses, for what the command reports beside the figures).
    pub fn from_lab(scn: &Scenario, stem: &str) -> (FigureData, Lab) {
        let mut lab = Lab::new(scn.clone());
        let n = lab.total_steps();
        let dt = scn.sim.dt_s;
        let period = scn.trajectory.period_s();
        let kinds: Vec<ControllerKind> = lab.kinds().collect();
        let mut collect: Vec<ControllerCollect> = kinds
            .iter()
            .map(|_| ControllerCollect::new(n, period, dt))
            .collect();
        let mut q_ref = [series_decimator(n), series_decimator(n)];
        let mut fnn = FnnCollect::new(&lab, scn, n);
        while let Some(step) = lab.step() {
            for i in 0..2 {
                q_ref[i].push(step.t_s, step.q_ref[i]);
            }
            for (c, &kind) in collect.iter_mut().zip(&kinds) {
                if let Some(r) = step.get(kind) {
                    c.push(step.t_s, r);
                }
            }
            fnn.push(step);
        }
        let controllers = collect
            .into_iter()
            .zip(&kinds)
            .map(|(c, &kind)| c.finish(kind, lab.status(kind)))
            .collect();
        let [q0, q1] = q_ref;
        let data = FigureData {
            preset_name: scn.name.clone(),
            stem: stem.to_string(),
            paper_table: scn.paper.as_ref().and_then(|p| p.table),
            paper_case: paper_case(scn),
            dt_s: dt,
            duration_s: n as f64 * dt,
            tau_max: scn.plant.tau_max,
            period_s: period,
            q_ref: [q0.finish(), q1.finish()],
            controllers,
            fnn: fnn.finish(&lab),
        };
        (data, lab)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_max_keeps_spikes_and_bounds_the_count() {
        let n = 30_000u64;
        let mut d = MinMaxDecimator::new(n, 2000);
        for k in 0..n {
            let t = k as f64 * 1e-3;
            let v = if k == 12_345 { 99.0 } else { (t * 3.0).sin() };
            d.push(t, v);
        }
        let tr = d.finish();
        // 1000 buckets over the run, the first 1500 steps in buckets of 3.
        let n_pts = tr.points.len();
        assert!((2800..=3000).contains(&n_pts), "{n_pts}");
        let opening = tr.points.iter().filter(|p| p.0 < 1.5).count();
        assert!((980..=1000).contains(&opening), "{opening}");
        assert!(tr.points.contains(&(12.345, 99.0)));
        assert!(tr.points.windows(2).all(|w| w[0].0 < w[1].0));
    }

    #[test]
    fn the_path_keeps_transients_and_stays_bounded() {
        let mut d = PathDecimator::new((10.0, 1.0), 500);
        // A settled point that never moves costs one point, and the last sample is kept.
        for k in 0..1000 {
            d.push(OpPoint {
                t_s: k as f64,
                em: 0.0,
                dem: 0.0,
            });
        }
        let out = d.finish();
        assert_eq!(out.len(), 2);
        assert_eq!(out[1].t_s, 999.0);
        // A chattering path is thinned to the budget.
        let mut d = PathDecimator::new((10.0, 1.0), 500);
        for k in 0..100_000 {
            let s = if k % 2 == 0 { 1.0 } else { -1.0 };
            d.push(OpPoint {
                t_s: k as f64,
                em: s * (k as f64 * 1e-5),
                dem: 0.3 * s,
            });
        }
        assert!(d.finish().len() <= 501);
    }

    #[test]
    fn short_runs_keep_every_sample() {
        let mut d = MinMaxDecimator::new(10, 2000);
        for k in 0..10 {
            d.push(k as f64, -(k as f64));
        }
        assert_eq!(d.finish().points.len(), 10);
    }

    #[test]
    fn rms_per_period_of_a_sine_is_amplitude_over_root_two() {
        let dt = 1e-3;
        let period = std::f64::consts::TAU;
        let mut r = RmsCurve::new(period, dt);
        let n = (20.0 / dt) as u64; // 3.18 periods: the 0.18 tail is dropped
        for k in 0..n {
            let t = k as f64 * dt;
            r.push(t, 2.0 * t.sin());
        }
        let out = r.finish();
        assert_eq!(out.len(), 3);
        for (i, &(t_end, v)) in out.iter().enumerate() {
            assert!((t_end - (i + 1) as f64 * period).abs() < 1e-9);
            assert!((v - 2.0 / 2f64.sqrt()).abs() < 1e-3, "{v}");
        }
        // A tail of 0.87 periods counts (30 s runs).
        let mut r = RmsCurve::new(period, dt);
        for k in 0..30_000 {
            r.push(k as f64 * dt, 1.0);
        }
        let out = r.finish();
        assert_eq!(out.len(), 5);
        assert!((out[4].0 - 30.0).abs() < 1e-9 && (out[4].1 - 1.0).abs() < 1e-12);
    }
}

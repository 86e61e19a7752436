//! A reference run to compare against (`b` pins the run so far, `B` the preset's untouched run,
//! `n` clears it): its tracking errors as plotted samples (the history's decimation, so at most
//! [`TRACE_CAP`] samples a controller), and its measures and clamp counts when it was pinned.
//! It outlives resets, tuning and other presets until replaced or cleared; the UI draws its
//! traces behind the live ones and its measures beside them.

use super::history::{PlotSample, PlotTrace};
use super::session::{TRACE_CAP, sample_every};
use crate::sim::metrics::JointMeasures;
use crate::sim::{ByController, ControllerKind, Lab, Scenario};

/// A pinned run: what it was, its error traces and its measures.
#[derive(Clone, Debug, PartialEq)]
pub struct ReferenceRun {
    /// What it is, as the note under the measures says: `case1-m2-3 as tuned at t = 30.0 s`.
    pub label: String,
    /// Simulated time it was pinned at (s): the end of its traces and of its measures.
    pub t_end_s: f64,
    /// Times of the samples (s), oldest first.
    t: Vec<f64>,
    /// Per controller, e per joint at each sample (rad); NaN once the controller stopped.
    e: ByController<Vec<[f64; 2]>>,
    /// Measures at `t_end_s`, by controller, per joint.
    pub measures: ByController<[JointMeasures; 2]>,
    /// Clamped steps at `t_end_s`, by controller, per joint.
    pub clamped: ByController<[u64; 2]>,
}

impl ReferenceRun {
    /// The run of `lab` so far, from its plotted history `trace`.
    pub fn of_lab(label: String, lab: &Lab, trace: &PlotTrace) -> Self {
        let kinds: Vec<ControllerKind> = lab.kinds().collect();
        let t = trace.iter().map(|s| s.t_s).collect();
        let e = ByController::from_kinds(kinds.iter().copied(), |k| {
            trace.iter().map(|s| [s.e(k, 0), s.e(k, 1)]).collect()
        });
        ReferenceRun {
            label,
            t_end_s: trace.last().map_or(0.0, |s| s.t_s),
            t,
            e,
            measures: ByController::from_kinds(kinds.iter().copied(), |k| lab.measures(k)),
            clamped: ByController::from_kinds(kinds.iter().copied(), |k| lab.clamped_steps(k)),
        }
    }

    /// `scenario` run from t = 0 for `until_s` (to its end at most) with the workbench's engine
    /// and sampling: the same steps, the same plotted samples as the workbench would record.
    pub fn run(label: String, scenario: Scenario, until_s: f64) -> Self {
        let dt = scenario.sim.dt_s;
        let mut trace = PlotTrace::new(sample_every(dt), TRACE_CAP);
        let mut lab = Lab::new(scenario);
        let n = (until_s.max(0.0) / dt).round() as u64;
        for _ in 0..n {
            let Some(step) = lab.step() else {
                break;
            };
            trace.offer(step.k, || PlotSample::from_step(step));
        }
        ReferenceRun::of_lab(label, &lab, &trace)
    }

    /// True when it has traces of `kind`.
    pub fn has(&self, kind: ControllerKind) -> bool {
        self.e.contains(kind)
    }

    /// The samples of `kind`'s joint `j` with t in [t0, t1], as (t, e).
    pub fn between(
        &self,
        kind: ControllerKind,
        j: usize,
        t0: f64,
        t1: f64,
    ) -> impl Iterator<Item = (f64, f64)> + '_ {
        let a = self.t.partition_point(|&t| t < t0);
        let b = self.t.partition_point(|&t| t <= t1).max(a);
        let e = self
            .e
            .get(kind)
            .map_or(&[][..], |v| &v[a.min(v.len())..b.min(v.len())]);
        self.t[a..b]
            .iter()
            .zip(e)
            .map(move |(&t, e)| (t, e[j.min(1)]))
    }

    /// `kind`'s e per joint at `t` (s), linear between the two samples around it; `None`
    /// outside the traces or for a controller it does not have.
    pub fn e_at(&self, kind: ControllerKind, t: f64) -> Option<[f64; 2]> {
        let e = self.e.get(kind)?;
        let i = self.t.partition_point(|&x| x < t);
        let (&t1, &e1) = (self.t.get(i)?, e.get(i)?);
        if t1 == t || i == 0 {
            return (t1 == t).then_some(e1);
        }
        let (t0, e0) = (self.t[i - 1], e[i - 1]);
        let u = (t - t0) / (t1 - t0);
        Some(std::array::from_fn(|j| e0[j] + u * (e1[j] - e0[j])))
    }

    /// Samples held per controller (bounded by the history's cap).
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when it holds no sample.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CASE: &str = include_str!("../../tests/tui_fixture/case1-m2-3.toml");

    #[test]
    fn a_run_reference_holds_what_the_workbench_records() {
        let scn = crate::preset::parse(CASE).unwrap();
        let r = ReferenceRun::run("r".into(), scn.clone(), 0.5);
        let mut lab = Lab::new(scn);
        let mut trace = PlotTrace::new(10, TRACE_CAP);
        for _ in 0..500 {
            let s = lab.step().unwrap();
            trace.offer(s.k, || PlotSample::from_step(s));
        }
        assert_eq!(r, ReferenceRun::of_lab("r".into(), &lab, &trace));
        assert_eq!(r.len(), 50);
        assert!((r.t_end_s - 0.49).abs() < 1e-12);
        // Between two samples the value is interpolated; on one, it is the sample.
        let ff = ControllerKind::FuzzyFnn;
        let at = |t: f64| trace.iter().find(|s| s.t_s == t).unwrap().e(ff, 0);
        let (a, b) = (
            trace.iter().nth(20).unwrap().t_s,
            trace.iter().nth(21).unwrap().t_s,
        );
        assert_eq!(r.e_at(ff, a).unwrap()[0], at(a));
        let mid = r.e_at(ff, 0.5 * (a + b)).unwrap()[0];
        assert!((mid - 0.5 * (at(a) + at(b))).abs() < 1e-15);
        assert_eq!(r.e_at(ff, 1.0), None, "after its end");
        assert_eq!(r.between(ff, 1, a, b).count(), 2);
    }
}

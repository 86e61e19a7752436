//! The sweep's side of the lane engine ([`crate::sim::lanes`]): which width runs, and the rows
//! of a span of consecutive runs stepped L at a time. Spans the lane engine does not take
//! ([`crate::sim::lanes::supports`], one shape per span) run on the scalar path, run by run.
//!
//! `ARMLAB_SWEEP_LANES` picks the width: `1`, `2` or `4` force it, `0` (or `scalar`) runs the
//! scalar path only; unset (or `auto`), the CPU's ([`crate::sim::lanes::simd::native_width`]).
//! Every width writes the same bytes; the variable exists for tests and measurements.

use std::sync::atomic::{AtomicBool, Ordering};

use super::engine::run_one;
use super::rows::{Row, RowOutcome};
use super::shard::Todo;
use super::spec::Plan;
use crate::sim::lanes::{self, LaneOutcome};
use crate::sim::metrics::JointMeasures;
use crate::sim::{ByController, RunStatus, Scenario};

/// The environment variable that forces the lane width.
pub const WIDTH_VAR: &str = "ARMLAB_SWEEP_LANES";

/// The lane width to run: 0 for the scalar path, else 1, 2 or 4.
pub fn width() -> usize {
    match std::env::var(WIDTH_VAR).as_deref() {
        Ok("0" | "scalar") => 0,
        Ok("1") => 1,
        Ok("2") => 2,
        Ok("4") => 4,
        _ => lanes::simd::native_width(),
    }
}

/// The rows of todo positions `from..to` of `plan`, in order; `None` for the runs dropped when
/// `stop` was set meanwhile (a span in lanes is dropped whole).
pub fn run_span(
    plan: &Plan,
    todo: &Todo,
    (from, to): (u64, u64),
    width: usize,
    stop: &AtomicBool,
) -> Vec<Option<Row>> {
    let points: Vec<_> = (from..to).map(|p| plan.point(todo.index(p))).collect();
    let scns: Vec<Scenario> = points.iter().map(|p| plan.scenario(p)).collect();
    let lanes_take = width > 0
        && scns
            .iter()
            .all(|s| lanes::supports(s) && lanes::same_shape(s, &scns[0]));
    if !lanes_take {
        return (from..to)
            .map(|p| {
                // As the scalar engine's workers: no run starts once the flag is set.
                (!stop.load(Ordering::Relaxed))
                    .then(|| run_one(plan, todo.index(p), stop))
                    .flatten()
            })
            .collect();
    }
    let halt = || stop.load(Ordering::Relaxed);
    let Some(outcomes) = lanes::run(&scns, width, &halt) else {
        return vec![None; scns.len()];
    };
    points
        .into_iter()
        .zip(outcomes)
        .zip(&scns)
        .map(|((point, outs), scn)| {
            let results = ByController::from_kinds(outs.iter().map(|(k, _)| *k), |k| {
                let o = &outs.iter().find(|(c, _)| *c == k).expect("listed").1;
                outcome(o, scn)
            });
            Some(Row {
                index: point.index,
                seed: point.seed,
                values: point.values,
                results,
            })
        })
        .collect()
}

/// A controller's row fields from its lane outcome, as `Row::of_lab` takes them from a Lab.
fn outcome(o: &LaneOutcome, scn: &Scenario) -> RowOutcome {
    let m = match o.status {
        RunStatus::Ok => o.metrics.each_ref().map(|a| a.measures(&scn.measures)),
        RunStatus::Diverged { .. } => [JointMeasures::default(); 2],
    };
    RowOutcome::of(m, o.clamped, o.status, o.metrics[0].samples())
}

//! The sweep's side of the lane engine ([`crate::sim::lanes`]): which width runs, and the rows
//! of a span of consecutive runs stepped L at a time. Spans the lane engine does not take
//! ([`crate::sim::lanes::supports`], one shape per span) are left to the scalar path.
//!
//! `ARMLAB_SWEEP_LANES` picks the width: `1`, `2` or `4` force it, `0` (or `scalar`) runs the
//! scalar path only; unset (or `auto`), the CPU's ([`crate::sim::lanes::simd::native_width`]).
//! Every width writes the same bytes; the variable exists for tests and measurements.

use std::sync::atomic::{AtomicBool, Ordering};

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

/// [`width`], and the runs a worker takes at a time (the width, 1 for the scalar path).
pub fn width_and_span() -> (usize, u64) {
    let w = width();
    (w, w.max(1) as u64)
}

/// The rows of todo positions `from..to` of `plan` stepped `width` at a time, in order
/// (`None` for every run when `stop` was set meanwhile: a span is dropped whole); `None` when
/// the lane engine does not take the span (a run it does not [`lanes::supports`], or two
/// shapes), for the scalar path to run.
pub fn run_span(
    plan: &Plan,
    todo: &Todo,
    (from, to): (u64, u64),
    width: usize,
    stop: &AtomicBool,
) -> Option<Vec<Option<Row>>> {
    let points: Vec<_> = (from..to).map(|p| plan.point(todo.index(p))).collect();
    let scns: Vec<Scenario> = points.iter().map(|p| plan.scenario(p)).collect();
    let take = scns
        .iter()
        .all(|s| lanes::supports(s) && lanes::same_shape(s, &scns[0]));
    if !take {
        return None;
    }
    let halt = || stop.load(Ordering::Relaxed);
    let Some(outcomes) = lanes::run(&scns, width, &halt) else {
        return Some(vec![None; scns.len()]);
    };
    let rows = points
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
        .collect();
    Some(rows)
}

/// A controller's row fields from its lane outcome, as `Row::of_lab` takes them from a Lab.
fn outcome(o: &LaneOutcome, scn: &Scenario) -> RowOutcome {
    let m = match o.status {
        RunStatus::Ok => o.metrics.each_ref().map(|a| a.measures(&scn.measures)),
        RunStatus::Diverged { .. } => [JointMeasures::default(); 2],
    };
    RowOutcome::of(m, o.clamped, o.status, o.metrics[0].samples())
}

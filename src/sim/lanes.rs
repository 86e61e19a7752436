//! The lane engine: L runs of a sweep stepped together in structure-of-arrays form, L = 4 on
//! CPUs with AVX2 and 2 elsewhere (chosen at run time, [`simd::native_width`]), with the same
//! results as the scalar [`super::Lab`] to the bit: every lane does the scalar path's IEEE
//! operations in its order (the inlined sin/cos/exp are plain arithmetic and table look-ups,
//! [`super::fastmath::lane_math`]; nothing is fused into a multiply–add), and what the scalar
//! code branches on per run is a mask or done per lane by the scalar code itself.
//!
//! What it runs is [`supports`]: the paper's two controllers (fuzzy + FNN with the FNN on and
//! `fnn.update = before`, computed torque; either or both) with the built-in fuzzy table. A
//! batch's runs also share the shapes that set the amount of work ([`same_shape`]): the
//! controller set and the FNN's p. Anything else runs on the scalar path.

mod arm;
mod batch;
mod network;
pub mod simd;

pub use batch::LaneOutcome;

use super::fnn::FnnUpdate;
use super::kind::ControllerKind;
use super::scenario::Scenario;
use simd::{Lane, LaneFn};

/// True when the lane engine runs `scn` exactly as the scalar Lab does; false sends it to the
/// scalar path. Every field of the scenario is named, so a new one must be decided on here.
pub fn supports(scn: &Scenario) -> bool {
    let Scenario {
        name: _,
        description: _,
        sim: _,
        plant: _,
        lab,
        initial: _,
        trajectory: _,
        disturbance: _,
        ctl,
        measures: _,
        limits: _,
        paper: _,
        sensor,
        actuator,
    } = scn;
    let kinds = super::Lab::kinds_of(scn);
    let known =
        |k: &ControllerKind| matches!(k, ControllerKind::FuzzyFnn | ControllerKind::ComputedTorque);
    let once = kinds
        .iter()
        .enumerate()
        .all(|(i, k)| !kinds[..i].contains(k));
    let ff = !kinds.contains(&ControllerKind::FuzzyFnn)
        || (ctl.fnn.enabled
            && ctl.fnn.update == FnnUpdate::Before
            && matches!(ctl.fuzzy.import(), Ok(None)));
    let _ = lab;
    // The sensor's noise, filter and delay and the actuator's lag are the scalar path's only.
    let ideal = sensor.is_ideal() && actuator.lag_s == 0.0;
    kinds.iter().all(known) && once && ff && ideal && scn.sim.steps() > 0
}

/// True when `a` and `b` (both [`supports`]) can share a batch: the same controllers in the
/// same order and the same FNN size.
pub fn same_shape(a: &Scenario, b: &Scenario) -> bool {
    super::Lab::kinds_of(a) == super::Lab::kinds_of(b)
        && super::fnn::Fnn::new(&a.ctl.fnn).p == super::fnn::Fnn::new(&b.ctl.fnn).p
}

/// Steps between two looks at `halt`.
const HALT_CHECK_STEPS: u64 = 2048;

/// Per run of a batch, its controllers' outcomes in the run's controller order.
pub type Outcomes = Vec<Vec<(ControllerKind, LaneOutcome)>>;

struct LaneJob<'a> {
    runs: &'a [Scenario],
    halt: &'a dyn Fn() -> bool,
}

impl LaneFn for LaneJob<'_> {
    type Out = Option<Outcomes>;

    #[inline(always)]
    fn call<V: Lane>(self) -> Option<Outcomes> {
        let mut out = Vec::with_capacity(self.runs.len());
        for chunk in self.runs.chunks(V::L) {
            let mut b = batch::Batch::<V>::new(chunk);
            let mut k = 0u64;
            while b.step() {
                k += 1;
                if k.is_multiple_of(HALT_CHECK_STEPS) && (self.halt)() {
                    return None;
                }
            }
            out.extend(b.into_outcomes(chunk.len()));
        }
        Some(out)
    }
}

/// Runs `runs` (each [`supports`], all of [`same_shape`]) `width` at a time (1, 2 or 4) and
/// returns their outcomes in order; `None` when `halt` said so meanwhile (looked at every
/// few thousand steps).
pub fn run(runs: &[Scenario], width: usize, halt: &dyn Fn() -> bool) -> Option<Outcomes> {
    if runs.is_empty() {
        return Some(Vec::new());
    }
    simd::dispatch(width, LaneJob { runs, halt })
}

//! The arm's recent past for the arm panel: each controller's joint angles over the last
//! [`TRAIL_S`] seconds, one sample every [`SAMPLE_EVERY_S`](super::SAMPLE_EVERY_S) of simulated
//! time, in a fixed ring per controller (bounded, and never reallocated while stepping).

use super::history::Ring;
use crate::sim::{ByController, ControllerKind, LabStep};

/// How far back the end-effector's trail reaches (s of simulated time).
pub const TRAIL_S: f64 = 2.0;

/// Recent joint angles q (rad) per controller, oldest first.
#[derive(Clone, Debug)]
pub struct ArmTrail {
    every: u64,
    rings: ByController<Ring<[f64; 2]>>,
}

impl ArmTrail {
    /// An empty trail for `kinds`, sampling every `every` (≥ 1) steps of `dt_s`.
    pub fn new(kinds: impl IntoIterator<Item = ControllerKind>, every: u64, dt_s: f64) -> Self {
        let every = every.max(1);
        let span = TRAIL_S / (every as f64 * dt_s);
        let cap = if span.is_finite() {
            (span.ceil() as usize).clamp(2, 4096)
        } else {
            2
        };
        ArmTrail {
            every,
            rings: ByController::from_kinds(kinds, |_| Ring::new(cap)),
        }
    }

    /// Takes the angles of `step`'s records when its index falls on the sampling (a stopped
    /// controller has no record and adds nothing).
    pub fn offer(&mut self, step: &LabStep) {
        if !step.k.is_multiple_of(self.every) {
            return;
        }
        for (k, ring) in self.rings.iter_mut() {
            if let Some(r) = step.get(k) {
                ring.push(r.q);
            }
        }
    }

    /// `kind`'s recent angles, oldest first (none for a controller that does not run).
    pub fn of(&self, kind: ControllerKind) -> impl Iterator<Item = &[f64; 2]> + '_ {
        self.rings.get(kind).into_iter().flat_map(Ring::iter)
    }

    /// The most samples kept per controller.
    pub fn capacity(&self) -> usize {
        self.rings.values().next().map_or(0, Ring::capacity)
    }

    /// Forgets everything (a reset).
    pub fn clear(&mut self) {
        for (_, ring) in self.rings.iter_mut() {
            ring.clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::ControllerKind::{ComputedTorque as CT, FuzzyFnn as FF};
    use crate::sim::{Lab, Scenario};

    #[test]
    fn the_trail_keeps_the_last_two_seconds_of_each_controller() {
        let text = crate::preset::builtin::builtin("case1-m2-3").expect("built-in");
        let scn: Scenario = crate::preset::parse(text).expect("parses");
        let mut lab = Lab::new(scn);
        let mut trail = ArmTrail::new([FF, CT], 10, 1e-3);
        assert_eq!(trail.capacity(), 200);
        let mut last = None;
        for _ in 0..3000 {
            let step = lab.step().expect("steps").clone();
            trail.offer(&step);
            if step.k.is_multiple_of(10) {
                last = step.get(CT).map(|r| r.q);
            }
        }
        assert_eq!(trail.of(FF).count(), 200);
        assert_eq!(trail.of(CT).last().copied(), last);
        assert_eq!(trail.of(ControllerKind::Pid).count(), 0);
        trail.clear();
        assert_eq!(trail.of(FF).count(), 0);
    }
}

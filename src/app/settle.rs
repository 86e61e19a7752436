//! The settling gate of the live measures: msse and ts (and the CT/FF ratio made of the msse)
//! are shown once the steady window has left the opening transient, and from then on for good.
//!
//! msse is the largest |e| over the steady window [t − W, t]. While the transient is still in
//! the window, its maximum sits there and is far above the steady state's: the msse would be
//! the transient's. The window is taken to be steady once its largest error is not more than
//! `band_msse` (1.1×) above the largest error of the last full period of the reference,
//! [t − P, t] (P = [`Trajectory::period_s`](crate::sim::trajectory::Trajectory::period_s)):
//! one period sees every phase of the motion, so its maximum is the steady state's (a window
//! of less than a period, as the window without its first period was at W = 10 s, P = 2π s,
//! misses the error's peak now and then, and the gate flickered). A joint is released at the
//! first step the window is steady, and stays released until the run starts again: the check
//! runs at every step, so where a value is released does not depend on how many steps a frame
//! takes. This is a display gate only: the measures themselves are the same with or without it.

use crate::sim::{ByController, ControllerKind, Lab};

/// Which joints of which controllers have their msse and ts released.
#[derive(Clone, Debug, Default)]
pub struct SettleGate {
    released: ByController<[bool; 2]>,
}

impl SettleGate {
    /// Nothing released yet, for `lab`'s controllers.
    pub fn new(lab: &Lab) -> Self {
        SettleGate {
            released: ByController::from_kinds(lab.kinds(), |_| [false; 2]),
        }
    }

    /// Back to nothing released (a restart of the run).
    pub fn clear(&mut self) {
        for (_, r) in self.released.iter_mut() {
            *r = [false; 2];
        }
    }

    /// After a step of `lab`: releases each joint whose steady window is now steady.
    pub fn after_step(&mut self, lab: &Lab) {
        let scn = lab.scenario();
        let dt = scn.sim.dt_s;
        let w = (scn.measures.steady_window_s / dt).round() as u64;
        let p = ((scn.trajectory.period_s() / dt).round() as u64).clamp(1, w.max(1));
        let band = scn.measures.band_msse.max(1.0);
        for kind in lab.kinds() {
            let Some(run) = lab.run(kind) else {
                continue;
            };
            if !self.released.contains(kind) {
                self.released.insert(kind, [false; 2]);
            }
            let Some(released) = self.released.get_mut(kind) else {
                continue;
            };
            for (j, r) in released.iter_mut().enumerate() {
                if *r {
                    continue;
                }
                let acc = run.accumulator(j);
                let n = acc.samples();
                if n < w {
                    continue;
                }
                *r = match (acc.suffix_max(n - w), acc.suffix_max(n - p)) {
                    (Some(all), Some(last_period)) => all <= band * last_period,
                    _ => false,
                };
            }
        }
    }

    /// True once `kind`'s joint `j` is released (false for a controller that does not run).
    pub fn released(&self, kind: ControllerKind, j: usize) -> bool {
        self.released.get(kind).is_some_and(|r| r[j.min(1)])
    }
}

//! Fixed-capacity history for the plots: a ring of decimated samples, allocated once.

use crate::sim::LabStep;
use crate::sim::controller::fuzzy_fnn::FuzzyFnnSignals;

/// Controller slots in every per-controller array of the workbench: fuzzy + FNN first.
pub const FF: usize = 0;
/// The computed-torque slot.
pub const CT: usize = 1;

/// One plotted sample of both controllers. `NaN` marks a controller with no record (diverged).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Simulated time (s).
    pub t_s: f64,
    /// Tracking error e = qd − q, `[controller][joint]` (rad).
    pub e: [[f64; 2]; 2],
    /// Applied torque, `[controller][joint]` (N·m).
    pub tau: [[f64; 2]; 2],
    /// Fuzzy + FNN's modified error em per joint (rad).
    pub em: [f64; 2],
    /// Its derivative ėm per joint (rad/s).
    pub dem: [f64; 2],
    /// The learning signal L per joint (N·m).
    pub l: [f64; 2],
}

impl Sample {
    /// The sample of one lockstep step, with fuzzy + FNN's signals of the same step.
    pub fn from_step(step: &LabStep, signals: &FuzzyFnnSignals) -> Option<Self> {
        let t_s = step
            .fuzzy_fnn
            .as_ref()
            .or(step.computed_torque.as_ref())?
            .t_s;
        let mut s = Sample {
            t_s,
            e: [[f64::NAN; 2]; 2],
            tau: [[f64::NAN; 2]; 2],
            em: [f64::NAN; 2],
            dem: [f64::NAN; 2],
            l: [f64::NAN; 2],
        };
        for (slot, rec) in [(FF, &step.fuzzy_fnn), (CT, &step.computed_torque)] {
            if let Some(r) = rec {
                s.e[slot] = finite(r.e);
                s.tau[slot] = finite(r.tau);
            }
        }
        if step.fuzzy_fnn.is_some() {
            s.em = finite(signals.em);
            s.dem = finite(signals.dem);
            s.l = finite(signals.l);
        }
        Some(s)
    }
}

fn finite(v: [f64; 2]) -> [f64; 2] {
    v.map(|x| if x.is_finite() { x } else { f64::NAN })
}

/// A ring buffer of fixed capacity: pushing past it drops the oldest item. Never reallocates.
#[derive(Clone, Debug)]
pub struct Ring<T> {
    buf: Vec<T>,
    cap: usize,
    head: usize,
}

impl<T: Copy> Ring<T> {
    /// An empty ring holding at most `cap` (≥ 1) items.
    pub fn new(cap: usize) -> Self {
        let cap = cap.max(1);
        Ring {
            buf: Vec::with_capacity(cap),
            cap,
            head: 0,
        }
    }

    /// Appends, dropping the oldest item when full.
    pub fn push(&mut self, v: T) {
        if self.buf.len() < self.cap {
            self.buf.push(v);
        } else {
            self.buf[self.head] = v;
            self.head = (self.head + 1) % self.cap;
        }
    }

    /// Number of items held.
    pub fn len(&self) -> usize {
        self.buf.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.buf.is_empty()
    }

    /// The capacity.
    pub fn capacity(&self) -> usize {
        self.cap
    }

    /// Drops every item (keeps the allocation).
    pub fn clear(&mut self) {
        self.buf.clear();
        self.head = 0;
    }

    /// Items oldest first.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = &T> + '_ {
        let (a, b) = self.buf.split_at(self.head);
        b.iter().chain(a.iter())
    }

    /// The newest item.
    pub fn last(&self) -> Option<&T> {
        if self.buf.is_empty() {
            None
        } else if self.buf.len() < self.cap {
            self.buf.last()
        } else {
            Some(&self.buf[(self.head + self.cap - 1) % self.cap])
        }
    }
}

/// Root-mean-square tracking error per trajectory period (2π s), per controller and joint: the
/// learning signal over a run (the FNN's should fall period by period).
#[derive(Clone, Debug)]
pub struct PeriodRms {
    period_s: f64,
    sum: [[f64; 2]; 2],
    n: u64,
    start_s: f64,
    /// Finished periods, oldest first: `[controller][joint]` RMS e (rad); NaN for a controller
    /// that diverged during the period.
    pub done: Ring<[[f64; 2]; 2]>,
    /// How many periods finished in all (the ring keeps the last ones).
    pub count: u64,
}

impl PeriodRms {
    /// Accumulates periods of `period_s`, keeping the last `cap`.
    pub fn new(period_s: f64, cap: usize) -> Self {
        PeriodRms {
            period_s,
            sum: [[0.0; 2]; 2],
            n: 0,
            start_s: 0.0,
            done: Ring::new(cap),
            count: 0,
        }
    }

    /// Adds one sample of both controllers' errors at time `t_s`.
    pub fn push(&mut self, t_s: f64, e: &[[f64; 2]; 2]) {
        if t_s >= self.start_s + self.period_s && self.n > 0 {
            let n = self.n as f64;
            self.done.push(self.sum.map(|c| c.map(|s| (s / n).sqrt())));
            self.count += 1;
            self.sum = [[0.0; 2]; 2];
            self.n = 0;
            self.start_s += self.period_s;
        }
        for c in 0..2 {
            for j in 0..2 {
                self.sum[c][j] += e[c][j] * e[c][j];
            }
        }
        self.n += 1;
    }

    /// The period length (s).
    pub fn period_s(&self) -> f64 {
        self.period_s
    }

    /// Forgets everything.
    pub fn clear(&mut self) {
        self.sum = [[0.0; 2]; 2];
        self.n = 0;
        self.start_s = 0.0;
        self.done.clear();
        self.count = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_drops_the_oldest_and_iterates_in_order() {
        let mut r = Ring::new(3);
        assert!(r.is_empty() && r.last().is_none());
        for i in 0..5 {
            r.push(i);
        }
        assert_eq!(r.len(), 3);
        assert_eq!(r.iter().copied().collect::<Vec<_>>(), vec![2, 3, 4]);
        assert_eq!(r.last(), Some(&4));
        r.clear();
        assert!(r.is_empty());
        r.push(9);
        assert_eq!(r.iter().copied().collect::<Vec<_>>(), vec![9]);
    }

    #[test]
    fn period_rms_of_a_constant_is_the_constant() {
        let mut p = PeriodRms::new(1.0, 8);
        for k in 0..3000 {
            p.push(k as f64 * 1e-3, &[[0.5, -0.25], [2.0, 0.0]]);
        }
        assert_eq!(p.done.len(), 2);
        let last = p.done.last().unwrap();
        assert!((last[0][0] - 0.5).abs() < 1e-12 && (last[0][1] - 0.25).abs() < 1e-12);
        assert!((last[1][0] - 2.0).abs() < 1e-12);
    }
}

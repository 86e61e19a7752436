//! History for the plots: the whole run so far as decimated samples ([`PlotTrace`], which halves its
//! resolution when full, so a run of any length fits), and the RMS error per trajectory period.

use crate::sim::controller::Signals;
use crate::sim::{ByController, LabStep, metrics};

/// One plotted sample of one controller. `NaN` marks a value that was not finite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CtlSample {
    /// Tracking error e = qd − q per joint (rad).
    pub e: [f64; 2],
    /// Applied torque per joint (N·m).
    pub tau: [f64; 2],
    /// The controller's named signals (see [`crate::sim::Controller::signals`]).
    pub signals: Signals,
}

/// One plotted sample of every controller still running.
#[derive(Clone, Debug, PartialEq)]
pub struct PlotSample {
    /// Simulated time (s).
    pub t_s: f64,
    /// By controller; a stopped (diverged) controller has none.
    pub ctl: ByController<CtlSample>,
}

impl PlotSample {
    /// The sample of one lockstep step.
    pub fn from_step(step: &LabStep) -> Self {
        PlotSample {
            t_s: step.t_s,
            ctl: step.records.map(|_, r| CtlSample {
                e: finite(r.e),
                tau: finite(r.tau),
                signals: r.signals.map(finite),
            }),
        }
    }

    /// Joint `j`'s error of `kind`, NaN when it has none.
    pub fn e(&self, kind: crate::sim::ControllerKind, j: usize) -> f64 {
        self.ctl.get(kind).map_or(f64::NAN, |c| c.e[j])
    }

    /// Joint `j`'s torque of `kind`, NaN when it has none.
    pub fn tau(&self, kind: crate::sim::ControllerKind, j: usize) -> f64 {
        self.ctl.get(kind).map_or(f64::NAN, |c| c.tau[j])
    }

    /// Joint `j`'s value of signal slot `slot` of `kind`, NaN when it has none.
    pub fn signal(&self, kind: crate::sim::ControllerKind, slot: usize, j: usize) -> f64 {
        self.ctl
            .get(kind)
            .and_then(|c| c.signals.get(slot))
            .map_or(f64::NAN, |v| v[j])
    }
}

fn finite(v: [f64; 2]) -> [f64; 2] {
    v.map(|x| if x.is_finite() { x } else { f64::NAN })
}

/// The whole run so far, decimated: a sample every `every` steps, at most `cap` samples. When
/// full, every other sample goes and `every` doubles, so the trace always spans t = 0 to now.
#[derive(Clone, Debug)]
pub struct PlotTrace {
    samples: Vec<PlotSample>,
    every: u64,
    base: u64,
    cap: usize,
}

impl PlotTrace {
    /// An empty trace sampling every `every` (≥ 1) steps, holding at most `cap` (≥ 4) samples.
    pub fn new(every: u64, cap: usize) -> Self {
        let every = every.max(1);
        PlotTrace {
            samples: Vec::new(),
            every,
            base: every,
            cap: cap.max(4),
        }
    }

    /// Offers the sample of step `k`; kept when `k` falls on the current decimation.
    pub fn offer(&mut self, k: u64, sample: impl FnOnce() -> PlotSample) {
        if !k.is_multiple_of(self.every) {
            return;
        }
        if self.samples.len() >= self.cap {
            let mut i = 0;
            self.samples.retain(|_| {
                i += 1;
                i % 2 == 1
            });
            self.every = self.every.saturating_mul(2);
            if !k.is_multiple_of(self.every) {
                return;
            }
        }
        self.samples.push(sample());
    }

    /// The most samples it holds.
    pub fn capacity(&self) -> usize {
        self.cap
    }

    /// Steps between samples now.
    pub fn every(&self) -> u64 {
        self.every
    }

    /// Samples held.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Samples oldest first.
    pub fn iter(&self) -> std::slice::Iter<'_, PlotSample> {
        self.samples.iter()
    }

    /// The samples with t in [t0, t1].
    pub fn between(&self, t0: f64, t1: f64) -> &[PlotSample] {
        let a = self.samples.partition_point(|s| s.t_s < t0);
        let b = self.samples.partition_point(|s| s.t_s <= t1);
        &self.samples[a..b.max(a)]
    }

    /// The newest sample.
    pub fn last(&self) -> Option<&PlotSample> {
        self.samples.last()
    }

    /// Forgets everything (back to the first decimation).
    pub fn clear(&mut self) {
        self.samples.clear();
        self.every = self.base;
    }
}

/// A ring buffer of fixed capacity: pushing past it drops the oldest item. Never reallocates.
#[derive(Clone, Debug)]
pub struct Ring<T> {
    buf: Vec<T>,
    cap: usize,
    head: usize,
}

impl<T: Clone> Ring<T> {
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

/// Root-mean-square tracking error per trajectory period, per controller and joint: the
/// learning signal over a run (the FNN's should fall period by period), one
/// [`metrics::PeriodRms`] per controller and joint.
#[derive(Clone, Debug)]
pub struct PeriodLog {
    period_s: f64,
    acc: ByController<[metrics::PeriodRms; 2]>,
    /// Finished periods, oldest first: by controller, RMS e per joint (rad); NaN for a
    /// controller that diverged during the period.
    pub done: Ring<ByController<[f64; 2]>>,
    /// The first finished period, kept when the ring drops it.
    pub first: Option<ByController<[f64; 2]>>,
    /// How many periods finished in all (the ring keeps the last ones).
    pub count: u64,
}

impl PeriodLog {
    /// Accumulates periods of `period_s` for `kinds`, keeping the last `cap`.
    pub fn new(
        period_s: f64,
        cap: usize,
        kinds: impl IntoIterator<Item = crate::sim::ControllerKind>,
    ) -> Self {
        let acc = metrics::PeriodRms::new(period_s);
        PeriodLog {
            period_s,
            acc: ByController::from_kinds(kinds, |_| [acc; 2]),
            done: Ring::new(cap),
            first: None,
            count: 0,
        }
    }

    /// Adds one sample at time `t_s`.
    pub fn push(&mut self, s: &PlotSample) {
        let mut closed: Option<ByController<[f64; 2]>> = None;
        for (k, acc) in self.acc.iter_mut() {
            for j in 0..2 {
                if let Some((_, rms)) = acc[j].push(s.t_s, s.e(k, j)) {
                    let kinds = closed.get_or_insert_with(ByController::new);
                    if !kinds.contains(k) {
                        kinds.insert(k, [f64::NAN; 2]);
                    }
                    if let Some(v) = kinds.get_mut(k) {
                        v[j] = rms;
                    }
                }
            }
        }
        if let Some(rms) = closed {
            if self.first.is_none() {
                self.first = Some(rms.clone());
            }
            self.done.push(rms);
            self.count += 1;
        }
    }

    /// The period length (s).
    pub fn period_s(&self) -> f64 {
        self.period_s
    }

    /// Forgets everything.
    pub fn clear(&mut self) {
        for (_, acc) in self.acc.iter_mut() {
            for a in acc.iter_mut() {
                a.clear();
            }
        }
        self.done.clear();
        self.first = None;
        self.count = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64) -> PlotSample {
        PlotSample {
            t_s: t,
            ctl: ByController::new(),
        }
    }

    #[test]
    fn the_trace_spans_the_whole_run_at_any_length() {
        let mut tr = PlotTrace::new(10, 8);
        for k in 0..1000u64 {
            tr.offer(k, || sample(k as f64));
        }
        assert!(tr.len() <= 8);
        assert_eq!(tr.iter().next().unwrap().t_s, 0.0, "t = 0 is kept");
        let ts: Vec<f64> = tr.iter().map(|s| s.t_s).collect();
        assert!(
            ts.windows(2).all(|w| w[1] - w[0] == tr.every() as f64),
            "{ts:?}"
        );
        assert!(tr.last().unwrap().t_s > 800.0);
        assert_eq!(
            tr.between(100.0, 500.0).len(),
            ts.iter().filter(|t| (100.0..=500.0).contains(*t)).count()
        );
        tr.clear();
        assert_eq!(tr.every(), 10);
    }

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
        use crate::sim::ControllerKind::{ComputedTorque as CT, FuzzyFnn as FF};
        let mut p = PeriodLog::new(1.0, 8, [FF, CT]);
        let ctl = |e: [f64; 2]| CtlSample {
            e,
            tau: [0.0; 2],
            signals: Default::default(),
        };
        for k in 0..3000 {
            let mut s = PlotSample {
                t_s: k as f64 * 1e-3,
                ctl: ByController::new(),
            };
            s.ctl.insert(FF, ctl([0.5, -0.25]));
            s.ctl.insert(CT, ctl([2.0, 0.0]));
            p.push(&s);
        }
        assert_eq!(p.done.len(), 2);
        let last = p.done.last().unwrap();
        let ff = last.get(FF).unwrap();
        assert!((ff[0] - 0.5).abs() < 1e-12 && (ff[1] - 0.25).abs() < 1e-12);
        assert!((last.get(CT).unwrap()[0] - 2.0).abs() < 1e-12);
        assert_eq!(p.first.as_ref(), p.done.iter().next());
    }
}

//! The paper's measures (§4.1, SPEC §6) as streaming accumulators, per joint:
//!
//! - **mse**  = (1/T) Σk e_k² dt (rad²), **msat** = (1/T) Σk τ_k² dt of the applied torque (N²·m²);
//! - **msse** = max |e| over the steady window, the last `steady_window_s` of the run (rad);
//! - **ts**   = the first time after which |e| stays inside max(band_rel·|e(0)|, band_msse·msse)
//!   for good: the last exit from the band, never the first entry (s);
//! - **tv**   = (1/(N − 1)) Σ_{k ≥ 1} |τ_k − τ_{k−1}| of the applied torque, its mean change per
//!   step (chattering; N·m, "n/a" below two samples). It depends on dt: compare runs at one dt.
//!
//! Live (before the end) the same formulas apply to the run so far: mse and msat divide by the
//! elapsed time, msse is taken over the last window up to now, ts against that msse.
//!
//! The accumulator keeps a "suffix-maximum staircase" of |e|: the samples larger than every later
//! one. It answers both the maximum over any suffix (msse) and the last sample above any level
//! (ts) exactly; its capacity is reserved up front, so pushing does not allocate within it.
//! It holds at most [`STAIR_MAX`] entries: a run whose |e| falls to a new low more often than
//! that (only at a tiny dt: 10⁷ steps of a smoothly falling error) has its staircase halved,
//! each two neighbours merged into one that keeps the larger value at the later index. Memory
//! stays bounded (16 bytes an entry), and msse and ts can only come out larger (worse) than
//! exact, by at most the span of the merged samples; below the bound they are exact.
//! A measure that is not a finite number (a torque so large its square overflows) is "n/a".

use serde::{Deserialize, Serialize};

use super::param::{ParamRow, Range};

/// How the measures are taken (the paper leaves these open; SPEC §6 fixes them).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasureParams {
    /// Length of the steady-state window at the end of the run (s).
    #[serde(default = "default_window")]
    pub steady_window_s: f64,
    /// Settling band relative to the initial error |e(0)|.
    #[serde(default = "default_band_rel")]
    pub band_rel: f64,
    /// Settling band relative to msse.
    #[serde(default = "default_band_msse")]
    pub band_msse: f64,
}

fn default_window() -> f64 {
    10.0
}
fn default_band_rel() -> f64 {
    0.02
}
fn default_band_msse() -> f64 {
    1.1
}

impl Default for MeasureParams {
    fn default() -> Self {
        MeasureParams {
            steady_window_s: default_window(),
            band_rel: default_band_rel(),
            band_msse: default_band_msse(),
        }
    }
}

/// The measures of one joint. `None` is "n/a": undefined (no samples, or a diverged run).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct JointMeasures {
    /// Maximum |e| over the steady window (rad).
    pub msse: Option<f64>,
    /// Mean-square tracking error (rad²).
    pub mse: Option<f64>,
    /// Mean-square applied torque (N²·m²).
    pub msat: Option<f64>,
    /// Settling time (s).
    pub ts: Option<f64>,
    /// Mean |τ(k) − τ(k − 1)| of the applied torque (N·m).
    pub tv: Option<f64>,
}

/// The most entries a joint's staircase holds (1 MiB): more than any run at a usual dt needs
/// (a paper case has 30 001 samples in all), so their measures are exact.
pub const STAIR_MAX: usize = 1 << 16;

/// Streaming accumulator for one joint.
#[derive(Clone, Debug)]
pub struct JointAccumulator {
    dt: f64,
    n: u64,
    sum_e2: f64,
    sum_tau2: f64,
    /// Σ |τ_k − τ_{k−1}| and the last τ.
    sum_dtau: f64,
    last_tau: f64,
    e0: f64,
    /// (sample index, |e|), strictly decreasing in |e| as the index grows.
    stair: Vec<(u64, f64)>,
}

impl JointAccumulator {
    /// An empty accumulator for samples `dt` apart; `capacity` samples are reserved.
    pub fn new(dt: f64, capacity: usize) -> Self {
        JointAccumulator {
            dt,
            n: 0,
            sum_e2: 0.0,
            sum_tau2: 0.0,
            sum_dtau: 0.0,
            last_tau: 0.0,
            e0: 0.0,
            stair: Vec::with_capacity(capacity.max(1)),
        }
    }

    /// Adds sample k = (number pushed so far) with tracking error `e` and applied torque `tau`.
    #[inline]
    pub fn push(&mut self, e: f64, tau: f64) {
        let a = e.abs();
        if self.n == 0 {
            self.e0 = a;
        } else {
            self.sum_dtau += (tau - self.last_tau).abs();
        }
        self.last_tau = tau;
        self.sum_e2 += e * e;
        self.sum_tau2 += tau * tau;
        while let Some(&(_, v)) = self.stair.last() {
            if v <= a {
                self.stair.pop();
            } else {
                break;
            }
        }
        if self.stair.len() >= STAIR_MAX {
            self.halve();
        }
        self.stair.push((self.n, a));
        self.n += 1;
    }

    /// Merges each two neighbours of the staircase into one: the earlier's value (the larger)
    /// at the later's index, so every suffix maximum and last exit it answers is at least the
    /// exact one. Still strictly decreasing in value as the index grows; no allocation.
    #[cold]
    fn halve(&mut self) {
        let n = self.stair.len();
        for m in 0..n / 2 {
            self.stair[m] = (self.stair[2 * m + 1].0, self.stair[2 * m].1);
        }
        if n % 2 == 1 {
            self.stair[n / 2] = self.stair[n - 1];
        }
        self.stair.truncate(n.div_ceil(2));
    }

    /// Entries on the staircase now (at most [`STAIR_MAX`]).
    pub fn stair_len(&self) -> usize {
        self.stair.len()
    }

    /// Forgets every sample (keeps the allocation).
    pub fn clear(&mut self) {
        self.n = 0;
        self.sum_e2 = 0.0;
        self.sum_tau2 = 0.0;
        self.sum_dtau = 0.0;
        self.last_tau = 0.0;
        self.e0 = 0.0;
        self.stair.clear();
    }

    /// Number of samples pushed.
    pub fn samples(&self) -> u64 {
        self.n
    }

    /// Max |e| over samples with index ≥ `k0` (None when there are none).
    pub fn suffix_max(&self, k0: u64) -> Option<f64> {
        // The first staircase entry at or after k0 is the largest of the suffix.
        let i = self.stair.partition_point(|&(k, _)| k < k0);
        self.stair.get(i).map(|&(_, v)| v)
    }

    /// Index of the last sample with |e| > level (None when no sample exceeds it).
    fn last_above(&self, level: f64) -> Option<u64> {
        // Values decrease along the staircase: the last entry above the level is the latest sample
        // above it (any later sample above it would be on the staircase too).
        let i = self.stair.partition_point(|&(_, v)| v > level);
        if i == 0 {
            None
        } else {
            Some(self.stair[i - 1].0)
        }
    }

    /// The measures over the samples so far.
    pub fn measures(&self, params: &MeasureParams) -> JointMeasures {
        if self.n == 0 {
            return JointMeasures::default();
        }
        let elapsed = self.n as f64 * self.dt;
        let window = (params.steady_window_s / self.dt).round() as u64;
        let k0 = self.n.saturating_sub(window);
        let msse = self.suffix_max(k0);
        let ts = msse.map(|m| {
            let band = (params.band_rel * self.e0).max(params.band_msse * m);
            match self.last_above(band) {
                None => 0.0,
                Some(k) => (k + 1) as f64 * self.dt,
            }
        });
        let finite = |v: Option<f64>| v.filter(|x| x.is_finite());
        JointMeasures {
            msse: finite(msse),
            mse: finite(Some(self.sum_e2 * self.dt / elapsed)),
            msat: finite(Some(self.sum_tau2 * self.dt / elapsed)),
            ts: finite(ts),
            tv: finite((self.n > 1).then(|| self.sum_dtau / (self.n - 1) as f64)),
        }
    }
}

impl MeasureParams {
    /// The `[measures]` table's keys.
    pub fn rows() -> Vec<ParamRow> {
        vec![
            ParamRow::number(
                "steady_window_s",
                "s",
                Range::Positive,
                "msse is the largest |e| over the last steady_window_s of the run",
            )
            .or_default(),
            ParamRow::number(
                "band_rel",
                "",
                Range::NonNegative,
                "settling band relative to |e(0)|",
            )
            .or_default(),
            ParamRow::number(
                "band_msse",
                "",
                Range::NonNegative,
                "settling band relative to msse: band = max(band_rel·|e(0)|, band_msse·msse)",
            )
            .or_default(),
        ]
    }
}

/// The root-mean-square of one signal over each period of the reference: the learning signal
/// of a run (the FNN's should fall period by period), the one accumulator the workbench and the
/// figures both use. The sample at t_k belongs to period ⌊t_k / period⌋.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeriodRms {
    period_s: f64,
    index: i64,
    sum: f64,
    n: u64,
}

impl PeriodRms {
    /// An accumulator for periods of `period_s`.
    pub fn new(period_s: f64) -> Self {
        PeriodRms {
            period_s,
            index: 0,
            sum: 0.0,
            n: 0,
        }
    }

    /// The period length (s).
    pub fn period_s(&self) -> f64 {
        self.period_s
    }

    /// Adds the sample `e` at time `t` (s). When it is the first of a new period, the period
    /// before it is closed and returned: its index and RMS.
    #[inline]
    pub fn push(&mut self, t: f64, e: f64) -> Option<(i64, f64)> {
        let index = (t / self.period_s).floor() as i64;
        let closed = if index != self.index {
            let done = self.open().map(|rms| (self.index, rms));
            self.index = index;
            self.sum = 0.0;
            self.n = 0;
            done
        } else {
            None
        };
        self.sum += e * e;
        self.n += 1;
        closed
    }

    /// The RMS of the period under way so far; `None` before its first sample.
    pub fn open(&self) -> Option<f64> {
        (self.n > 0).then(|| (self.sum / self.n as f64).sqrt())
    }

    /// Samples in the period under way.
    pub fn open_samples(&self) -> u64 {
        self.n
    }

    /// Forgets every sample.
    pub fn clear(&mut self) {
        *self = PeriodRms::new(self.period_s);
    }
}

/// The paper's measures (§4.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Measure {
    /// Maximum |e| over the steady window (rad).
    Msse,
    /// Mean-square error (rad²).
    Mse,
    /// Mean-square applied torque (N²·m²).
    Msat,
    /// Settling time (s).
    Ts,
}

impl Measure {
    /// Every measure, in the paper's order.
    pub const ALL: [Measure; 4] = [Measure::Msse, Measure::Mse, Measure::Msat, Measure::Ts];

    /// Its name in tables (`msse`).
    pub fn name(self) -> &'static str {
        match self {
            Measure::Msse => "msse",
            Measure::Mse => "mse",
            Measure::Msat => "msat",
            Measure::Ts => "ts",
        }
    }

    /// Its SI unit.
    pub fn unit(self) -> &'static str {
        match self {
            Measure::Msse => "rad",
            Measure::Mse => "rad²",
            Measure::Msat => "N²·m²",
            Measure::Ts => "s",
        }
    }

    /// Its value in `m`.
    pub fn of(self, m: &JointMeasures) -> Option<f64> {
        match self {
            Measure::Msse => m.msse,
            Measure::Mse => m.mse,
            Measure::Msat => m.msat,
            Measure::Ts => m.ts,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(signal: impl Fn(f64) -> (f64, f64), dt: f64, t_end: f64) -> JointMeasures {
        let n = (t_end / dt).round() as usize;
        let mut acc = JointAccumulator::new(dt, n);
        for k in 0..n {
            let (e, tau) = signal(k as f64 * dt);
            acc.push(e, tau);
        }
        acc.measures(&MeasureParams::default())
    }

    #[test]
    fn constant_signals() {
        let m = run(|_| (0.1, -3.0), 0.01, 30.0);
        assert!((m.mse.unwrap() - 0.01).abs() < 1e-12);
        assert!((m.msat.unwrap() - 9.0).abs() < 1e-12);
        assert!((m.msse.unwrap() - 0.1).abs() < 1e-15);
        // |e| never leaves the band 1.1·msse: settled from the start.
        assert_eq!(m.ts, Some(0.0));
    }

    #[test]
    fn sine_mean_square_is_half_amplitude_squared() {
        let w = 2.0 * std::f64::consts::PI / 2.0; // 15 whole periods in 30 s
        let m = run(|t| (0.2 * (w * t).sin(), 10.0 * (w * t).cos()), 0.001, 30.0);
        assert!((m.mse.unwrap() - 0.02).abs() < 1e-9);
        assert!((m.msat.unwrap() - 50.0).abs() < 1e-7);
        assert!((m.msse.unwrap() - 0.2).abs() < 1e-6);
    }

    #[test]
    fn settling_is_the_last_exit_not_the_first_entry() {
        // Decays into the band by t ≈ 1 s, bursts out at t ∈ [5, 5.5), then stays small.
        let e = |t: f64| {
            if t < 5.0 {
                (-4.0 * t).exp()
            } else if t < 5.5 {
                0.5
            } else {
                1e-3 * (t * 7.0).sin()
            }
        };
        let m = run(|t| (e(t), 0.0), 0.001, 30.0);
        let msse = m.msse.unwrap();
        assert!((msse - 1e-3).abs() < 1e-5);
        // The band is max(0.02·1, 1.1e-3) = 0.02: the last sample above it is at t = 5.499.
        let ts = m.ts.unwrap();
        assert!((ts - 5.5).abs() < 1e-9, "ts = {ts}");
    }

    #[test]
    fn msse_uses_only_the_last_window() {
        let m = run(|t| (if t < 19.9 { 5.0 } else { 0.01 }, 0.0), 0.001, 30.0);
        assert_eq!(m.msse, Some(0.01));
        let m = run(|t| (if t < 20.01 { 5.0 } else { 0.01 }, 0.0), 0.001, 30.0);
        assert_eq!(m.msse, Some(5.0));
    }

    #[test]
    fn an_overflowing_measure_is_not_a_number() {
        let mut acc = JointAccumulator::new(0.001, 10);
        acc.push(0.1, 1e200);
        let m = acc.measures(&MeasureParams::default());
        assert_eq!(m.msat, None);
        assert!(m.mse.is_some() && m.msse.is_some());
    }

    #[test]
    fn empty_is_not_a_number() {
        let acc = JointAccumulator::new(0.001, 10);
        let m = acc.measures(&MeasureParams::default());
        assert_eq!(m, JointMeasures::default());
    }

    #[test]
    fn a_falling_error_keeps_the_staircase_bounded_and_errs_high() {
        // |e| falls at every sample: each one is a new record, the worst case.
        let n = 3 * STAIR_MAX as u64 + 7;
        let mut acc = JointAccumulator::new(1.0, 16);
        let e = |k: u64| 1.0 - k as f64 / n as f64;
        for k in 0..n {
            acc.push(e(k), 0.0);
            assert!(acc.stair_len() <= STAIR_MAX);
        }
        for k0 in [0, 1, n / 3, n / 2, n - 2, n - 1] {
            let exact = e(k0);
            let got = acc.suffix_max(k0).unwrap();
            assert!(got >= exact, "k0 {k0}: {got} < {exact}");
            // At most the merged span (32 samples after five halvings) earlier.
            assert!(got <= e(k0.saturating_sub(32)), "k0 {k0}: {got}");
        }
        for level in [0.9, 0.5, 0.1] {
            let exact = (0..n).rev().find(|&k| e(k) > level).unwrap();
            let got = acc.last_above(level).unwrap();
            assert!(
                got >= exact && got <= exact + 32,
                "level {level}: {got} vs {exact}"
            );
        }
    }

    #[test]
    fn staircase_matches_brute_force() {
        // Pseudo-random signal, compare suffix maxima and last exits with a direct scan.
        let mut x: u64 = 12345;
        let mut vals = Vec::new();
        let mut acc = JointAccumulator::new(1.0, 500);
        for _ in 0..500 {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let v = ((x >> 33) % 1000) as f64 / 1000.0;
            vals.push(v);
            acc.push(v, 0.0);
        }
        for k0 in [0u64, 1, 17, 250, 499] {
            let brute = vals[k0 as usize..].iter().cloned().fold(0.0, f64::max);
            assert_eq!(acc.suffix_max(k0), Some(brute));
        }
        for level in [0.0, 0.3, 0.9, 0.999, 1.0] {
            let brute = vals.iter().rposition(|&v| v > level).map(|i| i as u64);
            assert_eq!(acc.last_above(level), brute);
        }
    }
}

//! What the paper's ideal loop leaves out, all off by default: the sensor the controllers read
//! the arm through (`[sensor]`: white noise on the measured angles, a first-order filter on the
//! measured rates, a delay of whole steps) and a first-order lag in the drive (`[actuator]`).
//!
//! The plant, and every measure, use the TRUE state: e = qd − q is the arm's tracking error,
//! whatever the controllers believe; msat and tv are of the torque the plant receives.
//!
//! At sample k (t_k = k·dt), with the true state q(k), q̇(k):
//!
//! - **noise**: y(k) = q(k) + σ ⊙ n(k), n(k) two independent standard normal draws (Box–Muller on
//!   two 53-bit uniforms of a ChaCha8 stream seeded by `seed`: n1 = r cos 2πu2, n2 = r sin 2πu2,
//!   r = √(−2 ln(1 − u1)), `libm`'s ln, cos and sin, so a seed gives the same noise everywhere).
//! - **rates**: with noise or the filter on, the controllers' rates are the backward difference
//!   of the measured angles, ẏ(k) = (y(k) − y(k − 1)) / dt (at k = 0 the true q̇(0), the arm's
//!   known initial rest); through the filter (`filter_hz` = f > 0) they are low-passed,
//!   v(k) = a v(k − 1) + (1 − a) ẏ(k), a = exp(−2π f dt), v(0) = ẏ(0). With neither, the rate
//!   is the true q̇(k).
//! - **delay**: the controllers see the measurement (y, its rate) of sample k − d, d =
//!   `delay_steps`; before k = d, the measurement of sample 0. A ring of d + 1 entries, allocated
//!   once.
//! - **actuator lag** (`lag_s` = T > 0): the commanded torque τc(k), clamped to ±tau_max as a
//!   drive limits its command, reaches the plant through τ̇a = (τc − τa)/T, discretised exactly
//!   for a command held over the step: τa(k) = a τa(k − 1) + (1 − a) τc(k), a = exp(−dt/T),
//!   τa(−1) = 0 (the drive starts at rest). τa is what the plant receives over [t_k, t_k + dt],
//!   and what msat and tv measure; it stays within ±tau_max. The clamp (and the clamped count,
//!   and the anti-windup of the controllers) concerns the command.

use nalgebra::Vector2;
use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use super::integrator::ArmState;
use super::param::{ParamRow, Range, Shape};

/// The largest `delay_steps` (1 s at the paper's dt).
pub const MAX_DELAY_STEPS: usize = 1000;

/// The largest seed: 2⁵³ − 1 (seeds pass through `--set` and sweeps as exact numbers).
pub const MAX_SEED: u64 = (1 << 53) - 1;

/// How the controllers measure the arm (`[sensor]`); the default is an ideal sensor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorParams {
    /// Standard deviation of the white Gaussian noise on each measured angle (rad); 0 is none.
    #[serde(default)]
    pub noise_rad: [f64; 2],
    /// Seed of the noise.
    #[serde(default)]
    pub seed: u64,
    /// Cut-off of the first-order filter on the measured rates (Hz); 0 is none.
    #[serde(default)]
    pub filter_hz: f64,
    /// Steps by which the controllers' measurement is late; 0 is none.
    #[serde(default)]
    pub delay_steps: usize,
}

impl SensorParams {
    /// True for an ideal sensor (the controllers see the true state, on time).
    pub fn is_ideal(&self) -> bool {
        !self.noisy() && self.filter_hz == 0.0 && self.delay_steps == 0
    }

    /// True when a noise level is set.
    pub fn noisy(&self) -> bool {
        self.noise_rad.iter().any(|&s| s != 0.0)
    }

    /// True when the whole table is its default (so that files and JSON leave it out).
    pub fn is_default(&self) -> bool {
        *self == SensorParams::default()
    }

    /// The `[sensor]` table's keys.
    pub fn rows() -> Vec<ParamRow> {
        vec![
            ParamRow::pair(
                "noise_rad",
                "rad",
                Range::Between(0.0, 1.0),
                "σ of the white Gaussian noise on each measured angle; 0 is none",
            )
            .or_default(),
            ParamRow::new("seed", Shape::Count, "seed of the sensor noise (ChaCha8)")
                .range(Range::Whole(0, MAX_SEED as usize))
                .or_default(),
            ParamRow::number(
                "filter_hz",
                "Hz",
                Range::Between(0.0, 1e6),
                "first-order low-pass on the measured rates, a = exp(−2π f dt); 0 is none",
            )
            .or_default(),
            ParamRow::new(
                "delay_steps",
                Shape::Count,
                "the controllers see the measurement this many steps late; 0 is none",
            )
            .range(Range::Whole(0, MAX_DELAY_STEPS))
            .or_default(),
        ]
    }
}

/// The drive between the controllers and the plant (`[actuator]`); the default is ideal.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorParams {
    /// Time constant of the first-order lag from commanded to applied torque (s); 0 is none.
    #[serde(default)]
    pub lag_s: f64,
}

impl ActuatorParams {
    /// True when the whole table is its default (so that files and JSON leave it out).
    pub fn is_default(&self) -> bool {
        *self == ActuatorParams::default()
    }

    /// The `[actuator]` table's keys.
    pub fn rows() -> Vec<ParamRow> {
        vec![
            ParamRow::number(
                "lag_s",
                "s",
                Range::Between(0.0, 10.0),
                "first-order lag of the applied torque behind the (clamped) command, \
                 a = exp(−dt/lag_s); 0 is none",
            )
            .or_default(),
        ]
    }
}

/// One measurement: the angles and rates the controllers see.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Reading {
    q: Vector2<f64>,
    dq: Vector2<f64>,
}

/// A sensor's state over a run: its noise stream, the last measured angles, the rate filter
/// and the delay ring. Nothing is allocated after [`Sensor::new`].
#[derive(Clone, Debug)]
pub struct Sensor {
    params: SensorParams,
    dt: f64,
    /// exp(−2π f dt) with the filter on.
    alpha: Option<f64>,
    rng: ChaCha8Rng,
    /// Samples measured so far.
    k: u64,
    last_y: Vector2<f64>,
    rate: Vector2<f64>,
    ring: Vec<Reading>,
}

impl Sensor {
    /// The sensor of `params` at t = 0 for samples `dt_s` apart; `None` for an ideal one.
    pub fn new(params: &SensorParams, dt_s: f64) -> Option<Sensor> {
        if params.is_ideal() {
            return None;
        }
        let zero = Reading {
            q: Vector2::zeros(),
            dq: Vector2::zeros(),
        };
        let alpha = (params.filter_hz > 0.0)
            .then(|| libm::exp(-std::f64::consts::TAU * params.filter_hz * dt_s));
        Some(Sensor {
            params: *params,
            dt: dt_s,
            alpha,
            rng: ChaCha8Rng::seed_from_u64(params.seed),
            k: 0,
            last_y: Vector2::zeros(),
            rate: Vector2::zeros(),
            ring: vec![zero; params.delay_steps + 1],
        })
    }

    /// Back to t = 0: the same noise stream again.
    pub fn reset(&mut self) {
        self.rng = ChaCha8Rng::seed_from_u64(self.params.seed);
        self.k = 0;
        self.last_y = Vector2::zeros();
        self.rate = Vector2::zeros();
    }

    /// Two independent standard normal draws.
    fn normals(&mut self) -> (f64, f64) {
        let unit = |r: &mut ChaCha8Rng| (r.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        let (u1, u2) = (unit(&mut self.rng), unit(&mut self.rng));
        let r = libm::sqrt(-2.0 * libm::log(1.0 - u1));
        let a = std::f64::consts::TAU * u2;
        (r * libm::cos(a), r * libm::sin(a))
    }

    /// Measures the true state `x` of this sample; returns what the controllers see now.
    pub fn measure(&mut self, x: &ArmState) -> ArmState {
        let sigma = self.params.noise_rad;
        let y = if self.params.noisy() {
            let (n1, n2) = self.normals();
            Vector2::new(x.q[0] + sigma[0] * n1, x.q[1] + sigma[1] * n2)
        } else {
            x.q
        };
        let derive = self.params.noisy() || self.alpha.is_some();
        let dq = if !derive {
            x.dq
        } else {
            let raw = if self.k == 0 {
                x.dq
            } else {
                (y - self.last_y) / self.dt
            };
            self.rate = match self.alpha {
                Some(a) if self.k > 0 => self.rate * a + raw * (1.0 - a),
                _ => raw,
            };
            self.rate
        };
        self.last_y = y;
        let n = self.ring.len() as u64;
        self.ring[(self.k % n) as usize] = Reading { q: y, dq };
        let d = self.params.delay_steps as u64;
        let seen = self.ring[(self.k.saturating_sub(d) % n) as usize];
        self.k += 1;
        ArmState {
            q: seen.q,
            dq: seen.dq,
        }
    }
}

/// The drive's lag over a run: the torque it applies now.
#[derive(Clone, Copy, Debug)]
pub struct Lag {
    a: f64,
    applied: Vector2<f64>,
}

impl Lag {
    /// The lag of `params` for samples `dt_s` apart; `None` for an ideal drive.
    pub fn new(params: &ActuatorParams, dt_s: f64) -> Option<Lag> {
        (params.lag_s > 0.0).then(|| Lag {
            a: libm::exp(-dt_s / params.lag_s),
            applied: Vector2::zeros(),
        })
    }

    /// Back to the drive at rest.
    pub fn reset(&mut self) {
        self.applied = Vector2::zeros();
    }

    /// The torque applied over this step for the command `tau_c`.
    #[inline]
    pub fn apply(&mut self, tau_c: &Vector2<f64>) -> Vector2<f64> {
        self.applied = self.applied * self.a + tau_c * (1.0 - self.a);
        self.applied
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(q: f64) -> ArmState {
        ArmState {
            q: Vector2::new(q, -q),
            dq: Vector2::new(1.0, 2.0),
        }
    }

    #[test]
    fn an_ideal_sensor_and_drive_are_none() {
        assert!(Sensor::new(&SensorParams::default(), 1e-3).is_none());
        assert!(Lag::new(&ActuatorParams::default(), 1e-3).is_none());
    }

    #[test]
    fn the_delay_shows_the_sample_d_steps_back_and_sample_0_before() {
        let p = SensorParams {
            delay_steps: 3,
            ..SensorParams::default()
        };
        let mut s = Sensor::new(&p, 1e-3).expect("delayed");
        let seen: Vec<f64> = (0..8).map(|k| s.measure(&state(k as f64)).q[0]).collect();
        assert_eq!(seen, [0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 4.0]);
        // The true rate passes (no noise, no filter), delayed with its angle.
        assert_eq!(s.measure(&state(8.0)).dq, Vector2::new(1.0, 2.0));
    }

    #[test]
    fn noise_has_the_asked_spread_and_replays_from_its_seed() {
        let p = SensorParams {
            noise_rad: [0.01, 0.002],
            seed: 7,
            ..SensorParams::default()
        };
        let mut s = Sensor::new(&p, 1e-3).expect("noisy");
        let n = 20_000;
        let draws: Vec<Vector2<f64>> = (0..n).map(|_| s.measure(&state(0.0)).q).collect();
        for (j, sigma) in [(0, 0.01), (1, 0.002)] {
            let mean = draws.iter().map(|d| d[j]).sum::<f64>() / n as f64;
            let var = draws.iter().map(|d| (d[j] - mean).powi(2)).sum::<f64>() / n as f64;
            assert!(mean.abs() < 4.0 * sigma / (n as f64).sqrt(), "mean {mean}");
            assert!((var.sqrt() / sigma - 1.0).abs() < 0.03, "sd {}", var.sqrt());
        }
        s.reset();
        assert_eq!(s.measure(&state(0.0)).q, draws[0]);
    }

    #[test]
    fn the_lag_is_the_exact_first_order_step_response() {
        let (dt, lag) = (1e-3, 0.02);
        let mut l = Lag::new(&ActuatorParams { lag_s: lag }, dt).expect("lagged");
        let cmd = Vector2::new(100.0, -50.0);
        let mut tau = Vector2::zeros();
        for _ in 0..20 {
            tau = l.apply(&cmd);
        }
        // After 20 steps of a held command: 1 − exp(−20 dt / T) of it.
        let expect = 1.0 - (-20.0 * dt / lag).exp();
        assert!((tau[0] / 100.0 - expect).abs() < 1e-12, "{}", tau[0]);
        assert!((tau[1] / -50.0 - expect).abs() < 1e-12);
    }
}

//! The desired trajectory: per joint `qd_i(t) = offset_i + amplitude_i · sin(omega_i t + phase_i)`.
//! The paper's is `qd = [0.7 sin t ; 0.5 cos t]` rad (phase π/2 on joint 2), with q̇d and q̈d analytic.

use super::fastmath::sin_cos;
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use super::param::{ParamRow, Range};

/// A sinusoid per joint (rad, rad/s).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Trajectory {
    /// Amplitude per joint (rad).
    pub amplitude_rad: [f64; 2],
    /// Angular frequency per joint (rad/s).
    pub omega_rad_s: [f64; 2],
    /// Phase per joint (rad).
    pub phase_rad: [f64; 2],
    /// Constant offset per joint (rad).
    #[serde(default)]
    pub offset_rad: [f64; 2],
}

/// Desired position, velocity and acceleration at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    /// qd (rad).
    pub q: Vector2<f64>,
    /// q̇d (rad/s).
    pub dq: Vector2<f64>,
    /// q̈d (rad/s²).
    pub ddq: Vector2<f64>,
}

impl Trajectory {
    /// The paper's trajectory `[0.7 sin t ; 0.5 cos t]`.
    pub const PAPER: Trajectory = Trajectory {
        amplitude_rad: [0.7, 0.5],
        omega_rad_s: [1.0, 1.0],
        phase_rad: [0.0, std::f64::consts::FRAC_PI_2],
        offset_rad: [0.0, 0.0],
    };

    /// The reference at time `t` (s).
    #[inline(always)]
    pub fn at(&self, t: f64) -> Reference {
        let mut r = Reference {
            q: Vector2::zeros(),
            dq: Vector2::zeros(),
            ddq: Vector2::zeros(),
        };
        for i in 0..2 {
            let (a, w) = (self.amplitude_rad[i], self.omega_rad_s[i]);
            let (s, c) = sin_cos(w * t + self.phase_rad[i]);
            r.q[i] = self.offset_rad[i] + a * s;
            r.dq[i] = a * w * c;
            r.ddq[i] = -a * w * w * s;
        }
        r
    }
}

impl Trajectory {
    /// The `[trajectory]` table's keys.
    pub fn rows() -> Vec<ParamRow> {
        vec![
            ParamRow::pair(
                "amplitude_rad",
                "rad",
                Range::Any,
                "qd_i = offset_i + amplitude_i sin(omega_i t + phase_i)",
            ),
            ParamRow::pair(
                "omega_rad_s",
                "rad/s",
                Range::Any,
                "angular frequency of the reference",
            ),
            ParamRow::pair("phase_rad", "rad", Range::Any, "phase of the reference"),
            ParamRow::pair(
                "offset_rad",
                "rad",
                Range::Any,
                "constant offset of the reference",
            )
            .or_default(),
        ]
    }
}

impl Trajectory {
    /// The reference's period (s): the least time after which both joints repeat. A joint
    /// with no amplitude or no frequency is constant and repeats at any time; two frequencies
    /// in a ratio of whole numbers p/q (q ≤ 12) repeat together after q periods of the slower
    /// one; for any other ratio, which never repeats exactly, the slower joint's period stands
    /// in. 2π s when no joint moves. The paper's ω = [1, 1] gives 2π s; ω = [2, 1] gives 2π s
    /// too (joint 1 repeats twice).
    pub fn period_s(&self) -> f64 {
        let moving = (0..2)
            .filter(|&i| self.amplitude_rad[i] != 0.0)
            .map(|i| self.omega_rad_s[i].abs())
            .filter(|w| w.is_finite() && *w > 0.0);
        let (lo, hi) = moving.fold((f64::INFINITY, 0.0_f64), |(lo, hi), w| {
            (lo.min(w), hi.max(w))
        });
        if !lo.is_finite() {
            return std::f64::consts::TAU;
        }
        let ratio = hi / lo;
        let q = (1..=12)
            .find(|&q| {
                let m = q as f64 * ratio;
                (m - m.round()).abs() <= 1e-9 * m
            })
            .unwrap_or(1);
        let period = q as f64 * std::f64::consts::TAU / lo;
        if period.is_finite() {
            period
        } else {
            std::f64::consts::TAU
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_trajectory_values() {
        let r = Trajectory::PAPER.at(0.0);
        assert!((r.q[0]).abs() < 1e-15 && (r.q[1] - 0.5).abs() < 1e-15);
        assert!((r.dq[0] - 0.7).abs() < 1e-15 && r.dq[1].abs() < 1e-15);
        let t = 1.3;
        let r = Trajectory::PAPER.at(t);
        assert!((r.q[1] - 0.5 * t.cos()).abs() < 1e-15);
        assert!((r.ddq[0] + 0.7 * t.sin()).abs() < 1e-15);
    }

    #[test]
    fn the_period_is_when_both_joints_repeat() {
        let tau = std::f64::consts::TAU;
        let with = |omega: [f64; 2], amplitude: [f64; 2]| Trajectory {
            omega_rad_s: omega,
            amplitude_rad: amplitude,
            ..Trajectory::PAPER
        };
        assert_eq!(Trajectory::PAPER.period_s(), tau);
        assert_eq!(with([2.0, 1.0], [0.7, 0.5]).period_s(), tau);
        assert_eq!(with([1.0, 2.0], [0.7, 0.5]).period_s(), tau);
        assert!((with([3.0, 2.0], [0.7, 0.5]).period_s() - tau).abs() < 1e-12);
        assert_eq!(with([2.0, 2.0], [0.7, 0.5]).period_s(), tau / 2.0);
        // A still joint does not count; nothing moving is 2π.
        assert_eq!(with([2.0, 1.0], [0.7, 0.0]).period_s(), tau / 2.0);
        assert_eq!(with([0.0, 0.0], [0.7, 0.5]).period_s(), tau);
        // No common period: the slower joint's.
        assert_eq!(with([std::f64::consts::E, 1.0], [0.7, 0.5]).period_s(), tau);
    }
}

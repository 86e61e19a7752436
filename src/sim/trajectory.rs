//! The desired trajectory: per joint `qd_i(t) = offset_i + amplitude_i · sin(omega_i t + phase_i)`.
//! The paper's is `qd = [0.7 sin t ; 0.5 cos t]` rad (phase π/2 on joint 2), with q̇d and q̈d analytic.

use super::fastmath::sin_cos;
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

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
    #[inline]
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
}

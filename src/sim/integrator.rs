//! Classic fourth-order Runge–Kutta over one sample, with the control torque held constant
//! (zero-order hold) and the disturbance evaluated at every stage (SPEC §2).

use nalgebra::Vector2;

use super::disturbance::Disturbance;
use super::plant::PlantParams;

/// Joint positions and velocities.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmState {
    /// q (rad).
    pub q: Vector2<f64>,
    /// q̇ (rad/s).
    pub dq: Vector2<f64>,
}

impl ArmState {
    /// Total mechanical energy (J).
    pub fn energy(&self, plant: &PlantParams) -> f64 {
        plant.kinetic_energy(&self.q, &self.dq) + plant.potential_energy(&self.q)
    }
}

#[inline]
fn deriv(
    plant: &PlantParams,
    dist: &Disturbance,
    t: f64,
    s: &ArmState,
    tau: &Vector2<f64>,
) -> (Vector2<f64>, Vector2<f64>) {
    let load = dist.load(t, &s.q, &s.dq);
    (s.dq, plant.acceleration(&s.q, &s.dq, tau, &load))
}

/// Advances `s` from `t` to `t + dt` under the held torque `tau`.
#[inline]
pub fn rk4_step(
    plant: &PlantParams,
    dist: &Disturbance,
    t: f64,
    dt: f64,
    s: &ArmState,
    tau: &Vector2<f64>,
) -> ArmState {
    let h2 = 0.5 * dt;
    let (k1q, k1v) = deriv(plant, dist, t, s, tau);
    let s2 = ArmState {
        q: s.q + k1q * h2,
        dq: s.dq + k1v * h2,
    };
    let (k2q, k2v) = deriv(plant, dist, t + h2, &s2, tau);
    let s3 = ArmState {
        q: s.q + k2q * h2,
        dq: s.dq + k2v * h2,
    };
    let (k3q, k3v) = deriv(plant, dist, t + h2, &s3, tau);
    let s4 = ArmState {
        q: s.q + k3q * dt,
        dq: s.dq + k3v * dt,
    };
    let (k4q, k4v) = deriv(plant, dist, t + dt, &s4, tau);
    let w = dt / 6.0;
    ArmState {
        q: s.q + (k1q + 2.0 * k2q + 2.0 * k3q + k4q) * w,
        dq: s.dq + (k1v + 2.0 * k2v + 2.0 * k3v + k4v) * w,
    }
}

//! Classic fourth-order Runge–Kutta over one sample, with the control torque held constant
//! (zero-order hold) and the disturbance evaluated at every stage (SPEC §2).

use nalgebra::Vector2;

use super::disturbance::{Disturbance, StepLoad};
use super::plant::{PlantParams, Trig};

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
    load: &StepLoad,
    stage: usize,
    s: &ArmState,
    trig: &Trig,
    tau: &Vector2<f64>,
) -> (Vector2<f64>, Vector2<f64>) {
    let d = load.load(stage, &s.q, &s.dq);
    (s.dq, plant.acceleration(trig, &s.dq, tau, &d))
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
    rk4_step_with(plant, &dist.over_step(t, dt), dt, s, &Trig::of(&s.q), tau)
}

/// [`rk4_step`] with the step's disturbance terms and the start state's trigonometry given
/// (the Lab computes them once per sample for every plant and controller).
#[inline]
pub fn rk4_step_with(
    plant: &PlantParams,
    load: &StepLoad,
    dt: f64,
    s: &ArmState,
    trig0: &Trig,
    tau: &Vector2<f64>,
) -> ArmState {
    let h2 = 0.5 * dt;
    let (k1q, k1v) = deriv(plant, load, 0, s, trig0, tau);
    let s2 = ArmState {
        q: s.q + k1q * h2,
        dq: s.dq + k1v * h2,
    };
    let (k2q, k2v) = deriv(plant, load, 1, &s2, &Trig::of(&s2.q), tau);
    let s3 = ArmState {
        q: s.q + k2q * h2,
        dq: s.dq + k2v * h2,
    };
    let (k3q, k3v) = deriv(plant, load, 1, &s3, &Trig::of(&s3.q), tau);
    let s4 = ArmState {
        q: s.q + k3q * dt,
        dq: s.dq + k3v * dt,
    };
    let (k4q, k4v) = deriv(plant, load, 2, &s4, &Trig::of(&s4.q), tau);
    let w = dt / 6.0;
    ArmState {
        q: s.q + (k1q + 2.0 * k2q + 2.0 * k3q + k4q) * w,
        dq: s.dq + (k1v + 2.0 * k2v + 2.0 * k3v + k4v) * w,
    }
}

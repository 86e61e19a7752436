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

    const ZERO: ArmState = ArmState {
        q: Vector2::new(0.0, 0.0),
        dq: Vector2::new(0.0, 0.0),
    };
}

/// What one plant brings to a step: its state at t, that state's trigonometry and the torque
/// held over the step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepStart {
    /// The state at t.
    pub state: ArmState,
    /// The trigonometry of `state.q`.
    pub trig: Trig,
    /// The held torque (N·m).
    pub tau: Vector2<f64>,
}

impl StepStart {
    /// A placeholder (zero state and torque).
    pub const ZERO: StepStart = StepStart {
        state: ArmState::ZERO,
        trig: Trig {
            s1: 0.0,
            c1: 1.0,
            s2: 0.0,
            c2: 1.0,
            s12: 0.0,
            c12: 1.0,
        },
        tau: Vector2::new(0.0, 0.0),
    };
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
    let start = StepStart {
        state: *s,
        trig: *trig0,
        tau: *tau,
    };
    let [out] = rk4_steps_with(plant, load, dt, &[start]);
    out
}

/// [`rk4_step_with`] for `N` independent plants with the same parameters over the same step,
/// stage by stage: the plants' dependency chains (sin_cos → acceleration → next stage) run
/// side by side, so the CPU overlaps them. Each plant's arithmetic is exactly the one-plant
/// step's. Without a disturbance its (zero) load is not evaluated at all: subtracting +0 leaves
/// every value as it is.
#[inline]
pub fn rk4_steps_with<const N: usize>(
    plant: &PlantParams,
    load: &StepLoad,
    dt: f64,
    starts: &[StepStart; N],
) -> [ArmState; N] {
    if load.is_zero() {
        rk4_lanes::<N, false>(plant, load, dt, starts)
    } else {
        rk4_lanes::<N, true>(plant, load, dt, starts)
    }
}

/// q̈ at one stage, with the load (`LOADED`) or without.
#[inline(always)]
fn accel<const LOADED: bool>(
    plant: &PlantParams,
    load: &StepLoad,
    stage: usize,
    s: &ArmState,
    trig: &Trig,
    tau: &Vector2<f64>,
) -> Vector2<f64> {
    if LOADED {
        let d = load.load(stage, &s.q, &s.dq);
        plant.acceleration(trig, &s.dq, tau, &d)
    } else {
        plant.acceleration_unloaded(trig, &s.dq, tau)
    }
}

#[inline(always)]
fn rk4_lanes<const N: usize, const LOADED: bool>(
    plant: &PlantParams,
    load: &StepLoad,
    dt: f64,
    starts: &[StepStart; N],
) -> [ArmState; N] {
    let h2 = 0.5 * dt;
    let mut k1v = [Vector2::zeros(); N];
    let mut k2v = [Vector2::zeros(); N];
    let mut k3v = [Vector2::zeros(); N];
    let mut s2 = [ArmState::ZERO; N];
    let mut s3 = [ArmState::ZERO; N];
    let mut out = [ArmState::ZERO; N];
    for i in 0..N {
        let (s, tau) = (&starts[i].state, &starts[i].tau);
        k1v[i] = accel::<LOADED>(plant, load, 0, s, &starts[i].trig, tau);
        // k1q = s.dq
        s2[i] = ArmState {
            q: s.q + s.dq * h2,
            dq: s.dq + k1v[i] * h2,
        };
    }
    for i in 0..N {
        let (s, tau) = (&starts[i].state, &starts[i].tau);
        k2v[i] = accel::<LOADED>(plant, load, 1, &s2[i], &Trig::of_lanes(&s2[i].q, N), tau);
        // k2q = s2.dq
        s3[i] = ArmState {
            q: s.q + s2[i].dq * h2,
            dq: s.dq + k2v[i] * h2,
        };
    }
    for i in 0..N {
        let tau = &starts[i].tau;
        k3v[i] = accel::<LOADED>(plant, load, 1, &s3[i], &Trig::of_lanes(&s3[i].q, N), tau);
    }
    let w = dt / 6.0;
    for i in 0..N {
        let (s, tau) = (&starts[i].state, &starts[i].tau);
        // k3q = s3.dq
        let s4 = ArmState {
            q: s.q + s3[i].dq * dt,
            dq: s.dq + k3v[i] * dt,
        };
        let k4v = accel::<LOADED>(plant, load, 2, &s4, &Trig::of_lanes(&s4.q, N), tau);
        // k4q = s4.dq
        out[i] = ArmState {
            q: s.q + (s.dq + 2.0 * s2[i].dq + 2.0 * s3[i].dq + s4.dq) * w,
            dq: s.dq + (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v) * w,
        };
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The one-plant step as first written: four stages, the load evaluated in each.
    fn reference(
        p: &PlantParams,
        load: &StepLoad,
        dt: f64,
        s: &ArmState,
        tau: &Vector2<f64>,
    ) -> ArmState {
        let f = |stage: usize, x: &ArmState| {
            let d = load.load(stage, &x.q, &x.dq);
            (x.dq, p.acceleration(&Trig::of(&x.q), &x.dq, tau, &d))
        };
        let h2 = 0.5 * dt;
        let (k1q, k1v) = f(0, s);
        let s2 = ArmState {
            q: s.q + k1q * h2,
            dq: s.dq + k1v * h2,
        };
        let (k2q, k2v) = f(1, &s2);
        let s3 = ArmState {
            q: s.q + k2q * h2,
            dq: s.dq + k2v * h2,
        };
        let (k3q, k3v) = f(1, &s3);
        let s4 = ArmState {
            q: s.q + k3q * dt,
            dq: s.dq + k3v * dt,
        };
        let (k4q, k4v) = f(2, &s4);
        let w = dt / 6.0;
        ArmState {
            q: s.q + (k1q + 2.0 * k2q + 2.0 * k3q + k4q) * w,
            dq: s.dq + (k1v + 2.0 * k2v + 2.0 * k3v + k4v) * w,
        }
    }

    #[test]
    fn plants_stepped_together_are_bit_identical_to_one_at_a_time() {
        let p = PlantParams {
            m1: 0.4,
            m2: 3.0,
            ..PlantParams::NOMINAL
        };
        let starts = [
            (0.2, 0.2, 0.0, 0.0, 300.0, -300.0),
            (-1.3, 2.9, 4.0, -7.5, 12.5, 80.0),
            (0.7, -0.4, -0.3, 0.01, -1e-3, 2e2),
        ]
        .map(|(q1, q2, v1, v2, t1, t2)| {
            let state = ArmState {
                q: Vector2::new(q1, q2),
                dq: Vector2::new(v1, v2),
            };
            StepStart {
                state,
                trig: Trig::of(&state.q),
                tau: Vector2::new(t1, t2),
            }
        });
        for b in [0.0, 100.0] {
            let dist = Disturbance { b };
            for t in [0.0, 1.3, 27.5] {
                let load = dist.over_step(t, 1e-3);
                let together = rk4_steps_with(&p, &load, 1e-3, &starts);
                for (s, got) in starts.iter().zip(together) {
                    let want = reference(&p, &load, 1e-3, &s.state, &s.tau);
                    let bits = |a: &ArmState| [a.q[0], a.q[1], a.dq[0], a.dq[1]].map(f64::to_bits);
                    assert_eq!(bits(&got), bits(&want), "b = {b}, t = {t}");
                    let one = rk4_step(&p, &dist, t, 1e-3, &s.state, &s.tau);
                    assert_eq!(bits(&one), bits(&want), "b = {b}, t = {t}");
                }
            }
        }
    }
}

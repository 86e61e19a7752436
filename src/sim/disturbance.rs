//! The load disturbance of case 2 (paper eq. 15, SPEC §5), acting on the plant side:
//!
//! ```text
//! D(q, q̇, t) = [ b q1 q̇1 sin t ;  b q2 q̇2 cos t ]
//! ```

use super::fastmath::sin_cos;
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use super::param::{ParamRow, Range};

/// Disturbance parameters; `b = 0` (the default) means none.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Disturbance {
    /// Gain b (N·m·s/rad²).
    #[serde(default)]
    pub b: f64,
}

impl Disturbance {
    /// The load torque D at time `t` (N·m).
    #[inline]
    pub fn load(&self, t: f64, q: &Vector2<f64>, dq: &Vector2<f64>) -> Vector2<f64> {
        self.over_step(t, 0.0).load(0, q, dq)
    }

    /// The time terms of one RK4 step from `t` to `t + dt`, computed once and shared by every
    /// plant stepped over it.
    #[inline]
    pub fn over_step(&self, t: f64, dt: f64) -> StepLoad {
        if self.b == 0.0 {
            return StepLoad {
                b: 0.0,
                sin_cos: [(0.0, 0.0); 3],
            };
        }
        let h2 = 0.5 * dt;
        StepLoad {
            b: self.b,
            sin_cos: [sin_cos(t), sin_cos(t + h2), sin_cos(t + dt)],
        }
    }
}

/// sin t and cos t at the three distinct stage times of one RK4 step (t, t + dt/2, t + dt).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepLoad {
    b: f64,
    sin_cos: [(f64, f64); 3],
}

impl StepLoad {
    /// True when there is no load at all (b = 0): every stage's load is zero.
    #[inline]
    pub fn is_zero(&self) -> bool {
        self.b == 0.0
    }

    /// The load torque at stage time `stage` (0: t, 1: t + dt/2, 2: t + dt) (N·m).
    #[inline]
    pub fn load(&self, stage: usize, q: &Vector2<f64>, dq: &Vector2<f64>) -> Vector2<f64> {
        if self.b == 0.0 {
            return Vector2::zeros();
        }
        let (s, c) = self.sin_cos[stage];
        Vector2::new(self.b * q[0] * dq[0] * s, self.b * q[1] * dq[1] * c)
    }
}

impl Disturbance {
    /// The `[disturbance]` table's keys.
    pub fn rows() -> Vec<ParamRow> {
        vec![
            ParamRow::number(
                "b",
                "N·m·s/rad²",
                Range::Any,
                "gain of D = [b q1 q̇1 sin t ; b q2 q̇2 cos t] (paper eq. 15); 0 is none",
            )
            .or_default()
            .live(),
        ]
    }
}

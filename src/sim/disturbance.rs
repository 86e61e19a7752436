//! The load disturbance of case 2 (paper eq. 15, SPEC §5), acting on the plant side:
//!
//! ```text
//! D(q, q̇, t) = [ b q1 q̇1 sin t ;  b q2 q̇2 cos t ]
//! ```

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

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
        if self.b == 0.0 {
            return Vector2::zeros();
        }
        let (s, c) = t.sin_cos();
        Vector2::new(self.b * q[0] * dq[0] * s, self.b * q[1] * dq[1] * c)
    }
}

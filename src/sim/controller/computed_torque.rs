//! Computed torque, the baseline (paper eqs. 13–14, SPEC §3):
//!
//! ```text
//! τ = M̂(q) u + Ĉ(q, q̇) q̇ + ĝ(q),    u = q̈d + kv ė + kp e,    e = qd − q
//! ```
//!
//! M̂, Ĉ, ĝ come from the controller's *nominal* model, kept apart from the true plant.

use std::any::Any;

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use super::{Ansi, Context, Controller, Info, Kind, MarkerShape, Sample, Style};
use crate::sim::model::{ModelParams, ModelUse};
use crate::sim::param::{ParamRow, Range, TableRows};
use crate::sim::plant::PlantParams;

/// Gains and nominal model of the computed-torque controller.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComputedTorqueParams {
    /// Position gain per joint (1/s²).
    pub kp: [f64; 2],
    /// Velocity gain per joint (1/s).
    pub kv: [f64; 2],
    /// The nominal model.
    pub model: ModelParams,
}

/// The computed-torque controller: gains plus the resolved nominal model; it keeps no state.
#[derive(Clone, Debug)]
pub struct ComputedTorque {
    kp: Vector2<f64>,
    kv: Vector2<f64>,
    model: PlantParams,
}

impl ComputedTorque {
    /// Builds the controller; the nominal model's absent fields come from `plant`.
    pub fn new(params: &ComputedTorqueParams, plant: &PlantParams) -> Self {
        ComputedTorque {
            kp: Vector2::from(params.kp),
            kv: Vector2::from(params.kv),
            model: params.model.resolve(plant),
        }
    }

    /// Position gains per joint (1/s²).
    pub fn kp(&self) -> [f64; 2] {
        self.kp.into()
    }

    /// Velocity gains per joint (1/s).
    pub fn kv(&self) -> [f64; 2] {
        self.kv.into()
    }

    /// The nominal model M̂, Ĉ, ĝ are computed from.
    pub fn model(&self) -> &PlantParams {
        &self.model
    }
}

impl Controller for ComputedTorque {
    #[inline]
    fn torque(&mut self, s: &Sample<'_>) -> Vector2<f64> {
        let (r, x) = (s.reference, s.state);
        let e = r.q - x.q;
        let de = r.dq - x.dq;
        let u = r.ddq + self.kv.component_mul(&de) + self.kp.component_mul(&e);
        // The controller's model sees the same angles as the plant: one trigonometry for both.
        self.model.inverse_dynamics_at(s.trig, &x.dq, u)
    }

    fn reset(&mut self) {}

    fn as_any(&self) -> &dyn Any {
        self
    }

    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

impl Kind for ComputedTorque {
    const INFO: Info = Info {
        key: "computed_torque",
        label: "computed torque",
        short: "CT",
        style: Style {
            rgb: [240, 120, 220],
            ansi: Ansi::Magenta,
            figure: [0xd5, 0x5e, 0x00],
            dash: &[12, 6],
            marker: MarkerShape::Square,
        },
    };

    type Params = ComputedTorqueParams;

    fn rows() -> TableRows {
        ComputedTorqueParams::rows()
    }

    fn resolve(params: &mut ComputedTorqueParams, plant: &PlantParams) {
        params.model = params.model.filled(plant);
    }

    fn build(params: &ComputedTorqueParams, ctx: &Context<'_>) -> Self {
        Self::new(params, ctx.plant)
    }

    fn retune(&mut self, params: &ComputedTorqueParams, ctx: &Context<'_>) {
        *self = Self::new(params, ctx.plant);
    }
}

impl ComputedTorqueParams {
    /// The `[computed_torque]` table's keys, its `model` the nominal model every model-based
    /// controller shares.
    pub fn rows() -> TableRows {
        let mut rows = vec![
            ParamRow::pair(
                "kp",
                "1/s²",
                Range::NonNegative,
                "computed-torque position gain per joint",
            )
            .live(),
            ParamRow::pair(
                "kv",
                "1/s",
                Range::NonNegative,
                "computed-torque velocity gain per joint",
            )
            .live(),
        ];
        rows.extend(ModelParams::rows("model", ModelUse::Shared));
        rows.into()
    }
}

//! Computed torque, the baseline (paper eqs. 13–14, SPEC §3):
//!
//! ```text
//! τ = M̂(q) u + Ĉ(q, q̇) q̇ + ĝ(q),    u = q̈d + kv ė + kp e,    e = qd − q
//! ```
//!
//! M̂, Ĉ, ĝ come from the controller's *nominal* model, kept apart from the true plant.

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use std::any::Any;

use super::{Controller, Sample};
use crate::sim::plant::PlantParams;
use crate::sim::scenario::Scenario;

/// What the controller believes of the arm. Masses are required; the rest default to the plant's.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelParams {
    /// Believed m1 (kg).
    pub m1: f64,
    /// Believed m2 (kg).
    pub m2: f64,
    /// Believed r1 (m); the plant's when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub r1: Option<f64>,
    /// Believed r2 (m); the plant's when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub r2: Option<f64>,
    /// Believed J1 (kg·m²); the plant's when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub j1: Option<f64>,
    /// Believed J2 (kg·m²); the plant's when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub j2: Option<f64>,
    /// Believed g0 (m/s²); the plant's when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub g: Option<f64>,
}

impl ModelParams {
    /// The same model with every absent field filled in from `plant`.
    pub fn filled(&self, plant: &PlantParams) -> ModelParams {
        let r = self.resolve(plant);
        ModelParams {
            m1: r.m1,
            m2: r.m2,
            r1: Some(r.r1),
            r2: Some(r.r2),
            j1: Some(r.j1),
            j2: Some(r.j2),
            g: Some(r.g),
        }
    }

    /// The nominal model as plant parameters, filling what is absent from `plant`.
    pub fn resolve(&self, plant: &PlantParams) -> PlantParams {
        PlantParams {
            m1: self.m1,
            m2: self.m2,
            r1: self.r1.unwrap_or(plant.r1),
            r2: self.r2.unwrap_or(plant.r2),
            j1: self.j1.unwrap_or(plant.j1),
            j2: self.j2.unwrap_or(plant.j2),
            g: self.g.unwrap_or(plant.g),
            tau_max: plant.tau_max,
        }
    }
}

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

    /// The controller of `scn`.
    pub fn from_scenario(scn: &Scenario) -> Self {
        Self::new(&scn.computed_torque, &scn.plant)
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
        self.model.mass_matrix_at(s.trig) * u
            + self.model.coriolis_at(s.trig, &x.dq)
            + self.model.gravity_at(s.trig)
    }

    fn reset(&mut self) {}

    fn retune(&mut self, scn: &Scenario) {
        *self = Self::from_scenario(scn);
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}

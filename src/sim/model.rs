//! The arm as the model-based controllers believe it: the nominal M̂, Ĉ, ĝ of computed torque,
//! the gravity compensation of the PID and the equivalent control of sliding mode come from
//! these parameters, kept apart from the true plant (SPEC §3: the mismatch is the experiment).

use serde::{Deserialize, Serialize};

use super::plant::PlantParams;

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

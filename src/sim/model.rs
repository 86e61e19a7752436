//! The arm as the model-based controllers believe it: the nominal M̂, Ĉ, ĝ of computed torque,
//! the gravity compensation of the PID and the equivalent control of sliding mode come from
//! these parameters, kept apart from the true plant (SPEC §3: the mismatch is the experiment).

use serde::{Deserialize, Serialize};

use super::param::{Absent, ParamRow, Range};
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
    /// A model that believes exactly `plant`.
    pub fn of(plant: &PlantParams) -> ModelParams {
        ModelParams {
            m1: plant.m1,
            m2: plant.m2,
            r1: Some(plant.r1),
            r2: Some(plant.r2),
            j1: Some(plant.j1),
            j2: Some(plant.j2),
            g: Some(plant.g),
        }
    }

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

/// How a table uses a nominal model, for its rows' docs and live flags.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelUse {
    /// The model table every model-based controller shares (`[computed_torque.model]`): its
    /// masses are tunable live.
    Shared,
    /// A controller's own model, optional (`[pid.model]`): the shared one when absent.
    Own,
}

impl ModelParams {
    /// The keys of a model table, nested under `table`.
    pub fn rows(table: &str, usage: ModelUse) -> Vec<ParamRow> {
        let fields: [(&str, &str, Range, &'static str); 7] = [
            ("m1", "kg", Range::Positive, "believed m1"),
            ("m2", "kg", Range::Positive, "believed m2"),
            ("r1", "m", Range::Positive, "believed r1"),
            ("r2", "m", Range::Positive, "believed r2"),
            ("j1", "kg·m²", Range::NonNegative, "believed J1"),
            ("j2", "kg·m²", Range::NonNegative, "believed J2"),
            ("g", "m/s²", Range::NonNegative, "believed g0"),
        ];
        fields
            .into_iter()
            .map(|(key, unit, range, doc)| {
                let mass = matches!(key, "m1" | "m2");
                let doc = match (usage, key) {
                    (ModelUse::Own, "m1") => {
                        "believed m1 (the table is optional: computed_torque.model when absent)"
                    }
                    _ => doc,
                };
                let row = ParamRow::number(key, unit, range, doc).nested(table);
                match (mass, usage) {
                    (true, ModelUse::Shared) => row.live(),
                    (true, ModelUse::Own) => row,
                    (false, _) => row.absent(Absent::FromPlant),
                }
            })
            .collect()
    }
}

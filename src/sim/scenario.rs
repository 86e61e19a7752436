//! Everything one run needs, as plain data: what a preset resolves to.

use std::fmt;

use serde::de::{self, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::controller::Context;
use super::disturbance::Disturbance;
use super::kind::{ByController, ControllerKind, ControllerTables};
use super::metrics::MeasureParams;
use super::param::{Absent, ParamRow, Range, Shape};
use super::plant::PlantParams;
use super::realism::{ActuatorParams, SensorParams};
use super::trajectory::Trajectory;

/// The most samples one run may take (`duration_s / dt_s`; validation refuses longer runs):
/// 3600 s at dt = 0.36 ms.
pub const MAX_STEPS: u64 = 10_000_000;

/// Sampling and length of a run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimParams {
    /// Sample time of controller and integrator (s).
    pub dt_s: f64,
    /// Length of the run (s).
    pub duration_s: f64,
}

impl SimParams {
    /// Number of samples N = round(T / dt).
    pub fn steps(&self) -> u64 {
        (self.duration_s / self.dt_s).round() as u64
    }
}

/// Initial state of the arm.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialState {
    /// q(0) (rad).
    pub q_rad: [f64; 2],
    /// q̇(0) (rad/s).
    #[serde(default)]
    pub dq_rad_s: [f64; 2],
}

/// Bounds beyond which a run is declared diverged.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DivergenceLimits {
    /// Largest |q̇| accepted (rad/s).
    #[serde(default = "default_max_dq")]
    pub max_dq_rad_s: f64,
    /// Largest |q| accepted (rad).
    #[serde(default = "default_max_q")]
    pub max_q_rad: f64,
}

fn default_max_dq() -> f64 {
    1e3
}
fn default_max_q() -> f64 {
    1e3
}

impl Default for DivergenceLimits {
    fn default() -> Self {
        DivergenceLimits {
            max_dq_rad_s: default_max_dq(),
            max_q_rad: default_max_q(),
        }
    }
}

/// The paper's measures for one controller in one table (SI units: rad, rad², N²·m², s).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperRow {
    /// msse per joint (rad).
    pub msse: [f64; 2],
    /// mse per joint (rad²).
    pub mse: [f64; 2],
    /// msat per joint (N²·m²).
    pub msat: [f64; 2],
    /// Settling time, one figure for both joints (s).
    pub ts: f64,
}

/// Where a preset's reference numbers come from, and the numbers: in TOML `[paper]` with
/// `source`, `table` and one `[paper.<controller>]` table per controller the paper reports.
#[derive(Clone, Debug, PartialEq)]
pub struct PaperRef {
    /// Bibliographic source of the figures.
    pub source: String,
    /// The paper's table number, when the case is tabled.
    pub table: Option<u32>,
    /// The paper's rows, by controller (the paper has computed torque and fuzzy + FNN).
    pub rows: ByController<PaperRow>,
}

impl Serialize for PaperRef {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("source", &self.source)?;
        if let Some(t) = self.table {
            m.serialize_entry("table", &t)?;
        }
        for (k, row) in self.rows.iter() {
            m.serialize_entry(k.key(), row)?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for PaperRef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct PaperVisitor;
        impl<'de> Visitor<'de> for PaperVisitor {
            type Value = PaperRef;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a [paper] table")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<PaperRef, A::Error> {
                let (mut source, mut table, mut rows) = (None, None, ByController::new());
                while let Some(key) = map.next_key::<String>()? {
                    if key == "source" {
                        source = Some(map.next_value()?);
                    } else if key == "table" {
                        table = map.next_value::<Option<u32>>()?;
                    } else if let Some(kind) = ControllerKind::from_key(&key) {
                        rows.insert(kind, map.next_value()?);
                    } else {
                        return Err(de::Error::custom(format!(
                            "unknown field `{key}`, expected `source`, `table` or a controller"
                        )));
                    }
                }
                Ok(PaperRef {
                    source: source.ok_or_else(|| de::Error::missing_field("source"))?,
                    table,
                    rows,
                })
            }
        }
        d.deserialize_map(PaperVisitor)
    }
}

/// Which controllers a run steps, in lockstep on identical plants.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LabParams {
    /// The controllers, a non-empty set (listed everywhere in [`ControllerKind::ALL`] order);
    /// the paper's two when absent.
    #[serde(default = "default_controllers")]
    pub controllers: Vec<ControllerKind>,
}

fn default_controllers() -> Vec<ControllerKind> {
    ControllerKind::PAPER.to_vec()
}

impl Default for LabParams {
    fn default() -> Self {
        LabParams {
            controllers: default_controllers(),
        }
    }
}

/// A complete, resolved run description. Unknown keys are refused (by the controller tables,
/// which read every key the scenario's own fields do not).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// Short human name.
    pub name: String,
    /// What the case is and how its parameters were chosen.
    #[serde(default)]
    pub description: String,
    /// Sampling and duration.
    pub sim: SimParams,
    /// The true plant.
    pub plant: PlantParams,
    /// Which controllers run.
    #[serde(default)]
    pub lab: LabParams,
    /// Initial state.
    pub initial: InitialState,
    /// Desired trajectory.
    pub trajectory: Trajectory,
    /// Plant-side load disturbance.
    #[serde(default)]
    pub disturbance: Disturbance,
    /// How the controllers measure the arm (ideal, and left out of files, by default).
    #[serde(default, skip_serializing_if = "SensorParams::is_default")]
    pub sensor: SensorParams,
    /// The drive between the controllers and the plant (ideal, and left out, by default).
    #[serde(default, skip_serializing_if = "ActuatorParams::is_default")]
    pub actuator: ActuatorParams,
    /// Every controller's parameter table (`[computed_torque]`, `[pid]`, `[fuzzy]`, `[fnn]`,
    /// …), written as top-level tables.
    #[serde(flatten)]
    pub ctl: ControllerTables,
    /// How the measures are taken.
    #[serde(default)]
    pub measures: MeasureParams,
    /// Divergence bounds.
    #[serde(default)]
    pub limits: DivergenceLimits,
    /// The paper's numbers for this case, where it reports them.
    #[serde(default)]
    pub paper: Option<PaperRef>,
}

impl Scenario {
    /// What the controllers read besides their own tables: the plant, the sample time, the
    /// nominal model and the fuzzy table.
    pub fn context(&self) -> Context<'_> {
        self.ctl.context(&self.plant, self.sim.dt_s)
    }

    /// Fills in what the controller tables leave to the plant (a nominal model's lengths,
    /// inertias and g0), so that the resolved scenario says it explicitly.
    pub fn resolve(&mut self) {
        self.ctl.resolve(&self.plant);
    }
}

impl Scenario {
    /// The top-level keys (the tables have rows of their own).
    pub fn rows() -> Vec<ParamRow> {
        vec![
            ParamRow::new("name", Shape::Text, "short human name"),
            ParamRow::new(
                "description",
                Shape::Text,
                "what the case is and how its parameters were chosen",
            )
            .or_default(),
        ]
    }
}

impl SimParams {
    /// The `[sim]` table's keys.
    pub fn rows() -> Vec<ParamRow> {
        vec![
            ParamRow::number(
                "dt_s",
                "s",
                Range::UpTo(0.01),
                "sample time of controllers and integrator",
            ),
            ParamRow::number("duration_s", "s", Range::UpTo(3600.0), "length of the run"),
        ]
    }
}

impl LabParams {
    /// The `[lab]` table's keys.
    pub fn rows() -> Vec<ParamRow> {
        vec![
            ParamRow::new(
                "controllers",
                Shape::Controllers,
                "the controllers run in lockstep on identical plants (a set)",
            )
            .or_default(),
        ]
    }
}

impl InitialState {
    /// The `[initial]` table's keys.
    pub fn rows() -> Vec<ParamRow> {
        vec![
            ParamRow::pair("q_rad", "rad", Range::Any, "q(0)"),
            ParamRow::pair("dq_rad_s", "rad/s", Range::Any, "q̇(0)").or_default(),
        ]
    }
}

impl DivergenceLimits {
    /// The `[limits]` table's keys.
    pub fn rows() -> Vec<ParamRow> {
        vec![
            ParamRow::number(
                "max_dq_rad_s",
                "rad/s",
                Range::Positive,
                "a run whose |q̇| passes this has diverged",
            )
            .or_default(),
            ParamRow::number(
                "max_q_rad",
                "rad",
                Range::Positive,
                "a run whose |q| passes this has diverged",
            )
            .or_default(),
        ]
    }
}

impl PaperRef {
    /// The `[paper]` table's keys: its source and table number, and a row of the paper's
    /// measures per controller (`[paper.fuzzy_fnn]`, …).
    pub fn rows() -> Vec<ParamRow> {
        let mut rows = vec![
            ParamRow::new(
                "source",
                Shape::Text,
                "bibliographic source of the paper's numbers",
            ),
            ParamRow::new(
                "table",
                Shape::Count,
                "the paper's table number, when the case is tabled",
            )
            .range(Range::Whole(1, 99))
            .absent(Absent::Empty),
        ];
        for &kind in ControllerKind::ALL {
            let r = |key, unit, doc| {
                ParamRow::pair(key, unit, Range::NonNegative, doc).nested(kind.key())
            };
            rows.extend([
                r("msse", "rad", "the paper's msse per joint"),
                r("mse", "rad²", "the paper's mse per joint"),
                r("msat", "N²·m²", "the paper's msat per joint"),
                ParamRow::number(
                    "ts",
                    "s",
                    Range::NonNegative,
                    "the paper's settling time (one figure)",
                )
                .nested(kind.key()),
            ]);
        }
        rows
    }
}

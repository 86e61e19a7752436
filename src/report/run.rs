//! What a finished (or paused) run amounts to: the measures of both controllers beside the
//! paper's, as a serialisable value (for `--json`) and as text tables.

use serde::{Deserialize, Serialize};

use crate::preset::Change;
use crate::sim::metrics::JointMeasures;
use crate::sim::scenario::PaperRow;
use crate::sim::{ByController, ControllerKind, Lab, RunStatus, Scenario};

/// One controller's measures, in SI units; `None` (JSON null) is "n/a".
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerReport {
    /// msse per joint (rad).
    pub msse: [Option<f64>; 2],
    /// mse per joint (rad²).
    pub mse: [Option<f64>; 2],
    /// msat per joint (N²·m²).
    pub msat: [Option<f64>; 2],
    /// Settling time per joint (s).
    pub ts: [Option<f64>; 2],
    /// The larger of the two settling times (s), as the paper reports one figure.
    pub ts_max: Option<f64>,
    /// Mean |τ(k) − τ(k − 1)| of the applied torque per joint (N·m): chattering. Not a paper
    /// measure: `armlab paper` leaves it out (both `None`, not serialised).
    #[serde(default, skip_serializing_if = "none_of_two")]
    pub tv: [Option<f64>; 2],
    /// Steps in which each joint's torque was clamped.
    pub clamped_steps: [u64; 2],
    /// Samples taken.
    pub steps: u64,
    /// Ok, diverged with time and cause, or overflow (a measure not finite in a run that did not
    /// diverge; that measure is then `None`).
    pub status: Outcome,
    /// The paper's row for this controller, where the preset has it.
    pub paper: Option<PaperRow>,
    /// For a fuzzy controller, per joint: which rules fired, how often (`armlab run --json`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rules: Option<[crate::report::rules::JointRules; 2]>,
    /// armlab's values against the paper's row, cell by cell (set by [`crate::report::verdict::attach`]
    /// for `armlab paper`; absent elsewhere).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub verdicts: Option<crate::report::verdict::Verdicts>,
}

fn none_of_two(v: &[Option<f64>; 2]) -> bool {
    v.iter().all(Option::is_none)
}

/// How a controller's run ended, as reported: the run's own status, or `overflow` when it ran
/// without diverging but a measure is not a finite number (a torque so large that its square
/// overflows). Serialised as `{"state": "ok"}`, `{"state": "diverged", "t_s", "cause"}` or
/// `{"state": "overflow", "measures": ["msat[1]", …]}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "state", rename_all = "snake_case")]
pub enum Outcome {
    /// Ran (so far) with finite measures.
    Ok,
    /// Stopped at `t_s` for `cause`.
    Diverged {
        /// Time of the step that failed (s).
        t_s: f64,
        /// Why.
        cause: crate::sim::DivergenceCause,
    },
    /// Did not diverge, but these measures are not finite (`msat[1]`: joint 1's msat).
    Overflow {
        /// The measures concerned, as `name[joint]`.
        measures: Vec<String>,
    },
}

/// The report of one preset's run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// The preset's stem or path as given.
    pub preset: String,
    /// The fully resolved preset.
    pub params: Scenario,
    /// The measures per controller, in display order.
    pub controllers: ByController<ControllerReport>,
    /// The keys whose values differ from the preset's case ([`crate::preset::Case`]): when any
    /// does, a controller's `paper` is its new case's row or null. Absent when none does.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub changed: Vec<Change>,
}

impl Report {
    /// The report of `lab` as it stands.
    pub fn new(preset: &str, lab: &Lab) -> Self {
        Report {
            preset: preset.to_string(),
            params: lab.scenario().clone(),
            controllers: ByController::from_kinds(lab.kinds(), |k| controller_report(lab, k)),
            changed: Vec::new(),
        }
    }

    /// The report, with the keys that differ from the preset's case.
    pub fn with_changes(mut self, changed: Vec<Change>) -> Self {
        self.changed = changed;
        self
    }

    /// One report of `params` from reports of its controllers run apart (each part's
    /// controllers taken as they are; a later part's replaces an earlier one's of the same kind).
    pub fn join(preset: &str, params: &Scenario, parts: Vec<Report>) -> Self {
        let mut controllers = ByController::new();
        for mut part in parts {
            for &kind in ControllerKind::ALL {
                if let Some(c) = part.controllers.remove(kind) {
                    controllers.insert(kind, c);
                }
            }
        }
        Report {
            preset: preset.to_string(),
            params: params.clone(),
            controllers,
            changed: Vec::new(),
        }
    }

    /// The report with each fuzzy controller's rule usage.
    pub fn with_rules(
        mut self,
        rules: ByController<[crate::report::rules::JointRules; 2]>,
    ) -> Self {
        for (kind, r) in rules.iter() {
            if let Some(c) = self.controllers.get_mut(kind) {
                c.rules = Some(r.clone());
            }
        }
        self
    }

    /// True when any controller diverged.
    pub fn any_diverged(&self) -> bool {
        self.controllers
            .values()
            .any(|c| matches!(c.status, Outcome::Diverged { .. }))
    }

    /// One line per controller that diverged or overflowed, for `error:` lines.
    pub fn failures(&self) -> Vec<String> {
        self.controllers
            .iter()
            .filter_map(|(kind, c)| match &c.status {
                Outcome::Ok => None,
                Outcome::Diverged { t_s, cause } => Some(format!(
                    "{} diverged at t = {t_s:.3} s: {cause}",
                    kind.label()
                )),
                Outcome::Overflow { measures } => Some(format!(
                    "{}: {} not a finite number (overflow; the run did not diverge)",
                    kind.label(),
                    measures.join(", ")
                )),
            })
            .collect()
    }

    /// True when any controller diverged or overflowed: `armlab run` exits with 3.
    pub fn any_failed(&self) -> bool {
        self.controllers
            .values()
            .any(|c| !matches!(c.status, Outcome::Ok))
    }
}

fn controller_report(lab: &Lab, kind: ControllerKind) -> ControllerReport {
    let m: [JointMeasures; 2] = lab.measures(kind);
    let ts = [m[0].ts, m[1].ts];
    let ts_max = match ts {
        [Some(a), Some(b)] => Some(a.max(b)),
        _ => None,
    };
    // Once a run has samples, msse, mse and msat are defined; the core gives `None` for one
    // that is not a finite number (a sum of squares that overflowed).
    let steps = lab.run(kind).map_or(0, |r| r.samples());
    let mut overflowed = Vec::new();
    let mut finite = |name: &str, v: [Option<f64>; 2]| {
        let mut out = v;
        for j in 0..2 {
            if steps > 0 && !v[j].is_some_and(f64::is_finite) {
                overflowed.push(format!("{name}[{}]", j + 1));
                out[j] = None;
            }
        }
        out
    };
    let msse = finite("msse", [m[0].msse, m[1].msse]);
    let mse = finite("mse", [m[0].mse, m[1].mse]);
    let msat = finite("msat", [m[0].msat, m[1].msat]);
    let status = match lab.status(kind) {
        RunStatus::Diverged { t_s, cause } => Outcome::Diverged { t_s, cause },
        RunStatus::Ok if !overflowed.is_empty() => Outcome::Overflow {
            measures: overflowed,
        },
        RunStatus::Ok => Outcome::Ok,
    };
    ControllerReport {
        msse,
        mse,
        msat,
        ts,
        ts_max,
        tv: [m[0].tv, m[1].tv],
        clamped_steps: lab.clamped_steps(kind),
        steps,
        status,
        paper: paper_row(lab.scenario(), kind),
        rules: None,
        verdicts: None,
    }
}

/// The paper's row of one controller in `scn`, if its case has one (a scenario's `[paper]` is
/// its own case's: [`crate::preset::case::settle`]).
pub fn paper_row(scn: &Scenario, kind: ControllerKind) -> Option<PaperRow> {
    scn.paper.as_ref()?.rows.get(kind).copied()
}

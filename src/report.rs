//! What a finished (or paused) run amounts to: the measures of both controllers beside the
//! paper's, as a serialisable value (for `--json`) and as text tables.

use std::fmt::Write as _;

use serde::Serialize;

use crate::fmt;
use crate::sim::metrics::JointMeasures;
use crate::sim::scenario::PaperRow;
use crate::sim::{ByController, ControllerKind, Lab, RunStatus, Scenario};

/// One controller's measures, in SI units; `None` (JSON null) is "n/a".
#[derive(Clone, Debug, PartialEq, Serialize)]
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
    pub rules: Option<[crate::rules::JointRules; 2]>,
    /// armlab's values against the paper's row, cell by cell (set by [`crate::verdict::attach`]
    /// for `armlab paper`; absent elsewhere).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub verdicts: Option<crate::verdict::Verdicts>,
}

/// How a controller's run ended, as reported: the run's own status, or `overflow` when it ran
/// without diverging but a measure is not a finite number (a torque so large that its square
/// overflows). Serialised as `{"state": "ok"}`, `{"state": "diverged", "t_s", "cause"}` or
/// `{"state": "overflow", "measures": ["msat[1]", …]}`.
#[derive(Clone, Debug, PartialEq, Serialize)]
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
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// The preset's stem or path as given.
    pub preset: String,
    /// The fully resolved preset.
    pub params: Scenario,
    /// The measures per controller, in display order.
    pub controllers: ByController<ControllerReport>,
}

impl Report {
    /// The report of `lab` as it stands.
    pub fn new(preset: &str, lab: &Lab) -> Self {
        Report {
            preset: preset.to_string(),
            params: lab.scenario().clone(),
            controllers: ByController::from_kinds(lab.kinds(), |k| controller_report(lab, k)),
        }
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
        }
    }

    /// The report with each fuzzy controller's rule usage.
    pub fn with_rules(mut self, rules: ByController<[crate::rules::JointRules; 2]>) -> Self {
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
        clamped_steps: lab.clamped_steps(kind),
        steps,
        status,
        paper: paper_row(lab.scenario(), kind),
        rules: None,
        verdicts: None,
    }
}

/// The paper's row of one controller in `scn`, if the preset has one.
pub fn paper_row(scn: &Scenario, kind: ControllerKind) -> Option<PaperRow> {
    scn.paper.as_ref()?.rows.get(kind).copied()
}

/// Formats an optional value with `f`, or "n/a".
pub fn or_na(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map(f).unwrap_or_else(|| "n/a".to_string())
}

/// The table `armlab run` prints: per controller and joint, with the paper's values beside.
pub fn run_table(r: &Report) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "preset: {} ({})", r.params.name, r.preset);
    let _ = writeln!(
        s,
        "{} s at dt = {} s, m2 = {} kg, b = {}",
        fmt::num(r.params.sim.duration_s),
        fmt::num(r.params.sim.dt_s),
        fmt::num(r.params.plant.m2),
        fmt::num(r.params.disturbance.b)
    );
    if let Some(file) = &r.params.fuzzy.file {
        // Numbers from an imported rule base must say so where they are quoted.
        let _ = writeln!(
            s,
            "fuzzy controller: {} (imported, in place of the built-in table)",
            fmt::printable(file)
        );
    }
    let _ = writeln!(
        s,
        "{:<16} {:>5}  {:>11} {:>11}  {:>11} {:>11}  {:>11} {:>11}  {:>7} {:>7}  {:>8}",
        "controller",
        "joint",
        "msse rad",
        "paper",
        "mse rad²",
        "paper",
        "msat N²m²",
        "paper",
        "ts s",
        "paper",
        "clamped"
    );
    for (kind, c) in r.controllers.iter() {
        for j in 0..2 {
            let p = c.paper;
            let e = |v: Option<f64>| or_na(v, |x| format!("{x:.3e}"));
            let pe = |f: fn(&PaperRow) -> f64| p.as_ref().map(f);
            let paper_ts = if j == 0 { pe(|p| p.ts) } else { None };
            let _ = writeln!(
                s,
                "{:<16} {:>5}  {:>11} {:>11}  {:>11} {:>11}  {:>11} {:>11}  {:>7} {:>7}  {:>8}",
                if j == 0 { kind.label() } else { "" },
                j + 1,
                e(c.msse[j]),
                or_dash(p.map(|p| p.msse[j]), |x| format!("{x:.3e}")),
                e(c.mse[j]),
                or_dash(p.map(|p| p.mse[j]), |x| format!("{x:.3e}")),
                or_na(c.msat[j], |x| fmt::fixed(x, 1)),
                or_dash(p.map(|p| p.msat[j]), |x| fmt::fixed(x, 1)),
                or_na(c.ts[j], |x| fmt::fixed(x, 3)),
                or_dash(paper_ts, |x| fmt::fixed(x, 2)),
                c.clamped_steps[j],
            );
        }
        match &c.status {
            Outcome::Diverged { t_s, cause } => {
                let _ = writeln!(s, "  {} DIVERGED at t = {t_s:.3} s: {cause}", kind.label());
            }
            Outcome::Overflow { measures } => {
                let _ = writeln!(
                    s,
                    "  {} OVERFLOW: {} not a finite number (the run did not diverge)",
                    kind.label(),
                    measures.join(", ")
                );
            }
            Outcome::Ok => {}
        }
    }
    if let Some(p) = &r.params.paper {
        let _ = writeln!(s, "paper: {}", p.source);
    }
    s
}

fn or_dash(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map(f).unwrap_or_else(|| "-".to_string())
}

/// One of the paper's tables with the paper's and armlab's rows side by side, in the paper's
/// units (msse 1e-4 rad, mse 1e-3 rad², msat N²·m², ts s).
pub fn paper_table(r: &Report) -> String {
    let mut s = String::new();
    let table = r.params.paper.as_ref().and_then(|p| p.table);
    let _ = writeln!(
        s,
        "Table {} — {}",
        table.map(|t| t.to_string()).unwrap_or("-".into()),
        r.params.name
    );
    let _ = writeln!(
        s,
        "{:<24} {:>8} {:>8}  {:>7} {:>7}  {:>9} {:>9}  {:>5}",
        "", "msse j1", "msse j2", "mse j1", "mse j2", "msat j1", "msat j2", "ts"
    );
    let _ = writeln!(
        s,
        "{:<24} {:>17}  {:>15}  {:>19}  {:>5}",
        "", "(1e-4 rad)", "(1e-3 rad²)", "(N²m²)", "(s)"
    );
    for (kind, c) in r.controllers.iter() {
        if let Some(p) = c.paper {
            let _ = writeln!(
                s,
                "{:<24} {:>8} {:>8}  {:>7} {:>7}  {:>9} {:>9}  {:>5}",
                format!("paper   {}", kind.label()),
                fmt_sig(p.msse[0] * 1e4),
                fmt_sig(p.msse[1] * 1e4),
                fmt_sig(p.mse[0] * 1e3),
                fmt_sig(p.mse[1] * 1e3),
                fmt_sig(p.msat[0]),
                fmt_sig(p.msat[1]),
                fmt_sig(p.ts),
            );
        }
        let na = |v: Option<f64>, k: f64| or_na(v, |x| fmt_sig(x * k));
        let _ = writeln!(
            s,
            "{:<24} {:>8} {:>8}  {:>7} {:>7}  {:>9} {:>9}  {:>5}{}",
            format!("armlab  {}", kind.label()),
            na(c.msse[0], 1e4),
            na(c.msse[1], 1e4),
            na(c.mse[0], 1e3),
            na(c.mse[1], 1e3),
            na(c.msat[0], 1.0),
            na(c.msat[1], 1.0),
            na(c.ts_max, 1.0),
            if c.paper.is_none() {
                "  (not in the paper)"
            } else {
                ""
            },
        );
        if let Some(v) = &c.verdicts {
            s.push_str(&crate::verdict::verdict_row(v));
        }
    }
    s
}

/// Three significant figures, without exponent for the magnitudes the tables hold and with one
/// from 1e6 on ([`crate::fmt::sig3`]).
pub fn fmt_sig(x: f64) -> String {
    crate::fmt::sig3(x)
}

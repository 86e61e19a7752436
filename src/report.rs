//! What a finished (or paused) run amounts to: the measures of both controllers beside the
//! paper's, as a serialisable value (for `--json`) and as text tables.

use std::fmt::Write as _;

use serde::Serialize;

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
    /// Ok, or diverged with time and cause.
    pub status: RunStatus,
    /// The paper's row for this controller, where the preset has it.
    pub paper: Option<PaperRow>,
    /// armlab's values against the paper's row, cell by cell (set by [`crate::verdict::attach`]
    /// for `armlab paper`; absent elsewhere).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub verdicts: Option<crate::verdict::Verdicts>,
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

    /// True when any controller diverged.
    pub fn any_diverged(&self) -> bool {
        self.controllers
            .values()
            .any(|c| matches!(c.status, RunStatus::Diverged { .. }))
    }
}

fn controller_report(lab: &Lab, kind: ControllerKind) -> ControllerReport {
    let m: [JointMeasures; 2] = lab.measures(kind);
    let ts = [m[0].ts, m[1].ts];
    let ts_max = match ts {
        [Some(a), Some(b)] => Some(a.max(b)),
        _ => None,
    };
    ControllerReport {
        msse: [m[0].msse, m[1].msse],
        mse: [m[0].mse, m[1].mse],
        msat: [m[0].msat, m[1].msat],
        ts,
        ts_max,
        clamped_steps: lab.clamped_steps(kind),
        steps: lab.run(kind).map_or(0, |r| r.samples()),
        status: lab.status(kind),
        paper: paper_row(lab.scenario(), kind),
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
        r.params.sim.duration_s, r.params.sim.dt_s, r.params.plant.m2, r.params.disturbance.b
    );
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
                or_na(c.msat[j], |x| format!("{x:.1}")),
                or_dash(p.map(|p| p.msat[j]), |x| format!("{x:.1}")),
                or_na(c.ts[j], |x| format!("{x:.3}")),
                or_dash(paper_ts, |x| format!("{x:.2}")),
                c.clamped_steps[j],
            );
        }
        if let RunStatus::Diverged { t_s, cause } = c.status {
            let _ = writeln!(s, "  {} DIVERGED at t = {t_s:.3} s: {cause}", kind.label());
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

/// Three significant figures without exponent for the magnitudes the tables hold.
pub fn fmt_sig(x: f64) -> String {
    let a = x.abs();
    if a >= 1000.0 {
        format!("{x:.0}")
    } else if a >= 100.0 {
        format!("{x:.1}")
    } else if a >= 10.0 {
        format!("{x:.2}")
    } else if a >= 0.01 || a == 0.0 {
        format!("{x:.3}")
    } else {
        format!("{x:.2e}")
    }
}

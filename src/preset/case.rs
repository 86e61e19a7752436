//! Which case a resolved scenario is: the keys that differ from the preset it came from, and
//! the paper's numbers that belong to it, if any. The one home of that question; `run`,
//! `frame`, `figures`, the workbench (its header, its measures, `w`'s preset) and replays all
//! ask here.
//!
//! **What makes the paper's case.** The paper's numbers hold for the paper's controller on the
//! paper's run, so a controller's paper row holds only when every key that shapes its result
//! is the case's:
//!
//! - the run: `sim.*` (sample time and length), `plant.*`, `initial.*`, `trajectory.*`,
//!   `disturbance.*` and `measures.*` (how msse, mse and ts are taken);
//! - the controller's own keys: every key whose registry row names it ([`Param::controllers`]:
//!   its table and the tables it reads, `[fuzzy]` and `[fnn]` for fuzzy + FNN, an imported
//!   `fuzzy.file` included, the FNN switch too).
//!
//! Not counted: `name`, `description`, `lab.controllers` (each controller runs on its own
//! identical plant, so which others run beside it changes nothing of its run), `limits.*` (they
//! only stop a run that diverges, which is reported as such) and `[paper]` itself. Changing
//! fuzzy + FNN's gains thus hides its paper row and keeps computed torque's, which is still
//! the paper's case.
//!
//! **Which paper case.** The preset's own `[paper]` when the run's keys are the preset's, else
//! the built-in preset whose run keys equal the scenario's (`case1-m2-3` with
//! `--set plant.m2=7` is `case1-m2-7`'s case: Table 3), each controller's row kept only when
//! its own keys match too.

use std::fmt;
use std::sync::OnceLock;

use serde::{Deserialize, Serialize};

use crate::schema::{Param, Value};
use crate::sim::scenario::PaperRef;
use crate::sim::{ControllerKind, Scenario};

/// The top-level tables whose keys make the run's case.
const RUN_TABLES: [&str; 8] = [
    "sim",
    "plant",
    "initial",
    "trajectory",
    "disturbance",
    "sensor",
    "actuator",
    "measures",
];

/// One key whose value differs from the preset's: `plant.m2 6 (preset 3)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Change {
    /// The key's path (`plant.m2`).
    pub key: String,
    /// Its value now, as typed values print (`6`, `[2, 1]`, `1e150`).
    pub value: String,
    /// Its value in the preset.
    pub preset: String,
}

impl fmt::Display for Change {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {} (preset {})", self.key, self.value, self.preset)
    }
}

/// What a resolved scenario is against its preset ([`Case::of`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Case {
    /// The keys that count for the case ([module docs](self)) whose values differ from the
    /// preset's, in registry order.
    pub changes: Vec<Change>,
    /// The paper's numbers for this case: only the rows of the controllers whose run is the
    /// paper's; `None` when no row holds.
    pub paper: Option<PaperRef>,
    /// The built-in preset whose case this is (every run key and both paper controllers'
    /// keys equal), if any, whatever the run's length: the paper's figures of a case show its
    /// traces, and a shorter run is their beginning (its numbers, which depend on the length,
    /// are [`Case::paper`]'s question).
    pub builtin: Option<&'static str>,
}

impl Case {
    /// The case of `now`, resolved from `preset` (the preset as read, before `--set`, tuning,
    /// a sweep cell's values or a replay's changes).
    pub fn of(now: &Scenario, preset: &Scenario) -> Case {
        let builtins = builtins();
        let builtin = builtins
            .iter()
            .find(|(_, b)| {
                let mut any_length = now.clone();
                any_length.sim.duration_s = b.sim.duration_s;
                same_run(&any_length, b)
                    && ControllerKind::PAPER.iter().all(|&k| same_for(now, b, k))
            })
            .map(|(stem, _)| *stem);
        let candidates = std::iter::once(preset).chain(builtins.iter().map(|(_, b)| b));
        let paper = candidates
            .filter(|c| c.paper.is_some())
            .find(|c| same_run(now, c))
            .and_then(|c| paper_of(now, c));
        Case {
            changes: changes(now, preset),
            paper,
            builtin,
        }
    }

    /// True when the scenario is the preset's case.
    pub fn unchanged(&self) -> bool {
        self.changes.is_empty()
    }

    /// The changes as the header and the run table list them:
    /// `plant.m2 6 (preset 3), disturbance.b 150 (preset 0)`.
    pub fn summary(&self) -> String {
        let parts: Vec<String> = self.changes.iter().map(Change::to_string).collect();
        parts.join(", ")
    }

    /// The paper's table number of this case, if it has one.
    pub fn table(&self) -> Option<u32> {
        self.paper.as_ref().and_then(|p| p.table)
    }
}

/// Sets `scn.paper` to the paper's numbers of its own case, resolved from `preset`
/// ([`Case::of`]): what every reader of a scenario's `[paper]` then shows.
pub fn settle(scn: &mut Scenario, preset: &Scenario) {
    let paper = Case::of(scn, preset).paper;
    scn.paper = paper;
}

/// The built-in preset a source label names (`case1-m2-3 (built-in)`, or the bare stem), read:
/// the preset a recorded session's changes are taken against when the recording does not carry
/// its own.
pub fn builtin_named(source: &str) -> Option<&'static Scenario> {
    let stem = source.strip_suffix(" (built-in)").unwrap_or(source);
    builtins().iter().find(|(s, _)| *s == stem).map(|(_, b)| b)
}

/// The built-in presets, parsed once.
fn builtins() -> &'static [(&'static str, Scenario)] {
    static CELL: OnceLock<Vec<(&'static str, Scenario)>> = OnceLock::new();
    CELL.get_or_init(|| {
        super::BUILTIN
            .iter()
            .filter_map(|(stem, text)| Some((*stem, super::text::parse(text).ok()?)))
            .collect()
    })
}

/// True when `p` counts for the case ([module docs](self)).
fn counts(p: &Param) -> bool {
    !p.controllers.is_empty() || RUN_TABLES.contains(&p.top())
}

/// True when every run key of `a` and `b` is equal.
fn same_run(a: &Scenario, b: &Scenario) -> bool {
    let whole = a.sim == b.sim
        && a.plant == b.plant
        && a.initial == b.initial
        && a.trajectory == b.trajectory
        && a.disturbance == b.disturbance
        && a.sensor == b.sensor
        && a.actuator == b.actuator
        && a.measures == b.measures;
    whole
        || crate::schema::all()
            .iter()
            .filter(|p| p.controllers.is_empty() && counts(p))
            .all(|p| same_value(&p.get(a), &p.get(b)))
}

/// True when every key of `kind`'s (its table and the tables it reads) is equal in `a` and `b`.
fn same_for(a: &Scenario, b: &Scenario, kind: ControllerKind) -> bool {
    a.ctl == b.ctl
        || crate::schema::all()
            .iter()
            .filter(|p| p.controllers.contains(&kind))
            .all(|p| same_value(&p.get(a), &p.get(b)))
}

/// `c`'s paper numbers as far as they hold for `now` (whose run keys are `c`'s): the rows of
/// the controllers whose own keys are `c`'s too.
fn paper_of(now: &Scenario, c: &Scenario) -> Option<PaperRef> {
    let mut p = c.paper.clone()?;
    if p.rows.is_empty() {
        // No numbers, only the source (a case the paper shows as figures).
        return Some(p);
    }
    let kinds: Vec<ControllerKind> = p.rows.iter().map(|(k, _)| k).collect();
    for k in kinds {
        if !same_for(now, c, k) {
            p.rows.remove(k);
        }
    }
    (!p.rows.is_empty()).then_some(p)
}

/// The keys that count whose values differ between `now` and `preset`, in registry order
/// (`fuzzy.file_digest` goes with `fuzzy.file`, not on its own).
fn changes(now: &Scenario, preset: &Scenario) -> Vec<Change> {
    if same_run(now, preset) && now.ctl == preset.ctl {
        return Vec::new();
    }
    crate::schema::all()
        .iter()
        .filter(|p| counts(p) && p.path != "fuzzy.file_digest")
        .filter_map(|p| {
            let (v, was) = (p.get(now), p.get(preset));
            (!same_value(&v, &was)).then(|| Change {
                key: p.path.clone(),
                value: short(&v),
                preset: short(&was),
            })
        })
        .collect()
}

/// Equal values, a NaN equal to a NaN (a preset may hold one: the run it gives is the same).
fn same_value(a: &Value, b: &Value) -> bool {
    a == b || a.to_string() == b.to_string()
}

/// A value as a change names it: numbers in their short form (`1e150`, not 151 digits).
fn short(v: &Value) -> String {
    match v {
        Value::Number(x) => crate::fmt::num(*x),
        Value::Pair([a, b]) => format!("[{}, {}]", crate::fmt::num(*a), crate::fmt::num(*b)),
        v => v.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn builtin(stem: &str) -> Scenario {
        super::super::text::parse(super::super::builtin(stem).unwrap()).unwrap()
    }

    #[test]
    fn the_preset_itself_keeps_its_paper_and_has_no_changes() {
        let p = builtin("case1-m2-3");
        let c = Case::of(&p, &p);
        assert!(c.unchanged());
        assert_eq!(c.paper, p.paper);
        assert_eq!(c.builtin, Some("case1-m2-3"));
    }

    #[test]
    fn another_payload_has_no_paper_and_names_the_key() {
        let p = builtin("case1-m2-3");
        let mut now = p.clone();
        now.plant.m2 = 6.0;
        let c = Case::of(&now, &p);
        assert_eq!(c.summary(), "plant.m2 6 (preset 3)");
        assert_eq!(c.paper, None);
        assert_eq!(c.builtin, None);
    }

    #[test]
    fn a_payload_the_paper_tables_is_that_tables_case() {
        let p = builtin("case1-m2-3");
        let mut now = p.clone();
        now.plant.m2 = 7.0;
        let c = Case::of(&now, &p);
        assert_eq!(c.table(), Some(3));
        assert_eq!(c.paper, builtin("case1-m2-7").paper);
        assert_eq!(c.builtin, Some("case1-m2-7"));
    }

    #[test]
    fn a_tuned_gain_hides_only_its_controllers_row() {
        let p = builtin("case1-m2-3");
        let mut now = p.clone();
        now.ctl.fuzzy.ge = 50.0;
        let c = Case::of(&now, &p);
        assert_eq!(c.summary(), "fuzzy.ge 50 (preset 45)");
        let rows = &c.paper.as_ref().unwrap().rows;
        assert!(rows.get(ControllerKind::FuzzyFnn).is_none());
        assert!(rows.get(ControllerKind::ComputedTorque).is_some());
        assert_eq!(c.builtin, None);
    }

    #[test]
    fn the_controller_set_and_the_limits_do_not_count() {
        let p = builtin("case2-b100");
        let mut now = p.clone();
        now.lab.controllers = ControllerKind::ALL.to_vec();
        now.limits.max_q_rad = 5.0;
        let c = Case::of(&now, &p);
        assert!(c.unchanged());
        assert_eq!(c.paper, p.paper);
    }

    #[test]
    fn built_in_names_are_read_from_source_labels() {
        assert!(builtin_named("case1-m2-7 (built-in)").is_some());
        assert!(builtin_named("case1-m2-7").is_some());
        assert!(builtin_named("presets/mine.toml").is_none());
    }
}

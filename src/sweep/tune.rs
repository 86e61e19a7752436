//! `armlab tune`'s core, pure like the sweep's: what a tune is ([`TuneSpec`], checked into a
//! [`Tune`]), how one candidate is evaluated (every scenario of `--over` through the sweep's
//! one evaluation, [`crate::sweep::engine::run_scenario`]), the search ([`search`]: argmin's
//! Nelder-Mead and particle swarm, the cmaes crate's CMA-ES) and the history's rows
//! ([`history`]). The command around it (files, signals, progress) is `crate::cli::tune`.

pub mod history;
pub mod objective;
pub mod search;
pub mod space;

use std::sync::atomic::AtomicBool;

use serde::{Deserialize, Serialize};

use super::engine::run_scenario;
use super::spec::{Point, parse_vary, run_seed};
use crate::preset::{self, LoadError};
use crate::schema::Override;
use crate::sim::{ControllerKind, Scenario};
pub use objective::{Objective, Reduce};
pub use search::Method;
pub use space::Dim;

/// What a tune is: everything that decides its evaluations (not `--jobs`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuneSpec {
    /// The preset as given.
    pub preset: String,
    /// `--set` overrides, in order.
    pub set: Vec<String>,
    /// `--controller`, as given (`None`: the one the keys belong to).
    pub controller: Option<String>,
    /// `--alone`: only that controller runs in the evaluations.
    pub alone: bool,
    /// `--vary KEY=LO:HI`, in order.
    pub vary: Vec<String>,
    /// `--over KEY=v1,v2,…`, in order (the scenarios are their product).
    pub over: Vec<String>,
    /// `--objective`.
    pub objective: String,
    /// `--reduce`: worst or mean.
    pub reduce: String,
    /// `--method`.
    pub method: String,
    /// `--budget`: evaluations at most.
    pub budget: u64,
    /// `--seed`.
    pub seed: u64,
    /// `--no-clamp`: a clamped step makes a candidate infeasible.
    pub no_clamp: bool,
}

/// Why a tune cannot start: a flag (named, with its value) or the preset.
#[derive(Debug, thiserror::Error)]
pub enum TuneError {
    /// The preset or a `--set`.
    #[error(transparent)]
    Load(#[from] LoadError),
    /// A flag's value.
    #[error("{flag}: {problem}")]
    Flag {
        /// The flag with its value as given.
        flag: String,
        /// What is wrong with it.
        problem: String,
    },
}

fn flag(flag: impl Into<String>, problem: impl Into<String>) -> TuneError {
    TuneError::Flag {
        flag: flag.into(),
        problem: problem.into(),
    }
}

/// One scenario of `--over`: its scenario and its keys' values, `key = value`.
#[derive(Clone, Debug)]
pub struct TuneCase {
    /// The scenario (the preset, `--set`, `--alone` and these values).
    pub scenario: Scenario,
    /// `key=value` of each `--over` key (empty without `--over`).
    pub set: Vec<String>,
}

/// A checked tune.
#[derive(Clone, Debug)]
pub struct Tune {
    /// The spec.
    pub spec: TuneSpec,
    /// The controller whose keys vary and whose measures are minimised.
    pub kind: ControllerKind,
    /// The varied keys.
    pub dims: Vec<Dim>,
    /// The objective.
    pub objective: Objective,
    /// How the scenarios are reduced.
    pub reduce: Reduce,
    /// The search method.
    pub method: Method,
    /// The preset with `--set` applied: what the tuned preset is written from.
    pub base: Scenario,
    /// The scenarios each candidate runs, in `--over` order (the last flag fastest).
    pub cases: Vec<TuneCase>,
}

/// What one candidate's run of one scenario gave: the controller's measures.
#[derive(Clone, Debug, PartialEq)]
pub struct Measures {
    /// msse per joint (rad).
    pub msse: [Option<f64>; 2],
    /// mse per joint (rad²).
    pub mse: [Option<f64>; 2],
    /// msat per joint (N²·m²).
    pub msat: [Option<f64>; 2],
    /// Clamped steps per joint.
    pub clamped: [u64; 2],
    /// tv per joint (N·m).
    pub tv: [Option<f64>; 2],
}

/// One candidate's evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct Eval {
    /// The objective, `None` when infeasible.
    pub objective: Option<f64>,
    /// What the search ranks: the objective, or for an infeasible candidate
    /// [`INFEASIBLE`] × (1 + how bad).
    pub search: f64,
    /// Why it is infeasible (empty when feasible).
    pub reason: String,
    /// Per scenario.
    pub measures: Vec<Measures>,
}

/// The search value of an infeasible candidate is this times 1 … 2: above any objective a
/// feasible candidate has.
pub const INFEASIBLE: f64 = 1e30;

impl Tune {
    /// Checks `spec`: every error names its flag.
    pub fn compile(spec: TuneSpec) -> Result<Tune, TuneError> {
        let overrides = preset::parse_overrides(&spec.set)?;
        let base = preset::load_with(&spec.preset, &overrides)?.scenario;
        let objective = Objective::parse(&spec.objective)
            .map_err(|e| flag(format!("--objective {}", spec.objective), e))?;
        let reduce = Reduce::parse(&spec.reduce).ok_or_else(|| {
            flag(
                format!("--reduce {}", spec.reduce),
                "expected worst or mean",
            )
        })?;
        let method = Method::parse(&spec.method).ok_or_else(|| {
            flag(
                format!("--method {}", spec.method),
                "expected nelder-mead, cmaes or pso",
            )
        })?;
        if spec.budget == 0 {
            return Err(flag("--budget 0", "expected at least 1 evaluation"));
        }
        if spec.vary.is_empty() {
            return Err(flag("--vary", "give at least one --vary KEY=LO:HI to tune"));
        }
        let dims = dims_of(&spec, &overrides)?;
        let kind = controller_of(&spec, &dims, &base)?;
        let cases = cases_of(&spec, &base, kind, &dims)?;
        Ok(Tune {
            spec,
            kind,
            dims,
            objective,
            reduce,
            method,
            base,
            cases,
        })
    }

    /// The candidate at unit coordinates `u`: each key's value.
    pub fn values(&self, u: &[f64]) -> Vec<f64> {
        self.dims.iter().zip(u).map(|(d, &u)| d.value(u)).collect()
    }

    /// The base preset's values of the keys, in unit coordinates (clamped into their ranges):
    /// where the searches start.
    pub fn start(&self) -> Vec<f64> {
        self.dims
            .iter()
            .map(|d| d.unit(d.key.number(&self.base).unwrap_or(d.lo)))
            .collect()
    }

    /// `scenario` with the candidate's `values` set.
    pub fn with_values(&self, mut scenario: Scenario, values: &[f64]) -> Scenario {
        for (d, &v) in self.dims.iter().zip(values) {
            // A numeric key of an existing scenario: setting cannot fail.
            let _ = d.key.set_number(&mut scenario, v);
        }
        scenario
    }

    /// Evaluates the candidate `values` on every scenario, one after the other on this thread;
    /// `None` when `stop` was set meanwhile.
    pub fn evaluate(&self, values: &[f64], stop: &AtomicBool) -> Option<Eval> {
        let mut objectives = Vec::with_capacity(self.cases.len());
        let mut measures = Vec::with_capacity(self.cases.len());
        let mut worst: Option<(String, f64)> = None;
        for (i, case) in self.cases.iter().enumerate() {
            let scenario = self.with_values(case.scenario.clone(), values);
            let (steps, duration) = (scenario.sim.steps(), scenario.sim.duration_s);
            if let Some(invalid) = preset::validate(&scenario).into_iter().next() {
                worst = worst.or(Some((format!("invalid: {invalid}"), 1.0)));
                measures.push(Measures::none());
                continue;
            }
            let point = Point {
                index: i as u64,
                seed: run_seed(self.spec.seed, i as u64),
                values: values.to_vec(),
            };
            let row = run_scenario(scenario, point, stop)?;
            let Some(o) = row.results.get(self.kind) else {
                worst = worst.or(Some(("the controller did not run".into(), 1.0)));
                measures.push(Measures::none());
                continue;
            };
            measures.push(Measures::of(o));
            let bad = objective::infeasible(o, self.spec.no_clamp, steps, duration)
                .map(Err)
                .unwrap_or_else(|| self.objective.value(o).map_err(|e| (e, 1.0)));
            match bad {
                Ok(v) => objectives.push(v),
                Err((why, how)) => {
                    let why = self.in_case(i, &why);
                    if worst.as_ref().is_none_or(|(_, h)| how > *h) {
                        worst = Some((why, how));
                    }
                }
            }
        }
        Some(match worst {
            Some((reason, how)) => Eval {
                objective: None,
                search: INFEASIBLE * (1.0 + how),
                reason,
                measures,
            },
            None => {
                let v = self.reduce.of(&objectives);
                Eval {
                    objective: Some(v),
                    search: v,
                    reason: String::new(),
                    measures,
                }
            }
        })
    }

    /// `why`, naming scenario `i` when there are several.
    fn in_case(&self, i: usize, why: &str) -> String {
        if self.cases.len() > 1 {
            format!("{} ({why})", self.cases[i].set.join(", "))
        } else {
            why.to_string()
        }
    }

    /// The tuned preset's scenario: the preset with `--set`, and `values`.
    pub fn tuned(&self, values: &[f64]) -> Scenario {
        let mut s = self.with_values(self.base.clone(), values);
        // The tuned controller runs in the tuned preset, whatever the preset ran.
        let runs = &mut s.lab.controllers;
        if !runs.is_empty() && !runs.contains(&self.kind) {
            runs.push(self.kind);
        }
        s.name = format!("{} (tuned)", s.name.trim_end_matches(" (tuned)"));
        s
    }
}

impl Measures {
    fn none() -> Measures {
        Measures {
            msse: [None; 2],
            mse: [None; 2],
            msat: [None; 2],
            clamped: [0; 2],
            tv: [None; 2],
        }
    }

    fn of(o: &super::rows::RowOutcome) -> Measures {
        Measures {
            msse: o.msse,
            mse: o.mse,
            msat: o.msat,
            clamped: o.clamped,
            tv: o.tv,
        }
    }
}

/// The `--vary` flags as dimensions: each key once, none also set by `--set`.
fn dims_of(spec: &TuneSpec, overrides: &[Override]) -> Result<Vec<Dim>, TuneError> {
    let mut dims: Vec<Dim> = Vec::new();
    for a in &spec.vary {
        let f = || format!("--vary {a}");
        let d = Dim::parse(a).map_err(|e| flag(f(), e))?;
        if dims.iter().any(|o| o.key.path() == d.key.path()) {
            return Err(flag(f(), format!("{} is varied twice", d.key.path())));
        }
        if let Some(o) = overrides
            .iter()
            .find(|o| o.key.param.path == d.key.param.path)
        {
            return Err(flag(
                f(),
                format!("{} is also set by --set {}; give one", d.key.path(), o.text),
            ));
        }
        dims.push(d);
    }
    Ok(dims)
}

/// The controller of `--controller`, or the one whose table the first key is in; every key
/// must concern it.
fn controller_of(
    spec: &TuneSpec,
    dims: &[Dim],
    base: &Scenario,
) -> Result<ControllerKind, TuneError> {
    let kind = match &spec.controller {
        Some(c) => ControllerKind::from_key(c).ok_or_else(|| {
            flag(
                format!("--controller {c}"),
                format!("no such controller; one of {}", ControllerKind::keys()),
            )
        })?,
        None => {
            let p = dims[0].key.param;
            let own = p.controllers.iter().copied().find(|k| k.table() == p.top());
            own.or(p.controllers.first().copied()).ok_or_else(|| {
                flag(
                    format!("--vary {}", dims[0].arg),
                    format!(
                        "{} is no controller's key (a tune varies a controller's gains)",
                        dims[0].key.path()
                    ),
                )
            })?
        }
    };
    for d in dims {
        let p = d.key.param;
        if !p.controllers.contains(&kind) {
            let whose: Vec<&str> = p.controllers.iter().map(|k| k.key()).collect();
            let problem = if whose.is_empty() {
                format!(
                    "{} is no controller's key (a tune varies a controller's gains)",
                    d.key.path()
                )
            } else {
                format!(
                    "{} is a key of {}, not of {} (--controller)",
                    d.key.path(),
                    whose.join(", "),
                    kind.key()
                )
            };
            return Err(flag(format!("--vary {}", d.arg), problem));
        }
    }
    let runs = &base.lab.controllers;
    if !spec.alone && !runs.is_empty() && !runs.contains(&kind) {
        return Err(flag(
            format!("--controller {}", kind.key()),
            format!(
                "the preset does not run {0}; add it (--set lab.controllers=…,{0}) or run it \
                 --alone",
                kind.key()
            ),
        ));
    }
    Ok(kind)
}

/// The scenarios: the product of the `--over` lists (the last fastest), each validated.
fn cases_of(
    spec: &TuneSpec,
    base: &Scenario,
    kind: ControllerKind,
    dims: &[Dim],
) -> Result<Vec<TuneCase>, TuneError> {
    let mut first = base.clone();
    if spec.alone {
        let o = Override::parse(&format!("lab.controllers={}", kind.key()))
            .map_err(|e| flag("--alone", e.to_string()))?;
        preset::apply_override(&mut first, &o).map_err(|e| flag("--alone", e.to_string()))?;
    }
    let mut cases = vec![TuneCase {
        scenario: first,
        set: Vec::new(),
    }];
    for a in &spec.over {
        let f = || format!("--over {a}");
        let (key, vary) = parse_vary(a).map_err(|e| flag(f(), e.to_string()))?;
        if dims.iter().any(|d| d.key.param.path == key.param.path) {
            return Err(flag(f(), format!("{} is also tuned by --vary", key.path())));
        }
        let mut next = Vec::with_capacity(cases.len() * vary.values.len());
        for c in &cases {
            for &v in &vary.values {
                let mut s = c.scenario.clone();
                let _ = key.set_number(&mut s, v);
                if let Some(invalid) = preset::validate(&s).into_iter().next() {
                    return Err(flag(f(), format!("invalid: {invalid}")));
                }
                let mut set = c.set.clone();
                set.push(format!(
                    "{}={}",
                    key.path(),
                    super::spec::format_value(&key, v)
                ));
                next.push(TuneCase { scenario: s, set });
            }
        }
        if next.len() > 10_000 {
            return Err(flag(f(), "more than 10000 scenarios"));
        }
        cases = next;
    }
    Ok(cases)
}

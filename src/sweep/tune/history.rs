//! A tune's history: one CSV row per evaluation (index, generation, every varied key, the
//! objective, feasibility, the value the search ranked, why a candidate is infeasible, and per
//! scenario the controller's measures), and its sidecar ([`TuneMeta`]): what made it, how far it
//! got, its best row. Numbers are written as the shortest text that reads back to the same
//! f64, so a resumed history takes its rows back bit for bit.

use serde::{Deserialize, Serialize};

use super::search::Record;
use super::{Eval, Measures, Tune, TuneSpec};

/// The measure columns of one scenario, after its prefix.
const MEASURES: [&str; 10] = [
    "msse1_rad",
    "msse2_rad",
    "mse1_rad2",
    "mse2_rad2",
    "msat1_n2m2",
    "msat2_n2m2",
    "clamped1",
    "clamped2",
    "tv1_nm",
    "tv2_nm",
];

/// The columns before the varied keys.
const LEAD: [&str; 2] = ["index", "generation"];

/// The columns between the keys and the measures.
const MIDDLE: [&str; 4] = ["objective", "feasible", "search", "reason"];

/// The header of `tune`'s history.
pub fn header(tune: &Tune) -> Vec<String> {
    let mut h: Vec<String> = LEAD.iter().map(|s| s.to_string()).collect();
    h.extend(tune.dims.iter().map(|d| d.key.path()));
    h.extend(MIDDLE.iter().map(|s| s.to_string()));
    let n = tune.cases.len();
    for s in 1..=n {
        for m in MEASURES {
            h.push(if n > 1 {
                format!("s{s}_{m}")
            } else {
                m.to_string()
            });
        }
    }
    h
}

fn num(v: f64) -> String {
    ryu::Buffer::new().format(v).to_string()
}

fn opt(v: Option<f64>) -> String {
    v.map(num).unwrap_or_default()
}

/// The fields of `r`.
pub fn fields(r: &Record) -> Vec<String> {
    let mut f = vec![r.index.to_string(), r.generation.to_string()];
    f.extend(r.values.iter().map(|&v| num(v)));
    f.push(opt(r.eval.objective));
    f.push(r.eval.objective.is_some().to_string());
    f.push(num(r.eval.search));
    f.push(r.eval.reason.clone());
    for m in &r.eval.measures {
        for j in 0..2 {
            f.push(opt(m.msse[j]));
        }
        for j in 0..2 {
            f.push(opt(m.mse[j]));
        }
        for j in 0..2 {
            f.push(opt(m.msat[j]));
        }
        f.extend(m.clamped.iter().map(u64::to_string));
        for j in 0..2 {
            f.push(opt(m.tv[j]));
        }
    }
    f
}

fn parse_num(field: &str, what: &str) -> Result<f64, String> {
    field
        .parse::<f64>()
        .map_err(|_| format!("{what}: `{field}` is not a number"))
}

fn parse_opt(field: &str, what: &str) -> Result<Option<f64>, String> {
    if field.is_empty() {
        Ok(None)
    } else {
        parse_num(field, what).map(Some)
    }
}

/// Reads one row of a history with `keys` varied keys and `cases` scenarios; the error names
/// the field.
pub fn parse(rec: &csv::StringRecord, keys: usize, cases: usize) -> Result<Record, String> {
    let want = LEAD.len() + keys + MIDDLE.len() + cases * MEASURES.len();
    if rec.len() != want {
        return Err(format!("{} fields, expected {want}", rec.len()));
    }
    let f: Vec<&str> = rec.iter().collect();
    let whole = |i: usize, what: &str| {
        f[i].parse::<u64>()
            .map_err(|_| format!("{what}: `{}` is not a whole number", f[i]))
    };
    let values = (0..keys)
        .map(|k| parse_num(f[2 + k], "a key's value"))
        .collect::<Result<Vec<_>, _>>()?;
    let m = 2 + keys;
    let objective = parse_opt(f[m], "objective")?;
    if (f[m + 1] == "true") != objective.is_some() {
        return Err("feasible: does not match the objective".into());
    }
    let mut measures = Vec::with_capacity(cases);
    for s in 0..cases {
        let b = m + MIDDLE.len() + s * MEASURES.len();
        let o = |i: usize| parse_opt(f[b + i], MEASURES[i]);
        measures.push(Measures {
            msse: [o(0)?, o(1)?],
            mse: [o(2)?, o(3)?],
            msat: [o(4)?, o(5)?],
            clamped: [whole(b + 6, "clamped1")?, whole(b + 7, "clamped2")?],
            tv: [o(8)?, o(9)?],
        });
    }
    Ok(Record {
        index: whole(0, "index")?,
        generation: whole(1, "generation")?,
        values,
        eval: Eval {
            objective,
            search: parse_num(f[m + 2], "search")?,
            reason: f[m + 3].to_string(),
            measures,
        },
    })
}

/// The best row, as the sidecar names it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BestMeta {
    /// Its evaluation index.
    pub index: u64,
    /// Its objective.
    pub objective: f64,
    /// Its values, in key order.
    pub values: Vec<f64>,
}

/// The sidecar of a tune's history.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuneMeta {
    /// armlab's version.
    pub armlab_version: String,
    /// The tune.
    pub spec: TuneSpec,
    /// The controller tuned.
    pub controller: String,
    /// The varied keys, in column order, and whether each is searched on a log scale.
    pub keys: Vec<String>,
    /// Per key: a log scale.
    pub log: Vec<bool>,
    /// Per key: its range.
    pub ranges: Vec<[f64; 2]>,
    /// The scenarios (`key=value` of each `--over` key; one empty list without `--over`).
    pub scenarios: Vec<Vec<String>>,
    /// The CSV's header.
    pub columns: Vec<String>,
    /// The preset with `--set` applied, as JSON.
    pub base: serde_json::Value,
    /// When the tune started (UTC, RFC 3339).
    pub started: String,
    /// When it last stopped (UTC, RFC 3339); null while it runs.
    pub finished: Option<String>,
    /// Rows in the CSV.
    pub rows: u64,
    /// How it ended: budget, converged, interrupted, or the failure; null while it runs.
    pub ended: Option<String>,
    /// The best feasible row so far.
    pub best: Option<BestMeta>,
    /// The process writing the history while the tune runs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pid: Option<u32>,
}

impl TuneMeta {
    /// A sidecar for `tune`, started `started`, with no rows yet.
    pub fn new(tune: &Tune, started: String) -> TuneMeta {
        TuneMeta {
            armlab_version: env!("CARGO_PKG_VERSION").to_string(),
            spec: tune.spec.clone(),
            controller: tune.kind.key().to_string(),
            keys: tune.dims.iter().map(|d| d.key.path()).collect(),
            log: tune.dims.iter().map(|d| d.log).collect(),
            ranges: tune.dims.iter().map(|d| [d.lo, d.hi]).collect(),
            scenarios: tune.cases.iter().map(|c| c.set.clone()).collect(),
            columns: header(tune),
            base: serde_json::to_value(&tune.base).unwrap_or(serde_json::Value::Null),
            started,
            finished: None,
            rows: 0,
            ended: None,
            best: None,
            pid: None,
        }
    }

    /// The first way `other` (this command line) describes another tune than `self` (the
    /// sidecar), in words; `None` for the same tune.
    pub fn differs(&self, other: &TuneMeta) -> Option<String> {
        let (a, b) = (
            serde_json::to_value(&self.spec).unwrap_or_default(),
            serde_json::to_value(&other.spec).unwrap_or_default(),
        );
        if let Some(d) = crate::sweep::json_diff("", &a, &b) {
            return Some(format!("the flags differ at {d}"));
        }
        if let Some(d) = crate::sweep::json_diff("", &self.base, &other.base) {
            return Some(format!("the base preset differs at {d}"));
        }
        if self.armlab_version != other.armlab_version {
            return Some(format!(
                "armlab version: {} in the sidecar, {} here",
                self.armlab_version, other.armlab_version
            ));
        }
        (self.columns != other.columns).then(|| "the CSV columns differ".to_string())
    }

    /// The sidecar as pretty JSON, newline-terminated.
    pub fn to_json(&self) -> Vec<u8> {
        let mut v = serde_json::to_vec_pretty(self).unwrap_or_default();
        v.push(b'\n');
        v
    }
}

//! The registry itself: every preset key with its path, gathered once from the rows beside the
//! types (`PlantParams::rows()`, each controller kind's `rows()`, …), in schema order — the
//! scenario's own tables, the controller tables in the order files write them, then the
//! measures, limits and paper.

use std::fmt;
use std::sync::LazyLock;

use crate::sim::ControllerKind;
use crate::sim::disturbance::Disturbance;
use crate::sim::kind::ControllerTables;
use crate::sim::metrics::MeasureParams;
use crate::sim::param::{Absent, ParamRow, Range, Shape, TableRows};
use crate::sim::plant::PlantParams;
use crate::sim::realism::{ActuatorParams, SensorParams};
use crate::sim::scenario::{
    DivergenceLimits, InitialState, LabParams, PaperRef, Scenario, SimParams,
};
use crate::sim::trajectory::Trajectory;

/// One preset key: a row at its full path, with the controllers it concerns.
#[derive(Clone)]
pub struct Param {
    /// Key path: `plant.m2`, `computed_torque.kp`, `computed_torque.model.m1`.
    pub path: String,
    /// Value shape.
    pub shape: Shape,
    /// Unit (empty for none).
    pub unit: &'static str,
    /// Allowed values.
    pub range: Range,
    /// What absent means.
    pub absent: Absent,
    /// One line of documentation.
    pub doc: &'static str,
    /// Whether the workbench may change it while a run goes on.
    pub live: bool,
    /// The controllers it concerns: the kind whose table it is in and every kind that reads
    /// that table (empty: the plant, the run, every controller).
    pub controllers: Vec<ControllerKind>,
}

impl fmt::Debug for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Param").field("path", &self.path).finish()
    }
}

impl PartialEq for Param {
    fn eq(&self, other: &Self) -> bool {
        self.path == other.path
    }
}

impl Param {
    /// The last component of the path (`m2`).
    pub fn leaf(&self) -> &str {
        self.path.rsplit('.').next().unwrap_or(&self.path)
    }

    /// The table the key is in (`plant`; empty at the top level).
    pub fn table(&self) -> &str {
        self.path.rsplit_once('.').map_or("", |(t, _)| t)
    }

    /// The top-level table the key is in (`computed_torque` for `computed_torque.model.m1`;
    /// empty at the top level).
    pub fn top(&self) -> &str {
        self.path.split_once('.').map_or("", |(t, _)| t)
    }

    /// The allowed values in words.
    pub fn allowed(&self) -> String {
        describe(self.range, self.leaf())
    }
}

/// The allowed values of `range` in words, with `leaf` as the variable (`0 < dt_s <= 0.01`).
pub fn describe(range: Range, leaf: &str) -> String {
    match range {
        Range::Any => "any finite number".into(),
        Range::Positive => "> 0".into(),
        Range::NonNegative => ">= 0".into(),
        Range::UpTo(max) => format!("0 < {leaf} <= {}", crate::fmt::num(max)),
        Range::Between(lo, hi) => format!(
            "{} <= {leaf} <= {}",
            crate::fmt::num(lo),
            crate::fmt::num(hi)
        ),
        Range::Whole(lo, hi) => format!("{lo} <= {leaf} <= {hi}"),
        Range::Odd(lo, hi) => format!("odd, {lo} <= {leaf} <= {hi}"),
        Range::OneOf(words) => words
            .iter()
            .map(|w| format!("`{w}`"))
            .collect::<Vec<_>>()
            .join(" "),
        Range::None => String::new(),
    }
}

/// One table of the schema: its path, its rows, whether a preset may leave it out, and the
/// controller kind that owns it.
struct Table {
    path: &'static str,
    rows: TableRows,
    optional: bool,
    owner: Option<ControllerKind>,
}

impl Table {
    fn own(path: &'static str, rows: Vec<ParamRow>, optional: bool) -> Table {
        Table {
            path,
            rows: rows.into(),
            optional,
            owner: None,
        }
    }
}

/// Every table in schema order.
fn tables_in_order() -> Vec<Table> {
    let mut out = vec![
        Table::own("", Scenario::rows(), false),
        Table::own("sim", SimParams::rows(), false),
        Table::own("plant", PlantParams::rows(), false),
        Table::own("lab", LabParams::rows(), true),
        Table::own("initial", InitialState::rows(), false),
        Table::own("trajectory", Trajectory::rows(), false),
        Table::own("disturbance", Disturbance::rows(), true),
        Table::own("sensor", SensorParams::rows(), true),
        Table::own("actuator", ActuatorParams::rows(), true),
    ];
    for name in ControllerTables::names() {
        let Some(kind) = ControllerKind::of_table(name) else {
            continue;
        };
        out.push(Table {
            path: name,
            rows: kind.rows(),
            optional: kind.table_optional(),
            owner: Some(kind),
        });
    }
    out.extend([
        Table::own("measures", MeasureParams::rows(), true),
        Table::own("limits", DivergenceLimits::rows(), true),
        Table::own("paper", PaperRef::rows(), true),
    ]);
    out
}

/// The kinds a key of table `table` concerns: its owner, then every kind reading the table.
fn concerned(table: &str, owner: Option<ControllerKind>) -> Vec<ControllerKind> {
    let reads = |k: ControllerKind| {
        k.reads()
            .iter()
            .any(|r| table == *r || table.strip_prefix(r).is_some_and(|t| t.starts_with('.')))
    };
    ControllerKind::ALL
        .iter()
        .copied()
        .filter(|&k| Some(k) == owner || reads(k))
        .collect()
}

/// The registry: every key, and every table path that may be left out.
struct Registry {
    params: Vec<Param>,
    tables: Vec<&'static str>,
    optional: Vec<String>,
}

fn build() -> Registry {
    let mut params = Vec::new();
    let mut optional = Vec::new();
    for t in tables_in_order() {
        if t.optional && !t.path.is_empty() {
            optional.push(t.path.to_string());
        }
        optional.extend(t.rows.optional.iter().map(|n| format!("{}.{n}", t.path)));
        for row in t.rows.rows {
            let path = if t.path.is_empty() {
                row.key
            } else {
                format!("{}.{}", t.path, row.key)
            };
            let table = path.rsplit_once('.').map_or("", |(a, _)| a).to_string();
            params.push(Param {
                controllers: concerned(&table, t.owner),
                path,
                shape: row.shape,
                unit: row.unit,
                range: row.range,
                absent: row.absent,
                doc: row.doc,
                live: row.live,
            });
        }
    }
    let tables = table_paths(&params);
    Registry {
        params,
        tables,
        optional,
    }
}

/// Every table path the keys are in, parents before children, in schema order.
fn table_paths(params: &[Param]) -> Vec<&'static str> {
    let mut out: Vec<&'static str> = Vec::new();
    for p in params {
        let mut t = p.table();
        let mut chain = Vec::new();
        while !t.is_empty() {
            chain.push(t);
            t = t.rsplit_once('.').map_or("", |(a, _)| a);
        }
        for t in chain.into_iter().rev() {
            if !out.contains(&t) {
                // Leaked once per table path, at the registry's first use.
                out.push(Box::leak(t.to_string().into_boxed_str()));
            }
        }
    }
    out
}

static REGISTRY: LazyLock<Registry> = LazyLock::new(build);

/// Every preset key, in schema order.
pub fn all() -> &'static [Param] {
    &REGISTRY.params
}

/// The key with path `path` (no element index).
pub fn find(path: &str) -> Option<&'static Param> {
    all().iter().find(|p| p.path == path)
}

/// Every table path the schema has (`plant`, `computed_torque.model`, `paper.fuzzy_fnn`, …).
pub fn tables() -> &'static [&'static str] {
    &REGISTRY.tables
}

/// True when `table` may be left out (it, or a table it is in, is optional).
pub fn table_optional(table: &str) -> bool {
    let mut t = table;
    loop {
        if REGISTRY.optional.iter().any(|o| o == t) {
            return true;
        }
        match t.rsplit_once('.') {
            Some((a, _)) => t = a,
            None => return false,
        }
    }
}

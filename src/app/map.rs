//! The robustness map's state: the cursor over a sweep's cells and what they show (the measure,
//! the joint, a controller or the CT / FF ratio, the colour scale). Each method is one key's
//! action; [`crate::ui::map`] draws it.

use crate::sim::ControllerKind;
use crate::sweep::rows::{Row, RowOutcome};
use crate::sweep::table::SweepTable;

/// A measure a cell shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Measure {
    /// Largest |e| over the steady window (rad).
    Msse,
    /// Mean-square error (rad²).
    Mse,
    /// Mean-square torque (N²·m²).
    Msat,
    /// Settling time (s).
    Ts,
    /// Steps with the torque clamped.
    Clamped,
}

impl Measure {
    /// Every measure, in the order `next_measure` cycles.
    pub const ALL: [Measure; 5] = [
        Measure::Msse,
        Measure::Mse,
        Measure::Msat,
        Measure::Ts,
        Measure::Clamped,
    ];

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Measure::Msse => "msse",
            Measure::Mse => "mse",
            Measure::Msat => "msat",
            Measure::Ts => "ts",
            Measure::Clamped => "clamped steps",
        }
    }

    /// Its unit.
    pub fn unit(self) -> &'static str {
        match self {
            Measure::Msse => "rad",
            Measure::Mse => "rad²",
            Measure::Msat => "N²·m²",
            Measure::Ts => "s",
            Measure::Clamped => "steps",
        }
    }

    fn of(self, o: &RowOutcome, j: usize) -> Option<f64> {
        match self {
            Measure::Msse => o.msse[j],
            Measure::Mse => o.mse[j],
            Measure::Msat => o.msat[j],
            Measure::Ts => o.ts[j],
            Measure::Clamped => Some(o.clamped[j] as f64),
        }
    }
}

/// Whose values the cells show.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shown {
    /// One controller's measure.
    Controller(ControllerKind),
    /// Computed torque's measure over fuzzy + FNN's: how many times lower fuzzy + FNN's is.
    Ratio,
}

/// What one cell (or run) holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Cell {
    /// A value.
    Value(f64),
    /// A controller shown diverged.
    Diverged,
    /// No run there, or the measure is undefined.
    Missing,
}

/// What `Enter` opens: a preset with the `--set` overrides of one run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OpenPoint {
    /// The preset (path or built-in stem), as the sweep was given it.
    pub preset: String,
    /// `KEY=VALUE` overrides, in order (the sweep's `--set`, its controllers, the run's values).
    pub set: Vec<String>,
    /// The run index.
    pub run: u64,
}

/// The map's state: the cursor and the choices. Each method is one key's action.
#[derive(Clone, Debug, PartialEq)]
pub struct MapState {
    /// Grid: the cell (x, y from the bottom). Distribution: (rank, 0), rank 0 the smallest.
    pub cursor: (usize, usize),
    /// The measure.
    pub measure: Measure,
    /// The joint (0 or 1).
    pub joint: usize,
    /// The controller, or the CT / FF ratio.
    pub shown: Shown,
    /// Log colour scale (else linear).
    pub log: bool,
}

impl MapState {
    /// The start: msse of joint 1 of the first controller (fuzzy + FNN when it ran), log scale,
    /// the cursor on the first cell.
    pub fn new(table: &SweepTable) -> Self {
        let kind = table
            .columns
            .kinds
            .first()
            .copied()
            .unwrap_or(ControllerKind::FuzzyFnn);
        MapState {
            cursor: (0, 0),
            measure: Measure::Msse,
            joint: 0,
            shown: Shown::Controller(kind),
            log: true,
        }
    }

    /// Moves the cursor by `dx` cells right and `dy` cells up (clamped to the map). In a
    /// distribution `dx` moves one run, `dy` a tenth of the runs.
    pub fn move_by(&mut self, table: &SweepTable, dx: i64, dy: i64) {
        let clamp = |v: usize, d: i64, n: usize| -> usize {
            (v as i64 + d).clamp(0, n.saturating_sub(1) as i64) as usize
        };
        if table.is_grid() {
            let (nx, ny) = table.grid_size();
            self.cursor = (clamp(self.cursor.0, dx, nx), clamp(self.cursor.1, dy, ny));
        } else {
            let n = table.rows.len();
            let page = (n / 10).max(1) as i64;
            self.cursor = (clamp(self.cursor.0, dx + dy * page, n), 0);
        }
    }

    /// The next measure (msse → mse → msat → ts → clamped → msse).
    pub fn next_measure(&mut self) {
        let i = Measure::ALL
            .iter()
            .position(|&m| m == self.measure)
            .unwrap_or(0);
        self.measure = Measure::ALL[(i + 1) % Measure::ALL.len()];
    }

    /// Joint 1 ↔ joint 2.
    pub fn toggle_joint(&mut self) {
        self.joint = 1 - self.joint.min(1);
    }

    /// The next controller of the file, then the CT / FF ratio (when both ran), then the first.
    pub fn next_shown(&mut self, table: &SweepTable) {
        let kinds = &table.columns.kinds;
        let ratio = kinds.contains(&ControllerKind::FuzzyFnn)
            && kinds.contains(&ControllerKind::ComputedTorque);
        let mut order: Vec<Shown> = kinds.iter().map(|&k| Shown::Controller(k)).collect();
        if ratio {
            order.push(Shown::Ratio);
        }
        let i = order.iter().position(|&s| s == self.shown);
        self.shown = match i {
            Some(i) => order[(i + 1) % order.len()],
            None => order.first().copied().unwrap_or(self.shown),
        };
    }

    /// Log ↔ linear colour scale.
    pub fn toggle_log(&mut self) {
        self.log = !self.log;
    }

    /// The value of one run.
    pub fn value(&self, row: &Row) -> Cell {
        let j = self.joint.min(1);
        let get = |k: ControllerKind| row.results.get(k);
        match self.shown {
            Shown::Controller(k) => match get(k) {
                None => Cell::Missing,
                Some(o) if o.diverged() => Cell::Diverged,
                Some(o) => self.measure.of(o, j).map_or(Cell::Missing, Cell::Value),
            },
            Shown::Ratio => {
                let (Some(ff), Some(ct)) = (
                    get(ControllerKind::FuzzyFnn),
                    get(ControllerKind::ComputedTorque),
                ) else {
                    return Cell::Missing;
                };
                if ff.diverged() {
                    return Cell::Diverged;
                }
                if ct.diverged() {
                    return Cell::Value(f64::INFINITY);
                }
                match (self.measure.of(ct, j), self.measure.of(ff, j)) {
                    (Some(c), Some(f)) if f > 0.0 => Cell::Value(c / f),
                    (Some(c), Some(_)) if c > 0.0 => Cell::Value(f64::INFINITY),
                    _ => Cell::Missing,
                }
            }
        }
    }

    /// Which of two values of one cell is worse (the one the cell shows).
    fn worse(&self, a: Cell, b: Cell) -> bool {
        match (a, b) {
            (Cell::Diverged, _) => false,
            (_, Cell::Diverged) => true,
            (_, Cell::Missing) => false,
            (Cell::Missing, _) => true,
            (Cell::Value(x), Cell::Value(y)) => match self.shown {
                Shown::Ratio => y < x,
                Shown::Controller(_) => y > x,
            },
        }
    }

    /// Grid: per cell (x, y from the bottom), the shown value and the row showing it.
    pub fn cells<'t>(&self, table: &'t SweepTable) -> Vec<Vec<(Cell, Option<&'t Row>)>> {
        let (nx, ny) = table.grid_size();
        let mut out = vec![vec![(Cell::Missing, None); ny]; nx];
        for row in &table.rows {
            let (x, y) = table.cell_of(row.index);
            let Some(slot) = out.get_mut(x).and_then(|c| c.get_mut(y)) else {
                continue;
            };
            let v = self.value(row);
            if slot.1.is_none() || self.worse(slot.0, v) {
                *slot = (v, Some(row));
            }
        }
        out
    }

    /// Distribution: the runs sorted by their shown value (smallest first; diverged, then
    /// missing, last).
    pub fn sorted<'t>(&self, table: &'t SweepTable) -> Vec<(Cell, &'t Row)> {
        let mut v: Vec<(Cell, &Row)> = table.rows.iter().map(|r| (self.value(r), r)).collect();
        let key = |c: &Cell| match c {
            Cell::Value(x) => (0, *x),
            Cell::Diverged => (1, 0.0),
            Cell::Missing => (2, 0.0),
        };
        v.sort_by(|a, b| {
            let (ka, kb) = (key(&a.0), key(&b.0));
            ka.0.cmp(&kb.0)
                .then(ka.1.total_cmp(&kb.1))
                .then(a.1.index.cmp(&b.1.index))
        });
        v
    }

    /// The run under the cursor and its value.
    pub fn selected<'t>(&self, table: &'t SweepTable) -> Option<(Cell, &'t Row)> {
        if table.is_grid() {
            let cells = self.cells(table);
            let (c, r) = *cells.get(self.cursor.0)?.get(self.cursor.1)?;
            r.map(|r| (c, r))
        } else {
            self.sorted(table).get(self.cursor.0).copied()
        }
    }

    /// `Enter`: the preset and the `--set` overrides of the run under the cursor (`None` on
    /// a cell without a run).
    pub fn enter(&self, table: &SweepTable) -> Option<OpenPoint> {
        let (_, row) = self.selected(table)?;
        let spec = &table.meta.spec;
        Some(OpenPoint {
            preset: spec.preset.clone(),
            set: table.columns.set_args(spec.base_set(), &row.values),
            run: row.index,
        })
    }

    /// What the cells show, in words: `fuzzy + FNN · msse joint 1 (rad)`.
    pub fn describe(&self) -> String {
        let who = match self.shown {
            Shown::Controller(k) => k.label().to_string(),
            Shown::Ratio => "CT / FF".to_string(),
        };
        let unit = match self.shown {
            Shown::Ratio => "×".to_string(),
            Shown::Controller(_) => self.measure.unit().to_string(),
        };
        format!(
            "{who} · {} joint {} ({unit})",
            self.measure.name(),
            self.joint + 1
        )
    }
}

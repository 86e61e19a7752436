//! The robustness map's state: the cursor over a sweep's cells and what they show (the measure,
//! the joint, a controller or the CT / FF ratio, the colour scale). Each method is one key's
//! action; [`crate::ui::map`] draws it.

use crate::sim::ControllerKind;
use crate::sim::metrics::Measure;
use crate::sweep::rows::{Row, RowOutcome};
use crate::sweep::summary::CLAIM_FACTOR;
use crate::sweep::table::{MapCell, SweepTable};

/// What a cell shows: one of the paper's measures, or the steps with the torque clamped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MapMeasure {
    /// One of the paper's measures.
    Paper(Measure),
    /// Steps with the torque clamped.
    Clamped,
}

impl MapMeasure {
    /// Every measure, in the order `next_measure` cycles.
    pub const ALL: [MapMeasure; 5] = [
        MapMeasure::Paper(Measure::Msse),
        MapMeasure::Paper(Measure::Mse),
        MapMeasure::Paper(Measure::Msat),
        MapMeasure::Paper(Measure::Ts),
        MapMeasure::Clamped,
    ];

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            MapMeasure::Paper(m) => m.name(),
            MapMeasure::Clamped => "clamped steps",
        }
    }

    /// Its unit.
    pub fn unit(self) -> &'static str {
        match self {
            MapMeasure::Paper(m) => m.unit(),
            MapMeasure::Clamped => "steps",
        }
    }

    fn of(self, o: &RowOutcome, j: usize) -> Option<f64> {
        match self {
            MapMeasure::Paper(Measure::Msse) => o.msse[j],
            MapMeasure::Paper(Measure::Mse) => o.mse[j],
            MapMeasure::Paper(Measure::Msat) => o.msat[j],
            MapMeasure::Paper(Measure::Ts) => o.ts[j],
            MapMeasure::Clamped => Some(o.clamped[j] as f64),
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
    pub measure: MapMeasure,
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
            measure: MapMeasure::Paper(Measure::Msse),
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
        let i = MapMeasure::ALL
            .iter()
            .position(|&m| m == self.measure)
            .unwrap_or(0);
        self.measure = MapMeasure::ALL[(i + 1) % MapMeasure::ALL.len()];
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
    pub fn value(&self, row: &Row) -> MapCell {
        let j = self.joint.min(1);
        let get = |k: ControllerKind| row.results.get(k);
        match self.shown {
            Shown::Controller(k) => match get(k) {
                None => MapCell::Missing,
                Some(o) if o.diverged() => MapCell::Diverged,
                Some(o) => self
                    .measure
                    .of(o, j)
                    .map_or(MapCell::Missing, MapCell::Value),
            },
            Shown::Ratio => {
                let (Some(ff), Some(ct)) = (
                    get(ControllerKind::FuzzyFnn),
                    get(ControllerKind::ComputedTorque),
                ) else {
                    return MapCell::Missing;
                };
                if ff.diverged() {
                    return MapCell::Diverged;
                }
                if ct.diverged() {
                    return MapCell::Value(f64::INFINITY);
                }
                match (self.measure.of(ct, j), self.measure.of(ff, j)) {
                    (Some(c), Some(f)) if f > 0.0 => MapCell::Value(c / f),
                    (Some(c), Some(_)) if c > 0.0 => MapCell::Value(f64::INFINITY),
                    _ => MapCell::Missing,
                }
            }
        }
    }

    /// Which of two values of one cell is worse (the one the cell shows).
    fn worse(&self, a: MapCell, b: MapCell) -> bool {
        match (a, b) {
            (MapCell::Diverged, _) => false,
            (_, MapCell::Diverged) => true,
            (_, MapCell::Missing) => false,
            (MapCell::Missing, _) => true,
            (MapCell::Value(x), MapCell::Value(y)) => match self.shown {
                Shown::Ratio => y < x,
                Shown::Controller(_) => y > x,
            },
        }
    }

    /// Grid: per cell (x, y from the bottom), the shown value and the row showing it.
    pub fn cells<'t>(&self, table: &'t SweepTable) -> Vec<Vec<(MapCell, Option<&'t Row>)>> {
        let (nx, ny) = table.grid_size();
        let mut out = vec![vec![(MapCell::Missing, None); ny]; nx];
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
    pub fn sorted<'t>(&self, table: &'t SweepTable) -> Vec<(MapCell, &'t Row)> {
        let mut v: Vec<(MapCell, &Row)> = table.rows.iter().map(|r| (self.value(r), r)).collect();
        let key = |c: &MapCell| match c {
            MapCell::Value(x) => (0, *x),
            MapCell::Diverged => (1, 0.0),
            MapCell::Missing => (2, 0.0),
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
    pub fn selected<'t>(&self, table: &'t SweepTable) -> Option<(MapCell, &'t Row)> {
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

    /// True when the cells show the ratio of msse, computed torque's over fuzzy + FNN's: the
    /// ratio the paper's claim is about (and the one the figures' map outlines).
    pub fn shows_claim(&self) -> bool {
        self.shown == Shown::Ratio && self.measure == MapMeasure::Paper(Measure::Msse)
    }

    /// True when `cell`, a cell of the msse ratio, is below [`CLAIM_FACTOR`]: the paper's claim
    /// of a tenfold lead fails there, and the map outlines it as the figures do.
    pub fn below_claim(&self, cell: MapCell) -> bool {
        self.shows_claim() && matches!(cell, MapCell::Value(v) if v < CLAIM_FACTOR)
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

//! The robustness map: a sweep CSV drawn as a heatmap over its two first `--vary` keys, or, for
//! a Monte Carlo sweep without `--vary`, as a sorted distribution of its runs.
//!
//! ```text
//! ┌ Robustness map · m2-b.csv ─────────────────────────────────────────┐
//! │ fuzzy + FNN · msse joint 1 (rad) · log scale                       │
//! │ 3.96e-5 ▁▂▃▄▅▆▇█ 4.19e-4   ✗ diverged  · no run                    │
//! │ disturbance.b ↑                                                    │
//! │    150 ▆▆▆▆▇▇▇▇██…            y: the second --vary key, bottom up  │
//! │      0 ▁▁▁▁▂▂▂▂▃▃…                                                 │
//! │        1    3    5    7    9                                       │
//! │        plant.m2 (kg) →        x: the first --vary key, left to right│
//! │ plant.m2 = 5, disturbance.b = 100: 1.23e-4 rad (run 41) · Enter    │
//! └────────────────────────────────────────────────────────────────────┘
//! ```
//!
//! A cell is the chosen measure (msse, mse, msat, ts, clamped steps) of one joint of the chosen
//! controller, or the ratio computed torque / fuzzy + FNN of that measure (how many times lower
//! fuzzy + FNN's is), on a log colour scale (or a linear one) with a numeric legend. When a cell
//! holds several runs (more `--vary` keys, or Monte Carlo samples at each grid point), it shows
//! the worst of them: the largest measure, the smallest ratio. A diverged run is `✗`, a run the
//! file does not hold (an interrupted sweep) `·`. In 16 colours and without colour the cells are
//! the glyph ramp `▁▂▃▄▅▆▇█`, so the map reads the same in every colour mode.
//!
//! Pure: [`SweepTable`] is the file, [`MapState`] the cursor and choices (its methods are the
//! keys' actions), [`render`] draws both into a buffer.

use std::path::Path;

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Widget};

use super::theme::{RAMP, Theme};
use crate::params::Key;
use crate::sim::ControllerKind;
use crate::sweep::rows::{Columns, Outcome, Row, for_each_record};
use crate::sweep::{Meta, meta_path};

/// A sweep CSV and its sidecar, read whole.
#[derive(Clone, Debug)]
pub struct SweepTable {
    /// The file's name, for the title.
    pub name: String,
    /// The sidecar.
    pub meta: Meta,
    /// The columns.
    pub columns: Columns,
    /// The rows, in file (run-index) order.
    pub rows: Vec<Row>,
}

impl SweepTable {
    /// Reads `csv` and the sidecar beside it (`FILE.meta.json`). Errors name the file.
    pub fn load(csv: &Path) -> Result<SweepTable, String> {
        let meta = Meta::read(&meta_path(csv))?;
        let file =
            std::fs::File::open(csv).map_err(|e| format!("{}: cannot read: {e}", csv.display()))?;
        let name = csv
            .file_name()
            .map_or_else(|| csv.display().to_string(), |n| n.to_string_lossy().into());
        SweepTable::from_reader(&name, meta, std::io::BufReader::new(file))
    }

    /// A table from a sidecar and the CSV's text (`name` names it in the title and errors).
    pub fn from_reader(
        name: &str,
        meta: Meta,
        csv: impl std::io::Read,
    ) -> Result<SweepTable, String> {
        let columns = meta.layout().map_err(|e| format!("{name}: {e}"))?;
        let mut rows = Vec::new();
        for_each_record(name, csv, &columns, |r| {
            rows.push(r);
            Ok(())
        })?;
        Ok(SweepTable {
            name: name.to_string(),
            meta,
            columns,
            rows,
        })
    }

    /// True when the map is a grid (the sweep has `--vary` keys); false for a distribution.
    pub fn is_grid(&self) -> bool {
        !self.meta.spec.vary.is_empty()
    }

    /// The x and y axes: (key, values) of the first two `--vary` keys (y is absent for one).
    pub fn axes(
        &self,
    ) -> (
        Option<&crate::sweep::spec::Vary>,
        Option<&crate::sweep::spec::Vary>,
    ) {
        let v = &self.meta.spec.vary;
        (v.first(), v.get(1))
    }

    /// Cells across and up (1 × 1 for a distribution).
    pub fn grid_size(&self) -> (usize, usize) {
        let (x, y) = self.axes();
        (
            x.map_or(1, |v| v.values.len().max(1)),
            y.map_or(1, |v| v.values.len().max(1)),
        )
    }

    /// Runs that share one cell (extra `--vary` keys times samples).
    pub fn runs_per_cell(&self) -> u64 {
        let (nx, ny) = self.grid_size();
        (self.meta.runs / (nx * ny).max(1) as u64).max(1)
    }

    /// The cell (x, y from the bottom) of a run.
    fn cell_of(&self, index: u64) -> (usize, usize) {
        let (g, _) = self.meta.spec.grid_of(index);
        (
            g.first().copied().unwrap_or(0),
            g.get(1).copied().unwrap_or(0),
        )
    }
}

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

    fn of(self, o: &Outcome, j: usize) -> Option<f64> {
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

/// A value in at most 8 characters: `1.23e-4`, `150`, `0.25`, `∞`.
pub fn short(v: f64) -> String {
    if v.is_infinite() {
        return "∞".into();
    }
    if !v.is_finite() {
        return "n/a".into();
    }
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if (1e-2..1e5).contains(&a) {
        let s = format!("{v:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.chars().take(8).collect()
    } else {
        format!("{v:.2e}")
    }
}

/// The colour scale of a set of values: where a value falls, 0 … 1.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Scale {
    lo: f64,
    hi: f64,
    log: bool,
}

impl Scale {
    fn of(values: impl Iterator<Item = f64>, log: bool) -> Option<Scale> {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        (lo <= hi).then_some(Scale { lo, hi, log })
    }

    fn at(&self, v: f64) -> f64 {
        if v == f64::INFINITY {
            return 1.0;
        }
        let (lo, hi, v) = if self.log {
            (self.lo.log10(), self.hi.log10(), v.max(self.lo).log10())
        } else {
            (self.lo, self.hi, v)
        };
        if hi > lo {
            ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
        } else {
            0.5
        }
    }
}

/// The heat glyph and style of `u` ∈ [0, 1].
fn heat(t: &Theme, u: f64) -> (char, Style) {
    t.heat(2.0 * u - 1.0)
}

/// The axis name with its unit: `plant.m2 (kg)`.
fn axis_name(key: &str) -> String {
    match Key::parse(key) {
        Ok(k) if !k.param.unit.is_empty() => format!("{key} ({})", k.param.unit),
        _ => key.to_string(),
    }
}

/// Draws the map of `table` with `state` into `area` of `buf`, inside a bordered block.
pub fn render(table: &SweepTable, state: &MapState, theme: &Theme, area: Rect, buf: &mut Buffer) {
    let t = theme;
    let block = Block::default()
        .borders(Borders::ALL)
        .border_style(t.focused())
        .title(Line::from(vec![Span::styled(
            format!("Robustness map · {}", table.name),
            t.strong(),
        )]));
    let inner = block.inner(area);
    block.render(area, buf);
    if inner.width < 24 || inner.height < 8 {
        buf.set_stringn(
            inner.x,
            inner.y,
            "too small for the map",
            inner.width as usize,
            t.faint(),
        );
        return;
    }
    let w = inner.width as usize;
    let mut what = state.describe();
    what.push_str(if state.log {
        " · log scale"
    } else {
        " · linear scale"
    });
    let per = table.runs_per_cell();
    if table.is_grid() && per > 1 {
        what.push_str(&format!(" · each cell the worst of {per} runs",));
    }
    if table.rows.len() as u64 != table.meta.runs {
        what.push_str(&format!(
            " · {} of {} runs",
            table.rows.len(),
            table.meta.runs
        ));
    }
    buf.set_stringn(inner.x, inner.y, &what, w, Style::new());
    if table.is_grid() {
        render_grid(table, state, t, inner, buf);
    } else {
        render_distribution(table, state, t, inner, buf);
    }
}

/// The legend line at row `y`: low, the ramp, high, the unit, the marks.
fn legend(scale: Option<Scale>, unit: &str, t: &Theme, x0: u16, y: u16, w: u16, buf: &mut Buffer) {
    let mut x = x0;
    let end = x0 + w;
    let Some(s) = scale else {
        buf.set_stringn(x, y, "no values to scale", w as usize, t.faint());
        return;
    };
    let low = format!("{} ", short(s.lo));
    buf.set_stringn(x, y, &low, (end - x) as usize, Style::new());
    x += low.chars().count() as u16;
    let steps = 8u16.min(end.saturating_sub(x + 12));
    for k in 0..steps {
        let (ch, st) = heat(t, (f64::from(k) + 0.5) / f64::from(steps));
        buf[(x + k, y)].set_char(ch).set_style(st);
    }
    x += steps;
    let high = format!(" {} {unit}", short(s.hi));
    buf.set_stringn(x, y, &high, end.saturating_sub(x) as usize, Style::new());
    x += high.chars().count() as u16;
    let marks = "   ✗ diverged  · no run";
    if x + marks.chars().count() as u16 <= end {
        buf.set_string(x, y, "   ", Style::new());
        buf.set_string(x + 3, y, "✗", t.alarm());
        buf.set_string(x + 4, y, " diverged  · no run", t.faint());
    }
}

fn render_grid(table: &SweepTable, state: &MapState, t: &Theme, inner: Rect, buf: &mut Buffer) {
    let (xa, ya) = table.axes();
    let Some(xa) = xa else { return };
    let (nx, ny) = table.grid_size();
    let cells = state.cells(table);
    let scale = Scale::of(
        cells.iter().flatten().filter_map(|(c, _)| match c {
            Cell::Value(v) => Some(*v),
            _ => None,
        }),
        state.log,
    );
    let unit = match state.shown {
        Shown::Ratio => "×",
        Shown::Controller(_) => state.measure.unit(),
    };
    legend(scale, unit, t, inner.x, inner.y + 1, inner.width, buf);
    // y labels: the second key's values, right-aligned; above them its name.
    let ylabels: Vec<String> = match ya {
        Some(v) => v.values.iter().map(|&x| short(x)).collect(),
        None => vec![String::new()],
    };
    let lw = ylabels.iter().map(|s| s.chars().count()).max().unwrap_or(0) as u16 + 1;
    let top = inner.y + 3;
    // Rows left: name of y (1), plot, x labels (1), x name (1), readout (1).
    let plot_h = inner.height.saturating_sub(3 + 3);
    let plot_w = inner.width.saturating_sub(lw);
    if plot_h == 0 || plot_w == 0 {
        return;
    }
    if let Some(ya) = ya {
        buf.set_stringn(
            inner.x,
            inner.y + 2,
            format!("{} ↑", axis_name(&ya.key)),
            inner.width as usize,
            t.strong(),
        );
    }
    let cw = (plot_w as usize / nx).clamp(1, 8) as u16;
    let ch = (plot_h as usize / ny).clamp(1, 3) as u16;
    let vis_x = (plot_w / cw) as usize;
    let vis_y = (plot_h / ch) as usize;
    // Scroll so the cursor is in view.
    let off = |cur: usize, vis: usize, n: usize| -> usize {
        if n <= vis {
            0
        } else {
            cur.saturating_sub(vis / 2).min(n - vis)
        }
    };
    let (ox, oy) = (
        off(state.cursor.0, vis_x, nx),
        off(state.cursor.1, vis_y, ny),
    );
    let shown_y = vis_y.min(ny);
    let shown_x = vis_x.min(nx);
    let plot_x = inner.x + lw;
    for ry in 0..shown_y {
        let gy = oy + shown_y - 1 - ry; // top row: the largest y index shown
        let y0 = top + ry as u16 * ch;
        let label = format!(
            "{:>w$}",
            ylabels.get(gy).map_or("", String::as_str),
            w = (lw - 1) as usize
        );
        buf.set_string(inner.x, y0 + ch / 2, &label, t.faint());
        for cx in 0..shown_x {
            let gx = ox + cx;
            let (cell, _) = cells[gx][gy];
            let x0 = plot_x + cx as u16 * cw;
            let (ch_, st) = match (cell, scale) {
                (Cell::Value(v), Some(s)) => heat(t, s.at(v)),
                (Cell::Value(_), None) => (RAMP[0], Style::new()),
                (Cell::Diverged, _) => ('✗', t.alarm()),
                (Cell::Missing, _) => ('·', t.faint()),
            };
            let cursor = (gx, gy) == state.cursor;
            for dy in 0..ch {
                for dx in 0..cw {
                    let mut glyph = ch_;
                    let mut style = st;
                    // A gap between cells, when they are wide enough.
                    if cw >= 3 && dx == cw - 1 {
                        glyph = ' ';
                        style = Style::new();
                    }
                    if cursor && cw >= 3 && dy == ch / 2 && (dx == 0 || dx == cw - 2) {
                        glyph = if dx == 0 { '[' } else { ']' };
                        style = t.over_heat(0.0);
                    } else if cursor && cw < 3 {
                        style = t.over_heat(0.0);
                    }
                    buf[(x0 + dx, y0 + dy)].set_char(glyph).set_style(style);
                }
            }
        }
    }
    // x labels, as many as fit without overlapping.
    let xl = top + shown_y as u16 * ch;
    let xlabels: Vec<String> = xa.values.iter().map(|&v| short(v)).collect();
    let widest = xlabels.iter().map(|s| s.chars().count()).max().unwrap_or(1) as u16;
    let every = (widest + 1).div_ceil(cw).max(1) as usize;
    for cx in (0..shown_x).filter(|c| (ox + c) % every == 0) {
        let x0 = plot_x + cx as u16 * cw;
        let room = inner.right().saturating_sub(x0) as usize;
        buf.set_stringn(x0, xl, &xlabels[ox + cx], room, t.faint());
    }
    buf.set_stringn(
        plot_x,
        xl + 1,
        format!("{} →", axis_name(&xa.key)),
        plot_w as usize,
        t.strong(),
    );
    // The readout of the cursor's cell.
    let ry = xl + 2;
    let (cell, row) = cells
        .get(state.cursor.0)
        .and_then(|c| c.get(state.cursor.1))
        .copied()
        .unwrap_or((Cell::Missing, None));
    let mut where_ = format!(
        "{} = {}",
        xa.key,
        short(xa.values[state.cursor.0.min(nx - 1)])
    );
    if let Some(ya) = ya {
        where_.push_str(&format!(
            ", {} = {}",
            ya.key,
            short(ya.values[state.cursor.1.min(ny - 1)])
        ));
    }
    readout(&where_, cell, row, unit, t, inner.x, ry, inner.width, buf);
}

#[allow(clippy::too_many_arguments)]
fn readout(
    where_: &str,
    cell: Cell,
    row: Option<&Row>,
    unit: &str,
    t: &Theme,
    x: u16,
    y: u16,
    w: u16,
    buf: &mut Buffer,
) {
    let value = match cell {
        Cell::Value(v) => format!("{} {unit}", short(v)),
        Cell::Diverged => "diverged".into(),
        Cell::Missing => "no run".into(),
    };
    let mut s = format!("{where_}: {value}");
    if let Some(r) = row {
        s.push_str(&format!(" (run {}) · Enter opens it", r.index));
    }
    let style = if cell == Cell::Diverged {
        t.alarm()
    } else {
        Style::new()
    };
    buf.set_stringn(x, y, &s, w as usize, style);
}

fn render_distribution(
    table: &SweepTable,
    state: &MapState,
    t: &Theme,
    inner: Rect,
    buf: &mut Buffer,
) {
    let sorted = state.sorted(table);
    let n = sorted.len();
    let scale = Scale::of(
        sorted.iter().filter_map(|(c, _)| match c {
            Cell::Value(v) => Some(*v),
            _ => None,
        }),
        state.log,
    );
    let unit = match state.shown {
        Shown::Ratio => "×",
        Shown::Controller(_) => state.measure.unit(),
    };
    legend(scale, unit, t, inner.x, inner.y + 1, inner.width, buf);
    buf.set_stringn(
        inner.x,
        inner.y + 2,
        format!("sorted distribution of {n} runs ↑ value"),
        inner.width as usize,
        t.strong(),
    );
    let lw = 9u16;
    let top = inner.y + 3;
    let plot_h = inner.height.saturating_sub(3 + 3);
    let plot_w = inner.width.saturating_sub(lw);
    if plot_h == 0 || plot_w == 0 || n == 0 {
        return;
    }
    if let Some(s) = scale {
        buf.set_string(inner.x, top, format!("{:>8}", short(s.hi)), t.faint());
        buf.set_string(
            inner.x,
            top + plot_h - 1,
            format!("{:>8}", short(s.lo)),
            t.faint(),
        );
    }
    let plot_x = inner.x + lw;
    // Column c shows the run at rank c·n/cols: a run has one column or more when they fit, and
    // a column stands for n/cols runs when they do not.
    let cols = plot_w as usize;
    let cw = 1u16;
    let rank_of = |c: usize| (c * n / cols).min(n - 1);
    let cur_rank = (0..cols)
        .map(rank_of)
        .filter(|&r| r <= state.cursor.0)
        .max()
        .unwrap_or(0);
    let eighths = f64::from(plot_h) * 8.0;
    for c in 0..cols {
        let (cell, _) = sorted[rank_of(c)];
        let x0 = plot_x + c as u16 * cw;
        let (height, glyph_style) = match (cell, scale) {
            (Cell::Value(v), Some(s)) => {
                let u = s.at(v);
                (
                    ((u * (eighths - 8.0)) as u16 + 8).min(eighths as u16),
                    heat(t, u).1,
                )
            }
            (Cell::Value(_), None) => (8, Style::new()),
            (Cell::Diverged, _) => (eighths as u16, t.alarm()),
            (Cell::Missing, _) => (0, t.faint()),
        };
        for dx in 0..cw {
            for r in 0..plot_h {
                let from_bottom = plot_h - 1 - r;
                let fill = height.saturating_sub(from_bottom * 8).min(8);
                let y = top + r;
                let ch = match cell {
                    Cell::Diverged => '✗',
                    _ if fill == 0 => ' ',
                    _ => RAMP[(fill - 1) as usize],
                };
                // Smooth palettes colour the background; draw bars as glyphs in their colour.
                let style = match glyph_style.bg {
                    Some(bg) if fill > 0 => Style::new().fg(bg),
                    _ if fill > 0 || cell == Cell::Diverged => glyph_style,
                    _ => Style::new(),
                };
                let style = if rank_of(c) == cur_rank {
                    style.add_modifier(ratatui::style::Modifier::REVERSED)
                } else {
                    style
                };
                buf[(x0 + dx, y)].set_char(ch).set_style(style);
            }
        }
    }
    // Percent labels.
    let xl = top + plot_h;
    let right = plot_x + (cols as u16 * cw).min(plot_w);
    buf.set_string(plot_x, xl, "0 %", t.faint());
    let mid = plot_x + (right - plot_x) / 2;
    buf.set_string(mid.saturating_sub(2), xl, "50 %", t.faint());
    buf.set_string(right.saturating_sub(5), xl, "100 %", t.faint());
    buf.set_stringn(
        plot_x,
        xl + 1,
        "rank of the run, smallest value first →",
        plot_w as usize,
        t.strong(),
    );
    let rank = state.cursor.0.min(n - 1);
    let (cell, row) = sorted[rank];
    let vals: Vec<String> = table
        .columns
        .keys
        .iter()
        .zip(&row.values)
        .map(|(k, v)| format!("{k} = {}", short(*v)))
        .collect();
    let where_ = format!(
        "rank {} of {n} ({:.0} %), {}",
        rank + 1,
        100.0 * rank as f64 / (n - 1).max(1) as f64,
        vals.join(", ")
    );
    readout(
        &where_,
        cell,
        Some(row),
        unit,
        t,
        inner.x,
        xl + 2,
        inner.width,
        buf,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_numbers() {
        assert_eq!(short(150.0), "150");
        assert_eq!(short(0.25), "0.25");
        assert_eq!(short(1.2345e-4), "1.23e-4");
        assert_eq!(short(f64::INFINITY), "∞");
        assert_eq!(short(0.0), "0");
    }

    #[test]
    fn scales() {
        let s = Scale::of([1e-4, 1e-2, 1e-3].into_iter(), true).unwrap();
        assert!((s.at(1e-3) - 0.5).abs() < 1e-12);
        assert_eq!(s.at(f64::INFINITY), 1.0);
        let l = Scale::of([0.0, 10.0].into_iter(), false).unwrap();
        assert_eq!(l.at(2.5), 0.25);
        assert_eq!(Scale::of([0.0].into_iter(), true), None);
    }
}

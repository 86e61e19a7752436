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
//! Pure: [`SweepTable`](crate::sweep::table::SweepTable) is the file,
//! [`MapState`](crate::app::map::MapState) the cursor and choices (its methods are the keys'
//! actions), [`render`] draws both into a buffer.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Widget};
use unicode_width::UnicodeWidthStr;

use super::theme::{RAMP, Theme};
use crate::app::map::{MapState, Shown};
use crate::schema::Key;
use crate::sweep::rows::Row;
use crate::sweep::spec::Vary;
use crate::sweep::summary::CLAIM_FACTOR;
use crate::sweep::table::{MapCell, SweepTable};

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
    if table.is_grid() && state.shows_claim() {
        what.push_str(&format!(" · ┌┐ the paper's {CLAIM_FACTOR}× claim fails"));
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
    let low = format!("{} ", crate::fmt::short(s.lo));
    buf.set_stringn(x, y, &low, (end - x) as usize, Style::new());
    x += low.width() as u16;
    let steps = 8u16.min(end.saturating_sub(x + 12));
    for k in 0..steps {
        let (ch, st) = heat(t, (f64::from(k) + 0.5) / f64::from(steps));
        buf[(x + k, y)].set_char(ch).set_style(st);
    }
    x += steps;
    let high = format!(" {} {unit}", crate::fmt::short(s.hi));
    buf.set_stringn(x, y, &high, end.saturating_sub(x) as usize, Style::new());
    x += high.width() as u16;
    let marks = "   ✗ diverged  · no run";
    if x + marks.width() as u16 <= end {
        buf.set_string(x, y, "   ", Style::new());
        buf.set_string(x + 3, y, "✗", t.alarm());
        buf.set_string(x + 4, y, " diverged  · no run", t.faint());
    }
}

/// The scale of the values among `cells` (diverged and missing runs have none).
fn value_scale<'c>(cells: impl Iterator<Item = &'c MapCell>, log: bool) -> Option<Scale> {
    let values = cells.filter_map(|c| match c {
        MapCell::Value(v) => Some(*v),
        _ => None,
    });
    Scale::of(values, log)
}

/// The unit of what the cells show: the measure's, or `×` for a ratio.
fn shown_unit(state: &MapState) -> &'static str {
    match state.shown {
        Shown::Ratio => "×",
        Shown::Controller(_) => state.measure.unit(),
    }
}

/// Where the grid's cells go: the plot's left edge and top, the cells' size, the first cell
/// shown on each axis (scrolled so the cursor is in view) and how many are shown.
struct GridLayout {
    /// The plot's left edge (right of the y labels) and first row.
    x: u16,
    top: u16,
    /// The plot's width.
    width: u16,
    /// The least width of a cell (the x labels are spaced by it).
    cw: u16,
    /// The first column and row shown (grid indices).
    ox: usize,
    oy: usize,
    /// How many columns and rows are shown.
    shown_x: usize,
    shown_y: usize,
    /// The columns and rows the shown cells take.
    span_w: u16,
    span_h: u16,
}

impl GridLayout {
    /// The layout of an `nx × ny` grid in `inner`, its y labels `lw` wide; `None` when no row
    /// or column is left for the plot. Rows: the legend and the name of y above the plot
    /// (the description above them), the x labels, the x name and the readout under it.
    fn of(inner: Rect, lw: u16, (nx, ny): (usize, usize), cursor: (usize, usize)) -> Option<Self> {
        let plot_h = inner.height.saturating_sub(3 + 3);
        let plot_w = inner.width.saturating_sub(lw);
        if plot_h == 0 || plot_w == 0 {
            return None;
        }
        // The cells share the panel: as wide and tall as it allows.
        let cw = (plot_w as usize / nx).max(1) as u16;
        let ch = (plot_h as usize / ny).max(1) as u16;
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
        let (shown_x, shown_y) = (vis_x.min(nx), vis_y.min(ny));
        Some(GridLayout {
            x: inner.x + lw,
            top: inner.y + 3,
            width: plot_w,
            cw,
            ox: off(cursor.0, vis_x, nx),
            oy: off(cursor.1, vis_y, ny),
            shown_x,
            shown_y,
            span_w: Self::span(plot_w, shown_x, nx, cw),
            span_h: Self::span(plot_h, shown_y, ny, ch),
        })
    }

    /// The columns (rows) the shown cells take on an axis of `n` cells: the whole plot when
    /// every cell is shown (each cell `c` or one more, so the remainder is shared), else `c`
    /// each.
    fn span(plot: u16, shown: usize, n: usize, c: u16) -> u16 {
        if shown == n { plot } else { shown as u16 * c }
    }

    /// The left edge and width of the shown column `cx`.
    fn col(&self, cx: usize) -> (u16, u16) {
        let (n, span) = (self.shown_x as u32, u32::from(self.span_w));
        let at = |i: u32| (i * span / n.max(1)) as u16;
        let x0 = at(cx as u32);
        (self.x + x0, at(cx as u32 + 1) - x0)
    }

    /// The top edge and height of the shown row `ry` (0 at the top).
    fn row(&self, ry: usize) -> (u16, u16) {
        let (n, span) = (self.shown_y as u32, u32::from(self.span_h));
        let at = |i: u32| (i * span / n.max(1)) as u16;
        let y0 = at(ry as u32);
        (self.top + y0, at(ry as u32 + 1) - y0)
    }

    /// The row under the plot: the x labels'.
    fn bottom(&self) -> u16 {
        self.top + self.span_h
    }
}

/// The glyph and style of a cell's value on `scale`.
fn cell_look(t: &Theme, cell: MapCell, scale: Option<Scale>) -> (char, Style) {
    match (cell, scale) {
        (MapCell::Value(v), Some(s)) => heat(t, s.at(v)),
        (MapCell::Value(_), None) => (RAMP[0], Style::new()),
        (MapCell::Diverged, _) => ('✗', t.alarm()),
        (MapCell::Missing, _) => ('·', t.faint()),
    }
}

/// The heatmap of a grid sweep: legend, the y key's name and values, the cells, the x key's
/// values and name, and the readout of the cursor's cell.
fn render_grid(table: &SweepTable, state: &MapState, t: &Theme, inner: Rect, buf: &mut Buffer) {
    let (xa, ya) = table.axes();
    let Some(xa) = xa else { return };
    let (nx, ny) = table.grid_size();
    let cells = state.cells(table);
    let scale = value_scale(cells.iter().flatten().map(|(c, _)| c), state.log);
    let unit = shown_unit(state);
    legend(scale, unit, t, inner.x, inner.y + 1, inner.width, buf);
    // y labels: the second key's values, right-aligned; above them its name.
    let ylabels: Vec<String> = match ya {
        Some(v) => v.values.iter().map(|&x| crate::fmt::short(x)).collect(),
        None => vec![String::new()],
    };
    let lw = ylabels.iter().map(|s| s.width()).max().unwrap_or(0) as u16 + 1;
    let Some(g) = GridLayout::of(inner, lw, (nx, ny), state.cursor) else {
        return;
    };
    if let Some(ya) = ya {
        buf.set_stringn(
            inner.x,
            inner.y + 2,
            format!("{} ↑", axis_name(&ya.key)),
            inner.width as usize,
            t.strong(),
        );
    }
    for ry in 0..g.shown_y {
        let gy = g.oy + g.shown_y - 1 - ry; // top row: the largest y index shown
        let (y0, ch) = g.row(ry);
        let label = format!(
            "{:>w$}",
            ylabels.get(gy).map_or("", String::as_str),
            w = (lw - 1) as usize
        );
        buf.set_string(inner.x, y0 + ch / 2, &label, t.faint());
        for cx in 0..g.shown_x {
            let gx = g.ox + cx;
            let cell = cells[gx][gy].0;
            let c = GridCell {
                look: cell_look(t, cell, scale),
                text: cell_text(t, cell, scale),
                cursor: (gx, gy) == state.cursor,
                outline: state.below_claim(cell),
            };
            let (x0, cw) = g.col(cx);
            draw_cell(t, &c, (x0, y0), (cw, ch), buf);
        }
    }
    x_axis(t, xa, &g, inner, buf);
    // The readout of the cursor's cell, under the x axis.
    let (cell, row) = cells
        .get(state.cursor.0)
        .and_then(|c| c.get(state.cursor.1))
        .copied()
        .unwrap_or((MapCell::Missing, None));
    let where_ = cursor_at(state, xa, ya, (nx, ny));
    let (x, y, w) = (inner.x, g.bottom() + 2, inner.width);
    readout(
        &where_,
        (cell, state.below_claim(cell)),
        row,
        unit,
        t,
        x,
        y,
        w,
        buf,
    );
}

/// The x axis under the grid: the first key's values, as many as fit without overlapping,
/// and its name under them.
fn x_axis(t: &Theme, xa: &Vary, g: &GridLayout, inner: Rect, buf: &mut Buffer) {
    let xl = g.bottom();
    let xlabels: Vec<String> = xa.values.iter().map(|&v| crate::fmt::short(v)).collect();
    let widest = xlabels.iter().map(|s| s.width()).max().unwrap_or(1) as u16;
    let every = (widest + 1).div_ceil(g.cw).max(1) as usize;
    for cx in (0..g.shown_x).filter(|c| (g.ox + c).is_multiple_of(every)) {
        // Under the middle of its cell when the cell holds it, else from the cell's left.
        let lw = xlabels[g.ox + cx].width() as u16;
        let (x0, cw) = g.col(cx);
        let x0 = x0 + (cw.saturating_sub(1)).saturating_sub(lw) / 2;
        let room = inner.right().saturating_sub(x0) as usize;
        buf.set_stringn(x0, xl, &xlabels[g.ox + cx], room, t.faint());
    }
    buf.set_stringn(
        g.x,
        xl + 1,
        format!("{} →", axis_name(&xa.key)),
        g.width as usize,
        t.strong(),
    );
}

/// Where the cursor is, as the keys' values: `plant.m2 = 5, disturbance.b = 100`.
fn cursor_at(state: &MapState, xa: &Vary, ya: Option<&Vary>, (nx, ny): (usize, usize)) -> String {
    let mut where_ = format!(
        "{} = {}",
        xa.key,
        crate::fmt::short(xa.values[state.cursor.0.min(nx - 1)])
    );
    if let Some(ya) = ya {
        where_.push_str(&format!(
            ", {} = {}",
            ya.key,
            crate::fmt::short(ya.values[state.cursor.1.min(ny - 1)])
        ));
    }
    where_
}

/// One cell of the grid as drawn: its glyph and style, its value as text, whether the cursor
/// is on it, whether it is outlined (below the paper's claim).
struct GridCell {
    look: (char, Style),
    text: Option<(String, Style)>,
    cursor: bool,
    outline: bool,
}

/// The value of `cell` as its text shows it (the shortest readable form) and a style that reads
/// on its colour; none for a diverged or missing cell (their glyph says it).
fn cell_text(t: &Theme, cell: MapCell, scale: Option<Scale>) -> Option<(String, Style)> {
    let MapCell::Value(v) = cell else {
        return None;
    };
    let style = match (t.mode.smooth(), scale) {
        (true, Some(s)) => t.over_heat(2.0 * s.at(v) - 1.0),
        _ => Style::new().add_modifier(Modifier::BOLD),
    };
    Some((crate::fmt::short(v), style))
}

/// One cell of the grid, `cw × ch` at `(x0, y0)`, in its glyph and style: a gap at its right
/// when cells are wide enough; the cursor's bracketed (`[▆]`) when wide, else highlighted; its
/// value in its middle row between the brackets' places when it fits whole (else none, never a
/// cut number); outlined (`┌─┐`) when below the claim and tall enough, else marked `!`.
fn draw_cell(
    t: &Theme,
    c: &GridCell,
    (x0, y0): (u16, u16),
    (cw, ch): (u16, u16),
    buf: &mut Buffer,
) {
    let (glyph, style) = c.look;
    let mid = ch / 2;
    // The cell's own columns: all but the gap.
    let inner_w = if cw >= 3 { cw - 1 } else { cw };
    let boxed = c.outline && cw >= 4 && ch >= 3;
    for dy in 0..ch {
        for dx in 0..cw {
            let (mut g, mut st) = (glyph, style);
            let edge_x = dx == 0 || dx == inner_w - 1;
            if dx >= inner_w {
                (g, st) = (' ', Style::new());
            } else if boxed && (dy == 0 || dy == ch - 1 || edge_x) {
                g = match (dy == 0, dy == ch - 1, dx == 0, dx == inner_w - 1) {
                    (true, _, true, _) => '┌',
                    (true, _, _, true) => '┐',
                    (_, true, true, _) => '└',
                    (_, true, _, true) => '┘',
                    (true, ..) | (_, true, ..) => '─',
                    _ => '│',
                };
                st = t.alarm();
            } else if c.outline && !boxed && dx == 0 && dy == mid {
                (g, st) = ('!', t.alarm());
            }
            if c.cursor && cw >= 3 && dy == mid && edge_x && dx < inner_w {
                g = if dx == 0 { '[' } else { ']' };
                st = t.over_heat(0.0);
            } else if c.cursor && cw < 3 {
                st = t.over_heat(0.0);
            }
            buf[(x0 + dx, y0 + dy)].set_char(g).set_style(st);
        }
    }
    // The value between the brackets' places, centred, when it fits whole.
    if let Some((text, st)) = &c.text {
        let room = inner_w.saturating_sub(2);
        // A space either side when there is room, so the number stands off the glyphs.
        let padded = format!(" {text} ");
        let text = if padded.width() as u16 <= room {
            &padded
        } else {
            text
        };
        let w = text.width() as u16;
        if cw >= 4 && w <= room {
            let x = x0 + 1 + (room - w) / 2;
            buf.set_string(x, y0 + mid, text, *st);
        }
    }
}

/// The readout line at `(x, y)`: where the cell is, its value (or why it has none; `below`:
/// under the paper's claim) and the run Enter opens.
#[allow(clippy::too_many_arguments)]
fn readout(
    where_: &str,
    (cell, below): (MapCell, bool),
    row: Option<&Row>,
    unit: &str,
    t: &Theme,
    x: u16,
    y: u16,
    w: u16,
    buf: &mut Buffer,
) {
    let value = match cell {
        MapCell::Value(v) => format!("{} {unit}", crate::fmt::short(v)),
        MapCell::Diverged => "diverged".into(),
        MapCell::Missing => "no run".into(),
    };
    let mut s = format!("{where_}: {value}");
    if below {
        s.push_str(&format!(" (below {CLAIM_FACTOR}×)"));
    }
    if let Some(r) = row {
        s.push_str(&format!(" (run {}) · Enter opens it", r.index));
    }
    let style = if cell == MapCell::Diverged {
        t.alarm()
    } else {
        Style::new()
    };
    buf.set_stringn(x, y, &s, w as usize, style);
}

/// The sorted distribution of a sweep without a grid: legend, the runs as bars by rank with
/// the scale's ends beside them, the percent labels, and the readout of the cursor's run.
fn render_distribution(
    table: &SweepTable,
    state: &MapState,
    t: &Theme,
    inner: Rect,
    buf: &mut Buffer,
) {
    let sorted = state.sorted(table);
    let n = sorted.len();
    let scale = value_scale(sorted.iter().map(|(c, _)| c), state.log);
    let unit = shown_unit(state);
    legend(scale, unit, t, inner.x, inner.y + 1, inner.width, buf);
    buf.set_stringn(
        inner.x,
        inner.y + 2,
        format!("sorted distribution of {n} runs ↑ value"),
        inner.width as usize,
        t.strong(),
    );
    let lw = 9u16;
    let plot = Rect {
        x: inner.x + lw,
        y: inner.y + 3,
        width: inner.width.saturating_sub(lw),
        height: inner.height.saturating_sub(3 + 3),
    };
    if plot.height == 0 || plot.width == 0 || n == 0 {
        return;
    }
    if let Some(s) = scale {
        buf.set_string(
            inner.x,
            plot.y,
            format!("{:>8}", crate::fmt::short(s.hi)),
            t.faint(),
        );
        buf.set_string(
            inner.x,
            plot.y + plot.height - 1,
            format!("{:>8}", crate::fmt::short(s.lo)),
            t.faint(),
        );
    }
    let cells: Vec<MapCell> = sorted.iter().map(|(c, _)| *c).collect();
    bars(t, &cells, scale, state.cursor.0, plot, buf);
    // Percent labels.
    let xl = plot.y + plot.height;
    let right = plot.right();
    buf.set_string(plot.x, xl, "0 %", t.faint());
    let mid = plot.x + (right - plot.x) / 2;
    buf.set_string(mid.saturating_sub(2), xl, "50 %", t.faint());
    buf.set_string(right.saturating_sub(5), xl, "100 %", t.faint());
    buf.set_stringn(
        plot.x,
        xl + 1,
        "rank of the run, smallest value first →",
        plot.width as usize,
        t.strong(),
    );
    let rank = state.cursor.0.min(n - 1);
    let (cell, row) = sorted[rank];
    let vals: Vec<String> = table
        .columns
        .keys
        .iter()
        .zip(&row.values)
        .map(|(k, v)| format!("{k} = {}", crate::fmt::short(*v)))
        .collect();
    let where_ = format!(
        "rank {} of {n} ({:.0} %), {}",
        rank + 1,
        100.0 * rank as f64 / (n - 1).max(1) as f64,
        vals.join(", ")
    );
    let (x, y, w) = (inner.x, xl + 2, inner.width);
    let cell = (cell, state.below_claim(cell));
    readout(&where_, cell, Some(row), unit, t, x, y, w, buf);
}

/// The runs' bars in `plot`, smallest value first, their heights in eighths of a row, the
/// column of the run at `cursor` (its rank) reversed. Column c shows the run at rank c·n/cols:
/// a run has one column or more when they fit, and a column stands for n/cols runs when they
/// do not.
fn bars(
    t: &Theme,
    sorted: &[MapCell],
    scale: Option<Scale>,
    cursor: usize,
    plot: Rect,
    buf: &mut Buffer,
) {
    let n = sorted.len();
    let cols = plot.width as usize;
    let rank_of = |c: usize| (c * n / cols).min(n - 1);
    let cur_rank = (0..cols)
        .map(rank_of)
        .filter(|&r| r <= cursor)
        .max()
        .unwrap_or(0);
    let plot_h = plot.height;
    let eighths = f64::from(plot_h) * 8.0;
    for c in 0..cols {
        let cell = sorted[rank_of(c)];
        let x0 = plot.x + c as u16;
        let (height, glyph_style) = match (cell, scale) {
            (MapCell::Value(v), Some(s)) => {
                let u = s.at(v);
                (
                    ((u * (eighths - 8.0)) as u16 + 8).min(eighths as u16),
                    heat(t, u).1,
                )
            }
            (MapCell::Value(_), None) => (8, Style::new()),
            (MapCell::Diverged, _) => (eighths as u16, t.alarm()),
            (MapCell::Missing, _) => (0, t.faint()),
        };
        for r in 0..plot_h {
            let from_bottom = plot_h - 1 - r;
            let fill = height.saturating_sub(from_bottom * 8).min(8);
            let ch = match cell {
                MapCell::Diverged => '✗',
                _ if fill == 0 => ' ',
                _ => RAMP[(fill - 1) as usize],
            };
            // Smooth palettes colour the background; draw bars as glyphs in their colour.
            let style = match glyph_style.bg {
                Some(bg) if fill > 0 => Style::new().fg(bg),
                _ if fill > 0 || cell == MapCell::Diverged => glyph_style,
                _ => Style::new(),
            };
            let style = if rank_of(c) == cur_rank {
                style.add_modifier(ratatui::style::Modifier::REVERSED)
            } else {
                style
            };
            buf[(x0, plot.y + r)].set_char(ch).set_style(style);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_numbers() {
        assert_eq!(crate::fmt::short(150.0), "150");
        assert_eq!(crate::fmt::short(0.25), "0.25");
        assert_eq!(crate::fmt::short(1.2345e-4), "1.23e-4");
        assert_eq!(crate::fmt::short(f64::INFINITY), "∞");
        assert_eq!(crate::fmt::short(0.0), "0");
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

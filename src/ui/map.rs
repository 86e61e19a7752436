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
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Widget};

use super::theme::{RAMP, Theme};
use crate::app::map::{MapState, Shown};
use crate::schema::Key;
use crate::sweep::rows::Row;
use crate::sweep::table::MapCell;
use crate::sweep::table::SweepTable;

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
    let low = format!("{} ", crate::fmt::short(s.lo));
    buf.set_stringn(x, y, &low, (end - x) as usize, Style::new());
    x += low.chars().count() as u16;
    let steps = 8u16.min(end.saturating_sub(x + 12));
    for k in 0..steps {
        let (ch, st) = heat(t, (f64::from(k) + 0.5) / f64::from(steps));
        buf[(x + k, y)].set_char(ch).set_style(st);
    }
    x += steps;
    let high = format!(" {} {unit}", crate::fmt::short(s.hi));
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
            MapCell::Value(v) => Some(*v),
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
        Some(v) => v.values.iter().map(|&x| crate::fmt::short(x)).collect(),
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
                (MapCell::Value(v), Some(s)) => heat(t, s.at(v)),
                (MapCell::Value(_), None) => (RAMP[0], Style::new()),
                (MapCell::Diverged, _) => ('✗', t.alarm()),
                (MapCell::Missing, _) => ('·', t.faint()),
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
    let xlabels: Vec<String> = xa.values.iter().map(|&v| crate::fmt::short(v)).collect();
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
        .unwrap_or((MapCell::Missing, None));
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
    readout(&where_, cell, row, unit, t, inner.x, ry, inner.width, buf);
}

#[allow(clippy::too_many_arguments)]
fn readout(
    where_: &str,
    cell: MapCell,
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
            MapCell::Value(v) => Some(*v),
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
        buf.set_string(
            inner.x,
            top,
            format!("{:>8}", crate::fmt::short(s.hi)),
            t.faint(),
        );
        buf.set_string(
            inner.x,
            top + plot_h - 1,
            format!("{:>8}", crate::fmt::short(s.lo)),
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
        for dx in 0..cw {
            for r in 0..plot_h {
                let from_bottom = plot_h - 1 - r;
                let fill = height.saturating_sub(from_bottom * 8).min(8);
                let y = top + r;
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
        .map(|(k, v)| format!("{k} = {}", crate::fmt::short(*v)))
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

//! The pinned reference run as the workbench draws it: its error traces behind the live ones,
//! dim, as dots (so they differ from the live lines by glyph in every colour mode, and by
//! intensity where there is no colour), labelled `ref`; and the measures panel with `ref` and
//! `Δ %` beside each live value, in the widest of its layouts that fits.

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Cell, Chart, Dataset, GraphType, Paragraph, Row, Table, Widget};
use unicode_width::UnicodeWidthStr;

use super::theme::ColorMode;
use super::{View, block, fit};
use crate::report::table::{MeasureTable, in_paper_units, paper_unit_label};
use crate::sim::ControllerKind;
use crate::sim::metrics::Measure;

/// The label on a chart with reference traces.
pub const LABEL: &str = "• ref";

/// Reused point buffers of the reference's traces: per joint, one per controller kind.
#[derive(Default)]
pub struct RefCache {
    pts: [Vec<Vec<(f64, f64)>>; 2],
}

fn slot(kind: ControllerKind) -> usize {
    ControllerKind::ALL
        .iter()
        .position(|&k| k == kind)
        .unwrap_or(0)
}

/// The style of `kind`'s reference trace: its colour dimmed, or dim alone without colours.
pub fn style(view: &View, kind: ControllerKind) -> Style {
    let t = view.theme;
    match t.mode {
        ColorMode::Mono => t.faint(),
        _ => t.series(kind).add_modifier(Modifier::DIM),
    }
}

/// Fills the reference's points of joint `j` (log10 |e| when `log`) in the plot window for
/// every shown controller it has, and returns their y ranges.
pub fn fill(
    view: &View,
    cache: &mut RefCache,
    j: usize,
    log: bool,
) -> Vec<(ControllerKind, (f64, f64))> {
    let Some(r) = view.app.reference() else {
        return Vec::new();
    };
    let bufs = &mut cache.pts[j];
    if bufs.len() < ControllerKind::ALL.len() {
        bufs.resize_with(ControllerKind::ALL.len(), Vec::new);
    }
    let (t0, t1) = view.window;
    let mut out = Vec::new();
    for &k in view.shown.iter().filter(|&&k| r.has(k)) {
        let b = &mut bufs[slot(k)];
        b.clear();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (t, e) in r.between(k, j, t0, t1) {
            let y = if log { e.abs().log10() } else { e };
            if y.is_finite() {
                b.push((t, y));
                lo = lo.min(y);
                hi = hi.max(y);
            }
        }
        if lo <= hi {
            out.push((k, (lo, hi)));
        }
    }
    out
}

/// The reference's filled points of joint `j` for each of `kinds` it has.
pub fn series<'c>(
    view: &View,
    cache: &'c RefCache,
    j: usize,
    kinds: &[ControllerKind],
) -> Vec<(ControllerKind, &'c [(f64, f64)])> {
    let Some(r) = view.app.reference() else {
        return Vec::new();
    };
    kinds
        .iter()
        .filter(|&&k| r.has(k))
        .filter_map(|&k| Some((k, cache.pts[j].get(slot(k))?.as_slice())))
        .collect()
}

/// Draws the reference's traces `refs` behind what `plot` already holds (the live chart on
/// x in `x`, y in `y`, its y labels `labels`): rendered as dots on a scratch buffer with the
/// same axes, then copied into the cells the live chart left blank, dim (the canvas paints
/// colours only, so the style is set here).
pub fn behind(
    view: &View,
    refs: &[(ControllerKind, &[(f64, f64)])],
    (x, y): ((f64, f64), (f64, f64)),
    labels: Vec<String>,
    plot: Rect,
    buf: &mut Buffer,
) {
    if refs.is_empty() || plot.is_empty() {
        return;
    }
    let mut scratch = Buffer::empty(plot);
    let datasets = refs
        .iter()
        .rev()
        .map(|&(k, pts)| {
            Dataset::default()
                .marker(Marker::Dot)
                .graph_type(GraphType::Scatter)
                .style(style(view, k))
                .data(pts)
        })
        .collect();
    Chart::new(datasets)
        .x_axis(Axis::default().bounds([x.0, x.1]))
        .y_axis(Axis::default().bounds([y.0, y.1]).labels(labels))
        .legend_position(None)
        .render(plot, &mut scratch);
    let dim = style(view, refs[0].0);
    for cy in plot.top()..plot.bottom() {
        for cx in plot.left()..plot.right() {
            let s = &scratch[(cx, cy)];
            let c = &mut buf[(cx, cy)];
            if s.symbol() != DOT || c.symbol() != " " {
                continue;
            }
            let fg = s.fg;
            c.set_symbol(DOT).set_style(dim);
            if view.theme.mode != ColorMode::Mono {
                c.fg = fg;
            }
        }
    }
}

/// The glyph of a reference point.
const DOT: &str = "•";

/// `• ref` at the top right of `plot`, when it has reference traces and room.
pub fn label(view: &View, plot: Rect, buf: &mut Buffer) {
    let w = LABEL.width() as u16;
    if plot.width > w + 12 && plot.height > 0 {
        buf.set_stringn(
            plot.right() - w,
            plot.y,
            LABEL,
            w as usize,
            view.theme.faint().add_modifier(Modifier::DIM),
        );
    }
}

/// Where the reference's values go.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Cols {
    /// In a column of their own beside the live values of the first `n` measures (5: all, the
    /// clamp count last); the others show live and Δ % only.
    Beside(usize),
    /// In a row of their own under each live row; Δ % beside the live values.
    Below,
}

/// One joint of one controller as text: per measure (and the clamp count) its live value, the
/// reference's and Δ %.
struct RefRow {
    kind: ControllerKind,
    joint: usize,
    cells: [[String; 3]; 5],
    diverged: bool,
}

/// Δ % of `live` against `reference`: `+8.6%`, `-41%`, `+2e4%`; `n/a` against 0.
fn delta(live: f64, reference: f64) -> String {
    if !(live.is_finite() && reference.is_finite()) {
        return "n/a".into();
    }
    if reference == 0.0 {
        return if live == 0.0 {
            "0%".into()
        } else {
            "n/a".into()
        };
    }
    let d = 100.0 * (live - reference) / reference.abs();
    if d.abs() < 9.95 {
        format!("{d:+.1}%")
    } else if d.abs() < 9999.5 {
        format!("{d:+.0}%")
    } else {
        format!("{d:+.0e}%")
    }
}

/// The rows: the live table's values beside the reference's.
fn rows(view: &View) -> Vec<RefRow> {
    let lab = view.app.lab();
    let r = view.app.reference();
    let table = MeasureTable::live(lab, |k, j| view.is_settling(k, j));
    let mut out = Vec::new();
    for c in &table.controllers {
        for (joint, row) in c.joints.iter().enumerate() {
            let rm = r.and_then(|r| r.measures.get(c.kind)).map(|m| m[joint]);
            let rc = r.and_then(|r| r.clamped.get(c.kind)).map(|m| m[joint]);
            let cell = |i: usize| -> [String; 3] {
                let Some(&m) = Measure::ALL.get(i) else {
                    let live = row.clamped as f64;
                    return match rc {
                        Some(n) => [
                            row.clamped.to_string(),
                            n.to_string(),
                            delta(live, n as f64),
                        ],
                        None => [row.clamped.to_string(), "–".into(), "–".into()],
                    };
                };
                let waiting = row.settling && matches!(m, Measure::Msse | Measure::Ts);
                let live = row.value(m);
                let refv = rm.and_then(|x| m.of(&x));
                let text = |v: Option<f64>| v.map_or("n/a".into(), |x| in_paper_units(m, x));
                let d = match (live, refv) {
                    _ if waiting => "…".into(),
                    (Some(a), Some(b)) => delta(a, b),
                    _ => "n/a".into(),
                };
                let live = if waiting && live.is_some() {
                    "…".into()
                } else {
                    text(live)
                };
                let refv = if rm.is_none() {
                    "–".into()
                } else {
                    text(refv)
                };
                [live, refv, d]
            };
            out.push(RefRow {
                kind: c.kind,
                joint,
                cells: std::array::from_fn(cell),
                diverged: c.diverged(),
            });
        }
    }
    out
}

/// The headings of measure `c`'s three columns.
fn heads(c: usize, long: bool) -> [String; 3] {
    let live = match Measure::ALL.get(c) {
        Some(&m) if long => format!("{} {}", m.name(), paper_unit_label(m).replace(' ', "")),
        Some(&m) => m.name().to_string(),
        None => "clamp".to_string(),
    };
    [live, "ref".into(), "Δ %".into()]
}

/// A layout: where the reference goes, long names and headings or short ones, and the widths
/// that gives.
struct RefLayout {
    cols: Cols,
    long: bool,
    names: usize,
    /// Per measure, its three columns' widths (0: not shown).
    widths: [[usize; 3]; 5],
}

impl RefLayout {
    fn of(cols: Cols, long: bool, rows: &[RefRow]) -> RefLayout {
        let name = |k: ControllerKind| if long { k.label() } else { k.short() };
        let label = if cols == Cols::Below { 5 } else { 0 };
        let names = rows
            .iter()
            .map(|r| name(r.kind).width())
            .fold(label, usize::max);
        let widths = std::array::from_fn(|c| {
            let h = heads(c, long);
            std::array::from_fn(|i| {
                if !shows(cols, c, i) {
                    return 0;
                }
                let below = |r: &RefRow| match cols {
                    Cols::Below if i == 0 => r.cells[c][1].width(),
                    _ => 0,
                };
                rows.iter()
                    .map(|r| r.cells[c][i].width().max(below(r)))
                    .fold(h[i].width(), usize::max)
            })
        });
        RefLayout {
            cols,
            long,
            names,
            widths,
        }
    }

    /// The columns' widths in order: names, joint, then each shown value column.
    fn columns(&self) -> Vec<usize> {
        let mut w = vec![self.names, 1];
        w.extend(self.widths.iter().flatten().copied().filter(|&x| x > 0));
        w
    }

    fn width(&self) -> usize {
        self.columns().iter().map(|c| c + 1).sum::<usize>() - 1
    }

    fn lines(&self, rows: usize) -> usize {
        match self.cols {
            Cols::Below => 2 * rows,
            Cols::Beside(_) => rows,
        }
    }

    /// True when some reference value has no column.
    fn partial(&self) -> bool {
        self.cols != Cols::Below && self.cols != Cols::Beside(5)
    }
}

/// True when measure `c`'s column `i` (live, ref, Δ %) is drawn.
fn shows(cols: Cols, c: usize, i: usize) -> bool {
    match cols {
        Cols::Beside(n) => i != 1 || c < n,
        Cols::Below => i != 1,
    }
}

/// The widest layout that fits `w × h` (the header counted), else the narrowest: every
/// reference value beside its live one, else under it, else beside as many measures as fit.
fn choose(rows: &[RefRow], w: usize, h: usize) -> RefLayout {
    const CHOICES: [(Cols, bool); 9] = [
        (Cols::Beside(5), true),
        (Cols::Beside(5), false),
        (Cols::Below, true),
        (Cols::Below, false),
        (Cols::Beside(4), false),
        (Cols::Beside(3), false),
        (Cols::Beside(2), false),
        (Cols::Beside(1), false),
        (Cols::Beside(0), false),
    ];
    CHOICES
        .into_iter()
        .map(|(c, long)| RefLayout::of(c, long, rows))
        .find(|s| s.width() <= w && s.lines(rows.len()) < h)
        .unwrap_or_else(|| RefLayout::of(Cols::Beside(0), false, rows))
}

/// The measures panel with a reference pinned: live, ref and Δ % per cell.
pub fn metrics(view: &View, focused: bool, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let title = Line::from(vec![
        Span::styled("Measures so far", t.strong()),
        Span::styled(" live · ref · Δ % ", t.faint()),
    ]);
    let b = block(view, title, focused);
    let inner = b.inner(area);
    b.render(area, buf);
    let (w, h) = (usize::from(inner.width), usize::from(inner.height));
    if h == 0 || w == 0 {
        return;
    }
    let rows = rows(view);
    let shape = choose(&rows, w, h);
    let shown = draw(view, &rows, &shape, inner, buf);
    let notes = notes(view, &rows, &shape);
    // The notes one a line while there is room; the last line holds the rest.
    let room = h.saturating_sub(shown);
    let mut notes = notes;
    if room == 0 {
        notes.clear();
    } else if notes.len() > room {
        let rest = notes.split_off(room - 1).join(" · ");
        notes.push(rest);
    }
    let lines: Vec<Line> = notes
        .into_iter()
        .map(|n| fit::fit(vec![Span::styled(n, t.faint())], w, t.faint()))
        .collect();
    let below = Rect {
        y: inner.y + shown as u16,
        height: inner.height - shown as u16,
        ..inner
    };
    Paragraph::new(lines).render(below, buf);
}

/// What the notes under the table say.
fn notes(view: &View, rows: &[RefRow], shape: &RefLayout) -> Vec<String> {
    let mut notes = Vec::new();
    if let Some(r) = view.app.reference() {
        notes.push(format!("ref: {}", r.label));
    }
    if shape.partial() {
        notes.push("every ref value: z zooms".into());
    }
    if rows
        .iter()
        .any(|r| r.cells[0][0] == "…" || r.cells[3][0] == "…")
    {
        notes.push("… settling: msse, ts wait for a steady window".into());
    }
    if view.app.lab().scenario().paper.is_some() {
        notes.push("paper: n clears the ref".into());
    }
    notes
}

/// Draws the table (header first) at the top of `inner`; returns the rows it took.
fn draw(view: &View, rows: &[RefRow], shape: &RefLayout, inner: Rect, buf: &mut Buffer) -> usize {
    let t = view.theme;
    let widths = shape.columns();
    let shown = |c: usize, i: usize| shows(shape.cols, c, i);
    let mut header = vec![Cell::from(""), Cell::from("j")];
    for c in 0..5 {
        let h = heads(c, shape.long);
        for (_, text) in h.into_iter().enumerate().filter(|(i, _)| shown(c, *i)) {
            header.push(Cell::from(Line::from(text).right_aligned()));
        }
    }
    let mut lines: Vec<Row> = Vec::new();
    for r in rows {
        let name = match (r.joint, shape.long) {
            (0, true) => r.kind.label(),
            (0, false) => r.kind.short(),
            _ => "",
        };
        let mut cells = vec![Cell::from(name), Cell::from((r.joint + 1).to_string())];
        for c in 0..5 {
            for i in (0..3).filter(|&i| shown(c, i)) {
                let text = Line::from(r.cells[c][i].clone()).right_aligned();
                let cell = Cell::from(text);
                cells.push(if i == 1 { cell.style(t.faint()) } else { cell });
            }
        }
        let row_style = if r.diverged {
            t.faint()
        } else {
            t.series(r.kind)
        };
        lines.push(Row::new(cells).style(row_style));
        if shape.cols == Cols::Below {
            let mut cells = vec![Cell::from("  ref"), Cell::from("")];
            for c in 0..5 {
                cells.push(Cell::from(
                    Line::from(r.cells[c][1].clone()).right_aligned(),
                ));
                cells.push(Cell::from(""));
            }
            lines.push(Row::new(cells).style(style(view, r.kind)));
        }
    }
    let total = lines.len() + 1;
    let fits = total.min(usize::from(inner.height));
    let area = Rect {
        width: (shape.width() as u16).min(inner.width),
        height: fits as u16,
        ..inner
    };
    let constraints = widths.iter().map(|&w| Constraint::Length(w as u16));
    Table::new(lines.into_iter().take(fits.saturating_sub(1)), constraints)
        .header(Row::new(header).style(t.faint()))
        .column_spacing(1)
        .render(area, buf);
    fits
}

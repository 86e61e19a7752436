//! The measures panel: the measures so far beside the paper's, in the paper's units, drawn as a
//! ratatui [`Table`] of the live [`MeasureTable`]. The columns size to their contents; when the
//! paper's values do not fit beside armlab's, they get a row of their own (or, short of rows,
//! are left out and the note says so); controller names shorten when narrow. The paper's
//! values are those of the run's own case ([`crate::preset::Case`]): when a key that counts was
//! changed from the preset (`--set`, tuning, a sweep cell), a controller's values are hidden
//! unless the case is still the paper's for it, and the note names the keys. The layout is
//! worked out as data ([`Picture`]), then drawn.

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Cell, Paragraph, Row, Table, Widget};
use unicode_width::UnicodeWidthStr;

use super::fit;
use super::{View, block};
use crate::report::table::{MeasureTable, in_paper_units, paper_unit_label};
use crate::sim::ControllerKind;
use crate::sim::metrics::Measure;

/// What ends the first row of a diverged controller, when there is room for it…
const DIVERGED_MARK: &str = " diverged";
/// …or, short of room, this.
const SHORT_MARK: &str = " ✗";
/// The name of a row of the paper's values under armlab's.
const PAPER_LABEL: &str = "  paper";

/// Where the paper's values go.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Paper {
    /// In brackets after armlab's, in the same cell.
    Inline,
    /// In a row of their own under armlab's.
    Below,
    /// Left out (the note says so).
    Hidden,
}

/// One way to lay the table out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Choice {
    paper: Paper,
    /// Controllers by their labels (`fuzzy + FNN`), else their short names (`FF`).
    long_names: bool,
    /// Headings with the units (`msse 1e-4rad`), else the measures' names.
    long_heads: bool,
}

/// The layouts tried, widest first; the last is taken when none fits. The units go last: the
/// values are in the paper's scaled units (msse in 1e-4 rad), which a heading without its unit
/// would leave unsaid, so every layout with them comes before the first without.
const CHOICES: [Choice; 9] = {
    const fn c(paper: Paper, long_names: bool, long_heads: bool) -> Choice {
        Choice {
            paper,
            long_names,
            long_heads,
        }
    }
    [
        c(Paper::Inline, true, true),
        c(Paper::Inline, false, true),
        c(Paper::Below, true, true),
        c(Paper::Below, false, true),
        c(Paper::Hidden, true, true),
        c(Paper::Hidden, false, true),
        c(Paper::Inline, false, false),
        c(Paper::Below, false, false),
        c(Paper::Hidden, false, false),
    ]
};

/// The heading of value column `c` (the four measures, then the clamp count).
fn head(c: usize, long: bool) -> String {
    match Measure::ALL.get(c) {
        Some(&m) if long => format!("{} {}", m.name(), paper_unit_label(m).replace(' ', "")),
        Some(&m) => m.name().to_string(),
        None => "clamp".to_string(),
    }
}

/// One joint of one controller: its five cells as text, armlab's (`…` while settling) and
/// the paper's.
struct PanelRow {
    kind: ControllerKind,
    joint: usize,
    live: [String; 5],
    paper: [Option<String>; 5],
    diverged: bool,
}

impl PanelRow {
    fn has_paper(&self) -> bool {
        self.paper.iter().any(Option::is_some)
    }
}

/// The table's rows, as text in the paper's units.
fn panel_rows(table: &MeasureTable) -> Vec<PanelRow> {
    let mut rows = Vec::with_capacity(2 * table.controllers.len());
    for c in &table.controllers {
        for (joint, row) in c.joints.iter().enumerate() {
            let live = |i: usize| match Measure::ALL.get(i) {
                Some(&m) => match row.value(m) {
                    Some(_) if row.settling && matches!(m, Measure::Msse | Measure::Ts) => {
                        "…".to_string()
                    }
                    Some(x) => in_paper_units(m, x),
                    None => "n/a".into(),
                },
                None => row.clamped.to_string(),
            };
            let paper = |i: usize| {
                let m = *Measure::ALL.get(i)?;
                row.paper(m).map(|x| in_paper_units(m, x))
            };
            rows.push(PanelRow {
                kind: c.kind,
                joint,
                live: std::array::from_fn(live),
                paper: std::array::from_fn(paper),
                diverged: c.diverged(),
            });
        }
    }
    rows
}

/// A layout with the widths it gives: the names' column and the five value columns.
struct ColumnWidths {
    choice: Choice,
    names: usize,
    cols: [usize; 5],
}

impl ColumnWidths {
    fn of(choice: Choice, rows: &[PanelRow], kinds: &[ControllerKind]) -> ColumnWidths {
        let name = |k: &ControllerKind| {
            if choice.long_names {
                k.label()
            } else {
                k.short()
            }
        };
        let names = kinds.iter().map(|k| name(k).width()).max().unwrap_or(2);
        let cols = std::array::from_fn(|c| {
            let cells = rows.iter().map(|r| {
                let live = r.live[c].width();
                match (&r.paper[c], choice.paper) {
                    (Some(p), Paper::Inline) => live + p.width() + 3,
                    (Some(p), _) => live.max(p.width()),
                    (None, _) => live,
                }
            });
            let head = head(c, choice.long_heads).width();
            cells.max().unwrap_or(0).max(head)
        });
        ColumnWidths {
            choice,
            names,
            cols,
        }
    }

    /// The width of a row's text: the names, the joint, the value columns a space apart.
    fn width(&self) -> usize {
        self.names + 2 + self.cols.iter().map(|c| c + 1).sum::<usize>()
    }

    /// Every column's width: names, joint, values.
    fn widths(&self) -> Vec<usize> {
        let mut w = vec![self.names, 1];
        w.extend(self.cols);
        w
    }
}

/// The widest layout that fits `w × h`, else the narrowest. A diverged controller's first row
/// ends with a mark, which the width must hold too.
fn choose(rows: &[PanelRow], kinds: &[ControllerKind], w: usize, h: usize) -> ColumnWidths {
    let any_paper = rows.iter().any(PanelRow::has_paper);
    let mark = if rows.iter().any(|r| r.diverged) {
        DIVERGED_MARK.width()
    } else {
        0
    };
    CHOICES
        .into_iter()
        .filter(|c| c.paper == Paper::Hidden || any_paper)
        .map(|c| ColumnWidths::of(c, rows, kinds))
        .find(|s| {
            let per_row = if s.choice.paper == Paper::Below { 2 } else { 1 };
            s.width() + mark <= w && rows.len() * per_row + 2 <= h
        })
        .unwrap_or_else(|| ColumnWidths::of(CHOICES[CHOICES.len() - 1], rows, kinds))
}

/// A line of the table under its header: armlab's row of a joint, or the paper's under it.
enum TableLine<'r> {
    Live(&'r PanelRow),
    Paper(&'r PanelRow),
}

/// The panel laid out: the table's shape and lines, how many of them show (the header
/// counted), how many are left out, and the notes under it.
struct Picture<'r> {
    shape: ColumnWidths,
    lines: Vec<TableLine<'r>>,
    shown: usize,
    more: Option<usize>,
    notes: Vec<String>,
}

/// Lays the panel out in `w × h`.
fn picture<'r>(view: &View, rows: &'r [PanelRow], w: usize, h: usize) -> Picture<'r> {
    let kinds: Vec<ControllerKind> = view.app.lab().kinds().collect();
    let shape = choose(rows, &kinds, w, h);
    let mut lines = Vec::with_capacity(2 * rows.len());
    for r in rows {
        lines.push(TableLine::Live(r));
        if shape.choice.paper == Paper::Below && r.has_paper() {
            lines.push(TableLine::Paper(r));
        }
    }
    // The header and the lines; short of rows, the last row says how many are left out.
    let total = lines.len() + 1;
    let (shown, more) = if total > h {
        (h - 1, Some(total - (h - 1)))
    } else {
        (total, None)
    };
    let notes = notes(view, rows, shape.choice.paper);
    // The notes, one a line when there is room, else together on the last line.
    let room = h.saturating_sub(total);
    let notes = if room >= notes.len() {
        notes
    } else if room > 0 {
        vec![notes.join(" · ")]
    } else {
        Vec::new()
    };
    Picture {
        shape,
        lines,
        shown,
        more,
        notes,
    }
}

/// What the notes under the table say: settling, and whose values the brackets hold (the
/// paper's rows of this run's own case, [`crate::preset::Case`]).
fn notes(view: &View, rows: &[PanelRow], paper: Paper) -> Vec<String> {
    let lab = view.app.lab();
    let scn = lab.scenario();
    let case = view.app.case();
    let mut notes = Vec::new();
    if rows.iter().any(|r| r.live[0] == "…" || r.live[3] == "…") {
        notes.push("… settling: msse, ts wait for a steady window".to_string());
    }
    let table = |t: Option<u32>| t.map(|n| n.to_string()).unwrap_or("-".into());
    if let Some(p) = scn
        .paper
        .as_ref()
        .filter(|_| rows.iter().any(PanelRow::has_paper))
    {
        let mut note = match paper {
            Paper::Hidden => format!(
                "paper: Table {} (its values need a wider panel)",
                table(p.table)
            ),
            _ => format!("paper: Table {} in ( )", table(p.table)),
        };
        let without: Vec<&str> = ControllerKind::PAPER
            .iter()
            .filter(|&&k| lab.has(k) && p.rows.get(k).is_none())
            .map(|k| k.short())
            .collect();
        if !without.is_empty() {
            note.push_str(&format!(", none for {} (keys changed)", without.join(", ")));
        }
        notes.push(note);
    } else if !case.unchanged() {
        notes.push(format!(
            "paper hidden: {} is not the paper's case",
            case.summary()
        ));
    } else {
        notes.push("no paper values for this preset".into());
    }
    notes
}

/// The measures panel.
pub fn metrics(view: &View, focused: bool, area: Rect, buf: &mut Buffer) {
    if view.app.reference().is_some() {
        return super::reference::metrics(view, focused, area, buf);
    }
    let t = view.theme;
    let title = Line::from(vec![
        Span::styled("Measures so far", t.strong()),
        Span::styled(" live (paper) ", t.faint()),
    ]);
    let b = block(view, title, focused);
    let inner = b.inner(area);
    b.render(area, buf);
    if inner.height == 0 || inner.width == 0 {
        return;
    }
    let table = MeasureTable::live(view.app.lab(), |k, j| view.is_settling(k, j));
    let rows = panel_rows(&table);
    let (w, h) = (usize::from(inner.width), usize::from(inner.height));
    let pic = picture(view, &rows, w, h);
    draw_table(view, &pic, inner, buf);
    let mut tail = Vec::new();
    if let Some(more) = pic.more {
        tail.push(Line::from(Span::styled(
            format!("+{more} more (z zooms)"),
            t.faint(),
        )));
    }
    for n in pic.notes {
        tail.push(fit::fit(vec![Span::styled(n, t.faint())], w, t.faint()));
    }
    let below = Rect {
        y: inner.y + pic.shown as u16,
        height: inner.height - pic.shown as u16,
        ..inner
    };
    Paragraph::new(tail).render(below, buf);
}

/// The columns' widths within `w`: those that fit whole, then the one the edge cuts.
fn visible_widths(widths: &[usize], w: usize) -> Vec<u16> {
    let mut out = Vec::with_capacity(widths.len());
    let mut end = 0;
    for (i, &c) in widths.iter().enumerate() {
        let start = if i == 0 { 0 } else { end + 1 };
        if start >= w {
            break;
        }
        let shown = c.min(w - start);
        out.push(shown as u16);
        end = start + shown;
    }
    out
}

/// The value cells of a row, right-aligned in their columns; one the panel's edge cuts shows
/// its left part, as the padded text reads.
fn value_cells<'a>(cells: [String; 5], shape: &ColumnWidths, shown: &[u16]) -> Vec<Cell<'a>> {
    let mut out = Vec::with_capacity(5);
    for (c, text) in cells.into_iter().enumerate() {
        let width = shape.cols[c];
        out.push(match shown.get(c + 2) {
            Some(&s) if usize::from(s) >= width => Cell::from(Line::from(text).right_aligned()),
            _ => Cell::from(format!("{text:>width$}")),
        });
    }
    out
}

/// Draws the table's shown lines (its header first) at the top of `inner`.
fn draw_table(view: &View, pic: &Picture, inner: Rect, buf: &mut Buffer) {
    if pic.shown == 0 {
        return;
    }
    let t = view.theme;
    let shape = &pic.shape;
    let shown = visible_widths(&shape.widths(), usize::from(inner.width));
    let text_w = shape.width() as u16;
    let mut header = vec![Cell::from(""), Cell::from("j")];
    let heads = std::array::from_fn(|c| head(c, shape.choice.long_heads));
    header.extend(value_cells(heads, shape, &shown));
    let rows = pic.lines.iter().take(pic.shown - 1).map(|line| match line {
        TableLine::Live(r) => {
            let name = match (r.joint, shape.choice.long_names) {
                (0, true) => r.kind.label(),
                (0, false) => r.kind.short(),
                _ => "",
            };
            let cells = std::array::from_fn(|c| match (&r.paper[c], shape.choice.paper) {
                (Some(p), Paper::Inline) => format!("{} ({p})", r.live[c]),
                _ => r.live[c].clone(),
            });
            let mut row = vec![Cell::from(name), Cell::from((r.joint + 1).to_string())];
            row.extend(value_cells(cells, shape, &shown));
            let style = if r.diverged {
                t.faint()
            } else {
                t.series(r.kind)
            };
            Row::new(row).style(style)
        }
        TableLine::Paper(r) => paper_row(r, shape, &shown).style(t.faint()),
    });
    let area = Rect {
        width: text_w.min(inner.width),
        height: pic.shown as u16,
        ..inner
    };
    Table::new(rows, shown.iter().map(|&w| Constraint::Length(w)))
        .header(Row::new(header).style(t.faint()))
        .column_spacing(1)
        .render(area, buf);
    draw_marks(view, pic, inner, text_w, buf);
}

/// True when the label `  paper` is wider than the names' column.
fn shifted(shape: &ColumnWidths) -> bool {
    shape.names < PAPER_LABEL.width()
}

/// The paper's row as one text: its label padded to the names' column, then its values.
fn paper_text(r: &PanelRow, shape: &ColumnWidths) -> String {
    let mut text = format!("{PAPER_LABEL:<w$}  ", w = shape.names);
    for (c, v) in r.paper.iter().enumerate() {
        text.push_str(&format!(
            " {:>w$}",
            v.as_deref().unwrap_or(""),
            w = shape.cols[c]
        ));
    }
    text
}

/// The row of the paper's values under armlab's. Where the controllers' names are narrower
/// than the label `  paper`, the label pushes the values to the right of their columns, as the
/// panel has always drawn them: one cell across the table (and what passes its right edge
/// drawn after it, [`draw_marks`]).
fn paper_row<'a>(r: &PanelRow, shape: &ColumnWidths, shown: &[u16]) -> Row<'a> {
    if shifted(shape) {
        return Row::new([Cell::from(paper_text(r, shape)).column_span(shown.len() as u16)]);
    }
    let cells = std::array::from_fn(|c| r.paper[c].clone().unwrap_or_default());
    let mut row = vec![Cell::from(PAPER_LABEL), Cell::from("")];
    row.extend(value_cells(cells, shape, shown));
    Row::new(row)
}

/// After the table: the diverged marks at the ends of the rows, and what a shifted paper row
/// draws past the table's edge.
fn draw_marks(view: &View, pic: &Picture, inner: Rect, text_w: u16, buf: &mut Buffer) {
    let t = view.theme;
    let room = inner.width.saturating_sub(text_w);
    for (i, line) in pic.lines.iter().take(pic.shown - 1).enumerate() {
        let at = Rect {
            x: inner.x + text_w,
            y: inner.y + 1 + i as u16,
            width: room,
            height: 1,
        };
        match line {
            TableLine::Live(r) if r.diverged && r.joint == 0 => {
                // Whole, or the short mark where even the narrowest layout leaves no room.
                let m = if usize::from(room) >= DIVERGED_MARK.width() {
                    DIVERGED_MARK
                } else {
                    SHORT_MARK
                };
                if usize::from(room) >= m.width() {
                    buf.set_span(at.x, at.y, &Span::styled(m, t.alarm()), room);
                }
            }
            TableLine::Paper(r) if shifted(&pic.shape) && room > 0 => {
                Paragraph::new(Span::styled(paper_text(r, &pic.shape), t.faint()))
                    .scroll((0, text_w))
                    .render(at, buf);
            }
            _ => {}
        }
    }
}

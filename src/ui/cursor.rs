//! The plots' time cursor as the workbench draws it: a vertical line on every time chart of the
//! errors column (in the marker style, bold where there is no colour), and a readout under the
//! charts: the cursor's time, then each shown controller's e per joint at it, with Δ against the
//! reference when one is pinned, and τ per joint when the width allows.

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Paragraph, Widget};

use super::plots::legend;
use super::{View, fit};
use crate::app::CursorAt;
use crate::fmt::{compact_signed, sci_signed};

/// Takes the readout's rows off the bottom of `area` and draws it there, when the cursor is on;
/// returns what is left for the charts.
pub fn reserve(view: &View, area: Rect, buf: &mut Buffer) -> Rect {
    let Some(at) = view.app.cursor_at() else {
        return area;
    };
    let rows = view.shown.len() as u16 + 1;
    if area.height < rows + 6 {
        return area;
    }
    let [rest, readout_area] =
        Layout::vertical([Constraint::Min(0), Constraint::Length(rows)]).areas(area);
    readout(view, &at, readout_area, buf);
    rest
}

/// The readout: a titled rule with the time, then a line per shown controller.
fn readout(view: &View, at: &CursorAt, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let (t0, t1) = view.window;
    let side = if at.t_s < t0 {
        " ◀ left of the window"
    } else if at.t_s > t1 {
        " ▶ right of the window"
    } else {
        ""
    };
    let near = if at.exact { "" } else { " (nearest sample)" };
    let title = Line::from(vec![
        Span::styled(
            format!(" cursor t = {:.3} s · k = {}{near}", at.t_s, at.k),
            t.marker_style(),
        ),
        Span::styled(format!("{side} · m/Esc off "), t.faint()),
    ]);
    let b = Block::default()
        .borders(Borders::TOP)
        .border_style(t.marker_style())
        .title(title);
    let inner = b.inner(area);
    b.render(area, buf);
    let w = usize::from(inner.width);
    let lines: Vec<Line> = view
        .shown
        .iter()
        .map(|&k| {
            let groups = values(view, at, k);
            let wide: Vec<Span> = groups.iter().flatten().cloned().collect();
            let total: usize = wide.iter().map(Span::width).sum();
            if total <= w {
                Line::from(wide)
            } else {
                // τ goes first, then what the edge cuts, marked.
                let narrow: Vec<Span> = groups[..3].iter().flatten().cloned().collect();
                fit::fit(narrow, w, t.faint())
            }
        })
        .collect();
    Paragraph::new(lines).render(inner, buf);
}

/// `kind`'s spans at the cursor, in groups: its legend, e1 (with Δ), e2 (with Δ), τ.
fn values<'a>(view: &View, at: &CursorAt, kind: crate::sim::ControllerKind) -> [Vec<Span<'a>>; 4] {
    let t = view.theme;
    let v = at.values.get(kind);
    let r = at.reference.get(kind);
    let e = |j: usize| {
        let now = v.map_or(f64::NAN, |v| v.e[j]);
        let mut s = vec![Span::raw(format!("  e{} {}", j + 1, sci_signed(now)))];
        if let Some(r) = r {
            s.push(Span::styled(
                format!(" Δ {}", sci_signed(now - r[j])),
                t.faint(),
            ));
        }
        s
    };
    let tau = v.map_or([f64::NAN; 2], |v| v.tau);
    [
        vec![legend(view, kind, kind.short().into())],
        e(0),
        e(1),
        vec![Span::raw(format!(
            "  τ1 {} τ2 {}",
            compact_signed(tau[0]),
            compact_signed(tau[1])
        ))],
    ]
}

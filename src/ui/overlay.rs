//! Overlays drawn over the frame: the help (generated from the keymap), the preset picker, and
//! the notice shown when the terminal is too small.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Clear, Paragraph, Widget};

use super::{MIN_SIZE, View};
use crate::app::PickerEntry;
use crate::app::keymap::{KEYMAP, keys_label};

/// A rectangle of at most `w × h` centred in `area`.
pub fn centred(area: Rect, w: u16, h: u16) -> Rect {
    let w = w.min(area.width);
    let h = h.min(area.height);
    Rect {
        x: area.x + (area.width - w) / 2,
        y: area.y + (area.height - h) / 2,
        width: w,
        height: h,
    }
}

/// "terminal too small", centred.
pub fn too_small(area: Rect, buf: &mut Buffer) {
    let msg = format!(
        "terminal too small (need {}×{}, have {}×{})",
        MIN_SIZE.0, MIN_SIZE.1, area.width, area.height
    );
    let w = (msg.chars().count() as u16).min(area.width);
    let rows = if area.width == 0 {
        1
    } else {
        (msg.chars().count() as u16).div_ceil(area.width.max(1))
    };
    let r = centred(area, w, rows.max(1));
    Paragraph::new(msg)
        .wrap(ratatui::widgets::Wrap { trim: true })
        .render(r, buf);
}

/// The help overlay: one line per keymap binding.
pub fn help(view: &View, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let key_w = KEYMAP
        .iter()
        .map(|b| keys_label(b).chars().count())
        .max()
        .unwrap_or(0);
    let mut lines: Vec<Line> = KEYMAP
        .iter()
        .map(|b| {
            Line::from(vec![
                Span::styled(format!(" {:<key_w$}  ", keys_label(b)), t.strong()),
                Span::raw(b.help),
            ])
        })
        .collect();
    lines.push(Line::from(""));
    lines.push(Line::from(Span::styled(
        " FF = fuzzy + FNN, CT = computed torque. Esc or ? closes this help.",
        t.faint(),
    )));
    let w = lines.iter().map(Line::width).max().unwrap_or(0) as u16 + 3;
    let r = centred(area, w, lines.len() as u16 + 2);
    Clear.render(r, buf);
    Paragraph::new(lines)
        .block(
            Block::default()
                .borders(Borders::ALL)
                .border_style(t.focused())
                .title(Span::styled(" Keys ", t.strong())),
        )
        .render(r, buf);
}

/// The preset picker.
pub fn picker(view: &View, entries: &[PickerEntry], cursor: usize, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let w = entries
        .iter()
        .map(|e| e.label.chars().count())
        .max()
        .unwrap_or(20)
        .max(44) as u16
        + 6;
    let h = (entries.len() as u16 + 4).min(area.height.saturating_sub(2));
    let r = centred(area, w, h);
    Clear.render(r, buf);
    let b = Block::default()
        .borders(Borders::ALL)
        .border_style(t.focused())
        .title(Span::styled(" Open a preset ", t.strong()))
        .title_bottom(Span::styled(
            " ↑↓ choose · Enter open · Esc close ",
            t.faint(),
        ));
    let inner = b.inner(r);
    b.render(r, buf);
    let rows = inner.height as usize;
    if rows == 0 {
        return;
    }
    let first = if cursor >= rows { cursor + 1 - rows } else { 0 };
    for (row, (i, e)) in entries
        .iter()
        .enumerate()
        .skip(first)
        .take(rows)
        .enumerate()
    {
        let current = match &e.source {
            crate::app::PresetSource::Builtin(s) => *s == view.app.stem,
            crate::app::PresetSource::File(_) => false,
        };
        let text = format!(
            "{} {}{}",
            if i == cursor { "▸" } else { " " },
            e.label,
            if current { "  ← open now" } else { "" }
        );
        let style = if i == cursor {
            t.selected()
        } else {
            Style::new()
        };
        buf.set_stringn(
            inner.x,
            inner.y + row as u16,
            text,
            inner.width as usize,
            style,
        );
    }
}

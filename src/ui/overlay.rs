//! Overlays drawn over the frame: the help (generated from the keymap), the preset picker, and
//! the notice shown when the terminal is too small.

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Clear, Paragraph, Widget};
use unicode_width::UnicodeWidthStr;

use super::theme::Theme;
use super::{MIN_SIZE, View};
use crate::app::Mode;
use crate::app::keymap::{self, keys_label};
use crate::preset::{PresetEntry, Source};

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
    let w = (msg.width() as u16).min(area.width);
    let rows = if area.width == 0 {
        1
    } else {
        (msg.width() as u16).div_ceil(area.width.max(1))
    };
    let r = centred(area, w, rows.max(1));
    Paragraph::new(msg)
        .wrap(ratatui::widgets::Wrap { trim: true })
        .render(r, buf);
}

/// The legend of the short controller names that run, and how to close the help: the help's
/// closing line.
fn help_note(view: &View) -> String {
    let names: Vec<String> = view
        .app
        .lab()
        .kinds()
        .map(|k| format!("{} = {}", k.short(), k.label()))
        .collect();
    let key = |a: &crate::app::Action| keymap::key_for(Mode::Help, a).unwrap_or_default();
    format!(
        " {}. {} or {} closes this help.",
        names.join(", "),
        key(&crate::app::Action::Back),
        key(&crate::app::Action::ToggleHelp)
    )
}

/// What the help shows: each binding's keys and text, the width of the keys' column, and the
/// closing note.
struct HelpText {
    entries: Vec<(String, &'static str)>,
    key_w: usize,
    note: String,
}

impl HelpText {
    /// The help of the keymap's bindings, with `view`'s controllers in the note.
    fn of(view: &View) -> Self {
        let entries: Vec<(String, &str)> = keymap::help_rows()
            .map(|b| (keys_label(b), b.help))
            .collect();
        let key_w = entries.iter().map(|(k, _)| k.width()).max().unwrap_or(0);
        HelpText {
            entries,
            key_w,
            note: help_note(view),
        }
    }

    /// A binding's line: its keys (padded to the keys' column) and its text, or a part of it.
    fn line(&self, t: &Theme, key: &str, help: String) -> Line<'static> {
        let key_w = self.key_w;
        Line::from(vec![
            Span::styled(format!(" {key:<key_w$}  "), t.strong()),
            Span::raw(help),
        ])
    }

    /// The lines of binding `i`, its text in the parts `wrapped` gives, the keys on the first.
    fn lines_of(&self, t: &Theme, i: usize, wrapped: &[String]) -> Vec<Line<'static>> {
        let mut lines = Vec::with_capacity(wrapped.len());
        for (n, part) in wrapped.iter().enumerate() {
            let key = if n == 0 {
                self.entries[i].0.as_str()
            } else {
                ""
            };
            lines.push(self.line(t, key, part.clone()));
        }
        lines
    }
}

/// The help's bordered block, titled `title`.
fn keys_block(t: &Theme, title: String) -> Block<'static> {
    Block::default()
        .borders(Borders::ALL)
        .border_style(t.focused())
        .title(Span::styled(title, t.strong()))
}

/// The two columns of lines side by side in `area`, `col_w` wide, a column apart.
fn draw_columns([l, r]: [Vec<Line>; 2], col_w: usize, area: Rect, buf: &mut Buffer) {
    let [left, _, right] = Layout::horizontal([
        Constraint::Length(col_w as u16),
        Constraint::Length(1),
        Constraint::Length(col_w as u16),
    ])
    .areas(area);
    Paragraph::new(l).render(left, buf);
    Paragraph::new(r).render(right, buf);
}

/// The help overlay: one line per keymap binding, in one column when it fits, otherwise in two
/// (help texts wrapped, never cut); when even two columns do not fit, the bindings from
/// `scroll` on, as many as fit, with `↑↓` to scroll and the title saying which are shown.
pub fn help(view: &View, scroll: usize, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let h = HelpText::of(view);
    if one_column(t, &h, area, buf) {
        return;
    }
    // Two columns across the whole width: the help texts wrapped under themselves.
    let inner_w = (area.width as usize).saturating_sub(2);
    let col_w = inner_w.saturating_sub(1) / 2;
    let text_w = col_w.saturating_sub(h.key_w + 3).max(1);
    let wrapped: Vec<Vec<String>> = h.entries.iter().map(|(_, s)| wrap(s, text_w)).collect();
    let rows = |r: &[Vec<String>]| r.iter().map(Vec::len).sum::<usize>();
    let n = h.entries.len();
    let split = (1..n)
        .min_by_key(|&i| rows(&wrapped[..i]).max(rows(&wrapped[i..])))
        .unwrap_or(n);
    let note = wrap(h.note.trim_start(), inner_w.saturating_sub(1).max(1));
    let avail = (area.height as usize).saturating_sub(2);
    let tall = rows(&wrapped[..split]).max(rows(&wrapped[split..]));
    if tall + 1 + note.len() > avail {
        scrolled(t, &h, &wrapped, scroll, (col_w, avail), area, buf);
        return;
    }
    let col = |range: std::ops::Range<usize>| -> Vec<Line> {
        range.flat_map(|i| h.lines_of(t, i, &wrapped[i])).collect()
    };
    let cols = [col(0..split), col(split..n)];
    // The columns, a blank row, the note.
    let r = centred(area, area.width, (tall + 3 + note.len()) as u16);
    Clear.render(r, buf);
    let block = keys_block(t, " Keys ".into());
    let inner = block.inner(r);
    block.render(r, buf);
    let [body, _, foot] = Layout::vertical([
        Constraint::Length(tall as u16),
        Constraint::Length(1),
        Constraint::Min(0),
    ])
    .areas(inner);
    draw_columns(cols, col_w, body, buf);
    let lines: Vec<Line> = note
        .into_iter()
        .map(|n| Line::from(Span::styled(format!(" {n}"), t.faint())))
        .collect();
    Paragraph::new(lines).render(foot, buf);
}

/// The help in one column, centred, the note under it, when it fits `area` (then true).
fn one_column(t: &Theme, h: &HelpText, area: Rect, buf: &mut Buffer) -> bool {
    let help_w = h.entries.iter().map(|(_, s)| s.width()).max().unwrap_or(0);
    let one_w = (h.key_w + 3 + help_w).max(h.note.width()) + 3;
    let one_h = h.entries.len() + 4;
    if one_w > area.width as usize || one_h > area.height as usize {
        return false;
    }
    let mut lines: Vec<Line> = h
        .entries
        .iter()
        .map(|(k, s)| h.line(t, k, (*s).to_string()))
        .collect();
    lines.push(Line::from(""));
    lines.push(Line::from(Span::styled(h.note.clone(), t.faint())));
    let r = centred(area, one_w as u16, one_h as u16);
    Clear.render(r, buf);
    Paragraph::new(lines)
        .block(keys_block(t, " Keys ".into()))
        .render(r, buf);
    true
}

/// The help too tall for two columns: over the whole area, the bindings from `scroll` on,
/// left column then right (`col_w` wide, `avail` rows), whole entries only; the title says
/// which are shown and how to scroll.
fn scrolled(
    t: &Theme,
    h: &HelpText,
    wrapped: &[Vec<String>],
    scroll: usize,
    (col_w, avail): (usize, usize),
    area: Rect,
    buf: &mut Buffer,
) {
    let n = h.entries.len();
    let first = scroll.min(n.saturating_sub(1));
    let mut cols: [Vec<Line>; 2] = [Vec::new(), Vec::new()];
    let mut i = first;
    for col in &mut cols {
        while i < n && col.len() + wrapped[i].len() <= avail {
            col.extend(h.lines_of(t, i, &wrapped[i]));
            i += 1;
        }
    }
    let title = format!(
        " Keys {}–{} of {} · {} ",
        first + 1,
        i,
        n,
        keymap::hint(Mode::Help, " · ")
    );
    let block = keys_block(t, title);
    let r = centred(area, area.width, area.height);
    Clear.render(r, buf);
    let inner = block.inner(r);
    block.render(r, buf);
    draw_columns(cols, col_w, inner, buf);
}

/// `text` word-wrapped at spaces to lines of at most `width` columns (longer words are split).
fn wrap(text: &str, width: usize) -> Vec<String> {
    // One space between words, as the text is read word by word.
    let text = text.split_whitespace().collect::<Vec<_>>().join(" ");
    let options = textwrap::Options::new(width.max(1))
        .word_separator(textwrap::WordSeparator::AsciiSpace)
        .word_splitter(textwrap::WordSplitter::NoHyphenation)
        .wrap_algorithm(textwrap::WrapAlgorithm::FirstFit)
        .break_words(true);
    textwrap::wrap(&text, options)
        .into_iter()
        .map(std::borrow::Cow::into_owned)
        .collect()
}

/// The preset picker.
pub fn picker(view: &View, entries: &[PresetEntry], cursor: usize, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let w = entries
        .iter()
        .map(|e| e.label.width())
        .max()
        .unwrap_or(20)
        .max(44) as u16
        + 6;
    // The entries and the two borders (the titles sit on the borders).
    let h = (entries.len() as u16 + 2).min(area.height.saturating_sub(2));
    let r = centred(area, w, h);
    Clear.render(r, buf);
    let b = Block::default()
        .borders(Borders::ALL)
        .border_style(t.focused())
        .title(Span::styled(" Open a preset ", t.strong()))
        .title_bottom(Span::styled(
            format!(" {} ", keymap::hint(Mode::Picker, " · ")),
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
            Source::Builtin(s) => *s == view.app.stem(),
            Source::File(p) => p.display().to_string() == view.app.source(),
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

/// The overlay that chooses which controllers the plots show.
pub fn controllers(view: &View, cursor: usize, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let kinds: Vec<crate::sim::ControllerKind> = view.app.lab().kinds().collect();
    let h = (kinds.len() as u16 + 2).min(area.height.saturating_sub(2));
    let r = centred(area, 44, h);
    Clear.render(r, buf);
    let b = Block::default()
        .borders(Borders::ALL)
        .border_style(t.focused())
        .title(Span::styled(" Controllers shown ", t.strong()))
        .title_bottom(Span::styled(
            format!(" {} ", keymap::hint(Mode::Controllers, " · ")),
            t.faint(),
        ));
    let inner = b.inner(r);
    b.render(r, buf);
    for (row, &k) in kinds.iter().enumerate().take(inner.height as usize) {
        let mark = if view.app.is_shown(k) { "[x]" } else { "[ ]" };
        let sel = if row == cursor { "▸" } else { " " };
        let y = inner.y + row as u16;
        let style = if row == cursor {
            t.selected()
        } else {
            Style::new()
        };
        buf.set_stringn(inner.x, y, format!("{sel} {mark} "), 7, style);
        let glyph = super::plots::marker_glyph(t.series_marker(k));
        buf.set_stringn(
            inner.x + 7,
            y,
            format!("{glyph} {} ({})", k.label(), k.key()),
            inner.width.saturating_sub(7) as usize,
            t.series(k),
        );
    }
}

/// The tuning panel's input line for an exact value: the text with its cursor (`▏`; the
/// whole text reversed while selected, to be typed over), the values allowed, the preset's,
/// and why the last entry was refused.
pub fn input(
    view: &View,
    key: &crate::schema::Key,
    editor: &crate::app::editor::LineEditor,
    area: Rect,
    buf: &mut Buffer,
) {
    let t = view.theme;
    let w = area.width.saturating_sub(4).min(76);
    let rejected = editor.rejected();
    let r = centred(area, w, if rejected.is_some() { 6 } else { 5 });
    Clear.render(r, buf);
    let b = Block::default()
        .borders(Borders::ALL)
        .border_style(t.focused())
        .title(Span::styled(format!(" Set {} ", key.path()), t.strong()))
        .title_bottom(Span::styled(
            format!(" {} ", keymap::hint(Mode::Input, " · ")),
            t.faint(),
        ));
    let inner = b.inner(r);
    b.render(r, buf);
    let width = inner.width.saturating_sub(1) as usize;
    let row = |y: u16, text: String, style: Style, buf: &mut Buffer| {
        buf.set_stringn(inner.x + 1, inner.y + y, text, width, style);
    };
    let line = input_line(key, editor, width, t.selected());
    Line::from(line).render(Rect::new(inner.x + 1, inner.y, width as u16, 1), buf);
    let allowed = crate::app::tuning_allowed(*key);
    let unit = match key.param.unit {
        "" => String::new(),
        u => format!(" ({u})"),
    };
    row(1, format!("allowed: {allowed}{unit}"), t.faint(), buf);
    let preset = key
        .number(view.app.preset())
        .map_or("n/a".into(), crate::fmt::sig4);
    row(2, format!("preset: {preset}"), t.faint(), buf);
    if let Some(why) = rejected {
        let why = crate::fmt::printable(why).into_owned();
        row(3, format!("refused: {why}"), t.alarm(), buf);
    }
}

/// `key = text` with the cursor, scrolled so that the cursor shows in `width` columns.
fn input_line<'a>(
    key: &crate::schema::Key,
    editor: &crate::app::editor::LineEditor,
    width: usize,
    selected: Style,
) -> Vec<Span<'a>> {
    let head = format!("{} = ", key.path());
    let room = width.saturating_sub(head.chars().count() + 1).max(1);
    let text: Vec<char> = crate::fmt::printable(editor.value()).chars().collect();
    let skip = editor.scroll(room).min(text.len());
    let cursor = editor.cursor().min(text.len()).max(skip);
    let before: String = text[skip..cursor].iter().collect();
    let after: String = text[cursor..].iter().collect();
    if editor.selected() {
        let all: String = text[skip..].iter().collect();
        return vec![Span::raw(head), Span::styled(all, selected), Span::raw("▏")];
    }
    vec![
        Span::raw(head),
        Span::raw(before),
        Span::raw("▏"),
        Span::raw(after),
    ]
}

/// Unsaved tuning before leaving: save, discard or cancel.
pub fn leave(view: &View, then: &crate::app::Leave, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let app = view.app;
    let changed: Vec<String> = crate::schema::all()
        .iter()
        .filter(|p| p.live)
        .filter_map(|p| {
            let (now, was) = (p.get(app.lab().scenario()), p.get(app.preset()));
            (now != was).then(|| format!("  {}: {was} → {now}", p.path))
        })
        .collect();
    let what = match then {
        crate::app::Leave::Quit => "Quit".to_string(),
        crate::app::Leave::Open(s) => {
            format!("Open {}", crate::fmt::printable(&s.label()).into_owned())
        }
        crate::app::Leave::OpenPoint { preset, .. } => {
            format!(
                "Open {} (a sweep point)",
                crate::fmt::printable(preset).into_owned()
            )
        }
    };
    let w = area.width.saturating_sub(4).min(72);
    let shown = changed.len().min(area.height.saturating_sub(8) as usize);
    let h = (shown as u16 + 5).min(area.height);
    let r = centred(area, w, h);
    Clear.render(r, buf);
    let b = Block::default()
        .borders(Borders::ALL)
        .border_style(t.alarm())
        .title(Span::styled(
            format!(" {what}: the tuning is not saved "),
            t.strong(),
        ))
        .title_bottom(Span::styled(
            format!(" {} ", keymap::hint(Mode::Leave, " · ")),
            t.faint(),
        ));
    let inner = b.inner(r);
    b.render(r, buf);
    let mut lines: Vec<Line> = vec![Line::from("Changed from the preset:")];
    lines.extend(changed.iter().take(shown).map(|c| Line::from(c.clone())));
    if changed.len() > shown {
        lines.push(Line::from(Span::styled(
            format!("  +{} more", changed.len() - shown),
            t.faint(),
        )));
    }
    let save = match &app.config.preset_dir {
        Some(dir) => format!(
            "s writes {}, then goes on",
            crate::fmt::printable(
                &dir.join(format!("{}.toml", app.save_stem()))
                    .display()
                    .to_string()
            )
        ),
        None => "s cannot save here: this session has no preset folder".to_string(),
    };
    lines.push(Line::from(Span::styled(save, t.faint())));
    ratatui::widgets::Paragraph::new(lines).render(inner, buf);
}

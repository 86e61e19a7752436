//! Fitting text into a panel: what does not fit is left out whole, and a visible mark (`…`,
//! `+N more`) says so, so that no number is cut at a panel's edge.

use ratatui::style::Style;
use ratatui::text::{Line, Span};
use unicode_width::UnicodeWidthChar;

/// The longest start of `s` that takes at most `w` columns.
pub fn prefix(s: &str, w: usize) -> &str {
    let mut used = 0;
    for (i, c) in s.char_indices() {
        used += c.width().unwrap_or(0);
        if used > w {
            return &s[..i];
        }
    }
    s
}

/// The parts that fit `width` whole, in order; when one does not, it and the rest are left
/// out and a `…` (in `mark`) ends the line.
pub fn fit<'a>(parts: Vec<Span<'a>>, width: usize, mark: Style) -> Line<'a> {
    let total: usize = parts.iter().map(Span::width).sum();
    if total <= width {
        return Line::from(parts);
    }
    let mut out = Vec::new();
    let mut used = 0;
    for p in parts {
        if used + p.width() < width {
            used += p.width();
            out.push(p);
            continue;
        }
        if out.is_empty() {
            // Text only (a note, a message): cut it, visibly.
            let keep = prefix(&p.content, width.saturating_sub(1)).to_string();
            out.push(Span::styled(keep, p.style));
        }
        break;
    }
    out.push(Span::styled("…", mark));
    Line::from(out)
}

/// Groups of spans kept or dropped whole, in order, each group only if it fits after the ones
/// before; a `…` marks that some were dropped.
pub fn fit_groups<'a>(groups: Vec<Vec<Span<'a>>>, width: usize, mark: Style) -> Line<'a> {
    let mut out: Vec<Span<'a>> = Vec::new();
    let mut used = 0;
    let mut dropped = false;
    for g in groups {
        let w: usize = g.iter().map(Span::width).sum();
        if used + w < width {
            used += w;
            out.extend(g);
        } else {
            dropped = true;
        }
    }
    if dropped {
        out.push(Span::styled("…", mark));
    }
    Line::from(out)
}

/// The part of `lines` that fits `rows`; when some do not, the last row says how many were
/// left out (`+2 more`), so nothing reads as if it were all.
pub fn fit_lines<'a>(mut lines: Vec<Line<'a>>, rows: usize, style: Style) -> Vec<Line<'a>> {
    if lines.len() > rows && rows > 0 {
        let kept = rows - 1;
        let more = lines.len() - kept;
        lines.truncate(kept);
        lines.push(Line::from(Span::styled(
            format!("+{more} more (z zooms)"),
            style,
        )));
    } else if rows == 0 {
        lines.clear();
    }
    lines
}

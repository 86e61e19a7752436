//! The text panels: header, divergence banner, compact summary, metrics, tuning, status, footer.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Widget, Wrap};

use super::plots::{sci, sci_opt};
use super::{View, block};
use crate::app::keymap::{KEYMAP, key_label};
use crate::app::{Action, SPEEDS, fmt_value};
use crate::params::Key;
use crate::report::{fmt_sig, paper_row};
use crate::sim::RunStatus;

/// The speed setting as shown.
pub fn speed_label(view: &View) -> String {
    match view.app.speed() {
        // The step budget binds: the speed reached, not only the setting.
        Some(s) if view.app.lagging() => format!(
            "{}× (≈{}×)",
            fmt_speed(s),
            fmt_speed(view.app.achieved_speed)
        ),
        Some(s) => format!("{}×", fmt_speed(s)),
        None if view.app.achieved_speed > 0.0 => {
            format!("max (≈{}×)", fmt_speed(view.app.achieved_speed))
        }
        None => "max".into(),
    }
}

fn fmt_speed(s: f64) -> String {
    if s >= 10.0 {
        format!("{s:.0}")
    } else if s >= 1.0 {
        let r = format!("{s:.1}");
        r.strip_suffix(".0").map(str::to_string).unwrap_or(r)
    } else {
        format!("{s:.1}")
    }
}

/// The header line.
pub fn header(view: &View, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let app = view.app;
    let lab = app.lab();
    let state = if lab.finished() {
        "■ finished"
    } else if app.paused {
        "‖ paused"
    } else {
        "▶ running"
    };
    let sep = || Span::styled(" │ ", t.faint());
    let mut tail = Vec::new();
    for kind in lab.kinds() {
        if matches!(lab.status(kind), RunStatus::Diverged { .. }) {
            tail.push(sep());
            tail.push(Span::styled(
                format!("✗ {} diverged", kind.short()),
                t.alarm(),
            ));
        }
    }
    if app.tuned() {
        tail.push(sep());
        tail.push(Span::styled("✎ tuned", t.marker_style()));
    }
    let tail_w: usize = tail.iter().map(Span::width).sum();
    let w = (area.width as usize).saturating_sub(tail_w);
    // Dropped first when narrow: the version, then the stem, then the step count's total.
    let steps_full = format!("step {}/{}", lab.steps_taken(), lab.total_steps());
    let steps_short = format!("k {}", lab.steps_taken());
    let mut layout = [true, true, true];
    let build = |l: [bool; 3]| {
        let mut spans = Vec::new();
        if l[0] {
            spans.push(Span::styled(
                format!(" armlab {}", app.config.version),
                t.faint(),
            ));
            spans.push(sep());
        } else {
            spans.push(Span::raw(" "));
        }
        spans.push(Span::styled(lab.scenario().name.clone(), t.strong()));
        if l[1] {
            spans.push(Span::styled(format!(" ({})", app.stem), t.faint()));
        }
        spans.push(sep());
        spans.push(Span::raw(format!(
            "t {:.3} / {:.1} s",
            lab.time_s(),
            lab.scenario().sim.duration_s
        )));
        spans.push(sep());
        spans.push(Span::raw(speed_label(view)));
        spans.push(sep());
        spans.push(Span::styled(state, t.strong()));
        spans.push(sep());
        spans.push(Span::raw(if l[2] {
            steps_full.clone()
        } else {
            steps_short.clone()
        }));
        spans
    };
    let mut spans = build(layout);
    for k in 0..3 {
        if spans.iter().map(Span::width).sum::<usize>() <= w {
            break;
        }
        layout[k] = false;
        spans = build(layout);
    }
    spans.extend(tail);
    Paragraph::new(Line::from(spans)).render(area, buf);
}

/// The divergence banner (one line per diverged controller would not fit: the first one, and a
/// count).
pub fn banner(view: &View, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let lab = view.app.lab();
    let mut parts = Vec::new();
    for kind in lab.kinds() {
        if let RunStatus::Diverged { t_s, cause } = lab.status(kind) {
            parts.push(format!(
                "{} DIVERGED at t = {t_s:.3} s: {cause}",
                kind.label()
            ));
        }
    }
    let mut text = format!(" ⚠ {} ", parts.join(" · "));
    let more = "· its plots end at its last finite sample ";
    if parts.len() == 1 && text.chars().count() + more.chars().count() <= area.width as usize {
        text.push_str(more);
    }
    buf.set_style(area, t.banner());
    buf.set_stringn(area.x, area.y, text, area.width as usize, t.banner());
}

/// Three lines of every panel's key numbers (compact layout). Sections that do not fit whole
/// are left out rather than cut.
pub fn summary(view: &View, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let app = view.app;
    let last = app.history().last();
    let width = area.width as usize;
    let fits = |spans: &[Span]| spans.iter().map(Span::width).sum::<usize>() <= width;
    let mut lines = Vec::with_capacity(3);
    for j in 0..2 {
        let head = vec![Span::styled(format!("j{} ", j + 1), t.strong())];
        let mut e_part = Vec::new();
        let mut msse_part = vec![Span::styled("│ msse ", t.faint())];
        let mut tau_part = vec![Span::styled("│ τ ", t.faint())];
        for &k in &view.shown {
            let e = last.map_or(f64::NAN, |s| s.e(k, j));
            e_part.push(Span::styled(k.short(), t.series(k)));
            e_part.push(Span::raw(format!(" e {} ", sci(e))));
            msse_part.push(Span::styled(k.short(), t.series(k)));
            msse_part.push(Span::raw(format!(
                " {} ",
                view.steady_text(view.measures_of(k)[j].msse)
            )));
            let tau = last.map_or(f64::NAN, |s| s.tau(k, j));
            tau_part.push(Span::styled(k.short(), t.series(k)));
            tau_part.push(Span::raw(if tau.is_finite() {
                format!(" {tau:+.0} ")
            } else {
                " n/a ".into()
            }));
        }
        let mut spans = head;
        for part in [e_part, msse_part, tau_part] {
            let mut next = spans.clone();
            next.extend(part);
            if fits(&next) {
                spans = next;
            }
        }
        lines.push(Line::from(spans));
    }
    let mut spans = vec![Span::styled("clamped ", t.faint())];
    for &k in &view.shown {
        let c = view.clamped_of(k);
        spans.push(Span::styled(k.short(), t.series(k)));
        spans.push(Span::raw(format!(" {}/{} ", c[0], c[1])));
    }
    let j = app.joint;
    if let Some((kind, [em, dem, _])) = view.fuzzy_source() {
        let mut part = Vec::new();
        let now = app.lab().last_step().and_then(|s| s.get(kind));
        let sig = |slot: usize, jj: usize| now.map_or(f64::NAN, |r| r.signals[slot][jj]);
        if let Some(l) = app
            .lab()
            .run(kind)
            .and_then(|r| r.controller().signals().iter().position(|d| d.key == "l"))
        {
            let v = |jj| sig(l, jj).abs();
            part.push(Span::styled("│ |L| ", t.faint()));
            part.push(Span::raw(format!(
                "{} {} ",
                sci_opt(Some(v(0))),
                sci_opt(Some(v(1)))
            )));
        }
        part.push(Span::styled(format!("│ j{} em,ėm ", j + 1), t.faint()));
        part.push(Span::raw(format!(
            "{} {} ",
            sci(sig(em, j)),
            sci(sig(dem, j))
        )));
        let mut next = spans.clone();
        next.extend(part);
        if fits(&next) {
            spans = next;
        }
    }
    let p = app.tunable();
    let mut next = spans.clone();
    next.push(Span::styled("│ ", t.faint()));
    next.push(Span::raw(format!(
        "{} {}",
        short_key(&p),
        fmt_value(p.number(app.lab().scenario()).unwrap_or(f64::NAN))
    )));
    if fits(&next) {
        spans = next;
    }
    lines.push(Line::from(spans));
    Paragraph::new(lines).render(area, buf);
}

/// The measures so far beside the paper's, in the paper's units.
pub fn metrics(view: &View, focused: bool, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let app = view.app;
    let scn = app.lab().scenario();
    let title = Line::from(vec![
        Span::styled("Measures so far", t.strong()),
        Span::styled(" live (paper) ", t.faint()),
    ]);
    let b = block(view, title, focused);
    let inner = b.inner(area);
    b.render(area, buf);
    let head = format!(
        "{:<15} {:>1} {:>12} {:>13} {:>13} {:>13} {:>5}",
        "", "j", "msse 1e-4rad", "mse 1e-3 rad²", "msat N²m²", "ts s", "clamp"
    );
    let mut lines = vec![Line::from(Span::styled(head, t.faint()))];
    let pair = |live: Option<f64>, paper: Option<f64>, k: f64, steady: bool| {
        let l = match live {
            Some(_) if steady && view.steady_pending => "…".into(),
            Some(x) => fmt_sig(x * k),
            None => "n/a".into(),
        };
        match paper {
            Some(p) => format!("{l} ({})", fmt_sig(p * k)),
            None => l,
        }
    };
    for kind in app.lab().kinds() {
        let paper = paper_row(scn, kind);
        let diverged = matches!(app.lab().status(kind), RunStatus::Diverged { .. });
        let ms = view.measures_of(kind);
        let clamped = view.clamped_of(kind);
        for j in 0..2 {
            let m = &ms[j];
            let name = if j == 0 { kind.label() } else { "" };
            let paper_ts = if j == 0 { paper.map(|p| p.ts) } else { None };
            let row = format!(
                "{:<15} {:>1} {:>12} {:>13} {:>13} {:>13} {:>5}",
                name,
                j + 1,
                pair(m.msse, paper.map(|p| p.msse[j]), 1e4, true),
                pair(m.mse, paper.map(|p| p.mse[j]), 1e3, false),
                pair(m.msat, paper.map(|p| p.msat[j]), 1.0, false),
                pair(m.ts, paper_ts, 1.0, true),
                clamped[j],
            );
            let style = if diverged { t.faint() } else { Style::new() };
            let mut spans = vec![Span::styled(row, style)];
            if diverged && j == 0 {
                spans.push(Span::styled(" diverged", t.alarm()));
            }
            lines.push(Line::from(spans));
        }
    }
    let note = match &scn.paper {
        Some(p) => format!(
            "paper: Table {table} · measures so far; msse over the last {w} s, shown from t = {w} s",
            table = p.table.map(|n| n.to_string()).unwrap_or("-".into()),
            w = scn.measures.steady_window_s
        ),
        None => "this preset has no paper values".into(),
    };
    lines.push(Line::from(Span::styled(note, t.faint())));
    Paragraph::new(lines).render(inner, buf);
}

/// The tuning list: every tunable with its value now and the preset's.
pub fn tuning(view: &View, focused: bool, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let app = view.app;
    let title = Line::from(vec![
        Span::styled("Tuning", t.strong()),
        Span::styled(
            if focused {
                " ↑↓ select ←→ ±10% H/L ÷2/×2 u undo "
            } else {
                " t to tune "
            },
            t.faint(),
        ),
    ]);
    let b = block(view, title, focused);
    let inner = b.inner(area);
    b.render(area, buf);
    let rows = inner.height as usize;
    if rows == 0 {
        return;
    }
    let keys = app.tunables();
    let n = keys.len();
    let sel = app.tune_sel.min(n.saturating_sub(1));
    let first = if sel >= rows { sel + 1 - rows } else { 0 };
    let scn = app.lab().scenario();
    for (row, idx) in (first..n).take(rows).enumerate() {
        let k = keys[idx];
        let (now, was) = (k.number(scn), k.number(app.preset()));
        let changed = now != was;
        let mark = if changed { '✎' } else { ' ' };
        let arrow = if idx == sel { '▸' } else { ' ' };
        let fmt = |v: Option<f64>| v.map_or("n/a".into(), fmt_value);
        let mut text = format!(
            "{arrow}{mark}{:<14}{:>10} {}",
            short_key(&k),
            fmt(now),
            k.param.unit
        );
        if changed && inner.width as usize > text.chars().count() + 8 {
            text.push_str(&format!(" ({})", fmt(was)));
        }
        let style = if idx == sel && focused {
            t.selected()
        } else if changed {
            t.marker_style()
        } else {
            Style::new()
        };
        let y = inner.y + row as u16;
        buf.set_stringn(inner.x, y, text, inner.width as usize, style);
    }
}

/// The status line: the last message, or the speed range hint.
pub fn status(view: &View, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let line = match &view.app.status {
        Some(s) if s.error => Line::from(Span::styled(format!(" ✗ {}", s.text), t.alarm())),
        Some(s) => Line::from(Span::raw(format!(" {}", s.text))),
        None => Line::from(Span::styled(
            format!(
                " speed {}× … {}× real time, then max · focus: {}",
                SPEEDS[0],
                SPEEDS[SPEEDS.len() - 1],
                view.app.focus.title()
            ),
            t.faint(),
        )),
    };
    Paragraph::new(line)
        .wrap(Wrap { trim: true })
        .render(area, buf);
}

/// The footer: the keymap's main keys, as many as fit.
pub fn footer(view: &View, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let entries: Vec<(String, &str, bool)> = KEYMAP
        .iter()
        .filter_map(|b| {
            let label = b.footer?;
            let always = matches!(b.action, Action::ToggleHelp | Action::Quit);
            let glue = if label.starts_with('/') { "" } else { " " };
            Some((format!("{}{glue}", key_label(&b.keys[0])), label, always))
        })
        .collect();
    let width = |(k, l, _): &(String, &str, bool)| k.chars().count() + l.chars().count() + 2;
    let mut budget = (area.width as usize)
        .saturating_sub(entries.iter().filter(|e| e.2).map(width).sum::<usize>());
    let mut spans = Vec::new();
    for e in &entries {
        if !e.2 {
            if width(e) > budget {
                continue;
            }
            budget -= width(e);
        }
        spans.push(Span::styled(format!(" {}", e.0), t.strong()));
        spans.push(Span::styled(format!("{} ", e.1), t.faint()));
    }
    Paragraph::new(Line::from(spans)).render(area, buf);
}

/// The tunable's key, shortened for the narrow tuning panel (`ct.kp[1]`).
pub fn short_key(k: &Key) -> String {
    let p = k.path();
    match p.strip_prefix("computed_torque.") {
        Some(rest) => format!("ct.{rest}"),
        None => p,
    }
}

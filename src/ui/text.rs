//! The text panels: header, divergence banner, compact summary, metrics, tuning, status, footer.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Widget, Wrap};

use super::plots::{sci, sci_opt, short};
use super::{View, block};
use crate::app::history::{CT, FF};
use crate::app::keymap::{KEYMAP, key_label};
use crate::app::{Action, SPEEDS, fmt_value};
use crate::report::{fmt_sig, paper_row};
use crate::sim::{RunStatus, Tunable};

/// The speed setting as shown.
pub fn speed_label(view: &View) -> String {
    match view.app.speed() {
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
    let lab = &app.lab;
    let state = if lab.finished() {
        "■ finished"
    } else if app.paused {
        "‖ paused"
    } else {
        "▶ running"
    };
    let sep = || Span::styled(" │ ", t.faint());
    let mut tail = Vec::new();
    for (c, kind) in [(FF, View::kind(FF)), (CT, View::kind(CT))] {
        if matches!(lab.status(kind), RunStatus::Diverged { .. }) {
            tail.push(sep());
            tail.push(Span::styled(format!("✗ {} diverged", short(c)), t.alarm()));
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
    let lab = &view.app.lab;
    let mut parts = Vec::new();
    for c in [FF, CT] {
        let kind = View::kind(c);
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

/// Three lines of every panel's key numbers (compact layout).
pub fn summary(view: &View, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let app = view.app;
    let last = app.history.last();
    let mut lines = Vec::with_capacity(3);
    for j in 0..2 {
        let mut spans = vec![Span::styled(format!("j{} ", j + 1), t.strong())];
        for c in [FF, CT] {
            let e = last.map(|s| s.e[c][j]).unwrap_or(f64::NAN);
            spans.push(Span::styled(short(c), t.series(c)));
            spans.push(Span::raw(format!(" e {} ", sci(e))));
        }
        spans.push(Span::styled("│ msse ", t.faint()));
        for c in [FF, CT] {
            spans.push(Span::styled(short(c), t.series(c)));
            spans.push(Span::raw(format!(
                " {} ",
                view.steady_text(view.measures[c][j].msse)
            )));
        }
        spans.push(Span::styled("│ τ ", t.faint()));
        for c in [FF, CT] {
            let tau = last.map(|s| s.tau[c][j]).unwrap_or(f64::NAN);
            spans.push(Span::styled(short(c), t.series(c)));
            let tau = if tau.is_finite() {
                format!(" {tau:+.0} ")
            } else {
                " n/a ".into()
            };
            spans.push(Span::raw(tau));
        }
        lines.push(Line::from(spans));
    }
    let sig = app.lab.ff.controller.signals();
    let j = app.joint;
    let p = app.tunable();
    lines.push(Line::from(vec![
        Span::styled("clamped ", t.faint()),
        Span::styled("FF", t.ff()),
        Span::raw(format!(" {}/{} ", view.clamped[FF][0], view.clamped[FF][1])),
        Span::styled("CT", t.ct()),
        Span::raw(format!(" {}/{} ", view.clamped[CT][0], view.clamped[CT][1])),
        Span::styled("│ |L| ", t.faint()),
        Span::raw(format!(
            "{} {} ",
            sci_opt(Some(sig.l[0].abs())),
            sci_opt(Some(sig.l[1].abs()))
        )),
        Span::styled(format!("│ j{} em,ėm ", j + 1), t.faint()),
        Span::raw(format!("{} {} ", sci(sig.em[j]), sci(sig.dem[j]))),
        Span::styled("│ ", t.faint()),
        Span::raw(format!(
            "{} {}",
            p.key(),
            fmt_value(p.get(app.lab.scenario()))
        )),
    ]));
    Paragraph::new(lines).render(area, buf);
}

/// The measures so far beside the paper's, in the paper's units.
pub fn metrics(view: &View, focused: bool, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let app = view.app;
    let scn = app.lab.scenario();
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
    for c in [FF, CT] {
        let kind = View::kind(c);
        let paper = paper_row(scn, kind);
        let diverged = matches!(app.lab.status(kind), RunStatus::Diverged { .. });
        for j in 0..2 {
            let m = &view.measures[c][j];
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
                view.clamped[c][j],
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
    let n = Tunable::ALL.len();
    let first = if app.tune_sel >= rows {
        app.tune_sel + 1 - rows
    } else {
        0
    };
    let scn = app.lab.scenario();
    for (row, idx) in (first..n).take(rows).enumerate() {
        let p = Tunable::ALL[idx];
        let (now, was) = (p.get(scn), p.get(&app.preset));
        let changed = now != was;
        let mark = if changed { '✎' } else { ' ' };
        let sel = if idx == app.tune_sel { '▸' } else { ' ' };
        let mut text = format!(
            "{sel}{mark}{:<14}{:>10} {}",
            short_key(p),
            fmt_value(now),
            p.unit()
        );
        if changed && inner.width as usize > text.chars().count() + 8 {
            text.push_str(&format!(" ({})", fmt_value(was)));
        }
        let style = if idx == app.tune_sel && focused {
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
pub fn short_key(p: Tunable) -> &'static str {
    let k = p.key();
    match k.strip_prefix("computed_torque.") {
        Some(rest) => match rest {
            "kp[1]" => "ct.kp[1]",
            "kp[2]" => "ct.kp[2]",
            "kv[1]" => "ct.kv[1]",
            _ => "ct.kv[2]",
        },
        None => k,
    }
}

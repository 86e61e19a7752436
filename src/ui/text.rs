//! The text panels: header, divergence banner, compact summary, tuning, status, footer. Every
//! number is shown whole: what does not fit is left out, and a visible mark (`…`, `+N more`)
//! says so.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Widget};
use unicode_width::UnicodeWidthStr;

use super::fit;
use super::theme::Theme;
use super::{View, block};
use crate::app::SPEEDS;
use crate::app::keymap::{self, KEYMAP, key_label};
use crate::fmt::sig4;
use crate::schema::Key;
use crate::sim::{ControllerKind, RunStatus};

/// The speed setting as shown.
pub fn speed_label(view: &View) -> String {
    match view.app.speed() {
        // The step budget binds: the speed reached, not only the setting.
        Some(s) if view.app.lagging() => format!(
            "{}× (≈{}×)",
            fmt_speed(s),
            fmt_speed(view.app.achieved_speed())
        ),
        Some(s) => format!("{}×", fmt_speed(s)),
        None if view.app.achieved_speed() > 0.0 => {
            format!("max (≈{}×)", fmt_speed(view.app.achieved_speed()))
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

/// The header line: what runs and where it is ([`header_head`]), then its marks
/// ([`header_tail`]). Dropped first when narrow: the version, then the stem, then the step
/// count's total.
pub fn header(view: &View, area: Rect, buf: &mut Buffer) {
    // A run changed from its preset names what changed before it counts steps: the step count
    // is the last thing dropped to make room for the `✎` mark.
    let changed = !view.app.case().unchanged();
    let least: usize = header_head(view, [false, false, false, !changed])
        .iter()
        .map(Span::width)
        .sum();
    let tail = header_tail(view, (area.width as usize).saturating_sub(least));
    let tail_w: usize = tail.iter().map(Span::width).sum();
    let w = (area.width as usize).saturating_sub(tail_w);
    let mut shown = [true; 4];
    let mut spans = header_head(view, shown);
    for k in 0..if changed { 4 } else { 3 } {
        if spans.iter().map(Span::width).sum::<usize>() <= w {
            break;
        }
        shown[k] = false;
        spans = header_head(view, shown);
    }
    spans.extend(tail);
    let line = fit::fit(spans, area.width as usize, view.theme.faint());
    Paragraph::new(line).render(area, buf);
}

/// The header's separator.
fn sep(t: &Theme) -> Span<'static> {
    Span::styled(" │ ", t.faint())
}

/// The header's head: the version, the scenario's name and stem, the time, the speed, the
/// state and the step count; `shown` says whether the version, the stem, the step count's
/// total and the step count itself are in it.
fn header_head(view: &View, shown: [bool; 4]) -> Vec<Span<'static>> {
    let t = view.theme;
    let app = view.app;
    let lab = app.lab();
    let state = if lab.finished() {
        "■ finished"
    } else if app.paused() {
        "‖ paused"
    } else {
        "▶ running"
    };
    let mut spans = Vec::new();
    if shown[0] {
        spans.push(Span::styled(
            format!(" armlab {}", app.config.version),
            t.faint(),
        ));
        spans.push(sep(t));
    } else {
        spans.push(Span::raw(" "));
    }
    let name = crate::fmt::printable(&lab.scenario().name).into_owned();
    spans.push(Span::styled(name, t.strong()));
    if shown[1] {
        let stem = crate::fmt::printable(app.stem());
        spans.push(Span::styled(format!(" ({stem})"), t.faint()));
    }
    spans.push(sep(t));
    spans.push(Span::raw(header_time(
        lab.time_s(),
        lab.scenario().sim.dt_s,
        lab.scenario().sim.duration_s,
    )));
    spans.push(sep(t));
    spans.push(Span::raw(speed_label(view)));
    spans.push(sep(t));
    spans.push(Span::styled(state, t.strong()));
    if !shown[3] {
        return spans;
    }
    spans.push(sep(t));
    spans.push(Span::raw(if shown[2] {
        format!("step {}/{}", lab.steps_taken(), lab.total_steps())
    } else {
        format!("k {}", lab.steps_taken())
    }));
    spans
}

/// `t 12.345 / 30.0 s`: the time with as many decimals as the step needs (3 down to dt = 1 ms,
/// 9 at dt = 1 ns), the duration as `{:.1}` when that is exact, else in its shortest form.
pub fn header_time(t_s: f64, dt_s: f64, duration_s: f64) -> String {
    let need = (-dt_s.log10() - 1e-9).ceil();
    let decimals = if need.is_finite() {
        need.clamp(3.0, 12.0) as usize
    } else {
        3
    };
    let one = format!("{duration_s:.1}");
    let duration = if one.parse::<f64>() == Ok(duration_s) {
        one
    } else {
        crate::fmt::num(duration_s)
    };
    format!("t {t_s:.decimals$} / {duration} s")
}

/// The `✎` mark of the keys that differ from the preset's case, the longest form that fits in
/// `room` columns: `plant.m2 9 (preset 3), disturbance.b 150 (preset 0)`, else
/// `plant.m2 9, disturbance.b 150`, else `plant.m2, disturbance.b`, else `2 keys changed`,
/// else `✎` alone; none when not even that fits (the measures' note still names the keys).
fn changed_mark(case: &crate::preset::Case, room: usize) -> Option<String> {
    let join = |f: &dyn Fn(&crate::preset::Change) -> String| {
        let parts: Vec<String> = case.changes.iter().map(f).collect();
        format!("✎ {}", parts.join(", "))
    };
    let n = case.changes.len();
    let forms = [
        format!("✎ {}", case.summary()),
        join(&|c| format!("{} {}", c.key, c.value)),
        join(&|c| c.key.clone()),
        format!("✎ {n} key{} changed", if n == 1 { "" } else { "s" }),
        "✎".to_string(),
    ];
    forms.into_iter().find(|f| f.width() <= room)
}

/// The header's marks, each after a separator: the controllers that diverged, the FNN off,
/// a replay under way, and the keys that differ from the preset's case (`✎ plant.m2 6 (preset
/// 3)`, [`changed_mark`] in `room` columns), or `✎ tuned` when the run used tuned values that
/// are the preset's again.
fn header_tail(view: &View, room: usize) -> Vec<Span<'static>> {
    let t = view.theme;
    let app = view.app;
    let lab = app.lab();
    let mut tail = Vec::new();
    for kind in lab.kinds() {
        if matches!(lab.status(kind), RunStatus::Diverged { .. }) {
            tail.push(sep(t));
            tail.push(Span::styled(
                format!("✗ {} diverged", kind.short()),
                t.alarm(),
            ));
        }
    }
    if lab.has(ControllerKind::FuzzyFnn) && !lab.scenario().ctl.fnn.enabled {
        tail.push(sep(t));
        tail.push(Span::styled("FNN off", t.alarm()));
    }
    if app.replay_pending() > 0 {
        tail.push(sep(t));
        tail.push(Span::styled("▶ replay", t.marker_style()));
    }
    let case = app.case();
    if !case.unchanged() {
        let used: usize = tail.iter().map(Span::width).sum::<usize>() + sep(t).width();
        if let Some(mark) = changed_mark(case, room.saturating_sub(used)) {
            tail.push(sep(t));
            tail.push(Span::styled(mark, t.marker_style()));
        }
    } else if app.tuned() {
        tail.push(sep(t));
        tail.push(Span::styled("✎ tuned", t.marker_style()));
    }
    tail
}

/// `s` whole if it fits in `w` columns, else cut at the last space that leaves room for `…`.
fn cut_at_word(s: &str, w: usize) -> String {
    if s.width() <= w {
        return s.to_string();
    }
    let head = fit::prefix(s, w.saturating_sub(1));
    let cut = head.trim_end().rfind(' ').map_or(head.len(), |i| i);
    format!("{}…", head[..cut].trim_end())
}

/// The divergence banner (one line per diverged controller would not fit: the first one, and a
/// count).
pub fn banner(view: &View, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let lab = view.app.lab();
    let w = area.width as usize;
    let mut long = Vec::new();
    let mut short = Vec::new();
    for kind in lab.kinds() {
        if let RunStatus::Diverged { t_s, cause } = lab.status(kind) {
            long.push(format!(
                "{} DIVERGED at t = {t_s:.3} s: {cause}",
                kind.label()
            ));
            short.push(format!("{} DIVERGED t = {t_s:.3} s: {cause}", kind.short()));
        }
    }
    let mut text = format!(" ⚠ {} ", long.join(" · "));
    if text.width() > w {
        text = format!(" ⚠ {} ", short.join(" · "));
    }
    let more = "· its plots end at its last finite sample ";
    if long.len() == 1 && text.width() + more.width() <= w {
        text.push_str(more);
    }
    buf.set_style(area, t.banner());
    // Cut between words, never inside a number (`1.026…` would read as 1 where it is 1.026e4).
    let text = cut_at_word(&text, w);
    buf.set_line(area.x, area.y, &Line::from(Span::raw(text)), area.width);
}

/// Three lines of every panel's key numbers (compact layout). Sections that do not fit whole
/// are left out, with a `…`.
pub fn summary(view: &View, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let app = view.app;
    let width = area.width as usize;
    let mut lines = Vec::with_capacity(3);
    for j in 0..2 {
        let mut groups = vec![vec![Span::styled(format!("j{} e ", j + 1), t.strong())]];
        for &k in &view.shown {
            let e = view.now(k).map_or(f64::NAN, |r| r.e[j]);
            groups.push(vec![
                Span::styled(k.short(), t.series(k)),
                Span::raw(format!(" {} ", crate::fmt::sci_signed(e))),
            ]);
        }
        groups.push(vec![Span::styled("│ msse ", t.faint())]);
        for &k in &view.shown {
            groups.push(vec![
                Span::styled(k.short(), t.series(k)),
                Span::raw(format!(
                    " {} ",
                    view.steady(k, j, view.measures_of(k)[j].msse)
                )),
            ]);
        }
        if let Some(r) = view.ratio(j) {
            groups.push(vec![Span::styled(
                format!("│ CT/FF {}", crate::fmt::ratio(r)),
                t.marker_style(),
            )]);
        }
        lines.push(fit::fit_groups(groups, width, t.faint()));
    }
    let mut groups = vec![vec![Span::styled("clamped ", t.faint())]];
    for &k in &view.shown {
        let c = view.clamped_of(k);
        groups.push(vec![
            Span::styled(k.short(), t.series(k)),
            Span::raw(format!(" {}/{} ", c[0], c[1])),
        ]);
    }
    let j = app.view.joint;
    if let Some((kind, [em, dem, _])) = view.fuzzy_source() {
        let now = view.now(kind);
        let sig = |slot: usize, jj: usize| now.map_or(f64::NAN, |r| r.signals[slot][jj]);
        if let Some(l) = app
            .lab()
            .run(kind)
            .and_then(|r| r.controller().signals().iter().position(|d| d.key == "l"))
        {
            groups.push(vec![
                Span::styled("│ |L| ", t.faint()),
                Span::raw(format!(
                    "{} {} ",
                    crate::fmt::sci_opt(Some(sig(l, 0).abs())),
                    crate::fmt::sci_opt(Some(sig(l, 1).abs()))
                )),
            ]);
        }
        groups.push(vec![
            Span::styled(format!("│ j{} em,ėm ", j + 1), t.faint()),
            Span::raw(format!(
                "{} {} ",
                crate::fmt::sci_signed(sig(em, j)),
                crate::fmt::sci_signed(sig(dem, j))
            )),
        ]);
    }
    let p = app.tunable();
    groups.push(vec![
        Span::styled("│ ", t.faint()),
        Span::raw(format!(
            "{} {}",
            short_key(&p),
            sig4(p.number(app.lab().scenario()).unwrap_or(f64::NAN))
        )),
    ]);
    lines.push(fit::fit_groups(groups, width, t.faint()));
    Paragraph::new(lines).render(area, buf);
}

/// The tuning list: every tunable with its value now and the preset's.
pub fn tuning(view: &View, focused: bool, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let app = view.app;
    let title = Line::from(vec![
        Span::styled("Tuning", t.strong()),
        Span::styled(
            if focused {
                " ↑↓ ←→ ±10% Enter type "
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
    let sel = app.view.tune_sel.min(n.saturating_sub(1));
    // More keys than rows: the last row says how many are out of sight, and where.
    let vis = if n > rows && rows >= 2 {
        rows - 1
    } else {
        rows
    };
    let first = if sel >= vis { sel + 1 - vis } else { 0 };
    let scn = app.lab().scenario();
    if vis < rows {
        let (above, below) = (first, n.saturating_sub(first + vis));
        let more = match (above, below) {
            (0, b) => format!("  ↓ {b} more keys"),
            (a, 0) => format!("  ↑ {a} more keys"),
            (a, b) => format!("  ↑ {a} · ↓ {b} more keys"),
        };
        let line = fit::fit(
            vec![Span::styled(more, t.faint())],
            inner.width as usize,
            t.faint(),
        );
        buf.set_line(inner.x, inner.y + vis as u16, &line, inner.width);
    }
    for (row, idx) in (first..n).take(vis).enumerate() {
        let k = keys[idx];
        let (now, was) = (k.number(scn), k.number(app.preset()));
        let changed = now != was;
        let mark = if changed { '✎' } else { ' ' };
        let arrow = if idx == sel { '▸' } else { ' ' };
        let fmt = |v: Option<f64>| v.map_or("n/a".into(), sig4);
        let mut text = format!(
            "{arrow}{mark}{:<14}{:>10} {}",
            short_key(&k),
            fmt(now),
            k.param.unit
        );
        if changed && inner.width as usize > text.width() + 12 {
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
        let line = fit::fit(
            vec![Span::styled(text, style)],
            inner.width as usize,
            t.faint(),
        );
        buf.set_line(inner.x, y, &line, inner.width);
    }
}

/// The status line: the last message, an export's progress, or the speed range hint.
pub fn status(view: &View, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let w = area.width as usize;
    let line = match (view.app.exporting(), &view.app.view.status) {
        (Some(x), status) => {
            let mut text = format!(
                " exporting {} steps … {:.0} %",
                x.steps.0,
                100.0 * x.fraction()
            );
            // A message since the export began (a refused `e`, a tuned value) stays readable.
            if let Some(s) = status.as_ref().filter(|s| s.text != "exporting…") {
                text.push_str(&format!(" · {}", s.text));
            }
            fit::fit(vec![Span::raw(text)], w, t.faint())
        }
        (_, Some(s)) if s.error => fit::fit(
            vec![Span::styled(format!(" ✗ {}", s.text), t.alarm())],
            w,
            t.alarm(),
        ),
        (_, Some(s)) => fit::fit(vec![Span::raw(format!(" {}", s.text))], w, t.faint()),
        (_, None) => fit::fit(
            vec![Span::styled(
                format!(
                    " speed {}× … {}× real time, then max · focus: {}",
                    SPEEDS[0],
                    SPEEDS[SPEEDS.len() - 1],
                    view.app.view.focus.title()
                ),
                t.faint(),
            )],
            w,
            t.faint(),
        ),
    };
    Paragraph::new(line).render(area, buf);
}

/// The footer: the focused panel's keys first, then the global ones, as many as fit; Tab, help
/// and quit always (and `Esc map` in a run opened from the sweep's map).
pub fn footer(view: &View, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    if view.app.view.overlay == crate::app::Overlay::Map {
        let keys = format!(" {}", keymap::hint(crate::app::Mode::Map, "  "));
        let line = fit::fit(
            vec![Span::styled(keys, t.faint())],
            area.width as usize,
            t.faint(),
        );
        Paragraph::new(line).render(area, buf);
        return;
    }
    let focus = view.app.view.focus;
    let always = |b: &crate::app::keymap::Binding| {
        matches!(
            b.action,
            crate::app::Action::ToggleHelp | crate::app::Action::Quit
        )
    };
    let label = |b: &crate::app::keymap::Binding| {
        // ←/→ nudge in the tuning panel (its title says ±10 %) and pan the plots elsewhere.
        let l = match (focus, &b.action) {
            (crate::app::Panel::Tuning, crate::app::Action::Left) => "−10%",
            (crate::app::Panel::Tuning, crate::app::Action::Right) => "+10%",
            _ => b.footer.unwrap_or(""),
        };
        let glue = if l.starts_with('/') { "" } else { " " };
        (format!("{}{glue}", key_label(&b.keys[0])), l)
    };
    let width = |(k, l): &(String, &str)| k.width() + l.width() + 2;
    let mut fixed: Vec<(String, &str)> = KEYMAP
        .iter()
        .filter(|b| b.footer.is_some() && always(b))
        .map(label)
        .collect();
    if view.app.back_to_map() {
        fixed.insert(0, ("Esc ".to_string(), "map"));
    }
    // Tab is the only way between the compact layout's tabs: its room is kept in every layout,
    // where it stands among the others.
    let tab = |b: &crate::app::keymap::Binding| b.action == crate::app::Action::FocusNext;
    let reserved: usize = KEYMAP
        .iter()
        .filter(|b| tab(b))
        .map(|b| width(&label(b)))
        .sum();
    let mut budget = (area.width as usize)
        .saturating_sub(fixed.iter().map(width).sum::<usize>())
        .saturating_sub(reserved);
    let mut chosen: Vec<(usize, (String, &str))> = Vec::new();
    let mine = KEYMAP
        .iter()
        .enumerate()
        .filter(|(_, b)| b.footer.is_some() && b.panels.contains(&focus));
    let global = KEYMAP
        .iter()
        .enumerate()
        .filter(|(_, b)| b.footer.is_some() && b.panels.is_empty() && !always(b));
    for (i, b) in mine.chain(global) {
        let e = label(b);
        if tab(b) {
            chosen.push((i, e));
        } else if width(&e) <= budget {
            budget -= width(&e);
            chosen.push((i, e));
        }
    }
    let mut spans = Vec::new();
    for (k, l) in chosen.into_iter().map(|(_, e)| e).chain(fixed) {
        spans.push(Span::styled(format!(" {k}"), t.strong()));
        spans.push(Span::styled(format!("{l} "), t.faint()));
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

//! The fuzzy rule base, live, for the selected joint: the rule table as a grid (rows em's
//! labels NB … PB, columns ėm's), each cell naming its output label and shaded by its firing
//! strength now (with the strength as a digit, so it reads without colour); the firing rules
//! with their strengths and output contributions, summing to τf; each input's membership
//! degrees; and a trail: each rule's summed strength over the last trajectory period, which
//! shows the part of the table the run uses against the part it never touches.

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Widget};
use unicode_width::UnicodeWidthStr;

use super::fit;
use super::{View, block};
use crate::fis::{Firing, SugenoSystem};

/// The rule base of the fuzzy controller the panel shows, and its inputs now.
pub struct Snapshot {
    /// The rule base.
    pub system: SugenoSystem,
    /// em and ėm of the selected joint at the last step.
    pub input: [f64; 2],
    /// τf the controller applied at that step (N·m).
    pub tau_f: f64,
    /// The rules that fire there.
    pub firing: Vec<Firing>,
    /// Per rule, its strength summed over the last trajectory period's samples.
    pub trail: Vec<f64>,
}

/// The snapshot of `view`'s selected joint, when a fuzzy controller runs and has stepped.
pub fn snapshot(view: &View) -> Option<Snapshot> {
    let app = view.app;
    let (kind, [em, dem, tau_f]) = view.fuzzy_source()?;
    let system = app.lab().scenario().ctl.fuzzy.rule_base()?;
    let j = app.view.joint;
    let rec = view.now(kind)?;
    let input = [rec.signals[em][j], rec.signals[dem][j]];
    let firing = system.firing(input[0], input[1]);
    let mut trail = vec![0.0; system.rules().len()];
    let now = app.history().last().map_or(0.0, |s| s.t_s);
    let period = app.periods().period_s();
    for s in app.history().between(now - period, now) {
        let (x, y) = (s.signal(kind, em, j), s.signal(kind, dem, j));
        if x.is_finite() && y.is_finite() {
            for f in system.firing(x, y) {
                trail[f.rule] += f.strength;
            }
        }
    }
    Some(Snapshot {
        system,
        input,
        tau_f: rec.signals[tau_f][j],
        firing,
        trail,
    })
}

/// The rule panel. Wide enough, the two grids and a legend share a band with the list below;
/// narrower, the grid now and its legend, the list, then the trail and its legend are stacked
/// (the trail only where the rows allow).
pub fn rules_panel(view: &View, focused: bool, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let app = view.app;
    let b = block(view, rules_title(view, area), focused);
    let inner = b.inner(area);
    b.render(area, buf);
    let Some(snap) = snapshot(view) else {
        // No step to show: not yet, or its controller has stopped.
        let why = match view.fuzzy_source().map(|(k, _)| (k, app.lab().status(k))) {
            Some((k, crate::sim::RunStatus::Diverged { t_s, .. })) => {
                format!("rules: {} diverged at t = {t_s:.3} s", k.label())
            }
            _ => "rules: after the first step".to_string(),
        };
        Paragraph::new(Span::styled(why, t.faint())).render(inner, buf);
        return;
    };
    let n0 = snap.system.inputs()[0].terms.len() as u16;
    let n1 = snap.system.inputs()[1].terms.len() as u16;
    // The grid now: row labels (3) and a 4-column cell per column (label and digit); the
    // trail: row labels and a 3-column cell (two bar glyphs).
    let sizes = Sizes {
        now_w: 3 + 4 * n1,
        trail_w: 3 + 3 * n1,
        band_h: n0 + 1,
    };
    if inner.width >= sizes.now_w + 1 + sizes.trail_w + 1 + 20 {
        side_by_side(view, &snap, sizes, inner, buf);
    } else {
        stacked(view, &snap, sizes, inner, buf);
    }
}

/// The rule panel's title: the joint and whose rules, and the longest note on what the grids
/// show that fits `area`.
fn rules_title(view: &View, area: Rect) -> Line<'static> {
    let t = view.theme;
    let who = view.fuzzy_source().map_or("", |(k, _)| k.label());
    let head = format!("Rules · joint {} · {who}", view.app.view.joint + 1);
    let tail = [
        " · now and over the last period ",
        " · now, last period ",
        " ",
    ]
    .into_iter()
    .find(|s| head.width() + s.width() + 4 <= area.width as usize)
    .unwrap_or("");
    Line::from(vec![
        Span::styled(head, t.strong()),
        Span::styled(tail, t.faint()),
    ])
}

/// The sizes of the rule panel's grids: the grid now's and the trail's widths, and the height
/// of a band holding one.
#[derive(Clone, Copy)]
struct Sizes {
    now_w: u16,
    trail_w: u16,
    band_h: u16,
}

/// How many rules fired over the last period, and how many there are.
fn fired(snap: &Snapshot) -> (usize, usize) {
    let used = snap.trail.iter().filter(|v| **v > 0.0).count();
    (used, snap.system.rules().len())
}

/// The wide layout: a band of the grid now, the trail and one legend, the list under it.
fn side_by_side(view: &View, snap: &Snapshot, s: Sizes, inner: Rect, buf: &mut Buffer) {
    let (used, total) = fired(snap);
    let [band, list] =
        Layout::vertical([Constraint::Length(s.band_h), Constraint::Min(0)]).areas(inner);
    let [now, trail, key] = Layout::horizontal([
        Constraint::Length(s.now_w + 1),
        Constraint::Length(s.trail_w + 1),
        Constraint::Min(0),
    ])
    .areas(band);
    grid(view, snap, now, buf);
    trail_grid(view, snap, trail, buf);
    let text = vec![
        "rows em, cols ėm".into(),
        "now: output and".into(),
        "strength · <5 %,".into(),
        "1…9 tenths, * ≥95 %".into(),
        "Σ: strength summed".into(),
        "over last period;".into(),
        "▁…█, · never fired".into(),
        format!("{used} of {total} fired"),
    ];
    legend(view, text, key, buf);
    let lines = list_lines(view, snap, list.width as usize);
    Paragraph::new(fit::fit_lines(
        lines,
        list.height as usize,
        view.theme.faint(),
    ))
    .render(list, buf);
}

/// The narrow layout, stacked: the grid now and its legend, the list, then the trail and its
/// legend where the rows allow (else the grid's legend counts the rules fired).
fn stacked(view: &View, snap: &Snapshot, s: Sizes, inner: Rect, buf: &mut Buffer) {
    let (used, total) = fired(snap);
    let lines = list_lines(view, snap, inner.width as usize);
    let list_h = (lines.len() as u16).min(inner.height.saturating_sub(s.band_h));
    let with_trail = inner.height >= 2 * s.band_h + list_h;
    let [now_band, list, trail_band] = Layout::vertical([
        Constraint::Length(s.band_h),
        Constraint::Length(list_h),
        Constraint::Length(if with_trail { s.band_h } else { 0 }),
    ])
    .areas(inner);
    let [now, now_legend] =
        Layout::horizontal([Constraint::Length(s.now_w + 1), Constraint::Min(0)]).areas(now_band);
    grid(view, snap, now, buf);
    let mut text = legend_now();
    if !with_trail {
        text.push(format!("{used} of {total} fired"));
        text.push("over last period".into());
    }
    legend(view, text, now_legend, buf);
    Paragraph::new(fit::fit_lines(
        lines,
        list.height as usize,
        view.theme.faint(),
    ))
    .render(list, buf);
    if with_trail {
        let [trail, trail_legend] =
            Layout::horizontal([Constraint::Length(s.trail_w + 1), Constraint::Min(0)])
                .areas(trail_band);
        trail_grid(view, snap, trail, buf);
        legend(view, legend_trail(used, total), trail_legend, buf);
    }
}

/// What the grid now says, in lines of at most 16 characters.
fn legend_now() -> Vec<String> {
    vec![
        "rows em".into(),
        "columns ėm".into(),
        "cell: output".into(),
        "and strength:".into(),
        "· under 5 %".into(),
        "1…9 tenths".into(),
        "* 95 % and up".into(),
    ]
}

/// What the trail says.
fn legend_trail(used: usize, total: usize) -> Vec<String> {
    vec![
        "Σ: strength summed".into(),
        "over the last period".into(),
        "▁…█ up to the most".into(),
        "· never fired".into(),
        format!("{used} of {total} fired"),
    ]
}

/// Legend lines, each cut to the width (a cut line ends in `…`), as many as there are rows.
fn legend(view: &View, text: Vec<String>, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let w = area.width as usize;
    if w < 6 {
        return;
    }
    let lines: Vec<Line> = text
        .into_iter()
        .take(area.height as usize)
        .map(|s| fit::fit(vec![Span::styled(s, t.faint())], w, t.faint()))
        .collect();
    Paragraph::new(lines).render(area, buf);
}

/// The label header and row labels of a grid whose cells are `cell` columns wide; the x of
/// column `c`'s cell.
fn frame(view: &View, snap: &Snapshot, corner: &str, cell: u16, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let (in0, in1) = (&snap.system.inputs()[0], &snap.system.inputs()[1]);
    buf.set_stringn(area.x, area.y, format!("{corner:<3}"), 3, t.faint());
    for (c, term) in in1.terms.iter().enumerate() {
        let x = area.x + 3 + cell * c as u16;
        if x + cell - 1 > area.right() {
            break;
        }
        let label = format!("{:>w$}", short(&term.name), w = cell as usize - 1);
        buf.set_stringn(x, area.y, label, cell as usize - 1, t.faint());
    }
    for (row, term) in in0.terms.iter().enumerate() {
        let y = area.y + 1 + row as u16;
        if y >= area.bottom() {
            break;
        }
        buf.set_stringn(area.x, y, format!("{:<3}", short(&term.name)), 3, t.faint());
    }
}

/// The rule of cell (`row`, `col`), if the table has one.
fn rule_at(sys: &SugenoSystem, row: usize, col: usize) -> Option<usize> {
    sys.rules().iter().position(|r| r.inputs == [row, col])
}

/// The grid now: each cell its output label and its strength as a digit, shaded by strength.
fn grid(view: &View, snap: &Snapshot, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let sys = &snap.system;
    if area.height < 2 {
        return;
    }
    frame(view, snap, "now", 4, area, buf);
    let mut strength = vec![0.0; sys.rules().len()];
    for f in &snap.firing {
        strength[f.rule] = f.strength;
    }
    for row in 0..sys.inputs()[0].terms.len() {
        let y = area.y + 1 + row as u16;
        if y >= area.bottom() {
            break;
        }
        for col in 0..sys.inputs()[1].terms.len() {
            let x = area.x + 3 + 4 * col as u16;
            if x + 3 > area.right() {
                break;
            }
            let Some(r) = rule_at(sys, row, col) else {
                continue;
            };
            let w = strength[r];
            let out = &sys.output().terms[sys.rules()[r].output].name;
            let style = if w <= 0.0 {
                t.faint()
            } else if t.mode == crate::ui::ColorMode::Mono {
                Style::new().add_modifier(Modifier::REVERSED | Modifier::BOLD)
            } else {
                let (_, st) = t.level(w);
                st.add_modifier(Modifier::BOLD)
            };
            buf.set_stringn(
                x,
                y,
                format!("{:>2}{}", short(out), crate::fmt::strength_digit(w)),
                3,
                style,
            );
        }
    }
}

/// The trail: each cell two bar glyphs of its strength summed over the last period, against
/// the most used cell's; `·` for a rule that did not fire.
fn trail_grid(view: &View, snap: &Snapshot, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let sys = &snap.system;
    if area.height < 2 {
        return;
    }
    frame(view, snap, "Σ", 3, area, buf);
    let top = snap.trail.iter().cloned().fold(0.0, f64::max);
    for row in 0..sys.inputs()[0].terms.len() {
        let y = area.y + 1 + row as u16;
        if y >= area.bottom() {
            break;
        }
        for col in 0..sys.inputs()[1].terms.len() {
            let x = area.x + 3 + 3 * col as u16;
            if x + 2 > area.right() {
                break;
            }
            let Some(r) = rule_at(sys, row, col) else {
                continue;
            };
            let v = snap.trail[r];
            if v > 0.0 && top > 0.0 {
                let (ch, st) = t.level(v / top);
                buf.set_stringn(x, y, format!("{ch}{ch}"), 2, st);
            } else {
                buf.set_stringn(x, y, " ·", 2, t.faint());
            }
        }
    }
}

/// A label in two characters (`NB`, `ZO`, … or the first two of a longer name).
fn short(name: &str) -> String {
    name.chars().take(2).collect()
}

/// The sum of the contributions against τf (first, so it stays when rows are short); the firing
/// rules, strongest first, with strength w, output value z and contribution; and the degrees of
/// each input (on one line when it fits, else one each).
fn list_lines<'a>(view: &View, snap: &Snapshot, width: usize) -> Vec<Line<'a>> {
    let t = view.theme;
    let sys = &snap.system;
    let mut lines = Vec::new();
    let mut firing = snap.firing.clone();
    firing.sort_by(|a, b| b.strength.total_cmp(&a.strength));
    let sum: f64 = snap.firing.iter().map(|f| f.contribution).sum();
    let how = match sys.defuzzifier() {
        crate::fis::Defuzzifier::WeightedAverage => "Σ w·z/Σ w",
        crate::fis::Defuzzifier::WeightedSum => "Σ w·z",
    };
    lines.push(fit::fit(
        vec![
            Span::styled(format!("{how} = {:+.2} N·m", sum), t.strong()),
            Span::styled("  τf applied ", t.faint()),
            Span::raw(format!("{:+.2}", snap.tau_f)),
        ],
        width,
        t.faint(),
    ));
    for f in &firing {
        let r = &sys.rules()[f.rule];
        let z = sys.output().terms[r.output].value;
        lines.push(fit::fit(
            vec![
                Span::raw(sys.rule_name(f.rule)),
                Span::styled("  w ", t.faint()),
                Span::raw(format!("{:.3}", f.strength)),
                Span::styled("  z ", t.faint()),
                Span::raw(format!("{z:+.0}")),
                Span::styled("  → ", t.faint()),
                Span::raw(format!("{:+.2} N·m", f.contribution)),
            ],
            width,
            t.faint(),
        ));
    }
    let mut per_input: Vec<Vec<Span>> = Vec::new();
    for (i, name) in ["em", "ėm"].iter().enumerate() {
        let degrees = sys.degrees(i, snap.input[i]);
        let mut parts = vec![Span::styled(
            format!("{name} {}: ", crate::fmt::sci_signed(snap.input[i])),
            t.faint(),
        )];
        for (k, d) in degrees.iter().enumerate() {
            if *d > 0.0 {
                parts.push(Span::raw(format!(
                    "{} {:.3} ",
                    sys.inputs()[i].terms[k].name,
                    d
                )));
            }
        }
        per_input.push(parts);
    }
    let one: usize = per_input.iter().flatten().map(Span::width).sum::<usize>() + 2;
    if one <= width {
        let mut parts = per_input.remove(0);
        parts.push(Span::styled("│ ", t.faint()));
        parts.extend(per_input.remove(0));
        lines.push(Line::from(parts));
    } else {
        for parts in per_input {
            lines.push(fit::fit(parts, width, t.faint()));
        }
    }
    lines
}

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

use super::plots::sci;
use super::text::fit;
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
    let system = app.lab().scenario().fuzzy.rule_base()?;
    let j = app.joint;
    let rec = app.lab().last_step()?.get(kind)?;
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

/// The strength `w` as one character: `·` below 5 %, `1`…`9` for tenths, `*` from 95 %.
fn digit(w: f64) -> char {
    if w < 0.05 {
        '·'
    } else if w >= 0.95 {
        '*'
    } else {
        char::from_digit(((w * 10.0).round() as u32).clamp(1, 9), 10).unwrap_or('?')
    }
}

/// The rule panel.
pub fn rules_panel(view: &View, focused: bool, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let app = view.app;
    let who = view.fuzzy_source().map_or("", |(k, _)| k.label());
    let title = Line::from(vec![
        Span::styled(
            format!("Rules · joint {} · {who}", app.joint + 1),
            t.strong(),
        ),
        Span::styled(" now · trail over the last period ", t.faint()),
    ]);
    let b = block(view, title, focused);
    let inner = b.inner(area);
    b.render(area, buf);
    let Some(snap) = snapshot(view) else {
        Paragraph::new(Span::styled("rules: after the first step", t.faint())).render(inner, buf);
        return;
    };
    let n0 = snap.system.inputs()[0].terms.len();
    let n1 = snap.system.inputs()[1].terms.len();
    // A grid is its row labels (3) and one 4-column cell per column.
    let grid_w = 3 + 4 * n1 as u16;
    let two_grids = inner.width >= 2 * grid_w + 30 && inner.height as usize >= n0 + 2;
    let [grids, list] = if two_grids {
        Layout::horizontal([Constraint::Length(2 * grid_w + 2), Constraint::Min(0)]).areas(inner)
    } else {
        Layout::horizontal([Constraint::Length(grid_w + 1), Constraint::Min(0)]).areas(inner)
    };
    let [now_area, trail_area] = if two_grids {
        Layout::horizontal([Constraint::Length(grid_w + 1), Constraint::Min(0)]).areas(grids)
    } else {
        [grids, Rect::default()]
    };
    grid(view, &snap, false, now_area, buf);
    if two_grids {
        grid(view, &snap, true, trail_area, buf);
    }
    let lines = list_lines(view, &snap, list.width as usize);
    Paragraph::new(super::plots::fit_lines(
        lines,
        list.height as usize,
        t.faint(),
    ))
    .render(list, buf);
}

/// One grid: the rule table, shaded by strength now, or (`trail`) by summed strength over the
/// last period.
fn grid(view: &View, snap: &Snapshot, trail: bool, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let sys = &snap.system;
    let (in0, in1) = (&sys.inputs()[0], &sys.inputs()[1]);
    let n1 = in1.terms.len();
    if area.height < 2 {
        return;
    }
    let head = if trail { "last period" } else { "now" };
    let mut strength = vec![0.0; sys.rules().len()];
    if trail {
        let top = snap.trail.iter().cloned().fold(0.0, f64::max);
        for (r, v) in snap.trail.iter().enumerate() {
            strength[r] = if top > 0.0 { v / top } else { 0.0 };
        }
    } else {
        for f in &snap.firing {
            strength[f.rule] = f.strength;
        }
    }
    // Header: ėm's labels.
    buf.set_stringn(area.x, area.y, format!("{head:<3}"), 3, t.faint());
    for (c, term) in in1.terms.iter().enumerate() {
        let x = area.x + 3 + 4 * c as u16;
        if x + 3 > area.right() {
            break;
        }
        buf.set_stringn(x, area.y, format!("{:>3}", short(&term.name)), 3, t.faint());
    }
    for (row, term) in in0.terms.iter().enumerate() {
        let y = area.y + 1 + row as u16;
        if y >= area.bottom() {
            break;
        }
        buf.set_stringn(area.x, y, format!("{:<3}", short(&term.name)), 3, t.faint());
        for c in 0..n1 {
            let x = area.x + 3 + 4 * c as u16;
            if x + 3 > area.right() {
                break;
            }
            let Some(r) = sys.rules().iter().position(|r| r.inputs == [row, c]) else {
                continue;
            };
            let w = strength[r];
            let out = &sys.output().terms[sys.rules()[r].output].name;
            let (mark, style) = if trail {
                let (ch, st) = t.heat(2.0 * w - 1.0);
                (if snap.trail[r] > 0.0 { ch } else { '·' }, st)
            } else {
                let st = if w > 0.0 {
                    let (_, st) = t.heat(2.0 * w - 1.0);
                    st.add_modifier(Modifier::BOLD)
                } else {
                    Style::new()
                };
                (digit(w), st)
            };
            let text = format!("{:>2}{mark}", short(out));
            let style = if !trail && w > 0.0 && t.mode == crate::ui::ColorMode::Mono {
                Style::new().add_modifier(Modifier::REVERSED | Modifier::BOLD)
            } else {
                style
            };
            buf.set_stringn(x, y, text, 3, style);
        }
    }
    let label_y = area.y + 1 + in0.terms.len() as u16;
    if label_y < area.bottom() {
        let note = if trail {
            "▁…█ share of the period · never"
        } else {
            "rows em, columns ėm; digit: strength"
        };
        buf.set_stringn(area.x, label_y, note, area.width as usize, t.faint());
    }
}

/// A label in two characters (`NB`, `ZO`, … or the first two of a longer name).
fn short(name: &str) -> String {
    name.chars().take(2).collect()
}

/// The firing rules with strength and contribution, their sum against τf, and the degrees.
fn list_lines<'a>(view: &View, snap: &Snapshot, width: usize) -> Vec<Line<'a>> {
    let t = view.theme;
    let sys = &snap.system;
    let mut lines = Vec::new();
    let mut firing = snap.firing.clone();
    firing.sort_by(|a, b| b.strength.total_cmp(&a.strength));
    lines.push(fit(
        vec![Span::styled("firing   strength  → N·m", t.faint())],
        width,
        t.faint(),
    ));
    for f in &firing {
        let r = &sys.rules()[f.rule];
        let z = sys.output().terms[r.output].value;
        lines.push(fit(
            vec![Span::raw(format!(
                "{} {:.3} ×{:+.0} = {:+.1}",
                sys.rule_name(f.rule),
                f.strength,
                z,
                f.contribution
            ))],
            width,
            t.faint(),
        ));
    }
    let sum: f64 = snap.firing.iter().map(|f| f.contribution).sum();
    lines.push(fit(
        vec![Span::styled(
            format!("Σ {:+.2} N·m = τf {:+.2}", sum, snap.tau_f),
            t.strong(),
        )],
        width,
        t.faint(),
    ));
    for (i, name) in ["em", "ėm"].iter().enumerate() {
        let degrees = sys.degrees(i, snap.input[i]);
        let mut parts = vec![Span::styled(
            format!("{name} {} ", sci(snap.input[i])),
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
        lines.push(fit(parts, width, t.faint()));
    }
    let used = snap.trail.iter().filter(|v| **v > 0.0).count();
    lines.push(fit(
        vec![Span::styled(
            format!("last period: {used} of {} rules fired", sys.rules().len()),
            t.faint(),
        )],
        width,
        t.faint(),
    ));
    lines
}

//! The arm itself: both links of every shown controller's arm at the current t (they run in
//! lockstep on identical plants), the desired pose qd(t) as a dotted ghost, the tip's trail
//! over the last [`TRAIL_S`] s, and a `✂` on a joint whose torque was clamped in the last step.
//!
//! Lengths are the plant's kinematic lengths `r1`, `r2` (the point masses sit at the link ends,
//! [`PlantParams::joint_positions`]); angles from
//! the horizontal, q2 relative to link 1, y up. World units are metres on both axes (a cell is
//! taken as twice as tall as wide), the view the whole reach r1 + r2 around the shoulder.
//!
//! The links and trails are drawn on ratatui's `Canvas`, each controller in its own layer with
//! its plot marker (its own shape at 16 colours and none) and colour; the ghost, the joints and
//! the marks are written into the cells after it: each controller's elbow and tip carry its
//! registry marker shape (`●` `■` `▲` `◆` `▼`), so the arms differ by glyph in every mode.

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::canvas::{Canvas, Context, Line as Segment, Points};
use ratatui::widgets::{Block, Paragraph, Widget};

use super::theme::{ColorMode, Theme, cube};
use super::{View, block, fit, plots};
use crate::app::trail::TRAIL_S;
use crate::sim::ControllerKind;
use crate::sim::controller::MarkerShape;
use crate::sim::plant::PlantParams;

/// The readouts beside the drawing need this many columns.
const SIDE_W: u16 = 30;
/// The view's margin around the reach.
const MARGIN: f64 = 1.08;

/// Inside the panel at `area`: the drawing, and where the keys go, beside it (the readouts,
/// when the panel is wider than the drawing needs) or as one line under it. `None` when the
/// panel has no room inside.
pub fn areas(area: Rect) -> Option<(Rect, Rect)> {
    let inner = Block::bordered().inner(area);
    if inner.width < 4 || inner.height < 3 {
        return None;
    }
    let square = inner.height.saturating_mul(2);
    if inner.width >= square + SIDE_W {
        let [d, s] =
            Layout::horizontal([Constraint::Length(square), Constraint::Min(0)]).areas(inner);
        Some((d, s))
    } else {
        let [d, legend] =
            Layout::vertical([Constraint::Min(0), Constraint::Length(1)]).areas(inner);
        Some((d, legend))
    }
}

/// One controller's arm now.
struct Pose {
    kind: ControllerKind,
    /// q at the current t (rad).
    q: [f64; 2],
    /// Whether each joint's torque was clamped in the last step.
    clamped: [bool; 2],
    /// The controller diverged and was stopped (its pose is where it stopped).
    stopped: bool,
}

impl Pose {
    fn drawable(&self) -> bool {
        self.q.iter().all(|v| v.is_finite())
    }
}

fn poses(view: &View) -> Vec<Pose> {
    let lab = view.app.lab();
    view.shown
        .iter()
        .filter_map(|&kind| {
            let run = lab.run(kind)?;
            Some(Pose {
                kind,
                q: run.state().q.into(),
                clamped: view.now(kind).map_or([false; 2], |r| r.clamped),
                stopped: run.diverged(),
            })
        })
        .collect()
}

/// World (m) to cells of one drawing area: bounds as the canvas takes them.
#[derive(Clone, Copy)]
struct Frame {
    x: [f64; 2],
    y: [f64; 2],
    area: Rect,
}

impl Frame {
    /// The reach `reach` around the shoulder, metres equal on both axes; `None` when nothing
    /// sensible can be drawn (no room, a reach that is no positive finite number).
    fn new(reach: f64, area: Rect) -> Option<Frame> {
        let s = reach * MARGIN;
        if !(s.is_finite() && s > 0.0) || area.width < 2 || area.height < 2 {
            return None;
        }
        let (w, h) = (f64::from(area.width), 2.0 * f64::from(area.height));
        let (sx, sy) = if w >= h {
            (s * w / h, s)
        } else {
            (s, s * h / w)
        };
        Some(Frame {
            x: [-sx, sx],
            y: [-sy, sy],
            area,
        })
    }

    /// The cell a point falls in (as the canvas's Braille grid rounds it), `None` outside.
    fn cell(&self, p: [f64; 2]) -> Option<(u16, u16)> {
        let [x0, x1] = self.x;
        let [y0, y1] = self.y;
        if !(p[0] >= x0 && p[0] <= x1 && p[1] >= y0 && p[1] <= y1) {
            return None;
        }
        let (w, h) = (f64::from(self.area.width), f64::from(self.area.height));
        let dx = ((p[0] - x0) * (2.0 * w - 1.0) / (x1 - x0)).round() / 2.0;
        let dy = ((y1 - p[1]) * (4.0 * h - 1.0) / (y1 - y0)).round() / 4.0;
        let col = (dx.floor() as u16).min(self.area.width - 1);
        let row = (dy.floor() as u16).min(self.area.height - 1);
        Some((self.area.x + col, self.area.y + row))
    }
}

/// The arm panel of `view` in `area`.
pub fn arm_panel(view: &View, focused: bool, area: Rect, buf: &mut Buffer) {
    let plant = view.app.lab().scenario().plant;
    let t = view.theme;
    let lengths = format!(
        " · r1 {} m, r2 {} m",
        crate::fmt::num(plant.r1),
        crate::fmt::num(plant.r2)
    );
    let groups = vec![
        vec![Span::styled("Arm", t.strong())],
        vec![Span::raw(lengths)],
        vec![Span::raw(format!(
            " · trail {} s",
            crate::fmt::num(TRAIL_S)
        ))],
        vec![Span::raw(" ")],
    ];
    let title = fit::fit_groups(groups, usize::from(area.width.saturating_sub(3)), t.faint());
    let b = block(view, title, focused);
    b.render(area, buf);
    let Some((drawing, keys)) = areas(area) else {
        return;
    };
    let poses = poses(view);
    if keys.height > 1 {
        readouts(view, &poses, keys, buf);
    } else {
        legend_line(view, &poses, keys, buf);
    }
    let Some(frame) = Frame::new(plant.r1 + plant.r2, drawing) else {
        Paragraph::new(Span::styled("no room to draw the arm", view.theme.faint()))
            .render(drawing, buf);
        return;
    };
    draw(view, &plant, &poses, frame, buf);
}

/// The drawing: trails and links on the canvas, then the ghost under them and the joints on top.
fn draw(view: &View, plant: &PlantParams, poses: &[Pose], frame: Frame, buf: &mut Buffer) {
    let t = view.theme;
    let lab = view.app.lab();
    let trails: Vec<Vec<(f64, f64)>> = poses
        .iter()
        .map(|p| {
            view.app
                .session()
                .trail()
                .of(p.kind)
                .filter(|q| q.iter().all(|v| v.is_finite()))
                .map(|q| {
                    let [_, tip] = plant.joint_positions(*q);
                    (tip[0], tip[1])
                })
                .collect()
        })
        .collect();
    Canvas::default()
        .x_bounds(frame.x)
        .y_bounds(frame.y)
        .marker(t.marker)
        .paint(|ctx| {
            // In reverse display order, so the first controller lies on top.
            for (p, trail) in poses.iter().zip(&trails).rev() {
                links(ctx, t, plant, p, trail);
            }
        })
        .render(frame.area, buf);
    let qd = lab.scenario().trajectory.at(lab.time_s()).q;
    ghost(t, plant, [qd[0], qd[1]], frame, buf);
    let mark = |p: [f64; 2], c: char, style: Style, buf: &mut Buffer| {
        if let Some(xy) = frame.cell(p) {
            buf[xy].set_char(c).set_style(style);
        }
    };
    mark([0.0, 0.0], '◎', t.faint(), buf);
    for p in poses.iter().rev().filter(|p| p.drawable()) {
        let [elbow, tip] = plant.joint_positions(p.q);
        let (glyph, style) = (shape_glyph(p.kind), t.series(p.kind));
        mark(tip, glyph, style, buf);
        mark(elbow, glyph, style, buf);
    }
    // The clamp marks over every glyph: at the elbow for joint 2, on link 1 for joint 1.
    for p in poses.iter().filter(|p| p.drawable()) {
        let [elbow, _] = plant.joint_positions(p.q);
        if p.clamped[1] {
            mark(elbow, '✂', t.alarm(), buf);
        }
        if p.clamped[0] {
            mark([0.45 * elbow[0], 0.45 * elbow[1]], '✂', t.alarm(), buf);
        }
    }
}

/// One controller's layer: its tip's trail (dimmer where the palette allows) and its links.
fn links(ctx: &mut Context, t: &Theme, plant: &PlantParams, p: &Pose, trail: &[(f64, f64)]) {
    ctx.marker(t.series_marker(p.kind));
    let colour = t.series(p.kind).fg.unwrap_or(Color::Reset);
    ctx.draw(&Points::new(trail, dim(t, p.kind).unwrap_or(colour)));
    if p.drawable() {
        let [e, tip] = plant.joint_positions(p.q);
        ctx.draw(&Segment::new(0.0, 0.0, e[0], e[1], colour));
        ctx.draw(&Segment::new(e[0], e[1], tip[0], tip[1], colour));
    }
}

/// The controller's colour darkened, for its trail (smooth palettes only).
fn dim(t: &Theme, kind: ControllerKind) -> Option<Color> {
    let [r, g, b] = kind.style().rgb.map(|v| (f64::from(v) * 0.55) as u8);
    match t.mode {
        ColorMode::TrueColor => Some(Color::Rgb(r, g, b)),
        ColorMode::Indexed256 => Some(Color::Indexed(cube((r, g, b)))),
        _ => None,
    }
}

/// The desired pose: its links dotted (`·`) in the cells nothing else took, its tip `○`.
fn ghost(t: &Theme, plant: &PlantParams, qd: [f64; 2], frame: Frame, buf: &mut Buffer) {
    if !qd.iter().all(|v| v.is_finite()) {
        return;
    }
    let [elbow, tip] = plant.joint_positions(qd);
    for (a, b) in [([0.0, 0.0], elbow), (elbow, tip)] {
        // Two samples a cell along the longer axis (the frame's cells are this wide in metres).
        let cw = (frame.x[1] - frame.x[0]) / f64::from(frame.area.width);
        let n = ((b[0] - a[0]).abs().max((b[1] - a[1]).abs() / 2.0) / cw * 2.0).ceil();
        let n = if n.is_finite() {
            n.clamp(1.0, 4096.0)
        } else {
            1.0
        } as usize;
        for i in 0..=n {
            let u = i as f64 / n as f64;
            let p = [a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])];
            if let Some(xy) = frame.cell(p) {
                let cell = &mut buf[xy];
                if cell.symbol() == " " {
                    cell.set_char('·').set_style(t.faint());
                }
            }
        }
    }
    if let Some(xy) = frame.cell(tip) {
        buf[xy].set_char('○').set_style(t.faint());
    }
}

/// The glyph of a controller's joints: its registry marker shape.
pub fn shape_glyph(kind: ControllerKind) -> char {
    match kind.style().marker {
        MarkerShape::Circle => '●',
        MarkerShape::Square => '■',
        MarkerShape::Triangle => '▲',
        MarkerShape::Diamond => '◆',
        MarkerShape::TriangleDown => '▼',
    }
}

/// A controller's key: its plot marker, short name and joint glyph, then its marks.
fn key<'a>(view: &View, p: &Pose) -> Vec<Span<'a>> {
    let t = view.theme;
    let mut spans = vec![
        plots::legend(view, p.kind, p.kind.short().to_string()),
        Span::styled(format!(" {}", shape_glyph(p.kind)), t.series(p.kind)),
    ];
    for j in 0..2 {
        if p.clamped[j] {
            spans.push(Span::styled(format!(" ✂j{}", j + 1), t.alarm()));
        }
    }
    if p.stopped {
        spans.push(Span::styled(" ✗ stopped", t.alarm()));
    }
    spans
}

fn angle(v: f64) -> String {
    if v.is_finite() && v.abs() < 1e4 {
        format!("{v:+.3}")
    } else {
        crate::fmt::short(v)
    }
}

/// One line under the drawing: every controller's key, then the ghost's.
fn legend_line(view: &View, poses: &[Pose], area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let mut groups: Vec<Vec<Span>> = poses
        .iter()
        .map(|p| {
            let mut g = key(view, p);
            g.push(Span::raw("  "));
            g
        })
        .collect();
    groups.push(vec![Span::styled("· ○ desired", t.faint())]);
    fit::fit_groups(groups, usize::from(area.width), t.faint()).render(area, buf);
}

/// Beside the drawing: the desired angles, then each controller's key and angles.
fn readouts(view: &View, poses: &[Pose], area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let lab = view.app.lab();
    let qd = lab.scenario().trajectory.at(lab.time_s()).q;
    let qs = |q: [f64; 2]| format!("  q {} {} rad", angle(q[0]), angle(q[1]));
    let mut lines = vec![
        Line::from(Span::styled("· ○ desired", t.faint())),
        Line::from(Span::styled(qs([qd[0], qd[1]]), t.faint())),
    ];
    for p in poses {
        lines.push(Line::from(key(view, p)));
        lines.push(Line::from(qs(p.q)));
    }
    lines.push(Line::from(Span::styled(
        "✂ a torque clamped this step",
        t.faint(),
    )));
    let width = usize::from(area.width);
    let lines: Vec<Line> = lines
        .into_iter()
        .map(|l| fit::fit(l.spans, width, t.faint()))
        .collect();
    Paragraph::new(fit::fit_lines(lines, usize::from(area.height), t.faint())).render(area, buf);
}

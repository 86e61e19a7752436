//! The fuzzy rule surface τf(em, ėm) as a heatmap: em along x (left = −1/Ge), ėm along y
//! (bottom = −1/Gde), a legend with the numeric scale, and each joint's operating point with a
//! short trail. The sampled surface is cached until the fuzzy gains or the panel size change. An
//! imported fuzzy controller (`[fuzzy] file`) is drawn the same way, over a window that holds its
//! input ranges, its file named in the title.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::Widget;
use unicode_width::UnicodeWidthStr;

use super::theme::Theme;
use super::{View, block};
use crate::sim::ControllerKind;
use crate::sim::fuzzy::{FuzzyParams, Surface};

/// The last sampled surface and what it was sampled for.
#[derive(Default)]
pub struct SurfaceCache {
    key: Option<(FuzzyParams, usize, usize)>,
    surface: Option<Surface>,
}

impl SurfaceCache {
    /// The surface of `f` (the built-in table, or the system it imports) on an `nx × ny` grid,
    /// sampled again only when something changed.
    pub fn get(&mut self, f: &FuzzyParams, nx: usize, ny: usize) -> &Surface {
        let fresh = matches!(&self.key, Some((k, x, y)) if k == f && (*x, *y) == (nx, ny));
        if !fresh || self.surface.is_none() {
            self.surface = Some(f.law().surface(nx, ny));
            self.key = Some((f.clone(), nx, ny));
        }
        self.surface.as_ref().expect("just sampled")
    }
}

/// Samples of the trail: every this many history samples…
const TRAIL_STRIDE: usize = 4;
/// …this many of them.
const TRAIL_LEN: usize = 12;
/// Width of the y-axis labels.
const Y_LABEL_W: u16 = 7;

/// The grid cell of (em, ėm) in a `nx × ny` plot (column from the left, row from the top).
pub fn cell_of(s: &Surface, em: f64, dem: f64, nx: usize, ny: usize) -> Option<(usize, usize)> {
    if !(em.is_finite() && dem.is_finite()) || nx == 0 || ny == 0 {
        return None;
    }
    let u = ((em / s.em_max).clamp(-1.0, 1.0) + 1.0) / 2.0;
    let v = ((dem / s.emd_max).clamp(-1.0, 1.0) + 1.0) / 2.0;
    let c = (u * (nx - 1) as f64).round() as usize;
    let r = (v * (ny - 1) as f64).round() as usize;
    Some((c.min(nx - 1), ny - 1 - r.min(ny - 1)))
}

/// The surface panel: a title, then (when the panel holds it) the legend, the sampled cells
/// with their axes, the joints' trails and operating points, and the points as numbers.
pub fn surface_panel(
    view: &View,
    cache: &mut SurfaceCache,
    focused: bool,
    area: Rect,
    buf: &mut Buffer,
) {
    let fuzzy = &view.app.lab().scenario().ctl.fuzzy;
    let b = block(view, surface_title(view, fuzzy, area), focused);
    let inner = b.inner(area);
    b.render(area, buf);
    // Rows: legend, plot…, x axis labels, operating points (one line per joint when room).
    let point_rows: u16 = if inner.height >= 10 { 2 } else { 1 };
    if inner.height < 4 + point_rows || inner.width < Y_LABEL_W + 10 {
        return;
    }
    let plot = Rect {
        x: inner.x + Y_LABEL_W,
        y: inner.y + 1,
        width: inner.width - Y_LABEL_W,
        height: inner.height - 2 - point_rows,
    };
    let s = cache.get(fuzzy, plot.width as usize, plot.height as usize);
    legend(view.theme, s, inner, buf);
    cells(view.theme, s, plot, buf);
    axes(view.theme, s, inner, plot, buf);
    // Trails, then the points, of fuzzy + FNN (or of the fuzzy controller alone when fuzzy +
    // FNN does not run).
    let Some((kind, slots)) = view.fuzzy_source() else {
        return;
    };
    let last = view.now(kind);
    let sig = |slot: usize, j: usize| last.map_or(f64::NAN, |r| r.signals[slot][j]);
    trails_and_points(view, s, kind, slots, &sig, plot, buf);
    // Operating points as numbers, under the x labels.
    let rows = Rect {
        y: plot.y + plot.height + 1,
        height: point_rows,
        ..inner
    };
    readout(view, slots, &sig, rows, buf);
}

/// The panel's title. An imported controller names its file; the title drops the axis note
/// (the axes are labelled) before the file name would be cut at the border.
fn surface_title(view: &View, fuzzy: &FuzzyParams, area: Rect) -> Line<'static> {
    let t = view.theme;
    let room = usize::from(area.width.saturating_sub(4));
    let mut title = vec![];
    match &fuzzy.file {
        None => title.push(Span::styled(
            "Rule surface τf(em, ėm) · x = em, y = ėm",
            t.strong(),
        )),
        Some(file) => {
            let name = std::path::Path::new(file)
                .file_name()
                .map_or_else(|| file.clone(), |n| n.to_string_lossy().into_owned());
            let name = format!(" · {}", crate::fmt::printable(&name));
            let head = [
                "Rule surface τf(em, ėm) · x = em, y = ėm",
                "Rule surface τf(em, ėm)",
                "τf(em, ėm)",
            ]
            .into_iter()
            .find(|h| h.width() + name.width() <= room)
            .unwrap_or("τf");
            title.push(Span::styled(head, t.strong()));
            title.push(Span::styled(name, t.faint()));
        }
    }
    Line::from(title)
}

/// The legend on the first row of `inner`: the scale, low to high, with its numbers.
fn legend(t: &Theme, s: &Surface, inner: Rect, buf: &mut Buffer) {
    let mut x = inner.x;
    let y = inner.y;
    buf.set_string(x, y, "ėm ↑  ", t.strong());
    x += 6;
    let low = format!("{} ", compact(-s.gu));
    buf.set_string(x, y, &low, Style::new());
    x += low.width() as u16;
    // Where no rule fires (an imported controller that leaves part of the window uncovered)
    // τf is undefined: drawn as NO_RULE, never as a colour of the scale, which would read 0.
    // The legend says so, the ramp shortened to make room.
    let uncovered = s.values.iter().any(|v| v.is_nan());
    let note = format!(" {NO_RULE} no rule");
    let reserve = if uncovered { note.width() as u16 } else { 0 };
    let steps = 16u16.min(inner.right().saturating_sub(x + 14 + reserve));
    for k in 0..steps {
        let v = -1.0 + 2.0 * (f64::from(k) + 0.5) / f64::from(steps);
        let (ch, st) = t.heat(v);
        buf[(x + k, y)].set_char(ch).set_style(st);
    }
    x += steps;
    let scale = format!(" {} N·m", compact(s.gu));
    buf.set_string(x, y, &scale, Style::new());
    x += scale.width() as u16;
    if uncovered && x + note.width() as u16 <= inner.right() {
        buf.set_string(x, y, &note, t.faint());
    }
}

/// The surface's magnitude scale: |gu|, never zero.
fn scale_of(s: &Surface) -> f64 {
    s.gu.abs().max(f64::MIN_POSITIVE)
}

/// The sampled cells, one a character of `plot` (ėm up).
fn cells(t: &Theme, s: &Surface, plot: Rect, buf: &mut Buffer) {
    let (nx, ny) = (plot.width as usize, plot.height as usize);
    let gu = scale_of(s);
    for r in 0..ny {
        for c in 0..nx {
            let v = s.at(c, ny - 1 - r);
            let cell = &mut buf[(plot.x + c as u16, plot.y + r as u16)];
            if v.is_nan() {
                cell.set_char(NO_RULE).set_style(t.faint());
            } else {
                let (ch, st) = t.heat(v / gu);
                cell.set_char(ch).set_style(st);
            }
        }
    }
}

/// The axes' labels: ėm's left of `plot` (top, middle, bottom), em's under it.
fn axes(t: &Theme, s: &Surface, inner: Rect, plot: Rect, buf: &mut Buffer) {
    // y labels: top, middle, bottom.
    let label = |v: f64| format!("{v:>+6.2}");
    buf.set_string(inner.x, plot.y, label(s.emd_max), t.faint());
    buf.set_string(
        inner.x,
        plot.y + plot.height - 1,
        label(-s.emd_max),
        t.faint(),
    );
    if plot.height >= 5 {
        buf.set_string(inner.x, plot.y + plot.height / 2, " rad/s", t.faint());
    }
    // x labels.
    let xl = plot.y + plot.height;
    let left = format!("{:+.3}", -s.em_max);
    let right = format!("{:+.3}", s.em_max);
    buf.set_string(plot.x, xl, &left, t.faint());
    let mid = "em (rad) →";
    let mid_x = plot.x + (plot.width.saturating_sub(mid.width() as u16)) / 2;
    buf.set_string(mid_x, xl, mid, t.strong());
    buf.set_string(
        plot.right().saturating_sub(right.width() as u16),
        xl,
        &right,
        t.faint(),
    );
}

/// Each joint's trail over the cells, then its operating point now (`sig`: the last sample
/// taken, not the last one plotted), the selected joint last, on top.
fn trails_and_points(
    view: &View,
    s: &Surface,
    kind: ControllerKind,
    [em_i, dem_i, _]: [usize; 3],
    sig: &dyn Fn(usize, usize) -> f64,
    plot: Rect,
    buf: &mut Buffer,
) {
    let t = view.theme;
    let (nx, ny) = (plot.width as usize, plot.height as usize);
    let gu = scale_of(s);
    let hist = view.app.history();
    let order = if view.app.view.joint == 0 {
        [1, 0]
    } else {
        [0, 1]
    };
    for j in order {
        let skip = hist.len().saturating_sub(TRAIL_STRIDE * TRAIL_LEN);
        for smp in hist.iter().skip(skip).step_by(TRAIL_STRIDE) {
            let (em, dem) = (smp.signal(kind, em_i, j), smp.signal(kind, dem_i, j));
            if let Some((c, r)) = cell_of(s, em, dem, nx, ny) {
                let v = s.at(c, ny - 1 - r) / gu;
                buf[(plot.x + c as u16, plot.y + r as u16)]
                    .set_char('·')
                    .set_style(t.over_heat(v));
            }
        }
    }
    for j in order {
        if let Some((c, r)) = cell_of(s, sig(em_i, j), sig(dem_i, j), nx, ny) {
            let v = s.at(c, ny - 1 - r) / gu;
            buf[(plot.x + c as u16, plot.y + r as u16)]
                .set_char(if j == 0 { '1' } else { '2' })
                .set_style(t.over_heat(v));
        }
    }
}

/// The operating points as numbers in `rows`: both joints when it has two rows, else the
/// selected one.
fn readout(
    view: &View,
    [em_i, dem_i, tau_i]: [usize; 3],
    sig: &dyn Fn(usize, usize) -> f64,
    rows: Rect,
    buf: &mut Buffer,
) {
    let joint = view.app.view.joint;
    let point = |j: usize| {
        format!(
            "{}{} em {} ėm {} τf {}",
            j + 1,
            if joint == j { "●" } else { " " },
            crate::fmt::sci_signed(sig(em_i, j)),
            crate::fmt::sci_signed(sig(dem_i, j)),
            compact(sig(tau_i, j))
        )
    };
    let w = rows.width as usize;
    if rows.height == 2 {
        buf.set_stringn(rows.x, rows.y, point(0), w, Style::new());
        buf.set_stringn(rows.x, rows.y + 1, point(1), w, Style::new());
    } else {
        buf.set_stringn(rows.x, rows.y, point(joint), w, Style::new());
    }
}

/// The glyph of a cell where no rule fires (τf undefined).
pub const NO_RULE: char = '×';

/// A signed torque: `+55.5`, or `+1.0e8` when large.
pub fn compact(v: f64) -> String {
    crate::fmt::compact_signed(v)
}

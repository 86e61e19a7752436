//! A time panel: series over t, horizontal lines and lanes of clamped-step bars, on a linear or
//! a log y axis. What a panel shows is first cut to its time range and brought into the units
//! of its axis as plain data ([`PanelContent`]), then drawn.

use plotters::backend::DrawingBackend;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::figures::FigureData;
use crate::figures::chart::{Fmt, Lin, build, lin_axis, log_axis, max_labels, mesh};
use crate::figures::draw::{
    DashPath, DrawResult, Layout, OrMsg, PowerScale, SeriesStyle, clip_polyline, rgb,
};

/// The description of every panel's time axis.
const TIME_DESC: &str = "t (s)";

/// A series on a panel: points already in axis units.
pub(super) struct Line {
    pub points: Vec<(f64, f64)>,
    pub style: SeriesStyle,
    pub width: u32,
}

/// One time panel: lines, optional horizontal lines and clamp bars.
pub(super) struct TimePanel {
    pub caption: String,
    /// The quantity, e.g. `τ₁`; the axis reads `τ₁ (N·m)`, or `τ₁ (10⁹ N·m)` when scaled.
    pub y_name: String,
    /// Its unit.
    pub unit: String,
    pub lines: Vec<Line>,
    pub hlines: Vec<(f64, SeriesStyle)>,
    pub bars: Vec<Bars>,
    pub y: YAxis,
    /// The time range shown (s).
    pub x: (f64, f64),
}

/// Clamped intervals drawn as bars in one lane of a torque panel.
#[derive(Clone)]
pub(super) struct Bars {
    /// The clamped steps' times (s).
    pub times: Vec<f64>,
    pub colour: [u8; 3],
    /// (y0, y1) in axis units.
    pub lane: (f64, f64),
}

/// The y axis of a panel.
pub(super) enum YAxis {
    /// Range and the part of it that carries tick labels.
    Lin((f64, f64), (f64, f64)),
    /// Decades.
    Log(i32, i32),
}

/// Bars ready to draw: intervals (s) in one lane.
struct BarRects {
    intervals: Vec<(f64, f64)>,
    colour: [u8; 3],
    lane: (f64, f64),
}

/// What a panel draws, cut to its time range.
struct PanelContent {
    /// The series, each visible run a line of its own.
    lines: Vec<Line>,
    /// Horizontal lines: y and style.
    hlines: Vec<(f64, SeriesStyle)>,
    /// The clamp bars, lane by lane.
    bars: Vec<BarRects>,
    /// The time range (s).
    x: (f64, f64),
}

/// The texts and the time axis of a panel, whichever its y axis.
struct PanelFrame<'a> {
    /// Above the panel.
    caption: &'a str,
    /// The quantity on the y axis.
    y_name: &'a str,
    /// Its unit (before any scaling).
    unit: &'a str,
    /// The time axis and its tick labels.
    x_axis: (Lin, Fmt),
}

/// Draws the panel `p` on `area`; `d` gives the sample time that turns clamped steps into bars.
pub(super) fn time_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    d: &FigureData,
    l: &Layout,
    p: TimePanel,
) -> DrawResult {
    let (w, h) = area.dim_in_pixel();
    let (x0, x1) = p.x;
    let frame = PanelFrame {
        caption: &p.caption,
        y_name: &p.y_name,
        unit: &p.unit,
        // At least four labels, which a panel drawn for print (text scaled to its width) needs.
        x_axis: lin_axis(x0, x1, (x0, x1), max_labels(w, 90.0, l).max(4)),
    };
    let content = PanelContent {
        lines: clip_to_time(p.lines, p.x),
        hlines: p.hlines,
        bars: bar_rects(&p.bars, d.dt_s, min_bar_width(w, l, p.x), p.x),
        x: p.x,
    };
    match p.y {
        YAxis::Lin(range, ticks) => {
            let y_labels = max_labels(h, 34.0, l).clamp(4, 10);
            draw_lin_panel(area, l, frame, (range, ticks), y_labels, content)
        }
        YAxis::Log(lo, hi) => draw_log_panel(area, l, frame, (lo, hi), content),
    }
}

/// Draws `content` over a linear y axis on `range`, labelled inside `ticks`. Very large or small
/// values are shown in units of 10^k so tick labels stay short.
fn draw_lin_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    l: &Layout,
    frame: PanelFrame,
    ((lo, hi), ticks): ((f64, f64), (f64, f64)),
    y_labels: usize,
    content: PanelContent,
) -> DrawResult {
    let scale = PowerScale::for_max(lo.abs().max(hi.abs()), frame.unit);
    let f = scale.factor;
    let y_desc = format!("{} ({})", frame.y_name, scale.unit);
    let (yc, yf) = lin_axis(lo * f, hi * f, (ticks.0 * f, ticks.1 * f), y_labels);
    let (xc, xf) = frame.x_axis;
    let mut c = build(area, l, frame.caption, xc, yc, 86.0)?;
    mesh(&mut c, l, TIME_DESC, &y_desc, &xf, &yf, true)?;
    fill_panel(&mut c, l, content.scale_y(f))
}

/// Draws `content` over a log y axis on the decades [10^lo, 10^hi].
fn draw_log_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    l: &Layout,
    frame: PanelFrame,
    (lo, hi): (i32, i32),
    content: PanelContent,
) -> DrawResult {
    let (yc, yf) = log_axis(lo, hi);
    let (xc, xf) = frame.x_axis;
    let mut c = build(area, l, frame.caption, xc, yc, 86.0)?;
    let y_desc = format!("{} ({})", frame.y_name, frame.unit);
    mesh(&mut c, l, TIME_DESC, &y_desc, &xf, &yf, true)?;
    fill_panel(&mut c, l, content.onto_decades(lo, hi))
}

impl PanelContent {
    /// Every y (the lines', the horizontal lines' and the bar lanes') multiplied by `f`.
    fn scale_y(mut self, f: f64) -> Self {
        for ln in &mut self.lines {
            for pt in &mut ln.points {
                pt.1 *= f;
            }
        }
        for h in &mut self.hlines {
            h.0 *= f;
        }
        for b in &mut self.bars {
            b.lane = (b.lane.0 * f, b.lane.1 * f);
        }
        self
    }

    /// The lines' values brought into the decades [10^lo, 10^hi] (see [`onto_log_axis`]).
    fn onto_decades(mut self, lo: i32, hi: i32) -> Self {
        let range = (10f64.powi(lo), 10f64.powi(hi));
        for ln in &mut self.lines {
            for pt in &mut ln.points {
                pt.1 = onto_log_axis(pt.1, range);
            }
        }
        self
    }
}

/// `v` clamped into [a, b] for a log axis over it; zero, negative and NaN values go to the
/// bottom.
pub(super) fn onto_log_axis(v: f64, (a, b): (f64, f64)) -> f64 {
    if v > 0.0 { v.clamp(a, b) } else { a }
}

/// Draws the horizontal lines, then the bars, then the lines (in their order).
fn fill_panel<DB: DrawingBackend, Y: Ranged<ValueType = f64>>(
    c: &mut ChartContext<'_, DB, Cartesian2d<Lin, Y>>,
    l: &Layout,
    content: PanelContent,
) -> DrawResult {
    let (x0, x1) = content.x;
    for &(y, st) in &content.hlines {
        let dp = DashPath::new(vec![(x0, y), (x1, y)], st, l.px(1.0), l);
        c.draw_series(std::iter::once(dp)).msg()?;
    }
    for b in &content.bars {
        let st = rgb(b.colour).filled();
        let (y0, y1) = b.lane;
        c.draw_series(
            b.intervals
                .iter()
                .map(|&(t0, t1)| Rectangle::new([(t0, y0), (t1, y1)], st)),
        )
        .msg()?;
    }
    for ln in content.lines {
        if ln.points.len() == 1 {
            let p = ln.points[0];
            c.draw_series(std::iter::once(Circle::new(
                p,
                l.px(3.0),
                rgb(ln.style.rgb).filled(),
            )))
            .msg()?;
            continue;
        }
        let dp = DashPath::new(ln.points, ln.style, ln.width, l);
        c.draw_series(std::iter::once(dp)).msg()?;
    }
    Ok(())
}

/// The lines cut to the time range `x`, each visible run a line of its own.
fn clip_to_time(lines: Vec<Line>, x: (f64, f64)) -> Vec<Line> {
    lines
        .into_iter()
        .flat_map(|ln| {
            let (style, width) = (ln.style, ln.width);
            runs_in_time(ln.points, x)
                .into_iter()
                .map(move |points| Line {
                    points,
                    style,
                    width,
                })
        })
        .collect()
}

/// The runs of a polyline inside the time range (plotters would squash what lies outside onto
/// the edge); a single point stays if it is inside.
fn runs_in_time(points: Vec<(f64, f64)>, (x0, x1): (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    if points.len() == 1 {
        if (x0..=x1).contains(&points[0].0) {
            vec![points]
        } else {
            vec![]
        }
    } else {
        clip_polyline(&points, (x0, x1), (f64::MIN, f64::MAX))
    }
}

/// The narrowest bar (s) on a panel `w` px wide showing the time range: 4 px.
fn min_bar_width(w: u32, l: &Layout, (x0, x1): (f64, f64)) -> f64 {
    let plot_w = (w as f64 - 120.0 * l.s).max(20.0);
    4.0 * l.s * (x1 - x0) / plot_w
}

/// The clamped steps of each lane as intervals at least `min_w` s wide, cut to the time range.
fn bar_rects(bars: &[Bars], dt: f64, min_w: f64, (x0, x1): (f64, f64)) -> Vec<BarRects> {
    bars.iter()
        .map(|b| BarRects {
            intervals: intervals(&b.times, dt, min_w)
                .into_iter()
                .filter(|iv| iv.1 >= x0 && iv.0 <= x1)
                .map(|iv| (iv.0.max(x0), iv.1.min(x1)))
                .collect(),
            colour: b.colour,
            lane: b.lane,
        })
        .collect()
}

/// Clamped step times merged into intervals at least `min_w` s wide.
fn intervals(times: &[f64], dt: f64, min_w: f64) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = vec![];
    for &t in times {
        match out.last_mut() {
            Some(last) if t <= last.1 + 1.5 * dt.max(min_w * 0.5) => last.1 = t + dt,
            _ => out.push((t, t + dt)),
        }
    }
    for iv in &mut out {
        if iv.1 - iv.0 < min_w {
            let c = 0.5 * (iv.0 + iv.1);
            *iv = (c - 0.5 * min_w, c + 0.5 * min_w);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intervals_merge_runs() {
        let t: Vec<f64> = (0..100).map(|k| k as f64 * 1e-3).chain([5.0]).collect();
        let iv = intervals(&t, 1e-3, 0.02);
        assert_eq!(iv.len(), 2);
        assert!((iv[0].0 - 0.0).abs() < 1e-12 && (iv[0].1 - 0.1).abs() < 1e-9);
        assert!((iv[1].1 - iv[1].0 - 0.02).abs() < 1e-12);
    }
}

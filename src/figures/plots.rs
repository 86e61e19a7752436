//! The figures themselves, each drawn onto any plotters backend.

use plotters::backend::{BitMapBackend, DrawingBackend, SVGBackend};
use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::draw::{
    DASHED, DashPath, DrawResult, Entry, Layout, OrMsg, SHORT_DASH, SOLID, Scale, SeriesStyle,
    Swatch, clip_polyline, controller_style, decimals_for, diverging, fit_text, fmt_decade,
    fmt_fixed, fmt_short, fmt_sig, font, header, marker_points, marker_shape, padded_range,
    positive, rgb, text_on, tick_step,
};
use super::{
    ControllerData, FigureData, FnnData, INITIAL_COLOUR, JOINT_PATH_COLOURS, REFERENCE_COLOUR,
};
use crate::sim::fnn::Fnn;

/// Which figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    Positions,
    Error,
    ErrorLog,
    Torque,
    Learning,
    Surface,
    Memberships,
    Weights,
    FnnOutput,
}

/// One figure: its file-name part, whether it needs the FNN data, and what it draws.
#[derive(Clone, Copy, Debug)]
pub(super) struct Figure {
    pub name: &'static str,
    pub needs_fnn: bool,
    pub kind: Kind,
}

/// Every figure, in output order.
pub(super) const FIGURES: &[Figure] = &[
    Figure {
        name: "positions",
        needs_fnn: false,
        kind: Kind::Positions,
    },
    Figure {
        name: "error",
        needs_fnn: false,
        kind: Kind::Error,
    },
    Figure {
        name: "error-log",
        needs_fnn: false,
        kind: Kind::ErrorLog,
    },
    Figure {
        name: "torque",
        needs_fnn: false,
        kind: Kind::Torque,
    },
    Figure {
        name: "learning",
        needs_fnn: false,
        kind: Kind::Learning,
    },
    Figure {
        name: "surface",
        needs_fnn: true,
        kind: Kind::Surface,
    },
    Figure {
        name: "fnn-memberships",
        needs_fnn: true,
        kind: Kind::Memberships,
    },
    Figure {
        name: "fnn-weights",
        needs_fnn: true,
        kind: Kind::Weights,
    },
    Figure {
        name: "fnn-output",
        needs_fnn: true,
        kind: Kind::FnnOutput,
    },
];

/// The figure as SVG text.
pub(super) fn svg(fig: &Figure, data: &FigureData, size: (u32, u32)) -> DrawResult<Vec<u8>> {
    let mut s = String::with_capacity(256 * 1024);
    {
        let root = SVGBackend::with_string(&mut s, size).into_drawing_area();
        root.fill(&WHITE).msg()?;
        draw_figure(fig.kind, &root, data, &Layout::new(size, false))?;
        root.present().msg()?;
    }
    Ok(s.into_bytes())
}

/// The figure as RGB8 pixels, row by row.
pub(super) fn bitmap(fig: &Figure, data: &FigureData, size: (u32, u32)) -> DrawResult<Vec<u8>> {
    let mut buf = vec![255u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        draw_figure(fig.kind, &root, data, &Layout::new(size, true))?;
        root.present().msg()?;
    }
    Ok(buf)
}

fn draw_figure<DB: DrawingBackend>(
    kind: Kind,
    root: &DrawingArea<DB, Shift>,
    d: &FigureData,
    l: &Layout,
) -> DrawResult {
    match kind {
        Kind::Positions => positions(root, d, l),
        Kind::Error => error(root, d, l, false),
        Kind::ErrorLog => error(root, d, l, true),
        Kind::Torque => torque(root, d, l),
        Kind::Learning => learning(root, d, l),
        Kind::Surface => with_fnn(d, |f| surface(root, d, f, l)),
        Kind::Memberships => with_fnn(d, |f| memberships(root, d, f, l)),
        Kind::Weights => with_fnn(d, |f| weights(root, d, f, l)),
        Kind::FnnOutput => with_fnn(d, |f| fnn_output(root, d, f, l)),
    }
}

fn with_fnn(d: &FigureData, f: impl FnOnce(&FnnData) -> DrawResult) -> DrawResult {
    match &d.fnn {
        Some(fnn) => f(fnn),
        None => Err("this figure needs fuzzy + FNN data".into()),
    }
}

// ---------------------------------------------------------------------------------------------
// Texts

const JOINT_SUB: [&str; 2] = ["₁", "₂"];

fn title(what: &str, d: &FigureData) -> String {
    format!("{what} — {}", d.preset_name)
}

/// "preset case1-m2-3 · paper Table 2 · <note>".
fn subtitle(d: &FigureData, note: Option<String>) -> String {
    let mut s = format!("preset {}", d.stem);
    if let Some(t) = d.paper_table {
        s.push_str(&format!(" · paper Table {t}"));
    }
    if let Some(n) = note {
        s.push_str(" · ");
        s.push_str(&n);
    }
    s
}

/// The paper's tracking-error figures of this case ("Figs. 5–8"), if it is one of its cases.
fn paper_error_figs(d: &FigureData) -> Option<String> {
    let case = d.paper_case?;
    let first = case.error_figure("computed_torque", 1)?;
    let last = case.error_figure("fuzzy_fnn", 2)?;
    Some(format!("the paper's {}: Figs. {first}–{last}", case.name()))
}

/// "paper Fig. 5 (computed torque), Fig. 7 (fuzzy + FNN)" for joint `j` (0-based).
fn paper_error_caption(d: &FigureData, j: usize) -> Option<String> {
    let case = d.paper_case?;
    let mut figs: Vec<(u32, &str)> = d
        .controllers
        .iter()
        .filter_map(|c| {
            case.error_figure(&c.key, j + 1)
                .map(|n| (n, c.label.as_str()))
        })
        .collect();
    figs.sort();
    let parts: Vec<String> = figs
        .iter()
        .map(|(n, label)| format!("Fig. {n} ({label})"))
        .collect();
    if parts.is_empty() {
        None
    } else {
        Some(format!("paper {}", parts.join(", ")))
    }
}

fn controller_label(c: &ControllerData) -> String {
    match c.diverged_at_s {
        Some(t) => format!("{} (diverged at {} s)", c.label, fmt_short(t, 3)),
        None => c.label.clone(),
    }
}

fn controller_entries(d: &FigureData, l: &Layout) -> Vec<Entry> {
    d.controllers
        .iter()
        .enumerate()
        .map(|(k, c)| Entry {
            swatch: Swatch::Line(controller_style(&c.key, k), l.line_w()),
            label: controller_label(c),
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Axes and panels

pub(super) type Lin = Ticks<RangedCoordf64>;
pub(super) type Log = Ticks<LogCoord<f64>>;
pub(super) type Fmt = Box<dyn Fn(&f64) -> String>;

/// An axis with the tick (bold) and grid (light) values given, not searched for. (plotters'
/// own `WithKeyPoints` drops the value formatter of a linear f64 axis.)
pub(super) struct Ticks<R> {
    inner: R,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl<R: Ranged<ValueType = f64>> Ticks<R> {
    pub(super) fn new(inner: impl Into<R>, bold: Vec<f64>, light: Vec<f64>) -> Self {
        Ticks {
            inner: inner.into(),
            bold,
            light,
        }
    }
}

impl<R: Ranged<ValueType = f64>> Ranged for Ticks<R> {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.bold.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }

    fn axis_pixel_range(&self, limit: (i32, i32)) -> std::ops::Range<i32> {
        self.inner.axis_pixel_range(limit)
    }
}

/// A linear axis over [lo, hi] with nice ticks only inside `tick_range`, and a formatter that
/// gives every tick the same decimals.
pub(super) fn lin_axis(lo: f64, hi: f64, tick_range: (f64, f64), max_labels: usize) -> (Lin, Fmt) {
    let (a, b) = (tick_range.0.max(lo), tick_range.1.min(hi));
    let step = tick_step(a, b, max_labels.max(2));
    let decimals = decimals_for(step);
    let ticks = multiples(a, b, step);
    let minor = multiples(lo, hi, step / if step_digit(step) == 2 { 4.0 } else { 5.0 });
    let coord = Ticks::new(lo..hi, ticks, minor);
    (coord, Box::new(move |v: &f64| fmt_fixed(*v, decimals)))
}

/// The leading digit of a nice step (1, 2 or 5).
fn step_digit(step: f64) -> u32 {
    let m = step / 10f64.powf(step.log10().floor());
    m.round() as u32
}

fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    if !positive(step) || hi <= lo || hi.is_nan() || lo.is_nan() {
        return vec![];
    }
    let k0 = (lo / step - 1e-9).ceil() as i64;
    let k1 = (hi / step + 1e-9).floor() as i64;
    if k1 - k0 > 10_000 {
        return vec![];
    }
    (k0..=k1).map(|k| k as f64 * step).collect()
}

/// A log axis over decades [10^lo, 10^hi]: labels at powers of ten (every other one when there
/// are many), minor lines at 2..9 × 10^k when there are few.
pub(super) fn log_axis(lo_exp: i32, hi_exp: i32) -> (Log, Fmt) {
    let n = (hi_exp - lo_exp).max(1);
    let every = if n > 8 { 2 } else { 1 };
    let ticks: Vec<f64> = (lo_exp..=hi_exp)
        .filter(|e| (e - lo_exp) % every == 0)
        .map(|e| 10f64.powi(e))
        .collect();
    let minor: Vec<f64> = if n <= 6 {
        (lo_exp..hi_exp)
            .flat_map(|e| (2..10).map(move |m| m as f64 * 10f64.powi(e)))
            .collect()
    } else {
        (lo_exp..=hi_exp).map(|e| 10f64.powi(e)).collect()
    };
    let coord = Ticks::new(
        (10f64.powi(lo_exp)..10f64.powi(hi_exp)).log_scale(),
        ticks,
        minor,
    );
    (coord, Box::new(|v: &f64| fmt_decade(*v)))
}

/// Decades that hold the positive values, at least two, the lower end at most `max_decades`
/// below the upper and above the 1st percentile (a floor for the dips of |e| to zero).
fn log_decades(values: &[f64], max_decades: i32) -> (i32, i32) {
    let mut v: Vec<f64> = values
        .iter()
        .copied()
        .filter(|x| x.is_finite() && *x > 0.0)
        .collect();
    if v.is_empty() {
        return (-6, 0);
    }
    v.sort_by(f64::total_cmp);
    let max = v[v.len() - 1];
    let p1 = v[v.len() / 100];
    let hi = max.log10().ceil() as i32;
    let hi = if 10f64.powi(hi) <= max { hi + 1 } else { hi };
    let lo = (p1.log10().floor() as i32)
        .max(hi - max_decades)
        .min(hi - 2);
    (lo, hi)
}

pub(super) fn max_labels(px: u32, per_label: f64, l: &Layout) -> usize {
    ((px as f64 / (per_label * l.s)) as usize).clamp(3, 12)
}

pub(super) fn build<'a, DB: DrawingBackend, X: Ranged, Y: Ranged>(
    area: &'a DrawingArea<DB, Shift>,
    l: &Layout,
    caption: &str,
    x: X,
    y: Y,
    y_label_px: f64,
) -> DrawResult<ChartContext<'a, DB, Cartesian2d<X, Y>>> {
    let mut b = ChartBuilder::on(area);
    if !caption.is_empty() {
        let (text, size) = fit_text(area, caption, l.caption_font(), area.dim_in_pixel().0);
        b.caption(text, font(size));
    }
    b.margin_left(l.px(6.0))
        .margin_right(l.px(26.0))
        .margin_top(l.px(2.0))
        .margin_bottom(l.px(4.0))
        .x_label_area_size(l.px(50.0))
        .y_label_area_size(l.px(y_label_px))
        .build_cartesian_2d(x, y)
        .msg()
}

#[allow(clippy::too_many_arguments)]
pub(super) fn mesh<DB: DrawingBackend, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    l: &Layout,
    x_desc: &str,
    y_desc: &str,
    xf: &dyn Fn(&f64) -> String,
    yf: &dyn Fn(&f64) -> String,
    grid: bool,
) -> DrawResult
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let mut m = chart.configure_mesh();
    m.x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(font(l.tick_font()))
        .axis_desc_style(font(l.desc_font()))
        .x_label_formatter(xf)
        .y_label_formatter(yf)
        .axis_style(RGBColor(0x30, 0x30, 0x30).stroke_width(1))
        .set_all_tick_mark_size(l.px(5.0));
    if grid {
        m.bold_line_style(RGBColor(0xcc, 0xcc, 0xcc).stroke_width(1))
            .light_line_style(RGBColor(0xec, 0xec, 0xec).stroke_width(1));
    } else {
        m.disable_mesh();
    }
    m.draw().msg()
}

/// A note in the middle of a chart's plotting area (for an empty chart).
pub(super) fn note<DB: DrawingBackend, X: Ranged, Y: Ranged>(
    chart: &ChartContext<'_, DB, Cartesian2d<X, Y>>,
    l: &Layout,
    text: &str,
) -> DrawResult {
    let area = chart.plotting_area().strip_coord_spec();
    let (w, h) = area.dim_in_pixel();
    let st = font(l.desc_font())
        .color(&RGBColor(0x55, 0x55, 0x55))
        .pos(Pos::new(HPos::Center, VPos::Center));
    area.draw_text(text, &st, (w as i32 / 2, h as i32 / 2))
        .msg()
}

/// A series on a panel: points already in axis units.
struct Line {
    points: Vec<(f64, f64)>,
    style: SeriesStyle,
    width: u32,
}

/// One time panel: lines, optional horizontal lines and clamp bars.
struct Panel {
    caption: String,
    /// The quantity, e.g. `τ₁`; the axis reads `τ₁ (N·m)`, or `τ₁ (10⁹ N·m)` when scaled.
    y_name: String,
    /// Its unit.
    unit: String,
    lines: Vec<Line>,
    hlines: Vec<(f64, SeriesStyle)>,
    bars: Vec<Bars>,
    y: YAxis,
    /// The time range shown (s).
    x: (f64, f64),
}

/// Clamped intervals drawn as bars in one lane of a torque panel.
#[derive(Clone)]
struct Bars {
    /// The clamped steps' times (s).
    times: Vec<f64>,
    colour: [u8; 3],
    /// (y0, y1) in axis units.
    lane: (f64, f64),
}

enum YAxis {
    /// Range and the part of it that carries tick labels.
    Lin((f64, f64), (f64, f64)),
    /// Decades.
    Log(i32, i32),
}

fn time_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    d: &FigureData,
    l: &Layout,
    p: Panel,
    x_desc: &str,
) -> DrawResult {
    let (w, h) = area.dim_in_pixel();
    let (x0, x1) = p.x;
    let (xc, xf) = lin_axis(x0, x1, (x0, x1), max_labels(w, 90.0, l));
    let ny = max_labels(h, 34.0, l).min(10);
    // Lines are cut to the time range (plotters would squash what lies outside onto the edge).
    let lines: Vec<Line> = p
        .lines
        .into_iter()
        .flat_map(|ln| {
            let (style, width) = (ln.style, ln.width);
            let runs = if ln.points.len() == 1 {
                if (x0..=x1).contains(&ln.points[0].0) {
                    vec![ln.points]
                } else {
                    vec![]
                }
            } else {
                clip_polyline(&ln.points, (x0, x1), (f64::MIN, f64::MAX))
            };
            runs.into_iter().map(move |points| Line {
                points,
                style,
                width,
            })
        })
        .collect();
    // Clamped steps become bars at least 4 px wide.
    let plot_w = (w as f64 - 120.0 * l.s).max(20.0);
    let min_w = 4.0 * l.s * (x1 - x0) / plot_w;
    let bars: Vec<BarRects> = p
        .bars
        .iter()
        .map(|b| BarRects {
            intervals: intervals(&b.times, d.dt_s, min_w)
                .into_iter()
                .filter(|iv| iv.1 >= x0 && iv.0 <= x1)
                .map(|iv| (iv.0.max(x0), iv.1.min(x1)))
                .collect(),
            colour: b.colour,
            lane: b.lane,
        })
        .collect();
    match p.y {
        YAxis::Lin((lo, hi), ticks) => {
            // Very large or small values are shown in units of 10^k so tick labels stay short.
            let scale = Scale::for_max(lo.abs().max(hi.abs()), &p.unit);
            let f = scale.factor;
            let y_desc = format!("{} ({})", p.y_name, scale.unit);
            let (yc, yf) = lin_axis(lo * f, hi * f, (ticks.0 * f, ticks.1 * f), ny);
            let mut c = build(area, l, &p.caption, xc, yc, 86.0)?;
            mesh(&mut c, l, x_desc, &y_desc, &xf, &yf, true)?;
            let lines: Vec<Line> = lines
                .into_iter()
                .map(|mut ln| {
                    for pt in &mut ln.points {
                        pt.1 *= f;
                    }
                    ln
                })
                .collect();
            let hlines: Vec<(f64, SeriesStyle)> =
                p.hlines.iter().map(|&(y, st)| (y * f, st)).collect();
            let bars: Vec<BarRects> = bars
                .into_iter()
                .map(|mut b| {
                    b.lane = (b.lane.0 * f, b.lane.1 * f);
                    b
                })
                .collect();
            fill_panel(&mut c, l, lines, &hlines, &bars, (x0, x1))
        }
        YAxis::Log(lo, hi) => {
            let (yc, yf) = log_axis(lo, hi);
            let mut c = build(area, l, &p.caption, xc, yc, 86.0)?;
            let y_desc = format!("{} ({})", p.y_name, p.unit);
            mesh(&mut c, l, x_desc, &y_desc, &xf, &yf, true)?;
            let (a, b) = (10f64.powi(lo), 10f64.powi(hi));
            let lines = lines
                .into_iter()
                .map(|mut ln| {
                    for pt in &mut ln.points {
                        pt.1 = if pt.1 > 0.0 { pt.1.clamp(a, b) } else { a };
                    }
                    ln
                })
                .collect();
            fill_panel(&mut c, l, lines, &p.hlines, &bars, (x0, x1))
        }
    }
}

/// Bars ready to draw: intervals (s) in one lane.
struct BarRects {
    intervals: Vec<(f64, f64)>,
    colour: [u8; 3],
    lane: (f64, f64),
}

fn fill_panel<DB: DrawingBackend, Y: Ranged<ValueType = f64>>(
    c: &mut ChartContext<'_, DB, Cartesian2d<Lin, Y>>,
    l: &Layout,
    lines: Vec<Line>,
    hlines: &[(f64, SeriesStyle)],
    bars: &[BarRects],
    (x0, x1): (f64, f64),
) -> DrawResult {
    for &(y, st) in hlines {
        let dp = DashPath::new(vec![(x0, y), (x1, y)], st, l.px(1.0), l);
        c.draw_series(std::iter::once(dp)).msg()?;
    }
    for b in bars {
        let st = rgb(b.colour).filled();
        let (y0, y1) = b.lane;
        c.draw_series(
            b.intervals
                .iter()
                .map(|&(t0, t1)| Rectangle::new([(t0, y0), (t1, y1)], st)),
        )
        .msg()?;
    }
    for ln in lines {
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

fn scaled(points: &[(f64, f64)], f: f64) -> Vec<(f64, f64)> {
    points.iter().map(|&(t, v)| (t, v * f)).collect()
}

fn max_abs<'a>(traces: impl Iterator<Item = &'a [(f64, f64)]>) -> f64 {
    traces
        .flat_map(|t| t.iter().map(|p| p.1.abs()))
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
}

/// The controllers' lines for joint `j`, drawn in reverse so the first is on top.
fn lines_of(
    d: &FigureData,
    l: &Layout,
    pick: impl Fn(&ControllerData) -> &[(f64, f64)],
    factor: f64,
) -> Vec<Line> {
    d.controllers
        .iter()
        .enumerate()
        .rev()
        .map(|(k, c)| Line {
            points: scaled(pick(c), factor),
            style: controller_style(&c.key, k),
            width: l.line_w(),
        })
        .collect()
}

pub(super) fn two_rows<DB: DrawingBackend>(
    body: &DrawingArea<DB, Shift>,
) -> Vec<DrawingArea<DB, Shift>> {
    body.split_evenly((2, 1))
}

// ---------------------------------------------------------------------------------------------
// The time figures

const REF_STYLE: SeriesStyle = SeriesStyle {
    rgb: REFERENCE_COLOUR,
    dash: SOLID,
};

fn positions<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &FigureData,
    l: &Layout,
) -> DrawResult {
    let mut legend = vec![Entry {
        swatch: Swatch::Line(REF_STYLE, l.px(1.0)),
        label: "desired qd".into(),
    }];
    legend.extend(controller_entries(d, l));
    let body = header(
        root,
        l,
        &title("Joint positions q and desired qd", d),
        &subtitle(d, Some("no counterpart in the paper".into())),
        &legend,
    )?;
    for (j, area) in two_rows(&body).iter().enumerate() {
        let mut lines = lines_of(d, l, |c| &c.q[j].points, 1.0);
        lines.push(Line {
            points: d.q_ref[j].points.clone(),
            style: REF_STYLE,
            width: l.px(1.0),
        });
        let range = padded_range(
            lines.iter().flat_map(|ln| ln.points.iter().map(|p| p.1)),
            0.06,
        );
        let panel = Panel {
            caption: format!("joint {}", j + 1),
            y_name: format!("q{}", JOINT_SUB[j]),
            unit: "rad".into(),
            lines,
            hlines: vec![],
            bars: vec![],
            y: YAxis::Lin(range, range),
            x: (0.0, d.duration_s),
        };
        time_panel(area, d, l, panel, "t (s)")?;
    }
    Ok(())
}

fn error<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &FigureData,
    l: &Layout,
    log: bool,
) -> DrawResult {
    let legend = controller_entries(d, l);
    let (what, note) = if log {
        (
            "Tracking error |e|, log scale",
            paper_error_figs(d).map(|s| format!("{s} show e linearly; here |e| on a log axis")),
        )
    } else {
        (
            "Tracking error e = qd − q",
            paper_error_figs(d).map(|s| format!("as {s}")),
        )
    };
    let body = header(root, l, &title(what, d), &subtitle(d, note), &legend)?;
    for (j, area) in two_rows(&body).iter().enumerate() {
        let caption = match paper_error_caption(d, j) {
            Some(p) => format!("joint {} — {p}", j + 1),
            None => format!("joint {}", j + 1),
        };
        let panel = if log {
            let lines: Vec<Line> = lines_of(d, l, |c| &c.e[j].points, 1.0)
                .into_iter()
                .map(|mut ln| {
                    for p in &mut ln.points {
                        p.1 = p.1.abs();
                    }
                    ln
                })
                .collect();
            let all: Vec<f64> = lines
                .iter()
                .flat_map(|ln| ln.points.iter().map(|p| p.1))
                .collect();
            let (lo, hi) = log_decades(&all, 8);
            Panel {
                caption,
                y_name: format!("|e{}|", JOINT_SUB[j]),
                unit: "rad".into(),
                lines,
                hlines: vec![],
                bars: vec![],
                y: YAxis::Log(lo, hi),
                x: (0.0, d.duration_s),
            }
        } else {
            let lines = lines_of(d, l, |c| &c.e[j].points, 1.0);
            let range = padded_range(
                lines
                    .iter()
                    .flat_map(|ln| ln.points.iter().map(|p| p.1))
                    .chain([0.0]),
                0.06,
            );
            Panel {
                caption,
                y_name: format!("e{}", JOINT_SUB[j]),
                unit: "rad".into(),
                lines,
                hlines: vec![(
                    0.0,
                    SeriesStyle {
                        rgb: [0x99, 0x99, 0x99],
                        dash: SOLID,
                    },
                )],
                bars: vec![],
                y: YAxis::Lin(range, range),
                x: (0.0, d.duration_s),
            }
        };
        time_panel(area, d, l, panel, "t (s)")?;
    }
    Ok(())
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

fn torque<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &FigureData,
    l: &Layout,
) -> DrawResult {
    let mut legend = controller_entries(d, l);
    let limit_style = SeriesStyle {
        rgb: [0x33, 0x33, 0x33],
        dash: SHORT_DASH,
    };
    // A limit far above every torque (a lifted clamp) is left off the scale, else the data
    // would be a flat line.
    let data_max: [f64; 2] =
        [0, 1].map(|j| max_abs(d.controllers.iter().map(|c| c.tau[j].points.as_slice())));
    let off_scale = data_max.map(|m| m > 0.0 && d.tau_max > 5.0 * m);
    legend.push(Entry {
        swatch: Swatch::Line(limit_style, l.px(1.0)),
        label: format!(
            "±τmax = ±{} N·m{}",
            fmt_short(d.tau_max, 3),
            if off_scale.iter().all(|&o| o) {
                " (off the scale)"
            } else {
                ""
            }
        ),
    });
    legend.push(Entry {
        swatch: Swatch::Box([0x77, 0x77, 0x77]),
        label: "clamped steps (bars, a lane each)".into(),
    });
    let body = header(
        root,
        l,
        &title("Applied torque τ, clamped to ±τmax", d),
        &subtitle(d, Some("no counterpart in the paper".into())),
        &legend,
    )?;
    // The opening transient (where the clamps are) gets a panel of its own on the left.
    let last_clamp = d
        .controllers
        .iter()
        .flat_map(|c| c.clamped_s.iter().filter_map(|v| v.last().copied()))
        .fold(0.0, f64::max);
    let zoom = (1.5 * last_clamp).max(1.0).min(0.25 * d.duration_s);
    let (w, _) = body.dim_in_pixel();
    for (j, row) in two_rows(&body).iter().enumerate() {
        let top = if off_scale[j] {
            data_max[j]
        } else {
            data_max[j].max(d.tau_max)
        } * 1.08;
        let n = d.controllers.len() as f64;
        let lane = 0.05 * 2.0 * top;
        let gap = 0.02 * 2.0 * top;
        let bottom = -top - gap - n * lane;
        let bars: Vec<Bars> = d
            .controllers
            .iter()
            .enumerate()
            .map(|(k, c)| {
                let y1 = -top - gap - k as f64 * lane;
                let y0 = y1 - 0.8 * lane;
                Bars {
                    times: c.clamped_s[j].clone(),
                    colour: controller_style(&c.key, k).rgb,
                    lane: (y0, y1),
                }
            })
            .collect();
        let counts: Vec<String> = d
            .controllers
            .iter()
            .map(|c| format!("{} {}", c.label, c.clamped_s[j].len()))
            .collect();
        let (left, right) = row.split_horizontally(w * 34 / 100);
        let panel = |caption: String, x: (f64, f64)| Panel {
            caption,
            y_name: format!("τ{}", JOINT_SUB[j]),
            unit: "N·m".into(),
            lines: lines_of(d, l, |c| &c.tau[j].points, 1.0),
            hlines: if off_scale[j] {
                vec![]
            } else {
                vec![(d.tau_max, limit_style), (-d.tau_max, limit_style)]
            },
            bars: bars.clone(),
            y: YAxis::Lin((bottom, top), (-top, top)),
            x,
        };
        time_panel(
            &left,
            d,
            l,
            panel(
                format!("joint {}, first {} s", j + 1, fmt_short(zoom, 2)),
                (0.0, zoom),
            ),
            "t (s)",
        )?;
        time_panel(
            &right,
            d,
            l,
            panel(
                format!(
                    "joint {}, whole run — clamped steps: {}",
                    j + 1,
                    counts.join(", ")
                ),
                (0.0, d.duration_s),
            ),
            "t (s)",
        )?;
    }
    Ok(())
}

fn learning<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &FigureData,
    l: &Layout,
) -> DrawResult {
    let legend: Vec<Entry> = d
        .controllers
        .iter()
        .enumerate()
        .map(|(k, c)| Entry {
            swatch: Swatch::LineMarker(
                controller_style(&c.key, k),
                l.line_w(),
                marker_shape(&c.key, k),
            ),
            label: controller_label(c),
        })
        .collect();
    let period = d.period_s();
    let body = header(
        root,
        l,
        &title(
            "Learning curve: RMS tracking error per trajectory period",
            d,
        ),
        &subtitle(
            d,
            Some(format!(
                "one point per period 2π/ω = {} s · no counterpart in the paper",
                fmt_short(period, 3)
            )),
        ),
        &legend,
    )?;
    for (j, area) in two_rows(&body).iter().enumerate() {
        let all: Vec<f64> = d
            .controllers
            .iter()
            .flat_map(|c| c.rms_per_period[j].iter().map(|p| p.1))
            .collect();
        let (lo, hi) = log_decades(&all, 12);
        let (lo, hi) = if all.is_empty() {
            (-4, 0)
        } else {
            // Tight decades: the data's own, not the 1 % floor of a dense trace.
            let min = all
                .iter()
                .copied()
                .filter(|v| *v > 0.0)
                .fold(f64::INFINITY, f64::min);
            let lo2 = if min.is_finite() {
                min.log10().floor() as i32
            } else {
                lo
            };
            (lo2.min(hi - 1), hi)
        };
        let (w, h) = area.dim_in_pixel();
        let (xc, xf) = lin_axis(
            0.0,
            d.duration_s,
            (0.0, d.duration_s),
            max_labels(w, 90.0, l),
        );
        let (yc, yf) = log_axis(lo, hi);
        let mut c = build(area, l, &format!("joint {}", j + 1), xc, yc, 86.0)?;
        let _ = h;
        mesh(
            &mut c,
            l,
            "t at the end of each period (s)",
            &format!("RMS e{} per period (rad)", JOINT_SUB[j]),
            &xf,
            &yf,
            true,
        )?;
        if all.is_empty() {
            note(
                &c,
                l,
                "the run is shorter than half a trajectory period: no RMS to show",
            )?;
            continue;
        }
        let (a, b) = (10f64.powi(lo), 10f64.powi(hi));
        for (k, ctl) in d.controllers.iter().enumerate().rev() {
            let st = controller_style(&ctl.key, k);
            let pts: Vec<(f64, f64)> = ctl.rms_per_period[j]
                .iter()
                .map(|&(t, v)| (t, if v > 0.0 { v.clamp(a, b) } else { a }))
                .collect();
            if pts.len() > 1 {
                c.draw_series(std::iter::once(DashPath::new(
                    pts.clone(),
                    st,
                    l.line_w(),
                    l,
                )))
                .msg()?;
            }
            let r = l.px(5.0) as i32;
            let colour = rgb(st.rgb);
            let shape = marker_points(marker_shape(&ctl.key, k), r);
            for p in pts {
                let m = Polygon::new(shape.clone(), colour.filled());
                c.draw_series(std::iter::once(EmptyElement::at(p) + m))
                    .msg()?;
            }
        }
    }
    Ok(())
}

fn fnn_output<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &FigureData,
    f: &FnnData,
    l: &Layout,
) -> DrawResult {
    let st = controller_style("fuzzy_fnn", 0);
    let legend = vec![Entry {
        swatch: Swatch::Line(st, l.line_w()),
        label: "τfn, fuzzy + FNN".into(),
    }];
    let body = header(
        root,
        l,
        &title(
            "FNN output τfn, added to the reference (em = qd + τfn − q)",
            d,
        ),
        &subtitle(
            d,
            Some("the compensator of paper Fig. 4, one per joint".into()),
        ),
        &legend,
    )?;
    for (j, area) in two_rows(&body).iter().enumerate() {
        let lines = vec![Line {
            points: f.tau_fn[j].points.clone(),
            style: st,
            width: l.line_w(),
        }];
        let range = padded_range(lines[0].points.iter().map(|p| p.1).chain([0.0]), 0.06);
        let panel = Panel {
            caption: format!("joint {}", j + 1),
            y_name: format!("τfn{}", JOINT_SUB[j]),
            unit: "rad".into(),
            lines,
            hlines: vec![(
                0.0,
                SeriesStyle {
                    rgb: [0x99, 0x99, 0x99],
                    dash: SOLID,
                },
            )],
            bars: vec![],
            y: YAxis::Lin(range, range),
            x: (0.0, d.duration_s),
        };
        time_panel(area, d, l, panel, "t (s)")?;
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// The rule surface

/// Colour bands of the surface (odd, so one band is centred on zero).
const SURFACE_LEVELS: usize = 21;
/// Cells across and up the surface's plotting range.
const SURFACE_CELLS: (usize, usize) = (160, 110);
/// Samples of the surface (`FuzzyLaw::surface`) over the input universe.
const SURFACE_SAMPLES: usize = 241;
/// The plotted range, as a multiple of the input universe (beyond it the inputs saturate).
const SURFACE_MARGIN: f64 = 1.3;

fn level_of(v: f64, lo: f64, hi: f64, n: usize) -> usize {
    let x = ((v - lo) / (hi - lo)).clamp(0.0, 1.0);
    ((x * n as f64) as usize).min(n - 1)
}

fn level_colour(k: usize, n: usize) -> [u8; 3] {
    let c = (k as f64 + 0.5) / n as f64;
    diverging(2.0 * c - 1.0)
}

fn surface<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &FigureData,
    f: &FnnData,
    l: &Layout,
) -> DrawResult {
    let path_styles = [
        SeriesStyle {
            rgb: JOINT_PATH_COLOURS[0],
            dash: SOLID,
        },
        SeriesStyle {
            rgb: JOINT_PATH_COLOURS[1],
            dash: DASHED,
        },
    ];
    let universe_style = SeriesStyle {
        rgb: [0x55, 0x55, 0x55],
        dash: SHORT_DASH,
    };
    let legend = vec![
        Entry {
            swatch: Swatch::Line(path_styles[0], l.line_w()),
            label: "joint 1 (em, ėm)".into(),
        },
        Entry {
            swatch: Swatch::Line(path_styles[1], l.line_w()),
            label: "joint 2 (em, ėm)".into(),
        },
        Entry {
            swatch: Swatch::Line(universe_style, l.px(1.0)),
            label: if f.fuzzy.file.is_some() {
                "the file's input ranges, about zero".into()
            } else {
                "input universe ±1/Ge, ±1/Gde".into()
            },
        },
    ];
    let fz = &f.fuzzy;
    let body = header(
        root,
        l,
        &title(
            "Fuzzy rule surface τf(em, ėm) and the run's operating points",
            d,
        ),
        &subtitle(
            d,
            Some(match &fz.file {
                // An imported controller: its file, not the paper's table.
                Some(file) => format!(
                    "imported from {} · k1, k2 from Ge = {}, Gde = {}, Gu = {} N·m",
                    std::path::Path::new(file)
                        .file_name()
                        .map_or_else(|| file.clone(), |n| n.to_string_lossy().into_owned()),
                    fmt_short(fz.ge, 3),
                    fmt_short(fz.gde, 3),
                    fmt_short(fz.gu, 3)
                ),
                None => format!(
                    "paper Table 1 rules, Figs. 2–3 memberships · Ge = {}, Gde = {}, Gu = {} N·m",
                    fmt_short(fz.ge, 3),
                    fmt_short(fz.gde, 3),
                    fmt_short(fz.gu, 3)
                ),
            }),
        ),
        &legend,
    )?;
    let (w, _) = body.dim_in_pixel();
    let (main, bar) = body.split_horizontally(w.saturating_sub(l.px(130.0)));
    let s = fz.law().surface(SURFACE_SAMPLES, SURFACE_SAMPLES);
    let (ex, ey) = (s.em_max * SURFACE_MARGIN, s.emd_max * SURFACE_MARGIN);
    let (mw, mh) = main.dim_in_pixel();
    let (xc, xf) = lin_axis(-ex, ex, (-ex, ex), max_labels(mw, 90.0, l));
    let (yc, yf) = lin_axis(-ey, ey, (-ey, ey), max_labels(mh, 45.0, l));
    let mut c = build(
        &main,
        l,
        "τf in colour; the path's opening transient lies outside and is cut",
        xc,
        yc,
        86.0,
    )?;
    mesh(&mut c, l, "em (rad)", "ėm (rad/s)", &xf, &yf, false)?;
    // The cells, run-length merged along each row by colour band.
    let (nx, ny) = SURFACE_CELLS;
    let gu = s.gu.abs().max(f64::MIN_POSITIVE);
    let sample = |em: f64, emd: f64| {
        let idx = |v: f64, max: f64, n: usize| {
            let u = ((v / max).clamp(-1.0, 1.0) + 1.0) * 0.5 * (n - 1) as f64;
            (u.round() as usize).min(n - 1)
        };
        s.at(idx(em, s.em_max, s.nx), idx(emd, s.emd_max, s.ny))
    };
    let cx = |i: usize| -ex + 2.0 * ex * i as f64 / nx as f64;
    let cy = |i: usize| -ey + 2.0 * ey * i as f64 / ny as f64;
    let mut rects = Vec::with_capacity(nx * 4);
    for r in 0..ny {
        let yc = 0.5 * (cy(r) + cy(r + 1));
        let mut start = 0;
        let mut cur = usize::MAX;
        for col in 0..=nx {
            let k = if col < nx {
                let xm = 0.5 * (cx(col) + cx(col + 1));
                level_of(sample(xm, yc), -gu, gu, SURFACE_LEVELS)
            } else {
                usize::MAX - 1
            };
            if k != cur {
                if cur < SURFACE_LEVELS {
                    rects.push(Rectangle::new(
                        [(cx(start), cy(r)), (cx(col), cy(r + 1))],
                        rgb(level_colour(cur, SURFACE_LEVELS)).filled(),
                    ));
                }
                start = col;
                cur = k;
            }
        }
    }
    c.draw_series(rects).msg()?;
    // The universe's edge.
    let (ux, uy) = (s.em_max, s.emd_max);
    c.draw_series(std::iter::once(DashPath::new(
        vec![(-ux, -uy), (ux, -uy), (ux, uy), (-ux, uy), (-ux, -uy)],
        universe_style,
        l.px(1.0),
        l,
    )))
    .msg()?;
    // The operating points, clipped to the range shown; a dot where the run ended.
    for j in (0..2).rev() {
        let pts: Vec<(f64, f64)> = f.operating[j].iter().map(|p| (p.em, p.dem)).collect();
        for run in clip_polyline(&pts, (-ex, ex), (-ey, ey)) {
            c.draw_series(std::iter::once(DashPath::new(
                run,
                path_styles[j],
                l.line_w(),
                l,
            )))
            .msg()?;
        }
        if let Some(&last) = pts.last()
            && last.0.abs() <= ex
            && last.1.abs() <= ey
        {
            c.draw_series(std::iter::once(Circle::new(
                last,
                l.px(4.0),
                rgb(path_styles[j].rgb).filled(),
            )))
            .msg()?;
        }
    }
    colour_bar(
        &bar,
        l,
        -gu,
        gu,
        SURFACE_LEVELS,
        ("τf", "N·m"),
        l.px(58.0) + l.caption_font() as u32,
    )
}

/// A vertical colour bar of `n` bands over [lo, hi] with labels on its right.
fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    l: &Layout,
    lo: f64,
    hi: f64,
    n: usize,
    (name, unit): (&str, &str),
    top_px: u32,
) -> DrawResult {
    let (_, h) = area.dim_in_pixel();
    let scale = Scale::for_max(lo.abs().max(hi.abs()), unit);
    let desc = format!("{name} ({})", scale.unit);
    let (lo, hi) = (lo * scale.factor, hi * scale.factor);
    let (yc, yf) = lin_axis(lo, hi, (lo, hi), max_labels(h, 45.0, l).min(9));
    let mut c = ChartBuilder::on(area)
        .margin_top(top_px.saturating_sub(l.px(50.0)))
        .margin_bottom(l.px(4.0) + l.px(50.0))
        .margin_left(l.px(4.0))
        .margin_right(l.px(4.0))
        .x_label_area_size(0)
        .y_label_area_size(0)
        .right_y_label_area_size(l.px(86.0))
        .build_cartesian_2d(0.0..1.0, yc)
        .msg()?;
    c.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(&desc)
        .label_style(font(l.tick_font()))
        .axis_desc_style(font(l.desc_font()))
        .y_label_formatter(&yf)
        .axis_style(RGBColor(0x30, 0x30, 0x30))
        .set_all_tick_mark_size(l.px(5.0))
        .draw()
        .msg()?;
    let step = (hi - lo) / n as f64;
    c.draw_series((0..n).map(|k| {
        Rectangle::new(
            [
                (0.0, lo + k as f64 * step),
                (1.0, lo + (k + 1) as f64 * step),
            ],
            rgb(level_colour(k, n)).filled(),
        )
    }))
    .msg()?;
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// The FNN

/// The x range (scaled input) that shows every membership of `nets` for input `i`.
fn membership_range(nets: &[&Fnn], i: usize) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for n in nets {
        for j in 0..n.p {
            let (m, s) = (n.m[i][j], n.sigma[i][j].abs());
            if m.is_finite() && s.is_finite() {
                lo = lo.min(m - 2.6 * s);
                hi = hi.max(m + 2.6 * s);
            }
        }
    }
    if lo < hi { (lo, hi) } else { (-1.0, 1.0) }
}

fn memberships<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &FigureData,
    f: &FnnData,
    l: &Layout,
) -> DrawResult {
    let fin = controller_style("fuzzy_fnn", 0);
    let ini = SeriesStyle {
        rgb: INITIAL_COLOUR,
        dash: DASHED,
    };
    let band = [0xd6, 0xe4, 0xf0];
    let period = d.period_s();
    let legend = vec![
        Entry {
            swatch: Swatch::Line(ini, l.line_w()),
            label: "initial (t = 0)".into(),
        },
        Entry {
            swatch: Swatch::Line(fin, l.line_w()),
            label: format!("final (t = {} s)", fmt_short(d.duration_s, 3)),
        },
        Entry {
            swatch: Swatch::Box(band),
            label: "inputs seen in the last period".into(),
        },
    ];
    let p = f.last[0].p;
    let body = header(
        root,
        l,
        &title(
            &format!("FNN memberships (p = {p} per input), initial and final"),
            d,
        ),
        &subtitle(
            d,
            Some("the compensator of paper Fig. 4, one per joint; μ = exp(−(s·x − m)²/σ²)".into()),
        ),
        &legend,
    )?;
    let areas = body.split_evenly((2, 2));
    let names = ["em", "ėm"];
    let units = ["rad", "rad/s"];
    for j in 0..2 {
        // The inputs seen over the last period.
        let t_from = d.duration_s - period;
        let (mut seen_lo, mut seen_hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for op in f.operating[j].iter().filter(|o| o.t_s >= t_from) {
            for (i, v) in [op.em, op.dem].into_iter().enumerate() {
                seen_lo[i] = seen_lo[i].min(v);
                seen_hi[i] = seen_hi[i].max(v);
            }
        }
        for i in 0..2 {
            let area = &areas[j * 2 + i];
            let (a, b) = (&f.initial[j], &f.last[j]);
            let scale = if b.input_scale[i] != 0.0 && b.input_scale[i].is_finite() {
                b.input_scale[i]
            } else {
                1.0
            };
            let (xlo, xhi) = membership_range(&[a, b], i);
            let (xlo, xhi) = (
                (xlo / scale).min(xhi / scale),
                (xlo / scale).max(xhi / scale),
            );
            let (w, h) = area.dim_in_pixel();
            let (xc, xf) = lin_axis(xlo, xhi, (xlo, xhi), max_labels(w, 80.0, l));
            let (yc, yf) = lin_axis(0.0, 1.08, (0.0, 1.0), max_labels(h, 40.0, l).min(6));
            let dm = (0..a.p.min(b.p))
                .map(|k| (b.m[i][k] - a.m[i][k]).abs())
                .fold(0.0, f64::max);
            let ds = (0..a.p.min(b.p))
                .map(|k| (b.sigma[i][k] - a.sigma[i][k]).abs())
                .fold(0.0, f64::max);
            let caption = format!(
                "joint {}, {} (x = {}·{}): max |Δm| {}, |Δσ| {}",
                j + 1,
                names[i],
                fmt_short(scale, 3),
                names[i],
                fmt_short(dm, 2),
                fmt_short(ds, 2)
            );
            let mut c = build(area, l, &caption, xc, yc, 70.0)?;
            mesh(
                &mut c,
                l,
                &format!("{} ({})", names[i], units[i]),
                "μ",
                &xf,
                &yf,
                true,
            )?;
            if seen_lo[i] <= seen_hi[i] {
                let px = (xhi - xlo) / w.max(1) as f64 * 3.0;
                let (s0, s1) = (seen_lo[i].max(xlo), seen_hi[i].min(xhi));
                if s0 <= s1 {
                    let c0 = 0.5 * (s0 + s1);
                    let half = (0.5 * (s1 - s0)).max(px);
                    c.draw_series(std::iter::once(Rectangle::new(
                        [(c0 - half, 0.0), (c0 + half, 1.0)],
                        rgb(band).filled(),
                    )))
                    .msg()?;
                }
            }
            for (net, st) in [(b, fin), (a, ini)] {
                for k in 0..net.p {
                    let pts: Vec<(f64, f64)> = (0..=300)
                        .map(|n| {
                            let x = xlo + (xhi - xlo) * n as f64 / 300.0;
                            (x, net.membership(i, k, x * scale))
                        })
                        .collect();
                    c.draw_series(std::iter::once(DashPath::new(pts, st, l.line_w(), l)))
                        .msg()?;
                }
            }
        }
    }
    Ok(())
}

fn weights<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &FigureData,
    f: &FnnData,
    l: &Layout,
) -> DrawResult {
    let p = f.last[0].p.max(1);
    let wmax = f
        .last
        .iter()
        .flat_map(|n| n.w[..n.p * n.p].iter().map(|v| v.abs()))
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    let scale = Scale::for_max(wmax, "rad");
    let lim = if wmax > 0.0 { wmax * scale.factor } else { 1.0 };
    let body = header(
        root,
        l,
        &title(
            &format!("FNN rule weights w ({p} × {p} rules) at t = {} s", fmt_short(d.duration_s, 3)),
            d,
        ),
        &subtitle(
            d,
            Some("the compensator of paper Fig. 4; rule (i, j) pairs em membership i with ėm membership j".into()),
        ),
        &[],
    )?;
    let (w, _) = body.dim_in_pixel();
    let (grid, bar) = body.split_horizontally(w.saturating_sub(l.px(130.0)));
    let halves = grid.split_evenly((1, 2));
    let levels = 41;
    for (j, area) in halves.iter().enumerate() {
        let net = &f.last[j];
        let q = net.p.max(1);
        let ticks: Vec<f64> = (0..q).map(|k| k as f64).collect();
        let xc: Lin = Ticks::new(-0.5..q as f64 - 0.5, ticks.clone(), vec![]);
        let yc: Lin = Ticks::new(-0.5..q as f64 - 0.5, ticks, vec![]);
        let idx = |v: &f64| format!("{}", v.round() as i64 + 1);
        let mut c = build(area, l, &format!("joint {}", j + 1), xc, yc, 60.0)?;
        mesh(
            &mut c,
            l,
            "ėm membership j",
            "em membership i",
            &idx,
            &idx,
            false,
        )?;
        let (cw, ch) = c.plotting_area().dim_in_pixel();
        let (cell_w, cell_h) = (cw as f64 / q as f64, ch as f64 / q as f64);
        let room = cell_w >= 64.0 * l.s && cell_h >= 22.0 * l.s;
        for a in 0..q {
            for b in 0..q {
                let v = net.w[a * q + b] * scale.factor;
                let k = level_of(v, -lim, lim, levels);
                let col = level_colour(k, levels);
                let (x, y) = (b as f64, a as f64);
                c.draw_series(std::iter::once(Rectangle::new(
                    [(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)],
                    rgb(col).filled(),
                )))
                .msg()?;
                if room {
                    let tc = text_on(col);
                    let st = font(l.tick_font())
                        .color(&tc)
                        .pos(Pos::new(HPos::Center, VPos::Center));
                    c.draw_series(std::iter::once(Text::new(fmt_sig(v, 3), (x, y), st)))
                        .msg()?;
                }
            }
        }
        // Cell borders.
        let grey = RGBColor(0xff, 0xff, 0xff).stroke_width(1);
        for k in 0..=q {
            let v = k as f64 - 0.5;
            c.draw_series(std::iter::once(PathElement::new(
                vec![(v, -0.5), (v, q as f64 - 0.5)],
                grey,
            )))
            .msg()?;
            c.draw_series(std::iter::once(PathElement::new(
                vec![(-0.5, v), (q as f64 - 0.5, v)],
                grey,
            )))
            .msg()?;
        }
    }
    colour_bar(
        &bar,
        l,
        -lim,
        lim,
        levels,
        ("w", scale.unit.as_str()),
        l.px(58.0) + l.caption_font() as u32,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_decades_floor_and_span() {
        let v = [1e-4, 3e-3, 0.2, 1e-12];
        let (lo, hi) = log_decades(&v, 8);
        assert_eq!(hi, 0);
        assert!((-8..=-2).contains(&lo));
        assert_eq!(log_decades(&[], 8), (-6, 0));
        assert_eq!(log_decades(&[1.0], 8), (-1, 1));
    }

    #[test]
    fn intervals_merge_runs() {
        let t: Vec<f64> = (0..100).map(|k| k as f64 * 1e-3).chain([5.0]).collect();
        let iv = intervals(&t, 1e-3, 0.02);
        assert_eq!(iv.len(), 2);
        assert!((iv[0].0 - 0.0).abs() < 1e-12 && (iv[0].1 - 0.1).abs() < 1e-9);
        assert!((iv[1].1 - iv[1].0 - 0.02).abs() < 1e-12);
    }

    #[test]
    fn multiples_are_inside() {
        assert_eq!(multiples(-0.25, 0.25, 0.1), vec![-0.2, -0.1, 0.0, 0.1, 0.2]);
        assert!(multiples(1.0, 0.0, 0.1).is_empty());
    }
}

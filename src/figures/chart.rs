//! Charts shared by the run and sweep figures: an f64 axis with its ticks given, linear and log
//! axes with nice ticks, the chart builder and its mesh, a note for an empty chart, the two
//! joint rows, and the chart of a vertical colour bar.

use plotters::backend::DrawingBackend;
use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::draw::{DrawResult, Layout, OrMsg, decimals_for, fit_text, font, positive, tick_step};

/// A linear axis with its ticks given.
pub(super) type Lin = Ticks<RangedCoordf64>;
/// A log axis with its ticks given.
pub(super) type Log = Ticks<LogCoord<f64>>;
/// A tick label formatter.
pub(super) type Fmt = Box<dyn Fn(&f64) -> String>;

/// An axis with the tick (bold) and grid (light) values given, not searched for. (plotters'
/// own `WithKeyPoints` drops the value formatter of a linear f64 axis.)
pub(super) struct Ticks<R> {
    inner: R,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl<R: Ranged<ValueType = f64>> Ticks<R> {
    /// The axis `inner` with ticks at `bold` and grid lines at `light`.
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
    (
        coord,
        Box::new(move |v: &f64| crate::fmt::typeset_fixed(*v, decimals)),
    )
}

/// The leading digit of a nice step (1, 2 or 5).
fn step_digit(step: f64) -> u32 {
    let m = step / 10f64.powf(step.log10().floor());
    m.round() as u32
}

/// The multiples of `step` in [lo, hi] (none for a bad step or range, or too many).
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
    (coord, Box::new(|v: &f64| crate::fmt::decade(*v)))
}

/// How many tick labels fit `px` pixels at `per_label` px each (at scale 1): 3 to 12.
pub(super) fn max_labels(px: u32, per_label: f64, l: &Layout) -> usize {
    ((px as f64 / (per_label * l.s)) as usize).clamp(3, 12)
}

/// A chart on `area` with its caption fitted to the width, the usual margins and a y label
/// area `y_label_px` wide (at scale 1).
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

/// The axes of `chart`, their descriptions and tick labels, and (with `grid`) the grid lines.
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

/// The body split into the rows of joint 1 (top) and joint 2.
pub(super) fn two_rows<DB: DrawingBackend>(
    body: &DrawingArea<DB, Shift>,
) -> Vec<DrawingArea<DB, Shift>> {
    body.split_evenly((2, 1))
}

/// The chart of a vertical colour bar on `area`: x over [0, 1] for the bands, the y axis `y`
/// labelled on the right with `yf` and described by `desc`, its top `top_px` below the area's
/// (so it lines up with the plots beside it).
pub(super) fn colour_bar_chart<'a, DB, Y>(
    area: &'a DrawingArea<DB, Shift>,
    l: &Layout,
    (y, yf): (Y, Fmt),
    desc: &str,
    top_px: u32,
) -> DrawResult<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>>
where
    DB: DrawingBackend,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let mut c = ChartBuilder::on(area)
        .margin_top(top_px.saturating_sub(l.px(50.0)))
        .margin_bottom(l.px(4.0) + l.px(50.0))
        .margin_left(l.px(4.0))
        .margin_right(l.px(4.0))
        .x_label_area_size(0)
        .y_label_area_size(0)
        .right_y_label_area_size(l.px(86.0))
        .build_cartesian_2d(0.0..1.0, y)
        .msg()?;
    c.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(desc)
        .label_style(font(l.tick_font()))
        .axis_desc_style(font(l.desc_font()))
        .y_label_formatter(&yf)
        .axis_style(RGBColor(0x30, 0x30, 0x30))
        .set_all_tick_mark_size(l.px(5.0))
        .draw()
        .msg()?;
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn multiples_are_inside() {
        assert_eq!(multiples(-0.25, 0.25, 0.1), vec![-0.2, -0.1, 0.0, 0.1, 0.2]);
        assert!(multiples(1.0, 0.0, 0.1).is_empty());
    }
}

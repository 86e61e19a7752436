//! Colour levels of the rule surface and the FNN weights: values binned into the bands of the
//! diverging colour map, and the colour bar that names them.

use plotters::backend::DrawingBackend;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::figures::chart::{colour_bar_chart, lin_axis, max_labels};
use crate::figures::draw::{DrawResult, Layout, OrMsg, PowerScale, diverging, rgb};

/// The band (0 to n − 1) of `v` when [lo, hi] is cut into `n`; values outside go to the ends.
pub(super) fn level_of(v: f64, lo: f64, hi: f64, n: usize) -> usize {
    let x = ((v - lo) / (hi - lo)).clamp(0.0, 1.0);
    ((x * n as f64) as usize).min(n - 1)
}

/// The colour of band `k` of `n`: the diverging map at the band's middle.
pub(super) fn level_colour(k: usize, n: usize) -> [u8; 3] {
    let c = (k as f64 + 0.5) / n as f64;
    diverging(2.0 * c - 1.0)
}

/// A vertical colour bar of `n` bands over [lo, hi] with labels on its right, its top `top_px`
/// below the area's.
pub(super) fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    l: &Layout,
    (lo, hi): (f64, f64),
    n: usize,
    (name, unit): (&str, &str),
    top_px: u32,
) -> DrawResult {
    let (_, h) = area.dim_in_pixel();
    let scale = PowerScale::for_max(lo.abs().max(hi.abs()), unit);
    let desc = format!("{name} ({})", scale.unit);
    let (lo, hi) = (lo * scale.factor, hi * scale.factor);
    let y_axis = lin_axis(lo, hi, (lo, hi), max_labels(h, 45.0, l).min(9));
    let mut c = colour_bar_chart(area, l, y_axis, &desc, top_px)?;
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

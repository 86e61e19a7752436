//! The figures of a sweep: a robustness map (a heatmap over the first two `--vary` keys, one
//! panel per joint, log colour scale with a colour bar) per controller and for computed torque
//! over fuzzy + FNN, or the Monte Carlo distribution (the share of runs at or below each value,
//! on a log axis) of a sweep without `--vary`: the figures and their rendering here, the two kinds
//! of figure in [`map`] and [`distribution`].

mod distribution;
mod map;

use plotters::backend::{BitMapBackend, DrawingBackend, SVGBackend};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::draw::{DrawResult, Layout, OrMsg};
use super::{SweepData, SweepShape};
use map::GridAxes;

/// Which sweep figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum SweepFigure {
    /// The map of `SweepShape::Grid::maps[i]`.
    Map(usize),
    /// The Monte Carlo distribution.
    Distribution,
}

/// The figure as SVG text.
pub(super) fn svg(fig: SweepFigure, data: &SweepData, size: (u32, u32)) -> DrawResult<Vec<u8>> {
    let mut s = String::with_capacity(128 * 1024);
    {
        let root = SVGBackend::with_string(&mut s, size).into_drawing_area();
        root.fill(&WHITE).msg()?;
        draw(fig, &root, data, &Layout::new(size, false))?;
        root.present().msg()?;
    }
    Ok(s.into_bytes())
}

/// The figure as RGB8 pixels.
pub(super) fn bitmap(fig: SweepFigure, data: &SweepData, size: (u32, u32)) -> DrawResult<Vec<u8>> {
    let mut buf = vec![255u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        draw(fig, &root, data, &Layout::new(size, true))?;
        root.present().msg()?;
    }
    Ok(buf)
}

/// Draws figure `fig` of `d` onto `root`.
fn draw<DB: DrawingBackend>(
    fig: SweepFigure,
    root: &DrawingArea<DB, Shift>,
    d: &SweepData,
    l: &Layout,
) -> DrawResult {
    match (&d.shape, fig) {
        (
            SweepShape::Grid {
                x,
                y,
                runs_per_cell,
                maps,
            },
            SweepFigure::Map(i),
        ) => {
            let m = maps.get(i).ok_or("no such map")?;
            let grid = GridAxes { x, y: y.as_ref() };
            map::map(root, d, m, grid, *runs_per_cell, l)
        }
        (SweepShape::Distribution { controllers }, SweepFigure::Distribution) => {
            distribution::distribution(root, d, controllers, l)
        }
        _ => Err("this figure does not fit the sweep".into()),
    }
}

/// The viridis colour map on [0, 1] (dark blue to yellow), by its five quartile stops: it
/// rises in lightness throughout, so it reads in grey too.
pub(super) fn sequential(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        1.0
    };
    let u = t * 4.0;
    let k = (u.floor() as usize).min(3);
    let f = u - k as f64;
    let mix = |c: usize| (STOPS[k][c] + (STOPS[k + 1][c] - STOPS[k][c]) * f).round() as u8;
    [mix(0), mix(1), mix(2)]
}

/// Decades [lo, hi] that hold the positive finite values (at least one decade).
pub(super) fn decades(values: impl Iterator<Item = f64>) -> Option<(i32, i32)> {
    let (mut min, mut max) = (f64::INFINITY, 0.0f64);
    for v in values.filter(|v| v.is_finite() && *v > 0.0) {
        min = min.min(v);
        max = max.max(v);
    }
    if !min.is_finite() {
        return None;
    }
    let lo = min.log10().floor() as i32;
    let hi = (max.log10().ceil() as i32).max(lo + 1);
    Some((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_colour_map_rises_in_lightness() {
        let grey = |c: [u8; 3]| 0.299 * c[0] as f64 + 0.587 * c[1] as f64 + 0.114 * c[2] as f64;
        let mut last = -1.0;
        for k in 0..=20 {
            let g = grey(sequential(k as f64 / 20.0));
            assert!(g > last, "{k}: {g} after {last}");
            last = g;
        }
        assert_eq!(sequential(0.0), [68, 1, 84]);
        assert_eq!(sequential(1.0), [253, 231, 37]);
        assert_eq!(sequential(f64::INFINITY), [253, 231, 37]);
    }

    #[test]
    fn decades_hold_the_values() {
        assert_eq!(decades([3e-5, 4e-4].into_iter()), Some((-5, -3)));
        assert_eq!(decades([1.0].into_iter()), Some((0, 1)));
        assert_eq!(decades([0.0, f64::NAN].into_iter()), None);
    }
}

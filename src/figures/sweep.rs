//! The figures of a sweep: a robustness map (a heatmap over the first two `--vary` keys, one
//! panel per joint, log colour scale with a colour bar) per controller and for computed torque
//! over fuzzy + FNN, or the Monte Carlo distribution (the share of runs at or below each value,
//! on a log axis) of a sweep without `--vary`.

use plotters::backend::{BitMapBackend, DrawingBackend, SVGBackend};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::chart::{Lin, Ticks, build, lin_axis, log_axis, max_labels, mesh, note, two_rows};
use super::draw::{
    DashPath, DrawResult, Entry, Layout, OrMsg, Swatch, controller_style, fmt_short, font, header,
    rgb, text_on,
};
use super::{MapCell, RATIO_CLAIM, SweepAxis, SweepData, SweepDistribution, SweepMap, SweepShape};

/// Which sweep figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Figure {
    /// The map of `SweepShape::Grid::maps[i]`.
    Map(usize),
    /// The Monte Carlo distribution.
    Distribution,
}

/// The colour of a diverged cell (dark grey, marked ×).
pub const DIVERGED_COLOUR: [u8; 3] = [0x3a, 0x3a, 0x3a];

/// The colour of a cell without a run (light grey, marked ·).
pub const MISSING_COLOUR: [u8; 3] = [0xdd, 0xdd, 0xdd];

/// Points drawn per distribution curve at most (evenly spaced ranks).
const MAX_CURVE_POINTS: usize = 2000;

/// Colour-bar bands.
const BANDS: usize = 64;

/// The figure as SVG text.
pub(super) fn svg(fig: Figure, data: &SweepData, size: (u32, u32)) -> DrawResult<Vec<u8>> {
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
pub(super) fn bitmap(fig: Figure, data: &SweepData, size: (u32, u32)) -> DrawResult<Vec<u8>> {
    let mut buf = vec![255u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        draw(fig, &root, data, &Layout::new(size, true))?;
        root.present().msg()?;
    }
    Ok(buf)
}

fn draw<DB: DrawingBackend>(
    fig: Figure,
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
            Figure::Map(i),
        ) => {
            let m = maps.get(i).ok_or("no such map")?;
            map(root, d, m, x, y.as_ref(), *runs_per_cell, l)
        }
        (SweepShape::Distribution { controllers }, Figure::Distribution) => {
            distribution(root, d, controllers, l)
        }
        _ => Err("this figure does not fit the sweep".into()),
    }
}

/// The viridis colour map on [0, 1] (dark blue to yellow), by its five quartile stops: it
/// rises in lightness throughout, so it reads in grey too.
pub fn sequential(t: f64) -> [u8; 3] {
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
fn decades(values: impl Iterator<Item = f64>) -> Option<(i32, i32)> {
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

/// Where `v` falls in the decades, 0 to 1 (∞ at the top, zero and below at the bottom).
fn position(v: f64, (lo, hi): (i32, i32)) -> f64 {
    if v.is_infinite() && v > 0.0 {
        return 1.0;
    }
    if v.is_nan() || v <= 0.0 {
        return 0.0;
    }
    ((v.log10() - lo as f64) / (hi - lo) as f64).clamp(0.0, 1.0)
}

/// A cell value in a few characters.
fn cell_text(v: f64) -> String {
    if v.is_infinite() {
        return "∞".into();
    }
    let a = v.abs();
    if a != 0.0 && !(0.01..1000.0).contains(&a) {
        let e = a.log10().floor() as i32;
        format!("{:.1}e{e}", v / 10f64.powi(e)).replace('-', "−")
    } else {
        fmt_short(v, 3)
    }
}

/// Tick positions 0..n (every k-th so that at most `max` are labelled).
fn index_ticks(n: usize, max: usize) -> Vec<f64> {
    let every = n.div_ceil(max.max(1)).max(1);
    (0..n).step_by(every).map(|i| i as f64).collect()
}

#[allow(clippy::too_many_arguments)]
fn map<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &SweepData,
    m: &SweepMap,
    x: &SweepAxis,
    y: Option<&SweepAxis>,
    per_cell: u64,
    l: &Layout,
) -> DrawResult {
    let mut legend = vec![
        Entry {
            swatch: Swatch::Box(DIVERGED_COLOUR),
            label: "× diverged".into(),
        },
        Entry {
            swatch: Swatch::Box(MISSING_COLOUR),
            label: "· no run".into(),
        },
    ];
    if m.ratio {
        legend.push(Entry {
            swatch: Swatch::Box([0, 0, 0]),
            label: format!("outlined: below {RATIO_CLAIM}×, the paper's claim fails"),
        });
    }
    let mut sub = format!(
        "sweep {} · {} of {} runs · {}",
        d.name, d.runs, d.runs_planned, d.how
    );
    if per_cell > 1 {
        sub.push_str(&format!(" · each cell the worst of {per_cell} runs"));
    }
    sub.push_str(" · log colour scale");
    let body = header(
        root,
        l,
        &format!("Robustness map: {} — {}", m.what, d.preset),
        &sub,
        &legend,
    )?;
    let (w, _) = body.dim_in_pixel();
    let (main, bar) = body.split_horizontally(w.saturating_sub(l.px(130.0)));
    let range = decades(m.cells.iter().flatten().flatten().filter_map(|c| match c {
        MapCell::Value(v) if v.is_finite() => Some(*v),
        _ => None,
    }))
    .unwrap_or((-1, 0));
    let nx = x.values.len().max(1);
    let ny = y.map_or(1, |a| a.values.len().max(1));
    for (j, area) in two_rows(&main).iter().enumerate() {
        let (aw, ah) = area.dim_in_pixel();
        let xt = index_ticks(nx, max_labels(aw, 70.0, l));
        let yt = index_ticks(ny, max_labels(ah, 30.0, l));
        let xc: Lin = Ticks::new(-0.5..nx as f64 - 0.5, xt, vec![]);
        let yc: Lin = Ticks::new(-0.5..ny as f64 - 0.5, yt, vec![]);
        let label_of = |axis: Option<&SweepAxis>| {
            let values = axis.map(|a| a.values.clone()).unwrap_or_default();
            move |v: &f64| {
                let i = v.round();
                if i < 0.0 {
                    return String::new();
                }
                values
                    .get(i as usize)
                    .map_or(String::new(), |x| fmt_short(*x, 4))
            }
        };
        let (xf, yf) = (label_of(Some(x)), label_of(y));
        let mut c = build(area, l, &format!("joint {}", j + 1), xc, yc, 70.0)?;
        mesh(
            &mut c,
            l,
            &x.name,
            y.map_or("", |a| a.name.as_str()),
            &xf,
            &yf,
            false,
        )?;
        let (cw, ch) = c.plotting_area().dim_in_pixel();
        let (cell_w, cell_h) = (cw as f64 / nx as f64, ch as f64 / ny as f64);
        let room = cell_w >= 56.0 * l.s && cell_h >= 20.0 * l.s;
        let mark_room = cell_w >= 10.0 * l.s && cell_h >= 10.0 * l.s;
        let cells = &m.cells[j];
        let mut rects = Vec::with_capacity(nx * ny);
        let mut texts = Vec::new();
        let mut outlines = Vec::new();
        for (ix, col) in cells.iter().enumerate().take(nx) {
            for (iy, cell) in col.iter().enumerate().take(ny) {
                let (cx, cy) = (ix as f64, iy as f64);
                let (colour, text) = match *cell {
                    MapCell::Value(v) => {
                        let colour = sequential(position(v, range));
                        (colour, room.then(|| cell_text(v)))
                    }
                    MapCell::Diverged => (DIVERGED_COLOUR, mark_room.then(|| "×".to_string())),
                    MapCell::Missing => (MISSING_COLOUR, mark_room.then(|| "·".to_string())),
                };
                rects.push(Rectangle::new(
                    [(cx - 0.5, cy - 0.5), (cx + 0.5, cy + 0.5)],
                    rgb(colour).filled(),
                ));
                if let Some(t) = text {
                    texts.push((t, (cx, cy), text_on(colour)));
                }
                if m.ratio && matches!(*cell, MapCell::Value(v) if v < RATIO_CLAIM) {
                    outlines.push([(cx - 0.42, cy - 0.42), (cx + 0.42, cy + 0.42)]);
                }
            }
        }
        c.draw_series(rects).msg()?;
        let stroke = l.px(2.0);
        for r in outlines {
            c.draw_series(std::iter::once(Rectangle::new(
                r,
                RGBColor(0, 0, 0).stroke_width(stroke),
            )))
            .msg()?;
        }
        for (t, at, colour) in texts {
            let st = font(l.tick_font())
                .color(&colour)
                .pos(Pos::new(HPos::Center, VPos::Center));
            c.draw_series(std::iter::once(Text::new(t, at, st))).msg()?;
        }
    }
    log_colour_bar(
        &bar,
        l,
        range,
        (&m.what, &m.unit),
        m.ratio.then_some(RATIO_CLAIM),
        l.px(58.0) + l.caption_font() as u32,
    )
}

/// A vertical colour bar over the decades `(lo, hi)` with labels at powers of ten, and a black
/// line at `mark` when it is inside.
fn log_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    l: &Layout,
    (lo, hi): (i32, i32),
    (name, unit): (&str, &str),
    mark: Option<f64>,
    top_px: u32,
) -> DrawResult {
    let (yc, yf) = log_axis(lo, hi);
    let desc = format!("{name} ({unit})");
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
    let span = (hi - lo) as f64;
    let at = |k: usize| 10f64.powf(lo as f64 + span * k as f64 / BANDS as f64);
    c.draw_series((0..BANDS).map(|k| {
        Rectangle::new(
            [(0.0, at(k)), (1.0, at(k + 1))],
            rgb(sequential((k as f64 + 0.5) / BANDS as f64)).filled(),
        )
    }))
    .msg()?;
    if let Some(v) = mark
        && v > 10f64.powi(lo)
        && v < 10f64.powi(hi)
    {
        c.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, v), (1.0, v)],
            RGBColor(0, 0, 0).stroke_width(l.px(2.0)),
        )))
        .msg()?;
    }
    Ok(())
}

fn distribution<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &SweepData,
    ctls: &[SweepDistribution],
    l: &Layout,
) -> DrawResult {
    let legend: Vec<Entry> = ctls
        .iter()
        .enumerate()
        .map(|(k, c)| Entry {
            swatch: Swatch::Line(controller_style(&c.key, k), l.line_w()),
            label: if c.diverged > 0 {
                format!("{} ({} diverged)", c.label, c.diverged)
            } else {
                c.label.clone()
            },
        })
        .collect();
    let body = header(
        root,
        l,
        &format!("Monte Carlo distribution of {} — {}", d.measure, d.preset),
        &format!(
            "sweep {} · {} of {} runs · {} · the share of runs at or below each value",
            d.name, d.runs, d.runs_planned, d.how
        ),
        &legend,
    )?;
    let n = d.runs.max(1) as f64;
    for (j, area) in two_rows(&body).iter().enumerate() {
        let range = decades(ctls.iter().flat_map(|c| c.values[j].iter().copied()));
        let (lo, hi) = range.unwrap_or((-6, 0));
        let (_, h) = area.dim_in_pixel();
        let (xc, xf) = log_axis(lo, hi);
        let (yc, yf) = lin_axis(0.0, 1.0, (0.0, 1.0), max_labels(h, 45.0, l));
        let mut c = build(area, l, &format!("joint {}", j + 1), xc, yc, 70.0)?;
        mesh(
            &mut c,
            l,
            &format!("{} joint {} ({})", d.measure, j + 1, d.unit),
            "share of runs ≤ x",
            &xf,
            &yf,
            true,
        )?;
        if range.is_none() {
            note(&c, l, "no run has a finite value to show")?;
            continue;
        }
        let (a, b) = (10f64.powi(lo), 10f64.powi(hi));
        for (k, ctl) in ctls.iter().enumerate().rev() {
            let v = &ctl.values[j];
            if v.is_empty() {
                continue;
            }
            // Evenly spaced ranks when there are many runs; every run otherwise.
            let step = v.len().div_ceil(MAX_CURVE_POINTS).max(1);
            let mut pts = vec![(v[0].clamp(a, b), 0.0)];
            let mut i = 0;
            while i < v.len() {
                let x = v[i].clamp(a, b);
                let below = i as f64 / n;
                let upto = (i + 1) as f64 / n;
                pts.push((x, below));
                pts.push((x, upto));
                i = if i + step >= v.len() && i + 1 < v.len() {
                    v.len() - 1
                } else {
                    i + step
                };
            }
            if let Some(&(x, y)) = pts.last()
                && x < b
            {
                pts.push((b, y));
            }
            c.draw_series(std::iter::once(DashPath::new(
                pts,
                controller_style(&ctl.key, k),
                l.line_w(),
                l,
            )))
            .msg()?;
        }
    }
    Ok(())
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
    fn decades_and_positions() {
        assert_eq!(decades([3e-5, 4e-4].into_iter()), Some((-5, -3)));
        assert_eq!(decades([1.0].into_iter()), Some((0, 1)));
        assert_eq!(decades([0.0, f64::NAN].into_iter()), None);
        assert_eq!(position(1e-4, (-5, -3)), 0.5);
        assert_eq!(position(f64::INFINITY, (-5, -3)), 1.0);
        assert_eq!(position(0.0, (-5, -3)), 0.0);
    }

    #[test]
    fn cell_texts_are_short() {
        assert_eq!(cell_text(1.234e-4), "1.2e−4");
        assert_eq!(cell_text(42.0), "42");
        assert_eq!(cell_text(f64::INFINITY), "∞");
        assert_eq!(
            index_ticks(33, 10),
            (0..33).step_by(4).map(|i| i as f64).collect::<Vec<_>>()
        );
    }
}

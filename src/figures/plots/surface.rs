//! The fuzzy rule surface τf(em, ėm) in colour, the input universe's edge, and the run's
//! operating points over it. The surface is first laid out as colour bands (plain data), then
//! drawn.

use plotters::backend::DrawingBackend;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::levels::{colour_bar, level_colour, level_of};
use super::text::{subtitle, title};
use crate::figures::chart::{Lin, build, lin_axis, max_labels, mesh};
use crate::figures::draw::{
    DASHED, DashPath, DrawResult, Layout, LegendEntry, OrMsg, SHORT_DASH, SOLID, SeriesStyle,
    Swatch, clip_polyline, header, rgb,
};
use crate::figures::{FigureData, FnnData, JOINT_PATH_COLOURS};
use crate::sim::fuzzy::{FuzzyParams, Surface};

/// The surface's resolution: colour bands (odd, so one band is centred on zero) and cells across
/// and up the plotting range, each cell coloured by the surface bilinearly interpolated at its
/// centre. Fine enough that the colours run smoothly (adjacent bands 2 % of the scale apart in
/// a bitmap, 5 % in SVG, where each run of cells is an element and the file is kept under
/// about 400 kB); at most 200 × 200 cells, to keep the work per figure small.
#[derive(Clone, Copy, Debug)]
struct Resolution {
    levels: usize,
    cells: (usize, usize),
}

impl Resolution {
    fn of(l: &Layout) -> Self {
        if l.bitmap {
            Resolution {
                levels: 101,
                cells: (200, 200),
            }
        } else {
            Resolution {
                levels: 41,
                cells: (200, 110),
            }
        }
    }
}
/// Samples of the surface (`FuzzyLaw::surface`) over the input universe.
const SURFACE_SAMPLES: usize = 241;
/// The plotted range, as a multiple of the input universe (beyond it the inputs saturate).
const SURFACE_MARGIN: f64 = 1.3;

/// The operating paths of joint 1 and joint 2.
const PATH_STYLES: [SeriesStyle; 2] = [
    SeriesStyle {
        rgb: JOINT_PATH_COLOURS[0],
        dash: SOLID,
    },
    SeriesStyle {
        rgb: JOINT_PATH_COLOURS[1],
        dash: DASHED,
    },
];

/// The edge of the input universe.
const UNIVERSE_STYLE: SeriesStyle = SeriesStyle {
    rgb: [0x55, 0x55, 0x55],
    dash: SHORT_DASH,
};

/// A run of surface cells in one row that share a colour band.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Band {
    /// Opposite corners (em, ėm).
    corners: [(f64, f64); 2],
    /// The colour band, 0 to the resolution's levels − 1.
    level: usize,
}

/// The rule surface with the operating points of both joints, and its colour bar.
pub(super) fn surface<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &FigureData,
    f: &FnnData,
    l: &Layout,
) -> DrawResult {
    let body = header(
        root,
        l,
        &title(
            "Fuzzy rule surface τf(em, ėm) and the run's operating points",
            d,
        ),
        &subtitle(d, Some(surface_note(&f.fuzzy))),
        &surface_legend(f, l),
    )?;
    let (w, _) = body.dim_in_pixel();
    let (main, bar) = body.split_horizontally(w.saturating_sub(l.px(130.0)));
    let s = f.fuzzy.law().surface(SURFACE_SAMPLES, SURFACE_SAMPLES);
    let extent = (s.em_max * SURFACE_MARGIN, s.emd_max * SURFACE_MARGIN);
    let mut c = surface_chart(&main, l, extent)?;
    let res = Resolution::of(l);
    let bands = surface_bands(&s, extent, res);
    c.draw_series(
        bands
            .iter()
            .map(|b| Rectangle::new(b.corners, rgb(level_colour(b.level, res.levels)).filled())),
    )
    .msg()?;
    draw_universe_edge(&mut c, l, &s)?;
    draw_operating_paths(&mut c, l, f, extent)?;
    let gu = output_range(&s);
    colour_bar(
        &bar,
        l,
        (-gu, gu),
        res.levels,
        ("τf", "N·m"),
        l.px(58.0) + l.caption_font() as u32,
    )
}

/// The joints' paths and the universe's edge.
fn surface_legend(f: &FnnData, l: &Layout) -> Vec<LegendEntry> {
    vec![
        LegendEntry {
            swatch: Swatch::Line(PATH_STYLES[0], l.line_w()),
            label: "joint 1 (em, ėm)".into(),
        },
        LegendEntry {
            swatch: Swatch::Line(PATH_STYLES[1], l.line_w()),
            label: "joint 2 (em, ėm)".into(),
        },
        LegendEntry {
            swatch: Swatch::Line(UNIVERSE_STYLE, l.px(1.0)),
            label: if f.fuzzy.file.is_some() {
                "the file's input ranges, about zero".into()
            } else {
                "input universe ±1/Ge, ±1/Gde".into()
            },
        },
    ]
}

/// Where the rules come from and the scalings: the paper's table, or an imported controller's
/// file (by its name).
fn surface_note(fz: &FuzzyParams) -> String {
    match &fz.file {
        Some(file) => format!(
            "imported from {} · k1, k2 from Ge = {}, Gde = {}, Gu = {} N·m",
            std::path::Path::new(file)
                .file_name()
                .map_or_else(|| file.clone(), |n| n.to_string_lossy().into_owned()),
            crate::fmt::typeset_short(fz.ge, 3),
            crate::fmt::typeset_short(fz.gde, 3),
            crate::fmt::typeset_short(fz.gu, 3)
        ),
        None => format!(
            "paper Table 1 rules, Figs. 2–3 memberships · Ge = {}, Gde = {}, Gu = {} N·m",
            crate::fmt::typeset_short(fz.ge, 3),
            crate::fmt::typeset_short(fz.gde, 3),
            crate::fmt::typeset_short(fz.gu, 3)
        ),
    }
}

/// The chart over ±`extent` (em, ėm) with its axes.
fn surface_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    l: &Layout,
    (ex, ey): (f64, f64),
) -> DrawResult<ChartContext<'a, DB, Cartesian2d<Lin, Lin>>> {
    let (mw, mh) = area.dim_in_pixel();
    let (xc, xf) = lin_axis(-ex, ex, (-ex, ex), max_labels(mw, 90.0, l));
    let (yc, yf) = lin_axis(-ey, ey, (-ey, ey), max_labels(mh, 45.0, l));
    let mut c = build(
        area,
        l,
        "τf in colour; the path's opening transient lies outside and is cut",
        xc,
        yc,
        86.0,
    )?;
    mesh(&mut c, l, "em (rad)", "ėm (rad/s)", &xf, &yf, false)?;
    Ok(c)
}

/// The half-range of the colour scale: the surface's output scale |Gu| (never zero).
fn output_range(s: &Surface) -> f64 {
    s.gu.abs().max(f64::MIN_POSITIVE)
}

/// The surface at (em, ėm), interpolated bilinearly between its four nearest samples, the
/// inputs saturated at the universe's edge.
fn sample_at(s: &Surface, em: f64, emd: f64) -> f64 {
    // The sample index below u, and how far u lies past it (0 to 1).
    let cell = |v: f64, max: f64, n: usize| {
        let u = ((v / max).clamp(-1.0, 1.0) + 1.0) * 0.5 * (n - 1) as f64;
        let i = (u.floor() as usize).min(n.saturating_sub(2));
        (i, (u - i as f64).clamp(0.0, 1.0))
    };
    if s.nx < 2 || s.ny < 2 {
        return s.at(0, 0);
    }
    let (c, fx) = cell(em, s.em_max, s.nx);
    let (r, fy) = cell(emd, s.emd_max, s.ny);
    let lo = s.at(c, r) * (1.0 - fx) + s.at(c + 1, r) * fx;
    let hi = s.at(c, r + 1) * (1.0 - fx) + s.at(c + 1, r + 1) * fx;
    lo * (1.0 - fy) + hi * fy
}

/// The resolution's cells over ±`extent`, each coloured by the surface at its centre, merged
/// along each row into runs of one band.
fn surface_bands(s: &Surface, (ex, ey): (f64, f64), res: Resolution) -> Vec<Band> {
    let (nx, ny) = res.cells;
    let gu = output_range(s);
    let cx = |i: usize| -ex + 2.0 * ex * i as f64 / nx as f64;
    let cy = |i: usize| -ey + 2.0 * ey * i as f64 / ny as f64;
    let mut bands = Vec::with_capacity(nx * 4);
    for r in 0..ny {
        let yc = 0.5 * (cy(r) + cy(r + 1));
        let levels: Vec<usize> = (0..nx)
            .map(|col| {
                let xm = 0.5 * (cx(col) + cx(col + 1));
                level_of(sample_at(s, xm, yc), -gu, gu, res.levels)
            })
            .collect();
        for (start, end, level) in runs(&levels) {
            bands.push(Band {
                corners: [(cx(start), cy(r)), (cx(end), cy(r + 1))],
                level,
            });
        }
    }
    bands
}

/// The maximal runs of equal values: (first index, index past the last, value), in order.
fn runs(values: &[usize]) -> Vec<(usize, usize, usize)> {
    let mut out: Vec<(usize, usize, usize)> = Vec::new();
    for (i, &v) in values.iter().enumerate() {
        match out.last_mut() {
            Some(run) if run.2 == v => run.1 = i + 1,
            _ => out.push((i, i + 1, v)),
        }
    }
    out
}

/// The dashed edge of the input universe.
fn draw_universe_edge<DB: DrawingBackend>(
    c: &mut ChartContext<'_, DB, Cartesian2d<Lin, Lin>>,
    l: &Layout,
    s: &Surface,
) -> DrawResult {
    let (ux, uy) = (s.em_max, s.emd_max);
    c.draw_series(std::iter::once(DashPath::new(
        vec![(-ux, -uy), (ux, -uy), (ux, uy), (-ux, uy), (-ux, -uy)],
        UNIVERSE_STYLE,
        l.px(1.0),
        l,
    )))
    .msg()?;
    Ok(())
}

/// The operating points of joint 2, then joint 1, clipped to ±`extent`, with a dot where the
/// run ended when that is inside.
fn draw_operating_paths<DB: DrawingBackend>(
    c: &mut ChartContext<'_, DB, Cartesian2d<Lin, Lin>>,
    l: &Layout,
    f: &FnnData,
    (ex, ey): (f64, f64),
) -> DrawResult {
    for j in (0..2).rev() {
        let pts: Vec<(f64, f64)> = f.operating[j].iter().map(|p| (p.em, p.dem)).collect();
        for run in clip_polyline(&pts, (-ex, ex), (-ey, ey)) {
            c.draw_series(std::iter::once(DashPath::new(
                run,
                PATH_STYLES[j],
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
                rgb(PATH_STYLES[j].rgb).filled(),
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
    fn the_surface_is_interpolated_between_its_samples() {
        let s = Surface {
            nx: 2,
            ny: 2,
            em_max: 1.0,
            emd_max: 1.0,
            gu: 10.0,
            values: vec![0.0, 4.0, 8.0, 12.0],
        };
        assert_eq!(sample_at(&s, -1.0, -1.0), 0.0);
        assert_eq!(sample_at(&s, 1.0, 1.0), 12.0);
        assert_eq!(sample_at(&s, 0.0, 0.0), 6.0);
        assert_eq!(sample_at(&s, 0.5, -1.0), 3.0);
        // Saturated beyond the universe.
        assert_eq!(sample_at(&s, 5.0, 5.0), 12.0);
    }

    #[test]
    fn runs_cover_the_row_in_order() {
        assert_eq!(runs(&[]), vec![]);
        assert_eq!(runs(&[3]), vec![(0, 1, 3)]);
        assert_eq!(
            runs(&[1, 1, 2, 2, 2, 1]),
            vec![(0, 2, 1), (2, 5, 2), (5, 6, 1)]
        );
    }
}

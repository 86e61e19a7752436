//! The robustness map of a grid sweep: a heatmap of one quantity over the first two `--vary`
//! keys, a panel per joint, on a log colour scale with its colour bar. The cells are laid out
//! as plain data ([`MapCells`]), then drawn.

use plotters::backend::DrawingBackend;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{decades, sequential};
use crate::figures::chart::{
    Lin, Ticks, build, colour_bar_chart, log_axis, max_labels, mesh, two_rows,
};
use crate::figures::draw::{
    DrawResult, Layout, LegendEntry, OrMsg, Swatch, font, header, rgb, text_on,
};
use crate::figures::{MapCell, RATIO_CLAIM, SweepAxis, SweepData, SweepMap};

/// The colour of a diverged cell (dark grey, marked ×).
const DIVERGED_COLOUR: [u8; 3] = [0x3a, 0x3a, 0x3a];

/// The colour of a cell without a run (light grey, marked ·).
const MISSING_COLOUR: [u8; 3] = [0xdd, 0xdd, 0xdd];

/// Bands of the colour bar.
const BANDS: usize = 64;

/// The axes of a grid: the first `--vary` key across, the second (if any) up.
#[derive(Clone, Copy, Debug)]
pub(super) struct GridAxes<'a> {
    /// Across.
    pub x: &'a SweepAxis,
    /// Up; without it the map is one row.
    pub y: Option<&'a SweepAxis>,
}

impl GridAxes<'_> {
    /// Cells across and up (at least one each).
    fn cells(&self) -> (usize, usize) {
        let nx = self.x.values.len().max(1);
        let ny = self.y.map_or(1, |a| a.values.len().max(1));
        (nx, ny)
    }
}

/// What fits in a map cell besides its colour.
#[derive(Clone, Copy, Debug)]
struct CellRoom {
    /// The value.
    value: bool,
    /// The × or · of a diverged or missing cell.
    mark: bool,
}

/// Opposite corners of a rectangle, in grid units.
type Corners = [(f64, f64); 2];

/// A map panel's cells, ready to draw in this order.
#[derive(Debug, Default)]
struct MapCells {
    /// Each cell's corners and colour.
    rects: Vec<(Corners, [u8; 3])>,
    /// The ratio cells where the paper's claim fails, outlined.
    outlines: Vec<Corners>,
    /// The cells' texts: what, the cell's centre, and the colour that reads on it.
    texts: Vec<(String, (f64, f64), RGBColor)>,
}

/// The map `m` of the grid sweep `d` (`per_cell` runs share a cell), and its colour bar.
pub(super) fn map<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &SweepData,
    m: &SweepMap,
    grid: GridAxes,
    per_cell: u64,
    l: &Layout,
) -> DrawResult {
    let body = header(
        root,
        l,
        &format!("Robustness map: {} — {}", m.what, d.preset),
        &map_subtitle(d, per_cell),
        &map_legend(m.ratio),
    )?;
    let (w, _) = body.dim_in_pixel();
    let (main, bar) = body.split_horizontally(w.saturating_sub(l.px(130.0)));
    let range = map_decades(m);
    for (j, area) in two_rows(&main).iter().enumerate() {
        map_panel(area, l, m, j, grid, range)?;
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

/// The diverged and missing cells, and the outline of the ratio map.
fn map_legend(ratio: bool) -> Vec<LegendEntry> {
    let mut legend = vec![
        LegendEntry {
            swatch: Swatch::Box(DIVERGED_COLOUR),
            label: "× diverged".into(),
        },
        LegendEntry {
            swatch: Swatch::Box(MISSING_COLOUR),
            label: "· no run".into(),
        },
    ];
    if ratio {
        legend.push(LegendEntry {
            swatch: Swatch::Box([0, 0, 0]),
            label: format!("outlined: below {RATIO_CLAIM}×, the paper's claim fails"),
        });
    }
    legend
}

/// The sweep, its runs and how they were made, and what a cell shows.
fn map_subtitle(d: &SweepData, per_cell: u64) -> String {
    let mut sub = format!(
        "sweep {} · {} of {} runs · {}",
        d.name, d.runs, d.runs_planned, d.how
    );
    if per_cell > 1 {
        sub.push_str(&format!(" · each cell the worst of {per_cell} runs"));
    }
    sub.push_str(" · log colour scale");
    sub
}

/// The decades of the colour scale: those of the map's finite values, 10⁻¹ to 1 without any.
fn map_decades(m: &SweepMap) -> (i32, i32) {
    decades(m.cells.iter().flatten().flatten().filter_map(|c| match c {
        MapCell::Value(v) if v.is_finite() => Some(*v),
        _ => None,
    }))
    .unwrap_or((-1, 0))
}

/// Joint `j`'s panel of the map: a cell per grid point, coloured on the decades `range`.
fn map_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    l: &Layout,
    m: &SweepMap,
    j: usize,
    grid: GridAxes,
    range: (i32, i32),
) -> DrawResult {
    let (nx, ny) = grid.cells();
    let mut c = map_chart(area, l, j, grid)?;
    let (cw, ch) = c.plotting_area().dim_in_pixel();
    let (cell_w, cell_h) = (cw as f64 / nx as f64, ch as f64 / ny as f64);
    let room = CellRoom {
        value: cell_w >= 56.0 * l.s && cell_h >= 20.0 * l.s,
        mark: cell_w >= 10.0 * l.s && cell_h >= 10.0 * l.s,
    };
    let cells = lay_out_cells(&m.cells[j], grid.cells(), range, m.ratio, room);
    draw_map_cells(&mut c, l, cells)
}

/// Joint `j`'s chart: an index axis per grid axis, labelled with the axis's values.
fn map_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    l: &Layout,
    j: usize,
    grid: GridAxes,
) -> DrawResult<ChartContext<'a, DB, Cartesian2d<Lin, Lin>>> {
    let (nx, ny) = grid.cells();
    let (aw, ah) = area.dim_in_pixel();
    let xt = index_ticks(nx, max_labels(aw, 70.0, l));
    let yt = index_ticks(ny, max_labels(ah, 30.0, l));
    let xc: Lin = Ticks::new(-0.5..nx as f64 - 0.5, xt, vec![]);
    let yc: Lin = Ticks::new(-0.5..ny as f64 - 0.5, yt, vec![]);
    let (xf, yf) = (value_labels(Some(grid.x)), value_labels(grid.y));
    let mut c = build(area, l, &format!("joint {}", j + 1), xc, yc, 70.0)?;
    mesh(
        &mut c,
        l,
        &grid.x.name,
        grid.y.map_or("", |a| a.name.as_str()),
        &xf,
        &yf,
        false,
    )?;
    Ok(c)
}

/// Tick labels of an index axis: the value of `axis` at each index (none past its ends, or
/// without an axis).
fn value_labels(axis: Option<&SweepAxis>) -> impl Fn(&f64) -> String + use<> {
    let values = axis.map(|a| a.values.clone()).unwrap_or_default();
    move |v: &f64| {
        let i = v.round();
        if i < 0.0 {
            return String::new();
        }
        values
            .get(i as usize)
            .map_or(String::new(), |x| crate::fmt::typeset_short(*x, 4))
    }
}

/// Tick positions 0..n (every k-th so that at most `max` are labelled).
fn index_ticks(n: usize, max: usize) -> Vec<f64> {
    let every = n.div_ceil(max.max(1)).max(1);
    (0..n).step_by(every).map(|i| i as f64).collect()
}

/// The `[x][y]` cells within the grid's `(nx, ny)`: colours on the decades `range`, texts where
/// there is room, and (in a `ratio` map) outlines where the paper's claim fails.
fn lay_out_cells(
    cells: &[Vec<MapCell>],
    (nx, ny): (usize, usize),
    range: (i32, i32),
    ratio: bool,
    room: CellRoom,
) -> MapCells {
    let mut out = MapCells {
        rects: Vec::with_capacity(nx * ny),
        ..MapCells::default()
    };
    for (ix, col) in cells.iter().enumerate().take(nx) {
        for (iy, cell) in col.iter().enumerate().take(ny) {
            let (cx, cy) = (ix as f64, iy as f64);
            let (colour, text) = cell_look(*cell, range, room);
            out.rects
                .push(([(cx - 0.5, cy - 0.5), (cx + 0.5, cy + 0.5)], colour));
            if let Some(t) = text {
                out.texts.push((t, (cx, cy), text_on(colour)));
            }
            if ratio && matches!(*cell, MapCell::Value(v) if v < RATIO_CLAIM) {
                out.outlines
                    .push([(cx - 0.42, cy - 0.42), (cx + 0.42, cy + 0.42)]);
            }
        }
    }
    out
}

/// A cell's colour, and its text when there is room for it.
fn cell_look(cell: MapCell, range: (i32, i32), room: CellRoom) -> ([u8; 3], Option<String>) {
    match cell {
        MapCell::Value(v) => (
            sequential(position(v, range)),
            room.value.then(|| crate::fmt::typeset_cell(v)),
        ),
        MapCell::Diverged => (DIVERGED_COLOUR, room.mark.then(|| "×".to_string())),
        MapCell::Missing => (MISSING_COLOUR, room.mark.then(|| "·".to_string())),
    }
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

/// Draws the cells, then the outlines, then the texts.
fn draw_map_cells<DB: DrawingBackend>(
    c: &mut ChartContext<'_, DB, Cartesian2d<Lin, Lin>>,
    l: &Layout,
    cells: MapCells,
) -> DrawResult {
    c.draw_series(
        cells
            .rects
            .iter()
            .map(|&(corners, colour)| Rectangle::new(corners, rgb(colour).filled())),
    )
    .msg()?;
    let stroke = l.px(2.0);
    for r in cells.outlines {
        c.draw_series(std::iter::once(Rectangle::new(
            r,
            RGBColor(0, 0, 0).stroke_width(stroke),
        )))
        .msg()?;
    }
    for (t, at, colour) in cells.texts {
        let st = font(l.tick_font())
            .color(&colour)
            .pos(Pos::new(HPos::Center, VPos::Center));
        c.draw_series(std::iter::once(Text::new(t, at, st))).msg()?;
    }
    Ok(())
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
    let desc = format!("{name} ({unit})");
    let mut c = colour_bar_chart(area, l, log_axis(lo, hi), &desc, top_px)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_on_the_decades() {
        assert_eq!(position(1e-4, (-5, -3)), 0.5);
        assert_eq!(position(f64::INFINITY, (-5, -3)), 1.0);
        assert_eq!(position(0.0, (-5, -3)), 0.0);
    }

    #[test]
    fn cell_texts_are_short() {
        assert_eq!(crate::fmt::typeset_cell(1.234e-4), "1.2e−4");
        assert_eq!(crate::fmt::typeset_cell(42.0), "42");
        assert_eq!(crate::fmt::typeset_cell(f64::INFINITY), "∞");
        assert_eq!(
            index_ticks(33, 10),
            (0..33).step_by(4).map(|i| i as f64).collect::<Vec<_>>()
        );
    }

    #[test]
    fn cells_are_laid_out_within_the_grid() {
        let cells = vec![
            vec![MapCell::Value(2.0), MapCell::Diverged],
            vec![MapCell::Missing, MapCell::Value(50.0)],
            vec![MapCell::Value(1.0), MapCell::Value(1.0)],
        ];
        let room = CellRoom {
            value: false,
            mark: true,
        };
        let out = lay_out_cells(&cells, (2, 2), (0, 2), true, room);
        assert_eq!(out.rects.len(), 4);
        assert_eq!(out.rects[1], ([(-0.5, 0.5), (0.5, 1.5)], DIVERGED_COLOUR));
        let texts: Vec<&str> = out.texts.iter().map(|t| t.0.as_str()).collect();
        assert_eq!(texts, ["×", "·"]);
        // Only the value below the claim is outlined.
        assert_eq!(out.outlines, vec![[(-0.42, -0.42), (0.42, 0.42)]]);
    }
}

//! The FNN figures: the memberships of both networks at the start and the end of the run, over
//! the inputs seen in its last period, and the rule weights at the end as a coloured grid.

use plotters::backend::DrawingBackend;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::levels::{colour_bar, level_colour, level_of};
use super::text::{subtitle, title};
use crate::figures::chart::{Lin, Ticks, build, lin_axis, max_labels, mesh};
use crate::figures::draw::{
    DASHED, DashPath, DrawResult, Layout, LegendEntry, OrMsg, PowerScale, SeriesStyle, Swatch,
    controller_style, font, header, padded_range, rgb, text_on,
};
use crate::figures::{FigureData, FnnData, INITIAL_COLOUR, OpPoint};
use crate::sim::fnn::Fnn;

/// The initial memberships (grey, dashed).
const INITIAL_STYLE: SeriesStyle = SeriesStyle {
    rgb: INITIAL_COLOUR,
    dash: DASHED,
};

/// The band of the inputs seen in the last period.
const SEEN_BAND: [u8; 3] = [0xd6, 0xe4, 0xf0];

/// The networks' inputs (em, ėm): names and units.
const INPUTS: [(&str, &str); 2] = [("em", "rad"), ("ėm", "rad/s")];

/// Segments of each membership curve.
const CURVE_STEPS: usize = 300;

/// Colour bands of the weights.
const WEIGHT_LEVELS: usize = 41;

/// The final memberships take fuzzy + FNN's style.
fn final_style() -> SeriesStyle {
    controller_style("fuzzy_fnn")
}

// ---------------------------------------------------------------------------------------------
// Memberships

/// One membership panel: a joint's two networks, initial and final, for one input.
struct MembershipPanel<'a> {
    /// The joint (0-based).
    joint: usize,
    /// The input, 0 for em and 1 for ėm.
    input: usize,
    /// The network at t = 0.
    initial: &'a Fnn,
    /// The network at the end of the run.
    last: &'a Fnn,
    /// The range of the input over the last period (unscaled); lo > hi when none was seen.
    seen: (f64, f64),
    /// The range of the input over the whole run (unscaled): the zoomed panel shows it.
    visited: (f64, f64),
}

/// The memberships per joint (rows) and input (columns), initial and final.
pub(super) fn memberships<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &FigureData,
    f: &FnnData,
    l: &Layout,
) -> DrawResult {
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
        &membership_legend(d, l),
    )?;
    let areas = body.split_evenly((2, 2));
    for j in 0..2 {
        let seen = seen_inputs(&f.operating[j], d.duration_s - d.period_s());
        let visited = seen_inputs(&f.operating[j], f64::NEG_INFINITY);
        for (i, &seen) in seen.iter().enumerate() {
            let panel = MembershipPanel {
                joint: j,
                input: i,
                initial: &f.initial[j],
                last: &f.last[j],
                seen,
                visited: visited[i],
            };
            membership_panel(&areas[j * 2 + i], l, &panel)?;
        }
    }
    Ok(())
}

/// Initial, final and the band of the inputs seen.
fn membership_legend(d: &FigureData, l: &Layout) -> Vec<LegendEntry> {
    vec![
        LegendEntry {
            swatch: Swatch::Line(INITIAL_STYLE, l.line_w()),
            label: "initial (t = 0)".into(),
        },
        LegendEntry {
            swatch: Swatch::Line(final_style(), l.line_w()),
            label: format!(
                "final (t = {} s)",
                crate::fmt::typeset_short(d.duration_s, 3)
            ),
        },
        LegendEntry {
            swatch: Swatch::Box(SEEN_BAND),
            label: "inputs seen in the last period".into(),
        },
    ]
}

/// The range (lo, hi) of each input (em, ėm) over the operating points from `t_from` on; lo > hi
/// when there are none.
fn seen_inputs(ops: &[OpPoint], t_from: f64) -> [(f64, f64); 2] {
    let mut seen = [(f64::INFINITY, f64::NEG_INFINITY); 2];
    for op in ops.iter().filter(|o| o.t_s >= t_from) {
        for (i, v) in [op.em, op.dem].into_iter().enumerate() {
            seen[i].0 = seen[i].0.min(v);
            seen[i].1 = seen[i].1.max(v);
        }
    }
    seen
}

/// Draws one panel: zoomed to the inputs the run visited (where the learned shift shows), the
/// band of the inputs seen in the last period, the final curves, then the initial ones; beside
/// it a narrow second panel with the memberships over their whole range, the zoomed window
/// outlined in it.
fn membership_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    l: &Layout,
    p: &MembershipPanel,
) -> DrawResult {
    let i = p.input;
    let scale = input_scale(p.last, i);
    let full = shown_inputs(p, scale);
    let x = zoomed_inputs(p.visited, full);
    let y = curve_range(p, x, scale);
    let (aw, _) = area.dim_in_pixel();
    let (zoomed, whole) = area.split_horizontally(aw * 70 / 100);
    let (w, h) = zoomed.dim_in_pixel();
    let (xc, xf) = lin_axis(x.0, x.1, x, max_labels(w, 80.0, l).min(6));
    let (yc, yf) = lin_axis(y.0, y.1, y, max_labels(h, 40.0, l).min(6));
    let mut c = build(&zoomed, l, &membership_caption(p, scale), xc, yc, 70.0)?;
    let (name, unit) = INPUTS[i];
    let x_desc = format!("{name} ({unit}), the range visited");
    mesh(&mut c, l, &x_desc, "μ", &xf, &yf, true)?;
    if let Some([(a, _), (b, _)]) = seen_band(p.seen, x, w) {
        c.draw_series(std::iter::once(Rectangle::new(
            [(a, y.0), (b, y.1)],
            rgb(SEEN_BAND).filled(),
        )))
        .msg()?;
    }
    draw_curves(&mut c, l, p, x, scale)?;
    membership_whole(&whole, l, p, (full, x), scale)
}

/// The x range of the zoomed panel: the inputs `visited` (unscaled) with 8 % either side, kept
/// inside the full range `full`; the full range when nothing was visited.
fn zoomed_inputs(visited: (f64, f64), full: (f64, f64)) -> (f64, f64) {
    if visited.0.partial_cmp(&visited.1).is_none_or(|o| o.is_gt()) {
        return full;
    }
    let (lo, hi) = padded_range([visited.0, visited.1].into_iter(), 0.08);
    let (lo, hi) = (lo.max(full.0), hi.min(full.1));
    if lo < hi { (lo, hi) } else { full }
}

/// The μ range of every curve of the panel over `x`, padded so no curve lies on an axis line.
fn curve_range(p: &MembershipPanel, x: (f64, f64), scale: f64) -> (f64, f64) {
    let vals = [p.initial, p.last].into_iter().flat_map(|net| {
        (0..net.p).flat_map(move |k| {
            membership_curve(net, p.input, k, x, scale)
                .into_iter()
                .map(|q| q.1)
        })
    });
    let (lo, hi) = padded_range(vals, 0.12);
    (lo.max(-0.05), hi.min(1.1))
}

/// The final curves, then the initial ones, over `x`.
fn draw_curves<DB: DrawingBackend>(
    c: &mut ChartContext<'_, DB, Cartesian2d<Lin, Lin>>,
    l: &Layout,
    p: &MembershipPanel,
    x: (f64, f64),
    scale: f64,
) -> DrawResult {
    for (net, st) in [(p.last, final_style()), (p.initial, INITIAL_STYLE)] {
        for k in 0..net.p {
            let pts = membership_curve(net, p.input, k, x, scale);
            c.draw_series(std::iter::once(DashPath::new(pts, st, l.line_w(), l)))
                .msg()?;
        }
    }
    Ok(())
}

/// The second panel: the memberships over their whole range `full`, the zoomed window `zoom`
/// outlined.
fn membership_whole<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    l: &Layout,
    p: &MembershipPanel,
    (full, zoom): ((f64, f64), (f64, f64)),
    scale: f64,
) -> DrawResult {
    let (w, _) = area.dim_in_pixel();
    let (xc, xf) = lin_axis(full.0, full.1, full, max_labels(w, 80.0, l).min(3));
    let (yc, yf) = lin_axis(0.0, 1.1, (0.0, 1.0), 3);
    let mut c = build(area, l, "whole range", xc, yc, 40.0)?;
    mesh(&mut c, l, INPUTS[p.input].0, "", &xf, &yf, false)?;
    draw_curves(&mut c, l, p, full, scale)?;
    let edge = RGBColor(0x33, 0x33, 0x33).stroke_width(l.px(1.0));
    c.draw_series(std::iter::once(Rectangle::new(
        [(zoom.0, 0.0), (zoom.1, 1.05)],
        edge,
    )))
    .msg()?;
    Ok(())
}

/// The network's scaling of input `i` (x = s·input), 1 when it is zero or not finite.
fn input_scale(net: &Fnn, i: usize) -> f64 {
    let s = net.input_scale[i];
    if s != 0.0 && s.is_finite() { s } else { 1.0 }
}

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

/// The panel's x range in the input's own units (the scaled range over `scale`).
fn shown_inputs(p: &MembershipPanel, scale: f64) -> (f64, f64) {
    let (lo, hi) = membership_range(&[p.initial, p.last], p.input);
    ((lo / scale).min(hi / scale), (lo / scale).max(hi / scale))
}

/// "joint 1, em (x = 2·em): max |Δm| 0.1, |Δσ| 0.02": the scaling and how far the centres and
/// widths moved.
fn membership_caption(p: &MembershipPanel, scale: f64) -> String {
    let (a, b, i) = (p.initial, p.last, p.input);
    let n = a.p.min(b.p);
    let dm = (0..n)
        .map(|k| (b.m[i][k] - a.m[i][k]).abs())
        .fold(0.0, f64::max);
    let ds = (0..n)
        .map(|k| (b.sigma[i][k] - a.sigma[i][k]).abs())
        .fold(0.0, f64::max);
    let name = INPUTS[i].0;
    format!(
        "joint {}, {name} (x = {}·{name}): max |Δm| {}, |Δσ| {}",
        p.joint + 1,
        crate::fmt::typeset_short(scale, 3),
        crate::fmt::typeset_short(dm, 2),
        crate::fmt::typeset_short(ds, 2)
    )
}

/// The corners of the band of inputs `seen` within the range `x` shown on a panel `w` px wide,
/// at least 6 px wide; none when nothing was seen there.
fn seen_band((lo, hi): (f64, f64), x: (f64, f64), w: u32) -> Option<[(f64, f64); 2]> {
    let px = (x.1 - x.0) / w.max(1) as f64 * 3.0;
    let (s0, s1) = (lo.max(x.0), hi.min(x.1));
    (lo <= hi && s0 <= s1).then(|| {
        let c0 = 0.5 * (s0 + s1);
        let half = (0.5 * (s1 - s0)).max(px);
        [(c0 - half, 0.0), (c0 + half, 1.0)]
    })
}

/// Membership `k` of input `i` over the range `x` (the input's units), at [`CURVE_STEPS`] + 1
/// points.
fn membership_curve(net: &Fnn, i: usize, k: usize, x: (f64, f64), scale: f64) -> Vec<(f64, f64)> {
    let (xlo, xhi) = x;
    (0..=CURVE_STEPS)
        .map(|n| {
            let x = xlo + (xhi - xlo) * n as f64 / CURVE_STEPS as f64;
            (x, net.membership(i, k, x * scale))
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Weights

/// The colour scale of the weights: ±`lim` in units of `scale`.
struct WeightScale {
    /// The unit the weights are shown in (rad, or 10^k rad).
    scale: PowerScale,
    /// The half-range of the colours, in that unit.
    lim: f64,
}

impl WeightScale {
    /// The scale that holds every finite weight of `nets`.
    fn of(nets: &[Fnn]) -> Self {
        let wmax = nets
            .iter()
            .flat_map(|n| n.w[..n.p * n.p].iter().map(|v| v.abs()))
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        let scale = PowerScale::for_max(wmax, "rad");
        let lim = if wmax > 0.0 { wmax * scale.factor } else { 1.0 };
        WeightScale { scale, lim }
    }
}

/// The rule weights of both networks at the end of the run, and their colour bar.
pub(super) fn weights<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &FigureData,
    f: &FnnData,
    l: &Layout,
) -> DrawResult {
    let p = f.last[0].p.max(1);
    let ws = WeightScale::of(&f.last);
    let body = header(
        root,
        l,
        &title(
            &format!("FNN rule weights w ({p} × {p} rules) at t = {} s", crate::fmt::typeset_short(d.duration_s, 3)),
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
    for (j, area) in grid.split_evenly((1, 2)).iter().enumerate() {
        weight_panel(area, l, j, &f.last[j], &ws)?;
    }
    colour_bar(
        &bar,
        l,
        (-ws.lim, ws.lim),
        WEIGHT_LEVELS,
        ("w", ws.scale.unit.as_str()),
        l.px(58.0) + l.caption_font() as u32,
    )
}

/// Joint `j`'s weights: a cell per rule, its value written in it when there is room, and white
/// borders.
fn weight_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    l: &Layout,
    j: usize,
    net: &Fnn,
    ws: &WeightScale,
) -> DrawResult {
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
    let labelled = cell_w >= 64.0 * l.s && cell_h >= 22.0 * l.s;
    draw_weight_cells(&mut c, l, net, ws, labelled)?;
    draw_cell_borders(&mut c, q)
}

/// A coloured cell per rule, each followed by its value when `labelled`.
fn draw_weight_cells<DB: DrawingBackend>(
    c: &mut ChartContext<'_, DB, Cartesian2d<Lin, Lin>>,
    l: &Layout,
    net: &Fnn,
    ws: &WeightScale,
    labelled: bool,
) -> DrawResult {
    let q = net.p.max(1);
    for a in 0..q {
        for b in 0..q {
            let v = net.w[a * q + b] * ws.scale.factor;
            let col = level_colour(level_of(v, -ws.lim, ws.lim, WEIGHT_LEVELS), WEIGHT_LEVELS);
            let (x, y) = (b as f64, a as f64);
            c.draw_series(std::iter::once(Rectangle::new(
                [(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)],
                rgb(col).filled(),
            )))
            .msg()?;
            if labelled {
                let tc = text_on(col);
                let st = font(l.tick_font())
                    .color(&tc)
                    .pos(Pos::new(HPos::Center, VPos::Center));
                c.draw_series(std::iter::once(Text::new(
                    crate::fmt::typeset_fixed(v, weight_decimals(ws.lim)),
                    (x, y),
                    st,
                )))
                .msg()?;
            }
        }
    }
    Ok(())
}

/// The decimals every weight label is written with: three significant digits of the largest
/// |w| `lim`, so that all cells share one format (`5.31`, `0.18`, `−4.02`).
fn weight_decimals(lim: f64) -> usize {
    if lim <= 0.0 || !lim.is_finite() {
        return 2;
    }
    (2 - lim.log10().floor() as i64).clamp(0, 6) as usize
}

/// White lines between the `q` × `q` cells (and around them).
fn draw_cell_borders<DB: DrawingBackend>(
    c: &mut ChartContext<'_, DB, Cartesian2d<Lin, Lin>>,
    q: usize,
) -> DrawResult {
    let white = RGBColor(0xff, 0xff, 0xff).stroke_width(1);
    for k in 0..=q {
        let v = k as f64 - 0.5;
        c.draw_series(std::iter::once(PathElement::new(
            vec![(v, -0.5), (v, q as f64 - 0.5)],
            white,
        )))
        .msg()?;
        c.draw_series(std::iter::once(PathElement::new(
            vec![(-0.5, v), (q as f64 - 0.5, v)],
            white,
        )))
        .msg()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_share_one_format_and_the_zoom_is_the_visited_range() {
        // Three significant digits of the largest weight, the same decimals for every cell.
        assert_eq!(weight_decimals(5.31), 2);
        assert_eq!(weight_decimals(0.0531), 4);
        assert_eq!(weight_decimals(531.0), 0);
        assert_eq!(weight_decimals(0.0), 2);
        // The zoom: the visited range with 8 % either side, inside the full range.
        let z = zoomed_inputs((-0.2, 0.3), (-4.0, 4.0));
        assert!(
            (z.0 + 0.24).abs() < 1e-12 && (z.1 - 0.34).abs() < 1e-12,
            "{z:?}"
        );
        assert_eq!(zoomed_inputs((-5.0, 5.0), (-4.0, 4.0)), (-4.0, 4.0));
        assert_eq!(
            zoomed_inputs((f64::INFINITY, f64::NEG_INFINITY), (-4.0, 4.0)),
            (-4.0, 4.0)
        );
    }

    #[test]
    fn the_seen_band_is_cut_to_the_range_and_never_too_thin() {
        assert_eq!(
            seen_band((f64::INFINITY, f64::NEG_INFINITY), (0.0, 1.0), 100),
            None
        );
        assert_eq!(seen_band((2.0, 3.0), (0.0, 1.0), 100), None);
        assert_eq!(
            seen_band((-1.0, 0.5), (0.0, 1.0), 100),
            Some([(0.0, 0.0), (0.5, 1.0)])
        );
        // A single value gets 3 px either side.
        let [(a, _), (b, _)] = seen_band((0.5, 0.5), (0.0, 1.0), 100).unwrap();
        assert!((b - a - 0.06).abs() < 1e-12);
    }
}

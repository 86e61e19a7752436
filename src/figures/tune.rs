//! The figures of a tune's history: the objective against the evaluation (every feasible
//! candidate a dot, the best so far a step line, on a log axis), and the varied keys' paths (one
//! panel per key: each candidate's value, and the best candidate's so far).

use plotters::backend::{BitMapBackend, DrawingBackend, SVGBackend};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::chart::{Fmt, Lin, Log, build, lin_axis, log_axis, max_labels, mesh, note};
use super::draw::{
    DashPath, DrawResult, Layout, LegendEntry, OrMsg, SOLID, SeriesStyle, Swatch, header, rgb,
};
use super::sweep::decades;
use super::{TuneData, TuneKey};

/// Which tune figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum TuneFigure {
    /// The objective against the evaluation.
    Objective,
    /// The keys' values against the evaluation.
    Paths,
}

/// The dots of the candidates.
const DOT: [u8; 3] = [0x88, 0x88, 0x88];
/// The infeasible candidates' marks.
const INFEASIBLE: [u8; 3] = [0xd5, 0x5e, 0x00];
/// The best-so-far line.
const BEST: [u8; 3] = [0x00, 0x72, 0xb2];

/// The figure as SVG text.
pub(super) fn svg(fig: TuneFigure, data: &TuneData, size: (u32, u32)) -> DrawResult<Vec<u8>> {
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
pub(super) fn bitmap(fig: TuneFigure, data: &TuneData, size: (u32, u32)) -> DrawResult<Vec<u8>> {
    let mut buf = vec![255u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        draw(fig, &root, data, &Layout::new(size, true))?;
        root.present().msg()?;
    }
    Ok(buf)
}

fn legend(l: &Layout, what: &str, infeasible: &str) -> Vec<LegendEntry> {
    let line = |c| SeriesStyle {
        rgb: c,
        dash: SOLID,
    };
    vec![
        LegendEntry {
            swatch: Swatch::Box(DOT),
            label: format!("{what} of each feasible candidate"),
        },
        LegendEntry {
            swatch: Swatch::Box(INFEASIBLE),
            label: infeasible.into(),
        },
        LegendEntry {
            swatch: Swatch::Line(line(BEST), l.line_w() + 1),
            label: "best so far".into(),
        },
    ]
}

fn draw<DB: DrawingBackend>(
    fig: TuneFigure,
    root: &DrawingArea<DB, Shift>,
    d: &TuneData,
    l: &Layout,
) -> DrawResult {
    let infeasible = d.points.iter().filter(|p| p.objective.is_none()).count();
    let sub = format!(
        "{} · {} of {} · {} evaluations, {infeasible} infeasible · {}",
        d.name,
        d.method,
        d.controller,
        d.points.len(),
        d.objective
    );
    match fig {
        TuneFigure::Objective => {
            let title = format!("Tune of {}: objective against evaluation", d.preset);
            let body = header(
                root,
                l,
                &title,
                &sub,
                &legend(l, "objective", "infeasible (at the top edge)"),
            )?;
            objective_panel(&body, d, l)
        }
        TuneFigure::Paths => {
            let title = format!("Tune of {}: the varied keys' paths", d.preset);
            let body = header(root, l, &title, &sub, &legend(l, "value", "infeasible"))?;
            let rows = body.split_evenly((d.keys.len().max(1), 1));
            for (k, area) in rows.iter().enumerate() {
                path_panel(area, d, k, l)?;
            }
            Ok(())
        }
    }
}

/// The evaluation axis: 0 … the last index.
fn eval_axis(d: &TuneData, w: u32, l: &Layout) -> (Lin, Fmt) {
    let n = (d.points.len().max(2) - 1) as f64;
    let (c, _) = lin_axis(0.0, n, (0.0, n), max_labels(w, 80.0, l));
    (c, Box::new(|v: &f64| format!("{v:.0}")))
}

/// The index and value of the best candidate so far at each improvement, carried to the end.
fn best_steps(d: &TuneData, value: impl Fn(usize) -> f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut best = f64::INFINITY;
    let mut at = None;
    for (i, p) in d.points.iter().enumerate() {
        if let Some(o) = p.objective
            && o < best
        {
            if let Some(j) = at {
                out.push((i as f64, value(j)));
            }
            best = o;
            at = Some(i);
            out.push((i as f64, value(i)));
        }
    }
    if let Some(j) = at {
        out.push(((d.points.len().max(1) - 1) as f64, value(j)));
    }
    out
}

fn objective_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    d: &TuneData,
    l: &Layout,
) -> DrawResult {
    let range = decades(d.points.iter().filter_map(|p| p.objective));
    let (lo, hi) = range.unwrap_or((-6, 0));
    let (w, _) = area.dim_in_pixel();
    let (xc, xf) = eval_axis(d, w, l);
    let (yc, yf): (Log, Fmt) = log_axis(lo, hi);
    let mut c = build(area, l, "", xc, yc, 80.0)?;
    mesh(&mut c, l, "evaluation", &d.objective, &xf, &yf, true)?;
    if range.is_none() {
        return note(&c, l, "no feasible candidate");
    }
    let top = 10f64.powi(hi);
    let r = l.px(2.5) as i32;
    let dots = d.points.iter().enumerate().map(|(i, p)| match p.objective {
        Some(o) => Circle::new((i as f64, o), r, rgb(DOT).filled()),
        None => Circle::new((i as f64, top), r, rgb(INFEASIBLE).filled()),
    });
    c.draw_series(dots).msg()?;
    let steps = best_steps(d, |i| d.points[i].objective.unwrap_or(top));
    let st = SeriesStyle {
        rgb: BEST,
        dash: SOLID,
    };
    c.draw_series(std::iter::once(DashPath::new(steps, st, l.line_w() + 1, l)))
        .msg()?;
    Ok(())
}

/// The chart of a key searched on a log scale: the decades of its range.
fn log_key_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    d: &TuneData,
    key: &TuneKey,
    l: &Layout,
) -> DrawResult<ChartContext<'a, DB, Cartesian2d<Lin, Log>>> {
    let (w, _) = area.dim_in_pixel();
    let (xc, xf) = eval_axis(d, w, l);
    let lo = key.lo.log10().floor() as i32;
    let hi = (key.hi.log10().ceil() as i32).max(lo + 1);
    let (yc, yf) = log_axis(lo, hi);
    let mut c = build(area, l, &key.path, xc, yc, 80.0)?;
    mesh(&mut c, l, "evaluation", &key.path, &xf, &yf, true)?;
    Ok(c)
}

fn path_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    d: &TuneData,
    k: usize,
    l: &Layout,
) -> DrawResult {
    let key = &d.keys[k];
    if key.log {
        let mut c = log_key_chart(area, d, key, l)?;
        return draw_path(&mut c, d, k, l);
    }
    let (w, h) = area.dim_in_pixel();
    let (xc, xf) = eval_axis(d, w, l);
    let pad = (key.hi - key.lo) * 0.03;
    let (yc, yf) = lin_axis(
        key.lo - pad,
        key.hi + pad,
        (key.lo, key.hi),
        max_labels(h, 40.0, l),
    );
    let mut c = build(area, l, &key.path, xc, yc, 80.0)?;
    mesh(&mut c, l, "evaluation", &key.path, &xf, &yf, true)?;
    draw_path(&mut c, d, k, l)
}

fn draw_path<DB: DrawingBackend, Y>(
    c: &mut ChartContext<'_, DB, Cartesian2d<Lin, Y>>,
    d: &TuneData,
    k: usize,
    l: &Layout,
) -> DrawResult
where
    Y: Ranged<ValueType = f64>,
{
    let r = l.px(2.5) as i32;
    let dots = d.points.iter().enumerate().map(|(i, p)| {
        let colour = if p.objective.is_some() {
            DOT
        } else {
            INFEASIBLE
        };
        Circle::new((i as f64, p.values[k]), r, rgb(colour).filled())
    });
    c.draw_series(dots).msg()?;
    let steps = best_steps(d, |i| d.points[i].values[k]);
    let st = SeriesStyle {
        rgb: BEST,
        dash: SOLID,
    };
    c.draw_series(std::iter::once(DashPath::new(steps, st, l.line_w() + 1, l)))
        .msg()?;
    Ok(())
}

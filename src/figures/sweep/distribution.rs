//! The Monte Carlo distribution of a sweep without `--vary`: per joint, the share of runs at or
//! below each value of the measure, a step curve per controller on a log axis.

use plotters::backend::DrawingBackend;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::decades;
use crate::figures::chart::{build, lin_axis, log_axis, max_labels, mesh, note, two_rows};
use crate::figures::draw::{
    DashPath, DrawResult, Layout, LegendEntry, OrMsg, Swatch, controller_style, header,
};
use crate::figures::{SweepData, SweepDistribution};

/// Points drawn per distribution curve at most (evenly spaced ranks).
const MAX_CURVE_POINTS: usize = 2000;

/// The distribution of each controller in `ctls` over the sweep `d`.
pub(super) fn distribution<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &SweepData,
    ctls: &[SweepDistribution],
    l: &Layout,
) -> DrawResult {
    let body = header(
        root,
        l,
        &format!("Monte Carlo distribution of {} — {}", d.measure, d.preset),
        &format!(
            "sweep {} · {} of {} runs · {} · the share of runs at or below each value",
            d.name, d.runs, d.runs_planned, d.how
        ),
        &distribution_legend(ctls, l),
    )?;
    for (j, area) in two_rows(&body).iter().enumerate() {
        distribution_panel(area, d, ctls, j, l)?;
    }
    Ok(())
}

/// A line per controller, with the runs it diverged in.
fn distribution_legend(ctls: &[SweepDistribution], l: &Layout) -> Vec<LegendEntry> {
    ctls.iter()
        .map(|c| LegendEntry {
            swatch: Swatch::Line(controller_style(&c.key), l.line_w()),
            label: if c.diverged > 0 {
                format!("{} ({} diverged)", c.label, c.diverged)
            } else {
                c.label.clone()
            },
        })
        .collect()
}

/// Joint `j`'s curves over the decades of its values, or a note when no value is finite.
fn distribution_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    d: &SweepData,
    ctls: &[SweepDistribution],
    j: usize,
    l: &Layout,
) -> DrawResult {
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
        return note(&c, l, "no run has a finite value to show");
    }
    let runs = d.runs.max(1) as f64;
    let shown = (10f64.powi(lo), 10f64.powi(hi));
    for ctl in ctls.iter().rev() {
        let v = &ctl.values[j];
        if v.is_empty() {
            continue;
        }
        c.draw_series(std::iter::once(DashPath::new(
            share_curve(v, runs, shown),
            controller_style(&ctl.key),
            l.line_w(),
            l,
        )))
        .msg()?;
    }
    Ok(())
}

/// The step curve of the share of `runs` at or below each of the sorted values `v` (not empty),
/// the values clamped into the range `(a, b)` shown, and carried on to `b`. Evenly spaced ranks
/// when there are many runs (the last always); every run otherwise.
fn share_curve(v: &[f64], runs: f64, (a, b): (f64, f64)) -> Vec<(f64, f64)> {
    let step = v.len().div_ceil(MAX_CURVE_POINTS).max(1);
    let mut pts = vec![(v[0].clamp(a, b), 0.0)];
    let mut i = 0;
    while i < v.len() {
        let x = v[i].clamp(a, b);
        let below = i as f64 / runs;
        let upto = (i + 1) as f64 / runs;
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
    pts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_share_curve_steps_at_each_run() {
        let pts = share_curve(&[0.01, 0.1], 4.0, (1e-3, 1.0));
        assert_eq!(
            pts,
            vec![
                (0.01, 0.0),
                (0.01, 0.0),
                (0.01, 0.25),
                (0.1, 0.25),
                (0.1, 0.5),
                (1.0, 0.5)
            ]
        );
        // Many runs: at most about MAX_CURVE_POINTS steps, the last run kept.
        let v: Vec<f64> = (1..=10_000).map(|k| k as f64 * 1e-4).collect();
        let pts = share_curve(&v, 10_000.0, (1e-4, 1.0));
        assert!(pts.len() <= 2 * MAX_CURVE_POINTS + 4, "{}", pts.len());
        assert_eq!(pts[pts.len() - 1], (1.0, 1.0));
    }
}

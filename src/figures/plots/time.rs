//! The figures over time: joint positions, tracking error (linear and on a log axis), applied
//! torque with its clamps, the learning curve (RMS error per period) and the FNN's output.

use plotters::backend::DrawingBackend;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::panel::{Bars, Line, TimePanel, YAxis, onto_log_axis, time_panel};
use super::text::{
    JOINT_SUB, controller_entries, controller_label, paper_error_caption, paper_error_figs,
    subtitle, title,
};
use crate::figures::chart::{
    Lin, Log, build, lin_axis, log_axis, max_labels, mesh, note, two_rows,
};
use crate::figures::draw::{
    DashPath, DrawResult, Layout, LegendEntry, OrMsg, SHORT_DASH, SOLID, SeriesStyle, Swatch,
    controller_style, header, marker_points, marker_shape, padded_range, rgb,
};
use crate::figures::{ControllerData, FigureData, FnnData, REFERENCE_COLOUR};

/// The desired trajectory qd.
const REF_STYLE: SeriesStyle = SeriesStyle {
    rgb: REFERENCE_COLOUR,
    dash: SOLID,
};

/// The grey line at zero of the error and FNN output panels.
const ZERO_LINE: (f64, SeriesStyle) = (
    0.0,
    SeriesStyle {
        rgb: [0x99, 0x99, 0x99],
        dash: SOLID,
    },
);

/// The ±τmax lines of the torque panels.
const LIMIT_STYLE: SeriesStyle = SeriesStyle {
    rgb: [0x33, 0x33, 0x33],
    dash: SHORT_DASH,
};

/// The legend's swatch of the clamped-step bars (each lane takes its controller's colour).
const CLAMP_SWATCH: [u8; 3] = [0x77, 0x77, 0x77];

/// The whole run on the time axis (s).
fn whole_run(d: &FigureData) -> (f64, f64) {
    (0.0, d.duration_s)
}

/// The controllers' lines of one quantity, drawn in reverse so the first is on top.
fn lines_of(
    d: &FigureData,
    l: &Layout,
    pick: impl Fn(&ControllerData) -> &[(f64, f64)],
) -> Vec<Line> {
    d.controllers
        .iter()
        .rev()
        .map(|c| Line {
            points: pick(c).to_vec(),
            style: controller_style(&c.key),
            width: l.line_w(),
        })
        .collect()
}

/// The values of all the lines.
fn values_of(lines: &[Line]) -> impl Iterator<Item = f64> + '_ {
    lines.iter().flat_map(|ln| ln.points.iter().map(|p| p.1))
}

/// The largest finite |value| of the traces (0 for none).
fn max_abs<'a>(traces: impl Iterator<Item = &'a [(f64, f64)]>) -> f64 {
    traces
        .flat_map(|t| t.iter().map(|p| p.1.abs()))
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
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

// ---------------------------------------------------------------------------------------------
// Positions

/// Desired and actual q per joint, every controller.
pub(super) fn positions<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &FigureData,
    l: &Layout,
) -> DrawResult {
    let mut legend = vec![LegendEntry {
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
        time_panel(area, d, l, position_panel(d, l, j))?;
    }
    Ok(())
}

/// Joint `j`'s positions, the desired one drawn last.
fn position_panel(d: &FigureData, l: &Layout, j: usize) -> TimePanel {
    let mut lines = lines_of(d, l, |c| &c.q[j].points);
    lines.push(Line {
        points: d.q_ref[j].points.clone(),
        style: REF_STYLE,
        width: l.px(1.0),
    });
    let range = padded_range(values_of(&lines), 0.06);
    TimePanel {
        caption: format!("joint {}", j + 1),
        y_name: format!("q{}", JOINT_SUB[j]),
        unit: "rad".into(),
        lines,
        hlines: vec![],
        bars: vec![],
        y: YAxis::Lin(range, range),
        x: whole_run(d),
    }
}

// ---------------------------------------------------------------------------------------------
// Tracking error

/// The tracking error e per joint, linear with a zero line, or (`log`) |e| on a log axis.
pub(super) fn error<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &FigureData,
    l: &Layout,
    log: bool,
) -> DrawResult {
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
    let legend = controller_entries(d, l);
    let body = header(root, l, &title(what, d), &subtitle(d, note), &legend)?;
    for (j, area) in two_rows(&body).iter().enumerate() {
        let caption = match paper_error_caption(d, j) {
            Some(p) => format!("joint {} — {p}", j + 1),
            None => format!("joint {}", j + 1),
        };
        let panel = if log {
            abs_error_panel(d, l, j, caption)
        } else {
            error_panel(d, l, j, caption)
        };
        time_panel(area, d, l, panel)?;
    }
    Ok(())
}

/// Joint `j`'s error e over a range that includes zero, with the zero line.
fn error_panel(d: &FigureData, l: &Layout, j: usize, caption: String) -> TimePanel {
    let lines = lines_of(d, l, |c| &c.e[j].points);
    let range = padded_range(values_of(&lines).chain([0.0]), 0.06);
    TimePanel {
        caption,
        y_name: format!("e{}", JOINT_SUB[j]),
        unit: "rad".into(),
        lines,
        hlines: vec![ZERO_LINE],
        bars: vec![],
        y: YAxis::Lin(range, range),
        x: whole_run(d),
    }
}

/// Joint `j`'s |e| over the decades that hold it.
fn abs_error_panel(d: &FigureData, l: &Layout, j: usize, caption: String) -> TimePanel {
    let mut lines = lines_of(d, l, |c| &c.e[j].points);
    for ln in &mut lines {
        for p in &mut ln.points {
            p.1 = p.1.abs();
        }
    }
    let all: Vec<f64> = values_of(&lines).collect();
    let (lo, hi) = log_decades(&all, 8);
    TimePanel {
        caption,
        y_name: format!("|e{}|", JOINT_SUB[j]),
        unit: "rad".into(),
        lines,
        hlines: vec![],
        bars: vec![],
        y: YAxis::Log(lo, hi),
        x: whole_run(d),
    }
}

// ---------------------------------------------------------------------------------------------
// Torque

/// The scale of one joint's torque panels.
#[derive(Clone, Copy, Debug)]
struct TorqueScale {
    /// The largest |τ| of any controller (N·m).
    data_max: f64,
    /// ±τmax lies far above every torque (a lifted clamp) and is left off the scale, else the
    /// data would be a flat line.
    limit_off_scale: bool,
}

impl TorqueScale {
    /// The scale of joint `j`'s torques.
    fn of(d: &FigureData, j: usize) -> Self {
        let data_max = max_abs(d.controllers.iter().map(|c| c.tau[j].points.as_slice()));
        TorqueScale {
            data_max,
            limit_off_scale: data_max > 0.0 && d.tau_max > 5.0 * data_max,
        }
    }

    /// The top of the torque range (N·m): the data's, and the limit's when it is on the scale,
    /// with a margin.
    fn top(&self, tau_max: f64) -> f64 {
        let reach = if self.limit_off_scale {
            self.data_max
        } else {
            self.data_max.max(tau_max)
        };
        reach * 1.08
    }
}

/// The y axis of one joint's torque panels: the torque range, and a lane of clamped-step bars
/// per controller below it.
struct TorqueAxis {
    /// The top of the torque range (N·m); the labelled range is ±top.
    top: f64,
    /// The bottom of the lowest lane (N·m).
    bottom: f64,
    /// The lanes, one per controller in legend order.
    bars: Vec<Bars>,
    /// ±τmax, when on the scale.
    limit_lines: Vec<(f64, SeriesStyle)>,
}

impl TorqueAxis {
    /// Joint `j`'s axis at `scale`.
    fn new(d: &FigureData, j: usize, scale: TorqueScale) -> Self {
        let top = scale.top(d.tau_max);
        let n = d.controllers.len() as f64;
        let lane = 0.05 * 2.0 * top;
        let gap = 0.02 * 2.0 * top;
        let bars = d
            .controllers
            .iter()
            .enumerate()
            .map(|(k, c)| {
                let y1 = -top - gap - k as f64 * lane;
                let y0 = y1 - 0.8 * lane;
                Bars {
                    times: c.clamped_s[j].clone(),
                    colour: controller_style(&c.key).rgb,
                    lane: (y0, y1),
                }
            })
            .collect();
        let limit_lines = if scale.limit_off_scale {
            vec![]
        } else {
            vec![(d.tau_max, LIMIT_STYLE), (-d.tau_max, LIMIT_STYLE)]
        };
        TorqueAxis {
            top,
            bottom: -top - gap - n * lane,
            bars,
            limit_lines,
        }
    }

    /// Joint `j`'s torque panel over the time range `x`.
    fn panel(
        &self,
        d: &FigureData,
        l: &Layout,
        j: usize,
        caption: String,
        x: (f64, f64),
    ) -> TimePanel {
        TimePanel {
            caption,
            y_name: format!("τ{}", JOINT_SUB[j]),
            unit: "N·m".into(),
            lines: lines_of(d, l, |c| &c.tau[j].points),
            hlines: self.limit_lines.clone(),
            bars: self.bars.clone(),
            y: YAxis::Lin((self.bottom, self.top), (-self.top, self.top)),
            x,
        }
    }
}

/// Applied torque per joint with ±τmax and the clamped steps: the opening transient (where the
/// clamps are) in a panel of its own on the left, the whole run on the right.
pub(super) fn torque<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &FigureData,
    l: &Layout,
) -> DrawResult {
    let scales = [0, 1].map(|j| TorqueScale::of(d, j));
    let body = header(
        root,
        l,
        &title("Applied torque τ, clamped to ±τmax", d),
        &subtitle(d, Some("no counterpart in the paper".into())),
        &torque_legend(d, l, &scales),
    )?;
    let zoom = opening_s(d);
    let (w, _) = body.dim_in_pixel();
    for (j, row) in two_rows(&body).iter().enumerate() {
        let axis = TorqueAxis::new(d, j, scales[j]);
        let counts: Vec<String> = d
            .controllers
            .iter()
            .map(|c| format!("{} {}", c.label, c.clamped_s[j].len()))
            .collect();
        let (left, right) = row.split_horizontally(w * 34 / 100);
        let opening = format!(
            "joint {}, first {} s",
            j + 1,
            crate::fmt::typeset_short(zoom, 2)
        );
        time_panel(&left, d, l, axis.panel(d, l, j, opening, (0.0, zoom)))?;
        let whole = format!(
            "joint {}, whole run — clamped steps: {}",
            j + 1,
            counts.join(", ")
        );
        time_panel(&right, d, l, axis.panel(d, l, j, whole, whole_run(d)))?;
    }
    Ok(())
}

/// The controllers, ±τmax (said to be off the scale when it is on both joints) and the bars.
fn torque_legend(d: &FigureData, l: &Layout, scales: &[TorqueScale; 2]) -> Vec<LegendEntry> {
    let off_scale = if scales.iter().all(|s| s.limit_off_scale) {
        " (off the scale)"
    } else {
        ""
    };
    let mut legend = controller_entries(d, l);
    legend.push(LegendEntry {
        swatch: Swatch::Line(LIMIT_STYLE, l.px(1.0)),
        label: format!(
            "±τmax = ±{} N·m{off_scale}",
            crate::fmt::typeset_short(d.tau_max, 3)
        ),
    });
    legend.push(LegendEntry {
        swatch: Swatch::Box(CLAMP_SWATCH),
        label: "clamped steps (bars, a lane each)".into(),
    });
    legend
}

/// The opening transient's length (s): half as long again as the last clamp, at least 1 s and
/// at most a quarter of the run.
fn opening_s(d: &FigureData) -> f64 {
    let last_clamp = d
        .controllers
        .iter()
        .flat_map(|c| c.clamped_s.iter().filter_map(|v| v.last().copied()))
        .fold(0.0, f64::max);
    (1.5 * last_clamp).max(1.0).min(0.25 * d.duration_s)
}

// ---------------------------------------------------------------------------------------------
// Learning curve

/// RMS tracking error per trajectory period, per joint, on a log axis.
pub(super) fn learning<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &FigureData,
    l: &Layout,
) -> DrawResult {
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
                crate::fmt::typeset_short(d.period_s(), 3)
            )),
        ),
        &learning_legend(d, l),
    )?;
    for (j, area) in two_rows(&body).iter().enumerate() {
        learning_panel(area, d, l, j)?;
    }
    Ok(())
}

/// A line with the controller's marker per controller.
fn learning_legend(d: &FigureData, l: &Layout) -> Vec<LegendEntry> {
    d.controllers
        .iter()
        .map(|c| LegendEntry {
            swatch: Swatch::LineMarker(controller_style(&c.key), l.line_w(), marker_shape(&c.key)),
            label: controller_label(c),
        })
        .collect()
}

/// Joint `j`'s learning curves, or a note when the run has no RMS to show.
fn learning_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    d: &FigureData,
    l: &Layout,
    j: usize,
) -> DrawResult {
    let whole = whole_periods(d);
    let all: Vec<f64> = d
        .controllers
        .iter()
        .flat_map(|c| c.rms_per_period[j].iter().take(whole).map(|p| p.1))
        .collect();
    let (lo, hi) = rms_decades(&all);
    let (w, _) = area.dim_in_pixel();
    let (xc, xf) = lin_axis(0.0, d.duration_s, whole_run(d), max_labels(w, 90.0, l));
    let (yc, yf) = log_axis(lo, hi);
    let mut c = build(area, l, &format!("joint {}", j + 1), xc, yc, 86.0)?;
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
        return note(
            &c,
            l,
            "the run is shorter than one trajectory period: no RMS to show",
        );
    }
    let range = (10f64.powi(lo), 10f64.powi(hi));
    for ctl in d.controllers.iter().rev() {
        let pts: Vec<(f64, f64)> = ctl.rms_per_period[j]
            .iter()
            .take(whole)
            .map(|&(t, v)| (t, onto_log_axis(v, range)))
            .collect();
        draw_marked_curve(&mut c, l, ctl, pts)?;
    }
    Ok(())
}

/// The whole trajectory periods of the run: the learning curve shows these only (a trailing
/// part of a period is a different average, and would make a false turn at the end).
fn whole_periods(d: &FigureData) -> usize {
    let n = d.duration_s / d.period_s() + 1e-9;
    if n.is_finite() && n >= 1.0 {
        n.floor() as usize
    } else {
        0
    }
}

/// Decades of the RMS values: the data's own (tight, not the 1 % floor of a dense trace), at
/// least one, and at least a tenth of a decade clear of the lowest and the highest value so
/// that no curve lies on an axis line; 10⁻⁴ to 1 when there are none.
fn rms_decades(values: &[f64]) -> (i32, i32) {
    if values.is_empty() {
        return (-4, 0);
    }
    let (lo, hi) = log_decades(values, 12);
    let pos = || values.iter().copied().filter(|v| *v > 0.0 && v.is_finite());
    let min = pos().fold(f64::INFINITY, f64::min);
    let max = pos().fold(0.0, f64::max);
    let lo = if min.is_finite() {
        (min.log10() - 0.1).floor() as i32
    } else {
        lo
    };
    let hi = if max > 0.0 {
        hi.max((max.log10() + 0.1).ceil() as i32)
    } else {
        hi
    };
    (lo.min(hi - 1), hi)
}

/// The controller's curve through `pts` with its marker at each point.
fn draw_marked_curve<DB: DrawingBackend>(
    c: &mut ChartContext<'_, DB, Cartesian2d<Lin, Log>>,
    l: &Layout,
    ctl: &ControllerData,
    pts: Vec<(f64, f64)>,
) -> DrawResult {
    let st = controller_style(&ctl.key);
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
    let shape = marker_points(marker_shape(&ctl.key), r);
    for p in pts {
        let m = Polygon::new(shape.clone(), colour.filled());
        c.draw_series(std::iter::once(EmptyElement::at(p) + m))
            .msg()?;
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// FNN output

/// τfn, the FNN output added to the reference, per joint.
pub(super) fn fnn_output<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &FigureData,
    f: &FnnData,
    l: &Layout,
) -> DrawResult {
    let st = controller_style("fuzzy_fnn");
    let legend = vec![LegendEntry {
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
        let range = padded_range(values_of(&lines).chain([0.0]), 0.06);
        let panel = TimePanel {
            caption: format!("joint {}", j + 1),
            y_name: format!("τfn{}", JOINT_SUB[j]),
            unit: "rad".into(),
            lines,
            hlines: vec![ZERO_LINE],
            bars: vec![],
            y: YAxis::Lin(range, range),
            x: whole_run(d),
        };
        time_panel(area, d, l, panel)?;
    }
    Ok(())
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
    fn the_learning_curve_counts_whole_periods_only() {
        let period = std::f64::consts::TAU;
        let mut d = FigureData {
            preset_name: String::new(),
            stem: "x".into(),
            paper_table: None,
            paper_case: None,
            dt_s: 1e-3,
            duration_s: 30.0,
            tau_max: 300.0,
            period_s: period,
            q_ref: Default::default(),
            controllers: vec![],
            fnn: None,
        };
        // 30 s is 4.77 periods: four whole ones, the 4.87 s tail left out.
        assert_eq!(whole_periods(&d), 4);
        d.duration_s = 4.0 * period;
        assert_eq!(whole_periods(&d), 4);
        d.duration_s = 4.0;
        assert_eq!(whole_periods(&d), 0);
    }

    #[test]
    fn rms_decades_are_the_data_own() {
        assert_eq!(rms_decades(&[]), (-4, 0));
        assert_eq!(rms_decades(&[3e-3, 0.2]), (-3, 0));
        // A value a hair above a decade does not sit on the bottom axis line, nor one just
        // below a decade on the top one.
        assert_eq!(rms_decades(&[1.02e-4, 9.5e-3]), (-5, -1));
        assert_eq!(rms_decades(&[0.0]), (-6, 0));
    }
}

//! The line plots: tracking errors and torques (both controllers on one scale), the FNN
//! memberships now over the initial ones. Point buffers are reused from frame to frame.

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Chart, Dataset, GraphType, Paragraph, Widget};

use super::{View, block};
use crate::app::WINDOW_S;
use crate::app::history::{CT, FF};
use crate::sim::fnn::Fnn;

/// Reusable point buffers.
#[derive(Default)]
pub struct PlotCache {
    err: [[Vec<(f64, f64)>; 2]; 2],
    tau: [Vec<(f64, f64)>; 2],
    fnn_now: Vec<Vec<(f64, f64)>>,
    fnn_init: Vec<Vec<(f64, f64)>>,
}

/// Points per membership curve.
const CURVE_POINTS: usize = 64;

/// A number in compact scientific notation, signed: `+1.23e-4`.
pub fn sci(v: f64) -> String {
    if v.is_finite() {
        format!("{v:+.2e}")
    } else {
        "n/a".into()
    }
}

/// An optional non-negative number: `1.23e-4` or `n/a`.
pub fn sci_opt(v: Option<f64>) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.2e}"),
        _ => "n/a".into(),
    }
}

/// The glyph a marker draws, for legends.
pub fn marker_glyph(m: Marker) -> &'static str {
    match m {
        Marker::Braille => "⣿",
        Marker::Dot => "•",
        Marker::Block => "█",
        Marker::Bar => "▄",
        Marker::HalfBlock => "▀",
        _ => "▪",
    }
}

/// The short name of controller slot `c`.
pub fn short(c: usize) -> &'static str {
    if c == FF { "FF" } else { "CT" }
}

fn legend<'a>(view: &View, c: usize, text: String) -> Span<'a> {
    let t = view.theme;
    Span::styled(
        format!("{} {text}", marker_glyph(t.series_marker(c))),
        t.series(c),
    )
}

/// The plotted time window [x0, x1] (s).
fn window(view: &View) -> (f64, f64) {
    let last = view.app.history.last().map(|s| s.t_s).unwrap_or(0.0);
    let x1 = last.max(WINDOW_S);
    (x1 - WINDOW_S, x1)
}

fn fill(buf: &mut Vec<(f64, f64)>, pts: impl Iterator<Item = (f64, f64)>) -> f64 {
    buf.clear();
    let mut max = 0.0f64;
    for (x, y) in pts {
        if y.is_finite() {
            buf.push((x, y));
            max = max.max(y.abs());
        }
    }
    max
}

/// Both controllers' series (slot `FF`, `CT`) as lines on x in `x`, y in ±`ymax`; CT drawn
/// first, so FF lies on top.
fn both_series(
    view: &View,
    series: &[Vec<(f64, f64)>; 2],
    x: [f64; 2],
    ymax: f64,
    labels: [String; 3],
    plot: Rect,
    buf: &mut Buffer,
) {
    let t = view.theme;
    let datasets = [CT, FF]
        .into_iter()
        .map(|c| {
            Dataset::default()
                .marker(t.series_marker(c))
                .graph_type(GraphType::Line)
                .style(t.series(c))
                .data(&series[c])
        })
        .collect();
    Chart::new(datasets)
        .x_axis(Axis::default().bounds(x).style(t.faint()))
        .y_axis(
            Axis::default()
                .bounds([-ymax, ymax])
                .labels(labels)
                .style(t.faint()),
        )
        .legend_position(None)
        .render(plot, buf);
}

/// Joint `j`'s tracking error, both controllers on one scale, with the numbers beside.
pub fn error_chart(
    view: &View,
    cache: &mut PlotCache,
    j: usize,
    focused: bool,
    area: Rect,
    buf: &mut Buffer,
) {
    let t = view.theme;
    let (x0, x1) = window(view);
    let sel = if view.app.joint == j { " ●" } else { "" };
    let title = Line::from(vec![
        Span::styled(
            format!("Joint {}{sel} · e = qd − q (rad)", j + 1),
            t.strong(),
        ),
        Span::styled(format!(" t {x0:.1}–{x1:.1} s "), t.faint()),
    ]);
    let b = block(view, title, focused);
    let inner = b.inner(area);
    b.render(area, buf);
    let [plot, side] =
        Layout::horizontal([Constraint::Min(0), Constraint::Length(27)]).areas(inner);
    let mut ymax = 0.0f64;
    for c in [FF, CT] {
        let pts = view.app.history.iter().map(|s| (s.t_s, s.e[c][j]));
        ymax = ymax.max(fill(&mut cache.err[j][c], pts));
    }
    let ymax = if ymax > 0.0 { ymax * 1.1 } else { 1e-3 };
    let labels = [sci(-ymax), "0".into(), sci(ymax)];
    both_series(view, &cache.err[j], [x0, x1], ymax, labels, plot, buf);
    let mut lines = Vec::with_capacity(6);
    for c in [FF, CT] {
        let e = view
            .app
            .history
            .last()
            .map(|s| s.e[c][j])
            .unwrap_or(f64::NAN);
        let m = &view.measures[c][j];
        if side.height >= 6 {
            let name = if c == FF {
                "fuzzy + FNN"
            } else {
                "computed torque"
            };
            lines.push(Line::from(legend(view, c, name.into())));
            lines.push(Line::from(format!("  e    {}", sci(e))));
            lines.push(Line::from(format!(
                "  msse {} mse {}",
                view.steady_text(m.msse),
                sci_opt(m.mse)
            )));
        } else {
            lines.push(Line::from(vec![
                legend(view, c, short(c).into()),
                Span::raw(format!(" {} ms {}", sci(e), view.steady_text(m.msse))),
            ]));
        }
    }
    Paragraph::new(lines).render(side, buf);
}

/// The applied torques of the selected joint with the ±τmax limit, and the clamp counts.
pub fn torque_chart(
    view: &View,
    cache: &mut PlotCache,
    focused: bool,
    area: Rect,
    buf: &mut Buffer,
) {
    let t = view.theme;
    let j = view.app.joint;
    let tau_max = view.app.lab.scenario().plant.tau_max;
    let (x0, x1) = window(view);
    let title = Line::from(vec![
        Span::styled(
            format!("Joint {} · applied torque τ (N·m)", j + 1),
            t.strong(),
        ),
        Span::styled(" 1/2 switch ", t.faint()),
    ]);
    let b = block(view, title, focused);
    let inner = b.inner(area);
    b.render(area, buf);
    let [plot, side] =
        Layout::horizontal([Constraint::Min(0), Constraint::Length(27)]).areas(inner);
    for c in [FF, CT] {
        let pts = view.app.history.iter().map(|s| (s.t_s, s.tau[c][j]));
        fill(&mut cache.tau[c], pts);
    }
    // Applied torques never pass the limit, so the limit is the top and bottom row: drawn first,
    // the samples that sit on it draw over it.
    let labels = [
        format!("{:+.0}", -tau_max),
        "0".into(),
        format!("{tau_max:+.0}"),
    ];
    let label_w = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as u16 + 1;
    if plot.width > label_w && plot.height >= 2 {
        for y in [plot.y, plot.bottom() - 1] {
            for x in plot.x + label_w..plot.right() {
                buf[(x, y)].set_char('┄').set_style(t.alarm());
            }
        }
    }
    both_series(view, &cache.tau, [x0, x1], tau_max, labels, plot, buf);
    let mut lines = Vec::with_capacity(6);
    for c in [FF, CT] {
        let tau = view
            .app
            .history
            .last()
            .map(|s| s.tau[c][j])
            .unwrap_or(f64::NAN);
        let tau = if tau.is_finite() {
            format!("{tau:+.1}")
        } else {
            "n/a".into()
        };
        lines.push(Line::from(vec![
            legend(view, c, short(c).into()),
            Span::raw(format!(" τ {tau}")),
        ]));
        let k = view.clamped[c];
        lines.push(Line::from(format!("   clamped j1 {} j2 {}", k[0], k[1])));
    }
    lines.push(Line::from(Span::styled(
        format!("┄┄ limit ±{tau_max:.0} N·m"),
        t.alarm(),
    )));
    Paragraph::new(lines).render(side, buf);
}

/// The FNN of the selected joint: memberships of the selected input now (bright) over the
/// initial ones (faint), centres and widths, and the learning signal.
pub fn fnn_panel(view: &View, cache: &mut PlotCache, focused: bool, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let app = view.app;
    let (j, i) = (app.joint, app.fnn_input.min(1));
    let fnn = &app.lab.ff.controller.fnn[j];
    let init = &app.fnn_initial;
    let sig = app.lab.ff.controller.signals();
    let raw = if i == 0 { sig.em[j] } else { sig.dem[j] };
    let x_now = fnn.input_scale[i] * raw;
    let input = if i == 0 { "em" } else { "ėm" };
    let title = Line::from(vec![
        Span::styled(
            format!(
                "FNN · joint {} · x{} = {}·{input}",
                j + 1,
                i + 1,
                fnn.input_scale[i]
            ),
            t.strong(),
        ),
        Span::styled(" i input ", t.faint()),
    ]);
    let b = block(view, title, focused);
    let inner = b.inner(area);
    b.render(area, buf);
    let text_rows = if inner.height >= 8 { 4 } else { 2 };
    let [plot, text] =
        Layout::vertical([Constraint::Min(0), Constraint::Length(text_rows)]).areas(inner);
    let p = fnn.p;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for net in [fnn, init] {
        for k in 0..p {
            let (m, s) = (net.m[i][k], net.sigma[i][k]);
            if m.is_finite() && s.is_finite() {
                lo = lo.min(m - 2.5 * s);
                hi = hi.max(m + 2.5 * s);
            }
        }
    }
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        (lo, hi) = (-1.0, 1.0);
    }
    curves(&mut cache.fnn_init, init, i, lo, hi);
    curves(&mut cache.fnn_now, fnn, i, lo, hi);
    let xm = if x_now.is_finite() {
        x_now.clamp(lo, hi)
    } else {
        lo
    };
    let cursor = [(xm, 0.0), (xm, 1.0)];
    let mut datasets: Vec<Dataset> = Vec::with_capacity(2 * p + 1);
    for d in cache.fnn_init.iter().take(p) {
        datasets.push(
            Dataset::default()
                .marker(t.marker)
                .graph_type(GraphType::Line)
                .style(t.faint())
                .data(d),
        );
    }
    datasets.push(
        Dataset::default()
            .marker(t.marker)
            .graph_type(GraphType::Line)
            .style(t.marker_style())
            .data(&cursor),
    );
    for d in cache.fnn_now.iter().take(p) {
        datasets.push(
            Dataset::default()
                .marker(t.marker)
                .graph_type(GraphType::Line)
                .style(t.ff())
                .data(d),
        );
    }
    Chart::new(datasets)
        .x_axis(
            Axis::default()
                .bounds([lo, hi])
                .labels([
                    format!("{lo:+.2}"),
                    format!("x{}", i + 1),
                    format!("{hi:+.2}"),
                ])
                .style(t.faint()),
        )
        .y_axis(
            Axis::default()
                .bounds([0.0, 1.05])
                .labels(["0", "μ", "1"])
                .style(t.faint()),
        )
        .legend_position(None)
        .render(plot, buf);
    let list = |net: &Fnn, f: fn(&Fnn, usize, usize) -> f64, sign: bool| {
        (0..p)
            .map(|k| {
                let v = f(net, i, k);
                if sign {
                    format!("{v:+.2}")
                } else {
                    format!("{v:.2}")
                }
            })
            .collect::<Vec<_>>()
            .join(" ")
    };
    let centre = |n: &Fnn, i: usize, k: usize| n.m[i][k];
    let width = |n: &Fnn, i: usize, k: usize| n.sigma[i][k];
    let mut lines = vec![
        Line::from(vec![
            Span::styled("now  ", t.ff()),
            Span::raw(format!(
                "m {}  σ {}",
                list(fnn, centre, true),
                list(fnn, width, false)
            )),
        ]),
        Line::from(Span::styled(
            format!(
                "init m {}  σ {}",
                list(init, centre, true),
                list(init, width, false)
            ),
            t.faint(),
        )),
    ];
    if text_rows >= 4 {
        lines.push(Line::from(format!(
            "|L| j1 {:.1e} j2 {:.1e} N·m · x{} now {:+.1e}",
            sig.l[0].abs(),
            sig.l[1].abs(),
            i + 1,
            x_now
        )));
        let mut s = format!("RMS e/2π s j{} FF|CT", j + 1);
        let done = &app.periods.done;
        let fit = (text.width as usize).saturating_sub(s.chars().count()) / 19;
        let skip = done.len().saturating_sub(fit.max(1));
        let first = app.periods.count - done.len() as u64;
        for (n, r) in done.iter().enumerate().skip(skip) {
            s.push_str(&format!(
                " #{} {:.1e}|{:.1e}",
                first + n as u64 + 1,
                r[FF][j],
                r[CT][j]
            ));
        }
        if done.is_empty() {
            s.push_str(": after the first period");
        }
        lines.push(Line::from(s));
    }
    Paragraph::new(lines).render(text, buf);
}

fn curves(bufs: &mut Vec<Vec<(f64, f64)>>, net: &Fnn, i: usize, lo: f64, hi: f64) {
    if bufs.len() < net.p {
        bufs.resize_with(net.p, || Vec::with_capacity(CURVE_POINTS));
    }
    for (k, b) in bufs.iter_mut().enumerate().take(net.p) {
        b.clear();
        for n in 0..CURVE_POINTS {
            let x = lo + (hi - lo) * n as f64 / (CURVE_POINTS - 1) as f64;
            let y = net.membership(i, k, x);
            if y.is_finite() {
                b.push((x, y));
            }
        }
    }
}

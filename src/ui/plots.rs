//! The line plots: tracking errors and torques (every shown controller on one scale), the FNN
//! memberships now over the initial ones. Point buffers are reused from frame to frame.

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Chart, Dataset, GraphType, Paragraph, Widget};

use super::{View, block};
use crate::app::WINDOW_S;
use crate::sim::ControllerKind;
use crate::sim::controller::fuzzy_fnn::FuzzyFnn;
use crate::sim::fnn::Fnn;

/// Reusable point buffers: one per controller kind (indexed in [`ControllerKind::ALL`] order).
#[derive(Default)]
pub struct PlotCache {
    err: [Vec<Vec<(f64, f64)>>; 2],
    tau: Vec<Vec<(f64, f64)>>,
    fnn_now: Vec<Vec<(f64, f64)>>,
    fnn_init: Vec<Vec<(f64, f64)>>,
}

fn slot(kind: ControllerKind) -> usize {
    ControllerKind::ALL
        .iter()
        .position(|&k| k == kind)
        .unwrap_or(0)
}

fn ensure(bufs: &mut Vec<Vec<(f64, f64)>>) {
    if bufs.len() < ControllerKind::ALL.len() {
        bufs.resize_with(ControllerKind::ALL.len(), Vec::new);
    }
}

/// Points per membership curve.
const CURVE_POINTS: usize = 64;

/// A number in compact scientific notation, signed: `+1.23e-4`.
pub fn sci(v: f64) -> String {
    crate::fmt::sci_signed(v)
}

/// An optional non-negative number: `1.23e-4` or `n/a`.
pub fn sci_opt(v: Option<f64>) -> String {
    crate::fmt::sci_opt(v)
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

/// A legend entry: the controller's marker glyph and `text`, in its style.
pub fn legend<'a>(view: &View, kind: ControllerKind, text: String) -> Span<'a> {
    let t = view.theme;
    Span::styled(
        format!("{} {text}", marker_glyph(t.series_marker(kind))),
        t.series(kind),
    )
}

/// The plotted time window [x0, x1] (s).
fn window(view: &View) -> (f64, f64) {
    let last = view.app.history().last().map(|s| s.t_s).unwrap_or(0.0);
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

/// The shown controllers' series as lines on x in `x`, y in ±`ymax`; drawn in reverse display
/// order, so fuzzy + FNN lies on top.
fn all_series(
    view: &View,
    series: &[Vec<(f64, f64)>],
    x: [f64; 2],
    ymax: f64,
    labels: [String; 3],
    plot: Rect,
    buf: &mut Buffer,
) {
    let t = view.theme;
    let datasets = view
        .shown
        .iter()
        .rev()
        .map(|&k| {
            Dataset::default()
                .marker(t.series_marker(k))
                .graph_type(GraphType::Line)
                .style(t.series(k))
                .data(&series[slot(k)])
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
    let bufs = &mut cache.err[j];
    ensure(bufs);
    for &k in &view.shown {
        let pts = view.app.history().iter().map(|s| (s.t_s, s.e(k, j)));
        ymax = ymax.max(fill(&mut bufs[slot(k)], pts));
    }
    let ymax = if ymax > 0.0 { ymax * 1.1 } else { 1e-3 };
    let labels = [sci(-ymax), "0".into(), sci(ymax)];
    all_series(view, &cache.err[j], [x0, x1], ymax, labels, plot, buf);
    let n = view.shown.len();
    let mut lines = Vec::with_capacity(3 * n);
    let last = view.app.history().last();
    for &k in &view.shown {
        let e = last.map_or(f64::NAN, |s| s.e(k, j));
        let m = &view.measures_of(k)[j];
        if side.height as usize >= 3 * n {
            lines.push(Line::from(legend(view, k, k.label().into())));
            lines.push(Line::from(format!("  e    {}", sci(e))));
            lines.push(Line::from(format!(
                "  msse {} mse {}",
                view.steady_text(m.msse),
                sci_opt(m.mse)
            )));
        } else {
            lines.push(Line::from(vec![
                legend(view, k, k.short().into()),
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
    let tau_max = view.app.lab().scenario().plant.tau_max;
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
    ensure(&mut cache.tau);
    for &k in &view.shown {
        let pts = view.app.history().iter().map(|s| (s.t_s, s.tau(k, j)));
        fill(&mut cache.tau[slot(k)], pts);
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
    all_series(view, &cache.tau, [x0, x1], tau_max, labels, plot, buf);
    let n = view.shown.len();
    let two_lines = side.height as usize > 2 * n;
    let mut lines = Vec::with_capacity(2 * n + 1);
    let last = view.app.history().last();
    for &k in &view.shown {
        let tau = last.map_or(f64::NAN, |s| s.tau(k, j));
        let tau = if tau.is_finite() {
            format!("{tau:+.1}")
        } else {
            "n/a".into()
        };
        let c = view.clamped_of(k);
        if two_lines {
            lines.push(Line::from(vec![
                legend(view, k, k.short().into()),
                Span::raw(format!(" τ {tau}")),
            ]));
            lines.push(Line::from(format!("   clamped j1 {} j2 {}", c[0], c[1])));
        } else {
            lines.push(Line::from(vec![
                legend(view, k, k.short().into()),
                Span::raw(format!(" τ {tau} ✂ {}/{}", c[0], c[1])),
            ]));
        }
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
    let (Some(ff), Some(init)) = (
        app.lab().controller::<FuzzyFnn>(ControllerKind::FuzzyFnn),
        app.fnn_initial(),
    ) else {
        return;
    };
    let fnn = &ff.fnn()[j];
    let sig = ff.outputs();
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
        let kinds: Vec<ControllerKind> = app.lab().kinds().collect();
        let names: Vec<&str> = kinds.iter().map(|k| k.short()).collect();
        let mut s = format!("RMS e/2π s j{} {}", j + 1, names.join("|"));
        let done = &app.periods().done;
        let per = 4 + 8 * kinds.len();
        let fit = (text.width as usize).saturating_sub(s.chars().count()) / per;
        let skip = done.len().saturating_sub(fit.max(1));
        let first = app.periods().count - done.len() as u64;
        for (n, r) in done.iter().enumerate().skip(skip) {
            let vals: Vec<String> = kinds
                .iter()
                .map(|&k| format!("{:.1e}", r.get(k).map_or(f64::NAN, |v| v[j])))
                .collect();
            s.push_str(&format!(" #{} {}", first + n as u64 + 1, vals.join("|")));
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

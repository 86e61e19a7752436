//! The line plots: tracking errors (each controller on its own fitted scale, on one shared
//! scale, or as log10 |e|), torques with the limit, and the FNN: memberships now and at t = 0,
//! the weights, τfn and the learning signal over time. Point buffers are reused from frame to
//! frame. Every number drawn is whole: what does not fit is left out with a visible mark.

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::Style;
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Chart, Dataset, GraphType, Paragraph, Widget};
use unicode_width::UnicodeWidthStr;

use super::fit;
use super::theme::Theme;
use super::{View, block};
use crate::app::ErrorView;
use crate::app::history::PlotSample;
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
    fnn_series: [Vec<(f64, f64)>; 2],
    reference: super::reference::RefCache,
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
/// Columns of the readouts beside a chart.
const SIDE_W: u16 = 27;

/// The glyph a marker draws, for legends.
pub fn marker_glyph(m: Marker) -> &'static str {
    match m {
        Marker::Braille => "⣿",
        Marker::Dot => "•",
        Marker::Block => "█",
        Marker::Bar => "▄",
        Marker::HalfBlock => "▀",
        Marker::Quadrant => "▚",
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

fn fill(buf: &mut Vec<(f64, f64)>, pts: impl Iterator<Item = (f64, f64)>) -> (f64, f64) {
    buf.clear();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (x, y) in pts {
        if y.is_finite() {
            buf.push((x, y));
            lo = lo.min(y);
            hi = hi.max(y);
        }
    }
    (lo, hi)
}

/// A y-range that holds [lo, hi] with a margin, never empty.
fn fitted(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (-1e-3, 1e-3);
    }
    let span = hi - lo;
    let pad = if span > 0.0 {
        0.08 * span
    } else {
        (lo.abs() * 0.1).max(1e-12)
    };
    (lo - pad, hi + pad)
}

/// y labels for [lo, hi]: top, middle (when `rows` ≥ 5) and bottom, formatted by `f`; the
/// chart places them apart, one per row band, so they never merge.
fn y_labels(lo: f64, hi: f64, rows: u16, f: impl Fn(f64) -> String) -> Vec<String> {
    if rows >= 5 {
        vec![f(lo), f(0.5 * (lo + hi)), f(hi)]
    } else {
        vec![f(lo), f(hi)]
    }
}

/// A chart of `series` (kind, points) on x in `x`, y in `y`, drawn in reverse display order so
/// fuzzy + FNN lies on top, over the time cursor; the reference's traces `refs` behind them.
#[allow(clippy::too_many_arguments)]
fn chart(
    view: &View,
    series: &[(ControllerKind, &[(f64, f64)])],
    refs: &[(ControllerKind, &[(f64, f64)])],
    x: (f64, f64),
    y: (f64, f64),
    labels: Vec<String>,
    plot: Rect,
    buf: &mut Buffer,
) {
    let t = view.theme;
    let cursor = cursor_line(view, y);
    let ref_labels = (!refs.is_empty()).then(|| labels.clone());
    let mut datasets = Vec::with_capacity(series.len() + 1);
    if let Some(c) = &cursor {
        datasets.push(
            Dataset::default()
                .marker(t.marker)
                .graph_type(GraphType::Line)
                .style(t.marker_style())
                .data(c),
        );
    }
    datasets.extend(series.iter().rev().map(|(k, pts)| {
        Dataset::default()
            .marker(t.series_marker(*k))
            .graph_type(GraphType::Line)
            .style(t.series(*k))
            .data(pts)
    }));
    Chart::new(datasets)
        .x_axis(Axis::default().bounds([x.0, x.1]).style(t.faint()))
        .y_axis(
            Axis::default()
                .bounds([y.0, y.1])
                .labels(labels)
                .style(t.faint()),
        )
        .legend_position(None)
        .render(plot, buf);
    if let Some(labels) = ref_labels {
        super::reference::behind(view, refs, (x, y), labels, plot, buf);
    }
}

fn samples<'v>(view: &'v View) -> &'v [PlotSample] {
    let (t0, t1) = view.window;
    view.app.history().between(t0, t1)
}

/// Joint `j`'s tracking error of every shown controller, in the view chosen with `v`.
pub fn error_chart(
    view: &View,
    cache: &mut PlotCache,
    j: usize,
    focused: bool,
    area: Rect,
    buf: &mut Buffer,
) {
    let app = view.app;
    let b = block(view, error_title(view, j, area), focused);
    let inner = b.inner(area);
    b.render(area, buf);
    if inner.width < SIDE_W + 12 || inner.height == 0 {
        return;
    }
    let [plot, side] =
        Layout::horizontal([Constraint::Min(0), Constraint::Length(SIDE_W)]).areas(inner);
    let bufs = &mut cache.err[j];
    ensure(bufs);
    let pts = samples(view);
    let log = app.view.error_view == ErrorView::Log;
    let mut ranges = Vec::new();
    for &k in &view.shown {
        let r = fill(
            &mut bufs[slot(k)],
            pts.iter().map(|s| {
                let e = s.e(k, j);
                (s.t_s, if log { e.abs().log10() } else { e })
            }),
        );
        ranges.push((k, r));
    }
    // The reference's traces share each scale: the ranges hold them too.
    let refs = &mut cache.reference;
    for (k, (lo, hi)) in super::reference::fill(view, refs, j, log) {
        if let Some((_, r)) = ranges.iter_mut().find(|(x, _)| *x == k) {
            *r = (r.0.min(lo), r.1.max(hi));
        }
    }
    let (bufs, refs) = (&cache.err[j], &cache.reference);
    let n = view.shown.len().max(1);
    match app.view.error_view {
        ErrorView::Own if plot.height as usize >= 2 * n => {
            own_scales(view, (bufs, refs), &ranges, j, [plot, side], buf);
        }
        _ => one_scale(view, (bufs, refs), &ranges, j, [plot, side], buf),
    }
}

/// The error chart's title: the joint (`●` when selected), the view, the ratio CT/FF and the
/// window. Own scales need two rows a controller; short of them the strips share one scale, and
/// the title says so (and how to get them).
fn error_title(view: &View, j: usize, area: Rect) -> Line<'static> {
    let t = view.theme;
    let app = view.app;
    let (x0, x1) = view.window;
    let sel = if app.view.joint == j { " ●" } else { "" };
    let n_shown = view.shown.len().max(1);
    let own_fits = usize::from(area.height.saturating_sub(2)) >= 2 * n_shown;
    let mode = match app.view.error_view {
        ErrorView::Own if own_fits => "own scales",
        ErrorView::Own => "one scale (z: own)",
        ErrorView::Shared => "one scale",
        ErrorView::Log => "log10 |e|",
    };
    let ratio = match view.ratio(j) {
        Some(r) => format!(" CT/FF {} ", crate::fmt::ratio(r)),
        None if app.lab().has(ControllerKind::ComputedTorque)
            && app.lab().has(ControllerKind::FuzzyFnn) =>
        {
            " CT/FF … ".into()
        }
        None => " ".into(),
    };
    let follow = if app.view.pan_end_s.is_some() {
        " ◀ back"
    } else {
        ""
    };
    Line::from(vec![
        Span::styled(
            format!("Joint {}{sel} · e (rad) · {mode}", j + 1),
            t.strong(),
        ),
        Span::styled(ratio, t.marker_style()),
        Span::styled(format!("t {x0:.1}–{x1:.1} s{follow} "), t.faint()),
    ])
}

/// One strip per controller, each on its own fitted scale (`ranges`: the y range of each
/// controller's points in `bufs`), its readout beside it.
fn own_scales(
    view: &View,
    (bufs, refs): (&[Vec<(f64, f64)>], &super::reference::RefCache),
    ranges: &[(ControllerKind, (f64, f64))],
    j: usize,
    [plot, side]: [Rect; 2],
    buf: &mut Buffer,
) {
    let n = view.shown.len().max(1);
    let strips = Layout::vertical(vec![Constraint::Ratio(1, n as u32); n]).split(plot);
    let sides = Layout::vertical(vec![Constraint::Ratio(1, n as u32); n]).split(side);
    for (i, &(k, (lo, hi))) in ranges.iter().enumerate() {
        let (lo, hi) = fitted(lo, hi);
        let labels = y_labels(lo, hi, strips[i].height, crate::fmt::sci_signed);
        let series = [(k, bufs[slot(k)].as_slice())];
        let refs = super::reference::series(view, refs, j, &[k]);
        chart(
            view,
            &series,
            &refs,
            view.window,
            (lo, hi),
            labels,
            strips[i],
            buf,
        );
        if !refs.is_empty() {
            super::reference::label(view, strips[i], buf);
        }
        let lines = readout(view, k, j, sides[i].height);
        Paragraph::new(lines).render(sides[i], buf);
    }
}

/// Every controller on one scale (linear, or log10 |e|), the readouts beside sharing the
/// column's rows.
fn one_scale(
    view: &View,
    (bufs, refs): (&[Vec<(f64, f64)>], &super::reference::RefCache),
    ranges: &[(ControllerKind, (f64, f64))],
    j: usize,
    [plot, side]: [Rect; 2],
    buf: &mut Buffer,
) {
    let n = view.shown.len().max(1);
    let (lo, hi) = ranges
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, (_, r)| {
            (a.0.min(r.0), a.1.max(r.1))
        });
    let (lo, hi) = fitted(lo, hi);
    let labels = if view.app.view.error_view == ErrorView::Log {
        y_labels(lo, hi, plot.height, |v| format!("{v:+.1}"))
    } else {
        y_labels(lo, hi, plot.height, crate::fmt::sci_signed)
    };
    let series: Vec<(ControllerKind, &[(f64, f64)])> = view
        .shown
        .iter()
        .map(|&k| (k, bufs[slot(k)].as_slice()))
        .collect();
    let refs = super::reference::series(view, refs, j, &view.shown);
    chart(
        view,
        &series,
        &refs,
        view.window,
        (lo, hi),
        labels,
        plot,
        buf,
    );
    if !refs.is_empty() {
        super::reference::label(view, plot, buf);
    }
    let mut lines = Vec::new();
    let rows_each = (side.height as usize / n).max(1);
    for &k in &view.shown {
        lines.extend(readout(view, k, j, rows_each as u16));
    }
    Paragraph::new(fit::fit_lines(
        lines,
        side.height as usize,
        view.theme.faint(),
    ))
    .render(side, buf);
}

/// The readout of one controller's joint-`j` error in `rows` lines (1 to 3): legend and e now,
/// then msse and mse (or "settling").
fn readout<'a>(view: &View, k: ControllerKind, j: usize, rows: u16) -> Vec<Line<'a>> {
    let e = view.now(k).map_or(f64::NAN, |r| r.e[j]);
    let m = &view.measures_of(k)[j];
    let msse = if view.is_settling(k, j) && m.msse.is_some() {
        "… settling".to_string()
    } else {
        crate::fmt::sci_opt(m.msse)
    };
    match rows {
        0 => Vec::new(),
        1 => vec![Line::from(vec![
            legend(view, k, k.short().into()),
            Span::raw(format!(" {}", crate::fmt::sci_signed(e))),
        ])],
        2 => vec![
            Line::from(vec![
                legend(view, k, k.short().into()),
                Span::raw(format!(" e {}", crate::fmt::sci_signed(e))),
            ]),
            Line::from(format!("  msse {msse}")),
        ],
        _ => vec![
            Line::from(vec![
                legend(view, k, k.label().into()),
                Span::raw(format!(" {}", crate::fmt::sci_signed(e))),
            ]),
            Line::from(format!("  msse {msse}")),
            Line::from(format!("  mse  {}", crate::fmt::sci_opt(m.mse))),
        ],
    }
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
    let j = view.app.view.joint;
    let tau_max = view.app.lab().scenario().plant.tau_max;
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
    if inner.width < SIDE_W + 12 || inner.height == 0 {
        return;
    }
    let [plot, side] =
        Layout::horizontal([Constraint::Min(0), Constraint::Length(SIDE_W)]).areas(inner);
    ensure(&mut cache.tau);
    let pts = samples(view);
    for &k in &view.shown {
        fill(
            &mut cache.tau[slot(k)],
            pts.iter().map(|s| (s.t_s, s.tau(k, j))),
        );
    }
    // Applied torques never pass the limit, so the limit is the top and bottom row: drawn first,
    // the samples that sit on it draw over it.
    let labels = vec![limit_label(-tau_max), limit_label(tau_max)];
    let label_w = labels.iter().map(|l| l.width()).max().unwrap_or(0) as u16 + 1;
    if plot.width > label_w && plot.height >= 2 {
        for y in [plot.y, plot.bottom() - 1] {
            for x in plot.x + label_w..plot.right() {
                buf[(x, y)].set_char('┄').set_style(t.alarm());
            }
        }
    }
    let series: Vec<(ControllerKind, &[(f64, f64)])> = view
        .shown
        .iter()
        .map(|&k| (k, cache.tau[slot(k)].as_slice()))
        .collect();
    let y = (-tau_max, tau_max);
    chart(view, &series, &[], view.window, y, labels, plot, buf);
    let lines = torque_readouts(view, j, tau_max, side);
    Paragraph::new(fit::fit_lines(lines, side.height as usize, t.faint())).render(side, buf);
}

/// The column beside the torque chart: each controller's τ now and clamp counts, then, when
/// a row is left, what the limit line and `✂` mean (the longest wording that fits `side`).
fn torque_readouts(view: &View, j: usize, tau_max: f64, side: Rect) -> Vec<Line<'static>> {
    let mut lines = Vec::new();
    for &k in &view.shown {
        let tau = view.now(k).map_or(f64::NAN, |r| r.tau[j]);
        let tau = if tau.is_finite() {
            format!("{tau:+.1}")
        } else {
            "n/a".into()
        };
        let c = view.clamped_of(k);
        lines.push(Line::from(vec![
            legend(view, k, k.short().into()),
            Span::raw(format!(" τ {tau} ✂ {}/{}", c[0], c[1])),
        ]));
    }
    if side.height as usize > lines.len() {
        let lim = limit_label(tau_max);
        let lim = lim.trim_start_matches('+');
        let long = format!("┄ ±{lim} N·m · ✂ clamped");
        let short = format!("┄ ±{lim} N·m ✂");
        let s = if long.width() <= side.width as usize {
            long
        } else {
            short
        };
        lines.push(Line::from(Span::styled(s, view.theme.alarm())));
    }
    lines
}

/// The FNN of the selected joint: the memberships of the selected input now (bright) and at
/// t = 0 (dotted, drawn over), over the inputs the run visited (or the whole range); the p × p
/// weights as a heat grid with their extremes; τfn and log10 |L| over the window; and the RMS
/// error per trajectory period, first against latest.
pub fn fnn_panel(view: &View, cache: &mut PlotCache, focused: bool, area: Rect, buf: &mut Buffer) {
    let app = view.app;
    let (j, i) = (app.view.joint, app.view.fnn_input.min(1));
    let kind = ControllerKind::FuzzyFnn;
    let (Some(ff), Some(init)) = (app.lab().controller::<FuzzyFnn>(kind), app.fnn_initial()) else {
        return;
    };
    let fnn = &ff.fnn()[j];
    let b = block(view, fnn_title(view, fnn, area), focused);
    let inner = b.inner(area);
    b.render(area, buf);
    if inner.height < 4 || inner.width < 40 {
        return;
    }
    let n_kinds = app.lab().kinds().count() as u16;
    let text_rows = if inner.height >= 10 + n_kinds {
        n_kinds
    } else if inner.height >= 12 {
        2
    } else {
        1
    };
    let [top, text] =
        Layout::vertical([Constraint::Min(0), Constraint::Length(text_rows)]).areas(inner);
    let [left, right] =
        Layout::horizontal([Constraint::Percentage(55), Constraint::Percentage(45)]).areas(top);
    memberships(view, cache, fnn, init, i, j, left, buf);
    let grid_rows = (fnn.p as u16 + 1).min(right.height / 2);
    let [grid, charts] =
        Layout::vertical([Constraint::Length(grid_rows), Constraint::Min(0)]).areas(right);
    // The rules' firing strengths at the last step's (em, ėm).
    let strengths = view.now(kind).and_then(|rec| {
        let defs = app.lab().run(kind)?.controller().signals();
        let slot = |key: &str| defs.iter().position(|d| d.key == key);
        let (em, dem) = (slot("em")?, slot("dem")?);
        Some(fnn.strengths(rec.signals[em][j], rec.signals[dem][j]))
    });
    weights(view, fnn, strengths.as_deref(), grid, buf);
    fnn_signals(view, cache, j, charts, buf);
    period_lines(view, j, text, buf);
}

/// The FNN panel's title: the joint, the selected input and its scale, the range shown, and
/// whether the network learns (`learning`, `OFF (f)`, or `diverged`: stopped where it was).
fn fnn_title(view: &View, fnn: &Fnn, area: Rect) -> Line<'static> {
    let t = view.theme;
    let app = view.app;
    let (j, i) = (app.view.joint, app.view.fnn_input.min(1));
    let on = app.lab().scenario().ctl.fnn.enabled;
    let input = if i == 0 { "em" } else { "ėm" };
    let range = if app.view.fnn_full_range {
        "all"
    } else {
        "visited"
    };
    let mut head = format!(
        "FNN · joint {} · x{} = {}·{input} ({range})",
        j + 1,
        i + 1,
        fnn.input_scale[i]
    );
    // "learning" or "OFF (f)" and the corners need 14 columns; the joint goes short first.
    if head.width() + 14 > area.width as usize {
        head = format!(
            "FNN j{} · x{} = {}·{input} ({range})",
            j + 1,
            i + 1,
            fnn.input_scale[i]
        );
    }
    let diverged = app
        .lab()
        .run(ControllerKind::FuzzyFnn)
        .is_some_and(|r| r.diverged());
    Line::from(vec![
        Span::styled(head, t.strong()),
        if diverged {
            // Stopped: what it shows is where it was when it diverged.
            Span::styled(" diverged ", t.alarm())
        } else if on {
            Span::styled(" learning ", t.ff())
        } else {
            Span::styled(" OFF (f) ", t.alarm())
        },
    ])
}

/// τfn and log10 |L| of joint `j` over the window, the upper and lower half of `charts`.
fn fnn_signals(view: &View, cache: &mut PlotCache, j: usize, charts: Rect, buf: &mut Buffer) {
    let kind = ControllerKind::FuzzyFnn;
    let [tfn_area, l_area] =
        Layout::vertical([Constraint::Ratio(1, 2), Constraint::Ratio(1, 2)]).areas(charts);
    let pts = samples(view);
    let sig = |key: &str| {
        view.app
            .lab()
            .run(kind)
            .and_then(|r| r.controller().signals().iter().position(|d| d.key == key))
    };
    let (Some(tfn), Some(l)) = (sig("tau_fn"), sig("l")) else {
        return;
    };
    let series = [
        (tfn, false, "τfn rad", tfn_area),
        (l, true, "log|L|", l_area),
    ];
    for (n, (slot_i, log, name, area)) in series.into_iter().enumerate() {
        let (lo, hi) = fill(
            &mut cache.fnn_series[n],
            pts.iter().map(|s| {
                let v = s.signal(kind, slot_i, j);
                (s.t_s, if log { v.abs().log10() } else { v })
            }),
        );
        let now = view.now(kind).map_or(f64::NAN, |r| {
            let v = r.signals[slot_i][j];
            if log { v.abs().log10() } else { v }
        });
        let series = &cache.fnn_series[n];
        mini_chart(view, series, (lo, hi), log, name, now, area, buf);
    }
}

/// The memberships of input `i` now and at t = 0, over the visited inputs or the whole range.
#[allow(clippy::too_many_arguments)]
fn memberships(
    view: &View,
    cache: &mut PlotCache,
    fnn: &Fnn,
    init: &Fnn,
    i: usize,
    j: usize,
    area: Rect,
    buf: &mut Buffer,
) {
    let t = view.theme;
    let (lo, hi, x_now) = membership_range(view, fnn, init, i, j);
    curves(&mut cache.fnn_now, fnn, i, lo, hi, CURVE_POINTS);
    // t = 0's curves at a coarser step, drawn after (over) the current ones with their own
    // marker: where they coincide, both stay visible.
    let sparse = (area.width as usize / 2).clamp(8, CURVE_POINTS);
    curves(&mut cache.fnn_init, init, i, lo, hi, sparse);
    let xm = if x_now.is_finite() {
        x_now.clamp(lo, hi)
    } else {
        lo
    };
    let cursor = [(xm, 0.0), (xm, 1.0)];
    let init_marker = if t.marker == Marker::Dot {
        Marker::Bar
    } else {
        Marker::Dot
    };
    let p = fnn.p;
    let mut datasets: Vec<Dataset> = Vec::with_capacity(2 * p + 1);
    for d in cache.fnn_now.iter().take(p) {
        datasets.push(
            Dataset::default()
                .marker(t.marker)
                .graph_type(GraphType::Line)
                .style(t.ff())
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
    for d in cache.fnn_init.iter().take(p) {
        datasets.push(
            Dataset::default()
                .marker(init_marker)
                .graph_type(GraphType::Scatter)
                .style(t.faint())
                .data(d),
        );
    }
    Chart::new(datasets)
        .x_axis(
            Axis::default()
                .bounds([lo, hi])
                .labels([format!("{lo:+.1e}"), format!("{hi:+.1e}")])
                .style(t.faint()),
        )
        .y_axis(
            Axis::default()
                .bounds([0.0, 1.05])
                .labels(["0", "1"])
                .style(t.faint()),
        )
        .legend_position(None)
        .render(area, buf);
    membership_legend(t, init_marker, area, buf);
}

/// The x range of the membership chart of input `i` (scaled) of joint `j`, and the input now:
/// the range the input visited in the window with a margin, or, when the whole range is asked
/// for (or nothing was visited), the span of every membership (centre ± 2.5 σ) now and at
/// t = 0.
fn membership_range(view: &View, fnn: &Fnn, init: &Fnn, i: usize, j: usize) -> (f64, f64, f64) {
    let app = view.app;
    let kind = ControllerKind::FuzzyFnn;
    // The scaled input's current value and the range it visited in the window.
    let slot_in = app
        .lab()
        .run(kind)
        .and_then(|r| {
            let key = if i == 0 { "em" } else { "dem" };
            r.controller().signals().iter().position(|d| d.key == key)
        })
        .unwrap_or(0);
    let xs = |s: &PlotSample| fnn.input_scale[i] * s.signal(kind, slot_in, j);
    let (mut vlo, mut vhi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in samples(view) {
        let x = xs(s);
        if x.is_finite() {
            vlo = vlo.min(x);
            vhi = vhi.max(x);
        }
    }
    let x_now = view
        .now(kind)
        .map_or(f64::NAN, |r| fnn.input_scale[i] * r.signals[slot_in][j]);
    if app.view.fnn_full_range || !(vlo.is_finite() && vhi > vlo) {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for net in [fnn, init] {
            for k in 0..fnn.p {
                let (m, s) = (net.m[i][k], net.sigma[i][k]);
                if m.is_finite() && s.is_finite() {
                    lo = lo.min(m - 2.5 * s);
                    hi = hi.max(m + 2.5 * s);
                }
            }
        }
        if lo.is_finite() && hi > lo {
            (lo, hi, x_now)
        } else {
            (-1.0, 1.0, x_now)
        }
    } else {
        let pad = 0.1 * (vhi - vlo);
        (vlo - pad, vhi + pad, x_now)
    }
}

/// The membership chart's legend (`⣿ now • t=0`) at the top right of `area`, when it fits.
fn membership_legend(t: &Theme, init_marker: Marker, area: Rect, buf: &mut Buffer) {
    let legend = format!(
        "{} now {} t=0",
        marker_glyph(t.marker),
        marker_glyph(init_marker)
    );
    if area.width as usize > legend.width() + 6 {
        buf.set_stringn(
            area.right() - legend.width() as u16,
            area.y,
            legend,
            area.width as usize,
            t.faint(),
        );
    }
}

/// The p × p rules as a grid (rows: input-1 label a, columns: input-2 label b): each cell
/// shaded by its weight w / max |w|, and its firing strength now as a digit (`·` under 5 %,
/// 1…9 tenths, `*` from 95 %), so the rules that fire, and so learn, show; with the weights'
/// extremes as numbers.
fn weights(view: &View, fnn: &Fnn, strengths: Option<&[f64]>, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let p = fnn.p;
    if area.height == 0 || area.width < 12 {
        return;
    }
    let w = &fnn.w[..p * p];
    let (lo, hi) = w.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &v| {
        (a.0.min(v), a.1.max(v))
    });
    let scale = lo.abs().max(hi.abs()).max(f64::MIN_POSITIVE);
    let label = format!(
        "w {}…{}",
        crate::fmt::sci_signed(lo),
        crate::fmt::sci_signed(hi)
    );
    let rows = (area.height as usize - 1).min(p);
    let cell_w = 2u16;
    for a in 0..rows {
        for bcol in 0..p {
            let x = area.x + 1 + bcol as u16 * cell_w;
            if x + cell_w > area.right() {
                break;
            }
            let k = a * p + bcol;
            let v = w[k] / scale;
            let (ch, st) = t.heat(v);
            let y = area.y + a as u16;
            buf[(x, y)].set_char(ch).set_style(st);
            match strengths.and_then(|s| s.get(k)) {
                Some(&s) => {
                    let d = crate::fmt::strength_digit(s);
                    buf[(x + 1, y)].set_char(d).set_style(t.over_heat(v));
                }
                None => {
                    buf[(x + 1, y)].set_char(ch).set_style(st);
                }
            }
        }
    }
    let gx = area.x + (p as u16 * cell_w).min(area.width) + 2;
    if gx < area.right() {
        let room = (area.right() - gx) as usize;
        buf.set_stringn(gx, area.y, "w, firing", room, t.strong());
        if room >= 11 {
            buf.set_stringn(
                gx,
                area.y + 1,
                format!("max {}", crate::fmt::sci_signed(hi)),
                room,
                Style::new(),
            );
        }
        if room >= 11 && rows >= 3 {
            buf.set_stringn(
                gx,
                area.y + 2,
                format!("min {}", crate::fmt::sci_signed(lo)),
                room,
                Style::new(),
            );
        }
    }
    if rows < p {
        buf.set_stringn(
            area.x,
            area.bottom() - 1,
            label,
            area.width as usize,
            t.faint(),
        );
    }
}

/// A small chart of one series over the window, with its name and its value now.
#[allow(clippy::too_many_arguments)]
fn mini_chart(
    view: &View,
    pts: &[(f64, f64)],
    range: (f64, f64),
    log: bool,
    name: &str,
    now: f64,
    area: Rect,
    buf: &mut Buffer,
) {
    let t = view.theme;
    if area.height < 2 || area.width < 20 {
        return;
    }
    let (lo, hi) = fitted(range.0, range.1);
    let head = if !now.is_finite() {
        format!("{name} n/a")
    } else if log {
        format!("{name} {now:+.2}")
    } else {
        format!("{name} {}", crate::fmt::sci_signed(now))
    };
    buf.set_stringn(area.x, area.y, &head, area.width as usize, t.faint());
    let plot = Rect {
        y: area.y + 1,
        height: area.height - 1,
        ..area
    };
    let (x0, x1) = view.window;
    Chart::new(vec![
        Dataset::default()
            .marker(t.marker)
            .graph_type(GraphType::Line)
            .style(t.ff())
            .data(pts),
    ])
    .x_axis(Axis::default().bounds([x0, x1]))
    .y_axis(Axis::default().bounds([lo, hi]))
    .legend_position(None)
    .render(plot, buf);
}

/// The RMS error per trajectory period: the first and the latest, and how many times lower
/// the latest is, one line per controller (as many as there are rows).
/// The torque limit as a label: whole newtons (`+300`), or scientific from 1e4 on (`+1.0e9`,
/// not ten digits).
fn limit_label(v: f64) -> String {
    if v.abs() >= 1e4 {
        format!("{v:+.1e}")
    } else {
        format!("{v:+.0}")
    }
}

/// An RMS error of a period, or n/a when there is none (a diverged controller).
fn rms(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.1e}")
    } else {
        "n/a".into()
    }
}

fn period_lines(view: &View, j: usize, area: Rect, buf: &mut Buffer) {
    let t = view.theme;
    let app = view.app;
    let pr = app.periods();
    let width = area.width as usize;
    let mut lines = Vec::new();
    let one_line = (area.height as usize) < pr.first.as_ref().map_or(1, |f| f.len());
    match (&pr.first, pr.done.last()) {
        (Some(first), Some(last)) if pr.count >= 2 && one_line => {
            let mut parts = vec![Span::styled(
                format!("RMS/{:.2}s #1→#{} ", pr.period_s(), pr.count),
                t.faint(),
            )];
            for (k, f) in first.iter() {
                let l = last.get(k).map_or(f64::NAN, |v| v[j]);
                let gain = if l > 0.0 { f[j] / l } else { f64::NAN };
                parts.push(legend(view, k, k.short().into()));
                parts.push(Span::raw(format!(
                    " {}→{} ({}) ",
                    rms(f[j]),
                    rms(l),
                    if gain.is_finite() {
                        crate::fmt::ratio(gain)
                    } else {
                        "n/a".into()
                    }
                )));
            }
            lines.push(super::fit::fit(parts, width, t.faint()));
        }
        (Some(first), Some(last)) if pr.count >= 2 => {
            for (k, f) in first.iter() {
                let l = last.get(k).map_or(f64::NAN, |v| v[j]);
                let f = f[j];
                let gain = if l > 0.0 { f / l } else { f64::NAN };
                let parts = vec![
                    Span::styled(format!("RMS/{:.2}s ", pr.period_s()), t.faint()),
                    legend(view, k, k.short().into()),
                    Span::raw(format!(" #1 {} → #{} {}", rms(f), pr.count, rms(l))),
                    Span::styled(
                        if gain.is_finite() {
                            format!(" ({} lower)", crate::fmt::ratio(gain))
                        } else {
                            " (n/a)".into()
                        },
                        t.strong(),
                    ),
                ];
                lines.push(super::fit::fit(parts, width, t.faint()));
            }
        }
        _ => {
            // The longest wording that fits, never one cut at the border.
            let (p, jj) = (pr.period_s(), j + 1);
            let say = [
                format!(
                    "RMS e per {p:.2} s period j{jj}: first against latest from the second period"
                ),
                format!("RMS e per {p:.2} s period j{jj}: first vs latest, from period 2"),
                format!("RMS e per {p:.2} s period: from period 2"),
                format!("RMS/{p:.2}s: from period 2"),
            ];
            let s = say.iter().find(|s| s.width() <= width).unwrap_or(&say[3]);
            lines.push(super::fit::fit(
                vec![Span::styled(s.clone(), t.faint())],
                width,
                t.faint(),
            ));
        }
    }
    Paragraph::new(fit::fit_lines(lines, area.height as usize, t.faint())).render(area, buf);
}

fn curves(bufs: &mut Vec<Vec<(f64, f64)>>, net: &Fnn, i: usize, lo: f64, hi: f64, n: usize) {
    if bufs.len() < net.p {
        bufs.resize_with(net.p, || Vec::with_capacity(CURVE_POINTS));
    }
    for (k, b) in bufs.iter_mut().enumerate().take(net.p) {
        b.clear();
        for s in 0..n {
            let x = lo + (hi - lo) * s as f64 / (n - 1).max(1) as f64;
            let y = net.membership(i, k, x);
            if y.is_finite() {
                b.push((x, y));
            }
        }
    }
}

/// The cursor's line on a chart with y in `y`, when the cursor is on and in the plot window.
fn cursor_line(view: &View, y: (f64, f64)) -> Option<[(f64, f64); 2]> {
    let k = view.app.view.cursor?;
    let t = k as f64 * view.app.lab().scenario().sim.dt_s;
    let (t0, t1) = view.window;
    (t0..=t1).contains(&t).then_some([(t, y.0), (t, y.1)])
}

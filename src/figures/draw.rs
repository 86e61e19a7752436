//! Drawing helpers shared by the figures: layout and font sizes, series styles, a dashed path
//! element with any dash pattern, the header (title, subtitle, legend), tick formatting, axis
//! ranges and a diverging colour map.

use plotters::backend::DrawingBackend;
use plotters::coord::Shift;
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters_backend::{BackendCoord, DrawingErrorKind};

use crate::sim::ControllerKind;
use crate::sim::controller::MarkerShape;

/// Every drawing call returns this; the message is plotters' own.
pub(super) type DrawResult<T = ()> = Result<T, String>;

/// Turns plotters' error into the message kept in [`super::FigureError::Draw`].
pub(super) trait OrMsg<T> {
    fn msg(self) -> DrawResult<T>;
}

impl<T, E: std::error::Error + Send + Sync> OrMsg<T> for Result<T, DrawingAreaErrorKind<E>> {
    fn msg(self) -> DrawResult<T> {
        self.map_err(|e| e.to_string())
    }
}

/// Font sizes and strip heights for one figure size (everything scales with the smaller of
/// width/1200 and height/800).
#[derive(Clone, Copy, Debug)]
pub(super) struct Layout {
    pub s: f64,
    /// Drawing into a bitmap: thick lines are stroked segment by segment (plotters' bitmap
    /// backend fills a thick polyline as one mitred polygon, which throws spikes at every sharp
    /// turn of a dense trace).
    pub bitmap: bool,
}

impl Layout {
    pub fn new((w, h): (u32, u32), bitmap: bool) -> Self {
        let s = (w as f64 / 1200.0).min(h as f64 / 800.0).clamp(0.6, 3.0);
        Layout { s, bitmap }
    }
    pub fn px(&self, v: f64) -> u32 {
        (v * self.s).round().max(1.0) as u32
    }
    pub fn title_h(&self) -> u32 {
        self.px(36.0)
    }
    pub fn subtitle_h(&self) -> u32 {
        self.px(24.0)
    }
    pub fn legend_h(&self) -> u32 {
        self.px(32.0)
    }
    /// Title, subtitle and legend rows.
    pub fn header(&self) -> u32 {
        self.title_h() + self.subtitle_h() + self.legend_h() + self.px(6.0)
    }
    pub fn title_font(&self) -> f64 {
        25.0 * self.s
    }
    pub fn subtitle_font(&self) -> f64 {
        17.0 * self.s
    }
    pub fn caption_font(&self) -> f64 {
        18.0 * self.s
    }
    pub fn desc_font(&self) -> f64 {
        16.0 * self.s
    }
    pub fn tick_font(&self) -> f64 {
        14.0 * self.s
    }
    pub fn legend_font(&self) -> f64 {
        16.0 * self.s
    }
    pub fn line_w(&self) -> u32 {
        self.px(2.0)
    }
}

/// The font of every text, in plotters' units.
pub(super) fn font(size: f64) -> TextStyle<'static> {
    ("sans-serif", size).into_font().color(&BLACK)
}

pub(super) fn rgb(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// Colour and dash pattern of one series. The dash is on/off lengths in px at scale 1; empty is
/// solid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct SeriesStyle {
    pub rgb: [u8; 3],
    pub dash: &'static [u32],
}

pub(super) const SOLID: &[u32] = &[];
pub(super) const DASHED: &[u32] = &[12, 6];
pub(super) const DASH_DOT: &[u32] = &[12, 5, 3, 5];
pub(super) const SHORT_DASH: &[u32] = &[6, 5];

/// The style of the controller with machine key `key`: the registry's figure colour and dash
/// ([`ControllerKind::style`]: Okabe–Ito colours that differ in hue and in grey level, each
/// with a dash of its own); dark grey and dash-dot for a key the registry does not know.
pub(super) fn controller_style(key: &str) -> SeriesStyle {
    match ControllerKind::from_key(key) {
        Some(k) => SeriesStyle {
            rgb: k.style().figure,
            dash: k.style().dash,
        },
        None => SeriesStyle {
            rgb: [0x44, 0x44, 0x44],
            dash: DASH_DOT,
        },
    }
}

/// The marker shape of the controller with machine key `key` (the registry's; a circle for a
/// key it does not know).
pub(super) fn marker_shape(key: &str) -> MarkerShape {
    ControllerKind::from_key(key).map_or(MarkerShape::Circle, |k| k.style().marker)
}

/// A polyline in data coordinates drawn with any dash pattern (plotters' own dashed series has
/// one dash length only). The pattern is walked along the path in pixels, so dashes keep their
/// length whatever the data density.
pub(super) struct DashPath {
    pub points: Vec<(f64, f64)>,
    pub dash: Vec<f64>,
    pub style: ShapeStyle,
    pub bitmap: bool,
}

impl DashPath {
    pub fn new(points: Vec<(f64, f64)>, st: SeriesStyle, width: u32, l: &Layout) -> Self {
        DashPath {
            points,
            dash: st.dash.iter().map(|&d| (d as f64 * l.s).max(1.0)).collect(),
            style: rgb(st.rgb).stroke_width(width),
            bitmap: l.bitmap,
        }
    }
}

/// Strokes a polyline: as one path, or (bitmap, thick) segment by segment with a square brush.
fn stroke<DB: DrawingBackend>(
    backend: &mut DB,
    pts: &[BackendCoord],
    style: &ShapeStyle,
    bitmap: bool,
) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
    if pts.len() < 2 {
        return Ok(());
    }
    let w = style.stroke_width;
    if !bitmap || w <= 1 {
        return backend.draw_path(pts.iter().copied(), style);
    }
    let thin = ShapeStyle {
        stroke_width: 1,
        ..*style
    };
    // A square brush of w × w one-pixel lines: no joins to mitre, no gaps at sharp turns.
    let lo = -((w as i32 - 1) / 2);
    let hi = w as i32 / 2;
    for s in pts.windows(2) {
        let (a, b) = (s[0], s[1]);
        for ox in lo..=hi {
            for oy in lo..=hi {
                backend.draw_line((a.0 + ox, a.1 + oy), (b.0 + ox, b.1 + oy), &thin)?;
            }
        }
    }
    Ok(())
}

impl<'b> PointCollection<'b, (f64, f64)> for &'b DashPath {
    type Point = &'b (f64, f64);
    type IntoIter = std::slice::Iter<'b, (f64, f64)>;
    fn point_iter(self) -> Self::IntoIter {
        self.points.iter()
    }
}

impl<DB: DrawingBackend> Drawable<DB> for DashPath {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        mut points: I,
        backend: &mut DB,
        _: (u32, u32),
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        if self.dash.is_empty() {
            let pts: Vec<BackendCoord> = points.collect();
            return stroke(backend, &pts, &self.style, self.bitmap);
        }
        let Some(first) = points.next() else {
            return Ok(());
        };
        let f = |p: BackendCoord| (p.0 as f64, p.1 as f64);
        let i = |p: (f64, f64)| (p.0.round() as i32, p.1.round() as i32);
        let mut prev = f(first);
        let mut seg = 0usize;
        let mut left = self.dash[0];
        let mut queue: Vec<BackendCoord> = vec![first];
        for p in points {
            let end = f(p);
            let mut start = prev;
            loop {
                let d = (end.0 - start.0).hypot(end.1 - start.1);
                if d <= left {
                    left -= d;
                    if seg.is_multiple_of(2) {
                        queue.push(p);
                    }
                    break;
                }
                let t = left / d;
                let mid = (
                    start.0 + (end.0 - start.0) * t,
                    start.1 + (end.1 - start.1) * t,
                );
                if seg.is_multiple_of(2) {
                    queue.push(i(mid));
                    stroke(backend, &queue, &self.style, self.bitmap)?;
                    queue.clear();
                } else {
                    queue.clear();
                    queue.push(i(mid));
                }
                seg = (seg + 1) % self.dash.len();
                left = self.dash[seg];
                start = mid;
            }
            prev = end;
        }
        if seg.is_multiple_of(2) {
            stroke(backend, &queue, &self.style, self.bitmap)?;
        }
        Ok(())
    }
}

/// `text` at `size`, or smaller (down to 70 %), or cut with an ellipsis, so it fits `width` px
/// with a margin on each side.
pub(super) fn fit_text<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    size: f64,
    width: u32,
) -> (String, f64) {
    let room = width.saturating_sub(24) as f64;
    let w = |t: &str, s: f64| {
        area.estimate_text_size(t, &font(s))
            .map(|(w, _)| w as f64)
            .unwrap_or(0.0)
    };
    let full = w(text, size);
    if full <= room {
        return (text.to_string(), size);
    }
    let s = (size * room / full).max(0.7 * size);
    if w(text, s) <= room {
        return (text.to_string(), s);
    }
    let chars: Vec<char> = text.chars().collect();
    for n in (1..chars.len()).rev() {
        let t: String = chars[..n].iter().collect::<String>() + "…";
        if w(&t, s) <= room {
            return (t, s);
        }
    }
    (String::new(), s)
}

/// What a legend entry shows beside its label.
#[derive(Clone, Copy, Debug)]
pub(super) enum Swatch {
    /// A line sample.
    Line(SeriesStyle, u32),
    /// A filled box.
    Box([u8; 3]),
    /// A line sample with a marker in its middle.
    LineMarker(SeriesStyle, u32, MarkerShape),
}

/// One legend entry.
#[derive(Clone, Debug)]
pub(super) struct LegendEntry {
    pub swatch: Swatch,
    pub label: String,
}

/// Draws the title, the subtitle and a one-row legend (wrapped onto a second line within the
/// legend strip if it must), and returns the area below.
pub(super) fn header<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    l: &Layout,
    title: &str,
    subtitle: &str,
    legend: &[LegendEntry],
) -> DrawResult<DrawingArea<DB, Shift>> {
    draw_titles(root, l, title, subtitle)?;
    draw_legend(root, l, legend, l.title_h() + l.subtitle_h() + l.px(2.0))?;
    let (_, below) = root.split_vertically(l.header());
    Ok(below)
}

/// The header of a figure drawn for print: the title and subtitle, then the legend at its full
/// font size in as many rows as it needs (22 px each at scale 1); the area below it.
pub(super) fn print_header<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    l: &Layout,
    title: &str,
    subtitle: &str,
    legend: &[LegendEntry],
) -> DrawResult<DrawingArea<DB, Shift>> {
    draw_titles(root, l, title, subtitle)?;
    let (w, _) = root.dim_in_pixel();
    let sp = LegendSpacing::new(l);
    let size = l.legend_font();
    let lf = font(size);
    let widths: Vec<i32> = legend
        .iter()
        .map(|e| {
            let (tw, _) = root.estimate_text_size(&e.label, &lf).unwrap_or((0, 0));
            sp.swatch + sp.gap + tw as i32
        })
        .collect();
    let rows = legend_rows(&widths, sp.pad, w as i32 - 2 * sp.pad);
    let row_h = l.px(22.0) as i32;
    let top = l.title_h() + l.subtitle_h() + l.px(2.0);
    let lf = lf.pos(Pos::new(HPos::Left, VPos::Center));
    for (r, row) in rows.iter().enumerate() {
        let total: i32 =
            row.iter().map(|&k| widths[k]).sum::<i32>() + sp.pad * (row.len() as i32 - 1);
        let mut x = (w as i32 - total) / 2;
        let y = top as i32 + r as i32 * row_h + row_h / 2;
        for &k in row {
            draw_swatch(root, l, legend[k].swatch, (x, y), sp.swatch, row_h)?;
            root.draw_text(&legend[k].label, &lf, (x + sp.swatch + sp.gap, y))
                .msg()?;
            x += widths[k] + sp.pad;
        }
    }
    let below_px = top + (rows.len() as i32 * row_h) as u32 + l.px(6.0);
    let (_, below) = root.split_vertically(below_px);
    Ok(below)
}

/// The title and subtitle rows, each fitted to the width.
fn draw_titles<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    l: &Layout,
    title: &str,
    subtitle: &str,
) -> DrawResult {
    let (w, _) = root.dim_in_pixel();
    let cx = (w / 2) as i32;
    let (title, size) = fit_text(root, title, l.title_font(), w);
    let tf = font(size).pos(Pos::new(HPos::Center, VPos::Center));
    root.draw_text(&title, &tf, (cx, (l.title_h() / 2 + l.px(4.0)) as i32))
        .msg()?;
    let (subtitle, size) = fit_text(root, subtitle, l.subtitle_font(), w);
    let sf = font(size)
        .color(&RGBColor(0x44, 0x44, 0x44))
        .pos(Pos::new(HPos::Center, VPos::Center));
    root.draw_text(
        &subtitle,
        &sf,
        (cx, (l.title_h() + l.subtitle_h() / 2 + l.px(2.0)) as i32),
    )
    .msg()
}

/// The spacing of legend entries (px).
#[derive(Clone, Copy, Debug)]
struct LegendSpacing {
    /// The swatch's width.
    swatch: i32,
    /// Between the swatch and its label.
    gap: i32,
    /// Between entries, and at each end of a row.
    pad: i32,
}

impl LegendSpacing {
    /// The spacing at the layout's scale.
    fn new(l: &Layout) -> Self {
        LegendSpacing {
            swatch: l.px(40.0) as i32,
            gap: l.px(8.0) as i32,
            pad: l.px(26.0) as i32,
        }
    }
}

/// Draws the legend's entries centred in rows from `top` down (one row if they fit).
fn draw_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    l: &Layout,
    entries: &[LegendEntry],
    top: u32,
) -> DrawResult {
    if entries.is_empty() {
        return Ok(());
    }
    let (w, _) = root.dim_in_pixel();
    let sp = LegendSpacing::new(l);
    let (size, widths) = legend_font(root, l, entries, sp, w);
    let lf = font(size).pos(Pos::new(HPos::Left, VPos::Center));
    let rows = legend_rows(&widths, sp.pad, w as i32 - 2 * sp.pad);
    let row_h = if rows.len() > 1 {
        l.legend_h() as i32 / rows.len() as i32
    } else {
        l.legend_h() as i32
    };
    for (r, row) in rows.iter().enumerate() {
        let total: i32 =
            row.iter().map(|&k| widths[k]).sum::<i32>() + sp.pad * (row.len() as i32 - 1);
        let mut x = (w as i32 - total) / 2;
        let y = top as i32 + r as i32 * row_h + row_h / 2;
        for &k in row {
            let e = &entries[k];
            draw_swatch(root, l, e.swatch, (x, y), sp.swatch, row_h)?;
            root.draw_text(&e.label, &lf, (x + sp.swatch + sp.gap, y))
                .msg()?;
            x += widths[k] + sp.pad;
        }
    }
    Ok(())
}

/// The legend's font size and each entry's width (px, swatch and label): the normal size, or
/// smaller (down to 75 % of it) so that the entries fit one row of the width `w`.
fn legend_font<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    l: &Layout,
    entries: &[LegendEntry],
    sp: LegendSpacing,
    w: u32,
) -> (f64, Vec<i32>) {
    let measure = |size: f64| -> Vec<i32> {
        let f = font(size);
        entries
            .iter()
            .map(|e| {
                let (tw, _) = root.estimate_text_size(&e.label, &f).unwrap_or((0, 0));
                sp.swatch + sp.gap + tw as i32
            })
            .collect()
    };
    let size = l.legend_font();
    let widths = measure(size);
    let total = widths.iter().sum::<i32>() + sp.pad * (widths.len() as i32 - 1);
    let room = w as i32 - 2 * sp.pad;
    if total <= room {
        return (size, widths);
    }
    let shrunk = (size * room as f64 / total as f64).max(0.75 * size);
    (shrunk, measure(shrunk))
}

/// The entries (by index) in greedy rows of at most `room` px, `pad` px apart; each row holds
/// at least one.
fn legend_rows(widths: &[i32], pad: i32, room: i32) -> Vec<Vec<usize>> {
    let mut rows: Vec<Vec<usize>> = vec![];
    let mut used = 0;
    for (k, &ew) in widths.iter().enumerate() {
        match rows.last_mut() {
            Some(row) if used + ew + pad <= room => {
                row.push(k);
                used += ew + pad;
            }
            _ => {
                rows.push(vec![k]);
                used = ew;
            }
        }
    }
    rows
}

/// An entry's swatch, `sw` px wide from `x`, on the centre line `y` of a legend row `row_h` px
/// high.
fn draw_swatch<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    l: &Layout,
    swatch: Swatch,
    (x, y): (i32, i32),
    sw: i32,
    row_h: i32,
) -> DrawResult {
    match swatch {
        Swatch::Line(st, width) | Swatch::LineMarker(st, width, _) => {
            let d = DashPath::new(vec![], st, width, l);
            draw_dashed_pixels(root, &[(x, y), (x + sw, y)], &d)?;
            if let Swatch::LineMarker(_, _, shape) = swatch {
                let r = l.px(5.0) as i32;
                let pts: Vec<(i32, i32)> = marker_points(shape, r)
                    .into_iter()
                    .map(|(dx, dy)| (x + sw / 2 + dx, y + dy))
                    .collect();
                root.draw(&Polygon::new(pts, rgb(st.rgb).filled())).msg()?;
            }
        }
        Swatch::Box(c) => {
            let hh = (row_h / 3).max(3);
            root.draw(&Rectangle::new(
                [(x + sw / 4, y - hh), (x + sw * 3 / 4, y + hh)],
                rgb(c).filled(),
            ))
            .msg()?;
        }
    }
    Ok(())
}

/// The outline of marker `shape` of radius `r`, relative to its centre (px).
pub(super) fn marker_points(shape: MarkerShape, r: i32) -> Vec<(i32, i32)> {
    match shape {
        MarkerShape::Circle => (0..16)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 16.0;
                (
                    (r as f64 * a.cos()).round() as i32,
                    (r as f64 * a.sin()).round() as i32,
                )
            })
            .collect(),
        MarkerShape::Square => vec![(-r, -r), (r, -r), (r, r), (-r, r)],
        MarkerShape::Triangle => vec![(0, -r - 1), (r + 1, r), (-r - 1, r)],
        MarkerShape::Diamond => vec![(0, -r - 1), (r + 1, 0), (0, r + 1), (-r - 1, 0)],
        MarkerShape::TriangleDown => vec![(0, r + 1), (r + 1, -r), (-r - 1, -r)],
    }
}

/// A dashed polyline in pixel coordinates of `area`, with the pattern of `d`.
pub(super) fn draw_dashed_pixels<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    path: &[(i32, i32)],
    d: &DashPath,
) -> DrawResult {
    let e = DashPath {
        points: path.iter().map(|&(x, y)| (x as f64, y as f64)).collect(),
        dash: d.dash.clone(),
        style: d.style,
        bitmap: d.bitmap,
    };
    area.draw(&PixelPath(e)).msg()
}

/// A [`DashPath`] whose points are already pixels of a `Shift` area.
struct PixelPath(DashPath);

impl<'b> PointCollection<'b, (i32, i32)> for &'b PixelPath {
    type Point = (i32, i32);
    type IntoIter = std::iter::Map<std::slice::Iter<'b, (f64, f64)>, fn(&(f64, f64)) -> (i32, i32)>;
    fn point_iter(self) -> Self::IntoIter {
        self.0
            .points
            .iter()
            .map((|p| (p.0 as i32, p.1 as i32)) as fn(&(f64, f64)) -> (i32, i32))
    }
}

impl<DB: DrawingBackend> Drawable<DB> for PixelPath {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        points: I,
        backend: &mut DB,
        dim: (u32, u32),
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        self.0.draw(points, backend, dim)
    }
}

/// True for a finite number above zero.
pub(super) fn positive(v: f64) -> bool {
    v.is_finite() && v > 0.0
}

/// The smallest "nice" tick step (1, 2 or 5 × 10^k) that gives at most `max` ticks on [lo, hi].
pub(super) fn tick_step(lo: f64, hi: f64, max: usize) -> f64 {
    let span = (hi - lo).abs();
    if !positive(span) {
        return 1.0;
    }
    let count = |step: f64| (span / step + 1e-9).floor() as usize + 1;
    let mut e = span.log10().ceil() as i32;
    let mut best = 10f64.powi(e);
    loop {
        let mut smaller = false;
        for m in [5.0, 2.0, 1.0] {
            let step = m * 10f64.powi(e - 1);
            if count(step) <= max.max(2) {
                best = step;
                smaller = true;
            } else {
                return best;
            }
        }
        if !smaller || e < -300 {
            return best;
        }
        e -= 1;
    }
}

/// Decimals that show ticks `step` apart exactly.
pub(super) fn decimals_for(step: f64) -> usize {
    if !positive(step) {
        return 0;
    }
    let d = (-step.log10() - 1e-9).ceil();
    d.clamp(0.0, 9.0) as usize
}

/// The range of the finite values, padded by `pad` of its span on each side; a flat or empty
/// range is widened so the axis is never degenerate.
pub(super) fn padded_range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span <= f64::EPSILON * hi.abs().max(lo.abs()).max(1e-300) {
        let d = if hi.abs() > 0.0 { hi.abs() * 0.1 } else { 1.0 };
        return (lo - d, hi + d);
    }
    (lo - pad * span, hi + pad * span)
}

/// A data scaling for an axis so its labels stay short: values are multiplied by 10^k (k a
/// multiple of 3, or any k for small values) and the unit says so, e.g. `10⁻³ rad`.
#[derive(Clone, Debug)]
pub(super) struct PowerScale {
    pub factor: f64,
    pub unit: String,
}

impl PowerScale {
    pub fn for_max(max_abs: f64, unit: &str) -> PowerScale {
        if !positive(max_abs) || (0.01..1e4).contains(&max_abs) {
            return PowerScale {
                factor: 1.0,
                unit: unit.to_string(),
            };
        }
        let k = max_abs.log10().floor() as i32;
        PowerScale {
            factor: 10f64.powi(-k),
            unit: if unit.is_empty() {
                format!("×10{}", crate::fmt::superscript(k))
            } else {
                format!("10{} {unit}", crate::fmt::superscript(k))
            },
        }
    }
}

/// A diverging colour map on [−1, 1]: blue, white, red (after ColorBrewer's RdBu).
pub(super) fn diverging(x: f64) -> [u8; 3] {
    const STOPS: [(f64, [f64; 3]); 7] = [
        (-1.0, [0x05 as f64, 0x30 as f64, 0x61 as f64]),
        (-0.66, [0x21 as f64, 0x66 as f64, 0xac as f64]),
        (-0.33, [0x92 as f64, 0xc5 as f64, 0xde as f64]),
        (0.0, [0xf7 as f64, 0xf7 as f64, 0xf7 as f64]),
        (0.33, [0xf4 as f64, 0xa5 as f64, 0x82 as f64]),
        (0.66, [0xb2 as f64, 0x18 as f64, 0x2b as f64]),
        (1.0, [0x67 as f64, 0x00 as f64, 0x1f as f64]),
    ];
    let x = if x.is_finite() {
        x.clamp(-1.0, 1.0)
    } else {
        0.0
    };
    for w in STOPS.windows(2) {
        let ((a, ca), (b, cb)) = (w[0], w[1]);
        if x <= b {
            let t = (x - a) / (b - a);
            let mix = |k: usize| (ca[k] + (cb[k] - ca[k]) * t).round() as u8;
            return [mix(0), mix(1), mix(2)];
        }
    }
    [0x67, 0x00, 0x1f]
}

/// Black or white, whichever reads on `bg`.
pub(super) fn text_on(bg: [u8; 3]) -> RGBColor {
    let y = 0.299 * bg[0] as f64 + 0.587 * bg[1] as f64 + 0.114 * bg[2] as f64;
    if y < 120.0 { WHITE } else { BLACK }
}

/// The part of the segment a→b inside the box (Liang–Barsky), if any.
pub(super) fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    for (p, q) in [
        (-dx, a.0 - x0),
        (dx, x1 - a.0),
        (-dy, a.1 - y0),
        (dy, y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
            if t0 > t1 {
                return None;
            }
        }
    }
    Some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

/// The polyline cut to the box: the visible runs, each a polyline of its own.
pub(super) fn clip_polyline(
    pts: &[(f64, f64)],
    xr: (f64, f64),
    yr: (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = vec![];
    let mut cur: Vec<(f64, f64)> = vec![];
    for w in pts.windows(2) {
        match clip_segment(w[0], w[1], xr, yr) {
            Some((a, b)) => {
                if cur.last() != Some(&a) {
                    if cur.len() > 1 {
                        runs.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                    cur.push(a);
                }
                cur.push(b);
            }
            None => {
                if cur.len() > 1 {
                    runs.push(std::mem::take(&mut cur));
                }
                cur.clear();
            }
        }
    }
    if cur.len() > 1 {
        runs.push(cur);
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_and_numbers() {
        assert_eq!(tick_step(0.0, 30.0, 10), 5.0);
        assert_eq!(tick_step(-0.3, 0.3, 7), 0.1);
        assert_eq!(tick_step(-0.8, 0.8, 8), 0.5);
        assert_eq!(tick_step(0.0, 0.18, 8), 0.05);
        assert_eq!(tick_step(0.0, 1.0, 12), 0.1);
        assert_eq!(crate::fmt::typeset_short(0.004, 3), "0.004");
        assert_eq!(crate::fmt::typeset_short(45.0, 3), "45");
        assert_eq!(crate::fmt::typeset_short(1e9, 3), "1×10⁹");
        assert_eq!(crate::fmt::typeset_short(0.001, 3), "0.001");
        assert_eq!(decimals_for(0.1), 1);
        assert_eq!(decimals_for(5.0), 0);
        assert_eq!(decimals_for(1.0), 0);
        assert_eq!(decimals_for(0.2), 1);
        assert_eq!(decimals_for(0.001), 3);
        assert_eq!(decimals_for(0.05), 2);
        assert_eq!(crate::fmt::typeset_fixed(-0.25, 2), "−0.25");
        assert_eq!(crate::fmt::typeset_fixed(-0.0001, 2), "0.00");
        assert_eq!(crate::fmt::typeset_sig(0.000123, 3), "1.23×10⁻⁴");
        assert_eq!(crate::fmt::typeset_sig(12.345, 3), "12.3");
        assert_eq!(crate::fmt::decade(1e-4), "10⁻⁴");
        assert_eq!(crate::fmt::decade(3e-4), "");
        assert_eq!(crate::fmt::superscript(12), "¹²");
    }

    #[test]
    fn legend_rows_fill_greedily() {
        assert_eq!(legend_rows(&[50, 50, 50], 10, 200), vec![vec![0, 1, 2]]);
        assert_eq!(
            legend_rows(&[50, 50, 50], 10, 169),
            vec![vec![0, 1], vec![2]]
        );
        // An entry wider than the room still gets a row of its own.
        assert_eq!(legend_rows(&[300, 20], 10, 100), vec![vec![0], vec![1]]);
    }

    #[test]
    fn scales_name_the_power() {
        let s = PowerScale::for_max(0.0042, "rad");
        assert_eq!(s.unit, "10⁻³ rad");
        assert!((s.factor - 1e3).abs() < 1e-9);
        assert_eq!(PowerScale::for_max(0.3, "rad").factor, 1.0);
    }

    #[test]
    fn clipping_keeps_the_inside() {
        let r = clip_polyline(
            &[(-2.0, 0.0), (0.0, 0.0), (2.0, 0.0), (2.0, 5.0), (0.0, 0.5)],
            (-1.0, 1.0),
            (-1.0, 1.0),
        );
        assert_eq!(r.len(), 2);
        assert_eq!(r[0], vec![(-1.0, 0.0), (0.0, 0.0), (1.0, 0.0)]);
        assert!((r[1][1].0 - 0.0).abs() < 1e-12 && (r[1][1].1 - 0.5).abs() < 1e-12);
    }

    #[test]
    fn diverging_map_ends_and_centre() {
        assert_eq!(diverging(0.0), [0xf7, 0xf7, 0xf7]);
        assert_eq!(diverging(-1.0), [0x05, 0x30, 0x61]);
        assert_eq!(diverging(7.0), [0x67, 0x00, 0x1f]);
    }
}

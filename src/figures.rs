//! Figures of a run, rendered with plotters into SVG and PNG bytes (no file I/O: the caller
//! writes them).
//!
//! The input is [`FigureData`], plain decimated data that does not depend on the
//! [`Lab`](crate::sim::Lab): [`FigureData::from_lab_run`] is the one place that runs a scenario
//! and fills it. [`render`] turns it into one file per figure:
//!
//! | file | what | paper |
//! |---|---|---|
//! | `<stem>-positions` | desired and actual q per joint, every controller | – |
//! | `<stem>-error` | tracking error e = qd − q per joint | Figs. 5–8 (case 1), 9–12 (case 2) |
//! | `<stem>-error-log` | \|e\| on a log axis | the same data |
//! | `<stem>-torque` | applied torque, ±τmax and the clamped steps | – |
//! | `<stem>-learning` | RMS e per whole trajectory period, log axis | – |
//! | `<stem>-surface` | fuzzy rule surface τf(em, ėm) with the run's operating points | Table 1 |
//! | `<stem>-fnn-memberships` | FNN memberships, initial and final, zoomed to the inputs visited, the whole range beside | Fig. 4 (the network) |
//! | `<stem>-fnn-weights` | FNN rule weights w (p × p) at the end | Fig. 4 |
//! | `<stem>-fnn-output` | τfn over time | – |
//!
//! The last four need fuzzy + FNN data ([`FigureData::fnn`]) and are left out without it.
//!
//! The paper's figure set ([`PaperSet`], the presets of one of its cases run alike) is drawn by
//! [`render_paper`]: per controller and joint, `paper-<case1|case2>-<controller>-joint<n>`, the
//! position q with qd above the tracking error e, every preset of the case overlaid, as the
//! paper's Figs. 5–12 show one controller and one joint each; drawn for print (text scaled to
//! the width: ≥ 9 pt tick labels at 85 mm wide).
//!
//! A sweep ([`SweepData`], filled from a sweep CSV by the command line) is drawn by
//! [`render_sweep`]: a robustness map per controller (and computed torque over fuzzy + FNN)
//! for a grid, `<stem>-map-<controller>` and `<stem>-map-ratio`, or the Monte Carlo
//! distribution, `<stem>-distribution`, for a sweep without `--vary`.
//!
//! Text is drawn with a font shipped in `assets/` (a subset of DejaVu Sans, licence beside it),
//! registered with plotters' `ab_glyph` backend: nothing reads system fonts. SVG files name the
//! generic family `sans-serif`.

mod adapter;
mod chart;
mod draw;
mod plots;
mod sweep;
mod tune;

use std::fmt;
use std::sync::OnceLock;

use plotters::style::FontStyle;

use crate::sim::fnn::Fnn;
use crate::sim::fuzzy::FuzzyParams;
pub use crate::sweep::table::MapCell;

pub use adapter::{MinMaxDecimator, RmsCurve};

/// The font every figure is drawn with (DejaVu Sans 2.37, subset; see `assets/README.md`).
pub const FONT_TTF: &[u8] = include_bytes!("../assets/DejaVuSans-subset.ttf");

/// The family name of [`FONT_TTF`], for SVG renderers that need to map `sans-serif` to it.
pub const FONT_FAMILY: &str = "DejaVu Sans";

/// The default figure size (px).
pub const DEFAULT_SIZE: (u32, u32) = (1200, 800);

/// The accepted figure widths (px).
pub const WIDTH_RANGE: std::ops::RangeInclusive<u32> = 480..=4000;

/// The accepted figure heights (px).
pub const HEIGHT_RANGE: std::ops::RangeInclusive<u32> = 360..=4000;

/// The points [`FigureData::from_lab_run`] keeps per series over the run (min–max decimation,
/// two per bucket); the opening twentieth adds about half as many again (see
/// [`MinMaxDecimator`]).
pub const POINTS_PER_SERIES: usize = 2000;

/// The most controllers one set of figures compares.
pub const MAX_CONTROLLERS: usize = crate::sim::ControllerKind::ALL.len();

/// A decimated time series: (t in s, value) in time order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    /// The points (s, unit of the quantity).
    pub points: Vec<(f64, f64)>,
}

/// One sample of the fuzzy controller's operating point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OpPoint {
    /// Time (s).
    pub t_s: f64,
    /// Modified error em (rad).
    pub em: f64,
    /// Its derivative ėm (rad/s).
    pub dem: f64,
}

/// Which of the paper's two cases a run reproduces: it says which paper figures correspond.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PaperCase {
    /// Case 1, payload (m2 ∈ {2, 3, 5, 7} kg): tracking errors in the paper's Figs. 5–8.
    Payload,
    /// Case 2, disturbance (b ∈ {50, 100, 150}): tracking errors in the paper's Figs. 9–12.
    Disturbance,
}

impl PaperCase {
    /// The paper's figure of the tracking error of `joint` (1 or 2) under the controller `key`
    /// (`computed_torque` or `fuzzy_fnn`; the paper shows no others).
    pub fn error_figure(self, key: &str, joint: usize) -> Option<u32> {
        let base = match self {
            PaperCase::Payload => 5,
            PaperCase::Disturbance => 9,
        };
        let offset = match key {
            "computed_torque" => 0,
            "fuzzy_fnn" => 2,
            _ => return None,
        };
        match joint {
            1 | 2 => Some(base + offset + joint as u32 - 1),
            _ => None,
        }
    }

    /// "case 1" or "case 2".
    pub fn name(self) -> &'static str {
        match self {
            PaperCase::Payload => "case 1",
            PaperCase::Disturbance => "case 2",
        }
    }
}

/// One controller's decimated run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ControllerData {
    /// Machine name (`fuzzy_fnn`, `computed_torque`, `fuzzy`, `pid`); picks the colour and dash.
    pub key: String,
    /// Human name for legends (`fuzzy + FNN`).
    pub label: String,
    /// Joint positions q (rad).
    pub q: [Trace; 2],
    /// Tracking errors e = qd − q (rad).
    pub e: [Trace; 2],
    /// Applied (clamped) torques (N·m).
    pub tau: [Trace; 2],
    /// Times of every step in which each joint's torque was clamped (s), not decimated.
    pub clamped_s: [Vec<f64>; 2],
    /// RMS of e over each trajectory period, computed at the full sample rate: (t at the period's
    /// end in s, RMS in rad). A trailing partial period counts when it covers half a period.
    pub rms_per_period: [Vec<(f64, f64)>; 2],
    /// When the run was stopped as diverged (s), if it was.
    pub diverged_at_s: Option<f64>,
}

/// What the fuzzy + FNN structure adds: its fuzzy controller and the two networks.
#[derive(Clone, Debug)]
pub struct FnnData {
    /// The fuzzy controller's parameters, for the rule surface.
    pub fuzzy: FuzzyParams,
    /// The operating points (em, ėm) per joint, decimated.
    pub operating: [Vec<OpPoint>; 2],
    /// τfn, the FNN output added to the reference, per joint (rad).
    pub tau_fn: [Trace; 2],
    /// The networks at t = 0, joint 1 and 2.
    pub initial: [Fnn; 2],
    /// The networks at the end of the run.
    pub last: [Fnn; 2],
}

/// Everything the figures show, independent of the simulation types that produced it.
#[derive(Clone, Debug)]
pub struct FigureData {
    /// The preset's human name (`Case 1, m2 = 3 kg`).
    pub preset_name: String,
    /// The preset's stem (`case1-m2-3`): file names start with it.
    pub stem: String,
    /// The paper's table for this case, when it tables it.
    pub paper_table: Option<u32>,
    /// The paper's case this run reproduces, when it is one of the paper's.
    pub paper_case: Option<PaperCase>,
    /// Sample time (s).
    pub dt_s: f64,
    /// Run length (s).
    pub duration_s: f64,
    /// Torque limit per joint (N·m).
    pub tau_max: f64,
    /// The trajectory's period ([`Trajectory::period_s`](crate::sim::trajectory::Trajectory::period_s), s).
    pub period_s: f64,
    /// The desired positions qd per joint (rad), shared by every controller.
    pub q_ref: [Trace; 2],
    /// The controllers compared, 1 to [`MAX_CONTROLLERS`], in legend order.
    pub controllers: Vec<ControllerData>,
    /// The fuzzy + FNN internals, when fuzzy + FNN is among the controllers.
    pub fnn: Option<FnnData>,
}

impl FigureData {
    /// The trajectory's period (s).
    pub fn period_s(&self) -> f64 {
        self.period_s
    }
}

/// Which files to make.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Format {
    /// SVG only.
    #[default]
    Svg,
    /// PNG only.
    Png,
    /// Both, SVG first.
    Both,
}

/// Rendering options.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FigureOptions {
    /// File formats.
    pub format: Format,
    /// Width and height (px), within [`WIDTH_RANGE`] × [`HEIGHT_RANGE`].
    pub size: (u32, u32),
}

impl Default for FigureOptions {
    fn default() -> Self {
        FigureOptions {
            format: Format::Svg,
            size: DEFAULT_SIZE,
        }
    }
}

/// Why figures could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FigureError {
    /// A size outside the accepted range, or one that does not parse.
    #[error(
        "figure size {given:?} is not valid: {why}; expected WxH with W in {}..={} and H in {}..={} (e.g. 1200x800)",
        WIDTH_RANGE.start(), WIDTH_RANGE.end(), HEIGHT_RANGE.start(), HEIGHT_RANGE.end()
    )]
    Size {
        /// What was given.
        given: String,
        /// What is wrong with it.
        why: String,
    },
    /// The data cannot be drawn (no controllers, too many, an empty stem).
    #[error("figure data is not valid: {0}")]
    Data(String),
    /// The shipped font could not be registered with plotters.
    #[error("the shipped font could not be loaded")]
    Font,
    /// plotters failed while drawing.
    #[error("drawing {figure} failed: {message}")]
    Draw {
        /// The figure's file name.
        figure: String,
        /// plotters' message.
        message: String,
    },
    /// PNG encoding failed.
    #[error("PNG encoding of {figure} failed: {message}")]
    Png {
        /// The figure's file name.
        figure: String,
        /// The encoder's message.
        message: String,
    },
}

/// Parses `WxH` (also `W×H`), e.g. `1200x800`, checking it against [`WIDTH_RANGE`] and
/// [`HEIGHT_RANGE`].
pub fn parse_size(text: &str) -> Result<(u32, u32), FigureError> {
    let bad = |why: &str| FigureError::Size {
        given: text.to_string(),
        why: why.to_string(),
    };
    let t = text.trim();
    let (w, h) = t
        .split_once(['x', 'X', '×'])
        .ok_or_else(|| bad("no 'x' between width and height"))?;
    let num = |s: &str, what: &str| {
        s.trim()
            .parse::<u32>()
            .map_err(|_| bad(&format!("{what} {:?} is not a whole number", s.trim())))
    };
    let size = (num(w, "width")?, num(h, "height")?);
    check_size(size).map_err(|why| bad(&why))?;
    Ok(size)
}

fn check_size((w, h): (u32, u32)) -> Result<(), String> {
    if !WIDTH_RANGE.contains(&w) {
        return Err(format!("width {w} is out of range"));
    }
    if !HEIGHT_RANGE.contains(&h) {
        return Err(format!("height {h} is out of range"));
    }
    Ok(())
}

/// The colour of a known controller key (`fuzzy_fnn`, `computed_torque`, `fuzzy`, `pid`), as
/// sRGB. These four (from the Okabe–Ito palette) differ in hue and in grey level, and each also
/// has its own line dash, so the figures read in greyscale too.
pub fn controller_colour(key: &str) -> Option<[u8; 3]> {
    crate::sim::ControllerKind::from_key(key).map(|k| k.style().figure)
}

/// The colour of the desired trajectory qd and of labels (black).
pub const REFERENCE_COLOUR: [u8; 3] = [0, 0, 0];

/// The colours of joint 1's and joint 2's operating-point trajectories over the rule surface.
pub const JOINT_PATH_COLOURS: [[u8; 3]; 2] = [[0, 0, 0], [0x1b, 0x78, 0x37]];

/// The colour of the initial memberships (grey), the final ones take fuzzy + FNN's colour.
pub const INITIAL_COLOUR: [u8; 3] = [0x88, 0x88, 0x88];

/// The height of the title and legend rows at the top of every figure of `size` (px); the
/// panels lie below it.
pub fn header_height(size: (u32, u32)) -> u32 {
    draw::Layout::new(size, false).header()
}

/// The file stem of every figure (`<stem>-<name>`), in the order [`render`] returns them, for
/// data with (`with_fnn`) or without fuzzy + FNN internals.
pub fn figure_names(with_fnn: bool) -> Vec<&'static str> {
    plots::FIGURES
        .iter()
        .filter(|f| with_fnn || !f.needs_fnn)
        .map(|f| f.name)
        .collect()
}

/// The file names [`render`] gives the figures of a preset with stem `stem`, for data with
/// (`with_fnn`) or without fuzzy + FNN internals, in its order: `<stem>-<figure>.svg` and/or
/// `.png`, the stem made safe for a file name. Callers check their targets with it before
/// running anything.
pub fn file_names(stem: &str, with_fnn: bool, format: Format) -> Vec<String> {
    let stem = safe_stem(stem);
    with_extensions(
        figure_names(with_fnn)
            .into_iter()
            .map(|name| format!("{stem}-{name}")),
        format,
    )
}

/// Renders every figure of `data`: (file name, bytes) pairs, `<stem>-<figure>.svg` and/or `.png`
/// in the order of [`figure_names`] (the names of [`file_names`]).
pub fn render(
    data: &FigureData,
    opts: &FigureOptions,
) -> Result<Vec<(String, Vec<u8>)>, FigureError> {
    checked_size(opts)?;
    validate(data)?;
    register_font()?;
    let stem = safe_stem(&data.stem);
    let mut out = Vec::new();
    for fig in plots::FIGURES
        .iter()
        .filter(|f| data.fnn.is_some() || !f.needs_fnn)
    {
        emit(
            &mut out,
            &format!("{stem}-{}", fig.name),
            (opts.format, opts.size),
            || plots::svg(fig, data, opts.size),
            || plots::bitmap(fig, data, opts.size),
        )?;
    }
    Ok(out)
}

/// One of the paper's cases for its figure set ([`render_paper`]): every preset of the case,
/// run with the same controllers, each with its legend label (`m2 = 3 kg (Table 2)`).
#[derive(Clone, Debug)]
pub struct PaperSet {
    /// Which case.
    pub case: PaperCase,
    /// (legend label, run) per preset of the case, in legend order; at least one, each with the
    /// controllers of the first in its order.
    pub runs: Vec<(String, FigureData)>,
}

impl PaperCase {
    /// `case1` or `case2`: the paper figures' file names' part.
    fn part(self) -> &'static str {
        match self {
            PaperCase::Payload => "case1",
            PaperCase::Disturbance => "case2",
        }
    }
}

/// (file stem, controller index, joint index) of every paper-layout figure of `case` with the
/// controllers `keys`, in order.
fn paper_stems(case: PaperCase, keys: &[&str]) -> Vec<(String, usize, usize)> {
    let mut out = Vec::new();
    for (k, key) in keys.iter().enumerate() {
        for j in 0..2 {
            let stem = format!("paper-{}-{}-joint{}", case.part(), safe_stem(key), j + 1);
            out.push((stem, k, j));
        }
    }
    out
}

impl PaperSet {
    /// (file stem, controller index, joint index) of every figure of the set, in order.
    fn figures(&self) -> Vec<(String, usize, usize)> {
        let keys: Vec<&str> = self.runs.first().map_or_else(Vec::new, |(_, d)| {
            d.controllers.iter().map(|c| c.key.as_str()).collect()
        });
        paper_stems(self.case, &keys)
    }
}

/// The file names [`render_paper`] gives the sets of `cases` run with the controllers `keys`,
/// in its order: `paper-<case1|case2>-<controller>-joint<1|2>.svg` and/or `.png`.
pub fn paper_file_names(cases: &[PaperCase], keys: &[&str], format: Format) -> Vec<String> {
    let stems = cases.iter().flat_map(|&c| paper_stems(c, keys));
    with_extensions(stems.map(|(stem, _, _)| stem), format)
}

/// The size of the paper-layout figures for options `opts`: its width, 1.3 × as tall.
pub fn paper_size(opts: &FigureOptions) -> (u32, u32) {
    (opts.size.0, plots::paper_height(opts.size.0))
}

/// Renders the paper's figure set: per case of `sets`, controller and joint, the position and
/// the tracking error of every preset of the case overlaid (named as [`paper_file_names`]). The figures
/// are `opts.size`'s width wide and 1.3 × as tall, their text scaled to the width so that every
/// tick label prints at 9 pt or more at 85 mm wide.
pub fn render_paper(
    sets: &[PaperSet],
    opts: &FigureOptions,
) -> Result<Vec<(String, Vec<u8>)>, FigureError> {
    checked_size(opts)?;
    for set in sets {
        let Some((_, first)) = set.runs.first() else {
            return Err(FigureError::Data("a paper case without presets".into()));
        };
        for (_, d) in &set.runs {
            validate(d)?;
            let same = d.controllers.len() == first.controllers.len()
                && d.controllers
                    .iter()
                    .zip(&first.controllers)
                    .all(|(a, b)| a.key == b.key);
            if !same {
                return Err(FigureError::Data(format!(
                    "{}: its controllers differ from {}'s",
                    d.stem, first.stem
                )));
            }
        }
    }
    register_font()?;
    let size = paper_size(opts);
    let mut out = Vec::new();
    for set in sets {
        for (stem, k, j) in set.figures() {
            emit(
                &mut out,
                &stem,
                (opts.format, size),
                || plots::paper_figure(set, (k, j), size.0, false),
                || plots::paper_figure(set, (k, j), size.0, true),
            )?;
        }
    }
    Ok(out)
}

/// A `--vary` axis of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepAxis {
    /// The key with its unit, `plant.m2 (kg)`.
    pub name: String,
    /// Its values, in order.
    pub values: Vec<f64>,
}

/// One robustness map: a quantity over the grid, per joint.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepMap {
    /// File-name part: a controller key, or `ratio`.
    pub key: String,
    /// What the cells show, `fuzzy + FNN msse`.
    pub what: String,
    /// The unit of the cells (`rad`, `×` for the ratio).
    pub unit: String,
    /// True for computed torque over fuzzy + FNN: cells below [`RATIO_CLAIM`] are outlined.
    pub ratio: bool,
    /// Per joint, the cells: `[joint][x][y]`, y from the bottom.
    pub cells: [Vec<Vec<MapCell>>; 2],
}

/// One controller's values over a Monte Carlo sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepDistribution {
    /// The controller's key (colour and dash).
    pub key: String,
    /// Its label.
    pub label: String,
    /// Per joint, the finite values, sorted.
    pub values: [Vec<f64>; 2],
    /// Runs in which it diverged.
    pub diverged: usize,
}

/// What a sweep shows.
#[derive(Clone, Debug, PartialEq)]
pub enum SweepShape {
    /// A grid over the first one or two `--vary` keys.
    Grid {
        /// The first `--vary` key (across).
        x: SweepAxis,
        /// The second (up), if any.
        y: Option<SweepAxis>,
        /// Runs that share a cell (more `--vary` keys, Monte Carlo samples); the cell shows the
        /// worst.
        runs_per_cell: u64,
        /// The maps, one per controller, then the ratio.
        maps: Vec<SweepMap>,
    },
    /// A Monte Carlo sweep without `--vary`: the distribution per controller.
    Distribution {
        /// The controllers.
        controllers: Vec<SweepDistribution>,
    },
}

/// A sweep, ready to draw.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepData {
    /// The CSV's file name (titles).
    pub name: String,
    /// Output file names start with it.
    pub stem: String,
    /// The sweep's preset.
    pub preset: String,
    /// What was drawn: `msse`.
    pub measure: String,
    /// Its unit.
    pub unit: String,
    /// Runs in the file.
    pub runs: usize,
    /// Runs of the whole study.
    pub runs_planned: u64,
    /// A line about how the runs were made (`--vary …`, `--dist …`).
    pub how: String,
    /// The grid or the distribution.
    pub shape: SweepShape,
}

/// In the ratio map, computed torque's msse over fuzzy + FNN's below this is outlined: the
/// paper's claim of a tenfold lead fails there.
pub const RATIO_CLAIM: f64 = 10.0;

/// The file names [`render_sweep`] gives `data`, in its order.
pub fn sweep_file_names(data: &SweepData, format: Format) -> Vec<String> {
    with_extensions(sweep_stems(data), format)
}

/// A sweep's figures' names without their extensions, in [`render_sweep`]'s order.
fn sweep_stems(data: &SweepData) -> Vec<String> {
    let stem = safe_stem(&data.stem);
    let parts: Vec<String> = match &data.shape {
        SweepShape::Grid { maps, .. } => maps.iter().map(|m| format!("map-{}", m.key)).collect(),
        SweepShape::Distribution { .. } => vec!["distribution".into()],
    };
    parts.into_iter().map(|p| format!("{stem}-{p}")).collect()
}

/// Renders the figures of a sweep: (file name, bytes) in the order of [`sweep_file_names`].
pub fn render_sweep(
    data: &SweepData,
    opts: &FigureOptions,
) -> Result<Vec<(String, Vec<u8>)>, FigureError> {
    checked_size(opts)?;
    if data.stem.trim().is_empty() {
        return Err(FigureError::Data("the sweep's stem is empty".into()));
    }
    match &data.shape {
        SweepShape::Grid { x, maps, .. } if x.values.is_empty() || maps.is_empty() => {
            return Err(FigureError::Data("the sweep has no cells to draw".into()));
        }
        SweepShape::Distribution { controllers } if controllers.is_empty() => {
            return Err(FigureError::Data(
                "the sweep has no controller to draw".into(),
            ));
        }
        _ => {}
    }
    register_font()?;
    let figures: Vec<sweep::SweepFigure> = match &data.shape {
        SweepShape::Grid { maps, .. } => (0..maps.len()).map(sweep::SweepFigure::Map).collect(),
        SweepShape::Distribution { .. } => vec![sweep::SweepFigure::Distribution],
    };
    let mut out = Vec::new();
    for (fig, stem) in figures.into_iter().zip(sweep_stems(data)) {
        emit(
            &mut out,
            &stem,
            (opts.format, opts.size),
            || sweep::svg(fig, data, opts.size),
            || sweep::bitmap(fig, data, opts.size),
        )?;
    }
    Ok(out)
}

/// A varied key of a tune.
#[derive(Clone, Debug, PartialEq)]
pub struct TuneKey {
    /// Its path (`fuzzy.ge`).
    pub path: String,
    /// Searched on a log scale.
    pub log: bool,
    /// Its range's lower end.
    pub lo: f64,
    /// Its range's upper end.
    pub hi: f64,
}

/// One evaluation of a tune.
#[derive(Clone, Debug, PartialEq)]
pub struct TunePoint {
    /// The objective, `None` when infeasible.
    pub objective: Option<f64>,
    /// The keys' values.
    pub values: Vec<f64>,
}

/// A tune's history, ready to draw.
#[derive(Clone, Debug, PartialEq)]
pub struct TuneData {
    /// The history's file name (titles).
    pub name: String,
    /// Output file names start with it.
    pub stem: String,
    /// The tune's preset.
    pub preset: String,
    /// The objective as given.
    pub objective: String,
    /// The method.
    pub method: String,
    /// The controller tuned.
    pub controller: String,
    /// The varied keys.
    pub keys: Vec<TuneKey>,
    /// The evaluations, in index order.
    pub points: Vec<TunePoint>,
}

/// The file names [`render_tune`] gives `data`, in its order.
pub fn tune_file_names(data: &TuneData, format: Format) -> Vec<String> {
    with_extensions(tune_stems(data), format)
}

/// A tune's figures' names without their extensions, in [`render_tune`]'s order.
fn tune_stems(data: &TuneData) -> [String; 2] {
    let stem = safe_stem(&data.stem);
    ["objective", "paths"].map(|p| format!("{stem}-{p}"))
}

/// Renders the figures of a tune: (file name, bytes) in the order of [`tune_file_names`].
pub fn render_tune(
    data: &TuneData,
    opts: &FigureOptions,
) -> Result<Vec<(String, Vec<u8>)>, FigureError> {
    checked_size(opts)?;
    if data.points.is_empty() || data.keys.is_empty() {
        return Err(FigureError::Data(
            "the tune has no evaluations to draw".into(),
        ));
    }
    if data
        .points
        .iter()
        .any(|p| p.values.len() != data.keys.len())
    {
        return Err(FigureError::Data(
            "a row's values do not match the keys".into(),
        ));
    }
    register_font()?;
    let mut out = Vec::new();
    let figures = [tune::TuneFigure::Objective, tune::TuneFigure::Paths];
    for (fig, stem) in figures.into_iter().zip(tune_stems(data)) {
        emit(
            &mut out,
            &stem,
            (opts.format, opts.size),
            || tune::svg(fig, data, opts.size),
            || tune::bitmap(fig, data, opts.size),
        )?;
    }
    Ok(out)
}

/// Renders one figure named `stem` as `format` asks, in `size`: `<stem>.svg` from `svg`,
/// `<stem>.png` encoded from the RGB pixels of `bitmap`, pushed to `out` in that order.
fn emit(
    out: &mut Vec<(String, Vec<u8>)>,
    stem: &str,
    (format, size): (Format, (u32, u32)),
    svg: impl FnOnce() -> Result<Vec<u8>, String>,
    bitmap: impl FnOnce() -> Result<Vec<u8>, String>,
) -> Result<(), FigureError> {
    if matches!(format, Format::Svg | Format::Both) {
        let name = format!("{stem}.svg");
        let bytes = svg().map_err(|m| draw_err(&name, m))?;
        out.push((name, bytes));
    }
    if matches!(format, Format::Png | Format::Both) {
        let name = format!("{stem}.png");
        let rgb = bitmap().map_err(|m| draw_err(&name, m))?;
        let bytes = encode_png(&rgb, size).map_err(|message| FigureError::Png {
            figure: name.clone(),
            message,
        })?;
        out.push((name, bytes));
    }
    Ok(())
}

/// `opts.size` checked against the allowed ranges.
fn checked_size(opts: &FigureOptions) -> Result<(), FigureError> {
    check_size(opts.size).map_err(|why| FigureError::Size {
        given: format!("{}x{}", opts.size.0, opts.size.1),
        why,
    })
}

/// Each of `stems` as the files `format` gives: `<stem>.svg` and/or `<stem>.png`, in order.
fn with_extensions(stems: impl IntoIterator<Item = String>, format: Format) -> Vec<String> {
    let mut out = Vec::new();
    for stem in stems {
        if matches!(format, Format::Svg | Format::Both) {
            out.push(format!("{stem}.svg"));
        }
        if matches!(format, Format::Png | Format::Both) {
            out.push(format!("{stem}.png"));
        }
    }
    out
}

fn draw_err(figure: &str, message: String) -> FigureError {
    FigureError::Draw {
        figure: figure.to_string(),
        message,
    }
}

fn validate(data: &FigureData) -> Result<(), FigureError> {
    let n = data.controllers.len();
    if n == 0 || n > MAX_CONTROLLERS {
        return Err(FigureError::Data(format!(
            "{n} controllers; 1 to {MAX_CONTROLLERS} can be compared"
        )));
    }
    if data.stem.trim().is_empty() {
        return Err(FigureError::Data("the preset stem is empty".into()));
    }
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !positive(data.duration_s) || !positive(data.dt_s) || !positive(data.period_s) {
        return Err(FigureError::Data(format!(
            "duration {} s, dt {} s and period {} s must be positive",
            data.duration_s, data.dt_s, data.period_s
        )));
    }
    if !positive(data.tau_max) {
        return Err(FigureError::Data(format!(
            "tau_max {} N·m must be positive",
            data.tau_max
        )));
    }
    Ok(())
}

/// The stem with anything but letters, digits, `.`, `_` and `-` replaced by `_`, so a file name
/// never leaves the folder it is written to.
fn safe_stem(stem: &str) -> String {
    let s: String = stem
        .trim()
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-') {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.starts_with('.') {
        format!("_{s}")
    } else {
        s
    }
}

fn register_font() -> Result<(), FigureError> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT_TTF).is_ok()
    });
    if ok { Ok(()) } else { Err(FigureError::Font) }
}

fn encode_png(rgb: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(rgb.len() / 8);
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        let mut writer = enc.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(rgb).map_err(|e| e.to_string())?;
        writer.finish().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Format::Svg => "svg",
            Format::Png => "png",
            Format::Both => "svg+png",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_name_the_range() {
        assert_eq!(parse_size("1200x800").unwrap(), (1200, 800));
        assert_eq!(parse_size(" 640 × 480 ").unwrap(), (640, 480));
        assert_eq!(parse_size("4000X4000").unwrap(), (4000, 4000));
        for bad in [
            "",
            "1200",
            "x800",
            "12ox800",
            "100x800",
            "1200x5000",
            "-5x10",
        ] {
            let msg = parse_size(bad).unwrap_err().to_string();
            assert!(
                msg.contains("480..=4000") && msg.contains("360..=4000"),
                "{msg}"
            );
        }
        assert!(
            parse_size("100x800")
                .unwrap_err()
                .to_string()
                .contains("width 100")
        );
    }

    #[test]
    fn stems_cannot_escape_the_folder() {
        assert_eq!(safe_stem("case1-m2-3"), "case1-m2-3");
        assert_eq!(safe_stem("../x/y"), "_.._x_y");
        assert_eq!(safe_stem("a b"), "a_b");
    }

    #[test]
    fn paper_figures_follow_the_captions() {
        // Figs. 5, 6: computed torque q1, q2 of case 1; 7, 8: proposed; 9–12 likewise for case 2.
        let c1 = PaperCase::Payload;
        assert_eq!(c1.error_figure("computed_torque", 1), Some(5));
        assert_eq!(c1.error_figure("computed_torque", 2), Some(6));
        assert_eq!(c1.error_figure("fuzzy_fnn", 1), Some(7));
        assert_eq!(c1.error_figure("fuzzy_fnn", 2), Some(8));
        let c2 = PaperCase::Disturbance;
        assert_eq!(c2.error_figure("computed_torque", 1), Some(9));
        assert_eq!(c2.error_figure("fuzzy_fnn", 2), Some(12));
        assert_eq!(c2.error_figure("pid", 1), None);
    }
}

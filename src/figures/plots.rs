//! The figures of a run, each drawn onto any plotters backend: the list of figures and their
//! rendering to SVG or pixels here, the figures themselves in the submodules (the time series in
//! [`time`], the rule surface in [`surface`], the FNN in [`fnn`]).

mod fnn;
mod levels;
mod panel;
mod paper;
mod surface;
mod text;
mod time;

use plotters::backend::{BitMapBackend, DrawingBackend, SVGBackend};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::draw::{DrawResult, Layout, OrMsg};
use super::{FigureData, FnnData, PaperSet};

/// Which figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum RunFigureKind {
    Positions,
    Error,
    ErrorLog,
    Torque,
    Learning,
    Surface,
    Memberships,
    Weights,
    FnnOutput,
}

/// One figure: its file-name part, whether it needs the FNN data, and what it draws.
#[derive(Clone, Copy, Debug)]
pub(super) struct RunFigure {
    pub name: &'static str,
    pub needs_fnn: bool,
    pub kind: RunFigureKind,
}

/// Every figure, in output order.
pub(super) const FIGURES: &[RunFigure] = &[
    RunFigure {
        name: "positions",
        needs_fnn: false,
        kind: RunFigureKind::Positions,
    },
    RunFigure {
        name: "error",
        needs_fnn: false,
        kind: RunFigureKind::Error,
    },
    RunFigure {
        name: "error-log",
        needs_fnn: false,
        kind: RunFigureKind::ErrorLog,
    },
    RunFigure {
        name: "torque",
        needs_fnn: false,
        kind: RunFigureKind::Torque,
    },
    RunFigure {
        name: "learning",
        needs_fnn: false,
        kind: RunFigureKind::Learning,
    },
    RunFigure {
        name: "surface",
        needs_fnn: true,
        kind: RunFigureKind::Surface,
    },
    RunFigure {
        name: "fnn-memberships",
        needs_fnn: true,
        kind: RunFigureKind::Memberships,
    },
    RunFigure {
        name: "fnn-weights",
        needs_fnn: true,
        kind: RunFigureKind::Weights,
    },
    RunFigure {
        name: "fnn-output",
        needs_fnn: true,
        kind: RunFigureKind::FnnOutput,
    },
];

/// The figure as SVG text.
pub(super) fn svg(fig: &RunFigure, data: &FigureData, size: (u32, u32)) -> DrawResult<Vec<u8>> {
    let mut s = String::with_capacity(256 * 1024);
    {
        let root = SVGBackend::with_string(&mut s, size).into_drawing_area();
        root.fill(&WHITE).msg()?;
        draw_figure(fig.kind, &root, data, &Layout::new(size, false))?;
        root.present().msg()?;
    }
    Ok(s.into_bytes())
}

/// The figure as RGB8 pixels, row by row.
pub(super) fn bitmap(fig: &RunFigure, data: &FigureData, size: (u32, u32)) -> DrawResult<Vec<u8>> {
    let mut buf = vec![255u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        draw_figure(fig.kind, &root, data, &Layout::new(size, true))?;
        root.present().msg()?;
    }
    Ok(buf)
}

/// The paper-layout figure of `set`, controller `ctl`, joint `j`, `w` px wide (its height is
/// [`paper::print_height`]), as SVG text or (`bitmap`) RGB8 pixels.
pub(super) fn paper_figure(
    set: &PaperSet,
    (ctl, j): (usize, usize),
    w: u32,
    bitmap: bool,
) -> DrawResult<Vec<u8>> {
    let size = (w, paper::print_height(w));
    let l = paper::print_layout(w, bitmap);
    if bitmap {
        let mut buf = vec![255u8; size.0 as usize * size.1 as usize * 3];
        {
            let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
            paper::case_figure(&root, set, (ctl, j), &l)?;
            root.present().msg()?;
        }
        return Ok(buf);
    }
    let mut s = String::with_capacity(256 * 1024);
    {
        let root = SVGBackend::with_string(&mut s, size).into_drawing_area();
        root.fill(&WHITE).msg()?;
        paper::case_figure(&root, set, (ctl, j), &l)?;
        root.present().msg()?;
    }
    Ok(s.into_bytes())
}

/// The height of the paper-layout figures `w` px wide.
pub(super) fn paper_height(w: u32) -> u32 {
    paper::print_height(w)
}

/// Draws figure `kind` of `d` onto `root`.
fn draw_figure<DB: DrawingBackend>(
    kind: RunFigureKind,
    root: &DrawingArea<DB, Shift>,
    d: &FigureData,
    l: &Layout,
) -> DrawResult {
    match kind {
        RunFigureKind::Positions => time::positions(root, d, l),
        RunFigureKind::Error => time::error(root, d, l, false),
        RunFigureKind::ErrorLog => time::error(root, d, l, true),
        RunFigureKind::Torque => time::torque(root, d, l),
        RunFigureKind::Learning => time::learning(root, d, l),
        RunFigureKind::Surface => with_fnn(d, |f| surface::surface(root, d, f, l)),
        RunFigureKind::Memberships => with_fnn(d, |f| fnn::memberships(root, d, f, l)),
        RunFigureKind::Weights => with_fnn(d, |f| fnn::weights(root, d, f, l)),
        RunFigureKind::FnnOutput => with_fnn(d, |f| time::fnn_output(root, d, f, l)),
    }
}

/// Runs `f` on the fuzzy + FNN data, an error without it.
fn with_fnn(d: &FigureData, f: impl FnOnce(&FnnData) -> DrawResult) -> DrawResult {
    match &d.fnn {
        Some(fnn) => f(fnn),
        None => Err("this figure needs fuzzy + FNN data".into()),
    }
}

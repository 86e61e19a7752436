//! The paper's figure set (`armlab figures --paper`): per case, controller and joint, one
//! figure with the joint's position q (top, the desired qd in black) and its tracking error e
//! (bottom), every preset of the case overlaid and named in the legend, as the paper's Figs.
//! 5–12 show one controller and one joint each. These are drawn for print: the layout is scaled
//! to the width, so that at 85 mm (one journal column) every tick label is at least 9 pt
//! ([`print_layout`]).

use plotters::backend::DrawingBackend;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::panel::{Line, TimePanel, YAxis, time_panel};
use super::text::JOINT_SUB;
use crate::figures::draw::{
    DASH_DOT, DASHED, DrawResult, Layout, LegendEntry, SHORT_DASH, SOLID, SeriesStyle, Swatch,
    padded_range, print_header,
};
use crate::figures::{PaperSet, REFERENCE_COLOUR};

/// The styles of the overlaid cases, in the set's order (Okabe–Ito colours that differ in grey
/// level too, each with its own dash).
pub(crate) const CASE_STYLES: [SeriesStyle; 4] = [
    SeriesStyle {
        rgb: [0x00, 0x72, 0xb2],
        dash: SOLID,
    },
    SeriesStyle {
        rgb: [0xd5, 0x5e, 0x00],
        dash: DASHED,
    },
    SeriesStyle {
        rgb: [0x00, 0x9e, 0x73],
        dash: DASH_DOT,
    },
    SeriesStyle {
        rgb: [0xcc, 0x79, 0xa7],
        dash: SHORT_DASH,
    },
];

/// The desired trajectory, thinner than the cases.
const REF_STYLE: SeriesStyle = SeriesStyle {
    rgb: REFERENCE_COLOUR,
    dash: SOLID,
};

/// The grey zero line of the error panel.
const ZERO_STYLE: SeriesStyle = SeriesStyle {
    rgb: [0x99, 0x99, 0x99],
    dash: SOLID,
};

/// The width (px at scale 1) the print layout is designed for: the tick font, 14 px at scale 1
/// (plotters' size; its em is size / 1.24, as both backends draw it), then has an em of
/// 14 / 1.24 / 300 of the width, 9.07 pt of a figure printed 85 mm (240.9 pt) wide.
pub(crate) const PRINT_DESIGN_WIDTH: f64 = 300.0;

/// The height of a paper-layout figure `w` px wide: 1.3 w (85 × 110 mm printed), within the
/// accepted heights.
pub(crate) fn print_height(w: u32) -> u32 {
    (w as u64 * 13 / 10).clamp(
        *crate::figures::HEIGHT_RANGE.start() as u64,
        *crate::figures::HEIGHT_RANGE.end() as u64,
    ) as u32
}

/// The layout of a paper-layout figure `w` px wide: everything scaled by w / 300.
pub(crate) fn print_layout(w: u32, bitmap: bool) -> Layout {
    Layout {
        s: w as f64 / PRINT_DESIGN_WIDTH,
        bitmap,
    }
}

/// One paper-layout figure: set `set`, controller `ctl` (index into the first run's
/// controllers), joint `j` (0-based).
pub(crate) fn case_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    set: &PaperSet,
    (ctl, j): (usize, usize),
    l: &Layout,
) -> DrawResult {
    let first = &set.runs[0].1;
    let c0 = &first.controllers[ctl];
    let fig = set
        .case
        .error_figure(&c0.key, j + 1)
        .map_or_else(String::new, |n| format!(", Fig. {n}"));
    let title = format!("{}, joint {}{fig}", capitalised(&c0.label), j + 1);
    // Short, so that it fits at its full size (9 pt and more in print).
    let subtitle = format!("the paper's {}, overlaid", set.case.name());
    let mut legend = vec![LegendEntry {
        swatch: Swatch::Line(REF_STYLE, l.px(1.0)),
        label: "qd".into(),
    }];
    legend.extend(
        set.runs
            .iter()
            .enumerate()
            .map(|(k, (label, _))| LegendEntry {
                swatch: Swatch::Line(CASE_STYLES[k % CASE_STYLES.len()], l.line_w()),
                label: label.clone(),
            }),
    );
    let body = print_header(root, l, &title, &subtitle, &legend)?;
    let rows = body.split_evenly((2, 1));
    time_panel(&rows[0], first, l, position_panel(set, ctl, j, l))?;
    time_panel(&rows[1], first, l, error_panel(set, ctl, j, l))
}

/// `text` with its first letter in upper case (`Computed torque`).
fn capitalised(text: &str) -> String {
    let mut c = text.chars();
    match c.next() {
        Some(f) => f.to_uppercase().chain(c).collect(),
        None => String::new(),
    }
}

/// The case lines of one quantity of controller `ctl`, the first drawn last (on top).
fn case_lines(
    set: &PaperSet,
    l: &Layout,
    pick: impl Fn(&crate::figures::ControllerData) -> Vec<(f64, f64)>,
    ctl: usize,
) -> Vec<Line> {
    set.runs
        .iter()
        .enumerate()
        .rev()
        .map(|(k, (_, d))| Line {
            points: pick(&d.controllers[ctl]),
            style: CASE_STYLES[k % CASE_STYLES.len()],
            width: l.line_w(),
        })
        .collect()
}

/// Joint `j`'s positions of every case, and qd.
fn position_panel(set: &PaperSet, ctl: usize, j: usize, l: &Layout) -> TimePanel {
    let first = &set.runs[0].1;
    let mut lines = case_lines(set, l, |c| c.q[j].points.clone(), ctl);
    lines.push(Line {
        points: first.q_ref[j].points.clone(),
        style: REF_STYLE,
        width: l.px(1.0),
    });
    let range = padded_range(
        lines.iter().flat_map(|ln| ln.points.iter().map(|p| p.1)),
        0.08,
    );
    TimePanel {
        caption: String::new(),
        y_name: format!("q{}", JOINT_SUB[j]),
        unit: "rad".into(),
        lines,
        hlines: vec![],
        bars: vec![],
        y: YAxis::Lin(range, range),
        x: (0.0, first.duration_s),
    }
}

/// Joint `j`'s tracking errors of every case, with the zero line.
fn error_panel(set: &PaperSet, ctl: usize, j: usize, l: &Layout) -> TimePanel {
    let first = &set.runs[0].1;
    let lines = case_lines(set, l, |c| c.e[j].points.clone(), ctl);
    let range = padded_range(
        lines
            .iter()
            .flat_map(|ln| ln.points.iter().map(|p| p.1))
            .chain([0.0]),
        0.08,
    );
    TimePanel {
        caption: String::new(),
        y_name: format!("e{}", JOINT_SUB[j]),
        unit: "rad".into(),
        lines,
        hlines: vec![(0.0, ZERO_STYLE)],
        bars: vec![],
        y: YAxis::Lin(range, range),
        x: (0.0, first.duration_s),
    }
}

//! Where every panel goes: [`areas`] computes the whole screen's rectangles from the terminal's
//! size and what the run shows (how many controllers, a banner, a zoomed panel), and nothing
//! else; [`crate::ui::render`] hands each rectangle to its panel. A new panel gets its place
//! here.
//!
//! ```text
//! full (≥ 120×40)                             wide full (≥ 160×40): tuning a column
//! ┌ header ────────────────────────────┐      ┌ header ──────────────────────────────────┐
//! │ errors j1        │ surface / rules │      │ errors j1        │ surface    │ tuning   │
//! │ errors j2        │                 │      │ errors j2        │            │ (every   │
//! │ torque           │ FNN             │      │ torque           │ FNN        │  key)    │
//! │ measures                │ tuning   │      │ measures                      │          │
//! │ status · footer                    │      │ status · footer                          │
//! ```
//!
//! The compact layout (≥ 60×20): header, [banner], a row of tabs, a three-line summary, the
//! focused panel, status, footer. Zoomed (`z`): the focused panel on the whole body.

use ratatui::layout::{Constraint, Layout, Rect};

use super::FULL_SIZE;

/// From this width on, the full layout gives the tuning panel a column of the body's height.
pub const WIDE_W: u16 = 160;
/// The tuning panel's width in the full layout.
pub const TUNING_W: u16 = 40;
/// The torque chart's least height (its border and three rows) when the error charts take rows
/// from it to keep their own scales.
pub const TORQUE_MIN_H: u16 = 5;

/// What the layout depends on besides the terminal's size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LayoutShape {
    /// Controllers in the run (the measures table has two rows each).
    pub controllers: usize,
    /// Controllers the plots show (own scales need two rows each).
    pub shown: usize,
    /// The error charts show each controller on its own scale.
    pub own: bool,
    /// A divergence banner under the header.
    pub banner: bool,
    /// The focused panel alone on the body.
    pub zoomed: bool,
}

/// The screen's rectangles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Areas {
    /// The header line.
    pub header: Rect,
    /// The divergence banner (no rows without one).
    pub banner: Rect,
    /// The panels.
    pub body: Body,
    /// The status line.
    pub status: Rect,
    /// The footer.
    pub footer: Rect,
}

/// How the body is shared.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Body {
    /// The focused panel on the whole body.
    Zoomed(Rect),
    /// Every panel at once.
    Full(Full),
    /// One tab at a time.
    Compact(Compact),
}

/// The full layout's panels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Full {
    /// The error charts and the torque chart.
    pub errors: ErrorAreas,
    /// The right column: the rule surface (or the rules) over the FNN, or the torques.
    pub right: Rect,
    /// The arm's own column, right of the plots, when the plots' row is wide enough.
    pub arm: Option<Rect>,
    /// The measures table.
    pub metrics: Rect,
    /// The tuning list.
    pub tuning: Rect,
}

/// The compact layout's rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Compact {
    /// The tabs.
    pub tabs: Rect,
    /// The three-line summary.
    pub summary: Rect,
    /// The focused panel.
    pub panel: Rect,
}

/// The error column: joint 1's and joint 2's errors, and the torque.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ErrorAreas {
    /// Each joint's error chart.
    pub joints: [Rect; 2],
    /// The torque chart.
    pub torque: Rect,
}

/// The screen's rectangles in `area` for a run of `shape`.
pub fn areas(area: Rect, shape: LayoutShape) -> Areas {
    let [header, banner, body, status, footer] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Length(u16::from(shape.banner)),
        Constraint::Min(0),
        Constraint::Length(1),
        Constraint::Length(1),
    ])
    .areas(area);
    let body = if shape.zoomed {
        Body::Zoomed(body)
    } else if area.width >= FULL_SIZE.0 && area.height >= FULL_SIZE.1 {
        Body::Full(full(body, shape))
    } else {
        let [tabs, summary, panel] = Layout::vertical([
            Constraint::Length(1),
            Constraint::Length(3),
            Constraint::Min(0),
        ])
        .areas(body);
        Body::Compact(Compact {
            tabs,
            summary,
            panel,
        })
    };
    Areas {
        header,
        banner,
        body,
        status,
        footer,
    }
}

/// The full layout of `body`: the plots on top, the measures under them; the tuning list
/// beside the measures, or from `WIDE_W` on a column of the whole height (every key in view).
/// The measures get two rows a controller, their header, note and border; beside the tuning
/// list they grow with the body to a quarter of it.
fn full(body: Rect, shape: LayoutShape) -> Full {
    let table_h = (2 * shape.controllers as u16 + 4).max(9);
    let (top, metrics, tuning) = if body.width >= WIDE_W {
        let [main, tuning] =
            Layout::horizontal([Constraint::Min(0), Constraint::Length(TUNING_W)]).areas(body);
        let [top, metrics] =
            Layout::vertical([Constraint::Min(0), Constraint::Length(table_h)]).areas(main);
        (top, metrics, tuning)
    } else {
        let bottom_h = table_h.max(body.height / 4);
        let [top, bottom] =
            Layout::vertical([Constraint::Min(0), Constraint::Length(bottom_h)]).areas(body);
        let [metrics, tuning] =
            Layout::horizontal([Constraint::Min(0), Constraint::Length(TUNING_W)]).areas(bottom);
        (top, metrics, tuning)
    };
    let (top, arm) = arm_column(top);
    let [left, right] =
        Layout::horizontal([Constraint::Percentage(60), Constraint::Percentage(40)]).areas(top);
    Full {
        errors: error_areas(left, shape.shown, shape.own),
        right,
        arm,
        metrics,
        tuning,
    }
}

/// The plots' row gives the arm a column of its own from this width on.
pub const ARM_COLUMN_FROM: u16 = 160;
/// Columns the plots keep beside the arm's column.
const PLOTS_KEEP: u16 = 120;

/// Splits the full layout's top row: the arm's column on the right when the row is at least
/// [`ARM_COLUMN_FROM`] wide (about square, the plots keeping [`PLOTS_KEEP`] columns), else none.
fn arm_column(top: Rect) -> (Rect, Option<Rect>) {
    if top.width < ARM_COLUMN_FROM {
        return (top, None);
    }
    let w = (top.width - PLOTS_KEEP).min(top.height.saturating_mul(2));
    let [rest, arm] = Layout::horizontal([Constraint::Min(0), Constraint::Length(w)]).areas(top);
    (rest, Some(arm))
}

/// The rows of an error chart that hold `shown` controllers on their own scales: two a
/// controller and the border.
pub fn own_scales_h(shown: usize) -> u16 {
    2 * shown.max(1) as u16 + 2
}

/// The error column in `area`: the errors get the room (3/8 each), the torque the rest. For
/// `own` scales both joints get the rows that hold `shown` strips, taken from the torque down
/// to [`TORQUE_MIN_H`]; short of them both joints get the shorter's rows, so both show the
/// same view.
pub fn error_areas(area: Rect, shown: usize, own: bool) -> ErrorAreas {
    let [j1, j2, tau] = Layout::vertical([
        Constraint::Ratio(3, 8),
        Constraint::Ratio(3, 8),
        Constraint::Ratio(2, 8),
    ])
    .areas(area);
    let need = own_scales_h(shown);
    let (short, long) = (j1.height.min(j2.height), j1.height.max(j2.height));
    // Both hold their strips, or neither could: the split as it is.
    let neither = long < need && area.height < 2 * need + TORQUE_MIN_H;
    if !own || short >= need || neither {
        return ErrorAreas {
            joints: [j1, j2],
            torque: tau,
        };
    }
    // The torque gives rows to both, or (short of them) the longer gives its extra one up, so
    // that one joint never keeps its own scales while the other shares one.
    let joint = if area.height >= 2 * need + TORQUE_MIN_H {
        need
    } else {
        short
    };
    let [j1, j2, tau] = Layout::vertical([
        Constraint::Length(joint),
        Constraint::Length(joint),
        Constraint::Min(0),
    ])
    .areas(area);
    ErrorAreas {
        joints: [j1, j2],
        torque: tau,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shape(n: usize) -> LayoutShape {
        LayoutShape {
            controllers: n,
            shown: n,
            own: true,
            banner: false,
            zoomed: false,
        }
    }

    fn full_of(w: u16, h: u16, n: usize) -> Full {
        match areas(Rect::new(0, 0, w, h), shape(n)).body {
            Body::Full(f) => f,
            other => panic!("{w}x{h}: {other:?}"),
        }
    }

    #[test]
    fn both_joints_show_the_same_view() {
        for n in 1..=5 {
            for h in 3..80 {
                let e = error_areas(Rect::new(0, 0, 72, h), n, true);
                let own = e.joints.map(|r| r.height >= own_scales_h(n));
                assert_eq!(own[0], own[1], "{n} controllers in {h} rows: {e:?}");
                assert_eq!(e.joints[0].bottom(), e.joints[1].y);
                assert_eq!(e.joints[1].bottom(), e.torque.y);
                assert_eq!(e.torque.bottom(), h, "{n} in {h}");
            }
        }
    }

    #[test]
    fn four_controllers_keep_their_own_scales_at_120x40() {
        let e = full_of(120, 40, 4).errors;
        assert!(e.joints[0].height >= own_scales_h(4));
        assert!(e.torque.height >= TORQUE_MIN_H);
        let e = full_of(200, 50, 5).errors;
        assert!(e.joints[0].height >= own_scales_h(5));
    }

    #[test]
    fn the_tuning_list_grows_with_the_terminal() {
        let at = |w, h| full_of(w, h, 2).tuning.height;
        assert_eq!(at(120, 40), 9);
        assert!(at(120, 50) > at(120, 40));
        // A column of the body's height: every one of 22 keys in view.
        assert!(at(200, 50) >= 22 + 2);
    }

    #[test]
    fn every_area_lies_inside_the_screen() {
        for (w, h) in [
            (60, 20),
            (80, 24),
            (120, 40),
            (159, 45),
            (160, 40),
            (250, 70),
        ] {
            let screen = Rect::new(0, 0, w, h);
            for n in 1..=5 {
                let a = areas(screen, shape(n));
                let rects: Vec<Rect> = match a.body {
                    Body::Full(f) => vec![
                        f.errors.joints[0],
                        f.errors.joints[1],
                        f.errors.torque,
                        f.right,
                        f.metrics,
                        f.tuning,
                    ],
                    Body::Compact(c) => vec![c.tabs, c.summary, c.panel],
                    Body::Zoomed(r) => vec![r],
                };
                for r in rects.into_iter().chain([a.header, a.status, a.footer]) {
                    assert_eq!(screen.intersection(r), r, "{w}x{h} {n}: {r:?}");
                }
            }
        }
    }
}

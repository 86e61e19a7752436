//! The texts of the run figures: titles, subtitles, the paper's figures that correspond, and
//! the controllers' legend entries.

use crate::figures::draw::{Layout, LegendEntry, Swatch, controller_style};
use crate::figures::{ControllerData, FigureData};

/// The subscripts of joint 1 and joint 2 (`q₁`).
pub(super) const JOINT_SUB: [&str; 2] = ["₁", "₂"];

/// `"{what} — {preset name}"`.
pub(super) fn title(what: &str, d: &FigureData) -> String {
    format!("{what} — {}", d.preset_name)
}

/// `"preset case1-m2-3 · paper Table 2 · {note}"`.
pub(super) fn subtitle(d: &FigureData, note: Option<String>) -> String {
    let mut s = format!("preset {}", d.stem);
    if let Some(t) = d.paper_table {
        s.push_str(&format!(" · paper Table {t}"));
    }
    if let Some(n) = note {
        s.push_str(" · ");
        s.push_str(&n);
    }
    s
}

/// The paper's tracking-error figures of this case ("Figs. 5–8"), if it is one of its cases.
pub(super) fn paper_error_figs(d: &FigureData) -> Option<String> {
    let case = d.paper_case?;
    let first = case.error_figure("computed_torque", 1)?;
    let last = case.error_figure("fuzzy_fnn", 2)?;
    Some(format!("the paper's {}: Figs. {first}–{last}", case.name()))
}

/// "paper Fig. 5 (computed torque), Fig. 7 (fuzzy + FNN)" for joint `j` (0-based).
pub(super) fn paper_error_caption(d: &FigureData, j: usize) -> Option<String> {
    let case = d.paper_case?;
    let mut figs: Vec<(u32, &str)> = d
        .controllers
        .iter()
        .filter_map(|c| {
            case.error_figure(&c.key, j + 1)
                .map(|n| (n, c.label.as_str()))
        })
        .collect();
    figs.sort();
    let parts: Vec<String> = figs
        .iter()
        .map(|(n, label)| format!("Fig. {n} ({label})"))
        .collect();
    if parts.is_empty() {
        None
    } else {
        Some(format!("paper {}", parts.join(", ")))
    }
}

/// The controller's legend label, with the time it diverged at if it did.
pub(super) fn controller_label(c: &ControllerData) -> String {
    match c.diverged_at_s {
        Some(t) => format!(
            "{} (diverged at {} s)",
            c.label,
            crate::fmt::typeset_short(t, 3)
        ),
        None => c.label.clone(),
    }
}

/// A legend entry per controller: its line and label.
pub(super) fn controller_entries(d: &FigureData, l: &Layout) -> Vec<LegendEntry> {
    d.controllers
        .iter()
        .map(|c| LegendEntry {
            swatch: Swatch::Line(controller_style(&c.key), l.line_w()),
            label: controller_label(c),
        })
        .collect()
}

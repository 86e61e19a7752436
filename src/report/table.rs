//! The measures table: one model ([`MeasureTable`]: per controller and joint, each measure's
//! value, the paper's where the case has one, the verdicts where judged) built from a
//! [`Report`] or from a live [`Lab`], and rendered four ways: the table `armlab run` prints
//! ([`run_table`]), the paper's tables with armlab's rows and verdicts beside (`armlab paper`,
//! [`paper_table`]), the same as Markdown (`tables.md`, [`markdown`]), and the workbench's
//! measures panel, a ratatui `Table` ([`crate::ui::measures`]).
//!
//! The columns are the paper's measures ([`Measure`]), in SI units in the run table and in the
//! paper's units ([`table_unit`]: msse 1e-4 rad, mse 1e-3 rad², msat N²m², ts s) elsewhere.

use std::fmt::Write as _;

use super::run::{Outcome, Report};
use super::verdict::{Cell, Reason, Verdict, Verdicts, table_unit};
use crate::fmt;
use crate::sim::metrics::{JointMeasures, Measure};
use crate::sim::scenario::PaperRow;
use crate::sim::{ControllerKind, Lab, RunStatus};

/// Formats an optional value with `f`, or "n/a".
pub fn or_na(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map(f).unwrap_or_else(|| "n/a".to_string())
}

fn or_dash(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map(f).unwrap_or_else(|| "-".to_string())
}

/// The columns of the paper's tables: each measure per joint, then ts once for both joints
/// (the larger of the two: the paper gives one figure). The same order as
/// [`Verdicts::cells`].
pub const PAPER_COLUMNS: [(Measure, Option<usize>); 7] = [
    (Measure::Msse, Some(0)),
    (Measure::Msse, Some(1)),
    (Measure::Mse, Some(0)),
    (Measure::Mse, Some(1)),
    (Measure::Msat, Some(0)),
    (Measure::Msat, Some(1)),
    (Measure::Ts, None),
];

/// `v` (SI units) in the paper's unit of `m`, to three significant figures: `0.836`, `2827`.
pub fn in_paper_units(m: Measure, v: f64) -> String {
    fmt::sig3(v * table_unit(m).0)
}

/// The paper's unit of `m` as a column says it: `1e-4 rad`, `N²m²`.
pub fn paper_unit_label(m: Measure) -> String {
    match table_unit(m) {
        (_, "", unit) => unit.to_string(),
        (_, exp, unit) => format!("1{exp} {unit}"),
    }
}

/// One joint's row of the measures table.
#[derive(Clone, Debug, PartialEq)]
pub struct JointRow {
    /// armlab's value of each measure, in [`Measure::ALL`] order (SI units; `None` is n/a).
    pub value: [Option<f64>; 4],
    /// The paper's value of each measure, where the case has one (ts on joint 1 only: the paper
    /// gives one figure for both joints).
    pub paper: [Option<f64>; 4],
    /// Steps in which this joint's torque was clamped.
    pub clamped: u64,
    /// Mean |τ(k) − τ(k − 1)| of the applied torque (N·m; not a paper measure).
    pub tv: Option<f64>,
    /// True while msse and ts are still settling (a live table; never in a report).
    pub settling: bool,
}

impl JointRow {
    fn new(j: usize, m: &JointMeasures, clamped: u64, paper: Option<&PaperRow>) -> Self {
        JointRow {
            value: Measure::ALL.map(|x| x.of(m)),
            paper: paper.map_or([None; 4], |p| {
                [
                    Some(p.msse[j]),
                    Some(p.mse[j]),
                    Some(p.msat[j]),
                    (j == 0).then_some(p.ts),
                ]
            }),
            clamped,
            tv: m.tv,
            settling: false,
        }
    }

    /// armlab's value of `m`.
    pub fn value(&self, m: Measure) -> Option<f64> {
        self.value[m as usize]
    }

    /// The paper's value of `m`.
    pub fn paper(&self, m: Measure) -> Option<f64> {
        self.paper[m as usize]
    }
}

/// One controller's rows of the measures table.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerRows {
    /// The controller.
    pub kind: ControllerKind,
    /// Per joint.
    pub joints: [JointRow; 2],
    /// The larger of the joints' settling times (s): the figure the paper's ts compares with.
    pub ts_max: Option<f64>,
    /// True when the paper has this controller's row (its values are in the joints' rows).
    pub in_paper: bool,
    /// The verdicts against the paper's row, where judged (`armlab paper`).
    pub verdicts: Option<Verdicts>,
    /// How the run ended (live: ok or diverged).
    pub outcome: Outcome,
}

impl ControllerRows {
    /// armlab's value in a column of the paper's tables (`joint` `None`: the larger ts).
    pub fn armlab(&self, m: Measure, joint: Option<usize>) -> Option<f64> {
        match joint {
            Some(j) => self.joints[j].value(m),
            None => self.ts_max,
        }
    }

    /// The paper's value in a column of its tables.
    pub fn paper(&self, m: Measure, joint: Option<usize>) -> Option<f64> {
        self.joints[joint.unwrap_or(0)].paper(m)
    }

    /// True when the run diverged.
    pub fn diverged(&self) -> bool {
        matches!(self.outcome, Outcome::Diverged { .. })
    }
}

/// The measures table: per controller (in display order) and joint, each measure's value,
/// the paper's where the case has one, and the verdicts where judged.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasureTable {
    /// The controllers' rows.
    pub controllers: Vec<ControllerRows>,
}

impl MeasureTable {
    /// The table of a report.
    pub fn of_report(r: &Report) -> Self {
        let controllers = r
            .controllers
            .iter()
            .map(|(kind, c)| {
                let m = |j: usize| JointMeasures {
                    msse: c.msse[j],
                    mse: c.mse[j],
                    msat: c.msat[j],
                    ts: c.ts[j],
                    tv: c.tv[j],
                };
                let paper = c.paper.as_ref();
                ControllerRows {
                    kind,
                    joints: [0, 1].map(|j| JointRow::new(j, &m(j), c.clamped_steps[j], paper)),
                    ts_max: c.ts_max,
                    in_paper: paper.is_some(),
                    verdicts: c.verdicts.clone(),
                    outcome: c.status.clone(),
                }
            })
            .collect();
        MeasureTable { controllers }
    }

    /// The measures of `lab` so far, with the paper's values of its case (a lab's `[paper]` is
    /// its own case's: [`crate::preset::case::settle`]), and each joint settling as `settling`
    /// says.
    pub fn live(lab: &Lab, settling: impl Fn(ControllerKind, usize) -> bool) -> Self {
        let scn = lab.scenario();
        let controllers = lab
            .kinds()
            .map(|kind| {
                let m = lab.measures(kind);
                let clamped = lab.clamped_steps(kind);
                let row = super::paper_row(scn, kind);
                let outcome = match lab.status(kind) {
                    RunStatus::Diverged { t_s, cause } => Outcome::Diverged { t_s, cause },
                    RunStatus::Ok => Outcome::Ok,
                };
                ControllerRows {
                    kind,
                    joints: [0, 1].map(|j| JointRow {
                        settling: settling(kind, j),
                        ..JointRow::new(j, &m[j], clamped[j], row.as_ref())
                    }),
                    ts_max: match [m[0].ts, m[1].ts] {
                        [Some(a), Some(b)] => Some(a.max(b)),
                        _ => None,
                    },
                    in_paper: row.is_some(),
                    verdicts: None,
                    outcome,
                }
            })
            .collect();
        MeasureTable { controllers }
    }
}

// ---------------------------------------------------------------------------------------------
// `armlab run`: SI units, per joint, the paper's values beside

/// The run table's column widths: each measure's value and the paper's.
const RUN_WIDTHS: [usize; 4] = [11, 11, 11, 7];

/// One line of the run table.
fn run_line(
    name: &str,
    joint: &str,
    cells: &[(String, String); 4],
    [clamped, tv]: [&str; 2],
) -> String {
    let mut l = format!("{name:<16} {joint:>5}");
    for ((a, p), w) in cells.iter().zip(RUN_WIDTHS) {
        let _ = write!(l, "  {a:>w$} {p:>w$}");
    }
    let _ = writeln!(l, "  {clamped:>8}  {tv:>9}");
    l
}

/// armlab's value of `m` in the run table (`2.345e-5`, `2800.1`, `1.472`).
fn run_value(m: Measure, v: f64) -> String {
    match m {
        Measure::Msse | Measure::Mse => format!("{v:.3e}"),
        Measure::Msat => fmt::fixed(v, 1),
        Measure::Ts => fmt::fixed(v, 3),
    }
}

/// The paper's value of `m` in the run table (ts to the paper's two decimals).
fn run_paper(m: Measure, v: f64) -> String {
    match m {
        Measure::Ts => fmt::fixed(v, 2),
        m => run_value(m, v),
    }
}

/// The table `armlab run` prints: per controller and joint, with the paper's values beside.
pub fn run_table(r: &Report) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "preset: {} ({})", r.params.name, r.preset);
    let _ = writeln!(
        s,
        "{} s at dt = {} s, m2 = {} kg, b = {}",
        fmt::num(r.params.sim.duration_s),
        fmt::num(r.params.sim.dt_s),
        fmt::num(r.params.plant.m2),
        fmt::num(r.params.disturbance.b)
    );
    if !r.changed.is_empty() {
        s.push_str(&changed_line(r));
    }
    if let Some(file) = &r.params.ctl.fuzzy.file {
        // Numbers from an imported rule base must say so where they are quoted.
        let _ = writeln!(
            s,
            "fuzzy controller: {} (imported, in place of the built-in table)",
            fmt::printable(file)
        );
    }
    let heads = Measure::ALL.map(|m| (format!("{} {}", m.name(), table_unit(m).2), "paper".into()));
    s.push_str(&run_line(
        "controller",
        "joint",
        &heads,
        ["clamped", "tv N·m"],
    ));
    for c in &MeasureTable::of_report(r).controllers {
        for (j, row) in c.joints.iter().enumerate() {
            let cells = Measure::ALL.map(|m| {
                (
                    or_na(row.value(m), |x| run_value(m, x)),
                    or_dash(row.paper(m), |x| run_paper(m, x)),
                )
            });
            let name = if j == 0 { c.kind.label() } else { "" };
            s.push_str(&run_line(
                name,
                &(j + 1).to_string(),
                &cells,
                [
                    &row.clamped.to_string(),
                    &or_na(row.tv, |x| format!("{x:.3e}")),
                ],
            ));
        }
        let label = c.kind.label();
        match &c.outcome {
            Outcome::Diverged { t_s, cause } => {
                let _ = writeln!(s, "  {label} DIVERGED at t = {t_s:.3} s: {cause}");
            }
            Outcome::Overflow { measures } => {
                let _ = writeln!(
                    s,
                    "  {label} OVERFLOW: {} not a finite number (the run did not diverge)",
                    measures.join(", ")
                );
            }
            Outcome::Ok => {}
        }
    }
    let any_row = r.controllers.iter().any(|(_, c)| c.paper.is_some());
    if let Some(p) = r
        .params
        .paper
        .as_ref()
        .filter(|p| any_row || p.rows.is_empty())
    {
        let _ = writeln!(s, "paper: {}", p.source);
    }
    s
}

/// `✎ changed from the preset: plant.m2 6 (preset 3) · no paper values for this case`, or
/// `· paper: Table 3 is this case` (`, computed torque's row only` when the others' keys
/// differ).
fn changed_line(r: &Report) -> String {
    let parts: Vec<String> = r.changed.iter().map(ToString::to_string).collect();
    // Only the rows of controllers this run has count.
    let any_row = r.controllers.iter().any(|(_, c)| c.paper.is_some());
    let paper = r.params.paper.as_ref().filter(|_| any_row);
    let tail = match paper {
        None => "no paper values for this case".to_string(),
        Some(p) => {
            let table = p.table.map_or("the paper".into(), |t| format!("Table {t}"));
            let rows: Vec<&str> = r
                .controllers
                .iter()
                .filter(|(_, c)| c.paper.is_some())
                .map(|(k, _)| k.label())
                .collect();
            let hidden = ControllerKind::PAPER
                .iter()
                .any(|&k| r.controllers.get(k).is_some_and(|c| c.paper.is_none()));
            if hidden {
                format!("paper: {table} is this case for {} only", rows.join(", "))
            } else {
                format!("paper: {table} is this case")
            }
        }
    };
    let line = format!("✎ changed from the preset: {} · {tail}\n", parts.join(", "));
    if line.chars().count() <= 120 {
        return line;
    }
    // Too many or too long to read on one line: one key a line.
    let mut s = format!("✎ changed from the preset · {tail}:\n");
    for p in parts {
        let _ = writeln!(s, "    {p}");
    }
    s
}

// ---------------------------------------------------------------------------------------------
// `armlab paper`: the paper's units, its rows and armlab's, verdicts under them

/// The paper table's column widths, in [`PAPER_COLUMNS`] order.
const PAPER_WIDTHS: [usize; 7] = [8, 8, 7, 7, 9, 9, 5];

/// One line of the paper table: a label, one cell per column (a space between the joints of a
/// measure, two between measures), then `tail`.
fn paper_line(label: &str, cells: &[String], tail: &str) -> String {
    let mut l = format!("{label:<24}");
    for (i, (c, w)) in cells.iter().zip(PAPER_WIDTHS).enumerate() {
        let same = i > 0 && PAPER_COLUMNS[i - 1].0 == PAPER_COLUMNS[i].0;
        let sep = if i == 0 || same { " " } else { "  " };
        let _ = write!(l, "{sep}{c:>w$}");
    }
    let _ = writeln!(l, "{tail}");
    l
}

/// The paper table's units line: each measure's unit over its columns.
fn paper_units_line() -> String {
    let mut l = format!("{:<24}", "");
    for (i, m) in Measure::ALL.into_iter().enumerate() {
        let cols = PAPER_COLUMNS
            .iter()
            .zip(PAPER_WIDTHS)
            .filter(|((x, _), _)| *x == m);
        let (n, w) = cols.fold((0, 0), |(n, w), (_, cw)| (n + 1, w + cw));
        let w = w + n - 1;
        let sep = if i == 0 { " " } else { "  " };
        let _ = write!(l, "{sep}{:>w$}", format!("({})", paper_unit_label(m)));
    }
    l.push('\n');
    l
}

/// The cells of a controller's paper row (sig3 in the paper's units).
fn paper_cells(c: &ControllerRows) -> Vec<String> {
    PAPER_COLUMNS
        .iter()
        .map(|&(m, j)| or_na(c.paper(m, j), |x| in_paper_units(m, x)))
        .collect()
}

/// The cells of a controller's armlab row.
fn armlab_cells(c: &ControllerRows) -> Vec<String> {
    PAPER_COLUMNS
        .iter()
        .map(|&(m, j)| or_na(c.armlab(m, j), |x| in_paper_units(m, x)))
        .collect()
}

/// One of the paper's tables with the paper's and armlab's rows side by side, in the paper's
/// units (msse 1e-4 rad, mse 1e-3 rad², msat N²·m², ts s).
pub fn paper_table(r: &Report) -> String {
    let mut s = String::new();
    let table = r.params.paper.as_ref().and_then(|p| p.table);
    let _ = writeln!(
        s,
        "Table {} — {}",
        table.map(|t| t.to_string()).unwrap_or("-".into()),
        r.params.name
    );
    let names: Vec<String> = PAPER_COLUMNS
        .iter()
        .map(|&(m, j)| cell_name(m, j))
        .collect();
    s.push_str(&paper_line("", &names, ""));
    s.push_str(&paper_units_line());
    for c in &MeasureTable::of_report(r).controllers {
        let label = c.kind.label();
        if c.in_paper {
            s.push_str(&paper_line(
                &format!("paper   {label}"),
                &paper_cells(c),
                "",
            ));
        }
        let tail = if c.in_paper {
            ""
        } else {
            "  (not in the paper)"
        };
        s.push_str(&paper_line(
            &format!("armlab  {label}"),
            &armlab_cells(c),
            tail,
        ));
        if let Some(v) = &c.verdicts {
            s.push_str(&verdict_row(v));
        }
    }
    s
}

/// `≈ 0.84` or `departs`, for a table cell, marked `*` when it lies at its band's edge.
pub fn cell_text(c: &Cell) -> String {
    let mark = if c.edge.is_some() { "*" } else { "" };
    match (c.verdict, c.ratio) {
        (Verdict::Agrees, Some(r)) => format!("≈ {}{mark}", fmt_ratio(r)),
        (Verdict::Agrees, None) => format!("≈{mark}"),
        (Verdict::Departs, _) => format!("departs{mark}"),
    }
}

fn fmt_ratio(r: f64) -> String {
    if r >= 10.0 {
        format!("{r:.0}")
    } else {
        format!("{r:.2}")
    }
}

/// `mse j1`, `ts`.
fn cell_name(m: Measure, joint: Option<usize>) -> String {
    match joint {
        Some(j) => format!("{} j{}", m.name(), j + 1),
        None => m.name().to_string(),
    }
}

/// The lines under a controller's verdict row: one per departing cell, with its ratio, reason
/// and measurement, and one per cell at its band's edge (marked `*` in the row).
pub fn departure_lines(v: &Verdicts, indent: &str) -> String {
    let mut s = String::new();
    for (m, joint, c) in v.cells() {
        let ratio = c
            .ratio
            .map_or(String::new(), |r| format!(" ×{}", fmt_ratio(r)));
        if c.verdict == Verdict::Departs {
            let _ = writeln!(
                s,
                "{indent}{}{ratio}: {}: {}",
                cell_name(m, joint),
                c.reason.map_or("", Reason::short),
                c.detail.as_deref().unwrap_or("")
            );
        }
        if let Some(edge) = &c.edge {
            let _ = writeln!(
                s,
                "{indent}{}{ratio}*: at the band's edge, where the paper's printed digits alone \
                 could move it across: {edge}",
                cell_name(m, joint),
            );
        }
    }
    s
}

/// The verdict row under a controller's armlab row in [`crate::report::paper_table`], in its
/// columns (`≈ r` with r = armlab / paper, or `departs`), then one line per departure.
pub fn verdict_row(v: &Verdicts) -> String {
    let t: Vec<String> = v.cells().iter().map(|(_, _, c)| cell_text(c)).collect();
    let mut s = paper_line("        verdict", &t, "");
    for line in departure_lines(v, "").lines() {
        s.push_str(&wrap(line, TEXT_WIDTH, "          ", "              "));
    }
    s
}

/// The width the departure lines of the text table are wrapped to.
pub const TEXT_WIDTH: usize = 100;

/// `text` wrapped at spaces to `width` columns, the first line after `first`, the others
/// after `rest`; every line ends with a newline. A word longer than a line stands alone.
fn wrap(text: &str, width: usize, first: &str, rest: &str) -> String {
    // One space between words, as the text is read word by word.
    let words: Vec<&str> = text.split(' ').filter(|w| !w.is_empty()).collect();
    if words.is_empty() {
        // No words: the first line's indent alone (textwrap gives an empty line).
        return format!("{first}\n");
    }
    let text = words.join(" ");
    let options = textwrap::Options::new(width)
        .initial_indent(first)
        .subsequent_indent(rest)
        .word_separator(textwrap::WordSeparator::AsciiSpace)
        .word_splitter(textwrap::WordSplitter::NoHyphenation)
        .wrap_algorithm(textwrap::WrapAlgorithm::FirstFit)
        .break_words(false);
    let mut out = String::new();
    for line in textwrap::wrap(&text, options) {
        out.push_str(&line);
        out.push('\n');
    }
    out
}

// ---------------------------------------------------------------------------------------------
// `tables.md`: the paper tables as Markdown

/// A Markdown table row: `| label | a | b |`.
fn markdown_row(label: &str, cells: &[String]) -> String {
    let mut l = format!("| {label} |");
    for c in cells {
        let _ = write!(l, " {c} |");
    }
    l.push('\n');
    l
}

/// A verdict cell in Markdown: `≈ 0.84`, or `departs ×1.93: below the torque-limit bound`.
fn markdown_verdict(c: &Cell) -> String {
    match c.verdict {
        Verdict::Agrees => cell_text(c),
        Verdict::Departs => format!(
            "departs ×{}: {}",
            c.ratio.map_or("–".into(), fmt_ratio),
            c.reason.map_or("", Reason::short)
        ),
    }
}

/// The verdict tables as Markdown (`tables.md` of `armlab figures --paper`): per table the
/// paper's and armlab's rows with a verdict row each, then every departure with its reason.
pub fn markdown(reports: &[Report]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# The paper's Tables 2–4 beside armlab's, with verdicts\n"
    );
    if let Some(p) = reports.first().and_then(|r| r.params.paper.as_ref()) {
        let _ = writeln!(s, "Paper: {}\n", p.source);
    }
    let units = Measure::ALL.map(|m| format!("{} {}", m.name(), paper_unit_label(m)));
    let _ = writeln!(
        s,
        "armlab {}. Units as in the paper: {}. `≈ r`: within the tolerance (msse, mse: ratio \
         within 1/1.5–1.5; msat: 1/1.1–1.1; ts: ±0.5 s), r = armlab / paper. The reasons are \
         explained in armlab's docs/reproduction.md, \"Verdicts\".\n",
        env!("CARGO_PKG_VERSION"),
        units.join(", ")
    );
    for r in reports {
        markdown_table(&mut s, r);
    }
    s
}

/// One report's table in [`markdown`], with its departures after it.
fn markdown_table(s: &mut String, r: &Report) {
    let table = r.params.paper.as_ref().and_then(|p| p.table);
    let _ = writeln!(
        s,
        "## Table {} — {} (`{}`)\n",
        table.map_or("-".to_string(), |t| t.to_string()),
        r.params.name,
        r.preset
    );
    let names: Vec<String> = PAPER_COLUMNS
        .iter()
        .map(|&(m, j)| cell_name(m, j))
        .collect();
    let _ = write!(s, "| |");
    for n in &names {
        let _ = write!(s, " {n} |");
    }
    let _ = writeln!(s, "\n|---|{}", "---|".repeat(names.len()));
    let mut notes = String::new();
    for c in &MeasureTable::of_report(r).controllers {
        let label = c.kind.label();
        if c.in_paper {
            s.push_str(&markdown_row(&format!("paper {label}"), &paper_cells(c)));
        }
        let mark = if c.in_paper {
            ""
        } else {
            " (not in the paper)"
        };
        s.push_str(&markdown_row(
            &format!("armlab {label}{mark}"),
            &armlab_cells(c),
        ));
        if let Some(v) = &c.verdicts {
            let cells: Vec<String> = v
                .cells()
                .iter()
                .map(|(_, _, c)| markdown_verdict(c))
                .collect();
            s.push_str(&markdown_row("verdict", &cells));
            for line in departure_lines(v, "").lines() {
                let _ = writeln!(notes, "- {label}: {line}");
            }
        }
    }
    if !notes.is_empty() {
        let _ = writeln!(s, "\n{notes}");
    } else {
        s.push('\n');
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrapping_keeps_every_word_within_the_width() {
        let text = "mse j1 ×0.30: opening transient: 97.0 % of Σe² falls in the first 1 s, \
                    closing the error from q(0); the rest of the run adds 2.7e-6 rad² to the mse";
        let w = wrap(text, 40, "  ", "    ");
        assert!(
            w.lines()
                .all(|l| unicode_width::UnicodeWidthStr::width(l) <= 40),
            "{w}"
        );
        assert!(w.lines().skip(1).all(|l| l.starts_with("    ")));
        let words: Vec<&str> = w.split_whitespace().collect();
        assert_eq!(words, text.split_whitespace().collect::<Vec<_>>());
        assert_eq!(wrap("x", 10, "", ""), "x\n");
        // A word longer than a line stands alone, whole.
        assert_eq!(
            wrap("ab abcdefghij cd", 6, "", " "),
            "ab\n abcdefghij\n cd\n"
        );
    }

    #[test]
    fn the_units_read_as_the_paper_gives_them() {
        let labels = Measure::ALL.map(paper_unit_label);
        assert_eq!(labels, ["1e-4 rad", "1e-3 rad²", "N²m²", "s"]);
        assert_eq!(in_paper_units(Measure::Msse, 8.36e-5), "0.836");
        assert_eq!(
            paper_units_line(),
            format!(
                "{:<24} {:>17}  {:>15}  {:>19}  {:>5}\n",
                "", "(1e-4 rad)", "(1e-3 rad²)", "(N²m²)", "(s)"
            )
        );
    }
}

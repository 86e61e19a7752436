//! The reports as text: the table `armlab run` prints, the paper's tables with armlab's rows and
//! verdicts beside (`armlab paper`), and the same as Markdown (`tables.md`).

use std::fmt::Write as _;

use super::run::{Outcome, Report};
use super::verdict::{Cell, Reason, Verdict, Verdicts};
use crate::fmt;
use crate::sim::metrics::Measure;
use crate::sim::scenario::PaperRow;

/// Formats an optional value with `f`, or "n/a".
pub fn or_na(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map(f).unwrap_or_else(|| "n/a".to_string())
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
    if let Some(file) = &r.params.ctl.fuzzy.file {
        // Numbers from an imported rule base must say so where they are quoted.
        let _ = writeln!(
            s,
            "fuzzy controller: {} (imported, in place of the built-in table)",
            fmt::printable(file)
        );
    }
    let _ = writeln!(
        s,
        "{:<16} {:>5}  {:>11} {:>11}  {:>11} {:>11}  {:>11} {:>11}  {:>7} {:>7}  {:>8}",
        "controller",
        "joint",
        "msse rad",
        "paper",
        "mse rad²",
        "paper",
        "msat N²m²",
        "paper",
        "ts s",
        "paper",
        "clamped"
    );
    for (kind, c) in r.controllers.iter() {
        for j in 0..2 {
            let p = c.paper;
            let e = |v: Option<f64>| or_na(v, |x| format!("{x:.3e}"));
            let pe = |f: fn(&PaperRow) -> f64| p.as_ref().map(f);
            let paper_ts = if j == 0 { pe(|p| p.ts) } else { None };
            let _ = writeln!(
                s,
                "{:<16} {:>5}  {:>11} {:>11}  {:>11} {:>11}  {:>11} {:>11}  {:>7} {:>7}  {:>8}",
                if j == 0 { kind.label() } else { "" },
                j + 1,
                e(c.msse[j]),
                or_dash(p.map(|p| p.msse[j]), |x| format!("{x:.3e}")),
                e(c.mse[j]),
                or_dash(p.map(|p| p.mse[j]), |x| format!("{x:.3e}")),
                or_na(c.msat[j], |x| fmt::fixed(x, 1)),
                or_dash(p.map(|p| p.msat[j]), |x| fmt::fixed(x, 1)),
                or_na(c.ts[j], |x| fmt::fixed(x, 3)),
                or_dash(paper_ts, |x| fmt::fixed(x, 2)),
                c.clamped_steps[j],
            );
        }
        match &c.status {
            Outcome::Diverged { t_s, cause } => {
                let _ = writeln!(s, "  {} DIVERGED at t = {t_s:.3} s: {cause}", kind.label());
            }
            Outcome::Overflow { measures } => {
                let _ = writeln!(
                    s,
                    "  {} OVERFLOW: {} not a finite number (the run did not diverge)",
                    kind.label(),
                    measures.join(", ")
                );
            }
            Outcome::Ok => {}
        }
    }
    if let Some(p) = &r.params.paper {
        let _ = writeln!(s, "paper: {}", p.source);
    }
    s
}

fn or_dash(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map(f).unwrap_or_else(|| "-".to_string())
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
    let _ = writeln!(
        s,
        "{:<24} {:>8} {:>8}  {:>7} {:>7}  {:>9} {:>9}  {:>5}",
        "", "msse j1", "msse j2", "mse j1", "mse j2", "msat j1", "msat j2", "ts"
    );
    let _ = writeln!(
        s,
        "{:<24} {:>17}  {:>15}  {:>19}  {:>5}",
        "", "(1e-4 rad)", "(1e-3 rad²)", "(N²m²)", "(s)"
    );
    for (kind, c) in r.controllers.iter() {
        if let Some(p) = c.paper {
            let _ = writeln!(
                s,
                "{:<24} {:>8} {:>8}  {:>7} {:>7}  {:>9} {:>9}  {:>5}",
                format!("paper   {}", kind.label()),
                fmt::sig3(p.msse[0] * 1e4),
                fmt::sig3(p.msse[1] * 1e4),
                fmt::sig3(p.mse[0] * 1e3),
                fmt::sig3(p.mse[1] * 1e3),
                fmt::sig3(p.msat[0]),
                fmt::sig3(p.msat[1]),
                fmt::sig3(p.ts),
            );
        }
        let na = |v: Option<f64>, k: f64| or_na(v, |x| fmt::sig3(x * k));
        let _ = writeln!(
            s,
            "{:<24} {:>8} {:>8}  {:>7} {:>7}  {:>9} {:>9}  {:>5}{}",
            format!("armlab  {}", kind.label()),
            na(c.msse[0], 1e4),
            na(c.msse[1], 1e4),
            na(c.mse[0], 1e3),
            na(c.mse[1], 1e3),
            na(c.msat[0], 1.0),
            na(c.msat[1], 1.0),
            na(c.ts_max, 1.0),
            if c.paper.is_none() {
                "  (not in the paper)"
            } else {
                ""
            },
        );
        if let Some(v) = &c.verdicts {
            s.push_str(&verdict_row(v));
        }
    }
    s
}

/// `≈ 0.84` or `departs`, for a table cell.
pub fn cell_text(c: &Cell) -> String {
    match (c.verdict, c.ratio) {
        (Verdict::Agrees, Some(r)) => format!("≈ {}", fmt_ratio(r)),
        (Verdict::Agrees, None) => "≈".into(),
        (Verdict::Departs, _) => "departs".into(),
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
/// and measurement.
pub fn departure_lines(v: &Verdicts, indent: &str) -> String {
    let mut s = String::new();
    for (m, joint, c) in v.cells() {
        if c.verdict != Verdict::Departs {
            continue;
        }
        let ratio = c
            .ratio
            .map_or(String::new(), |r| format!(" ×{}", fmt_ratio(r)));
        let _ = writeln!(
            s,
            "{indent}{}{ratio}: {}: {}",
            cell_name(m, joint),
            c.reason.map_or("", Reason::short),
            c.detail.as_deref().unwrap_or("")
        );
    }
    s
}

/// The verdict row under a controller's armlab row in [`crate::report::paper_table`], in its
/// columns (`≈ r` with r = armlab / paper, or `departs`), then one line per departure.
pub fn verdict_row(v: &Verdicts) -> String {
    let t: Vec<String> = v.cells().iter().map(|(_, _, c)| cell_text(c)).collect();
    let mut s = format!(
        "{:<24} {:>8} {:>8}  {:>7} {:>7}  {:>9} {:>9}  {:>5}\n",
        "        verdict", t[0], t[1], t[2], t[3], t[4], t[5], t[6]
    );
    for line in departure_lines(v, "").lines() {
        s.push_str(&wrap(line, TEXT_WIDTH, "          ", "              "));
    }
    s
}

/// The width the departure lines of the text table are wrapped to.
pub const TEXT_WIDTH: usize = 100;

/// `text` wrapped at spaces to `width` characters, the first line after `first`, the others
/// after `rest`; every line ends with a newline. A word longer than a line stands alone.
fn wrap(text: &str, width: usize, first: &str, rest: &str) -> String {
    let mut out = String::new();
    let mut line = first.to_string();
    let mut len = first.chars().count();
    let mut empty = true;
    for word in text.split(' ').filter(|w| !w.is_empty()) {
        let w = word.chars().count();
        if !empty && len + 1 + w > width {
            out.push_str(&line);
            out.push('\n');
            line = rest.to_string();
            len = rest.chars().count();
            empty = true;
        }
        if !empty {
            line.push(' ');
            len += 1;
        }
        line.push_str(word);
        len += w;
        empty = false;
    }
    out.push_str(&line);
    out.push('\n');
    out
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
    let _ = writeln!(
        s,
        "armlab {}. Units as in the paper: msse 1e-4 rad, mse 1e-3 rad², msat N²m², ts s. `≈ r`: \
         within the tolerance (msse, mse: ratio within 1/1.5–1.5; msat: 1/1.1–1.1; ts: ±0.5 s), \
         r = armlab / paper. The reasons are explained in armlab's docs/reproduction.md, \"Verdicts\".\n",
        env!("CARGO_PKG_VERSION")
    );
    for r in reports {
        let table = r.params.paper.as_ref().and_then(|p| p.table);
        let _ = writeln!(
            s,
            "## Table {} — {} (`{}`)\n",
            table.map_or("-".to_string(), |t| t.to_string()),
            r.params.name,
            r.preset
        );
        let _ = writeln!(
            s,
            "| | msse j1 | msse j2 | mse j1 | mse j2 | msat j1 | msat j2 | ts |\n|---|---|---|---|---|---|---|---|"
        );
        let mut notes = String::new();
        for (kind, c) in r.controllers.iter() {
            let na = |v: Option<f64>, k: f64| v.map_or("n/a".to_string(), |x| fmt::sig3(x * k));
            if let Some(p) = c.paper {
                let _ = writeln!(
                    s,
                    "| paper {} | {} | {} | {} | {} | {} | {} | {} |",
                    kind.label(),
                    fmt::sig3(p.msse[0] * 1e4),
                    fmt::sig3(p.msse[1] * 1e4),
                    fmt::sig3(p.mse[0] * 1e3),
                    fmt::sig3(p.mse[1] * 1e3),
                    fmt::sig3(p.msat[0]),
                    fmt::sig3(p.msat[1]),
                    fmt::sig3(p.ts)
                );
            }
            let _ = writeln!(
                s,
                "| armlab {}{} | {} | {} | {} | {} | {} | {} | {} |",
                kind.label(),
                if c.paper.is_none() {
                    " (not in the paper)"
                } else {
                    ""
                },
                na(c.msse[0], 1e4),
                na(c.msse[1], 1e4),
                na(c.mse[0], 1e3),
                na(c.mse[1], 1e3),
                na(c.msat[0], 1.0),
                na(c.msat[1], 1.0),
                na(c.ts_max, 1.0)
            );
            if let Some(v) = &c.verdicts {
                let cells: Vec<String> = v
                    .cells()
                    .iter()
                    .map(|(_, _, c)| match c.verdict {
                        Verdict::Agrees => cell_text(c),
                        Verdict::Departs => format!(
                            "departs ×{}: {}",
                            c.ratio.map_or("–".into(), fmt_ratio),
                            c.reason.map_or("", Reason::short)
                        ),
                    })
                    .collect();
                let _ = writeln!(s, "| verdict | {} |", cells.join(" | "));
                for line in departure_lines(v, "").lines() {
                    let _ = writeln!(notes, "- {}: {line}", kind.label());
                }
            }
        }
        if !notes.is_empty() {
            let _ = writeln!(s, "\n{notes}");
        } else {
            s.push('\n');
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrapping_keeps_every_word_within_the_width() {
        let text = "mse j1 ×0.30: opening transient: 97.0 % of Σe² falls in the first 1 s, \
                    closing the error from q(0); the rest of the run adds 2.7e-6 rad² to the mse";
        let w = wrap(text, 40, "  ", "    ");
        assert!(w.lines().all(|l| l.chars().count() <= 40), "{w}");
        assert!(w.lines().skip(1).all(|l| l.starts_with("    ")));
        let words: Vec<&str> = w.split_whitespace().collect();
        assert_eq!(words, text.split_whitespace().collect::<Vec<_>>());
        assert_eq!(wrap("x", 10, "", ""), "x\n");
    }
}

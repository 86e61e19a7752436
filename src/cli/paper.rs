//! `armlab paper`: the three tabled presets, every controller, the paper's Tables 2–4 beside
//! armlab's (or as JSON).

use super::out::{Exit, emit};
use crate::preset;
use crate::report::{self, Report};
use crate::sim::{ControllerKind, Lab};

/// Runs the three tabled built-in presets with every controller: the paper's two and the
/// ones it does not have; the paper's two carry their verdicts.
pub fn paper_reports() -> Vec<Report> {
    preset::TABLED
        .iter()
        .map(|stem| {
            let text = preset::builtin(stem).expect("tabled presets are built in");
            let mut scn = preset::parse(text).expect("built-in presets are valid");
            scn.lab.controllers = ControllerKind::ALL.to_vec();
            let mut lab = Lab::new(scn);
            let mut evidence = crate::report::verdict::Evidence::new(&lab);
            lab.run_to_end(|s| evidence.push(s));
            let mut rep = Report::new(stem, &lab);
            // The paper has no tv: its tables and JSON have the paper's measures only.
            for (_, c) in rep.controllers.iter_mut() {
                c.tv = [None; 2];
            }
            crate::report::verdict::attach(&mut rep, &evidence);
            rep
        })
        .collect()
}

/// `armlab paper`.
pub fn paper(json: bool) -> Exit {
    let reports = paper_reports();
    let mut out = String::new();
    if json {
        out = serde_json::to_string_pretty(&reports).expect("reports serialise");
        out.push('\n');
    } else {
        out.push_str("The paper's Tables 2–4 beside armlab's replay of the same cases.\n");
        if let Some(p) = reports.first().and_then(|r| r.params.paper.as_ref()) {
            out.push_str(&format!("Paper: {}\n", p.source));
        }
        for r in &reports {
            out.push('\n');
            out.push_str(&report::paper_table(r));
        }
    }
    let status = if reports.iter().any(Report::any_failed) {
        Exit::Diverged
    } else {
        Exit::Success
    };
    emit(&out, status)
}

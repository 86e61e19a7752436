//! Validation against the registry: every number of a scenario in its key's range, and the
//! rules that tie keys together (the step count, the controller set).

use super::registry::all;
use super::value::table_value;
use crate::sim::scenario::MAX_STEPS;
use crate::sim::{ControllerKind, Scenario};

/// Every out-of-range value of a scenario, in schema order: each number against its key's
/// range, plus the rules that tie keys together (the step count, the controller set).
pub fn check(s: &Scenario) -> Vec<(String, String)> {
    let mut out = Vec::new();
    // Each top-level table serialised once, for all of its keys.
    let mut tables: Vec<(&str, Option<toml::Value>)> = Vec::new();
    for p in all() {
        let value = match p.top() {
            "" => p.get(s),
            top => {
                if !tables.iter().any(|(t, _)| *t == top) {
                    tables.push((top, table_value(s, top)));
                }
                let table = tables
                    .iter()
                    .find(|(t, _)| *t == top)
                    .and_then(|(_, v)| v.as_ref());
                p.get_in(table)
            }
        };
        for (path, v) in p.numbers_of(value) {
            let allowed = p.allowed();
            if !v.is_finite() {
                out.push((
                    path,
                    format!(
                        "{} is not a finite number (allowed: {allowed})",
                        crate::fmt::num(v)
                    ),
                ));
            } else if !p.range.allows(v) {
                out.push((
                    path,
                    format!(
                        "{} is out of range (allowed: {allowed})",
                        crate::fmt::num(v)
                    ),
                ));
            }
        }
        if p.path == "sim.duration_s" {
            let (dt, t) = (s.sim.dt_s, s.sim.duration_s);
            if dt > 0.0 && t > 0.0 && dt.is_finite() && t.is_finite() {
                // Both in range on their own; together they must make a run of sane length.
                let n = t / dt;
                if !(0.5..=MAX_STEPS as f64).contains(&n) {
                    out.push((
                        p.path.clone(),
                        format!(
                            "{} s at dt_s = {} s is {n:.3e} steps \
                             (allowed: 1 <= duration_s / dt_s <= {MAX_STEPS})",
                            crate::fmt::num(t),
                            crate::fmt::num(dt)
                        ),
                    ));
                }
            }
        }
        if p.path == "lab.controllers" {
            let k = &s.lab.controllers;
            if k.is_empty() {
                out.push((
                    p.path.clone(),
                    format!(
                        "the set is empty (allowed: one or more of {})",
                        ControllerKind::keys()
                    ),
                ));
            }
            for (i, a) in k.iter().enumerate() {
                if k[..i].contains(a) {
                    out.push((p.path.clone(), format!("`{a}` is listed twice")));
                }
            }
        }
    }
    out
}

//! `armlab run PRESET`: one run of a preset, headless, its measures printed as a table beside
//! the paper's (or as JSON), optionally exported per step; a recorded session (`*.json`,
//! `*.jsonl`) given as the preset is replayed ([`super::replay`]).

use std::path::{Path, PathBuf};

use super::args::RunArgs;
use super::export::csv_sink;
use super::load::load;
use super::out::{Exit, Failed, diag, emit, wrote};
use super::replay::replay;
use crate::preset::Loaded;
use crate::report::rules::RuleCounter;
use crate::report::{self, Report};
use crate::sim::{ControllerKind, Lab, Scenario};

/// `armlab run`.
pub fn run(a: &RunArgs) -> Result<Exit, Failed> {
    let preset = a.preset.as_str();
    if preset.ends_with(".json") || preset.ends_with(".jsonl") {
        return recorded(a);
    }
    let loaded = load(preset, &a.set)?;
    let (rep, exported) = if let Some(dir) = &a.export {
        let (rep, paths) = exported(preset, &loaded, dir, a.force, a.json)?;
        (rep, Some(paths))
    } else {
        // Nothing kept per step: the controllers may run apart, on the cores there are.
        let jobs = a.jobs.map_or_else(default_jobs, usize::from);
        let rep = run_report(preset, &loaded.scenario, a.json, jobs);
        (rep.with_changes(loaded.case().changes), None)
    };
    let mut out = String::new();
    if a.json {
        out = serde_json::to_string_pretty(&rep).expect("a report serialises");
        out.push('\n');
    } else {
        out.push_str(&report::run_table(&rep));
        if let Some(paths) = &exported {
            out.push_str(&wrote(paths));
        }
        // Names from the preset and the command line, shown with control characters escaped.
        out = crate::fmt::printable_lines(&out).into_owned();
    }
    // Results first, on standard output; the diagnostics after them, on standard error.
    if rep.any_failed() {
        let status = emit(&out, Exit::Diverged);
        for f in rep.failures() {
            diag(&f);
        }
        Ok(status)
    } else {
        Ok(emit(&out, Exit::Success))
    }
}

/// An export sidecar or a recorded session given as the preset: replayed, changes at their
/// steps, as `armlab replay` does; `--set` and `--jobs` do not apply.
fn recorded(a: &RunArgs) -> Result<Exit, Failed> {
    let preset = &a.preset;
    if !a.set.is_empty() {
        return Err(Failed::Input(format!(
            "{preset}: a recorded run replays as recorded; --set does not apply (use `armlab replay`)"
        )));
    }
    if a.jobs.is_some() {
        return Err(Failed::Input(format!(
            "{preset}: a recorded run replays in lockstep, as recorded; --jobs does not apply"
        )));
    }
    replay(Path::new(preset), a.json, a.export.as_deref(), a.force)
}

/// The run of `loaded` with every step written into `dir`: its report (with the rule counts
/// when `rules` is set) and the files written.
fn exported(
    preset: &str,
    loaded: &Loaded,
    dir: &Path,
    force: bool,
    rules: bool,
) -> Result<(Report, Vec<PathBuf>), Failed> {
    let mut lab = Lab::new(loaded.scenario.clone());
    let mut sink = csv_sink(&lab, dir, &loaded.stem, force)?;
    // `--json` reports rule usage here too, counted from the same steps.
    let mut counter = rules.then(|| RuleCounter::new(&lab));
    let mut err = None;
    lab.run_to_end(|s| {
        if err.is_none() {
            err = sink.push(s).err();
        }
        if let Some(c) = &mut counter {
            c.push(s);
        }
    });
    if let Some(e) = err {
        return Err(e.into());
    }
    // The sidecar is the run's, whatever is printed: without the rule counts.
    let rep = Report::new(preset, &lab).with_changes(loaded.case().changes);
    let paths = sink.finish(&rep)?;
    match counter {
        Some(c) => Ok((rep.with_rules(c.report()), paths)),
        None => Ok((rep, paths)),
    }
}

/// The report of a whole run of `scenario`, with each fuzzy controller's rule usage when
/// `rules` is set, and no records kept, on up to `jobs` threads. With one job every controller
/// steps in lockstep on the calling thread (the least CPU time: the plants' arithmetic overlaps
/// in one core). With more, the controllers are dealt round-robin into that many groups, each
/// group's lab steps on a thread of its own, and the reports are put together (the least
/// wall-clock time). A plant's arithmetic does not depend on the plants beside it, so every
/// grouping gives the same report bit for bit (tests/sim/determinism.rs). Where a thread cannot be
/// started, its group runs on the calling thread.
pub fn run_report(preset: &str, scenario: &Scenario, rules: bool, jobs: usize) -> Report {
    let one = |kinds: Vec<ControllerKind>| -> Report {
        let mut scn = scenario.clone();
        scn.lab.controllers = kinds;
        let mut lab = Lab::new(scn);
        if rules {
            let mut counter = RuleCounter::new(&lab);
            lab.run_to_end(|s| counter.push(s));
            Report::new(preset, &lab).with_rules(counter.report())
        } else {
            lab.run_to_end(|_| {});
            Report::new(preset, &lab)
        }
    };
    let kinds = Lab::kinds_of(scenario);
    let n = jobs.clamp(1, kinds.len().max(1));
    let groups: Vec<Vec<ControllerKind>> = (0..n)
        .map(|g| kinds.iter().copied().skip(g).step_by(n).collect())
        .collect();
    // The first group on the calling thread, the others each on a thread of its own.
    let mut groups = groups.into_iter();
    let first = groups.next().unwrap_or_default();
    let parts: Vec<Report> = std::thread::scope(|s| {
        let one = &one;
        let started: Vec<_> = groups
            .enumerate()
            .map(|(g, group)| {
                let spawned = std::thread::Builder::new()
                    .name(format!("armlab-run-{}", g + 1))
                    .spawn_scoped(s, {
                        let group = group.clone();
                        move || one(group)
                    });
                (group, spawned)
            })
            .collect();
        let mut parts = vec![one(first)];
        for (group, spawned) in started {
            parts.push(match spawned {
                Ok(h) => h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)),
                Err(_) => one(group),
            });
        }
        parts
    });
    Report::join(preset, scenario, parts)
}

/// Threads `armlab run` and `armlab sweep` use by default: the cores there are.
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

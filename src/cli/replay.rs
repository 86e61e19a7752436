//! `armlab replay FILE`: a recorded session (`tui --record`) or an export's sidecar replayed
//! headless, the same changes at the same steps, its measures printed as `run` prints them;
//! with `--export`, the files an `e` export at the session's last step writes.

use std::path::Path;

use super::export::csv_sink;
use super::out::{Exit, Failed, emit, wrote};
use crate::files::export::{CsvSink, ExportError, ExportPlan, Provenance, Sidecar};
use crate::files::journal::{self, Entry, Event, Journal, JournalError, Replayed};
use crate::preset;
use crate::report::{self, Report};
use crate::sim::{ControllerKind, Lab, Scenario};

/// A journal or an export sidecar, read and parsed; `name` for messages.
pub fn read_session(file: &Path) -> Result<Journal, String> {
    use crate::files::journal::{Header, VERSION};
    let name = file.display();
    let text = journal::read_text(file).map_err(|e| format!("{name}: {e}"))?;
    let first = text.trim_start();
    if first.starts_with('{')
        && !first
            .lines()
            .next()
            .unwrap_or("")
            .contains("armlab_journal")
    {
        // An export sidecar: the run's initial parameters and its changes.
        let mut s = Sidecar::from_json(&text)
            .map_err(|e| format!("{name}: not a journal nor an export sidecar: {e}"))?;
        preset::read_fuzzy(&mut s.initial_params, Path::new(""))
            .map_err(|e| format!("{name}: initial_params: {e}"))?;
        if let Some(p) = preset::validate(&s.initial_params).into_iter().next() {
            return Err(format!("{name}: initial_params: {p}"));
        }
        let mut entries = s.changes;
        entries.push(Entry {
            k: s.steps as u64,
            event: Event::End(true),
        });
        let preset = s.report.preset;
        let stem = preset::stem_of(&preset);
        journal::check_stem(&stem).map_err(|e| format!("{name}: preset {preset:?}: {e}"))?;
        return Ok(Journal {
            cut: None,
            header: Header {
                armlab_journal: VERSION,
                armlab_version: env!("CARGO_PKG_VERSION").into(),
                source: preset,
                stem,
                preset: s.initial_params,
            },
            entries,
        });
    }
    Journal::parse(&text).map_err(|e| format!("{name}: {e}"))
}

/// `armlab replay`.
pub fn replay(file: &Path, json: bool, export: Option<&Path>, force: bool) -> Result<Exit, Failed> {
    let j = read_session(file)?;
    if let Some(dir) = export {
        // Refuse a bad target before the run, as `run --export` does.
        let kinds: Vec<ControllerKind> = Lab::new(j.header.preset.clone()).kinds().collect();
        ExportPlan::new(dir, &j.header.stem, &kinds).check(force)?;
    }
    let (lab, sink) = streamed(&j, export, force)?;
    let lab = lab.map_err(|m| format!("{}: {m}", file.display()))?;
    let changed = preset::Case::of(lab.scenario(), j.last_origin()).changes;
    let rep = Report::new(&j.header.source, &lab).with_changes(changed);
    let mut out = String::new();
    if let Some(sink) = sink {
        // The run's values at its last t = 0 and its changes since, for the sidecar.
        let (initial, changes) = since_last_start(&j);
        let session = Provenance {
            initial_params: &initial,
            changes: &changes,
        };
        let paths = sink.finish_with(&rep, Some(&session))?;
        if !json {
            out.push_str(&wrote(&paths));
        }
    }
    let mut text = if json {
        let mut t = serde_json::to_string_pretty(&rep).expect("a report serialises");
        t.push('\n');
        t
    } else {
        report::run_table(&rep)
    };
    text.push_str(&out);
    let status = if rep.any_diverged() {
        Exit::Diverged
    } else {
        Exit::Success
    };
    let status = emit(&text, status);
    if let Some(line) = j.cut {
        super::out::warn(&journal::cut_short(file, line, j.entries.len()));
    }
    Ok(status)
}

/// Replays `j`, every step written into `export` as it is taken: the lab at the end (or why
/// the journal could not be replayed) and the export, not finished yet.
///
/// The export streams, as `run --export` does (no step cap, no step kept in memory); a
/// restart in the journal drops what was written so far (its part files go with it) and
/// starts again, so the files hold the run since the last t = 0.
fn streamed(
    j: &Journal,
    export: Option<&Path>,
    force: bool,
) -> Result<(Result<Lab, JournalError>, Option<CsvSink>), ExportError> {
    let mut sink: Option<CsvSink> = None;
    let mut failed: Option<ExportError> = None;
    let lab = journal::replay(j, |lab, r| {
        let Some(dir) = export else { return };
        if failed.is_some() {
            return;
        }
        match r {
            Replayed::Step(step) => {
                if sink.is_none() {
                    match csv_sink(lab, dir, &j.header.stem, force) {
                        Ok(s) => sink = Some(s),
                        Err(e) => {
                            failed = Some(e);
                            return;
                        }
                    }
                }
                if let Some(s) = sink.as_mut()
                    && let Err(e) = s.push(step)
                {
                    failed = Some(e);
                }
            }
            Replayed::Restart => sink = None,
        }
    });
    match failed {
        Some(e) => Err(e),
        None => Ok((lab, sink)),
    }
}

/// The parameters of `j`'s run at its last t = 0 (a reset, another preset opened) and the
/// changes made since, up to its end.
fn since_last_start(j: &Journal) -> (Scenario, Vec<Entry>) {
    let mut initial = j.header.preset.clone();
    let mut cur = initial.clone();
    let mut changes = Vec::new();
    for e in &j.entries {
        match &e.event {
            Event::Set(s) => {
                if let Ok(o) = crate::schema::Override::parse(s) {
                    let _ = o.apply(&mut cur);
                }
                changes.push(e.clone());
            }
            Event::Reset(_) => {
                initial = cur.clone();
                changes.clear();
            }
            Event::Open(s) => {
                cur = (**s).clone();
                initial = cur.clone();
                changes.clear();
            }
            Event::End(_) => break,
            Event::Export(_) => {}
        }
    }
    (initial, changes)
}

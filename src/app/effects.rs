//! The workbench's dealings with the world: the effects it asks for (an export, the preset
//! list, a preset to open or to save, leaving) and what it makes of their results.

use std::path::PathBuf;

use super::action::Effect;
use super::view::{Leave, Overlay};
use super::workbench::App;
use crate::files::journal::Event;
use crate::preset::{Loaded, PresetEntry, Source};

impl App {
    /// Exports the run so far (unless one is still being written, or nothing ran yet).
    pub(super) fn export(&mut self) -> Vec<Effect> {
        if self.exporting().is_some() {
            self.say("an export is still being written: e ignored", false);
            return Vec::new();
        }
        if self.log().is_empty() {
            self.say("nothing to export yet: run or step first", true);
            return Vec::new();
        }
        let stem = if self.tuned() {
            format!("{}-tuned", self.stem())
        } else {
            self.stem().to_string()
        };
        let dir = self.config.export_dir.clone();
        let job = self.session_mut().start_export(dir, stem);
        self.say("exporting…", false);
        vec![Effect::Export(Box::new(job))]
    }

    /// An export finished: which files hold what, or why it failed. The journal records the
    /// stem of the files actually written (`case1-m2-3-tuned-2` when `-tuned` was taken), once
    /// they are in place.
    pub(super) fn export_done(&mut self, result: Result<Vec<PathBuf>, String>) -> Vec<Effect> {
        let Some(job) = self.session_mut().finish_export() else {
            return Vec::new();
        };
        let mut out = Vec::new();
        match result {
            Ok(paths) => {
                if let Some(stem) = written_stem(&paths) {
                    out = self.record_effect(Event::Export(stem));
                }
                let (n, total) = job.steps;
                let t = n.saturating_sub(1) as f64 * self.lab().scenario().sim.dt_s;
                let shown = paths
                    .first()
                    .and_then(|p| {
                        let name = p.file_name()?.to_string_lossy().into_owned();
                        let stem = name.rsplit_once('-').map(|(s, _)| s.to_string())?;
                        Some(p.with_file_name(format!("{stem}-*.csv")))
                    })
                    .unwrap_or_default();
                let text = if (n as u64) < total {
                    // The history is full: the CSVs hold the first steps only, while the
                    // sidecar's measures (from the live lab) cover the whole run so far.
                    format!(
                        "exported the first {n} of {total} steps (t ≤ {t:.3} s; history full; \
                         the .meta.json measures are of all {total}) to {} + .meta.json",
                        shown.display()
                    )
                } else {
                    format!(
                        "exported {n} steps (t ≤ {t:.3} s) to {} + .meta.json",
                        shown.display()
                    )
                };
                self.say(text, false);
            }
            Err(e) => self.say(format!("export failed: {e}"), true),
        }
        out
    }

    /// The stem `w` saves under: the preset's, `-tuned` once (`case1-m2-3-tuned`; the edge
    /// takes `-tuned-2`, … when it is taken).
    pub fn save_stem(&self) -> String {
        format!("{}-tuned", self.stem().trim_end_matches("-tuned"))
    }

    /// Saves the current parameters as [`App::save_stem`] in the preset folder.
    pub(super) fn save(&mut self) -> Vec<Effect> {
        let Some(dir) = self.config.preset_dir.clone() else {
            self.view.after_save = None;
            self.say("save: this session has no preset folder", true);
            return Vec::new();
        };
        let stem = self.save_stem();
        self.say("saving…", false);
        vec![Effect::SavePreset {
            dir,
            stem,
            text: self.preset_text(),
        }]
    }

    /// A save finished: noted as saved, and whatever waited for it goes on.
    pub(super) fn saved_as(&mut self, r: Result<PathBuf, String>) -> Vec<Effect> {
        match r {
            Ok(path) => {
                self.session_mut().mark_saved();
                self.say(
                    format!(
                        "saved the current parameters as {} (armlab run {} replays them from t = 0)",
                        path.display(),
                        path.display()
                    ),
                    false,
                );
                match self.view.after_save.take() {
                    Some(then) => self.leave(then),
                    None => Vec::new(),
                }
            }
            Err(e) => {
                self.view.after_save = None;
                self.say(format!("save failed: {e}"), true);
                Vec::new()
            }
        }
    }

    /// Quits or opens another preset, asking first when there is unsaved tuning.
    pub(super) fn leave_or_ask(&mut self, then: Leave) -> Vec<Effect> {
        if self.unsaved() {
            self.view.overlay = Overlay::Leave { then };
            Vec::new()
        } else {
            self.leave(then)
        }
    }

    /// Quits, or asks for the preset to open.
    pub(super) fn leave(&mut self, then: Leave) -> Vec<Effect> {
        self.view.overlay = Overlay::None;
        match then {
            Leave::Quit => {
                let out = self.record_effect(Event::End(true));
                self.quit = true;
                out
            }
            Leave::Open(source) => {
                self.view.from_map = false;
                vec![Effect::LoadPreset(source)]
            }
            Leave::OpenPoint { preset, set } => {
                // Esc in the point's run goes back to the map.
                self.view.from_map = true;
                vec![Effect::LoadPoint { preset, set }]
            }
        }
    }

    /// The leave dialog's "save": save, and leave once the save succeeded.
    pub(super) fn save_and_leave(&mut self, then: Leave) -> Vec<Effect> {
        self.view.after_save = Some(then);
        self.view.overlay = Overlay::None;
        self.save()
    }

    /// The preset list arrived: the picker opens on the preset open now.
    pub(super) fn open_picker(&mut self, entries: Vec<PresetEntry>) {
        let stem = self.stem();
        let cursor = entries
            .iter()
            .position(|e| match &e.source {
                Source::Builtin(s) => *s == stem,
                Source::File(p) => p.file_stem().is_some_and(|s| s == stem),
            })
            .unwrap_or(0);
        self.view.overlay = Overlay::Picker { entries, cursor };
    }

    /// Opens the picker's selected entry (asking first about unsaved tuning).
    pub(super) fn confirm_picker(&mut self) -> Vec<Effect> {
        let Overlay::Picker { entries, cursor } = &self.view.overlay else {
            return Vec::new();
        };
        let Some(entry) = entries.get(*cursor).cloned() else {
            return Vec::new();
        };
        self.view.overlay = Overlay::None;
        self.leave_or_ask(Leave::Open(entry.source))
    }

    /// A preset arrived: the workbench runs it from t = 0, or says why it cannot.
    pub(super) fn preset_loaded(&mut self, result: Result<Loaded, String>) -> Vec<Effect> {
        match result {
            Ok(l) => {
                let source = l.source.clone();
                let scn = l.scenario.clone();
                self.load(l);
                self.say(format!("opened {source}"), false);
                self.record_effect(Event::Open(Box::new(scn)))
            }
            Err(msg) => {
                let first = msg.lines().next().unwrap_or("").to_string();
                self.say(format!("cannot open: {first}"), true);
                Vec::new()
            }
        }
    }

    /// Shows or hides the controller at `cursor`; the last one shown stays.
    pub(super) fn toggle_shown(&mut self, cursor: usize) {
        let Some(kind) = self.lab().kinds().nth(cursor) else {
            return;
        };
        let shown = self.shown().len();
        if !self.view.toggle_hidden(kind, shown) {
            self.say("at least one controller stays shown", false);
        }
    }
}

/// The stem an export's files were written under: its sidecar's name without `.meta.json`.
fn written_stem(paths: &[PathBuf]) -> Option<String> {
    paths.iter().find_map(|p| {
        let name = p.file_name()?.to_str()?;
        name.strip_suffix(".meta.json").map(str::to_string)
    })
}

//! `armlab figures`: a preset's figures as SVG and/or PNG files in a folder, or (`--paper`) the
//! three tabled cases' figures with `tables.md`, the verdict tables. Written like exports: the
//! targets are checked before anything runs, then every file goes to a temporary file in the
//! folder and is renamed into place, all or nothing, never replacing a file without `--force`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::ValueEnum;

use super::{EXIT_DIVERGED, emit, fail, load, paper_reports};
use crate::export::{check_targets, write_files};
use crate::figures::{self, FigureData, Format, Options};
use crate::preset;
use crate::sim::{ControllerKind, Scenario};

/// The name of the verdict tables `--paper` writes beside the figures.
pub const TABLES_FILE: &str = "tables.md";

/// File formats offered on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    /// SVG only.
    Svg,
    /// PNG only.
    Png,
    /// SVG and PNG.
    Both,
}

impl From<FormatArg> for Format {
    fn from(f: FormatArg) -> Format {
        match f {
            FormatArg::Svg => Format::Svg,
            FormatArg::Png => Format::Png,
            FormatArg::Both => Format::Both,
        }
    }
}

/// What to draw: one preset, or the paper's three tabled cases.
#[derive(Debug, Clone)]
pub enum Source<'a> {
    /// A preset file or built-in stem, with `--set` overrides.
    Preset {
        /// The preset as given.
        preset: &'a str,
        /// `--set KEY=VALUE` arguments.
        set: &'a [String],
    },
    /// The three tabled presets with every controller, as `armlab paper` runs them.
    Paper,
}

/// One figure set to make: its stem and the scenario to run.
struct Job {
    stem: String,
    scenario: Scenario,
}

impl Job {
    fn with_fnn(&self) -> bool {
        let set = &self.scenario.lab.controllers;
        set.is_empty() || set.contains(&ControllerKind::FuzzyFnn)
    }
}

/// `armlab figures`.
pub fn run(source: Source<'_>, out: &Path, format: FormatArg, size: &str, force: bool) -> ExitCode {
    let size = match figures::parse_size(size) {
        Ok(s) => s,
        Err(e) => return fail(&format!("--size: {e}")),
    };
    let jobs = match jobs(&source) {
        Ok(j) => j,
        Err(m) => return fail(&m),
    };
    let format = Format::from(format);
    // Refuse a bad target before running anything.
    let mut names: Vec<String> = jobs
        .iter()
        .flat_map(|j| figures::file_names(&j.stem, j.with_fnn(), format))
        .collect();
    if matches!(source, Source::Paper) {
        names.push(TABLES_FILE.to_string());
    }
    let paths: Vec<PathBuf> = names.iter().map(|n| out.join(n)).collect();
    if let Err(e) = check_targets(out, &paths, force) {
        return fail(&e.to_string());
    }
    let opts = Options { format, size };
    let mut files = Vec::with_capacity(names.len());
    let mut diverged = Vec::new();
    for job in &jobs {
        let data = FigureData::from_lab_run(&job.scenario, &job.stem);
        for c in &data.controllers {
            if let Some(t) = c.diverged_at_s {
                diverged.push(format!(
                    "{}: {} diverged at t = {t:.3} s",
                    job.stem, c.label
                ));
            }
        }
        match figures::render(&data, &opts) {
            Ok(f) => files.extend(f),
            Err(e) => return fail(&format!("{}: {e}", job.stem)),
        }
    }
    if matches!(source, Source::Paper) {
        let md = crate::verdict::markdown(&paper_reports());
        files.push((TABLES_FILE.to_string(), md.into_bytes()));
    }
    let written = match write_files(out, &files, force) {
        Ok(p) => p,
        Err(e) => return fail(&e.to_string()),
    };
    let mut text = String::new();
    for p in &written {
        text.push_str(&format!("wrote {}\n", p.display()));
    }
    let status = if diverged.is_empty() {
        ExitCode::SUCCESS
    } else {
        for d in &diverged {
            eprintln!("error: {d} (drawn up to there)");
        }
        ExitCode::from(EXIT_DIVERGED)
    };
    emit(&text, status)
}

fn jobs(source: &Source<'_>) -> Result<Vec<Job>, String> {
    match source {
        Source::Preset { preset, set } => {
            let loaded = load(preset, set)?;
            Ok(vec![Job {
                stem: loaded.stem,
                scenario: loaded.scenario,
            }])
        }
        Source::Paper => preset::TABLED
            .iter()
            .map(|stem| {
                let text = preset::builtin(stem)
                    .ok_or_else(|| format!("{stem}: the tabled preset is not built in"))?;
                let mut scn =
                    preset::parse(text).map_err(|e| crate::presets::preset_message(stem, &e))?;
                scn.lab.controllers = ControllerKind::ALL.to_vec();
                Ok(Job {
                    stem: stem.to_string(),
                    scenario: scn,
                })
            })
            .collect(),
    }
}

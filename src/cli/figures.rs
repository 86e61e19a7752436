//! `armlab figures`: a preset's figures as SVG and/or PNG files in a folder, (`--paper`) the
//! three tabled cases' figures with `tables.md`, the verdict tables, or (`--sweep FILE.csv`) a
//! sweep's robustness maps or Monte Carlo distribution. Written like exports: the targets are
//! checked before anything runs, then every file goes to a temporary file in the folder and is
//! renamed into place, all or nothing, never replacing a file without `--force`.

use std::path::{Path, PathBuf};

use super::args::FiguresArgs;
use super::load::load;
use super::out::{Exit, Failed, emit, wrote};
use super::paper::paper_reports;
use crate::app::map::{MapMeasure, MapState, Shown};
use crate::figures::{
    self, FigureData, FigureOptions, Format, MapCell, PaperCase, PaperSet, SweepAxis, SweepData,
    SweepDistribution, SweepMap, SweepShape,
};
use crate::files::export::{check_targets, write_files};
use crate::preset;
use crate::sim::metrics::Measure;
use crate::sim::{ControllerKind, Scenario};
use crate::sweep::table::SweepTable;

/// The name of the verdict tables `--paper` writes beside the figures.
pub const TABLES_FILE: &str = "tables.md";

/// The presets of each of the paper's cases, overlaid in its figure set (`--paper`), in legend
/// order: the payloads of case 1 and the disturbances of case 2, the tabled ones among them.
pub const PAPER_CASES: [(PaperCase, &[&str]); 2] = [
    (
        PaperCase::Payload,
        &["case1-m2-2", "case1-m2-3", "case1-m2-5", "case1-m2-7"],
    ),
    (
        PaperCase::Disturbance,
        &["case2-b50", "case2-b100", "case2-b150"],
    ),
];

/// What to draw: one preset, or the paper's three tabled cases.
#[derive(Debug, Clone)]
pub enum FigureSource<'a> {
    /// A preset file or built-in stem, with `--set` overrides.
    Preset {
        /// The preset as given.
        preset: &'a str,
        /// `--set KEY=VALUE` arguments.
        set: &'a [String],
    },
    /// The three tabled presets with every controller, as `armlab paper` runs them.
    Paper,
    /// A sweep CSV (`armlab sweep … --out FILE.csv`) with its sidecar beside it.
    Sweep(&'a Path),
}

impl<'a> FigureSource<'a> {
    /// What the arguments of `armlab figures` ask to draw: `--sweep`, else a preset, else
    /// `--paper` (clap lets only one through).
    pub fn of(a: &'a FiguresArgs) -> FigureSource<'a> {
        match (&a.preset, a.paper, &a.sweep) {
            (_, _, Some(csv)) => FigureSource::Sweep(csv),
            (Some(p), false, None) => FigureSource::Preset {
                preset: p,
                set: &a.set,
            },
            _ => FigureSource::Paper,
        }
    }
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
pub fn run(a: &FiguresArgs) -> Result<Exit, Failed> {
    let source = FigureSource::of(a);
    let (out, force) = (a.out.as_path(), a.force);
    let size = figures::parse_size(&a.size).map_err(|e| format!("--size: {e}"))?;
    if let Some(history) = &a.tune {
        return super::tune::figures(history, out, Format::from(a.format), size, force);
    }
    if let FigureSource::Sweep(csv) = source {
        return sweep(csv, out, Format::from(a.format), size, force);
    }
    let jobs = jobs(&source)?;
    let format = Format::from(a.format);
    // Refuse a bad target before running anything.
    let mut names: Vec<String> = jobs
        .iter()
        .flat_map(|j| figures::file_names(&j.stem, j.with_fnn(), format))
        .collect();
    let paper = matches!(source, FigureSource::Paper);
    let keys: Vec<&str> = ControllerKind::ALL.iter().map(|k| k.key()).collect();
    if paper {
        let cases = PAPER_CASES.map(|(c, _)| c);
        names.extend(figures::paper_file_names(&cases, &keys, format));
        names.push(TABLES_FILE.to_string());
    }
    let paths: Vec<PathBuf> = names.iter().map(|n| out.join(n)).collect();
    check_targets(out, &paths, force)?;
    let opts = FigureOptions { format, size };
    let mut files = Vec::with_capacity(names.len());
    let mut diverged = Vec::new();
    let mut runs = Vec::with_capacity(jobs.len());
    for job in &jobs {
        let data = run_job(job, &mut diverged);
        let rendered = figures::render(&data, &opts).map_err(|e| format!("{}: {e}", job.stem))?;
        files.extend(rendered);
        runs.push(data);
    }
    if paper {
        let sets = paper_sets(runs, &mut diverged)?;
        files.extend(figures::render_paper(&sets, &opts).map_err(|e| format!("--paper: {e}"))?);
        let md = crate::report::table::markdown(&paper_reports());
        files.push((TABLES_FILE.to_string(), md.into_bytes()));
    }
    let written = write_files(out, &files, force)?;
    let text = wrote(&written);
    let status = if diverged.is_empty() {
        Exit::Success
    } else {
        for d in &diverged {
            super::out::diag(d);
        }
        Exit::Diverged
    };
    Ok(emit(&text, status))
}

/// Runs `job` for its figures, adding a line to `diverged` for each controller that diverged
/// or overflowed.
fn run_job(job: &Job, diverged: &mut Vec<String>) -> FigureData {
    let (data, lab) = FigureData::from_lab(&job.scenario, &job.stem);
    for c in &data.controllers {
        if let Some(t) = c.diverged_at_s {
            diverged.push(format!(
                "{}: {} diverged at t = {t:.3} s (drawn up to there)",
                job.stem, c.label
            ));
        }
    }
    diverged.extend(overflowed(&job.stem, &lab));
    data
}

/// The paper's figure set: every preset of [`PAPER_CASES`] with every controller, the runs of
/// the tabled presets (`tabled`, already made) reused. Each is labelled by its preset name's
/// part after the comma (`m2 = 3 kg`), with its table when the paper tables it.
fn paper_sets(
    tabled: Vec<FigureData>,
    diverged: &mut Vec<String>,
) -> Result<Vec<PaperSet>, String> {
    let mut sets = Vec::with_capacity(PAPER_CASES.len());
    for (case, stems) in PAPER_CASES {
        let mut runs = Vec::with_capacity(stems.len());
        for &stem in stems {
            let data = match tabled.iter().find(|d| d.stem == stem) {
                Some(d) => d.clone(),
                None => run_job(&paper_job(stem)?, diverged),
            };
            let name = data.preset_name.rsplit(", ").next().unwrap_or(stem);
            let label = match data.paper_table {
                Some(t) => format!("{name} (Table {t})"),
                None => name.to_string(),
            };
            runs.push((label, data));
        }
        sets.push(PaperSet { case, runs });
    }
    Ok(sets)
}

/// The built-in preset `stem` with every controller, as `armlab paper` runs it.
fn paper_job(stem: &str) -> Result<Job, String> {
    let text = preset::builtin(stem)
        .ok_or_else(|| format!("{stem}: the paper's preset is not built in"))?;
    let mut scn = preset::parse(text).map_err(|e| crate::preset::preset_message(stem, &e))?;
    scn.lab.controllers = ControllerKind::ALL.to_vec();
    Ok(Job {
        stem: stem.to_string(),
        scenario: scn,
    })
}

/// The `error:` lines for the controllers of `lab` whose measures overflowed (the run did not
/// diverge; `armlab run` reports them as `OVERFLOW` and exits 3, and so does `figures`).
fn overflowed(stem: &str, lab: &crate::sim::Lab) -> Vec<String> {
    use crate::report::Outcome;
    let report = crate::report::Report::new(stem, lab);
    report
        .controllers
        .iter()
        .filter_map(|(kind, c)| match &c.status {
            Outcome::Overflow { measures } => Some(format!(
                "{stem}: {}: {} not a finite number (overflow; the run did not diverge)",
                kind.label(),
                measures.join(", ")
            )),
            _ => None,
        })
        .collect()
}

/// `armlab figures --sweep FILE.csv`.
fn sweep(
    csv: &Path,
    out: &Path,
    format: Format,
    size: (u32, u32),
    force: bool,
) -> Result<Exit, Failed> {
    let table = SweepTable::load(csv).map_err(|e| Failed::Input(e.to_string()))?;
    if table.rows.is_empty() {
        return Err(Failed::Input(format!(
            "{}: the sweep has no rows yet",
            csv.display()
        )));
    }
    let data = sweep_data(&table, csv);
    let names = figures::sweep_file_names(&data, format);
    let paths: Vec<PathBuf> = names.iter().map(|n| out.join(n)).collect();
    check_targets(out, &paths, force)?;
    let files = figures::render_sweep(&data, &FigureOptions { format, size })
        .map_err(|e| format!("{}: {e}", csv.display()))?;
    let written = write_files(out, &files, force)?;
    Ok(emit(&wrote(&written), Exit::Success))
}

/// The measure the sweep figures draw: msse, the paper's robustness measure.
const SWEEP_MEASURE: MapMeasure = MapMeasure::Paper(Measure::Msse);

/// What a sweep CSV shows, ready to draw: for a grid, msse per controller and joint over the
/// first two `--vary` keys (the worst run of each cell) and computed torque's over fuzzy +
/// FNN's when both ran; for a Monte Carlo sweep without `--vary`, the sorted msse per
/// controller. `csv` names the output files (its stem).
pub fn sweep_data(table: &SweepTable, csv: &Path) -> SweepData {
    let spec = &table.meta.spec;
    let how = how(&table.meta.spec);
    let mut state = MapState::new(table);
    state.measure = SWEEP_MEASURE;
    state.log = true;
    let shape = if table.is_grid() {
        grid(table, &mut state)
    } else {
        distribution(table, &mut state)
    };
    SweepData {
        name: table.name.clone(),
        stem: csv
            .file_stem()
            .map_or_else(|| "sweep".to_string(), |s| s.to_string_lossy().into_owned()),
        preset: spec.preset.clone(),
        measure: SWEEP_MEASURE.name().to_string(),
        unit: SWEEP_MEASURE.unit().to_string(),
        runs: table.rows.len(),
        runs_planned: table.meta.runs,
        how: if how.is_empty() {
            "one run".into()
        } else {
            how.join(" ")
        },
        shape,
    }
}

/// How the sweep was made, as its flags: `--vary …`, `--samples N --seed S`, the `--dist`
/// laws themselves when they are few, else how many.
fn how(spec: &crate::sweep::spec::Spec) -> Vec<String> {
    let mut how: Vec<String> = spec
        .vary
        .iter()
        .map(|v| format!("--vary {}", v.arg))
        .collect();
    if let Some(n) = spec.samples {
        how.push(format!("--samples {n} --seed {}", spec.seed));
    }
    match spec.dist.len() {
        0 => {}
        1..=3 => how.extend(spec.dist.iter().map(|d| format!("--dist {}", d.arg))),
        n => how.push(format!("{n} --dist laws")),
    }
    how
}

/// A grid's maps: msse per controller and joint over the first two `--vary` keys, and the
/// ratio of computed torque's over fuzzy + FNN's when both ran.
fn grid(table: &SweepTable, state: &mut MapState) -> SweepShape {
    let kinds = &table.columns.kinds;
    let (xa, ya) = table.axes();
    let axis = |v: &crate::sweep::spec::Vary| SweepAxis {
        name: axis_name(&v.key),
        values: v.values.clone(),
    };
    let mut shown: Vec<Shown> = kinds.iter().map(|&k| Shown::Controller(k)).collect();
    if kinds.contains(&ControllerKind::FuzzyFnn) && kinds.contains(&ControllerKind::ComputedTorque)
    {
        shown.push(Shown::Ratio);
    }
    let maps = shown
        .into_iter()
        .map(|s| {
            state.shown = s;
            let cells = [0, 1].map(|j| {
                state.joint = j;
                state
                    .cells(table)
                    .into_iter()
                    .map(|col| col.into_iter().map(|(c, _)| c).collect())
                    .collect()
            });
            sweep_map(s, cells)
        })
        .collect();
    SweepShape::Grid {
        x: xa.map(axis).unwrap_or(SweepAxis {
            name: String::new(),
            values: vec![],
        }),
        y: ya.map(axis),
        runs_per_cell: table.runs_per_cell(),
        maps,
    }
}

/// One map of a grid: what `shown` is, named and with its unit, over `cells` per joint.
fn sweep_map(shown: Shown, cells: [Vec<Vec<MapCell>>; 2]) -> SweepMap {
    let (key, what, unit, ratio) = match shown {
        Shown::Controller(k) => (
            k.key().to_string(),
            format!("{} {}", k.label(), SWEEP_MEASURE.name()),
            SWEEP_MEASURE.unit().to_string(),
            false,
        ),
        Shown::Ratio => (
            "ratio".to_string(),
            format!(
                "computed torque's {m} over fuzzy + FNN's",
                m = SWEEP_MEASURE.name()
            ),
            "×".to_string(),
            true,
        ),
    };
    SweepMap {
        key,
        what,
        unit,
        ratio,
        cells,
    }
}

/// A Monte Carlo sweep without `--vary`: each controller's sorted msse per joint (the finite
/// values) and how many of its runs diverged.
fn distribution(table: &SweepTable, state: &mut MapState) -> SweepShape {
    let controllers = table
        .columns
        .kinds
        .iter()
        .map(|&k| {
            state.shown = Shown::Controller(k);
            let mut diverged = 0;
            let values = [0, 1].map(|j| {
                state.joint = j;
                let sorted = state.sorted(table);
                diverged = sorted
                    .iter()
                    .filter(|(c, _)| matches!(c, MapCell::Diverged))
                    .count();
                sorted
                    .into_iter()
                    .filter_map(|(c, _)| match c {
                        MapCell::Value(v) if v.is_finite() => Some(v),
                        _ => None,
                    })
                    .collect()
            });
            SweepDistribution {
                key: k.key().to_string(),
                label: k.label().to_string(),
                values,
                diverged,
            }
        })
        .collect();
    SweepShape::Distribution { controllers }
}

/// The axis name with its unit: `plant.m2 (kg)`.
fn axis_name(key: &str) -> String {
    match crate::schema::Key::parse(key) {
        Ok(k) if !k.param.unit.is_empty() => format!("{key} ({})", k.param.unit),
        _ => key.to_string(),
    }
}

fn jobs(source: &FigureSource<'_>) -> Result<Vec<Job>, String> {
    match source {
        FigureSource::Preset { preset, set } => {
            let loaded = load(preset, set)?;
            Ok(vec![Job {
                stem: loaded.stem,
                scenario: loaded.scenario,
            }])
        }
        FigureSource::Sweep(_) => Ok(vec![]),
        FigureSource::Paper => preset::TABLED.iter().map(|stem| paper_job(stem)).collect(),
    }
}

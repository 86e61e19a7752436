//! The headless command line: `armlab run`, `armlab paper`. Reads files, prints, exits with a
//! status: 0 ok, 2 bad input (preset, flags, export target), 3 a controller diverged.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

use crate::export::{CsvSink, ExportPlan};
use crate::preset::{self, PresetError};
use crate::report::{self, Report};
use crate::sim::{Lab, Scenario};

/// Exit status for bad input.
pub const EXIT_BAD_INPUT: u8 = 2;
/// Exit status when a controller diverged.
pub const EXIT_DIVERGED: u8 = 3;

/// armlab: a terminal lab workbench for 2-link robot-arm control.
#[derive(Debug, Parser)]
#[command(name = "armlab", version, about, long_about = None)]
pub struct Cli {
    /// What to do; without one, the workbench opens on the built-in default preset.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Options of the workbench (when no command is given).
    #[command(flatten)]
    pub tui: TuiArgs,
}

/// Options of the live workbench.
#[derive(Debug, Clone, clap::Args)]
pub struct TuiArgs {
    /// Frames drawn per second at most.
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(1..=120))]
    pub fps: u32,
    /// Plot marker: braille is finest; dot or block for fonts without Braille.
    #[arg(long, value_enum, default_value_t = MarkerArg::Braille)]
    pub marker: MarkerArg,
}

/// Plot markers offered on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MarkerArg {
    /// Braille patterns (2×4 dots a cell).
    Braille,
    /// A plain dot a cell.
    Dot,
    /// Half blocks.
    Block,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Replay a preset headless and print its measures beside the paper's.
    Run {
        /// A preset file, or the stem of a built-in preset (e.g. case1-m2-3).
        preset: String,
        /// Print one JSON object instead of the table.
        #[arg(long)]
        json: bool,
        /// Also write per-step CSV files and a metadata sidecar into this folder.
        #[arg(long, value_name = "DIR")]
        export: Option<PathBuf>,
        /// Replace existing export files.
        #[arg(long, requires = "export")]
        force: bool,
    },
    /// Run the three tabled presets and print the paper's Tables 2–4 beside armlab's.
    Paper {
        /// Print JSON instead of tables.
        #[arg(long)]
        json: bool,
    },
    /// Open the live workbench on a preset.
    Tui {
        /// A preset file or built-in stem; the default is case1-m2-3.
        preset: Option<String>,
        /// Workbench options.
        #[command(flatten)]
        args: TuiArgs,
    },
}

/// A preset as loaded: where from, its stem, and the scenario.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// How the user named it.
    pub source: String,
    /// File stem, for export names.
    pub stem: String,
    /// The validated scenario.
    pub scenario: Scenario,
}

/// Reads and validates a preset given as a path or a built-in stem. The error is the whole
/// message to print after `error: `.
pub fn load_preset(arg: &str) -> Result<Loaded, String> {
    let path = Path::new(arg);
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| arg.to_string());
    let (text, source) = if path.is_file() {
        match std::fs::read_to_string(path) {
            Ok(t) => (t, arg.to_string()),
            Err(e) => return Err(format!("{arg}: cannot read: {e}")),
        }
    } else if let Some(t) = bare_stem(arg).and_then(preset::builtin) {
        (t.to_string(), format!("{arg} (built-in)"))
    } else if path.exists() {
        return Err(format!("{arg}: not a file"));
    } else {
        let names: Vec<&str> = preset::BUILTIN.iter().map(|(s, _)| *s).collect();
        return Err(format!(
            "{arg}: no such file, and no built-in preset of that name (built-in: {})",
            names.join(", ")
        ));
    };
    let scenario = preset::parse(&text).map_err(|e| preset_message(arg, &e))?;
    Ok(Loaded {
        source,
        stem,
        scenario,
    })
}

fn bare_stem(arg: &str) -> Option<&str> {
    if arg.contains('/') || arg.contains('\\') {
        return None;
    }
    Some(arg.strip_suffix(".toml").unwrap_or(arg))
}

/// `<file>: line L, column C: …` or one line per invalid key, each prefixed with the file.
pub fn preset_message(file: &str, e: &PresetError) -> String {
    match e {
        PresetError::Syntax { .. } => format!("{file}: {e}"),
        PresetError::Invalid(list) => list
            .iter()
            .map(|i| format!("{file}: {i}"))
            .collect::<Vec<_>>()
            .join("\nerror: "),
    }
}

fn fail(msg: &str) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(EXIT_BAD_INPUT)
}

/// `armlab run`.
pub fn run(preset: &str, json: bool, export: Option<&Path>, force: bool) -> ExitCode {
    let loaded = match load_preset(preset) {
        Ok(l) => l,
        Err(m) => return fail(&m),
    };
    let mut lab = Lab::new(loaded.scenario.clone());
    let exported = if let Some(dir) = export {
        let plan = ExportPlan::new(dir, &loaded.stem);
        let mut sink = match CsvSink::create(plan, force) {
            Ok(s) => s,
            Err(e) => return fail(&e.to_string()),
        };
        let mut err = None;
        lab.run_to_end(|s| {
            if err.is_none() {
                err = sink.push(s).err();
            }
        });
        if let Some(e) = err {
            return fail(&e.to_string());
        }
        let rep = Report::new(preset, &lab);
        match sink.finish(&rep) {
            Ok(paths) => Some(paths),
            Err(e) => return fail(&e.to_string()),
        }
    } else {
        lab.run_to_end(|_| {});
        None
    };
    let rep = Report::new(preset, &lab);
    let mut out = String::new();
    if json {
        out = serde_json::to_string_pretty(&rep).expect("a report serialises");
        out.push('\n');
    } else {
        out.push_str(&report::run_table(&rep));
        if let Some(paths) = &exported {
            for p in paths {
                out.push_str(&format!("wrote {}\n", p.display()));
            }
        }
    }
    let status = if rep.any_diverged() {
        if !json {
            eprintln!("error: a controller diverged (see above)");
        }
        ExitCode::from(EXIT_DIVERGED)
    } else {
        ExitCode::SUCCESS
    };
    emit(&out, status)
}

/// Writes `text` to standard output and returns `status`. A reader that went away (a closed
/// pipe, `| head`) is not an error; any other failure to write is, with status 2.
fn emit(text: &str, status: ExitCode) -> ExitCode {
    use std::io::Write as _;
    let mut stdout = std::io::stdout().lock();
    match stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
    {
        Ok(()) => status,
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => status,
        Err(e) => fail(&format!("cannot write to standard output: {e}")),
    }
}

/// Runs the three tabled built-in presets.
pub fn paper_reports() -> Vec<Report> {
    preset::TABLED
        .iter()
        .map(|stem| {
            let text = preset::builtin(stem).expect("tabled presets are built in");
            let scn = preset::parse(text).expect("built-in presets are valid");
            let mut lab = Lab::new(scn);
            lab.run_to_end(|_| {});
            Report::new(stem, &lab)
        })
        .collect()
}

/// `armlab paper`.
pub fn paper(json: bool) -> ExitCode {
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
    let status = if reports.iter().any(Report::any_diverged) {
        ExitCode::from(EXIT_DIVERGED)
    } else {
        ExitCode::SUCCESS
    };
    emit(&out, status)
}

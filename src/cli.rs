//! The headless command line: `armlab run`, `armlab paper`. Reads files, prints, exits with a
//! status: 0 ok, 2 bad input (preset, flags, export target), 3 a controller diverged.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

use crate::export::{CsvSink, ExportPlan};
use crate::params::Override;
use crate::preset;
use crate::presets;
use crate::report::{self, Report};
use crate::sim::{ByController, ControllerKind, Lab};

/// Exit status for bad input.
pub const EXIT_BAD_INPUT: u8 = 2;
/// Exit status when a controller diverged.
pub const EXIT_DIVERGED: u8 = 3;

/// armlab: a terminal lab workbench for 2-link robot-arm control.
#[derive(Debug, Parser)]
// The workbench's options belong to the bare command (and `tui`): `armlab --fps 10 run X` is
// an error, not a flag silently ignored.
#[command(name = "armlab", version, about, long_about = None, args_conflicts_with_subcommands = true)]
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
    /// Override a preset key (repeatable): `--set plant.m2=6`, `--set computed_torque.kp=[300, 280]`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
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
        /// Override a preset key (repeatable): `--set plant.m2=6`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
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

/// Parses `--set` arguments; the error names the flag: `--set plant.m2=abc: expected a number`.
pub fn parse_overrides(args: &[String]) -> Result<Vec<Override>, String> {
    args.iter()
        .map(|a| Override::parse(a).map_err(|e| format!("--set {a}: {e}")))
        .collect()
}

/// Loads `preset` with the `--set` overrides `set` applied and validated.
pub fn load(preset: &str, set: &[String]) -> Result<presets::Loaded, String> {
    let overrides = parse_overrides(set)?;
    presets::load_with(preset, &overrides)
}

/// Prints `error: <msg>` on standard error, its control characters escaped (a preset's bytes
/// never reach the terminal raw). A standard error that cannot be written (`2>/dev/full`, a
/// closed pipe) is not an error of its own: the exit status still tells.
pub fn diag(msg: &str) {
    use std::io::Write as _;
    let line = format!("error: {}\n", crate::fmt::printable_lines(msg));
    let _ = std::io::stderr().lock().write_all(line.as_bytes());
}

fn fail(msg: &str) -> ExitCode {
    diag(msg);
    ExitCode::from(EXIT_BAD_INPUT)
}

/// `armlab run`.
pub fn run(
    preset: &str,
    set: &[String],
    json: bool,
    export: Option<&Path>,
    force: bool,
) -> ExitCode {
    let loaded = match load(preset, set) {
        Ok(l) => l,
        Err(m) => return fail(&m),
    };
    // Interrupted (Ctrl-C, SIGTERM, SIGHUP, SIGQUIT): the export's part files are removed and
    // the status is 128 + the signal.
    if let Err(e) = crate::signals::exit_cleanly_on_signals() {
        return fail(&format!("cannot catch signals: {e}"));
    }
    let mut lab = Lab::new(loaded.scenario.clone());
    let exported = if let Some(dir) = export {
        let kinds: Vec<ControllerKind> = lab.kinds().collect();
        let plan = ExportPlan::new(dir, &loaded.stem, &kinds);
        let signals = signal_defs(&lab);
        let mut sink = match CsvSink::create(plan, force, &signals) {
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
        // Names from the preset and the command line, shown with control characters escaped.
        out = crate::fmt::printable_lines(&out).into_owned();
    }
    // Results first, on standard output; the diagnostics after them, on standard error.
    if rep.any_failed() {
        let status = emit(&out, ExitCode::from(EXIT_DIVERGED));
        for f in rep.failures() {
            diag(&f);
        }
        status
    } else {
        emit(&out, ExitCode::SUCCESS)
    }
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

/// Each controller's signal definitions in `lab` (its CSV columns).
pub fn signal_defs(lab: &Lab) -> ByController<&'static [crate::sim::controller::SignalDef]> {
    lab.runs().map(|_, r| r.controller().signals())
}

/// Runs the three tabled built-in presets with every controller: the paper's two and the
/// ones it does not have.
pub fn paper_reports() -> Vec<Report> {
    preset::TABLED
        .iter()
        .map(|stem| {
            let text = preset::builtin(stem).expect("tabled presets are built in");
            let mut scn = preset::parse(text).expect("built-in presets are valid");
            scn.lab.controllers = ControllerKind::ALL.to_vec();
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
    let status = if reports.iter().any(Report::any_failed) {
        ExitCode::from(EXIT_DIVERGED)
    } else {
        ExitCode::SUCCESS
    };
    emit(&out, status)
}

/// True when standard output was closed when armlab started (`armlab paper >&-`). Rust's
/// runtime reopens a closed descriptor 0–2 on `/dev/null` for reading and writing before
/// `main`, so that writes to it succeed and output would be lost without a word; a shell's
/// `> /dev/null` opens it for writing only. Linux (`/proc`) only; false elsewhere.
pub fn stdout_closed() -> bool {
    use std::os::unix::fs::MetadataExt as _;
    let (Ok(fd1), Ok(null)) = (
        std::fs::metadata("/proc/self/fd/1"),
        std::fs::metadata("/dev/null"),
    ) else {
        return false;
    };
    if fd1.rdev() != null.rdev() || fd1.dev() != null.dev() || fd1.ino() != null.ino() {
        return false;
    }
    // O_ACCMODE of fd 1: 2 is O_RDWR, how the runtime opens it.
    std::fs::read_to_string("/proc/self/fdinfo/1")
        .ok()
        .and_then(|info| {
            let flags = info.lines().find_map(|l| l.strip_prefix("flags:"))?;
            u32::from_str_radix(flags.trim(), 8).ok()
        })
        .is_some_and(|flags| flags & 0o3 == 0o2)
}

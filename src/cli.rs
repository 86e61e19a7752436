//! The headless command line: `armlab run`, `armlab paper`, `armlab sweep` ([`sweep`]),
//! `armlab figures` ([`figures`]), `armlab fis` ([`fis`]). Reads files, prints, exits with a status: 0 ok, 2 bad input
//! (preset, flags, export target), 3 a controller diverged, 130 a sweep interrupted.

pub mod figures;
pub mod fis;
pub mod sweep;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

use crate::files::export::{CsvSink, ExportPlan};
use crate::preset;
use crate::report::{self, Report};
use crate::schema::Override;
use crate::sim::{ByController, ControllerKind, Lab, Scenario};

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
    /// Journal every parameter change, compensator switch and reset, with its step, into FILE
    /// (JSON lines; `armlab replay FILE` reproduces the run). FILE must not exist.
    #[arg(long, value_name = "FILE", conflicts_with = "replay")]
    pub record: Option<PathBuf>,
    /// Play a recorded session back live, each change at its step.
    #[arg(long, value_name = "FILE", conflicts_with = "sweep")]
    pub replay: Option<PathBuf>,
    /// Open the robustness map of a sweep CSV (`armlab sweep … --out FILE.csv`); Enter on a
    /// cell opens that point in the workbench.
    #[arg(long, value_name = "FILE.csv", conflicts_with = "record")]
    pub sweep: Option<PathBuf>,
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
        /// Threads to step the controllers on (default: the cores, one per controller at most).
        ///
        /// 1 steps them in lockstep on one thread, which takes the least CPU; more run groups of
        /// them side by side, which takes the least time. The results are the same bit for bit.
        /// Not with --export, which records the lockstep steps.
        #[arg(
            long,
            value_name = "J",
            value_parser = clap::value_parser!(u16).range(1..=1024),
            conflicts_with = "export"
        )]
        jobs: Option<u16>,
    },
    /// Run the three tabled presets and print the paper's Tables 2–4 beside armlab's.
    Paper {
        /// Print JSON instead of tables.
        #[arg(long)]
        json: bool,
    },
    /// Run a preset over a grid of parameter values and/or Monte Carlo draws, in parallel:
    /// one CSV row of measures per run.
    Sweep(sweep::SweepArgs),
    /// Open the live workbench on a preset.
    Tui {
        /// A preset file or built-in stem; the default is case1-m2-3.
        preset: Option<String>,
        /// Workbench options.
        #[command(flatten)]
        args: TuiArgs,
    },
    /// Replay a recorded session (`tui --record`) or an export's sidecar headless: the same
    /// changes at the same steps, the same measures bit for bit.
    Replay {
        /// A journal (`tui --record FILE`) or an export sidecar (`*.meta.json`).
        file: PathBuf,
        /// Print one JSON object instead of the table.
        #[arg(long)]
        json: bool,
        /// Also write the CSV files and sidecar an `e` export at the session's last step writes.
        #[arg(long, value_name = "DIR")]
        export: Option<PathBuf>,
        /// Replace existing export files.
        #[arg(long, requires = "export")]
        force: bool,
    },
    /// Print the workbench as it looks, paused, at simulated time T: plain text, or ANSI colours.
    Frame {
        /// A preset file or built-in stem.
        preset: String,
        /// Override a preset key (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Simulated time of the frame (s).
        #[arg(long, value_name = "T", default_value_t = 0.0)]
        at: f64,
        /// Terminal size, columns x rows (60x20 … 400x200).
        #[arg(long, value_name = "WxH", default_value = "120x40")]
        size: String,
        /// Colours: none (plain text), 16, 256 or truecolor (ANSI escapes).
        #[arg(long, value_enum, default_value_t = ColorArg::None)]
        color: ColorArg,
        /// The focused panel (at small sizes, the tab shown; `rules` or `surface` share a slot).
        #[arg(long, value_enum, default_value_t = PanelArg::Errors)]
        focus: PanelArg,
        /// The selected joint (1 or 2): the surface, rules and FNN panels show it.
        #[arg(long, value_name = "J", default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..=2))]
        joint: u8,
    },
    /// Render a preset's figures (positions, errors, torques, learning curve, rule surface, FNN)
    /// as SVG and/or PNG files into a folder; --paper for the three tabled cases and tables.md;
    /// --sweep for a sweep CSV's robustness maps or distribution.
    Figures {
        /// A preset file or built-in stem (not with --paper or --sweep).
        #[arg(required_unless_present_any = ["paper", "sweep"], conflicts_with_all = ["paper", "sweep"])]
        preset: Option<String>,
        /// Override a preset key (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE", conflicts_with_all = ["paper", "sweep"])]
        set: Vec<String>,
        /// The three tabled presets with every controller, and tables.md (the verdict tables).
        #[arg(long, conflicts_with = "sweep")]
        paper: bool,
        /// A sweep CSV (`armlab sweep … --out FILE.csv`, its sidecar beside it): the msse maps
        /// per controller and computed torque over fuzzy + FNN, or the Monte Carlo distribution.
        #[arg(long, value_name = "FILE.csv")]
        sweep: Option<PathBuf>,
        /// The folder to write into (it must exist).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// File format.
        #[arg(long, value_enum, default_value_t = figures::FormatArg::Svg)]
        format: figures::FormatArg,
        /// Figure size in pixels, width x height (480x360 … 4000x4000).
        #[arg(long, value_name = "WxH", default_value = "1200x800")]
        size: String,
        /// Replace existing files.
        #[arg(long)]
        force: bool,
    },
    /// Write the fuzzy controller and each joint's FNN (after running the preset to --at T) as
    /// fuzzylite .fll and/or MATLAB .fis files into a folder: <stem>-fuzzy, <stem>-fnn1,
    /// <stem>-fnn2.
    Fis {
        /// A preset file or built-in stem.
        preset: String,
        /// Override a preset key (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// When the FNNs are taken: simulated time in seconds (0: untrained), or `end` (after
        /// the whole run). The fuzzy controller does not learn.
        #[arg(
            long,
            value_name = "T|end",
            default_value = "0",
            allow_hyphen_values = true
        )]
        at: String,
        /// File format: fuzzylite (fll), MATLAB (fis), or both.
        #[arg(long, value_enum, default_value_t = fis::FormatArg::Both)]
        format: fis::FormatArg,
        /// The folder to write into (it must exist).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Replace existing files.
        #[arg(long)]
        force: bool,
    },
}

/// Panels `armlab frame --focus` can focus.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PanelArg {
    /// Tracking errors and torques.
    Errors,
    /// The fuzzy rule surface.
    Surface,
    /// The fuzzy rule base.
    Rules,
    /// The FNN.
    Fnn,
    /// The measures.
    Metrics,
    /// Live tuning.
    Tuning,
}

impl PanelArg {
    /// The workbench panel.
    pub fn panel(self) -> crate::app::Panel {
        use crate::app::Panel;
        match self {
            PanelArg::Errors => Panel::Errors,
            PanelArg::Surface => Panel::Surface,
            PanelArg::Rules => Panel::Rules,
            PanelArg::Fnn => Panel::Fnn,
            PanelArg::Metrics => Panel::Metrics,
            PanelArg::Tuning => Panel::Tuning,
        }
    }
}

/// What `armlab frame` shows besides the time: size, colours, focus and joint.
#[derive(Debug, Clone, Copy)]
pub struct FrameView {
    /// Columns.
    pub w: u16,
    /// Rows.
    pub h: u16,
    /// Colours.
    pub color: ColorArg,
    /// The focused panel.
    pub focus: PanelArg,
    /// The selected joint, 0-based.
    pub joint: usize,
}

/// Colour modes offered on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ColorArg {
    /// Plain text, no escapes.
    None,
    /// The 16 ANSI colours.
    #[value(name = "16")]
    Ansi16,
    /// The xterm 256-colour palette.
    #[value(name = "256")]
    Indexed256,
    /// 24-bit colour.
    Truecolor,
}

/// Parses `--set` arguments; the error names the flag: `--set plant.m2=abc: expected a number`.
pub fn parse_overrides(args: &[String]) -> Result<Vec<Override>, String> {
    args.iter()
        .map(|a| Override::parse(a).map_err(|e| format!("--set {a}: {e}")))
        .collect()
}

/// Loads `preset` with the `--set` overrides `set` applied and validated.
pub fn load(preset: &str, set: &[String]) -> Result<preset::Loaded, String> {
    let overrides = parse_overrides(set)?;
    preset::load_with(preset, &overrides)
}

/// Prints `error: <msg>` on standard error, its control characters escaped (a preset's bytes
/// never reach the terminal raw). A standard error that cannot be written (`2>/dev/full`, a
/// closed pipe) is not an error of its own: the exit status still tells.
pub fn diag(msg: &str) {
    say("error", msg);
}

/// A `tip:` line on stderr: how to do what the input seems to want.
pub fn tip(msg: &str) {
    say("tip", msg);
}

/// A `warning:` line on stderr: the result stands, but something about it needs saying.
pub fn warn(msg: &str) {
    say("warning", msg);
}

fn say(what: &str, msg: &str) {
    use std::io::Write as _;
    let line = format!("{what}: {}\n", crate::fmt::printable_lines(msg));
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
    jobs: Option<u16>,
) -> ExitCode {
    if preset.ends_with(".json") || preset.ends_with(".jsonl") {
        // An export sidecar or a recorded session: replayed, changes at their steps.
        if !set.is_empty() {
            return fail(&format!(
                "{preset}: a recorded run replays as recorded; --set does not apply (use `armlab replay`)"
            ));
        }
        if jobs.is_some() {
            return fail(&format!(
                "{preset}: a recorded run replays in lockstep, as recorded; --jobs does not apply"
            ));
        }
        return replay(Path::new(preset), json, export, force);
    }
    let loaded = match load(preset, set) {
        Ok(l) => l,
        Err(m) => return fail(&m),
    };
    let (rep, exported) = if let Some(dir) = export {
        let mut lab = Lab::new(loaded.scenario.clone());
        let kinds: Vec<ControllerKind> = lab.kinds().collect();
        let plan = ExportPlan::new(dir, &loaded.stem, &kinds);
        let signals = signal_defs(&lab);
        let mut sink = match CsvSink::create(plan, force, &signals) {
            Ok(s) => s,
            Err(e) => return fail(&e.to_string()),
        };
        // `--json` reports rule usage here too, counted from the same steps.
        let mut counter = json.then(|| crate::report::rules::RuleCounter::new(&lab));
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
            return fail(&e.to_string());
        }
        // The sidecar is the run's, whatever is printed: without the rule counts.
        let rep = Report::new(preset, &lab);
        let paths = match sink.finish(&rep) {
            Ok(paths) => paths,
            Err(e) => return fail(&e.to_string()),
        };
        match counter {
            Some(c) => (rep.with_rules(c.report()), Some(paths)),
            None => (rep, Some(paths)),
        }
    } else {
        // Nothing kept per step: the controllers may run apart, on the cores there are.
        let jobs = jobs.map_or_else(default_jobs, usize::from);
        (run_report(preset, &loaded.scenario, json, jobs), None)
    };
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

/// The report of a whole run of `scenario`, with each fuzzy controller's rule usage when
/// `rules` is set, and no records kept, on up to `jobs` threads. With one job every controller
/// steps in lockstep on the calling thread (the least CPU time: the plants' arithmetic overlaps
/// in one core). With more, the controllers are dealt round-robin into that many groups, each
/// group's lab steps on a thread of its own, and the reports are put together (the least
/// wall-clock time). A plant's arithmetic does not depend on the plants beside it, so every
/// grouping gives the same report bit for bit (tests/determinism.rs). Where a thread cannot be
/// started, its group runs on the calling thread.
pub fn run_report(preset: &str, scenario: &Scenario, rules: bool, jobs: usize) -> Report {
    let one = |kinds: Vec<ControllerKind>| -> Report {
        let mut scn = scenario.clone();
        scn.lab.controllers = kinds;
        let mut lab = Lab::new(scn);
        if rules {
            let mut counter = crate::report::rules::RuleCounter::new(&lab);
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

/// `armlab sweep` and `armlab sweep merge`.
pub fn sweep(args: sweep::SweepArgs) -> ExitCode {
    sweep::main(args)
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
            crate::report::verdict::attach(&mut rep, &evidence);
            rep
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

/// A journal or an export sidecar, read and parsed; `name` for messages.
pub fn read_session(file: &Path) -> Result<crate::files::journal::Journal, String> {
    use crate::files::journal::{Entry, Event, Header, Journal, VERSION};
    let name = file.display();
    let text = preset::read_text_limited(file, 64 << 20, "a journal")
        .map_err(|e| format!("{name}: {e}"))?;
    let first = text.trim_start();
    if first.starts_with('{')
        && !first
            .lines()
            .next()
            .unwrap_or("")
            .contains("armlab_journal")
    {
        // An export sidecar: the run's initial parameters and its changes.
        #[derive(serde::Deserialize)]
        struct Sidecar {
            preset: String,
            initial_params: crate::sim::Scenario,
            changes: Vec<Entry>,
            steps: u64,
        }
        let mut s: Sidecar = serde_json::from_str(&text)
            .map_err(|e| format!("{name}: not a journal nor an export sidecar: {e}"))?;
        preset::read_fuzzy(&mut s.initial_params, Path::new(""))
            .map_err(|e| format!("{name}: initial_params: {e}"))?;
        if let Some(p) = preset::validate(&s.initial_params).into_iter().next() {
            return Err(format!("{name}: initial_params: {p}"));
        }
        let mut entries = s.changes;
        entries.push(Entry {
            k: s.steps,
            event: Event::End(true),
        });
        let stem = Path::new(&s.preset)
            .file_stem()
            .map_or_else(|| s.preset.clone(), |x| x.to_string_lossy().into_owned());
        return Ok(Journal {
            header: Header {
                armlab_journal: VERSION,
                armlab_version: env!("CARGO_PKG_VERSION").into(),
                source: s.preset,
                stem,
                preset: s.initial_params,
            },
            entries,
        });
    }
    Journal::parse(&text).map_err(|e| format!("{name}: {e}"))
}

/// `armlab replay`.
pub fn replay(file: &Path, json: bool, export: Option<&Path>, force: bool) -> ExitCode {
    use crate::files::journal::{self, Event, Replayed};
    let j = match read_session(file) {
        Ok(j) => j,
        Err(m) => return fail(&m),
    };
    if let Some(dir) = export {
        // Refuse a bad target before the run, as `run --export` does.
        let kinds: Vec<ControllerKind> = crate::sim::Lab::new(j.header.preset.clone())
            .kinds()
            .collect();
        let plan = ExportPlan::new(dir, &j.header.stem, &kinds);
        if let Err(e) = plan.check(force) {
            return fail(&e.to_string());
        }
    }
    // The export streams, as `run --export` does (no step cap, no step kept in memory); a
    // restart in the journal drops what was written so far (its part files go with it) and
    // starts again, so the files hold the run since the last t = 0.
    let mut sink: Option<CsvSink> = None;
    let mut failed: Option<crate::files::export::ExportError> = None;
    let lab = journal::replay(&j, |lab, r| {
        let Some(dir) = export else { return };
        if failed.is_some() {
            return;
        }
        match r {
            Replayed::Step(step) => {
                if sink.is_none() {
                    let kinds: Vec<ControllerKind> = lab.kinds().collect();
                    let plan = ExportPlan::new(dir, &j.header.stem, &kinds);
                    match CsvSink::create(plan, force, &signal_defs(lab)) {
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
    if let Some(e) = failed {
        return fail(&e.to_string());
    }
    let lab = match lab {
        Ok(l) => l,
        Err(m) => return fail(&format!("{}: {m}", file.display())),
    };
    let rep = Report::new(&j.header.source, &lab);
    let mut out = String::new();
    if let Some(sink) = sink {
        // The run's values at its last t = 0 and its changes since, for the sidecar.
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
        let session = crate::files::export::Session {
            initial_params: &initial,
            changes: &changes,
        };
        match sink.finish_with(&rep, Some(&session)) {
            Ok(paths) if !json => {
                for p in paths {
                    out.push_str(&format!("wrote {}\n", p.display()));
                }
            }
            Ok(_) => {}
            Err(e) => return fail(&e.to_string()),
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
        ExitCode::from(EXIT_DIVERGED)
    } else {
        ExitCode::SUCCESS
    };
    emit(&text, status)
}

/// Parses `WxH` within 60x20 … 400x200.
pub fn parse_size(s: &str) -> Result<(u16, u16), String> {
    let bad = || format!("--size {s}: expected WxH, e.g. 120x40 (60x20 … 400x200)");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u16, u16) = (
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    );
    if !(60..=400).contains(&w) || !(20..=200).contains(&h) {
        return Err(bad());
    }
    Ok((w, h))
}

/// `armlab frame`.
pub fn frame(
    preset: &str,
    set: &[String],
    at: f64,
    size: &str,
    color: ColorArg,
    focus: PanelArg,
    joint: u8,
) -> ExitCode {
    let (w, h) = match parse_size(size) {
        Ok(s) => s,
        Err(m) => return fail(&m),
    };
    let loaded = match load(preset, set) {
        Ok(l) => l,
        Err(m) => return fail(&m),
    };
    let duration = loaded.scenario.sim.duration_s;
    if !at.is_finite() || at < 0.0 || at > duration {
        return fail(&format!("--at {at}: outside the run (0 … {duration} s)"));
    }
    // A panel this controller set has (no rule surface without a fuzzy controller, no FNN panel
    // without fuzzy + FNN), as the workbench's Tab offers them.
    let panels = crate::app::panels_of(&loaded.scenario.lab.controllers);
    if !panels.contains(&focus.panel()) {
        let have: Vec<String> = panels
            .iter()
            .filter_map(|p| {
                PanelArg::value_variants()
                    .iter()
                    .find(|a| a.panel() == *p)
                    .and_then(|a| a.to_possible_value())
                    .map(|v| v.get_name().to_string())
            })
            .collect();
        return fail(&format!(
            "--focus {}: this run has no such panel (its controllers: {}; panels: {})",
            focus
                .to_possible_value()
                .map_or_else(String::new, |v| v.get_name().to_string()),
            loaded
                .scenario
                .lab
                .controllers
                .iter()
                .map(|k| k.key())
                .collect::<Vec<_>>()
                .join(", "),
            have.join(", ")
        ));
    }
    let view = FrameView {
        w,
        h,
        color,
        focus,
        joint: usize::from(joint.clamp(1, 2)) - 1,
    };
    let text = render_frame(&loaded, at, view);
    emit(&text, ExitCode::SUCCESS)
}

/// The workbench on `loaded`, paused at simulated time `at`, drawn as `view` says: plain lines
/// for [`ColorArg::None`], otherwise ANSI SGR escapes from the same buffer.
pub fn render_frame(loaded: &preset::Loaded, at: f64, view: FrameView) -> String {
    let FrameView {
        w,
        h,
        color,
        focus,
        joint,
    } = view;
    use crate::app::{App, Config};
    use crate::ui::{self, Cache, ColorMode, Theme};
    let mut app = App::new(
        loaded.scenario.clone(),
        &loaded.stem,
        &loaded.source,
        Config::default(),
    );
    let n = (at / loaded.scenario.sim.dt_s).round() as u64;
    app.set_paused(true);
    app.view.focus = focus.panel();
    app.view.joint = joint;
    app.advance(n);
    let mode = match color {
        ColorArg::None => ColorMode::Mono,
        ColorArg::Ansi16 => ColorMode::Ansi16,
        ColorArg::Indexed256 => ColorMode::Indexed256,
        ColorArg::Truecolor => ColorMode::TrueColor,
    };
    let theme = Theme::new(mode, ratatui::symbols::Marker::Braille);
    let area = ratatui::layout::Rect::new(0, 0, w, h);
    let mut buf = ratatui::buffer::Buffer::empty(area);
    ui::render(&app, &theme, &mut Cache::default(), area, &mut buf);
    if color == ColorArg::None {
        crate::ui::ansi::plain(&buf)
    } else {
        crate::ui::ansi::sgr(&buf)
    }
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

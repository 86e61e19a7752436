//! `armlab sweep` and `armlab sweep merge`: the files, the signals, the progress and the exit
//! status around [`crate::sweep`].
//!
//! Exit status: 0 when every run ran (diverged runs included), 2 for a bad spec or a file that
//! cannot be read or written (nothing is written for a bad spec), 130 when Ctrl-C or SIGTERM
//! stopped it (the CSV then holds the complete rows, in order, and `--resume` finishes it).

use std::fs::File;
use std::io::{IsTerminal as _, Write as _};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use clap::Subcommand;

use crate::files::export;
use crate::sweep::engine::{Done, execute};
use crate::sweep::rows::{Columns, csv_reader, csv_writer, for_each_row, scan_for_resume};
use crate::sweep::shard::Todo;
use crate::sweep::summary::{Builder, Summary};
use crate::sweep::{Meta, Plan, Shard, SpecArgs, dir_of, meta_path, now_utc};

/// Exit status when Ctrl-C or SIGTERM stopped a sweep.
pub const EXIT_INTERRUPTED: u8 = 130;

/// `armlab sweep PRESET …`: run a preset over a grid of values and/or Monte Carlo draws.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    /// `merge`: join shards into one CSV.
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    /// A preset file, or the stem of a built-in preset (e.g. case1-m2-3).
    #[arg(required = true)]
    pub preset: Option<String>,
    /// Vary a key over START:STOP:N (N values, both ends included) or a list v1,v2,…
    /// (repeatable: the grid is the product, the last flag changing fastest).
    #[arg(long = "vary", value_name = "KEY=START:STOP:N|KEY=v1,v2,…")]
    pub vary: Vec<String>,
    /// Monte Carlo: this many draws per grid point (needs --dist).
    #[arg(long, value_name = "N", requires = "dist")]
    pub samples: Option<u64>,
    /// The Monte Carlo seed (default 0); run i's seed is derived from (S, i).
    #[arg(long, value_name = "S", requires = "samples")]
    pub seed: Option<u64>,
    /// Draw a key from uniform(a,b), normal(mu,sd) or pct(±P) of the base value (repeatable).
    #[arg(long = "dist", value_name = "KEY=LAW", requires = "samples")]
    pub dist: Vec<String>,
    /// Override a preset key for every run (repeatable): `--set sim.duration_s=10`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// The controllers to run (sets lab.controllers): `--controllers fuzzy_fnn,computed_torque`.
    #[arg(long, value_name = "A,B,…")]
    pub controllers: Option<String>,
    /// Runs at once (default: the number of cores).
    #[arg(long, value_name = "J", value_parser = clap::value_parser!(u16).range(1..=1024))]
    pub jobs: Option<u16>,
    /// The CSV to write (its sidecar is FILE.meta.json beside it).
    #[arg(long, value_name = "FILE.csv", required = true)]
    pub out: Option<PathBuf>,
    /// Continue an interrupted sweep: check the sidecar's spec, run only the missing runs.
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// Replace an existing --out.
    #[arg(long)]
    pub force: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// No progress on standard error.
    #[arg(long)]
    pub quiet: bool,
    /// Run only the runs whose index is ≡ I (mod N), for job arrays; join with `sweep merge`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
}

/// Subcommands of `armlab sweep`.
#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Join the shards of one sweep (`--shard I/N` outputs) into one CSV in run order.
    Merge {
        /// The shard CSVs (each with its FILE.meta.json).
        #[arg(required = true, value_name = "CSV")]
        inputs: Vec<PathBuf>,
        /// The joined CSV.
        #[arg(long, value_name = "FILE.csv")]
        out: PathBuf,
        /// Replace an existing --out.
        #[arg(long)]
        force: bool,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
    },
}

/// `armlab sweep`.
pub fn main(args: SweepArgs) -> ExitCode {
    match args.command {
        Some(SweepCommand::Merge {
            inputs,
            out,
            force,
            json,
        }) => merge(&inputs, &out, force, json),
        None => match sweep(&args) {
            Ok(code) => code,
            Err(m) => super::fail(&m),
        },
    }
}

/// Ctrl-C and SIGTERM set a flag while registered; a second one exits at once (status 130).
struct Signals(Vec<signal_hook::SigId>);

impl Signals {
    fn register(flag: &Arc<AtomicBool>) -> Signals {
        use signal_hook::consts::{SIGINT, SIGTERM};
        use signal_hook::flag;
        let mut ids = Vec::new();
        for sig in [SIGINT, SIGTERM] {
            // The shutdown first: it acts only once the flag is already set.
            if let Ok(id) = flag::register_conditional_shutdown(
                sig,
                i32::from(EXIT_INTERRUPTED),
                Arc::clone(flag),
            ) {
                ids.push(id);
            }
            if let Ok(id) = flag::register(sig, Arc::clone(flag)) {
                ids.push(id);
            }
        }
        Signals(ids)
    }
}

impl Drop for Signals {
    fn drop(&mut self) {
        for id in self.0.drain(..) {
            signal_hook::low_level::unregister(id);
        }
    }
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> String + '_ {
    move |e| format!("{}: {e}", path.display())
}

/// Refuses existing targets unless allowed, and a target folder that is not there.
fn check_out(out: &Path, meta: &Path, allow: bool, flags: &str) -> Result<(), String> {
    let dir = dir_of(out);
    match std::fs::metadata(&dir) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => {
            return Err(format!(
                "--out {}: {} is not a folder",
                out.display(),
                dir.display()
            ));
        }
        Err(_) => {
            return Err(format!(
                "--out {}: no such folder {}",
                out.display(),
                dir.display()
            ));
        }
    }
    for p in [out, meta] {
        match std::fs::symlink_metadata(p) {
            Ok(m) if m.is_dir() => return Err(format!("{}: is a folder", p.display())),
            Ok(_) if !allow => {
                return Err(format!("{}: already exists ({flags})", p.display()));
            }
            _ => {}
        }
    }
    Ok(())
}

/// Writes the sidecar `meta` beside `out`, atomically.
fn write_meta(out: &Path, meta: &Meta) -> Result<(), String> {
    let path = meta_path(out);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    export::write_files(&dir_of(out), &[(name, meta.to_json())], true)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// Reads a CSV back into its summary.
fn summarise(out: &Path, meta: &Meta, runs: u64) -> Result<Summary, String> {
    let columns = meta.layout()?;
    let mut b = Builder::new(&columns, &meta.spec);
    for_each_row(out, &columns, |row| {
        b.add(&row);
        Ok(())
    })?;
    Ok(b.finish(&out.display().to_string(), runs))
}

fn print_summary(s: &Summary, preset: &str, json: bool, status: ExitCode) -> ExitCode {
    let text = if json {
        let mut t = serde_json::to_string_pretty(s).unwrap_or_default();
        t.push('\n');
        t
    } else {
        s.text(preset)
    };
    super::emit(&text, status)
}

fn progress_bar(len: u64, show: bool) -> indicatif::ProgressBar {
    if !show {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::with_draw_target(
        Some(len),
        indicatif::ProgressDrawTarget::stderr(),
    );
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{bar:30} {pos}/{len} runs · {rate} · ETA {eta} · {msg}",
    ) {
        pb.set_style(style.with_key(
            "rate",
            |s: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = write!(w, "{:.1} runs/s", s.per_sec());
            },
        ));
    }
    pb.set_message("0 diverged");
    pb
}

fn sweep(a: &SweepArgs) -> Result<ExitCode, String> {
    let (Some(preset), Some(out)) = (a.preset.as_deref(), a.out.as_deref()) else {
        return Err("armlab sweep needs PRESET and --out FILE.csv".into());
    };
    // Everything checked before anything is written.
    let shard = match &a.shard {
        Some(s) => Some(Shard::parse(s).map_err(|e| format!("--shard {s}: {e}"))?),
        None => None,
    };
    let plan = Plan::load(&SpecArgs {
        preset,
        set: &a.set,
        controllers: a.controllers.as_deref(),
        vary: &a.vary,
        samples: a.samples,
        seed: a.seed,
        dist: &a.dist,
    })?;
    let all = Todo::of(plan.total(), shard);
    for i in all.indices() {
        plan.check(i)?;
    }
    let meta_file = meta_path(out);
    check_out(
        out,
        &meta_file,
        a.resume || a.force,
        "use --resume to continue it, --force to replace it",
    )?;
    export::remove_stale_parts(&dir_of(out));
    let columns: Columns = plan.columns();
    let mut meta = Meta::new(&plan, shard, now_utc());
    let resuming = a.resume && out.exists();
    let mut done = 0;
    let file = if resuming {
        let old = Meta::read(&meta_file).map_err(|e| {
            format!("--resume: {e} (the sidecar is needed to resume; --force starts again)")
        })?;
        if let Some(d) = old.differs(&meta, false) {
            return Err(format!(
                "--resume: {} holds another sweep: {d}",
                out.display()
            ));
        }
        done = scan_for_resume(out, &columns, &all)?;
        meta.started = old.started;
        std::fs::OpenOptions::new()
            .append(true)
            .open(out)
            .map_err(io_err(out))?
    } else {
        let mut o = std::fs::OpenOptions::new();
        o.write(true);
        if a.force || a.resume {
            o.create(true).truncate(true);
        } else {
            o.create_new(true);
        }
        let f = o.open(out).map_err(io_err(out))?;
        let mut w = csv_writer(&f);
        w.write_record(columns.header())
            .and_then(|()| w.flush().map_err(csv::Error::from))
            .map_err(|e| format!("{}: {e}", out.display()))?;
        drop(w);
        f
    };
    meta.rows = done;
    meta.complete = done == all.len();
    if let Err(e) = write_meta(out, &meta) {
        if !resuming {
            let _ = std::fs::remove_file(out);
        }
        return Err(e);
    }

    let stop = Arc::new(AtomicBool::new(false));
    let signals = Signals::register(&stop);
    let todo = all.skip(done);
    let jobs = a.jobs.map_or_else(super::default_jobs, usize::from);
    let tty = std::io::stderr().is_terminal();
    let pb = progress_bar(todo.len(), tty && !a.quiet);
    let t0 = Instant::now();
    let mut diverged = 0u64;
    let mut writer = csv_writer(file);
    let result = execute(&plan, &todo, jobs, &stop, |row| {
        writer
            .write_record(columns.fields(&row))
            .and_then(|()| writer.flush().map_err(csv::Error::from))
            .map_err(|e| format!("{}: cannot write: {e}", out.display()))?;
        if row.any_diverged() {
            diverged += 1;
            pb.set_message(format!("{diverged} diverged"));
        }
        pb.inc(1);
        Ok::<(), String>(())
    });
    pb.finish_and_clear();
    let synced = writer
        .into_inner()
        .map_err(|e| e.to_string())
        .and_then(|f| f.sync_all().map_err(|e| e.to_string()))
        .map_err(|e| format!("{}: cannot write: {e}", out.display()));
    let (ran, interrupted, error) = match (&result, synced) {
        (Ok(Done { rows, interrupted }), Ok(())) => (*rows, *interrupted, None),
        (Ok(Done { rows, .. }), Err(e)) => (*rows, false, Some(e)),
        (Err(e), _) => (0, false, Some(e.clone())),
    };
    meta.rows = done + ran;
    meta.complete = meta.rows == all.len();
    meta.finished = Some(now_utc());
    let meta_written = write_meta(out, &meta);
    drop(signals);
    if let Some(e) = error {
        return Err(e);
    }
    meta_written?;
    if !a.quiet {
        let secs = t0.elapsed().as_secs_f64();
        let line = if interrupted {
            format!(
                "armlab sweep: interrupted after {ran} of {} runs; {} holds {} complete rows of {} \
                 (--resume to finish)",
                todo.len(),
                out.display(),
                meta.rows,
                all.len()
            )
        } else {
            format!(
                "armlab sweep: {ran} runs in {secs:.1} s ({:.1} runs/s, {jobs} jobs), {diverged} \
                 with a divergence; {} holds {} rows",
                ran as f64 / secs.max(1e-9),
                out.display(),
                meta.rows
            )
        };
        eprintln!("{line}");
    }
    let summary = summarise(out, &meta, all.len())?;
    let status = if interrupted {
        ExitCode::from(EXIT_INTERRUPTED)
    } else {
        ExitCode::SUCCESS
    };
    Ok(print_summary(&summary, preset, a.json, status))
}

/// One input of a merge: its reader and its next record.
struct Input {
    path: PathBuf,
    reader: csv::Reader<std::io::BufReader<File>>,
    next: Option<(u64, csv::StringRecord)>,
}

impl Input {
    fn advance(&mut self) -> Result<(), String> {
        let mut rec = csv::StringRecord::new();
        self.next = if self
            .reader
            .read_record(&mut rec)
            .map_err(|e| format!("{}: {e}", self.path.display()))?
        {
            let i = rec.get(0).and_then(|f| f.parse().ok()).ok_or_else(|| {
                format!(
                    "{}: line {}: no run index",
                    self.path.display(),
                    rec.position().map_or(0, |p| p.line())
                )
            })?;
            Some((i, rec))
        } else {
            None
        };
        Ok(())
    }
}

fn merge(inputs: &[PathBuf], out: &Path, force: bool, json: bool) -> ExitCode {
    match merge_files(inputs, out, force) {
        Ok((summary, preset, interrupted)) => {
            let status = if interrupted {
                ExitCode::from(EXIT_INTERRUPTED)
            } else {
                ExitCode::SUCCESS
            };
            match summary {
                Some(s) => print_summary(&s, &preset, json, status),
                None => status,
            }
        }
        Err(m) => super::fail(&m),
    }
}

/// Joins `inputs` into `out`; returns the summary (none when interrupted), the preset, and
/// whether a signal stopped it.
fn merge_files(
    inputs: &[PathBuf],
    out: &Path,
    force: bool,
) -> Result<(Option<Summary>, String, bool), String> {
    let metas = inputs
        .iter()
        .map(|p| Meta::read(&meta_path(p)))
        .collect::<Result<Vec<_>, _>>()?;
    let first = &metas[0];
    for (p, m) in inputs.iter().zip(&metas).skip(1) {
        if let Some(d) = first.differs(m, true) {
            return Err(format!(
                "merge: {} is not of the same sweep as {}: {d}",
                p.display(),
                inputs[0].display()
            ));
        }
    }
    let out_meta = meta_path(out);
    for p in inputs {
        if p == out {
            return Err(format!("merge: --out {} is also an input", out.display()));
        }
    }
    check_out(out, &out_meta, force, "use --force to replace it")?;
    let dir = dir_of(out);
    export::remove_stale_parts(&dir);
    let columns = first.layout()?;
    let header = columns.header();
    let mut ins = Vec::new();
    for p in inputs {
        let f = File::open(p).map_err(io_err(p))?;
        let mut input = Input {
            path: p.clone(),
            reader: csv_reader(std::io::BufReader::new(f)),
            next: None,
        };
        let mut h = csv::StringRecord::new();
        let ok = input
            .reader
            .read_record(&mut h)
            .map_err(|e| format!("{}: {e}", p.display()))?;
        if !ok || h.iter().ne(header.iter().map(String::as_str)) {
            return Err(format!(
                "{}: line 1: the header is not its sidecar's",
                p.display()
            ));
        }
        input.advance()?;
        ins.push(input);
    }
    let stop = Arc::new(AtomicBool::new(false));
    let _signals = Signals::register(&stop);
    let mut tmp = tempfile::Builder::new()
        .prefix(&format!(".armlab-{}-", std::process::id()))
        .suffix(".part")
        .tempfile_in(&dir)
        .map_err(|e| format!("--out {}: cannot create a file there: {e}", out.display()))?;
    {
        let mut w = csv_writer(std::io::BufWriter::new(tmp.as_file_mut()));
        let werr = |e: csv::Error| format!("{}: cannot write: {e}", out.display());
        w.write_record(&header).map_err(werr)?;
        for want in 0..first.runs {
            if stop.load(Ordering::Relaxed) {
                return Ok((None, first.spec.preset.clone(), true));
            }
            let mut holder: Option<usize> = None;
            for (n, input) in ins.iter().enumerate() {
                let Some((i, _)) = &input.next else { continue };
                if *i < want {
                    return Err(format!(
                        "{}: run {i} is out of order or listed twice",
                        input.path.display()
                    ));
                }
                if *i == want {
                    if let Some(h) = holder {
                        return Err(format!(
                            "merge: run {want} is in both {} and {}",
                            ins[h].path.display(),
                            input.path.display()
                        ));
                    }
                    holder = Some(n);
                }
            }
            let Some(h) = holder else {
                return Err(format!(
                    "merge: run {want} of {} is in none of the inputs (a missing or \
                     unfinished shard?)",
                    first.runs
                ));
            };
            if let Some((_, rec)) = &ins[h].next {
                w.write_record(rec).map_err(werr)?;
            }
            ins[h].advance()?;
        }
        if let Some(input) = ins.iter().find(|i| i.next.is_some()) {
            let i = input.next.as_ref().map_or(0, |n| n.0);
            return Err(format!(
                "{}: run {i} is beyond the sweep's {} runs",
                input.path.display(),
                first.runs
            ));
        }
        w.flush()
            .map_err(|e| format!("{}: cannot write: {e}", out.display()))?;
    }
    tmp.as_file()
        .sync_all()
        .map_err(|e| format!("{}: cannot write: {e}", out.display()))?;
    let mut meta = first.clone();
    meta.shard = None;
    meta.rows = first.runs;
    meta.complete = true;
    meta.started = metas
        .iter()
        .map(|m| m.started.clone())
        .min()
        .unwrap_or_default();
    meta.finished = metas.iter().filter_map(|m| m.finished.clone()).max();
    let placed = if force {
        tmp.persist(out).map(|_| ()).map_err(|e| e.error)
    } else {
        tmp.persist_noclobber(out).map(|_| ()).map_err(|e| e.error)
    };
    placed.map_err(|e| format!("{}: cannot write: {e}", out.display()))?;
    if let Err(e) = write_meta(out, &meta) {
        let _ = std::fs::remove_file(out);
        return Err(e);
    }
    let summary = summarise(out, &meta, meta.runs)?;
    let _ = std::io::stderr().flush();
    Ok((Some(summary), meta.spec.preset.clone(), false))
}

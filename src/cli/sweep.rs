//! `armlab sweep` and `armlab sweep merge`: the files, the signals, the progress and the exit
//! status around [`crate::sweep`].
//!
//! Exit status: 0 when every run ran (diverged runs included), 2 for a bad spec or a file that
//! cannot be read or written (nothing is written for a bad spec), 128 + n when signal n stopped
//! it (130 for Ctrl-C, 143 for SIGTERM; the CSV then holds the complete rows, in order, its
//! sidecar counts them, and `--resume` finishes it). A
//! signal that was ignored when the sweep started (a shell's background job, `nohup`) stays
//! ignored: the sweep runs through it ([`crate::signals`]).

use std::fs::File;
use std::io::{IsTerminal as _, Write as _};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use super::args::{MergeArgs, SweepArgs, SweepCommand};
use super::out::{Exit, Failed, emit};
use super::run::default_jobs;
use crate::files::{export, lock};
use crate::preset::Bounded;
use crate::signals::{self, Stop};
use crate::sweep::check::Expect;
use crate::sweep::engine::{Done, execute};
use crate::sweep::rows::{
    Columns, csv_reader, csv_writer, for_each_row, open_csv, scan_for_resume,
};
use crate::sweep::shard::Todo;
use crate::sweep::summary::{Builder, Summary};
use crate::sweep::{Plan, Shard, SpecArgs, SweepMeta, dir_of, meta_path, now_utc};

/// `armlab sweep` and `armlab sweep merge`.
pub fn run(args: &SweepArgs) -> Result<Exit, Failed> {
    match &args.command {
        Some(SweepCommand::Merge(m)) => Ok(merge(m)?),
        None => Ok(sweep(args)?),
    }
}

/// The terminating signals stop the runs (or the merge) while the returned guard lives; for a
/// sweep (`second_exits`) a second one exits at once ([`crate::signals`]).
fn stop_on_signals(stop: &Stop, second_exits: bool) -> signals::StopFlag {
    signals::stop_flag(stop, second_exits)
}

/// The status of work that `stop` cut short: 128 + the signal's number.
fn interrupted(stop: &Stop) -> Exit {
    let sig = stop.signal().unwrap_or(signals::SIGINT);
    Exit::Interrupted(u8::try_from(signals::exit_status(sig)).unwrap_or(130))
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
            Ok(m) if !(m.is_file() || m.is_symlink()) => {
                return Err(format!(
                    "{}: not a regular file (a device, a FIFO or a socket); not replacing it",
                    p.display()
                ));
            }
            Ok(_) if !allow => {
                return Err(format!("{}: already exists ({flags})", p.display()));
            }
            _ => {}
        }
    }
    Ok(())
}

/// Writes the sidecar `meta` beside `out`, atomically.
fn write_meta(out: &Path, meta: &SweepMeta) -> Result<(), String> {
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
fn summarise(out: &Path, meta: &SweepMeta, runs: u64) -> Result<Summary, String> {
    let columns = meta.layout().map_err(|e| e.to_string())?;
    let mut expect = Expect::of_meta(meta).map_err(|e| format!("{}: {e}", out.display()))?;
    let base = serde_json::from_value::<crate::sim::Scenario>(meta.base.clone()).ok();
    let mut b = Builder::new(&columns, &meta.spec)
        .with_noise_per_run(base.and_then(|b| meta.spec.noise_per_run(&b)));
    for_each_row(out, &columns, expect.len(), |row| {
        expect.check(&row)?;
        b.add(&row);
        Ok(())
    })
    .map_err(|e| e.to_string())?;
    Ok(b.finish(&out.display().to_string(), runs))
}

fn print_summary(s: &Summary, preset: &str, json: bool, status: Exit) -> Exit {
    let text = if json {
        let mut t = serde_json::to_string_pretty(s).unwrap_or_default();
        t.push('\n');
        t
    } else {
        s.text(preset)
    };
    emit(&text, status)
}

/// `armlab sweep PRESET … --out FILE.csv`.
fn sweep(a: &SweepArgs) -> Result<Exit, String> {
    let (Some(preset), Some(out)) = (a.preset.as_deref(), a.out.as_deref()) else {
        return Err("armlab sweep needs PRESET and --out FILE.csv".into());
    };
    let Ready {
        plan,
        all,
        columns,
        mut meta,
        file,
        done,
    } = ready(a, preset, out)?;
    let stop = Stop::default();
    let signals = stop_on_signals(&stop, true);
    let todo = all.skip(done);
    let jobs = a.jobs.map_or_else(default_jobs, usize::from);
    let progress = std::io::stderr().is_terminal() && !a.quiet;
    let t0 = Instant::now();
    let rows = RowSink {
        out,
        file,
        columns: &columns,
        progress,
    };
    let ran = write_rows(&plan, &todo, jobs, &stop.flag, rows);
    meta.rows = done + ran.rows;
    meta.complete = meta.rows == all.len();
    meta.finished = Some(now_utc());
    meta.pid = None;
    let meta_written = write_meta(out, &meta);
    drop(signals);
    if let Some(e) = ran.error {
        return Err(e);
    }
    meta_written?;
    if !a.quiet {
        let secs = t0.elapsed().as_secs_f64();
        let line = if ran.interrupted {
            format!(
                "armlab sweep: interrupted after {} of {} runs; {} holds {} complete rows of {} \
                 (--resume to finish)",
                ran.rows,
                todo.len(),
                out.display(),
                meta.rows,
                all.len()
            )
        } else {
            format!(
                "armlab sweep: {} runs in {secs:.1} s ({:.1} runs/s, {jobs} jobs), {} \
                 with a divergence; {} holds {} rows",
                ran.rows,
                ran.rows as f64 / secs.max(1e-9),
                ran.diverged,
                out.display(),
                meta.rows
            )
        };
        super::out::note(&line);
    }
    let summary = summarise(out, &meta, all.len())?;
    let status = if ran.interrupted {
        interrupted(&stop)
    } else {
        Exit::Success
    };
    Ok(print_summary(&summary, preset, a.json, status))
}

/// A sweep ready to run: its plan, the runs it has (of its shard), their columns, its sidecar
/// as written, and the CSV, open for appending, with the `done` runs it already holds.
struct Ready {
    plan: Plan,
    all: Todo,
    columns: Columns,
    meta: SweepMeta,
    file: File,
    done: u64,
}

/// Everything checked before anything is written (the spec, each run's parameters, the
/// targets), then the CSV created or, with `--resume`, opened, and the sidecar written.
fn ready(a: &SweepArgs, preset: &str, out: &Path) -> Result<Ready, String> {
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
    })
    .map_err(|e| e.to_string())?;
    let all = Todo::of(plan.total(), shard);
    for i in all.indices() {
        plan.check(i).map_err(|e| e.to_string())?;
    }
    check_out(
        out,
        &meta_path(out),
        a.resume || a.force,
        "use --resume to continue it, --force to replace it",
    )?;
    export::remove_stale_parts(&dir_of(out));
    let columns: Columns = plan.columns();
    let mut meta = SweepMeta::new(&plan, shard, now_utc());
    meta.pid = Some(std::process::id());
    let resuming = a.resume && out.exists();
    let (file, done) = if resuming {
        resume(out, &plan, &all, &mut meta)?
    } else {
        if a.force && std::fs::metadata(out).is_ok_and(|m| m.is_file()) {
            // Not from under a sweep that is writing it.
            drop(lock_existing(out)?);
        }
        (create(out, a.force || a.resume, &columns)?, 0)
    };
    meta.rows = done;
    meta.complete = done == all.len();
    if let Err(e) = write_meta(out, &meta) {
        if !resuming {
            let _ = std::fs::remove_file(out);
        }
        return Err(e);
    }
    Ok(Ready {
        plan,
        all,
        columns,
        meta,
        file,
        done,
    })
}

/// The sweep CSV `out`, when there is one, opened for reading and writing and locked: through
/// the one reading path's checks (a regular file, through links), refused when another sweep
/// holds its lock (naming that sweep's pid, from the sidecar).
fn lock_existing(out: &Path) -> Result<Option<File>, String> {
    use std::os::unix::fs::OpenOptionsExt as _;
    match std::fs::metadata(out) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        _ => {}
    }
    crate::preset::open_limited(out, u64::MAX, crate::preset::SWEEP_CSV)
        .map_err(|e| format!("{}: {e}", out.display()))?;
    let file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .custom_flags(rustix::fs::OFlags::NONBLOCK.bits() as i32)
        .open(out)
        .map_err(io_err(out))?;
    if lock::try_lock(&file).map_err(io_err(out))? {
        return Ok(Some(file));
    }
    let holder = SweepMeta::read(&meta_path(out))
        .ok()
        .and_then(|m| m.pid)
        .map_or_else(
            || "its pid is not in the sidecar".to_string(),
            |p| format!("pid {p}"),
        );
    Err(format!(
        "{}: another armlab sweep ({holder}) is writing it; wait for it to finish, or stop it",
        out.display()
    ))
}

/// `--resume` of `out`: locked, its sidecar checked against `meta` (which takes the first
/// start), its rows checked against `plan`'s runs `all` and counted; the file, positioned at its
/// end, and how many runs of `all` it holds.
fn resume(
    out: &Path,
    plan: &Plan,
    all: &Todo,
    meta: &mut SweepMeta,
) -> Result<(File, u64), String> {
    let Some(mut file) = lock_existing(out)? else {
        return Err(format!("--resume {}: no such file", out.display()));
    };
    let old = SweepMeta::read(&meta_path(out)).map_err(|e| {
        format!("--resume: {e} (the sidecar is needed to resume; --force starts again)")
    })?;
    if let Some(d) = old.differs(meta, false) {
        return Err(format!(
            "--resume: {} holds another sweep: {d}",
            out.display()
        ));
    }
    let mut expect = Expect::of_plan(plan, *all);
    let done = scan_for_resume(&mut file, out, &plan.columns(), all.len(), |r| {
        expect.check(r)
    })
    .map_err(|e| format!("--resume: {e} (--force starts again)"))?;
    meta.started = old.started;
    Ok((file, done))
}

/// The file name of `path`, for [`export::stage`].
fn name_of(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// A new `out` (replacing one only when `replace`), its header written: through the one
/// writing path ([`export::stage`]: a part file put in place, a link replaced rather than
/// written through, the umask honoured), locked before it is in place, and returned open.
fn create(out: &Path, replace: bool, columns: &Columns) -> Result<File, String> {
    let dir = dir_of(out);
    let mut part = export::stage(&dir, &name_of(out), replace).map_err(|e| e.to_string())?;
    let mut w = csv_writer(part.file());
    w.write_record(columns.header())
        .and_then(|()| w.flush().map_err(csv::Error::from))
        .map_err(|e| format!("{}: {e}", out.display()))?;
    drop(w);
    lock::try_lock(part.file()).map_err(io_err(out))?;
    let mut placed = export::place_all(vec![part], replace, &dir).map_err(|e| e.to_string())?;
    placed
        .pop()
        .map(|(_, f)| f)
        .ok_or_else(|| format!("{}: not written", out.display()))
}

/// What the runs of a sweep left: the rows written, whether a signal stopped them, how many
/// had a divergence, and the error that stopped them, if one did.
struct Ran {
    rows: u64,
    interrupted: bool,
    diverged: u64,
    error: Option<String>,
}

/// Where the rows of a sweep go: the CSV `out`, open as `file`, in `columns`; with a progress
/// bar on standard error when `progress`.
struct RowSink<'a> {
    out: &'a Path,
    file: File,
    columns: &'a Columns,
    progress: bool,
}

/// Runs `todo` on `jobs` threads, each row appended to the CSV and flushed as it comes, in
/// order, until done or `stop`; the file synced at the end.
fn write_rows(plan: &Plan, todo: &Todo, jobs: usize, stop: &AtomicBool, to: RowSink<'_>) -> Ran {
    let RowSink {
        out,
        file,
        columns,
        progress,
    } = to;
    let pb = super::out::progress_bar(todo.len(), ["runs", "runs/s"], progress);
    pb.set_message("0 diverged");
    let mut diverged = 0u64;
    let mut writer = csv_writer(file);
    let result = execute(plan, todo, jobs, stop, |row| {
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
    let (rows, interrupted, error) = match (result, synced) {
        (Ok(Done { rows, interrupted }), Ok(())) => (rows, interrupted, None),
        (Ok(Done { rows, .. }), Err(e)) => (rows, false, Some(e)),
        (Err(e), _) => (0, false, Some(e)),
    };
    Ran {
        rows,
        interrupted,
        diverged,
        error,
    }
}

/// One input of a merge: its reader, the rows its sidecar's plan gives it, and its next
/// record.
struct Input {
    path: PathBuf,
    reader: csv::Reader<std::io::BufReader<Bounded>>,
    columns: Columns,
    expect: Expect,
    next: Option<(u64, csv::StringRecord)>,
}

impl Input {
    /// Opens `path` (of sidecar `meta`, in `columns`), checks its header, and reads its first
    /// row.
    fn open(path: &Path, meta: &SweepMeta, columns: &Columns) -> Result<Input, String> {
        let header = columns.header();
        let expect = Expect::of_meta(meta).map_err(|e| format!("{}: {e}", path.display()))?;
        let f = open_csv(path, columns, expect.len()).map_err(|e| e.to_string())?;
        let mut input = Input {
            path: path.to_path_buf(),
            reader: csv_reader(std::io::BufReader::new(f)),
            columns: columns.clone(),
            expect,
            next: None,
        };
        let mut h = csv::StringRecord::new();
        let ok = input
            .reader
            .read_record(&mut h)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        if !ok || h.iter().ne(header.iter().map(String::as_str)) {
            return Err(format!(
                "{}: line 1: the header is not its sidecar's",
                path.display()
            ));
        }
        input.advance()?;
        Ok(input)
    }

    fn advance(&mut self) -> Result<(), String> {
        let mut rec = csv::StringRecord::new();
        self.next = if self
            .reader
            .read_record(&mut rec)
            .map_err(|e| format!("{}: {e}", self.path.display()))?
        {
            let line = rec.position().map_or(0, csv::Position::line);
            let row = self
                .columns
                .parse(&rec)
                .and_then(|row| self.expect.check(&row).map(|()| row))
                .map_err(|e| format!("{}: line {line}: {e}", self.path.display()))?;
            Some((row.index, rec))
        } else {
            None
        };
        Ok(())
    }
}

/// `armlab sweep merge`.
fn merge(m: &MergeArgs) -> Result<Exit, String> {
    let stop = Stop::default();
    let (summary, preset, cut) = merge_files(&m.inputs, &m.out, m.force, &stop)?;
    let status = if cut {
        interrupted(&stop)
    } else {
        Exit::Success
    };
    Ok(match summary {
        Some(s) => print_summary(&s, &preset, m.json, status),
        None => status,
    })
}

/// Joins `inputs` into `out`; returns the summary (none when interrupted), the preset, and
/// whether a signal stopped it.
fn merge_files(
    inputs: &[PathBuf],
    out: &Path,
    force: bool,
    stop: &Stop,
) -> Result<(Option<Summary>, String, bool), String> {
    let metas = inputs
        .iter()
        .map(|p| SweepMeta::read(&meta_path(p)))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| e.to_string())?;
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
    let columns = first.layout().map_err(|e| e.to_string())?;
    let header = columns.header();
    let mut ins = inputs
        .iter()
        .zip(&metas)
        .map(|(p, m)| Input::open(p, m, &columns))
        .collect::<Result<Vec<_>, _>>()?;
    let _signals = stop_on_signals(stop, false);
    // The CSV and its sidecar through the one writing path, put in place together or not at
    // all: a failed merge leaves no output.
    let mut csv_part = export::stage(&dir, &name_of(out), force).map_err(|e| e.to_string())?;
    let werr = |e: std::io::Error| format!("{}: cannot write: {e}", out.display());
    {
        let mut w = csv_writer(std::io::BufWriter::new(csv_part.file()));
        w.write_record(&header)
            .map_err(|e| format!("{}: cannot write: {e}", out.display()))?;
        if !interleave(&mut ins, first.runs, &mut w, out, &stop.flag)? {
            return Ok((None, first.spec.preset.clone(), true));
        }
        w.flush().map_err(werr)?;
    }
    let meta = merged_meta(&metas);
    let mut meta_part =
        export::stage(&dir, &name_of(&out_meta), force).map_err(|e| e.to_string())?;
    meta_part
        .file()
        .write_all(&meta.to_json())
        .map_err(|e| format!("{}: cannot write: {e}", out_meta.display()))?;
    export::place_all(vec![csv_part, meta_part], force, &dir).map_err(|e| e.to_string())?;
    let summary = summarise(out, &meta, meta.runs)?;
    let _ = std::io::stderr().flush();
    Ok((Some(summary), meta.spec.preset.clone(), false))
}

/// Writes runs 0 … `runs` − 1 into `w` in order, each from the one input that holds it; false
/// when `stop` was set first. Errors name a run listed twice, out of order, in two inputs, in
/// none, or beyond the sweep.
fn interleave<W: std::io::Write>(
    ins: &mut [Input],
    runs: u64,
    w: &mut csv::Writer<W>,
    out: &Path,
    stop: &AtomicBool,
) -> Result<bool, String> {
    for want in 0..runs {
        if stop.load(Ordering::Relaxed) {
            return Ok(false);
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
                "merge: run {want} of {runs} is in none of the inputs (a missing or \
                 unfinished shard?)"
            ));
        };
        if let Some((_, rec)) = &ins[h].next {
            w.write_record(rec)
                .map_err(|e| format!("{}: cannot write: {e}", out.display()))?;
        }
        ins[h].advance()?;
    }
    if let Some(input) = ins.iter().find(|i| i.next.is_some()) {
        let i = input.next.as_ref().map_or(0, |n| n.0);
        return Err(format!(
            "{}: run {i} is beyond the sweep's {runs} runs",
            input.path.display()
        ));
    }
    Ok(true)
}

/// The sidecar of the merged CSV: the shards' spec, no shard, every row, complete, from the
/// first start to the last finish.
fn merged_meta(metas: &[SweepMeta]) -> SweepMeta {
    let first = &metas[0];
    let mut meta = first.clone();
    meta.shard = None;
    meta.pid = None;
    meta.rows = first.runs;
    meta.complete = true;
    meta.started = metas
        .iter()
        .map(|m| m.started.clone())
        .min()
        .unwrap_or_default();
    meta.finished = metas.iter().filter_map(|m| m.finished.clone()).max();
    meta
}

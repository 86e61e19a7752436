//! `armlab tune`: the files, the signals, the progress and the exit status around
//! [`crate::sweep::tune`].
//!
//! Exit status: 0 when the search ran (infeasible candidates included) and the tuned preset is
//! written, 2 for a bad flag or a file that cannot be read or written (nothing is written for a
//! bad flag), 3 when no candidate was feasible (no preset is written), 128 + n when signal n
//! stopped it (130 for Ctrl-C, 143 for SIGTERM): the history then holds the complete rows, its
//! sidecar counts them, the best so far is written as the tuned preset, and `--resume`
//! continues. A second signal exits at once (the rows written stay complete). The signal policy
//! and the writing path are the sweep's ([`crate::signals`], [`crate::files::export`]).

use std::fs::File;
use std::io::{IsTerminal as _, Seek as _};
use std::path::{Path, PathBuf};

use super::args::TuneArgs;
use super::out::{Exit, Failed, emit};
use super::run::default_jobs;
use crate::files::{export, lock};
use crate::signals::{self, Stop};
use crate::sweep::rows::{csv_reader, csv_writer};
use crate::sweep::tune::history::{self, BestMeta, TuneMeta};
use crate::sweep::tune::search::{self, Ended, Record, SearchOutcome};
use crate::sweep::tune::{Tune, TuneSpec};
use crate::sweep::{dir_of, meta_path, now_utc};

/// `armlab tune PRESET --vary KEY=LO:HI … --out TUNED.toml`.
pub fn run(a: &TuneArgs) -> Result<Exit, Failed> {
    Ok(tune(a)?)
}

fn spec_of(a: &TuneArgs) -> TuneSpec {
    TuneSpec {
        preset: a.preset.clone(),
        set: a.set.clone(),
        controller: a.controller.clone(),
        alone: a.alone,
        vary: a.vary.clone(),
        over: a.over.clone(),
        objective: a.objective.clone(),
        reduce: a.reduce.clone(),
        method: a.method.clone(),
        budget: a.budget,
        seed: a.seed,
        no_clamp: a.no_clamp,
    }
}

/// The file name of `path`.
fn name_of(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Refuses a target that is a folder or not a regular file, an existing one unless allowed,
/// and a folder that is not there.
fn check_target(path: &Path, flag: &str, allow: bool, how: &str) -> Result<(), String> {
    let dir = dir_of(path);
    if !std::fs::metadata(&dir).is_ok_and(|m| m.is_dir()) {
        return Err(format!(
            "{flag} {}: no such folder {}",
            path.display(),
            dir.display()
        ));
    }
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => Err(format!("{flag} {}: is a folder", path.display())),
        Ok(m) if !(m.is_file() || m.is_symlink()) => Err(format!(
            "{flag} {}: not a regular file; not replacing it",
            path.display()
        )),
        Ok(_) if !allow => Err(format!("{flag} {}: already exists ({how})", path.display())),
        _ => Ok(()),
    }
}

/// The history being written: the CSV, open and locked, and its sidecar.
struct History {
    path: PathBuf,
    writer: csv::Writer<File>,
    meta: TuneMeta,
}

/// Writes the sidecar of `h`, atomically.
fn write_meta(path: &Path, meta: &TuneMeta) -> Result<(), String> {
    let m = meta_path(path);
    export::write_files(&dir_of(path), &[(name_of(&m), meta.to_json())], true)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// A new history CSV, its header written, through the one writing path (a part file put in
/// place, locked before it is), and returned open.
fn create(path: &Path, replace: bool, header: &[String]) -> Result<File, String> {
    let dir = dir_of(path);
    let mut part = export::stage(&dir, &name_of(path), replace).map_err(|e| e.to_string())?;
    let mut w = csv_writer(part.file());
    w.write_record(header)
        .and_then(|()| w.flush().map_err(csv::Error::from))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    drop(w);
    lock::try_lock(part.file()).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut placed = export::place_all(vec![part], replace, &dir).map_err(|e| e.to_string())?;
    placed
        .pop()
        .map(|(_, f)| f)
        .ok_or_else(|| format!("{}: not written", path.display()))
}

/// The history `path` opened to continue: locked, its sidecar the same tune as `meta`, its
/// complete rows read (a torn last line cut off); the file positioned at its end.
fn reopen(path: &Path, tune: &Tune, meta: &mut TuneMeta) -> Result<(File, Vec<Record>), String> {
    use std::os::unix::fs::OpenOptionsExt as _;
    let io = |e: std::io::Error| format!("{}: {e}", path.display());
    crate::preset::open_limited(path, u64::MAX, "a tune history")
        .map_err(|e| format!("--resume {}: {e}", path.display()))?;
    let mut file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .custom_flags(rustix::fs::OFlags::NONBLOCK.bits() as i32)
        .open(path)
        .map_err(io)?;
    if !lock::try_lock(&file).map_err(io)? {
        return Err(format!(
            "{}: another armlab tune is writing it; wait for it to finish, or stop it",
            path.display()
        ));
    }
    let text = crate::preset::read_text_limited(&meta_path(path), 64 << 20, "a tune sidecar")
        .map_err(|e| {
            format!("--resume: {e} (the sidecar is needed to resume; --force starts again)")
        })?;
    let old: TuneMeta = serde_json::from_str(&text).map_err(|e| {
        format!(
            "--resume: {}: not a tune sidecar: {e}",
            meta_path(path).display()
        )
    })?;
    if let Some(d) = old.differs(meta) {
        return Err(format!(
            "--resume: {} holds another tune: {d}",
            path.display()
        ));
    }
    meta.started = old.started;
    let (records, end) = read_rows(&mut file, path, tune)?;
    file.set_len(end).map_err(io)?;
    file.seek(std::io::SeekFrom::End(0)).map_err(io)?;
    Ok((file, records))
}

/// The complete rows of an open history and the byte offset past the last of them (a last
/// line without its line end, torn by a kill, is left out).
fn read_rows(file: &mut File, path: &Path, tune: &Tune) -> Result<(Vec<Record>, u64), String> {
    use std::io::Read as _;
    let mut bytes = Vec::new();
    file.read_to_end(&mut bytes)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let cut = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let header = history::header(tune);
    let mut r = csv_reader(&bytes[..cut]);
    let mut rec = csv::StringRecord::new();
    let line = |n: usize| format!("--resume: {}: line {n}", path.display());
    let first = r
        .read_record(&mut rec)
        .map_err(|e| format!("{}: {e}", line(1)))?;
    if !first || rec.iter().ne(header.iter().map(String::as_str)) {
        return Err(format!("{}: the header is not this tune's", line(1)));
    }
    let mut records = Vec::new();
    while r
        .read_record(&mut rec)
        .map_err(|e| format!("{}: {e}", line(records.len() + 2)))?
    {
        let at = line(records.len() + 2);
        let row = history::parse(&rec, tune.dims.len(), tune.cases.len())
            .map_err(|e| format!("{at}: {e}"))?;
        if row.index != records.len() as u64 {
            return Err(format!("{at}: index {} out of order", row.index));
        }
        records.push(row);
    }
    Ok((records, cut as u64))
}

/// Opens the history (`--history`): created, or with `--resume` continued; its sidecar written.
fn open_history(a: &TuneArgs, tune: &Tune) -> Result<Option<(History, Vec<Record>)>, String> {
    let Some(path) = a.history.as_deref() else {
        return Ok(None);
    };
    let how = "use --resume to continue it, --force to replace it";
    check_target(path, "--history", a.resume || a.force, how)?;
    check_target(&meta_path(path), "--history", a.resume || a.force, how)?;
    export::remove_stale_parts(&dir_of(path));
    let mut meta = TuneMeta::new(tune, now_utc());
    meta.pid = Some(std::process::id());
    let (file, records) = if a.resume && path.exists() {
        reopen(path, tune, &mut meta)?
    } else {
        (
            create(path, a.force || a.resume, &meta.columns)?,
            Vec::new(),
        )
    };
    meta.rows = records.len() as u64;
    write_meta(path, &meta)?;
    Ok(Some((
        History {
            path: path.to_path_buf(),
            writer: csv_writer(file),
            meta,
        },
        records,
    )))
}

fn tune(a: &TuneArgs) -> Result<Exit, String> {
    let tune = Tune::compile(spec_of(a)).map_err(|e| e.to_string())?;
    check_target(&a.out, "--out", a.force || a.resume, "--force replaces it")?;
    let mut hist = open_history(a, &tune)?;
    let resumed = hist
        .as_mut()
        .map(|(_, r)| std::mem::take(r))
        .unwrap_or_default();
    let stop = Stop::default();
    let signals = signals::stop_flag(&stop, true);
    let jobs = a.jobs.map_or_else(default_jobs, usize::from);
    let show = std::io::stderr().is_terminal() && !a.quiet;
    let pb = super::out::progress_bar(tune.spec.budget, ["evaluations", "evals/s"], show);
    pb.set_position(resumed.len() as u64);
    pb.set_message("no feasible candidate yet");
    let mut best: Option<f64> = search::best(&resumed).and_then(|r| r.eval.objective);
    let mut writer = hist.as_mut().map(|(h, _)| (&mut h.writer, h.path.clone()));
    let mut sink = |r: &Record| -> Result<(), String> {
        if let Some((w, path)) = writer.as_mut() {
            w.write_record(history::fields(r))
                .and_then(|()| w.flush().map_err(csv::Error::from))
                .map_err(|e| format!("{}: cannot write: {e}", path.display()))?;
        }
        if let Some(v) = r.eval.objective
            && best.is_none_or(|b| v < b)
        {
            best = Some(v);
            pb.set_message(format!("best {}", crate::fmt::sci3(v)));
        }
        pb.inc(1);
        Ok(())
    };
    let outcome = search::run(&tune, jobs, &stop.flag, &resumed, &mut sink);
    pb.finish_and_clear();
    let closed = hist.map(|(h, _)| close(h, &outcome)).transpose();
    let written = write_preset(a, &tune, &outcome);
    drop(signals);
    closed?;
    let preset = written?;
    report(a, &tune, &outcome, resumed.len(), preset.as_deref(), &stop)
}

/// Syncs the history and writes its sidecar's final state.
fn close(h: History, outcome: &SearchOutcome) -> Result<(), String> {
    let History {
        path,
        writer,
        mut meta,
    } = h;
    let synced = writer
        .into_inner()
        .map_err(|e| e.to_string())
        .and_then(|f| f.sync_all().map_err(|e| e.to_string()))
        .map_err(|e| format!("{}: cannot write: {e}", path.display()));
    meta.rows = outcome.records.len() as u64;
    meta.finished = Some(now_utc());
    meta.ended = Some(ended_text(&outcome.ended).to_string());
    meta.pid = None;
    meta.best = search::best(&outcome.records).map(|r| BestMeta {
        index: r.index,
        objective: r.eval.objective.unwrap_or(f64::NAN),
        values: r.values.clone(),
    });
    let m = write_meta(&path, &meta);
    synced.and(m)
}

fn ended_text(e: &Ended) -> &str {
    match e {
        Ended::Budget => "budget",
        Ended::Converged => "converged",
        Ended::Stopped => "interrupted",
        Ended::Failed(why) => why,
    }
}

/// A flag's value as a shell reads it back: quoted when it holds anything but plain
/// characters.
fn shell_word(s: &str) -> String {
    let plain = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.,:=/+@%".contains(c));
    if plain {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

/// The command line of `spec`, as the tuned preset's comment gives it.
fn command_of(spec: &TuneSpec) -> String {
    let mut w = vec!["armlab tune".to_string(), shell_word(&spec.preset)];
    let mut flag = |f: &str, v: &str| w.push(format!("{f} {}", shell_word(v)));
    for s in &spec.set {
        flag("--set", s);
    }
    if let Some(c) = &spec.controller {
        flag("--controller", c);
    }
    for v in &spec.vary {
        flag("--vary", v);
    }
    for o in &spec.over {
        flag("--over", o);
    }
    flag("--objective", &spec.objective);
    flag("--reduce", &spec.reduce);
    flag("--method", &spec.method);
    flag("--budget", &spec.budget.to_string());
    flag("--seed", &spec.seed.to_string());
    if spec.no_clamp {
        w.push("--no-clamp".into());
    }
    if spec.alone {
        w.push("--alone".into());
    }
    w.join(" ")
}

/// The tuned preset's text: how it was found, in comments, then the preset.
fn preset_text(tune: &Tune, outcome: &SearchOutcome, best: &Record) -> String {
    let n = tune.cases.len();
    let mut head = vec![
        format!(
            "# armlab preset, found by armlab tune (armlab {})",
            env!("CARGO_PKG_VERSION")
        ),
        format!("# {}", command_of(&tune.spec)),
        format!(
            "# best of {} evaluations ({}): evaluation {}, generation {}",
            outcome.records.len(),
            ended_text(&outcome.ended),
            best.index,
            best.generation
        ),
        format!(
            "# objective {} of {} ({} over {n} scenario{}) = {}",
            tune.objective.text,
            tune.kind.key(),
            tune.reduce.name(),
            if n == 1 { "" } else { "s" },
            ryu::Buffer::new().format(best.eval.objective.unwrap_or(f64::NAN))
        ),
        "# tuned:".to_string(),
    ];
    for (d, &v) in tune.dims.iter().zip(&best.values) {
        let was = d.key.number(&tune.base).map_or("-".to_string(), |w| {
            ryu::Buffer::new().format(w).to_string()
        });
        head.push(format!(
            "#   {}: {was} -> {} (searched {} … {}{})",
            d.key.path(),
            ryu::Buffer::new().format(v),
            d.lo,
            d.hi,
            if d.log { ", log scale" } else { "" }
        ));
    }
    if n > 1 {
        head.push("# scenarios (--set each to run one):".into());
        head.extend(
            tune.cases
                .iter()
                .map(|c| format!("#   {}", c.set.join(" "))),
        );
    }
    let scn = tune.tuned(&best.values);
    let body = toml::to_string(&scn).unwrap_or_else(|e| format!("# cannot write: {e}\n"));
    format!("{}\n\n{body}", head.join("\n"))
}

/// Writes the best candidate as `--out`; `None` when there is none.
fn write_preset(
    a: &TuneArgs,
    tune: &Tune,
    outcome: &SearchOutcome,
) -> Result<Option<PathBuf>, String> {
    let Some(best) = search::best(&outcome.records) else {
        return Ok(None);
    };
    let text = preset_text(tune, outcome, best);
    export::write_files(
        &dir_of(&a.out),
        &[(name_of(&a.out), text.into_bytes())],
        a.force || a.resume,
    )
    .map_err(|e| e.to_string())?;
    Ok(Some(a.out.clone()))
}

/// The result as JSON.
fn json_of(tune: &Tune, outcome: &SearchOutcome, resumed: usize, preset: Option<&Path>) -> String {
    let keys: Vec<String> = tune.dims.iter().map(|d| d.key.path()).collect();
    let best = search::best(&outcome.records).map(|r| {
        let values: serde_json::Map<String, serde_json::Value> = keys
            .iter()
            .zip(&r.values)
            .map(|(k, &v)| (k.clone(), v.into()))
            .collect();
        let scenarios: Vec<serde_json::Value> = tune
            .cases
            .iter()
            .zip(&r.eval.measures)
            .map(|(c, m)| {
                serde_json::json!({
                    "set": c.set, "msse": m.msse, "mse": m.mse, "msat": m.msat, "clamped": m.clamped,
                })
            })
            .collect();
        serde_json::json!({
            "index": r.index, "generation": r.generation, "values": values,
            "objective": r.eval.objective, "scenarios": scenarios,
        })
    });
    let v = serde_json::json!({
        "preset": tune.spec.preset,
        "controller": tune.kind.key(),
        "method": tune.method.name(),
        "objective": tune.objective.text,
        "reduce": tune.reduce.name(),
        "budget": tune.spec.budget,
        "seed": tune.spec.seed,
        "evaluations": outcome.records.len(),
        "resumed": resumed,
        "feasible": outcome.records.iter().filter(|r| r.eval.objective.is_some()).count(),
        "ended": ended_text(&outcome.ended),
        "best": best,
        "out": preset.map(|p| p.display().to_string()),
    });
    let mut t = serde_json::to_string_pretty(&v).unwrap_or_default();
    t.push('\n');
    t
}

/// The result as text.
fn text_of(tune: &Tune, outcome: &SearchOutcome, preset: Option<&Path>) -> String {
    let n = outcome.records.len();
    let feasible = outcome
        .records
        .iter()
        .filter(|r| r.eval.objective.is_some())
        .count();
    let mut t = format!(
        "armlab tune: {} · {} · {} · {n} evaluations ({}), {feasible} feasible\n",
        tune.spec.preset,
        tune.kind.key(),
        tune.method.name(),
        ended_text(&outcome.ended)
    );
    let Some(best) = search::best(&outcome.records) else {
        t.push_str("no feasible candidate: no preset written\n");
        return t;
    };
    t.push_str(&format!(
        "best: evaluation {} (generation {}): {} = {}\n",
        best.index,
        best.generation,
        tune.objective.text,
        crate::fmt::sci3(best.eval.objective.unwrap_or(f64::NAN))
    ));
    let width = tune
        .dims
        .iter()
        .map(|d| d.key.path().len())
        .max()
        .unwrap_or(0);
    for (d, &v) in tune.dims.iter().zip(&best.values) {
        let was = d.key.number(&tune.base).unwrap_or(f64::NAN);
        t.push_str(&format!(
            "  {:width$}  {} -> {}\n",
            d.key.path(),
            crate::fmt::num(was),
            crate::fmt::num(v)
        ));
    }
    if let Some(p) = preset {
        t.push_str(&format!("wrote {}\n", p.display()));
    }
    t
}

fn report(
    a: &TuneArgs,
    tune: &Tune,
    outcome: &SearchOutcome,
    resumed: usize,
    preset: Option<&Path>,
    stop: &Stop,
) -> Result<Exit, String> {
    if let Ended::Failed(why) = &outcome.ended {
        return Err(why.clone());
    }
    let status = match (&outcome.ended, preset) {
        (Ended::Stopped, _) => {
            let sig = stop.signal().unwrap_or(signals::SIGINT);
            Exit::Interrupted(u8::try_from(signals::exit_status(sig)).unwrap_or(130))
        }
        (_, None) => Exit::Diverged,
        _ => Exit::Success,
    };
    let text = if a.json {
        json_of(tune, outcome, resumed, preset)
    } else {
        text_of(tune, outcome, preset)
    };
    Ok(emit(&text, status))
}

/// `armlab figures --tune HISTORY.csv`: the history and its sidecar read back, drawn.
pub fn figures(
    csv: &Path,
    out: &Path,
    format: crate::figures::Format,
    size: (u32, u32),
    force: bool,
) -> Result<Exit, Failed> {
    use crate::figures::{FigureOptions, TuneData, TuneKey, TunePoint};
    let data = (|| -> Result<TuneData, String> {
        let meta_file = meta_path(csv);
        let text = crate::preset::read_text_limited(&meta_file, 64 << 20, "a tune sidecar")
            .map_err(|e| format!("{e} (the sidecar is needed to draw the history)"))?;
        let meta: TuneMeta = serde_json::from_str(&text)
            .map_err(|e| format!("{}: not a tune sidecar: {e}", meta_file.display()))?;
        let records = read_history(csv, &meta)?;
        let keys = (meta.keys.iter().zip(&meta.log).zip(&meta.ranges))
            .map(|((p, &log), r)| TuneKey {
                path: p.clone(),
                log,
                lo: r[0],
                hi: r[1],
            })
            .collect();
        Ok(TuneData {
            name: name_of(csv),
            stem: csv
                .file_stem()
                .map_or_else(|| "tune".into(), |s| s.to_string_lossy().into_owned()),
            preset: meta.spec.preset.clone(),
            objective: meta.spec.objective.clone(),
            method: meta.spec.method.clone(),
            controller: meta.controller.clone(),
            keys,
            points: records
                .into_iter()
                .map(|r| TunePoint {
                    objective: r.eval.objective,
                    values: r.values,
                })
                .collect(),
        })
    })()
    .map_err(Failed::Input)?;
    let names = crate::figures::tune_file_names(&data, format);
    let paths: Vec<PathBuf> = names.iter().map(|n| out.join(n)).collect();
    export::check_targets(out, &paths, force)?;
    let files = crate::figures::render_tune(&data, &FigureOptions { format, size })
        .map_err(|e| format!("{}: {e}", csv.display()))?;
    let written = export::write_files(out, &files, force)?;
    Ok(emit(&super::out::wrote(&written), Exit::Success))
}

/// The rows of the history `csv` described by `meta` (its header checked).
fn read_history(csv: &Path, meta: &TuneMeta) -> Result<Vec<Record>, String> {
    let limit = 64 * (meta.columns.len() as u64 + 1) * (meta.spec.budget + 1);
    let text = crate::preset::read_text_limited(csv, limit, "a tune history")
        .map_err(|e| e.to_string())?;
    let mut r = csv_reader(text.as_bytes());
    let mut rec = csv::StringRecord::new();
    let at = |n: usize| format!("{}: line {n}", csv.display());
    let first = r
        .read_record(&mut rec)
        .map_err(|e| format!("{}: {e}", at(1)))?;
    if !first || rec.iter().ne(meta.columns.iter().map(String::as_str)) {
        return Err(format!("{}: the header is not its sidecar's", at(1)));
    }
    let mut out = Vec::new();
    while r
        .read_record(&mut rec)
        .map_err(|e| format!("{}: {e}", at(out.len() + 2)))?
    {
        let row = history::parse(&rec, meta.keys.len(), meta.scenarios.len())
            .map_err(|e| format!("{}: {e}", at(out.len() + 2)))?;
        out.push(row);
    }
    if out.is_empty() {
        return Err(format!("{}: the tune has no rows yet", csv.display()));
    }
    Ok(out)
}

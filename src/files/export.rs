//! CSV export: one file per controller with one row per step, plus a JSON sidecar with the
//! resolved preset, the armlab version and the measures. Files are written to temporary files in
//! the target folder and renamed into place; an existing file is never replaced unless forced.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use serde::{Deserialize, Serialize};
use tempfile::{NamedTempFile, TempPath};

use crate::files::journal::Entry;
pub use crate::files::name::plain_name;
use crate::report::Report;
use crate::sim::Scenario;
use crate::sim::controller::SignalDef;
use crate::sim::{ByController, ControllerKind, LabStep, StepRecord};

/// Why an export failed. Nothing partial is left behind in any case.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The target folder does not exist.
    #[error("export folder {}: no such folder", .0.display())]
    MissingDir(PathBuf),
    /// The target is not a folder.
    #[error("export folder {}: not a folder", .0.display())]
    NotADir(PathBuf),
    /// A file would be overwritten.
    #[error("{}: already exists (use --force to replace it)", .0.display())]
    Exists(PathBuf),
    /// A target that is not a plain file name in its folder ([`plain_name`]).
    #[error("{}: not a plain file name in its folder (no separators, `..` or control characters)", .0.display())]
    BadName(PathBuf),
    /// A target name taken by a device, a FIFO or a socket, which even --force does not replace.
    #[error("{}: not a regular file (a device, a FIFO or a socket); not replacing it", .0.display())]
    Special(PathBuf),
    /// A target name is taken by a folder, which even --force does not replace.
    #[error("{}: is a folder; not replacing it", .0.display())]
    TargetIsDir(PathBuf),
    /// No file can be created in the target folder.
    #[error("export folder {}: cannot create a file there: {}", dir.display(), describe(source))]
    Unwritable {
        /// The target folder.
        dir: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The process is being stopped by a signal ([`abandon`]): nothing is put in place.
    #[error("export interrupted: nothing was written")]
    Interrupted,
    /// Writing failed.
    #[error("{}: cannot write: {}", path.display(), describe(source))]
    Io {
        /// The file or folder concerned.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}

/// An I/O error in words, without the temporary file's name (tempfile appends it).
fn describe(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::Other => e
            .get_ref()
            .map_or_else(|| e.to_string(), |inner| inner.to_string()),
        kind => match e.raw_os_error() {
            Some(code) => format!("{kind} (os error {code})"),
            None => kind.to_string(),
        },
    }
}

/// The columns of one controller's CSV file: the state at t_k, the reference, the error, the
/// torque held over the step, the controller's exported signals (fuzzy + FNN's `tau_fn1_rad`,
/// `tau_fn2_rad`), the velocities and the clamp flags. Every row of a file has the same columns.
pub fn columns(signals: &[SignalDef]) -> Vec<String> {
    let mut c: Vec<String> = [
        "t_s", "q1_rad", "q2_rad", "qd1_rad", "qd2_rad", "e1_rad", "e2_rad", "tau1_nm", "tau2_nm",
    ]
    .map(String::from)
    .to_vec();
    for s in signals.iter().filter(|s| s.csv) {
        c.push(format!("{}1_{}", s.key, s.unit));
        c.push(format!("{}2_{}", s.key, s.unit));
    }
    c.extend(
        ["dq1_rad_s", "dq2_rad_s", "clamped1", "clamped2"]
            .map(String::from)
            .to_vec(),
    );
    c
}

/// The values of one CSV row (see [`columns`]).
struct RowValues<'a> {
    t_s: f64,
    q_ref: &'a [f64; 2],
    q: &'a [f64; 2],
    tau: &'a [f64; 2],
    csv_signals: &'a [[f64; 2]],
    dq: &'a [f64; 2],
    clamped: [bool; 2],
}

/// Writes one row of [`columns`] (floats in their shortest round-trip form, as serde does;
/// e = qd − q computed exactly as the Lab does).
fn write_row<W: std::io::Write>(w: &mut csv::Writer<W>, r: &RowValues<'_>) -> csv::Result<()> {
    let mut b = ryu::Buffer::new();
    let mut f = |w: &mut csv::Writer<W>, v: f64| w.write_field(b.format(v));
    f(w, r.t_s)?;
    f(w, r.q[0])?;
    f(w, r.q[1])?;
    f(w, r.q_ref[0])?;
    f(w, r.q_ref[1])?;
    f(w, r.q_ref[0] - r.q[0])?;
    f(w, r.q_ref[1] - r.q[1])?;
    f(w, r.tau[0])?;
    f(w, r.tau[1])?;
    for s in r.csv_signals {
        f(w, s[0])?;
        f(w, s[1])?;
    }
    f(w, r.dq[0])?;
    f(w, r.dq[1])?;
    w.write_field(if r.clamped[0] { "1" } else { "0" })?;
    w.write_field(if r.clamped[1] { "1" } else { "0" })?;
    w.write_record(None::<&[u8]>)
}

/// The most signals of one controller a CSV file carries.
pub const MAX_CSV_SIGNALS: usize = 2;

/// One controller's step, as much of it as an export needs (the workbench keeps these, not
/// whole records: a long run's history stays small).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogRecord {
    /// q (rad).
    pub q: [f64; 2],
    /// q̇ (rad/s).
    pub dq: [f64; 2],
    /// Applied torque (N·m).
    pub tau: [f64; 2],
    /// Clamp flags.
    pub clamped: [bool; 2],
    /// The controller's CSV signals, in order.
    pub csv: [[f64; 2]; MAX_CSV_SIGNALS],
}

impl LogRecord {
    /// The part of `r` an export needs, with `signals` its controller's definitions.
    pub fn of(r: &StepRecord, signals: &[SignalDef]) -> LogRecord {
        let mut csv = [[0.0; 2]; MAX_CSV_SIGNALS];
        for (slot, (i, _)) in signals
            .iter()
            .enumerate()
            .filter(|(_, s)| s.csv)
            .take(MAX_CSV_SIGNALS)
            .enumerate()
        {
            csv[slot] = r.signals[i];
        }
        LogRecord {
            q: r.q,
            dq: r.dq,
            tau: r.tau,
            clamped: r.clamped,
            csv,
        }
    }
}

const CHUNK: usize = 4096;

/// An append-only sequence stored in chunks: full chunks are shared (`Arc`), so a snapshot for
/// an export on another thread copies at most one chunk. Grows as needed, no reservation.
#[derive(Clone, Debug)]
pub struct Chunks<T> {
    frozen: Vec<Arc<Vec<T>>>,
    cur: Vec<T>,
}

impl<T> Default for Chunks<T> {
    fn default() -> Self {
        Chunks {
            frozen: Vec::new(),
            cur: Vec::new(),
        }
    }
}

impl<T: Clone> Chunks<T> {
    /// Appends.
    pub fn push(&mut self, v: T) {
        if self.cur.capacity() == 0 {
            self.cur.reserve_exact(CHUNK);
        }
        self.cur.push(v);
        if self.cur.len() == CHUNK {
            self.frozen.push(Arc::new(std::mem::take(&mut self.cur)));
        }
    }

    /// Items held.
    pub fn len(&self) -> usize {
        self.frozen.len() * CHUNK + self.cur.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The items, oldest first.
    pub fn iter(&self) -> impl Iterator<Item = &T> + '_ {
        self.frozen
            .iter()
            .flat_map(|c| c.iter())
            .chain(self.cur.iter())
    }

    /// Item `i` (oldest first), if held.
    pub fn get(&self, i: usize) -> Option<&T> {
        match self.frozen.get(i / CHUNK) {
            Some(c) => c.get(i % CHUNK),
            None if i / CHUNK == self.frozen.len() => self.cur.get(i % CHUNK),
            None => None,
        }
    }

    /// Drops everything.
    pub fn clear(&mut self) {
        self.frozen.clear();
        self.cur = Vec::new();
    }

    /// Item slots allocated (held or reserved): grows with the items, a chunk at a time.
    pub fn allocated(&self) -> usize {
        self.frozen.len() * CHUNK + self.cur.capacity()
    }
}

/// Every step of a run so far, as an export needs it: the reference per step, and per
/// controller its records (from k = 0 until it stopped). Holds at most `cap` steps.
#[derive(Clone, Debug)]
pub struct StepLog {
    dt: f64,
    cap: usize,
    q_ref: Chunks<[f64; 2]>,
    per: ByController<Chunks<LogRecord>>,
    signals: ByController<&'static [SignalDef]>,
}

impl StepLog {
    /// An empty log for `signals`' controllers at sample time `dt`, holding at most `cap` steps.
    pub fn new(dt: f64, cap: usize, signals: ByController<&'static [SignalDef]>) -> Self {
        StepLog {
            dt,
            cap,
            q_ref: Chunks::default(),
            per: signals.map(|_, _| Chunks::default()),
            signals,
        }
    }

    /// Appends one lockstep step (ignored once full).
    pub fn push(&mut self, step: &LabStep) {
        if self.q_ref.len() >= self.cap {
            return;
        }
        self.q_ref.push(step.q_ref);
        for (kind, r) in step.records.iter() {
            if let (Some(c), Some(sig)) = (self.per.get_mut(kind), self.signals.get(kind)) {
                c.push(LogRecord::of(r, sig));
            }
        }
    }

    /// Steps held.
    pub fn len(&self) -> usize {
        self.q_ref.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.q_ref.is_empty()
    }

    /// The most steps it holds.
    pub fn capacity(&self) -> usize {
        self.cap
    }

    /// Step `k`'s tracking error e = qd − q (as the CSV writes it) and applied torque of
    /// `kind`, per joint; `None` past what is held or after the controller stopped.
    pub fn at(&self, k: usize, kind: ControllerKind) -> Option<([f64; 2], [f64; 2])> {
        let q_ref = self.q_ref.get(k)?;
        let r = self.per.get(kind)?.get(k)?;
        Some(([q_ref[0] - r.q[0], q_ref[1] - r.q[1]], r.tau))
    }

    /// t of the last step held (s).
    pub fn t_last_s(&self) -> Option<f64> {
        self.len().checked_sub(1).map(|k| k as f64 * self.dt)
    }

    /// Drops everything.
    pub fn clear(&mut self) {
        self.q_ref.clear();
        for (_, c) in self.per.iter_mut() {
            c.clear();
        }
    }

    /// The controllers logged.
    pub fn kinds(&self) -> Vec<ControllerKind> {
        self.per.kinds().collect()
    }

    /// Writes the log as an export of `plan` (never replacing files unless `force`), counting
    /// the rows written into `progress`.
    pub fn export(
        &self,
        plan: ExportPlan,
        force: bool,
        report: &Report,
        session: Option<&Provenance<'_>>,
        progress: &AtomicU64,
    ) -> Result<Vec<PathBuf>, ExportError> {
        let mut sink = CsvSink::create(plan, force, &self.signals)?;
        for (kind, recs) in self.per.iter() {
            for ((k, r), q_ref) in recs.iter().enumerate().zip(self.q_ref.iter()) {
                let n_csv = self.signals.get(kind).map_or(0, |s| {
                    s.iter().filter(|d| d.csv).count().min(MAX_CSV_SIGNALS)
                });
                let row = RowValues {
                    t_s: k as f64 * self.dt,
                    q_ref,
                    q: &r.q,
                    tau: &r.tau,
                    csv_signals: &r.csv[..n_csv],
                    dq: &r.dq,
                    clamped: r.clamped,
                };
                sink.write(kind, &row)?;
                progress.fetch_add(1, Ordering::Relaxed);
            }
        }
        sink.steps = self.len();
        sink.finish_with(report, session)
    }

    /// Record slots allocated over every controller: a new log allocates none, and it grows a
    /// chunk at a time as steps arrive, whatever the length of the run.
    pub fn allocated(&self) -> usize {
        self.q_ref.allocated() + self.per.values().map(Chunks::allocated).sum::<usize>()
    }

    /// Rows an export of this log writes (for progress).
    pub fn rows(&self) -> u64 {
        self.per.values().map(|c| c.len() as u64).sum()
    }
}

/// How the exported run got its parameters: those it started with at t = 0 and every change
/// since, with the step it took effect at (a journal's events: `armlab replay` reads them).
#[derive(Clone, Copy, Debug)]
pub struct Provenance<'a> {
    /// The parameters at t = 0.
    pub initial_params: &'a Scenario,
    /// The changes since, in order.
    pub changes: &'a [Entry],
}

/// The sidecar beside an export's CSV files (`<stem>.meta.json`): written by every export,
/// read back by `armlab replay`, which takes the run's initial parameters and changes from it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sidecar {
    /// armlab's version.
    pub armlab_version: String,
    /// The CSV files, in controller order.
    pub files: Vec<String>,
    /// Simulated time covered (s).
    pub t_end_s: f64,
    /// Steps in the files.
    pub steps: usize,
    /// Report with the resolved preset (as it stood at the export) and measures.
    #[serde(flatten)]
    pub report: Report,
    /// The parameters at t = 0 of the exported run.
    pub initial_params: Scenario,
    /// The parameter changes since t = 0, each with the step it took effect at.
    pub changes: Vec<Entry>,
}

impl Sidecar {
    /// A sidecar from its JSON text.
    pub fn from_json(text: &str) -> Result<Sidecar, serde_json::Error> {
        serde_json::from_str(text)
    }
}

/// Where an export goes: `<dir>/<stem>-<controller>.csv` per controller, `<stem>.meta.json`.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportPlan {
    /// Target folder.
    pub dir: PathBuf,
    /// File stem.
    pub stem: String,
    /// The controllers exported, in display order.
    pub kinds: Vec<ControllerKind>,
}

impl ExportPlan {
    /// A plan for exactly these names.
    pub fn new(dir: impl Into<PathBuf>, stem: &str, kinds: &[ControllerKind]) -> Self {
        let mut kinds = kinds.to_vec();
        kinds.sort();
        kinds.dedup();
        ExportPlan {
            dir: dir.into(),
            stem: stem.to_string(),
            kinds,
        }
    }

    /// A plan whose files do not exist yet: `stem`, else `stem-2`, `stem-3`, …
    pub fn unique(dir: impl Into<PathBuf>, stem: &str, kinds: &[ControllerKind]) -> Self {
        let dir = dir.into();
        let mut n = 1;
        loop {
            let s = if n == 1 {
                stem.to_string()
            } else {
                format!("{stem}-{n}")
            };
            let plan = ExportPlan::new(dir.clone(), &s, kinds);
            if plan
                .paths()
                .iter()
                .all(|p| std::fs::symlink_metadata(p).is_err())
            {
                return plan;
            }
            n += 1;
        }
    }

    /// The CSV path of one controller.
    pub fn csv_path(&self, kind: ControllerKind) -> PathBuf {
        self.dir.join(format!("{}-{}.csv", self.stem, kind.key()))
    }

    /// The sidecar path.
    pub fn meta_path(&self) -> PathBuf {
        self.dir.join(format!("{}.meta.json", self.stem))
    }

    /// Every path: the CSV files in controller order, then the sidecar.
    pub fn paths(&self) -> Vec<PathBuf> {
        let mut p: Vec<PathBuf> = self.kinds.iter().map(|&k| self.csv_path(k)).collect();
        p.push(self.meta_path());
        p
    }

    /// Fails early when the folder is missing or a file would be overwritten without `force`.
    pub fn check(&self, force: bool) -> Result<(), ExportError> {
        check_targets(&self.dir, &self.paths(), force)
    }
}

/// Fails early when `dir` is missing or not a folder, or one of `paths` would be overwritten
/// without `force` (or is a folder, a device, a FIFO or a socket, which are never replaced), or
/// is not a plain file name in `dir` ([`plain_name`]).
pub fn check_targets(dir: &Path, paths: &[PathBuf], force: bool) -> Result<(), ExportError> {
    match std::fs::metadata(dir) {
        Err(_) => return Err(ExportError::MissingDir(dir.to_path_buf())),
        Ok(m) if !m.is_dir() => return Err(ExportError::NotADir(dir.to_path_buf())),
        Ok(_) => {}
    }
    for p in paths {
        if p.parent() != Some(dir) || p.file_name().is_none_or(|n| plain_name(n).is_err()) {
            return Err(ExportError::BadName(p.clone()));
        }
        match std::fs::symlink_metadata(p) {
            Ok(m) if m.is_dir() => return Err(ExportError::TargetIsDir(p.clone())),
            Ok(m) if !(m.is_file() || m.is_symlink()) => {
                return Err(ExportError::Special(p.clone()));
            }
            Ok(_) if !force => return Err(ExportError::Exists(p.clone())),
            _ => {}
        }
    }
    Ok(())
}

/// One controller's open CSV file.
struct CsvFile {
    writer: csv::Writer<NamedTempFile>,
    signals: &'static [SignalDef],
}

/// Streams rows into temporary files; [`CsvSink::finish`] renames them into place.
pub struct CsvSink {
    plan: ExportPlan,
    force: bool,
    files: ByController<CsvFile>,
    t_end_s: f64,
    steps: usize,
}

/// The prefix of armlab's temporary files: `.armlab-<pid>-`, so that a later export can tell a
/// stale one (its process is gone) from one being written.
fn part_prefix() -> String {
    format!(".armlab-{}-", std::process::id())
}

/// The folders this process has created part files in, for [`abandon`].
static PART_DIRS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
/// Held while an export moves its files into place (a few renames), so that [`abandon`] never
/// interrupts it halfway.
static PLACING: Mutex<()> = Mutex::new(());
/// Set by [`abandon`]: no part file is created and nothing is put in place any more.
static ABANDONED: AtomicBool = AtomicBool::new(false);

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Gives up every export of this process, for a signal that is about to end it: exports that
/// have not started putting their files in place never will, one that has finishes doing so
/// (a few renames), and every `.armlab-<pid>-*.part` file of this process is removed. Call it
/// just before `std::process::exit`; no temporary file outlives the process.
pub fn abandon() {
    let dirs = {
        let dirs = lock(&PART_DIRS);
        ABANDONED.store(true, Ordering::SeqCst);
        dirs.clone()
    };
    // Wait for an export that is moving its files into place; it will not start another.
    let _placing = lock(&PLACING);
    let prefix = part_prefix();
    for dir in dirs {
        let Ok(rd) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in rd.flatten() {
            let name = e.file_name();
            let name = name.to_string_lossy();
            if name.starts_with(&prefix) && name.ends_with(".part") {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
}

/// A temporary `.armlab-<pid>-*.part` file in `dir`, created with the mode of an ordinary file
/// (0o666 less the umask, as the shell would create it; tempfile's default is owner-only).
fn part_file(dir: &Path) -> Result<NamedTempFile, ExportError> {
    // Registered and created under one lock, so that [`abandon`] sees every part file.
    let mut dirs = lock(&PART_DIRS);
    if ABANDONED.load(Ordering::SeqCst) {
        return Err(ExportError::Interrupted);
    }
    if !dirs.iter().any(|d| d == dir) {
        dirs.push(dir.to_path_buf());
    }
    let mut b = tempfile::Builder::new();
    let prefix = part_prefix();
    b.prefix(&prefix).suffix(".part");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    b.tempfile_in(dir)
        .map_err(|source| ExportError::Unwritable {
            dir: dir.to_path_buf(),
            source,
        })
}

/// Removes the `.armlab-<pid>-*.part` and `.old` files in `dir` whose writing process no longer
/// runs (left by a `kill -9`, or a power cut). Files of running processes are left alone. On
/// systems without `/proc`, nothing is removed. Returns how many were removed.
pub fn remove_stale_parts(dir: &Path) -> usize {
    if !Path::new("/proc/self").exists() {
        return 0;
    }
    let Ok(rd) = std::fs::read_dir(dir) else {
        return 0;
    };
    let mut n = 0;
    for e in rd.flatten() {
        let name = e.file_name();
        let Some(name) = name.to_str() else { continue };
        let Some(rest) = name.strip_prefix(".armlab-") else {
            continue;
        };
        if !(name.ends_with(".part") || name.ends_with(".old")) {
            continue;
        }
        let Some(pid) = rest.split('-').next().and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        if pid != std::process::id()
            && !Path::new(&format!("/proc/{pid}")).exists()
            && std::fs::remove_file(e.path()).is_ok()
        {
            n += 1;
        }
    }
    n
}

impl CsvSink {
    /// Checks the plan and opens the temporary files in its folder; `signals` are each
    /// controller's signal definitions (their CSV columns).
    pub fn create(
        plan: ExportPlan,
        force: bool,
        signals: &ByController<&'static [SignalDef]>,
    ) -> Result<Self, ExportError> {
        plan.check(force)?;
        remove_stale_parts(&plan.dir);
        let mut files = ByController::new();
        for &kind in &plan.kinds {
            let sig = signals.get(kind).copied().unwrap_or(&[]);
            let mut writer = csv::Writer::from_writer(part_file(&plan.dir)?);
            writer
                .write_record(columns(sig))
                .map_err(|e| io_error(&plan, kind, e))?;
            files.insert(
                kind,
                CsvFile {
                    writer,
                    signals: sig,
                },
            );
        }
        Ok(CsvSink {
            plan,
            force,
            files,
            t_end_s: 0.0,
            steps: 0,
        })
    }

    /// Appends one lockstep step.
    pub fn push(&mut self, step: &LabStep) -> Result<(), ExportError> {
        for (kind, r) in step.records.iter() {
            self.push_record(kind, step.t_s, &step.q_ref, r)?;
        }
        self.steps += 1;
        Ok(())
    }

    /// Appends one record of one controller at time `t_s` with reference `q_ref`.
    pub fn push_record(
        &mut self,
        kind: ControllerKind,
        t_s: f64,
        q_ref: &[f64; 2],
        r: &StepRecord,
    ) -> Result<(), ExportError> {
        let Some(sig) = self.files.get(kind).map(|f| f.signals) else {
            return Ok(());
        };
        let mut csv = [[0.0; 2]; MAX_CSV_SIGNALS];
        let mut n = 0;
        for (i, _) in sig.iter().enumerate().filter(|(_, s)| s.csv) {
            if n < MAX_CSV_SIGNALS {
                csv[n] = r.signals[i];
                n += 1;
            }
        }
        let row = RowValues {
            t_s,
            q_ref,
            q: &r.q,
            tau: &r.tau,
            csv_signals: &csv[..n],
            dq: &r.dq,
            clamped: r.clamped,
        };
        self.write(kind, &row)
    }

    fn write(&mut self, kind: ControllerKind, row: &RowValues<'_>) -> Result<(), ExportError> {
        let Some(f) = self.files.get_mut(kind) else {
            return Ok(());
        };
        self.t_end_s = self.t_end_s.max(row.t_s);
        write_row(&mut f.writer, row).map_err(|e| io_error(&self.plan, kind, e))
    }

    /// Writes the sidecar and moves every file into place. Returns their paths.
    pub fn finish(self, report: &Report) -> Result<Vec<PathBuf>, ExportError> {
        self.finish_with(report, None)
    }

    /// [`CsvSink::finish`] with the run's initial parameters and changes for the sidecar
    /// (without, the run started with the report's parameters and nothing changed).
    pub fn finish_with(
        self,
        report: &Report,
        session: Option<&Provenance<'_>>,
    ) -> Result<Vec<PathBuf>, ExportError> {
        let paths = self.plan.paths();
        let name = |p: &PathBuf| {
            p.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        };
        let meta = Sidecar {
            armlab_version: env!("CARGO_PKG_VERSION").to_string(),
            files: paths[..paths.len() - 1].iter().map(name).collect(),
            t_end_s: self.t_end_s,
            steps: self.steps,
            report: report.clone(),
            initial_params: session.map_or(&report.params, |s| s.initial_params).clone(),
            changes: session.map_or(&[][..], |s| s.changes).to_vec(),
        };
        let dir = self.plan.dir.clone();
        let meta_path = self.plan.meta_path();
        let mut meta_file = part_file(&dir)?;
        serde_json::to_writer_pretty(&mut meta_file, &meta).map_err(|e| ExportError::Io {
            path: meta_path.clone(),
            source: std::io::Error::other(e),
        })?;
        meta_file
            .write_all(b"\n")
            .map_err(|source| ExportError::Io {
                path: meta_path.clone(),
                source,
            })?;
        let mut files = self.files;
        let mut out: Vec<(NamedTempFile, PathBuf)> = Vec::with_capacity(paths.len());
        for &kind in &self.plan.kinds {
            let path = self.plan.csv_path(kind);
            let Some(f) = files.remove(kind) else {
                continue;
            };
            let file = f.writer.into_inner().map_err(|e| ExportError::Io {
                path: path.clone(),
                source: e.into_error(),
            })?;
            out.push((file, path));
        }
        out.push((meta_file, meta_path));
        commit(out, self.force, &dir)
    }
}

fn io_error(plan: &ExportPlan, kind: ControllerKind, e: csv::Error) -> ExportError {
    ExportError::Io {
        path: plan.csv_path(kind),
        source: std::io::Error::other(e),
    }
}

/// Writes whole files (name, bytes) into `dir`, all or nothing: each into a temporary file,
/// synced, then renamed into place, never replacing an existing file unless `force`.
pub fn write_files(
    dir: &Path,
    files: &[(String, Vec<u8>)],
    force: bool,
) -> Result<Vec<PathBuf>, ExportError> {
    let paths: Vec<PathBuf> = files.iter().map(|(n, _)| dir.join(n)).collect();
    check_targets(dir, &paths, force)?;
    remove_stale_parts(dir);
    let mut staged = Vec::with_capacity(files.len());
    for ((_, bytes), path) in files.iter().zip(paths) {
        let mut f = part_file(dir)?;
        f.write_all(bytes).map_err(|source| ExportError::Io {
            path: path.clone(),
            source,
        })?;
        staged.push((f, path));
    }
    commit(staged, force, dir)
}

/// A file written as a part file in its target's folder ([`stage`]), then put in place with
/// the others of its set ([`place_all`]): what every file armlab writes goes through.
pub struct Staged {
    file: NamedTempFile,
    path: PathBuf,
}

impl Staged {
    /// The part file, to write into.
    pub fn file(&mut self) -> &mut std::fs::File {
        self.file.as_file_mut()
    }

    /// Where it goes.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// A part file in `dir` for the file `name` there, checked first as [`write_files`] checks
/// its targets ([`check_targets`]).
pub fn stage(dir: &Path, name: &str, force: bool) -> Result<Staged, ExportError> {
    let path = dir.join(name);
    check_targets(dir, std::slice::from_ref(&path), force)?;
    remove_stale_parts(dir);
    Ok(Staged {
        file: part_file(dir)?,
        path,
    })
}

/// Puts `staged` in place, all or nothing ([`commit`]), and returns each placed file, still
/// open (a sweep appends to its CSV after its header is in place).
pub fn place_all(
    staged: Vec<Staged>,
    force: bool,
    dir: &Path,
) -> Result<Vec<(PathBuf, std::fs::File)>, ExportError> {
    commit_open(
        staged.into_iter().map(|s| (s.file, s.path)).collect(),
        force,
        dir,
    )
}

/// Syncs every staged file, then moves each into place; a failure undoes what was placed and
/// restores what `force` moved aside, so nothing partial stays and nothing is lost.
fn commit(
    staged: Vec<(NamedTempFile, PathBuf)>,
    force: bool,
    dir: &Path,
) -> Result<Vec<PathBuf>, ExportError> {
    Ok(commit_open(staged, force, dir)?
        .into_iter()
        .map(|(p, _)| p)
        .collect())
}

/// [`commit`], the placed files kept open.
fn commit_open(
    staged: Vec<(NamedTempFile, PathBuf)>,
    force: bool,
    dir: &Path,
) -> Result<Vec<(PathBuf, std::fs::File)>, ExportError> {
    // Everything on disk before anything is put in place.
    for (file, path) in &staged {
        file.as_file()
            .sync_all()
            .map_err(|source| ExportError::Io {
                path: path.clone(),
                source,
            })?;
    }
    // From here on, all files are placed or none: a signal waits for the renames.
    let _placing = lock(&PLACING);
    if ABANDONED.load(Ordering::SeqCst) {
        return Err(ExportError::Interrupted);
    }
    let mut placed: Vec<(PathBuf, Option<TempPath>, std::fs::File)> = Vec::new();
    for (file, path) in staged {
        match place(file, &path, force, dir) {
            Ok((backup, f)) => placed.push((path, backup, f)),
            Err(e) => {
                for (p, backup, _) in placed.into_iter().rev() {
                    let _ = std::fs::remove_file(&p);
                    if let Some(b) = backup {
                        let _ = std::fs::rename(&b, &p);
                    }
                }
                return Err(e);
            }
        }
    }
    // Success: the replaced files' backups go (dropping a TempPath deletes it).
    Ok(placed.into_iter().map(|(p, _, f)| (p, f)).collect())
}

/// Moves `file` to `path` without ever replacing what is there: with `force`, an existing file is
/// first moved aside to a backup in `dir` (returned, to restore or drop), and put back if the
/// move fails.
fn place(
    file: NamedTempFile,
    path: &Path,
    force: bool,
    dir: &Path,
) -> Result<(Option<TempPath>, std::fs::File), ExportError> {
    let io = |source| ExportError::Io {
        path: path.to_path_buf(),
        source,
    };
    let backup = match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => return Err(ExportError::TargetIsDir(path.to_path_buf())),
        Ok(_) if force => {
            let b = tempfile::Builder::new()
                .prefix(&part_prefix())
                .suffix(".old")
                .tempfile_in(dir)
                .map_err(|source| ExportError::Unwritable {
                    dir: dir.to_path_buf(),
                    source,
                })?
                .into_temp_path();
            std::fs::rename(path, &b).map_err(io)?;
            Some(b)
        }
        Ok(_) => return Err(ExportError::Exists(path.to_path_buf())),
        Err(_) => None,
    };
    match file.persist_noclobber(path) {
        Ok(f) => Ok((backup, f)),
        Err(e) => {
            if let Some(b) = &backup {
                let _ = std::fs::rename(b, path);
            }
            Err(if e.error.kind() == std::io::ErrorKind::AlreadyExists {
                ExportError::Exists(path.to_path_buf())
            } else {
                io(e.error)
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sidecar_reads_back_as_it_was_written() {
        let mut scn = crate::preset::parse(crate::preset::builtin("case2-b100").unwrap()).unwrap();
        scn.sim.duration_s = 0.5;
        scn.lab.controllers = crate::sim::ControllerKind::ALL.to_vec();
        let mut lab = crate::sim::Lab::new(scn.clone());
        lab.run_to_end(|_| {});
        let sidecar = Sidecar {
            armlab_version: "test".into(),
            files: vec!["a.csv".into()],
            t_end_s: 0.499,
            steps: 500,
            report: Report::new("case2-b100", &lab),
            initial_params: scn,
            changes: vec![Entry::set(3, "plant.m2", "4")],
        };
        let text = serde_json::to_string_pretty(&sidecar).unwrap();
        let back = Sidecar::from_json(&text).unwrap();
        assert_eq!(back, sidecar);
        assert_eq!(serde_json::to_string_pretty(&back).unwrap(), text);
    }
}

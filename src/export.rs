//! CSV export: one file per controller with one typed row per step, plus a JSON sidecar with the
//! resolved preset, the armlab version and the measures. Files are written to temporary files in
//! the target folder and renamed into place; an existing file is never replaced unless forced.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;
use tempfile::{NamedTempFile, TempPath};

use crate::report::Report;
use crate::sim::{ControllerKind, LabStep, StepRecord};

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

/// One CSV row: the state at t_k, the reference, the error and the torque held over the step.
/// The FNN columns exist only for the controller that has an FNN (fuzzy + FNN); each file has
/// one controller, so its columns are the same on every row.
#[derive(Debug, Serialize)]
pub struct Row {
    t_s: f64,
    q1_rad: f64,
    q2_rad: f64,
    qd1_rad: f64,
    qd2_rad: f64,
    e1_rad: f64,
    e2_rad: f64,
    tau1_nm: f64,
    tau2_nm: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    tau_fn1_rad: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    tau_fn2_rad: Option<f64>,
    dq1_rad_s: f64,
    dq2_rad_s: f64,
    clamped1: u8,
    clamped2: u8,
}

impl From<&StepRecord> for Row {
    fn from(r: &StepRecord) -> Self {
        Row {
            t_s: r.t_s,
            q1_rad: r.q[0],
            q2_rad: r.q[1],
            qd1_rad: r.q_ref[0],
            qd2_rad: r.q_ref[1],
            e1_rad: r.e[0],
            e2_rad: r.e[1],
            tau1_nm: r.tau[0],
            tau2_nm: r.tau[1],
            tau_fn1_rad: r.tau_fn.map(|t| t[0]),
            tau_fn2_rad: r.tau_fn.map(|t| t[1]),
            dq1_rad_s: r.dq[0],
            dq2_rad_s: r.dq[1],
            clamped1: u8::from(r.clamped[0]),
            clamped2: u8::from(r.clamped[1]),
        }
    }
}

/// The sidecar written beside the CSV files.
#[derive(Debug, Serialize)]
pub struct Meta<'a> {
    /// armlab's version.
    pub armlab_version: &'a str,
    /// The CSV files, by controller.
    pub files: [String; 2],
    /// Simulated time covered (s).
    pub t_end_s: f64,
    /// Report with the resolved preset and measures.
    #[serde(flatten)]
    pub report: &'a Report,
}

/// Where an export goes: `<dir>/<stem>-computed_torque.csv`, `<stem>-fuzzy_fnn.csv`,
/// `<stem>.meta.json`.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportPlan {
    /// Target folder.
    pub dir: PathBuf,
    /// File stem.
    pub stem: String,
}

impl ExportPlan {
    /// A plan for exactly these names.
    pub fn new(dir: impl Into<PathBuf>, stem: &str) -> Self {
        ExportPlan {
            dir: dir.into(),
            stem: stem.to_string(),
        }
    }

    /// A plan whose files do not exist yet: `stem`, else `stem-2`, `stem-3`, …
    pub fn unique(dir: impl Into<PathBuf>, stem: &str) -> Self {
        let dir = dir.into();
        let mut n = 1;
        loop {
            let s = if n == 1 {
                stem.to_string()
            } else {
                format!("{stem}-{n}")
            };
            let plan = ExportPlan::new(dir.clone(), &s);
            if plan.paths().iter().all(|p| !p.exists()) {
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

    /// All three paths.
    pub fn paths(&self) -> [PathBuf; 3] {
        [
            self.csv_path(ControllerKind::ComputedTorque),
            self.csv_path(ControllerKind::FuzzyFnn),
            self.meta_path(),
        ]
    }

    /// Fails early when the folder is missing or a file would be overwritten without `force`.
    pub fn check(&self, force: bool) -> Result<(), ExportError> {
        match std::fs::metadata(&self.dir) {
            Err(_) => return Err(ExportError::MissingDir(self.dir.clone())),
            Ok(m) if !m.is_dir() => return Err(ExportError::NotADir(self.dir.clone())),
            Ok(_) => {}
        }
        for p in self.paths() {
            match std::fs::symlink_metadata(&p) {
                Ok(m) if m.is_dir() => return Err(ExportError::TargetIsDir(p)),
                Ok(_) if !force => return Err(ExportError::Exists(p)),
                _ => {}
            }
        }
        Ok(())
    }
}

/// Streams rows into temporary files; [`CsvSink::finish`] renames them into place.
pub struct CsvSink {
    plan: ExportPlan,
    force: bool,
    ct: csv::Writer<NamedTempFile>,
    ff: csv::Writer<NamedTempFile>,
    t_end_s: f64,
}

/// A temporary `.armlab-*.part` file in `dir`, created with the mode of an ordinary file
/// (0o666 less the umask, as the shell would create it; tempfile's default is owner-only).
fn part_file(dir: &Path) -> Result<NamedTempFile, ExportError> {
    let mut b = tempfile::Builder::new();
    b.prefix(".armlab-").suffix(".part");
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

impl CsvSink {
    /// Checks the plan and opens the temporary files in its folder.
    pub fn create(plan: ExportPlan, force: bool) -> Result<Self, ExportError> {
        plan.check(force)?;
        let ct = csv::Writer::from_writer(part_file(&plan.dir)?);
        let ff = csv::Writer::from_writer(part_file(&plan.dir)?);
        Ok(CsvSink {
            plan,
            force,
            ct,
            ff,
            t_end_s: 0.0,
        })
    }

    fn io(&self, kind: ControllerKind, e: csv::Error) -> ExportError {
        ExportError::Io {
            path: self.plan.csv_path(kind),
            source: std::io::Error::other(e),
        }
    }

    /// Appends one record of one controller.
    pub fn push_record(&mut self, kind: ControllerKind, r: &StepRecord) -> Result<(), ExportError> {
        let res = match kind {
            ControllerKind::ComputedTorque => self.ct.serialize(Row::from(r)),
            ControllerKind::FuzzyFnn => self.ff.serialize(Row::from(r)),
        };
        self.t_end_s = self.t_end_s.max(r.t_s);
        res.map_err(|e| self.io(kind, e))
    }

    /// Appends one lockstep step.
    pub fn push(&mut self, step: &LabStep) -> Result<(), ExportError> {
        for kind in ControllerKind::ALL {
            if let Some(r) = step.get(kind) {
                self.push_record(kind, r)?;
            }
        }
        Ok(())
    }

    /// Writes the sidecar and moves all three files into place. Returns their paths.
    pub fn finish(self, report: &Report) -> Result<[PathBuf; 3], ExportError> {
        let paths = self.plan.paths();
        let name = |p: &PathBuf| {
            p.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        };
        let meta = Meta {
            armlab_version: env!("CARGO_PKG_VERSION"),
            files: [name(&paths[0]), name(&paths[1])],
            t_end_s: self.t_end_s,
            report,
        };
        let dir = self.plan.dir.clone();
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| ExportError::Io { path, source }
        };
        let mut meta_file = part_file(&dir)?;
        serde_json::to_writer_pretty(&mut meta_file, &meta).map_err(|e| ExportError::Io {
            path: paths[2].clone(),
            source: std::io::Error::other(e),
        })?;
        meta_file.write_all(b"\n").map_err(io(&paths[2]))?;
        let ct = self
            .ct
            .into_inner()
            .map_err(|e| io(&paths[0])(e.into_error()))?;
        let ff = self
            .ff
            .into_inner()
            .map_err(|e| io(&paths[1])(e.into_error()))?;
        let files = [ct, ff, meta_file];
        // Everything on disk before anything is put in place.
        for (file, path) in files.iter().zip(paths.iter()) {
            file.as_file().sync_all().map_err(io(path))?;
        }
        let mut placed: Vec<(PathBuf, Option<TempPath>)> = Vec::new();
        for (file, path) in files.into_iter().zip(paths.iter()) {
            match place(file, path, self.force, &dir) {
                Ok(backup) => placed.push((path.clone(), backup)),
                Err(e) => {
                    // Undo what this export already put in place, restoring what --force
                    // moved aside, so nothing partial stays and nothing is lost.
                    for (p, backup) in placed.into_iter().rev() {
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
        drop(placed);
        Ok(paths)
    }
}

/// Moves `file` to `path` without ever replacing what is there: with `force`, an existing file is
/// first moved aside to a backup in `dir` (returned, to restore or drop), and put back if the
/// move fails.
fn place(
    file: NamedTempFile,
    path: &Path,
    force: bool,
    dir: &Path,
) -> Result<Option<TempPath>, ExportError> {
    let io = |source| ExportError::Io {
        path: path.to_path_buf(),
        source,
    };
    let backup = match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => return Err(ExportError::TargetIsDir(path.to_path_buf())),
        Ok(_) if force => {
            let b = tempfile::Builder::new()
                .prefix(".armlab-")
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
        Ok(_) => Ok(backup),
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

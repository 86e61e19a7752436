//! What the workbench asks of the world and only the edge does: file I/O.

use std::path::PathBuf;

use crate::app::ExportJob;
use crate::files::export::{ExportPlan, Provenance};

/// Carries an export out (blocking: file I/O): the folder made when missing, the files named
/// `stem`, `stem-2`, … so nothing is overwritten.
pub fn export(job: &ExportJob) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(&job.dir).map_err(|e| format!("{}: {e}", job.dir.display()))?;
    let plan = ExportPlan::unique(&job.dir, &job.stem, &job.log.kinds());
    let session = Provenance {
        initial_params: &job.initial,
        changes: &job.changes,
    };
    job.log
        .export(plan, false, &job.report, Some(&session), &job.progress)
        .map_err(|e| e.to_string())
}

//! The per-step export `run --export` and `replay --export` share: a streaming CSV sink for a
//! lab's controllers, their columns taken from the controllers themselves.

use std::path::Path;

use crate::files::export::{CsvSink, ExportError, ExportPlan};
use crate::sim::{ControllerKind, Lab};

/// The export of `lab`'s controllers into `dir` as `stem`: the targets checked (existing files
/// refused unless `force`), the part files created.
pub fn csv_sink(lab: &Lab, dir: &Path, stem: &str, force: bool) -> Result<CsvSink, ExportError> {
    let kinds: Vec<ControllerKind> = lab.kinds().collect();
    let plan = ExportPlan::new(dir, stem, &kinds);
    CsvSink::create(plan, force, &lab.signal_defs())
}

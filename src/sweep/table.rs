//! A sweep's results read back whole: the CSV's rows with the sidecar's spec, for the workbench's
//! robustness map and the sweep figures.

use std::path::Path;

use super::check::Expect;
use super::error::{FileError, SweepError};
use super::rows::{Columns, Row, for_each_record, open_csv};
use super::shard::Todo;
use super::{SweepMeta, meta_path};

/// One cell of a robustness map (or one run of a distribution), as the workbench's map and the
/// sweep figures show it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MapCell {
    /// The value shown (the worst of the cell's runs).
    Value(f64),
    /// The controller shown diverged (in the ratio map: fuzzy + FNN did).
    Diverged,
    /// No run there, or the measure is undefined.
    Missing,
}

/// A sweep CSV and its sidecar, read whole.
#[derive(Clone, Debug)]
pub struct SweepTable {
    /// The file's name, for the title.
    pub name: String,
    /// The sidecar.
    pub meta: SweepMeta,
    /// The columns.
    pub columns: Columns,
    /// The rows, in file (run-index) order.
    pub rows: Vec<Row>,
}

impl SweepTable {
    /// Reads `csv` and the sidecar beside it (`FILE.meta.json`). Errors name the file.
    pub fn load(csv: &Path) -> Result<SweepTable, SweepError> {
        let meta = SweepMeta::read(&meta_path(csv))?;
        let columns = meta
            .layout()
            .map_err(|e| SweepError::file(csv, FileError::Columns(e)))?;
        let file = open_csv(csv, &columns, Todo::of(meta.runs, meta.shard).len())?;
        let name = csv
            .file_name()
            .map_or_else(|| csv.display().to_string(), |n| n.to_string_lossy().into());
        SweepTable::from_reader(&name, meta, std::io::BufReader::new(file))
    }

    /// A table from a sidecar and the CSV's text (`name` names it in the title and errors),
    /// its rows held to the sidecar's plan ([`Expect`]).
    pub fn from_reader(
        name: &str,
        meta: SweepMeta,
        csv: impl std::io::Read,
    ) -> Result<SweepTable, SweepError> {
        let columns = meta
            .layout()
            .map_err(|e| SweepError::file(name, FileError::Columns(e)))?;
        let mut expect =
            Expect::of_meta(&meta).map_err(|e| SweepError::file(name, FileError::Plan(e)))?;
        let mut rows = Vec::new();
        for_each_record(name, csv, &columns, |r| {
            expect.check(&r)?;
            rows.push(r);
            Ok(())
        })?;
        Ok(SweepTable {
            name: name.to_string(),
            meta,
            columns,
            rows,
        })
    }

    /// True when the map is a grid (the sweep has `--vary` keys); false for a distribution.
    pub fn is_grid(&self) -> bool {
        !self.meta.spec.vary.is_empty()
    }

    /// The x and y axes: (key, values) of the first two `--vary` keys (y is absent for one).
    pub fn axes(
        &self,
    ) -> (
        Option<&crate::sweep::spec::Vary>,
        Option<&crate::sweep::spec::Vary>,
    ) {
        let v = &self.meta.spec.vary;
        (v.first(), v.get(1))
    }

    /// Cells across and up (1 × 1 for a distribution).
    pub fn grid_size(&self) -> (usize, usize) {
        let (x, y) = self.axes();
        (
            x.map_or(1, |v| v.values.len().max(1)),
            y.map_or(1, |v| v.values.len().max(1)),
        )
    }

    /// Runs that share one cell (extra `--vary` keys times samples).
    pub fn runs_per_cell(&self) -> u64 {
        let (nx, ny) = self.grid_size();
        (self.meta.runs / (nx * ny).max(1) as u64).max(1)
    }

    /// The cell (x, y from the bottom) of a run.
    pub fn cell_of(&self, index: u64) -> (usize, usize) {
        let (g, _) = self.meta.spec.grid_of(index);
        (
            g.first().copied().unwrap_or(0),
            g.get(1).copied().unwrap_or(0),
        )
    }
}

//! Why a sweep cannot be planned, or its files read: [`SweepError`] names the flag, the file or
//! the line; [`ArgError`] is what is wrong with one flag's value, [`RowError`] with one record of
//! a sweep CSV.

use std::path::PathBuf;

use crate::preset::{Invalid, LoadError, SetError};
use crate::schema::{KeyError, OverrideError};

/// Why a sweep cannot be planned or its files read.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The preset, or a `--set` (named by its flag).
    #[error(transparent)]
    Load(#[from] LoadError),
    /// A flag's value: `--vary plant.m2=0:9:10: 0 is out of range for plant.m2 …`.
    #[error("{flag}: {problem}")]
    Flag {
        /// The flag with its value as given (`--vary plant.m2=0:9:10`), or alone (`--seed`).
        flag: String,
        /// What is wrong with it.
        #[source]
        problem: ArgError,
    },
    /// Neither `--vary` nor Monte Carlo.
    #[error(
        "nothing to sweep: give --vary KEY=START:STOP:N (or KEY=v1,v2,…), or --samples N with \
         --dist KEY=LAW"
    )]
    NothingToSweep,
    /// A run whose scenario is invalid: the flag of the invalid key (every flag of the run
    /// for a rule that ties keys together), the run, its values.
    #[error("{flags}: run {index} ({values}) is invalid: {invalid}")]
    InvalidRun {
        /// The flags, comma-separated.
        flags: String,
        /// The run index.
        index: u64,
        /// Its values, `key = value`, comma-separated.
        values: String,
        /// The first invalid key (boxed: the error stays small on the happy path).
        invalid: Box<Invalid>,
    },
    /// A file of the sweep: `out.csv: cannot read: …`.
    #[error("{}: {problem}", .file.display())]
    File {
        /// The file.
        file: PathBuf,
        /// What is wrong with it.
        #[source]
        problem: FileError,
    },
    /// A line of a sweep CSV: `out.csv: line 3: field 4: …`.
    #[error("{}: line {line}: {problem}", .file.display())]
    Line {
        /// The file.
        file: PathBuf,
        /// 1-based.
        line: u64,
        /// What is wrong with it.
        #[source]
        problem: RowError,
    },
}

impl SweepError {
    /// `problem` with the value of `flag`.
    pub fn flag(flag: impl Into<String>, problem: impl Into<ArgError>) -> Self {
        SweepError::Flag {
            flag: flag.into(),
            problem: problem.into(),
        }
    }

    /// `problem` with `file`.
    pub fn file(file: impl Into<PathBuf>, problem: FileError) -> Self {
        SweepError::File {
            file: file.into(),
            problem,
        }
    }
}

/// What is wrong with one flag's value: the message after `--vary ARG: `.
#[derive(Debug, thiserror::Error)]
pub enum ArgError {
    /// The key.
    #[error(transparent)]
    Key(#[from] KeyError),
    /// An override (`--set`, `--controllers`) that does not parse.
    #[error(transparent)]
    Override(#[from] OverrideError),
    /// An override that does not apply to the preset.
    #[error(transparent)]
    Set(#[from] SetError),
    /// A value outside the key's range.
    #[error("{value} is out of range for {key} (allowed: {allowed})")]
    OutOfRange {
        /// The value, as the CSV writes it.
        value: String,
        /// The key, with its element.
        key: String,
        /// The key's range, in words.
        allowed: String,
    },
    /// A fraction for a key of whole numbers.
    #[error("{key} takes whole numbers; {value} is not one")]
    NotWhole {
        /// The key, with its element.
        key: String,
        /// The value.
        value: f64,
    },
    /// An end of a `pct(±P)` law, around the key's base value.
    #[error("around the base value {nominal}: {problem}")]
    AroundBase {
        /// The base value.
        nominal: f64,
        /// What is wrong with the end.
        #[source]
        problem: Box<ArgError>,
    },
    /// Anything else, in words (`N must be at least 1`, `` `abc` is not a number ``).
    #[error("{0}")]
    Refused(String),
}

impl From<String> for ArgError {
    fn from(m: String) -> Self {
        ArgError::Refused(m)
    }
}

impl From<&str> for ArgError {
    fn from(m: &str) -> Self {
        ArgError::Refused(m.to_string())
    }
}

/// What is wrong with a file of a sweep ([`SweepError::File`]).
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// Not a regular file, too large, not UTF-8 ([`crate::preset::open_limited`]).
    #[error(transparent)]
    Open(#[from] crate::preset::ReadError),
    /// Its rows are not the plan's (the sidecar's spec does not make one): why.
    #[error("{0}")]
    Plan(String),

    /// Reading, cutting or seeking it for `--resume` failed: the OS's words alone.
    #[error("{0}")]
    Io(std::io::Error),
    /// The sidecar is not one.
    #[error("not an armlab sweep sidecar: {0}")]
    NotASidecar(serde_json::Error),
    /// Not even a header.
    #[error("empty, no header")]
    Empty,
    /// Not even a header, for `--resume`.
    #[error("holds no header (use --force to start again)")]
    NoHeader,
    /// Its columns (the sidecar's) are not a sweep's.
    #[error(transparent)]
    Columns(#[from] RowError),
}

/// What is wrong with one record of a sweep CSV: the message after `FILE: line N: `.
#[derive(Debug, thiserror::Error)]
pub enum RowError {
    /// The CSV reader's own words.
    #[error("{0}")]
    Csv(#[from] csv::Error),
    /// A header that is no sweep's.
    #[error("not an armlab sweep header")]
    NotASweepHeader,
    /// A sweep's header, but not this sweep's.
    #[error("the header is not this sweep's")]
    OtherHeader,
    /// Too few or too many fields.
    #[error("{got} fields, expected {want}")]
    Fields {
        /// Fields in the record.
        got: usize,
        /// Fields a record has.
        want: usize,
    },
    /// A field that should hold a whole number.
    #[error("field {field}: `{text}` is not a whole number")]
    NotWhole {
        /// 1-based.
        field: usize,
        /// Its text.
        text: String,
    },
    /// A field that should hold a number.
    #[error("field {field}: `{text}` is not a number")]
    NotNumber {
        /// 1-based.
        field: usize,
        /// Its text.
        text: String,
    },
    /// A status that is neither `ok` nor `diverged`.
    #[error("field {field}: status `{text}`, expected ok or diverged")]
    Status {
        /// 1-based.
        field: usize,
        /// Its text.
        text: String,
    },
    /// A run index past the sweep's last run.
    #[error("run {run} is beyond the sweep's {runs} runs: a row of another sweep?")]
    Beyond {
        /// The row's run.
        run: u64,
        /// Runs in the sweep.
        runs: u64,
    },
    /// A run of another shard than the file's.
    #[error("run {run} is not a run of shard {shard}: a row of another shard?")]
    NotOfShard {
        /// The row's run.
        run: u64,
        /// The file's shard, `I/N`.
        shard: String,
    },
    /// A run already given (or one before the run due).
    #[error("run {run} again: a run is listed once, in order")]
    Again {
        /// The row's run.
        run: u64,
    },
    /// A run after the one due: the rows between are missing.
    #[error("run {run} where run {due} was due: the runs between are missing")]
    Missing {
        /// The row's run.
        run: u64,
        /// The run due.
        due: u64,
    },
    /// A seed this sweep does not give the run.
    #[error("seed {got}, but run {run} of this sweep has seed {want}: a row of another sweep?")]
    Seed {
        /// The row's run.
        run: u64,
        /// The row's seed.
        got: u64,
        /// The seed the plan gives the run.
        want: u64,
    },
    /// A varied value this sweep does not give the run.
    #[error(
        "{key} = {got}, but run {run} of this sweep has {key} = {want}: a row of another sweep?"
    )]
    Value {
        /// The row's run.
        run: u64,
        /// The varied key.
        key: String,
        /// The row's value.
        got: f64,
        /// The value the plan gives the run.
        want: f64,
    },
}

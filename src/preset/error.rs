//! Why a preset cannot be loaded ([`LoadError`]), a `--set` applied ([`SetError`]), the fuzzy
//! controller file a preset names used ([`FuzzyError`]), or a file's text read ([`ReadError`]).
//! Each prints the message the user reads after `error: `.

use std::path::PathBuf;

use super::builtin;
use super::text::{Invalid, PresetError};
use crate::fis::FisError;
use crate::schema::{OverrideError, ValueError};

/// What [`super::read_text_limited`] calls a fuzzy controller file in its messages.
pub(super) const FUZZY_FILE: &str = "a fuzzy controller file";

/// What [`super::open_limited`] calls a sweep's CSV in its messages.
pub const SWEEP_CSV: &str = "a sweep CSV";

/// Why a preset cannot be loaded. Each names the preset as the user did, or the flag.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// Neither a file nor the stem of a built-in preset (the built-ins listed).
    #[error(
        "{}: no such file, and no built-in preset of that name (built-in: {})",
        .0,
        builtin_names()
    )]
    NotFound(String),
    /// Something that is there but no file (a folder), and no built-in's stem.
    #[error("{0}: not a file")]
    NotAFile(String),
    /// No built-in preset has this stem.
    #[error("{0}: no such built-in preset")]
    NoBuiltin(String),
    /// The file cannot be read, or is not a preset's text: `presets/x.toml: …`.
    #[error("{arg}: {source}")]
    Read {
        /// The preset as named.
        arg: String,
        /// Why.
        source: ReadError,
    },
    /// The text does not parse or validate, located: `x.toml: line 3, column 1: …` (one line per
    /// invalid key, each led by the file).
    #[error("{}", preset_message(.file, .source))]
    Preset {
        /// The preset as named (a built-in by its stem).
        file: String,
        /// Why.
        source: PresetError,
    },
    /// A built-in preset that names a fuzzy controller file (it has no folder to find it in).
    #[error("{stem}: fuzzy.file = {file:?}: a built-in preset cannot name a fuzzy controller file")]
    BuiltinFuzzyFile {
        /// The built-in's stem.
        stem: String,
        /// The file it names.
        file: String,
    },
    /// The fuzzy controller file the preset names cannot be used.
    #[error("{arg}: {source}")]
    Fuzzy {
        /// The preset as named.
        arg: String,
        /// Why.
        source: FuzzyError,
    },
    /// A `--set` that does not apply: `--set plant.m2=abc: expected a number`.
    #[error("--set {arg}: {source}")]
    Set {
        /// The flag's value as given.
        arg: String,
        /// Why.
        source: SetError,
    },
}

/// The built-in stems, comma-separated.
fn builtin_names() -> String {
    let names: Vec<&str> = builtin::BUILTIN.iter().map(|(s, _)| *s).collect();
    names.join(", ")
}

/// Why a `KEY=VALUE` change does not apply to a scenario: the message after
/// `--set KEY=VALUE: ` (a journal's line: after `KEY=VALUE: `).
#[derive(Debug, thiserror::Error)]
pub enum SetError {
    /// The text does not parse as an override of a key.
    #[error(transparent)]
    Parse(#[from] OverrideError),
    /// The value does not go into the scenario.
    #[error(transparent)]
    Apply(#[from] ValueError),
    /// `fuzzy.file=PATH`: the file cannot be used.
    #[error(transparent)]
    Fuzzy(#[from] FuzzyError),
    /// The scenario it makes is invalid (the first invalid key).
    #[error(transparent)]
    Invalid(#[from] Invalid),
}

/// Why the fuzzy controller file a preset names cannot be used:
/// `fuzzy.file: presets/ctl.fis: line 3: …`.
#[derive(Debug, thiserror::Error)]
#[error("fuzzy.file: {}: {problem}", .path.display())]
pub struct FuzzyError {
    /// The file, as found (relative to the preset's folder).
    pub path: PathBuf,
    /// What is wrong with it.
    #[source]
    pub problem: FuzzyProblem,
}

/// What is wrong with a fuzzy controller file ([`FuzzyError`], [`read_system`]).
#[derive(Debug, thiserror::Error)]
pub enum FuzzyProblem {
    /// Neither `.fll` nor `.fis`.
    #[error("the extension says the format: .fll (fuzzylite) or .fis (MATLAB)")]
    Extension,
    /// It cannot be read as text.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// It does not parse, or holds a feature armlab does not run (`line N: …`).
    #[error(transparent)]
    Parse(#[from] FisError),
    /// Its bytes are not the ones a run recorded.
    #[error(
        "the file has changed since it was recorded (fuzzy.file_digest {recorded}, the file now \
         {now}); restore it, or remove fuzzy.file_digest to run the file as it is now"
    )]
    Changed {
        /// The digest recorded.
        recorded: String,
        /// The file's digest now.
        now: String,
    },
    /// A `fuzzy.file_digest` that is not of the form armlab writes.
    #[error("fuzzy.file_digest: {0}")]
    Digest(String),
    /// Its absolute path cannot be had.
    #[error("cannot make the path absolute: {0}")]
    Absolute(std::io::Error),
    /// Its absolute path is not UTF-8 (a preset could not carry it).
    #[error("the path is not UTF-8")]
    NotUtf8Path,
}

/// Why a file's text cannot be read ([`read_text_limited`]): the message after `FILE: `.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The OS's own words: no such file, permission denied, …
    #[error("cannot read: {0}")]
    Io(#[from] std::io::Error),
    /// A folder, a named pipe, a device, …
    #[error("{kind}, not a regular file ({what} is read from one)")]
    NotAFile {
        /// What it is instead (`a folder`).
        kind: &'static str,
        /// What was to be read (`a preset`).
        what: String,
    },
    /// Above the limit (its size, or what was read of it when it grew or had no size).
    #[error("{len} bytes is too large for {what} (at most {limit} bytes; {})", typical(.what))]
    TooLarge {
        /// Bytes.
        len: u64,
        /// The most read.
        limit: u64,
        /// What was to be read.
        what: String,
    },
    /// Not UTF-8: where the first bad byte is.
    #[error(
        "line {line}, column {column}: not UTF-8 text (byte {byte} is 0x{value:02x}); {}",
        text_kind(.what)
    )]
    NotUtf8 {
        /// The 1-based line of the bad byte.
        line: usize,
        /// Its 1-based column (characters).
        column: usize,
        /// Its offset.
        byte: usize,
        /// Its value.
        value: u8,
        /// What was to be read.
        what: String,
    },
}

/// How large a file of `what` typically is, for [`ReadError::TooLarge`].
fn typical(what: &str) -> &'static str {
    match what {
        FUZZY_FILE => "the 7×7 controller is about 5 KB",
        "a preset" => "a preset is about 3 KB",
        SWEEP_CSV => "a row takes at most 64 bytes a column, and the sweep has that many rows",
        _ => "it holds a preset and a few lines more",
    }
}

/// What text a file of `what` holds, for [`ReadError::NotUtf8`].
fn text_kind(what: &str) -> &'static str {
    match what {
        FUZZY_FILE => "fuzzylite and MATLAB files are text",
        "a preset" => "presets are UTF-8 TOML",
        _ => "armlab writes it as UTF-8",
    }
}

/// `<file>: line L, column C: …` or one line per invalid key, each prefixed with the file.
pub fn preset_message(file: &str, e: &PresetError) -> String {
    match e {
        PresetError::Syntax { .. } => format!("{file}: {e}"),
        PresetError::Invalid(list) => list
            .iter()
            .map(|i| format!("{file}: {i}"))
            .collect::<Vec<_>>()
            .join("\nerror: "),
    }
}

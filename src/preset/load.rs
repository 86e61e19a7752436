//! The one place a preset is found and read: a file path or the stem of a built-in preset, with
//! `--set` overrides applied and validated. The CLI, the workbench's effects and the tests all
//! load through here. Messages are whole: print them after `error: `.

use std::io::Read as _;
use std::os::unix::fs::FileTypeExt as _;
use std::path::{Path, PathBuf};

use super::builtin;
use super::error::{FUZZY_FILE, FuzzyError, FuzzyProblem, LoadError, ReadError, SetError};
use super::text::{self, Location};
use crate::fis::{self, FisError, SugenoSystem};
use crate::schema::Override;
use crate::sim::Scenario;
use crate::sim::fuzzy::Imported;

/// The largest preset file read (a preset is about 3 KB).
pub const MAX_PRESET_BYTES: u64 = 1 << 20;

/// The largest fuzzy controller file read (`[fuzzy] file`; the 7×7 controller is about 5 KB).
pub const MAX_FUZZY_BYTES: u64 = MAX_PRESET_BYTES;

/// A preset as loaded: where from, its stem, and the scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Loaded {
    /// How the user named it (a path, or `stem (built-in)`).
    pub source: String,
    /// File stem, for export names.
    pub stem: String,
    /// The validated scenario, overrides applied.
    pub scenario: Scenario,
    /// The file it came from; `None` for a built-in.
    pub path: Option<PathBuf>,
    /// The preset as read, before `--set` (or a sweep cell's values): what the scenario's
    /// [`Case`](super::Case) is taken against; `None` when nothing was overridden.
    pub origin: Option<Scenario>,
}

impl Loaded {
    /// The preset as read, before any override.
    pub fn origin(&self) -> &Scenario {
        self.origin.as_ref().unwrap_or(&self.scenario)
    }

    /// What the scenario is against the preset as read ([`Case::of`](super::Case::of)).
    pub fn case(&self) -> super::Case {
        super::Case::of(&self.scenario, self.origin())
    }
}

/// Where a preset comes from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Source {
    /// A built-in stem.
    Builtin(&'static str),
    /// A file.
    File(PathBuf),
}

impl Source {
    /// How it is named in messages and the header.
    pub fn label(&self) -> String {
        match self {
            Source::Builtin(s) => format!("{s} (built-in)"),
            Source::File(p) => p.display().to_string(),
        }
    }
}

/// The stem export names take from how a preset was named ([`Source::label`], or a path as
/// given): `case1-m2-3` from `case1-m2-3 (built-in)`, `mine` from `presets/mine.toml`.
pub fn stem_of(label: &str) -> String {
    let name = label.strip_suffix(" (built-in)").unwrap_or(label);
    Path::new(name)
        .file_stem()
        .map_or_else(|| name.to_string(), |s| s.to_string_lossy().into_owned())
}

/// Reads and validates a preset given as a path or a built-in stem (a file wins over a
/// built-in of the same name).
pub fn load(arg: &str) -> Result<Loaded, LoadError> {
    let path = Path::new(arg);
    match std::fs::metadata(path) {
        Ok(m) if m.is_file() => load_source(&Source::File(path.to_path_buf()), arg),
        Ok(_) => match builtin_stem(arg) {
            Some(stem) => load_source(&Source::Builtin(stem), arg),
            None => Err(LoadError::NotAFile(arg.to_string())),
        },
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => match builtin_stem(arg) {
            Some(stem) => load_source(&Source::Builtin(stem), arg),
            None => Err(LoadError::NotFound(arg.to_string())),
        },
        // Permission denied, a symlink loop, …: the OS's own words.
        Err(e) => Err(LoadError::Read {
            arg: arg.to_string(),
            source: ReadError::Io(e),
        }),
    }
}

/// [`load`], then `overrides` applied in order, each validated; a bad one is named by its flag:
/// `--set plant.m2=abc: expected a number`.
pub fn load_with(arg: &str, overrides: &[Override]) -> Result<Loaded, LoadError> {
    let mut l = load(arg)?;
    override_loaded(&mut l, overrides)?;
    Ok(l)
}

/// Applies `overrides` to `l`'s scenario ([`apply_overrides`]), keeping the preset as read as
/// its origin.
pub fn override_loaded(l: &mut Loaded, overrides: &[Override]) -> Result<(), LoadError> {
    if overrides.is_empty() {
        return Ok(());
    }
    let origin = l.origin.take().unwrap_or_else(|| l.scenario.clone());
    apply_overrides(&mut l.scenario, overrides)?;
    super::case::settle(&mut l.scenario, &origin);
    l.origin = Some(origin);
    Ok(())
}

/// Parses `--set` arguments; the error names the flag: `--set plant.m2=abc: expected a number`.
pub fn parse_overrides(args: &[String]) -> Result<Vec<Override>, LoadError> {
    args.iter()
        .map(|a| {
            Override::parse(a).map_err(|e| LoadError::Set {
                arg: a.clone(),
                source: e.into(),
            })
        })
        .collect()
}

/// Applies `overrides` to `scn` in order, each validated ([`apply_override`]); a bad one is
/// named by its flag. The scenario's `[paper]` then holds the numbers of its new case
/// ([`case::settle`](super::case::settle), against `scn` as it was).
pub fn apply_overrides(scn: &mut Scenario, overrides: &[Override]) -> Result<(), LoadError> {
    if overrides.is_empty() {
        return Ok(());
    }
    let origin = scn.clone();
    for o in overrides {
        apply_override(scn, o).map_err(|e| LoadError::Set {
            arg: o.text.clone(),
            source: e,
        })?;
    }
    super::case::settle(scn, &origin);
    Ok(())
}

/// Applies `o` to `scn`, validated. `--set fuzzy.file=PATH` reads the file, relative to the
/// current folder; `--set fuzzy.file=` (empty) goes back to the built-in table.
pub fn apply_override(scn: &mut Scenario, o: &Override) -> Result<(), SetError> {
    // The digest of the file read, when one was: a digest given after the file is held to it.
    let read = scn.ctl.fuzzy.imported.as_ref().map(|i| i.file.clone());
    let digest_read = read.as_ref().and(scn.ctl.fuzzy.file_digest.clone());
    o.apply(scn)?;
    if o.key.param.path == "fuzzy.file" {
        // Another file: what was read, and the digest recorded of the last one, go.
        scn.ctl.fuzzy.imported = None;
        scn.ctl.fuzzy.file_digest = None;
        read_fuzzy(scn, Path::new(""))?;
    }
    if o.key.param.path == "fuzzy.file_digest"
        && let (Some(file), Some(now), Some(given)) =
            (read, digest_read, scn.ctl.fuzzy.file_digest.clone())
        && given != now
        && text::digest_problem(&given).is_none()
    {
        return Err(SetError::Fuzzy(FuzzyError {
            path: PathBuf::from(file),
            problem: FuzzyProblem::Changed {
                recorded: given,
                now,
            },
        }));
    }
    match text::validate(scn).into_iter().next() {
        Some(p) => Err(SetError::Invalid(p)),
        None => Ok(()),
    }
}

/// Reads and validates the preset at `source`; `arg` is how it is named in messages.
pub fn load_source(source: &Source, arg: &str) -> Result<Loaded, LoadError> {
    match source {
        Source::Builtin(stem) => {
            let text =
                builtin::builtin(stem).ok_or_else(|| LoadError::NoBuiltin(stem.to_string()))?;
            let scenario = text::parse(text).map_err(|e| LoadError::Preset {
                file: stem.to_string(),
                source: e,
            })?;
            if let Some(f) = &scenario.ctl.fuzzy.file {
                // It would have no folder to be relative to.
                return Err(LoadError::BuiltinFuzzyFile {
                    stem: stem.to_string(),
                    file: f.clone(),
                });
            }
            Ok(Loaded {
                source: source.label(),
                stem: stem.to_string(),
                scenario,
                path: None,
                origin: None,
            })
        }
        Source::File(path) => {
            let text = read_text(path).map_err(|e| LoadError::Read {
                arg: arg.to_string(),
                source: e,
            })?;
            let mut scenario = text::parse(&text).map_err(|e| LoadError::Preset {
                file: arg.to_string(),
                source: e,
            })?;
            let folder = path.parent().unwrap_or(Path::new(""));
            read_fuzzy(&mut scenario, folder).map_err(|e| LoadError::Fuzzy {
                arg: arg.to_string(),
                source: e,
            })?;
            let stem = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| arg.to_string());
            Ok(Loaded {
                source: arg.to_string(),
                stem,
                scenario,
                path: Some(path.clone()),
                origin: None,
            })
        }
    }
}

/// Reads the fuzzy controller `scn.fuzzy.file` names, when it names one (and its system is not
/// already the one held): relative to `folder` (the preset's; `""` for the current folder)
/// unless absolute, [`MAX_FUZZY_BYTES`] at most, parsed as fuzzylite (`.fll`) or MATLAB (`.fis`)
/// by its extension. Then `file` becomes the absolute path of the file read, which is what a
/// report, a journal or a saved preset carries, and reads again from anywhere; and
/// `scn.fuzzy.imported` holds its system. The error is whole, led by the key and the file:
/// `fuzzy.file: presets/ctl.fis: line 3: …`, the unsupported feature named.
pub fn read_fuzzy(scn: &mut Scenario, folder: &Path) -> Result<(), FuzzyError> {
    let Some(name) = scn.ctl.fuzzy.file.clone() else {
        scn.ctl.fuzzy.imported = None;
        return Ok(());
    };
    if scn.ctl.fuzzy.import().is_ok() {
        return Ok(());
    }
    let path = folder.join(&name);
    let fail = |problem| FuzzyError {
        path: path.clone(),
        problem,
    };
    if let Some(problem) = scn
        .ctl
        .fuzzy
        .file_digest
        .as_deref()
        .and_then(text::digest_problem)
    {
        return Err(fail(FuzzyProblem::Digest(problem)));
    }
    let (system, digest) = read_system(&path).map_err(fail)?;
    match &scn.ctl.fuzzy.file_digest {
        // Recorded with the run (an export sidecar, a journal, a saved preset): the file must
        // still be the one that ran, or a replay would run another controller.
        Some(recorded) if *recorded != digest => {
            return Err(fail(FuzzyProblem::Changed {
                recorded: recorded.clone(),
                now: digest,
            }));
        }
        _ => scn.ctl.fuzzy.file_digest = Some(digest),
    }
    let absolute = std::path::absolute(&path).map_err(|e| fail(FuzzyProblem::Absolute(e)))?;
    let Some(absolute) = absolute.to_str() else {
        return Err(fail(FuzzyProblem::NotUtf8Path));
    };
    scn.ctl.fuzzy.file = Some(absolute.to_string());
    scn.ctl.fuzzy.imported = Some(Imported {
        file: absolute.to_string(),
        system: std::sync::Arc::new(system),
    });
    Ok(())
}

/// The system in the file at `path`, by its extension, and the digest of the file's bytes
/// ([`digest`]); the error says why (for a refused feature: `line N: …`).
pub fn read_system(path: &Path) -> Result<(SugenoSystem, String), FuzzyProblem> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let parse: fn(&str) -> Result<SugenoSystem, FisError> = match ext.as_deref() {
        Some("fll") => fis::parse_fll,
        Some("fis") => fis::parse_fis,
        _ => return Err(FuzzyProblem::Extension),
    };
    let text = read_text_limited(path, MAX_FUZZY_BYTES, FUZZY_FILE)?;
    let system = parse(&text)?;
    Ok((system, digest(text.as_bytes())))
}

/// The digest `fuzzy.file_digest` records of a file's bytes: `fnv1a64:` and the 64-bit FNV-1a
/// hash in 16 hex digits. It tells a changed file from the one a run used (it is not a
/// cryptographic hash, and need not be: it guards against edits, not forgeries).
pub fn digest(bytes: &[u8]) -> String {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let h = bytes
        .iter()
        .fold(OFFSET, |h, &b| (h ^ u64::from(b)).wrapping_mul(PRIME));
    format!("fnv1a64:{h:016x}")
}

/// The default preset of `armlab` and `armlab tui`: the first built-in.
pub fn default_preset() -> Loaded {
    let (stem, _) = builtin::BUILTIN[0];
    load_source(&Source::Builtin(stem), stem).expect("the built-in presets are valid")
}

/// The text of a preset file: refused above [`MAX_PRESET_BYTES`] before it is read whole, and
/// refused when it is not UTF-8 (with the line and column of the first bad byte).
pub fn read_text(path: &Path) -> Result<String, ReadError> {
    read_text_limited(path, MAX_PRESET_BYTES, "a preset")
}

/// [`read_text`] with another size limit, for another kind of file (`what`: journals and
/// sidecars hold a preset and more). Read through [`open_limited`], then checked as UTF-8.
pub fn read_text_limited(path: &Path, limit: u64, what: &str) -> Result<String, ReadError> {
    let mut file = open_limited(path, limit, what)?;
    let mut bytes = Vec::with_capacity(file.len.min(limit) as usize);
    file.read_to_end(&mut bytes).map_err(|e| file.error(e))?;
    String::from_utf8(bytes).map_err(|e| {
        let good = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        let before = String::from_utf8_lossy(&bytes[..good]);
        let at = Location::of(&before, before.len());
        ReadError::NotUtf8 {
            line: at.line,
            column: at.column,
            byte: good,
            value: bytes[good],
            what: what.to_string(),
        }
    })
}

/// The one way armlab opens a file it reads (presets, fuzzy controller files, journals, export
/// and sweep sidecars, sweep CSVs): only a regular file (through symlinks), looked at before it
/// is opened, since opening a FIFO waits for a writer forever and a device (`/dev/zero`) is no
/// file of text; refused above `limit` bytes before a byte is read; and a reader that fails
/// ([`Bounded::error`]: [`ReadError::TooLarge`]) if the file grows past `limit` while read.
pub fn open_limited(path: &Path, limit: u64, what: &str) -> Result<Bounded, ReadError> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        let ft = meta.file_type();
        let kind = if ft.is_dir() {
            "a folder"
        } else if ft.is_fifo() {
            "a named pipe (FIFO)"
        } else if ft.is_char_device() || ft.is_block_device() {
            "a device"
        } else if ft.is_socket() {
            "a socket"
        } else {
            "something else"
        };
        return Err(ReadError::NotAFile {
            kind,
            what: what.to_string(),
        });
    }
    // O_NONBLOCK: should a FIFO take the file's place between the look and the open, the open
    // does not wait for a writer (and the check below refuses it).
    let file = {
        use std::os::unix::fs::OpenOptionsExt as _;
        std::fs::OpenOptions::new()
            .read(true)
            .custom_flags(rustix::fs::OFlags::NONBLOCK.bits() as i32)
            .open(path)?
    };
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(ReadError::NotAFile {
            kind: "not a regular file",
            what: what.to_string(),
        });
    }
    let len = meta.len();
    if len > limit {
        return Err(ReadError::TooLarge {
            len,
            limit,
            what: what.to_string(),
        });
    }
    Ok(Bounded {
        file,
        len,
        read: 0,
        limit,
        what: what.to_string(),
    })
}

/// A regular file opened by [`open_limited`]: reads fail once more than its limit came.
#[derive(Debug)]
pub struct Bounded {
    file: std::fs::File,
    /// Its size when opened.
    pub len: u64,
    read: u64,
    limit: u64,
    what: String,
}

/// What a [`Bounded`] read past its limit fails with (inside an `io::Error`).
#[derive(Debug, thiserror::Error)]
#[error("the file grew past its size limit while it was read")]
struct Grew;

impl Bounded {
    /// The [`ReadError`] of a failed read: too large when it grew past the limit, else the
    /// OS's words.
    pub fn error(&self, e: std::io::Error) -> ReadError {
        if e.get_ref().is_some_and(|i| i.is::<Grew>()) {
            ReadError::TooLarge {
                len: self.read,
                limit: self.limit,
                what: self.what.clone(),
            }
        } else {
            ReadError::Io(e)
        }
    }
}

impl std::io::Read for Bounded {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let room = self.limit.saturating_sub(self.read);
        // One byte more than the limit allows tells a file that grew from one that ended.
        let want = buf.len().min(
            usize::try_from(room)
                .unwrap_or(usize::MAX)
                .saturating_add(1),
        );
        let n = self.file.read(&mut buf[..want])?;
        self.read += n as u64;
        if self.read > self.limit {
            return Err(std::io::Error::other(Grew));
        }
        Ok(n)
    }
}

/// The built-in stem `arg` names, when it is a bare name (`case1-m2-3`, `case1-m2-3.toml`).
pub fn builtin_stem(arg: &str) -> Option<&'static str> {
    if arg.contains('/') || arg.contains('\\') {
        return None;
    }
    let stem = arg.strip_suffix(".toml").unwrap_or(arg);
    builtin::BUILTIN
        .iter()
        .find(|(s, _)| *s == stem)
        .map(|(s, _)| *s)
}

/// One entry of the preset picker.
#[derive(Clone, Debug, PartialEq)]
pub struct PresetEntry {
    /// What the list shows.
    pub label: String,
    /// What opening it loads.
    pub source: Source,
}

/// The picker's list: the `*.toml` files of `dir` (sorted), then the built-ins whose stem no
/// file there has. A file of a built-in's stem wins and says so.
pub fn list(dir: Option<&Path>) -> Vec<PresetEntry> {
    let mut files: Vec<PathBuf> = dir
        .and_then(|d| std::fs::read_dir(d).ok())
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "toml"))
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    let stem_of = |p: &Path| p.file_stem().map(|s| s.to_string_lossy().into_owned());
    let mut out: Vec<PresetEntry> = files
        .iter()
        .map(|p| {
            let shadows = stem_of(p).is_some_and(|s| builtin_stem(&s).is_some());
            // A file name is shown with its control characters escaped.
            let name = p.display().to_string();
            let name = crate::fmt::printable(&name);
            let label = if shadows {
                format!("{name} (file; replaces the built-in)")
            } else {
                name.into_owned()
            };
            PresetEntry {
                label,
                source: Source::File(p.clone()),
            }
        })
        .collect();
    for (stem, _) in builtin::BUILTIN {
        let shadowed = files.iter().any(|p| stem_of(p).as_deref() == Some(*stem));
        if !shadowed {
            out.push(PresetEntry {
                label: format!("{stem} (built-in)"),
                source: Source::Builtin(stem),
            });
        }
    }
    out
}

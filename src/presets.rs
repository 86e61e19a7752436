//! The one place a preset is found and read: a file path or the stem of a built-in preset, with
//! `--set` overrides applied and validated. The CLI, the workbench's effects and the tests all
//! load through here. Messages are whole: print them after `error: `.

use std::io::Read as _;
use std::path::{Path, PathBuf};

use crate::params::Override;
use crate::preset::{self, PresetError};
use crate::sim::Scenario;

/// The largest preset file read (a preset is about 3 KB).
pub const MAX_PRESET_BYTES: u64 = 1 << 20;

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

/// Reads and validates a preset given as a path or a built-in stem (a file wins over a
/// built-in of the same name).
pub fn load(arg: &str) -> Result<Loaded, String> {
    let path = Path::new(arg);
    match std::fs::metadata(path) {
        Ok(m) if m.is_file() => load_source(&Source::File(path.to_path_buf()), arg),
        Ok(_) => match builtin_stem(arg) {
            Some(stem) => load_source(&Source::Builtin(stem), arg),
            None => Err(format!("{arg}: not a file")),
        },
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => match builtin_stem(arg) {
            Some(stem) => load_source(&Source::Builtin(stem), arg),
            None => {
                let names: Vec<&str> = preset::BUILTIN.iter().map(|(s, _)| *s).collect();
                Err(format!(
                    "{arg}: no such file, and no built-in preset of that name (built-in: {})",
                    names.join(", ")
                ))
            }
        },
        // Permission denied, a symlink loop, …: the OS's own words.
        Err(e) => Err(format!("{arg}: cannot read: {e}")),
    }
}

/// [`load`], then `overrides` applied in order, each validated; a bad one is named by its flag:
/// `--set plant.m2=abc: expected a number`.
pub fn load_with(arg: &str, overrides: &[Override]) -> Result<Loaded, String> {
    let mut l = load(arg)?;
    apply_overrides(&mut l.scenario, overrides)?;
    Ok(l)
}

/// Applies `overrides` to `scn` in order, each validated.
pub fn apply_overrides(scn: &mut Scenario, overrides: &[Override]) -> Result<(), String> {
    for o in overrides {
        o.apply(scn).map_err(|e| format!("--set {}: {e}", o.text))?;
        if let Some(p) = preset::validate(scn).into_iter().next() {
            return Err(format!("--set {}: {}", o.text, p));
        }
    }
    Ok(())
}

/// Reads and validates the preset at `source`; `arg` is how it is named in messages.
pub fn load_source(source: &Source, arg: &str) -> Result<Loaded, String> {
    match source {
        Source::Builtin(stem) => {
            let text =
                preset::builtin(stem).ok_or_else(|| format!("{stem}: no such built-in preset"))?;
            let scenario = preset::parse(text).map_err(|e| preset_message(stem, &e))?;
            Ok(Loaded {
                source: source.label(),
                stem: stem.to_string(),
                scenario,
                path: None,
            })
        }
        Source::File(path) => {
            let text = read_text(path).map_err(|e| format!("{arg}: {e}"))?;
            let scenario = preset::parse(&text).map_err(|e| preset_message(arg, &e))?;
            let stem = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| arg.to_string());
            Ok(Loaded {
                source: arg.to_string(),
                stem,
                scenario,
                path: Some(path.clone()),
            })
        }
    }
}

/// The default preset of `armlab` and `armlab tui`: the first built-in.
pub fn default_preset() -> Loaded {
    let (stem, _) = preset::BUILTIN[0];
    load_source(&Source::Builtin(stem), stem).expect("the built-in presets are valid")
}

/// The text of a preset file: refused above [`MAX_PRESET_BYTES`] before it is read whole, and
/// refused when it is not UTF-8 (with the line and column of the first bad byte).
pub fn read_text(path: &Path) -> Result<String, String> {
    read_text_limited(path, MAX_PRESET_BYTES, "a preset")
}

/// [`read_text`] with another size limit, for another kind of file (`what`: journals and
/// sidecars hold a preset and more).
pub fn read_text_limited(path: &Path, limit: u64, what: &str) -> Result<String, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("cannot read: {e}"))?;
    let len = file.metadata().map(|m| m.len()).unwrap_or(0);
    let too_big = |len: u64| {
        format!(
            "{len} bytes is too large for {what} (at most {limit} bytes; a preset is about 3 KB)"
        )
    };
    if len > limit {
        return Err(too_big(len));
    }
    let mut bytes = Vec::with_capacity(len.min(limit) as usize);
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read: {e}"))?;
    if bytes.len() as u64 > limit {
        // It grew while being read, or its size was not known (a pipe).
        return Err(too_big(bytes.len() as u64));
    }
    String::from_utf8(bytes).map_err(|e| {
        let good = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        let before = String::from_utf8_lossy(&bytes[..good]);
        let at = preset::Location::of(&before, before.len());
        format!(
            "line {}, column {}: not UTF-8 text (byte {good} is 0x{:02x}); presets are UTF-8 TOML",
            at.line, at.column, bytes[good]
        )
    })
}

/// The built-in stem `arg` names, when it is a bare name (`case1-m2-3`, `case1-m2-3.toml`).
pub fn builtin_stem(arg: &str) -> Option<&'static str> {
    if arg.contains('/') || arg.contains('\\') {
        return None;
    }
    let stem = arg.strip_suffix(".toml").unwrap_or(arg);
    preset::BUILTIN
        .iter()
        .find(|(s, _)| *s == stem)
        .map(|(s, _)| *s)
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

/// One entry of the preset picker.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// What the list shows.
    pub label: String,
    /// What opening it loads.
    pub source: Source,
}

/// The picker's list: the `*.toml` files of `dir` (sorted), then the built-ins whose stem no
/// file there has. A file of a built-in's stem wins and says so.
pub fn list(dir: Option<&Path>) -> Vec<Entry> {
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
    let mut out: Vec<Entry> = files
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
            Entry {
                label,
                source: Source::File(p.clone()),
            }
        })
        .collect();
    for (stem, _) in preset::BUILTIN {
        let shadowed = files.iter().any(|p| stem_of(p).as_deref() == Some(*stem));
        if !shadowed {
            out.push(Entry {
                label: format!("{stem} (built-in)"),
                source: Source::Builtin(stem),
            });
        }
    }
    out
}

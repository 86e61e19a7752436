//! Presets: the built-in ones ([`builtin`]), TOML text ⇄ [`Scenario`](crate::sim::Scenario) with
//! located errors ([`text`]), finding, reading and overriding them ([`load`]: files, built-in
//! stems, `--set`, the fuzzy controller files a preset names), which case a resolved scenario is
//! against its preset ([`case`]), and why they fail ([`error`]).

pub mod builtin;
pub mod case;
pub mod error;
pub mod load;
pub mod text;

pub use builtin::{BUILTIN, TABLED, builtin};
pub use case::{Case, Change};
pub use error::{
    FuzzyError, FuzzyProblem, LoadError, ReadError, SWEEP_CSV, SetError, preset_message,
};
pub use load::{
    Bounded, Loaded, MAX_FUZZY_BYTES, MAX_PRESET_BYTES, PresetEntry, Source, apply_override,
    apply_overrides, builtin_stem, default_preset, digest, list, load, load_source, load_with,
    open_limited, override_loaded, parse_overrides, read_fuzzy, read_system, read_text,
    read_text_limited, stem_of,
};
pub use text::{Invalid, Location, MAX_STEPS, PresetError, parse, validate};

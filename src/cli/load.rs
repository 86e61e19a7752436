//! A preset as a command names it: a file or a built-in stem, with its `--set` overrides
//! applied and validated.

use crate::preset;
use crate::schema::Override;

/// Parses `--set` arguments; the error names the flag: `--set plant.m2=abc: expected a number`.
pub fn parse_overrides(args: &[String]) -> Result<Vec<Override>, String> {
    preset::parse_overrides(args).map_err(|e| e.to_string())
}

/// Loads `preset` with the `--set` overrides `set` applied and validated.
pub fn load(preset: &str, set: &[String]) -> Result<preset::Loaded, String> {
    let overrides = parse_overrides(set)?;
    preset::load_with(preset, &overrides).map_err(|e| e.to_string())
}

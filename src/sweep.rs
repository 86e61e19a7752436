//! Robustness studies: one preset run many times over a grid of parameter values (`--vary`),
//! over Monte Carlo draws (`--samples`, `--dist`), or both, keeping only each run's measures.
//!
//! The pieces, each a file of its own:
//!
//! - [`spec`]: the command line's `--vary`, `--dist`, `--set`, `--controllers`, `--shard`
//!   parsed and checked against the parameter registry, and the [`spec::Plan`] that expands
//!   them into numbered runs (run `i` → its values and its seed), each reproducible alone with
//!   `armlab run PRESET --set …`.
//! - [`rows`]: one CSV row per run (typed [`rows::Row`], columns [`rows::Columns`]), read back
//!   for `--resume`, `merge`, the summary and the robustness map.
//! - [`engine`]: runs the plan's runs on a rayon pool and hands their rows back in run-index
//!   order, whatever the number of jobs; a stop flag (Ctrl-C, SIGTERM) stops it between runs.
//! - [`summary`]: per controller and joint, min / median / p95 / max of msse and mse, the worst
//!   point, and the share of runs where fuzzy + FNN beats computed torque by 10×.
//!
//! This module holds the sidecar ([`SweepMeta`], `FILE.meta.json`) that ties a CSV to the sweep that
//! wrote it. File writing is the caller's ([`crate::cli::sweep`]); nothing here prints.

pub mod check;
pub mod engine;
pub mod error;
pub mod lanes;
pub mod rows;
pub mod shard;
pub mod spec;
pub mod summary;
pub mod table;
pub mod tune;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

pub use engine::execute;
pub use error::{ArgError, FileError, RowError, SweepError};
pub use rows::{Columns, Row, RowOutcome, RowStatus};
pub use shard::{Shard, Todo};
pub use spec::{Plan, Spec, SpecArgs};
pub use summary::Summary;

/// The largest sweep sidecar read (a sidecar holds the base preset and every `--vary` value:
/// a few KB, about 25 bytes a value).
pub const MAX_SIDECAR_BYTES: u64 = 64 << 20;

/// The sidecar of a sweep CSV: what made it, and how far it got.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepMeta {
    /// armlab's version.
    pub armlab_version: String,
    /// The sweep: preset, overrides, what varies and how.
    pub spec: Spec,
    /// `--shard I/N`, when the file holds one shard of the study.
    pub shard: Option<Shard>,
    /// Runs of the whole study (every shard).
    pub runs: u64,
    /// The CSV's header.
    pub columns: Vec<String>,
    /// The resolved base preset (after `--set` and `--controllers`), as JSON.
    pub base: serde_json::Value,
    /// When the sweep started (UTC, RFC 3339).
    pub started: String,
    /// When it last stopped, finished or interrupted (UTC, RFC 3339); null while running.
    pub finished: Option<String>,
    /// Rows in the CSV.
    pub rows: u64,
    /// True when every run of the file's shard (of the study, without a shard) has its row.
    pub complete: bool,
    /// The process appending to the CSV while a sweep runs (it holds the CSV's lock; a second
    /// sweep on the file is refused naming it); absent once the sweep stopped.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pid: Option<u32>,
}

impl SweepMeta {
    /// A sidecar for `plan` (shard `shard`) started `started`, with no rows yet.
    pub fn new(plan: &Plan, shard: Option<Shard>, started: String) -> Self {
        SweepMeta {
            armlab_version: env!("CARGO_PKG_VERSION").to_string(),
            spec: plan.spec.clone(),
            shard,
            runs: plan.total(),
            columns: plan.columns().header(),
            base: serde_json::to_value(&plan.base).unwrap_or(serde_json::Value::Null),
            started,
            finished: None,
            rows: 0,
            complete: false,
            pid: None,
        }
    }

    /// The first way `other` (the command line, say) describes a different sweep than `self`
    /// (the sidecar), in words: the spec, the base preset, the shard, armlab's version.
    /// `None` when they describe the same runs. With `ignore_shard`, shards may differ (merge).
    pub fn differs(&self, other: &SweepMeta, ignore_shard: bool) -> Option<String> {
        if let Some(d) = self.spec.differs(&other.spec) {
            return Some(d);
        }
        if !ignore_shard && self.shard != other.shard {
            return Some(format!(
                "--shard: {} in the sidecar, {} here",
                shard_text(self.shard),
                shard_text(other.shard)
            ));
        }
        if let Some(d) = json_diff("", &self.base, &other.base) {
            return Some(format!("the base preset differs at {d}"));
        }
        if self.armlab_version != other.armlab_version {
            return Some(format!(
                "armlab version: {} in the sidecar, {} here",
                self.armlab_version, other.armlab_version
            ));
        }
        if self.columns != other.columns {
            return Some("the CSV columns differ".into());
        }
        None
    }

    /// The sidecar as pretty JSON, newline-terminated.
    pub fn to_json(&self) -> Vec<u8> {
        let mut v = serde_json::to_vec_pretty(self).unwrap_or_default();
        v.push(b'\n');
        v
    }

    /// Reads the sidecar at `path` (through [`crate::preset::read_text_limited`]: a regular
    /// file of at most [`MAX_SIDECAR_BYTES`]). The error names the file.
    pub fn read(path: &Path) -> Result<SweepMeta, SweepError> {
        let text = crate::preset::read_text_limited(path, MAX_SIDECAR_BYTES, "a sweep sidecar")
            .map_err(|e| SweepError::file(path, FileError::Open(e)))?;
        serde_json::from_str(&text).map_err(|e| SweepError::file(path, FileError::NotASidecar(e)))
    }

    /// The columns of its CSV.
    pub fn layout(&self) -> Result<Columns, RowError> {
        Columns::from_header(&self.columns)
    }
}

pub(crate) fn shard_text(s: Option<Shard>) -> String {
    s.map_or_else(|| "none".into(), |s| s.to_string())
}

/// The first place two JSON values differ, as `path: a (sidecar) vs b (here)`.
fn json_diff(path: &str, a: &serde_json::Value, b: &serde_json::Value) -> Option<String> {
    use serde_json::Value as V;
    let join = |k: &str| {
        if path.is_empty() {
            k.to_string()
        } else {
            format!("{path}.{k}")
        }
    };
    match (a, b) {
        (V::Object(x), V::Object(y)) => {
            for (k, va) in x {
                let vb = y.get(k).unwrap_or(&V::Null);
                if let Some(d) = json_diff(&join(k), va, vb) {
                    return Some(d);
                }
            }
            y.iter()
                .find(|(k, v)| !x.contains_key(*k) && !v.is_null())
                .map(|(k, v)| format!("{}: absent in the sidecar, {v} here", join(k)))
        }
        (V::Array(x), V::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (va, vb))| json_diff(&format!("{path}[{}]", i + 1), va, vb)),
        _ if a == b => None,
        _ => Some(format!("{path}: {a} in the sidecar, {b} here")),
    }
}

/// The sidecar path of a sweep CSV: `out.csv` → `out.meta.json` (`out` → `out.meta.json`).
pub fn meta_path(csv: &Path) -> PathBuf {
    let stem = match csv.extension() {
        Some(e) if e == "csv" => csv.with_extension(""),
        _ => csv.to_path_buf(),
    };
    let mut name = stem.file_name().unwrap_or_default().to_os_string();
    name.push(".meta.json");
    stem.with_file_name(name)
}

/// The folder a file is in (`.` for a bare name).
pub fn dir_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// The time now, UTC, RFC 3339 to the second (`2026-01-31T12:00:00Z`).
pub fn now_utc() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    rfc3339(secs)
}

/// `secs` after the Unix epoch as RFC 3339, UTC.
pub fn rfc3339(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sidecar_paths() {
        assert_eq!(
            meta_path(Path::new("a/b.csv")),
            PathBuf::from("a/b.meta.json")
        );
        assert_eq!(meta_path(Path::new("b")), PathBuf::from("b.meta.json"));
        assert_eq!(
            meta_path(Path::new("b.txt")),
            PathBuf::from("b.txt.meta.json")
        );
        assert_eq!(dir_of(Path::new("b.csv")), PathBuf::from("."));
        assert_eq!(dir_of(Path::new("x/b.csv")), PathBuf::from("x"));
    }

    #[test]
    fn dates() {
        assert_eq!(rfc3339(0), "1970-01-01T00:00:00Z");
        assert_eq!(rfc3339(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(rfc3339(1_767_225_599), "2025-12-31T23:59:59Z");
    }

    #[test]
    fn json_differences_are_located() {
        let a = serde_json::json!({"plant": {"m1": 0.4, "m2": 3.0}, "kp": [1.0, 2.0]});
        let b = serde_json::json!({"plant": {"m1": 0.5, "m2": 3.0}, "kp": [1.0, 2.0]});
        let c = serde_json::json!({"plant": {"m1": 0.4, "m2": 3.0}, "kp": [1.0, 3.0]});
        assert_eq!(
            json_diff("", &a, &b).unwrap(),
            "plant.m1: 0.4 in the sidecar, 0.5 here"
        );
        assert_eq!(
            json_diff("", &a, &c).unwrap(),
            "kp[2]: 2.0 in the sidecar, 3.0 here"
        );
        assert_eq!(json_diff("", &a, &a), None);
    }
}

//! Shared by the export tests: what a folder holds, and the files one export of `nominal` writes.

#![allow(dead_code)]

use std::path::Path;

/// The three files an export of the `nominal` preset writes, sorted.
pub const NOMINAL_FILES: [&str; 3] = [
    "nominal-computed_torque.csv",
    "nominal-fuzzy_fnn.csv",
    "nominal.meta.json",
];

/// Names in `dir`, sorted.
pub fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

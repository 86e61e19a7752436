//! armlab: a terminal lab workbench for 2-link robot-arm control, comparing a PD-like Sugeno fuzzy
//! controller with online-trained FNN compensation against computed torque.
//!
//! `sim` is the pure core; `preset` turns TOML text into a scenario; `report` and `export` turn a
//! run into tables, JSON and CSV; `sweep` runs a preset many times (grids, Monte Carlo) keeping
//! only measures; `cli` is the headless front end. The workbench is `app` (state
//! and its one update function), `ui` (pure rendering into a buffer) and `tui` (the terminal).
#![warn(missing_docs)]

pub mod app;
pub mod cli;
pub mod export;
pub mod figures;
pub mod fis;
pub mod fmt;
pub mod journal;
pub mod params;
pub mod preset;
pub mod presets;
pub mod report;
pub mod rules;
pub mod signals;
pub mod sim;
pub mod sweep;
pub mod term;
pub mod tui;
pub mod ui;
pub mod verdict;

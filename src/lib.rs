//! armlab: a terminal lab workbench for 2-link robot-arm control, comparing a PD-like Sugeno fuzzy
//! controller with online-trained FNN compensation against computed torque.
//!
//! `sim` is the pure core; `schema` is the registry of every preset key; `preset` turns TOML
//! text into a scenario; `report` and `files` turn a run into tables, JSON and CSV; `sweep` runs a
//! preset many times (grids, Monte Carlo) keeping only measures; `cli` is the headless front end.
//! The workbench is `app` (state and its one update function), `ui` (pure rendering into a
//! buffer) and `tui` (the terminal). `docs` writes the reference pages generated from the code
//! (docs/cli.md, docs/keys.md); nothing imports it.
#![warn(missing_docs)]

pub mod app;
pub mod cli;
pub mod docs;
pub mod figures;
pub mod files;
pub mod fis;
pub mod fmt;
pub mod preset;
pub mod report;
pub mod schema;
pub mod signals;
pub mod sim;
pub mod sweep;
pub mod tui;
pub mod ui;

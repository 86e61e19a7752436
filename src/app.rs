//! The workbench's state and the one function that changes it:
//! [`update`]`(&mut App, Action) -> Vec<Effect>`.
//!
//! [`App`] holds the fixed [`Config`], the simulation [`Session`] (the lab, what it recorded,
//! the tuning, a replay, an export, the [`Clock`]) and the [`View`] of it (focus, overlays,
//! status line). Keys become [`Action`]s through the [`keymap`], which gives every [`Mode`]
//! (the workbench and each overlay) its rows; [`update`] hands an action to the function of
//! the mode it was pressed in. The wall clock enters as [`Action::Tick`] (so tests drive
//! simulated time exactly); the UI only reads an `&App`. `update` does no I/O: what needs the
//! world (an export, the preset folder, a preset file) it returns as an [`Effect`], which the
//! edge (`tui.rs`) carries out, feeding the result back in as an action
//! ([`Action::ExportDone`], [`Action::PresetsListed`], [`Action::PresetLoaded`]).
//!
//! Files: `action` (actions, effects), `session`, `view`, `workbench` (`App`), `update`,
//! `keymap`, `tune` and `effects` (what `update` does to tune and to deal with files),
//! `history` (plot history), `trail` (the arm's recent angles), `map` (the robustness map's
//! state), `reference` (a pinned run to compare against), `cursor` (the plots' time cursor).

mod action;
mod cursor;
pub mod editor;
mod effects;
pub mod history;
pub mod keymap;
pub mod map;
pub mod reference;
mod session;
pub mod settle;
pub mod trail;
mod tune;
mod update;
mod view;
mod workbench;

pub use action::{Action, Effect, ExportJob};
pub use cursor::{CursorAt, CursorStep, CursorValues};
pub use session::{
    Clock, DEFAULT_SPEED, Exporting, MAX_RECORDS, MAX_STEPS_PER_TICK, SAMPLE_EVERY_S, SPEEDS,
    Session, TRACE_CAP,
};
pub use tune::{NUDGE_DIGITS, TUNE_CEILING, TUNE_FLOOR, round_nudge, tuning_allowed};
pub use update::update;
pub use view::{
    ErrorView, Leave, MIN_WINDOW_S, Mode, Overlay, Panel, StatusLine, ViewState, WINDOW_S,
    panels_of,
};
pub use workbench::{App, Config};

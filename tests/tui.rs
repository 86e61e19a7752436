//! The workbench without a terminal: its one update function action by action, its state under
//! hostile input (issue 13), whole frames as insta snapshots of ratatui's TestBackend (the rule
//! panel, the map overlay, finished runs), robustness under key floods and resize storms, and
//! the bytes a steady frame writes.

#[path = "support/frames.rs"]
mod frames;

#[path = "tui/frame_bytes.rs"]
mod frame_bytes;
#[path = "tui/map.rs"]
mod map;
#[path = "tui/reference.rs"]
mod reference;
#[path = "tui/rel_app.rs"]
mod rel_app;
#[path = "tui/robust.rs"]
mod robust;
#[path = "tui/rules.rs"]
mod rules;
#[path = "tui/snapshots.rs"]
mod snapshots;
#[path = "tui/update.rs"]
mod update;
#[path = "tui/workbench.rs"]
mod workbench;

//! The workbench without a terminal: its one update function action by action, its state under
//! hostile input (issue 13), whole frames as insta snapshots of ratatui's TestBackend (the rule
//! panel, the map overlay, finished runs), robustness under key floods and resize storms, and
//! the bytes a steady frame writes.

#[path = "support/frames.rs"]
mod frames;

#[path = "tui/arm.rs"]
mod arm;
#[path = "tui/frame_bytes.rs"]
mod frame_bytes;
#[path = "tui/input_line.rs"]
mod input_line;
#[path = "tui/labels.rs"]
mod labels;
#[path = "tui/layout.rs"]
mod layout;
#[path = "tui/map.rs"]
mod map;
#[path = "tui/nudge_text.rs"]
mod nudge_text;
#[path = "tui/reference.rs"]
mod reference;
#[path = "tui/rel_app.rs"]
mod rel_app;
#[path = "tui/replay_end.rs"]
mod replay_end;
#[path = "tui/robust.rs"]
mod robust;
#[path = "tui/rules.rs"]
mod rules;
#[path = "tui/screen.rs"]
mod screen;
#[path = "tui/settle.rs"]
mod settle;
#[path = "tui/snapshots.rs"]
mod snapshots;
#[path = "tui/update.rs"]
mod update;
#[path = "tui/workbench.rs"]
mod workbench;

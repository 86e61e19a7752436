//! The headless command line through the built binary: output that goes away, bad presets and
//! their messages, `--set` overrides, hostile input and broken descriptors (issue 13), record →
//! replay, and `armlab frame`'s readouts.

#[path = "support/pty.rs"]
mod pty;

#[path = "cli/bin.rs"]
mod bin;
#[path = "cli/frame_arm.rs"]
mod frame_arm;
#[path = "cli/frame_now.rs"]
mod frame_now;
#[path = "cli/labels.rs"]
mod labels;
#[path = "cli/output.rs"]
mod output;
#[path = "cli/presets.rs"]
mod presets;
#[path = "cli/realism.rs"]
mod realism;
#[path = "cli/rel3_cli.rs"]
mod rel3_cli;
#[path = "cli/rel_cli.rs"]
mod rel_cli;
#[path = "cli/replay.rs"]
mod replay;
#[path = "cli/set.rs"]
mod set;

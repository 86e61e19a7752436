//! Sweeps: `armlab sweep` through the built binary (expansion, ordering, reproduction by
//! `--set`, refusals, the summary), interrupted by a real signal and finished with `--resume`,
//! shards merged, and the robustness map drawn from a sweep table (insta snapshots).

#[path = "support/files.rs"]
mod files;
#[path = "support/pty.rs"]
mod pty;

#[path = "sweep/cli.rs"]
mod cli;
#[path = "sweep/lanes.rs"]
mod lanes;
#[path = "sweep/map.rs"]
mod map;
#[path = "sweep/rel_round3.rs"]
mod rel_round3;
#[path = "sweep/resume.rs"]
mod resume;
#[path = "sweep/tune.rs"]
mod tune;

//! The files a run leaves: per-step CSV exports with their sidecar ([`export`]) and recorded
//! sessions ([`journal`]).

pub mod export;
pub mod journal;

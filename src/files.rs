//! The files a run leaves: per-step CSV exports with their sidecar ([`export`]) and recorded
//! sessions ([`journal`]), and the lock of a file written in place ([`lock`]).

pub mod export;
pub mod journal;
pub mod lock;

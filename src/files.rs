//! The files a run leaves: per-step CSV exports with their sidecar ([`export`]) and recorded
//! sessions ([`journal`]), the lock of a file written
//! in place ([`lock`]), and the names they may have ([`name`]).

pub mod export;
pub mod journal;
pub mod lock;
pub mod name;

//! The workbench's edge: the only code that touches the terminal. [`run`] is the event loop,
//! [`term`] the hold on the terminal (raw mode, signals, a lost terminal), [`effects`] the file
//! I/O the workbench asks for, [`record`] the session journal.

pub mod effects;
pub mod record;
pub mod run;
pub mod term;

pub use run::{main, perform, update_and_perform};

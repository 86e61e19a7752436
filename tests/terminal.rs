//! The built binary on a real pseudo-terminal (tests/support/pty.rs), issue 13: an export
//! interrupted by a signal leaves no temporary file and exits 128 + n; whatever ends the
//! workbench (a signal, a lost terminal) gives the terminal back as it found it; hostile
//! presets, a slow frame rate and export floods on a real terminal. Signals go to the children
//! only: this process keeps its own dispositions.

#[path = "support/pty.rs"]
mod pty;

#[path = "terminal/rel3_tstp.rs"]
mod rel3_tstp;
#[path = "terminal/rel_journal.rs"]
mod rel_journal;
#[path = "terminal/rel_signals.rs"]
mod rel_signals;
#[path = "terminal/rel_terminal.rs"]
mod rel_terminal;
#[path = "terminal/rel_workbench.rs"]
mod rel_workbench;

//! The one signal policy of every command. A signal that was ignored when armlab started
//! (`nohup`, `trap '' INT`, a non-interactive shell's background job) stays ignored, whatever
//! the command: each catches only the [`catchable`] ones of the signals it handles (SIGCONT
//! aside, which continues a stopped process whatever its disposition). Command by command:
//!
//! - `run`, `replay`, `figures`, `fis` ([`exit_cleanly_on_signals`]): SIGINT, SIGTERM, SIGHUP
//!   and SIGQUIT are caught on a thread of their own, which removes this process's temporary
//!   export files ([`crate::files::export::abandon`]) and exits with 128 + the signal's number,
//!   as a shell reports a process killed by it (130 for Ctrl-C, 143 for SIGTERM).
//! - `sweep`, `sweep merge`, `tune` ([`stop_flag`]): while the runs (or the rows) go, SIGINT,
//!   SIGTERM, SIGHUP and SIGQUIT set a flag the work stops at, between two rows (the sweep's
//!   sidecar then counts the rows written; a merge removes its part file and places nothing; a
//!   tune keeps its history's complete rows and writes its best candidate so far), and the
//!   command ends with 128 + the signal's number, as the others do. A second one exits a sweep
//!   or a tune at once with that status (its CSV holds complete rows; `--resume` counts them
//!   again); a merge, whose rows take microseconds, always stops at the next one.
//! - the workbench (`crate::tui::term`): the terminating signals restore the terminal and exit
//!   128 + n; SIGTSTP and SIGCONT leave and enter it again.
//! - `paper`, `frame`: nothing is caught; they write no file.
//!
//! SIGKILL cannot be caught: what a `kill -9` leaves, the next export into the same folder
//! removes ([`crate::files::export::remove_stale_parts`]).

use std::io;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

pub use signal_hook::consts::signal::{SIGCONT, SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGTSTP};
use signal_hook::iterator::Signals;

/// The signals that end armlab, cleanly.
pub const TERMINATING: [i32; 4] = [SIGINT, SIGTERM, SIGHUP, SIGQUIT];

/// The exit status for signal `sig`: 128 + its number.
pub fn exit_status(sig: i32) -> i32 {
    128 + sig
}

/// The signals this process ignored when it started (inherited `SIG_IGN`, as `nohup` or
/// `trap '' HUP` leave them), as the `SigIgn` mask of `/proc/self/status`; None where that
/// cannot be read.
fn ignored_mask() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    status
        .lines()
        .find_map(|l| l.strip_prefix("SigIgn:"))
        .and_then(|hex| u64::from_str_radix(hex.trim(), 16).ok())
}

fn in_mask(mask: Option<u64>, sig: i32) -> bool {
    mask.is_some_and(|m| (1..=64).contains(&sig) && m & (1 << (sig - 1)) != 0)
}

/// True when `sig` was ignored when this process started. False where that cannot be read.
pub fn ignored_on_entry(sig: i32) -> bool {
    in_mask(ignored_mask(), sig)
}

/// The signals of `sigs` not ignored on entry (the mask read once).
pub fn catchable(sigs: &[i32]) -> Vec<i32> {
    let mask = ignored_mask();
    sigs.iter()
        .copied()
        .filter(|&s| !in_mask(mask, s))
        .collect()
}

/// Catches the [`TERMINATING`] signals for a headless command: on one, exports are abandoned
/// (their part files removed) and the process exits with [`exit_status`].
pub fn exit_cleanly_on_signals() -> io::Result<()> {
    let mut signals = Signals::new(catchable(&TERMINATING))?;
    std::thread::Builder::new()
        .name("armlab-signals".into())
        .spawn(move || {
            if let Some(sig) = signals.forever().next() {
                crate::files::export::abandon();
                std::process::exit(exit_status(sig));
            }
        })?;
    Ok(())
}

/// Stop-flag handlers, registered by [`stop_flag`]; dropping this unregisters them. (The
/// handler itself stays installed, without actions: a signal that comes afterwards is neither
/// acted on nor fatal.)
#[must_use = "the handlers are unregistered when this is dropped"]
pub struct StopFlag(Vec<signal_hook::SigId>);

impl Drop for StopFlag {
    fn drop(&mut self) {
        for id in self.0.drain(..) {
            signal_hook::low_level::unregister(id);
        }
    }
}

/// What stopped a sweep or a merge: the flag the work stops at, and the signal that set it.
#[derive(Clone, Default)]
pub struct Stop {
    /// Set by the first signal.
    pub flag: Arc<AtomicBool>,
    which: Arc<AtomicUsize>,
}

impl Stop {
    /// The signal that set the flag, if one did.
    pub fn signal(&self) -> Option<i32> {
        match self.which.load(Ordering::SeqCst) {
            0 => None,
            n => i32::try_from(n).ok(),
        }
    }
}

/// While the returned [`StopFlag`] lives, each of the [`TERMINATING`] signals not ignored on
/// entry sets `stop` instead of ending the process; with `second_exits`, one that comes with
/// the flag already set exits at once with [`exit_status`]. A signal whose handler cannot be
/// registered is left as it is.
pub fn stop_flag(stop: &Stop, second_exits: bool) -> StopFlag {
    use signal_hook::flag;
    let mut ids = Vec::new();
    for sig in catchable(&TERMINATING) {
        // The shutdown first: it acts only once the flag is already set.
        if second_exits
            && let Ok(id) =
                flag::register_conditional_shutdown(sig, exit_status(sig), Arc::clone(&stop.flag))
        {
            ids.push(id);
        }
        // Which signal, before the flag the work reads.
        let which = usize::try_from(sig).unwrap_or(0);
        if let Ok(id) = flag::register_usize(sig, Arc::clone(&stop.which), which) {
            ids.push(id);
        }
        if let Ok(id) = flag::register(sig, Arc::clone(&stop.flag)) {
            ids.push(id);
        }
    }
    StopFlag(ids)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ignored_mask_is_read() {
        // The test harness ignores none of these, except where run under nohup.
        let mask_known = std::fs::read_to_string("/proc/self/status").is_ok();
        if mask_known && !ignored_on_entry(SIGTERM) {
            assert!(catchable(&[SIGTERM]).contains(&SIGTERM));
        }
        assert!(!ignored_on_entry(0));
        assert!(!ignored_on_entry(99));
        assert_eq!(exit_status(SIGINT), 130);
        assert_eq!(exit_status(SIGTERM), 143);
    }
}

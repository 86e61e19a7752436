//! The session journal of `--record`, held where whatever ends the session can reach it: the
//! event loop writes its lines ([`write`]) and notes the steps the run has taken
//! ([`note_steps`]); a signal or a lost terminal ends it with an `end` line at that step
//! ([`end_now`], from [`super::term::shutdown`]), so that the journal replays the steps the
//! session ran. A line that cannot be written is remembered ([`close`]): the workbench then
//! exits with status 2.

use std::io::{self, Write as _};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

use crate::files::journal::{Entry, Event, entry_line};

/// An open journal: its path, its writer, the first write that failed.
struct Recorder {
    path: PathBuf,
    w: io::BufWriter<std::fs::File>,
    failed: Option<String>,
}

static JOURNAL: Mutex<Option<Recorder>> = Mutex::new(None);
/// Steps the run has taken since its last reset, as the event loop last saw them.
static STEPS: AtomicU64 = AtomicU64::new(0);

fn journal() -> MutexGuard<'static, Option<Recorder>> {
    JOURNAL.lock().unwrap_or_else(|p| p.into_inner())
}

/// Journals the session into `w` (its header written), at `path`.
pub fn start(path: &Path, w: io::BufWriter<std::fs::File>) {
    *journal() = Some(Recorder {
        path: path.to_path_buf(),
        w,
        failed: None,
    });
}

/// Writes one line and flushes it; the error in words (remembered for [`failure`]).
pub fn write(line: &str) -> Result<(), String> {
    let mut j = journal();
    let Some(r) = j.as_mut() else {
        return Ok(());
    };
    match writeln!(r.w, "{line}").and_then(|()| r.w.flush()) {
        Ok(()) => Ok(()),
        Err(e) => {
            let text = format!("journal {}: cannot write: {e}", r.path.display());
            r.failed.get_or_insert_with(|| text.clone());
            Err(text)
        }
    }
}

/// The steps the run has taken since its last reset (the `k` an `end` line would carry).
pub fn note_steps(k: u64) {
    STEPS.store(k, Ordering::Relaxed);
}

/// Closes the journal (the session ended by itself: its last line is written) and returns the
/// first write that failed, when one did.
pub fn close() -> Option<String> {
    journal().take().and_then(|r| r.failed)
}

/// Ends the journal with an `end` line at the step last noted, for a session a signal or a
/// lost terminal ends. Waits at most a second for a line being written.
pub fn end_now() {
    let until = Instant::now() + Duration::from_secs(1);
    let mut guard = loop {
        match JOURNAL.try_lock() {
            Ok(g) => break g,
            Err(std::sync::TryLockError::Poisoned(p)) => break p.into_inner(),
            Err(std::sync::TryLockError::WouldBlock) if Instant::now() < until => {
                std::thread::sleep(Duration::from_millis(5));
            }
            Err(std::sync::TryLockError::WouldBlock) => return,
        }
    };
    if let Some(r) = guard.as_mut() {
        let end = Entry {
            k: STEPS.load(Ordering::Relaxed),
            event: Event::End(true),
        };
        let _ = writeln!(r.w, "{}", entry_line(&end)).and_then(|()| r.w.flush());
    }
    // Nothing more goes in.
    *guard = None;
}

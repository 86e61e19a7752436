//! One writer at a time: an advisory lock (flock(2)) on a file a command writes in place (a
//! sweep's CSV while its rows are appended), held as long as the file stays open and released
//! by the kernel when the process ends, however it ends.

use std::fs::File;

/// Takes the lock of `file` without waiting: `Ok(true)` when taken, `Ok(false)` when another
/// process holds it.
pub fn try_lock(file: &File) -> std::io::Result<bool> {
    use rustix::fs::{FlockOperation, flock};
    match flock(file, FlockOperation::NonBlockingLockExclusive) {
        Ok(()) => Ok(true),
        Err(rustix::io::Errno::WOULDBLOCK) => Ok(false),
        Err(e) => Err(e.into()),
    }
}

//! What a command says and how it ends: `error:`, `tip:` and `warning:` lines on standard
//! error, its result on standard output ([`emit`]), the typed status it ends with ([`Exit`],
//! which `main` turns into the process's exit code) and why it stopped early ([`Failed`]).

use crate::files::export::ExportError;

/// How a command ended, as its exit status ([`Exit::code`]). Statuses that do not come back
/// through here: 128 + n when a terminating signal ends a command ([`crate::signals`]), 129
/// when the workbench loses its terminal ([`crate::tui::term::EXIT_TERMINAL_LOST`]), and
/// clap's own for a command line it refuses (2) or `--help` (0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Exit {
    /// 0: done (a sweep's diverged runs included: they are rows).
    Success,
    /// 2: bad input: a preset, a flag, a file that cannot be read or written, an export target.
    BadInput,
    /// 3: a controller diverged (`run`, `paper`, `replay`, `figures`, `fis`).
    Diverged,
    /// 130: Ctrl-C or SIGTERM stopped a sweep or a merge between two rows.
    Interrupted,
}

impl Exit {
    /// The exit status.
    pub const fn code(self) -> u8 {
        match self {
            Exit::Success => 0,
            Exit::BadInput => 2,
            Exit::Diverged => 3,
            Exit::Interrupted => 130,
        }
    }
}

/// Why a command stopped before its result; printed as `error: …` ([`diag`]) by [`finish`].
#[derive(Debug, thiserror::Error)]
pub enum Failed {
    /// Bad input, or a file that cannot be read or written: status 2.
    #[error("{0}")]
    Input(String),
    /// An export or a set of files could not be written (nothing partial is left): status 2.
    #[error(transparent)]
    Export(#[from] ExportError),
    /// A controller diverged before what was asked for could be taken: status 3.
    #[error("{0}")]
    Diverged(String),
}

impl From<String> for Failed {
    fn from(m: String) -> Failed {
        Failed::Input(m)
    }
}

impl Failed {
    /// The status a command that failed so ends with.
    pub fn exit(&self) -> Exit {
        match self {
            Failed::Input(_) | Failed::Export(_) => Exit::BadInput,
            Failed::Diverged(_) => Exit::Diverged,
        }
    }
}

/// A command's end: its status, or its failure reported on standard error and its status.
pub fn finish(done: Result<Exit, Failed>) -> Exit {
    match done {
        Ok(status) => status,
        Err(f) => {
            diag(&f.to_string());
            f.exit()
        }
    }
}

/// Prints `error: <msg>` on standard error, its control characters escaped (a preset's bytes
/// never reach the terminal raw). A standard error that cannot be written (`2>/dev/full`, a
/// closed pipe) is not an error of its own: the exit status still tells.
pub fn diag(msg: &str) {
    say("error", msg);
}

/// A `tip:` line on stderr: how to do what the input seems to want.
pub fn tip(msg: &str) {
    say("tip", msg);
}

/// A `warning:` line on stderr: the result stands, but something about it needs saying.
pub fn warn(msg: &str) {
    say("warning", msg);
}

fn say(what: &str, msg: &str) {
    use std::io::Write as _;
    let line = format!("{what}: {}\n", crate::fmt::printable_lines(msg));
    let _ = std::io::stderr().lock().write_all(line.as_bytes());
}

/// `error: <msg>` on standard error, and the bad-input status.
pub fn fail(msg: &str) -> Exit {
    diag(msg);
    Exit::BadInput
}

/// Writes `text` to standard output and returns `status`. A reader that went away (a closed
/// pipe, `| head`) is not an error; any other failure to write is, with status 2.
pub fn emit(text: &str, status: Exit) -> Exit {
    use std::io::Write as _;
    let mut stdout = std::io::stdout().lock();
    match stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
    {
        Ok(()) => status,
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => status,
        Err(e) => fail(&format!("cannot write to standard output: {e}")),
    }
}

/// `wrote <path>` lines, one per file written.
pub fn wrote<P: AsRef<std::path::Path>>(paths: &[P]) -> String {
    paths
        .iter()
        .map(|p| format!("wrote {}\n", p.as_ref().display()))
        .collect()
}

/// True when standard output was closed when armlab started (`armlab paper >&-`). Rust's
/// runtime reopens a closed descriptor 0–2 on `/dev/null` for reading and writing before
/// `main`, so that writes to it succeed and output would be lost without a word; a shell's
/// `> /dev/null` opens it for writing only. Linux (`/proc`) only; false elsewhere.
pub fn stdout_closed() -> bool {
    use std::os::unix::fs::MetadataExt as _;
    let (Ok(fd1), Ok(null)) = (
        std::fs::metadata("/proc/self/fd/1"),
        std::fs::metadata("/dev/null"),
    ) else {
        return false;
    };
    if fd1.rdev() != null.rdev() || fd1.dev() != null.dev() || fd1.ino() != null.ino() {
        return false;
    }
    // O_ACCMODE of fd 1: 2 is O_RDWR, how the runtime opens it.
    std::fs::read_to_string("/proc/self/fdinfo/1")
        .ok()
        .and_then(|info| {
            let flags = info.lines().find_map(|l| l.strip_prefix("flags:"))?;
            u32::from_str_radix(flags.trim(), 8).ok()
        })
        .is_some_and(|flags| flags & 0o3 == 0o2)
}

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
    /// 128 + n: signal n stopped a sweep or a merge between two rows (130 for Ctrl-C, 143
    /// for SIGTERM, 129 for SIGHUP, 131 for SIGQUIT).
    Interrupted(u8),
}

impl Exit {
    /// The exit status.
    pub const fn code(self) -> u8 {
        match self {
            Exit::Success => 0,
            Exit::BadInput => 2,
            Exit::Diverged => 3,
            Exit::Interrupted(code) => code,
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

/// A line of its own on standard error (a sweep's closing line), its control characters
/// escaped; never a panic, as `eprintln!` would be on a standard error that cannot be written.
pub fn note(msg: &str) {
    use std::io::Write as _;
    let line = format!("{}\n", crate::fmt::printable_lines(msg));
    let _ = std::io::stderr().lock().write_all(line.as_bytes());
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

/// True when descriptor `fd` is not open (poll(2) says POLLNVAL, as Rust's runtime asks).
/// `main` asks it for standard output before the runtime has reopened a closed descriptor on
/// `/dev/null` for reading and writing (after which `>&-` could no longer be told from
/// `1<>/dev/null` or Python's `stdout=DEVNULL`, which are writable and fine).
pub fn fd_closed(fd: i32) -> bool {
    use rustix::event::{PollFd, PollFlags, poll};
    use std::os::fd::BorrowedFd;
    let out = std::io::stdout();
    let err = std::io::stderr();
    let stdin = std::io::stdin();
    let borrowed: BorrowedFd<'_> = {
        use std::os::fd::AsFd as _;
        match fd {
            0 => stdin.as_fd(),
            1 => out.as_fd(),
            2 => err.as_fd(),
            _ => return false,
        }
    };
    let mut fds = [PollFd::new(&borrowed, PollFlags::empty())];
    let zero = rustix::event::Timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    match poll(&mut fds, Some(&zero)) {
        Ok(_) => fds[0].revents().contains(PollFlags::NVAL),
        Err(_) => false,
    }
}

/// A progress bar on standard error over `len` things (`what`: their plural and the unit of
/// their rate, `["runs", "runs/s"]`), or a hidden one unless `show`.
pub fn progress_bar(
    len: u64,
    [plural, rate]: [&'static str; 2],
    show: bool,
) -> indicatif::ProgressBar {
    if !show {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::with_draw_target(
        Some(len),
        indicatif::ProgressDrawTarget::stderr(),
    );
    let template =
        format!("{{bar:30}} {{pos}}/{{len}} {plural} · {{rate}} · ETA {{eta}} · {{msg}}");
    if let Ok(style) = indicatif::ProgressStyle::with_template(&template) {
        pb.set_style(style.with_key(
            "rate",
            move |s: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = write!(w, "{:.1} {rate}", s.per_sec());
            },
        ));
    }
    pb
}

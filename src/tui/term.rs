//! The workbench's hold on its terminal (with `tui.rs`, the only code that touches it): refusing to start without one, entering and leaving
//! it (raw mode, alternate screen, bracketed paste, hidden cursor), and a supervisor that gives
//! it back whatever ends the process:
//!
//! - SIGINT, SIGTERM, SIGHUP, SIGQUIT: exports abandoned, terminal restored, exit 128 + n;
//! - SIGTSTP (`kill -TSTP`; Ctrl-Z is a key in raw mode): terminal restored, then the process
//!   stops; SIGCONT (`fg`) enters it again and the next frame is drawn whole;
//! - the terminal going away (end of input, an I/O error, a hang-up with SIGHUP ignored, as
//!   under `nohup` or a supervisor): exit [`EXIT_TERMINAL_LOST`], restoring what can be.
//!
//! The event loop draws while holding [`screen`], so the supervisor never restores the terminal
//! in the middle of a frame, nor a frame is drawn on the restored terminal.

use std::fs::File;
use std::io::{self, IsTerminal, Write as _};
use std::os::fd::{AsFd, OwnedFd};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use ratatui::crossterm::cursor::{Hide, Show};
use ratatui::crossterm::event::{DisableBracketedPaste, EnableBracketedPaste};
use ratatui::crossterm::terminal::{
    EnterAlternateScreen, LeaveAlternateScreen, disable_raw_mode, enable_raw_mode,
};
use signal_hook::iterator::Signals;

use crate::signals::{self, SIGCONT, SIGHUP, SIGTSTP, TERMINATING};

/// The exit status when the terminal is lost: 129, as for SIGHUP, whether the hang-up came as
/// a signal or as end of input or an I/O error on the terminal.
pub const EXIT_TERMINAL_LOST: i32 = 128 + SIGHUP;

/// Held while the terminal is written (a frame) or changed (restore, re-enter).
static SCREEN: Mutex<()> = Mutex::new(());
/// True while the terminal is entered (raw mode, alternate screen …).
static ENTERED: AtomicBool = AtomicBool::new(false);
/// Set when the terminal was entered again (after SIGCONT): the next frame is drawn whole.
static REDRAW: AtomicBool = AtomicBool::new(false);

/// Why the workbench cannot start here, if it cannot: no terminal at all (`setsid … </dev/null`,
/// cron, CI), or standard output that is not one (`armlab > file`).
pub fn check() -> Result<(), String> {
    let input = io::stdin().is_terminal() || open_tty().is_ok();
    if !input {
        return Err(
            "no terminal: use `armlab run` for a headless run (the workbench reads keys \
             from a terminal and draws on it)"
                .into(),
        );
    }
    if !io::stdout().is_terminal() {
        return Err(
            "standard output is not a terminal: the workbench draws on one; use \
                    `armlab run PRESET` to print a run's measures instead"
                .into(),
        );
    }
    Ok(())
}

fn open_tty() -> io::Result<File> {
    File::options().read(true).write(true).open("/dev/tty")
}

/// The terminal keys are read from (what crossterm reads): standard input if it is one, else
/// `/dev/tty`.
fn input_tty() -> io::Result<OwnedFd> {
    if io::stdin().is_terminal() {
        io::stdin().as_fd().try_clone_to_owned()
    } else {
        Ok(open_tty()?.into())
    }
}

/// Locks the screen for a frame (or a restore). Poisoning is ignored: a panic restores the
/// terminal on its own.
pub fn screen() -> MutexGuard<'static, ()> {
    SCREEN.lock().unwrap_or_else(|p| p.into_inner())
}

/// The screen lock, waiting at most `limit` (a frame stuck on a terminal that stopped reading
/// must not keep the process from exiting).
fn screen_within(limit: Duration) -> Option<MutexGuard<'static, ()>> {
    let until = Instant::now() + limit;
    loop {
        match SCREEN.try_lock() {
            Ok(g) => return Some(g),
            Err(std::sync::TryLockError::Poisoned(p)) => return Some(p.into_inner()),
            Err(std::sync::TryLockError::WouldBlock) if Instant::now() < until => {
                std::thread::sleep(Duration::from_millis(5));
            }
            Err(std::sync::TryLockError::WouldBlock) => return None,
        }
    }
}

/// True once after the terminal was entered again: the caller clears and redraws whole.
pub fn take_redraw() -> bool {
    REDRAW.swap(false, Ordering::SeqCst)
}

/// Enters the terminal (call it holding [`screen`]): raw mode, alternate screen, bracketed paste (pasted text arrives as one
/// event instead of a burst of keys: a pasted "q" would quit), cursor hidden.
pub fn enter() -> io::Result<()> {
    // Marked first: a signal from here on restores whatever part of this took effect.
    ENTERED.store(true, Ordering::SeqCst);
    enable_raw_mode()?;
    ratatui::crossterm::execute!(
        io::stdout(),
        EnterAlternateScreen,
        EnableBracketedPaste,
        Hide
    )
}

/// Leaves the terminal as it was found: bracketed paste off, main screen, cursor shown, cooked
/// mode. Best effort (a terminal that is gone takes no writes); does nothing, and writes no
/// byte, when the terminal was never entered.
pub fn leave() {
    if !ENTERED.swap(false, Ordering::SeqCst) {
        return;
    }
    let mut out = io::stdout();
    let _ = ratatui::crossterm::execute!(out, DisableBracketedPaste, LeaveAlternateScreen, Show);
    let _ = out.flush();
    let _ = disable_raw_mode();
}

/// Restores the terminal and exits with `code`, abandoning exports first (their part files are
/// removed). Safe from any thread.
pub fn shutdown(code: i32) -> ! {
    crate::files::export::abandon();
    // A journal (`--record`) ends where the session did.
    super::record::end_now();
    // Wait for a frame being drawn; if it cannot finish (the terminal stopped reading), restore
    // anyway.
    let _screen = screen_within(Duration::from_secs(1));
    leave();
    std::process::exit(code)
}

/// Set by the handlers themselves (before the supervisor thread is woken): a SIGTSTP came, a
/// SIGCONT came, since the supervisor last looked.
#[derive(Clone, Default)]
struct JobSignals {
    tstp: Arc<AtomicBool>,
    cont: Arc<AtomicBool>,
}

/// Brings the terminal in line with the job-control signals that came. A SIGTSTP with no
/// SIGCONT beside it: leaves the terminal, then stops the process (SIGSTOP, as SIGTSTP's default
/// would) unless a SIGCONT came meanwhile; on continuing, enters the terminal again and asks
/// for a whole redraw. A SIGTSTP and a SIGCONT seen together (`kill -TSTP; kill -CONT`: their
/// handlers may run in either order on two threads) are taken as a stop already ended: the
/// process stays running. Only a SIGCONT landing between the last look and the stop itself, a
/// few instructions, could still be missed; any later one continues the process as usual.
fn settle(job: &JobSignals, left: &mut bool) {
    let _screen = screen();
    let tstp = job.tstp.swap(false, Ordering::SeqCst);
    let cont = job.cont.swap(false, Ordering::SeqCst);
    if tstp && !cont {
        if ENTERED.load(Ordering::SeqCst) {
            leave();
            *left = true;
        }
        if !job.cont.swap(false, Ordering::SeqCst) {
            let _ = signal_hook::low_level::emulate_default_handler(SIGTSTP);
        }
    }
    // Continued (or never stopped): the terminal as it was before the SIGTSTP. After a stop we
    // did not take ourselves (SIGSTOP), the terminal may have been reset meanwhile: enter it
    // again too.
    if std::mem::take(left) || ENTERED.load(Ordering::SeqCst) {
        resume_locked();
    }
}

fn resume_locked() {
    if enter().is_ok() {
        REDRAW.store(true, Ordering::SeqCst);
    }
}

/// Starts the supervisor: one thread for signals, one watching the terminal for a hang-up.
pub fn supervise() -> io::Result<()> {
    let mut sigs = signals::catchable(&TERMINATING);
    let tstp = signals::catchable(&[SIGTSTP]);
    // Recorded in the handlers first, before the iterator's wake-up.
    let job = JobSignals::default();
    for &sig in &tstp {
        signal_hook::flag::register(sig, Arc::clone(&job.tstp))?;
    }
    signal_hook::flag::register(SIGCONT, Arc::clone(&job.cont))?;
    sigs.extend(tstp);
    sigs.push(SIGCONT);
    let mut signals = Signals::new(&sigs)?;
    std::thread::Builder::new()
        .name("armlab-signals".into())
        .spawn(move || {
            let mut left = false;
            for sig in signals.forever() {
                match sig {
                    SIGTSTP | SIGCONT => settle(&job, &mut left),
                    sig => shutdown(signals::exit_status(sig)),
                }
            }
        })?;
    let tty = input_tty()?;
    std::thread::Builder::new()
        .name("armlab-tty".into())
        .spawn(move || watch(&tty))?;
    Ok(())
}

/// Blocks until `tty` hangs up (POLLHUP, POLLERR: the other end closed, or the line hung up)
/// or is no longer valid, then shuts down. Asks for no event, so keys do not wake it.
fn watch(tty: &OwnedFd) {
    use rustix::event::{PollFd, PollFlags, poll};
    loop {
        let mut fds = [PollFd::new(tty, PollFlags::empty())];
        match poll(&mut fds, None) {
            Ok(_) => {
                let r = fds[0].revents();
                if r.intersects(PollFlags::HUP | PollFlags::ERR | PollFlags::NVAL) {
                    shutdown(EXIT_TERMINAL_LOST);
                }
            }
            Err(rustix::io::Errno::INTR) => {}
            Err(_) => shutdown(EXIT_TERMINAL_LOST),
        }
    }
}

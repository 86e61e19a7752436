//! A real pseudo-terminal for tests of the workbench: the built binary runs on its slave side
//! (as its controlling terminal, in a session of its own, unless asked otherwise), the test
//! reads everything it writes from the master side on a thread, types keys into it, sends it
//! signals, and checks the terminal state afterwards with `stty -a`.
//!
//! Every wait is for a marker in the output or a state of the process, with a generous
//! timeout as a safety net: nothing here sleeps a fixed time and hopes.

#![allow(dead_code)]
#![allow(unsafe_code)]

use std::ffi::OsStr;
use std::fs::File;
use std::io::{Read, Write};
use std::os::fd::OwnedFd;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use rustix::fs::{Mode, OFlags};
use rustix::pty::{OpenptFlags, grantpt, openpt, ptsname, unlockpt};
use rustix::termios::{Winsize, tcsetwinsize};

/// How long any wait may take before the test fails: generous, for a loaded machine.
pub const PATIENCE: Duration = Duration::from_secs(120);

/// Enter the alternate screen.
pub const ALT_ON: &[u8] = b"\x1b[?1049h";
/// Leave the alternate screen.
pub const ALT_OFF: &[u8] = b"\x1b[?1049l";
/// Hide the cursor.
pub const CURSOR_HIDE: &[u8] = b"\x1b[?25l";
/// Show the cursor.
pub const CURSOR_SHOW: &[u8] = b"\x1b[?25h";
/// Bracketed paste on.
pub const PASTE_ON: &[u8] = b"\x1b[?2004h";
/// Bracketed paste off.
pub const PASTE_OFF: &[u8] = b"\x1b[?2004l";

/// The built armlab.
pub fn armlab() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_armlab"))
}

#[derive(Default)]
struct Output {
    bytes: Vec<u8>,
    closed: bool,
}

/// A child process on a pseudo-terminal.
pub struct Pty {
    /// The child.
    pub child: Child,
    master: Option<File>,
    slave_path: PathBuf,
    // Held open so that the terminal (and its modes) outlives the child: the pty driver resets
    // the modes once the last process closes the slave, which would hide what the child left.
    _slave: OwnedFd,
    out: Arc<(Mutex<Output>, Condvar)>,
    stop: Arc<AtomicBool>,
    reader: Option<JoinHandle<()>>,
}

/// How the child is attached to the terminal.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Attach {
    /// In a new session whose controlling terminal is the pty (as a login shell's children).
    Controlling,
    /// In a new session with no controlling terminal: its standard streams are the pty, but a
    /// hang-up sends it no SIGHUP, so only end of input or an I/O error can tell.
    StreamsOnly,
}

impl Pty {
    /// Runs `program args` in `cwd` on a new 120×40 pty.
    pub fn spawn<I, S>(program: &Path, args: I, cwd: &Path, attach: Attach) -> Pty
    where
        I: IntoIterator<Item = S>,
        S: AsRef<OsStr>,
    {
        Self::spawn_with(program, args, cwd, attach, |_| {})
    }

    /// [`Pty::spawn`], with `setup` adjusting the command first (environment, …).
    pub fn spawn_with<I, S>(
        program: &Path,
        args: I,
        cwd: &Path,
        attach: Attach,
        setup: impl FnOnce(&mut Command),
    ) -> Pty
    where
        I: IntoIterator<Item = S>,
        S: AsRef<OsStr>,
    {
        let master =
            openpt(OpenptFlags::RDWR | OpenptFlags::NOCTTY | OpenptFlags::CLOEXEC).expect("openpt");
        grantpt(&master).expect("grantpt");
        unlockpt(&master).expect("unlockpt");
        let name = ptsname(&master, Vec::new()).expect("ptsname");
        let slave_path = PathBuf::from(name.to_str().expect("a UTF-8 pty name"));
        let slave: OwnedFd = rustix::fs::open(
            &slave_path,
            OFlags::RDWR | OFlags::NOCTTY | OFlags::CLOEXEC,
            Mode::empty(),
        )
        .expect("open the pty slave");
        tcsetwinsize(
            &master,
            Winsize {
                ws_row: 40,
                ws_col: 120,
                ws_xpixel: 0,
                ws_ypixel: 0,
            },
        )
        .expect("window size");
        let mut cmd = Command::new(program);
        cmd.args(args)
            .current_dir(cwd)
            .env("TERM", "xterm-256color")
            .env_remove("NO_COLOR")
            .stdin(Stdio::from(slave.try_clone().unwrap()))
            .stdout(Stdio::from(slave.try_clone().unwrap()))
            .stderr(Stdio::from(slave.try_clone().unwrap()));
        setup(&mut cmd);
        let ctty = attach == Attach::Controlling;
        // SAFETY: between fork and exec only async-signal-safe system calls are made (setsid,
        // ioctl), on the child's own standard input.
        unsafe {
            cmd.pre_exec(move || {
                default_signals();
                rustix::process::setsid()?;
                if ctty {
                    rustix::process::ioctl_tiocsctty(rustix::stdio::stdin())?;
                }
                Ok(())
            });
        }
        let child = cmd.spawn().expect("spawn on the pty");
        drop(cmd);
        let master = File::from(master);
        let out = Arc::new((Mutex::new(Output::default()), Condvar::new()));
        let mut reader = master.try_clone().unwrap();
        let out2 = out.clone();
        let stop = Arc::new(AtomicBool::new(false));
        let stop2 = stop.clone();
        let reader = std::thread::spawn(move || {
            use rustix::event::{PollFd, PollFlags, Timespec, poll};
            let mut buf = [0u8; 65536];
            let tick = Timespec {
                tv_sec: 0,
                tv_nsec: 20_000_000,
            };
            // Polls with a timeout, so that hang_up can end it (and close its descriptor).
            while !stop2.load(Ordering::SeqCst) {
                let mut fds = [PollFd::new(&reader, PollFlags::IN)];
                match poll(&mut fds, Some(&tick)) {
                    Ok(0) => continue,
                    Ok(_) => {}
                    Err(rustix::io::Errno::INTR) => continue,
                    Err(_) => break,
                }
                match reader.read(&mut buf) {
                    Ok(0) | Err(_) => break,
                    Ok(n) => {
                        let (m, cv) = &*out2;
                        m.lock().unwrap().bytes.extend_from_slice(&buf[..n]);
                        cv.notify_all();
                    }
                }
            }
            let (m, cv) = &*out2;
            m.lock().unwrap().closed = true;
            cv.notify_all();
        });
        Pty {
            child,
            master: Some(master),
            slave_path,
            _slave: slave,
            out,
            stop,
            reader: Some(reader),
        }
    }

    /// The child's pid.
    pub fn pid(&self) -> i32 {
        self.child.id() as i32
    }

    /// Everything the child wrote so far.
    pub fn output(&self) -> Vec<u8> {
        self.out.0.lock().unwrap().bytes.clone()
    }

    /// Bytes written so far.
    pub fn len(&self) -> usize {
        self.out.0.lock().unwrap().bytes.len()
    }

    /// Waits until the output after byte `from` satisfies `pred`; panics after [`PATIENCE`]
    /// with `what` and the output's tail.
    pub fn wait_for(&self, from: usize, what: &str, pred: impl Fn(&[u8]) -> bool) {
        let (m, cv) = &*self.out;
        let until = Instant::now() + PATIENCE;
        let mut g = m.lock().unwrap();
        loop {
            if pred(&g.bytes[from.min(g.bytes.len())..]) {
                return;
            }
            let now = Instant::now();
            if now >= until {
                let tail = &g.bytes[g.bytes.len().saturating_sub(600)..];
                panic!(
                    "timed out waiting for {what}; output ends with {:?}",
                    String::from_utf8_lossy(tail)
                );
            }
            g = cv.wait_timeout(g, until - now).unwrap().0;
        }
    }

    /// Waits until `needle` appears after byte `from`.
    pub fn wait_bytes(&self, from: usize, needle: &[u8]) {
        self.wait_for(from, &String::from_utf8_lossy(needle), |b| {
            find(b, needle).is_some()
        });
    }

    /// Waits until the workbench has drawn a frame with `text` in it after byte `from` (ratatui
    /// writes a first frame whole, so text of the first frame is contiguous in the stream).
    pub fn wait_text(&self, from: usize, text: &str) {
        self.wait_bytes(from, text.as_bytes());
    }

    /// The screen as a terminal would show it, from everything written so far.
    pub fn screen(&self) -> String {
        let mut p = vt100::Parser::new(40, 120, 0);
        p.process(&self.output());
        p.screen().contents()
    }

    /// Waits until the screen satisfies `pred`.
    pub fn wait_screen(&self, what: &str, pred: impl Fn(&str) -> bool) -> String {
        let until = Instant::now() + PATIENCE;
        loop {
            let s = self.screen();
            if pred(&s) {
                return s;
            }
            assert!(Instant::now() < until, "timed out waiting for {what}:\n{s}");
            let n = self.len();
            // Wake on new output (or every 200 ms).
            let (m, cv) = &*self.out;
            let g = m.lock().unwrap();
            if g.bytes.len() == n && !g.closed {
                let _ = cv.wait_timeout(g, Duration::from_millis(200)).unwrap();
            }
        }
    }

    /// Types `keys`.
    pub fn send(&mut self, keys: &[u8]) {
        let m = self.master.as_mut().expect("the terminal is open");
        m.write_all(keys).unwrap();
        m.flush().unwrap();
    }

    /// Sends signal `sig` to the child.
    pub fn kill(&self, sig: i32) {
        let pid = rustix::process::Pid::from_raw(self.pid()).unwrap();
        let sig = rustix::process::Signal::from_named_raw(sig).expect("a known signal");
        rustix::process::kill_process(pid, sig).expect("kill");
    }

    /// Waits for the child to exit.
    pub fn wait_exit(&mut self) -> ExitStatus {
        let until = Instant::now() + PATIENCE;
        loop {
            if let Some(st) = self.child.try_wait().unwrap() {
                return st;
            }
            if Instant::now() >= until {
                let _ = self.child.kill();
                panic!(
                    "the child did not exit; output ends with {:?}",
                    String::from_utf8_lossy(&self.output()[self.len().saturating_sub(600)..])
                );
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// Closes the master side: the terminal goes away, as when a terminal window or an SSH
    /// connection closes (the reader stops first, closing its descriptor too).
    pub fn hang_up(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(r) = self.reader.take() {
            let _ = r.join();
        }
        self.master = None;
    }

    /// `stty -a` of the terminal, as the next program on it would find it.
    pub fn stty(&self) -> String {
        let out = Command::new("stty")
            .arg("-a")
            .arg("-F")
            .arg(&self.slave_path)
            .output()
            .expect("run stty");
        assert!(out.status.success(), "stty: {out:?}");
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    /// Asserts the terminal is as a shell expects it: canonical mode and echo on (`stty sane`),
    /// and, in what the child wrote, the alternate screen left, the cursor shown and bracketed
    /// paste off after they were last turned on.
    pub fn assert_restored(&self) {
        let stty = self.stty();
        let words: Vec<&str> = stty.split_whitespace().collect();
        for flag in ["icanon", "echo", "isig", "icrnl", "opost"] {
            assert!(words.contains(&flag), "stty lacks {flag}: {stty}");
        }
        // What the child wrote before it exited may still be on its way to the reader thread.
        self.wait_for(0, "the terminal modes restored", restored);
        assert_restored_bytes(&self.output());
    }

    /// The child's state letter from /proc (`R`, `S`, `T` for stopped, `Z`).
    pub fn state(&self) -> char {
        proc_state(self.pid())
    }

    /// Waits until the child's state is `c`.
    pub fn wait_state(&self, c: char) {
        let until = Instant::now() + PATIENCE;
        while self.state() != c {
            assert!(Instant::now() < until, "state stays {}", self.state());
            std::thread::sleep(Duration::from_millis(10));
        }
    }
}

impl Drop for Pty {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The state letter of process `pid`, `?` when it is gone.
pub fn proc_state(pid: i32) -> char {
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .ok()
        .and_then(|s| {
            let after = s.rsplit_once(')')?.1;
            after.trim_start().chars().next()
        })
        .unwrap_or('?')
}

/// utime + stime of process `pid` in clock ticks, from /proc.
pub fn cpu_ticks(pid: i32) -> Option<u64> {
    let s = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    let after = s.rsplit_once(')')?.1;
    let f: Vec<&str> = after.split_whitespace().collect();
    // Fields after the name: state is 0; utime is field 14 of stat, 11 here; stime 12.
    Some(f.get(11)?.parse::<u64>().ok()? + f.get(12)?.parse::<u64>().ok()?)
}

/// The position of `needle` in `hay`.
pub fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

/// The last position of `needle` in `hay`.
pub fn rfind(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).rposition(|w| w == needle)
}

/// True when in `out` each mode the workbench turns on is turned off after it last was.
pub fn restored(out: &[u8]) -> bool {
    [
        (ALT_ON, ALT_OFF),
        (CURSOR_HIDE, CURSOR_SHOW),
        (PASTE_ON, PASTE_OFF),
    ]
    .iter()
    .all(|(on, off)| match (rfind(out, on), rfind(out, off)) {
        (Some(a), Some(b)) => b > a,
        _ => false,
    })
}

/// Asserts that in `out` each mode the workbench turns on is turned off after it last was.
pub fn assert_restored_bytes(out: &[u8]) {
    for (on, off, what) in [
        (ALT_ON, ALT_OFF, "alternate screen"),
        (CURSOR_HIDE, CURSOR_SHOW, "cursor"),
        (PASTE_ON, PASTE_OFF, "bracketed paste"),
    ] {
        let last_on = rfind(out, on).unwrap_or_else(|| panic!("{what} was never turned on"));
        let last_off = rfind(out, off).unwrap_or_else(|| panic!("{what} was never restored"));
        assert!(last_off > last_on, "{what} left on");
    }
}

/// A folder with a `presets/` subfolder, for the picker and the workbench's `exports/`.
pub fn workdir() -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    std::fs::create_dir(d.path().join("presets")).unwrap();
    d
}

/// The built-in `stem` preset's text with `edits` (`key = value` lines replaced by the first
/// line starting with `key `).
pub fn preset_with(stem: &str, edits: &[(&str, &str)]) -> String {
    let mut text = armlab::preset::builtin(stem).unwrap().to_string();
    for (key, value) in edits {
        let start = text
            .match_indices(&format!("\n{key} "))
            .next()
            .unwrap_or_else(|| panic!("no {key}"))
            .0
            + 1;
        let end = text[start..].find('\n').map_or(text.len(), |e| start + e);
        text.replace_range(start..end, &format!("{key} = {value}"));
    }
    text
}

/// Puts the signals the tests send back to their default disposition in a child (between fork
/// and exec), whatever the test runner inherited (a shell's background job ignores SIGINT and
/// SIGQUIT, `nohup` SIGHUP): the binary then sees them as from an interactive shell.
pub fn default_signals() {
    for sig in [
        libc::SIGINT,
        libc::SIGQUIT,
        libc::SIGTERM,
        libc::SIGHUP,
        libc::SIGTSTP,
    ] {
        // SAFETY: signal(2) is async-signal-safe; SIG_DFL is a valid disposition.
        unsafe {
            libc::signal(sig, libc::SIG_DFL);
        }
    }
}

/// A command for the built binary whose child starts with default signal dispositions.
pub fn command() -> Command {
    default_signals_in(Command::new(armlab()))
}

/// `cmd`, its child starting with default signal dispositions ([`default_signals`]).
pub fn default_signals_in(mut cmd: Command) -> Command {
    // SAFETY: only signal(2) between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            default_signals();
            Ok(())
        });
    }
    cmd
}

/// Runs `cmd` to its end (stdout to /dev/null, stderr captured) and returns its exit code, its
/// peak resident set in KB (VmHWM of `/proc/PID/status`, read every few milliseconds while it
/// runs: its own high-water mark, which exec starts afresh, unlike wait4's ru_maxrss, which
/// keeps the forking test's) and its stderr.
pub fn peak_rss(cmd: &mut Command) -> (Option<i32>, i64, String) {
    let err = tempfile::NamedTempFile::new().unwrap();
    let mut child = cmd
        .stdout(Stdio::null())
        .stderr(err.reopen().unwrap())
        .spawn()
        .unwrap();
    let status_file = format!("/proc/{}/status", child.id());
    let mut peak = 0i64;
    let status = loop {
        if let Ok(s) = std::fs::read_to_string(&status_file)
            && let Some(kb) = s
                .lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<i64>().ok())
        {
            peak = peak.max(kb);
        }
        if let Some(st) = child.try_wait().unwrap() {
            break st;
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    let text = std::fs::read_to_string(err.path()).unwrap_or_default();
    (status.code(), peak, text)
}

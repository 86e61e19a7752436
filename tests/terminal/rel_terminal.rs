//! Issue 13, the workbench on a real terminal (a pty, tests/support/pty.rs): whatever ends it
//! — a signal, a lost terminal — it gives the terminal back as it found it (main screen,
//! cursor shown, bracketed paste off, canonical mode and echo on), exits with the documented
//! status, and never spins.

use crate::pty;

use std::time::{Duration, Instant};

use armlab::signals::{SIGCONT, SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGTSTP};
use pty::{ALT_OFF, ALT_ON, Attach, CURSOR_SHOW, PASTE_OFF, Pty, armlab, find, workdir};

/// The workbench on the default preset, its first frame drawn.
fn started(dir: &std::path::Path, attach: Attach) -> Pty {
    let p = Pty::spawn(&armlab(), ["--fps", "10"], dir, attach);
    p.wait_bytes(0, ALT_ON);
    p.wait_text(0, "armlab");
    p
}

/// Repro 4: SIGTERM, SIGHUP, SIGINT, SIGQUIT each restore the terminal and exit 128 + n.
#[test]
fn each_terminating_signal_restores_the_terminal_and_exits_128_plus_n() {
    for sig in [SIGTERM, SIGHUP, SIGINT, SIGQUIT] {
        let dir = workdir();
        let mut p = started(dir.path(), Attach::Controlling);
        p.kill(sig);
        let st = p.wait_exit();
        assert_eq!(st.code(), Some(128 + sig), "signal {sig}: {st:?}");
        p.assert_restored();
    }
}

/// Repro 4, "under `sh -c` raw mode is left too": the workbench as a shell's child, killed.
#[test]
fn under_a_shell_sigterm_leaves_the_terminal_sane_for_the_shell() {
    let dir = workdir();
    // Not exec'd: the shell waits for it and reports its status.
    let script = "\"$0\" --fps 10; echo \"status=$?\"";
    let mut p = Pty::spawn(
        std::path::Path::new("/bin/sh"),
        ["-c", script, armlab().to_str().unwrap()],
        dir.path(),
        Attach::Controlling,
    );
    p.wait_bytes(0, ALT_ON);
    p.wait_text(0, "armlab");
    let child = child_of(p.pid());
    kill(child, SIGTERM);
    p.wait_text(0, "status=143");
    assert_eq!(p.wait_exit().code(), Some(0));
    p.assert_restored();
}

/// Repro 4: SIGTSTP leaves the alternate screen and raw mode before stopping; SIGCONT enters
/// them again and redraws the whole frame; the workbench then runs on and quits normally.
#[test]
fn sigtstp_gives_the_terminal_back_and_sigcont_takes_it_again_and_redraws() {
    let dir = workdir();
    let mut p = started(dir.path(), Attach::Controlling);
    let before = p.len();
    p.kill(SIGTSTP);
    p.wait_state('T');
    p.wait_bytes(before, ALT_OFF);
    p.wait_bytes(before, CURSOR_SHOW);
    p.wait_bytes(before, PASTE_OFF);
    // While stopped, the shell has its terminal back: canonical mode and echo on.
    p.assert_restored();

    let stopped = p.len();
    p.kill(SIGCONT);
    p.wait_bytes(stopped, ALT_ON);
    // A whole frame again (the screen was cleared): the header's version is redrawn.
    p.wait_text(stopped, "armlab");
    let stty = p.stty();
    assert!(
        stty.split_whitespace().any(|w| w == "-icanon"),
        "raw mode again: {stty}"
    );
    p.send(b"q");
    assert_eq!(p.wait_exit().code(), Some(0));
    p.assert_restored();
}

/// Repro 3: the terminal goes away while SIGHUP is ignored (an SSH drop under `nohup`, or
/// `tmux kill-session` of `sh -c 'trap "" HUP; armlab'`). End of input or an I/O error on the
/// terminal ends the workbench with status 129, without spinning. Run both as the terminal's
/// session (SIGHUP sent, but ignored) and with the terminal as its streams only (no SIGHUP).
#[test]
fn a_lost_terminal_ends_the_workbench_even_with_sighup_ignored() {
    for attach in [Attach::Controlling, Attach::StreamsOnly] {
        let dir = workdir();
        let script = "trap '' HUP; exec \"$0\" --fps 10";
        let mut p = Pty::spawn(
            std::path::Path::new("/bin/sh"),
            ["-c", script, armlab().to_str().unwrap()],
            dir.path(),
            attach,
        );
        p.wait_bytes(0, ALT_ON);
        p.wait_text(0, "armlab");
        let pid = p.pid();
        let ticks0 = pty::cpu_ticks(pid).expect("the workbench runs");
        p.hang_up();
        // Safety net only: it exits at once; a spinning one would never exit.
        let until = Instant::now() + pty::PATIENCE;
        let mut ticks = ticks0;
        let st = loop {
            if let Some(st) = p.child.try_wait().unwrap() {
                break st;
            }
            ticks = pty::cpu_ticks(pid).unwrap_or(ticks);
            assert!(
                Instant::now() < until,
                "still running after the terminal went away"
            );
            std::thread::sleep(Duration::from_millis(20));
        };
        assert_eq!(st.code(), Some(129), "{st:?}");
        // Not spinning: far less than a second of CPU between the hang-up and the exit (a
        // spinning reader burns a tick every 10 ms, all the time).
        assert!(ticks - ticks0 < 100, "{} ticks of CPU", ticks - ticks0);
    }
}

/// Repro 9: `armlab > file` with a terminal at hand refuses (stdout is not a terminal): status
/// 2, nothing written to the file, the terminal untouched.
#[test]
fn stdout_redirected_to_a_file_is_refused() {
    let dir = workdir();
    let out_path = dir.path().join("out.txt");
    let out = std::fs::File::create(&out_path).unwrap();
    let mut p = Pty::spawn_with(
        &armlab(),
        ["--fps", "10"],
        dir.path(),
        Attach::Controlling,
        |c| {
            c.stdout(out);
        },
    );
    assert_eq!(p.wait_exit().code(), Some(2));
    p.wait_text(0, "standard output is not a terminal");
    assert_eq!(std::fs::read(&out_path).unwrap(), b"");
    assert!(
        find(&p.output(), b"\x1b[").is_none(),
        "escape codes written"
    );
    let stty = p.stty();
    assert!(stty.split_whitespace().any(|w| w == "icanon"), "{stty}");
}

/// The pid of the only child of `pid`.
fn child_of(pid: i32) -> i32 {
    let until = Instant::now() + pty::PATIENCE;
    loop {
        let children =
            std::fs::read_to_string(format!("/proc/{pid}/task/{pid}/children")).unwrap_or_default();
        if let Some(c) = children.split_whitespace().next() {
            return c.parse().unwrap();
        }
        assert!(Instant::now() < until, "no child of {pid}");
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn kill(pid: i32, sig: i32) {
    let pid = rustix::process::Pid::from_raw(pid).unwrap();
    let sig = rustix::process::Signal::from_named_raw(sig).unwrap();
    rustix::process::kill_process(pid, sig).unwrap();
}

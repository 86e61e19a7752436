//! Issue 24, item 16: SIGTSTP at once followed by SIGCONT (a `kill -TSTP; kill -CONT` pair, or
//! a job control that resumes at once) must leave the workbench running on its terminal, not
//! stopped for good (1 in 3 before: the CONT came before the stop it was meant to end).

use crate::pty;

use armlab::signals::{SIGCONT, SIGTSTP};
use pty::{ALT_ON, Attach, Pty, armlab, find, workdir};

#[test]
fn sigtstp_then_sigcont_at_once_always_continues_with_the_terminal_entered() {
    let dir = workdir();
    let mut p = Pty::spawn(&armlab(), ["--fps", "10"], dir.path(), Attach::Controlling);
    p.wait_bytes(0, ALT_ON);
    p.wait_text(0, "armlab");
    for round in 0..20 {
        let before = p.len();
        p.kill(SIGTSTP);
        p.kill(SIGCONT);
        // Either it stopped and was continued, or the CONT came first and it never stopped:
        // both enter the terminal again.
        p.wait_bytes(before, ALT_ON);
        let entered = before + find(&p.output()[before..], ALT_ON).unwrap_or(0);
        // And it runs on: frames keep coming (a stopped process writes nothing).
        p.wait_for(entered + ALT_ON.len(), "frames after the pair", |b| {
            b.len() > 64
        });
        assert_ne!(p.state(), 'T', "round {round}: left stopped");
    }
    let stty = p.stty();
    assert!(
        stty.split_whitespace().any(|w| w == "-icanon"),
        "raw mode again: {stty}"
    );
    p.send(b"q");
    assert_eq!(p.wait_exit().code(), Some(0));
    p.assert_restored();
}

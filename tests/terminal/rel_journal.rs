//! Issue 24, the session journal (`--record`) on a real terminal: a session a signal or a lost
//! terminal ends still gets its `end` line, at the step it reached, so the journal replays the
//! steps it ran; a journal that cannot be written makes the workbench exit 2, saying so.

use crate::pty;

use std::path::Path;
use std::process::Command;

use armlab::signals::SIGTERM;
use pty::{ALT_ON, Attach, Pty, armlab, workdir};

/// The number after `label` on the screen (`step 1234/…` → 1234).
fn number_after(screen: &str, label: &str) -> Option<f64> {
    let at = screen.find(label)? + label.len();
    let s: String = screen[at..]
        .chars()
        .take_while(|c| c.is_ascii_digit() || *c == '.')
        .collect();
    s.parse().ok()
}

/// The `k` of the last line of the journal `file`, which must be an `end` line.
fn end_k(file: &Path) -> u64 {
    let text = std::fs::read_to_string(file).unwrap();
    let last = text.lines().last().unwrap();
    let v: serde_json::Value = serde_json::from_str(last).unwrap();
    assert_eq!(v["end"], true, "the last line ends the session: {last}");
    v["k"].as_u64().unwrap()
}

#[test]
fn a_session_ended_by_a_signal_or_a_lost_terminal_ends_its_journal() {
    for how in ["SIGTERM", "hang-up"] {
        let dir = workdir();
        let d = dir.path();
        let mut p = Pty::spawn(
            &armlab(),
            ["tui", "nominal", "--record", "j.jsonl"],
            d,
            Attach::Controlling,
        );
        p.wait_bytes(0, ALT_ON);
        p.wait_screen("some steps run", |s| {
            number_after(s, "step ").is_some_and(|k| k >= 300.0)
        });
        let code = if how == "SIGTERM" {
            p.kill(SIGTERM);
            143
        } else {
            p.hang_up();
            129
        };
        assert_eq!(p.wait_exit().code(), Some(code), "{how}");
        let k = end_k(&d.join("j.jsonl"));
        assert!((300..30_000).contains(&k), "{how}: the end at k = {k}");
        // The replay runs those k steps, not the preset's 30 000.
        std::fs::create_dir(d.join("out")).unwrap();
        let o = Command::new(armlab())
            .current_dir(d)
            .args(["replay", "j.jsonl", "--export", "out"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let meta: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(d.join("out/nominal.meta.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(meta["steps"].as_u64(), Some(k), "{how}");
    }
}

#[test]
fn a_journal_that_cannot_be_written_makes_the_workbench_exit_2() {
    let dir = workdir();
    let d = dir.path();
    // The header's size, from a session quit at once.
    let mut p = Pty::spawn(
        &armlab(),
        ["tui", "nominal", "--record", "h.jsonl"],
        d,
        Attach::Controlling,
    );
    p.wait_bytes(0, ALT_ON);
    p.send(b"q");
    assert_eq!(p.wait_exit().code(), Some(0));
    let header = std::fs::read_to_string(d.join("h.jsonl"))
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .len();
    // A file size limit (512-byte blocks) leaving less than a block after the header, and
    // SIGXFSZ ignored: a write past it fails with EFBIG, as on a full disk.
    let blocks = (header + 1) / 512 + 1;
    let script = format!(
        "ulimit -f {blocks} && trap '' XFSZ && exec {} tui nominal --record j.jsonl",
        armlab().display()
    );
    let mut p = Pty::spawn(
        Path::new("/bin/sh"),
        ["-c", &script],
        d,
        Attach::Controlling,
    );
    p.wait_bytes(0, ALT_ON);
    // Each f is a journal line (fnn.enabled=…); an even count leaves the run as the preset's.
    p.send(&[b'f'; 40]);
    p.wait_screen("the failure said", |s| s.contains("cannot write"));
    p.send(b"q");
    let st = p.wait_exit();
    assert_eq!(st.code(), Some(2));
    let out = String::from_utf8_lossy(&p.output()).into_owned();
    assert!(
        out.contains("error: journal j.jsonl: cannot write"),
        "{out}"
    );
    assert!(
        out.contains("the journal holds the session up to there"),
        "{out}"
    );
    p.assert_restored();
}

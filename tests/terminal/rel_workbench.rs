//! Issue 13, the workbench on a real terminal (tests/support/pty.rs) fed hostile presets, a
//! slow frame rate and export floods: it opens what validates, refuses what is too large
//! without freezing, keeps time at any `--fps`, escapes what it shows, writes one export at a
//! time off the UI thread, and leaves nothing behind when killed during one.

use crate::pty;

use std::path::Path;
use std::time::{Duration, Instant};

use armlab::signals::SIGTERM;
use pty::{ALT_ON, Attach, CURSOR_HIDE, PATIENCE, Pty, armlab, find, preset_with, workdir};

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

/// The number after `label` on the screen (`step 1234/…` → 1234).
fn number_after(screen: &str, label: &str) -> Option<f64> {
    let at = screen.find(label)? + label.len();
    let s: String = screen[at..]
        .chars()
        .take_while(|c| c.is_ascii_digit() || *c == '.')
        .collect();
    s.parse().ok()
}

fn quit(mut p: Pty) {
    p.send(b"q");
    assert_eq!(p.wait_exit().code(), Some(0));
    p.assert_restored();
}

/// Repro 1: presets with dt = duration = 1e-27, 1e-40, 1e-300 s validate (one step); the
/// workbench opens them, from the command line and from the picker, and quits cleanly.
#[test]
fn presets_with_absurdly_small_steps_open() {
    for dt in ["1e-27", "1e-40", "1e-300"] {
        let dir = workdir();
        let text = preset_with("case1-m2-3", &[("dt_s", dt), ("duration_s", dt)]);
        write(&dir.path().join("presets"), "tiny.toml", &text);
        let p = Pty::spawn(
            &armlab(),
            ["tui", "presets/tiny.toml"],
            dir.path(),
            Attach::Controlling,
        );
        p.wait_screen("the finished one-step run", |s| s.contains("step 1/1"));
        quit(p);
        // From the picker: the file is listed first, one up from the built-in default.
        let mut p = Pty::spawn(&armlab(), ["--fps", "10"], dir.path(), Attach::Controlling);
        p.wait_bytes(0, ALT_ON);
        p.wait_text(0, "armlab");
        p.send(b"p");
        p.wait_screen("the picker", |s| s.contains("presets/tiny.toml"));
        p.send(b"k\r");
        p.wait_screen("the tiny preset opened", |s| {
            s.contains("opened presets/tiny.toml") && s.contains("step 1/1")
        });
        quit(p);
    }
}

/// Repro 6: a 50 MB preset in the picker is refused at once with its size, and the workbench
/// goes on (the next key is answered).
#[test]
fn a_huge_preset_in_the_picker_is_refused_with_its_size() {
    let dir = workdir();
    let big = dir.path().join("presets/big.toml");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(50_000_000).unwrap();
    drop(f);
    let mut p = Pty::spawn(&armlab(), ["--fps", "10"], dir.path(), Attach::Controlling);
    p.wait_bytes(0, ALT_ON);
    p.wait_text(0, "armlab");
    p.send(b"p");
    p.wait_screen("the picker", |s| s.contains("presets/big.toml"));
    p.send(b"k\r");
    p.wait_screen("the refusal", |s| {
        s.contains("50000000 bytes is too large for a preset")
    });
    p.send(b"?");
    p.wait_screen("the help", |s| s.contains("this help"));
    // Keys act on the help only: ? closes it, then q quits.
    p.send(b"?");
    p.wait_screen("the help closed", |s| !s.contains("this help"));
    quit(p);
}

/// The simulated time of every whole frame in `out`, in order. ratatui ends each frame by
/// hiding the cursor (after the frame's cells, in the same flush), so the screen at each
/// `CURSOR_HIDE` is a frame drawn whole, never one half-written.
fn frame_times(out: &[u8]) -> Vec<f64> {
    let mut parser = vt100::Parser::new(40, 120, 0);
    let mut times = Vec::new();
    let mut at = 0;
    while let Some(i) = find(&out[at..], CURSOR_HIDE) {
        let end = at + i + CURSOR_HIDE.len();
        parser.process(&out[at..end]);
        at = end;
        if let Some(t) = number_after(&parser.screen().contents(), "│ t ") {
            times.push(t);
        }
    }
    times
}

/// Repro 7: at `--fps 1` simulated time still follows the wall clock at 1×: every tick
/// advances the whole frame it stands for, a second or more (it used to advance 250 ms).
/// Counted, not timed: the loop's rule (`tui::tick_wall`, the step budget's floor of 1000
/// steps) makes each tick at 1× one to two seconds of simulated time whatever the machine's
/// load, so the test reads the frames' simulated times and measures no time of its own.
#[test]
fn at_one_frame_a_second_each_tick_advances_a_whole_second() {
    let dir = workdir();
    let p = Pty::spawn(
        &armlab(),
        ["tui", "nominal", "--fps", "1"],
        dir.path(),
        Attach::Controlling,
    );
    // Five ticks: six frames, each at a later simulated time than the one before.
    let ticks = |times: &[f64]| times.windows(2).filter(|w| w[1] != w[0]).count();
    p.wait_for(0, "five ticks", |b| ticks(&frame_times(b)) >= 5);
    let times = frame_times(&p.output());
    assert_eq!(times[0], 0.0, "the first frame is at t = 0: {times:?}");
    for w in times.windows(2) {
        let d = w[1] - w[0];
        // A frame drawn again without a tick (d = 0), or one tick of 1 to 2 s (1000 to 2000
        // steps of 1 ms, shown to the step).
        assert!(
            d == 0.0 || (1.0 - 1e-9..=2.001 + 1e-9).contains(&d),
            "a tick advanced {d:.3} s: frames at {times:?}"
        );
    }
    let screen = p.screen();
    assert!(screen.contains("1×"), "{screen}");
    quit(p);
}

/// Repro 11: control characters in a preset's name and in a file name are shown escaped in
/// the header, the picker and the status line, and never reach the terminal raw.
#[test]
fn control_characters_are_escaped_in_the_header_picker_and_status_line() {
    let dir = workdir();
    let text = preset_with("case1-m2-3", &[]).replacen(
        "name = \"",
        "name = \"\\u001b]0;PWNED\\u0007\\u001b[2J",
        1,
    );
    assert!(text.contains("PWNED"));
    let file = "x\u{1b}]2;OWNED\u{7}.toml";
    write(&dir.path().join("presets"), file, &text);
    let mut p = Pty::spawn(
        &armlab(),
        ["tui".to_string(), format!("presets/{file}")],
        dir.path(),
        Attach::Controlling,
    );
    p.wait_screen("the escaped name in the header", |s| {
        s.contains("\\u{1b}]0;PWNED\\u{7}\\u{1b}[2J")
    });
    p.send(b"p");
    p.wait_screen("the escaped file name in the picker", |s| {
        s.contains("presets/x\\u{1b}]2;OWNED\\u{7}.toml")
    });
    p.send(b"\r");
    p.wait_screen("the escaped file name on the status line", |s| {
        s.contains("opened presets/x\\u{1b}]2;OWNED\\u{7}.toml")
    });
    let out = p.output();
    for raw in [&b"\x1b]0;PWNED"[..], b"\x1b]2;OWNED", b"\x07"] {
        assert!(
            pty::find(&out, raw).is_none(),
            "{raw:?} reached the terminal"
        );
    }
    quit(p);
}

/// A long run at max speed until its history holds `steps` steps.
fn filled(dir: &Path, steps: f64) -> Pty {
    write(
        &dir.join("presets"),
        "long.toml",
        &preset_with("case1-m2-3", &[("duration_s", "3600.0")]),
    );
    let mut p = Pty::spawn(
        &armlab(),
        ["tui", "presets/long.toml", "--fps", "10"],
        dir,
        Attach::Controlling,
    );
    p.wait_bytes(0, ALT_ON);
    p.wait_text(0, "armlab");
    // Speed to max: eight steps up from 1×.
    p.send(b"++++++++");
    p.wait_screen("the history filled", |s| {
        number_after(s, "step ").is_some_and(|k| k >= steps)
    });
    p
}

fn parts(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|rd| {
            rd.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.ends_with(".part"))
                .collect()
        })
        .unwrap_or_default()
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// Waits until an export's part files are in `exports`.
fn wait_parts(exports: &Path) {
    let until = Instant::now() + PATIENCE;
    while parts(exports).is_empty() {
        assert!(
            Instant::now() < until,
            "no export started: {:?}",
            files(exports)
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Repro 13: `e` exports on a worker thread: while it writes, the UI answers keys, further
/// `e`s are ignored and said to be, and one export's files result.
#[test]
fn export_runs_off_the_ui_thread_and_a_second_e_is_ignored() {
    let dir = workdir();
    let mut p = filled(dir.path(), 250_000.0);
    let exports = dir.path().join("exports");
    p.send(b" e");
    wait_parts(&exports);
    p.send(&[b'e'; 19]);
    p.send(b"?");
    // The UI answers (the help opens) and refuses the other e's while the export is written.
    p.wait_screen("the help and the refusal while exporting", |s| {
        s.contains("this help") && s.contains("an export is still being written: e ignored")
    });
    p.send(b"?");
    p.wait_screen("the export done", |s| s.contains("exported "));
    assert_eq!(
        files(&exports),
        [
            "long-computed_torque.csv",
            "long-fuzzy_fnn.csv",
            "long.meta.json"
        ],
        "exactly one export"
    );
    quit(p);
}

/// Repro 2, the workbench's `e`: SIGTERM while it writes removes its part files, restores the
/// terminal and exits 143.
#[test]
fn sigterm_during_an_export_leaves_nothing() {
    let dir = workdir();
    let mut p = filled(dir.path(), 150_000.0);
    let exports = dir.path().join("exports");
    p.send(b"e");
    wait_parts(&exports);
    p.kill(SIGTERM);
    assert_eq!(p.wait_exit().code(), Some(143));
    assert!(files(&exports).is_empty(), "{:?}", files(&exports));
    p.assert_restored();
}

/// Quitting while an export is written abandons it: exit 0, nothing left in `exports/`.
#[test]
fn quitting_during_an_export_leaves_nothing() {
    let dir = workdir();
    let mut p = filled(dir.path(), 150_000.0);
    let exports = dir.path().join("exports");
    p.send(b"e");
    wait_parts(&exports);
    p.send(b"q");
    assert_eq!(p.wait_exit().code(), Some(0));
    assert!(files(&exports).is_empty(), "{:?}", files(&exports));
    p.assert_restored();
}

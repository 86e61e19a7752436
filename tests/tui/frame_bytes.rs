//! Output sized for SSH: the bytes one steady-state animated frame writes through a crossterm
//! backend, at 120×40 and 80×24, in every colour mode. Deterministic (simulated time drives
//! every frame), so the bound is held here rather than in a timed test.
//! `cargo test --test tui frame_bytes -- --nocapture` prints the figures.

use crate::frames;

use armlab::app::Action;
use armlab::ui::theme::ColorMode;

const LIMIT: usize = 6 * 1024;

/// Every colour mode a terminal can be in.
const MODES: [ColorMode; 4] = [
    ColorMode::TrueColor,
    ColorMode::Indexed256,
    ColorMode::Ansi16,
    ColorMode::Mono,
];

#[test]
fn a_steady_frame_writes_at_most_6_kb() {
    for (w, h) in [(120, 40), (80, 24)] {
        for mode in MODES {
            let (mean, worst) = frames::steady_bytes(mode, w, h, 90);
            println!("{w}x{h} {mode:?}: {mean:.0} B/frame mean, {worst} B worst over 90 frames");
            assert!(worst <= LIMIT, "{w}x{h} {mode:?}: a frame wrote {worst} B");
            // Something is animated: frames are not empty.
            assert!(mean > 0.0);
        }
    }
}

#[test]
fn the_byte_count_is_deterministic() {
    let a = frames::steady_bytes(ColorMode::TrueColor, 120, 40, 30);
    let b = frames::steady_bytes(ColorMode::TrueColor, 120, 40, 30);
    assert_eq!(a, b);
}

/// Bytes of `n` steady frames with the arm in focus (its tab at 80×24, the fuzzy column at
/// 120×40): (mean, worst).
fn arm_bytes(mode: ColorMode, w: u16, h: u16, n: usize) -> (f64, usize) {
    let mut rig = frames::Rig::new(mode, w, h, 12.0);
    rig.app.view.focus = armlab::app::Panel::Arm;
    rig.frame();
    let (mut total, mut worst) = (0, 0);
    for _ in 0..n {
        let b = rig.frame();
        total += b;
        worst = worst.max(b);
    }
    (total as f64 / n as f64, worst)
}

#[test]
fn a_steady_frame_of_the_arm_writes_at_most_6_kb() {
    for (w, h) in [(120, 40), (80, 24)] {
        for mode in MODES {
            let (mean, worst) = arm_bytes(mode, w, h, 90);
            println!(
                "arm {w}x{h} {mode:?}: {mean:.0} B/frame mean, {worst} B worst over 90 frames"
            );
            assert!(
                worst <= LIMIT,
                "arm {w}x{h} {mode:?}: a frame wrote {worst} B"
            );
            assert!(mean > 0.0, "the arm moves: frames are not empty");
        }
    }
    assert_eq!(
        arm_bytes(ColorMode::TrueColor, 80, 24, 30),
        arm_bytes(ColorMode::TrueColor, 80, 24, 30)
    );
}

#[test]
fn with_a_reference_pinned_a_steady_frame_still_writes_at_most_6_kb() {
    // The preset's run pinned at 12 s, and the cursor on there as well: both drawn every frame.
    let pin = [Action::PinReference { preset: true }];
    let both = [Action::PinReference { preset: true }, Action::ToggleCursor];
    for (w, h) in [(120, 40), (80, 24)] {
        for mode in [ColorMode::TrueColor, ColorMode::Ansi16, ColorMode::Mono] {
            for (what, first) in [("reference", &pin[..]), ("reference + cursor", &both[..])] {
                let (mean, worst) = frames::steady_bytes_with(mode, w, h, 90, first);
                println!("{w}x{h} {mode:?} {what}: {mean:.0} B/frame mean, {worst} B worst");
                assert!(
                    worst <= LIMIT,
                    "{w}x{h} {mode:?} {what}: a frame wrote {worst} B"
                );
                assert!(mean > 0.0);
            }
        }
    }
}

#[test]
fn paused_with_a_reference_and_a_cursor_nothing_more_is_sent() {
    // A paused frame with nothing changed writes no cell: only the terminal's bookkeeping
    // (the cursor hidden and put back), the same bytes as a paused frame without them.
    let paused = |first: &[Action]| {
        let mut rig = frames::Rig::with(ColorMode::TrueColor, 120, 40, 12.0, first);
        armlab::app::update(&mut rig.app, Action::TogglePause);
        rig.frame();
        (0..5).map(|_| rig.frame()).collect::<Vec<_>>()
    };
    let base = paused(&[]);
    let both = paused(&[Action::PinReference { preset: true }, Action::ToggleCursor]);
    println!("paused frames: {base:?} B without, {both:?} B with a reference and a cursor");
    assert!(base.iter().all(|&b| b == base[0] && b < 64), "{base:?}");
    assert_eq!(both, base);
}

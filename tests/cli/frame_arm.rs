//! `armlab frame --focus arm`: the arm panel through the binary, at the plant's lengths as
//! `--set` gives them, at the edges (lengths 1e-3 and 1e3, a diverged run), at every size.

use crate::bin::frame;

#[test]
fn the_arm_tab_draws_the_lengths_it_is_given() {
    for (r1, r2) in [("1e-3", "1e3"), ("1e3", "1e-3")] {
        for size in ["60x20", "80x24", "120x40", "200x50"] {
            let f = frame(&[
                "case1-m2-3",
                "--at",
                "2",
                "--size",
                size,
                "--focus",
                "arm",
                "--set",
                &format!("plant.r1={r1}"),
                "--set",
                &format!("plant.r2={r2}"),
            ]);
            let (a, b) = (r1.replace("1e-3", "0.001"), r2.replace("1e-3", "0.001"));
            let (a, b) = (a.replace("1e3", "1000"), b.replace("1e3", "1000"));
            let title = format!("Arm · r1 {a} m, r2 {b} m");
            assert!(f.contains(&title), "{size} {title}:\n{f}");
            let (w, h) = size.split_once('x').unwrap();
            let lines: Vec<&str> = f.lines().collect();
            assert_eq!(lines.len(), h.parse::<usize>().unwrap(), "{size}:\n{f}");
            assert!(
                lines
                    .iter()
                    .all(|l| unicode_width::UnicodeWidthStr::width(*l) <= w.parse().unwrap()),
                "{size}:\n{f}"
            );
        }
    }
}

#[test]
fn a_diverged_arm_is_drawn_stopped_not_as_nan() {
    let f = frame(&[
        "diverge-demo",
        "--at",
        "30",
        "--size",
        "80x24",
        "--focus",
        "arm",
    ]);
    assert!(f.contains("✗ stopped"), "{f}");
    assert!(!f.contains("NaN") && !f.contains("inf"), "{f}");
    // Computed torque ran the whole case: its arm is there, its tip glyph drawn.
    assert!(f.contains('■'), "{f}");
}

/// Angles far past a turn (the arm wound ±10⁶ rad from the start): the links are drawn where
/// the angles put them, the readouts say the angles in full, and no line runs past the frame.
#[test]
fn an_arm_wound_a_million_radians_is_drawn_and_read_out() {
    for size in ["60x20", "80x24", "120x40"] {
        let f = frame(&[
            "case1-m2-3",
            "--size",
            size,
            "--focus",
            "arm",
            "--set",
            "initial.q_rad=[1e6,-1e6]",
        ]);
        assert!(!f.contains("NaN") && !f.contains("inf"), "{size}:\n{f}");
        // The shoulder's glyph, and both controllers' tips.
        assert!(
            f.contains('◎') && f.contains('●') && f.contains('■'),
            "{size}:\n{f}"
        );
        let (w, h) = size.split_once('x').unwrap();
        let lines: Vec<&str> = f.lines().collect();
        assert_eq!(lines.len(), h.parse::<usize>().unwrap(), "{size}:\n{f}");
        assert!(
            lines
                .iter()
                .all(|l| unicode_width::UnicodeWidthStr::width(*l) <= w.parse().unwrap()),
            "{size}:\n{f}"
        );
        // Where the readouts stand beside the drawing (80×24's wide, low panel).
        if size == "80x24" {
            assert!(f.contains("q 1.00e6 -1.00e6 rad"), "{size}:\n{f}");
        }
    }
}

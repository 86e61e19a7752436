//! Every readout shows the value now, the last step taken, not the last sample the plots keep
//! (every 10 ms): panels that show the same quantity agree on one screen. And what a panel says
//! after a divergence is what happened (no raw NaN, no "learning", no number cut mid-way).

use crate::bin::frame;

/// The number right after `key` in the first line holding it.
fn number_after(text: &str, key: &str) -> f64 {
    let at = text
        .find(key)
        .unwrap_or_else(|| panic!("no {key:?} in\n{text}"))
        + key.len();
    let rest = text[at..].trim_start();
    let end = rest
        .find(|c: char| !(c.is_ascii_digit() || "+-.e".contains(c)))
        .unwrap_or(rest.len());
    rest[..end]
        .parse()
        .unwrap_or_else(|_| panic!("{key:?}: {:?}", &rest[..end]))
}

#[test]
fn the_torque_readout_is_the_torque_the_rules_panel_sums_to() {
    // t = 1 s, fuzzy + FNN unclamped: its applied torque is τf of this step.
    let f = frame(&["case1-m2-3", "--at", "1", "--focus", "rules"]);
    let (tau, tau_f) = (number_after(&f, "FF τ"), number_after(&f, "τf applied"));
    assert!(
        (tau - tau_f).abs() <= 0.05 + 1e-9,
        "FF τ {tau} vs τf applied {tau_f}"
    );
}

#[test]
fn the_learning_signal_readouts_agree() {
    let f = frame(&[
        "nominal", "--at", "0.05", "--size", "80x24", "--focus", "fnn",
    ]);
    let l = number_after(&f, "|L|");
    let log_l = number_after(&f, "log|L|");
    assert!(
        (l.log10() - log_l).abs() <= 0.006,
        "|L| {l} vs log|L| {log_l}"
    );
}

#[test]
fn after_a_divergence_the_panels_say_so() {
    let f = frame(&["diverge-demo", "--at", "30", "--size", "120x40"]);
    assert!(!f.contains("NaN"), "{f}");
    assert!(f.contains("log|L| n/a"), "{f}");
    assert!(f.contains("FNN j1") && f.contains(" diverged "), "{f}");
    assert!(!f.contains("learning"), "{f}");
    assert!(f.contains("±1.0e9 N·m · ✂ clamped"), "{f}");
    assert!(f.contains("no paper values for this preset"), "{f}");
    // The banner at 60×20 is cut between words: the speed keeps its exponent.
    let small = frame(&["diverge-demo", "--at", "1", "--size", "60x20"]);
    let banner = small.lines().find(|l| l.contains("DIVERGED")).unwrap();
    assert!(banner.contains("1.026e4 rad/s"), "{banner}");
}

#[test]
fn no_wording_is_cut_at_the_border() {
    for size in ["120x40", "160x45"] {
        let f = frame(&["case1-m2-3", "--at", "1", "--size", size, "--focus", "fnn"]);
        let line = f.lines().find(|l| l.contains("RMS e per")).unwrap();
        assert!(
            line.contains("from period 2") || line.contains("from the second period"),
            "{size}: {line}"
        );
    }
    // Two controllers without the CT/FF pair: the title's parts stay apart.
    let f = frame(&[
        "case1-m2-3",
        "--at",
        "20",
        "--set",
        "lab.controllers=computed_torque,pid",
    ]);
    assert!(!f.contains("scalest"), "{f}");
    assert!(f.contains("own scales t 10.0–20.0 s"), "{f}");
}

/// A panel the run does not have (no FNN panel without fuzzy + FNN) is refused, naming the ones
/// it has, rather than drawing another panel twice or nothing.
#[test]
fn a_focus_on_a_panel_the_run_lacks_is_refused() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_armlab"))
        .args(["frame", "case1-m2-3", "--at", "20", "--focus", "fnn"])
        .args(["--set", "lab.controllers=computed_torque,pid"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(out.stdout.is_empty());
    assert!(
        err.contains("--focus fnn") && err.contains("panels: errors, metrics, tuning"),
        "{err}"
    );
}

/// The tuning list says how many keys are out of sight, and its footer names what ←/→ do there.
#[test]
fn the_tuning_list_counts_what_it_hides_and_its_footer_matches_its_title() {
    let f = frame(&[
        "case1-m2-3",
        "--at",
        "20",
        "--size",
        "80x24",
        "--focus",
        "tuning",
    ]);
    assert!(f.contains("↓ 8 more keys"), "{f}");
    let footer = f.lines().last().unwrap();
    assert!(
        footer.contains("← −10%") && footer.contains("→ +10%"),
        "{footer}"
    );
    assert!(footer.contains("u preset value"), "{footer}");
}

/// After fuzzy + FNN diverged, the rule panel says so; with fuzzy still running it shows
/// fuzzy's rules instead.
#[test]
fn the_rule_panel_after_a_divergence() {
    let f = frame(&["diverge-demo", "--at", "30", "--focus", "rules"]);
    assert!(
        f.contains("rules: fuzzy + FNN diverged at t = 0.001 s"),
        "{f}"
    );
    let f = frame(&[
        "case1-m2-3",
        "--at",
        "20",
        "--size",
        "80x24",
        "--focus",
        "rules",
        "--set",
        "lab.controllers=fuzzy_fnn,computed_torque,fuzzy,pid",
        "--set",
        "fuzzy.gu=1e6",
        "--set",
        "plant.tau_max=1e7",
    ]);
    assert!(f.contains("✗ FF diverged"), "{f}");
    assert!(f.contains("Rules · joint 1 · fuzzy ·"), "{f}");
    assert!(f.contains("of 49 fired"), "{f}");
}

#[test]
fn a_reference_run_is_drawn_beside_the_frame() {
    let f = frame(&[
        "case1-m2-3",
        "--at",
        "30",
        "--reference",
        "case1-m2-3",
        "--reference-set",
        "plant.m2=6",
    ]);
    assert!(f.contains("Measures so far live · ref · Δ %"), "{f}");
    assert!(
        f.contains("ref: case1-m2-3 with plant.m2=6 at t = 30.0 s"),
        "{f}"
    );
    assert_eq!(f.matches("• ref").count(), 4, "{f}");
    // Through the library: the same frame as the workbench's with that reference pinned.
    let loaded = armlab::preset::load_with(
        "case1-m2-3",
        &armlab::preset::parse_overrides(&["plant.m2=6".to_string()]).unwrap(),
    )
    .unwrap();
    let r = armlab::app::reference::ReferenceRun::run(
        "case1-m2-3 with plant.m2=6 at t = 30.0 s".into(),
        loaded.scenario,
        30.0,
    );
    let live = armlab::preset::load_with("case1-m2-3", &[]).unwrap();
    let view = armlab::cli::FrameView {
        w: 120,
        h: 40,
        color: armlab::cli::ColorArg::None,
        focus: armlab::cli::PanelArg::Errors,
        joint: 0,
    };
    assert_eq!(
        armlab::cli::render_frame_with(&live, 30.0, view, Some(r)),
        f
    );
}

#[test]
fn a_bad_reference_is_named_with_its_flag() {
    let run = |args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_armlab"))
            .arg("frame")
            .args(args)
            .output()
            .unwrap();
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let (code, err) = run(&["case1-m2-3", "--reference", "no-such-preset"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("--reference no-such-preset"), "{err}");
    let (code, err) = run(&[
        "case1-m2-3",
        "--reference",
        "case1-m2-3",
        "--reference-set",
        "plant.m2=abc",
    ]);
    assert_eq!(code, Some(2));
    assert!(err.contains("--reference-set plant.m2=abc"), "{err}");
    let (code, err) = run(&["case1-m2-3", "--reference-set", "plant.m2=6"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--reference"), "{err}");
}

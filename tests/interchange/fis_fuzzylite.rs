//! `armlab::fis` checked against the real fuzzylite (the Debian package `fuzzylite`, v6.0).
//!
//! Each system is written with `to_fll` and `to_fis`, and fuzzylite evaluates both files on a
//! 41×41 grid over the input ranges, on points outside the ranges (just outside, half a range
//! out, three ranges out, a thousand ranges out, ±inf) and on random points:
//!
//! ```text
//! fuzzylite -i FILE -if fll|fis -of fld -d POINTS -decimals 40 -dheader false -dinputs true -o OUT
//! ```
//!
//! `-decimals 40`: fuzzylite prints fixed-point (std::fixed) with 3 decimals by default, which
//! would lose everything below 1e-3; 40 decimals keep ≥ 17 significant digits for any value
//! above 1e-23 (the inputs, echoed with `-dinputs`, are checked to read back exactly). The
//! command exits 0 even on errors and prints them (and rules it failed to load) on stdout, so the
//! test demands empty stdout/stderr and one output line per point.
//!
//! Out-of-range inputs: the files say `lock-range: false` (the FIS format has no such key and
//! fuzzylite's FIS importer leaves it false), so fuzzylite evaluates the shapes beyond the range
//! as `SugenoSystem::eval` does; the builders' outer labels are shoulders with infinite outer
//! vertices, so beyond the range they stay at 1, which is exactly armlab's clamp to [−1, 1].
//! (`lock-range: true` would clamp the inputs instead; the parsers refuse it, so nothing depends
//! on it.)
//!
//! fuzzylite compares with a tolerance of 1e-6 (`fuzzylite::macheps`): an input within 1e-6 of a
//! vertex counts as on it, and a rule fires only if its degree exceeds 1e-6 (`Op::isGt`). `eval`
//! compares exactly. So every point is checked against a transcription of fuzzylite 6.0's
//! arithmetic (`fl_eval` below) to 1e-9, and at the points where that tolerance cannot matter
//! ("clean": no input within 1e-6 of a vertex unless on it, no rule degree in (0, 1e-6]),
//! fuzzylite must equal `SugenoSystem::eval` and armlab's own `FuzzyParams::eval` /
//! `Fnn::forward` to 1e-9 relative. The floor near zero is 1e-5 of the output scale (max |z| for a
//! weighted average, Σ|z| for a weighted sum). Where no rule fires at all (an FNN far outside its
//! range, every degree 0) fuzzylite and `eval` give NaN (fuzzylite's `default: nan`) and armlab's
//! forward pass 0. A NaN input is left out of the `eval` comparison: fuzzylite's `Op::min`
//! ignores a NaN operand, so under minimum AND it evaluates the other input alone, where `eval`
//! returns NaN. The numbers of points and the worst differences are printed
//! (`cargo test --test interchange fis_fuzzylite -- --nocapture`).
//!
//! When the `fuzzylite` command is missing: with `CI=true` in the environment every test fails
//! loudly; otherwise each prints a notice on stderr and returns (passes) without checking.

use crate::fuzzylite;

use armlab::fis::{Conjunction, FisError, Membership, parse_fis, parse_fll};
use armlab::preset;
use armlab::sim::Lab;
use armlab::sim::fnn::{Fnn, Gradients};
use armlab::sim::fuzzy::FuzzyParams;
use fuzzylite::{TOL, check, fl_eval, fuzzylite, fuzzylite_present, rel, scale};

fn scenario(stem: &str) -> armlab::sim::Scenario {
    preset::parse(preset::builtin(stem).unwrap()).unwrap()
}

/// The FNNs of a preset after its full run. The lab's field layout may be renamed by the lead:
/// this is the one place that reaches into it.
fn trained_fnns(stem: &str) -> [Fnn; 2] {
    let mut lab = Lab::new(scenario(stem));
    lab.run_to_end(|_| {});
    lab.controller::<armlab::sim::controller::fuzzy_fnn::FuzzyFnn>(
        armlab::sim::ControllerKind::FuzzyFnn,
    )
    .expect("fuzzy + FNN runs")
    .fnn()
    .clone()
}

#[test]
fn fuzzy_controllers_of_the_presets_match_fuzzylite() {
    if !fuzzylite_present() {
        return;
    }
    let mut seen: Vec<FuzzyParams> = Vec::new();
    for (stem, _) in preset::BUILTIN {
        let p = scenario(stem).ctl.fuzzy;
        if seen.contains(&p) {
            continue;
        }
        seen.push(p.clone());
        let sys = p.system().unwrap();
        let own = move |em: f64, dem: f64| p.eval(em, dem);
        let rep = check(&format!("fuzzy {stem}"), &sys, Some(&own));
        // The grid and the outside points are clean by construction (41 points put no input
        // within 1e-6 of a vertex and no degree below 1e-6); only random points may not be.
        assert!(rep.clean >= rep.points - 1000, "{rep:?}");
    }
    assert!(seen.iter().any(|p| *p == scenario("case1-m2-3").ctl.fuzzy));
    // Other label counts.
    for labels in [3, 5, 9] {
        let p = FuzzyParams::table(12.0, 0.8, 50.0, labels);
        let sys = p.system().unwrap();
        let own = move |em: f64, dem: f64| p.eval(em, dem);
        check(&format!("fuzzy labels={labels}"), &sys, Some(&own));
    }
}

#[test]
fn fnns_fresh_and_trained_match_fuzzylite() {
    if !fuzzylite_present() {
        return;
    }
    let scn = scenario("case1-m2-3");
    let mut nets = vec![("fnn fresh case1-m2-3".to_string(), Fnn::new(&scn.ctl.fnn))];
    // Fresh networks start with zero weights (an all-zero output); one with weight0 = 0.01 shows
    // the initial memberships in the output.
    let mut p = scn.ctl.fnn;
    p.weight0 = 0.01;
    nets.push(("fnn fresh case1-m2-3 weight0=0.01".into(), Fnn::new(&p)));
    let [j1, j2] = trained_fnns("case1-m2-3");
    nets.push(("fnn trained case1-m2-3 j1".into(), j1));
    nets.push(("fnn trained case1-m2-3 j2".into(), j2));
    let [j1, _] = trained_fnns("case2-b100");
    nets.push(("fnn trained case2-b100 j1".into(), j1));
    for (what, f) in nets {
        let sys = f.system().unwrap();
        let net = f.clone();
        let own = move |em: f64, dem: f64| net.forward(em, dem, &mut Gradients::default());
        let rep = check(&what, &sys, Some(&own));
        assert!(
            rep.clean * 2 >= rep.points,
            "{what}: too few clean points: {rep:?}"
        );
        // A trained network has moved: its file is not the fresh one.
        if what.contains("trained") {
            let fresh = Fnn::new(&scn.ctl.fnn).system().unwrap();
            assert_ne!(sys, fresh);
            assert!(f.w[..f.p * f.p].iter().any(|w| *w != 0.0));
        }
    }
}

#[test]
fn hand_written_fixture_with_degenerate_shapes_matches_fuzzylite() {
    if !fuzzylite_present() {
        return;
    }
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fis_fixtures/shapes.fll");
    let text = std::fs::read_to_string(path).unwrap();
    let sys = parse_fll(&text).unwrap();
    assert_eq!(sys.conjunction(), Conjunction::Minimum);
    // Every vertex of x against every vertex of y, exactly: the degenerate cases live there.
    let verts = |k: usize| -> Vec<f64> {
        let mut v: Vec<f64> = sys.inputs()[k]
            .terms
            .iter()
            .flat_map(|t| match t.membership {
                Membership::Triangle(a, b, c) => vec![a, b, c],
                Membership::Trapezoid(a, b, c, d) => vec![a, b, c, d],
                Membership::Gaussian { mean, sd } => vec![mean, mean + sd],
            })
            .filter(|v| v.is_finite())
            .collect();
        v.extend([-5.0, 5.0]);
        v
    };
    let mut pts = Vec::new();
    for &a in &verts(0) {
        for &b in &verts(1) {
            pts.push((a, b));
        }
    }
    // The file as written by hand, read by fuzzylite itself.
    let direct = fuzzylite(&text, "fll", &pts);
    let s = scale(&sys);
    for (k, &(x0, x1)) in pts.iter().enumerate() {
        let ev = sys.eval(x0, x1);
        let (want, clean) = fl_eval(&sys, x0, x1);
        assert!(rel(direct[k], want, s) <= TOL, "({x0}, {x1})");
        if clean {
            assert!(
                rel(direct[k], ev, s) <= TOL,
                "({x0}, {x1}): fuzzylite {} vs eval {ev}",
                direct[k]
            );
        }
    }
    // And through armlab's writers.
    let rep = check("fixture shapes.fll", &sys, None);
    assert!(rep.clean * 2 >= rep.points, "{rep:?}");
}

#[test]
fn files_that_fuzzylite_reads_differently_are_refused() {
    // fuzzylite silently skips rules it cannot load and reads a .fis Type it ignores; the
    // parsers refuse such files instead, so what they accept is what fuzzylite evaluates.
    if !fuzzylite_present() {
        return;
    }
    let sys = scenario("case1-m2-3").ctl.fuzzy.system().unwrap();
    let fll = sys.to_fll(&[]);
    let broken = fll.replacen("then tau_f is NB", "then tau_f is XX", 1);
    let e: FisError = parse_fll(&broken).unwrap_err();
    assert!(e.message.contains("no term 'XX'"), "{e}");
    let fis = sys.to_fis(&[]).replace("Type='sugeno'", "Type='mamdani'");
    assert!(parse_fis(&fis).unwrap_err().message.contains("Mamdani"));
    // fuzzylite itself accepts the mamdani-typed file and evaluates it as before (it ignores Type).
    let pts = [(0.001, 0.02), (-0.01, 0.1)];
    let a = fuzzylite(&fis, "fis", &pts);
    for (k, &(x0, x1)) in pts.iter().enumerate() {
        assert!(rel(a[k], sys.eval(x0, x1), scale(&sys)) <= TOL);
    }
}

/// Numbers fuzzylite does not read (other spellings of infinity, an overflowing `1e400`) are
/// refused by armlab's parsers too, in both formats, rather than read as infinity: fuzzylite
/// evaluates nothing from such a file.
#[test]
fn numbers_fuzzylite_refuses_are_refused() {
    if !fuzzylite_present() {
        return;
    }
    let sys = scenario("case1-m2-3").ctl.fuzzy.system().unwrap();
    let (fll, fis) = (sys.to_fll(&[]), sys.to_fis(&[]));
    let evaluates = |text: &str, format: &str| {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join(format!("e.{format}"));
        std::fs::write(&file, text).unwrap();
        let pts = dir.path().join("p.fld");
        std::fs::write(&pts, "0.001 0.01\n").unwrap();
        let out = std::process::Command::new("fuzzylite")
            .arg("-i")
            .arg(&file)
            .args(["-if", format, "-of", "fld", "-dheader", "false", "-d"])
            .arg(&pts)
            .output()
            .unwrap();
        let said = String::from_utf8_lossy(&out.stdout);
        // A line of three numbers: em, dem and the output (errors are printed as text).
        said.lines().any(|l| {
            let v: Vec<&str> = l.split_whitespace().collect();
            v.len() == 3 && v.iter().all(|t| t.parse::<f64>().is_ok())
        })
    };
    // The exported forms themselves evaluate.
    assert!(evaluates(&fll, "fll") && evaluates(&fis, "fis"));
    for bad in ["Inf", "+inf", "INF", "infinity", "1e400", "-1e400"] {
        let f = fll.replacen("Trapezoid -inf -inf", &format!("Trapezoid {bad} -inf"), 1);
        let m = fis.replacen("[-inf -inf", &format!("[{bad} -inf"), 1);
        assert!(f != fll && m != fis, "{bad}: not substituted");
        for (text, format) in [(&f, "fll"), (&m, "fis")] {
            assert!(
                !evaluates(text, format),
                "fuzzylite read {bad} in .{format}"
            );
            let parsed = if format == "fll" {
                parse_fll(text)
            } else {
                parse_fis(text)
            };
            let e = parsed.expect_err(bad);
            assert!(e.message.contains("bad number"), "{bad} .{format}: {e}");
        }
    }
}

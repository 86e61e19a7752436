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
//! (`cargo test --test fis_fuzzylite -- --nocapture`).
//!
//! When the `fuzzylite` command is missing: with `CI=true` in the environment every test fails
//! loudly; otherwise each prints a notice on stderr and returns (passes) without checking.

use std::io::Write as _;
use std::path::Path;
use std::process::Command;

use armlab::fis::{
    Conjunction, Defuzzifier, FisError, Membership, SugenoSystem, parse_fis, parse_fll,
};
use armlab::preset;
use armlab::sim::Lab;
use armlab::sim::fnn::{Fnn, Gradients};
use armlab::sim::fuzzy::FuzzyParams;

/// True when fuzzylite can be run. Missing: panics under `CI=true`, else prints a notice.
fn fuzzylite_present() -> bool {
    match Command::new("fuzzylite").arg("--help").output() {
        Ok(o) if o.status.success() => true,
        other => {
            let why = match other {
                Ok(o) => format!("`fuzzylite --help` exited with {}", o.status),
                Err(e) => format!("`fuzzylite` could not be run: {e}"),
            };
            if std::env::var("CI").as_deref() == Ok("true") {
                panic!("{why}; CI=true requires it (apt-get install -y fuzzylite)");
            }
            // Straight to stderr, not eprintln!: the test harness hides what a passing test
            // prints, and this notice must be seen.
            let _ = writeln!(
                std::io::stderr(),
                "NOTICE: {why}: the comparison with fuzzylite is SKIPPED \
                 (apt-get install -y fuzzylite to run it; under CI=true this fails)"
            );
            false
        }
    }
}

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

/// SplitMix64.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        lo + (hi - lo) * ((z >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// Per input: 41 points over the range, then points outside it; all pairs, then ±inf, NaN and
/// random points over three ranges around the centre.
fn points(sys: &SugenoSystem, seed: u64) -> Vec<(f64, f64)> {
    let coords = |k: usize| -> Vec<f64> {
        let [lo, hi] = sys.inputs()[k].range;
        let w = hi - lo;
        let mut v: Vec<f64> = (0..41).map(|i| lo + w * i as f64 / 40.0).collect();
        for f in [0.01, 0.5, 3.0, 1e3] {
            v.push(lo - f * w);
            v.push(hi + f * w);
        }
        v
    };
    let (c0, c1) = (coords(0), coords(1));
    let mut pts = Vec::new();
    for &a in &c0 {
        for &b in &c1 {
            pts.push((a, b));
        }
    }
    let (inf, mid0, mid1) = (
        f64::INFINITY,
        0.5 * (c0[0] + c0[40]),
        0.5 * (c1[0] + c1[40]),
    );
    pts.extend([
        (inf, mid1),
        (-inf, mid1),
        (mid0, inf),
        (mid0, -inf),
        (inf, -inf),
        (f64::NAN, mid1),
        (mid0, f64::NAN),
    ]);
    let mut rng = Rng(seed);
    let [lo0, hi0] = sys.inputs()[0].range;
    let [lo1, hi1] = sys.inputs()[1].range;
    for _ in 0..1000 {
        pts.push((
            rng.uniform(2.0 * lo0 - hi0, 2.0 * hi0 - lo0),
            rng.uniform(2.0 * lo1 - hi1, 2.0 * hi1 - lo1),
        ));
    }
    pts
}

/// Runs fuzzylite on `engine` (in `format`) at `pts`; returns its outputs in order.
fn fuzzylite(engine: &str, format: &str, pts: &[(f64, f64)]) -> Vec<f64> {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join(format!("engine.{format}"));
    std::fs::write(&file, engine).unwrap();
    let data = dir.path().join("points.fld");
    let mut fld = String::new();
    for &(a, b) in pts {
        fld.push_str(&format!("{a:?} {b:?}\n"));
    }
    // fuzzylite reads "NaN" as a failed conversion: it writes nan itself.
    let fld = fld.replace("NaN", "nan");
    std::fs::write(&data, fld).unwrap();
    let out = dir.path().join("out.fld");
    let arg = |p: &Path| p.to_str().unwrap().to_string();
    let res = Command::new("fuzzylite")
        .args([
            "-i",
            &arg(&file),
            "-if",
            format,
            "-of",
            "fld",
            "-d",
            &arg(&data),
        ])
        .args(["-decimals", "40", "-dheader", "false", "-dinputs", "true"])
        .args(["-o", &arg(&out)])
        .output()
        .unwrap();
    let said = format!(
        "{}{}",
        String::from_utf8_lossy(&res.stdout),
        String::from_utf8_lossy(&res.stderr)
    );
    assert!(
        res.status.success() && said.trim().is_empty(),
        "fuzzylite ({format}) said: {said}\n--- file ---\n{engine}"
    );
    let text = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), pts.len(), "fuzzylite ({format}) output lines");
    lines
        .iter()
        .zip(pts)
        .map(|(l, &(a, b))| {
            let v: Vec<f64> = l
                .split_whitespace()
                .map(|t| {
                    t.parse()
                        .unwrap_or_else(|_| panic!("fuzzylite wrote {t:?}"))
                })
                .collect();
            assert_eq!(v.len(), 3, "{l}");
            let same = |x: f64, y: f64| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan());
            assert!(
                same(v[0], a) && same(v[1], b),
                "fuzzylite read ({}, {}) for ({a:?}, {b:?})",
                v[0],
                v[1]
            );
            v[2]
        })
        .collect()
}

// fuzzylite 6.0's arithmetic, transcribed from its sources (fl/Operation.h, term/Triangle.cpp,
// term/Trapezoid.cpp, term/Gaussian.cpp, rule/Rule.cpp, defuzzifier/Weighted*.cpp): comparisons
// within MACHEPS are equalities, rules fire when their degree isGt 0, no fired rule gives the
// default (nan).
const MACHEPS: f64 = 1e-6;

fn is_eq(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() < MACHEPS || (a.is_nan() && b.is_nan())
}
fn is_lt(a: f64, b: f64) -> bool {
    !is_eq(a, b) && a < b
}
fn is_gt(a: f64, b: f64) -> bool {
    !is_eq(a, b) && a > b
}
fn is_le(a: f64, b: f64) -> bool {
    is_eq(a, b) || a < b
}

fn fl_membership(m: &Membership, x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    let inf = f64::INFINITY;
    match *m {
        Membership::Triangle(a, b, c) => {
            if is_lt(x, a) || is_gt(x, c) {
                0.0
            } else if is_eq(x, b) {
                1.0
            } else if is_lt(x, b) {
                if a == -inf { 1.0 } else { (x - a) / (b - a) }
            } else if c == inf {
                1.0
            } else {
                (c - x) / (c - b)
            }
        }
        Membership::Trapezoid(a, b, c, d) => {
            if is_lt(x, a) || is_gt(x, d) {
                0.0
            } else if is_lt(x, b) {
                if a == -inf {
                    1.0
                } else {
                    // Op::min(1.0, v)
                    let v = (x - a) / (b - a);
                    if v.is_nan() { 1.0 } else { v.min(1.0) }
                }
            } else if is_le(x, c) {
                1.0
            } else if is_lt(x, d) {
                if d == inf { 1.0 } else { (d - x) / (d - c) }
            } else if d == inf {
                1.0
            } else {
                0.0
            }
        }
        Membership::Gaussian { mean, sd } => ((-(x - mean) * (x - mean)) / (2.0 * sd * sd)).exp(),
    }
}

/// fuzzylite's output at (x0, x1), and whether the point is clean (its tolerance plays no part).
fn fl_eval(sys: &SugenoSystem, x0: f64, x1: f64) -> (f64, bool) {
    // A NaN input is outside what `eval` mirrors: fuzzylite's Op::min ignores a NaN operand, so
    // under Minimum AND it evaluates the other input alone, where `eval` returns NaN.
    let mut clean = !(x0.is_nan() || x1.is_nan());
    for (k, &x) in [x0, x1].iter().enumerate() {
        for t in &sys.inputs()[k].terms {
            let vs: Vec<f64> = match t.membership {
                Membership::Triangle(a, b, c) => vec![a, b, c],
                Membership::Trapezoid(a, b, c, d) => vec![a, b, c, d],
                Membership::Gaussian { .. } => vec![],
            };
            if vs.iter().any(|&v| v != x && (v - x).abs() < MACHEPS) {
                clean = false;
            }
        }
    }
    let (mut sum, mut weights, mut fired) = (0.0, 0.0, false);
    for r in sys.rules() {
        let a = fl_membership(&sys.inputs()[0].terms[r.inputs[0]].membership, x0);
        let b = fl_membership(&sys.inputs()[1].terms[r.inputs[1]].membership, x1);
        let degree = 1.0
            * match sys.conjunction() {
                Conjunction::Product => a * b,
                // Op::min: a NaN operand yields the other; else a < b ? a : b.
                Conjunction::Minimum => {
                    if a.is_nan() || (!b.is_nan() && a >= b) {
                        b
                    } else {
                        a
                    }
                }
            };
        if degree > 0.0 && degree <= MACHEPS {
            clean = false;
        }
        if is_gt(degree, 0.0) {
            fired = true;
            let z = sys.output().terms[r.output].value;
            sum += degree * z;
            weights += degree;
        }
    }
    let out = if !fired {
        f64::NAN
    } else {
        match sys.defuzzifier() {
            Defuzzifier::WeightedAverage => sum / weights,
            Defuzzifier::WeightedSum => sum,
        }
    };
    (out, clean)
}

/// The output scale of `sys`: max |z| (weighted average) or Σ|z| (weighted sum).
fn scale(sys: &SugenoSystem) -> f64 {
    let z = sys.output().terms.iter().map(|t| t.value.abs());
    match sys.defuzzifier() {
        Defuzzifier::WeightedAverage => z.fold(0.0, f64::max),
        Defuzzifier::WeightedSum => z.sum(),
    }
}

/// Near zero, differences are measured against this fraction of the output scale: the terms that
/// cancel there are of that size, and their rounding (a few ulps) is what remains.
const FLOOR: f64 = 1e-5;

/// |a − b| / max(|a|, |b|, FLOOR·scale); 0 for two NaNs, infinite for one.
fn rel(a: f64, b: f64, scale: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        return if a.is_nan() && b.is_nan() {
            0.0
        } else {
            f64::INFINITY
        };
    }
    if a == b {
        return 0.0;
    }
    (a - b).abs() / a.abs().max(b.abs()).max(FLOOR * scale)
}

const TOL: f64 = 1e-9;

/// What one system's check measured.
#[derive(Debug, Default)]
struct Report {
    points: usize,
    clean: usize,
    /// Worst relative difference, fuzzylite vs the transcription, over all points.
    vs_transcription: f64,
    /// Worst relative difference, fuzzylite vs `eval`, over clean points.
    vs_eval: f64,
    /// Worst relative difference, fuzzylite vs armlab's own evaluation, over clean points.
    vs_armlab: f64,
    /// Worst |fuzzylite − eval| / scale where fuzzylite's tolerance plays a part.
    unclean_abs: f64,
    /// Clean points where no rule fired (fuzzylite and eval: nan; armlab: 0).
    nothing_fired: usize,
}

/// Writes `sys` in both formats, runs fuzzylite on each and compares; `armlab` is armlab's own
/// evaluation of the same controller, if any.
fn check(what: &str, sys: &SugenoSystem, armlab: Option<&dyn Fn(f64, f64) -> f64>) -> Report {
    let comments = vec![
        format!("armlab {} test export: {what}", env!("CARGO_PKG_VERSION")),
        "T = 30 s".to_string(),
    ];
    let pts = points(sys, what.len() as u64);
    let s = scale(sys);
    let mut rep = Report {
        points: pts.len(),
        ..Default::default()
    };
    let fll = fuzzylite(&sys.to_fll(&comments), "fll", &pts);
    let fis = fuzzylite(&sys.to_fis(&comments), "fis", &pts);
    for (k, &(x0, x1)) in pts.iter().enumerate() {
        let (a, b) = (fll[k], fis[k]);
        assert!(
            a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
            "{what}: fuzzylite gives {a} from the .fll but {b} from the .fis at ({x0}, {x1})"
        );
        let (want, clean) = fl_eval(sys, x0, x1);
        let d = rel(a, want, s);
        assert!(
            d <= TOL,
            "{what}: fuzzylite {a:e} vs its transcription {want:e} at ({x0:e}, {x1:e})"
        );
        rep.vs_transcription = rep.vs_transcription.max(d);
        let ev = sys.eval(x0, x1);
        if clean {
            rep.clean += 1;
            let d = rel(a, ev, s);
            assert!(
                d <= TOL,
                "{what}: fuzzylite {a:e} vs eval {ev:e} at ({x0:e}, {x1:e}) (rel {d:e})"
            );
            rep.vs_eval = rep.vs_eval.max(d);
            if let Some(f) = armlab {
                let own = f(x0, x1);
                if a.is_nan() {
                    // No rule fired (every degree 0): fuzzylite gives its default, nan, and so
                    // does eval; armlab's sum over nothing is 0 (the fuzzy controller's shoulders
                    // always fire, so only the FNN gets here).
                    assert_eq!(own, 0.0, "{what}: armlab at ({x0:e}, {x1:e})");
                    rep.nothing_fired += 1;
                    continue;
                }
                let d = rel(a, own, s);
                assert!(
                    d <= TOL,
                    "{what}: fuzzylite {a:e} vs armlab {own:e} at ({x0:e}, {x1:e}) (rel {d:e})"
                );
                rep.vs_armlab = rep.vs_armlab.max(d);
            }
        } else if a.is_finite() && ev.is_finite() {
            rep.unclean_abs = rep
                .unclean_abs
                .max((a - ev).abs() / s.max(f64::MIN_POSITIVE));
        }
    }
    println!("{what}: {rep:?}");
    rep
}

#[test]
fn fuzzy_controllers_of_the_presets_match_fuzzylite() {
    if !fuzzylite_present() {
        return;
    }
    let mut seen: Vec<FuzzyParams> = Vec::new();
    for (stem, _) in preset::BUILTIN {
        let p = scenario(stem).fuzzy;
        if seen.contains(&p) {
            continue;
        }
        seen.push(p);
        let sys = SugenoSystem::from_fuzzy(&p).unwrap();
        let own = move |em: f64, dem: f64| p.eval(em, dem);
        let rep = check(&format!("fuzzy {stem}"), &sys, Some(&own));
        // The grid and the outside points are clean by construction (41 points put no input
        // within 1e-6 of a vertex and no degree below 1e-6); only random points may not be.
        assert!(rep.clean >= rep.points - 1000, "{rep:?}");
    }
    assert!(seen.iter().any(|p| *p == scenario("case1-m2-3").fuzzy));
    // Other label counts.
    for labels in [3, 5, 9] {
        let p = FuzzyParams {
            ge: 12.0,
            gde: 0.8,
            gu: 50.0,
            labels,
        };
        let sys = SugenoSystem::from_fuzzy(&p).unwrap();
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
    let mut nets = vec![("fnn fresh case1-m2-3".to_string(), Fnn::new(&scn.fnn))];
    // Fresh networks start with zero weights (an all-zero output); one with weight0 = 0.01 shows
    // the initial memberships in the output.
    let mut p = scn.fnn;
    p.weight0 = 0.01;
    nets.push(("fnn fresh case1-m2-3 weight0=0.01".into(), Fnn::new(&p)));
    let [j1, j2] = trained_fnns("case1-m2-3");
    nets.push(("fnn trained case1-m2-3 j1".into(), j1));
    nets.push(("fnn trained case1-m2-3 j2".into(), j2));
    let [j1, _] = trained_fnns("case2-b100");
    nets.push(("fnn trained case2-b100 j1".into(), j1));
    for (what, f) in nets {
        let sys = SugenoSystem::from_fnn(&f).unwrap();
        let net = f.clone();
        let own = move |em: f64, dem: f64| net.forward(em, dem, &mut Gradients::default());
        let rep = check(&what, &sys, Some(&own));
        assert!(
            rep.clean * 2 >= rep.points,
            "{what}: too few clean points: {rep:?}"
        );
        // A trained network has moved: its file is not the fresh one.
        if what.contains("trained") {
            let fresh = SugenoSystem::from_fnn(&Fnn::new(&scn.fnn)).unwrap();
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
    let sys = SugenoSystem::from_fuzzy(&scenario("case1-m2-3").fuzzy).unwrap();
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

//! Shared by tests/interchange/fis_fuzzylite.rs and tests/interchange/cli_fis.rs: fuzzylite's
//! own command run on FLL and FIS text, a transcription of its arithmetic, and the comparison with
//! armlab's evaluation (see tests/interchange/fis_fuzzylite.rs for the method and its tolerances).

#![allow(dead_code)]

use std::io::Write as _;
use std::path::Path;
use std::process::Command;

use armlab::fis::{Conjunction, Defuzzifier, Membership, SugenoSystem};

/// True when fuzzylite can be run. Missing: panics under `CI=true`, else prints a notice.
pub fn fuzzylite_present() -> bool {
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

/// SplitMix64.
pub struct Rng(u64);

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
pub fn points(sys: &SugenoSystem, seed: u64) -> Vec<(f64, f64)> {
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
pub fn fuzzylite(engine: &str, format: &str, pts: &[(f64, f64)]) -> Vec<f64> {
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
pub const MACHEPS: f64 = 1e-6;

pub fn is_eq(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() < MACHEPS || (a.is_nan() && b.is_nan())
}
pub fn is_lt(a: f64, b: f64) -> bool {
    !is_eq(a, b) && a < b
}
pub fn is_gt(a: f64, b: f64) -> bool {
    !is_eq(a, b) && a > b
}
pub fn is_le(a: f64, b: f64) -> bool {
    is_eq(a, b) || a < b
}

pub fn fl_membership(m: &Membership, x: f64) -> f64 {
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
pub fn fl_eval(sys: &SugenoSystem, x0: f64, x1: f64) -> (f64, bool) {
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
pub fn scale(sys: &SugenoSystem) -> f64 {
    let z = sys.output().terms.iter().map(|t| t.value.abs());
    match sys.defuzzifier() {
        Defuzzifier::WeightedAverage => z.fold(0.0, f64::max),
        Defuzzifier::WeightedSum => z.sum(),
    }
}

/// Near zero, differences are measured against this fraction of the output scale: the terms that
/// cancel there are of that size, and their rounding (a few ulps) is what remains.
pub const FLOOR: f64 = 1e-5;

/// |a − b| / max(|a|, |b|, FLOOR·scale); 0 for two NaNs, infinite for one.
pub fn rel(a: f64, b: f64, scale: f64) -> f64 {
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

pub const TOL: f64 = 1e-9;

/// What one system's check measured.
#[derive(Debug, Default)]
pub struct Report {
    pub points: usize,
    pub clean: usize,
    /// Worst relative difference, fuzzylite vs the transcription, over all points.
    pub vs_transcription: f64,
    /// Worst relative difference, fuzzylite vs `eval`, over clean points.
    pub vs_eval: f64,
    /// Worst relative difference, fuzzylite vs armlab's own evaluation, over clean points.
    pub vs_armlab: f64,
    /// Worst |fuzzylite − eval| / scale where fuzzylite's tolerance plays a part.
    pub unclean_abs: f64,
    /// Clean points where no rule fired (fuzzylite and eval: nan; armlab: 0).
    pub nothing_fired: usize,
}

/// Writes `sys` in both formats, runs fuzzylite on each and compares; `armlab` is armlab's own
/// evaluation of the same controller, if any.
pub fn check(what: &str, sys: &SugenoSystem, armlab: Option<&dyn Fn(f64, f64) -> f64>) -> Report {
    let comments = vec![
        format!("armlab {} test export: {what}", env!("CARGO_PKG_VERSION")),
        "T = 30 s".to_string(),
    ];
    check_texts(
        what,
        sys,
        &sys.to_fll(&comments),
        &sys.to_fis(&comments),
        armlab,
    )
}

/// [`check`] of the texts `fll` and `fis` of `sys` (files written elsewhere, e.g. by
/// `armlab fis`): fuzzylite evaluates each, and must agree with `sys.eval`, with its own
/// arithmetic's transcription and with `armlab`.
pub fn check_texts(
    what: &str,
    sys: &SugenoSystem,
    fll_text: &str,
    fis_text: &str,
    armlab: Option<&dyn Fn(f64, f64) -> f64>,
) -> Report {
    let pts = points(sys, what.len() as u64);
    let s = scale(sys);
    let mut rep = Report {
        points: pts.len(),
        ..Default::default()
    };
    let fll = fuzzylite(fll_text, "fll", &pts);
    let fis = fuzzylite(fis_text, "fis", &pts);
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

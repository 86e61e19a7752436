//! `armlab::fis` against armlab's own controllers and against itself: `from_fuzzy(p).eval`
//! equals `FuzzyParams::eval` to 1e-12 relative, `from_fnn(f).eval` equals `Fnn::forward`, the
//! writers and parsers round-trip byte for byte, the parsers refuse every unsupported feature with
//! its line, and nothing panics on mutated files. The comparison with the real fuzzylite is in
//! `tests/interchange/fis_fuzzylite.rs`.

use armlab::fis::{
    Conjunction, Defuzzifier, FisError, InputVariable, Membership, OutputTerm, OutputVariable,
    Rule, SugenoSystem, Term, parse_fis, parse_fll,
};
use armlab::preset;
use armlab::sim::Lab;
use armlab::sim::fnn::{Fnn, Gradients};
use armlab::sim::fuzzy::FuzzyParams;
use proptest::prelude::*;

/// SplitMix64: reproducible pseudo-random points without a dependency.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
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

/// Every built-in preset's fuzzy parameters, plus other label counts and gains.
fn fuzzy_params() -> Vec<FuzzyParams> {
    let mut v: Vec<FuzzyParams> = preset::BUILTIN
        .iter()
        .map(|(stem, _)| scenario(stem).ctl.fuzzy)
        .collect();
    for labels in [3, 5, 9, 11, 99] {
        v.push(FuzzyParams::table(7.3, 0.41, 123.0, labels));
    }
    v
}

/// Points on a dense grid over 1.5× the universe (so outside it too), every vertex exactly, and
/// random points over 3× the universe.
fn fuzzy_points(p: &FuzzyParams) -> Vec<(f64, f64)> {
    let (re, rd) = (1.0 / p.ge, 1.0 / p.gde);
    let n = 201;
    let mut pts = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let u = -1.5 + 3.0 * i as f64 / (n - 1) as f64;
            let w = -1.5 + 3.0 * j as f64 / (n - 1) as f64;
            pts.push((u * re, w * rd));
        }
    }
    let h = (p.labels.max(3) - 1) / 2;
    let sys = p.system().unwrap();
    let vertices = |k: usize| -> Vec<f64> {
        sys.inputs()[k]
            .terms
            .iter()
            .flat_map(|t| match t.membership {
                Membership::Triangle(a, b, c) => vec![a, b, c],
                Membership::Trapezoid(a, b, c, d) => vec![a, b, c, d],
                Membership::Gaussian { mean, .. } => vec![mean],
            })
            .filter(|v| v.is_finite())
            .collect()
    };
    let (v0, v1) = (vertices(0), vertices(1));
    assert!(v0.len() > 2 * h);
    for &a in &v0 {
        for &b in &v1 {
            pts.push((a, b));
        }
    }
    let mut rng = Rng(p.labels as u64 * 7919 + 1);
    for _ in 0..20_000 {
        pts.push((
            rng.uniform(-3.0 * re, 3.0 * re),
            rng.uniform(-3.0 * rd, 3.0 * rd),
        ));
    }
    pts
}

#[test]
fn from_fuzzy_equals_fuzzy_params_eval() {
    let mut worst_rel = 0.0f64;
    let mut worst_abs_over_gu = 0.0f64;
    for p in fuzzy_params() {
        let sys = p.system().unwrap();
        for (em, dem) in fuzzy_points(&p) {
            let want = p.eval(em, dem);
            let got = sys.eval(em, dem);
            let d = (got - want).abs();
            // Relative, with a floor of 1e-3·Gu near zero (where the surface crosses 0, the
            // terms that cancel are of size Gu).
            let scale = want.abs().max(1e-3 * p.gu);
            assert!(
                d <= 1e-12 * scale,
                "labels {} ge {} gde {}: em {em:e} dem {dem:e}: fis {got:e} vs fuzzy {want:e}",
                p.labels,
                p.ge,
                p.gde
            );
            worst_rel = worst_rel.max(d / scale);
            worst_abs_over_gu = worst_abs_over_gu.max(d / p.gu);
        }
    }
    println!(
        "from_fuzzy vs FuzzyParams::eval: worst |diff|/max(|value|, 1e-3 Gu) {worst_rel:e}, worst |diff|/Gu {worst_abs_over_gu:e}"
    );
}

#[test]
fn from_fuzzy_is_the_pd_law_near_the_centre_and_saturates_beyond_the_range() {
    // SPEC §4: τf = k1 em + k2 ėm wherever the active labels satisfy |i + j| ≤ h, and beyond the
    // range the shoulders hold the outer label at 1 (the output is that of the edge).
    let p = scenario("case1-m2-3").ctl.fuzzy;
    let sys = p.system().unwrap();
    let (re, rd) = (1.0 / p.ge, 1.0 / p.gde);
    for &(u, w) in &[
        (0.1, 0.2),
        (-0.3, 0.25),
        (0.0, -0.6),
        (0.3, 0.3),
        (-0.05, 0.01),
    ] {
        let (em, dem) = (u * re, w * rd);
        let want = p.k1() * em + p.k2() * dem;
        assert!(
            (sys.eval(em, dem) - want).abs() <= 1e-12 * p.gu,
            "{em} {dem}"
        );
    }
    for &w in &[-1.0, -0.4, 0.0, 0.7, 1.0] {
        let edge = sys.eval(re, w * rd);
        assert_eq!(sys.eval(5.0 * re, w * rd), edge);
        assert_eq!(sys.eval(1e6 * re, w * rd), edge);
        assert_eq!(sys.eval(f64::INFINITY, w * rd), edge);
        let edge = sys.eval(w * re, -rd);
        assert_eq!(sys.eval(w * re, -3.0 * rd), edge);
        assert_eq!(sys.eval(w * re, f64::NEG_INFINITY), edge);
    }
    assert!((sys.eval(10.0 * re, 10.0 * rd) - p.gu).abs() <= 1e-12 * p.gu);
    assert!((sys.eval(-10.0 * re, -10.0 * rd) + p.gu).abs() <= 1e-12 * p.gu);
    assert!(sys.eval(f64::NAN, 0.0).is_nan() && sys.eval(0.0, f64::NAN).is_nan());
}

/// The FNN's points: a grid over 1.5× each input's range and random points over 4×.
fn fnn_points(sys: &SugenoSystem) -> Vec<(f64, f64)> {
    let r = |k: usize| sys.inputs()[k].range;
    let (r0, r1) = (r(0), r(1));
    let at = |r: [f64; 2], u: f64| {
        let (c, h) = (0.5 * (r[0] + r[1]), 0.5 * (r[1] - r[0]));
        c + u * h
    };
    let mut pts = Vec::new();
    let n = 61;
    for i in 0..n {
        for j in 0..n {
            let u = -1.5 + 3.0 * i as f64 / (n - 1) as f64;
            let w = -1.5 + 3.0 * j as f64 / (n - 1) as f64;
            pts.push((at(r0, u), at(r1, w)));
        }
    }
    let mut rng = Rng(42);
    for _ in 0..5000 {
        pts.push((
            at(r0, rng.uniform(-4.0, 4.0)),
            at(r1, rng.uniform(-4.0, 4.0)),
        ));
    }
    pts
}

fn fnns() -> Vec<(String, Fnn)> {
    let mut v = Vec::new();
    for stem in ["case1-m2-3", "case2-b100"] {
        let scn = scenario(stem);
        v.push((format!("{stem} fresh"), Fnn::new(&scn.ctl.fnn)));
    }
    let [a, b] = trained_fnns("case1-m2-3");
    v.push(("case1-m2-3 trained j1".into(), a));
    v.push(("case1-m2-3 trained j2".into(), b));
    // A fresh p = 7 network with non-zero, varied weights.
    let mut p7 = scenario("case2-b100").ctl.fnn;
    p7.p = 7;
    p7.weight0 = 0.01;
    let mut f = Fnn::new(&p7);
    for k in 0..49 {
        f.w[k] = 0.003 * (k as f64 - 20.5);
    }
    v.push(("p7 varied".into(), f));
    v
}

#[test]
fn from_fnn_equals_the_forward_pass() {
    let mut worst = 0.0f64;
    let mut g = Gradients::default();
    for (what, f) in fnns() {
        let sys = f.system().unwrap();
        let scale: f64 = f.w[..f.p * f.p].iter().map(|w| w.abs()).sum();
        for (em, dem) in fnn_points(&sys) {
            let want = f.forward(em, dem, &mut g);
            let got = sys.eval(em, dem);
            let d = (got - want).abs();
            let tol_scale = want.abs().max(1e-6 * scale);
            assert!(
                d <= 1e-12 * tol_scale,
                "{what}: em {em:e} dem {dem:e}: fis {got:e} vs forward {want:e}"
            );
            worst = worst.max(d / tol_scale);
        }
    }
    println!("from_fnn vs Fnn::forward: worst |diff|/max(|value|, 1e-6 Σ|w|) {worst:e}");
}

#[test]
fn from_fnn_folds_the_scaling_into_centres_and_widths() {
    // armlab μ = exp(−(s·em − m)²/σ²) must be the file's gaussmf at em, term by term.
    let [f, _] = trained_fnns("case2-b100");
    let sys = f.system().unwrap();
    for i in 0..2 {
        for j in 0..f.p {
            let t = &sys.inputs()[i].terms[j];
            for &x in &[-0.3, -0.01, 0.0, 0.02, 0.5, 7.0] {
                let x = x / f.input_scale[i].abs().min(1.0);
                let want = f.membership(i, j, f.input_scale[i] * x);
                let got = t.membership.eval(x);
                assert!((got - want).abs() <= 1e-14, "{i} {j} {x}: {got} vs {want}");
            }
        }
    }
    assert_eq!(sys.defuzzifier(), Defuzzifier::WeightedSum);
    assert_eq!(sys.rules().len(), f.p * f.p);
    for (k, r) in sys.rules().iter().enumerate() {
        assert_eq!(r.inputs, [k / f.p, k % f.p]);
        assert_eq!(sys.output().terms[r.output].value, f.w[k]);
    }
}

fn comments() -> Vec<String> {
    vec![
        "preset: case1-m2-3 (Case 1, m2 = 3 kg)".to_string(),
        format!("armlab {}", env!("CARGO_PKG_VERSION")),
        "T = 30 s\nsecond line # with a hash % and a percent".to_string(),
        String::new(),
    ]
}

/// Hand-made systems that exercise what the builders do not: minimum AND, triangles with an
/// infinite side, degenerate shapes, duplicate rule antecedents, a sparse rule table.
fn handmade() -> Vec<SugenoSystem> {
    let t = |n: &str, m: Membership| Term {
        name: n.into(),
        membership: m,
    };
    let inf = f64::INFINITY;
    let a = InputVariable {
        name: "x".into(),
        range: [-2.0, 2.0],
        terms: vec![
            t("lo", Membership::Triangle(-inf, -1.0, 0.0)),
            t("mid", Membership::Triangle(-1.0, -1.0, 1.0)),
            t("pt", Membership::Triangle(0.5, 0.5, 0.5)),
            t("flat", Membership::Trapezoid(0.0, 0.0, 1.0, 1.0)),
            t("hi", Membership::Trapezoid(0.5, 1.5, inf, inf)),
            t("g", Membership::Gaussian { mean: 0.3, sd: 0.2 }),
        ],
    };
    let b = InputVariable {
        name: "y_1".into(),
        range: [0.0, 1e-3],
        terms: vec![
            t("A", Membership::Trapezoid(-inf, -inf, 1e-4, 5e-4)),
            t("B", Membership::Triangle(1e-4, 5e-4, inf)),
        ],
    };
    let out = OutputVariable {
        name: "z".into(),
        range: [-1.0, 1.0],
        terms: vec![
            OutputTerm {
                name: "n".into(),
                value: -0.1,
            },
            OutputTerm {
                name: "p".into(),
                value: 1.0 / 3.0,
            },
            OutputTerm {
                name: "tiny".into(),
                value: 1e-300,
            },
        ],
    };
    let rules = vec![
        Rule {
            inputs: [0, 0],
            output: 0,
        },
        Rule {
            inputs: [1, 1],
            output: 1,
        },
        Rule {
            inputs: [2, 0],
            output: 2,
        },
        Rule {
            inputs: [3, 1],
            output: 1,
        },
        Rule {
            inputs: [3, 1],
            output: 0,
        },
        Rule {
            inputs: [4, 0],
            output: 1,
        },
        Rule {
            inputs: [5, 1],
            output: 0,
        },
    ];
    let mut v = Vec::new();
    for conj in [Conjunction::Minimum, Conjunction::Product] {
        for d in [Defuzzifier::WeightedAverage, Defuzzifier::WeightedSum] {
            v.push(
                SugenoSystem::new(
                    "hand made (v1.0)",
                    [a.clone(), b.clone()],
                    out.clone(),
                    rules.clone(),
                    conj,
                    d,
                )
                .unwrap(),
            );
        }
    }
    v
}

/// 20 overlapping Gaussians per input, all active everywhere: more than `eval` keeps on the
/// stack, so it takes its other path.
fn wide() -> SugenoSystem {
    let input = |name: &str, c: f64| InputVariable {
        name: name.into(),
        range: [-1.0, 1.0],
        terms: (0..20)
            .map(|k| Term {
                name: format!("g{k}"),
                membership: Membership::Gaussian {
                    mean: c * (-1.0 + k as f64 / 10.0),
                    sd: 0.3 + 0.01 * k as f64,
                },
            })
            .collect(),
    };
    let output = OutputVariable {
        name: "z".into(),
        range: [-1.0, 1.0],
        terms: (0..7)
            .map(|k| OutputTerm {
                name: format!("c{k}"),
                value: (k as f64 - 3.0) / 3.0,
            })
            .collect(),
    };
    let rules = (0..400)
        .filter(|k| k % 3 != 0)
        .map(|k| Rule {
            inputs: [k / 20, k % 20],
            output: k % 7,
        })
        .collect();
    SugenoSystem::new(
        "wide",
        [input("a", 1.0), input("b", 0.5)],
        output,
        rules,
        Conjunction::Minimum,
        Defuzzifier::WeightedAverage,
    )
    .unwrap()
}

fn all_systems() -> Vec<SugenoSystem> {
    let mut v: Vec<SugenoSystem> = fuzzy_params().iter().map(|p| p.system().unwrap()).collect();
    v.extend(fnns().iter().map(|(_, f)| f.system().unwrap()));
    v.extend(handmade());
    v.push(wide());
    v
}

fn probe_points(sys: &SugenoSystem) -> Vec<(f64, f64)> {
    let r = |k: usize| sys.inputs()[k].range;
    let (r0, r1) = (r(0), r(1));
    let mut pts = Vec::new();
    for i in 0..=30 {
        for j in 0..=30 {
            let u = -0.5 + 2.0 * i as f64 / 30.0;
            let w = -0.5 + 2.0 * j as f64 / 30.0;
            pts.push((r0[0] + u * (r0[1] - r0[0]), r1[0] + w * (r1[1] - r1[0])));
        }
    }
    pts
}

#[test]
fn fll_and_fis_round_trip_byte_for_byte() {
    let c = comments();
    for sys in all_systems() {
        for (fmt, write, parse) in [
            (
                "fll",
                SugenoSystem::to_fll as fn(&SugenoSystem, &[String]) -> String,
                parse_fll as fn(&str) -> Result<SugenoSystem, FisError>,
            ),
            ("fis", SugenoSystem::to_fis, parse_fis),
        ] {
            let text = write(&sys, &c);
            let back = parse(&text).unwrap_or_else(|e| panic!("{fmt}: {e}\n{text}"));
            assert_eq!(back, sys, "{fmt}");
            assert_eq!(write(&back, &c), text, "{fmt}: not byte-identical");
            // Without comments too.
            let bare = write(&sys, &[]);
            assert_eq!(write(&parse(&bare).unwrap(), &[]), bare);
            for (x0, x1) in probe_points(&sys) {
                let (a, b) = (sys.eval(x0, x1), back.eval(x0, x1));
                assert!(
                    a.to_bits() == b.to_bits(),
                    "{fmt}: eval({x0}, {x1}) {a} vs {b}"
                );
            }
        }
    }
}

#[test]
fn comments_are_in_the_files_and_ignored_by_the_parsers() {
    let sys = scenario("case1-m2-3").ctl.fuzzy.system().unwrap();
    let c = comments();
    let fll = sys.to_fll(&c);
    assert!(fll.starts_with("# preset: case1-m2-3 (Case 1, m2 = 3 kg)\n# armlab "));
    assert!(fll.contains("\n# T = 30 s\n# second line # with a hash % and a percent\n#\nEngine:"));
    let fis = sys.to_fis(&c);
    assert!(fis.starts_with("% preset: case1-m2-3 (Case 1, m2 = 3 kg)\n% armlab "));
    assert!(fis.contains("\n% T = 30 s\n% second line # with a hash % and a percent\n%\n[System]"));
    assert_eq!(parse_fll(&fll).unwrap(), sys);
    assert_eq!(parse_fis(&fis).unwrap(), sys);
}

#[test]
fn numbers_are_written_in_shortest_round_trip_form() {
    let p = FuzzyParams::table(3.0, 7.0, 0.1, 7);
    let sys = p.system().unwrap();
    let fll = sys.to_fll(&[]);
    // 1/3/3 = 0.1111…: 17 significant digits at most, never a fixed count of decimals.
    let v = sys.inputs()[0].terms[2].membership;
    let Membership::Triangle(a, _, _) = v else {
        panic!("NS is a triangle")
    };
    assert!(fll.contains(&format!("{a:?}")));
    for tok in fll.split_whitespace() {
        if let Ok(x) = tok.parse::<f64>() {
            assert_eq!(
                format!("{x:?}").parse::<f64>().unwrap().to_bits(),
                x.to_bits()
            );
            assert!(tok.trim_start_matches('-').len() <= 24, "{tok}");
        }
    }
    assert!(fll.contains("Trapezoid -inf -inf "));
    assert!(sys.to_fis(&[]).contains("'trapmf',[-inf -inf "));
}

/// The FLL of a small system, to mutate: returns the text and the line of `needle`.
fn fll_text() -> String {
    let p = FuzzyParams::table(10.0, 1.0, 100.0, 3);
    p.system().unwrap().to_fll(&[])
}

fn fnn_fll_text() -> String {
    let f = Fnn::new(&scenario("case1-m2-3").ctl.fnn);
    f.system().unwrap().to_fll(&[])
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

/// Replaces the first line containing `needle` by `with` (may hold several lines) and expects
/// the parser to refuse at that line with a message containing `msg`.
fn refuse(
    parse: fn(&str) -> Result<SugenoSystem, FisError>,
    text: &str,
    needle: &str,
    with: &str,
    msg: &str,
) {
    let ln = line_of(text, needle);
    let mutated: String = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i + 1 == ln {
                with.to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    match parse(&mutated) {
        Ok(_) => panic!("accepted {with:?} in place of {needle:?}"),
        Err(e) => {
            assert!(
                e.message.contains(msg),
                "{with:?}: message {:?} lacks {msg:?}",
                e.message
            );
            assert_eq!(e.line, ln, "{with:?}: {e}");
            assert!(e.to_string().starts_with(&format!("line {ln}: ")));
        }
    }
}

#[test]
fn parse_fll_refuses_what_it_cannot_represent() {
    let t = fll_text();
    let r = |needle: &str, with: &str, msg: &str| refuse(parse_fll, &t, needle, with, msg);
    // Mamdani: shaped output terms and an integral defuzzifier.
    r(
        "term: N Constant",
        "  term: N Triangle -100 -50 0",
        "Mamdani",
    );
    r("defuzzifier:", "  defuzzifier: Centroid 100", "Mamdani");
    r(
        "defuzzifier:",
        "  defuzzifier: WeightedAverage Tsukamoto",
        "Tsukamoto",
    );
    r(
        "term: N Constant",
        "  term: N Linear 1 2 3",
        "linear consequents",
    );
    r(
        "term: N Constant",
        "  term: N Function 2*em",
        "function consequents",
    );
    // Inputs and outputs.
    r(
        "OutputVariable:",
        "InputVariable: third\n  range: 0 1\nOutputVariable: tau_f",
        "only two-input",
    );
    r(
        "RuleBlock:",
        "OutputVariable: other\n  range: 0 1\nRuleBlock: rules",
        "only one-output",
    );
    r(
        "rule: if em is P and dem is P",
        "RuleBlock: again",
        "second rule block",
    );
    // Rules.
    r(
        "rule: if em is N and dem is N",
        "  rule: if em is N or dem is N then tau_f is N",
        "OR rules",
    );
    r(
        "rule: if em is N and dem is N",
        "  rule: if em is very N and dem is N then tau_f is N",
        "hedge 'very'",
    );
    r(
        "rule: if em is N and dem is N",
        "  rule: if em is somewhat N and dem is N then tau_f is N",
        "hedge 'somewhat'",
    );
    r(
        "rule: if em is N and dem is N",
        "  rule: if em is not N and dem is N then tau_f is N",
        "hedge 'not'",
    );
    r(
        "rule: if em is N and dem is N",
        "  rule: if em is any and dem is N then tau_f is N",
        "hedge 'any'",
    );
    r(
        "rule: if em is N and dem is N",
        "  rule: if em is N and dem is N then tau_f is N with 0.5",
        "rule weight 0.5",
    );
    r(
        "rule: if em is N and dem is N",
        "  rule: if em is N then tau_f is N",
        "one term of each of the two inputs",
    );
    r(
        "rule: if em is N and dem is N",
        "  rule: if (em is N and dem is N) then tau_f is N",
        "parentheses",
    );
    r(
        "rule: if em is N and dem is N",
        "  rule: if em is N and dem is N then tau_f is N and tau_f is P",
        "more than one consequent",
    );
    r(
        "rule: if em is N and dem is N",
        "  rule: if em is N and em is P then tau_f is N",
        "appears twice",
    );
    r(
        "rule: if em is N and dem is N",
        "  rule: if em is Q and dem is N then tau_f is N",
        "no term 'Q'",
    );
    // Membership kinds, heights, numbers, ranges.
    r(
        "term: ZO Triangle",
        "  term: ZO Bell 0 1 2",
        "'Bell' is not supported",
    );
    r(
        "term: ZO Triangle",
        "  term: ZO Sigmoid 0 1",
        "'Sigmoid' is not supported",
    );
    r(
        "term: ZO Triangle",
        "  term: ZO Triangle -0.1 0.0 0.1 0.5",
        "term height 0.5",
    );
    r(
        "term: ZO Triangle",
        "  term: ZO Triangle -0.1 0.0",
        "needs 3 parameters",
    );
    r(
        "term: ZO Triangle",
        "  term: ZO Triangle -0.1 x 0.1",
        "bad number \"x\"",
    );
    r(
        "term: ZO Triangle",
        "  term: ZO Triangle -0.1 nan 0.1",
        "bad number \"nan\"",
    );
    r(
        "term: ZO Triangle",
        "  term: ZO Triangle 0.1 0.0 -0.1",
        "out of order",
    );
    r("range: -0.1", "  range: 0.1 -0.1", "min < max");
    r("range: -0.1", "  range: -0.1", "two numbers");
    // Settings that change the semantics.
    r(
        "conjunction:",
        "  conjunction: DrasticProduct",
        "conjunction 'DrasticProduct'",
    );
    r("conjunction:", "  conjunction: none", "conjunction: none");
    r(
        "activation:",
        "  activation: Highest 2",
        "activation 'Highest 2'",
    );
    r(
        "lock-range: false",
        "  lock-range: true",
        "lock-range: true",
    );
    r(
        "lock-previous:",
        "  lock-previous: true",
        "lock-previous: true",
    );
    r("default:", "  default: 0.0", "default value");
    r("enabled: true", "  enabled: false", "disabled variables");
    r(
        "aggregation:",
        "  aggregation: EinsteinSum",
        "aggregation 'EinsteinSum'",
    );
    // Malformed and missing items.
    r("Engine:", "Engine: a'b", "engine name");
    r("enabled: true", "  colour: red", "unknown key 'colour'");
    r("enabled: true", "  no colon here", "expected 'key: value'");
    r(
        "InputVariable: em",
        "InputVariable: if",
        "not an identifier",
    );
    r("InputVariable: dem", "InputVariable: em", "used twice");
    r("term: P Constant", "  term: N Constant 3", "used twice");
    // Missing pieces are reported at the block they belong to (or at the end).
    let without = |needle: &str| -> String {
        t.lines()
            .filter(|l| !l.contains(needle))
            .collect::<Vec<_>>()
            .join("\n")
    };
    let e = parse_fll(&without("defuzzifier:")).unwrap_err();
    assert!(e.message.contains("missing defuzzifier"), "{e}");
    assert_eq!(e.line, line_of(&t, "OutputVariable:"));
    let e = parse_fll(&without("conjunction:")).unwrap_err();
    assert!(e.message.contains("missing conjunction"), "{e}");
    let e = parse_fll(&without("range: -1.0 1.0")).unwrap_err();
    assert!(e.message.contains("missing range"), "{e}");
    assert_eq!(e.line, line_of(&t, "InputVariable: dem"));
    let cut = t.split("RuleBlock:").next().unwrap();
    let e = parse_fll(cut).unwrap_err();
    assert!(e.message.contains("missing RuleBlock"), "{e}");
    assert_eq!(e.line, cut.lines().count());
    let cut = t.split("OutputVariable:").next().unwrap();
    assert!(
        parse_fll(cut)
            .unwrap_err()
            .message
            .contains("missing OutputVariable")
    );
    let one_input: String = {
        let start = line_of(&t, "InputVariable: dem") - 1;
        let end = line_of(&t, "OutputVariable:") - 1;
        t.lines()
            .enumerate()
            .filter(|(i, _)| *i < start || *i >= end)
            .map(|(_, l)| l)
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert!(
        parse_fll(&one_input)
            .unwrap_err()
            .message
            .contains("1 input variable(s): only two-input")
    );
    assert!(parse_fll(&without("Engine:")).is_err());
    assert!(parse_fll("").unwrap_err().message.contains("Engine"));
    // Gaussian terms of the FNN file.
    let g = fnn_fll_text();
    let r = |needle: &str, with: &str, msg: &str| refuse(parse_fll, &g, needle, with, msg);
    r("term: E1 Gaussian", "  term: E1 Gaussian 0.1 0", "sd 0");
    r("term: E1 Gaussian", "  term: E1 Gaussian 0.1 -1", "sd -1");
    r("term: E1 Gaussian", "  term: E1 Gaussian inf 1", "mean inf");
    r(
        "term: E1 Gaussian",
        "  term: E1 GaussianProduct 0 1 2 3",
        "'GaussianProduct'",
    );
    r("term: w0 Constant", "  term: w0 Constant inf", "not finite");
}

fn fis_text() -> String {
    let p = FuzzyParams::table(10.0, 1.0, 100.0, 3);
    p.system().unwrap().to_fis(&[])
}

#[test]
fn parse_fis_refuses_what_it_cannot_represent() {
    let t = fis_text();
    let r = |needle: &str, with: &str, msg: &str| refuse(parse_fis, &t, needle, with, msg);
    r("Type=", "Type='mamdani'", "Mamdani");
    r("Type=", "Type='tsukamoto'", "Type 'tsukamoto'");
    r("NumInputs=", "NumInputs=3", "NumInputs=3: only two-input");
    r(
        "NumOutputs=",
        "NumOutputs=2",
        "NumOutputs=2: only one-output",
    );
    r("[Rules]", "[Input3]", "only two-input");
    r("[Rules]", "[Output2]", "only one-output");
    r("[Rules]", "[Fuzzy]", "unknown section");
    r("[Rules]", "[Input1]", "given twice");
    r(
        "MF1='N':'constant'",
        "MF1='N':'linear',[1 2 3]",
        "linear consequents",
    );
    r(
        "MF1='N':'constant'",
        "MF1='N':'trimf',[1 2 3]",
        "output MF type 'trimf'",
    );
    r(
        "MF2='ZO':'trimf'",
        "MF2='ZO':'gbellmf',[1 2 3]",
        "input MF type 'gbellmf'",
    );
    r(
        "MF2='ZO':'trimf'",
        "MF2='ZO':'trimf',[-0.1 0.0]",
        "trimf needs 3",
    );
    r(
        "MF2='ZO':'trimf'",
        "MF2='ZO':'trimf',[-0.1 abc 0.1]",
        "bad number \"abc\"",
    );
    r(
        "MF2='ZO':'trimf'",
        "MF2='ZO':'trimf',[-0.1,0.0,0.1]",
        "bad number",
    );
    r(
        "MF2='ZO':'trimf'",
        "MF3='ZO':'trimf',[-0.1 0.0 0.1]",
        "expected MF2",
    );
    r(
        "MF2='ZO':'trimf'",
        "MF2='ZO':'trimf',[0.1 0.0 -0.1]",
        "out of order",
    );
    r("MF2='ZO':'trimf'", "MF2='ZO':'gaussmf',[0 0.1]", "sd 0");
    r(
        "AndMethod=",
        "AndMethod='bounded_difference'",
        "AndMethod 'bounded_difference'",
    );
    r(
        "DefuzzMethod=",
        "DefuzzMethod='centroid'",
        "DefuzzMethod 'centroid'",
    );
    r("AggMethod=", "AggMethod='probor'", "AggMethod 'probor'");
    r("Range=[-0.1", "Range=[0.1 -0.1]", "min < max");
    r("Range=[-0.1", "Range=[-0.1 x]", "bad number \"x\"");
    r("Range=[-0.1", "Range=-0.1 0.1", "expected [numbers]");
    r("Name='em'", "Name='if'", "not an identifier");
    r("Name='armlab_fuzzy'", "Name='a=b'", "system name");
    r("NumMFs=3", "NumMFs=4", "NumMFs=4 but 3 MFs follow");
    r("NumRules=", "NumRules=8", "NumRules=8 but [Rules] has 9");
    r("Version=", "Colour=2", "unknown key 'Colour'");
    r("Version=", "no equals sign", "expected Key=Value");
    // Rules: MATLAB's OR connector, NOT (negative), hedges (fractional), don't-care (0), weights.
    r("1 1, 1 (1) : 1", "1 1, 1 (1) : 2", "OR rules");
    r("1 1, 1 (1) : 1", "-1 1, 1 (1) : 1", "NOT");
    r("1 1, 1 (1) : 1", "1.2 1, 1 (1) : 1", "hedge");
    r("1 1, 1 (1) : 1", "0 1, 1 (1) : 1", "index 0");
    r("1 1, 1 (1) : 1", "1 1, 0 (1) : 1", "output index 0");
    r("1 1, 1 (1) : 1", "1 1, 1 (0.5) : 1", "rule weight 0.5");
    r("1 1, 1 (1) : 1", "1 1 1, 1 (1) : 1", "2 input indices");
    r("1 1, 1 (1) : 1", "1 1, 1 2 (1) : 1", "1 output index");
    r("1 1, 1 (1) : 1", "4 1, 1 (1) : 1", "no MF 4");
    r("1 1, 1 (1) : 1", "1 1, 9 (1) : 1", "no MF 9");
    r("1 1, 1 (1) : 1", "1 1 1 (1) 1", "expected a rule");
    r("1 1, 1 (1) : 1", "1 1, 1 (1) : 3", "bad rule connector");
    // Missing sections and keys.
    let without = |needle: &str| -> String {
        t.lines()
            .filter(|l| !l.contains(needle))
            .collect::<Vec<_>>()
            .join("\n")
    };
    for (key, msg) in [
        ("Type=", "no Type"),
        ("AndMethod=", "no AndMethod"),
        ("DefuzzMethod=", "no DefuzzMethod"),
        ("NumInputs=", "no NumInputs"),
        ("NumOutputs=", "no NumOutputs"),
        ("[System]", "does not belong to any section"),
    ] {
        let e = parse_fis(&without(key)).unwrap_err();
        assert!(e.message.contains(msg), "{key}: {e}");
    }
    let e = parse_fis(&without("[System]")).unwrap_err();
    assert_eq!(e.line, 1);
    let e = parse_fis(&without("Type=")).unwrap_err();
    assert_eq!(e.line, line_of(&t, "[System]"));
    let e = parse_fis(t.split("[Rules]").next().unwrap()).unwrap_err();
    assert!(e.message.contains("missing section [Rules]"), "{e}");
    let e = parse_fis(t.split("[Output1]").next().unwrap()).unwrap_err();
    assert!(e.message.contains("missing section [Output1]"), "{e}");
    let e = parse_fis(t.split("[Input2]").next().unwrap()).unwrap_err();
    assert!(e.message.contains("missing section [Input2]"), "{e}");
    assert!(parse_fis("").unwrap_err().message.contains("[System]"));
}

#[test]
fn parsers_accept_what_other_tools_write() {
    // fuzzylite's FisExporter starts with a '#' line and writes AggMethod='max' for engines
    // without aggregation; MATLAB may omit NumRules and Version; both may write 1.0-style
    // indices, unquoted strings are what fuzzylite reads too.
    let sys = (FuzzyParams::table(10.0, 1.0, 100.0, 3)).system().unwrap();
    let t = sys.to_fis(&[]);
    let other = format!("#Code automatically generated with fuzzylite 6.0.\n\n{t}")
        .replace("AggMethod='sum'", "AggMethod='max'")
        .replace("Version=2.0\n", "")
        .replace("NumRules=9\n", "")
        .replace("1 1, 1 (1) : 1", "1.0 1 , 1 (1.0) : 1")
        .replace("Type='sugeno'", "Type=sugeno")
        .replace("\n", "\r\n");
    assert_eq!(parse_fis(&other).unwrap(), sys);
    // FLL: comments anywhere, descriptions, Automatic type, dem before em in a rule, weight 1.
    let f = sys.to_fll(&[]);
    let other = f
        .replace(
            "Engine: armlab_fuzzy",
            "Engine: armlab_fuzzy # trailing\ndescription: x",
        )
        .replace("TakagiSugeno", "Automatic")
        .replace("aggregation: none", "aggregation: UnboundedSum")
        .replace(
            "rule: if em is N and dem is P then tau_f is ZO",
            "rule: if dem is P and em is N then tau_f is ZO with 1.0",
        );
    assert_ne!(other, f);
    assert_eq!(parse_fll(&other).unwrap(), sys);
}

#[test]
fn new_refuses_invalid_systems_and_builders_refuse_bad_parameters() {
    let sys = &handmade()[0];
    let mut inputs = sys.inputs().clone();
    let out = sys.output().clone();
    let rules = sys.rules().to_vec();
    let build = |inputs: [InputVariable; 2], out: OutputVariable, rules: Vec<Rule>| {
        SugenoSystem::new(
            "x",
            inputs,
            out,
            rules,
            Conjunction::Product,
            Defuzzifier::WeightedSum,
        )
    };
    assert!(build(inputs.clone(), out.clone(), rules.clone()).is_ok());
    let mut bad_rules = rules.clone();
    bad_rules[0].inputs[1] = 2;
    assert!(build(inputs.clone(), out.clone(), bad_rules).is_err());
    inputs[1].name = "x".into();
    let e = build(inputs.clone(), out.clone(), rules.clone()).unwrap_err();
    assert_eq!(e.line, 0);
    assert!(e.message.contains("used twice"));
    assert!(sys.clone().with_name("a#b").is_err());
    assert_eq!(sys.clone().with_name("joint 1").unwrap().name(), "joint 1");
    let mut p = scenario("case1-m2-3").ctl.fuzzy;
    p.ge = 0.0;
    assert!(p.system().is_err());
    p.ge = f64::NAN;
    assert!(p.system().is_err());
    let mut f = Fnn::new(&scenario("case1-m2-3").ctl.fnn);
    f.sigma[0][1] = 0.0;
    assert!(f.system().is_err());
    let mut f = Fnn::new(&scenario("case1-m2-3").ctl.fnn);
    f.w[2] = f64::INFINITY;
    assert!(f.system().is_err());
}

#[test]
fn eval_visits_only_active_rules_and_matches_a_full_sum() {
    // A direct Σ over every rule (the definition) must agree with the pruned evaluation.
    for sys in all_systems() {
        let [i0, i1] = sys.inputs();
        for (x0, x1) in probe_points(&sys) {
            let (mut s, mut w, mut sabs, mut fired) = (0.0, 0.0, 0.0, false);
            for r in sys.rules() {
                let a = i0.terms[r.inputs[0]].membership.eval(x0);
                let b = i1.terms[r.inputs[1]].membership.eval(x1);
                let d = match sys.conjunction() {
                    Conjunction::Product => a * b,
                    Conjunction::Minimum => a.min(b),
                };
                if d > 0.0 {
                    fired = true;
                    let z = sys.output().terms[r.output].value;
                    s += d * z;
                    sabs += d * z.abs();
                    w += d;
                }
            }
            let want = match (fired, sys.defuzzifier()) {
                (false, _) => f64::NAN,
                (true, Defuzzifier::WeightedAverage) => s / w,
                (true, Defuzzifier::WeightedSum) => s,
            };
            let got = sys.eval(x0, x1);
            let scale = match sys.defuzzifier() {
                Defuzzifier::WeightedAverage => sabs / w,
                Defuzzifier::WeightedSum => sabs,
            };
            let ok = (want.is_nan() && got.is_nan()) || (got - want).abs() <= 1e-13 * scale;
            assert!(ok, "{}: ({x0}, {x1}): {got} vs {want}", sys.name());
        }
    }
}

#[test]
fn memberships_follow_the_documented_shapes() {
    let inf = f64::INFINITY;
    let tri = Membership::Triangle(0.0, 1.0, 3.0);
    assert_eq!(tri.eval(0.5), 0.5);
    assert_eq!(tri.eval(2.0), 0.5);
    assert_eq!(tri.eval(1.0), 1.0);
    assert_eq!(tri.eval(-0.1), 0.0);
    assert_eq!(tri.eval(3.0), 0.0);
    // a == b: a right half-triangle, 1 at the vertex.
    let half = Membership::Triangle(1.0, 1.0, 2.0);
    assert_eq!(half.eval(1.0), 1.0);
    assert_eq!(half.eval(0.999), 0.0);
    assert_eq!(half.eval(1.5), 0.5);
    // a == b == c: a spike.
    let spike = Membership::Triangle(1.0, 1.0, 1.0);
    assert_eq!((spike.eval(1.0), spike.eval(1.0 + 1e-12)), (1.0, 0.0));
    // Shoulders.
    let left = Membership::Trapezoid(-inf, -inf, 0.0, 1.0);
    assert_eq!(left.eval(-1e300), 1.0);
    assert_eq!(left.eval(f64::NEG_INFINITY), 1.0);
    assert_eq!(left.eval(0.25), 0.75);
    assert_eq!(left.eval(1.0), 0.0);
    let right = Membership::Trapezoid(0.0, 1.0, inf, inf);
    assert_eq!(right.eval(1e300), 1.0);
    assert_eq!(right.eval(inf), 1.0);
    assert_eq!(right.eval(0.25), 0.25);
    let rect = Membership::Trapezoid(0.0, 0.0, 1.0, 1.0);
    assert_eq!(
        (rect.eval(0.0), rect.eval(1.0), rect.eval(1.0 + 1e-9)),
        (1.0, 1.0, 0.0)
    );
    let g = Membership::Gaussian { mean: 1.0, sd: 2.0 };
    // gaussmf: exp(−(x − c)² / (2 sd²)): one sd away is exp(−1/2).
    assert!((g.eval(3.0) - (-0.5f64).exp()).abs() < 1e-16);
    assert!(g.eval(f64::NAN).is_nan());
}

/// Small random edits of a valid file: delete, duplicate or swap lines, change characters,
/// truncate. Each applied at a position derived from the seed.
fn mutate(text: &str, seeds: &[(u8, u32, u8)]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut tail = None;
    for &(op, at, byte) in seeds {
        if lines.is_empty() {
            break;
        }
        let i = at as usize % lines.len();
        match op % 6 {
            0 => {
                lines.remove(i);
            }
            1 => {
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            2 => {
                let j = (at as usize / 7) % lines.len();
                lines.swap(i, j);
            }
            3 | 4 => {
                let l = &mut lines[i];
                let chars: Vec<char> = l.chars().collect();
                if !chars.is_empty() {
                    let k = (at as usize / 3) % chars.len();
                    let c = [
                        ' ', '#', '%', ':', '=', '\'', '[', ']', ',', '(', ')', '-', '.', 'e', '0',
                        '9', 'x', '\u{e9}', '\t', '\u{0}',
                    ][byte as usize % 20];
                    let mut s: String = chars[..k].iter().collect();
                    if op % 6 == 3 {
                        s.push(c);
                        s.extend(&chars[k + 1..]);
                    } else {
                        s.push(c);
                        s.extend(&chars[k..]);
                    }
                    *l = s;
                }
            }
            _ => tail = Some(at as usize),
        }
    }
    let s = lines.join("\n");
    match tail {
        Some(n) if !s.is_empty() => {
            let mut cut = n % s.len();
            while !s.is_char_boundary(cut) {
                cut -= 1;
            }
            s[..cut].to_string()
        }
        _ => s,
    }
}

fn check_mutant(
    parse: fn(&str) -> Result<SugenoSystem, FisError>,
    write: fn(&SugenoSystem, &[String]) -> String,
    text: &str,
) {
    match parse(text) {
        Ok(sys) => {
            // Whatever is accepted is a valid system that round-trips.
            let again = write(&sys, &[]);
            assert_eq!(parse(&again).unwrap(), sys);
        }
        Err(e) => {
            assert!(!e.message.is_empty());
            assert!(
                e.line >= 1 && e.line <= text.lines().count().max(1),
                "{e} in\n{text}"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn mutated_files_never_panic(seeds in prop::collection::vec((any::<u8>(), any::<u32>(), any::<u8>()), 1..6)) {
        for text in [fll_text(), fnn_fll_text()] {
            check_mutant(parse_fll, SugenoSystem::to_fll, &mutate(&text, &seeds));
        }
        let fis = fis_text();
        check_mutant(parse_fis, SugenoSystem::to_fis, &mutate(&fis, &seeds));
    }

    #[test]
    fn arbitrary_text_never_panics(s in "\\PC{0,300}") {
        let _ = parse_fll(&s);
        let _ = parse_fis(&s);
        let _ = parse_fll(&format!("Engine: e\nInputVariable: a\n{s}"));
        let _ = parse_fis(&format!("[System]\n{s}\n[Rules]\n{s}"));
    }
}

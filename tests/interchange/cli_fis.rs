//! Interchange through the built binary (issue 12): `armlab fis` writes the fuzzy controller and
//! the FNNs as `.fll` and `.fis` files, which fuzzylite's own command evaluates as armlab does;
//! a preset reads a fuzzy controller back with `[fuzzy] file`; export → import → export gives the
//! same files and the same run, bit for bit; what cannot be represented is refused with the file,
//! the line and the feature.

use crate::fuzzylite;

use std::path::{Path, PathBuf};

use armlab::fis::{parse_fis, parse_fll};
use armlab::preset;
use armlab::sim::controller::fuzzy_fnn::FuzzyFnn;
use armlab::sim::fnn::{Fnn, Gradients};
use armlab::sim::{ControllerKind, Lab};
use assert_cmd::Command;
use serde_json::Value;

fn armlab() -> Command {
    Command::cargo_bin("armlab").unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn scenario(stem: &str) -> armlab::sim::Scenario {
    preset::parse(preset::builtin(stem).unwrap()).unwrap()
}

/// Names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// `armlab fis PRESET ARGS… --out DIR`, which must succeed; returns what it printed.
fn export(preset: &str, args: &[&str], dir: &Path) -> String {
    let out = armlab()
        .arg("fis")
        .arg(preset)
        .args(args)
        .arg("--out")
        .arg(dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "armlab fis {preset} {args:?}: {}",
        text(&out.stderr)
    );
    assert!(out.stderr.is_empty(), "{}", text(&out.stderr));
    text(&out.stdout)
}

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The preset `stem`'s built-in text with `[fuzzy] file = "<file>"` added, written as
/// `dir/<stem>.toml` (the same stem, so the same comments in the files it exports).
fn importing(dir: &Path, stem: &str, file: &str) -> PathBuf {
    let t = preset::builtin(stem).unwrap();
    let at = t.find("[fuzzy]\n").expect("a [fuzzy] table") + "[fuzzy]\n".len();
    let text = format!("{}file = {file:?}\n{}", &t[..at], &t[at..]);
    let path = dir.join(format!("{stem}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

/// `armlab run ARGS… --json`, parsed; exit 0 required.
fn run_json(args: &[&str], cwd: Option<&Path>) -> Value {
    let mut cmd = armlab();
    cmd.arg("run").args(args).arg("--json");
    if let Some(d) = cwd {
        cmd.current_dir(d);
    }
    let out = cmd.output().unwrap();
    assert!(out.status.success(), "run {args:?}: {}", text(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The networks of `stem` after `steps` steps of fuzzy + FNN.
fn nets_after(stem: &str, steps: Option<u64>) -> [Fnn; 2] {
    let mut s = scenario(stem);
    s.lab.controllers = vec![ControllerKind::FuzzyFnn];
    let mut lab = Lab::new(s);
    match steps {
        None => lab.run_to_end(|_| {}),
        Some(n) => while lab.steps_taken() < n && lab.step().is_some() {},
    }
    lab.controller::<FuzzyFnn>(ControllerKind::FuzzyFnn)
        .unwrap()
        .fnn()
        .clone()
}

const SIX: [&str; 6] = [
    "case1-m2-3-fnn1.fis",
    "case1-m2-3-fnn1.fll",
    "case1-m2-3-fnn2.fis",
    "case1-m2-3-fnn2.fll",
    "case1-m2-3-fuzzy.fis",
    "case1-m2-3-fuzzy.fll",
];

#[test]
fn fis_writes_three_systems_per_format_named_by_the_stem() {
    let dir = tempfile::tempdir().unwrap();
    let said = export("case1-m2-3", &[], dir.path());
    assert_eq!(names(dir.path()), SIX);
    assert_eq!(said.lines().count(), 6, "{said}");
    assert!(said.lines().all(|l| l.starts_with("wrote ")), "{said}");
    for (fmt, ext) in [("fll", ".fll"), ("fis", ".fis")] {
        let d = tempfile::tempdir().unwrap();
        export("case1-m2-3", &["--format", fmt], d.path());
        let want: Vec<&str> = SIX.iter().copied().filter(|n| n.ends_with(ext)).collect();
        assert_eq!(names(d.path()), want, "--format {fmt}");
    }
    // What they hold: the built-in controller in real units, the untrained networks.
    let scn = scenario("case1-m2-3");
    let fuzzy = scn.ctl.fuzzy.system().unwrap();
    let fresh = Fnn::new(&scn.ctl.fnn);
    for (name, parse) in [
        ("case1-m2-3-fuzzy.fll", parse_fll as fn(&str) -> _),
        ("case1-m2-3-fuzzy.fis", parse_fis),
    ] {
        let t = read(dir.path(), name);
        assert_eq!(parse(&t).unwrap(), fuzzy, "{name}");
        let version = format!("armlab {}", env!("CARGO_PKG_VERSION"));
        let head: String = t.lines().take(4).collect::<Vec<_>>().join("\n");
        for want in [
            version.as_str(),
            "case1-m2-3",
            "Case 1, m2 = 3 kg",
            "T = 0 s",
        ] {
            assert!(head.contains(want), "{name} lacks {want:?}:\n{head}");
        }
    }
    for j in 0..2 {
        let want = fresh
            .system()
            .unwrap()
            .with_name(format!("armlab_fnn{}", j + 1))
            .unwrap();
        let t = read(dir.path(), &format!("case1-m2-3-fnn{}.fll", j + 1));
        assert_eq!(parse_fll(&t).unwrap(), want);
        assert!(
            t.lines()
                .next()
                .unwrap()
                .contains(&format!("joint {}", j + 1))
        );
        let t = read(dir.path(), &format!("case1-m2-3-fnn{}.fis", j + 1));
        assert_eq!(parse_fis(&t).unwrap(), want);
    }
}

#[test]
fn fnns_at_the_end_are_the_trained_ones_and_differ_from_t0() {
    let (zero, mid, end) = (
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
    );
    export("case1-m2-3", &["--at", "0"], zero.path());
    export("case1-m2-3", &["--at", "12.5"], mid.path());
    export("case1-m2-3", &["--at", "end"], end.path());
    let trained = nets_after("case1-m2-3", None);
    let halfway = nets_after("case1-m2-3", Some(12_500));
    for j in 0..2 {
        let name = format!("case1-m2-3-fnn{}.fll", j + 1);
        let (a, b, c) = (
            read(zero.path(), &name),
            read(mid.path(), &name),
            read(end.path(), &name),
        );
        let (sa, sb, sc) = (
            parse_fll(&a).unwrap(),
            parse_fll(&b).unwrap(),
            parse_fll(&c).unwrap(),
        );
        assert_ne!(sa, sc, "{name}: learning changed nothing");
        assert_ne!(sb, sc, "{name}");
        assert!(sc.same_function(&trained[j].system().unwrap()));
        assert!(sb.same_function(&halfway[j].system().unwrap()));
        assert!(c.contains("T = 30 s (the end of the run)"), "{c}");
        assert!(b.contains("T = 12.5 s"), "{b}");
    }
    // The fuzzy controller does not learn: only its comment says another T.
    let strip = |t: String| -> String {
        t.lines()
            .filter(|l| !l.starts_with('#'))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(
        strip(read(zero.path(), "case1-m2-3-fuzzy.fll")),
        strip(read(end.path(), "case1-m2-3-fuzzy.fll"))
    );
}

#[test]
fn exported_files_evaluate_in_fuzzylite_as_in_armlab() {
    if !fuzzylite::fuzzylite_present() {
        return;
    }
    let scn = scenario("case1-m2-3");
    let p = scn.ctl.fuzzy.clone();
    for (at, nets) in [
        ("0", [Fnn::new(&scn.ctl.fnn), Fnn::new(&scn.ctl.fnn)]),
        ("end", nets_after("case1-m2-3", None)),
    ] {
        let dir = tempfile::tempdir().unwrap();
        export("case1-m2-3", &["--at", at], dir.path());
        let pair = |stem: &str| {
            let fll = read(dir.path(), &format!("{stem}.fll"));
            let fis = read(dir.path(), &format!("{stem}.fis"));
            let sys = parse_fll(&fll).unwrap();
            assert_eq!(parse_fis(&fis).unwrap(), sys, "{stem}");
            (fll, fis, sys)
        };
        let (fll, fis, sys) = pair("case1-m2-3-fuzzy");
        let own = |em: f64, dem: f64| p.eval(em, dem);
        let rep = fuzzylite::check_texts(&format!("fuzzy at {at}"), &sys, &fll, &fis, Some(&own));
        assert!(rep.clean >= rep.points - 1000, "{rep:?}");
        for (j, net) in nets.iter().enumerate() {
            let (fll, fis, sys) = pair(&format!("case1-m2-3-fnn{}", j + 1));
            let own = |em: f64, dem: f64| net.forward(em, dem, &mut Gradients::default());
            let what = format!("fnn{} at {at}", j + 1);
            let rep = fuzzylite::check_texts(&what, &sys, &fll, &fis, Some(&own));
            assert!(rep.clean * 2 >= rep.points, "{what}: {rep:?}");
        }
    }
}

#[test]
fn export_import_export_gives_the_same_files_and_the_paper_runs_bit_for_bit() {
    for stem in preset::TABLED {
        let first = tempfile::tempdir().unwrap();
        export(stem, &["--at", "end"], first.path());
        let reference = run_json(&[stem], None);
        for ext in ["fll", "fis"] {
            let presets = tempfile::tempdir().unwrap();
            let file = first.path().join(format!("{stem}-fuzzy.{ext}"));
            let copy = importing(presets.path(), stem, file.to_str().unwrap());
            let copy = copy.to_str().unwrap();
            // The same files again, byte for byte.
            let again = tempfile::tempdir().unwrap();
            export(copy, &["--at", "end"], again.path());
            assert_eq!(names(again.path()), names(first.path()));
            for n in names(first.path()) {
                assert!(
                    read(first.path(), &n) == read(again.path(), &n),
                    "{stem} via .{ext}: {n} differs"
                );
            }
            // The same run: every measure of every controller, bit for bit (JSON numbers are
            // printed exactly), and the rule usage.
            let imported = run_json(&[copy], None);
            assert_eq!(
                imported["controllers"], reference["controllers"],
                "{stem} via .{ext}"
            );
            assert!(reference["controllers"]["fuzzy_fnn"]["msse"][0].is_number());
            // The report names the file it read.
            let named = imported["params"]["fuzzy"]["file"].as_str().unwrap();
            assert!(Path::new(named).is_absolute(), "{named}");
            assert!(named.ends_with(&format!("{stem}-fuzzy.{ext}")), "{named}");
            assert!(reference["params"]["fuzzy"].get("file").is_none());
        }
    }
}

#[test]
fn set_reads_the_file_relative_to_the_current_folder() {
    let dir = tempfile::tempdir().unwrap();
    export("case1-m2-3", &["--format", "fis"], dir.path());
    let with = run_json(
        &["case1-m2-3", "--set", "fuzzy.file=case1-m2-3-fuzzy.fis"],
        Some(dir.path()),
    );
    let without = run_json(&["case1-m2-3"], None);
    // The same run; an imported rule base is not the paper's controller, so fuzzy + FNN's
    // paper row goes (computed torque's stays) and the report names the key.
    let (mut with_c, mut without_c) = (with["controllers"].clone(), without["controllers"].clone());
    assert!(with_c["fuzzy_fnn"]["paper"].is_null());
    assert!(!without_c["fuzzy_fnn"]["paper"].is_null());
    with_c["fuzzy_fnn"]["paper"] = serde_json::Value::Null;
    without_c["fuzzy_fnn"]["paper"] = serde_json::Value::Null;
    assert_eq!(with_c, without_c);
    assert_eq!(with["changed"][0]["key"], "fuzzy.file");
    let named = with["params"]["fuzzy"]["file"].as_str().unwrap();
    let want = dir
        .path()
        .canonicalize()
        .unwrap()
        .join("case1-m2-3-fuzzy.fis");
    assert_eq!(Path::new(named).canonicalize().unwrap(), want);
    // An empty value goes back to the built-in table.
    let back = run_json(
        &[
            "case1-m2-3",
            "--set",
            "fuzzy.file=case1-m2-3-fuzzy.fis",
            "--set",
            "fuzzy.file=",
        ],
        Some(dir.path()),
    );
    assert!(back["params"]["fuzzy"].get("file").is_none());
}

#[test]
fn another_controller_from_a_file_runs_through_the_general_evaluator() {
    // The preset's own rules listed in reverse order: the same function, and since each pair of
    // labels has one rule, the built-in table's (same_rule_map), so the run is the built-in one;
    // a minimum-AND variant is another controller altogether, which SugenoSystem::eval runs.
    let dir = tempfile::tempdir().unwrap();
    export("case1-m2-3", &["--format", "fll"], dir.path());
    let fll = read(dir.path(), "case1-m2-3-fuzzy.fll");
    let (head, rules) = fll.split_at(fll.find("  rule: ").unwrap());
    let mut reversed: Vec<&str> = rules.lines().collect();
    reversed.reverse();
    let reversed = format!("{head}{}\n", reversed.join("\n"));
    std::fs::write(dir.path().join("reversed.fll"), &reversed).unwrap();
    std::fs::write(
        dir.path().join("minimum.fll"),
        fll.replace("conjunction: AlgebraicProduct", "conjunction: Minimum"),
    )
    .unwrap();
    let builtin = run_json(&["case1-m2-3"], None);
    let rev = run_json(
        &["case1-m2-3", "--set", "fuzzy.file=reversed.fll"],
        Some(dir.path()),
    );
    let min = run_json(
        &["case1-m2-3", "--set", "fuzzy.file=minimum.fll"],
        Some(dir.path()),
    );
    let msse = |v: &Value, k: &str, j: usize| v["controllers"][k]["msse"][j].as_f64().unwrap();
    for k in ["fuzzy_fnn"] {
        for j in 0..2 {
            let (a, b) = (msse(&builtin, k, j), msse(&rev, k, j));
            assert!(
                (a - b).abs() <= 1e-6 * a.abs(),
                "{k} joint {}: {a} vs {b}",
                j + 1
            );
            assert_ne!(msse(&min, k, j), a, "{k} joint {}", j + 1);
        }
    }
    // Computed torque has no fuzzy controller: untouched.
    assert_eq!(
        rev["controllers"]["computed_torque"],
        builtin["controllers"]["computed_torque"]
    );
    // Rule usage is counted on the file's rules (49, named as in the file).
    let fired = rev["controllers"]["fuzzy_fnn"]["rules"][0]["fired"]
        .as_array()
        .unwrap();
    assert!(!fired.is_empty());
    assert!(
        fired
            .iter()
            .all(|r| r["rule"].as_str().unwrap().contains(" → "))
    );
    // The text table says which fuzzy controller its numbers come from; the built-in's does not.
    let table = |args: &[&str]| {
        let out = armlab()
            .arg("run")
            .args(args)
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", text(&out.stderr));
        text(&out.stdout)
    };
    let imported = table(&["case1-m2-3", "--set", "fuzzy.file=minimum.fll"]);
    let said = imported
        .lines()
        .find(|l| l.starts_with("fuzzy controller: "))
        .unwrap_or_else(|| panic!("{imported}"));
    assert!(
        said.ends_with("minimum.fll (imported, in place of the built-in table)"),
        "{said}"
    );
    assert!(!table(&["case1-m2-3"]).contains("fuzzy controller:"));
}

#[test]
fn an_export_sidecar_of_an_imported_run_replays_it() {
    // The file relative to the preset's folder: ../x from a sibling folder.
    let root = tempfile::tempdir().unwrap();
    let (p, x, out) = (
        root.path().join("p"),
        root.path().join("x"),
        root.path().join("out"),
    );
    for d in [&p, &x, &out] {
        std::fs::create_dir(d).unwrap();
    }
    export("nominal", &["--format", "fll"], &x);
    let copy = importing(&p, "nominal", "../x/nominal-fuzzy.fll");
    let ran = armlab()
        .args(["run", copy.to_str().unwrap(), "--json", "--export"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(ran.status.success(), "{}", text(&ran.stderr));
    let mut ran: Value = serde_json::from_slice(&ran.stdout).unwrap();
    // `run --json` has the rule usage, a replay's JSON the measures only.
    let rules = ran["controllers"]["fuzzy_fnn"]
        .as_object_mut()
        .unwrap()
        .remove("rules");
    assert!(rules.is_some_and(|r| r[0]["fired"].is_array()));
    let sidecar = out.join("nominal.meta.json");
    let replayed = armlab()
        .arg("replay")
        .arg(&sidecar)
        .arg("--json")
        .output()
        .unwrap();
    assert!(replayed.status.success(), "{}", text(&replayed.stderr));
    let replayed: Value = serde_json::from_slice(&replayed.stdout).unwrap();
    assert_eq!(ran["controllers"], replayed["controllers"]);
    // Without the file, the replay is refused, naming it, rather than run the built-in table.
    std::fs::remove_file(x.join("nominal-fuzzy.fll")).unwrap();
    let refused = armlab().arg("replay").arg(&sidecar).output().unwrap();
    assert_eq!(refused.status.code(), Some(2));
    let err = text(&refused.stderr);
    assert!(
        err.contains("fuzzy.file") && err.contains("nominal-fuzzy.fll"),
        "{err}"
    );
}

#[test]
fn fis_refuses_bad_targets_times_and_formats_writing_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let refuse = |args: &[&str], msg: &str| {
        let out = armlab().arg("fis").args(args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(out.stdout.is_empty());
        let err = text(&out.stderr);
        assert!(err.contains(msg), "{args:?}: {err}");
    };
    let d = dir.path().to_str().unwrap();
    let missing = dir.path().join("nope");
    let missing = missing.to_str().unwrap();
    refuse(&["case1-m2-3", "--out", missing], "no such folder");
    refuse(&["case1-m2-3", "--out", d, "--at", "31"], "outside the run");
    refuse(&["case1-m2-3", "--out", d, "--at", "-1"], "outside the run");
    refuse(
        &["case1-m2-3", "--out", d, "--at", "soon"],
        "expected a time",
    );
    refuse(
        &["case1-m2-3", "--out", d, "--at", "nan"],
        "outside the run",
    );
    refuse(&["case1-m2-3", "--out", d, "--format", "xml"], "xml");
    refuse(&["no-such-preset", "--out", d], "no such file");
    assert!(names(dir.path()).is_empty(), "{:?}", names(dir.path()));
    // Never clobbering: one file in the way stops all six.
    std::fs::write(dir.path().join("case1-m2-3-fnn2.fis"), "mine").unwrap();
    refuse(&["case1-m2-3", "--out", d], "already exists");
    assert_eq!(names(dir.path()), ["case1-m2-3-fnn2.fis"]);
    assert_eq!(read(dir.path(), "case1-m2-3-fnn2.fis"), "mine");
    // --force replaces it.
    export("case1-m2-3", &["--force"], dir.path());
    assert_eq!(names(dir.path()), SIX);
    // A diverging fuzzy + FNN has no networks to export at the end.
    let out = armlab()
        .args(["fis", "diverge-demo", "--at", "end", "--out"])
        .arg(missing_free(&dir))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("diverged"));
}

/// An empty folder inside `dir`.
fn missing_free(dir: &tempfile::TempDir) -> PathBuf {
    let d = dir.path().join("empty");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A preset importing each unsupported feature, or a malformed or missing file, is refused by
/// `armlab run` with exit 2, naming the preset, the key, the file, the line and the feature;
/// nothing runs (stdout stays empty).
#[test]
fn imports_of_unsupported_features_and_malformed_files_exit_2_located() {
    let dir = tempfile::tempdir().unwrap();
    export("nominal", &["--format", "both"], dir.path());
    let fll = read(dir.path(), "nominal-fuzzy.fll");
    let fis = read(dir.path(), "nominal-fuzzy.fis");
    let line_of = |text: &str, needle: &str| {
        1 + text
            .lines()
            .position(|l| l.contains(needle))
            .unwrap_or_else(|| panic!("{needle:?} not in the export"))
    };
    let first_fll_rule = "rule: if em is NB and dem is NB then tau_f is NB";
    let first_fis_rule = "1 1, 1 (1) : 1";
    // (file name, its text, the line the message must name, what the message must say)
    let cases: Vec<(&str, String, Option<usize>, &str)> = vec![
        (
            "mamdani.fll",
            fll.replace("WeightedAverage TakagiSugeno", "Centroid 100"),
            Some(line_of(&fll, "defuzzifier:")),
            "Mamdani",
        ),
        (
            "linear.fll",
            fll.replace("term: NB Constant -300.0", "term: NB Linear 1 2 3"),
            Some(line_of(&fll, "term: NB Constant")),
            "linear consequents",
        ),
        (
            "or.fll",
            fll.replace(first_fll_rule, &first_fll_rule.replace(" and ", " or ")),
            Some(line_of(&fll, first_fll_rule)),
            "OR rules",
        ),
        (
            "hedge.fll",
            fll.replace(
                first_fll_rule,
                &first_fll_rule.replace("is NB and", "is very NB and"),
            ),
            Some(line_of(&fll, first_fll_rule)),
            "hedge 'very'",
        ),
        (
            "mamdani.fis",
            fis.replace("Type='sugeno'", "Type='mamdani'"),
            Some(line_of(&fis, "Type=")),
            "Mamdani",
        ),
        (
            "three.fis",
            fis.replace("NumInputs=2", "NumInputs=3"),
            Some(line_of(&fis, "NumInputs=")),
            "only two-input",
        ),
        (
            "or.fis",
            fis.replacen(first_fis_rule, "1 1, 1 (1) : 2", 1),
            Some(line_of(&fis, first_fis_rule)),
            "OR rules",
        ),
        (
            "linear.fis",
            fis.replacen("'constant',[-300.0]", "'linear',[1 2 3]", 1),
            Some(line_of(&fis, "'constant',[-300.0]")),
            "linear consequents",
        ),
        (
            "rule.fis",
            fis.replacen(first_fis_rule, "1 1 1, 1 (1) : 1", 1),
            Some(line_of(&fis, first_fis_rule)),
            "2 input indices",
        ),
        (
            "garbage.fis",
            "garbage here\n".into(),
            Some(1),
            "does not belong to any section",
        ),
        ("cr-only.fll", fll.replace('\n', "\r"), Some(1), "lone CR"),
        (
            "bom.fis",
            format!("\u{feff}{fis}"),
            Some(1),
            "byte-order mark",
        ),
        (
            "no-rules.fll",
            fll.lines()
                .filter(|l| !l.trim_start().starts_with("rule:"))
                .map(|l| format!("{l}\n"))
                .collect(),
            None,
            "no rules",
        ),
        ("missing.fll", String::new(), None, "cannot read"),
    ];
    for (name, body, line, what) in cases {
        if name != "missing.fll" {
            assert_ne!(body, fll, "{name}: the mutation did not apply");
            assert_ne!(body, fis, "{name}: the mutation did not apply");
            std::fs::write(dir.path().join(name), body).unwrap();
        }
        let preset = importing(dir.path(), "nominal", name);
        let out = armlab().arg("run").arg(&preset).output().unwrap();
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(out.stdout.is_empty(), "{name}: ran anyway");
        assert!(
            err.contains("nominal.toml") && err.contains("fuzzy.file") && err.contains(name),
            "{name}: {err}"
        );
        if let Some(n) = line {
            assert!(
                err.contains(&format!("line {n}:")),
                "{name}: line {n}: {err}"
            );
        }
        assert!(err.contains(what), "{name}: {what:?}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
    }
}

/// The workbench's surface panel names an imported file whole, at 120×40 and 80×24, shortening
/// its own title rather than cutting the name at the border.
#[test]
fn the_surface_panel_names_an_imported_file_whole() {
    let dir = tempfile::tempdir().unwrap();
    export("nominal", &["--format", "fll"], dir.path());
    let preset = importing(dir.path(), "nominal", "nominal-fuzzy.fll");
    for size in ["120x40", "80x24"] {
        let out = armlab()
            .arg("frame")
            .arg(&preset)
            .args(["--at", "1", "--focus", "surface", "--size", size])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", text(&out.stderr));
        let frame = text(&out.stdout);
        let title = frame
            .lines()
            .find(|l| l.contains("τf(em, ėm)"))
            .unwrap_or_else(|| panic!("{size}: no surface title\n{frame}"));
        assert!(title.contains("· nominal-fuzzy.fll─"), "{size}: {title}");
    }
}

/// A named pipe or a device given as the fuzzy file is refused at once (exit 2, naming what it
/// is), never opened: opening a FIFO would wait for a writer forever.
#[test]
fn a_fifo_or_a_device_as_the_fuzzy_file_is_refused_not_waited_on() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe.fll");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success());
    std::os::unix::fs::symlink("/dev/zero", dir.path().join("zero.fis")).unwrap();
    for (name, what) in [("pipe.fll", "a named pipe"), ("zero.fis", "a device")] {
        let out = armlab()
            .args(["run", "case1-m2-3", "--set"])
            .arg(format!("fuzzy.file={name}"))
            .current_dir(dir.path())
            .timeout(std::time::Duration::from_secs(60))
            .output()
            .unwrap();
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(name) && err.contains(what), "{name}: {err}");
    }
}

/// A sidecar records the digest of the fuzzy file its run read: replaying it (`replay`, or
/// `run` on the sidecar) after the file was edited is refused, naming the file and both
/// digests, instead of running another controller under the old run's name.
#[test]
fn a_replay_after_the_fuzzy_file_changed_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (x, out) = (dir.path().join("x"), dir.path().join("out"));
    std::fs::create_dir(&x).unwrap();
    std::fs::create_dir(&out).unwrap();
    export("nominal", &["--format", "fll"], &x);
    let preset = importing(dir.path(), "nominal", "x/nominal-fuzzy.fll");
    let ran = armlab()
        .arg("run")
        .arg(&preset)
        .arg("--export")
        .arg(&out)
        .output()
        .unwrap();
    assert!(ran.status.success(), "{}", text(&ran.stderr));
    let sidecar = out.join("nominal.meta.json");
    let meta: Value = serde_json::from_slice(&std::fs::read(&sidecar).unwrap()).unwrap();
    let recorded = meta["initial_params"]["fuzzy"]["file_digest"]
        .as_str()
        .expect("the sidecar records the digest")
        .to_string();
    assert!(
        recorded.starts_with("fnv1a64:") && recorded.len() == 24,
        "{recorded}"
    );
    // Unchanged, it replays.
    let again = armlab().arg("replay").arg(&sidecar).output().unwrap();
    assert!(again.status.success(), "{}", text(&again.stderr));
    // One constant edited: refused by replay and by run alike.
    let file = x.join("nominal-fuzzy.fll");
    let body = read(&x, "nominal-fuzzy.fll");
    let edited = body.replacen("Constant 300.0", "Constant 250.0", 1);
    assert_ne!(edited, body);
    std::fs::write(&file, edited).unwrap();
    for cmd in ["replay", "run"] {
        let refused = armlab().arg(cmd).arg(&sidecar).output().unwrap();
        let err = text(&refused.stderr);
        assert_eq!(refused.status.code(), Some(2), "{cmd}: {err}");
        assert!(refused.stdout.is_empty(), "{cmd} ran");
        assert!(
            err.contains("nominal-fuzzy.fll")
                && err.contains("has changed")
                && err.contains(&recorded),
            "{cmd}: {err}"
        );
    }
    // The preset itself (no digest in it) runs the file as it is now.
    let now = armlab().arg("run").arg(&preset).output().unwrap();
    assert!(now.status.success(), "{}", text(&now.stderr));
}

/// `fuzzy.labels` is not used with a file: a 9-label export imported into a preset that says 7
/// runs as the 9-label table does, bit for bit, and its rule usage counts the file's 81 rules.
#[test]
fn an_import_is_the_table_of_its_own_label_count() {
    let dir = tempfile::tempdir().unwrap();
    export(
        "case1-m2-3",
        &["--format", "fll", "--set", "fuzzy.labels=9"],
        dir.path(),
    );
    let nine = run_json(&["case1-m2-3", "--set", "fuzzy.labels=9"], None);
    let imported = run_json(
        &["case1-m2-3", "--set", "fuzzy.file=case1-m2-3-fuzzy.fll"],
        Some(dir.path()),
    );
    assert_eq!(imported["params"]["fuzzy"]["labels"], 7);
    for k in ["fuzzy_fnn", "computed_torque"] {
        for m in ["msse", "mse", "msat", "ts", "clamped_steps"] {
            assert_eq!(
                imported["controllers"][k][m], nine["controllers"][k][m],
                "{k} {m}"
            );
        }
    }
    let rules = &imported["controllers"]["fuzzy_fnn"]["rules"][0];
    let n = rules["fired"].as_array().unwrap().len() + rules["never"].as_array().unwrap().len();
    assert_eq!(n, 81);
    assert_eq!(rules, &nine["controllers"]["fuzzy_fnn"]["rules"][0]);
}

/// A large Ge puts the fuzzy controller's vertices within reach of fuzzylite's 1e-6 tolerance:
/// the files are written (exact as ever), and a warning after the results says where fuzzylite
/// will differ. The paper's gains give none (`export` requires an empty stderr).
#[test]
fn vertices_close_to_fuzzylites_tolerance_are_warned_about() {
    let dir = tempfile::tempdir().unwrap();
    let out = armlab()
        .args([
            "fis",
            "case1-m2-3",
            "--format",
            "fll",
            "--set",
            "fuzzy.ge=1e4",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(text(&out.stdout).lines().count(), 3);
    let err = text(&out.stderr);
    let warnings: Vec<&str> = err.lines().collect();
    assert_eq!(warnings.len(), 1, "{err}");
    assert!(
        warnings[0].starts_with("warning: armlab_fuzzy: input em: vertices 3.333e-5 apart"),
        "{err}"
    );
    export("case1-m2-3", &["--format", "fll", "--force"], dir.path());
}

/// An imported controller that leaves part of the window uncovered (no rule fires there, τf is
/// undefined) is drawn there with its own glyph, named in the legend, never as a colour of the
/// scale (which would read as some torque, 0 for the middle of the ramp).
#[test]
fn the_surface_marks_where_no_rule_fires() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("gap.fll"), GAP_FLL).unwrap();
    // A run that reaches the gap stops there, saying so: at t = 0, joint 2's ėm is 0, where
    // neither A nor B holds.
    let ran = armlab()
        .args(["run", "case1-m2-3", "--json", "--set", "fuzzy.file=gap.fll"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(ran.status.code(), Some(3), "{}", text(&ran.stderr));
    let rep: Value = serde_json::from_slice(&ran.stdout).unwrap();
    let cause = &rep["controllers"]["fuzzy_fnn"]["status"]["cause"];
    assert_eq!(cause["kind"], "no_rule_fires", "{cause}");
    assert_eq!(cause["joint"], 2, "{cause}");
    assert!(
        text(&ran.stderr).contains("no rule of the fuzzy controller fires at em = "),
        "{}",
        text(&ran.stderr)
    );
    let out = armlab()
        .args(["frame", "case1-m2-3", "--at", "0", "--focus", "surface"])
        .args(["--size", "80x24", "--set", "fuzzy.file=gap.fll"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let frame = text(&out.stdout);
    assert!(frame.contains("× no rule"), "{frame}");
    // In the narrower 120×40 column too (the ramp gives way to the note).
    let wide = armlab()
        .args(["frame", "case1-m2-3", "--at", "0", "--size", "120x40"])
        .args(["--set", "fuzzy.file=gap.fll"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(
        text(&wide.stdout).contains("N·m × no rule"),
        "{}",
        text(&wide.stdout)
    );
    // The band 0 < ėm < 0.1 rad/s is uncovered: whole rows of ×, and rows of the ramp too.
    let rows: Vec<&str> = frame
        .lines()
        .filter(|l| l.starts_with('│') && l.contains('×') && !l.contains("no rule"))
        .collect();
    assert!(
        rows.iter()
            .any(|l| l.chars().filter(|&c| c == '×').count() >= 60),
        "{frame}"
    );
    assert!(
        frame
            .lines()
            .any(|l| l.contains('█') && l.contains('▁') && !l.contains("N·m")),
        "{frame}"
    );
}

/// A controller that leaves the band 0 ≤ ėm ≤ 0.1 rad/s uncovered (and em = 0): no rule fires
/// there.
const GAP_FLL: &str = "\
Engine: gap
InputVariable: em
  enabled: true
  range: -0.02 0.02
  lock-range: false
  term: LO Trapezoid -inf -inf -0.01 0.0
  term: HI Trapezoid 0.0 0.01 inf inf
InputVariable: dem
  enabled: true
  range: -0.3 0.3
  lock-range: false
  term: A Trapezoid -inf -inf -0.1 0.0
  term: B Trapezoid 0.1 0.2 inf inf
OutputVariable: tau_f
  enabled: true
  range: -100.0 100.0
  lock-range: false
  aggregation: none
  defuzzifier: WeightedAverage TakagiSugeno
  default: nan
  lock-previous: false
  term: N Constant -100.0
  term: P Constant 100.0
RuleBlock: rules
  enabled: true
  conjunction: AlgebraicProduct
  disjunction: none
  implication: none
  activation: General
  rule: if em is LO and dem is A then tau_f is N
  rule: if em is HI and dem is A then tau_f is P
  rule: if em is LO and dem is B then tau_f is N
  rule: if em is HI and dem is B then tau_f is P
";

/// A diverged controller's mark in the measures table is whole at every size, with the paper's
/// values beside (it was cut to "di" at 120×40).
#[test]
fn the_diverged_mark_is_whole_at_every_size() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("gap.fll"), GAP_FLL).unwrap();
    for size in ["60x20", "80x24", "120x40", "200x50"] {
        let out = armlab()
            .args(["frame", "case1-m2-3", "--at", "3", "--focus", "metrics"])
            .args(["--size", size, "--set", "fuzzy.file=gap.fll"])
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", text(&out.stderr));
        let frame = text(&out.stdout);
        let row = frame
            .lines()
            .find(|l| l.contains("│FF 1") || l.contains("│fuzzy + FNN     1"))
            .unwrap_or_else(|| panic!("{size}: no fuzzy + FNN row\n{frame}"));
        assert!(row.contains(" diverged "), "{size}: {row}");
    }
}

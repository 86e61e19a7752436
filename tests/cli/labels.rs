//! Honest labels (issue 20 item 1, issue 24 item 15) and names (issue 20 item 11) through the
//! built binary: a run changed from its preset says what differs and carries the paper's values
//! only when it is the paper's case, in `run` (text and JSON), `frame`, `figures` and `replay`;
//! a replay exports under the preset's stem.

use std::path::Path;

use crate::bin::armlab_in as armlab;

fn here(args: &[&str]) -> String {
    armlab(args, Path::new("."))
}

fn json(args: &[&str]) -> serde_json::Value {
    serde_json::from_str(&here(args)).unwrap()
}

fn tmp(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new().prefix(name).tempdir().unwrap()
}

const KINDS: [&str; 2] = ["fuzzy_fnn", "computed_torque"];

#[test]
fn run_text_of_another_payload_names_the_key_and_shows_no_paper_value() {
    let t = here(&["run", "case1-m2-3", "--set", "plant.m2=6"]);
    assert!(
        t.contains(
            "✎ changed from the preset: plant.m2 6 (preset 3) · no paper values for this case"
        ),
        "{t}"
    );
    // Table 2's values (2827.0, 2542.0, 8.000e-3) are not beside a 6 kg run.
    for v in ["2827.0", "2542.0", "8.000e-3", "paper: \""] {
        assert!(!t.contains(v), "{v} in\n{t}");
    }
    let plain = here(&["run", "case1-m2-3"]);
    assert!(!plain.contains('✎') && plain.contains("2827.0"), "{plain}");
}

#[test]
fn run_json_of_another_payload_has_null_paper_and_the_keys_that_differ() {
    let r = json(&["run", "case1-m2-3", "--set", "plant.m2=6", "--json"]);
    assert_eq!(
        r["changed"],
        serde_json::json!([{"key": "plant.m2", "value": "6", "preset": "3"}])
    );
    assert!(r["params"]["paper"].is_null());
    for k in KINDS {
        assert!(r["controllers"][k]["paper"].is_null(), "{k}");
    }
    let plain = json(&["run", "case1-m2-3", "--json"]);
    assert!(
        plain.get("changed").is_none(),
        "no key when nothing differs"
    );
}

#[test]
fn a_payload_the_paper_tables_shows_that_tables_row_and_the_same_measures() {
    let set = json(&["run", "case1-m2-3", "--set", "plant.m2=7", "--json"]);
    let seven = json(&["run", "case1-m2-7", "--json"]);
    assert_eq!(set["params"]["paper"]["table"], 3);
    for k in KINDS {
        let (a, b) = (&set["controllers"][k], &seven["controllers"][k]);
        assert_eq!(a["paper"], b["paper"], "{k}: Table 3's row");
        for m in ["msse", "mse", "msat", "ts", "clamped_steps"] {
            assert_eq!(a[m], b[m], "{k} {m}: the same run");
        }
    }
    let t = here(&["run", "case1-m2-3", "--set", "plant.m2=7"]);
    assert!(t.contains("paper: Table 3 is this case"), "{t}");
    assert!(t.contains("13406.0") && t.contains("12277.0"), "{t}");
}

#[test]
fn a_changed_gain_hides_only_its_controllers_paper_row() {
    let r = json(&["run", "case1-m2-3", "--set", "fuzzy.ge=50", "--json"]);
    let plain = json(&["run", "case1-m2-3", "--json"]);
    assert!(r["controllers"]["fuzzy_fnn"]["paper"].is_null());
    assert_eq!(
        r["controllers"]["computed_torque"]["paper"],
        plain["controllers"]["computed_torque"]["paper"]
    );
    assert_eq!(r["changed"][0]["key"], "fuzzy.ge");
    let t = here(&["run", "case1-m2-3", "--set", "fuzzy.ge=50"]);
    assert!(
        t.contains("paper: Table 2 is this case for computed torque only"),
        "{t}"
    );
}

#[test]
fn the_controller_set_is_not_a_change_of_case() {
    let set = "lab.controllers=[fuzzy_fnn,computed_torque,pid]";
    let r = json(&["run", "case2-b100", "--set", set, "--json"]);
    assert!(r.get("changed").is_none());
    assert_eq!(r["params"]["paper"]["table"], 4);
    assert!(!r["controllers"]["fuzzy_fnn"]["paper"].is_null());
}

#[test]
fn frame_of_another_payload_says_so_and_hides_the_paper() {
    let f = here(&[
        "frame",
        "case1-m2-3",
        "--set",
        "plant.m2=6",
        "--at",
        "30",
        "--size",
        "120x40",
    ]);
    let header = f.lines().next().unwrap();
    assert!(header.contains("✎ plant.m2 6 (preset 3)"), "{header}");
    assert!(
        f.contains("paper hidden: plant.m2 6 (preset 3) is not the paper's case"),
        "{f}"
    );
    assert!(!f.contains("(2827)") && !f.contains("(80.00)"), "{f}");
    let seven = here(&[
        "frame",
        "case1-m2-3",
        "--set",
        "plant.m2=7",
        "--at",
        "30",
        "--size",
        "120x40",
    ]);
    assert!(seven.contains("paper: Table 3 in ( )"), "{seven}");
    assert!(
        seven.contains("(290.0)") && seven.contains("(13406)"),
        "{seven}"
    );
    assert!(
        seven
            .lines()
            .next()
            .unwrap()
            .contains("✎ plant.m2 7 (preset 3)")
    );
}

/// The texts of every SVG `figures` wrote into `dir`, joined.
fn svg_texts(dir: &Path) -> String {
    let mut all = String::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "svg") {
            all.push_str(&std::fs::read_to_string(p).unwrap());
        }
    }
    all
}

#[test]
fn figures_cite_the_paper_only_for_its_own_case() {
    let d = tmp("armlab-labels-fig");
    for sub in ["six", "seven"] {
        std::fs::create_dir(d.path().join(sub)).unwrap();
    }
    armlab(
        &[
            "figures",
            "case1-m2-3",
            "--set",
            "plant.m2=6",
            "--out",
            "six",
        ],
        d.path(),
    );
    let six = svg_texts(&d.path().join("six"));
    assert!(!six.is_empty());
    // The paper's Table 1 (its rules) and Fig. 4 (the FNN) describe the controller and stay;
    // its results of case 1 (Table 2, Figs. 5–8) are not of a 6 kg run.
    for v in ["paper Table 2", "Figs. 5–8", "paper Fig. 5", "paper Fig. 6"] {
        assert!(!six.contains(v), "m2 = 6 kg: {v}");
    }
    armlab(
        &[
            "figures",
            "case1-m2-3",
            "--set",
            "plant.m2=7",
            "--out",
            "seven",
        ],
        d.path(),
    );
    let seven = svg_texts(&d.path().join("seven"));
    assert!(
        seven.contains("paper Table 3"),
        "m2 = 7 kg is Table 3's case"
    );
    assert!(
        seven.contains("paper Fig. 5"),
        "and the paper's case 1 figures"
    );
}

#[test]
fn a_replayed_export_keeps_the_label_and_exports_under_the_presets_stem() {
    let d = tmp("armlab-labels-replay");
    for sub in ["a", "b"] {
        std::fs::create_dir(d.path().join(sub)).unwrap();
    }
    armlab(
        &["run", "case1-m2-3", "--set", "plant.m2=6", "--export", "a"],
        d.path(),
    );
    let t = armlab(&["replay", "a/case1-m2-3.meta.json"], d.path());
    assert!(
        t.contains("✎ changed from the preset: plant.m2 6 (preset 3)"),
        "{t}"
    );
    assert!(!t.contains("2827.0"), "{t}");
    // A sidecar whose preset is named as the workbench names built-ins.
    let meta = std::fs::read_to_string(d.path().join("a/case1-m2-3.meta.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&meta).unwrap();
    v["preset"] = "case1-m2-3 (built-in)".into();
    std::fs::write(d.path().join("wb.meta.json"), v.to_string()).unwrap();
    armlab(&["replay", "wb.meta.json", "--export", "b"], d.path());
    let mut names: Vec<String> = std::fs::read_dir(d.path().join("b"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "case1-m2-3-computed_torque.csv",
            "case1-m2-3-fuzzy_fnn.csv",
            "case1-m2-3.meta.json"
        ]
    );
}

#[test]
fn an_old_journal_of_a_changed_built_in_is_replayed_without_the_presets_paper() {
    // A journal as the previous release wrote it: the recorded preset with m2 = 6 kg and
    // still the built-in's Table 2.
    let d = tmp("armlab-labels-journal");
    let mut scn = armlab::preset::parse(armlab::preset::builtin("case1-m2-3").unwrap()).unwrap();
    scn.plant.m2 = 6.0;
    scn.sim.duration_s = 2.0;
    assert!(scn.paper.is_some());
    let header = armlab::files::journal::Header {
        armlab_journal: armlab::files::journal::VERSION,
        armlab_version: "old".into(),
        source: "case1-m2-3 (built-in)".into(),
        stem: "case1-m2-3".into(),
        preset: scn,
    };
    let text = format!("{}\n", armlab::files::journal::header_line(&header));
    std::fs::write(d.path().join("j.jsonl"), text).unwrap();
    let r: serde_json::Value =
        serde_json::from_str(&armlab(&["replay", "j.jsonl", "--json"], d.path())).unwrap();
    assert_eq!(r["changed"][0]["key"], "sim.duration_s");
    assert_eq!(r["changed"][1]["key"], "plant.m2");
    assert!(r["controllers"]["fuzzy_fnn"]["paper"].is_null());
    assert!(r["params"]["paper"].is_null());
}

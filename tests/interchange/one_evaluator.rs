//! One evaluator's arithmetic (issue 22): a preset's own fuzzy controller read back from the
//! files `armlab fis` writes gives the built-in run bit for bit, on every built-in preset and
//! under every controller, in any rule order; a file that is the same controller written another
//! way (so the general evaluator runs it) counts the same clamped steps, at t = 0 too.

use std::path::Path;

use assert_cmd::Command;
use serde_json::Value;

const ALL: &str = "lab.controllers=fuzzy_fnn,computed_torque,fuzzy,pid,smc";

/// `armlab run PRESET --set ALL [--set fuzzy.file=FILE] --json` in `dir`: the report (a
/// diverging preset exits non-zero and still prints it).
fn report(preset: &str, file: Option<&str>, dir: &Path) -> Value {
    let mut cmd = Command::cargo_bin("armlab").unwrap();
    cmd.current_dir(dir)
        .args(["run", preset, "--json", "--jobs", "1", "--set", ALL]);
    if let Some(f) = file {
        cmd.args(["--set", &format!("fuzzy.file={f}")]);
    }
    let out = cmd.output().unwrap();
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "{preset} {file:?}: {e}: {}",
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

/// The exported `.fll` with its rules in reverse order.
fn reversed(fll: &str) -> String {
    let (head, rules) = fll.split_at(fll.find("  rule: ").unwrap());
    let mut r: Vec<&str> = rules.lines().collect();
    r.reverse();
    format!("{head}{}\n", r.join("\n"))
}

/// The exported `.fll` with each shoulder `Trapezoid -inf -inf b c` / `Trapezoid a b inf inf`
/// written as the triangle fuzzylite evaluates alike (`Triangle -inf b c` / `Triangle a b inf`):
/// the same controller, not the table's memberships, so the general evaluator runs it.
fn triangles(fll: &str) -> String {
    fll.lines()
        .map(|l| {
            let Some((head, rest)) = l.split_once(" Trapezoid ") else {
                return l.to_string();
            };
            let v: Vec<&str> = rest.split_whitespace().collect();
            match v.as_slice() {
                ["-inf", "-inf", b, c] => format!("{head} Triangle -inf {b} {c}"),
                [a, b, "inf", "inf"] => format!("{head} Triangle {a} {b} inf"),
                _ => l.to_string(),
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

/// The controllers' reports with each rule-usage list in name order (a file that lists the
/// rules in another order lists the same usage in its own order) and without the paper's row:
/// an imported controller is not the paper's own, so its row is null (preset::Case), while the
/// measures are the same.
fn canonical(controllers: &Value) -> Value {
    let mut v = controllers.clone();
    for c in v.as_object_mut().unwrap().values_mut() {
        c.as_object_mut().unwrap().remove("paper");
        let Some(joints) = c.get_mut("rules").and_then(Value::as_array_mut) else {
            continue;
        };
        for j in joints {
            for list in ["fired", "never"] {
                if let Some(a) = j.get_mut(list).and_then(Value::as_array_mut) {
                    a.sort_by_key(|r| r.to_string());
                }
            }
        }
    }
    v
}

#[test]
fn an_imported_copy_is_the_built_in_run_on_every_preset() {
    for &(stem, _) in armlab::preset::BUILTIN {
        let dir = tempfile::tempdir().unwrap();
        let out = Command::cargo_bin("armlab")
            .unwrap()
            .args(["fis", stem, "--out"])
            .arg(dir.path())
            .output()
            .unwrap();
        assert!(out.status.success(), "armlab fis {stem}");
        let fll = std::fs::read_to_string(dir.path().join(format!("{stem}-fuzzy.fll"))).unwrap();
        std::fs::write(dir.path().join("reversed.fll"), reversed(&fll)).unwrap();
        std::fs::write(dir.path().join("triangles.fll"), triangles(&fll)).unwrap();
        let builtin = report(stem, None, dir.path());
        let base = &builtin["controllers"];
        for file in [
            format!("{stem}-fuzzy.fll"),
            format!("{stem}-fuzzy.fis"),
            "reversed.fll".to_string(),
        ] {
            let imported = report(stem, Some(&file), dir.path());
            assert_eq!(
                canonical(&imported["controllers"]),
                canonical(base),
                "{stem} via {file}"
            );
        }
        // The general evaluator: the same clamped steps on every joint, the same status, and
        // measures within 1e-6 (its sums round differently from the table's, and the loop
        // carries that along).
        let general = report(stem, Some("triangles.fll"), dir.path());
        for (kind, c) in base.as_object().unwrap() {
            let g = &general["controllers"][kind];
            assert_eq!(g["clamped_steps"], c["clamped_steps"], "{stem} {kind}");
            assert_eq!(g["status"], c["status"], "{stem} {kind}");
            for m in ["msse", "mse", "msat"] {
                for j in 0..2 {
                    let (a, b) = (&c[m][j], &g[m][j]);
                    if let (Some(a), Some(b)) = (a.as_f64(), b.as_f64()) {
                        assert!(
                            (a - b).abs() <= 1e-6 * a.abs(),
                            "{stem} {kind} {m}[{j}]: {a} {b}"
                        );
                    } else {
                        assert_eq!(a, b, "{stem} {kind} {m}[{j}]");
                    }
                }
            }
        }
    }
}

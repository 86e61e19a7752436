//! The docs cannot go stale: every number they state is either in a transcript or in a
//! generated block, and this file checks both.
//!
//! - A ```` ```console ```` block is a transcript: each `$ ` line is a command (a line ending in
//!   `\` continues it), the lines under it are what it prints, standard output and standard
//!   error together. The blocks of one page run in order, through `sh`, with the built `armlab`
//!   first on the PATH, in one empty folder holding `presets/` and `docs/` of this repository.
//!   Trailing spaces are not compared.
//! - `<!-- generated: NAME -->` … `<!-- end: NAME -->` holds what the generator NAME below
//!   writes: the clap reference, the keymap, the schema, tables of `armlab run … --json`.
//!
//! `ARMLAB_UPDATE_DOCS=1 cargo test --test docs` rewrites both in place instead of failing;
//! review the diff it leaves. Timings are not here: `scripts/bench-docs.sh` writes those
//! (docs/performance.md).

#[path = "docs/house.rs"]
mod house;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use serde_json::Value;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn updating() -> bool {
    std::env::var_os("ARMLAB_UPDATE_DOCS").is_some_and(|v| !v.is_empty())
}

/// The docs pages, README first.
const PAGES: &[&str] = &[
    "README.md",
    "docs/cli.md",
    "docs/keys.md",
    "docs/schema.md",
    "docs/reproduction.md",
    "docs/studies.md",
    "docs/tune.md",
    "docs/interchange.md",
    "docs/errors.md",
    "docs/architecture.md",
    "docs/performance.md",
];

fn read(page: &str) -> String {
    std::fs::read_to_string(root().join(page)).unwrap_or_else(|e| panic!("{page}: {e}"))
}

/// Checks (or, when updating, rewrites) one page: its generated blocks, then its transcripts.
fn check_page(page: &str) {
    let text = read(page);
    let mut problems = Vec::new();
    let text = regenerate(page, &text, &mut problems);
    let text = transcripts(page, &text, &mut problems);
    written_blocks(&text, &mut problems);
    if updating() {
        if text != read(page) {
            std::fs::write(root().join(page), &text).unwrap();
            eprintln!("{page}: rewritten");
        }
        return;
    }
    assert!(
        problems.is_empty(),
        "{page} is out of date (ARMLAB_UPDATE_DOCS=1 cargo test --test docs rewrites it):\n\n{}",
        problems.join("\n\n")
    );
}

/// The first lines where `doc` and `now` differ, for a failure message.
fn diff(doc: &str, now: &str) -> String {
    let (a, b): (Vec<&str>, Vec<&str>) = (doc.lines().collect(), now.lines().collect());
    let mut out = Vec::new();
    for i in 0..a.len().max(b.len()) {
        let (x, y) = (a.get(i).copied(), b.get(i).copied());
        if x.map(str::trim_end) != y.map(str::trim_end) {
            out.push(format!(
                "  line {}:\n    docs: {}\n    now:  {}",
                i + 1,
                x.unwrap_or("(none)"),
                y.unwrap_or("(none)")
            ));
            if out.len() == 4 {
                break;
            }
        }
    }
    out.join("\n")
}

fn same(a: &str, b: &str) -> bool {
    let norm = |s: &str| {
        s.lines()
            .map(str::trim_end)
            .collect::<Vec<_>>()
            .join("\n")
            .trim_end()
            .to_string()
    };
    norm(a) == norm(b)
}

// ---------------------------------------------------------------------------------------------
// Generated blocks

fn regenerate(page: &str, text: &str, problems: &mut Vec<String>) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(at) = rest.find("<!-- generated: ") {
        let open_end = at + rest[at..].find("-->").expect("a closed marker") + 3;
        let name = rest[at + 16..open_end - 3].trim().to_string();
        let close = format!("<!-- end: {name} -->");
        let body_end = open_end
            + rest[open_end..]
                .find(&close)
                .unwrap_or_else(|| panic!("{page}: `{close}` missing"));
        let body = rest[open_end..body_end].trim_matches('\n');
        let want = generate(&name);
        if !same(body, &want) {
            problems.push(format!(
                "generated block `{name}` differs from its generator:\n{}",
                diff(body, &want)
            ));
        }
        out.push_str(&rest[..open_end]);
        out.push_str(&format!("\n{}\n", want.trim_end()));
        rest = &rest[body_end..];
    }
    out.push_str(rest);
    out
}

/// What the generator `name` writes.
fn generate(name: &str) -> String {
    match name {
        "cli" => armlab::docs::cli_markdown(),
        "keys" => armlab::docs::keys_markdown(),
        "schema" => armlab::schema::markdown_table(),
        "every-preset" => every_preset(),
        "calibration" => calibration(),
        "verdict-rules" => verdict_rules(),
        "verdict-count" => verdict_count(),
        "update-order" => update_order(),
        "imports" => imports(),
        "add-a-controller" => add_a_controller(),
        other => panic!("no generator `{other}`"),
    }
}

/// The built-in presets of the study (all but the one that diverges on purpose).
const STUDY: &[&str] = &[
    "case1-m2-2",
    "case1-m2-3",
    "case1-m2-5",
    "case1-m2-7",
    "case2-b50",
    "case2-b100",
    "case2-b150",
    "nominal",
];

/// Every controller kind as (machine key, label), from the registry.
fn kinds() -> Vec<(&'static str, &'static str)> {
    armlab::sim::ControllerKind::ALL
        .iter()
        .map(|k| (k.key(), k.label()))
        .collect()
}

/// `armlab run PRESET --set lab.controllers=… --json` of every study preset, in parallel.
fn every_run() -> Vec<(String, Value)> {
    let all = kinds().iter().map(|k| k.0).collect::<Vec<_>>().join(",");
    let handles: Vec<_> = STUDY
        .iter()
        .map(|p| {
            let set = format!("lab.controllers={all}");
            let p = p.to_string();
            std::thread::spawn(move || {
                let out = Command::new(env!("CARGO_BIN_EXE_armlab"))
                    .args(["run", &p, "--set", &set, "--json", "--jobs", "1"])
                    .output()
                    .unwrap();
                assert!(out.status.success(), "armlab run {p}");
                (p, serde_json::from_slice(&out.stdout).unwrap())
            })
        })
        .collect();
    handles.into_iter().map(|h| h.join().unwrap()).collect()
}

/// A ratio as the docs write it: whole above 10, two decimals above 1, two digits below.
fn ratio(x: f64) -> String {
    if x >= 10.0 {
        format!("{x:.0}")
    } else if x >= 1.0 {
        format!("{x:.2}")
    } else {
        let digits = (1 - x.log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    }
}

/// A measure in the table's unit, three significant digits.
fn sig3(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = (2 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.digits$}")
}

/// The table of every study preset under every controller, and what it says in numbers.
fn every_preset() -> String {
    let runs = every_run();
    let num = |v: &Value, c: &str, m: &str, j: usize| -> f64 {
        v["controllers"][c][m][j]
            .as_f64()
            .unwrap_or_else(|| panic!("{c} {m}[{j}]"))
    };
    let mut s = String::from(
        "msse in 1e-4 rad and mse in 1e-3 rad², joint 1 / joint 2; ts the larger joint's, s.\n\n\
         | preset | measure |",
    );
    for (_, label) in kinds() {
        s.push_str(&format!(" {label} |"));
    }
    s.push_str("\n|---|---|");
    s.push_str(&"---|".repeat(kinds().len()));
    s.push('\n');
    for (p, v) in &runs {
        for (m, scale) in [("msse", 1e4), ("mse", 1e3)] {
            s.push_str(&format!("| {p} | {m} |"));
            for (c, _) in kinds() {
                let (a, b) = (num(v, c, m, 0) * scale, num(v, c, m, 1) * scale);
                s.push_str(&format!(" {} / {} |", sig3(a), sig3(b)));
            }
            s.push('\n');
        }
        s.push_str(&format!("| {p} | ts |"));
        for (c, _) in kinds() {
            let ts = v["controllers"][c]["ts_max"].as_f64().unwrap();
            s.push_str(&format!(" {ts:.2} |"));
        }
        s.push('\n');
    }
    // The ratios to fuzzy + FNN's msse, over both joints of every study preset.
    let range = |c: &str, presets: &dyn Fn(&str) -> bool| -> (f64, f64) {
        let mut r: Vec<f64> = Vec::new();
        for (p, v) in runs.iter().filter(|(p, _)| presets(p)) {
            for j in 0..2 {
                r.push(num(v, c, "msse", j) / num(v, "fuzzy_fnn", "msse", j));
            }
            let _ = p;
        }
        let lo = r.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = r.iter().copied().fold(0.0, f64::max);
        (lo, hi)
    };
    let all = |_: &str| true;
    let off_nominal = |p: &str| p != "nominal";
    let (fz_lo, fz_hi) = range("fuzzy", &all);
    let (pid_lo, pid_hi) = range("pid", &all);
    let (smc_lo, smc_hi) = range("smc", &off_nominal);
    let (ct_lo, ct_hi) = range("computed_torque", &off_nominal);
    let nominal = &runs.iter().find(|(p, _)| p == "nominal").unwrap().1;
    let fuzzy_mse2 = runs
        .iter()
        .map(|(_, v)| num(v, "fuzzy", "mse", 1) / num(v, "fuzzy_fnn", "mse", 1));
    let (mse_lo, mse_hi) =
        fuzzy_mse2.fold((f64::INFINITY, 0.0_f64), |(l, h), x| (l.min(x), h.max(x)));
    s.push_str(&format!(
        "\nAs ratios to fuzzy + FNN's msse, over both joints of the {n} presets: fuzzy alone \
         {}–{}×; PID {}–{}×; computed torque {}–{}× and sliding mode {}–{}× on the {m} presets \
         whose plant is not its model. Fuzzy alone's joint-2 mse is {}–{}× fuzzy + FNN's. On the \
         nominal arm computed torque's msse is {} / {} (1e-4 rad) and sliding mode's {} / {}.\n",
        ratio(fz_lo),
        ratio(fz_hi),
        ratio(pid_lo),
        ratio(pid_hi),
        ratio(ct_lo),
        ratio(ct_hi),
        ratio(smc_lo),
        ratio(smc_hi),
        ratio(mse_lo),
        ratio(mse_hi),
        sig3(num(nominal, "computed_torque", "msse", 0) * 1e4),
        sig3(num(nominal, "computed_torque", "msse", 1) * 1e4),
        sig3(num(nominal, "smc", "msse", 0) * 1e4),
        sig3(num(nominal, "smc", "msse", 1) * 1e4),
        n = runs.len(),
        m = runs.len() - 1,
    ));
    s
}

/// The calibration: each key's value in the built-in presets (which must all agree), its unit,
/// and why it was chosen.
fn calibration() -> String {
    const WHY: &[(&str, &str)] = &[
        (
            "computed_torque.kp",
            "fitted to the paper's computed-torque rows of Tables 2–4 (msse, mse, joint-1 msat)",
        ),
        (
            "computed_torque.kv",
            "joint 1 strongly over-damped: the paper's joint-1 mse needs a decay of about a \
             second from e(0), while its msse needs a stiff kp",
        ),
        (
            "computed_torque.model.m1",
            "the nominal arm: the mismatch with the case's plant is the experiment",
        ),
        ("computed_torque.model.m2", "as m1"),
        (
            "fuzzy.ge",
            "k1 = Gu·Ge; the ratio Gde/Ge is the damping with the widest stability margin found",
        ),
        ("fuzzy.gde", "k2 = Gu·Gde"),
        ("fuzzy.gu", "the output saturates at the torque limit"),
        ("fnn.p", "more memberships were no better"),
        (
            "fnn.input_scale",
            "a larger ėm scaling feeds τfn back into its own input through the numerical \
             derivative, and the loop chatters",
        ),
        (
            "fnn.centre_span",
            "initial centres evenly on ±span, weights from fnn.weight0",
        ),
        ("fnn.width", "initial widths σ"),
        (
            "fnn.eta_w",
            "normalised, μw = η/k1²: chosen so that no preset chatters at twice it; the loop \
             chatters not far above (below)",
        ),
        ("fnn.eta_m", "as eta_w, for the centres"),
        ("fnn.eta_sigma", "as eta_w, for the widths"),
        (
            "fnn.sigma_min",
            "a floor that keeps the widths away from zero",
        ),
        (
            "pid.kp",
            "damping well above critical on both joints' inertias, with kd",
        ),
        (
            "pid.ki",
            "the largest integral gain that still runs every preset clean at twice its value",
        ),
        ("pid.kd", "with kp"),
        (
            "smc.lambda",
            "the surface's time constant at least ten samples (Λ ≤ 100 1/s)",
        ),
        (
            "smc.k",
            "the smallest worst-joint msse over the tabled cases with msat within 1.1× computed \
             torque's on every joint, also at twice K",
        ),
        ("smc.phi", "the boundary layer of that grid point"),
    ];
    let presets: Vec<(String, armlab::sim::Scenario)> = STUDY
        .iter()
        .map(|p| {
            (
                p.to_string(),
                armlab::preset::load::load(p).unwrap().scenario,
            )
        })
        .collect();
    let mut s = String::from("| key | value | unit | why |\n|---|---|---|---|\n");
    for (key, why) in WHY {
        let param = armlab::schema::registry::find(key).unwrap_or_else(|| panic!("{key}"));
        let value = param.get(&presets[0].1).to_string();
        for (p, scn) in &presets[1..] {
            assert_eq!(
                param.get(scn).to_string(),
                value,
                "{key} differs between {} and {p}: the calibration is one set",
                presets[0].0
            );
        }
        s.push_str(&format!("| `{key}` | {value} | {} | {why} |\n", param.unit));
    }
    s
}

/// The tolerance of each measure and the thresholds of the reasons, from the code.
fn verdict_rules() -> String {
    use armlab::report::verdict::{self, Tolerance};
    use armlab::sim::metrics::Measure;
    let mut s = String::from("| measure | `≈` when |\n|---|---|\n");
    for m in Measure::ALL {
        let when = match verdict::tolerance(m) {
            Tolerance::Ratio(f) => format!("1/{f} ≤ r ≤ {f}"),
            Tolerance::Within(d) => format!("\\|armlab − paper\\| ≤ {d} s"),
        };
        s.push_str(&format!("| {} | {when} |\n", m.name()));
    }
    s.push_str(&format!(
        "\nThe opening is the first {} s of a run; an mse is the opening transient's when at \
         least {} % of its Σe² falls there; a ts is the FNN wind-up's when the joint settles \
         within {} s of em's return into the fuzzy input range.\n",
        verdict::OPENING_S,
        verdict::TRANSIENT_SHARE * 100.0,
        verdict::WINDUP_GAP_S
    ));
    s.push_str(&format!(
        "\nOne rule for every cell: it is `≈` only when it is within its band and stays there \
         when measured the way each reason for its measure's departures measures it: msat \
         without the first {} s (opening torque), an mse with less than {} % of its Σe² in the \
         opening (opening transient), ts in the band the paper's msse gives (band tied to its \
         msse). A cell within the band that fails one of these departs as `coincidence`, with \
         the measurement. A cell within a factor {} of a ratio band's edge, or {} s of ts's, \
         keeps its verdict and is marked `*`, with a line saying how far inside or outside it \
         lies.\n",
        verdict::OPENING_S,
        verdict::TRANSIENT_SHARE * 100.0,
        1.0 + verdict::EDGE,
        verdict::EDGE * 2.0 * 0.5,
    ));
    s
}

/// Fuzzy + FNN on the three tabled cases under both FNN update orders (`fnn.update`), beside the
/// paper's row, and the largest relative differences between the two orders.
fn update_order() -> String {
    const TABLED: &[(&str, u32)] = &[("case1-m2-3", 2), ("case1-m2-7", 3), ("case2-b100", 4)];
    let runs: Vec<_> = TABLED
        .iter()
        .flat_map(|&(p, t)| ["before", "after"].map(move |o| (p, t, o)))
        .map(|(p, t, o)| {
            std::thread::spawn(move || {
                let out = Command::new(env!("CARGO_BIN_EXE_armlab"))
                    .args(["run", p, "--json", "--jobs", "1"])
                    .args(["--set", "lab.controllers=fuzzy_fnn"])
                    .args(["--set", &format!("fnn.update={o}")])
                    .output()
                    .unwrap();
                assert!(out.status.success(), "armlab run {p} fnn.update={o}");
                let v: Value = serde_json::from_slice(&out.stdout).unwrap();
                (p, t, o, v)
            })
        })
        .collect();
    let runs: Vec<_> = runs.into_iter().map(|h| h.join().unwrap()).collect();
    let cells = |c: &Value| -> Vec<f64> {
        let pair = |m: &str, j: usize| c[m][j].as_f64().unwrap();
        vec![
            pair("msse", 0) * 1e4,
            pair("msse", 1) * 1e4,
            pair("mse", 0) * 1e3,
            pair("mse", 1) * 1e3,
            pair("msat", 0),
            pair("msat", 1),
            c["ts_max"].as_f64().unwrap(),
        ]
    };
    let mut s = String::from(
        "msse 1e-4 rad, mse 1e-3 rad², msat N²m², ts the larger joint's (s); fuzzy + FNN.\n\n\
         | table | row | msse j1 | msse j2 | mse j1 | mse j2 | msat j1 | msat j2 | ts |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    let fmt = |v: &[f64]| {
        v.iter()
            .enumerate()
            .map(|(i, x)| match i {
                4 | 5 => format!("{x:.1}"),
                6 => format!("{x:.3}"),
                _ => format!("{x:.3}"),
            })
            .collect::<Vec<_>>()
            .join(" | ")
    };
    let (mut msat_rel, mut ts_gap, mut other_rel) = (0.0_f64, 0.0_f64, 0.0_f64);
    for &(p, t) in TABLED {
        let row = |o: &str| {
            let v = &runs.iter().find(|r| r.0 == p && r.2 == o).unwrap().3;
            (cells(&v["controllers"]["fuzzy_fnn"]), v)
        };
        let ((before, v), (after, _)) = (row("before"), row("after"));
        let paper = &v["params"]["paper"]["fuzzy_fnn"];
        let paper = vec![
            paper["msse"][0].as_f64().unwrap() * 1e4,
            paper["msse"][1].as_f64().unwrap() * 1e4,
            paper["mse"][0].as_f64().unwrap() * 1e3,
            paper["mse"][1].as_f64().unwrap() * 1e3,
            paper["msat"][0].as_f64().unwrap(),
            paper["msat"][1].as_f64().unwrap(),
            paper["ts"].as_f64().unwrap(),
        ];
        for (name, r) in [
            ("paper", &paper),
            ("before (default)", &before),
            ("after", &after),
        ] {
            s.push_str(&format!("| {t} ({p}) | {name} | {} |\n", fmt(r)));
        }
        for i in 0..7 {
            let rel = (after[i] - before[i]).abs() / before[i].abs();
            match i {
                4 | 5 => msat_rel = msat_rel.max(rel),
                6 => ts_gap = ts_gap.max((after[i] - before[i]).abs()),
                _ => other_rel = other_rel.max(rel),
            }
        }
    }
    s.push_str(&format!(
        "\nBetween the two orders: msat differs by up to {:.2} %, ts by up to {:.3} s, msse and \
         mse by up to {:.1} %.\n",
        msat_rel * 100.0,
        ts_gap,
        other_rel * 100.0
    ));
    s
}

/// How many of the cells with a paper value agree, per table and controller.
fn verdict_count() -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_armlab"))
        .args(["paper", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let tables: Vec<Value> = serde_json::from_slice(&out.stdout).unwrap();
    let mut s = String::from(
        "| table | controller | cells `≈` | departing | at the band's edge (`*`) |\n|---|---|---|---|---|\n",
    );
    let (mut agree, mut all) = (0, 0);
    for t in &tables {
        let table = &t["params"]["paper"]["table"];
        for (key, label) in kinds() {
            let Some(v) = t["controllers"][key]["verdicts"].as_object() else {
                continue;
            };
            let mut cells = Vec::new();
            for m in ["msse", "mse", "msat", "ts"] {
                match &v[m] {
                    Value::Array(pair) => {
                        for (j, c) in pair.iter().enumerate() {
                            cells.push((format!("{m} j{}", j + 1), c));
                        }
                    }
                    c => cells.push((m.to_string(), c)),
                }
            }
            let departing: Vec<String> = cells
                .iter()
                .filter(|(_, c)| c["verdict"] != "≈")
                .map(|(n, c)| format!("{n} ({})", c["reason"].as_str().unwrap_or("none")))
                .collect();
            let edge: Vec<String> = cells
                .iter()
                .filter(|(_, c)| c.get("edge").is_some_and(|e| !e.is_null()))
                .map(|(n, c)| format!("{n} ({})", c["verdict"].as_str().unwrap_or("")))
                .collect();
            let n = cells.len() - departing.len();
            s.push_str(&format!(
                "| {table} | {label} | {n} of {} | {} | {} |\n",
                cells.len(),
                departing.join(", "),
                edge.join(", ")
            ));
            agree += n;
            all += cells.len();
        }
    }
    s.push_str(&format!("\n{agree} of the {all} cells agree.\n"));
    s
}

/// The modules in the order of the house's floors, bottom first; a module lib.rs declares
/// that is not here is listed after them.
const FLOORS: &[&str] = &[
    "fmt", "sim", "fis", "schema", "preset", "report", "sweep", "files", "figures", "app", "ui",
    "signals", "tui", "cli", "docs",
];

/// The text of `file` that is not tests or comments.
fn code_of(file: &Path) -> String {
    let text = std::fs::read_to_string(file).unwrap();
    let text = text.split("#[cfg(test)]").next().unwrap();
    text.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .map(|l| l.split(" // ").next().unwrap())
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every `.rs` file of module `m`: `src/m.rs` and what is under `src/m/`.
fn files_of(m: &str) -> Vec<PathBuf> {
    let mut out = vec![root().join(format!("src/{m}.rs"))];
    let mut dirs = vec![root().join("src").join(m)];
    while let Some(d) = dirs.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries {
            let p = e.unwrap().path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    out
}

/// Which modules each module names (`crate::<module>`), outside its tests and comments, the
/// modules in floor order.
fn import_graph() -> Vec<(String, Vec<String>)> {
    let lib = read("src/lib.rs");
    let declared: Vec<&str> = lib
        .lines()
        .filter_map(|l| l.strip_prefix("pub mod ")?.strip_suffix(';'))
        .collect();
    let mut order: Vec<&str> = FLOORS
        .iter()
        .copied()
        .filter(|m| declared.contains(m))
        .collect();
    order.extend(declared.iter().filter(|m| !FLOORS.contains(m)));
    order
        .iter()
        .map(|m| {
            let mut names = std::collections::BTreeSet::new();
            for f in files_of(m) {
                for part in code_of(&f).split("crate::").skip(1) {
                    let name: String = part
                        .chars()
                        .take_while(|c| c.is_ascii_lowercase() || *c == '_')
                        .collect();
                    if declared.contains(&name.as_str()) && name != *m {
                        names.insert(name);
                    }
                }
            }
            let mut names: Vec<String> = names.into_iter().collect();
            names.sort_by_key(|n| order.iter().position(|o| o == n));
            (m.to_string(), names)
        })
        .collect()
}

fn imports() -> String {
    let mut s = String::from("| module | imports |\n|---|---|\n");
    for (m, names) in import_graph() {
        let list = if names.is_empty() {
            "none".to_string()
        } else {
            names
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        s.push_str(&format!("| `{m}` | {list} |\n"));
    }
    s
}

/// docs/architecture.md says nothing imports a floor above it: each module names only modules
/// listed before it in [`FLOORS`].
#[test]
fn no_module_imports_a_floor_above_it() {
    let graph = import_graph();
    let at = |m: &str| graph.iter().position(|(n, _)| n == m).unwrap();
    let mut upward = Vec::new();
    for (m, names) in &graph {
        for n in names {
            if at(n) > at(m) {
                upward.push(format!("{m} imports {n}"));
            }
        }
    }
    assert!(
        upward.is_empty(),
        "imports against the floors of docs/architecture.md: {upward:?}"
    );
}

/// The items of a Rust file, bodies left out: structs with their fields, impl blocks with the
/// signatures of what they hold.
fn outline(src: &str) -> Vec<String> {
    let code = src.split("#[cfg(test)]").next().unwrap();
    let (mut in_struct, mut in_impl) = (false, false);
    let mut out = Vec::new();
    let cut = |t: &str| -> String {
        if t.ends_with(';') {
            t.to_string()
        } else if let Some((head, _)) = t.split_once(" = ") {
            format!("{head} = …;")
        } else if let Some(head) = t.strip_suffix(" {") {
            format!("{head} {{ … }}")
        } else {
            format!("{} …", t.split('(').next().unwrap())
        }
    };
    for line in code.lines() {
        let t = line.trim_start();
        let indent = line.len() - t.len();
        if t.is_empty() || t.starts_with("//") || t.starts_with("#[") || t.starts_with("use ") {
            continue;
        }
        match indent {
            0 if (in_struct || in_impl) && t.starts_with('}') => {
                out.push("}".to_string());
                (in_struct, in_impl) = (false, false);
            }
            0 if t.contains("struct ") && t.ends_with('{') => {
                out.push(t.to_string());
                in_struct = true;
            }
            0 if t.starts_with("impl") && t.ends_with('{') => {
                out.push(t.to_string());
                in_impl = true;
            }
            0 if t.starts_with("pub ") || t.starts_with("const ") || t.starts_with("fn ") => {
                out.push(cut(t));
            }
            4 if in_struct && t.ends_with(',') => out.push(line.to_string()),
            4 if in_impl
                && ["fn ", "pub fn ", "const ", "type "]
                    .iter()
                    .any(|k| t.starts_with(k)) =>
            {
                out.push(format!("    {}", cut(t)));
            }
            _ => {}
        }
    }
    out
}

/// What adding sliding mode took: the new file's outline and the lines it added elsewhere.
fn add_a_controller() -> String {
    let file = "src/sim/controller/smc.rs";
    let mut s = format!("```diff\n--- /dev/null\n+++ b/{file}\n");
    for l in outline(&read(file)) {
        s.push_str(&format!("+{l}\n"));
    }
    let line_of = |f: &str, want: &dyn Fn(&str) -> bool| -> String {
        read(f)
            .lines()
            .find(|l| want(l))
            .unwrap_or_else(|| panic!("{f}: the line that adds smc"))
            .to_string()
    };
    let module = line_of("src/sim/controller.rs", &|l| l == "pub mod smc;");
    let import = line_of("src/sim/kind.rs", &|l| {
        l.starts_with("use super::controller::{") && l.contains(" smc}")
    });
    let entry = line_of("src/sim/kind.rs", &|l| {
        l.trim_start().starts_with("Smc: smc::")
    });
    s.push_str(&format!(
        "--- a/src/sim/controller.rs\n+++ b/src/sim/controller.rs\n {}\n+{module}\n",
        "pub mod pid;"
    ));
    s.push_str(&format!(
        "--- a/src/sim/kind.rs\n+++ b/src/sim/kind.rs\n-{}\n+{import}\n",
        import.replace(", smc}", "}")
    ));
    s.push_str(&format!(" registry! {{\n     …\n+{entry}\n }}\n```\n"));
    s
}

/// POSIX `cksum`: CRC-32 (polynomial 0x04C11DB7, most significant bit first) of the bytes and
/// then of their length, complemented.
fn cksum(data: &[u8]) -> u32 {
    fn feed(crc: u32, byte: u8) -> u32 {
        let mut c = crc ^ (u32::from(byte) << 24);
        for _ in 0..8 {
            c = if c & 0x8000_0000 != 0 {
                (c << 1) ^ 0x04C1_1DB7
            } else {
                c << 1
            };
        }
        c
    }
    let mut crc = data.iter().fold(0, |c, &b| feed(c, b));
    let mut len = data.len();
    while len > 0 {
        crc = feed(crc, (len & 0xff) as u8);
        len >>= 8;
    }
    !crc
}

/// The blocks a script writes (`<!-- bench: written by …, cksum N -->` … `<!-- end: bench -->`)
/// hold what it wrote: their checksum is the one it recorded.
fn written_blocks(text: &str, problems: &mut Vec<String>) {
    let mut rest = text;
    while let Some(at) = rest.find("<!-- bench: ") {
        let line_end = at + rest[at..].find('\n').unwrap() + 1;
        let marker = &rest[at..line_end];
        let want: u32 = marker
            .split("cksum ")
            .nth(1)
            .and_then(|t| t.split_whitespace().next())
            .and_then(|n| n.parse().ok())
            .expect("a cksum in the marker");
        let end = line_end
            + rest[line_end..]
                .find("<!-- end: bench -->")
                .expect("an end marker");
        let got = cksum(&rest.as_bytes()[line_end..end]);
        if got != want {
            problems.push(format!(
                "the block under `{}` was not written by its script (cksum {got}, the marker says \
                 {want}): run scripts/bench-docs.sh instead of editing it",
                marker.trim()
            ));
        }
        rest = &rest[end..];
    }
}

#[test]
fn cksum_is_posix_cksum() {
    assert_eq!(cksum(b""), 4294967295);
    assert_eq!(cksum(b"123456789"), 930766865);
}

// ---------------------------------------------------------------------------------------------
// Transcripts

/// One `$` command of a transcript and what the page says it prints.
struct Step {
    /// The command as written (continuations joined).
    command: String,
    /// The page's lines of it, `$` line and continuations.
    source: Vec<String>,
    /// The output lines the page shows.
    shown: Vec<String>,
}

/// The steps of one console block's lines.
fn steps(lines: &[&str]) -> Vec<Step> {
    let mut steps: Vec<Step> = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i];
        if let Some(cmd) = line.strip_prefix("$ ") {
            let mut command = cmd.to_string();
            let mut source = vec![line.to_string()];
            while command.ends_with('\\') && i + 1 < lines.len() {
                command.pop();
                i += 1;
                command.push_str(lines[i].trim_start_matches("> "));
                source.push(lines[i].to_string());
            }
            steps.push(Step {
                command,
                source,
                shown: Vec::new(),
            });
        } else if let Some(step) = steps.last_mut() {
            step.shown.push(line.to_string());
        } else {
            panic!("a console block must start with a `$ ` line: {line}");
        }
        i += 1;
    }
    steps
}

/// A fresh folder with the repository's presets and docs in it, where a page's commands run.
fn workdir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for d in ["presets", "docs"] {
        std::os::unix::fs::symlink(root().join(d), dir.path().join(d)).unwrap();
    }
    dir
}

/// What `command` prints in `dir`, standard error merged into standard output.
fn run_shell(dir: &Path, command: &str) -> String {
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_armlab"));
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!("exec 2>&1\n{command}"))
        .current_dir(dir)
        .env("PATH", path)
        .env_remove("NO_COLOR")
        .env_remove("COLORTERM")
        .stdin(Stdio::null())
        .output()
        .unwrap();
    String::from_utf8(out.stdout).unwrap()
}

fn transcripts(page: &str, text: &str, problems: &mut Vec<String>) -> String {
    let lines: Vec<&str> = text.split('\n').collect();
    let mut out: Vec<String> = Vec::new();
    let mut dir: Option<tempfile::TempDir> = None;
    let mut i = 0;
    while i < lines.len() {
        out.push(lines[i].to_string());
        if lines[i].trim_end() != "```console" {
            i += 1;
            continue;
        }
        let start = i + 1;
        let end = start
            + lines[start..]
                .iter()
                .position(|l| l.trim_end() == "```")
                .unwrap_or_else(|| panic!("{page}: line {start}: an unclosed console block"));
        let dir = dir.get_or_insert_with(workdir);
        for step in steps(&lines[start..end]) {
            let printed = run_shell(dir.path(), &step.command);
            let shown = step.shown.join("\n");
            if !same(&shown, &printed) {
                problems.push(format!(
                    "line {}: `$ {}` prints something else:\n{}",
                    start + 1,
                    step.command,
                    diff(&shown, &printed)
                ));
            }
            out.extend(step.source);
            out.extend(printed.lines().map(|l| l.trim_end().to_string()));
        }
        i = end;
    }
    out.join("\n")
}

// ---------------------------------------------------------------------------------------------
// The pages

#[test]
fn readme() {
    check_page("README.md");
}

#[test]
fn cli() {
    check_page("docs/cli.md");
}

/// The generated reference is what the binary prints for `--help`, command by command.
#[test]
fn the_cli_reference_is_what_help_prints() {
    let md = armlab::docs::cli_markdown();
    let mut sections = 0;
    for part in md.split("### `").skip(1) {
        let (name, rest) = part.split_once('`').unwrap();
        let block = rest.split("```text\n").nth(1).unwrap();
        let block = &block[..block.find("\n```").unwrap()];
        let mut args: Vec<&str> = name.split(' ').skip(1).collect();
        args.push("--help");
        let out = Command::new(env!("CARGO_BIN_EXE_armlab"))
            .args(&args)
            .output()
            .unwrap();
        assert!(out.status.success(), "{name} --help");
        let printed = String::from_utf8(out.stdout).unwrap();
        assert!(
            same(block, &printed),
            "`{name} --help` prints something else than docs/cli.md:\n{}",
            diff(block, &printed)
        );
        sections += 1;
    }
    assert!(sections >= 9, "{sections} commands");
}

#[test]
fn keys() {
    check_page("docs/keys.md");
}

#[test]
fn schema() {
    check_page("docs/schema.md");
}

#[test]
fn reproduction() {
    check_page("docs/reproduction.md");
}

#[test]
fn studies() {
    check_page("docs/studies.md");
}

#[test]
fn interchange() {
    check_page("docs/interchange.md");
}

#[test]
fn errors() {
    check_page("docs/errors.md");
}

#[test]
fn architecture() {
    check_page("docs/architecture.md");
}

#[test]
fn tune() {
    check_page("docs/tune.md");
}

#[test]
fn performance() {
    check_page("docs/performance.md");
}

#[test]
fn the_readme_is_short() {
    let n = read("README.md").lines().count();
    assert!(
        n <= 200,
        "README.md has {n} lines; the reference belongs in docs/"
    );
}

/// Every relative link of every page names a file that exists, and a `#fragment` a heading of
/// it; the README links every page of docs/.
#[test]
fn links_resolve() {
    let mut broken = Vec::new();
    let mut linked: BTreeMap<String, bool> =
        PAGES[1..].iter().map(|p| (p.to_string(), false)).collect();
    for page in PAGES {
        let text = read(page);
        let base = Path::new(page).parent().unwrap();
        for target in links(&text) {
            if target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            let (file, fragment) = match target.split_once('#') {
                Some((f, a)) => (f, Some(a)),
                None => (target.as_str(), None),
            };
            let path = if file.is_empty() {
                PathBuf::from(page)
            } else {
                normalise(&base.join(file))
            };
            let key = path.to_string_lossy().to_string();
            if *page == "README.md"
                && let Some(seen) = linked.get_mut(&key)
            {
                *seen = true;
            }
            if !root().join(&path).exists() {
                broken.push(format!("{page}: {target}: no such file"));
                continue;
            }
            if let Some(fragment) = fragment {
                let headings = anchors(&std::fs::read_to_string(root().join(&path)).unwrap());
                if !headings.iter().any(|h| h == fragment) {
                    broken.push(format!("{page}: {target}: no such heading"));
                }
            }
        }
    }
    let unlinked: Vec<_> = linked
        .iter()
        .filter(|(_, s)| !**s)
        .map(|(p, _)| p)
        .collect();
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
    assert!(unlinked.is_empty(), "the README links none of {unlinked:?}");
}

/// The targets of `[text](target)` links outside code.
fn links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut fenced = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        let mut rest = line;
        while let Some(at) = rest.find("](") {
            let after = &rest[at + 2..];
            let Some(end) = after.find(')') else { break };
            out.push(after[..end].to_string());
            rest = &after[end..];
        }
    }
    out
}

/// GitHub's anchors of a page's headings: lower case, spaces to `-`, punctuation dropped.
fn anchors(text: &str) -> Vec<String> {
    let mut fenced = false;
    text.lines()
        .filter(|l| {
            if l.trim_start().starts_with("```") {
                fenced = !fenced;
            }
            !fenced && l.starts_with('#')
        })
        .map(|l| {
            l.trim_start_matches('#')
                .trim()
                .to_lowercase()
                .chars()
                .filter_map(|c| match c {
                    ' ' => Some('-'),
                    c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
                    _ => None,
                })
                .collect()
        })
        .collect()
}

fn normalise(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            std::path::Component::ParentDir => {
                out.pop();
            }
            std::path::Component::CurDir => {}
            c => out.push(c),
        }
    }
    out
}

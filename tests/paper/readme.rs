//! The README's preset-schema table is the parameter registry's: a test fails when the README
//! misses a key of the registry, names one that does not exist, or states a unit, range or
//! default the registry does not have. Its reproduced tables, verdicts included, are what
//! `armlab paper` prints.

const README: &str = include_str!("../../README.md");

/// The lines of the README from the schema table's header to its last row.
fn readme_table() -> String {
    let start = README
        .find("| key | unit | allowed | default | meaning |")
        .expect("the README has the schema table");
    README[start..]
        .lines()
        .take_while(|l| l.starts_with('|'))
        .map(|l| format!("{l}\n"))
        .collect()
}

#[test]
fn the_schema_table_is_the_registrys() {
    let want = armlab::schema::markdown_table();
    let got = readme_table();
    if got != want {
        let keys = |t: &str| -> Vec<String> {
            t.lines()
                .skip(2)
                .filter_map(|l| l.split('`').nth(1).map(str::to_string))
                .collect()
        };
        let (g, w) = (keys(&got), keys(&want));
        let missing: Vec<_> = w.iter().filter(|k| !g.contains(k)).collect();
        let unknown: Vec<_> = g.iter().filter(|k| !w.contains(k)).collect();
        panic!(
            "README schema table out of date.\nmissing keys: {missing:?}\nunknown keys: \
             {unknown:?}\nthe table should read:\n{want}"
        );
    }
}

/// The block after "`cargo run --release -- paper` prints" is `armlab paper`'s output.
#[test]
fn the_reproduced_tables_are_armlab_papers_output() {
    let start = README
        .find("`cargo run --release -- paper` prints")
        .expect("the README shows armlab paper");
    let block = README[start..]
        .split("```")
        .nth(1)
        .expect("a code block")
        .trim_start_matches('\n');
    let out = assert_cmd::Command::cargo_bin("armlab")
        .unwrap()
        .arg("paper")
        .output()
        .unwrap();
    assert!(out.status.success());
    let printed = String::from_utf8(out.stdout).unwrap();
    if block != printed {
        let diff: Vec<String> = block
            .lines()
            .zip(printed.lines())
            .filter(|(a, b)| a != b)
            .take(5)
            .map(|(a, b)| format!("README: {a}\nprinted: {b}"))
            .collect();
        panic!(
            "the README's tables are out of date ({} lines against {}):\n{}",
            block.lines().count(),
            printed.lines().count(),
            diff.join("\n")
        );
    }
}

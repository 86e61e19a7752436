//! The README's preset-schema table is the parameter registry's: a test fails when the README
//! misses a key of the registry, names one that does not exist, or states a unit, range or
//! default the registry does not have.

const README: &str = include_str!("../README.md");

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
    let want = armlab::params::markdown_table();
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

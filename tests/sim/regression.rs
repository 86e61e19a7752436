//! The exports stay what they were: every 100th row (and the last) of case1-m2-3's and
//! case2-b100's CSV files, stored in tests/reference/ before the controller-set refactor and its
//! speed-ups, against a fresh export. The columns must be the same, and every value within
//! 1e-12 of the stored one relative to its column's full scale (the largest magnitude in that
//! column, at least 1): the torque, for one, is ill-conditioned (ėm carries a numerical
//! derivative times k2 ≈ 945 N·m·s/rad), so a one-ulp change in the state moves it by ~1e-10
//! N·m, 5e-13 of its ±300 N·m scale.

use armlab::files::export::{CsvSink, ExportPlan};
use armlab::preset;
use armlab::report::Report;
use armlab::sim::Lab;

fn rows(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect())
        .collect();
    (header, rows)
}

fn check(stem: &str) {
    let dir = tempfile::tempdir().unwrap();
    let mut lab = Lab::new(preset::parse(preset::builtin(stem).unwrap()).unwrap());
    let kinds: Vec<_> = lab.kinds().collect();
    let signals = lab.signal_defs();
    let mut sink =
        CsvSink::create(ExportPlan::new(dir.path(), stem, &kinds), false, &signals).unwrap();
    lab.run_to_end(|s| sink.push(s).unwrap());
    sink.finish(&Report::new(stem, &lab)).unwrap();
    for kind in kinds {
        let name = format!("{stem}-{}.csv", kind.key());
        let want = std::fs::read_to_string(format!("tests/reference/{name}")).unwrap();
        let got = std::fs::read_to_string(dir.path().join(&name)).unwrap();
        let (wh, wr) = rows(&want);
        let (gh, gr) = rows(&got);
        assert_eq!(gh, wh, "{name}: columns");
        assert_eq!(gr.len(), 30_000, "{name}: rows");
        // The reference holds rows 0, 100, 200, … and the last one.
        let mut picked: Vec<&Vec<f64>> = gr.iter().step_by(100).collect();
        if (gr.len() - 1) % 100 != 0 {
            picked.push(gr.last().unwrap());
        }
        assert_eq!(picked.len(), wr.len(), "{name}: reference rows");
        let scale: Vec<f64> = (0..wh.len())
            .map(|c| wr.iter().map(|r| r[c].abs()).fold(1.0, f64::max))
            .collect();
        let mut worst = (0.0, "", 0.0);
        for (g, w) in picked.iter().zip(&wr) {
            for c in 0..wh.len() {
                let d = (g[c] - w[c]).abs() / scale[c];
                if d > worst.0 {
                    worst = (d, wh[c].as_str(), w[0]);
                }
            }
        }
        assert!(
            worst.0 <= 1e-12,
            "{name}: {} at t = {} s is {:.3e} of its scale off",
            worst.1,
            worst.2,
            worst.0
        );
    }
}

#[test]
fn case1_m2_3_exports_as_before() {
    check("case1-m2-3");
}

#[test]
fn case2_b100_exports_as_before() {
    check("case2-b100");
}

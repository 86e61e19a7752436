//! The regression test's measure, printed: for case1-m2-3 and case2-b100, the worst deviation of
//! a fresh CSV export from tests/reference/ (every 100th row and the last), relative to each
//! column's full scale (the test's limit is 1e-12).
//!
//! `cargo run --release --example deviation`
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

fn main() {
    for stem in ["case1-m2-3", "case2-b100"] {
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
            let ((wh, wr), (_, gr)) = (rows(&want), rows(&got));
            let mut picked: Vec<&Vec<f64>> = gr.iter().step_by(100).collect();
            if (gr.len() - 1) % 100 != 0 {
                picked.push(gr.last().unwrap());
            }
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
            println!(
                "{name}: worst {:.3e} of scale ({} at t = {} s)",
                worst.0, worst.1, worst.2
            );
        }
    }
}

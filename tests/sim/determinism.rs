//! Two replays of the same preset give bit-identical exports.

use armlab::files::export::{CsvSink, ExportPlan};
use armlab::preset;
use armlab::report::Report;
use armlab::sim::{ControllerKind, Lab};

fn export(dir: &std::path::Path) -> Vec<Vec<u8>> {
    let scn = preset::parse(preset::builtin("case2-b100").unwrap()).unwrap();
    let mut lab = Lab::new(scn);
    let kinds: Vec<ControllerKind> = lab.kinds().collect();
    let signals = lab.signal_defs();
    let plan = ExportPlan::new(dir, "case2-b100", &kinds);
    let mut sink = CsvSink::create(plan, false, &signals).unwrap();
    lab.run_to_end(|s| sink.push(s).unwrap());
    let paths = sink.finish(&Report::new("case2-b100", &lab)).unwrap();
    paths.iter().map(|p| std::fs::read(p).unwrap()).collect()
}

#[test]
fn two_runs_give_identical_csv() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let (x, y) = (export(a.path()), export(b.path()));
    assert_eq!(x, y);
    // One header row and N = 30 000 rows per controller.
    for (bytes, kind) in x
        .iter()
        .zip([ControllerKind::FuzzyFnn, ControllerKind::ComputedTorque])
    {
        let text = std::str::from_utf8(bytes).unwrap();
        let mut lines = text.lines();
        let header = lines.next().unwrap();
        assert!(
            header.starts_with("t_s,q1_rad,q2_rad,qd1_rad,qd2_rad,e1_rad,e2_rad,tau1_nm,tau2_nm")
        );
        assert!(
            header.ends_with("dq1_rad_s,dq2_rad_s,clamped1,clamped2"),
            "{header}"
        );
        assert_eq!(
            header.contains("tau_fn1_rad,tau_fn2_rad"),
            kind == ControllerKind::FuzzyFnn,
            "{header}"
        );
        assert_eq!(lines.count(), 30_000);
    }
}

/// `armlab run` without `--export` may step the controllers in groups on threads of their own
/// (`--jobs`): every grouping gives the lockstep report bit for bit, rule usage included, for
/// diverging runs too.
#[test]
fn runs_apart_report_what_lockstep_does() {
    use armlab::report::rules::RuleCounter;
    let all = vec![
        ControllerKind::FuzzyFnn,
        ControllerKind::ComputedTorque,
        ControllerKind::Fuzzy,
        ControllerKind::Pid,
    ];
    let cases: Vec<(&str, Vec<ControllerKind>, f64)> = vec![
        // The paper's two over a whole paper run.
        ("case1-m2-3", vec![], 30.0),
        ("case2-b150", all.clone(), 4.0),
        (
            "nominal",
            vec![ControllerKind::Pid, ControllerKind::Fuzzy],
            4.0,
        ),
        // Two controllers diverge at once, the others run on.
        ("diverge-demo", all.clone(), 2.0),
    ];
    for (stem, kinds, secs) in cases {
        let mut scn = preset::parse(preset::builtin(stem).unwrap()).unwrap();
        scn.lab.controllers = kinds;
        scn.sim.duration_s = secs;
        // The lockstep run, with its rule counter, as `run --json` did it on one thread.
        let mut lab = Lab::new(scn.clone());
        let mut counter = RuleCounter::new(&lab);
        lab.run_to_end(|s| counter.push(s));
        let lockstep = Report::new(stem, &lab).with_rules(counter.report());
        let want = serde_json::to_string(&lockstep).unwrap();
        assert!(want.contains("\"fired\""), "{stem}: no rule usage");
        for jobs in 1..=4 {
            let got =
                serde_json::to_string(&armlab::cli::run_report(stem, &scn, true, jobs)).unwrap();
            assert_eq!(got, want, "{stem} with {jobs} jobs");
        }
        if stem == "diverge-demo" {
            assert!(lockstep.any_failed() && !lockstep.failures().is_empty());
        }
    }
}

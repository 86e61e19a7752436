//! Benchmark of `armlab sweep`'s engine: 1 000 runs of the paper's two controllers (30 s each,
//! case1-m2-3 with m2 over 1 000 values of 1…9 kg), rows formatted as CSV into a sink, with
//! `--jobs 2` and `--jobs 1`. Each iteration takes seconds, so 10 flat samples. That group runs
//! the lane width `execute` picks (`ARMLAB_SWEEP_LANES`, default the CPU's); with
//! `ARMLAB_SWEEP_LANES=0` it is the scalar path.
//!
//! `sweep_per_run_lanes_vs_scalar`: the per-run cost of the lane engine (`sim::lanes::run`,
//! widths 2 and 4 and the CPU's) against the scalar Lab on the same machine in one run, 8 runs
//! of 30 s (case1-m2-3, m2 over 1…9 kg), for the paper's two controllers and each alone.
//!
//! And `armlab tune` against the sweep it must not cost more than 1.1× of (issue 21): a
//! 400-evaluation particle-swarm tune of `pid.kp[1]` over 100…100 000 on case1-m2-3 (PID alone,
//! 5 s runs), beside a 400-run sweep of the same key over the same range, both with `--jobs 2`
//! and `--jobs 1` (the tune's scaling on two cores is jobs_1 / jobs_2).
//! `cargo bench --bench sweep`

use std::hint::black_box;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use armlab::sim::lanes::{self, simd::native_width};
use armlab::sim::{ControllerKind, Lab, Scenario};
use armlab::sweep::rows::csv_writer;
use armlab::sweep::tune::search::{self, Record};
use armlab::sweep::tune::{Tune, TuneSpec};
use armlab::sweep::{Plan, SpecArgs, Todo, execute};
use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};

fn plan(runs: usize) -> Plan {
    let vary = [format!("plant.m2=1:9:{runs}")];
    Plan::load(&SpecArgs {
        preset: "case1-m2-3",
        vary: &vary,
        ..SpecArgs::default()
    })
    .expect("a valid sweep")
}

fn sweep(plan: &Plan, jobs: usize) -> u64 {
    let stop = AtomicBool::new(false);
    let columns = plan.columns();
    let mut w = csv_writer(std::io::sink());
    let todo = Todo::of(plan.total(), None);
    let done = execute(plan, &todo, jobs, &stop, |row| {
        w.write_record(columns.fields(&row))
    })
    .expect("a sink never fails");
    done.rows
}

fn benches(c: &mut Criterion) {
    let p = plan(1000);
    let mut g = c.benchmark_group("sweep_1000_runs_30s");
    g.sampling_mode(SamplingMode::Flat)
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(60));
    for jobs in [2, 1] {
        g.bench_function(format!("jobs_{jobs}"), |b| {
            b.iter(|| assert_eq!(sweep(black_box(&p), jobs), 1000))
        });
    }
    g.finish();
}

/// 8 runs of case1-m2-3 with m2 over 1…9 kg, running `kinds`.
fn runs(kinds: &[ControllerKind]) -> Vec<Scenario> {
    let base = armlab::preset::parse(armlab::preset::builtin("case1-m2-3").unwrap()).unwrap();
    (0..8)
        .map(|i| {
            let mut s = base.clone();
            s.plant.m2 = 1.0 + i as f64;
            s.lab.controllers = kinds.to_vec();
            s
        })
        .collect()
}

fn scalar(runs: &[Scenario]) -> u64 {
    runs.iter()
        .map(|s| {
            let mut lab = Lab::new(s.clone());
            lab.run_to_end(|_| {});
            lab.steps_taken()
        })
        .sum()
}

fn in_lanes(runs: &[Scenario], width: usize) -> u64 {
    let out = lanes::run(runs, width, &|| false).expect("not halted");
    out.iter().map(|r| r[0].1.metrics[0].samples()).sum()
}

fn per_run(c: &mut Criterion) {
    let mut g = c.benchmark_group("sweep_per_run_lanes_vs_scalar");
    g.sampling_mode(SamplingMode::Flat)
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(20));
    let sets: [(&str, &[ControllerKind]); 3] = [
        ("paper_two", &ControllerKind::PAPER),
        ("fuzzy_fnn", &[ControllerKind::FuzzyFnn]),
        ("computed_torque", &[ControllerKind::ComputedTorque]),
    ];
    for (name, kinds) in sets {
        let r = runs(kinds);
        g.bench_function(format!("{name}/scalar"), |b| {
            b.iter(|| assert_eq!(scalar(black_box(&r)), 8 * 30_000))
        });
        for (label, width) in [
            ("lanes_2", 2),
            ("lanes_4", 4),
            ("lanes_cpu", native_width()),
        ] {
            g.bench_function(format!("{name}/{label}"), |b| {
                b.iter(|| assert_eq!(in_lanes(black_box(&r), width), 8 * 30_000))
            });
        }
    }
    g.finish();
}

/// The setting both sides of the tune benchmark share.
const TUNE_SET: [&str; 2] = ["sim.duration_s=5", "lab.controllers=pid"];

fn tune_spec() -> TuneSpec {
    TuneSpec {
        preset: "case1-m2-3".into(),
        set: TUNE_SET.iter().map(|s| s.to_string()).collect(),
        controller: Some("pid".into()),
        alone: false,
        vary: vec!["pid.kp[1]=100:100000".into()],
        over: vec![],
        objective: "msse".into(),
        reduce: "worst".into(),
        method: "pso".into(),
        budget: 400,
        seed: 0,
        no_clamp: false,
    }
}

fn tune(t: &Tune, jobs: usize) -> usize {
    let stop = AtomicBool::new(false);
    let mut w = csv_writer(std::io::sink());
    let mut sink = |r: &Record| {
        w.write_record(armlab::sweep::tune::history::fields(r))
            .map_err(|e| e.to_string())
    };
    search::run(t, jobs, &stop, &[], &mut sink).records.len()
}

fn tune_benches(c: &mut Criterion) {
    let t = Tune::compile(tune_spec()).expect("a valid tune");
    let set: Vec<String> = TUNE_SET.iter().map(|s| s.to_string()).collect();
    let vary = ["pid.kp[1]=100:100000:400".to_string()];
    let p = Plan::load(&SpecArgs {
        preset: "case1-m2-3",
        set: &set,
        vary: &vary,
        ..SpecArgs::default()
    })
    .expect("a valid sweep");
    let mut g = c.benchmark_group("tune_400_vs_sweep_400_pid_5s");
    g.sampling_mode(SamplingMode::Flat)
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(30));
    for jobs in [2, 1] {
        g.bench_function(format!("tune_jobs_{jobs}"), |b| {
            b.iter(|| assert_eq!(tune(black_box(&t), jobs), 400))
        });
        g.bench_function(format!("sweep_jobs_{jobs}"), |b| {
            b.iter(|| assert_eq!(sweep(black_box(&p), jobs), 400))
        });
    }
    g.finish();
}

criterion_group!(sweep_benches, benches, per_run, tune_benches);
criterion_main!(sweep_benches);

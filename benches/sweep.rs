//! Benchmark of `armlab sweep`'s engine: 1 000 runs of the paper's two controllers (30 s each,
//! case1-m2-3 with m2 over 1 000 values of 1…9 kg), rows formatted as CSV into a sink, with
//! `--jobs 2` and `--jobs 1`. Each iteration takes seconds, so 10 flat samples.
//! `cargo bench --bench sweep`

use std::hint::black_box;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use armlab::sweep::rows::csv_writer;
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

criterion_group!(sweep_benches, benches);
criterion_main!(sweep_benches);

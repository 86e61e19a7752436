//! Benchmarks of `armlab::fis`: `SugenoSystem::eval` of the fuzzy controller built by
//! `from_fuzzy` against `FuzzyParams::eval` (the code it may replace), at one point and over a
//! sweep of 1024 points (inside and outside the range, so every branch is taken); and the FNN's
//! system against `Fnn::forward`.
//! `cargo bench --bench fis`

use std::hint::black_box;

use armlab::preset;
use armlab::sim::fnn::{Fnn, Gradients};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

fn scenario(stem: &str) -> armlab::sim::Scenario {
    preset::parse(preset::builtin(stem).unwrap()).unwrap()
}

/// 1024 points over 1.5× the fuzzy universe, in a scrambled order.
fn sweep(em_max: f64, dem_max: f64) -> Vec<(f64, f64)> {
    let mut s = 0x2545_F491_4F6C_DD1Du64;
    (0..1024)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let u = (s >> 11) as f64 / (1u64 << 53) as f64;
            let w = ((s >> 20) & 0xFFFF) as f64 / 65535.0;
            ((3.0 * u - 1.5) * em_max, (3.0 * w - 1.5) * dem_max)
        })
        .collect()
}

fn benches(c: &mut Criterion) {
    let scn = scenario("case1-m2-3");
    let fz = scn.ctl.fuzzy;
    let sys = fz.system().unwrap();
    c.bench_function("fuzzy_params_eval", |b| {
        b.iter(|| fz.eval(black_box(0.013), black_box(-0.21)))
    });
    c.bench_function("fis_from_fuzzy_eval", |b| {
        b.iter(|| sys.eval(black_box(0.013), black_box(-0.21)))
    });
    let pts = sweep(1.0 / fz.ge, 1.0 / fz.gde);
    let mut g = c.benchmark_group("sweep_1024");
    g.throughput(Throughput::Elements(pts.len() as u64));
    g.bench_function("fuzzy_params_eval", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &(e, d) in black_box(&pts) {
                acc += fz.eval(e, d);
            }
            acc
        })
    });
    g.bench_function("fis_from_fuzzy_eval", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &(e, d) in black_box(&pts) {
                acc += sys.eval(e, d);
            }
            acc
        })
    });
    g.finish();

    let fnn = Fnn::new(&scn.ctl.fnn);
    let fsys = fnn.system().unwrap();
    let mut grad = Gradients::default();
    c.bench_function("fnn_forward_p3", |b| {
        b.iter(|| fnn.forward(black_box(1e-3), black_box(-0.02), &mut grad))
    });
    c.bench_function("fis_from_fnn_eval_p3", |b| {
        b.iter(|| fsys.eval(black_box(1e-3), black_box(-0.02)))
    });
}

criterion_group!(fis, benches);
criterion_main!(fis);

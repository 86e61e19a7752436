//! Benchmarks of the figures: collecting a 30 s run's figure data, rendering every figure of it
//! as SVG and as PNG at the default size, and both together, run to files' bytes (the target is
//! all figures of a 30 s preset in at most 1 s).
//! `cargo bench --bench figures`

use std::hint::black_box;

use armlab::figures::{self, FigureData, FigureOptions, Format};
use armlab::preset;
use criterion::{Criterion, criterion_group, criterion_main};

fn scenario(stem: &str) -> armlab::sim::Scenario {
    preset::parse(preset::builtin(stem).unwrap()).unwrap()
}

fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("figures");
    g.sample_size(20);
    for stem in ["case1-m2-3", "case2-b100"] {
        let scn = scenario(stem);
        g.bench_function(format!("{stem}_30s_collect"), |b| {
            b.iter(|| black_box(FigureData::from_lab_run(&scn, stem)))
        });
        g.bench_function(format!("{stem}_30s_collect_and_render_both"), |b| {
            let opts = FigureOptions {
                format: Format::Both,
                ..FigureOptions::default()
            };
            b.iter(|| {
                let data = FigureData::from_lab_run(black_box(&scn), stem);
                black_box(figures::render(&data, &opts).unwrap().len())
            })
        });
        let data = FigureData::from_lab_run(&scn, stem);
        for format in [Format::Svg, Format::Png, Format::Both] {
            let opts = FigureOptions {
                format,
                ..FigureOptions::default()
            };
            g.bench_function(format!("{stem}_30s_render_all_{format}"), |b| {
                b.iter(|| {
                    let files = figures::render(black_box(&data), &opts).unwrap();
                    black_box(files.len())
                })
            });
        }
    }
    g.finish();
}

criterion_group!(figures_bench, benches);
criterion_main!(figures_bench);

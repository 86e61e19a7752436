//! Benchmarks of the simulation core: one plant RK4 step, one fuzzy evaluation, one FNN forward
//! pass with its update, one full 30 s preset run with the paper's two controllers, with all
//! four, and with each controller alone (its step cost, plant included); fuzzy + FNN alone with an
//! imported fuzzy controller, evaluated by the built-in table and by the general evaluator.
//! `cargo bench --bench core`

use std::hint::black_box;
use std::sync::Arc;

use armlab::fis::SugenoSystem;
use armlab::preset;
use armlab::sim::disturbance::Disturbance;
use armlab::sim::fnn::{Fnn, Teach};
use armlab::sim::fuzzy::{FuzzyLaw, Imported};
use armlab::sim::integrator::{ArmState, rk4_step};
use armlab::sim::{ControllerKind, Lab};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector2;

fn scenario(stem: &str) -> armlab::sim::Scenario {
    preset::parse(preset::builtin(stem).unwrap()).unwrap()
}

fn benches(c: &mut Criterion) {
    let scn = scenario("case2-b100");
    let s0 = ArmState {
        q: Vector2::new(0.2, 0.2),
        dq: Vector2::new(0.1, -0.3),
    };
    let tau = Vector2::new(50.0, 20.0);
    c.bench_function("plant_rk4_step", |b| {
        b.iter(|| {
            rk4_step(
                black_box(&scn.plant),
                black_box(&scn.disturbance),
                black_box(1.0),
                black_box(1e-3),
                black_box(&s0),
                black_box(&tau),
            )
        })
    });
    let no_dist = Disturbance::default();
    c.bench_function("plant_rk4_step_no_disturbance", |b| {
        b.iter(|| {
            rk4_step(
                black_box(&scn.plant),
                &no_dist,
                black_box(1.0),
                1e-3,
                black_box(&s0),
                black_box(&tau),
            )
        })
    });
    let fz = scn.ctl.fuzzy.clone();
    c.bench_function("fuzzy_eval", |b| {
        b.iter(|| fz.eval(black_box(0.013), black_box(-0.21)))
    });
    let mut fnn = Fnn::new(&scn.ctl.fnn);
    let teach = Teach {
        l: 0.5,
        k1: fz.k1(),
        k2: fz.k2(),
        dt: 1e-3,
    };
    c.bench_function("fnn_forward_and_update_p3", |b| {
        b.iter(|| fnn.step(black_box(1e-3), black_box(-0.02), &teach, &scn.ctl.fnn))
    });
    let mut p7 = scn.ctl.fnn;
    p7.p = 7;
    let mut fnn7 = Fnn::new(&p7);
    c.bench_function("fnn_forward_and_update_p7", |b| {
        b.iter(|| fnn7.step(black_box(1e-3), black_box(-0.02), &teach, &p7))
    });
    let mut g = c.benchmark_group("full_run");
    g.sample_size(20);
    for stem in ["case1-m2-3", "case2-b100"] {
        let scn = scenario(stem);
        g.bench_function(format!("{stem}_30s_both_controllers"), |b| {
            b.iter(|| {
                let mut lab = Lab::new(scn.clone());
                lab.run_to_end(|_| {});
                black_box(lab.steps_taken())
            })
        });
    }
    let scn = scenario("case1-m2-3");
    // `armlab run`'s own path: the report, with the rule counts of `--json` or without, on one
    // thread (lockstep) or with the controllers on two.
    for (what, rules, jobs) in [
        ("report_1_thread", false, 1),
        ("report_2_threads", false, 2),
        ("report_rules_1_thread", true, 1),
        ("report_rules_2_threads", true, 2),
    ] {
        g.bench_function(format!("case1-m2-3_30s_both_{what}"), |b| {
            b.iter(|| black_box(armlab::cli::run_report("case1-m2-3", &scn, rules, jobs)))
        });
    }
    let mut all = scn.clone();
    all.lab.controllers = ControllerKind::ALL.to_vec();
    g.bench_function("case1-m2-3_30s_four_controllers", |b| {
        b.iter(|| {
            let mut lab = Lab::new(all.clone());
            lab.run_to_end(|_| {});
            black_box(lab.steps_taken())
        })
    });
    for &kind in ControllerKind::ALL {
        let mut one = scn.clone();
        one.lab.controllers = vec![kind];
        g.bench_function(format!("case1-m2-3_30s_{}_alone", kind.key()), |b| {
            b.iter(|| {
                let mut lab = Lab::new(one.clone());
                lab.run_to_end(|_| {});
                black_box(lab.steps_taken())
            })
        });
    }
    // An imported fuzzy controller (`[fuzzy] file`), fuzzy + FNN alone: a copy of the preset's
    // own (the built-in table evaluates it, so it costs what `fuzzy_fnn_alone` costs), and the
    // same 49 rules listed in reverse order (the same function, another summation order:
    // `SugenoSystem::eval` evaluates it, the cost of the general evaluator).
    for (what, reversed) in [("imported_copy", false), ("imported_general", true)] {
        let mut one = scn.clone();
        one.lab.controllers = vec![ControllerKind::FuzzyFnn];
        import(&mut one, reversed);
        let general = matches!(one.ctl.fuzzy.law(), FuzzyLaw::System(_));
        assert_eq!(general, reversed, "{what}");
        g.bench_function(format!("case1-m2-3_30s_fuzzy_fnn_{what}"), |b| {
            b.iter(|| {
                let mut lab = Lab::new(one.clone());
                lab.run_to_end(|_| {});
                black_box(lab.steps_taken())
            })
        });
    }
    g.finish();
}

/// Gives `scn` an imported copy of its own fuzzy controller, its rules reversed if asked.
fn import(scn: &mut armlab::sim::Scenario, reversed: bool) {
    let own = scn.ctl.fuzzy.system().unwrap();
    let mut rules = own.rules().to_vec();
    if reversed {
        rules.reverse();
    }
    let sys = SugenoSystem::new(
        own.name(),
        own.inputs().clone(),
        own.output().clone(),
        rules,
        own.conjunction(),
        own.defuzzifier(),
    )
    .unwrap();
    let file = "bench.fll".to_string();
    scn.ctl.fuzzy.file = Some(file.clone());
    scn.ctl.fuzzy.imported = Some(Imported {
        file,
        system: Arc::new(sys),
    });
}

criterion_group!(core, benches);
criterion_main!(core);

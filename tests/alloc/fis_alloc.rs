//! `SugenoSystem::eval` allocates nothing: a counting global allocator (per thread) watches it
//! evaluate the fuzzy controller, the FNN and a system with more active terms than the stack
//! buffer holds (the slower path), inside, outside and at the edges of the ranges.

use crate::counting;

use counting::allocations;

use armlab::fis::{
    Conjunction, Defuzzifier, InputVariable, Membership, OutputTerm, OutputVariable, Rule,
    SugenoSystem, Term,
};
use armlab::preset;
use armlab::sim::fnn::Fnn;

/// 40 overlapping Gaussians per input: every term is active everywhere, more than eval's stack
/// buffer holds.
fn wide() -> SugenoSystem {
    let input = |name: &str| InputVariable {
        name: name.into(),
        range: [-1.0, 1.0],
        terms: (0..40)
            .map(|k| Term {
                name: format!("g{k}"),
                membership: Membership::Gaussian {
                    mean: -1.0 + k as f64 / 20.0,
                    sd: 0.5,
                },
            })
            .collect(),
    };
    let output = OutputVariable {
        name: "z".into(),
        range: [-1.0, 1.0],
        terms: vec![OutputTerm {
            name: "c".into(),
            value: 0.5,
        }],
    };
    let rules = (0..1600)
        .map(|k| Rule {
            inputs: [k / 40, k % 40],
            output: 0,
        })
        .collect();
    SugenoSystem::new(
        "wide",
        [input("a"), input("b")],
        output,
        rules,
        Conjunction::Minimum,
        Defuzzifier::WeightedAverage,
    )
    .unwrap()
}

#[test]
fn eval_allocates_nothing() {
    let scn = preset::parse(preset::builtin("case1-m2-3").unwrap()).unwrap();
    let systems = [
        scn.ctl.fuzzy.system().unwrap(),
        Fnn::new(&scn.ctl.fnn).system().unwrap(),
        wide(),
    ];
    for sys in &systems {
        let [r0, r1] = [sys.inputs()[0].range, sys.inputs()[1].range];
        let before = allocations();
        let mut sum = 0.0;
        let mut n = 0;
        for i in -30..=30 {
            for j in -30..=30 {
                let x0 = 0.5 * (r0[0] + r0[1]) + i as f64 / 20.0 * (r0[1] - r0[0]);
                let x1 = 0.5 * (r1[0] + r1[1]) + j as f64 / 20.0 * (r1[1] - r1[0]);
                let v = sys.eval(x0, x1);
                if v.is_finite() {
                    sum += v;
                    n += 1;
                }
            }
        }
        let after = allocations();
        assert!(n > 1000 && sum.is_finite(), "{}", sys.name());
        assert_eq!(
            after - before,
            0,
            "{}: {} allocations",
            sys.name(),
            after - before
        );
    }
}

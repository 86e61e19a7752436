//! The lane engine (`sim::lanes`) allocates per batch, never per step: running the tabled
//! presets 3 s and 30 s long in every lane width costs the same number of allocations (the
//! batch's lanes, controllers and measure accumulators, and the outcomes).

use crate::counting;

use counting::allocations;

use armlab::preset;
use armlab::sim::lanes;

/// Allocations of one `lanes::run` of every tabled preset, `seconds` long, `width` at a time.
fn allocations_of(seconds: f64, width: usize) -> u64 {
    let runs: Vec<_> = preset::TABLED
        .iter()
        .map(|stem| {
            let mut s = preset::parse(preset::builtin(stem).unwrap()).unwrap();
            s.sim.duration_s = seconds;
            assert!(lanes::supports(&s), "{stem}");
            s
        })
        .collect();
    let before = allocations();
    let out = lanes::run(&runs, width, &|| false).expect("not halted");
    let after = allocations();
    assert_eq!(out.len(), runs.len());
    let steps = out[0][0].1.metrics[0].samples();
    assert_eq!(steps, (seconds * 1000.0).round() as u64);
    after - before
}

#[test]
fn lane_stepping_allocates_nothing() {
    for width in lanes::simd::WIDTHS {
        let (short, long) = (allocations_of(3.0, width), allocations_of(30.0, width));
        assert_eq!(
            short, long,
            "width {width}: {short} allocations for 3 s, {long} for 30 s (27 000 steps more)"
        );
    }
}

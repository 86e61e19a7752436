//! No heap allocation per simulation step: a counting global allocator (per thread) watches
//! the Lab stepping every tabled preset after construction.

#[path = "support/counting.rs"]
mod counting;

// The other allocation tests share this binary's allocator (a binary has one).
#[path = "alloc/fis_alloc.rs"]
mod fis_alloc;
#[path = "alloc/lanes_alloc.rs"]
mod lanes_alloc;

use counting::allocations;

use armlab::preset;
use armlab::sim::{ControllerKind, Lab};

fn count(stem: &str, kinds: &[ControllerKind]) {
    count_with(stem, kinds, |_| {});
}

fn count_with(stem: &str, kinds: &[ControllerKind], f: impl Fn(&mut armlab::sim::Scenario)) {
    let mut scn = preset::parse(preset::builtin(stem).unwrap()).unwrap();
    scn.lab.controllers = kinds.to_vec();
    f(&mut scn);
    let mut lab = Lab::new(scn);
    let before = allocations();
    let mut steps = 0u64;
    let mut sum = 0.0f64;
    lab.run_to_end(|s| {
        steps += 1;
        sum += s.records.values().map(|r| r.e[0]).sum::<f64>();
    });
    let after = allocations();
    assert_eq!(steps, 30_000, "{stem}");
    assert!(sum.is_finite());
    assert_eq!(
        after - before,
        0,
        "{stem} with {kinds:?}: {} allocations in {steps} steps",
        after - before
    );
}

#[test]
fn stepping_allocates_nothing() {
    for stem in preset::TABLED {
        count(stem, &ControllerKind::PAPER);
    }
}

#[test]
fn stepping_four_controllers_allocates_nothing() {
    count("case2-b100", ControllerKind::ALL);
}

#[test]
fn stepping_with_noise_delay_filter_and_lag_allocates_nothing() {
    count_with("case1-m2-3", ControllerKind::ALL, |s| {
        s.sensor.noise_rad = [1e-4, 1e-4];
        s.sensor.seed = 3;
        s.sensor.filter_hz = 100.0;
        s.sensor.delay_steps = 1000;
        s.actuator.lag_s = 0.002;
    });
}

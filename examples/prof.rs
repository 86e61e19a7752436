//! Profiling helper: runs a built-in preset `REPS` times with the given controllers, the way
//! `armlab run` does (a fresh Lab, `run_to_end` with an empty sink). Instructions per lockstep
//! step = (I(REPS = 2) − I(REPS = 1)) / 30 000 under `valgrind --tool=callgrind`.
//!
//! `cargo run --release --example prof -- [PRESET] [REPS] [KIND,KIND,...]`
use std::hint::black_box;

use armlab::preset;
use armlab::sim::{ControllerKind, Lab};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let stem = args.first().map_or("case1-m2-3", String::as_str);
    let reps: u32 = args.get(1).map_or(1, |s| s.parse().expect("REPS"));
    let mut scn = preset::parse(preset::builtin(stem).expect("built-in preset")).expect("valid");
    if let Some(kinds) = args.get(2) {
        scn.lab.controllers = kinds
            .split(',')
            .map(|k| ControllerKind::from_key(k).expect("controller kind"))
            .collect();
    }
    let mut total = 0u64;
    for _ in 0..reps {
        let mut lab = Lab::new(scn.clone());
        lab.run_to_end(|_| {});
        total += black_box(lab.steps_taken());
    }
    println!("{total}");
}

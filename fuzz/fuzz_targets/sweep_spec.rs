//! Fuzzes the sweep spec: any text, one flag a line (`v KEY=…` for --vary, `d KEY=…` for
//! --dist, `s KEY=VALUE` for --set, `n N` for --samples, `c A,B` for --controllers, `h I/N`
//! for --shard), must give a plan or an error naming a flag; never a panic. An accepted plan
//! expands: its first runs have a point, a scenario and a verdict of `check`.
//! Run: `cargo +nightly fuzz run sweep_spec`.
#![no_main]

use armlab::schema::Override;
use armlab::preset;
use armlab::sweep::{Plan, Shard, SpecArgs};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let (mut vary, mut dist, mut set) = (Vec::new(), Vec::new(), Vec::new());
    let (mut samples, mut controllers) = (None, None);
    for line in text.lines() {
        let (flag, arg) = line.split_once(' ').unwrap_or((line, ""));
        match flag {
            "v" => vary.push(arg.to_string()),
            "d" => dist.push(arg.to_string()),
            "s" => {
                // The registry's parser alone first: a value or a message, never a panic.
                let _ = Override::parse(arg);
                set.push(arg.to_string());
            }
            "n" => samples = arg.trim().parse::<u64>().ok(),
            "c" => controllers = Some(arg.to_string()),
            "h" => {
                if let Ok(s) = Shard::parse(arg) {
                    assert!(s.index < s.count);
                }
            }
            _ => {}
        }
    }
    let base = preset::parse(preset::builtin("case1-m2-3").expect("built in"))
        .expect("a valid built-in");
    let mut scn = base;
    let overrides: Vec<Override> = set.iter().filter_map(|s| Override::parse(s).ok()).collect();
    if armlab::preset::apply_overrides(&mut scn, &overrides).is_err() {
        return;
    }
    let args = SpecArgs {
        preset: "case1-m2-3",
        set: &set,
        controllers: controllers.as_deref(),
        vary: &vary,
        samples,
        seed: samples.map(|_| 1),
        dist: &dist,
    };
    match Plan::compile(&args, scn) {
        Ok(plan) => {
            assert!(plan.total() >= 1);
            for i in 0..plan.total().min(4) {
                let p = plan.point(i);
                assert_eq!(p.values.len(), plan.keys().len());
                let _ = plan.scenario(&p);
                let _ = plan.check(i);
                assert!(plan.reproduce(&p).len() >= p.values.len());
            }
        }
        Err(e) => {
            let m = e.to_string();
            assert!(!m.is_empty());
            assert!(
                m.starts_with("--") || m.starts_with("nothing to sweep"),
                "an error names its flag: {m}"
            );
        }
    }
});

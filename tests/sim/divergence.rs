//! Divergence detection is part of the results: every cause must be found at the same step
//! with the same payload, whatever the step loop does to be fast. The expected statuses are
//! compared exactly (time and values as printed with `{:?}`, which round-trips f64).
//!
//! They were recorded before the first speed-ups (docs/performance.md), which left every one bit
//! for bit, and recorded again after the inlined sin/cos and exp and the FNN's one division per
//! membership, which round differently: every step and cause stayed; three payloads moved in
//! their last digits (1, 6 and 1 ulp). One outcome changed, for the better: with η_w = 1e200 and no
//! limits the widths grow past 1e154, where the old gradient formed σ², which overflowed to
//! ∞ and made ∞/∞ = NaN (non-finite learning after 5 samples); the gradient is now formed
//! with 1/σ and stays finite. The largest rate, 1e308, still ends in non-finite learning.

use armlab::preset;
use armlab::sim::{ControllerKind, Lab, Scenario};

fn base(stem: &str) -> Scenario {
    let mut s = preset::parse(preset::builtin(stem).unwrap()).unwrap();
    s.lab.controllers = ControllerKind::ALL.to_vec();
    s
}

/// The scenarios, each pushing some controller over one edge (unvalidated on purpose).
fn cases() -> Vec<(&'static str, Scenario)> {
    let mut v = vec![("diverge-demo", base("diverge-demo"))];
    let mut s = base("case1-m2-3");
    s.limits.max_dq_rad_s = 0.8;
    v.push(("velocity", s));
    let mut s = base("case1-m2-3");
    s.limits.max_q_rad = 0.45;
    v.push(("position", s));
    let mut s = base("case1-m2-3");
    s.ctl.fuzzy.gu = f64::NAN;
    v.push(("nan torque", s));
    let mut s = base("case1-m2-3");
    s.ctl.fnn.eta_w = f64::INFINITY;
    v.push(("inf learning rate", s));
    let mut s = base("case1-m2-3");
    s.ctl.fnn.eta_m = 1e300;
    s.ctl.fnn.eta_sigma = 1e300;
    s.limits.max_dq_rad_s = f64::INFINITY;
    s.limits.max_q_rad = f64::INFINITY;
    v.push(("huge centre rates", s));
    let mut s = base("case1-m2-3");
    s.ctl.fnn.eta_w = 1e200;
    s.limits.max_dq_rad_s = f64::INFINITY;
    s.limits.max_q_rad = f64::INFINITY;
    v.push(("huge weight rate, no limits", s));
    let mut s = base("case1-m2-3");
    s.ctl.fnn.eta_w = 1e308;
    s.limits.max_dq_rad_s = f64::INFINITY;
    s.limits.max_q_rad = f64::INFINITY;
    v.push(("largest weight rate, no limits", s));
    let mut s = base("case1-m2-3");
    s.ctl.pid.kd = [1e308, 1e308];
    s.plant.tau_max = f64::INFINITY;
    v.push(("infinite pid torque", s));
    let mut s = base("case2-b100");
    s.plant.tau_max = 1e300;
    s.ctl.pid.ki = [1e303, 1e303];
    s.ctl.computed_torque.kp = [1e300, 1e300];
    v.push(("overflowing gains", s));
    let mut s = base("case2-b100");
    s.disturbance.b = 1e7;
    v.push(("huge disturbance", s));
    v
}

fn statuses() -> Vec<String> {
    let mut out = Vec::new();
    for (name, scn) in cases() {
        let mut lab = Lab::new(scn);
        let mut steps = 0u64;
        lab.run_to_end(|_| steps += 1);
        for k in lab.kinds() {
            let run = lab.run(k).unwrap();
            out.push(format!(
                "{name} {k}: {:?} after {} samples",
                lab.status(k),
                run.samples()
            ));
        }
        out.push(format!("{name}: {steps} lockstep steps"));
    }
    out
}

#[test]
fn every_divergence_is_found_at_the_same_step_for_the_same_cause() {
    let got = statuses();
    let want: Vec<&str> = EXPECTED
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    for g in &got {
        println!("{g}");
    }
    assert_eq!(got, want);
}

const EXPECTED: &str = "
diverge-demo fuzzy_fnn: Diverged { t_s: 0.001, cause: Velocity { joint: 1, value: 10257.562131813545, limit: 1000.0 } } after 1 samples
diverge-demo computed_torque: Ok after 30000 samples
diverge-demo fuzzy: Diverged { t_s: 0.001, cause: Velocity { joint: 1, value: 10257.562131813545, limit: 1000.0 } } after 1 samples
diverge-demo pid: Ok after 30000 samples
diverge-demo smc: Ok after 30000 samples
diverge-demo: 30000 lockstep steps
velocity fuzzy_fnn: Diverged { t_s: 0.013000000000000001, cause: Velocity { joint: 2, value: 0.8251402340143021, limit: 0.8 } } after 13 samples
velocity computed_torque: Diverged { t_s: 0.022000000000000002, cause: Velocity { joint: 2, value: 0.80376679035288, limit: 0.8 } } after 22 samples
velocity fuzzy: Diverged { t_s: 0.267, cause: Velocity { joint: 1, value: 0.802294773400594, limit: 0.8 } } after 267 samples
velocity pid: Diverged { t_s: 0.015, cause: Velocity { joint: 2, value: 0.8247387252356322, limit: 0.8 } } after 15 samples
velocity smc: Ok after 30000 samples
velocity: 30000 lockstep steps
position fuzzy_fnn: Diverged { t_s: 0.14, cause: Position { joint: 2, value: 0.45098980720088827, limit: 0.45 } } after 140 samples
position computed_torque: Diverged { t_s: 0.241, cause: Position { joint: 2, value: 0.45028280171393165, limit: 0.45 } } after 241 samples
position fuzzy: Diverged { t_s: 0.7040000000000001, cause: Position { joint: 1, value: 0.45005928542388873, limit: 0.45 } } after 704 samples
position pid: Diverged { t_s: 0.179, cause: Position { joint: 2, value: 0.45070797975698085, limit: 0.45 } } after 179 samples
position smc: Diverged { t_s: 0.6990000000000001, cause: Position { joint: 1, value: 0.4503618728525206, limit: 0.45 } } after 699 samples
position: 704 lockstep steps
nan torque fuzzy_fnn: Diverged { t_s: 0.0, cause: NonFiniteTorque { joint: 1 } } after 0 samples
nan torque computed_torque: Ok after 30000 samples
nan torque fuzzy: Diverged { t_s: 0.0, cause: NonFiniteTorque { joint: 1 } } after 0 samples
nan torque pid: Ok after 30000 samples
nan torque smc: Ok after 30000 samples
nan torque: 30000 lockstep steps
inf learning rate fuzzy_fnn: Diverged { t_s: 0.001, cause: NonFiniteLearning } after 1 samples
inf learning rate computed_torque: Ok after 30000 samples
inf learning rate fuzzy: Ok after 30000 samples
inf learning rate pid: Ok after 30000 samples
inf learning rate smc: Ok after 30000 samples
inf learning rate: 30000 lockstep steps
huge centre rates fuzzy_fnn: Ok after 30000 samples
huge centre rates computed_torque: Ok after 30000 samples
huge centre rates fuzzy: Ok after 30000 samples
huge centre rates pid: Ok after 30000 samples
huge centre rates smc: Ok after 30000 samples
huge centre rates: 30000 lockstep steps
huge weight rate, no limits fuzzy_fnn: Ok after 30000 samples
huge weight rate, no limits computed_torque: Ok after 30000 samples
huge weight rate, no limits fuzzy: Ok after 30000 samples
huge weight rate, no limits pid: Ok after 30000 samples
huge weight rate, no limits smc: Ok after 30000 samples
huge weight rate, no limits: 30000 lockstep steps
largest weight rate, no limits fuzzy_fnn: Diverged { t_s: 0.002, cause: NonFiniteLearning } after 2 samples
largest weight rate, no limits computed_torque: Ok after 30000 samples
largest weight rate, no limits fuzzy: Ok after 30000 samples
largest weight rate, no limits pid: Ok after 30000 samples
largest weight rate, no limits smc: Ok after 30000 samples
largest weight rate, no limits: 30000 lockstep steps
infinite pid torque fuzzy_fnn: Ok after 30000 samples
infinite pid torque computed_torque: Ok after 30000 samples
infinite pid torque fuzzy: Ok after 30000 samples
infinite pid torque pid: Diverged { t_s: 0.001, cause: NonFiniteState } after 1 samples
infinite pid torque smc: Ok after 30000 samples
infinite pid torque: 30000 lockstep steps
overflowing gains fuzzy_fnn: Ok after 30000 samples
overflowing gains computed_torque: Diverged { t_s: 0.001, cause: NonFiniteState } after 1 samples
overflowing gains fuzzy: Ok after 30000 samples
overflowing gains pid: Diverged { t_s: 0.002, cause: NonFiniteState } after 2 samples
overflowing gains smc: Ok after 30000 samples
overflowing gains: 30000 lockstep steps
huge disturbance fuzzy_fnn: Diverged { t_s: 0.001, cause: Velocity { joint: 1, value: 25431.22596675741, limit: 1000.0 } } after 1 samples
huge disturbance computed_torque: Diverged { t_s: 0.001, cause: Velocity { joint: 1, value: 18162.45876854227, limit: 1000.0 } } after 1 samples
huge disturbance fuzzy: Diverged { t_s: 0.001, cause: Velocity { joint: 1, value: 25431.22596675741, limit: 1000.0 } } after 1 samples
huge disturbance pid: Diverged { t_s: 0.001, cause: Velocity { joint: 1, value: 32604.014496425727, limit: 1000.0 } } after 1 samples
huge disturbance smc: Diverged { t_s: 0.001, cause: Velocity { joint: 1, value: 18162.45876854227, limit: 1000.0 } } after 1 samples
huge disturbance: 1 lockstep steps
";

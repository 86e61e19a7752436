//! The realism options (`[sensor]`, `[actuator]`) and the tv measure in the core: off is the
//! ideal run bit for bit, each option at zero is the off run exactly, a noisy run reproduces
//! from its seed and differs across seeds, and a PD-like loop chatters more as the noise grows.

use armlab::preset;
use armlab::sim::{ByController, ControllerKind, Lab, Scenario, StepRecord};

/// case1-m2-3, `seconds` long, with every controller.
fn scenario(seconds: f64) -> Scenario {
    let mut s = preset::parse(preset::builtin("case1-m2-3").unwrap()).unwrap();
    s.sim.duration_s = seconds;
    s.lab.controllers = ControllerKind::ALL.to_vec();
    s
}

/// Every step's records, and the measures (tv included) of every controller at the end.
fn run(s: &Scenario) -> (Vec<ByController<StepRecord>>, Vec<String>) {
    let mut lab = Lab::new(s.clone());
    let mut steps = Vec::new();
    lab.run_to_end(|st| steps.push(st.records.clone()));
    let measures = ControllerKind::ALL
        .iter()
        .map(|&k| format!("{k}: {:?} {:?}", lab.measures(k), lab.status(k)))
        .collect();
    (steps, measures)
}

#[test]
fn each_option_at_zero_is_the_ideal_run_bit_for_bit() {
    let ideal = scenario(2.0);
    let want = run(&ideal);
    let mut zero = ideal.clone();
    zero.sensor.noise_rad = [0.0, 0.0];
    zero.sensor.seed = 12345;
    zero.sensor.delay_steps = 0;
    zero.sensor.filter_hz = 0.0;
    zero.actuator.lag_s = 0.0;
    assert!(zero.sensor.is_ideal());
    assert_eq!(run(&zero), want);
}

#[test]
fn a_noisy_run_replays_from_its_seed_and_differs_across_seeds() {
    let mut s = scenario(1.0);
    s.sensor.noise_rad = [1e-4, 5e-5];
    s.sensor.filter_hz = 50.0;
    s.sensor.seed = 1;
    let a = run(&s);
    assert_eq!(run(&s), a, "the same seed, the same run");
    // A reset lab replays it too (the noise stream starts again).
    let mut lab = Lab::new(s.clone());
    lab.run_to_end(|_| {});
    let first = lab.measures(ControllerKind::Pid);
    lab.reset();
    lab.run_to_end(|_| {});
    assert_eq!(lab.measures(ControllerKind::Pid), first);
    s.sensor.seed = 2;
    let b = run(&s);
    assert_ne!(b.1, a.1, "another seed, other measures");
    // The noise changes what the controllers do, never the truth they are measured by: the
    // first record (the true initial state) is the same.
    for k in ControllerKind::ALL {
        assert_eq!(a.0[0].get(*k).unwrap().q, b.0[0].get(*k).unwrap().q);
        assert_eq!(a.0[0].get(*k).unwrap().e, b.0[0].get(*k).unwrap().e);
    }
}

#[test]
fn delay_and_lag_change_the_run_and_measures_use_the_true_error() {
    let ideal = scenario(1.0);
    let base = run(&ideal);
    for (name, f) in [
        (
            "delay",
            Box::new(|s: &mut Scenario| s.sensor.delay_steps = 3) as Box<dyn Fn(&mut _)>,
        ),
        ("lag", Box::new(|s: &mut Scenario| s.actuator.lag_s = 0.005)),
    ] {
        let mut s = ideal.clone();
        f(&mut s);
        let (steps, measures) = run(&s);
        assert_ne!(measures, base.1, "{name}");
        for (k, rec) in steps.last().unwrap().iter() {
            // e = qd − q of the true q, whatever the controller saw.
            let qd = s.trajectory.at(0.999).q;
            assert!((rec.e[0] - (qd[0] - rec.q[0])).abs() < 1e-15, "{name} {k}");
        }
    }
}

#[test]
fn the_lag_delays_the_applied_torque_inside_the_limit() {
    let mut s = scenario(0.05);
    s.actuator.lag_s = 0.01;
    let (lagged, _) = run(&s);
    let (ideal, _) = run(&scenario(0.05));
    let kind = ControllerKind::ComputedTorque;
    // Step 0: the drive starts at rest, so the applied torque is (1 − a) of the command.
    let a = (-0.001f64 / 0.01).exp();
    let cmd = ideal[0].get(kind).unwrap().tau;
    let got = lagged[0].get(kind).unwrap().tau;
    for j in 0..2 {
        assert!(
            (got[j] - (1.0 - a) * cmd[j]).abs() < 1e-9,
            "{got:?} {cmd:?}"
        );
    }
    for step in &lagged {
        for (_, r) in step.iter() {
            assert!(r.tau.iter().all(|t| t.abs() <= s.plant.tau_max));
        }
    }
}

#[test]
fn a_noisy_pd_loop_chatters_more_as_the_noise_grows() {
    // The fuzzy controller alone is the paper's PD-like law: its tv rises with σ.
    let mut tvs = Vec::new();
    for sigma in [0.0, 1e-5, 1e-4, 1e-3] {
        let mut s = scenario(5.0);
        s.lab.controllers = vec![ControllerKind::Fuzzy];
        s.sensor.noise_rad = [sigma, sigma];
        s.sensor.seed = 7;
        let mut lab = Lab::new(s);
        lab.run_to_end(|_| {});
        let m = lab.measures(ControllerKind::Fuzzy);
        tvs.push([m[0].tv.unwrap(), m[1].tv.unwrap()]);
    }
    for w in tvs.windows(2) {
        for j in 0..2 {
            assert!(w[1][j] > w[0][j], "tv by σ: {tvs:?}");
        }
    }
}

#[test]
fn tv_is_the_mean_absolute_change_of_the_recorded_torque() {
    let s = scenario(0.5);
    let mut lab = Lab::new(s);
    let mut taus: Vec<[f64; 2]> = Vec::new();
    lab.run_to_end(|st| taus.push(st.get(ControllerKind::Pid).unwrap().tau));
    let m = lab.measures(ControllerKind::Pid);
    for j in 0..2 {
        let sum: f64 = taus.windows(2).map(|w| (w[1][j] - w[0][j]).abs()).sum();
        let want = sum / (taus.len() - 1) as f64;
        assert_eq!(m[j].tv, Some(want), "joint {}", j + 1);
    }
}

//! The lane engine (`sim::lanes`, issue 23) against the scalar path: the sweep's CSV byte for
//! byte for every forced width (`ARMLAB_SWEEP_LANES` = 1, 2, 4 against 0) and `--jobs` 1 and 2,
//! on grids with diverging runs, clamping runs, runs that leave the fuzzy table's input range
//! and disturbed runs; and, in the library, every lane's outcome against a scalar `Lab`.
//! Short runs (`sim.duration_s` 1–2 s) keep the debug build fast.

use std::path::Path;

use armlab::sim::lanes::{self, LaneOutcome};
use armlab::sim::{ControllerKind, Lab, RunStatus, Scenario};
use assert_cmd::Command;

/// The CSV of `armlab sweep preset args` with lane width `width` (0: scalar) and `jobs`.
fn csv(dir: &Path, width: usize, jobs: usize, preset: &str, args: &[&str]) -> Vec<u8> {
    let out = format!("w{width}-j{jobs}.csv");
    Command::cargo_bin("armlab")
        .expect("the armlab binary is built")
        .current_dir(dir)
        .env("ARMLAB_SWEEP_LANES", width.to_string())
        .args(["sweep", preset, "--quiet", "--force", "--out", &out])
        .args(["--jobs", &jobs.to_string()])
        .args(args)
        .assert()
        .success();
    std::fs::read(dir.join(out)).expect("the CSV is written")
}

/// Every width and job count writes the scalar path's bytes; returns them.
fn same_bytes_everywhere(preset: &str, args: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let scalar = csv(dir.path(), 0, 1, preset, args);
    for width in [1, 2, 4] {
        for jobs in [1, 2] {
            let lanes = csv(dir.path(), width, jobs, preset, args);
            assert!(
                lanes == scalar,
                "{preset} {args:?}: width {width}, --jobs {jobs} differs from the scalar CSV:\n\
                 {}\n---\n{}",
                String::from_utf8_lossy(&scalar),
                String::from_utf8_lossy(&lanes)
            );
        }
    }
    String::from_utf8(scalar).unwrap()
}

/// The CSV's column `name` over its rows.
fn column(text: &str, name: &str) -> Vec<String> {
    let mut rd = csv::Reader::from_reader(text.as_bytes());
    let at = rd
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    rd.records().map(|r| r.unwrap()[at].to_string()).collect()
}

#[test]
fn lanes_write_the_scalar_bytes_with_clamping() {
    // m2 up to 60 kg at a 60 N·m limit and without one: clamping rows and rows that never
    // clamp; 14 runs leave the last batch of 4 half empty.
    let text = same_bytes_everywhere(
        "case1-m2-3",
        &[
            "--set",
            "sim.duration_s=1.5",
            "--vary",
            "plant.m2=0.5:60:7",
            "--vary",
            "plant.tau_max=60,1e9",
        ],
    );
    let clamped = column(&text, "fuzzy_fnn_clamped1");
    assert!(
        clamped.iter().any(|c| c != "0"),
        "some run clamps: {clamped:?}"
    );
    assert!(
        clamped.iter().any(|c| c == "0"),
        "some run does not: {clamped:?}"
    );
}

#[test]
fn lanes_write_the_scalar_bytes_for_the_divergence_demo() {
    // Gu from 1 to 1e8 N·m: fuzzy + FNN diverges in some lanes and not in others of a batch,
    // at different steps; computed torque runs on.
    let text = same_bytes_everywhere(
        "diverge-demo",
        &[
            "--set",
            "sim.duration_s=1",
            "--vary",
            "fuzzy.gu=1,300,3e4,1e6,1e8",
            "--vary",
            "plant.m2=1,9",
        ],
    );
    let status = column(&text, "fuzzy_fnn_status");
    assert!(status.iter().any(|s| s == "diverged"), "{status:?}");
    assert!(status.iter().any(|s| s == "ok"), "{status:?}");
    let ct = column(&text, "computed_torque_status");
    assert!(ct.iter().all(|s| s == "ok"), "{ct:?}");
}

#[test]
fn lanes_write_the_scalar_bytes_beyond_the_fuzzy_range_and_with_a_disturbance() {
    // Ge up to 40/rad: the fuzzy table's inputs are clamped to ±1 (checked below on a Lab);
    // b = 0 and b ≠ 0 in one batch; and one controller alone.
    same_bytes_everywhere(
        "case2-b100",
        &[
            "--set",
            "sim.duration_s=1",
            "--vary",
            "fuzzy.ge=1,40",
            "--vary",
            "disturbance.b=0,150,-80",
        ],
    );
    same_bytes_everywhere(
        "case1-m2-3",
        &[
            "--set",
            "sim.duration_s=1",
            "--controllers",
            "computed_torque",
            "--vary",
            "plant.m2=1:9:3",
        ],
    );
    let mut s = scenario("case2-b100");
    s.sim.duration_s = 1.0;
    s.ctl.fuzzy.ge = 40.0;
    let mut lab = Lab::new(s.clone());
    let mut beyond = false;
    lab.run_to_end(|step| {
        let em = step
            .get(ControllerKind::FuzzyFnn)
            .map_or(0.0, |r| r.signals[0][0]);
        beyond |= (s.ctl.fuzzy.ge * em).abs() > 1.0;
    });
    assert!(beyond, "ge = 40 takes the fuzzy input past ±1");
    assert!(lanes::supports(&s));
}

fn scenario(stem: &str) -> Scenario {
    armlab::preset::parse(armlab::preset::builtin(stem).expect("built in")).expect("parses")
}

/// Lane outcomes equal to a scalar Lab's run, to the bit.
fn assert_same(lab: &Lab, outs: &[(ControllerKind, LaneOutcome)], what: &str) {
    let kinds: Vec<_> = lab.kinds().collect();
    assert_eq!(
        kinds,
        outs.iter().map(|(k, _)| *k).collect::<Vec<_>>(),
        "{what}"
    );
    for (kind, o) in outs {
        let run = lab.run(*kind).unwrap();
        assert_eq!(o.status, run.status(), "{what} {kind}");
        assert_eq!(o.clamped, run.clamped_steps(), "{what} {kind}");
        for j in 0..2 {
            let (a, b) = (o.metrics[j].measures(&lab.scenario().measures), {
                run.accumulator(j).measures(&lab.scenario().measures)
            });
            let bits = |m: armlab::sim::metrics::JointMeasures| {
                [m.msse, m.mse, m.msat, m.ts].map(|v| v.map(f64::to_bits))
            };
            assert_eq!(bits(a), bits(b), "{what} {kind} joint {}", j + 1);
            assert_eq!(o.metrics[j].samples(), run.samples(), "{what} {kind}");
        }
    }
}

#[test]
fn every_lane_is_the_scalar_lab_in_the_library() {
    // Runs that differ in every parameter kind the engine takes per lane, and that end
    // differently: at a non-finite torque, by speed, at the end.
    let base = scenario("diverge-demo");
    let mut runs = Vec::new();
    for (i, gu) in [1.0, 50.0, 1e8, 3e3, 1e6, 1.0, 20.0]
        .into_iter()
        .enumerate()
    {
        let mut s = base.clone();
        s.sim.duration_s = 0.5 + 0.25 * i as f64;
        s.ctl.fuzzy.gu = gu;
        s.plant.m2 = 1.0 + i as f64;
        s.plant.tau_max = if i % 2 == 0 { 1e9 } else { 80.0 };
        s.disturbance.b = [0.0, 100.0, 0.0, -40.0, 0.0, 0.0, 7.0][i];
        s.initial.q_rad = [0.2 - 0.1 * i as f64, 0.2];
        s.trajectory.omega_rad_s = [1.0 + 0.5 * i as f64, 1.0];
        s.ctl.fnn.eta_w = 0.01 * (i + 1) as f64;
        s.ctl.computed_torque.kp = [250.0 + 100.0 * i as f64, 280.0];
        assert!(lanes::supports(&s), "run {i}");
        runs.push(s);
    }
    let mut statuses = Vec::new();
    for width in armlab::sim::lanes::simd::WIDTHS {
        let outs = lanes::run(&runs, width, &|| false).expect("not halted");
        assert_eq!(outs.len(), runs.len());
        for (i, (s, o)) in runs.iter().zip(&outs).enumerate() {
            let mut lab = Lab::new(s.clone());
            lab.run_to_end(|_| {});
            assert_same(&lab, o, &format!("width {width}, run {i}"));
            statuses.push(lab.status(ControllerKind::FuzzyFnn));
        }
    }
    assert!(
        statuses
            .iter()
            .any(|s| matches!(s, RunStatus::Diverged { .. }))
    );
    assert!(statuses.contains(&RunStatus::Ok));
}

#[test]
fn what_the_lanes_do_not_take_goes_to_the_scalar_path() {
    let s = scenario("case1-m2-3");
    assert!(lanes::supports(&s));
    let mut off = s.clone();
    off.ctl.fnn.enabled = false;
    let mut after = s.clone();
    after.ctl.fnn.update = armlab::sim::fnn::FnnUpdate::After;
    let mut pid = s.clone();
    pid.lab.controllers = vec![ControllerKind::FuzzyFnn, ControllerKind::Pid];
    let mut file = s.clone();
    file.ctl.fuzzy.file = Some("rules.fll".into());
    let mut noise = s.clone();
    noise.sensor.noise_rad = [1e-4, 1e-4];
    let mut filter = s.clone();
    filter.sensor.filter_hz = 50.0;
    let mut delay = s.clone();
    delay.sensor.delay_steps = 1;
    let mut lag = s.clone();
    lag.actuator.lag_s = 1e-3;
    let mut seed_only = s.clone();
    seed_only.sensor.seed = 7;
    assert!(
        lanes::supports(&seed_only),
        "a seed without noise is an ideal sensor"
    );
    for (what, t) in [
        ("fnn off", off),
        ("update after", after),
        ("pid", pid),
        ("a file", file),
        ("sensor noise", noise),
        ("a rate filter", filter),
        ("a delay", delay),
        ("an actuator lag", lag),
    ] {
        assert!(!lanes::supports(&t), "{what}");
    }
    let mut p5 = s.clone();
    p5.ctl.fnn.p = 5;
    assert!(lanes::supports(&p5) && !lanes::same_shape(&s, &p5));
    // Such a sweep still writes the scalar bytes (its spans fall back).
    same_bytes_everywhere(
        "case1-m2-3",
        &[
            "--set",
            "sim.duration_s=1",
            "--vary",
            "fnn.p=3,5",
            "--vary",
            "plant.m2=1,9",
            "--controllers",
            "fuzzy_fnn,computed_torque,pid",
        ],
    );
    // A sweep with the realism options on, noise seeded per run: the scalar bytes too.
    same_bytes_everywhere(
        "case1-m2-3",
        &[
            "--set",
            "sim.duration_s=1",
            "--set",
            "sensor.noise_rad=[1e-4,1e-4]",
            "--set",
            "actuator.lag_s=1e-3",
            "--vary",
            "plant.m2=1,9",
        ],
    );
}

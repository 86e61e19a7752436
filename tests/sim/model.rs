//! Tests that would catch a wrong plant model or integrator.

use armlab::sim::disturbance::Disturbance;
use armlab::sim::integrator::{ArmState, rk4_step};
use armlab::sim::plant::PlantParams;
use nalgebra::Vector2;
use proptest::prelude::*;

fn plant(g: f64) -> PlantParams {
    PlantParams {
        m1: 0.4,
        m2: 3.0,
        g,
        ..PlantParams::NOMINAL
    }
}

proptest! {
    #[test]
    fn mass_matrix_is_symmetric_positive_definite(q1 in -10.0..10.0f64, q2 in -10.0..10.0f64,
                                                  m2 in 0.1..20.0f64) {
        let p = PlantParams { m2, ..PlantParams::NOMINAL };
        let m = p.mass_matrix(&Vector2::new(q1, q2));
        prop_assert_eq!(m[(0, 1)], m[(1, 0)]);
        prop_assert!(m[(0, 0)] > 0.0);
        prop_assert!(m.determinant() > 0.0);
        let eig = m.symmetric_eigenvalues();
        prop_assert!(eig.iter().all(|&l| l > 0.0));
    }

    #[test]
    fn gravity_is_the_gradient_of_potential_energy(q1 in -4.0..4.0f64, q2 in -4.0..4.0f64) {
        let p = plant(9.81);
        let q = Vector2::new(q1, q2);
        let g = p.gravity(&q);
        let h = 1e-6;
        for i in 0..2 {
            let mut a = q; a[i] += h;
            let mut b = q; b[i] -= h;
            let fd = (p.potential_energy(&a) - p.potential_energy(&b)) / (2.0 * h);
            prop_assert!((fd - g[i]).abs() < 1e-6, "joint {}: fd {} vs g {}", i, fd, g[i]);
        }
    }
}

fn simulate(p: &PlantParams, s0: ArmState, tau: Vector2<f64>, dt: f64, t_end: f64) -> ArmState {
    let n = (t_end / dt).round() as usize;
    let mut s = s0;
    for k in 0..n {
        s = rk4_step(p, &Disturbance::default(), k as f64 * dt, dt, &s, &tau);
    }
    s
}

fn start() -> ArmState {
    ArmState {
        q: Vector2::new(0.3, -0.8),
        dq: Vector2::new(1.5, -2.0),
    }
}

#[test]
fn energy_is_conserved_without_torque_or_gravity() {
    let p = plant(0.0);
    let e0 = start().energy(&p);
    let s = simulate(&p, start(), Vector2::zeros(), 0.001, 10.0);
    let rel = (s.energy(&p) - e0).abs() / e0;
    assert!(rel < 1e-10, "relative energy drift {rel:e}");
    // The motion is not trivial: the coupled links exchanged energy.
    assert!((s.q - start().q).norm() > 1.0);
}

#[test]
fn energy_is_conserved_with_gravity_and_no_torque() {
    let p = plant(9.81);
    let e0 = start().energy(&p);
    let s = simulate(&p, start(), Vector2::zeros(), 0.001, 10.0);
    assert!((s.energy(&p) - e0).abs() < 1e-7 * e0.abs().max(1.0));
}

#[test]
fn power_balance_de_dt_equals_qdot_tau() {
    // With a held torque and no disturbance, E(t + h) − E(t) = ∫ q̇ᵀτ dt.
    let p = plant(9.81);
    let tau = Vector2::new(40.0, -25.0);
    let dt = 1e-4;
    let mut s = start();
    for k in 0..2000 {
        let s1 = rk4_step(&p, &Disturbance::default(), k as f64 * dt, dt, &s, &tau);
        let de = s1.energy(&p) - s.energy(&p);
        let work = 0.5 * (s.dq + s1.dq).dot(&tau) * dt; // trapezoid
        assert!(
            (de - work).abs() < 1e-8 * (1.0 + work.abs()),
            "step {k}: dE {de:e} vs work {work:e}"
        );
        s = s1;
    }
}

#[test]
fn rk4_is_fourth_order() {
    let p = plant(9.81);
    let tau = Vector2::new(10.0, 5.0);
    let t = 2.0;
    let reference = simulate(&p, start(), tau, 1e-4, t);
    let err = |dt: f64| {
        let s = simulate(&p, start(), tau, dt, t);
        (s.q - reference.q).norm() + (s.dq - reference.dq).norm()
    };
    let (e1, e2, e3) = (err(0.04), err(0.02), err(0.01));
    let o1 = (e1 / e2).log2();
    let o2 = (e2 / e3).log2();
    assert!(
        (3.6..4.4).contains(&o1),
        "observed order {o1} ({e1:e} → {e2:e})"
    );
    assert!(
        (3.6..4.4).contains(&o2),
        "observed order {o2} ({e2:e} → {e3:e})"
    );
}

#[test]
fn the_disturbance_loads_the_plant() {
    // D = [b q1 q̇1 sin t ; b q2 q̇2 cos t] enters as a load: same state, b > 0, less acceleration
    // on joint 2 at t = 0 where cos t = 1 and q2 q̇2 > 0.
    let p = plant(9.81);
    let s = ArmState {
        q: Vector2::new(0.3, 0.5),
        dq: Vector2::new(0.2, 1.0),
    };
    let d = Disturbance { b: 100.0 };
    let load = d.load(0.0, &s.q, &s.dq);
    assert_eq!(load[0], 0.0);
    assert!((load[1] - 100.0 * 0.5 * 1.0).abs() < 1e-12);
    let a0 = p.acceleration(
        &armlab::sim::plant::Trig::of(&s.q),
        &s.dq,
        &Vector2::zeros(),
        &Vector2::zeros(),
    );
    let a1 = p.acceleration(
        &armlab::sim::plant::Trig::of(&s.q),
        &s.dq,
        &Vector2::zeros(),
        &load,
    );
    let m = p.mass_matrix(&s.q);
    assert!(((m * (a0 - a1)) - load).norm() < 1e-9);
}

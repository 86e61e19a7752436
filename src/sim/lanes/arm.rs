//! The plant, its RK4 step and the computed-torque law on L lanes: the arithmetic of
//! `PlantParams::accel`, `rk4_lanes` and `ComputedTorque::torque`, operation for operation.

use super::simd::Lane;
use crate::sim::fastmath::lane_math::sin_cos_lanes;
use crate::sim::plant::PlantParams;

/// Loads lane i of a vector from `f(i)` for each of its lanes.
#[inline(always)]
pub fn gather<V: Lane>(f: impl Fn(usize) -> f64) -> V {
    let mut a = [0.0; 4];
    for (i, v) in a.iter_mut().enumerate().take(V::L) {
        *v = f(i);
    }
    V::load(&a)
}

/// A 2-vector per lane.
pub type Pair<V> = [V; 2];

/// A plant state per lane.
#[derive(Clone, Copy)]
pub struct ArmLanes<V> {
    /// q.
    pub q: Pair<V>,
    /// q̇.
    pub dq: Pair<V>,
}

/// The trigonometry of q per lane (`Trig`).
#[derive(Clone, Copy)]
pub struct TrigLanes<V> {
    c1: V,
    s2: V,
    c2: V,
    /// cos(q1 + q2) from the parts (sin(q1 + q2) is not used by the dynamics).
    c12: V,
}

impl<V: Lane> TrigLanes<V> {
    /// `Trig::of(q)` on every lane.
    #[inline(always)]
    pub fn of(q: &Pair<V>) -> Self {
        let (s1, c1) = sin_cos_lanes(q[0]);
        let (s2, c2) = sin_cos_lanes(q[1]);
        TrigLanes {
            c1,
            s2,
            c2,
            c12: c1 * c2 - s1 * s2,
        }
    }
}

/// A plant's (or a nominal model's) parameters per lane, with the products the dynamics take
/// from them (each the same operations as in `PlantParams::accel`).
#[derive(Clone, Copy)]
pub struct PlantLanes<V> {
    m1: V,
    m2: V,
    r1: V,
    j1: V,
    j2: V,
    g: V,
    /// m2 r2 r2.
    a: V,
    /// m2 r1 r2.
    m2r1r2: V,
    /// (m1 + m2) r1 r1.
    base11: V,
    /// g m2 r2.
    gm2r2: V,
}

impl<V: Lane> PlantLanes<V> {
    /// The plants of `lanes` (lane i from `lanes(i)`).
    pub fn of(lanes: impl Fn(usize) -> PlantParams) -> Self {
        let f = |get: fn(&PlantParams) -> f64| gather::<V>(|i| get(&lanes(i)));
        PlantLanes {
            m1: f(|p| p.m1),
            m2: f(|p| p.m2),
            r1: f(|p| p.r1),
            j1: f(|p| p.j1),
            j2: f(|p| p.j2),
            g: f(|p| p.g),
            a: f(|p| p.m2 * p.r2 * p.r2),
            m2r1r2: f(|p| p.m2 * p.r1 * p.r2),
            base11: f(|p| (p.m1 + p.m2) * p.r1 * p.r1),
            gm2r2: f(|p| p.g * p.m2 * p.r2),
        }
    }

    /// (m11, m12, m22).
    #[inline(always)]
    fn mass(&self, t: &TrigLanes<V>) -> (V, V, V) {
        let b = self.m2r1r2 * t.c2;
        let m11 = self.base11 + self.a + V::splat(2.0) * b + self.j1;
        (m11, self.a + b, self.a + self.j2)
    }

    /// (g1, g2).
    #[inline(always)]
    fn gravity(&self, t: &TrigLanes<V>) -> Pair<V> {
        let g2 = self.gm2r2 * t.c12;
        [self.g * (self.m1 + self.m2) * self.r1 * t.c1 + g2, g2]
    }

    /// q̈ = M⁻¹ (τ − C q̇ − g − load), as `PlantParams::accel`.
    #[inline(always)]
    pub fn accel(
        &self,
        t: &TrigLanes<V>,
        dq: &Pair<V>,
        tau: &Pair<V>,
        load: Option<Pair<V>>,
    ) -> Pair<V> {
        let (m11, m12, m22) = self.mass(t);
        let b12 = self.m2r1r2 * t.s2;
        let [g1, g2] = self.gravity(t);
        let two = V::splat(2.0);
        let mut r0 = tau[0] + b12 * (two * dq[0] * dq[1] + dq[1] * dq[1]) - g1;
        let mut r1 = tau[1] - b12 * dq[0] * dq[0] - g2;
        if let Some(load) = load {
            r0 = r0 - load[0];
            r1 = r1 - load[1];
        }
        let inv = V::splat(1.0) / (m11 * m22 - m12 * m12);
        [(m22 * r0 - m12 * r1) * inv, (m11 * r1 - m12 * r0) * inv]
    }

    /// M̂ u + Ĉ q̇ + ĝ (`PlantParams::inverse_dynamics_at`).
    #[inline(always)]
    pub fn inverse_dynamics(&self, t: &TrigLanes<V>, dq: &Pair<V>, u: &Pair<V>) -> Pair<V> {
        let (m11, m12, m22) = self.mass(t);
        let mu = [m11 * u[0] + m12 * u[1], m12 * u[0] + m22 * u[1]];
        let b12 = self.m2r1r2 * t.s2;
        let two = V::splat(2.0);
        let c = [
            -b12 * (two * dq[0] * dq[1] + dq[1] * dq[1]),
            b12 * dq[0] * dq[0],
        ];
        let g = self.gravity(t);
        [mu[0] + c[0] + g[0], mu[1] + c[1] + g[1]]
    }
}

/// The disturbance of one step per lane: b, and sin/cos of t, t + dt/2 and t + dt
/// (`StepLoad`); `None` when no lane has one.
pub struct LoadLanes<V> {
    b: V,
    /// b == 0 per lane: the scalar load is exactly 0 there.
    off: V,
    sin_cos: [(V, V); 3],
}

impl<V: Lane> LoadLanes<V> {
    /// The load over [t, t + dt] for disturbance gains `b`.
    #[inline(always)]
    pub fn over_step(b: V, t: V, dt: V) -> Self {
        let h2 = V::splat(0.5) * dt;
        LoadLanes {
            b,
            off: b.eq(V::splat(0.0)),
            sin_cos: [
                sin_cos_lanes(t),
                sin_cos_lanes(t + h2),
                sin_cos_lanes(t + dt),
            ],
        }
    }

    /// D at `stage` (0: t, 1: t + dt/2, 2: t + dt), as `StepLoad::load`.
    #[inline(always)]
    fn load(&self, stage: usize, q: &Pair<V>, dq: &Pair<V>) -> Pair<V> {
        let (s, c) = self.sin_cos[stage];
        let zero = V::splat(0.0);
        [
            self.off.select(zero, self.b * q[0] * dq[0] * s),
            self.off.select(zero, self.b * q[1] * dq[1] * c),
        ]
    }
}

#[inline(always)]
fn stage_accel<V: Lane>(
    p: &PlantLanes<V>,
    load: Option<&LoadLanes<V>>,
    stage: usize,
    s: &ArmLanes<V>,
    trig: &TrigLanes<V>,
    tau: &Pair<V>,
) -> Pair<V> {
    let d = load.map(|l| l.load(stage, &s.q, &s.dq));
    p.accel(trig, &s.dq, tau, d)
}

#[inline(always)]
fn axpy<V: Lane>(x: &Pair<V>, y: &Pair<V>, h: V) -> Pair<V> {
    [x[0] + y[0] * h, x[1] + y[1] * h]
}

/// One RK4 step over dt with τ held, as `rk4_lanes` for one plant.
#[inline(always)]
pub fn rk4<V: Lane>(
    p: &PlantLanes<V>,
    load: Option<&LoadLanes<V>>,
    dt: V,
    s: &ArmLanes<V>,
    trig0: &TrigLanes<V>,
    tau: &Pair<V>,
) -> ArmLanes<V> {
    let h2 = V::splat(0.5) * dt;
    let k1v = stage_accel(p, load, 0, s, trig0, tau);
    let s2 = ArmLanes {
        q: axpy(&s.q, &s.dq, h2),
        dq: axpy(&s.dq, &k1v, h2),
    };
    let k2v = stage_accel(p, load, 1, &s2, &TrigLanes::of(&s2.q), tau);
    let s3 = ArmLanes {
        q: axpy(&s.q, &s2.dq, h2),
        dq: axpy(&s.dq, &k2v, h2),
    };
    let k3v = stage_accel(p, load, 1, &s3, &TrigLanes::of(&s3.q), tau);
    let w = dt / V::splat(6.0);
    let s4 = ArmLanes {
        q: axpy(&s.q, &s3.dq, dt),
        dq: axpy(&s.dq, &k3v, dt),
    };
    let k4v = stage_accel(p, load, 2, &s4, &TrigLanes::of(&s4.q), tau);
    let two = V::splat(2.0);
    let sum = |a: V, b: V, c: V, d: V| (a + two * b + two * c + d) * w;
    ArmLanes {
        q: [
            s.q[0] + sum(s.dq[0], s2.dq[0], s3.dq[0], s4.dq[0]),
            s.q[1] + sum(s.dq[1], s2.dq[1], s3.dq[1], s4.dq[1]),
        ],
        dq: [
            s.dq[0] + sum(k1v[0], k2v[0], k3v[0], k4v[0]),
            s.dq[1] + sum(k1v[1], k2v[1], k3v[1], k4v[1]),
        ],
    }
}

/// The computed-torque law's gains per lane and its nominal model.
pub struct CtLanes<V> {
    /// kp per joint.
    pub kp: Pair<V>,
    /// kv per joint.
    pub kv: Pair<V>,
    /// The nominal model.
    pub model: PlantLanes<V>,
}

/// The reference per lane: qd, q̇d, q̈d.
#[derive(Clone, Copy)]
pub struct RefLanes<V> {
    /// qd.
    pub q: Pair<V>,
    /// q̇d.
    pub dq: Pair<V>,
    /// q̈d.
    pub ddq: Pair<V>,
}

impl<V: Lane> CtLanes<V> {
    /// τ = M̂ u + Ĉ q̇ + ĝ, u = q̈d + kv ė + kp e (`ComputedTorque::torque`).
    #[inline(always)]
    pub fn torque(&self, r: &RefLanes<V>, x: &ArmLanes<V>, trig: &TrigLanes<V>) -> Pair<V> {
        let u = [0, 1].map(|i| {
            let e = r.q[i] - x.q[i];
            let de = r.dq[i] - x.dq[i];
            r.ddq[i] + self.kv[i] * de + self.kp[i] * e
        });
        self.model.inverse_dynamics(trig, &x.dq, &u)
    }
}

//! The 2-link planar arm of the paper (SPEC §1):
//!
//! ```text
//! τ = M(q) q̈ + C(q, q̇) q̇ + g(q) + D(q, q̇, t)
//!
//! M11 = (m1 + m2) r1² + m2 r2² + 2 m2 r1 r2 cos q2 + J1
//! M12 = M21 = m2 r2² + m2 r1 r2 cos q2
//! M22 = m2 r2² + J2
//! C q̇ = [ −B12 (2 q̇1 q̇2 + q̇2²) ;  B12 q̇1² ],   B12 = m2 r1 r2 sin q2
//! g1  = g0 [ (m1 + m2) r1 cos q1 + m2 r2 cos(q1 + q2) ],   g2 = g0 m2 r2 cos(q1 + q2)
//! ```
//!
//! Point masses m1, m2 at the link ends, joint-side inertias J1, J2, angles from the horizontal
//! with q2 relative to link 1, gravity along −y.

use super::fastmath::{sin_cos, sin_cos_kept};
use nalgebra::{Matrix2, Vector2};
use serde::{Deserialize, Serialize};

use super::param::{ParamRow, Range};

/// Physical parameters of the arm. Units: kg, m, kg·m², m/s², N·m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantParams {
    /// Mass at the end of link 1 (kg).
    pub m1: f64,
    /// Mass at the end of link 2, payload included (kg).
    pub m2: f64,
    /// Length of link 1 (m).
    pub r1: f64,
    /// Length of link 2 (m).
    pub r2: f64,
    /// Joint-side inertia of joint 1 (kg·m²).
    pub j1: f64,
    /// Joint-side inertia of joint 2 (kg·m²).
    pub j2: f64,
    /// Gravitational acceleration g0 (m/s²); the paper's figures need 9.81 (SPEC §1).
    #[serde(default = "default_g")]
    pub g: f64,
    /// Torque limit of each joint drive (N·m): every applied torque is clamped to ±tau_max.
    #[serde(default = "default_tau_max")]
    pub tau_max: f64,
}

fn default_g() -> f64 {
    9.81
}

fn default_tau_max() -> f64 {
    300.0
}

impl PlantParams {
    /// The paper's nominal arm: m1 = 0.5 kg, m2 = 1.5 kg, r1 = 1 m, r2 = 0.8 m, J1 = J2 = 5 kg·m².
    pub const NOMINAL: PlantParams = PlantParams {
        m1: 0.5,
        m2: 1.5,
        r1: 1.0,
        r2: 0.8,
        j1: 5.0,
        j2: 5.0,
        g: 9.81,
        tau_max: 300.0,
    };

    /// Inertia matrix M(q).
    #[inline]
    pub fn mass_matrix(&self, q: &Vector2<f64>) -> Matrix2<f64> {
        self.mass_matrix_at(&Trig::of(q))
    }

    /// The torque that gives acceleration `u` at the state `(t, dq)`, by this model:
    /// M(q)·u + C(q, q̇) + g(q) (computed torque's law, and the nominal part of sliding mode's).
    #[inline]
    pub fn inverse_dynamics_at(
        &self,
        t: &Trig,
        dq: &Vector2<f64>,
        u: Vector2<f64>,
    ) -> Vector2<f64> {
        self.mass_matrix_at(t) * u + self.coriolis_at(t, dq) + self.gravity_at(t)
    }

    /// Inertia matrix from the trigonometry of q.
    #[inline]
    pub fn mass_matrix_at(&self, t: &Trig) -> Matrix2<f64> {
        let a = self.m2 * self.r2 * self.r2;
        let b = self.m2 * self.r1 * self.r2 * t.c2;
        let m11 = (self.m1 + self.m2) * self.r1 * self.r1 + a + 2.0 * b + self.j1;
        let m12 = a + b;
        let m22 = a + self.j2;
        Matrix2::new(m11, m12, m12, m22)
    }

    /// Coriolis and centrifugal torques C(q, q̇) q̇.
    #[inline]
    pub fn coriolis(&self, q: &Vector2<f64>, dq: &Vector2<f64>) -> Vector2<f64> {
        self.coriolis_at(&Trig::of(q), dq)
    }

    /// Coriolis and centrifugal torques from the trigonometry of q.
    #[inline]
    pub fn coriolis_at(&self, t: &Trig, dq: &Vector2<f64>) -> Vector2<f64> {
        let b12 = self.m2 * self.r1 * self.r2 * t.s2;
        Vector2::new(
            -b12 * (2.0 * dq[0] * dq[1] + dq[1] * dq[1]),
            b12 * dq[0] * dq[0],
        )
    }

    /// Gravity torques g(q).
    #[inline]
    pub fn gravity(&self, q: &Vector2<f64>) -> Vector2<f64> {
        self.gravity_at(&Trig::of(q))
    }

    /// Gravity torques from the trigonometry of q.
    #[inline]
    pub fn gravity_at(&self, t: &Trig) -> Vector2<f64> {
        let g2 = self.g * self.m2 * self.r2 * t.c12;
        Vector2::new(self.g * (self.m1 + self.m2) * self.r1 * t.c1 + g2, g2)
    }

    /// Kinetic energy ½ q̇ᵀ M q̇ (J).
    pub fn kinetic_energy(&self, q: &Vector2<f64>, dq: &Vector2<f64>) -> f64 {
        0.5 * dq.dot(&(self.mass_matrix(q) * dq))
    }

    /// Potential energy, zero with both links horizontal (J); its gradient is g(q).
    pub fn potential_energy(&self, q: &Vector2<f64>) -> f64 {
        self.g
            * ((self.m1 + self.m2) * self.r1 * libm::sin(q[0])
                + self.m2 * self.r2 * libm::sin(q[0] + q[1]))
    }

    /// Where the point masses are (m), shoulder at the origin, x along q1 = 0, y up: the elbow
    /// `r1 (cos q1, sin q1)` and the tip `elbow + r2 (cos(q1 + q2), sin(q1 + q2))`, the
    /// geometry M, C and g are derived from (the potential energy is g0 (m1 y_elbow + m2 y_tip)).
    pub fn joint_positions(&self, q: [f64; 2]) -> [[f64; 2]; 2] {
        let (s1, c1) = (libm::sin(q[0]), libm::cos(q[0]));
        let (s12, c12) = (libm::sin(q[0] + q[1]), libm::cos(q[0] + q[1]));
        let elbow = [self.r1 * c1, self.r1 * s1];
        [elbow, [elbow[0] + self.r2 * c12, elbow[1] + self.r2 * s12]]
    }

    /// Joint accelerations q̈ = M⁻¹ (τ − C q̇ − g − D) for a given load torque `load` (= D), from
    /// the trigonometry of q: the same formulas as [`Self::mass_matrix_at`],
    /// [`Self::coriolis_at`] and [`Self::gravity_at`] in one pass (the integrator calls this four
    /// times a step).
    #[inline]
    pub fn acceleration(
        &self,
        t: &Trig,
        dq: &Vector2<f64>,
        tau: &Vector2<f64>,
        load: &Vector2<f64>,
    ) -> Vector2<f64> {
        self.accel(t, dq, tau, Some(load))
    }

    /// [`Self::acceleration`] with no load, bit for bit the same as with a zero load (x − (+0)
    /// is x for every x), without the subtraction.
    #[inline]
    pub fn acceleration_unloaded(
        &self,
        t: &Trig,
        dq: &Vector2<f64>,
        tau: &Vector2<f64>,
    ) -> Vector2<f64> {
        self.accel(t, dq, tau, None)
    }

    #[inline(always)]
    fn accel(
        &self,
        t: &Trig,
        dq: &Vector2<f64>,
        tau: &Vector2<f64>,
        load: Option<&Vector2<f64>>,
    ) -> Vector2<f64> {
        let a = self.m2 * self.r2 * self.r2;
        let m2r1r2 = self.m2 * self.r1 * self.r2;
        let b = m2r1r2 * t.c2;
        let m11 = (self.m1 + self.m2) * self.r1 * self.r1 + a + 2.0 * b + self.j1;
        let m12 = a + b;
        let m22 = a + self.j2;
        let b12 = m2r1r2 * t.s2;
        let g2 = self.g * self.m2 * self.r2 * t.c12;
        let g1 = self.g * (self.m1 + self.m2) * self.r1 * t.c1 + g2;
        let mut r0 = tau[0] + b12 * (2.0 * dq[0] * dq[1] + dq[1] * dq[1]) - g1;
        let mut r1 = tau[1] - b12 * dq[0] * dq[0] - g2;
        if let Some(load) = load {
            r0 -= load[0];
            r1 -= load[1];
        }
        // One division: by det once, then two products.
        let inv = 1.0 / (m11 * m22 - m12 * m12);
        Vector2::new((m22 * r0 - m12 * r1) * inv, (m11 * r1 - m12 * r0) * inv)
    }
}

/// sin and cos of both joint angles and of their sum: one [`sin_cos`] per angle, the sum by the
/// addition theorems. Computed once per state and shared by every term that needs it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trig {
    /// sin q1.
    pub s1: f64,
    /// cos q1.
    pub c1: f64,
    /// sin q2.
    pub s2: f64,
    /// cos q2.
    pub c2: f64,
    /// sin(q1 + q2).
    pub s12: f64,
    /// cos(q1 + q2).
    pub c12: f64,
}

impl Trig {
    /// The trigonometry of `q`.
    #[inline(always)]
    pub fn of(q: &Vector2<f64>) -> Trig {
        Trig::from_parts(sin_cos(q[0]), sin_cos(q[1]))
    }

    /// [`Trig::of`], bit for bit, for a stage of `lanes` plants integrated side by side: with
    /// one, the angles go through [`sin_cos_kept`] (see there why).
    #[inline(always)]
    pub fn of_lanes(q: &Vector2<f64>, lanes: usize) -> Trig {
        if lanes == 1 {
            Trig::from_parts(sin_cos_kept(q[0]), sin_cos_kept(q[1]))
        } else {
            Trig::of(q)
        }
    }

    #[inline(always)]
    fn from_parts((s1, c1): (f64, f64), (s2, c2): (f64, f64)) -> Trig {
        Trig {
            s1,
            c1,
            s2,
            c2,
            s12: s1 * c2 + c1 * s2,
            c12: c1 * c2 - s1 * s2,
        }
    }
}

/// Solves the 2×2 system `m x = rhs` in closed form (M is symmetric positive definite here).
#[inline]
pub fn solve2(m: &Matrix2<f64>, rhs: &Vector2<f64>) -> Vector2<f64> {
    let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
    Vector2::new(
        (m[(1, 1)] * rhs[0] - m[(0, 1)] * rhs[1]) / det,
        (m[(0, 0)] * rhs[1] - m[(1, 0)] * rhs[0]) / det,
    )
}

/// The one place torques are limited: clamps each joint to ±`tau_max` and says which were clamped.
#[inline]
pub fn clamp_torque(tau: &Vector2<f64>, tau_max: f64) -> (Vector2<f64>, [bool; 2]) {
    let mut out = *tau;
    let mut clamped = [false; 2];
    for i in 0..2 {
        if out[i] > tau_max {
            out[i] = tau_max;
            clamped[i] = true;
        } else if out[i] < -tau_max {
            out[i] = -tau_max;
            clamped[i] = true;
        }
    }
    (out, clamped)
}

impl PlantParams {
    /// The `[plant]` table's keys.
    pub fn rows() -> Vec<ParamRow> {
        let n = |key, unit, range, doc| ParamRow::number(key, unit, range, doc).live();
        vec![
            n("m1", "kg", Range::Positive, "mass at the end of link 1"),
            n(
                "m2",
                "kg",
                Range::Positive,
                "mass at the end of link 2, payload included",
            ),
            n("r1", "m", Range::Positive, "length of link 1"),
            n("r2", "m", Range::Positive, "length of link 2"),
            n(
                "j1",
                "kg·m²",
                Range::NonNegative,
                "joint-side inertia of joint 1",
            ),
            n(
                "j2",
                "kg·m²",
                Range::NonNegative,
                "joint-side inertia of joint 2",
            ),
            n(
                "g",
                "m/s²",
                Range::NonNegative,
                "gravitational acceleration g0",
            )
            .or_default(),
            n(
                "tau_max",
                "N·m",
                Range::Positive,
                "torque limit of each joint: applied torques are clamped to ±tau_max",
            )
            .or_default(),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nominal_mass_matrix_at_zero() {
        let m = PlantParams::NOMINAL.mass_matrix(&Vector2::zeros());
        // (0.5+1.5)·1 + 1.5·0.64 + 2·1.5·0.8 + 5 = 10.36
        assert!((m[(0, 0)] - 10.36).abs() < 1e-12);
        assert!((m[(0, 1)] - (0.96 + 1.2)).abs() < 1e-12);
        assert!((m[(1, 1)] - 5.96).abs() < 1e-12);
    }

    #[test]
    fn the_drawn_arm_is_the_modelled_one() {
        // The potential energy the dynamics use is that of point masses at these positions,
        // and the links keep their lengths r1, r2 at any angle.
        let p = PlantParams {
            m1: 0.4,
            m2: 3.0,
            r1: 1.3,
            r2: 0.45,
            ..PlantParams::NOMINAL
        };
        for q in [[0.0, 0.0], [0.7, -1.3], [-2.9, 3.1], [12.0, -40.0]] {
            let [e, t] = p.joint_positions(q);
            let pe = p.g * (p.m1 * e[1] + p.m2 * t[1]);
            assert!(
                (pe - p.potential_energy(&Vector2::from(q))).abs() < 1e-12,
                "{q:?}"
            );
            assert!((e[0].hypot(e[1]) - p.r1).abs() < 1e-12);
            assert!(((t[0] - e[0]).hypot(t[1] - e[1]) - p.r2).abs() < 1e-12);
        }
        let [e, t] = p.joint_positions([0.0, 0.0]);
        assert_eq!((e, t), ([1.3, 0.0], [1.75, 0.0]), "q = 0 lies along +x");
    }

    #[test]
    fn clamp_counts_only_what_it_clamps() {
        let (t, c) = clamp_torque(&Vector2::new(350.0, -20.0), 300.0);
        assert_eq!(t, Vector2::new(300.0, -20.0));
        assert_eq!(c, [true, false]);
        let (t, c) = clamp_torque(&Vector2::new(-301.0, 300.0), 300.0);
        assert_eq!(t, Vector2::new(-300.0, 300.0));
        assert_eq!(c, [true, false]);
    }

    #[test]
    fn acceleration_agrees_with_the_matrix_form() {
        let p = PlantParams {
            m1: 0.4,
            m2: 3.0,
            ..PlantParams::NOMINAL
        };
        let (q, dq) = (Vector2::new(0.7, -1.3), Vector2::new(2.0, -0.5));
        let (tau, load) = (Vector2::new(30.0, -12.0), Vector2::new(1.5, 4.0));
        let rhs = tau - p.coriolis(&q, &dq) - p.gravity(&q) - load;
        let expect = solve2(&p.mass_matrix(&q), &rhs);
        assert!((p.acceleration(&Trig::of(&q), &dq, &tau, &load) - expect).norm() < 1e-12);
    }

    #[test]
    fn trig_of_the_sum_matches_the_direct_functions() {
        for (a, b) in [(0.2, 0.2), (-2.9, 1.7), (3.1, 3.1), (1e-9, -0.5)] {
            let t = Trig::of(&Vector2::new(a, b));
            assert!((t.c12 - (a + b).cos()).abs() < 1e-15);
            assert!((t.s12 - (a + b).sin()).abs() < 1e-15);
        }
    }

    #[test]
    fn one_lanes_trig_is_the_plain_one_on_every_path() {
        // Tiny, within π/4, reduced, beyond 2²⁰·π/2 (the libm fallback), and not finite.
        let xs = [
            0.0,
            -1e-300,
            0.2,
            -2.9,
            1e5,
            2e6,
            -7.5e12,
            f64::MAX,
            f64::INFINITY,
            f64::NAN,
        ];
        for &a in &xs {
            for &b in &xs {
                let q = Vector2::new(a, b);
                let (x, y) = (Trig::of_lanes(&q, 1), Trig::of(&q));
                let bits = |t: &Trig| [t.s1, t.c1, t.s2, t.c2, t.s12, t.c12].map(f64::to_bits);
                assert_eq!(bits(&x), bits(&y), "{a} {b}");
                assert_eq!(bits(&Trig::of_lanes(&q, 2)), bits(&y), "{a} {b}");
            }
        }
    }

    #[test]
    fn solve2_inverts() {
        let m = Matrix2::new(4.0, 1.0, 1.0, 3.0);
        let x = Vector2::new(0.3, -2.0);
        let r = solve2(&m, &(m * x));
        assert!((r - x).norm() < 1e-12);
    }
}

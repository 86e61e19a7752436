//! Sliding-mode control with a boundary layer on the nominal model (SPEC §11; not in the
//! paper): the robust baseline control engineers compare fuzzy controllers against.
//!
//! ```text
//! s = ė + Λ e,    τ = M̂(q) (q̈d + Λ ė) + Ĉ(q, q̇) q̇ + ĝ(q) + K sat(s / φ),    e = qd − q
//! ```
//!
//! per joint, with `sat` the unit saturation. The first terms cancel the nominal dynamics along
//! the sliding surface s = 0, where e decays as e^(−Λt); the switching term K sat(s/φ) drives s
//! to the surface against what the nominal model gets wrong (the payload), and the boundary
//! layer φ trades that robustness for a smooth torque: inside |s| < φ the switch is a
//! proportional gain K/φ, so the torque does not chatter.

use std::any::Any;

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use super::{
    Ansi, Context, Controller, Info, Kind, MarkerShape, Sample, SignalDef, Signals, Style,
};
use crate::sim::param::{ParamRow, Range, TableRows};
use crate::sim::plant::PlantParams;

/// The sliding-mode gains per joint.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SmcParams {
    /// Slope Λ of the sliding surface s = ė + Λe (1/s): the error's decay rate on it.
    pub lambda: [f64; 2],
    /// Switching gain K (N·m): the largest torque the switch adds.
    pub k: [f64; 2],
    /// Boundary-layer width φ (rad/s): the switch is linear for |s| < φ.
    pub phi: [f64; 2],
}

impl Default for SmcParams {
    /// The calibration armlab uses for every preset (docs/reproduction.md, "The other
    /// controllers"): on a grid over the three tabled cases, the smallest worst-joint msse
    /// whose msat stays within 1.1× computed torque's on every joint, with K as given and
    /// doubled, and Λ at most 100 1/s (the surface's time constant at least ten samples).
    fn default() -> Self {
        SmcParams {
            lambda: [80.0, 80.0],
            k: [200.0, 200.0],
            phi: [0.05, 0.05],
        }
    }
}

/// The signal sliding mode exposes: the sliding variable.
pub const SIGNALS: &[SignalDef] = &[SignalDef {
    key: "s",
    label: "s",
    unit: "rad_s",
    csv: false,
}];

/// The sliding-mode controller: its gains, the nominal model, and the last sliding variable.
#[derive(Clone, Debug)]
pub struct Smc {
    lambda: Vector2<f64>,
    k: Vector2<f64>,
    phi: Vector2<f64>,
    model: PlantParams,
    s: [f64; 2],
}

impl Smc {
    /// A controller with gains `p` on the nominal model of `ctx`.
    pub fn new(p: &SmcParams, ctx: &Context<'_>) -> Self {
        Smc {
            lambda: Vector2::from(p.lambda),
            k: Vector2::from(p.k),
            phi: Vector2::from(p.phi),
            model: ctx.nominal.resolve(ctx.plant),
            s: [0.0; 2],
        }
    }

    /// The sliding variable s = ė + Λe per joint at the last sample (rad/s).
    pub fn sliding(&self) -> [f64; 2] {
        self.s
    }
}

impl Controller for Smc {
    #[inline]
    fn torque(&mut self, s: &Sample<'_>) -> Vector2<f64> {
        let (r, x) = (s.reference, s.state);
        let e = r.q - x.q;
        let de = r.dq - x.dq;
        let surface = de + self.lambda.component_mul(&e);
        let mut switch = Vector2::zeros();
        for i in 0..2 {
            self.s[i] = surface[i];
            switch[i] = self.k[i] * (surface[i] / self.phi[i]).clamp(-1.0, 1.0);
        }
        let v = r.ddq + self.lambda.component_mul(&de);
        self.model.inverse_dynamics_at(s.trig, &x.dq, v) + switch
    }

    fn reset(&mut self) {
        self.s = [0.0; 2];
    }

    fn signals(&self) -> &'static [SignalDef] {
        SIGNALS
    }

    fn signal_values(&self, out: &mut Signals) {
        out[0] = self.s;
    }

    fn as_any(&self) -> &dyn Any {
        self
    }

    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

impl Kind for Smc {
    const INFO: Info = Info {
        key: "smc",
        label: "sliding mode",
        short: "SMC",
        style: Style {
            rgb: [175, 135, 255],
            ansi: Ansi::LightCyan,
            figure: [0xcc, 0x79, 0xa7],
            dash: &[6, 5],
            marker: MarkerShape::TriangleDown,
        },
    };

    type Params = SmcParams;

    const READS: &'static [&'static str] = &["computed_torque.model"];

    fn rows() -> TableRows {
        SmcParams::rows()
    }

    fn default_params() -> Option<SmcParams> {
        Some(SmcParams::default())
    }

    fn build(params: &SmcParams, ctx: &Context<'_>) -> Self {
        Smc::new(params, ctx)
    }

    fn retune(&mut self, params: &SmcParams, ctx: &Context<'_>) {
        let s = self.s;
        *self = Smc::new(params, ctx);
        self.s = s;
    }
}

impl SmcParams {
    /// The `[smc]` table's keys.
    pub fn rows() -> TableRows {
        let pair = |key, unit, doc| {
            ParamRow::pair(key, unit, Range::Positive, doc)
                .or_default()
                .live()
        };
        vec![
            pair(
                "lambda",
                "1/s",
                "sliding-mode surface slope Λ per joint: s = ė + Λe",
            ),
            pair("k", "N·m", "sliding-mode switching gain K per joint"),
            pair(
                "phi",
                "rad/s",
                "sliding-mode boundary layer φ per joint: the switch K sat(s/φ) is linear inside",
            ),
        ]
        .into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::fuzzy::FuzzyParams;
    use crate::sim::integrator::ArmState;
    use crate::sim::model::ModelParams;
    use crate::sim::plant::Trig;
    use crate::sim::trajectory::Trajectory;

    fn smc(p: &SmcParams) -> Smc {
        let plant = PlantParams::NOMINAL;
        let nominal = ModelParams::of(&plant);
        let fuzzy = FuzzyParams::table(1.0, 1.0, 1.0, 7);
        let ctx = Context {
            plant: &plant,
            dt_s: 1e-3,
            nominal: &nominal,
            fuzzy: &fuzzy,
        };
        Smc::new(p, &ctx)
    }

    /// τ at t with the arm at state `x`.
    fn torque(c: &mut Smc, t: f64, x: &ArmState) -> Vector2<f64> {
        let reference = Trajectory::PAPER.at(t);
        let trig = Trig::of(&x.q);
        c.torque(&Sample {
            t,
            state: x,
            trig: &trig,
            reference: &reference,
        })
    }

    #[test]
    fn on_the_reference_it_is_the_nominal_inverse_dynamics() {
        let p = SmcParams::default();
        let mut c = smc(&p);
        let t = 0.7;
        let r = Trajectory::PAPER.at(t);
        let x = ArmState { q: r.q, dq: r.dq };
        let tau = torque(&mut c, t, &x);
        let m = PlantParams::NOMINAL;
        let trig = Trig::of(&r.q);
        let want =
            m.mass_matrix_at(&trig) * r.ddq + m.coriolis_at(&trig, &r.dq) + m.gravity_at(&trig);
        assert!((tau - want).norm() < 1e-9, "{tau} vs {want}");
        assert_eq!(c.sliding(), [0.0, 0.0]);
    }

    #[test]
    fn the_switch_saturates_outside_the_boundary_layer_and_is_linear_inside() {
        let p = SmcParams {
            lambda: [0.0, 0.0],
            k: [100.0, 50.0],
            phi: [0.1, 0.1],
        };
        let mut c = smc(&p);
        let t = 0.3;
        let r = Trajectory::PAPER.at(t);
        let base = |c: &mut Smc, dq: Vector2<f64>| {
            let x = ArmState { q: r.q, dq };
            torque(c, t, &x)
        };
        // ė = q̇d − q̇ = +1 rad/s on joint 1 (far outside φ), −0.05 rad/s on joint 2 (inside).
        let dq = r.dq - Vector2::new(1.0, -0.05);
        let with = base(&mut c, dq);
        let mut off = smc(&SmcParams { k: [0.0, 0.0], ..p });
        let without = base(&mut off, dq);
        let switch = with - without;
        assert!((switch[0] - 100.0).abs() < 1e-9, "{switch}");
        assert!((switch[1] - 50.0 * (-0.05 / 0.1)).abs() < 1e-9, "{switch}");
    }
}

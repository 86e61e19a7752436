//! A joint-space PID with gravity compensation on the nominal model (SPEC §10), the baseline most
//! users would reach for:
//!
//! ```text
//! τ = ĝ(q) + Kp e + Ki ∫e dt + Kd ė,    e = qd − q
//! ```
//!
//! Anti-windup by conditional integration: a joint's integral does not grow while that joint's
//! torque is clamped, so it cannot wind up during the opening transient at the ±τmax limit.

use std::any::Any;

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use super::{
    Ansi, Context, Controller, Info, Kind, MarkerShape, Sample, SignalDef, Signals, Style,
};
use crate::sim::model::{ModelParams, ModelUse};
use crate::sim::param::{ParamRow, Range, TableRows};
use crate::sim::plant::PlantParams;

/// Gains of the PID, per joint, and the nominal model of its gravity compensation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PidParams {
    /// Proportional gain per joint (N·m/rad).
    pub kp: [f64; 2],
    /// Integral gain per joint (N·m/(rad·s)).
    pub ki: [f64; 2],
    /// Derivative gain per joint (N·m·s/rad).
    pub kd: [f64; 2],
    /// The model ĝ is computed from; the computed-torque model when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<ModelParams>,
}

impl Default for PidParams {
    /// The calibration armlab uses for every preset (docs/reproduction.md, "The other
    /// controllers").
    fn default() -> Self {
        PidParams {
            kp: [20000.0, 20000.0],
            ki: [200000.0, 200000.0],
            kd: [4000.0, 4000.0],
            model: None,
        }
    }
}

/// The signal the PID exposes: its integral of the error.
pub const SIGNALS: &[SignalDef] = &[SignalDef {
    key: "ie",
    label: "∫e",
    unit: "rad_s",
    csv: false,
}];

/// The PID controller: gains, the nominal model, and the integral state.
#[derive(Clone, Debug)]
pub struct Pid {
    kp: Vector2<f64>,
    ki: Vector2<f64>,
    kd: Vector2<f64>,
    model: PlantParams,
    dt: f64,
    integral: [f64; 2],
    e_last: [f64; 2],
}

impl Pid {
    /// A PID at t = 0 with gains `p`; its gravity compensation is `p.model`, or the nominal
    /// model of `ctx` when it has none.
    pub fn new(p: &PidParams, ctx: &Context<'_>) -> Self {
        let model = p.model.unwrap_or(*ctx.nominal);
        Pid {
            kp: Vector2::from(p.kp),
            ki: Vector2::from(p.ki),
            kd: Vector2::from(p.kd),
            model: model.resolve(ctx.plant),
            dt: ctx.dt_s,
            integral: [0.0; 2],
            e_last: [0.0; 2],
        }
    }

    /// ∫e dt per joint so far (rad·s).
    pub fn integral(&self) -> [f64; 2] {
        self.integral
    }
}

impl Controller for Pid {
    #[inline]
    fn torque(&mut self, s: &Sample<'_>) -> Vector2<f64> {
        let (r, x) = (s.reference, s.state);
        let e = r.q - x.q;
        let de = r.dq - x.dq;
        self.e_last = e.into();
        let i = Vector2::from(self.integral);
        self.model.gravity_at(s.trig)
            + self.kp.component_mul(&e)
            + self.ki.component_mul(&i)
            + self.kd.component_mul(&de)
    }

    fn applied(&mut self, _tau: &Vector2<f64>, clamped: [bool; 2]) {
        for j in 0..2 {
            if !clamped[j] {
                self.integral[j] += self.e_last[j] * self.dt;
            }
        }
    }

    fn reset(&mut self) {
        self.integral = [0.0; 2];
        self.e_last = [0.0; 2];
    }

    fn signals(&self) -> &'static [SignalDef] {
        SIGNALS
    }

    fn signal_values(&self, out: &mut Signals) {
        out[0] = self.integral;
    }

    fn is_finite(&self) -> bool {
        self.integral.iter().all(|v| v.is_finite())
    }

    fn as_any(&self) -> &dyn Any {
        self
    }

    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

impl Kind for Pid {
    const INFO: Info = Info {
        key: "pid",
        label: "PID",
        short: "PID",
        style: Style {
            rgb: [255, 150, 50],
            ansi: Ansi::Yellow,
            figure: [0xe6, 0x9f, 0x00],
            dash: &[12, 5, 3, 5],
            marker: MarkerShape::Diamond,
        },
    };

    type Params = PidParams;

    const READS: &'static [&'static str] = &["computed_torque.model"];

    fn rows() -> TableRows {
        PidParams::rows()
    }

    fn default_params() -> Option<PidParams> {
        Some(PidParams::default())
    }

    fn resolve(params: &mut PidParams, plant: &PlantParams) {
        if let Some(m) = &mut params.model {
            *m = m.filled(plant);
        }
    }

    fn build(params: &PidParams, ctx: &Context<'_>) -> Self {
        Pid::new(params, ctx)
    }

    fn retune(&mut self, params: &PidParams, ctx: &Context<'_>) {
        let (integral, e_last) = (self.integral, self.e_last);
        *self = Pid::new(params, ctx);
        self.integral = integral;
        self.e_last = e_last;
    }
}

impl PidParams {
    /// The `[pid]` table's keys; its `model` may be left out whole.
    pub fn rows() -> TableRows {
        let gain = |key, unit, doc| {
            ParamRow::pair(key, unit, Range::NonNegative, doc)
                .or_default()
                .live()
        };
        let mut rows = vec![
            gain("kp", "N·m/rad", "PID proportional gain per joint"),
            gain(
                "ki",
                "N·m/(rad·s)",
                "PID integral gain per joint (no integration while the joint is clamped)",
            ),
            gain("kd", "N·m·s/rad", "PID derivative gain per joint"),
        ];
        rows.extend(ModelParams::rows("model", ModelUse::Own));
        TableRows {
            rows,
            optional: vec!["model"],
        }
    }
}

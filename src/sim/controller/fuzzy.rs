//! The fuzzy controller alone (SPEC §10, the ablation): the PD-like Sugeno controller of the
//! proposed structure with no FNN, so em = e and τ = τf = F(e, ė). It shares the `[fuzzy]`
//! parameters with fuzzy + FNN (an imported system included); the gap between the two is what
//! the online compensator adds.

use std::any::Any;

use nalgebra::Vector2;

use super::{
    Ansi, Context, Controller, Info, Kind, MarkerShape, Sample, SignalDef, Signals, Style,
};
use crate::sim::fuzzy::{FuzzyLaw, FuzzyParams};
use crate::sim::param::TableRows;

/// The signals the fuzzy controller exposes: its inputs and output.
pub const SIGNALS: &[SignalDef] = &[
    SignalDef {
        key: "em",
        label: "em",
        unit: "rad",
        csv: false,
    },
    SignalDef {
        key: "dem",
        label: "ėm",
        unit: "rad_s",
        csv: false,
    },
    SignalDef {
        key: "tau_f",
        label: "τf",
        unit: "nm",
        csv: false,
    },
];

/// The PD-like fuzzy controller with τfn ≡ 0.
#[derive(Clone, Debug)]
pub struct FuzzyOnly {
    fuzzy: FuzzyParams,
    law: FuzzyLaw,
    /// Last sample: e, ė and τf per joint.
    last: [[f64; 2]; 3],
}

impl FuzzyOnly {
    /// The controller of the fuzzy table `fuzzy`, at t = 0.
    pub fn new(fuzzy: &FuzzyParams) -> Self {
        FuzzyOnly {
            fuzzy: fuzzy.clone(),
            law: fuzzy.law(),
            last: [[0.0; 2]; 3],
        }
    }

    /// The fuzzy gains in use.
    pub fn fuzzy(&self) -> &FuzzyParams {
        &self.fuzzy
    }

    /// What it evaluates: the built-in table or an imported system.
    pub fn law(&self) -> &FuzzyLaw {
        &self.law
    }

    /// The last sample's inputs em = e, ėm = ė (rad, rad/s) and output τf (N·m), per joint.
    pub fn last(&self) -> ([f64; 2], [f64; 2], [f64; 2]) {
        (self.last[0], self.last[1], self.last[2])
    }
}

impl Controller for FuzzyOnly {
    #[inline]
    fn torque(&mut self, s: &Sample<'_>) -> Vector2<f64> {
        let (r, x) = (s.reference, s.state);
        let mut tau = Vector2::zeros();
        for i in 0..2 {
            let e = r.q[i] - x.q[i];
            let de = r.dq[i] - x.dq[i];
            let tau_f = self.law.eval(e, de);
            self.last[0][i] = e;
            self.last[1][i] = de;
            self.last[2][i] = tau_f;
            tau[i] = tau_f;
        }
        tau
    }

    fn reset(&mut self) {
        self.last = [[0.0; 2]; 3];
    }

    fn undefined_at(&self, j: usize) -> Option<(f64, f64)> {
        let (em, dem, tau_f) = (self.last[0][j], self.last[1][j], self.last[2][j]);
        self.law.undefined(em, dem, tau_f).then_some((em, dem))
    }

    fn signals(&self) -> &'static [SignalDef] {
        SIGNALS
    }

    fn signal_values(&self, out: &mut Signals) {
        out[..3].copy_from_slice(&self.last);
    }

    fn as_any(&self) -> &dyn Any {
        self
    }

    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

impl Kind for FuzzyOnly {
    const INFO: Info = Info {
        key: "fuzzy",
        label: "fuzzy",
        short: "FZ",
        style: Style {
            rgb: [100, 160, 255],
            ansi: Ansi::LightBlue,
            figure: [0x00, 0x9e, 0x73],
            dash: &[3, 5],
            marker: MarkerShape::Triangle,
        },
    };

    type Params = FuzzyParams;

    fn rows() -> TableRows {
        FuzzyParams::rows().into()
    }

    fn carry(new: &mut FuzzyParams, old: &FuzzyParams) {
        if new.file == old.file {
            new.imported.clone_from(&old.imported);
        }
    }

    fn build(params: &FuzzyParams, _ctx: &Context<'_>) -> Self {
        FuzzyOnly::new(params)
    }

    fn retune(&mut self, params: &FuzzyParams, _ctx: &Context<'_>) {
        if *params != self.fuzzy {
            self.fuzzy = params.clone();
            self.law = self.fuzzy.law();
        }
    }
}

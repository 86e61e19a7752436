//! The proposed structure (paper Fig. 1, SPEC §4): a PD-like fuzzy controller per joint whose
//! error input is modified by an online-trained FNN output added to the reference:
//!
//! ```text
//! em = qd + τfn − q,   τ = τf = F(em, ėm),   L = k1 e + k2 ė
//! ```
//!
//! The loop em → τf → … → τfn → em is algebraic within one sample, so em uses the FNN output of
//! the previous sample (a one-step delay), and ėm = ė + (τfn[k−1] − τfn[k−2]) / dt.
//!
//! **The update order** (SPEC §11, `fnn.update`). Within sample k the FNN is evaluated at
//! x(k) = (em(k), ėm(k)) and its weights, centres and widths are updated from L(k); by default
//! (`before`) the output τfn(k), which enters em(k + 1), is computed with the parameters
//! *before* that update:
//!
//! ```text
//! before   τfn(k) = F(x(k); Φ(k)),      Φ(k+1) = Φ(k) + Δ(x(k), L(k); Φ(k))
//! after    Φ(k+1) = Φ(k) + Δ(x(k), L(k); Φ(k)),      τfn(k) = F(x(k); Φ(k+1))
//! ```
//!
//! The paper's Fig. 4 allows both; on the paper's three tabled cases they differ by up to 4.4 %
//! in msat and 0.06 s in ts (docs/reproduction.md, "The FNN's update order", keeps the table).

use std::any::Any;

use nalgebra::Vector2;

use super::{
    Ansi, Context, Controller, Info, Kind, MarkerShape, Sample, SignalDef, Signals, Style,
};
use crate::sim::fnn::{Fnn, FnnParams, FnnUpdate, Teach};
use crate::sim::fuzzy::{FuzzyLaw, FuzzyParams};
use crate::sim::param::TableRows;

/// Per-joint signals of the last sample, for display.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FuzzyFnnSignals {
    /// Modified error em (rad).
    pub em: [f64; 2],
    /// Its derivative ėm (rad/s).
    pub dem: [f64; 2],
    /// Fuzzy output τf (N·m).
    pub tau_f: [f64; 2],
    /// FNN output τfn used in em (rad).
    pub tau_fn: [f64; 2],
    /// Learning signal L (N·m).
    pub l: [f64; 2],
}

/// The signals fuzzy + FNN exposes, in [`Controller::signal_values`] order. τfn is exported per
/// step (`tau_fn1_rad`, `tau_fn2_rad`).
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
    SignalDef {
        key: "tau_fn",
        label: "τfn",
        unit: "rad",
        csv: true,
    },
    SignalDef {
        key: "l",
        label: "L",
        unit: "nm",
        csv: false,
    },
];

/// Fuzzy controller plus one FNN per joint.
#[derive(Clone, Debug)]
pub struct FuzzyFnn {
    /// Gains (k1, k2 of the learning law) and the import, if any.
    fuzzy: FuzzyParams,
    /// What τf evaluates.
    law: FuzzyLaw,
    fnn_params: FnnParams,
    fnn: [Fnn; 2],
    dt: f64,
    tfn_prev: [f64; 2],
    tfn_prev2: [f64; 2],
    signals: FuzzyFnnSignals,
    was_on: bool,
}

impl FuzzyFnn {
    /// A fresh controller with untrained networks.
    pub fn new(fuzzy: &FuzzyParams, fnn: &FnnParams, dt: f64) -> Self {
        Self::with_law(fuzzy, fnn, dt, fuzzy.law())
    }

    /// [`FuzzyFnn::new`] with `law`, [`FuzzyParams::law`] of `fuzzy`, already made.
    fn with_law(fuzzy: &FuzzyParams, fnn: &FnnParams, dt: f64, law: FuzzyLaw) -> Self {
        FuzzyFnn {
            fuzzy: fuzzy.clone(),
            law,
            fnn_params: *fnn,
            fnn: [Fnn::new(fnn), Fnn::new(fnn)],
            dt,
            tfn_prev: [0.0; 2],
            tfn_prev2: [0.0; 2],
            signals: FuzzyFnnSignals::default(),
            was_on: fnn.enabled,
        }
    }

    /// The last sample's signals.
    pub fn outputs(&self) -> &FuzzyFnnSignals {
        &self.signals
    }

    /// The two networks, joint 1 and joint 2.
    pub fn fnn(&self) -> &[Fnn; 2] {
        &self.fnn
    }

    /// The fuzzy gains in use.
    pub fn fuzzy(&self) -> &FuzzyParams {
        &self.fuzzy
    }

    /// What τf evaluates: the built-in table or an imported system.
    pub fn law(&self) -> &FuzzyLaw {
        &self.law
    }
}

impl Controller for FuzzyFnn {
    #[inline]
    fn torque(&mut self, s: &Sample<'_>) -> Vector2<f64> {
        let (r, x) = (s.reference, s.state);
        let (k1, k2) = (self.fuzzy.k1(), self.fuzzy.k2());
        let mut tau = Vector2::zeros();
        let on = self.fnn_params.enabled;
        if on && !self.was_on {
            for f in &mut self.fnn {
                f.forget_previous();
            }
        }
        self.was_on = on;
        for i in 0..2 {
            let e = r.q[i] - x.q[i];
            let de = r.dq[i] - x.dq[i];
            if !on {
                // Switched off: the fuzzy controller alone; the networks wait as they are.
                let tau_f = self.law.eval(e, de);
                self.tfn_prev2[i] = 0.0;
                self.tfn_prev[i] = 0.0;
                self.signals.em[i] = e;
                self.signals.dem[i] = de;
                self.signals.tau_f[i] = tau_f;
                self.signals.tau_fn[i] = 0.0;
                self.signals.l[i] = k1 * e + k2 * de;
                tau[i] = tau_f;
                continue;
            }
            let tfn = self.tfn_prev[i];
            let em = e + tfn;
            let dem = de + (tfn - self.tfn_prev2[i]) / self.dt;
            let tau_f = self.law.eval(em, dem);
            let l = k1 * e + k2 * de;
            let teach = Teach {
                l,
                k1,
                k2,
                dt: self.dt,
            };
            let before = self.fnn[i].step(em, dem, &teach, &self.fnn_params);
            let next = match self.fnn_params.update {
                FnnUpdate::Before => before,
                FnnUpdate::After => self.fnn[i].output(em, dem),
            };
            self.tfn_prev2[i] = tfn;
            self.tfn_prev[i] = next;
            self.signals.em[i] = em;
            self.signals.dem[i] = dem;
            self.signals.tau_f[i] = tau_f;
            self.signals.tau_fn[i] = tfn;
            self.signals.l[i] = l;
            tau[i] = tau_f;
        }
        tau
    }

    fn undefined_at(&self, j: usize) -> Option<(f64, f64)> {
        let s = &self.signals;
        let (em, dem) = (s.em[j], s.dem[j]);
        self.law.undefined(em, dem, s.tau_f[j]).then_some((em, dem))
    }

    fn reset(&mut self) {
        let law = self.law.clone();
        *self = FuzzyFnn::with_law(&self.fuzzy, &self.fnn_params, self.dt, law);
    }

    fn signals(&self) -> &'static [SignalDef] {
        SIGNALS
    }

    fn signal_values(&self, out: &mut Signals) {
        let s = &self.signals;
        out[0] = s.em;
        out[1] = s.dem;
        out[2] = s.tau_f;
        out[3] = s.tau_fn;
        out[4] = s.l;
    }

    fn is_finite(&self) -> bool {
        // The networks are only ever changed by their own steps, which track finiteness.
        self.fnn.iter().all(Fnn::stepped_finite) && self.tfn_prev.iter().all(|v| v.is_finite())
    }

    fn as_any(&self) -> &dyn Any {
        self
    }

    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

impl Kind for FuzzyFnn {
    const INFO: Info = Info {
        key: "fuzzy_fnn",
        label: "fuzzy + FNN",
        short: "FF",
        style: Style {
            rgb: [80, 220, 100],
            ansi: Ansi::Green,
            figure: [0x00, 0x72, 0xb2],
            dash: &[],
            marker: MarkerShape::Circle,
        },
    };

    type Params = FnnParams;

    const READS: &'static [&'static str] = &["fuzzy"];

    fn rows() -> TableRows {
        FnnParams::rows().into()
    }

    fn build(params: &FnnParams, ctx: &Context<'_>) -> Self {
        FuzzyFnn::new(ctx.fuzzy, params, ctx.dt_s)
    }

    fn retune(&mut self, params: &FnnParams, ctx: &Context<'_>) {
        if *ctx.fuzzy != self.fuzzy {
            self.fuzzy = ctx.fuzzy.clone();
            self.law = self.fuzzy.law();
        }
        self.fnn_params = *params;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::fnn::Gradients;
    use crate::sim::{ControllerKind, Lab};

    fn lab(enabled: bool) -> Lab {
        let mut s = crate::preset::parse(crate::preset::builtin("case1-m2-3").unwrap()).unwrap();
        s.sim.duration_s = 2.0;
        s.lab.controllers = vec![ControllerKind::FuzzyFnn, ControllerKind::Fuzzy];
        s.ctl.fnn.enabled = enabled;
        Lab::new(s)
    }

    #[test]
    fn switched_off_it_is_the_fuzzy_controller_alone() {
        let mut l = lab(false);
        l.run_to_end(|s| {
            let (a, b) = (
                s.get(ControllerKind::FuzzyFnn),
                s.get(ControllerKind::Fuzzy),
            );
            assert_eq!(a.map(|r| r.tau), b.map(|r| r.tau), "t = {}", s.t_s);
        });
        let ff = l.controller::<FuzzyFnn>(ControllerKind::FuzzyFnn).unwrap();
        let fresh = Fnn::new(&l.scenario().ctl.fnn);
        assert_eq!(ff.fnn()[0].w, fresh.w, "nothing learned while off");
    }

    /// The update order (SPEC §11): τfn(k), read as the τfn in em at step k + 1, is the forward
    /// pass at x(k) with the parameters before step k's update (`before`, bit for bit), or the
    /// output at x(k) with those the update has just made (`after`); the orders differ.
    #[test]
    fn the_output_is_the_one_before_the_update() {
        let mut seen = [0usize; 2];
        for update in [FnnUpdate::Before, FnnUpdate::After] {
            let mut l = lab(true);
            let mut s = l.scenario().clone();
            s.ctl.fnn.update = update;
            l.retune(&s);
            let ff = |l: &Lab| {
                l.controller::<FuzzyFnn>(ControllerKind::FuzzyFnn)
                    .unwrap()
                    .clone()
            };
            for k in 0..400 {
                let was = ff(&l);
                l.step();
                let now = ff(&l);
                l.step();
                let next = ff(&l);
                for j in 0..2 {
                    let (em, dem) = (now.outputs().em[j], now.outputs().dem[j]);
                    let tau_fn = next.outputs().tau_fn[j];
                    let before = was.fnn()[j].forward(em, dem, &mut Gradients::default());
                    let after = now.fnn()[j].output(em, dem);
                    let want = match update {
                        FnnUpdate::Before => before,
                        FnnUpdate::After => after,
                    };
                    assert_eq!(tau_fn.to_bits(), want.to_bits(), "{update:?} step {k} j{j}");
                    seen[update as usize] += usize::from(before != after);
                }
            }
        }
        assert!(seen.iter().all(|&n| n > 400), "the orders differ: {seen:?}");
    }

    #[test]
    fn switched_back_on_it_learns_again() {
        let mut l = lab(false);
        for _ in 0..500 {
            l.step();
        }
        let mut s = l.scenario().clone();
        s.ctl.fnn.enabled = true;
        l.retune(&s);
        for _ in 0..500 {
            l.step();
        }
        let ff = l.controller::<FuzzyFnn>(ControllerKind::FuzzyFnn).unwrap();
        assert!(ff.fnn()[0].w.iter().any(|w| *w != 0.0));
        assert!(ff.outputs().tau_fn[0] != 0.0 && ff.outputs().tau_fn[0].is_finite());
    }
}

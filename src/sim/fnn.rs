//! The fuzzy-neural compensator, one per joint (paper §3.2 and Fig. 4, SPEC §4).
//!
//! ```text
//! layer 1   x1 = s_e·em,  x2 = s_de·ėm                      (per-input scaling, preset data)
//! layer 2   μij = exp(−(xi − mij)² / σij²),   j = 1..p
//! layer 3   y3k = μ1a · μ2b,                  k = (a, b), p² rules
//! layer 4   τfn = Σk wk y3k                   (rad: it is added to the reference)
//! ```
//!
//! Online learning minimises J = ½ L², L = k1 e + k2 ė, with ∂L/∂τfn = −(k1 + k2 d/dt):
//!
//! ```text
//! wk  ← wk  + μw L (k1 y3k + k2 ẏ3k)
//! mij ← mij + μm L (k1 ∂τfn/∂mij + k2 d/dt ∂τfn/∂mij),   ∂τfn/∂mij = Σ_{k∋ij} wk y3k 2(xi − mij)/σij²
//! σij ← σij + μσ L (k1 ∂τfn/∂σij + k2 d/dt ∂τfn/∂σij),   ∂τfn/∂σij = Σ_{k∋ij} wk y3k 2(xi − mij)²/σij³
//! ```
//!
//! Time derivatives are backward differences over one sample. The rates are given normalised,
//! `μ = η / k1²`, so one η serves any fuzzy gain.

use super::fastmath::{exp, exp_lanes};
use super::param::{ParamRow, Range, Shape};
use super::sugeno::{
    Conjunction, Defuzzifier, FisError, InputVariable, Membership, OutputTerm, OutputVariable,
    Rule, SugenoSystem, Term,
};
use serde::{Deserialize, Serialize};

/// The largest number of memberships per input.
pub const MAX_P: usize = 15;
const MAX_RULES: usize = MAX_P * MAX_P;

/// The FNN's preset parameters (the paper gives none of them; SPEC §4).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FnnParams {
    /// Memberships per input, 2..=15.
    pub p: usize,
    /// Scaling of the inputs: x1 = input_scale[0]·em, x2 = input_scale[1]·ėm.
    pub input_scale: [f64; 2],
    /// Initial centres lie evenly on [−centre_span, centre_span] per input (scaled units).
    pub centre_span: [f64; 2],
    /// Initial width σ per input (scaled units).
    pub width: [f64; 2],
    /// Initial rule weight (rad).
    #[serde(default)]
    pub weight0: f64,
    /// Normalised learning rate of the weights, η_w = μ_w·k1².
    pub eta_w: f64,
    /// Normalised learning rate of the centres, η_m = μ_m·k1².
    pub eta_m: f64,
    /// Normalised learning rate of the widths, η_σ = μ_σ·k1².
    pub eta_sigma: f64,
    /// The widths never fall below this floor (scaled units).
    pub sigma_min: f64,
    /// The compensator on: off, τfn = 0 and nothing learns (the fuzzy controller alone, with
    /// the networks kept as they are until it is switched back on).
    #[serde(default = "on")]
    pub enabled: bool,
    /// Which parameters give this step's output τfn(k): those before this step's update (the
    /// default) or the just-updated ones ([`FnnUpdate`]). Not written while at its default.
    #[serde(default, skip_serializing_if = "FnnUpdate::is_before")]
    pub update: FnnUpdate,
}

/// The FNN's update order within one sample k (SPEC §11), the `fnn.update` key.
///
/// ```text
/// before   τfn(k) = Σ wk(k) y3k(x(k)),    then Φ(k+1) = Φ(k) − μ ∂J/∂Φ at x(k), L(k)
/// after    Φ(k+1) = Φ(k) − μ ∂J/∂Φ at x(k), L(k),    then τfn(k) = Σ wk(k+1) y3k(x(k); Φ(k+1))
/// ```
///
/// Either way τfn(k) enters em at k + 1 (the one-step delay of the algebraic loop), and the
/// gradients of the update are the ones at x(k) with the parameters before it. The paper's
/// Fig. 4 allows both readings; armlab's tables use `before`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FnnUpdate {
    /// τfn(k) from the parameters before this step's update (armlab's reading, the default).
    #[default]
    Before,
    /// τfn(k) from the parameters this step's update has just made.
    After,
}

impl FnnUpdate {
    /// The key's words, the default first.
    pub const WORDS: &'static [&'static str] = &["before", "after"];

    /// True for the default, [`FnnUpdate::Before`].
    pub fn is_before(&self) -> bool {
        *self == FnnUpdate::Before
    }
}

fn on() -> bool {
    true
}

/// Derivatives of τfn with respect to each parameter, at one sample.
#[derive(Clone, Debug)]
pub struct Gradients {
    /// ∂τfn/∂wk = y3k.
    pub w: [f64; MAX_RULES],
    /// ∂τfn/∂mij.
    pub m: [[f64; MAX_P]; 2],
    /// ∂τfn/∂σij.
    pub sigma: [[f64; MAX_P]; 2],
}

impl Default for Gradients {
    fn default() -> Self {
        Gradients {
            w: [0.0; MAX_RULES],
            m: [[0.0; MAX_P]; 2],
            sigma: [[0.0; MAX_P]; 2],
        }
    }
}

/// The learning signal of one sample: L = k1 e + k2 ė, the fuzzy gains, and the sample time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Teach {
    /// L (N·m).
    pub l: f64,
    /// k1 = Gu·Ge.
    pub k1: f64,
    /// k2 = Gu·Gde.
    pub k2: f64,
    /// Sample time (s).
    pub dt: f64,
}

/// What one FNN learns: weights, centres and widths, plus the previous sample's gradients for the
/// backward differences. Fixed-size arrays: nothing is allocated per step.
#[derive(Clone, Debug)]
pub struct Fnn {
    /// Memberships per input.
    pub p: usize,
    /// Input scaling.
    pub input_scale: [f64; 2],
    /// Rule weights w[a·p + b].
    pub w: [f64; MAX_RULES],
    /// Centres m[i][j].
    pub m: [[f64; MAX_P]; 2],
    /// Widths σ[i][j].
    pub sigma: [[f64; MAX_P]; 2],
    /// The previous sample's gradients, for the backward differences: each entry is read and
    /// then overwritten with this sample's as the update goes.
    prev: Gradients,
    has_prev: bool,
    /// Whether every learned parameter was finite after the last [`Fnn::step`] (or at
    /// construction): found while updating, so a divergence check need not scan the network.
    finite: bool,
}

impl Fnn {
    /// A fresh network from preset parameters. `p` is clamped into 1..=MAX_P (validation rejects
    /// values outside 2..=15 before this point).
    pub fn new(params: &FnnParams) -> Self {
        let p = params.p.clamp(1, MAX_P);
        let mut m = [[0.0; MAX_P]; 2];
        let mut sigma = [[0.0; MAX_P]; 2];
        for i in 0..2 {
            for j in 0..p {
                m[i][j] = if p == 1 {
                    0.0
                } else {
                    params.centre_span[i] * (-1.0 + 2.0 * j as f64 / (p - 1) as f64)
                };
                sigma[i][j] = params.width[i];
            }
        }
        let mut w = [0.0; MAX_RULES];
        w[..p * p].fill(params.weight0);
        Fnn {
            p,
            input_scale: params.input_scale,
            w,
            m,
            sigma,
            prev: Gradients::default(),
            has_prev: false,
            finite: true,
        }
        .with_finiteness()
    }

    fn with_finiteness(mut self) -> Self {
        self.finite = self.is_finite();
        self
    }

    /// Membership degree of input `i`'s label `j` at scaled input `x`.
    #[inline]
    pub fn membership(&self, i: usize, j: usize, x: f64) -> f64 {
        let u = (x - self.m[i][j]) * (1.0 / self.sigma[i][j]);
        exp(-u * u)
    }

    /// Each rule's firing strength y3k = μa(x1)·μb(x2) at (em, ėm), in the order of
    /// [`Fnn::w`] (k = a·p + b): what τfn = Σ wk·y3k weighs.
    pub fn strengths(&self, em: f64, emd: f64) -> Vec<f64> {
        let x = [self.input_scale[0] * em, self.input_scale[1] * emd];
        let p = self.p;
        (0..p * p)
            .map(|k| self.membership(0, k / p, x[0]) * self.membership(1, k % p, x[1]))
            .collect()
    }

    /// Forward pass at (em, ėm): returns τfn and fills `grad` with ∂τfn/∂Φ for every parameter.
    pub fn forward(&self, em: f64, emd: f64, grad: &mut Gradients) -> f64 {
        forward(
            self.p,
            &self.input_scale,
            &self.w,
            &self.m,
            &self.sigma,
            em,
            emd,
            grad,
        )
    }

    /// One sample of the compensator: evaluates τfn at (em, ėm), then adapts every parameter with
    /// the learning signal `l` = L. Returns τfn as evaluated before the update: the output is
    /// computed with the weights, centres and widths *before* this step's update (SPEC §11,
    /// [`FnnUpdate::Before`]); [`Fnn::output`] after the step gives the other order's.
    ///
    /// The forward pass and the update run fused: each weight is adapted as soon as its rule has
    /// fired (τfn and the sums Σ wk y3k read it first), each centre and width as soon as its
    /// gradient is known, and the previous gradient is replaced where it is read. The arithmetic
    /// is the same, in the same order, as [`Fnn::forward`] followed by the update laws.
    pub fn step(&mut self, em: f64, emd: f64, teach: &Teach, params: &FnnParams) -> f64 {
        let Teach { l, k1, k2, dt } = *teach;
        let k1sq = (k1 * k1).max(f64::MIN_POSITIVE);
        let (mu_w, mu_m, mu_s) = (
            params.eta_w / k1sq,
            params.eta_m / k1sq,
            params.eta_sigma / k1sq,
        );
        let rates = Rates {
            lw: mu_w * l,
            lm: mu_m * l,
            ls: mu_s * l,
            k1,
            c: k2 / dt,
            sigma_min: params.sigma_min,
        };
        let first = !self.has_prev;
        self.has_prev = true;
        let x = [self.input_scale[0] * em, self.input_scale[1] * emd];
        macro_rules! fixed {
            ($($n:literal)+) => {
                match self.p {
                    $($n => fused_step::<$n>(self, x, &rates, first),)+
                    _ => fused_step_dyn(self, x, &rates, first),
                }
            };
        }
        fixed!(2 3 4 5 7)
    }

    /// τfn at (em, ėm) with the parameters as they are now, without gradients: after a
    /// [`Fnn::step`] at the same inputs, the output of the update-first order
    /// ([`FnnUpdate::After`]). The same arithmetic as [`Fnn::forward`]'s output.
    pub fn output(&self, em: f64, emd: f64) -> f64 {
        let x = [self.input_scale[0] * em, self.input_scale[1] * emd];
        let p = self.p;
        let mut mu = [[0.0; MAX_P]; 2];
        for i in 0..2 {
            for j in 0..p {
                mu[i][j] = self.membership(i, j, x[i]);
            }
        }
        let mut out = 0.0;
        for a in 0..p {
            for b in 0..p {
                out += self.w[a * p + b] * (mu[0][a] * mu[1][b]);
            }
        }
        out
    }

    /// True when every learned parameter was finite after the last [`Fnn::step`] (or at
    /// construction): the answer of [`Fnn::is_finite`] without the scan, as long as the public
    /// fields were not written since.
    #[inline]
    pub fn stepped_finite(&self) -> bool {
        self.finite
    }

    /// Forgets the previous sample's gradients, so the next step's backward differences start
    /// afresh (after the compensator was off for a while).
    pub fn forget_previous(&mut self) {
        self.has_prev = false;
    }

    /// True when every learned parameter is finite.
    pub fn is_finite(&self) -> bool {
        let p = self.p;
        self.w[..p * p].iter().all(|v| v.is_finite())
            && (0..2).all(|i| {
                self.m[i][..p].iter().all(|v| v.is_finite())
                    && self.sigma[i][..p].iter().all(|v| v.is_finite())
            })
    }
}

/// The forward pass over explicit parameters (so [`Fnn::step`] can write into its own buffers).
#[allow(clippy::too_many_arguments)]
#[inline]
fn forward(
    p: usize,
    input_scale: &[f64; 2],
    w: &[f64; MAX_RULES],
    m: &[[f64; MAX_P]; 2],
    sigma: &[[f64; MAX_P]; 2],
    em: f64,
    emd: f64,
    grad: &mut Gradients,
) -> f64 {
    let x = [input_scale[0] * em, input_scale[1] * emd];
    // One division per membership: u = (x − m)/σ as (x − m)·(1/σ), and 1/σ reused below.
    let mut mu = [[0.0; MAX_P]; 2];
    let mut u = [[0.0; MAX_P]; 2];
    let mut inv = [[0.0; MAX_P]; 2];
    for i in 0..2 {
        for j in 0..p {
            inv[i][j] = 1.0 / sigma[i][j];
            u[i][j] = (x[i] - m[i][j]) * inv[i][j];
            mu[i][j] = exp(-u[i][j] * u[i][j]);
        }
    }
    // s[i][j] = Σ_{k uses ij} wk y3k
    let mut s = [[0.0; MAX_P]; 2];
    let mut out = 0.0;
    for a in 0..p {
        for b in 0..p {
            let k = a * p + b;
            let y3 = mu[0][a] * mu[1][b];
            grad.w[k] = y3;
            let wy = w[k] * y3;
            out += wy;
            s[0][a] += wy;
            s[1][b] += wy;
        }
    }
    for i in 0..2 {
        for j in 0..p {
            // ∂/∂m = s·2(x − m)/σ², ∂/∂σ = (∂/∂m)·(x − m)/σ.
            let t = s[i][j] * 2.0 * u[i][j] * inv[i][j];
            grad.m[i][j] = t;
            grad.sigma[i][j] = t * u[i][j];
        }
    }
    out
}

/// +0 for a finite `v`, NaN for ±∞ and NaN: summed over parameters, +0 exactly while all are
/// finite.
#[inline(always)]
#[allow(clippy::eq_op)] // v − v is the point
fn zero_if_finite(v: f64) -> f64 {
    v - v
}

/// The step's learning factors: μ·L per parameter kind, k1, c = k2/dt and the width floor.
struct Rates {
    lw: f64,
    lm: f64,
    ls: f64,
    k1: f64,
    c: f64,
    sigma_min: f64,
}

/// One fused forward pass and update for a network of `P` memberships per input (the loops have
/// fixed trip counts, so the compiler unrolls them); [`fused_step_dyn`] is the same for any p.
#[inline(always)]
fn fused_step<const P: usize>(f: &mut Fnn, x: [f64; 2], r: &Rates, first: bool) -> f64 {
    fused::<P>(f, P, x, r, first)
}

#[inline(never)]
fn fused_step_dyn(f: &mut Fnn, x: [f64; 2], r: &Rates, first: bool) -> f64 {
    fused::<MAX_P>(f, f.p, x, r, first)
}

/// The body of [`Fnn::step`] for `p ≤ N` memberships per input.
#[inline(always)]
fn fused<const N: usize>(f: &mut Fnn, p: usize, x: [f64; 2], r: &Rates, first: bool) -> f64 {
    let p = p.min(N);
    // As in `forward`: one division per membership.
    let mut mu = [[0.0; N]; 2];
    let mut u = [[0.0; N]; 2];
    let mut inv = [[0.0; N]; 2];
    for i in 0..2 {
        for j in 0..p {
            inv[i][j] = 1.0 / f.sigma[i][j];
            u[i][j] = (x[i] - f.m[i][j]) * inv[i][j];
            mu[i][j] = -u[i][j] * u[i][j];
        }
    }
    // The Gaussians of one input side by side when the labels fill the arrays (the fixed-p
    // paths); the same values as `exp` one at a time.
    if p == N {
        mu = [exp_lanes(mu[0]), exp_lanes(mu[1])];
    } else {
        for row in &mut mu {
            for v in &mut row[..p] {
                *v = exp(*v);
            }
        }
    }
    // Σ (v − v) over the new parameters: +0 exactly while all are finite, NaN once any is not
    // (two instructions per parameter, cheaper than is_finite and a branch-free AND).
    let mut nonfinite = 0.0;
    let mut s = [[0.0; N]; 2];
    let mut out = 0.0;
    for a in 0..p {
        for b in 0..p {
            let k = a * p + b;
            let y3 = mu[0][a] * mu[1][b];
            let w = f.w[k];
            let wy = w * y3;
            out += wy;
            s[0][a] += wy;
            s[1][b] += wy;
            let g_prev = if first { y3 } else { f.prev.w[k] };
            f.prev.w[k] = y3;
            let w = w + r.lw * (r.k1 * y3 + r.c * (y3 - g_prev));
            f.w[k] = w;
            nonfinite += zero_if_finite(w);
        }
    }
    for i in 0..2 {
        for j in 0..p {
            let sg = f.sigma[i][j];
            let gm = s[i][j] * 2.0 * u[i][j] * inv[i][j];
            let gs = gm * u[i][j];
            let (pm, ps) = if first {
                (gm, gs)
            } else {
                (f.prev.m[i][j], f.prev.sigma[i][j])
            };
            f.prev.m[i][j] = gm;
            f.prev.sigma[i][j] = gs;
            let m = f.m[i][j] + r.lm * (r.k1 * gm + r.c * (gm - pm));
            let sg = (sg + r.ls * (r.k1 * gs + r.c * (gs - ps))).max(r.sigma_min);
            f.m[i][j] = m;
            f.sigma[i][j] = sg;
            nonfinite += zero_if_finite(m) + zero_if_finite(sg);
        }
    }
    f.finite = nonfinite == 0.0;
    out
}

impl FnnParams {
    /// The `[fnn]` table's keys.
    pub fn rows() -> Vec<ParamRow> {
        let rate = |key, doc| ParamRow::number(key, "", Range::NonNegative, doc).live();
        vec![
            ParamRow::new(
                "p",
                Shape::Count,
                "Gaussian memberships per FNN input (p² rules)",
            )
            .range(Range::Whole(2, MAX_P)),
            ParamRow::pair(
                "input_scale",
                "",
                Range::Positive,
                "FNN inputs x1 = s1·em, x2 = s2·ėm",
            ),
            ParamRow::pair(
                "centre_span",
                "",
                Range::NonNegative,
                "initial centres evenly on ±centre_span (scaled units)",
            ),
            ParamRow::pair(
                "width",
                "",
                Range::Positive,
                "initial widths σ (scaled units)",
            ),
            ParamRow::number("weight0", "rad", Range::Any, "initial rule weight").or_default(),
            rate(
                "eta_w",
                "normalised learning rate of the weights, μw = eta_w / k1²",
            ),
            rate("eta_m", "normalised learning rate of the centres"),
            rate("eta_sigma", "normalised learning rate of the widths"),
            ParamRow::number(
                "sigma_min",
                "",
                Range::Positive,
                "floor of the widths (scaled units)",
            )
            .live(),
            ParamRow::new(
                "enabled",
                Shape::Bool,
                "the compensator on; off, τfn = 0 and nothing learns (the workbench's f key)",
            )
            .or_default()
            .live(),
            ParamRow::choice(
                "update",
                FnnUpdate::WORDS,
                "the FNN's update order: before, τfn(k) from the weights, centres and widths \
                 before step k's update (armlab's tables); after, from the just-updated ones",
            ),
        ]
    }
}

impl Fnn {
    /// This network as a Sugeno system (SPEC §4, §10) with its input scaling folded in: inputs
    /// `em` (rad) and `dem` (rad/s) with p Gaussian terms each (`E1..Ep`, `D1..Dp`), centre
    /// m/s and gaussmf sd = σ/(|s|·√2) (armlab's μ = exp(−(s·x − m)²/σ²)); output `tau_fn`
    /// (rad) with the p² constants w_k (`w0..`, k = a·p + b, a the term of `em`); p² product
    /// rules; weighted sum. Ranges: each input's [min(centre − 3 sd), max(centre + 3 sd)]; the
    /// output's ±Σ|w| (±1 while every weight is 0). Refused: non-finite parameters, zero
    /// scaling or width.
    pub fn system(&self) -> Result<SugenoSystem, FisError> {
        let p = self.p;
        if p == 0 || p > MAX_P {
            return Err(FisError::new(0, format!("fnn.p = {p}: 1..={MAX_P}")));
        }
        let inputs = [
            self.gaussian_input(0, "em", "E")?,
            self.gaussian_input(1, "dem", "D")?,
        ];
        let w = &self.w[..p * p];
        if let Some(k) = w.iter().position(|v| !v.is_finite()) {
            return Err(FisError::new(
                0,
                format!("fnn w[{k}] = {} is not finite", w[k]),
            ));
        }
        let half: f64 = w.iter().map(|v| v.abs()).sum();
        let half = if half > 0.0 && half.is_finite() {
            half
        } else {
            1.0
        };
        let output = OutputVariable {
            name: "tau_fn".into(),
            range: [-half, half],
            terms: w
                .iter()
                .enumerate()
                .map(|(k, &value)| OutputTerm {
                    name: format!("w{k}"),
                    value,
                })
                .collect(),
        };
        let rules = (0..p * p)
            .map(|k| Rule {
                inputs: [k / p, k % p],
                output: k,
            })
            .collect();
        SugenoSystem::new(
            "armlab_fnn",
            inputs,
            output,
            rules,
            Conjunction::Product,
            Defuzzifier::WeightedSum,
        )
    }

    /// Input `i` (named `name`, terms `prefix`1..p) in real units: the scaling folded into the
    /// Gaussians' centres and widths, the range ±3 sd around them.
    fn gaussian_input(
        &self,
        i: usize,
        name: &str,
        prefix: &str,
    ) -> Result<InputVariable, FisError> {
        let err = |m: String| FisError::new(0, m);
        let s = self.input_scale[i];
        if !(s.is_finite() && s != 0.0) {
            return Err(err(format!(
                "fnn input_scale[{i}] = {s}: must be finite and non-zero"
            )));
        }
        let mut terms = Vec::with_capacity(self.p);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for j in 0..self.p {
            let (m, sigma) = (self.m[i][j], self.sigma[i][j]);
            let mean = m / s;
            let sd = sigma / (s.abs() * std::f64::consts::SQRT_2);
            if !(mean.is_finite() && sd.is_finite() && sd > 0.0) {
                return Err(err(format!(
                    "fnn m[{i}][{j}] = {m}, sigma[{i}][{j}] = {sigma}: not a valid Gaussian"
                )));
            }
            lo = lo.min(mean - 3.0 * sd);
            hi = hi.max(mean + 3.0 * sd);
            terms.push(Term {
                name: format!("{prefix}{}", j + 1),
                membership: Membership::Gaussian { mean, sd },
            });
        }
        Ok(InputVariable {
            name: name.into(),
            range: [lo, hi],
            terms,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> FnnParams {
        FnnParams {
            p: 3,
            input_scale: [1.0, 0.01],
            centre_span: [0.5, 0.5],
            width: [0.7, 0.9],
            weight0: 0.0,
            eta_w: 0.1,
            eta_m: 0.01,
            eta_sigma: 0.01,
            sigma_min: 0.05,
            enabled: true,
            update: FnnUpdate::Before,
        }
    }

    fn teach(l: f64) -> Teach {
        Teach {
            l,
            k1: 100.0,
            k2: 10.0,
            dt: 1e-3,
        }
    }

    fn net() -> Fnn {
        let mut f = Fnn::new(&params());
        // Non-trivial weights, centres and widths.
        for k in 0..9 {
            f.w[k] = 0.01 * (k as f64 - 3.7);
        }
        f.m[0][1] = 0.13;
        f.sigma[1][2] = 0.55;
        f
    }

    #[test]
    fn strengths_weigh_to_the_forward_output() {
        let f = net();
        for (em, emd) in [(0.0, 0.0), (0.21, -13.0), (-0.4, 40.0)] {
            let s = f.strengths(em, emd);
            assert_eq!(s.len(), 9);
            assert!(s.iter().all(|v| (0.0..=1.0).contains(v)));
            let weighed: f64 = s.iter().zip(&f.w[..9]).map(|(y, w)| y * w).sum();
            let tau = f.forward(em, emd, &mut Gradients::default());
            assert!((weighed - tau).abs() < 1e-15, "{weighed} {tau}");
        }
    }

    #[test]
    fn analytic_gradients_match_finite_differences() {
        let f = net();
        let (em, emd) = (0.21, -13.0);
        let mut g = Gradients::default();
        f.forward(em, emd, &mut g);
        let h = 1e-6;
        let mut scratch = Gradients::default();
        let eval = |f: &Fnn, s: &mut Gradients| f.forward(em, emd, s);
        for k in 0..9 {
            let (mut a, mut b) = (f.clone(), f.clone());
            a.w[k] += h;
            b.w[k] -= h;
            let fd = (eval(&a, &mut scratch) - eval(&b, &mut scratch)) / (2.0 * h);
            assert!(
                (fd - g.w[k]).abs() < 1e-8,
                "w[{k}]: fd {fd} analytic {}",
                g.w[k]
            );
        }
        for i in 0..2 {
            for j in 0..3 {
                let (mut a, mut b) = (f.clone(), f.clone());
                a.m[i][j] += h;
                b.m[i][j] -= h;
                let fd = (eval(&a, &mut scratch) - eval(&b, &mut scratch)) / (2.0 * h);
                assert!(
                    (fd - g.m[i][j]).abs() < 1e-8,
                    "m[{i}][{j}]: fd {fd} vs {}",
                    g.m[i][j]
                );
                let (mut a, mut b) = (f.clone(), f.clone());
                a.sigma[i][j] += h;
                b.sigma[i][j] -= h;
                let fd = (eval(&a, &mut scratch) - eval(&b, &mut scratch)) / (2.0 * h);
                assert!(
                    (fd - g.sigma[i][j]).abs() < 1e-8,
                    "sigma[{i}][{j}]: fd {fd} vs {}",
                    g.sigma[i][j]
                );
            }
        }
    }

    /// The update laws applied the plain way: forward pass into a gradient buffer, then every
    /// parameter from it and the previous sample's buffer.
    fn reference_step(
        f: &mut Fnn,
        prev: &mut Option<Gradients>,
        em: f64,
        emd: f64,
        t: &Teach,
        pr: &FnnParams,
    ) -> f64 {
        let p = f.p;
        let mut grad = Gradients::default();
        let out = f.forward(em, emd, &mut grad);
        let prev = prev.get_or_insert_with(|| grad.clone());
        let k1sq = (t.k1 * t.k1).max(f64::MIN_POSITIVE);
        let (mu_w, mu_m, mu_s) = (pr.eta_w / k1sq, pr.eta_m / k1sq, pr.eta_sigma / k1sq);
        let c = t.k2 / t.dt;
        for k in 0..p * p {
            let g = grad.w[k];
            f.w[k] += mu_w * t.l * (t.k1 * g + c * (g - prev.w[k]));
        }
        for i in 0..2 {
            for j in 0..p {
                let (gm, gs) = (grad.m[i][j], grad.sigma[i][j]);
                f.m[i][j] += mu_m * t.l * (t.k1 * gm + c * (gm - prev.m[i][j]));
                let s = f.sigma[i][j] + mu_s * t.l * (t.k1 * gs + c * (gs - prev.sigma[i][j]));
                f.sigma[i][j] = s.max(pr.sigma_min);
            }
        }
        *prev = grad;
        out
    }

    #[test]
    fn the_fused_step_is_bit_identical_to_forward_then_update() {
        // Fixed-size paths (2, 3, 7) and the general one (6, 15).
        for p in [2, 3, 6, 7, 15] {
            let mut pr = params();
            pr.p = p;
            pr.eta_sigma = 3.0;
            let (mut a, mut b) = (Fnn::new(&pr), Fnn::new(&pr));
            let mut prev = None;
            for k in 0..200 {
                let t = k as f64 * 0.05;
                let (em, emd) = (0.4 * (1.3 * t).sin(), 30.0 * (0.7 * t).cos());
                let tc = teach(5.0 * (0.9 * t).sin());
                let ya = a.step(em, emd, &tc, &pr);
                let yb = reference_step(&mut b, &mut prev, em, emd, &tc, &pr);
                assert_eq!(ya.to_bits(), yb.to_bits(), "p = {p}, step {k}");
                let bits = |f: &Fnn| {
                    let mut v: Vec<u64> = f.w[..p * p].iter().map(|x| x.to_bits()).collect();
                    for i in 0..2 {
                        v.extend(
                            f.m[i][..p]
                                .iter()
                                .chain(&f.sigma[i][..p])
                                .map(|x| x.to_bits()),
                        );
                    }
                    v
                };
                assert_eq!(bits(&a), bits(&b), "p = {p}, step {k}");
                assert!(a.stepped_finite() && a.is_finite());
            }
        }
    }

    #[test]
    fn the_tracked_finiteness_is_the_scanned_one() {
        for (eta_w, eta_m) in [(f64::INFINITY, 0.01), (0.1, f64::INFINITY), (1e300, 1e300)] {
            let mut pr = params();
            (pr.eta_w, pr.eta_m) = (eta_w, eta_m);
            let mut f = Fnn::new(&pr);
            assert!(f.stepped_finite());
            for k in 0..20 {
                f.step(0.2, -3.0 + k as f64, &teach(40.0), &pr);
                assert_eq!(f.stepped_finite(), f.is_finite(), "step {k}");
            }
            assert!(!f.is_finite());
        }
        let mut pr = params();
        pr.width = [f64::NAN, 1.0];
        assert!(!Fnn::new(&pr).stepped_finite());
    }

    #[test]
    fn a_positive_learning_signal_raises_the_output() {
        // L > 0 means the arm lags the reference: the compensator must push the reference up.
        let mut f = Fnn::new(&params());
        let p = params();
        let before = f.step(0.01, 0.0, &teach(1.0), &p);
        let mut g = Gradients::default();
        let after = f.forward(0.01, 0.0, &mut g);
        assert!(after > before);
    }

    #[test]
    fn widths_respect_the_floor() {
        let mut p = params();
        p.eta_sigma = 1e6;
        let mut f = Fnn::new(&p);
        f.w[4] = 1.0;
        for _ in 0..10 {
            f.step(0.3, 0.0, &teach(-50.0), &p);
        }
        assert!((0..3).all(|j| f.sigma[0][j] >= p.sigma_min));
    }
}

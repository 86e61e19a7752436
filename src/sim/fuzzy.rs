//! The PD-like Sugeno fuzzy controller (paper §3.1, SPEC §4).
//!
//! Inputs `x = Ge·em` and `y = Gde·ėm`, each clamped to [−1, 1] (shoulders), are fuzzified by `n`
//! evenly spaced triangular labels (n = 7: NB NM NS ZO PS PM PB). Rule (i, j), with label indices
//! i, j ∈ −h..h (h = (n − 1)/2), fires the output singleton `clamp(i + j, −h, h) / h` (paper
//! Table 1, the standard diagonal table). Product inference and the weighted average give
//!
//! ```text
//! τf = Gu · Σ μi(x) μj(y) clamp(i + j, −h, h)/h      (the μ form a partition of unity)
//! ```
//!
//! which is exactly `Gu (x + y) = Gu Ge em + Gu Gde ėm` wherever no active rule saturates, so the
//! dynamic gains are `k1 = Gu·Ge` and `k2 = Gu·Gde`.
//!
//! A preset may replace that table with a fuzzy controller read from a file (`[fuzzy] file`, a
//! fuzzylite `.fll` or MATLAB `.fis` Sugeno system; [`crate::preset`] reads it). The controllers
//! then evaluate it through [`FuzzyLaw`]; Ge, Gde and Gu still give k1 and k2 to the FNN's
//! learning law, and `labels` is not used.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::param::{Absent, ParamRow, Range, Shape};
use super::sugeno::{
    Conjunction, Defuzzifier, FisError, InputVariable, MAX_INPUT_TERMS, Membership, OutputTerm,
    OutputVariable, Rule, SugenoSystem, Term,
};

/// Gains and label count of the fuzzy controller, and the system a preset imports instead of the
/// built-in table, if any.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FuzzyParams {
    /// Input scaling of em (1/rad): em = ±1/Ge maps to the edge of the universe.
    pub ge: f64,
    /// Input scaling of ėm (s/rad).
    pub gde: f64,
    /// Output scaling (N·m): the largest output magnitude.
    pub gu: f64,
    /// Number of labels per input, odd, ≥ 3 (the paper uses 7).
    #[serde(default = "default_labels")]
    pub labels: usize,
    /// A fuzzylite (`.fll`) or MATLAB (`.fis`) file whose system replaces the built-in table. As
    /// a preset writes it, relative to the preset's folder; once loaded, the absolute path of the
    /// file that was read (what reports, journals and saved presets carry).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// The digest of `file`'s bytes (`fnv1a64:…`, [`crate::preset::digest`]), filled in when
    /// the file is read. Given (as sidecars, journals and saved presets give it), a file whose
    /// bytes differ is refused rather than run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file_digest: Option<String>,
    /// The system read from `file` (filled in by [`crate::preset`], never serialised: the
    /// serialised form names the file, which is read again when a scenario is read back).
    #[serde(skip)]
    pub imported: Option<Imported>,
}

/// A fuzzy controller read from a file.
#[derive(Clone, Debug, PartialEq)]
pub struct Imported {
    /// The [`FuzzyParams::file`] it was read for (a system read for another name is stale).
    pub file: String,
    /// The system.
    pub system: Arc<SugenoSystem>,
}

/// [`FuzzyParams::file`] names a file whose system is not (or no longer) the one held.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Unread;

fn default_labels() -> usize {
    7
}

impl FuzzyParams {
    /// The built-in table with these gains (no file).
    pub fn table(ge: f64, gde: f64, gu: f64, labels: usize) -> Self {
        FuzzyParams {
            ge,
            gde,
            gu,
            labels,
            file: None,
            file_digest: None,
            imported: None,
        }
    }

    /// The imported system: `Ok(None)` without a file, `Err(Unread)` when `file` names one that
    /// was not read (or another one was).
    pub fn import(&self) -> Result<Option<&Arc<SugenoSystem>>, Unread> {
        match (&self.file, &self.imported) {
            (None, _) => Ok(None),
            (Some(f), Some(i)) if i.file == *f => Ok(Some(&i.system)),
            (Some(_), _) => Err(Unread),
        }
    }

    /// What the fuzzy controllers evaluate (see [`FuzzyLaw`]). Builds the built-in system to
    /// compare an import with: call it when the parameters change, not per step.
    pub fn law(&self) -> FuzzyLaw {
        match self.import() {
            Ok(None) => FuzzyLaw::Table(self.clone()),
            Ok(Some(sys)) => {
                // The table of the file's own label count (`labels` is not used with a file):
                // a 9-label export imported into a 7-label preset is still the table's function.
                let n = sys.inputs()[0].terms.len();
                let table = FuzzyParams {
                    labels: n,
                    ..self.clone()
                };
                let builtin = (n % 2 == 1 && n >= 3)
                    .then(|| table.system().ok())
                    .flatten();
                if builtin.is_some_and(|b| b.same_rule_map(sys)) {
                    FuzzyLaw::Table(table)
                } else {
                    FuzzyLaw::System(Arc::clone(sys))
                }
            }
            Err(Unread) => FuzzyLaw::Unread,
        }
    }

    /// The rule base the rule panel and the rule statistics show: the imported system, else the
    /// built-in table as a [`SugenoSystem`]. `None` when a file was not read, or the gains cannot
    /// make a system (not finite, not positive).
    pub fn rule_base(&self) -> Option<SugenoSystem> {
        match self.import() {
            Ok(Some(sys)) => Some(SugenoSystem::clone(sys)),
            Ok(None) => self.system().ok(),
            Err(Unread) => None,
        }
    }

    /// Proportional dynamic gain k1 = Gu·Ge (N·m/rad).
    pub fn k1(&self) -> f64 {
        self.gu * self.ge
    }

    /// Derivative dynamic gain k2 = Gu·Gde (N·m·s/rad).
    pub fn k2(&self) -> f64 {
        self.gu * self.gde
    }

    /// Evaluates the normalised surface at scaled inputs `x`, `y` (clamped to [−1, 1]); in [−1, 1].
    #[inline]
    pub fn normalised(&self, x: f64, y: f64) -> f64 {
        let h = self.half_labels() as i64;
        let (ia, fa) = fuzzify(x, h);
        let (ib, fb) = fuzzify(y, h);
        let rule = |i: i64, j: i64| (i + j).clamp(-h, h) as f64;
        let s = (1.0 - fa) * (1.0 - fb) * rule(ia, ib)
            + (1.0 - fa) * fb * rule(ia, ib + 1)
            + fa * (1.0 - fb) * rule(ia + 1, ib)
            + fa * fb * rule(ia + 1, ib + 1);
        s / h as f64
    }

    /// The built-in table's output τf(em, ėm) (N·m). An imported system is not looked at here:
    /// the controllers evaluate [`FuzzyParams::law`].
    #[inline]
    pub fn eval(&self, em: f64, emd: f64) -> f64 {
        self.gu * self.normalised(self.ge * em, self.gde * emd)
    }

    /// The built-in table's surface on an `nx × ny` grid over the input universe, em ∈ [−1/Ge,
    /// 1/Ge] along x and ėm ∈ [−1/Gde, 1/Gde] along y. Row-major with row 0 at the *lowest* ėm;
    /// values in N·m. (With an import, [`FuzzyLaw::surface`] of [`FuzzyParams::law`].)
    pub fn surface(&self, nx: usize, ny: usize) -> Surface {
        let (em_max, emd_max) = (1.0 / self.ge, 1.0 / self.gde);
        let coord = |i: usize, n: usize| {
            if n <= 1 {
                0.0
            } else {
                -1.0 + 2.0 * i as f64 / (n - 1) as f64
            }
        };
        let mut values = Vec::with_capacity(nx * ny);
        for r in 0..ny {
            for c in 0..nx {
                values.push(self.gu * self.normalised(coord(c, nx), coord(r, ny)));
            }
        }
        Surface {
            nx,
            ny,
            em_max,
            emd_max,
            gu: self.gu,
            values,
        }
    }
}

/// An imported system's output, kept out of line: inlined into [`FuzzyLaw::eval`], its
/// register pressure would cost the built-in table's path a prologue on every call.
#[inline(never)]
fn eval_system(s: &SugenoSystem, em: f64, emd: f64) -> f64 {
    s.eval(em, emd)
}

/// The active lower label (index in −h..h−1) and the fraction towards the next one.
#[inline]
fn fuzzify(x: f64, h: i64) -> (i64, f64) {
    let x = if x.is_nan() { 0.0 } else { x.clamp(-1.0, 1.0) };
    let u = (x + 1.0) * h as f64; // 0 ..= 2h
    // u ≥ 0, so truncation is the floor (and needs no libm call on baseline x86-64).
    let a = (u as i64).min(2 * h - 1);
    (a - h, u - a as f64)
}

/// A sampled rule surface (see [`FuzzyParams::surface`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Surface {
    /// Columns (em axis).
    pub nx: usize,
    /// Rows (ėm axis).
    pub ny: usize,
    /// Half-range of em (rad).
    pub em_max: f64,
    /// Half-range of ėm (rad/s).
    pub emd_max: f64,
    /// Output scale: values lie in [−gu, gu] (N·m).
    pub gu: f64,
    /// Row-major values, row 0 at ėm = −emd_max, column 0 at em = −em_max (N·m).
    pub values: Vec<f64>,
}

impl Surface {
    /// Value at column `c` (em) and row `r` (ėm).
    pub fn at(&self, c: usize, r: usize) -> f64 {
        self.values[r * self.nx + c]
    }
}

/// What a fuzzy controller evaluates, τf(em, ėm) in N·m.
///
/// An imported system that computes the very function of the built-in table with the preset's
/// gains and label count ([`SugenoSystem::same_rule_map`] with the table's system: the same
/// memberships, operators and constant per pair of labels, in any rule order, names and ranges
/// aside) is evaluated by the built-in table itself, so a preset run with an imported copy of
/// its own controller *is* the built-in run, bit for bit. Any other import goes through
/// [`SugenoSystem::eval`], which agrees with the table to about 1e-15 relative where both apply,
/// not bit for bit, and whose weighted average never rounds past the constants it weighs (so
/// where only ±Gu fires it gives ±Gu exactly, as the table does).
#[derive(Clone, Debug)]
pub enum FuzzyLaw {
    /// The built-in table ([`FuzzyParams::eval`]).
    Table(FuzzyParams),
    /// An imported system ([`SugenoSystem::eval`]): NaN where no rule fires.
    System(Arc<SugenoSystem>),
    /// A file named but not read: NaN, so a run stops at once as diverged rather than run a
    /// controller nobody asked for. (Validation refuses such a scenario before it gets here.)
    Unread,
}

impl FuzzyLaw {
    /// τf(em, ėm) (N·m).
    #[inline]
    pub fn eval(&self, em: f64, emd: f64) -> f64 {
        match self {
            FuzzyLaw::Table(p) => p.eval(em, emd),
            FuzzyLaw::System(s) => eval_system(s, em, emd),
            FuzzyLaw::Unread => f64::NAN,
        }
    }

    /// True when `tau_f` is this law's output at finite (em, ėm) where it is undefined: an
    /// imported system none of whose rules fires there (its output is NaN).
    pub fn undefined(&self, em: f64, emd: f64, tau_f: f64) -> bool {
        matches!(self, FuzzyLaw::System(_)) && tau_f.is_nan() && em.is_finite() && emd.is_finite()
    }

    /// The imported system evaluated, if it is one.
    pub fn system(&self) -> Option<&SugenoSystem> {
        match self {
            FuzzyLaw::System(s) => Some(s),
            _ => None,
        }
    }

    /// The surface on an `nx × ny` grid (see [`FuzzyParams::surface`]). For an imported system the
    /// window is symmetric about zero and just holds both input ranges (the controller's inputs
    /// are errors, centred on zero), and `gu` is the largest output magnitude: max |constant| for
    /// a weighted average, the largest sampled |value| for a weighted sum. Where no rule fires the
    /// value is NaN.
    pub fn surface(&self, nx: usize, ny: usize) -> Surface {
        let sys = match self {
            FuzzyLaw::Table(p) => return p.surface(nx, ny),
            FuzzyLaw::System(s) => s,
            FuzzyLaw::Unread => {
                return Surface {
                    nx,
                    ny,
                    em_max: 1.0,
                    emd_max: 1.0,
                    gu: 1.0,
                    values: vec![f64::NAN; nx * ny],
                };
            }
        };
        let half = |k: usize| {
            let [lo, hi] = sys.inputs()[k].range;
            lo.abs().max(hi.abs())
        };
        let (em_max, emd_max) = (half(0), half(1));
        let coord = |i: usize, n: usize| {
            if n <= 1 {
                0.0
            } else {
                -1.0 + 2.0 * i as f64 / (n - 1) as f64
            }
        };
        let mut values = Vec::with_capacity(nx * ny);
        for r in 0..ny {
            for c in 0..nx {
                values.push(sys.eval(em_max * coord(c, nx), emd_max * coord(r, ny)));
            }
        }
        let gu = match sys.defuzzifier() {
            Defuzzifier::WeightedAverage => sys
                .output()
                .terms
                .iter()
                .map(|t| t.value.abs())
                .fold(0.0, f64::max),
            Defuzzifier::WeightedSum => values
                .iter()
                .filter(|v| v.is_finite())
                .map(|v| v.abs())
                .fold(0.0, f64::max),
        };
        Surface {
            nx,
            ny,
            em_max,
            emd_max,
            gu: if gu > 0.0 { gu } else { 1.0 },
            values,
        }
    }
}

/// The 2×2 block of rules that may fire at one (em, ėm): the lower labels `a` of em and `b` of
/// ėm (0-based from the most negative) and the memberships of labels a, a + 1 and b, b + 1.
/// Rule (a + i, b + j) fires with strength `wa[i]·wb[j]`; `a + 1` and `b + 1` are always labels
/// of the table, also where their membership is 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActiveCell {
    /// Lower label of em.
    pub a: usize,
    /// Lower label of ėm.
    pub b: usize,
    /// Memberships of em in labels a and a + 1.
    pub wa: [f64; 2],
    /// Memberships of ėm in labels b and b + 1.
    pub wb: [f64; 2],
}

/// The input side of a built-in table, for looking up many points: the gains and the label
/// half-count, taken from [`FuzzyParams`] once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fuzzifier {
    ge: f64,
    gde: f64,
    h: i64,
}

impl Fuzzifier {
    /// The block of rules that may fire at (em, ėm) (see [`ActiveCell`]).
    #[inline]
    pub fn cell(&self, em: f64, emd: f64) -> ActiveCell {
        let h = self.h;
        let (ia, fa) = fuzzify(self.ge * em, h);
        let (ib, fb) = fuzzify(self.gde * emd, h);
        ActiveCell {
            a: (ia + h) as usize,
            b: (ib + h) as usize,
            wa: [1.0 - fa, fa],
            wb: [1.0 - fb, fb],
        }
    }

    /// Labels per input, 2h + 1 (odd: an even `labels` has the labels of the odd count below).
    #[inline]
    pub fn side(&self) -> usize {
        2 * self.h as usize + 1
    }

    /// The index of rule (label a of em, label b of ėm) in
    /// [`crate::fis::SugenoSystem::from_fuzzy`]'s table: `a·side + b`.
    #[inline]
    pub fn rule(&self, a: usize, b: usize) -> usize {
        a * self.side() + b
    }
}

impl FuzzyParams {
    /// The label half-count h: the table has labels −h … h per input (2h + 1 of them; `labels`
    /// below 3 counts as 3, an even count as the odd one below).
    pub fn half_labels(&self) -> usize {
        (self.labels.max(3) - 1) / 2
    }

    /// The table's input side (see [`Fuzzifier`]).
    pub fn fuzzifier(&self) -> Fuzzifier {
        Fuzzifier {
            ge: self.ge,
            gde: self.gde,
            h: self.half_labels() as i64,
        }
    }
}

impl FuzzyParams {
    /// The `[fuzzy]` table's keys.
    pub fn rows() -> Vec<ParamRow> {
        vec![
            ParamRow::number(
                "ge",
                "1/rad",
                Range::Positive,
                "input scaling of em: em = ±1/Ge is the edge of the universe",
            )
            .live(),
            ParamRow::number("gde", "s/rad", Range::Positive, "input scaling of ėm").live(),
            ParamRow::number(
                "gu",
                "N·m",
                Range::Positive,
                "output scaling: the largest fuzzy torque",
            )
            .live(),
            ParamRow::new(
                "labels",
                Shape::Count,
                "labels per input (NB NM NS ZO PS PM PB for 7); not used with fuzzy.file",
            )
            .range(Range::Odd(3, 99))
            .or_default(),
            ParamRow::new(
                "file",
                Shape::Text,
                "a Sugeno fuzzy controller file (.fll fuzzylite, .fis MATLAB) used instead of \
                 the built-in table, relative to the preset's folder (with --set: to the current \
                 folder); ge, gde, gu then only give k1, k2 of the FNN learning law",
            )
            .absent(Absent::Empty),
            ParamRow::new(
                "file_digest",
                Shape::Text,
                "fnv1a64: and 16 hex digits, the digest of fuzzy.file's bytes, filled in when \
                 armlab reads it; given (exports, journals and saved presets give it), a file \
                 whose bytes differ is refused",
            )
            .absent(Absent::Empty),
        ]
    }
}

impl FuzzyParams {
    /// This PD-like fuzzy controller (SPEC §4) as a Sugeno system in real units: inputs `em`
    /// (rad) on [−1/Ge, 1/Ge] and `dem` (rad/s) on [−1/Gde, 1/Gde], each with n = `labels`
    /// evenly spaced triangles (NB NM NS ZO PS PM PB for 7; N3..N1 ZO P1..P3 style names
    /// otherwise) whose outer two are shoulders (trapezoids with infinite outer vertices), so
    /// inputs beyond the range saturate like armlab's clamp; output `tau_f` (N·m) with n
    /// constants Gu·k/h, k = −h..h, h = (n − 1)/2; n² rules of the diagonal table, output index
    /// clamp(i + j, −h, h); product AND; weighted average. `labels` is read as
    /// [`FuzzyParams::eval`] reads it (at least 3, an even count acts as the odd count below
    /// it). Refused: non-finite or zero gains, over 255 labels.
    pub fn system(&self) -> Result<SugenoSystem, FisError> {
        let err = |m: String| FisError::new(0, m);
        for (k, v) in [("ge", self.ge), ("gde", self.gde), ("gu", self.gu)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(err(format!("fuzzy.{k} = {v}: must be finite and > 0")));
            }
        }
        let h = self.half_labels();
        if 2 * h + 1 > MAX_INPUT_TERMS {
            return Err(err(format!(
                "fuzzy.labels = {}: at most {MAX_INPUT_TERMS}",
                self.labels
            )));
        }
        let names = label_names(h);
        SugenoSystem::new(
            "armlab_fuzzy",
            [
                shouldered_input("em", self.ge, &names),
                shouldered_input("dem", self.gde, &names),
            ],
            singleton_output(self.gu, &names),
            diagonal_rules(h),
            Conjunction::Product,
            Defuzzifier::WeightedAverage,
        )
    }
}

/// An input of evenly spaced triangles over [−1/g, 1/g], one per label of `names`, the outer two
/// shoulders that hold their degree beyond the range.
fn shouldered_input(name: &str, g: f64, names: &[String]) -> InputVariable {
    let n = names.len();
    let h = (n - 1) / 2;
    let vertex = |k: isize| k as f64 / h as f64 / g;
    let terms = names
        .iter()
        .enumerate()
        .map(|(i, label)| {
            let k = i as isize - h as isize;
            let membership = if i == 0 {
                Membership::Trapezoid(
                    f64::NEG_INFINITY,
                    f64::NEG_INFINITY,
                    vertex(k),
                    vertex(k + 1),
                )
            } else if i == n - 1 {
                Membership::Trapezoid(vertex(k - 1), vertex(k), f64::INFINITY, f64::INFINITY)
            } else {
                Membership::Triangle(vertex(k - 1), vertex(k), vertex(k + 1))
            };
            Term {
                name: label.clone(),
                membership,
            }
        })
        .collect();
    InputVariable {
        name: name.to_string(),
        range: [-1.0 / g, 1.0 / g],
        terms,
    }
}

/// The output `tau_f`: one constant Gu·k/h per label, k = −h..h.
fn singleton_output(gu: f64, names: &[String]) -> OutputVariable {
    let h = (names.len() - 1) / 2;
    OutputVariable {
        name: "tau_f".into(),
        range: [-gu, gu],
        terms: names
            .iter()
            .enumerate()
            .map(|(i, label)| OutputTerm {
                name: label.clone(),
                value: gu * (i as isize - h as isize) as f64 / h as f64,
            })
            .collect(),
    }
}

/// The paper's diagonal rule table (its Table 1) for 2h + 1 labels: rule (i, j) fires output
/// label clamp(i + j, −h, h), in row-major order.
fn diagonal_rules(h: usize) -> Vec<Rule> {
    let (n, hi) = (2 * h + 1, h as isize);
    let mut rules = Vec::with_capacity(n * n);
    for i in 0..n {
        for j in 0..n {
            let k = (i as isize - hi + j as isize - hi).clamp(-hi, hi);
            rules.push(Rule {
                inputs: [i, j],
                output: (k + hi) as usize,
            });
        }
    }
    rules
}

/// Label names for 2h + 1 labels: the paper's NB NM NS ZO PS PM PB for h = 3, NB NS ZO PS PB
/// for h = 2, N ZO P for h = 1, otherwise N{h}..N1 ZO P1..P{h}.
fn label_names(h: usize) -> Vec<String> {
    let fixed: &[&str] = match h {
        1 => &["N", "ZO", "P"],
        2 => &["NB", "NS", "ZO", "PS", "PB"],
        3 => &["NB", "NM", "NS", "ZO", "PS", "PM", "PB"],
        _ => &[],
    };
    if !fixed.is_empty() {
        return fixed.iter().map(|s| s.to_string()).collect();
    }
    (1..=h)
        .rev()
        .map(|k| format!("N{k}"))
        .chain(std::iter::once("ZO".to_string()))
        .chain((1..=h).map(|k| format!("P{k}")))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const F: FuzzyParams = FuzzyParams {
        ge: 20.0,
        gde: 2.0,
        gu: 300.0,
        labels: 7,
        file: None,
        file_digest: None,
        imported: None,
    };

    #[test]
    fn centre_is_exactly_linear() {
        // Wherever the active labels satisfy |i + j| ≤ 3 the surface is Gu (x + y).
        for &(x, y) in &[
            (0.1, 0.2),
            (-0.3, 0.25),
            (0.0, -0.6),
            (0.66, -0.66),
            (0.3, 0.3),
        ] {
            let v = F.normalised(x, y);
            assert!((v - (x + y)).abs() < 1e-12, "x={x} y={y} v={v}");
        }
        let em = 0.004;
        let emd = -0.03;
        let expect = F.k1() * em + F.k2() * emd;
        assert!((F.eval(em, emd) - expect).abs() < 1e-9);
    }

    #[test]
    fn saturates_at_gu() {
        assert!((F.eval(1.0, 10.0) - 300.0).abs() < 1e-12);
        assert!((F.eval(-1.0, -10.0) + 300.0).abs() < 1e-12);
        // Beyond the shoulders the input is clamped: same output.
        assert_eq!(F.eval(0.05, 0.5), F.eval(10.0, 0.5));
        // The rule table saturates well before x + y = 2.
        assert!((F.normalised(0.9, 0.9) - 1.0).abs() < 1e-12);
        for i in -10..=10 {
            for j in -10..=10 {
                let v = F.normalised(i as f64 / 5.0, j as f64 / 5.0);
                assert!(v.abs() <= 1.0 + 1e-12);
            }
        }
    }

    #[test]
    fn surface_axes_are_not_transposed() {
        let f = FuzzyParams::table(10.0, 1.0, 100.0, 7);
        let s = f.surface(5, 3);
        assert_eq!(s.values.len(), 15);
        // Column 4 is em = +0.1 (x = 1), row 1 is ėm = 0 (y = 0): Gu·1.
        assert!((s.at(4, 1) - 100.0).abs() < 1e-9);
        // Column 3 is x = 0.5, row 0 is y = −1: −0.5 → −50.
        assert!((s.at(3, 0) + 50.0).abs() < 1e-9);
        assert!((s.em_max - 0.1).abs() < 1e-15 && (s.emd_max - 1.0).abs() < 1e-15);
    }
}

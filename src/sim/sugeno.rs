//! Zero-order Sugeno systems with two inputs and one output (SPEC §10): the standard form of
//! armlab's fuzzy controller and of each FNN compensator, their evaluation, and the builders that
//! turn [`FuzzyParams`] and a [`Fnn`] into one. [`crate::fis`] reads and writes them as fuzzylite
//! (FLL) and MATLAB (`.fis`) files; the fuzzy controllers evaluate an imported one
//! ([`crate::sim::fuzzy::FuzzyLaw`]), which is why the model lives in the pure core.
//!
//! ```text
//! degree(rule r)  = AND(μ_{r,0}(x0), μ_{r,1}(x1))                  AND = product or minimum
//! output          = Σ_r degree_r z_r / Σ_r degree_r                WeightedAverage (MATLAB wtaver)
//!                 = Σ_r degree_r z_r                               WeightedSum     (MATLAB wtsum)
//! ```
//!
//! The model is what both formats can say and nothing more: two inputs, one output, triangle,
//! trapezoid and Gaussian memberships (`gaussmf`: exp(−(x − c)² / (2 sd²))), constant consequents,
//! rules that name one term of each input joined by AND, rule weights of 1.
//!
//! [`SugenoSystem::eval`] follows fuzzylite's arithmetic (the same membership formulas, shoulders
//! with infinite vertices included) with exact comparisons. Two documented differences remain:
//! fuzzylite compares with a tolerance of 1e-6 (`fuzzylite::macheps`: an input within 1e-6 of a
//! vertex counts as on it, and a rule whose degree is ≤ 1e-6 does not fire), where `eval` compares
//! exactly, so that it reproduces armlab's own controllers; and a NaN input gives NaN here
//! (fuzzylite: no rule fires, so the output's default, NaN), where armlab's `FuzzyParams` reads
//! NaN as 0. Input ranges are never used to clamp (fuzzylite `lock-range: false`): inputs outside
//! them evaluate through the shapes, and the builders' shoulders stay at 1 out there.

use std::fmt;

/// The most terms one input may have (term indices are stored in 16 bits; the fuzzy controller
/// allows 99 labels, the FNN 15 memberships).
pub const MAX_INPUT_TERMS: usize = 255;
/// The most constant terms the output may have.
pub const MAX_OUTPUT_TERMS: usize = 65_535;
/// The most rules a system may have.
pub const MAX_RULES: usize = 65_536;

/// Active terms per input held on the stack during [`SugenoSystem::eval`]; systems where more may
/// be active at once take a slower path that still allocates nothing.
const ACTIVE_CAP: usize = 16;

/// Words that fuzzylite's rule parser reads as keywords: no variable or term may be named so.
const KEYWORDS: &[&str] = &[
    "if",
    "is",
    "and",
    "or",
    "then",
    "with",
    "not",
    "any",
    "very",
    "somewhat",
    "seldom",
    "extremely",
];

/// Why a system was refused: the 1-based line of the offending item (0 when the item is not
/// from a file, e.g. a system built in code) and what is wrong with it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FisError {
    /// 1-based line of the offending item; 0 when there is no file.
    pub line: usize,
    /// The unsupported feature or the malformed item, named.
    pub message: String,
}

impl FisError {
    /// An error at `line` (1-based; 0 for none).
    pub fn new(line: usize, message: impl Into<String>) -> Self {
        FisError {
            line,
            message: message.into(),
        }
    }
}

impl fmt::Display for FisError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line == 0 {
            write!(f, "{}", self.message)
        } else {
            write!(f, "line {}: {}", self.line, self.message)
        }
    }
}

impl std::error::Error for FisError {}

/// A membership function of an input term, in fuzzylite's and MATLAB's conventions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Membership {
    /// `Triangle a b c` / `trimf [a b c]`: 0 outside [a, c], 1 at b. `a` may be −∞ and `c` +∞
    /// (fuzzylite then stays at 1 on that side; MATLAB's `trimf` gives NaN there).
    Triangle(f64, f64, f64),
    /// `Trapezoid a b c d` / `trapmf [a b c d]`: 0 outside [a, d], 1 on [b, c]. A shoulder has
    /// a = b = −∞ or c = d = +∞ and stays at 1 beyond the range on that side, in fuzzylite and
    /// in MATLAB's `trapmf` alike (an infinite a with a finite b, or d with a finite c, is 1 there
    /// in fuzzylite but NaN in MATLAB).
    Trapezoid(f64, f64, f64, f64),
    /// `Gaussian mean sd` / `gaussmf [sd mean]`: exp(−(x − mean)² / (2 sd²)).
    Gaussian {
        /// Centre.
        mean: f64,
        /// Standard deviation (> 0).
        sd: f64,
    },
}

impl Membership {
    /// The membership degree at `x`, by fuzzylite 6.0's formulas with exact comparisons (fuzzylite
    /// itself treats values within 1e-6 as equal). NaN for a NaN `x`.
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        if x.is_nan() {
            return f64::NAN;
        }
        match *self {
            Membership::Triangle(a, b, c) => {
                if x < a || x > c {
                    0.0
                } else if x == b {
                    1.0
                } else if x < b {
                    if a == f64::NEG_INFINITY {
                        1.0
                    } else {
                        (x - a) / (b - a)
                    }
                } else if c == f64::INFINITY {
                    1.0
                } else {
                    (c - x) / (c - b)
                }
            }
            Membership::Trapezoid(a, b, c, d) => {
                if x < a || x > d {
                    0.0
                } else if x < b {
                    if a == f64::NEG_INFINITY {
                        1.0
                    } else {
                        ((x - a) / (b - a)).min(1.0)
                    }
                } else if x <= c {
                    1.0
                } else if x < d {
                    if d == f64::INFINITY {
                        1.0
                    } else {
                        (d - x) / (d - c)
                    }
                } else if d == f64::INFINITY {
                    1.0
                } else {
                    0.0
                }
            }
            Membership::Gaussian { mean, sd } => {
                ((-(x - mean) * (x - mean)) / (2.0 * sd * sd)).exp()
            }
        }
    }

    /// Checks the parameters: no NaN, vertices in order, infinities only on the outer side,
    /// a finite positive sd. `Err` says what is wrong.
    pub(crate) fn check(&self) -> Result<(), String> {
        let ordered = |v: &[f64]| v.windows(2).all(|w| w[0] <= w[1]);
        match *self {
            Membership::Triangle(a, b, c) => {
                if [a, b, c].iter().any(|v| v.is_nan()) {
                    return Err("a triangle vertex is NaN".into());
                }
                if !ordered(&[a, b, c]) {
                    return Err(format!("triangle vertices out of order: {a} {b} {c}"));
                }
                if !b.is_finite() || a == f64::INFINITY || c == f64::NEG_INFINITY {
                    return Err(format!(
                        "triangle {a} {b} {c}: only a may be -inf and only c may be inf"
                    ));
                }
                Ok(())
            }
            Membership::Trapezoid(a, b, c, d) => {
                if [a, b, c, d].iter().any(|v| v.is_nan()) {
                    return Err("a trapezoid vertex is NaN".into());
                }
                if !ordered(&[a, b, c, d]) {
                    return Err(format!("trapezoid vertices out of order: {a} {b} {c} {d}"));
                }
                if b == f64::INFINITY || c == f64::NEG_INFINITY || a == f64::INFINITY {
                    return Err(format!(
                        "trapezoid {a} {b} {c} {d}: only a, b may be -inf and only c, d may be inf"
                    ));
                }
                if d == f64::NEG_INFINITY {
                    return Err(format!("trapezoid {a} {b} {c} {d}: d may not be -inf"));
                }
                Ok(())
            }
            Membership::Gaussian { mean, sd } => {
                if !mean.is_finite() {
                    return Err(format!("Gaussian mean {mean} is not finite"));
                }
                if !(sd.is_finite() && sd > 0.0) {
                    return Err(format!("Gaussian sd {sd} must be finite and > 0"));
                }
                Ok(())
            }
        }
    }
}

/// A term of an input: a name and a membership function.
#[derive(Clone, Debug, PartialEq)]
pub struct Term {
    /// An identifier (`[A-Za-z_][A-Za-z0-9_]*`, not a rule keyword), unique within its variable.
    pub name: String,
    /// The shape.
    pub membership: Membership,
}

/// One input variable.
#[derive(Clone, Debug, PartialEq)]
pub struct InputVariable {
    /// An identifier, distinct from the other variables'.
    pub name: String,
    /// [min, max], finite, min < max. Informational: inputs are not clamped to it.
    pub range: [f64; 2],
    /// 1..=[`MAX_INPUT_TERMS`] terms.
    pub terms: Vec<Term>,
}

/// A constant (zero-order) consequent.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputTerm {
    /// An identifier, unique within the output.
    pub name: String,
    /// The constant, finite.
    pub value: f64,
}

/// The output variable.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputVariable {
    /// An identifier, distinct from the inputs'.
    pub name: String,
    /// [min, max], finite, min < max. Informational: the output is not clamped to it.
    pub range: [f64; 2],
    /// 1..=[`MAX_OUTPUT_TERMS`] constants.
    pub terms: Vec<OutputTerm>,
}

/// `if in0 is terms[0] and in1 is terms[1] then out is output`, weight 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rule {
    /// Term index of input 0 and of input 1.
    pub inputs: [usize; 2],
    /// Index of the output's constant term.
    pub output: usize,
}

/// One rule firing at a point (see [`SugenoSystem::firing`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Firing {
    /// The rule's index in [`SugenoSystem::rules`].
    pub rule: usize,
    /// The degrees of its two antecedent terms.
    pub mu: [f64; 2],
    /// The AND of the two.
    pub strength: f64,
    /// Its share of the output (in the output's unit).
    pub contribution: f64,
}

/// The AND operator (fuzzylite `conjunction`, MATLAB `AndMethod`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Conjunction {
    /// a·b (fuzzylite `AlgebraicProduct`, MATLAB `prod`).
    Product,
    /// min(a, b) (fuzzylite `Minimum`, MATLAB `min`).
    Minimum,
}

/// How rule outputs combine (fuzzylite `defuzzifier`, MATLAB `DefuzzMethod`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Defuzzifier {
    /// Σ wz / Σ w (fuzzylite `WeightedAverage`, MATLAB `wtaver`).
    WeightedAverage,
    /// Σ wz (fuzzylite `WeightedSum`, MATLAB `wtsum`).
    WeightedSum,
}

/// A validated zero-order Sugeno system with two inputs and one output.
///
/// Built by [`SugenoSystem::new`], the builders [`SugenoSystem::from_fuzzy`] and
/// [`SugenoSystem::from_fnn`], or the parsers [`crate::fis::parse_fll`] and [`crate::fis::parse_fis`]. Immutable: it
/// carries a lookup of the rules by active term pair that `eval` uses.
#[derive(Clone)]
pub struct SugenoSystem {
    // Readable by the writers in `crate::fis`; changed only through `new` (the plan is derived).
    pub(crate) name: String,
    pub(crate) inputs: [InputVariable; 2],
    pub(crate) output: OutputVariable,
    pub(crate) rules: Vec<Rule>,
    pub(crate) conjunction: Conjunction,
    pub(crate) defuzzifier: Defuzzifier,
    plan: EvalPlan,
}

impl PartialEq for SugenoSystem {
    /// Compares the model; the lookup is derived from it.
    fn eq(&self, o: &Self) -> bool {
        self.name == o.name
            && self.inputs == o.inputs
            && self.output == o.output
            && self.rules == o.rules
            && self.conjunction == o.conjunction
            && self.defuzzifier == o.defuzzifier
    }
}

impl fmt::Debug for SugenoSystem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SugenoSystem")
            .field("name", &self.name)
            .field("inputs", &self.inputs)
            .field("output", &self.output)
            .field("rules", &self.rules)
            .field("conjunction", &self.conjunction)
            .field("defuzzifier", &self.defuzzifier)
            .finish_non_exhaustive()
    }
}

/// True for `[A-Za-z_][A-Za-z0-9_]*` that is not a rule keyword: what fuzzylite keeps as a name
/// (`Op::validName`), what MATLAB can quote, and what a rule can refer to unambiguously.
pub fn is_valid_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    let first_ok = matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_');
    first_ok && chars.all(|c| c.is_ascii_alphanumeric() || c == '_') && !KEYWORDS.contains(&s)
}

/// True for a system name both formats carry unchanged: 1..=200 characters of
/// `A-Z a-z 0-9 space _ . , : ; ( ) + -`, without leading or trailing space (no `#`, `%`, `'`,
/// `=` or `/`, which the FLL and .fis readers take as comments, quotes or separators).
pub fn is_valid_system_name(s: &str) -> bool {
    !s.is_empty()
        && s.len() <= 200
        && s.trim() == s
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || " _.,:;()+-".contains(c))
}

impl SugenoSystem {
    /// Validates and builds a system. Every rule must refer to existing terms; names must satisfy
    /// [`is_valid_system_name`] / [`is_valid_identifier`]; see [`Membership`] for the shapes.
    /// Errors carry line 0.
    pub fn new(
        name: impl Into<String>,
        inputs: [InputVariable; 2],
        output: OutputVariable,
        rules: Vec<Rule>,
        conjunction: Conjunction,
        defuzzifier: Defuzzifier,
    ) -> Result<Self, FisError> {
        let name = name.into();
        let err = |m: String| FisError::new(0, m);
        check_names(&name, &inputs, &output).map_err(err)?;
        for v in &inputs {
            check_input(v).map_err(err)?;
        }
        check_output(&output).map_err(err)?;
        check_rules(&rules, &inputs, &output).map_err(err)?;
        let plan = EvalPlan::new(&inputs, &output, &rules);
        Ok(SugenoSystem {
            name,
            inputs,
            output,
            rules,
            conjunction,
            defuzzifier,
            plan,
        })
    }

    /// The same system under another name (see [`is_valid_system_name`]).
    pub fn with_name(mut self, name: impl Into<String>) -> Result<Self, FisError> {
        let name = name.into();
        if !is_valid_system_name(&name) {
            return Err(FisError::new(
                0,
                format!(
                    "system name {name:?}: use 1 to 200 of A-Z a-z 0-9 space _ . , : ; ( ) + -"
                ),
            ));
        }
        self.name = name;
        Ok(self)
    }

    /// True when `self` and `other` compute the same function by the same arithmetic: the same
    /// membership shapes and parameters per input, in the same order; the same output constants,
    /// in the same order; the same rules, in the same order; the same AND and defuzzifier. The
    /// names (system, variables, terms) and the ranges, which [`SugenoSystem::eval`] never reads,
    /// may differ. Comparisons are bitwise (`==` on f64, so 0.0 and −0.0 are equal).
    pub fn same_function(&self, other: &Self) -> bool {
        self.same_inputs(other)
            && self.output.terms.len() == other.output.terms.len()
            && self
                .output
                .terms
                .iter()
                .zip(&other.output.terms)
                .all(|(a, b)| a.value == b.value)
            && self.rules == other.rules
            && self.conjunction == other.conjunction
            && self.defuzzifier == other.defuzzifier
    }

    /// The same membership shapes and parameters per input, in the same order (bitwise).
    fn same_inputs(&self, other: &Self) -> bool {
        self.inputs.iter().zip(&other.inputs).all(|(a, b)| {
            a.terms.len() == b.terms.len()
                && a.terms
                    .iter()
                    .zip(&b.terms)
                    .all(|(s, t)| s.membership == t.membership)
        })
    }

    /// True when `self` and `other` compute the same function whatever the order of their rules
    /// and output terms: the same input memberships (as [`SugenoSystem::same_function`]), the
    /// same AND and defuzzifier, and each pair of input terms the antecedent of exactly one rule
    /// in each, whose constants are equal (bitwise). For such systems the order of the rules
    /// changes only the order of a sum, which the built-in table does not have: a table-shaped
    /// import is then the table's function ([`crate::sim::fuzzy::FuzzyParams::law`]).
    pub fn same_rule_map(&self, other: &Self) -> bool {
        let n1 = self.inputs[1].terms.len();
        let pairs = self.inputs[0].terms.len() * n1;
        let map = |s: &SugenoSystem| -> Option<Vec<u64>> {
            let mut m = vec![None; pairs];
            for r in &s.rules {
                let slot = m.get_mut(r.inputs[0] * n1 + r.inputs[1])?;
                if slot.is_some() {
                    return None;
                }
                // +0 for −0: the comparisons are `==` on f64, as in same_function.
                *slot = Some((s.output.terms[r.output].value + 0.0).to_bits());
            }
            m.into_iter().collect()
        };
        self.same_inputs(other)
            && self.conjunction == other.conjunction
            && self.defuzzifier == other.defuzzifier
            && map(self).is_some_and(|m| map(other) == Some(m))
    }

    /// The system's name (FLL `Engine:`, .fis `Name=`).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The two inputs, in order: `eval(x0, x1)`.
    pub fn inputs(&self) -> &[InputVariable; 2] {
        &self.inputs
    }

    /// The output.
    pub fn output(&self) -> &OutputVariable {
        &self.output
    }

    /// The rules, in file order.
    pub fn rules(&self) -> &[Rule] {
        &self.rules
    }

    /// The AND operator.
    pub fn conjunction(&self) -> Conjunction {
        self.conjunction
    }

    /// The defuzzifier.
    pub fn defuzzifier(&self) -> Defuzzifier {
        self.defuzzifier
    }

    /// The output at inputs (x0, x1). Only the rules whose two antecedent terms can be non-zero
    /// there are visited (triangles and trapezoids: the terms whose support holds x; Gaussians:
    /// all); nothing is allocated. NaN when an input is NaN or no rule has a positive degree
    /// (fuzzylite's `default: nan`), whatever the defuzzifier.
    #[inline]
    pub fn eval(&self, x0: f64, x1: f64) -> f64 {
        if x0.is_nan() || x1.is_nan() {
            return f64::NAN;
        }
        let c0 = self.plan.inputs[0].at(x0);
        let c1 = self.plan.inputs[1].at(x1);
        let n1 = self.inputs[1].terms.len();
        let mut acc = EvalSums::default();
        if c1.len() <= ACTIVE_CAP {
            let mut mu1 = [0.0f64; ACTIVE_CAP];
            let mut id1 = [0usize; ACTIVE_CAP];
            let mut m1 = 0;
            for t in c1 {
                let mu = t.eval(x1);
                if mu > 0.0 {
                    mu1[m1] = mu;
                    id1[m1] = t.term as usize;
                    m1 += 1;
                }
            }
            for a in c0 {
                let mu_a = a.eval(x0);
                if mu_a > 0.0 {
                    let row = a.term as usize * n1;
                    for (&b, &mu_b) in id1[..m1].iter().zip(&mu1[..m1]) {
                        self.fire(&mut acc, row + b, mu_a, mu_b);
                    }
                }
            }
        } else {
            // More active terms than the stack holds: recompute input 1's degrees per term of
            // input 0 (slower, still allocation-free).
            for a in c0 {
                let mu_a = a.eval(x0);
                if mu_a > 0.0 {
                    let row = a.term as usize * n1;
                    for b in c1 {
                        let mu_b = b.eval(x1);
                        if mu_b > 0.0 {
                            self.fire(&mut acc, row + b.term as usize, mu_a, mu_b);
                        }
                    }
                }
            }
        }
        if !acc.fired {
            return f64::NAN;
        }
        match self.defuzzifier {
            // A weighted average lies between the constants it weighs; the rounding of the sums
            // must not carry it past them (at a shoulder where only ±Gu fires, sum / weights can
            // round to one ulp beyond Gu, a step the torque limit would count as clamped where
            // the built-in table gives Gu exactly).
            Defuzzifier::WeightedAverage => (acc.sum / acc.weights).clamp(acc.lo, acc.hi),
            Defuzzifier::WeightedSum => acc.sum,
        }
    }

    /// Adds the rules of term pair `pair` at antecedent degrees `mu_a`, `mu_b`.
    #[inline(always)]
    fn fire(&self, acc: &mut EvalSums, pair: usize, mu_a: f64, mu_b: f64) {
        let p = &self.plan;
        let (lo, hi) = (p.pair_start[pair] as usize, p.pair_start[pair + 1] as usize);
        if lo == hi {
            return;
        }
        let w = match self.conjunction {
            Conjunction::Product => mu_a * mu_b,
            Conjunction::Minimum => mu_a.min(mu_b),
        };
        if w > 0.0 {
            acc.fired = true;
            for &z in &p.pair_values[lo..hi] {
                acc.sum += w * z;
                acc.weights += w;
                acc.lo = acc.lo.min(z);
                acc.hi = acc.hi.max(z);
            }
        }
    }

    /// The membership degrees of input `i` at `x`: every term, in order (for display).
    pub fn degrees(&self, i: usize, x: f64) -> Vec<f64> {
        self.inputs[i.min(1)]
            .terms
            .iter()
            .map(|t| t.membership.eval(x))
            .collect()
    }

    /// The rules that fire at (x0, x1), each with its antecedent degrees, its strength (the
    /// AND of the two) and its contribution to the output: strength × constant, divided by the
    /// strengths' sum for a weighted average. The contributions sum to [`Self::eval`]'s output
    /// (to rounding). For display and statistics: it looks at every rule, and allocates.
    pub fn firing(&self, x0: f64, x1: f64) -> Vec<Firing> {
        let mu: [Vec<f64>; 2] = [self.degrees(0, x0), self.degrees(1, x1)];
        let mut out: Vec<Firing> = self
            .rules
            .iter()
            .enumerate()
            .filter_map(|(n, r)| {
                let (a, b) = (mu[0][r.inputs[0]], mu[1][r.inputs[1]]);
                let w = match self.conjunction {
                    Conjunction::Product => a * b,
                    Conjunction::Minimum => a.min(b),
                };
                (w > 0.0).then(|| Firing {
                    rule: n,
                    mu: [a, b],
                    strength: w,
                    contribution: w * self.output.terms[r.output].value,
                })
            })
            .collect();
        if self.defuzzifier == Defuzzifier::WeightedAverage {
            let total: f64 = out.iter().map(|f| f.strength).sum();
            if total > 0.0 {
                for f in &mut out {
                    f.contribution /= total;
                }
            }
        }
        out
    }

    /// The name of rule `n`: `NS·ZO → NS`.
    pub fn rule_name(&self, n: usize) -> String {
        let r = &self.rules[n];
        format!(
            "{}·{} → {}",
            self.inputs[0].terms[r.inputs[0]].name,
            self.inputs[1].terms[r.inputs[1]].name,
            self.output.terms[r.output].name
        )
    }
}

/// Sums of one evaluation.
struct EvalSums {
    sum: f64,
    weights: f64,
    fired: bool,
    /// The smallest and largest constant of the rules that fired.
    lo: f64,
    hi: f64,
}

impl Default for EvalSums {
    fn default() -> Self {
        EvalSums {
            sum: 0.0,
            weights: 0.0,
            fired: false,
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
        }
    }
}

/// The system's name and its three variables' names: valid, and no variable name twice.
fn check_names(
    name: &str,
    inputs: &[InputVariable; 2],
    output: &OutputVariable,
) -> Result<(), String> {
    if !is_valid_system_name(name) {
        return Err(format!(
            "system name {name:?}: use 1 to 200 of A-Z a-z 0-9 space _ . , : ; ( ) + -"
        ));
    }
    let var_names = [&inputs[0].name, &inputs[1].name, &output.name];
    for (i, n) in var_names.iter().enumerate() {
        if !is_valid_identifier(n) {
            return Err(format!("variable name {n:?} is not an identifier"));
        }
        if var_names[..i].contains(n) {
            return Err(format!("variable name {n:?} is used twice"));
        }
    }
    Ok(())
}

/// One input: its range, its term count, its terms' names and shapes.
fn check_input(v: &InputVariable) -> Result<(), String> {
    check_range(&v.name, v.range)?;
    if v.terms.is_empty() || v.terms.len() > MAX_INPUT_TERMS {
        return Err(format!(
            "input {}: {} terms (1..={MAX_INPUT_TERMS} allowed)",
            v.name,
            v.terms.len()
        ));
    }
    for (i, t) in v.terms.iter().enumerate() {
        check_term_name(&v.name, &t.name, v.terms[..i].iter().map(|t| &t.name))?;
        t.membership
            .check()
            .map_err(|m| format!("term {}.{}: {m}", v.name, t.name))?;
    }
    Ok(())
}

/// The output: its range, its term count, its terms' names and finite constants.
fn check_output(output: &OutputVariable) -> Result<(), String> {
    check_range(&output.name, output.range)?;
    if output.terms.is_empty() || output.terms.len() > MAX_OUTPUT_TERMS {
        return Err(format!(
            "output {}: {} terms (1..={MAX_OUTPUT_TERMS} allowed)",
            output.name,
            output.terms.len()
        ));
    }
    for (i, t) in output.terms.iter().enumerate() {
        check_term_name(
            &output.name,
            &t.name,
            output.terms[..i].iter().map(|t| &t.name),
        )?;
        if !t.value.is_finite() {
            return Err(format!(
                "term {}.{}: constant {} is not finite",
                output.name, t.name, t.value
            ));
        }
    }
    Ok(())
}

/// The rules: at least one, not too many, each naming existing terms.
fn check_rules(
    rules: &[Rule],
    inputs: &[InputVariable; 2],
    output: &OutputVariable,
) -> Result<(), String> {
    if rules.len() > MAX_RULES {
        return Err(format!("{} rules (at most {MAX_RULES})", rules.len()));
    }
    if rules.is_empty() {
        // Its output would be undefined everywhere (fuzzylite's default, nan).
        return Err("no rules: a controller needs at least one".into());
    }
    for (k, r) in rules.iter().enumerate() {
        for i in 0..2 {
            if r.inputs[i] >= inputs[i].terms.len() {
                return Err(format!(
                    "rule {}: input {} has no term {}",
                    k + 1,
                    inputs[i].name,
                    r.inputs[i]
                ));
            }
        }
        if r.output >= output.terms.len() {
            return Err(format!(
                "rule {}: output {} has no term {}",
                k + 1,
                output.name,
                r.output
            ));
        }
    }
    Ok(())
}

fn check_range(name: &str, r: [f64; 2]) -> Result<(), String> {
    if r[0].is_finite() && r[1].is_finite() && r[0] < r[1] {
        Ok(())
    } else {
        Err(format!(
            "variable {name}: range {} {} must be finite with min < max",
            r[0], r[1]
        ))
    }
}

fn check_term_name<'a>(
    var: &str,
    name: &str,
    mut before: impl Iterator<Item = &'a String>,
) -> Result<(), String> {
    if !is_valid_identifier(name) {
        return Err(format!(
            "variable {var}: term name {name:?} is not an identifier"
        ));
    }
    if before.any(|n| n == name) {
        return Err(format!("variable {var}: term name {name:?} is used twice"));
    }
    Ok(())
}

/// The derived lookup behind [`SugenoSystem::eval`].
#[derive(Clone, Debug)]
struct EvalPlan {
    inputs: [InputPlan; 2],
    /// Rules grouped by term pair (a·n1 + b): `pair_values[pair_start[p]..pair_start[p + 1]]`
    /// are the constants of pair p's rules, in rule order.
    pair_start: Vec<u32>,
    pair_values: Vec<f64>,
}

/// One term's membership on one slot of the line, reduced to the single formula fuzzylite's
/// branches select there, with the same bits as [`Membership::eval`].
#[derive(Clone, Copy, Debug)]
enum Piece {
    /// A constant (1 on a shoulder or plateau; any value at a break).
    Const(f64),
    /// min((x − p) / q, 1): a rising side (x − a)/(b − a), or a falling side (c − x)/(c − b)
    /// written as (x − c)/(−(c − b)), which rounds to the same bits (IEEE subtraction and
    /// division are symmetric in sign), as does the min, a no-op on a side (the ratio never
    /// rounds above 1) and fuzzylite's own cap on a trapezoid's rising side.
    Lin(f64, f64),
    /// exp(−(x − mean)² / (2 sd²)).
    Gauss(f64, f64),
}

/// A term that may be non-zero on a slot, with its formula there.
#[derive(Clone, Copy, Debug)]
struct Active {
    term: u16,
    piece: Piece,
}

impl Active {
    #[inline(always)]
    fn eval(&self, x: f64) -> f64 {
        match self.piece {
            Piece::Lin(p, q) => ((x - p) / q).min(1.0),
            Piece::Const(v) => v,
            Piece::Gauss(mean, sd) => ((-(x - mean) * (x - mean)) / (2.0 * sd * sd)).exp(),
        }
    }
}

/// Which terms of one input can be non-zero where, and by which formula: the sorted finite
/// vertices ("breaks") split the line into points and open intervals; on each, every triangle
/// or trapezoid is one of 0, 1, a rising or a falling side.
#[derive(Clone, Debug)]
struct InputPlan {
    breaks: Vec<f64>,
    /// (n − 1) / (last − first break), to guess a slot in one step when breaks are even.
    inv_step: f64,
    /// Slot 2k: the open interval (breaks[k − 1], breaks[k]) (−∞ and +∞ at the ends, the
    /// infinities themselves included); slot 2k + 1: the point breaks[k].
    /// `active[start[slot]..start[slot + 1]]`, terms that are 0 there left out.
    start: Vec<u32>,
    active: Vec<Active>,
}

/// The formula of `m` on the open interval (lo, hi) between consecutive breaks (every finite
/// vertex of `m` is ≤ lo or ≥ hi); `None` where it is 0.
fn piece_on(m: &Membership, lo: f64, hi: f64) -> Option<Piece> {
    // Every x of the interval is < v / > v.
    let below = |v: f64| v >= hi;
    let above = |v: f64| v <= lo;
    let inf = f64::INFINITY;
    match *m {
        Membership::Triangle(a, b, c) => {
            if below(a) || above(c) {
                None
            } else if below(b) {
                Some(if a == -inf {
                    Piece::Const(1.0)
                } else {
                    Piece::Lin(a, b - a)
                })
            } else if c == inf {
                Some(Piece::Const(1.0))
            } else {
                Some(Piece::Lin(c, -(c - b)))
            }
        }
        Membership::Trapezoid(a, b, c, d) => {
            if below(a) || above(d) {
                None
            } else if below(b) {
                Some(if a == -inf {
                    Piece::Const(1.0)
                } else {
                    Piece::Lin(a, b - a)
                })
            } else if below(c) {
                Some(Piece::Const(1.0))
            } else if below(d) {
                Some(if d == inf {
                    Piece::Const(1.0)
                } else {
                    Piece::Lin(d, -(d - c))
                })
            } else if d == inf {
                Some(Piece::Const(1.0))
            } else {
                None
            }
        }
        Membership::Gaussian { mean, sd } => Some(Piece::Gauss(mean, sd)),
    }
}

impl InputPlan {
    fn new(v: &InputVariable) -> Self {
        let mut breaks: Vec<f64> = v
            .terms
            .iter()
            .flat_map(|t| match t.membership {
                Membership::Triangle(a, b, c) => vec![a, b, c],
                Membership::Trapezoid(a, b, c, d) => vec![a, b, c, d],
                Membership::Gaussian { .. } => vec![],
            })
            .filter(|b| b.is_finite())
            .collect();
        breaks.sort_by(f64::total_cmp);
        breaks.dedup();
        let n = breaks.len();
        let inv_step = if n >= 2 {
            (n - 1) as f64 / (breaks[n - 1] - breaks[0])
        } else {
            0.0
        };
        let mut start = vec![0u32];
        let mut active = Vec::new();
        for slot in 0..=2 * n {
            let k = slot / 2;
            for (t, term) in v.terms.iter().enumerate() {
                let piece = if slot % 2 == 0 {
                    let lo = if k == 0 {
                        f64::NEG_INFINITY
                    } else {
                        breaks[k - 1]
                    };
                    let hi = if k == n { f64::INFINITY } else { breaks[k] };
                    piece_on(&term.membership, lo, hi)
                } else {
                    let mu = term.membership.eval(breaks[k]);
                    (mu != 0.0).then_some(Piece::Const(mu))
                };
                if let Some(piece) = piece {
                    active.push(Active {
                        term: t as u16,
                        piece,
                    });
                }
            }
            start.push(active.len() as u32);
        }
        InputPlan {
            breaks,
            inv_step,
            start,
            active,
        }
    }

    /// The terms that may be non-zero at `x` (not NaN), with their formulas there.
    #[inline(always)]
    fn at(&self, x: f64) -> &[Active] {
        let b = &self.breaks;
        let n = b.len();
        // k = the number of breaks ≤ x: guessed as if the breaks were even, checked, else
        // searched.
        let k = if n == 0 {
            0
        } else {
            // (t + 1) truncated is ⌊t⌋ + 1 for t ≥ 0 and 0 (after the max) below: no floor call.
            let t = (x - b[0]) * self.inv_step;
            let g = ((t + 1.0).max(0.0).min(n as f64)) as usize;
            if (g == 0 || b[g - 1] <= x) && (g == n || x < b[g]) {
                g
            } else {
                b.partition_point(|&v| v <= x)
            }
        };
        let slot = if k > 0 && b[k - 1] == x {
            2 * k - 1
        } else {
            2 * k
        };
        &self.active[self.start[slot] as usize..self.start[slot + 1] as usize]
    }
}

impl EvalPlan {
    fn new(inputs: &[InputVariable; 2], output: &OutputVariable, rules: &[Rule]) -> Self {
        let n1 = inputs[1].terms.len();
        let pairs = inputs[0].terms.len() * n1;
        let mut count = vec![0u32; pairs + 1];
        for r in rules {
            count[r.inputs[0] * n1 + r.inputs[1] + 1] += 1;
        }
        for p in 0..pairs {
            count[p + 1] += count[p];
        }
        let pair_start = count;
        let mut fill = pair_start.clone();
        let mut pair_values = vec![0.0; rules.len()];
        for r in rules {
            let p = r.inputs[0] * n1 + r.inputs[1];
            pair_values[fill[p] as usize] = output.terms[r.output].value;
            fill[p] += 1;
        }
        EvalPlan {
            inputs: [InputPlan::new(&inputs[0]), InputPlan::new(&inputs[1])],
            pair_start,
            pair_values,
        }
    }
}

//! The fuzzylite language (FLL) as fuzzylite 6.0 writes and reads it (`FllExporter`,
//! `FllImporter`): `key: value` lines, `#` starts a comment anywhere on a line, blocks
//! `InputVariable:`, `OutputVariable:`, `RuleBlock:` after an `Engine:` line.
//!
//! The parser reads the text line by line into a draft of each block, then builds the system
//! once the whole text is read, so that the rules are checked against every variable's terms.

use std::fmt::Write as _;

use super::{
    Conjunction, Defuzzifier, FisError, InputVariable, Membership, OutputTerm, OutputVariable,
    Rule, SugenoSystem, Term, is_valid_identifier, is_valid_system_name, numbers, parse_num,
};

/// Writes `sys` in fuzzylite 6.0's layout.
pub(super) fn write(sys: &SugenoSystem, comments: &[String]) -> String {
    let mut s = String::new();
    for line in super::comment_lines(comments) {
        if line.is_empty() {
            s.push_str("#\n");
        } else {
            let _ = writeln!(s, "# {line}");
        }
    }
    let _ = writeln!(s, "Engine: {}", sys.name);
    for v in &sys.inputs {
        write_input(&mut s, v);
    }
    write_output(&mut s, sys);
    write_rules(&mut s, sys);
    s
}

/// One `InputVariable:` block.
fn write_input(s: &mut String, v: &InputVariable) {
    let _ = writeln!(s, "InputVariable: {}", v.name);
    s.push_str("  enabled: true\n");
    let _ = writeln!(s, "  range: {}", numbers(&v.range));
    s.push_str("  lock-range: false\n");
    for t in &v.terms {
        let params = match t.membership {
            Membership::Triangle(a, b, c) => format!("Triangle {}", numbers(&[a, b, c])),
            Membership::Trapezoid(a, b, c, d) => format!("Trapezoid {}", numbers(&[a, b, c, d])),
            Membership::Gaussian { mean, sd } => format!("Gaussian {}", numbers(&[mean, sd])),
        };
        let _ = writeln!(s, "  term: {} {params}", t.name);
    }
}

/// The `OutputVariable:` block.
fn write_output(s: &mut String, sys: &SugenoSystem) {
    let o = &sys.output;
    let _ = writeln!(s, "OutputVariable: {}", o.name);
    s.push_str("  enabled: true\n");
    let _ = writeln!(s, "  range: {}", numbers(&o.range));
    s.push_str("  lock-range: false\n");
    s.push_str("  aggregation: none\n");
    let defuzz = match sys.defuzzifier {
        Defuzzifier::WeightedAverage => "WeightedAverage",
        Defuzzifier::WeightedSum => "WeightedSum",
    };
    let _ = writeln!(s, "  defuzzifier: {defuzz} TakagiSugeno");
    s.push_str("  default: nan\n");
    s.push_str("  lock-previous: false\n");
    for t in &o.terms {
        let _ = writeln!(s, "  term: {} Constant {}", t.name, numbers(&[t.value]));
    }
}

/// The `RuleBlock:` block.
fn write_rules(s: &mut String, sys: &SugenoSystem) {
    s.push_str("RuleBlock: rules\n");
    s.push_str("  enabled: true\n");
    let conj = match sys.conjunction {
        Conjunction::Product => "AlgebraicProduct",
        Conjunction::Minimum => "Minimum",
    };
    let _ = writeln!(s, "  conjunction: {conj}");
    s.push_str("  disjunction: none\n");
    s.push_str("  implication: none\n");
    s.push_str("  activation: General\n");
    let ([i0, i1], o) = (&sys.inputs, &sys.output);
    for r in &sys.rules {
        let _ = writeln!(
            s,
            "  rule: if {} is {} and {} is {} then {} is {}",
            i0.name,
            i0.terms[r.inputs[0]].name,
            i1.name,
            i1.terms[r.inputs[1]].name,
            o.name,
            o.terms[r.output].name
        );
    }
}

/// Term classes fuzzylite 6.0 knows, for messages that name what is not supported.
const FUZZYLITE_TERMS: &[&str] = &[
    "Bell",
    "Binary",
    "Concave",
    "Constant",
    "Cosine",
    "Discrete",
    "Function",
    "Gaussian",
    "GaussianProduct",
    "Linear",
    "PiShape",
    "Ramp",
    "Rectangle",
    "SShape",
    "Sigmoid",
    "SigmoidDifference",
    "SigmoidProduct",
    "Spike",
    "Trapezoid",
    "Triangle",
    "ZShape",
];

/// The hedges fuzzylite 6.0 knows.
const HEDGES: &[&str] = &["not", "any", "very", "somewhat", "seldom", "extremely"];

/// Parses fuzzylite-language text into a [`SugenoSystem`], refusing (with the 1-based line)
/// whatever the model cannot represent exactly: Mamdani or Tsukamoto outputs, linear or function
/// consequents, other than two inputs and one output, OR, hedges, parentheses, rule weights other
/// than 1, membership kinds other than Triangle, Trapezoid and Gaussian, term heights other than
/// 1, disabled items, `lock-range: true`, `lock-previous: true`, defaults other than nan,
/// activation methods other than General, bad numbers and missing items.
pub fn parse_fll(text: &str) -> Result<SugenoSystem, FisError> {
    super::check_text(text)?;
    let mut parser = FllParser::default();
    let mut last_line = 1;
    for (i, raw) in text.lines().enumerate() {
        last_line = i + 1;
        parser.read_line(raw, last_line)?;
    }
    parser.finish(last_line)
}

/// The block that the `key: value` lines being read belong to.
#[derive(Clone, Copy, Default)]
enum Block {
    /// Before the first block.
    #[default]
    None,
    /// The first (0) or second (1) `InputVariable:`.
    Input(usize),
    Output,
    Rules,
}

/// What [`parse_fll`] has read so far: the engine's name, the blocks as drafts, and the block
/// that the next `key: value` line belongs to.
#[derive(Default)]
struct FllParser {
    engine: Option<String>,
    inputs: Vec<FllVarDraft>,
    output: Option<OutDraft>,
    rules: Option<RulesDraft>,
    block: Block,
    seen: SeenKeys,
}

impl FllParser {
    /// Reads line `ln` (1-based): blank and comment-only lines are skipped, `Engine:` names the
    /// system, a block's header opens that block, and any other `key: value` belongs to the open
    /// block.
    fn read_line(&mut self, raw: &str, ln: usize) -> Result<(), FisError> {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            return Ok(());
        }
        let Some((key, value)) = line.split_once(':') else {
            return Err(FisError::new(
                ln,
                format!("expected 'key: value', found {line:?}"),
            ));
        };
        let (key, value) = (key.trim(), value.trim());
        match key {
            "Engine" => self.read_engine(value, ln),
            "description" => Ok(()), // free text, no effect on evaluation
            "InputVariable" => self.open_input(value, ln),
            "OutputVariable" => self.open_output(value, ln),
            "RuleBlock" => self.open_rule_block(ln),
            _ => self.read_block_key(key, value, ln),
        }
    }

    /// `Engine: name`: given once, before any block.
    fn read_engine(&mut self, name: &str, ln: usize) -> Result<(), FisError> {
        let e = |m: String| FisError::new(ln, m);
        if self.engine.is_some() {
            return Err(e("a second 'Engine:' line".into()));
        }
        if !matches!(self.block, Block::None) {
            return Err(e("'Engine:' must come before the blocks".into()));
        }
        if !is_valid_system_name(name) {
            return Err(e(format!(
                "engine name {name:?}: use 1 to 200 of A-Z a-z 0-9 space _ . , : ; ( ) + -"
            )));
        }
        self.engine = Some(name.to_string());
        Ok(())
    }

    /// `InputVariable: name` opens the block of the first or the second input.
    fn open_input(&mut self, name: &str, ln: usize) -> Result<(), FisError> {
        self.require_engine(ln)?;
        if self.inputs.len() == 2 {
            return Err(FisError::new(
                ln,
                "a third input variable: only two-input systems are supported".to_string(),
            ));
        }
        self.check_var_name(name, ln)?;
        self.inputs.push(FllVarDraft {
            name: name.into(),
            line: ln,
            range: None,
            terms: Vec::new(),
        });
        self.enter(Block::Input(self.inputs.len() - 1));
        Ok(())
    }

    /// `OutputVariable: name` opens the block of the one output.
    fn open_output(&mut self, name: &str, ln: usize) -> Result<(), FisError> {
        self.require_engine(ln)?;
        if self.output.is_some() {
            return Err(FisError::new(
                ln,
                "a second output variable: only one-output systems are supported".to_string(),
            ));
        }
        self.check_var_name(name, ln)?;
        self.output = Some(OutDraft {
            name: name.into(),
            line: ln,
            range: None,
            defuzzifier: None,
            terms: Vec::new(),
        });
        self.enter(Block::Output);
        Ok(())
    }

    /// `RuleBlock: name` opens the one rule block (its name is not kept).
    fn open_rule_block(&mut self, ln: usize) -> Result<(), FisError> {
        self.require_engine(ln)?;
        if self.rules.is_some() {
            return Err(FisError::new(
                ln,
                "a second rule block: only one is supported".to_string(),
            ));
        }
        self.rules = Some(RulesDraft {
            line: ln,
            conjunction: None,
            rules: Vec::new(),
        });
        self.enter(Block::Rules);
        Ok(())
    }

    /// Refuses a block's header (at line `ln`) before the `Engine:` line.
    fn require_engine(&self, ln: usize) -> Result<(), FisError> {
        if self.engine.is_none() {
            return Err(FisError::new(
                ln,
                "missing 'Engine:' line before the first block".to_string(),
            ));
        }
        Ok(())
    }

    /// Refuses a new variable's `name` that is not an identifier or that a variable read so far
    /// already has.
    fn check_var_name(&self, name: &str, ln: usize) -> Result<(), FisError> {
        if !is_valid_identifier(name) {
            return Err(FisError::new(
                ln,
                format!(
                    "variable name {name:?} is not an identifier ([A-Za-z_][A-Za-z0-9_]*, not a keyword)"
                ),
            ));
        }
        let output = self.output.as_ref();
        if self.inputs.iter().any(|v| v.name == name) || output.is_some_and(|o| o.name == name) {
            return Err(FisError::new(
                ln,
                format!("variable name {name:?} is used twice"),
            ));
        }
        Ok(())
    }

    /// Makes `block` the one the following lines belong to, with none of its keys seen yet.
    fn enter(&mut self, block: Block) {
        self.block = block;
        self.seen = SeenKeys::default();
    }

    /// Reads a `key: value` line of the open block.
    fn read_block_key(&mut self, key: &str, value: &str, ln: usize) -> Result<(), FisError> {
        let seen = &mut self.seen;
        match self.block {
            Block::None => Err(FisError::new(ln, format!("'{key}:' outside any block"))),
            Block::Input(k) => self.inputs[k].read_key(key, value, ln, seen),
            Block::Output => {
                let o = self.output.as_mut().expect("in an output block");
                o.read_key(key, value, ln, seen)
            }
            Block::Rules => {
                let r = self.rules.as_mut().expect("in a rule block");
                r.read_key(key, value, ln, seen)
            }
        }
    }

    /// At the end of the text (line `last_line`): checks that the engine and every block were
    /// given, completely, and builds the system, reading the rules against the variables' terms.
    fn finish(self, last_line: usize) -> Result<SugenoSystem, FisError> {
        let end = |m: String| FisError::new(last_line, m);
        let Some(name) = self.engine else {
            return Err(end("missing 'Engine:' line".into()));
        };
        if self.inputs.len() != 2 {
            return Err(end(format!(
                "{} input variable(s): only two-input systems are supported",
                self.inputs.len()
            )));
        }
        let Some(output) = self.output else {
            return Err(end("missing OutputVariable block".into()));
        };
        let Some(rules) = self.rules else {
            return Err(end("missing RuleBlock".into()));
        };
        let inputs: Vec<InputVariable> = self
            .inputs
            .into_iter()
            .map(FllVarDraft::finish)
            .collect::<Result<_, _>>()?;
        let inputs: [InputVariable; 2] = inputs.try_into().expect("two inputs");
        let (output, defuzzifier) = output.finish()?;
        let (conjunction, rules) = rules.finish(&inputs, &output)?;
        SugenoSystem::new(name, inputs, output, rules, conjunction, defuzzifier)
            .map_err(|e| FisError::new(last_line, e.message))
    }
}

/// The keys that a block may give only once, as far as the open block has given them.
#[derive(Default)]
struct SeenKeys(Vec<&'static str>);

impl SeenKeys {
    /// Notes key `k` (at line `ln`), refusing it if the block has already given it.
    fn once(&mut self, k: &'static str, ln: usize) -> Result<(), FisError> {
        if self.0.contains(&k) {
            Err(FisError::new(ln, format!("'{k}' given twice in one block")))
        } else {
            self.0.push(k);
            Ok(())
        }
    }
}

/// An `InputVariable:` block as read so far.
struct FllVarDraft {
    name: String,
    /// The line of the block's header.
    line: usize,
    range: Option<[f64; 2]>,
    terms: Vec<Term>,
}

impl FllVarDraft {
    /// Reads a `key: value` line of the block.
    fn read_key(
        &mut self,
        key: &str,
        value: &str,
        ln: usize,
        seen: &mut SeenKeys,
    ) -> Result<(), FisError> {
        match key {
            "enabled" => {
                seen.once("enabled", ln)?;
                expect(value, "true", ln, "disabled variables are not supported")
            }
            "range" => {
                seen.once("range", ln)?;
                self.range = Some(parse_range(value, ln)?);
                Ok(())
            }
            "lock-range" => {
                seen.once("lock-range", ln)?;
                expect(
                    value,
                    "false",
                    ln,
                    "lock-range: true (inputs clamped to the range) is not supported",
                )
            }
            "term" => self.add_term(value, ln),
            _ => Err(FisError::new(
                ln,
                format!("unknown key '{key}' in InputVariable"),
            )),
        }
    }

    /// `term: name Class parameters`: appends the term.
    fn add_term(&mut self, value: &str, ln: usize) -> Result<(), FisError> {
        let t = parse_input_term(value, ln)?;
        let (name, limit) = (t.name.clone(), super::MAX_INPUT_TERMS);
        push_term(
            &mut self.terms,
            t,
            &name,
            |o| &o.name,
            limit,
            "input",
            &self.name,
        )
        .map_err(|m| FisError::new(ln, m))
    }

    /// The input, refusing (at the block's header) one without a range or terms.
    fn finish(self) -> Result<InputVariable, FisError> {
        let Some(range) = self.range else {
            return Err(FisError::new(
                self.line,
                format!("input {}: missing range", self.name),
            ));
        };
        if self.terms.is_empty() {
            return Err(FisError::new(
                self.line,
                format!("input {}: no terms", self.name),
            ));
        }
        Ok(InputVariable {
            name: self.name,
            range,
            terms: self.terms,
        })
    }
}

/// The `OutputVariable:` block as read so far.
struct OutDraft {
    name: String,
    /// The line of the block's header.
    line: usize,
    range: Option<[f64; 2]>,
    defuzzifier: Option<Defuzzifier>,
    terms: Vec<OutputTerm>,
}

impl OutDraft {
    /// Reads a `key: value` line of the block.
    fn read_key(
        &mut self,
        key: &str,
        value: &str,
        ln: usize,
        seen: &mut SeenKeys,
    ) -> Result<(), FisError> {
        match key {
            "enabled" => {
                seen.once("enabled", ln)?;
                expect(value, "true", ln, "disabled variables are not supported")
            }
            "range" => {
                seen.once("range", ln)?;
                self.range = Some(parse_range(value, ln)?);
                Ok(())
            }
            "lock-range" => {
                seen.once("lock-range", ln)?;
                expect(
                    value,
                    "false",
                    ln,
                    "lock-range: true (output clamped to the range) is not supported",
                )
            }
            "lock-previous" | "lock-valid" => {
                seen.once("lock-previous", ln)?;
                expect(
                    value,
                    "false",
                    ln,
                    "lock-previous: true (the output keeps its last value) is not supported",
                )
            }
            "default" => {
                seen.once("default", ln)?;
                expect(
                    value,
                    "nan",
                    ln,
                    "a default value other than nan is not supported",
                )
            }
            "aggregation" | "accumulation" => {
                seen.once("aggregation", ln)?;
                // fuzzylite 6.0's weighted defuzzifiers sum every activated term on their own;
                // these three leave that unchanged.
                let allowed = ["none", "UnboundedSum", "Maximum"];
                one_of(
                    "aggregation",
                    value,
                    &allowed,
                    "none, UnboundedSum or Maximum",
                    ln,
                )
            }
            "defuzzifier" => {
                seen.once("defuzzifier", ln)?;
                self.defuzzifier = Some(parse_defuzzifier(value, ln)?);
                Ok(())
            }
            "term" => self.add_term(value, ln),
            _ => Err(FisError::new(
                ln,
                format!("unknown key '{key}' in OutputVariable"),
            )),
        }
    }

    /// `term: name Constant value`: appends the term.
    fn add_term(&mut self, value: &str, ln: usize) -> Result<(), FisError> {
        let t = parse_output_term(value, ln)?;
        let (name, limit) = (t.name.clone(), super::MAX_OUTPUT_TERMS);
        push_term(
            &mut self.terms,
            t,
            &name,
            |x| &x.name,
            limit,
            "output",
            &self.name,
        )
        .map_err(|m| FisError::new(ln, m))
    }

    /// The output and its defuzzifier, refusing (at the block's header) an output without a
    /// range, a defuzzifier or terms.
    fn finish(self) -> Result<(OutputVariable, Defuzzifier), FisError> {
        let e = |m: String| FisError::new(self.line, m);
        let Some(range) = self.range else {
            return Err(e(format!("output {}: missing range", self.name)));
        };
        let Some(defuzzifier) = self.defuzzifier else {
            return Err(e(format!("output {}: missing defuzzifier", self.name)));
        };
        if self.terms.is_empty() {
            return Err(e(format!("output {}: no terms", self.name)));
        }
        let output = OutputVariable {
            name: self.name,
            range,
            terms: self.terms,
        };
        Ok((output, defuzzifier))
    }
}

/// The `RuleBlock:` as read so far. The rules are kept as text (with their lines) until both
/// variables' terms are known.
struct RulesDraft {
    /// The line of the block's header.
    line: usize,
    conjunction: Option<Conjunction>,
    rules: Vec<(usize, String)>,
}

impl RulesDraft {
    /// Reads a `key: value` line of the block.
    fn read_key(
        &mut self,
        key: &str,
        value: &str,
        ln: usize,
        seen: &mut SeenKeys,
    ) -> Result<(), FisError> {
        match key {
            "enabled" => {
                seen.once("enabled", ln)?;
                expect(value, "true", ln, "a disabled rule block is not supported")
            }
            "conjunction" => {
                seen.once("conjunction", ln)?;
                self.conjunction = Some(parse_conjunction(value, ln)?);
                Ok(())
            }
            "disjunction" => {
                seen.once("disjunction", ln)?;
                // Unused (no OR rules), so any of the usual ones is harmless.
                let allowed = ["none", "Maximum", "AlgebraicSum"];
                one_of(
                    "disjunction",
                    value,
                    &allowed,
                    "none, Maximum or AlgebraicSum",
                    ln,
                )
            }
            "implication" => {
                seen.once("implication", ln)?;
                // Constant consequents take the rule's degree whatever the implication.
                let allowed = ["none", "AlgebraicProduct", "Minimum"];
                one_of(
                    "implication",
                    value,
                    &allowed,
                    "none, AlgebraicProduct or Minimum",
                    ln,
                )
            }
            "activation" => {
                seen.once("activation", ln)?;
                one_of(
                    "activation",
                    value,
                    &["General", "none"],
                    "General only",
                    ln,
                )
            }
            "rule" => {
                if self.rules.len() == super::MAX_RULES {
                    return Err(FisError::new(
                        ln,
                        format!("more than {} rules", super::MAX_RULES),
                    ));
                }
                self.rules.push((ln, value.to_string()));
                Ok(())
            }
            _ => Err(FisError::new(
                ln,
                format!("unknown key '{key}' in RuleBlock"),
            )),
        }
    }

    /// The conjunction, refused missing (at the block's header), and the rules, read against
    /// the variables.
    fn finish(
        self,
        inputs: &[InputVariable; 2],
        output: &OutputVariable,
    ) -> Result<(Conjunction, Vec<Rule>), FisError> {
        let Some(conjunction) = self.conjunction else {
            return Err(FisError::new(self.line, "missing conjunction".to_string()));
        };
        let rules = self
            .rules
            .iter()
            .map(|(ln, text)| parse_rule(text, *ln, inputs, output))
            .collect::<Result<_, _>>()?;
        Ok((conjunction, rules))
    }
}

/// Appends term `t` (named `name`) of variable `var` (an `input` or `output`, by `what`),
/// refusing more than `limit` terms and a name used twice; the message, for the line's error.
fn push_term<T>(
    terms: &mut Vec<T>,
    t: T,
    name: &str,
    name_of: impl Fn(&T) -> &String,
    limit: usize,
    what: &str,
    var: &str,
) -> Result<(), String> {
    if terms.len() == limit {
        return Err(format!("more than {limit} terms in {what} {var}"));
    }
    if terms.iter().any(|o| name_of(o) == name) {
        return Err(format!("term name {name:?} is used twice in {var}"));
    }
    terms.push(t);
    Ok(())
}

/// Accepts a setting `what` whose `value` is one of `allowed` and refuses any other as not
/// supported, `hint` saying what is: for settings that change nothing the model computes.
fn one_of(
    what: &str,
    value: &str,
    allowed: &[&str],
    hint: &str,
    ln: usize,
) -> Result<(), FisError> {
    if allowed.contains(&value) {
        Ok(())
    } else {
        Err(FisError::new(
            ln,
            format!("{what} '{value}' is not supported ({hint})"),
        ))
    }
}

/// The rule block's `conjunction`: `AlgebraicProduct` or `Minimum`.
fn parse_conjunction(value: &str, ln: usize) -> Result<Conjunction, FisError> {
    match value {
        "AlgebraicProduct" => Ok(Conjunction::Product),
        "Minimum" => Ok(Conjunction::Minimum),
        "none" => Err(FisError::new(
            ln,
            "conjunction: none: the rules join both inputs with 'and'".to_string(),
        )),
        _ => Err(FisError::new(
            ln,
            format!("conjunction '{value}' is not supported (AlgebraicProduct or Minimum)"),
        )),
    }
}

fn expect(value: &str, want: &str, ln: usize, otherwise: &str) -> Result<(), FisError> {
    if value == want {
        Ok(())
    } else if ["true", "false"].contains(&value) || want == "nan" {
        Err(FisError::new(ln, otherwise.to_string()))
    } else {
        Err(FisError::new(
            ln,
            format!("expected '{want}', found {value:?}"),
        ))
    }
}

fn number(tok: &str, ln: usize) -> Result<f64, FisError> {
    parse_num(tok)
        .ok_or_else(|| FisError::new(ln, format!("bad number {tok:?} ({})", super::NUMBERS)))
}

fn parse_range(value: &str, ln: usize) -> Result<[f64; 2], FisError> {
    let toks: Vec<&str> = value.split_whitespace().collect();
    if toks.len() != 2 {
        return Err(FisError::new(
            ln,
            format!("range needs two numbers, found {value:?}"),
        ));
    }
    let r = [number(toks[0], ln)?, number(toks[1], ln)?];
    check_range(r, ln)?;
    Ok(r)
}

fn check_range(r: [f64; 2], ln: usize) -> Result<(), FisError> {
    if r[0].is_finite() && r[1].is_finite() && r[0] < r[1] {
        Ok(())
    } else {
        Err(FisError::new(
            ln,
            format!("range {} {} must be finite with min < max", r[0], r[1]),
        ))
    }
}

/// Reads `n` parameters plus an optional height, which must be exactly 1.
fn params(toks: &[&str], n: usize, class: &str, ln: usize) -> Result<Vec<f64>, FisError> {
    if toks.len() < n || toks.len() > n + 1 {
        return Err(FisError::new(
            ln,
            format!("{class} needs {n} parameters, found {}", toks.len()),
        ));
    }
    let v: Vec<f64> = toks
        .iter()
        .map(|t| number(t, ln))
        .collect::<Result<_, _>>()?;
    if v.len() == n + 1 && v[n] != 1.0 {
        return Err(FisError::new(
            ln,
            format!("term height {} is not supported (1 only)", v[n]),
        ));
    }
    Ok(v)
}

fn term_head(value: &str, ln: usize) -> Result<(String, String, Vec<&str>), FisError> {
    let toks: Vec<&str> = value.split_whitespace().collect();
    if toks.len() < 2 {
        return Err(FisError::new(
            ln,
            format!("expected 'term: name Class parameters', found {value:?}"),
        ));
    }
    if !is_valid_identifier(toks[0]) {
        return Err(FisError::new(
            ln,
            format!("term name {:?} is not an identifier", toks[0]),
        ));
    }
    Ok((toks[0].into(), toks[1].into(), toks[2..].to_vec()))
}

fn parse_input_term(value: &str, ln: usize) -> Result<Term, FisError> {
    let (name, class, toks) = term_head(value, ln)?;
    let membership = match class.as_str() {
        "Triangle" => {
            let p = params(&toks, 3, &class, ln)?;
            Membership::Triangle(p[0], p[1], p[2])
        }
        "Trapezoid" => {
            let p = params(&toks, 4, &class, ln)?;
            Membership::Trapezoid(p[0], p[1], p[2], p[3])
        }
        "Gaussian" => {
            let p = params(&toks, 2, &class, ln)?;
            Membership::Gaussian {
                mean: p[0],
                sd: p[1],
            }
        }
        c if FUZZYLITE_TERMS.contains(&c) => {
            return Err(FisError::new(
                ln,
                format!("input term kind '{c}' is not supported (Triangle, Trapezoid, Gaussian)"),
            ));
        }
        c => return Err(FisError::new(ln, format!("unknown term kind '{c}'"))),
    };
    membership
        .check()
        .map_err(|m| FisError::new(ln, format!("term {name}: {m}")))?;
    Ok(Term { name, membership })
}

fn parse_output_term(value: &str, ln: usize) -> Result<OutputTerm, FisError> {
    let (name, class, toks) = term_head(value, ln)?;
    match class.as_str() {
        "Constant" => {
            if toks.len() != 1 {
                return Err(FisError::new(
                    ln,
                    format!("Constant needs 1 parameter, found {}", toks.len()),
                ));
            }
            let value = number(toks[0], ln)?;
            if !value.is_finite() {
                return Err(FisError::new(ln, format!("constant {value} is not finite")));
            }
            Ok(OutputTerm { name, value })
        }
        "Linear" => Err(FisError::new(
            ln,
            "linear consequents are not supported (zero-order Sugeno: Constant only)".to_string(),
        )),
        "Function" => Err(FisError::new(
            ln,
            "function consequents are not supported (Constant only)".to_string(),
        )),
        c if FUZZYLITE_TERMS.contains(&c) => Err(FisError::new(
            ln,
            format!(
                "output term kind '{c}' is not supported: a Mamdani or Tsukamoto output? (Constant only)"
            ),
        )),
        c => Err(FisError::new(ln, format!("unknown term kind '{c}'"))),
    }
}

fn parse_defuzzifier(value: &str, ln: usize) -> Result<Defuzzifier, FisError> {
    let toks: Vec<&str> = value.split_whitespace().collect();
    let d = match toks.first().copied() {
        Some("WeightedAverage") => Defuzzifier::WeightedAverage,
        Some("WeightedSum") => Defuzzifier::WeightedSum,
        Some(other) => {
            return Err(FisError::new(
                ln,
                format!(
                    "defuzzifier '{other}' is not supported (WeightedAverage or WeightedSum; a Mamdani system?)"
                ),
            ));
        }
        None => return Err(FisError::new(ln, "empty defuzzifier".to_string())),
    };
    match toks.get(1).copied() {
        None | Some("TakagiSugeno") | Some("Automatic") if toks.len() <= 2 => Ok(d),
        Some("Tsukamoto") => Err(FisError::new(
            ln,
            "Tsukamoto defuzzification is not supported".to_string(),
        )),
        _ => Err(FisError::new(ln, format!("bad defuzzifier {value:?}"))),
    }
}

/// `if A is X and B is Y then Z is W [with 1]`, inputs in either order.
fn parse_rule(
    text: &str,
    ln: usize,
    inputs: &[InputVariable; 2],
    output: &OutputVariable,
) -> Result<Rule, FisError> {
    let e = |m: String| FisError::new(ln, m);
    if text.contains('(') || text.contains(')') {
        return Err(e("parentheses in rules are not supported".into()));
    }
    let toks: Vec<&str> = text.split_whitespace().collect();
    if toks.contains(&"or") {
        return Err(e("OR rules are not supported (AND only)".into()));
    }
    if toks.first() != Some(&"if") {
        return Err(e(format!("a rule must start with 'if': {text:?}")));
    }
    let thens: Vec<usize> = (0..toks.len()).filter(|&i| toks[i] == "then").collect();
    if thens.len() != 1 {
        return Err(e(format!("a rule needs one 'then': {text:?}")));
    }
    let then = thens[0];
    let antecedent = &toks[1..then];
    let mut consequent = &toks[then + 1..];
    // Weight.
    if let Some(w) = consequent.iter().position(|&t| t == "with") {
        if w + 2 != consequent.len() {
            return Err(e(format!("expected 'with <weight>' at the end: {text:?}")));
        }
        let weight = number(consequent[w + 1], ln)?;
        if weight != 1.0 {
            return Err(e(format!("rule weight {weight} is not supported (1 only)")));
        }
        consequent = &consequent[..w];
    }
    let props: Vec<&[&str]> = antecedent.split(|&t| t == "and").collect();
    if props.len() != 2 {
        return Err(e(format!(
            "a rule must name one term of each of the two inputs, joined by 'and': {text:?}"
        )));
    }
    let mut idx: [Option<usize>; 2] = [None, None];
    for p in props {
        let (var, term) = proposition(p, text, ln)?;
        let Some(k) = inputs.iter().position(|v| v.name == var) else {
            if var == output.name {
                return Err(e(format!("output {var} in a rule's antecedent")));
            }
            return Err(e(format!("unknown input variable '{var}'")));
        };
        if idx[k].is_some() {
            return Err(e(format!("input {var} appears twice in one rule")));
        }
        let Some(t) = inputs[k].terms.iter().position(|x| x.name == term) else {
            return Err(e(format!("input {var} has no term '{term}'")));
        };
        idx[k] = Some(t);
    }
    if consequent.contains(&"and") {
        return Err(e("more than one consequent is not supported".into()));
    }
    let (var, term) = proposition(consequent, text, ln)?;
    if var != output.name {
        return Err(e(format!(
            "the consequent must be the output {}, found '{var}'",
            output.name
        )));
    }
    let Some(out) = output.terms.iter().position(|x| x.name == term) else {
        return Err(e(format!("output {var} has no term '{term}'")));
    };
    Ok(Rule {
        inputs: [idx[0].expect("both set"), idx[1].expect("both set")],
        output: out,
    })
}

/// `var is term`; hedges between `is` and the term are refused by name.
fn proposition<'a>(p: &[&'a str], text: &str, ln: usize) -> Result<(&'a str, &'a str), FisError> {
    if p.len() > 3
        && p[1] == "is"
        && let Some(h) = p[2..p.len() - 1].iter().find(|t| HEDGES.contains(t))
    {
        return Err(FisError::new(ln, format!("hedge '{h}' is not supported")));
    }
    if p.len() == 3 && p[1] == "is" {
        if HEDGES.contains(&p[2]) {
            return Err(FisError::new(
                ln,
                format!("hedge '{}' without a term is not supported", p[2]),
            ));
        }
        return Ok((p[0], p[2]));
    }
    Err(FisError::new(
        ln,
        format!("expected 'variable is term' in rule {text:?}"),
    ))
}

//! MATLAB's `.fis` text format (Fuzzy Logic Toolbox `writefis`/`readfis`), as MATLAB and
//! fuzzylite 6.0's `FisImporter` read it: sections `[System]`, `[Input1]`, `[Input2]`,
//! `[Output1]`, `[Rules]` of `Key=Value` lines, strings in single quotes, MFs as
//! `MFk='name':'type',[params]`, rules as `i1 i2, o (weight) : connector`.
//!
//! Comments: MATLAB's `readfis` skips lines with `%` in the first column; fuzzylite's importer
//! skips lines starting with `%` and cuts `#` and `//` anywhere. So comments are written as `% `
//! lines at the top, and read back (and skipped) when they start with `%` or `#`.
//!
//! The parser reads the text line by line into a draft of each section, then checks the sections
//! against each other (counts, names, the rules' MF indices) once the whole text is read.

use std::fmt::Write as _;

use super::{
    Conjunction, Defuzzifier, FisError, InputVariable, Membership, OutputTerm, OutputVariable,
    Rule, SugenoSystem, Term, is_valid_identifier, is_valid_system_name, numbers, parse_num,
};

/// Writes `sys` as MATLAB writes a Sugeno system (`writefis`, Version 2.0).
pub(super) fn write(sys: &SugenoSystem, comments: &[String]) -> String {
    let mut s = String::new();
    for line in super::comment_lines(comments) {
        if line.is_empty() {
            s.push_str("%\n");
        } else {
            let _ = writeln!(s, "% {line}");
        }
    }
    write_system(&mut s, sys);
    for (i, v) in sys.inputs.iter().enumerate() {
        write_input(&mut s, i, v);
    }
    write_output(&mut s, &sys.output);
    s.push_str("\n[Rules]\n");
    for r in &sys.rules {
        let _ = writeln!(
            s,
            "{} {}, {} (1) : 1",
            r.inputs[0] + 1,
            r.inputs[1] + 1,
            r.output + 1
        );
    }
    s
}

/// The `[System]` section.
fn write_system(s: &mut String, sys: &SugenoSystem) {
    s.push_str("[System]\n");
    let _ = writeln!(s, "Name='{}'", sys.name);
    s.push_str("Type='sugeno'\n");
    s.push_str("Version=2.0\n");
    s.push_str("NumInputs=2\n");
    s.push_str("NumOutputs=1\n");
    let _ = writeln!(s, "NumRules={}", sys.rules.len());
    let and = match sys.conjunction {
        Conjunction::Product => "prod",
        Conjunction::Minimum => "min",
    };
    let _ = writeln!(s, "AndMethod='{and}'");
    s.push_str("OrMethod='probor'\n");
    s.push_str("ImpMethod='prod'\n");
    s.push_str("AggMethod='sum'\n");
    let defuzz = match sys.defuzzifier {
        Defuzzifier::WeightedAverage => "wtaver",
        Defuzzifier::WeightedSum => "wtsum",
    };
    let _ = writeln!(s, "DefuzzMethod='{defuzz}'");
}

/// The `[Input<i + 1>]` section.
fn write_input(s: &mut String, i: usize, v: &InputVariable) {
    let _ = writeln!(s, "\n[Input{}]", i + 1);
    let _ = writeln!(s, "Name='{}'", v.name);
    let _ = writeln!(s, "Range=[{}]", numbers(&v.range));
    let _ = writeln!(s, "NumMFs={}", v.terms.len());
    for (k, t) in v.terms.iter().enumerate() {
        let (kind, params) = match t.membership {
            Membership::Triangle(a, b, c) => ("trimf", numbers(&[a, b, c])),
            Membership::Trapezoid(a, b, c, d) => ("trapmf", numbers(&[a, b, c, d])),
            // MATLAB's gaussmf takes [sigma c].
            Membership::Gaussian { mean, sd } => ("gaussmf", numbers(&[sd, mean])),
        };
        let _ = writeln!(s, "MF{}='{}':'{kind}',[{params}]", k + 1, t.name);
    }
}

/// The `[Output1]` section.
fn write_output(s: &mut String, o: &OutputVariable) {
    s.push_str("\n[Output1]\n");
    let _ = writeln!(s, "Name='{}'", o.name);
    let _ = writeln!(s, "Range=[{}]", numbers(&o.range));
    let _ = writeln!(s, "NumMFs={}", o.terms.len());
    for (k, t) in o.terms.iter().enumerate() {
        let _ = writeln!(
            s,
            "MF{}='{}':'constant',[{}]",
            k + 1,
            t.name,
            numbers(&[t.value])
        );
    }
}

/// Parses MATLAB `.fis` text into a [`SugenoSystem`], refusing (with the 1-based line) what the
/// model cannot represent exactly: `Type` other than `'sugeno'`, other than two inputs and one
/// output, `linear` (or other non-`constant`) outputs, MF types other than `trimf`, `trapmf`,
/// `gaussmf`, OR rules (connector 2), hedges (fractional indices), NOT (negative indices),
/// inputs left out of a rule (index 0), weights other than 1, methods other than
/// `prod`/`min` AND and `wtaver`/`wtsum`, bad numbers, unknown keys, counts that disagree
/// (`NumMFs`, `NumRules`, `NumInputs`, `NumOutputs`) and missing sections or keys.
pub fn parse_fis(text: &str) -> Result<SugenoSystem, FisError> {
    super::check_text(text)?;
    let mut parser = FisParser::default();
    let mut last_line = 1;
    for (i, raw) in text.lines().enumerate() {
        last_line = i + 1;
        parser.read_line(raw, last_line)?;
    }
    parser.finish(last_line)
}

/// A section of the file, named by its header line.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Section {
    System,
    /// `[Input1]` (0) or `[Input2]` (1).
    Input(usize),
    Output,
    Rules,
}

impl Section {
    /// The section that header `line` (`[...]`, at line `ln`) opens, refusing other `[Input…]`
    /// and `[Output…]` sections (more variables than the model has) and unknown sections.
    fn from_header(line: &str, ln: usize) -> Result<Section, FisError> {
        let e = |m: String| FisError::new(ln, m);
        match line {
            "[System]" => Ok(Section::System),
            "[Input1]" => Ok(Section::Input(0)),
            "[Input2]" => Ok(Section::Input(1)),
            "[Output1]" => Ok(Section::Output),
            "[Rules]" => Ok(Section::Rules),
            l if l.starts_with("[Input") => Err(e(format!(
                "section {l}: only two-input systems are supported"
            ))),
            l if l.starts_with("[Output") => Err(e(format!(
                "section {l}: only one-output systems are supported"
            ))),
            l => Err(e(format!("unknown section {l}"))),
        }
    }
}

/// What [`parse_fis`] has read so far: the sections as drafts, the rules (their MF indices not
/// yet checked against the variables) and the section that the next line belongs to.
#[derive(Default)]
struct FisParser {
    system: Option<SystemDraft>,
    /// `[Input1]`, `[Input2]`, `[Output1]`.
    vars: [Option<FisVarDraft>; 3],
    /// The line of the `[Rules]` header.
    rules_header: Option<usize>,
    /// Each rule with its line.
    rules: Vec<(usize, Rule)>,
    section: Option<Section>,
}

impl FisParser {
    /// Reads line `ln` (1-based): blank lines and comments (`%` or `#` first) are skipped, a
    /// `[Section]` header opens that section, and any other line belongs to the open section.
    fn read_line(&mut self, raw: &str, ln: usize) -> Result<(), FisError> {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('%') || line.starts_with('#') {
            return Ok(());
        }
        if line.starts_with('[') {
            self.open_section(line, ln)
        } else {
            self.read_section_line(line, ln)
        }
    }

    /// Opens the section whose header is `line`, refusing one given twice.
    fn open_section(&mut self, line: &str, ln: usize) -> Result<(), FisError> {
        let section = Section::from_header(line, ln)?;
        let opened = match section {
            Section::System => fill_empty(&mut self.system, SystemDraft::new(ln)),
            Section::Input(k) => fill_empty(&mut self.vars[k], FisVarDraft::new(ln)),
            Section::Output => fill_empty(&mut self.vars[2], FisVarDraft::new(ln)),
            Section::Rules => fill_empty(&mut self.rules_header, ln),
        };
        if !opened {
            return Err(FisError::new(ln, format!("section {line} given twice")));
        }
        self.section = Some(section);
        Ok(())
    }

    /// Reads a line of the open section: a rule in `[Rules]`, a `Key=Value` in the others.
    fn read_section_line(&mut self, line: &str, ln: usize) -> Result<(), FisError> {
        match self.section {
            None => Err(FisError::new(
                ln,
                format!("{line:?} does not belong to any section"),
            )),
            Some(Section::Rules) => self.read_rule(line, ln),
            Some(Section::System) => {
                let s = self.system.as_mut().expect("in [System]");
                let (key, value) = key_value(line, ln)?;
                s.read_key(key, value, ln)
            }
            Some(Section::Input(k)) => {
                let v = self.vars[k].as_mut().expect("in [InputN]");
                let (key, value) = key_value(line, ln)?;
                v.read_key(key, value, ln, false)
            }
            Some(Section::Output) => {
                let v = self.vars[2].as_mut().expect("in [Output1]");
                let (key, value) = key_value(line, ln)?;
                v.read_key(key, value, ln, true)
            }
        }
    }

    /// A line of `[Rules]`: one more rule, up to [`super::MAX_RULES`].
    fn read_rule(&mut self, line: &str, ln: usize) -> Result<(), FisError> {
        if self.rules.len() == super::MAX_RULES {
            return Err(FisError::new(
                ln,
                format!("more than {} rules", super::MAX_RULES),
            ));
        }
        self.rules.push((ln, parse_rule_line(line, ln)?));
        Ok(())
    }

    /// At the end of the text (line `last_line`): checks that every section was given, complete
    /// and consistent with the others, and builds the system.
    fn finish(self, last_line: usize) -> Result<SugenoSystem, FisError> {
        let end = |m: &str| FisError::new(last_line, m.to_string());
        let system = self.system.ok_or_else(|| end("missing section [System]"))?;
        let [in1, in2, out1] = self.vars;
        let in1 = in1.ok_or_else(|| end("missing section [Input1]"))?;
        let in2 = in2.ok_or_else(|| end("missing section [Input2]"))?;
        let out1 = out1.ok_or_else(|| end("missing section [Output1]"))?;
        let rules_header = self
            .rules_header
            .ok_or_else(|| end("missing section [Rules]"))?;

        let system = system.finish(self.rules.len())?;
        let a = in1.into_input()?;
        let b = in2.into_input()?;
        if a.name == b.name {
            return Err(FisError::new(
                rules_header.min(last_line),
                format!("both inputs are named {:?}", a.name),
            ));
        }
        let output_header = out1.header;
        let output = out1.into_output()?;
        if output.name == a.name || output.name == b.name {
            return Err(FisError::new(
                output_header,
                format!("the output has an input's name {:?}", output.name),
            ));
        }
        let input_mfs = [a.terms.len(), b.terms.len()];
        let rules = check_rule_indices(self.rules, input_mfs, output.terms.len())?;
        let (conjunction, defuzzifier) = (system.conjunction, system.defuzzifier);
        SugenoSystem::new(system.name, [a, b], output, rules, conjunction, defuzzifier)
            .map_err(|e| FisError::new(system.header, e.message))
    }
}

/// Puts `value` in `slot` if it is empty and says whether it was; a full `slot` is left as is.
fn fill_empty<T>(slot: &mut Option<T>, value: T) -> bool {
    if slot.is_some() {
        return false;
    }
    *slot = Some(value);
    true
}

/// The `[System]` section as read so far, each count with the line that gave it.
#[derive(Default)]
struct SystemDraft {
    header: usize,
    name: Option<String>,
    sugeno: bool,
    num_inputs: Option<(usize, usize)>,
    num_outputs: Option<(usize, usize)>,
    num_rules: Option<(usize, usize)>,
    and: Option<Conjunction>,
    defuzz: Option<Defuzzifier>,
}

/// What a complete `[System]` section says.
struct System {
    /// The line of the section's header.
    header: usize,
    name: String,
    conjunction: Conjunction,
    defuzzifier: Defuzzifier,
}

impl SystemDraft {
    /// An empty section, its header at line `header`.
    fn new(header: usize) -> SystemDraft {
        SystemDraft {
            header,
            ..Default::default()
        }
    }

    /// Reads a `Key=Value` line of the section.
    fn read_key(&mut self, key: &str, value: &str, ln: usize) -> Result<(), FisError> {
        let dup = |set: bool| {
            if set {
                Err(FisError::new(ln, format!("{key} given twice")))
            } else {
                Ok(())
            }
        };
        match key {
            "Name" => {
                dup(self.name.is_some())?;
                self.name = Some(system_name(value, ln)?);
            }
            "Type" => {
                dup(self.sugeno)?;
                check_sugeno(value, ln)?;
                self.sugeno = true;
            }
            "Version" => {}
            "NumInputs" => {
                dup(self.num_inputs.is_some())?;
                self.num_inputs = Some((count(value, ln)?, ln));
            }
            "NumOutputs" => {
                dup(self.num_outputs.is_some())?;
                self.num_outputs = Some((count(value, ln)?, ln));
            }
            "NumRules" => {
                dup(self.num_rules.is_some())?;
                self.num_rules = Some((count(value, ln)?, ln));
            }
            "AndMethod" => {
                dup(self.and.is_some())?;
                self.and = Some(and_method(value, ln)?);
            }
            // Unused: no OR rules are accepted.
            "OrMethod" => ignored_method(key, value, &["max", "probor"], "max or probor", ln)?,
            // Constant consequents take the rule's degree whatever the implication (MATLAB sets
            // prod for sugeno systems anyway).
            "ImpMethod" => ignored_method(key, value, &["prod", "min"], "prod or min", ln)?,
            // MATLAB's readfis sets sum for sugeno systems; fuzzylite 6.0's weighted
            // defuzzifiers ignore it. 'max' is what fuzzylite's own exporter writes.
            "AggMethod" => ignored_method(key, value, &["sum", "max"], "sum", ln)?,
            "DefuzzMethod" => {
                dup(self.defuzz.is_some())?;
                self.defuzz = Some(defuzz_method(value, ln)?);
            }
            _ => {
                return Err(FisError::new(
                    ln,
                    format!("unknown key '{key}' in [System]"),
                ));
            }
        }
        Ok(())
    }

    /// The section's settings, refusing (at the header) a section without a name, a type, the
    /// variables' counts or the methods, and (at the count) other than two inputs and one
    /// output, or a `NumRules` other than `rule_count`, the rules that `[Rules]` holds.
    fn finish(self, rule_count: usize) -> Result<System, FisError> {
        let h = self.header;
        let name = self
            .name
            .ok_or_else(|| FisError::new(h, "[System] has no Name".to_string()))?;
        if !self.sugeno {
            return Err(FisError::new(
                h,
                "[System] has no Type (MATLAB then assumes mamdani)".to_string(),
            ));
        }
        let Some((ni, nl)) = self.num_inputs else {
            return Err(FisError::new(h, "[System] has no NumInputs".to_string()));
        };
        if ni != 2 {
            return Err(FisError::new(
                nl,
                format!("NumInputs={ni}: only two-input systems are supported"),
            ));
        }
        let Some((no, ol)) = self.num_outputs else {
            return Err(FisError::new(h, "[System] has no NumOutputs".to_string()));
        };
        if no != 1 {
            return Err(FisError::new(
                ol,
                format!("NumOutputs={no}: only one-output systems are supported"),
            ));
        }
        if let Some((nr, rl)) = self.num_rules
            && nr != rule_count
        {
            return Err(FisError::new(
                rl,
                format!("NumRules={nr} but [Rules] has {rule_count} rules"),
            ));
        }
        let conjunction = self.and.ok_or_else(|| {
            FisError::new(
                h,
                "[System] has no AndMethod (MATLAB's default min is not assumed)".to_string(),
            )
        })?;
        let defuzzifier = self
            .defuzz
            .ok_or_else(|| FisError::new(h, "[System] has no DefuzzMethod".to_string()))?;
        Ok(System {
            header: h,
            name,
            conjunction,
            defuzzifier,
        })
    }
}

/// `Name='...'` of `[System]`.
fn system_name(value: &str, ln: usize) -> Result<String, FisError> {
    let n = string(value, ln)?;
    if !is_valid_system_name(n) {
        return Err(FisError::new(
            ln,
            format!("system name {n:?}: use 1 to 200 of A-Z a-z 0-9 space _ . , : ; ( ) + -"),
        ));
    }
    Ok(n.to_string())
}

/// `Type='sugeno'`, the only type accepted.
fn check_sugeno(value: &str, ln: usize) -> Result<(), FisError> {
    match string(value, ln)? {
        "sugeno" => Ok(()),
        "mamdani" => Err(FisError::new(
            ln,
            "Mamdani systems are not supported (sugeno only)".to_string(),
        )),
        t => Err(FisError::new(
            ln,
            format!("Type '{t}' is not supported (sugeno only)"),
        )),
    }
}

/// `AndMethod='prod'` or `'min'`.
fn and_method(value: &str, ln: usize) -> Result<Conjunction, FisError> {
    match string(value, ln)? {
        "prod" => Ok(Conjunction::Product),
        "min" => Ok(Conjunction::Minimum),
        m => Err(FisError::new(
            ln,
            format!("AndMethod '{m}' is not supported (prod or min)"),
        )),
    }
}

/// `DefuzzMethod='wtaver'` or `'wtsum'`.
fn defuzz_method(value: &str, ln: usize) -> Result<Defuzzifier, FisError> {
    match string(value, ln)? {
        "wtaver" => Ok(Defuzzifier::WeightedAverage),
        "wtsum" => Ok(Defuzzifier::WeightedSum),
        m => Err(FisError::new(
            ln,
            format!("DefuzzMethod '{m}' is not supported (wtaver or wtsum)"),
        )),
    }
}

/// A method `key` that changes nothing the model computes: accepts the quoted `value` if it is
/// one of `allowed` and refuses any other as not supported, `hint` saying what is.
fn ignored_method(
    key: &str,
    value: &str,
    allowed: &[&str],
    hint: &str,
    ln: usize,
) -> Result<(), FisError> {
    let m = string(value, ln)?;
    if allowed.contains(&m) {
        Ok(())
    } else {
        Err(FisError::new(
            ln,
            format!("{key} '{m}' is not supported ({hint})"),
        ))
    }
}

/// A variable's section (`[Input1]`, `[Input2]` or `[Output1]`) as read so far.
#[derive(Default)]
struct FisVarDraft {
    header: usize,
    name: Option<String>,
    range: Option<[f64; 2]>,
    num_mfs: Option<(usize, usize)>, // (value, line)
    mfs: Vec<MfDraft>,
}

/// An `MFk='name':'type',[params]` line as read, its type and parameters not yet checked.
struct MfDraft {
    line: usize,
    name: String,
    kind: String,
    params: Vec<f64>,
}

impl FisVarDraft {
    /// An empty section, its header at line `header`.
    fn new(header: usize) -> FisVarDraft {
        FisVarDraft {
            header,
            ..Default::default()
        }
    }

    /// Reads a `Key=Value` line of the section; `is_output` for `[Output1]` (only the message
    /// for an unknown key differs).
    fn read_key(
        &mut self,
        key: &str,
        value: &str,
        ln: usize,
        is_output: bool,
    ) -> Result<(), FisError> {
        let e = |m: String| FisError::new(ln, m);
        match key {
            "Name" => {
                if self.name.is_some() {
                    return Err(e("Name given twice".into()));
                }
                let n = string(value, ln)?;
                if !is_valid_identifier(n) {
                    return Err(e(format!(
                        "variable name {n:?} is not an identifier ([A-Za-z_][A-Za-z0-9_]*, not a keyword)"
                    )));
                }
                self.name = Some(n.to_string());
            }
            "Range" => {
                if self.range.is_some() {
                    return Err(e("Range given twice".into()));
                }
                let p = array(value, ln)?;
                if p.len() != 2 {
                    return Err(e(format!("Range needs two numbers, found {value:?}")));
                }
                if !(p[0].is_finite() && p[1].is_finite() && p[0] < p[1]) {
                    return Err(e(format!(
                        "Range {} {} must be finite with min < max",
                        p[0], p[1]
                    )));
                }
                self.range = Some([p[0], p[1]]);
            }
            "NumMFs" => {
                if self.num_mfs.is_some() {
                    return Err(e("NumMFs given twice".into()));
                }
                self.num_mfs = Some((count(value, ln)?, ln));
            }
            k if k.starts_with("MF") => {
                let want = self.mfs.len() + 1;
                if k[2..].parse::<usize>().ok() != Some(want) {
                    return Err(e(format!("expected MF{want}, found {k}")));
                }
                let (name, kind, params) = mf(value, ln)?;
                if !is_valid_identifier(&name) {
                    return Err(e(format!("MF name {name:?} is not an identifier")));
                }
                self.mfs.push(MfDraft {
                    line: ln,
                    name,
                    kind,
                    params,
                });
            }
            _ => {
                let sect = if is_output { "[Output1]" } else { "[InputN]" };
                return Err(e(format!("unknown key '{key}' in {sect}")));
            }
        }
        Ok(())
    }

    /// The variable's name and range, refusing (at the header) a section without a name, a
    /// range or `NumMFs`, and (at `NumMFs`) a count other than the MFs given, or none.
    fn name_and_range(&self) -> Result<(String, [f64; 2]), FisError> {
        let h = self.header;
        let name = self
            .name
            .clone()
            .ok_or_else(|| FisError::new(h, "section has no Name".to_string()))?;
        let range = self
            .range
            .ok_or_else(|| FisError::new(h, format!("{name}: no Range")))?;
        let Some((n, nl)) = self.num_mfs else {
            return Err(FisError::new(h, format!("{name}: no NumMFs")));
        };
        if n != self.mfs.len() {
            return Err(FisError::new(
                nl,
                format!("NumMFs={n} but {} MFs follow", self.mfs.len()),
            ));
        }
        if n == 0 {
            return Err(FisError::new(nl, format!("{name}: no MFs")));
        }
        Ok((name, range))
    }

    /// The section as an input, each MF refused (at its line) if its type or parameters are not
    /// a membership function of the model, or if its name is taken, or past
    /// [`super::MAX_INPUT_TERMS`].
    fn into_input(self) -> Result<InputVariable, FisError> {
        let (name, range) = self.name_and_range()?;
        let mut terms: Vec<Term> = Vec::with_capacity(self.mfs.len());
        for mf in self.mfs {
            let e = |m: String| FisError::new(mf.line, m);
            let membership = input_membership(&mf.kind, &mf.params, mf.line)?;
            membership
                .check()
                .map_err(|m| e(format!("MF {}: {m}", mf.name)))?;
            if terms.iter().any(|t| t.name == mf.name) {
                return Err(e(format!("MF name {:?} is used twice", mf.name)));
            }
            if terms.len() == super::MAX_INPUT_TERMS {
                return Err(e(format!(
                    "more than {} MFs in one input",
                    super::MAX_INPUT_TERMS
                )));
            }
            terms.push(Term {
                name: mf.name,
                membership,
            });
        }
        Ok(InputVariable { name, range, terms })
    }

    /// The section as the output, each MF refused (at its line) if it is not a finite constant,
    /// or if its name is taken, or past [`super::MAX_OUTPUT_TERMS`].
    fn into_output(self) -> Result<OutputVariable, FisError> {
        let (name, range) = self.name_and_range()?;
        let mut terms: Vec<OutputTerm> = Vec::with_capacity(self.mfs.len());
        for mf in self.mfs {
            let e = |m: String| FisError::new(mf.line, m);
            let value = output_constant(&mf.kind, &mf.params, mf.line)?;
            if terms.iter().any(|t| t.name == mf.name) {
                return Err(e(format!("MF name {:?} is used twice", mf.name)));
            }
            if terms.len() == super::MAX_OUTPUT_TERMS {
                return Err(e(format!(
                    "more than {} MFs in the output",
                    super::MAX_OUTPUT_TERMS
                )));
            }
            terms.push(OutputTerm {
                name: mf.name,
                value,
            });
        }
        Ok(OutputVariable { name, range, terms })
    }
}

/// The membership function of an input MF (at line `ln`) of type `kind` with parameters `p`:
/// `trimf` `[a b c]`, `trapmf` `[a b c d]` or `gaussmf` `[sigma c]`; its shape not yet checked.
fn input_membership(kind: &str, p: &[f64], ln: usize) -> Result<Membership, FisError> {
    let want = |n: usize| {
        if p.len() == n {
            Ok(())
        } else {
            Err(FisError::new(
                ln,
                format!("{kind} needs {n} parameters, found {}", p.len()),
            ))
        }
    };
    match kind {
        "trimf" => {
            want(3)?;
            Ok(Membership::Triangle(p[0], p[1], p[2]))
        }
        "trapmf" => {
            want(4)?;
            Ok(Membership::Trapezoid(p[0], p[1], p[2], p[3]))
        }
        "gaussmf" => {
            want(2)?;
            Ok(Membership::Gaussian {
                mean: p[1],
                sd: p[0],
            })
        }
        k => Err(FisError::new(
            ln,
            format!("input MF type '{k}' is not supported (trimf, trapmf, gaussmf)"),
        )),
    }
}

/// The value of an output MF (at line `ln`) of type `kind` with parameters `p`: `constant`
/// `[value]`, finite.
fn output_constant(kind: &str, p: &[f64], ln: usize) -> Result<f64, FisError> {
    let e = |m: String| FisError::new(ln, m);
    match kind {
        "constant" => {}
        "linear" => {
            return Err(e(
                "linear consequents are not supported (zero-order Sugeno: constant only)"
                    .to_string(),
            ));
        }
        k => {
            return Err(e(format!(
                "output MF type '{k}' is not supported (constant only)"
            )));
        }
    }
    if p.len() != 1 {
        return Err(e(format!("constant needs 1 parameter, found {}", p.len())));
    }
    if !p[0].is_finite() {
        return Err(e(format!("constant {} is not finite", p[0])));
    }
    Ok(p[0])
}

/// The rules (each with its line), refusing one that names an MF its variable does not have:
/// the inputs have `input_mfs` MFs, the output `output_mfs`.
fn check_rule_indices(
    rules: Vec<(usize, Rule)>,
    input_mfs: [usize; 2],
    output_mfs: usize,
) -> Result<Vec<Rule>, FisError> {
    let mut checked = Vec::with_capacity(rules.len());
    for (ln, r) in rules {
        for k in 0..2 {
            if r.inputs[k] >= input_mfs[k] {
                return Err(FisError::new(
                    ln,
                    format!("input {} has no MF {}", k + 1, r.inputs[k] + 1),
                ));
            }
        }
        if r.output >= output_mfs {
            return Err(FisError::new(
                ln,
                format!("the output has no MF {}", r.output + 1),
            ));
        }
        checked.push(r);
    }
    Ok(checked)
}

/// A `Key=Value` line, both sides trimmed.
fn key_value(line: &str, ln: usize) -> Result<(&str, &str), FisError> {
    let Some((k, v)) = line.split_once('=') else {
        return Err(FisError::new(
            ln,
            format!("expected Key=Value, found {line:?}"),
        ));
    };
    Ok((k.trim(), v.trim()))
}

/// A quoted string `'...'` (quotes optional, as fuzzylite reads it).
fn string(v: &str, ln: usize) -> Result<&str, FisError> {
    let quoted = v.len() >= 2 && v.starts_with('\'') && v.ends_with('\'');
    let s = if quoted { &v[1..v.len() - 1] } else { v };
    if s.contains('\'') {
        return Err(FisError::new(ln, format!("bad string {v:?}")));
    }
    Ok(s)
}

/// A count: a non-negative integer.
fn count(v: &str, ln: usize) -> Result<usize, FisError> {
    v.parse::<usize>()
        .map_err(|_| FisError::new(ln, format!("bad count {v:?}")))
}

/// `[a b c]`: numbers separated by spaces.
fn array(v: &str, ln: usize) -> Result<Vec<f64>, FisError> {
    let inner = v
        .strip_prefix('[')
        .and_then(|s| s.strip_suffix(']'))
        .ok_or_else(|| FisError::new(ln, format!("expected [numbers], found {v:?}")))?;
    inner
        .split_whitespace()
        .map(|t| {
            parse_num(t)
                .ok_or_else(|| FisError::new(ln, format!("bad number {t:?} ({})", super::NUMBERS)))
        })
        .collect()
}

/// `'name':'type',[params]`.
fn mf(v: &str, ln: usize) -> Result<(String, String, Vec<f64>), FisError> {
    let bad = || FisError::new(ln, format!("expected 'name':'type',[params], found {v:?}"));
    let (name, rest) = v.split_once(':').ok_or_else(bad)?;
    let (kind, params) = rest.split_once(',').ok_or_else(bad)?;
    let name = string(name.trim(), ln)?.to_string();
    let kind = string(kind.trim(), ln)?.to_string();
    Ok((name, kind, array(params.trim(), ln)?))
}

/// `i1 i2, o (w) : c` with 1-based indices.
fn parse_rule_line(line: &str, ln: usize) -> Result<Rule, FisError> {
    let e = |m: String| FisError::new(ln, m);
    let bad = || {
        e(format!(
            "expected a rule 'i1 i2, o (w) : c', found {line:?}"
        ))
    };
    let (ante, rest) = line.split_once(',').ok_or_else(bad)?;
    let (cons, conn) = rest.split_once(':').ok_or_else(bad)?;
    match conn.trim() {
        "1" => {}
        "2" => {
            return Err(e(
                "OR rules (connector 2) are not supported (AND only)".into()
            ));
        }
        c => return Err(e(format!("bad rule connector {c:?} (1 = AND)"))),
    }
    let ins: Vec<&str> = ante.split_whitespace().collect();
    if ins.len() != 2 {
        return Err(e(format!(
            "a rule needs 2 input indices, found {}",
            ins.len()
        )));
    }
    let (outs, weight) = match cons.find('(') {
        Some(p) => (&cons[..p], &cons[p..]),
        None => return Err(bad()),
    };
    let w = weight
        .trim()
        .strip_prefix('(')
        .and_then(|s| s.strip_suffix(')'))
        .ok_or_else(bad)?
        .trim();
    let w = parse_num(w).ok_or_else(|| e(format!("bad rule weight {w:?}")))?;
    if w != 1.0 {
        return Err(e(format!("rule weight {w} is not supported (1 only)")));
    }
    let outs: Vec<&str> = outs.split_whitespace().collect();
    if outs.len() != 1 {
        return Err(e(format!(
            "a rule needs 1 output index, found {}",
            outs.len()
        )));
    }
    let mut idx = [0usize; 3];
    for (k, tok) in ins.iter().chain(outs.iter()).enumerate() {
        let what = if k < 2 { "input" } else { "output" };
        let v = parse_num(tok).ok_or_else(|| e(format!("bad MF index {tok:?}")))?;
        if v < 0.0 {
            return Err(e(format!(
                "negative {what} index {tok} (NOT) is not supported"
            )));
        }
        if v.fract() != 0.0 {
            return Err(e(format!(
                "fractional {what} index {tok} (a hedge) is not supported"
            )));
        }
        if v == 0.0 {
            return Err(e(format!(
                "{what} index 0 (the variable left out of the rule) is not supported"
            )));
        }
        if v > super::MAX_OUTPUT_TERMS as f64 {
            return Err(e(format!("{what} index {tok} is out of range")));
        }
        idx[k] = v as usize - 1;
    }
    Ok(Rule {
        inputs: [idx[0], idx[1]],
        output: idx[2],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn section_headers_name_the_five_sections_and_refuse_others_with_their_line() {
        let ok = |h| Section::from_header(h, 3).unwrap();
        assert_eq!(ok("[System]"), Section::System);
        assert_eq!(ok("[Input1]"), Section::Input(0));
        assert_eq!(ok("[Input2]"), Section::Input(1));
        assert_eq!(ok("[Output1]"), Section::Output);
        assert_eq!(ok("[Rules]"), Section::Rules);
        let refused = |h| Section::from_header(h, 3).unwrap_err();
        let e = refused("[Input3]");
        assert_eq!(e.line, 3);
        assert_eq!(
            e.message,
            "section [Input3]: only two-input systems are supported"
        );
        assert_eq!(
            refused("[Output2]").message,
            "section [Output2]: only one-output systems are supported"
        );
        assert_eq!(refused("[system]").message, "unknown section [system]");
    }
}

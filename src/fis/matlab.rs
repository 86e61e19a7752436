//! MATLAB's `.fis` text format (Fuzzy Logic Toolbox `writefis`/`readfis`), as MATLAB and
//! fuzzylite 6.0's `FisImporter` read it: sections `[System]`, `[Input1]`, `[Input2]`,
//! `[Output1]`, `[Rules]` of `Key=Value` lines, strings in single quotes, MFs as
//! `MFk='name':'type',[params]`, rules as `i1 i2, o (weight) : connector`.
//!
//! Comments: MATLAB's `readfis` skips lines with `%` in the first column; fuzzylite's importer
//! skips lines starting with `%` and cuts `#` and `//` anywhere. So comments are written as `% `
//! lines at the top, and read back (and skipped) when they start with `%` or `#`.

use std::fmt::Write as _;

use super::{
    Conjunction, Defuzzifier, FisError, InputVariable, Membership, OutputTerm, OutputVariable,
    Rule, SugenoSystem, Term, is_valid_identifier, is_valid_system_name, num, parse_num,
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
    for (i, v) in sys.inputs.iter().enumerate() {
        let _ = writeln!(s, "\n[Input{}]", i + 1);
        let _ = writeln!(s, "Name='{}'", v.name);
        let _ = writeln!(s, "Range=[{} {}]", num(v.range[0]), num(v.range[1]));
        let _ = writeln!(s, "NumMFs={}", v.terms.len());
        for (k, t) in v.terms.iter().enumerate() {
            let (kind, params) = match t.membership {
                Membership::Triangle(a, b, c) => {
                    ("trimf", format!("{} {} {}", num(a), num(b), num(c)))
                }
                Membership::Trapezoid(a, b, c, d) => (
                    "trapmf",
                    format!("{} {} {} {}", num(a), num(b), num(c), num(d)),
                ),
                // MATLAB's gaussmf takes [sigma c].
                Membership::Gaussian { mean, sd } => {
                    ("gaussmf", format!("{} {}", num(sd), num(mean)))
                }
            };
            let _ = writeln!(s, "MF{}='{}':'{kind}',[{params}]", k + 1, t.name);
        }
    }
    let o = &sys.output;
    s.push_str("\n[Output1]\n");
    let _ = writeln!(s, "Name='{}'", o.name);
    let _ = writeln!(s, "Range=[{} {}]", num(o.range[0]), num(o.range[1]));
    let _ = writeln!(s, "NumMFs={}", o.terms.len());
    for (k, t) in o.terms.iter().enumerate() {
        let _ = writeln!(s, "MF{}='{}':'constant',[{}]", k + 1, t.name, num(t.value));
    }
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

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Section {
    System,
    Input(usize),
    Output,
    Rules,
}

/// One variable section as read.
#[derive(Default)]
struct VarDraft {
    header: usize,
    name: Option<String>,
    range: Option<[f64; 2]>,
    num_mfs: Option<(usize, usize)>,             // (value, line)
    mfs: Vec<(usize, String, String, Vec<f64>)>, // (line, name, kind, params)
}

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

/// Parses MATLAB `.fis` text into a [`SugenoSystem`], refusing (with the 1-based line) what the
/// model cannot represent exactly: `Type` other than `'sugeno'`, other than two inputs and one
/// output, `linear` (or other non-`constant`) outputs, MF types other than `trimf`, `trapmf`,
/// `gaussmf`, OR rules (connector 2), hedges (fractional indices), NOT (negative indices),
/// inputs left out of a rule (index 0), weights other than 1, methods other than
/// `prod`/`min` AND and `wtaver`/`wtsum`, bad numbers, unknown keys, counts that disagree
/// (`NumMFs`, `NumRules`, `NumInputs`, `NumOutputs`) and missing sections or keys.
pub fn parse_fis(text: &str) -> Result<SugenoSystem, FisError> {
    super::check_text(text)?;
    let mut sys: Option<SystemDraft> = None;
    let mut vars: [Option<VarDraft>; 3] = [None, None, None]; // Input1, Input2, Output1
    let mut rules_header: Option<usize> = None;
    let mut rules: Vec<(usize, Rule)> = Vec::new();
    let mut section: Option<Section> = None;
    let mut last_line = 1;

    for (i, raw) in text.lines().enumerate() {
        let ln = i + 1;
        last_line = ln;
        let e = |m: String| FisError::new(ln, m);
        let line = raw.trim();
        if line.is_empty() || line.starts_with('%') || line.starts_with('#') {
            continue;
        }
        if line.starts_with('[') {
            let s = match line {
                "[System]" => Section::System,
                "[Input1]" => Section::Input(0),
                "[Input2]" => Section::Input(1),
                "[Output1]" => Section::Output,
                "[Rules]" => Section::Rules,
                l if l.starts_with("[Input") => {
                    return Err(e(format!(
                        "section {l}: only two-input systems are supported"
                    )));
                }
                l if l.starts_with("[Output") => {
                    return Err(e(format!(
                        "section {l}: only one-output systems are supported"
                    )));
                }
                l => return Err(e(format!("unknown section {l}"))),
            };
            let dup = match s {
                Section::System => sys.is_some(),
                Section::Input(k) => vars[k].is_some(),
                Section::Output => vars[2].is_some(),
                Section::Rules => rules_header.is_some(),
            };
            if dup {
                return Err(e(format!("section {line} given twice")));
            }
            match s {
                Section::System => {
                    sys = Some(SystemDraft {
                        header: ln,
                        ..Default::default()
                    })
                }
                Section::Input(k) => {
                    vars[k] = Some(VarDraft {
                        header: ln,
                        ..Default::default()
                    })
                }
                Section::Output => {
                    vars[2] = Some(VarDraft {
                        header: ln,
                        ..Default::default()
                    })
                }
                Section::Rules => rules_header = Some(ln),
            }
            section = Some(s);
            continue;
        }
        match section {
            None => return Err(e(format!("{line:?} does not belong to any section"))),
            Some(Section::Rules) => {
                if rules.len() == super::MAX_RULES {
                    return Err(e(format!("more than {} rules", super::MAX_RULES)));
                }
                rules.push((ln, parse_rule_line(line, ln)?));
            }
            Some(Section::System) => {
                let s = sys.as_mut().expect("in [System]");
                let (key, value) = key_value(line, ln)?;
                system_key(s, key, value, ln)?;
            }
            Some(Section::Input(k)) => {
                let v = vars[k].as_mut().expect("in [InputN]");
                let (key, value) = key_value(line, ln)?;
                var_key(v, key, value, ln, false)?;
            }
            Some(Section::Output) => {
                let v = vars[2].as_mut().expect("in [Output1]");
                let (key, value) = key_value(line, ln)?;
                var_key(v, key, value, ln, true)?;
            }
        }
    }

    let end = |m: &str| FisError::new(last_line, m.to_string());
    let sys = sys.ok_or_else(|| end("missing section [System]"))?;
    let [in1, in2, out1] = vars;
    let in1 = in1.ok_or_else(|| end("missing section [Input1]"))?;
    let in2 = in2.ok_or_else(|| end("missing section [Input2]"))?;
    let out1 = out1.ok_or_else(|| end("missing section [Output1]"))?;
    let rules_header = rules_header.ok_or_else(|| end("missing section [Rules]"))?;

    let h = sys.header;
    let name = sys
        .name
        .ok_or_else(|| FisError::new(h, "[System] has no Name".to_string()))?;
    if !sys.sugeno {
        return Err(FisError::new(
            h,
            "[System] has no Type (MATLAB then assumes mamdani)".to_string(),
        ));
    }
    let Some((ni, nl)) = sys.num_inputs else {
        return Err(FisError::new(h, "[System] has no NumInputs".to_string()));
    };
    if ni != 2 {
        return Err(FisError::new(
            nl,
            format!("NumInputs={ni}: only two-input systems are supported"),
        ));
    }
    let Some((no, ol)) = sys.num_outputs else {
        return Err(FisError::new(h, "[System] has no NumOutputs".to_string()));
    };
    if no != 1 {
        return Err(FisError::new(
            ol,
            format!("NumOutputs={no}: only one-output systems are supported"),
        ));
    }
    if let Some((nr, rl)) = sys.num_rules
        && nr != rules.len()
    {
        return Err(FisError::new(
            rl,
            format!("NumRules={nr} but [Rules] has {} rules", rules.len()),
        ));
    }
    let conjunction = sys.and.ok_or_else(|| {
        FisError::new(
            h,
            "[System] has no AndMethod (MATLAB's default min is not assumed)".to_string(),
        )
    })?;
    let defuzzifier = sys
        .defuzz
        .ok_or_else(|| FisError::new(h, "[System] has no DefuzzMethod".to_string()))?;

    let input = |v: VarDraft| -> Result<InputVariable, FisError> {
        let (name, range) = var_common(&v)?;
        let mut terms: Vec<Term> = Vec::with_capacity(v.mfs.len());
        for (ln, tname, kind, p) in v.mfs {
            let e = |m: String| FisError::new(ln, m);
            let want = |n: usize| {
                if p.len() == n {
                    Ok(())
                } else {
                    Err(e(format!("{kind} needs {n} parameters, found {}", p.len())))
                }
            };
            let membership = match kind.as_str() {
                "trimf" => {
                    want(3)?;
                    Membership::Triangle(p[0], p[1], p[2])
                }
                "trapmf" => {
                    want(4)?;
                    Membership::Trapezoid(p[0], p[1], p[2], p[3])
                }
                "gaussmf" => {
                    want(2)?;
                    Membership::Gaussian {
                        mean: p[1],
                        sd: p[0],
                    }
                }
                k => {
                    return Err(e(format!(
                        "input MF type '{k}' is not supported (trimf, trapmf, gaussmf)"
                    )));
                }
            };
            membership
                .check()
                .map_err(|m| e(format!("MF {tname}: {m}")))?;
            if terms.iter().any(|t| t.name == tname) {
                return Err(e(format!("MF name {tname:?} is used twice")));
            }
            if terms.len() == super::MAX_INPUT_TERMS {
                return Err(e(format!(
                    "more than {} MFs in one input",
                    super::MAX_INPUT_TERMS
                )));
            }
            terms.push(Term {
                name: tname,
                membership,
            });
        }
        Ok(InputVariable { name, range, terms })
    };
    let a = input(in1)?;
    let b = input(in2)?;
    if a.name == b.name {
        return Err(FisError::new(
            rules_header.min(last_line),
            format!("both inputs are named {:?}", a.name),
        ));
    }
    let (oname, orange) = var_common(&out1)?;
    let mut oterms: Vec<OutputTerm> = Vec::with_capacity(out1.mfs.len());
    for (ln, tname, kind, p) in out1.mfs {
        let e = |m: String| FisError::new(ln, m);
        match kind.as_str() {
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
        if oterms.iter().any(|t| t.name == tname) {
            return Err(e(format!("MF name {tname:?} is used twice")));
        }
        if oterms.len() == super::MAX_OUTPUT_TERMS {
            return Err(e(format!(
                "more than {} MFs in the output",
                super::MAX_OUTPUT_TERMS
            )));
        }
        oterms.push(OutputTerm {
            name: tname,
            value: p[0],
        });
    }
    if oname == a.name || oname == b.name {
        return Err(FisError::new(
            out1.header,
            format!("the output has an input's name {oname:?}"),
        ));
    }
    let output = OutputVariable {
        name: oname,
        range: orange,
        terms: oterms,
    };
    let counts = [a.terms.len(), b.terms.len()];
    let mut checked = Vec::with_capacity(rules.len());
    for (ln, r) in rules {
        for k in 0..2 {
            if r.inputs[k] >= counts[k] {
                return Err(FisError::new(
                    ln,
                    format!("input {} has no MF {}", k + 1, r.inputs[k] + 1),
                ));
            }
        }
        if r.output >= output.terms.len() {
            return Err(FisError::new(
                ln,
                format!("the output has no MF {}", r.output + 1),
            ));
        }
        checked.push(r);
    }
    SugenoSystem::new(name, [a, b], output, checked, conjunction, defuzzifier)
        .map_err(|e| FisError::new(h, e.message))
}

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

fn count(v: &str, ln: usize) -> Result<usize, FisError> {
    v.parse::<usize>()
        .map_err(|_| FisError::new(ln, format!("bad count {v:?}")))
}

fn system_key(s: &mut SystemDraft, key: &str, value: &str, ln: usize) -> Result<(), FisError> {
    let e = |m: String| FisError::new(ln, m);
    let dup = |set: bool| {
        if set {
            Err(e(format!("{key} given twice")))
        } else {
            Ok(())
        }
    };
    match key {
        "Name" => {
            dup(s.name.is_some())?;
            let n = string(value, ln)?;
            if !is_valid_system_name(n) {
                return Err(e(format!(
                    "system name {n:?}: use 1 to 200 of A-Z a-z 0-9 space _ . , : ; ( ) + -"
                )));
            }
            s.name = Some(n.to_string());
        }
        "Type" => {
            dup(s.sugeno)?;
            match string(value, ln)? {
                "sugeno" => s.sugeno = true,
                "mamdani" => {
                    return Err(e("Mamdani systems are not supported (sugeno only)".into()));
                }
                t => return Err(e(format!("Type '{t}' is not supported (sugeno only)"))),
            }
        }
        "Version" => {}
        "NumInputs" => {
            dup(s.num_inputs.is_some())?;
            s.num_inputs = Some((count(value, ln)?, ln));
        }
        "NumOutputs" => {
            dup(s.num_outputs.is_some())?;
            s.num_outputs = Some((count(value, ln)?, ln));
        }
        "NumRules" => {
            dup(s.num_rules.is_some())?;
            s.num_rules = Some((count(value, ln)?, ln));
        }
        "AndMethod" => {
            dup(s.and.is_some())?;
            s.and = Some(match string(value, ln)? {
                "prod" => Conjunction::Product,
                "min" => Conjunction::Minimum,
                m => return Err(e(format!("AndMethod '{m}' is not supported (prod or min)"))),
            });
        }
        "OrMethod" => {
            // Unused: no OR rules are accepted.
            let m = string(value, ln)?;
            if !["max", "probor"].contains(&m) {
                return Err(e(format!(
                    "OrMethod '{m}' is not supported (max or probor)"
                )));
            }
        }
        "ImpMethod" => {
            // Constant consequents take the rule's degree whatever the implication (MATLAB
            // sets prod for sugeno systems anyway).
            let m = string(value, ln)?;
            if !["prod", "min"].contains(&m) {
                return Err(e(format!("ImpMethod '{m}' is not supported (prod or min)")));
            }
        }
        "AggMethod" => {
            // MATLAB's readfis sets sum for sugeno systems; fuzzylite 6.0's weighted
            // defuzzifiers ignore it. 'max' is what fuzzylite's own exporter writes.
            let m = string(value, ln)?;
            if !["sum", "max"].contains(&m) {
                return Err(e(format!("AggMethod '{m}' is not supported (sum)")));
            }
        }
        "DefuzzMethod" => {
            dup(s.defuzz.is_some())?;
            s.defuzz = Some(match string(value, ln)? {
                "wtaver" => Defuzzifier::WeightedAverage,
                "wtsum" => Defuzzifier::WeightedSum,
                m => {
                    return Err(e(format!(
                        "DefuzzMethod '{m}' is not supported (wtaver or wtsum)"
                    )));
                }
            });
        }
        _ => return Err(e(format!("unknown key '{key}' in [System]"))),
    }
    Ok(())
}

fn var_key(
    v: &mut VarDraft,
    key: &str,
    value: &str,
    ln: usize,
    is_output: bool,
) -> Result<(), FisError> {
    let e = |m: String| FisError::new(ln, m);
    match key {
        "Name" => {
            if v.name.is_some() {
                return Err(e("Name given twice".into()));
            }
            let n = string(value, ln)?;
            if !is_valid_identifier(n) {
                return Err(e(format!(
                    "variable name {n:?} is not an identifier ([A-Za-z_][A-Za-z0-9_]*, not a keyword)"
                )));
            }
            v.name = Some(n.to_string());
        }
        "Range" => {
            if v.range.is_some() {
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
            v.range = Some([p[0], p[1]]);
        }
        "NumMFs" => {
            if v.num_mfs.is_some() {
                return Err(e("NumMFs given twice".into()));
            }
            v.num_mfs = Some((count(value, ln)?, ln));
        }
        k if k.starts_with("MF") => {
            let want = v.mfs.len() + 1;
            if k[2..].parse::<usize>().ok() != Some(want) {
                return Err(e(format!("expected MF{want}, found {k}")));
            }
            let (name, kind, params) = mf(value, ln)?;
            if !is_valid_identifier(&name) {
                return Err(e(format!("MF name {name:?} is not an identifier")));
            }
            v.mfs.push((ln, name, kind, params));
        }
        _ => {
            let sect = if is_output { "[Output1]" } else { "[InputN]" };
            return Err(e(format!("unknown key '{key}' in {sect}")));
        }
    }
    Ok(())
}

fn var_common(v: &VarDraft) -> Result<(String, [f64; 2]), FisError> {
    let h = v.header;
    let name = v
        .name
        .clone()
        .ok_or_else(|| FisError::new(h, "section has no Name".to_string()))?;
    let range = v
        .range
        .ok_or_else(|| FisError::new(h, format!("{name}: no Range")))?;
    let Some((n, nl)) = v.num_mfs else {
        return Err(FisError::new(h, format!("{name}: no NumMFs")));
    };
    if n != v.mfs.len() {
        return Err(FisError::new(
            nl,
            format!("NumMFs={n} but {} MFs follow", v.mfs.len()),
        ));
    }
    if n == 0 {
        return Err(FisError::new(nl, format!("{name}: no MFs")));
    }
    Ok((name, range))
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

//! Presets: TOML text → validated [`Scenario`]. Parsing and validation only; no file I/O here
//! (the CLI reads files and hands their text in, so the same code serves tests and the TUI).

use std::fmt;
use std::ops::Range;

use crate::sim::Scenario;
use crate::sim::fnn::MAX_P;

pub use crate::sim::scenario::MAX_STEPS;

/// The presets compiled into the binary: (stem, TOML text). The first is the default.
pub const BUILTIN: &[(&str, &str)] = &[
    ("case1-m2-3", include_str!("../presets/case1-m2-3.toml")),
    ("case1-m2-2", include_str!("../presets/case1-m2-2.toml")),
    ("case1-m2-5", include_str!("../presets/case1-m2-5.toml")),
    ("case1-m2-7", include_str!("../presets/case1-m2-7.toml")),
    ("case2-b50", include_str!("../presets/case2-b50.toml")),
    ("case2-b100", include_str!("../presets/case2-b100.toml")),
    ("case2-b150", include_str!("../presets/case2-b150.toml")),
    ("nominal", include_str!("../presets/nominal.toml")),
    ("diverge-demo", include_str!("../presets/diverge-demo.toml")),
];

/// The stems of the three presets the paper tables (Tables 2, 3, 4).
pub const TABLED: [&str; 3] = ["case1-m2-3", "case1-m2-7", "case2-b100"];

/// The built-in preset text of `stem`, if there is one.
pub fn builtin(stem: &str) -> Option<&'static str> {
    BUILTIN.iter().find(|(s, _)| *s == stem).map(|(_, t)| *t)
}

/// A value outside its allowed range.
#[derive(Clone, Debug, PartialEq)]
pub struct Invalid {
    /// Key path, e.g. `plant.m2` or `computed_torque.kp[1]`.
    pub key: String,
    /// What is wrong and what is allowed.
    pub message: String,
    /// Where the key is in the preset text (1-based line and column), when known: [`parse`]
    /// fills it in; [`validate`] alone, which sees no text, leaves it `None`.
    pub at: Option<Location>,
}

/// The longest snippet of preset text an error message quotes, in characters.
const SNIPPET_MAX: usize = 120;

/// A place in preset text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// 1-based line.
    pub line: usize,
    /// 1-based column (characters).
    pub column: usize,
    /// The line of text there, trimmed at the end.
    pub snippet: String,
}

impl Location {
    /// The location of byte `offset` of `text` (clamped into the text).
    pub fn of(text: &str, offset: usize) -> Location {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &text[..offset];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
        let column = before[line_start..].chars().count() + 1;
        let line_text = text[line_start..].lines().next().unwrap_or("").trim_end();
        // A pathological line (a huge array on one line, say) is cut, not printed whole.
        let snippet = match line_text.char_indices().nth(SNIPPET_MAX) {
            Some((cut, _)) => format!("{}…", &line_text[..cut]),
            None => line_text.to_string(),
        };
        Location {
            line,
            column,
            snippet,
        }
    }
}

impl fmt::Display for Invalid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.at {
            Some(at) => {
                write!(
                    f,
                    "line {}, column {}: {}: {}",
                    at.line, at.column, self.key, self.message
                )?;
                if !at.snippet.is_empty() {
                    write!(f, "\n  | {}", at.snippet)?;
                }
                Ok(())
            }
            None => write!(f, "{}: {}", self.key, self.message),
        }
    }
}

/// Why a preset was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum PresetError {
    /// The TOML did not parse or did not fit the schema (unknown key, wrong type, missing key).
    Syntax {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser said, led by the key path where one is known, with a suggestion
        /// where one fits.
        message: String,
        /// The offending line of text.
        snippet: String,
    },
    /// The values parsed but some are out of range: all of them, in file order.
    Invalid(Vec<Invalid>),
}

impl fmt::Display for PresetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PresetError::Syntax {
                line,
                column,
                message,
                snippet,
            } => {
                write!(f, "line {line}, column {column}: {message}")?;
                if !snippet.is_empty() {
                    write!(f, "\n  | {snippet}")?;
                }
                Ok(())
            }
            PresetError::Invalid(list) => {
                for (n, i) in list.iter().enumerate() {
                    if n > 0 {
                        writeln!(f)?;
                    }
                    write!(f, "{i}")?;
                }
                Ok(())
            }
        }
    }
}

impl std::error::Error for PresetError {}

/// Parses and validates preset text. Never panics, whatever the text.
pub fn parse(text: &str) -> Result<Scenario, PresetError> {
    // First the bare TOML, keeping every key's and value's place in the text.
    let doc = toml::de::DeTable::parse(text).map_err(|e| syntax_error(text, &e, None))?;
    let spans = Spans::of(doc.get_ref());
    // Then the schema.
    let scn: Scenario = toml::from_str(text).map_err(|e| syntax_error(text, &e, Some(&spans)))?;
    if let Some((key, n, offset)) = spans.long_array() {
        let at = Location::of(text, offset);
        return Err(PresetError::Syntax {
            line: at.line,
            column: at.column,
            message: format!(
                "{key}: invalid length {n}, expected an array of length 2 ([joint 1, joint 2])"
            ),
            snippet: at.snippet,
        });
    }
    let mut problems = validate(&scn);
    if problems.is_empty() {
        // Resolved: what the computed-torque model leaves out is the plant's, said explicitly.
        let mut scn = scn;
        scn.computed_torque.model = scn.computed_torque.model.filled(&scn.plant);
        return Ok(scn);
    }
    for p in &mut problems {
        p.at = spans.locate(&p.key).map(|off| Location::of(text, off));
    }
    // File order; keys without a place (defaults) last, in schema order.
    problems.sort_by_key(|p| p.at.as_ref().map_or(usize::MAX, |a| a.line));
    Err(PresetError::Invalid(problems))
}

/// Where each key path of a TOML document sits: `(path, key span, value span)`. Array elements
/// are `path[1]`, `path[2]`, … (1-based, as in validation messages).
struct Spans(Vec<(String, Range<usize>, Range<usize>)>);

impl Spans {
    fn of(doc: &toml::de::DeTable<'_>) -> Spans {
        let mut out = Vec::new();
        collect_table(doc, "", &mut out);
        Spans(out)
    }

    /// The byte offset to point at for `path`: the key itself, else the nearest enclosing
    /// table that is in the text (a defaulted key has no place of its own).
    fn locate(&self, path: &str) -> Option<usize> {
        let mut p = path;
        loop {
            if let Some((_, k, _)) = self.0.iter().find(|(q, _, _)| q == p) {
                return Some(k.start);
            }
            let cut = p.rfind(['.', '['])?;
            p = &p[..cut];
        }
    }

    /// The table whose value is exactly `span` (what serde points at for a missing key).
    fn table_at(&self, span: &Range<usize>) -> Option<&str> {
        self.0
            .iter()
            .find(|(_, _, v)| v == span)
            .map(|(p, _, _)| p.as_str())
    }

    /// The first array with more than two elements: every array of the schema is a
    /// `[joint 1, joint 2]` pair, and serde would silently drop the rest.
    fn long_array(&self) -> Option<(&str, usize, usize)> {
        let (base, at) = self
            .0
            .iter()
            .find_map(|(p, k, _)| p.strip_suffix("[3]").map(|b| (b, k.start)))?;
        // One pass: the elements of `base` are the entries `base[i]` (not their sub-keys).
        let n = self
            .0
            .iter()
            .filter(|(q, _, _)| {
                q.strip_prefix(base)
                    .and_then(|r| r.strip_prefix('['))
                    .and_then(|r| r.strip_suffix(']'))
                    .is_some_and(|i| i.bytes().all(|b| b.is_ascii_digit()))
            })
            .count();
        Some((base, n, at))
    }

    /// The innermost entry whose key or value contains byte `offset`.
    fn at(&self, offset: usize) -> Option<&(String, Range<usize>, Range<usize>)> {
        self.0
            .iter()
            .filter(|(_, k, v)| k.contains(&offset) || v.contains(&offset))
            .min_by_key(|(_, k, v)| {
                if k.contains(&offset) {
                    k.len()
                } else {
                    v.len()
                }
            })
    }
}

fn collect_table(
    t: &toml::de::DeTable<'_>,
    prefix: &str,
    out: &mut Vec<(String, Range<usize>, Range<usize>)>,
) {
    for (k, v) in t.iter() {
        let path = if prefix.is_empty() {
            k.get_ref().to_string()
        } else {
            format!("{prefix}.{}", k.get_ref())
        };
        out.push((path.clone(), k.span(), v.span()));
        collect_value(v.get_ref(), &path, out);
    }
}

fn collect_value(
    v: &toml::de::DeValue<'_>,
    path: &str,
    out: &mut Vec<(String, Range<usize>, Range<usize>)>,
) {
    match v {
        toml::de::DeValue::Table(t) => collect_table(t, path, out),
        toml::de::DeValue::Array(a) => {
            for (i, e) in a.iter().enumerate() {
                let p = format!("{path}[{}]", i + 1);
                out.push((p.clone(), e.span(), e.span()));
                collect_value(e.get_ref(), &p, out);
            }
        }
        _ => {}
    }
}

fn syntax_error(text: &str, e: &toml::de::Error, spans: Option<&Spans>) -> PresetError {
    let span = e.span();
    let offset = span.as_ref().map_or(0, |s| s.start);
    let raw = e.message().trim();
    // The entry the error points at, if any: for a missing key that is the table it is
    // missing from.
    let path = match (&span, spans) {
        (Some(s), Some(sp)) if raw.starts_with("missing field") => sp.table_at(s).unwrap_or(""),
        (Some(s), Some(sp)) => sp.at(s.start).map_or("", |(p, _, _)| p.as_str()),
        _ => "",
    };
    let message = if let Some(field) = backticked(raw, "missing field `") {
        let full = join_key(path, field);
        let place = if path.is_empty() {
            "at the top level".to_string()
        } else {
            format!("in [{path}]")
        };
        format!("{full}: missing required key `{field}` {place}")
    } else if let Some(field) = backticked(raw, "unknown field `") {
        // serde names the unknown key; the entry found is that key.
        let table = path
            .strip_suffix(field)
            .map(|p| p.trim_end_matches('.'))
            .unwrap_or("");
        let full = join_key(table, field);
        let rest = raw.split_once('`').and_then(|(_, r)| r.split_once('`'));
        let rest = rest.map_or("", |(_, r)| r);
        let mut m = format!("{full}: unknown key{rest}");
        if let Some(hint) = suggest_field(raw) {
            m.push_str(&format!("; did you mean `{}`?", join_key(table, &hint)));
        }
        m
    } else if path.is_empty() {
        humanise(raw)
    } else {
        format!("{path}: {}", humanise(raw))
    };
    let mut at = Location::of(text, offset);
    if raw.starts_with("missing field") && path.is_empty() {
        // Missing from the top level: no line of the file is the offending one.
        at.snippet.clear();
    }
    PresetError::Syntax {
        line: at.line,
        column: at.column,
        message,
        snippet: at.snippet,
    }
}

/// `x` when `s` starts with `prefix` followed by `x` and a closing backtick.
fn backticked<'a>(s: &'a str, prefix: &str) -> Option<&'a str> {
    s.strip_prefix(prefix)?.split_once('`').map(|(x, _)| x)
}

fn join_key(table: &str, key: &str) -> String {
    if table.is_empty() {
        key.to_string()
    } else {
        format!("{table}.{key}")
    }
}

/// serde's Rust type names in words a preset author knows.
fn humanise(message: &str) -> String {
    message
        .replace("expected f64", "expected a number")
        .replace("expected usize", "expected a whole number >= 0")
        .replace("expected u32", "expected a whole number >= 0")
        .replace("unknown field", "unknown key")
}

/// For serde's "unknown field `x`, expected one of `a`, `b`" message, the nearest expected name.
fn suggest_field(message: &str) -> Option<String> {
    let rest = message.strip_prefix("unknown field `")?;
    let (got, rest) = rest.split_once('`')?;
    let candidates: Vec<&str> = rest.split('`').skip(1).step_by(2).collect();
    candidates
        .into_iter()
        .map(|c| (edit_distance(got, c), c))
        .filter(|&(d, c)| d <= (c.len().max(got.len()) / 2).max(2))
        .min()
        .map(|(_, c)| c.to_string())
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// Every out-of-range value of a parsed scenario, in schema order.
pub fn validate(s: &Scenario) -> Vec<Invalid> {
    let mut out = Vec::new();
    let mut check =
        |key: &str, v: f64, ok: bool, allowed: &str| push_check(&mut out, key, v, ok, allowed);
    let pos = "> 0";
    let nonneg = ">= 0";
    let any = "any finite number";
    check(
        "sim.dt_s",
        s.sim.dt_s,
        s.sim.dt_s > 0.0 && s.sim.dt_s <= 0.01,
        "0 < dt_s <= 0.01",
    );
    check(
        "sim.duration_s",
        s.sim.duration_s,
        s.sim.duration_s > 0.0 && s.sim.duration_s <= 3600.0,
        "0 < duration_s <= 3600",
    );
    if s.sim.dt_s > 0.0 && s.sim.duration_s > 0.0 && s.sim.dt_s.is_finite() {
        // Both in range on their own; together they must make a run of sane length.
        let n = s.sim.duration_s / s.sim.dt_s;
        let allowed = format!("1 <= duration_s / dt_s <= {MAX_STEPS}");
        if !(0.5..=MAX_STEPS as f64).contains(&n) {
            out.push(Invalid {
                key: "sim.duration_s".to_string(),
                message: format!(
                    "{} s at dt_s = {} s is {n:.3e} steps (allowed: {allowed})",
                    s.sim.duration_s, s.sim.dt_s
                ),
                at: None,
            });
        }
    }
    let mut check =
        |key: &str, v: f64, ok: bool, allowed: &str| push_check(&mut out, key, v, ok, allowed);
    let p = &s.plant;
    for (k, v) in [("m1", p.m1), ("m2", p.m2), ("r1", p.r1), ("r2", p.r2)] {
        check(&format!("plant.{k}"), v, v > 0.0, pos);
    }
    for (k, v) in [("j1", p.j1), ("j2", p.j2), ("g", p.g)] {
        check(&format!("plant.{k}"), v, v >= 0.0, nonneg);
    }
    check("plant.tau_max", p.tau_max, p.tau_max > 0.0, pos);
    for i in 0..2 {
        check(
            &format!("initial.q_rad[{}]", i + 1),
            s.initial.q_rad[i],
            true,
            any,
        );
        check(
            &format!("initial.dq_rad_s[{}]", i + 1),
            s.initial.dq_rad_s[i],
            true,
            any,
        );
        let t = &s.trajectory;
        check(
            &format!("trajectory.amplitude_rad[{}]", i + 1),
            t.amplitude_rad[i],
            true,
            any,
        );
        check(
            &format!("trajectory.omega_rad_s[{}]", i + 1),
            t.omega_rad_s[i],
            true,
            any,
        );
        check(
            &format!("trajectory.phase_rad[{}]", i + 1),
            t.phase_rad[i],
            true,
            any,
        );
        check(
            &format!("trajectory.offset_rad[{}]", i + 1),
            t.offset_rad[i],
            true,
            any,
        );
    }
    check("disturbance.b", s.disturbance.b, true, any);
    let ct = &s.computed_torque;
    for i in 0..2 {
        check(
            &format!("computed_torque.kp[{}]", i + 1),
            ct.kp[i],
            ct.kp[i] >= 0.0,
            nonneg,
        );
        check(
            &format!("computed_torque.kv[{}]", i + 1),
            ct.kv[i],
            ct.kv[i] >= 0.0,
            nonneg,
        );
    }
    let m = &ct.model;
    check("computed_torque.model.m1", m.m1, m.m1 > 0.0, pos);
    check("computed_torque.model.m2", m.m2, m.m2 > 0.0, pos);
    for (k, v, strict) in [
        ("r1", m.r1, true),
        ("r2", m.r2, true),
        ("j1", m.j1, false),
        ("j2", m.j2, false),
        ("g", m.g, false),
    ] {
        if let Some(v) = v {
            let ok = if strict { v > 0.0 } else { v >= 0.0 };
            check(
                &format!("computed_torque.model.{k}"),
                v,
                ok,
                if strict { pos } else { nonneg },
            );
        }
    }
    let f = &s.fuzzy;
    check("fuzzy.ge", f.ge, f.ge > 0.0, pos);
    check("fuzzy.gde", f.gde, f.gde > 0.0, pos);
    check("fuzzy.gu", f.gu, f.gu > 0.0, pos);
    let labels_ok = f.labels >= 3 && f.labels % 2 == 1 && f.labels <= 99;
    check(
        "fuzzy.labels",
        f.labels as f64,
        labels_ok,
        "odd, 3 <= labels <= 99",
    );
    let n = &s.fnn;
    let p_allowed = format!("2 <= p <= {MAX_P}");
    check("fnn.p", n.p as f64, (2..=MAX_P).contains(&n.p), &p_allowed);
    for i in 0..2 {
        check(
            &format!("fnn.input_scale[{}]", i + 1),
            n.input_scale[i],
            n.input_scale[i] > 0.0,
            pos,
        );
        check(
            &format!("fnn.centre_span[{}]", i + 1),
            n.centre_span[i],
            n.centre_span[i] >= 0.0,
            nonneg,
        );
        check(
            &format!("fnn.width[{}]", i + 1),
            n.width[i],
            n.width[i] > 0.0,
            "σ > 0",
        );
    }
    check("fnn.weight0", n.weight0, true, any);
    check("fnn.eta_w", n.eta_w, n.eta_w >= 0.0, nonneg);
    check("fnn.eta_m", n.eta_m, n.eta_m >= 0.0, nonneg);
    check("fnn.eta_sigma", n.eta_sigma, n.eta_sigma >= 0.0, nonneg);
    check("fnn.sigma_min", n.sigma_min, n.sigma_min > 0.0, "σ > 0");
    let ms = &s.measures;
    check(
        "measures.steady_window_s",
        ms.steady_window_s,
        ms.steady_window_s > 0.0,
        pos,
    );
    check("measures.band_rel", ms.band_rel, ms.band_rel >= 0.0, nonneg);
    check(
        "measures.band_msse",
        ms.band_msse,
        ms.band_msse >= 0.0,
        nonneg,
    );
    check(
        "limits.max_dq_rad_s",
        s.limits.max_dq_rad_s,
        s.limits.max_dq_rad_s > 0.0,
        pos,
    );
    check(
        "limits.max_q_rad",
        s.limits.max_q_rad,
        s.limits.max_q_rad > 0.0,
        pos,
    );
    if let Some(paper) = &s.paper {
        let mut check =
            |key: &str, v: f64, ok: bool, allowed: &str| push_check(&mut out, key, v, ok, allowed);
        for (name, row) in [
            ("computed_torque", &paper.computed_torque),
            ("fuzzy_fnn", &paper.fuzzy_fnn),
        ] {
            let Some(row) = row else { continue };
            for (k, v) in [("msse", row.msse), ("mse", row.mse), ("msat", row.msat)] {
                for i in 0..2 {
                    check(
                        &format!("paper.{name}.{k}[{}]", i + 1),
                        v[i],
                        v[i] >= 0.0,
                        nonneg,
                    );
                }
            }
            check(&format!("paper.{name}.ts"), row.ts, row.ts >= 0.0, nonneg);
        }
    }
    out
}

fn push_check(out: &mut Vec<Invalid>, key: &str, v: f64, ok: bool, allowed: &str) {
    if !v.is_finite() {
        out.push(Invalid {
            key: key.to_string(),
            message: format!("{v} is not a finite number (allowed: {allowed})"),
            at: None,
        });
    } else if !ok {
        out.push(Invalid {
            key: key.to_string(),
            message: format!("{v} is out of range (allowed: {allowed})"),
            at: None,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_parsed_model_is_resolved_against_the_plant() {
        let scn = parse(builtin("case1-m2-7").unwrap()).unwrap();
        let m = scn.computed_torque.model;
        assert_eq!((m.m1, m.m2), (0.5, 1.5));
        assert_eq!(m.r1, Some(scn.plant.r1));
        assert_eq!(m.j2, Some(scn.plant.j2));
        assert_eq!(m.g, Some(scn.plant.g));
    }

    #[test]
    fn a_huge_array_is_refused_with_its_length_and_a_short_snippet() {
        let many = vec!["0.2"; 50_000].join(", ");
        let text = builtin("nominal")
            .unwrap()
            .replace("q_rad = [0.2, 0.2]", &format!("q_rad = [{many}]"));
        match parse(&text) {
            Err(PresetError::Syntax {
                message, snippet, ..
            }) => {
                assert!(message.contains("invalid length 50000"), "{message}");
                assert!(
                    snippet.chars().count() <= SNIPPET_MAX + 1,
                    "{}",
                    snippet.len()
                );
                assert!(snippet.ends_with('…'));
            }
            other => panic!("expected a length error, got {other:?}"),
        }
    }

    /// The nominal preset with the first line of `key` (in any table) set to `key = value`.
    fn nominal_with(edits: &[(&str, &str)]) -> String {
        let mut text = builtin("nominal").unwrap().to_string();
        for (key, value) in edits {
            let start = text
                .match_indices(&format!("\n{key} "))
                .next()
                .unwrap_or_else(|| panic!("no {key}"))
                .0
                + 1;
            let end = text[start..].find('\n').map_or(text.len(), |e| start + e);
            text.replace_range(start..end, &format!("{key} = {value}"));
        }
        text
    }

    #[test]
    fn every_builtin_parses() {
        for (stem, text) in BUILTIN {
            parse(text).unwrap_or_else(|e| panic!("{stem}: {e}"));
        }
    }

    #[test]
    fn unknown_key_is_named_with_a_suggestion() {
        let text = builtin("nominal").unwrap().replace("dt_s", "dt");
        match parse(&text) {
            Err(PresetError::Syntax { message, line, .. }) => {
                assert!(message.starts_with("sim.dt: unknown key"), "{message}");
                assert!(message.contains("did you mean `sim.dt_s`"), "{message}");
                assert!(text.lines().nth(line - 1).unwrap().contains("dt"));
            }
            other => panic!("expected a syntax error, got {other:?}"),
        }
    }

    #[test]
    fn all_range_problems_are_reported_together() {
        let text = nominal_with(&[("m1", "-0.5"), ("p", "40")]);
        match parse(&text) {
            Err(PresetError::Invalid(list)) => {
                let keys: Vec<_> = list.iter().map(|i| i.key.as_str()).collect();
                assert_eq!(keys, ["plant.m1", "fnn.p"]);
                // Each one carries the line of its key, in file order.
                for i in &list {
                    let at = i.at.as_ref().expect("a located key");
                    let line = text.lines().nth(at.line - 1).unwrap();
                    let leaf = i.key.rsplit('.').next().unwrap();
                    assert!(line.trim_start().starts_with(leaf), "{i}");
                    assert_eq!(at.snippet, line.trim_end());
                }
                assert!(list[0].at.as_ref().unwrap().line < list[1].at.as_ref().unwrap().line);
            }
            other => panic!("expected validation errors, got {other:?}"),
        }
    }

    #[test]
    fn array_elements_and_defaulted_keys_are_located() {
        let text = nominal_with(&[("width", "[0.7, -0.7]")]);
        let Err(PresetError::Invalid(list)) = parse(&text) else {
            panic!("expected a validation error");
        };
        assert_eq!(list.len(), 1);
        assert_eq!(list[0].key, "fnn.width[2]");
        let at = list[0].at.as_ref().unwrap();
        assert_eq!(&at.snippet[at.column - 1..at.column + 3], "-0.7");
        // A defaulted key has no line of its own: its table header stands in.
        let text = nominal_with(&[("labels", "7")]).replace("labels = 7", "");
        let spans = Spans::of(toml::de::DeTable::parse(&text).unwrap().get_ref());
        let header = text.find("[fuzzy]").unwrap();
        assert_eq!(spans.locate("fuzzy.labels"), Some(header + 1));
        assert_eq!(spans.locate("no_such_table.key"), None);
    }

    #[test]
    fn extra_array_elements_are_refused() {
        let text = nominal_with(&[("q_rad", "[0.2, 0.2, 0.3]")]);
        match parse(&text) {
            Err(PresetError::Syntax { message, .. }) => {
                assert!(
                    message.starts_with("initial.q_rad: invalid length 3"),
                    "{message}"
                )
            }
            other => panic!("expected a length error, got {other:?}"),
        }
    }

    #[test]
    fn too_many_steps_are_refused() {
        let text = nominal_with(&[("dt_s", "1e-6"), ("duration_s", "3600.0")]);
        let Err(PresetError::Invalid(list)) = parse(&text) else {
            panic!("expected a validation error");
        };
        assert_eq!(list[0].key, "sim.duration_s");
        assert!(list[0].message.contains("steps"), "{}", list[0].message);
    }
}

//! Preset text: TOML → validated [`Scenario`]. Parsing and validation only; no file I/O here
//! ([`super::load`] finds and reads files, so the same code serves tests, the CLI and the
//! workbench). The schema (keys, shapes, required keys, ranges) is the parameter registry's,
//! [`crate::schema`].

use std::fmt;
use std::ops::Range;

use toml::de::{DeTable, DeValue};

use crate::schema::{self, Absent, Param, Shape};
use crate::sim::Scenario;

pub use crate::sim::scenario::MAX_STEPS;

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
    /// The location of byte `offset` of `text` (clamped into the text). A line ends at `\n`,
    /// `\r\n` or a lone `\r` (old Mac files), so a CR-only file is located line by line too.
    /// The snippet has its control characters escaped ([`crate::fmt::printable`]).
    pub fn of(text: &str, offset: usize) -> Location {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let bytes = text.as_bytes();
        let mut line = 1;
        let mut line_start = 0;
        for (i, &b) in bytes[..offset].iter().enumerate() {
            let lone_cr = b == b'\r' && bytes.get(i + 1) != Some(&b'\n');
            if b == b'\n' || lone_cr {
                line += 1;
                line_start = i + 1;
            }
        }
        let column = text[line_start..offset].chars().count() + 1;
        let rest = &text[line_start..];
        let line_text = rest[..rest.find(['\n', '\r']).unwrap_or(rest.len())].trim_end();
        // A pathological line (a huge array on one line, say) is cut, not printed whole.
        let snippet = match line_text.char_indices().nth(SNIPPET_MAX) {
            Some((cut, _)) => format!("{}…", crate::fmt::printable(&line_text[..cut])),
            None => crate::fmt::printable(line_text).into_owned(),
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

impl std::error::Error for Invalid {}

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
///
/// A `[fuzzy] file` is left unread (this module does no I/O): the scenario names it, and
/// [`crate::preset`], which loads every preset, reads it. [`validate`] refuses a scenario whose
/// file was not read.
pub fn parse(text: &str) -> Result<Scenario, PresetError> {
    // First the bare TOML, keeping every key's and value's place in the text.
    let doc = DeTable::parse(text).map_err(|e| toml_error(text, &e))?;
    let spans = Spans::of(doc.get_ref());
    // Then the registry's schema: unknown and missing keys, tables, shapes, with their places.
    schema(text, doc.get_ref(), "", None)?;
    // Then serde; the schema check leaves it nothing to refuse, but should it, its error comes
    // with the path serde_path_to_error tracked.
    let de = toml::Deserializer::from(doc);
    let scn: Scenario = serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let at = spans
            .locate(&path)
            .map_or_else(|| Location::of(text, 0), |o| Location::of(text, o));
        PresetError::Syntax {
            line: at.line,
            column: at.column,
            message: format!("{path}: {}", humanise(e.inner().message().trim())),
            snippet: at.snippet,
        }
    })?;
    let mut problems = ranges(&scn);
    if problems.is_empty() {
        // Resolved: what the computed-torque model leaves out is the plant's, said explicitly.
        let mut scn = scn;
        scn.resolve();
        return Ok(scn);
    }
    for p in &mut problems {
        p.at = spans.locate(&p.key).map(|off| Location::of(text, off));
    }
    // File order; keys without a place (defaults) last, in schema order.
    problems.sort_by_key(|p| p.at.as_ref().map_or(usize::MAX, |a| a.line));
    Err(PresetError::Invalid(problems))
}

fn syntax(text: &str, offset: usize, message: String) -> PresetError {
    let at = Location::of(text, offset);
    PresetError::Syntax {
        line: at.line,
        column: at.column,
        message,
        snippet: at.snippet,
    }
}

fn join_key(table: &str, key: &str) -> String {
    if table.is_empty() {
        key.to_string()
    } else {
        format!("{table}.{key}")
    }
}

/// Checks one table of the document against the registry: every key known (else the nearest
/// one suggested), every table a table, every value of its key's shape, every required key and
/// table present. `header` is the offset of the table's header, for a missing key.
fn schema(
    text: &str,
    t: &DeTable<'_>,
    prefix: &str,
    header: Option<usize>,
) -> Result<(), PresetError> {
    for (k, v) in t.iter() {
        let path = join_key(prefix, k.get_ref());
        if let Some(p) = schema::find(&path) {
            shape(text, p, v.get_ref(), v.span())?;
        } else if schema::tables().contains(&path.as_str()) {
            match v.get_ref() {
                DeValue::Table(sub) => schema(text, sub, &path, Some(v.span().start))?,
                other => {
                    return Err(syntax(
                        text,
                        v.span().start,
                        format!(
                            "{path}: expected a table ([{path}]), found {}",
                            found(other)
                        ),
                    ));
                }
            }
        } else {
            return Err(unknown_key(text, prefix, k.get_ref(), k.span().start));
        }
    }
    for p in schema::all().iter().filter(|p| p.table() == prefix) {
        if p.absent == Absent::Required && t.get(p.leaf()).is_none() {
            return Err(missing(text, prefix, p.leaf(), header));
        }
    }
    for sub in child_tables(prefix) {
        let leaf = sub.rsplit('.').next().unwrap_or(sub);
        if !schema::table_optional(sub) && t.get(leaf).is_none() {
            return Err(missing(text, prefix, leaf, header));
        }
    }
    Ok(())
}

/// The tables directly inside `parent` (the top level for "").
fn child_tables(parent: &str) -> Vec<&'static str> {
    schema::tables()
        .iter()
        .copied()
        .filter(|c| c.rsplit_once('.').map_or("", |(a, _)| a) == parent)
        .collect()
}

/// The error for key `key` at byte `at`, unknown in table `prefix`: the keys known there, and
/// the nearest one when it is near enough to suggest.
fn unknown_key(text: &str, prefix: &str, key: &str, at: usize) -> PresetError {
    let path = join_key(prefix, key);
    let mut names: Vec<&str> = schema::all()
        .iter()
        .filter(|p| p.table() == prefix)
        .map(|p| p.leaf())
        .collect();
    let subs = child_tables(prefix);
    names.extend(subs.iter().map(|c| c.rsplit('.').next().unwrap_or(c)));
    let place = if prefix.is_empty() {
        "at the top level".to_string()
    } else {
        format!("in [{prefix}]")
    };
    let mut m = format!("{path}: unknown key {place} (known: {})", names.join(", "));
    if let Some(s) = schema::suggest(key, names.iter().copied()) {
        m.push_str(&format!("; did you mean `{}`?", join_key(prefix, s)));
    }
    syntax(text, at, m)
}

/// The error for required key (or table) `leaf` missing from table `prefix`, located at the
/// table's header (no line at all when the top level misses it).
fn missing(text: &str, prefix: &str, leaf: &str, header: Option<usize>) -> PresetError {
    let (at, place) = match header {
        Some(h) => (h, format!("in [{prefix}]")),
        None => (0, "at the top level".to_string()),
    };
    let full = join_key(prefix, leaf);
    let mut e = syntax(
        text,
        at,
        format!("{full}: missing required key `{leaf}` {place}"),
    );
    if header.is_none() {
        // Missing from the top level: no line of the file is the offending one.
        if let PresetError::Syntax { snippet, .. } = &mut e {
            snippet.clear();
        }
    }
    e
}

/// A TOML value in words, for type errors (`string "heavy"`, `an array`).
fn found(v: &DeValue<'_>) -> String {
    match v {
        DeValue::String(s) => {
            let s: &str = s;
            let cut: String = s.chars().take(40).collect();
            if cut.len() < s.len() {
                format!("string \"{}…\"", crate::fmt::printable(&cut))
            } else {
                format!("string \"{}\"", crate::fmt::printable(s))
            }
        }
        DeValue::Integer(i) => format!("integer {}", i.as_str()),
        DeValue::Float(x) => format!("float {}", x.as_str()),
        DeValue::Boolean(b) => format!("boolean {b}"),
        DeValue::Datetime(d) => format!("a date-time ({d})"),
        DeValue::Array(_) => "an array".into(),
        DeValue::Table(_) => "a table".into(),
    }
}

fn is_number(v: &DeValue<'_>) -> bool {
    matches!(v, DeValue::Integer(_) | DeValue::Float(_))
}

/// The value of key `p` has its shape.
fn shape(text: &str, p: &Param, v: &DeValue<'_>, span: Range<usize>) -> Result<(), PresetError> {
    let wrong = |v: &DeValue<'_>, offset: usize, path: &str| {
        syntax(
            text,
            offset,
            format!(
                "{path}: invalid type: {}, expected {}",
                found(v),
                p.shape.expected()
            ),
        )
    };
    match (p.shape, v) {
        (Shape::Number, v) if is_number(v) => Ok(()),
        (Shape::Count, DeValue::Integer(i)) if !i.as_str().starts_with('-') => Ok(()),
        (Shape::Text, DeValue::String(word)) => match p.range {
            crate::sim::param::Range::OneOf(words) if !words.contains(&&**word) => Err(syntax(
                text,
                span.start,
                format!(
                    "{}: `{}` is not one of {}",
                    p.path,
                    word,
                    crate::schema::describe(p.range, p.leaf())
                ),
            )),
            _ => Ok(()),
        },
        (Shape::Bool, DeValue::Boolean(_)) => Ok(()),
        (Shape::Pair, DeValue::Array(a)) => {
            if a.len() != 2 {
                let at = a.get(2).map_or(span.start, |e| e.span().start);
                return Err(syntax(
                    text,
                    at,
                    format!(
                        "{}: invalid length {}, expected an array of length 2 ([joint 1, joint 2])",
                        p.path,
                        a.len()
                    ),
                ));
            }
            for (i, e) in a.iter().enumerate() {
                if !is_number(e.get_ref()) {
                    let path = format!("{}[{}]", p.path, i + 1);
                    return Err(wrong(e.get_ref(), e.span().start, &path));
                }
            }
            Ok(())
        }
        (Shape::Controllers, DeValue::Array(a)) => {
            for e in a.iter() {
                let DeValue::String(name) = e.get_ref() else {
                    return Err(wrong(e.get_ref(), e.span().start, &p.path));
                };
                let name: &str = name;
                if crate::sim::ControllerKind::from_key(name).is_none() {
                    return Err(syntax(
                        text,
                        e.span().start,
                        format!(
                            "{}: unknown controller `{name}` (known: {})",
                            p.path,
                            crate::sim::ControllerKind::keys()
                        ),
                    ));
                }
            }
            Ok(())
        }
        (_, v) => Err(wrong(v, span.start, &p.path)),
    }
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

/// A TOML syntax error, located. A duplicate key or table is named (the parser only says
/// "duplicate key"), with the table it is in.
fn toml_error(text: &str, e: &toml::de::Error) -> PresetError {
    let mut span = e.span().unwrap_or(0..0);
    let mut message = humanise(e.message().trim());
    if message.starts_with("carriage return") && text[..span.start.min(text.len())].ends_with('\r')
    {
        // Point at the lone CR itself, at the end of its line, not at the next line.
        span.start -= 1;
    }
    if message.starts_with("duplicate key")
        && let Some(name) = duplicate_name(text, span.clone())
    {
        message = format!("duplicate key `{name}`: it is already defined above");
    }
    syntax(text, span.start, message)
}

/// The full name of the key (or table header) at `span`: `plant.m2` for `m2` under `[plant]`.
fn duplicate_name(text: &str, span: Range<usize>) -> Option<String> {
    let raw = text.get(span.clone())?.trim();
    let raw = raw.trim_start_matches('[').trim_end_matches(']').trim();
    if raw.is_empty() || raw.len() > 200 || raw.contains(['\n', '\r']) {
        return None;
    }
    // A table header names itself; a key is in the last table opened above it.
    let line_start = text[..span.start].rfind(['\n', '\r']).map_or(0, |i| i + 1);
    if text[line_start..span.start].trim_start().starts_with('[') {
        return Some(raw.to_string());
    }
    let header = text[..line_start]
        .split(['\n', '\r'])
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['));
    let table = header.map(|l| {
        let l = l.split('#').next().unwrap_or(l).trim();
        l.trim_start_matches('[')
            .trim_end_matches(']')
            .trim()
            .to_string()
    });
    // Inside an inline table (`model = { m1 = 0.5, m1 = 0.6 }`) the key is under its keys too.
    let body_start = header
        .and_then(|h| text[..line_start].rfind(h).map(|i| i + h.len()))
        .unwrap_or(0);
    let mut parts: Vec<String> = table.into_iter().filter(|t| !t.is_empty()).collect();
    parts.extend(inline_tables_open(&text[body_start..span.start]));
    parts.push(raw.to_string());
    Some(parts.join("."))
}

/// The keys of the inline tables still open at the end of `s` (TOML after a table header),
/// outermost first: strings and comments skipped, `{` opening the table of the key before it.
fn inline_tables_open(s: &str) -> Vec<String> {
    let mut open = Vec::new();
    let (mut key, mut token) = (String::new(), String::new());
    let mut chars = s.chars();
    while let Some(c) = chars.next() {
        match c {
            '"' | '\'' => {
                let mut escaped = false;
                for d in chars.by_ref() {
                    if d == c && !escaped {
                        break;
                    }
                    escaped = c == '"' && d == '\\' && !escaped;
                    token.push(d);
                }
            }
            '#' => {
                for d in chars.by_ref() {
                    if d == '\n' {
                        break;
                    }
                }
                token.clear();
            }
            '=' => key = std::mem::take(&mut token).trim().to_string(),
            '{' => {
                open.push(std::mem::take(&mut key));
                token.clear();
            }
            '}' => {
                open.pop();
                token.clear();
            }
            ',' | '\n' | '[' | ']' => token.clear(),
            c => token.push(c),
        }
    }
    open
}

/// serde's Rust type names in words a preset author knows.
fn humanise(message: &str) -> String {
    message
        .replace("expected f64", "expected a number")
        .replace("expected usize", "expected a whole number >= 0")
        .replace("expected u32", "expected a whole number >= 0")
        .replace("unknown field", "unknown key")
}

/// Every out-of-range value of a parsed scenario, in schema order (the registry's ranges), and
/// a `fuzzy.file` whose system was not read (or is another file's).
pub fn validate(s: &Scenario) -> Vec<Invalid> {
    let mut out = ranges(s);
    if let Some(message) = s.ctl.fuzzy.file_digest.as_deref().and_then(digest_problem) {
        out.push(Invalid {
            key: "fuzzy.file_digest".into(),
            message,
            at: None,
        });
    }
    if let (Err(_), Some(file)) = (s.ctl.fuzzy.import(), &s.ctl.fuzzy.file) {
        out.push(Invalid {
            key: "fuzzy.file".into(),
            message: format!(
                "{file:?} has not been read (armlab reads it when it loads the preset or a --set)"
            ),
            at: None,
        });
    }
    out
}

/// What is wrong with `text` as a `fuzzy.file_digest` ([`super::digest`]'s form: `fnv1a64:` and 16
/// lowercase hex digits), when something is.
pub fn digest_problem(text: &str) -> Option<String> {
    let ok = text.strip_prefix("fnv1a64:").is_some_and(|h| {
        h.len() == 16 && h.bytes().all(|b| matches!(b, b'0'..=b'9' | b'a'..=b'f'))
    });
    (!ok).then(|| {
        format!(
            "{text:?} is not a digest (allowed: fnv1a64: and 16 lowercase hex digits, as armlab \
             writes it; leave it out to take the file as it is)"
        )
    })
}

/// The registry's range checks alone.
fn ranges(s: &Scenario) -> Vec<Invalid> {
    schema::check(s)
        .into_iter()
        .map(|(key, message)| Invalid {
            key,
            message,
            at: None,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preset::builtin::{BUILTIN, builtin};

    #[test]
    fn the_parsed_model_is_resolved_against_the_plant() {
        let scn = parse(builtin("case1-m2-7").unwrap()).unwrap();
        let m = scn.ctl.computed_torque.model;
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

//! Interchange (issue 12, SPEC §10): armlab's zero-order Sugeno systems
//! ([`crate::sim::sugeno`], re-exported here) as fuzzylite-language (FLL, fuzzylite 6.0) and
//! MATLAB `.fis` text, written and read exactly.
//!
//! The writers give the shortest decimal form of every number that reads back to the same f64,
//! so `parse(write(s)) == s` bit for bit. The parsers accept what the model can say and nothing
//! more, and refuse everything else with the 1-based line of the offending item (a
//! [`FisError`]): Mamdani systems, linear consequents, other input or output counts, OR rules,
//! hedges, NOT, weights other than 1, other membership kinds. They never approximate.
//!
//! Pure: no I/O. Writers return text, parsers take text; [`crate::preset`] reads the files a
//! preset names (`[fuzzy] file`), `armlab fis` ([`crate::cli::fis`]) writes them.

mod fll;
mod matlab;

pub use crate::sim::sugeno::{
    Conjunction, Defuzzifier, Firing, FisError, InputVariable, MAX_INPUT_TERMS, MAX_OUTPUT_TERMS,
    MAX_RULES, Membership, OutputTerm, OutputVariable, Rule, SugenoSystem, Term,
    is_valid_identifier, is_valid_system_name,
};
pub use fll::parse_fll;
pub use matlab::parse_fis;

impl SugenoSystem {
    /// The system in the fuzzylite language (fuzzylite 6.0's layout), each comment a `# ` line at
    /// the top (multi-line comments become several). Numbers are written in the shortest form
    /// that reads back to the same f64; ±∞ as `inf`/`-inf`.
    pub fn to_fll(&self, comments: &[String]) -> String {
        fll::write(self, comments)
    }

    /// The system as a MATLAB `.fis` file (`[System] [Input1] [Input2] [Output1] [Rules]`,
    /// `Type='sugeno'`), each comment a `% ` line at the top (MATLAB's `readfis` skips lines with
    /// `%` in the first column; fuzzylite's importer skips them too). Numbers as in
    /// [`SugenoSystem::to_fll`].
    pub fn to_fis(&self, comments: &[String]) -> String {
        matlab::write(self, comments)
    }
}

/// Numbers in their shortest round-trip form, space-separated (both formats write them so).
fn numbers(values: &[f64]) -> String {
    values
        .iter()
        .map(|&v| crate::fmt::round_trip(v))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The lines of the comments, one per line of text, control characters as spaces, trailing
/// space removed.
fn comment_lines(comments: &[String]) -> impl Iterator<Item = String> + '_ {
    comments.iter().flat_map(|c| c.split('\n')).map(|l| {
        l.chars()
            .map(|c| if c.is_control() { ' ' } else { c })
            .collect::<String>()
            .trim_end()
            .to_string()
    })
}

/// Refuses text that fuzzylite does not read whatever it holds, before parsing: a byte-order
/// mark (fuzzylite reads it as part of the first key) and line ends of a lone CR (an old Mac
/// file, which fuzzylite reads as one line and evaluates nothing from).
pub(crate) fn check_text(text: &str) -> Result<(), FisError> {
    if text.starts_with('\u{feff}') {
        return Err(FisError::new(
            1,
            "the file starts with a byte-order mark (U+FEFF), which fuzzylite does not read: \
             save it as UTF-8 without one"
                .to_string(),
        ));
    }
    let bytes = text.as_bytes();
    if let Some(i) = bytes
        .iter()
        .enumerate()
        .position(|(i, &b)| b == b'\r' && bytes.get(i + 1) != Some(&b'\n'))
    {
        let line = 1 + bytes[..i].iter().filter(|&&b| b == b'\n').count();
        return Err(FisError::new(
            line,
            "a line ends with a lone CR (an old Mac file?): fuzzylite reads lines ended by LF \
             or CRLF"
                .to_string(),
        ));
    }
    Ok(())
}

/// What [`parse_num`] reads, for messages.
pub(crate) const NUMBERS: &str =
    "numbers are decimal or exponent notation within ±1.8e308, or inf, -inf";

/// Parses a number as fuzzylite 6 reads it: decimal or exponent notation, and infinity only as
/// `inf` or `-inf` (fuzzylite refuses `Inf`, `+inf`, `infinity`, and MATLAB reads `inf` too).
/// NaN, a finite-looking number too large for an f64 (`1e400`: fuzzylite refuses it, Rust
/// would round it to infinity) and anything else are refused (`None`).
pub(crate) fn parse_num(s: &str) -> Option<f64> {
    match s {
        "inf" => return Some(f64::INFINITY),
        "-inf" => return Some(f64::NEG_INFINITY),
        _ => {}
    }
    let v: f64 = s.parse().ok()?;
    // What is left that parses to a non-finite value is another spelling of infinity or NaN,
    // or an overflow: none is read the same way by fuzzylite.
    v.is_finite().then_some(v)
}

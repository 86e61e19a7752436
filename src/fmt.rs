//! How numbers and user text are shown, in one place: the CLI tables and messages, the
//! validation messages and the workbench's panels all format through here.
//!
//! Numbers never print as long digit strings: anything outside the magnitudes a table is laid
//! out for switches to scientific form (`3.60e303`, not 304 digits). Text that came from a
//! preset or a file name is shown with its control characters escaped, so that a hostile preset
//! cannot retitle a window or clear a screen.

use std::borrow::Cow;
use std::fmt::Write as _;

/// Magnitudes at or above this switch to scientific form.
const BIG: f64 = 1e6;

/// A number in its shortest round-trip form: plain for 1e-4 ≤ |x| < 1e6 (`0.001`, `30`, `1.5`),
/// scientific outside (`1e308`, `2.5e-7`); `inf`, `-inf`, `NaN` as Rust writes them.
pub fn num(x: f64) -> String {
    let a = x.abs();
    if !x.is_finite() || a == 0.0 || (1e-4..BIG).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `x` with `decimals` decimals while |x| < 1e6, else scientific with three significant
/// figures: `86400.0`, `2371333.7` → `2.371e6`.
pub fn fixed(x: f64, decimals: usize) -> String {
    if x.is_finite() && x.abs() < BIG {
        format!("{x:.decimals$}")
    } else {
        format!("{x:.3e}")
    }
}

/// Three significant figures for the paper tables' magnitudes (`25000`, `123.4`, `1.234`,
/// `0.012`, `1.20e-3`), scientific from 1e6 on (`3.60e303`).
pub fn sig3(x: f64) -> String {
    let a = x.abs();
    if !x.is_finite() {
        format!("{x}")
    } else if a >= BIG {
        format!("{x:.2e}")
    } else if a >= 1000.0 {
        format!("{x:.0}")
    } else if a >= 100.0 {
        format!("{x:.1}")
    } else if a >= 10.0 {
        format!("{x:.2}")
    } else if a >= 0.01 || a == 0.0 {
        format!("{x:.3}")
    } else {
        format!("{x:.2e}")
    }
}

/// Four significant figures (parameter values): `0.5000`, `300.0`, `1.000e12`.
pub fn sig4(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !v.is_finite() {
        format!("{v}")
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.3e}")
    } else {
        let digits = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
        format!("{v:.digits$}")
    }
}

/// Signed scientific with three significant figures: `+1.23e-4`; `n/a` when not finite.
pub fn sci_signed(v: f64) -> String {
    if v.is_finite() {
        format!("{v:+.2e}")
    } else {
        "n/a".into()
    }
}

/// Scientific with three significant figures: `1.23e-4`; `n/a` when absent or not finite.
pub fn sci_opt(v: Option<f64>) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.2e}"),
        _ => "n/a".into(),
    }
}

/// A signed torque in at most eight characters: `+55.5`, or `+1.0e8` from 1e4 on.
pub fn compact_signed(v: f64) -> String {
    if !v.is_finite() {
        "n/a".into()
    } else if v.abs() >= 1e4 {
        format!("{v:+.1e}")
    } else {
        format!("{v:+.1}")
    }
}

/// `101×`, `1.2×`.
pub fn ratio(r: f64) -> String {
    if r >= 100.0 {
        format!("{r:.0}×")
    } else if r >= 10.0 {
        format!("{r:.1}×")
    } else {
        format!("{r:.2}×")
    }
}

/// The strength `w` as one character: `·` below 5 %, `1`…`9` for tenths, `*` from 95 %.
pub fn strength_digit(w: f64) -> char {
    if w < 0.05 {
        '·'
    } else if w >= 0.95 {
        '*'
    } else {
        char::from_digit(((w * 10.0).round() as u32).clamp(1, 9), 10).unwrap_or('?')
    }
}

/// A value in at most 8 characters: `1.23e-4`, `150`, `0.25`, `∞`.
pub fn short(v: f64) -> String {
    if v.is_infinite() {
        return "∞".into();
    }
    if !v.is_finite() {
        return "n/a".into();
    }
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if (1e-2..1e5).contains(&a) {
        let s = format!("{v:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.chars().take(8).collect()
    } else {
        format!("{v:.2e}")
    }
}

/// A number with up to three decimals and no trailing zeros (`300`, `1.1`, `0.022`).
pub fn decimals3(x: f64) -> String {
    let s = format!("{x:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() || s == "-" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// A percentage with one decimal, or as many as it takes not to round up to 100.
pub fn percent(share: f64) -> String {
    let pct = share * 100.0;
    let gap = 100.0 - pct;
    if pct >= 99.95 && gap > 0.0 {
        let d = (-gap.log10()).ceil().clamp(1.0, 6.0) as usize;
        format!("{pct:.d$}")
    } else {
        format!("{pct:.1}")
    }
}

/// Scientific with three significant figures, signed only when negative: `2.70e-6`.
pub fn sci3(v: f64) -> String {
    format!("{v:.2e}")
}

/// Shortest text that parses back to the same f64 (`{:?}`: `0.1`, `1e-7`, `300.0`, `-inf`).
pub fn round_trip(x: f64) -> String {
    format!("{x:?}")
}

// Typeset numbers for figures: a real minus sign, ×10ⁿ, superscripts.

/// A number with a real minus sign.
pub fn typeset_fixed(v: f64, decimals: usize) -> String {
    let s = format!("{:.*}", decimals, v);
    let s = if s.trim_start_matches(['-', '0', '.']).is_empty() {
        s.trim_start_matches('-').to_string()
    } else {
        s
    };
    s.replace('-', "−")
}

/// A number to `sig` significant digits, switching to ×10ⁿ outside 1e-3..1e4.
pub fn typeset_sig(v: f64, sig: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v.is_nan() { "n/a".into() } else { "0".into() };
    }
    let mag = v.abs().log10().floor() as i32;
    if !(-3..4).contains(&mag) {
        let m = v / 10f64.powi(mag);
        return format!(
            "{}×10{}",
            typeset_fixed(m, sig.saturating_sub(1)),
            superscript(mag)
        );
    }
    let decimals = (sig as i32 - 1 - mag).max(0) as usize;
    typeset_fixed(v, decimals)
}

/// A number without trailing zeros, to `sig` significant digits (for constants in titles).
pub fn typeset_short(v: f64, sig: usize) -> String {
    let s = typeset_sig(v, sig);
    let trim = |m: &str| {
        if m.contains('.') {
            m.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            m.to_string()
        }
    };
    match s.split_once('×') {
        Some((m, e)) => format!("{}×{e}", trim(m)),
        None => trim(&s),
    }
}

/// An integer in superscript digits (for 10⁻⁴).
pub fn superscript(n: i32) -> String {
    const D: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if n < 0 {
        s.push('⁻');
    }
    for c in n.unsigned_abs().to_string().chars() {
        s.push(D[c.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

/// A power of ten for a log-axis label: 10⁻⁴; other values (minor lines) are not labelled.
pub fn decade(v: f64) -> String {
    if !(v.is_finite() && v > 0.0) {
        return String::new();
    }
    let e = v.log10();
    if (e - e.round()).abs() < 1e-6 {
        format!("10{}", superscript(e.round() as i32))
    } else {
        String::new()
    }
}

/// A cell value in a few characters.
pub fn typeset_cell(v: f64) -> String {
    if v.is_infinite() {
        return "∞".into();
    }
    let a = v.abs();
    if a != 0.0 && !(0.01..1000.0).contains(&a) {
        let e = a.log10().floor() as i32;
        format!("{:.1}e{e}", v / 10f64.powi(e)).replace('-', "−")
    } else {
        typeset_short(v, 3)
    }
}

/// True for the characters [`printable`] escapes: every control character (C0, DEL, C1) and
/// the bidirectional overrides and isolates, which reorder what a terminal shows.
fn hostile(c: char) -> bool {
    c.is_control() || matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

fn escape_into(out: &mut String, c: char) {
    match c {
        '\t' => out.push_str("\\t"),
        '\r' => out.push_str("\\r"),
        '\n' => out.push_str("\\n"),
        c => {
            let _ = write!(out, "\\u{{{:x}}}", u32::from(c));
        }
    }
}

fn escape(s: &str, keep_newlines: bool) -> Cow<'_, str> {
    if !s
        .chars()
        .any(|c| hostile(c) && !(keep_newlines && c == '\n'))
    {
        return Cow::Borrowed(s);
    }
    let mut out = String::with_capacity(s.len() + 8);
    for c in s.chars() {
        if hostile(c) && !(keep_newlines && c == '\n') {
            escape_into(&mut out, c);
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

/// `s` safe to show on one line of a terminal: control characters as `\t`, `\r`, `\n` or
/// `\u{1b}`, bidirectional controls as `\u{202e}`; everything else unchanged.
pub fn printable(s: &str) -> Cow<'_, str> {
    escape(s, false)
}

/// [`printable`], keeping line breaks (`\n`): for whole messages and tables.
pub fn printable_lines(s: &str) -> Cow<'_, str> {
    escape(s, true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huge_and_tiny_numbers_stay_short() {
        assert_eq!(num(1e308), "1e308");
        assert_eq!(num(3.6e303), "3.6e303");
        assert_eq!(num(0.001), "0.001");
        assert_eq!(num(30.0), "30");
        assert_eq!(num(2.5e-7), "2.5e-7");
        assert_eq!(num(f64::INFINITY), "inf");
        assert_eq!(sig3(3.6e303), "3.60e303");
        assert_eq!(sig3(25000.0), "25000");
        assert_eq!(sig3(1.2345), "1.234");
        assert_eq!(fixed(86400.0, 1), "86400.0");
        assert_eq!(fixed(7.18e302, 1), "7.180e302");
        assert_eq!(sig4(f64::MAX), "1.798e308");
        for x in [
            f64::MAX,
            -f64::MAX,
            1e-300,
            f64::MIN_POSITIVE,
            5e-324,
            123.456,
        ] {
            // The shortest round-trip form has at most 17 significant digits.
            assert!(num(x).len() <= 24, "{x}: {}", num(x));
            for s in [
                fixed(x, 3),
                sig3(x),
                sig4(x),
                sci_signed(x),
                compact_signed(x),
            ] {
                assert!(s.len() <= 12, "{x}: {s}");
            }
        }
    }

    #[test]
    fn control_characters_are_escaped() {
        assert_eq!(
            printable("3.0 \u{1b}]0;PWNED\u{7}\u{1b}[2J"),
            "3.0 \\u{1b}]0;PWNED\\u{7}\\u{1b}[2J"
        );
        assert_eq!(printable("a\tb\r\nc\u{9b}"), "a\\tb\\r\\nc\\u{9b}");
        assert_eq!(printable("x\u{202e}y"), "x\\u{202e}y");
        assert_eq!(printable_lines("a\nb\u{7}"), "a\nb\\u{7}");
        assert!(matches!(printable("kg·m² ±τ"), Cow::Borrowed(_)));
    }
}

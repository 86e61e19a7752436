//! Presets: TOML text → validated [`Scenario`]. Parsing and validation only; no file I/O here
//! (the CLI reads files and hands their text in, so the same code serves tests and the TUI).

use std::fmt;

use crate::sim::Scenario;
use crate::sim::fnn::MAX_P;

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
    /// Key path, e.g. `plant.m2`.
    pub key: String,
    /// What is wrong and what is allowed.
    pub message: String,
}

/// Why a preset was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum PresetError {
    /// The TOML did not parse or did not fit the schema.
    Syntax {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser said, with a suggestion where one fits.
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
                    write!(f, "{}: {}", i.key, i.message)?;
                }
                Ok(())
            }
        }
    }
}

impl std::error::Error for PresetError {}

/// Parses and validates preset text.
pub fn parse(text: &str) -> Result<Scenario, PresetError> {
    let scn: Scenario = toml::from_str(text).map_err(|e| syntax_error(text, &e))?;
    let problems = validate(&scn);
    if problems.is_empty() {
        Ok(scn)
    } else {
        Err(PresetError::Invalid(problems))
    }
}

fn syntax_error(text: &str, e: &toml::de::Error) -> PresetError {
    let offset = e.span().map(|s| s.start).unwrap_or(0).min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
    let column = before[line_start..].chars().count() + 1;
    let snippet = text[line_start..]
        .lines()
        .next()
        .unwrap_or("")
        .trim_end()
        .to_string();
    let mut message = e.message().trim().to_string();
    if let Some(hint) = suggest_field(&message) {
        message.push_str(&format!("; did you mean `{hint}`?"));
    }
    PresetError::Syntax {
        line,
        column,
        message,
        snippet,
    }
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
    out
}

fn push_check(out: &mut Vec<Invalid>, key: &str, v: f64, ok: bool, allowed: &str) {
    if !v.is_finite() {
        out.push(Invalid {
            key: key.to_string(),
            message: format!("{v} is not a finite number (allowed: {allowed})"),
        });
    } else if !ok {
        out.push(Invalid {
            key: key.to_string(),
            message: format!("{v} is out of range (allowed: {allowed})"),
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
                assert!(message.contains("unknown field `dt`"), "{message}");
                assert!(message.contains("did you mean `dt_s`"), "{message}");
                assert!(text.lines().nth(line - 1).unwrap().contains("dt"));
            }
            other => panic!("expected a syntax error, got {other:?}"),
        }
    }

    #[test]
    fn all_range_problems_are_reported_together() {
        let text = builtin("nominal")
            .unwrap()
            .replace("m1 = 0.5", "m1 = -0.5")
            .replace("\np = ", "\np = 40 #");
        match parse(&text) {
            Err(PresetError::Invalid(list)) => {
                let keys: Vec<_> = list.iter().map(|i| i.key.as_str()).collect();
                assert!(keys.contains(&"plant.m1"), "{keys:?}");
                assert!(keys.contains(&"fnn.p"), "{keys:?}");
            }
            other => panic!("expected validation errors, got {other:?}"),
        }
    }
}

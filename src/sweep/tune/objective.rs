//! What a tune minimises: a weighted sum of one controller's measures (`msse`, `mse`, `msat`, `tv`,
//! each the worse joint's, or one joint's with `[1]`/`[2]`), reduced over the scenarios of
//! `--over` by their worst or their mean; and what makes a candidate infeasible (a divergence,
//! measures that are not finite numbers, and with `--no-clamp` any clamped step).

use serde::{Deserialize, Serialize};

use crate::sweep::rows::{RowOutcome, RowStatus};

/// A measure the objective reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// The paper's msse (rad).
    Msse,
    /// The mean squared error (rad²).
    Mse,
    /// The mean squared torque (N²·m²).
    Msat,
    /// The mean change of the torque per step (N·m): chattering.
    Tv,
}

impl Quantity {
    /// Its name in an objective.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Msse => "msse",
            Quantity::Mse => "mse",
            Quantity::Msat => "msat",
            Quantity::Tv => "tv",
        }
    }

    fn of(name: &str) -> Option<Quantity> {
        [Quantity::Msse, Quantity::Mse, Quantity::Msat, Quantity::Tv]
            .into_iter()
            .find(|m| m.name() == name)
    }

    fn values(self, o: &RowOutcome) -> [Option<f64>; 2] {
        match self {
            Quantity::Msse => o.msse,
            Quantity::Mse => o.mse,
            Quantity::Msat => o.msat,
            Quantity::Tv => o.tv,
        }
    }
}

/// One term of the sum: `weight * measure`, of the worse joint (`joint` `None`) or of one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WeightedTerm {
    /// The weight (≥ 0).
    pub weight: f64,
    /// The measure.
    pub measure: Quantity,
    /// The joint (0 or 1), or `None` for the larger of the two.
    pub joint: Option<usize>,
}

/// A parsed `--objective`.
#[derive(Clone, Debug, PartialEq)]
pub struct Objective {
    /// As given.
    pub text: String,
    /// The terms, summed left to right.
    pub terms: Vec<WeightedTerm>,
}

/// How the scenarios of `--over` are reduced to one number.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reduce {
    /// The largest.
    Worst,
    /// The mean.
    Mean,
}

impl Reduce {
    /// Parses `worst` or `mean`.
    pub fn parse(text: &str) -> Option<Reduce> {
        match text {
            "worst" => Some(Reduce::Worst),
            "mean" => Some(Reduce::Mean),
            _ => None,
        }
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Reduce::Worst => "worst",
            Reduce::Mean => "mean",
        }
    }

    /// The reduction of `values` (none empty).
    pub fn of(self, values: &[f64]) -> f64 {
        match self {
            Reduce::Worst => values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            Reduce::Mean => values.iter().sum::<f64>() / values.len().max(1) as f64,
        }
    }
}

/// The `+` signs of `text` that separate terms: not the sign of an exponent (`1e+3`).
fn split_terms(text: &str) -> Vec<&str> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut start = 0;
    for i in 0..b.len() {
        let exponent = i >= 2
            && matches!(b[i - 1], b'e' | b'E')
            && (b[i - 2].is_ascii_digit() || b[i - 2] == b'.');
        if b[i] == b'+' && !exponent {
            out.push(&text[start..i]);
            start = i + 1;
        }
    }
    out.push(&text[start..]);
    out
}

/// `msse`, `msse[2]`.
fn parse_measure(text: &str) -> Option<(Quantity, Option<usize>)> {
    let (name, joint) = match text.strip_suffix(']').and_then(|t| t.split_once('[')) {
        Some((n, "1")) => (n, Some(0)),
        Some((n, "2")) => (n, Some(1)),
        Some(_) => return None,
        None => (text, None),
    };
    Quantity::of(name.trim()).map(|m| (m, joint))
}

/// A weight: a finite number ≥ 0.
fn parse_weight(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(w) if w.is_finite() && w >= 0.0 => Ok(w),
        Ok(_) => Err(format!(
            "the weight `{}` is not a finite number ≥ 0",
            text.trim()
        )),
        Err(_) => Err(format!(
            "`{}` is neither a measure (msse, mse, msat, tv, with [1] or [2] for one joint) nor a number",
            text.trim()
        )),
    }
}

fn parse_term(text: &str) -> Result<WeightedTerm, String> {
    let t = text.trim();
    if t.is_empty() {
        return Err("a `+` with nothing on one side".into());
    }
    let parts: Vec<&str> = t.split('*').map(str::trim).collect();
    let (weight, measure) = match parts.as_slice() {
        [m] => (1.0, *m),
        [a, b] => match (parse_measure(a), parse_measure(b)) {
            (Some(_), Some(_)) => return Err(format!("`{t}`: a product of two measures")),
            (Some(_), None) => (parse_weight(b)?, *a),
            (None, _) => (parse_weight(a)?, *b),
        },
        _ => return Err(format!("`{t}`: at most one weight per measure")),
    };
    let (measure, joint) = parse_measure(measure).ok_or_else(|| {
        format!(
            "`{measure}` is not a measure: msse, mse, msat or tv, with [1] or [2] for one joint"
        )
    })?;
    Ok(WeightedTerm {
        weight,
        measure,
        joint,
    })
}

impl Objective {
    /// Parses `msse`, `msse+1e-6*msat`, `2*mse[1] + mse[2]`. The error says what is wrong.
    pub fn parse(text: &str) -> Result<Objective, String> {
        if text.trim().is_empty() {
            return Err("empty: give a measure (msse) or a weighted sum (msse+1e-6*msat)".into());
        }
        let terms = split_terms(text)
            .into_iter()
            .map(parse_term)
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Objective {
            text: text.trim().to_string(),
            terms,
        })
    }

    /// Its value on one controller's outcome of one run, or why it has none.
    pub fn value(&self, o: &RowOutcome) -> Result<f64, String> {
        let mut sum = 0.0;
        for t in &self.terms {
            let v = t.measure.values(o);
            let m = match t.joint {
                Some(j) => v[j],
                None => match v {
                    [Some(a), Some(b)] => Some(a.max(b)),
                    _ => None,
                },
            };
            let Some(m) = m.filter(|m| m.is_finite()) else {
                return Err(format!("{} is not a finite number", t.measure.name()));
            };
            sum += t.weight * m;
        }
        Ok(sum)
    }
}

/// Why an outcome is infeasible, and how bad (0 … 1, for the search to rank infeasible
/// candidates: an earlier divergence, more clamped steps are worse); `None` when feasible.
pub fn infeasible(
    o: &RowOutcome,
    no_clamp: bool,
    steps: u64,
    duration_s: f64,
) -> Option<(String, f64)> {
    match &o.status {
        RowStatus::Diverged { t_s, cause } => {
            let done = (t_s / duration_s.max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
            return Some((format!("diverged at t = {t_s:.3} s: {cause}"), 1.0 - done));
        }
        RowStatus::Overflow { measures } => {
            return Some((format!("{measures} not finite"), 1.0));
        }
        RowStatus::Ok => {}
    }
    let clamped = o.clamped[0] + o.clamped[1];
    if no_clamp && clamped > 0 {
        let share = clamped as f64 / (2 * steps.max(1)) as f64;
        return Some((
            format!(
                "clamped {} + {} steps (--no-clamp)",
                o.clamped[0], o.clamped[1]
            ),
            share.clamp(0.0, 1.0),
        ));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outcome() -> RowOutcome {
        RowOutcome {
            msse: [Some(2.0), Some(3.0)],
            mse: [Some(0.5), Some(0.25)],
            msat: [Some(100.0), Some(300.0)],
            ts: [None, None],
            clamped: [0, 0],
            tv: [Some(1.0), Some(4.0)],
            status: RowStatus::Ok,
        }
    }

    #[test]
    fn sums_weighted_worst_joints() {
        let o = Objective::parse("msse+1e-3*msat").unwrap();
        assert_eq!(o.value(&outcome()).unwrap(), 3.0 + 0.3);
        let o = Objective::parse(" 2 * mse[1] + mse[2] ").unwrap();
        assert_eq!(o.value(&outcome()).unwrap(), 1.25);
        let o = Objective::parse("msat*1e+0").unwrap();
        assert_eq!(o.value(&outcome()).unwrap(), 300.0);
    }

    #[test]
    fn refuses_what_does_not_parse() {
        for bad in [
            "",
            "msse+",
            "mss",
            "msse*msat",
            "-1*msse",
            "msse[3]",
            "1*2*msse",
            "inf*msse",
        ] {
            assert!(Objective::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn reduces_worst_and_mean() {
        assert_eq!(Reduce::Worst.of(&[1.0, 3.0, 2.0]), 3.0);
        assert_eq!(Reduce::Mean.of(&[1.0, 3.0, 2.0]), 2.0);
    }
}

//! The search space of a tune: one dimension per `--vary KEY=LO:HI`, searched in unit
//! coordinates u ∈ [0, 1]: linearly, or logarithmically for a range that spans decades
//! ([`LOG_RATIO`]).

use crate::schema::{Key, Shape};
use crate::sweep::spec::{check_value, format_value, number, numeric_key};

/// A range with LO > 0 and HI / LO at least this is searched on a log scale (two decades or
/// more: a gain between 1 and 1000 is searched as evenly in 1…10 as in 100…1000).
pub const LOG_RATIO: f64 = 100.0;

/// One varied key and its range.
#[derive(Clone, Debug, PartialEq)]
pub struct Dim {
    /// The key (a number, or one element of a pair).
    pub key: Key,
    /// The flag's value as given (`fuzzy.ge=10:100`).
    pub arg: String,
    /// The lower end.
    pub lo: f64,
    /// The upper end (> lo).
    pub hi: f64,
    /// Searched on a log scale.
    pub log: bool,
}

impl Dim {
    /// Parses `KEY=LO:HI`; the error is the message after `--vary ARG: `.
    pub fn parse(arg: &str) -> Result<Dim, String> {
        let Some((k, range)) = arg.split_once('=') else {
            return Err("expected KEY=LO:HI".into());
        };
        let key = numeric_key(k, false).map_err(|e| e.to_string())?;
        if key.param.shape == Shape::Count {
            return Err(format!(
                "{} takes whole numbers; a tune searches real numbers (sweep it with armlab sweep)",
                key.path()
            ));
        }
        let Some((lo, hi)) = range.split_once(':') else {
            return Err(format!(
                "expected KEY=LO:HI (a range to search, not `{}`)",
                range.trim()
            ));
        };
        let (lo, hi) = (
            number(lo).map_err(|e| e.to_string())?,
            number(hi).map_err(|e| e.to_string())?,
        );
        if lo >= hi {
            return Err(format!(
                "LO must be below HI ({} ≥ {})",
                format_value(&key, lo),
                format_value(&key, hi)
            ));
        }
        for v in [lo, hi] {
            check_value(&key, v).map_err(|e| e.to_string())?;
        }
        Ok(Dim {
            key,
            arg: arg.to_string(),
            lo,
            hi,
            log: lo > 0.0 && hi / lo >= LOG_RATIO,
        })
    }

    /// The value at unit coordinate `u` (clamped to [0, 1]), within [lo, hi].
    pub fn value(&self, u: f64) -> f64 {
        let u = if u.is_nan() { 0.5 } else { u.clamp(0.0, 1.0) };
        let v = if self.log {
            self.lo * (self.hi / self.lo).powf(u)
        } else {
            self.lo + u * (self.hi - self.lo)
        };
        v.clamp(self.lo, self.hi)
    }

    /// The unit coordinate of `v` (clamped into the range).
    pub fn unit(&self, v: f64) -> f64 {
        let v = v.clamp(self.lo, self.hi);
        let u = if self.log {
            (v / self.lo).ln() / (self.hi / self.lo).ln()
        } else {
            (v - self.lo) / (self.hi - self.lo)
        };
        u.clamp(0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_scale_for_decades() {
        let d = Dim::parse("fuzzy.ge=1:1000").unwrap();
        assert!(d.log);
        assert!((d.value(0.5) - 1000f64.sqrt()).abs() < 1e-9);
        assert_eq!(d.value(0.0), 1.0);
        assert_eq!(d.value(1.0), 1000.0);
        assert!((d.unit(d.value(0.3)) - 0.3).abs() < 1e-12);
        let d = Dim::parse("fuzzy.ge=10:500").unwrap();
        assert!(!d.log);
        assert_eq!(d.value(0.5), 255.0);
    }

    #[test]
    fn refuses_bad_ranges() {
        assert!(
            Dim::parse("fuzzy.ge=5:5")
                .unwrap_err()
                .contains("LO must be below HI")
        );
        assert!(Dim::parse("fuzzy.ge=5").is_err());
        assert!(Dim::parse("fuzzy.gee=1:2").is_err());
        assert!(Dim::parse("computed_torque.kp=1:2").is_err());
    }
}

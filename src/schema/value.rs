//! A key's value, read from and written into a scenario through serde: the key's top-level
//! table is serialised to a TOML value, the key is read or replaced there, and a written table
//! is read back as its type. No key has an accessor of its own, so a new table's keys need no
//! code here.

use std::fmt;

use super::registry::Param;
use crate::sim::kind::TableError;
use crate::sim::param::{Absent, Range, Shape};
use crate::sim::{ControllerKind, Scenario};

/// Why a value cannot be read from an override's text or written into a scenario: the
/// message after `--set KEY=VALUE: `.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ValueError {
    /// A value of another shape than the key's: `expected a number`, with what the text is
    /// when it is TOML of another kind (`expected a number, found a string`) and how many
    /// elements an array of the wrong length has.
    #[error("{}", expected_text(.expected, *.found, *.elements))]
    Expected {
        /// What the key takes ([`Shape::expected`]).
        expected: &'static str,
        /// What the text is instead, when it is TOML of another kind.
        found: Option<&'static str>,
        /// The length of an array of the wrong length.
        elements: Option<usize>,
    },
    /// A controller name that no controller has.
    #[error("unknown controller `{}` (known: {})", .0, ControllerKind::keys())]
    UnknownController(String),
    /// A word that is not one of the key's choices.
    #[error("`{found}` is not one of {allowed}")]
    NotOneOf {
        /// The word given.
        found: String,
        /// The choices, as the docs list them.
        allowed: String,
    },
    /// A whole number too large for a preset (TOML's integers are 64-bit).
    #[error("too large")]
    TooLarge,
    /// One element of a pair set where the pair is absent.
    #[error("absent")]
    Absent,
    /// The key's table is not in the scenario (a paper row of a preset without `[paper]`).
    #[error("this preset has no [{0}] table")]
    NoTable(String),
    /// A key's parent is a value, not a table.
    #[error("not a table")]
    NotATable,
    /// The written table does not read back as its type.
    #[error(transparent)]
    Table(#[from] TableError),
    /// A table that does not serialise (a controller's model, to start its own from).
    #[error("{0}")]
    Serialize(#[from] toml::ser::Error),
}

/// `expected <what>[, found <kind>][ (got N elements)]`.
fn expected_text(expected: &str, found: Option<&str>, elements: Option<usize>) -> String {
    let mut m = format!("expected {expected}");
    if let Some(w) = found {
        m.push_str(&format!(", found {w}"));
    }
    if let Some(n) = elements {
        m.push_str(&format!(" (got {n} elements)"));
    }
    m
}

impl ValueError {
    /// A value not of `shape`.
    pub fn expected(shape: Shape) -> Self {
        ValueError::Expected {
            expected: shape.expected(),
            found: None,
            elements: None,
        }
    }
}

/// A value read from or written into a scenario.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A number.
    Number(f64),
    /// A joint pair.
    Pair([f64; 2]),
    /// A whole number.
    Count(usize),
    /// A text.
    Text(String),
    /// Controller kinds.
    Controllers(Vec<ControllerKind>),
    /// A switch.
    Bool(bool),
    /// An optional key that is absent.
    Absent,
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Number(v) => write!(f, "{v}"),
            Value::Pair([a, b]) => write!(f, "[{a}, {b}]"),
            Value::Count(n) => write!(f, "{n}"),
            Value::Text(s) => write!(f, "{s:?}"),
            Value::Controllers(k) => {
                let names: Vec<_> = k.iter().map(|k| format!("{:?}", k.key())).collect();
                write!(f, "[{}]", names.join(", "))
            }
            Value::Bool(b) => write!(f, "{b}"),
            Value::Absent => f.write_str("(absent)"),
        }
    }
}

/// One top-level table of `s` as a TOML value; `None` for an absent table (no `[paper]`).
pub fn table_value(s: &Scenario, top: &str) -> Option<toml::Value> {
    fn of<T: serde::Serialize>(t: &T) -> Option<toml::Value> {
        toml::Value::try_from(t).ok()
    }
    match top {
        "sim" => of(&s.sim),
        "plant" => of(&s.plant),
        "lab" => of(&s.lab),
        "initial" => of(&s.initial),
        "trajectory" => of(&s.trajectory),
        "disturbance" => of(&s.disturbance),
        "sensor" => of(&s.sensor),
        "actuator" => of(&s.actuator),
        "measures" => of(&s.measures),
        "limits" => of(&s.limits),
        "paper" => s.paper.as_ref().and_then(of),
        t => s.ctl.value(t).and_then(Result::ok),
    }
}

/// Replaces one top-level table of `s` by `v`, read as its type.
fn set_table(s: &mut Scenario, top: &str, v: toml::Value) -> Result<(), TableError> {
    fn read<T: serde::de::DeserializeOwned>(v: toml::Value) -> Result<T, TableError> {
        v.try_into().map_err(TableError::Read)
    }
    match top {
        "sim" => s.sim = read(v)?,
        "plant" => s.plant = read(v)?,
        "lab" => s.lab = read(v)?,
        "initial" => s.initial = read(v)?,
        "trajectory" => s.trajectory = read(v)?,
        "disturbance" => s.disturbance = read(v)?,
        "sensor" => s.sensor = read(v)?,
        "actuator" => s.actuator = read(v)?,
        "measures" => s.measures = read(v)?,
        "limits" => s.limits = read(v)?,
        "paper" => s.paper = Some(read(v)?),
        t => s.ctl.set_value(t, v)?,
    }
    Ok(())
}

impl Param {
    /// Its value in `s`.
    pub fn get(&self, s: &Scenario) -> Value {
        match self.path.as_str() {
            "name" => Value::Text(s.name.clone()),
            "description" => Value::Text(s.description.clone()),
            _ => self.get_in(table_value(s, self.top()).as_ref()),
        }
    }

    /// Its value in `table`, the serialised form of its top-level table ([`table_value`]).
    pub fn get_in(&self, table: Option<&toml::Value>) -> Value {
        let rest = &self.path[self.top().len() + 1..];
        let found = table.and_then(|t| rest.split('.').try_fold(t, |v, k| v.get(k)));
        match (found, self.range) {
            (Some(v), _) => self.shaped(v),
            // A choice at its default is not written (sidecars and saved presets stay as they
            // were before the key existed): absent reads as the default, the first choice.
            (None, Range::OneOf(words)) if table.is_some() && self.absent == Absent::Default => {
                Value::Text(words[0].to_string())
            }
            (None, _) => Value::Absent,
        }
    }

    /// A TOML value as this key's shape (`Absent` for one of another shape).
    fn shaped(&self, v: &toml::Value) -> Value {
        let number = |v: &toml::Value| match v {
            toml::Value::Float(x) => Some(*x),
            toml::Value::Integer(i) => Some(*i as f64),
            _ => None,
        };
        match (self.shape, v) {
            (Shape::Number, v) => number(v).map_or(Value::Absent, Value::Number),
            (Shape::Pair, toml::Value::Array(a)) if a.len() == 2 => {
                match (number(&a[0]), number(&a[1])) {
                    (Some(x), Some(y)) => Value::Pair([x, y]),
                    _ => Value::Absent,
                }
            }
            (Shape::Count, toml::Value::Integer(i)) => Value::Count(*i as usize),
            (Shape::Text, toml::Value::String(t)) => Value::Text(t.clone()),
            (Shape::Bool, toml::Value::Boolean(b)) => Value::Bool(*b),
            (Shape::Controllers, toml::Value::Array(a)) => Value::Controllers(
                a.iter()
                    .filter_map(|x| x.as_str().and_then(ControllerKind::from_key))
                    .collect(),
            ),
            _ => Value::Absent,
        }
    }

    /// `v` as the TOML value this key holds; the error says what the key expects.
    fn to_toml(&self, v: Value) -> Result<Option<toml::Value>, ValueError> {
        Ok(Some(match (self.shape, v) {
            (Shape::Number, Value::Number(x)) => toml::Value::Float(x),
            (Shape::Pair, Value::Pair([a, b])) => {
                toml::Value::Array(vec![toml::Value::Float(a), toml::Value::Float(b)])
            }
            (Shape::Count, Value::Count(n)) => {
                toml::Value::Integer(i64::try_from(n).map_err(|_| ValueError::TooLarge)?)
            }
            (Shape::Count, Value::Number(x)) if x.fract() == 0.0 && x >= 0.0 => {
                if x > i64::MAX as f64 {
                    return Err(ValueError::TooLarge);
                }
                toml::Value::Integer(x as i64)
            }
            // An optional text set to "" is absent.
            (Shape::Text, Value::Text(t)) if t.is_empty() && self.absent == Absent::Empty => {
                return Ok(None);
            }
            (Shape::Text, Value::Text(t)) => match self.range {
                Range::OneOf(words) if !words.contains(&t.as_str()) => {
                    return Err(ValueError::NotOneOf {
                        found: t,
                        allowed: super::registry::describe(self.range, self.leaf()),
                    });
                }
                _ => toml::Value::String(t),
            },
            (Shape::Bool, Value::Bool(b)) => toml::Value::Boolean(b),
            (Shape::Controllers, Value::Controllers(k)) => toml::Value::Array(
                k.iter()
                    .map(|k| toml::Value::String(k.key().to_string()))
                    .collect(),
            ),
            _ => return Err(ValueError::expected(self.shape)),
        }))
    }

    /// Sets its value in `s`. Fails (saying why) when the value has the wrong shape, or the
    /// key's table does not exist in `s` (a paper row of a preset without one).
    pub fn set(&self, s: &mut Scenario, v: Value) -> Result<(), ValueError> {
        let new = self.to_toml(v)?;
        match (self.path.as_str(), new) {
            ("name", Some(toml::Value::String(t))) => s.name = t,
            ("description", Some(toml::Value::String(t))) => s.description = t,
            (_, new) => {
                let top = self.top();
                let mut table = self.table_for_writing(s)?;
                let keys: Vec<&str> = self.path[top.len() + 1..].split('.').collect();
                let (leaf, parents) = keys.split_last().expect("a key has a leaf");
                let mut at = &mut table;
                for (i, k) in parents.iter().enumerate() {
                    let within = format!("{top}.{}", keys[..=i].join("."));
                    at = self.nested_for_writing(at, k, &within, s)?;
                }
                let map = at.as_table_mut().ok_or(ValueError::NotATable)?;
                match new {
                    Some(v) => map.insert(leaf.to_string(), v),
                    None => map.remove(*leaf),
                };
                set_table(s, top, table)?;
            }
        }
        Ok(())
    }

    /// The serialised top-level table this key is written into: the current one, or a new
    /// `[paper]` for its source.
    fn table_for_writing(&self, s: &Scenario) -> Result<toml::Value, ValueError> {
        match table_value(s, self.top()) {
            Some(t) => Ok(t),
            None if self.path == "paper.source" => Ok(toml::Value::Table(toml::Table::new())),
            None => Err(ValueError::NoTable(self.top().to_string())),
        }
    }

    /// The nested table `key` of `at` (`within` is its path), created when absent where a
    /// preset may leave it out: a controller's own model starts as the shared nominal model.
    fn nested_for_writing<'a>(
        &self,
        at: &'a mut toml::Value,
        key: &str,
        within: &str,
        s: &Scenario,
    ) -> Result<&'a mut toml::Value, ValueError> {
        let map = at.as_table_mut().ok_or(ValueError::NotATable)?;
        if !map.contains_key(key) {
            if key != "model" {
                return Err(ValueError::NoTable(within.to_string()));
            }
            let shared = toml::Value::try_from(s.ctl.computed_torque.model)?;
            map.insert(key.to_string(), shared);
        }
        Ok(map.get_mut(key).expect("present"))
    }

    /// The numbers of `v`, a value of this key, with their key paths.
    pub fn numbers_of(&self, v: Value) -> Vec<(String, f64)> {
        match v {
            Value::Number(v) => vec![(self.path.clone(), v)],
            Value::Pair(p) => (0..2)
                .map(|i| (format!("{}[{}]", self.path, i + 1), p[i]))
                .collect(),
            Value::Count(n) => vec![(self.path.clone(), n as f64)],
            _ => Vec::new(),
        }
    }
}

//! Naming a key on the command line and in the workbench: `plant.m2`, `computed_torque.kp[2]`
//! ([`Key`]), and `--set KEY=VALUE` overrides ([`Override`]), parsed into the key's shape.

use super::registry::{Param, all, find};
use super::value::{Value, ValueError};
use crate::sim::param::Shape;
use crate::sim::{ControllerKind, Scenario};

/// Why a key's name is refused ([`Key::parse`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum KeyError {
    /// `kp[3]`, `kp[x]`: the text of the key with its index.
    #[error("{0}: element index must be 1 or 2")]
    Element(String),
    /// No key has this path; the nearest one, when near enough.
    #[error("unknown key {path}{}", .suggestion.map(|s| format!("; did you mean {s}?")).unwrap_or_default())]
    Unknown {
        /// The path as given.
        path: String,
        /// The nearest key.
        suggestion: Option<&'static str>,
    },
    /// An element index on a key that is no pair.
    #[error("{0} is not a [joint 1, joint 2] pair")]
    NotAPair(String),
}

/// Why a `KEY=VALUE` override is refused ([`Override::parse`]): the message after
/// `--set KEY=VALUE: `.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OverrideError {
    /// No `=`.
    #[error("expected KEY=VALUE")]
    NoEquals,
    /// The key.
    #[error(transparent)]
    Key(#[from] KeyError),
    /// The value, for the key's shape.
    #[error(transparent)]
    Value(#[from] ValueError),
}

/// A key with an optional element index: `plant.m2`, `computed_torque.kp[1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Key {
    /// The key.
    pub param: &'static Param,
    /// For a pair, the element (0 or 1); `None` for the whole value.
    pub elem: Option<usize>,
}

impl Key {
    /// Parses `plant.m2` or `computed_torque.kp[2]`. The error says why, with the nearest key.
    pub fn parse(text: &str) -> Result<Key, KeyError> {
        let (path, elem) = match text.strip_suffix(']').and_then(|t| t.rsplit_once('[')) {
            Some((p, i)) => match i.parse::<usize>() {
                Ok(n) if (1..=2).contains(&n) => (p, Some(n - 1)),
                _ => return Err(KeyError::Element(text.to_string())),
            },
            None => (text, None),
        };
        let Some(param) = find(path) else {
            return Err(KeyError::Unknown {
                path: path.to_string(),
                suggestion: suggest(path, all().iter().map(|p| p.path.as_str())),
            });
        };
        if elem.is_some() && param.shape != Shape::Pair {
            return Err(KeyError::NotAPair(path.to_string()));
        }
        Ok(Key { param, elem })
    }

    /// Every live-tunable number: scalars, and each element of pairs.
    pub fn tunables() -> Vec<Key> {
        let mut out = Vec::new();
        for p in all()
            .iter()
            .filter(|p| p.live && matches!(p.shape, Shape::Number | Shape::Pair))
        {
            match p.shape {
                Shape::Pair => {
                    for i in 0..2 {
                        out.push(Key {
                            param: p,
                            elem: Some(i),
                        })
                    }
                }
                _ => out.push(Key {
                    param: p,
                    elem: None,
                }),
            }
        }
        out
    }

    /// The path with its element: `computed_torque.kp[1]`.
    pub fn path(&self) -> String {
        match self.elem {
            Some(i) => format!("{}[{}]", self.param.path, i + 1),
            None => self.param.path.clone(),
        }
    }

    /// Its number in `s` (`None` for text, lists and absent keys).
    pub fn number(&self, s: &Scenario) -> Option<f64> {
        match (self.param.get(s), self.elem) {
            (Value::Number(v), None) => Some(v),
            (Value::Count(n), None) => Some(n as f64),
            (Value::Pair(p), Some(i)) => Some(p[i]),
            _ => None,
        }
    }

    /// Sets its number in `s` (an element of a pair leaves the other one).
    pub fn set_number(&self, s: &mut Scenario, v: f64) -> Result<(), ValueError> {
        match (self.param.shape, self.elem) {
            (Shape::Pair, Some(i)) => {
                let Value::Pair(mut p) = self.param.get(s) else {
                    return Err(ValueError::Absent);
                };
                p[i] = v;
                self.param.set(s, Value::Pair(p))
            }
            _ => self.param.set(s, Value::Number(v)),
        }
    }
}

/// The nearest of `candidates` to `got`, when near enough to suggest.
pub fn suggest<'a>(got: &str, candidates: impl Iterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .map(|c| (strsim::levenshtein(got, c), c))
        .filter(|&(d, c)| d <= (c.len().max(got.len()) / 2).clamp(1, 3))
        .min()
        .map(|(_, c)| c)
}

/// One `--set KEY=VALUE` override, parsed.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// The key.
    pub key: Key,
    /// The value, shaped for the key.
    pub value: Value,
    /// The argument as given.
    pub text: String,
}

impl Override {
    /// Parses `KEY=VALUE`: a number, `[a, b]` for a pair (or one element as `key[1]=a`), a
    /// whole number, text, or controller names (`[fuzzy, pid]` or `fuzzy,pid`). The error is
    /// the message after `--set KEY=VALUE: `.
    pub fn parse(arg: &str) -> Result<Override, OverrideError> {
        let Some((k, v)) = arg.split_once('=') else {
            return Err(OverrideError::NoEquals);
        };
        let (k, v) = (k.trim(), v.trim());
        let key = Key::parse(k)?;
        let value = parse_value(key, v)?;
        Ok(Override {
            key,
            value,
            text: arg.to_string(),
        })
    }

    /// Applies it to `s` (not validated: run [`crate::preset::validate`] after every override).
    pub fn apply(&self, s: &mut Scenario) -> Result<(), ValueError> {
        match (&self.value, self.key.elem) {
            (Value::Number(x), Some(_)) => self.key.set_number(s, *x),
            (v, _) => self.key.param.set(s, v.clone()),
        }
    }
}

/// An override's value text `v`, as TOML where it is TOML (and as a plain word otherwise).
struct ValueText<'a> {
    text: &'a str,
    toml: Option<toml::Value>,
    shape: Shape,
}

impl<'a> ValueText<'a> {
    fn new(text: &'a str, shape: Shape) -> Self {
        let toml = toml::from_str::<toml::Table>(&format!("v = {text}"))
            .ok()
            .and_then(|mut t| t.remove("v"));
        ValueText { text, toml, shape }
    }

    /// "expected <shape>", with what was found when the text is TOML of another kind (a
    /// date-time is "a date-time", not a map).
    fn expected(&self) -> ValueError {
        self.expected_of(None)
    }

    /// [`ValueText::expected`], for an array of `elements` elements when one is given.
    fn expected_of(&self, elements: Option<usize>) -> ValueError {
        let found = self.toml.as_ref().map(|x| match x {
            toml::Value::Datetime(_) => "a date-time",
            toml::Value::String(_) => "a string",
            toml::Value::Boolean(_) => "a boolean",
            toml::Value::Array(_) => "an array",
            toml::Value::Table(_) => "a table",
            toml::Value::Integer(_) | toml::Value::Float(_) => "a number",
        });
        ValueError::Expected {
            expected: self.shape.expected(),
            found: found.filter(|&w| w != "a number"),
            elements,
        }
    }

    fn number(x: &toml::Value) -> Option<f64> {
        match x {
            toml::Value::Float(f) => Some(*f),
            toml::Value::Integer(i) => Some(*i as f64),
            _ => None,
        }
    }

    /// A number: TOML's syntax, or Rust's own (`1e3`, `inf`, `nan` are refused later by range).
    fn as_number(&self) -> Result<Value, ValueError> {
        self.toml
            .as_ref()
            .and_then(Self::number)
            .or_else(|| self.text.parse::<f64>().ok())
            .map(Value::Number)
            .ok_or_else(|| self.expected())
    }

    /// `[a, b]`.
    fn as_pair(&self) -> Result<Value, ValueError> {
        match &self.toml {
            Some(toml::Value::Array(a)) if a.len() == 2 => {
                match (Self::number(&a[0]), Self::number(&a[1])) {
                    (Some(x), Some(y)) => Ok(Value::Pair([x, y])),
                    _ => Err(self.expected()),
                }
            }
            Some(toml::Value::Array(a)) => Err(self.expected_of(Some(a.len()))),
            _ => Err(self.expected()),
        }
    }

    /// `[fuzzy_fnn, pid]`, `["fuzzy"]` or `fuzzy,pid`.
    fn as_controllers(&self) -> Result<Value, ValueError> {
        let names: Vec<String> = match &self.toml {
            Some(toml::Value::Array(a)) => a
                .iter()
                .map(|x| {
                    x.as_str()
                        .map(str::to_string)
                        .ok_or_else(|| self.expected())
                })
                .collect::<Result<_, _>>()?,
            _ => self
                .text
                .trim_matches(|c| c == '[' || c == ']')
                .split(',')
                .map(|s| s.trim().trim_matches('"').to_string())
                .filter(|s| !s.is_empty())
                .collect(),
        };
        let kinds = names
            .iter()
            .map(|n| {
                ControllerKind::from_key(n).ok_or_else(|| ValueError::UnknownController(n.clone()))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Value::Controllers(kinds))
    }
}

/// The value text `v` of an override of `key`, in the key's shape.
fn parse_value(key: Key, v: &str) -> Result<Value, ValueError> {
    let shape = if key.elem.is_some() {
        Shape::Number
    } else {
        key.param.shape
    };
    let t = ValueText::new(v, shape);
    match shape {
        Shape::Number => t.as_number(),
        Shape::Pair => t.as_pair(),
        Shape::Count => match &t.toml {
            Some(toml::Value::Integer(i)) if *i >= 0 => Ok(Value::Count(*i as usize)),
            _ => Err(t.expected()),
        },
        Shape::Text => match &t.toml {
            Some(toml::Value::String(s)) => Ok(Value::Text(s.clone())),
            _ => Ok(Value::Text(v.to_string())),
        },
        Shape::Bool => match v {
            "true" | "on" | "1" => Ok(Value::Bool(true)),
            "false" | "off" | "0" => Ok(Value::Bool(false)),
            _ => Err(t.expected()),
        },
        Shape::Controllers => t.as_controllers(),
    }
}

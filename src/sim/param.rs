//! What each key of a preset table is: its shape, unit, allowed range, what absent means, a
//! one-line doc, and whether the workbench may change it live. The rows stand beside the types
//! they describe (each table's `rows()`); [`crate::schema`] gathers them into the one registry
//! that validation, tuning, `--set` and the docs read, and reads and writes the values through
//! serde, so a row holds no accessor of its own.

/// What kind of value a key holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// One finite number.
    Number,
    /// `[joint 1, joint 2]`, two finite numbers.
    Pair,
    /// A whole number ≥ 0.
    Count,
    /// A text.
    Text,
    /// A list of controller names.
    Controllers,
    /// `true` or `false`.
    Bool,
}

impl Shape {
    /// How the shape is described in messages.
    pub fn expected(self) -> &'static str {
        match self {
            Shape::Number => "a number",
            Shape::Pair => "an array of 2 numbers ([joint 1, joint 2])",
            Shape::Count => "a whole number >= 0",
            Shape::Text => "a string",
            Shape::Controllers => "an array of controller names",
            Shape::Bool => "true or false",
        }
    }
}

/// The values a key accepts (beyond its shape). Every number must also be finite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Range {
    /// Any finite number.
    Any,
    /// x > 0.
    Positive,
    /// x ≥ 0.
    NonNegative,
    /// 0 < x ≤ max.
    UpTo(f64),
    /// lo ≤ x ≤ hi.
    Between(f64, f64),
    /// lo ≤ x ≤ hi, whole.
    Whole(usize, usize),
    /// lo ≤ x ≤ hi, odd and whole.
    Odd(usize, usize),
    /// One of these words (a text key that names a choice; the first is the default).
    OneOf(&'static [&'static str]),
    /// Not a number (text, lists).
    None,
}

impl Range {
    /// True when `v` is allowed.
    pub fn allows(self, v: f64) -> bool {
        match self {
            Range::Any | Range::None | Range::OneOf(_) => true,
            Range::Positive => v > 0.0,
            Range::NonNegative => v >= 0.0,
            Range::UpTo(max) => v > 0.0 && v <= max,
            Range::Between(lo, hi) => v >= lo && v <= hi,
            Range::Whole(lo, hi) => v.fract() == 0.0 && v >= lo as f64 && v <= hi as f64,
            Range::Odd(lo, hi) => {
                v.fract() == 0.0 && v >= lo as f64 && v <= hi as f64 && (v as u64) % 2 == 1
            }
        }
    }
}

/// What it means when a preset leaves a key out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Absent {
    /// The key must be given (when its table is present).
    Required,
    /// Its default (the type's serde default, which the registry reads back for the docs).
    Default,
    /// Absent means absent (an optional key with no value).
    Empty,
    /// The same field of the plant (a nominal model's lengths, inertias and g0).
    FromPlant,
}

/// One key of a table.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamRow {
    /// The key within its table: `m2`, or `model.m1` for a key of a nested table.
    pub key: String,
    /// Value shape.
    pub shape: Shape,
    /// Unit (empty for none).
    pub unit: &'static str,
    /// Allowed values.
    pub range: Range,
    /// What absent means.
    pub absent: Absent,
    /// One line of documentation.
    pub doc: &'static str,
    /// Whether the workbench may change it while a run goes on.
    pub live: bool,
}

impl ParamRow {
    /// A required key of `shape`, any finite number (no range for text, lists and switches).
    pub fn new(key: &str, shape: Shape, doc: &'static str) -> ParamRow {
        ParamRow {
            key: key.to_string(),
            shape,
            unit: "",
            range: match shape {
                Shape::Text | Shape::Controllers | Shape::Bool => Range::None,
                _ => Range::Any,
            },
            absent: Absent::Required,
            doc,
            live: false,
        }
    }

    /// A number in `unit`, in `range`.
    pub fn number(key: &str, unit: &'static str, range: Range, doc: &'static str) -> ParamRow {
        ParamRow::new(key, Shape::Number, doc)
            .unit(unit)
            .range(range)
    }

    /// A `[joint 1, joint 2]` pair in `unit`, each in `range`.
    pub fn pair(key: &str, unit: &'static str, range: Range, doc: &'static str) -> ParamRow {
        ParamRow::new(key, Shape::Pair, doc).unit(unit).range(range)
    }

    /// The same row in `unit`.
    pub fn unit(mut self, unit: &'static str) -> ParamRow {
        self.unit = unit;
        self
    }

    /// A text key that takes one of `choices`, the first when absent.
    pub fn choice(key: &str, choices: &'static [&'static str], doc: &'static str) -> ParamRow {
        ParamRow::new(key, Shape::Text, doc)
            .range(Range::OneOf(choices))
            .or_default()
    }

    /// The same row in `range`.
    pub fn range(mut self, range: Range) -> ParamRow {
        self.range = range;
        self
    }

    /// The same row, with its type's default when absent.
    pub fn or_default(mut self) -> ParamRow {
        self.absent = Absent::Default;
        self
    }

    /// The same row with `absent`.
    pub fn absent(mut self, absent: Absent) -> ParamRow {
        self.absent = absent;
        self
    }

    /// The same row, tunable while a run goes on.
    pub fn live(mut self) -> ParamRow {
        self.live = true;
        self
    }

    /// The same row as a key of the nested table `table` (`model.m1`).
    pub fn nested(mut self, table: &str) -> ParamRow {
        self.key = format!("{table}.{}", self.key);
        self
    }
}

/// The rows of a table with the nested tables a preset may leave out (`model` of `[pid]`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TableRows {
    /// The keys, in schema order.
    pub rows: Vec<ParamRow>,
    /// Nested tables (relative to the table) that may be left out whole.
    pub optional: Vec<&'static str>,
}

impl From<Vec<ParamRow>> for TableRows {
    fn from(rows: Vec<ParamRow>) -> TableRows {
        TableRows {
            rows,
            optional: Vec::new(),
        }
    }
}

//! The parameter registry: one table of every preset key, with its path, unit, allowed range,
//! default and a one-line doc. It drives the preset schema check and validation
//! ([`crate::preset`]), the workbench's tuning panel, `--set KEY=VALUE` overrides, the property
//! tests and the README's schema table (a test keeps that table and this one equal).
//!
//! It sits above `sim`: it reads and writes a [`Scenario`] through accessors, and `sim` never
//! imports it.

use std::fmt;
use std::sync::LazyLock;

use crate::sim::ControllerKind;
use crate::sim::Scenario;
use crate::sim::fnn::MAX_P;
use crate::sim::model::ModelParams;
use crate::sim::scenario::{MAX_STEPS, PaperRow};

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
    /// lo ≤ x ≤ hi, whole.
    Whole(usize, usize),
    /// lo ≤ x ≤ hi, odd and whole.
    Odd(usize, usize),
    /// Not a number (text, lists).
    None,
}

impl Range {
    /// True when `v` is allowed.
    pub fn allows(self, v: f64) -> bool {
        match self {
            Range::Any | Range::None => true,
            Range::Positive => v > 0.0,
            Range::NonNegative => v >= 0.0,
            Range::UpTo(max) => v > 0.0 && v <= max,
            Range::Whole(lo, hi) => v.fract() == 0.0 && v >= lo as f64 && v <= hi as f64,
            Range::Odd(lo, hi) => {
                v.fract() == 0.0 && v >= lo as f64 && v <= hi as f64 && (v as u64) % 2 == 1
            }
        }
    }

    /// The allowed values in words, with `leaf` as the variable (`0 < dt_s <= 0.01`).
    pub fn describe(self, leaf: &str) -> String {
        match self {
            Range::Any => "any finite number".into(),
            Range::Positive => "> 0".into(),
            Range::NonNegative => ">= 0".into(),
            Range::UpTo(max) => format!("0 < {leaf} <= {}", crate::fmt::num(max)),
            Range::Whole(lo, hi) => format!("{lo} <= {leaf} <= {hi}"),
            Range::Odd(lo, hi) => format!("odd, {lo} <= {leaf} <= {hi}"),
            Range::None => String::new(),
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

/// A key's default.
#[derive(Clone, Debug, PartialEq)]
pub enum KeyDefault {
    /// The key must be given (when its table is present).
    Required,
    /// Absent means this value.
    Value(Value),
    /// Absent means absent (an optional key with no value).
    Absent,
    /// Absent means: the same field of the plant (the controllers' model).
    FromPlant,
}

/// A field of a model table (`computed_torque.model`, `pid.model`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum ModelField {
    M1,
    M2,
    R1,
    R2,
    J1,
    J2,
    G,
}

/// A field of a paper row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum RowField {
    Msse,
    Mse,
    Msat,
    Ts,
}

type NumGet = fn(&Scenario) -> f64;
type NumSet = fn(&mut Scenario) -> &mut f64;
type PairGet = fn(&Scenario) -> [f64; 2];
type PairSet = fn(&mut Scenario) -> &mut [f64; 2];

#[derive(Clone, Copy)]
enum Access {
    Number(NumGet, NumSet),
    Pair(PairGet, PairSet),
    Count(fn(&Scenario) -> usize, fn(&mut Scenario) -> &mut usize),
    Text(fn(&Scenario) -> &str, fn(&mut Scenario) -> &mut String),
    /// An optional text: absent is `None`; setting "" makes it absent.
    OptText(
        fn(&Scenario) -> Option<&str>,
        fn(&mut Scenario) -> &mut Option<String>,
    ),
    Controllers,
    Bool(fn(&Scenario) -> bool, fn(&mut Scenario) -> &mut bool),
    CtModel(ModelField),
    PidModel(ModelField),
    PaperTable,
    PaperRow(ControllerKind, RowField),
}

/// One preset key.
pub struct Param {
    /// Key path: `plant.m2`, `computed_torque.kp`.
    pub path: String,
    /// Value shape.
    pub shape: Shape,
    /// Unit (empty for none).
    pub unit: &'static str,
    /// Allowed values.
    pub range: Range,
    /// What absent means.
    pub default: KeyDefault,
    /// One line of documentation.
    pub doc: &'static str,
    /// Whether the workbench may change it while a run goes on.
    pub live: bool,
    /// The controllers it belongs to (empty: the plant, the run, every controller).
    pub controllers: &'static [ControllerKind],
    access: Access,
}

impl fmt::Debug for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Param").field("path", &self.path).finish()
    }
}

impl PartialEq for Param {
    fn eq(&self, other: &Self) -> bool {
        self.path == other.path
    }
}

/// The tables a preset may leave out entirely (their keys then take their defaults). Every
/// other table holding a required key is required.
pub const OPTIONAL_TABLES: &[&str] = &[
    "lab",
    "disturbance",
    "pid",
    "pid.model",
    "measures",
    "limits",
    "paper",
];

impl Param {
    /// The last component of the path (`m2`).
    pub fn leaf(&self) -> &str {
        self.path.rsplit('.').next().unwrap_or(&self.path)
    }

    /// The table the key is in (`plant`; empty at the top level).
    pub fn table(&self) -> &str {
        self.path.rsplit_once('.').map_or("", |(t, _)| t)
    }

    /// The allowed values in words.
    pub fn allowed(&self) -> String {
        self.range.describe(self.leaf())
    }

    /// Its value in `s`.
    pub fn get(&self, s: &Scenario) -> Value {
        match self.access {
            Access::Number(g, _) => Value::Number(g(s)),
            Access::Pair(g, _) => Value::Pair(g(s)),
            Access::Count(g, _) => Value::Count(g(s)),
            Access::Text(g, _) => Value::Text(g(s).to_string()),
            Access::OptText(g, _) => g(s).map_or(Value::Absent, |t| Value::Text(t.to_string())),
            Access::Controllers => Value::Controllers(s.lab.controllers.clone()),
            Access::Bool(g, _) => Value::Bool(g(s)),
            Access::CtModel(f) => model_get(&s.ctl.computed_torque.model, f),
            Access::PidModel(f) => s
                .ctl
                .pid
                .model
                .as_ref()
                .map_or(Value::Absent, |m| model_get(m, f)),
            Access::PaperTable => match s.paper.as_ref().and_then(|p| p.table) {
                Some(t) => Value::Count(t as usize),
                None => Value::Absent,
            },
            Access::PaperRow(kind, f) => s
                .paper
                .as_ref()
                .and_then(|p| p.rows.get(kind))
                .map_or(Value::Absent, |r| row_get(r, f)),
        }
    }

    /// Sets its value in `s`. Fails (saying why) when the value has the wrong shape, or the
    /// key's table does not exist in `s` (a paper row of a preset without one).
    pub fn set(&self, s: &mut Scenario, v: Value) -> Result<(), String> {
        let wrong = || format!("expected {}", self.shape.expected());
        match (self.access, v) {
            (Access::Number(_, set), Value::Number(x)) => *set(s) = x,
            (Access::Pair(_, set), Value::Pair(x)) => *set(s) = x,
            (Access::Count(_, set), Value::Count(x)) => *set(s) = x,
            (Access::Count(_, set), Value::Number(x)) if x.fract() == 0.0 && x >= 0.0 => {
                *set(s) = x as usize
            }
            (Access::Text(_, set), Value::Text(x)) => *set(s) = x,
            (Access::OptText(_, set), Value::Text(x)) => *set(s) = (!x.is_empty()).then_some(x),
            (Access::Controllers, Value::Controllers(k)) => s.lab.controllers = k,
            (Access::Bool(_, set), Value::Bool(b)) => *set(s) = b,
            (Access::CtModel(f), Value::Number(x)) => {
                model_set(&mut s.ctl.computed_torque.model, f, x)
            }
            (Access::PidModel(f), Value::Number(x)) => {
                let base = s.ctl.computed_torque.model;
                model_set(s.ctl.pid.model.get_or_insert(base), f, x)
            }
            (Access::PaperTable, Value::Count(x)) => {
                paper(s)?.table = Some(u32::try_from(x).map_err(|_| "too large".to_string())?)
            }
            (Access::PaperTable, Value::Number(x)) if x.fract() == 0.0 && x >= 0.0 => {
                paper(s)?.table = Some(x as u32)
            }
            (Access::PaperRow(kind, f), v) => {
                let p = paper(s)?;
                let Some(row) = p.rows.get_mut(kind) else {
                    return Err(format!("this preset has no [paper.{}] table", kind.key()));
                };
                match (f, v) {
                    (RowField::Ts, Value::Number(x)) => row.ts = x,
                    (RowField::Msse, Value::Pair(x)) => row.msse = x,
                    (RowField::Mse, Value::Pair(x)) => row.mse = x,
                    (RowField::Msat, Value::Pair(x)) => row.msat = x,
                    _ => return Err(wrong()),
                }
            }
            _ => return Err(wrong()),
        }
        Ok(())
    }

    /// The numbers of its value in `s` with their key paths (`kp[1]`, `kp[2]` for a pair), for
    /// range checks. Absent optional keys have none.
    pub fn numbers(&self, s: &Scenario) -> Vec<(String, f64)> {
        match self.get(s) {
            Value::Number(v) => vec![(self.path.clone(), v)],
            Value::Pair(p) => (0..2)
                .map(|i| (format!("{}[{}]", self.path, i + 1), p[i]))
                .collect(),
            Value::Count(n) => vec![(self.path.clone(), n as f64)],
            _ => Vec::new(),
        }
    }
}

fn paper(s: &mut Scenario) -> Result<&mut crate::sim::scenario::PaperRef, String> {
    s.paper
        .as_mut()
        .ok_or_else(|| "this preset has no [paper] table".to_string())
}

fn model_get(m: &ModelParams, f: ModelField) -> Value {
    let v = match f {
        ModelField::M1 => Some(m.m1),
        ModelField::M2 => Some(m.m2),
        ModelField::R1 => m.r1,
        ModelField::R2 => m.r2,
        ModelField::J1 => m.j1,
        ModelField::J2 => m.j2,
        ModelField::G => m.g,
    };
    v.map_or(Value::Absent, Value::Number)
}

fn model_set(m: &mut ModelParams, f: ModelField, x: f64) {
    match f {
        ModelField::M1 => m.m1 = x,
        ModelField::M2 => m.m2 = x,
        ModelField::R1 => m.r1 = Some(x),
        ModelField::R2 => m.r2 = Some(x),
        ModelField::J1 => m.j1 = Some(x),
        ModelField::J2 => m.j2 = Some(x),
        ModelField::G => m.g = Some(x),
    }
}

fn row_get(r: &PaperRow, f: RowField) -> Value {
    match f {
        RowField::Msse => Value::Pair(r.msse),
        RowField::Mse => Value::Pair(r.mse),
        RowField::Msat => Value::Pair(r.msat),
        RowField::Ts => Value::Number(r.ts),
    }
}

const FF_FZ: &[ControllerKind] = &[ControllerKind::FuzzyFnn, ControllerKind::Fuzzy];
const FF: &[ControllerKind] = &[ControllerKind::FuzzyFnn];
const CT: &[ControllerKind] = &[ControllerKind::ComputedTorque];
const PID: &[ControllerKind] = &[ControllerKind::Pid];
const CT_PID: &[ControllerKind] = &[ControllerKind::ComputedTorque, ControllerKind::Pid];

struct B(Param);

impl B {
    fn new(path: &str, shape: Shape, access: Access) -> B {
        B(Param {
            path: path.to_string(),
            shape,
            unit: "",
            range: if matches!(shape, Shape::Text | Shape::Controllers | Shape::Bool) {
                Range::None
            } else {
                Range::Any
            },
            default: KeyDefault::Required,
            doc: "",
            live: false,
            controllers: &[],
            access,
        })
    }
    fn num(path: &str, get: NumGet, set: NumSet) -> B {
        B::new(path, Shape::Number, Access::Number(get, set))
    }
    fn pair(path: &str, get: PairGet, set: PairSet) -> B {
        B::new(path, Shape::Pair, Access::Pair(get, set))
    }
    fn unit(mut self, u: &'static str) -> B {
        self.0.unit = u;
        self
    }
    fn range(mut self, r: Range) -> B {
        self.0.range = r;
        self
    }
    fn default(mut self, d: Value) -> B {
        self.0.default = KeyDefault::Value(d);
        self
    }
    fn default_is(mut self, d: KeyDefault) -> B {
        self.0.default = d;
        self
    }
    fn doc(mut self, d: &'static str) -> B {
        self.0.doc = d;
        self
    }
    fn live(mut self) -> B {
        self.0.live = true;
        self
    }
    fn of(mut self, c: &'static [ControllerKind]) -> B {
        self.0.controllers = c;
        self
    }
}

fn model_keys(
    out: &mut Vec<Param>,
    table: &str,
    access: fn(ModelField) -> Access,
    of: &'static [ControllerKind],
) {
    use ModelField::*;
    let fields: [(&str, ModelField, &str, Range, &'static str); 7] = [
        ("m1", M1, "kg", Range::Positive, "believed m1"),
        ("m2", M2, "kg", Range::Positive, "believed m2"),
        ("r1", R1, "m", Range::Positive, "believed r1"),
        ("r2", R2, "m", Range::Positive, "believed r2"),
        ("j1", J1, "kg·m²", Range::NonNegative, "believed J1"),
        ("j2", J2, "kg·m²", Range::NonNegative, "believed J2"),
        ("g", G, "m/s²", Range::NonNegative, "believed g0"),
    ];
    for (leaf, f, unit, range, doc) in fields {
        let mut b = B::new(&format!("{table}.{leaf}"), Shape::Number, access(f))
            .unit(unit)
            .range(range)
            .doc(doc)
            .of(of);
        b = if matches!(f, M1 | M2) {
            b.live()
        } else {
            b.default_is(KeyDefault::FromPlant)
        };
        out.push(b.0);
    }
}

fn build() -> Vec<Param> {
    use Value::{Number as N, Pair as P};
    let mut v: Vec<B> = vec![
        B::new(
            "name",
            Shape::Text,
            Access::Text(|s| &s.name, |s| &mut s.name),
        )
        .doc("short human name"),
        B::new(
            "description",
            Shape::Text,
            Access::Text(|s| &s.description, |s| &mut s.description),
        )
        .default(Value::Text(String::new()))
        .doc("what the case is and how its parameters were chosen"),
        B::num("sim.dt_s", |s| s.sim.dt_s, |s| &mut s.sim.dt_s)
            .unit("s")
            .range(Range::UpTo(0.01))
            .doc("sample time of controllers and integrator"),
        B::num(
            "sim.duration_s",
            |s| s.sim.duration_s,
            |s| &mut s.sim.duration_s,
        )
        .unit("s")
        .range(Range::UpTo(3600.0))
        .doc("length of the run"),
        B::num("plant.m1", |s| s.plant.m1, |s| &mut s.plant.m1)
            .unit("kg")
            .range(Range::Positive)
            .live()
            .doc("mass at the end of link 1"),
        B::num("plant.m2", |s| s.plant.m2, |s| &mut s.plant.m2)
            .unit("kg")
            .range(Range::Positive)
            .live()
            .doc("mass at the end of link 2, payload included"),
        B::num("plant.r1", |s| s.plant.r1, |s| &mut s.plant.r1)
            .unit("m")
            .range(Range::Positive)
            .live()
            .doc("length of link 1"),
        B::num("plant.r2", |s| s.plant.r2, |s| &mut s.plant.r2)
            .unit("m")
            .range(Range::Positive)
            .live()
            .doc("length of link 2"),
        B::num("plant.j1", |s| s.plant.j1, |s| &mut s.plant.j1)
            .unit("kg·m²")
            .range(Range::NonNegative)
            .live()
            .doc("joint-side inertia of joint 1"),
        B::num("plant.j2", |s| s.plant.j2, |s| &mut s.plant.j2)
            .unit("kg·m²")
            .range(Range::NonNegative)
            .live()
            .doc("joint-side inertia of joint 2"),
        B::num("plant.g", |s| s.plant.g, |s| &mut s.plant.g)
            .unit("m/s²")
            .range(Range::NonNegative)
            .default(N(9.81))
            .live()
            .doc("gravitational acceleration g0"),
        B::num(
            "plant.tau_max",
            |s| s.plant.tau_max,
            |s| &mut s.plant.tau_max,
        )
        .unit("N·m")
        .range(Range::Positive)
        .default(N(300.0))
        .live()
        .doc("torque limit of each joint: applied torques are clamped to ±tau_max"),
        B::new("lab.controllers", Shape::Controllers, Access::Controllers)
            .default(Value::Controllers(ControllerKind::PAPER.to_vec()))
            .doc("the controllers run in lockstep on identical plants (a set)"),
        B::pair(
            "initial.q_rad",
            |s| s.initial.q_rad,
            |s| &mut s.initial.q_rad,
        )
        .unit("rad")
        .doc("q(0)"),
        B::pair(
            "initial.dq_rad_s",
            |s| s.initial.dq_rad_s,
            |s| &mut s.initial.dq_rad_s,
        )
        .unit("rad/s")
        .default(P([0.0; 2]))
        .doc("q̇(0)"),
        B::pair(
            "trajectory.amplitude_rad",
            |s| s.trajectory.amplitude_rad,
            |s| &mut s.trajectory.amplitude_rad,
        )
        .unit("rad")
        .doc("qd_i = offset_i + amplitude_i sin(omega_i t + phase_i)"),
        B::pair(
            "trajectory.omega_rad_s",
            |s| s.trajectory.omega_rad_s,
            |s| &mut s.trajectory.omega_rad_s,
        )
        .unit("rad/s")
        .doc("angular frequency of the reference"),
        B::pair(
            "trajectory.phase_rad",
            |s| s.trajectory.phase_rad,
            |s| &mut s.trajectory.phase_rad,
        )
        .unit("rad")
        .doc("phase of the reference"),
        B::pair(
            "trajectory.offset_rad",
            |s| s.trajectory.offset_rad,
            |s| &mut s.trajectory.offset_rad,
        )
        .unit("rad")
        .default(P([0.0; 2]))
        .doc("constant offset of the reference"),
        B::num(
            "disturbance.b",
            |s| s.disturbance.b,
            |s| &mut s.disturbance.b,
        )
        .unit("N·m·s/rad²")
        .default(N(0.0))
        .live()
        .doc("gain of D = [b q1 q̇1 sin t ; b q2 q̇2 cos t] (paper eq. 15); 0 is none"),
        B::pair(
            "computed_torque.kp",
            |s| s.ctl.computed_torque.kp,
            |s| &mut s.ctl.computed_torque.kp,
        )
        .unit("1/s²")
        .range(Range::NonNegative)
        .live()
        .of(CT)
        .doc("computed-torque position gain per joint"),
        B::pair(
            "computed_torque.kv",
            |s| s.ctl.computed_torque.kv,
            |s| &mut s.ctl.computed_torque.kv,
        )
        .unit("1/s")
        .range(Range::NonNegative)
        .live()
        .of(CT)
        .doc("computed-torque velocity gain per joint"),
    ];
    let mut out: Vec<Param> = v.drain(..).map(|b| b.0).collect();
    model_keys(&mut out, "computed_torque.model", Access::CtModel, CT_PID);
    let pid_default = crate::sim::controller::pid::PidParams::default();
    let mut more: Vec<B> = vec![
        B::pair("pid.kp", |s| s.ctl.pid.kp, |s| &mut s.ctl.pid.kp)
            .unit("N·m/rad")
            .range(Range::NonNegative)
            .default(P(pid_default.kp))
            .live()
            .of(PID)
            .doc("PID proportional gain per joint"),
        B::pair("pid.ki", |s| s.ctl.pid.ki, |s| &mut s.ctl.pid.ki)
            .unit("N·m/(rad·s)")
            .range(Range::NonNegative)
            .default(P(pid_default.ki))
            .live()
            .of(PID)
            .doc("PID integral gain per joint (no integration while the joint is clamped)"),
        B::pair("pid.kd", |s| s.ctl.pid.kd, |s| &mut s.ctl.pid.kd)
            .unit("N·m·s/rad")
            .range(Range::NonNegative)
            .default(P(pid_default.kd))
            .live()
            .of(PID)
            .doc("PID derivative gain per joint"),
    ];
    out.extend(more.drain(..).map(|b| b.0));
    let first_pid_model = out.len();
    model_keys(&mut out, "pid.model", Access::PidModel, PID);
    for p in &mut out[first_pid_model..] {
        // The whole table is optional: absent, the computed-torque model serves.
        p.live = false;
        if p.default == KeyDefault::Required {
            p.doc = if p.leaf() == "m1" {
                "believed m1 (the table is optional: computed_torque.model when absent)"
            } else {
                "believed m2"
            };
        }
    }
    let mut more: Vec<B> =
        vec![
        B::num("fuzzy.ge", |s| s.ctl.fuzzy.ge, |s| &mut s.ctl.fuzzy.ge)
            .unit("1/rad")
            .range(Range::Positive)
            .live()
            .of(FF_FZ)
            .doc("input scaling of em: em = ±1/Ge is the edge of the universe"),
        B::num("fuzzy.gde", |s| s.ctl.fuzzy.gde, |s| &mut s.ctl.fuzzy.gde)
            .unit("s/rad")
            .range(Range::Positive)
            .live()
            .of(FF_FZ)
            .doc("input scaling of ėm"),
        B::num("fuzzy.gu", |s| s.ctl.fuzzy.gu, |s| &mut s.ctl.fuzzy.gu)
            .unit("N·m")
            .range(Range::Positive)
            .live()
            .of(FF_FZ)
            .doc("output scaling: the largest fuzzy torque"),
        B::new(
            "fuzzy.labels",
            Shape::Count,
            Access::Count(|s| s.ctl.fuzzy.labels, |s| &mut s.ctl.fuzzy.labels),
        )
        .range(Range::Odd(3, 99))
        .default(Value::Count(7))
        .of(FF_FZ)
        .doc("labels per input (NB NM NS ZO PS PM PB for 7); not used with fuzzy.file"),
        B::new(
            "fuzzy.file",
            Shape::Text,
            Access::OptText(|s| s.ctl.fuzzy.file.as_deref(), |s| &mut s.ctl.fuzzy.file),
        )
        .default_is(KeyDefault::Absent)
        .of(FF_FZ)
        .doc(
            "a Sugeno fuzzy controller file (.fll fuzzylite, .fis MATLAB) used instead of the \
             built-in table, relative to the preset's folder (with --set: to the current folder); \
             ge, gde, gu then only give k1, k2 of the FNN learning law",
        ),
        B::new(
            "fuzzy.file_digest",
            Shape::Text,
            Access::OptText(
                |s| s.ctl.fuzzy.file_digest.as_deref(),
                |s| &mut s.ctl.fuzzy.file_digest,
            ),
        )
        .default_is(KeyDefault::Absent)
        .of(FF_FZ)
        .doc(
            "fnv1a64: and 16 hex digits, the digest of fuzzy.file's bytes, filled in when armlab \
             reads it; given (exports, journals and saved presets give it), a file whose bytes \
             differ is refused",
        ),
        B::new(
            "fnn.p",
            Shape::Count,
            Access::Count(|s| s.ctl.fnn.p, |s| &mut s.ctl.fnn.p),
        )
        .range(Range::Whole(2, MAX_P))
        .of(FF)
        .doc("Gaussian memberships per FNN input (p² rules)"),
        B::pair(
            "fnn.input_scale",
            |s| s.ctl.fnn.input_scale,
            |s| &mut s.ctl.fnn.input_scale,
        )
        .range(Range::Positive)
        .of(FF)
        .doc("FNN inputs x1 = s1·em, x2 = s2·ėm"),
        B::pair(
            "fnn.centre_span",
            |s| s.ctl.fnn.centre_span,
            |s| &mut s.ctl.fnn.centre_span,
        )
        .range(Range::NonNegative)
        .of(FF)
        .doc("initial centres evenly on ±centre_span (scaled units)"),
        B::pair("fnn.width", |s| s.ctl.fnn.width, |s| &mut s.ctl.fnn.width)
            .range(Range::Positive)
            .of(FF)
            .doc("initial widths σ (scaled units)"),
        B::num("fnn.weight0", |s| s.ctl.fnn.weight0, |s| &mut s.ctl.fnn.weight0)
            .unit("rad")
            .default(N(0.0))
            .of(FF)
            .doc("initial rule weight"),
        B::num("fnn.eta_w", |s| s.ctl.fnn.eta_w, |s| &mut s.ctl.fnn.eta_w)
            .range(Range::NonNegative)
            .live()
            .of(FF)
            .doc("normalised learning rate of the weights, μw = eta_w / k1²"),
        B::num("fnn.eta_m", |s| s.ctl.fnn.eta_m, |s| &mut s.ctl.fnn.eta_m)
            .range(Range::NonNegative)
            .live()
            .of(FF)
            .doc("normalised learning rate of the centres"),
        B::num(
            "fnn.eta_sigma",
            |s| s.ctl.fnn.eta_sigma,
            |s| &mut s.ctl.fnn.eta_sigma,
        )
        .range(Range::NonNegative)
        .live()
        .of(FF)
        .doc("normalised learning rate of the widths"),
        B::num(
            "fnn.sigma_min",
            |s| s.ctl.fnn.sigma_min,
            |s| &mut s.ctl.fnn.sigma_min,
        )
        .range(Range::Positive)
        .live()
        .of(FF)
        .doc("floor of the widths (scaled units)"),
        B::new(
            "fnn.enabled",
            Shape::Bool,
            Access::Bool(|s| s.ctl.fnn.enabled, |s| &mut s.ctl.fnn.enabled),
        )
        .default(Value::Bool(true))
        .live()
        .of(FF)
        .doc("the compensator on; off, τfn = 0 and nothing learns (the workbench's f key)"),
        B::num(
            "measures.steady_window_s",
            |s| s.measures.steady_window_s,
            |s| &mut s.measures.steady_window_s,
        )
        .unit("s")
        .range(Range::Positive)
        .default(N(10.0))
        .doc("msse is the largest |e| over the last steady_window_s of the run"),
        B::num(
            "measures.band_rel",
            |s| s.measures.band_rel,
            |s| &mut s.measures.band_rel,
        )
        .range(Range::NonNegative)
        .default(N(0.02))
        .doc("settling band relative to |e(0)|"),
        B::num(
            "measures.band_msse",
            |s| s.measures.band_msse,
            |s| &mut s.measures.band_msse,
        )
        .range(Range::NonNegative)
        .default(N(1.1))
        .doc("settling band relative to msse: band = max(band_rel·|e(0)|, band_msse·msse)"),
        B::num(
            "limits.max_dq_rad_s",
            |s| s.limits.max_dq_rad_s,
            |s| &mut s.limits.max_dq_rad_s,
        )
        .unit("rad/s")
        .range(Range::Positive)
        .default(N(1e3))
        .doc("a run whose |q̇| passes this has diverged"),
        B::num(
            "limits.max_q_rad",
            |s| s.limits.max_q_rad,
            |s| &mut s.limits.max_q_rad,
        )
        .unit("rad")
        .range(Range::Positive)
        .default(N(1e3))
        .doc("a run whose |q| passes this has diverged"),
        B::new(
            "paper.source",
            Shape::Text,
            Access::Text(
                |s| s.paper.as_ref().map_or("", |p| p.source.as_str()),
                |s| {
                    &mut s
                        .paper
                        .get_or_insert_with(|| crate::sim::scenario::PaperRef {
                            source: String::new(),
                            table: None,
                            rows: crate::sim::ByController::new(),
                        })
                        .source
                },
            ),
        )
        .doc("bibliographic source of the paper's numbers"),
        B::new("paper.table", Shape::Count, Access::PaperTable)
            .range(Range::Whole(1, 99))
            .default_is(KeyDefault::Absent)
            .doc("the paper's table number, when the case is tabled"),
    ];
    out.extend(more.drain(..).map(|b| b.0));
    for &kind in ControllerKind::ALL {
        let t = format!("paper.{}", kind.key());
        let rows: [(&str, RowField, &'static str, &'static str); 4] = [
            ("msse", RowField::Msse, "rad", "the paper's msse per joint"),
            ("mse", RowField::Mse, "rad²", "the paper's mse per joint"),
            (
                "msat",
                RowField::Msat,
                "N²·m²",
                "the paper's msat per joint",
            ),
            (
                "ts",
                RowField::Ts,
                "s",
                "the paper's settling time (one figure)",
            ),
        ];
        for (leaf, f, unit, doc) in rows {
            let shape = if f == RowField::Ts {
                Shape::Number
            } else {
                Shape::Pair
            };
            out.push(
                B::new(&format!("{t}.{leaf}"), shape, Access::PaperRow(kind, f))
                    .unit(unit)
                    .range(Range::NonNegative)
                    .doc(doc)
                    .0,
            );
        }
    }
    out
}

static REGISTRY: LazyLock<Vec<Param>> = LazyLock::new(build);

/// Every preset key, in schema order.
pub fn all() -> &'static [Param] {
    &REGISTRY
}

/// The key with path `path` (no element index).
pub fn find(path: &str) -> Option<&'static Param> {
    all().iter().find(|p| p.path == path)
}

static TABLES: LazyLock<Vec<&'static str>> = LazyLock::new(build_tables);

/// Every table path the schema has (`plant`, `computed_torque.model`, `paper.fuzzy_fnn`, …).
pub fn tables() -> &'static [&'static str] {
    &TABLES
}

fn build_tables() -> Vec<&'static str> {
    let mut out: Vec<&'static str> = Vec::new();
    for p in all() {
        let mut t = p.table();
        while !t.is_empty() {
            if !out.contains(&t) {
                out.push(t);
            }
            t = t.rsplit_once('.').map_or("", |(a, _)| a);
        }
    }
    out
}

/// True when `table` may be left out (it, or a table it is in, is optional).
pub fn table_optional(table: &str) -> bool {
    let mut t = table;
    loop {
        if OPTIONAL_TABLES.contains(&t) {
            return true;
        }
        match t.rsplit_once('.') {
            Some((a, _)) => t = a,
            None => return false,
        }
    }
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
    pub fn parse(text: &str) -> Result<Key, String> {
        let (path, elem) = match text.strip_suffix(']').and_then(|t| t.rsplit_once('[')) {
            Some((p, i)) => {
                let n: usize = i
                    .parse()
                    .map_err(|_| format!("{text}: element index must be 1 or 2"))?;
                if !(1..=2).contains(&n) {
                    return Err(format!("{text}: element index must be 1 or 2"));
                }
                (p, Some(n - 1))
            }
            None => (text, None),
        };
        let Some(param) = find(path) else {
            let mut m = format!("unknown key {path}");
            if let Some(s) = suggest(path, all().iter().map(|p| p.path.as_str())) {
                m.push_str(&format!("; did you mean {s}?"));
            }
            return Err(m);
        };
        if elem.is_some() && param.shape != Shape::Pair {
            return Err(format!("{path} is not a [joint 1, joint 2] pair"));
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
    pub fn set_number(&self, s: &mut Scenario, v: f64) -> Result<(), String> {
        match (self.param.shape, self.elem) {
            (Shape::Pair, Some(i)) => {
                let Value::Pair(mut p) = self.param.get(s) else {
                    return Err("absent".into());
                };
                p[i] = v;
                self.param.set(s, Value::Pair(p))
            }
            (Shape::Count, None) => self.param.set(s, Value::Number(v)),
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
    pub fn parse(arg: &str) -> Result<Override, String> {
        let Some((k, v)) = arg.split_once('=') else {
            return Err("expected KEY=VALUE".into());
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
    pub fn apply(&self, s: &mut Scenario) -> Result<(), String> {
        match (&self.value, self.key.elem) {
            (Value::Number(x), Some(_)) => self.key.set_number(s, *x),
            (v, _) => self.key.param.set(s, v.clone()),
        }
    }
}

fn parse_value(key: Key, v: &str) -> Result<Value, String> {
    let shape = if key.elem.is_some() {
        Shape::Number
    } else {
        key.param.shape
    };
    let toml_value = || -> Option<toml::Value> {
        toml::from_str::<toml::Table>(&format!("v = {v}"))
            .ok()
            .and_then(|mut t| t.remove("v"))
    };
    let number = |x: &toml::Value| match x {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    };
    // What the value is, when it is TOML at all: a date-time is "a date-time", not a map.
    let found = toml_value().map(|x| match x {
        toml::Value::Datetime(_) => "a date-time",
        toml::Value::String(_) => "a string",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
        toml::Value::Integer(_) | toml::Value::Float(_) => "a number",
    });
    let expected = || match found {
        Some(w) if w != "a number" => format!("expected {}, found {w}", shape.expected()),
        _ => format!("expected {}", shape.expected()),
    };
    match shape {
        Shape::Number => {
            // Rust's own float syntax too (`1e3`, `inf`, `nan` are refused later by range).
            let x = toml_value()
                .as_ref()
                .and_then(number)
                .or_else(|| v.parse::<f64>().ok())
                .ok_or_else(expected)?;
            Ok(Value::Number(x))
        }
        Shape::Pair => match toml_value() {
            Some(toml::Value::Array(a)) if a.len() == 2 => {
                let (Some(x), Some(y)) = (number(&a[0]), number(&a[1])) else {
                    return Err(expected());
                };
                Ok(Value::Pair([x, y]))
            }
            Some(toml::Value::Array(a)) => {
                Err(format!("{} (got {} elements)", expected(), a.len()))
            }
            _ => Err(expected()),
        },
        Shape::Count => match toml_value() {
            Some(toml::Value::Integer(i)) if i >= 0 => Ok(Value::Count(i as usize)),
            _ => Err(expected()),
        },
        Shape::Text => match toml_value() {
            Some(toml::Value::String(s)) => Ok(Value::Text(s)),
            _ => Ok(Value::Text(v.to_string())),
        },
        Shape::Bool => match v {
            "true" | "on" | "1" => Ok(Value::Bool(true)),
            "false" | "off" | "0" => Ok(Value::Bool(false)),
            _ => Err(expected()),
        },
        Shape::Controllers => {
            let names: Vec<String> = match toml_value() {
                Some(toml::Value::Array(a)) => a
                    .iter()
                    .map(|x| x.as_str().map(str::to_string).ok_or_else(expected))
                    .collect::<Result<_, _>>()?,
                _ => v
                    .trim_matches(|c| c == '[' || c == ']')
                    .split(',')
                    .map(|s| s.trim().trim_matches('"').to_string())
                    .filter(|s| !s.is_empty())
                    .collect(),
            };
            let kinds = names
                .iter()
                .map(|n| {
                    ControllerKind::from_key(n).ok_or_else(|| {
                        format!(
                            "unknown controller `{n}` (known: {})",
                            ControllerKind::keys()
                        )
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            Ok(Value::Controllers(kinds))
        }
    }
}

/// Every out-of-range value of a scenario, in schema order: each number against its key's
/// range, plus the rules that tie keys together (the step count, the controller set).
pub fn check(s: &Scenario) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for p in all() {
        for (path, v) in p.numbers(s) {
            let allowed = p.allowed();
            if !v.is_finite() {
                out.push((
                    path,
                    format!(
                        "{} is not a finite number (allowed: {allowed})",
                        crate::fmt::num(v)
                    ),
                ));
            } else if !p.range.allows(v) {
                out.push((
                    path,
                    format!(
                        "{} is out of range (allowed: {allowed})",
                        crate::fmt::num(v)
                    ),
                ));
            }
        }
        if p.path == "sim.duration_s" {
            let (dt, t) = (s.sim.dt_s, s.sim.duration_s);
            if dt > 0.0 && t > 0.0 && dt.is_finite() && t.is_finite() {
                // Both in range on their own; together they must make a run of sane length.
                let n = t / dt;
                if !(0.5..=MAX_STEPS as f64).contains(&n) {
                    out.push((
                        p.path.clone(),
                        format!(
                            "{} s at dt_s = {} s is {n:.3e} steps \
                             (allowed: 1 <= duration_s / dt_s <= {MAX_STEPS})",
                            crate::fmt::num(t),
                            crate::fmt::num(dt)
                        ),
                    ));
                }
            }
        }
        if p.path == "lab.controllers" {
            let k = &s.lab.controllers;
            if k.is_empty() {
                out.push((
                    p.path.clone(),
                    format!(
                        "the set is empty (allowed: one or more of {})",
                        ControllerKind::keys()
                    ),
                ));
            }
            for (i, a) in k.iter().enumerate() {
                if k[..i].contains(a) {
                    out.push((p.path.clone(), format!("`{a}` is listed twice")));
                }
            }
        }
    }
    out
}

/// The README's preset-schema table, generated from the registry (a test keeps the README's
/// copy equal to this).
pub fn markdown_table() -> String {
    let mut s =
        String::from("| key | unit | allowed | default | meaning |\n|---|---|---|---|---|\n");
    for p in all() {
        let default = match &p.default {
            KeyDefault::Required => "required".to_string(),
            KeyDefault::Value(v) => format!("`{v}`"),
            KeyDefault::Absent => "absent".to_string(),
            KeyDefault::FromPlant => "the plant's".to_string(),
        };
        let allowed = match p.shape {
            Shape::Text => "text".to_string(),
            Shape::Controllers => ControllerKind::ALL
                .iter()
                .map(|k| format!("`{}`", k.key()))
                .collect::<Vec<_>>()
                .join(" "),
            Shape::Pair => format!("[j1, j2], each {}", p.allowed()),
            Shape::Bool => "true, false".to_string(),
            _ => p.allowed(),
        };
        let live = if p.live { " (tunable live)" } else { "" };
        let cell = |t: &str| t.replace('|', "\\|");
        s.push_str(&format!(
            "| `{}` | {} | {} | {} | {}{} |\n",
            p.path,
            cell(p.unit),
            cell(&allowed),
            cell(&default),
            cell(p.doc),
            live
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nominal() -> Scenario {
        crate::preset::parse(crate::preset::builtin("nominal").unwrap()).unwrap()
    }

    #[test]
    fn paths_are_unique() {
        let mut p: Vec<_> = all().iter().map(|p| p.path.as_str()).collect();
        let n = p.len();
        p.sort();
        p.dedup();
        assert_eq!(p.len(), n);
    }

    #[test]
    fn keys_parse_with_elements_and_suggestions() {
        let k = Key::parse("computed_torque.kp[2]").unwrap();
        assert_eq!(
            (k.param.path.as_str(), k.elem),
            ("computed_torque.kp", Some(1))
        );
        assert_eq!(k.path(), "computed_torque.kp[2]");
        let e = Key::parse("plant.mm2").unwrap_err();
        assert!(e.contains("did you mean plant.m2"), "{e}");
        assert!(Key::parse("plant.m2[1]").unwrap_err().contains("not a"));
        assert!(Key::parse("fuzzy.ge[3]").unwrap_err().contains("1 or 2"));
    }

    #[test]
    fn overrides_take_every_shape() {
        let mut s = nominal();
        for arg in [
            "plant.m2=6",
            "computed_torque.kv=[1, 2.5]",
            "computed_torque.kp[2]=300",
            "fnn.p=4",
            "name=hello",
            "lab.controllers=fuzzy,pid",
        ] {
            Override::parse(arg).unwrap().apply(&mut s).unwrap();
        }
        assert_eq!(s.plant.m2, 6.0);
        assert_eq!(s.ctl.computed_torque.kv, [1.0, 2.5]);
        assert_eq!(s.ctl.computed_torque.kp[1], 300.0);
        assert_eq!(s.ctl.fnn.p, 4);
        assert_eq!(s.name, "hello");
        assert_eq!(
            s.lab.controllers,
            [ControllerKind::Fuzzy, ControllerKind::Pid]
        );
        assert_eq!(
            Override::parse("plant.m2=abc").unwrap_err(),
            "expected a number"
        );
        assert!(
            Override::parse("fnn.width=[1]")
                .unwrap_err()
                .contains("got 1")
        );
        assert!(
            Override::parse("lab.controllers=lqr")
                .unwrap_err()
                .contains("unknown")
        );
        assert!(
            Override::parse("plant.m2")
                .unwrap_err()
                .contains("KEY=VALUE")
        );
    }

    #[test]
    fn every_number_has_a_range_and_every_key_a_doc() {
        for p in all() {
            assert!(!p.doc.is_empty(), "{} has no doc", p.path);
            if matches!(p.shape, Shape::Number | Shape::Pair | Shape::Count) {
                assert_ne!(p.range, Range::None, "{}", p.path);
            }
        }
    }

    #[test]
    fn the_defaults_are_the_parsers() {
        // A preset with every optional key left out reads back each registry default.
        let minimal = r#"
name = "x"
[sim]
dt_s = 0.001
duration_s = 1.0
[plant]
m1 = 0.5
m2 = 1.5
r1 = 1.0
r2 = 0.8
j1 = 5.0
j2 = 5.0
[initial]
q_rad = [0.2, 0.2]
[trajectory]
amplitude_rad = [0.7, 0.5]
omega_rad_s = [1.0, 1.0]
phase_rad = [0.0, 1.0]
[computed_torque]
kp = [1.0, 1.0]
kv = [1.0, 1.0]
[computed_torque.model]
m1 = 0.5
m2 = 1.5
[fuzzy]
ge = 1.0
gde = 1.0
gu = 1.0
[fnn]
p = 3
input_scale = [1.0, 1.0]
centre_span = [1.0, 1.0]
width = [1.0, 1.0]
eta_w = 0.0
eta_m = 0.0
eta_sigma = 0.0
sigma_min = 0.1
"#;
        let s: Scenario = toml::from_str(minimal).unwrap();
        for p in all() {
            match &p.default {
                KeyDefault::Value(v) => assert_eq!(&p.get(&s), v, "{}", p.path),
                KeyDefault::Absent => assert_eq!(p.get(&s), Value::Absent, "{}", p.path),
                _ => {}
            }
        }
    }
}

//! The controllers compared, behind one small interface: [`Controller`] is what the lab steps,
//! [`Kind`] what the registry ([`super::kind`]) knows of each kind — its names, its colours, its
//! parameter table and how to build it from that table and a small [`Context`].
//!
//! Adding a controller takes one new file in `controller/` (its parameters, its state, an
//! `impl Controller` and an `impl Kind`) and one line in the registry (`sim/kind.rs`).

pub mod computed_torque;
pub mod fuzzy;
pub mod fuzzy_fnn;
pub mod pid;
pub mod smc;

use std::any::Any;
use std::fmt;

use nalgebra::Vector2;
use serde::Serialize;
use serde::de::DeserializeOwned;

use super::fuzzy::FuzzyParams;
use super::integrator::ArmState;
use super::model::ModelParams;
use super::param::TableRows;
use super::plant::{PlantParams, Trig};
use super::trajectory::Reference;

/// What a controller sees at sample k: the time, the measured state (with the trigonometry of
/// its angles, computed once per sample for the controller and the plant's first RK4 stage),
/// and the reference.
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a> {
    /// t_k = k·dt (s).
    pub t: f64,
    /// q, q̇ at t_k.
    pub state: &'a ArmState,
    /// sin and cos of q1, q2 and q1 + q2.
    pub trig: &'a Trig,
    /// qd, q̇d, q̈d at t_k.
    pub reference: &'a Reference,
}

/// One named per-joint signal a controller exposes (for plots, the workbench and CSV).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SignalDef {
    /// Machine name, e.g. `tau_fn`; with `csv`, the CSV columns are `<key>1_<unit>`, `<key>2_<unit>`.
    pub key: &'static str,
    /// Display name, e.g. `τfn`.
    pub label: &'static str,
    /// Unit as written in CSV column names (`rad`, `nm`, `rad_s`).
    pub unit: &'static str,
    /// Whether per-step exports carry it.
    pub csv: bool,
}

/// The most signals one controller exposes.
pub const MAX_SIGNALS: usize = 5;

/// Signal values of one sample, `[signal][joint]`, in the order of [`Controller::signals`].
pub type Signals = [[f64; 2]; MAX_SIGNALS];

/// A joint-torque controller sampled once per step. It returns the *requested* torque; the Lab
/// clamps it (in one place) and tells the controller what was applied.
pub trait Controller: fmt::Debug + Send + Sync + Any {
    /// Torque requested at sample `s` (N·m).
    fn torque(&mut self, s: &Sample<'_>) -> Vector2<f64>;

    /// The torque the plant received for the last request, after the clamp, and which joints
    /// were clamped (for anti-windup).
    fn applied(&mut self, _tau: &Vector2<f64>, _clamped: [bool; 2]) {}

    /// When the torque it just asked for at `joint` (0-based) is not finite because its fuzzy
    /// law is undefined there (an imported controller none of whose rules fires), the inputs
    /// (em, ėm) where that happened; `None` otherwise.
    fn undefined_at(&self, _joint: usize) -> Option<(f64, f64)> {
        None
    }

    /// Back to the state at t = 0, keeping the current parameters.
    fn reset(&mut self);

    /// The named signals this controller exposes, in the order [`Controller::signal_values`]
    /// writes them.
    fn signals(&self) -> &'static [SignalDef] {
        &[]
    }

    /// Writes the last sample's signal values.
    fn signal_values(&self, _out: &mut Signals) {}

    /// False once any learned or internal quantity is no longer finite.
    fn is_finite(&self) -> bool {
        true
    }

    /// For downcasting to the concrete controller (per-controller panels and figures).
    fn as_any(&self) -> &dyn Any;

    /// For downcasting mutably (the registry's retune).
    fn as_any_mut(&mut self) -> &mut dyn Any;
}

/// What every controller may read besides its own table: the plant, the sample time, and the
/// two tables the paper's structure shares between kinds — the nominal model of the arm (the
/// model-based controllers', `[computed_torque.model]`) and the fuzzy controller (`[fuzzy]`,
/// which fuzzy + FNN wraps).
#[derive(Clone, Copy, Debug)]
pub struct Context<'a> {
    /// The true plant (its parameters fill what a nominal model leaves out).
    pub plant: &'a PlantParams,
    /// Sample time of controllers and integrator (s).
    pub dt_s: f64,
    /// The arm as the model-based controllers believe it.
    pub nominal: &'a ModelParams,
    /// The PD-like fuzzy controller.
    pub fuzzy: &'a FuzzyParams,
}

/// A kind of controller, as the registry knows it: one `impl` per controller file.
pub trait Kind: Controller + Sized {
    /// Names and style.
    const INFO: Info;

    /// Its own parameter table (`[<table>]` in a preset; the registry line names the table).
    type Params: Clone + fmt::Debug + PartialEq + Serialize + DeserializeOwned + Send + Sync;

    /// The keys of its table, in schema order.
    fn rows() -> TableRows;

    /// The tables it reads besides its own (`fuzzy` for fuzzy + FNN), whose keys therefore
    /// concern it too (the tuning panel offers them when it runs).
    const READS: &'static [&'static str] = &[];

    /// The table's value when a preset leaves it out; `None` when the table is required.
    fn default_params() -> Option<Self::Params> {
        None
    }

    /// Carries into a table rebuilt from its serialised form (`new`) what serialisation leaves
    /// out of `old` (a fuzzy controller read from a file).
    fn carry(_new: &mut Self::Params, _old: &Self::Params) {}

    /// Fills in what the table leaves to the plant (a nominal model's lengths and inertias), so
    /// that the resolved preset says it explicitly.
    fn resolve(_params: &mut Self::Params, _plant: &PlantParams) {}

    /// A controller at t = 0.
    fn build(params: &Self::Params, ctx: &Context<'_>) -> Self;

    /// Takes new parameters from the next sample on, keeping what was learned or accumulated.
    fn retune(&mut self, params: &Self::Params, ctx: &Context<'_>);
}

/// What the registry shows of a kind: its names and how it is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Info {
    /// The machine name used in files, JSON and presets (`fuzzy_fnn`).
    pub key: &'static str,
    /// The human name (`fuzzy + FNN`).
    pub label: &'static str,
    /// A short name for legends (`FF`).
    pub short: &'static str,
    /// How its series are drawn.
    pub style: Style,
}

/// How one controller's series are drawn, in the workbench and in figures. Every kind differs
/// from every other in each field, so that series read apart in colour, in 16 colours, without
/// colour and in greyscale print (a test of the registry checks it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Style {
    /// The workbench's colour (true colour; the 256-colour cube nearest it otherwise).
    pub rgb: [u8; 3],
    /// The workbench's colour among the 16 ANSI colours.
    pub ansi: Ansi,
    /// The figures' colour (sRGB).
    pub figure: [u8; 3],
    /// The figures' dash pattern: on/off lengths in px at scale 1; empty is solid.
    pub dash: &'static [u32],
    /// The figures' marker shape.
    pub marker: MarkerShape,
}

/// The 16-colour palette entries the workbench uses for series.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ansi {
    /// Green.
    Green,
    /// Magenta.
    Magenta,
    /// Light blue.
    LightBlue,
    /// Yellow.
    Yellow,
    /// Light cyan.
    LightCyan,
}

/// A figure marker's outline.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MarkerShape {
    /// A circle.
    Circle,
    /// A square.
    Square,
    /// A triangle, point up.
    Triangle,
    /// A diamond.
    Diamond,
    /// A triangle, point down.
    TriangleDown,
}

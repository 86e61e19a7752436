//! The controllers compared, behind one small interface, and the one registry of their kinds.
//!
//! Adding a controller takes one new file in `controller/` (its parameters, its state and an
//! `impl Controller`) and one line in [`controller_kinds!`] below.

pub mod computed_torque;
pub mod fuzzy;
pub mod fuzzy_fnn;
pub mod pid;

use std::any::Any;
use std::fmt;

use enum_map::{Enum, EnumMap};
use nalgebra::Vector2;
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::integrator::ArmState;
use super::plant::Trig;
use super::scenario::Scenario;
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

    /// Takes the parameters of `scn` (gains, rates, model) from the next sample on, keeping what
    /// was learned or accumulated.
    fn retune(&mut self, scn: &Scenario);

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
}

/// The registry of controller kinds: variant, machine key (files, JSON, presets), display
/// label, short label (legends), and the constructor from a scenario. One line per kind; the
/// order of the lines is the order in which controllers are listed everywhere.
macro_rules! controller_kinds {
    ($($variant:ident => $key:literal, $label:literal, $short:literal, $build:path;)+) => {
        /// Which controller.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Enum)]
        pub enum ControllerKind {
            $(
                #[doc = $label]
                $variant,
            )+
        }

        impl ControllerKind {
            /// Every kind, in the one display order.
            pub const ALL: &'static [ControllerKind] = &[$(ControllerKind::$variant),+];

            /// The machine name used in files, JSON and presets (`fuzzy_fnn`, …).
            pub fn key(self) -> &'static str {
                match self { $(ControllerKind::$variant => $key),+ }
            }

            /// The human name.
            pub fn label(self) -> &'static str {
                match self { $(ControllerKind::$variant => $label),+ }
            }

            /// A short name for legends (`FF`, `CT`, …).
            pub fn short(self) -> &'static str {
                match self { $(ControllerKind::$variant => $short),+ }
            }

            /// A controller of this kind at t = 0 for `scn`.
            pub fn build(self, scn: &Scenario) -> Box<dyn Controller> {
                match self { $(ControllerKind::$variant => Box::new($build(scn))),+ }
            }
        }
    };
}

controller_kinds! {
    FuzzyFnn => "fuzzy_fnn", "fuzzy + FNN", "FF", fuzzy_fnn::FuzzyFnn::from_scenario;
    ComputedTorque => "computed_torque", "computed torque", "CT", computed_torque::ComputedTorque::from_scenario;
    Fuzzy => "fuzzy", "fuzzy", "FZ", fuzzy::FuzzyOnly::from_scenario;
    Pid => "pid", "PID", "PID", pid::Pid::from_scenario;
}

impl ControllerKind {
    /// The kind with machine name `key`.
    pub fn from_key(key: &str) -> Option<ControllerKind> {
        Self::ALL.iter().copied().find(|k| k.key() == key)
    }

    /// The machine names of every kind, comma-separated (for messages).
    pub fn keys() -> String {
        Self::ALL
            .iter()
            .map(|k| k.key())
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The paper's two, in the default order of a preset without `[lab] controllers`.
    pub const PAPER: [ControllerKind; 2] =
        [ControllerKind::FuzzyFnn, ControllerKind::ComputedTorque];
}

impl fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.key())
    }
}

impl Serialize for ControllerKind {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.key())
    }
}

impl<'de> Deserialize<'de> for ControllerKind {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        ControllerKind::from_key(&s).ok_or_else(|| {
            serde::de::Error::custom(format!(
                "unknown controller `{s}` (known: {})",
                ControllerKind::keys()
            ))
        })
    }
}

/// Per-controller data, keyed by kind: the one map type every layer uses for anything per
/// controller. Iteration is in [`ControllerKind::ALL`] order over the kinds present. Fixed
/// size, no heap: stepping through it never allocates.
#[derive(Clone, PartialEq)]
pub struct ByController<T>(EnumMap<ControllerKind, Option<T>>);

impl<T> Default for ByController<T> {
    fn default() -> Self {
        ByController(EnumMap::from_fn(|_| None))
    }
}

impl<T> ByController<T> {
    /// An empty map.
    pub fn new() -> Self {
        Self::default()
    }

    /// `f(kind)` for each of `kinds`.
    pub fn from_kinds(
        kinds: impl IntoIterator<Item = ControllerKind>,
        mut f: impl FnMut(ControllerKind) -> T,
    ) -> Self {
        let mut m = Self::default();
        for k in kinds {
            m.0[k] = Some(f(k));
        }
        m
    }

    /// The value of `kind`, if present.
    pub fn get(&self, kind: ControllerKind) -> Option<&T> {
        self.0[kind].as_ref()
    }

    /// The value of `kind`, mutably.
    pub fn get_mut(&mut self, kind: ControllerKind) -> Option<&mut T> {
        self.0[kind].as_mut()
    }

    /// Sets (or replaces) the value of `kind`.
    pub fn insert(&mut self, kind: ControllerKind, v: T) {
        self.0[kind] = Some(v);
    }

    /// Removes the value of `kind`.
    pub fn remove(&mut self, kind: ControllerKind) -> Option<T> {
        self.0[kind].take()
    }

    /// True when `kind` is present.
    pub fn contains(&self, kind: ControllerKind) -> bool {
        self.0[kind].is_some()
    }

    /// The kinds present, in display order.
    pub fn kinds(&self) -> impl Iterator<Item = ControllerKind> + '_ {
        self.0.iter().filter(|(_, v)| v.is_some()).map(|(k, _)| k)
    }

    /// The entries present, in display order.
    pub fn iter(&self) -> impl Iterator<Item = (ControllerKind, &T)> + '_ {
        self.0
            .iter()
            .filter_map(|(k, v)| v.as_ref().map(|v| (k, v)))
    }

    /// The entries present, mutably.
    pub fn iter_mut(&mut self) -> impl Iterator<Item = (ControllerKind, &mut T)> + '_ {
        self.0
            .iter_mut()
            .filter_map(|(k, v)| v.as_mut().map(|v| (k, v)))
    }

    /// The values present.
    pub fn values(&self) -> impl Iterator<Item = &T> + '_ {
        self.0.values().filter_map(Option::as_ref)
    }

    /// Number of entries present.
    pub fn len(&self) -> usize {
        self.0.values().filter(|v| v.is_some()).count()
    }

    /// True when no entry is present.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The same kinds with `f` applied to each value.
    pub fn map<U>(&self, mut f: impl FnMut(ControllerKind, &T) -> U) -> ByController<U> {
        ByController(EnumMap::from_fn(|k| self.0[k].as_ref().map(|v| f(k, v))))
    }

    /// Removes every entry.
    pub fn clear(&mut self) {
        for v in self.0.values_mut() {
            *v = None;
        }
    }
}

impl<T: fmt::Debug> fmt::Debug for ByController<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_map().entries(self.iter()).finish()
    }
}

/// As a map from machine key to value, in display order (the JSON `controllers` object).
impl<T: Serialize> Serialize for ByController<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.len()))?;
        for (k, v) in self.iter() {
            m.serialize_entry(k.key(), v)?;
        }
        m.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_round_trip_and_are_unique() {
        for &k in ControllerKind::ALL {
            assert_eq!(ControllerKind::from_key(k.key()), Some(k));
        }
        let mut keys: Vec<_> = ControllerKind::ALL.iter().map(|k| k.key()).collect();
        keys.sort();
        keys.dedup();
        assert_eq!(keys.len(), ControllerKind::ALL.len());
        assert_eq!(ControllerKind::from_key("lqr"), None);
    }

    #[test]
    fn the_map_iterates_in_display_order() {
        let m = ByController::from_kinds([ControllerKind::Pid, ControllerKind::FuzzyFnn], |k| {
            k.short()
        });
        let got: Vec<_> = m.iter().map(|(k, v)| (k, *v)).collect();
        assert_eq!(
            got,
            [
                (ControllerKind::FuzzyFnn, "FF"),
                (ControllerKind::Pid, "PID")
            ]
        );
        assert_eq!(
            serde_json::to_string(&m).unwrap(),
            r#"{"fuzzy_fnn":"FF","pid":"PID"}"#
        );
        assert_eq!(m.len(), 2);
        assert!(!m.contains(ControllerKind::ComputedTorque));
    }
}

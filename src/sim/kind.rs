//! The registry of controller kinds: one line per kind, in the order controllers are listed
//! everywhere. A line names the kind's variant, its type and its parameter table; everything
//! else — its names, its style, how it is built from its table — is the type's
//! [`Kind`](super::controller::Kind) implementation, in the kind's own file.
//!
//! From the lines this file makes the [`ControllerKind`] enum, the [`ControllerTables`] a
//! scenario holds (one table per kind, written and read as a preset's top-level tables), and
//! the dispatch from a kind to its type. [`ByController`] is the one map every layer uses for
//! anything per controller.

use std::fmt;

use enum_map::{Enum, EnumMap};
use serde::de::{self, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::controller::{Context, Controller, Info, Kind, Style};
use super::controller::{computed_torque, fuzzy, fuzzy_fnn, pid, smc};
use super::param::TableRows;
use super::plant::PlantParams;

/// The order in which the first release wrote the controller tables into presets, sidecars and
/// journals. They are written in this order, then every other table in registry order, so
/// files stay byte for byte what they were.
const FIRST_TABLES: [&str; 4] = ["computed_torque", "pid", "fuzzy", "fnn"];

/// Why a table of a scenario cannot be replaced by a TOML value
/// ([`ControllerTables::set_value`], and the schema's writes of any top-level table).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TableError {
    /// The value does not read as the table's type: serde's message, without its location
    /// (the value is no text of the user's).
    #[error("{}", .0.message())]
    Read(toml::de::Error),
    /// No controller has a table of this name.
    #[error("no table [{0}]")]
    NoTable(String),
}

macro_rules! registry {
    ($($variant:ident: $module:ident::$ty:ident, table $table:ident;)+) => {
        /// Which controller.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Enum)]
        pub enum ControllerKind {
            $(
                #[doc = concat!("[`", stringify!($module), "::", stringify!($ty), "`]")]
                $variant,
            )+
        }

        impl ControllerKind {
            /// Every kind, in the one display order.
            pub const ALL: &'static [ControllerKind] = &[$(ControllerKind::$variant),+];

            /// Its names and style.
            pub fn info(self) -> &'static Info {
                match self {
                    $(ControllerKind::$variant => &<$module::$ty as Kind>::INFO,)+
                }
            }

            /// The name of its parameter table (`fnn` for fuzzy + FNN).
            pub fn table(self) -> &'static str {
                match self {
                    $(ControllerKind::$variant => stringify!($table),)+
                }
            }

            /// The keys of its table.
            pub fn rows(self) -> TableRows {
                match self {
                    $(ControllerKind::$variant => <$module::$ty as Kind>::rows(),)+
                }
            }

            /// The tables it reads besides its own.
            pub fn reads(self) -> &'static [&'static str] {
                match self {
                    $(ControllerKind::$variant => <$module::$ty as Kind>::READS,)+
                }
            }

            /// True when a preset may leave its table out (it then takes its defaults).
            pub fn table_optional(self) -> bool {
                match self {
                    $(ControllerKind::$variant => <$module::$ty as Kind>::default_params().is_some(),)+
                }
            }

            /// A controller of this kind at t = 0.
            pub fn build(self, tables: &ControllerTables, ctx: &Context<'_>) -> Box<dyn Controller> {
                match self {
                    $(ControllerKind::$variant => {
                        Box::new(<$module::$ty as Kind>::build(&tables.$table, ctx))
                    })+
                }
            }

            /// Hands `controller` (of this kind) its table in `tables` from the next sample on.
            pub fn retune(self, controller: &mut dyn Controller, tables: &ControllerTables, ctx: &Context<'_>) {
                match self {
                    $(ControllerKind::$variant => {
                        if let Some(c) = controller.as_any_mut().downcast_mut::<$module::$ty>() {
                            c.retune(&tables.$table, ctx);
                        }
                    })+
                }
            }
        }

        /// Every kind's parameter table, one field per registry line (named as the table).
        #[derive(Clone, Debug, PartialEq)]
        pub struct ControllerTables {
            $(
                #[doc = concat!("`[", stringify!($table), "]`")]
                pub $table: <$module::$ty as Kind>::Params,
            )+
        }

        impl ControllerTables {
            /// Fills in what each table leaves to the plant.
            pub fn resolve(&mut self, plant: &PlantParams) {
                $(<$module::$ty as Kind>::resolve(&mut self.$table, plant);)+
            }

            /// Table `name` as a TOML value (`None` for a name that is no table).
            pub fn value(&self, name: &str) -> Option<Result<toml::Value, toml::ser::Error>> {
                match name {
                    $(stringify!($table) => Some(toml::Value::try_from(&self.$table)),)+
                    _ => None,
                }
            }

            /// Replaces table `name` by `value` read as its type, keeping what serialisation
            /// leaves out (a fuzzy controller read from a file).
            pub fn set_value(&mut self, name: &str, value: toml::Value) -> Result<(), TableError> {
                match name {
                    $(stringify!($table) => {
                        let mut new: <$module::$ty as Kind>::Params =
                            value.try_into().map_err(TableError::Read)?;
                        <$module::$ty as Kind>::carry(&mut new, &self.$table);
                        self.$table = new;
                        Ok(())
                    })+
                    _ => Err(TableError::NoTable(name.to_string())),
                }
            }

            /// Writes table `name` into `map`, unless it is a table added after the first
            /// release and at its default.
            fn write_table<M: SerializeMap>(&self, name: &str, map: &mut M) -> Result<(), M::Error> {
                $(
                    if name == stringify!($table) {
                        let first = FIRST_TABLES.contains(&name);
                        let default = <$module::$ty as Kind>::default_params();
                        if first || default.as_ref() != Some(&self.$table) {
                            map.serialize_entry(name, &self.$table)?;
                        }
                    }
                )+
                Ok(())
            }
        }

        /// The tables of a map being read: each at most once.
        #[derive(Default)]
        struct TablesDraft {
            $($table: Option<<$module::$ty as Kind>::Params>,)+
        }

        impl TablesDraft {
            /// Reads the value of `key` into its table; false for a key that is no table.
            fn read<'de, A: MapAccess<'de>>(&mut self, key: &str, map: &mut A) -> Result<bool, A::Error> {
                $(
                    if key == stringify!($table) {
                        if self.$table.is_some() {
                            return Err(de::Error::duplicate_field(stringify!($table)));
                        }
                        self.$table = Some(map.next_value()?);
                        return Ok(true);
                    }
                )+
                Ok(false)
            }

            /// The tables, the absent ones at their defaults; an absent required table is an
            /// error naming it.
            fn finish<E: de::Error>(self) -> Result<ControllerTables, E> {
                Ok(ControllerTables {
                    $(
                        $table: match self.$table {
                            Some(t) => t,
                            None => <$module::$ty as Kind>::default_params()
                                .ok_or_else(|| E::missing_field(stringify!($table)))?,
                        },
                    )+
                })
            }
        }

        /// Every table name, in registry order.
        const TABLES: &[&str] = &[$(stringify!($table)),+];
    };
}

registry! {
    FuzzyFnn: fuzzy_fnn::FuzzyFnn, table fnn;
    ComputedTorque: computed_torque::ComputedTorque, table computed_torque;
    Fuzzy: fuzzy::FuzzyOnly, table fuzzy;
    Pid: pid::Pid, table pid;
    Smc: smc::Smc, table smc;
}

impl ControllerKind {
    /// The paper's two, in the default order of a preset without `[lab] controllers`.
    pub const PAPER: [ControllerKind; 2] =
        [ControllerKind::FuzzyFnn, ControllerKind::ComputedTorque];

    /// The machine name used in files, JSON and presets (`fuzzy_fnn`, …).
    pub fn key(self) -> &'static str {
        self.info().key
    }

    /// The human name.
    pub fn label(self) -> &'static str {
        self.info().label
    }

    /// A short name for legends (`FF`, `CT`, …).
    pub fn short(self) -> &'static str {
        self.info().short
    }

    /// How its series are drawn.
    pub fn style(self) -> &'static Style {
        &self.info().style
    }

    /// The kind whose table is `table`.
    pub fn of_table(table: &str) -> Option<ControllerKind> {
        Self::ALL.iter().copied().find(|k| k.table() == table)
    }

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
}

impl ControllerTables {
    /// The table names in the order they are written: the first release's, then the rest in
    /// registry order.
    pub fn names() -> impl Iterator<Item = &'static str> {
        FIRST_TABLES
            .into_iter()
            .chain(TABLES.iter().copied().filter(|t| !FIRST_TABLES.contains(t)))
    }

    /// What the controllers read besides their own table, for a plant and a sample time.
    pub fn context<'a>(&'a self, plant: &'a PlantParams, dt_s: f64) -> Context<'a> {
        Context {
            plant,
            dt_s,
            nominal: &self.computed_torque.model,
            fuzzy: &self.fuzzy,
        }
    }
}

/// As the preset's top-level tables (`[computed_torque]`, `[fuzzy]`, …); flattened into the
/// scenario.
impl Serialize for ControllerTables {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(None)?;
        for name in ControllerTables::names() {
            self.write_table(name, &mut m)?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for ControllerTables {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct TablesVisitor;
        impl<'de> Visitor<'de> for TablesVisitor {
            type Value = ControllerTables;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("the controllers' tables")
            }
            fn visit_map<A: MapAccess<'de>>(
                self,
                mut map: A,
            ) -> Result<ControllerTables, A::Error> {
                let mut draft = TablesDraft::default();
                while let Some(key) = map.next_key::<String>()? {
                    if !draft.read(&key, &mut map)? {
                        let tables: Vec<&str> = ControllerTables::names().collect();
                        return Err(de::Error::custom(format!(
                            "unknown field `{key}`, expected a scenario key or a controller \
                             table ({})",
                            tables.join(", ")
                        )));
                    }
                }
                draft.finish()
            }
        }
        d.deserialize_map(TablesVisitor)
    }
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

/// From a map of machine key to value (the JSON `controllers` object); an unknown key is an
/// error naming it.
impl<'de, T: Deserialize<'de>> Deserialize<'de> for ByController<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct ByKindVisitor<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for ByKindVisitor<T> {
            type Value = ByController<T>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a map from controller to value")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<ByController<T>, A::Error> {
                let mut out = ByController::new();
                while let Some(kind) = map.next_key::<ControllerKind>()? {
                    out.insert(kind, map.next_value()?);
                }
                Ok(out)
            }
        }
        d.deserialize_map(ByKindVisitor(std::marker::PhantomData))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_is_drawn_unlike_every_other() {
        let all = ControllerKind::ALL;
        for (i, a) in all.iter().enumerate() {
            for b in &all[i + 1..] {
                let (x, y) = (a.style(), b.style());
                assert_ne!(x.rgb, y.rgb, "{a} {b}: workbench colour");
                assert_ne!(x.ansi, y.ansi, "{a} {b}: 16-colour");
                assert_ne!(x.figure, y.figure, "{a} {b}: figure colour");
                assert_ne!(x.dash, y.dash, "{a} {b}: dash");
                assert_ne!(x.marker, y.marker, "{a} {b}: marker");
                assert_ne!(a.short(), b.short(), "{a} {b}: short name");
                assert_ne!(a.table(), b.table(), "{a} {b}: table");
            }
        }
    }

    #[test]
    fn tables_are_written_in_the_first_release_order_then_the_rest() {
        let names: Vec<&str> = ControllerTables::names().collect();
        assert_eq!(&names[..4], ["computed_torque", "pid", "fuzzy", "fnn"]);
        assert_eq!(names.len(), ControllerKind::ALL.len());
        for k in ControllerKind::ALL {
            assert!(names.contains(&k.table()), "{k}");
        }
    }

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

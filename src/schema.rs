//! The parameter registry: every preset key with its path, unit, allowed range, what absent
//! means and a one-line doc. The rows stand beside the types they describe (`sim::param`); this
//! module gathers them ([`registry`]), reads and writes values by path through serde
//! ([`value`]), names keys and `--set` overrides ([`key`]), validates ([`check`]) and writes
//! the schema's documentation ([`docs`]). It drives the preset schema check
//! ([`crate::preset::text`]), the workbench's tuning panel, `--set`, the property tests and
//! docs/schema.md.

pub mod check;
pub mod docs;
pub mod key;
pub mod registry;
pub mod value;

pub use crate::sim::param::{Absent, Range, Shape};
pub use check::check;
pub use docs::markdown_table;
pub use key::{Key, KeyError, Override, OverrideError, suggest};
pub use registry::{Param, all, describe, find, table_optional, tables};
pub use value::{Value, ValueError};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::ControllerKind;
    use crate::sim::Scenario;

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
        let e = Key::parse("plant.mm2").unwrap_err().to_string();
        assert!(e.contains("did you mean plant.m2"), "{e}");
        let e = |k: &str| Key::parse(k).unwrap_err().to_string();
        assert!(e("plant.m2[1]").contains("not a"));
        assert!(e("fuzzy.ge[3]").contains("1 or 2"));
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
        let e = |arg: &str| Override::parse(arg).unwrap_err().to_string();
        assert_eq!(e("plant.m2=abc"), "expected a number");
        assert!(e("fnn.width=[1]").contains("got 1"));
        assert!(e("lab.controllers=lqr").contains("unknown"));
        assert!(e("plant.m2").contains("KEY=VALUE"));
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
    fn the_minimal_preset_passes_the_schema_and_every_default_is_there() {
        // Every optional key and table left out: the preset parser's schema check takes it,
        // and every defaulted key then reads back a value (so the docs can show it).
        let text = docs::minimal_preset();
        let s: Scenario = toml::from_str(&text).unwrap();
        assert_eq!(&s, docs::defaults());
        let checked = crate::preset::text::parse(&text);
        assert!(
            !matches!(checked, Err(crate::preset::PresetError::Syntax { .. })),
            "{checked:?}\n{text}"
        );
        for p in all().iter().filter(|p| p.absent == Absent::Default) {
            assert_ne!(p.get(&s), Value::Absent, "{}", p.path);
        }
    }

    #[test]
    fn a_value_set_by_path_reads_back_and_leaves_the_rest() {
        let base = nominal();
        for p in all() {
            let mut s = base.clone();
            let v = match p.shape {
                Shape::Number => Value::Number(0.125),
                Shape::Pair => Value::Pair([0.25, 0.5]),
                Shape::Count => Value::Count(5),
                Shape::Bool => Value::Bool(false),
                Shape::Text => match p.range {
                    Range::OneOf(words) => Value::Text(words[words.len() - 1].into()),
                    _ => Value::Text("t".into()),
                },
                Shape::Controllers => Value::Controllers(vec![ControllerKind::Pid]),
            };
            if p.set(&mut s, v.clone()).is_err() {
                // Only a paper row of a controller the preset's [paper] has no row for.
                assert!(p.path.starts_with("paper."), "{}", p.path);
                continue;
            }
            assert_eq!(p.get(&s), v, "{}", p.path);
            for q in all().iter().filter(|q| q.path != p.path) {
                let (now, was) = (q.get(&s), q.get(&base));
                // Setting a key of an absent nested table makes the table: its siblings appear.
                let sibling = q.table() == p.table() && was == Value::Absent;
                assert!(now == was || sibling, "{} changed {}", p.path, q.path);
            }
        }
    }
}

//! The registry as documentation: the preset-schema table of docs/schema.md, with each key's
//! default as serde gives it (read back from a preset that leaves every optional key out), so
//! the table cannot disagree with the parser.

use std::sync::LazyLock;

use super::registry::{Param, all, table_optional};
use super::value::Value;
use crate::sim::param::{Absent, Range, Shape};
use crate::sim::{ControllerKind, Scenario};

/// The smallest preset text: every required key of every required table with a placeholder
/// of its shape, every optional key and table left out.
pub fn minimal_preset() -> String {
    let mut top = String::new();
    let mut tables: Vec<(String, String)> = Vec::new();
    for p in all().iter().filter(|p| p.absent == Absent::Required) {
        let table = p.table();
        if !table.is_empty() && table_optional(table) {
            continue;
        }
        let placeholder = match p.shape {
            Shape::Number => "1.0".to_string(),
            Shape::Pair => "[1.0, 1.0]".to_string(),
            Shape::Count => "3".to_string(),
            Shape::Text => "\"x\"".to_string(),
            Shape::Bool => "true".to_string(),
            Shape::Controllers => format!("[\"{}\"]", ControllerKind::ALL[0].key()),
        };
        let line = format!("{} = {placeholder}\n", p.leaf());
        if table.is_empty() {
            top.push_str(&line);
        } else if let Some((_, body)) = tables.iter_mut().find(|(t, _)| t == table) {
            body.push_str(&line);
        } else {
            tables.push((table.to_string(), line));
        }
    }
    for (t, body) in tables {
        top.push_str(&format!("[{t}]\n{body}"));
    }
    top
}

/// The scenario of [`minimal_preset`]: every optional key at its default.
pub fn defaults() -> &'static Scenario {
    static DEFAULTS: LazyLock<Scenario> = LazyLock::new(|| {
        toml::from_str(&minimal_preset()).expect("the minimal preset reads as a scenario")
    });
    &DEFAULTS
}

/// What absent means for `p`, as the table shows it: `required`, its default, `absent` or
/// `the plant's`.
fn default_text(p: &Param) -> String {
    match p.absent {
        Absent::Required => "required".to_string(),
        Absent::Default => match p.get(defaults()) {
            Value::Absent => "absent".to_string(),
            v => format!("`{v}`"),
        },
        Absent::Empty => "absent".to_string(),
        Absent::FromPlant => "the plant's".to_string(),
    }
}

/// The preset-schema table in Markdown (docs/schema.md; a test keeps the file equal to this).
pub fn markdown_table() -> String {
    let mut s =
        String::from("| key | unit | allowed | default | meaning |\n|---|---|---|---|---|\n");
    for p in all() {
        let allowed = match p.shape {
            Shape::Text if p.range == Range::None => "text".to_string(),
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
            cell(&default_text(p)),
            cell(p.doc),
            live
        ));
    }
    s
}

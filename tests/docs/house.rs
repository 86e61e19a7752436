//! The rest of the house docs/architecture.md describes (the floors are checked in the parent
//! file): no two files of `src/` import each other in a circle, no function is longer than 80
//! lines, and no type name is defined twice. The reading
//! is textual (imports, paths and item definitions of the source, test modules left out), as
//! a reviewer would read the tree.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The longest function allowed, in lines from its `fn` to its closing brace.
const MAX_FN_LINES: usize = 80;

/// One source file: its module path (`sim::kind`) and its code without comments, string
/// contents and test modules.
struct Source {
    file: PathBuf,
    module: Vec<String>,
    code: String,
}

fn sources() -> Vec<Source> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    walk(&root, &mut files);
    files.sort();
    files
        .into_iter()
        .filter(|f| f.file_name().is_some_and(|n| n != "main.rs"))
        .map(|file| {
            let rel = file.strip_prefix(&root).unwrap().with_extension("");
            let module: Vec<String> = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .filter(|c| c != "lib")
                .collect();
            let text = std::fs::read_to_string(&file).unwrap();
            Source {
                module,
                code: without_tests(&strip(&text)),
                file,
            }
        })
        .collect()
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            walk(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The text with comments removed and string and char literals emptied (their quotes kept),
/// line breaks kept so line numbers stay.
fn strip(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if c == b'/' && b.get(i + 1) == Some(&b'*') {
            i += 2;
            while i + 1 < b.len() && !(b[i] == b'*' && b[i + 1] == b'/') {
                if b[i] == b'\n' {
                    out.push('\n');
                }
                i += 1;
            }
            i += 2;
        } else if c == b'r' && matches!(b.get(i + 1), Some(b'"') | Some(b'#')) && raw_start(b, i) {
            let hashes = b[i + 1..].iter().take_while(|&&x| x == b'#').count();
            let close: Vec<u8> = std::iter::once(b'"')
                .chain(std::iter::repeat_n(b'#', hashes))
                .collect();
            i += 2 + hashes;
            out.push_str("\"\"");
            while i < b.len() && !b[i..].starts_with(&close) {
                if b[i] == b'\n' {
                    out.push('\n');
                }
                i += 1;
            }
            i += close.len();
        } else if c == b'"' {
            out.push_str("\"\"");
            i += 1;
            while i < b.len() && b[i] != b'"' {
                if b[i] == b'\\' {
                    i += 1;
                }
                if i < b.len() && b[i] == b'\n' {
                    out.push('\n');
                }
                i += 1;
            }
            i += 1;
        } else if c == b'\'' && char_literal_len(&b[i..]).is_some() {
            out.push_str("''");
            i += char_literal_len(&b[i..]).unwrap();
        } else {
            let ch = text[i..].chars().next().unwrap();
            out.push(ch);
            i += ch.len_utf8();
        }
    }
    out
}

/// True when the `r` at `i` starts a raw string (`r"…"`, `r#"…"#`), not an identifier's end.
fn raw_start(b: &[u8], i: usize) -> bool {
    let before = i.checked_sub(1).map(|j| b[j]);
    let ident = before.is_some_and(|c| c.is_ascii_alphanumeric() || c == b'_');
    let rest = &b[i + 1..];
    let hashes = rest.iter().take_while(|&&x| x == b'#').count();
    !ident && rest.get(hashes) == Some(&b'"')
}

/// The length of the char literal at the start of `b` (`'a'`, `'\n'`, `'→'`), if it is one
/// and not a lifetime.
fn char_literal_len(b: &[u8]) -> Option<usize> {
    if b.get(1) == Some(&b'\\') {
        let end = b[2..].iter().position(|&c| c == b'\'')?;
        return Some(end + 3);
    }
    let s = std::str::from_utf8(&b[1..b.len().min(6)])
        .unwrap_or_else(|e| std::str::from_utf8(&b[1..1 + e.valid_up_to()]).unwrap());
    let ch = s.chars().next()?;
    (b.get(1 + ch.len_utf8()) == Some(&b'\'')).then_some(ch.len_utf8() + 2)
}

/// The code without its `#[cfg(test)] mod …` blocks.
fn without_tests(code: &str) -> String {
    let mut out = String::new();
    let mut lines = code.lines();
    while let Some(l) = lines.next() {
        if l.trim() == "#[cfg(test)]" {
            let next = lines.next().unwrap_or("");
            if next.trim_start().starts_with("mod ") && next.trim_end().ends_with('{') {
                let mut depth = 1i32;
                for l in lines.by_ref() {
                    depth += l.matches('{').count() as i32 - l.matches('}').count() as i32;
                    if depth <= 0 {
                        break;
                    }
                }
                continue;
            }
            out.push_str(l);
            out.push('\n');
            out.push_str(next);
            out.push('\n');
            continue;
        }
        out.push_str(l);
        out.push('\n');
    }
    out
}

/// Every module path the code names: `use` declarations (braces expanded) and inline paths.
fn named_paths(s: &Source) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let code = &s.code;
    let mut rest = code.as_str();
    while let Some(i) = rest.find("use ") {
        let before = rest[..i].chars().last();
        let after = &rest[i + 4..];
        rest = after;
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let Some(end) = after.find(';') else { break };
        for path in expand(after[..end].trim()) {
            out.push(path);
        }
    }
    for word in code.split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':')) {
        if word.starts_with("crate::") || word.starts_with("super::") {
            out.push(word.split("::").map(str::to_string).collect());
        }
    }
    out
}

/// `a::{b, c::{d, e}}` → `a::b`, `a::c::d`, `a::c::e` (renames and globs cut to the path).
fn expand(tree: &str) -> Vec<Vec<String>> {
    let tree: String = tree.split_whitespace().collect::<Vec<_>>().join(" ");
    let Some(open) = tree.find('{') else {
        let p = tree
            .split(" as ")
            .next()
            .unwrap_or("")
            .trim_end_matches("::*");
        return vec![p.split("::").map(str::to_string).collect()];
    };
    let prefix = tree[..open].trim_end_matches("::");
    let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
    let mut items = Vec::new();
    let (mut depth, mut start) = (0, 0);
    for (i, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                items.push(&inner[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    items.push(&inner[start..]);
    let mut out = Vec::new();
    for item in items.iter().map(|s| s.trim()).filter(|s| !s.is_empty()) {
        let sub = if item == "self" {
            prefix.to_string()
        } else {
            format!("{prefix}::{item}")
        };
        out.extend(expand(&sub));
    }
    out
}

/// The file a path names, from module `from`: the longest prefix that is a module of `files`.
fn resolve(from: &[String], path: &[String], files: &BTreeSet<Vec<String>>) -> Option<Vec<String>> {
    let mut abs: Vec<String> = Vec::new();
    let mut rest = path;
    match path.first().map(String::as_str) {
        Some("crate") => rest = &path[1..],
        Some("super") => {
            abs = from.to_vec();
            while rest.first().map(String::as_str) == Some("super") {
                abs.pop();
                rest = &rest[1..];
            }
        }
        _ => return None,
    }
    abs.extend(rest.iter().cloned());
    (0..=abs.len())
        .rev()
        .map(|n| abs[..n].to_vec())
        .find(|m| files.contains(m))
}

/// Import edges between files (module paths), each with the name that made it.
fn edges(srcs: &[Source]) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let files: BTreeSet<Vec<String>> = srcs.iter().map(|s| s.module.clone()).collect();
    let mut out: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for s in srcs {
        for p in named_paths(s) {
            if let Some(to) = resolve(&s.module, &p, &files)
                && to != s.module
            {
                out.entry(s.module.clone()).or_default().insert(to);
            }
        }
    }
    out
}

#[test]
fn no_two_files_import_each_other_in_a_circle() {
    let graph = edges(&sources());
    // Depth-first search for a back edge, reporting the circle it closes.
    let mut state: BTreeMap<&Vec<String>, u8> = BTreeMap::new();
    let mut stack: Vec<&Vec<String>> = Vec::new();
    fn visit<'a>(
        n: &'a Vec<String>,
        g: &'a BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        state: &mut BTreeMap<&'a Vec<String>, u8>,
        stack: &mut Vec<&'a Vec<String>>,
    ) -> Option<String> {
        state.insert(n, 1);
        stack.push(n);
        for m in g.get(n).into_iter().flatten() {
            match state.get(m) {
                Some(1) => {
                    let at = stack.iter().position(|x| *x == m).unwrap();
                    let mut c: Vec<String> = stack[at..].iter().map(|x| x.join("::")).collect();
                    c.push(m.join("::"));
                    return Some(c.join(" -> "));
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(m, g, state, stack) {
                        return Some(c);
                    }
                }
            }
        }
        stack.pop();
        state.insert(n, 2);
        None
    }
    for n in graph.keys() {
        if !state.contains_key(n)
            && let Some(c) = visit(n, &graph, &mut state, &mut stack)
        {
            panic!("an import circle: {c}");
        }
    }
}

#[test]
fn no_function_is_longer_than_80_lines() {
    let mut long = Vec::new();
    for s in sources() {
        let lines: Vec<&str> = s.code.lines().collect();
        for (i, l) in lines.iter().enumerate() {
            let t = l.trim_start();
            let is_fn = [
                "fn ",
                "pub fn ",
                "pub(crate) fn ",
                "pub(super) fn ",
                "const fn ",
                "pub const fn ",
            ]
            .iter()
            .any(|p| t.starts_with(p));
            if !is_fn {
                continue;
            }
            let mut depth = 0i32;
            let mut opened = false;
            for (j, m) in lines[i..].iter().enumerate() {
                if !opened && m.trim_end().ends_with(';') && !m.contains('{') {
                    break;
                }
                for c in m.chars() {
                    match c {
                        '{' => {
                            depth += 1;
                            opened = true;
                        }
                        '}' => depth -= 1,
                        _ => {}
                    }
                }
                if opened && depth == 0 {
                    if j + 1 > MAX_FN_LINES {
                        long.push(format!("{}:{} {} lines", s.file.display(), i + 1, j + 1));
                    }
                    break;
                }
            }
        }
    }
    assert!(
        long.is_empty(),
        "functions over {MAX_FN_LINES} lines:\n{}",
        long.join("\n")
    );
}

#[test]
fn no_type_name_is_defined_twice() {
    let mut seen: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for s in sources() {
        for (i, l) in s.code.lines().enumerate() {
            let t = l.trim_start();
            let t = t
                .strip_prefix("pub ")
                .or_else(|| t.strip_prefix("pub(crate) "))
                .or_else(|| t.strip_prefix("pub(super) "))
                .unwrap_or(t);
            // An associated type (`type X = …` indented in an impl) is no definition.
            let kinds: &[&str] = if l.starts_with("type ") || l.starts_with("pub type ") {
                &["struct ", "enum ", "trait ", "union ", "type "]
            } else {
                &["struct ", "enum ", "trait ", "union "]
            };
            for k in kinds {
                if let Some(rest) = t.strip_prefix(k) {
                    let name: String = rest
                        .chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect();
                    if !name.is_empty() {
                        seen.entry(name).or_default().push(format!(
                            "{}:{}",
                            s.file.display(),
                            i + 1
                        ));
                    }
                }
            }
        }
    }
    let twice: Vec<String> = seen
        .iter()
        .filter(|(_, at)| at.len() > 1)
        .map(|(n, at)| format!("{n}: {}", at.join(", ")))
        .collect();
    assert!(
        twice.is_empty(),
        "type names defined more than once:\n{}",
        twice.join("\n")
    );
}

#[test]
fn the_reader_sees_what_it_should() {
    // The parsing helpers on a known snippet, so the checks above cannot pass by reading nothing.
    let code = strip(
        "use crate::sim::{kind::{A, B}, lab};\nlet s = \"use crate::x;\"; // crate::y\nfn f() {}\n",
    );
    let s = Source {
        file: PathBuf::from("x.rs"),
        module: vec!["report".into(), "run".into()],
        code,
    };
    let paths: Vec<String> = named_paths(&s).iter().map(|p| p.join("::")).collect();
    assert!(
        paths.contains(&"crate::sim::kind::A".to_string()),
        "{paths:?}"
    );
    assert!(paths.contains(&"crate::sim::lab".to_string()), "{paths:?}");
    assert!(
        !paths
            .iter()
            .any(|p| p.contains("crate::x") || p.contains("crate::y")),
        "{paths:?}"
    );
    let srcs = sources();
    assert!(srcs.len() > 100, "{} files", srcs.len());
    assert!(edges(&srcs).values().map(BTreeSet::len).sum::<usize>() > 200);
}

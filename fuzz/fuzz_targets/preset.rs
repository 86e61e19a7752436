//! Fuzzes the preset parser and validator: any bytes, as text, must give a scenario or an error
//! whose location lies inside the text; never a panic. Run: `cargo +nightly fuzz run preset`.
#![no_main]

use armlab::preset::{self, PresetError};
use libfuzzer_sys::fuzz_target;

/// Lines as a location counts them: ended by `\n`, `\r\n` or a lone `\r`.
fn line_count(text: &str) -> usize {
    let b = text.as_bytes();
    let breaks = (0..b.len())
        .filter(|&i| b[i] == b'\n' || (b[i] == b'\r' && b.get(i + 1) != Some(&b'\n')))
        .count();
    breaks + 1
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let lines = line_count(text);
    match preset::parse(text) {
        Ok(scn) => {
            // Accepted means valid: validation agrees and finds nothing, except a `[fuzzy]
            // file` that parsing leaves unread (it does no I/O; loading the preset reads it).
            let problems = preset::validate(&scn);
            assert!(
                problems.is_empty()
                    || (scn.ctl.fuzzy.file.is_some()
                        && problems.iter().all(|i| i.key == "fuzzy.file"))
            );
        }
        Err(PresetError::Syntax { line, column, .. }) => {
            assert!(line >= 1 && line <= lines);
            assert!(column >= 1);
        }
        Err(PresetError::Invalid(list)) => {
            assert!(!list.is_empty());
            for i in &list {
                if let Some(at) = &i.at {
                    assert!(at.line >= 1 && at.line <= lines);
                }
            }
        }
    }
    // The message is always printable, and once escaped for the terminal (as `error:` lines
    // are) holds no control character but line breaks.
    if let Err(e) = preset::parse(text) {
        let m = e.to_string();
        assert!(
            !armlab::fmt::printable_lines(&m)
                .chars()
                .any(|c| c.is_control() && c != '\n')
        );
    }
});

//! Fuzzes the preset parser and validator: any bytes, as text, must give a scenario or an error
//! whose location lies inside the text; never a panic. Run: `cargo +nightly fuzz run preset`.
#![no_main]

use armlab::preset::{self, PresetError};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match preset::parse(text) {
        Ok(scn) => {
            // Accepted means valid: validation agrees and finds nothing.
            assert!(preset::validate(&scn).is_empty());
        }
        Err(PresetError::Syntax { line, column, .. }) => {
            assert!(line >= 1 && line <= text.lines().count() + 1);
            assert!(column >= 1);
        }
        Err(PresetError::Invalid(list)) => {
            assert!(!list.is_empty());
            for i in &list {
                if let Some(at) = &i.at {
                    assert!(at.line >= 1 && at.line <= text.lines().count() + 1);
                }
            }
        }
    }
    // The message is always printable.
    let _ = preset::parse(text).map_err(|e| e.to_string());
});

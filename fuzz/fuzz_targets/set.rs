//! Fuzzes `--set` parsing: any bytes, split at newlines into `KEY=VALUE` arguments, are parsed
//! (`schema::Override::parse`), applied to a built-in preset and validated, as `armlab run
//! --set …` does. Never a panic; an accepted set leaves a scenario that validates; every
//! message stays short (numbers in scientific form, not hundreds of digits) and, once escaped
//! for the terminal, holds no control character. Run: `cargo +nightly fuzz run set`.
#![no_main]

use std::sync::OnceLock;

use armlab::schema::Override;
use armlab::sim::Scenario;
use armlab::{fmt, preset};
use libfuzzer_sys::fuzz_target;

fn check_message(arg: &str, msg: &str) {
    assert!(
        msg.len() <= 4 * arg.len() + 1500,
        "a {}-byte message for a {}-byte argument: {msg}",
        msg.len(),
        arg.len()
    );
    assert!(!fmt::printable(msg).chars().any(char::is_control));
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let args: Vec<&str> = text.split('\n').take(8).collect();
    // The preset: chosen by the first byte, among the built-ins (parsed once).
    static BASES: OnceLock<Vec<Scenario>> = OnceLock::new();
    let bases = BASES.get_or_init(|| {
        preset::BUILTIN
            .iter()
            .map(|(_, src)| preset::parse(src).expect("built-in presets are valid"))
            .collect()
    });
    let base = &bases[usize::from(data.first().copied().unwrap_or(0)) % bases.len()];
    let mut parsed = Vec::new();
    for a in &args {
        match Override::parse(a) {
            Ok(o) => {
                // Applied alone, then validated: an error or a valid scenario.
                let mut scn = base.clone();
                match o.apply(&mut scn) {
                    Ok(()) => {
                        for p in preset::validate(&scn) {
                            check_message(a, &p.to_string());
                        }
                    }
                    Err(e) => check_message(a, &e.to_string()),
                }
                parsed.push(o);
            }
            Err(e) => check_message(a, &e.to_string()),
        }
    }
    // All in order, as the command line applies them: Ok means the result validates.
    let mut scn = base.clone();
    match preset::apply_overrides(&mut scn, &parsed) {
        Ok(()) => assert!(preset::validate(&scn).is_empty()),
        Err(e) => check_message(text, &e.to_string()),
    }
});

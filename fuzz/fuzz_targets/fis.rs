//! Fuzzes the fuzzylite (`.fll`) and MATLAB (`.fis`) parsers: any text gives a system or an
//! error whose line lies inside the text, never a panic; a system read back from what the
//! writers make of it is the same system, and is written the same way again (the round trip
//! docs/interchange.md promises). Run: `cargo +nightly fuzz run fis`.
#![no_main]

use armlab::fis::{FisError, SugenoSystem, parse_fis, parse_fll};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let lines = text.split('\n').count().max(1);
    type Parse = fn(&str) -> Result<SugenoSystem, FisError>;
    for (parse, name) in [(parse_fll as Parse, "fll"), (parse_fis as Parse, "fis")] {
        match parse(text) {
            Ok(sys) => {
                let out = if name == "fll" {
                    sys.to_fll(&[])
                } else {
                    sys.to_fis(&[])
                };
                let again = parse(&out).expect("what the writer writes, the parser reads");
                assert!(again == sys, "{name}: the round trip changed the system");
                let twice = if name == "fll" {
                    again.to_fll(&[])
                } else {
                    again.to_fis(&[])
                };
                assert_eq!(out, twice, "{name}: written twice, not the same bytes");
                // Evaluating anywhere never panics.
                for (x, y) in [(0.0, 0.0), (1e300, -1e300), (f64::NAN, 0.0)] {
                    let _ = sys.eval(x, y);
                }
            }
            Err(e) => assert!(e.line <= lines, "{name}: line {} of {lines}", e.line),
        }
    }
});

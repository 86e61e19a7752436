//! Interchange (`armlab::fis`, `armlab fis`, `[fuzzy] file`): the systems against armlab's own
//! controllers and against themselves, against the real fuzzylite (the Debian package), and
//! through the built binary, export → import → export bit for bit.

#[path = "support/fuzzylite.rs"]
mod fuzzylite;

#[path = "interchange/cli_fis.rs"]
mod cli_fis;
#[path = "interchange/fis_fuzzylite.rs"]
mod fis_fuzzylite;
#[path = "interchange/fis_model.rs"]
mod fis_model;
#[path = "interchange/one_evaluator.rs"]
mod one_evaluator;

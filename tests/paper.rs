//! The paper's tables and what is said about them: the reproduction of Tables 2–4 within the
//! verdict tolerances, and the verdicts and their reasons (the docs'
//! tables against the registry and `armlab paper` are in tests/docs.rs).

#[path = "paper/reproduction.rs"]
mod reproduction;
#[path = "paper/verdicts.rs"]
mod verdicts;

//! The paper's tables and what is said about them: the reproduction of Tables 2–4 within the
//! verdict tolerances, the verdicts and their reasons, and the README's schema table and
//! reproduced tables against the registry and `armlab paper`.

#[path = "paper/readme.rs"]
mod readme;
#[path = "paper/reproduction.rs"]
mod reproduction;
#[path = "paper/verdicts.rs"]
mod verdicts;

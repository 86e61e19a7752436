//! What runs amount to: the measures of every controller beside the paper's ([`run`]), a
//! verdict beside every cell of the paper's tables ([`verdict`]), and which fuzzy rules fire
//! ([`rules`]).

pub mod rules;
pub mod run;
pub mod table;
pub mod verdict;

pub use run::{ControllerReport, Outcome, Report, paper_row};
pub use table::{or_na, paper_table, run_table};

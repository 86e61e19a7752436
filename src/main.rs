//! `armlab`: the command line parsed, the command carried out ([`armlab::cli::run`]), its
//! status turned into the exit code. The only place an exit code is made.

use std::process::ExitCode;

use armlab::cli::{self, Cli, Exit};
use clap::Parser;

fn main() -> ExitCode {
    // Before anything is printed, even --help: output to a closed descriptor would be lost.
    if cli::stdout_closed() {
        cli::diag("standard output is closed (`>&-`): nothing could be printed");
        return exit_code(Exit::BadInput);
    }
    match Cli::try_parse() {
        Ok(c) => exit_code(cli::run(c)),
        Err(e) => refused(&e),
    }
}

fn exit_code(status: Exit) -> ExitCode {
    ExitCode::from(status.code())
}

/// A command line clap refuses: its message and status (clap's own, or for `--help` 0), except
/// for a preset given where a command goes (`armlab case1-m2-7`), which also says how to open it.
fn refused(e: &clap::Error) -> ExitCode {
    let first = std::env::args().nth(1).unwrap_or_default();
    let preset =
        armlab::preset::builtin_stem(&first).is_some() || std::path::Path::new(&first).is_file();
    if e.kind() == clap::error::ErrorKind::InvalidSubcommand && preset {
        let _ = e.print();
        cli::tip(&format!(
            "to open a preset in the workbench: armlab tui {first}; headless: armlab run {first}"
        ));
        return exit_code(Exit::BadInput);
    }
    e.exit()
}

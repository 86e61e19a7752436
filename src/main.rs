use std::process::ExitCode;

use armlab::cli::{self, Cli, Command};
use clap::Parser;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Some(Command::Run {
            preset,
            json,
            export,
            force,
        }) => cli::run(&preset, json, export.as_deref(), force),
        Some(Command::Paper { json }) => cli::paper(json),
        Some(Command::Tui { .. }) | None => cli::paper(false),
    }
}

//! `armlab`: the command line parsed, the command carried out ([`armlab::cli::run`]), its
//! status turned into the exit code. The only place an exit code is made.

use std::process::ExitCode;

use armlab::cli::{self, Cli, Exit};
use clap::Parser;

/// Set before `main` when standard output was closed at exec (`armlab paper >&-`).
static STDOUT_CLOSED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Looks at descriptor 1 as the process was started, before Rust's runtime reopens a closed
/// one on `/dev/null` (read and write) and so makes it look like `1<>/dev/null`: run from the
/// ELF initialisers, as the C library calls them before `main`. The code is safe; only placing
/// it among the initialisers is not.
#[cfg(target_os = "linux")]
extern "C" fn note_stdout_at_start() {
    STDOUT_CLOSED.store(cli::out::fd_closed(1), std::sync::atomic::Ordering::SeqCst);
}

#[cfg(target_os = "linux")]
#[allow(unsafe_code)]
#[used]
#[unsafe(link_section = ".init_array")]
static NOTE_STDOUT_AT_START: extern "C" fn() = note_stdout_at_start;

fn main() -> ExitCode {
    // Before anything is printed, even --help: output to a closed descriptor would be lost.
    if STDOUT_CLOSED.load(std::sync::atomic::Ordering::SeqCst) {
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

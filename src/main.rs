use std::process::ExitCode;

use armlab::cli::{self, Cli, Command};
use clap::Parser;

fn main() -> ExitCode {
    // Before anything is printed, even --help: output to a closed descriptor would be lost.
    if cli::stdout_closed() {
        cli::diag("standard output is closed (`>&-`): nothing could be printed");
        return ExitCode::from(cli::EXIT_BAD_INPUT);
    }
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // `armlab case1-m2-7`: a preset where a command goes; say how to open it.
            let first = std::env::args().nth(1).unwrap_or_default();
            let preset = armlab::preset::builtin_stem(&first).is_some()
                || std::path::Path::new(&first).is_file();
            if e.kind() == clap::error::ErrorKind::InvalidSubcommand && preset {
                let _ = e.print();
                cli::tip(&format!(
                    "to open a preset in the workbench: armlab tui {first}; headless: armlab run {first}"
                ));
                return ExitCode::from(cli::EXIT_BAD_INPUT);
            }
            e.exit()
        }
    };
    // The headless commands that write files (or may: `run` exports with --export) catch the
    // terminating signals: the part files are removed and the status is 128 + the signal.
    // (`sweep` has its own handling, the workbench its terminal guard.)
    if matches!(
        cli.command,
        Some(
            Command::Run { .. }
                | Command::Replay { .. }
                | Command::Figures { .. }
                | Command::Fis { .. }
        )
    ) && let Err(e) = armlab::signals::exit_cleanly_on_signals()
    {
        cli::diag(&format!("cannot catch signals: {e}"));
        return ExitCode::from(cli::EXIT_BAD_INPUT);
    }
    match cli.command {
        Some(Command::Run {
            preset,
            set,
            json,
            export,
            force,
            jobs,
        }) => cli::run(&preset, &set, json, export.as_deref(), force, jobs),
        Some(Command::Paper { json }) => cli::paper(json),
        Some(Command::Sweep(args)) => cli::sweep(args),
        Some(Command::Tui { preset, args }) => armlab::tui::main(preset.as_deref(), &args),
        Some(Command::Replay {
            file,
            json,
            export,
            force,
        }) => cli::replay(&file, json, export.as_deref(), force),
        Some(Command::Frame {
            preset,
            set,
            at,
            size,
            color,
            focus,
            joint,
        }) => cli::frame(&preset, &set, at, &size, color, focus, joint),
        Some(Command::Figures {
            preset,
            set,
            paper,
            sweep,
            out,
            format,
            size,
            force,
        }) => {
            let source = match (&preset, paper, &sweep) {
                (_, _, Some(csv)) => cli::figures::Source::Sweep(csv),
                (Some(p), false, None) => cli::figures::Source::Preset {
                    preset: p,
                    set: &set,
                },
                _ => cli::figures::Source::Paper,
            };
            cli::figures::run(source, &out, format, &size, force)
        }
        Some(Command::Fis {
            preset,
            set,
            at,
            format,
            out,
            force,
        }) => cli::fis::run(&cli::fis::Args {
            preset: &preset,
            set: &set,
            at: &at,
            format,
            out: &out,
            force,
        }),
        None => armlab::tui::main(None, &cli.tui),
    }
}

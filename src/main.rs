use std::process::ExitCode;

use armlab::cli::{self, Cli, Command};
use clap::Parser;

fn main() -> ExitCode {
    // Before anything is printed, even --help: output to a closed descriptor would be lost.
    if cli::stdout_closed() {
        cli::diag("standard output is closed (`>&-`): nothing could be printed");
        return ExitCode::from(cli::EXIT_BAD_INPUT);
    }
    let cli = Cli::parse();
    match cli.command {
        Some(Command::Run {
            preset,
            set,
            json,
            export,
            force,
        }) => cli::run(&preset, &set, json, export.as_deref(), force),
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

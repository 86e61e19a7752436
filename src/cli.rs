//! The headless command line: [`args`] is what clap reads, one file per command carries it out
//! ([`run`](mod@run), [`paper`], [`sweep`] with `sweep merge`, [`tune`], [`replay`], [`frame`],
//! [`figures`], [`fis`]; `tui` is the workbench's, [`crate::tui`]), and [`run()`] dispatches
//! to them. Commands read files, print, and end with a typed status ([`Exit`]) that `main`
//! turns into the exit code: 0 ok, 2 bad input (preset, flags, export target, a file that
//! cannot be read or written), 3 a controller diverged, 130 a sweep or merge stopped by Ctrl-C
//! or SIGTERM. A signal that ends a command exits 128 + its number ([`crate::signals`]), a
//! workbench whose terminal went away 129.
//!
//! What every command shares is in [`out`] (`error:` lines, standard output, the status),
//! [`load`](mod@load) (a preset with its `--set` overrides) and [`export`] (the per-step CSV
//! export of `run` and `replay`).

pub mod args;
pub mod export;
pub mod figures;
pub mod fis;
pub mod frame;
pub mod load;
pub mod out;
pub mod paper;
pub mod replay;
pub mod run;
pub mod sweep;
pub mod tune;

pub use args::{
    Cli, ColorArg, Command, FrameView, MarkerArg, PanelArg, RunArgs, SweepArgs, TuiArgs,
};
pub use frame::{parse_size, render_frame, render_frame_with};
pub use load::{load, parse_overrides};
pub use out::{Exit, Failed, diag, tip, warn};
pub use paper::paper_reports;
pub use replay::read_session;
pub use run::{default_jobs, run_report};

use out::finish;

/// Carries out the command `cli` names (the workbench without one) and returns how it ended.
///
/// The commands that write files (or may: `run` exports with --export) catch the terminating
/// signals first: the part files are removed and the status is 128 + the signal. `sweep` stops
/// at a flag instead, the workbench guards its terminal ([`crate::signals`]).
pub fn run(cli: Cli) -> Exit {
    let writes_files = matches!(
        cli.command,
        Some(Command::Run(_) | Command::Replay(_) | Command::Figures(_) | Command::Fis(_))
    );
    if writes_files && let Err(e) = crate::signals::exit_cleanly_on_signals() {
        return out::fail(&format!("cannot catch signals: {e}"));
    }
    finish(match cli.command {
        Some(Command::Run(a)) => run::run(&a),
        Some(Command::Paper { json }) => Ok(paper::paper(json)),
        Some(Command::Sweep(a)) => sweep::run(&a),
        Some(Command::Tune(a)) => tune::run(&a),
        Some(Command::Tui { preset, args }) => workbench(preset.as_deref(), &args),
        Some(Command::Replay(a)) => replay::replay(&a.file, a.json, a.export.as_deref(), a.force),
        Some(Command::Frame(a)) => frame::frame(&a),
        Some(Command::Figures(a)) => figures::run(&a),
        Some(Command::Fis(a)) => fis::run(&a),
        None => workbench(None, &cli.tui),
    })
}

/// `armlab` / `armlab tui [PRESET]`: the workbench, until the user quits.
fn workbench(preset: Option<&str>, args: &TuiArgs) -> Result<Exit, Failed> {
    crate::tui::main(preset, &args.options())?;
    Ok(Exit::Success)
}

//! The only code that touches the terminal: sets it up (raw mode, alternate screen, bracketed
//! paste, a panic hook that restores it), turns terminal events into [`Action`]s, feeds the wall clock in as
//! [`Action::Tick`], draws frames at most `--fps` times a second, and restores the terminal on
//! quit, on error and on panic. While paused (or finished) it blocks on input: no busy loop.

use std::io;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use ratatui::DefaultTerminal;
use ratatui::crossterm::event::{self, DisableBracketedPaste, EnableBracketedPaste, Event};
use ratatui::symbols::Marker;

use crate::app::keymap::action_for;
use crate::app::{Action, App, Config, update};
use crate::cli::{self, Loaded, MarkerArg, TuiArgs};
use crate::preset;
use crate::ui::{self, Cache, ColorMode, Theme};

/// The marker of a `--marker` choice.
pub fn marker(m: MarkerArg) -> Marker {
    match m {
        MarkerArg::Braille => Marker::Braille,
        MarkerArg::Dot => Marker::Dot,
        MarkerArg::Block => Marker::HalfBlock,
    }
}

/// The theme for this environment (NO_COLOR, COLORTERM, TERM) and marker.
pub fn theme_from_env(m: MarkerArg) -> Theme {
    let var = |k: &str| std::env::var(k).ok();
    let mode = ColorMode::detect(
        var("NO_COLOR").as_deref(),
        var("COLORTERM").as_deref(),
        var("TERM").as_deref(),
    );
    Theme::new(mode, marker(m))
}

/// The preset to open: the named one, or the built-in default.
pub fn load(preset: Option<&str>) -> Result<Loaded, String> {
    match preset {
        Some(p) => cli::load_preset(p),
        None => {
            let (stem, text) = preset::BUILTIN[0];
            let scenario = preset::parse(text).map_err(|e| cli::preset_message(stem, &e))?;
            Ok(Loaded {
                source: format!("{stem} (built-in)"),
                stem: stem.to_string(),
                scenario,
            })
        }
    }
}

/// `armlab` / `armlab tui [PRESET]`: runs the workbench until the user quits.
pub fn main(preset: Option<&str>, args: &TuiArgs) -> ExitCode {
    let loaded = match load(preset) {
        Ok(l) => l,
        Err(m) => {
            eprintln!("error: {m}");
            return ExitCode::from(cli::EXIT_BAD_INPUT);
        }
    };
    let theme = theme_from_env(args.marker);
    let mut app = App::new(
        loaded.scenario,
        &loaded.stem,
        &loaded.source,
        Config::default(),
    );
    let mut terminal = match ratatui::try_init() {
        Ok(t) => t,
        Err(e) => {
            ratatui::restore();
            eprintln!("error: cannot open the terminal: {e}");
            return ExitCode::FAILURE;
        }
    };
    // Pasted text arrives as one Event::Paste instead of a burst of keys (a pasted "q" would
    // quit). ratatui's panic hook restores raw mode and the screen; ours, in front of it, turns
    // bracketed paste off first.
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        disable_paste();
        previous(info);
    }));
    let result = crossterm::execute!(io::stdout(), EnableBracketedPaste)
        .and_then(|()| run(&mut terminal, &mut app, &theme, args.fps));
    disable_paste();
    ratatui::restore();
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: terminal: {e}");
            ExitCode::FAILURE
        }
    }
}

fn disable_paste() {
    // Best effort: on a terminal that never enabled it this is a no-op escape sequence.
    let _ = crossterm::execute!(io::stdout(), DisableBracketedPaste);
}

fn handle(app: &mut App, ev: &Event) {
    match ev {
        Event::Key(k) => {
            if let Some(a) = action_for(k) {
                update(app, a);
            }
        }
        Event::Paste(text) => update(
            app,
            Action::Pasted {
                chars: text.chars().count(),
            },
        ),
        // Resize (and anything else) only needs a redraw, which follows.
        _ => {}
    }
}

/// The event loop.
pub fn run(
    terminal: &mut DefaultTerminal,
    app: &mut App,
    theme: &Theme,
    fps: u32,
) -> io::Result<()> {
    let frame = Duration::from_secs_f64(1.0 / f64::from(fps.max(1)));
    let mut cache = Cache::default();
    let mut last_tick = Instant::now();
    // Steps one tick may take: adapted to this machine so that a tick costs about half a frame.
    let mut max_steps: u64 = 20_000;
    loop {
        terminal.draw(|f| {
            let area = f.area();
            ui::render(app, theme, &mut cache, area, f.buffer_mut());
        })?;
        if app.quit {
            return Ok(());
        }
        if !app.running() {
            // Paused or finished: sleep until the user does something.
            let ev = event::read()?;
            handle(app, &ev);
            while event::poll(Duration::ZERO)? {
                handle(app, &event::read()?);
            }
            last_tick = Instant::now();
            continue;
        }
        let deadline = last_tick + frame;
        let timeout = deadline.saturating_duration_since(Instant::now());
        if event::poll(timeout)? {
            while event::poll(Duration::ZERO)? {
                handle(app, &event::read()?);
            }
            if Instant::now() < deadline || !app.running() {
                // Redraw at once for the key; the clock ticks on at the next deadline.
                if !app.running() {
                    last_tick = Instant::now();
                }
                continue;
            }
        }
        let now = Instant::now();
        let dt = now
            .duration_since(last_tick)
            .min(Duration::from_millis(250));
        last_tick = now;
        let before = app.lab.steps_taken();
        let t0 = Instant::now();
        update(
            app,
            Action::Tick {
                dt_wall_s: dt.as_secs_f64(),
                max_steps,
            },
        );
        let took = t0.elapsed().as_secs_f64();
        let taken = app.lab.steps_taken() - before;
        if taken >= 100 && took > 0.0 {
            let rate = taken as f64 / took;
            let target = (rate * frame.as_secs_f64() * 0.5) as u64;
            max_steps = target.clamp(1_000, 2_000_000);
        }
    }
}

//! The workbench's edge, with [`term`] the only code that touches the terminal: sets it up
//! (raw mode, alternate screen, bracketed paste, a panic hook that restores it), turns terminal
//! events into [`Action`]s, feeds the wall clock in as [`Action::Tick`], draws frames at most
//! `--fps` times a second, and restores the terminal on quit, on error, on panic and on signals
//! ([`term`]). While paused (or finished) it waits for input, waking four times a second (to
//! redraw after SIGCONT): no busy loop.

use std::io;
use std::path::PathBuf;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use ratatui::backend::CrosstermBackend;
use ratatui::crossterm::event::{self, Event};
use ratatui::crossterm::terminal::{Clear, ClearType};
use ratatui::symbols::Marker;
use ratatui::{DefaultTerminal, Terminal};

use crate::app::keymap::action_for;
use crate::app::{Action, App, Config, Effect, update};
use crate::preset::{self, Loaded};
use crate::tui::term;
use crate::ui::{self, Cache, ColorMode, Theme};

/// What the workbench opens with (`armlab tui`'s options, which the command line fills in).
#[derive(Debug, Clone)]
pub struct Options {
    /// Frames drawn per second at most (at least 1).
    pub fps: u32,
    /// The plot marker.
    pub marker: Marker,
    /// Overrides of preset keys, `KEY=VALUE` (`--set`).
    pub set: Vec<String>,
    /// Journal the session into this file, which must not exist (`--record`).
    pub record: Option<PathBuf>,
    /// Play this recorded session back live (`--replay`).
    pub replay: Option<PathBuf>,
    /// Open the robustness map of this sweep CSV (`--sweep`).
    pub sweep: Option<PathBuf>,
}

/// The theme for this environment (NO_COLOR, COLORTERM, TERM) and marker.
pub fn theme_from_env(m: Marker) -> Theme {
    let var = |k: &str| std::env::var(k).ok();
    let mode = ColorMode::detect(
        var("NO_COLOR").as_deref(),
        var("COLORTERM").as_deref(),
        var("TERM").as_deref(),
    );
    Theme::new(mode, m)
}

/// The preset to open: the named one, or the built-in default, with `--set` overrides (an
/// error names the flag: `--set plant.m2=abc: expected a number`).
pub fn load(preset: Option<&str>, set: &[String]) -> Result<Loaded, String> {
    let loaded = preset::parse_overrides(set).and_then(|overrides| match preset {
        Some(p) => preset::load_with(p, &overrides),
        None => {
            let mut l = preset::default_preset();
            preset::override_loaded(&mut l, &overrides)?;
            Ok(l)
        }
    });
    loaded.map_err(|e| e.to_string())
}

/// Carries out one effect, blocking, and returns the action that reports its result (none for
/// a journal line, which only the event loop, holding the journal, writes). The event loop runs
/// exports on a worker thread instead; tests call this directly.
pub fn perform(effect: Effect) -> Option<Action> {
    Some(match effect {
        Effect::Export(job) => Action::ExportDone(super::effects::export(&job)),
        Effect::ListPresets { dir } => Action::PresetsListed(preset::list(dir.as_deref())),
        Effect::LoadPreset(source) => {
            let arg = source.label();
            let loaded = preset::load_source(&source, &arg).map_err(|e| e.to_string());
            Action::PresetLoaded(Box::new(loaded))
        }
        Effect::SavePreset { dir, stem, text } => {
            Action::PresetSaved(save_preset(&dir, &stem, &text))
        }
        Effect::LoadPoint { preset, set } => {
            Action::PresetLoaded(Box::new(load(Some(&preset), &set)))
        }
        Effect::Record(_) => return None,
    })
}

/// Writes `text` as `<dir>/<stem>.toml`, else `<stem>-2.toml`, `<stem>-3.toml`, …: atomic, and
/// never replacing a file.
pub fn save_preset(
    dir: &std::path::Path,
    stem: &str,
    text: &str,
) -> Result<std::path::PathBuf, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for n in 1..10_000 {
        let name = if n == 1 {
            format!("{stem}.toml")
        } else {
            format!("{stem}-{n}.toml")
        };
        if std::fs::symlink_metadata(dir.join(&name)).is_ok() {
            continue;
        }
        match crate::files::export::write_files(dir, &[(name, text.as_bytes().to_vec())], false) {
            Ok(mut paths) => return Ok(paths.remove(0)),
            // Taken between the look and the rename: try the next name.
            Err(crate::files::export::ExportError::Exists(_)) => continue,
            Err(e) => return Err(e.to_string()),
        }
    }
    Err(format!("{}: no free name for {stem}", dir.display()))
}

/// Applies `action` and carries out the effects it asks for, blocking, until none is left.
pub fn update_and_perform(app: &mut App, action: Action) {
    let mut queue = vec![action];
    while let Some(a) = queue.pop() {
        for e in update(app, a) {
            queue.extend(perform(e));
        }
    }
}

/// `armlab` / `armlab tui [PRESET]`: runs the workbench until the user quits. Why it cannot
/// start (a preset, a file, no terminal) comes back as the error, before the terminal is
/// touched; once started, it ends here or exits the process itself ([`term::shutdown`]).
pub fn main(preset: Option<&str>, args: &Options) -> Result<(), String> {
    let config = Config {
        recording: args.record.is_some(),
        ..Config::default()
    };
    let mut app = open_app(preset, args, config)?;
    if let Some(file) = &args.record {
        match open_journal(file, &app) {
            Ok(w) => super::record::start(file, w),
            Err(e) => return Err(format!("--record {}: {e}", file.display())),
        }
    }
    // The preset, the journal and the overrides first: a bad one is reported the same with or
    // without a terminal.
    term::check()?;
    let theme = theme_from_env(args.marker);
    if let Err(e) = term::supervise() {
        return Err(format!("cannot watch signals and the terminal: {e}"));
    }
    // A panic leaves the terminal first, then reports.
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        term::leave();
        previous(info);
    }));
    let entered = {
        let _screen = term::screen();
        term::enter()
    };
    let result = entered
        .and_then(|()| Terminal::new(CrosstermBackend::new(io::stdout())))
        .and_then(|mut terminal| {
            let ran = run(&mut terminal, &mut app, &theme, args.fps);
            // ratatui's Terminal shows the cursor when dropped and `eprintln!`s a failure, a
            // panic (status 101) when standard error is the lost terminal too: the cursor is
            // shown here instead, and the Terminal forgotten when that fails.
            if ran.is_err() || terminal.show_cursor().is_err() {
                std::mem::forget(terminal);
            }
            ran
        });
    match result {
        Ok(()) => {
            // Quitting during an export abandons it: no part file outlives the process.
            crate::files::export::abandon();
            {
                let _screen = term::screen();
                term::leave();
            }
            // The journal asked for is not whole: status 2, said after the terminal is back.
            match super::record::close() {
                Some(e) => Err(format!("{e} (the journal holds the session up to there)")),
                None => Ok(()),
            }
        }
        // A terminal that fails to take a frame or give an event is, in practice, gone.
        Err(_) => term::shutdown(term::EXIT_TERMINAL_LOST),
    }
}

/// The app the workbench opens: a sweep's map (`--sweep`), a recorded session played
/// (`--replay`), or the preset with its `--set` overrides.
fn open_app(preset: Option<&str>, args: &Options, config: Config) -> Result<App, String> {
    if let Some(file) = &args.sweep {
        if preset.is_some() || !args.set.is_empty() {
            return Err(
                "--sweep opens the sweep's own preset: give no PRESET and no --set".to_string(),
            );
        }
        sweep_app(file, config)
    } else if let Some(file) = &args.replay {
        if preset.is_some() || !args.set.is_empty() {
            return Err(
                "--replay plays the recorded preset: give no PRESET and no --set".to_string(),
            );
        }
        use crate::files::journal;
        let j = journal::read_text(file)
            .map_err(|e| e.to_string())
            .and_then(|t| journal::Journal::parse(&t).map_err(|e| e.to_string()))
            .map_err(|e| format!("--replay {}: {e}", file.display()))?;
        let h = &j.header;
        let origin = j.origin().clone();
        let mut app = App::with_origin(h.preset.clone(), Some(origin), &h.stem, &h.source, config);
        let cut = j
            .cut
            .map(|line| journal::cut_short(file, line, j.entries.len()));
        app.play(j.entries);
        if let Some(text) = cut {
            // On standard error (seen after the workbench leaves), and in its status line.
            use std::io::Write as _;
            let line = format!("warning: {}\n", crate::fmt::printable_lines(&text));
            let _ = io::stderr().write_all(line.as_bytes());
            update(&mut app, Action::Notice { text, error: true });
        }
        Ok(app)
    } else {
        Ok(App::open(load(preset, &args.set)?, config))
    }
}

/// The app of a sweep's file: its base preset, paused, the map open.
fn sweep_app(file: &std::path::Path, config: Config) -> Result<App, String> {
    let table = crate::sweep::table::SweepTable::load(file)
        .map_err(|e| format!("--sweep {}: {e}", file.display()))?;
    let base_err =
        |e: &dyn std::fmt::Display| format!("--sweep {}: its base preset: {e}", file.display());
    let mut base: crate::sim::Scenario =
        serde_json::from_value(table.meta.base.clone()).map_err(|e| base_err(&e))?;
    preset::read_fuzzy(&mut base, std::path::Path::new("")).map_err(|e| base_err(&e))?;
    let name = table.meta.spec.preset.clone();
    let stem = preset::stem_of(&name);
    let origin = preset::case::builtin_named(&name).cloned();
    let mut app = App::with_origin(base, origin, &stem, &name, config);
    app.set_paused(true);
    app.set_sweep(table);
    Ok(app)
}

/// Creates the session journal (never over an existing file) and writes its header.
fn open_journal(file: &std::path::Path, app: &App) -> Result<io::BufWriter<std::fs::File>, String> {
    use std::io::Write as _;
    let f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(file)
        .map_err(|e| match e.kind() {
            io::ErrorKind::AlreadyExists => "already exists (not replacing it)".to_string(),
            _ => e.to_string(),
        })?;
    let mut w = io::BufWriter::new(f);
    let header = crate::files::journal::Header {
        armlab_journal: crate::files::journal::VERSION,
        armlab_version: env!("CARGO_PKG_VERSION").to_string(),
        source: app.source().to_string(),
        stem: app.stem().to_string(),
        preset: app.lab().scenario().clone(),
    };
    writeln!(w, "{}", crate::files::journal::header_line(&header))
        .and_then(|()| w.flush())
        .map_err(|e| e.to_string())?;
    Ok(w)
}

/// What the event loop holds for the effects: the channel results come back on (the session
/// journal, `--record`, is [`super::record`]'s).
pub struct Edge {
    done: mpsc::Sender<Action>,
}

/// Applies an action; effects go to a worker thread (exports), to the journal, or are carried
/// out at once (listing, reading and saving presets: small), their results queued on `done`.
fn dispatch(app: &mut App, action: Action, edge: &mut Edge) {
    let mut queue = vec![action];
    while let Some(a) = queue.pop() {
        for e in update(app, a) {
            match e {
                Effect::Export(job) => {
                    let tx = edge.done.clone();
                    std::thread::spawn(move || {
                        let _ = tx.send(Action::ExportDone(super::effects::export(&job)));
                    });
                }
                Effect::Record(line) => {
                    if let Err(text) = super::record::write(&line) {
                        queue.push(Action::Notice { text, error: true });
                    }
                }
                other => queue.extend(perform(other)),
            }
        }
    }
    super::record::note_steps(app.lab().steps_taken());
}

fn handle(app: &mut App, ev: &Event, edge: &mut Edge) {
    match ev {
        Event::Key(k) => {
            if let Some(a) = action_for(app.mode(), k) {
                dispatch(app, a, edge);
            }
        }
        Event::Paste(text) => dispatch(
            app,
            Action::Pasted {
                chars: text.chars().count(),
            },
            edge,
        ),
        // Resize (and anything else) only needs a redraw, which follows.
        _ => {}
    }
}

/// The longest wall-clock interval one tick accounts for: two frames, and at least half a
/// second. At any `--fps` a normal frame is advanced in full (simulated time follows the wall
/// clock times the speed); a longer gap (the process was stopped) is not caught up.
pub fn tick_wall(elapsed: Duration, frame: Duration) -> Duration {
    elapsed.min(frame.max(Duration::from_millis(250)) * 2)
}

/// How long the loop waits for input while paused: it wakes this often to redraw after the
/// terminal was entered again (SIGCONT), and otherwise sleeps.
const IDLE_WAIT: Duration = Duration::from_millis(250);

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
    let (done_tx, done_rx) = mpsc::channel::<Action>();
    let mut edge = Edge { done: done_tx };
    // Steps one tick may take: adapted to this machine so that a tick costs about half a frame.
    let mut max_steps: u64 = 20_000;
    loop {
        while let Ok(a) = done_rx.try_recv() {
            dispatch(app, a, &mut edge);
        }
        draw(terminal, app, theme, &mut cache, &mut last_tick)?;
        if app.quit {
            return Ok(());
        }
        if !app.running() {
            idle(app, &mut edge, &mut last_tick)?;
            continue;
        }
        let deadline = last_tick + frame;
        let timeout = deadline.saturating_duration_since(Instant::now());
        if event::poll(timeout)? {
            handle_pending(app, &mut edge)?;
            if Instant::now() < deadline || !app.running() {
                // Redraw at once for the key; the clock ticks on at the next deadline.
                if !app.running() {
                    last_tick = Instant::now();
                }
                continue;
            }
        }
        let now = Instant::now();
        let dt = tick_wall(now.duration_since(last_tick), frame);
        last_tick = now;
        tick(app, &mut edge, dt, frame, &mut max_steps);
    }
}

/// Draws a frame, unless the supervisor is restoring or re-entering the terminal; after it
/// re-entered, the frame is drawn whole and the clock (`last_tick`) does not catch up on the
/// stop.
fn draw(
    terminal: &mut DefaultTerminal,
    app: &App,
    theme: &Theme,
    cache: &mut Cache,
    last_tick: &mut Instant,
) -> io::Result<()> {
    // No frame while the supervisor restores or re-enters the terminal.
    let _screen = term::screen();
    if term::take_redraw() {
        // A fresh terminal object draws the next frame whole. (Terminal::clear would ask the
        // terminal for the cursor position, and wait for an answer.)
        ratatui::crossterm::execute!(io::stdout(), Clear(ClearType::All))?;
        *terminal = Terminal::new(CrosstermBackend::new(io::stdout()))?;
        // Stopped for a while: the clock does not catch up on the stop.
        *last_tick = Instant::now();
    }
    terminal.draw(|f| {
        let area = f.area();
        ui::render(app, theme, cache, area, f.buffer_mut());
    })?;
    Ok(())
}

/// Paused or finished: sleeps until the user does something (or, while an export is written,
/// wakes a few times a second to redraw its progress), then handles what came.
fn idle(app: &mut App, edge: &mut Edge, last_tick: &mut Instant) -> io::Result<()> {
    let wait = if app.exporting().is_some() {
        Duration::from_millis(100)
    } else {
        IDLE_WAIT
    };
    if event::poll(wait)? {
        handle_pending(app, edge)?;
        *last_tick = Instant::now();
    }
    Ok(())
}

/// Handles every event waiting, without waiting for more.
fn handle_pending(app: &mut App, edge: &mut Edge) -> io::Result<()> {
    while event::poll(Duration::ZERO)? {
        handle(app, &event::read()?, edge);
    }
    Ok(())
}

/// Advances the run by `dt` of wall clock, at most `max_steps` steps, and adapts `max_steps`
/// so that a tick costs about half a `frame` on this machine.
fn tick(app: &mut App, edge: &mut Edge, dt: Duration, frame: Duration, max_steps: &mut u64) {
    let before = app.lab().steps_taken();
    let t0 = Instant::now();
    let tick = Action::Tick {
        dt_wall_s: dt.as_secs_f64(),
        max_steps: *max_steps,
    };
    dispatch(app, tick, edge);
    let took = t0.elapsed().as_secs_f64();
    let taken = app.lab().steps_taken() - before;
    if taken >= 100 && took > 0.0 {
        let rate = taken as f64 / took;
        let target = (rate * frame.as_secs_f64() * 0.5) as u64;
        *max_steps = target.clamp(1_000, 2_000_000);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_slow_frame_rate_advances_the_whole_frame() {
        let s = Duration::from_secs;
        // --fps 1: a one-second frame is one second of wall clock, not 250 ms.
        assert_eq!(tick_wall(s(1), s(1)), s(1));
        assert_eq!(
            tick_wall(Duration::from_millis(33), s(1) / 30),
            Duration::from_millis(33)
        );
        // A stop of a minute is not caught up.
        assert_eq!(tick_wall(s(60), s(1)), s(2));
        assert_eq!(tick_wall(s(60), s(1) / 30), Duration::from_millis(500));
    }
}

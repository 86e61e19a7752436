//! Shared by tests/tui/frame_bytes.rs and benches/frame.rs: the workbench drawn through a real
//! crossterm backend into a byte-counting writer, driven by simulated time only.

#![allow(dead_code)]

use std::cell::Cell;
use std::io::Write;
use std::rc::Rc;

use armlab::app::{Action, App, Config, update};
use armlab::ui::theme::{ColorMode, Theme};
use armlab::ui::{self, Cache};
use ratatui::backend::CrosstermBackend;
use ratatui::layout::Rect;
use ratatui::symbols::Marker;
use ratatui::{Terminal, TerminalOptions, Viewport};

/// Counts the bytes written through it.
#[derive(Clone, Default)]
pub struct Count(pub Rc<Cell<usize>>);

impl Write for Count {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.0.set(self.0.get() + b.len());
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// The fixed preset the frame figures are taken on (the built-in default, case 1, m2 = 3 kg).
pub const CASE: &str = include_str!("../tui_fixture/case1-m2-3.toml");

/// A workbench at simulated time `t_s`, drawn into a counting crossterm terminal of `w × h`.
pub struct Rig {
    /// The app.
    pub app: App,
    /// Its theme.
    pub theme: Theme,
    /// The terminal over the counting writer.
    pub term: Terminal<CrosstermBackend<Count>>,
    /// Reused drawing buffers.
    pub cache: Cache,
    /// Bytes written so far.
    pub count: Count,
}

impl Rig {
    /// A rig advanced to `t_s` of simulated time, its first (full) frame already drawn.
    pub fn new(mode: ColorMode, w: u16, h: u16, t_s: f64) -> Self {
        Rig::with(mode, w, h, t_s, &[])
    }

    /// [`Rig::new`], with `first` applied at `t_s` (a reference pinned, a cursor on).
    pub fn with(mode: ColorMode, w: u16, h: u16, t_s: f64, first: &[Action]) -> Self {
        let scn = armlab::preset::parse(CASE).unwrap();
        let mut app = App::new(scn, "case1-m2-3", "case1-m2-3", Config::default());
        update(
            &mut app,
            Action::Tick {
                dt_wall_s: t_s,
                max_steps: u64::MAX,
            },
        );
        for a in first {
            update(&mut app, a.clone());
        }
        let count = Count::default();
        let opts = TerminalOptions {
            viewport: Viewport::Fixed(Rect::new(0, 0, w, h)),
        };
        let term = Terminal::with_options(CrosstermBackend::new(count.clone()), opts).unwrap();
        let mut rig = Rig {
            app,
            theme: Theme::new(mode, Marker::Braille),
            term,
            cache: Cache::default(),
            count,
        };
        rig.frame();
        rig
    }

    /// Advances one frame's worth of simulated time at 1× and 30 frames/s, draws, and returns
    /// the bytes that frame wrote.
    pub fn frame(&mut self) -> usize {
        update(
            &mut self.app,
            Action::Tick {
                dt_wall_s: 1.0 / 30.0,
                max_steps: u64::MAX,
            },
        );
        let before = self.count.0.get();
        let (app, theme, cache) = (&self.app, &self.theme, &mut self.cache);
        self.term
            .draw(|f| {
                let a = f.area();
                ui::render(app, theme, cache, a, f.buffer_mut());
            })
            .unwrap();
        self.count.0.get() - before
    }
}

/// Bytes of `n` steady-state frames at `w × h`, after 12 s of simulated time: (mean, worst).
pub fn steady_bytes(mode: ColorMode, w: u16, h: u16, n: usize) -> (f64, usize) {
    steady_bytes_with(mode, w, h, n, &[])
}

/// [`steady_bytes`] with `first` applied before the frames (at 12 s).
pub fn steady_bytes_with(
    mode: ColorMode,
    w: u16,
    h: u16,
    n: usize,
    first: &[Action],
) -> (f64, usize) {
    let mut rig = Rig::with(mode, w, h, 12.0, first);
    let mut total = 0;
    let mut worst = 0;
    for _ in 0..n {
        let b = rig.frame();
        total += b;
        worst = worst.max(b);
    }
    (total as f64 / n as f64, worst)
}

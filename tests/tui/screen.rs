//! What several tui test modules share: running a workbench to a time, rendering it into a
//! Buffer, reading the Buffer back as text, the usual themes.

use armlab::app::App;
use armlab::ui::theme::{ColorMode, Theme};
use armlab::ui::{self, Cache};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::symbols::Marker;

/// Runs to simulated time `t` (from where the run is; never back) and pauses.
pub fn run_to(app: &mut App, t: f64) {
    let dt = app.lab().scenario().sim.dt_s;
    let n = ((t / dt).round() as u64).saturating_sub(app.lab().steps_taken());
    app.set_paused(true);
    app.advance(n);
}

/// The whole workbench drawn into a fresh `w × h` buffer.
pub fn render(app: &App, theme: &Theme, w: u16, h: u16) -> Buffer {
    let area = Rect::new(0, 0, w, h);
    let mut buf = Buffer::empty(area);
    ui::render(app, theme, &mut Cache::default(), area, &mut buf);
    buf
}

/// The buffer's text, a line per row.
pub fn text(buf: &Buffer) -> String {
    armlab::ui::ansi::plain(buf)
}

pub fn theme(mode: ColorMode) -> Theme {
    Theme::new(mode, Marker::Braille)
}

pub fn colour() -> Theme {
    theme(ColorMode::TrueColor)
}

pub fn mono() -> Theme {
    theme(ColorMode::Mono)
}

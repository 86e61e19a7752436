//! Frame cost of the workbench at 120×40: time to render, and bytes a real (crossterm) backend
//! writes per steady-state frame while running at 1× and 30 frames/s. Ignored by default (timing
//! belongs in release builds): `cargo test --release --test tui_perf -- --ignored --nocapture`.

use std::cell::Cell;
use std::io::Write;
use std::rc::Rc;
use std::time::Instant;

use armlab::app::{Action, App, Config, update};
use armlab::ui::theme::{ColorMode, Theme};
use armlab::ui::{self, Cache};
use ratatui::backend::CrosstermBackend;
use ratatui::layout::Rect;
use ratatui::symbols::Marker;
use ratatui::{Terminal, TerminalOptions, Viewport};

/// Counts what the backend writes.
#[derive(Clone, Default)]
struct Count(Rc<Cell<usize>>);

impl Write for Count {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.0.set(self.0.get() + b.len());
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

const CASE: &str = include_str!("tui_fixture/case1-m2-3.toml");

#[test]
#[ignore = "timing: run in release with --ignored"]
fn frame_cost_at_120x40() {
    for mode in [ColorMode::TrueColor, ColorMode::Indexed256, ColorMode::Mono] {
        let scn = armlab::preset::parse(CASE).unwrap();
        let mut app = App::new(scn, "case1-m2-3", "case1-m2-3", Config::default());
        let theme = Theme::new(mode, Marker::Braille);
        let count = Count::default();
        let backend = CrosstermBackend::new(count.clone());
        let opts = TerminalOptions {
            viewport: Viewport::Fixed(Rect::new(0, 0, 120, 40)),
        };
        let mut term = Terminal::with_options(backend, opts).unwrap();
        let mut cache = Cache::default();
        // Warm up past the transient so the window scrolls.
        update(
            &mut app,
            Action::Tick {
                dt_wall_s: 12.0,
                max_steps: u64::MAX,
            },
        );
        let frames = 300;
        let (mut render_s, mut bytes, mut worst) = (0.0, 0usize, 0usize);
        for i in 0..frames {
            update(
                &mut app,
                Action::Tick {
                    dt_wall_s: 1.0 / 30.0,
                    max_steps: u64::MAX,
                },
            );
            let before = count.0.get();
            let t0 = Instant::now();
            term.draw(|f| {
                let a = f.area();
                ui::render(&app, &theme, &mut cache, a, f.buffer_mut());
            })
            .unwrap();
            render_s += t0.elapsed().as_secs_f64();
            let n = count.0.get() - before;
            if i > 0 {
                // The first frame draws everything; the rest are steady state.
                bytes += n;
                worst = worst.max(n);
            }
        }
        println!(
            "{mode:?}: {:.3} ms/frame (render + diff + write), steady {:.0} B/frame mean, {worst} B worst",
            render_s / f64::from(frames) * 1e3,
            bytes as f64 / f64::from(frames - 1)
        );
        assert!(
            worst <= 8 * 1024,
            "{mode:?}: a steady frame wrote {worst} B"
        );
    }
}

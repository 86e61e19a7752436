//! Benchmarks of the workbench's frames: one full frame rendered at 120×40 into a Buffer
//! (TestBackend's path), and one steady-state frame rendered, diffed and written through a
//! crossterm backend. The bytes such a frame writes are printed first (they are deterministic;
//! tests/tui/frame_bytes.rs holds the bound).
//! `cargo bench --bench frame`

#[path = "../tests/support/frames.rs"]
mod frames;

use std::hint::black_box;

use armlab::app::{App, Config};
use armlab::ui::theme::{ColorMode, Theme};
use armlab::ui::{self, Cache};
use criterion::{Criterion, criterion_group, criterion_main};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::symbols::Marker;

fn benches(c: &mut Criterion) {
    for (w, h) in [(120u16, 40u16), (80, 24)] {
        for mode in [ColorMode::TrueColor, ColorMode::Mono] {
            let (mean, worst) = frames::steady_bytes(mode, w, h, 90);
            eprintln!("bytes per steady frame {w}x{h} {mode:?}: {mean:.0} mean, {worst} worst");
        }
    }

    let scn = armlab::preset::parse(frames::CASE).unwrap();
    let mut app = App::new(scn, "case1-m2-3", "case1-m2-3", Config::default());
    armlab::app::update(
        &mut app,
        armlab::app::Action::Tick {
            dt_wall_s: 12.0,
            max_steps: u64::MAX,
        },
    );
    let theme = Theme::new(ColorMode::TrueColor, Marker::Braille);
    let mut term = Terminal::new(TestBackend::new(120, 40)).unwrap();
    let mut cache = Cache::default();
    c.bench_function("frame_render_120x40_testbackend", |b| {
        b.iter(|| {
            term.draw(|f| {
                let a = f.area();
                ui::render(black_box(&app), &theme, &mut cache, a, f.buffer_mut());
            })
            .unwrap();
        })
    });

    // The errors with the preset's run pinned behind them and the time cursor on: the
    // reference's traces, the Measures' ref and Δ % columns, the cursor's readout.
    let scn = armlab::preset::parse(frames::CASE).unwrap();
    let mut pinned = App::new(scn, "case1-m2-3", "case1-m2-3", Config::default());
    let tick = armlab::app::Action::Tick {
        dt_wall_s: 12.0,
        max_steps: u64::MAX,
    };
    armlab::app::update(&mut pinned, tick);
    armlab::app::update(
        &mut pinned,
        armlab::app::Action::PinReference { preset: true },
    );
    armlab::app::update(&mut pinned, armlab::app::Action::ToggleCursor);
    c.bench_function("frame_render_120x40_reference_cursor", |b| {
        b.iter(|| {
            term.draw(|f| {
                let a = f.area();
                ui::render(black_box(&pinned), &theme, &mut cache, a, f.buffer_mut());
            })
            .unwrap();
        })
    });

    // The rule panel in focus: its trail recounts the last period's firings every frame.
    app.view.focus = armlab::app::Panel::Rules;
    c.bench_function("frame_render_120x40_rules_panel", |b| {
        b.iter(|| {
            term.draw(|f| {
                let a = f.area();
                ui::render(black_box(&app), &theme, &mut cache, a, f.buffer_mut());
            })
            .unwrap();
        })
    });

    // The arm in focus: at 120×40 it takes the fuzzy column; at 200×50 it has its own beside
    // the plots and the fuzzy panels.
    app.view.focus = armlab::app::Panel::Arm;
    c.bench_function("frame_render_120x40_arm_panel", |b| {
        b.iter(|| {
            term.draw(|f| {
                let a = f.area();
                ui::render(black_box(&app), &theme, &mut cache, a, f.buffer_mut());
            })
            .unwrap();
        })
    });
    let mut wide = Terminal::new(TestBackend::new(200, 50)).unwrap();
    c.bench_function("frame_render_200x50_arm_column", |b| {
        b.iter(|| {
            wide.draw(|f| {
                let a = f.area();
                ui::render(black_box(&app), &theme, &mut cache, a, f.buffer_mut());
            })
            .unwrap();
        })
    });

    for (w, h) in [(120u16, 40u16), (80, 24)] {
        let mut rig = frames::Rig::new(ColorMode::TrueColor, w, h, 12.0);
        c.bench_function(&format!("frame_tick_render_write_{w}x{h}_crossterm"), |b| {
            b.iter(|| black_box(rig.frame()))
        });
    }
}

criterion_group!(frame, benches);
criterion_main!(frame);

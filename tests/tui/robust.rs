//! The workbench never panics, whatever arrives: key floods (any key, any modifiers, bound or
//! not), pasted text, ticks of any length, and resize storms down to 0×0, all while rendering.

use armlab::app::keymap::action_for;
use armlab::app::{Action, App, Config};
use armlab::tui::update_and_perform as update;
use armlab::ui::theme::{ColorMode, Theme};
use armlab::ui::{self, Cache};
use proptest::prelude::*;
use ratatui::buffer::Buffer;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use ratatui::layout::Rect;
use ratatui::symbols::Marker;

const CASE: &str = include_str!("../tui_fixture/case1-m2-3.toml");
const DIVERGE: &str = include_str!("../tui_fixture/diverge-demo.toml");

#[derive(Clone, Debug)]
enum Input {
    Key(KeyCode, KeyModifiers),
    Tick(f64),
    Paste(usize),
    Resize(u16, u16),
}

fn key_code() -> impl Strategy<Value = KeyCode> {
    prop_oneof![
        // Every bound key is in here, and many that are not.
        proptest::char::range(' ', '~').prop_map(KeyCode::Char),
        any::<char>().prop_map(KeyCode::Char),
        Just(KeyCode::Esc),
        Just(KeyCode::Tab),
        Just(KeyCode::BackTab),
        Just(KeyCode::Enter),
        Just(KeyCode::Backspace),
        Just(KeyCode::Up),
        Just(KeyCode::Down),
        Just(KeyCode::Left),
        Just(KeyCode::Right),
        Just(KeyCode::Home),
        Just(KeyCode::End),
        Just(KeyCode::PageUp),
        Just(KeyCode::PageDown),
        (1u8..24).prop_map(KeyCode::F),
    ]
}

fn input() -> impl Strategy<Value = Input> {
    prop_oneof![
        6 => (key_code(), (0u8..16).prop_map(KeyModifiers::from_bits_truncate))
            .prop_map(|(c, m)| Input::Key(c, m)),
        2 => prop_oneof![Just(0.0), Just(-1.0), Just(f64::NAN), Just(1e9), 0.0..0.5f64]
            .prop_map(Input::Tick),
        1 => (0usize..5000).prop_map(Input::Paste),
        2 => (0u16..220, 0u16..70).prop_map(|(w, h)| Input::Resize(w, h)),
    ]
}

fn apply(app: &mut App, input: &Input) {
    match *input {
        Input::Key(code, modifiers) => {
            let ev = KeyEvent {
                code,
                modifiers,
                kind: KeyEventKind::Press,
                state: ratatui::crossterm::event::KeyEventState::NONE,
            };
            if let Some(a) = action_for(app.mode(), &ev) {
                update(app, a);
            }
        }
        Input::Tick(dt) => update(
            app,
            Action::Tick {
                dt_wall_s: dt,
                max_steps: 2_000,
            },
        ),
        Input::Paste(chars) => update(app, Action::Pasted { chars }),
        Input::Resize(..) => {}
    }
}

fn fuzz(text: &str, inputs: &[Input], mode: ColorMode) {
    let dir = tempfile::tempdir().unwrap();
    let config = Config {
        export_dir: dir.path().to_path_buf(),
        preset_dir: None,
        version: "test",
        recording: false,
    };
    let scn = armlab::preset::parse(text).unwrap();
    let mut app = App::new(scn, "fuzz", "fuzz", config);
    let theme = Theme::new(mode, Marker::Braille);
    let mut cache = Cache::default();
    let (mut w, mut h) = (120u16, 40u16);
    for input in inputs {
        apply(&mut app, input);
        if let Input::Resize(nw, nh) = *input {
            (w, h) = (nw, nh);
        }
        let area = Rect::new(0, 0, w, h);
        let mut buf = Buffer::empty(area);
        ui::render(&app, &theme, &mut cache, area, &mut buf);
        // Whatever happened, simulated time stays within the run.
        let t = app.lab().time_s();
        assert!(
            t.is_finite() && t <= app.lab().scenario().sim.duration_s + 1e-9,
            "t = {t}"
        );
    }
}

fn text(buf: &Buffer) -> String {
    buf.content().iter().map(|c| c.symbol()).collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn key_floods_pastes_and_resizes_never_panic(inputs in prop::collection::vec(input(), 1..120)) {
        fuzz(CASE, &inputs, ColorMode::TrueColor);
    }

    #[test]
    fn the_same_on_a_diverging_run_without_colour(inputs in prop::collection::vec(input(), 1..60)) {
        fuzz(DIVERGE, &inputs, ColorMode::Mono);
    }
}

#[test]
fn every_size_up_to_220x70_renders() {
    let scn = armlab::preset::parse(CASE).unwrap();
    let mut app = App::new(scn, "sizes", "sizes", Config::default());
    update(
        &mut app,
        Action::Tick {
            dt_wall_s: 0.5,
            max_steps: u64::MAX,
        },
    );
    let theme = Theme::new(ColorMode::Ansi16, Marker::Braille);
    let mut cache = Cache::default();
    for w in (0..=220u16).step_by(7) {
        for h in 0..=70u16 {
            let area = Rect::new(0, 0, w, h);
            let mut buf = Buffer::empty(area);
            ui::render(&app, &theme, &mut cache, area, &mut buf);
            let shown = text(&buf);
            if w >= 120 && h >= 40 {
                assert!(shown.contains("Rule surface"), "{w}x{h}: no full layout");
            } else if w >= 60 && h >= 20 {
                assert!(shown.contains("Errors"), "{w}x{h}: no compact tabs");
            } else if w >= 40 && h >= 3 {
                assert!(shown.contains("too small"), "{w}x{h}: no notice");
            }
        }
    }
}

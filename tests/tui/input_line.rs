//! The tuning panel's line editor (issue 20, item 4): real key events through the keymap and
//! the one update function, the state the app holds (text, cursor, selection, the reason of a
//! refusal), the limits a nudge has, and the dialog as drawn (snapshots).

use armlab::app::keymap::action_for;
use armlab::app::{Action, App, Config, Mode, Overlay};
use armlab::ui::theme::{ColorMode, Theme};
use armlab::ui::{self, Cache};
use ratatui::buffer::Buffer;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::layout::Rect;
use ratatui::symbols::Marker;

const CASE: &str = include_str!("../tui_fixture/case1-m2-3.toml");

fn app() -> App {
    let scn = armlab::preset::parse(CASE).expect("fixture parses");
    let config = Config {
        preset_dir: None,
        version: "test",
        ..Config::default()
    };
    let mut a = App::new(scn, "case1-m2-3", "case1-m2-3", config);
    armlab::tui::update_and_perform(&mut a, Action::TogglePause);
    armlab::tui::update_and_perform(&mut a, Action::FocusTuning);
    a
}

/// Presses `code` (with Ctrl when `ctrl`) as the edge does: keymap, then update.
fn press(a: &mut App, code: KeyCode, ctrl: bool) {
    let mods = if ctrl {
        KeyModifiers::CONTROL
    } else {
        KeyModifiers::NONE
    };
    let action = action_for(a.mode(), &KeyEvent::new(code, mods))
        .unwrap_or_else(|| panic!("{code:?} does nothing in {:?}", a.mode()));
    armlab::tui::update_and_perform(a, action);
}

fn typed(a: &mut App, s: &str) {
    s.chars().for_each(|c| press(a, KeyCode::Char(c), false));
}

/// The line's text, its cursor, whether it is all selected, and why it was refused.
fn line(a: &App) -> (String, usize, bool, Option<String>) {
    let Overlay::Input { editor, .. } = &a.view.overlay else {
        panic!("no input line open: {:?}", a.view.overlay);
    };
    (
        editor.value().to_string(),
        editor.cursor(),
        editor.selected(),
        editor.rejected().map(str::to_string),
    )
}

fn plain(a: &App, w: u16, h: u16) -> String {
    let area = Rect::new(0, 0, w, h);
    let mut buf = Buffer::empty(area);
    let theme = Theme::new(ColorMode::Mono, Marker::Braille);
    ui::render(a, &theme, &mut Cache::default(), area, &mut buf);
    armlab::ui::ansi::plain(&buf)
}

#[test]
fn the_cursor_keys_edit_the_line_in_place() {
    let mut a = app();
    press(&mut a, KeyCode::Enter, false);
    assert_eq!(a.mode(), Mode::Input);
    assert_eq!(
        line(&a),
        ("45".into(), 2, true, None),
        "the value, selected"
    );
    typed(&mut a, "50");
    assert_eq!(line(&a), ("50".into(), 2, false, None), "typed over");
    press(&mut a, KeyCode::Home, false);
    typed(&mut a, "1");
    assert_eq!(line(&a).0, "150");
    assert_eq!(line(&a).1, 1);
    press(&mut a, KeyCode::End, false);
    press(&mut a, KeyCode::Backspace, false);
    assert_eq!(line(&a).0, "15");
    press(&mut a, KeyCode::Left, false);
    press(&mut a, KeyCode::Left, false);
    press(&mut a, KeyCode::Delete, false);
    assert_eq!((line(&a).0, line(&a).1), ("5".into(), 0));
    press(&mut a, KeyCode::Right, false);
    typed(&mut a, ".5");
    press(&mut a, KeyCode::Char('a'), true);
    typed(&mut a, "4");
    assert_eq!((line(&a).0, line(&a).1), ("45.5".into(), 1));
    press(&mut a, KeyCode::Char('e'), true);
    assert_eq!(line(&a).1, 4);
    press(&mut a, KeyCode::Char('u'), true);
    assert_eq!(line(&a), (String::new(), 0, false, None), "Ctrl-U clears");
    typed(&mut a, "52.5");
    press(&mut a, KeyCode::Enter, false);
    assert_eq!(a.view.overlay, Overlay::None);
    assert_eq!(a.lab().scenario().ctl.fuzzy.ge, 52.5);
}

#[test]
fn esc_cancels_and_keeps_the_value() {
    let mut a = app();
    press(&mut a, KeyCode::Enter, false);
    typed(&mut a, "7");
    press(&mut a, KeyCode::Esc, false);
    assert_eq!(a.view.overlay, Overlay::None);
    assert_eq!(a.lab().scenario().ctl.fuzzy.ge, 45.0);
    assert!(!a.values_tuned());
}

#[test]
fn a_typed_value_beyond_the_nudge_limits_is_refused_and_stays_editable() {
    let mut a = app();
    press(&mut a, KeyCode::Enter, false);
    typed(&mut a, "9.1e13");
    press(&mut a, KeyCode::Enter, false);
    assert_eq!(a.lab().scenario().ctl.fuzzy.ge, 45.0, "kept");
    let (text, _, selected, why) = line(&a);
    assert_eq!(text, "9.1e13", "the entry stays");
    assert!(selected);
    assert_eq!(why.as_deref(), Some("above 1e12"), "the line says why");
    let st = a.view.status.clone().unwrap();
    assert!(
        st.error
            && st.text
                == "fuzzy.ge = 9.1e13 refused: above 1e12 (allowed: > 0, |v| 1e-9 … 1e12); \
                    Esc cancels",
        "{}",
        st.text
    );
    // New keys replace the refused entry, not append to it.
    typed(&mut a, "4");
    assert_eq!(line(&a), ("4".into(), 1, false, None));
    // Below the floor too (0 would be the schema's to refuse: ge > 0).
    press(&mut a, KeyCode::Char('u'), true);
    typed(&mut a, "1e-12");
    press(&mut a, KeyCode::Enter, false);
    assert_eq!(line(&a).3.as_deref(), Some("below 1e-9"));
    // An arrow keeps the refused text, to fix it in place.
    press(&mut a, KeyCode::End, false);
    press(&mut a, KeyCode::Backspace, false);
    press(&mut a, KeyCode::Backspace, false);
    typed(&mut a, "1");
    assert_eq!(line(&a).0, "1e-1");
    press(&mut a, KeyCode::Enter, false);
    assert_eq!(a.view.overlay, Overlay::None);
    assert_eq!(a.lab().scenario().ctl.fuzzy.ge, 0.1);
}

#[test]
fn the_schema_range_refusal_is_said_in_the_line() {
    let mut a = app();
    press(&mut a, KeyCode::Enter, false);
    typed(&mut a, "-3");
    press(&mut a, KeyCode::Enter, false);
    let why = line(&a).3.expect("refused");
    let st = a.view.status.clone().unwrap().text;
    assert!(
        st.starts_with("fuzzy.ge refused") && st.contains("> 0"),
        "{st}"
    );
    assert!(why.contains("> 0") && st.contains(&why), "{why}");
}

#[test]
fn the_line_opens_on_the_shortest_form_of_a_nudged_value() {
    let mut a = app();
    armlab::tui::update_and_perform(
        &mut a,
        Action::Nudge {
            up: true,
            big: false,
        },
    );
    press(&mut a, KeyCode::Enter, false);
    assert_eq!(line(&a).0, "49.5");
}

#[test]
fn the_line_with_its_cursor_80x24() {
    let mut a = app();
    press(&mut a, KeyCode::Enter, false);
    typed(&mut a, "47.25");
    press(&mut a, KeyCode::Left, false);
    press(&mut a, KeyCode::Left, false);
    insta::assert_snapshot!(plain(&a, 80, 24));
}

#[test]
fn the_line_after_a_refusal_120x40() {
    let mut a = app();
    press(&mut a, KeyCode::Enter, false);
    typed(&mut a, "9.1e13");
    press(&mut a, KeyCode::Enter, false);
    insta::assert_snapshot!(plain(&a, 120, 40));
}

#[test]
fn the_line_as_opened_60x20() {
    let mut a = app();
    press(&mut a, KeyCode::Enter, false);
    insta::assert_snapshot!(plain(&a, 60, 20));
}

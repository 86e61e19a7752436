//! The one keymap: every key the workbench understands, the action it maps to, and the line the
//! help overlay shows for it. Help is generated from this table, so it cannot drift.

use crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

use super::action::Action;
use super::view::Panel;

/// One key (with Ctrl when `ctrl`; Shift is implied by the character itself, e.g. `>`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Key {
    /// The key.
    pub code: KeyCode,
    /// Whether Ctrl must be held.
    pub ctrl: bool,
}

const fn ch(c: char) -> Key {
    Key {
        code: KeyCode::Char(c),
        ctrl: false,
    }
}

const fn code(code: KeyCode) -> Key {
    Key { code, ctrl: false }
}

const fn ctrl(c: char) -> Key {
    Key {
        code: KeyCode::Char(c),
        ctrl: true,
    }
}

/// A group of keys doing one thing.
#[derive(Clone, Debug)]
pub struct Binding {
    /// The keys, the first one shown first.
    pub keys: &'static [Key],
    /// What they do.
    pub action: Action,
    /// The help text.
    pub help: &'static str,
    /// Shown in the footer, with this short label: always for a global binding (no
    /// `panels`), otherwise while one of its panels has focus.
    pub footer: Option<&'static str>,
    /// The panels the keys belong to (empty: everywhere).
    pub panels: &'static [Panel],
}

const ALL: &[Panel] = &[];
const PLOTS: &[Panel] = &[Panel::Errors, Panel::Fnn];
const TUNE: &[Panel] = &[Panel::Tuning];
const ARROWS: &[Panel] = &[Panel::Errors, Panel::Fnn, Panel::Tuning];
/// The panels that show one joint: their footers name the joint keys first.
const JOINT: &[Panel] = &[Panel::Surface, Panel::Rules];

const fn bind(
    keys: &'static [Key],
    action: Action,
    help: &'static str,
    footer: Option<&'static str>,
    panels: &'static [Panel],
) -> Binding {
    Binding {
        keys,
        action,
        help,
        footer,
        panels,
    }
}

/// The keymap, in help order.
pub const KEYMAP: &[Binding] = &[
    bind(
        &[ch(' ')],
        Action::TogglePause,
        "pause / resume",
        Some("pause"),
        ALL,
    ),
    bind(
        &[ch('.')],
        Action::Step { ms: 1 },
        "step 1 ms of simulated time",
        Some("step"),
        ALL,
    ),
    bind(
        &[ch('>')],
        Action::Step { ms: 100 },
        "step 100 ms",
        None,
        ALL,
    ),
    bind(
        &[ch('+'), ch('=')],
        Action::Faster,
        "faster (0.1× … max)",
        Some("speed"),
        ALL,
    ),
    bind(&[ch('-'), ch('_')], Action::Slower, "slower", None, ALL),
    bind(
        &[ch('r')],
        Action::Reset,
        "reset to t = 0, keeping tuned values",
        Some("reset"),
        ALL,
    ),
    bind(
        &[code(KeyCode::Tab)],
        Action::FocusNext,
        "focus the next panel",
        Some("panel"),
        ALL,
    ),
    bind(
        &[code(KeyCode::BackTab)],
        Action::FocusPrev,
        "focus the previous panel",
        None,
        ALL,
    ),
    bind(
        &[ch('z')],
        Action::ZoomPanel,
        "the focused panel full screen / back",
        Some("zoom"),
        ALL,
    ),
    bind(
        &[ch('1')],
        Action::Joint(0),
        "select joint 1",
        Some("/2 joint"),
        JOINT,
    ),
    bind(&[ch('2')], Action::Joint(1), "select joint 2", None, ALL),
    bind(
        &[code(KeyCode::Up), ch('k')],
        Action::Up,
        "previous joint / parameter / entry",
        None,
        ALL,
    ),
    bind(
        &[code(KeyCode::Down), ch('j')],
        Action::Down,
        "next joint / parameter / entry",
        None,
        ALL,
    ),
    bind(
        &[code(KeyCode::Left), ch('h')],
        Action::Left,
        "tuning: −10 %; plots (paused): back in time",
        Some("back"),
        ARROWS,
    ),
    bind(
        &[code(KeyCode::Right), ch('l')],
        Action::Right,
        "tuning: +10 %; plots (paused): forward",
        Some("fwd"),
        ARROWS,
    ),
    bind(
        &[ch('[')],
        Action::ZoomIn,
        "plots: shorter window (to 1 s)",
        Some("narrow"),
        PLOTS,
    ),
    bind(
        &[ch(']')],
        Action::ZoomOut,
        "plots: longer window (to the run)",
        Some("wide"),
        PLOTS,
    ),
    bind(
        &[ch('v')],
        Action::CycleErrorView,
        "errors: own scales / one scale / log10 |e|",
        Some("view"),
        &[Panel::Errors],
    ),
    bind(
        &[ch('L')],
        Action::Nudge {
            up: true,
            big: true,
        },
        "tuning: ×2",
        Some("×2"),
        TUNE,
    ),
    bind(
        &[ch('H')],
        Action::Nudge {
            up: false,
            big: true,
        },
        "tuning: ÷2",
        Some("÷2"),
        TUNE,
    ),
    bind(
        &[ch('u')],
        Action::RestoreParam,
        "tuning: back to the preset's value",
        Some("preset value"),
        TUNE,
    ),
    bind(
        &[ch('t')],
        Action::FocusTuning,
        "focus the tuning panel",
        Some("tune"),
        ALL,
    ),
    bind(
        &[ch('i')],
        Action::ToggleInput,
        "FNN: input em / ėm",
        Some("input"),
        &[Panel::Fnn],
    ),
    bind(
        &[ch('x')],
        Action::ToggleFnnRange,
        "FNN: axis over the visited inputs / all",
        Some("range"),
        &[Panel::Fnn],
    ),
    bind(
        &[ch('f')],
        Action::ToggleCompensator,
        "FNN compensator off / on (τfn = 0, no learning)",
        Some("FNN on/off"),
        ALL,
    ),
    bind(
        &[ch('c')],
        Action::OpenControllers,
        "controllers shown in the plots",
        None,
        ALL,
    ),
    bind(
        &[ch('e')],
        Action::Export,
        "export the run so far (CSV) to exports/",
        Some("export"),
        ALL,
    ),
    bind(
        &[ch('w')],
        Action::Save,
        "save the parameters as a preset",
        Some("save"),
        ALL,
    ),
    bind(
        &[ch('p')],
        Action::OpenPicker,
        "open the preset picker",
        None,
        ALL,
    ),
    bind(
        &[code(KeyCode::Enter)],
        Action::Confirm,
        "tuning: type a value; overlays: choose",
        Some("type"),
        TUNE,
    ),
    bind(
        &[ch('?')],
        Action::ToggleHelp,
        "this help",
        Some("help"),
        ALL,
    ),
    bind(
        &[code(KeyCode::Esc)],
        Action::Back,
        "close the overlay, else quit",
        None,
        ALL,
    ),
    bind(
        &[ch('q')],
        Action::Quit,
        "quit (asks when tuning is unsaved)",
        Some("quit"),
        ALL,
    ),
    bind(
        &[ctrl('c')],
        Action::Interrupt,
        "quit; a second Ctrl-C at once",
        None,
        ALL,
    ),
];

/// The action of a key event, if the keymap has one. Key releases and repeats of other kinds are
/// ignored; Shift is part of the character (`>` rather than Shift-.).
pub fn action_for(ev: &KeyEvent) -> Option<Action> {
    if ev.kind == KeyEventKind::Release {
        return None;
    }
    let ctrl = ev.modifiers.contains(KeyModifiers::CONTROL);
    let code = match ev.code {
        KeyCode::Char(c) if ctrl => KeyCode::Char(c.to_ascii_lowercase()),
        c => c,
    };
    KEYMAP
        .iter()
        .find(|b| b.keys.iter().any(|k| k.code == code && k.ctrl == ctrl))
        .map(|b| b.action.clone())
}

/// How a key is written in help and footer.
pub fn key_label(k: &Key) -> String {
    let base = match k.code {
        KeyCode::Char(' ') => "Space".to_string(),
        KeyCode::Char(c) => c.to_string(),
        KeyCode::Tab => "Tab".into(),
        KeyCode::BackTab => "Shift-Tab".into(),
        KeyCode::Up => "↑".into(),
        KeyCode::Down => "↓".into(),
        KeyCode::Left => "←".into(),
        KeyCode::Right => "→".into(),
        KeyCode::Enter => "Enter".into(),
        KeyCode::Esc => "Esc".into(),
        other => format!("{other:?}"),
    };
    if k.ctrl {
        format!("Ctrl-{}", base.to_uppercase())
    } else {
        base
    }
}

/// All keys of a binding, e.g. `↑ k`.
pub fn keys_label(b: &Binding) -> String {
    b.keys.iter().map(key_label).collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(code: KeyCode, mods: KeyModifiers) -> KeyEvent {
        KeyEvent::new(code, mods)
    }

    #[test]
    fn arrows_and_vim_keys_map_alike() {
        let none = KeyModifiers::NONE;
        assert_eq!(action_for(&key(KeyCode::Up, none)), Some(Action::Up));
        assert_eq!(action_for(&key(KeyCode::Char('k'), none)), Some(Action::Up));
        assert_eq!(action_for(&key(KeyCode::Down, none)), Some(Action::Down));
        assert_eq!(
            action_for(&key(KeyCode::Char('j'), none)),
            Some(Action::Down)
        );
    }

    #[test]
    fn shifted_characters_and_ctrl_c() {
        assert_eq!(
            action_for(&key(KeyCode::Char('>'), KeyModifiers::SHIFT)),
            Some(Action::Step { ms: 100 })
        );

        // Plain c is the controllers overlay, not quit; Ctrl-k is not Up.
        assert_eq!(
            action_for(&key(KeyCode::Char('c'), KeyModifiers::NONE)),
            Some(Action::OpenControllers)
        );
        assert_eq!(
            action_for(&key(KeyCode::Char('c'), KeyModifiers::CONTROL)),
            Some(Action::Interrupt)
        );
        assert_eq!(
            action_for(&key(KeyCode::Char('k'), KeyModifiers::CONTROL)),
            None
        );
    }

    #[test]
    fn no_key_is_bound_twice() {
        let all: Vec<Key> = KEYMAP.iter().flat_map(|b| b.keys.iter().copied()).collect();
        for (i, a) in all.iter().enumerate() {
            assert!(!all[i + 1..].contains(a), "{a:?} bound twice");
        }
    }
}

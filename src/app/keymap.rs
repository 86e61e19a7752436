//! The one keymap: every key the workbench understands, the action it maps to, and the line the
//! help overlay shows for it. Help is generated from this table, so it cannot drift.

use crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

use super::Action;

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
    /// Shown in the footer (the main keys), with this short label.
    pub footer: Option<&'static str>,
}

/// The keymap, in help order.
pub const KEYMAP: &[Binding] = &[
    Binding {
        keys: &[ch(' ')],
        action: Action::TogglePause,
        help: "pause / resume",
        footer: Some("pause"),
    },
    Binding {
        keys: &[ch('.')],
        action: Action::Step { ms: 1 },
        help: "step 1 ms of simulated time",
        footer: Some("step"),
    },
    Binding {
        keys: &[ch('>')],
        action: Action::Step { ms: 100 },
        help: "step 100 ms of simulated time",
        footer: None,
    },
    Binding {
        keys: &[ch('+'), ch('=')],
        action: Action::Faster,
        help: "faster (0.1× … max)",
        footer: Some("speed"),
    },
    Binding {
        keys: &[ch('-'), ch('_')],
        action: Action::Slower,
        help: "slower",
        footer: None,
    },
    Binding {
        keys: &[ch('r')],
        action: Action::Reset,
        help: "reset to t = 0, keeping tuned values",
        footer: Some("reset"),
    },
    Binding {
        keys: &[code(KeyCode::Tab)],
        action: Action::FocusNext,
        help: "focus the next panel",
        footer: Some("panel"),
    },
    Binding {
        keys: &[code(KeyCode::BackTab)],
        action: Action::FocusPrev,
        help: "focus the previous panel",
        footer: None,
    },
    Binding {
        keys: &[ch('1')],
        action: Action::Joint(0),
        help: "select joint 1",
        footer: Some("/2 joint"),
    },
    Binding {
        keys: &[ch('2')],
        action: Action::Joint(1),
        help: "select joint 2",
        footer: None,
    },
    Binding {
        keys: &[code(KeyCode::Up), ch('k')],
        action: Action::Up,
        help: "previous joint / parameter / entry",
        footer: None,
    },
    Binding {
        keys: &[code(KeyCode::Down), ch('j')],
        action: Action::Down,
        help: "next joint / parameter / entry",
        footer: None,
    },
    Binding {
        keys: &[code(KeyCode::Right), ch('l')],
        action: Action::Nudge {
            up: true,
            big: false,
        },
        help: "tuning: +10 %",
        footer: None,
    },
    Binding {
        keys: &[code(KeyCode::Left), ch('h')],
        action: Action::Nudge {
            up: false,
            big: false,
        },
        help: "tuning: −10 %",
        footer: None,
    },
    Binding {
        keys: &[ch('L')],
        action: Action::Nudge {
            up: true,
            big: true,
        },
        help: "tuning: ×2",
        footer: None,
    },
    Binding {
        keys: &[ch('H')],
        action: Action::Nudge {
            up: false,
            big: true,
        },
        help: "tuning: ÷2",
        footer: None,
    },
    Binding {
        keys: &[ch('u')],
        action: Action::RestoreParam,
        help: "tuning: back to the preset's value",
        footer: None,
    },
    Binding {
        keys: &[ch('t')],
        action: Action::FocusTuning,
        help: "focus the tuning panel",
        footer: Some("tune"),
    },
    Binding {
        keys: &[ch('i')],
        action: Action::ToggleInput,
        help: "FNN panel: input em / ėm",
        footer: None,
    },
    Binding {
        keys: &[ch('e')],
        action: Action::Export,
        help: "export the run so far (CSV) to exports/",
        footer: Some("export"),
    },
    Binding {
        keys: &[ch('c')],
        action: Action::OpenControllers,
        help: "controllers shown in the plots",
        footer: Some("ctrls"),
    },
    Binding {
        keys: &[ch('p')],
        action: Action::OpenPicker,
        help: "open the preset picker",
        footer: Some("presets"),
    },
    Binding {
        keys: &[code(KeyCode::Enter)],
        action: Action::Confirm,
        help: "open the preset / show or hide",
        footer: None,
    },
    Binding {
        keys: &[ch('?')],
        action: Action::ToggleHelp,
        help: "this help",
        footer: Some("help"),
    },
    Binding {
        keys: &[code(KeyCode::Esc)],
        action: Action::Back,
        help: "close the overlay, else quit",
        footer: None,
    },
    Binding {
        keys: &[ch('q'), ctrl('c')],
        action: Action::Quit,
        help: "quit",
        footer: Some("quit"),
    },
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
        assert_eq!(
            action_for(&key(KeyCode::Char('c'), KeyModifiers::CONTROL)),
            Some(Action::Quit)
        );
        // Plain c is the controllers overlay, not quit; Ctrl-k is not Up.
        assert_eq!(
            action_for(&key(KeyCode::Char('c'), KeyModifiers::NONE)),
            Some(Action::OpenControllers)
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

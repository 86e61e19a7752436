//! The one keymap: every key of every [`Mode`] (the workbench and each overlay), the action it
//! maps to, and the text help shows for it. The help overlay lists the workbench's rows; each
//! overlay's hint line is made of its rows' hints; the edge turns key events into actions with
//! [`action_for`]. All three read this table, so none of them can drift from the others.

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

use super::action::Action;
use super::action::CursorStep;
use super::editor::LineEdit;
use super::view::{Mode, Panel};

/// One key (with Ctrl when `ctrl`; Shift is implied by the character itself, e.g. `>`), or
/// any typed character.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KeyChord {
    /// One key.
    Key {
        /// The key.
        code: KeyCode,
        /// Whether Ctrl must be held.
        ctrl: bool,
    },
    /// Any character typed without Ctrl: the binding's [`Action::TextKey`] carries it.
    AnyChar,
    /// A named key (an arrow) with Shift held. Elsewhere Shift with a named key is that key.
    Shifted(KeyCode),
}

const fn ch(c: char) -> KeyChord {
    KeyChord::Key {
        code: KeyCode::Char(c),
        ctrl: false,
    }
}

const fn code(code: KeyCode) -> KeyChord {
    KeyChord::Key { code, ctrl: false }
}

const fn ctrl(c: char) -> KeyChord {
    KeyChord::Key {
        code: KeyCode::Char(c),
        ctrl: true,
    }
}

const fn ctrl_code(code: KeyCode) -> KeyChord {
    KeyChord::Key { code, ctrl: true }
}

/// A group of keys doing one thing in the modes it lists.
#[derive(Clone, Debug)]
pub struct Binding {
    /// The keys, the first one shown first.
    pub keys: &'static [KeyChord],
    /// What they do.
    pub action: Action,
    /// The help text.
    pub help: &'static str,
    /// Shown in the workbench's footer, with this short label: always for a global binding (no
    /// `panels`), otherwise while one of its panels has focus.
    pub footer: Option<&'static str>,
    /// The panels the keys belong to (empty: everywhere).
    pub panels: &'static [Panel],
    /// The modes the keys act in.
    pub modes: &'static [Mode],
    /// Per overlay mode, the label of the keys in that overlay's hint line (empty: the key
    /// alone).
    pub hints: &'static [(Mode, &'static str)],
}

impl Binding {
    /// True when the keys act in `mode`.
    pub fn applies(&self, mode: Mode) -> bool {
        self.modes.contains(&mode)
    }

    /// The label of the keys in `mode`'s hint line, if they are shown there.
    pub fn hint(&self, mode: Mode) -> Option<&'static str> {
        self.hints.iter().find(|(m, _)| *m == mode).map(|(_, h)| *h)
    }

    /// The action of `code` (with Ctrl when `ctrl`), if one of the keys is it.
    fn resolve(&self, code: KeyCode, ctrl: bool) -> Option<Action> {
        self.keys.iter().find_map(|k| match (*k, code) {
            (KeyChord::Key { code: c, ctrl: x }, _) if c == code && x == ctrl => {
                Some(self.action.clone())
            }
            (KeyChord::AnyChar, KeyCode::Char(typed)) if !ctrl => Some(Action::TextKey(typed)),
            _ => None,
        })
    }

    /// The action of named key `code` with Shift, if one of the keys is it.
    fn resolve_shifted(&self, code: KeyCode) -> Option<Action> {
        self.keys
            .contains(&KeyChord::Shifted(code))
            .then(|| self.action.clone())
    }

    /// The same keys in `modes` instead of the workbench alone.
    const fn modes(mut self, modes: &'static [Mode]) -> Self {
        self.modes = modes;
        self
    }

    /// The same keys, with these hint labels.
    const fn hints(mut self, hints: &'static [(Mode, &'static str)]) -> Self {
        self.hints = hints;
        self
    }
}

const ALL: &[Panel] = &[];
const PLOTS: &[Panel] = &[Panel::Errors, Panel::Fnn];
const TUNE: &[Panel] = &[Panel::Tuning];
const ARROWS: &[Panel] = &[Panel::Errors, Panel::Fnn, Panel::Tuning];
/// The panels that show one joint: their footers name the joint keys first.
const JOINT: &[Panel] = &[Panel::Surface, Panel::Rules];
/// The lists: the help, the picker, the controllers.
const LISTS: &[Mode] = &[Mode::Main, Mode::Help, Mode::Picker, Mode::Controllers];

/// A binding of the workbench (no overlay open).
const fn bind(
    keys: &'static [KeyChord],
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
        modes: &[Mode::Main],
        hints: &[],
    }
}

/// A binding of one overlay, shown in its hint line with `hint` (unless `None`).
const fn over(
    mode: &'static [Mode; 1],
    keys: &'static [KeyChord],
    action: Action,
    help: &'static str,
    hint: &'static [(Mode, &'static str)],
) -> Binding {
    Binding {
        keys,
        action,
        help,
        footer: None,
        panels: ALL,
        modes: mode,
        hints: hint,
    }
}

const MAP: &[Mode; 1] = &[Mode::Map];
const LEAVE: &[Mode; 1] = &[Mode::Leave];
const INPUT: &[Mode; 1] = &[Mode::Input];

/// The keymap, in help order; an overlay's hint line follows the same order.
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
    )
    .modes(LISTS)
    .hints(&[
        (Mode::Help, "scroll"),
        (Mode::Picker, "choose"),
        (Mode::Controllers, "choose"),
    ]),
    bind(
        &[code(KeyCode::Down), ch('j')],
        Action::Down,
        "next joint / parameter / entry",
        None,
        ALL,
    )
    .modes(LISTS)
    .hints(&[
        (Mode::Help, "scroll"),
        (Mode::Picker, "choose"),
        (Mode::Controllers, "choose"),
    ]),
    bind(
        &[code(KeyCode::Left), ch('h')],
        Action::Left,
        "tuning: −10 %; cursor: a sample back; plots (paused): back",
        Some("back"),
        ARROWS,
    ),
    bind(
        &[code(KeyCode::Right), ch('l')],
        Action::Right,
        "tuning: +10 %; cursor: a sample on; plots (paused): forward",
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
    )
    .modes(&[Mode::Main, Mode::Controllers]),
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
    )
    .modes(&[Mode::Main, Mode::Picker]),
    // A reference run to compare against, and the plots' time cursor.
    bind(
        &[ch('b')],
        Action::PinReference { preset: false },
        "reference: pin this run (dim behind, ref and Δ %)",
        None,
        ALL,
    ),
    bind(
        &[ch('B')],
        Action::PinReference { preset: true },
        "reference: pin the preset's untouched run",
        None,
        ALL,
    ),
    bind(
        &[ch('n')],
        Action::ClearReference,
        "reference: clear it",
        None,
        ALL,
    ),
    bind(
        &[ch('m')],
        Action::ToggleCursor,
        "plots: time cursor on / off, values read out",
        None,
        PLOTS,
    ),
    bind(
        &[KeyChord::Shifted(KeyCode::Left)],
        Action::CursorMove {
            by: CursorStep::Second,
            forward: false,
        },
        "cursor: a second back",
        None,
        PLOTS,
    ),
    bind(
        &[KeyChord::Shifted(KeyCode::Right)],
        Action::CursorMove {
            by: CursorStep::Second,
            forward: true,
        },
        "cursor: a second forward",
        None,
        PLOTS,
    ),
    bind(
        &[ctrl_code(KeyCode::Left)],
        Action::CursorMove {
            by: CursorStep::Step,
            forward: false,
        },
        "cursor: one step (dt) back",
        None,
        PLOTS,
    ),
    bind(
        &[ctrl_code(KeyCode::Right)],
        Action::CursorMove {
            by: CursorStep::Step,
            forward: true,
        },
        "cursor: one step (dt) forward",
        None,
        PLOTS,
    ),
    // The robustness map: arrows move (no h j k l: j and l are map keys), letters choose what
    // the cells show.
    over(
        MAP,
        &[code(KeyCode::Left)],
        Action::Left,
        "map: one cell left (a distribution: one run)",
        &[(Mode::Map, "move")],
    ),
    over(
        MAP,
        &[code(KeyCode::Up)],
        Action::Up,
        "map: one cell up (a distribution: a tenth of the runs)",
        &[(Mode::Map, "move")],
    ),
    over(
        MAP,
        &[code(KeyCode::Down)],
        Action::Down,
        "map: one cell down (a distribution: a tenth of the runs)",
        &[(Mode::Map, "move")],
    ),
    over(
        MAP,
        &[code(KeyCode::Right)],
        Action::Right,
        "map: one cell right (a distribution: one run)",
        &[(Mode::Map, "move")],
    ),
    over(
        MAP,
        &[ch('m')],
        Action::MapMeasure,
        "map: the next measure (msse, mse, msat, ts, clamped steps)",
        &[(Mode::Map, "measure")],
    ),
    over(
        MAP,
        &[ch('j')],
        Action::MapJoint,
        "map: joint 1 / joint 2",
        &[(Mode::Map, "joint")],
    ),
    over(
        MAP,
        &[ch('c')],
        Action::MapShown,
        "map: the next controller, then the CT / FF ratio",
        &[(Mode::Map, "controller")],
    ),
    over(
        MAP,
        &[ch('l')],
        Action::MapScale,
        "map: log / linear colour scale",
        &[(Mode::Map, "scale")],
    ),
    bind(
        &[code(KeyCode::Enter)],
        Action::Confirm,
        "tuning: type a value; overlays: choose",
        Some("type"),
        TUNE,
    )
    .modes(&[Mode::Main, Mode::Picker, Mode::Input, Mode::Map])
    .hints(&[
        (Mode::Picker, "open"),
        (Mode::Input, "set"),
        (Mode::Map, "open"),
    ]),
    over(
        &[Mode::Controllers],
        &[code(KeyCode::Enter), ch(' ')],
        Action::Confirm,
        "controllers: show / hide the selected one (the last one shown stays)",
        &[(Mode::Controllers, "show/hide")],
    ),
    over(
        INPUT,
        &[code(KeyCode::Backspace)],
        Action::TextBackspace,
        "input line: delete the character before the cursor",
        &[],
    ),
    over(
        INPUT,
        &[KeyChord::AnyChar],
        Action::TextKey(' '),
        "input line: type the value (at most 40 characters)",
        &[],
    ),
    over(
        INPUT,
        &[code(KeyCode::Left)],
        Action::TextEdit(LineEdit::Left),
        "input line: the cursor one character left",
        &[],
    ),
    over(
        INPUT,
        &[code(KeyCode::Right)],
        Action::TextEdit(LineEdit::Right),
        "input line: the cursor one character right",
        &[],
    ),
    over(
        INPUT,
        &[code(KeyCode::Home), ctrl('a')],
        Action::TextEdit(LineEdit::Home),
        "input line: the cursor to the start",
        &[],
    ),
    over(
        INPUT,
        &[code(KeyCode::End), ctrl('e')],
        Action::TextEdit(LineEdit::End),
        "input line: the cursor to the end",
        &[],
    ),
    over(
        INPUT,
        &[code(KeyCode::Delete)],
        Action::TextEdit(LineEdit::Delete),
        "input line: delete the character under the cursor",
        &[],
    ),
    over(
        INPUT,
        &[ctrl('u')],
        Action::TextEdit(LineEdit::Clear),
        "input line: clear it",
        &[(Mode::Input, "clear")],
    ),
    bind(
        &[ch('?')],
        Action::ToggleHelp,
        "this help",
        Some("help"),
        ALL,
    )
    .modes(&[Mode::Main, Mode::Help]),
    bind(
        &[code(KeyCode::Esc)],
        Action::Back,
        "close the overlay (or the cursor); a map cell's run: the map; else quit",
        None,
        ALL,
    )
    .modes(&[
        Mode::Main,
        Mode::Help,
        Mode::Picker,
        Mode::Controllers,
        Mode::Input,
        Mode::Map,
        Mode::Leave,
    ])
    .hints(&[
        (Mode::Help, "closes"),
        (Mode::Picker, "close"),
        (Mode::Controllers, ""),
        (Mode::Input, "cancel"),
        (Mode::Map, "close"),
    ]),
    // The unsaved-tuning dialog: answered with a letter.
    over(
        LEAVE,
        &[ch('s'), ch('S')],
        Action::SaveAndLeave,
        "unsaved tuning: save it as a preset, then go on",
        &[(Mode::Leave, "save as preset")],
    ),
    over(
        LEAVE,
        &[ch('d'), ch('D')],
        Action::DiscardAndLeave,
        "unsaved tuning: go on without saving",
        &[(Mode::Leave, "discard")],
    ),
    over(
        LEAVE,
        &[ch('c'), ch('C')],
        Action::Back,
        "unsaved tuning: stay, the tuning kept",
        &[(Mode::Leave, "cancel (Esc)")],
    ),
    bind(
        &[ch('q')],
        Action::Quit,
        "quit (asks when tuning is unsaved)",
        Some("quit"),
        ALL,
    )
    .modes(&[
        Mode::Main,
        Mode::Help,
        Mode::Picker,
        Mode::Controllers,
        Mode::Map,
    ]),
    bind(
        &[ctrl('c')],
        Action::Interrupt,
        "quit; a second Ctrl-C at once",
        None,
        ALL,
    )
    .modes(&Mode::ALL)
    .hints(&[(Mode::Leave, "quit")]),
];

/// The bindings that act in `mode`, in table order.
pub fn bindings(mode: Mode) -> impl Iterator<Item = &'static Binding> {
    KEYMAP.iter().filter(move |b| b.applies(mode))
}

/// The bindings the help overlay lists: the workbench's.
pub fn help_rows() -> impl Iterator<Item = &'static Binding> {
    bindings(Mode::Main)
}

/// True in the modes that used to take every key as typed text (the input line and the two
/// letter-answered overlays): there Ctrl-Shift-C is not Ctrl-C, and Ctrl with a named key is
/// that key, as they always were.
fn typed_as_is(mode: Mode) -> bool {
    matches!(mode, Mode::Input | Mode::Map | Mode::Leave)
}

/// The action of a key event in `mode`, if the keymap has one. Key releases are ignored;
/// Shift is part of the character (`>` rather than Shift-.).
pub fn action_for(mode: Mode, ev: &KeyEvent) -> Option<Action> {
    if ev.kind == KeyEventKind::Release {
        return None;
    }
    let ctrl = ev.modifiers.contains(KeyModifiers::CONTROL);
    let named = !matches!(ev.code, KeyCode::Char(_));
    if named
        && !ctrl
        && ev.modifiers.contains(KeyModifiers::SHIFT)
        && !typed_as_is(mode)
        && let Some(a) = bindings(mode).find_map(|b| b.resolve_shifted(ev.code))
    {
        return Some(a);
    }
    let (code, ctrl) = match ev.code {
        KeyCode::Char(c) if ctrl && !typed_as_is(mode) => {
            (KeyCode::Char(c.to_ascii_lowercase()), true)
        }
        KeyCode::Char(c) => (KeyCode::Char(c), ctrl),
        other if typed_as_is(mode) => (other, false),
        other => (other, ctrl),
    };
    bindings(mode).find_map(|b| b.resolve(code, ctrl))
}

/// How a key is written in help and footer.
pub fn key_label(k: &KeyChord) -> String {
    let (code, ctrl) = match *k {
        KeyChord::Key { code, ctrl } => (code, ctrl),
        KeyChord::Shifted(code) => return format!("Shift-{}", key_label(&self::code(code))),
        KeyChord::AnyChar => return "typing".into(),
    };
    let base = match code {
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
    if ctrl {
        format!("Ctrl-{}", base.to_uppercase())
    } else {
        base
    }
}

/// All keys of a binding, e.g. `↑ k`.
pub fn keys_label(b: &Binding) -> String {
    b.keys.iter().map(key_label).collect::<Vec<_>>().join(" ")
}

/// The first key that does `action` in `mode`, as help writes it.
pub fn key_for(mode: Mode, action: &Action) -> Option<String> {
    bindings(mode)
        .find(|b| b.action == *action)
        .map(|b| key_label(&b.keys[0]))
}

/// `mode`'s hint line: its bindings' hints in table order, each its first key and label,
/// joined by `sep`. Neighbours with the same label share it: `↑↓ choose`.
pub fn hint(mode: Mode, sep: &str) -> String {
    let mut parts: Vec<(String, &str)> = Vec::new();
    for b in bindings(mode) {
        let Some(label) = b.hint(mode) else {
            continue;
        };
        let key = key_label(&b.keys[0]);
        match parts.last_mut() {
            Some((keys, last)) if *last == label => keys.push_str(&key),
            _ => parts.push((key, label)),
        }
    }
    parts
        .into_iter()
        .map(|(k, l)| if l.is_empty() { k } else { format!("{k} {l}") })
        .collect::<Vec<_>>()
        .join(sep)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(code: KeyCode, mods: KeyModifiers) -> KeyEvent {
        KeyEvent::new(code, mods)
    }

    fn main(code: KeyCode, mods: KeyModifiers) -> Option<Action> {
        action_for(Mode::Main, &key(code, mods))
    }

    fn typed(mode: Mode, c: char) -> Option<Action> {
        action_for(mode, &key(KeyCode::Char(c), KeyModifiers::NONE))
    }

    #[test]
    fn arrows_and_vim_keys_map_alike() {
        let none = KeyModifiers::NONE;
        assert_eq!(main(KeyCode::Up, none), Some(Action::Up));
        assert_eq!(main(KeyCode::Char('k'), none), Some(Action::Up));
        assert_eq!(main(KeyCode::Down, none), Some(Action::Down));
        assert_eq!(main(KeyCode::Char('j'), none), Some(Action::Down));
    }

    #[test]
    fn shift_and_ctrl_arrows_move_the_cursor_only_where_bound() {
        let second = |forward| Action::CursorMove {
            by: CursorStep::Second,
            forward,
        };
        let step = |forward| Action::CursorMove {
            by: CursorStep::Step,
            forward,
        };
        assert_eq!(
            main(KeyCode::Left, KeyModifiers::SHIFT),
            Some(second(false))
        );
        assert_eq!(
            main(KeyCode::Right, KeyModifiers::SHIFT),
            Some(second(true))
        );
        assert_eq!(
            main(KeyCode::Left, KeyModifiers::CONTROL),
            Some(step(false))
        );
        assert_eq!(
            main(KeyCode::Right, KeyModifiers::CONTROL),
            Some(step(true))
        );
        assert_eq!(key_label(&KeyChord::Shifted(KeyCode::Left)), "Shift-←");
        assert_eq!(key_label(&ctrl_code(KeyCode::Right)), "Ctrl-→");
        // Shift with another named key is that key, as before; in the map, Shift-← is ←.
        assert_eq!(main(KeyCode::Up, KeyModifiers::SHIFT), Some(Action::Up));
        let ev = key(KeyCode::Left, KeyModifiers::SHIFT);
        assert_eq!(action_for(Mode::Map, &ev), Some(Action::Left));
        assert_eq!(action_for(Mode::Help, &ev), None);
    }

    #[test]
    fn shifted_characters_and_ctrl_c() {
        assert_eq!(
            main(KeyCode::Char('>'), KeyModifiers::SHIFT),
            Some(Action::Step { ms: 100 })
        );
        // Plain c is the controllers overlay, not quit; Ctrl-k is not Up.
        assert_eq!(
            main(KeyCode::Char('c'), KeyModifiers::NONE),
            Some(Action::OpenControllers)
        );
        assert_eq!(
            main(KeyCode::Char('c'), KeyModifiers::CONTROL),
            Some(Action::Interrupt)
        );
        assert_eq!(main(KeyCode::Char('k'), KeyModifiers::CONTROL), None);
        for mode in Mode::ALL {
            let ev = key(KeyCode::Char('c'), KeyModifiers::CONTROL);
            assert_eq!(action_for(mode, &ev), Some(Action::Interrupt), "{mode:?}");
        }
    }

    #[test]
    fn the_map_and_the_dialog_keys_are_named_actions() {
        assert_eq!(typed(Mode::Map, 'm'), Some(Action::MapMeasure));
        assert_eq!(typed(Mode::Map, 'j'), Some(Action::MapJoint));
        assert_eq!(typed(Mode::Map, 'c'), Some(Action::MapShown));
        assert_eq!(typed(Mode::Map, 'l'), Some(Action::MapScale));
        assert_eq!(typed(Mode::Map, 'q'), Some(Action::Quit));
        assert_eq!(typed(Mode::Map, 'k'), None, "the map has no vim keys");
        for (c, a) in [
            ('s', Action::SaveAndLeave),
            ('S', Action::SaveAndLeave),
            ('d', Action::DiscardAndLeave),
            ('D', Action::DiscardAndLeave),
            ('c', Action::Back),
            ('C', Action::Back),
        ] {
            assert_eq!(typed(Mode::Leave, c), Some(a), "{c}");
        }
        assert_eq!(typed(Mode::Leave, 'q'), None);
        assert_eq!(typed(Mode::Controllers, ' '), Some(Action::Confirm));
        assert_eq!(typed(Mode::Input, 'q'), Some(Action::TextKey('q')));
        assert_eq!(typed(Mode::Input, ' '), Some(Action::TextKey(' ')));
    }

    #[test]
    fn where_text_was_typed_keys_match_as_before() {
        // Ctrl-Shift-C is Ctrl-C on the workbench and in the lists, not where text is typed;
        // Ctrl with a named key is that key where text is typed, and nothing elsewhere.
        let shift_ctrl = KeyModifiers::CONTROL | KeyModifiers::SHIFT;
        let upper_c = key(KeyCode::Char('C'), shift_ctrl);
        let ctrl_enter = key(KeyCode::Enter, KeyModifiers::CONTROL);
        for mode in Mode::ALL {
            let as_is = matches!(mode, Mode::Input | Mode::Map | Mode::Leave);
            let c = action_for(mode, &upper_c);
            assert_eq!(c, (!as_is).then_some(Action::Interrupt), "{mode:?}");
            let enter = action_for(mode, &ctrl_enter);
            let want = (as_is && mode != Mode::Leave).then_some(Action::Confirm);
            assert_eq!(enter, want, "{mode:?}");
        }
        assert_eq!(
            action_for(Mode::Input, &key(KeyCode::Char('x'), KeyModifiers::CONTROL)),
            None
        );
    }

    #[test]
    fn no_key_is_bound_twice_in_a_mode() {
        for mode in Mode::ALL {
            let all: Vec<KeyChord> = bindings(mode)
                .flat_map(|b| b.keys.iter().copied())
                .collect();
            for (i, a) in all.iter().enumerate() {
                assert!(!all[i + 1..].contains(a), "{a:?} bound twice in {mode:?}");
            }
            // Typed text takes every character: no character key beside it.
            if all.contains(&KeyChord::AnyChar) {
                let chars = all.iter().filter(|k| {
                    matches!(
                        k,
                        KeyChord::Key {
                            code: KeyCode::Char(_),
                            ctrl: false
                        }
                    )
                });
                assert_eq!(chars.count(), 0, "{mode:?}");
            }
        }
    }

    #[test]
    fn every_row_acts_somewhere_and_footers_are_the_workbenchs() {
        for b in KEYMAP {
            assert!(!b.modes.is_empty() && !b.help.is_empty(), "{b:?}");
            assert!(b.footer.is_none() || b.applies(Mode::Main), "{b:?}");
            for (m, _) in b.hints {
                assert!(b.applies(*m) && *m != Mode::Main, "{b:?}");
            }
        }
    }

    #[test]
    fn the_hint_lines_read_as_before() {
        assert_eq!(hint(Mode::Help, " · "), "↑↓ scroll · Esc closes");
        assert_eq!(
            hint(Mode::Picker, " · "),
            "↑↓ choose · Enter open · Esc close"
        );
        assert_eq!(
            hint(Mode::Controllers, " · "),
            "↑↓ choose · Enter show/hide · Esc"
        );
        assert_eq!(
            hint(Mode::Input, " · "),
            "Enter set · Ctrl-U clear · Esc cancel"
        );
        assert_eq!(
            hint(Mode::Leave, " · "),
            "s save as preset · d discard · c cancel (Esc) · Ctrl-C quit"
        );
        // Shortened (issue 20) so that the whole line, Esc with it, fits 80 columns.
        assert_eq!(
            hint(Mode::Map, "  "),
            "←↑↓→ move  m measure  j joint  c controller  l scale  Enter open  Esc close"
        );
        assert!(format!(" {}", hint(Mode::Map, "  ")).chars().count() <= 80);
        assert_eq!(key_for(Mode::Help, &Action::Back).as_deref(), Some("Esc"));
        assert_eq!(
            key_for(Mode::Help, &Action::ToggleHelp).as_deref(),
            Some("?")
        );
    }

    #[test]
    fn the_help_and_the_hints_list_every_binding() {
        // The help overlay lists every workbench row with its keys and text; a row of an
        // overlay alone is in that overlay's hint line. Only typing into the input line (its
        // characters, Backspace, Delete and the cursor keys, which the text cursor shows) goes
        // without a mention.
        let help: Vec<(String, &str)> = help_rows().map(|b| (keys_label(b), b.help)).collect();
        for b in KEYMAP {
            if b.applies(Mode::Main) {
                assert!(help.contains(&(keys_label(b), b.help)), "{b:?}");
                continue;
            }
            let moves = matches!(b.action, Action::TextEdit(e) if e != LineEdit::Clear);
            if moves || matches!(b.action, Action::TextKey(_) | Action::TextBackspace) {
                continue;
            }
            for &mode in b.modes {
                let label = b.hint(mode).unwrap_or_else(|| panic!("{mode:?}: {b:?}"));
                let line = hint(mode, " · ");
                let key = key_label(&b.keys[0]);
                assert!(
                    line.contains(&key) && line.contains(label),
                    "{key} {label} missing from {mode:?}'s hint: {line}"
                );
            }
        }
        assert_eq!(
            help.len(),
            42,
            "the workbench's rows: 34, then 8 of the reference and cursor"
        );
    }
}

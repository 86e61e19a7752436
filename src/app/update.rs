//! [`update`]: the one function that changes the workbench. Results of effects and the clock
//! arrive whatever is open; a key's action goes to the function of the mode it was pressed
//! in: the workbench, or the overlay open over it (help, picker, controllers, input line,
//! sweep map, leave dialog). Each acts only on the actions its [`keymap`](super::keymap) rows
//! bind.

use super::action::CursorStep;
use super::action::{Action, Effect};
use super::editor::LineEditor;
use super::keymap;
use super::session::MAX_STEPS_PER_TICK;
use super::view::{Leave, Mode, Overlay, Panel, wrap};
use super::workbench::App;
use crate::files::journal::Event;

/// Applies one action and returns what the edge must do. The only place the workbench state
/// changes; no I/O here.
pub fn update(app: &mut App, action: Action) -> Vec<Effect> {
    // Results of effects first: they arrive whatever is open.
    match action {
        Action::ExportDone(r) => app.export_done(r),
        Action::PresetsListed(entries) => {
            app.open_picker(entries);
            Vec::new()
        }
        Action::PresetLoaded(r) => app.preset_loaded(*r),
        Action::PresetSaved(r) => app.saved_as(r),
        Action::Notice { text, error } => {
            app.say(text, error);
            Vec::new()
        }
        // The clock runs whatever is open.
        Action::Tick {
            dt_wall_s,
            max_steps,
        } => {
            app.tick(dt_wall_s, max_steps);
            Vec::new()
        }
        // While an overlay is open, keys act on the overlay only.
        key => match app.mode() {
            Mode::Main => workbench(app, key),
            Mode::Help => help(app, key),
            Mode::Picker => picker(app, key),
            Mode::Controllers => controllers(app, key),
            Mode::Input => input(app, key),
            Mode::Map => map(app, key),
            Mode::Leave => leave(app, key),
        },
    }
}

/// No overlay open: the panels, the clock, tuning, files.
fn workbench(app: &mut App, action: Action) -> Vec<Effect> {
    let tuning = app.view.focus == Panel::Tuning;
    let cursor = app.view.cursor.is_some();
    match action {
        Action::Back if cursor => {
            app.toggle_cursor();
            Vec::new()
        }
        // A run opened from a map cell: Esc goes back to the map (once; Esc there closes it).
        Action::Back if app.back_to_map() => {
            app.view.from_map = false;
            app.view.overlay = Overlay::Map;
            Vec::new()
        }
        Action::Quit | Action::Back | Action::Interrupt => app.leave_or_ask(Leave::Quit),
        Action::TogglePause | Action::Step { .. } | Action::Faster | Action::Slower => {
            clock(app, &action);
            Vec::new()
        }
        Action::Reset => {
            let out = app.record_effect(Event::Reset(true));
            app.restart();
            app.say("reset to t = 0", false);
            out
        }
        Action::OpenPicker => vec![Effect::ListPresets {
            dir: app.config.preset_dir.clone(),
        }],
        Action::ToggleCompensator => app.toggle_compensator(),
        Action::Save => app.save(),
        Action::Export => app.export(),
        Action::Up
        | Action::Down
        | Action::Left
        | Action::Right
        | Action::Nudge { .. }
        | Action::RestoreParam
        | Action::Confirm
            if tuning =>
        {
            tune(app, action)
        }
        Action::Nudge { .. } => {
            app.say("tuning: press t (or Tab to the tuning panel) first", false);
            Vec::new()
        }
        Action::PinReference { .. }
        | Action::ClearReference
        | Action::ToggleCursor
        | Action::CursorMove { .. } => compare(app, action),
        Action::Left | Action::Right if cursor => compare(app, action),
        Action::Pasted { chars } => {
            app.say(
                format!("paste ignored ({chars} characters): the workbench takes keys only"),
                false,
            );
            Vec::new()
        }
        other => {
            look(app, &other);
            Vec::new()
        }
    }
}

/// The workbench's clock keys: pause, step, speed.
fn clock(app: &mut App, action: &Action) {
    match *action {
        Action::TogglePause => {
            app.session_mut().clock_mut().toggle_pause();
            if !app.paused() {
                app.view.pan_end_s = None;
            }
        }
        Action::Step { ms } => {
            let dt = app.lab().scenario().sim.dt_s;
            let n = ((f64::from(ms) * 1e-3 / dt).round() as u64).clamp(1, MAX_STEPS_PER_TICK);
            app.session_mut().clock_mut().paused = true;
            app.advance(n);
        }
        Action::Faster => app.session_mut().clock_mut().faster(),
        Action::Slower => app.session_mut().clock_mut().slower(),
        _ => {}
    }
}

/// The workbench's keys while the tuning panel has focus.
fn tune(app: &mut App, action: Action) -> Vec<Effect> {
    match action {
        Action::Up | Action::Down => {
            let n = app.tunables().len();
            app.view.tune_sel = wrap(app.view.tune_sel.min(n - 1), n, action == Action::Up);
            Vec::new()
        }
        Action::Left | Action::Right => app.nudge(action == Action::Right, false),
        Action::Nudge { up, big } => app.nudge(up, big),
        Action::RestoreParam => app.restore_param(),
        Action::Confirm => {
            let key = app.tunable();
            let now = key.number(app.lab().scenario()).unwrap_or(0.0);
            // `{}`: the shortest text that reads back as the value (49.5, not 49.500…).
            app.view.overlay = Overlay::Input {
                key,
                editor: LineEditor::new(&format!("{now}")),
            };
            Vec::new()
        }
        _ => Vec::new(),
    }
}

/// The workbench's reference and cursor keys. Without a cursor, Shift-← and Shift-→ are ←
/// and → as they always were.
fn compare(app: &mut App, action: Action) -> Vec<Effect> {
    match action {
        Action::PinReference { preset } => app.pin(preset),
        Action::ClearReference => app.clear_reference(),
        Action::ToggleCursor => app.toggle_cursor(),
        Action::Left | Action::Right => {
            app.move_cursor(CursorStep::Sample, action == Action::Right)
        }
        Action::CursorMove { by, forward } if app.view.cursor.is_some() => {
            app.move_cursor(by, forward)
        }
        Action::CursorMove {
            by: CursorStep::Second,
            forward,
        } => {
            return workbench(app, if forward { Action::Right } else { Action::Left });
        }
        _ => {}
    }
    Vec::new()
}

/// The workbench's keys that change only what is shown.
fn look(app: &mut App, action: &Action) {
    let (running, now) = (app.running(), app.session().now_s());
    let duration_s = app.lab().scenario().sim.duration_s;
    let panels = app.panels();
    let view = &mut app.view;
    match *action {
        Action::OpenControllers => view.overlay = Overlay::Controllers { cursor: 0 },
        Action::ToggleHelp => view.overlay = Overlay::Help { scroll: 0 },
        Action::FocusNext | Action::FocusPrev => {
            view.cycle_focus(&panels, *action == Action::FocusNext);
        }
        Action::FocusTuning => view.focus = Panel::Tuning,
        Action::Joint(j) => view.joint = j.min(1),
        Action::Up | Action::Down => view.joint = usize::from(*action == Action::Down),
        Action::Left | Action::Right if running => {
            view.say("←/→ scroll back through the run when paused (Space)", false);
        }
        Action::Left | Action::Right => view.pan(*action == Action::Right, now),
        Action::ZoomIn | Action::ZoomOut => view.zoom(*action == Action::ZoomIn, duration_s),
        Action::CycleErrorView => view.error_view = view.error_view.next(),
        Action::ToggleFnnRange => view.fnn_full_range = !view.fnn_full_range,
        Action::ToggleInput => view.fnn_input = 1 - view.fnn_input.min(1),
        Action::ZoomPanel => view.zoomed = !view.zoomed,
        Action::OpenMap => {
            if view.sweep.is_some() {
                view.overlay = Overlay::Map;
            } else {
                view.say("no sweep to map: armlab tui --sweep FILE.csv", false);
            }
        }
        _ => {}
    }
}

/// The help overlay: scrolls, closes.
fn help(app: &mut App, action: Action) -> Vec<Effect> {
    let Overlay::Help { scroll } = &mut app.view.overlay else {
        return Vec::new();
    };
    match action {
        Action::ToggleHelp | Action::Back | Action::Quit => app.view.overlay = Overlay::None,
        Action::Up => *scroll = scroll.saturating_sub(1),
        Action::Down => *scroll = (*scroll + 1).min(keymap::help_rows().count() - 1),
        Action::Interrupt => return app.leave_or_ask(Leave::Quit),
        _ => {}
    }
    Vec::new()
}

/// The preset picker: chooses, opens, closes.
fn picker(app: &mut App, action: Action) -> Vec<Effect> {
    let Overlay::Picker { entries, cursor } = &mut app.view.overlay else {
        return Vec::new();
    };
    match action {
        Action::Back | Action::OpenPicker | Action::Quit => app.view.overlay = Overlay::None,
        Action::Up | Action::Down => *cursor = wrap(*cursor, entries.len(), action == Action::Up),
        Action::Confirm => return app.confirm_picker(),
        Action::Interrupt => return app.leave_or_ask(Leave::Quit),
        _ => {}
    }
    Vec::new()
}

/// The controllers overlay: chooses, shows or hides, closes.
fn controllers(app: &mut App, action: Action) -> Vec<Effect> {
    let n_kinds = app.lab().kinds().count();
    let Overlay::Controllers { cursor } = &mut app.view.overlay else {
        return Vec::new();
    };
    match action {
        Action::Back | Action::OpenControllers | Action::Quit => app.view.overlay = Overlay::None,
        Action::Up | Action::Down => *cursor = wrap(*cursor, n_kinds, action == Action::Up),
        Action::Confirm => {
            let c = *cursor;
            app.toggle_shown(c);
        }
        Action::Interrupt => return app.leave_or_ask(Leave::Quit),
        _ => {}
    }
    Vec::new()
}

/// The input line: typing, setting the value, cancelling.
fn input(app: &mut App, action: Action) -> Vec<Effect> {
    let Overlay::Input { editor, .. } = &mut app.view.overlay else {
        return Vec::new();
    };
    match action {
        Action::TextKey(c) => editor.type_char(c),
        Action::TextBackspace => editor.backspace(),
        Action::TextEdit(e) => editor.edit(e),
        Action::Confirm => return app.confirm_input(),
        Action::Back => {
            app.view.overlay = Overlay::None;
            app.say("input cancelled", false);
        }
        Action::Interrupt => {
            app.view.overlay = Overlay::None;
            return app.leave_or_ask(Leave::Quit);
        }
        _ => {}
    }
    Vec::new()
}

/// The sweep's robustness map: moves, chooses what the cells show, opens a point, closes.
fn map(app: &mut App, action: Action) -> Vec<Effect> {
    let Some(sw) = app.view.sweep.as_deref_mut() else {
        app.view.overlay = Overlay::None;
        return Vec::new();
    };
    let (table, state) = (&sw.0, &mut sw.1);
    match action {
        Action::Up => state.move_by(table, 0, 1),
        Action::Down => state.move_by(table, 0, -1),
        Action::Left => state.move_by(table, -1, 0),
        Action::Right => state.move_by(table, 1, 0),
        Action::MapMeasure => state.next_measure(),
        Action::MapJoint => state.toggle_joint(),
        Action::MapShown => state.next_shown(table),
        Action::MapScale => state.toggle_log(),
        Action::Confirm => {
            if let Some(p) = state.enter(table) {
                app.view.overlay = Overlay::None;
                return app.leave_or_ask(Leave::OpenPoint {
                    preset: p.preset,
                    set: p.set,
                });
            }
        }
        Action::Back | Action::Quit => {
            // Closed once: Esc in the run under it quits again.
            app.view.from_map = false;
            app.view.overlay = Overlay::None;
        }
        Action::Interrupt => return app.leave_or_ask(Leave::Quit),
        _ => {}
    }
    Vec::new()
}

/// The unsaved-tuning dialog: save, discard or cancel; a second Ctrl-C quits at once.
fn leave(app: &mut App, action: Action) -> Vec<Effect> {
    let Overlay::Leave { then } = &app.view.overlay else {
        return Vec::new();
    };
    let then = then.clone();
    match action {
        Action::SaveAndLeave => app.save_and_leave(then),
        Action::DiscardAndLeave => app.leave(then),
        // A second Ctrl-C quits at once.
        Action::Interrupt => app.leave(Leave::Quit),
        Action::Back => {
            app.view.overlay = Overlay::None;
            app.say("cancelled: still here, tuning kept", false);
            Vec::new()
        }
        _ => Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    //! Help cannot drift: no mode reacts to an action its keymap rows do not bind.

    use std::path::PathBuf;

    use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

    use super::*;
    use crate::app::Config;
    use crate::app::keymap::{KEYMAP, KeyChord, action_for, bindings};
    use crate::sim::{ByController, ControllerKind};
    use crate::sweep::rows::{Row, RowOutcome as Outcome, RowStatus as Status, csv_writer};
    use crate::sweep::table::SweepTable;
    use crate::sweep::{Plan, SpecArgs, SweepMeta as Meta};

    const CASE: &str = include_str!("../../tests/tui_fixture/case1-m2-3.toml");

    /// Every controller (so the controllers overlay can hide one), recording (so a journal line
    /// shows a reaction too).
    fn app() -> App {
        let mut scn = crate::preset::parse(CASE).expect("the fixture parses");
        scn.lab.controllers = ControllerKind::ALL.to_vec();
        let config = Config {
            export_dir: PathBuf::from("exports-never-written"),
            preset_dir: Some(PathBuf::from("presets-never-read")),
            version: "test",
            recording: true,
        };
        App::new(scn, "case1-m2-3", "case1-m2-3", config)
    }

    /// A 3 × 2 grid sweep, its values made up.
    fn sweep() -> SweepTable {
        let vary = [
            "plant.m2=2:4:3".to_string(),
            "disturbance.b=0,100".to_string(),
        ];
        let plan = Plan::load(&SpecArgs {
            preset: "case1-m2-3",
            vary: &vary,
            ..SpecArgs::default()
        })
        .expect("a valid sweep");
        let columns = plan.columns();
        let mut w = csv_writer(Vec::new());
        w.write_record(columns.header()).unwrap();
        for i in 0..plan.total() {
            let p = plan.point(i);
            let m = 1e-3 * (i + 1) as f64;
            let outcome = Outcome {
                msse: [Some(m), Some(m)],
                mse: [Some(m * m), Some(m * m)],
                msat: [Some(1.0), Some(1.0)],
                ts: [Some(1.0), Some(1.0)],
                clamped: [0, 0],
                tv: [Some(0.5), Some(0.5)],
                status: Status::Ok,
            };
            let mut results = ByController::new();
            results.insert(ControllerKind::FuzzyFnn, outcome.clone());
            results.insert(ControllerKind::ComputedTorque, outcome);
            let row = Row {
                index: i,
                seed: p.seed,
                values: p.values,
                results,
            };
            w.write_record(columns.fields(&row)).unwrap();
        }
        let csv = w.into_inner().unwrap();
        let mut meta = Meta::new(&plan, None, "2026-01-01T00:00:00Z".into());
        meta.rows = plan.total();
        SweepTable::from_reader("grid.csv", meta, &csv[..]).expect("the table reads back")
    }

    /// The workbench in each mode, in the states where most keys do something: running, and
    /// paused a few steps in with each panel focused; each overlay open.
    fn setups() -> Vec<(String, Box<dyn Fn() -> App>)> {
        let mut out: Vec<(String, Box<dyn Fn() -> App>)> = vec![("running".into(), Box::new(app))];
        for p in Panel::ALL {
            out.push((
                format!("paused on {p:?}"),
                Box::new(move || {
                    let mut a = app();
                    update(&mut a, Action::Step { ms: 20 });
                    a.view.focus = p;
                    a
                }),
            ));
        }
        let open = |actions: Vec<Action>| {
            move || {
                let mut a = app();
                update(&mut a, Action::Step { ms: 20 });
                for x in &actions {
                    update(&mut a, x.clone());
                }
                a
            }
        };
        let entries = crate::preset::list(None);
        let tuned = vec![Action::FocusTuning, Action::Right, Action::Quit];
        out.push(("help".into(), Box::new(open(vec![Action::ToggleHelp]))));
        out.push((
            "picker".into(),
            Box::new(open(vec![Action::PresetsListed(entries)])),
        ));
        out.push((
            "controllers".into(),
            Box::new(open(vec![Action::OpenControllers])),
        ));
        let input = vec![Action::FocusTuning, Action::Confirm];
        out.push(("input".into(), Box::new(open(input))));
        out.push(("leave".into(), Box::new(open(tuned))));
        out.push((
            "map".into(),
            Box::new(move || {
                let mut a = open(vec![])();
                a.set_sweep(sweep());
                a
            }),
        ));
        out
    }

    /// Every action a key can produce in any mode, every character typed, and every action of
    /// the table.
    fn candidates() -> Vec<Action> {
        let mut codes: Vec<KeyCode> = (' '..='~').chain(['é', 'ß']).map(KeyCode::Char).collect();
        codes.extend([
            KeyCode::Esc,
            KeyCode::Tab,
            KeyCode::BackTab,
            KeyCode::Enter,
            KeyCode::Backspace,
            KeyCode::Up,
            KeyCode::Down,
            KeyCode::Left,
            KeyCode::Right,
            KeyCode::Home,
            KeyCode::End,
            KeyCode::PageUp,
            KeyCode::PageDown,
            KeyCode::Delete,
            KeyCode::Insert,
            KeyCode::F(1),
        ]);
        let mods = [
            KeyModifiers::NONE,
            KeyModifiers::SHIFT,
            KeyModifiers::CONTROL,
            KeyModifiers::ALT,
            KeyModifiers::CONTROL | KeyModifiers::SHIFT,
        ];
        let mut out: Vec<Action> = KEYMAP.iter().map(|b| b.action.clone()).collect();
        out.push(Action::TextBackspace);
        for &c in &codes {
            if let KeyCode::Char(ch) = c {
                out.push(Action::TextKey(ch));
            }
            for m in mods {
                let ev = KeyEvent::new(c, m);
                out.extend(Mode::ALL.iter().filter_map(|&mode| action_for(mode, &ev)));
            }
        }
        let mut unique: Vec<Action> = Vec::new();
        for a in out {
            if !unique.contains(&a) {
                unique.push(a);
            }
        }
        unique
    }

    /// True when a row of `mode` produces `action`.
    fn bound(mode: Mode, action: &Action) -> bool {
        bindings(mode).any(|b| {
            b.action == *action
                || matches!(action, Action::TextKey(_)) && b.keys.contains(&KeyChord::AnyChar)
        })
    }

    #[test]
    fn no_mode_reacts_to_a_key_its_keymap_rows_do_not_list() {
        let candidates = candidates();
        for (name, setup) in setups() {
            let mode = setup().mode();
            let mut reacted = 0;
            for action in &candidates {
                let mut a = setup();
                let before = format!("{a:?}");
                let effects = update(&mut a, action.clone());
                if effects.is_empty() && format!("{a:?}") == before {
                    continue;
                }
                reacted += 1;
                assert!(
                    bound(mode, action),
                    "{name} ({mode:?}) reacts to {action:?}, which none of its keymap rows binds"
                );
            }
            // The state is seen to change: every mode reacts to its own keys.
            assert!(
                reacted >= 3,
                "{name} ({mode:?}) reacted to {reacted} actions only"
            );
        }
    }

    #[test]
    fn every_key_of_a_mode_reaches_that_mode() {
        // The edge's keys, through the keymap: a key the keymap gives `mode` comes back as an
        // action `mode`'s rows bind (and nothing else acts there).
        for (name, setup) in setups() {
            let mode = setup().mode();
            for b in bindings(mode) {
                for k in b.keys {
                    let KeyChord::Key { code, ctrl } = *k else {
                        continue;
                    };
                    let mods = if ctrl {
                        KeyModifiers::CONTROL
                    } else {
                        KeyModifiers::NONE
                    };
                    let got = action_for(mode, &KeyEvent::new(code, mods));
                    assert!(
                        got.as_ref().is_some_and(|a| bound(mode, a)),
                        "{name}: {k:?} gives {got:?}"
                    );
                }
            }
        }
    }
}

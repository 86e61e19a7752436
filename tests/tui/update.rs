//! The workbench's one update function: each action's effect on the state.

use armlab::app::keymap::action_for;
use armlab::app::{Action, App, Config, DEFAULT_SPEED, Overlay, Panel, SPEEDS};
use armlab::schema::Key;
use armlab::sim::ControllerKind::{ComputedTorque as CT, FuzzyFnn as FF};
use armlab::sim::controller::computed_torque::ComputedTorque;
use armlab::sim::controller::fuzzy_fnn::FuzzyFnn;
use ratatui::crossterm::event::{KeyCode, KeyEvent};

/// Applies an action and carries out the effects it returns, as the workbench's loop does
/// (blocking here: the loop runs exports on a worker thread).
fn update(app: &mut App, action: Action) {
    armlab::tui::update_and_perform(app, action);
}

fn key(path: &str) -> Key {
    Key::parse(path).unwrap()
}

const CASE: &str = include_str!("../tui_fixture/case1-m2-3.toml");

fn app_in(export_dir: &std::path::Path) -> App {
    let scn = armlab::preset::parse(CASE).expect("fixture parses");
    let config = Config {
        export_dir: export_dir.to_path_buf(),
        preset_dir: None,
        version: "test",
        recording: false,
    };
    App::new(scn, "case1-m2-3", "case1-m2-3", config)
}

fn app() -> App {
    app_in(&std::env::temp_dir().join("armlab-tui-update-unused"))
}

fn tick(app: &mut App, dt: f64) {
    update(
        app,
        Action::Tick {
            dt_wall_s: dt,
            max_steps: u64::MAX,
        },
    );
}

#[test]
fn starts_running_at_one_times_real_time() {
    let a = app();
    assert!(a.running() && !a.paused() && !a.quit);
    assert_eq!(a.speed(), Some(1.0));
    assert_eq!(a.speed_idx(), DEFAULT_SPEED);
    assert_eq!(a.lab().steps_taken(), 0);
    assert_eq!(a.view.focus, Panel::Errors);
    assert_eq!(a.view.overlay, Overlay::None);
}

#[test]
fn ticks_advance_simulated_time_by_wall_time_times_speed() {
    let mut a = app();
    tick(&mut a, 0.5);
    assert_eq!(a.lab().steps_taken(), 500);
    update(&mut a, Action::Slower);
    update(&mut a, Action::Slower);
    update(&mut a, Action::Slower);
    assert_eq!(a.speed(), Some(0.1));
    tick(&mut a, 1.0);
    assert_eq!(a.lab().steps_taken(), 600);
    // Fractions of a step carry over from tick to tick.
    for _ in 0..20 {
        tick(&mut a, 0.001);
    }
    assert_eq!(a.lab().steps_taken(), 602);
    // The step budget caps a tick; the backlog is dropped, not piled up.
    update(
        &mut a,
        Action::Tick {
            dt_wall_s: 10.0,
            max_steps: 7,
        },
    );
    assert_eq!(a.lab().steps_taken(), 609);
    assert!(!a.history().is_empty());
}

#[test]
fn max_speed_takes_the_whole_budget_each_tick() {
    let mut a = app();
    for _ in 0..20 {
        update(&mut a, Action::Faster);
    }
    assert_eq!(a.speed_idx(), SPEEDS.len());
    assert_eq!(a.speed(), None);
    update(
        &mut a,
        Action::Tick {
            dt_wall_s: 0.01,
            max_steps: 1234,
        },
    );
    assert_eq!(a.lab().steps_taken(), 1234);
    assert!(a.achieved_speed() > 100.0);
    for _ in 0..20 {
        update(&mut a, Action::Slower);
    }
    assert_eq!(a.speed_idx(), 0);
}

#[test]
fn pause_stops_the_clock_and_resumes() {
    let mut a = app();
    update(&mut a, Action::TogglePause);
    assert!(a.paused() && !a.running());
    tick(&mut a, 1.0);
    assert_eq!(a.lab().steps_taken(), 0);
    update(&mut a, Action::TogglePause);
    tick(&mut a, 0.01);
    assert_eq!(a.lab().steps_taken(), 10);
}

#[test]
fn single_steps_pause_and_step_exactly() {
    let mut a = app();
    update(&mut a, Action::Step { ms: 1 });
    assert!(a.paused());
    assert_eq!(a.lab().steps_taken(), 1);
    update(&mut a, Action::Step { ms: 100 });
    assert_eq!(a.lab().steps_taken(), 101);
    assert!((a.lab().time_s() - 0.101).abs() < 1e-12);
}

#[test]
fn runs_to_the_end_and_stops() {
    let mut a = app();
    update(&mut a, Action::Faster);
    for _ in 0..10 {
        tick(&mut a, 10.0);
    }
    assert!(a.lab().finished() && !a.running());
    assert_eq!(a.lab().steps_taken(), a.lab().total_steps());
    assert_eq!(a.log().len() as u64, a.lab().total_steps());
    // On m2 = 3 the measures of a whole run are those of the headless replay.
    let mut lab = armlab::sim::Lab::new(armlab::preset::parse(CASE).unwrap());
    lab.run_to_end(|_| {});
    for &k in armlab::sim::ControllerKind::ALL {
        assert_eq!(a.lab().measures(k), lab.measures(k));
    }
    // Four full trajectory periods in 30 s; fuzzy + FNN learns: its last period beats its first.
    assert_eq!(a.periods().count, 4);
    let first = a.periods().done.iter().next().unwrap();
    let last = a.periods().done.last().unwrap();
    assert!(last.get(FF).unwrap()[0] < first.get(FF).unwrap()[0]);
    // And it tracks better than computed torque in steady state.
    assert!(last.get(FF).unwrap()[0] < last.get(CT).unwrap()[0]);
}

#[test]
fn reset_goes_back_to_zero_and_keeps_tuning() {
    let mut a = app();
    update(&mut a, Action::FocusTuning);
    update(
        &mut a,
        Action::Nudge {
            up: true,
            big: true,
        },
    );
    let ge = key("fuzzy.ge").number(a.lab().scenario()).unwrap();
    tick(&mut a, 0.3);
    update(&mut a, Action::Reset);
    assert_eq!(a.lab().steps_taken(), 0);
    assert!(a.history().is_empty() && a.log().is_empty());
    assert_eq!(key("fuzzy.ge").number(a.lab().scenario()).unwrap(), ge);
    assert!(a.tuned());
}

#[test]
fn focus_cycles_through_every_panel() {
    let mut a = app();
    for p in Panel::ALL.iter().skip(1) {
        update(&mut a, Action::FocusNext);
        assert_eq!(a.view.focus, *p);
    }
    update(&mut a, Action::FocusNext);
    assert_eq!(a.view.focus, Panel::Errors);
    update(&mut a, Action::FocusPrev);
    assert_eq!(a.view.focus, Panel::Arm);
    update(&mut a, Action::FocusNext);
    update(&mut a, Action::FocusTuning);
    assert_eq!(a.view.focus, Panel::Tuning);
}

#[test]
fn joints_by_number_and_by_up_down_outside_tuning() {
    let mut a = app();
    update(&mut a, Action::Joint(1));
    assert_eq!(a.view.joint, 1);
    update(&mut a, Action::Up);
    assert_eq!(a.view.joint, 0);
    update(&mut a, Action::Down);
    assert_eq!(a.view.joint, 1);
    update(&mut a, Action::Joint(7));
    assert_eq!(a.view.joint, 1);
    update(&mut a, Action::ToggleInput);
    assert_eq!(a.view.fnn_input, 1);
    update(&mut a, Action::ToggleInput);
    assert_eq!(a.view.fnn_input, 0);
}

#[test]
fn tuning_selects_nudges_and_restores() {
    let mut a = app();
    // Outside the tuning panel a nudge changes nothing.
    update(
        &mut a,
        Action::Nudge {
            up: true,
            big: false,
        },
    );
    assert!(!a.tuned());
    update(&mut a, Action::FocusTuning);
    // Up from the first wraps to the last offered key; Down wraps back.
    update(&mut a, Action::Up);
    assert_eq!(a.tunable(), *a.tunables().last().unwrap());
    update(&mut a, Action::Down);
    assert_eq!(a.tunable(), a.tunables()[0]);
    select(&mut a, "fuzzy.gu");
    let gu = a.preset().ctl.fuzzy.gu;
    update(
        &mut a,
        Action::Nudge {
            up: true,
            big: false,
        },
    );
    // 300 × 1.1 is 330 exactly: a nudge keeps four significant digits, not 330.00000000000006.
    assert_eq!(gu, 300.0);
    assert_eq!(a.lab().scenario().ctl.fuzzy.gu, 330.0);
    // The controller sees it at once.
    assert_eq!(
        a.lab().controller::<FuzzyFnn>(FF).unwrap().fuzzy().gu,
        330.0
    );
    assert!(a.tuned());
    assert!(a.view.status.as_ref().unwrap().text.contains("fuzzy.gu"));
    update(
        &mut a,
        Action::Nudge {
            up: false,
            big: true,
        },
    );
    assert!((a.lab().scenario().ctl.fuzzy.gu - gu * 0.55).abs() < 1e-9);
    update(&mut a, Action::RestoreParam);
    assert_eq!(a.lab().scenario().ctl.fuzzy.gu, gu);
    assert!(!a.tuned());
    // b starts at 0: up gives a first step, down goes back to 0.
    select(&mut a, "disturbance.b");
    update(
        &mut a,
        Action::Nudge {
            up: true,
            big: false,
        },
    );
    assert_eq!(a.lab().scenario().disturbance.b, 10.0);
    for _ in 0..30 {
        update(
            &mut a,
            Action::Nudge {
                up: false,
                big: false,
            },
        );
    }
    assert_eq!(a.lab().scenario().disturbance.b, 0.0);
    // The preset itself is never touched.
    assert_eq!(a.preset().ctl.fuzzy.gu, gu);
}

#[test]
fn help_opens_and_esc_closes_it_before_quitting() {
    let mut a = app();
    update(&mut a, Action::ToggleHelp);
    assert_eq!(a.view.overlay, Overlay::Help { scroll: 0 });
    update(&mut a, Action::Back);
    assert_eq!(a.view.overlay, Overlay::None);
    assert!(!a.quit);
    update(&mut a, Action::ToggleHelp);
    update(&mut a, Action::ToggleHelp);
    assert_eq!(a.view.overlay, Overlay::None);
    update(&mut a, Action::Back);
    assert!(a.quit);
    let mut b = app();
    update(&mut b, Action::Quit);
    assert!(b.quit);
}

#[test]
fn picker_lists_builtins_moves_and_opens() {
    let mut a = app();
    update(&mut a, Action::OpenPicker);
    let Overlay::Picker { entries, cursor } = &a.view.overlay else {
        panic!("picker not open");
    };
    assert_eq!(entries.len(), armlab::preset::BUILTIN.len());
    assert_eq!(*cursor, 0, "the open preset is selected first");
    // Up wraps to the end, Down wraps back.
    update(&mut a, Action::Up);
    update(&mut a, Action::Down);
    update(&mut a, Action::Down);
    update(&mut a, Action::Down);
    update(&mut a, Action::Down);
    let Overlay::Picker { entries, cursor } = &a.view.overlay else {
        panic!("picker closed");
    };
    assert_eq!(entries[*cursor].label, "case1-m2-7 (built-in)");
    // The clock runs on behind the picker; opening a preset starts it at t = 0.
    tick(&mut a, 0.1);
    update(&mut a, Action::Confirm);
    assert_eq!(a.view.overlay, Overlay::None);
    assert_eq!(a.stem(), "case1-m2-7");
    assert_eq!(a.lab().steps_taken(), 0);
    assert_eq!(a.lab().scenario().plant.m2, 7.0);
    // Esc closes it without loading.
    update(&mut a, Action::OpenPicker);
    update(&mut a, Action::Down);
    update(&mut a, Action::Back);
    assert_eq!(a.view.overlay, Overlay::None);
    assert_eq!(a.stem(), "case1-m2-7");
    assert!(!a.quit);
}

#[test]
fn picker_lists_preset_files_of_the_folder() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("mine.toml"), CASE).unwrap();
    std::fs::write(dir.path().join("notes.txt"), "x").unwrap();
    std::fs::write(dir.path().join("broken.toml"), "name = 3").unwrap();
    let mut a = app();
    a.config.preset_dir = Some(dir.path().to_path_buf());
    update(&mut a, Action::OpenPicker);
    let Overlay::Picker { entries, .. } = &a.view.overlay else {
        panic!("picker not open");
    };
    assert_eq!(entries.len(), armlab::preset::BUILTIN.len() + 2);
    assert!(entries[0].label.ends_with("broken.toml"));
    // The open preset (a built-in) is selected first; above it are the two files.
    update(&mut a, Action::Up);
    update(&mut a, Action::Up);
    // Opening a broken file reports it and keeps the current run.
    update(&mut a, Action::Confirm);
    let st = a.view.status.clone().unwrap();
    assert!(st.error && st.text.contains("broken.toml"), "{}", st.text);
    assert_eq!(a.stem(), "case1-m2-3");
    update(&mut a, Action::OpenPicker);
    update(&mut a, Action::Up);
    update(&mut a, Action::Confirm);
    assert_eq!(a.stem(), "mine");
}

#[test]
fn export_writes_the_run_so_far_and_never_overwrites() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("exports");
    let mut a = app_in(&out);
    update(&mut a, Action::Export);
    assert!(
        a.view.status.as_ref().unwrap().error,
        "nothing to export yet"
    );
    update(&mut a, Action::Step { ms: 100 });
    update(&mut a, Action::Export);
    let st = a.view.status.clone().unwrap();
    assert!(!st.error, "{}", st.text);
    let ff = out.join("case1-m2-3-fuzzy_fnn.csv");
    let text = std::fs::read_to_string(&ff).unwrap();
    assert_eq!(text.lines().count(), 101);
    assert!(text.starts_with("t_s,q1_rad"));
    assert!(out.join("case1-m2-3-computed_torque.csv").is_file());
    assert!(out.join("case1-m2-3.meta.json").is_file());
    // Again: a new name, the first files untouched.
    update(&mut a, Action::Step { ms: 1 });
    update(&mut a, Action::Export);
    assert!(!a.view.status.as_ref().unwrap().error);
    assert_eq!(std::fs::read_to_string(&ff).unwrap(), text);
    let second = std::fs::read_to_string(out.join("case1-m2-3-2-fuzzy_fnn.csv")).unwrap();
    assert_eq!(second.lines().count(), 102);
    // Tuned runs say so in the name.
    update(&mut a, Action::FocusTuning);
    update(
        &mut a,
        Action::Nudge {
            up: true,
            big: false,
        },
    );
    update(&mut a, Action::Export);
    assert!(out.join("case1-m2-3-tuned-fuzzy_fnn.csv").is_file());
}

#[test]
fn export_failure_is_reported_not_fatal() {
    let dir = tempfile::tempdir().unwrap();
    let blocker = dir.path().join("file");
    std::fs::write(&blocker, "x").unwrap();
    let mut a = app_in(&blocker.join("exports"));
    update(&mut a, Action::Step { ms: 10 });
    update(&mut a, Action::Export);
    let st = a.view.status.clone().unwrap();
    assert!(
        st.error && st.text.starts_with("export failed"),
        "{}",
        st.text
    );
    assert!(!a.quit);
}

fn nudge(app: &mut App, up: bool, big: bool) {
    update(app, Action::Nudge { up, big });
}

fn select(app: &mut App, path: &str) {
    update(app, Action::FocusTuning);
    for _ in 0..=app.tunables().len() {
        if app.tunable().path() == path {
            return;
        }
        update(app, Action::Down);
    }
    panic!("{path} is not offered");
}

#[test]
fn doubling_or_halving_forever_never_leaves_the_valid_finite_range() {
    for p in app().tunables() {
        for up in [true, false] {
            let mut a = app();
            select(&mut a, &p.path());
            for _ in 0..2000 {
                let before = p.number(a.lab().scenario()).unwrap();
                nudge(&mut a, up, true);
                let v = p.number(a.lab().scenario()).unwrap();
                assert!(v.is_finite(), "{} {up}: {v}", p.path());
                assert!(v.abs() <= armlab::app::TUNE_CEILING, "{}: {v}", p.path());
                assert!(
                    v == 0.0 || v.abs() >= armlab::app::TUNE_FLOOR.min(before.abs()),
                    "{}: {v}",
                    p.path()
                );
                let problems = armlab::preset::validate(a.lab().scenario());
                assert!(problems.is_empty(), "{} = {v}: {problems:?}", p.path());
            }
        }
    }
    // fuzzy.ge doubled to the ceiling: the run goes on, finite.
    let mut a = app();
    select(&mut a, "fuzzy.ge");
    for _ in 0..100 {
        nudge(&mut a, true, true);
    }
    assert!(a.lab().scenario().ctl.fuzzy.ge > 1e11);
    update(&mut a, Action::Step { ms: 200 });
    assert_eq!(a.lab().steps_taken(), 200);
    assert!(
        a.history()
            .last()
            .unwrap()
            .ctl
            .get(FF)
            .unwrap()
            .e
            .iter()
            .all(|e| e.is_finite())
    );
}

#[test]
fn a_refused_nudge_keeps_the_value_and_says_why() {
    let mut a = app();
    select(&mut a, "computed_torque.kp[1]");
    for _ in 0..200 {
        nudge(&mut a, false, true);
    }
    let floor = a.lab().scenario().ctl.computed_torque.kp[0];
    assert!((armlab::app::TUNE_FLOOR..2.0 * armlab::app::TUNE_FLOOR).contains(&floor));
    a.view.status = None;
    nudge(&mut a, false, true);
    assert_eq!(a.lab().scenario().ctl.computed_torque.kp[0], floor);
    assert_eq!(
        a.lab().controller::<ComputedTorque>(CT).unwrap().kp()[0],
        floor
    );
    let st = a.view.status.clone().expect("a status");
    assert!(st.error, "{}", st.text);
    assert!(
        st.text.starts_with("computed_torque.kp[1] refused") && st.text.contains("below"),
        "{}",
        st.text
    );
    // Upwards it still moves; at the ceiling it stops the same way.
    nudge(&mut a, true, true);
    assert_eq!(a.lab().scenario().ctl.computed_torque.kp[0], 2.0 * floor);
    assert!(!a.view.status.as_ref().unwrap().error);
    select(&mut a, "plant.m2");
    for _ in 0..200 {
        nudge(&mut a, true, true);
    }
    let top = a.lab().scenario().plant.m2;
    nudge(&mut a, true, true);
    assert_eq!(a.lab().scenario().plant.m2, top);
    let st = a.view.status.clone().unwrap();
    assert!(st.error && st.text.contains("above"), "{}", st.text);
    // u still restores the preset's value.
    update(&mut a, Action::RestoreParam);
    assert_eq!(a.lab().scenario().plant.m2, a.preset().plant.m2);
}

#[test]
fn the_tuned_mark_sticks_while_the_run_used_tuned_values() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = app_in(dir.path());
    select(&mut a, "fuzzy.gu");
    // Tuned and restored before any step ran: nothing ran tuned.
    nudge(&mut a, true, false);
    assert!(a.tuned());
    update(&mut a, Action::RestoreParam);
    assert!(!a.tuned());
    // Tuned, run, restored: the steps ran tuned, so the mark and the export name stay.
    nudge(&mut a, true, false);
    update(&mut a, Action::Step { ms: 10 });
    update(&mut a, Action::RestoreParam);
    assert!(!a.values_tuned());
    assert!(a.tuned());
    update(&mut a, Action::Export);
    assert!(dir.path().join("case1-m2-3-tuned-fuzzy_fnn.csv").is_file());
    // A reset with the preset's values clears it.
    update(&mut a, Action::Reset);
    assert!(!a.tuned());
    update(&mut a, Action::Step { ms: 10 });
    update(&mut a, Action::Export);
    assert!(dir.path().join("case1-m2-3-fuzzy_fnn.csv").is_file());
    // A reset with values still tuned keeps it.
    nudge(&mut a, false, false);
    update(&mut a, Action::Reset);
    assert!(a.tuned());
    // Opening a preset asks first (the tuning is not saved), then starts clean.
    update(&mut a, Action::OpenPicker);
    update(&mut a, Action::Confirm);
    assert!(matches!(a.view.overlay, Overlay::Leave { .. }));
    update(&mut a, Action::DiscardAndLeave);
    assert!(!a.tuned());
}

#[test]
fn pasted_text_is_ignored_not_run_as_keys() {
    let mut a = app();
    update(&mut a, Action::Pasted { chars: 12 });
    assert!(!a.quit && a.running());
    assert_eq!(a.lab().steps_taken(), 0);
    let st = a.view.status.clone().unwrap();
    assert!(st.text.starts_with("paste ignored"), "{}", st.text);
}

#[test]
fn export_is_an_effect_carried_out_by_the_edge() {
    use armlab::app::{Effect, update as pure};
    let mut a = app();
    pure(&mut a, Action::Step { ms: 50 });
    let effects = pure(&mut a, Action::Export);
    let [Effect::Export(job)] = effects.as_slice() else {
        panic!("expected one export effect, got {effects:?}");
    };
    assert_eq!(job.log.len(), 50);
    assert_eq!(job.stem, "case1-m2-3");
    assert!(a.exporting().is_some());
    // The run goes on while the file is written; a second e is refused, not queued.
    pure(&mut a, Action::Step { ms: 10 });
    assert_eq!(job.log.len(), 50, "the job holds a snapshot");
    assert!(pure(&mut a, Action::Export).is_empty());
    assert!(
        a.view
            .status
            .as_ref()
            .unwrap()
            .text
            .contains("still being written")
    );
    pure(
        &mut a,
        Action::ExportDone(Ok(vec![std::path::PathBuf::from(
            "x/case1-m2-3-fuzzy_fnn.csv",
        )])),
    );
    assert!(a.exporting().is_none());
    let st = a.view.status.clone().unwrap();
    assert!(
        !st.error && st.text.starts_with("exported 50 steps"),
        "{}",
        st.text
    );
    pure(&mut a, Action::Export);
    pure(&mut a, Action::ExportDone(Err("disk full".into())));
    let st = a.view.status.clone().unwrap();
    assert!(
        st.error && st.text == "export failed: disk full",
        "{}",
        st.text
    );
}

#[test]
fn the_picker_and_preset_loading_are_effects() {
    use armlab::app::{Effect, update as pure};
    use armlab::preset::Source;
    let mut a = app();
    let effects = pure(&mut a, Action::OpenPicker);
    assert!(matches!(
        effects.as_slice(),
        [Effect::ListPresets { dir: None }]
    ));
    assert_eq!(a.view.overlay, Overlay::None, "open once the list arrives");
    pure(&mut a, Action::PresetsListed(armlab::preset::list(None)));
    assert!(matches!(a.view.overlay, Overlay::Picker { .. }));
    pure(&mut a, Action::Down);
    let effects = pure(&mut a, Action::Confirm);
    let [Effect::LoadPreset(Source::Builtin(stem))] = effects.as_slice() else {
        panic!("expected a load, got {effects:?}");
    };
    assert_eq!(*stem, "case1-m2-2");
    assert_eq!(
        a.stem(),
        "case1-m2-3",
        "nothing changes until the preset arrives"
    );
    pure(
        &mut a,
        Action::PresetLoaded(Box::new(
            armlab::preset::load("case1-m2-2").map_err(|e| e.to_string()),
        )),
    );
    assert_eq!(a.stem(), "case1-m2-2");
    pure(
        &mut a,
        Action::PresetLoaded(Box::new(Err("x.toml: line 3, column 1: bad\nmore".into()))),
    );
    let st = a.view.status.clone().unwrap();
    assert!(st.error && st.text == "cannot open: x.toml: line 3, column 1: bad");
    assert_eq!(a.stem(), "case1-m2-2");
}

#[test]
fn the_history_grows_as_needed_even_for_an_hour_long_preset() {
    let mut scn = armlab::preset::parse(CASE).unwrap();
    scn.sim.duration_s = 3600.0;
    let mut a = App::new(scn, "long", "long", Config::default());
    assert_eq!(a.log().allocated(), 0, "nothing reserved up front");
    update(&mut a, Action::Step { ms: 10 });
    let after = a.log().allocated();
    assert!(after > 0 && after <= 3 * 4096, "{after}");
}

fn app_with(kinds: &[armlab::sim::ControllerKind]) -> App {
    let mut scn = armlab::preset::parse(CASE).unwrap();
    scn.lab.controllers = kinds.to_vec();
    App::new(scn, "case1-m2-3", "case1-m2-3", Config::default())
}

#[test]
fn panels_and_tunables_follow_the_controllers_that_run() {
    use armlab::sim::ControllerKind::{Fuzzy, Pid};
    let a = app_with(&[CT, Pid]);
    assert_eq!(
        a.panels(),
        [Panel::Errors, Panel::Metrics, Panel::Tuning, Panel::Arm]
    );
    let keys: Vec<String> = a.tunables().iter().map(|k| k.path()).collect();
    assert!(
        keys.iter()
            .all(|k| !k.starts_with("fuzzy.") && !k.starts_with("fnn."))
    );
    assert!(keys.contains(&"pid.ki[2]".to_string()));
    assert!(keys.contains(&"computed_torque.kv[1]".to_string()));
    let mut a = app_with(&[Fuzzy]);
    assert_eq!(
        a.panels(),
        [
            Panel::Errors,
            Panel::Surface,
            Panel::Rules,
            Panel::Metrics,
            Panel::Tuning,
            Panel::Arm
        ]
    );
    for _ in 0..5 {
        update(&mut a, Action::FocusNext);
        assert_ne!(a.view.focus, Panel::Fnn);
    }
    let a = app_with(armlab::sim::ControllerKind::ALL);
    assert_eq!(a.panels(), Panel::ALL);
}

#[test]
fn the_controllers_overlay_shows_and_hides_but_never_the_last() {
    use armlab::sim::ControllerKind::{Fuzzy, Pid, Smc};
    let mut a = app_with(armlab::sim::ControllerKind::ALL);
    assert_eq!(a.shown(), [FF, CT, Fuzzy, Pid, Smc]);
    update(&mut a, Action::OpenControllers);
    assert_eq!(a.view.overlay, Overlay::Controllers { cursor: 0 });
    update(&mut a, Action::Down);
    update(&mut a, Action::Confirm);
    assert_eq!(a.shown(), [FF, Fuzzy, Pid, Smc]);
    // Space toggles too while the overlay is open (it does not pause the run).
    let space = KeyEvent::from(KeyCode::Char(' '));
    let toggle = action_for(a.mode(), &space).unwrap();
    update(&mut a, toggle);
    assert_eq!(a.shown(), [FF, CT, Fuzzy, Pid, Smc]);
    assert!(!a.paused());
    for _ in 0..5 {
        update(&mut a, Action::Confirm);
        update(&mut a, Action::Down);
    }
    assert_eq!(a.shown().len(), 1, "the last one stays: {:?}", a.shown());
    update(&mut a, Action::Back);
    assert_eq!(a.view.overlay, Overlay::None);
    assert!(!a.quit);
}

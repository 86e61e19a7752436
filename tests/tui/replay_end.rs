//! `tui --replay`: the run stops exactly at the recorded end step, at every speed, with the
//! measures the headless replay of the same journal computes (issue 20, item 6).

use armlab::app::{Action, App, Config, SPEEDS};
use armlab::files::journal::{self, Entry, Event, Header, Journal};

const CASE: &str = include_str!("../tui_fixture/case1-m2-3.toml");

/// A journal of case1-m2-3: two changes, then the end at k = 4293 (the issue's).
fn journal() -> Journal {
    let preset = armlab::preset::parse(CASE).expect("fixture parses");
    Journal {
        header: Header {
            armlab_journal: journal::VERSION,
            armlab_version: "test".into(),
            source: "case1-m2-3".into(),
            stem: "case1-m2-3".into(),
            preset,
        },
        entries: vec![
            Entry::set(1000, "fuzzy.ge", "49.5"),
            Entry::set(2500, "plant.m2", "3.3"),
            Entry {
                k: 4293,
                event: Event::End(true),
            },
        ],
        cut: None,
    }
}

/// The workbench replaying `j` at speed index `speed_idx` (`SPEEDS.len()` is max).
fn replaying(j: &Journal, speed_idx: usize) -> App {
    let h = &j.header;
    let config = Config {
        preset_dir: None,
        version: "test",
        ..Config::default()
    };
    let mut app = App::new(h.preset.clone(), &h.stem, &h.source, config);
    app.play(j.entries.clone());
    let from = app.speed_idx();
    let action = if speed_idx >= from {
        Action::Faster
    } else {
        Action::Slower
    };
    for _ in 0..from.abs_diff(speed_idx) {
        armlab::tui::update_and_perform(&mut app, action.clone());
    }
    assert_eq!(app.speed_idx(), speed_idx);
    app
}

/// Ticks of `dt_wall_s` with a budget of `max_steps` each, until the replay pauses (or a bound
/// of ticks runs out).
fn play_to_pause(app: &mut App, dt_wall_s: f64, max_steps: u64) {
    for _ in 0..100_000 {
        if app.paused() || app.lab().finished() {
            return;
        }
        let tick = Action::Tick {
            dt_wall_s,
            max_steps,
        };
        armlab::tui::update_and_perform(app, tick);
    }
}

fn assert_ends_as_recorded(app: &App, j: &Journal, what: &str) {
    let headless = journal::replay(j, |_, _| {}).expect("the journal replays");
    assert_eq!(headless.steps_taken(), 4293);
    assert!(app.paused(), "{what}: paused at the end of the recording");
    assert_eq!(
        app.lab().steps_taken(),
        4293,
        "{what}: the recorded end step"
    );
    for kind in app.lab().kinds() {
        assert_eq!(
            app.lab().measures(kind),
            headless.measures(kind),
            "{what}: {kind:?}'s measures are the recorded ones"
        );
    }
    assert_eq!(app.lab().scenario(), headless.scenario(), "{what}");
    let said = app.view.status.as_ref().map(|s| s.text.clone());
    assert!(
        said.as_deref()
            .is_some_and(|s| s.contains("ended here (k = 4293)")),
        "{what}: {said:?}"
    );
}

#[test]
fn a_replay_at_max_speed_stops_at_the_recorded_end_step() {
    let j = journal();
    // At max speed each tick takes its whole budget: 2000 steps, as the edge's first budget,
    // and one budget larger than the whole recording.
    for budget in [2000, 1_000_000] {
        let mut app = replaying(&j, SPEEDS.len());
        assert_eq!(app.speed(), None, "max speed");
        play_to_pause(&mut app, 1.0 / 60.0, budget);
        assert_ends_as_recorded(&app, &j, &format!("max speed, budget {budget}"));
    }
}

#[test]
fn a_replay_stops_at_the_recorded_end_step_at_every_speed() {
    let j = journal();
    for idx in 0..=SPEEDS.len() {
        let mut app = replaying(&j, idx);
        // Frames of 1/30 s: at 0.1× that is a third of a step per tick.
        play_to_pause(&mut app, 1.0 / 30.0, 2000);
        assert_ends_as_recorded(&app, &j, &format!("speed index {idx}"));
    }
}

#[test]
fn after_the_end_space_runs_on_from_the_recorded_step() {
    let j = journal();
    let mut app = replaying(&j, SPEEDS.len());
    play_to_pause(&mut app, 1.0 / 60.0, 2000);
    assert_eq!(app.lab().steps_taken(), 4293);
    // Paused there, a tick takes nothing.
    armlab::tui::update_and_perform(
        &mut app,
        Action::Tick {
            dt_wall_s: 1.0,
            max_steps: 2000,
        },
    );
    assert_eq!(app.lab().steps_taken(), 4293);
    armlab::tui::update_and_perform(&mut app, Action::TogglePause);
    armlab::tui::update_and_perform(
        &mut app,
        Action::Tick {
            dt_wall_s: 1.0 / 60.0,
            max_steps: 2000,
        },
    );
    assert_eq!(
        app.lab().steps_taken(),
        4293 + 2000,
        "the user's run goes on"
    );
}

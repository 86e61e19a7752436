//! Issue 13 at the level of the workbench's state (no terminal): history sizing for absurd
//! steps (repro 1), the real speed shown when the step budget binds (repro 7), escaped text
//! (repro 11), an export in flight kept across opening another preset (repro 13).

use armlab::app::{Action, App, Config, Effect, update};
use armlab::preset::Loaded;
use armlab::ui::theme::{ColorMode, Theme};
use armlab::ui::{self, Cache};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::symbols::Marker;

const CASE: &str = include_str!("../tui_fixture/case1-m2-3.toml");

fn with(edits: &[(&str, &str)]) -> String {
    let mut text = CASE.to_string();
    for (key, value) in edits {
        let start = text.find(&format!("\n{key} ")).unwrap() + 1;
        let end = text[start..].find('\n').map_or(text.len(), |e| start + e);
        text.replace_range(start..end, &format!("{key} = {value}"));
    }
    text
}

fn app(text: &str) -> App {
    let scn = armlab::preset::parse(text).unwrap();
    let config = Config {
        export_dir: std::env::temp_dir().join("armlab-rel-app-unused"),
        preset_dir: None,
        version: "test",
        recording: false,
    };
    App::new(scn, "case", "case", config)
}

fn screen(app: &App) -> String {
    let theme = Theme::new(ColorMode::Mono, Marker::Braille);
    let area = Rect::new(0, 0, 140, 45);
    let mut buf = Buffer::empty(area);
    ui::render(app, &theme, &mut Cache::default(), area, &mut buf);
    buf.content().iter().map(|c| c.symbol()).collect()
}

#[test]
fn absurdly_small_steps_make_a_bounded_history() {
    for dt in ["1e-27", "1e-40", "1e-300", "5e-324"] {
        let text = with(&[("dt_s", dt), ("duration_s", dt)]);
        let mut a = app(&text);
        assert!(a.history().capacity() <= armlab::app::TRACE_CAP, "{dt}");
        update(
            &mut a,
            Action::Tick {
                dt_wall_s: 1.0,
                max_steps: 1000,
            },
        );
        assert!(a.lab().finished(), "{dt}");
        assert!(screen(&a).contains("step 1/1"), "{dt}");
    }
}

#[test]
fn the_speed_reached_is_shown_when_the_step_budget_binds() {
    let mut a = app(CASE);
    // One second of wall clock at 1× is 1000 steps; a budget of 100 cannot keep up.
    update(
        &mut a,
        Action::Tick {
            dt_wall_s: 1.0,
            max_steps: 100,
        },
    );
    assert!(a.lagging());
    assert!(
        (a.achieved_speed() - 0.1).abs() < 1e-9,
        "{}",
        a.achieved_speed()
    );
    assert!(screen(&a).contains("1× (≈0.1×)"), "{}", screen(&a));
    // With the budget to spare, the setting alone.
    update(
        &mut a,
        Action::Tick {
            dt_wall_s: 1.0,
            max_steps: 10_000,
        },
    );
    assert!(!a.lagging());
    assert!(!screen(&a).contains("(≈"));
}

#[test]
fn names_and_messages_are_shown_escaped() {
    let text = CASE.replacen("name = \"", "name = \"\\u001b[2J", 1);
    let scn = armlab::preset::parse(&text).unwrap();
    let a = App::new(scn, "s\u{7}", "src\u{1b}", Config::default());
    assert!(a.lab().scenario().name.starts_with("\\u{1b}[2J"));
    assert_eq!(a.stem(), "s\\u{7}");
    assert_eq!(a.source(), "src\\u{1b}");
    let shown = screen(&a);
    assert!(shown.contains("\\u{1b}[2J"), "{shown}");
    assert!(!shown.contains('\u{1b}'));
    let mut a = a;
    update(
        &mut a,
        Action::PresetLoaded(Box::new(Err("bad\u{1b}]0;x\u{7} file".into()))),
    );
    let st = a.view.status.clone().unwrap();
    assert_eq!(st.text, "cannot open: bad\\u{1b}]0;x\\u{7} file");
}

#[test]
fn an_export_in_flight_stays_the_one_under_way_when_another_preset_opens() {
    let mut a = app(CASE);
    update(&mut a, Action::Step { ms: 20 });
    let effects = update(&mut a, Action::Export);
    assert!(matches!(effects.as_slice(), [Effect::Export(_)]));
    let l = Loaded {
        source: "nominal (built-in)".into(),
        stem: "nominal".into(),
        scenario: armlab::preset::parse(armlab::preset::builtin("nominal").unwrap()).unwrap(),
        path: None,
        origin: None,
    };
    update(&mut a, Action::PresetLoaded(Box::new(Ok(l))));
    assert_eq!(a.stem(), "nominal");
    assert!(a.exporting().is_some(), "the export is still being written");
    update(&mut a, Action::Step { ms: 20 });
    assert!(
        update(&mut a, Action::Export).is_empty(),
        "a second e is ignored"
    );
    update(&mut a, Action::ExportDone(Ok(vec![])));
    assert!(a.exporting().is_none());
}

#[test]
fn location_treats_a_lone_cr_as_a_line_break() {
    use armlab::preset::Location;
    let text = "a = 1\rb = 2\r\nc = 3\nd = \u{1b}4";
    let at = Location::of(text, text.find('b').unwrap());
    assert_eq!((at.line, at.column, at.snippet.as_str()), (2, 1, "b = 2"));
    let at = Location::of(text, text.find('c').unwrap());
    assert_eq!((at.line, at.column, at.snippet.as_str()), (3, 1, "c = 3"));
    let at = Location::of(text, text.find('4').unwrap());
    assert_eq!((at.line, at.column), (4, 6));
    assert_eq!(at.snippet, "d = \\u{1b}4");
}

//! The rule base panel (and the FNN's rule grid) at a transient state (t = 0.05 s) and at a
//! steady state (t = 20 s), at 120×40 and 80×24, with no colour and in 16 colours; the
//! contributions it lists against the surface function; the rule usage `run --json` reports.

use armlab::app::{Action, App, Config, Panel};
use armlab::sim::ControllerKind;
use armlab::ui::theme::{ColorMode, Theme};
use armlab::ui::{self, Cache};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::symbols::Marker;

const CASE: &str = include_str!("../tui_fixture/case1-m2-3.toml");

fn app_at(t: f64) -> App {
    let scn = armlab::preset::parse(CASE).expect("fixture parses");
    let config = Config {
        export_dir: std::env::temp_dir().join("armlab-tui-rules-unused"),
        preset_dir: None,
        version: "test",
        recording: false,
    };
    let mut app = App::new(scn, "case1-m2-3", "case1-m2-3", config);
    armlab::tui::update_and_perform(
        &mut app,
        Action::Tick {
            dt_wall_s: t,
            max_steps: u64::MAX,
        },
    );
    armlab::tui::update_and_perform(&mut app, Action::TogglePause);
    // Errors → Rule surface → Rules.
    armlab::tui::update_and_perform(&mut app, Action::FocusNext);
    armlab::tui::update_and_perform(&mut app, Action::FocusNext);
    assert_eq!(app.view.focus, Panel::Rules);
    app
}

fn buffer(app: &App, mode: ColorMode, w: u16, h: u16) -> Buffer {
    let area = Rect::new(0, 0, w, h);
    let mut buf = Buffer::empty(area);
    let theme = Theme::new(mode, Marker::Braille);
    ui::render(app, &theme, &mut Cache::default(), area, &mut buf);
    buf
}

/// Plain text: what NO_COLOR shows.
fn plain(app: &App, w: u16, h: u16) -> String {
    armlab::ui::ansi::plain(&buffer(app, ColorMode::Mono, w, h))
}

/// The 16-colour frame as the terminal receives it (SGR escapes), so the snapshot holds colours.
fn sixteen(app: &App, w: u16, h: u16) -> String {
    armlab::ui::ansi::sgr(&buffer(app, ColorMode::Ansi16, w, h))
}

/// The simulated time a test's frames stand at: steps taken × dt.
fn time_of(app: &App) -> f64 {
    app.lab().steps_taken() as f64 * app.lab().scenario().sim.dt_s
}

#[test]
fn transient_120x40_no_color() {
    let a = app_at(0.05);
    assert!((time_of(&a) - 0.05).abs() < 1e-9, "{}", time_of(&a));
    insta::assert_snapshot!(plain(&a, 120, 40));
}

#[test]
fn transient_120x40_16_colours() {
    insta::assert_snapshot!(sixteen(&app_at(0.05), 120, 40));
}

#[test]
fn transient_80x24_no_color() {
    insta::assert_snapshot!(plain(&app_at(0.05), 80, 24));
}

#[test]
fn transient_80x24_16_colours() {
    insta::assert_snapshot!(sixteen(&app_at(0.05), 80, 24));
}

#[test]
fn steady_120x40_no_color() {
    let a = app_at(20.0);
    assert!((time_of(&a) - 20.0).abs() < 1e-9);
    insta::assert_snapshot!(plain(&a, 120, 40));
}

#[test]
fn steady_120x40_16_colours() {
    insta::assert_snapshot!(sixteen(&app_at(20.0), 120, 40));
}

#[test]
fn steady_80x24_no_color() {
    insta::assert_snapshot!(plain(&app_at(20.0), 80, 24));
}

#[test]
fn steady_80x24_16_colours() {
    insta::assert_snapshot!(sixteen(&app_at(20.0), 80, 24));
}

#[test]
fn joint_two_at_steady_state_80x24_no_color() {
    let mut a = app_at(20.0);
    armlab::tui::update_and_perform(&mut a, Action::Joint(1));
    insta::assert_snapshot!(plain(&a, 80, 24));
}

/// The FNN panel's rule grid (weights shaded, firing strength as digits) at steady state.
#[test]
fn fnn_rule_grid_steady_120x40_no_color() {
    let mut a = app_at(20.0);
    armlab::tui::update_and_perform(&mut a, Action::FocusNext);
    assert_eq!(a.view.focus, Panel::Fnn);
    insta::assert_snapshot!(plain(&a, 120, 40));
}

/// em, ėm and τf of the fuzzy + FNN controller's joint `j` at the app's last step.
fn inputs(app: &App, j: usize) -> (f64, f64, f64) {
    let lab = app.lab();
    let defs = lab
        .run(ControllerKind::FuzzyFnn)
        .unwrap()
        .controller()
        .signals();
    let slot = |k: &str| defs.iter().position(|d| d.key == k).unwrap();
    let rec = lab
        .last_step()
        .unwrap()
        .get(ControllerKind::FuzzyFnn)
        .unwrap();
    (
        rec.signals[slot("em")][j],
        rec.signals[slot("dem")][j],
        rec.signals[slot("tau_f")][j],
    )
}

/// The two numbers of the panel's sum line: `Σ w·z/Σ w = S N·m  τf applied T`.
fn sum_line(frame: &str) -> (f64, f64) {
    let line = frame
        .lines()
        .find(|l| l.contains("Σ w·z/Σ w ="))
        .unwrap_or_else(|| panic!("no sum line in\n{frame}"));
    let after = |key: &str| -> f64 {
        let i = line.find(key).unwrap() + key.len();
        let num: String = line[i..]
            .trim_start()
            .chars()
            .take_while(|c| c.is_ascii_digit() || "+-.e".contains(*c))
            .collect();
        num.parse()
            .unwrap_or_else(|e| panic!("{num:?} in {line:?}: {e}"))
    };
    (after("Σ w·z/Σ w ="), after("τf applied"))
}

#[test]
fn the_listed_contributions_sum_to_the_surface() {
    let scn = armlab::preset::parse(CASE).unwrap();
    let p = scn.ctl.fuzzy;
    let sys = p.system().unwrap();
    // Across the universe and past its edges (the shoulders saturate).
    let (em_max, dem_max) = (1.0 / p.ge, 1.0 / p.gde);
    for i in -12..=12 {
        for k in -12..=12 {
            let (em, dem) = (
                1.2 * em_max * i as f64 / 12.0,
                1.2 * dem_max * k as f64 / 12.0,
            );
            let firing = sys.firing(em, dem);
            assert!(
                firing.len() <= 4,
                "at most four rules fire: {}",
                firing.len()
            );
            let sum: f64 = firing.iter().map(|f| f.contribution).sum();
            let surface = p.eval(em, dem);
            assert!(
                (sum - surface).abs() <= 1e-9 * p.gu,
                "({em}, {dem}): Σ {sum} against the surface {surface}"
            );
        }
    }
    // And at the states the panel is drawn in: what it shows is the surface at the inputs it
    // shows, and is the τf the controller applied.
    for t in [0.05, 20.0] {
        let a = app_at(t);
        let (em, dem, tau_f) = inputs(&a, 0);
        let surface = p.eval(em, dem);
        assert!(
            (tau_f - surface).abs() <= 1e-9 * p.gu,
            "t {t}: {tau_f} {surface}"
        );
        let (shown_sum, shown_tau) = sum_line(&plain(&a, 120, 40));
        assert!(
            (shown_sum - surface).abs() <= 0.005,
            "t {t}: {shown_sum} {surface}"
        );
        assert!(
            (shown_tau - tau_f).abs() <= 0.005,
            "t {t}: {shown_tau} {tau_f}"
        );
        // Each firing rule is listed with its contribution.
        let frame = plain(&a, 120, 40);
        for f in sys.firing(em, dem) {
            let name = sys.rule_name(f.rule);
            let line = frame
                .lines()
                .find(|l| l.contains(&name) && l.contains(" w "))
                .unwrap_or_else(|| panic!("t {t}: {name} not listed in\n{frame}"));
            assert!(
                line.contains(&format!("{:+.2} N·m", f.contribution)),
                "t {t}: {line}"
            );
        }
    }
}

#[test]
fn at_steady_state_only_the_centre_of_the_table_is_used() {
    // Over the last period at t = 20 s, joint 1's fuzzy + FNN fires a handful of rules around
    // ZO·ZO; the trail says how many, and the panel's count is the recount's.
    let a = app_at(20.0);
    let p = armlab::preset::parse(CASE).unwrap().ctl.fuzzy;
    let sys = p.system().unwrap();
    let (em, dem, _) = inputs(&a, 0);
    let now: Vec<String> = sys
        .firing(em, dem)
        .iter()
        .map(|f| sys.rule_name(f.rule))
        .collect();
    assert!(now.contains(&"ZO·ZO → ZO".to_string()), "{now:?}");
    let frame = plain(&a, 120, 40);
    let fired = frame
        .lines()
        .find_map(|l| {
            let i = l.find(" of 49 fired")?;
            let head: String = l[..i]
                .chars()
                .rev()
                .take_while(char::is_ascii_digit)
                .collect();
            head.chars().rev().collect::<String>().parse::<usize>().ok()
        })
        .unwrap_or_else(|| panic!("no count in\n{frame}"));
    assert!(
        (1..=9).contains(&fired),
        "{fired} of 49 over the last period"
    );
}

fn bin() -> std::path::PathBuf {
    assert_cmd::cargo::cargo_bin("armlab")
}

#[test]
fn run_json_reports_rule_usage_per_fuzzy_controller_and_joint() {
    let out = std::process::Command::new(bin())
        .args([
            "run",
            "case1-m2-3",
            "--json",
            "--set",
            "sim.duration_s=3",
            "--set",
            "lab.controllers=[\"fuzzy_fnn\",\"computed_torque\",\"fuzzy\"]",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["controllers"]["computed_torque"].get("rules").is_none());
    // An independent recount: the same run in-process, every rule's strength from the rule
    // base's firing (not the controller's fast lookup), counted at ≥ 1 %.
    let mut scn = armlab::preset::parse(armlab::preset::builtin("case1-m2-3").unwrap()).unwrap();
    scn.sim.duration_s = 3.0;
    scn.lab.controllers = vec![
        ControllerKind::FuzzyFnn,
        ControllerKind::ComputedTorque,
        ControllerKind::Fuzzy,
    ];
    let sys = scn.ctl.fuzzy.system().unwrap();
    let mut lab = armlab::sim::Lab::new(scn);
    let kinds = [ControllerKind::FuzzyFnn, ControllerKind::Fuzzy];
    let mut counts = vec![[vec![0u64; 49], vec![0u64; 49]]; 2];
    let mut steps = 0u64;
    let slots: Vec<(usize, usize)> = kinds
        .iter()
        .map(|k| {
            let defs = lab.run(*k).unwrap().controller().signals();
            let s = |key: &str| defs.iter().position(|d| d.key == key).unwrap();
            (s("em"), s("dem"))
        })
        .collect();
    while let Some(step) = lab.step() {
        steps += 1;
        for (n, k) in kinds.iter().enumerate() {
            let r = step.get(*k).unwrap();
            for (j, joint) in counts[n].iter_mut().enumerate() {
                let (em, dem) = (r.signals[slots[n].0][j], r.signals[slots[n].1][j]);
                for f in sys.firing(em, dem) {
                    if f.strength >= 0.01 {
                        joint[f.rule] += 1;
                    }
                }
            }
        }
    }
    assert_eq!(steps, 3000);
    for (n, k) in kinds.iter().enumerate() {
        let rules = v["controllers"][k.key()]["rules"].as_array().unwrap();
        assert_eq!(rules.len(), 2, "{}: one entry per joint", k.key());
        for (j, joint) in rules.iter().enumerate() {
            assert_eq!(joint["threshold"], 0.01);
            let fired = joint["fired"].as_array().unwrap();
            let never = joint["never"].as_array().unwrap();
            assert_eq!(fired.len() + never.len(), 49, "{} j{}", k.key(), j + 1);
            let mut last = f64::INFINITY;
            for f in fired {
                let name = f["rule"].as_str().unwrap();
                let share = f["share"].as_f64().unwrap();
                assert!(share <= last, "most often first");
                last = share;
                let r = (0..49).find(|r| sys.rule_name(*r) == name).unwrap();
                let expect = counts[n][j][r] as f64 / steps as f64;
                assert_eq!(share, expect, "{} j{} {name}", k.key(), j + 1);
            }
            for name in never {
                let r = (0..49)
                    .find(|r| sys.rule_name(*r) == name.as_str().unwrap())
                    .unwrap();
                assert_eq!(counts[n][j][r], 0, "{name}");
            }
            // Three seconds of this run touch part of the table, not all of it.
            assert!(!fired.is_empty() && !never.is_empty());
        }
    }
}

//! Numbers as typed (issue 20, item 5): whatever sequence of nudges a user makes, the values
//! keep four significant digits, so the saved preset and the journal carry no 16-digit float
//! tails (`49.50000000000001`), and both read back to exactly the values that ran.

use armlab::app::{Action, App, Config, Effect, round_nudge};
use armlab::files::journal;
use armlab::sim::Scenario;
use proptest::prelude::*;

const CASE: &str = include_str!("../tui_fixture/case1-m2-3.toml");

fn app() -> App {
    let scn = armlab::preset::parse(CASE).expect("fixture parses");
    let config = Config {
        preset_dir: None,
        version: "test",
        recording: true,
        ..Config::default()
    };
    App::new(scn, "case1-m2-3", "case1-m2-3", config)
}

/// The longest run of decimal digits in `text`.
fn longest_digits(text: &str) -> usize {
    text.split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0)
}

/// No schema key's value differs between `a` and `b` (bit for bit, as `Value` compares); only
/// the live keys (those tuning can change) when `live_only`.
fn same_values(a: &Scenario, b: &Scenario, live_only: bool) -> Result<(), String> {
    for p in armlab::schema::all()
        .iter()
        .filter(|p| p.live || !live_only)
    {
        let (x, y) = (p.get(a), p.get(b));
        if x != y {
            return Err(format!("{}: {x} != {y}", p.path));
        }
    }
    Ok(())
}

/// One nudge: which tunable (an index, wrapped), up or down, 10 % or ×2.
fn nudges() -> impl Strategy<Value = Vec<(usize, bool, bool)>> {
    prop::collection::vec((0usize..64, any::<bool>(), any::<bool>()), 1..24)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn any_nudge_sequence_saves_and_records_shortest_values(ops in nudges()) {
        let mut a = app();
        armlab::app::update(&mut a, Action::FocusTuning);
        let mut lines = Vec::new();
        let n = a.tunables().len();
        for (i, &(sel, up, big)) in ops.iter().enumerate() {
            a.view.tune_sel = sel % n;
            for e in armlab::app::update(&mut a, Action::Nudge { up, big }) {
                if let Effect::Record(line) = e {
                    lines.push(line);
                }
            }
            // A few steps between nudges, as a user's would be.
            if i % 3 == 0 {
                armlab::app::update(&mut a, Action::Step { ms: 10 });
            }
        }
        let text = a.preset_text();
        // The lines the nudges changed (the preset's own values, such as its phase of π/2,
        // are as the preset wrote them).
        let untouched = app().preset_text();
        for l in text.lines().filter(|l| !untouched.lines().any(|u| u == *l)) {
            prop_assert!(longest_digits(l) < 10, "a long digit run in {l}\n{text}");
        }
        for l in &lines {
            prop_assert!(longest_digits(l) < 10, "a long digit run in {l}");
        }
        // The saved preset reads back to the values that ran, bit for bit (its name, and the
        // paper's numbers it leaves out for a changed plant, aside).
        let back = armlab::preset::parse(&text).expect("the saved preset parses");
        let now = a.lab().scenario().clone();
        if let Err(e) = same_values(&back, &now, true) {
            return Err(TestCaseError::fail(e));
        }
        // The journal's changes, applied to the preset, give the same values.
        let mut lab = armlab::sim::Lab::new(a.preset().clone());
        for l in &lines {
            let e: journal::Entry = serde_json::from_str(l).expect("a journal line");
            if let journal::Event::Set(s) = e.event {
                journal::apply_set(&mut lab, &s, a.preset()).expect("a recorded change applies");
            }
        }
        if let Err(e) = same_values(lab.scenario(), &now, false) {
            return Err(TestCaseError::fail(e));
        }
    }

    #[test]
    fn rounding_keeps_four_significant_digits_and_reads_back(x in -1e12f64..1e12) {
        let r = round_nudge(x);
        let text = format!("{r}");
        prop_assert_eq!(text.parse::<f64>().unwrap().to_bits(), r.to_bits());
        let digits = text.chars().filter(char::is_ascii_digit).collect::<String>();
        prop_assert!(digits.trim_start_matches('0').trim_end_matches('0').len() <= 4, "{}", text);
        prop_assert!((r - x).abs() <= 5e-4 * x.abs(), "{x} -> {r}");
    }
}

#[test]
fn a_nudge_of_45_by_ten_percent_is_49_5() {
    let mut a = app();
    armlab::app::update(&mut a, Action::FocusTuning);
    let n = a
        .tunables()
        .iter()
        .position(|k| k.path() == "fuzzy.ge")
        .unwrap();
    a.view.tune_sel = n;
    let out = armlab::app::update(
        &mut a,
        Action::Nudge {
            up: true,
            big: false,
        },
    );
    assert_eq!(a.lab().scenario().ctl.fuzzy.ge, 49.5);
    assert!(
        matches!(&out[..], [Effect::Record(l)] if l.contains(r#""set":"fuzzy.ge=49.5""#)),
        "{out:?}"
    );
    // And back down: 49.5 / 1.1 is 45 again (44.99999999999999 unrounded).
    armlab::app::update(
        &mut a,
        Action::Nudge {
            up: false,
            big: false,
        },
    );
    assert_eq!(a.lab().scenario().ctl.fuzzy.ge, 45.0);
}

#[test]
fn a_plant_nudge_reads_7_7_in_the_header() {
    let mut scn = armlab::preset::parse(CASE).unwrap();
    scn.plant.m2 = 7.0;
    let mut a = App::new(scn, "m", "m", Config::default());
    armlab::app::update(&mut a, Action::FocusTuning);
    a.view.tune_sel = a
        .tunables()
        .iter()
        .position(|k| k.path() == "plant.m2")
        .unwrap();
    armlab::app::update(
        &mut a,
        Action::Nudge {
            up: true,
            big: false,
        },
    );
    assert_eq!(a.lab().scenario().plant.m2, 7.7);
    assert_eq!(a.case().summary(), "plant.m2 7.7 (preset 7)");
}

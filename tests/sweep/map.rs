//! The robustness map through ratatui's TestBackend, as insta snapshots, on a synthetic sweep
//! whose values grow fast along x (plant.m2) and slowly along y (disturbance.b), so a
//! transposed map would show. Snapshot text has no colours: the cells' styles are asserted.

use armlab::app::map::{MapMeasure, MapState, OpenPoint, Shown};
use armlab::sim::metrics::Measure;
use armlab::sim::{ByController, ControllerKind};
use armlab::sweep::rows::{Row, RowOutcome, RowStatus, csv_writer};
use armlab::sweep::table::MapCell;
use armlab::sweep::table::SweepTable;
use armlab::sweep::{Plan, SpecArgs, SweepMeta};
use armlab::ui::map::render;
use armlab::ui::theme::{ColorMode, Theme};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::style::Color;
use ratatui::symbols::Marker;

fn outcome(msse: f64, diverged: bool) -> RowOutcome {
    if diverged {
        return RowOutcome {
            msse: [None; 2],
            mse: [None; 2],
            msat: [None; 2],
            ts: [None; 2],
            clamped: [7, 0],
            tv: [None; 2],
            status: RowStatus::Diverged {
                t_s: 2.5,
                cause: "joint 1 speed 1.0e3 rad/s exceeds 1e3 rad/s".into(),
            },
        };
    }
    RowOutcome {
        msse: [Some(msse), Some(msse / 2.0)],
        mse: [Some(msse * msse), Some(msse)],
        msat: [Some(2500.0 + msse * 1e4), Some(400.0)],
        ts: [Some(1.5), Some(0.5)],
        clamped: [0, 3],
        tv: [Some(0.1), Some(0.2)],
        status: RowStatus::Ok,
    }
}

/// A sweep table of `plan`'s runs with values from `f(values) -> (ff msse, ct msse)`; runs in
/// `skip` are left out (an interrupted file), `diverge` diverges fuzzy + FNN.
fn table(
    args: &SpecArgs<'_>,
    f: impl Fn(&[f64]) -> (f64, f64),
    skip: &[u64],
    diverge: &[u64],
) -> SweepTable {
    let plan = Plan::load(args).expect("a valid sweep");
    let columns = plan.columns();
    let mut w = csv_writer(Vec::new());
    w.write_record(columns.header()).unwrap();
    for i in (0..plan.total()).filter(|i| !skip.contains(i)) {
        let p = plan.point(i);
        let (ff, ct) = f(&p.values);
        let mut results = ByController::new();
        results.insert(ControllerKind::FuzzyFnn, outcome(ff, diverge.contains(&i)));
        results.insert(ControllerKind::ComputedTorque, outcome(ct, false));
        let row = Row {
            index: i,
            seed: p.seed,
            values: p.values,
            results,
        };
        w.write_record(columns.fields(&row)).unwrap();
    }
    let csv = w.into_inner().unwrap();
    let mut meta = SweepMeta::new(&plan, None, "2026-01-01T00:00:00Z".into());
    meta.rows = plan.total() - skip.len() as u64;
    SweepTable::from_reader("m2-b.csv", meta, &csv[..]).expect("the table reads back")
}

const VARY: [&str; 2] = ["plant.m2=1:9:9", "disturbance.b=0:150:4"];

fn grid() -> SweepTable {
    let vary = VARY.map(String::from);
    table(
        &SpecArgs {
            preset: "case1-m2-3",
            vary: &vary,
            ..SpecArgs::default()
        },
        |v| {
            let (m2, b) = (v[0], v[1]);
            (
                1e-5 * m2.powi(2) * (1.0 + b / 300.0),
                1e-3 * m2 * (1.0 + b / 100.0),
            )
        },
        &[35],
        &[8],
    )
}

fn monte_carlo() -> SweepTable {
    let dist = ["plant.m1=pct(±20)".to_string()];
    table(
        &SpecArgs {
            preset: "nominal",
            samples: Some(40),
            seed: Some(3),
            dist: &dist,
            ..SpecArgs::default()
        },
        |v| (1e-5 * v[0].powi(4) * 50.0, 1e-3 * v[0]),
        &[],
        &[17],
    )
}

fn draw(t: &SweepTable, s: &MapState, theme: &Theme, w: u16, h: u16) -> Terminal<TestBackend> {
    let mut term = Terminal::new(TestBackend::new(w, h)).expect("test backend");
    term.draw(|f| {
        let area = f.area();
        render(t, s, theme, area, f.buffer_mut());
    })
    .expect("draw");
    term
}

fn frame(t: &SweepTable, s: &MapState, mode: ColorMode, w: u16, h: u16) -> String {
    draw(t, s, &Theme::new(mode, Marker::Braille), w, h)
        .backend()
        .to_string()
}

#[test]
fn grid_80x24_true_colour() {
    let t = grid();
    let s = MapState::new(&t);
    insta::assert_snapshot!(frame(&t, &s, ColorMode::TrueColor, 80, 24));
}

#[test]
fn grid_80x24_16_colours_reads_as_a_glyph_ramp() {
    let t = grid();
    let mut s = MapState::new(&t);
    s.move_by(&t, 4, 2);
    insta::assert_snapshot!(frame(&t, &s, ColorMode::Ansi16, 80, 24));
}

#[test]
fn grid_ratio_no_colour_120x30() {
    let t = grid();
    let mut s = MapState::new(&t);
    s.next_shown(&t);
    s.next_shown(&t);
    assert_eq!(s.shown, Shown::Ratio);
    s.move_by(&t, 100, 100);
    insta::assert_snapshot!(frame(&t, &s, ColorMode::Mono, 120, 30));
}

#[test]
fn grid_small_40x12() {
    let t = grid();
    let s = MapState::new(&t);
    insta::assert_snapshot!(frame(&t, &s, ColorMode::Mono, 40, 12));
}

#[test]
fn monte_carlo_sorted_distribution_80x20() {
    let t = monte_carlo();
    let mut s = MapState::new(&t);
    s.move_by(&t, 0, 5);
    insta::assert_snapshot!(frame(&t, &s, ColorMode::Mono, 80, 20));
}

#[test]
fn monte_carlo_distribution_16_colours_linear() {
    let t = monte_carlo();
    let mut s = MapState::new(&t);
    s.toggle_log();
    insta::assert_snapshot!(frame(&t, &s, ColorMode::Ansi16, 80, 20));
}

/// The background colour of the cell drawn at (x, y).
fn bg(term: &Terminal<TestBackend>, x: u16, y: u16) -> Option<Color> {
    term.backend().buffer()[(x, y)].bg.into()
}

fn red_minus_blue(c: Option<Color>) -> i32 {
    match c {
        Some(Color::Rgb(r, _, b)) => i32::from(r) - i32::from(b),
        other => panic!("not a true-colour cell: {other:?}"),
    }
}

#[test]
fn colours_grow_along_x_and_y_not_transposed() {
    let t = grid();
    let s = MapState::new(&t);
    // 78 columns: the 9 cells share the 72 columns right of the y labels evenly (the map spreads
    // a remainder over its cells, which would shift the columns sampled below by one here and
    // there).
    let term = draw(
        &t,
        &s,
        &Theme::new(ColorMode::TrueColor, Marker::Braille),
        78,
        24,
    );
    let buf = term.backend().buffer().clone();
    // Find the plot: the rows whose label is a y value, the columns of the cells.
    let row_of = |label: &str| {
        (0..buf.area.height)
            .find(|&y| {
                let line: String = (1..5).map(|x| buf[(x, y)].symbol().to_string()).collect();
                line.trim() == label
            })
            .unwrap_or_else(|| panic!("no y label {label}"))
    };
    let (y150, y0) = (row_of("150"), row_of("0"));
    assert!(y150 < y0, "b = 150 is drawn above b = 0");
    let x_first = (0..buf.area.width)
        .find(|&x| buf[(x, y0)].bg != Color::Reset)
        .unwrap();
    let cw = (x_first..buf.area.width)
        .find(|&x| buf[(x, y0)].bg == Color::Reset)
        .unwrap()
        - x_first
        + 1;
    // Left to right along b = 50's row, redder; m2 = 1 cell at b = 150 is redder than at b = 0.
    let y50 = row_of("50");
    let xs: Vec<u16> = (0..9).map(|i| x_first + 1 + i * cw).collect();
    let heat: Vec<i32> = xs
        .iter()
        .map(|&x| red_minus_blue(bg(&term, x, y50)))
        .collect();
    assert!(heat.windows(2).all(|w| w[0] <= w[1]), "{heat:?}");
    assert!(heat[0] < 0 && heat[8] > 0, "{heat:?}");
    assert!(red_minus_blue(bg(&term, xs[1], y150)) > red_minus_blue(bg(&term, xs[1], y0)));
    // The diverged run (m2 = 3, b = 0: run 8) and the missing one (run 35: m2 = 9, b = 150).
    assert_eq!(buf[(xs[2], y0)].symbol(), "✗");
    assert_eq!(buf[(xs[8] - 1, y150)].symbol(), "·");
}

#[test]
fn the_cursor_moves_and_enter_opens_its_point() {
    let t = grid();
    let mut s = MapState::new(&t);
    assert_eq!(s.shown, Shown::Controller(ControllerKind::FuzzyFnn));
    s.move_by(&t, -3, -3);
    assert_eq!(s.cursor, (0, 0));
    s.move_by(&t, 4, 2);
    assert_eq!(s.cursor, (4, 2));
    let open = s.enter(&t).unwrap();
    assert_eq!(
        open,
        OpenPoint {
            preset: "case1-m2-3".into(),
            set: vec!["plant.m2=5.0".into(), "disturbance.b=100.0".into()],
            run: 4 * 4 + 2,
        }
    );
    s.move_by(&t, 99, 99);
    assert_eq!(s.cursor, (8, 3));
    assert_eq!(s.enter(&t), None, "run 35 is not in the file");
    // Cycling: controllers, then the ratio, then back.
    s.next_shown(&t);
    assert_eq!(s.shown, Shown::Controller(ControllerKind::ComputedTorque));
    s.next_shown(&t);
    assert_eq!(s.shown, Shown::Ratio);
    s.next_shown(&t);
    assert_eq!(s.shown, Shown::Controller(ControllerKind::FuzzyFnn));
    for m in [
        MapMeasure::Paper(Measure::Mse),
        MapMeasure::Paper(Measure::Msat),
        MapMeasure::Paper(Measure::Ts),
        MapMeasure::Clamped,
        MapMeasure::Paper(Measure::Msse),
    ] {
        s.next_measure();
        assert_eq!(s.measure, m);
    }
    s.toggle_joint();
    assert_eq!(s.joint, 1);
}

#[test]
fn a_cell_of_several_runs_shows_the_worst() {
    let vary = ["plant.m2=2,4".to_string()];
    let dist = ["plant.m1=pct(±20)".to_string()];
    let t = table(
        &SpecArgs {
            preset: "case1-m2-3",
            vary: &vary,
            samples: Some(5),
            seed: Some(1),
            dist: &dist,
            ..SpecArgs::default()
        },
        |v| (1e-5 * v[1], 1e-3 * v[1]),
        &[],
        &[],
    );
    assert_eq!(t.runs_per_cell(), 5);
    let mut s = MapState::new(&t);
    let cells = s.cells(&t);
    for (x, col) in cells.iter().enumerate() {
        let worst = t.rows[x * 5..x * 5 + 5]
            .iter()
            .map(|r| r.values[1])
            .fold(f64::MIN, f64::max);
        assert_eq!(col[0].0, MapCell::Value(1e-5 * worst));
    }
    // For the ratio (here 100 everywhere, up to rounding), the smallest is the worst.
    s.shown = Shown::Ratio;
    let MapCell::Value(r) = s.cells(&t)[0][0].0 else {
        panic!("a ratio")
    };
    assert!((r - 100.0).abs() < 1e-9);
    // Enter opens the worst run of the cell, with its drawn value.
    s.shown = Shown::Controller(ControllerKind::FuzzyFnn);
    let open = s.enter(&t).unwrap();
    assert_eq!(open.set.len(), 2);
    assert!(open.set[1].starts_with("plant.m1="));
}

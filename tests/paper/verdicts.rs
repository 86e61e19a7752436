//! Verdicts beside the paper's tables: Table 2 against a hand-written expectation (which cells
//! agree, which depart and why), the torque-limit bound checked by hand and against every run,
//! and the verdicts in `armlab paper`'s table and JSON.

use std::sync::OnceLock;

use armlab::cli::paper_reports;
use armlab::report::Report;
use armlab::report::verdict::{self, Cell, Reason, Verdict, Verdicts};
use armlab::sim::ControllerKind;

fn reports() -> &'static [Report] {
    static R: OnceLock<Vec<Report>> = OnceLock::new();
    R.get_or_init(paper_reports)
}

fn table(n: u32) -> &'static Report {
    reports()
        .iter()
        .find(|r| r.params.paper.as_ref().and_then(|p| p.table) == Some(n))
        .expect("the table is run")
}

fn verdicts(r: &Report, kind: ControllerKind) -> &Verdicts {
    r.controllers
        .get(kind)
        .and_then(|c| c.verdicts.as_ref())
        .expect("a row with the paper's values has verdicts")
}

/// None for `≈`, Some(reason) for a departure.
type Expect = Option<Reason>;
const OK: Expect = None;

fn check(name: &str, cell: &Cell, want: Expect) {
    match want {
        None => {
            assert_eq!(cell.verdict, Verdict::Agrees, "{name}: {cell:?}");
            assert!(cell.reason.is_none() && cell.detail.is_none(), "{name}");
        }
        Some(reason) => {
            assert_eq!(cell.verdict, Verdict::Departs, "{name}: {cell:?}");
            assert_eq!(cell.reason, Some(reason), "{name}: {cell:?}");
            assert!(!cell.detail.as_deref().unwrap_or("").is_empty(), "{name}");
        }
    }
    let (a, p) = (cell.armlab.unwrap(), cell.paper);
    assert!((cell.ratio.unwrap() - a / p).abs() < 1e-12, "{name}: ratio");
}

/// Table 2 (case 1, m2 = 3 kg), by hand from the README's analysis: every msse agrees; fuzzy +
/// FNN's joint-1 mse is the opening transient and its joint-2 mse is below what the paper's
/// limit allows; both joint-2 msat carry the opening torque; both ts agree.
#[test]
fn table_2_verdicts_match_the_hand_written_expectation() {
    use Reason::*;
    let r = table(2);
    let rows: [(ControllerKind, [Expect; 7]); 2] = [
        (
            ControllerKind::FuzzyFnn,
            // msse j1, j2, mse j1, j2, msat j1, j2, ts
            // msat j1 is 0.99× the paper's with the opening but 0.86× without it: within the
            // band only by the opening the opening-torque cells leave out.
            [
                OK,
                OK,
                Some(OpeningTransient),
                Some(TorqueLimitBound),
                Some(Coincidence),
                Some(OpeningTorque),
                OK,
            ],
        ),
        (
            ControllerKind::ComputedTorque,
            // mse j2 is 1.33× the paper's, but 95.7 % of its Σe² is the opening transient.
            [OK, OK, OK, Some(Coincidence), OK, Some(OpeningTorque), OK],
        ),
    ];
    for (kind, want) in rows {
        let v = verdicts(r, kind);
        let cells = v.cells();
        assert_eq!(cells.len(), 7);
        for ((m, j, cell), want) in cells.into_iter().zip(want) {
            let name = format!("{} {} j{:?}", kind.key(), m.name(), j.map(|j| j + 1));
            check(&name, cell, want);
        }
    }
    // The fuzzy and PID rows are not in the paper: no paper values, no verdicts.
    for kind in [ControllerKind::Fuzzy, ControllerKind::Pid] {
        let c = r.controllers.get(kind).unwrap();
        assert!(c.paper.is_none() && c.verdicts.is_none(), "{}", kind.key());
    }
}

/// The bound of the torque-limit reason, derived here by hand for case 1, m2 = 3 kg, joint 2:
/// |e(0)| = 0.3 rad, the arm at rest, the best joint-2 acceleration from the corner
/// (τ1, τ2) = (−300, 300) N·m of the torque box at q(0) = (0.2, 0.2), plus the reference's
/// 0.5 rad/s² (q̈d2 = −0.5 cos t), then (8/15) e0² √(2 e0 / a) / T.
#[test]
fn the_torque_limit_bound_by_hand() {
    let r = table(2);
    let c2 = 0.2f64.cos();
    let (m1, m2, r1, r2, j1, j2, g) = (0.4, 3.0, 1.0, 0.8, 5.0, 5.0, 9.81);
    let m11 = (m1 + m2) * r1 * r1 + m2 * r2 * r2 + 2.0 * m2 * r1 * r2 * c2 + j1;
    let m12 = m2 * r2 * r2 + m2 * r1 * r2 * c2;
    let m22 = m2 * r2 * r2 + j2;
    let g2 = g * m2 * r2 * 0.4f64.cos();
    let g1 = g * (m1 + m2) * r1 * 0.2f64.cos() + g2;
    let det = m11 * m22 - m12 * m12;
    let ddq2 = (m11 * (300.0 - g2) - m12 * (-300.0 - g1)) / det;
    let a = ddq2 + 0.5;
    let bound = 8.0 / 15.0 * 0.09 * (2.0 * 0.3 / a).sqrt() / 30.0;
    let cell = &verdicts(r, ControllerKind::FuzzyFnn).mse[1];
    let got = cell.bound.expect("the bound is shown");
    assert!((got - bound).abs() < 1e-3 * bound, "{got:e} vs {bound:e}");
    assert!(cell.paper < got && cell.armlab.unwrap() > got);
    let detail = cell.detail.as_deref().unwrap();
    assert!(
        detail.contains(&format!("{:.3}e-3 rad²", bound * 1e3)),
        "{detail}"
    );
}

/// The bound is a bound: no controller of any tabled run has an mse below it, on either joint.
#[test]
fn no_run_beats_the_torque_limit_bound() {
    for r in reports() {
        for j in 0..2 {
            let b = verdict::mse_bound(&r.params, j).expect("a bound");
            for (kind, c) in r.controllers.iter() {
                let mse = c.mse[j].unwrap();
                assert!(
                    mse >= b.mse,
                    "{} {} j{}: mse {mse:e} below the bound {:e}",
                    r.preset,
                    kind.key(),
                    j + 1,
                    b.mse
                );
            }
        }
    }
}

/// Every departure in Tables 2–4 has a documented cause (none is "unexplained"), and each
/// reason is one the measure can have.
#[test]
fn every_departure_has_a_documented_reason() {
    use armlab::sim::metrics::Measure;
    let mut departures = 0;
    for r in reports() {
        for kind in ControllerKind::PAPER {
            for (m, _, cell) in verdicts(r, kind).cells() {
                let Some(reason) = cell.reason else { continue };
                departures += 1;
                assert_ne!(reason, Reason::Unexplained, "{} {}", r.preset, m.name());
                let allowed: &[Reason] = match m {
                    Measure::Msse => &[Reason::TighterTracking],
                    Measure::Mse => &[
                        Reason::TorqueLimitBound,
                        Reason::OpeningTransient,
                        Reason::TighterTracking,
                        Reason::Coincidence,
                    ],
                    Measure::Msat => &[Reason::OpeningTorque, Reason::Coincidence],
                    Measure::Ts => &[Reason::BandFromMsse, Reason::FnnWindup, Reason::Coincidence],
                };
                assert!(
                    allowed.contains(&reason),
                    "{} {}: {reason:?}",
                    r.preset,
                    m.name()
                );
            }
        }
    }
    assert!(departures > 0);
}

#[test]
fn the_table_shows_a_verdict_row_and_the_reasons() {
    let text = armlab::report::paper_table(table(2));
    let lines: Vec<&str> = text.lines().collect();
    let verdict_rows: Vec<&&str> = lines
        .iter()
        .filter(|l| l.trim_start().starts_with("verdict"))
        .collect();
    assert_eq!(verdict_rows.len(), 2, "{text}");
    // Fuzzy + FNN: ≈ 0.84 ≈ 1.19 departs departs departs departs ≈ 0.98 (msat j1 is within
    // its band only with the opening).
    let tokens: Vec<&str> = verdict_rows[0].split_whitespace().collect();
    assert_eq!(tokens[0], "verdict");
    let marks: Vec<&str> = tokens[1..]
        .iter()
        .copied()
        .filter(|t| *t == "≈" || *t == "departs")
        .collect();
    assert_eq!(
        marks,
        ["≈", "≈", "departs", "departs", "departs", "departs", "≈"],
        "{text}"
    );
    assert!(
        text.contains("mse j2 ×1.93: below the torque-limit bound"),
        "{text}"
    );
    assert!(text.contains("mse j1 ×0.30: opening transient"), "{text}");
    assert_eq!(text.matches(": opening torque:").count(), 2, "{text}");
    assert_eq!(
        text.matches(": within the band by coincidence:").count(),
        2,
        "{text}"
    );
    assert_eq!(text.matches("(not in the paper)").count(), 3, "{text}");
}

#[test]
fn the_json_has_a_verdict_and_a_reason_per_cell() {
    let json = serde_json::to_value(reports()).unwrap();
    for r in json.as_array().unwrap() {
        let controllers = r["controllers"].as_object().unwrap();
        for (key, c) in controllers {
            if c["paper"].is_null() {
                assert!(c.get("verdicts").is_none(), "{key}");
                continue;
            }
            let v = &c["verdicts"];
            let mut cells: Vec<&serde_json::Value> = vec![&v["ts"]];
            for m in ["msse", "mse", "msat"] {
                cells.extend(v[m].as_array().unwrap());
            }
            assert_eq!(cells.len(), 7);
            for cell in cells {
                let verdict = cell["verdict"].as_str().unwrap();
                assert!(verdict == "≈" || verdict == "departs", "{cell}");
                assert_eq!(cell["reason"].is_null(), verdict == "≈", "{cell}");
                assert!(cell["ratio"].is_number() && cell["paper"].is_number());
            }
        }
    }
}

/// One rule for every cell: no cell of Tables 2–4 is `≈` while the measurement a departure
/// reason takes elsewhere puts it outside its band. Recomputed here from a run of each tabled
/// preset's own per-step data, not from the verdicts: msat without the first second, the
/// share of Σe² in the first second (an mse that is the opening transient), and ts in the band
/// the paper's msse gives. On main at 5260bdc this listed 9 cells (Table 4's two joint-2 msat
/// at 0.72× and 0.73× the paper's without the opening among them); each now departs as
/// `coincidence`.
#[test]
fn no_cell_agrees_by_what_a_reason_explains_away_elsewhere() {
    use armlab::sim::metrics::Measure;
    use armlab::sim::{Lab, Scenario};
    let mut listed = Vec::new();
    for r in reports() {
        let mut scn: Scenario = r.params.clone();
        scn.lab.controllers = ControllerKind::ALL.to_vec();
        let mut lab = Lab::new(scn.clone());
        let mut ev = verdict::Evidence::new(&lab);
        lab.run_to_end(|s| ev.push(s));
        let opening = (verdict::OPENING_S / scn.sim.dt_s).round() as u64;
        for kind in ControllerKind::PAPER {
            let c = r.controllers.get(kind).unwrap();
            let p = c.paper.unwrap();
            for (m, joint, cell) in verdicts(r, kind).cells() {
                if cell.verdict != Verdict::Agrees {
                    continue;
                }
                let j = joint.unwrap_or(match c.ts {
                    [Some(t0), Some(t1)] if t1 > t0 => 1,
                    _ => 0,
                });
                let je = ev.joint(kind, j).unwrap();
                let name = format!("{} {} {} j{}", r.preset, kind.key(), m.name(), j + 1);
                let outside = match m {
                    Measure::Msat => {
                        let steady = (je.sum_tau2 - je.sum_tau2_opening) / (je.n - opening) as f64;
                        let ratio = steady / p.msat[j];
                        !(1.0 / 1.1..=1.1).contains(&ratio)
                    }
                    Measure::Mse => je.opening_share().unwrap() >= verdict::TRANSIENT_SHARE,
                    Measure::Ts => {
                        let t = je
                            .last_above_paper_band
                            .map_or(0.0, |k| (k + 1) as f64 * scn.sim.dt_s);
                        (t - p.ts).abs() > 0.5
                    }
                    Measure::Msse => false,
                };
                if outside {
                    listed.push(name);
                }
            }
        }
    }
    assert!(listed.is_empty(), "agree by coincidence: {listed:#?}");
}

/// A cell within 2 % of its band's edge keeps its verdict and is marked: Table 3's fuzzy + FNN
/// joint-2 msse, 0.668× the paper's, 0.26 % inside 1/1.5, reads `≈ 0.67*` with a line saying
/// so; a cell far from its edge has no mark.
#[test]
fn a_cell_at_the_band_edge_is_marked() {
    let r = table(3);
    let v = verdicts(r, ControllerKind::FuzzyFnn);
    let cell = &v.msse[1];
    assert_eq!(cell.verdict, Verdict::Agrees);
    let edge = cell.edge.as_deref().expect("marked at the edge");
    assert!(edge.contains("inside the band's edge 1/1.5"), "{edge}");
    assert!(v.msse[0].edge.is_none(), "{:?}", v.msse[0]);
    let text = armlab::report::paper_table(r);
    assert!(text.contains("≈ 0.67*"), "{text}");
    assert!(
        text.contains("msse j2 ×0.67*: at the band's edge"),
        "{text}"
    );
    // Every marked cell is within 2 % of an edge of its band.
    for r in reports() {
        for kind in ControllerKind::PAPER {
            for (m, _, c) in verdicts(r, kind).cells() {
                let (Some(_), Some(a)) = (&c.edge, c.armlab) else {
                    continue;
                };
                let near = match verdict::tolerance(m) {
                    verdict::Tolerance::Ratio(f) => {
                        let r = a / c.paper;
                        [f, 1.0 / f].iter().any(|e| (r / e).max(e / r) <= 1.02)
                    }
                    verdict::Tolerance::Within(d) => ((a - c.paper).abs() - d).abs() <= 0.02,
                };
                assert!(near, "{} {}: {c:?}", r.preset, m.name());
            }
        }
    }
}

//! The acceptance of the reproduction: armlab's replay of the paper's tabled cases against the
//! paper's Tables 2–4, and learning that visibly happens in every preset.
//!
//! Each cell is held to the verdict's own tolerance (`verdict::tolerance`: what `armlab paper`
//! prints as `≈`), or, where it departs, to the verdict and the documented reason for it
//! (README, "Why cells depart"): no looser bound than the one the tables are judged by.

use armlab::cli::paper_reports;
use armlab::preset;
use armlab::report::verdict::{self, Reason, Verdict};
use armlab::sim::controller::fuzzy_fnn::FuzzyFnn;
use armlab::sim::fnn::Fnn;
use armlab::sim::metrics::Measure;
use armlab::sim::{ControllerKind, Lab, RunStatus};

/// What a cell of the tables is: within the tolerance, or a departure for this reason.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Want {
    Agrees,
    Departs(Reason),
    /// Within the tolerance, but departing as [`Reason::Coincidence`]: measured as a reason
    /// for its measure's departures measures it, it lies outside.
    Coincides,
}

/// The cells of `table`'s row for `kind`, in table order (msse j1, j2, mse j1, j2, msat j1, j2,
/// ts): the departures are the README's, every other cell agrees.
fn expected(table: u32, kind: ControllerKind) -> [Want; 7] {
    use Reason::*;
    use Want::{Agrees as OK, Coincides as C, Departs as D};
    match (table, kind) {
        (2, ControllerKind::FuzzyFnn) => [
            OK,
            OK,
            D(OpeningTransient),
            D(TorqueLimitBound),
            C,
            D(OpeningTorque),
            OK,
        ],
        (2, ControllerKind::ComputedTorque) => [OK, OK, OK, C, OK, D(OpeningTorque), OK],
        (3, ControllerKind::FuzzyFnn) => [
            OK,
            OK,
            D(OpeningTransient),
            D(TorqueLimitBound),
            C,
            C,
            D(FnnWindup),
        ],
        (3, ControllerKind::ComputedTorque) => {
            [OK, OK, OK, OK, OK, D(OpeningTorque), D(BandFromMsse)]
        }
        (4, ControllerKind::FuzzyFnn) => [
            OK,
            D(TighterTracking),
            D(OpeningTransient),
            D(TorqueLimitBound),
            C,
            C,
            OK,
        ],
        (4, ControllerKind::ComputedTorque) => [OK, OK, OK, C, OK, C, C],
        other => panic!("no paper row for {other:?}"),
    }
}

#[test]
fn tables_2_to_4_are_reproduced_within_the_verdict_tolerances() {
    let reports = paper_reports();
    let mut tables: Vec<u32> = Vec::new();
    for r in &reports {
        let table = r.params.paper.as_ref().and_then(|p| p.table).unwrap();
        tables.push(table);
        for kind in ControllerKind::PAPER {
            let c = r.controllers.get(kind).unwrap();
            let p = c.paper.expect("a row of the paper");
            let verdicts = c
                .verdicts
                .as_ref()
                .expect("verdicts beside the paper's row");
            // armlab's value and the paper's, from the run's measures and the preset's row
            // (not from the verdict's cells, which the verdict is checked against).
            let values = [
                (Measure::Msse, c.msse[0], p.msse[0]),
                (Measure::Msse, c.msse[1], p.msse[1]),
                (Measure::Mse, c.mse[0], p.mse[0]),
                (Measure::Mse, c.mse[1], p.mse[1]),
                (Measure::Msat, c.msat[0], p.msat[0]),
                (Measure::Msat, c.msat[1], p.msat[1]),
                (Measure::Ts, c.ts_max, p.ts),
            ];
            let cells = verdicts.cells();
            assert_eq!(cells.len(), values.len());
            for (((m, a, pv), (cm, j, cell)), want) in
                values.into_iter().zip(cells).zip(expected(table, kind))
            {
                let name = format!(
                    "table {table} {} {}{}",
                    kind.key(),
                    m.name(),
                    j.map_or(String::new(), |j| format!(" j{}", j + 1))
                );
                assert_eq!(cm, m, "{name}: cell order");
                let a = a.unwrap_or_else(|| panic!("{name}: no value"));
                assert_eq!((cell.armlab, cell.paper), (Some(a), pv), "{name}");
                let agrees = verdict::tolerance(m).agrees(a, pv);
                match want {
                    Want::Agrees => {
                        assert!(
                            agrees,
                            "{name}: {a:e} against the paper's {pv:e} is outside {:?}",
                            verdict::tolerance(m)
                        );
                        assert_eq!(cell.verdict, Verdict::Agrees, "{name}: {cell:?}");
                    }
                    Want::Coincides => {
                        assert!(agrees, "{name}: {a:e} is outside the band of {pv:e}");
                        assert_eq!(cell.verdict, Verdict::Departs, "{name}: {cell:?}");
                        assert_eq!(cell.reason, Some(Reason::Coincidence), "{name}: {cell:?}");
                    }
                    Want::Departs(reason) => {
                        assert!(!agrees, "{name}: {a:e} now agrees with {pv:e}");
                        assert_eq!(cell.verdict, Verdict::Departs, "{name}: {cell:?}");
                        assert_eq!(cell.reason, Some(reason), "{name}: {cell:?}");
                    }
                }
            }
        }
        // The paper's claim, beside the numbers: fuzzy + FNN tracks far tighter than computed
        // torque (its msse is 34× to 120× below in the paper's tables) and with less mse.
        let ct = r.controllers.get(ControllerKind::ComputedTorque).unwrap();
        let ff = r.controllers.get(ControllerKind::FuzzyFnn).unwrap();
        for j in 0..2 {
            let (msse, f_msse) = (ct.msse[j].unwrap(), ff.msse[j].unwrap());
            assert!(
                f_msse * 30.0 <= msse,
                "table {table} j{}: fuzzy+FNN msse {f_msse:e} not 30x below {msse:e}",
                j + 1
            );
            let (mse, f_mse) = (ct.mse[j].unwrap(), ff.mse[j].unwrap());
            assert!(
                f_mse < mse,
                "table {table} j{}: fuzzy+FNN mse {f_mse:e} not below computed torque's {mse:e}",
                j + 1
            );
        }
    }
    assert_eq!(tables, [2, 3, 4]);
}

#[test]
fn memberships_learn_in_every_preset() {
    for (stem, text) in preset::BUILTIN {
        if *stem == "diverge-demo" {
            continue;
        }
        let scn = preset::parse(text).unwrap();
        assert!(scn.ctl.fnn.eta_m > 0.0 && scn.ctl.fnn.eta_sigma > 0.0 && scn.ctl.fnn.eta_w > 0.0);
        let fresh = Fnn::new(&scn.ctl.fnn);
        let mut lab = Lab::new(scn);
        lab.run_to_end(|_| {});
        assert_eq!(
            lab.status(ControllerKind::FuzzyFnn),
            RunStatus::Ok,
            "{stem}"
        );
        let ff = lab
            .controller::<FuzzyFnn>(ControllerKind::FuzzyFnn)
            .expect("fuzzy + FNN runs");
        for (j, f) in ff.fnn().iter().enumerate() {
            let mut dm: f64 = 0.0;
            let mut ds: f64 = 0.0;
            for i in 0..2 {
                for k in 0..f.p {
                    dm = dm.max((f.m[i][k] - fresh.m[i][k]).abs());
                    ds = ds.max((f.sigma[i][k] - fresh.sigma[i][k]).abs());
                }
            }
            assert!(dm > 1e-3, "{stem} FNN {}: centres moved only {dm:e}", j + 1);
            assert!(ds > 1e-3, "{stem} FNN {}: widths moved only {ds:e}", j + 1);
        }
    }
}

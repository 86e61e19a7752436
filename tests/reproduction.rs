//! The acceptance of the reproduction: armlab's replay of the paper's tabled cases against the
//! paper's Tables 2–4, and learning that visibly happens in every preset.

use armlab::cli::paper_reports;
use armlab::preset;
use armlab::sim::controller::fuzzy_fnn::FuzzyFnn;
use armlab::sim::fnn::Fnn;
use armlab::sim::{ControllerKind, Lab, RunStatus};

#[test]
fn tables_2_to_4_are_reproduced() {
    for r in paper_reports() {
        let table = r.params.paper.as_ref().and_then(|p| p.table).unwrap();
        let ct = r.controllers.get(ControllerKind::ComputedTorque).unwrap();
        let ff = r.controllers.get(ControllerKind::FuzzyFnn).unwrap();
        let pct = ct.paper.expect("computed-torque row");
        let pff = ff.paper.expect("fuzzy + FNN row");
        let within = |got: f64, want: f64, rel: f64| (got / want - 1.0).abs() <= rel;
        let msat_tol = if table == 4 { 0.10 } else { 0.03 };
        let ct_msat = ct.msat[0].unwrap();
        assert!(
            within(ct_msat, pct.msat[0], msat_tol),
            "table {table}: computed-torque msat j1 {ct_msat} vs paper {}",
            pct.msat[0]
        );
        for j in 0..2 {
            let (msse, mse) = (ct.msse[j].unwrap(), ct.mse[j].unwrap());
            let rm = msse / pct.msse[j];
            assert!(
                (1.0 / 1.5..=1.5).contains(&rm),
                "table {table} j{}: computed-torque msse {msse:e} vs paper {:e}",
                j + 1,
                pct.msse[j]
            );
            let re = mse / pct.mse[j];
            assert!(
                (0.5..=2.0).contains(&re),
                "table {table} j{}: computed-torque mse {mse:e} vs paper {:e}",
                j + 1,
                pct.mse[j]
            );
            let f_msse = ff.msse[j].unwrap();
            assert!(
                f_msse * 30.0 <= msse,
                "table {table} j{}: fuzzy+FNN msse {f_msse:e} not 30x below {msse:e}",
                j + 1
            );
            assert!(
                f_msse <= 3.0 * pff.msse[j],
                "table {table} j{}: fuzzy+FNN msse {f_msse:e} above 3x paper {:e}",
                j + 1,
                pff.msse[j]
            );
            let f_mse = ff.mse[j].unwrap();
            assert!(
                f_mse < mse,
                "table {table} j{}: fuzzy+FNN mse {f_mse:e} not below computed torque's {mse:e}",
                j + 1
            );
        }
        let f_msat = ff.msat[0].unwrap();
        assert!(
            within(f_msat, pff.msat[0], 0.15),
            "table {table}: fuzzy+FNN msat j1 {f_msat} vs paper {}",
            pff.msat[0]
        );
    }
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

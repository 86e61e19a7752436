//! Calibration helper: runs a preset with overrides and prints every controller's measures
//! against the paper's, and how far the FNN memberships moved.
//!
//! `cargo run --release --example calibrate -- PRESET [KEY=VALUE ...]`
//!
//! PRESET is a file or a built-in stem; each KEY=VALUE is a `--set` override of the parameter
//! registry (`pid.kp=[6000, 3000]`, `lab.controllers=fuzzy,pid`), validated the same way.
use std::process::ExitCode;

use armlab::preset;
use armlab::schema::Override;
use armlab::sim::controller::fuzzy_fnn::FuzzyFnn;
use armlab::sim::fnn::Fnn;
use armlab::sim::{ControllerKind, Lab};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(preset) = args.first() else {
        eprintln!("usage: calibrate PRESET [KEY=VALUE ...]");
        return ExitCode::from(2);
    };
    let overrides: Result<Vec<Override>, String> = args[1..]
        .iter()
        .map(|a| Override::parse(a).map_err(|e| format!("{a}: {e}")))
        .collect();
    let loaded = overrides.and_then(|o| preset::load_with(preset, &o).map_err(|e| e.to_string()));
    let loaded = match loaded {
        Ok(l) => l,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let scn = loaded.scenario;
    let mut lab = Lab::new(scn.clone());
    lab.run_to_end(|_| {});
    if let Some(ff) = lab.controller::<FuzzyFnn>(ControllerKind::FuzzyFnn) {
        let fresh = Fnn::new(&scn.ctl.fnn);
        for (j, f) in ff.fnn().iter().enumerate() {
            let mut dm: f64 = 0.0;
            let mut ds: f64 = 0.0;
            for i in 0..2 {
                for k in 0..f.p {
                    dm = dm.max((f.m[i][k] - fresh.m[i][k]).abs());
                    ds = ds.max((f.sigma[i][k] - fresh.sigma[i][k]).abs());
                }
            }
            println!(
                "fnn{} max|dm| {dm:.3e} max|dsigma| {ds:.3e} m {:?} s {:?}",
                j + 1,
                &f.m[0][..f.p],
                &f.sigma[0][..f.p]
            );
        }
    }
    for kind in lab.kinds() {
        let m = lab.measures(kind);
        let f = |o: Option<f64>| o.map(|v| format!("{v:.3e}")).unwrap_or("n/a".into());
        println!(
            "{:16} msse {} {} | mse {} {} | msat {} {} | ts {} {} | clamp {:?} {:?}",
            kind.label(),
            f(m[0].msse),
            f(m[1].msse),
            f(m[0].mse),
            f(m[1].mse),
            f(m[0].msat),
            f(m[1].msat),
            f(m[0].ts),
            f(m[1].ts),
            lab.clamped_steps(kind),
            lab.status(kind)
        );
        if let Some(p) = armlab::report::paper_row(&scn, kind) {
            println!(
                "{:16} ratio msse {:.2} {:.2} | mse {:.2} {:.2} | msat {:.3} {:.3} | ts paper {}",
                "  vs paper",
                m[0].msse.unwrap_or(f64::NAN) / p.msse[0],
                m[1].msse.unwrap_or(f64::NAN) / p.msse[1],
                m[0].mse.unwrap_or(f64::NAN) / p.mse[0],
                m[1].mse.unwrap_or(f64::NAN) / p.mse[1],
                m[0].msat.unwrap_or(f64::NAN) / p.msat[0],
                m[1].msat.unwrap_or(f64::NAN) / p.msat[1],
                p.ts
            );
        }
    }
    ExitCode::SUCCESS
}

//! Calibration helper: runs a preset with overrides and prints the measures against the paper.
//! `cargo run --release --example calibrate -- PRESET [key=value ...]`
use armlab::preset;
use armlab::sim::{ControllerKind, Lab};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let text = std::fs::read_to_string(&args[0]).expect("read preset");
    let mut value: toml::Table = toml::from_str(&text).expect("toml");
    for kv in &args[1..] {
        let (k, v) = kv.split_once('=').expect("key=value");
        let parts: Vec<&str> = k.split('.').collect();
        let mut t = &mut value;
        for p in &parts[..parts.len() - 1] {
            t = t.get_mut(*p).and_then(|x| x.as_table_mut()).expect("table");
        }
        let parsed: toml::Value =
            toml::from_str::<toml::Table>(&format!("x = {v}")).unwrap()["x"].clone();
        t.insert(parts[parts.len() - 1].to_string(), parsed);
    }
    let scn = preset::parse(&toml::to_string(&value).unwrap()).expect("preset");
    let mut lab = Lab::new(scn.clone());
    lab.run_to_end(|_| {});
    let fresh = armlab::sim::fnn::Fnn::new(&scn.fnn);
    for (j, f) in lab.ff.controller.fnn.iter().enumerate() {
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
    for kind in ControllerKind::ALL {
        let m = lab.measures(kind);
        let paper = scn.paper.as_ref().and_then(|p| match kind {
            ControllerKind::ComputedTorque => p.computed_torque,
            ControllerKind::FuzzyFnn => p.fuzzy_fnn,
        });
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
        if let Some(p) = paper {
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
}

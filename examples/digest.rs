//! Bit-exactness helper: steps every built-in tabled preset (and case2-b50/b150, case1-m2-2/5)
//! with all four controllers and prints, per preset, an FNV-1a digest of the bit patterns of
//! every record (q, q̇, e, τ, clamped, signals), of the reference, and of the final measures,
//! plus the largest |Δ| against a previous dump when one is given.
//!
//! `cargo run --release --example digest [-- DUMP_IN]`; writes the raw values to
//! `target/digest.bin` for the next comparison.
use std::io::Write;

use armlab::preset;
use armlab::sim::{ControllerKind, Lab};

fn main() {
    let prev: Option<Vec<f64>> = std::env::args().nth(1).map(|p| {
        std::fs::read(p)
            .expect("dump")
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect()
    });
    let mut all = Vec::new();
    for stem in [
        "case1-m2-3",
        "case1-m2-7",
        "case2-b100",
        "case1-m2-2",
        "case1-m2-5",
        "case2-b50",
        "case2-b150",
    ] {
        let Some(text) = preset::builtin(stem) else {
            continue;
        };
        let mut scn = preset::parse(text).unwrap();
        scn.lab.controllers = ControllerKind::ALL.to_vec();
        let mut lab = Lab::new(scn);
        let mut vals: Vec<f64> = Vec::new();
        lab.run_to_end(|s| {
            vals.push(s.t_s);
            vals.extend(s.q_ref);
            for (_, r) in s.records.iter() {
                vals.extend(r.q);
                vals.extend(r.dq);
                vals.extend(r.e);
                vals.extend(r.tau);
                vals.extend(r.clamped.map(|c| c as u8 as f64));
                for sig in r.signals {
                    vals.extend(sig);
                }
            }
        });
        for k in lab.kinds() {
            for m in lab.measures(k) {
                vals.extend([m.msse, m.mse, m.msat, m.ts].map(|v| v.unwrap_or(f64::NAN)));
            }
            vals.extend(lab.clamped_steps(k).map(|c| c as f64));
            vals.push(format!("{:?}", lab.status(k)).len() as f64);
        }
        let mut h: u64 = 0xcbf29ce484222325;
        for v in &vals {
            for b in v.to_bits().to_le_bytes() {
                h = (h ^ b as u64).wrapping_mul(0x100000001b3);
            }
        }
        println!("{stem}: {} values, digest {h:016x}", vals.len());
        all.extend(vals);
    }
    if let Some(p) = prev {
        let worst = p
            .iter()
            .zip(&all)
            .map(|(a, b)| {
                if a.to_bits() == b.to_bits() {
                    0.0
                } else {
                    (a - b).abs() / a.abs().max(1.0)
                }
            })
            .fold(0.0, f64::max);
        let diff = p
            .iter()
            .zip(&all)
            .filter(|(a, b)| a.to_bits() != b.to_bits())
            .count();
        println!("vs previous: {diff} values differ, worst |Δ|/max(|v|,1) = {worst:.3e}");
    }
    let mut f = std::fs::File::create("target/digest.bin").unwrap();
    for v in &all {
        f.write_all(&v.to_le_bytes()).unwrap();
    }
}

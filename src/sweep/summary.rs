//! What a sweep amounts to: per controller and joint, the min / median / p95 / max of msse,
//! mse and tv over the runs where the controller ran to the end; the worst point (the run with the
//! largest msse on either joint) with its varied values; the runs where a controller diverged;
//! and the share of runs where fuzzy + FNN's msse is at least 10× below computed torque's on
//! both joints.
//!
//! Quantiles interpolate linearly between order statistics (numpy's default, "type 7"). A run
//! where computed torque diverged and fuzzy + FNN did not counts as one where fuzzy + FNN wins;
//! the JSON says how many such runs there were.

use std::fmt::Write as _;

use serde::Serialize;
use serde::ser::SerializeMap;

use super::rows::{Columns, Row, RowStatus};
use super::spec::Spec;
use crate::sim::{ByController, ControllerKind};

/// The factor of the paper's claim: fuzzy + FNN's msse this many times below computed torque's.
pub const CLAIM_FACTOR: f64 = 10.0;

/// Min, median, p95 and max of a set of values.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stats {
    /// Smallest.
    pub min: f64,
    /// Median.
    pub median: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Largest.
    pub max: f64,
}

impl Stats {
    /// The stats of `v` (sorted in place); `None` when empty.
    pub fn of(v: &mut [f64]) -> Option<Stats> {
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        Some(Stats {
            min: v[0],
            median: quantile(v, 0.5),
            p95: quantile(v, 0.95),
            max: v[v.len() - 1],
        })
    }
}

/// The `q` quantile of sorted `v` (not empty), linear between order statistics.
pub fn quantile(v: &[f64], q: f64) -> f64 {
    let h = (v.len() - 1) as f64 * q;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(v.len() - 1);
    v[lo] + (h - lo as f64) * (v[hi] - v[lo])
}

/// The varied keys' values of one run, as a JSON object in column order.
#[derive(Clone, Debug, PartialEq)]
pub struct Values(pub Vec<(String, f64)>);

impl Serialize for Values {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

impl Values {
    /// `plant.m2 = 9, disturbance.b = 150`.
    pub fn text(&self) -> String {
        self.0
            .iter()
            .map(|(k, v)| format!("{k} = {v}"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The worst run of one controller.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Worst {
    /// Run index.
    pub run: u64,
    /// Its varied values.
    pub values: Values,
    /// Its msse per joint (rad).
    pub msse: [f64; 2],
    /// The `--set` arguments that run it alone with `armlab run PRESET`.
    pub set: Vec<String>,
}

/// The first run where a controller diverged.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FirstDiverged {
    /// Run index.
    pub run: u64,
    /// Its varied values.
    pub values: Values,
    /// When (s).
    pub t_s: f64,
    /// Why.
    pub cause: String,
}

/// One controller over the sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ControllerSummary {
    /// Runs it ran to the end.
    pub ok: u64,
    /// Runs where it diverged.
    pub diverged: u64,
    /// msse per joint over its ok runs (rad).
    pub msse: [Option<Stats>; 2],
    /// mse per joint over its ok runs (rad²).
    pub mse: [Option<Stats>; 2],
    /// tv per joint over its ok runs (N·m): the applied torque's mean change per step.
    pub tv: [Option<Stats>; 2],
    /// Its worst ok run.
    pub worst: Option<Worst>,
    /// Its first diverged run.
    pub first_diverged: Option<FirstDiverged>,
}

/// The paper's claim over the sweep.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Claim {
    /// Runs where fuzzy + FNN's msse is ≥ 10× below computed torque's on both joints (or where
    /// computed torque diverged and fuzzy + FNN did not).
    pub runs: u64,
    /// Of this many runs.
    pub of: u64,
    /// runs / of.
    pub share: f64,
    /// How many of `runs` are computed-torque divergences.
    pub ct_diverged: u64,
}

/// The summary of a sweep CSV.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// The CSV.
    pub out: String,
    /// Rows read.
    pub rows: u64,
    /// Runs the file should hold when complete.
    pub runs: u64,
    /// True when it holds them all.
    pub complete: bool,
    /// Per controller.
    pub controllers: ByController<ControllerSummary>,
    /// fuzzy + FNN against computed torque by 10×, when both ran.
    pub ff_beats_ct_10x: Option<Claim>,
}

/// The worst run so far: its larger msse, index, varied values, msse per joint and seed.
type WorstSoFar = (f64, u64, Vec<f64>, [f64; 2], u64);

#[derive(Default)]
struct ControllerTally {
    msse: [Vec<f64>; 2],
    mse: [Vec<f64>; 2],
    tv: [Vec<f64>; 2],
    ok: u64,
    diverged: u64,
    worst: Option<WorstSoFar>,
    first_diverged: Option<FirstDiverged>,
}

/// Gathers rows into a [`Summary`].
pub struct Builder {
    keys: Vec<String>,
    columns: Columns,
    set: Vec<String>,
    /// The preset's sensor seed when each run draws its own noise.
    noise_per_run: Option<u64>,
    acc: ByController<ControllerTally>,
    rows: u64,
    claim: Option<(u64, u64)>,
}

impl Builder {
    /// A builder for a CSV of `columns` written by the sweep `spec`.
    pub fn new(columns: &Columns, spec: &Spec) -> Self {
        let both = columns.kinds.contains(&ControllerKind::FuzzyFnn)
            && columns.kinds.contains(&ControllerKind::ComputedTorque);
        Builder {
            keys: columns.keys.clone(),
            columns: columns.clone(),
            set: spec.base_set(),
            noise_per_run: None,
            acc: ByController::from_kinds(columns.kinds.iter().copied(), |_| {
                ControllerTally::default()
            }),
            rows: 0,
            claim: both.then_some((0, 0)),
        }
    }

    /// The builder of a sweep whose runs each draw their own sensor noise from the preset's
    /// sensor seed `base` ([`crate::sweep::spec::Spec::noise_per_run`]), so that the worst
    /// run's command carries its seed.
    pub fn with_noise_per_run(mut self, base: Option<u64>) -> Self {
        self.noise_per_run = base;
        self
    }

    fn values(&self, v: &[f64]) -> Values {
        Values(self.keys.iter().cloned().zip(v.iter().copied()).collect())
    }

    /// Adds one row.
    pub fn add(&mut self, row: &Row) {
        self.rows += 1;
        for (kind, o) in row.results.iter() {
            let values = self.values(&row.values);
            let Some(a) = self.acc.get_mut(kind) else {
                continue;
            };
            match &o.status {
                RowStatus::Diverged { t_s, cause } => {
                    a.diverged += 1;
                    if a.first_diverged.is_none() {
                        a.first_diverged = Some(FirstDiverged {
                            run: row.index,
                            values,
                            t_s: *t_s,
                            cause: cause.clone(),
                        });
                    }
                }
                // An overflowed run (`run` exits 3 on it) is not ok; its finite measures count.
                RowStatus::Ok | RowStatus::Overflow { .. } => {
                    if matches!(o.status, RowStatus::Ok) {
                        a.ok += 1;
                    }
                    for j in 0..2 {
                        a.msse[j].extend(o.msse[j]);
                        a.mse[j].extend(o.mse[j]);
                        a.tv[j].extend(o.tv[j]);
                    }
                    if let [Some(x), Some(y)] = o.msse {
                        let m = x.max(y);
                        if a.worst.as_ref().is_none_or(|w| m > w.0) {
                            a.worst = Some((m, row.index, row.values.clone(), [x, y], row.seed));
                        }
                    }
                }
            }
        }
        if let Some((wins, ct_div)) = &mut self.claim {
            let ff = row.results.get(ControllerKind::FuzzyFnn);
            let ct = row.results.get(ControllerKind::ComputedTorque);
            if let (Some(ff), Some(ct)) = (ff, ct)
                && !ff.diverged()
            {
                if ct.diverged() {
                    *wins += 1;
                    *ct_div += 1;
                } else if (0..2).all(|j| match (ff.msse[j], ct.msse[j]) {
                    (Some(f), Some(c)) => f * CLAIM_FACTOR <= c,
                    _ => false,
                }) {
                    *wins += 1;
                }
            }
        }
    }

    /// The `--set` arguments that run a point of these values alone.
    fn reproduce(&self, values: &[f64], seed: u64) -> Vec<String> {
        let mut args = self.columns.set_args(self.set.clone(), values);
        if let Some(base) = self.noise_per_run {
            let seed = super::spec::run_sensor_seed(seed, base);
            args.push(format!("sensor.seed={seed}"));
        }
        args
    }

    /// The summary of the rows added, for the CSV `out` that should hold `runs` runs.
    pub fn finish(self, out: &str, runs: u64) -> Summary {
        let controllers = self.acc.map(|_, a| {
            let mut a_msse = a.msse.clone();
            let mut a_mse = a.mse.clone();
            let mut a_tv = a.tv.clone();
            ControllerSummary {
                ok: a.ok,
                diverged: a.diverged,
                msse: [Stats::of(&mut a_msse[0]), Stats::of(&mut a_msse[1])],
                mse: [Stats::of(&mut a_mse[0]), Stats::of(&mut a_mse[1])],
                tv: [Stats::of(&mut a_tv[0]), Stats::of(&mut a_tv[1])],
                worst: a.worst.as_ref().map(|(_, run, v, msse, seed)| Worst {
                    run: *run,
                    values: self.values(v),
                    msse: *msse,
                    set: self.reproduce(v, *seed),
                }),
                first_diverged: a.first_diverged.clone(),
            }
        });
        let of = self.rows;
        Summary {
            out: out.to_string(),
            rows: self.rows,
            runs,
            complete: self.rows == runs,
            controllers,
            ff_beats_ct_10x: self.claim.map(|(runs, ct_diverged)| Claim {
                runs,
                of,
                share: if of == 0 {
                    0.0
                } else {
                    runs as f64 / of as f64
                },
                ct_diverged,
            }),
        }
    }
}

/// A number in 4 significant figures, `n/a` for none.
fn sig(v: Option<f64>) -> String {
    match v {
        Some(x) if x != 0.0 && (x.abs() < 1e-2 || x.abs() >= 1e5) => format!("{x:.3e}"),
        Some(x) => format!("{x:.4}"),
        None => "n/a".into(),
    }
}

/// Quotes a shell word when it needs it.
pub fn shell_word(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.=/:,+@%".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

impl Summary {
    /// The summary as text, with `preset` in the reproduce lines.
    pub fn text(&self, preset: &str) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{}: {} of {} runs{}",
            self.out,
            self.rows,
            self.runs,
            if self.complete { "" } else { " (incomplete)" }
        );
        self.write_quantiles(&mut s);
        for (kind, c) in self.controllers.iter() {
            self.write_worst_and_diverged(&mut s, kind, c, preset);
        }
        if let Some(c) = &self.ff_beats_ct_10x {
            let _ = writeln!(
                s,
                "fuzzy + FNN's msse at least {CLAIM_FACTOR}× below computed torque's on both \
                 joints: {} of {} runs ({:.1} %){}",
                c.runs,
                c.of,
                100.0 * c.share,
                if c.ct_diverged > 0 {
                    format!(", {} of them where computed torque diverged", c.ct_diverged)
                } else {
                    String::new()
                }
            );
        }
        s
    }

    /// The quantile table: per controller and joint, msse, mse and tv's min, median, p95 and max,
    /// with the runs that ran and diverged.
    fn write_quantiles(&self, s: &mut String) {
        let _ = writeln!(
            s,
            "{:<16} {:>5}  {:<10} {:>10} {:>10} {:>10} {:>10}  {:>6} {:>8}",
            "controller", "joint", "measure", "min", "median", "p95", "max", "ok", "diverged"
        );
        for (kind, c) in self.controllers.iter() {
            for j in 0..2 {
                let rows = [
                    ("msse rad", c.msse[j]),
                    ("mse rad²", c.mse[j]),
                    ("tv N·m", c.tv[j]),
                ];
                for (name, st) in rows {
                    let first = j == 0 && name.starts_with("msse");
                    let only_first = |v: u64| if first { v.to_string() } else { String::new() };
                    let _ = writeln!(
                        s,
                        "{:<16} {:>5}  {:<10} {:>10} {:>10} {:>10} {:>10}  {:>6} {:>8}",
                        if first { kind.label() } else { "" },
                        if name.starts_with("msse") {
                            (j + 1).to_string()
                        } else {
                            String::new()
                        },
                        name,
                        sig(st.map(|x| x.min)),
                        sig(st.map(|x| x.median)),
                        sig(st.map(|x| x.p95)),
                        sig(st.map(|x| x.max)),
                        only_first(c.ok),
                        only_first(c.diverged),
                    );
                }
            }
        }
    }

    /// One controller's worst run, with the command that reruns it alone, and its first
    /// divergence.
    fn write_worst_and_diverged(
        &self,
        s: &mut String,
        kind: ControllerKind,
        c: &ControllerSummary,
        preset: &str,
    ) {
        if let Some(w) = &c.worst {
            let _ = writeln!(
                s,
                "worst {}: run {} ({}): msse {} / {} rad",
                kind.label(),
                w.run,
                w.values.text(),
                sig(Some(w.msse[0])),
                sig(Some(w.msse[1]))
            );
            let mut cmd = format!("  armlab run {}", shell_word(preset));
            for a in &w.set {
                cmd.push_str(&format!(" --set {}", shell_word(a)));
            }
            let _ = writeln!(s, "{cmd}");
        }
        if let Some(d) = &c.first_diverged {
            let _ = writeln!(
                s,
                "{} diverged in {} of {} runs; first in run {} ({}) at t = {} s: {}",
                kind.label(),
                c.diverged,
                self.rows,
                d.run,
                d.values.text(),
                d.t_s,
                d.cause
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::rows::RowOutcome;

    #[test]
    fn quantiles_interpolate() {
        let mut v = vec![4.0, 1.0, 3.0, 2.0];
        let s = Stats::of(&mut v).unwrap();
        assert_eq!((s.min, s.median, s.max), (1.0, 2.5, 4.0));
        assert!((s.p95 - 3.85).abs() < 1e-12);
        assert_eq!(Stats::of(&mut []), None);
        let mut one = vec![7.0];
        assert_eq!(Stats::of(&mut one).unwrap().p95, 7.0);
    }

    fn outcome(msse: [f64; 2], diverged: bool) -> RowOutcome {
        RowOutcome {
            msse: if diverged {
                [None; 2]
            } else {
                [Some(msse[0]), Some(msse[1])]
            },
            mse: [Some(1.0), Some(2.0)],
            msat: [None; 2],
            ts: [None; 2],
            clamped: [0; 2],
            tv: [None; 2],
            status: if diverged {
                RowStatus::Diverged {
                    t_s: 1.0,
                    cause: "x".into(),
                }
            } else {
                RowStatus::Ok
            },
        }
    }

    #[test]
    fn the_claim_counts_both_joints() {
        let cols = Columns {
            keys: vec!["plant.m2".into()],
            whole: vec![false],
            kinds: ControllerKind::PAPER.to_vec(),
            tv: true,
        };
        let spec = Spec {
            preset: "case1-m2-3".into(),
            set: vec!["sim.duration_s=2".into()],
            controllers: None,
            vary: Vec::new(),
            samples: None,
            seed: 0,
            dist: Vec::new(),
        };
        let mut b = Builder::new(&cols, &spec);
        let cases = [
            ([1.0, 1.0], [10.0, 10.0], false), // exactly 10×: counts
            ([1.0, 2.0], [10.0, 10.0], false), // joint 2 only 5×
            ([1.0, 1.0], [0.0, 0.0], true),    // CT diverged
        ];
        for (i, (ff, ct, ct_div)) in cases.iter().enumerate() {
            let mut results = ByController::new();
            results.insert(ControllerKind::FuzzyFnn, outcome(*ff, false));
            results.insert(ControllerKind::ComputedTorque, outcome(*ct, *ct_div));
            b.add(&Row {
                index: i as u64,
                seed: 0,
                values: vec![i as f64],
                results,
            });
        }
        let s = b.finish("x.csv", 3);
        let c = s.ff_beats_ct_10x.unwrap();
        assert_eq!((c.runs, c.of, c.ct_diverged), (2, 3, 1));
        let ff = s.controllers.get(ControllerKind::FuzzyFnn).unwrap();
        assert_eq!(ff.worst.as_ref().unwrap().run, 1);
        assert_eq!(
            ff.worst.as_ref().unwrap().set,
            ["sim.duration_s=2", "plant.m2=1.0"]
        );
        let ct = s.controllers.get(ControllerKind::ComputedTorque).unwrap();
        assert_eq!((ct.ok, ct.diverged), (2, 1));
        assert_eq!(ct.first_diverged.as_ref().unwrap().run, 2);
        let text = s.text("case1-m2-3");
        assert!(text.contains("2 of 3 runs (66.7 %)"), "{text}");
        assert!(
            text.contains("armlab run case1-m2-3 --set sim.duration_s=2 --set plant.m2=1.0"),
            "{text}"
        );
    }

    #[test]
    fn shell_words() {
        assert_eq!(shell_word("plant.m2=3.0"), "plant.m2=3.0");
        assert_eq!(
            shell_word("computed_torque.kp=[1, 2]"),
            "'computed_torque.kp=[1, 2]'"
        );
        assert_eq!(shell_word("a'b"), r"'a'\''b'");
    }
}

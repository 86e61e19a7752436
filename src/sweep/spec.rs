//! The sweep spec and its expansion into numbered runs.
//!
//! Runs are numbered `0..total`. With `--vary` keys K1 … Kn (values V1 … Vn) and `--samples S`,
//! run `i` is grid point `g = i / S`, sample `s = i % S`, and the grid point is row-major over
//! the `--vary` flags in command-line order (the last one changes fastest): the same order
//! whatever `--jobs`, and the order of the CSV's rows.
//!
//! Every run has a seed, `run_seed(S, i)` (splitmix64 twice: distinct for distinct `i`), that
//! seeds a ChaCha8 stream ([`rand_chacha::ChaCha8Rng`], the same on every platform). The
//! `--dist` draws are taken from it in command-line order: one 53-bit uniform u ∈ [0, 1) for
//! `uniform(a,b)` (a + (b − a)·u) and `pct(±P)` (nominal·(1 + P/100·(2u − 1))), two for
//! `normal(mu,sd)` (Box–Muller: mu + sd·√(−2 ln(1 − u1))·cos(2π u2), ln and cos the `libm`
//! crate's, so a draw is the same on every platform). So one run can be drawn again alone from
//! its seed, and any run reproduces with `armlab run PRESET --set …` from
//! the values its row holds ([`Plan::reproduce`]).

use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use super::error::{ArgError, SweepError};
use super::rows::Columns;
use crate::fmt::num;
use crate::preset;
use crate::schema::{Key, Override, Shape};
use crate::sim::{ControllerKind, Scenario};

/// The most runs one sweep may have.
pub const MAX_RUNS: u64 = 1_000_000_000;

/// The most values one `--vary` takes (its list is held in memory, 8 bytes a value): a
/// million, refused up front above that rather than allocated.
pub const MAX_VALUES: u64 = 1_000_000;

/// One `--vary` flag: a key and the values it takes, in order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vary {
    /// The key path, with its element for a pair (`computed_torque.kp[1]`).
    pub key: String,
    /// The flag's value as given (`plant.m2=1:9:9`).
    pub arg: String,
    /// The values.
    pub values: Vec<f64>,
}

/// A distribution of `--dist`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "snake_case", deny_unknown_fields)]
pub enum Law {
    /// Uniform on [lo, hi).
    Uniform {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// Normal.
    Normal {
        /// Mean.
        mu: f64,
        /// Standard deviation.
        sd: f64,
    },
    /// Uniform within ±pct % of the base preset's value.
    Pct {
        /// Half-width, in per cent.
        pct: f64,
    },
}

/// One `--dist` flag.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dist {
    /// The key path.
    pub key: String,
    /// The flag's value as given (`plant.m1=pct(±20)`).
    pub arg: String,
    /// The distribution.
    pub law: Law,
}

/// What a sweep is: everything that decides its runs (not `--jobs`, not `--shard`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// The preset as given.
    pub preset: String,
    /// `--set` overrides, in order, as given.
    pub set: Vec<String>,
    /// `--controllers`, as given.
    pub controllers: Option<String>,
    /// `--vary` flags, in order.
    pub vary: Vec<Vary>,
    /// `--samples`.
    pub samples: Option<u64>,
    /// `--seed` (0 when not given).
    pub seed: u64,
    /// `--dist` flags, in order.
    pub dist: Vec<Dist>,
}

impl Spec {
    /// True when a `--vary`, `--dist` or `--set` gives `sensor.seed` (every run then takes
    /// that seed, not one of its own).
    pub fn gives_sensor_seed(&self) -> bool {
        let named = |k: &str| k.trim() == SENSOR_SEED;
        self.vary.iter().any(|v| named(&v.key))
            || self.dist.iter().any(|d| named(&d.key))
            || set_paths(&self.set).is_ok_and(|s| s.iter().any(|(p, _)| named(p)))
    }

    /// The preset's sensor seed when each run of this sweep of `base` draws its own sensor
    /// noise ([`run_sensor_seed`]): `base` has sensor noise and no flag gives the seed.
    pub fn noise_per_run(&self, base: &Scenario) -> Option<u64> {
        (base.sensor.noisy() && !self.gives_sensor_seed()).then_some(base.sensor.seed)
    }

    /// The `--set` arguments every run shares: the sweep's `--set` flags, then its
    /// `--controllers` as `lab.controllers=…`.
    pub fn base_set(&self) -> Vec<String> {
        let mut out = self.set.clone();
        if let Some(c) = &self.controllers {
            out.push(format!("lab.controllers={c}"));
        }
        out
    }

    /// Samples per grid point (1 without Monte Carlo).
    pub fn samples(&self) -> u64 {
        self.samples.unwrap_or(1).max(1)
    }

    /// The grid indices of run `index` (one per `--vary`, row-major, the last fastest) and its
    /// sample number.
    pub fn grid_of(&self, index: u64) -> (Vec<usize>, u64) {
        let s = self.samples();
        let mut g = index / s;
        let mut idx = vec![0; self.vary.len()];
        for (k, v) in self.vary.iter().enumerate().rev() {
            let n = (v.values.len() as u64).max(1);
            idx[k] = (g % n) as usize;
            g /= n;
        }
        (idx, index % s)
    }

    /// Run `index` of this spec, with `nominal` the base values of its `--dist` keys: its seed
    /// and values ([`Plan::point`]).
    pub fn point(&self, nominal: &[f64], index: u64) -> Point {
        let seed = run_seed(self.seed, index);
        let (idx, _) = self.grid_of(index);
        let mut values: Vec<f64> = self
            .vary
            .iter()
            .zip(&idx)
            .map(|(v, &i)| v.values.get(i).copied().unwrap_or(f64::NAN))
            .collect();
        if !self.dist.is_empty() {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            for (d, &nom) in self.dist.iter().zip(nominal) {
                values.push(draw(d.law, nom, &mut rng));
            }
        }
        Point {
            index,
            seed,
            values,
        }
    }

    /// The first difference between `self` (a sidecar's) and `other` (the command line's), naming
    /// the flag; `None` when both describe the same runs.
    pub fn differs(&self, other: &Spec) -> Option<String> {
        let here = |flag: &str, a: String, b: String| {
            Some(format!("{flag}: {a} in the sidecar, {b} here"))
        };
        let list = |v: &[String]| {
            if v.is_empty() {
                "none".to_string()
            } else {
                v.join(" ")
            }
        };
        if self.preset != other.preset {
            return here("PRESET", self.preset.clone(), other.preset.clone());
        }
        if self.set != other.set {
            return here("--set", list(&self.set), list(&other.set));
        }
        if self.controllers != other.controllers {
            let c = |c: &Option<String>| c.clone().unwrap_or_else(|| "the preset's".into());
            return here("--controllers", c(&self.controllers), c(&other.controllers));
        }
        let vary = |v: &[Vary]| {
            list(
                &v.iter()
                    .map(|v| format!("{} ({} values)", v.arg, v.values.len()))
                    .collect::<Vec<_>>(),
            )
        };
        let same_vary = self.vary.len() == other.vary.len()
            && self
                .vary
                .iter()
                .zip(&other.vary)
                .all(|(a, b)| a.key == b.key && same_floats(&a.values, &b.values));
        if !same_vary {
            return here("--vary", vary(&self.vary), vary(&other.vary));
        }
        if self.samples != other.samples {
            let s = |s: Option<u64>| s.map_or_else(|| "none".into(), |s| s.to_string());
            return here("--samples", s(self.samples), s(other.samples));
        }
        if self.seed != other.seed {
            return here("--seed", self.seed.to_string(), other.seed.to_string());
        }
        let dist = |d: &[Dist]| list(&d.iter().map(|d| d.arg.clone()).collect::<Vec<_>>());
        let same_dist = self.dist.len() == other.dist.len()
            && self
                .dist
                .iter()
                .zip(&other.dist)
                .all(|(a, b)| a.key == b.key && a.law == b.law);
        if !same_dist {
            return here("--dist", dist(&self.dist), dist(&other.dist));
        }
        None
    }
}

fn same_floats(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// The sweep flags as given on the command line.
#[derive(Clone, Copy, Debug, Default)]
pub struct SpecArgs<'a> {
    /// The preset (path or built-in stem).
    pub preset: &'a str,
    /// `--set KEY=VALUE`, repeatable.
    pub set: &'a [String],
    /// `--controllers a,b`.
    pub controllers: Option<&'a str>,
    /// `--vary KEY=START:STOP:N` or `KEY=v1,v2,…`, repeatable.
    pub vary: &'a [String],
    /// `--samples N`.
    pub samples: Option<u64>,
    /// `--seed S`.
    pub seed: Option<u64>,
    /// `--dist KEY=LAW`, repeatable.
    pub dist: &'a [String],
}

/// One run of a plan: its index, its seed and the value of every varied key (the `--vary` keys,
/// then the `--dist` keys).
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Run index.
    pub index: u64,
    /// The run's seed.
    pub seed: u64,
    /// The values, in column order.
    pub values: Vec<f64>,
}

/// A checked sweep: the base scenario, the keys that vary and how, expanded on demand.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The spec.
    pub spec: Spec,
    /// The base preset, `--set` and `--controllers` applied and validated.
    pub base: Scenario,
    /// The `--vary` keys, then the `--dist` keys.
    keys: Vec<Key>,
    /// The base values of the `--dist` keys (the nominal of `pct`).
    nominal: Vec<f64>,
    total: u64,
    /// The preset's sensor seed when each run draws its own sensor noise
    /// ([`Spec::noise_per_run`]).
    noise_per_run: Option<u64>,
}

/// Parses a number of a flag: Rust's float syntax, finite.
pub fn number(text: &str) -> Result<f64, ArgError> {
    let t = text.trim();
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("`{t}` is not a finite number").into()),
        Err(_) => Err(format!("`{t}` is not a number").into()),
    }
}

/// A key a sweep may vary: a number, a whole number, or one element of a pair.
pub fn numeric_key(text: &str, dist: bool) -> Result<Key, ArgError> {
    let key = Key::parse(text.trim())?;
    let refused = match (key.param.shape, key.elem) {
        (Shape::Number, _) | (Shape::Pair, Some(_)) => return Ok(key),
        (Shape::Count, _) if !dist => return Ok(key),
        (Shape::Count, _) => format!(
            "{} takes whole numbers; vary it with --vary instead",
            key.path()
        ),
        (Shape::Pair, None) => format!(
            "{0} is a [joint 1, joint 2] pair: vary one element, {0}[1] or {0}[2]",
            key.param.path
        ),
        _ => format!(
            "{} is not a number (sweeps vary numbers; --controllers sets the controllers)",
            key.param.path
        ),
    };
    Err(ArgError::Refused(refused))
}

/// Whether `v` is a value `key` accepts on its own (its range, whole for a count).
pub fn check_value(key: &Key, v: f64) -> Result<(), ArgError> {
    let p = key.param;
    if p.shape == Shape::Count && v.fract() != 0.0 {
        return Err(ArgError::NotWhole {
            key: key.path(),
            value: v,
        });
    }
    if !p.range.allows(v) {
        return Err(ArgError::OutOfRange {
            value: format_value(key, v),
            key: key.path(),
            allowed: p.allowed(),
        });
    }
    Ok(())
}

/// A value as the CSV and `--set` write it: a whole number for a count, else the shortest text
/// that reads back to the same f64.
pub fn format_value(key: &Key, v: f64) -> String {
    super::rows::format_number(key.param.shape == Shape::Count, v)
}

/// Parses one `--vary` value: `KEY=START:STOP:N` (N evenly spaced values, both ends included)
/// or `KEY=v1,v2,…`. The error is the message after `--vary ARG: `.
pub fn parse_vary(arg: &str) -> Result<(Key, Vary), ArgError> {
    let Some((k, v)) = arg.split_once('=') else {
        return Err("expected KEY=START:STOP:N or KEY=v1,v2,…".into());
    };
    let key = numeric_key(k, false)?;
    let v = v.trim();
    let values: Vec<f64> = if v.contains(':') {
        let parts: Vec<&str> = v.split(':').collect();
        let [a, b, n] = parts[..] else {
            return Err("expected START:STOP:N (three parts)".into());
        };
        let (a, b) = (number(a)?, number(b)?);
        let n: u64 = n
            .trim()
            .parse()
            .map_err(|_| format!("N = `{}` is not a whole number >= 1", n.trim()))?;
        if n == 0 {
            return Err("N must be at least 1".into());
        }
        if n > MAX_VALUES {
            return Err(format!(
                "N = {n} is more than {MAX_VALUES} values (a --vary list is held in memory, \
                 8 bytes a value)"
            )
            .into());
        }
        if n == 1 && a.to_bits() != b.to_bits() {
            return Err("N = 1 gives one value: START and STOP must be equal".into());
        }
        (0..n)
            .map(|i| {
                if i + 1 == n {
                    b
                } else {
                    a + (b - a) * (i as f64 / (n - 1).max(1) as f64)
                }
            })
            .collect()
    } else {
        let n = v.split(',').count();
        if n as u64 > MAX_VALUES {
            return Err(format!("{n} values are more than {MAX_VALUES}").into());
        }
        v.split(',').map(number).collect::<Result<_, _>>()?
    };
    // The first value listed a second time, in list order: one pass, a set of those seen.
    let mut seen = std::collections::HashSet::with_capacity(values.len());
    for &x in &values {
        check_value(&key, x)?;
        if !seen.insert(x.to_bits()) {
            return Err(format!("the value {} is listed twice", format_value(&key, x)).into());
        }
    }
    Ok((
        key,
        Vary {
            key: key.path(),
            arg: arg.to_string(),
            values,
        },
    ))
}

/// Parses one `--dist` value: `KEY=uniform(a,b)`, `KEY=normal(mu,sd)` or `KEY=pct(±P)`. The
/// error is the message after `--dist ARG: `.
pub fn parse_dist(arg: &str) -> Result<(Key, Dist), ArgError> {
    let expected = "expected KEY=uniform(a,b), KEY=normal(mu,sd) or KEY=pct(±P)";
    let Some((k, v)) = arg.split_once('=') else {
        return Err(expected.into());
    };
    let key = numeric_key(k, true)?;
    let v = v.trim();
    let (name, inner) = v
        .strip_suffix(')')
        .and_then(|v| v.split_once('('))
        .ok_or_else(|| format!("`{v}`: {expected}"))?;
    let args: Vec<&str> = inner.split(',').collect();
    let law = match (name.trim(), &args[..]) {
        ("uniform", [a, b]) => {
            let (lo, hi) = (number(a)?, number(b)?);
            if lo >= hi {
                return Err(
                    format!("uniform(a,b) needs a < b (got {}, {})", num(lo), num(hi)).into(),
                );
            }
            check_value(&key, lo)?;
            check_value(&key, hi)?;
            Law::Uniform { lo, hi }
        }
        ("normal", [mu, sd]) => {
            let (mu, sd) = (number(mu)?, number(sd)?);
            if sd <= 0.0 {
                return Err(format!("normal(mu,sd) needs sd > 0 (got {})", num(sd)).into());
            }
            Law::Normal { mu, sd }
        }
        ("pct", [p]) => {
            let p = p.trim();
            let p = p
                .strip_prefix('±')
                .or_else(|| p.strip_prefix("+-"))
                .or_else(|| p.strip_prefix("+/-"))
                .unwrap_or(p);
            let pct = number(p)?;
            if !(pct > 0.0 && pct < 100.0) {
                return Err(format!("pct(±P) needs 0 < P < 100 (got {})", num(pct)).into());
            }
            Law::Pct { pct }
        }
        ("uniform" | "normal", _) => {
            return Err(format!("{} takes two numbers", name.trim()).into());
        }
        ("pct", _) => return Err("pct takes one number, pct(±20)".into()),
        (other, _) => {
            return Err(format!(
                "unknown distribution `{other}`: expected uniform(a,b), normal(mu,sd) or pct(±P)"
            )
            .into());
        }
    };
    Ok((
        key,
        Dist {
            key: key.path(),
            arg: arg.to_string(),
            law,
        },
    ))
}

/// splitmix64's output function.
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The key of the sensor's seed.
const SENSOR_SEED: &str = "sensor.seed";

/// The sensor seed of the run seeded `seed` in a sweep whose preset's sensor seed is `base`,
/// when each run draws its own noise ([`Spec::noise_per_run`]): `run_seed(seed, base) >> 11`,
/// 53 bits (the schema's range), so runs differ, `--seed` and the preset's seed both change
/// them, and a row reproduces alone with `--set sensor.seed=…`.
pub fn run_sensor_seed(seed: u64, base: u64) -> u64 {
    run_seed(seed, base) >> 11
}

/// The seed of run `index` of a sweep seeded `seed`; distinct for distinct indices.
pub fn run_seed(seed: u64, index: u64) -> u64 {
    splitmix64(splitmix64(seed) ^ index)
}

/// A uniform draw in [0, 1) with 53 random bits.
fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// One draw of `law` (nominal: the base value, for `pct`).
pub fn draw(law: Law, nominal: f64, rng: &mut ChaCha8Rng) -> f64 {
    match law {
        Law::Uniform { lo, hi } => lo + (hi - lo) * unit(rng),
        Law::Pct { pct } => nominal * (1.0 + pct / 100.0 * (2.0 * unit(rng) - 1.0)),
        Law::Normal { mu, sd } => {
            let (u1, u2) = (unit(rng), unit(rng));
            mu + sd * (-2.0 * libm::log(1.0 - u1)).sqrt() * libm::cos(std::f64::consts::TAU * u2)
        }
    }
}

impl Plan {
    /// Loads the preset, applies `--set` and `--controllers`, and checks the sweep flags. Every
    /// error names its flag (`--vary plant.m2=0:9:10: 0 is out of range …`).
    pub fn load(args: &SpecArgs<'_>) -> Result<Plan, SweepError> {
        let overrides = preset::parse_overrides(args.set)?;
        let loaded = preset::load_with(args.preset, &overrides)?;
        Plan::compile(args, loaded.scenario)
    }

    /// Checks the sweep flags against `base` (the preset with `--set` applied) and builds the
    /// plan. Errors name their flag.
    pub fn compile(args: &SpecArgs<'_>, mut base: Scenario) -> Result<Plan, SweepError> {
        let set_paths = set_paths(args.set)?;
        if let Some(c) = args.controllers {
            apply_controllers(c, &set_paths, &mut base)?;
        }
        let mut claims = Claims {
            keys: Vec::new(),
            flags: Vec::new(),
            set_paths: &set_paths,
        };
        let mut vary = Vec::new();
        for a in args.vary {
            let (key, v) = parse_vary(a).map_err(|e| SweepError::flag(format!("--vary {a}"), e))?;
            claims.take(key, format!("--vary {a}"))?;
            vary.push(v);
        }
        let mut dist = Vec::new();
        for a in args.dist {
            let (key, d) = parse_dist(a).map_err(|e| SweepError::flag(format!("--dist {a}"), e))?;
            claims.take(key, format!("--dist {a}"))?;
            dist.push(d);
        }
        check_monte_carlo(args, &vary, &dist)?;
        let total = count_runs(args.samples, &vary)?;
        let keys = claims.keys;
        let nominal: Vec<f64> = keys[vary.len()..]
            .iter()
            .map(|k| k.number(&base).unwrap_or(f64::NAN))
            .collect();
        check_pct_ends(&dist, &keys[vary.len()..], &nominal)?;
        let spec = Spec {
            preset: args.preset.to_string(),
            set: args.set.to_vec(),
            controllers: args.controllers.map(str::to_string),
            vary,
            samples: args.samples,
            seed: args.seed.unwrap_or(0),
            dist,
        };
        let noise_per_run = spec.noise_per_run(&base);
        Ok(Plan {
            spec,
            base,
            keys,
            nominal,
            total,
            noise_per_run,
        })
    }

    /// The sensor seed of `point` when each run draws its own noise ([`run_sensor_seed`];
    /// [`Plan::reproduce`] adds it to the `--set` arguments). `None` otherwise: every run
    /// uses the base's.
    pub fn sensor_seed(&self, point: &Point) -> Option<u64> {
        self.noise_per_run
            .map(|base| run_sensor_seed(point.seed, base))
    }

    /// Runs in the whole sweep.
    pub fn total(&self) -> u64 {
        self.total
    }

    /// Samples per grid point (1 without Monte Carlo).
    pub fn samples(&self) -> u64 {
        self.spec.samples.unwrap_or(1)
    }

    /// The varied keys, in column order (`--vary`, then `--dist`).
    pub fn keys(&self) -> &[Key] {
        &self.keys
    }

    /// The controllers each run has, in display order.
    pub fn kinds(&self) -> Vec<ControllerKind> {
        let mut k = self.base.lab.controllers.clone();
        if k.is_empty() {
            k = ControllerKind::PAPER.to_vec();
        }
        let mut out: Vec<ControllerKind> = ControllerKind::ALL
            .iter()
            .copied()
            .filter(|c| k.contains(c))
            .collect();
        out.dedup();
        out
    }

    /// The CSV columns of this sweep.
    pub fn columns(&self) -> Columns {
        Columns {
            keys: self.keys.iter().map(Key::path).collect(),
            whole: self
                .keys
                .iter()
                .map(|k| k.param.shape == Shape::Count)
                .collect(),
            kinds: self.kinds(),
            tv: true,
        }
    }

    /// The grid indices of run `index` (one per `--vary`) and its sample number.
    pub fn grid_of(&self, index: u64) -> (Vec<usize>, u64) {
        self.spec.grid_of(index)
    }

    /// Run `index`: its seed and values.
    pub fn point(&self, index: u64) -> Point {
        self.spec.point(&self.nominal, index)
    }

    /// The base values of the `--dist` keys (the nominal of `pct`), in `--dist` order.
    pub fn nominal(&self) -> &[f64] {
        &self.nominal
    }

    /// The scenario of `point` (not validated: [`Plan::check`] does that).
    pub fn scenario(&self, point: &Point) -> Scenario {
        let mut s = self.base.clone();
        for (k, &v) in self.keys.iter().zip(&point.values) {
            // Numeric keys of an existing scenario: setting cannot fail.
            let _ = k.set_number(&mut s, v);
        }
        if let Some(seed) = self.sensor_seed(point) {
            s.sensor.seed = seed;
        }
        s
    }

    /// The flag that makes key `path` vary.
    fn flag_of(&self, path: &str) -> Option<String> {
        let n = self.spec.vary.len();
        self.keys.iter().enumerate().find_map(|(i, k)| {
            (path == k.path() || path == k.param.path).then(|| {
                if i < n {
                    format!("--vary {}", self.spec.vary[i].arg)
                } else {
                    format!("--dist {}", self.spec.dist[i - n].arg)
                }
            })
        })
    }

    /// Validates the scenario of run `index`: the error names the flag and the run.
    pub fn check(&self, index: u64) -> Result<(), SweepError> {
        let p = self.point(index);
        let s = self.scenario(&p);
        let Some(invalid) = preset::validate(&s).into_iter().next() else {
            return Ok(());
        };
        let values: Vec<String> = self
            .keys
            .iter()
            .zip(&p.values)
            .map(|(k, &v)| format!("{} = {}", k.path(), format_value(k, v)))
            .collect();
        // The flag of the invalid key, or, for a rule that ties keys together (the step
        // count, say), every flag of the run.
        let flags = self.flag_of(&invalid.key).unwrap_or_else(|| {
            let n = self.spec.vary.len();
            (0..self.keys.len())
                .map(|i| {
                    if i < n {
                        format!("--vary {}", self.spec.vary[i].arg)
                    } else {
                        format!("--dist {}", self.spec.dist[i - n].arg)
                    }
                })
                .collect::<Vec<_>>()
                .join(", ")
        });
        Err(SweepError::InvalidRun {
            flags,
            index,
            values: values.join(", "),
            invalid: Box::new(invalid),
        })
    }

    /// The `--set` arguments that make `armlab run PRESET` run `point` alone, bit-identically:
    /// the sweep's `--set` flags, its `--controllers`, then each varied key.
    pub fn reproduce(&self, point: &Point) -> Vec<String> {
        let mut args = self.columns().set_args(self.spec.base_set(), &point.values);
        if let Some(seed) = self.sensor_seed(point) {
            args.push(format!("sensor.seed={seed}"));
        }
        args
    }
}

/// The parameter each `--set` touches, with its flag, to refuse a key both set and varied.
fn set_paths(set: &[String]) -> Result<Vec<(String, String)>, SweepError> {
    let overrides = preset::parse_overrides(set)?;
    Ok(overrides
        .into_iter()
        .map(|o| (o.key.param.path.clone(), o.text))
        .collect())
}

/// `--controllers c` applied to `base` (refused when a `--set` also sets them).
fn apply_controllers(
    c: &str,
    set_paths: &[(String, String)],
    base: &mut Scenario,
) -> Result<(), SweepError> {
    let flag = || format!("--controllers {c}");
    if let Some((_, s)) = set_paths.iter().find(|(p, _)| p == "lab.controllers") {
        return Err(SweepError::flag(
            flag(),
            format!("the controllers are also set by --set {s}; give one"),
        ));
    }
    let o = Override::parse(&format!("lab.controllers={c}"))
        .map_err(|e| SweepError::flag(flag(), e))?;
    preset::apply_override(base, &o).map_err(|e| SweepError::flag(flag(), e))
}

/// The keys the `--vary` and `--dist` flags claim, each at most once and none also `--set`.
struct Claims<'a> {
    keys: Vec<Key>,
    flags: Vec<String>,
    set_paths: &'a [(String, String)],
}

impl Claims<'_> {
    /// Claims `key` for `flag`; the error names both flags.
    fn take(&mut self, key: Key, flag: String) -> Result<(), SweepError> {
        if let Some(i) = self.keys.iter().position(|k| k.path() == key.path()) {
            let m = format!("{} is already varied by {}", key.path(), self.flags[i]);
            return Err(SweepError::flag(flag, m));
        }
        if let Some((_, s)) = self.set_paths.iter().find(|(p, _)| *p == key.param.path) {
            let m = format!("{} is also set by --set {s}; give one", key.path());
            return Err(SweepError::flag(flag, m));
        }
        self.keys.push(key);
        self.flags.push(flag);
        Ok(())
    }
}

/// `--samples`, `--dist` and `--seed` go together, and there is something to sweep.
fn check_monte_carlo(args: &SpecArgs<'_>, vary: &[Vary], dist: &[Dist]) -> Result<(), SweepError> {
    match (args.samples, dist.is_empty()) {
        (Some(0), _) => return Err(SweepError::flag("--samples 0", "expected at least 1")),
        (Some(n), true) => {
            return Err(SweepError::flag(
                format!("--samples {n}"),
                "Monte Carlo needs at least one --dist KEY=LAW",
            ));
        }
        (None, false) => {
            return Err(SweepError::flag(
                format!("--dist {}", dist[0].arg),
                "Monte Carlo needs --samples N",
            ));
        }
        _ => {}
    }
    if args.seed.is_some() && args.samples.is_none() {
        return Err(SweepError::flag(
            "--seed",
            "only Monte Carlo (--samples N) draws from a seed",
        ));
    }
    if vary.is_empty() && args.samples.is_none() {
        return Err(SweepError::NothingToSweep);
    }
    Ok(())
}

/// The runs of the sweep: the grid's points times the samples, at most [`MAX_RUNS`].
fn count_runs(samples: Option<u64>, vary: &[Vary]) -> Result<u64, SweepError> {
    let mut total: u64 = samples.unwrap_or(1);
    for v in vary {
        total = total
            .checked_mul(v.values.len() as u64)
            .filter(|&t| t <= MAX_RUNS)
            .ok_or_else(|| {
                SweepError::flag(
                    format!("--vary {}", v.arg),
                    format!("the sweep has more than {MAX_RUNS} runs"),
                )
            })?;
    }
    if total > MAX_RUNS {
        return Err(SweepError::flag(
            "--samples",
            format!("the sweep has {total} runs, more than {MAX_RUNS}"),
        ));
    }
    Ok(total)
}

/// Both ends of every `pct(±P)` law, around its key's base value, are in the key's range.
fn check_pct_ends(dist: &[Dist], keys: &[Key], nominal: &[f64]) -> Result<(), SweepError> {
    for (d, &nom) in dist.iter().zip(nominal) {
        let Law::Pct { pct } = d.law else {
            continue;
        };
        let Some(key) = keys.iter().find(|k| k.path() == d.key).copied() else {
            continue;
        };
        for end in [nom * (1.0 - pct / 100.0), nom * (1.0 + pct / 100.0)] {
            check_value(&key, end).map_err(|e| {
                SweepError::flag(
                    format!("--dist {}", d.arg),
                    ArgError::AroundBase {
                        nominal: nom,
                        problem: Box::new(e),
                    },
                )
            })?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::shard::Shard;

    fn base() -> Scenario {
        preset::parse(preset::builtin("case1-m2-3").unwrap()).unwrap()
    }

    fn plan(vary: &[&str], samples: Option<u64>, dist: &[&str]) -> Result<Plan, SweepError> {
        let vary: Vec<String> = vary.iter().map(|s| s.to_string()).collect();
        let dist: Vec<String> = dist.iter().map(|s| s.to_string()).collect();
        let args = SpecArgs {
            preset: "case1-m2-3",
            vary: &vary,
            dist: &dist,
            samples,
            seed: Some(7),
            ..SpecArgs::default()
        };
        let args = if samples.is_none() {
            SpecArgs { seed: None, ..args }
        } else {
            args
        };
        Plan::compile(&args, base())
    }

    #[test]
    fn ranges_include_both_ends() {
        let (_, v) = parse_vary("plant.m2=1:9:9").unwrap();
        assert_eq!(v.values, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
        let (_, v) = parse_vary("disturbance.b=0:150:4").unwrap();
        assert_eq!(v.values, [0.0, 50.0, 100.0, 150.0]);
        let (_, v) = parse_vary("plant.m2=0.1:0.3:3").unwrap();
        assert_eq!(v.values.last(), Some(&0.3));
        let (_, v) = parse_vary("fnn.p=2,3,5").unwrap();
        assert_eq!(v.values, [2.0, 3.0, 5.0]);
        let (k, v) = parse_vary("computed_torque.kp[2]=100,200").unwrap();
        assert_eq!((k.elem, v.key.as_str()), (Some(1), "computed_torque.kp[2]"));
    }

    #[test]
    fn bad_vary_says_why() {
        for (arg, want) in [
            ("plant.m2", "expected KEY="),
            ("plant.mm2=1:2:3", "did you mean plant.m2"),
            ("plant.m2=0:9:10", "0 is out of range for plant.m2"),
            ("plant.m2=1:9", "three parts"),
            ("plant.m2=1:9:0", "at least 1"),
            ("plant.m2=1:9:x", "not a whole number"),
            ("plant.m2=1:9:1", "must be equal"),
            ("plant.m2=1,abc", "`abc` is not a number"),
            ("plant.m2=1,inf", "not a finite number"),
            ("plant.m2=1,1", "listed twice"),
            ("fnn.p=2.5", "whole numbers"),
            ("computed_torque.kp=1,2", "vary one element"),
            ("name=1,2", "not a number"),
        ] {
            let e = parse_vary(arg).unwrap_err().to_string();
            assert!(e.contains(want), "{arg}: {e}");
        }
    }

    #[test]
    fn bad_dist_says_why() {
        for (arg, want) in [
            ("plant.m1=uniform(2,1)", "a < b"),
            ("plant.m1=uniform(0,1)", "out of range"),
            ("plant.m1=normal(1,0)", "sd > 0"),
            ("plant.m1=pct(±120)", "0 < P < 100"),
            ("plant.m1=pct(1,2)", "one number"),
            ("plant.m1=gauss(1,2)", "unknown distribution `gauss`"),
            ("plant.m1=uniform", "expected KEY="),
            ("fnn.p=uniform(2,3)", "whole numbers"),
        ] {
            let e = parse_dist(arg).unwrap_err().to_string();
            assert!(e.contains(want), "{arg}: {e}");
        }
        for ok in [
            "plant.m1=pct(±20)",
            "plant.m1=pct(20)",
            "plant.m1=pct(+-20)",
        ] {
            assert_eq!(parse_dist(ok).unwrap().1.law, Law::Pct { pct: 20.0 });
        }
    }

    #[test]
    fn the_grid_is_row_major_with_the_last_flag_fastest() {
        let p = plan(&["plant.m2=1:3:3", "disturbance.b=0,50"], None, &[]).unwrap();
        assert_eq!(p.total(), 6);
        let pts: Vec<Vec<f64>> = (0..6).map(|i| p.point(i).values).collect();
        assert_eq!(
            pts,
            [
                [1.0, 0.0],
                [1.0, 50.0],
                [2.0, 0.0],
                [2.0, 50.0],
                [3.0, 0.0],
                [3.0, 50.0]
            ]
        );
        let s = p.scenario(&p.point(5));
        assert_eq!((s.plant.m2, s.disturbance.b), (3.0, 50.0));
        assert_eq!(
            p.reproduce(&p.point(3)),
            ["plant.m2=2.0", "disturbance.b=50.0"]
        );
    }

    #[test]
    fn monte_carlo_draws_are_seeded_per_run() {
        let p = plan(
            &["disturbance.b=0,100"],
            Some(50),
            &[
                "plant.m1=pct(±20)",
                "plant.r2=uniform(0.7,0.9)",
                "plant.j1=normal(5,0.1)",
            ],
        )
        .unwrap();
        assert_eq!(p.total(), 100);
        let m1 = p.base.plant.m1;
        let mut seeds = Vec::new();
        for i in 0..p.total() {
            let pt = p.point(i);
            assert_eq!(pt.values.len(), 4);
            assert_eq!(pt.values[0], if i < 50 { 0.0 } else { 100.0 });
            assert!((pt.values[1] - m1).abs() <= 0.2 * m1 + 1e-15);
            assert!((0.7..0.9).contains(&pt.values[2]));
            assert!((pt.values[3] - 5.0).abs() < 1.0);
            // The same run drawn again alone, in any order, is the same.
            assert_eq!(p.point(i), pt);
            assert_eq!(pt.seed, run_seed(7, i));
            seeds.push(pt.seed);
        }
        seeds.sort();
        seeds.dedup();
        assert_eq!(seeds.len(), 100, "every run has its own seed");
        // Not all draws equal: the stream moves.
        assert_ne!(p.point(0).values[1], p.point(1).values[1]);
        // A different seed, different draws.
        let mut q = p.clone();
        q.spec.seed = 8;
        assert_ne!(q.point(0).values[1], p.point(0).values[1]);
    }

    #[test]
    fn spec_level_errors_name_the_flag() {
        for (vary, samples, dist, want) in [
            (&[][..], None, &[][..], "nothing to sweep"),
            (
                &[][..],
                Some(10),
                &[][..],
                "--samples 10: Monte Carlo needs",
            ),
            (&[][..], None, &["plant.m1=pct(20)"][..], "needs --samples"),
            (&[][..], Some(0), &["plant.m1=pct(20)"][..], "--samples 0"),
            (
                &["plant.m2=1,2", "plant.m2=3,4"][..],
                None,
                &[][..],
                "already varied by --vary plant.m2=1,2",
            ),
            (
                &["plant.m2=1,2"][..],
                Some(2),
                &["plant.m2=pct(10)"][..],
                "--dist plant.m2=pct(10): plant.m2 is already varied",
            ),
        ] {
            let e = plan(vary, samples, dist).unwrap_err().to_string();
            assert!(e.contains(want), "{e}");
        }
    }

    #[test]
    fn a_draw_out_of_range_is_found_by_check() {
        let p = plan(&[], Some(200), &["plant.m1=normal(0.4,1)"]).unwrap();
        let bad = (0..p.total())
            .find_map(|i| p.check(i).err())
            .unwrap()
            .to_string();
        assert!(
            bad.starts_with("--dist plant.m1=normal(0.4,1): run "),
            "{bad}"
        );
        assert!(bad.contains("out of range"), "{bad}");
    }

    #[test]
    fn a_rule_across_keys_names_the_flags_of_the_run() {
        // 1 s at dt = 1e-7 s is 1e7 steps: allowed; 30 s is not.
        let p = plan(&["sim.dt_s=0.001,1e-7"], None, &[]).unwrap();
        assert!(p.check(0).is_ok());
        let e = p.check(1).unwrap_err().to_string();
        assert!(e.starts_with("--vary sim.dt_s=0.001,1e-7: run 1"), "{e}");
        assert!(e.contains("sim.duration_s"), "{e}");
    }

    #[test]
    fn shards_parse() {
        assert_eq!(Shard::parse("1/4").unwrap(), Shard { index: 1, count: 4 });
        assert!(Shard::parse("4/4").is_err());
        assert!(Shard::parse("0/0").is_err());
        assert!(Shard::parse("a/b").is_err());
        assert!(Shard::parse("3").is_err());
    }

    #[test]
    fn spec_differences_name_the_flag() {
        let a = plan(&["plant.m2=1:9:9"], None, &[]).unwrap().spec;
        let b = plan(&["plant.m2=1:9:5"], None, &[]).unwrap().spec;
        let c = plan(&["plant.m2=1,2,3,4,5,6,7,8,9"], None, &[])
            .unwrap()
            .spec;
        assert!(a.differs(&b).unwrap().starts_with("--vary: plant.m2=1:9:9"));
        assert_eq!(a.differs(&c), None, "the same values, however written");
        assert_eq!(a.differs(&a), None);
    }
}

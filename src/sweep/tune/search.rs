//! The search of a tune, in unit coordinates u ∈ [0, 1]ᵈ ([`super::Dim`]), by a maintained
//! crate's optimiser: argmin's Nelder-Mead and particle swarm, the cmaes crate's CMA-ES. None is
//! written here; this file only hands them candidates' values and keeps the history.
//!
//! - A generation (the swarm's particles, CMA-ES's population; for Nelder-Mead the simplex's
//!   first vertices, then each iteration's one to three points) is evaluated in parallel on a
//!   pool of `jobs` threads and recorded in index order, so the history is the same for every
//!   `--jobs`. CMA-ES evaluates a generation as a whole without saying in which order it sampled
//!   it: its rows within a generation are in ascending order of their values (key by key).
//! - A point outside the box is evaluated at its projection on the box, which the history
//!   records; the optimiser sees that objective × (1 + 10·d²), d the distance to the box in
//!   unit coordinates.
//! - The budget is the most evaluations: argmin's methods stop at it, CMA-ES stops at the last
//!   whole generation within it. A method also stops when it has converged by its own rule.
//! - A stop flag (a signal) ends the search at once; the rows recorded are complete candidates
//!   (a CMA-ES generation cut short is dropped whole).
//! - A resumed search is the same search: the optimisers rerun from the seed, the candidates
//!   already in the history take their recorded evaluation instead of a new run (checked to be
//!   the same candidates, in the same order), the rest are run.

use std::cmp::Ordering;
use std::collections::HashMap;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering as AtomicOrdering};

use argmin::core::{CostFunction, Error, IterState, PopulationState, Problem, Solver, State};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::{Particle, ParticleSwarm};
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::SeedableRng;
use rayon::prelude::*;

use super::{Eval, INFEASIBLE, Tune};

/// A search method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// argmin's Nelder-Mead simplex (deterministic: the seed changes nothing).
    NelderMead,
    /// The cmaes crate's CMA-ES.
    Cmaes,
    /// argmin's particle swarm.
    Pso,
}

impl Method {
    /// Parses `nelder-mead`, `cmaes` or `pso`.
    pub fn parse(text: &str) -> Option<Method> {
        match text {
            "nelder-mead" => Some(Method::NelderMead),
            "cmaes" => Some(Method::Cmaes),
            "pso" => Some(Method::Pso),
            _ => None,
        }
    }

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Method::NelderMead => "nelder-mead",
            Method::Cmaes => "cmaes",
            Method::Pso => "pso",
        }
    }
}

/// Particles of the swarm in `d` dimensions.
pub fn swarm_size(d: usize) -> usize {
    8 + 4 * d
}

/// One evaluated candidate, as the history keeps it.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// Evaluation index, from 0.
    pub index: u64,
    /// The generation (iteration) of the method that asked for it.
    pub generation: u64,
    /// The varied keys' values.
    pub values: Vec<f64>,
    /// What it gave.
    pub eval: Eval,
}

/// How a search ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Ended {
    /// The budget is spent.
    Budget,
    /// The method converged by its own rule before the budget was spent.
    Converged,
    /// The stop flag ended it.
    Stopped,
    /// The history could not be written, or a resumed one did not reproduce.
    Failed(String),
}

/// Where recorded candidates go, in index order (the history file, the progress bar).
pub type Sink<'a> = dyn FnMut(&Record) -> Result<(), String> + Send + 'a;

/// The search value of a point the budget or the stop flag left unevaluated (never recorded).
const UNEVALUATED: f64 = INFEASIBLE * 4.0;

/// What the optimisers' callbacks share.
struct Shared<'a> {
    tune: &'a Tune,
    stop: &'a AtomicBool,
    budget: u64,
    /// The recorded evaluations of a resumed history, by the bits of their values.
    replay: HashMap<Vec<u64>, Eval>,
    /// The resumed history's values, by index: the rerun must ask for the same.
    known: Vec<Vec<f64>>,
    state: Mutex<Progress<'a>>,
}

struct Progress<'a> {
    records: Vec<Record>,
    generation: u64,
    ended: Option<Ended>,
    sink: &'a mut Sink<'a>,
    /// A CMA-ES generation's evaluations, in the order they finished.
    pending: Vec<(Vec<f64>, Eval)>,
    cut: bool,
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

impl<'a> Shared<'a> {
    fn lock(&self) -> std::sync::MutexGuard<'_, Progress<'a>> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn evaluated(&self) -> u64 {
        self.lock().records.len() as u64
    }

    fn ended(&self) -> bool {
        self.lock().ended.is_some()
    }

    fn end(&self, why: Ended) {
        let mut s = self.lock();
        if s.ended.is_none() {
            s.ended = Some(why);
        }
    }

    /// Evaluates the point `u` at its projection on the box: its values, evaluation and the
    /// value the optimiser sees; `None` when the stop flag was set.
    fn point(&self, u: &[f64]) -> Option<(Vec<f64>, Eval, f64)> {
        let inside: Vec<f64> = u
            .iter()
            .map(|&x| if x.is_nan() { 0.5 } else { x.clamp(0.0, 1.0) })
            .collect();
        let values = self.tune.values(&inside);
        let eval = match self.replay.get(&bits(&values)) {
            Some(e) => e.clone(),
            None if self.stop.load(AtomicOrdering::Relaxed) => return None,
            None => self.tune.evaluate(&values, self.stop)?,
        };
        let d2: f64 = u
            .iter()
            .zip(&inside)
            .map(|(a, b)| if a.is_finite() { (a - b).powi(2) } else { 1.0 })
            .sum();
        let seen = eval.search * (1.0 + 10.0 * d2);
        Some((values, eval, seen))
    }

    /// Records `done` in order; false when the search must end.
    fn commit(&self, done: Vec<(Vec<f64>, Eval)>) -> bool {
        let mut s = self.lock();
        for (values, eval) in done {
            let index = s.records.len() as u64;
            if let Some(k) = self.known.get(index as usize)
                && bits(k) != bits(&values)
            {
                s.ended = Some(Ended::Failed(format!(
                    "the history does not reproduce from its seed at evaluation {index} \
                     (another armlab version, or an edited file?)"
                )));
                return false;
            }
            let r = Record {
                index,
                generation: s.generation,
                values,
                eval,
            };
            if index >= self.known.len() as u64
                && let Err(e) = (s.sink)(&r)
            {
                s.ended = Some(Ended::Failed(e));
                return false;
            }
            s.records.push(r);
        }
        s.ended.is_none()
    }

    /// Evaluates `points` (within the budget) on `pool`, in parallel, and records them in
    /// order: the values the optimiser sees.
    fn batch(&self, points: Vec<Vec<f64>>, pool: &rayon::ThreadPool) -> Vec<f64> {
        let mut seen = vec![UNEVALUATED; points.len()];
        if self.ended() {
            return seen;
        }
        let room = self.budget.saturating_sub(self.evaluated()) as usize;
        let n = room.min(points.len());
        let results: Vec<Option<(Vec<f64>, Eval, f64)>> =
            pool.install(|| points[..n].par_iter().map(|u| self.point(u)).collect());
        let mut done = Vec::with_capacity(n);
        for (i, r) in results.into_iter().enumerate() {
            let Some((values, eval, v)) = r else {
                self.end(Ended::Stopped);
                break;
            };
            seen[i] = v;
            done.push((values, eval));
        }
        self.commit(done);
        if n < points.len() {
            self.end(Ended::Budget);
        }
        seen
    }
}

/// The cost function argmin's solvers call: every call a batch on the pool.
struct Cost<'s, 'a> {
    shared: &'s Shared<'a>,
    pool: &'s rayon::ThreadPool,
}

impl CostFunction for Cost<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> Result<f64, Error> {
        Ok(self.shared.batch(vec![u.clone()], self.pool)[0])
    }

    fn bulk_cost<P>(&self, params: &[P]) -> Result<Vec<f64>, Error>
    where
        P: std::borrow::Borrow<Vec<f64>> + argmin::core::SyncAlias,
    {
        let points = params.iter().map(|p| p.borrow().clone()).collect();
        Ok(self.shared.batch(points, self.pool))
    }
}

/// Runs an argmin solver until the budget, the stop flag or its own rule ends it.
fn drive<'s, 'a, S, I>(mut solver: S, cost: Cost<'s, 'a>, state: I) -> Result<(), Error>
where
    S: Solver<Cost<'s, 'a>, I>,
    I: State,
{
    let shared = cost.shared;
    let mut problem = Problem::new(cost);
    let (mut state, _) = solver.init(&mut problem, state)?;
    loop {
        if shared.ended() {
            return Ok(());
        }
        if solver.terminate_internal(&state).terminated() {
            shared.end(Ended::Converged);
            return Ok(());
        }
        shared.lock().generation += 1;
        state = solver.next_iter(&mut problem, state)?.0;
    }
}

/// The first simplex: the start and one step of 0.25 along each axis (back when it would
/// leave the box).
fn simplex(start: &[f64]) -> Vec<Vec<f64>> {
    let mut out = vec![start.to_vec()];
    for i in 0..start.len() {
        let mut p = start.to_vec();
        p[i] += if p[i] + 0.25 <= 1.0 { 0.25 } else { -0.25 };
        out.push(p);
    }
    out
}

fn argmin_search(tune: &Tune, shared: &Shared<'_>, pool: &rayon::ThreadPool) -> Result<(), Error> {
    let cost = Cost { shared, pool };
    let d = tune.dims.len();
    match tune.method {
        Method::NelderMead => {
            let nm: NelderMead<Vec<f64>, f64> =
                NelderMead::new(simplex(&tune.start())).with_sd_tolerance(0.0)?;
            drive(nm, cost, IterState::new())
        }
        _ => {
            let pso = ParticleSwarm::new((vec![0.0; d], vec![1.0; d]), swarm_size(d))
                .with_rng_generator(Xoshiro256PlusPlus::seed_from_u64(tune.spec.seed));
            let state: PopulationState<Particle<Vec<f64>, f64>, f64> = PopulationState::new();
            drive(pso, cost, state)
        }
    }
}

/// Lexicographic order of values, key by key.
fn by_values(a: &[f64], b: &[f64]) -> Ordering {
    a.iter()
        .zip(b)
        .map(|(x, y)| x.total_cmp(y))
        .find(|o| o.is_ne())
        .unwrap_or(Ordering::Equal)
}

fn cmaes_search(tune: &Tune, shared: &Shared<'_>, pool: &rayon::ThreadPool) {
    let objective = |u: &cmaes::DVector<f64>| -> f64 {
        match shared.point(u.as_slice()) {
            Some((values, eval, seen)) => {
                shared.lock().pending.push((values, eval));
                seen
            }
            None => {
                shared.lock().cut = true;
                UNEVALUATED
            }
        }
    };
    let options = cmaes::CMAESOptions::new(tune.start(), 0.25)
        .seed(tune.spec.seed)
        .tol_fun(f64::MIN_POSITIVE)
        .tol_fun_hist(f64::MIN_POSITIVE);
    let lambda = options.population_size as u64;
    let mut cma = match options.build(objective) {
        Ok(c) => c,
        Err(e) => return shared.end(Ended::Failed(format!("CMA-ES: {e:?}"))),
    };
    loop {
        if shared.ended() {
            return;
        }
        if shared.evaluated() + lambda > shared.budget {
            return shared.end(Ended::Budget);
        }
        let finished = pool.install(|| cma.next_parallel());
        let (mut done, cut) = {
            let mut s = shared.lock();
            (std::mem::take(&mut s.pending), std::mem::take(&mut s.cut))
        };
        if cut {
            return shared.end(Ended::Stopped);
        }
        done.sort_by(|a, b| by_values(&a.0, &b.0));
        if !shared.commit(done) {
            return;
        }
        shared.lock().generation += 1;
        if finished.is_some() {
            return shared.end(Ended::Converged);
        }
    }
}

/// What [`run`] gives back: every record (the resumed ones first) and how it ended.
#[derive(Debug)]
pub struct SearchOutcome {
    /// Every evaluation, in index order.
    pub records: Vec<Record>,
    /// Why it ended.
    pub ended: Ended,
}

/// Runs the search of `tune` on `jobs` threads until its budget, its convergence or `stop`;
/// `resumed` are the records of the history being continued (they are not run again, nor
/// handed to `sink`, which gets every new record in order).
pub fn run<'a>(
    tune: &'a Tune,
    jobs: usize,
    stop: &'a AtomicBool,
    resumed: &[Record],
    sink: &'a mut Sink<'a>,
) -> SearchOutcome {
    let shared = Shared {
        tune,
        stop,
        budget: tune.spec.budget,
        replay: resumed
            .iter()
            .map(|r| (bits(&r.values), r.eval.clone()))
            .collect(),
        known: resumed.iter().map(|r| r.values.clone()).collect(),
        state: Mutex::new(Progress {
            records: Vec::new(),
            generation: 0,
            ended: None,
            sink,
            pending: Vec::new(),
            cut: false,
        }),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .thread_name(|i| format!("armlab-tune-{i}"))
        .build();
    match pool {
        Err(e) => shared.end(Ended::Failed(format!("cannot start {jobs} threads: {e}"))),
        Ok(pool) => match tune.method {
            Method::Cmaes => cmaes_search(tune, &shared, &pool),
            _ => {
                if let Err(e) = argmin_search(tune, &shared, &pool) {
                    shared.end(Ended::Failed(format!("{}: {e}", tune.method.name())));
                }
            }
        },
    }
    let state = shared.state.into_inner().unwrap_or_else(|e| e.into_inner());
    let mut ended = state.ended.unwrap_or(Ended::Budget);
    if ended != Ended::Stopped
        && !matches!(ended, Ended::Failed(_))
        && (state.records.len() as u64) < resumed.len() as u64
    {
        ended = Ended::Failed("the history holds more evaluations than its search makes".into());
    }
    SearchOutcome {
        records: state.records,
        ended,
    }
}

/// The best feasible record: the least objective, the first of equals.
pub fn best(records: &[Record]) -> Option<&Record> {
    records
        .iter()
        .filter(|r| r.eval.objective.is_some())
        .min_by(|a, b| {
            let (x, y) = (
                a.eval.objective.unwrap_or(f64::INFINITY),
                b.eval.objective.unwrap_or(f64::INFINITY),
            );
            x.total_cmp(&y).then(a.index.cmp(&b.index))
        })
}

//! Runs a plan's runs on a rayon pool and hands their rows back in run-index order.
//!
//! Each of the `jobs` workers takes the next position from one shared counter, so runs start
//! in index order and at most `jobs` are in flight. A worker does not start run p until the
//! rows before p − [`AHEAD`]·`jobs` are written, so the rows finished ahead of the writer (very
//! short runs outpace a file that is flushed per row) are at most that many, held in a small
//! buffer. Memory does not grow with the number of runs: a run keeps only its measures (the
//! Lab's streaming accumulators), never its steps. A stop flag (set by Ctrl-C or SIGTERM) makes the workers take no new run and
//! drop the ones in flight whole; the rows delivered are then a prefix of the order.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Condvar, Mutex, mpsc};
use std::time::Duration;

use super::rows::Row;
use super::shard::Todo;
use super::spec::{Plan, Point};
use crate::sim::{Lab, Scenario};

/// How many rows per worker may be finished ahead of the one the writer waits for.
pub const AHEAD: u64 = 4;

/// Rows written so far, for the workers to wait on (they never run more than the window ahead).
struct Written {
    rows: Mutex<u64>,
    more: Condvar,
}

impl Written {
    fn new() -> Self {
        Written {
            rows: Mutex::new(0),
            more: Condvar::new(),
        }
    }

    /// Waits until run position `p` is within `window` of the rows written, or `halted`.
    fn wait_for(&self, p: u64, window: u64, halted: impl Fn() -> bool) {
        let mut rows = self.rows.lock().unwrap_or_else(|e| e.into_inner());
        while p >= *rows + window && !halted() {
            // Timed: a stop flag set by a signal wakes no one.
            rows = match self.more.wait_timeout(rows, Duration::from_millis(50)) {
                Ok((g, _)) => g,
                Err(e) => e.into_inner().0,
            };
        }
    }

    fn set(&self, n: u64) {
        *self.rows.lock().unwrap_or_else(|e| e.into_inner()) = n;
        self.more.notify_all();
    }
}

/// Steps between two looks at the stop flag inside a run.
const STOP_CHECK_STEPS: u64 = 2048;

/// Runs run `index` of `plan` to its end and returns its row; `None` when `stop` was set
/// meanwhile (the run is dropped whole).
pub fn run_one(plan: &Plan, index: u64, stop: &AtomicBool) -> Option<Row> {
    let point = plan.point(index);
    run_scenario(plan.scenario(&point), point, stop)
}

/// Runs `scenario` (the one of `point`) to its end and returns its row; `None` when `stop` was
/// set meanwhile. The one evaluation of a sweep's run and of a tune's candidate.
pub fn run_scenario(scenario: Scenario, point: Point, stop: &AtomicBool) -> Option<Row> {
    let mut lab = Lab::new(scenario);
    let mut k = 0u64;
    while lab.step().is_some() {
        k += 1;
        if k.is_multiple_of(STOP_CHECK_STEPS) && stop.load(Ordering::Relaxed) {
            return None;
        }
    }
    Some(Row::of_lab(point.index, point.seed, point.values, &lab))
}

/// The rows of todo positions `from..to`: in lanes of `width` (0: the scalar path) where the
/// lane engine takes the span, else run by run; `None` for a run dropped by `stop`.
fn rows_of(
    plan: &Plan,
    todo: &Todo,
    (from, to): (u64, u64),
    width: usize,
    stop: &AtomicBool,
) -> Vec<Option<Row>> {
    if width > 0
        && let Some(rows) = super::lanes::run_span(plan, todo, (from, to), width, stop)
    {
        return rows;
    }
    // As on one run at a time: no run starts once the flag is set.
    (from..to)
        .map(|p| {
            (!stop.load(Ordering::Relaxed))
                .then(|| run_one(plan, todo.index(p), stop))
                .flatten()
        })
        .collect()
}

/// How an execution ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Done {
    /// Rows delivered (a prefix of the todo).
    pub rows: u64,
    /// True when the stop flag ended it before every run ran.
    pub interrupted: bool,
}

/// Runs `todo` of `plan` on `jobs` threads and calls `deliver` with each row in todo order, on
/// the calling thread. An error from `deliver` stops the workers and is returned. `stop` is read
/// between runs (and every few thousand steps within one).
pub fn execute<E>(
    plan: &Plan,
    todo: &Todo,
    jobs: usize,
    stop: &AtomicBool,
    mut deliver: impl FnMut(Row) -> Result<(), E>,
) -> Result<Done, E> {
    let n = todo.len();
    let jobs = jobs.clamp(1, n.clamp(1, 1024) as usize);
    let next = AtomicU64::new(0);
    // Runs are taken `span` at a time: one on the scalar path, L for the lane engine.
    let (width, span) = super::lanes::width_and_span();
    let window = AHEAD * jobs as u64 * span;
    let written = Written::new();
    let abort = AtomicBool::new(false);
    let halted = || stop.load(Ordering::Relaxed) || abort.load(Ordering::Relaxed);
    let (tx, rx) = mpsc::channel::<(u64, Option<Row>)>();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .thread_name(|i| format!("armlab-sweep-{i}"))
        .build();
    let mut delivered = 0u64;
    let mut error = None;
    let worker = |tx: mpsc::Sender<(u64, Option<Row>)>| loop {
        if halted() {
            break;
        }
        let p = next.fetch_add(span, Ordering::Relaxed);
        if p >= n {
            break;
        }
        let end = (p + span).min(n);
        written.wait_for(end - 1, window, halted);
        // A run (span) in flight when the stop flag is set is dropped whole, a finished one kept.
        let rows = (!halted()).then(|| rows_of(plan, todo, (p, end), width, stop));
        for (q, row) in (p..).zip(rows.into_iter().flatten()) {
            let dropped = row.is_none();
            if tx.send((q, row)).is_err() || dropped {
                return;
            }
        }
    };
    std::thread::scope(|s| {
        {
            let tx = tx;
            let worker = &worker;
            s.spawn(move || match &pool {
                Ok(pool) => {
                    pool.broadcast(|_| worker(tx.clone()));
                }
                // No pool (thread creation refused): run on this one thread.
                Err(_) => worker(tx),
            });
        }
        let mut pending: BTreeMap<u64, Row> = BTreeMap::new();
        for (p, row) in rx.iter() {
            let Some(row) = row else { continue };
            pending.insert(p, row);
            while let Some(row) = pending.remove(&delivered) {
                if let Err(e) = deliver(row) {
                    abort.store(true, Ordering::Relaxed);
                    error = Some(e);
                    break;
                }
                delivered += 1;
                written.set(delivered);
            }
            if error.is_some() {
                break;
            }
        }
    });
    match error {
        Some(e) => Err(e),
        None => Ok(Done {
            rows: delivered,
            interrupted: delivered < n,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::shard::Shard;

    #[test]
    fn shards_cover_every_run_once() {
        let total = 23;
        let mut all: Vec<u64> = (0..4)
            .flat_map(|i| {
                Todo::of(total, Some(Shard { index: i, count: 4 }))
                    .indices()
                    .collect::<Vec<_>>()
            })
            .collect();
        all.sort();
        assert_eq!(all, (0..total).collect::<Vec<_>>());
        let t = Todo::of(10, Some(Shard { index: 3, count: 4 }));
        assert_eq!(t.indices().collect::<Vec<_>>(), [3, 7]);
        assert_eq!(t.skip(1).indices().collect::<Vec<_>>(), [7]);
        assert!(t.skip(2).is_empty());
        assert_eq!(Todo::of(0, None).len(), 0);
    }
}

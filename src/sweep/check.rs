//! The rows of a sweep's file held to its plan ([`Expect`]): `--resume`, `sweep merge`,
//! `figures --sweep` and the workbench's map read a file's rows through here, so a row of
//! another sweep, a changed seed or varied value, a run past the plan, a run listed twice or
//! one missing is refused, with its line, instead of being counted.

use super::error::RowError;
use super::rows::Row;
use super::shard::Todo;
use super::spec::{Plan, Spec};
use super::{SweepMeta, shard_text};
use crate::schema::Key;
use crate::sim::Scenario;

/// What the next rows of a file must be: the runs of its shard (of the whole sweep, without
/// one) in order from the first, each with the seed and the varied values its index gives.
#[derive(Clone, Debug)]
pub struct Expect {
    spec: Spec,
    nominal: Vec<f64>,
    todo: Todo,
    keys: Vec<String>,
    shard: String,
    runs: u64,
    /// Rows accepted so far.
    seen: u64,
}

impl Expect {
    /// The rows of `plan`'s runs `todo`.
    pub fn of_plan(plan: &Plan, todo: Todo) -> Expect {
        Expect {
            spec: plan.spec.clone(),
            nominal: plan.nominal().to_vec(),
            todo,
            keys: plan.columns().keys,
            shard: String::new(),
            runs: plan.total(),
            seen: 0,
        }
    }

    /// The rows the sweep of sidecar `meta` writes into its file (its shard's runs). The
    /// error says what in the sidecar does not make a plan.
    pub fn of_meta(meta: &SweepMeta) -> Result<Expect, String> {
        let base: Scenario = serde_json::from_value(meta.base.clone())
            .map_err(|e| format!("its base preset: {e}"))?;
        let mut nominal = Vec::with_capacity(meta.spec.dist.len());
        for d in &meta.spec.dist {
            let key = Key::parse(&d.key).map_err(|e| format!("--dist {}: {e}", d.arg))?;
            nominal.push(key.number(&base).unwrap_or(f64::NAN));
        }
        let keys = meta.layout().map_err(|e| format!("its columns: {e}"))?.keys;
        Ok(Expect {
            spec: meta.spec.clone(),
            nominal,
            todo: Todo::of(meta.runs, meta.shard),
            keys,
            shard: meta.shard.map_or_else(String::new, |s| shard_text(Some(s))),
            runs: meta.runs,
            seen: 0,
        })
    }

    /// Rows the file may hold: its shard's runs.
    pub fn len(&self) -> u64 {
        self.todo.len()
    }

    /// True when the file's shard has no run.
    pub fn is_empty(&self) -> bool {
        self.todo.is_empty()
    }

    /// Rows accepted so far.
    pub fn seen(&self) -> u64 {
        self.seen
    }

    /// Accepts `row` when it is the next run due, as the plan makes it; else says why not.
    pub fn check(&mut self, row: &Row) -> Result<(), RowError> {
        let run = row.index;
        let due = (self.seen < self.todo.len()).then(|| self.todo.index(self.seen));
        if run >= self.runs {
            return Err(RowError::Beyond {
                run,
                runs: self.runs,
            });
        }
        if self.todo.step > 1 && run % self.todo.step != self.todo.first {
            return Err(RowError::NotOfShard {
                run,
                shard: self.shard.clone(),
            });
        }
        match due {
            Some(d) if run == d => {}
            Some(d) if run > d => return Err(RowError::Missing { run, due: d }),
            _ => return Err(RowError::Again { run }),
        }
        let want = self.spec.point(&self.nominal, run);
        if row.seed != want.seed {
            return Err(RowError::Seed {
                run,
                got: row.seed,
                want: want.seed,
            });
        }
        for ((key, &got), &want) in self.keys.iter().zip(&row.values).zip(&want.values) {
            if got.to_bits() != want.to_bits() && got != want {
                return Err(RowError::Value {
                    run,
                    key: key.clone(),
                    got,
                    want,
                });
            }
        }
        self.seen += 1;
        Ok(())
    }
}

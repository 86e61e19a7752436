//! Which runs of a sweep one process does: all of them, or one shard (`--shard I/N`: the runs
//! whose index is ≡ I (mod N)), as an arithmetic sequence of run indices.

use std::fmt;

use serde::{Deserialize, Serialize};

use super::error::ArgError;

/// `--shard I/N`: the runs whose index is ≡ I (mod N).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shard {
    /// I, 0 ≤ I < N.
    pub index: u64,
    /// N ≥ 1.
    pub count: u64,
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    /// Parses `I/N` (0 ≤ I < N). The error is the message after `--shard I/N: `.
    pub fn parse(text: &str) -> Result<Shard, ArgError> {
        let (i, n) = text
            .split_once('/')
            .ok_or(ArgError::Refused("expected I/N, e.g. 0/4".into()))?;
        let (i, n): (u64, u64) = match (i.trim().parse(), n.trim().parse()) {
            (Ok(i), Ok(n)) => (i, n),
            _ => return Err("expected I/N with whole numbers, e.g. 0/4".into()),
        };
        if n == 0 || i >= n {
            return Err(format!("expected 0 <= I < N (got I = {i}, N = {n})").into());
        }
        Ok(Shard { index: i, count: n })
    }
}

/// The runs to do, in order: `first`, `first + step`, … below `end`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Todo {
    /// The first run index.
    pub first: u64,
    /// The distance between two runs (a shard's count).
    pub step: u64,
    /// One past the last run index of the sweep.
    pub end: u64,
}

impl Todo {
    /// Every run of a sweep of `total` runs, or one shard of them.
    pub fn of(total: u64, shard: Option<Shard>) -> Todo {
        match shard {
            Some(s) => Todo {
                first: s.index,
                step: s.count,
                end: total,
            },
            None => Todo {
                first: 0,
                step: 1,
                end: total,
            },
        }
    }

    /// Runs in it.
    pub fn len(&self) -> u64 {
        if self.first >= self.end {
            0
        } else {
            (self.end - self.first).div_ceil(self.step)
        }
    }

    /// True when it has no run.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The run index at position `pos`.
    pub fn index(&self, pos: u64) -> u64 {
        self.first + pos * self.step
    }

    /// The same runs without the first `n`.
    pub fn skip(&self, n: u64) -> Todo {
        Todo {
            first: self.first.saturating_add(n.saturating_mul(self.step)),
            ..*self
        }
    }

    /// The run indices, in order.
    pub fn indices(&self) -> impl Iterator<Item = u64> + '_ {
        (0..self.len()).map(|p| self.index(p))
    }
}

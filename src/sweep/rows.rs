//! One CSV row per run: its index, its seed, the value of every varied key, then per
//! controller and joint msse, mse, msat, ts, clamped steps and tv, and the controller's status.
//!
//! ```text
//! run,seed,plant.m2,disturbance.b,fuzzy_fnn_msse1_rad,fuzzy_fnn_mse1_rad2,fuzzy_fnn_msat1_n2m2,
//!   fuzzy_fnn_ts1_s,fuzzy_fnn_clamped1,fuzzy_fnn_tv1_nm,fuzzy_fnn_msse2_rad,…,fuzzy_fnn_status,
//!   fuzzy_fnn_diverged_t_s,fuzzy_fnn_cause,computed_torque_msse1_rad,…
//! ```
//!
//! Files written before tv was measured (no `_tv1_nm` columns) are still read: their tv is n/a.
//!
//! Numbers are written in their shortest round-trip form (as `armlab run --json` prints them),
//! so a value read back is the same f64. A measure that is undefined (a diverged controller) is
//! an empty field; `status` is `ok`, `diverged` (with the time and cause of the divergence) or
//! `overflow` (the measures that are not finite numbers in the cause field).

use std::fs::File;
use std::io::{Read as _, Seek as _, SeekFrom};
use std::path::Path;

use super::error::{FileError, RowError, SweepError};
use crate::preset::{Bounded, SWEEP_CSV, open_limited};
use crate::sim::{ByController, ControllerKind, Lab, RunStatus};

/// How one controller's run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum RowStatus {
    /// Ran to the end.
    Ok,
    /// Stopped at `t_s` for `cause`.
    Diverged {
        /// Time of the failing step (s).
        t_s: f64,
        /// Why, in words.
        cause: String,
    },
    /// Ran to the end, but these measures are not finite numbers (`msat[1], msat[2]`): what
    /// `armlab run` reports as `OVERFLOW` with status 3.
    Overflow {
        /// The measures, as `run` names them.
        measures: String,
    },
}

/// One controller's measures in one run; `None` is "n/a".
#[derive(Clone, Debug, PartialEq)]
pub struct RowOutcome {
    /// msse per joint (rad).
    pub msse: [Option<f64>; 2],
    /// mse per joint (rad²).
    pub mse: [Option<f64>; 2],
    /// msat per joint (N²·m²).
    pub msat: [Option<f64>; 2],
    /// Settling time per joint (s).
    pub ts: [Option<f64>; 2],
    /// Clamped steps per joint.
    pub clamped: [u64; 2],
    /// Mean |τ(k) − τ(k − 1)| of the applied torque per joint (N·m).
    pub tv: [Option<f64>; 2],
    /// Ok or diverged.
    pub status: RowStatus,
}

impl RowOutcome {
    /// The outcome of a controller whose run ended with measures `m`, `clamped` steps and
    /// `status` after `samples` samples.
    pub fn of(
        m: [crate::sim::metrics::JointMeasures; 2],
        clamped: [u64; 2],
        status: RunStatus,
        samples: u64,
    ) -> RowOutcome {
        RowOutcome {
            msse: [m[0].msse, m[1].msse],
            mse: [m[0].mse, m[1].mse],
            msat: [m[0].msat, m[1].msat],
            ts: [m[0].ts, m[1].ts],
            clamped,
            tv: [m[0].tv, m[1].tv],
            status: match status {
                RunStatus::Ok => overflowed(&m, samples),
                RunStatus::Diverged { t_s, cause } => RowStatus::Diverged {
                    t_s,
                    cause: cause.to_string(),
                },
            },
        }
    }

    /// True when the controller diverged.
    pub fn diverged(&self) -> bool {
        matches!(self.status, RowStatus::Diverged { .. })
    }
}

/// `Ok`, or `Overflow` naming the measures of a run with samples that are not finite numbers
/// (as the report does for `armlab run`).
fn overflowed(m: &[crate::sim::metrics::JointMeasures; 2], samples: u64) -> RowStatus {
    let mut bad = Vec::new();
    if samples > 0 {
        for (name, v) in [
            ("msse", [m[0].msse, m[1].msse]),
            ("mse", [m[0].mse, m[1].mse]),
            ("msat", [m[0].msat, m[1].msat]),
        ] {
            for j in 0..2 {
                if !v[j].is_some_and(f64::is_finite) {
                    bad.push(format!("{name}[{}]", j + 1));
                }
            }
        }
    }
    if bad.is_empty() {
        RowStatus::Ok
    } else {
        RowStatus::Overflow {
            measures: bad.join(", "),
        }
    }
}

/// One run's row.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Run index.
    pub index: u64,
    /// The run's seed.
    pub seed: u64,
    /// The varied keys' values, in column order.
    pub values: Vec<f64>,
    /// Per controller.
    pub results: ByController<RowOutcome>,
}

impl Row {
    /// The row of a finished `lab`.
    pub fn of_lab(index: u64, seed: u64, values: Vec<f64>, lab: &Lab) -> Row {
        let results = ByController::from_kinds(lab.kinds(), |k| {
            let samples = lab.run(k).map_or(0, |r| r.samples());
            RowOutcome::of(
                lab.measures(k),
                lab.clamped_steps(k),
                lab.status(k),
                samples,
            )
        });
        Row {
            index,
            seed,
            values,
            results,
        }
    }

    /// True when any controller diverged.
    pub fn any_diverged(&self) -> bool {
        self.results.values().any(RowOutcome::diverged)
    }
}

/// The measures of a row, per joint, with their column stems and units.
const MEASURES: [(&str, &str); 4] = [
    ("msse", "rad"),
    ("mse", "rad2"),
    ("msat", "n2m2"),
    ("ts", "s"),
];

/// Fields per controller without tv: five per joint, then status, time and cause.
const PER_CONTROLLER: usize = 13;

/// The columns of a sweep's CSV.
#[derive(Clone, Debug, PartialEq)]
pub struct Columns {
    /// The varied keys' paths.
    pub keys: Vec<String>,
    /// Per key: whether it holds whole numbers.
    pub whole: Vec<bool>,
    /// The controllers, in display order.
    pub kinds: Vec<ControllerKind>,
    /// Whether each joint has a tv column (after its clamped count): every sweep armlab runs
    /// now; false for a file written before tv was measured.
    pub tv: bool,
}

impl Columns {
    /// Fields per joint: msse, mse, msat, ts, clamped, and tv when measured.
    fn per_joint(&self) -> usize {
        5 + usize::from(self.tv)
    }

    /// Fields per controller: the joints', then status, time and cause.
    fn per_controller(&self) -> usize {
        2 * self.per_joint() + 3
    }

    /// The header row.
    pub fn header(&self) -> Vec<String> {
        let mut h = vec!["run".to_string(), "seed".to_string()];
        h.extend(self.keys.iter().cloned());
        for k in &self.kinds {
            let c = k.key();
            for j in 1..=2 {
                for (m, unit) in MEASURES {
                    h.push(format!("{c}_{m}{j}_{unit}"));
                }
                h.push(format!("{c}_clamped{j}"));
                if self.tv {
                    h.push(format!("{c}_tv{j}_nm"));
                }
            }
            h.push(format!("{c}_status"));
            h.push(format!("{c}_diverged_t_s"));
            h.push(format!("{c}_cause"));
        }
        h
    }

    /// The columns a header names (the inverse of [`Columns::header`]).
    pub fn from_header(h: &[String]) -> Result<Columns, RowError> {
        let bad = || RowError::NotASweepHeader;
        if h.len() < 2 || h[0] != "run" || h[1] != "seed" {
            return Err(bad());
        }
        let first_measure = h
            .iter()
            .position(|c| c.ends_with("_msse1_rad"))
            .ok_or_else(bad)?;
        let keys: Vec<String> = h[2..first_measure].to_vec();
        let rest = &h[first_measure..];
        let tv = rest.get(5).is_some_and(|c| c.ends_with("_tv1_nm"));
        let per = PER_CONTROLLER + 2 * usize::from(tv);
        if !rest.len().is_multiple_of(per) {
            return Err(bad());
        }
        let kinds = rest
            .chunks(per)
            .map(|c| {
                let name = c[0].strip_suffix("_msse1_rad").ok_or_else(bad)?;
                ControllerKind::from_key(name).ok_or_else(bad)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let whole = keys
            .iter()
            .map(|k| {
                crate::schema::Key::parse(k)
                    .is_ok_and(|k| k.param.shape == crate::schema::Shape::Count)
            })
            .collect();
        let c = Columns {
            keys,
            whole,
            kinds,
            tv,
        };
        if c.header() != h {
            return Err(bad());
        }
        Ok(c)
    }

    /// `base` followed by `KEY=VALUE` for every varied key of a row with `values`: the `--set`
    /// arguments of `armlab run` for that row.
    pub fn set_args(&self, mut base: Vec<String>, values: &[f64]) -> Vec<String> {
        for ((k, &w), &v) in self.keys.iter().zip(&self.whole).zip(values) {
            base.push(format!("{k}={}", format_number(w, v)));
        }
        base
    }

    /// The fields of `row`, in header order.
    pub fn fields(&self, row: &Row) -> Vec<String> {
        let mut b = ryu::Buffer::new();
        let mut num = |v: f64| b.format(v).to_string();
        let mut f = vec![row.index.to_string(), row.seed.to_string()];
        for (i, &v) in row.values.iter().enumerate() {
            f.push(format_number(
                self.whole.get(i).copied().unwrap_or(false),
                v,
            ));
        }
        for &k in &self.kinds {
            let Some(o) = row.results.get(k) else {
                f.extend(std::iter::repeat_n(String::new(), self.per_controller()));
                continue;
            };
            for j in 0..2 {
                for m in [o.msse[j], o.mse[j], o.msat[j], o.ts[j]] {
                    f.push(m.map(&mut num).unwrap_or_default());
                }
                f.push(o.clamped[j].to_string());
                if self.tv {
                    f.push(o.tv[j].map(&mut num).unwrap_or_default());
                }
            }
            match &o.status {
                RowStatus::Ok => f.extend(["ok".to_string(), String::new(), String::new()]),
                RowStatus::Diverged { t_s, cause } => {
                    f.extend(["diverged".to_string(), num(*t_s), cause.clone()])
                }
                RowStatus::Overflow { measures } => {
                    f.extend(["overflow".to_string(), String::new(), measures.clone()])
                }
            }
        }
        f
    }

    /// Parses one record. The error says which field is wrong.
    pub fn parse(&self, rec: &csv::StringRecord) -> Result<Row, RowError> {
        let per = self.per_controller();
        let want = 2 + self.keys.len() + per * self.kinds.len();
        if rec.len() != want {
            return Err(RowError::Fields {
                got: rec.len(),
                want,
            });
        }
        let r = CsvFields(rec);
        let index = r.int(0)?;
        let seed = r.int(1)?;
        let values = (0..self.keys.len())
            .map(|i| r.num(2 + i))
            .collect::<Result<Vec<_>, _>>()?;
        let mut results = ByController::new();
        for (n, &k) in self.kinds.iter().enumerate() {
            results.insert(k, self.outcome(&r, 2 + self.keys.len() + n * per)?);
        }
        Ok(Row {
            index,
            seed,
            values,
            results,
        })
    }

    /// One controller's outcome from the fields of record `r` from `b` on.
    fn outcome(&self, r: &CsvFields<'_>, b: usize) -> Result<RowOutcome, RowError> {
        let mut o = RowOutcome {
            msse: [None; 2],
            mse: [None; 2],
            msat: [None; 2],
            ts: [None; 2],
            clamped: [0; 2],
            tv: [None; 2],
            status: RowStatus::Ok,
        };
        for j in 0..2 {
            let c = b + self.per_joint() * j;
            o.msse[j] = r.opt(c)?;
            o.mse[j] = r.opt(c + 1)?;
            o.msat[j] = r.opt(c + 2)?;
            o.ts[j] = r.opt(c + 3)?;
            o.clamped[j] = r.int(c + 4)?;
            if self.tv {
                o.tv[j] = r.opt(c + 5)?;
            }
        }
        let s = b + 2 * self.per_joint();
        o.status = match r.field(s) {
            "ok" => RowStatus::Ok,
            "diverged" => RowStatus::Diverged {
                t_s: r.num(s + 1)?,
                cause: r.field(s + 2).to_string(),
            },
            "overflow" => RowStatus::Overflow {
                measures: r.field(s + 2).to_string(),
            },
            other => {
                return Err(RowError::Status {
                    field: s + 1,
                    text: other.to_string(),
                });
            }
        };
        Ok(o)
    }
}

/// The fields of one CSV record, read by position; errors name the field (1-based).
struct CsvFields<'a>(&'a csv::StringRecord);

impl CsvFields<'_> {
    fn field(&self, i: usize) -> &str {
        self.0.get(i).unwrap_or("")
    }

    fn int(&self, i: usize) -> Result<u64, RowError> {
        self.field(i).parse().map_err(|_| RowError::NotWhole {
            field: i + 1,
            text: self.field(i).to_string(),
        })
    }

    fn num(&self, i: usize) -> Result<f64, RowError> {
        self.field(i).parse().map_err(|_| RowError::NotNumber {
            field: i + 1,
            text: self.field(i).to_string(),
        })
    }

    fn opt(&self, i: usize) -> Result<Option<f64>, RowError> {
        if self.field(i).is_empty() {
            Ok(None)
        } else {
            self.num(i).map(Some)
        }
    }
}

/// A varied value as the CSV and `--set` write it: a whole number for a key of whole numbers,
/// else the shortest text that reads back to the same f64.
pub fn format_number(whole: bool, v: f64) -> String {
    if whole && v.fract() == 0.0 && v >= 0.0 {
        format!("{}", v as u64)
    } else {
        ryu::Buffer::new().format(v).to_string()
    }
}

/// A CSV writer for sweep rows (no header of its own; quoting only where needed).
pub fn csv_writer<W: std::io::Write>(w: W) -> csv::Writer<W> {
    csv::WriterBuilder::new().has_headers(false).from_writer(w)
}

/// A CSV reader for sweep files (the header is read as a row).
pub fn csv_reader<R: std::io::Read>(r: R) -> csv::Reader<R> {
    csv::ReaderBuilder::new().has_headers(false).from_reader(r)
}

/// The most bytes a sweep CSV of `rows` rows in `columns` is read to: 64 bytes a field (a
/// number takes at most 24, a divergence's cause about 50), its header included.
pub fn csv_limit(columns: &Columns, rows: u64) -> u64 {
    let per_row = 64 * (columns.header().len() as u64 + 1);
    rows.saturating_add(1).saturating_mul(per_row)
}

/// Opens the sweep CSV at `path` to read it, through the one reading path
/// ([`crate::preset::open_limited`]: a regular file, at most [`csv_limit`] bytes for `rows` rows).
pub fn open_csv(path: &Path, columns: &Columns, rows: u64) -> Result<Bounded, SweepError> {
    open_limited(path, csv_limit(columns, rows), SWEEP_CSV)
        .map_err(|e| SweepError::file(path, FileError::Open(e)))
}

/// Reads a sweep CSV of at most `rows` rows whose header must be `columns`', and calls `f`
/// on every row, in file order (which holds them to the plan: [`super::check::Expect`]).
/// Errors name the file and line.
pub fn for_each_row(
    path: &Path,
    columns: &Columns,
    rows: u64,
    f: impl FnMut(Row) -> Result<(), RowError>,
) -> Result<(), SweepError> {
    let file = open_csv(path, columns, rows)?;
    for_each_record(
        &path.display().to_string(),
        std::io::BufReader::new(file),
        columns,
        f,
    )
    .map(|_| ())
}

/// [`for_each_row`] over any reader, without a plan to hold the rows to; `name` names it in
/// errors. Returns the byte offset just past the last record (its line end included; blank
/// lines after it not).
pub fn for_each_record<R: std::io::Read>(
    name: &str,
    reader: R,
    columns: &Columns,
    mut f: impl FnMut(Row) -> Result<(), RowError>,
) -> Result<u64, SweepError> {
    let mut rd = csv_reader(reader);
    let mut rec = csv::StringRecord::new();
    let at = |line: u64, problem: RowError| SweepError::Line {
        file: name.into(),
        line,
        problem,
    };
    let mut line = 0;
    let mut end = 0;
    let header = columns.header();
    while rd
        .read_record(&mut rec)
        .map_err(|e| at(line + 1, RowError::Csv(e)))?
    {
        line = rec.position().map_or(line + 1, csv::Position::line);
        end = rd.position().byte();
        if rec.position().is_some_and(|p| p.record() == 0) {
            if rec.iter().ne(header.iter().map(String::as_str)) {
                return Err(at(line, RowError::OtherHeader));
            }
            continue;
        }
        let row = columns.parse(&rec).map_err(|e| at(line, e))?;
        f(row).map_err(|e| at(line, e))?;
    }
    if end == 0 {
        return Err(SweepError::file(name, FileError::Empty));
    }
    Ok(end)
}

/// Prepares the sweep CSV `file` (at `path`, open for reading and writing, locked, of at most
/// `rows` rows) for `--resume`: checks the header and each row with `check` (the first runs of
/// the plan: [`super::check::Expect`]), then cuts a last line left incomplete (a killed process)
/// and blank lines after the last row, and returns how many rows there are. Nothing is cut
/// when a check fails.
pub fn scan_for_resume(
    file: &mut File,
    path: &Path,
    columns: &Columns,
    rows: u64,
    mut check: impl FnMut(&Row) -> Result<(), RowError>,
) -> Result<u64, SweepError> {
    let io = |e: std::io::Error| SweepError::file(path, FileError::Io(e));
    let len = file.metadata().map_err(io)?.len();
    let limit = csv_limit(columns, rows);
    if len > limit {
        return Err(SweepError::file(
            path,
            FileError::Open(crate::preset::ReadError::TooLarge {
                len,
                limit,
                what: SWEEP_CSV.into(),
            }),
        ));
    }
    // The end of the last complete line.
    let mut end = len;
    let mut buf = [0u8; 4096];
    while end > 0 {
        let start = end.saturating_sub(buf.len() as u64);
        let n = (end - start) as usize;
        file.seek(SeekFrom::Start(start)).map_err(io)?;
        file.read_exact(&mut buf[..n]).map_err(io)?;
        if let Some(p) = buf[..n].iter().rposition(|&b| b == b'\n') {
            end = start + p as u64 + 1;
            break;
        }
        end = start;
    }
    if end == 0 {
        return Err(SweepError::file(path, FileError::NoHeader));
    }
    file.seek(SeekFrom::Start(0)).map_err(io)?;
    let name = path.display().to_string();
    let reader = std::io::BufReader::new((&*file).take(end));
    let mut n = 0;
    let keep = for_each_record(&name, reader, columns, |row| {
        check(&row)?;
        n += 1;
        Ok(())
    })?;
    if keep < len {
        file.set_len(keep).map_err(io)?;
    }
    file.seek(SeekFrom::End(0)).map_err(io)?;
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cols() -> Columns {
        Columns {
            keys: vec!["plant.m2".into(), "fnn.p".into()],
            whole: vec![false, true],
            kinds: ControllerKind::PAPER.to_vec(),
            tv: true,
        }
    }

    fn row(i: u64) -> Row {
        let mut results = ByController::new();
        results.insert(
            ControllerKind::FuzzyFnn,
            RowOutcome {
                msse: [Some(1.25e-4), Some(0.1)],
                mse: [Some(3.0), None],
                msat: [Some(2800.5), Some(1.0 / 3.0)],
                ts: [Some(1.5), Some(0.0)],
                clamped: [3, 0],
                tv: [Some(0.25), None],
                status: RowStatus::Ok,
            },
        );
        results.insert(
            ControllerKind::ComputedTorque,
            RowOutcome {
                msse: [None; 2],
                mse: [None; 2],
                msat: [None; 2],
                ts: [None; 2],
                clamped: [1, 2],
                tv: [None; 2],
                status: RowStatus::Diverged {
                    t_s: 0.001,
                    cause: "joint 1 speed 1.2e3 rad/s exceeds 1e3 rad/s, or \"so\"".into(),
                },
            },
        );
        Row {
            index: i,
            seed: u64::MAX - i,
            values: vec![0.1 + 0.2, 3.0],
            results,
        }
    }

    #[test]
    fn rows_round_trip_through_csv() {
        let c = cols();
        let mut w = csv_writer(Vec::new());
        w.write_record(c.header()).unwrap();
        w.write_record(c.fields(&row(4))).unwrap();
        let bytes = w.into_inner().unwrap();
        let text = String::from_utf8(bytes.clone()).unwrap();
        assert!(text.starts_with("run,seed,plant.m2,fnn.p,fuzzy_fnn_msse1_rad,"));
        assert!(text.contains(",0.30000000000000004,3,"), "{text}");
        let mut rd = csv_reader(&bytes[..]);
        let recs: Vec<csv::StringRecord> = rd.records().map(Result::unwrap).collect();
        let h: Vec<String> = recs[0].iter().map(String::from).collect();
        assert_eq!(Columns::from_header(&h).unwrap(), c);
        assert_eq!(c.parse(&recs[1]).unwrap(), row(4));
    }

    #[test]
    fn a_file_written_before_tv_reads_with_tv_na() {
        let old = Columns {
            tv: false,
            ..cols()
        };
        let h = old.header();
        assert!(!h.iter().any(|c| c.contains("_tv")), "{h:?}");
        assert_eq!(h.len() + 4, cols().header().len());
        assert_eq!(Columns::from_header(&h).unwrap(), old);
        let fields = old.fields(&row(2));
        let back = old.parse(&csv::StringRecord::from(fields)).unwrap();
        let mut want = row(2);
        for (_, o) in want.results.iter_mut() {
            o.tv = [None; 2];
        }
        assert_eq!(back, want);
    }

    #[test]
    fn bad_fields_are_named() {
        let c = cols();
        let mut f = c.fields(&row(0));
        f[2] = "x".into();
        let e = c
            .parse(&csv::StringRecord::from(f))
            .unwrap_err()
            .to_string();
        assert!(e.contains("field 3"), "{e}");
        assert!(c.parse(&csv::StringRecord::from(vec!["1"])).is_err());
        assert!(Columns::from_header(&["run".to_string()]).is_err());
    }
}

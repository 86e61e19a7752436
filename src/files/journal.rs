//! Recorded sessions: what changed in a run and at which step, so that the run can be replayed
//! bit for bit, headless or live.
//!
//! A journal is JSON lines. The first line is the header, with the base preset whole:
//!
//! ```text
//! {"armlab_journal":1,"armlab_version":"0.1.0","source":"case1-m2-3 (built-in)","stem":"case1-m2-3","preset":{…}}
//! ```
//!
//! then one line per event, each with the step k (0-based, since the run's last reset) at which
//! it took effect, that is, before step k was computed:
//!
//! ```text
//! {"k":2500,"set":"fuzzy.gu=330"}          a parameter change (`--set` syntax, exact values)
//! {"k":4000,"set":"fnn.enabled=false"}     the compensator switched off
//! {"k":5000,"reset":true}                  back to t = 0 (k counts from 0 again)
//! {"k":6000,"export":"case1-m2-3-tuned"}   an `e` export of steps 0..k−1 (a marker)
//! {"k":9000,"open":{…}}                    another preset opened (its scenario whole)
//! {"k":9500,"end":true}                    the session ended here
//! ```
//!
//! The same [`apply`] serves the workbench (its own changes, and `tui --replay`) and `armlab
//! replay`, so the three compute the same run.
//!
//! A preset that imports its fuzzy controller (`[fuzzy] file`) is recorded with the file's
//! absolute path, not its system: [`Journal::parse`] reads the file again
//! ([`crate::preset::read_fuzzy`]), so a replay needs it where it was.

use serde::{Deserialize, Serialize};

use crate::preset::{FuzzyError, Invalid, SetError};
use crate::schema::{Override, OverrideError};
use crate::sim::{Lab, Scenario};

/// The journal format's version.
pub const VERSION: u32 = 1;

/// Why a journal cannot be read or replayed.
#[derive(Debug, thiserror::Error)]
pub enum JournalError {
    /// A line that is not what a journal holds there: `line 3: …`.
    #[error("line {line}: {problem}")]
    Line {
        /// 1-based.
        line: usize,
        /// What is wrong with it.
        problem: LineError,
    },
    /// A change that does not apply: `plant.m2=-1: plant.m2: must be > 0 …`.
    #[error("{set}: {source}")]
    Set {
        /// The change, `KEY=VALUE`.
        set: String,
        /// Why.
        source: SetError,
    },
    /// Another preset opened at step `k`, invalid.
    #[error("open at k = {k}: {invalid}")]
    Open {
        /// The step.
        k: u64,
        /// The first invalid key.
        invalid: Invalid,
    },
}

/// What is wrong with a line of a journal ([`JournalError::Line`]).
#[derive(Debug, thiserror::Error)]
pub enum LineError {
    /// No line at all.
    #[error("empty journal")]
    Empty,
    /// The first line is not a header.
    #[error("not a journal header: {0}")]
    Header(serde_json::Error),
    /// A header of another version of the format.
    #[error("journal version {0} (this armlab reads {VERSION})")]
    Version(u32),
    /// The header's preset names a fuzzy controller file that cannot be used.
    #[error("the preset: {0}")]
    PresetFile(FuzzyError),
    /// The header's preset is invalid.
    #[error("the preset: {0}")]
    PresetInvalid(Invalid),
    /// A line that is no entry.
    #[error("{0}")]
    Entry(serde_json::Error),
    /// A preset opened names a fuzzy controller file that cannot be used.
    #[error("the preset opened: {0}")]
    OpenedFile(FuzzyError),
    /// A change that does not parse: `plant.mass=3: unknown key plant.mass`.
    #[error("{set}: {source}")]
    Set {
        /// The change, `KEY=VALUE`.
        set: String,
        /// Why.
        source: OverrideError,
    },
    /// A change of a key the workbench cannot change during a run (not tunable live: the
    /// sample time, the FNN's size, the controllers, the fuzzy labels …), which it never
    /// records.
    #[error(
        "{set}: {key} is not tunable during a run (the workbench never records it; only the \
         keys schema.md marks \"tunable live\" change in a journal)"
    )]
    NotLive {
        /// The change, `KEY=VALUE`.
        set: String,
        /// The key.
        key: String,
    },
    /// A step count lower than the one before it, within one run.
    #[error(
        "k = {k} after k = {before}: steps only go forward (a reset or an open starts them \
         again from 0)"
    )]
    Backwards {
        /// The entry's step.
        k: u64,
        /// The step of the entry before it.
        before: u64,
    },
    /// A stem that is no plain file name (exports and saved presets are named after it).
    #[error("stem {stem:?}: {why} (the stem names the files an export writes in its folder)")]
    Stem {
        /// The stem.
        stem: String,
        /// What is wrong with it.
        why: &'static str,
    },
}

/// The first line of a journal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// The format version ([`VERSION`]).
    pub armlab_journal: u32,
    /// The armlab that wrote it.
    pub armlab_version: String,
    /// How the preset was named.
    pub source: String,
    /// The preset's stem.
    pub stem: String,
    /// The base preset, resolved.
    pub preset: Scenario,
}

/// One event and the step it took effect at.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    /// Steps taken when it took effect (since the last reset or open).
    pub k: u64,
    /// What happened.
    #[serde(flatten)]
    pub event: Event,
}

/// What happened at a step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Event {
    /// A parameter set, as `KEY=VALUE` (`--set` syntax).
    Set(String),
    /// Back to t = 0 with the current parameters.
    Reset(bool),
    /// An export of the steps so far, under this stem: the files actually written, recorded
    /// once they are in place (informational; a replay does not export).
    Export(String),
    /// Another preset opened.
    Open(Box<Scenario>),
    /// The session ended.
    End(bool),
}

impl Entry {
    /// A `KEY=VALUE` change at step `k`.
    pub fn set(k: u64, key: &str, value: &str) -> Entry {
        Entry {
            k,
            event: Event::Set(format!("{key}={value}")),
        }
    }
}

/// A parsed journal.
#[derive(Clone, Debug, PartialEq)]
pub struct Journal {
    /// The header.
    pub header: Header,
    /// The events, in order.
    pub entries: Vec<Entry>,
    /// The line left incomplete at the end (a full disk, a hard kill), when there is one: the
    /// journal holds the events before it.
    pub cut: Option<usize>,
}

/// The largest journal read (a journal holds its preset and one short line per change).
pub const MAX_JOURNAL_BYTES: u64 = 64 << 20;

/// What [`crate::preset::read_text_limited`] calls a journal in its messages.
pub const JOURNAL: &str = "a journal";

/// A journal's text, read through the one reading path (a regular file of at most
/// [`MAX_JOURNAL_BYTES`], UTF-8).
pub fn read_text(path: &std::path::Path) -> Result<String, crate::preset::ReadError> {
    crate::preset::read_text_limited(path, MAX_JOURNAL_BYTES, JOURNAL)
}

/// The warning for journal `file` whose line `line` was cut short, `events` read before it.
pub fn cut_short(file: &std::path::Path, line: usize, events: usize) -> String {
    format!(
        "{}: line {line} is incomplete (the journal was cut short: a full disk, or a process \
         killed mid-write); replayed up to line {}, its {events} events before it",
        file.display(),
        line - 1
    )
}

/// Why `stem` cannot name an export's files ([`crate::files::name::plain_name`]).
pub fn check_stem(stem: &str) -> Result<(), LineError> {
    crate::files::name::plain_name(std::ffi::OsStr::new(stem)).map_err(|why| LineError::Stem {
        stem: stem.to_string(),
        why,
    })
}

/// The journal's header line.
pub fn header_line(h: &Header) -> String {
    serde_json::to_string(h).expect("a header serialises")
}

/// One entry's line.
pub fn entry_line(e: &Entry) -> String {
    serde_json::to_string(e).expect("an entry serialises")
}

impl Journal {
    /// The preset the recorded run's values are taken against ([`crate::preset::Case`]): the
    /// built-in one its source names, else the recorded preset itself (a file's values before
    /// `--set` are not recorded).
    pub fn origin(&self) -> &Scenario {
        crate::preset::case::builtin_named(&self.header.source).unwrap_or(&self.header.preset)
    }

    /// The preset the run's values at its end are taken against: the last preset opened, else
    /// [`Journal::origin`].
    pub fn last_origin(&self) -> &Scenario {
        self.entries
            .iter()
            .rev()
            .find_map(|e| match &e.event {
                Event::Open(scn) => Some(&**scn),
                _ => None,
            })
            .unwrap_or_else(|| self.origin())
    }

    /// Parses journal text; the error names the line.
    pub fn parse(text: &str) -> Result<Journal, JournalError> {
        let at = |line: usize| move |problem| JournalError::Line { line, problem };
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, first) = lines.next().ok_or(at(1)(LineError::Empty))?;
        let mut header: Header =
            serde_json::from_str(first).map_err(|e| at(1)(LineError::Header(e)))?;
        if header.armlab_journal != VERSION {
            return Err(at(1)(LineError::Version(header.armlab_journal)));
        }
        check_stem(&header.stem).map_err(at(1))?;
        let here = std::path::Path::new("");
        crate::preset::read_fuzzy(&mut header.preset, here)
            .map_err(|e| at(1)(LineError::PresetFile(e)))?;
        if let Some(p) = crate::preset::validate(&header.preset).into_iter().next() {
            return Err(at(1)(LineError::PresetInvalid(p)));
        }
        // The last line, when the text does not end it: a write cut short.
        let unended = (!text.ends_with('\n'))
            .then(|| text.lines().count())
            .filter(|&n| n > 1);
        let mut entries = Vec::new();
        let mut k_before = 0;
        for (i, l) in lines {
            let line = at(i + 1);
            let mut e: Entry = match serde_json::from_str(l) {
                Ok(e) => e,
                Err(e) if e.is_eof() && unended == Some(i + 1) => {
                    return Ok(Journal {
                        header,
                        entries,
                        cut: Some(i + 1),
                    });
                }
                Err(e) => return Err(line(LineError::Entry(e))),
            };
            check_entry(&mut e, k_before).map_err(line)?;
            k_before = match e.event {
                Event::Reset(_) | Event::Open(_) => 0,
                _ => e.k,
            };
            entries.push(e);
        }
        Ok(Journal {
            header,
            entries,
            cut: None,
        })
    }
}

/// What the workbench can apply of entry `e`, the entry before it at step `k_before`: its
/// step not going back, a change of a key tunable live that parses, another preset's file read.
fn check_entry(e: &mut Entry, k_before: u64) -> Result<(), LineError> {
    if e.k < k_before {
        return Err(LineError::Backwards {
            k: e.k,
            before: k_before,
        });
    }
    match &mut e.event {
        Event::Open(scn) => {
            crate::preset::read_fuzzy(scn, std::path::Path::new(""))
                .map_err(LineError::OpenedFile)?;
        }
        Event::Set(s) => {
            let o = Override::parse(s).map_err(|e| LineError::Set {
                set: s.clone(),
                source: e,
            })?;
            if !o.key.param.live {
                return Err(LineError::NotLive {
                    set: s.clone(),
                    key: o.key.path(),
                });
            }
        }
        Event::Export(stem) => check_stem(stem)?,
        Event::Reset(_) | Event::End(_) => {}
    }
    Ok(())
}

/// Applies a parameter change to the lab from its next step, validated as `--set` is.
pub fn apply_set(lab: &mut Lab, set: &str, origin: &Scenario) -> Result<(), JournalError> {
    let fail = |source| JournalError::Set {
        set: set.to_string(),
        source,
    };
    let o = Override::parse(set).map_err(|e| fail(e.into()))?;
    let mut s = lab.scenario().clone();
    o.apply(&mut s).map_err(|e| fail(e.into()))?;
    if let Some(p) = crate::preset::validate(&s).into_iter().next() {
        return Err(fail(SetError::Invalid(p)));
    }
    crate::preset::case::settle(&mut s, origin);
    lab.retune(&s);
    Ok(())
}

/// What a replay hands its caller, in order.
pub enum Replayed<'a> {
    /// A step was taken.
    Step(&'a crate::sim::LabStep),
    /// The run went back to t = 0 (a reset, or another preset opened): what came before is
    /// another run.
    Restart,
}

/// Replays `j` headless: the base preset, each event at its step, to the `end` event (or the end
/// of the run without one). Returns the lab as it stands at the end.
pub fn replay(j: &Journal, mut on: impl FnMut(&Lab, Replayed<'_>)) -> Result<Lab, JournalError> {
    let mut origin = j.origin().clone();
    let mut first = j.header.preset.clone();
    crate::preset::case::settle(&mut first, &origin);
    let mut lab = Lab::new(first);
    let run_to = |lab: &mut Lab, k: u64, on: &mut dyn FnMut(&Lab, Replayed<'_>)| {
        while lab.steps_taken() < k {
            if lab.step().is_none() {
                break;
            }
            let step = lab.last_step().expect("a step was just taken").clone();
            on(lab, Replayed::Step(&step));
        }
    };
    for e in &j.entries {
        run_to(&mut lab, e.k, &mut on);
        match &e.event {
            Event::Set(s) => apply_set(&mut lab, s, &origin)?,
            Event::Reset(_) => {
                lab.reset();
                on(&lab, Replayed::Restart);
            }
            Event::Open(scn) => {
                if let Some(invalid) = crate::preset::validate(scn).into_iter().next() {
                    return Err(JournalError::Open { k: e.k, invalid });
                }
                origin = (**scn).clone();
                lab = Lab::new((**scn).clone());
                on(&lab, Replayed::Restart);
            }
            Event::Export(_) => {}
            Event::End(_) => return Ok(lab),
        }
    }
    run_to(&mut lab, u64::MAX, &mut on);
    Ok(lab)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header() -> Header {
        Header {
            armlab_journal: VERSION,
            armlab_version: "test".into(),
            source: "nominal".into(),
            stem: "nominal".into(),
            preset: crate::preset::parse(crate::preset::builtin("nominal").unwrap()).unwrap(),
        }
    }

    #[test]
    fn lines_round_trip() {
        let entries = vec![
            Entry::set(10, "fuzzy.gu", "330.00000000000006"),
            Entry {
                k: 20,
                event: Event::Reset(true),
            },
            Entry {
                k: 30,
                event: Event::End(true),
            },
        ];
        let mut text = header_line(&header());
        for e in &entries {
            text.push('\n');
            text.push_str(&entry_line(e));
        }
        assert!(text.contains(r#"{"k":10,"set":"fuzzy.gu=330.00000000000006"}"#));
        let j = Journal::parse(&text).unwrap();
        assert_eq!(j.entries, entries);
        assert_eq!(j.header, header());
    }

    #[test]
    fn bad_lines_are_named() {
        let text = format!(
            "{}\n{{\"k\":1,\"set\":\"plant.mass=3\"}}",
            header_line(&header())
        );
        let e = |text: &str| Journal::parse(text).unwrap_err().to_string();
        let bad = e(&text);
        assert!(
            bad.starts_with("line 2: plant.mass=3: unknown key"),
            "{bad}"
        );
        assert!(e("").contains("empty"));
        assert!(e("{}").starts_with("line 1:"));
    }

    #[test]
    fn a_replay_applies_each_change_at_its_step() {
        let mut h = header();
        h.preset.sim.duration_s = 0.5;
        let j = Journal {
            cut: None,
            header: h,
            entries: vec![
                Entry::set(100, "plant.m2", "3"),
                Entry {
                    k: 300,
                    event: Event::End(true),
                },
            ],
        };
        let mut seen = Vec::new();
        let lab = replay(&j, |lab, r| {
            if let Replayed::Step(s) = r {
                seen.push((s.k, lab.scenario().plant.m2));
            }
        })
        .unwrap();
        assert_eq!(lab.steps_taken(), 300);
        assert_eq!(seen[99], (99, 1.5));
        assert_eq!(seen[100], (100, 3.0));
    }
}

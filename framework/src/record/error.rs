//! Everything that can go wrong writing, reading or exporting a record.
//!
//! Every message starts with the file (or output) it concerns, says what is wrong
//! and where (byte offset, sample number, time of the last good sample), and ends
//! with what to do.

use crate::time::Time;

/// Where in a file reading stopped, for messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// Magic, version, header length or header JSON.
    Header,
    /// Inside a sample (the one after the last good one).
    Sample,
    /// At a sample boundary, where the next sample or the end block should start.
    BeforeEnd,
    /// Inside the end block or its checksum.
    End,
}

/// Why a record could not be written, read or exported.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// A write (or read) of the record failed; `op` says which.
    #[error("{file}: cannot {op}: {source}")]
    Io {
        op: &'static str,
        file: String,
        #[source]
        source: std::io::Error,
    },

    #[error(
        "{file}: not a shipland record (bad magic {found}, expected \"SHIPREC\\0\"); give the path of a record written by shipland"
    )]
    BadMagic { file: String, found: String },

    #[error(
        "{file}: unsupported record format version {version} (this build reads versions 1 to {supported}); read it with the shipland that wrote it"
    )]
    UnsupportedVersion { file: String, version: u32, supported: u32 },

    /// The file ends early: the run that wrote it did not finish.
    #[error(
        "{file}: truncated after {}{}: the file ends at byte {len}, {}; the run that wrote it did not finish; re-run it",
        count(*.samples, "sample"), last_at(.last), part_text(*.part, *.samples)
    )]
    Truncated {
        file: String,
        len: u64,
        samples: u64,
        last: Option<Time>,
        part: Part,
    },

    /// A byte is not what the format allows at its place.
    #[error(
        "{file}: corrupted at byte {offset} ({}): {what}; the file is damaged: restore it from a copy or re-run the simulation that wrote it",
        place_text(*.part, *.samples, .last)
    )]
    Corrupt {
        file: String,
        offset: u64,
        samples: u64,
        last: Option<Time>,
        part: Part,
        what: String,
    },

    /// Every field parses but the bytes do not hash to the stored checksum.
    /// `expected` is the checksum stored in the file, `found` the one computed.
    #[error(
        "{file}: checksum mismatch: the file is corrupted (expected {expected}, found {found}); restore it from a copy or re-run the simulation that wrote it"
    )]
    ChecksumMismatch {
        file: String,
        expected: String,
        found: String,
    },

    #[error("{file}: invalid record header: {reason}; fix the list of recorded signals")]
    InvalidHeader { file: String, reason: String },

    #[error("{file}: sample for group {group}, but the record has {groups} groups")]
    UnknownGroup { file: String, group: usize, groups: usize },

    #[error(
        "{file}: group {group} ({first_signal}, …) has {} but the sample has {}",
        count(*.expected as u64, "signal"), count(*.found as u64, "value")
    )]
    WrongValueCount {
        file: String,
        group: usize,
        first_signal: String,
        expected: usize,
        found: usize,
    },

    #[error("{file}: signal {signal}: a value of {found} does not fit its type {expected}")]
    ValueMismatch {
        file: String,
        signal: String,
        expected: String,
        found: String,
    },

    #[error(
        "{file}: sample of group {group} at t = {time} is out of order: {}; samples must come in time order, one per group and time",
        order_text(*.previous, *.group_previous)
    )]
    OutOfOrder {
        file: String,
        group: usize,
        time: Time,
        previous: Time,
        group_previous: bool,
    },

    #[error("{file}: stop time t = {stop} is before the last sample at t = {last}")]
    StopBeforeLastSample { file: String, stop: Time, last: Time },

    #[error("{file}: an earlier write to this record failed ({first}); the record is incomplete")]
    WriterFailed { file: String, first: String },

    #[error("{file}: no signal matches {pattern:?}; signals in this record include: {available} ({count} in all)")]
    NoSignalMatches {
        file: String,
        pattern: String,
        available: String,
        count: usize,
    },
}

/// `1 sample`, `2 samples`.
pub(crate) fn count(n: u64, what: &str) -> String {
    if n == 1 {
        format!("1 {what}")
    } else {
        format!("{n} {what}s")
    }
}

fn last_at(last: &Option<Time>) -> String {
    match last {
        Some(t) => format!(" (last at t = {t})"),
        None => String::new(),
    }
}

fn part_text(part: Part, samples: u64) -> String {
    match part {
        Part::Header => "inside the header".into(),
        Part::Sample => format!("inside sample {}", samples + 1),
        Part::BeforeEnd => "where the next sample or the end block should start".into(),
        Part::End => "inside the end block".into(),
    }
}

fn place_text(part: Part, samples: u64, last: &Option<Time>) -> String {
    let after = match last {
        Some(t) => format!("after sample {samples} at t = {t}"),
        None => "before the first sample".into(),
    };
    match part {
        Part::Header => "in the header".into(),
        Part::Sample => format!("in sample {}, {after}", samples + 1),
        Part::BeforeEnd => after,
        Part::End => format!("in the end block, {after}"),
    }
}

fn order_text(previous: Time, group_previous: bool) -> String {
    if group_previous {
        format!("the group's previous sample is at t = {previous}")
    } else {
        format!("the previous sample is at t = {previous}")
    }
}

/// Up to `max` names joined by commas, then `…` if there are more.
pub(crate) fn list_names<'a>(names: impl Iterator<Item = &'a str>, max: usize) -> String {
    let mut out = String::new();
    for (i, n) in names.enumerate() {
        if i == max {
            out.push_str(", …");
            break;
        }
        if i > 0 {
            out.push_str(", ");
        }
        out.push_str(n);
    }
    out
}

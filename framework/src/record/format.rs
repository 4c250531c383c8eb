//! The record's header and end block as Rust data, the format constants, and the
//! rules a header must obey.
//!
//! The byte layout these types take in a file is documented once, in the
//! [module doc](super). A header is checked by [`validate_header`] both when a
//! writer is created and when a file is opened, so a reader never meets a header
//! that a writer would have refused.

use crate::time::Time;
use crate::value::{Unit, ValueType};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;

/// The first eight bytes of every record.
pub const MAGIC: [u8; 8] = *b"SHIPREC\0";

/// The format version this build writes. It reads this one and
/// [`OLDEST_READABLE_VERSION`] onwards (version 1 has no model description:
/// [`RecordHeader::blocks`], `wiring` and `overrides` are then empty).
pub const FORMAT_VERSION: u32 = 2;

/// The oldest format version this build reads.
pub const OLDEST_READABLE_VERSION: u32 = 1;

/// Tag byte that starts a sample (`'S'`).
pub const TAG_SAMPLE: u8 = 0x53;

/// Tag byte that starts the end block (`'E'`).
pub const TAG_END: u8 = 0x45;

/// Largest header JSON a reader accepts, in bytes (16 MiB).
pub const MAX_HEADER_LEN: u32 = 16 << 20;

/// Largest end reason, in bytes (64 KiB). A writer cuts a longer reason at a
/// character boundary; a reader refuses a longer length as corruption.
pub const MAX_REASON_LEN: u32 = 64 << 10;

/// Largest `Array(n)` a record signal may have.
pub const MAX_ARRAY_LEN: usize = 1 << 16;

/// Largest number of scalar columns (see [`ValueType::width`]) over all signals.
pub const MAX_SCALARS: usize = 1 << 20;

/// Largest number of groups: a sample names its group in a `u16`.
pub const MAX_GROUPS: usize = u16::MAX as usize + 1;

/// What a record holds, written once at its start as JSON.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordHeader {
    /// The name of the graph that was run.
    pub graph_name: String,
    /// The master seed every random stream of the run was derived from.
    pub master_seed: u64,
    /// The graph's base step, in nanoseconds.
    pub base_step_ns: u64,
    /// The record groups, in the order their indices number them.
    pub groups: Vec<GroupInfo>,
    /// Every component of the run, in path order (version 2).
    #[serde(default)]
    pub blocks: Vec<BlockInfo>,
    /// What feeds each connected input (version 2): what a replay of a part reads
    /// its boundary from.
    #[serde(default)]
    pub wiring: Vec<WireInfo>,
    /// Overrides that reached components from outside the graph that declares them
    /// (enclosing subgraphs, `--set`), in the order applied (version 2): a replay
    /// applies them to the part again.
    #[serde(default)]
    pub overrides: Vec<OverrideInfo>,
    /// The files kinds read while building (plugin libraries, FMUs, tables), by file
    /// name and content: two runs of the same graph with another build of a plugin
    /// are told apart (version 2, from the plugins on; left out when empty).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub files: Vec<FileInfo>,
}

/// A file a kind read while building: its name (without its folder, so that the same
/// run elsewhere writes the same record) and its SHA-256.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FileInfo {
    pub name: String,
    pub sha256: String,
}

/// One component of the run.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlockInfo {
    pub path: String,
    pub kind: String,
    /// Its period, in nanoseconds.
    pub period_ns: u64,
}

/// What feeds one input.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WireInfo {
    /// `path.port` of the input.
    pub input: String,
    /// `path.port` of the output that feeds it, or `(input) name` for an external
    /// input of the model.
    pub source: String,
}

/// An override applied to a component from outside its own graph.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OverrideInfo {
    pub component: String,
    /// The parameter (`a.b` for a nested field), or `rate_hz`.
    pub key: String,
    /// Its RON value.
    pub value: String,
}

/// Signals sampled together at one period: every sample of a group holds one value
/// of each of its signals, in order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupInfo {
    /// The period the group is sampled at, in nanoseconds: a whole multiple of the
    /// base step. It is declared, not enforced on sample times.
    pub period_ns: u64,
    pub signals: Vec<SignalInfo>,
}

/// One recorded signal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SignalInfo {
    /// The signal's name, unique within the record, e.g. `uav1/gps.position`.
    pub name: String,
    /// Its type; never [`ValueType::Any`].
    pub ty: ValueType,
    pub unit: Unit,
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EndStatus {
    /// The run reached its stop time (status byte 0).
    Completed,
    /// The run was stopped by an error (status byte 1); the reason says which.
    Error,
}

impl EndStatus {
    pub(crate) fn byte(self) -> u8 {
        match self {
            EndStatus::Completed => 0,
            EndStatus::Error => 1,
        }
    }

    pub(crate) fn from_byte(b: u8) -> Option<EndStatus> {
        match b {
            0 => Some(EndStatus::Completed),
            1 => Some(EndStatus::Error),
            _ => None,
        }
    }
}

impl std::fmt::Display for EndStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            EndStatus::Completed => "completed",
            EndStatus::Error => "stopped by an error",
        })
    }
}

/// The end block: how and when the run ended.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RecordEnd {
    /// The time the run stopped at; not before the last sample.
    pub stop_time: Time,
    pub status: EndStatus,
    /// Why the run stopped (the error message); usually empty when completed.
    pub reason: String,
}

/// Checks the rules every header obeys; the message names the group or signal.
pub fn validate_header(h: &RecordHeader) -> Result<(), String> {
    if h.base_step_ns == 0 {
        return Err("the base step is 0 ns; it must be positive".into());
    }
    if h.groups.len() > MAX_GROUPS {
        return Err(format!(
            "{} groups, more than the {MAX_GROUPS} a record can index",
            h.groups.len()
        ));
    }
    let mut names = BTreeSet::new();
    let mut scalars = 0usize;
    for (g, group) in h.groups.iter().enumerate() {
        if group.period_ns == 0 || group.period_ns % h.base_step_ns != 0 {
            return Err(format!(
                "group {g}: period {} ns is not a positive whole multiple of the base step {} ns",
                group.period_ns, h.base_step_ns
            ));
        }
        if group.signals.is_empty() {
            return Err(format!("group {g} has no signals"));
        }
        for s in &group.signals {
            if s.name.is_empty() {
                return Err(format!("group {g} has a signal with an empty name"));
            }
            if !names.insert(s.name.as_str()) {
                return Err(format!("signal {} appears twice; each signal is recorded once", s.name));
            }
            scalars = scalars.saturating_add(check_type(&s.name, &s.ty)?);
            if scalars > MAX_SCALARS {
                return Err(format!("the signals hold more than {MAX_SCALARS} scalars in all"));
            }
        }
    }
    Ok(())
}

/// Checks one type may be recorded; returns its number of scalars (saturating).
fn check_type(name: &str, ty: &ValueType) -> Result<usize, String> {
    match ty {
        ValueType::F64 | ValueType::I64 | ValueType::Bool | ValueType::Bytes { .. } => Ok(1),
        ValueType::Vec3 => Ok(3),
        ValueType::Array(n) if *n > MAX_ARRAY_LEN => Err(format!(
            "signal {name}: array of {n} elements, more than the {MAX_ARRAY_LEN} a record allows"
        )),
        ValueType::Array(n) => Ok(*n),
        ValueType::Message(m) => {
            let mut sum = 0usize;
            for f in &m.fields {
                sum = sum.saturating_add(check_type(&format!("{name}.{}", f.name), &f.ty)?);
            }
            Ok(sum)
        }
        ValueType::Any => Err(format!(
            "signal {name} has type `any`; a recorded signal needs a concrete type"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(groups: Vec<GroupInfo>) -> RecordHeader {
        RecordHeader {
            graph_name: "g".into(),
            master_seed: 7,
            base_step_ns: 1_000_000,
            groups,
            blocks: Vec::new(),
            wiring: Vec::new(),
            overrides: Vec::new(),
            files: Vec::new(),
        }
    }

    fn sig(name: &str, ty: ValueType) -> SignalInfo {
        SignalInfo {
            name: name.into(),
            ty,
            unit: Unit::new("m"),
        }
    }

    #[test]
    fn headers_that_break_a_rule_are_refused_by_name() {
        let cases = [
            (
                header(vec![GroupInfo {
                    period_ns: 1_500_000,
                    signals: vec![sig("a", ValueType::F64)],
                }]),
                "group 0: period 1500000 ns is not a positive whole multiple of the base step 1000000 ns",
            ),
            (
                header(vec![GroupInfo {
                    period_ns: 1_000_000,
                    signals: vec![],
                }]),
                "group 0 has no signals",
            ),
            (
                header(vec![
                    GroupInfo {
                        period_ns: 1_000_000,
                        signals: vec![sig("a", ValueType::F64)],
                    },
                    GroupInfo {
                        period_ns: 2_000_000,
                        signals: vec![sig("a", ValueType::I64)],
                    },
                ]),
                "signal a appears twice; each signal is recorded once",
            ),
            (
                header(vec![GroupInfo {
                    period_ns: 1_000_000,
                    signals: vec![sig("p", ValueType::Any)],
                }]),
                "signal p has type `any`; a recorded signal needs a concrete type",
            ),
            (
                header(vec![GroupInfo {
                    period_ns: 1_000_000,
                    signals: vec![sig("w", ValueType::Array(1 << 20))],
                }]),
                "signal w: array of 1048576 elements, more than the 65536 a record allows",
            ),
        ];
        for (h, msg) in cases {
            assert_eq!(validate_header(&h).unwrap_err(), msg);
        }
        let ok = header(vec![GroupInfo {
            period_ns: 3_000_000,
            signals: vec![sig("a", ValueType::Vec3)],
        }]);
        assert_eq!(validate_header(&ok), Ok(()));
    }
}

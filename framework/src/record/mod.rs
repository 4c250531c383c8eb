//! The record of one run: what was sampled, written as it happens, read back
//! verified, compared bit for bit with another run, and exported as CSV.
//!
//! # The calls, in order
//! A run creates a [`RecordWriter`] with a [`RecordHeader`] that lists the record
//! groups (signals sampled together at one period), calls
//! [`RecordWriter::write_sample`] for each group at each of its sampling times in
//! time order, and ends with [`RecordWriter::finish`], which returns the SHA-256 of
//! the file. Later, [`Record::open`] reads and verifies a file whole; [`compare`]
//! names the first difference between two records; [`export_csv`] writes a table.
//!
//! # Why this format
//! Records are compared across runs and machines as bytes, so the format has
//! exactly one encoding for a given content: fixed-width little-endian integers,
//! floats as their IEEE bits, no padding, no timestamps of the machine, and a
//! header of plain structs (no maps) serialised by `serde_json` in field order.
//! The header is JSON so that a person or another tool can read what a record
//! holds with `head -c`; the samples are binary so floats keep their bits and the
//! file stays small. The file ends with a SHA-256 of everything before it, so a
//! truncated or damaged file is always detected, and a file without its end block
//! is known to come from a run that did not finish.
//!
//! # Layout, byte by byte
//! All integers are little-endian. Offsets are from the start of the file.
//!
//! | offset | size | content |
//! |-------:|-----:|---------|
//! | 0      | 8    | magic: `SHIPREC\0` (`53 48 49 50 52 45 43 00`) |
//! | 8      | 4    | format version, `u32` = 2 ([`FORMAT_VERSION`]; 1 is read too) |
//! | 12     | 4    | header length `H`, `u32`, at most 16 MiB ([`MAX_HEADER_LEN`]) |
//! | 16     | `H`  | header: UTF-8 JSON of a [`RecordHeader`] (no whitespace) |
//! | 16 + H | …    | zero or more samples, then the end block |
//!
//! A **sample**:
//!
//! | size | content |
//! |-----:|---------|
//! | 1    | tag `0x53` (`'S'`, [`TAG_SAMPLE`]) |
//! | 2    | group index, `u16`, less than the number of groups |
//! | 8    | time in nanoseconds, `u64` |
//! | …    | one value per signal of the group, in header order, each by its type |
//!
//! A **value**, by the signal's [`ValueType`](crate::value::ValueType):
//!
//! | type | bytes |
//! |------|-------|
//! | `F64` | 8: the `u64` of [`f64::to_bits`] (NaN payloads and `-0.0` kept) |
//! | `I64` | 8: the `i64`, two's complement |
//! | `Bool` | 1: `0` or `1`; any other byte is corruption |
//! | `Vec3` | 24: x, y, z, each as `F64` |
//! | `Array(n)` | 8·n: each element as `F64` (n ≤ [`MAX_ARRAY_LEN`]) |
//! | `Message` | its fields in declared order, each by its own type, nothing between |
//! | `Bytes { max_len }` | 4: length `L` as `u32`, `L ≤ max_len`; then `L` bytes |
//!
//! The **end block**, once, right after the last sample:
//!
//! | size | content |
//! |-----:|---------|
//! | 1    | tag `0x45` (`'E'`, [`TAG_END`]) |
//! | 8    | stop time in nanoseconds, `u64`, not before the last sample |
//! | 8    | number of samples in the file, `u64` |
//! | 1    | status: `0` completed, `1` stopped by an error ([`EndStatus`]) |
//! | 4    | reason length `R`, `u32`, at most 64 KiB ([`MAX_REASON_LEN`]) |
//! | `R`  | reason, UTF-8 (the error message; usually empty when completed) |
//! | 32   | SHA-256 of every byte of the file before these 32 |
//!
//! Nothing follows the checksum. The SHA-256 that [`RecordWriter::finish`] returns
//! and [`Record::sha256`] gives is that of the *whole* file, checksum included
//! (what `sha256sum` prints), which is the file's identity.
//!
//! # Rules on content
//! Checked by the writer and again by the reader ([`validate_header`]): the base
//! step and each group's period are positive and each period is a whole multiple
//! of the base step (declared, not enforced on sample times); each group has at
//! least one signal; signal names are non-empty and unique in the record; no
//! signal has type `Any`; at most 65 536 groups and 2^20 scalars in all. Sample
//! times never decrease through the file, and each group has at most one sample
//! per time.

mod codec;
mod compare;
mod csv;
mod error;
mod format;
pub mod glob;
mod reader;
mod scalar;
mod writer;

#[cfg(test)]
mod fixture;

pub use compare::{Comparison, Divergence, compare, compare_signals, ulp_distance};
pub use csv::export_csv;
pub use error::{Part, RecordError};
pub use format::{
    BlockInfo, EndStatus, FORMAT_VERSION, FileInfo, GroupInfo, MAGIC, MAX_ARRAY_LEN, MAX_GROUPS, MAX_HEADER_LEN,
    MAX_REASON_LEN, MAX_SCALARS, OLDEST_READABLE_VERSION, OverrideInfo, RecordEnd, RecordHeader, SignalInfo, TAG_END,
    TAG_SAMPLE, WireInfo, validate_header,
};
pub use glob::glob_match;
pub use reader::{Record, Sample, read_header_only};
pub use writer::RecordWriter;

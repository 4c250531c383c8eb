//! Writing a record as the run goes, hashing every byte as it is written.
//!
//! Calls come in this order: [`RecordWriter::create`] (or [`RecordWriter::new`]
//! for any [`Write`]) writes the magic, version and header; then
//! [`RecordWriter::write_sample`] once per group and sampling instant, in time
//! order; then [`RecordWriter::finish`] writes the end block and the checksum and
//! returns the SHA-256 of the whole file. A writer dropped without `finish` leaves
//! a file that [`Record::open`](super::Record::open) reports as truncated, exactly
//! like a run that crashed.
//!
//! Each sample is checked (group, value count, each value against its signal's
//! type, time order) and encoded into a scratch buffer before any byte of it is
//! written, so a refused sample leaves the file as it was. After an I/O error the
//! writer refuses further calls ([`RecordError::WriterFailed`]).

use super::codec::encode_value;
use super::error::RecordError;
use super::format::{
    FORMAT_VERSION, MAGIC, MAX_REASON_LEN, RecordEnd, RecordHeader, TAG_END, TAG_SAMPLE, validate_header,
};
use crate::state::hex;
use crate::time::Time;
use crate::value::Value;
use sha2::{Digest, Sha256};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// Writes one record; see the module doc for the order of calls.
pub struct RecordWriter<W: Write = File> {
    file: String,
    header: RecordHeader,
    out: BufWriter<W>,
    hasher: Sha256,
    scratch: Vec<u8>,
    samples: u64,
    last: Option<Time>,
    group_last: Vec<Option<Time>>,
    /// The first write that failed, if one did: every later call gives it again.
    failed: Option<String>,
}

impl RecordWriter<File> {
    /// Creates (or overwrites) the file at `path` and writes the header.
    pub fn create(path: &Path, header: RecordHeader) -> Result<RecordWriter<File>, RecordError> {
        let file = path.display().to_string();
        let out = File::create(path).map_err(|source| RecordError::Io {
            op: "create",
            file: file.clone(),
            source,
        })?;
        RecordWriter::new(out, file, header)
    }
}

impl<W: Write> RecordWriter<W> {
    /// Writes the header to `out`; `name` stands for the output in error messages.
    pub fn new(out: W, name: impl Into<String>, header: RecordHeader) -> Result<RecordWriter<W>, RecordError> {
        let file = name.into();
        validate_header(&header).map_err(|reason| RecordError::InvalidHeader {
            file: file.clone(),
            reason,
        })?;
        // Serialising plain structs of strings, integers and enums into a Vec
        // cannot fail; the error arm is kept for the type, not expected.
        let json = serde_json::to_vec(&header).map_err(|e| RecordError::InvalidHeader {
            file: file.clone(),
            reason: e.to_string(),
        })?;
        let json_len = u32::try_from(json.len())
            .ok()
            .filter(|n| *n <= super::format::MAX_HEADER_LEN)
            .ok_or_else(|| RecordError::InvalidHeader {
                file: file.clone(),
                reason: format!("the header JSON is {} bytes long", json.len()),
            })?;
        let groups = header.groups.len();
        let mut w = RecordWriter {
            file,
            header,
            out: BufWriter::new(out),
            hasher: Sha256::new(),
            scratch: Vec::with_capacity(json.len() + 16),
            samples: 0,
            last: None,
            group_last: vec![None; groups],
            failed: None,
        };
        w.scratch.extend_from_slice(&MAGIC);
        w.scratch.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        w.scratch.extend_from_slice(&json_len.to_le_bytes());
        w.scratch.extend_from_slice(&json);
        w.emit()?;
        Ok(w)
    }

    pub fn header(&self) -> &RecordHeader {
        &self.header
    }

    /// Samples written so far.
    pub fn sample_count(&self) -> u64 {
        self.samples
    }

    /// Writes one sample of `group` at `time`: one value per signal of the group, in
    /// the header's order. Times never decrease from one sample to the next, and a
    /// group has at most one sample per time.
    pub fn write_sample(&mut self, group: usize, time: Time, values: &[&Value]) -> Result<(), RecordError> {
        self.check_usable()?;
        let file = || self.file.clone();
        let Some(info) = self.header.groups.get(group) else {
            return Err(RecordError::UnknownGroup {
                file: file(),
                group,
                groups: self.header.groups.len(),
            });
        };
        if values.len() != info.signals.len() {
            return Err(RecordError::WrongValueCount {
                file: file(),
                group,
                first_signal: info.signals[0].name.clone(), // validate_header: no group is empty
                expected: info.signals.len(),
                found: values.len(),
            });
        }
        let out_of_order = |previous, group_previous| RecordError::OutOfOrder {
            file: file(),
            group,
            time,
            previous,
            group_previous,
        };
        if let Some(prev) = self.group_last[group].filter(|p| *p >= time) {
            return Err(out_of_order(prev, true));
        }
        if let Some(prev) = self.last.filter(|p| *p > time) {
            return Err(out_of_order(prev, false));
        }
        self.scratch.clear();
        self.scratch.push(TAG_SAMPLE);
        // validate_header: at most MAX_GROUPS groups, so every index fits in a u16.
        self.scratch.extend_from_slice(&(group as u16).to_le_bytes());
        self.scratch.extend_from_slice(&time.nanos().to_le_bytes());
        for (s, v) in info.signals.iter().zip(values) {
            encode_value(&s.ty, v, &mut self.scratch).map_err(|m| RecordError::ValueMismatch {
                file: self.file.clone(),
                signal: format!("{}{}", s.name, m.path),
                expected: m.expected,
                found: m.found,
            })?;
        }
        self.emit()?;
        self.samples += 1;
        self.last = Some(time);
        self.group_last[group] = Some(time);
        Ok(())
    }

    /// Writes the end block and checksum, flushes, and returns the SHA-256 (lowercase
    /// hex) of the whole file, the same as `sha256sum` prints. A reason longer than
    /// [`MAX_REASON_LEN`] bytes is cut at a character boundary.
    pub fn finish(self, end: RecordEnd) -> Result<String, RecordError> {
        self.finish_into_inner(end).map(|(sha, _)| sha)
    }

    /// As [`finish`](Self::finish), and gives back the output (e.g. a `Vec<u8>`).
    pub fn finish_into_inner(mut self, end: RecordEnd) -> Result<(String, W), RecordError> {
        self.check_usable()?;
        if let Some(last) = self.last.filter(|l| *l > end.stop_time) {
            return Err(RecordError::StopBeforeLastSample {
                file: self.file.clone(),
                stop: end.stop_time,
                last,
            });
        }
        let mut cut = end.reason.len().min(MAX_REASON_LEN as usize);
        while !end.reason.is_char_boundary(cut) {
            cut -= 1;
        }
        let reason = &end.reason.as_bytes()[..cut];
        self.scratch.clear();
        self.scratch.push(TAG_END);
        self.scratch.extend_from_slice(&end.stop_time.nanos().to_le_bytes());
        self.scratch.extend_from_slice(&self.samples.to_le_bytes());
        self.scratch.push(end.status.byte());
        self.scratch.extend_from_slice(&(reason.len() as u32).to_le_bytes()); // cut ≤ MAX_REASON_LEN
        self.scratch.extend_from_slice(reason);
        self.emit()?;
        let checksum: [u8; 32] = self.hasher.clone().finalize().into();
        self.scratch.clear();
        self.scratch.extend_from_slice(&checksum);
        self.emit()?;
        let whole = hex(&self.hasher.finalize());
        let file = self.file;
        let inner = self.out.into_inner().map_err(|e| RecordError::Io {
            op: "write",
            file,
            source: e.into_error(),
        })?;
        Ok((whole, inner))
    }

    fn check_usable(&self) -> Result<(), RecordError> {
        if let Some(first) = &self.failed {
            return Err(RecordError::WriterFailed {
                file: self.file.clone(),
                first: first.clone(),
            });
        }
        Ok(())
    }

    /// Hashes and writes the scratch buffer.
    fn emit(&mut self) -> Result<(), RecordError> {
        self.hasher.update(&self.scratch);
        if let Err(source) = self.out.write_all(&self.scratch) {
            self.failed = Some(source.to_string());
            return Err(RecordError::Io {
                op: "write",
                file: self.file.clone(),
                source,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixture::{all_types_header, all_types_values, completed, ref_type, sig};
    use super::super::{EndStatus, GroupInfo, Record};
    use super::*;
    use crate::value::ValueType;

    fn writer() -> RecordWriter<Vec<u8>> {
        RecordWriter::new(Vec::new(), "runs/a/record", all_types_header()).unwrap()
    }

    fn message(r: Result<(), RecordError>) -> String {
        r.unwrap_err().to_string()
    }

    #[test]
    fn samples_that_do_not_fit_the_header_are_refused_by_name() {
        let mut w = writer();
        assert_eq!(
            message(w.write_sample(2, Time(0), &[])),
            "runs/a/record: sample for group 2, but the record has 2 groups"
        );
        assert_eq!(
            message(w.write_sample(0, Time(0), &[&Value::F64(1.0)])),
            "runs/a/record: group 0 (uav1/gps.position, …) has 7 signals but the sample has 1 value"
        );
        let mut v = all_types_values(0);
        v[0] = Value::F64(1.0);
        assert_eq!(
            message(w.write_sample(0, Time(0), &v.iter().collect::<Vec<_>>())),
            "runs/a/record: signal uav1/gps.position: a value of f64 does not fit its type Vec3"
        );
        let mut v = all_types_values(0);
        v[5] = Value::Message(vec![Value::Vec3([0.0; 3]), Value::F64(1.0), Value::Bool(true)]);
        assert_eq!(
            message(w.write_sample(0, Time(0), &v.iter().collect::<Vec<_>>())),
            "runs/a/record: signal ref.mode: a value of f64 does not fit its type i64"
        );
        let mut v = all_types_values(0);
        v[6] = Value::Bytes(vec![0; 65]);
        assert_eq!(
            message(w.write_sample(0, Time(0), &v.iter().collect::<Vec<_>>())),
            "runs/a/record: signal radio.tx: a value of 65 bytes does not fit its type bytes (≤ 64)"
        );
        // Nothing of the refused samples was written.
        assert_eq!(w.sample_count(), 0);
        let (_, bytes) = w.finish_into_inner(completed(0)).unwrap();
        assert_eq!(Record::from_bytes("mem", &bytes).unwrap().sample_count(), 0);
    }

    #[test]
    fn samples_out_of_time_order_are_refused() {
        let mut w = writer();
        w.write_sample(1, Time(20_000_000), &[&Value::F64(1.0)]).unwrap();
        assert_eq!(
            message(w.write_sample(1, Time(20_000_000), &[&Value::F64(1.0)])),
            "runs/a/record: sample of group 1 at t = 0.02 s is out of order: the group's previous sample is at t = 0.02 s; samples must come in time order, one per group and time"
        );
        let v = all_types_values(0);
        assert_eq!(
            message(w.write_sample(0, Time(10_000_000), &v.iter().collect::<Vec<_>>())),
            "runs/a/record: sample of group 0 at t = 0.01 s is out of order: the previous sample is at t = 0.02 s; samples must come in time order, one per group and time"
        );
        w.write_sample(0, Time(20_000_000), &v.iter().collect::<Vec<_>>())
            .unwrap();
        let end = RecordEnd {
            stop_time: Time(10_000_000),
            status: EndStatus::Completed,
            reason: String::new(),
        };
        assert_eq!(
            w.finish(end).unwrap_err().to_string(),
            "runs/a/record: stop time t = 0.01 s is before the last sample at t = 0.02 s"
        );
    }

    #[test]
    fn a_bad_header_is_refused_before_anything_is_written() {
        let mut h = all_types_header();
        h.groups.push(GroupInfo {
            period_ns: 10_000_000,
            signals: vec![sig("ref", ref_type(), "1")],
        });
        let e = RecordWriter::new(Vec::new(), "runs/a/record", h).err().unwrap();
        assert_eq!(
            e.to_string(),
            "runs/a/record: invalid record header: signal ref appears twice; each signal is recorded once; fix the list of recorded signals"
        );
        let mut h = all_types_header();
        h.groups[1].signals[0].ty = ValueType::Any;
        assert!(RecordWriter::new(Vec::new(), "x", h).is_err());
    }

    #[test]
    fn a_long_reason_is_cut_at_a_character_boundary() {
        let w = writer();
        let reason = "é".repeat(MAX_REASON_LEN as usize); // 2 bytes each
        let end = RecordEnd {
            stop_time: Time(0),
            status: EndStatus::Error,
            reason,
        };
        let (_, bytes) = w.finish_into_inner(end).unwrap();
        let r = Record::from_bytes("mem", &bytes).unwrap();
        assert_eq!(r.end().reason.len(), MAX_REASON_LEN as usize);
        assert!(r.end().reason.chars().all(|c| c == 'é'));
    }

    /// An output that fails after `ok` bytes.
    struct Failing {
        ok: usize,
    }

    impl Write for Failing {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            if self.ok == 0 {
                return Err(std::io::Error::other("disk full"));
            }
            let n = buf.len().min(self.ok);
            self.ok -= n;
            Ok(n)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn after_an_io_error_the_writer_refuses_more() {
        let mut w = RecordWriter::new(Failing { ok: 10 }, "runs/a/record", all_types_header()).unwrap();
        let v = all_types_values(0);
        let values: Vec<&Value> = v.iter().collect();
        // The BufWriter holds 8 KiB; write until it spills.
        let mut k = 0;
        let first = loop {
            if let Err(e) = w.write_sample(0, Time(k * 10_000_000), &values) {
                break e;
            }
            k += 1;
        };
        assert_eq!(first.to_string(), "runs/a/record: cannot write: disk full");
        assert_eq!(
            message(w.write_sample(0, Time(k * 10_000_000), &values)),
            "runs/a/record: an earlier write to this record failed (disk full); the record is incomplete"
        );
    }
}

//! Opening a record: every byte is read and checked before any sample is handed
//! out, so a [`Record`] is always complete and verified.
//!
//! [`Record::open`] reads the file whole and parses it in one pass: magic,
//! version, header length and JSON, header rules, each sample (tag, group index,
//! time order, values by type), the end block (sample count, status, reason,
//! stop time), that nothing follows the checksum, and last the checksum itself.
//! The first thing wrong is reported: a file that ends early as
//! [`RecordError::Truncated`], a byte the format does not allow as
//! [`RecordError::Corrupt`], and well-formed bytes that do not hash to the stored
//! checksum as [`RecordError::ChecksumMismatch`]. Every length is checked against
//! the bytes left before anything is allocated for it, so no input can panic or
//! exhaust memory. [`Record::from_bytes`] does the same on bytes in memory (tests,
//! fuzzing).

use super::codec::{Cursor, Fail, decode_value};
use super::error::{Part, RecordError, count};
use super::format::{
    EndStatus, FORMAT_VERSION, MAGIC, MAX_HEADER_LEN, MAX_REASON_LEN, OLDEST_READABLE_VERSION, RecordEnd, RecordHeader,
    SignalInfo, TAG_END, TAG_SAMPLE, validate_header,
};
use crate::state::hex;
use crate::time::Time;
use crate::value::Value;
use sha2::{Digest, Sha256};
use std::path::Path;

/// One sample of a group: its time and one value per signal of the group.
pub type Sample = (Time, Vec<Value>);

/// A record read from a file and verified.
#[derive(Clone, Debug)]
pub struct Record {
    file: String,
    header: RecordHeader,
    end: RecordEnd,
    groups: Vec<Vec<Sample>>,
    samples: usize,
    sha256: String,
}

impl Record {
    /// Reads and verifies the record at `path`.
    /// Only a regular file is read (a device or a FIFO is refused without reading it).
    pub fn open(path: &Path) -> Result<Record, RecordError> {
        let file = path.display().to_string();
        let io = |source| RecordError::Io {
            op: "read",
            file: file.clone(),
            source,
        };
        let meta = std::fs::metadata(path).map_err(io)?;
        if !meta.is_file() {
            return Err(io(std::io::Error::other(
                "not a regular file (a folder, device, FIFO or socket); name a record",
            )));
        }
        let bytes = std::fs::read(path).map_err(io)?;
        Record::from_bytes(&file, &bytes)
    }

    /// Verifies a record held in memory; `name` stands for it in error messages.
    pub fn from_bytes(name: &str, bytes: &[u8]) -> Result<Record, RecordError> {
        Parser {
            file: name,
            c: Cursor::new(bytes),
            bytes,
            samples: 0,
            last: None,
        }
        .parse()
    }

    /// The name the record was opened by (its path).
    pub fn file(&self) -> &str {
        &self.file
    }

    pub fn header(&self) -> &RecordHeader {
        &self.header
    }

    pub fn end(&self) -> &RecordEnd {
        &self.end
    }

    /// The samples of group `group` in time order; `None` if there is no such group.
    pub fn samples(&self, group: usize) -> Option<&[Sample]> {
        self.groups.get(group).map(Vec::as_slice)
    }

    /// Samples of all groups.
    pub fn sample_count(&self) -> usize {
        self.samples
    }

    /// Signals of all groups, in header order, with their group index.
    pub fn signals(&self) -> impl Iterator<Item = (usize, &SignalInfo)> {
        self.header
            .groups
            .iter()
            .enumerate()
            .flat_map(|(g, gi)| gi.signals.iter().map(move |s| (g, s)))
    }

    /// Where signal `name` is: (group, index within the group).
    pub fn find_signal(&self, name: &str) -> Option<(usize, usize)> {
        self.header
            .groups
            .iter()
            .enumerate()
            .find_map(|(g, gi)| gi.signals.iter().position(|s| s.name == name).map(|i| (g, i)))
    }

    /// The time series of one signal, or `None` if the record has no such signal.
    pub fn series(&self, name: &str) -> Option<Vec<(Time, &Value)>> {
        let (g, i) = self.find_signal(name)?;
        Some(self.groups[g].iter().map(|(t, v)| (*t, &v[i])).collect())
    }

    /// SHA-256 of the whole file, lowercase hex (as `sha256sum` prints it).
    pub fn sha256(&self) -> &str {
        &self.sha256
    }
}

struct Parser<'a> {
    file: &'a str,
    c: Cursor<'a>,
    bytes: &'a [u8],
    samples: u64,
    last: Option<Time>,
}

impl<'a> Parser<'a> {
    fn parse(mut self) -> Result<Record, RecordError> {
        let header = self.preamble()?;
        let mut groups: Vec<Vec<Sample>> = vec![Vec::new(); header.groups.len()];
        loop {
            if self.c.at_end() {
                return Err(self.truncated(Part::BeforeEnd));
            }
            let at = self.c.pos();
            match self.c.u8().map_err(|e| self.fail(e, Part::BeforeEnd))? {
                TAG_SAMPLE => {
                    let (g, sample) = self.sample(&header, &groups).map_err(|e| self.fail(e, Part::Sample))?;
                    self.samples += 1;
                    self.last = Some(sample.0);
                    groups[g].push(sample);
                }
                TAG_END => break,
                tag => {
                    return Err(self.corrupt(
                        at,
                        Part::BeforeEnd,
                        format!(
                            "unknown tag byte 0x{tag:02x} (a sample starts with 0x{TAG_SAMPLE:02x}, the end block with 0x{TAG_END:02x})"
                        ),
                    ));
                }
            }
        }
        let end = self.end_block().map_err(|e| self.fail(e, Part::End))?;
        // end_block read the 32-byte checksum last and checked nothing follows it.
        let body = self.bytes.len() - 32;
        let stored = &self.bytes[body..];
        let mut hasher = Sha256::new();
        hasher.update(&self.bytes[..body]);
        let computed = hasher.clone().finalize();
        if stored != computed.as_slice() {
            return Err(RecordError::ChecksumMismatch {
                file: self.file.to_string(),
                expected: hex(stored),
                found: hex(&computed),
            });
        }
        hasher.update(stored);
        Ok(Record {
            file: self.file.to_string(),
            header,
            end,
            groups,
            samples: self.samples as usize,
            sha256: hex(&hasher.finalize()),
        })
    }

    /// Magic, version, header length and header JSON.
    fn preamble(&mut self) -> Result<RecordHeader, RecordError> {
        let head = &self.bytes[..self.bytes.len().min(MAGIC.len())];
        if head != &MAGIC[..head.len()] {
            return Err(RecordError::BadMagic {
                file: self.file.to_string(),
                found: escape(head),
            });
        }
        let fail = |p: &Self, e| p.fail(e, Part::Header);
        self.c.take(MAGIC.len()).map_err(|e| fail(self, e))?;
        let version = self.c.u32().map_err(|e| fail(self, e))?;
        if !(OLDEST_READABLE_VERSION..=FORMAT_VERSION).contains(&version) {
            return Err(RecordError::UnsupportedVersion {
                file: self.file.to_string(),
                version,
                supported: FORMAT_VERSION,
            });
        }
        let at = self.c.pos();
        let len = self.c.u32().map_err(|e| fail(self, e))?;
        if len > MAX_HEADER_LEN {
            return Err(self.corrupt(
                at,
                Part::Header,
                format!("header length {len} exceeds the limit of {MAX_HEADER_LEN} bytes"),
            ));
        }
        let at = self.c.pos();
        let json = self.c.take(len as usize).map_err(|e| fail(self, e))?;
        let header: RecordHeader = serde_json::from_slice(json).map_err(|e| {
            self.corrupt(
                at,
                Part::Header,
                format!("the header is not a record header in JSON: {e}"),
            )
        })?;
        validate_header(&header)
            .map_err(|reason| self.corrupt(at, Part::Header, format!("the header breaks a rule: {reason}")))?;
        Ok(header)
    }

    /// One sample, after its tag.
    fn sample(&mut self, header: &RecordHeader, groups: &[Vec<Sample>]) -> Result<(usize, Sample), Fail> {
        let at = self.c.pos();
        let g = self.c.u16()? as usize;
        let Some(info) = header.groups.get(g) else {
            return Err(bad(
                at,
                format!(
                    "group index {g} is out of range (the header has {} groups)",
                    header.groups.len()
                ),
            ));
        };
        let at = self.c.pos();
        let time = Time(self.c.u64()?);
        if let Some((prev, _)) = groups[g].last().filter(|(p, _)| *p >= time) {
            return Err(bad(
                at,
                format!("group {g} sample at t = {time} does not follow its previous one at t = {prev}"),
            ));
        }
        if let Some(prev) = self.last.filter(|p| *p > time) {
            return Err(bad(
                at,
                format!("sample time t = {time} is before the previous sample's t = {prev}"),
            ));
        }
        let mut values = Vec::with_capacity(info.signals.len());
        for s in &info.signals {
            values.push(decode_value(&mut self.c, &s.ty).map_err(|e| match e {
                Fail::Bad { offset, path, what } => Fail::Bad {
                    offset,
                    path: String::new(),
                    what: format!("signal {}{path}: {what}", s.name),
                },
                Fail::Eof => Fail::Eof,
            })?);
        }
        Ok((g, (time, values)))
    }

    /// The end block after its tag, through the checksum; checks it against the body.
    fn end_block(&mut self) -> Result<RecordEnd, Fail> {
        let at = self.c.pos();
        let stop_time = Time(self.c.u64()?);
        let count_at = self.c.pos();
        let counted = self.c.u64()?;
        let status_at = self.c.pos();
        let status_byte = self.c.u8()?;
        let len_at = self.c.pos();
        let len = self.c.u32()?;
        if len > MAX_REASON_LEN {
            return Err(bad(
                len_at,
                format!("end reason length {len} exceeds the limit of {MAX_REASON_LEN} bytes"),
            ));
        }
        let reason_at = self.c.pos();
        let reason = self.c.take(len as usize)?;
        self.c.digest()?;
        if counted != self.samples {
            return Err(bad(
                count_at,
                format!(
                    "the end block counts {counted} samples but the file holds {}",
                    self.samples
                ),
            ));
        }
        let Some(status) = EndStatus::from_byte(status_byte) else {
            return Err(bad(
                status_at,
                format!("end status byte 0x{status_byte:02x} is neither 0 (completed) nor 1 (error)"),
            ));
        };
        let Ok(reason) = std::str::from_utf8(reason) else {
            return Err(bad(reason_at, "the end reason is not UTF-8".into()));
        };
        if let Some(last) = self.last.filter(|l| *l > stop_time) {
            return Err(bad(
                at,
                format!("stop time t = {stop_time} is before the last sample at t = {last}"),
            ));
        }
        if !self.c.at_end() {
            return Err(bad(
                self.c.pos(),
                format!(
                    "{} after the end block",
                    count(self.c.remaining() as u64, "unexpected byte")
                ),
            ));
        }
        Ok(RecordEnd {
            stop_time,
            status,
            reason: reason.to_string(),
        })
    }

    fn fail(&self, e: Fail, part: Part) -> RecordError {
        match e {
            Fail::Eof => self.truncated(part),
            Fail::Bad { offset, path: _, what } => self.corrupt(offset, part, what),
        }
    }

    fn truncated(&self, part: Part) -> RecordError {
        RecordError::Truncated {
            file: self.file.to_string(),
            len: self.bytes.len() as u64,
            samples: self.samples,
            last: self.last,
            part,
        }
    }

    fn corrupt(&self, offset: usize, part: Part, what: String) -> RecordError {
        RecordError::Corrupt {
            file: self.file.to_string(),
            offset: offset as u64,
            samples: self.samples,
            last: self.last,
            part,
            what,
        }
    }
}

fn bad(offset: usize, what: String) -> Fail {
    Fail::Bad {
        offset,
        path: String::new(),
        what,
    }
}

/// Bytes as an escaped byte string, for the bad-magic message: `"GIF89a\x01\x00"`.
fn escape(bytes: &[u8]) -> String {
    format!("\"{}\"", bytes.escape_ascii())
}

/// The header of the record at `path`, read from its first bytes only (a run that
/// was killed leaves a record without its end): `None` if it has none readable.
pub fn read_header_only(path: &std::path::Path) -> Option<RecordHeader> {
    use std::io::Read;
    let meta = std::fs::metadata(path).ok()?;
    if !meta.is_file() {
        return None;
    }
    let mut f = std::fs::File::open(path).ok()?;
    let mut head = [0u8; 16];
    f.read_exact(&mut head).ok()?;
    if head[..8] != MAGIC {
        return None;
    }
    let len = u32::from_le_bytes(head[12..16].try_into().ok()?);
    if len > MAX_HEADER_LEN {
        return None;
    }
    let mut json = vec![0u8; len as usize];
    f.read_exact(&mut json).ok()?;
    serde_json::from_slice(&json).ok()
}

#[cfg(test)]
mod tests {
    use super::super::fixture::{all_types_header, all_types_values, completed, open_mem, write_all_types};
    use super::super::{RecordWriter, TAG_END};
    use super::*;
    use proptest::prelude::*;

    fn same_bits(a: &[Value], b: &[Value]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| super::super::compare::same_bits(x, y))
    }

    #[test]
    fn every_value_type_round_trips_bit_for_bit() {
        let end = RecordEnd {
            stop_time: Time(60_000_000),
            status: EndStatus::Error,
            reason: "uav1: NaN in ω".into(),
        };
        let (bytes, sha) = write_all_types(6, end.clone());
        let r = open_mem("mem", &bytes);
        assert_eq!(r.header(), &all_types_header());
        assert_eq!(r.end(), &end);
        assert_eq!(r.sample_count(), 6 + 3);
        let g0 = r.samples(0).unwrap();
        assert_eq!(g0.len(), 6);
        for (k, (t, v)) in g0.iter().enumerate() {
            assert_eq!(*t, Time(k as u64 * 10_000_000));
            assert!(same_bits(v, &all_types_values(k as u64)), "sample {k}: {v:?}");
        }
        let g1: Vec<(Time, &Value)> = r.series("ship/deck.z").unwrap();
        assert_eq!(
            g1,
            [
                (Time(0), &Value::F64(0.0)),
                (Time(20_000_000), &Value::F64(0.5)),
                (Time(40_000_000), &Value::F64(1.0))
            ]
        );
        assert!(r.samples(2).is_none());
        assert_eq!(r.find_signal("radio.tx"), Some((0, 6)));
        assert_eq!(r.sha256(), sha);
    }

    #[test]
    fn the_returned_sha256_is_that_of_the_file_and_the_checksum_that_of_the_body() {
        let (bytes, sha) = write_all_types(4, completed(40_000_000));
        assert_eq!(sha, hex(&Sha256::digest(&bytes)));
        let (body, stored) = bytes.split_at(bytes.len() - 32);
        assert_eq!(stored, Sha256::digest(body).as_slice());
        // And through a real file.
        let dir = std::env::temp_dir().join(format!("shipland-record-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("record");
        let mut w = RecordWriter::create(&path, all_types_header()).unwrap();
        w.write_sample(1, Time(0), &[&Value::F64(1.0)]).unwrap();
        let sha = w.finish(completed(0)).unwrap();
        let file_bytes = std::fs::read(&path).unwrap();
        assert_eq!(sha, hex(&Sha256::digest(&file_bytes)));
        assert_eq!(Record::open(&path).unwrap().sha256(), sha);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn writing_is_deterministic() {
        assert_eq!(
            write_all_types(5, completed(50_000_000)),
            write_all_types(5, completed(50_000_000))
        );
    }

    #[test]
    fn a_cut_at_any_byte_is_reported_never_panics() {
        let (bytes, _) = write_all_types(3, completed(30_000_000));
        for cut in 0..bytes.len() {
            match Record::from_bytes("mem", &bytes[..cut]) {
                Err(RecordError::Truncated { len, .. }) => assert_eq!(len, cut as u64),
                Err(e) => panic!("cut at {cut}: expected a truncation, got {e}"),
                Ok(_) => panic!("cut at {cut}: accepted"),
            }
        }
    }

    #[test]
    fn a_flip_of_any_byte_is_reported_never_panics() {
        let (bytes, _) = write_all_types(3, completed(30_000_000));
        for at in 0..bytes.len() {
            for mask in [0x01u8, 0x80, 0xff] {
                let mut b = bytes.clone();
                b[at] ^= mask;
                assert!(
                    Record::from_bytes("mem", &b).is_err(),
                    "flip 0x{mask:02x} at byte {at} accepted"
                );
            }
        }
    }

    proptest! {
        /// Arbitrary bytes after a valid preamble never panic.
        #[test]
        fn garbage_after_the_header_never_panics(tail in proptest::collection::vec(any::<u8>(), 0..200)) {
            let (bytes, _) = write_all_types(0, completed(0));
            let header_end = 16 + u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
            let mut b = bytes[..header_end].to_vec();
            b.extend_from_slice(&tail);
            let _ = Record::from_bytes("mem", &b);
        }

        /// Any f64 bits survive a round trip.
        #[test]
        fn any_float_bits_round_trip(bits in any::<u64>()) {
            let mut w = RecordWriter::new(Vec::new(), "mem", all_types_header()).unwrap();
            w.write_sample(1, Time(0), &[&Value::F64(f64::from_bits(bits))]).unwrap();
            let (_, bytes) = w.finish_into_inner(completed(0)).unwrap();
            let r = open_mem("mem", &bytes);
            let got = &r.samples(1).unwrap()[0].1[0];
            prop_assert!(matches!(got, Value::F64(x) if x.to_bits() == bits));
        }
    }

    /// Byte offset where the samples start in a record of [`all_types_header`].
    fn body_start(bytes: &[u8]) -> usize {
        16 + u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize
    }

    fn err(bytes: &[u8]) -> String {
        Record::from_bytes("runs/a/record", bytes).unwrap_err().to_string()
    }

    #[test]
    fn truncation_messages_say_where_and_what_to_do() {
        let (bytes, _) = write_all_types(3, completed(30_000_000));
        let body = body_start(&bytes);
        // Samples in file order: g0 at 0 s, g1 at 0 s, g0 at 10 ms, g0 at 20 ms, g1 at 20 ms.
        // Cut inside the second.
        let sample_len = 1 + 2 + 8 + 24 + 8 + 8 + 1 + 32 + (24 + 8 + 1) + 4; // group 0, radio.tx empty at k = 0
        let cut = body + sample_len + 5;
        assert_eq!(
            err(&bytes[..cut]),
            format!(
                "runs/a/record: truncated after 1 sample (last at t = 0 s): the file ends at byte {cut}, inside sample 2; the run that wrote it did not finish; re-run it"
            )
        );
        let end_at = bytes.len() - 32 - (1 + 8 + 8 + 1 + 4);
        assert_eq!(bytes[end_at], TAG_END);
        assert_eq!(
            err(&bytes[..end_at]),
            format!(
                "runs/a/record: truncated after 5 samples (last at t = 0.02 s): the file ends at byte {end_at}, where the next sample or the end block should start; the run that wrote it did not finish; re-run it"
            )
        );
        let cut = bytes.len() - 1;
        assert_eq!(
            err(&bytes[..cut]),
            format!(
                "runs/a/record: truncated after 5 samples (last at t = 0.02 s): the file ends at byte {cut}, inside the end block; the run that wrote it did not finish; re-run it"
            )
        );
        assert_eq!(
            err(&bytes[..20]),
            "runs/a/record: truncated after 0 samples: the file ends at byte 20, inside the header; the run that wrote it did not finish; re-run it"
        );
    }

    #[test]
    fn corruption_messages_say_where_and_what_to_do() {
        let (bytes, _) = write_all_types(3, completed(30_000_000));
        let body = body_start(&bytes);

        let mut b = bytes.clone();
        b[0] = b'G';
        assert_eq!(
            err(&b),
            "runs/a/record: not a shipland record (bad magic \"GHIPREC\\x00\", expected \"SHIPREC\\0\"); give the path of a record written by shipland"
        );
        assert_eq!(
            err(b"{\"a\": 1}\n"),
            "runs/a/record: not a shipland record (bad magic \"{\\\"a\\\": 1}\", expected \"SHIPREC\\0\"); give the path of a record written by shipland"
        );

        let mut b = bytes.clone();
        b[8] = 3;
        assert_eq!(
            err(&b),
            "runs/a/record: unsupported record format version 3 (this build reads versions 1 to 2); read it with the shipland that wrote it"
        );

        let mut b = bytes.clone();
        b[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
        assert_eq!(
            err(&b),
            "runs/a/record: corrupted at byte 12 (in the header): header length 4294967295 exceeds the limit of 16777216 bytes; the file is damaged: restore it from a copy or re-run the simulation that wrote it"
        );

        let mut b = bytes.clone();
        b[16] = b'[';
        assert!(err(&b).starts_with(
            "runs/a/record: corrupted at byte 16 (in the header): the header is not a record header in JSON: "
        ));

        // The tag of the second sample.
        let second = body + 1 + 2 + 8 + 24 + 8 + 8 + 1 + 32 + 33 + 4;
        let mut b = bytes.clone();
        b[second] = 0;
        assert_eq!(
            err(&b),
            format!(
                "runs/a/record: corrupted at byte {second} (after sample 1 at t = 0 s): unknown tag byte 0x00 (a sample starts with 0x53, the end block with 0x45); the file is damaged: restore it from a copy or re-run the simulation that wrote it"
            )
        );
        let mut b = bytes.clone();
        b[second + 1] = 9;
        assert_eq!(
            err(&b),
            format!(
                "runs/a/record: corrupted at byte {} (in sample 2, after sample 1 at t = 0 s): group index 9 is out of range (the header has 2 groups); the file is damaged: restore it from a copy or re-run the simulation that wrote it",
                second + 1
            )
        );
        // ctl.armed of the first sample: bool byte.
        let armed = body + 1 + 2 + 8 + 24 + 8 + 8;
        let mut b = bytes.clone();
        b[armed] = 7;
        assert_eq!(
            err(&b),
            format!(
                "runs/a/record: corrupted at byte {armed} (in sample 1, before the first sample): signal uav1/ctl.armed: bool byte 0x07 is neither 0 nor 1; the file is damaged: restore it from a copy or re-run the simulation that wrote it"
            )
        );
        // ref.valid, inside a message.
        let valid = armed + 1 + 32 + 24 + 8;
        let mut b = bytes.clone();
        b[valid] = 2;
        assert!(
            err(&b).contains(": signal ref.valid: bool byte 0x02 is neither 0 nor 1;"),
            "{}",
            err(&b)
        );

        // The sample count in the end block.
        let count_at = bytes.len() - 32 - 4 - 1 - 8;
        let mut b = bytes.clone();
        b[count_at] = 4;
        assert_eq!(
            err(&b),
            format!(
                "runs/a/record: corrupted at byte {count_at} (in the end block, after sample 5 at t = 0.02 s): the end block counts 4 samples but the file holds 5; the file is damaged: restore it from a copy or re-run the simulation that wrote it"
            )
        );
        let mut b = bytes.clone();
        b.push(0);
        assert_eq!(
            err(&b),
            format!(
                "runs/a/record: corrupted at byte {} (in the end block, after sample 5 at t = 0.02 s): 1 unexpected byte after the end block; the file is damaged: restore it from a copy or re-run the simulation that wrote it",
                bytes.len()
            )
        );

        // A value byte: every field still parses, only the checksum finds it.
        let mut b = bytes.clone();
        b[body + 11] ^= 1;
        let expected = hex(&b[b.len() - 32..]);
        let found = hex(&Sha256::digest(&b[..b.len() - 32]));
        assert_eq!(
            err(&b),
            format!(
                "runs/a/record: checksum mismatch: the file is corrupted (expected {expected}, found {found}); restore it from a copy or re-run the simulation that wrote it"
            )
        );
    }

    #[test]
    fn a_packet_longer_than_its_type_allows_is_corruption_not_an_allocation() {
        let (bytes, _) = write_all_types(1, completed(0));
        let body = body_start(&bytes);
        let len_at = body + 1 + 2 + 8 + 24 + 8 + 8 + 1 + 32 + 33;
        let mut b = bytes.clone();
        b[len_at..len_at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(
            err(&b).contains(&format!(
                "corrupted at byte {len_at} (in sample 1, before the first sample): signal radio.tx: packet length 4294967295 exceeds the signal's max_len 64;"
            )),
            "{}",
            err(&b)
        );
    }
}

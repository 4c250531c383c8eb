//! Piccolo-like frames: encoding, and a streaming decoder that resynchronises.
//!
//! # A frame on the wire (every field big-endian)
//! ```text
//! byte  0–1   sync 0x5A 0xA5
//!       2–3   destination address
//!       4–5   source address
//!       6–7   sequence number (per sender and stream, wrapping)
//!       8–9   acknowledged sequence number
//!       10    stream (what the payload is: see `crate::payload`)
//!       11    flags
//!       12    payload size n (0–255)
//!       13    header checksum: XOR of bytes 0–12
//!       14…   payload (n bytes)
//!       14+n  CRC-16 of the payload (2 bytes)
//! ```
//! The layout of the Piccolo autopilot's ground-station protocol (Cloud Cap
//! Technology, *Piccolo System User's Guide*; the same fields as the public
//! re-implementation in LSTS DUNE). The CRC is CRC-16/CCITT-FALSE (polynomial
//! 0x1021, initial value 0xFFFF, no reflection, no final XOR).
//!
//! # Decoding
//! [`Decoder::push`] takes bytes in pieces of any size, in order, and yields every
//! good frame; it never panics and holds at most one frame's worth of bytes
//! ([`MAX_FRAME`]). Bytes before a sync pattern are skipped and counted as garbage;
//! a header whose checksum fails, or a frame whose CRC fails, costs one byte: the
//! search for the next sync starts at the byte after the false sync, so a frame
//! that starts inside garbage or inside a damaged frame is still found. Every
//! return to sync after lost bytes counts as one resynchronisation.

/// The two sync bytes that open every frame.
pub const SYNC: [u8; 2] = [0x5A, 0xA5];
/// Bytes of the header, sync included.
pub const HEADER_LEN: usize = 14;
/// The largest payload.
pub const MAX_PAYLOAD: usize = 255;
/// Bytes of the CRC after the payload.
pub const CRC_LEN: usize = 2;
/// The longest frame on the wire.
pub const MAX_FRAME: usize = HEADER_LEN + MAX_PAYLOAD + CRC_LEN;

/// One frame, as the fields of its header and its payload.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Frame {
    pub dest: u16,
    pub source: u16,
    pub sequence: u16,
    pub ack: u16,
    pub stream: u8,
    pub flags: u8,
    pub payload: Vec<u8>,
}

/// Why a frame cannot be encoded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum EncodeError {
    #[error("payload of {0} bytes is longer than a frame carries ({MAX_PAYLOAD}); split it over several frames")]
    PayloadTooLong(usize),
}

/// CRC-16/CCITT-FALSE of `data` (check value: `crc16(b"123456789") == 0x29B1`).
pub fn crc16(data: &[u8]) -> u16 {
    let mut crc: u16 = 0xFFFF;
    for &b in data {
        crc ^= (b as u16) << 8;
        for _ in 0..8 {
            crc = if crc & 0x8000 != 0 {
                (crc << 1) ^ 0x1021
            } else {
                crc << 1
            };
        }
    }
    crc
}

/// XOR of the header's first 13 bytes.
fn header_checksum(h: &[u8]) -> u8 {
    h[..HEADER_LEN - 1].iter().fold(0, |a, b| a ^ b)
}

impl Frame {
    /// Bytes this frame takes on the wire.
    pub fn wire_len(&self) -> usize {
        HEADER_LEN + self.payload.len() + CRC_LEN
    }

    /// Appends the frame's bytes to `out`.
    pub fn encode_into(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let n = self.payload.len();
        if n > MAX_PAYLOAD {
            return Err(EncodeError::PayloadTooLong(n));
        }
        let start = out.len();
        out.extend_from_slice(&SYNC);
        for v in [self.dest, self.source, self.sequence, self.ack] {
            out.extend_from_slice(&v.to_be_bytes());
        }
        out.extend_from_slice(&[self.stream, self.flags, n as u8]);
        let x = header_checksum(&out[start..start + HEADER_LEN - 1]);
        out.push(x);
        out.extend_from_slice(&self.payload);
        out.extend_from_slice(&crc16(&self.payload).to_be_bytes());
        Ok(())
    }

    /// The frame's bytes.
    pub fn encode(&self) -> Result<Vec<u8>, EncodeError> {
        let mut v = Vec::with_capacity(self.wire_len());
        self.encode_into(&mut v)?;
        Ok(v)
    }
}

/// What a decoder has seen, counted since it was made.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct DecodeStats {
    /// Good frames yielded.
    pub frames: u64,
    /// Bytes skipped while looking for a sync pattern.
    pub garbage_bytes: u64,
    /// Headers whose checksum failed.
    pub bad_header: u64,
    /// Frames whose CRC failed.
    pub bad_crc: u64,
    /// Returns to sync after bytes were lost.
    pub resyncs: u64,
}

/// A streaming frame decoder; see the module doc.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Decoder {
    buf: Vec<u8>,
    /// Bytes were lost since the last good frame (the next one is a resync).
    lost: bool,
    pub stats: DecodeStats,
}

impl Decoder {
    /// A decoder with nothing buffered.
    pub fn new() -> Decoder {
        Decoder::default()
    }

    /// Bytes held that are not yet a whole frame.
    pub fn pending(&self) -> usize {
        self.buf.len()
    }

    /// Feeds `bytes`, calling `frame` with each good frame completed by them.
    pub fn push(&mut self, mut bytes: &[u8], frame: &mut dyn FnMut(Frame)) {
        // Take bytes in chunks no longer than a frame, so the buffer stays bounded.
        while !bytes.is_empty() {
            let room = MAX_FRAME.saturating_sub(self.buf.len()).max(1);
            let (now, rest) = bytes.split_at(room.min(bytes.len()));
            self.buf.extend_from_slice(now);
            bytes = rest;
            self.drain(frame);
        }
    }

    /// Feeds `bytes` and returns the good frames they complete.
    pub fn push_collect(&mut self, bytes: &[u8]) -> Vec<Frame> {
        let mut out = Vec::new();
        self.push(bytes, &mut |f| out.push(f));
        out
    }

    /// Parses every whole frame at the front of the buffer.
    fn drain(&mut self, frame: &mut dyn FnMut(Frame)) {
        let mut at = 0;
        loop {
            // Find the next sync pattern (a lone 0x5A at the end may start one).
            let rest = &self.buf[at..];
            let Some(s) = rest.windows(2).position(|w| w == SYNC) else {
                let keep = usize::from(rest.last() == Some(&SYNC[0]));
                let n = rest.len() - keep;
                self.skip(n);
                at += n;
                break;
            };
            self.skip(s);
            at += s;
            let rest = &self.buf[at..];
            if rest.len() < HEADER_LEN {
                break;
            }
            if header_checksum(rest) != rest[HEADER_LEN - 1] {
                self.stats.bad_header += 1;
                self.lost = true;
                at += 1;
                continue;
            }
            let n = rest[12] as usize;
            let len = HEADER_LEN + n + CRC_LEN;
            if rest.len() < len {
                break;
            }
            let payload = &rest[HEADER_LEN..HEADER_LEN + n];
            let crc = u16::from_be_bytes([rest[HEADER_LEN + n], rest[HEADER_LEN + n + 1]]);
            if crc16(payload) != crc {
                self.stats.bad_crc += 1;
                self.lost = true;
                at += 1;
                continue;
            }
            let be = |i: usize| u16::from_be_bytes([rest[i], rest[i + 1]]);
            let f = Frame {
                dest: be(2),
                source: be(4),
                sequence: be(6),
                ack: be(8),
                stream: rest[10],
                flags: rest[11],
                payload: payload.to_vec(),
            };
            if self.lost {
                self.stats.resyncs += 1;
                self.lost = false;
            }
            self.stats.frames += 1;
            at += len;
            frame(f);
        }
        self.buf.drain(..at);
    }

    fn skip(&mut self, n: usize) {
        if n > 0 {
            self.stats.garbage_bytes += n as u64;
            self.lost = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(n: usize) -> Frame {
        Frame {
            dest: 0x0102,
            source: 0x0304,
            sequence: 7,
            ack: 6,
            stream: 2,
            flags: 0x80,
            payload: (0..n as u8).collect(),
        }
    }

    #[test]
    fn crc_check_value() {
        assert_eq!(crc16(b"123456789"), 0x29B1);
    }

    #[test]
    fn layout_is_the_documented_one() {
        let b = frame(3).encode().unwrap();
        assert_eq!(&b[..13], &[0x5A, 0xA5, 1, 2, 3, 4, 0, 7, 0, 6, 2, 0x80, 3]);
        assert_eq!(b[13], b[..13].iter().fold(0, |a, x| a ^ x));
        assert_eq!(&b[14..17], &[0, 1, 2]);
        assert_eq!(u16::from_be_bytes([b[17], b[18]]), crc16(&[0, 1, 2]));
        assert_eq!(b.len(), frame(3).wire_len());
    }

    #[test]
    fn too_long_a_payload_is_refused() {
        let f = Frame {
            payload: vec![0; 256],
            ..frame(0)
        };
        let e = f.encode().unwrap_err();
        assert_eq!(
            e.to_string(),
            "payload of 256 bytes is longer than a frame carries (255); split it over several frames"
        );
    }

    #[test]
    fn frames_split_anywhere_come_out_whole() {
        let mut bytes = Vec::new();
        for n in [0, 1, 40, 255] {
            frame(n).encode_into(&mut bytes).unwrap();
        }
        for cut in 0..bytes.len() {
            let mut d = Decoder::new();
            let mut got = d.push_collect(&bytes[..cut]);
            got.extend(d.push_collect(&bytes[cut..]));
            assert_eq!(got.iter().map(|f| f.payload.len()).collect::<Vec<_>>(), [0, 1, 40, 255]);
            assert_eq!(
                d.stats,
                DecodeStats {
                    frames: 4,
                    ..Default::default()
                }
            );
            assert_eq!(d.pending(), 0);
        }
    }

    #[test]
    fn garbage_before_a_frame_is_counted_and_resynchronised() {
        let mut bytes = vec![0x00, 0x5A, 0x5A, 0xA5, 0x11];
        frame(5).encode_into(&mut bytes).unwrap();
        let mut d = Decoder::new();
        let got = d.push_collect(&bytes);
        assert_eq!(got, [frame(5)]);
        assert_eq!(d.stats.resyncs, 1);
        assert!(d.stats.garbage_bytes >= 2);
    }

    #[test]
    fn a_damaged_frame_is_dropped_and_the_next_found() {
        let mut bytes = frame(20).encode().unwrap();
        bytes[20] ^= 0x10; // in the payload: CRC fails
        frame(4).encode_into(&mut bytes).unwrap();
        let mut d = Decoder::new();
        assert_eq!(d.push_collect(&bytes), [frame(4)]);
        assert_eq!((d.stats.bad_crc, d.stats.resyncs, d.stats.frames), (1, 1, 1));
    }
}

//! The link's codec against random input: round trips, random bytes, truncation and
//! bit flips (property tests), and 10⁶ random frames through one decoder amid
//! garbage (a bounded test). The fuzz target `fuzz/fuzz_targets/link_decoder.rs`
//! runs the same decoder with coverage guidance, outside CI.

use proptest::prelude::*;
use shipland_link::codec::{Decoder, Frame, HEADER_LEN, MAX_FRAME, MAX_PAYLOAD};
use shipland_link::payload::{Command, Telemetry};

fn frame() -> impl Strategy<Value = Frame> {
    (
        any::<u16>(),
        any::<u16>(),
        any::<u16>(),
        any::<u16>(),
        any::<u8>(),
        any::<u8>(),
        prop::collection::vec(any::<u8>(), 0..=MAX_PAYLOAD),
    )
        .prop_map(|(dest, source, sequence, ack, stream, flags, payload)| Frame {
            dest,
            source,
            sequence,
            ack,
            stream,
            flags,
            payload,
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn frames_round_trip_in_any_pieces(frames in prop::collection::vec(frame(), 1..8), piece in 1usize..300) {
        let mut bytes = Vec::new();
        for f in &frames {
            f.encode_into(&mut bytes).unwrap();
        }
        let mut d = Decoder::new();
        let mut got = Vec::new();
        for p in bytes.chunks(piece) {
            got.extend(d.push_collect(p));
        }
        prop_assert_eq!(got, frames);
        prop_assert_eq!(d.pending(), 0);
        prop_assert_eq!(d.stats.garbage_bytes + d.stats.bad_crc + d.stats.bad_header + d.stats.resyncs, 0);
    }

    #[test]
    fn random_bytes_never_panic_and_stay_bounded(bytes in prop::collection::vec(any::<u8>(), 0..4000), piece in 1usize..500) {
        let mut d = Decoder::new();
        for p in bytes.chunks(piece) {
            for f in d.push_collect(p) {
                // Whatever it yields was in the input, byte for byte.
                let enc = f.encode().unwrap();
                prop_assert!(bytes.windows(enc.len()).any(|w| w == enc.as_slice()));
            }
            prop_assert!(d.pending() < MAX_FRAME);
        }
    }

    #[test]
    fn a_truncated_frame_yields_nothing_and_the_next_one_is_found(f in frame(), g in frame(), cut in 0usize..MAX_FRAME) {
        let mut bytes = f.encode().unwrap();
        let cut = cut % bytes.len();
        bytes.truncate(cut);
        let mut d = Decoder::new();
        prop_assert!(d.push_collect(&bytes).is_empty());
        // Frames after the stump: found once the bytes after the stump's header
        // outnumber what it declared (its CRC then fails and the search goes on from
        // the byte after its sync), so at the latest after one frame's length.
        let next = g.encode().unwrap();
        let mut got = Vec::new();
        let mut pushed = 0;
        while pushed <= 2 * MAX_FRAME {
            got.extend(d.push_collect(&next));
            pushed += next.len();
        }
        prop_assert!(got.contains(&g));
        prop_assert!(d.pending() < MAX_FRAME);
    }

    #[test]
    fn any_one_bit_flip_is_caught(f in frame(), bit in 0usize..(8 * MAX_FRAME)) {
        let good = f.encode().unwrap();
        let bit = bit % (good.len() * 8);
        let mut bad = good.clone();
        bad[bit / 8] ^= 1 << (bit % 8);
        let mut d = Decoder::new();
        let got = d.push_collect(&bad);
        // The header's XOR catches one flipped bit in the header, the CRC one in the
        // payload or in itself; a flipped sync bit hides the frame altogether.
        prop_assert!(got.iter().all(|g| g.encode().unwrap() != good), "flip of bit {} passed", bit);
        prop_assert!(!got.contains(&f));
    }

    #[test]
    fn payloads_of_any_length_decode_or_are_refused(p in prop::collection::vec(any::<u8>(), 0..64)) {
        prop_assert_eq!(Command::decode(&p).is_ok(), p.len() == Command::LEN);
        prop_assert_eq!(Telemetry::decode(&p).is_ok(), p.len() == Telemetry::LEN);
    }
}

/// A small deterministic generator, so the bounded test needs no seed handling.
struct SplitMix(u64);
impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

#[test]
fn a_million_random_frames_amid_garbage() {
    const N: usize = 1_000_000;
    let mut r = SplitMix(12);
    let mut d = Decoder::new();
    let mut found = 0usize;
    let mut sent_payload_bytes = 0u64;
    let mut got_payload_bytes = 0u64;
    let mut buf = Vec::with_capacity(2 * MAX_FRAME);
    for i in 0..N {
        buf.clear();
        // Every 16th frame comes after a little garbage without sync bytes.
        if i % 16 == 0 {
            for _ in 0..(r.next() % 20) {
                buf.push((r.next() % 0x5A) as u8);
            }
        }
        let n = (r.next() % 48) as usize;
        let f = Frame {
            dest: r.next() as u16,
            source: r.next() as u16,
            sequence: i as u16,
            ack: 0,
            stream: (r.next() % 3) as u8,
            flags: 0,
            payload: (0..n).map(|_| r.next() as u8).collect(),
        };
        sent_payload_bytes += n as u64;
        f.encode_into(&mut buf).unwrap();
        d.push(&buf, &mut |g| {
            found += 1;
            got_payload_bytes += g.payload.len() as u64;
        });
        assert!(d.pending() < MAX_FRAME);
    }
    assert_eq!(found, N);
    assert_eq!(got_payload_bytes, sent_payload_bytes);
    assert_eq!(d.stats.frames, N as u64);
    assert!(d.stats.garbage_bytes > 0 && d.stats.resyncs > 0);
    let _ = HEADER_LEN;
}

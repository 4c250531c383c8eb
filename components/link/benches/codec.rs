//! Frames per second through the codec: encoding, and decoding a stream of frames
//! (the telemetry and command frames the autoland sends), against copying the same
//! bytes (the baseline).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use shipland_link::codec::{Decoder, Frame};
use shipland_link::payload::{Command, Telemetry};
use std::hint::black_box;

fn frames() -> Vec<Frame> {
    (0..1000u16)
        .map(|i| Frame {
            dest: 1,
            source: 101,
            sequence: i,
            ack: 0,
            stream: 1 + (i % 2) as u8,
            flags: 0,
            payload: if i % 2 == 0 {
                Command {
                    cmd_seq: i as u32,
                    ..Default::default()
                }
                .encode()
            } else {
                Telemetry {
                    gps_measured_at_ms: i as u32,
                    ..Default::default()
                }
                .encode()
            },
        })
        .collect()
}

fn codec(c: &mut Criterion) {
    let frames = frames();
    let mut stream = Vec::new();
    for f in &frames {
        f.encode_into(&mut stream).unwrap();
    }
    let mut g = c.benchmark_group("codec");
    g.throughput(Throughput::Elements(frames.len() as u64));
    g.bench_function("encode 1000 frames", |b| {
        let mut out = Vec::with_capacity(stream.len());
        b.iter(|| {
            out.clear();
            for f in &frames {
                f.encode_into(&mut out).unwrap();
            }
            black_box(out.len())
        })
    });
    g.bench_function("decode 1000 frames", |b| {
        b.iter(|| {
            let mut d = Decoder::new();
            let mut n = 0;
            d.push(black_box(&stream), &mut |f| n += f.payload.len());
            black_box(n)
        })
    });
    g.bench_function("baseline: copy the same bytes", |b| {
        let mut out = Vec::with_capacity(stream.len());
        b.iter(|| {
            out.clear();
            out.extend_from_slice(black_box(&stream));
            black_box(out.len())
        })
    });
    g.finish();
}

criterion_group!(benches, codec);
criterion_main!(benches);

//! The `ship` kind's step cost: `Harness::step` per call (one output and one
//! update, as a graph makes them) in calm water and in sea state 3 with 150 wave
//! components, against two hand-written baselines of the bare maths for the same
//! sea, without ports or the harness: the kind's own algorithm (the phasors
//! turned one step, [`shipland_ship::phasor`], then the track, the attitude and
//! the net's points) and the closed form it replaces (one sine and cosine per
//! component per step, [`shipland_ship::response::motion_at`]).
//!
//! Run: `cargo bench -p shipland-ship --bench step_cost`. Besides criterion's
//! timings it prints the ratios, measured in the same run.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use shipland_framework::harness::Harness;
use shipland_framework::registry::Kind;
use shipland_framework::rng::RngStream;
use shipland_ship::frame::attitude;
use shipland_ship::net::NetGeometry;
use shipland_ship::phasor::Phasors;
use shipland_ship::rao::{EncounteredWave, Hull};
use shipland_ship::response::{ResponseTerm, motion_at};
use shipland_ship::seaway::Seaway;
use shipland_ship::{Ship, ShipParams};
use std::hint::black_box;
use std::time::Instant;

const SEA_STATE_3: &str = include_str!("../../../models/environment/sea_state_3.ron");
const RATE_HZ: f64 = 100.0;

fn harness(params: &str) -> Harness {
    Harness::new(&shipland_ship::registry(), "ship", params, RATE_HZ).expect("bench ship builds")
}

/// The sea-state-3 frigate's terms and net, built by hand.
fn bare() -> (Vec<ResponseTerm>, NetGeometry, f64) {
    let mut p: ShipParams = ron::from_str(&Ship::defaults()).expect("defaults parse");
    #[derive(serde::Deserialize)]
    struct SeaFile {
        sea: shipland_ship::seaway::SeaParams,
    }
    p.sea = ron::from_str::<SeaFile>(SEA_STATE_3).expect("sea state parses").sea;
    let mut rng = RngStream::new(0, "bench", "seaway");
    let sea = Seaway::synthesise(&p.sea.wave_spectrum(), 150, p.wave_propagation_rad(), &mut rng);
    let hull = Hull::new(&p.hull);
    let terms = sea
        .components()
        .iter()
        .map(|c| {
            let w = EncounteredWave::new(c.omega, p.sea.wave_from_rad(), p.speed_m_s);
            ResponseTerm::new(&hull, &w, c.amplitude_m, c.phase_rad)
        })
        .collect();
    (terms, NetGeometry::new(&p.net), p.speed_m_s)
}

/// The track, attitude and net of one step, from its motion.
fn place(m: shipland_ship::response::Motion, net: &NetGeometry, u: f64, t: f64) -> Vector3<f64> {
    let cg = Vector3::new(u * t, 0.0, m.heave);
    net.place(cg, &attitude(m.roll, m.pitch, 0.0)).center
}

/// One step of the closed form at time `t`.
fn closed_form_step(terms: &[ResponseTerm], net: &NetGeometry, u: f64, t: f64) -> Vector3<f64> {
    place(motion_at(terms, t), net, u, t)
}

/// One step of the kind's algorithm: turn the phasors to step `n`.
fn phasor_step(p: &mut Phasors, terms: &[ResponseTerm], net: &NetGeometry, u: f64, n: u64) -> Vector3<f64> {
    p.seek(terms, n);
    place(p.motion(terms), net, u, n as f64 / RATE_HZ)
}

fn per_call_ns(mut f: impl FnMut(), n: u32) -> f64 {
    let t0 = Instant::now();
    for _ in 0..n {
        f();
    }
    t0.elapsed().as_nanos() as f64 / n as f64
}

fn bench(c: &mut Criterion) {
    let mut calm = harness("()");
    c.bench_function("ship step, calm water", |b| b.iter(|| calm.step().unwrap()));
    let mut rough = harness(SEA_STATE_3);
    c.bench_function("ship step, sea state 3, 150 components", |b| {
        b.iter(|| rough.step().unwrap())
    });
    let (terms, net, u) = bare();
    let period_ns = (1e9 / RATE_HZ) as u64;
    let mut phasors = Phasors::new(&terms, period_ns);
    let mut n = 0u64;
    c.bench_function("bare maths, phasors, sea state 3, 150 components", |b| {
        b.iter(|| {
            n += 1;
            black_box(phasor_step(&mut phasors, black_box(&terms), &net, u, n))
        })
    });
    let mut t = 0.0;
    c.bench_function("bare maths, closed form, sea state 3, 150 components", |b| {
        b.iter(|| {
            t += 1.0 / RATE_HZ;
            black_box(closed_form_step(black_box(&terms), &net, u, t))
        })
    });

    // The ratios, measured in one run (the same number of calls each).
    let calls = 200_000;
    let mut h = harness(SEA_STATE_3);
    let harness_ns = per_call_ns(|| h.step().unwrap(), calls);
    let mut phasors = Phasors::new(&terms, period_ns);
    let mut n = 0u64;
    let phasor_ns = per_call_ns(
        || {
            n += 1;
            black_box(phasor_step(&mut phasors, black_box(&terms), &net, u, n));
        },
        calls,
    );
    let mut t = 0.0;
    let closed_ns = per_call_ns(
        || {
            t += 1.0 / RATE_HZ;
            black_box(closed_form_step(black_box(&terms), &net, u, t));
        },
        calls,
    );
    let mut calm_h = harness("()");
    let calm_ns = per_call_ns(|| calm_h.step().unwrap(), calls);
    println!(
        "ship step, sea state 3, 150 components: {harness_ns:.0} ns with the harness, {phasor_ns:.0} ns bare phasors \
         (harness / bare {:.2}), {closed_ns:.0} ns bare closed form (closed form / phasors {:.1}); calm water \
         {calm_ns:.0} ns. At {RATE_HZ} Hz: {:.1} ms of CPU per simulated minute.",
        harness_ns / phasor_ns,
        closed_ns / phasor_ns,
        harness_ns * RATE_HZ * 60.0 * 1e-6
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! The scheduler's overhead: `benches/scheduler_chain.ron` (ten small blocks) run for
//! 10⁵ base steps by the graph executor, against two baselines measured in the same
//! run:
//! - the same ten components, each on its bench `Harness`, driven by a hand-written
//!   loop that steps each and copies each output to its consumer's input: the same
//!   component calls with the same checks (NaN and feedthrough), so that ratio is the
//!   price of the scheduler itself;
//! - the physical limit: the ten blocks' maths written out in one loop (no trait
//!   objects, no ports, no checks), the same numbers bit for bit.
//!
//! Run: `cargo bench --bench scheduler`. Besides criterion's timings it prints both
//! ratios (target for the first ≤ 1.2) and component-steps per second.

use criterion::{Criterion, criterion_group, criterion_main};
use shipland_framework::exec::{NoObserver, Simulation};
use shipland_framework::graph::build::{LoadOptions, load};
use shipland_framework::harness::Harness;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

const STEPS: u64 = 100_000;
const GRAPH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/scheduler_chain.ron");

fn run_graph() -> u64 {
    let registry = shipland_components::registry();
    let model = load(Path::new(GRAPH), &registry, &LoadOptions::default()).expect("bench graph loads");
    let mut sim = Simulation::new(model);
    let out = sim.run(&mut NoObserver);
    assert_eq!(out.steps, STEPS, "{:?}", out.reason);
    let mean = sim.reports()["c10_probe"]["mean"].as_f64().unwrap_or(f64::NAN);
    GRAPH_MEAN.with(|m| m.set(mean));
    out.component_steps
}

thread_local! {
    /// The probe's mean from the last graph run.
    static GRAPH_MEAN: std::cell::Cell<f64> = const { std::cell::Cell::new(f64::NAN) };
}

/// The same blocks and parameters, wired by hand.
fn run_hand_wired() -> u64 {
    let r = shipland_components::registry();
    let h = |kind: &str, params: &str| Harness::with_seed(&r, kind, params, 1000.0, 1).expect("bench block builds");
    let mut wave = h("sine", "(amplitude: 2.0, frequency_hz: 0.5, unit: \"m\")");
    let mut noise = h("gaussian_noise", "(sigma: 0.1, unit: \"m\")");
    let mut mix = h("sum", "()");
    let mut scale = h("gain", "(k: 0.5)");
    let mut lag = h("first_order_lag", "(tau_s: 0.2)");
    let mut reference = h("constant", "(value: 0.3, unit: \"m\")");
    let mut err = h("sum", "(signs: [1.0, -1.0])");
    let mut int = h("integrator", "(unit_in: \"m\", unit_out: \"m s\")");
    let mut out = h("gain", "(k: 2.0)");
    let mut probe = h("probe", "()");
    let mut calls = 0;
    for _ in 0..STEPS {
        // Output order as the scheduler would find it: producers before feedthrough consumers.
        wave.step().unwrap();
        noise.step().unwrap();
        mix.set_input_at(0, wave.output_at(0));
        mix.set_input_at(1, noise.output_at(0));
        mix.step().unwrap();
        scale.set_input_at(0, mix.output_at(0));
        scale.step().unwrap();
        lag.set_input_at(0, scale.output_at(0));
        lag.step().unwrap();
        reference.step().unwrap();
        err.set_input_at(0, lag.output_at(0));
        err.set_input_at(1, reference.output_at(0));
        err.step().unwrap();
        int.set_input_at(0, err.output_at(0));
        int.step().unwrap();
        out.set_input_at(0, int.output_at(0));
        out.step().unwrap();
        probe.set_input_at(0, out.output_at(0));
        probe.step().unwrap();
        calls += 10;
    }
    black_box(probe.output_index("none"));
    calls
}

/// The ten blocks' maths in one loop, as the components compute them (same order of
/// operations, same random stream), without the framework: the physical limit.
fn run_direct() -> u64 {
    use shipland_framework::math;
    use shipland_framework::rng::RngStream;
    let dt = 1e-3;
    let omega = math::TAU * 0.5;
    // The noise block's stream: its path in the bench graph and its stream's name.
    let mut rng = RngStream::new(1, "c02_noise", "noise");
    let mut noise = rng.gaussian(0.0, 0.1);
    let decay = math::exp(-dt / 0.2);
    let (mut lag, mut int) = (0.0f64, 0.0f64);
    let (mut n, mut sum, mut lo, mut hi) = (0u64, 0.0f64, f64::INFINITY, f64::NEG_INFINITY);
    for step in 0..STEPS {
        let t = shipland_framework::time::Time(step * 1_000_000).as_secs_f64();
        let wave = 2.0 * math::sin(omega * t);
        let mix = wave + noise;
        let scale = 0.5 * mix;
        let lag_y = lag;
        let err = lag_y - 0.3;
        let int_y = int;
        let out = 2.0 * int_y;
        // Updates.
        noise = rng.gaussian(0.0, 0.1);
        lag = scale + (lag - scale) * decay;
        int = (int + dt * err).clamp(f64::NEG_INFINITY, f64::INFINITY);
        n += 1;
        sum += out;
        lo = lo.min(out);
        hi = hi.max(out);
    }
    black_box((sum, lo, hi));
    MEAN.with(|m| m.set(sum / n as f64));
    n * 10
}

thread_local! {
    /// The probe's mean from the last direct run, to check it against the graph's.
    static MEAN: std::cell::Cell<f64> = const { std::cell::Cell::new(f64::NAN) };
}

fn best_of(n: usize, f: fn() -> u64) -> (f64, u64) {
    let mut best = f64::INFINITY;
    let mut calls = 0;
    for _ in 0..n {
        let t = Instant::now();
        calls = black_box(f());
        best = best.min(t.elapsed().as_secs_f64());
    }
    (best, calls)
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("scheduler_10_blocks_1e5_steps");
    g.sample_size(10);
    g.bench_function("graph_executor", |b| b.iter(run_graph));
    g.bench_function("hand_wired_loop", |b| b.iter(run_hand_wired));
    g.bench_function("maths_called_directly", |b| b.iter(run_direct));
    g.finish();

    // The ratios, from interleaved best-of runs in this same process.
    let (mut tg, mut th, mut td) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let mut calls = 0;
    for _ in 0..5 {
        let (a, n) = best_of(1, run_graph);
        let (b, _) = best_of(1, run_hand_wired);
        let (c, _) = best_of(1, run_direct);
        tg = tg.min(a);
        th = th.min(b);
        td = td.min(c);
        calls = n;
    }
    println!(
        "scheduler: graph {:.2} ms, hand-wired harnesses {:.2} ms (ratio {:.3}, target ≤ 1.2), maths alone {:.2} ms (ratio {:.2})",
        tg * 1e3,
        th * 1e3,
        tg / th,
        td * 1e3,
        tg / td
    );
    let (a, b) = (GRAPH_MEAN.with(|m| m.get()), MEAN.with(|m| m.get()));
    println!(
        "scheduler: the probe's mean {a:?} in the graph, {b:?} from the maths alone ({})",
        if a.to_bits() == b.to_bits() {
            "the same bits"
        } else {
            "they differ: the baseline is not the same computation"
        }
    );
    println!(
        "scheduler: {:.2e} component-steps/s (graph), {:.2e} (hand-wired), {:.2e} (maths alone)",
        calls as f64 / tg,
        calls as f64 / th,
        calls as f64 / td
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);

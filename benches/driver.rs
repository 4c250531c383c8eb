//! What driving a model from outside costs, against running it in process, measured
//! in the same run:
//! - the sea-state-3 autoland run by `Simulation::run`, and the same model stepped
//!   by a driver's loop (`output`, then `update`, one base step at a time);
//! - the UAV subgraph alone, driven with its seven inputs set before every base step
//!   (what a replay, an FMU master or a hardware-in-the-loop peer does).
//!
//! Run: `cargo bench --bench driver`. It prints the ratio driver / run (target ≤ 1.05).

use criterion::{Criterion, criterion_group, criterion_main};
use shipland_framework::exec::{NoObserver, Simulation};
use shipland_framework::graph::build::{LoadOptions, StopChoice, load};
use shipland_framework::value::Value;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

const AUTOLAND: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/models/autoland_sea_state_3.ron");
const UAV: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/models/uav/silver_fox_uav.ron");

fn autoland() -> Simulation {
    let model = load(
        Path::new(AUTOLAND),
        &shipland_components::registry(),
        &LoadOptions::default(),
    )
    .expect("loads");
    Simulation::new(model)
}

fn run_in_process() -> u64 {
    let mut sim = autoland();
    sim.run(&mut NoObserver).steps
}

fn run_driven() -> u64 {
    let mut sim = autoland();
    loop {
        sim.output().expect("output");
        if sim.update(&mut NoObserver).expect("update").is_some() {
            return sim.step_index();
        }
    }
}

/// The UAV alone for 60 s at 100 Hz, its inputs set before every step.
fn run_uav_driven() -> u64 {
    let model = load(
        Path::new(UAV),
        &shipland_components::registry(),
        &LoadOptions {
            base_rate_hz: Some(100.0),
            stop: StopChoice::None,
            prefix: Some("uav".into()),
            seed: Some(1),
            ..LoadOptions::default()
        },
    )
    .expect("loads");
    let mut sim = Simulation::new(model);
    let m = sim.model();
    let idx = |n: &str| m.input(n).expect("input");
    let (wind, gps, turn, climb, speed, seq, cut) = (
        idx("wind"),
        idx("gps_common_error"),
        idx("turn_rate_cmd"),
        idx("climb_rate_cmd"),
        idx("airspeed_cmd"),
        idx("cmd_seq"),
        idx("cut"),
    );
    for n in 0..6000u64 {
        let t = n as f64 * 0.01;
        sim.set_input(wind, &Value::Vec3([0.0, 7.0, 0.0])).expect("wind");
        sim.set_input(gps, &Value::Vec3([0.5, -0.3, 1.0])).expect("gps");
        sim.set_input(turn, &Value::F64(0.02 * shipland_framework::math::sin(0.1 * t)))
            .expect("turn");
        sim.set_input(climb, &Value::F64(0.0)).expect("climb");
        sim.set_input(speed, &Value::F64(20.0)).expect("speed");
        sim.set_input(seq, &Value::I64((n / 5) as i64)).expect("seq");
        sim.set_input(cut, &Value::Bool(false)).expect("cut");
        sim.update(&mut NoObserver).expect("update");
    }
    sim.step_index()
}

fn best(f: fn() -> u64) -> f64 {
    let t = Instant::now();
    black_box(f());
    t.elapsed().as_secs_f64()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("driver_sea_state_3_autoland");
    g.sample_size(10);
    g.bench_function("simulation_run", |b| b.iter(run_in_process));
    g.bench_function("driver_output_update_loop", |b| b.iter(run_driven));
    g.bench_function("uav_alone_inputs_set_every_step", |b| b.iter(run_uav_driven));
    g.finish();
    let (mut tr, mut td, mut tu) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    for _ in 0..5 {
        tr = tr.min(best(run_in_process));
        td = td.min(best(run_driven));
        tu = tu.min(best(run_uav_driven));
    }
    println!(
        "driver: autoland run {:.2} ms, driven {:.2} ms, ratio {:.3} (target ≤ 1.05); the UAV alone, 6000 steps with 7 inputs set each: {:.2} ms ({:.2} µs per step)",
        tr * 1e3,
        td * 1e3,
        td / tr,
        tu * 1e3,
        tu * 1e6 / 6000.0
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);

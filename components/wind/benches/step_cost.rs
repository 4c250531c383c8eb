//! Step cost of kind `wind`: `Harness::step` per call, against a hand-written
//! baseline of the bare maths of the same step (scales at the height, the three
//! exact transitions, five normal draws, the mean profile), measured in the same run.
//! The kind computes the scales once per step (output and update share them).

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector2;
use shipland_framework::harness::Harness;
use shipland_framework::math;
use shipland_framework::rng::RngStream;
use shipland_framework::value::Value;
use shipland_wind::dryden;
use std::hint::black_box;

fn wind(c: &mut Criterion) {
    let mut g = c.benchmark_group("step_cost");
    let mut h = Harness::new(&shipland_wind::registry(), "wind", "()", 100.0).unwrap();
    h.set_input("position", Value::Vec3([0.0, 0.0, 30.0])).unwrap();
    h.set_input("airspeed", Value::F64(20.0)).unwrap();
    g.bench_function("wind at 100 Hz (Harness::step)", |b| b.iter(|| h.step().unwrap()));

    let mut h_calm = Harness::new(&shipland_wind::registry(), "wind", "(w20_kn: 0.0)", 100.0).unwrap();
    h_calm.set_input("position", Value::Vec3([0.0, 0.0, 30.0])).unwrap();
    h_calm.set_input("airspeed", Value::F64(20.0)).unwrap();
    g.bench_function("wind, no turbulence (Harness::step)", |b| {
        b.iter(|| h_calm.step().unwrap())
    });

    // Baseline: the same maths written out, no ports, no harness.
    let mean = shipland_wind::MeanWind::new(6.945, 19.5, 1.0 / 7.0, 3.0, 0.3);
    let mut rng = RngStream::new(1, "bench", "wind");
    let (mut u, mut v, mut w) = (0.1, Vector2::new(0.1, 0.2), Vector2::new(0.3, 0.1));
    let w20 = 15.0 * dryden::KNOT_M_S;
    g.bench_function("baseline: bare wind maths (one step)", |b| {
        b.iter(|| {
            let z = black_box(30.0);
            let s = dryden::low_altitude(z, w20);
            let vv = black_box(20.0);
            let (phi, q) = dryden::first_order_step(0.01 * vv / s.l_u);
            let sv = dryden::second_order_step(0.01 * vv / s.l_v);
            let sw = dryden::second_order_step(0.01 * vv / s.l_w);
            u = phi * u + q * rng.normal();
            v = sv.advance(v, Vector2::new(rng.normal(), rng.normal()));
            w = sw.advance(w, Vector2::new(rng.normal(), rng.normal()));
            // The output side: the mean profile and the gust (the scales are shared).
            let s2 = s;
            let m = mean.velocity(z);
            let gu = s2.sigma_u * u;
            let gv = dryden::second_order_output(s2.sigma_v, v);
            let gw = dryden::second_order_output(s2.sigma_w, w);
            [m[0] + gu, m[1] + gv, m[2] + gw]
        })
    });
    // For scale: one normal draw, and one libm pow.
    g.bench_function("baseline: one normal draw", |b| b.iter(|| rng.normal()));
    g.bench_function("baseline: one math::pow", |b| b.iter(|| math::pow(black_box(0.2), 1.2)));
    g.finish();
}

criterion_group!(benches, wind);
criterion_main!(benches);

//! Step cost of each guidance kind: `Harness::step` per call with realistic
//! inputs, against a baseline measured in the same run (the bare geometry of one
//! glideslope and its Serret–Frenet errors, the least any guidance step does).

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use shipland_framework::harness::Harness;
use shipland_framework::math;
use shipland_framework::value::Value;
use shipland_guidance::geometry::{SerretFrenet, glideslope_from_heading};
use std::hint::black_box;

fn kinds(c: &mut Criterion) {
    let reg = shipland_guidance::registry();
    let mut g = c.benchmark_group("step_cost");

    // The glideslope at 20 Hz, fed a new pair of fixes every fourth step.
    let mut gs = Harness::new(&reg, "glideslope", "()", 20.0).unwrap();
    gs.set_input("net_altitude", Value::F64(9.0)).unwrap();
    gs.set_input("approach_airspeed", Value::F64(20.0)).unwrap();
    gs.set_input("p1_valid", Value::Bool(true)).unwrap();
    gs.set_input("p2_valid", Value::Bool(true)).unwrap();
    let ports = ["p1", "p2", "p1_measured_at", "p2_measured_at"].map(|p| gs.input_index(p).unwrap());
    let mut k = 0u64;
    g.bench_function("glideslope (Harness::step, fixes at 5 Hz)", |b| {
        b.iter(|| {
            let t_m = 0.2 * (k / 4) as f64;
            let x = -45.0 + 10.0 * t_m;
            gs.set_input_at(ports[0], &Value::Vec3([x, -3.0, 7.0]));
            gs.set_input_at(ports[1], &Value::Vec3([x, 3.0, 11.0]));
            gs.set_input_at(ports[2], &Value::F64(t_m));
            gs.set_input_at(ports[3], &Value::F64(t_m));
            k += 1;
            gs.step().unwrap()
        })
    });

    // The path follower at 20 Hz on the glideslope, a new UAV fix every fourth step.
    let mut pf = Harness::new(&reg, "path_follower", "()", 20.0).unwrap();
    let gl = glideslope_from_heading(Vector3::new(-45.0, 0.0, 9.0), 0.0, 6f64.to_radians(), 400.0);
    pf.set_input("p_t", Value::Vec3(gl.p_t.into())).unwrap();
    pf.set_input("p0", Value::Vec3(gl.p0.into())).unwrap();
    pf.set_input("tangent", Value::Vec3(gl.tangent.into())).unwrap();
    pf.set_input("net_velocity", Value::Vec3([10.0, 0.0, 0.0])).unwrap();
    pf.set_input("glideslope_valid", Value::Bool(true)).unwrap();
    pf.set_input("v_c", Value::F64(20.0)).unwrap();
    pf.set_input("gps_valid", Value::Bool(true)).unwrap();
    let ports = ["gps_position", "gps_measured_at", "baro_altitude"].map(|p| pf.input_index(p).unwrap());
    let mut n = 0u64;
    g.bench_function("path_follower (Harness::step, fixes at 5 Hz)", |b| {
        b.iter(|| {
            let t_m = 0.2 * (n / 4) as f64;
            pf.set_input_at(ports[0], &Value::Vec3([-300.0 + 20.0 * t_m, 1.0, 40.0]));
            pf.set_input_at(ports[1], &Value::F64(t_m));
            pf.set_input_at(ports[2], &Value::F64(40.0 - 0.1 * t_m));
            n += 1;
            pf.step().unwrap()
        })
    });

    // The evaluation at 100 Hz, the UAV closing on the net (never reaching it).
    let mut ni = Harness::new(&reg, "net_impact", "()", 100.0).unwrap();
    ni.set_input("net_p1", Value::Vec3([-45.0, -3.0, 7.0])).unwrap();
    ni.set_input("net_p2", Value::Vec3([-45.0, 3.0, 11.0])).unwrap();
    ni.set_input("net_center", Value::Vec3([-45.0, 0.0, 9.0])).unwrap();
    ni.set_input("net_normal", Value::Vec3([-1.0, 0.0, 0.0])).unwrap();
    ni.set_input("wing_span", Value::F64(2.4)).unwrap();
    let position = ni.input_index("position").unwrap();
    let mut m = 0u64;
    g.bench_function("net_impact (Harness::step)", |b| {
        b.iter(|| {
            let x = -1e6 + 1e-3 * m as f64;
            ni.set_input_at(position, &Value::Vec3([x, 0.5, 9.2]));
            m += 1;
            ni.step().unwrap()
        })
    });

    // Baseline: one glideslope from a heading and one Serret–Frenet error.
    let mut psi = 0.0;
    g.bench_function("baseline: glideslope geometry + Serret-Frenet errors", |b| {
        b.iter(|| {
            psi += 1e-9;
            let gl = glideslope_from_heading(black_box(Vector3::new(-45.0, 0.0, 9.0)), psi, 0.1, 400.0);
            let f = SerretFrenet::along(gl.tangent).unwrap();
            let (p, v) = (
                black_box(Vector3::new(-300.0, 1.0, 40.0)),
                Vector3::new(10.0, 0.0, -1.0),
            );
            f.errors(gl.p_t, p, v, 20.0)
        })
    });
    // Baseline of the transcendental part alone.
    g.bench_function("baseline: one sin_cos", |b| b.iter(|| math::sin_cos(black_box(0.3))));
    g.finish();
}

criterion_group!(benches, kinds);
criterion_main!(benches);

//! Step cost of each kind: `Harness::step` per call (one output and one update, as
//! a graph makes them), against a hand-written baseline of the bare maths where
//! that means something: one RK4 step of the point-mass equations on a plain array,
//! one exact lag step of the engine. The autopilot has no baseline: its laws are
//! the component (a copy would measure the same code twice).
//!
//! Run: `cargo bench -p shipland-aircraft --bench step_cost`. The ratio harness /
//! bare is the price of ports, checks and state handling.

use criterion::{Criterion, criterion_group, criterion_main};
use shipland_aircraft::aero::{self, Aero, G};
use shipland_framework::harness::Harness;
use shipland_framework::math;
use shipland_framework::value::Value;
use std::hint::black_box;

fn silver_fox_aero() -> Aero {
    Aero {
        wing_area_m2: 0.58,
        cd0: 0.035,
        k_induced: 0.04,
        cl_max: 1.2,
        cl_min: -0.8,
        cl_alpha_per_rad: 5.23,
        alpha_zero_lift_rad: (-2.0_f64).to_radians(),
    }
}

/// ξ̇ of the point mass, written out by hand (the same equations as the kind).
fn derivative(a: &Aero, xi: &[f64; 7], u: &[f64; 5]) -> [f64; 7] {
    let [n_z, phi, thrust, fuel, _] = *u;
    let f = a.forces(n_z, xi[6], aero::isa_density(xi[2]), xi[3]);
    let (sg, cg) = math::sin_cos(xi[4]);
    let (sm, cm) = math::sin_cos(xi[5]);
    let (sp, cp) = math::sin_cos(phi);
    [
        xi[3] * cg * cm,
        xi[3] * cg * sm,
        xi[3] * sg,
        (thrust - f.drag_n) / xi[6] - G * sg,
        (f.lift_n * cp / xi[6] - G * cg) / xi[3],
        -f.lift_n * sp / (xi[6] * xi[3] * cg),
        -fuel,
    ]
}

fn rk4_bare(a: &Aero, xi: &[f64; 7], u: &[f64; 5], h: f64) -> [f64; 7] {
    let shifted = |k: &[f64; 7], c: f64| -> [f64; 7] { std::array::from_fn(|i| xi[i] + c * k[i]) };
    let k1 = derivative(a, xi, u);
    let k2 = derivative(a, &shifted(&k1, 0.5 * h), u);
    let k3 = derivative(a, &shifted(&k2, 0.5 * h), u);
    let k4 = derivative(a, &shifted(&k3, h), u);
    let mut next: [f64; 7] = std::array::from_fn(|i| xi[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    next[5] = math::wrap_pi(next[5]);
    next
}

fn point_mass(c: &mut Criterion) {
    let r = shipland_aircraft::registry();
    let mut h = Harness::new(&r, "point_mass_aircraft", "()", 100.0).unwrap();
    for (name, v) in [("n_z", 1.0), ("phi", 0.1), ("thrust", 9.45), ("fuel_flow", 5.7e-5)] {
        h.set_input(name, Value::F64(v)).unwrap();
    }
    c.bench_function("point_mass_aircraft: Harness::step", |b| b.iter(|| h.step().unwrap()));
    let a = silver_fox_aero();
    let mut xi = [0.0, 0.0, 100.0, 25.0, 0.0, 0.0, 10.0];
    let u = [1.0, 0.1, 9.45, 5.7e-5, 0.0];
    c.bench_function("point_mass_aircraft: bare RK4 step", |b| {
        b.iter(|| {
            xi = rk4_bare(&a, black_box(&xi), black_box(&u), 0.01);
        })
    });
}

fn engine(c: &mut Criterion) {
    let r = shipland_aircraft::registry();
    let mut h = Harness::new(&r, "engine", "()", 100.0).unwrap();
    h.set_input("delta_t", Value::F64(0.6)).unwrap();
    h.set_input("trim_thrust", Value::F64(14.4)).unwrap();
    c.bench_function("engine: Harness::step", |b| b.iter(|| h.step().unwrap()));
    let decay = math::exp(-0.01 / 0.3);
    let n_max = 116.67;
    let mut n = 50.0;
    c.bench_function("engine: bare lag step", |b| {
        b.iter(|| {
            let r = n / n_max;
            black_box((40.0 * r * r, 0.0005 * r * r * r));
            let n_ss = n_max * black_box(0.6_f64).clamp(0.0, 1.0);
            n = n_ss + (n - n_ss) * decay;
        })
    });
}

fn autopilot(c: &mut Criterion) {
    let r = shipland_aircraft::registry();
    let mut h = Harness::new(&r, "autopilot", "()", 50.0).unwrap();
    h.set_input("airspeed", Value::F64(25.0)).unwrap();
    h.set_input("gamma", Value::F64(0.01)).unwrap();
    h.set_input("position", Value::Vec3([0.0, 0.0, 100.0])).unwrap();
    h.set_input("cmd_seq", Value::I64(1)).unwrap();
    h.set_input("turn_rate_cmd", Value::F64(0.1)).unwrap();
    h.set_input("airspeed_cmd", Value::F64(24.0)).unwrap();
    c.bench_function("autopilot: Harness::step", |b| b.iter(|| h.step().unwrap()));
}

criterion_group!(benches, point_mass, engine, autopilot);
criterion_main!(benches);

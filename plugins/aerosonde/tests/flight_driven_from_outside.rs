//! The Aerosonde subgraph driven from outside through the driver calls, as a ground
//! station would: a constant airspeed command of 24 m/s and a turn-rate command
//! that changes every 15 s, `cmd_seq` counting at the 20 Hz of the path-following
//! link, in a 3 m/s wind with a 2 m/s gust at 60 s. It stays in controlled flight for
//! 120 s.

use shipland_framework::exec::{NoObserver, Simulation};
use shipland_framework::graph::build::{LoadOptions, StopChoice, load};
use shipland_framework::value::Value;
use std::path::PathBuf;

#[test]
fn commanded_at_24_mps_with_turns_it_stays_in_controlled_flight_for_120_s() {
    let mut registry = shipland_components::registry();
    shipland_aerosonde::register(&mut registry);
    shipland_aerosonde::link(&mut registry);
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models/uav/aerosonde_uav.ron");
    let opts = LoadOptions {
        base_rate_hz: Some(100.0),
        stop: StopChoice::None,
        prefix: Some("uav".into()),
        seed: Some(7),
        // The pitot without its bias and noise: the airspeed held is the truth's
        // (its lag is kept).
        sets: vec![
            "uav/pitot.bias_max_mps=0.0".into(),
            "uav/pitot.noise_sigma_mps=0.0".into(),
        ],
        ..LoadOptions::default()
    };
    let mut sim = Simulation::new(load(&path, &registry, &opts).unwrap());
    let m = sim.model();
    let input = |n: &str| m.input(n).unwrap_or_else(|| panic!("no input {n}"));
    let output = |n: &str| m.output(n).unwrap_or_else(|| panic!("no output {n}"));
    let (turn, climb, speed, seq, wind) = (
        input("turn_rate_cmd"),
        input("climb_rate_cmd"),
        input("airspeed_cmd"),
        input("cmd_seq"),
        input("wind"),
    );
    let (position, airspeed, euler) = (output("position"), output("airspeed"), output("euler"));
    let stalled = sim.model().signal("uav/airframe.stalled").unwrap();
    let vec3 = |v: &Value| match v {
        Value::Vec3(x) => *x,
        v => panic!("{v:?}"),
    };
    // Turn-rate schedule [rad/s]: left, straight, right at the bank limit, left, …
    let schedule = [0.1, 0.0, -0.3, 0.05, 0.0, 0.15, -0.1, 0.0];
    let (mut h_min, mut h_max, mut phi_max) = (f64::MAX, f64::MIN, 0.0_f64);
    // The largest airspeed error in calm stretches, and in the 10 s after the gust.
    let (mut v_dev, mut v_dev_gust) = (0.0_f64, 0.0_f64);
    for n in 0..12_000u64 {
        let t = n as f64 * 0.01;
        if n % 5 == 0 {
            // A new command every 50 ms.
            sim.set_input(seq, &Value::I64(1 + n as i64 / 5)).unwrap();
            sim.set_input(turn, &Value::F64(schedule[(t / 15.0) as usize])).unwrap();
            sim.set_input(climb, &Value::F64(0.0)).unwrap();
            sim.set_input(speed, &Value::F64(24.0)).unwrap();
            // 3 m/s from the South, then from t = 60 s a 2 m/s gust from the West.
            let gust = if t < 60.0 { 0.0 } else { 2.0 };
            sim.set_input(wind, &Value::Vec3([gust, 3.0, 0.0])).unwrap();
        }
        sim.output().unwrap();
        let h = vec3(sim.read_output(position))[2];
        let v = sim.read_output(airspeed).as_f64().unwrap();
        let phi = vec3(sim.read_output(euler))[0];
        assert!(h.is_finite() && v.is_finite() && phi.is_finite(), "at {t} s");
        assert_eq!(sim.read(stalled), &Value::Bool(false), "stalled at {t} s");
        if t > 10.0 {
            h_min = h_min.min(h);
            h_max = h_max.max(h);
            if (60.0..70.0).contains(&t) {
                v_dev_gust = v_dev_gust.max((v - 24.0).abs());
            } else {
                v_dev = v_dev.max((v - 24.0).abs());
            }
        }
        phi_max = phi_max.max(phi.abs());
        sim.update(&mut NoObserver).unwrap();
    }
    // Controlled: the altitude within 0.5 m of the start's 100 m (measured [99.77,
    // 100.17]), the airspeed within 0.2 m/s of the command once settled (measured
    // 0.06) and within the gust's 2 m/s while it passes (measured 0.87), the bank
    // within the 30° limit all the way (measured 27.9°, the −0.3 rad/s turn asks
    // for more than the limit gives).
    assert!(h_min > 99.5 && h_max < 100.5, "altitude in [{h_min}, {h_max}]");
    assert!(v_dev < 0.2, "airspeed off by up to {v_dev} m/s");
    assert!(v_dev_gust < 2.0, "airspeed off by up to {v_dev_gust} m/s in the gust");
    assert!(phi_max < 30.0_f64.to_radians(), "bank up to {}°", phi_max.to_degrees());
}

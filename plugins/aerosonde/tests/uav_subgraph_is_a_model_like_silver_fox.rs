//! `models/uav/aerosonde_uav.ron` loads as a model driven from outside, with the
//! built-in kinds and this crate's, and exposes exactly the inputs and outputs of
//! `models/uav/silver_fox_uav.ron`: a scenario can fly either UAV.

use shipland_framework::exec::{NoObserver, Simulation};
use shipland_framework::graph::build::{LoadOptions, Model, StopChoice, load};
use shipland_framework::registry::Registry;
use shipland_framework::value::Value;
use std::path::PathBuf;

/// The built-in kinds and this crate's.
fn registry() -> Registry {
    let mut r = shipland_components::registry();
    shipland_aerosonde::register(&mut r);
    shipland_aerosonde::link(&mut r);
    r
}

fn model(file: &str) -> Model {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../models/uav")
        .join(file);
    let opts = LoadOptions {
        base_rate_hz: Some(100.0),
        stop: StopChoice::None,
        prefix: Some("uav".into()),
        seed: Some(3),
        // The pitot, the AHRS and the barometer (the autopilot's altitude) without their
        // errors: these tests are of the airframe and the autopilot (the sensors'
        // lag and rates are kept).
        sets: vec![
            "uav/pitot.bias_max_mps=0.0".into(),
            "uav/pitot.noise_sigma_mps=0.0".into(),
            "uav/baro.bias_sigma_m=0.0".into(),
            "uav/baro.drift_sigma_m=0.0".into(),
            "uav/baro.noise_sigma_m=0.0".into(),
            "uav/ahrs.roll_sigma_deg=0.0".into(),
            "uav/ahrs.pitch_sigma_deg=0.0".into(),
            "uav/ahrs.heading_sigma_deg=0.0".into(),
        ],
        ..LoadOptions::default()
    };
    load(&path, &registry(), &opts).unwrap_or_else(|e| panic!("{file}: {e}"))
}

#[test]
fn the_aerosonde_subgraph_exposes_the_silver_fox_s_inputs_and_outputs() {
    let (aerosonde, silver_fox) = (model("aerosonde_uav.ron"), model("silver_fox_uav.ron"));
    let names = |m: &Model| {
        let inputs: Vec<(String, String)> = m.inputs.iter().map(|i| (i.name.clone(), i.ty.to_string())).collect();
        let outputs: Vec<(String, String)> = m
            .outputs
            .iter()
            .map(|o| (o.name.clone(), m.signals[o.signal].ty.to_string()))
            .collect();
        (inputs, outputs)
    };
    assert_eq!(names(&aerosonde), names(&silver_fox));
    let (inputs, outputs) = names(&aerosonde);
    let inputs: Vec<&str> = inputs.iter().map(|i| i.0.as_str()).collect();
    let outputs: Vec<&str> = outputs.iter().map(|o| o.0.as_str()).collect();
    let mut want_in = vec![
        "wind",
        "gps_common_error",
        "turn_rate_cmd",
        "climb_rate_cmd",
        "airspeed_cmd",
        "cmd_seq",
        "cut",
    ];
    let mut want_out = vec![
        "position",
        "velocity",
        "airspeed",
        "euler",
        "gps_position",
        "gps_valid",
        "gps_measured_at",
        "baro_altitude",
        "approach_airspeed",
        "wing_span",
        "measured_airspeed",
    ];
    want_in.sort();
    want_out.sort();
    let (mut inputs, mut outputs) = (inputs, outputs);
    inputs.sort();
    outputs.sort();
    assert_eq!(inputs, want_in);
    assert_eq!(outputs, want_out);
    // The units match too (a parent wires either the same way).
    for (a, s) in aerosonde.inputs.iter().zip(&silver_fox.inputs) {
        assert_eq!(a.unit, s.unit, "{}", a.name);
    }
    for (a, s) in aerosonde.outputs.iter().zip(&silver_fox.outputs) {
        assert_eq!(
            aerosonde.signals[a.signal].unit, silver_fox.signals[s.signal].unit,
            "{}",
            a.name
        );
    }
}

#[test]
fn left_alone_the_aerosonde_subgraph_flies_its_trim_and_its_sensors_report() {
    let mut sim = Simulation::new(model("aerosonde_uav.ron"));
    let m = sim.model();
    let (position, airspeed, gps_valid, baro) = (
        m.output("position").unwrap(),
        m.output("airspeed").unwrap(),
        m.output("gps_valid").unwrap(),
        m.output("baro_altitude").unwrap(),
    );
    sim.advance(2000, &mut NoObserver).unwrap();
    sim.output().unwrap();
    let p = match sim.read_output(position) {
        Value::Vec3(p) => *p,
        v => panic!("{v:?}"),
    };
    // 20 s East at 25 m/s, level: the trim of the shipped airframe, held by the
    // autopilot before any command.
    assert!(
        (p[0] - 500.0).abs() < 0.1 && p[1].abs() < 1e-6 && (p[2] - 100.0).abs() < 1e-3,
        "{p:?}"
    );
    assert!((sim.read_output(airspeed).as_f64().unwrap() - 25.0).abs() < 1e-4);
    assert_eq!(sim.read_output(gps_valid), &Value::Bool(true));
    let b = sim.read_output(baro).as_f64().unwrap();
    assert!((b - p[2]).abs() < 1e-9, "baro {b} at {}", p[2]);
}

/// The UAV's response to a step of one command from its trim, as the ground station's
/// model of its autopilot sees it: the time to 63 % of the step's final change (a
/// first-order lag's τ), in turn rate (from the heading) and in airspeed.
fn response_tau(file: &str, turn_rate: f64, airspeed: f64) -> f64 {
    let mut sim = Simulation::new(model(file));
    let m = sim.model();
    let (euler, v_out) = (m.output("euler").unwrap(), m.output("airspeed").unwrap());
    let input = |name: &str| m.input(name).unwrap_or_else(|| panic!("{file}: no input {name}"));
    let (turn, climb, speed, seq) = (
        input("turn_rate_cmd"),
        input("climb_rate_cmd"),
        input("airspeed_cmd"),
        input("cmd_seq"),
    );
    let dt = 0.01;
    let (t0, steps) = (2.0, 3000);
    let mut samples = Vec::new();
    let mut last_yaw = None;
    for k in 0..steps {
        let t = k as f64 * dt;
        let on = t >= t0;
        // Fresh commands at 20 Hz, as over the link.
        if k % 5 == 0 {
            sim.set_input(turn, &Value::F64(if on { turn_rate } else { 0.0 }))
                .unwrap();
            sim.set_input(climb, &Value::F64(0.0)).unwrap();
            sim.set_input(speed, &Value::F64(if on { airspeed } else { 25.0 }))
                .unwrap();
            sim.set_input(seq, &Value::I64(k / 5 + 1)).unwrap();
        }
        sim.advance(1, &mut NoObserver).unwrap();
        sim.output().unwrap();
        let yaw = match sim.read_output(euler) {
            Value::Vec3(e) => e[2],
            v => panic!("{v:?}"),
        };
        let rate = last_yaw.map(|y: f64| shipland_framework::math::wrap_pi(yaw - y) / dt);
        last_yaw = Some(yaw);
        let v = sim.read_output(v_out).as_f64().unwrap();
        samples.push((t + dt, rate.unwrap_or(0.0), v));
    }
    // What is measured: the turn rate's magnitude, or the airspeed's change.
    let value = |s: &(f64, f64, f64)| if turn_rate != 0.0 { s.1.abs() } else { 25.0 - s.2 };
    let start = value(samples.iter().rfind(|s| s.0 <= t0).unwrap());
    let end = samples[samples.len() - 500..].iter().map(value).sum::<f64>() / 500.0;
    let target = start + 0.632 * (end - start);
    let hit = samples.iter().find(|s| s.0 > t0 && value(s) >= target).unwrap();
    hit.0 - t0
}

/// The ground station's model of the autopilot (`models/guidance/path_follower.ron`:
/// turn rate and airspeed as first-order lags, τ 0.7 s and 3.0 s) against each UAV.
/// The Silver Fox's autopilot is that model (τ 0.7 s and 3.0 s by default), which
/// this measurement finds back; the Aerosonde's successive-loop closure is not, and
/// the mismatch is stated here and in the README.
#[test]
fn the_autopilots_responses_against_the_ground_stations_model_of_them() {
    let sf_turn = response_tau("silver_fox_uav.ron", 0.1, 0.0);
    let sf_speed = response_tau("silver_fox_uav.ron", 0.0, 22.0);
    let a_turn = response_tau("aerosonde_uav.ron", 0.1, 0.0);
    let a_speed = response_tau("aerosonde_uav.ron", 0.0, 22.0);
    println!("turn-rate τ: Silver Fox {sf_turn:.2} s, Aerosonde {a_turn:.2} s (model 0.7 s)");
    println!("airspeed τ: Silver Fox {sf_speed:.2} s, Aerosonde {a_speed:.2} s (model 3.0 s)");
    // The method finds the Silver Fox's own lags (a step's sampling and the roll-rate
    // limit add a little).
    assert!((0.65..0.9).contains(&sf_turn), "{sf_turn}");
    assert!((2.8..3.4).contains(&sf_speed), "{sf_speed}");
    // The Aerosonde's, as measured (0.83 s and 2.08 s: 19 % slower in turn rate and
    // 31 % faster in airspeed than the model): pinned so that a change to its loops
    // shows.
    assert!((0.78..0.88).contains(&a_turn), "{a_turn}");
    assert!((1.95..2.2).contains(&a_speed), "{a_speed}");
}

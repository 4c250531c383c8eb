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

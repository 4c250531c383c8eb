//! End to end: the calm-sea autoland, `models/autoland_calm.ron`, flown with every
//! built-in kind, must put the UAV into the net within the paper's 0.72 m and,
//! since in calm water with error-free sensors only control and timing are left,
//! within 0.1 m (a larger miss points at a defect such as an uncompensated
//! latency: the DGPS's 0.12 s is 1.2 m of the net's travel and 2.4 m of the UAV's).

use shipland_framework::exec::{NoObserver, Simulation, StopReason};
use shipland_framework::graph::build::{LoadOptions, load};
use std::path::PathBuf;

fn models() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models")
}

fn result(reports: &std::collections::BTreeMap<String, shipland_framework::component::Reports>, key: &str) -> f64 {
    let v = &reports["net"][key];
    v.as_f64()
        .or(v.as_bool().map(f64::from))
        .unwrap_or_else(|| panic!("{key} is {v}"))
}

#[test]
fn the_calm_sea_autoland_hits_the_net_within_a_tenth_of_a_metre() {
    let registry = shipland_components::registry();
    let model =
        load(&models().join("autoland_calm.ron"), &registry, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(model);
    let outcome = sim.run(&mut NoObserver);
    assert_eq!(
        outcome.reason,
        StopReason::Signal("net.impact".into()),
        "{:?}",
        outcome.error
    );
    let r = sim.reports();
    let (error, lateral, vertical) = (
        result(&r, "impact.error_m"),
        result(&r, "impact.lateral_m"),
        result(&r, "impact.vertical_m"),
    );
    eprintln!("calm impact: error {error} m (lateral {lateral} m, vertical {vertical} m)");
    assert!(error <= 0.72, "worse than the paper: {error} m");
    assert!(
        error < 0.1,
        "calm impact error {error} m (lateral {lateral} m, vertical {vertical} m)"
    );
    assert_eq!(result(&r, "impact.captured"), 1.0);
    assert_eq!(result(&r, "impact.missed_plane"), 0.0);
    // The closure speed relative to the net: 20 m/s air (calm: ground) against the
    // ship's 10 m/s, less what the UAV has lost gliding since the cut 25 m out.
    let closure = result(&r, "impact.closure_speed_mps");
    assert!((8.0..10.5).contains(&closure), "closure {closure} m/s");
    // The paper's geometry: the ship moves ≈ 700 m meanwhile (10 m/s for ~60 s).
    let t = result(&r, "impact.time_s");
    assert!((50.0..90.0).contains(&t), "impact at {t} s");
}

#[test]
fn the_scenarios_start_trimmed_at_their_approach_speed() {
    // Both graphs start the UAV at 20 m/s and 109 m; the engine starts at the
    // thrust that holds that flight (the airframe's trim_thrust, computed at start
    // from the vehicle file): pin it against the aircraft crate's trim.
    use shipland_aircraft::trim;
    let drag = trim::level(&trim::silver_fox().unwrap(), 20.0, 109.0, 10.0, 1.0)
        .unwrap()
        .drag_n;
    let registry = shipland_components::registry();
    for graph in ["autoland_calm.ron", "autoland_sea_state_3.ron"] {
        let model = load(&models().join(graph), &registry, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        let i = model.signal("uav/engine.thrust").unwrap();
        let mut sim = Simulation::new(model);
        sim.output().unwrap();
        let shipland_framework::value::Value::F64(t) = *sim.read(i) else {
            panic!("thrust is not a number")
        };
        assert!(
            (t - drag).abs() < 1e-12,
            "{graph}: thrust {t} N at t = 0, trim {drag} N"
        );
    }
}

#[test]
fn every_error_source_of_the_sea_state_3_campaign_switches_something_off() {
    // `shipland budget` applies each source's overrides to every run: each must
    // name parameters that exist, and the graph must load with them.
    use shipland_framework::campaign::spec::read;
    let path = models().join("autoland_sea_state_3.ron");
    let campaign = read(&path, None, None).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<&str> = campaign.error_sources.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "DGPS",
            "baro",
            "mean wind",
            "turbulence",
            "ship motion",
            "onboard sensors",
            "autopilot mismatch"
        ]
    );
    let registry = shipland_components::registry();
    for source in &campaign.error_sources {
        let opts = LoadOptions::with_sets(None, source.off.clone());
        load(&path, &registry, &opts).unwrap_or_else(|e| panic!("{}: {e}", source.name));
    }
}

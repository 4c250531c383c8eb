//! The relative altitude of a UAV over the net from two barometers has an error of
//! σ √2 · √(0.55² + 0.3² + 0.3²) = 0.98 m ≈ 1 m (paper), within 5 %.
//!
//! The bias is drawn once per run, so one run holds one sample of it: the check is
//! an ensemble of runs (master seeds), one relative-altitude sample each.

mod common;

use common::{f64_of, signal};
use shipland_framework::exec::{NoObserver, Simulation};
use shipland_framework::graph::build::{LoadOptions, load};
use std::path::Path;

#[test]
fn relative_altitude_error_is_one_metre() {
    let graph = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/barometer_relative_altitude.ron");
    let registry = common::registry();
    let n = 4000;
    let (mut s_rel, mut s_uav) = (0.0, 0.0);
    for seed in 0..n {
        let opts = LoadOptions::with_sets(Some(seed), vec![]);
        let mut sim = Simulation::new(load(&graph, &registry, &opts).unwrap_or_else(|e| panic!("{e}")));
        sim.step_once(&mut NoObserver).unwrap();
        let rel_err = f64_of(signal(&sim, "relative.y")) - (60.0 - 12.0);
        // The graph's difference is the two sensors' errors' difference.
        let e_uav = f64_of(signal(&sim, "uav_baro.error"));
        let e_net = f64_of(signal(&sim, "net_baro.error"));
        assert!((rel_err - (e_uav - e_net)).abs() < 1e-12);
        s_rel += rel_err * rel_err;
        s_uav += e_uav * e_uav;
    }
    // Known zero mean: σ̂² = Σe²/N; for Gaussian samples SE(σ̂)/σ = 1/√(2N) = 1.1 %
    // for N = 4000, so 5 % is 4.5 standard errors.
    let se = 1.0 / (2.0 * n as f64).sqrt();
    assert!(0.05 >= 4.0 * se);
    let sigma_rel = (s_rel / n as f64).sqrt();
    let sigma_one = (s_uav / n as f64).sqrt();
    let want_one = (0.55f64 * 0.55 + 0.3 * 0.3 + 0.3 * 0.3).sqrt(); // 0.70 m
    let want_rel = 2f64.sqrt() * want_one; // 0.98 m
    assert!(
        (sigma_rel / want_rel - 1.0).abs() < 0.05,
        "relative σ {sigma_rel} m, want {want_rel} m"
    );
    assert!(
        (sigma_one / want_one - 1.0).abs() < 0.05,
        "one sensor's σ {sigma_one} m, want {want_one} m"
    );
    eprintln!(
        "baro σ: relative {sigma_rel:.4} m (want {want_rel:.4}), one sensor {sigma_one:.4} m (want {want_one:.4})"
    );
}

//! In a graph, a sea state given as a ship's `params_file` replaces the frigate's
//! calm `sea` and keeps every other default; the graph's own `params` still
//! apply on top; the kind's default rate (100 Hz) is used when the graph gives
//! none. Paired with `sea_state_from_a_params_file_in_a_graph.ron`.

use shipland_framework::exec::{NoObserver, Simulation, StopReason};
use shipland_framework::graph::build::{LoadOptions, load};
use shipland_framework::value::Value;
use std::path::Path;

#[test]
fn the_rough_ship_heaves_and_the_calm_one_does_not() {
    let graph = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/sea_state_from_a_params_file_in_a_graph.ron");
    let model = load(&graph, &shipland_ship::registry(), &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let rough = &model.blocks[model.block("rough").unwrap()];
    assert_eq!(rough.rate.hz(), 100.0, "the kind's default rate");
    let slot = |name: &str| model.signal(name).unwrap_or_else(|| panic!("no signal {name}"));
    let (rough_heave, rough_pos, calm_heave, calm_euler) = (
        slot("rough.heave"),
        slot("rough.position"),
        slot("calm.heave"),
        slot("calm.euler"),
    );
    let mut sim = Simulation::new(model);
    let (mut sum_sq, mut n) = (0.0, 0usize);
    loop {
        match sim.step_once(&mut NoObserver).unwrap() {
            Some(reason) => {
                assert_eq!(reason, StopReason::Time);
                break;
            }
            None => {
                let s = sim.signals();
                let Value::F64(h) = s[rough_heave] else { unreachable!() };
                sum_sq += h * h;
                n += 1;
                assert_eq!(s[calm_heave], Value::F64(0.0));
                assert_eq!(s[calm_euler], Value::Vec3([0.0, 0.0, 0.0]));
            }
        }
    }
    // Sea state 3 from the beam: σ_heave = 0.267 m (theoretical_moments). Two
    // minutes hold only ~18 heave cycles, whose mean square scatters by ≈ 25 %
    // (√(2τ/T), correlation time τ ≈ 4 s), so 0.1–0.6 m (−60 %, +125 %) is well
    // beyond 4 of those errors on the rms; the variance itself is tested over
    // long records in motion_variance_matches_the_spectrum.rs.
    let rms = (sum_sq / n as f64).sqrt();
    assert!(rms > 0.1 && rms < 0.6, "rough heave rms {rms} m");
    // Steaming North (course 90° from East) at 10 m/s from the origin: at the
    // last output written, at the stop time 120 s, the ship is 1200 m North, and
    // across the track only by its sway (the waves' ≲ 1 m at this Hs, the course
    // keeping's 0.37 m).
    let Value::Vec3(p) = sim.signals()[rough_pos] else {
        unreachable!()
    };
    assert!(p[0].abs() < 2.0 && (p[1] - 1200.0).abs() < 1e-9, "{p:?}");
}

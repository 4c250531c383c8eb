//! Two receivers fed by one `gps_error_source` carry the same common-mode error:
//! their errors differ only by their own parts. Checked exactly (to rounding) by
//! running the same graph twice, once with the common-mode σ set to zero: the
//! receivers' own streams are the same in both runs, so each receiver's error in
//! the first run minus its error in the second is the common-mode part, and it
//! must equal the source's output at the measurement's instant, for both receivers.

mod common;

use common::{f64_of, signal, vec3};
use shipland_framework::exec::{NoObserver, Simulation};
use shipland_framework::graph::build::{LoadOptions, load};
use shipland_framework::time::Time;
use shipland_framework::value::Value;
use std::collections::BTreeMap;
use std::path::Path;

fn simulation(sets: &[&str]) -> Simulation {
    let graph = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/common_mode_shared_by_receivers.ron");
    let opts = LoadOptions::with_sets(None, sets.iter().map(|s| s.to_string()).collect());
    Simulation::new(load(&graph, &common::registry(), &opts).unwrap_or_else(|e| panic!("{e}")))
}

#[test]
fn both_receivers_carry_the_same_common_mode_error() {
    let mut with = simulation(&[]);
    let mut without = simulation(&["corrections.horizontal_sigma_m=0.0", "corrections.vertical_sigma_m=0.0"]);
    let (mut fixes, mut largest_common, mut largest_own_gap) = (0, 0.0f64, 0.0f64);
    // The source's output at each of its 5 Hz steps, by time in ns.
    let mut common_at: BTreeMap<u64, [f64; 3]> = BTreeMap::new();
    for _ in 0..60_000 {
        let t = with.time().nanos();
        with.step_once(&mut NoObserver).unwrap();
        without.step_once(&mut NoObserver).unwrap();
        if t.is_multiple_of(200_000_000) {
            common_at.insert(t, vec3(signal(&with, "corrections.error")));
        }
        if signal(&with, "net_gps1.valid") != &Value::Bool(true) {
            continue;
        }
        // Both receivers publish the same instants' fixes, 0.12 s after each.
        let at = f64_of(signal(&with, "net_gps1.measured_at"));
        assert_eq!(at, f64_of(signal(&with, "net_gps2.measured_at")));
        let common = common_at[&Time::from_secs_f64(at).unwrap().nanos()];
        let e1 = vec3(signal(&with, "net_gps1.error"));
        let e2 = vec3(signal(&with, "net_gps2.error"));
        let own1 = vec3(signal(&without, "net_gps1.error"));
        let own2 = vec3(signal(&without, "net_gps2.error"));
        for i in 0..3 {
            // e = c + own exactly in real numbers; one rounding of |c| + |own| ≤ 20 m
            // in each run leaves at most a few ulps of 20 m (≈ 1e-14).
            assert!((e1[i] - own1[i] - common[i]).abs() < 1e-13, "receiver 1, axis {i}");
            assert!((e2[i] - own2[i] - common[i]).abs() < 1e-13, "receiver 2, axis {i}");
            // So the difference of the two receivers' errors is their own parts'.
            assert!(
                ((e1[i] - e2[i]) - (own1[i] - own2[i])).abs() < 1e-13,
                "difference, axis {i}"
            );
            largest_common = largest_common.max(common[i].abs());
            largest_own_gap = largest_own_gap.max((own1[i] - own2[i]).abs());
        }
        if (t - 120_000_000).is_multiple_of(200_000_000) {
            fixes += 1;
        }
    }
    // Not vacuous: every 5 Hz fix published within 600 s (0.12 s, 0.32 s, …,
    // 599.92 s), a real common part, and receivers whose own parts differ (σ 0.8 m
    // and 2.5 m each).
    assert_eq!(fixes, 3000);
    assert!(largest_common > 0.3, "common part {largest_common}");
    assert!(largest_own_gap > 0.5, "own parts differ by at most {largest_own_gap}");
}

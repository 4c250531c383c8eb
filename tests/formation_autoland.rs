//! The sequential autoland of a whole formation (`models/formation_3uav.ron`,
//! `models/formation_5uav.ron`): the planner on the ground station plans every UAV
//! to the glideslope's top in its own slot, each flies its plan, captures the
//! glideslope where the plan ends and lands. Checked in calm air, from the run's
//! own figures: each UAV reaches the top within ±1 s of its slot and within 5 m of
//! the point (as the ground station estimates both, which in calm air with
//! noise-free sensors is the truth), every UAV is captured, and the least
//! separation of every pair, measured from the true positions until each is in the
//! net, is at least E = 50 m.

mod common;
use common::*;

#[test]
fn every_uav_of_a_calm_formation_lands_in_its_slot() {
    for (graph, n) in [("models/formation_3uav.ron", 3), ("models/formation_5uav.ron", 5)] {
        let r = run_results(graph, &format!("formation_calm_{n}"), &[]);
        assert_eq!(r["planner"]["feasible"], true, "{graph}: {}", r["planner"]);
        assert_eq!(
            result_num(&r, "planner", "slot_interval_s"),
            30.0,
            "{graph}: the slots were not widened"
        );
        let mut slots = Vec::new();
        for k in 1..=n {
            let slot = result_num(&r, "planner", &format!("uav{k}.slot_time_s"));
            let arrived = result_num(&r, &format!("guidance{k}"), "capture_time_s");
            let miss = result_num(&r, &format!("guidance{k}"), "capture_distance_to_top_m");
            assert!(
                (arrived - slot).abs() <= 1.0,
                "{graph}: uav{k} at the top at {arrived} s, slot {slot} s"
            );
            assert!(miss <= 5.0, "{graph}: uav{k} {miss} m from the top");
            // The planner's own account of it, in summary.json.
            let error = result_num(&r, "planner", &format!("uav{k}.slot_error_s"));
            assert!(error.abs() <= 1.0, "{graph}: uav{k} {error} s off its slot");
            assert_eq!(
                r[format!("net{k}")]["impact.captured"],
                true,
                "{graph}: uav{k} {}",
                r[format!("net{k}")]
            );
            slots.push(slot);
        }
        // One slot per UAV, Δ = 30 s apart.
        slots.sort_by(f64::total_cmp);
        for w in slots.windows(2) {
            assert!((w[1] - w[0] - 30.0).abs() < 1e-6, "{graph}: slots {slots:?}");
        }
        let least = result_num(&r, "sep", "least_m");
        assert!(
            least >= 50.0,
            "{graph}: least separation {least} m ({})",
            r["sep"]["least_pair"]
        );
        // Who holds: in the 5-UAV formation the last in landing order (120 s after
        // the first) flies a holding orbit before its path, and still meets its slot
        // (above); in the 3-UAV one nobody waits long enough to.
        let order: Vec<String> = r["planner"]["landing_order"]
            .as_str()
            .unwrap()
            .split(", ")
            .map(str::to_string)
            .collect();
        for (i, name) in order.iter().enumerate() {
            let orbits = result_num(&r, "planner", &format!("{name}.hold_orbits"));
            let want = if n == 5 && i == 4 { 1.0 } else { 0.0 };
            assert_eq!(
                orbits,
                want,
                "{graph}: {name}, landing {}th, holds {orbits} orbits",
                i + 1
            );
        }
    }
}

/// Each of the `n` UAVs at the top within 1 s of the last slot it was given, and
/// in the net.
fn every_uav_in_its_slot_and_captured(r: &serde_json::Value, n: usize) {
    for k in 1..=n {
        let error = result_num(r, "planner", &format!("uav{k}.slot_error_s"));
        assert!(error.abs() <= 1.0, "uav{k} {error} s off its slot");
        assert_eq!(
            r[format!("net{k}")]["impact.captured"],
            true,
            "uav{k} {}",
            r[format!("net{k}")]
        );
    }
}

#[test]
fn a_uav_that_waves_off_is_re_planned_into_the_slot_after_the_last() {
    // The calm 3-UAV formation with a 3 s radio outage at t = 160 s, while uav1 (first
    // in the landing order) is on the glideslope: its fix grows older than 1.5 s, it
    // waves off and goes around. When it starts its new approach (t ≈ 197 s) uav3 is
    // on the glideslope and uav2 is 7 s from its slot, too near to re-plan: it keeps
    // its reference. The planner re-plans uav1 alone into the first slot Δ after
    // the last one given (uav2's).
    let r = run_results(
        "models/formation_3uav.ron",
        "formation_wave_off_replan",
        &["radio.outages=[(160.0, 3.0)]"],
    );
    let p = &r["planner"];
    assert_eq!(r["guidance1"]["approach.wave_offs"], 1, "{}", r["guidance1"]);
    assert_eq!(p["replans"], 1, "{p}");
    assert_eq!(p["replan1.feasible"], true, "{p}");
    assert_eq!(p["replan1.uavs"], "uav1", "{p}");
    assert_eq!(p["replan1.landing_order"], "uav1", "{p}");
    // The re-plan comes after the go-around, the second after its new approach began.
    let go_around_end = result_num(&r, "planner", "replan1.at_s") - 1.0;
    assert!(go_around_end > 163.0, "{p}");
    let slot = |k: u32| result_num(&r, "planner", &format!("uav{k}.slot_time_s"));
    // uav2 and uav3 keep the slots of the first plan (uav1, uav3, uav2 at 30 s
    // intervals); uav1's is the next.
    let (s1, s2, s3) = (slot(1), slot(2), slot(3));
    assert!((s2 - s3 - 30.0).abs() < 1e-6, "{s2} {s3}");
    assert!((s1 - s2 - 30.0).abs() < 1e-6, "{s1} {s2}");
    every_uav_in_its_slot_and_captured(&r, 3);
    // uav1 lands last, after the go-around, and stays clear of the others.
    assert!(result_num(&r, "net1", "impact.time_s") > result_num(&r, "net2", "impact.time_s"));
    let least = result_num(&r, "sep", "least_m");
    assert!(least >= 50.0, "least separation {least} m ({})", r["sep"]["least_pair"]);
}

/// When the re-plan with the others is not feasible, the UAV that went around is
/// planned alone (into a slot after the last one given), not left without a plan:
/// its spent reference from before the go-around does not count as one. The run is
/// run 57 of the sea-state-3 campaign with campaign seed 2 (its own seed below),
/// where uav1 and uav2 both went around and the re-plan of the two failed on uav1's
/// load factor.
#[test]
fn a_uav_that_went_around_is_planned_alone_when_the_re_plan_with_others_fails() {
    let r = run_results_with(
        "models/formation_3uav_sea_state_3.ron",
        "formation_replan_alone",
        &["--seed", "9910642288129140180"],
    );
    let p = &r["planner"];
    assert_eq!(p["replan2.feasible"], false, "{p}");
    assert_eq!(p["replan2.uavs"], "uav1, uav2", "{p}");
    assert_eq!(p["replan2.alone.uavs"], "uav1", "{p}");
    assert_eq!(p["replan2.alone.feasible"], true, "{p}");
}

#[test]
fn a_uav_heard_late_is_added_by_a_re_plan() {
    // The calm 3-UAV formation with uav3 out of radio range for the first 40 s: the
    // first plan is made for uav1 and uav2; when uav3 is first heard the planner
    // measures the tracks again and re-plans, uav3 taking the slot after the last
    // one given. Until then uav3's autopilot, with no command, flies on
    // wings level at its first altitude and airspeed.
    let r = run_results(
        "models/formation_3uav.ron",
        "formation_uav_added",
        &["radio.uav_outages=[(3, 0.0, 40.0)]"],
    );
    let p = &r["planner"];
    assert_eq!(p["feasible"], true, "{p}");
    assert_eq!(p["landing_order"], "uav1, uav2", "{p}");
    let added = result_num(&r, "planner", "uav3.added_at_s");
    assert!((40.0..41.0).contains(&added), "uav3 heard at {added} s");
    assert_eq!(p["replans"], 1, "{p}");
    // The re-plan of all three (uav1 and uav2 still far from their slots, keeping
    // them) misses uav1's airspeed limit by 0.13 m/s even with wider slots; it is
    // not sent, and uav3, the one without a reference, is planned alone into the
    // slot after the last one given, the others keeping theirs.
    assert_eq!(p["replan1.uavs"], "uav1, uav2, uav3", "{p}");
    assert_eq!(p["replan1.feasible"], false, "{p}");
    assert!(
        p["replan1.violations"]
            .as_str()
            .unwrap()
            .starts_with("Airspeed of uav1"),
        "{p}"
    );
    assert_eq!(p["replan1.alone.uavs"], "uav3", "{p}");
    assert_eq!(p["replan1.alone.feasible"], true, "{p}");
    let last = result_num(&r, "planner", "uav1.slot_time_s").max(result_num(&r, "planner", "uav2.slot_time_s"));
    let slot3 = result_num(&r, "planner", "uav3.slot_time_s");
    assert!(
        slot3 >= last + 30.0 - 1e-6,
        "uav3's slot {slot3} s, the last before {last} s"
    );
    every_uav_in_its_slot_and_captured(&r, 3);
    let least = result_num(&r, "sep", "least_m");
    assert!(least >= 50.0, "least separation {least} m ({})", r["sep"]["least_pair"]);
}

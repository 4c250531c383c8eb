//! Each plan the planner calls feasible passes the independent dense check
//! (tests/common): every limit at 10× the nodes, separation on a 0.1 s grid, the
//! boundary conditions and the slots. And a problem that cannot be met says which
//! constraint, by how much.

mod common;

use shipland_planner::{Arrival, Constraint, Method, Problem, SpeedLaw, UavStart, solve};

fn assert_holds(problem: &Problem, what: &str) -> shipland_planner::Plan {
    let plan = solve(problem).unwrap();
    assert!(plan.feasible, "{what}: the planner reports {:#?}", plan.violations);
    let bad = common::check(problem, &plan);
    assert!(bad.is_empty(), "{what}: the dense check finds\n{}", bad.join("\n"));
    plan
}

fn one(problem: &mut Problem, start: UavStart) {
    problem.uavs = vec![start];
}

#[test]
fn one_uav_from_behind() {
    for method in [Method::NelderMead, Method::HookeJeeves] {
        let mut p = common::formation();
        p.uavs.truncate(1);
        p.solver.method = method;
        let plan = assert_holds(&p, &format!("{method:?}"));
        // 3 km at a ship-relative 15–25 m/s: between two and three minutes.
        let t = plan.uavs[0].arrival_time_s;
        assert!((110.0..200.0).contains(&t), "{t}");
    }
}

/// More freedom for the speed: V(τ) of degree 3 + `speed_free_coefficients`, each
/// coefficient one more search parameter. Feasible and dense-checked; in this
/// problem it buys little (146.2 s with the quartic, 145.9 s with 3 free
/// coefficients at N = 60, Nelder–Mead): the searches do not find the plateau at the
/// speed limit that the minimum-time trajectory flies (scripts/collocation: 122.7 s).
#[test]
fn one_uav_with_more_free_coefficients_in_its_speed() {
    let mut p = common::formation();
    p.uavs.truncate(1);
    let quartic = assert_holds(&p, "quartic");
    // A wigglier V(τ) needs the limits checked more densely: with N = 30 nodes the
    // dense check finds the throttle 0.06 below idle between two of them.
    p.speed_free_coefficients = 3;
    p.nodes = 60;
    for method in [Method::NelderMead, Method::HookeJeeves] {
        p.solver.method = method;
        let plan = assert_holds(&p, &format!("{method:?}, 3 speed coefficients"));
        let u = &plan.uavs[0];
        assert_eq!(u.parameters.len(), 5, "τf, κ0 and three speed coefficients");
        let shipland_planner::plan::SpeedProfile::Polynomial { coefficients } = &u.speed else {
            panic!("polynomial profile expected")
        };
        assert_eq!(coefficients.len(), 7, "degree 6");
        assert!(
            u.arrival_time_s <= quartic.uavs[0].arrival_time_s + 0.5,
            "{method:?}: {} s against the quartic's {} s",
            u.arrival_time_s,
            quartic.uavs[0].arrival_time_s
        );
    }
}

/// The plateau law (up to a plateau airspeed, hold it, down to the arrival
/// airspeed: the minimum-time profile's shape) on the same leg, with both searches:
/// feasible by the dense check; Nelder–Mead then finds a faster plan than with the
/// quartic (132.2 s against 146.2 s; the collocation's minimum is 122.7 s), while
/// Hooke–Jeeves stops in a worse local optimum (179 s).
#[test]
fn one_uav_with_the_plateau_speed_law() {
    let mut p = common::formation();
    p.uavs.truncate(1);
    let quartic = assert_holds(&p, "quartic");
    p.speed_law = SpeedLaw::Plateau;
    for method in [Method::NelderMead, Method::HookeJeeves] {
        p.solver.method = method;
        let plan = assert_holds(&p, &format!("{method:?}, plateau"));
        let u = &plan.uavs[0];
        let shipland_planner::plan::SpeedProfile::Plateau { plateau_mps, .. } = u.speed else {
            panic!("plateau profile expected")
        };
        eprintln!(
            "{method:?}: plateau {plateau_mps:.2} m/s, {:.2} s (quartic {:.2} s), {} evaluations",
            u.arrival_time_s, quartic.uavs[0].arrival_time_s, plan.solver.evaluations
        );
        if method == Method::NelderMead {
            assert!(
                u.arrival_time_s < quartic.uavs[0].arrival_time_s - 5.0,
                "{method:?}: {} s against the quartic's {} s",
                u.arrival_time_s,
                quartic.uavs[0].arrival_time_s
            );
        }
    }
    // The whole approach (fig. 3) with it: feasible by the dense check too.
    let mut w = Problem::from_ron_str(
        include_str!("../../../models/planning/whole_approach_problem.ron"),
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../models/planning/whole_approach_problem.ron"
        ),
    )
    .unwrap();
    w.speed_law = SpeedLaw::Plateau;
    let plan = assert_holds(&w, "whole approach, plateau");
    eprintln!("whole approach, plateau: {:.2} s", plan.uavs[0].arrival_time_s);
}

/// The speed from the throttle history (full, then idle at τT*: the paper's
/// on/off law), calm air, a still target: 500 m behind the glideslope top at its
/// height, slow (18 m/s, as after a wave-off). Full throttle adds 3 m/s² and idle
/// takes 0.9 m/s² away, so on a longer leg the airspeed would pass 35 m/s before
/// the switch could bring it back to 20 m/s at the top; the polynomial law is the
/// one for long legs.
#[test]
fn one_uav_from_behind_with_the_throttle_law() {
    let mut p = common::formation();
    p.wind_mps = [0.0; 3];
    p.speed_law = SpeedLaw::Throttle { on: None, off: None };
    // The net at (0, 0, 10): its glideslope top at (−397.8, 0, 51.8).
    one(
        &mut p,
        UavStart {
            name: "uav1".to_string(),
            position_m: [-900.0, 0.0, 52.0],
            airspeed_mps: 18.0,
            gamma_deg: 0.0,
            mu_deg: 0.0,
        },
    );
    let plan = assert_holds(&p, "throttle law");
    let shipland_planner::plan::SpeedProfile::Throttle { switch_tau_m, .. } = plan.uavs[0].speed else {
        panic!("throttle profile expected")
    };
    assert!(switch_tau_m > 0.0 && switch_tau_m < plan.uavs[0].tau_f_m);
}

/// Ahead of the glideslope top (abeam the ship, flying with it): the path turns
/// back through 180° and again onto the glideslope.
#[test]
fn one_uav_from_ahead_turns_back() {
    for method in [Method::NelderMead, Method::HookeJeeves] {
        let mut p = common::formation();
        p.solver.method = method;
        one(
            &mut p,
            UavStart {
                name: "uav1".to_string(),
                position_m: [300.0, 700.0, 100.0],
                airspeed_mps: 22.0,
                gamma_deg: 0.0,
                mu_deg: 180.0,
            },
        );
        let plan = assert_holds(&p, &format!("{method:?}"));
        // It flew west of the top before turning onto it.
        let least_x = plan.uavs[0]
            .nodes
            .iter()
            .map(|n| n.position_m[0])
            .fold(f64::INFINITY, f64::min);
        assert!(least_x < -397.8 - 50.0, "{least_x}");
    }
}

/// The paper's fig. 3, the shipped `models/planning/whole_approach_problem.ron`: a
/// whole landing approach, from 1.5 km astern and 300 m to the side of the net to
/// 25 m before it, arriving along the glideslope (γ* = 6°) at v_c: the path
/// captures the glideslope's line on its own and flies down it. The floor is 5 m
/// above the sea for the last metres (the net's centre is at 10 m).
#[test]
fn a_whole_approach_to_just_before_the_net() {
    let file = Problem::from_ron_str(
        include_str!("../../../models/planning/whole_approach_problem.ron"),
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../models/planning/whole_approach_problem.ron"
        ),
    )
    .unwrap();
    let (gamma, before) = (6.0_f64.to_radians(), 25.0);
    let Arrival::Glideslope { top_m, length_m, .. } = file.arrival else {
        panic!("a glideslope arrival expected")
    };
    let want = [-before * gamma.cos(), 0.0, 10.0 + before * gamma.sin()];
    assert!(
        (0..3).all(|i| (top_m[i] - want[i]).abs() < 0.01) && length_m == before,
        "{top_m:?}"
    );
    for method in [Method::NelderMead, Method::HookeJeeves] {
        let mut p = file.clone();
        p.solver.method = method;
        let plan = assert_holds(&p, &format!("{method:?}"));
        // The search met its own test: the arrival, 7.6 m above the floor, inside the
        // margin's band, does not count against it (once it did, and the search only
        // minimised the penalty: 132.5 s). 86–88 s; the collocation's minimum of the
        // same problem is 63.7 s (scripts/collocation).
        assert!(plan.penalty < p.solver.epsilon, "{method:?}: G = {}", plan.penalty);
        let t = plan.uavs[0].arrival_time_s;
        assert!((63.0..95.0).contains(&t), "{method:?}: {t} s");
        let nodes = &plan.uavs[0].nodes;
        let last = nodes.last().unwrap();
        assert!(
            last.position_m[0] > -26.0 && last.position_m[2] < 13.0,
            "{:?}",
            last.position_m
        );
        // It comes down from 80 m to 12.6 m, the last 100 m of track near the
        // glideslope's line (within 3 m of its height there).
        for n in nodes.iter().filter(|n| n.position_m[0] > -125.0) {
            let on_line = 10.0 - n.position_m[0] * gamma.tan();
            assert!(
                (n.position_m[2] - on_line).abs() < 3.0,
                "{:?} against {on_line}",
                n.position_m
            );
        }
    }
}

#[test]
fn three_uav_formation() {
    for method in [Method::NelderMead, Method::HookeJeeves] {
        let mut p = common::formation();
        p.solver.method = method;
        let plan = assert_holds(&p, &format!("{method:?}"));
        assert_eq!(plan.landing_order, ["uav1", "uav3", "uav2"]);
    }
}

/// The separation allowance is room the search keeps beyond E, for the errors of
/// flying the plan; the plan is still judged against E. With E raised until it
/// binds on the sample formation (140 m: the plan then passes 150 m apart), the
/// allowance pushes the closest pair out beyond E(1 + m) + a.
#[test]
fn the_separation_allowance_keeps_pairs_farther_apart_than_e() {
    let least = |e: f64, a: f64| {
        let mut p = common::formation();
        p.separation_m = e;
        p.separation_allowance_m = a;
        let plan = assert_holds(&p, &format!("E = {e} m, allowance {a} m"));
        plan.least_separation
            .expect("three UAVs have a least separation")
            .distance_m
    };
    let (without, with) = (least(140.0, 0.0), least(140.0, 20.0));
    assert!(without < 140.0 * 1.03 + 20.0, "{without}");
    assert!(with >= 140.0 * 1.03 + 20.0 - 0.5, "{with} (without: {without})");
    let mut p = common::formation();
    p.separation_allowance_m = -1.0;
    assert!(p.validate().unwrap_err().to_string().contains("separation_allowance_m"));
}

#[test]
fn five_uav_formation() {
    let p = common::formation_5();
    let plan = assert_holds(&p, "5 UAVs");
    assert_eq!(plan.landing_order.len(), 5);
    // The last in landing order waits 120 s for its slot: it holds one orbit (44 s,
    // which with the way back to where it was costs it about 73 s), turning away
    // from the others; the first four do not (their waits of 0–90 s leave too
    // little for an orbit, the way back and the 15 s to spare).
    let held: Vec<(&str, usize, f64)> = plan
        .uavs
        .iter()
        .filter_map(|u| u.hold.map(|h| (u.name.as_str(), h.orbits, h.bank_deg)))
        .collect();
    eprintln!("landing order {:?}, holds {held:?}", plan.landing_order);
    for name in &plan.landing_order[..4] {
        assert!(held.iter().all(|h| h.0 != name), "{name} holds: {held:?}");
    }
    assert!(
        held.iter().any(|h| h.0 == plan.landing_order[4]),
        "the last does not hold: {held:?}"
    );
    for &(name, orbits, bank) in &held {
        assert!(orbits >= 1, "{name}: {orbits} orbits");
        // uav4 is the leftmost of the formation (north, +y), uav5 the rightmost:
        // each turns outward (a left turn banks left, φ < 0).
        let start = p.uavs.iter().find(|u| u.name == name).unwrap();
        assert_eq!(bank < 0.0, start.position_m[1] > 0.0, "{name} banks {bank}");
    }
    // Without `hold` the paths absorb every wait, as before.
    let mut q = p.clone();
    q.schedule.hold = None;
    let plan = assert_holds(&q, "5 UAVs, no holds");
    assert!(plan.uavs.iter().all(|u| u.hold.is_none()));
}

/// The paper's fig. 2: three UAVs reach one point from three directions at one
/// time, then at the shipped problem's set intervals
/// (models/planning/coordinated_arrival_problem.ron).
#[test]
fn coordinated_arrival() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/planning/coordinated_arrival_problem.ron"
    );
    let shipped = Problem::load(std::path::Path::new(path)).unwrap();
    assert!(matches!(shipped.arrival, Arrival::Coordinated { .. }));
    assert_eq!(shipped.schedule.interval_s, 10.0);
    for interval in [0.0, shipped.schedule.interval_s] {
        let mut p = shipped.clone();
        p.schedule.interval_s = interval;
        let plan = assert_holds(&p, &format!("interval {interval}"));
        let t: Vec<f64> = plan.uavs.iter().map(|u| u.arrival_time_s).collect();
        for k in 1..3 {
            assert!((t[k] - t[0] - k as f64 * interval).abs() <= 0.2 + 1e-9, "{t:?}");
        }
    }
}

/// A top above the ceiling cannot be met: the plan says Altitude, by how much,
/// and is not called feasible.
#[test]
fn an_infeasible_problem_names_the_violated_constraint() {
    let mut p = common::formation();
    p.uavs.truncate(1);
    p.altitude_ceiling_m = 40.0;
    p.altitude_floor_m = 20.0;
    let plan = solve(&p).unwrap();
    assert!(!plan.feasible);
    let v = plan
        .violations
        .iter()
        .find(|v| v.constraint == Constraint::Altitude)
        .unwrap_or_else(|| panic!("{:#?}", plan.violations));
    // The top is at 51.8 m: 11.8 m above the 40 m ceiling, at the arrival at least.
    assert!(v.excess >= 11.8 - 1e-9, "{v}");
    assert_eq!(v.limit, 40.0);
    assert_eq!(v.unit, "m");
    assert!(v.to_string().starts_with("Altitude violated by uav1 at t = "), "{v}");
    // The JSON says so too.
    let json = plan.to_json().unwrap();
    assert!(json.contains("\"feasible\": false") && json.contains("\"constraint\": \"Altitude\""));
}

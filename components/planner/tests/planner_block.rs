//! The `formation_planner` block on a bench: it plans from the tracks it measured,
//! publishes each UAV's planned point after the solve delay, and never sends an
//! infeasible plan (it widens the slots twice, then leaves every reference invalid,
//! saying which constraint and by how much).

use shipland_framework::harness::Harness;
use shipland_framework::registry::Registry;
use shipland_framework::value::Value;
use shipland_guidance::reference::ReferencePoint;

fn registry() -> Registry {
    let mut r = Registry::new();
    shipland_planner::register(&mut r);
    r
}

/// The shipped 3-UAV problem, with `edit` applied, in a scratch file.
fn problem_file(name: &str, edit: &dyn Fn(String) -> String) -> std::path::PathBuf {
    // The vehicle file it names, where the copy can find it.
    let vehicle = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/vehicles/silver_fox.ron");
    let text = include_str!("../../../models/planning/formation_3uav_problem.ron")
        .replace("\"../vehicles/silver_fox.ron\"", &format!("{vehicle:?}"));
    let dir = std::env::temp_dir().join(format!("shipland-planner-block-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, edit(text)).unwrap();
    path
}

/// Three UAVs flying East at 25 m/s from the problem's starts, the glideslope of the
/// problem at the planning instant; `steps` at 20 Hz.
fn fly(problem: &std::path::Path, steps: usize) -> Harness {
    let params = format!(
        "(problem_file: {:?}, uavs: 3, plan_at_s: 2.0, solve_delay_s: 1.0, wind_mps: (0.0, 0.0, 0.0))",
        problem.display().to_string()
    );
    let mut h = Harness::new(&registry(), "formation_planner", &params, 20.0).unwrap();
    let starts = [[-3400.0, 0.0, 100.0], [-3550.0, 150.0, 110.0], [-3550.0, -150.0, 90.0]];
    let g = 6f64.to_radians();
    for n in 0..steps {
        let t = n as f64 / 20.0;
        for (k, s) in starts.iter().enumerate() {
            let k = k + 1;
            h.set_input(&format!("position{k}"), Value::Vec3([s[0] + 25.0 * t, s[1], s[2]]))
                .unwrap();
            h.set_input(&format!("measured_at{k}"), Value::F64(t)).unwrap();
            h.set_input(&format!("valid{k}"), Value::Bool(true)).unwrap();
            h.set_input(&format!("airspeed{k}"), Value::F64(25.0)).unwrap();
        }
        h.set_input("p0", Value::Vec3([-397.8, 0.0, 51.8])).unwrap();
        h.set_input(
            "p_t",
            Value::Vec3([-397.8 + 400.0 * g.cos(), 0.0, 51.8 - 400.0 * g.sin()]),
        )
        .unwrap();
        h.set_input("tangent", Value::Vec3([g.cos(), 0.0, -g.sin()])).unwrap();
        // The ship's 10 m/s: in its frame the 6° glideslope is a 3° descent through
        // the air, which the airframe can fly (the crate doc says why).
        h.set_input("net_velocity", Value::Vec3([10.0, 0.0, 0.0])).unwrap();
        h.set_input("glideslope_valid", Value::Bool(true)).unwrap();
        h.set_input("v_c", Value::F64(20.0)).unwrap();
        h.step().unwrap();
    }
    h.output_only().unwrap();
    h
}

fn reference(h: &Harness, k: usize) -> ReferencePoint {
    match h.output(&format!("reference{k}")).unwrap() {
        Value::Message(f) => ReferencePoint::from_fields(f),
        v => panic!("{v:?}"),
    }
}

#[test]
fn the_plan_is_published_after_the_solve_delay_and_followed_from_the_tracks() {
    let p = problem_file("ok.ron", &|t| t);
    // Before the publication (planned at 2 s, published at 3 s): no plan.
    let h = fly(&p, 50);
    assert!(!reference(&h, 1).valid);
    assert_eq!(h.output("plan_valid").unwrap(), &Value::Bool(false));
    let mut h = fly(&p, 80);
    assert_eq!(h.output("plan_valid").unwrap(), &Value::Bool(true));
    for k in 1..=3 {
        let r = reference(&h, k);
        assert!(r.valid, "uav{k}");
        // It starts where the UAV is, flying on as it flies (at 4 s: 100 m on).
        assert_eq!(r.time_s, 4.0);
        assert!(r.airspeed > 20.0 && r.airspeed < 35.0, "uav{k}: {}", r.airspeed);
    }
    let start = reference(&h, 1).position;
    assert!(
        (start[0] - (-3400.0 + 100.0)).abs() < 3.0 && start[1].abs() < 1.0,
        "{start:?}"
    );
    let r = h.finish();
    assert_eq!(r["feasible"], true);
    assert_eq!(r["planned_at_s"], 2.0);
    assert_eq!(r["published_at_s"], 3.0);
}

#[test]
fn an_infeasible_plan_is_never_sent_and_says_why() {
    // A ceiling below the glideslope's top: no slots make that flyable.
    let p = problem_file("low_ceiling.ron", &|t| {
        t.replace("altitude_ceiling_m: 300.0", "altitude_ceiling_m: 45.0")
    });
    let mut h = fly(&p, 80);
    assert_eq!(h.output("plan_valid").unwrap(), &Value::Bool(false));
    for k in 1..=3 {
        assert!(!reference(&h, k).valid, "uav{k} got an infeasible plan");
    }
    let r = h.finish().clone();
    assert_eq!(r["feasible"], false);
    // Widened twice: 30 s, 45 s, 67.5 s.
    assert_eq!(r["slot_interval_s"], 67.5);
    let why = r["violations"].as_str().unwrap();
    assert!(why.contains("Altitude of uav"), "{why}");
    let log: Vec<String> = h.simulation().log().iter().map(|l| l.message.clone()).collect();
    assert!(
        log.iter().any(
            |l| l.starts_with("no feasible plan, even with slots 67.5 s apart: ") && l.contains("Altitude of uav2")
        ),
        "{log:?}"
    );
}

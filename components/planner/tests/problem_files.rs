//! The problem as a file: the sample parses and matches the shipped vehicle; bad
//! input is refused with a message that names the parameter; the plan round-trips
//! through JSON; solving is deterministic.

mod common;

use shipland_planner::{LandingOrder, Plan, PlanError, Problem, solve};

#[test]
fn the_sample_reads_the_shipped_vehicle_file() {
    let p = common::formation();
    let airframe = shipland_aircraft::trim::silver_fox().unwrap();
    let engine = shipland_aircraft::trim::silver_fox_engine().unwrap();
    let autopilot = shipland_aircraft::trim::piccolo_autopilot().unwrap();
    let v = &p.vehicle;
    assert_eq!(
        (v.mass_kg, v.wing_area_m2, v.cd0, v.k_induced, v.cl_max),
        (
            airframe.mass_kg,
            airframe.wing_area_m2,
            airframe.cd0,
            airframe.k_induced,
            airframe.cl_max
        )
    );
    assert_eq!(
        (v.thrust_max_n, v.t_delta_s, v.fuel_flow_max_kg_s),
        (engine.thrust_max_n, engine.t_delta_s, engine.fuel_flow_max_kg_s)
    );
    assert_eq!(
        (
            v.n_z_min,
            v.n_z_max,
            v.n_z_rate_max_per_s,
            v.phi_max_deg,
            v.roll_rate_max_deg_s
        ),
        (
            autopilot.n_z_min,
            autopilot.n_z_max,
            autopilot.n_z_rate_max_per_s,
            autopilot.phi_max_deg,
            autopilot.roll_rate_max_deg_s
        )
    );
    assert_eq!(
        (
            v.delta_t_min,
            v.delta_t_max,
            v.delta_t_rate_max_per_s,
            v.airspeed_min_mps,
            v.airspeed_max_mps,
            v.climb_rate_max_mps
        ),
        (
            autopilot.delta_t_min,
            autopilot.delta_t_max,
            autopilot.delta_t_rate_max_per_s,
            autopilot.airspeed_min_mps,
            autopilot.airspeed_max_mps,
            autopilot.climb_rate_max_mps
        )
    );
    assert_eq!(p.schedule.interval_s, 30.0);
    assert_eq!(p.separation_m, 50.0);
    assert_eq!(p.uavs.len(), 3);
}

fn sample_text() -> &'static str {
    include_str!("../../../models/planning/formation_3uav_problem.ron")
}

/// A problem file beside the shipped ones (it names the vehicle file as they do).
const BAD: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/planning/bad.ron");

fn refused(text: &str) -> String {
    Problem::from_ron_str(text, BAD).unwrap_err().to_string()
}

#[test]
fn bad_input_is_refused_naming_the_parameter() {
    assert_eq!(
        refused(&sample_text().replace("acceleration_max_mps2: 4.0", "acceleration_max_mps2: -1.0")),
        "problem: vehicle.acceleration_max_mps2: -1 must be positive"
    );
    assert_eq!(
        refused(&sample_text().replace("bank_deg: 20.0", "bank_deg: 40.0")),
        "problem: schedule.hold.bank_deg: 40 must be within (0, 30) (the vehicle's φmax)"
    );
    // The vehicle's definition file: missing, or without a section the planner reads.
    let e = refused(&sample_text().replace("../vehicles/silver_fox.ron", "../vehicles/no_such.ron"));
    let line = sample_text()
        .lines()
        .position(|l| l.contains("vehicle: Definition("))
        .unwrap()
        + 1;
    assert!(
        e.starts_with(&format!(
            "{BAD}:{line}:14: vehicle: Definition(file: \"../vehicles/no_such.ron\"): "
        )) && e.contains("no_such.ron: No such file"),
        "{e}"
    );
    let e = Problem::from_ron_str_with(sample_text(), "p.ron", &mut |_| Ok("(airframe: ())".into()))
        .unwrap_err()
        .to_string();
    assert!(e.contains("section `airframe` of a vehicle file: "), "{e}");
    let e = Problem::from_ron_str_with(sample_text(), "p.ron", &mut |_| {
        Ok(shipland_aircraft::vehicle::SILVER_FOX.replace("    engine: (", "    motor: ("))
    })
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("a vehicle file has no section `engine`; its sections: airframe, motor, autopilot"),
        "{e}"
    );
    assert_eq!(
        refused(&sample_text().replace("    nodes: 30,", "    nodes: 30,\n    speed_free_coefficients: 0,")),
        "problem: speed_free_coefficients: 0 must be within [1, 8] (the speed polynomial's degree is 3 + this, at most 11)"
    );
    assert_eq!(
        refused(&sample_text().replace("name: \"uav3\"", "name: \"uav2\"")),
        "problem: uavs[2].name: \"uav2\" is used twice; names must be unique"
    );
    assert_eq!(
        refused(&sample_text().replace("wind_mps: (-10.0, 0.0, 0.0)", "wind_mps: (-20.0, 0.0, 0.0)")),
        "problem: wind_mps: 20.00 m/s is not below the least airspeed (17 m/s)"
    );
    assert_eq!(
        refused(&sample_text().replace("order: ByTimeToGo", "order: Given([\"uav1\", \"uav2\"])")),
        "problem: schedule.order: [\"uav1\", \"uav2\"] must name every UAV exactly once ({\"uav1\", \"uav2\", \"uav3\"})"
    );
    assert_eq!(
        refused(&sample_text().replace("airspeed_mps: 20.0,", "airspeed_mps: 40.0,")),
        "problem: arrival.airspeed_mps: 40 is outside the vehicle's [17, 35] m/s"
    );
    assert_eq!(
        refused(&sample_text().replace("nodes: 30,", "nodes: 3,")),
        "problem: nodes: 3 must be within [5, 2000]"
    );
}

#[test]
fn a_syntax_error_names_the_file_line_and_column() {
    let e = Problem::from_ron_str(&sample_text().replace("separation_m: 50.0", "separation: 50.0"), BAD).unwrap_err();
    let PlanError::Syntax { file, line, .. } = &e else {
        panic!("{e}")
    };
    assert_eq!(file, BAD);
    let want_line = sample_text()
        .lines()
        .position(|l| l.contains("separation_m: 50.0"))
        .unwrap()
        + 1;
    assert_eq!(*line, want_line, "{e}");
    // The vehicle definition, resolved before the parse, keeps the lines after it.
    assert!(e.to_string().starts_with(&format!("{BAD}:{want_line}:")), "{e}");
    assert!(e.to_string().contains("separation"), "{e}");
    let e = Problem::load(std::path::Path::new("no/such/problem.ron")).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("no/such/problem.ron: cannot read the problem file: "),
        "{e}"
    );
}

#[test]
fn the_plan_round_trips_through_json_and_solving_is_deterministic() {
    let mut p = common::formation();
    p.uavs.truncate(2);
    p.schedule.order = LandingOrder::Given(vec!["uav2".into(), "uav1".into()]);
    let a = solve(&p).unwrap();
    let b = solve(&p).unwrap();
    let (ja, jb) = (a.to_json().unwrap(), b.to_json().unwrap());
    assert_eq!(ja, jb, "two solves of one problem differ");
    let back: Plan = serde_json::from_str(&ja).unwrap();
    assert_eq!(back, a);
    assert_eq!(a.landing_order, ["uav2", "uav1"]);
    // The plan's data: N nodes per UAV, with what the path follower needs.
    assert_eq!(a.uavs[0].nodes.len(), p.nodes);
    assert!(ja.contains("\"n_z\"") && ja.contains("\"thrust_n\"") && ja.contains("\"evaluations\""));
    // And the problem itself round-trips through RON.
    let text = ron::ser::to_string_pretty(&p, ron::ser::PrettyConfig::default()).unwrap();
    assert_eq!(Problem::from_ron_str(&text, "round trip").unwrap(), p);
}

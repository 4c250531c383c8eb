//! The quality of the search: the time of flight it finds against a dense
//! multi-start search of the same three parameters (τf, κ0 and the speed
//! parameter), for one UAV of the sample problem from behind and from ahead.
//!
//! The reference: a 12 × 13 × 13 grid over the parameter box, each feasible grid
//! point's neighbourhood then polished by Nelder–Mead with a 10× budget; the best
//! feasible time is the reference. The gap is (J_found − J_ref) / J_ref in per cent.
//!
//! `cargo run --release -p shipland-planner --example quality_gap`

use shipland_planner::{Method, Problem, UavStart, solve};

fn problem(start: Option<UavStart>, method: Method) -> Problem {
    let mut p = Problem::from_ron_str(
        include_str!("../../../models/planning/formation_3uav_problem.ron"),
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../models/planning/formation_3uav_problem.ron"
        ),
    )
    .expect("the sample problem parses");
    p.uavs.truncate(1);
    if let Some(s) = start {
        p.uavs = vec![s];
    }
    p.solver.method = method;
    p
}

fn main() {
    let ahead = UavStart {
        name: "uav1".to_string(),
        position_m: [300.0, 700.0, 100.0],
        airspeed_mps: 22.0,
        gamma_deg: 0.0,
        mu_deg: 180.0,
    };
    for (case, start) in [("from behind", None), ("from ahead", Some(ahead))] {
        let reference = shipland_planner::quality::dense_search(&problem(start.clone(), Method::NelderMead))
            .expect("valid problem");
        for method in [Method::NelderMead, Method::HookeJeeves] {
            let plan = solve(&problem(start.clone(), method)).expect("valid problem");
            let gap = 100.0 * (plan.cost - reference.cost) / reference.cost;
            println!(
                "{case}, {method:?}: J = {:.3} s ({} evaluations) against the dense search's {:.3} s ({} evaluations): gap {gap:+.2} %",
                plan.cost, plan.solver.evaluations, reference.cost, reference.evaluations
            );
        }
    }
}

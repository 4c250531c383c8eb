//! Solves a problem file and prints a summary, or the plan as JSON with `--json`.
//!
//! `cargo run --release -p shipland-planner --example solve_problem -- models/planning/formation_3uav_problem.ron`

use shipland_planner::{Problem, solve};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args.next().ok_or("usage: solve_problem PROBLEM.ron [--json]")?;
    let json = args.next().as_deref() == Some("--json");
    let problem = Problem::load(std::path::Path::new(&path))?;
    let start = Instant::now();
    let plan = solve(&problem)?;
    let elapsed = start.elapsed();
    if json {
        println!("{}", plan.to_json()?);
        return Ok(());
    }
    println!(
        "feasible {}, J = {:.3} ({:?}), G = {:.3e}, {} evaluations, {} iterations, {:.1} ms",
        plan.feasible,
        plan.cost,
        plan.cost_kind,
        plan.penalty,
        plan.solver.evaluations,
        plan.solver.iterations,
        elapsed.as_secs_f64() * 1e3
    );
    for v in &plan.violations {
        println!("  {v}");
    }
    for u in &plan.uavs {
        println!(
            "  {}: slot {} arrives {:.2} s (slot {:.2} s), {:.0} m",
            u.name, u.landing_slot, u.arrival_time_s, u.slot_time_s, u.path_length_m
        );
    }
    if let Some(l) = &plan.least_separation {
        println!(
            "  least separation {:.1} m ({} & {} at {:.1} s)",
            l.distance_m, l.uavs[0], l.uavs[1], l.time_s
        );
    }
    Ok(())
}

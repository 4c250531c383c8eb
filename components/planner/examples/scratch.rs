use shipland_planner::*;
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let mut p = Problem::load(std::path::Path::new(&path)).unwrap();
    if let Some(m) = std::env::args().nth(2) {
        p.uavs.truncate(m.parse().unwrap());
    }
    if std::env::args().nth(3).as_deref() == Some("hj") {
        p.solver.method = Method::HookeJeeves;
    }
    let t = std::time::Instant::now();
    let plan = solve(&p).unwrap();
    let el = t.elapsed();
    println!(
        "feasible {} cost {:.3} G {:.3e} evals {} time {:?}",
        plan.feasible, plan.cost, plan.penalty, plan.solver.evaluations, el
    );
    for v in &plan.violations {
        println!("  {v}");
    }
    for ph in &plan.solver.phases {
        println!("  phase {:?}", ph);
    }
    for u in &plan.uavs {
        println!(
            "{} slot {} arr {:.2} (slot {:.2}) len {:.0} params {:?}",
            u.name, u.landing_slot, u.arrival_time_s, u.slot_time_s, u.path_length_m, u.parameters
        );
        for n in u.nodes.iter().step_by(4) {
            println!(
                "   t {:6.1} p ({:7.1},{:7.1},{:6.1}) V {:5.2} g {:5.1} mu {:6.1} phi {:6.1} nz {:5.2} T {:5.1} dT {:5.2} CL {:4.2}",
                n.time_s,
                n.position_m[0],
                n.position_m[1],
                n.position_m[2],
                n.airspeed_mps,
                n.gamma_rad.to_degrees(),
                n.mu_rad.to_degrees(),
                n.phi_rad.to_degrees(),
                n.n_z,
                n.thrust_n,
                n.delta_t,
                n.lift_coefficient
            );
        }
    }
    if let Some(l) = &plan.least_separation {
        println!("least sep {:?}", l);
    }
}

//! Solve time of the sample formation problem (models/planning/) for M = 1, 3, 5
//! UAVs, Nelder–Mead against Hooke–Jeeves. Before the timings, each case's
//! function evaluations, cost and feasibility are printed once; the timings
//! themselves are reported as ratios to M = 1 with Nelder–Mead, measured in the
//! same run. Targets on the reference machine (release): M = 1 ≤ 5 ms, M = 5 ≤
//! 250 ms.

use criterion::{Criterion, criterion_group, criterion_main};
use shipland_planner::{Method, Problem, UavStart, solve};
use std::hint::black_box;
use std::time::Instant;

fn problem(m: usize, method: Method) -> Problem {
    let mut p = Problem::from_ron_str(
        include_str!("../../../models/planning/formation_3uav_problem.ron"),
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../models/planning/formation_3uav_problem.ron"
        ),
    )
    .expect("the sample problem parses");
    for (name, y, z) in [("uav4", 300.0, 120.0), ("uav5", -300.0, 80.0)] {
        p.uavs.push(UavStart {
            name: name.to_string(),
            position_m: [-3700.0, y, z],
            airspeed_mps: 25.0,
            gamma_deg: 0.0,
            mu_deg: 0.0,
        });
    }
    p.uavs.truncate(m);
    p.solver.method = method;
    p
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("solve");
    group.sample_size(10);
    let mut baseline = None;
    for m in [1, 3, 5] {
        for method in [Method::NelderMead, Method::HookeJeeves] {
            let p = problem(m, method);
            let plan = solve(&p).expect("the problem is valid");
            // A quick wall-clock mean beside criterion's own statistics, for the ratio.
            let runs = if m == 1 { 50 } else { 5 };
            let start = Instant::now();
            for _ in 0..runs {
                black_box(solve(black_box(&p)).expect("valid"));
            }
            let mean = start.elapsed().as_secs_f64() / runs as f64;
            let base = *baseline.get_or_insert(mean);
            println!(
                "M = {m}, {method:?}: {} evaluations, {} iterations, J = {:.2}, feasible {}, {:.2} ms ({:.1}× M = 1 NM)",
                plan.solver.evaluations,
                plan.solver.iterations,
                plan.cost,
                plan.feasible,
                mean * 1e3,
                mean / base
            );
            group.bench_function(format!("M{m}_{method:?}"), |b| b.iter(|| solve(black_box(&p))));
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

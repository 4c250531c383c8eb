//! A reference for the search's quality: a dense multi-start search of the same
//! parameters, for a one-UAV problem.
//!
//! A grid over the parameter box (τf/L at 12 values from 0.1 to 4, κ0/κ_ref at 13
//! from −1.2 to 1.2, the third parameter at 13 across its range; the free path
//! coefficients, if any, at 0), then Nelder–Mead with ten times the problem's
//! budget from each of the five best grid points (feasible-first). Slow by design:
//! for examples and ignored tests, not for planning.

use crate::dynamics::Law;
use crate::error::PlanError;
use crate::planner::Planner;
use crate::problem::Problem;
use crate::search::{self, Method, Score, SearchSettings};

/// What the dense search found.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    /// The best feasible cost J (∞ when none is feasible).
    pub cost: f64,
    /// Its scaled parameters.
    pub x: Vec<f64>,
    /// Objective evaluations spent.
    pub evaluations: usize,
}

/// The dense search over the first UAV of `problem` (the others are ignored).
pub fn dense_search(problem: &Problem) -> Result<Reference, PlanError> {
    let mut p = problem.clone();
    p.uavs.truncate(1);
    let planner = Planner::new(&p)?;
    let eps = p.solver.epsilon;
    let mut objective = |x: &[f64]| planner.score_one(0, x);
    let per = planner.model.parameters_per_uav();
    let thirds: Vec<f64> = match planner.model.law {
        Law::Throttle { .. } => (0..13).map(|i| i as f64 / 12.0).collect(),
        Law::Polynomial => (0..13).map(|i| -1.5 + 3.0 * i as f64 / 12.0).collect(),
        Law::Plateau => (0..13).map(|i| i as f64 / 12.0).collect(),
    };
    let mut grid: Vec<(Vec<f64>, Score)> = Vec::new();
    for i in 0..12 {
        let tau = 0.1 * (40.0f64).powf(i as f64 / 11.0);
        for j in 0..13 {
            let kappa = -1.2 + 2.4 * j as f64 / 12.0;
            for &third in &thirds {
                let mut x = vec![tau, kappa, third];
                if planner.model.law == Law::Plateau {
                    x.extend([0.2, 0.2]);
                }
                x.resize(per, 0.0);
                let s = objective(&x);
                grid.push((x, s));
            }
        }
    }
    let mut evaluations = grid.len();
    grid.sort_by(|a, b| {
        if a.1.better_than(&b.1, eps) {
            std::cmp::Ordering::Less
        } else if b.1.better_than(&a.1, eps) {
            std::cmp::Ordering::Greater
        } else {
            std::cmp::Ordering::Equal
        }
    });
    let settings = SearchSettings {
        method: Method::NelderMead,
        epsilon: eps,
        max_evaluations: 10 * p.solver.max_evaluations_per_uav,
        initial_step: 0.15,
        tolerance: 1e-6,
        restarts: 3,
        stop_when_feasible: false,
    };
    let mut best = Reference {
        cost: f64::INFINITY,
        x: Vec::new(),
        evaluations: 0,
    };
    for (x0, _) in grid.iter().take(5) {
        let r = search::minimize(&mut objective, x0, &settings);
        evaluations += r.evaluations;
        if r.score.feasible(eps) && r.score.cost < best.cost {
            best.cost = r.score.cost;
            best.x = r.x;
        }
    }
    best.evaluations = evaluations;
    Ok(best)
}

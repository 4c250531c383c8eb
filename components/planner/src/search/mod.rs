//! Zero-order searches over the scaled parameters Ξ, modified as the paper asks:
//! points are compared by J only when both are feasible (G < ε).
//!
//! **Feasible-first ordering** ([`Score::better_than`]): a point with G < ε beats
//! any with G ≥ ε; two feasible points compare by J; two infeasible points compare
//! by G (the less infeasible wins). This is a strict weak order, so the sorting and
//! the accept/reject tests of both methods are well defined, and with ties broken
//! by position (the earlier point wins) the searches are deterministic: no
//! randomness, no hashing, the same bits on every run.
//!
//! - [`nelder_mead`]: the downhill simplex with the adaptive coefficients of Gao and
//!   Han (2012), which keep it working beyond a handful of dimensions (the M-UAV
//!   problem has 3M parameters), and restarts from the best vertex.
//! - [`hooke_jeeves`]: pattern search with exploratory moves along each axis,
//!   pattern moves, and step halving.
//!
//! Calls: [`minimize`] with the objective, a start point and [`SearchSettings`];
//! it returns the best point found and its statistics.

pub mod hooke_jeeves;
pub mod nelder_mead;

use serde::{Deserialize, Serialize};

/// What the objective returns for one point: the cost J and the penalty G.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Score {
    /// The cost J.
    pub cost: f64,
    /// The penalty G ≥ 0 (0 when every constraint holds).
    pub penalty: f64,
}

impl Score {
    /// Whether G < ε.
    pub fn feasible(&self, epsilon: f64) -> bool {
        self.penalty < epsilon
    }

    /// Feasible-first order: `self` is strictly better than `other`. NaN scores are
    /// worse than any other.
    pub fn better_than(&self, other: &Score, epsilon: f64) -> bool {
        let (a, b) = (self.key(epsilon), other.key(epsilon));
        a < b
    }

    /// (class, value) with class 0 feasible (value J), 1 infeasible (value G),
    /// 2 NaN.
    fn key(&self, epsilon: f64) -> (u8, f64) {
        if self.cost.is_nan() || self.penalty.is_nan() {
            (2, 0.0)
        } else if self.feasible(epsilon) {
            (0, self.cost)
        } else {
            (1, self.penalty)
        }
    }
}

/// Which zero-order method.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Method {
    /// Nelder–Mead downhill simplex (adaptive coefficients).
    #[default]
    NelderMead,
    /// Hooke–Jeeves pattern search.
    HookeJeeves,
}

/// Settings of one search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SearchSettings {
    /// Which method.
    pub method: Method,
    /// Feasibility threshold ε on G.
    pub epsilon: f64,
    /// Budget of objective evaluations.
    pub max_evaluations: usize,
    /// Initial step (simplex edge, pattern step), in the scaled parameters.
    pub initial_step: f64,
    /// Stop when the simplex (or the pattern step) is smaller than this.
    pub tolerance: f64,
    /// Nelder–Mead: restarts from the best vertex after convergence.
    pub restarts: usize,
    /// Stop at the first point with G < ε (when any feasible point will do).
    pub stop_when_feasible: bool,
}

/// The outcome of one search.
#[derive(Clone, Debug, PartialEq)]
pub struct SearchResult {
    /// Best point.
    pub x: Vec<f64>,
    /// Its score.
    pub score: Score,
    /// Iterations (simplex transformations, or pattern-search rounds).
    pub iterations: usize,
    /// Objective evaluations.
    pub evaluations: usize,
    /// Whether it stopped on the tolerance rather than the budget.
    pub converged: bool,
}

/// Minimizes `f` from `x0` with the method of `settings`.
pub fn minimize(f: &mut dyn FnMut(&[f64]) -> Score, x0: &[f64], settings: &SearchSettings) -> SearchResult {
    match settings.method {
        Method::NelderMead => nelder_mead::minimize(f, x0, settings),
        Method::HookeJeeves => hooke_jeeves::minimize(f, x0, settings),
    }
}

/// An objective that counts its evaluations and stops answering (with NaN, the
/// worst score) once over budget.
/// With `stop_when_feasible`, it also stops once a feasible point was seen (the
/// searches keep that point: every later answer is the worst score).
pub(crate) struct Counted<'a> {
    f: &'a mut dyn FnMut(&[f64]) -> Score,
    pub(crate) evaluations: usize,
    budget: usize,
    stop_when_feasible: Option<f64>,
    found: bool,
}

impl<'a> Counted<'a> {
    pub(crate) fn new(f: &'a mut dyn FnMut(&[f64]) -> Score, s: &SearchSettings) -> Self {
        Self {
            f,
            evaluations: 0,
            budget: s.max_evaluations,
            stop_when_feasible: s.stop_when_feasible.then_some(s.epsilon),
            found: false,
        }
    }

    pub(crate) fn exhausted(&self) -> bool {
        self.evaluations >= self.budget || self.found
    }

    pub(crate) fn eval(&mut self, x: &[f64]) -> Score {
        if self.exhausted() {
            return Score {
                cost: f64::NAN,
                penalty: f64::NAN,
            };
        }
        self.evaluations += 1;
        let s = (self.f)(x);
        if let Some(eps) = self.stop_when_feasible {
            self.found = s.feasible(eps);
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(method: Method) -> SearchSettings {
        SearchSettings {
            method,
            epsilon: 1e-9,
            max_evaluations: 20_000,
            initial_step: 0.5,
            tolerance: 1e-9,
            restarts: 1,
            stop_when_feasible: false,
        }
    }

    /// Rosenbrock's function, unconstrained: both methods find (1, 1).
    #[test]
    fn both_methods_find_the_rosenbrock_minimum() {
        for method in [Method::NelderMead, Method::HookeJeeves] {
            let mut f = |x: &[f64]| Score {
                cost: 100.0 * (x[1] - x[0] * x[0]).powi(2) + (1.0 - x[0]).powi(2),
                penalty: 0.0,
            };
            let r = minimize(&mut f, &[-1.2, 1.0], &settings(method));
            assert!(
                (r.x[0] - 1.0).abs() < 1e-4 && (r.x[1] - 1.0).abs() < 1e-4,
                "{method:?}: {r:?}"
            );
            assert!(r.evaluations <= 20_000);
        }
    }

    /// min x + y subject to x² + y² ≤ 1 (G the squared excess): the constrained
    /// minimum (−1/√2, −1/√2) is found from an infeasible start, and the answer is
    /// feasible, not the unconstrained −∞ direction.
    #[test]
    fn feasible_first_ordering_finds_a_constrained_minimum() {
        for method in [Method::NelderMead, Method::HookeJeeves] {
            let mut f = |x: &[f64]| Score {
                cost: x[0] + x[1],
                penalty: (x[0] * x[0] + x[1] * x[1] - 1.0).max(0.0).powi(2),
            };
            let r = minimize(&mut f, &[3.0, 2.0], &settings(method));
            let want = -core::f64::consts::FRAC_1_SQRT_2;
            assert!(r.score.feasible(1e-9), "{method:?}: {r:?}");
            match method {
                Method::NelderMead => {
                    assert!((r.x[0] - want).abs() < 1e-3 && (r.x[1] - want).abs() < 1e-3, "{r:?}")
                }
                // Pattern search moves along the axes only: on a boundary oblique to
                // them it stalls where no axis step is both feasible and better
                // (here at cost ≈ −1.006 against the optimum −√2). Feasible, and
                // better than its start, is what it promises.
                Method::HookeJeeves => assert!(r.score.cost < -1.0, "{r:?}"),
            }
        }
    }

    #[test]
    fn ordering_puts_feasible_points_first() {
        let eps = 1e-6;
        let feasible_dear = Score {
            cost: 100.0,
            penalty: 0.0,
        };
        let infeasible_cheap = Score {
            cost: 1.0,
            penalty: 1.0,
        };
        let less_infeasible = Score {
            cost: 50.0,
            penalty: 0.5,
        };
        assert!(feasible_dear.better_than(&infeasible_cheap, eps));
        assert!(less_infeasible.better_than(&infeasible_cheap, eps));
        assert!(!infeasible_cheap.better_than(&feasible_dear, eps));
        let nan = Score {
            cost: f64::NAN,
            penalty: 0.0,
        };
        assert!(infeasible_cheap.better_than(&nan, eps));
    }

    #[test]
    fn stop_when_feasible_stops_at_the_first_feasible_point() {
        for method in [Method::NelderMead, Method::HookeJeeves] {
            let mut calls = 0;
            let mut f = |x: &[f64]| {
                calls += 1;
                Score {
                    cost: x[0],
                    penalty: (2.0 - x[0]).max(0.0),
                }
            };
            let s = SearchSettings {
                stop_when_feasible: true,
                ..settings(method)
            };
            let r = minimize(&mut f, &[0.0, 0.0], &s);
            assert!(r.score.feasible(1e-9) && r.x[0] >= 2.0, "{method:?}: {r:?}");
            assert!(r.evaluations < 30, "{method:?}: {r:?}");
        }
    }

    #[test]
    fn searches_are_deterministic() {
        for method in [Method::NelderMead, Method::HookeJeeves] {
            let run = || {
                let mut f = |x: &[f64]| Score {
                    cost: (x[0] - 0.3).powi(2) + 3.0 * (x[1] + 0.1).powi(4) + x[2].abs(),
                    penalty: (x[0] + x[1] - 1.0).max(0.0),
                };
                minimize(&mut f, &[1.0, 1.0, 1.0], &settings(method))
            };
            let (a, b) = (run(), run());
            assert_eq!(a, b);
            assert_eq!(
                a.x.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                b.x.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            );
        }
    }
}

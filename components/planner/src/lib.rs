//! shipland's near-optimal trajectory planner: the direct method of Kaminer et al.,
//! *Cooperative Control of Small UAVs for Naval Applications* (section II), after
//! Yakimenko (2000), *Direct method for rapid prototyping of near-optimal aircraft
//! trajectories*.
//!
//! # The method
//! Each UAV's path is a set of **reference functions** of a virtual arc τ ∈ [0, τf],
//! one polynomial per coordinate (eq. 2, [`polynomial`]):
//!
//! ```text
//! x_i(τ) = Σ_{k=0..n} a_ik · (max(1, k−2))! · τ^k / k!
//! ```
//!
//! whose coefficients meet the boundary conditions: position, direction of flight
//! (x′ = unit vector) and acceleration (x″ = curvature × normal) at both ends, so
//! d0 = df = 2 and n* = 5; `free_coefficients` raises the degree, each extra
//! coefficient ℵ a search parameter. The **speed** along the path is a reference
//! polynomial V(τ) or is integrated from a throttle history switching at τT*, with
//! the engine lag (eqs. 3, 4). **Inverse dynamics** on N nodes equally spaced in τ
//! ([`dynamics`]) gives time, γ, μ, φ, n_z, n_x, thrust and throttle at each node, in
//! the frame and sign conventions of eq. 1 as components/CONVENTIONS.md reads it
//! (μ counter-clockwise from East, φ > 0 right wing down, μ̇ = −g n_z sin φ/(V cos γ)).
//!
//! The search varies Ξ = (τf, κ0, τT*) per UAV (κ0 the initial planar curvature;
//! with the polynomial speed law, the third is V(τ)'s free coefficient) to minimize
//! J (time of flight by default, [`problem::Cost`]) subject to the penalty G < ε,
//! G summing the squared, normalised violations of every limit on n_z, φ, δT, V,
//! C_L, height and their rates, the final airspeed (throttle law), the arrival
//! slots (t_k − t_(k−1) = Δ in landing order) and the separation
//! ‖x_j − x_k‖ ≥ E of every pair at every instant ([`constraints`]). Nelder–Mead
//! and Hooke–Jeeves ([`search`]) compare J only among points with G < ε.
//!
//! # Frame: plan in the ship's frame
//! The glideslope is attached to the net and moves with the ship. A problem is best
//! posed in a frame moving with the ship (steady course and speed): positions
//! relative to it, the glideslope and its top then stand still, and the wind is the
//! air's velocity relative to the ship (true wind − ship velocity, a constant). This
//! is exact for a ship on a steady course at a steady speed, keeps every airspeed,
//! load and bank constraint exact (they depend on the air-relative motion only), and
//! keeps separations exact (a common translation). It also makes the 6° glideslope a
//! ≈ 3° air-relative descent at 20 m/s behind a 10 m/s ship, which the Silver Fox can
//! fly (its idle glide at 20 m/s is ≈ 4.5°). A re-plan on an event (a wave-off, a
//! change of course) starts from the UAVs' states at that time.
//!
//! # Landing order
//! Given, or by the estimated time to go ([`problem::LandingOrder::ByTimeToGo`]):
//! the straight-line distance plus the two turns at the tightest radius, over the
//! start airspeed, least first, ties by name.
//!
//! # Use
//! ```
//! # fn main() -> Result<(), shipland_planner::PlanError> {
//! let text = include_str!("../../../models/planning/formation_3uav_problem.ron");
//! let mut problem = shipland_planner::Problem::from_ron_str(text, concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/planning/formation_3uav_problem.ron"))?;
//! problem.uavs.truncate(1); // one UAV, for a quick example
//! let plan = shipland_planner::solve(&problem)?;
//! assert!(plan.feasible, "{:?}", plan.violations);
//! let json = plan.to_json()?;
//! # assert!(json.contains("arrival_time_s"));
//! # Ok(())
//! # }
//! ```
//!
//! Calls: build or load a [`Problem`], [`solve`] it, read the [`Plan`]: per UAV its
//! nodes (time, position, velocity, γ, μ, φ, n_z, thrust…) and the coefficients to
//! re-evaluate its reference functions anywhere; the cost, the penalty, every
//! violated constraint with its excess, and the solver's statistics. Solving is
//! a pure function of the problem: the same problem gives the same plan, bit for
//! bit, on every run and machine (all transcendental functions go through
//! `shipland_framework::math`).

#![forbid(unsafe_code)]
#![warn(missing_docs)]
pub mod component;
pub mod constraints;
pub mod dynamics;
pub mod error;
pub mod plan;
mod planner;
pub mod polynomial;
pub mod problem;
pub mod quality;
pub mod search;
pub mod separation;

pub use error::PlanError;
pub use plan::{Constraint, Node, Plan, UavPlan, Violation};
pub use problem::{Arrival, Cost, Direction, LandingOrder, Problem, Schedule, Solver, SpeedLaw, UavStart, Vehicle};
pub use search::Method;

/// Plans every UAV of `problem`: the near-optimal, deconflicted, scheduled paths.
///
/// Refuses (with [`PlanError`]) only a problem it cannot work with; a problem whose
/// constraints cannot be met gives a plan with `feasible == false` and its
/// violations listed.
pub fn solve(problem: &Problem) -> Result<Plan, PlanError> {
    Ok(planner::Planner::new(problem)?.solve())
}

/// Registers this crate's kind: `formation_planner`.
pub fn register(registry: &mut shipland_framework::registry::Registry) {
    registry.register::<component::FormationPlanner>();
}

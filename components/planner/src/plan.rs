//! The plan as data: what [`crate::solve`] returns, serialisable as JSON.
//!
//! A plan is never "good" by default: [`Plan::feasible`] is true only when no
//! constraint is violated at the nodes, the schedule's slots and the separation
//! samples (each against the limit itself, not the search's margin), and
//! [`Plan::violations`] lists each violated constraint with its worst excess,
//! where and when.

use crate::error::PlanError;
use crate::problem::Cost;
use crate::search::Method;
use serde::{Deserialize, Serialize};

/// One node of a UAV's plan.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct Node {
    /// Virtual arc τ, m.
    pub tau_m: f64,
    /// Time since the start, s.
    pub time_s: f64,
    /// Position in {U}, m.
    pub position_m: [f64; 3],
    /// Ground velocity in {U}, m/s.
    pub velocity_mps: [f64; 3],
    /// Airspeed V, m/s.
    pub airspeed_mps: f64,
    /// Rate of the airspeed V̇, m/s².
    pub airspeed_rate_mps2: f64,
    /// Air-relative flight-path angle γ, rad.
    pub gamma_rad: f64,
    /// Air-relative heading μ, rad, counter-clockwise from East.
    pub mu_rad: f64,
    /// Bank φ, rad, positive right wing down.
    pub phi_rad: f64,
    /// Normal load factor n_z.
    pub n_z: f64,
    /// Longitudinal load factor n_x = (T − D)/(m g).
    pub n_x: f64,
    /// Thrust T, N.
    pub thrust_n: f64,
    /// Throttle δT.
    pub delta_t: f64,
    /// Lift coefficient C_L.
    pub lift_coefficient: f64,
}

/// How the speed along the path was found, with what it takes to re-evaluate it.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub enum SpeedProfile {
    /// V(τ) = Σ a_k (max(1, k−2))! τ^k / k! (eq. 2), airspeed in m/s.
    Polynomial {
        /// The coefficients a_0..=a_n of eq. 2.
        coefficients: Vec<f64>,
    },
    /// The throttle history and the engine state it starts from.
    Throttle {
        /// Switching arc τT*, m.
        switch_tau_m: f64,
        /// Time at τT*, s.
        switch_time_s: f64,
        /// Throttle before the switch.
        on: f64,
        /// Throttle after the ramp.
        off: f64,
        /// Rate of the ramp from `on` to `off`, 1/s.
        ramp_rate_per_s: f64,
        /// Shaft speed fraction ν = n/n_max at t = 0 (level trim at the start).
        initial_shaft_fraction: f64,
    },
    /// A plateau ([`crate::problem::SpeedLaw::Plateau`]): from `v0_mps` up (or
    /// down) to `plateau_mps` over [0, `ramp_up_m`], held, then to `vf_mps` (with
    /// rate `rate_f` per m of τ) over the last `ramp_down_m` of τ; each ramp the
    /// quintic Hermite with V′ = V″ = 0 at the plateau (and V′(0) = 0, V″ = 0 at
    /// both ends). [`SpeedProfile::plateau_at`] evaluates it.
    Plateau {
        /// Airspeed at the start, m/s.
        v0_mps: f64,
        /// The plateau's airspeed, m/s.
        plateau_mps: f64,
        /// Airspeed at the arrival, m/s.
        vf_mps: f64,
        /// dV/dτ at the arrival, 1/s.
        rate_f: f64,
        /// Length of the first ramp in τ, m.
        ramp_up_m: f64,
        /// Length of the last ramp in τ, m.
        ramp_down_m: f64,
        /// End of the virtual arc τf, m.
        tau_f_m: f64,
    },
}

/// One UAV's plan.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct UavPlan {
    /// The UAV's name.
    pub name: String,
    /// Its place in the landing order, 0 first.
    pub landing_slot: usize,
    /// When it reaches the arrival point, s.
    pub arrival_time_s: f64,
    /// When the schedule wants it there, s.
    pub slot_time_s: f64,
    /// Time of flight, s (equal to the arrival time: every UAV starts at t = 0).
    pub time_of_flight_s: f64,
    /// Length of the path, m.
    pub path_length_m: f64,
    /// Fuel burnt, kg.
    pub fuel_kg: f64,
    /// The search parameters in their units: τf (m), initial curvature κ0 (1/m)
    /// (positive turning left), then τT* (m) (throttle law) or the speed
    /// polynomial's free coefficient (m/s), then the path's free coefficients ℵ
    /// (normalised, m) x…, y…, z….
    pub parameters: Vec<f64>,
    /// End of the virtual arc τf, m.
    pub tau_f_m: f64,
    /// The reference functions x(τ), y(τ), z(τ): coefficients a_0..=a_n of eq. 2.
    pub path_coefficients: [Vec<f64>; 3],
    /// The speed along the path.
    pub speed: SpeedProfile,
    /// After arriving, the UAV is taken to fly straight on along this unit vector
    /// at `follow_on_speed_mps` for `follow_on_m` (down the glideslope); 0 m for a
    /// coordinated arrival.
    pub follow_on_direction: [f64; 3],
    /// Ground speed of the follow-on, m/s.
    pub follow_on_speed_mps: f64,
    /// Length of the follow-on, m.
    pub follow_on_m: f64,
    /// Its holding orbits before the planned path, if it holds: their samples are
    /// the first `hold.samples` of `nodes`.
    #[serde(default)]
    pub hold: Option<HoldPlan>,
    /// The holding orbits' samples (if any), then the N nodes of the path, equally
    /// spaced in τ (τ counts from the path's start).
    pub nodes: Vec<Node>,
}

impl UavPlan {
    /// The path's N nodes (after the holding orbits).
    pub fn path_nodes(&self) -> &[Node] {
        &self.nodes[self.hold.map_or(0, |h| h.samples)..]
    }
}

impl SpeedProfile {
    /// (V, dV/dτ) of a [`SpeedProfile::Plateau`] at τ (None for the other laws).
    pub fn plateau_at(&self, tau: f64) -> Option<(f64, f64)> {
        let SpeedProfile::Plateau {
            v0_mps,
            plateau_mps,
            vf_mps,
            rate_f,
            ramp_up_m,
            ramp_down_m,
            tau_f_m,
        } = *self
        else {
            return None;
        };
        // Quintic Hermite on [0, l] from (a, 0, 0) to (b, b', 0).
        let ramp = |a: f64, b: f64, b1: f64, l: f64, u: f64| -> (f64, f64) {
            let s = (u / l).clamp(0.0, 1.0);
            let (s2, s3) = (s * s, s * s * s);
            let (s4, s5) = (s3 * s, s3 * s2);
            let h0 = 1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5;
            let h3 = 10.0 * s3 - 15.0 * s4 + 6.0 * s5;
            let h4 = -4.0 * s3 + 7.0 * s4 - 3.0 * s5;
            let d0 = (-30.0 * s2 + 60.0 * s3 - 30.0 * s4) / l;
            let d3 = -d0;
            let d4 = (-12.0 * s2 + 28.0 * s3 - 15.0 * s4) / l;
            (a * h0 + b * h3 + b1 * l * h4, a * d0 + b * d3 + b1 * l * d4)
        };
        let down_from = tau_f_m - ramp_down_m;
        Some(if tau < ramp_up_m {
            ramp(v0_mps, plateau_mps, 0.0, ramp_up_m, tau)
        } else if tau <= down_from {
            (plateau_mps, 0.0)
        } else {
            ramp(plateau_mps, vf_mps, rate_f, ramp_down_m, tau - down_from)
        })
    }
}

/// Holding orbits a UAV flies before its planned path
/// ([`crate::problem::Hold`]).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct HoldPlan {
    /// Whole orbits flown.
    pub orbits: usize,
    /// Bank, deg (positive: a right turn, as φ).
    pub bank_deg: f64,
    /// Airspeed, m/s.
    pub airspeed_mps: f64,
    /// One orbit, s.
    pub period_s: f64,
    /// When the path starts (the orbits end), s.
    pub exit_s: f64,
    /// Where, m.
    pub exit_m: [f64; 3],
    /// How many of the plan's nodes are the orbits' samples.
    pub samples: usize,
}

/// A constraint the plan can violate.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Constraint {
    /// n_z within [n_z_min, n_z_max].
    LoadFactor,
    /// |ṅ_z| ≤ n_z_rate_max.
    LoadFactorRate,
    /// |φ| ≤ φ_max.
    Bank,
    /// |φ̇| ≤ roll_rate_max.
    RollRate,
    /// δT within [δT_min, δT_max] (the thrust the path needs).
    Throttle,
    /// |δ̇T| ≤ δT_rate_max.
    ThrottleRate,
    /// V within [V_min, V_max].
    Airspeed,
    /// |V̇| ≤ acceleration_max.
    Acceleration,
    /// C_L ≤ C_Lmax (the wing's lift).
    LiftCoefficient,
    /// Height within [floor, ceiling].
    Altitude,
    /// Climb rate ż within [−sink_rate_max, climb_rate_max].
    ClimbRate,
    /// The wind leaves no forward ground speed along the path.
    GroundSpeed,
    /// |V(τf) − arrival airspeed| within tolerance (throttle law).
    FinalAirspeed,
    /// Arrival within tolerance of its slot.
    ArrivalSlot,
    /// Distance between two UAVs ≥ E.
    Separation,
}

/// Number of [`Constraint`] variants.
pub(crate) const CONSTRAINTS: usize = 15;

impl Constraint {
    /// Every constraint, in report order.
    pub const ALL: [Constraint; CONSTRAINTS] = [
        Constraint::LoadFactor,
        Constraint::LoadFactorRate,
        Constraint::Bank,
        Constraint::RollRate,
        Constraint::Throttle,
        Constraint::ThrottleRate,
        Constraint::Airspeed,
        Constraint::Acceleration,
        Constraint::LiftCoefficient,
        Constraint::Altitude,
        Constraint::ClimbRate,
        Constraint::GroundSpeed,
        Constraint::FinalAirspeed,
        Constraint::ArrivalSlot,
        Constraint::Separation,
    ];

    /// Unit of the constraint's value.
    pub fn unit(&self) -> &'static str {
        match self {
            Constraint::LoadFactor | Constraint::Throttle | Constraint::LiftCoefficient => "1",
            Constraint::LoadFactorRate | Constraint::ThrottleRate => "1/s",
            Constraint::Bank => "deg",
            Constraint::RollRate => "deg/s",
            Constraint::Airspeed | Constraint::ClimbRate | Constraint::GroundSpeed | Constraint::FinalAirspeed => "m/s",
            Constraint::Acceleration => "m/s²",
            Constraint::Altitude | Constraint::Separation => "m",
            Constraint::ArrivalSlot => "s",
        }
    }
}

/// One violated constraint: its worst excess over the whole plan.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Violation {
    /// Which constraint.
    pub constraint: Constraint,
    /// The UAV (or the two UAVs, "a & b") where it is worst.
    pub uav: String,
    /// When, s.
    pub time_s: f64,
    /// The value there, in `unit`.
    pub value: f64,
    /// The limit it passes, in `unit`.
    pub limit: f64,
    /// By how much, in `unit` (> 0).
    pub excess: f64,
    /// Unit of value, limit and excess.
    pub unit: String,
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:?} violated by {} at t = {:.1} s: {:.4} {} against the limit {:.4} {} (excess {:.4} {})",
            self.constraint,
            self.uav,
            self.time_s,
            self.value,
            self.unit,
            self.limit,
            self.unit,
            self.excess,
            self.unit
        )
    }
}

/// The least distance between two UAVs found on the planner's time grid.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct LeastSeparation {
    /// The two UAVs.
    pub uavs: [String; 2],
    /// When, s.
    pub time_s: f64,
    /// Their distance, m.
    pub distance_m: f64,
}

/// Statistics of one search phase.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct PhaseStats {
    /// What the phase searched: "uav1" (one UAV's 3 parameters, the others fixed)
    /// or "joint" (all 3M).
    pub phase: String,
    /// Number of parameters.
    pub parameters: usize,
    /// Iterations.
    pub iterations: usize,
    /// Function evaluations.
    pub evaluations: usize,
    /// Whether it stopped on its tolerance (not its budget).
    pub converged: bool,
    /// Whether its best point had G < ε.
    pub feasible: bool,
}

/// Statistics of the whole solve.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct SolverStats {
    /// The method.
    pub method: Method,
    /// Iterations over all phases.
    pub iterations: usize,
    /// Function evaluations over all phases.
    pub evaluations: usize,
    /// Each phase.
    pub phases: Vec<PhaseStats>,
}

/// The planner's answer.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Plan {
    /// True only when [`Plan::violations`] is empty.
    pub feasible: bool,
    /// The cost J.
    pub cost: f64,
    /// What J measures.
    pub cost_kind: Cost,
    /// The penalty G of the search (with its margins).
    pub penalty: f64,
    /// Every violated constraint, worst case each, in [`Constraint::ALL`] order.
    pub violations: Vec<Violation>,
    /// The landing order, by name.
    pub landing_order: Vec<String>,
    /// The least separation on the planner's grid (M > 1).
    pub least_separation: Option<LeastSeparation>,
    /// One plan per UAV, in the problem's order.
    pub uavs: Vec<UavPlan>,
    /// The search.
    pub solver: SolverStats,
}

impl Plan {
    /// The plan as pretty JSON.
    pub fn to_json(&self) -> Result<String, PlanError> {
        serde_json::to_string_pretty(self).map_err(|e| PlanError::Json(e.to_string()))
    }

    /// The plan of UAV `name`.
    pub fn uav(&self, name: &str) -> Option<&UavPlan> {
        self.uavs.iter().find(|u| u.name == name)
    }
}

/// A plan's position and ground velocity at `t` (the cubic Hermite interpolant of
/// the nodes' positions and velocities) and its airspeed (linear between nodes);
/// `None` outside the nodes' times. What the planner publishes and what
/// `shipland plan` measures separations on.
pub fn state_at(nodes: &[Node], t: f64) -> Option<([f64; 3], [f64; 3], f64)> {
    let (first, last) = (nodes.first()?, nodes.last()?);
    if t < first.time_s || t > last.time_s {
        return None;
    }
    let i = nodes.partition_point(|n| n.time_s <= t).clamp(1, nodes.len() - 1);
    let (a, b) = (&nodes[i - 1], &nodes[i]);
    let h = b.time_s - a.time_s;
    if h <= 0.0 {
        return Some((b.position_m, b.velocity_mps, b.airspeed_mps));
    }
    let s = (t - a.time_s) / h;
    let (s2, s3) = (s * s, s * s * s);
    let (h00, h10, h01, h11) = (
        2.0 * s3 - 3.0 * s2 + 1.0,
        s3 - 2.0 * s2 + s,
        -2.0 * s3 + 3.0 * s2,
        s3 - s2,
    );
    let (d00, d10, d01, d11) = (
        6.0 * s2 - 6.0 * s,
        3.0 * s2 - 4.0 * s + 1.0,
        -6.0 * s2 + 6.0 * s,
        3.0 * s2 - 2.0 * s,
    );
    let mut p = [0.0; 3];
    let mut v = [0.0; 3];
    for k in 0..3 {
        let (pa, pb, va, vb) = (a.position_m[k], b.position_m[k], a.velocity_mps[k], b.velocity_mps[k]);
        p[k] = h00 * pa + h10 * h * va + h01 * pb + h11 * h * vb;
        v[k] = (d00 * pa + d10 * h * va + d01 * pb + d11 * h * vb) / h;
    }
    Some((p, v, a.airspeed_mps + s * (b.airspeed_mps - a.airspeed_mps)))
}

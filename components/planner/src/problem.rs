//! The planning problem as data: a `serde` struct loadable from RON.
//!
//! Frames and signs are those of components/CONVENTIONS.md: {U} East-North-Up
//! (m), heading (course) counter-clockwise from East, γ positive climbing, φ
//! positive right wing down, wind the velocity of the air mass (where it blows to).
//!
//! A sample file is `models/planning/formation_3uav_problem.ron`. Calls:
//! [`Problem::from_ron_str`] or [`Problem::load`] (both validate), then
//! [`crate::solve`].

#![expect(
    clippy::neg_cmp_op_on_partial_ord,
    reason = "`!(x > 0.0)` is meant: a NaN parameter must fail every range check"
)]

use crate::error::PlanError;
use crate::search::Method;
use serde::{Deserialize, Serialize};
use shipland_framework::math;
use std::collections::BTreeMap;

/// The point-mass vehicle (eq. 1) and the limits the plan must respect.
///
/// Mass is held constant at `mass_kg` over the plan: the fuel burnt (≤ 0.5 g/s for
/// the Silver Fox) changes it by < 1 % over a 3 km leg.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Wing area S, m².
    pub wing_area_m2: f64,
    /// Zero-lift drag coefficient C_D0 of the polar C_D = C_D0 + k C_L².
    pub cd0: f64,
    /// Induced-drag factor k.
    pub k_induced: f64,
    /// Largest lift coefficient C_Lmax (a constraint: the wing cannot give more).
    pub cl_max: f64,
    /// Thrust at full throttle and full shaft speed, N (T = T_max ν², ν = n/n_max).
    pub thrust_max_n: f64,
    /// Engine lag t_δ, s: ν̇ = (δT − ν)/t_δ.
    pub t_delta_s: f64,
    /// Fuel flow at full power, kg/s (fuel flow = C_s ν³), for [`Cost::Fuel`].
    pub fuel_flow_max_kg_s: f64,
    /// Least normal load factor n_z.
    pub n_z_min: f64,
    /// Largest normal load factor n_z.
    pub n_z_max: f64,
    /// Largest |ṅ_z|, 1/s.
    pub n_z_rate_max_per_s: f64,
    /// Largest bank |φ|, deg.
    pub phi_max_deg: f64,
    /// Largest roll rate |φ̇|, deg/s.
    pub roll_rate_max_deg_s: f64,
    /// Least throttle δT.
    pub delta_t_min: f64,
    /// Largest throttle δT.
    pub delta_t_max: f64,
    /// Largest |δ̇T|, 1/s.
    pub delta_t_rate_max_per_s: f64,
    /// Least airspeed, m/s.
    pub airspeed_min_mps: f64,
    /// Largest airspeed, m/s.
    pub airspeed_max_mps: f64,
    /// Largest |V̇| (the rate of the airspeed), m/s².
    pub acceleration_max_mps2: f64,
    /// Largest climb rate ż, m/s.
    pub climb_rate_max_mps: f64,
    /// Largest sink rate −ż, m/s.
    pub sink_rate_max_mps: f64,
}

/// A direction of flight: course (heading of the ground track) and flight-path angle.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Direction {
    /// Course, deg, counter-clockwise from East.
    pub course_deg: f64,
    /// Flight-path angle, deg, positive climbing (a glideslope of 6° is −6).
    pub gamma_deg: f64,
}

impl Direction {
    /// The unit vector in {U}.
    pub fn unit(&self) -> [f64; 3] {
        let (sg, cg) = math::sin_cos(self.gamma_deg.to_radians());
        let (sc, cc) = math::sin_cos(self.course_deg.to_radians());
        [cg * cc, cg * sc, sg]
    }
}

/// Where and how one UAV starts.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct UavStart {
    /// Its name (unique): plans, violations and the landing order use it.
    pub name: String,
    /// Position at t = 0 in {U}, m.
    pub position_m: [f64; 3],
    /// Airspeed at t = 0, m/s.
    pub airspeed_mps: f64,
    /// Air-relative flight-path angle at t = 0, deg.
    #[serde(default)]
    pub gamma_deg: f64,
    /// Air-relative heading at t = 0, deg, counter-clockwise from East.
    pub mu_deg: f64,
}

/// Where the UAVs go.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub enum Arrival {
    /// The top of the glideslope, every UAV along its direction, one after another.
    Glideslope {
        /// The top p0 in {U}, m.
        top_m: [f64; 3],
        /// Direction T down the glideslope, toward the net.
        direction: Direction,
        /// Airspeed at the top (v_c), m/s.
        airspeed_mps: f64,
        /// Length d of the glideslope, m: after its arrival a UAV is taken to fly
        /// down it in a straight line at its arrival ground speed for this
        /// distance (into the net), and counts for separation until then.
        length_m: f64,
    },
    /// One point reached by every UAV from its own direction (the paper's fig. 2).
    Coordinated {
        /// The point in {U}, m.
        point_m: [f64; 3],
        /// Each UAV's direction of arrival, by name (every UAV needs one).
        directions: BTreeMap<String, Direction>,
        /// Airspeed at the point, m/s.
        airspeed_mps: f64,
        /// Separation is not asked of two UAVs both within this distance of the
        /// point (they meet there by design), m. A UAV that has arrived leaves the
        /// problem.
        exempt_radius_m: f64,
    },
}

/// How the landing order is set.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Default)]
pub enum LandingOrder {
    /// In this order, by name.
    Given(Vec<String>),
    /// By the estimated time to go, least first (ties by name): the straight-line
    /// distance to the arrival point plus the turns at the least radius
    /// R = V0² / (g tan φmax) from the start heading to the line of sight and from
    /// it to the arrival direction, R (|Δχ0| + |Δχf|), over the start airspeed.
    #[default]
    ByTimeToGo,
}

/// The arrival schedule.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Schedule {
    /// Interval Δ between consecutive arrivals in landing order, s (0: all at once).
    pub interval_s: f64,
    /// The landing order.
    #[serde(default)]
    pub order: LandingOrder,
    /// Arrival time of the first in order, s; free (chosen by the search) if absent.
    #[serde(default)]
    pub first_arrival_s: Option<f64>,
    /// How far an arrival may be from its slot before it counts as violated, s.
    #[serde(default = "default_slot_tolerance_s")]
    pub tolerance_s: f64,
    /// Holding orbits for a UAV whose slot is far later than it could arrive
    /// ([`Hold`]); none if absent (the plan's path then absorbs every wait).
    #[serde(default)]
    pub hold: Option<Hold>,
}

/// Holding orbits: a UAV whose slot is later than it could arrive flies whole
/// orbits at constant bank and airspeed where it starts (circles in the air mass,
/// so they drift with the wind of the problem's frame), turning away from the
/// others, then its planned path from where the orbits leave it, on its heading
/// at the start.
///
/// The number of orbits of UAV k (after the first in landing order) is the largest
/// n ≤ `max_orbits` with n·T_o + t_k(n) + `slack_s` ≤ its slot, where T_o = 2π V /
/// (g tan φ) is one orbit and t_k(n) its direct flight from where n orbits leave
/// it, estimated as the first UAV's planned flight scaled by the ratio of the two
/// legs' estimated times to go (straight line plus the turns at the tightest
/// radius). The plan's path then absorbs the rest of the wait. (Leaving after a
/// fraction of an orbit, on another heading, was tried: the path from there, its
/// initial curvature the orbit's, was then often infeasible.)
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Hold {
    /// Bank of the orbits, deg (below the vehicle's φmax).
    pub bank_deg: f64,
    /// Wait the plan's path keeps to absorb after the orbits, at least, s.
    pub slack_s: f64,
    /// Most orbits of one hold.
    pub max_orbits: usize,
}

fn default_slot_tolerance_s() -> f64 {
    0.2
}

/// How the speed along the path is found (section II of the paper).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
pub enum SpeedLaw {
    /// A reference polynomial V(τ) of the airspeed: V(0) = V0, V′(0) = 0, V(τf) =
    /// the arrival airspeed, V′(τf) = the least acceleration the throttle's floor
    /// allows on the arrival direction (0 unless it is steeper than the idle glide)
    /// (a cubic, n* = 3) plus one free coefficient
    /// (degree 4), the UAV's third search parameter. Thrust and throttle then follow
    /// by inverse dynamics (and the inverse of the engine lag).
    #[default]
    Polynomial,
    /// The throttle history: `on` until the switching arc τT* (the third search
    /// parameter), then a ramp at the throttle rate limit to `off`; the engine lag
    /// and the airspeed are integrated along τ (eqs. 3, 4). `None` means the
    /// vehicle's δT_max and δT_min. The final airspeed is not imposed: its
    /// discrepancy is a penalty term.
    Throttle {
        /// Throttle before the switch.
        #[serde(default)]
        on: Option<f64>,
        /// Throttle after the switch.
        #[serde(default)]
        off: Option<f64>,
    },
    /// A plateau: V(τ) climbs from V0 to a plateau speed V_p over the first part
    /// τ_a of the path, holds V_p, and goes to the arrival airspeed over the last
    /// part τ_d (each ramp a quintic with V′ and V″ zero at the plateau, V′(0) = 0
    /// and V′(τf) as for `Polynomial`), the shape of the minimum-time speed profile
    /// (to the speed limit at once, hold it, shed the energy at the end). Three
    /// search parameters per UAV: V_p within the vehicle's airspeeds, τ_a/τf and
    /// τ_d/τf. Thrust and throttle follow by inverse dynamics, as for `Polynomial`.
    Plateau,
}

/// The cost J to minimize (summed over the UAVs).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Cost {
    /// Time of flight, s.
    #[default]
    TimeOfFlight,
    /// Length of the path flown, m.
    PathLength,
    /// Fuel burnt, kg (C_s ν³ integrated over time).
    Fuel,
}

/// Search settings.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Solver {
    /// Nelder–Mead or Hooke–Jeeves.
    #[serde(default)]
    pub method: Method,
    /// Budget of evaluations of each UAV's own 3-parameter search.
    #[serde(default = "default_per_uav_evaluations")]
    pub max_evaluations_per_uav: usize,
    /// Budget of evaluations of the joint 3M-parameter search (M > 1).
    #[serde(default = "default_joint_evaluations")]
    pub max_evaluations: usize,
    /// Feasibility threshold ε on the penalty G.
    #[serde(default = "default_epsilon")]
    pub epsilon: f64,
    /// Stop when the simplex or pattern step (scaled parameters) is below this.
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// Nelder–Mead restarts from the best vertex after convergence (1 by default:
    /// on the sample's turn-back case none leaves a 16 % longer time of flight than
    /// one, for half the evaluations).
    #[serde(default = "default_restarts")]
    pub restarts: usize,
}

fn default_per_uav_evaluations() -> usize {
    800
}
fn default_joint_evaluations() -> usize {
    1_000
}
fn default_epsilon() -> f64 {
    1e-6
}
fn default_restarts() -> usize {
    1
}
fn default_tolerance() -> f64 {
    1e-3
}

impl Default for Solver {
    fn default() -> Self {
        Self {
            method: Method::default(),
            max_evaluations_per_uav: default_per_uav_evaluations(),
            max_evaluations: default_joint_evaluations(),
            epsilon: default_epsilon(),
            tolerance: default_tolerance(),
            restarts: default_restarts(),
        }
    }
}

/// A planning problem: M UAVs from their starts to the arrival, deconflicted and
/// scheduled.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Problem {
    /// The vehicle (all UAVs alike) and its limits.
    pub vehicle: Vehicle,
    /// Constant wind in {U}, m/s (where the air blows to).
    #[serde(default)]
    pub wind_mps: [f64; 3],
    /// The UAVs.
    pub uavs: Vec<UavStart>,
    /// Where they go.
    pub arrival: Arrival,
    /// When they arrive.
    pub schedule: Schedule,
    /// Least distance E between any two UAVs at any instant, m.
    pub separation_m: f64,
    /// How much farther apart than E the search keeps every pair, m: room for the
    /// errors of flying the plan (wind, turbulence, the path follower's lag), which
    /// bring two UAVs closer than planned. The plan is judged and reported against
    /// E itself, as the margin of the other limits.
    #[serde(default)]
    pub separation_allowance_m: f64,
    /// Least height (the floor above the sea), m.
    pub altitude_floor_m: f64,
    /// Largest height, m.
    pub altitude_ceiling_m: f64,
    /// How the speed is found.
    #[serde(default)]
    pub speed_law: SpeedLaw,
    /// What is minimized.
    #[serde(default)]
    pub cost: Cost,
    /// The search.
    #[serde(default)]
    pub solver: Solver,
    /// Nodes N of the inverse dynamics, equally spaced in τ (≥ 5). The constraints
    /// are checked at the nodes and at the midpoints between them.
    #[serde(default = "default_nodes")]
    pub nodes: usize,
    /// Free coefficients ℵ per coordinate beyond the quintic (degree 5 + this), each
    /// one more search parameter per coordinate and UAV.
    #[serde(default)]
    pub free_coefficients: usize,
    /// Free coefficients of the speed polynomial V(τ) beyond its cubic (degree 3 +
    /// this; the polynomial law only), each one search parameter per UAV. The
    /// default 1 is the paper's quartic.
    #[serde(default = "default_speed_free_coefficients")]
    pub speed_free_coefficients: usize,
    /// The search keeps this fraction of each limit's span inside the limit at the
    /// nodes (the limits themselves are what the plan reports against), so that the
    /// path between nodes stays within them.
    #[serde(default = "default_margin")]
    pub margin: f64,
    /// Step of the time grid on which separation is penalised, s.
    #[serde(default = "default_separation_step_s")]
    pub separation_step_s: f64,
    /// Largest |V(τf) − arrival airspeed| not penalised (throttle law), m/s.
    #[serde(default = "default_final_airspeed_tolerance_mps")]
    pub final_airspeed_tolerance_mps: f64,
}

fn default_speed_free_coefficients() -> usize {
    1
}

fn default_nodes() -> usize {
    30
}
fn default_margin() -> f64 {
    0.03
}
fn default_separation_step_s() -> f64 {
    0.5
}
fn default_final_airspeed_tolerance_mps() -> f64 {
    0.5
}

/// `vehicle: Definition(file: …, …)` in a problem file: the vehicle's one
/// definition file (`models/vehicles/`, read by every consumer: the airframe, its
/// engine, its autopilot and the planner), and the two limits on the trajectory
/// that are the planner's own.
#[derive(Deserialize, Clone, Debug, PartialEq)]
#[serde(rename = "Definition", deny_unknown_fields)]
pub struct VehicleDefinition {
    /// The vehicle file, relative to the problem file.
    pub file: String,
    /// Largest |V̇|, m/s².
    pub acceleration_max_mps2: f64,
    /// Largest sink rate −ż, m/s.
    pub sink_rate_max_mps: f64,
}

impl VehicleDefinition {
    /// The planner's vehicle from the sections of vehicle file `text`: the
    /// airframe's mass and polar, the engine's thrust, lag and fuel flow, the
    /// autopilot's limits.
    pub fn vehicle(&self, text: &str) -> Result<Vehicle, String> {
        let v = shipland_aircraft::vehicle::Vehicle::parse(text)?;
        let (a, e, ap) = (&v.airframe, &v.engine, &v.autopilot);
        Ok(Vehicle {
            mass_kg: a.mass_kg,
            wing_area_m2: a.wing_area_m2,
            cd0: a.cd0,
            k_induced: a.k_induced,
            cl_max: a.cl_max,
            thrust_max_n: e.thrust_max_n,
            t_delta_s: e.t_delta_s,
            fuel_flow_max_kg_s: e.fuel_flow_max_kg_s,
            n_z_min: ap.n_z_min,
            n_z_max: ap.n_z_max,
            n_z_rate_max_per_s: ap.n_z_rate_max_per_s,
            phi_max_deg: ap.phi_max_deg,
            roll_rate_max_deg_s: ap.roll_rate_max_deg_s,
            delta_t_min: ap.delta_t_min,
            delta_t_max: ap.delta_t_max,
            delta_t_rate_max_per_s: ap.delta_t_rate_max_per_s,
            airspeed_min_mps: ap.airspeed_min_mps,
            airspeed_max_mps: ap.airspeed_max_mps,
            acceleration_max_mps2: self.acceleration_max_mps2,
            climb_rate_max_mps: ap.climb_rate_max_mps,
            sink_rate_max_mps: self.sink_rate_max_mps,
        })
    }
}

/// Replaces a `vehicle: Definition(file: …)` of problem text by the vehicle it
/// names, inline, keeping the text's line count (messages keep their lines).
/// `read` reads a path relative to the problem file.
pub fn resolve_vehicle(
    text: &str,
    file: &str,
    read: &mut dyn FnMut(&str) -> Result<String, String>,
) -> Result<String, PlanError> {
    // Found without parsing the rest (a syntax error later in the file is then
    // reported at its own place).
    let Some(entry) = shipland_framework::graph::params::find_entry(text, "vehicle") else {
        return Ok(text.to_string());
    };
    if !entry.value.trim_start().starts_with("Definition") {
        return Ok(text.to_string());
    }
    let (line, column) = {
        let before = &text[..entry.value_start];
        (
            before.matches('\n').count() + 1,
            before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1,
        )
    };
    let syntax = |message: String| PlanError::Syntax {
        file: file.to_string(),
        line,
        column,
        message,
    };
    let def: VehicleDefinition = shipland_framework::graph::file::ron_options()
        .from_str(entry.value)
        .map_err(|e| syntax(format!("vehicle: {}", e.code)))?;
    let vehicle_text =
        read(&def.file).map_err(|e| syntax(format!("vehicle: Definition(file: {:?}): {e}", def.file)))?;
    let vehicle = def
        .vehicle(&vehicle_text)
        .map_err(|e| syntax(format!("vehicle: Definition(file: {:?}): {e}", def.file)))?;
    let inline = ron::ser::to_string(&vehicle).map_err(|e| syntax(format!("vehicle: {e}")))?;
    let end = entry.value_start + entry.value.len();
    let lines = entry.value.matches('\n').count();
    Ok(format!(
        "{}{inline}{}{}",
        &text[..entry.value_start],
        "\n".repeat(lines),
        &text[end..]
    ))
}

impl Problem {
    /// Parses and validates a problem; `file` names the source in messages. A
    /// `vehicle: Definition(file: …)` is read from the folder of `file` (use
    /// [`Problem::from_ron_str_with`] to read it otherwise).
    pub fn from_ron_str(text: &str, file: &str) -> Result<Self, PlanError> {
        let dir = std::path::Path::new(file)
            .parent()
            .map(std::path::Path::to_path_buf)
            .unwrap_or_default();
        Self::from_ron_str_with(text, file, &mut |rel| {
            std::fs::read_to_string(dir.join(rel)).map_err(|e| format!("{}: {e}", dir.join(rel).display()))
        })
    }

    /// As [`Problem::from_ron_str`], reading a vehicle definition file with `read`
    /// (a path relative to the problem file).
    pub fn from_ron_str_with(
        text: &str,
        file: &str,
        read: &mut dyn FnMut(&str) -> Result<String, String>,
    ) -> Result<Self, PlanError> {
        let text = resolve_vehicle(text, file, read)?;
        let p: Problem = shipland_framework::graph::file::ron_options()
            .from_str(&text)
            .map_err(|e| PlanError::Syntax {
                file: file.to_string(),
                line: e.span.start.line,
                column: e.span.start.col,
                message: e.code.to_string(),
            })?;
        p.validate()?;
        Ok(p)
    }

    /// Reads, parses and validates a problem file.
    pub fn load(path: &std::path::Path) -> Result<Self, PlanError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| PlanError::Io {
            file: file.clone(),
            message: e.to_string(),
        })?;
        Self::from_ron_str(&text, &file)
    }

    /// The arrival airspeed.
    pub fn arrival_airspeed_mps(&self) -> f64 {
        match &self.arrival {
            Arrival::Glideslope { airspeed_mps, .. } | Arrival::Coordinated { airspeed_mps, .. } => *airspeed_mps,
        }
    }

    /// The arrival point.
    pub fn arrival_point_m(&self) -> [f64; 3] {
        match &self.arrival {
            Arrival::Glideslope { top_m, .. } => *top_m,
            Arrival::Coordinated { point_m, .. } => *point_m,
        }
    }

    /// The arrival direction of UAV `name` (unit vector), if it has one.
    pub fn arrival_direction(&self, name: &str) -> Option<[f64; 3]> {
        match &self.arrival {
            Arrival::Glideslope { direction, .. } => Some(direction.unit()),
            Arrival::Coordinated { directions, .. } => directions.get(name).map(Direction::unit),
        }
    }

    /// Checks ranges and consistency; the message names the parameter.
    pub fn validate(&self) -> Result<(), PlanError> {
        let bad = |field: &str, message: String| {
            Err(PlanError::Invalid {
                field: field.to_string(),
                message,
            })
        };
        let v = &self.vehicle;
        for (field, value) in [
            ("vehicle.mass_kg", v.mass_kg),
            ("vehicle.wing_area_m2", v.wing_area_m2),
            ("vehicle.cl_max", v.cl_max),
            ("vehicle.thrust_max_n", v.thrust_max_n),
            ("vehicle.t_delta_s", v.t_delta_s),
            ("vehicle.n_z_rate_max_per_s", v.n_z_rate_max_per_s),
            ("vehicle.phi_max_deg", v.phi_max_deg),
            ("vehicle.roll_rate_max_deg_s", v.roll_rate_max_deg_s),
            ("vehicle.delta_t_rate_max_per_s", v.delta_t_rate_max_per_s),
            ("vehicle.airspeed_min_mps", v.airspeed_min_mps),
            ("vehicle.acceleration_max_mps2", v.acceleration_max_mps2),
            ("vehicle.climb_rate_max_mps", v.climb_rate_max_mps),
            ("vehicle.sink_rate_max_mps", v.sink_rate_max_mps),
        ] {
            if !(value > 0.0 && value.is_finite()) {
                return bad(field, format!("{value} must be positive"));
            }
        }
        for (field, value) in [("vehicle.cd0", v.cd0), ("vehicle.k_induced", v.k_induced)] {
            if !(value >= 0.0 && value.is_finite()) {
                return bad(field, format!("{value} must be ≥ 0"));
            }
        }
        if v.phi_max_deg >= 90.0 {
            return bad("vehicle.phi_max_deg", format!("{} must be below 90", v.phi_max_deg));
        }
        for (lo_name, lo, hi_name, hi) in [
            ("vehicle.n_z_min", v.n_z_min, "vehicle.n_z_max", v.n_z_max),
            (
                "vehicle.delta_t_min",
                v.delta_t_min,
                "vehicle.delta_t_max",
                v.delta_t_max,
            ),
            (
                "vehicle.airspeed_min_mps",
                v.airspeed_min_mps,
                "vehicle.airspeed_max_mps",
                v.airspeed_max_mps,
            ),
            (
                "altitude_floor_m",
                self.altitude_floor_m,
                "altitude_ceiling_m",
                self.altitude_ceiling_m,
            ),
        ] {
            if !(lo < hi) {
                return bad(lo_name, format!("{lo} must be below {hi_name} ({hi})"));
            }
        }
        if self.uavs.is_empty() {
            return bad("uavs", "no UAV to plan for; give at least one".to_string());
        }
        let mut names = std::collections::BTreeSet::new();
        for (i, u) in self.uavs.iter().enumerate() {
            if !names.insert(u.name.as_str()) {
                return bad(
                    &format!("uavs[{i}].name"),
                    format!("\"{}\" is used twice; names must be unique", u.name),
                );
            }
            if !(u.airspeed_mps >= v.airspeed_min_mps && u.airspeed_mps <= v.airspeed_max_mps) {
                return bad(
                    &format!("uavs[{i}].airspeed_mps"),
                    format!(
                        "{} is outside the vehicle's [{}, {}] m/s",
                        u.airspeed_mps, v.airspeed_min_mps, v.airspeed_max_mps
                    ),
                );
            }
            if u.gamma_deg.abs() >= 80.0 {
                return bad(
                    &format!("uavs[{i}].gamma_deg"),
                    format!("{} must be within ±80", u.gamma_deg),
                );
            }
        }
        let wind = math::sqrt(self.wind_mps.iter().map(|w| w * w).sum());
        if wind >= v.airspeed_min_mps {
            return bad(
                "wind_mps",
                format!(
                    "{wind:.2} m/s is not below the least airspeed ({} m/s)",
                    v.airspeed_min_mps
                ),
            );
        }
        let va = self.arrival_airspeed_mps();
        if !(va >= v.airspeed_min_mps && va <= v.airspeed_max_mps) {
            return bad(
                "arrival.airspeed_mps",
                format!(
                    "{va} is outside the vehicle's [{}, {}] m/s",
                    v.airspeed_min_mps, v.airspeed_max_mps
                ),
            );
        }
        match &self.arrival {
            Arrival::Glideslope { length_m, .. } => {
                if !(*length_m >= 0.0) {
                    return bad("arrival.length_m", format!("{length_m} must be ≥ 0"));
                }
            }
            Arrival::Coordinated {
                directions,
                exempt_radius_m,
                ..
            } => {
                for u in &self.uavs {
                    if !directions.contains_key(&u.name) {
                        return bad(
                            "arrival.directions",
                            format!("UAV \"{}\" has no direction of arrival; add one", u.name),
                        );
                    }
                }
                if let Some(extra) = directions.keys().find(|k| !names.contains(k.as_str())) {
                    return bad("arrival.directions", format!("\"{extra}\" is not one of the UAVs"));
                }
                if !(*exempt_radius_m >= 0.0) {
                    return bad("arrival.exempt_radius_m", format!("{exempt_radius_m} must be ≥ 0"));
                }
            }
        }
        if let Some(h) = &self.schedule.hold {
            if !(h.bank_deg > 0.0 && h.bank_deg < v.phi_max_deg) {
                return bad(
                    "schedule.hold.bank_deg",
                    format!(
                        "{} must be within (0, {}) (the vehicle's φmax)",
                        h.bank_deg, v.phi_max_deg
                    ),
                );
            }
            if !(h.slack_s >= 0.0 && h.slack_s.is_finite()) {
                return bad("schedule.hold.slack_s", format!("{} must be ≥ 0", h.slack_s));
            }
            if h.max_orbits > 20 {
                return bad(
                    "schedule.hold.max_orbits",
                    format!("{} must be at most 20", h.max_orbits),
                );
            }
        }
        if !(self.schedule.interval_s >= 0.0 && self.schedule.interval_s.is_finite()) {
            return bad(
                "schedule.interval_s",
                format!("{} must be ≥ 0", self.schedule.interval_s),
            );
        }
        if !(self.schedule.tolerance_s > 0.0) {
            return bad(
                "schedule.tolerance_s",
                format!("{} must be positive", self.schedule.tolerance_s),
            );
        }
        if let LandingOrder::Given(order) = &self.schedule.order {
            let given: std::collections::BTreeSet<&str> = order.iter().map(String::as_str).collect();
            if given != names || order.len() != names.len() {
                return bad(
                    "schedule.order",
                    format!("{order:?} must name every UAV exactly once ({names:?})"),
                );
            }
        }
        if let SpeedLaw::Throttle { on, off } = self.speed_law {
            for (field, t) in [("speed_law.on", on), ("speed_law.off", off)] {
                if let Some(t) = t
                    && !(t >= v.delta_t_min && t <= v.delta_t_max)
                {
                    return bad(
                        field,
                        format!(
                            "{t} is outside the vehicle's throttle [{}, {}]",
                            v.delta_t_min, v.delta_t_max
                        ),
                    );
                }
            }
        }
        if !(self.separation_m >= 0.0) {
            return bad("separation_m", format!("{} must be ≥ 0", self.separation_m));
        }
        if !(self.separation_allowance_m >= 0.0 && self.separation_allowance_m.is_finite()) {
            return bad(
                "separation_allowance_m",
                format!("{} must be finite and ≥ 0", self.separation_allowance_m),
            );
        }
        if !(5..=2_000).contains(&self.nodes) {
            return bad("nodes", format!("{} must be within [5, 2000]", self.nodes));
        }
        if !(1..=crate::polynomial::MAX_DEGREE - 3).contains(&self.speed_free_coefficients) {
            return bad(
                "speed_free_coefficients",
                format!(
                    "{} must be within [1, {}] (the speed polynomial's degree is 3 + this, at most {})",
                    self.speed_free_coefficients,
                    crate::polynomial::MAX_DEGREE - 3,
                    crate::polynomial::MAX_DEGREE
                ),
            );
        }
        if self.free_coefficients > crate::polynomial::MAX_DEGREE - 5 {
            return bad(
                "free_coefficients",
                format!(
                    "{} exceeds {}",
                    self.free_coefficients,
                    crate::polynomial::MAX_DEGREE - 5
                ),
            );
        }
        if !(0.0..0.25).contains(&self.margin) {
            return bad("margin", format!("{} must be within [0, 0.25)", self.margin));
        }
        if !(self.separation_step_s > 0.0) {
            return bad(
                "separation_step_s",
                format!("{} must be positive", self.separation_step_s),
            );
        }
        if !(self.final_airspeed_tolerance_mps > 0.0) {
            return bad(
                "final_airspeed_tolerance_mps",
                format!("{} must be positive", self.final_airspeed_tolerance_mps),
            );
        }
        let s = &self.solver;
        if s.max_evaluations_per_uav < 10 || !(s.epsilon > 0.0) || !(s.tolerance > 0.0) {
            return bad(
                "solver",
                "max_evaluations_per_uav must be ≥ 10, epsilon and tolerance positive".to_string(),
            );
        }
        Ok(())
    }
}

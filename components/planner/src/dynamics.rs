//! Inverse dynamics of one UAV's candidate path on N nodes (section II of the
//! paper), and the speed along it both ways the paper gives.
//!
//! **Path.** x(τ), y(τ), z(τ) are quintics (eq. 2, plus any free coefficients ℵ)
//! with, at τ = 0, the start position, x′ = t̂0 (the unit ground-track direction
//! of the start: air velocity + wind) and x″ = κ0 n̂0 (n̂0 = ẑ × t̂0 normalised, the
//! horizontal left normal; κ0 > 0 starts a left turn); at τf, the arrival point,
//! x′ = t̂f (the arrival direction) and x″ = 0 (arriving straight). With |x′| = 1
//! at both ends τ is close to the arc length, and τf to the path's length.
//!
//! **Speed.** The airspeed V(τ) is either a reference polynomial
//! ([`SpeedLaw::Polynomial`]: V(0) = V0, V′(0) = 0, V(τf) = Vf, V′(τf) = the
//! least the throttle floor allows (0 unless the arrival is steeper than the idle
//! glide, see `Model::arrival_rate`), one free coefficient), or integrated from the throttle history
//! ([`SpeedLaw::Throttle`]): with λ = dτ/dt,
//!
//! ```text
//! V′(τ) = g (n_x − sin γ) / λ,   ν′(τ) = (δT − ν) / (t_δ λ),   t′(τ) = 1/λ     (eqs. 3, 4)
//! ```
//!
//! T = T_max ν², D from the polar at the lift the path needs. Heun's rule for V and
//! t, the exact exponential of the engine lag with the throttle held per sub-step
//! (and the exact mean of T over it), one sub-step per half node interval, and steps
//! of ≤ 0.05 s from the switching arc τT* through the throttle's ramp.
//!
//! **Ground speed in wind.** The path is in {U}; the aircraft flies relative to
//! the air. With the constant wind W and the path direction t̂, the ground speed
//! V_g that gives airspeed V solves |V_g t̂ − W| = V:
//! V_g = t̂·W + √(V² − |W|² + (t̂·W)²). Then λ = V_g/|x′|, the ground velocity is
//! λ x′, and, W being constant, the inertial acceleration a = λ λ′ x′ + λ² x″ is
//! also the rate of the air velocity v_a = λ x′ − W.
//!
//! **Inverse dynamics** at each node, from v_a and a (conventions of
//! components/CONVENTIONS.md: μ counter-clockwise from East, φ > 0 right wing down):
//!
//! ```text
//! V = |v_a|,  γ = atan2(v_az, √(v_ax² + v_ay²)),  μ = atan2(v_ay, v_ax)
//! V̇ = a·ê_V,  γ̇ = a·ê_γ / V,  μ̇ = a·ê_μ / (V cos γ)
//! n_z cos φ = V γ̇ / g + cos γ,   n_z sin φ = −V μ̇ cos γ / g
//! n_x = V̇ / g + sin γ,   T = m g n_x + D,   C_L = n_z m g / (q S)
//! ```
//!
//! with ê_V, ê_γ = (−sin γ cos μ, −sin γ sin μ, cos γ), ê_μ = (−sin μ, cos μ, 0) the
//! wind-axis unit vectors. For the polynomial law the throttle follows from the
//! thrust by inverting the engine: ν = √(T/T_max) (signed, so that a negative thrust
//! shows as δT < 0), δT = ν + t_δ ν̇.
//!
//! **Samples.** Everything is evaluated at the N nodes and at the N − 1 midpoints
//! between them; the constraints are checked at all 2N − 1 (a peak between two
//! nodes is then seen), the plan lists the nodes.
//!
//! **Time.** t(τ) = ∫ |x′| / V_g dτ: Simpson's rule per sample interval for the
//! polynomial law (the paper's Δt_j = ‖x_{j+1} − x_j‖ / V_j is first order), the
//! integration itself for the throttle law.

use crate::plan::{Node, SpeedProfile};
use crate::polynomial::{ReferenceBasis, ReferenceFunction};
use crate::problem::{Problem, SpeedLaw, Vehicle};
use shipland_aircraft::aero::{G, isa_density};
use shipland_framework::math;

type V3 = [f64; 3];

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn norm(a: V3) -> f64 {
    math::sqrt(dot(a, a))
}
fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Bounds of the scaled search parameters (clamped; the excess is penalised).
const TAU_F_RANGE: (f64, f64) = (0.1, 12.0);
/// The plateau law's ramps, as shares of τf (each, and their sum).
const PLATEAU_RAMP_RANGE: (f64, f64) = (0.01, 0.98);

const KAPPA_RANGE: f64 = 3.0;
const SPEED_FREE_RANGE: f64 = 3.0;
const PATH_FREE_RANGE: f64 = 3.0;
/// b4 of V(s) per unit of the scaled parameter: 16 × 10 m/s, so that one unit moves
/// V at mid-path by 10 m/s (the homogeneous part s²(1 − s)² is 1/16 there).
const SPEED_FREE_SCALE_MPS: f64 = 160.0;
/// Largest sub-step through the throttle's switch and ramp, s.
const RAMP_SUBSTEP_S: f64 = 0.05;

/// One UAV's fixed data: its start and its arrival.
#[derive(Clone, Debug)]
pub(crate) struct Leg {
    pub name: String,
    pub start: V3,
    /// Unit ground-track direction at the start.
    pub tangent0: V3,
    /// Horizontal left normal of `tangent0`.
    pub left0: V3,
    pub airspeed0: f64,
    /// Shaft-speed fraction of the level trim at the start.
    pub nu0: f64,
    pub end: V3,
    pub tangent_f: V3,
    pub airspeed_f: f64,
    /// dV/dτ at the arrival (the speed polynomial's end condition).
    pub airspeed_rate_f: f64,
    /// Straight-line distance, m (≥ 1): the scale of τf.
    pub distance: f64,
    /// Tightest turn at the start, g tan φmax / V0², 1/m: the scale of κ0.
    pub kappa_ref: f64,
    pub follow_on_m: f64,
    /// When the path starts, s (after holding orbits; 0 without).
    pub t0_s: f64,
    /// The initial curvature, when fixed (leaving holding orbits: theirs); else
    /// the search's second parameter.
    pub kappa0: Option<f64>,
}

/// The vehicle's numbers and the settings every leg shares.
#[derive(Clone, Debug)]
pub(crate) struct Model {
    pub v: Vehicle,
    pub wind: V3,
    pub law: Law,
    pub nodes: usize,
    pub free: usize,
    /// Search parameters of the speed: V(τ)'s free coefficients (polynomial law), or
    /// τT* (throttle law): 1.
    pub speed_params: usize,
    atmosphere: Atmosphere,
    path_basis: ReferenceBasis,
    speed_basis: ReferenceBasis,
}

/// The speed law with its defaults resolved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Law {
    Polynomial,
    Plateau,
    Throttle { on: f64, off: f64 },
}

/// What flying one candidate gives.
#[derive(Clone, Debug)]
pub(crate) struct Flown {
    /// The 2N − 1 samples: the N nodes (even indices) and the midpoints between them
    /// (odd), where the constraints are checked too.
    pub samples: Vec<Node>,
    pub path: [ReferenceFunction; 3],
    pub speed: SpeedProfile,
    /// Physical parameters (τf, κ0, third, free…).
    pub parameters: Vec<f64>,
    /// Σ (scaled parameter beyond its range)².
    pub domain_excess: f64,
    /// Worst shortfall of the ground-speed discriminant (the wind's), m/s (0 if none).
    pub ground_speed_excess: f64,
    pub length_m: f64,
    pub fuel_kg: f64,
}

impl Flown {
    /// The N nodes.
    pub fn nodes(&self) -> impl Iterator<Item = &Node> {
        self.samples.iter().step_by(2)
    }

    /// Arrival time, s.
    pub fn arrival_s(&self) -> f64 {
        self.samples.last().map_or(0.0, |n| n.time_s)
    }
}

/// Kinematics at one τ.
struct Kin {
    lambda: f64,
    ground_velocity: V3,
    accel: V3,
    /// Shortfall of the ground-speed discriminant, m/s.
    trouble: f64,
}

/// The rate of the airspeed, per unit of τ or per second.
#[derive(Clone, Copy)]
enum Rate {
    PerTau(f64),
    PerTime(f64),
}

/// Forces and angles from the air velocity and the acceleration.
#[derive(Clone, Copy)]
struct Inverse {
    airspeed: f64,
    gamma: f64,
    mu: f64,
    vdot: f64,
    phi: f64,
    n_z: f64,
    n_x: f64,
    cl: f64,
    drag: f64,
}

impl Model {
    pub fn new(p: &Problem) -> Result<Self, crate::PlanError> {
        let law = match p.speed_law {
            SpeedLaw::Polynomial => Law::Polynomial,
            SpeedLaw::Plateau => Law::Plateau,
            SpeedLaw::Throttle { on, off } => Law::Throttle {
                on: on.unwrap_or(p.vehicle.delta_t_max),
                off: off.unwrap_or(p.vehicle.delta_t_min),
            },
        };
        Ok(Self {
            v: p.vehicle.clone(),
            wind: p.wind_mps,
            law,
            nodes: p.nodes,
            free: p.free_coefficients,
            speed_params: match law {
                Law::Polynomial => p.speed_free_coefficients,
                Law::Plateau => 3,
                Law::Throttle { .. } => 1,
            },
            atmosphere: Atmosphere::new(0.5 * (p.altitude_floor_m + p.altitude_ceiling_m)),
            path_basis: ReferenceBasis::new(2, 2, p.free_coefficients)?,
            speed_basis: ReferenceBasis::new(1, 1, p.speed_free_coefficients)?,
        })
    }

    /// `x` clamped to the search box (what [`Model::fly`] flies).
    pub fn clamp_scaled(&self, x: &[f64]) -> Vec<f64> {
        let third = match self.law {
            Law::Throttle { .. } | Law::Plateau => (0.0, 1.0),
            Law::Polynomial => (-SPEED_FREE_RANGE, SPEED_FREE_RANGE),
        };
        x.iter()
            .enumerate()
            .map(|(k, &v)| match k {
                0 => v.clamp(TAU_F_RANGE.0, TAU_F_RANGE.1),
                1 => v.clamp(-KAPPA_RANGE, KAPPA_RANGE),
                3 | 4 if self.law == Law::Plateau => v.clamp(PLATEAU_RAMP_RANGE.0, PLATEAU_RAMP_RANGE.1),
                k if k < 2 + self.speed_params => v.clamp(third.0, third.1),
                _ => v.clamp(-PATH_FREE_RANGE, PATH_FREE_RANGE),
            })
            .collect()
    }

    /// Search parameters per UAV.
    pub fn parameters_per_uav(&self) -> usize {
        2 + self.speed_params + 3 * self.free
    }

    /// The level-flight drag at airspeed `v`, height `z`.
    /// Drag, N, in steady flight at airspeed `v`, height `z` and load factor `n_z`
    /// (a level turn: n_z = 1 / cos φ).
    pub fn turn_drag(&self, v: f64, z: f64, n_z: f64) -> (f64, f64) {
        let qs = 0.5 * self.atmosphere.density(z) * v * v * self.v.wing_area_m2;
        let cl = n_z * self.v.mass_kg * G / qs;
        (qs * (self.v.cd0 + self.v.k_induced * cl * cl), cl)
    }

    pub fn level_drag(&self, v: f64, z: f64) -> f64 {
        let qs = 0.5 * self.atmosphere.density(z) * v * v * self.v.wing_area_m2;
        let cl = self.v.mass_kg * G / qs;
        qs * (self.v.cd0 + self.v.k_induced * cl * cl)
    }

    /// dV/dτ the speed polynomial arrives with: 0, unless even the throttle
    /// `delta_t_floor` (held, steady) leaves the aircraft accelerating in straight
    /// flight along `tangent_f` at airspeed `va` (a glideslope steeper than the idle
    /// glide: 6° is, for the Silver Fox at 20 m/s, whose idle glide is 4.5°); then
    /// that acceleration, so that the arrival does not ask for negative thrust.
    pub fn arrival_rate(&self, tangent_f: V3, va: f64, z: f64, delta_t_floor: f64) -> f64 {
        let (vg, _, _, _) = self.ground_speed(tangent_f, va);
        let v_air = sub(scale(tangent_f, vg), self.wind);
        let sin_gamma = v_air[2] / va;
        let cos_gamma = math::sqrt((1.0 - sin_gamma * sin_gamma).max(0.0));
        let qs = 0.5 * self.atmosphere.density(z) * va * va * self.v.wing_area_m2;
        let cl = cos_gamma * self.v.mass_kg * G / qs;
        let drag = qs * (self.v.cd0 + self.v.k_induced * cl * cl);
        let thrust = self.v.thrust_max_n * delta_t_floor * delta_t_floor;
        let vdot = (thrust - drag) / self.v.mass_kg - G * sin_gamma;
        // |x′(τf)| = 1, so λ = V_g there and dV/dτ = V̇ / V_g.
        vdot.max(0.0) / vg
    }

    /// The ground speed giving airspeed `va` along unit direction `t`, and the
    /// discriminant's shortfall.
    fn ground_speed(&self, t: V3, va: f64) -> (f64, f64, f64, f64) {
        let c = dot(t, self.wind);
        let disc = va * va - dot(self.wind, self.wind) + c * c;
        let floor = 0.1 * va;
        let (s, trouble) = if disc < floor * floor {
            (floor, floor - math::sqrt(disc.max(0.0)))
        } else {
            (math::sqrt(disc), 0.0)
        };
        let vg = c + s;
        if vg < 1.0 {
            (1.0, c, s, trouble + (1.0 - vg))
        } else {
            (vg, c, s, trouble)
        }
    }

    /// Kinematics at a point of the path with derivatives `p1`, `p2`, airspeed `va`
    /// and its rate.
    fn kinematics(&self, p1: V3, p2: V3, va: f64, rate: Rate) -> Kin {
        let sp = norm(p1);
        let t = scale(p1, 1.0 / sp);
        let (vg, c, s, trouble) = self.ground_speed(t, va);
        let dva = match rate {
            Rate::PerTau(r) => r,
            Rate::PerTime(r) => r * sp / vg,
        };
        let tp2 = dot(t, p2);
        let t_rate = scale(sub(p2, scale(t, tp2)), 1.0 / sp);
        let c_rate = dot(t_rate, self.wind);
        let vg_rate = c_rate + (va * dva + c * c_rate) / s;
        let lambda = vg / sp;
        let lambda_rate = vg_rate / sp - vg * tp2 / (sp * sp);
        let k1 = lambda * lambda_rate;
        let k2 = lambda * lambda;
        Kin {
            lambda,
            ground_velocity: scale(p1, lambda),
            accel: [
                k1 * p1[0] + k2 * p2[0],
                k1 * p1[1] + k2 * p2[1],
                k1 * p1[2] + k2 * p2[2],
            ],
            trouble,
        }
    }

    /// The wind-axis quantities shared by [`Model::inverse`] and the throttle
    /// law's integration: (V, sin γ, cos γ, sin μ, cos μ, V̇, n_z cos φ, n_z sin φ).
    #[inline]
    fn wind_axes(&self, ground_velocity: V3, accel: V3) -> [f64; 8] {
        let va = sub(ground_velocity, self.wind);
        let horizontal = math::sqrt(va[0] * va[0] + va[1] * va[1]);
        let v = math::sqrt(horizontal * horizontal + va[2] * va[2]);
        let (sg, cg) = (va[2] / v, horizontal / v);
        let (sm, cm) = if horizontal > 0.0 {
            (va[1] / horizontal, va[0] / horizontal)
        } else {
            (0.0, 1.0)
        };
        let vdot = dot(accel, va) / v;
        let gamma_rate = dot(accel, [-sg * cm, -sg * sm, cg]) / v;
        let mu_rate_cos_gamma = dot(accel, [-sm, cm, 0.0]) / v;
        [
            v,
            sg,
            cg,
            sm,
            cm,
            vdot,
            v * gamma_rate / G + cg,
            -v * mu_rate_cos_gamma / G,
        ]
    }

    /// Drag and sin γ (for the throttle law's V̇).
    #[inline]
    fn drag_and_sin_gamma(&self, ground_velocity: V3, accel: V3, z: f64) -> (f64, f64) {
        let [v, sg, _, _, _, _, nz_cos, nz_sin] = self.wind_axes(ground_velocity, accel);
        let n_z = math::sqrt(nz_cos * nz_cos + nz_sin * nz_sin);
        let qs = 0.5 * self.atmosphere.density(z) * v * v * self.v.wing_area_m2;
        let cl = n_z * self.v.mass_kg * G / qs;
        (qs * (self.v.cd0 + self.v.k_induced * cl * cl), sg)
    }

    /// Inverse dynamics from the ground velocity and the acceleration at height `z`.
    #[cfg(test)]
    fn inverse(&self, ground_velocity: V3, accel: V3, z: f64) -> Inverse {
        self.inverse_with(ground_velocity, accel, z, true)
    }

    /// [`Model::inverse`]; without `angles`, γ and μ are left 0 (no constraint reads
    /// them, so the search skips their two arctangents).
    fn inverse_with(&self, ground_velocity: V3, accel: V3, z: f64, angles: bool) -> Inverse {
        let [v, sg, cg, sm, cm, vdot, nz_cos, nz_sin] = self.wind_axes(ground_velocity, accel);
        let n_z = math::sqrt(nz_cos * nz_cos + nz_sin * nz_sin);
        let qs = 0.5 * self.atmosphere.density(z) * v * v * self.v.wing_area_m2;
        let cl = n_z * self.v.mass_kg * G / qs;
        Inverse {
            airspeed: v,
            gamma: if angles { math::atan2(sg, cg) } else { 0.0 },
            mu: if angles { math::atan2(sm, cm) } else { 0.0 },
            vdot,
            phi: math::atan2(nz_sin, nz_cos),
            n_z,
            n_x: vdot / G + sg,
            cl,
            drag: qs * (self.v.cd0 + self.v.k_induced * cl * cl),
        }
    }

    /// Flies the candidate `x` (scaled parameters of one UAV) along `leg`; with
    /// `angles` false (in the search) the nodes' γ and μ are left 0.
    pub fn fly(&self, leg: &Leg, x: &[f64], angles: bool) -> Flown {
        let mut excess = 0.0;
        let mut clamp = |v: f64, lo: f64, hi: f64| {
            let c = v.clamp(lo, hi);
            excess += (v - c) * (v - c);
            c
        };
        let tau_f = leg.distance * clamp(x[0], TAU_F_RANGE.0, TAU_F_RANGE.1);
        let kappa0 = leg.kappa_ref * clamp(x[1], -KAPPA_RANGE, KAPPA_RANGE);
        let kappa0 = leg.kappa0.unwrap_or(kappa0);
        let speed: Vec<f64> = x[2..2 + self.speed_params]
            .iter()
            .enumerate()
            .map(|(k, &v)| match self.law {
                Law::Throttle { .. } => clamp(v, 0.0, 1.0) * tau_f,
                Law::Polynomial => SPEED_FREE_SCALE_MPS * clamp(v, -SPEED_FREE_RANGE, SPEED_FREE_RANGE),
                // The plateau's airspeed within the vehicle's, then the ramps' shares of τf.
                Law::Plateau if k == 0 => {
                    let (lo, hi) = (self.v.airspeed_min_mps, self.v.airspeed_max_mps);
                    lo + (hi - lo) * clamp(v, 0.0, 1.0)
                }
                Law::Plateau => clamp(v, PLATEAU_RAMP_RANGE.0, PLATEAU_RAMP_RANGE.1),
            })
            .collect();
        let third = speed[0];
        let free: Vec<f64> = x[2 + self.speed_params..]
            .iter()
            .map(|&v| leg.distance * clamp(v, -PATH_FREE_RANGE, PATH_FREE_RANGE))
            .collect();
        let mut parameters = vec![tau_f, kappa0];
        parameters.extend_from_slice(&speed);
        parameters.extend_from_slice(&free);
        let path: [ReferenceFunction; 3] = std::array::from_fn(|i| {
            let start = [leg.start[i], leg.tangent0[i], kappa0 * leg.left0[i]];
            let end = [leg.end[i], leg.tangent_f[i], 0.0];
            // The basis was built for (2, 2, free) and τf > 0 here, so the fit
            // cannot fail.
            self.path_basis
                .fit(&start, &end, tau_f, &free[i * self.free..(i + 1) * self.free])
                .expect("path basis matches its conditions")
        });
        let mut flown = match self.law {
            Law::Polynomial => self.fly_polynomial(leg, path, tau_f, &speed, angles),
            Law::Plateau => self.fly_plateau(leg, path, tau_f, &speed, angles),
            Law::Throttle { on, off } => self.fly_throttle(leg, path, tau_f, third, (on, off), angles),
        };
        flown.domain_excess = excess;
        flown.parameters = parameters;
        flown
    }

    fn eval_path(path: &[ReferenceFunction; 3], tau: f64) -> (V3, V3, V3) {
        let [x, y, z] = [path[0].eval2(tau), path[1].eval2(tau), path[2].eval2(tau)];
        ([x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]])
    }

    fn eval_tangent(path: &[ReferenceFunction; 3], tau: f64) -> V3 {
        [path[0].eval1(tau)[1], path[1].eval1(tau)[1], path[2].eval1(tau)[1]]
    }

    #[expect(clippy::too_many_arguments, reason = "one node's worth of values, named")]
    fn node(&self, tau: f64, time: f64, p: V3, kin: &Kin, inv: &Inverse, thrust: f64, delta_t: f64) -> Node {
        Node {
            tau_m: tau,
            time_s: time,
            position_m: p,
            velocity_mps: kin.ground_velocity,
            airspeed_mps: inv.airspeed,
            airspeed_rate_mps2: inv.vdot,
            gamma_rad: inv.gamma,
            mu_rad: inv.mu,
            phi_rad: inv.phi,
            n_z: inv.n_z,
            n_x: inv.n_x,
            thrust_n: thrust,
            delta_t,
            lift_coefficient: inv.cl,
        }
    }

    fn fly_polynomial(&self, leg: &Leg, path: [ReferenceFunction; 3], tau_f: f64, b: &[f64], angles: bool) -> Flown {
        let speed = self
            .speed_basis
            .fit(&[leg.airspeed0, 0.0], &[leg.airspeed_f, leg.airspeed_rate_f], tau_f, b)
            .expect("speed basis matches its conditions");
        self.fly_inverse(
            leg,
            path,
            tau_f,
            |tau| {
                let v = speed.eval2(tau);
                (v[0], v[1])
            },
            // The search never reads it: its coefficients only for the report.
            || SpeedProfile::Polynomial {
                coefficients: if angles { speed.coefficients() } else { Vec::new() },
            },
            angles,
        )
    }

    /// [`SpeedLaw::Plateau`]: `p` = (plateau airspeed, ramp-up share, ramp-down
    /// share of τf); shares that add up to more than 0.98 are scaled down to it.
    fn fly_plateau(&self, leg: &Leg, path: [ReferenceFunction; 3], tau_f: f64, p: &[f64], angles: bool) -> Flown {
        let (up, down) = (p[1], p[2]);
        let shrink = (PLATEAU_RAMP_RANGE.1 / (up + down)).min(1.0);
        let profile = SpeedProfile::Plateau {
            v0_mps: leg.airspeed0,
            plateau_mps: p[0],
            vf_mps: leg.airspeed_f,
            rate_f: leg.airspeed_rate_f,
            ramp_up_m: up * shrink * tau_f,
            ramp_down_m: down * shrink * tau_f,
            tau_f_m: tau_f,
        };
        let at = |tau: f64| profile.plateau_at(tau).unwrap_or((leg.airspeed0, 0.0));
        self.fly_inverse(leg, path, tau_f, at, || profile.clone(), angles)
    }

    /// Flies a speed law given as V(τ): `v2` gives (V, dV/dτ);
    /// `profile` says what it was, for the plan. Thrust and throttle by inverse
    /// dynamics.
    fn fly_inverse(
        &self,
        leg: &Leg,
        path: [ReferenceFunction; 3],
        tau_f: f64,
        v2: impl Fn(f64) -> (f64, f64),
        profile: impl FnOnce() -> SpeedProfile,
        angles: bool,
    ) -> Flown {
        // Samples: the nodes and the midpoints between them.
        let n = 2 * self.nodes - 1;
        let dtau = tau_f / (n - 1) as f64;
        let mut nodes: Vec<Node> = Vec::with_capacity(n);
        let mut nus = Vec::with_capacity(n);
        // Time and length by Simpson over each node, its midpoint and the next node
        // (n − 1 is even), on dt/dτ = 1/λ = |x′|/V_g and ds/dτ = |x′|; a midpoint's
        // time by the same parabola up to it, ∫₀ʰ = h/12 (5 r₀ + 8 r₁ − r₂). Each
        // pair of intervals is summed when its node is reached: (rate, speed) of
        // the two samples before.
        let mut before = [(0.0, 0.0); 2];
        let mut length = 0.0;
        let mut trouble: f64 = 0.0;
        for j in 0..n {
            let tau = if j + 1 == n { tau_f } else { j as f64 * dtau };
            let (p, p1, p2) = Self::eval_path(&path, tau);
            let v = v2(tau);
            let kin = self.kinematics(p1, p2, v.0, Rate::PerTau(v.1));
            trouble = trouble.max(kin.trouble);
            let (r2, s2) = (1.0 / kin.lambda, norm(p1));
            let inv = self.inverse_with(kin.ground_velocity, kin.accel, p[2], angles);
            let thrust = self.v.mass_kg * G * inv.n_x + inv.drag;
            nus.push(thrust.signum() * math::sqrt(thrust.abs() / self.v.thrust_max_n));
            let mut time = leg.t0_s;
            if j % 2 == 0 && j >= 2 {
                let [(r0, s0), (r1, s1)] = before;
                let t0 = nodes[j - 2].time_s;
                nodes[j - 1].time_s = t0 + dtau / 12.0 * (5.0 * r0 + 8.0 * r1 - r2);
                time = t0 + dtau / 3.0 * (r0 + 4.0 * r1 + r2);
                length += dtau / 3.0 * (s0 + 4.0 * s1 + s2);
            }
            before = [before[1], (r2, s2)];
            nodes.push(self.node(tau, time, p, &kin, &inv, thrust, 0.0));
        }
        // δT = ν + t_δ ν̇, ν̇ by differences in time (central inside, one-sided at the ends).
        let mut fuel = 0.0;
        for j in 0..n {
            let (a, b) = (j.saturating_sub(1), (j + 1).min(n - 1));
            let dt = nodes[b].time_s - nodes[a].time_s;
            let nu_rate = if dt > 0.0 { (nus[b] - nus[a]) / dt } else { 0.0 };
            nodes[j].delta_t = nus[j] + self.v.t_delta_s * nu_rate;
            if j > 0 {
                let f = |nu: f64| self.v.fuel_flow_max_kg_s * (nu.max(0.0)).powi(3);
                fuel += 0.5 * (f(nus[j - 1]) + f(nus[j])) * (nodes[j].time_s - nodes[j - 1].time_s);
            }
        }
        Flown {
            samples: nodes,
            path,
            speed: profile(),
            parameters: Vec::new(),
            domain_excess: 0.0,
            ground_speed_excess: trouble,
            length_m: length,
            fuel_kg: fuel,
        }
    }

    /// The throttle commanded at time `t` after a switch at `t_switch`.
    fn throttle_at(&self, t: f64, t_switch: Option<f64>, on: f64, off: f64) -> f64 {
        match t_switch {
            None => on,
            Some(ts) => {
                let moved = self.v.delta_t_rate_max_per_s * (t - ts).max(0.0);
                if off < on {
                    (on - moved).max(off)
                } else {
                    (on + moved).min(off)
                }
            }
        }
    }

    /// λ, drag, sin γ and the ground-speed shortfall at a point of the path with
    /// airspeed `va`, its rate taken as `vdot_guess` (only the wind's part of the
    /// tangential acceleration normal to v_a depends on it; none in still air).
    fn throttle_stage(&self, p: V3, p1: V3, p2: V3, va: f64, vdot_guess: f64) -> (f64, f64, f64, f64) {
        let kin = self.kinematics(p1, p2, va, Rate::PerTime(vdot_guess));
        let (drag, sg) = self.drag_and_sin_gamma(kin.ground_velocity, kin.accel, p[2]);
        (kin.lambda, drag, sg, kin.trouble)
    }

    fn fly_throttle(
        &self,
        leg: &Leg,
        path: [ReferenceFunction; 3],
        tau_f: f64,
        tau_switch: f64,
        (on, off): (f64, f64),
        angles: bool,
    ) -> Flown {
        // Samples: the nodes and the midpoints between them.
        let n = 2 * self.nodes - 1;
        let dtau = tau_f / (n - 1) as f64;
        let t_delta = self.v.t_delta_s;
        let ramp_s = (on - off).abs() / self.v.delta_t_rate_max_per_s;
        let mass = self.v.mass_kg;
        let (mut va, mut nu, mut time, mut vdot) = (leg.airspeed0, leg.nu0, leg.t0_s, 0.0);
        let mut t_switch: Option<f64> = if tau_switch <= 0.0 { Some(leg.t0_s) } else { None };
        let mut nodes = Vec::with_capacity(n);
        let mut trouble: f64 = 0.0;
        let (mut length, mut fuel) = (0.0, 0.0);
        let mut tau = 0.0;
        for j in 0..n {
            let tau_node = if j + 1 == n { tau_f } else { j as f64 * dtau };
            // Integrate from `tau` to `tau_node`, split at the switch.
            while tau < tau_node {
                let seg_end = if t_switch.is_none() && tau_switch > tau && tau_switch < tau_node {
                    tau_switch
                } else {
                    tau_node
                };
                let p1 = Self::eval_tangent(&path, tau);
                let (vg, _, _, _) = self.ground_speed(scale(p1, 1.0 / norm(p1)), va);
                let dt_est = (seg_end - tau) * norm(p1) / vg;
                let in_ramp = t_switch.is_some_and(|ts| time < ts + ramp_s + 3.0 * t_delta);
                let steps = if in_ramp {
                    ((dt_est / RAMP_SUBSTEP_S).ceil() as usize).clamp(2, 200)
                } else {
                    2
                };
                let h = (seg_end - tau) / steps as f64;
                for _ in 0..steps {
                    let (p, p1, p2) = Self::eval_path(&path, tau);
                    let (l1, d1, sg1, tr1) = self.throttle_stage(p, p1, p2, va, vdot);
                    let dt1 = h / l1;
                    let cmd = self.throttle_at(time + 0.5 * dt1, t_switch, on, off);
                    // The exact mean thrust over the step, the throttle held at `cmd`.
                    let thrust_mean = self.v.thrust_max_n * mean_square(nu, cmd, dt1 / t_delta);
                    let vd1 = (thrust_mean - d1) / mass - G * sg1;
                    let (q, q1, q2) = Self::eval_path(&path, tau + h);
                    let vp = va + h * vd1 / l1;
                    let (l2, d2, sg2, tr2) = self.throttle_stage(q, q1, q2, vp, vd1);
                    let vd2 = (thrust_mean - d2) / mass - G * sg2;
                    trouble = trouble.max(tr1).max(tr2);
                    let dt = 0.5 * h * (1.0 / l1 + 1.0 / l2);
                    va += 0.5 * h * (vd1 / l1 + vd2 / l2);
                    vdot = vd2;
                    let nu_new = cmd + (nu - cmd) * math::exp(-dt / t_delta);
                    let nu_mid = 0.5 * (nu + nu_new);
                    fuel += self.v.fuel_flow_max_kg_s * nu_mid.max(0.0).powi(3) * dt;
                    length += 0.5 * h * (norm(p1) + norm(q1));
                    nu = nu_new;
                    time += dt;
                    tau += h;
                }
                if seg_end == tau_switch && t_switch.is_none() {
                    t_switch = Some(time);
                }
                tau = seg_end;
            }
            let (p, p1, p2) = Self::eval_path(&path, tau_node);
            let thrust = self.v.thrust_max_n * nu * nu;
            let (_, drag, sg, _) = self.throttle_stage(p, p1, p2, va, vdot);
            vdot = (thrust - drag) / mass - G * sg;
            let kin = self.kinematics(p1, p2, va, Rate::PerTime(vdot));
            trouble = trouble.max(kin.trouble);
            let inv = self.inverse_with(kin.ground_velocity, kin.accel, p[2], angles);
            let cmd = self.throttle_at(time, t_switch, on, off);
            nodes.push(self.node(tau_node, time, p, &kin, &inv, thrust, cmd));
        }
        Flown {
            samples: nodes,
            path,
            speed: SpeedProfile::Throttle {
                switch_tau_m: tau_switch,
                switch_time_s: t_switch.unwrap_or(time),
                on,
                off,
                ramp_rate_per_s: self.v.delta_t_rate_max_per_s,
                initial_shaft_fraction: leg.nu0,
            },
            parameters: Vec::new(),
            domain_excess: 0.0,
            ground_speed_excess: trouble,
            length_m: length,
            fuel_kg: fuel,
        }
    }
}

/// The ISA troposphere of [`shipland_aircraft::aero::isa_density`], ρ = ρ0 θ^n with
/// θ = 1 − L h / T0 and n = g/(R L) − 1, evaluated by its Taylor series to u⁴ around a
/// centre height (u = θ/θ_c − 1, |u| < 0.01, i.e. within ±440 m of the centre; the
/// truncation is < 1e-11 relative), which is 10× cheaper than the power; farther
/// away, the power itself.
#[derive(Clone, Copy, Debug)]
struct Atmosphere {
    centre_m: f64,
    rho_c: f64,
    theta_c: f64,
    c: [f64; 4],
}

const ISA_T0_K: f64 = 288.15;
const ISA_LAPSE_K_M: f64 = 0.0065;
const ISA_R_J_KG_K: f64 = 287.052_87;

impl Atmosphere {
    fn new(centre_m: f64) -> Self {
        let n = G / (ISA_R_J_KG_K * ISA_LAPSE_K_M) - 1.0;
        let centre_m = centre_m.clamp(-1_000.0, 11_000.0);
        Self {
            centre_m,
            rho_c: isa_density(centre_m),
            theta_c: 1.0 - ISA_LAPSE_K_M * centre_m / ISA_T0_K,
            c: [
                n,
                n * (n - 1.0) / 2.0,
                n * (n - 1.0) * (n - 2.0) / 6.0,
                n * (n - 1.0) * (n - 2.0) * (n - 3.0) / 24.0,
            ],
        }
    }

    #[inline]
    fn density(&self, h: f64) -> f64 {
        let u = -ISA_LAPSE_K_M * (h - self.centre_m) / (ISA_T0_K * self.theta_c);
        if u.abs() >= 0.01 {
            return isa_density(h);
        }
        self.rho_c * (1.0 + u * (self.c[0] + u * (self.c[1] + u * (self.c[2] + u * self.c[3]))))
    }
}

/// Mean of ν² over a step of r = Δt/t_δ with ν(s) = d + (ν0 − d) e^(−s/t_δ).
fn mean_square(nu0: f64, d: f64, r: f64) -> f64 {
    let e = nu0 - d;
    if r < 1e-9 {
        return nu0 * nu0;
    }
    let f1 = -math::expm1(-r) / r;
    let f2 = -math::expm1(-2.0 * r) / (2.0 * r);
    d * d + 2.0 * d * e * f1 + e * e * f2
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> Model {
        let text = include_str!("../../../models/planning/formation_3uav_problem.ron");
        let mut p = crate::Problem::from_ron_str(
            text,
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../models/planning/formation_3uav_problem.ron"
            ),
        )
        .unwrap();
        p.wind_mps = [0.0; 3];
        Model::new(&p).unwrap()
    }

    /// Physics, not the code's own formulas: a level coordinated turn at bank φ
    /// turns at g tan φ / V, a left turn (counter-clockwise, μ growing) with the
    /// left wing down (φ < 0), at n_z = 1 / cos φ.
    #[test]
    fn a_coordinated_turn_turns_at_g_tan_phi_over_v_the_right_way() {
        let m = model();
        let (v, radius) = (22.0, 150.0);
        // Flying North (μ = 90°), turning left: the centre of the turn is to the West.
        let inv = m.inverse([0.0, v, 0.0], [-v * v / radius, 0.0, 0.0], 100.0);
        let turn_rate = v / radius; // μ̇ > 0: counter-clockwise seen from above
        assert!((inv.mu - core::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!(inv.phi < 0.0, "a left turn needs the left wing down: φ = {}", inv.phi);
        assert!((G * math::tan(-inv.phi) / v - turn_rate).abs() < 1e-12);
        assert!((inv.n_z - 1.0 / math::cos(inv.phi)).abs() < 1e-12);
        assert!(inv.gamma.abs() < 1e-15 && inv.vdot.abs() < 1e-12);
        // And a right turn, the other way.
        let inv = m.inverse([0.0, v, 0.0], [v * v / radius, 0.0, 0.0], 100.0);
        assert!(inv.phi > 0.0 && (G * math::tan(inv.phi) / v - turn_rate).abs() < 1e-12);
    }

    /// A steady straight climb needs n_z = cos γ and n_x = sin γ (thrust = drag +
    /// m g sin γ); in wind the angles are the air-relative ones.
    #[test]
    fn a_steady_climb_in_wind_loads_the_wing_with_cos_gamma() {
        let mut m = model();
        m.wind = [3.0, -4.0, 0.0];
        let gamma: f64 = 0.1;
        let va = [20.0 * math::cos(gamma), 0.0, 20.0 * math::sin(gamma)];
        let ground = [va[0] + 3.0, va[1] - 4.0, va[2]];
        let inv = m.inverse(ground, [0.0; 3], 80.0);
        assert!((inv.airspeed - 20.0).abs() < 1e-12 && (inv.gamma - gamma).abs() < 1e-12 && inv.mu.abs() < 1e-12);
        assert!((inv.n_z - math::cos(gamma)).abs() < 1e-12 && inv.phi.abs() < 1e-12);
        assert!((inv.n_x - math::sin(gamma)).abs() < 1e-12);
    }

    /// The ground speed solves |V_g t̂ − W| = V.
    #[test]
    fn ground_speed_gives_the_airspeed() {
        let mut m = model();
        m.wind = [-10.0, 3.0, 0.0];
        let t = [0.6, 0.8, 0.0];
        let (vg, _, _, trouble) = m.ground_speed(t, 20.0);
        let va = [vg * t[0] + 10.0, vg * t[1] - 3.0, 0.0];
        assert!((norm(va) - 20.0).abs() < 1e-12 && trouble == 0.0);
    }

    #[test]
    fn the_series_atmosphere_is_the_isa() {
        let a = Atmosphere::new(150.0);
        for h in [-200.0, 0.0, 37.5, 150.0, 420.0, 589.0, 600.0, 2_000.0] {
            let (got, want) = (a.density(h), isa_density(h));
            assert!((got / want - 1.0).abs() < 1e-11, "{h} m: {got} vs {want}");
        }
    }

    #[test]
    fn mean_square_matches_quadrature() {
        let (nu0, d, r) = (0.4, 1.0, 2.5);
        let n = 100_000;
        let q: f64 = (0..n)
            .map(|i| {
                let s = (i as f64 + 0.5) / n as f64 * r;
                let nu = d + (nu0 - d) * (-s).exp();
                nu * nu
            })
            .sum::<f64>()
            / n as f64;
        assert!((mean_square(nu0, d, r) - q).abs() < 1e-9);
    }
}

#[cfg(test)]
mod quadrature_tests {
    use super::*;

    /// The time and length of a leg by Simpson over the nodes (midpoints as the
    /// middle points) are those of a 32 times finer quadrature to within 1 ms and
    /// 1 cm over a 230 s, 3.3 km curved leg in wind (measured: 0.21 ms, 6 mm;
    /// with Simpson over each sample and its own midpoint, which cost 15 % of the
    /// search's time, 0.013 ms): a thousandth of the ±1 s slot tolerance.
    #[test]
    fn the_leg_s_time_and_length_do_not_depend_on_the_node_count() {
        let text = include_str!("../../../models/planning/formation_3uav_problem.ron");
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../models/planning/formation_3uav_problem.ron"
        );
        // In the problem's wind (10 m/s from ahead), so that 1/V_g varies.
        let p = crate::Problem::from_ron_str(text, path).unwrap();
        let coarse = Model::new(&p).unwrap();
        let mut fine = coarse.clone();
        fine.nodes = 32 * (coarse.nodes - 1) + 1;
        let (start, end) = ([-3400.0, 0.0, 100.0], [-397.8, 0.0, 51.8]);
        let g6 = 6f64.to_radians();
        let leg = Leg {
            name: "uav1".into(),
            start,
            tangent0: [1.0, 0.0, 0.0],
            left0: [0.0, 1.0, 0.0],
            airspeed0: 25.0,
            nu0: 0.5,
            end,
            tangent_f: [g6.cos(), 0.0, -g6.sin()],
            airspeed_f: 20.0,
            airspeed_rate_f: 0.0,
            distance: norm(sub(end, start)),
            kappa_ref: G * 30f64.to_radians().tan() / (25.0 * 25.0),
            follow_on_m: 0.0,
            t0_s: 0.0,
            kappa0: None,
        };
        // A curved path (κ0, the free coefficients) and a varying speed.
        let mut x = vec![1.05, 0.4];
        x.extend((2..coarse.parameters_per_uav()).map(|k| if k % 2 == 0 { 0.3 } else { -0.2 }));
        let (a, b) = (coarse.fly(&leg, &x, true), fine.fly(&leg, &x, true));
        let (ta, tb) = (a.samples.last().unwrap().time_s, b.samples.last().unwrap().time_s);
        assert!((ta - tb).abs() < 1e-3, "time {ta} s against {tb} s");
        assert!(
            (a.length_m - b.length_m).abs() < 1e-2,
            "length {} against {}",
            a.length_m,
            b.length_m
        );
        // Every sample's time, against the fine quadrature's at the same τ (a
        // midpoint's by a third-order rule: up to 1.4 ms, where the start's turn
        // changes dt/dτ fastest).
        let mut worst: f64 = 0.0;
        for (k, s) in a.samples.iter().enumerate() {
            let f = &b.samples[32 * k];
            assert!((s.tau_m - f.tau_m).abs() < 1e-6 * leg.distance);
            worst = worst.max((s.time_s - f.time_s).abs());
        }
        assert!(worst < 5e-3, "a sample's time is {worst} s off");
        eprintln!(
            "time {ta} against {tb} s; length {} against {} m; worst sample {worst} s",
            a.length_m, b.length_m
        );
    }
}

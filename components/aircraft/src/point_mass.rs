//! `point_mass_aircraft`: the paper's point-mass model (eq. 1) of a small UAV, with
//! aerodynamic forces from the velocity relative to the air and inertial momentum.
//!
//! Calls: `output` writes the state at `t_n` (it reads no input, so the aircraft
//! breaks every loop it is in: autopilot, engine, wind, sensors); `update` takes the
//! controls and the wind at `t_n`, holds them over the period (zero-order hold),
//! applies a change of the wind as an impulse at `t_n`, then integrates the
//! still-air equations over the period with one fixed step of classic RK4.

use crate::aero::{self, Aero, G};
use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, InputPort, OutputCtx, OutputPort, StepError, UpdateCtx, Vec3};
use shipland_framework::math;
use shipland_framework::registry::Kind;
use shipland_framework::value::Value;

/// Parameters of [`PointMassAircraft`]: the airframe and the initial conditions.
/// Defaults: section `airframe` of `models/vehicles/silver_fox.ron` (an ACR Silver Fox
/// class UAV).
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PointMassParams {
    /// Mass at t = 0, airframe and fuel.
    ///
    /// From a 10 g micro air vehicle to a 1 t aircraft; a lighter one would divide
    /// its thrust and lift by almost nothing.
    #[schemars(extend("unit" = "kg", "range" = "[0.01, 1000]"))]
    pub mass_kg: f64,
    /// Reference wing area S.
    #[schemars(extend("unit" = "m²", "range" = "[0.001, 100]"))]
    pub wing_area_m2: f64,
    /// Zero-lift drag coefficient C_D0.
    ///
    /// 0.02–0.05 for a clean small UAV; 1 is a flat plate's.
    #[schemars(extend("range" = "[0, 1]"))]
    pub cd0: f64,
    /// Induced-drag factor k of the polar C_D = C_D0 + k C_L².
    ///
    /// k = 1/(π e AR): 0.64 for a wing of aspect ratio 1 with e = 0.5, so 1 covers
    /// any wing.
    #[schemars(extend("range" = "[0, 1]"))]
    pub k_induced: f64,
    /// Largest lift coefficient C_Lmax.
    ///
    /// 1–1.6 for a plain wing, up to 3 with high-lift devices.
    #[schemars(extend("range" = "(0, 3]"))]
    pub cl_max: f64,
    /// Most negative lift coefficient C_Lmin, at the inverted stall.
    ///
    /// At most ten times C_Lmax in size (checked in `build`).
    #[schemars(extend("range" = "[-3, 0]"))]
    pub cl_min: f64,
    /// Lift-curve slope a of C_L = a (α − α_0).
    ///
    /// 2π for a thin airfoil, 2π AR/(AR + 2) for a finite wing: 2.1 at aspect
    /// ratio 1.
    #[schemars(extend("unit" = "1/rad", "range" = "[0.5, 8]"))]
    pub cl_alpha_per_rad: f64,
    /// Zero-lift angle of attack α_0, relative to the fuselage datum.
    #[schemars(extend("unit" = "deg", "range" = "[-20, 20]"))]
    pub alpha_zero_lift_deg: f64,
    /// Wing span b, published as `wing_span` (the net's capture region).
    ///
    /// Not in the equations of motion (the polar's k carries the aspect ratio).
    #[schemars(extend("unit" = "m", "range" = "[0.01, 100]"))]
    pub span_m: f64,
    /// Approach airspeed, published as `approach_airspeed`: the speed the ground
    /// station asks along the glideslope.
    ///
    /// Above the level stall speed at sea level, √(2 m g / (ρ0 S C_Lmax)) (checked
    /// in `build`).
    #[schemars(extend("unit" = "m/s", "range" = "[1, 150]"))]
    pub approach_airspeed_mps: f64,
    /// Position at t = 0 in {U}.
    #[schemars(extend("unit" = "m", "range" = "[-1e7, 1e7]"))]
    pub position_m: Vec3,
    /// Airspeed at t = 0.
    ///
    /// From the model's 1 m/s floor (its equations divide by V) to 150 m/s, Mach
    /// 0.44: the polar holds no compressibility.
    #[schemars(extend("unit" = "m/s", "range" = "[1, 150]"))]
    pub airspeed_mps: f64,
    /// Air-relative flight-path angle γ at t = 0.
    ///
    /// Within ±80°: the heading equation divides by cos γ.
    #[schemars(extend("unit" = "deg", "range" = "[-80, 80]"))]
    pub gamma_deg: f64,
    /// Air-relative heading μ at t = 0, counter-clockwise from East.
    #[schemars(extend("unit" = "deg", "range" = "[-360, 360]"))]
    pub mu_deg: f64,
}

/// Below this airspeed the model refuses to go on (its equations divide by V).
pub const AIRSPEED_FLOOR_MPS: f64 = 1.0;
/// Beyond this |γ| the heading equation (which divides by cos γ) is refused.
pub const GAMMA_LIMIT_DEG: f64 = 80.0;

/// Indices of the state vector ξ = (x, y, z, V, γ, μ, m).
const X: usize = 0;
const Y: usize = 1;
const Z: usize = 2;
const V: usize = 3;
const GAMMA: usize = 4;
const MU: usize = 5;
const M: usize = 6;

/// What the aircraft remembers between steps.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
struct PointMassState {
    /// ξ = (x, y, z, V, γ, μ, m): position in {U} [m], airspeed [m/s], air-relative
    /// flight-path angle and heading [rad], mass [kg].
    xi: [f64; 7],
    /// The wind held over the last step, m/s (`None` before the first update).
    wind: Option<Vec3>,
    /// The load factor asked for over the last step (1 before the first update).
    n_z_cmd: f64,
    /// The bank held over the last step, rad (0 before the first update).
    phi: f64,
}

/// Kind `point_mass_aircraft`: eq. 1 of the paper, with wind.
///
/// # Model
/// State ξ = (x, y, z, V, γ, μ, m), where V, γ, μ are the speed, flight-path angle and
/// heading of the velocity **relative to the air**. With the wind W held over the
/// step, the still-air point-mass equations (thrust along the velocity, small α and
/// sideslip, flat Earth) are
///
/// ```text
/// ẋ = V cos γ cos μ + Wx     V̇ = (T − D) / m − g sin γ
/// ẏ = V cos γ sin μ + Wy     γ̇ = (L cos φ / m − g cos γ) / V
/// ż = V sin γ + Wz           μ̇ = −L sin φ / (m V cos γ)
/// ṁ = −fuel_flow
/// ```
///
/// with L = n_z m g limited to [C_Lmin, C_Lmax] q S, q = ½ ρ(z) V², D = q S (C_D0 +
/// k C_L²), C_L = L / (q S), ρ the ISA troposphere (see [`crate::aero`]). When the
/// lift asked for exceeds C_Lmax q S, the wing gives C_Lmax q S: the aircraft turns
/// or pulls up less than commanded and the `n_z` output shows the load factor
/// reached. The thrust's normal component T sin α is neglected (small α), so
/// `n_z` = L / (m g).
///
/// **Wind.** Momentum is inertial: at the start of each update, if the wind differs
/// from the one held over the previous step, the ground velocity is kept and (V, γ,
/// μ) are re-derived from ground velocity − new wind. So a gust changes airspeed and
/// angles at once and moves the aircraft only through the forces it makes; in a
/// steady wind the ground track is the air track plus W t. The first wind sample
/// starts the run without an impulse: the initial conditions are air-relative, in
/// whatever wind there is at t = 0.
///
/// **Signs** (components/CONVENTIONS.md): {U} East-North-Up, μ counter-clockwise from
/// East, φ > 0 right wing down; a right bank turns clockwise seen from above (μ
/// decreases). μ is wrapped to (−π, π].
///
/// **Attitude.** The point mass has no rotational dynamics: its bank is the `phi` it
/// is given, α follows from C_L = a (α − α_0), pitch θ = γ + α and yaw = μ (small
/// sideslip; θ neglects the bank's cos φ on α).
///
/// Integration: one classic RK4 step per period with the inputs held (their
/// zero-order hold over the step), then μ wrapped. The run stops with an error if V
/// falls below 1 m/s, |γ| passes 80° or the mass reaches 0.
///
/// # Ports
/// Every output is the state at `t_n`; `phi`, `n_z`, `alpha` and `euler` are those
/// given by the controls held over the step that ended at `t_n` (trim, n_z = 1 and
/// φ = 0, before the first update). `velocity` adds the wind held over that step
/// (none before the first update).
///
/// | port | type | unit | rate | feedthrough |
/// |---|---|---|---|---|
/// | in `n_z` | `f64` | `1` | the block's | no (read in update) |
/// | in `phi` | `f64` | `rad` | the block's | no |
/// | in `thrust` | `f64` | `N` | the block's | no |
/// | in `fuel_flow` | `f64` | `kg/s` | the block's | no |
/// | in `wind` (optional, default 0) | `Vec3` | `m/s` | the block's | no |
/// | out `position` | `Vec3` | `m` | the block's | no (the state) |
/// | out `velocity` | `Vec3` | `m/s` | the block's | no (ground velocity) |
/// | out `airspeed` | `f64` | `m/s` | the block's | no |
/// | out `gamma` | `f64` | `rad` | the block's | no (air-relative) |
/// | out `mu` | `f64` | `rad` | the block's | no (air-relative) |
/// | out `phi` | `f64` | `rad` | the block's | no |
/// | out `n_z` | `f64` | `1` | the block's | no (load factor reached) |
/// | out `mass` | `f64` | `kg` | the block's | no |
/// | out `alpha` | `f64` | `rad` | the block's | no |
/// | out `euler` | `Vec3` | `rad` | the block's | no (roll φ, pitch θ, yaw μ) |
/// | out `approach_airspeed` | `f64` | `m/s` | the block's | no (`approach_airspeed_mps`, constant) |
/// | out `wing_span` | `f64` | `m` | the block's | no (`span_m`, constant) |
/// | out `trim_thrust` | `f64` | `N` | the block's | no (constant: the thrust that holds the initial flight, D + m g sin γ at n_z = cos γ; wired to the engine, which starts there) |
///
/// # Example
/// Trimmed level flight: thrust equal to the drag, n_z = 1, wings level.
/// ```
/// # use shipland_framework::{harness::Harness, value::Value};
/// # let registry = shipland_aircraft::registry();
/// let mut h = Harness::new(&registry, "point_mass_aircraft", "(airspeed_mps: 25.0)", 100.0)?;
/// let trim = shipland_aircraft::trim::level(&shipland_aircraft::trim::silver_fox()?, 25.0, 100.0, 10.0, 1.0)?;
/// h.set_input("n_z", Value::F64(1.0))?;
/// h.set_input("thrust", Value::F64(trim.drag_n))?;
/// for _ in 0..1000 {
///     h.step()?;
/// }
/// h.output_only()?; // t = 10 s
/// assert!((h.f64("airspeed")? - 25.0).abs() < 1e-6);
/// # Ok::<(), String>(())
/// ```
pub struct PointMassAircraft {
    aero: Aero,
    approach_airspeed_mps: f64,
    span_m: f64,
    /// The thrust that holds the initial flight (published as `trim_thrust`).
    trim_thrust_n: f64,
    dt: f64,
    state: PointMassState,
    n_z: InputPort<f64>,
    phi: InputPort<f64>,
    thrust: InputPort<f64>,
    fuel_flow: InputPort<f64>,
    wind: InputPort<Vec3>,
    out: Outputs,
}

struct Outputs {
    position: OutputPort<Vec3>,
    velocity: OutputPort<Vec3>,
    airspeed: OutputPort<f64>,
    gamma: OutputPort<f64>,
    mu: OutputPort<f64>,
    phi: OutputPort<f64>,
    n_z: OutputPort<f64>,
    mass: OutputPort<f64>,
    alpha: OutputPort<f64>,
    euler: OutputPort<Vec3>,
    approach_airspeed: OutputPort<f64>,
    wing_span: OutputPort<f64>,
    trim_thrust: OutputPort<f64>,
}

/// The inputs held over one step.
struct Held {
    n_z: f64,
    sin_phi: f64,
    cos_phi: f64,
    thrust_n: f64,
    fuel_flow_kg_s: f64,
    wind: Vec3,
}

/// The air-relative velocity of speed `v`, flight-path angle `gamma`, heading `mu`, in {U}.
pub fn air_velocity(v: f64, gamma: f64, mu: f64) -> Vec3 {
    let (sg, cg) = math::sin_cos(gamma);
    let (sm, cm) = math::sin_cos(mu);
    [v * cg * cm, v * cg * sm, v * sg]
}

/// (V, γ, μ) of an air-relative velocity; `mu_before` is kept when it has no
/// horizontal part.
pub fn speed_and_angles(v: Vec3, mu_before: f64) -> (f64, f64, f64) {
    let horizontal = math::hypot(v[0], v[1]);
    let speed = math::sqrt(horizontal * horizontal + v[2] * v[2]);
    let gamma = math::atan2(v[2], horizontal);
    let mu = if horizontal > 0.0 {
        math::atan2(v[1], v[0])
    } else {
        mu_before
    };
    (speed, gamma, mu)
}

impl Kind for PointMassAircraft {
    const NAME: &'static str = "point_mass_aircraft";
    const SUMMARY: &'static str = "Point-mass UAV (paper eq. 1): air-relative V, gamma, mu; inertial momentum in wind";
    const DEFAULT_RATE_HZ: Option<f64> = Some(100.0);
    type Params = PointMassParams;
    fn defaults() -> String {
        crate::vehicle::section(crate::vehicle::SILVER_FOX, "airframe")
            .unwrap_or_else(|e| unreachable!("the shipped vehicle file: {e}"))
            .to_string()
    }

    fn build(p: PointMassParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        // The schema checked every number against its range (airspeed ≥ the 1 m/s
        // floor, |γ| ≤ 80°); `airframe` checks what relates two of them.
        let aero = airframe(&p)?;
        let mut xi = [0.0; 7];
        xi[X..=Z].copy_from_slice(&p.position_m);
        xi[V] = p.airspeed_mps;
        xi[GAMMA] = p.gamma_deg.to_radians();
        xi[MU] = math::wrap_pi(p.mu_deg.to_radians());
        xi[M] = p.mass_kg;

        let n_z = b.input::<f64>("n_z", "1", "normal load factor asked for (lift / weight)");
        let phi = b.input::<f64>("phi", "rad", "bank angle, positive right wing down");
        let thrust = b.input::<f64>("thrust", "N", "engine thrust, along the velocity");
        let fuel_flow = b.input::<f64>("fuel_flow", "kg/s", "fuel burnt per second");
        let wind = b.optional_input::<Vec3>(
            "wind",
            "m/s",
            "velocity of the air mass in {U} (where it blows to)",
            Value::Vec3([0.0; 3]),
        );
        let out = Outputs {
            position: b.output::<Vec3>("position", "m", "position in {U}"),
            velocity: b.output::<Vec3>("velocity", "m/s", "ground velocity in {U}"),
            airspeed: b.output::<f64>("airspeed", "m/s", "speed relative to the air"),
            gamma: b.output::<f64>("gamma", "rad", "air-relative flight-path angle, positive climbing"),
            mu: b.output::<f64>("mu", "rad", "air-relative heading, counter-clockwise from East"),
            phi: b.output::<f64>("phi", "rad", "bank angle, positive right wing down"),
            n_z: b.output::<f64>("n_z", "1", "normal load factor reached (lift / weight)"),
            mass: b.output::<f64>("mass", "kg", "mass, falling as fuel burns"),
            alpha: b.output::<f64>("alpha", "rad", "angle of attack"),
            euler: b.output::<Vec3>("euler", "rad", "roll φ, pitch θ = γ + α, yaw μ"),
            approach_airspeed: b.output::<f64>(
                "approach_airspeed",
                "m/s",
                "the vehicle's approach airspeed (approach_airspeed_mps)",
            ),
            wing_span: b.output::<f64>("wing_span", "m", "the vehicle's wing span (span_m)"),
            trim_thrust: b.output::<f64>(
                "trim_thrust",
                "N",
                "the thrust that holds the initial flight (drag + m g sin γ at n_z = cos γ): the engine's start",
            ),
        };
        let (sg, cg) = math::sin_cos(xi[GAMMA]);
        let trim_thrust_n = aero.forces(cg, xi[M], aero::isa_density(xi[Z]), xi[V]).drag_n + xi[M] * G * sg;
        Ok(Box::new(PointMassAircraft {
            aero,
            approach_airspeed_mps: p.approach_airspeed_mps,
            span_m: p.span_m,
            trim_thrust_n,
            dt: b.dt_s(),
            state: PointMassState {
                xi,
                wind: None,
                n_z_cmd: 1.0,
                phi: 0.0,
            },
            n_z,
            phi,
            thrust,
            fuel_flow,
            wind,
            out,
        }))
    }
}

/// The aerodynamics of the airframe part of `p`, refused when C_Lmin is more than
/// ten times C_Lmax in size or the approach airspeed is not above the level stall
/// speed at sea level. Each number is taken as the kind's schema admits it
/// (the kind checks them before `build`; the shipped files are in range).
pub fn airframe(p: &PointMassParams) -> Result<Aero, String> {
    if p.cl_min < -10.0 * p.cl_max {
        return Err(format!(
            "cl_min ({}) must be at least -10 × cl_max ({}); the most negative lift coefficient, at the inverted stall",
            p.cl_min,
            -10.0 * p.cl_max
        ));
    }
    let stall_mps = math::sqrt(2.0 * p.mass_kg * G / (aero::RHO0 * p.wing_area_m2 * p.cl_max));
    if p.approach_airspeed_mps <= stall_mps {
        return Err(format!(
            "approach_airspeed_mps ({}) must be above the level stall speed at sea level, {stall_mps:.2} m/s \
             (√(2 m g / (ρ0 S C_Lmax)) from mass_kg, wing_area_m2 and cl_max)",
            p.approach_airspeed_mps
        ));
    }
    Ok(Aero {
        wing_area_m2: p.wing_area_m2,
        cd0: p.cd0,
        k_induced: p.k_induced,
        cl_max: p.cl_max,
        cl_min: p.cl_min,
        cl_alpha_per_rad: p.cl_alpha_per_rad,
        alpha_zero_lift_rad: p.alpha_zero_lift_deg.to_radians(),
    })
}

impl PointMassAircraft {
    /// ξ̇ for state `xi` under the held inputs `u`.
    #[inline]
    fn derivative(&self, xi: &[f64; 7], u: &Held) -> [f64; 7] {
        let (v, gamma, mass) = (xi[V], xi[GAMMA], xi[M]);
        let f = self.aero.forces(u.n_z, mass, aero::isa_density(xi[Z]), v);
        let (sg, cg) = math::sin_cos(gamma);
        let (sm, cm) = math::sin_cos(xi[MU]);
        [
            v * cg * cm + u.wind[0],
            v * cg * sm + u.wind[1],
            v * sg + u.wind[2],
            (u.thrust_n - f.drag_n) / mass - G * sg,
            (f.lift_n * u.cos_phi / mass - G * cg) / v,
            -f.lift_n * u.sin_phi / (mass * v * cg),
            -u.fuel_flow_kg_s,
        ]
    }

    /// One RK4 step of length `self.dt` under held inputs `u`.
    fn rk4(&self, u: &Held) -> [f64; 7] {
        let xi = self.state.xi;
        let h = self.dt;
        let shifted = |k: &[f64; 7], c: f64| -> [f64; 7] { std::array::from_fn(|i| xi[i] + c * k[i]) };
        let k1 = self.derivative(&xi, u);
        let k2 = self.derivative(&shifted(&k1, 0.5 * h), u);
        let k3 = self.derivative(&shifted(&k2, 0.5 * h), u);
        let k4 = self.derivative(&shifted(&k3, h), u);
        std::array::from_fn(|i| xi[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    }

    /// Refuses a state the equations cannot carry on from.
    fn check_state(xi: &[f64; 7]) -> Result<(), StepError> {
        if xi[V].is_nan() || xi[V] < AIRSPEED_FLOOR_MPS {
            return Err(StepError(format!(
                "airspeed fell to {} m/s (below {AIRSPEED_FLOOR_MPS} m/s): the point-mass model needs forward \
                 flight; check the thrust and n_z it is given",
                xi[V]
            )));
        }
        if xi[GAMMA].is_nan() || xi[GAMMA].abs() > GAMMA_LIMIT_DEG.to_radians() {
            return Err(StepError(format!(
                "flight-path angle reached {:.1} deg (beyond ±{GAMMA_LIMIT_DEG} deg): the heading is undefined in \
                 vertical flight; check the n_z it is given",
                xi[GAMMA].to_degrees()
            )));
        }
        if xi[M].is_nan() || xi[M] <= 0.0 {
            return Err(StepError(format!(
                "mass fell to {} kg: more fuel burnt than the aircraft weighs; check fuel_flow",
                xi[M]
            )));
        }
        Ok(())
    }
}

impl Component for PointMassAircraft {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let s = &self.state;
        let xi = &s.xi;
        let air = air_velocity(xi[V], xi[GAMMA], xi[MU]);
        let w = s.wind.unwrap_or([0.0; 3]);
        let f = self.aero.forces(s.n_z_cmd, xi[M], aero::isa_density(xi[Z]), xi[V]);
        let o = &self.out;
        ctx.set(o.position, [xi[X], xi[Y], xi[Z]]);
        ctx.set(o.velocity, [air[0] + w[0], air[1] + w[1], air[2] + w[2]]);
        ctx.set(o.airspeed, xi[V]);
        ctx.set(o.gamma, xi[GAMMA]);
        ctx.set(o.mu, xi[MU]);
        ctx.set(o.phi, s.phi);
        ctx.set(o.n_z, f.lift_n / (xi[M] * G));
        ctx.set(o.mass, xi[M]);
        ctx.set(o.alpha, f.alpha_rad);
        ctx.set(o.euler, [s.phi, xi[GAMMA] + f.alpha_rad, xi[MU]]);
        ctx.set(o.approach_airspeed, self.approach_airspeed_mps);
        ctx.set(o.wing_span, self.span_m);
        ctx.set(o.trim_thrust, self.trim_thrust_n);
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        let wind = ctx.input(self.wind);
        let phi = ctx.input(self.phi);
        let (sin_phi, cos_phi) = math::sin_cos(phi);
        let held = Held {
            n_z: ctx.input(self.n_z),
            sin_phi,
            cos_phi,
            thrust_n: ctx.input(self.thrust),
            fuel_flow_kg_s: ctx.input(self.fuel_flow),
            wind,
        };
        // A change of wind at t_n: the ground velocity is kept (momentum), the
        // air-relative velocity jumps by the change.
        if let Some(before) = self.state.wind.filter(|w| *w != wind) {
            let xi = &mut self.state.xi;
            let air = air_velocity(xi[V], xi[GAMMA], xi[MU]);
            let rel = std::array::from_fn(|i| air[i] + before[i] - wind[i]);
            (xi[V], xi[GAMMA], xi[MU]) = speed_and_angles(rel, xi[MU]);
        }
        self.state.wind = Some(wind);
        Self::check_state(&self.state.xi)?;
        let mut next = self.rk4(&held);
        next[MU] = math::wrap_pi(next[MU]);
        Self::check_state(&next)?;
        self.state.xi = next;
        self.state.n_z_cmd = held.n_z;
        self.state.phi = phi;
        Ok(())
    }

    shipland_framework::state_in_field!(state);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trim;
    use shipland_framework::harness::Harness;

    const DT: f64 = 0.01;

    fn bench(params: &str) -> Harness {
        Harness::new(&crate::registry(), "point_mass_aircraft", params, 100.0).unwrap()
    }

    fn set(h: &mut Harness, n_z: f64, phi: f64, thrust: f64, fuel_flow: f64) {
        h.set_input("n_z", Value::F64(n_z)).unwrap();
        h.set_input("phi", Value::F64(phi)).unwrap();
        h.set_input("thrust", Value::F64(thrust)).unwrap();
        h.set_input("fuel_flow", Value::F64(fuel_flow)).unwrap();
    }

    fn vec3(h: &Harness, name: &str) -> Vec3 {
        match h.output(name).unwrap() {
            Value::Vec3(v) => *v,
            v => panic!("{name} is {v:?}"),
        }
    }

    /// Steps `n` times, then refreshes the outputs (they then show t = n · dt).
    fn run(h: &mut Harness, n: usize) {
        for _ in 0..n {
            h.step().unwrap();
        }
        h.output_only().unwrap();
    }

    #[test]
    fn a_coordinated_turn_turns_at_g_tan_phi_over_v_the_right_way() {
        let af = trim::silver_fox().unwrap();
        let (v, z) = (25.0, 100.0);
        for phi_deg in [30.0_f64, -30.0] {
            let phi = phi_deg.to_radians();
            let n_z = 1.0 / math::cos(phi);
            let t = trim::level(&af, v, z, 10.0, n_z).unwrap();
            let mut h = bench("()");
            set(&mut h, n_z, phi, t.drag_n, 0.0);
            h.step().unwrap(); // the first step takes up the controls
            h.output_only().unwrap();
            let mu0 = h.f64("mu").unwrap();
            // 5 s: a quarter of a circle at 0.39 rad/s, no wrap of μ on the way.
            run(&mut h, 500);
            let rate = (h.f64("mu").unwrap() - mu0) / 5.0;
            let want = -G * math::tan(phi) / v;
            assert!(
                ((rate - want) / want).abs() < 0.01,
                "bank {phi_deg}°: μ̇ = {rate}, want −g tan φ / V = {want}"
            );
            // Right bank (φ > 0): μ decreases, clockwise seen from above.
            assert_eq!(rate < 0.0, phi > 0.0, "bank {phi_deg}°: μ̇ = {rate}");
            // The turn is level and at constant speed (the trim holds), to 1 mm and 1 mm/s.
            assert!((h.f64("airspeed").unwrap() - v).abs() < 1e-3);
            assert!((vec3(&h, "position")[2] - z).abs() < 1e-3);
        }
    }

    #[test]
    fn a_turn_at_30_degrees_has_the_radius_v2_over_g_tan_phi() {
        // Fly a whole circle and measure its diameter from the ground track: the
        // largest distance from the start point. R = V² / (g tan φ) = 110.4 m at
        // 25 m/s; the 10 ms sampling of the track misses at most V dt = 0.25 m of
        // arc, well inside the 1 % (1.1 m) asked of the turn.
        let af = trim::silver_fox().unwrap();
        let (v, phi) = (25.0, 30.0_f64.to_radians());
        let n_z = 1.0 / math::cos(phi);
        let t = trim::level(&af, v, 100.0, 10.0, n_z).unwrap();
        let mut h = bench("()");
        set(&mut h, n_z, phi, t.drag_n, 0.0);
        h.output_only().unwrap();
        let p0 = vec3(&h, "position");
        let mut diameter: f64 = 0.0;
        let mut lowest_y = f64::INFINITY;
        for _ in 0..2000 {
            h.step().unwrap();
            h.output_only().unwrap();
            let p = vec3(&h, "position");
            diameter = diameter.max(math::hypot(p[0] - p0[0], p[1] - p0[1]));
            lowest_y = lowest_y.min(p[1]);
        }
        let want = v * v / (G * math::tan(phi));
        assert!(
            (diameter / 2.0 - want).abs() < 0.01 * want,
            "R = {}, want {want}",
            diameter / 2.0
        );
        // Flying East and turning right, the circle lies to the South of the start.
        assert!(lowest_y < p0[1] - 1.9 * want, "lowest y {lowest_y}");
    }

    #[test]
    fn a_wind_step_changes_the_airspeed_at_once_and_the_ground_speed_gradually() {
        let af = trim::silver_fox().unwrap();
        let t = trim::level(&af, 25.0, 100.0, 10.0, 1.0).unwrap();
        let mut h = bench("()");
        set(&mut h, 1.0, 0.0, t.drag_n, 0.0);
        run(&mut h, 100);
        let v_before = vec3(&h, "velocity");
        // A 5 m/s headwind (the air moves West) arrives at t = 1 s.
        h.set_input("wind", Value::Vec3([-5.0, 0.0, 0.0])).unwrap();
        run(&mut h, 1);
        let v_after = vec3(&h, "velocity");
        // Over this one step the ground velocity changes only by what the forces
        // give: along track (T − D(30 m/s)) / m · dt, the lift still balancing the
        // weight (n_z = 1, γ = 0). Within the step V changes by 0.003 m/s and D by
        // < 0.01 %: 1 % covers it.
        let aero = airframe(&af).unwrap();
        let d30 = aero.forces(1.0, 10.0, aero::isa_density(100.0), 30.0).drag_n;
        let want = (t.drag_n - d30) / 10.0 * DT;
        let dv = v_after[0] - v_before[0];
        assert!((dv - want).abs() < 0.01 * want.abs(), "Δv_ground = {dv}, want {want}");
        assert!(v_after[1].abs() < 1e-12 && v_after[2].abs() < 1e-9, "{v_after:?}");
        // The airspeed took the whole 5 m/s at once (less the same force's share).
        let airspeed = h.f64("airspeed").unwrap();
        assert!(
            (airspeed - (30.0 + want)).abs() < 0.01 * want.abs(),
            "airspeed {airspeed}"
        );
        // Gradually afterwards: over the next second the ground speed has not yet
        // moved by a tenth of the gust (the drag excess decelerates at ≈ 0.28 m/s²).
        run(&mut h, 100);
        let v_later = vec3(&h, "velocity");
        assert!((v_later[0] - v_before[0]).abs() < 0.5, "{v_later:?}");
        assert!(
            v_later[0] < v_after[0],
            "the headwind's extra drag slows the ground speed"
        );
    }

    #[test]
    fn in_a_steady_wind_the_ground_track_is_the_air_track_plus_the_wind() {
        // The same aircraft and controls, in still air and in a steady horizontal
        // wind present from t = 0: the air-relative motion is the same (the wind
        // changes neither the forces nor, being horizontal, the density), and the
        // ground track differs by W t. Only rounding separates them: each of the n
        // RK4 steps rounds the position's sum (≤ 4 ε |x|), |x| ≤ 2 km here.
        let af = trim::silver_fox().unwrap();
        let phi = 20.0_f64.to_radians();
        let n_z = 1.0 / math::cos(phi);
        let t = trim::level(&af, 25.0, 100.0, 10.0, n_z).unwrap();
        let wind = [3.0, -4.0, 0.0];
        let mut still = bench("()");
        let mut windy = bench("()");
        for h in [&mut still, &mut windy] {
            set(h, n_z, phi, t.drag_n + 1.0, 0.0002);
        }
        windy.set_input("wind", Value::Vec3(wind)).unwrap();
        let n = 3000;
        run(&mut still, n);
        run(&mut windy, n);
        for port in ["airspeed", "gamma", "mu", "mass"] {
            assert_eq!(still.f64(port).unwrap(), windy.f64(port).unwrap(), "{port}");
        }
        let (ps, pw) = (vec3(&still, "position"), vec3(&windy, "position"));
        let time = n as f64 * DT;
        let tol = 4.0 * n as f64 * f64::EPSILON * 2000.0;
        for i in 0..3 {
            let d = pw[i] - ps[i] - wind[i] * time;
            assert!(d.abs() < tol, "axis {i}: {d} (tolerance {tol:e})");
        }
        let (vs, vw) = (vec3(&still, "velocity"), vec3(&windy, "velocity"));
        for i in 0..3 {
            assert!((vw[i] - vs[i] - wind[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn engine_off_the_glide_angle_is_the_polar_s_lift_to_drag() {
        // Engine off, n_z held: the aircraft settles into a steady glide at the speed
        // where the polar's D/L matches its path: tan γ = −D/L = −C_D/C_L, with C_L =
        // n_z m g / (q S) at the speed and height it reaches. With the load factor
        // commanded, γ̇ = (g/V)(n_z − cos γ) settles γ on its own (time constant
        // V/(g |sin γ|) ≈ 30 s) and V follows with V̇ = −D/m − g sin γ (≈ 10 s): after
        // 300 s, e^(−10) of the start is left. The glide is only quasi-steady: ρ
        // grows as it sinks, so V falls at V̇ ≈ −V ż/(2 H_ρ), H_ρ = T0/(4.256 L) =
        // 10.4 km: V̇/(g sin γ) ≈ V²/(2 H_ρ g) = 2e-3 at 20 m/s. So tan γ matches
        // −C_D/C_L to 0.5 % (2.5 × the density term).
        let af = trim::silver_fox().unwrap();
        let aero = airframe(&af).unwrap();
        for n_z in [0.998, 0.995] {
            let mut h = bench("(position_m: (0.0, 0.0, 1500.0), airspeed_mps: 22.0)");
            set(&mut h, n_z, 0.0, 0.0, 0.0);
            run(&mut h, 30_000);
            let (v, gamma, z) = (
                h.f64("airspeed").unwrap(),
                h.f64("gamma").unwrap(),
                vec3(&h, "position")[2],
            );
            let qs = 0.5 * aero::isa_density(z) * v * v * aero.wing_area_m2;
            let cl = n_z * 10.0 * G / qs;
            let want = -aero.cd(cl) / cl;
            let got = math::tan(gamma);
            assert!(
                ((got - want) / want).abs() < 5e-3,
                "n_z {n_z}: tan γ = {got}, −C_D/C_L = {want}"
            );
            assert!(z > 100.0, "still airborne: z = {z}");
        }
    }

    #[test]
    fn the_mass_falls_by_the_fuel_burnt() {
        // ṁ = −fuel_flow, held over each step: RK4 integrates a constant exactly, so
        // the mass falls by Σ fuel_flow dt to rounding (n steps of ≤ 1 ulp of 10 kg).
        let mut h = bench("()");
        set(&mut h, 1.0, 0.0, 9.4, 0.0);
        let flows = [0.0005, 0.0002, 0.0004];
        let mut burnt = 0.0;
        for (k, f) in flows.iter().enumerate() {
            h.set_input("fuel_flow", Value::F64(*f)).unwrap();
            run(&mut h, 1000 * (k + 1));
            burnt += f * DT * (1000 * (k + 1)) as f64;
        }
        let lost = 10.0 - h.f64("mass").unwrap();
        assert!(
            (lost - burnt).abs() < 6000.0 * 2.0 * f64::EPSILON * 10.0,
            "lost {lost}, burnt {burnt}"
        );
    }

    #[test]
    fn beyond_cl_max_the_lift_saturates_and_the_pull_up_is_weaker() {
        // At 20 m/s, C_Lmax q S = 1.2 · ½ · 1.2133 · 400 · 0.58 = 168.9 N: n_z 2.5
        // (245 N) is out of reach; the aircraft pulls up at the n_z it reaches,
        // γ̇ = (g / V)(n_reached − 1).
        let mut h = bench("(airspeed_mps: 20.0)");
        set(&mut h, 2.5, 0.0, 10.0, 0.0);
        run(&mut h, 1);
        let qs = 0.5 * aero::isa_density(100.0) * 400.0 * 0.58;
        let reached = h.f64("n_z").unwrap();
        assert!(reached < 2.5);
        // Within a step the height changes by < 1 mm and V by ≈ 0.1 m/s: the lift
        // limit moves by 1 %; the first step's n_z matches C_Lmax q S / m g to that.
        assert!((reached - 1.2 * qs / (10.0 * G)).abs() < 0.01 * reached, "{reached}");
        let gamma_rate = h.f64("gamma").unwrap() / DT;
        let want = G / 20.0 * (reached - 1.0);
        assert!((gamma_rate - want).abs() < 0.02 * want, "γ̇ = {gamma_rate}, want {want}");
        assert!((h.f64("alpha").unwrap() - ((-2.0_f64).to_radians() + 1.2 / 5.23)).abs() < 1e-12);
        let e = vec3(&h, "euler");
        assert_eq!(e[1], h.f64("gamma").unwrap() + h.f64("alpha").unwrap());
    }

    #[test]
    fn a_stall_or_a_loop_stops_the_run_with_a_clear_error() {
        // Nearly vertical at 3 m/s: ballistic (the wing gives < 4 N), the speed falls
        // toward its horizontal part, 3 cos 80° = 0.5 m/s, below the 1 m/s floor.
        let mut h = bench("(airspeed_mps: 3.0, gamma_deg: 80.0)");
        set(&mut h, 0.0, 0.0, 0.0, 0.0);
        let err = (0..100).find_map(|_| h.step().err()).unwrap();
        assert!(
            err.starts_with("airspeed fell to ")
                && err.ends_with(
                    "m/s (below 1 m/s): the point-mass model needs forward flight; check the thrust and n_z it is \
                     given"
                ),
            "{err}"
        );
        // A 2.5 g pull-up at 25 m/s loops: γ passes 80° within a second.
        let mut h = bench("()");
        set(&mut h, 2.5, 0.0, 40.0, 0.0);
        let err = (0..300).find_map(|_| h.step().err()).unwrap();
        assert!(err.starts_with("flight-path angle reached 8"), "{err}");
        assert!(
            err.ends_with(
                "deg (beyond ±80 deg): the heading is undefined in vertical flight; check the n_z it is given"
            ),
            "{err}"
        );
    }

    #[test]
    fn bad_parameters_are_refused_by_name() {
        let reg = crate::registry();
        let cases = [
            (
                "(mass_kg: -1.0)",
                "mass_kg must be within [0.01, 1000] kg (got -1); mass at t = 0, airframe and fuel",
            ),
            (
                "(gamma_deg: 85.0)",
                "gamma_deg must be within [-80, 80] deg (got 85); air-relative flight-path angle γ at t = 0",
            ),
            (
                "(airspeed_mps: 0.5)",
                "airspeed_mps must be within [1, 150] m/s (got 0.5); airspeed at t = 0",
            ),
            (
                "(cl_min: 0.5)",
                "cl_min must be within [-3, 0] (got 0.5); most negative lift coefficient C_Lmin, at the inverted stall",
            ),
            (
                "(approach_airspeed_mps: 15.0)",
                "approach_airspeed_mps (15) must be above the level stall speed at sea level, 15.17 m/s \
                 (√(2 m g / (ρ0 S C_Lmax)) from mass_kg, wing_area_m2 and cl_max)",
            ),
            (
                "(cl_max: 0.1, cl_min: -2.0)",
                "cl_min (-2) must be at least -10 × cl_max (-1); the most negative lift coefficient, at the inverted \
                 stall",
            ),
        ];
        for (params, want) in cases {
            let err = Harness::new(&reg, "point_mass_aircraft", params, 100.0).err().unwrap();
            assert_eq!(err, want, "{params}");
        }
        let err = Harness::new(&reg, "point_mass_aircraft", "(wing_span_m: 2.4)", 100.0)
            .err()
            .unwrap();
        assert_eq!(
            err,
            "unknown parameter `wing_span_m`; did you mean `span_m` or `wing_area_m2`?"
        );
    }

    #[test]
    fn it_publishes_its_approach_airspeed_and_span_at_every_step() {
        // The vehicle's own figures (models/vehicles/silver_fox.ron), for the ground
        // station and the net: constant outputs, given before the first update too.
        let mut h = bench("()");
        for k in 0..3 {
            if k > 0 {
                set(&mut h, 1.0, 0.0, 10.0, 0.0);
                h.step().unwrap();
            }
            h.output_only().unwrap();
            assert_eq!(h.f64("approach_airspeed").unwrap(), 20.0);
            assert_eq!(h.f64("wing_span").unwrap(), 2.4);
        }
        let mut h = bench("(approach_airspeed_mps: 31.5, span_m: 3.1)");
        h.output_only().unwrap();
        assert_eq!(h.f64("approach_airspeed").unwrap(), 31.5);
        assert_eq!(h.f64("wing_span").unwrap(), 3.1);
    }

    #[test]
    fn a_restored_state_resumes_bit_for_bit() {
        let mut a = bench("()");
        set(&mut a, 1.1, 0.2, 12.0, 0.0003);
        a.set_input("wind", Value::Vec3([1.0, 2.0, 0.5])).unwrap();
        run(&mut a, 37);
        let saved = a.save_state().unwrap();
        let mut b = bench("()");
        b.load_state(&saved).unwrap();
        set(&mut b, 1.1, 0.2, 12.0, 0.0003);
        b.set_input("wind", Value::Vec3([1.0, 2.0, 0.5])).unwrap();
        run(&mut a, 50);
        run(&mut b, 50);
        assert_eq!(a.component_state().unwrap(), b.component_state().unwrap());
        assert_eq!(vec3(&a, "velocity"), vec3(&b, "velocity"));
    }
}

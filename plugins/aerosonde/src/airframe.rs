//! `aerosonde_airframe`: the Aerosonde UAV as a rigid body with six degrees of
//! freedom (Beard & McLain, *Small Unmanned Aircraft*, 2012, ch. 3, 4 and app. E),
//! its servos and its engine.
//!
//! Calls: `output` writes the state at `t_n` (it reads no input, so the airframe
//! breaks every loop it is in: autopilot, wind, sensors); `update` takes the
//! commands, the wind and the cut at `t_n`, integrates the equations of motion over
//! the period with one fixed step of classic RK4, the surfaces, the throttle and the
//! wind held (zero-order hold), renormalises the quaternion, then moves the servos
//! and the engine toward the commands of `t_n` by their exact first-order step.

use crate::forces::{self, Controls};
use crate::params::{AerosondeAirframeParams, StallResponse};
use crate::rigid_body::{self, Body, Held, Inertia, RATE, State, VEL};
use crate::trim;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use shipland_framework::component::{
    Builder, Component, FinishCtx, InputPort, OutputCtx, OutputPort, StepError, UpdateCtx, Vec3,
};
use shipland_framework::math;
use shipland_framework::registry::Kind;
use shipland_framework::value::Value;

/// Below this airspeed the model refuses to go on (its dimensionless rates divide by Va).
const AIRSPEED_FLOOR_MPS: f64 = 1.0;

/// Indices of the servo state: elevator, aileron, rudder (rad), throttle (0…1).
const E: usize = 0;
const A: usize = 1;
const R: usize = 2;
const T: usize = 3;

/// What the airframe remembers between steps.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
struct AirframeState {
    /// (p_n, p_e, p_d, u, v, w, e0, e1, e2, e3, p, q, r): position NED [m], inertial
    /// velocity in body axes [m/s], body-to-NED quaternion, body rates [rad/s].
    x: State,
    /// Where the servos are: δe, δa, δr [rad], and the engine's throttle δt [1].
    servo: [f64; 4],
    /// The wind held over the last step, {U} [m/s] (`None` before the first update).
    wind: Option<Vec3>,
    /// Whether the engine has been cut (it does not restart).
    engine_stopped: bool,
    /// Time spent beyond `alpha_max_deg`, s.
    stall_time_s: f64,
    /// The largest angle of attack reached, rad.
    alpha_peak: f64,
}

/// Kind `aerosonde_airframe`: the Aerosonde, six degrees of freedom.
///
/// # Model
/// The rigid-body equations of the book's chapter 3 in the body frame, the attitude
/// a unit quaternion (the crate's `rigid_body.rs`); gravity, and the forces and moments
/// of chapter 4 with the coefficients of appendix E: the blended lift past stall
/// (eq. 4.9), the quadratic drag (eq. 4.11), the lateral forces and moments linear in
/// β, the rates and the surfaces, the simple propeller while the engine runs and
/// the drag of its stopped blades after the cut (`forces.rs`); ISA
/// density at the height.
///
/// **Wind.** Momentum is inertial: the state holds the velocity relative to the
/// ground, and the loads see the air-relative velocity v_b − Rᵀ W, W the wind held
/// over the step. A gust changes airspeed, α and β at once and moves the aircraft
/// only through the loads it makes. The initial conditions are air-relative, in
/// whatever wind there is at t = 0: the first update adds that wind to the ground
/// velocity.
///
/// **Servos.** Elevator, aileron and rudder follow their commands, clamped to
/// ±`servos.limit_deg`, through a first-order lag `servos.tau_s` with a rate limit
/// `servos.rate_max_deg_s`: δ ← δ + clamp((δ_c − δ)(1 − e^(−dt/τ)), ±rate · dt),
/// exact for the lag at any step. The throttle δt, clamped to [0, 1], reaches the
/// engine through the lag `servos.throttle_tau_s` (exact). The surfaces and throttle
/// act from where the servos are at `t_n`, held over the step.
///
/// **Cut.** When `cut` is true at an update the engine stops for good (as the
/// `engine` kind: it does not restart if `cut` falls again): from that update on its
/// throttle falls to 0 through the engine lag, whatever is commanded (the
/// `throttle` port shows it; it no longer acts), and the propeller is stopped from that update on: its
/// force is no longer the book's powered model (which at δt = 0 would brake like a
/// solid disc, −½ ρ S_prop Va²) but the drag of its blades, ½ ρ Va² C_D,blade
/// A_blades along −(air-relative velocity) (`propeller.blade_area_m2`,
/// `propeller.cd_blade_stopped`; `forces.rs`). The spin-down, a fraction of a
/// second, is neglected.
///
/// **Stall.** The book's blended lift keeps rising to α ≈ 24° (C_L ≈ 1.63); a real
/// wing of this kind stalls near 15°. Beyond `alpha_max_deg` (15°) the model is out
/// of its range: `stalled` is true, and with `stall_response: Flag` it flies on with
/// the book's curve (the run's summary reports `stall.time_s`, the time spent beyond,
/// and `stall.alpha_peak_deg`); with `Stop` the run stops with an error. The level
/// stall speed this implies is ≈ 17.5 m/s at 100 m (`trim.rs`).
///
/// **Start.** The airframe starts trimmed in straight flight at `airspeed_mps`,
/// `gamma_deg`, heading `mu_deg`, wings level, at `position_m`: α, δe, δt (and δa, δr,
/// zero here) are computed in `build` (`trim::straight`), the servos start
/// there, and an unconnected command input holds its trim value. A start below the
/// stall speed, or one the throttle cannot hold, is refused.
///
/// **Signs** (components/CONVENTIONS.md at the ports): {U} East-North-Up; euler is
/// (roll φ > 0 right wing down, pitch θ > 0 nose up, yaw μ counter-clockwise from
/// East, wrapped to (−π, π]); `body_rates` are the book's (p, q, r) about body x
/// forward, y right, z down (r > 0: nose right, μ decreasing). Surfaces as the book:
/// δe > 0 trailing edge down (nose down), δa > 0 rolls right wing down, δr > 0 yaws
/// the nose left (C_nδr < 0).
///
/// Integration: one classic RK4 step per period (100 Hz by default), the quaternion
/// renormalised after it. The run stops with an error if the airspeed falls below
/// 1 m/s or the state stops being finite.
///
/// # Ports
/// Every output is the state at `t_n`; the air-relative ones (`airspeed`, `alpha`,
/// `beta`, `gamma`) use the wind held over the step that ended at `t_n` (none before
/// the first update).
///
/// | port | type | unit | rate | feedthrough |
/// |---|---|---|---|---|
/// | in `delta_e` (optional, the trim) | `f64` | `rad` | the block's | no (read in update) |
/// | in `delta_a` (optional, the trim) | `f64` | `rad` | the block's | no |
/// | in `delta_r` (optional, the trim) | `f64` | `rad` | the block's | no |
/// | in `delta_t` (optional, the trim) | `f64` | `1` | the block's | no |
/// | in `wind` (optional, 0) | `Vec3` | `m/s` | the block's | no |
/// | in `cut` (optional, false) | `bool` | `1` | the block's | no |
/// | out `position` | `Vec3` | `m` | the block's | no (the state, {U}) |
/// | out `velocity` | `Vec3` | `m/s` | the block's | no (ground velocity, {U}) |
/// | out `airspeed` | `f64` | `m/s` | the block's | no |
/// | out `euler` | `Vec3` | `rad` | the block's | no (roll φ, pitch θ, yaw μ) |
/// | out `body_rates` | `Vec3` | `rad/s` | the block's | no (p, q, r) |
/// | out `alpha` | `f64` | `rad` | the block's | no |
/// | out `beta` | `f64` | `rad` | the block's | no |
/// | out `gamma` | `f64` | `rad` | the block's | no (air-relative flight-path angle) |
/// | out `surfaces` | `Vec3` | `rad` | the block's | no (δe, δa, δr where the servos are) |
/// | out `throttle` | `f64` | `1` | the block's | no (δt where the engine is) |
/// | out `stalled` | `bool` | `1` | the block's | no (α > `alpha_max_deg`) |
/// | out `approach_airspeed` | `f64` | `m/s` | the block's | no (`approach_airspeed_mps`, constant) |
/// | out `wing_span` | `f64` | `m` | the block's | no (`span_m`, constant) |
///
/// # Example
/// Left alone, the airframe holds its trim: level flight at 25 m/s.
/// ```
/// # use shipland_framework::{harness::Harness, registry::Registry};
/// let mut registry = Registry::new();
/// shipland_aerosonde::register(&mut registry);
/// let mut h = Harness::new(&registry, "aerosonde_airframe", "(airspeed_mps: 25.0)", 100.0)?;
/// for _ in 0..1000 {
///     h.step()?;
/// }
/// h.output_only()?; // t = 10 s
/// assert!((h.f64("airspeed")? - 25.0).abs() < 1e-3);
/// assert!((h.vec3("position")?[2] - 100.0).abs() < 1e-2);
/// # Ok::<(), String>(())
/// ```
pub struct AerosondeAirframe {
    p: AerosondeAirframeParams,
    inertia: Inertia,
    dt: f64,
    /// 1 − e^(−dt/τ) of the surface servos.
    servo_gain: f64,
    /// The most a surface moves in one step, rad.
    servo_step: f64,
    /// e^(−dt/τ_t) of the engine.
    throttle_decay: f64,
    surface_limit: f64,
    alpha_max: f64,
    state: AirframeState,
    inputs: Inputs,
    out: Outputs,
}

struct Inputs {
    delta_e: InputPort<f64>,
    delta_a: InputPort<f64>,
    delta_r: InputPort<f64>,
    delta_t: InputPort<f64>,
    wind: InputPort<Vec3>,
    cut: InputPort<bool>,
}

struct Outputs {
    position: OutputPort<Vec3>,
    velocity: OutputPort<Vec3>,
    airspeed: OutputPort<f64>,
    euler: OutputPort<Vec3>,
    body_rates: OutputPort<Vec3>,
    alpha: OutputPort<f64>,
    beta: OutputPort<f64>,
    gamma: OutputPort<f64>,
    surfaces: OutputPort<Vec3>,
    throttle: OutputPort<f64>,
    stalled: OutputPort<bool>,
    approach_airspeed: OutputPort<f64>,
    wing_span: OutputPort<f64>,
}

impl Kind for AerosondeAirframe {
    const NAME: &'static str = "aerosonde_airframe";
    const SUMMARY: &'static str =
        "Aerosonde UAV, six degrees of freedom (Beard & McLain): quaternion rigid body, servos, engine, stall flag";
    const DEFAULT_RATE_HZ: Option<f64> = Some(100.0);
    type Params = AerosondeAirframeParams;
    fn defaults() -> String {
        crate::params::shipped_section("airframe")
    }

    fn build(p: AerosondeAirframeParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        // The schema checked every number against its range; what relates several of
        // them is checked here: the inertia tensor, the approach airspeed against the
        // stall, and that the start trims.
        let inertia = Inertia::new(&p)?;
        trim::check_approach(&p)?;
        let gamma = p.gamma_deg.to_radians();
        let t = trim::straight(&p, p.airspeed_mps, p.position_m[2], gamma)
            .map_err(|e| format!("airspeed_mps {}, gamma_deg {}: {e}", p.airspeed_mps, p.gamma_deg))?;
        let psi = math::FRAC_PI_2 - p.mu_deg.to_radians();
        let e = rigid_body::quaternion_of_euler(0.0, t.theta, psi);
        let (sa, ca) = math::sin_cos(t.alpha);
        let ned = rigid_body::u_to_ned(p.position_m);
        let va = p.airspeed_mps;
        let x: State = [
            ned.x,
            ned.y,
            ned.z,
            va * ca,
            0.0,
            va * sa,
            e.w,
            e.i,
            e.j,
            e.k,
            0.0,
            0.0,
            0.0,
        ];
        let trimmed = |name: &str, unit: &str, what: &str, v: f64, b: &mut Builder| {
            b.optional_input::<f64>(name, unit, what, Value::F64(v))
        };
        let inputs = Inputs {
            delta_e: trimmed(
                "delta_e",
                "rad",
                "elevator command, positive trailing edge down",
                t.delta_e,
                b,
            ),
            delta_a: trimmed("delta_a", "rad", "aileron command, positive rolls right", t.delta_a, b),
            delta_r: trimmed(
                "delta_r",
                "rad",
                "rudder command, positive yaws the nose left",
                t.delta_r,
                b,
            ),
            delta_t: trimmed("delta_t", "1", "throttle command, 0…1", t.delta_t, b),
            wind: b.optional_input::<Vec3>(
                "wind",
                "m/s",
                "velocity of the air mass in {U} (where it blows to)",
                Value::Vec3([0.0; 3]),
            ),
            cut: b.optional_input::<bool>("cut", "1", "engine cut: stops the engine for good", Value::Bool(false)),
        };
        let out = Outputs {
            position: b.output::<Vec3>("position", "m", "position in {U}"),
            velocity: b.output::<Vec3>("velocity", "m/s", "ground velocity in {U}"),
            airspeed: b.output::<f64>("airspeed", "m/s", "speed relative to the air"),
            euler: b.output::<Vec3>("euler", "rad", "roll φ, pitch θ, yaw μ (counter-clockwise from East)"),
            body_rates: b.output::<Vec3>("body_rates", "rad/s", "p, q, r about body x forward, y right, z down"),
            alpha: b.output::<f64>("alpha", "rad", "angle of attack"),
            beta: b.output::<f64>("beta", "rad", "sideslip, positive with the air from the right"),
            gamma: b.output::<f64>("gamma", "rad", "air-relative flight-path angle, positive climbing"),
            surfaces: b.output::<Vec3>("surfaces", "rad", "elevator, aileron, rudder where the servos are"),
            throttle: b.output::<f64>("throttle", "1", "throttle where the engine is"),
            stalled: b.output::<bool>("stalled", "1", "angle of attack beyond alpha_max_deg"),
            approach_airspeed: b.output::<f64>(
                "approach_airspeed",
                "m/s",
                "the vehicle's approach airspeed (approach_airspeed_mps)",
            ),
            wing_span: b.output::<f64>("wing_span", "m", "the vehicle's wing span (span_m)"),
        };
        let dt = b.dt_s();
        let s = &p.servos;
        Ok(Box::new(AerosondeAirframe {
            inertia,
            dt,
            servo_gain: -math::expm1(-dt / s.tau_s),
            servo_step: s.rate_max_deg_s.to_radians() * dt,
            throttle_decay: math::exp(-dt / s.throttle_tau_s),
            surface_limit: s.limit_deg.to_radians(),
            alpha_max: p.alpha_max_deg.to_radians(),
            state: AirframeState {
                x,
                servo: [t.delta_e, t.delta_a, t.delta_r, t.delta_t],
                wind: None,
                engine_stopped: false,
                stall_time_s: 0.0,
                alpha_peak: t.alpha,
            },
            p,
            inputs,
            out,
        }))
    }
}

/// The air data, attitude and air-relative flight-path angle of a state in a wind.
struct Seen {
    air: forces::AirData,
    euler: (f64, f64, f64),
    gamma: f64,
    velocity_ned: Vector3<f64>,
}

impl AerosondeAirframe {
    fn seen(x: &State, wind_u: Vec3) -> Seen {
        let r = rigid_body::attitude(x).to_rotation_matrix();
        let v = rigid_body::body_velocity(x);
        let v_air = v - r.inverse_transform_vector(&rigid_body::u_to_ned(wind_u));
        let v_air_ned = r * v_air;
        Seen {
            air: forces::air_data(&v_air),
            euler: rigid_body::euler_of(&r),
            gamma: math::atan2(-v_air_ned.z, math::hypot(v_air_ned.x, v_air_ned.y)),
            velocity_ned: r * v,
        }
    }

    /// Refuses a state the equations cannot carry on from.
    fn check(x: &State, va: f64) -> Result<(), StepError> {
        if !x.iter().all(|v| v.is_finite()) {
            return Err(StepError(format!("the state is not finite: {x:?}")));
        }
        if va.is_nan() || va < AIRSPEED_FLOOR_MPS {
            return Err(StepError(format!(
                "airspeed fell to {va} m/s (below {AIRSPEED_FLOOR_MPS} m/s): the model needs forward flight; check the \
                 throttle and the elevator it is given"
            )));
        }
        Ok(())
    }

    /// One servo step toward `cmd` (clamped to the limit): exact lag, then the rate limit.
    fn servo(&self, at: f64, cmd: f64) -> f64 {
        let c = cmd.clamp(-self.surface_limit, self.surface_limit);
        at + ((c - at) * self.servo_gain).clamp(-self.servo_step, self.servo_step)
    }
}

fn finite_command(name: &str, v: f64) -> Result<f64, StepError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(StepError(format!("{name} is {v}: the command must be a finite number")))
    }
}

impl Component for AerosondeAirframe {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let s = &self.state;
        let x = &s.x;
        let seen = Self::seen(x, s.wind.unwrap_or([0.0; 3]));
        let (phi, theta, psi) = seen.euler;
        let o = &self.out;
        ctx.set(o.position, rigid_body::ned_to_u(&Vector3::new(x[0], x[1], x[2])));
        ctx.set(o.velocity, rigid_body::ned_to_u(&seen.velocity_ned));
        ctx.set(o.airspeed, seen.air.va);
        ctx.set(o.euler, [phi, theta, rigid_body::heading_of_yaw(psi)]);
        ctx.set(o.body_rates, [x[RATE], x[RATE + 1], x[RATE + 2]]);
        ctx.set(o.alpha, seen.air.alpha);
        ctx.set(o.beta, seen.air.beta);
        ctx.set(o.gamma, seen.gamma);
        ctx.set(o.surfaces, [s.servo[E], s.servo[A], s.servo[R]]);
        ctx.set(o.throttle, s.servo[T]);
        ctx.set(o.stalled, seen.air.alpha > self.alpha_max);
        ctx.set(o.approach_airspeed, self.p.approach_airspeed_mps);
        ctx.set(o.wing_span, self.p.span_m);
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        let i = &self.inputs;
        let cmd = [
            finite_command("delta_e", ctx.input(i.delta_e))?,
            finite_command("delta_a", ctx.input(i.delta_a))?,
            finite_command("delta_r", ctx.input(i.delta_r))?,
            finite_command("delta_t", ctx.input(i.delta_t))?,
        ];
        let wind = ctx.input(i.wind);
        if ctx.input(i.cut) {
            self.state.engine_stopped = true;
        }
        let s = &mut self.state;
        // The start is air-relative in the wind of t = 0: the first update adds that
        // wind to the ground velocity. Afterwards the ground velocity is kept.
        if s.wind.is_none() {
            let r = rigid_body::attitude(&s.x).to_rotation_matrix();
            let w_b = r.inverse_transform_vector(&rigid_body::u_to_ned(wind));
            for k in 0..3 {
                s.x[VEL + k] += w_b[k];
            }
        }
        s.wind = Some(wind);
        let before = Self::seen(&s.x, wind);
        Self::check(&s.x, before.air.va)?;
        let held = Held {
            controls: Controls {
                delta_e: s.servo[E],
                delta_a: s.servo[A],
                delta_r: s.servo[R],
                delta_t: s.servo[T],
                engine_stopped: s.engine_stopped,
            },
            wind_ned: rigid_body::u_to_ned(wind),
        };
        let body = Body {
            p: &self.p,
            inertia: self.inertia,
        };
        let next = body.rk4(&self.state.x, &held, self.dt);
        let after = Self::seen(&next, wind);
        Self::check(&next, after.air.va)?;
        let servo = [
            self.servo(self.state.servo[E], cmd[E]),
            self.servo(self.state.servo[A], cmd[A]),
            self.servo(self.state.servo[R], cmd[R]),
        ];
        let s = &mut self.state;
        let throttle_cmd = if s.engine_stopped { 0.0 } else { cmd[T].clamp(0.0, 1.0) };
        s.servo = [
            servo[0],
            servo[1],
            servo[2],
            throttle_cmd + (s.servo[T] - throttle_cmd) * self.throttle_decay,
        ];
        s.x = next;
        let alpha = after.air.alpha;
        s.alpha_peak = s.alpha_peak.max(alpha);
        if alpha > self.alpha_max {
            s.stall_time_s += self.dt;
            if self.p.stall_response == StallResponse::Stop {
                return Err(StepError(format!(
                    "angle of attack reached {:.2}° at {:.2} m/s (beyond alpha_max_deg {}°): the wing has stalled and \
                     the model is not valid beyond; fly faster or pull less",
                    alpha.to_degrees(),
                    after.air.va,
                    self.p.alpha_max_deg
                )));
            }
        }
        Ok(())
    }

    fn finish(&mut self, ctx: &mut FinishCtx<'_>) {
        ctx.report("stall.time_s", self.state.stall_time_s);
        ctx.report("stall.alpha_peak_deg", self.state.alpha_peak.to_degrees());
    }

    shipland_framework::state_in_field!(state);
}

//! `autopilot`: a Piccolo-like onboard autopilot closing the inner loops of the
//! point-mass aircraft: turn rate → bank φ, climb rate (or pitch rate) → load
//! factor n_z, airspeed → throttle δT.
//!
//! Calls: `output` evaluates the control laws from the feedback at `t_n` (airspeed,
//! γ, position: feedthrough; the aircraft's outputs are its state, so this makes no
//! loop) and the autopilot's state; `update` evaluates the same laws (their result
//! anchors the rate limits), latches a command whose `cmd_seq` changed, decides the
//! link state, and advances the reference filters and the airspeed integrator over
//! the period.

use crate::aero::{G, isa_density};
use nalgebra::{Matrix2, Vector2};
use serde::{Deserialize, Serialize};
use shipland_framework::check;
use shipland_framework::component::{
    Builder, Component, FinishCtx, InputPort, OutputCtx, OutputPort, StepError, UpdateCtx, Vec3,
};
use shipland_framework::math;
use shipland_framework::registry::Kind;
use shipland_framework::value::Value;

/// What the vertical command means.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, schemars::JsonSchema)]
pub enum VerticalMode {
    /// `climb_rate_cmd` [m/s]: climb-rate and altitude tracking, second order (ω, ζ).
    ClimbRate,
    /// `pitch_rate_cmd` [rad/s]: the flight-path rate follows it through a second-order
    /// filter (ω, ζ); for the point mass, pitch rate = γ̇ at constant α.
    PitchRate,
}

/// The autopilot's own model of its aircraft (a Piccolo is configured with the
/// airframe's mass, wing area and drag polar, and the engine's thrust). Ranges as
/// the airframe's and the engine's own.
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AutopilotModel {
    /// The mass the autopilot assumes, airframe and fuel.
    #[schemars(extend("unit" = "kg", "range" = "[0.01, 1000]"))]
    pub mass_kg: f64,
    /// The reference wing area S the autopilot assumes.
    #[schemars(extend("unit" = "m²", "range" = "[0.001, 100]"))]
    pub wing_area_m2: f64,
    /// The zero-lift drag coefficient C_D0 the autopilot assumes.
    #[schemars(extend("range" = "[0, 1]"))]
    pub cd0: f64,
    /// The induced-drag factor k the autopilot assumes, of the polar C_D = C_D0 + k C_L².
    #[schemars(extend("range" = "[0, 1]"))]
    pub k_induced: f64,
    /// The steady full-throttle thrust the autopilot assumes; its engine map is T = T_max δT².
    #[schemars(extend("unit" = "N", "range" = "(0, 20000]"))]
    pub thrust_max_n: f64,
}

/// Parameters of [`Autopilot`]. Defaults: section `autopilot` of `models/vehicles/silver_fox.ron`, its
/// `model` from the sections `airframe` and `engine`.
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AutopilotParams {
    /// What the vertical command means: a climb rate or a pitch rate.
    pub vertical_mode: VerticalMode,
    /// Time constant τ of the turn-rate response.
    #[schemars(extend("unit" = "s", "range" = "(0, 10000]"))]
    pub turn_tau_s: f64,
    /// Bank limit φ_max.
    #[schemars(extend("unit" = "deg", "range" = "[1, 80]"))]
    pub phi_max_deg: f64,
    /// Roll-rate limit.
    ///
    /// Up to 1000°/s; an aerobatic aircraft rolls at 400°/s.
    #[schemars(extend("unit" = "deg/s", "range" = "(0, 1000]"))]
    pub roll_rate_max_deg_s: f64,
    /// Natural frequency ω of the vertical loop.
    ///
    /// Up to 20 rad/s, above any airframe's short-period mode.
    #[schemars(extend("unit" = "rad/s", "range" = "(0, 20]"))]
    pub vertical_omega_rad_s: f64,
    /// Damping ratio ζ of the vertical loop.
    #[schemars(extend("range" = "(0, 5]"))]
    pub vertical_zeta: f64,
    /// Limit on the climb-rate command, both ways.
    #[schemars(extend("unit" = "m/s", "range" = "(0, 50]"))]
    pub climb_rate_max_mps: f64,
    /// Largest altitude error the vertical loop acts on (anti-windup).
    #[schemars(extend("unit" = "m", "range" = "(0, 1000]"))]
    pub altitude_error_max_m: f64,
    /// Time constant τ of the airspeed response.
    #[schemars(extend("unit" = "s", "range" = "(0, 10000]"))]
    pub airspeed_tau_s: f64,
    /// Integral time of the airspeed loop, which corrects the model's errors.
    ///
    /// `None` turns the integrator off.
    #[schemars(extend("unit" = "s", "range" = "(0, 10000]"))]
    pub airspeed_integral_time_s: Option<f64>,
    /// Lowest airspeed command (commands are clamped to it).
    ///
    /// Within the airframe's range, 1–150 m/s; below `airspeed_max_mps`.
    #[schemars(extend("unit" = "m/s", "range" = "[1, 150]"))]
    pub airspeed_min_mps: f64,
    /// Highest airspeed command (commands are clamped to it).
    #[schemars(extend("unit" = "m/s", "range" = "[1, 150]"))]
    pub airspeed_max_mps: f64,
    /// Lowest load-factor command.
    ///
    /// Within an aerobatic aircraft's −5 to +10; below `n_z_max`.
    #[schemars(extend("range" = "[-5, 10]"))]
    pub n_z_min: f64,
    /// Highest load-factor command.
    #[schemars(extend("range" = "[-5, 10]"))]
    pub n_z_max: f64,
    /// Rate limit on the load-factor command.
    #[schemars(extend("unit" = "1/s", "range" = "(0, 100]"))]
    pub n_z_rate_max_per_s: f64,
    /// Lowest throttle command.
    ///
    /// Below `delta_t_max`.
    #[schemars(extend("range" = "[0, 1]"))]
    pub delta_t_min: f64,
    /// Highest throttle command.
    #[schemars(extend("range" = "[0, 1]"))]
    pub delta_t_max: f64,
    /// Rate limit on the throttle command.
    #[schemars(extend("unit" = "1/s", "range" = "(0, 100]"))]
    pub delta_t_rate_max_per_s: f64,
    /// Time without a new command, after at least one, that declares the link lost.
    #[schemars(extend("unit" = "s", "range" = "(0, 3600]"))]
    pub lost_link_timeout_s: f64,
    /// The autopilot's own model of its aircraft.
    pub model: AutopilotModel,
}

/// Who the autopilot is listening to.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    /// No command yet: wings level, hold the first altitude and airspeed.
    Trim,
    /// Following the latest command.
    Commanded,
    /// No command for `lost_link_timeout_s`: wings level, hold the altitude at which
    /// the loss was declared, hold the last airspeed command.
    LostLink,
}

/// The commands in effect.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
struct Commands {
    turn_rate: f64,
    climb_rate: f64,
    pitch_rate: f64,
    airspeed: f64,
}

/// The three outputs of the laws.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
struct Controls {
    phi: f64,
    n_z: f64,
    delta_t: f64,
}

/// What the autopilot remembers between steps.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
struct AutopilotState {
    mode: Mode,
    /// `cmd_seq` of the latest command (0, the value of an unconnected port, at first).
    last_seq: i64,
    /// Ticks since the latest command was latched (saturating).
    since_cmd_ticks: u64,
    /// Latched commands.
    cmd: Commands,
    /// Whether `cmd.airspeed` holds a value (before the first update it is taken
    /// from the feedback: the trim airspeed).
    airspeed_set: bool,
    /// Filtered turn-rate reference, rad/s.
    turn_ref: f64,
    /// Altitude reference, m (`None` until the first update: then the altitude then).
    h_ref: Option<f64>,
    /// Pitch-rate filter state (γ̇ reference [rad/s], its rate [rad/s²]).
    pitch: Vector2<f64>,
    /// Airspeed integrator, as an acceleration bias, m/s².
    accel_bias: f64,
    /// The airspeed the loop should have by now: the command through the first-order
    /// response τ_V (`None` until the first update: then the airspeed then), m/s.
    v_ref: Option<f64>,
    /// The controls written at the last output (the rate limits' anchor).
    last: Option<Controls>,
    /// Times the link was declared lost, and ticks spent in lost-link mode.
    lost_link_events: u64,
    lost_link_ticks: u64,
}

/// Kind `autopilot`: Piccolo-like inner loops for the point-mass aircraft.
///
/// # Laws (evaluated at each tick from the feedback V, γ, h = z)
/// **Turn rate** (sign of μ̇: positive counter-clockwise, a left turn). The command is
/// clamped to the rate reachable at φ_max, ±g tan φ_max / V, and filtered to a
/// reference r with time constant τ (exactly, for a command held over the period).
/// The bank is the coordinated-turn bank for r, `φ = atan(−r V / g)`, clamped to
/// ±φ_max and rate-limited. With the vertical law below holding γ̇ as asked, the
/// point mass then turns at μ̇ = −g tan φ / V = r: a first-order turn-rate response.
///
/// **Vertical**, climb-rate mode: an altitude reference h_r moves at the commanded
/// climb rate c (clamped to ±`climb_rate_max_mps`; h_r is kept within
/// `altitude_error_max_m` of h) and
/// `ḧ_cmd = 2ζω (c − V sin γ) + ω² sat(h_r − h)`, so the altitude error obeys
/// ë + 2ζω ė + ω² e = 0. Pitch-rate mode: γ̇_cmd is the command filtered by
/// ω² / (s² + 2ζω s + ω²). Both give n_z through the point-mass equation
/// γ̇ = (g / V)(n_z cos φ − cos γ): `n_z = (cos γ + V γ̇_cmd / g) / cos φ` with
/// γ̇_cmd = ḧ_cmd / (V cos γ); clamped to [n_z_min, n_z_max] and rate-limited.
///
/// **Airspeed**: `T = m (a + g sin γ) + D(V, n_z)`, `a = (V_c − V) / τ_V + b` from
/// the autopilot's own model (mass, polar, ISA density at h); throttle
/// `δT = √(T / T_max)` (the engine's steady map), clamped and rate-limited. With
/// an exact model and an instant engine, V̇ = (V_c − V)/τ_V: first order; the
/// engine's lag t_δ inside the loop makes it 1/(τ_V t_δ s² + τ_V s + 1). The
/// integrator `ḃ = (V_r − V) / (τ_V τ_I)` removes the error left by a model that
/// is off (fuel burnt, a different airframe); it acts on the gap to V_r, the
/// command passed through the first-order response τ_V, so that it stays at rest
/// through command steps when the model is right. It stops (and V_r restarts from
/// V) while the throttle is saturated in the direction it would push. V_c is
/// clamped to [airspeed_min, airspeed_max].
///
/// # Commands and the link
/// Commands (`turn_rate_cmd`, `climb_rate_cmd` or `pitch_rate_cmd`, `airspeed_cmd`)
/// are taken only when `cmd_seq` changes (from 0, the value of an unconnected
/// port), and held until it changes again; they act from the next tick.
/// - **Before the first command** it holds its trim: wings level, the altitude and
///   the airspeed it had at its first update.
/// - **Lost link**: once a command has arrived, when none has for
///   `lost_link_timeout_s`, `lost_link` becomes true and it flies wings level (turn
///   rate 0 through the turn filter), holds the altitude at which it declared the
///   loss (in either vertical mode) and the last airspeed command. A new command
///   clears `lost_link` and is followed again.
///
/// # Ports
/// | port | type | unit | rate | feedthrough |
/// |---|---|---|---|---|
/// | in `turn_rate_cmd` (optional, 0) | `f64` | `rad/s` | the block's | no (latched in update) |
/// | in `climb_rate_cmd` (optional, 0) | `f64` | `m/s` | the block's | no |
/// | in `pitch_rate_cmd` (optional, 0) | `f64` | `rad/s` | the block's | no |
/// | in `airspeed_cmd` (optional, 0) | `f64` | `m/s` | the block's | no |
/// | in `cmd_seq` (optional, 0) | `i64` | `1` | the block's | no |
/// | in `airspeed` | `f64` | `m/s` | the block's | yes |
/// | in `gamma` | `f64` | `rad` | the block's | yes |
/// | in `position` | `Vec3` | `m` | the block's | yes (altitude = z) |
/// | out `phi` | `f64` | `rad` | the block's | from the feedback |
/// | out `n_z` | `f64` | `1` | the block's | from the feedback |
/// | out `delta_t` | `f64` | `1` | the block's | from the feedback |
/// | out `lost_link` | `bool` | `1` | the block's | from the feedback |
///
/// The point mass has no roll dynamics (its bank is the `phi` it is given), so the
/// autopilot needs neither φ nor μ fed back.
///
/// # Example
/// Before any command the autopilot holds its trim: wings level, n_z ≈ cos γ.
/// ```
/// # use shipland_framework::{harness::Harness, value::Value};
/// # let registry = shipland_aircraft::registry();
/// let mut h = Harness::new(&registry, "autopilot", "()", 50.0)?;
/// h.set_input("airspeed", Value::F64(25.0))?;
/// h.set_input("position", Value::Vec3([0.0, 0.0, 100.0]))?;
/// h.step()?;
/// assert_eq!(h.f64("phi")?, 0.0);
/// assert!((h.f64("n_z")? - 1.0).abs() < 1e-12);
/// assert_eq!(h.output("lost_link")?, &Value::Bool(false));
/// # Ok::<(), String>(())
/// ```
pub struct Autopilot {
    p: AutopilotParams,
    dt: f64,
    /// Ticks without a command that make the link lost: ⌈timeout / dt⌉.
    timeout_ticks: u64,
    /// e^(−dt/τ) of the turn-rate filter.
    turn_decay: f64,
    /// e^(−dt/τ_V) of the airspeed reference.
    airspeed_decay: f64,
    /// e^(A dt) of the pitch-rate filter.
    pitch_phi: Matrix2<f64>,
    phi_max: f64,
    roll_step: f64,
    n_z_step: f64,
    delta_t_step: f64,
    state: AutopilotState,
    inputs: Inputs,
    phi: OutputPort<f64>,
    n_z: OutputPort<f64>,
    delta_t: OutputPort<f64>,
    lost_link: OutputPort<bool>,
}

struct Inputs {
    turn_rate_cmd: InputPort<f64>,
    climb_rate_cmd: InputPort<f64>,
    pitch_rate_cmd: InputPort<f64>,
    airspeed_cmd: InputPort<f64>,
    cmd_seq: InputPort<i64>,
    airspeed: InputPort<f64>,
    gamma: InputPort<f64>,
    position: InputPort<Vec3>,
}

/// The feedback at one tick.
#[derive(Clone, Copy)]
struct Feedback {
    v: f64,
    gamma: f64,
    h: f64,
}

/// The guidance in effect at one tick: mode, commands and altitude reference.
struct Effective {
    mode: Mode,
    cmd: Commands,
    h_ref: f64,
}

/// e^(A t) for a 2×2 matrix A, by scaling and squaring with a Taylor series:
/// plain arithmetic, so the same bits everywhere (nalgebra's `Matrix::exp` takes
/// logarithms and powers from the platform's libm).
fn expm2(a: Matrix2<f64>, t: f64) -> Matrix2<f64> {
    let norm = (a * t).amax();
    let mut squarings = 0;
    let mut scale = t;
    while norm * scale / t > 0.25 && squarings < 60 {
        scale *= 0.5;
        squarings += 1;
    }
    let m = a * scale;
    // Taylor to the 16th power: the remainder is below 0.25^17/17! ≈ 1e-25.
    let mut sum = Matrix2::identity();
    let mut term = Matrix2::identity();
    for k in 1..=16 {
        term = term * m / k as f64;
        sum += term;
    }
    for _ in 0..squarings {
        sum = sum * sum;
    }
    sum
}

/// Moves `from` toward `to` by at most `step`.
fn rate_limit(to: f64, from: Option<f64>, step: f64) -> f64 {
    match from {
        Some(f) => to.clamp(f - step, f + step),
        None => to,
    }
}

impl Kind for Autopilot {
    const NAME: &'static str = "autopilot";
    const SUMMARY: &'static str = "Piccolo-like autopilot: turn-rate, climb/pitch-rate and airspeed loops, lost link";
    const DEFAULT_RATE_HZ: Option<f64> = Some(50.0);
    type Params = AutopilotParams;
    fn defaults() -> String {
        crate::vehicle::autopilot_text(crate::vehicle::SILVER_FOX)
            .unwrap_or_else(|e| unreachable!("the shipped vehicle file: {e}"))
    }

    fn build(p: AutopilotParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        check_limits(&p)?;
        let dt = b.dt_s();
        let (w, z) = (p.vertical_omega_rad_s, p.vertical_zeta);
        let inputs = Inputs {
            turn_rate_cmd: b.optional_input::<f64>(
                "turn_rate_cmd",
                "rad/s",
                "turn rate asked for (dμ/dt, positive counter-clockwise)",
                Value::F64(0.0),
            ),
            climb_rate_cmd: b.optional_input::<f64>(
                "climb_rate_cmd",
                "m/s",
                "climb rate asked for (vertical_mode ClimbRate)",
                Value::F64(0.0),
            ),
            pitch_rate_cmd: b.optional_input::<f64>(
                "pitch_rate_cmd",
                "rad/s",
                "pitch rate asked for (vertical_mode PitchRate)",
                Value::F64(0.0),
            ),
            airspeed_cmd: b.optional_input::<f64>("airspeed_cmd", "m/s", "airspeed asked for", Value::F64(0.0)),
            cmd_seq: b.optional_input::<i64>(
                "cmd_seq",
                "1",
                "command counter: a command counts as received when it changes",
                Value::I64(0),
            ),
            airspeed: b.input::<f64>("airspeed", "m/s", "the aircraft's airspeed"),
            gamma: b.input::<f64>("gamma", "rad", "the aircraft's flight-path angle"),
            position: b.input::<Vec3>("position", "m", "the aircraft's position in {U} (altitude = z)"),
        };
        let phi = b.output::<f64>("phi", "rad", "bank command, positive right wing down");
        let n_z = b.output::<f64>("n_z", "1", "normal load factor command");
        let delta_t = b.output::<f64>("delta_t", "1", "throttle command, 0…1");
        let lost_link = b.output::<bool>("lost_link", "1", "true while no command has arrived for the timeout");
        for o in [phi, n_z, delta_t] {
            b.feedthrough(inputs.airspeed, o);
            b.feedthrough(inputs.gamma, o);
            b.feedthrough(inputs.position, o);
        }
        b.feedthrough(inputs.position, lost_link);
        Ok(Box::new(Autopilot {
            dt,
            timeout_ticks: (p.lost_link_timeout_s / dt - 1e-9).ceil() as u64,
            turn_decay: math::exp(-dt / p.turn_tau_s),
            airspeed_decay: math::exp(-dt / p.airspeed_tau_s),
            pitch_phi: expm2(Matrix2::new(0.0, 1.0, -w * w, -2.0 * z * w), dt),
            phi_max: p.phi_max_deg.to_radians(),
            roll_step: p.roll_rate_max_deg_s.to_radians() * dt,
            n_z_step: p.n_z_rate_max_per_s * dt,
            delta_t_step: p.delta_t_rate_max_per_s * dt,
            state: AutopilotState {
                mode: Mode::Trim,
                last_seq: 0,
                since_cmd_ticks: 0,
                lost_link_events: 0,
                lost_link_ticks: 0,
                cmd: Commands {
                    turn_rate: 0.0,
                    climb_rate: 0.0,
                    pitch_rate: 0.0,
                    airspeed: 0.0,
                },
                airspeed_set: false,
                turn_ref: 0.0,
                h_ref: None,
                pitch: Vector2::zeros(),
                accel_bias: 0.0,
                v_ref: None,
                last: None,
            },
            p,
            inputs,
            phi,
            n_z,
            delta_t,
            lost_link,
        }))
    }
}

/// Refuses limits in the wrong order (the schema checked each number against its
/// range).
fn check_limits(p: &AutopilotParams) -> Result<(), String> {
    check::ordered(
        "airspeed_min_mps",
        p.airspeed_min_mps,
        "airspeed_max_mps",
        p.airspeed_max_mps,
    )?;
    check::ordered("n_z_min", p.n_z_min, "n_z_max", p.n_z_max)?;
    check::ordered("delta_t_min", p.delta_t_min, "delta_t_max", p.delta_t_max)
}

impl Autopilot {
    fn feedback(&self, ctx: &shipland_framework::component::Inputs<'_>) -> Feedback {
        Feedback {
            v: ctx.input(self.inputs.airspeed),
            gamma: ctx.input(self.inputs.gamma),
            h: ctx.input(self.inputs.position)[2],
        }
    }

    /// The guidance at this tick before any command of this tick is latched: the
    /// state's, or the lost-link one if the timeout has just run out.
    fn effective(&self, fb: Feedback) -> Effective {
        let s = &self.state;
        let mut cmd = s.cmd;
        if !s.airspeed_set {
            cmd.airspeed = fb.v;
        }
        let h_ref = s.h_ref.unwrap_or(fb.h);
        if s.mode == Mode::Commanded && s.since_cmd_ticks >= self.timeout_ticks {
            cmd.turn_rate = 0.0;
            cmd.climb_rate = 0.0;
            cmd.pitch_rate = 0.0;
            return Effective {
                mode: Mode::LostLink,
                cmd,
                h_ref: fb.h,
            };
        }
        Effective {
            mode: s.mode,
            cmd,
            h_ref,
        }
    }

    /// Whether the vertical law tracks altitude (climb-rate mode, or any hold).
    fn altitude_law(&self, mode: Mode) -> bool {
        mode != Mode::Commanded || self.p.vertical_mode == VerticalMode::ClimbRate
    }

    /// The control laws at one tick.
    fn laws(&self, e: &Effective, fb: Feedback) -> Controls {
        let p = &self.p;
        let s = &self.state;
        let last = s.last;
        let v = fb.v.max(1.0);
        // Turn: coordinated bank for the filtered turn-rate reference.
        let phi_des = math::atan(-s.turn_ref * v / G).clamp(-self.phi_max, self.phi_max);
        let phi = rate_limit(phi_des, last.map(|c| c.phi), self.roll_step).clamp(-self.phi_max, self.phi_max);
        // Vertical.
        let (sg, cg) = math::sin_cos(fb.gamma);
        let cg = cg.max(0.1);
        let gamma_rate = if self.altitude_law(e.mode) {
            let (w, z) = (p.vertical_omega_rad_s, p.vertical_zeta);
            let climb = e.cmd.climb_rate.clamp(-p.climb_rate_max_mps, p.climb_rate_max_mps);
            let err = (e.h_ref - fb.h).clamp(-p.altitude_error_max_m, p.altitude_error_max_m);
            let h_acc = 2.0 * z * w * (climb - v * sg) + w * w * err;
            h_acc / (v * cg)
        } else {
            s.pitch.x
        };
        let n_z_des = (cg + v * gamma_rate / G) / math::cos(phi);
        let n_z = rate_limit(n_z_des, last.map(|c| c.n_z), self.n_z_step).clamp(p.n_z_min, p.n_z_max);
        // Airspeed: thrust from the model, throttle through the engine's map.
        let m = &p.model;
        let v_c = e.cmd.airspeed.clamp(p.airspeed_min_mps, p.airspeed_max_mps);
        let accel = (v_c - v) / p.airspeed_tau_s + s.accel_bias;
        let qs = 0.5 * isa_density(fb.h) * v * v * m.wing_area_m2;
        let cl = n_z * m.mass_kg * G / qs;
        let drag = qs * (m.cd0 + m.k_induced * cl * cl);
        let thrust = m.mass_kg * (accel + G * sg) + drag;
        let delta_des = math::sqrt(thrust.max(0.0) / m.thrust_max_n);
        let delta_t =
            rate_limit(delta_des, last.map(|c| c.delta_t), self.delta_t_step).clamp(p.delta_t_min, p.delta_t_max);
        Controls { phi, n_z, delta_t }
    }
}

fn finite_feedback(fb: Feedback) -> Result<(), StepError> {
    if fb.v.is_finite() && fb.gamma.is_finite() && fb.h.is_finite() {
        Ok(())
    } else {
        Err(StepError(format!(
            "feedback is not finite (airspeed {}, gamma {}, altitude {}): check what feeds the autopilot",
            fb.v, fb.gamma, fb.h
        )))
    }
}

impl Component for Autopilot {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let fb = self.feedback(ctx);
        finite_feedback(fb)?;
        let e = self.effective(fb);
        let c = self.laws(&e, fb);
        ctx.set(self.phi, c.phi);
        ctx.set(self.n_z, c.n_z);
        ctx.set(self.delta_t, c.delta_t);
        ctx.set(self.lost_link, e.mode == Mode::LostLink);
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        let fb = self.feedback(ctx);
        finite_feedback(fb)?;
        let e = self.effective(fb);
        let c = self.laws(&e, fb);
        let p = &self.p;
        // Airspeed integrator: it acts on the gap to the reference response, not to
        // the command, so a command step with an exact model leaves it at rest. While
        // the throttle is saturated the way it would push, it stops and the
        // reference restarts from the airspeed reached.
        let mut v_ref = self.state.v_ref.unwrap_or(fb.v);
        let err = v_ref - fb.v;
        let pushing_max = err > 0.0 && c.delta_t >= p.delta_t_max;
        let pushing_min = err < 0.0 && c.delta_t <= p.delta_t_min;
        if pushing_max || pushing_min {
            v_ref = fb.v;
        } else if let Some(ti) = p.airspeed_integral_time_s {
            self.state.accel_bias += self.dt * err / (p.airspeed_tau_s * ti);
        }
        // The guidance from this tick on: the lost-link switch, then a new command.
        let s = &mut self.state;
        s.last = Some(c);
        if e.mode == Mode::LostLink {
            s.lost_link_events += u64::from(s.mode != Mode::LostLink);
            s.lost_link_ticks += 1;
        }
        s.mode = e.mode;
        s.cmd = e.cmd;
        s.airspeed_set = true;
        s.h_ref = Some(e.h_ref);
        let seq = ctx.input(self.inputs.cmd_seq);
        if seq != s.last_seq {
            s.last_seq = seq;
            s.since_cmd_ticks = 0;
            s.mode = Mode::Commanded;
            s.cmd = Commands {
                turn_rate: ctx.input(self.inputs.turn_rate_cmd),
                climb_rate: ctx.input(self.inputs.climb_rate_cmd),
                pitch_rate: ctx.input(self.inputs.pitch_rate_cmd),
                airspeed: ctx.input(self.inputs.airspeed_cmd),
            };
            if !(s.cmd.turn_rate.is_finite()
                && s.cmd.climb_rate.is_finite()
                && s.cmd.pitch_rate.is_finite()
                && s.cmd.airspeed.is_finite())
            {
                return Err(StepError(format!("command {seq} is not finite: {:?}", s.cmd)));
            }
        }
        let v_c = s.cmd.airspeed.clamp(self.p.airspeed_min_mps, self.p.airspeed_max_mps);
        s.v_ref = Some(v_c + (v_ref - v_c) * self.airspeed_decay);
        // Turn-rate reference: the command clamped to what φ_max gives, lagged exactly.
        let v = fb.v.max(1.0);
        let r_max = G * math::tan(self.phi_max) / v;
        let r_c = s.cmd.turn_rate.clamp(-r_max, r_max);
        s.turn_ref = r_c + (s.turn_ref - r_c) * self.turn_decay;
        // Vertical references.
        let climb_mode = s.mode != Mode::Commanded || self.p.vertical_mode == VerticalMode::ClimbRate;
        if climb_mode {
            let limit = self.p.climb_rate_max_mps;
            let band = self.p.altitude_error_max_m;
            let h_ref = s.h_ref.unwrap_or(fb.h) + s.cmd.climb_rate.clamp(-limit, limit) * self.dt;
            s.h_ref = Some(if s.mode == Mode::Commanded {
                h_ref.clamp(fb.h - band, fb.h + band)
            } else {
                h_ref
            });
            s.pitch = Vector2::zeros();
        } else {
            // Exact step of ẍ = ω² (u − x) − 2ζω ẋ for u held: its fixed point is (u, 0).
            let fixed = Vector2::new(s.cmd.pitch_rate, 0.0);
            s.pitch = fixed + self.pitch_phi * (s.pitch - fixed);
            s.h_ref = Some(fb.h);
        }
        s.since_cmd_ticks = s.since_cmd_ticks.saturating_add(1);
        Ok(())
    }

    /// How often and how long the link was lost, into `summary.json`.
    fn finish(&mut self, ctx: &mut FinishCtx<'_>) {
        ctx.report("lost_link_events", self.state.lost_link_events);
        ctx.report("lost_link_s", self.state.lost_link_ticks as f64 * self.dt);
    }

    shipland_framework::state_in_field!(state);
}

#[cfg(test)]
mod tests {
    use super::*;
    use shipland_framework::harness::Harness;
    use shipland_framework::rng::RngStream;

    fn bench(params: &str) -> Harness {
        let mut h = Harness::new(&crate::registry(), "autopilot", params, 50.0).unwrap();
        feed(&mut h, 25.0, 0.0, 100.0);
        h
    }

    fn feed(h: &mut Harness, v: f64, gamma: f64, z: f64) {
        h.set_input("airspeed", Value::F64(v)).unwrap();
        h.set_input("gamma", Value::F64(gamma)).unwrap();
        h.set_input("position", Value::Vec3([0.0, 0.0, z])).unwrap();
    }

    fn command(h: &mut Harness, seq: i64, turn: f64, climb: f64, airspeed: f64) {
        h.set_input("cmd_seq", Value::I64(seq)).unwrap();
        h.set_input("turn_rate_cmd", Value::F64(turn)).unwrap();
        h.set_input("climb_rate_cmd", Value::F64(climb)).unwrap();
        h.set_input("pitch_rate_cmd", Value::F64(turn)).unwrap();
        h.set_input("airspeed_cmd", Value::F64(airspeed)).unwrap();
    }

    fn lost(h: &Harness) -> bool {
        h.output("lost_link").unwrap() == &Value::Bool(true)
    }

    #[test]
    fn bank_load_factor_and_throttle_stay_within_their_limits_and_rates() {
        // Random, often absurd commands and feedback, changing every tick, in both
        // vertical modes: every output stays within its range and moves by at most
        // its rate limit per 20 ms tick.
        for mode in ["ClimbRate", "PitchRate"] {
            let mut h = bench(&format!("(vertical_mode: {mode})"));
            let mut r = RngStream::new(11, "autopilot", "limits");
            let mut before: Option<[f64; 3]> = None;
            for k in 0..5000 {
                let huge = if k % 7 == 0 { 1e6 } else { 1.0 };
                command(
                    &mut h,
                    k / 3,
                    huge * r.uniform_range(-5.0, 5.0),
                    huge * r.uniform_range(-50.0, 50.0),
                    huge * r.uniform_range(0.0, 60.0),
                );
                feed(
                    &mut h,
                    r.uniform_range(0.0, 50.0),
                    r.uniform_range(-1.2, 1.2),
                    r.uniform_range(-100.0, 1000.0),
                );
                h.step().unwrap();
                let now = [h.f64("phi").unwrap(), h.f64("n_z").unwrap(), h.f64("delta_t").unwrap()];
                assert!(
                    now[0].abs() <= 30.0_f64.to_radians() + 1e-15,
                    "{mode} tick {k}: φ {}",
                    now[0]
                );
                assert!((0.0..=2.5).contains(&now[1]), "{mode} tick {k}: n_z {}", now[1]);
                assert!((0.0..=1.0).contains(&now[2]), "{mode} tick {k}: δT {}", now[2]);
                if let Some(b) = before {
                    // Rate limits per tick: 60°/s, 3 /s, 2 /s over 20 ms (+ rounding).
                    let steps = [60.0_f64.to_radians() * 0.02, 3.0 * 0.02, 2.0 * 0.02];
                    for i in 0..3 {
                        assert!(
                            (now[i] - b[i]).abs() <= steps[i] * (1.0 + 1e-12),
                            "{mode} tick {k}: output {i}"
                        );
                    }
                }
                before = Some(now);
            }
        }
    }

    #[test]
    fn the_link_is_lost_after_the_timeout_and_found_again_by_a_new_command() {
        let mut h = bench("()");
        // No command yet: trim, never "lost", however long.
        for _ in 0..200 {
            h.step().unwrap();
            assert!(!lost(&h));
        }
        // t = 4 s: a command (seq 7), then silence (the same seq, held).
        command(&mut h, 7, 0.1, 1.0, 22.0);
        let t_cmd = h.time().as_secs_f64();
        let mut first_lost = None;
        let mut phi_lost = None;
        for _ in 0..200 {
            h.step().unwrap();
            if lost(&h) && first_lost.is_none() {
                first_lost = Some(h.time().as_secs_f64() - 0.02); // the tick just output
                phi_lost = Some(h.f64("phi").unwrap());
            }
            if first_lost.is_some() {
                assert!(lost(&h), "lost_link stays up until a new command");
            }
        }
        // It rises at the first tick ≥ t_cmd + 2 s: exactly there on the 20 ms grid.
        let t_lost = first_lost.unwrap();
        assert!(
            (t_lost - (t_cmd + 2.0)).abs() < 1e-9,
            "lost at {t_lost}, command at {t_cmd}"
        );
        // Lost link: wings level, the turn reference r decaying to 0 with τ from the
        // update of the lost tick on. The loss was at loop step 100 of 200, so 99
        // updates have decayed r since the φ recorded then; φ = atan(−r V / g) at
        // constant V, so tan φ shrinks by exactly e^(−99 · 0.02 s / 0.7 s) (the roll
        // rate limit is far away): only rounding remains.
        let ratio = math::tan(h.f64("phi").unwrap()) / math::tan(phi_lost.unwrap());
        let want = math::exp(-99.0 * 0.02 / 0.7);
        assert!((ratio - want).abs() < 1e-12, "tan φ fell by {ratio}, want {want}");
        // Held at 100 m, a lower aircraft is pulled up (n_z > cos γ = 1).
        feed(&mut h, 22.0, 0.0, 95.0);
        h.step().unwrap();
        assert!(h.f64("n_z").unwrap() > 1.05);
        // A new command restores the link from the next tick.
        command(&mut h, 8, 0.0, 0.0, 22.0);
        h.step().unwrap();
        h.output_only().unwrap();
        assert!(!lost(&h));
    }

    #[test]
    fn the_pitch_rate_filter_is_the_exact_second_order_step() {
        // e^(A dt) from scaling and squaring against the closed form of the
        // underdamped oscillator: agreement to a few ulp of its entries (≤ 1).
        let (w, z, dt): (f64, f64, f64) = (0.7, 0.8, 0.37);
        let f = expm2(Matrix2::new(0.0, 1.0, -w * w, -2.0 * z * w), dt);
        let (s, wd) = (z * w, w * math::sqrt(1.0 - z * z));
        let (sn, cs) = math::sin_cos(wd * dt);
        let e = math::exp(-s * dt);
        let want = Matrix2::new(
            e * (cs + s / wd * sn),
            e * sn / wd,
            -e * w * w * sn / wd,
            e * (cs - s / wd * sn),
        );
        assert!((f - want).amax() < 1e-14, "{f} vs {want}");
    }

    #[test]
    fn bad_parameters_are_refused_by_name() {
        let reg = crate::registry();
        let cases = [
            (
                "(turn_tau_s: 0.0)",
                "turn_tau_s must be within (0, 10000] s (got 0); time constant τ of the turn-rate response",
            ),
            (
                "(phi_max_deg: 90.0)",
                "phi_max_deg must be within [1, 80] deg (got 90); bank limit φ_max",
            ),
            (
                "(n_z_min: 3.0)",
                "n_z_min (3) must be below n_z_max (2.5); swap them or widen the range",
            ),
            (
                "(airspeed_integral_time_s: -1.0)",
                "airspeed_integral_time_s must be within (0, 10000] s (got -1); integral time of the airspeed loop, which \
                 corrects the model's errors",
            ),
            (
                "(model: (mass_kg: 0.0, wing_area_m2: 0.58, cd0: 0.035, k_induced: 0.04, thrust_max_n: 40.0))",
                "model.mass_kg must be within [0.01, 1000] kg (got 0); the mass the autopilot assumes, airframe and fuel",
            ),
        ];
        for (params, want) in cases {
            assert_eq!(
                Harness::new(&reg, "autopilot", params, 50.0).err().unwrap(),
                want,
                "{params}"
            );
        }
        let e = Harness::new(&reg, "autopilot", "(vertical_mode: Altitude)", 50.0)
            .err()
            .unwrap();
        assert!(e.contains("Altitude"), "{e}");
    }

    #[test]
    fn a_restored_state_resumes_bit_for_bit() {
        let mut a = bench("()");
        command(&mut a, 1, 0.2, 2.0, 27.0);
        for _ in 0..30 {
            a.step().unwrap();
        }
        let mut b = bench("()");
        b.load_state(&a.save_state().unwrap()).unwrap();
        command(&mut b, 1, 0.2, 2.0, 27.0);
        for _ in 0..200 {
            a.step().unwrap();
            b.step().unwrap();
        }
        assert_eq!(a.component_state().unwrap(), b.component_state().unwrap());
        assert_eq!(a.f64("n_z").unwrap().to_bits(), b.f64("n_z").unwrap().to_bits());
    }
}

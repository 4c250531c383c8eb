//! `aerosonde_autopilot`: successive loop closure for the Aerosonde (Beard & McLain,
//! *Small Unmanned Aircraft*, 2012, ch. 6) behind the commands of the point-mass
//! autopilot: turn rate → bank → aileron, a yaw damper on the rudder, climb rate →
//! pitch → elevator, airspeed → throttle; the engine cut and the lost link.
//!
//! Calls: `output` evaluates the control laws from the feedback at `t_n` (the
//! airframe's outputs: feedthrough, and they are the airframe's state, so no loop is
//! algebraic) and the autopilot's state; `update` evaluates the same laws, advances
//! the integrators, the reference filters and the washout over the period, decides
//! the link state and latches a command whose `cmd_seq` changed. At its first tick it
//! engages without a bump: its integrators start where the surfaces and the throttle
//! are, so a trimmed airframe stays trimmed.

use crate::forces::G;
use serde::{Deserialize, Serialize};
use shipland_framework::check;
use shipland_framework::component::{Builder, Component, InputPort, OutputCtx, OutputPort, StepError, UpdateCtx, Vec3};
use shipland_framework::math;
use shipland_framework::registry::Kind;
use shipland_framework::value::Value;

/// Parameters of [`AerosondeAutopilot`]. Defaults:
/// section `autopilot` of `models/vehicles/aerosonde.ron`, with the design of each gain.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AerosondeAutopilotParams {
    /// Aileron per bank error k_pφ of the roll loop, δa = k_pφ (φ_c − φ) − k_dφ φ̇.
    #[schemars(extend("unit" = "rad/rad", "range" = "[-100, 100]"))]
    pub roll_kp: f64,
    /// Aileron per roll rate k_dφ of the roll loop.
    #[schemars(extend("unit" = "s", "range" = "[-100, 100]"))]
    pub roll_kd_s: f64,
    /// Bank limit φ_max.
    #[schemars(extend("unit" = "deg", "range" = "[1, 80]"))]
    pub phi_max_deg: f64,
    /// Rate limit of the bank command.
    #[schemars(extend("unit" = "deg/s", "range" = "(0, 1000]"))]
    pub roll_rate_max_deg_s: f64,
    /// Time constant τ of the turn-rate reference (the command through 1/(τ s + 1)).
    #[schemars(extend("unit" = "s", "range" = "(0, 100]"))]
    pub turn_tau_s: f64,
    /// Integral time T_i of the turn-rate correction, ḃ = (r_ref − μ̇) / T_i.
    #[schemars(extend("unit" = "s", "range" = "(0, 1000]"))]
    pub turn_integral_time_s: f64,
    /// Rudder per washed-out yaw rate k_r of the yaw damper, δr = k_r (r − r_lp).
    #[schemars(extend("unit" = "s", "range" = "[-100, 100]"))]
    pub yaw_damper_gain_s: f64,
    /// Time constant of the yaw damper's washout (r_lp is r through 1/(τ s + 1)).
    #[schemars(extend("unit" = "s", "range" = "(0, 100]"))]
    pub yaw_damper_washout_s: f64,
    /// Rudder rate per sideslip k_iβ of the sideslip hold, İ_β = −k_iβ β (positive for
    /// a rudder whose positive deflection yaws the nose left).
    #[schemars(extend("unit" = "1/s", "range" = "[-100, 100]"))]
    pub sideslip_ki_per_s: f64,
    /// Elevator per pitch error k_pθ of the pitch loop, δe = I_θ + k_pθ (θ_c − θ) − k_dθ θ̇.
    #[schemars(extend("unit" = "rad/rad", "range" = "[-100, 100]"))]
    pub pitch_kp: f64,
    /// Integral gain k_iθ of the pitch loop, İ_θ = k_iθ (θ_c − θ).
    #[schemars(extend("unit" = "1/s", "range" = "[-100, 100]"))]
    pub pitch_ki_per_s: f64,
    /// Elevator per pitch rate θ̇, k_dθ, of the pitch loop.
    #[schemars(extend("unit" = "s", "range" = "[-100, 100]"))]
    pub pitch_kd_s: f64,
    /// Highest pitch command.
    #[schemars(extend("unit" = "deg", "range" = "[-80, 80]"))]
    pub theta_max_deg: f64,
    /// Lowest pitch command.
    #[schemars(extend("unit" = "deg", "range" = "[-80, 80]"))]
    pub theta_min_deg: f64,
    /// Angle of attack the pitch command may not ask beyond: θ_c ≤ θ + α_prot − α.
    #[schemars(extend("unit" = "deg", "range" = "[0, 40]"))]
    pub alpha_protect_deg: f64,
    /// Lead T_lead of the α protection on a rising nose, θ_c ≤ θ + α_prot − α − T_lead max(θ̇, 0).
    #[schemars(extend("unit" = "s", "range" = "[0, 10]"))]
    pub alpha_protect_lead_s: f64,
    /// Time constant of the climb-rate reference: the command through 1/(τ_c s + 1).
    #[schemars(extend("unit" = "s", "range" = "(0, 100]"))]
    pub climb_tau_s: f64,
    /// Lag T of the flight path behind the pitch (γ/θ ≈ 1/(T s + 1)), fed forward.
    #[schemars(extend("unit" = "s", "range" = "[0, 100]"))]
    pub path_lag_s: f64,
    /// Pitch per altitude error k_ph of the climb-rate loop.
    #[schemars(extend("unit" = "rad/m", "range" = "[0, 10]"))]
    pub altitude_kp_rad_m: f64,
    /// Integral gain k_ih of the climb-rate loop, İ_h = k_ih (h_r − h).
    #[schemars(extend("unit" = "rad/(m.s)", "range" = "[0, 10]"))]
    pub altitude_ki_rad_m_s: f64,
    /// Limit on the climb-rate command, both ways.
    #[schemars(extend("unit" = "m/s", "range" = "(0, 50]"))]
    pub climb_rate_max_mps: f64,
    /// Largest altitude error the climb-rate loop acts on (anti-windup).
    #[schemars(extend("unit" = "m", "range" = "(0, 1000]"))]
    pub altitude_error_max_m: f64,
    /// Throttle per airspeed error k_pV of the airspeed loop.
    #[schemars(extend("unit" = "s/m", "range" = "[0, 10]"))]
    pub airspeed_kp_s_m: f64,
    /// Integral gain k_iV of the airspeed loop, İ_V = k_iV (V_r − V), positive.
    #[schemars(extend("unit" = "1/m", "range" = "(0, 10]"))]
    pub airspeed_ki_per_m: f64,
    /// Throttle added per m/s of commanded climb (the weight's share along the path).
    #[schemars(extend("unit" = "s/m", "range" = "[0, 1]"))]
    pub throttle_per_climb_rate_s_m: f64,
    /// Lowest airspeed command (commands are clamped to it).
    #[schemars(extend("unit" = "m/s", "range" = "[1, 150]"))]
    pub airspeed_min_mps: f64,
    /// Highest airspeed command.
    #[schemars(extend("unit" = "m/s", "range" = "[1, 150]"))]
    pub airspeed_max_mps: f64,
    /// Lowest throttle command.
    #[schemars(extend("range" = "[0, 1]"))]
    pub delta_t_min: f64,
    /// Highest throttle command.
    #[schemars(extend("range" = "[0, 1]"))]
    pub delta_t_max: f64,
    /// Limit of the elevator, aileron and rudder commands, both ways.
    #[schemars(extend("unit" = "deg", "range" = "[1, 60]"))]
    pub surface_limit_deg: f64,
    /// Time without a new command, after at least one, that declares the link lost.
    #[schemars(extend("unit" = "s", "range" = "(0, 3600]"))]
    pub lost_link_timeout_s: f64,
}

/// Who the autopilot is listening to.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    /// No command yet: wings level, hold the first altitude and airspeed.
    Trim,
    /// Following the latest command.
    Commanded,
    /// No command for `lost_link_timeout_s`: wings level, hold the altitude at which
    /// the loss was declared and the last airspeed command.
    LostLink,
}

/// The commands in effect.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
struct Commands {
    turn_rate: f64,
    climb_rate: f64,
    airspeed: f64,
}

/// What the autopilot remembers between steps.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
struct AutopilotState {
    mode: Mode,
    /// `cmd_seq` of the latest command (0, the value of an unconnected port, at first).
    last_seq: i64,
    /// Ticks since the latest command was latched (saturating).
    since_cmd_ticks: u64,
    cmd: Commands,
    /// Whether the first update has engaged the loops (see [`engaged`]).
    engaged: bool,
    /// Filtered turn-rate reference, rad/s (counter-clockwise positive).
    turn_ref: f64,
    /// Turn-rate correction b added to the reference for the bank, rad/s.
    turn_bias: f64,
    /// The bank command of the last tick (the rate limit's anchor), rad.
    phi_cmd: f64,
    /// Altitude reference, m.
    h_ref: f64,
    /// Climb-rate loop integrator: the pitch it asks besides its P and feed-forward, rad.
    theta_i: f64,
    /// Pitch loop integrator: the elevator besides its PD, rad.
    elevator_i: f64,
    /// Airspeed reference: the command through 1/(τ_f s + 1), τ_f = k_pV / k_iV, m/s.
    v_ref: f64,
    /// Airspeed loop integrator: the throttle besides its P and feed-forward.
    throttle_i: f64,
    /// Yaw rate through the washout's low-pass, rad/s.
    r_lp: f64,
    /// Sideslip-hold integrator: the rudder it adds, rad.
    rudder_i: f64,
    /// Climb-rate reference c_f: the command through 1/(τ_c s + 1), m/s.
    climb_ref: f64,
    /// Aileron and rudder the laws add (bumpless engagement), rad.
    aileron_0: f64,
    rudder_0: f64,
    /// Whether the engine has been cut: throttle 0 for good.
    cut: bool,
}

/// The feedback at one tick: the airframe's outputs.
#[derive(Clone, Copy, Debug)]
struct Feedback {
    v: f64,
    phi: f64,
    theta: f64,
    /// Body rates p, q, r.
    w: Vec3,
    alpha: f64,
    beta: f64,
    /// Altitude and climb rate (z and ż in {U}).
    h: f64,
    h_dot: f64,
    /// Where the servos are: δe, δa, δr, and the throttle.
    surfaces: Vec3,
    throttle: f64,
}

impl Feedback {
    /// φ̇, θ̇ and μ̇ = −ψ̇ from the body rates (ch. 3): φ̇ and θ̇ are zero in a steady
    /// level turn, where p and q are not.
    fn euler_rates(&self) -> (f64, f64, f64) {
        let (sp, cp) = math::sin_cos(self.phi);
        let (st, ct) = math::sin_cos(self.theta.clamp(-1.4, 1.4));
        let [p, q, r] = self.w;
        let yaw_rate = (q * sp + r * cp) / ct;
        (p + yaw_rate * st, q * cp - r * sp, -yaw_rate)
    }
}

/// The guidance in effect at one tick.
struct Effective {
    mode: Mode,
    cmd: Commands,
    h_ref: f64,
}

/// The result of the laws at one tick, with what the anti-windup needs.
#[derive(Clone, Copy, Debug)]
struct Laws {
    delta_e: f64,
    delta_a: f64,
    delta_r: f64,
    delta_t: f64,
    phi_c: f64,
    theta_c: f64,
    /// The turn-rate error, and whether φ_c was clamped the way it pushes.
    e_r: f64,
    bank_held: bool,
    /// The altitude error acted on, and whether θ_c was clamped the way it pushes.
    e_h: f64,
    theta_held: bool,
    /// The pitch error, and whether δe was clamped the way the integrator pushes.
    e_theta: f64,
    elevator_held: bool,
    /// Whether δr was clamped the way the sideslip integrator pushes.
    rudder_held: bool,
    /// The airspeed error, and whether δt was clamped the way it pushes.
    e_v: f64,
    throttle_held: bool,
}

/// Kind `aerosonde_autopilot`: successive loop closure for the Aerosonde.
///
/// # Laws (each tick, from the airframe's outputs)
/// **Lateral.** The turn-rate command r (dμ/dt, positive counter-clockwise) is clamped
/// to ±g tan φ_max / V and filtered to r_ref with τ (exact for a command held over the
/// period). The bank command is the coordinated-turn bank of r_ref plus a correction,
/// φ_c = atan(−(r_ref + b) V / g) (the book's r = g tan φ / V), ḃ = (r_ref − μ̇) / T_i
/// with μ̇ = −(q sin φ + r cos φ) / cos θ measured: b removes what the feed-forward
/// misses (the roll loop's steady error, the rudder's side force). φ_c is clamped to
/// ±φ_max and rate-limited. The roll loop is the book's PD, δa = k_pφ (φ_c − φ) −
/// k_dφ φ̇. The rudder holds the sideslip at zero and damps the yaw: δr = I_β + k_r (r
/// − r_lp), İ_β = −k_iβ β, r_lp the yaw rate through the washout 1/(τ_w s + 1).
///
/// **Vertical.** The climb-rate command c (clamped to ±`climb_rate_max_mps`) passes
/// through 1/(τ_c s + 1) to c_f; an altitude reference h_r moves at c_f (kept within
/// `altitude_error_max_m` of h). The pitch command is the book's altitude-from-pitch
/// PI with the flight-path angle of the climb fed forward, path lag included:
/// θ_c = I_h + asin((c_f + T ċ_f) / V) + k_ph e_h, İ_h = k_ih e_h, e_h = h_r − h clamped
/// to the band, T the lag of the flight path behind the pitch (γ/θ ≈ 1/(T s + 1)).
/// θ_c is clamped to [θ_min, θ_max] and, the **α protection**, to θ + α_prot − α −
/// T_lead max(θ̇, 0): it never asks for more angle of attack than α_prot (12°, 3°
/// below the airframe's 15° limit), anticipating a rising nose. After an engine cut
/// at 24 m/s with the height held, α passes α_prot by 0.24° as the speed falls (by ≈ 1°
/// when the stopped propeller was the book's solid disc, braking at ≈ 6 m/s²). The pitch loop is the book's PD with an integrator added,
/// δe = I_θ + k_pθ (θ_c − θ) − k_dθ θ̇, İ_θ = k_iθ (θ_c − θ): θ reaches θ_c (the book's
/// PD alone reaches K_θDC θ_c) and the α protection holds α_prot.
///
/// **Airspeed.** The book's throttle PI on a reference V_r, the command V_c (clamped
/// to [airspeed_min, airspeed_max]) through 1/(τ_f s + 1) with τ_f = k_pV / k_iV,
/// which cancels the PI's zero: δt = I_V + k_pV (V_r − V) + k_c c_f, İ_V = k_iV (V_r −
/// V), k_c the throttle that holds the speed in a climb.
///
/// Roll and pitch damp on the Euler rates φ̇, θ̇ rather than the book's p, q: in a
/// steady turn q = ψ̇ sin φ cos θ is not zero, and a pitch damper on q would push the
/// nose down through every turn. Surfaces are clamped to ±`surface_limit_deg`, the
/// throttle to [δt_min, δt_max]; every integrator stops while its output is held at a
/// limit in the direction it pushes.
///
/// **Gains** are the book's design (ch. 6) for this airframe at 25 m/s and 100 m,
/// from its transfer-function coefficients; section `autopilot` of `models/vehicles/aerosonde.ron`
/// gives each gain's derivation (recomputed and pinned by the crate's tests). Step
/// responses measured on the shipped airframe at 25 m/s: turn rate 0.15 rad/s within
/// 5 % in 1.9 s, no overshoot; climb rate 2 m/s within 5 % in 3.6 s, overshoot 0.4 %;
/// airspeed 25 → 22 m/s within 2 % in 4.3 s, overshoot 0.5 %.
///
/// # Commands, the link and the cut
/// As the point-mass `autopilot`: commands are taken only when `cmd_seq` changes
/// (from 0, the value of an unconnected port) and held until it changes again; they
/// act from the next tick. Before the first command it holds wings level, the
/// altitude and the airspeed of its first tick. Once a command has arrived, when
/// none has for `lost_link_timeout_s`, `lost_link` becomes true and it flies wings
/// level (turn rate 0 through the turn filter), holds the altitude at which it
/// declared the loss and the last airspeed command; a new command clears it.
/// When `cut` is true at an update the throttle command is 0 from then on, for good
/// (the airframe stops its engine on the same signal), and the airspeed integrator
/// stops; the other loops fly on.
///
/// # Ports
/// | port | type | unit | rate | feedthrough |
/// |---|---|---|---|---|
/// | in `turn_rate_cmd` (optional, 0) | `f64` | `rad/s` | the block's | no (latched in update) |
/// | in `climb_rate_cmd` (optional, 0) | `f64` | `m/s` | the block's | no |
/// | in `airspeed_cmd` (optional, 0) | `f64` | `m/s` | the block's | no |
/// | in `cmd_seq` (optional, 0) | `i64` | `1` | the block's | no |
/// | in `cut` (optional, false) | `bool` | `1` | the block's | no |
/// | in `airspeed` | `f64` | `m/s` | the block's | yes |
/// | in `euler` | `Vec3` | `rad` | the block's | yes (roll, pitch used) |
/// | in `body_rates` | `Vec3` | `rad/s` | the block's | yes |
/// | in `alpha` | `f64` | `rad` | the block's | yes |
/// | in `beta` | `f64` | `rad` | the block's | yes |
/// | in `velocity` | `Vec3` | `m/s` | the block's | yes (climb rate = its z) |
/// | in `position` | `Vec3` | `m` | the block's | yes (altitude = its z) |
/// | in `surfaces` | `Vec3` | `rad` | the block's | yes (bumpless engagement) |
/// | in `throttle` | `f64` | `1` | the block's | yes (bumpless engagement) |
/// | out `delta_e` | `f64` | `rad` | the block's | from the feedback |
/// | out `delta_a` | `f64` | `rad` | the block's | from the feedback |
/// | out `delta_r` | `f64` | `rad` | the block's | from the feedback |
/// | out `delta_t` | `f64` | `1` | the block's | from the feedback |
/// | out `phi_cmd` | `f64` | `rad` | the block's | from the feedback (bank command) |
/// | out `theta_cmd` | `f64` | `rad` | the block's | from the feedback (pitch command) |
/// | out `lost_link` | `bool` | `1` | the block's | no (the state) |
///
/// # Example
/// Before any command, at its first tick, it asks for the surfaces and the throttle
/// where they are: a trimmed airframe stays trimmed.
/// ```
/// # use shipland_framework::{harness::Harness, registry::Registry, value::Value};
/// let mut registry = Registry::new();
/// shipland_aerosonde::register(&mut registry);
/// let mut h = Harness::new(&registry, "aerosonde_autopilot", "()", 100.0)?;
/// h.set_input("airspeed", Value::F64(25.0))?;
/// h.set_input("euler", Value::Vec3([0.0, 0.0895, 0.0]))?;
/// h.set_input("position", Value::Vec3([0.0, 0.0, 100.0]))?;
/// h.set_input("surfaces", Value::Vec3([-0.1148, 0.0, 0.0]))?;
/// h.set_input("throttle", Value::F64(0.3338))?;
/// h.step()?;
/// assert_eq!(h.f64("delta_e")?, -0.1148);
/// assert_eq!(h.f64("delta_t")?, 0.3338);
/// assert_eq!(h.output("lost_link")?, &Value::Bool(false));
/// # Ok::<(), String>(())
/// ```
pub struct AerosondeAutopilot {
    p: AerosondeAutopilotParams,
    dt: f64,
    /// Ticks without a command that make the link lost: ⌈timeout / dt⌉.
    timeout_ticks: u64,
    turn_decay: f64,
    washout_decay: f64,
    climb_decay: f64,
    airspeed_decay: f64,
    phi_max: f64,
    roll_step: f64,
    theta_range: (f64, f64),
    alpha_protect: f64,
    surface_limit: f64,
    state: AutopilotState,
    inputs: Inputs,
    out: Outputs,
}

struct Inputs {
    turn_rate_cmd: InputPort<f64>,
    climb_rate_cmd: InputPort<f64>,
    airspeed_cmd: InputPort<f64>,
    cmd_seq: InputPort<i64>,
    cut: InputPort<bool>,
    airspeed: InputPort<f64>,
    euler: InputPort<Vec3>,
    body_rates: InputPort<Vec3>,
    alpha: InputPort<f64>,
    beta: InputPort<f64>,
    velocity: InputPort<Vec3>,
    position: InputPort<Vec3>,
    surfaces: InputPort<Vec3>,
    throttle: InputPort<f64>,
}

struct Outputs {
    delta_e: OutputPort<f64>,
    delta_a: OutputPort<f64>,
    delta_r: OutputPort<f64>,
    delta_t: OutputPort<f64>,
    phi_cmd: OutputPort<f64>,
    theta_cmd: OutputPort<f64>,
    lost_link: OutputPort<bool>,
}

/// Moves `from` toward `to` by at most `step`.
fn rate_limit(to: f64, from: f64, step: f64) -> f64 {
    to.clamp(from - step, from + step)
}

/// Whether an integrator pushing by `push` should hold because `unclamped` is beyond
/// [lo, hi] on that side.
fn held(unclamped: f64, lo: f64, hi: f64, push: f64) -> bool {
    (unclamped >= hi && push > 0.0) || (unclamped <= lo && push < 0.0)
}

impl Kind for AerosondeAutopilot {
    const NAME: &'static str = "aerosonde_autopilot";
    const SUMMARY: &'static str =
        "Successive-loop-closure autopilot for the Aerosonde: turn-rate, climb-rate, airspeed, yaw damper, lost link";
    const DEFAULT_RATE_HZ: Option<f64> = Some(100.0);
    type Params = AerosondeAutopilotParams;
    fn defaults() -> String {
        crate::params::shipped_section("autopilot")
    }

    fn build(p: AerosondeAutopilotParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        check::ordered("theta_min_deg", p.theta_min_deg, "theta_max_deg", p.theta_max_deg)?;
        check::ordered(
            "airspeed_min_mps",
            p.airspeed_min_mps,
            "airspeed_max_mps",
            p.airspeed_max_mps,
        )?;
        check::ordered("delta_t_min", p.delta_t_min, "delta_t_max", p.delta_t_max)?;
        let dt = b.dt_s();
        let cmd = |b: &mut Builder, name: &str, unit: &str, what: &str| {
            b.optional_input::<f64>(name, unit, what, Value::F64(0.0))
        };
        let inputs = Inputs {
            turn_rate_cmd: cmd(
                b,
                "turn_rate_cmd",
                "rad/s",
                "turn rate asked for (dμ/dt, positive counter-clockwise)",
            ),
            climb_rate_cmd: cmd(b, "climb_rate_cmd", "m/s", "climb rate asked for"),
            airspeed_cmd: cmd(b, "airspeed_cmd", "m/s", "airspeed asked for"),
            cmd_seq: b.optional_input::<i64>(
                "cmd_seq",
                "1",
                "command counter: a command counts as received when it changes",
                Value::I64(0),
            ),
            cut: b.optional_input::<bool>("cut", "1", "engine cut: throttle 0 for good", Value::Bool(false)),
            airspeed: b.input::<f64>("airspeed", "m/s", "the aircraft's airspeed"),
            euler: b.input::<Vec3>("euler", "rad", "the aircraft's roll, pitch, yaw"),
            body_rates: b.input::<Vec3>("body_rates", "rad/s", "the aircraft's p, q, r"),
            alpha: b.input::<f64>("alpha", "rad", "the aircraft's angle of attack"),
            beta: b.input::<f64>("beta", "rad", "the aircraft's sideslip"),
            velocity: b.input::<Vec3>("velocity", "m/s", "the aircraft's ground velocity in {U}"),
            position: b.input::<Vec3>("position", "m", "the aircraft's position in {U} (altitude = z)"),
            surfaces: b.input::<Vec3>("surfaces", "rad", "where the elevator, aileron, rudder are"),
            throttle: b.input::<f64>("throttle", "1", "where the throttle is"),
        };
        let out = Outputs {
            delta_e: b.output::<f64>("delta_e", "rad", "elevator command, positive trailing edge down"),
            delta_a: b.output::<f64>("delta_a", "rad", "aileron command, positive rolls right"),
            delta_r: b.output::<f64>("delta_r", "rad", "rudder command, positive yaws the nose left"),
            delta_t: b.output::<f64>("delta_t", "1", "throttle command, 0…1"),
            phi_cmd: b.output::<f64>("phi_cmd", "rad", "bank command of the roll loop"),
            theta_cmd: b.output::<f64>("theta_cmd", "rad", "pitch command of the pitch loop"),
            lost_link: b.output::<bool>("lost_link", "1", "true while no command has arrived for the timeout"),
        };
        let i = &inputs;
        let feedback = [i.airspeed, i.alpha, i.beta, i.throttle];
        let feedback3 = [i.euler, i.body_rates, i.velocity, i.position, i.surfaces];
        for o in [
            out.delta_e,
            out.delta_a,
            out.delta_r,
            out.delta_t,
            out.phi_cmd,
            out.theta_cmd,
        ] {
            for f in feedback {
                b.feedthrough(f, o);
            }
            for f in feedback3 {
                b.feedthrough(f, o);
            }
        }
        Ok(Box::new(AerosondeAutopilot {
            dt,
            timeout_ticks: (p.lost_link_timeout_s / dt - 1e-9).ceil() as u64,
            turn_decay: math::exp(-dt / p.turn_tau_s),
            washout_decay: math::exp(-dt / p.yaw_damper_washout_s),
            climb_decay: math::exp(-dt / p.climb_tau_s),
            airspeed_decay: math::exp(-dt * p.airspeed_ki_per_m / p.airspeed_kp_s_m.max(f64::MIN_POSITIVE)),
            phi_max: p.phi_max_deg.to_radians(),
            roll_step: p.roll_rate_max_deg_s.to_radians() * dt,
            theta_range: (p.theta_min_deg.to_radians(), p.theta_max_deg.to_radians()),
            alpha_protect: p.alpha_protect_deg.to_radians(),
            surface_limit: p.surface_limit_deg.to_radians(),
            state: AutopilotState {
                mode: Mode::Trim,
                last_seq: 0,
                since_cmd_ticks: 0,
                cmd: Commands {
                    turn_rate: 0.0,
                    climb_rate: 0.0,
                    airspeed: 0.0,
                },
                engaged: false,
                turn_ref: 0.0,
                turn_bias: 0.0,
                phi_cmd: 0.0,
                h_ref: 0.0,
                theta_i: 0.0,
                elevator_i: 0.0,
                v_ref: 0.0,
                throttle_i: 0.0,
                r_lp: 0.0,
                rudder_i: 0.0,
                climb_ref: 0.0,
                aileron_0: 0.0,
                rudder_0: 0.0,
                cut: false,
            },
            p,
            inputs,
            out,
        }))
    }
}

impl AerosondeAutopilot {
    fn feedback(&self, ctx: &shipland_framework::component::Inputs<'_>) -> Result<Feedback, StepError> {
        let i = &self.inputs;
        let euler = ctx.input(i.euler);
        let fb = Feedback {
            v: ctx.input(i.airspeed),
            phi: euler[0],
            theta: euler[1],
            w: ctx.input(i.body_rates),
            alpha: ctx.input(i.alpha),
            beta: ctx.input(i.beta),
            h: ctx.input(i.position)[2],
            h_dot: ctx.input(i.velocity)[2],
            surfaces: ctx.input(i.surfaces),
            throttle: ctx.input(i.throttle),
        };
        let all = [
            fb.v,
            fb.phi,
            fb.theta,
            fb.w[0],
            fb.w[1],
            fb.w[2],
            fb.alpha,
            fb.beta,
            fb.h,
            fb.h_dot,
            fb.surfaces[0],
            fb.surfaces[1],
            fb.surfaces[2],
            fb.throttle,
        ];
        if all.iter().all(|x| x.is_finite()) {
            Ok(fb)
        } else {
            Err(StepError(format!(
                "feedback is not finite ({fb:?}): check what feeds the autopilot"
            )))
        }
    }

    /// The state as the laws see it: engaged at the first tick so that every command
    /// equals where its surface or the throttle is (with the pitch and bank commands
    /// at the attitude, the altitude and airspeed references at the aircraft's).
    fn engaged(&self, fb: &Feedback) -> AutopilotState {
        let mut s = self.state.clone();
        if s.engaged {
            return s;
        }
        let p = &self.p;
        let (phi_dot, theta_dot, _) = fb.euler_rates();
        s.engaged = true;
        s.cmd.airspeed = fb.v;
        s.h_ref = fb.h;
        s.v_ref = fb.v;
        s.phi_cmd = fb.phi;
        s.theta_i = fb.theta;
        s.elevator_i = fb.surfaces[0] + p.pitch_kd_s * theta_dot;
        s.aileron_0 = fb.surfaces[1] + p.roll_kd_s * phi_dot;
        s.rudder_0 = fb.surfaces[2];
        s.r_lp = fb.w[2];
        s.throttle_i = fb.throttle;
        s
    }

    /// The guidance at this tick before any command of this tick is latched: the
    /// state's, or the lost-link one if the timeout has just run out.
    fn effective(&self, s: &AutopilotState, fb: &Feedback) -> Effective {
        let mut cmd = s.cmd;
        if s.mode == Mode::Commanded && s.since_cmd_ticks >= self.timeout_ticks {
            cmd.turn_rate = 0.0;
            cmd.climb_rate = 0.0;
            return Effective {
                mode: Mode::LostLink,
                cmd,
                h_ref: fb.h,
            };
        }
        Effective {
            mode: s.mode,
            cmd,
            h_ref: s.h_ref,
        }
    }

    /// The control laws at one tick.
    fn laws(&self, s: &AutopilotState, e: &Effective, fb: &Feedback) -> Laws {
        let p = &self.p;
        let v = fb.v.max(1.0);
        let (phi_dot, theta_dot, mu_dot) = fb.euler_rates();
        let lim = self.surface_limit;
        // Lateral: the coordinated bank of the turn-rate reference and its correction,
        // the roll PD, the yaw damper and the sideslip hold.
        let phi_free = math::atan(-(s.turn_ref + s.turn_bias) * v / G);
        let phi_des = phi_free.clamp(-self.phi_max, self.phi_max);
        let e_r = s.turn_ref - mu_dot;
        // A larger turn rate counter-clockwise needs a more negative bank.
        let bank_held = held(-phi_free, -self.phi_max, self.phi_max, e_r);
        let phi_c = rate_limit(phi_des, s.phi_cmd, self.roll_step).clamp(-self.phi_max, self.phi_max);
        let delta_a = (s.aileron_0 + p.roll_kp * (phi_c - fb.phi) - p.roll_kd_s * phi_dot).clamp(-lim, lim);
        let delta_r_free = s.rudder_0 + s.rudder_i + p.yaw_damper_gain_s * (fb.w[2] - s.r_lp);
        let delta_r = delta_r_free.clamp(-lim, lim);
        let rudder_held = held(delta_r_free, -lim, lim, -p.sideslip_ki_per_s * fb.beta);
        // Vertical: climb rate and altitude → pitch (with the α protection) → elevator.
        let c = e.cmd.climb_rate.clamp(-p.climb_rate_max_mps, p.climb_rate_max_mps);
        let c_f = s.climb_ref;
        let c_f_rate = (c - c_f) / p.climb_tau_s;
        let e_h = (e.h_ref - fb.h).clamp(-p.altitude_error_max_m, p.altitude_error_max_m);
        let gamma_ff = math::asin(((c_f + p.path_lag_s * c_f_rate) / v).clamp(-1.0, 1.0));
        let theta_free = s.theta_i + gamma_ff + p.altitude_kp_rad_m * e_h;
        let (theta_lo, theta_max) = self.theta_range;
        let theta_hi =
            theta_max.min(fb.theta + self.alpha_protect - fb.alpha - p.alpha_protect_lead_s * theta_dot.max(0.0));
        let theta_c = theta_free.max(theta_lo).min(theta_hi);
        let theta_held = held(theta_free, theta_lo, theta_hi, e_h);
        let e_theta = theta_c - fb.theta;
        let delta_e_free = s.elevator_i + p.pitch_kp * e_theta - p.pitch_kd_s * theta_dot;
        let delta_e = delta_e_free.clamp(-lim, lim);
        let elevator_held = held(delta_e_free, -lim, lim, p.pitch_ki_per_s * e_theta);
        // Airspeed → throttle, with the climb fed forward.
        let e_v = s.v_ref - fb.v;
        let delta_t_free = s.throttle_i + p.airspeed_kp_s_m * e_v + p.throttle_per_climb_rate_s_m * c_f;
        let throttle_held = s.cut || held(delta_t_free, p.delta_t_min, p.delta_t_max, e_v);
        let delta_t = if s.cut {
            0.0
        } else {
            delta_t_free.clamp(p.delta_t_min, p.delta_t_max)
        };
        Laws {
            delta_e,
            delta_a,
            delta_r,
            delta_t,
            phi_c,
            theta_c,
            e_r,
            bank_held,
            e_h,
            theta_held,
            e_theta,
            elevator_held,
            rudder_held,
            e_v,
            throttle_held,
        }
    }
}

impl Component for AerosondeAutopilot {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let fb = self.feedback(ctx)?;
        let s = self.engaged(&fb);
        let e = self.effective(&s, &fb);
        let l = self.laws(&s, &e, &fb);
        let o = &self.out;
        ctx.set(o.delta_e, l.delta_e);
        ctx.set(o.delta_a, l.delta_a);
        ctx.set(o.delta_r, l.delta_r);
        ctx.set(o.delta_t, l.delta_t);
        ctx.set(o.phi_cmd, l.phi_c);
        ctx.set(o.theta_cmd, l.theta_c);
        ctx.set(o.lost_link, e.mode == Mode::LostLink);
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        let fb = self.feedback(ctx)?;
        let mut s = self.engaged(&fb);
        let e = self.effective(&s, &fb);
        let l = self.laws(&s, &e, &fb);
        let p = &self.p;
        let dt = self.dt;
        // Integrators, each stopped while its output is held at a limit the way it pushes.
        if !l.theta_held {
            s.theta_i += dt * p.altitude_ki_rad_m_s * l.e_h;
        }
        if !l.elevator_held {
            s.elevator_i += dt * p.pitch_ki_per_s * l.e_theta;
        }
        if !l.bank_held {
            s.turn_bias += dt * l.e_r / p.turn_integral_time_s;
        }
        if !l.rudder_held {
            s.rudder_i -= dt * p.sideslip_ki_per_s * fb.beta;
        }
        if !l.throttle_held {
            s.throttle_i += dt * p.airspeed_ki_per_m * l.e_v;
        }
        s.phi_cmd = l.phi_c;
        s.r_lp = fb.w[2] + (s.r_lp - fb.w[2]) * self.washout_decay;
        // The guidance from this tick on: the lost-link switch, then a new command.
        s.mode = e.mode;
        s.cmd = e.cmd;
        s.h_ref = e.h_ref;
        let seq = ctx.input(self.inputs.cmd_seq);
        if seq != s.last_seq {
            let cmd = Commands {
                turn_rate: ctx.input(self.inputs.turn_rate_cmd),
                climb_rate: ctx.input(self.inputs.climb_rate_cmd),
                airspeed: ctx.input(self.inputs.airspeed_cmd),
            };
            if !(cmd.turn_rate.is_finite() && cmd.climb_rate.is_finite() && cmd.airspeed.is_finite()) {
                return Err(StepError(format!("command {seq} is not finite: {cmd:?}")));
            }
            s.last_seq = seq;
            s.since_cmd_ticks = 0;
            s.mode = Mode::Commanded;
            s.cmd = cmd;
        }
        if ctx.input(self.inputs.cut) {
            s.cut = true;
        }
        // References: the airspeed prefilter, the turn-rate filter, the altitude.
        let v_c = s.cmd.airspeed.clamp(p.airspeed_min_mps, p.airspeed_max_mps);
        s.v_ref = v_c + (s.v_ref - v_c) * self.airspeed_decay;
        let v = fb.v.max(1.0);
        let r_max = G * math::tan(self.phi_max) / v;
        let r_c = s.cmd.turn_rate.clamp(-r_max, r_max);
        s.turn_ref = r_c + (s.turn_ref - r_c) * self.turn_decay;
        let limit = p.climb_rate_max_mps;
        let c = s.cmd.climb_rate.clamp(-limit, limit);
        // The altitude reference moves with the climb-rate reference while commanded;
        // a hold (trim, lost link) keeps its altitude while c_f fades out.
        if s.mode == Mode::Commanded {
            let band = p.altitude_error_max_m;
            s.h_ref = (s.h_ref + s.climb_ref * dt).clamp(fb.h - band, fb.h + band);
        }
        s.climb_ref = c + (s.climb_ref - c) * self.climb_decay;
        s.since_cmd_ticks = s.since_cmd_ticks.saturating_add(1);
        self.state = s;
        Ok(())
    }

    shipland_framework::state_in_field!(state);
}

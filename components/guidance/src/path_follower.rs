//! `path_follower`: the ground station's path-following controller (Kaminer et al.,
//! *Cooperative Control of Small UAVs for Naval Applications*, section IV). It flies segment 1 (a planned reference trajectory, or until a
//! planner exists a straight line to the glideslope's top) and segment 2 (the
//! glideslope), through turn-rate, climb-rate and airspeed commands to the
//! autopilot, and cuts the engine before the net.
//!
//! Calls, at each of the block's steps at time t:
//! - `output` reads no input: it publishes the command computed at the previous
//!   step (one period of computation and link delay, as a ground station has),
//!   with `cmd_seq` counting commands.
//! - `update` reads every input at t: takes a new UAV DGPS fix at its instant of
//!   validity, filters the UAV's barometric altitude, propagates both to t,
//!   forms the UAV's position and velocity relative to the net, decides the
//!   segment, and computes the next command (see [`crate::control`]).

use crate::approach::{Approach, ApproachParams, Fly, GoAround, Leg, Situation, TrackWind, WaveOff};
use crate::control::{CutRule, G, LateralDesign, LateralLaw, VerticalDesign, VerticalLaw};
use crate::estimation::{CvFilter, TrackerParams};
use crate::geometry::SerretFrenet;
use crate::reference::{self, ReferencePoint};
use crate::turn_tracker::{TurnRateModel, TurnTracker, WindModel};
use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};
use shipland_framework::component::{
    Builder, Component, FinishCtx, InputPort, LogLevel, Message, OutputCtx, OutputPort, StepError, UpdateCtx, Vec3,
};
use shipland_framework::math;
use shipland_framework::registry::Kind;
use shipland_framework::value::{Value, ValueType};

/// How segment 1 tracks a planned reference trajectory.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ReferenceTracking {
    /// Airspeed correction per metre the UAV lags the reference along its track.
    #[schemars(extend("unit" = "1/s", "range" = "[0, 100]"))]
    pub speed_gain_per_s: f64,
    /// Largest airspeed correction toward the planned point.
    #[schemars(extend("unit" = "m/s", "range" = "[0, 150]"))]
    pub speed_correction_max_mps: f64,
}

/// Parameters of [`PathFollower`]; defaults in `models/guidance/path_follower.ron`.
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PathFollowerParams {
    /// When to cut the engine: `TimeToGo(1.2)` or `Distance(25.0)` (or `Never`).
    ///
    /// The distance to the net in m, or the time to go in s, within 0–10 000.
    #[schemars(extend("range" = "[0, 10000]"))]
    pub cut: CutRule,
    /// Tracker of the UAV's DGPS fixes (horizontal; it turns its velocity at the
    /// modelled turn rate, see [`crate::turn_tracker`]).
    pub uav_filter: TrackerParams,
    /// Time constant of the autopilot's turn-rate loop, as the ground station models it.
    ///
    /// The modelled turn rate follows the command with this first-order lag.
    #[schemars(extend("unit" = "s", "range" = "(0, 10000]"))]
    pub turn_tau_s: f64,
    /// Time constant of the autopilot's airspeed loop, as the ground station models it.
    ///
    /// Following a planned airspeed V(t), the command is V + τ_V · dV/dt, so that
    /// a first-order response follows the plan instead of lagging it.
    #[schemars(extend("unit" = "s", "range" = "[0, 10000]"))]
    pub airspeed_tau_s: f64,
    /// The UAV tracker's wind state.
    pub wind: WindModel,
    /// Tracker of the UAV's barometric altitude.
    pub altitude_filter: TrackerParams,
    /// Design of the lateral loop: cross-track error → turn rate.
    pub lateral: LateralDesign,
    /// Design of the vertical loop: height above the line → climb rate.
    pub vertical: VerticalDesign,
    /// Bank limit of the autopilot, which bounds the turn-rate commands.
    ///
    /// Turn-rate commands are kept within g tan φ_max / v_c.
    #[schemars(extend("unit" = "deg", "range" = "[1, 80]"))]
    pub phi_max_deg: f64,
    /// How segment 1 tracks a planned reference trajectory.
    pub reference: ReferenceTracking,
    /// The approach: closure speed, wave-off gates, go-around (see [`crate::approach`]).
    pub approach: ApproachParams,
}

/// One command to the autopilot.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
struct Command {
    turn_rate: f64,
    climb_rate: f64,
    airspeed: f64,
}

/// What the follower reports with each command (for plots and tests).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
struct Diagnostics {
    p_e: Vec3,
    v_e: Vec3,
    along_track_to_net: f64,
    relative_position: Vec3,
}

/// The glideslope's inputs at one instant.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
struct Glide {
    t_s: f64,
    p_t: Vector3<f64>,
    p0: Vector3<f64>,
    tangent: Vector3<f64>,
    v_net: Vector3<f64>,
    v_c: f64,
}

impl Glide {
    /// The same glideslope carried to `t` with the net's velocity.
    fn at(&self, t: f64) -> Glide {
        let shift = self.v_net * (t - self.t_s);
        Glide {
            t_s: t,
            p_t: self.p_t + shift,
            p0: self.p0 + shift,
            ..*self
        }
    }
}

/// What the follower remembers between steps.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
struct FollowerState {
    /// The UAV's horizontal track, at its latest fix's instant of validity.
    uav: Option<TurnTracker>,
    /// The turn rates commanded, through the model of the autopilot's loop.
    turns: TurnRateModel,
    /// When the glideslope was captured, and how far from its top the UAV was then [m].
    captured_at: Option<(f64, f64)>,
    /// The planned airspeed at the last step (time, m/s), for its rate.
    plan_airspeed: Option<(f64, f64)>,
    /// The UAV's altitude filter, at the instant of its latest measurement.
    altitude: Option<CvFilter>,
    /// That instant [s] (the step's time when `baro_age` is 0).
    altitude_at: f64,
    /// 0 before guiding, 1 segment 1, 2 the glideslope, 3 going around.
    segment: i64,
    /// The ground station's estimate of the wind along the line flown.
    wind: TrackWind,
    /// The approach being flown, and its gates.
    approach: Approach,
    /// The go-around being flown, if any.
    go_around: Option<GoAround>,
    /// Every wave-off so far.
    wave_offs: Vec<WaveOff>,
    /// The last valid glideslope, for a wave-off when it stops being valid.
    last_glide: Option<Glide>,
    /// Where segment 1's straight line starts, relative to the net's centre [m].
    start_relative: Option<Vector3<f64>>,
    /// ∫ y dt [m s] and ∫ e dt [m s].
    lateral_integral: f64,
    vertical_integral: f64,
    cut: bool,
    /// Commands computed so far; the latest is published at the next output.
    seq: i64,
    command: Command,
    diagnostics: Diagnostics,
}

/// Kind `path_follower`: Serret–Frenet path following on the ground station.
///
/// # Measurements, relative to the net
/// Guidance is on the UAV's position **relative to the net's centre**, from
/// measurements only:
/// - horizontally, the UAV's DGPS fix (filtered by a constant-velocity tracker at
///   its instant of validity and propagated to now with its velocity: this
///   compensates the 0.12 s latency) minus the glideslope's `p_t` (the net
///   corners' DGPS, filtered and propagated the same way). The common-mode error
///   that every receiver shares cancels in the difference;
/// - vertically, the UAV's barometric altitude (filtered) minus `p_t`'s height,
///   the net barometer's (low-passed): relative baro altitude.
///
/// So r = p̂_UAV − p_t and w = v̂_UAV − v_net. The lines move with the net, so
/// **relative** velocity is what changes the cross-track and vertical errors,
/// and w is used for them. The along-track speed is left to the autopilot's
/// airspeed loop: `airspeed_cmd` is v_c (air-relative), moved as little as keeps
/// the closure speed on the net inside the approach's band, with the ground
/// station's own wind estimate from the telemetered `airspeed`
/// ([`crate::approach`]; v_c itself when no airspeed comes).
///
/// # Segments
/// - 0: waiting for a valid glideslope and a first UAV fix (no command: the
///   autopilot holds its trim).
/// - 1: **segment 1.** If input `reference` holds a valid [`ReferencePoint`], the
///   line through the planned point (propagated to now) along the planned
///   velocity, in {U}; `airspeed_cmd` = the planned airspeed (v_c if the plan
///   gives none) + sat(k_s · lag along track). The glideslope is captured when
///   the plan has ended (its reference no longer valid) and s* ≥ 0. Else a
///   straight line, fixed relative to the net, from where the UAV was when
///   guidance started to the glideslope's top p0.
/// - 2: **the glideslope**, from the moment of **capture**: the UAV's nearest
///   point on the glideslope has passed its top, s* = Tᵀ(p − p_t) + d ≥ 0
///   (the paper's s*, section IV), evaluated relative to the net. A UAV that starts past the
///   top goes to segment 2 at once.
/// - 3: **going around**, after a wave-off (a gate failed, the closure speed out
///   of reach, or on the glideslope a net estimate or a UAV measurement not valid
///   or too old): the breakaway turn, the leg back beside the glideslope, the
///   turn in, then segment 1 again for the next approach (`attempt` + 1); after
///   the last attempt the leg back goes on (the UAV is sent away). See
///   [`crate::approach`].
///
/// Limits: the lateral law assumes the UAV heads roughly along its line (it
/// controls the cross-track error and its rate, not the heading); a start
/// pointing away from the glideslope, or ahead of its top, needs a planned
/// segment 1 (the planner issue). The capture is a corner: the UAV overshoots
/// the glideslope by metres and settles in ≈ 15 s, long before the net (≥ 40 s
/// of glideslope at the ≈ 10 m/s closure).
///
/// On every line, with {F} = (T, N, B) its Serret–Frenet frame
/// ([`crate::geometry`]): p_e = (0, Nᵀ(p_line − p), Bᵀ(p_line − p)),
/// v_e = (v_c − Tᵀ v̂_UAV, −Nᵀ w, −Bᵀ w) (the along-track part as the paper writes
/// it, with the UAV's own ground velocity), and the lateral and vertical PIDs of
/// [`crate::control`] give the turn-rate and climb-rate commands (the autopilot's
/// `ClimbRate` mode).
///
/// **Engine cut**, in segment 2 only: `cut` becomes true, and stays true, when
/// the rule holds for the along-track distance to the net −Tᵀ r and the closure
/// speed Tᵀ w. After the cut the approach is no longer waved off.
///
/// **Results** (at the end): `approach.attempts`, `approach.wave_offs`,
/// `approach.wave_off_reasons` (each with its approach and time),
/// `approach.sent_away`, and the last capture's `capture_time_s` and
/// `capture_distance_to_top_m`.
///
/// # Ports
/// | port | type | unit | rate | feedthrough |
/// |---|---|---|---|---|
/// | in `p_t`, `p0` | `Vec3` | `m` | the block's (a `glideslope`) | no (read in update) |
/// | in `tangent` | `Vec3` | `1` | the block's | no |
/// | in `net_velocity` | `Vec3` | `m/s` | the block's | no |
/// | in `glideslope_valid` | `bool` | `1` | the block's | no |
/// | in `v_c` | `f64` | `m/s` | the block's | no |
/// | in `gps_position` | `Vec3` | `m` | any (the UAV's `dgps_receiver`) | no |
/// | in `gps_valid` | `bool` | `1` | any | no |
/// | in `gps_measured_at` | `f64` | `s` | any | no |
/// | in `baro_altitude` | `f64` | `m` | the block's (the UAV's `barometer`) | no |
/// | in `baro_valid` (optional, true) | `bool` | `1` | any (false until the first telemetry arrives over a link) | no |
/// | in `baro_age` (optional, 0) | `f64` | `s` | any (over a link: since the telemetry was sampled) | no |
/// | in `airspeed` (optional, 0: none) | `f64` | `m/s` | any (the UAV's, telemetered) | no |
/// | in `reference` (optional, no plan) | message `ReferencePoint` | `1` | any | no |
/// | out `turn_rate_cmd` | `f64` | `rad/s` | the block's | no (computed at the previous step) |
/// | out `climb_rate_cmd` | `f64` | `m/s` | the block's | no |
/// | out `airspeed_cmd` | `f64` | `m/s` | the block's | no |
/// | out `cmd_seq` | `i64` | `1` | the block's | no (+1 per command, 0 before the first) |
/// | out `cut` | `bool` | `1` | the block's | no (latched) |
/// | out `segment` | `i64` | `1` | the block's | no (0 waiting, 1, 2, 3 going around) |
/// | out `along_track_to_net` | `f64` | `m` | the block's | no |
/// | out `p_e` | `Vec3` | `m` | the block's | no |
/// | out `v_e` | `Vec3` | `m/s` | the block's | no |
/// | out `relative_position` | `Vec3` | `m` | the block's | no (r, estimated) |
/// | out `attempt` | `i64` | `1` | the block's | no (1 the first approach) |
/// | out `wind_along` | `f64` | `m/s` | the block's | no (along the line flown, + with it; 0 before any airspeed) |
///
/// # Example
/// A UAV 5 m left of a glideslope heading East is told to turn right:
/// ```
/// # use shipland_framework::{harness::Harness, value::Value};
/// # let registry = shipland_guidance::registry();
/// let mut h = Harness::new(&registry, "path_follower", "()", 20.0)?;
/// # use shipland_framework::math;
/// let (sg, cg) = math::sin_cos(6f64.to_radians());
/// h.set_input("p_t", Value::Vec3([0.0, 0.0, 9.0]))?;
/// h.set_input("p0", Value::Vec3([-400.0 * cg, 0.0, 9.0 + 400.0 * sg]))?;
/// h.set_input("tangent", Value::Vec3([cg, 0.0, -sg]))?;
/// h.set_input("glideslope_valid", Value::Bool(true))?;
/// h.set_input("v_c", Value::F64(20.0))?;
/// // 200 m before the net, on the slope's height, 5 m North (left).
/// h.set_input("gps_position", Value::Vec3([-200.0, 5.0, 30.0]))?;
/// h.set_input("gps_valid", Value::Bool(true))?;
/// h.set_input("baro_altitude", Value::F64(9.0 + 200.0 * sg / cg))?;
/// h.step()?; // computes the first command
/// h.step()?; // publishes it
/// assert_eq!(h.output("segment")?, &Value::I64(2));
/// assert_eq!(h.output("cmd_seq")?, &Value::I64(1));
/// assert!(h.f64("turn_rate_cmd")? < 0.0); // clockwise: to the right
/// assert_eq!(h.f64("airspeed_cmd")?, 20.0);
/// # Ok::<(), String>(())
/// ```
pub struct PathFollower {
    cut_rule: CutRule,
    uav_tuning: TrackerParams,
    altitude_tuning: TrackerParams,
    turn_tau_s: f64,
    airspeed_tau_s: f64,
    wind: WindModel,
    lateral: LateralLaw,
    vertical: VerticalLaw,
    tan_phi_max: f64,
    reference: ReferenceTracking,
    approach: ApproachParams,
    dt: f64,
    state: FollowerState,
    inputs: Inputs,
    outputs: Outputs,
}

struct Inputs {
    p_t: InputPort<Vec3>,
    p0: InputPort<Vec3>,
    tangent: InputPort<Vec3>,
    net_velocity: InputPort<Vec3>,
    glideslope_valid: InputPort<bool>,
    v_c: InputPort<f64>,
    gps_position: InputPort<Vec3>,
    gps_valid: InputPort<bool>,
    gps_measured_at: InputPort<f64>,
    baro_altitude: InputPort<f64>,
    baro_valid: InputPort<bool>,
    baro_age: InputPort<f64>,
    airspeed: InputPort<f64>,
    reference: InputPort<Message>,
}

struct Outputs {
    turn_rate_cmd: OutputPort<f64>,
    climb_rate_cmd: OutputPort<f64>,
    airspeed_cmd: OutputPort<f64>,
    cmd_seq: OutputPort<i64>,
    cut: OutputPort<bool>,
    segment: OutputPort<i64>,
    along_track_to_net: OutputPort<f64>,
    p_e: OutputPort<Vec3>,
    v_e: OutputPort<Vec3>,
    relative_position: OutputPort<Vec3>,
    attempt: OutputPort<i64>,
    wind_along: OutputPort<f64>,
}

/// Most modelled turn-rate steps kept: 60 s at 20 Hz.
const MAX_TURN_HISTORY: usize = 1200;

/// The line being followed at one step, and the UAV relative to it.
struct Target {
    frame: SerretFrenet,
    /// A point of the line, in the coordinates of `p`.
    p_line: Vector3<f64>,
    /// The UAV's position, in the line's coordinates.
    p: Vector3<f64>,
    /// The UAV's velocity relative to the line.
    w: Vector3<f64>,
    /// The line's own climb rate (0 for lines attached to the stabilised net).
    h_dot_line: f64,
    airspeed: f64,
}

impl Kind for PathFollower {
    const NAME: &'static str = "path_follower";
    const SUMMARY: &'static str = "Ground station: Serret-Frenet path following (segment 1, glideslope), turn/climb-rate and airspeed commands, engine cut";
    const DEFAULT_RATE_HZ: Option<f64> = Some(20.0);
    type Params = PathFollowerParams;
    fn defaults() -> String {
        include_str!("../../../models/guidance/path_follower.ron").to_string()
    }

    fn build(p: PathFollowerParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        // The schema checked every number against its range.
        let turn_tau_s = p.turn_tau_s;
        let airspeed_tau_s = p.airspeed_tau_s;
        let lateral = LateralLaw::new(&p.lateral);
        let vertical = VerticalLaw::new(&p.vertical);
        let phi_max = p.phi_max_deg;
        p.approach.check()?;
        let none = ReferencePoint::from_fields(&[]).to_value();
        let inputs = Inputs {
            p_t: b.input::<Vec3>("p_t", "m", "the net's estimated centre (glideslope.p_t)"),
            p0: b.input::<Vec3>("p0", "m", "the glideslope's top (glideslope.p0)"),
            tangent: b.input::<Vec3>("tangent", "1", "unit vector down the glideslope (glideslope.tangent)"),
            net_velocity: b.input::<Vec3>("net_velocity", "m/s", "the net's estimated velocity"),
            glideslope_valid: b.input::<bool>("glideslope_valid", "1", "whether the glideslope is valid"),
            v_c: b.input::<f64>("v_c", "m/s", "speed wanted along the glideslope (airspeed command)"),
            gps_position: b.input::<Vec3>("gps_position", "m", "the UAV's DGPS fix in {U}"),
            gps_valid: b.input::<bool>("gps_valid", "1", "whether the UAV's receiver has a fix"),
            gps_measured_at: b.input::<f64>("gps_measured_at", "s", "instant of validity of the UAV's fix"),
            baro_altitude: b.input::<f64>("baro_altitude", "m", "the UAV's barometric altitude"),
            baro_valid: b.optional_input::<bool>(
                "baro_valid",
                "1",
                "baro_altitude holds a measurement (false: it is skipped)",
                Value::Bool(true),
            ),
            baro_age: b.optional_input::<f64>(
                "baro_age",
                "s",
                "how old baro_altitude is at this instant (0: measured now)",
                Value::F64(0.0),
            ),
            airspeed: b.optional_input::<f64>(
                "airspeed",
                "m/s",
                "the UAV's airspeed, telemetered (0: none; then no wind estimate, and v_c is commanded)",
                Value::F64(0.0),
            ),
            reference: b.optional_input_of::<Message>(
                "reference",
                ValueType::Message(reference::message_type()),
                "1",
                "segment 1's planned trajectory (a ReferencePoint; none when unconnected)",
                none,
            ),
        };
        let outputs = Outputs {
            turn_rate_cmd: b.output::<f64>("turn_rate_cmd", "rad/s", "turn rate asked of the autopilot"),
            climb_rate_cmd: b.output::<f64>("climb_rate_cmd", "m/s", "climb rate asked of the autopilot"),
            airspeed_cmd: b.output::<f64>("airspeed_cmd", "m/s", "airspeed asked of the autopilot"),
            cmd_seq: b.output::<i64>("cmd_seq", "1", "command counter (+1 per command)"),
            cut: b.output::<bool>("cut", "1", "engine cut, latched"),
            segment: b.output::<i64>("segment", "1", "0 waiting, 1 segment 1, 2 glideslope, 3 going around"),
            along_track_to_net: b.output::<f64>(
                "along_track_to_net",
                "m",
                "distance to the net along the glideslope's tangent",
            ),
            p_e: b.output::<Vec3>("p_e", "m", "position error in the Serret-Frenet frame"),
            v_e: b.output::<Vec3>("v_e", "m/s", "velocity error in the Serret-Frenet frame"),
            relative_position: b.output::<Vec3>("relative_position", "m", "the UAV relative to the net, estimated"),
            attempt: b.output::<i64>(
                "attempt",
                "1",
                "the approach being flown (1 the first; +1 per go-around)",
            ),
            wind_along: b.output::<f64>(
                "wind_along",
                "m/s",
                "the ground station's estimate of the wind along the line flown, + with the flight (0 before any)",
            ),
        };
        Ok(Box::new(PathFollower {
            cut_rule: p.cut,
            uav_tuning: p.uav_filter,
            altitude_tuning: p.altitude_filter,
            turn_tau_s,
            airspeed_tau_s,
            wind: p.wind,
            lateral,
            vertical,
            tan_phi_max: math::tan(phi_max.to_radians()),
            reference: p.reference,
            approach: p.approach,
            dt: b.dt_s(),
            state: FollowerState {
                uav: None,
                turns: TurnRateModel::new(),
                altitude: None,
                altitude_at: 0.0,
                captured_at: None,
                plan_airspeed: None,
                segment: 0,
                wind: TrackWind::default(),
                approach: Approach::first(),
                go_around: None,
                wave_offs: Vec::new(),
                last_glide: None,
                start_relative: None,
                lateral_integral: 0.0,
                vertical_integral: 0.0,
                cut: false,
                seq: 0,
                command: Command::default(),
                diagnostics: Diagnostics::default(),
            },
            inputs,
            outputs,
        }))
    }
}

fn finite(v: Vec3) -> bool {
    v.iter().all(|x| x.is_finite())
}

impl PathFollower {
    /// Takes the UAV's measurements at `t`.
    fn measure(&mut self, ctx: &UpdateCtx<'_>) -> Result<(), StepError> {
        let i = &self.inputs;
        let s = &mut self.state;
        if ctx.input(i.gps_valid) {
            let (p, at) = (ctx.input(i.gps_position), ctx.input(i.gps_measured_at));
            if !(finite(p) && at.is_finite()) {
                return Err(StepError(format!(
                    "the UAV's fix is not finite ({p:?} at {at} s): check what feeds the path follower"
                )));
            }
            let horizontal = Vector2::new(p[0], p[1]);
            match &mut s.uav {
                Some(tr) if at > tr.t_s => tr.measure(horizontal, at, &s.turns, &self.uav_tuning, &self.wind),
                Some(_) => {}
                None => s.uav = Some(TurnTracker::start(horizontal, at, &self.uav_tuning, &self.wind)),
            }
            if let Some(tr) = &s.uav {
                s.turns.forget_before(tr.t_s);
            }
        }
        if !ctx.input(i.baro_valid) {
            return Ok(());
        }
        let h = ctx.input(i.baro_altitude);
        if !h.is_finite() {
            return Err(StepError(format!("baro_altitude is {h}: check the UAV's barometer")));
        }
        let age = ctx.input(i.baro_age);
        if !(age.is_finite() && age >= 0.0) {
            return Err(StepError(format!(
                "baro_age is {age} s: it must be a finite age, 0 or more (check what feeds it)"
            )));
        }
        // A measurement `age` old is taken at its own instant, and the filter is
        // propagated from there to each step's time when used (`guide`); with age 0
        // that is this step, one period after the last.
        let (r, q) = (
            self.altitude_tuning.measurement_sigma_m * self.altitude_tuning.measurement_sigma_m,
            self.altitude_tuning.accel_psd_m2_s3,
        );
        let t = ctx.time_s();
        let at = t - age;
        match &mut s.altitude {
            Some(f) if age == 0.0 => {
                f.predict(self.dt, q);
                f.update(h, r);
                s.altitude_at = t;
            }
            // Over a link: only a newer measurement than the filter's (telemetry
            // repeats what it holds between frames).
            Some(f) if at > s.altitude_at + 1e-9 => {
                f.predict(at - s.altitude_at, q);
                f.update(h, r);
                s.altitude_at = at;
            }
            Some(_) => {}
            None => {
                s.altitude = Some(CvFilter::start(h, &self.altitude_tuning));
                s.altitude_at = at;
            }
        }
        Ok(())
    }

    /// Segment 1's straight line, or the planned reference when there is one.
    /// `relative`: the UAV's (position, velocity) relative to the net; `uav`: in {U}.
    fn segment_one(
        &self,
        t: f64,
        v_c: f64,
        relative: (Vector3<f64>, Vector3<f64>),
        r0: Vector3<f64>,
        plan: ReferencePoint,
        uav: (Vector3<f64>, Vector3<f64>),
    ) -> Option<Target> {
        if plan.valid {
            let velocity = Vector3::from(plan.velocity);
            let frame = SerretFrenet::along(velocity)?;
            let p_line = plan.position_at(t);
            let lag = frame.t.dot(&(p_line - uav.0));
            let k = &self.reference;
            let dv = (k.speed_gain_per_s * lag).clamp(-k.speed_correction_max_mps, k.speed_correction_max_mps);
            return Some(Target {
                frame,
                p_line,
                p: uav.0,
                w: uav.1 - velocity,
                h_dot_line: velocity.z,
                airspeed: if plan.airspeed > 0.0 { plan.airspeed } else { v_c } + dv,
            });
        }
        let start = self.state.start_relative?;
        Some(Target {
            frame: SerretFrenet::along(r0 - start)?,
            p_line: r0,
            p: relative.0,
            w: relative.1,
            h_dot_line: 0.0,
            airspeed: v_c,
        })
    }

    /// The glideslope at `t`: the inputs when valid (and whether they were); else,
    /// once guiding, the last valid one carried along with the net; `None` before.
    fn glide(&mut self, ctx: &UpdateCtx<'_>) -> Result<Option<(Glide, bool)>, StepError> {
        let i = &self.inputs;
        let t = ctx.time_s();
        if !ctx.input(i.glideslope_valid) {
            let s = &self.state;
            return Ok(s.last_glide.filter(|_| s.segment > 0).map(|g| (g.at(t), false)));
        }
        let (p_t, p0, tangent, v_net) = (
            ctx.input(i.p_t),
            ctx.input(i.p0),
            ctx.input(i.tangent),
            ctx.input(i.net_velocity),
        );
        let v_c = ctx.input(i.v_c);
        if !(finite(p_t) && finite(p0) && finite(v_net) && v_c.is_finite()) {
            return Err(StepError(
                "the glideslope's outputs are not finite: check the glideslope".into(),
            ));
        }
        let g = Glide {
            t_s: t,
            p_t: p_t.into(),
            p0: p0.into(),
            tangent: tangent.into(),
            v_net: v_net.into(),
            v_c,
        };
        self.state.last_glide = Some(g);
        Ok(Some((g, true)))
    }

    /// The next command from the inputs at `t`, or `None` while guidance cannot start.
    fn guide(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<Option<(Command, Diagnostics)>, StepError> {
        let (airspeed_in, reference_in) = (self.inputs.airspeed, self.inputs.reference);
        let t = ctx.time_s();
        let (Some(track), Some(alt)) = (self.state.uav, self.state.altitude) else {
            return Ok(None);
        };
        let Some((g, glide_valid)) = self.glide(ctx)? else {
            return Ok(None);
        };
        let Some(glide) = SerretFrenet::along(g.tangent) else {
            return Err(StepError(format!(
                "the glideslope's tangent {:?} has no horizontal direction: check the glideslope",
                g.tangent
            )));
        };
        let v_c = g.v_c;
        let (ph, vh) = track.at(t, &self.state.turns);
        let alt_now = alt.at(t - self.state.altitude_at);
        let (uav_p, uav_v) = (ph.push(alt_now[0]), vh.push(alt_now[1]));
        // Relative to the net: the stabilised net has no vertical velocity.
        let r = uav_p - g.p_t;
        let w = uav_v - g.v_net;
        let r0 = g.p0 - g.p_t;
        let length = r0.norm();
        let t_h = glide.t.xy().normalize();
        let to_go = -glide.t.dot(&r);
        let airspeed = ctx.input(airspeed_in);
        // s* ≥ 0: the nearest point on the glideslope has passed its top.
        let captured = glide.t.dot(&r) + length >= 0.0;
        let mut plan = ReferencePoint::from_fields(ctx.input(reference_in));
        let s = &mut self.state;
        // The planned airspeed, led by the autopilot's airspeed response.
        if plan.valid && plan.airspeed > 0.0 {
            let rate = match s.plan_airspeed {
                Some((t0, v0)) if t > t0 => (plan.airspeed - v0) / (t - t0),
                _ => 0.0,
            };
            s.plan_airspeed = Some((t, plan.airspeed));
            plan.airspeed += self.airspeed_tau_s * rate;
        } else {
            s.plan_airspeed = None;
        }
        if s.segment == 0 {
            s.segment = 1;
            s.start_relative = Some(r);
        }
        // Going around: its legs, until it hands over to a new approach.
        if let Some(mut go) = s.go_around {
            let fly = go.step(&self.approach.go_around, r, uav_v.xy(), r0, t_h);
            s.go_around = Some(go);
            if !matches!(fly, Fly::Approach) {
                return Ok(Some(self.go_around_command(fly, glide, r, w, v_c, to_go)));
            }
            self.start_approach(r);
        }
        let s = &mut self.state;
        // A UAV on a planned segment 1 is captured when its plan ends there (a
        // planned path may pass beside the top on its way).
        if s.segment == 1 && captured && !plan.valid {
            s.segment = 2;
            s.captured_at = Some((t, (r - r0).norm()));
        }
        let planned = s.segment == 1 && plan.valid;
        let one = if s.segment == 1 {
            self.segment_one(t, v_c, (r, w), r0, plan, (uav_p, uav_v))
        } else {
            None
        };
        let mut target = match one {
            Some(target) => target,
            None => {
                // Segment 2, or a segment-1 line of no length (started at p0).
                if self.state.segment != 2 {
                    self.state.captured_at = Some((t, (r - r0).norm()));
                }
                self.state.segment = 2;
                Target {
                    frame: glide,
                    p_line: Vector3::zeros(),
                    p: r,
                    w,
                    h_dot_line: 0.0,
                    airspeed: v_c,
                }
            }
        };
        // The airspeed that keeps the closure on the net in its band (a plan
        // gives its own).
        let line_h = target.frame.t.xy().try_normalize(1e-9).unwrap_or(t_h);
        // The wind along it, from the airspeed the UAV telemeters and its track
        // (once the tracker knows the UAV's velocity to 1 m/s).
        let velocity_known = track.p[(2, 2)] + track.p[(3, 3)] < 1.0;
        if airspeed.is_finite() && airspeed > 1.0 && velocity_known {
            let tau = self.approach.wind_tau_s;
            self.state
                .wind
                .update(line_h, uav_v.xy(), airspeed, uav_v.z, self.dt, tau);
        }
        let (band_airspeed, reach) = Approach::airspeed(&self.approach, v_c, line_h, g.v_net.xy(), &self.state.wind);
        if !planned {
            target.airspeed = band_airspeed;
        }
        let f = target.frame;
        let mut errors = f.errors(target.p_line, target.p, target.w, v_c);
        errors.v_e.x = v_c - f.t.dot(&uav_v);
        // Whether this approach can still succeed.
        let s = &mut self.state;
        if !s.cut {
            let on_slope = s.segment == 2;
            let age = |since: f64| t - since;
            let max_age = self.approach.max_estimate_age_s;
            let invalid = if !on_slope {
                None
            } else if !glide_valid {
                Some("the net estimate is not valid (the glideslope has no valid DGPS of the net)".to_string())
            } else if age(track.t_s) > max_age {
                Some(format!(
                    "the UAV's DGPS fix is {:.1} s old, beyond {max_age} s",
                    age(track.t_s)
                ))
            } else if age(s.altitude_at) > max_age {
                Some(format!(
                    "the UAV's barometric altitude is {:.1} s old, beyond {max_age} s",
                    age(s.altitude_at)
                ))
            } else {
                None
            };
            let now = Situation {
                to_go_m: on_slope.then_some(to_go),
                lateral_m: -errors.p_e[1],
                vertical_m: -errors.p_e[2],
                reachable_closure_mps: reach,
                top_airspeed_mps: self.approach.airspeed_max_of_v_c * v_c,
                invalid,
            };
            if let Some(reason) = s.approach.check(&self.approach, &now) {
                self.wave_off(ctx, reason);
                let s = &mut self.state;
                let mut go = s.go_around.unwrap_or(GoAround {
                    leg: Leg::Breakaway,
                    leaving: false,
                });
                let fly = go.step(&self.approach.go_around, r, uav_v.xy(), r0, t_h);
                s.go_around = Some(go);
                return Ok(Some(self.go_around_command(fly, glide, r, w, v_c, to_go)));
            }
        }
        let s = &mut self.state;
        let u = target.airspeed.max(1.0);
        let r_max = G * self.tan_phi_max / u;
        let (turn_rate, lat_next) =
            self.lateral
                .command(-errors.p_e[1], -errors.v_e[1], s.lateral_integral, u, r_max, self.dt);
        let (climb_rate, vert_next) = self.vertical.command(
            &f,
            -errors.p_e[2],
            target.w,
            target.h_dot_line,
            s.vertical_integral,
            self.dt,
        );
        s.lateral_integral = lat_next;
        s.vertical_integral = vert_next;
        if s.segment == 2 && !s.cut && self.cut_rule.cuts(to_go, glide.t.dot(&w)) {
            s.cut = true;
        }
        Ok(Some((
            Command {
                turn_rate,
                climb_rate,
                airspeed: target.airspeed,
            },
            Diagnostics {
                p_e: errors.p_e.into(),
                v_e: errors.v_e.into(),
                along_track_to_net: to_go,
                relative_position: r.into(),
            },
        )))
    }

    /// Ends the approach being flown for `reason`: a go-around, or, after the
    /// last attempt, the UAV sent away.
    fn wave_off(&mut self, ctx: &mut UpdateCtx<'_>, reason: String) {
        let s = &mut self.state;
        let (attempt, most) = (s.approach.attempt, self.approach.max_attempts);
        let leaving = attempt >= most;
        let next = if leaving {
            format!("that was the last of max_attempts {most}: the UAV is sent away")
        } else {
            format!("going around for approach {}", attempt + 1)
        };
        ctx.log(
            LogLevel::Info,
            format!("approach {attempt} waved off: {reason}; {next}"),
        );
        s.wave_offs.push(WaveOff {
            time_s: ctx.time_s(),
            attempt,
            reason,
        });
        s.go_around = Some(GoAround {
            leg: Leg::Breakaway,
            leaving,
        });
        s.segment = 3;
        s.lateral_integral = 0.0;
        s.vertical_integral = 0.0;
    }

    /// A go-around hands over to a new approach from `r`: segment 1, a straight
    /// line to the glideslope's top.
    fn start_approach(&mut self, r: Vector3<f64>) {
        let s = &mut self.state;
        s.go_around = None;
        s.approach = Approach {
            attempt: s.approach.attempt + 1,
            next_gate: 0,
        };
        s.segment = 1;
        s.start_relative = Some(r);
        s.lateral_integral = 0.0;
        s.vertical_integral = 0.0;
    }

    /// The command for one leg of a go-around: a turn at the bank limit holding a
    /// height, or a line relative to the net; at the approach airspeed v_c.
    fn go_around_command(
        &mut self,
        fly: Fly,
        glide: SerretFrenet,
        r: Vector3<f64>,
        w: Vector3<f64>,
        v_c: f64,
        to_go: f64,
    ) -> (Command, Diagnostics) {
        let u = v_c.max(1.0);
        let r_max = G * self.tan_phi_max / u;
        let s = &mut self.state;
        let level = SerretFrenet::along(Vector3::new(glide.t.x, glide.t.y, 0.0)).unwrap_or(glide);
        let (f, p_line, turn) = match fly {
            Fly::Line { p_line, direction } => (SerretFrenet::along(direction).unwrap_or(level), p_line, None),
            Fly::Turn { turn_rate_sign, height } => {
                (level, Vector3::new(r.x, r.y, height), Some(turn_rate_sign * r_max))
            }
            // Not reached (a new approach starts instead): wings level.
            Fly::Approach => (level, r, Some(0.0)),
        };
        let errors = f.errors(p_line, r, w, v_c);
        let turn_rate = match turn {
            Some(rate) => rate,
            None => {
                let (rate, next) =
                    self.lateral
                        .command(-errors.p_e[1], -errors.v_e[1], s.lateral_integral, u, r_max, self.dt);
                s.lateral_integral = next;
                rate
            }
        };
        let (climb_rate, next) = self
            .vertical
            .command(&f, -errors.p_e[2], w, 0.0, s.vertical_integral, self.dt);
        s.vertical_integral = next;
        (
            Command {
                turn_rate,
                climb_rate,
                airspeed: v_c,
            },
            Diagnostics {
                p_e: errors.p_e.into(),
                v_e: errors.v_e.into(),
                along_track_to_net: to_go,
                relative_position: r.into(),
            },
        )
    }
}

impl Component for PathFollower {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let (o, s) = (&self.outputs, &self.state);
        ctx.set(o.turn_rate_cmd, s.command.turn_rate);
        ctx.set(o.climb_rate_cmd, s.command.climb_rate);
        ctx.set(o.airspeed_cmd, s.command.airspeed);
        ctx.set(o.cmd_seq, s.seq);
        ctx.set(o.cut, s.cut);
        ctx.set(o.segment, s.segment);
        ctx.set(o.along_track_to_net, s.diagnostics.along_track_to_net);
        ctx.set(o.p_e, s.diagnostics.p_e);
        ctx.set(o.v_e, s.diagnostics.v_e);
        ctx.set(o.relative_position, s.diagnostics.relative_position);
        ctx.set(o.attempt, i64::from(s.approach.attempt));
        ctx.set(o.wind_along, s.wind.along_mps.unwrap_or(0.0));
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        self.measure(ctx)?;
        if let Some((command, diagnostics)) = self.guide(ctx)? {
            let s = &mut self.state;
            s.command = command;
            s.diagnostics = diagnostics;
            s.seq += 1;
        }
        // The command in effect from the next step (it is published there), as the
        // tracker's model of the turn the UAV will fly.
        let s = &mut self.state;
        let r = if s.seq > 0 { s.command.turn_rate } else { 0.0 };
        let t = ctx.time_s();
        s.turns.advance(t + self.dt, self.dt, self.turn_tau_s, r);
        // The history is needed from the latest fix's instant on (before the first
        // fix, from a little more than a latency ago); and it is bounded, should
        // the fixes stop (the tracker then takes the oldest turns as straight).
        s.turns.forget_before(s.uav.map_or(t - 1.0, |tr| tr.t_s));
        while s.turns.history.len() > MAX_TURN_HISTORY {
            s.turns.history.pop_front();
        }
        Ok(())
    }

    /// When and how far from the glideslope's top (both as the ground station
    /// estimates them) the UAV was captured.
    fn finish(&mut self, ctx: &mut FinishCtx<'_>) {
        let s = &self.state;
        if let Some((t, d)) = s.captured_at {
            ctx.report("capture_time_s", t);
            ctx.report("capture_distance_to_top_m", d);
        }
        ctx.report("approach.attempts", s.approach.attempt);
        ctx.report("approach.wave_offs", s.wave_offs.len());
        if !s.wave_offs.is_empty() {
            let reasons: Vec<String> = s
                .wave_offs
                .iter()
                .map(|w| format!("approach {} at {:.1} s: {}", w.attempt, w.time_s, w.reason))
                .collect();
            ctx.report("approach.wave_off_reasons", reasons.join("; "));
        }
        ctx.report("approach.sent_away", s.go_around.is_some_and(|g| g.leaving));
    }

    shipland_framework::state_in_field!(state);
}

#[cfg(test)]
mod tests;

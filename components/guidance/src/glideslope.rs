//! `glideslope`: the ground station's estimate of the net and of the glideslope
//! attached to it (Kaminer et al., *Cooperative Control of Small UAVs for Naval
//! Applications*, section III), from the two net-corner DGPS receivers and the
//! net's barometer — never from the ship's truth.
//!
//! Calls, at each of the block's steps at time t:
//! - `output` reads only `approach_airspeed` (the vehicle's constant, passed on as
//!   `v_c`): it propagates the latest estimates to t (the net's centre with its
//!   estimated velocity: this compensates the DGPS latency) and writes the
//!   glideslope built from them. So the block breaks every loop through the net's
//!   sensors.
//! - `update` reads the inputs at t: when both receivers have published a fix
//!   newer than the last one used, the pair is taken at its instant of validity
//!   (`measured_at`): the centre filter and the diagonal's heading are updated
//!   there. The net's barometer is low-passed at every step.

use crate::estimation::{Track, TrackerParams};
use crate::geometry::{self, Glideslope};
use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};
use shipland_framework::check;
use shipland_framework::component::{Builder, Component, InputPort, OutputCtx, OutputPort, StepError, UpdateCtx, Vec3};
use shipland_framework::math;
use shipland_framework::registry::Kind;

/// Parameters of [`GlideslopeEstimator`]; defaults in `models/guidance/glideslope.ron`.
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GlideslopeParams {
    /// Glideslope angle γ* (6 by default).
    #[schemars(extend("unit" = "deg", "range" = "[0.1, 45]"))]
    pub gamma_deg: f64,
    /// Glideslope length d, from its top p0 to the net's centre.
    #[schemars(extend("unit" = "m", "range" = "(0, 10000]"))]
    pub length_m: f64,
    /// Tuning of the filter on the net's centre (the mean of the two antennas).
    pub center_filter: TrackerParams,
    /// Error of the diagonal p2 − p1 per horizontal axis.
    ///
    /// How much to trust the diagonal as a heading sensor against the track's
    /// course.
    #[schemars(extend("unit" = "m", "range" = "[0.001, 100]"))]
    pub diagonal_sigma_m: f64,
    /// Time constant of the low-pass on the diagonal's heading.
    #[schemars(extend("unit" = "s", "range" = "(0, 10000]"))]
    pub diagonal_tau_s: f64,
    /// Time constant of the low-pass on the net's barometric altitude.
    #[schemars(extend("unit" = "s", "range" = "(0, 10000]"))]
    pub height_tau_s: f64,
    /// Heading accuracy at which the glideslope becomes valid.
    ///
    /// It is `valid` once the heading's standard deviation is below this.
    #[schemars(extend("unit" = "deg", "range" = "(0, 180]"))]
    pub valid_heading_sigma_deg: f64,
}

/// The approach airspeeds the block passes on, m/s: the airframes' schema range.
pub const APPROACH_AIRSPEED_MPS: (f64, f64) = (1.0, 150.0);

/// What the estimator remembers between steps.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
struct GlideslopeState {
    /// The horizontal track of the net's centre, at its latest instant of validity.
    center: Option<Track>,
    /// Instant of validity of the latest pair of fixes used, s.
    last_fix_s: Option<f64>,
    /// Low-passed heading from the diagonal [rad], and the diagonal's horizontal
    /// length [m] (it sets how good a heading sensor the diagonal is).
    diagonal: Option<(f64, f64)>,
    /// Low-passed net altitude [m].
    height: Option<f64>,
}

/// The estimate at one time.
#[derive(Clone, Copy, Debug)]
struct Estimate {
    line: Glideslope,
    velocity: Vector3<f64>,
    heading: f64,
    heading_sigma: f64,
}

/// Kind `glideslope`: the net's centre, normal and heading, and the stabilised
/// glideslope attached to it.
///
/// # What it computes
/// From the fixes p1, p2 of the antennas at the net's lower starboard and upper
/// port corners and the net barometer's altitude h_b:
///
/// ```text
/// centre, horizontal:  c = ½ (p1 + p2)_xy  →  constant-velocity Kalman filter
///                      (per axis; state at the fixes' instant of validity t_m)
///                      p_t,xy(t) = ĉ(t_m) + v̂ (t − t_m)          (latency compensated)
/// height:              p_t,z = low-pass(h_b, height_tau_s)         (no heave, no pitch)
/// heading:             ψ_d = atan2(d_y, d_x) − π/2,  d = (p2 − p1)_xy, low-passed
///                      ψ_v = atan2(v̂_y, v̂_x)                       (the centre's course)
///                      ψ̂ = ψ_v + w · wrap(ψ_d − ψ_v),  w = σ_v² / (σ_v² + σ_d²)
///                      σ_v² = P_vv / ‖v̂‖²,  σ_d = diagonal_sigma_m / ‖d‖
/// glideslope:          n̂ = −(cos ψ̂, sin ψ̂, 0)                      (aft)
///                      p0 = p_t + d R_γ* n̂,   T = −R_γ* n̂           (see [`crate::geometry`])
/// ```
///
/// **Stabilised.** The line translates with the net's estimated centre but takes
/// from the ship only its heading: the direction uses the horizontal part of
/// p2 − p1 (roll changes its length, not its direction) and the track's course,
/// the height the low-passed barometer. So the line neither rolls, pitches nor
/// heaves with the deck. The slow centre filter also smooths out the centre's
/// sway with the roll (the net's centre is 9 m above the centre of gravity).
///
/// **Heading.** The diagonal of a 6 m net measured with ≈ 1 m receiver errors is
/// a poor heading sensor: σ_d ≈ 1.2 m / 6 m ≈ 0.2 rad (11°), and the receivers'
/// own errors wander with τ = 60 s, so averaging does not help much. The ship
/// keeps a steady course, so the course of the centre's track is a far better
/// one: with the shipped tuning its σ falls below 1° within ≈ 3 s of the first
/// fixes and to ≈ 0.04° (by the filter's covariance) after half a minute.
/// Measured over ten sea-state-3 runs (`models/autoland_sea_state_3.ron`, every
/// default error on): RMS heading error 0.26° from 5 to 15 s, 0.09°
/// from 15 to 30 s and 0.10° after (largest 0.25°), against the diagonal's 11°. The two are
/// fused by their variances; the diagonal matters only in the first seconds and
/// when the ship is (nearly) stopped, where the course is undefined. This assumes
/// heading = course over the ground (no crab from wind or current), as the ship
/// model has it; a crab angle would enter the heading as a bias. `heading_sigma`
/// is the fused standard deviation by the filter's own (white-noise) accounting:
/// the receivers' slowly wandering errors make the true one somewhat larger.
///
/// **Speed.** v_c, the airspeed wanted along the glideslope, is the vehicle's own
/// approach airspeed: input `approach_airspeed` (a UAV subgraph's, from its
/// airframe's parameter file), passed on unchanged. A value outside 1–150 m/s (the
/// airframes' airspeed range) stops the run with the port's name.
///
/// **Valid** once both receivers and the barometer have been heard and
/// `heading_sigma` is below `valid_heading_sigma_deg`; before that every vector
/// output is 0.
///
/// # Ports
/// | port | type | unit | rate | feedthrough |
/// |---|---|---|---|---|
/// | in `p1`, `p2` | `Vec3` | `m` | any (held) | no (read in update) |
/// | in `p1_valid`, `p2_valid` | `bool` | `1` | any | no |
/// | in `p1_measured_at`, `p2_measured_at` | `f64` | `s` | any | no |
/// | in `net_altitude` | `f64` | `m` | any | no |
/// | in `approach_airspeed` | `f64` | `m/s` | any (the UAV's) | → `v_c` |
/// | out `p_t` | `Vec3` | `m` | the block's | no (state, propagated to t) |
/// | out `n_hat` | `Vec3` | `1` | the block's | no |
/// | out `p0` | `Vec3` | `m` | the block's | no |
/// | out `tangent` | `Vec3` | `1` | the block's | no |
/// | out `net_velocity` | `Vec3` | `m/s` | the block's | no (z = 0: stabilised) |
/// | out `heading` | `f64` | `rad` | the block's | no |
/// | out `heading_sigma` | `f64` | `rad` | the block's | no |
/// | out `v_c` | `f64` | `m/s` | the block's | `approach_airspeed` |
/// | out `valid` | `bool` | `1` | the block's | no |
///
/// # Example
/// A net on a ship steaming East at 10 m/s, its corners measured without error:
/// ```
/// # use shipland_framework::{harness::Harness, value::Value};
/// # let registry = shipland_guidance::registry();
/// let mut h = Harness::new(&registry, "glideslope", "()", 20.0)?;
/// h.set_input("net_altitude", Value::F64(9.0))?;
/// h.set_input("approach_airspeed", Value::F64(20.0))?; // the UAV's
/// for k in 0..200 {
///     // 5 Hz fixes of the corners (W 6 m, H 4 m, centre at x = −45 + 10 t, 9 m up).
///     let t_m = 0.2 * (k / 4) as f64;
///     let x = -45.0 + 10.0 * t_m;
///     for (port, y, z) in [("p1", -3.0, 7.0), ("p2", 3.0, 11.0)] {
///         h.set_input(port, Value::Vec3([x, y, z]))?;
///         h.set_input(&format!("{port}_valid"), Value::Bool(true))?;
///         h.set_input(&format!("{port}_measured_at"), Value::F64(t_m))?;
///     }
///     h.step()?;
/// }
/// h.output_only()?; // t = 10 s: the centre has moved to x = 55
/// assert_eq!(h.output("valid")?, &Value::Bool(true));
/// let p0 = shipland_guidance::vec3(&h, "p0")?;
/// // p0 = p_t + 400 m · (−cos 6°, 0, sin 6°)
/// assert!((p0[0] - (55.0 - 397.809)).abs() < 1e-3 && p0[1].abs() < 1e-6 && (p0[2] - 50.811).abs() < 1e-3);
/// # Ok::<(), String>(())
/// ```
pub struct GlideslopeEstimator {
    gamma_rad: f64,
    length_m: f64,
    center_tuning: TrackerParams,
    diagonal_sigma_m: f64,
    diagonal_tau_s: f64,
    /// e^(−dt/τ_h) of the height low-pass over one period.
    height_decay: f64,
    valid_sigma_rad: f64,
    state: GlideslopeState,
    inputs: Inputs,
    outputs: Outputs,
}

struct Inputs {
    p1: InputPort<Vec3>,
    p1_valid: InputPort<bool>,
    p1_at: InputPort<f64>,
    p2: InputPort<Vec3>,
    p2_valid: InputPort<bool>,
    p2_at: InputPort<f64>,
    net_altitude: InputPort<f64>,
    approach_airspeed: InputPort<f64>,
}

struct Outputs {
    p_t: OutputPort<Vec3>,
    n_hat: OutputPort<Vec3>,
    p0: OutputPort<Vec3>,
    tangent: OutputPort<Vec3>,
    net_velocity: OutputPort<Vec3>,
    heading: OutputPort<f64>,
    heading_sigma: OutputPort<f64>,
    v_c: OutputPort<f64>,
    valid: OutputPort<bool>,
}

impl Kind for GlideslopeEstimator {
    const NAME: &'static str = "glideslope";
    const SUMMARY: &'static str =
        "Ground station: net centre, heading and the stabilised glideslope from the net's DGPS pair and barometer";
    const DEFAULT_RATE_HZ: Option<f64> = Some(20.0);
    type Params = GlideslopeParams;
    fn defaults() -> String {
        include_str!("../../../models/guidance/glideslope.ron").to_string()
    }

    fn build(p: GlideslopeParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        // The schema checked every number against its range.
        let (gamma_deg, length_m) = (p.gamma_deg, p.length_m);
        let (diagonal_sigma_m, diagonal_tau_s) = (p.diagonal_sigma_m, p.diagonal_tau_s);
        let (height_tau_s, valid_sigma) = (p.height_tau_s, p.valid_heading_sigma_deg);
        let inputs = Inputs {
            p1: b.input::<Vec3>(
                "p1",
                "m",
                "DGPS fix of antenna 1, the net's lower starboard corner, {U}",
            ),
            p1_valid: b.input::<bool>("p1_valid", "1", "whether antenna 1 has a fix"),
            p1_at: b.input::<f64>("p1_measured_at", "s", "instant of validity of p1"),
            p2: b.input::<Vec3>("p2", "m", "DGPS fix of antenna 2, the net's upper port corner, {U}"),
            p2_valid: b.input::<bool>("p2_valid", "1", "whether antenna 2 has a fix"),
            p2_at: b.input::<f64>("p2_measured_at", "s", "instant of validity of p2"),
            net_altitude: b.input::<f64>("net_altitude", "m", "the net barometer's altitude (z in {U})"),
            approach_airspeed: b.input::<f64>(
                "approach_airspeed",
                "m/s",
                "the UAV's approach airspeed (its airframe's), passed on as v_c",
            ),
        };
        let outputs = Outputs {
            p_t: b.output::<Vec3>("p_t", "m", "estimated net centre now: the glideslope's bottom end"),
            n_hat: b.output::<Vec3>("n_hat", "1", "the net's normal, horizontal, pointing aft"),
            p0: b.output::<Vec3>("p0", "m", "the glideslope's top, p_t + d R n_hat"),
            tangent: b.output::<Vec3>("tangent", "1", "unit vector down the glideslope, toward the net"),
            net_velocity: b.output::<Vec3>("net_velocity", "m/s", "estimated velocity of the net's centre (z = 0)"),
            heading: b.output::<f64>("heading", "rad", "estimated ship heading, from East counter-clockwise"),
            heading_sigma: b.output::<f64>("heading_sigma", "rad", "standard deviation of `heading`"),
            v_c: b.output::<f64>("v_c", "m/s", "speed wanted along the glideslope (air-relative)"),
            valid: b.output::<bool>("valid", "1", "whether the glideslope is known well enough to fly"),
        };
        b.feedthrough(inputs.approach_airspeed, outputs.v_c);
        Ok(Box::new(GlideslopeEstimator {
            gamma_rad: gamma_deg.to_radians(),
            length_m,
            center_tuning: p.center_filter,
            diagonal_sigma_m,
            diagonal_tau_s,
            height_decay: math::exp(-b.dt_s() / height_tau_s),
            valid_sigma_rad: valid_sigma.to_radians(),
            state: GlideslopeState {
                center: None,
                last_fix_s: None,
                diagonal: None,
                height: None,
            },
            inputs,
            outputs,
        }))
    }
}

impl GlideslopeEstimator {
    /// The estimate propagated to `t_s`, once everything has been heard.
    fn estimate(&self, t_s: f64) -> Option<Estimate> {
        let s = &self.state;
        let (track, (psi_d, diag_len), height) = (s.center?, s.diagonal?, s.height?);
        let (c, v) = track.at(t_s);
        let var_d = {
            let sd = self.diagonal_sigma_m / diag_len.max(0.1);
            sd * sd
        };
        let speed2 = v.norm_squared();
        let (heading, var) = if speed2 > 0.0 {
            let var_v = track.velocity_variance() / speed2;
            let psi_v = math::atan2(v.y, v.x);
            let w = var_v / (var_v + var_d);
            (
                math::wrap_pi(psi_v + w * math::wrap_pi(psi_d - psi_v)),
                var_v * var_d / (var_v + var_d),
            )
        } else {
            (psi_d, var_d)
        };
        let line = geometry::glideslope_from_heading(c.push(height), heading, self.gamma_rad, self.length_m);
        Some(Estimate {
            line,
            velocity: v.push(0.0),
            heading,
            heading_sigma: math::sqrt(var),
        })
    }

    /// Takes a new pair of fixes, if both receivers have one newer than the last used.
    fn take_fixes(&mut self, p1: Vec3, at1: f64, p2: Vec3, at2: f64) {
        let s = &mut self.state;
        if s.last_fix_s.is_some_and(|last| at1 <= last || at2 <= last) {
            return;
        }
        // Both fixes at the later instant of validity (the same instant when the
        // receivers share a measurement grid, as the shipped ones do).
        let t_m = at1.max(at2);
        let v = s.center.map_or(Vector2::zeros(), |tr| tr.at(t_m).1);
        let shift = |p: Vec3, at: f64| Vector3::from(p) + (v * (t_m - at)).push(0.0);
        let (q1, q2) = (shift(p1, at1), shift(p2, at2));
        let centre = (q1 + q2).xy() * 0.5;
        match &mut s.center {
            Some(tr) => tr.measure(centre, t_m, &self.center_tuning),
            None => s.center = Some(Track::start(centre, t_m, &self.center_tuning)),
        }
        let psi = geometry::heading_from_diagonal(q1, q2);
        let len = math::hypot(q2.x - q1.x, q2.y - q1.y);
        s.diagonal = Some(match (s.diagonal, s.last_fix_s) {
            (Some((psi_f, len_f)), Some(last)) => {
                let a = -math::expm1(-(t_m - last) / self.diagonal_tau_s);
                (
                    math::wrap_pi(psi_f + a * math::wrap_pi(psi - psi_f)),
                    len_f + a * (len - len_f),
                )
            }
            _ => (psi, len),
        });
        s.last_fix_s = Some(t_m);
    }
}

impl Component for GlideslopeEstimator {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let v_c = ctx.input(self.inputs.approach_airspeed);
        if !(APPROACH_AIRSPEED_MPS.0..=APPROACH_AIRSPEED_MPS.1).contains(&v_c) {
            return Err(StepError(format!(
                "input `approach_airspeed` is {} m/s, outside [{}, {}] m/s (the airframes' airspeed range); check \
                 what feeds it (a UAV's `approach_airspeed`, its airframe's `approach_airspeed_mps`)",
                check::short_number(v_c),
                APPROACH_AIRSPEED_MPS.0,
                APPROACH_AIRSPEED_MPS.1
            )));
        }
        let o = &self.outputs;
        ctx.set(o.v_c, v_c);
        match self.estimate(ctx.time_s()) {
            Some(e) => {
                ctx.set(o.p_t, e.line.p_t.into());
                ctx.set(o.n_hat, e.line.n_hat.into());
                ctx.set(o.p0, e.line.p0.into());
                ctx.set(o.tangent, e.line.tangent.into());
                ctx.set(o.net_velocity, e.velocity.into());
                ctx.set(o.heading, e.heading);
                ctx.set(o.heading_sigma, e.heading_sigma);
                ctx.set(o.valid, e.heading_sigma <= self.valid_sigma_rad);
            }
            None => {
                for port in [o.p_t, o.n_hat, o.p0, o.tangent, o.net_velocity] {
                    ctx.set(port, [0.0; 3]);
                }
                ctx.set(o.heading, 0.0);
                ctx.set(o.heading_sigma, math::PI);
                ctx.set(o.valid, false);
            }
        }
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        let i = &self.inputs;
        let (p1, p2) = (ctx.input(i.p1), ctx.input(i.p2));
        let (at1, at2) = (ctx.input(i.p1_at), ctx.input(i.p2_at));
        if ctx.input(i.p1_valid) && ctx.input(i.p2_valid) {
            if !(p1.iter().chain(&p2).all(|x| x.is_finite()) && at1.is_finite() && at2.is_finite()) {
                return Err(StepError(format!(
                    "net fixes are not finite (p1 {p1:?} at {at1} s, p2 {p2:?} at {at2} s): check what feeds the glideslope"
                )));
            }
            self.take_fixes(p1, at1, p2, at2);
        }
        let h = ctx.input(self.inputs.net_altitude);
        if !h.is_finite() {
            return Err(StepError(format!("net_altitude is {h}: check the net's barometer")));
        }
        let s = &mut self.state;
        s.height = Some(match s.height {
            Some(f) => h + (f - h) * self.height_decay,
            None => h,
        });
        Ok(())
    }

    shipland_framework::state_in_field!(state);
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;
    use shipland_framework::harness::Harness;
    use shipland_framework::math;
    use shipland_framework::rng::RngStream;
    use shipland_framework::value::Value;

    /// Feeds a bench one step of fixes of a net whose centre is at `c`, heading
    /// `psi`, the fixes valid at `t_m`, each corner with its own error.
    fn feed(h: &mut Harness, c: [f64; 3], psi: f64, t_m: f64, e1: [f64; 2], e2: [f64; 2]) {
        let port = [-math::sin(psi), math::cos(psi)];
        for (name, side, dz, e) in [("p1", -3.0, -2.0, e1), ("p2", 3.0, 2.0, e2)] {
            let p = [c[0] + side * port[0] + e[0], c[1] + side * port[1] + e[1], c[2] + dz];
            h.set_input(name, Value::Vec3(p)).unwrap();
            h.set_input(&format!("{name}_valid"), Value::Bool(true)).unwrap();
            h.set_input(&format!("{name}_measured_at"), Value::F64(t_m)).unwrap();
        }
    }

    fn vec3(h: &Harness, port: &str) -> [f64; 3] {
        crate::vec3(h, port).unwrap()
    }

    /// A bench at `rate_hz`, its UAV's approach airspeed 20 m/s.
    fn bench(rate_hz: f64) -> Harness {
        let mut h = Harness::new(&crate::registry(), "glideslope", "()", rate_hz).unwrap();
        h.set_input("approach_airspeed", Value::F64(20.0)).unwrap();
        h
    }

    #[test]
    fn the_latency_is_compensated_with_the_estimated_velocity() {
        // Fixes published 0.12 s after their instant of validity (5 Hz, as the
        // shipped receivers): once the filter has the velocity, p_t is the centre
        // *now*, not 0.12 s ago (1.2 m behind at 10 m/s). Noise-free: only the
        // start's transient is left (it decays with the filter's ≈ 0.07 rad/s
        // bandwidth: after 120 s, e^(−8) of metres).
        let mut h = bench(20.0);
        let psi = 0.3;
        let v = [10.0 * math::cos(psi), 10.0 * math::sin(psi)];
        h.set_input("net_altitude", Value::F64(9.0)).unwrap();
        for k in 0..2400 {
            let t = k as f64 * 0.05;
            // The latest fix published by t: made at a multiple of 0.2 s, ≥ 0.12 s ago.
            let t_m = ((t - 0.12 + 1e-9) / 0.2).floor() * 0.2;
            if t_m >= 0.0 {
                feed(&mut h, [v[0] * t_m, v[1] * t_m, 9.0], psi, t_m, [0.0; 2], [0.0; 2]);
            }
            h.step().unwrap();
        }
        h.output_only().unwrap();
        let t = h.time().as_secs_f64();
        let p_t = vec3(&h, "p_t");
        let want = Vector3::new(v[0] * t, v[1] * t, 9.0);
        assert!((Vector3::from(p_t) - want).norm() < 1e-3, "p_t {p_t:?} at {t} s");
        assert!((h.f64("heading").unwrap() - psi).abs() < 1e-6);
        let nv = vec3(&h, "net_velocity");
        assert!((nv[0] - v[0]).abs() < 1e-5 && (nv[1] - v[1]).abs() < 1e-5 && nv[2] == 0.0);
    }

    #[test]
    fn the_fused_heading_beats_the_diagonal_alone() {
        // Per-corner horizontal errors of the shipped size (σ 0.85 m per axis),
        // white here so that the statistics are clean. The diagonal alone has
        // σ ≈ √2 · 0.85 / 6 rad ≈ 11.5° per fix; its τ = 10 s low-pass over fixes
        // every 0.2 s (a = 1 − e^(−0.02), variance × a/(2 − a) = 0.01) would still
        // leave ≈ 1.15°. The fused heading rests on the track's course: after 60 s
        // its σ by the filter is a few hundredths of a degree. 200 runs of 60 s.
        let mut rng = RngStream::new(9, "glideslope", "test");
        let (mut s2, mut claimed2, runs) = (0.0, 0.0, 200);
        for _ in 0..runs {
            let mut h = bench(5.0);
            h.set_input("net_altitude", Value::F64(9.0)).unwrap();
            for k in 0..300 {
                let t = 0.2 * k as f64;
                let e = |rng: &mut RngStream| [0.85 * rng.normal(), 0.85 * rng.normal()];
                let (e1, e2) = (e(&mut rng), e(&mut rng));
                feed(&mut h, [10.0 * t, 0.0, 9.0], 0.0, t, e1, e2);
                h.step().unwrap();
            }
            h.output_only().unwrap();
            let err = h.f64("heading").unwrap();
            s2 += err * err;
            claimed2 += h.f64("heading_sigma").unwrap().powi(2);
        }
        let rms = (s2 / runs as f64).sqrt().to_degrees();
        let claimed = (claimed2 / runs as f64).sqrt().to_degrees();
        eprintln!("fused heading RMS error {rms}°, claimed {claimed}°");
        // At least 10 times better than the low-passed diagonal alone (1.15°).
        assert!(rms < 0.115, "fused heading RMS error {rms}°");
        // The claimed σ is not optimistic: the RMS of 200 draws has a relative
        // standard error of 1/√400 = 5 %, so RMS ≤ 1.2 × claimed holds unless the
        // claim is too small. (It may be pessimistic: the filter allows the ship an
        // acceleration that this straight track does not have.)
        assert!(rms <= 1.2 * claimed, "RMS {rms}°, claimed {claimed}°");
    }

    #[test]
    fn the_line_neither_rolls_pitches_nor_heaves_with_the_deck() {
        // The net's corners rolling ±5° about the centre and the barometer heaving
        // ±1 m with a 9 s period: the glideslope's direction stays put (the
        // diagonal's horizontal direction does not depend on roll), and its height
        // moves by at most the heave's amplitude through the τ = 10 s low-pass:
        // 1 m / √(1 + (10 · 2π/9)²) ≈ 0.14 m.
        let mut h = bench(20.0);
        let mut lo: f64 = f64::INFINITY;
        let mut hi: f64 = f64::NEG_INFINITY;
        for k in 0..4000 {
            let t = 0.05 * k as f64;
            let w = math::TAU / 9.0;
            let roll = 5f64.to_radians() * math::sin(w * t);
            h.set_input("net_altitude", Value::F64(9.0 + math::sin(w * t))).unwrap();
            let (s, c) = math::sin_cos(roll);
            for (name, side) in [("p1", -1.0), ("p2", 1.0)] {
                // (0, ±3, ±2) rolled about x: y = 3c − 2s, z = 3s + 2c.
                let (y, z) = (side * (3.0 * c - 2.0 * s), side * (3.0 * s + 2.0 * c));
                h.set_input(name, Value::Vec3([10.0 * t, y, 9.0 + z])).unwrap();
                h.set_input(&format!("{name}_valid"), Value::Bool(true)).unwrap();
                h.set_input(&format!("{name}_measured_at"), Value::F64(t)).unwrap();
            }
            h.step().unwrap();
            if t > 100.0 {
                let tan = vec3(&h, "tangent");
                assert!(tan[1].abs() < 1e-9, "tangent {tan:?}");
                let z = vec3(&h, "p_t")[2];
                lo = lo.min(z);
                hi = hi.max(z);
            }
        }
        let amplitude = 0.5 * (hi - lo);
        // The continuous first-order gain; the discrete filter at 20 Hz differs from
        // it by < 1e-4 here, and the peaks seen on the 20 Hz grid by
        // 1 − cos(ωT/2) < 2e-4 of the amplitude.
        let want = 1.0 / (1.0 + (10.0 * math::TAU / 9.0).powi(2)).sqrt();
        eprintln!("stabilised height moves ±{amplitude} m, first-order gain {want}");
        assert!(
            (amplitude - want).abs() < 1e-3,
            "height moves ±{amplitude} m, want ±{want} m"
        );
    }

    #[test]
    fn it_is_invalid_until_it_has_heard_everything() {
        let mut h = bench(20.0);
        h.step().unwrap();
        assert_eq!(h.output("valid").unwrap(), &Value::Bool(false));
        assert_eq!(vec3(&h, "tangent"), [0.0; 3]);
        // One fix only: the heading from the diagonal alone (σ ≈ 11°) is too poor.
        feed(&mut h, [0.0, 0.0, 9.0], 0.0, 0.0, [0.0; 2], [0.0; 2]);
        h.step().unwrap();
        h.step().unwrap();
        assert_eq!(h.output("valid").unwrap(), &Value::Bool(false));
        assert!(h.f64("heading_sigma").unwrap() > 0.1);
    }

    #[test]
    fn v_c_is_the_uav_s_approach_airspeed_and_one_out_of_range_stops_the_run() {
        // Passed on at the same instant (feedthrough), whatever the estimator knows.
        let mut h = bench(20.0);
        h.step().unwrap();
        assert_eq!(h.f64("v_c").unwrap(), 20.0);
        h.set_input("approach_airspeed", Value::F64(22.8)).unwrap();
        h.output_only().unwrap();
        assert_eq!(h.f64("v_c").unwrap(), 22.8);
        h.set_input("approach_airspeed", Value::F64(0.5)).unwrap();
        assert_eq!(
            h.output_only().unwrap_err(),
            "input `approach_airspeed` is 0.5 m/s, outside [1, 150] m/s (the airframes' airspeed range); check what \
             feeds it (a UAV's `approach_airspeed`, its airframe's `approach_airspeed_mps`)"
        );
    }

    #[test]
    fn bad_parameters_are_refused_by_name() {
        let reg = crate::registry();
        let err = |p: &str| Harness::new(&reg, "glideslope", p, 20.0).err().unwrap();
        assert_eq!(
            err("(gamma_deg: 0.0)"),
            "gamma_deg must be within [0.1, 45] deg (got 0); glideslope angle γ* (6 by default)"
        );
        assert_eq!(
            err("(length_m: -400.0)"),
            "length_m must be within (0, 10000] m (got -400); glideslope length d, from its top p0 to the net's centre"
        );
        assert_eq!(
            err("(center_filter: (measurement_sigma_m: 0.0, accel_psd_m2_s3: 1e-6, initial_velocity_sigma_mps: 20.0))"),
            "center_filter.measurement_sigma_m must be within [0.001, 100] m (got 0); standard deviation of one \
             position measurement"
        );
    }
}

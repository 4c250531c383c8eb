//! `ship`: a frigate on a steady course and speed, heaving, rolling and pitching in
//! a seaway, carrying the recovery net.
//!
//! Calls: `build` draws the seaway once from the ship's stream `seaway` and folds
//! each wave's gains into a [`ResponseTerm`]; `output` writes every port for the
//! current step from those terms (the sum of their phasors, turned one step at a
//! time and recomputed exactly every 1000 steps, [`crate::phasor`]: nothing is
//! integrated); `update` advances the ship's clock by one period. The saved state
//! is that clock and the stream's position.

use crate::frame::attitude;
use crate::net::{NetGeometry, NetParams};
use crate::phasor::Phasors;
use crate::rao::{EncounteredWave, Hull, HullParams};
use crate::response::{ResponseMoments, ResponseTerm, response_moments};
use crate::seaway::{SeaParams, Seaway};
use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, OutputCtx, OutputPort, StepError, UpdateCtx, Vec3};
use shipland_framework::math;
use shipland_framework::registry::Kind;
use shipland_framework::rng::RngStream;
use shipland_framework::schema::ParamSchema;
use shipland_framework::state::{self, StateError};
use shipland_framework::time::Time;

/// Parameters of [`Ship`]; the defaults are `models/ships/frigate.ron`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ShipParams {
    /// The centre of gravity at t = 0, (x East, y North) in {U}.
    ///
    /// It rides at mean sea level plus heave.
    #[schemars(extend("unit" = "m", "range" = "[-1e7, 1e7]"))]
    pub initial_position_m: [f64; 2],
    /// Course ψ, from East counter-clockwise (CONVENTIONS.md).
    ///
    /// Not a compass bearing: 0 steams East, 90 North.
    #[schemars(extend("unit" = "deg", "range" = "[-360, 360]"))]
    pub course_deg: f64,
    /// Speed U over the ground along the course, 10 m/s under way (turn the course by
    /// 180° to go the other way).
    ///
    /// Up to 30 m/s (58 kn), beyond any frigate's.
    #[schemars(extend("unit" = "m/s", "range" = "[0, 30]"))]
    pub speed_m_s: f64,
    /// Hull data for the response amplitude operators.
    pub hull: HullParams,
    /// The recovery net.
    pub net: NetParams,
    /// The sea state.
    pub sea: SeaParams,
    /// The ship's motion in the horizontal plane: sway and yaw.
    pub plane: PlaneMotion,
}

/// Sway and yaw: from the waves, and from the course keeping in a seaway.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlaneMotion {
    /// Sway and yaw from the waves ([`crate::rao`]); false leaves the waves only
    /// heave, roll and pitch.
    pub waves: bool,
    /// Amplitude of the course-keeping yaw oscillation in a seaway (0: none; none
    /// in calm water).
    #[schemars(extend("unit" = "deg", "range" = "[0, 20]"))]
    pub course_keeping_amplitude_deg: f64,
    /// Period of the course-keeping oscillation.
    #[schemars(extend("unit" = "s", "range" = "(0, 1000]"))]
    pub course_keeping_period_s: f64,
}

impl ShipParams {
    /// Refuses parameters the model cannot use, naming the first bad one: each
    /// number against its range in the kind's schema (as the framework does before
    /// `build`), then what relates two of them ([`SeaParams::check`]).
    pub fn check(&self) -> Result<(), String> {
        let schema = ParamSchema::of::<ShipParams>(&Ship::defaults())?;
        schema.check(self).map_err(|r| r.message)?;
        self.sea.check()
    }

    /// ψ \[rad\].
    pub fn course_rad(&self) -> f64 {
        self.course_deg.to_radians()
    }

    /// The direction the waves travel in {U} [rad, from East counter-clockwise]:
    /// coming from χ relative to the bow (clockwise), they travel along ψ + π − χ.
    pub fn wave_propagation_rad(&self) -> f64 {
        self.course_rad() + math::PI - self.sea.wave_from_rad()
    }
}

/// The theoretical variances and spectral moments of the ship's wave motions for
/// `params` (heave, roll and pitch; see [`crate::response`]), for tests and the
/// docs. Refuses bad parameters as `build` does.
pub fn theoretical_moments(params: &ShipParams) -> Result<ResponseMoments, String> {
    params.check()?;
    Ok(response_moments(
        &params.sea.wave_spectrum(),
        &Hull::new(&params.hull),
        params.sea.wave_from_rad(),
        params.speed_m_s,
    ))
}

/// What the ship remembers between steps.
#[derive(Serialize, Deserialize, Clone, Debug)]
struct ShipState {
    /// Periods elapsed since t = 0.
    step: u64,
    /// The `seaway` stream, after the draws made at build.
    rng: RngStream,
}

/// Kind `ship`: a ship on a steady course ψ and speed U, with heave, roll and
/// pitch from a long-crested seaway through response amplitude operators, and
/// the recovery net fixed to its deck.
///
/// # Model
/// - **Track**: the centre of gravity moves as
///   p(t) = (x0 + U t cos ψ, y0 + U t sin ψ, z(t)), at mean sea level plus heave z.
/// - **Sea**: [`crate::spectrum`] (ITTC-modified Pierson–Moskowitz, or JONSWAP),
///   synthesised as a sum of regular waves with random phases and frequencies
///   jittered in their bins, drawn once at build ([`crate::seaway`]). The waves
///   come from `sea.wave_from_deg`, relative to the bow, clockwise (0 head sea,
///   90 starboard beam, 180 following sea); the ship meets them at the encounter
///   frequency ωe = ω − ω² U cos β / g, β = π − χ.
/// - **Motions**: heave and pitch from the closed-form RAOs of Jensen, Mansour &
///   Olsen (2004) for a box hull; roll as a damped oscillator (period Tφ, damping
///   ζφ) driven by the mean wave slope across the waterline; sway and yaw with the
///   water's horizontal motion (`plane.waves`; [`crate::rao`] states the
///   equations and their limits). Surge is not modelled.
/// - **Course keeping**: in a seaway (Hs > 0) the ship's autopilot holds its course
///   within an oscillation ψ_k(t) = A sin(2π t/T_k + φ_k) (`plane.course_keeping_*`,
///   A ≈ 1–2°, T_k ≈ the roll period: Fossen, *Handbook of Marine Craft
///   Hydrodynamics and Motion Control*, est.; φ_k from the ship's stream
///   `course_keeping`), and the centre of gravity swings across the track with
///   it: y_k = −U A T_k/(2π) cos(2π t/T_k + φ_k) (small angles; 0.37 m at 10 m/s,
///   1.5°, 9 s). The net turns and moves sideways with both.
/// - **Net**: a W × H rectangle across the ship, its centre `net.aft_of_cg_m` aft
///   of the centre of gravity and `net.deck_above_cg_m + net.center_above_deck_m`
///   above it ([`crate::net`]); every point moves rigidly:
///   p_U = position + R(φ, θ, ψ) · r_S ([`crate::frame`]).
///
/// Hs = 0 is calm water: no wave components are drawn, and heave, roll, pitch and
/// the wave elevation are exactly 0.
///
/// # Signs (CONVENTIONS.md)
/// {U} x East, y North, z Up; roll positive starboard side down, pitch positive
/// bow up, yaw = the course from East counter-clockwise plus the waves' yaw and
/// the course keeping's (exactly the course in calm water), wrapped to (−π, π].
///
/// # Ports
/// No inputs. Every output is a function of the time alone, written in `output`;
/// the default rate is 100 Hz.
///
/// | port                 | type   | unit  | rate             | feedthrough |
/// |----------------------|--------|-------|------------------|-------------|
/// | out `position`       | `Vec3` | m     | the block's rate | — (no inputs) |
/// | out `velocity`       | `Vec3` | m/s   | the block's rate | — |
/// | out `euler`          | `Vec3` | rad   | the block's rate | — |
/// | out `heave`          | `f64`  | m     | the block's rate | — |
/// | out `wave_elevation` | `f64`  | m     | the block's rate | — |
/// | out `net_p1`         | `Vec3` | m     | the block's rate | — |
/// | out `net_p2`         | `Vec3` | m     | the block's rate | — |
/// | out `net_center`     | `Vec3` | m     | the block's rate | — |
/// | out `net_normal`     | `Vec3` | 1     | the block's rate | — |
/// | out `net_altitude`   | `f64`  | m     | the block's rate | — |
///
/// `position`: the centre of gravity in {U}. `velocity`: its velocity in {U}
/// (course and speed, plus the sway and heave rates). `euler`: (roll, pitch, yaw).
/// `wave_elevation`: the sea surface at the centre of gravity's track (without
/// the sway, which responds to it: linear theory's reference point), for checks
/// and plots. `net_p1`, `net_p2`: the DGPS antennas at the net's lower starboard and
/// upper port corners (the diagonal), in {U}. `net_center`: their midpoint.
/// `net_normal`: unit normal of the net's plane, pointing aft. `net_altitude`: the
/// true z of the net's barometer, at its centre (a barometer component adds the
/// errors).
///
/// # Example
/// ```
/// # use shipland_framework::{harness::Harness, value::Value};
/// let registry = shipland_ship::registry();
/// // The frigate's defaults: calm water, 10 m/s; here steaming North.
/// let mut h = Harness::new(&registry, "ship", "(course_deg: 90.0)", 100.0)?;
/// for _ in 0..100 {
///     h.step()?;
/// }
/// h.output_only()?; // t = 1 s
/// let &Value::Vec3(p) = h.output("position")? else { unreachable!() };
/// assert!(p[0].abs() < 1e-12 && (p[1] - 10.0).abs() < 1e-12 && p[2] == 0.0);
/// // The net's centre: 45 m astern, 9 m above the centre of gravity.
/// let &Value::Vec3(c) = h.output("net_center")? else { unreachable!() };
/// assert!((c[1] - (10.0 - 45.0)).abs() < 1e-12 && (c[2] - 9.0).abs() < 1e-12);
/// # Ok::<(), String>(())
/// ```
pub struct Ship {
    /// The ship's period \[ns\].
    period_ns: u64,
    /// (x0, y0) \[m\].
    origin: Vector2<f64>,
    /// U (cos ψ, sin ψ) \[m/s\].
    ground_velocity: Vector2<f64>,
    /// ψ wrapped to (−π, π] \[rad\].
    yaw: f64,
    /// The track's left unit vector (−sin ψ, cos ψ), along which sway acts.
    left: Vector2<f64>,
    /// The course keeping: amplitude \[rad\], angular frequency \[rad/s\], phase \[rad\].
    course_keeping: Option<(f64, f64, f64)>,
    speed: f64,
    terms: Vec<ResponseTerm>,
    /// The terms' phasors at the current step (a cache: a function of the step).
    phasors: Phasors,
    net: NetGeometry,
    state: ShipState,
    ports: Ports,
}

struct Ports {
    position: OutputPort<Vec3>,
    velocity: OutputPort<Vec3>,
    euler: OutputPort<Vec3>,
    heave: OutputPort<f64>,
    wave_elevation: OutputPort<f64>,
    net_p1: OutputPort<Vec3>,
    net_p2: OutputPort<Vec3>,
    net_center: OutputPort<Vec3>,
    net_normal: OutputPort<Vec3>,
    net_altitude: OutputPort<f64>,
}

impl Kind for Ship {
    const NAME: &'static str = "ship";
    const SUMMARY: &'static str =
        "Ship on a steady course in a seaway (heave, roll, pitch through RAOs) carrying the recovery net";
    /// 100 Hz: a step costs ≈ 1.2 µs with 150 components (benches/step_cost.rs),
    /// and a consumer holding the net's position between steps sees it at most
    /// 10 ms old (0.1 m at 10 m/s; 0.5 m at 20 Hz).
    const DEFAULT_RATE_HZ: Option<f64> = Some(100.0);
    type Params = ShipParams;

    fn defaults() -> String {
        include_str!("../../../models/ships/frigate.ron").to_string()
    }

    fn build(p: ShipParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        // The schema checked every number against its range; what is left relates two.
        p.sea.check()?;
        let mut rng = b.rng("seaway");
        let seaway = Seaway::synthesise(
            &p.sea.wave_spectrum(),
            p.sea.n_components as usize,
            p.wave_propagation_rad(),
            &mut rng,
        );
        let hull = Hull::new(&p.hull);
        let along0 = seaway.direction().dot(&Vector2::from(p.initial_position_m));
        let terms: Vec<ResponseTerm> = seaway
            .components()
            .iter()
            .map(|c| {
                let w = EncounteredWave::new(c.omega, p.sea.wave_from_rad(), p.speed_m_s);
                // The phase at the centre of gravity at t = 0: φ − k d·p0.
                let term = ResponseTerm::new(&hull, &w, c.amplitude_m, c.phase_rad - c.wave_number() * along0);
                if p.plane.waves {
                    term
                } else {
                    term.without_plane_motion()
                }
            })
            .collect();
        // Its own stream, so that switching it on changes no other draw.
        let a = p.plane.course_keeping_amplitude_deg.to_radians();
        let course_keeping = (p.sea.hs_m > 0.0 && a > 0.0).then(|| {
            let phase = b.rng("course_keeping").uniform_range(0.0, math::TAU);
            (a, math::TAU / p.plane.course_keeping_period_s, phase)
        });
        let psi = p.course_rad();
        let (s, c) = math::sin_cos(psi);
        let ports = Ports {
            position: b.output(
                "position",
                "m",
                "centre of gravity in {U}, at mean sea level plus heave",
            ),
            velocity: b.output("velocity", "m/s", "velocity of the centre of gravity in {U}"),
            euler: b.output(
                "euler",
                "rad",
                "(roll starboard down, pitch bow up, yaw from East counter-clockwise)",
            ),
            heave: b.output("heave", "m", "heave of the centre of gravity, up"),
            wave_elevation: b.output("wave_elevation", "m", "sea surface elevation at the centre of gravity"),
            net_p1: b.output(
                "net_p1",
                "m",
                "DGPS antenna 1: the net's lower starboard corner, in {U}",
            ),
            net_p2: b.output("net_p2", "m", "DGPS antenna 2: the net's upper port corner, in {U}"),
            net_center: b.output("net_center", "m", "centre of the net in {U}"),
            net_normal: b.output("net_normal", "1", "unit normal of the net's plane, pointing aft"),
            net_altitude: b.output(
                "net_altitude",
                "m",
                "true height of the net's barometer (its centre) above sea level",
            ),
        };
        Ok(Box::new(Ship {
            period_ns: b.rate().period_ns(),
            origin: p.initial_position_m.into(),
            ground_velocity: Vector2::new(p.speed_m_s * c, p.speed_m_s * s),
            yaw: math::wrap_pi(psi),
            left: Vector2::new(-s, c),
            course_keeping,
            speed: p.speed_m_s,
            phasors: Phasors::new(&terms, b.rate().period_ns()),
            terms,
            net: NetGeometry::new(&p.net),
            state: ShipState { step: 0, rng },
            ports,
        }))
    }
}

impl Ship {
    /// The ship's time \[s\]: its steps times its period, as one exact conversion.
    fn time_s(&self) -> f64 {
        Time(self.state.step.saturating_mul(self.period_ns)).as_secs_f64()
    }
}

impl Component for Ship {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let t = self.time_s();
        self.phasors.seek(&self.terms, self.state.step);
        let m = self.phasors.motion(&self.terms);
        // In the plane: the waves' sway and yaw, and the course keeping's.
        let (mut sway, mut sway_rate, mut yaw) = (m.sway, m.sway_rate, m.yaw);
        if let Some((a, w, phase)) = self.course_keeping {
            let (s, c) = math::sin_cos(w * t + phase);
            yaw += a * s;
            sway -= self.speed * a / w * c;
            sway_rate += self.speed * a * s;
        }
        let track = self.origin + self.ground_velocity * t + self.left * sway;
        let velocity = self.ground_velocity + self.left * sway_rate;
        let yaw = if yaw == 0.0 {
            self.yaw
        } else {
            math::wrap_pi(self.yaw + yaw)
        };
        let position = Vector3::new(track.x, track.y, m.heave);
        let net = self.net.place(position, &attitude(m.roll, m.pitch, yaw));
        let ports = &self.ports;
        ctx.set(ports.position, position.into());
        ctx.set(ports.velocity, [velocity.x, velocity.y, m.heave_rate]);
        ctx.set(ports.euler, [m.roll, m.pitch, yaw]);
        ctx.set(ports.heave, m.heave);
        ctx.set(ports.wave_elevation, m.wave_elevation);
        ctx.set(ports.net_p1, net.p1.into());
        ctx.set(ports.net_p2, net.p2.into());
        ctx.set(ports.net_center, net.center.into());
        ctx.set(ports.net_normal, net.normal.into());
        ctx.set(ports.net_altitude, net.center.z);
        Ok(())
    }

    fn update(&mut self, _ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        self.state.step += 1;
        Ok(())
    }

    fn save_state(&self, out: &mut Vec<u8>) -> Result<(), StateError> {
        state::save(&self.state, out)
    }

    fn load_state(&mut self, bytes: &[u8]) -> Result<(), StateError> {
        self.state = state::load(bytes)?;
        self.phasors.invalidate();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use shipland_framework::harness::Harness;
    use shipland_framework::value::Value;

    fn defaults() -> ShipParams {
        ron::from_str(&Ship::defaults()).expect("models/ships/frigate.ron parses into ShipParams")
    }

    #[test]
    fn the_shipped_frigate_parses_and_is_the_domain_default() {
        let p = defaults();
        assert_eq!(p.check(), Ok(()));
        // est. (FFG-7-like): frigate L 124 m, B 13.7 m, draft 4.5 m, roll 9 s, ζ 0.1;
        // 10 m/s under way (Kaminer et al., *Cooperative Control of Small UAVs for
        // Naval Applications*); est.: net 45 m aft, centre 4 m above the deck, 6 × 4 m.
        assert_eq!(p.speed_m_s, 10.0);
        assert_eq!(
            (
                p.hull.length_m,
                p.hull.beam_m,
                p.hull.draft_m,
                p.hull.roll_period_s,
                p.hull.roll_damping_ratio
            ),
            (124.0, 13.7, 4.5, 9.0, 0.1)
        );
        assert_eq!(
            (
                p.net.aft_of_cg_m,
                p.net.center_above_deck_m,
                p.net.width_m,
                p.net.height_m
            ),
            (45.0, 4.0, 6.0, 4.0)
        );
        assert_eq!(p.sea.hs_m, 0.0, "the default sea is calm (the paper's first case)");
    }

    #[test]
    fn the_shipped_sea_states_parse_over_the_frigate() {
        for (name, text) in [
            (
                "sea_state_0",
                include_str!("../../../models/environment/sea_state_0.ron"),
            ),
            (
                "sea_state_3",
                include_str!("../../../models/environment/sea_state_3.ron"),
            ),
            (
                "sea_state_3_envelope",
                include_str!("../../../models/environment/sea_state_3_envelope.ron"),
            ),
        ] {
            #[derive(Deserialize)]
            #[serde(deny_unknown_fields)]
            struct SeaFile {
                sea: SeaParams,
            }
            let f: SeaFile = ron::from_str(text).unwrap_or_else(|e| panic!("{name}: {e}"));
            f.sea.check().unwrap_or_else(|e| panic!("{name}: {e}"));
            Harness::new(&crate::registry(), "ship", text, 20.0).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
    }

    #[test]
    fn it_declares_its_ports_with_units_and_no_inputs() {
        let h = Harness::new(&crate::registry(), "ship", "()", 100.0).unwrap();
        let d = h.declaration();
        assert!(d.inputs.is_empty() && d.feedthrough.is_empty());
        let got: Vec<(String, String)> = d
            .outputs
            .iter()
            .map(|o| (o.name.clone(), o.unit.as_str().to_string()))
            .collect();
        let want = [
            ("position", "m"),
            ("velocity", "m/s"),
            ("euler", "rad"),
            ("heave", "m"),
            ("wave_elevation", "m"),
            ("net_p1", "m"),
            ("net_p2", "m"),
            ("net_center", "m"),
            ("net_normal", "1"),
            ("net_altitude", "m"),
        ];
        assert_eq!(got, want.map(|(a, b)| (a.to_string(), b.to_string())).to_vec());
        assert_eq!(d.streams.iter().collect::<Vec<_>>(), ["seaway"]);
    }

    #[test]
    fn bad_parameters_are_refused_with_their_name_value_and_fix() {
        let r = crate::registry();
        let err = |params: &str| Harness::new(&r, "ship", params, 100.0).err().unwrap();
        assert_eq!(
            err("(speed_m_s: -10.0)"),
            "speed_m_s must be within [0, 30] m/s (got -10); speed U over the ground along the course, 10 m/s under way \
             (turn the course by 180° to go the other way)"
        );
        assert_eq!(
            err("(initial_position_m: (0.0, inf))"),
            "initial_position_m[1] must be within [-10000000, 10000000] m (got inf); the centre of gravity at t = 0, \
             (x East, y North) in {U}"
        );
        assert_eq!(
            err("(hull: (length_m: 0.0, beam_m: 13.7, draft_m: 4.5, roll_period_s: 9.0, roll_damping_ratio: 0.1))"),
            "hull.length_m must be within [5, 500] m (got 0); the hull's length L"
        );
        assert_eq!(
            err("(sea: (hs_m: 1.0, t0_s: -7.5, spectrum: PiersonMoskowitz, wave_from_deg: 90.0, n_components: 150))"),
            "sea.t0_s must be within [1, 30] s (got -7.5); modal (peak) period T0"
        );
        // theoretical_moments refuses what `build` refuses, with the same message.
        let mut p = defaults();
        p.speed_m_s = -10.0;
        assert_eq!(theoretical_moments(&p).unwrap_err(), err("(speed_m_s: -10.0)"));
        // A nested struct sets the fields it names and keeps the defaults' others.
        assert!(Harness::new(&r, "ship", "(sea: (hs_m: 1.0))", 100.0).is_ok());
        let e = err(
            "(net: (aft_of_cg_m: 45.0, deck_above_cg_m: 5.0, center_above_deck_m: 4.0, width_m: 6.0, height_m: 4.0, depth_m: 1.0))",
        );
        assert_eq!(e, "unknown parameter `depth_m`; did you mean `width_m` or `height_m`?");
    }

    #[test]
    fn a_restored_state_resumes_the_same_record() {
        let r = crate::registry();
        let sea = include_str!("../../../models/environment/sea_state_3.ron");
        let mut h = Harness::with_seed(&r, "ship", sea, 10.0, 5).unwrap();
        for _ in 0..37 {
            h.step().unwrap();
        }
        let saved = h.save_state().unwrap();
        let mut again = Harness::with_seed(&r, "ship", sea, 10.0, 5).unwrap();
        again.load_state(&saved).unwrap();
        for _ in 0..20 {
            h.step().unwrap();
            again.step().unwrap();
            for port in ["position", "euler", "net_p1", "wave_elevation"] {
                assert_eq!(h.output(port).unwrap(), again.output(port).unwrap(), "{port}");
            }
        }
        assert_eq!(h.save_state().unwrap(), again.save_state().unwrap());
        let mut extra = saved.clone();
        extra.push(0);
        assert!(again.load_state(&extra).is_err());
    }

    #[test]
    fn the_record_at_any_rate_is_the_same_closed_form() {
        // At common instants 10 Hz and 100 Hz agree to the phasors' rounding
        // (≤ 1e-12 in the motions, phasor.rs; ×45 m of lever arm for the net).
        let r = crate::registry();
        let sea = include_str!("../../../models/environment/sea_state_3.ron");
        let mut slow = Harness::with_seed(&r, "ship", sea, 10.0, 2).unwrap();
        let mut fast = Harness::with_seed(&r, "ship", sea, 100.0, 2).unwrap();
        for _ in 0..500 {
            slow.step().unwrap();
            for _ in 0..10 {
                fast.step().unwrap();
            }
            slow.output_only().unwrap();
            fast.output_only().unwrap();
            for port in ["position", "velocity", "euler", "net_p2", "net_normal"] {
                let (Value::Vec3(a), Value::Vec3(b)) = (slow.output(port).unwrap(), fast.output(port).unwrap()) else {
                    unreachable!()
                };
                for i in 0..3 {
                    assert!((a[i] - b[i]).abs() < 1e-10, "{port}: {a:?} vs {b:?}");
                }
            }
        }
    }

    #[test]
    fn each_seed_draws_its_own_sea_and_the_same_seed_the_same_one() {
        let r = crate::registry();
        let sea = include_str!("../../../models/environment/sea_state_3.ron");
        let at = |seed| {
            let mut h = Harness::with_seed(&r, "ship", sea, 10.0, seed).unwrap();
            h.output_only().unwrap();
            h.f64("wave_elevation").unwrap()
        };
        assert_ne!(at(1), at(2));
        assert_eq!(at(3).to_bits(), at(3).to_bits());
    }
}

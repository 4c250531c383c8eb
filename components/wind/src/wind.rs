//! `wind`: the air mass velocity at the aircraft — mean wind with its height
//! profile, plus Dryden turbulence (MIL-F-8785C, low altitude).
//!
//! Calls, at each of the block's steps at time t:
//! - `output` reads `position` (feedthrough: the wind is the wind *where the
//!   aircraft is*, and an aircraft's position is its state, so this makes no loop)
//!   and writes the mean wind at its height, the gust (the turbulence state scaled
//!   by the intensities σ(h) at that height) and their sum. It never draws.
//! - `update` reads `position` and `airspeed` at t, forms L(h) and V, and advances
//!   the three turbulence channels over one period with the exact transitions of
//!   [`crate::dryden`], L, V and σ held over the step (zero-order hold).
//!
//! The turbulence state is normalised (unit stationary variance, independent of L
//! and V), drawn from its stationary distribution in `build`; each channel has its
//! own random stream (`u`, `v`, `w`), kept in the saved state.

use crate::dryden::{self, KNOT_M_S, LOW_ALTITUDE_TOP_M, SecondOrderStep};
use crate::mean_wind::{MeanWind, WindFrom};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, InputPort, OutputCtx, OutputPort, StepError, UpdateCtx, Vec3};
use shipland_framework::registry::Kind;
use shipland_framework::rng::RngStream;

/// Parameters of [`Wind`]; defaults in `models/environment/wind_sea_state_3.ron`.
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WindParams {
    /// Mean wind speed at `reference_height_m`.
    ///
    /// 13.5 kn in sea state 3; 100 kn is a hurricane's.
    #[schemars(extend("unit" = "kn", "range" = "[0, 100]"))]
    pub mean_speed_kn: f64,
    /// Height of `mean_speed_kn` above the sea.
    #[schemars(extend("unit" = "m", "range" = "[1, 1000]"))]
    pub reference_height_m: f64,
    /// Exponent α of the power law W(h) = W_ref (h / h_ref)^α (1/7 over the sea).
    #[schemars(extend("range" = "[0, 1]"))]
    pub profile_exponent: f64,
    /// Where the mean wind comes from: an angle from East, or a bearing from a ship's bow.
    ///
    /// Its angles are in degrees, within ±360 (see [`WindFrom`]).
    #[schemars(extend("unit" = "deg", "range" = "[-360, 360]"))]
    pub from: WindFrom,
    /// Turbulence intensity as the wind speed at 20 ft, W20.
    ///
    /// MIL-F-8785C: 15 light, 30 moderate, 45 severe; 0 turns turbulence off.
    #[schemars(extend("unit" = "kn", "range" = "[0, 100]"))]
    pub w20_kn: f64,
    /// Floor of the height used by the profile and the turbulence (L_w = h).
    ///
    /// At most 304.8 m (1000 ft), the top of the low-altitude model.
    #[schemars(extend("unit" = "m", "range" = "[0.1, 304.8]"))]
    pub min_height_m: f64,
    /// Floor of the airspeed used by the turbulence's time scales L/V.
    ///
    /// Keeps L/V finite while the airspeed input is still zero.
    #[schemars(extend("unit" = "m/s", "range" = "(0, 150]"))]
    pub min_airspeed_m_s: f64,
}

/// What the wind remembers between steps: the normalised turbulence state.
#[derive(Serialize, Deserialize, Clone, Debug)]
struct WindState {
    /// u channel (first order), unit variance.
    u: f64,
    /// v channel (second order), stationary covariance [[1, 1/√2], [1/√2, 1]].
    v: Vector2<f64>,
    /// w channel, as v.
    w: Vector2<f64>,
    rng_u: RngStream,
    rng_v: RngStream,
    rng_w: RngStream,
}

/// Kind `wind`: the air mass velocity `wind = mean_wind + gust` in {U}.
///
/// **Mean wind** (see [`crate::mean_wind`]): `−W(h) (cos θ_from, sin θ_from, 0)`,
/// W(h) = W_ref (max(h, h_min)/h_ref)^α, θ_from the direction it comes from,
/// counter-clockwise from East.
///
/// **Turbulence** (see [`crate::dryden`]): at h = clamp(z, h_min, 1000 ft),
/// L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2, σ_w = 0.1 W20,
/// σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4 (h in ft in the formulas); u first
/// order, v and w the second-order Dryden filters σ √(L/(πV)) (1 + √3 (L/V)s)/(1 + (L/V)s)²,
/// all discretised exactly for the step. Above 1000 ft the 1000 ft values hold
/// (the medium-altitude model is not implemented; there they are continuous with it).
///
/// **Gust axes**, as the low-altitude specification has them: u along the mean
/// wind (positive downwind, i.e. along `mean_wind`), v horizontal and 90° to the
/// left of it (counter-clockwise seen from above), w up (z). They are fixed by the
/// `from` parameter, so they stay defined when the mean speed is zero. Turning the
/// gust into body axes is the aircraft model's business. Not modelled: the ship's
/// air wake over the deck.
///
/// | port            | type   | unit  | rate        | feedthrough |
/// |-----------------|--------|-------|-------------|-------------|
/// | in `position`   | `Vec3` | `m`   | the block's | → `wind`, `mean_wind`, `gust` (uses z) |
/// | in `airspeed`   | `f64`  | `m/s` | the block's | no (read in update: V of L/V) |
/// | out `wind`      | `Vec3` | `m/s` | the block's | from `position` |
/// | out `mean_wind` | `Vec3` | `m/s` | the block's | from `position` |
/// | out `gust`      | `Vec3` | `m/s` | the block's | from `position` |
///
/// ```
/// # use shipland_framework::{harness::Harness, value::Value};
/// # let registry = shipland_wind::registry();
/// // Sea state 3: 13.5 kn at 19.5 m, from the East here; light turbulence.
/// let mut h = Harness::new(&registry, "wind", "(from: AngleDeg(0.0))", 100.0)?;
/// h.set_input("position", Value::Vec3([0.0, 0.0, 19.5]))?;
/// h.set_input("airspeed", Value::F64(20.0))?;
/// h.step()?;
/// let mean = shipland_wind::vec3(&h, "mean_wind")?;
/// assert!((mean[0] + 13.5 * 1852.0 / 3600.0).abs() < 1e-12); // blowing West
/// let (wind, gust) = (shipland_wind::vec3(&h, "wind")?, shipland_wind::vec3(&h, "gust")?);
/// assert_eq!(wind, [mean[0] + gust[0], mean[1] + gust[1], mean[2] + gust[2]]);
/// # Ok::<(), String>(())
/// ```
pub struct Wind {
    mean: MeanWind,
    w20_m_s: f64,
    min_height_m: f64,
    min_airspeed_m_s: f64,
    /// Unit vectors of the gust axes in {U}: u (downwind) and v (left of it).
    axis_u: Vector2<f64>,
    axis_v: Vector2<f64>,
    dt_s: f64,
    /// The scales `output` computed, with the height they are for: `update` at the
    /// same time reads the same height and reuses them (two `pow` calls saved).
    /// Derived from the input alone, so not part of the saved state.
    scales_cache: Option<(f64, dryden::DrydenScales)>,
    state: WindState,
    position: InputPort<Vec3>,
    airspeed: InputPort<f64>,
    wind: OutputPort<Vec3>,
    mean_wind: OutputPort<Vec3>,
    gust: OutputPort<Vec3>,
}

impl Kind for Wind {
    const NAME: &'static str = "wind";
    const SUMMARY: &'static str =
        "Wind at the aircraft: mean wind (1/7 power law) plus Dryden turbulence (MIL-F-8785C low altitude)";
    const DEFAULT_RATE_HZ: Option<f64> = Some(100.0);
    type Params = WindParams;
    fn defaults() -> String {
        include_str!("../../../models/environment/wind_sea_state_3.ron").to_string()
    }

    fn build(p: WindParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        // The schema checked every number against its range (min_height_m up to
        // the 1000 ft top of the low-altitude model, LOW_ALTITUDE_TOP_M).
        let from_rad = p.from.angle_rad();

        let position = b.input::<Vec3>("position", "m", "aircraft position in {U}; its z is the height");
        let airspeed = b.input::<f64>(
            "airspeed",
            "m/s",
            "aircraft airspeed V, the speed it flies through the gust field",
        );
        let wind = b.output::<Vec3>("wind", "m/s", "air mass velocity in {U}: mean_wind + gust");
        let mean_wind = b.output::<Vec3>("mean_wind", "m/s", "mean wind at the aircraft's height, {U}");
        let gust = b.output::<Vec3>("gust", "m/s", "Dryden turbulence in {U} (u downwind, v left, w up)");
        for o in [wind, mean_wind, gust] {
            b.feedthrough(position, o);
        }

        let mean = MeanWind::new(
            p.mean_speed_kn * KNOT_M_S,
            p.reference_height_m,
            p.profile_exponent,
            p.min_height_m,
            from_rad,
        );
        // u points downwind: opposite to where the wind comes from.
        let axis_u = -mean.from_unit;
        let axis_v = Vector2::new(-axis_u.y, axis_u.x);
        let mut rng_u = b.rng("u");
        let mut rng_v = b.rng("v");
        let mut rng_w = b.rng("w");
        let u = rng_u.normal();
        let v = dryden::second_order_stationary(Vector2::new(rng_v.normal(), rng_v.normal()));
        let w = dryden::second_order_stationary(Vector2::new(rng_w.normal(), rng_w.normal()));
        Ok(Box::new(Wind {
            mean,
            w20_m_s: p.w20_kn * KNOT_M_S,
            min_height_m: p.min_height_m,
            min_airspeed_m_s: p.min_airspeed_m_s,
            axis_u,
            axis_v,
            dt_s: b.dt_s(),
            scales_cache: None,
            state: WindState {
                u,
                v,
                w,
                rng_u,
                rng_v,
                rng_w,
            },
            position,
            airspeed,
            wind,
            mean_wind,
            gust,
        }))
    }
}

impl Wind {
    /// The turbulence scales at height `z` (clamped to [h_min, 1000 ft]).
    fn scales(&mut self, z: f64) -> dryden::DrydenScales {
        if let Some((zc, s)) = self.scales_cache
            && zc.to_bits() == z.to_bits()
        {
            return s;
        }
        let s = dryden::low_altitude(z.clamp(self.min_height_m, LOW_ALTITUDE_TOP_M), self.w20_m_s);
        self.scales_cache = Some((z, s));
        s
    }
}

/// Refuses a non-finite input value, naming it and the time.
fn finite_input(name: &str, v: f64, t: f64) -> Result<f64, StepError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(StepError(format!(
            "input {name} is {v} at t = {t} s; the wind needs a finite {name}"
        )))
    }
}

impl Component for Wind {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let z = finite_input("position", ctx.input(self.position)[2], ctx.time_s())?;
        let mean = self.mean.velocity(z);
        let s = self.scales(z);
        let st = &self.state;
        let gu = s.sigma_u * st.u;
        let gv = dryden::second_order_output(s.sigma_v, st.v);
        let gw = dryden::second_order_output(s.sigma_w, st.w);
        let gust = (self.axis_u * gu + self.axis_v * gv).push(gw);
        ctx.set(self.mean_wind, mean.into());
        ctx.set(self.gust, gust.into());
        ctx.set(self.wind, (mean + gust).into());
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        if self.w20_m_s == 0.0 {
            // No turbulence: the gust is exactly zero whatever the state holds.
            return Ok(());
        }
        let t = ctx.time_s();
        let z = finite_input("position", ctx.input(self.position)[2], t)?;
        let v = finite_input("airspeed", ctx.input(self.airspeed), t)?.max(self.min_airspeed_m_s);
        let s = self.scales(z);
        let (phi_u, q_u) = dryden::first_order_step(self.dt_s * v / s.l_u);
        let step_v: SecondOrderStep = dryden::second_order_step(self.dt_s * v / s.l_v);
        let step_w = dryden::second_order_step(self.dt_s * v / s.l_w);
        let st = &mut self.state;
        st.u = phi_u * st.u + q_u * st.rng_u.normal();
        st.v = step_v.advance(st.v, Vector2::new(st.rng_v.normal(), st.rng_v.normal()));
        st.w = step_w.advance(st.w, Vector2::new(st.rng_w.normal(), st.rng_w.normal()));
        Ok(())
    }

    shipland_framework::state_in_field!(state);
}

#[cfg(test)]
mod tests {
    use shipland_framework::harness::Harness;
    use shipland_framework::value::Value;

    fn refusal(params: &str) -> String {
        Harness::new(&crate::registry(), "wind", params, 100.0)
            .err()
            .expect("accepted")
    }

    #[test]
    fn refuses_bad_parameters_naming_them() {
        assert_eq!(
            refusal("(w20_kn: -15.0)"),
            "w20_kn must be within [0, 100] kn (got -15); turbulence intensity as the wind speed at 20 ft, W20"
        );
        assert_eq!(
            refusal("(min_height_m: 0.0)"),
            "min_height_m must be within [0.1, 304.8] m (got 0); floor of the height used by the profile and the \
             turbulence (L_w = h)"
        );
        assert_eq!(
            refusal("(min_height_m: 400.0)"),
            "min_height_m must be within [0.1, 304.8] m (got 400); floor of the height used by the profile and the \
             turbulence (L_w = h)"
        );
        assert_eq!(
            refusal("(reference_height_m: -19.5)"),
            "reference_height_m must be within [1, 1000] m (got -19.5); height of `mean_speed_kn` above the sea"
        );
        assert_eq!(
            refusal("(from: ShipRelative(ship_course_deg: 0.0, bearing_deg: inf))"),
            "from.ShipRelative.bearing_deg must be within [-360, 360] deg (got inf); where the mean wind comes from"
        );
        assert_eq!(
            refusal("(from: AngleDeg(NaN))"),
            "from.AngleDeg must be within [-360, 360] deg (and not NaN) (got NaN); where the mean wind comes from"
        );
        assert!(refusal("(from: Sideways(1.0))").contains("Sideways"));
    }

    #[test]
    fn refuses_a_turbulence_intensity_that_would_overflow() {
        // 1e308 kn made gusts of ≈ 1e306 m/s, which broke the aircraft flying in them.
        assert_eq!(
            refusal("(w20_kn: 1e308)"),
            "w20_kn must be within [0, 100] kn (got 1e308); turbulence intensity as the wind speed at 20 ft, W20"
        );
    }

    #[test]
    fn the_height_floor_stays_within_the_low_altitude_model() {
        // `scales` clamps the height to [min_height_m, LOW_ALTITUDE_TOP_M]: the schema's
        // upper bound on the floor is that top, so the clamp's bounds are in order.
        let schema = crate::registry().get("wind").unwrap().schema().unwrap();
        let range = schema.field("min_height_m").unwrap().range.unwrap();
        assert_eq!((range.hi, range.hi_closed), (crate::dryden::LOW_ALTITUDE_TOP_M, true));
        assert!(Harness::new(&crate::registry(), "wind", "(min_height_m: 304.8)", 100.0).is_ok());
    }

    #[test]
    fn a_non_finite_input_never_reaches_the_wind() {
        // In a graph, a producer's NaN output stops the run before any consumer reads
        // it; from outside, the driver refuses it: the wind never sees one.
        let mut h = Harness::new(&crate::registry(), "wind", "()", 100.0).unwrap();
        h.set_input("position", Value::Vec3([0.0, 0.0, 30.0])).unwrap();
        assert_eq!(
            h.set_input("airspeed", Value::F64(f64::NAN)).unwrap_err(),
            "at t = 0 s: input `bench.airspeed` of the model is NaN; give it a finite number"
        );
        h.step().unwrap();
    }
}

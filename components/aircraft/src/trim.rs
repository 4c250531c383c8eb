//! Trim: the steady flight conditions of the point-mass model, for scenarios that
//! start in trimmed flight and for tests.
//!
//! - [`level`]: steady level flight, or a steady level coordinated turn, at a load
//!   factor n_z (n_z = 1 straight, n_z = 1 / cos φ in a turn at bank φ): L = n_z m g,
//!   thrust T = D.
//! - [`throttle_for`]: the engine's steady throttle for a thrust, inverting
//!   T = T_max δT² ([`crate::engine`]).
//! - [`glide`]: the steady straight glide with the engine off at a lift coefficient
//!   C_L: tan γ = −D / L = −C_D / C_L, L = m g cos γ.
//!
//! [`silver_fox`], [`silver_fox_engine`] and [`piccolo_autopilot`] parse the sections
//! of the shipped vehicle file (the kinds' defaults; [`crate::vehicle`]).

use crate::aero::{G, isa_density};
use crate::autopilot::AutopilotParams;
use crate::engine::EngineParams;
use crate::point_mass::{PointMassParams, airframe};
use shipland_framework::math;

/// A steady level flight condition.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LevelTrim {
    pub n_z: f64,
    pub cl: f64,
    /// Angle of attack, rad.
    pub alpha_rad: f64,
    /// Drag, N: the thrust the trim needs.
    pub drag_n: f64,
}

/// A steady straight glide, engine off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlideTrim {
    pub airspeed_mps: f64,
    /// Flight-path angle, rad (negative).
    pub gamma_rad: f64,
    /// Load factor n_z = cos γ.
    pub n_z: f64,
}

/// The shipped airframe (section `airframe` of `models/vehicles/silver_fox.ron`).
pub fn silver_fox() -> Result<PointMassParams, String> {
    Ok(crate::vehicle::Vehicle::silver_fox()?.airframe)
}

/// The shipped engine (section `engine` of `models/vehicles/silver_fox.ron`).
pub fn silver_fox_engine() -> Result<EngineParams, String> {
    Ok(crate::vehicle::Vehicle::silver_fox()?.engine)
}

/// The shipped autopilot (section `autopilot` of `models/vehicles/silver_fox.ron`,
/// its model from the airframe's and the engine's sections).
pub fn piccolo_autopilot() -> Result<AutopilotParams, String> {
    Ok(crate::vehicle::Vehicle::silver_fox()?.autopilot)
}

/// Level flight of `airframe` at mass `mass_kg` (use the aircraft's mass at the
/// time; `airframe.mass_kg` is its mass at t = 0), airspeed `airspeed_mps`, height
/// `altitude_m`, load factor `n_z` (≥ 1; 1 / cos φ in a coordinated turn at bank φ).
/// Refused when the wing cannot give the lift (C_L > C_Lmax: too slow).
pub fn level(
    airframe_params: &PointMassParams,
    airspeed_mps: f64,
    altitude_m: f64,
    mass_kg: f64,
    n_z: f64,
) -> Result<LevelTrim, String> {
    let aero = airframe(airframe_params)?;
    let qs = 0.5 * isa_density(altitude_m) * airspeed_mps * airspeed_mps * aero.wing_area_m2;
    let cl = n_z * mass_kg * G / qs;
    if !(cl <= aero.cl_max && cl.is_finite()) {
        return Err(format!(
            "no level trim at {airspeed_mps} m/s, n_z {n_z}, {mass_kg} kg: it needs C_L {cl:.3} > cl_max {}; fly \
             faster or at a smaller load factor",
            aero.cl_max
        ));
    }
    Ok(LevelTrim {
        n_z,
        cl,
        alpha_rad: aero.alpha_zero_lift_rad + cl / aero.cl_alpha_per_rad,
        drag_n: qs * aero.cd(cl),
    })
}

/// The steady throttle of `engine` that gives `thrust_n` (refused beyond full throttle).
pub fn throttle_for(engine: &EngineParams, thrust_n: f64) -> Result<f64, String> {
    if !(0.0..=engine.thrust_max_n).contains(&thrust_n) {
        return Err(format!(
            "thrust {thrust_n} N is outside the engine's [0, {}] N",
            engine.thrust_max_n
        ));
    }
    Ok(math::sqrt(thrust_n / engine.thrust_max_n))
}

/// The steady glide of `airframe` at mass `mass_kg`, height `altitude_m`, lift
/// coefficient `cl` (0 < cl ≤ C_Lmax).
pub fn glide(airframe_params: &PointMassParams, cl: f64, altitude_m: f64, mass_kg: f64) -> Result<GlideTrim, String> {
    let aero = airframe(airframe_params)?;
    if !(cl > 0.0 && cl <= aero.cl_max) {
        return Err(format!("glide C_L {cl} must be within (0, {}]", aero.cl_max));
    }
    let gamma = math::atan(-aero.cd(cl) / cl);
    let n_z = math::cos(gamma);
    let airspeed = math::sqrt(2.0 * mass_kg * G * n_z / (isa_density(altitude_m) * aero.wing_area_m2 * cl));
    Ok(GlideTrim {
        airspeed_mps: airspeed,
        gamma_rad: gamma,
        n_z,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_files_parse() {
        silver_fox().unwrap();
        silver_fox_engine().unwrap();
        piccolo_autopilot().unwrap();
    }

    #[test]
    fn cruise_trim_balances_the_forces() {
        let af = silver_fox().unwrap();
        let t = level(&af, 25.0, 0.0, 10.0, 1.0).unwrap();
        // By hand: q S = ½ · 1.225 · 25² · 0.58 = 222.03 N; C_L = 98.07 / 222.03 =
        // 0.44168; C_D = 0.035 + 0.04 · 0.44168² = 0.042803; D = 9.5036 N.
        assert!((t.cl - 0.441_68).abs() < 1e-5, "{t:?}");
        assert!((t.drag_n - 9.5036).abs() < 1e-3, "{t:?}");
        // Too slow for the wing: refused with the C_L it would need.
        let e = level(&af, 10.0, 0.0, 10.0, 1.0).unwrap_err();
        assert!(
            e.starts_with("no level trim at 10 m/s, n_z 1, 10 kg: it needs C_L 2.760 > cl_max 1.2"),
            "{e}"
        );
    }
}

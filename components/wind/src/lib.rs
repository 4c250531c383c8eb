//! shipland's wind model: the air mass velocity a UAV flies through near a ship.
//!
//! - [`mean_wind`]: speed with height (1/7 power law) and the direction the wind
//!   comes from, with helpers to name it against the ship ([`from_starboard_beam`]).
//! - [`dryden`]: MIL-F-8785C low-altitude Dryden turbulence, its scales and
//!   intensities, and the exact discretisation of its forming filters.
//! - [`wind`] (kind `wind`): both, at the aircraft's position and airspeed.
//!
//! Use: the workspace calls [`register`] once with its registry; [`registry`] is a
//! registry holding only this crate's kind, for tests and doc examples. The
//! defaults are `models/environment/wind_sea_state_3.ron` (sea state 3, light
//! turbulence, wind from the starboard beam); `models/environment/wind_calm.ron`
//! is a calm (no wind) parameter layer for the paper's calm-sea case.

#![forbid(unsafe_code)]
pub mod dryden;
pub mod mean_wind;
pub mod wind;

pub use mean_wind::{MeanWind, WindFrom, from_ship_relative, from_starboard_beam};
pub use wind::{Wind, WindParams};

use shipland_framework::component::Vec3;
use shipland_framework::harness::Harness;
use shipland_framework::registry::Registry;
use shipland_framework::value::Value;

/// Registers this crate's kind: `wind`.
pub fn register(registry: &mut Registry) {
    registry.register::<Wind>();
}

/// A registry holding only this crate's kind.
///
/// ```
/// let registry = shipland_wind::registry();
/// assert_eq!(registry.names().collect::<Vec<_>>(), ["wind"]);
/// ```
pub fn registry() -> Registry {
    let mut r = Registry::new();
    register(&mut r);
    r
}

/// Output `port` of a bench as a `Vec3` (for examples and tests).
pub fn vec3(h: &Harness, port: &str) -> Result<Vec3, String> {
    match h.output(port)? {
        Value::Vec3(v) => Ok(*v),
        other => Err(format!("output `{port}` is {other}, not a Vec3")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use shipland_framework::registry::Kind;

    #[test]
    fn the_shipped_parameter_files_parse_into_params() {
        let sea_state_3: WindParams = ron::from_str(&Wind::defaults()).unwrap_or_else(|e| panic!("{e}"));
        // The sources' numbers, pinned (a typo would shift every result): mean wind
        // 13.5 kn at 19.5 m, 1/7 power law (Bales 1983, sea state 3); W20 15 kn,
        // light turbulence (MIL-F-8785C); the 3 m floor (est.).
        assert_eq!(
            (
                sea_state_3.mean_speed_kn,
                sea_state_3.reference_height_m,
                sea_state_3.w20_kn
            ),
            (13.5, 19.5, 15.0)
        );
        assert!((sea_state_3.profile_exponent - 1.0 / 7.0).abs() < 1e-15);
        assert_eq!(sea_state_3.min_height_m, 3.0);
        assert_eq!(
            sea_state_3.from,
            WindFrom::ShipRelative {
                ship_course_deg: 0.0,
                bearing_deg: 90.0
            }
        );
        let calm: WindParams =
            ron::from_str(include_str!("../../../models/environment/wind_calm.ron")).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((calm.mean_speed_kn, calm.w20_kn), (0.0, 0.0));
    }

    #[test]
    fn builds_from_its_defaults_and_restores_its_state() {
        let reg = registry();
        let mut h = Harness::new(&reg, "wind", "()", 100.0).unwrap();
        h.set_input("position", Value::Vec3([0.0, 0.0, 40.0])).unwrap();
        h.set_input("airspeed", Value::F64(20.0)).unwrap();
        for _ in 0..30 {
            h.step().unwrap();
        }
        let saved = h.save_state().unwrap();
        let mut again = Harness::new(&reg, "wind", "()", 100.0).unwrap();
        again.load_state(&saved).unwrap();
        assert_eq!(again.save_state().unwrap(), saved);
        again.set_input("position", Value::Vec3([0.0, 0.0, 40.0])).unwrap();
        again.set_input("airspeed", Value::F64(20.0)).unwrap();
        for _ in 0..30 {
            h.step().unwrap();
            again.step().unwrap();
            assert_eq!(h.output("wind").unwrap(), again.output("wind").unwrap());
        }
        let mut extra = saved;
        extra.push(0);
        assert!(h.load_state(&extra).is_err());
        let err = Harness::new(&reg, "wind", "(no_such_param: 1.0)", 100.0).err().unwrap();
        assert_eq!(err, "unknown parameter `no_such_param`");
    }
}

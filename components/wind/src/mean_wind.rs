//! The mean wind: its speed with height (power law) and the direction it comes from.
//!
//! Speed at height h (z Up in {U}, from sea level):
//! `W(h) = W_ref (max(h, h_min) / h_ref)^α`, with the sea-state-3 defaults
//! W_ref = 13.5 kn at h_ref = 19.5 m and α = 1/7 (Bales 1983, sea state 3),
//! and h_min the same 3 m floor as the turbulence's (near the sea, the profile's
//! log-like fall to zero is not what a UAV over a deck meets).
//!
//! Direction: the CONVENTIONS' wind is the air mass velocity, where it blows *to*.
//! A wind is named by where it comes *from*: the angle θ_from of that horizontal
//! direction, measured like a heading μ or a course ψ, from East (x) and
//! counter-clockwise seen from above, rad internally (deg in parameters). So
//!
//! ```text
//! mean_wind = −W(h) (cos θ_from, sin θ_from, 0)
//! ```
//!
//! A wind from the East (θ_from = 0) blows toward −x. Scenarios usually name it
//! against the ship: [`from_ship_relative`] turns a relative bearing (clockwise from
//! the bow, as a sailor reads it: 90° is the starboard beam) into θ_from, and
//! [`from_starboard_beam`] is the default case (est.).

use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};
use shipland_framework::math;

/// Where the mean wind comes from (parameter `from` of kind `wind`).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub enum WindFrom {
    /// θ_from in degrees: from East, counter-clockwise seen from above (0 = from the
    /// East, 90 = from the North).
    AngleDeg(f64),
    /// Relative to a ship on course `ship_course_deg` (the CONVENTIONS' ψ, deg):
    /// from the relative bearing `bearing_deg`, clockwise from the bow (0 = dead
    /// ahead, 90 = starboard beam, −90 = port beam, 180 = astern).
    ShipRelative { ship_course_deg: f64, bearing_deg: f64 },
}

impl WindFrom {
    /// θ_from in rad, wrapped to (−π, π].
    pub fn angle_rad(&self) -> f64 {
        match *self {
            WindFrom::AngleDeg(deg) => math::wrap_pi(deg.to_radians()),
            WindFrom::ShipRelative {
                ship_course_deg,
                bearing_deg,
            } => from_ship_relative(ship_course_deg.to_radians(), bearing_deg.to_radians()),
        }
    }
}

/// θ_from of a wind coming from relative bearing `bearing_rad` (clockwise from the
/// bow) of a ship on course `course_rad` (counter-clockwise from East): a bearing
/// clockwise from the bow is an angle *subtracted* from the course.
pub fn from_ship_relative(course_rad: f64, bearing_rad: f64) -> f64 {
    math::wrap_pi(course_rad - bearing_rad)
}

/// θ_from of a wind from the starboard beam of a ship on course `course_rad`:
/// 90° clockwise from the bow. A ship heading North (ψ = π/2) has it from the East.
pub fn from_starboard_beam(course_rad: f64) -> f64 {
    from_ship_relative(course_rad, math::FRAC_PI_2)
}

/// The mean wind's height profile and direction, ready to evaluate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeanWind {
    /// Speed at the reference height, m/s.
    pub speed_ref_m_s: f64,
    /// The reference height, m.
    pub height_ref_m: f64,
    /// The power-law exponent α.
    pub exponent: f64,
    /// The floor of the height used, m.
    pub min_height_m: f64,
    /// (cos θ_from, sin θ_from): the unit vector the wind comes from.
    pub from_unit: Vector2<f64>,
}

impl MeanWind {
    pub fn new(speed_ref_m_s: f64, height_ref_m: f64, exponent: f64, min_height_m: f64, from_rad: f64) -> MeanWind {
        let (s, c) = math::sin_cos(from_rad);
        MeanWind {
            speed_ref_m_s,
            height_ref_m,
            exponent,
            min_height_m,
            from_unit: Vector2::new(c, s),
        }
    }

    /// The speed at height `z_m` (z Up in {U}), m/s.
    pub fn speed(&self, z_m: f64) -> f64 {
        self.speed_ref_m_s * math::pow(z_m.max(self.min_height_m) / self.height_ref_m, self.exponent)
    }

    /// The air mass velocity at height `z_m`, {U} [m/s].
    pub fn velocity(&self, z_m: f64) -> Vector3<f64> {
        (self.from_unit * -self.speed(z_m)).push(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wind_from_the_starboard_beam_of_a_ship_heading_north_comes_from_the_east() {
        assert!(from_starboard_beam(math::FRAC_PI_2).abs() < 1e-15);
        // Heading East (ψ = 0): starboard is South, so the wind comes from −90°.
        assert!((from_starboard_beam(0.0) + math::FRAC_PI_2).abs() < 1e-15);
        // Port beam of a ship heading East: from the North.
        assert!((from_ship_relative(0.0, -math::FRAC_PI_2) - math::FRAC_PI_2).abs() < 1e-15);
        let from = WindFrom::ShipRelative {
            ship_course_deg: 90.0,
            bearing_deg: 90.0,
        };
        assert!(from.angle_rad().abs() < 1e-15);
        assert!((WindFrom::AngleDeg(270.0).angle_rad() + math::FRAC_PI_2).abs() < 1e-15);
    }

    #[test]
    fn the_wind_over_the_deck_is_12_m_s_from_35_degrees_on_the_starboard_bow() {
        // The default case (est.): ship at 10 m/s, wind 7 m/s from the starboard beam →
        // over the deck ≈ 12 m/s from 35° on the starboard bow. Ship heading North.
        let course = math::FRAC_PI_2;
        let wind = MeanWind::new(7.0, 19.5, 1.0 / 7.0, 3.0, from_starboard_beam(course)).velocity(19.5);
        let ship = Vector3::new(0.0, 10.0, 0.0);
        let rel = wind - ship; // air relative to the deck
        let speed = math::hypot(rel.x, rel.y);
        assert!((speed - 149f64.sqrt()).abs() < 1e-12, "{speed}"); // √(7² + 10²) = 12.2 m/s
        // It comes from −rel; its bearing clockwise from the bow (North) is atan(7/10).
        let from = math::atan2(-rel.y, -rel.x);
        let bearing = math::wrap_pi(course - from).to_degrees();
        assert!((bearing - 34.99).abs() < 0.01, "{bearing}");
    }
}

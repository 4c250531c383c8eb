//! The recovery net: a rectangle on the flight deck, across the ship, fixed to the
//! hull. Its points are lever arms in the ship's axes {S} (x forward, y to port,
//! z up, origin at the centre of gravity; see [`crate::frame`]) and move rigidly
//! with the deck: p_U = position + R(φ, θ, ψ) · r_S.
//!
//! ```text
//!            port (+y)
//!        p2 ┌───────────┐         the net seen from astern, looking forward:
//!           │     c     │ height  its plane is spanned by y and z of {S}
//!           └───────────┘ p1
//!               width       starboard (−y)
//! ```
//!
//! - centre c = (−aft_of_cg, 0, deck_above_cg + center_above_deck);
//! - p1 = c + (0, −W/2, −H/2), the lower starboard corner, and p2 = c + (0, W/2, H/2),
//!   the upper port corner: the two DGPS antennas, on the diagonal (Kaminer et al.,
//!   *Cooperative Control of Small UAVs for Naval Applications*, section III, fig. 5);
//! - the normal n = R · (−1, 0, 0): perpendicular to the net's plane, pointing aft,
//!   against the ship's motion.
//!
//! The corners are ordered so that the paper's construction
//! n̂ = ẑ × d̂ / ‖ẑ × d̂‖, d̂ = (p2 − p1)/‖p2 − p1‖, gives the same aft normal when the
//! deck is level: ẑ × (0, W, H) = (−W, 0, 0) in {S}.

use nalgebra::{Rotation3, Vector3};
use serde::{Deserialize, Serialize};

/// Where the net is and how big it is.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct NetParams {
    /// Distance of the net's plane aft of the centre of gravity.
    #[schemars(extend("unit" = "m", "range" = "[-500, 500]"))]
    pub aft_of_cg_m: f64,
    /// Height of the flight deck above the centre of gravity.
    #[schemars(extend("unit" = "m", "range" = "[-50, 50]"))]
    pub deck_above_cg_m: f64,
    /// Height of the net's centre above the deck.
    #[schemars(extend("unit" = "m", "range" = "[-50, 50]"))]
    pub center_above_deck_m: f64,
    /// The net's width W across the ship.
    #[schemars(extend("unit" = "m", "range" = "(0, 100]"))]
    pub width_m: f64,
    /// The net's height H.
    #[schemars(extend("unit" = "m", "range" = "(0, 100]"))]
    pub height_m: f64,
}

/// The net's points in {S}.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NetGeometry {
    /// Lever arm of the centre \[m\].
    pub center: Vector3<f64>,
    /// Lever arm of the lower starboard corner (DGPS antenna 1) \[m\].
    pub p1: Vector3<f64>,
    /// Lever arm of the upper port corner (DGPS antenna 2) \[m\].
    pub p2: Vector3<f64>,
}

/// The net's points in {U} at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NetPoints {
    pub center: Vector3<f64>,
    pub p1: Vector3<f64>,
    pub p2: Vector3<f64>,
    /// Unit normal, aft.
    pub normal: Vector3<f64>,
}

/// The normal's direction in {S}: aft.
pub const NORMAL_IN_SHIP_AXES: Vector3<f64> = Vector3::new(-1.0, 0.0, 0.0);

impl NetGeometry {
    /// The lever arms of a net within the ranges of the ship's schema.
    pub fn new(p: &NetParams) -> NetGeometry {
        let center = Vector3::new(-p.aft_of_cg_m, 0.0, p.deck_above_cg_m + p.center_above_deck_m);
        let half_diagonal = Vector3::new(0.0, 0.5 * p.width_m, 0.5 * p.height_m);
        NetGeometry {
            center,
            p1: center - half_diagonal,
            p2: center + half_diagonal,
        }
    }

    /// The points in {U} for the centre of gravity at `cg` and attitude `att`
    /// ([`crate::frame::attitude`]).
    pub fn place(&self, cg: Vector3<f64>, att: &Rotation3<f64>) -> NetPoints {
        NetPoints {
            center: cg + att * self.center,
            p1: cg + att * self.p1,
            p2: cg + att * self.p2,
            normal: att * NORMAL_IN_SHIP_AXES,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::attitude;

    fn frigate_net() -> NetParams {
        NetParams {
            aft_of_cg_m: 45.0,
            deck_above_cg_m: 5.0,
            center_above_deck_m: 4.0,
            width_m: 6.0,
            height_m: 4.0,
        }
    }

    #[test]
    fn corners_sit_on_the_diagonal_around_the_centre() {
        let g = NetGeometry::new(&frigate_net());
        assert_eq!(g.center, Vector3::new(-45.0, 0.0, 9.0));
        assert_eq!(g.p1, Vector3::new(-45.0, -3.0, 7.0));
        assert_eq!(g.p2, Vector3::new(-45.0, 3.0, 11.0));
    }

    #[test]
    fn with_the_deck_level_the_paper_s_normal_is_ours() {
        use shipland_framework::math;
        let g = NetGeometry::new(&frigate_net());
        let psi = 2.2f64;
        let pts = g.place(Vector3::new(100.0, -50.0, 0.0), &attitude(0.0, 0.0, psi));
        // n̂ = ẑ × d̂ / ‖ẑ × d̂‖.
        let paper = Vector3::z().cross(&(pts.p2 - pts.p1)).normalize();
        assert!((paper - pts.normal).amax() < 1e-15, "{paper:?} vs {:?}", pts.normal);
        // Aft: against the course (cos ψ, sin ψ).
        let course = Vector3::new(math::cos(psi), math::sin(psi), 0.0);
        assert!((pts.normal.dot(&course) + 1.0).abs() < 1e-15);
        // The centre is the corners' midpoint (the paper's p_t).
        assert!(((pts.p1 + pts.p2) * 0.5 - pts.center).amax() < 1e-12);
    }

    #[test]
    fn bad_nets_are_refused_by_name() {
        // The ship's schema checks the net's numbers before its `build` runs.
        let r = crate::registry();
        let build = |net: &NetParams| {
            let text = ron::to_string(net).unwrap();
            shipland_framework::harness::Harness::new(&r, "ship", &format!("(net: {text})"), 100.0).map(|_| ())
        };
        let mut p = frigate_net();
        assert_eq!(build(&p), Ok(()));
        p.width_m = -6.0;
        assert_eq!(
            build(&p).unwrap_err(),
            "net.width_m must be within (0, 100] m (got -6); the net's width W across the ship"
        );
        p = frigate_net();
        p.aft_of_cg_m = f64::INFINITY;
        assert_eq!(
            build(&p).unwrap_err(),
            "net.aft_of_cg_m must be within [-500, 500] m (got inf); distance of the net's plane aft of the centre of \
             gravity"
        );
    }
}

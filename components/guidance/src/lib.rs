//! shipland's autoland guidance: what the ground station computes, and how a
//! landing is judged.
//!
//! - [`glideslope`] (kind `glideslope`, ground station, 20 Hz): the net's centre,
//!   heading and the stabilised glideslope attached to it, from the net's two DGPS
//!   receivers and its barometer (Kaminer et al., *Cooperative Control of Small UAVs
//!   for Naval Applications*, section III).
//! - [`path_follower`] (kind `path_follower`, ground station, 20 Hz): Serret–Frenet
//!   path following of segment 1 and the glideslope, turn-rate, climb-rate and
//!   airspeed commands to the autopilot, and the engine cut (section IV).
//! - [`net_impact`] (kind `net_impact`, truth side, 100 Hz): where the UAV meets the
//!   moving net, whether it is captured, or how it missed.
//!
//! Their parts: [`geometry`] (the glideslope and the Serret–Frenet frame, pure
//! functions), [`estimation`] (the constant-velocity trackers that filter and
//! propagate the measurements), [`turn_tracker`] (the UAV's tracker, which knows
//! the turn rate it commanded), [`control`] (the lateral and vertical laws and the
//! cut rule), [`mod@reference`] (the message a planner sends for segment 1).
//!
//! Use: the workspace calls [`register`] once with its registry; [`registry`] is a
//! registry with only these kinds, for tests and doc examples. Every kind's
//! defaults are its parameter file under `models/guidance/`, each number with its
//! source.

#![forbid(unsafe_code)]
pub mod approach;
pub mod control;
pub mod estimation;
pub mod geometry;
pub mod glideslope;
pub mod net_impact;
pub mod path_follower;
pub mod reference;
pub mod separation;
pub mod turn_tracker;

pub use glideslope::{GlideslopeEstimator, GlideslopeParams};
pub use net_impact::{NetImpact, NetImpactParams};
pub use path_follower::{PathFollower, PathFollowerParams};
pub use separation::{SeparationMonitor, SeparationMonitorParams};

use shipland_framework::component::Vec3;
use shipland_framework::harness::Harness;
use shipland_framework::registry::Registry;

/// Registers this crate's kinds: `glideslope`, `net_impact`, `path_follower`,
/// `separation_monitor`.
pub fn register(registry: &mut Registry) {
    registry
        .register::<GlideslopeEstimator>()
        .register::<NetImpact>()
        .register::<PathFollower>()
        .register::<SeparationMonitor>();
}

/// A registry holding only this crate's kinds.
///
/// ```
/// let registry = shipland_guidance::registry();
/// let names: Vec<&str> = registry.names().collect();
/// assert_eq!(names, ["glideslope", "net_impact", "path_follower", "separation_monitor"]);
/// ```
pub fn registry() -> Registry {
    let mut r = Registry::new();
    register(&mut r);
    r
}

/// Output `port` of a bench as a `Vec3` (for examples and tests).
pub fn vec3(h: &Harness, port: &str) -> Result<Vec3, String> {
    h.vec3(port)
}

#[cfg(test)]
mod tests {
    use super::*;
    use shipland_framework::registry::Kind;
    use shipland_framework::value::Value;

    #[test]
    fn every_shipped_parameter_file_parses_into_its_params() {
        fn parses<K: Kind>() -> K::Params {
            ron::from_str::<K::Params>(&K::defaults()).unwrap_or_else(|e| panic!("{}: {e}", K::NAME))
        }
        // The shipped numbers (sources in models/guidance/), pinned: a typo would move
        // every result.
        let g = parses::<GlideslopeEstimator>();
        assert_eq!((g.gamma_deg, g.length_m), (6.0, 400.0));
        let p = parses::<PathFollower>();
        assert_eq!(p.cut, control::CutRule::TimeToGo(1.2));
        let a = &p.approach;
        assert_eq!(
            (a.closure.min_mps, a.closure.max_mps, a.closure.wave_off_below_mps),
            (6.0, 12.0, 4.0)
        );
        assert_eq!((a.airspeed_min_of_v_c, a.airspeed_max_of_v_c), (0.885, 1.4));
        assert_eq!(
            (a.gates.len(), a.gates[0].to_go_m, a.gates[0].lateral_m),
            (1, 150.0, 5.0)
        );
        assert_eq!((a.commit_distance_m, a.max_attempts), (100.0, 3));
        assert_eq!(p.phi_max_deg, 30.0);
        let n = parses::<NetImpact>();
        assert_eq!((n.net_width_m, n.net_height_m), (6.0, 4.0));
    }

    #[test]
    fn every_kind_builds_from_its_defaults_and_restores_its_state() {
        let reg = registry();
        for kind in ["glideslope", "net_impact", "path_follower"] {
            let setup = |h: &mut Harness| {
                // The UAV's figures, which a graph takes from its airframe.
                if kind == "glideslope" {
                    h.set_input("approach_airspeed", Value::F64(20.0)).unwrap();
                }
                if kind == "net_impact" {
                    h.set_input("net_p1", Value::Vec3([0.0, -3.0, 7.0])).unwrap();
                    h.set_input("net_p2", Value::Vec3([0.0, 3.0, 11.0])).unwrap();
                    h.set_input("net_normal", Value::Vec3([-1.0, 0.0, 0.0])).unwrap();
                    h.set_input("wing_span", Value::F64(2.4)).unwrap();
                }
            };
            let mut h = Harness::new(&reg, kind, "()", 20.0).unwrap_or_else(|e| panic!("{kind}: {e}"));
            setup(&mut h);
            for _ in 0..30 {
                h.step().unwrap_or_else(|e| panic!("{kind}: {e}"));
            }
            let saved = h.save_state().unwrap();
            let mut again = Harness::new(&reg, kind, "()", 20.0).unwrap();
            setup(&mut again);
            for _ in 0..30 {
                again.step().unwrap();
            }
            again.load_state(&saved).unwrap_or_else(|e| panic!("{kind}: {e}"));
            assert_eq!(again.save_state().unwrap(), saved, "{kind}");
            let mut extra = saved.clone();
            extra.push(0);
            assert!(h.load_state(&extra).is_err(), "{kind} accepted trailing bytes");
            let err = Harness::new(&reg, kind, "(no_such_param: 1.0)", 20.0).err().unwrap();
            assert_eq!(err, "unknown parameter `no_such_param`", "{kind}");
        }
    }
}

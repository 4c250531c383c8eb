//! Each UAV's least separation from the others, measured on a plan file's nodes.
//!
//! The motion is the one the planner documents (`shipland_planner::separation`):
//! between nodes the cubic Hermite interpolant of positions and ground velocities;
//! after the last node the straight follow-on at the arrival ground speed for
//! `follow_on_m`; then the UAV has left (landed, or reached a coordinated point). A
//! pair is sampled every `step_s` while both are flying, and not at all while both
//! are within the coordinated point's exempt sphere. The planner's own report
//! samples its finer internal samples (nodes and midpoints), so the two can differ
//! by centimetres; this one needs nothing but the plan file.

use shipland_planner::plan::{UavPlan, state_at};

type V3 = [f64; 3];

/// The closest another UAV comes to one UAV.
#[derive(Clone, Debug, PartialEq)]
pub struct Closest {
    /// The other UAV.
    pub other: String,
    /// When, s.
    pub time_s: f64,
    /// Their distance, m.
    pub distance_m: f64,
}

fn norm(v: V3) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Where `u` is at `t`, or `None` before its first node or once it has left.
fn position(u: &UavPlan, t: f64) -> Option<V3> {
    let (first, last) = (u.nodes.first()?, u.nodes.last()?);
    if t < first.time_s {
        return None;
    }
    if t <= last.time_s {
        return state_at(&u.nodes, t).map(|(p, _, _)| p);
    }
    let speed = norm(last.velocity_mps);
    let d = speed * (t - last.time_s);
    (speed > 0.0 && d <= u.follow_on_m)
        .then(|| std::array::from_fn(|i| last.position_m[i] + u.follow_on_direction[i] * d))
}

/// For each UAV (in the plan's order), the closest any other comes; `None` for a
/// UAV alone. `exempt` is the coordinated point and its radius, if any.
pub fn closest(uavs: &[UavPlan], step_s: f64, exempt: Option<(V3, f64)>) -> Vec<Option<Closest>> {
    let mut best: Vec<Option<Closest>> = vec![None; uavs.len()];
    let end = uavs
        .iter()
        .filter_map(|u| {
            u.nodes
                .last()
                .map(|n| n.time_s + u.follow_on_m / norm(n.velocity_mps).max(1e-9))
        })
        .fold(0.0, f64::max);
    let near = |p: V3| exempt.is_some_and(|(c, r)| norm([p[0] - c[0], p[1] - c[1], p[2] - c[2]]) <= r);
    let samples = if step_s > 0.0 {
        (end / step_s).floor() as usize
    } else {
        0
    };
    for k in 0..=samples {
        let t = k as f64 * step_s;
        let at: Vec<Option<V3>> = uavs.iter().map(|u| position(u, t)).collect();
        for a in 0..uavs.len() {
            for b in a + 1..uavs.len() {
                let (Some(pa), Some(pb)) = (at[a], at[b]) else {
                    continue;
                };
                if near(pa) && near(pb) {
                    continue;
                }
                let d = norm([pa[0] - pb[0], pa[1] - pb[1], pa[2] - pb[2]]);
                for (me, other) in [(a, b), (b, a)] {
                    if best[me].as_ref().is_none_or(|c| d < c.distance_m) {
                        best[me] = Some(Closest {
                            other: uavs[other].name.clone(),
                            time_s: t,
                            distance_m: d,
                        });
                    }
                }
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use shipland_planner::plan::{Node, SpeedProfile};

    /// A UAV in straight, level flight from `p0` at ground velocity `v` for 10 s,
    /// then `follow_on_m` on along x.
    fn straight(name: &str, p0: V3, v: V3, follow_on_m: f64) -> UavPlan {
        let nodes = (0..=10)
            .map(|k| {
                let t = k as f64;
                Node {
                    tau_m: t,
                    time_s: t,
                    position_m: std::array::from_fn(|i| p0[i] + v[i] * t),
                    velocity_mps: v,
                    airspeed_mps: norm(v),
                    airspeed_rate_mps2: 0.0,
                    gamma_rad: 0.0,
                    mu_rad: 0.0,
                    phi_rad: 0.0,
                    n_z: 1.0,
                    n_x: 0.0,
                    thrust_n: 0.0,
                    delta_t: 0.0,
                    lift_coefficient: 0.0,
                }
            })
            .collect();
        UavPlan {
            name: name.into(),
            landing_slot: 0,
            arrival_time_s: 10.0,
            slot_time_s: 10.0,
            time_of_flight_s: 10.0,
            path_length_m: 10.0 * norm(v),
            fuel_kg: 0.0,
            parameters: vec![],
            tau_f_m: 10.0,
            path_coefficients: [vec![], vec![], vec![]],
            speed: SpeedProfile::Polynomial { coefficients: vec![] },
            follow_on_direction: [1.0, 0.0, 0.0],
            follow_on_speed_mps: norm(v),
            follow_on_m,
            hold: None,
            nodes,
        }
    }

    #[test]
    fn converging_tracks_are_closest_where_geometry_says() {
        // b closes on a at 5 m/s from 100 m: 50 m apart at t = 10 s, its last node.
        let a = straight("a", [0.0, 0.0, 50.0], [10.0, 0.0, 0.0], 0.0);
        let b = straight("b", [0.0, 100.0, 50.0], [10.0, -5.0, 0.0], 0.0);
        let c = closest(&[a, b], 0.5, None);
        let ca = c[0].as_ref().unwrap();
        assert_eq!((ca.other.as_str(), ca.time_s), ("b", 10.0));
        assert!((ca.distance_m - 50.0).abs() < 1e-9, "{ca:?}");
        assert_eq!(c[1].as_ref().unwrap().other, "a");
    }

    #[test]
    fn a_uav_that_has_left_is_not_counted_and_a_lone_uav_has_no_closest() {
        // a stops at t = 10 s (no follow-on); b passes its last place at t = 20 s.
        let a = straight("a", [0.0, 0.0, 50.0], [10.0, 0.0, 0.0], 0.0);
        let b = straight("b", [-100.0, 0.0, 50.0], [10.0, 0.0, 0.0], 200.0);
        let c = closest(&[a.clone(), b], 0.5, None);
        assert!((c[0].as_ref().unwrap().distance_m - 100.0).abs() < 1e-9);
        assert_eq!(closest(&[a], 0.5, None), vec![None]);
    }

    #[test]
    fn pairs_both_inside_the_exempt_sphere_are_not_counted() {
        // Two UAVs meeting at one point from opposite sides: exempt within 60 m of it.
        let a = straight("a", [-100.0, 0.0, 50.0], [10.0, 0.0, 0.0], 0.0);
        let b = straight("b", [100.0, 0.0, 50.0], [-10.0, 0.0, 0.0], 0.0);
        let c = closest(&[a, b], 0.5, Some(([0.0, 0.0, 50.0], 60.0)));
        // At t = 4 s each is 60 m out, both inside (the sphere is closed): the last
        // pair counted is at 3.5 s, 130 m apart.
        let ca = c[0].as_ref().unwrap();
        assert_eq!(ca.time_s, 3.5, "{c:?}");
        assert!((ca.distance_m - 130.0).abs() < 1e-9, "{c:?}");
    }
}

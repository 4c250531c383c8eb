//! The net's DGPS corners move rigidly with the deck in a seaway: at every step
//! p1 and p2 equal position + R(euler) · lever arm, ‖p2 − p1‖ is constant to
//! rounding, the centre is their midpoint, the normal is a unit vector
//! perpendicular to p2 − p1 and to the net's vertical edge, and it points aft
//! when the ship is level. Signs: the net (astern) goes down when the bow pitches
//! up, and the starboard corner goes down when the ship rolls to starboard.

mod common;
use common::*;
use nalgebra::Vector3;
use shipland_framework::math;
use shipland_ship::frame::attitude;

/// Output `name` as a vector.
fn vector(h: &shipland_framework::harness::Harness, name: &str) -> Vector3<f64> {
    vec3(h, name).into()
}

/// Lever arms of the frigate's net in ship axes (x forward, y port, z up).
const CENTER: Vector3<f64> = Vector3::new(-45.0, 0.0, 9.0);
const P1: Vector3<f64> = Vector3::new(-45.0, -3.0, 7.0);
const P2: Vector3<f64> = Vector3::new(-45.0, 3.0, 11.0);

#[test]
fn the_corners_are_the_deck_s_points_at_every_step() {
    // The envelope's sea (Hs 1.25 m, T0 7.5 s) from 60° off the bow, so that the
    // deck both rolls and pitches; course 130°, far from the origin.
    let params = format!(
        "(course_deg: 130.0, initial_position_m: (-800.0, 2500.0), {})",
        sea(1.25, 7.5, 60.0)
    );
    let mut h = ship(&params, 20.0, 11);
    let diagonal = (36.0f64 + 16.0).sqrt(); // √(W² + H²) for 6 m × 4 m
    let (mut max_roll, mut max_pitch) = (0.0f64, 0.0f64);
    for _ in 0..12_000 {
        h.step().unwrap();
        let p = vector(&h, "position");
        let e = vec3(&h, "euler");
        (max_roll, max_pitch) = (max_roll.max(e[0].abs()), max_pitch.max(e[1].abs()));
        let att = attitude(e[0], e[1], e[2]);
        let at = |r: Vector3<f64>| p + att * r;
        let (p1, p2, c, n) = (
            vector(&h, "net_p1"),
            vector(&h, "net_p2"),
            vector(&h, "net_center"),
            vector(&h, "net_normal"),
        );
        // Same operations as the kind: equal to the last bit.
        assert_eq!(p1, at(P1));
        assert_eq!(p2, at(P2));
        assert_eq!(c, at(CENTER));
        assert_eq!(scalar(&h, "net_altitude"), c.z);
        // Rigid: the diagonal keeps its length. Rotation rounds to a few ε per
        // component of |r| ≤ 12 m, and p ≈ 3 km adds ε·3000 to each coordinate.
        let d = p2 - p1;
        assert!((d.norm() - diagonal).abs() < 1e-11, "‖p2 − p1‖ = {}", d.norm());
        assert!(((p1 + p2) * 0.5 - c).amax() < 1e-11);
        // The normal: unit, perpendicular to the diagonal and to the net's plane.
        assert!((n.norm() - 1.0).abs() < 1e-15);
        assert!(n.dot(&d).abs() < 1e-11, "n · d = {}", n.dot(&d));
        let up_edge = att * Vector3::z();
        assert!(n.dot(&up_edge).abs() < 1e-15);
    }
    // The record did move the deck (σφ ≈ 0.55°, σθ ≈ 0.32° in this sea, so a
    // 10-minute record's largest values are ≈ 3σ).
    assert!(
        max_roll > 1.0f64.to_radians() && max_pitch > 0.5f64.to_radians(),
        "{max_roll} {max_pitch}"
    );
}

#[test]
fn the_normal_points_aft_when_the_ship_is_level() {
    // Calm water: level at every step, so the paper's normal ẑ × d̂ (normalised)
    // is the port's, and both point against the course.
    let mut h = ship("(course_deg: -60.0)", 10.0, 0);
    for _ in 0..10 {
        h.step().unwrap();
        let (p1, p2, n) = (vector(&h, "net_p1"), vector(&h, "net_p2"), vector(&h, "net_normal"));
        let paper = Vector3::z().cross(&(p2 - p1)).normalize();
        assert!((paper - n).norm() < 1e-15, "{paper:?} vs {n:?}");
        let course = Vector3::new(math::cos(-60f64.to_radians()), math::sin(-60f64.to_radians()), 0.0);
        assert!((n.dot(&course) + 1.0).abs() < 1e-15);
    }
}

#[test]
fn bow_up_lowers_the_net_and_starboard_down_raises_the_port_corner() {
    // R's third row is (sin θ, cos θ sin φ, cos θ cos φ) (frame.rs), so the net's
    // centre, 45 m astern and 9 m up, sits Δz = −45 sin θ + 9 cos θ cos φ above the
    // centre of gravity: below 9 m whenever the bow is up. The diagonal
    // p2 − p1 = R (0, 6, 4) rises 6 cos θ sin φ + 4 cos θ cos φ: more than its
    // level share whenever the starboard side (p1's) is down.
    let mut h = ship(&format!("({})", sea(1.25, 7.5, 45.0)), 10.0, 3);
    let (mut bow_up, mut starboard_down) = (0, 0);
    for _ in 0..6000 {
        h.step().unwrap();
        let (p, e) = (vec3(&h, "position"), vec3(&h, "euler"));
        let (c, p1, p2) = (vec3(&h, "net_center"), vec3(&h, "net_p1"), vec3(&h, "net_p2"));
        let (st, ct) = math::sin_cos(e[1]);
        let (sf, cf) = math::sin_cos(e[0]);
        let dz = c[2] - p[2];
        assert!((dz - (-45.0 * st + 9.0 * ct * cf)).abs() < 1e-12);
        let rise = p2[2] - p1[2];
        assert!((rise - (6.0 * ct * sf + 4.0 * ct * cf)).abs() < 1e-12);
        if e[1] > 1e-3 {
            assert!(dz < 9.0, "θ = {}: the net must be low, Δz = {dz}", e[1]);
            bow_up += 1;
        }
        if e[0] > 1e-3 {
            assert!(
                rise > 4.0 * ct * cf,
                "φ = {}: p2 (port) must rise over p1 (starboard)",
                e[0]
            );
            starboard_down += 1;
        }
    }
    // Both signs were met many times in the record.
    assert!(bow_up > 100 && starboard_down > 100, "{bow_up} {starboard_down}");
}

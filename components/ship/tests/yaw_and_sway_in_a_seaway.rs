//! The ship's motion in the horizontal plane: in a seaway the course keeping makes
//! the yaw oscillate about the course with its amplitude and period and swings
//! the centre of gravity across the track with it; the waves add their own sway
//! and yaw; in calm water the ship holds its course exactly; and each part
//! switches off.

mod common;
use common::*;

/// (yaw, sway across the track, its rate) every 0.1 s for `seconds`, the ship
/// steaming East from the origin.
fn plane_record(text: &str, seconds: f64) -> Vec<(f64, f64, f64, f64)> {
    let mut h = ship(text, 10.0, 4);
    let mut out = Vec::new();
    for n in 0..(seconds * 10.0) as usize {
        h.step().unwrap();
        // The outputs now are those of step n (written before its update).
        let t = n as f64 / 10.0;
        let (p, v, e) = (vec3(&h, "position"), vec3(&h, "velocity"), vec3(&h, "euler"));
        out.push((t, e[2], p[1], v[1]));
    }
    out
}

#[test]
fn the_course_keeping_oscillates_about_the_course_and_swings_the_ship_across_it() {
    // Waves from ahead (a head sea sways and yaws nothing) and their own sway off:
    // only the course keeping, 1.5° over 9 s at 10 m/s.
    let text = format!(
        "({}, plane: (waves: false, course_keeping_amplitude_deg: 1.5, course_keeping_period_s: 9.0))",
        sea(0.88, 7.5, 0.0)
    );
    let rec = plane_record(&text, 90.0);
    let max_yaw = rec.iter().map(|r| r.1.abs()).fold(0.0, f64::max);
    let max_sway = rec.iter().map(|r| r.2.abs()).fold(0.0, f64::max);
    // Sampled every 0.1 s of a 9 s sine: the peaks within 1 − cos(π/90) of them.
    assert!(
        (max_yaw.to_degrees() - 1.5).abs() < 1e-3,
        "yaw amplitude {}°",
        max_yaw.to_degrees()
    );
    // U A T/(2π) = 10 · 0.02618 · 9 / 2π = 0.375 m.
    let want = 10.0 * 1.5f64.to_radians() * 9.0 / std::f64::consts::TAU;
    assert!(
        (max_sway - want).abs() < 1e-3 * want + 1e-3,
        "sway amplitude {max_sway} m, want {want}"
    );
    // Its period: the yaw's zero up-crossings 9 s apart.
    let ups: Vec<f64> = rec
        .windows(2)
        .filter(|w| w[0].1 < 0.0 && w[1].1 >= 0.0)
        .map(|w| w[1].0)
        .collect();
    for pair in ups.windows(2) {
        assert!((pair[1] - pair[0] - 9.0).abs() < 0.11, "crossings {ups:?}");
    }
    // The sway's rate is the track's turn: U sin(yaw) to first order.
    for r in &rec {
        assert!(
            (r.3 - 10.0 * r.1).abs() < 1e-12,
            "at {} s: {} vs {}",
            r.0,
            r.3,
            10.0 * r.1
        );
    }
}

#[test]
fn beam_waves_sway_the_ship_and_calm_water_leaves_the_course_exact() {
    // Sea state 3 from the starboard beam, course keeping off: the waves' own sway,
    // of the order of the wave amplitude (σ_ζ = Hs/4 = 0.22 m), no yaw from a beam sea
    // (its yaw gain is 0).
    let text = format!(
        "({}, plane: (waves: true, course_keeping_amplitude_deg: 0.0, course_keeping_period_s: 9.0))",
        sea(0.88, 7.5, 90.0)
    );
    let rec = plane_record(&text, 300.0);
    let rms = (rec.iter().map(|r| r.2 * r.2).sum::<f64>() / rec.len() as f64).sqrt();
    assert!((0.1..0.4).contains(&rms), "sway rms {rms} m");
    assert!(rec.iter().all(|r| r.1.abs() < 1e-12), "a beam sea yawed the ship");
    // Quartering waves yaw it.
    let text = format!(
        "({}, plane: (waves: true, course_keeping_amplitude_deg: 0.0, course_keeping_period_s: 9.0))",
        sea(0.88, 7.5, 135.0)
    );
    let rec = plane_record(&text, 300.0);
    assert!(rec.iter().any(|r| r.1.abs() > 0.05f64.to_radians()));
    // Calm water: the shipped defaults (course keeping on) hold the course exactly.
    let rec = plane_record("()", 60.0);
    assert!(rec.iter().all(|r| r.1 == 0.0 && r.2 == 0.0 && r.3 == 0.0));
}

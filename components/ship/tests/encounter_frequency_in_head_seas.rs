//! The ship meets the waves at the encounter frequency ωe = ω − ω² U cos β / g.
//!
//! 1. Kinematics: the `wave_elevation` the moving ship reports is the sea fixed in
//!    {U}, ζ(p, t) = Σ a cos(ω t − k d·p + φ), sampled at its own `position`.
//! 2. Spectrum: steaming at 10 m/s into head seas shortens the heave's mean
//!    zero-up-crossing period from Rice's Tz = 2π √(m0/m2) at rest to Rice's Tz
//!    with the moments taken in ωe, as the records' up-crossing counts show.

mod common;
use common::*;
use shipland_framework::rng::RngStream;
use shipland_ship::seaway::Seaway;
use shipland_ship::theoretical_moments;

#[test]
fn the_reported_elevation_is_the_fixed_sea_at_the_moving_centre_of_gravity() {
    for (course, from) in [(0.0, 0.0), (73.0, 140.0), (-120.0, 90.0)] {
        let text = format!(
            // Linear theory's reference point: the track without sway (the
            // elevation is reported there; the sway is a response to it).
            "(course_deg: {course:?}, initial_position_m: (300.0, -40.0), {}, plane: (waves: false, \
             course_keeping_amplitude_deg: 0.0, course_keeping_period_s: 9.0))",
            sea(0.88, 7.5, from)
        );
        let p = params(&text);
        let seed = 21;
        let mut h = ship(&text, 10.0, seed);
        // The same draws as the kind: stream `seaway` of the bench's path `bench`.
        let mut rng = RngStream::new(seed, "bench", "seaway");
        let sea = Seaway::synthesise(&p.sea.wave_spectrum(), 150, p.wave_propagation_rad(), &mut rng);
        for n in 0..3000 {
            h.step().unwrap();
            let t = n as f64 / 10.0;
            let pos = vec3(&h, "position");
            let want = sea.elevation_at(pos[0], pos[1], t);
            // Phases ω t ≲ 5 · 300 rad carry rounding ≈ 300 · 5 · ε each; 150
            // components of ≲ 0.1 m: far below 1e-9 m.
            let got = scalar(&h, "wave_elevation");
            assert!(
                (got - want).abs() < 1e-9,
                "course {course}, from {from}, t = {t}: {got} vs {want}"
            );
        }
    }
}

/// Mean zero-up-crossing period of heave over `seeds` one-hour records at 5 Hz,
/// with its standard error across the seeds.
fn measured_heave_tz(text: &str, seeds: u64) -> (f64, f64) {
    const RATE_HZ: f64 = 5.0;
    const RECORD_S: f64 = 3600.0;
    let tz: Vec<f64> = (0..seeds)
        .map(|seed| {
            let r = record(text, RATE_HZ, 500 + seed, (RECORD_S * RATE_HZ) as usize);
            RECORD_S / up_crossings(&r.heave) as f64
        })
        .collect();
    mean_and_se(&tz)
}

#[test]
fn head_seas_at_speed_shorten_the_heave_period_as_the_encounter_frequency_predicts() {
    let at_rest = format!("(speed_m_s: 0.0, {})", sea(0.88, 7.5, 0.0));
    let under_way = format!("(speed_m_s: 10.0, {})", sea(0.88, 7.5, 0.0));
    let rice_rest = theoretical_moments(&params(&at_rest))
        .unwrap()
        .heave
        .zero_crossing_period_s();
    let rice_way = theoretical_moments(&params(&under_way))
        .unwrap()
        .heave
        .zero_crossing_period_s();
    // The prediction itself: at 10 m/s a 7.5 s wave is met every 4.0 s
    // (ωe = ω + ω² U / g = 0.838 + 0.716); the heave, which favours the long
    // waves a 124 m hull does not cancel, shortens from ≈ 7.6 s to ≈ 5.6 s.
    assert!(
        rice_way < 0.8 * rice_rest,
        "Rice: {rice_rest} s at rest, {rice_way} s under way"
    );
    let (rest, rest_se) = measured_heave_tz(&at_rest, 8);
    let (way, way_se) = measured_heave_tz(&under_way, 8);
    eprintln!(
        "heave Tz at rest: {rest:.3} ± {rest_se:.3} s (Rice {rice_rest:.3}); under way {way:.3} ± {way_se:.3} s (Rice {rice_way:.3})"
    );
    // Each mean within 4 standard errors of Rice, the standard errors measured
    // from the seeds' scatter (≈ 0.3 %: the two periods differ by 90 of them). A
    // sum of 150 cosines is Gaussian enough, and 5 Hz resolves the crossings
    // (28 samples a period), for no further allowance to be needed.
    for (got, se, want, what) in [
        (rest, rest_se, rice_rest, "at rest"),
        (way, way_se, rice_way, "under way"),
    ] {
        assert!(
            se < 0.01 * want,
            "{what}: the standard error {se} s is too large to separate the periods"
        );
        assert!(
            (got - want).abs() < 4.0 * se,
            "{what}: Tz {got} s, Rice {want} s, standard error {se} s"
        );
    }
    // And the shift is the predicted one, not an artefact of either record.
    let ratio = way / rest;
    let ratio_se = ratio * ((rest_se / rest).powi(2) + (way_se / way).powi(2)).sqrt();
    assert!(
        (ratio - rice_way / rice_rest).abs() < 4.0 * ratio_se,
        "shift {ratio} ± {ratio_se}"
    );
}

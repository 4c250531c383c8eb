//! The aircraft and its engine together, in open loop (graphs/open_loop_trim.ron):
//! trimmed level cruise holds, the mass falls by the fuel the engine reports, and
//! with the engine cut the aircraft glides at the polar's L/D.

mod common;

use common::Run;
use shipland_aircraft::{aero, trim};
use shipland_framework::math;

const G: f64 = aero::G;

/// The open-loop graph at throttle `delta_t` (engine started at it), n_z, bank.
fn open_loop(delta_t: f64, n_z: f64, extra: &[String]) -> Run {
    let mut sets = vec![
        format!("throttle.values=[(0.0, {delta_t:?})]"),
        format!("engine.initial_delta_t=Given({delta_t:?})"),
        format!("load.values=[(0.0, {n_z:?})]"),
    ];
    sets.extend_from_slice(extra);
    Run::new("open_loop_trim.ron", &sets)
}

#[test]
fn trimmed_level_cruise_holds_altitude_and_speed_for_60_s() {
    // Trim at 25 m/s, 100 m, 10 kg: T = D = 9.446 N, δT = √(D/T_max) = 0.486.
    let af = trim::silver_fox().unwrap();
    let eng = trim::silver_fox_engine().unwrap();
    let t = trim::level(&af, 25.0, 100.0, 10.0, 1.0).unwrap();
    let delta_t = trim::throttle_for(&eng, t.drag_n).unwrap();
    let mut run = open_loop(delta_t, 1.0, &[]);
    run.step();
    let (z0, v0) = (run.vec3("uav.position")[2], run.f64("uav.airspeed"));
    let (mut dz, mut dv): (f64, f64) = (0.0, 0.0);
    while run.t() < 60.0 {
        run.step();
        dz = dz.max((run.vec3("uav.position")[2] - z0).abs());
        dv = dv.max((run.f64("uav.airspeed") - v0).abs());
    }
    // The only thing that moves the trim is the fuel burnt: C_s δT³ = 5.8e-5 kg/s,
    // 3.5 g in 60 s, Δm/m = 3.5e-4. With n_z = 1 the lift is the weight whatever
    // the speed, so γ̇ = (g/V)(1 − cos γ) keeps γ = 0: the altitude moves by rounding
    // only (bound 1 mm). The induced drag (1.75 N) falls by 2 Δm/m: ≤ 1.2e-3 N of
    // thrust excess, ≤ 1.2e-4 m/s², growing linearly from 0: ≤ 3.6 mm/s by 60 s
    // (less, as the drag grows with V). Bound 1 cm/s.
    assert!(dz < 1e-3, "altitude moved by up to {dz} m");
    assert!(dv < 0.01, "airspeed moved by up to {dv} m/s");
    let burnt = 10.0 - run.f64("uav.mass");
    assert!(
        (burnt - 60.0 * 0.0005 * delta_t.powi(3)).abs() < 1e-6,
        "burnt {burnt} kg"
    );
}

#[test]
fn the_mass_falls_by_the_integral_of_the_fuel_flow() {
    // Throttle steps 0.2 → 1.0 → 0.5 (the engine at 50 Hz, the aircraft at 100 Hz):
    // the aircraft holds each fuel-flow sample over its steps and integrates ṁ =
    // −fuel_flow exactly for a held value, so the mass lost equals Σ fuel_flow dt
    // over the 100 Hz steps, to rounding (≤ 2 ulp of 10 kg per step).
    let sets = ["throttle.values=[(0.0, 0.2), (3.0, 1.0), (8.0, 0.5)]".to_string()];
    let mut run = open_loop(0.2, 1.0, &sets);
    let mut integral = 0.0;
    let mut steps = 0;
    while run.t() < 15.0 {
        run.step();
        integral += run.f64("engine.fuel_flow") * 0.01;
        steps += 1;
    }
    // The last step's flow is not yet integrated by the aircraft: its mass output
    // is the state at the start of that step.
    integral -= run.f64("engine.fuel_flow") * 0.01;
    let lost = 10.0 - run.f64("uav.mass");
    let tol = steps as f64 * 2.0 * f64::EPSILON * 10.0;
    assert!(
        (lost - integral).abs() < tol,
        "lost {lost} kg, ∫ fuel_flow dt = {integral} kg"
    );
    // And the flow is the engine's: full throttle burns 0.5 g/s once spooled up
    // (0.3 s lag: by 8 s, 17 t_δ later, e^(−17) of the step is left).
    assert!(integral > 5.0 * 0.0005 * 0.99, "{integral}");
}

#[test]
fn with_the_engine_cut_the_aircraft_glides_at_the_polar_s_l_over_d() {
    // Cut at t = 0 (the engine's `cut` is not wired here, so the throttle schedule
    // goes to 0: the same spool-down), n_z = 0.997 held: once γ and V have settled
    // (γ̇ = (g/V)(n_z − cos γ), time constant V/(g |sin γ|) ≈ 30 s: e^(−10) of the
    // start left by 300 s; V follows in ≈ 10 s), tan γ = −C_D/C_L at
    // the C_L = n_z m g / (q S) of the speed reached. The glide is quasi-steady
    // only: ρ grows as it sinks, V̇/(g sin γ) ≈ V²/(2 H_ρ g) ≈ 2e-3 (H_ρ = 10.4 km):
    // tolerance 0.5 % (2.5 × that).
    let n_z = 0.997;
    let sets = [
        "throttle.values=[(0.0, 0.0)]".to_string(),
        "uav.position_m=(0.0, 0.0, 1500.0)".to_string(),
    ];
    let mut run = open_loop(0.0, n_z, &sets);
    run.run_to(300.0);
    let af = trim::silver_fox().unwrap();
    let (v, gamma, z) = (
        run.f64("uav.airspeed"),
        run.f64("uav.gamma"),
        run.vec3("uav.position")[2],
    );
    let qs = 0.5 * aero::isa_density(z) * v * v * af.wing_area_m2;
    let cl = n_z * 10.0 * G / qs;
    let ld = cl / (af.cd0 + af.k_induced * cl * cl);
    let got = math::tan(gamma);
    assert!(
        ((got + 1.0 / ld) * ld).abs() < 5e-3,
        "tan γ = {got}, −D/L = {}",
        -1.0 / ld
    );
    // The glide helper agrees on the speed for that C_L, to the same 0.5 % (V ∝ √ρ⁻¹
    // and ρ is taken at the height reached).
    let g = trim::glide(&af, cl, z, 10.0).unwrap();
    assert!(
        (g.airspeed_mps / v - 1.0).abs() < 5e-3,
        "V {v}, glide trim {}",
        g.airspeed_mps
    );
}

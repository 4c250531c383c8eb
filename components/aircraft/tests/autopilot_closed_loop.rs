//! The autopilot flying the point-mass aircraft and its engine
//! (graphs/closed_loop.ron), commanded by a test ground station: trim hold, the
//! turn-rate response, the limits under a huge command, the airspeed response and
//! integrator, the climb-rate response, lost link.

mod common;

use common::Run;
use shipland_aircraft::aero::G;
use shipland_framework::math;

fn closed_loop(sets: &[&str]) -> Run {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Run::new("closed_loop.ron", &sets)
}

/// μ unwrapped across ±π.
fn unwrap(prev: f64, now: f64) -> f64 {
    prev + math::wrap_pi(now - prev)
}

#[test]
fn before_any_command_it_holds_its_trim_for_60_s() {
    let mut run = closed_loop(&[]);
    run.step();
    let (z0, v0) = (run.vec3("uav.position")[2], run.f64("uav.airspeed"));
    let (mut dz, mut dv, mut phi): (f64, f64, f64) = (0.0, 0.0, 0.0);
    while run.t() < 60.0 {
        run.step();
        dz = dz.max((run.vec3("uav.position")[2] - z0).abs());
        dv = dv.max((run.f64("uav.airspeed") - v0).abs());
        phi = phi.max(run.f64("uav.phi").abs());
        assert!(!run.bool("ap.lost_link"));
    }
    // The only disturbance is the fuel burnt (3.5 g, Δm/m = 3.5e-4), which the
    // autopilot's 10 kg model does not know: it overestimates the induced drag by
    // 2 Δm/m · 1.75 N = 1.2e-3 N, an airspeed error of τ_V · 1.2e-4 m/s² = 4e-4
    // m/s before the integrator removes it. The vertical law asks n_z = cos γ / cos φ
    // = 1 at γ = 0 on the held altitude, and the point mass then keeps γ = 0
    // whatever its speed: the altitude moves by rounding only. Bounds: 1 cm/s and
    // 1 mm; wings level exactly.
    assert!(dv < 0.01, "airspeed moved by up to {dv} m/s");
    assert!(dz < 1e-3, "altitude moved by up to {dz} m");
    assert_eq!(phi, 0.0);
}

#[test]
fn a_commanded_turn_rate_is_reached_first_order_with_tau() {
    // From t = 1 s: turn left at r_c = 0.1 rad/s (μ increasing), level, 25 m/s.
    let r_c = 0.1;
    let mut run = closed_loop(&[
        "station.turn_rate=[(0.0, 0.1)]",
        "station.airspeed=[(0.0, 25.0)]",
        "station.start_s=1.0",
        "station.stop_s=1000.0",
    ]);
    let (t_c, tau) = (1.0, 0.7);
    run.run_to(t_c);
    let mut mu = run.f64("uav.mu");
    let mut history = vec![];
    while run.t() < t_c + 12.0 {
        run.step();
        mu = unwrap(mu, run.f64("uav.mu"));
        history.push((run.t(), mu, run.vec3("uav.position")[2]));
    }
    // μ̇ over 40 ms windows against r_c (1 − e^(−(t − t_c − d)/τ)). The command is
    // latched at the autopilot's tick t_c and its bank reaches the aircraft as a
    // 50 Hz staircase: d is between 0 and 30 ms, so the expected rate is known to
    // r_c e^(−(t−t_c)/τ) · 0.03/τ ≤ 0.043 r_c e^(−(t−t_c)/τ); the window's own
    // curvature error is below 1e-3 r_c. Bank at 25 m/s: atan(r V / g) = 14°.
    let rate_at = |t: f64| {
        let i = history.iter().position(|h| h.0 >= t - 1e-9).unwrap();
        (history[i + 4].1 - history[i].1) / (history[i + 4].0 - history[i].0)
    };
    for dt in [0.35, 0.7, 1.4, 2.8] {
        let got = rate_at(t_c + dt);
        let mid = dt + 0.02 - 0.015;
        let want = r_c * (1.0 - math::exp(-mid / tau));
        let tol = r_c * math::exp(-mid / tau) * 0.015 / tau * 1.1 + 1e-3 * r_c;
        assert!((got - want).abs() < tol, "t_c + {dt}: μ̇ = {got}, want {want} ± {tol}");
    }
    // At t_c + τ the 63 % mark, and the final rate itself to 0.5 % (e^(−14) left).
    let at_tau = rate_at(t_c + tau - 0.02) / r_c;
    assert!((at_tau - 0.632).abs() < 0.03, "{at_tau}");
    let end = rate_at(t_c + 9.8);
    assert!((end - r_c).abs() < 5e-3 * r_c, "final μ̇ = {end}");
    // Level all along: the vertical loop absorbs the turn's n_z = 1/cos φ to < 0.5 m.
    let z0 = history[0].2;
    let dz = history.iter().map(|h| (h.2 - z0).abs()).fold(0.0, f64::max);
    assert!(dz < 0.5, "altitude moved {dz} m in the turn entry");
}

#[test]
fn a_huge_turn_command_stops_at_the_bank_limit_and_turns_at_its_rate() {
    // 10 rad/s asked for: the bank stops at 30°, the turn at g tan 30° / V (right
    // way: negative command, right bank, μ decreasing), the load factor within 2.5.
    let mut run = closed_loop(&[
        "station.turn_rate=[(0.0, -10.0)]",
        "station.climb_rate=[(0.0, 50.0)]",
        "station.airspeed=[(0.0, 25.0)]",
        "station.start_s=0.0",
        "station.stop_s=1000.0",
    ]);
    let phi_max = 30.0_f64.to_radians();
    let (mut phi_top, mut nz_top): (f64, f64) = (0.0, 0.0);
    while run.t() < 20.0 {
        run.step();
        phi_top = phi_top.max(run.f64("uav.phi").abs());
        nz_top = nz_top.max(run.f64("ap.n_z"));
        assert!(run.f64("ap.n_z") >= 0.0);
    }
    assert!(phi_top <= phi_max + 1e-15, "bank reached {} deg", phi_top.to_degrees());
    assert!(nz_top <= 2.5, "n_z reached {nz_top}");
    // It sits at the limit, but for the airspeed's change over one 20 ms tick (the
    // reachable rate is clamped with the V of one tick, the bank made with the
    // next): ΔV/V < 1e-3.
    let phi = run.f64("uav.phi");
    assert!(
        phi > 0.0 && (phi - phi_max).abs() < 1e-3,
        "the bank sits at the limit: {phi}"
    );
    // Turn rate: −g n_z sin φ / (V cos γ), measured against the state's own values.
    let mu0 = run.f64("uav.mu");
    let (v, gamma, n_z) = (run.f64("uav.airspeed"), run.f64("uav.gamma"), run.f64("uav.n_z"));
    run.step();
    let rate = math::wrap_pi(run.f64("uav.mu") - mu0) / 0.01;
    let want = -G * n_z * math::sin(phi) / (v * math::cos(gamma));
    // One 10 ms step of a rate that changes by < 1e-3 of itself per step.
    assert!((rate / want - 1.0).abs() < 2e-3, "μ̇ {rate}, want {want}");
}

/// Airspeed after a command step 25 → 26 m/s at t = 1 s (with `sets` added).
fn airspeed_step(sets: &[&str]) -> Vec<(f64, f64)> {
    let mut all = vec![
        "station.airspeed=[(0.0, 25.0), (1.0, 26.0)]",
        "station.start_s=0.0",
        "station.stop_s=1000.0",
    ];
    all.extend_from_slice(sets);
    let mut run = closed_loop(&all);
    let mut out = vec![];
    while run.t() < 200.0 {
        run.step();
        out.push((run.t(), run.f64("uav.airspeed")));
    }
    out
}

#[test]
fn the_airspeed_follows_its_command_with_tau_and_the_engine_lag() {
    // With the autopilot's model exact, the thrust asked for would give V̇ = (V_c −
    // V)/τ_V; the engine delivers it through its lag t_δ inside the loop, so V
    // follows 1/(τ t_δ s² + τ s + 1): poles a, b = (τ ∓ √(τ² − 4 τ t_δ))/(2 τ t_δ)
    // = 0.376 and 2.958 /s, step response 1 − (b e^(−a t) − a e^(−b t))/(b − a).
    // Deviations: T ∝ n² lags like n only to first order (the 1 m/s step asks
    // 3.3 N on 9.4 N: (ΔT/2T)² ≈ 3 % of the change while spooling up); the drag
    // term of the thrust also lags (dD/dV V̇ t_δ ≈ 0.05 N, 1.5 %); the command
    // latches at the 50 Hz tick (≤ 20 ms, < 0.7 % of the step). Bound 4 %.
    // Checked with and without the integrator: with the model exact, it stays at rest.
    let (tau, t_d): (f64, f64) = (3.0, 0.3);
    let root = math::sqrt(tau * tau - 4.0 * tau * t_d);
    let (a, b) = ((tau - root) / (2.0 * tau * t_d), (tau + root) / (2.0 * tau * t_d));
    for sets in [vec!["ap.airspeed_integral_time_s=None"], vec![]] {
        let out = airspeed_step(&sets);
        for &(t, v) in out.iter().filter(|(t, _)| *t > 1.0 && *t < 20.0) {
            let s = t - 1.02;
            let want = 25.0 + (1.0 - (b * math::exp(-a * s) - a * math::exp(-b * s)) / (b - a));
            assert!((v - want).abs() < 0.04, "{sets:?} t = {t}: V = {v}, want {want}");
        }
        // At 200 s: without the integrator the model's 10 kg, 12 g heavier than the
        // aircraft by then (Δm/m = 1.2e-3), overestimates the induced drag (1.6 N) by
        // 2 Δm/m: ΔD = 3.8e-3 N, a steady error τ ΔD / m = 1.2e-3 m/s. Bound 2.5e-3.
        let end = out.last().unwrap().1;
        assert!((end - 26.0).abs() < 2.5e-3, "{sets:?}: V(200 s) = {end}");
    }
}

#[test]
fn the_airspeed_integrator_removes_a_model_error() {
    // The autopilot believes the aircraft weighs 12 kg (it weighs 10): it asks for
    // too much thrust. Its steady airspeed error without the integrator: level,
    // (m_model/m)(V_c − V)/τ = −ΔD/m with ΔD the drag it overestimates, so
    // V − V_c = τ ΔD / m_model. ΔD at 26 m/s, 100 m: k q S (C_L,model² − C_L²) with
    // C_L = n_z m g / (q S).
    let model = "ap.model=(mass_kg: 12.0, wing_area_m2: 0.58, cd0: 0.035, k_induced: 0.04, thrust_max_n: 40.0)";
    let without = airspeed_step(&[model, "ap.airspeed_integral_time_s=None"]);
    let with = airspeed_step(&[model]);
    let qs = 0.5 * shipland_aircraft::aero::isa_density(100.0) * 26.0 * 26.0 * 0.58;
    let (cl, cl_model) = (10.0 * G / qs, 12.0 * G / qs);
    let d_drag = 0.04 * qs * (cl_model * cl_model - cl * cl);
    let predicted = 3.0 * d_drag / 12.0;
    let err_without = without.last().unwrap().1 - 26.0;
    // The prediction's own error: fuel burnt (< 0.1 %) and ρ at the height reached
    // (the climb tendency is held by the altitude loop to cm): 2 %.
    assert!(
        (err_without - predicted).abs() < 0.02 * predicted,
        "error {err_without}, predicted {predicted}"
    );
    // With the integrator (τ_I = 30 s): gone by 200 s (the slow pole, ≈ 1/33 s,
    // leaves e^(−6) ≈ 2.5e-3 of it).
    let err_with = with.last().unwrap().1 - 26.0;
    assert!(
        err_with.abs() < 5e-3 * predicted.max(0.1),
        "error with the integrator {err_with}"
    );
}

#[test]
fn a_climb_rate_command_is_followed_with_omega_and_zeta() {
    // From t = 1 s climb at c = 1 m/s. The altitude error obeys ë + 2ζω ė + ω² e = 0
    // with e(0) = 0, ė(0) = c, so the climb rate is
    // ḣ = c [1 − e^(−ζωt)(cos ω_d t − (ζω/ω_d) sin ω_d t)], ω_d = ω √(1 − ζ²).
    // Deviations: the 20 ms latch of the command and the 50 Hz staircase of n_z
    // (≤ 30 ms at the start slope 2ζω c = 1.12 c/s: 0.034 c), the n_z rate limit
    // (the 0.114 step in n_z takes 38 ms: 0.02 c more) and the airspeed change
    // in the climb (its n_z feed-forward uses the measured V): bound 0.06 c.
    let c = 1.0;
    let mut run = closed_loop(&[
        "station.climb_rate=[(0.0, 1.0)]",
        "station.airspeed=[(0.0, 25.0)]",
        "station.start_s=1.0",
        "station.stop_s=1000.0",
    ]);
    let (w, z) = (0.7_f64, 0.8_f64);
    let (s, wd) = (z * w, w * math::sqrt(1.0 - z * z));
    let mut worst: f64 = 0.0;
    while run.t() < 20.0 {
        run.step();
        let t = run.t() - 1.02;
        if t <= 0.0 {
            continue;
        }
        let climb = run.vec3("uav.velocity")[2];
        let want = c * (1.0 - math::exp(-s * t) * (math::cos(wd * t) - s / wd * math::sin(wd * t)));
        worst = worst.max((climb - want).abs());
    }
    assert!(worst < 0.06 * c, "worst climb-rate error {worst} m/s");
    assert!(
        (run.vec3("uav.velocity")[2] - c).abs() < 0.01,
        "final climb {}",
        run.vec3("uav.velocity")[2]
    );
}

#[test]
fn on_lost_link_it_levels_the_wings_holds_the_altitude_and_the_last_airspeed() {
    // Commands (turn left 0.05 rad/s, climb 1 m/s, 22 m/s) until t = 5 s, then
    // silence: lost link at 5 + 2 = 7 s exactly.
    let mut run = closed_loop(&[
        "station.turn_rate=[(0.0, 0.05)]",
        "station.climb_rate=[(0.0, 1.0)]",
        "station.airspeed=[(0.0, 22.0)]",
        "station.start_s=0.0",
        "station.stop_s=5.0",
    ]);
    let mut lost_at = None;
    let mut h_lost = 0.0;
    while run.t() < 40.0 {
        run.step();
        if run.bool("ap.lost_link") && lost_at.is_none() {
            lost_at = Some(run.t());
            h_lost = run.vec3("uav.position")[2];
        }
        if lost_at.is_some() {
            assert!(run.bool("ap.lost_link"), "it stays lost");
        }
    }
    let lost_at = lost_at.unwrap();
    assert!((lost_at - 7.0).abs() < 1e-9, "lost at {lost_at}");
    // 33 s later: φ = atan(−r V/g) with r decayed by e^(−33/0.7) (nothing left);
    // the altitude error, started at ė = −1 m/s, decays with ζω = 0.56/s: e^(−18);
    // the airspeed, with τ_V = 3 s, as e^(−11) of its ≈ 3 m/s change, but for the
    // fuel burnt that the model does not know (≈ 1e-3 m/s, see the airspeed test)
    // and what the integrator took up in the transient (its slow pole, ≈ 1/27 s,
    // leaves e^(−1.2) of it): bound 1 cm/s.
    assert!(run.f64("uav.phi").abs() < 1e-9, "φ = {}", run.f64("uav.phi"));
    let dz = run.vec3("uav.position")[2] - h_lost;
    assert!(dz.abs() < 1e-3, "altitude {dz} m from the one held");
    assert!(
        (run.f64("uav.airspeed") - 22.0).abs() < 0.01,
        "airspeed {}",
        run.f64("uav.airspeed")
    );
}

#[test]
fn the_closed_loop_is_deterministic_and_resumes_from_a_checkpoint() {
    // A turn, climb and speed change with lost link at 7 s: two runs end in the same
    // state hash, and a run restored from a checkpoint at 4 s ends there too.
    let sets = [
        "station.turn_rate=[(0.0, -0.08)]",
        "station.climb_rate=[(0.0, 1.5)]",
        "station.airspeed=[(0.0, 23.0)]",
        "station.start_s=0.5",
        "station.stop_s=5.0",
    ];
    let mut a = closed_loop(&sets);
    a.run_to(4.0);
    let checkpoint = a.sim.save_state().unwrap();
    a.run_to(10.0);
    let mut b = closed_loop(&sets);
    b.run_to(10.0);
    assert_eq!(a.sim.state_hash().unwrap(), b.sim.state_hash().unwrap());
    let mut c = closed_loop(&sets);
    c.sim.load_state(&checkpoint).unwrap();
    c.run_to(10.0);
    assert_eq!(a.sim.state_hash().unwrap(), c.sim.state_hash().unwrap());
}

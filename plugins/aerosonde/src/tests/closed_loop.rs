//! Closed loop: the autopilot flying the airframe, commanded by a test ground
//! station at 20 Hz. Trim hold, step responses of the three commands with their
//! settling times, the α protection, the engine cut, the lost link; the limits of
//! the autopilot's outputs under any feedback.

use super::*;
use crate::forces;
use shipland_framework::harness::Harness;
use shipland_framework::math;
use shipland_framework::rng::RngStream;

/// A station sending `commands` (RON fields) from t = 1 s on, the link alive.
fn station(commands: &str) -> String {
    format!("({commands}, start_s: 1.0, stop_s: 1000.0)")
}

/// Runs to `t_end`, collecting `f(run)` at every step after `t_from`.
fn collect(run: &mut Run, t_from: f64, t_end: f64, mut f: impl FnMut(&Run) -> f64) -> Vec<(f64, f64)> {
    let mut out = vec![];
    while run.t() < t_end - 1e-9 {
        run.step();
        if run.t() >= t_from - 1e-9 {
            out.push((run.t(), f(run)));
        }
    }
    out
}

/// The turn rate μ̇ of the last 0.1 s, from the yaw.
fn turn_rates(run: &mut Run, t_end: f64) -> Vec<(f64, f64)> {
    let mut yaw = vec![];
    let raw = collect(run, 0.0, t_end, |r| r.vec3("airframe.euler")[2]);
    for w in raw.windows(11) {
        yaw.push((w[10].0, math::wrap_pi(w[10].1 - w[0].1) / (w[10].0 - w[0].0)));
    }
    yaw
}

#[test]
fn before_any_command_it_holds_its_trim_for_60_s() {
    // The autopilot engages without a bump on the trimmed airframe: its integrators
    // start where the surfaces are, and nothing moves but by rounding.
    let mut run = closed_loop("()", "()", "(start_s: 1000.0, stop_s: 1000.0)");
    let h = collect(&mut run, 0.0, 60.0, |r| r.vec3("airframe.position")[2] - 100.0);
    let dh = h.iter().map(|x| x.1.abs()).fold(0.0, f64::max);
    assert!(dh < 1e-3, "altitude moved by up to {dh} m");
    assert!((run.f64("airframe.airspeed") - 25.0).abs() < 1e-4);
    assert!(run.vec3("airframe.euler")[0].abs() < 1e-6);
    assert!(!run.bool("autopilot.lost_link"));
}

#[test]
fn a_turn_rate_step_settles_in_under_3_s_without_overshoot() {
    // 0.15 rad/s (a 21° bank at 25 m/s) from t = 1 s, either way. Measured: the turn
    // rate within 5 % after 1.9 s, overshoot 0 %, the altitude within 0.12 m.
    for r_c in [0.15, -0.15] {
        let mut run = closed_loop(
            "()",
            "()",
            &station(&format!("turn_rate: [(0.0, {r_c})], airspeed: [(0.0, 25.0)]")),
        );
        let rates = turn_rates(&mut run, 20.0);
        let after: Vec<(f64, f64)> = rates.iter().filter(|x| x.0 > 1.0).copied().collect();
        let t_s = settling_time(&after, 1.0, r_c, 0.05 * r_c.abs());
        let os = overshoot(&after, 0.0, r_c);
        assert!(t_s < 3.0, "{r_c}: settles in {t_s} s");
        assert!(os < 0.05, "{r_c}: overshoot {os}");
        let last = after.last().unwrap().1;
        assert!(((last - r_c) / r_c).abs() < 0.01, "{r_c}: {last} at 20 s");
        // A left turn (μ̇ > 0) banks left wing down.
        assert_eq!(run.vec3("airframe.euler")[0] < 0.0, r_c > 0.0);
        assert!((run.vec3("airframe.position")[2] - 100.0).abs() < 0.3);
    }
}

#[test]
fn a_climb_rate_step_settles_in_under_5_s_holding_the_airspeed() {
    // ±2 m/s from t = 1 s at 25 m/s. Measured: within 5 % after 3.6 s, overshoot
    // 0.4 %, the airspeed within 0.11 m/s.
    for c in [2.0, -2.0] {
        let mut run = closed_loop(
            "()",
            "()",
            &station(&format!("climb_rate: [(0.0, {c})], airspeed: [(0.0, 25.0)]")),
        );
        let mut dv: f64 = 0.0;
        let climb = collect(&mut run, 1.0, 30.0, |r| {
            dv = dv.max((r.f64("airframe.airspeed") - 25.0).abs());
            r.vec3("airframe.velocity")[2]
        });
        let t_s = settling_time(&climb, 1.0, c, 0.05 * c.abs());
        let os = overshoot(&climb, 0.0, c);
        assert!(t_s < 5.0, "{c}: settles in {t_s} s");
        assert!(os < 0.05, "{c}: overshoot {os}");
        assert!(dv < 0.3, "{c}: airspeed moved by {dv}");
        // Climbing at c for 29 s less the reference's 1 s lag: h ≈ 100 + c (29 − 1).
        let h = run.vec3("airframe.position")[2];
        assert!((h - (100.0 + c * 28.0)).abs() < 0.5, "{c}: h = {h}");
    }
}

#[test]
fn an_airspeed_step_settles_in_under_6_s_holding_the_altitude() {
    // 25 → 22 and 25 → 28 m/s from t = 1 s. Measured (22): within 2 % after 4.3 s,
    // overshoot 0.5 %, the altitude within 0.6 m.
    for v_c in [22.0, 28.0] {
        let mut run = closed_loop("()", "()", &station(&format!("airspeed: [(0.0, {v_c})]")));
        let mut dh: f64 = 0.0;
        let v = collect(&mut run, 1.0, 30.0, |r| {
            dh = dh.max((r.vec3("airframe.position")[2] - 100.0).abs());
            r.f64("airframe.airspeed")
        });
        let t_s = settling_time(&v, 1.0, v_c, 0.02 * (v_c - 25.0).abs());
        let os = overshoot(&v, 25.0, v_c);
        assert!(t_s < 6.0, "{v_c}: settles in {t_s} s");
        assert!(os < 0.05, "{v_c}: overshoot {os}");
        assert!(dh < 1.0, "{v_c}: altitude moved by {dh}");
    }
}

#[test]
fn commanded_into_the_stall_the_alpha_protection_holds_12_degrees() {
    // 17 m/s asked (below the 17.5 m/s stall), the speed floor lowered to let it
    // through: the pitch command is clamped so that α stays at α_prot = 12°; the
    // aircraft trades height instead, wings level, and never passes the 15° limit.
    let mut run = closed_loop("()", "(airspeed_min_mps: 15.0)", &station("airspeed: [(0.0, 17.0)]"));
    let alpha = collect(&mut run, 0.0, 40.0, |r| {
        assert!(!r.bool("airframe.stalled"), "stalled at {}", r.t());
        assert!(r.vec3("airframe.euler")[0].abs() < 1e-3);
        r.f64("airframe.alpha")
    });
    let peak = alpha.iter().map(|x| x.1).fold(f64::MIN, f64::max);
    assert!(peak < 12.5_f64.to_radians(), "α peaked at {}°", peak.to_degrees());
    let last = alpha.last().unwrap().1;
    assert!(
        (last - 12.0_f64.to_radians()).abs() < 0.2_f64.to_radians(),
        "α {}°",
        last.to_degrees()
    );
    assert!(run.vec3("airframe.velocity")[2] < -1.0, "descending");
}

#[test]
fn after_an_engine_cut_the_throttle_is_0_for_good_and_the_aircraft_glides_under_control() {
    // From 1 000 m, so that the glide has room to settle.
    let mut run = closed_loop(
        "(position_m: (0.0, 0.0, 1000.0))",
        "()",
        &station("airspeed: [(0.0, 24.0)]"),
    );
    run.run_to(5.0);
    let at_cut = run.f64("airframe.throttle");
    run.set("cut", Value::Bool(true));
    run.step();
    run.set("cut", Value::Bool(false)); // a cut does not come undone
    let mut alpha_peak: f64 = 0.0;
    while run.t() < 120.0 {
        run.step();
        assert_eq!(run.f64("autopilot.delta_t"), 0.0, "throttle command at {}", run.t());
        assert!(!run.bool("airframe.stalled"));
        assert!(run.vec3("airframe.euler")[0].abs() < 1e-3);
        alpha_peak = alpha_peak.max(run.f64("airframe.alpha"));
    }
    // The engine ran down with its lag (0.3 s) from where it was.
    let t = run.f64("airframe.throttle");
    assert!(t < at_cut * math::exp(-14.0 / 0.3) + 1e-12, "{t}");
    // Asked to hold its height without power, it slows until the α protection holds
    // α at 12°, and glides: once the phugoid has died out, at the glide angle of the
    // polar plus the stopped propeller's blades, tan(−γ) = D/L = (C_D S + C_D,blade
    // A_blades) / (C_L S), C_L and C_D at that α and elevator: 5.45°, L/D 10.5 (the
    // book's formula at δt = 0, a solid disc, would give ≈ 22°).
    // α passes α_prot by 0.24° as the speed falls (by ≈ 1° when the stopped
    // propeller was the book's solid disc).
    assert!(alpha_peak < 12.5_f64.to_radians(), "α {}°", alpha_peak.to_degrees());
    let p = shipped_airframe();
    let (a, alpha, delta_e) = (&p.aero, run.f64("airframe.alpha"), run.vec3("airframe.surfaces")[0]);
    assert!(
        (alpha - 12.0_f64.to_radians()).abs() < 0.05_f64.to_radians(),
        "α {}°",
        alpha.to_degrees()
    );
    let cl = forces::lift_coefficient(a, alpha) + a.cl_delta_e * delta_e;
    let cd = forces::drag_coefficient(&p, alpha)
        + a.cd_delta_e * delta_e
        + p.propeller.cd_blade_stopped * p.propeller.blade_area_m2 / p.wing_area_m2;
    let want = -math::atan(cd / cl);
    let gamma = run.f64("airframe.gamma");
    assert!(
        (gamma - want).abs() < 0.05_f64.to_radians(),
        "γ {}°, the polar and the blades give {}°",
        gamma.to_degrees(),
        want.to_degrees()
    );
}

#[test]
fn without_commands_for_the_timeout_it_holds_wings_level_the_altitude_and_the_last_airspeed() {
    // A turning climb at 23 m/s commanded from t = 1 s to 8 s (cmd_seq counting at
    // 20 Hz), then silence: the link is declared lost 2 s after the last new
    // cmd_seq (latched at t = 8 s), at t = 10 s exactly.
    let mut run = closed_loop(
        "()",
        "()",
        "(turn_rate: [(0.0, 0.1)], climb_rate: [(0.0, 1.5)], airspeed: [(0.0, 23.0)], start_s: 1.0, stop_s: 8.0)",
    );
    let mut lost_at = None;
    let mut h_lost = 0.0;
    while run.t() < 40.0 {
        run.step();
        let lost = run.bool("autopilot.lost_link");
        if lost && lost_at.is_none() {
            lost_at = Some(run.t());
            h_lost = run.vec3("airframe.position")[2];
        }
        if lost_at.is_some() {
            assert!(lost, "lost_link fell at {}", run.t());
        }
    }
    let t_lost = lost_at.expect("the link was never lost");
    assert!((t_lost - 10.0).abs() < 1e-6, "lost at {t_lost}");
    // 30 s later: wings level, at the altitude of the loss (the climb-rate reference
    // fades out with τ_c 1 s: ≈ 1.5 m of overshoot, flown back), at 23 m/s.
    assert!(run.vec3("airframe.euler")[0].abs() < 0.5_f64.to_radians());
    assert!(
        (run.vec3("airframe.position")[2] - h_lost).abs() < 0.2,
        "h {}",
        run.vec3("airframe.position")[2]
    );
    assert!((run.f64("airframe.airspeed") - 23.0).abs() < 0.05);
    let rates = turn_rates(&mut run, 41.0);
    assert!(rates.last().unwrap().1.abs() < 1e-3);
}

#[test]
fn a_new_command_after_a_lost_link_is_followed_again() {
    let mut h = Harness::new(&registry(), "aerosonde_autopilot", "()", 100.0).unwrap();
    feed(&mut h, 25.0);
    h.set_input("cmd_seq", Value::I64(7)).unwrap();
    h.set_input("airspeed_cmd", Value::F64(24.0)).unwrap();
    let lost = |h: &Harness| h.output("lost_link").unwrap() == &Value::Bool(true);
    for _ in 0..=200 {
        h.step().unwrap();
    }
    h.output_only().unwrap();
    assert!(lost(&h), "2 s without a new command");
    h.set_input("cmd_seq", Value::I64(8)).unwrap();
    h.step().unwrap();
    h.output_only().unwrap();
    assert!(!lost(&h));
}

/// Trimmed-flight feedback at airspeed `v`.
fn feed(h: &mut Harness, v: f64) {
    h.set_input("airspeed", Value::F64(v)).unwrap();
    h.set_input("euler", Value::Vec3([0.0, 0.09, 0.0])).unwrap();
    h.set_input("alpha", Value::F64(0.09)).unwrap();
    h.set_input("position", Value::Vec3([0.0, 0.0, 100.0])).unwrap();
    h.set_input("surfaces", Value::Vec3([-0.11, 0.0, 0.0])).unwrap();
    h.set_input("throttle", Value::F64(0.33)).unwrap();
}

#[test]
fn its_commands_stay_within_the_surface_and_throttle_limits_whatever_it_is_fed() {
    // Random, often absurd commands and feedback changing every tick: the surface
    // commands stay within ±25°, the throttle within [0, 1], the bank command within
    // ±30° and moves by at most 60°/s.
    let mut h = Harness::new(&registry(), "aerosonde_autopilot", "()", 100.0).unwrap();
    let mut r = RngStream::new(5, "aerosonde_autopilot", "limits");
    let mut phi_before: Option<f64> = None;
    for k in 0..5000 {
        let huge = if k % 7 == 0 { 1e6 } else { 1.0 };
        h.set_input("cmd_seq", Value::I64(k / 3)).unwrap();
        h.set_input("turn_rate_cmd", Value::F64(huge * r.uniform_range(-5.0, 5.0)))
            .unwrap();
        h.set_input("climb_rate_cmd", Value::F64(huge * r.uniform_range(-50.0, 50.0)))
            .unwrap();
        h.set_input("airspeed_cmd", Value::F64(huge * r.uniform_range(0.0, 60.0)))
            .unwrap();
        let u = |r: &mut RngStream, a: f64| r.uniform_range(-a, a);
        h.set_input("airspeed", Value::F64(r.uniform_range(0.0, 50.0))).unwrap();
        h.set_input("euler", Value::Vec3([u(&mut r, 3.0), u(&mut r, 1.5), u(&mut r, 3.0)]))
            .unwrap();
        h.set_input(
            "body_rates",
            Value::Vec3([u(&mut r, 5.0), u(&mut r, 5.0), u(&mut r, 5.0)]),
        )
        .unwrap();
        h.set_input("alpha", Value::F64(u(&mut r, 1.0))).unwrap();
        h.set_input("beta", Value::F64(u(&mut r, 1.0))).unwrap();
        h.set_input(
            "velocity",
            Value::Vec3([u(&mut r, 30.0), u(&mut r, 30.0), u(&mut r, 30.0)]),
        )
        .unwrap();
        h.set_input("position", Value::Vec3([0.0, 0.0, r.uniform_range(-100.0, 1000.0)]))
            .unwrap();
        h.set_input(
            "surfaces",
            Value::Vec3([u(&mut r, 0.5), u(&mut r, 0.5), u(&mut r, 0.5)]),
        )
        .unwrap();
        h.set_input("throttle", Value::F64(r.uniform_range(0.0, 1.0))).unwrap();
        h.step().unwrap();
        let lim = 25.0_f64.to_radians() * (1.0 + 1e-12);
        for port in ["delta_e", "delta_a", "delta_r"] {
            let d = h.f64(port).unwrap();
            assert!(d.abs() <= lim, "tick {k}: {port} {d}");
        }
        assert!((0.0..=1.0).contains(&h.f64("delta_t").unwrap()), "tick {k}");
        let phi = h.f64("phi_cmd").unwrap();
        assert!(
            phi.abs() <= 30.0_f64.to_radians() * (1.0 + 1e-12),
            "tick {k}: φ_c {phi}"
        );
        if let Some(b) = phi_before {
            assert!(
                (phi - b).abs() <= 60.0_f64.to_radians() * 0.01 * (1.0 + 1e-9),
                "tick {k}"
            );
        }
        phi_before = Some(phi);
    }
}

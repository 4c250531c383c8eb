//! The airframe against physics: the trim holds, a coordinated turn turns at
//! g tan φ / V, the stall comes where the α limit puts it, the servos and the engine
//! keep their lags and limits, a gust acts through the air-relative velocity, the
//! stopped propeller drags with its blades after the cut.

use super::*;
use crate::forces::G;
use crate::trim;
use shipland_framework::harness::Harness;
use shipland_framework::math;

fn airframe(params: &str) -> Harness {
    Harness::new(&registry(), "aerosonde_airframe", params, 100.0).unwrap()
}

fn run(h: &mut Harness, n: usize) {
    for _ in 0..n {
        h.step().unwrap();
    }
    h.output_only().unwrap();
}

#[test]
fn trimmed_at_25_mps_it_flies_level_for_30_s() {
    // The trim of `build` is exact to the bisection's last bit: over 30 s the only
    // drift is RK4's and rounding's. Bounds: 1 cm, 1 mm/s, 1e-6 rad.
    let mut h = airframe("(airspeed_mps: 25.0, mu_deg: 30.0)");
    h.output_only().unwrap();
    let p0 = h.vec3("position").unwrap();
    let (mut dh, mut dv, mut dphi): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for _ in 0..3000 {
        h.step().unwrap();
        h.output_only().unwrap();
        dh = dh.max((h.vec3("position").unwrap()[2] - p0[2]).abs());
        dv = dv.max((h.f64("airspeed").unwrap() - 25.0).abs());
        dphi = dphi.max(h.vec3("euler").unwrap()[0].abs());
    }
    assert!(
        dh < 0.01 && dv < 0.001 && dphi < 1e-6,
        "Δh {dh} m, ΔV {dv} m/s, φ {dphi} rad"
    );
    // 30 s at 25 m/s toward μ = 30°: 750 m along (cos 30°, sin 30°) in {U}.
    let p = h.vec3("position").unwrap();
    let (dx, dy) = (p[0] - p0[0], p[1] - p0[1]);
    assert!((math::hypot(dx, dy) - 750.0).abs() < 0.05, "{dx} {dy}");
    assert!((math::atan2(dy, dx).to_degrees() - 30.0).abs() < 1e-4);
    let e = h.vec3("euler").unwrap();
    assert!((e[2].to_degrees() - 30.0).abs() < 1e-4, "yaw {}", e[2].to_degrees());
    assert!(!matches!(
        h.output("stalled").unwrap(),
        shipland_framework::value::Value::Bool(true)
    ));
}

#[test]
fn in_a_steady_wind_the_ground_track_is_the_air_track_plus_the_wind() {
    // A horizontal wind present from t = 0 changes neither the loads nor the density:
    // the air-relative motion is the same and the ground track moves by W t.
    let wind = [3.0, -4.0, 0.0];
    let mut still = airframe("()");
    let mut windy = airframe("()");
    windy.set_input("wind", Value::Vec3(wind)).unwrap();
    run(&mut still, 2000);
    run(&mut windy, 2000);
    for port in ["airspeed", "alpha", "beta", "gamma"] {
        let (a, b) = (still.f64(port).unwrap(), windy.f64(port).unwrap());
        assert!((a - b).abs() < 1e-9, "{port}: {a} vs {b}");
    }
    let (ps, pw) = (still.vec3("position").unwrap(), windy.vec3("position").unwrap());
    for i in 0..3 {
        assert!((pw[i] - ps[i] - wind[i] * 20.0).abs() < 1e-6, "axis {i}");
    }
}

#[test]
fn a_gust_changes_the_airspeed_at_once_and_the_ground_speed_gradually() {
    let mut h = airframe("()");
    run(&mut h, 100);
    let ground_before = h.vec3("velocity").unwrap();
    // A 5 m/s headwind (the air moves West, the aircraft flies East) from t = 1 s.
    h.set_input("wind", Value::Vec3([-5.0, 0.0, 0.0])).unwrap();
    run(&mut h, 1);
    let v = h.f64("airspeed").unwrap();
    assert!((v - 30.0).abs() < 0.05, "airspeed {v}: the gust's 5 m/s at once");
    let dv = h.vec3("velocity").unwrap()[0] - ground_before[0];
    assert!(dv.abs() < 0.05, "the ground speed moved by {dv} in one step");
    // Then the loads of the faster relative wind slow it: the book's propeller loses
    // ½ ρ S_prop (30² − 25²) = 34 N of thrust and the drag grows, ≈ 2.6 m/s² at
    // first; 2 s later the airspeed is back within 1 m/s of the trim's and the
    // ground speed has fallen by the rest of the gust.
    run(&mut h, 200);
    let later = h.vec3("velocity").unwrap()[0] - ground_before[0];
    assert!((-5.5..-3.5).contains(&later), "ground speed change {later}");
    assert!((h.f64("airspeed").unwrap() - 25.0).abs() < 1.0);
}

/// A steady turn: the bank of the lift about the flight path μ_w, the Euler roll φ,
/// the turn rate μ̇, the airspeed, γ and β, averaged over the last 10 s of 40.
struct Turn {
    mu_w: f64,
    phi: f64,
    mu_dot: f64,
    v: f64,
    gamma: f64,
    beta: f64,
}

/// The airframe with the autopilot holding a bank from a turn-rate command.
fn steady_turn(sets: &[&str], turn_rate: f64) -> Turn {
    let station = format!("(turn_rate: [(1.0, {turn_rate})], airspeed: [(0.0, 25.0)], start_s: 1.0, stop_s: 1000.0)");
    let mut run = closed_loop_with("()", "()", &station, sets);
    run.run_to(30.0);
    let mu0 = run.vec3("airframe.euler")[2];
    let mut mu = mu0;
    let mut t = Turn {
        mu_w: 0.0,
        phi: 0.0,
        mu_dot: 0.0,
        v: 0.0,
        gamma: 0.0,
        beta: 0.0,
    };
    let n = 1000.0;
    for _ in 0..1000 {
        run.step();
        let [phi, theta, yaw] = run.vec3("airframe.euler");
        let alpha = run.f64("airframe.alpha");
        mu += math::wrap_pi(yaw - mu);
        // With β = 0 the lift lies in the plane of symmetry, normal to the velocity:
        // l̂ = sin α x_b − cos α z_b, and its component along the vertical is cos μ_w
        // = sin α sin θ + cos α cos θ cos φ (level flight).
        let cos_mu_w = math::sin(alpha) * math::sin(theta) + math::cos(alpha) * math::cos(theta) * math::cos(phi);
        t.mu_w += phi.signum() * math::acos(cos_mu_w.min(1.0)) / n;
        t.phi += phi / n;
        t.v += run.f64("airframe.airspeed") / n;
        t.gamma += run.f64("airframe.gamma") / n;
        t.beta += run.f64("airframe.beta") / n;
    }
    t.mu_dot = (mu - mu0) / 10.0;
    t
}

#[test]
fn a_coordinated_turn_turns_at_g_tan_phi_over_v_the_right_way() {
    // Coordinated: no side force. app. E gives the rudder a side force (C_Yδr), so
    // the rudder that holds β = 0 in a turn also pushes sideways; with C_Yδr = 0 the
    // autopilot's sideslip hold (β → 0) leaves the banked lift (with the thrust's
    // share normal to the path) as the only lateral force: m V μ̇ = −(L + T sin α)
    // sin μ_w, (L + T sin α) cos μ_w = m g, so μ̇ = −g tan μ_w / V, μ_w the bank of the
    // lift about the flight path. The autopilot only holds the bank: the check is
    // between the airframe's measured attitude, speed and turn rate. Over the last
    // 10 s of a steady turn |γ| and |β| are below 1e-6 rad (measured 2e-8): the
    // relation holds to 1e-4 (measured: to 1e-6 at 14° and 27°).
    for turn_rate in [0.1, -0.2] {
        let t = steady_turn(&["airframe.aero.cy_delta_r=0.0"], turn_rate);
        let want = -G * math::tan(t.mu_w) / t.v;
        assert!(
            ((t.mu_dot - want) / want).abs() < 1e-4,
            "bank {:.2}°: μ̇ = {}, −g tan μ_w / V = {want}",
            t.mu_w.to_degrees(),
            t.mu_dot
        );
        // A left turn (μ̇ > 0) banks left wing down (φ < 0): CONVENTIONS' signs.
        assert_eq!(t.phi < 0.0, turn_rate > 0.0);
        assert!(
            t.gamma.abs() < 1e-6 && t.beta.abs() < 1e-6,
            "γ {}, β {}",
            t.gamma,
            t.beta
        );
        // The Euler roll φ is the bank about the body axis, which is pitched up by
        // θ = α: tan μ_w is 0.4–0.6 % below tan φ at α ≈ 5.8° (cos μ_w = sin²α + cos²α
        // cos φ); g tan φ / V with the Euler roll is off by that much.
        let ratio = math::tan(t.mu_w) / math::tan(t.phi);
        assert!((0.99..0.998).contains(&ratio), "tan μ_w / tan φ = {ratio}");
    }
    // With app. E's C_Yδr the rudder's side force adds 2–3 % to the turn rate at a
    // given bank (measured 2.7 % at 20°).
    let t = steady_turn(&[], 0.15);
    let excess = t.mu_dot / (-G * math::tan(t.mu_w) / t.v) - 1.0;
    assert!((0.015..0.035).contains(&excess), "excess {excess}");
}

#[test]
fn the_stall_comes_at_the_speed_the_alpha_limit_implies() {
    // Slowing down in level flight at 0.1 m/s² (a staircase of airspeed commands,
    // smoothed by the autopilot), with its α protection and speed floor off: α
    // passes alpha_max_deg (and `stalled` rises) where the level-flight trim at
    // α_max puts it, V_s = 17.52 m/s at 100 m. The deceleration tilts the path by
    // under 0.1° and pitches at q ≈ 0.01 rad/s: 0.5 % covers them (measured 17.55
    // m/s, +0.13 %).
    let steps: Vec<String> = (0..=110)
        .map(|k| format!("({}.0, {})", k, 25.0 - 0.1 * k as f64))
        .collect();
    let station = format!("(airspeed: [{}], start_s: 0.5, stop_s: 1000.0)", steps.join(", "));
    let mut run = closed_loop("()", "(alpha_protect_deg: 40.0, airspeed_min_mps: 5.0)", &station);
    let v_s = trim::stall_speed(&shipped_airframe(), 100.0).unwrap();
    let mut crossing = None;
    while run.t() < 110.0 && crossing.is_none() {
        run.step();
        let alpha = run.f64("airframe.alpha");
        if alpha > 15.0_f64.to_radians() {
            assert!(run.bool("airframe.stalled"), "α {alpha} past the limit, not flagged");
            crossing = Some((run.f64("airframe.airspeed"), run.vec3("airframe.position")[2]));
        } else {
            assert!(!run.bool("airframe.stalled"));
        }
    }
    let (v, h) = crossing.expect("never reached the α limit");
    let want = trim::stall_speed(&shipped_airframe(), h).unwrap();
    assert!(
        ((v - want) / want).abs() < 0.005,
        "stalled at {v} m/s, V_s = {want} (at 100 m {v_s})"
    );
    // 1.3 V_s, the vehicle's own approach speed: 22.8 m/s.
    assert!((1.3 * v_s - 22.78).abs() < 0.01);
}

#[test]
fn the_surfaces_follow_their_commands_through_the_lag_within_the_rate_and_the_limit() {
    let mut h = airframe("()");
    h.output_only().unwrap();
    let e0 = h.vec3("surfaces").unwrap()[0];
    // A 1° elevator step is within the rate limit: the exact first-order lag, 1 −
    // e^(−t/τ), τ = 0.05 s, to rounding.
    h.set_input("delta_e", Value::F64(e0 + 1.0_f64.to_radians())).unwrap();
    for n in 1..=10 {
        run(&mut h, 1);
        let got = (h.vec3("surfaces").unwrap()[0] - e0) / 1.0_f64.to_radians();
        let want = 1.0 - math::exp(-(n as f64) * 0.01 / 0.05);
        assert!((got - want).abs() < 1e-12, "step {n}: {got} vs {want}");
    }
    // A 60° aileron command: clamped to 25°, the first steps rate-limited at 200°/s.
    let mut h = airframe("()");
    h.set_input("delta_a", Value::F64(60.0_f64.to_radians())).unwrap();
    let mut before = 0.0;
    for n in 1..=40 {
        run(&mut h, 1);
        let a = h.vec3("surfaces").unwrap()[1];
        let step = a - before;
        assert!(step <= 2.0_f64.to_radians() * (1.0 + 1e-12), "step {n}: {step}");
        assert!(a <= 25.0_f64.to_radians() * (1.0 + 1e-12), "step {n}: {a}");
        if n <= 5 {
            assert!((step - 2.0_f64.to_radians()).abs() < 1e-12, "step {n}: rate-limited");
        }
        before = a;
    }
    assert!((before - 25.0_f64.to_radians()).abs() < 1e-3, "{}", before.to_degrees());
}

#[test]
fn the_engine_lags_the_throttle_and_a_cut_stops_it_for_good() {
    let mut h = airframe("()");
    h.output_only().unwrap();
    let t0 = h.f64("throttle").unwrap();
    h.set_input("delta_t", Value::F64(1.7)).unwrap(); // clamped to 1
    run(&mut h, 30);
    let got = (h.f64("throttle").unwrap() - t0) / (1.0 - t0);
    assert!(
        (got - (1.0 - math::exp(-1.0))).abs() < 1e-12,
        "{got}: 63.2 % at t = τ = 0.3 s"
    );
    h.set_input("cut", Value::Bool(true)).unwrap();
    run(&mut h, 1);
    let at_cut = h.f64("throttle").unwrap();
    h.set_input("cut", Value::Bool(false)).unwrap();
    run(&mut h, 30);
    // From the cut on the engine runs down to 0, whatever is commanded.
    let want = at_cut * math::exp(-30.0 * 0.01 / 0.3);
    assert!((h.f64("throttle").unwrap() - want).abs() < 1e-12);
}

#[test]
fn after_the_cut_the_propeller_drags_with_its_blades_and_before_it_pulls_as_the_book_s() {
    // From the same trim (level, 25 m/s, 100 m), one step with the engine running and
    // one with the cut: the cut acts from the update that sees it, the throttle still
    // at its trim. Only the propeller's force differs, so the airspeeds after 0.01 s
    // differ by dt/m times the difference of its components along the air velocity:
    // running, the book's thrust F_p(δt_trim, Va) along body x (× cos α); cut, the
    // blades' drag −½ ρ Va² C_D,blade A_blades straight against the air.
    let p = shipped_airframe();
    let (va, h_m, dt) = (25.0, 100.0, 0.01);
    let t = trim::straight(&p, va, h_m, 0.0).unwrap();
    let rho = crate::forces::isa_density(h_m);
    let airspeed_after_a_step = |cut: bool| {
        let mut h = airframe("()");
        h.set_input("cut", Value::Bool(cut)).unwrap();
        run(&mut h, 1);
        h.f64("airspeed").unwrap()
    };
    let (running, cut) = (airspeed_after_a_step(false), airspeed_after_a_step(true));
    // Running at trim the airspeed holds (the trim is exact): the book's thrust is
    // what balances the drag, the test below's reference.
    assert!((running - va).abs() < 1e-9, "running: {running} m/s");
    let pr = &p.propeller;
    let slipstream = pr.k_motor_mps * t.delta_t;
    let thrust = 0.5 * rho * pr.area_m2 * pr.c_prop * (slipstream * slipstream - va * va);
    let blades = 0.5 * rho * va * va * pr.cd_blade_stopped * pr.blade_area_m2;
    let want = (-blades - thrust * math::cos(t.alpha)) * dt / p.mass_kg;
    let got = cut - running;
    assert!(
        (got - want).abs() < 0.01 * want.abs(),
        "ΔVa {got} m/s over one step, want {want} (blades {blades} N, thrust {thrust} N)"
    );
    // Not the book's formula at δt = 0 (a solid disc, ½ ρ S_prop Va²): that would
    // have slowed it ≈ 5 times more.
    let disc = (-0.5 * rho * pr.area_m2 * va * va - thrust * math::cos(t.alpha)) * dt / p.mass_kg;
    assert!((got - disc).abs() > 0.5 * disc.abs(), "{got} m/s is the disc's {disc}");
}

#[test]
fn a_positive_aileron_rolls_right_and_a_right_bank_turns_clockwise() {
    // Open loop: a small positive aileron held for 1 s rolls right wing down (φ > 0)
    // and the heading μ then falls (clockwise seen from above).
    let mut h = airframe("()");
    h.output_only().unwrap();
    let mu0 = h.vec3("euler").unwrap()[2];
    h.set_input("delta_a", Value::F64(2.0_f64.to_radians())).unwrap();
    run(&mut h, 100);
    h.set_input("delta_a", Value::F64(0.0)).unwrap();
    run(&mut h, 100);
    let e = h.vec3("euler").unwrap();
    assert!(e[0] > 0.1, "roll {}", e[0]);
    assert!(e[2] < mu0 - 0.01, "heading {} from {mu0}", e[2]);
}

#[test]
fn past_the_alpha_limit_it_flags_and_reports_or_stops_as_asked() {
    // Full up elevator, open loop: α passes 15° within a second.
    let pull = |h: &mut Harness| {
        h.set_input("delta_e", Value::F64(-25.0_f64.to_radians())).unwrap();
    };
    let mut h = airframe("()");
    pull(&mut h);
    let mut flagged = false;
    for _ in 0..150 {
        h.step().unwrap();
        h.output_only().unwrap();
        flagged |= h.output("stalled").unwrap() == &Value::Bool(true);
    }
    assert!(flagged);
    let reports = h.finish().clone();
    let time = reports["stall.time_s"].as_f64().unwrap();
    let peak = reports["stall.alpha_peak_deg"].as_f64().unwrap();
    assert!(time > 0.1 && peak > 15.0, "{time} s, {peak}°");
    let mut h = airframe("(stall_response: Stop)");
    pull(&mut h);
    let err = (0..150).find_map(|_| h.step().err()).expect("never stopped");
    assert!(
        err.starts_with("angle of attack reached 15.") && err.ends_with("(beyond alpha_max_deg 15°): the wing has stalled and the model is not valid beyond; fly faster or pull less"),
        "{err}"
    );
}

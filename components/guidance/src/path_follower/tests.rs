//! Tests of the path follower on the bench, closing the loop through a kinematic
//! UAV that flies exactly the model the ground station has of it: a turn rate
//! that follows the command with the autopilot's τ = 0.7 s, a climb rate that
//! follows it with 0.3 s, a constant airspeed, and a steady wind. Its DGPS fixes
//! are exact, made every 0.2 s and published 0.12 s late, as the shipped
//! receivers do; its barometer is exact. So whatever error is left is the
//! guidance's own.

use crate::control::G;
use crate::geometry;
use crate::net_impact::crossing;
use crate::reference::ReferencePoint;
use nalgebra::Vector3;
use shipland_framework::harness::Harness;
use shipland_framework::math;
use shipland_framework::value::Value;

/// Net and UAV, stepped with the path follower at 20 Hz.
struct Sim {
    h: Harness,
    /// The net's centre at t = 0 and its velocity (heading East).
    net0: Vector3<f64>,
    net_v: f64,
    /// UAV: position, heading, turn rate, climb rate; airspeed; wind.
    p: Vector3<f64>,
    mu: f64,
    r: f64,
    h_dot: f64,
    airspeed: f64,
    wind: [f64; 2],
    /// Positions every 1 ms (for the fixes' instants of validity).
    history: Vec<Vector3<f64>>,
    plan: Option<ReferencePoint>,
    /// The UAV flies the commanded airspeed through the autopilot's 3 s loop and
    /// telemeters it (else it keeps its airspeed and sends none).
    telemetry: bool,
    /// Added to the fixes while the UAV is on its first approach within this
    /// distance of the net (a fault of the fixes, to be waved off).
    fix_fault: Option<(f64, Vector3<f64>)>,
    /// Added to the turn rate flown [rad/s]: what a roll error δφ of the UAV's
    /// attitude estimate makes, g tan δφ / V.
    turn_bias: f64,
}

const SUB: f64 = 0.001;

impl Sim {
    fn new(params: &str, p: [f64; 3], mu_deg: f64, net_v: f64, wind: [f64; 2]) -> Sim {
        let p = Vector3::from(p);
        Sim {
            h: Harness::new(&crate::registry(), "path_follower", params, 20.0).unwrap(),
            net0: Vector3::new(-45.0, 0.0, 9.0),
            net_v,
            p,
            mu: mu_deg.to_radians(),
            r: 0.0,
            h_dot: 0.0,
            airspeed: 20.0,
            wind,
            history: vec![p],
            plan: None,
            telemetry: false,
            fix_fault: None,
            turn_bias: 0.0,
        }
    }

    fn t(&self) -> f64 {
        self.h.time().as_secs_f64()
    }

    fn net(&self, t: f64) -> Vector3<f64> {
        self.net0 + Vector3::x() * (self.net_v * t)
    }

    /// One 50 ms step: inputs as of now, the path follower's step, then the UAV
    /// flies the commands it published for 50 ms.
    fn step(&mut self) {
        let t = self.t();
        let g = geometry::glideslope_from_heading(self.net(t), 0.0, 6f64.to_radians(), 400.0);
        let h = &mut self.h;
        h.set_input("p_t", Value::Vec3(g.p_t.into())).unwrap();
        h.set_input("p0", Value::Vec3(g.p0.into())).unwrap();
        h.set_input("tangent", Value::Vec3(g.tangent.into())).unwrap();
        h.set_input("net_velocity", Value::Vec3([self.net_v, 0.0, 0.0]))
            .unwrap();
        h.set_input("glideslope_valid", Value::Bool(true)).unwrap();
        h.set_input("v_c", Value::F64(20.0)).unwrap();
        let t_m = ((t - 0.12 + 1e-9) / 0.2).floor() * 0.2;
        if t_m >= 0.0 {
            let mut fix = self.history[(t_m / SUB).round() as usize];
            if let Some((within, offset)) = self.fix_fault {
                let r = fix - (self.net0 + Vector3::x() * (self.net_v * t_m));
                let first = matches!(h.output("attempt"), Ok(Value::I64(1)));
                if first && r.x < 0.0 && -r.x < within {
                    fix += offset;
                }
            }
            h.set_input("gps_position", Value::Vec3(fix.into())).unwrap();
            h.set_input("gps_valid", Value::Bool(true)).unwrap();
            h.set_input("gps_measured_at", Value::F64(t_m)).unwrap();
        }
        h.set_input("baro_altitude", Value::F64(self.p.z)).unwrap();
        if self.telemetry {
            h.set_input("airspeed", Value::F64(self.airspeed)).unwrap();
        }
        if let Some(plan) = self.plan {
            h.set_input("reference", plan.to_value()).unwrap();
        }
        h.step().unwrap();
        let (r_cmd, c_cmd) = (self.f64("turn_rate_cmd"), self.f64("climb_rate_cmd"));
        let seq = self.i64("cmd_seq");
        let v_cmd = self.f64("airspeed_cmd");
        for _ in 0..50 {
            if seq > 0 && self.telemetry {
                self.airspeed = v_cmd + (self.airspeed - v_cmd) * math::exp(-SUB / 3.0);
            }
            if seq > 0 {
                let (a, b) = (math::exp(-SUB / 0.7), math::exp(-SUB / 0.3));
                self.r = r_cmd + (self.r - r_cmd) * a;
                self.h_dot = c_cmd + (self.h_dot - c_cmd) * b;
            }
            let mid = self.mu + 0.5 * SUB * (self.r + self.turn_bias);
            self.mu += SUB * (self.r + self.turn_bias);
            let v = self.airspeed;
            let velocity = Vector3::new(
                v * math::cos(mid) + self.wind[0],
                v * math::sin(mid) + self.wind[1],
                self.h_dot,
            );
            self.p += velocity * SUB;
            self.history.push(self.p);
        }
    }

    fn f64(&self, port: &str) -> f64 {
        self.h.f64(port).unwrap()
    }

    fn i64(&self, port: &str) -> i64 {
        match self.h.output(port).unwrap() {
            Value::I64(x) => *x,
            v => panic!("{port} is {v}"),
        }
    }

    fn relative(&self) -> Vector3<f64> {
        self.p - self.net(self.t())
    }

    /// Flies until the UAV crosses the net's plane (x of the net, the net facing
    /// West); returns (lateral to starboard, vertical) at the crossing and the
    /// number of steps flown.
    fn fly_to_the_net(&mut self, max_s: f64) -> (f64, f64) {
        while self.t() < max_s {
            let (t0, r0) = (self.t(), self.relative());
            self.step();
            let (t1, r1) = (self.t(), self.relative());
            // Net axes: normal −x (aft), starboard −y, up z.
            if let Some(c) = crossing(t0, -r0.x, (-r0.y, r0.z), t1, -r1.x, (-r1.y, r1.z)) {
                return (c.lateral_m, c.vertical_m);
            }
        }
        panic!("no crossing by {max_s} s");
    }
}

#[test]
fn a_uav_off_the_line_flies_to_the_top_and_down_the_glideslope_into_the_net() {
    // The paper's start (700 m from and 100 m above the net, here 100 m to
    // starboard), the net moving East at 10 m/s. Noise-free: the transients of
    // segment 1 and of the capture decay (ζω ≥ 0.18 /s over 40 s on the
    // glideslope: below 1e-3 of their metres); what is left laterally is the
    // integrator's slow mode (pole 0.05 rad/s) from the last 2 m of the
    // capture, inside its band (wide enough to trim the AHRS's roll bias, see
    // models/guidance/path_follower.ron): 2 cm here, 5 cm the bound; vertically
    // 1 cm covers what the discrete steps leave (≈ 1 mm).
    let mut sim = Sim::new("()", [-45.0 - 692.82, -100.0, 109.0], 0.0, 10.0, [0.0, 0.0]);
    let (lat, ver) = sim.fly_to_the_net(200.0);
    eprintln!("kinematic UAV: impact lateral {lat} m, vertical {ver} m");
    assert!(
        lat.abs() < 0.05 && ver.abs() < 0.01,
        "impact at lateral {lat} m, vertical {ver} m"
    );
    assert!(sim.h.output("cut").unwrap() == &Value::Bool(true));
}

#[test]
fn the_integrator_trims_the_turn_of_a_roll_error() {
    // A roll error of 1° (2σ of the shipped AHRS's) turns the UAV at
    // g tan 1° / V ≈ 0.0086 rad/s more than commanded. The lateral loop alone
    // holds it 1.4 m off the line, outside a 0.5 m band, where that integrator
    // never runs; within the shipped 2 m band the integrator trims it over
    // segment 1 and the glideslope (to 0.11 m at the net).
    let bias = G * math::tan(1f64.to_radians()) / 20.0;
    let fly = |params: &str| {
        let mut sim = Sim::new(params, [-45.0 - 692.82, -100.0, 109.0], 0.0, 10.0, [0.0, 0.0]);
        sim.turn_bias = bias;
        sim.fly_to_the_net(200.0).0
    };
    let shipped = fly("()");
    let narrow = fly("(lateral: (integral_band_m: 0.5))");
    eprintln!("roll error 1°: impact lateral {shipped} m (band 2 m), {narrow} m (band 0.5 m)");
    assert!(shipped.abs() < 0.2, "with the shipped band: {shipped} m off");
    assert!(narrow.abs() > 0.6, "with a 0.5 m band: {narrow} m off");
}

#[test]
fn a_steady_crosswind_leaves_no_error_at_the_net() {
    // 7 m/s from the South (blowing North) across the approach: the UAV crabs.
    // The lines are followed relative to the net and the tracker turns the air
    // velocity, not the ground velocity, so the wind leaves no bias (the
    // kinematic UAV here keeps its airspeed after the cut; the real one does not,
    // see the crate's end-to-end test). Laterally the bound is the
    // integrator's slow mode from the capture (above): 4 cm here.
    let mut sim = Sim::new("()", [-45.0 - 692.82, 60.0, 109.0], 0.0, 10.0, [0.0, 7.0]);
    let (lat, ver) = sim.fly_to_the_net(200.0);
    eprintln!("kinematic UAV: impact lateral {lat} m, vertical {ver} m");
    assert!(
        lat.abs() < 0.05 && ver.abs() < 0.01,
        "impact at lateral {lat} m, vertical {ver} m"
    );
}

#[test]
fn the_segment_changes_at_capture_and_the_latency_is_compensated() {
    // Capture is s* = Tᵀ(r) + d ≥ 0 on the estimated relative position: it must
    // happen at the first step where the true s* (one step earlier: the output
    // shows the step before) has become ≥ 0, within the 20 Hz step. And the
    // relative position the follower reports, once the tracker has converged,
    // is the truth to within 1 cm horizontally, where ignoring the fixes'
    // 0.12–0.32 s age would put it 2.4–6.4 m behind at 20 m/s.
    let mut sim = Sim::new("()", [-45.0 - 692.82, -100.0, 109.0], 0.0, 10.0, [0.0, 0.0]);
    let g = geometry::glideslope_from_heading(Vector3::zeros(), 0.0, 6f64.to_radians(), 400.0);
    let s_star = |r: Vector3<f64>| g.tangent.dot(&r) + 400.0;
    // The true relative positions at the last two steps' starts: what the
    // outputs of this step were computed from is the previous one.
    let (mut older, mut previous) = (sim.relative(), sim.relative());
    let mut seen_two = false;
    let (mut worst_h, mut worst_v): (f64, f64) = (0.0, 0.0);
    for _ in 0..1200 {
        let now = sim.relative();
        sim.step();
        if sim.i64("segment") == 2 && !seen_two {
            seen_two = true;
            assert!(
                s_star(older) < 0.0 && s_star(previous) >= 0.0,
                "s* {} then {}",
                s_star(older),
                s_star(previous)
            );
        }
        if sim.t() > 30.0 {
            let est = Vector3::from(crate::vec3(&sim.h, "relative_position").unwrap());
            let e = est - previous;
            worst_h = worst_h.max(math::hypot(e.x, e.y));
            worst_v = worst_v.max(e.z.abs());
        }
        (older, previous) = (previous, now);
    }
    assert!(seen_two);
    eprintln!("relative position error: {worst_h} m horizontally, {worst_v} m vertically");
    assert!(worst_h < 0.01, "relative position off by {worst_h} m horizontally");
    // Vertically the altitude tracker is a constant-velocity filter of bandwidth
    // ω ≈ 3.9 rad/s: at the capture the climb rate changes by ≈ 1 m/s within the
    // 0.3 s lag, ≈ 3 m/s², which it lags by a/ω² ≈ 0.2 m for a moment.
    assert!(worst_v < 0.25, "relative position off by {worst_v} m vertically");
}

#[test]
fn the_cut_comes_at_the_distance_or_the_time_to_go_and_stays() {
    for (params, check) in [
        (
            "(cut: Distance(25.0))",
            (|d: f64, _closure: f64| d <= 25.0) as fn(f64, f64) -> bool,
        ),
        ("(cut: TimeToGo(1.2))", |d: f64, closure: f64| d <= 1.2 * closure),
    ] {
        let mut sim = Sim::new(params, [-45.0 - 600.0, 0.0, 80.0], 0.0, 10.0, [0.0, 0.0]);
        let g = geometry::glideslope_from_heading(Vector3::zeros(), 0.0, 6f64.to_radians(), 400.0);
        let to_go = |r: Vector3<f64>| -g.tangent.dot(&r);
        let mut cut_at = None;
        let (mut older, mut previous) = (sim.relative(), sim.relative());
        while sim.relative().x < -0.5 {
            let now = sim.relative();
            sim.step();
            let cut = sim.h.output("cut").unwrap() == &Value::Bool(true);
            if let Some(d0) = cut_at {
                assert!(cut, "{params}: cut fell again after {d0} m");
            } else if cut {
                // The published cut was decided one step earlier, on `previous`
                // (the estimates are exact to a centimetre here, see above); the
                // closure relative to the net is 10 m/s.
                let closure = 10.0;
                assert!(
                    check(to_go(previous), closure),
                    "{params}: cut early, at {} m",
                    to_go(previous)
                );
                assert!(
                    !check(to_go(older), closure),
                    "{params}: cut late, at {} m",
                    to_go(previous)
                );
                cut_at = Some(to_go(previous));
            }
            (older, previous) = (previous, now);
        }
        assert!(cut_at.is_some(), "{params}: never cut");
    }
}

#[test]
fn commands_count_up_from_the_first_and_none_come_before_the_glideslope() {
    let mut h = Harness::new(&crate::registry(), "path_follower", "()", 20.0).unwrap();
    h.set_input("gps_position", Value::Vec3([-600.0, 0.0, 80.0])).unwrap();
    h.set_input("gps_valid", Value::Bool(true)).unwrap();
    h.set_input("baro_altitude", Value::F64(80.0)).unwrap();
    for _ in 0..5 {
        h.step().unwrap();
        assert_eq!(h.output("cmd_seq").unwrap(), &Value::I64(0));
        assert_eq!(h.output("segment").unwrap(), &Value::I64(0));
    }
    h.set_input("glideslope_valid", Value::Bool(true)).unwrap();
    h.set_input("tangent", Value::Vec3([1.0, 0.0, -0.1])).unwrap();
    h.set_input("p_t", Value::Vec3([0.0, 0.0, 9.0])).unwrap();
    h.set_input("p0", Value::Vec3([-398.0, 0.0, 48.8])).unwrap();
    h.set_input("v_c", Value::F64(20.0)).unwrap();
    h.step().unwrap(); // computes the first
    assert_eq!(h.output("cmd_seq").unwrap(), &Value::I64(0));
    for k in 1..=5 {
        h.step().unwrap();
        assert_eq!(h.output("cmd_seq").unwrap(), &Value::I64(k));
        assert_eq!(h.output("segment").unwrap(), &Value::I64(1));
    }
}

#[test]
fn a_planned_reference_is_followed_in_segment_one() {
    // A plan along x at 20 m/s, 30 m to the left of where the UAV starts and 5 m
    // below, valid at t = 0 and propagated by the follower; the net is far
    // ahead and at rest, so segment 1 lasts. The UAV joins the planned line and
    // closes on the planned point along it (airspeed correction within ±3 m/s).
    let mut sim = Sim::new("()", [-3000.0, 0.0, 100.0], 0.0, 0.0, [0.0, 0.0]);
    sim.airspeed = 20.0;
    sim.plan = Some(ReferencePoint {
        position: [-2980.0, 30.0, 95.0],
        velocity: [20.0, 0.0, 0.0],
        time_s: 0.0,
        valid: true,
        airspeed: 0.0,
    });
    for _ in 0..1600 {
        sim.step();
        // The kinematic UAV flies the airspeed it is asked for.
        sim.airspeed = sim.f64("airspeed_cmd").max(1.0);
        assert!((sim.airspeed - 20.0).abs() <= 3.0 + 1e-12 || sim.i64("cmd_seq") == 0);
    }
    assert_eq!(sim.i64("segment"), 1);
    let t = sim.t();
    let want = Vector3::new(-2980.0 + 20.0 * t, 30.0, 95.0);
    let off = sim.p - want;
    eprintln!("off the plan after {t} s: {off:?}");
    // Across and below the plan: within 5 cm after 80 s (ζω ≥ 0.18 /s); along it,
    // the speed loop (10 s) has closed the 20 m gap to within 0.5 m.
    assert!(off.y.abs() < 0.05 && off.z.abs() < 0.05, "off the plan by {off:?}");
    assert!(off.x.abs() < 0.5, "behind the plan by {} m", -off.x);
}

#[test]
fn without_fixes_the_turn_history_stays_bounded() {
    // The modelled turns are kept from the latest fix on; with no fix at all,
    // only the last second's. So the saved state does not grow with time.
    let mut h = Harness::new(&crate::registry(), "path_follower", "()", 20.0).unwrap();
    for _ in 0..100 {
        h.step().unwrap();
    }
    let early = h.component_state().unwrap().len();
    for _ in 0..6000 {
        h.step().unwrap();
    }
    assert_eq!(h.component_state().unwrap().len(), early);
}

#[test]
fn bad_parameters_are_refused_by_name() {
    let err = |p: &str| {
        Harness::new(&crate::registry(), "path_follower", p, 20.0)
            .err()
            .unwrap()
    };
    assert_eq!(
        err("(cut: TimeToGo(-1.0))"),
        "cut.TimeToGo must be within [0, 10000] (got -1); when to cut the engine"
    );
    assert_eq!(
        err("(turn_tau_s: 0.0)"),
        "turn_tau_s must be within (0, 10000] s (got 0); time constant of the autopilot's turn-rate loop, as the \
         ground station models it"
    );
    assert_eq!(
        err("(phi_max_deg: 90.0)"),
        "phi_max_deg must be within [1, 80] deg (got 90); bank limit of the autopilot, which bounds the turn-rate \
         commands"
    );
    let e = err("(cut: Metres(25.0))");
    assert!(e.contains("Metres"), "{e}");
}

#[test]
fn steaming_into_a_headwind_the_airspeed_keeps_the_closure_and_the_uav_lands() {
    // 10 m/s of wind from dead ahead against the ship's 10 m/s: at the nominal
    // 20 m/s the UAV would close on the net at 0 m/s. With its airspeed
    // telemetered, the ground station estimates the wind and raises the airspeed
    // to keep the closure at the band's low end (6 m/s: 26 m/s of airspeed).
    let mut sim = Sim::new("()", [-45.0 - 692.82, -100.0, 109.0], 0.0, 10.0, [-10.0, 0.0]);
    sim.telemetry = true;
    let (lat, ver) = sim.fly_to_the_net(400.0);
    eprintln!("headwind: impact lateral {lat} m, vertical {ver} m at {} s", sim.t());
    assert!(lat.abs() < 0.05 && ver.abs() < 0.05, "impact at {lat}, {ver} m");
    let w = sim.f64("wind_along");
    assert!((w + 10.0).abs() < 0.1, "wind estimated as {w} m/s along the glideslope");
    assert!((sim.airspeed - 26.0).abs() < 0.2, "flew at {} m/s", sim.airspeed);
    assert_eq!(sim.i64("attempt"), 1);
    // Without the airspeed the follower would not know: at 20 m/s it never arrives.
    let mut stuck = Sim::new("()", [-45.0 - 692.82, -100.0, 109.0], 0.0, 10.0, [-10.0, 0.0]);
    for _ in 0..(120 * 20) {
        stuck.step();
    }
    assert!(stuck.relative().x < -400.0, "closed to {:?}", stuck.relative());
}

#[test]
fn a_gate_waves_off_and_the_go_around_brings_the_uav_back_to_land() {
    // On the first approach the fixes jump 8 m to the left inside 160 m of the
    // net: at the 150 m gate the ground station sees 8 m of cross-track error,
    // beyond its 5 m, and waves off. The go-around flies clear of the net (the UAV
    // never meets its plane), and the second approach, with good fixes, lands.
    let mut sim = Sim::new("()", [-45.0 - 692.82, -100.0, 109.0], 0.0, 10.0, [0.0, 0.0]);
    sim.fix_fault = Some((160.0, Vector3::new(0.0, 8.0, 0.0)));
    let mut lowest = f64::INFINITY;
    let mut saw_going_around = false;
    let (lat, ver) = loop {
        let (t0, r0) = (sim.t(), sim.relative());
        sim.step();
        let r1 = sim.relative();
        if sim.i64("segment") == 3 {
            lowest = lowest.min(sim.p.z);
            saw_going_around = true;
        }
        if let Some(c) = crossing(t0, -r0.x, (-r0.y, r0.z), sim.t(), -r1.x, (-r1.y, r1.z)) {
            break (c.lateral_m, c.vertical_m);
        }
        assert!(sim.t() < 600.0, "no landing by 600 s");
    };
    eprintln!(
        "after a go-around: impact {lat}, {ver} m at {} s, lowest {lowest} m",
        sim.t()
    );
    assert!(saw_going_around);
    assert_eq!(sim.i64("attempt"), 2, "landed on the second approach");
    assert!(lat.abs() < 0.05 && ver.abs() < 0.05, "impact at {lat}, {ver} m");
    // The go-around climbs from where it began, 150 m before the net on the
    // glideslope (9 + 150 tan 6° = 24.8 m).
    assert!(lowest > 24.0, "down to {lowest} m while going around");
    let results = sim.h.finish().clone();
    assert_eq!(results["approach.attempts"], 2);
    assert_eq!(results["approach.wave_offs"], 1);
    let why = results["approach.wave_off_reasons"].as_str().unwrap().to_string();
    assert!(
        why.starts_with("approach 1 at ")
            && why.contains(": gate at 150 m to go: cross-track error ")
            && why.ends_with(" m beyond ±5 m"),
        "{why}"
    );
    assert_eq!(results["approach.sent_away"], false);
}

#[test]
fn after_the_last_attempt_the_uav_is_sent_away() {
    // One approach at most: the first wave-off sends the UAV away; it never
    // meets the net's plane and keeps flying away from the net.
    let mut sim = Sim::new(
        "(approach: (max_attempts: 1))",
        [-45.0 - 692.82, -100.0, 109.0],
        0.0,
        10.0,
        [0.0, 0.0],
    );
    sim.fix_fault = Some((160.0, Vector3::new(0.0, -8.0, 0.0)));
    for _ in 0..(300 * 20) {
        let (t0, r0) = (sim.t(), sim.relative());
        sim.step();
        let r1 = sim.relative();
        assert!(
            crossing(t0, -r0.x, (-r0.y, r0.z), sim.t(), -r1.x, (-r1.y, r1.z)).is_none(),
            "met the net's plane at {} s",
            sim.t()
        );
    }
    assert_eq!(sim.i64("segment"), 3);
    assert!(sim.relative().x < -2000.0, "still at {:?}", sim.relative());
    let results = sim.h.finish().clone();
    assert_eq!(results["approach.attempts"], 1);
    assert_eq!(results["approach.sent_away"], true);
}

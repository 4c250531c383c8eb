//! The path follower's control laws: lateral PID → turn rate, vertical PID →
//! climb rate, and the engine-cut rule. Each law is a small struct of gains,
//! derived once from the closed-loop bandwidths its parameters name, and a pure
//! step function of the errors and the integrator state.
//!
//! Order of calls, at each guidance step: [`LateralLaw::command`] and
//! [`VerticalLaw::command`] with the integrators as they stand, which return the
//! command and the integrators' new value (anti-windup applied); then
//! [`CutRule::cuts`] in segment 2.
//!
//! # Why these gains (the shipped defaults)
//! The autopilot closes the inner loops (est.): turn rate first order
//! with τ ≈ 0.7 s (bandwidth 1/τ ≈ 1.4 rad/s), climb rate second order with
//! ω ≈ 0.7 rad/s, ζ ≈ 0.8. The outer loops are placed several times slower, so
//! that the inner loops look like unit gains to them:
//! - lateral ω = 0.4 rad/s (3.6 × slower than 1.4 rad/s), ζ = 0.8, and an
//!   integral pole at 0.05 rad/s (8 × slower again, so that it trims biases
//!   without eating the phase margin), integrating only within 0.5 m of the
//!   line. With the inner lag included the loop is
//!   `τ s⁴ + s³ + k_d s² + k_p s + k_i`, Routh-stable with a wide margin for
//!   these numbers (checked in the tests). Not slower, because crabbing in a
//!   crosswind every airspeed change pushes the UAV across its track at
//!   V̇ sin(crab), and the cross-track error per m/s² of that is 1/k_p;
//! - vertical ω = 0.2 rad/s (3.5 × slower than 0.7 rad/s), ζ = 0.9, and a
//!   derivative gain of 1 that halves what vertical gusts get through the
//!   autopilot (which holds an air-relative climb rate).

use crate::geometry::SerretFrenet;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Standard gravity, m/s² (CONVENTIONS.md).
pub const G: f64 = 9.80665;

/// Design of the lateral loop (see the module doc).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LateralDesign {
    /// Natural frequency ω of the closed loop's dominant pair.
    ///
    /// Several times below the turn-rate loop's 1/τ.
    #[schemars(extend("unit" = "rad/s", "range" = "(0, 10]"))]
    pub bandwidth_rad_s: f64,
    /// Damping ratio ζ of the dominant pair.
    #[schemars(extend("range" = "(0, 5]"))]
    pub damping: f64,
    /// The integrator's closed-loop pole ω_i (0: no integral action).
    #[schemars(extend("unit" = "rad/s", "range" = "[0, 10]"))]
    pub integral_rad_s: f64,
    /// Cross-track error |y| within which the integrator runs.
    ///
    /// It is there to trim a steady bias near the line, not to remember a
    /// capture's transient.
    #[schemars(extend("unit" = "m", "range" = "(0, 10000]"))]
    pub integral_band_m: f64,
    /// Largest cross-track rate the proportional term asks for.
    ///
    /// Far from the line the UAV closes on it at this rate instead of turning
    /// square to it.
    #[schemars(extend("unit" = "m/s", "range" = "(0, 150]"))]
    pub intercept_rate_max_mps: f64,
}

/// Design of the vertical loop.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VerticalDesign {
    /// Natural frequency ω of the closed loop.
    ///
    /// Several times below the climb-rate loop's ω.
    #[schemars(extend("unit" = "rad/s", "range" = "(0, 10]"))]
    pub bandwidth_rad_s: f64,
    /// Damping ratio ζ of the closed loop.
    #[schemars(extend("range" = "(0, 5]"))]
    pub damping: f64,
    /// The derivative gain k_d (0: a PI).
    ///
    /// Divides what disturbs the climb rate (a vertical gust the autopilot,
    /// holding its air-relative climb rate, lets through) by 1 + k_d, at the
    /// price of passing the altitude filter's rate noise to the command.
    #[schemars(extend("range" = "[0, 100]"))]
    pub derivative_gain: f64,
    /// Limit on the climb-rate command, both ways.
    #[schemars(extend("unit" = "m/s", "range" = "(0, 50]"))]
    pub climb_rate_max_mps: f64,
}

/// When to cut the engine, in segment 2 (the glideslope). Externally tagged in
/// RON: `Distance(25.0)` or `TimeToGo(1.2)`.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, schemars::JsonSchema)]
pub enum CutRule {
    /// Cut once the along-track distance to the net is at most this, m
    /// (Kaminer et al., *Cooperative Control of Small UAVs for Naval Applications*,
    /// fig. 1: 25 m).
    Distance(f64),
    /// Cut once the along-track distance over the closure speed (relative to
    /// the net) is at most this, s.
    TimeToGo(f64),
    /// Never cut (for tests and studies).
    Never,
}

impl CutRule {
    /// Whether the engine is cut at `distance_m` along-track from the net,
    /// closing on it at `closure_mps` (relative to the net, along the track).
    pub fn cuts(&self, distance_m: f64, closure_mps: f64) -> bool {
        match *self {
            CutRule::Distance(d) => distance_m <= d,
            CutRule::TimeToGo(t) => closure_mps > 0.0 && distance_m <= t * closure_mps,
            CutRule::Never => false,
        }
    }
}

/// The lateral PID: cross-track error → turn-rate command.
///
/// With y the cross-track error (left of the line positive, y = −p_e\[1\]) and ẏ
/// its rate relative to the line, a turn at rate r accelerates the UAV across
/// the line at ÿ = U r, U ≈ V_a cos(crab) the airspeed's along-track part (taken
/// as the commanded airspeed v_c: a few per cent off in a crosswind). The law
///
/// ```text
/// ẏ_d = −sat(k_y y, ẏ_max)
/// r   = [k_d (ẏ_d − ẏ) − k_i ∫y dt] / U,     clamped to ±g tan φ_max / v_c
/// ```
///
/// is, inside the saturation, the PID r = −(k_p y + k_d ẏ + k_i ∫y)/U with
/// k_p = k_d k_y, and gives ÿ + k_d ẏ + k_p y + k_i ∫y = 0. Its poles are put at
/// (s² + 2ζω s + ω²)(s + ω_i):
/// k_d = 2ζω + ω_i, k_p = ω² + 2ζω ω_i, k_i = ω² ω_i. The integrator stops while
/// the command is saturated the way it would push it further, and while |y| is
/// beyond `integral_band_m` (conditional integration): a capture's transient
/// would otherwise leave it a slow mode of metres to bleed off at ω_i.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LateralLaw {
    pub k_p: f64,
    pub k_d: f64,
    pub k_i: f64,
    pub intercept_rate_max_mps: f64,
    pub integral_band_m: f64,
}

impl LateralLaw {
    /// The gains of design `d` (its numbers within the ranges of the schema).
    pub fn new(d: &LateralDesign) -> LateralLaw {
        let (w, z, wi) = (d.bandwidth_rad_s, d.damping, d.integral_rad_s);
        LateralLaw {
            k_p: w * w + 2.0 * z * w * wi,
            k_d: 2.0 * z * w + wi,
            k_i: w * w * wi,
            intercept_rate_max_mps: d.intercept_rate_max_mps,
            integral_band_m: d.integral_band_m,
        }
    }

    /// The turn-rate command \[rad/s\] for cross-track error `y` \[m\] (left
    /// positive), its rate `y_dot` [m/s], the integral `integral` [m s], at
    /// along-track speed `u` [m/s], limited to `r_max`; and the integral after
    /// `dt` s.
    pub fn command(&self, y: f64, y_dot: f64, integral: f64, u: f64, r_max: f64, dt: f64) -> (f64, f64) {
        let u = u.max(1.0);
        let v = self.intercept_rate_max_mps;
        let k_y = if self.k_d > 0.0 { self.k_p / self.k_d } else { 0.0 };
        let y_dot_wanted = -(k_y * y).clamp(-v, v);
        let r = (self.k_d * (y_dot_wanted - y_dot) - self.k_i * integral) / u;
        let clamped = r.clamp(-r_max, r_max);
        // Integrating y moves r by −k_i y dt / u: skip it when that pushes further
        // into the limit, and far from the line.
        let winding = clamped != r && (-y) * r > 0.0;
        let next = if winding || y.abs() > self.integral_band_m {
            integral
        } else {
            integral + y * dt
        };
        (clamped, next)
    }
}

/// The vertical PID: height above the line → climb-rate command.
///
/// With e the height above the line (e = −p_e\[2\]) and B its unit normal (up),
/// ė = Bᵀ w = B_hᵀ w_h + B_z (ḣ − ḣ_line) for the relative velocity w. The
/// autopilot's climb-rate loop makes ḣ = c + d below its bandwidth, d what it
/// lets through (it holds the *air-relative* climb rate, so a vertical gust
/// moves the UAV with the air until its altitude term catches up). The law
///
/// ```text
/// c_ff = ḣ_line − B_hᵀ w_h / B_z                          (holds e constant)
/// c    = c_ff − (k_p e + k_i ∫e dt + k_d ė) / B_z,       clamped to ±climb_rate_max
/// ```
///
/// gives (1 + k_d) ė + k_p e + k_i ∫e = B_z d: the disturbance divided by
/// 1 + k_d, and poles at s² + 2ζω s + ω² for k_p = 2ζω (1 + k_d),
/// k_i = ω² (1 + k_d). (With d = 0 the derivative term would only rescale the
/// loop: the plant from c to e is a single integrator. It earns its place
/// against the gusts.)
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VerticalLaw {
    pub k_p: f64,
    pub k_i: f64,
    pub k_d: f64,
    pub climb_rate_max_mps: f64,
}

impl VerticalLaw {
    /// The gains of design `d` (its numbers within the ranges of the schema).
    pub fn new(d: &VerticalDesign) -> VerticalLaw {
        let (w, z, k_d) = (d.bandwidth_rad_s, d.damping, d.derivative_gain);
        VerticalLaw {
            k_p: 2.0 * z * w * (1.0 + k_d),
            k_i: w * w * (1.0 + k_d),
            k_d,
            climb_rate_max_mps: d.climb_rate_max_mps,
        }
    }

    /// The climb-rate command \[m/s\] for height `e` \[m\] above the line of frame
    /// `f`, the velocity `w` [m/s] relative to the line (vertical part included:
    /// ė = Bᵀ w), the line's own climb rate `h_dot_line` [m/s] and the integral
    /// `integral` [m s], limited to ±`climb_rate_max_mps`; and the integral
    /// after `dt` s.
    pub fn command(
        &self,
        f: &SerretFrenet,
        e: f64,
        w: Vector3<f64>,
        h_dot_line: f64,
        integral: f64,
        dt: f64,
    ) -> (f64, f64) {
        let c_max = self.climb_rate_max_mps;
        let b_z = f.b.z.max(0.5);
        let c_ff = h_dot_line - f.b.xy().dot(&w.xy()) / b_z;
        let e_dot = f.b.dot(&w);
        let c = c_ff - (self.k_p * e + self.k_i * integral + self.k_d * e_dot) / b_z;
        let clamped = c.clamp(-c_max, c_max);
        let winding = clamped != c && (-e) * (c - c_ff) > 0.0;
        let next = if winding { integral } else { integral + e * dt };
        (clamped, next)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;
    use shipland_framework::math;

    fn lateral() -> LateralLaw {
        LateralLaw::new(&LateralDesign {
            bandwidth_rad_s: 0.3,
            damping: 0.8,
            integral_rad_s: 0.05,
            intercept_rate_max_mps: 6.0,
            integral_band_m: 100.0,
        })
    }

    /// Polynomial roots' real parts via the Routh array: all positive first
    /// column ⇔ every root in the left half-plane.
    fn routh_stable(c: &[f64]) -> bool {
        let n = c.len();
        let mut rows: Vec<Vec<f64>> = vec![
            c.iter().step_by(2).copied().collect(),
            c.iter().skip(1).step_by(2).copied().collect(),
        ];
        let width = rows[0].len();
        for r in rows.iter_mut() {
            r.resize(width + 1, 0.0);
        }
        for i in 2..n {
            let (a, b) = (&rows[i - 2], &rows[i - 1]);
            let row: Vec<f64> = (0..width)
                .map(|j| (b[0] * a[j + 1] - a[0] * b[j + 1]) / b[0])
                .chain([0.0])
                .collect();
            rows.push(row);
        }
        rows.iter().all(|r| r[0] > 0.0)
    }

    #[test]
    fn the_lateral_gains_place_the_poles_asked_for() {
        // (s² + 2ζω s + ω²)(s + ω_i) = s³ + k_d s² + k_p s + k_i, by hand for
        // ω = 0.3, ζ = 0.8, ω_i = 0.05: k_d = 0.48 + 0.05, k_p = 0.09 + 0.024,
        // k_i = 0.0045.
        let l = lateral();
        assert!((l.k_d - 0.53).abs() < 1e-15 && (l.k_p - 0.114).abs() < 1e-15 && (l.k_i - 0.0045).abs() < 1e-15);
        // With the autopilot's turn-rate lag (τ = 0.7 s) in the loop:
        // τ s⁴ + s³ + k_d s² + k_p s + k_i stays stable; and it would not with a
        // turn-rate loop ten times slower (τ = 7 s), which is why the outer loop
        // must be the slower one.
        assert!(routh_stable(&[0.7, 1.0, l.k_d, l.k_p, l.k_i]));
        assert!(!routh_stable(&[7.0, 1.0, l.k_d, l.k_p, l.k_i]));
    }

    #[test]
    fn the_lateral_law_turns_toward_the_line_and_caps_the_intercept() {
        let l = lateral();
        let r_max = G * math::tan(30f64.to_radians()) / 20.0;
        // Left of the line, not moving across it: turn right (clockwise, r < 0).
        let (r, _) = l.command(2.0, 0.0, 0.0, 20.0, r_max, 0.05);
        assert!(r < 0.0);
        // Inside the linear range it is the PD: r = −(k_p y + k_d ẏ)/U.
        let (r, _) = l.command(2.0, -0.5, 0.0, 20.0, r_max, 0.05);
        assert!((r + (l.k_p * 2.0 - l.k_d * 0.5) / 20.0).abs() < 1e-15);
        // 500 m off, closing at the intercept rate already: no further turn.
        let (r, _) = l.command(500.0, -6.0, 0.0, 20.0, r_max, 0.05);
        assert!(r.abs() < 1e-15);
        // Saturated: the integrator holds rather than wind up.
        let (r, i) = l.command(500.0, 20.0, 3.0, 20.0, r_max, 0.05);
        assert_eq!((r, i), (-r_max, 3.0));
    }

    /// Largest gap between ÿ = U r under the law (an ideal turn-rate loop,
    /// integrated with step `dt`) and the designed closed-loop response, over
    /// 60 s from y = 10 m at rest.
    fn gap_to_design(dt: f64) -> f64 {
        let l = lateral();
        let (w, z, a) = (0.3, 0.8, 0.05);
        let (s, wd) = (z * w, w * (1.0f64 - z * z).sqrt());
        // y(t) = A e^(−a t) + e^(−s t) (B cos ωd t + C sin ωd t), with y(0) = 10,
        // ẏ(0) = 0 and ÿ(0) = U r(0) = −k_p · 10.
        #[rustfmt::skip]
        let m = Matrix3::new(
            1.0, 1.0, 0.0,
            -a, -s, wd,
            a * a, s * s - wd * wd, -2.0 * s * wd,
        );
        let coef = m.lu().solve(&Vector3::new(10.0, 0.0, -l.k_p * 10.0)).unwrap();
        let design = |t: f64| {
            coef[0] * math::exp(-a * t)
                + math::exp(-s * t) * (coef[1] * math::cos(wd * t) + coef[2] * math::sin(wd * t))
        };
        let (mut y, mut y_dot, mut int, mut gap) = (10.0, 0.0, 0.0, 0.0f64);
        let n = (60.0 / dt).round() as usize;
        for k in 1..=n {
            let (r, next) = l.command(y, y_dot, int, 20.0, 1.0, dt);
            int = next;
            y_dot += 20.0 * r * dt;
            y += y_dot * dt;
            gap = gap.max((y - design(k as f64 * dt)).abs());
        }
        gap
    }

    #[test]
    fn a_double_integrator_under_the_law_follows_the_designed_response() {
        // The law's gains give exactly the poles asked for: the simulated error
        // converges to the closed form as the step shrinks (first order: halving
        // dt halves the gap), and at dt = 10 ms it is within 3 cm of 10 m.
        let (g1, g2) = (gap_to_design(0.01), gap_to_design(0.005));
        eprintln!("gap to the designed response: {g1} m at 10 ms, {g2} m at 5 ms");
        assert!(g1 < 0.03, "gap {g1} m at 10 ms");
        assert!(
            (g2 / g1 - 0.5).abs() < 0.05,
            "gaps {g1} m and {g2} m do not converge at first order"
        );
    }

    #[test]
    fn the_vertical_law_holds_the_glideslope_with_its_feedforward() {
        // On a 6° glideslope heading East, closing at 10 m/s along it relative to
        // the net: holding e = 0 needs a descent of 10 m/s · tan 6°... measured
        // along the horizontal: w_h = 10 cos 6° → ḣ = −10 cos 6° tan 6° = −10 sin 6°.
        let v = VerticalLaw::new(&VerticalDesign {
            bandwidth_rad_s: 0.2,
            damping: 0.9,
            derivative_gain: 0.0,
            climb_rate_max_mps: 5.0,
        });
        let (sg, cg) = math::sin_cos(6f64.to_radians());
        let f = SerretFrenet::along(Vector3::new(cg, 0.0, -sg)).unwrap();
        let w = Vector3::new(10.0 * cg, 0.0, -10.0 * sg);
        let (c, _) = v.command(&f, 0.0, w, 0.0, 0.0, 0.05);
        assert!((c + 10.0 * sg).abs() < 1e-12, "c = {c}");
        // 2 m above: descend faster by k_p e / B_z.
        let (c2, _) = v.command(&f, 2.0, w, 0.0, 0.0, 0.05);
        assert!((c2 - c + 0.36 * 2.0 / cg).abs() < 1e-12);
        assert!((v.k_p - 0.36).abs() < 1e-15 && (v.k_i - 0.04).abs() < 1e-15);
    }

    #[test]
    fn the_cut_rules_fire_where_they_say() {
        assert!(!CutRule::Distance(25.0).cuts(25.01, 10.0));
        assert!(CutRule::Distance(25.0).cuts(25.0, 10.0));
        // 1.2 s to go at 8 m/s closure is 9.6 m.
        assert!(!CutRule::TimeToGo(1.2).cuts(9.7, 8.0));
        assert!(CutRule::TimeToGo(1.2).cuts(9.6, 8.0));
        // Not closing: never by time.
        assert!(!CutRule::TimeToGo(1.2).cuts(1.0, -1.0));
        assert!(!CutRule::Never.cuts(0.0, 10.0));
    }
}

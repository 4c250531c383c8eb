//! Trim of the six-degree-of-freedom airframe: straight, wings-level flight at a
//! given airspeed, height and flight-path angle, and the stall speed its α limit
//! implies. Computed when the airframe is built, so that a run starts in steady
//! flight, and by the tests.
//!
//! Straight flight with β = 0, p = q = r = 0, wings level, pitch θ = α + γ. In body
//! axes the balance is (Beard & McLain, ch. 4 and 5)
//!
//! ```text
//! x:  −m g sin θ + q̄ S C_X(α, δe) + F_p(δt, Va) = 0
//! z:   m g cos θ + q̄ S C_Z(α, δe)               = 0
//! m:   C_m0 + C_mα α + C_mδe δe                  = 0   → δe(α)
//! ```
//!
//! The pitching moment gives δe as a function of α; the z balance, which the
//! propeller (along x) does not enter, is then one equation in α, solved by bisection
//! between −20° and the α limit (the book's lift rises monotonically there); the x
//! balance gives the thrust and, inverting the propeller, δt. The lateral balance
//! C_ℓ0 + C_ℓδa δa + C_ℓδr δr = 0, C_n0 + C_nδa δa + C_nδr δr = 0 gives δa, δr (zero
//! for the Aerosonde); a side force C_Y0 would need a sideslip or a bank, which the
//! trim leaves out (zero for the Aerosonde).
//!
//! The stall speed at the α limit is closed-form: the z balance at α_max with
//! δe(α_max), V_s = √(2 m g cos α_max / (ρ S (−C_Z))) (level flight).
//!
//! Plain arithmetic and `shipland_framework::math`: the same bits everywhere.

use crate::forces::{self, G};
use crate::params::AerosondeAirframeParams;
use shipland_framework::math;

/// A straight, wings-level steady flight condition.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Trim {
    /// Angle of attack α, rad.
    pub alpha: f64,
    /// Pitch θ = α + γ, rad.
    pub theta: f64,
    /// Elevator δe, rad.
    pub delta_e: f64,
    /// Aileron δa, rad.
    pub delta_a: f64,
    /// Rudder δr, rad.
    pub delta_r: f64,
    /// Throttle δt, 0…1.
    pub delta_t: f64,
    /// Propeller thrust, N.
    pub thrust_n: f64,
}

/// The elevator that balances the pitching moment at `alpha` with q = 0.
pub(crate) fn elevator_for(p: &AerosondeAirframeParams, alpha: f64) -> f64 {
    let a = &p.aero;
    -(a.cm_0 + a.cm_alpha * alpha) / a.cm_delta_e
}

/// The steady straight flight of `p` at airspeed `va`, height `h_m`, air-relative
/// flight-path angle `gamma`. Refused (with the reason) when it needs an α beyond
/// the limit, a surface beyond its servo limit, or a throttle outside [0, 1].
pub(crate) fn straight(p: &AerosondeAirframeParams, va: f64, h_m: f64, gamma: f64) -> Result<Trim, String> {
    let a = &p.aero;
    if a.cm_delta_e == 0.0 {
        return Err("aero.cm_delta_e is 0: the elevator cannot trim the pitching moment".into());
    }
    let rho = forces::isa_density(h_m);
    let q_bar_s = 0.5 * rho * va * va * p.wing_area_m2;
    let weight = p.mass_kg * G;
    let z_balance = |alpha: f64| {
        let (_, cz) = forces::longitudinal_coefficients(p, alpha, 0.0, elevator_for(p, alpha));
        weight * math::cos(alpha + gamma) + q_bar_s * cz
    };
    let alpha_max = p.alpha_max_deg.to_radians();
    let (mut lo, mut hi) = ((-20.0_f64).to_radians(), alpha_max);
    if z_balance(hi) > 0.0 {
        let v_s = stall_speed(p, h_m).unwrap_or(f64::NAN);
        return Err(format!(
            "no trim at {va} m/s and γ {:.1}°: it needs α beyond alpha_max_deg ({}°); the stall speed at {h_m} m \
             is {v_s:.2} m/s, so fly faster",
            gamma.to_degrees(),
            p.alpha_max_deg
        ));
    }
    if z_balance(lo) < 0.0 {
        return Err(format!(
            "no trim at {va} m/s and γ {:.1}°: even α = −20° lifts more than the weight; fly slower",
            gamma.to_degrees()
        ));
    }
    // Bisection to the last bit: the interval halves until its midpoint is one of its ends.
    loop {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if z_balance(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let alpha = 0.5 * (lo + hi);
    let delta_e = elevator_for(p, alpha);
    let limit = p.servos.limit_deg.to_radians();
    if delta_e.abs() > limit {
        return Err(format!(
            "no trim at {va} m/s and γ {:.1}°: it needs an elevator of {:.1}°, beyond the servos' ±{}°",
            gamma.to_degrees(),
            delta_e.to_degrees(),
            p.servos.limit_deg
        ));
    }
    let theta = alpha + gamma;
    let (cx, _) = forces::longitudinal_coefficients(p, alpha, 0.0, delta_e);
    let thrust_n = weight * math::sin(theta) - q_bar_s * cx;
    let pr = &p.propeller;
    let slipstream2 = va * va + 2.0 * thrust_n / (rho * pr.area_m2 * pr.c_prop);
    let delta_t = if slipstream2 >= 0.0 {
        math::sqrt(slipstream2) / pr.k_motor_mps
    } else {
        f64::NAN
    };
    if !(0.0..=1.0).contains(&delta_t) {
        return Err(format!(
            "no trim at {va} m/s and γ {:.1}°: it needs a thrust of {thrust_n:.1} N, beyond what the throttle's [0, 1] \
             gives at that airspeed",
            gamma.to_degrees()
        ));
    }
    let (delta_a, delta_r) = lateral_trim(p)?;
    Ok(Trim {
        alpha,
        theta,
        delta_e,
        delta_a,
        delta_r,
        delta_t,
        thrust_n,
    })
}

/// The aileron and rudder that cancel C_ℓ0 and C_n0 at β = 0 and zero rates.
fn lateral_trim(p: &AerosondeAirframeParams) -> Result<(f64, f64), String> {
    let a = &p.aero;
    if a.cell_0 == 0.0 && a.cn_0 == 0.0 {
        return Ok((0.0, 0.0));
    }
    let det = a.cell_delta_a * a.cn_delta_r - a.cell_delta_r * a.cn_delta_a;
    if det == 0.0 {
        return Err("the aileron and rudder cannot trim cell_0 and cn_0 (their control matrix is singular)".into());
    }
    let delta_a = (-a.cell_0 * a.cn_delta_r + a.cn_0 * a.cell_delta_r) / det;
    let delta_r = (-a.cn_0 * a.cell_delta_a + a.cell_0 * a.cn_delta_a) / det;
    Ok((delta_a, delta_r))
}

/// The level-flight stall speed at height `h_m`: the airspeed of the z balance at
/// α = `alpha_max_deg` with the elevator that trims it (None if the wing gives no
/// lift there).
pub(crate) fn stall_speed(p: &AerosondeAirframeParams, h_m: f64) -> Option<f64> {
    let alpha = p.alpha_max_deg.to_radians();
    let (_, cz) = forces::longitudinal_coefficients(p, alpha, 0.0, elevator_for(p, alpha));
    if cz >= 0.0 {
        return None;
    }
    let rho = forces::isa_density(h_m);
    Some(math::sqrt(
        2.0 * p.mass_kg * G * math::cos(alpha) / (rho * p.wing_area_m2 * -cz),
    ))
}

/// Refuses an approach airspeed at or below the level stall speed at sea level (the
/// lowest stall speed the approach meets: the air is densest there).
pub(crate) fn check_approach(p: &AerosondeAirframeParams) -> Result<(), String> {
    let v = p.approach_airspeed_mps;
    match stall_speed(p, 0.0) {
        Some(v_s) if v > v_s => Ok(()),
        Some(v_s) => Err(format!(
            "approach_airspeed_mps ({v}) must be above the level stall speed at sea level, {v_s:.2} m/s (at \
             alpha_max_deg {}°, from the mass, the wing and its lift)",
            p.alpha_max_deg
        )),
        None => Err(format!(
            "approach_airspeed_mps ({v}): the wing gives no lift at alpha_max_deg {}°, so there is no stall speed to \
             approach above",
            p.alpha_max_deg
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::shipped_airframe;

    #[test]
    fn cruise_trim_at_25_mps_balances_every_force_and_moment() {
        let p = shipped_airframe();
        let t = straight(&p, 25.0, 100.0, 0.0).unwrap();
        // α ≈ 5.13°, δe ≈ −6.58°, δt ≈ 0.334 (worked independently of this code
        // from the same equations).
        assert!((t.alpha.to_degrees() - 5.130).abs() < 2e-3, "{t:?}");
        assert!((t.delta_e.to_degrees() + 6.578).abs() < 2e-3, "{t:?}");
        assert!((t.delta_t - 0.3338).abs() < 1e-4, "{t:?}");
        // All three balances hold to rounding.
        let rho = forces::isa_density(100.0);
        let q_bar_s = 0.5 * rho * 625.0 * p.wing_area_m2;
        let (cx, cz) = forces::longitudinal_coefficients(&p, t.alpha, 0.0, t.delta_e);
        let w = p.mass_kg * G;
        let fx = -w * math::sin(t.theta) + q_bar_s * cx + forces::thrust(&p, rho, 25.0, t.delta_t);
        let fz = w * math::cos(t.theta) + q_bar_s * cz;
        let cm = forces::pitch_coefficient(&p.aero, t.alpha, 0.0, t.delta_e);
        assert!(fx.abs() < 1e-9 && fz.abs() < 1e-9 && cm.abs() < 1e-15, "{fx} {fz} {cm}");
        assert_eq!((t.delta_a, t.delta_r), (0.0, 0.0));
    }

    #[test]
    fn below_the_stall_speed_there_is_no_trim() {
        let p = shipped_airframe();
        let v_s = stall_speed(&p, 100.0).unwrap();
        // V_s = √(2 m g cos 15° / (ρ S C_L,tot)), C_L,tot = 1.2716 with δe(15°) = −14.08°.
        assert!((v_s - 17.524).abs() < 2e-3, "{v_s}");
        assert!(straight(&p, v_s + 0.01, 100.0, 0.0).is_ok());
        let e = straight(&p, v_s - 0.01, 100.0, 0.0).unwrap_err();
        assert!(
            e.contains("it needs α beyond alpha_max_deg (15°); the stall speed at 100 m is 17.52 m/s"),
            "{e}"
        );
    }

    #[test]
    fn the_shipped_approach_airspeed_is_1_3_times_the_stall_speed_at_100_m() {
        // models/vehicles/aerosonde.ron writes 22.8 m/s, 1.3 V_s to its 0.1 m/s.
        let p = shipped_airframe();
        let want = 1.3 * stall_speed(&p, 100.0).unwrap();
        assert!(
            (p.approach_airspeed_mps - want).abs() <= 0.05,
            "{} vs {want}",
            p.approach_airspeed_mps
        );
        assert!(check_approach(&p).is_ok());
        let slow = AerosondeAirframeParams {
            approach_airspeed_mps: 17.0,
            ..p
        };
        assert_eq!(
            check_approach(&slow).unwrap_err(),
            "approach_airspeed_mps (17) must be above the level stall speed at sea level, 17.44 m/s (at alpha_max_deg \
             15°, from the mass, the wing and its lift)"
        );
    }

    #[test]
    fn a_steep_climb_needs_more_throttle_than_there_is() {
        let p = shipped_airframe();
        let climb = straight(&p, 25.0, 100.0, 10.0_f64.to_radians()).unwrap();
        assert!(climb.delta_t > straight(&p, 25.0, 100.0, 0.0).unwrap().delta_t);
        // The book's propeller is strong (≈ 790 N static at full throttle), so even
        // 45° climbs trim; a slow steep dive needs more brake than the idle
        // propeller's ½ ρ S_prop Va² (40 N at 18 m/s, against ≈ 85 N asked).
        assert!(straight(&p, 25.0, 100.0, 45.0_f64.to_radians()).is_ok());
        let e = straight(&p, 18.0, 100.0, (-45.0_f64).to_radians()).unwrap_err();
        assert!(e.contains("beyond what the throttle's [0, 1] gives"), "{e}");
    }
}

//! Forces and moments on the Aerosonde (Beard & McLain, *Small Unmanned Aircraft*,
//! 2012, ch. 4), in the body frame (x forward, y right, z down), without gravity.
//!
//! - **Air data**: Va = |v_r|, α = atan2(w_r, u_r), β = asin(v_r / Va) from the
//!   air-relative body velocity v_r = (u_r, v_r, w_r) (ch. 2, the wind triangle).
//! - **Lift** (eq. 4.9): C_L(α) = (1 − σ(α)) (C_L0 + C_Lα α) + σ(α) 2 sign(α) sin²α
//!   cos α, σ(α) = (1 + e^(−M(α−α0)) + e^(M(α+α0))) / ((1 + e^(−M(α−α0)))(1 +
//!   e^(M(α+α0)))): linear below α0, a flat plate beyond.
//! - **Drag** (eq. 4.11): C_D(α) = C_Dp + (C_L0 + C_Lα α)² / (π e AR), AR = b²/S.
//! - Lift and drag get their q and δe terms, F_lift = q̄ S (C_L(α) + C_Lq c q/(2Va) +
//!   C_Lδe δe), likewise F_drag, and turn into body axes: f_x = −F_drag cos α +
//!   F_lift sin α, f_z = −F_drag sin α − F_lift cos α.
//! - **Side force, rolling, pitching and yawing moments**: linear in β, the
//!   dimensionless rates and the surfaces.
//! - **Propeller, engine running** (the book's simple model, any δt ≥ 0, idle
//!   included): F_p = ½ ρ S_prop C_prop ((k_motor δt)² − Va²) along x, its torque
//!   neglected. Below δt = Va / k_motor it is negative: a powered propeller turning
//!   slower than the airspeed asks brakes (as the book's model does).
//! - **Propeller, engine cut** (stopped): the book's fit is for the powered
//!   propeller; at δt = 0 it would make the stopped propeller a solid disc
//!   (½ ρ S_prop Va², ≈ 64 N at 22.8 m/s). A stopped propeller's force is the drag
//!   of its blades instead: D = ½ ρ Va² C_D,blade A_blades along −(air-relative
//!   velocity), through the centre of gravity as the powered thrust (the moment
//!   of the hub's offset is neglected).
//! - **Atmosphere**: ISA troposphere density at the height (see [`isa_density`]).
//!
//! Every transcendental function goes through `shipland_framework::math`.

use crate::params::{AeroCoefficients, AerosondeAirframeParams};
use nalgebra::Vector3;
use shipland_framework::math;

/// Standard gravity, m/s² (components/CONVENTIONS.md).
pub(crate) const G: f64 = 9.80665;

/// ISA troposphere density at height `h_m` above sea level, clamped to [−1 000, 11 000] m:
/// ρ(h) = ρ0 (1 − L h / T0)^(g / (R L) − 1), ρ0 = 1.225 kg/m³, T0 = 288.15 K,
/// L = 0.0065 K/m, R = 287.05287 J/(kg K).
///
/// The formula and the constants of `shipland_aircraft::aero::isa_density`, copied so
/// that this crate (a plugin to be) depends on the framework alone; a test pins the
/// two equal bit for bit.
pub(crate) fn isa_density(h_m: f64) -> f64 {
    const RHO0: f64 = 1.225;
    const T0_K: f64 = 288.15;
    const LAPSE_K_M: f64 = 0.0065;
    const R_J_KG_K: f64 = 287.052_87;
    let h = h_m.clamp(-1_000.0, 11_000.0);
    let theta = 1.0 - LAPSE_K_M * h / T0_K;
    RHO0 * math::pow(theta, G / (R_J_KG_K * LAPSE_K_M) - 1.0)
}

/// Airspeed and the aerodynamic angles of an air-relative body velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct AirData {
    /// Airspeed Va, m/s.
    pub va: f64,
    /// Angle of attack α, rad.
    pub alpha: f64,
    /// Sideslip β, rad (positive: the air comes from the right).
    pub beta: f64,
}

/// Air data of the air-relative body velocity `v_r`; all zero at zero airspeed.
pub(crate) fn air_data(v_r: &Vector3<f64>) -> AirData {
    let va = math::sqrt(v_r.x * v_r.x + v_r.y * v_r.y + v_r.z * v_r.z);
    if va == 0.0 {
        return AirData {
            va,
            alpha: 0.0,
            beta: 0.0,
        };
    }
    AirData {
        va,
        alpha: math::atan2(v_r.z, v_r.x),
        beta: math::asin((v_r.y / va).clamp(-1.0, 1.0)),
    }
}

/// The deflections acting at one instant: elevator, aileron, rudder (rad) and
/// throttle, and whether the engine has been cut (then the throttle acts no more and
/// the propeller is stopped).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Controls {
    pub delta_e: f64,
    pub delta_a: f64,
    pub delta_r: f64,
    pub delta_t: f64,
    pub engine_stopped: bool,
}

/// Force and moment on the body, body frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Loads {
    /// Aerodynamic and propeller force, N.
    pub force: Vector3<f64>,
    /// Moment about the centre of gravity (ℓ, m, n), N m.
    pub moment: Vector3<f64>,
}

/// The blending σ(α) of eq. 4.9: 0 on the linear part, 1 on the flat-plate part.
pub(crate) fn blend(a: &AeroCoefficients, alpha: f64) -> f64 {
    let (m, a0) = (a.blend_m, a.blend_alpha_0);
    let e_minus = math::exp(-m * (alpha - a0));
    let e_plus = math::exp(m * (alpha + a0));
    (1.0 + e_minus + e_plus) / ((1.0 + e_minus) * (1.0 + e_plus))
}

/// C_L(α) of eq. 4.9 (without the q and δe terms).
pub(crate) fn lift_coefficient(a: &AeroCoefficients, alpha: f64) -> f64 {
    let s = blend(a, alpha);
    let sin_a = math::sin(alpha);
    let flat_plate = 2.0 * alpha.signum() * sin_a * sin_a * math::cos(alpha);
    (1.0 - s) * (a.cl_0 + a.cl_alpha * alpha) + s * flat_plate
}

/// C_D(α) of eq. 4.11 (without the q and δe terms).
pub(crate) fn drag_coefficient(p: &AerosondeAirframeParams, alpha: f64) -> f64 {
    let a = &p.aero;
    let aspect_ratio = p.span_m * p.span_m / p.wing_area_m2;
    let cl_linear = a.cl_0 + a.cl_alpha * alpha;
    a.cd_p + cl_linear * cl_linear / (math::PI * a.oswald_e * aspect_ratio)
}

/// Thrust of the propeller with the engine running, F_p = ½ ρ S_prop C_prop
/// ((k_motor δt)² − Va²), N, along body x.
pub(crate) fn thrust(p: &AerosondeAirframeParams, rho: f64, va: f64, delta_t: f64) -> f64 {
    let pr = &p.propeller;
    let slipstream = pr.k_motor_mps * delta_t;
    0.5 * rho * pr.area_m2 * pr.c_prop * (slipstream * slipstream - va * va)
}

/// Drag of the stopped propeller's blades, D = ½ ρ Va² C_D,blade A_blades, N (its
/// size; it acts along −(air-relative velocity)).
pub(crate) fn stopped_propeller_drag(p: &AerosondeAirframeParams, rho: f64, va: f64) -> f64 {
    let pr = &p.propeller;
    0.5 * rho * va * va * pr.cd_blade_stopped * pr.blade_area_m2
}

/// The propeller's force in body axes at air data `ad` and controls `u`: the book's
/// thrust along x with the engine running, the blades' drag along −(air-relative
/// velocity) = −Va (cos α cos β, sin β, sin α cos β) once it is cut.
pub(crate) fn propeller_force(p: &AerosondeAirframeParams, rho: f64, ad: &AirData, u: &Controls) -> Vector3<f64> {
    if !u.engine_stopped {
        return Vector3::new(thrust(p, rho, ad.va, u.delta_t), 0.0, 0.0);
    }
    let d = stopped_propeller_drag(p, rho, ad.va);
    let (sin_a, cos_a) = math::sin_cos(ad.alpha);
    let (sin_b, cos_b) = math::sin_cos(ad.beta);
    Vector3::new(-d * cos_a * cos_b, -d * sin_b, -d * sin_a * cos_b)
}

/// The body-axis force coefficients (C_X, C_Z) of lift and drag at `alpha`, dimensionless
/// pitch rate `q_hat` = q c/(2Va) and elevator `delta_e`.
pub(crate) fn longitudinal_coefficients(
    p: &AerosondeAirframeParams,
    alpha: f64,
    q_hat: f64,
    delta_e: f64,
) -> (f64, f64) {
    let a = &p.aero;
    let cl = lift_coefficient(a, alpha) + a.cl_q * q_hat + a.cl_delta_e * delta_e;
    let cd = drag_coefficient(p, alpha) + a.cd_q * q_hat + a.cd_delta_e * delta_e;
    let (sin_a, cos_a) = math::sin_cos(alpha);
    (-cd * cos_a + cl * sin_a, -cd * sin_a - cl * cos_a)
}

/// The pitching-moment coefficient C_m at `alpha`, `q_hat` and `delta_e`.
pub(crate) fn pitch_coefficient(a: &AeroCoefficients, alpha: f64, q_hat: f64, delta_e: f64) -> f64 {
    a.cm_0 + a.cm_alpha * alpha + a.cm_q * q_hat + a.cm_delta_e * delta_e
}

/// Forces and moments of the air and the propeller (ch. 4) at air data `ad`, body
/// rates `omega` = (p, q, r), controls `u` and density `rho`. `ad.va` must be positive
/// (the airframe refuses to fly below its airspeed floor).
pub(crate) fn loads(p: &AerosondeAirframeParams, rho: f64, ad: &AirData, omega: &Vector3<f64>, u: &Controls) -> Loads {
    let a = &p.aero;
    let (b, c) = (p.span_m, p.chord_m);
    let q_bar_s = 0.5 * rho * ad.va * ad.va * p.wing_area_m2;
    let half_over_va = 0.5 / ad.va;
    let (p_hat, q_hat, r_hat) = (
        omega.x * b * half_over_va,
        omega.y * c * half_over_va,
        omega.z * b * half_over_va,
    );
    let (cx, cz) = longitudinal_coefficients(p, ad.alpha, q_hat, u.delta_e);
    let cy = a.cy_0
        + a.cy_beta * ad.beta
        + a.cy_p * p_hat
        + a.cy_r * r_hat
        + a.cy_delta_a * u.delta_a
        + a.cy_delta_r * u.delta_r;
    let cell = a.cell_0
        + a.cell_beta * ad.beta
        + a.cell_p * p_hat
        + a.cell_r * r_hat
        + a.cell_delta_a * u.delta_a
        + a.cell_delta_r * u.delta_r;
    let cm = pitch_coefficient(a, ad.alpha, q_hat, u.delta_e);
    let cn = a.cn_0
        + a.cn_beta * ad.beta
        + a.cn_p * p_hat
        + a.cn_r * r_hat
        + a.cn_delta_a * u.delta_a
        + a.cn_delta_r * u.delta_r;
    Loads {
        force: Vector3::new(q_bar_s * cx, q_bar_s * cy, q_bar_s * cz) + propeller_force(p, rho, ad, u),
        moment: Vector3::new(q_bar_s * b * cell, q_bar_s * c * cm, q_bar_s * b * cn),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::shipped_airframe;

    #[test]
    fn the_density_is_the_aircraft_crate_s_bit_for_bit() {
        for h in [-2_000.0, -1_000.0, 0.0, 37.5, 100.0, 1_234.5, 11_000.0, 20_000.0] {
            assert_eq!(
                isa_density(h).to_bits(),
                shipland_aircraft::aero::isa_density(h).to_bits(),
                "{h} m"
            );
        }
    }

    #[test]
    fn the_lift_curve_is_linear_below_the_blend_and_a_flat_plate_beyond() {
        let p = shipped_airframe();
        let a = &p.aero;
        // At 5°, σ = e^(−50 (0.4712 − 0.0873)) ≈ 5e-9: the linear curve to 1e-8.
        let alpha = 5.0_f64.to_radians();
        let linear = a.cl_0 + a.cl_alpha * alpha;
        assert!((lift_coefficient(a, alpha) - linear).abs() < 1e-8);
        // At 45° the flat plate, 2 sin²α cos α = 0.7071, to e^(−50 · 0.31) = 2e-7.
        let alpha = 45.0_f64.to_radians();
        assert!((lift_coefficient(a, alpha) - 2.0 * 0.5 * math::cos(alpha)).abs() < 1e-6);
        // The blended curve peaks near 24° at C_L ≈ 1.63 (the reference data: ≈ 24°, C_L ≈ 1.6).
        let (cl_peak, alpha_peak) = (0..400)
            .map(|i| {
                let al = (i as f64 * 0.1).to_radians();
                (lift_coefficient(a, al), i as f64 * 0.1)
            })
            .fold((f64::MIN, 0.0), |best, x| if x.0 > best.0 { x } else { best });
        assert!((23.0..25.0).contains(&alpha_peak), "peak at {alpha_peak}°");
        assert!((cl_peak - 1.63).abs() < 0.01, "peak C_L {cl_peak}");
        // Odd beyond the blend: C_L(−α) = −(flat plate) for large α.
        let alpha = 60.0_f64.to_radians();
        assert!((lift_coefficient(a, -alpha) + lift_coefficient(a, alpha)).abs() < 1e-6);
    }

    #[test]
    fn the_quadratic_drag_has_its_minimum_at_zero_lift() {
        let p = shipped_airframe();
        let a = &p.aero;
        let alpha_zero_lift = -a.cl_0 / a.cl_alpha;
        assert!((drag_coefficient(&p, alpha_zero_lift) - a.cd_p).abs() < 1e-15);
        // AR = 2.8956² / 0.55 = 15.245, π e AR = 43.10: C_D(0) = 0.0437 + 0.28²/43.10.
        let want = 0.0437 + 0.28 * 0.28 / (math::PI * 0.9 * 2.8956 * 2.8956 / 0.55);
        assert!((drag_coefficient(&p, 0.0) - want).abs() < 1e-15);
    }

    #[test]
    fn the_propeller_gives_no_thrust_when_its_slipstream_equals_the_airspeed() {
        let p = shipped_airframe();
        assert_eq!(thrust(&p, 1.2, 25.0, 25.0 / 80.0), 0.0);
        // Static thrust at full throttle: ½ · 1.225 · 0.2027 · 80² = 794.6 N (the
        // book's model; see the module doc).
        assert!((thrust(&p, 1.225, 0.0, 1.0) - 0.5 * 1.225 * 0.2027 * 6400.0).abs() < 1e-9);
    }

    #[test]
    fn the_running_propeller_is_the_book_s_and_the_stopped_one_drags_with_its_blades() {
        let p = shipped_airframe();
        let rho = 1.225;
        // An air-relative velocity with α and β: the stopped blades' drag must point
        // straight against it.
        let v_r = Vector3::new(22.0, 1.5, 2.5);
        let ad = air_data(&v_r);
        // ½ ρ Va² C_D,blade A_blades: 1.2 and 0.0164 m² (models/vehicles/aerosonde.ron).
        let blades = 0.5 * rho * ad.va * ad.va * 1.2 * 0.0164;
        for delta_t in [0.0, 0.05, 0.3, 1.0] {
            let running = Controls {
                delta_e: 0.0,
                delta_a: 0.0,
                delta_r: 0.0,
                delta_t,
                engine_stopped: false,
            };
            // Engine running, idle included: the book's formula along body x, unchanged.
            let book = 0.5 * rho * 0.2027 * 1.0 * ((80.0 * delta_t) * (80.0 * delta_t) - ad.va * ad.va);
            let f = propeller_force(&p, rho, &ad, &running);
            assert!(
                (f.x - book).abs() < 1e-9 && f.y == 0.0 && f.z == 0.0,
                "δt {delta_t}: {f:?}"
            );
            // Engine cut: the blades' drag along −v_r, whatever the throttle still says.
            let stopped = Controls {
                engine_stopped: true,
                ..running
            };
            let f = propeller_force(&p, rho, &ad, &stopped);
            assert!((f + v_r * (blades / ad.va)).norm() < 1e-12, "δt {delta_t}: {f:?}");
        }
        // At 22.8 m/s: 6.27 N for the blades, where the book's formula at δt = 0 (the
        // solid disc, ½ ρ S_prop Va²) would brake with 64.5 N.
        let at = |va: f64| (stopped_propeller_drag(&p, rho, va), -thrust(&p, rho, va, 0.0));
        let (blades, disc) = at(22.8);
        assert!(
            (blades - 6.266).abs() < 1e-3 && (disc - 64.54).abs() < 1e-2,
            "{blades} {disc}"
        );
    }

    #[test]
    fn air_data_gives_the_angles_of_the_relative_wind() {
        let ad = air_data(&Vector3::new(24.0, 3.0, 2.0));
        assert!((ad.va - math::sqrt(24.0 * 24.0 + 9.0 + 4.0)).abs() < 1e-12);
        assert!((ad.alpha - math::atan2(2.0, 24.0)).abs() < 1e-15);
        assert!((ad.beta - math::asin(3.0 / ad.va)).abs() < 1e-15);
    }

    #[test]
    fn each_control_moves_its_own_axis_the_book_s_way() {
        // Positive δe pitches the nose down (C_mδe < 0), positive δa rolls right
        // (C_ℓδa > 0), positive δr yaws the nose left (C_nδr < 0): the book's signs.
        let p = shipped_airframe();
        let ad = AirData {
            va: 25.0,
            alpha: 0.05,
            beta: 0.0,
        };
        let w = Vector3::zeros();
        let at = |u: Controls| loads(&p, 1.2, &ad, &w, &u).moment;
        let zero = Controls {
            delta_e: 0.0,
            delta_a: 0.0,
            delta_r: 0.0,
            delta_t: 0.3,
            engine_stopped: false,
        };
        let m0 = at(zero);
        let d = 0.1;
        assert!(at(Controls { delta_e: d, ..zero }).y < m0.y);
        assert!(at(Controls { delta_a: d, ..zero }).x > m0.x);
        assert!(at(Controls { delta_r: d, ..zero }).z < m0.z);
    }
}

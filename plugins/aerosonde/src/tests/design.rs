//! The book's linear models of the airframe (Beard & McLain, ch. 5) at a trim, and
//! the autopilot design of its chapter 6 from them: what the shipped gains of
//! section `autopilot` of `models/vehicles/aerosonde.ron` were computed with, and what the mode
//! checks compare the nonlinear model against.
//!
//! - Transfer-function coefficients (ch. 5): roll φ/δa = a_φ2 / (s (s + a_φ1)), pitch
//!   θ/δe = a_θ3 / (s² + a_θ1 s + a_θ2), airspeed V/δt = a_V2 / (s + a_V1) (with the
//!   book's linear drag C_D0 + C_Dα α).
//! - State-space models: longitudinal (u, w, q, θ) and lateral (v, p, r, φ) from the
//!   stability derivatives of the book's tables 5.1 and 5.2, at a wings-level trim
//!   with zero rates.

use crate::forces::{self, G};
use crate::params::AerosondeAirframeParams;
use crate::trim::{self, Trim};
use nalgebra::{Matrix4, Vector4};
use shipland_framework::math;

/// The design point: the shipped cruise, 25 m/s at 100 m.
pub(crate) const DESIGN_AIRSPEED_MPS: f64 = 25.0;
pub(crate) const DESIGN_HEIGHT_M: f64 = 100.0;

/// The airframe linearised at a trim.
pub(crate) struct Linear {
    pub trim: Trim,
    pub va: f64,
    pub a_phi1: f64,
    pub a_phi2: f64,
    pub a_theta1: f64,
    pub a_theta2: f64,
    pub a_theta3: f64,
    pub a_v1: f64,
    pub a_v2: f64,
    /// The book's lag of the flight path behind the pitch, T = 2 m / (ρ Va S C_Lα).
    pub path_lag_s: f64,
    /// Longitudinal (u, w, q, θ), the book's table 5.2.
    pub a_lon: Matrix4<f64>,
    /// Lateral (v, p, r, φ), the book's table 5.1; `b_lat_rudder` its δr column.
    pub a_lat: Matrix4<f64>,
    pub b_lat_rudder: Vector4<f64>,
}

/// The inertia Γ's (ch. 3) of `p`: (Γ1 … Γ8).
fn gammas(p: &AerosondeAirframeParams) -> [f64; 8] {
    crate::rigid_body::Inertia::new(p).unwrap().g
}

pub(crate) fn linearise(p: &AerosondeAirframeParams, va: f64, h_m: f64) -> Linear {
    let t = trim::straight(p, va, h_m, 0.0).unwrap();
    let a = &p.aero;
    let (m, s, b, c, jy) = (p.mass_kg, p.wing_area_m2, p.span_m, p.chord_m, p.jy_kg_m2);
    let rho = forces::isa_density(h_m);
    let [_, _, g3, g4, _, _, _, g8] = gammas(p);
    // Roll: C_p = Γ3 C_ℓ + Γ4 C_n.
    let cp = |cell: f64, cn: f64| g3 * cell + g4 * cn;
    let cr = |cell: f64, cn: f64| g4 * cell + g8 * cn;
    let q_bar_sb = 0.5 * rho * va * va * s * b;
    let a_phi1 = -q_bar_sb * cp(a.cell_p, a.cn_p) * b / (2.0 * va);
    let a_phi2 = q_bar_sb * cp(a.cell_delta_a, a.cn_delta_a);
    let k_theta = rho * va * va * c * s / (2.0 * jy);
    let a_theta1 = -k_theta * a.cm_q * c / (2.0 * va);
    let a_theta2 = -k_theta * a.cm_alpha;
    let a_theta3 = k_theta * a.cm_delta_e;
    let pr = &p.propeller;
    let a_v1 = rho * va * s / m * (a.cd_0 + a.cd_alpha * t.alpha + a.cd_delta_e * t.delta_e)
        + rho * pr.area_m2 * pr.c_prop * va / m;
    let a_v2 = rho * pr.area_m2 * pr.c_prop * pr.k_motor_mps * pr.k_motor_mps * t.delta_t / m;
    // Longitudinal stability derivatives (table 5.2), q* = 0, linear drag.
    let (sa, ca) = math::sin_cos(t.alpha);
    let (u, w) = (va * ca, va * sa);
    let cx = |cd: f64, cl: f64| -cd * ca + cl * sa;
    let cz = |cd: f64, cl: f64| -cd * sa - cl * ca;
    let (cx0, cxa, cxq, cxde) = (
        cx(a.cd_0, a.cl_0),
        cx(a.cd_alpha, a.cl_alpha),
        cx(a.cd_q, a.cl_q),
        cx(a.cd_delta_e, a.cl_delta_e),
    );
    let (cz0, cza, czq, czde) = (
        cz(a.cd_0, a.cl_0),
        cz(a.cd_alpha, a.cl_alpha),
        cz(a.cd_q, a.cl_q),
        cz(a.cd_delta_e, a.cl_delta_e),
    );
    let prop = rho * pr.area_m2 * pr.c_prop / m;
    let x_sum = cx0 + cxa * t.alpha + cxde * t.delta_e;
    let z_sum = cz0 + cza * t.alpha + czde * t.delta_e;
    let m_sum = a.cm_0 + a.cm_alpha * t.alpha + a.cm_delta_e * t.delta_e;
    let x_u = u * rho * s / m * x_sum - rho * s * w * cxa / (2.0 * m) - prop * u;
    let x_w = w * rho * s / m * x_sum + rho * s * cxa * u / (2.0 * m) - prop * w;
    let x_q = -w + rho * va * s * cxq * c / (4.0 * m);
    let z_u = u * rho * s / m * z_sum - rho * s * cza * w / (2.0 * m);
    let z_w = w * rho * s / m * z_sum + rho * s * cza * u / (2.0 * m);
    let z_q = u + rho * va * s * czq * c / (4.0 * m);
    let m_u = u * rho * s * c / jy * m_sum - rho * s * c * a.cm_alpha * w / (2.0 * jy);
    let m_w = w * rho * s * c / jy * m_sum + rho * s * c * a.cm_alpha * u / (2.0 * jy);
    let m_q = rho * va * s * c * c * a.cm_q / (4.0 * jy);
    let (st, ct) = math::sin_cos(t.theta);
    let a_lon = Matrix4::new(
        x_u,
        x_w,
        x_q,
        -G * ct, //
        z_u,
        z_w,
        z_q,
        -G * st, //
        m_u,
        m_w,
        m_q,
        0.0, //
        0.0,
        0.0,
        1.0,
        0.0,
    );
    // Lateral stability derivatives (table 5.1) at v* = p* = q* = r* = 0, φ* = 0.
    let y_v = rho * s * va * a.cy_beta / (2.0 * m);
    let l_v = rho * s * b * va * cp(a.cell_beta, a.cn_beta) / 2.0;
    let n_v = rho * s * b * va * cr(a.cell_beta, a.cn_beta) / 2.0;
    let k = rho * va * s * b * b / 4.0;
    let (l_p, l_r) = (k * cp(a.cell_p, a.cn_p), k * cp(a.cell_r, a.cn_r));
    let (n_p, n_r) = (k * cr(a.cell_p, a.cn_p), k * cr(a.cell_r, a.cn_r));
    let a_lat = Matrix4::new(
        y_v,
        w,
        -u,
        G * ct, //
        l_v,
        l_p,
        l_r,
        0.0, //
        n_v,
        n_p,
        n_r,
        0.0, //
        0.0,
        1.0,
        st / ct,
        0.0,
    );
    let kd = 0.5 * rho * va * va * s;
    let b_lat_rudder = Vector4::new(
        kd * a.cy_delta_r / m,
        kd * b * cp(a.cell_delta_r, a.cn_delta_r),
        kd * b * cr(a.cell_delta_r, a.cn_delta_r),
        0.0,
    );
    Linear {
        trim: t,
        va,
        a_phi1,
        a_phi2,
        a_theta1,
        a_theta2,
        a_theta3,
        a_v1,
        a_v2,
        path_lag_s: 2.0 * m / (rho * va * s * a.cl_alpha),
        a_lon,
        a_lat,
        b_lat_rudder,
    }
}

/// An oscillatory mode: natural frequency ω_n [rad/s] and damping ratio ζ.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Mode {
    pub omega_n: f64,
    pub zeta: f64,
}

/// The oscillatory modes of `a`, by increasing frequency.
pub(crate) fn oscillatory_modes(a: &Matrix4<f64>) -> Vec<Mode> {
    let mut modes: Vec<Mode> = a
        .complex_eigenvalues()
        .iter()
        .filter(|z| z.im > 1e-9)
        .map(|z| {
            let omega_n = z.norm();
            Mode {
                omega_n,
                zeta: -z.re / omega_n,
            }
        })
        .collect();
    modes.sort_by(|x, y| x.omega_n.total_cmp(&y.omega_n));
    modes
}

/// The design choices of each loop.
pub(crate) struct Choices {
    /// Roll: the bank error that gives full aileron, e_φ,max [rad], and ζ_φ.
    pub e_phi_max: f64,
    pub zeta_phi: f64,
    /// Pitch: the pitch error that gives full elevator, e_θ,max [rad], ζ_θ, and the
    /// integrator's zero [rad/s].
    pub e_theta_max: f64,
    pub zeta_theta: f64,
    pub pitch_integral_zero: f64,
    /// Climb rate: ω_h [rad/s], ζ_h.
    pub omega_h: f64,
    pub zeta_h: f64,
    /// Airspeed: ω_V [rad/s], ζ_V.
    pub omega_v: f64,
    pub zeta_v: f64,
    /// Surface limit δ_max [rad].
    pub delta_max: f64,
}

/// The shipped design (see section `autopilot` of `models/vehicles/aerosonde.ron`).
pub(crate) fn shipped_choices() -> Choices {
    Choices {
        e_phi_max: 30.0_f64.to_radians(),
        zeta_phi: 1.0,
        e_theta_max: 10.0_f64.to_radians(),
        zeta_theta: 0.8,
        pitch_integral_zero: 3.0,
        omega_h: 0.7,
        zeta_h: 1.0,
        omega_v: 1.0,
        zeta_v: 1.0,
        delta_max: 25.0_f64.to_radians(),
    }
}

/// The gains of the book's method (ch. 6) for `l` and choices `c`.
pub(crate) struct Gains {
    pub roll_kp: f64,
    pub roll_kd: f64,
    pub omega_phi: f64,
    pub pitch_kp: f64,
    pub pitch_kd: f64,
    pub pitch_ki: f64,
    pub omega_theta: f64,
    pub altitude_kp: f64,
    pub altitude_ki: f64,
    pub airspeed_kp: f64,
    pub airspeed_ki: f64,
    pub throttle_per_climb_rate: f64,
}

pub(crate) fn gains(l: &Linear, c: &Choices) -> Gains {
    let roll_kp = c.delta_max / c.e_phi_max * l.a_phi2.signum();
    let omega_phi = math::sqrt(l.a_phi2.abs() * roll_kp.abs());
    let roll_kd = (2.0 * c.zeta_phi * omega_phi - l.a_phi1) / l.a_phi2;
    let pitch_kp = c.delta_max / c.e_theta_max * l.a_theta3.signum();
    let omega_theta = math::sqrt(l.a_theta2 + pitch_kp * l.a_theta3);
    let pitch_kd = (2.0 * c.zeta_theta * omega_theta - l.a_theta1) / l.a_theta3;
    // With the pitch integrator the pitch loop's DC gain is 1 (the book's K_θDC of
    // the PD alone is a_θ3 k_pθ / (a_θ2 + a_θ3 k_pθ) = 0.77 here).
    let altitude_kp = 2.0 * c.zeta_h * c.omega_h / l.va;
    let altitude_ki = c.omega_h * c.omega_h / l.va;
    let airspeed_kp = (2.0 * c.zeta_v * c.omega_v - l.a_v1) / l.a_v2;
    let airspeed_ki = c.omega_v * c.omega_v / l.a_v2;
    // V̇ = … + a_V2 δt − g cos(θ − α) γ: the throttle that holds V in a climb at c.
    let throttle_per_climb_rate = G * math::cos(l.trim.theta - l.trim.alpha) / (l.va * l.a_v2);
    Gains {
        roll_kp,
        roll_kd,
        omega_phi,
        pitch_kp,
        pitch_kd,
        pitch_ki: pitch_kp * c.pitch_integral_zero,
        omega_theta,
        altitude_kp,
        altitude_ki,
        airspeed_kp,
        airspeed_ki,
        throttle_per_climb_rate,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::{shipped_airframe, shipped_autopilot};

    #[test]
    fn the_shipped_gains_are_the_book_s_design_for_the_shipped_airframe() {
        let p = shipped_airframe();
        let l = linearise(&p, DESIGN_AIRSPEED_MPS, DESIGN_HEIGHT_M);
        // The coefficients, as the parameter file quotes them.
        let quoted = [
            (l.a_phi1, 11.08),
            (l.a_phi2, 62.23),
            (l.a_theta1, 0.4772),
            (l.a_theta2, 13.26),
            (l.a_theta3, -17.45),
            (l.a_v1, 0.5257),
            (l.a_v2, 38.92),
            (l.path_lag_s, 0.4692),
        ];
        for (i, (got, want)) in quoted.iter().enumerate() {
            assert!((got / want - 1.0).abs() < 5e-4, "coefficient {i}: {got} vs {want}");
        }
        let g = gains(&l, &shipped_choices());
        let ap = shipped_autopilot();
        let pinned = [
            ("roll_kp", g.roll_kp, ap.roll_kp),
            ("roll_kd_s", g.roll_kd, ap.roll_kd_s),
            ("pitch_kp", g.pitch_kp, ap.pitch_kp),
            ("pitch_kd_s", g.pitch_kd, ap.pitch_kd_s),
            ("pitch_ki_per_s", g.pitch_ki, ap.pitch_ki_per_s),
            ("altitude_kp_rad_m", g.altitude_kp, ap.altitude_kp_rad_m),
            ("altitude_ki_rad_m_s", g.altitude_ki, ap.altitude_ki_rad_m_s),
            ("airspeed_kp_s_m", g.airspeed_kp, ap.airspeed_kp_s_m),
            ("airspeed_ki_per_m", g.airspeed_ki, ap.airspeed_ki_per_m),
            (
                "throttle_per_climb_rate_s_m",
                g.throttle_per_climb_rate,
                ap.throttle_per_climb_rate_s_m,
            ),
            ("path_lag_s", l.path_lag_s, ap.path_lag_s),
        ];
        for (name, design, file) in pinned {
            assert!(
                (file / design - 1.0).abs() < 1e-3,
                "{name}: the file says {file}, the design gives {design}"
            );
        }
        // Bandwidth separation (the book's 5–15): roll 7.2 rad/s over the turn
        // reference's 1/τ; pitch 7.5 rad/s over the climb-rate loop's 0.7 rad/s.
        assert!((g.omega_phi - 7.20).abs() < 0.01 && (g.omega_theta - 7.54).abs() < 0.01);
        let w_h = g.omega_theta / shipped_choices().omega_h;
        assert!((5.0..=15.0).contains(&w_h), "W_h = {w_h}");
        assert!((5.0..=15.0).contains(&(g.omega_phi * ap.turn_tau_s)));
    }

    #[test]
    fn the_rudder_s_small_yaw_damper_raises_the_dutch_roll_damping() {
        // The book's lateral model: the Dutch roll alone is damped ζ ≈ 0.39 at 9.6 rad/s;
        // the shipped yaw damper (k_r 0.15, its washout far below the mode) gives ≈ 0.47.
        let p = shipped_airframe();
        let l = linearise(&p, DESIGN_AIRSPEED_MPS, DESIGN_HEIGHT_M);
        let dutch = |k_r: f64| {
            let mut a = l.a_lat;
            a.set_column(2, &(a.column(2) + l.b_lat_rudder * k_r));
            oscillatory_modes(&a)[0]
        };
        let open = dutch(0.0);
        assert!(
            (open.omega_n - 9.58).abs() < 0.02 && (open.zeta - 0.389).abs() < 0.002,
            "{open:?}"
        );
        let damped = dutch(shipped_autopilot().yaw_damper_gain_s);
        assert!((damped.zeta - 0.47).abs() < 0.005, "{damped:?}");
    }
}

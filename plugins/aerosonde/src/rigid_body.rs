//! The rigid-body equations of motion (Beard & McLain, *Small Unmanned Aircraft*,
//! 2012, ch. 3) with the attitude as a unit quaternion, and the frames at the ports.
//!
//! Internally the book's frames: position in north-east-down (NED), the body frame x
//! forward, y right, z down. The quaternion e = (e0, e1, e2, e3) rotates body
//! vectors into NED (v_ned = R(e) v_body, R = R_z(ψ) R_y(θ) R_x(φ)). The state
//! vector is
//!
//! ```text
//! x = (p_n, p_e, p_d,  u, v, w,  e0, e1, e2, e3,  p, q, r)
//! ṗ_ned = R v_b                                  (v_b: inertial velocity, body axes)
//! v̇_b  = −ω × v_b + f / m + Rᵀ (0, 0, g)         (f: air and propeller)
//! ė    = ½ e ⊗ (0, ω)
//! ṗ = Γ1 p q − Γ2 q r + Γ3 ℓ + Γ4 n,   q̇ = Γ5 p r − Γ6 (p² − r²) + m / J_y,
//! ṙ = Γ7 p q − Γ1 q r + Γ4 ℓ + Γ8 n
//! ```
//!
//! with the book's Γ's of J_x, J_y, J_z, J_xz. The air-relative velocity is v_b −
//! Rᵀ W_ned, W the wind held over the step. The ports are in {U} (East-North-Up):
//! [`ned_to_u`] and [`u_to_ned`] swap the horizontal axes and flip the vertical one;
//! the yaw port is the heading μ counter-clockwise from East, μ = π/2 − ψ.
//!
//! Rotations are built from `shipland_framework::math` (nalgebra's quaternion and
//! matrix products are plain arithmetic; its Euler-angle helpers, which call the
//! platform's trigonometry, are not used).

use crate::forces::{self, Controls, G};
use crate::params::AerosondeAirframeParams;
use nalgebra::{Quaternion, Rotation3, UnitQuaternion, Vector3};
use shipland_framework::component::Vec3;
use shipland_framework::math;

/// Length of the state vector.
pub(crate) const N: usize = 13;
/// The state vector (see the module doc).
pub(crate) type State = [f64; N];

/// Index of p_n, the first of the position.
pub(crate) const POS: usize = 0;
/// Index of u, the first of the body velocity.
pub(crate) const VEL: usize = 3;
/// Index of e0, the first of the quaternion.
pub(crate) const QUAT: usize = 6;
/// Index of p, the first of the body rates.
pub(crate) const RATE: usize = 10;

/// The inertia terms of the rotational equations (the book's Γ's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Inertia {
    pub jy: f64,
    pub g: [f64; 8],
}

impl Inertia {
    /// The Γ's of the inertia tensor; refused unless J_x J_z − J_xz² > 0.
    pub(crate) fn new(p: &AerosondeAirframeParams) -> Result<Inertia, String> {
        let (jx, jy, jz, jxz) = (p.jx_kg_m2, p.jy_kg_m2, p.jz_kg_m2, p.jxz_kg_m2);
        let gamma = jx * jz - jxz * jxz;
        if gamma.is_nan() || gamma <= 0.0 {
            return Err(format!(
                "jx_kg_m2 · jz_kg_m2 − jxz_kg_m2² must be positive (got {jx} · {jz} − {jxz}² = {gamma}): the \
                 inertia tensor of a rigid body is positive definite"
            ));
        }
        Ok(Inertia {
            jy,
            g: [
                jxz * (jx - jy + jz) / gamma,
                (jz * (jz - jy) + jxz * jxz) / gamma,
                jz / gamma,
                jxz / gamma,
                (jz - jx) / jy,
                jxz / jy,
                ((jx - jy) * jx + jxz * jxz) / gamma,
                jx / gamma,
            ],
        })
    }

    /// ω̇ for body rates `w` = (p, q, r) under moment `m` = (ℓ, m, n).
    pub(crate) fn omega_dot(&self, w: &Vector3<f64>, m: &Vector3<f64>) -> Vector3<f64> {
        let [g1, g2, g3, g4, g5, g6, g7, g8] = self.g;
        let (p, q, r) = (w.x, w.y, w.z);
        Vector3::new(
            g1 * p * q - g2 * q * r + g3 * m.x + g4 * m.z,
            g5 * p * r - g6 * (p * p - r * r) + m.y / self.jy,
            g7 * p * q - g1 * q * r + g4 * m.x + g8 * m.z,
        )
    }
}

/// The quaternion of state `x`, normalised.
pub(crate) fn attitude(x: &State) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(Quaternion::new(x[QUAT], x[QUAT + 1], x[QUAT + 2], x[QUAT + 3]))
}

/// The body velocity (u, v, w) of state `x`.
pub(crate) fn body_velocity(x: &State) -> Vector3<f64> {
    Vector3::new(x[VEL], x[VEL + 1], x[VEL + 2])
}

/// The body rates (p, q, r) of state `x`.
pub(crate) fn body_rates(x: &State) -> Vector3<f64> {
    Vector3::new(x[RATE], x[RATE + 1], x[RATE + 2])
}

/// The quaternion of roll `phi`, pitch `theta`, yaw `psi` (NED, ψ clockwise from
/// North), R = R_z(ψ) R_y(θ) R_x(φ), from half-angle sines and cosines.
pub(crate) fn quaternion_of_euler(phi: f64, theta: f64, psi: f64) -> UnitQuaternion<f64> {
    let (sp, cp) = math::sin_cos(0.5 * phi);
    let (st, ct) = math::sin_cos(0.5 * theta);
    let (ss, cs) = math::sin_cos(0.5 * psi);
    UnitQuaternion::new_normalize(Quaternion::new(
        cp * ct * cs + sp * st * ss,
        sp * ct * cs - cp * st * ss,
        cp * st * cs + sp * ct * ss,
        cp * ct * ss - sp * st * cs,
    ))
}

/// Roll φ, pitch θ, yaw ψ (NED, clockwise from North) of the body-to-NED rotation `r`.
pub(crate) fn euler_of(r: &Rotation3<f64>) -> (f64, f64, f64) {
    let m = r.matrix();
    let phi = math::atan2(m[(2, 1)], m[(2, 2)]);
    let theta = math::asin((-m[(2, 0)]).clamp(-1.0, 1.0));
    let psi = math::atan2(m[(1, 0)], m[(0, 0)]);
    (phi, theta, psi)
}

/// A NED vector in {U} (East, North, Up).
pub(crate) fn ned_to_u(v: &Vector3<f64>) -> Vec3 {
    [v.y, v.x, -v.z]
}

/// A {U} vector in NED.
pub(crate) fn u_to_ned(v: Vec3) -> Vector3<f64> {
    Vector3::new(v[1], v[0], -v[2])
}

/// The heading μ of {U} (counter-clockwise from East) of a NED yaw ψ, wrapped to (−π, π].
pub(crate) fn heading_of_yaw(psi: f64) -> f64 {
    math::wrap_pi(math::FRAC_PI_2 - psi)
}

/// The held inputs of one step: the surfaces and throttle where the servos are, and
/// the wind in NED.
pub(crate) struct Held {
    pub controls: Controls,
    pub wind_ned: Vector3<f64>,
}

/// The rigid body and its loads: what the equations of motion need.
pub(crate) struct Body<'a> {
    pub p: &'a AerosondeAirframeParams,
    pub inertia: Inertia,
}

impl Body<'_> {
    /// ẋ at `x` under `held`.
    pub(crate) fn derivative(&self, x: &State, held: &Held) -> State {
        let e = Quaternion::new(x[QUAT], x[QUAT + 1], x[QUAT + 2], x[QUAT + 3]);
        let r = attitude(x).to_rotation_matrix();
        let v = body_velocity(x);
        let w = body_rates(x);
        let v_air = v - r.inverse_transform_vector(&held.wind_ned);
        let ad = forces::air_data(&v_air);
        let rho = forces::isa_density(-x[POS + 2]);
        let loads = forces::loads(self.p, rho, &ad, &w, &held.controls);
        let gravity = r.inverse_transform_vector(&Vector3::new(0.0, 0.0, G));
        let p_dot = r * v;
        let v_dot = -w.cross(&v) + loads.force / self.p.mass_kg + gravity;
        let e_dot = e * Quaternion::from_imag(w) * 0.5;
        let w_dot = self.inertia.omega_dot(&w, &loads.moment);
        [
            p_dot.x, p_dot.y, p_dot.z, v_dot.x, v_dot.y, v_dot.z, e_dot.w, e_dot.i, e_dot.j, e_dot.k, w_dot.x, w_dot.y,
            w_dot.z,
        ]
    }

    /// One classic RK4 step of length `h` under `held`, the quaternion renormalised.
    pub(crate) fn rk4(&self, x: &State, held: &Held, h: f64) -> State {
        let shifted = |k: &State, c: f64| -> State { std::array::from_fn(|i| x[i] + c * k[i]) };
        let k1 = self.derivative(x, held);
        let k2 = self.derivative(&shifted(&k1, 0.5 * h), held);
        let k3 = self.derivative(&shifted(&k2, 0.5 * h), held);
        let k4 = self.derivative(&shifted(&k3, h), held);
        let mut next: State = std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        let e = attitude(&next);
        next[QUAT..QUAT + 4].copy_from_slice(&[e.w, e.i, e.j, e.k]);
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rot(axis: usize, a: f64) -> nalgebra::Matrix3<f64> {
        let (s, c) = math::sin_cos(a);
        match axis {
            0 => nalgebra::Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
            1 => nalgebra::Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
            _ => nalgebra::Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
        }
    }

    #[test]
    fn the_quaternion_of_euler_angles_is_rz_ry_rx_and_back() {
        for (phi, theta, psi) in [(0.3, -0.2, 2.5), (-1.0, 0.7, -0.4), (0.0, 0.0, 3.0)] {
            let q = quaternion_of_euler(phi, theta, psi);
            let want = rot(2, psi) * rot(1, theta) * rot(0, phi);
            let got = q.to_rotation_matrix();
            assert!((got.matrix() - want).amax() < 1e-15, "{got} vs {want}");
            let (a, b, c) = euler_of(&got);
            assert!((a - phi).abs() < 1e-14 && (b - theta).abs() < 1e-14 && (c - psi).abs() < 1e-14);
        }
    }

    #[test]
    fn the_frames_at_the_ports_are_east_north_up_and_mu_counter_clockwise_from_east() {
        // Flying North (ψ = 0) is μ = 90°; East (ψ = 90°) is μ = 0.
        assert!((heading_of_yaw(0.0) - math::FRAC_PI_2).abs() < 1e-15);
        assert!(heading_of_yaw(math::FRAC_PI_2).abs() < 1e-15);
        let v = Vector3::new(1.0, 2.0, 3.0); // 1 North, 2 East, 3 down
        assert_eq!(ned_to_u(&v), [2.0, 1.0, -3.0]);
        assert_eq!(u_to_ned(ned_to_u(&v)), v);
    }

    #[test]
    fn a_torque_free_symmetric_top_keeps_its_angular_momentum() {
        // Pure rotation, no loads: with J_xz = 0 the Γ's reduce to Euler's equations,
        // and the angular momentum J ω keeps its size (here checked through the
        // rotational equations alone, integrated by RK4 at 1 ms for 2 s).
        let mut p = crate::tests::shipped_airframe();
        p.jxz_kg_m2 = 0.0;
        let inertia = Inertia::new(&p).unwrap();
        let j = Vector3::new(p.jx_kg_m2, p.jy_kg_m2, p.jz_kg_m2);
        let mut w = Vector3::new(1.0, 0.5, -0.3);
        let size = |w: &Vector3<f64>| w.component_mul(&j).norm();
        let h0 = size(&w);
        let e0 = w.component_mul(&j).dot(&w);
        let zero = Vector3::zeros();
        let f = |w: &Vector3<f64>| inertia.omega_dot(w, &zero);
        for _ in 0..2000 {
            let h = 1e-3;
            let k1 = f(&w);
            let k2 = f(&(w + k1 * (0.5 * h)));
            let k3 = f(&(w + k2 * (0.5 * h)));
            let k4 = f(&(w + k3 * h));
            w += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        assert!((size(&w) / h0 - 1.0).abs() < 1e-10, "|Jω| drifted");
        assert!((w.component_mul(&j).dot(&w) / e0 - 1.0).abs() < 1e-10, "energy drifted");
    }

    #[test]
    fn an_inertia_that_is_not_positive_definite_is_refused() {
        let mut p = crate::tests::shipped_airframe();
        p.jxz_kg_m2 = 2.0;
        let e = Inertia::new(&p).unwrap_err();
        assert!(
            e.starts_with("jx_kg_m2 · jz_kg_m2 − jxz_kg_m2² must be positive"),
            "{e}"
        );
    }
}

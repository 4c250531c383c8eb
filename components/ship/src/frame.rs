//! The ship's axes {S} and their attitude in {U}.
//!
//! {S}: origin at the centre of gravity, x forward (bow), y to port, z up. With
//! CONVENTIONS.md's angles — yaw ψ from East counter-clockwise, pitch θ positive
//! bow up, roll φ positive starboard side down — a vector v_S in {S} is in {U}
//!
//! ```text
//! v_U = R(φ, θ, ψ) v_S,   R = Rz(ψ) · Ry(−θ) · Rx(φ)
//! ```
//!
//! (yaw, then pitch, then roll, about the axes as they have turned). Rx(φ) turns
//! port (+y) toward up, so the starboard side goes down; Ry(−θ) turns forward (+x)
//! toward up, so the bow rises.
//!
//! The rotation is a `nalgebra::Rotation3` whose matrix is written out from
//! `shipland_framework::math::sin_cos` (pure-Rust libm), not built by
//! `Rotation3::from_euler_angles`: that one has another convention and calls the
//! platform's sine and cosine, and records must not depend on the machine.

use nalgebra::{Matrix3, Rotation3};
use shipland_framework::math;

/// R(φ, θ, ψ), the rotation {S} → {U}, for `roll` φ, `pitch` θ, `yaw` ψ \[rad\]
/// (module doc).
pub fn attitude(roll: f64, pitch: f64, yaw: f64) -> Rotation3<f64> {
    let (sf, cf) = math::sin_cos(roll);
    let (st, ct) = math::sin_cos(pitch);
    let (sp, cp) = math::sin_cos(yaw);
    // Rz(ψ) Ry(−θ) Rx(φ), multiplied out (row by row); Ry(−θ) = [[cθ, 0, −sθ], [0, 1, 0], [sθ, 0, cθ]].
    #[rustfmt::skip]
    let m = Matrix3::new(
        cp * ct, -sp * cf - cp * st * sf, sp * sf - cp * st * cf,
        sp * ct, cp * cf - sp * st * sf, -cp * sf - sp * st * cf,
        st, ct * sf, ct * cf,
    );
    // Orthonormal with determinant +1 by construction (a product of three rotations).
    Rotation3::from_matrix_unchecked(m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn close(a: Vector3<f64>, b: Vector3<f64>) -> bool {
        (a - b).amax() < 1e-15
    }

    /// A rotation by `angle` about the unit `axis`, written out from math::sin_cos.
    fn about(axis: Vector3<f64>, angle: f64) -> Rotation3<f64> {
        let (s, c) = math::sin_cos(angle);
        let k = axis.cross_matrix();
        Rotation3::from_matrix_unchecked(Matrix3::identity() + k * s + k * k * (1.0 - c))
    }

    #[test]
    fn each_angle_turns_the_way_the_conventions_say() {
        let r = 0.1f64;
        // Yaw: the bow of a ship on course ψ points along (cos ψ, sin ψ).
        let yawed = attitude(0.0, 0.0, r);
        assert!(close(
            yawed * Vector3::x(),
            Vector3::new(math::cos(r), math::sin(r), 0.0)
        ));
        // Pitch bow up: the bow point rises.
        let pitched = attitude(0.0, r, 0.0) * Vector3::x();
        assert!(pitched.z > 0.0 && (pitched.z - math::sin(r)).abs() < 1e-15);
        // Roll starboard down: a point on the starboard side (−y) goes down.
        let rolled = attitude(r, 0.0, 0.0) * -Vector3::y();
        assert!(rolled.z < 0.0 && (rolled.z + math::sin(r)).abs() < 1e-15);
    }

    #[test]
    fn it_is_a_rotation_and_composes_in_yaw_pitch_roll_order() {
        let a = attitude(0.3, -0.2, 2.0);
        // Orthonormal: Rᵀ R = I, and right-handed: det R = +1.
        let m = a.matrix();
        assert!((m.transpose() * m - Matrix3::identity()).amax() < 1e-15);
        assert!((m.determinant() - 1.0).abs() < 1e-15);
        // Rz(ψ) Ry(−θ) Rx(φ) applied one by one.
        let v = Vector3::new(1.0, 2.0, 3.0);
        let rx = attitude(0.3, 0.0, 0.0) * v;
        let ry = attitude(0.0, -0.2, 0.0) * rx;
        let rz = attitude(0.0, 0.0, 2.0) * ry;
        let all = a * v;
        assert!((all - rz).amax() < 1e-14, "{all:?} vs {rz:?}");
        // And each factor is the rotation about its axis: yaw about z, pitch bow up
        // about −y (starboard), roll about x.
        let composed = about(Vector3::z(), 2.0) * about(-Vector3::y(), -0.2) * about(Vector3::x(), 0.3);
        assert!((composed.matrix() - m).amax() < 1e-15);
    }
}

//! The geometry of the glideslope and of path following (Kaminer et al.,
//! *Cooperative Control of Small UAVs for Naval Applications*, sections III and IV),
//! as plain functions of vectors: no state, no time.
//!
//! Order of use: [`glideslope_from_heading`] builds the stabilised line from the
//! net's centre and heading; [`SerretFrenet::along`] gives the frame {F} of any
//! straight line; [`SerretFrenet::errors`] resolves a position and a velocity
//! relative to the line in {F}.
//!
//! Frames and signs (components/CONVENTIONS.md): {U} x East, y North, z Up; the
//! ship's heading ψ from East counter-clockwise. The net's normal n̂ points aft,
//! against the ship's motion, so for a ship on heading ψ, n̂ = −(cos ψ, sin ψ, 0).
//!
//! Vectors are `nalgebra::Vector3<f64>`; the ports' `Vec3` arrays convert to and
//! from them at the components' boundary (`Vector3::from(a)`, `v.into()`).

use nalgebra::Vector3;
use shipland_framework::math;

/// `a / ‖a‖`, or `None` for a vector too short to have a direction (or not finite).
pub fn unit(a: Vector3<f64>) -> Option<Vector3<f64>> {
    let n = a.norm();
    (n > 1e-12 && n.is_finite()).then(|| a * n.recip())
}

/// The ship's heading ψ \[rad\] from the horizontal part of the net's diagonal
/// p2 − p1 (antenna 1 at the lower starboard corner, antenna 2 at the upper port
/// corner): the diagonal's horizontal part points to port, 90° left of the bow,
/// so ψ = atan2(d_y, d_x) − π/2, wrapped to (−π, π]. Roll turns the diagonal
/// about the fore-and-aft axis and so changes only the length of its horizontal
/// part, not its direction.
pub fn heading_from_diagonal(p1: Vector3<f64>, p2: Vector3<f64>) -> f64 {
    let d = p2 - p1;
    math::wrap_pi(math::atan2(d.y, d.x) - math::FRAC_PI_2)
}

/// The glideslope of the paper's section III, stabilised.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Glideslope {
    /// p_t, the net's centre (the line's bottom end) in {U} \[m\].
    pub p_t: Vector3<f64>,
    /// n̂, the net's normal, horizontal, pointing aft \[1\].
    pub n_hat: Vector3<f64>,
    /// p0 = p_t + d · R_γ* n̂, the glideslope's top \[m\].
    pub p0: Vector3<f64>,
    /// T = −R_γ* n̂, the unit vector down the glideslope toward the net \[1\].
    pub tangent: Vector3<f64>,
}

/// The glideslope from the net's centre `p_t`, the ship's heading `psi` \[rad\],
/// the glideslope angle `gamma` \[rad\] and its length `d` \[m\]:
///
/// ```text
/// n̂ = −(cos ψ, sin ψ, 0)                         (aft, horizontal)
/// R_γ* n̂ = (cos γ* n̂_x, cos γ* n̂_y, sin γ*)      (n̂ turned up by γ* about the
///                                                horizontal axis normal to it)
/// p0 = p_t + d R_γ* n̂,    T = −R_γ* n̂
/// ```
///
/// The line keeps this orientation whatever the deck does: it takes only the
/// heading from the ship, never its roll or pitch.
pub fn glideslope_from_heading(p_t: Vector3<f64>, psi: f64, gamma: f64, d: f64) -> Glideslope {
    let (s, c) = math::sin_cos(psi);
    let (sg, cg) = math::sin_cos(gamma);
    let n_hat = Vector3::new(-c, -s, 0.0);
    let up = Vector3::new(cg * n_hat.x, cg * n_hat.y, sg);
    Glideslope {
        p_t,
        n_hat,
        p0: p_t + up * d,
        tangent: -up,
    }
}

/// The Serret–Frenet frame {F} of a straight line with unit tangent T:
/// N = (−T_y, T_x, 0)/‖·‖ (horizontal, to the left of T), B = T × N (up, for a
/// line that is not vertical); R(U→F) = [T N B]ᵀ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SerretFrenet {
    pub t: Vector3<f64>,
    pub n: Vector3<f64>,
    pub b: Vector3<f64>,
}

/// Errors of a point relative to a line, resolved in {F} (the paper, section IV).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrenetErrors {
    /// p_e = (0, Nᵀ(p_line − p), Bᵀ(p_line − p)) \[m\]: the line as seen from the
    /// point, so p_e\[1\] > 0 when the point is right of the line, p_e\[2\] > 0 when
    /// it is below it.
    pub p_e: Vector3<f64>,
    /// v_e = (v_along − Tᵀ v, −Nᵀ v, −Bᵀ v) [m/s], v the velocity relative to the
    /// line (the line moves with the net: relative velocity is what changes p_e).
    pub v_e: Vector3<f64>,
    /// Tᵀ(p − p_line) \[m\]: how far along the line the point's projection lies,
    /// from `p_line` (negative before it).
    pub along: f64,
}

impl SerretFrenet {
    /// The frame of a line along `t` (any length; it is normalised). `None` when
    /// `t` is too short or vertical (N is then undefined).
    pub fn along(t: Vector3<f64>) -> Option<SerretFrenet> {
        let t = unit(t)?;
        let n = unit(Vector3::new(-t.y, t.x, 0.0))?;
        Some(SerretFrenet { t, n, b: t.cross(&n) })
    }

    /// The errors of a point at `p` moving at `v` (both relative to whatever the
    /// line is attached to) from the line through `p_line`, with `v_along` the
    /// speed wanted along it.
    pub fn errors(&self, p_line: Vector3<f64>, p: Vector3<f64>, v: Vector3<f64>, v_along: f64) -> FrenetErrors {
        let d = p_line - p;
        FrenetErrors {
            p_e: Vector3::new(0.0, self.n.dot(&d), self.b.dot(&d)),
            v_e: Vector3::new(v_along - self.t.dot(&v), -self.n.dot(&v), -self.b.dot(&v)),
            along: -self.t.dot(&d),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vector3<f64>, b: Vector3<f64>, tol: f64) -> bool {
        (a - b).amax() <= tol
    }

    #[test]
    fn the_glideslope_of_a_ship_steaming_east_rises_aft_of_the_net() {
        // ψ = 0 (East), γ* = 6°, d = 400 m, p_t = (−45, 0, 9): by hand,
        // n̂ = (−1, 0, 0), R n̂ = (−cos 6°, 0, sin 6°) = (−0.994522, 0, 0.104528),
        // p0 = p_t + 400 R n̂ = (−442.808758, 0, 50.811385), T = (0.994522, 0, −0.104528).
        let g = glideslope_from_heading(Vector3::new(-45.0, 0.0, 9.0), 0.0, 6f64.to_radians(), 400.0);
        assert!(close(g.n_hat, -Vector3::x(), 1e-15));
        assert!(
            close(g.p0, Vector3::new(-442.808_758, 0.0, 50.811_385), 1e-6),
            "{:?}",
            g.p0
        );
        assert!(close(g.tangent, Vector3::new(0.994_521_895, 0.0, -0.104_528_463), 1e-9));
        // The top is d from the centre, along −T: pc(0) = p0, pc(d) = p_t.
        assert!(((g.p0 - g.p_t).norm() - 400.0).abs() < 1e-12);
        assert!(close(g.p0 + g.tangent * 400.0, g.p_t, 1e-12));
    }

    #[test]
    fn the_glideslope_turns_with_the_heading_only() {
        // Heading North (ψ = 90°): the net faces South (aft), the top is South of it.
        let g = glideslope_from_heading(Vector3::zeros(), math::FRAC_PI_2, 6f64.to_radians(), 400.0);
        assert!(close(g.n_hat, -Vector3::y(), 1e-15));
        assert!(g.p0.y < -397.0 && g.p0.x.abs() < 1e-12 && g.p0.z > 41.0);
    }

    #[test]
    fn the_heading_comes_from_the_diagonal_and_ignores_roll() {
        // A ship on heading 30°: its port side is at 120°. The diagonal from the
        // lower starboard to the upper port corner, W = 6 m, H = 4 m.
        let psi = 30f64.to_radians();
        let port = Vector3::new(math::cos(psi + math::FRAC_PI_2), math::sin(psi + math::FRAC_PI_2), 0.0);
        for roll in [0.0, 5f64.to_radians(), -5f64.to_radians()] {
            // Roll turns (W, H) in the (port, up) plane: the horizontal part stays along port.
            let (s, c) = math::sin_cos(roll);
            let (w, h) = (6.0 * c - 4.0 * s, 6.0 * s + 4.0 * c);
            let p1 = Vector3::new(10.0, 20.0, 7.0);
            let p2 = p1 + port * w + Vector3::z() * h;
            assert!((heading_from_diagonal(p1, p2) - psi).abs() < 1e-14);
        }
    }

    #[test]
    fn serret_frenet_errors_match_a_case_worked_by_hand() {
        // The glideslope above: T = (cos γ, 0, −sin γ), N = (0, 1, 0) (North, left
        // of a line heading East), B = T × N = (sin γ, 0, cos γ) (up).
        let gamma = 6f64.to_radians();
        let (sg, cg) = math::sin_cos(gamma);
        let f = SerretFrenet::along(Vector3::new(cg, 0.0, -sg)).unwrap();
        assert!(close(f.n, Vector3::y(), 1e-15));
        assert!(close(f.b, Vector3::new(sg, 0.0, cg), 1e-15));
        // A UAV 3 m North (left) of and 2 m above the line's point p_line, 100 m
        // before it along T, closing at 10 m/s along T while drifting 1 m/s North:
        // p_e = (0, −3, −2), v_e = (20 − 10, −1, 0), along = −100.
        let p_line = Vector3::zeros();
        let p = f.t * -100.0 + f.n * 3.0 + f.b * 2.0;
        let v = f.t * 10.0 + Vector3::y();
        let e = f.errors(p_line, p, v, 20.0);
        assert!(close(e.p_e, Vector3::new(0.0, -3.0, -2.0), 1e-12), "{:?}", e.p_e);
        assert!(close(e.v_e, Vector3::new(10.0, -1.0, 0.0), 1e-12), "{:?}", e.v_e);
        assert!((e.along + 100.0).abs() < 1e-12);
    }

    #[test]
    fn the_frame_is_right_handed_and_orthonormal_for_any_heading() {
        for k in 0..24 {
            let psi = k as f64 * math::TAU / 24.0 - math::PI;
            let g = glideslope_from_heading(Vector3::zeros(), psi, 0.1, 400.0);
            let f = SerretFrenet::along(g.tangent).unwrap();
            for (a, b) in [(f.t, f.n), (f.n, f.b), (f.t, f.b)] {
                assert!(a.dot(&b).abs() < 1e-15);
            }
            assert!(close(f.t.cross(&f.n), f.b, 1e-15));
            assert!((f.b.norm() - 1.0).abs() < 1e-15 && f.b.z > 0.99);
            // N is left of the horizontal direction of travel.
            assert!(Vector3::new(g.tangent.x, g.tangent.y, 0.0).cross(&f.n).z > 0.0);
        }
        assert!(SerretFrenet::along(-Vector3::z()).is_none());
        assert!(unit(Vector3::repeat(f64::INFINITY)).is_none() && unit(Vector3::zeros()).is_none());
    }
}

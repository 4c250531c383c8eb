//! The Dryden turbulence model of MIL-F-8785C at low altitude, and its exact
//! discretisation.
//!
//! # Scales and intensities (MIL-F-8785C, low altitude, h < 1000 ft)
//! With h in feet and W20 the mean wind speed at 20 ft:
//!
//! ```text
//! L_w = h,   L_u = L_v = h / (0.177 + 0.000823 h)^1.2
//! σ_w = 0.1 W20,   σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4
//! ```
//!
//! # Spectra and forming filters (MIL-F-8785C; NASA CR-206937)
//! One-sided in ω [rad/s], ∫₀^∞ Φ dω = σ², for a frozen field flown through at V:
//!
//! ```text
//! Φ_u(ω) = σ_u² (2 L_u / (π V)) / (1 + (L_u ω / V)²)
//! Φ_v(ω) = σ_v² (L_v / (π V)) (1 + 3 (L_v ω / V)²) / (1 + (L_v ω / V)²)²     (w alike)
//! H_u(s) = σ_u √(2 L_u / (π V)) / (1 + (L_u / V) s)
//! H_v(s) = σ_v √(L_v / (π V)) (1 + √3 (L_v / V) s) / (1 + (L_v / V) s)²
//! ```
//!
//! driven by white noise of unit one-sided spectral density. Their autocorrelations
//! are, with x = |τ| V / L: R_u = σ_u² e^(−x), R_v = σ_v² e^(−x) (1 − x/2).
//!
//! # The discrete filters (exact for the step, L, V and σ held over it)
//! With T = L/V and r = Δt/T, the **u** channel is a first-order Gauss–Markov
//! process of correlation time T (its spectrum is Φ_u exactly):
//! `p ← e^(−r) p + √(1 − e^(−2r)) n`, gust `u = σ_u p`.
//!
//! The **v** and **w** channels realise H_v as the repeated-pole chain
//! x₂' = −x₂/T + ξ, x₁' = −x₁/T + x₂, y = c₁x₁ + c₂x₂, whose state is scaled so
//! that its stationary covariance does not depend on T (so holding T over a step,
//! and changing it between steps, never makes the variance jump):
//! `p = (2 T^(−3/2) x₁, √(2/T) x₂)`, stationary covariance P = [[1, 1/√2], [1/√2, 1]],
//! output `y = σ (c̃₁ p₁ + c̃₂ p₂)`, c̃₁ = (1 − √3)/2, c̃₂ = √(3/2) (so c̃ P c̃ᵀ = 1).
//! The transition is the matrix exponential of the repeated-eigenvalue 2 × 2
//! system, in closed form, and the noise covariance its exact integral:
//!
//! ```text
//! Φ = e^(−r) [[1, √2 r], [0, 1]]
//! Q₁₁ = 1 − e^(−2r)(1 + 2r + 2r²),  Q₁₂ = (1 − e^(−2r)(1 + 2r)) / √2,  Q₂₂ = 1 − e^(−2r)
//! p ← Φ p + chol(Q) n
//! ```
//!
//! For 2r < 1 the Q terms are summed as series (e.g. Q₁₁ = e^(−2r) Σ_{k≥3} (2r)^k / k!),
//! which have no cancellation; Q₁₁ ≈ (4/3) r³ is otherwise lost to rounding.
//!
//! The states and matrices are `nalgebra`'s `Vector2` and `Matrix2`. The
//! Cholesky factor of Q is written out for the 2 × 2 case rather than taken from
//! `nalgebra::Cholesky`, which refuses a matrix that is not positive definite:
//! at small r, Q₁₁ (∝ r³) and the Schur complement Q₂₂ − Q₁₂²/Q₁₁ (∝ r³ too)
//! can round to zero or below, and the factor then clamps them to zero.

use nalgebra::{Matrix2, Vector2};
use shipland_framework::math;

/// One foot, in metres (exact by definition).
pub const FOOT_M: f64 = 0.3048;
/// One knot, in m/s (1852 m per hour, exact by definition).
pub const KNOT_M_S: f64 = 1852.0 / 3600.0;
/// The top of the low-altitude model, 1000 ft, in metres.
pub const LOW_ALTITUDE_TOP_M: f64 = 1000.0 * FOOT_M;

/// Turbulence intensities \[m/s\] and scale lengths \[m\] at one height.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrydenScales {
    pub sigma_u: f64,
    pub sigma_v: f64,
    pub sigma_w: f64,
    pub l_u: f64,
    pub l_v: f64,
    pub l_w: f64,
}

/// MIL-F-8785C low-altitude scales at height `h_m` (used as given: the caller
/// clamps it to [3 m, 1000 ft]) for a wind of `w20_m_s` at 20 ft.
pub fn low_altitude(h_m: f64, w20_m_s: f64) -> DrydenScales {
    let h_ft = h_m / FOOT_M;
    let d = 0.177 + 0.000823 * h_ft;
    let l_uv = h_ft / math::pow(d, 1.2) * FOOT_M;
    let sigma_w = 0.1 * w20_m_s;
    let sigma_uv = sigma_w / math::pow(d, 0.4);
    DrydenScales {
        sigma_u: sigma_uv,
        sigma_v: sigma_uv,
        sigma_w,
        l_u: l_uv,
        l_v: l_uv,
        l_w: h_m,
    }
}

/// c̃₁ = (1 − √3)/2: weight of p₁ in a second-order channel's output.
pub const C1: f64 = (1.0 - 1.732_050_807_568_877_2) / 2.0;
/// c̃₂ = √(3/2): weight of p₂.
pub const C2: f64 = 1.224_744_871_391_589;
/// c̃ = (c̃₁, c̃₂): a second-order channel's output is σ c̃ᵀ p.
pub const C: Vector2<f64> = Vector2::new(C1, C2);
/// 1/√2, the stationary correlation of p₁ and p₂.
pub const FRAC_1_SQRT_2: f64 = core::f64::consts::FRAC_1_SQRT_2;

/// The exact transition of the first-order (u) channel over r = Δt V / L:
/// (e^(−r), √(1 − e^(−2r))).
pub fn first_order_step(r: f64) -> (f64, f64) {
    (math::exp(-r), math::sqrt(-math::expm1(-2.0 * r)))
}

/// The exact transition of a second-order (v, w) channel over r = Δt V / L.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SecondOrderStep {
    /// Φ = e^(−r) [[1, √2 r], [0, 1]].
    pub phi: Matrix2<f64>,
    /// The noise covariance Q = [[Q₁₁, Q₁₂], [Q₁₂, Q₂₂]].
    pub q: Matrix2<f64>,
    /// Its lower Cholesky factor L (L Lᵀ = Q).
    pub chol: Matrix2<f64>,
}

/// e^(−x) Σ_{k ≥ m} x^k / k!  (= 1 − e^(−x) Σ_{k < m} x^k / k!), for 0 ≤ x < 1.
fn tail(x: f64, m: u32) -> f64 {
    let mut term = 1.0;
    for k in 1..=m {
        term *= x / k as f64;
    }
    let mut sum = 0.0f64;
    let mut k = m;
    // Terms shrink by x/(k+1) < 1/4 from the first: 30 of them reach far below ε.
    while term > 1e-18 * sum.max(f64::MIN_POSITIVE) && k < m + 40 {
        sum += term;
        k += 1;
        term *= x / k as f64;
    }
    math::exp(-x) * sum
}

pub fn second_order_step(r: f64) -> SecondOrderStep {
    let e = math::exp(-r);
    let x = 2.0 * r;
    let (q11, q12, q22) = if x < 1.0 {
        (tail(x, 3), tail(x, 2) * FRAC_1_SQRT_2, -math::expm1(-x))
    } else {
        let e2 = e * e;
        (
            1.0 - e2 * (1.0 + x + 0.5 * x * x),
            (1.0 - e2 * (1.0 + x)) * FRAC_1_SQRT_2,
            1.0 - e2,
        )
    };
    // The 2 × 2 Cholesky factor, clamped (module doc).
    let l11 = math::sqrt(q11);
    let l21 = if l11 > 0.0 { q12 / l11 } else { 0.0 };
    let l22 = math::sqrt((q22 - l21 * l21).max(0.0));
    SecondOrderStep {
        phi: Matrix2::new(e, core::f64::consts::SQRT_2 * r * e, 0.0, e),
        q: Matrix2::new(q11, q12, q12, q22),
        chol: Matrix2::new(l11, 0.0, l21, l22),
    }
}

impl SecondOrderStep {
    /// The state one step after `p`, with fresh standard normals `n`:
    /// p ← Φ p + L n.
    #[inline]
    pub fn advance(&self, p: Vector2<f64>, n: Vector2<f64>) -> Vector2<f64> {
        self.phi * p + self.chol * n
    }
}

/// A draw of a second-order channel's state from its stationary distribution
/// P = [[1, 1/√2], [1/√2, 1]], from standard normals `n` (Cholesky
/// [[1, 0], [1/√2, 1/√2]]).
pub fn second_order_stationary(n: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(n.x, FRAC_1_SQRT_2 * (n.x + n.y))
}

/// The output of a second-order channel of intensity `sigma` in state `p`.
#[inline]
pub fn second_order_output(sigma: f64, p: Vector2<f64>) -> f64 {
    sigma * C.dot(&p)
}

/// Dryden autocorrelation of the u channel, R_u(τ)/σ_u² at x = |τ| V / L.
pub fn correlation_first_order(x: f64) -> f64 {
    math::exp(-x.abs())
}

/// Dryden autocorrelation of the v and w channels, R(τ)/σ² at x = |τ| V / L.
pub fn correlation_second_order(x: f64) -> f64 {
    let x = x.abs();
    math::exp(-x) * (1.0 - 0.5 * x)
}

/// Dryden one-sided PSD per hertz of the u channel at `f_hz`: 2π Φ_u(2π f).
pub fn psd_first_order(sigma: f64, l: f64, v: f64, f_hz: f64) -> f64 {
    let a = l * math::TAU * f_hz / v;
    math::TAU * sigma * sigma * (2.0 * l / (math::PI * v)) / (1.0 + a * a)
}

/// Dryden one-sided PSD per hertz of the v or w channel at `f_hz`: 2π Φ(2π f).
pub fn psd_second_order(sigma: f64, l: f64, v: f64, f_hz: f64) -> f64 {
    let a2 = (l * math::TAU * f_hz / v).powi(2);
    math::TAU * sigma * sigma * (l / (math::PI * v)) * (1.0 + 3.0 * a2) / ((1.0 + a2) * (1.0 + a2))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stationary covariance of a second-order channel's state.
    const P: Matrix2<f64> = Matrix2::new(1.0, FRAC_1_SQRT_2, FRAC_1_SQRT_2, 1.0);

    #[test]
    fn the_stationary_output_has_unit_variance() {
        // c̃ P c̃ᵀ = c̃₁² + √2 c̃₁ c̃₂ + c̃₂² = 1: σ is the channel's σ.
        let v = C.dot(&(P * C));
        assert!((v - 1.0).abs() < 1e-15, "{v}");
        assert!((C1 - (1.0 - 3f64.sqrt()) / 2.0).abs() < 1e-16);
        assert!((C2 - 1.5f64.sqrt()).abs() < 1e-16);
    }

    #[test]
    fn the_stationary_covariance_is_kept_by_every_step() {
        // Φ P Φᵀ + Q = P for any r: the discretisation neither gains nor loses
        // variance, whatever the step, L and V.
        for r in [1e-7, 1e-4, 0.01, 0.3, 0.49, 0.5, 0.51, 2.0, 30.0] {
            let s = second_order_step(r);
            let got = s.phi * P * s.phi.transpose() + s.q;
            assert!((got - P).amax() < 4e-16, "r {r}: {got}");
        }
    }

    #[test]
    fn two_steps_compose_into_one_of_their_sum() {
        // Φ(a)Φ(b) = Φ(a + b) and Φ(b) Q(a) Φ(b)ᵀ + Q(b) = Q(a + b): exact for the
        // step size, on either side of the series/closed-form switch at 2r = 1.
        for (a, b) in [(0.001, 0.002), (0.2, 0.35), (0.3, 0.4), (1.0, 2.5)] {
            let (sa, sb, sab) = (second_order_step(a), second_order_step(b), second_order_step(a + b));
            assert!((sb.phi * sa.phi - sab.phi).amax() < 1e-15, "Φ {a}+{b}");
            let got = sb.phi * sa.q * sb.phi.transpose() + sb.q;
            // Relative to Q itself: Q₁₁ is ~r³, so an absolute bound would hide errors.
            for (g, want) in got.iter().zip(sab.q.iter()) {
                assert!((g - want).abs() <= 1e-13 * want.abs(), "Q {a}+{b}: {got} vs {}", sab.q);
            }
        }
    }

    #[test]
    fn the_series_match_the_closed_forms_where_both_are_accurate() {
        // At 2r just below and above 1 both forms are good to ~1e-16.
        let below = second_order_step(0.4999999);
        let above = second_order_step(0.5000001);
        assert!((below.q[(0, 0)] - above.q[(0, 0)]).abs() < 1e-7);
        // Q₁₁ ≈ (4/3) r³ (1 − 3r/2) for small r, which the series keeps exactly.
        let r = 1e-5;
        let s = second_order_step(r);
        let want = 4.0 / 3.0 * r * r * r * (1.0 - 1.5 * r);
        let q11 = s.q[(0, 0)];
        assert!((q11 / want - 1.0).abs() < 1e-9, "{q11} vs {want}");
        // The Cholesky factor reproduces Q: L Lᵀ = Q, entry by entry relative to
        // the entry (Q₁₁ ∝ r³, Q₁₂ ∝ r², Q₂₂ ∝ r).
        let llt = s.chol * s.chol.transpose();
        for (got, want) in llt.iter().zip(s.q.iter()) {
            assert!((got - want).abs() <= 1e-14 * want.abs(), "{llt} vs {}", s.q);
        }
    }

    #[test]
    fn the_output_correlation_is_drydens() {
        // c̃ Φ(x) P c̃ᵀ = e^(−x)(1 − x/2): the state model is the Dryden process.
        for x in [0.0, 0.1, 1.0, 2.0, 5.0] {
            let got = C.dot(&(second_order_step(x).phi * P * C));
            assert!((got - correlation_second_order(x)).abs() < 1e-15, "x {x}: {got}");
        }
    }

    #[test]
    fn psds_integrate_to_the_variance() {
        // ∫₀^∞ G(f) df = σ² for both forms (trapezoid on a log grid, 0.2 % tail).
        let (sigma, l, v) = (1.3, 150.0, 20.0);
        for (name, g) in [
            ("u", psd_first_order as fn(f64, f64, f64, f64) -> f64),
            ("v", psd_second_order),
        ] {
            let (mut sum, mut f0, mut g0) = (0.0, 1e-6, g(sigma, l, v, 1e-6));
            let mut f = f0;
            while f < 1e4 {
                f *= 1.001;
                let gf = g(sigma, l, v, f);
                sum += 0.5 * (g0 + gf) * (f - f0);
                (f0, g0) = (f, gf);
            }
            assert!((sum / (sigma * sigma) - 1.0).abs() < 2e-3, "{name}: {sum}");
        }
    }

    #[test]
    fn scales_follow_mil_f_8785c() {
        // At 1000 ft the low-altitude formulas meet the isotropic medium-altitude
        // values: L_u = L_v = L_w = 1000 ft, σ_u = σ_v = σ_w.
        let s = low_altitude(LOW_ALTITUDE_TOP_M, 15.0 * KNOT_M_S);
        assert!((s.l_u / LOW_ALTITUDE_TOP_M - 1.0).abs() < 1e-12, "{}", s.l_u);
        assert!((s.sigma_u / s.sigma_w - 1.0).abs() < 1e-12);
        // σ_w = 0.1 W20 at every height; light turbulence: 0.1 · 15 kn = 0.772 m/s.
        let s = low_altitude(10.0, 15.0 * KNOT_M_S);
        assert!((s.sigma_w - 0.771_666_666_666_666_7).abs() < 1e-12);
        // h = 10 m = 32.808 ft: 0.177 + 0.000823 · 32.808 = 0.204001; L_u = 32.808 ft
        // / 0.204001^1.2 = 221.02 ft = 67.366 m; σ_u = σ_w / 0.204001^0.4 = 1.88863 σ_w.
        assert!((s.l_u - 67.366).abs() < 1e-3, "{}", s.l_u);
        assert!(
            (s.sigma_u / s.sigma_w - 1.88863).abs() < 1e-5,
            "{}",
            s.sigma_u / s.sigma_w
        );
        assert_eq!(s.l_w, 10.0);
    }
}

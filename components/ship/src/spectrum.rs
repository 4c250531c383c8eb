//! Wave spectra: the variance density S(ω) \[m² s/rad\] of the sea-surface elevation
//! of a long-crested sea, as a function of the wave frequency ω \[rad/s\] seen from
//! a fixed point.
//!
//! # ITTC-modified Pierson–Moskowitz
//! (Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2011, §8.1)
//!
//! ```text
//! S(ω) = A ω⁻⁵ exp(−B ω⁻⁴),   A = 487 Hs² / T0⁴,   B = 1949 / T0⁴
//! ```
//!
//! with Hs the significant wave height \[m\] and T0 the modal (peak) period \[s\]. Its
//! peak is at (4B/5)^¼ = 6.2845 / T0 ≈ 2π / T0, its variance is
//! m0 = A / (4B) = Hs² / 16.008 (so Hs = 4 √m0 to 0.03 %), and its cumulative
//! distribution is closed-form: ∫₀^w S dω = m0 exp(−B w⁻⁴).
//!
//! # JONSWAP
//! (DNV-RP-C205 §3.5.5): the same shape sharpened at the peak,
//!
//! ```text
//! S_J(ω) = C(γ) S(ω) γ^r,   r = exp(−(ω − ωp)² / (2 σ² ωp²)),   ωp = 2π / T0,
//! σ = 0.07 for ω ≤ ωp, 0.09 above,
//! ```
//!
//! where C(γ) keeps the variance of S, so that Hs keeps its meaning. C is computed
//! here by quadrature when the spectrum is made (DNV's approximation
//! 1 − 0.287 ln γ is within 1 % of it for γ = 3.3; a test pins that).
//!
//! Hs = 0 gives S ≡ 0: calm water.

use crate::quadrature::integrate_log;
use serde::{Deserialize, Serialize};
use shipland_framework::math;

/// Quadrature band for spectral integrals, as multiples of ωp = 2π/T0. The
/// Pierson–Moskowitz variance outside it is m0 exp(−1.25 · 10⁴) below and
/// m0 (1 − exp(−1.25/20⁴)) ≈ 7.8 · 10⁻⁶ m0 above: nothing a test could see.
pub const INTEGRATION_BAND: (f64, f64) = (0.1, 20.0);

/// Panels of the Simpson rule over [`INTEGRATION_BAND`] (see [`crate::quadrature`]).
pub const INTEGRATION_PANELS: usize = 20_000;

/// Which spectrum the sea follows.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub enum SpectrumShape {
    /// ITTC-modified Pierson–Moskowitz: a fully developed sea.
    PiersonMoskowitz,
    /// JONSWAP: a fetch-limited, peakier sea; `gamma`, within [1, 10], is the peak
    /// enhancement (3.3 is the JONSWAP mean; 1 gives Pierson–Moskowitz back).
    Jonswap { gamma: f64 },
}

/// A wave spectrum, ready to evaluate.
#[derive(Clone, Debug)]
pub struct WaveSpectrum {
    /// A = 487 Hs²/T0⁴ \[m² s⁻⁴\].
    a: f64,
    /// B = 1949/T0⁴ \[s⁻⁴\].
    b: f64,
    /// ωp = 2π/T0 \[rad/s\].
    omega_p: f64,
    /// JONSWAP's (ln γ, C(γ)), or `None` for Pierson–Moskowitz.
    jonswap: Option<(f64, f64)>,
}

impl WaveSpectrum {
    /// The spectrum for significant height `hs_m` ≥ 0 and modal period `t0_s` > 0
    /// (within the ranges of the ship's schema, JONSWAP's γ in [1, 10] too).
    pub fn new(hs_m: f64, t0_s: f64, shape: &SpectrumShape) -> WaveSpectrum {
        let t0_4 = t0_s * t0_s * t0_s * t0_s;
        let mut s = WaveSpectrum {
            a: 487.0 * hs_m * hs_m / t0_4,
            b: 1949.0 / t0_4,
            omega_p: math::TAU / t0_s,
            jonswap: None,
        };
        if let SpectrumShape::Jonswap { gamma } = *shape {
            let ln_gamma = math::ln(gamma);
            // C = (∫ S dω) / (∫ S γ^r dω), both by the same rule so that their
            // quadrature errors cancel to first order.
            let (lo, hi) = s.integration_band();
            let plain = integrate_log(lo, hi, INTEGRATION_PANELS, |w| s.pierson_moskowitz(w));
            let sharpened = integrate_log(lo, hi, INTEGRATION_PANELS, |w| {
                s.pierson_moskowitz(w) * math::exp(s.peak_exponent(w) * ln_gamma)
            });
            let norm = if sharpened > 0.0 { plain / sharpened } else { 1.0 };
            s.jonswap = Some((ln_gamma, norm));
        }
        s
    }

    /// S(ω) \[m² s/rad\]; 0 for ω ≤ 0.
    pub fn density(&self, omega: f64) -> f64 {
        let pm = self.pierson_moskowitz(omega);
        match self.jonswap {
            None => pm,
            Some((ln_gamma, norm)) => norm * pm * math::exp(self.peak_exponent(omega) * ln_gamma),
        }
    }

    /// ωp = 2π/T0 \[rad/s\], the modal frequency.
    pub fn peak_rad_s(&self) -> f64 {
        self.omega_p
    }

    /// m0 = ∫₀^∞ S dω = A/(4B) \[m²\]: the variance of the elevation (both shapes).
    pub fn variance_m2(&self) -> f64 {
        self.a / (4.0 * self.b)
    }

    /// Whether this is calm water (Hs = 0): S ≡ 0.
    pub fn is_calm(&self) -> bool {
        self.a == 0.0
    }

    /// [`INTEGRATION_BAND`] in rad/s.
    pub fn integration_band(&self) -> (f64, f64) {
        (INTEGRATION_BAND.0 * self.omega_p, INTEGRATION_BAND.1 * self.omega_p)
    }

    fn pierson_moskowitz(&self, omega: f64) -> f64 {
        if omega <= 0.0 {
            return 0.0;
        }
        let w4 = omega * omega * omega * omega;
        self.a / (w4 * omega) * math::exp(-self.b / w4)
    }

    /// JONSWAP's r(ω).
    fn peak_exponent(&self, omega: f64) -> f64 {
        let sigma = if omega <= self.omega_p { 0.07 } else { 0.09 };
        let d = (omega - self.omega_p) / (sigma * self.omega_p);
        math::exp(-0.5 * d * d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m0_by_quadrature(s: &WaveSpectrum) -> f64 {
        let (lo, hi) = s.integration_band();
        integrate_log(lo, hi, INTEGRATION_PANELS, |w| s.density(w))
    }

    #[test]
    fn pierson_moskowitz_has_the_variance_of_its_significant_height() {
        let s = WaveSpectrum::new(0.88, 7.5, &SpectrumShape::PiersonMoskowitz);
        // Closed form: m0 = A/(4B) = 487 Hs² / (4 · 1949).
        assert!((s.variance_m2() - 487.0 * 0.88 * 0.88 / 7796.0).abs() < 1e-15);
        // Hs = 4 √m0 to the 0.03 % the constants 487 and 1949 allow.
        assert!((4.0 * s.variance_m2().sqrt() / 0.88 - 1.0).abs() < 3e-4);
        // The quadrature agrees with the closed form to its truncation (7.8e-6, module doc).
        let q = m0_by_quadrature(&s);
        assert!((q / s.variance_m2() - 1.0).abs() < 1e-5, "{q}");
    }

    #[test]
    fn pierson_moskowitz_peaks_at_the_modal_period() {
        let s = WaveSpectrum::new(1.0, 9.0, &SpectrumShape::PiersonMoskowitz);
        // dS/dω = 0 at ω⁴ = 4B/5; that is 2π/T0 to 0.02 %.
        let peak = (0.8 * 1949.0f64).sqrt().sqrt() / 9.0;
        assert!((peak / s.peak_rad_s() - 1.0).abs() < 2e-4);
        let d = 1e-4;
        assert!(s.density(peak) > s.density(peak - d) && s.density(peak) > s.density(peak + d));
    }

    #[test]
    fn pierson_moskowitz_cumulative_variance_is_closed_form() {
        let s = WaveSpectrum::new(1.25, 7.5, &SpectrumShape::PiersonMoskowitz);
        let b = 1949.0 / 7.5f64.powi(4);
        let lo = s.integration_band().0;
        for w in [0.5, 0.8, 1.2, 2.5] {
            let q = integrate_log(lo, w, INTEGRATION_PANELS, |x| s.density(x));
            let want = s.variance_m2() * math::exp(-b / (w * w * w * w));
            assert!((q - want).abs() < 1e-6 * s.variance_m2(), "w = {w}: {q} vs {want}");
        }
    }

    #[test]
    fn jonswap_keeps_the_variance_and_sharpens_the_peak() {
        let pm = WaveSpectrum::new(1.0, 8.0, &SpectrumShape::PiersonMoskowitz);
        let j = WaveSpectrum::new(1.0, 8.0, &SpectrumShape::Jonswap { gamma: 3.3 });
        let q = m0_by_quadrature(&j);
        assert!((q / pm.variance_m2() - 1.0).abs() < 1e-5, "JONSWAP m0 {q}");
        // At the peak S_J / S_PM = C γ; with DNV's C ≈ 1 − 0.287 ln γ = 0.657 that is ≈ 2.17.
        let wp = j.peak_rad_s();
        let ratio = j.density(wp) / pm.density(wp);
        let c = ratio / 3.3;
        assert!((c / (1.0 - 0.287 * math::ln(3.3)) - 1.0).abs() < 0.01, "C(3.3) = {c}");
        // γ = 1 is Pierson–Moskowitz again.
        let one = WaveSpectrum::new(1.0, 8.0, &SpectrumShape::Jonswap { gamma: 1.0 });
        for w in [0.4, 0.785, 1.5] {
            assert!((one.density(w) / pm.density(w) - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn calm_water_has_no_spectrum() {
        let s = WaveSpectrum::new(0.0, 7.5, &SpectrumShape::PiersonMoskowitz);
        assert!(s.is_calm());
        assert_eq!(s.variance_m2(), 0.0);
        assert_eq!(s.density(0.8), 0.0);
        assert_eq!(s.density(-1.0), 0.0);
    }
}

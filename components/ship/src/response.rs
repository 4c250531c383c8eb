//! The ship's motions as linear responses to the seaway: the gains of each
//! regular wave ([`ResponseTerm`]), their sum at one instant ([`Motion`]), and the
//! theoretical statistics of that sum ([`response_moments`]).
//!
//! # The record
//! Component j of the seaway, met at encounter frequency ωe_j with phase φ'_j at
//! the centre of gravity at t = 0, has the phasor e^{iθ_j}, θ_j = ωe_j t + φ'_j, and
//!
//! ```text
//! ζ_cg(t) = Σ a_j cos θ_j,        x(t) = Σ Re(a_j H_x,j e^{iθ_j}),
//! ẋ(t) = Σ Re(i ωe_j a_j H_x,j e^{iθ_j})
//! ```
//!
//! for x = heave, roll, pitch with the gains H of [`crate::rao`]: a closed form,
//! exact for any t (nothing is integrated). [`motion_at`] evaluates it with one
//! sine and cosine per component; the kind steps it more cheaply with
//! [`crate::phasor`], to within 10⁻¹² of this.
//!
//! # The statistics
//! For the continuous spectrum the response x has the spectral moments, in the
//! encounter frequency,
//!
//! ```text
//! m_n = ∫₀^∞ |ωe(ω)|ⁿ |H_x(ω)|² S(ω) dω,
//! ```
//!
//! so σ_x² = m0 and, for a Gaussian record, Rice's mean zero-up-crossing period is
//! Tz = 2π √(m0/m2). A realisation's own variance over an infinite record is
//! Σ a_j² |H_x,j|²/2; its expected value over the random frequencies is the integral
//! over the synthesis band (stratified sampling, see [`crate::seaway`]).
//!
//! The wave elevation's m2 is not given: for the Pierson–Moskowitz tail
//! (S ∝ ω⁻⁵) met at speed in head seas, ωe² S ∝ ω⁻¹ and m2 grows with the cut-off.

use crate::quadrature::integrate_log;
use crate::rao::{EncounteredWave, Hull};
use crate::spectrum::{INTEGRATION_PANELS, WaveSpectrum};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};
use shipland_framework::math;

/// One regular wave's contribution, amplitudes included.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResponseTerm {
    /// ωe_j \[rad/s\], signed.
    pub omega_e: f64,
    /// φ'_j \[rad\]: the phase at the centre of gravity at t = 0.
    pub phase_rad: f64,
    /// a_j \[m\].
    pub amplitude_m: f64,
    /// a_j H_z \[m\].
    pub heave: Complex64,
    /// a_j H_φ \[rad\].
    pub roll: Complex64,
    /// a_j H_θ \[rad\].
    pub pitch: Complex64,
    /// a_j H_y \[m\] (zero when the ship's waves leave the plane alone).
    pub sway: Complex64,
    /// a_j H_ψ \[rad\].
    pub yaw: Complex64,
}

impl ResponseTerm {
    /// The term of wave `w` of amplitude `amplitude_m`, phase `phase_rad` at the CG.
    pub fn new(hull: &Hull, w: &EncounteredWave, amplitude_m: f64, phase_rad: f64) -> ResponseTerm {
        let r = hull.raos(w);
        ResponseTerm {
            omega_e: w.omega_e,
            phase_rad,
            amplitude_m,
            heave: r.heave.scale(amplitude_m),
            roll: r.roll.scale(amplitude_m),
            pitch: r.pitch.scale(amplitude_m),
            sway: r.sway.scale(amplitude_m),
            yaw: r.yaw.scale(amplitude_m),
        }
    }

    /// The same term without its sway and yaw.
    pub fn without_plane_motion(self) -> ResponseTerm {
        ResponseTerm {
            sway: Complex64::new(0.0, 0.0),
            yaw: Complex64::new(0.0, 0.0),
            ..self
        }
    }
}

/// The sea and the ship's wave motions at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// ζ at the centre of gravity \[m\].
    pub wave_elevation: f64,
    /// Heave z \[m\] and its rate \[m/s\].
    pub heave: f64,
    pub heave_rate: f64,
    /// Roll φ, starboard down \[rad\].
    pub roll: f64,
    /// Pitch θ, bow up \[rad\].
    pub pitch: f64,
    /// Sway to port \[m\] and its rate \[m/s\].
    pub sway: f64,
    pub sway_rate: f64,
    /// Yaw from the waves, bow to port \[rad\].
    pub yaw: f64,
}

impl Motion {
    /// Adds the contribution of `term` with its phasor e^{iθ} = `phasor` (module
    /// doc): Re(a e^{iθ}), Re(a H e^{iθ}), and the rate Re(i ωe a H e^{iθ}) =
    /// −ωe Im(a H e^{iθ}).
    pub(crate) fn add_wave(&mut self, term: &ResponseTerm, phasor: Complex64) {
        let heave = term.heave * phasor;
        self.wave_elevation += term.amplitude_m * phasor.re;
        self.heave += heave.re;
        self.heave_rate -= term.omega_e * heave.im;
        self.roll += (term.roll * phasor).re;
        self.pitch += (term.pitch * phasor).re;
        let sway = term.sway * phasor;
        self.sway += sway.re;
        self.sway_rate -= term.omega_e * sway.im;
        self.yaw += (term.yaw * phasor).re;
    }
}

/// Sums `terms` at `t_s` (module doc). An empty sum (calm water) is exactly 0.
pub fn motion_at(terms: &[ResponseTerm], t_s: f64) -> Motion {
    let mut m = Motion::default();
    for term in terms {
        let (s, c) = math::sin_cos(term.omega_e * t_s + term.phase_rad);
        m.add_wave(term, Complex64::new(c, s));
    }
    m
}

/// m0 and m2 of one response (module doc).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SpectralMoments {
    /// m0: the variance \[unit²\].
    pub m0: f64,
    /// m2 in the encounter frequency \[unit² rad²/s²\].
    pub m2: f64,
}

impl SpectralMoments {
    /// σ = √m0.
    pub fn sigma(&self) -> f64 {
        self.m0.sqrt()
    }

    /// Rice's mean zero-up-crossing period 2π √(m0/m2) \[s\] (∞ for a still record).
    pub fn zero_crossing_period_s(&self) -> f64 {
        if self.m2 > 0.0 {
            math::TAU * (self.m0 / self.m2).sqrt()
        } else {
            f64::INFINITY
        }
    }
}

/// The theoretical statistics of a ship's record.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ResponseMoments {
    /// The wave elevation's variance at a point, m0 = ∫ S dω \[m²\] (the same at the
    /// moving centre of gravity: a change of frequency keeps the variance).
    pub wave_elevation_m2: f64,
    /// Heave \[m², m²/s²\].
    pub heave: SpectralMoments,
    /// Roll \[rad², rad²/s²\].
    pub roll: SpectralMoments,
    /// Pitch \[rad², rad²/s²\].
    pub pitch: SpectralMoments,
}

/// The spectral moments of heave, roll and pitch of `hull` at `speed_m_s` in the
/// long-crested sea `spectrum` coming from `wave_from_rad` relative to the bow,
/// integrated over the continuous spectrum (module doc), by Simpson's rule over
/// [`crate::spectrum::INTEGRATION_BAND`].
pub fn response_moments(spectrum: &WaveSpectrum, hull: &Hull, wave_from_rad: f64, speed_m_s: f64) -> ResponseMoments {
    if spectrum.is_calm() {
        return ResponseMoments::default();
    }
    let (lo, hi) = spectrum.integration_band();
    let moments = |pick: fn(&crate::rao::Raos) -> Complex64| {
        let m0 = integrate_log(lo, hi, INTEGRATION_PANELS, |omega| {
            let w = EncounteredWave::new(omega, wave_from_rad, speed_m_s);
            pick(&hull.raos(&w)).norm_sqr() * spectrum.density(omega)
        });
        let m2 = integrate_log(lo, hi, INTEGRATION_PANELS, |omega| {
            let w = EncounteredWave::new(omega, wave_from_rad, speed_m_s);
            w.omega_e * w.omega_e * pick(&hull.raos(&w)).norm_sqr() * spectrum.density(omega)
        });
        SpectralMoments { m0, m2 }
    };
    ResponseMoments {
        wave_elevation_m2: integrate_log(lo, hi, INTEGRATION_PANELS, |omega| spectrum.density(omega)),
        heave: moments(|r| r.heave),
        roll: moments(|r| r.roll),
        pitch: moments(|r| r.pitch),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rao::HullParams;
    use crate::spectrum::SpectrumShape;

    fn frigate() -> Hull {
        Hull::new(&HullParams {
            length_m: 124.0,
            beam_m: 13.7,
            draft_m: 4.5,
            roll_period_s: 9.0,
            roll_damping_ratio: 0.1,
        })
    }

    #[test]
    fn the_rate_is_the_derivative_of_the_heave() {
        let hull = frigate();
        let terms: Vec<ResponseTerm> = [(0.6, 0.3, 0.1), (0.9, 0.2, 2.0), (1.3, 0.05, 4.0)]
            .iter()
            .map(|&(omega, a, phi)| ResponseTerm::new(&hull, &EncounteredWave::new(omega, 0.5, 10.0), a, phi))
            .collect();
        // Central difference: error h² z‴/6 ≲ 1e-6 · 0.35 · 2.5³ for h = 1e-3 s.
        let (t, h) = (37.0, 1e-3);
        let fd = (motion_at(&terms, t + h).heave - motion_at(&terms, t - h).heave) / (2.0 * h);
        let rate = motion_at(&terms, t).heave_rate;
        assert!((fd - rate).abs() < 1e-5, "{fd} vs {rate}");
    }

    #[test]
    fn in_long_waves_heave_has_the_moments_of_the_sea() {
        // A swell of T0 = 60 s (λ ≈ 5.6 km) in a beam sea at rest: heave ≈ the
        // wave. To first order |H_z|² = |(1 − kT) + iD|² / |(1 − 2kT) + iD|² ≈ 1 + 2kT,
        // so m0_heave / m0 ≈ 1 + 2T ⟨k⟩, ⟨k⟩ = m2/(g m0) = (2π/Tz)²/g with
        // Pierson–Moskowitz's Tz = 0.7104 T0: 1.0200. Second-order terms,
        // O((2kT)²) and the 6 s resonance's share 1.25 (ωp/0.8)⁴ ≈ 4·10⁻⁴, stay
        // below 0.5 %. No pitch.
        let s = WaveSpectrum::new(1.0, 60.0, &SpectrumShape::PiersonMoskowitz);
        let m = response_moments(&s, &frigate(), math::FRAC_PI_2, 0.0);
        assert!((m.wave_elevation_m2 / s.variance_m2() - 1.0).abs() < 1e-5);
        let tz_pm = 0.7104 * 60.0;
        let first_order = 1.0 + 2.0 * 4.5 * (math::TAU / tz_pm).powi(2) / crate::rao::G;
        let ratio = m.heave.m0 / s.variance_m2();
        assert!(
            (ratio - first_order).abs() < 5e-3,
            "heave/wave variance {ratio}, first order {first_order}"
        );
        assert!(m.pitch.m0 < 1e-20);
        // Heave then crosses zero like the elevation: Pierson–Moskowitz's
        // Tz = 2π (πB)^(−1/4) = 0.7104 T0, to the same corrections (< 2 %).
        let tz = m.heave.zero_crossing_period_s();
        assert!((tz / (0.7104 * 60.0) - 1.0).abs() < 0.02, "Tz {tz}");
    }

    #[test]
    fn calm_water_has_no_moments() {
        let s = WaveSpectrum::new(0.0, 7.5, &SpectrumShape::PiersonMoskowitz);
        let m = response_moments(&s, &frigate(), 0.3, 10.0);
        assert_eq!(m, ResponseMoments::default());
        assert_eq!(m.heave.zero_crossing_period_s(), f64::INFINITY);
        assert_eq!(motion_at(&[], 12.0), Motion::default());
    }
}

//! The seaway: a long-crested random sea as a sum of regular waves, fixed in {U}.
//!
//! # Synthesis (drawn once, when the ship is built)
//! The band [0.6 ωp, 6 ωp] (ωp = 2π/T0) is cut into `n` bins equally spaced in
//! ln ω (so each bin is 1.55 % wide for n = 150, and the peak and the roll
//! resonance get as many components per octave as the tail). In bin j, of width
//! Δω_j, the frequency ω_j is drawn uniformly and the phase φ_j uniformly on
//! [0, 2π), and the amplitude is a_j = √(2 S(ω_j) Δω_j). Drawing ω_j inside its bin
//! makes E[a_j²/2] = ∫_bin S dω exactly (stratified sampling) and keeps the record
//! from repeating, as it would every 2π/Δω with fixed frequencies. The draws come
//! from the ship's own stream, in bin order: jitter, then phase.
//!
//! The band holds all but 6.5 · 10⁻⁵ (below) and 9.6 · 10⁻⁴ (above) of the
//! Pierson–Moskowitz variance (its closed-form cumulative distribution, see
//! [`crate::spectrum`]); the ship's responses fall off faster still.
//!
//! # Evaluation
//! The elevation at a point p of {U} (horizontal) at time t is
//!
//! ```text
//! ζ(p, t) = Σ_j a_j cos(ω_j t − k_j d·p + φ_j),   k_j = ω_j²/g,
//! ```
//!
//! with d the unit vector the waves travel along. Calm water (Hs = 0) has no
//! components at all, so every sum is exactly 0.

use crate::rao::G;
use crate::spectrum::{SpectrumShape, WaveSpectrum};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};
use shipland_framework::math;
use shipland_framework::rng::RngStream;

/// The synthesis band as multiples of ωp (see the module doc).
pub const SYNTHESIS_BAND: (f64, f64) = (0.6, 6.0);

/// The largest number of components a sea may have (a step costs one sine and
/// cosine per component).
pub const MAX_COMPONENTS: u32 = 10_000;

/// The sea state, as parameters.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SeaParams {
    /// Significant wave height Hs; 0 is calm water.
    ///
    /// 0.5 to 1.25 m in sea state 3; above 14 m is sea state 9.
    #[schemars(extend("unit" = "m", "range" = "[0, 20]"))]
    pub hs_m: f64,
    /// Modal (peak) period T0.
    ///
    /// 5.0 to 14.8 s in sea state 3; a long swell reaches 25 s.
    #[schemars(extend("unit" = "s", "range" = "[1, 30]"))]
    pub t0_s: f64,
    /// The spectrum's shape.
    ///
    /// JONSWAP's peak enhancement γ is within [1, 10] (3.3 is the JONSWAP mean, 1
    /// is Pierson–Moskowitz).
    #[schemars(extend("range" = "[1, 10]"))]
    pub spectrum: SpectrumShape,
    /// Where the waves come *from*, relative to the bow, clockwise seen from above.
    ///
    /// 0 head sea, 90 from the starboard beam, 180 following sea, −90 (or 270)
    /// from the port beam.
    #[schemars(extend("unit" = "deg", "range" = "[-360, 360]"))]
    pub wave_from_deg: f64,
    /// Number of regular waves summed (100 to 200 is usual).
    ///
    /// At least 1 when `hs_m` > 0 (checked in `build`).
    #[schemars(range(max = 10_000))]
    pub n_components: u32,
}

impl SeaParams {
    /// Refuses a number of components the synthesis cannot use; names are prefixed
    /// `sea.`. (Each number is checked against its range by the ship's schema.)
    pub fn check(&self) -> Result<(), String> {
        let role = "the number of regular waves summed (100 to 200 is usual)";
        if self.n_components > MAX_COMPONENTS {
            // Refused in calm water too: the synthesis sizes its buffer by it.
            return Err(format!(
                "sea.n_components must be at most {MAX_COMPONENTS} (got {}); {role}",
                self.n_components
            ));
        }
        if self.hs_m > 0.0 && self.n_components == 0 {
            return Err(format!(
                "sea.n_components must be between 1 and {MAX_COMPONENTS} when sea.hs_m > 0 (got 0); {role}"
            ));
        }
        Ok(())
    }

    /// The spectrum these parameters describe.
    pub fn wave_spectrum(&self) -> WaveSpectrum {
        WaveSpectrum::new(self.hs_m, self.t0_s, &self.spectrum)
    }

    /// `wave_from_deg` in radians.
    pub fn wave_from_rad(&self) -> f64 {
        self.wave_from_deg.to_radians()
    }
}

/// One regular wave of the sum.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WaveComponent {
    /// ω_j \[rad/s\].
    pub omega: f64,
    /// a_j \[m\].
    pub amplitude_m: f64,
    /// φ_j \[rad\], the phase at t = 0 at the origin of {U}.
    pub phase_rad: f64,
}

impl WaveComponent {
    /// k_j = ω_j²/g \[rad/m\].
    pub fn wave_number(&self) -> f64 {
        self.omega * self.omega / G
    }
}

/// A long-crested sea fixed in {U}.
#[derive(Clone, Debug, PartialEq)]
pub struct Seaway {
    components: Vec<WaveComponent>,
    /// Unit vector (East, North) the waves travel along.
    direction: Vector2<f64>,
}

impl Seaway {
    /// Calm water.
    pub fn calm() -> Seaway {
        Seaway {
            components: Vec::new(),
            direction: Vector2::x(),
        }
    }

    /// `n` components of `spectrum` travelling along `propagation_rad` (from East,
    /// counter-clockwise), drawn from `rng` (module doc). Calm water draws nothing.
    pub fn synthesise(spectrum: &WaveSpectrum, n: usize, propagation_rad: f64, rng: &mut RngStream) -> Seaway {
        let (s, c) = math::sin_cos(propagation_rad);
        let mut sea = Seaway {
            components: Vec::with_capacity(n),
            direction: Vector2::new(c, s),
        };
        if spectrum.is_calm() || n == 0 {
            return sea;
        }
        let lo = SYNTHESIS_BAND.0 * spectrum.peak_rad_s();
        let ratio = SYNTHESIS_BAND.1 / SYNTHESIS_BAND.0;
        let edge = |j: usize| lo * math::pow(ratio, j as f64 / n as f64);
        for j in 0..n {
            let (a, b) = (edge(j), edge(j + 1));
            let omega = rng.uniform_range(a, b);
            let phase_rad = rng.uniform_range(0.0, math::TAU);
            let amplitude_m = (2.0 * spectrum.density(omega) * (b - a)).sqrt();
            sea.components.push(WaveComponent {
                omega,
                amplitude_m,
                phase_rad,
            });
        }
        sea
    }

    pub fn components(&self) -> &[WaveComponent] {
        &self.components
    }

    /// The unit vector (East, North) the waves travel along.
    pub fn direction(&self) -> Vector2<f64> {
        self.direction
    }

    /// ζ(p, t) \[m\] at the horizontal point (`x_m` East, `y_m` North) at `t_s`.
    pub fn elevation_at(&self, x_m: f64, y_m: f64, t_s: f64) -> f64 {
        let along = self.direction.dot(&Vector2::new(x_m, y_m));
        self.components
            .iter()
            .map(|w| w.amplitude_m * math::cos(w.omega * t_s - w.wave_number() * along + w.phase_rad))
            .sum()
    }

    /// Σ a_j²/2 \[m²\]: the variance of this realisation over an infinite record.
    pub fn variance_m2(&self) -> f64 {
        self.components
            .iter()
            .map(|w| 0.5 * w.amplitude_m * w.amplitude_m)
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sea(hs: f64) -> SeaParams {
        SeaParams {
            hs_m: hs,
            t0_s: 7.5,
            spectrum: SpectrumShape::PiersonMoskowitz,
            wave_from_deg: 90.0,
            n_components: 150,
        }
    }

    #[test]
    fn frequencies_fall_one_in_each_bin_in_order() {
        let spectrum = sea(1.0).wave_spectrum();
        let mut rng = RngStream::new(1, "ship", "seaway");
        let s = Seaway::synthesise(&spectrum, 150, 0.0, &mut rng);
        let wp = spectrum.peak_rad_s();
        let w: Vec<f64> = s.components().iter().map(|c| c.omega).collect();
        assert_eq!(w.len(), 150);
        assert!(w[0] >= 0.6 * wp && w[149] < 6.0 * wp);
        // Bin j spans [lo r^(j/n), lo r^((j+1)/n)], r = 10.
        for (j, x) in w.iter().enumerate() {
            let rel = math::log10(x / (0.6 * wp)) * 150.0;
            assert!(
                rel >= j as f64 - 1e-9 && rel < j as f64 + 1.0 + 1e-9,
                "component {j} at bin {rel}"
            );
        }
        assert!(s.components().iter().all(|c| (0.0..math::TAU).contains(&c.phase_rad)));
    }

    #[test]
    fn the_realised_variance_is_the_spectrum_s_over_the_band() {
        // E[Σ a²/2] = ∫_band S dω = m0 (1 − 6.5e-5 − 9.6e-4) (module doc). The
        // stratified draw's spread, √(Σ_j Δω_j² Var_bin(S)) / m0, is 0.16 % for this
        // sea (computed by quadrature over each bin); 1 % is 6 standard errors,
        // for each of 5 seeds.
        let spectrum = sea(0.88).wave_spectrum();
        let m0 = spectrum.variance_m2();
        for seed in 0..5 {
            let mut rng = RngStream::new(seed, "ship", "seaway");
            let v = Seaway::synthesise(&spectrum, 150, 0.0, &mut rng).variance_m2();
            assert!(
                (v / (m0 * (1.0 - 1.03e-3)) - 1.0).abs() < 0.01,
                "seed {seed}: {v} vs {m0}"
            );
        }
    }

    #[test]
    fn calm_water_is_flat_and_draws_nothing() {
        let spectrum = sea(0.0).wave_spectrum();
        let mut rng = RngStream::new(1, "ship", "seaway");
        let before = rng.clone().next_u64();
        let s = Seaway::synthesise(&spectrum, 150, 0.3, &mut rng);
        assert!(s.components().is_empty());
        assert_eq!(s.elevation_at(12.0, -5.0, 100.0), 0.0);
        assert_eq!(rng.next_u64(), before);
        assert_eq!(Seaway::calm().variance_m2(), 0.0);
    }

    #[test]
    fn a_crest_travels_at_the_phase_speed() {
        // One component: ζ(x + c t, t) = ζ(x, 0) with c = g/ω along the travel direction.
        let prop = 0.7f64;
        let w = WaveComponent {
            omega: 0.8,
            amplitude_m: 1.0,
            phase_rad: 0.4,
        };
        let s = Seaway {
            components: vec![w],
            direction: Vector2::new(math::cos(prop), math::sin(prop)),
        };
        let c = G / w.omega;
        let t = 13.0;
        let (x0, y0) = (3.0, -2.0);
        let (x1, y1) = (x0 + c * t * math::cos(prop), y0 + c * t * math::sin(prop));
        assert!((s.elevation_at(x1, y1, t) - s.elevation_at(x0, y0, 0.0)).abs() < 1e-12);
    }

    #[test]
    fn bad_seas_are_refused_by_name() {
        // The ship's schema checks each number before its `build` runs; `check`
        // refuses a number of components the synthesis cannot use.
        let r = crate::registry();
        let build = |sea: &SeaParams| {
            let text = ron::to_string(sea).unwrap();
            shipland_framework::harness::Harness::new(&r, "ship", &format!("(sea: {text})"), 100.0).map(|_| ())
        };
        let mut p = sea(-0.5);
        assert_eq!(
            build(&p).unwrap_err(),
            "sea.hs_m must be within [0, 20] m (got -0.5); significant wave height Hs"
        );
        p = sea(1.0);
        p.t0_s = 0.0;
        assert_eq!(
            build(&p).unwrap_err(),
            "sea.t0_s must be within [1, 30] s (got 0); modal (peak) period T0"
        );
        p = sea(1.0);
        p.spectrum = SpectrumShape::Jonswap { gamma: 0.5 };
        assert_eq!(
            build(&p).unwrap_err(),
            "sea.spectrum.Jonswap.gamma must be within [1, 10] (got 0.5); the spectrum's shape"
        );
        p = sea(1.0);
        p.n_components = 0;
        assert_eq!(
            p.check().unwrap_err(),
            "sea.n_components must be between 1 and 10000 when sea.hs_m > 0 (got 0); the number of regular waves summed (100 to 200 is usual)"
        );
        assert_eq!(build(&p).unwrap_err(), p.check().unwrap_err());
        // Calm water needs no components, but the synthesis still sizes its buffer by them.
        p.hs_m = 0.0;
        assert_eq!(p.check(), Ok(()));
        p.n_components = MAX_COMPONENTS + 1;
        assert_eq!(
            p.check().unwrap_err(),
            "sea.n_components must be at most 10000 (got 10001); the number of regular waves summed (100 to 200 is usual)"
        );
        p.n_components = 150;
        p.wave_from_deg = f64::NAN;
        assert_eq!(
            build(&p).unwrap_err(),
            "sea.wave_from_deg must be within [-360, 360] deg (and not NaN) (got NaN); where the waves come *from*, \
             relative to the bow, clockwise seen from above"
        );
    }
}

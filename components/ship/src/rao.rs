//! Response amplitude operators: the ship's heave, roll and pitch per metre of
//! wave amplitude, as complex gains on the wave elevation at the centre of gravity.
//!
//! # The wave, seen from the ship
//! Ship axes {S}: x forward, y to port, z up (origin at the centre of gravity).
//! A regular wave of frequency ω \[rad/s\] has wave number k = ω²/g (deep water). It
//! comes *from* the relative bearing χ (`wave_from`, clockwise from the bow: 0 head
//! sea, 90° from the starboard beam, 180° following sea), so it travels along
//! (−cos χ, sin χ) in {S} and its wave-number components are
//!
//! ```text
//! k_x = −k cos χ,   k_y = k sin χ.
//! ```
//!
//! In Fossen's notation the heading relative to the waves is β = π − χ (β = π head
//! sea, β = 0 following sea). At speed U the ship meets the wave at the encounter
//! frequency ωe = ω − k_x U = ω − ω² U cos β / g ([`encounter_frequency`]), and the
//! elevation at a point (x, y) of the ship is `Re(a e^{i(ωe t + φ − k_x x − k_y y)})`.
//! ωe may be negative (a following sea overtaken by the ship): the formulas below
//! use it with its sign, which keeps `Re(H a e^{i(ωe t + φ)})` right in every case.
//! Only the ship's own dynamics see ωe; the heave excitation's damping term
//! follows the water's vertical velocity, iω with ω > 0, and keeps its sign.
//!
//! # Heave and pitch: Jensen, Mansour & Olsen (2004)
//! The closed-form expressions of J. J. Jensen, A. E. Mansour, A. S. Olsen,
//! *Estimation of ship motions using closed-form expressions*, Ocean Eng. 31 (2004)
//! 61–85, for a box-shaped, homogeneously loaded hull of length L, beam B and draft
//! T (block and waterplane coefficients 1, as in Fossen's MSS rendering of them:
//! the frigate's estimated hull gives no others). Per unit length the hull has mass plus added
//! mass 2ρBT and waterplane stiffness ρgB, hence the natural frequency
//! ωn = √(g/(2T)) (6.0 s for T = 4.5 m), and wave-radiation damping from the
//! two-dimensional amplitude ratio A = 2 sin(kBα²/2) exp(−kTα²), α = ωe/ω.
//! With D = A²/(kBα²), κ = exp(−|k_x| T) and σ = |k_x| L/2:
//!
//! ```text
//! q   = [(1 − kT) + i D/|α|] / [(1 − 2kTα²) + i sgn(α) D]    excitation over dynamics
//! H_z = κ · sin σ/σ · q                                        heave [m/m]
//! H_θ = −i k_x · κ · 3 (sin σ − σ cos σ)/σ³ · q                pitch, bow up [rad/m]
//! ```
//!
//! |H_z| = η F and |H_θ| = η G in JMO's notation. In long waves H_z → 1 (the ship
//! rides the wave) and H_θ → −i k_x: the pitch is the slope of the water along the
//! ship, ∂ζ/∂x. Waves shorter than the ship cancel along it (sin σ/σ).
//!
//! # Roll: a damped oscillator driven by the wave slope
//! Natural period Tφ (ωφ = 2π/Tφ), damping ratio ζφ, excited by the mean slope of
//! the water across the waterline, (ζ(B/2) − ζ(−B/2))/B: the heeling a wall-sided
//! hull feels quasi-statically. Roll is positive starboard side down (port up):
//!
//! ```text
//! H_φ = −i k_y · sin(k_y B/2)/(k_y B/2) / [(1 − Λ²) + 2 i ζφ Λ],   Λ = ωe/ωφ   [rad/m]
//! ```
//!
//! # Sway and yaw: the water's horizontal motion (est.)
//! A hull in waves long against its beam moves sideways with the water it
//! displaces. The water's horizontal displacement under ζ = Re(a e^{iθ}) is
//! Re(i a k̂ e^{kz} e^{iθ}) (deep water, along the direction of travel k̂);
//! taken at half the draft, across the ship (y, to port) and averaged over its
//! length as heave is, and its rotation along the ship (∂/∂x of the sway, like
//! pitch from the elevation):
//!
//! ```text
//! H_y = i (k_y/k) · e^{−kT/2} · sin σ/σ                          sway, to port [m/m]
//! H_ψ = (k_x k_y/k) · e^{−kT/2} · 3 (sin σ − σ cos σ)/σ³          yaw, bow to port [rad/m]
//! ```
//!
//! A kinematic estimate: no sway or yaw dynamics (added mass, damping, the
//! rudder's course keeping, which the ship kind models apart), so it overstates
//! the sway of waves near the hull's own scale and leaves out the drift.
//!
//! # Limits
//! Linear, deep water, long-crested waves; heave and pitch uncoupled (a symmetric
//! box), no surge; sway and yaw kinematic (above). The box hull (block coefficient 1, where a
//! frigate's is ≈ 0.5) is JMO's crudest case: it misplaces the heave and pitch
//! resonance and damping somewhat. Roll has
//! linear damping only and full wave-slope excitation (no Smith effect, radiation
//! or diffraction, whose effective-slope factor is 0.6–0.8 on real hulls), so it is
//! overstated near resonance, most in quartering seas where the encounter
//! frequency falls onto ωφ. GM does not enter: the roll period already holds it.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};
use shipland_framework::math;

/// Standard gravity [m/s²] (CONVENTIONS.md).
pub const G: f64 = 9.80665;

/// The hull data the RAOs need.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HullParams {
    /// The hull's length L.
    ///
    /// From a 5 m boat to the longest ships afloat.
    #[schemars(extend("unit" = "m", "range" = "[5, 500]"))]
    pub length_m: f64,
    /// The hull's beam B, its breadth at the waterline.
    #[schemars(extend("unit" = "m", "range" = "[1, 80]"))]
    pub beam_m: f64,
    /// The hull's draft T.
    #[schemars(extend("unit" = "m", "range" = "[0.2, 30]"))]
    pub draft_m: f64,
    /// The hull's natural roll period Tφ.
    ///
    /// 2–5 s for a boat, 8–25 s for a ship.
    #[schemars(extend("unit" = "s", "range" = "[1, 60]"))]
    pub roll_period_s: f64,
    /// The hull's roll damping ratio ζφ (0.1 for a frigate without active fins).
    ///
    /// Above 0: 0 would make the roll at resonance infinite.
    #[schemars(extend("range" = "(0, 1]"))]
    pub roll_damping_ratio: f64,
}

/// Encounter frequency ωe = ω − ω² U cos β / g \[rad/s\] of a wave of frequency
/// `omega` met at speed `speed_m_s` and relative heading `beta_rad` (Fossen's β: π
/// head sea, 0 following sea). Negative when the ship overtakes the wave.
pub fn encounter_frequency(omega: f64, speed_m_s: f64, beta_rad: f64) -> f64 {
    omega - omega * omega * speed_m_s * math::cos(beta_rad) / G
}

/// A regular wave as the ship meets it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EncounteredWave {
    /// ω \[rad/s\], the frequency at a fixed point.
    pub omega: f64,
    /// k = ω²/g \[rad/m\].
    pub k: f64,
    /// Wave-number components along the ship's x (forward) and y (port) axes \[rad/m\].
    pub k_x: f64,
    pub k_y: f64,
    /// ωe \[rad/s\], signed.
    pub omega_e: f64,
}

impl EncounteredWave {
    /// The wave of frequency `omega` from relative bearing `wave_from_rad` (module
    /// doc), met at `speed_m_s`.
    pub fn new(omega: f64, wave_from_rad: f64, speed_m_s: f64) -> EncounteredWave {
        let k = omega * omega / G;
        let (s, c) = math::sin_cos(wave_from_rad);
        let beta = math::PI - wave_from_rad;
        EncounteredWave {
            omega,
            k,
            k_x: -k * c,
            k_y: k * s,
            omega_e: encounter_frequency(omega, speed_m_s, beta),
        }
    }
}

/// The three gains for one wave: response = `Re(H a e^{iθ})` for the wave
/// `Re(a e^{iθ})` at the centre of gravity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Raos {
    /// Heave \[m/m\].
    pub heave: Complex64,
    /// Roll, starboard down \[rad/m\].
    pub roll: Complex64,
    /// Pitch, bow up \[rad/m\].
    pub pitch: Complex64,
    /// Sway, to port \[m/m\].
    pub sway: Complex64,
    /// Yaw, bow to port (counter-clockwise) \[rad/m\].
    pub yaw: Complex64,
}

/// A hull ready to respond (see the module doc for the equations).
#[derive(Clone, Debug)]
pub struct Hull {
    p: HullParams,
    /// ωφ = 2π/Tφ \[rad/s\].
    omega_roll: f64,
}

impl Hull {
    /// A hull from data within the ranges of the ship's schema.
    pub fn new(p: &HullParams) -> Hull {
        Hull {
            p: p.clone(),
            omega_roll: math::TAU / p.roll_period_s,
        }
    }

    /// JMO's heave and pitch natural frequency √(g/(2T)) \[rad/s\].
    pub fn heave_natural_frequency(&self) -> f64 {
        (G / (2.0 * self.p.draft_m)).sqrt()
    }

    /// The heave, roll and pitch gains for `w`.
    pub fn raos(&self, w: &EncounteredWave) -> Raos {
        let (l, b, t) = (self.p.length_m, self.p.beam_m, self.p.draft_m);
        let k = w.k;
        let alpha = w.omega_e / w.omega;
        let a2 = alpha * alpha;
        // D = A²/(kBα²) → kBα² as α → 0 (A ≈ kBα²); at α = 0 exactly both terms vanish.
        let (d, d_over_abs_alpha) = if a2 > 0.0 {
            let amp = 2.0 * math::sin(0.5 * k * b * a2) * math::exp(-k * t * a2);
            let d = amp * amp / (k * b * a2);
            (d, d / alpha.abs())
        } else {
            (0.0, 0.0)
        };
        let num = Complex64::new(1.0 - k * t, d_over_abs_alpha);
        let den = Complex64::new(1.0 - 2.0 * k * t * a2, if alpha < 0.0 { -d } else { d });
        // num-complex divides by the textbook formula, as this needs: the
        // denominators of frequency responses are far from overflow.
        let q = num / den;
        let kx_abs = w.k_x.abs();
        let kappa = math::exp(-kx_abs * t);
        let sigma = 0.5 * kx_abs * l;
        let heave = q.scale(kappa * sinc(sigma));
        let pitch = (Complex64::I * q).scale(-w.k_x * kappa * pitch_average(sigma));
        let lambda = w.omega_e / self.omega_roll;
        let roll_dyn = Complex64::new(1.0 - lambda * lambda, 2.0 * self.p.roll_damping_ratio * lambda);
        let slope = Complex64::new(0.0, -w.k_y * sinc(0.5 * w.k_y * b));
        // The water's sideways motion at half the draft (module doc).
        let across = if k > 0.0 { w.k_y / k } else { 0.0 };
        let mid_depth = math::exp(-0.5 * k * t);
        Raos {
            heave,
            roll: slope / roll_dyn,
            pitch,
            sway: Complex64::new(0.0, across * mid_depth * sinc(sigma)),
            yaw: Complex64::new(w.k_x * across * mid_depth * pitch_average(sigma), 0.0),
        }
    }
}

/// sin x / x, by its series near 0 (error < x⁴/120 ≤ 10⁻¹⁸ there).
fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        1.0 - x * x / 6.0
    } else {
        math::sin(x) / x
    }
}

/// 3 (sin σ − σ cos σ)/σ³: the moment of a wave of half-length-phase σ about
/// midships, relative to its long-wave limit. Series below 10⁻² (the difference
/// loses ~ε/σ² there; the series' error is < σ⁶/15120).
fn pitch_average(sigma: f64) -> f64 {
    if sigma.abs() < 1e-2 {
        let s2 = sigma * sigma;
        1.0 - s2 / 10.0 + s2 * s2 / 280.0
    } else {
        let (s, c) = math::sin_cos(sigma);
        3.0 * (s - sigma * c) / (sigma * sigma * sigma)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frigate() -> Hull {
        Hull::new(&HullParams {
            length_m: 124.0,
            beam_m: 13.7,
            draft_m: 4.5,
            roll_period_s: 9.0,
            roll_damping_ratio: 0.1,
        })
    }

    /// The elevation of a plane wave at ship point (x, y), for phasor argument θ.
    fn elevation(w: &EncounteredWave, theta: f64, x: f64, y: f64) -> f64 {
        math::cos(theta - w.k_x * x - w.k_y * y)
    }

    #[test]
    fn encounter_frequency_follows_fossen() {
        let w = 0.8;
        let k = w * w / G;
        // Head sea (β = π) raises it by ω²U/g, following sea (β = 0) lowers it, beam leaves it.
        assert!((encounter_frequency(w, 10.0, math::PI) - (w + 10.0 * k)).abs() < 1e-15);
        assert!((encounter_frequency(w, 10.0, 0.0) - (w - 10.0 * k)).abs() < 1e-15);
        assert!((encounter_frequency(w, 10.0, math::FRAC_PI_2) - w).abs() < 1e-15);
        // wave_from 0 is a head sea.
        let head = EncounteredWave::new(w, 0.0, 10.0);
        assert!((head.omega_e - (w + 10.0 * k)).abs() < 1e-15);
        assert!((head.k_x + k).abs() < 1e-18 && head.k_y.abs() < 1e-18);
    }

    #[test]
    fn long_waves_are_followed_quasi_statically() {
        // A 2 km wave (ω = 0.175 rad/s): the ship rides it, pitches and rolls with
        // the water surface. Heave and pitch differ from the wave by O(kT) ≈ 1.4 %
        // (Smith effect and dynamics), O(σ²/10) < 0.2 % and the radiation phase
        // O(kB) ≈ 4 %: within 2 % of 1 and 3 % of k.
        let hull = frigate();
        let omega = 0.175;
        for from_deg in [0.0f64, 45.0, 90.0, 135.0] {
            let w = EncounteredWave::new(omega, from_deg.to_radians(), 0.0);
            let r = hull.raos(&w);
            assert!((r.heave.norm() - 1.0).abs() < 0.02, "{from_deg}: heave {:?}", r.heave);
            // Pitch bow up = ∂ζ/∂x at the CG: finite difference of the wave over ±1 m.
            for theta in [0.3, 1.9, 4.0] {
                let slope_x = (elevation(&w, theta, 1.0, 0.0) - elevation(&w, theta, -1.0, 0.0)) / 2.0;
                let pitch = r.pitch.re * math::cos(theta) - r.pitch.im * math::sin(theta);
                assert!(
                    (pitch - slope_x).abs() < 0.03 * w.k + 1e-12,
                    "{from_deg}: {pitch} vs {slope_x}"
                );
                // Roll starboard down = port side up = ∂ζ/∂y (y to port): the
                // excitation, H_φ times the roll dynamics (1 − Λ²) + 2iζΛ, is the
                // slope, up to the beam average (k_y B/2)²/6 ≈ 10⁻⁴.
                let slope_y = (elevation(&w, theta, 0.0, 1.0) - elevation(&w, theta, 0.0, -1.0)) / 2.0;
                let lambda = w.omega_e / (math::TAU / 9.0);
                let excitation = r.roll * Complex64::new(1.0 - lambda * lambda, 0.2 * lambda);
                let roll = excitation.re * math::cos(theta) - excitation.im * math::sin(theta);
                assert!((roll - slope_y).abs() < 1e-3 * w.k, "{from_deg}: {roll} vs {slope_y}");
            }
        }
    }

    #[test]
    fn in_long_beam_waves_the_hull_sways_with_the_water_and_yaws_with_its_shear() {
        // A 2 km wave from the starboard beam: the water under the hull moves to
        // port and back by the wave's amplitude (e^{−kT/2} ≈ 0.99), a quarter period
        // ahead of the elevation; a beam sea turns no part of the ship more than
        // another, so no yaw. From 45° the yaw is the sway's gradient along the ship.
        let hull = frigate();
        let w = EncounteredWave::new(0.175, math::FRAC_PI_2, 0.0);
        let r = hull.raos(&w);
        assert!(
            (r.sway.im - 1.0).abs() < 0.02 && r.sway.re.abs() < 1e-15,
            "{:?}",
            r.sway
        );
        assert!(r.yaw.norm() < 1e-15);
        let w = EncounteredWave::new(0.175, math::FRAC_PI_4, 0.0);
        let r = hull.raos(&w);
        for theta in [0.3, 1.9, 4.0] {
            // Sway at ship point x: Re(H_y e^{i(θ − k_x x)}) in the long-wave limit.
            let sway_at = |x: f64| (r.sway * Complex64::from_polar(1.0, theta - w.k_x * x)).re;
            let gradient = (sway_at(1.0) - sway_at(-1.0)) / 2.0;
            let yaw = (r.yaw * Complex64::from_polar(1.0, theta)).re;
            assert!((yaw - gradient).abs() < 0.01 * w.k, "{yaw} vs {gradient}");
        }
    }

    #[test]
    fn roll_resonates_at_its_natural_period_with_gain_one_over_two_zeta() {
        let hull = frigate();
        let omega = math::TAU / 9.0;
        let w = EncounteredWave::new(omega, math::FRAC_PI_2, 0.0);
        let r = hull.raos(&w);
        // |H_φ| = k sinc(kB/2) / (2ζ) exactly at Λ = 1, a quarter period behind the slope.
        let want = w.k * sinc(0.5 * w.k * 13.7) / 0.2;
        assert!(
            (r.roll.norm() / want - 1.0).abs() < 1e-12,
            "{} vs {want}",
            r.roll.norm()
        );
        // A head sea does not roll a symmetric ship, a beam sea does not pitch it.
        let head = hull.raos(&EncounteredWave::new(omega, 0.0, 10.0));
        assert!(head.roll.norm() < 1e-18);
        assert!(r.pitch.norm() < 1e-15 * w.k);
    }

    #[test]
    fn heave_resonance_sits_at_the_waterplane_natural_frequency() {
        // In beam seas (κ = 1, σ = 0) |H_z| peaks where 1 − 2kT = 0 to within the
        // damping's pull: scan ω and find the maximum near √(g/2T) = 1.044 rad/s.
        let hull = frigate();
        let wn = hull.heave_natural_frequency();
        assert!((wn - (G / 9.0).sqrt()).abs() < 1e-15);
        let (mut best, mut best_w) = (0.0, 0.0);
        for i in 0..2000 {
            let omega = 0.5 + i as f64 * 0.001;
            let h = hull
                .raos(&EncounteredWave::new(omega, math::FRAC_PI_2, 0.0))
                .heave
                .norm();
            if h > best {
                (best, best_w) = (h, omega);
            }
        }
        // Heavy radiation damping (D ≈ 0.46 at ωn) makes the peak broad, ~1.5, and
        // pulls it below ωn by less than 15 %.
        assert!(best > 1.2 && best < 2.0, "peak {best}");
        assert!(best_w < wn && best_w > 0.85 * wn, "peak at {best_w}, ωn {wn}");
    }

    #[test]
    fn waves_shorter_than_the_ship_cancel_along_it() {
        // In a head sea at zero speed with λ = L/2 (σ = 2π), sin σ/σ = 0: no heave.
        let hull = frigate();
        let k = 2.0 * math::TAU / 124.0;
        let omega = (k * G).sqrt();
        let r = hull.raos(&EncounteredWave::new(omega, 0.0, 0.0));
        assert!(r.heave.norm() < 1e-12, "{:?}", r.heave);
        // The pitch gain falls well below the slope k there too (|3(sin σ − σ cos σ)/σ³| = 3/σ² ≈ 0.076).
        assert!(r.pitch.norm() < 0.1 * k);
    }

    #[test]
    fn a_following_sea_at_the_ship_speed_is_frozen() {
        // ωe = 0 when ω = g/U: the gains stay finite (the α → 0 limit).
        let hull = frigate();
        let omega = G / 10.0;
        let w = EncounteredWave::new(omega, math::PI, 10.0);
        assert!(w.omega_e.abs() < 1e-15);
        let r = hull.raos(&w);
        assert!(r.heave.re.is_finite() && r.pitch.re.is_finite() && r.roll.re.is_finite());
    }

    #[test]
    fn a_negative_encounter_frequency_mirrors_the_positive_one() {
        // Overtaking a wave (ωe < 0) is the mirror image of meeting one at |ωe|:
        // the moduli agree. Roll sees only the slope and its own dynamics, so its
        // gain is exactly the conjugate; heave and pitch differ in phase because
        // their diffraction term follows the water's own motion (+iω), which the
        // mirror does not reverse.
        let hull = frigate();
        // ω such that ωe = −ω/2 in a following sea: ω − ω² U / g = −ω/2 → ω = 1.5 g/U.
        let omega = 1.5 * G / 10.0;
        let over = EncounteredWave::new(omega, math::PI, 10.0);
        assert!((over.omega_e + 0.5 * omega).abs() < 1e-12);
        let mirrored = EncounteredWave {
            omega_e: -over.omega_e,
            k_x: -over.k_x,
            k_y: -over.k_y,
            ..over
        };
        let (a, b) = (hull.raos(&over), hull.raos(&mirrored));
        for (x, y) in [(a.heave, b.heave), (a.pitch, b.pitch), (a.roll, b.roll)] {
            assert!(
                (x.norm() - y.norm()).abs() <= 1e-15 * (1.0 + x.norm()),
                "{x:?} vs {y:?}"
            );
        }
        // A quartering sea rolls the ship: the same check with k_y ≠ 0.
        let quarter = EncounteredWave::new(1.5, 2.4, 10.0);
        assert!(quarter.omega_e < 0.0);
        let m = EncounteredWave {
            omega_e: -quarter.omega_e,
            k_x: -quarter.k_x,
            k_y: -quarter.k_y,
            ..quarter
        };
        let (ra, rb) = (hull.raos(&quarter).roll, hull.raos(&m).roll);
        assert!(
            ra.norm() > 0.0 && (ra - rb.conj()).norm() <= 1e-15 * ra.norm(),
            "{ra:?} vs {rb:?}"
        );
    }

    #[test]
    fn bad_hull_data_is_refused_by_name() {
        // The ship's schema checks the hull's numbers before its `build` runs.
        let r = crate::registry();
        let err = |hull: &str| {
            shipland_framework::harness::Harness::new(&r, "ship", &format!("(hull: {hull})"), 100.0)
                .err()
                .unwrap()
        };
        let hull = |draft: f64, zeta: f64| {
            format!(
                "(length_m: 124.0, beam_m: 13.7, draft_m: {draft:?}, roll_period_s: 9.0, roll_damping_ratio: {zeta:?})"
            )
        };
        assert!(
            shipland_framework::harness::Harness::new(&r, "ship", &format!("(hull: {})", hull(4.5, 0.1)), 100.0)
                .is_ok()
        );
        assert_eq!(
            err(&hull(0.0, 0.1)),
            "hull.draft_m must be within [0.2, 30] m (got 0); the hull's draft T"
        );
        assert_eq!(
            err(&hull(4.5, 0.0)),
            "hull.roll_damping_ratio must be within (0, 1] (got 0); the hull's roll damping ratio ζφ (0.1 for a \
             frigate without active fins)"
        );
        assert_eq!(
            err(&hull(4.5, 1.5)),
            "hull.roll_damping_ratio must be within (0, 1] (got 1.5); the hull's roll damping ratio ζφ (0.1 for a \
             frigate without active fins)"
        );
    }
}

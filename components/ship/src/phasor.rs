//! Stepping the wave phasors e^{iθ_j(t)}, θ_j = ωe_j t + φ'_j, at a fixed period,
//! cheaply and reproducibly.
//!
//! The closed form ([`crate::response::motion_at`]) costs one sine and cosine per
//! component per step. Between steps each phasor only turns by the constant
//! angle δ_j = ωe_j Δt, so here it is rotated instead — one complex product
//! (`num_complex::Complex64`: four real products and two sums) — and recomputed
//! from the closed form at every anchor step, the multiples of [`ANCHOR_STEPS`]:
//!
//! ```text
//! step n = a + m, a = ANCHOR_STEPS · ⌊n / ANCHOR_STEPS⌋:
//! e^{iθ_j(n)} = e^{iθ_j(t_a)} · (e^{iδ_j})^m,   m rotations, in order.
//! ```
//!
//! The value at step n therefore depends only on n (never on which steps came
//! before, or on a restored state), so records stay bit-for-bit reproducible.
//! Each rotation rounds by a few ε in modulus and phase, so after m ≤ 1000 of
//! them a phasor is within ~10⁻¹³ of the closed form (a test pins ≤ 10⁻¹²).

use crate::response::{Motion, ResponseTerm};
use num_complex::Complex64;
use shipland_framework::math;
use shipland_framework::time::Time;

/// Steps between exact recomputations.
pub const ANCHOR_STEPS: u64 = 1000;

/// The phasors of a set of terms at one step of a fixed period.
#[derive(Clone, Debug)]
pub struct Phasors {
    period_ns: u64,
    /// e^{iδ_j}: one step's turn.
    turn: Vec<Complex64>,
    /// e^{iθ_j} at `at_step`.
    now: Vec<Complex64>,
    /// The step `now` holds, if any.
    at_step: Option<u64>,
}

impl Phasors {
    /// Phasors for `terms` stepped every `period_ns`; none computed yet.
    pub fn new(terms: &[ResponseTerm], period_ns: u64) -> Phasors {
        let dt = Time(period_ns).as_secs_f64();
        let turn = terms
            .iter()
            .map(|t| {
                let (s, c) = math::sin_cos(t.omega_e * dt);
                Complex64::new(c, s)
            })
            .collect();
        Phasors {
            period_ns,
            turn,
            now: vec![Complex64::ONE; terms.len()],
            at_step: None,
        }
    }

    /// Forgets the current step (after a state was restored).
    pub fn invalidate(&mut self) {
        self.at_step = None;
    }

    /// Brings the phasors to step `n` (see the module doc): one rotation from
    /// step n − 1 within an anchor interval, else from the anchor.
    pub fn seek(&mut self, terms: &[ResponseTerm], n: u64) {
        if self.at_step == Some(n) {
            return;
        }
        let anchor = n - n % ANCHOR_STEPS;
        let from = match self.at_step {
            Some(k) if k >= anchor && k < n => k,
            _ => {
                let t = Time(anchor.saturating_mul(self.period_ns)).as_secs_f64();
                for (p, term) in self.now.iter_mut().zip(terms) {
                    let (s, c) = math::sin_cos(term.omega_e * t + term.phase_rad);
                    *p = Complex64::new(c, s);
                }
                anchor
            }
        };
        for _ in from..n {
            for (p, &turn) in self.now.iter_mut().zip(&self.turn) {
                *p *= turn;
            }
        }
        self.at_step = Some(n);
    }

    /// The motion at the current step (as [`crate::response::motion_at`] sums it).
    pub fn motion(&self, terms: &[ResponseTerm]) -> Motion {
        let mut m = Motion::default();
        for (term, &phasor) in terms.iter().zip(&self.now) {
            m.add_wave(term, phasor);
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rao::{EncounteredWave, Hull, HullParams};
    use crate::response::motion_at;

    fn terms() -> Vec<ResponseTerm> {
        let hull = Hull::new(&HullParams {
            length_m: 124.0,
            beam_m: 13.7,
            draft_m: 4.5,
            roll_period_s: 9.0,
            roll_damping_ratio: 0.1,
        });
        (0..40)
            .map(|j| {
                let omega = 0.5 + 0.05 * j as f64;
                let w = EncounteredWave::new(omega, 1.2, 10.0);
                ResponseTerm::new(&hull, &w, 0.1, 0.37 * j as f64)
            })
            .collect()
    }

    #[test]
    fn stepping_stays_on_the_closed_form() {
        let terms = terms();
        let period_ns = 10_000_000;
        let mut p = Phasors::new(&terms, period_ns);
        let mut worst = 0.0f64;
        for n in 0..5_500u64 {
            p.seek(&terms, n);
            let a = p.motion(&terms);
            let b = motion_at(&terms, Time(n * period_ns).as_secs_f64());
            for (x, y) in [
                (a.heave, b.heave),
                (a.roll, b.roll),
                (a.pitch, b.pitch),
                (a.wave_elevation, b.wave_elevation),
            ] {
                worst = worst.max((x - y).abs());
            }
            if n % ANCHOR_STEPS == 0 {
                // At an anchor the two are the same sums of the same numbers.
                assert_eq!(a, b, "step {n}");
            }
        }
        // 40 terms of ≤ 0.2 m: a relative drift of 10⁻¹³ per phasor is ≤ 10⁻¹² m.
        assert!(worst < 1e-12, "worst difference {worst:e}");
    }

    #[test]
    fn the_value_at_a_step_does_not_depend_on_the_path_to_it() {
        let terms = terms();
        let mut walked = Phasors::new(&terms, 50_000_000);
        for n in 0..=2_345 {
            walked.seek(&terms, n);
        }
        let mut jumped = Phasors::new(&terms, 50_000_000);
        jumped.seek(&terms, 2_345);
        assert_eq!(walked.motion(&terms), jumped.motion(&terms));
        // Going back re-anchors too.
        walked.seek(&terms, 17);
        jumped.invalidate();
        jumped.seek(&terms, 17);
        assert_eq!(walked.motion(&terms), jumped.motion(&terms));
    }
}

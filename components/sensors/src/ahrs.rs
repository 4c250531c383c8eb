//! `ahrs`: the errors of a small UAV's attitude estimate, as slowly wandering
//! offsets of roll, pitch and heading.
//!
//! Calls: `output` writes the errors held in the state (no inputs); `update`
//! advances each with the exact Gauss–Markov transition. A graph adds them where
//! the autopilot uses its attitude: the bank the aircraft flies is the commanded
//! one less the roll error (the autopilot levels its estimate, not the truth), and
//! the flight-path angle it feeds back is the truth plus the pitch error (a `sum`
//! block each; `models/uav/silver_fox_uav.ron`).

use crate::gauss_markov::{GaussMarkov, GmStep};
use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, OutputCtx, OutputPort, StepError, UpdateCtx};
use shipland_framework::registry::Kind;
use shipland_framework::rng::RngStream;

/// Parameters of [`Ahrs`]; defaults in `models/sensors/ahrs.ron`.
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AhrsParams {
    /// σ of the roll error.
    #[schemars(extend("unit" = "deg", "range" = "[0, 45]"))]
    pub roll_sigma_deg: f64,
    /// σ of the pitch error.
    #[schemars(extend("unit" = "deg", "range" = "[0, 45]"))]
    pub pitch_sigma_deg: f64,
    /// σ of the heading error.
    #[schemars(extend("unit" = "deg", "range" = "[0, 180]"))]
    pub heading_sigma_deg: f64,
    /// Correlation time of all three.
    #[schemars(extend("unit" = "s", "range" = "(0, 1e5]"))]
    pub tau_s: f64,
}

#[derive(Serialize, Deserialize, Clone, Debug)]
struct AhrsState {
    /// (roll, pitch, heading) errors now [rad].
    errors: [f64; 3],
    rngs: [RngStream; 3],
}

/// Kind `ahrs`: roll, pitch and heading errors, each a first-order Gauss–Markov
/// process started stationary,
///
/// ```text
/// e ← e^(−Δt/τ) e + σ √(1 − e^(−2Δt/τ)) w
/// ```
///
/// Defaults: σ 0.5° in roll and pitch, 2° in heading (a small UAV's AHRS, est.),
/// τ 100 s (est.: the filter's slow biases).
///
/// # Ports
/// | port | type | unit | rate | feedthrough |
/// |---|---|---|---|---|
/// | out `roll_error` | `f64` | `rad` | the block's | — (no inputs) |
/// | out `pitch_error` | `f64` | `rad` | the block's | — |
/// | out `heading_error` | `f64` | `rad` | the block's | — |
pub struct Ahrs {
    steps: [GmStep; 3],
    state: AhrsState,
    outputs: [OutputPort<f64>; 3],
}

impl Kind for Ahrs {
    const NAME: &'static str = "ahrs";
    const SUMMARY: &'static str = "Attitude estimate errors: roll, pitch and heading as Gauss-Markov offsets";
    const DEFAULT_RATE_HZ: Option<f64> = Some(50.0);
    type Params = AhrsParams;
    fn defaults() -> String {
        include_str!("../../../models/sensors/ahrs.ron").to_string()
    }

    fn build(p: AhrsParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let sigmas = [p.roll_sigma_deg, p.pitch_sigma_deg, p.heading_sigma_deg].map(f64::to_radians);
        let names = ["roll", "pitch", "heading"];
        let outputs =
            names.map(|n| b.output::<f64>(&format!("{n}_error"), "rad", &format!("estimated minus true {n}")));
        let gms = sigmas.map(|s| GaussMarkov::new(s, p.tau_s));
        let mut rngs = names.map(|n| b.rng(n));
        let mut errors = [0.0; 3];
        for k in 0..3 {
            errors[k] = gms[k].stationary(&mut rngs[k]);
        }
        let dt = b.dt_s();
        Ok(Box::new(Ahrs {
            steps: gms.map(|g| g.step(dt)),
            state: AhrsState { errors, rngs },
            outputs,
        }))
    }
}

impl Component for Ahrs {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        for k in 0..3 {
            ctx.set(self.outputs[k], self.state.errors[k]);
        }
        Ok(())
    }

    fn update(&mut self, _ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        let s = &mut self.state;
        for k in 0..3 {
            s.errors[k] = self.steps[k].advance(s.errors[k], &mut s.rngs[k]);
        }
        Ok(())
    }

    shipland_framework::state_in_field!(state);
}

#[cfg(test)]
mod tests {
    use shipland_framework::harness::Harness;

    #[test]
    fn the_errors_have_their_sizes_and_wander_slowly() {
        let r = crate::registry();
        // Over 200 runs (seeds) each error's spread at t = 0 is its σ: stationary start.
        let mut roll = Vec::new();
        let mut heading = Vec::new();
        for seed in 0..400 {
            let mut h = Harness::with_seed(&r, "ahrs", "()", 50.0, seed).unwrap();
            h.step().unwrap();
            roll.push(h.f64("roll_error").unwrap().to_degrees());
            heading.push(h.f64("heading_error").unwrap().to_degrees());
        }
        let sd = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
        assert!((sd(&roll) - 0.5).abs() < 0.06, "roll σ {}", sd(&roll));
        assert!((sd(&heading) - 2.0).abs() < 0.25, "heading σ {}", sd(&heading));
        // Over one second (τ = 100 s) an error moves by ≈ σ √(2/100) ≈ 0.07°.
        let mut h = Harness::with_seed(&r, "ahrs", "()", 50.0, 3).unwrap();
        h.step().unwrap();
        let a = h.f64("pitch_error").unwrap();
        for _ in 0..50 {
            h.step().unwrap();
        }
        let b = h.f64("pitch_error").unwrap();
        assert!((a - b).abs().to_degrees() < 0.3, "{a} → {b}");
    }
}

//! `pitot`: the UAV's onboard airspeed, as its autopilot and its telemetry see it.
//!
//! Calls: `output` reads the true `airspeed` (feedthrough) and writes the lagged
//! value plus the run's bias and this step's white noise; `update` keeps the
//! lagged value and draws the next noise. The bias is drawn once, in `build`.

use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, InputPort, OutputCtx, OutputPort, StepError, UpdateCtx};
use shipland_framework::math;
use shipland_framework::registry::Kind;
use shipland_framework::rng::RngStream;

/// Parameters of [`Pitot`]; defaults in `models/sensors/pitot.ron`.
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PitotParams {
    /// Time constant of the first-order lag of the tubing and the filter (0: none).
    #[schemars(extend("unit" = "s", "range" = "[0, 100]"))]
    pub lag_s: f64,
    /// The bias is drawn once per run, uniform within ± this.
    #[schemars(extend("unit" = "m/s", "range" = "[0, 50]"))]
    pub bias_max_mps: f64,
    /// σ of the white noise, fresh at each of the sensor's steps.
    #[schemars(extend("unit" = "m/s", "range" = "[0, 50]"))]
    pub noise_sigma_mps: f64,
}

#[derive(Serialize, Deserialize, Clone, Debug)]
struct PitotState {
    /// The lagged airspeed at the last update [m/s] (none before the first).
    lagged: Option<f64>,
    bias: f64,
    white: f64,
    white_rng: RngStream,
}

/// Kind `pitot`: measured airspeed = lag(truth) + bias + noise,
///
/// ```text
/// x_k = x_{k−1} + (1 − e^(−Δt/τ)) (V_k − x_{k−1})   (x_0 = V_0),
/// V_pitot = x_k + b + n_k,    b ~ U(−b_max, b_max) once per run,   n ~ N(0, σ²)
/// ```
///
/// Defaults: white noise σ 0.5 m/s, lag 0.1 s, bias within ±0.3 m/s (Beard &
/// McLain, *Small Unmanned Aircraft*, the sensors chapter; est.).
///
/// # Ports
/// | port | type | unit | rate | feedthrough |
/// |---|---|---|---|---|
/// | in `airspeed` | `f64` | `m/s` | any | yes |
/// | out `airspeed` | `f64` | `m/s` | the block's | — |
/// | out `error` | `f64` | `m/s` | the block's | — (measured − true, for analysis) |
pub struct Pitot {
    a: f64,
    noise_sigma: f64,
    state: PitotState,
    truth: InputPort<f64>,
    airspeed: OutputPort<f64>,
    error: OutputPort<f64>,
}

impl Kind for Pitot {
    const NAME: &'static str = "pitot";
    const SUMMARY: &'static str = "Pitot airspeed: first-order lag, a bias per run, white noise";
    const DEFAULT_RATE_HZ: Option<f64> = Some(50.0);
    type Params = PitotParams;
    fn defaults() -> String {
        include_str!("../../../models/sensors/pitot.ron").to_string()
    }

    fn build(p: PitotParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let truth = b.input::<f64>("airspeed", "m/s", "true airspeed");
        let airspeed = b.output::<f64>("airspeed", "m/s", "measured airspeed");
        let error = b.output::<f64>("error", "m/s", "measured − true airspeed");
        b.feedthrough(truth, airspeed);
        b.feedthrough(truth, error);
        let a = if p.lag_s > 0.0 {
            1.0 - math::exp(-b.dt_s() / p.lag_s)
        } else {
            1.0
        };
        let bias = b.rng("bias").uniform_range(-p.bias_max_mps, p.bias_max_mps);
        let mut white_rng = b.rng("white");
        let white = p.noise_sigma_mps * white_rng.normal();
        Ok(Box::new(Pitot {
            a,
            noise_sigma: p.noise_sigma_mps,
            state: PitotState {
                lagged: None,
                bias,
                white,
                white_rng,
            },
            truth,
            airspeed,
            error,
        }))
    }
}

impl Pitot {
    fn lagged(&self, v: f64) -> f64 {
        match self.state.lagged {
            Some(x) => x + self.a * (v - x),
            None => v,
        }
    }
}

impl Component for Pitot {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let v = ctx.input(self.truth);
        let m = self.lagged(v) + self.state.bias + self.state.white;
        ctx.set(self.airspeed, m);
        ctx.set(self.error, m - v);
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        let v = ctx.input(self.truth);
        if !v.is_finite() {
            return Err(StepError(format!(
                "the true airspeed is {v}: check what feeds the pitot"
            )));
        }
        self.state.lagged = Some(self.lagged(v));
        self.state.white = self.noise_sigma * self.state.white_rng.normal();
        Ok(())
    }

    shipland_framework::state_in_field!(state);
}

#[cfg(test)]
mod tests {
    use shipland_framework::harness::Harness;
    use shipland_framework::value::Value;

    #[test]
    fn a_step_in_airspeed_is_followed_with_the_lag_and_the_errors_have_their_size() {
        let r = crate::registry();
        // Noise-free and unbiased: a first-order lag, 63 % after τ.
        let mut h = Harness::new(&r, "pitot", "(bias_max_mps: 0.0, noise_sigma_mps: 0.0)", 50.0).unwrap();
        h.set_input("airspeed", Value::F64(20.0)).unwrap();
        h.step().unwrap();
        assert_eq!(h.f64("airspeed").unwrap(), 20.0);
        h.set_input("airspeed", Value::F64(21.0)).unwrap();
        for _ in 0..5 {
            h.step().unwrap();
        }
        // After 5 updates at 21 (0.1 s = τ), the output of the next step holds a sixth.
        h.output_only().unwrap();
        let want = 21.0 - (-6.0f64 * 0.02 / 0.1).exp();
        assert!((h.f64("airspeed").unwrap() - want).abs() < 1e-12);
        // The shipped errors: the bias within ±0.3 m/s, the noise σ 0.5 m/s.
        let mut h = Harness::new(&r, "pitot", "()", 50.0).unwrap();
        h.set_input("airspeed", Value::F64(20.0)).unwrap();
        let mut e = Vec::new();
        for _ in 0..20_000 {
            h.step().unwrap();
            e.push(h.f64("error").unwrap());
        }
        let mean = e.iter().sum::<f64>() / e.len() as f64;
        let sd = (e.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / e.len() as f64).sqrt();
        assert!(mean.abs() <= 0.3 + 0.02, "bias {mean}");
        assert!((sd - 0.5).abs() < 0.02, "noise σ {sd}");
    }
}

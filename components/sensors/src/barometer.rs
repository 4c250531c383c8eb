//! `barometer`: a barometric altimeter's pressure altitude.
//!
//! Calls: `output` reads the true `altitude` (feedthrough: the sensor has no
//! dynamics of its own) and writes `truth + error`, where the error at the current
//! time is held in the state; `update` advances the drift over one period with the
//! exact Gauss–Markov transition and draws the next white noise. The bias is drawn
//! once, in `build`: one value per run, as a sensor calibrated before the flight
//! keeps its offset for the whole of it.
//!
//! Relative altitude (UAV baro − net baro) is made in a graph with a `sum` block of
//! signs `[1.0, -1.0]`; two independent sensors with the shipped defaults give it an
//! error of σ √2 · √(0.55² + 0.3² + 0.3²) ≈ 0.98 m (the paper's ≈ 1 m).

use crate::gauss_markov::{GaussMarkov, GmStep};
use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, InputPort, OutputCtx, OutputPort, StepError, UpdateCtx};
use shipland_framework::registry::Kind;
use shipland_framework::rng::RngStream;

/// Parameters of [`Barometer`]; defaults in `models/sensors/barometer.ron`.
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BarometerParams {
    /// σ of the bias drawn once per run.
    ///
    /// Up to 100 m: a 10 hPa change of the weather is 80 m of pressure altitude.
    #[schemars(extend("unit" = "m", "range" = "[0, 100]"))]
    pub bias_sigma_m: f64,
    /// σ of the Gauss–Markov drift.
    #[schemars(extend("unit" = "m", "range" = "[0, 100]"))]
    pub drift_sigma_m: f64,
    /// Correlation time of the drift.
    #[schemars(extend("unit" = "s", "range" = "(0, 1e5]"))]
    pub drift_tau_s: f64,
    /// σ of the white noise, fresh at each of the sensor's steps.
    #[schemars(extend("unit" = "m", "range" = "[0, 100]"))]
    pub noise_sigma_m: f64,
}

/// What the barometer remembers between steps.
#[derive(Serialize, Deserialize, Clone, Debug)]
struct BaroState {
    /// The bias of this run [m].
    bias: f64,
    /// The drift at the current time [m].
    drift: f64,
    /// The white noise at the current time [m].
    white: f64,
    /// Where stream `drift` stands.
    drift_rng: RngStream,
    /// Where stream `white` stands.
    white_rng: RngStream,
}

/// Kind `barometer`: pressure altitude = true altitude + bias + drift + noise,
///
/// ```text
/// h_baro(t) = h(t) + b + d(t) + n(t),     b ~ N(0, σ_b²) once per run,
/// d ← e^(−Δt/τ) d + σ_d √(1 − e^(−2Δt/τ)) w  (started stationary),   n ~ N(0, σ_n²)
/// ```
///
/// with Δt the block's period (default 20 Hz: a fresh sample at every step of the
/// 20 Hz path-following loop). Altitude is z Up in {U}, from sea level.
///
/// | port            | type  | unit | rate        | feedthrough   |
/// |-----------------|-------|------|-------------|---------------|
/// | in `altitude`   | `f64` | `m`  | the block's | → `altitude`  |
/// | out `altitude`  | `f64` | `m`  | the block's | from `altitude` |
/// | out `error`     | `f64` | `m`  | the block's | —             |
///
/// ```
/// # use shipland_framework::{harness::Harness, value::Value};
/// # let registry = shipland_sensors::registry();
/// let mut h = Harness::new(&registry, "barometer", "()", 20.0)?;
/// h.set_input("altitude", Value::F64(50.0))?;
/// h.step()?;
/// // The pressure altitude is the truth plus the error it reports.
/// assert_eq!(h.f64("altitude")?, 50.0 + h.f64("error")?);
/// assert!(h.f64("error")?.abs() < 4.0); // σ ≈ 0.7 m
/// # Ok::<(), String>(())
/// ```
pub struct Barometer {
    /// The drift's transition over one period.
    drift_step: GmStep,
    noise_sigma_m: f64,
    state: BaroState,
    truth: InputPort<f64>,
    altitude: OutputPort<f64>,
    error: OutputPort<f64>,
}

impl Kind for Barometer {
    const NAME: &'static str = "barometer";
    const SUMMARY: &'static str =
        "Barometric altimeter: altitude + bias (once per run) + Gauss-Markov drift + white noise";
    const DEFAULT_RATE_HZ: Option<f64> = Some(20.0);
    type Params = BarometerParams;
    fn defaults() -> String {
        include_str!("../../../models/sensors/barometer.ron").to_string()
    }

    fn build(p: BarometerParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        // The schema checked every number against its range.
        let (bias_sigma, drift_sigma, tau_s, noise_sigma) =
            (p.bias_sigma_m, p.drift_sigma_m, p.drift_tau_s, p.noise_sigma_m);
        let truth = b.input::<f64>("altitude", "m", "true altitude (z Up in {U})");
        let altitude = b.output::<f64>("altitude", "m", "pressure altitude: truth + error");
        let error = b.output::<f64>("error", "m", "bias + drift + noise, for analysis");
        b.feedthrough(truth, altitude);

        let drift_gm = GaussMarkov::new(drift_sigma, tau_s);
        let bias = bias_sigma * b.rng("bias").normal();
        let mut drift_rng = b.rng("drift");
        let mut white_rng = b.rng("white");
        let drift = drift_gm.stationary(&mut drift_rng);
        let white = noise_sigma * white_rng.normal();
        Ok(Box::new(Barometer {
            drift_step: drift_gm.step(b.dt_s()),
            noise_sigma_m: noise_sigma,
            state: BaroState {
                bias,
                drift,
                white,
                drift_rng,
                white_rng,
            },
            truth,
            altitude,
            error,
        }))
    }
}

impl Barometer {
    fn error_now(&self) -> f64 {
        self.state.bias + self.state.drift + self.state.white
    }
}

impl Component for Barometer {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let e = self.error_now();
        let h = ctx.input(self.truth);
        ctx.set(self.altitude, h + e);
        ctx.set(self.error, e);
        Ok(())
    }

    fn update(&mut self, _ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        let s = &mut self.state;
        s.drift = self.drift_step.advance(s.drift, &mut s.drift_rng);
        s.white = self.noise_sigma_m * s.white_rng.normal();
        Ok(())
    }

    shipland_framework::state_in_field!(state);
}

#[cfg(test)]
mod tests {
    use shipland_framework::harness::Harness;
    use shipland_framework::value::Value;

    #[test]
    fn refuses_bad_parameters_naming_them() {
        let err = |p: &str| Harness::new(&crate::registry(), "barometer", p, 20.0).err().unwrap();
        assert_eq!(
            err("(drift_tau_s: 0.0)"),
            "drift_tau_s must be within (0, 100000] s (got 0); correlation time of the drift"
        );
        assert_eq!(
            err("(bias_sigma_m: -0.55)"),
            "bias_sigma_m must be within [0, 100] m (got -0.55); σ of the bias drawn once per run"
        );
    }

    #[test]
    fn the_bias_stays_for_the_whole_run() {
        // Only the bias left: the error is one constant, and not zero.
        let mut h = Harness::with_seed(
            &crate::registry(),
            "barometer",
            "(drift_sigma_m: 0.0, noise_sigma_m: 0.0)",
            20.0,
            3,
        )
        .unwrap();
        h.set_input("altitude", Value::F64(10.0)).unwrap();
        h.step().unwrap();
        let b = h.f64("error").unwrap();
        assert_ne!(b, 0.0);
        for _ in 0..100 {
            h.step().unwrap();
            assert_eq!(h.f64("error").unwrap(), b);
            assert_eq!(h.f64("altitude").unwrap(), 10.0 + b);
        }
    }
}

//! `gps_error_source`: the DGPS common-mode error, one per fleet.
//!
//! Every receiver that applies the same differential corrections carries the same
//! residual of the reference station; this block makes it once, and each
//! `dgps_receiver` adds it through its `common_error` input, so two receivers'
//! errors differ only by their own parts (which is what makes a relative position,
//! e.g. UAV minus net, better than either absolute one).
//!
//! Calls: `output` writes the error at the current time; `update` advances it over
//! one period with the exact Gauss–Markov transition (see [`crate::gauss_markov`]).
//! The first value is drawn in `build` from the stationary distribution, so a run
//! starts in steady state and `output` never draws.

use crate::gauss_markov::{GaussMarkov, GmStep};
use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, OutputCtx, OutputPort, StepError, UpdateCtx, Vec3};
use shipland_framework::registry::Kind;
use shipland_framework::rng::RngStream;

/// Parameters of [`GpsErrorSource`]; defaults in `models/sensors/gps_common.ron`.
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GpsErrorSourceParams {
    /// Standard deviation of the common-mode error per horizontal axis (x East, y North).
    ///
    /// Up to 100 m, a receiver without corrections under selective availability.
    #[schemars(extend("unit" = "m", "range" = "[0, 100]"))]
    pub horizontal_sigma_m: f64,
    /// Standard deviation of the common-mode error's vertical axis (z Up).
    #[schemars(extend("unit" = "m", "range" = "[0, 100]"))]
    pub vertical_sigma_m: f64,
    /// Correlation time of the common-mode error, every axis.
    ///
    /// Up to 10⁵ s, a day.
    #[schemars(extend("unit" = "s", "range" = "(0, 1e5]"))]
    pub tau_s: f64,
}

/// What the source remembers between steps.
#[derive(Serialize, Deserialize, Clone, Debug)]
struct SourceState {
    /// The common-mode error at the current time, {U} [m].
    error: Vec3,
    /// Where stream `common` stands.
    rng: RngStream,
}

/// Kind `gps_error_source`: the common-mode DGPS error, per axis an independent
/// first-order Gauss–Markov process
///
/// ```text
/// e_i(t + Δt) = e^(−Δt/τ) e_i(t) + σ_i √(1 − e^(−2Δt/τ)) w_i,   σ_x = σ_y = σ_h, σ_z = σ_v
/// ```
///
/// started from its stationary distribution N(0, σ_i²). Its default rate is the
/// GPS rate, 5 Hz; any rate describes the same process (the update is exact).
///
/// | port        | type   | unit | rate                   | feedthrough |
/// |-------------|--------|------|------------------------|-------------|
/// | out `error` | `Vec3` | `m`  | the block's (5 Hz)     | —           |
///
/// ```
/// # use shipland_framework::harness::Harness;
/// # let registry = shipland_sensors::registry();
/// // The shipped defaults: σ 0.5 m horizontal, 1.5 m vertical, τ 1100 s.
/// let mut h = Harness::new(&registry, "gps_error_source", "()", 5.0)?;
/// h.step()?;
/// let e0 = shipland_sensors::vec3(&h, "error")?;
/// h.step()?;
/// let e1 = shipland_sensors::vec3(&h, "error")?;
/// // 0.2 s against τ = 1100 s: the error barely moves between two fixes.
/// assert!((e1[0] - e0[0]).abs() < 0.1 && (e1[2] - e0[2]).abs() < 0.1);
/// # Ok::<(), String>(())
/// ```
pub struct GpsErrorSource {
    /// The transition over one period, per axis.
    steps: [GmStep; 3],
    state: SourceState,
    error: OutputPort<Vec3>,
}

impl Kind for GpsErrorSource {
    const NAME: &'static str = "gps_error_source";
    const SUMMARY: &'static str = "DGPS common-mode error shared by every receiver: Gauss-Markov per axis";
    const DEFAULT_RATE_HZ: Option<f64> = Some(5.0);
    type Params = GpsErrorSourceParams;
    fn defaults() -> String {
        include_str!("../../../models/sensors/gps_common.ron").to_string()
    }

    fn build(p: GpsErrorSourceParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        // The schema checked every number against its range.
        let (sh, sv, tau_s) = (p.horizontal_sigma_m, p.vertical_sigma_m, p.tau_s);
        let error = b.output::<Vec3>("error", "m", "common-mode DGPS error in {U}, added by every receiver");
        let gms = [
            GaussMarkov::new(sh, tau_s),
            GaussMarkov::new(sh, tau_s),
            GaussMarkov::new(sv, tau_s),
        ];
        let dt = b.dt_s();
        let mut rng = b.rng("common");
        let e = [
            gms[0].stationary(&mut rng),
            gms[1].stationary(&mut rng),
            gms[2].stationary(&mut rng),
        ];
        Ok(Box::new(GpsErrorSource {
            steps: gms.map(|g| g.step(dt)),
            state: SourceState { error: e, rng },
            error,
        }))
    }
}

impl Component for GpsErrorSource {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        ctx.set(self.error, self.state.error);
        Ok(())
    }

    fn update(&mut self, _ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        let s = &mut self.state;
        for (e, step) in s.error.iter_mut().zip(&self.steps) {
            *e = step.advance(*e, &mut s.rng);
        }
        Ok(())
    }

    shipland_framework::state_in_field!(state);
}

#[cfg(test)]
mod tests {
    use shipland_framework::harness::Harness;

    #[test]
    fn refuses_bad_parameters_naming_them() {
        let reg = crate::registry();
        let err = |p: &str| Harness::new(&reg, "gps_error_source", p, 5.0).err().unwrap();
        assert_eq!(
            err("(tau_s: 0.0)"),
            "tau_s must be within (0, 100000] s (got 0); correlation time of the common-mode error, every axis"
        );
        assert_eq!(
            err("(vertical_sigma_m: -1.5)"),
            "vertical_sigma_m must be within [0, 100] m (got -1.5); standard deviation of the common-mode error's \
             vertical axis (z Up)"
        );
    }

    #[test]
    fn zero_sigma_gives_exactly_zero() {
        let mut h = Harness::new(
            &crate::registry(),
            "gps_error_source",
            "(horizontal_sigma_m: 0.0, vertical_sigma_m: 0.0)",
            5.0,
        )
        .unwrap();
        for _ in 0..10 {
            h.step().unwrap();
            assert_eq!(
                h.output("error").unwrap(),
                &shipland_framework::value::Value::Vec3([0.0; 3])
            );
        }
    }
}

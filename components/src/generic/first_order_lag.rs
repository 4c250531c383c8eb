//! `first_order_lag`: the first-order low-pass `τ ẏ = u − y`.
//!
//! Calls: `output` writes the state `y` (it does not read `u`, so the lag breaks
//! algebraic loops); `update` advances `y` over one period with `u` held constant
//! (zero-order hold), which the closed form solves exactly:
//! `y ← u + (y − u) · exp(−dt/τ)`.

use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, InputPort, OutputCtx, OutputPort, StepError, UpdateCtx};
use shipland_framework::math;
use shipland_framework::registry::Kind;

/// Parameters of [`FirstOrderLag`].
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct FirstOrderLagParams {
    /// The lag's time constant τ.
    #[schemars(extend("unit" = "s", "range" = "(0, inf)"))]
    pub tau_s: f64,
    /// The output `y` at t = 0, in the unit of `u`.
    pub y0: f64,
}

impl Default for FirstOrderLagParams {
    fn default() -> Self {
        FirstOrderLagParams { tau_s: 1.0, y0: 0.0 }
    }
}

/// What the lag remembers between steps.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
struct LagState {
    /// The output, in the unit of `u`.
    y: f64,
}

/// Kind `first_order_lag`: `τ ẏ = u − y`, exact for a sample-and-hold input.
///
/// Its step response is `y(t) = u + (y0 − u) · e^(−t/τ)` at every step, whatever
/// the ratio of period to τ: 63.2 % of the way at t = τ.
///
/// | port    | type  | unit | rate             | feedthrough        |
/// |---------|-------|------|------------------|--------------------|
/// | in `u`  | `f64` | `$u` | the block's rate | no (read in update) |
/// | out `y` | `f64` | `$u` | the block's rate | no (the state)     |
///
/// ```
/// # use shipland_framework::{harness::Harness, value::Value};
/// # let registry = shipland_components::registry();
/// let mut h = Harness::new(&registry, "first_order_lag", "(tau_s: 0.5)", 100.0)?;
/// h.set_input("u", Value::F64(1.0))?;
/// for _ in 0..50 {
///     h.step()?;
/// }
/// h.output_only()?; // y at t = 0.5 s = τ
/// assert!((h.f64("y")? - 0.632).abs() < 1e-3);
/// # Ok::<(), String>(())
/// ```
pub struct FirstOrderLag {
    /// exp(−dt/τ): the fraction of `y − u` left after one period.
    decay: f64,
    state: LagState,
    u: InputPort<f64>,
    y: OutputPort<f64>,
}

impl Kind for FirstOrderLag {
    const NAME: &'static str = "first_order_lag";
    const SUMMARY: &'static str = "First-order lag: tau dy/dt = u - y, discretised exactly";
    type Params = FirstOrderLagParams;
    fn defaults() -> String {
        shipland_framework::registry::defaults_of::<FirstOrderLagParams>()
    }

    fn build(p: FirstOrderLagParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        // The schema checked both: tau_s > 0, y0 finite.
        let (tau_s, y0) = (p.tau_s, p.y0);
        let u = b.input::<f64>("u", "$u", "the signal to follow");
        let y = b.output::<f64>("y", "$u", "u, lagged with time constant tau_s");
        let decay = math::exp(-b.dt_s() / tau_s);
        Ok(Box::new(FirstOrderLag {
            decay,
            state: LagState { y: y0 },
            u,
            y,
        }))
    }
}

impl Component for FirstOrderLag {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        ctx.set(self.y, self.state.y);
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        let u = ctx.input(self.u);
        self.state.y = u + (self.state.y - u) * self.decay;
        Ok(())
    }

    shipland_framework::state_in_field!(state);
}

#[cfg(test)]
mod tests {
    use shipland_framework::harness::Harness;
    use shipland_framework::math;
    use shipland_framework::value::Value;

    /// y after `n` steps of input `u` from `y0`.
    fn response(tau_s: f64, y0: f64, u: f64, rate_hz: f64, n: usize) -> f64 {
        let params = format!("(tau_s: {tau_s:?}, y0: {y0:?})");
        let mut h = Harness::new(&crate::registry(), "first_order_lag", &params, rate_hz).unwrap();
        h.set_input("u", Value::F64(u)).unwrap();
        for _ in 0..n {
            h.step().unwrap();
        }
        h.output_only().unwrap();
        h.f64("y").unwrap()
    }

    #[test]
    fn a_step_response_is_63_percent_of_the_way_at_tau() {
        // 50 steps of 10 ms: t = τ = 0.5 s.
        let y = response(0.5, 0.0, 1.0, 100.0, 50);
        assert!((y - 0.632).abs() < 5e-4, "y(τ) = {y}");
        // The discretisation is exact, so only rounding separates y from
        // 1 − e^(−1) (see the bound in matches_the_closed_form_at_every_rate).
        let want = 1.0 - math::exp(-1.0);
        assert!((y - want).abs() <= 4.0 * 50.0 * f64::EPSILON, "y(τ) = {y}, want {want}");
    }

    #[test]
    fn matches_the_closed_form_at_every_rate() {
        let (tau_s, y0, u) = (0.8, 2.0, -1.0);
        for (rate_hz, n) in [(1000.0, 2000), (100.0, 137), (2.0, 3)] {
            let t = n as f64 / rate_hz;
            let want = u + (y0 - u) * math::exp(-t / tau_s);
            let got = response(tau_s, y0, u, rate_hz, n);
            // decay = exp(−dt/τ) is within 1 ulp, so decay^n is within n ulp of
            // e^(−t/τ) in relative terms; each step also rounds twice (≤ 2ε·|y|,
            // never amplified since decay < 1). Both scale with |y0 − u|.
            let tol = 4.0 * n as f64 * f64::EPSILON * (y0 - u).abs();
            assert!(
                (got - want).abs() <= tol,
                "{rate_hz} Hz, t = {t} s: y = {got}, want {want} ± {tol:e}"
            );
        }
    }

    #[test]
    fn its_output_is_the_state_not_the_input() {
        let mut h = Harness::new(&crate::registry(), "first_order_lag", "(y0: 3.0)", 10.0).unwrap();
        h.set_input("u", Value::F64(100.0)).unwrap();
        h.step().unwrap();
        assert_eq!(h.f64("y").unwrap(), 3.0);
        assert!(h.declaration().feedthrough.is_empty());
    }

    #[test]
    fn a_restored_state_resumes_the_same_response() {
        let mut h = Harness::new(&crate::registry(), "first_order_lag", "(tau_s: 0.3)", 50.0).unwrap();
        h.set_input("u", Value::F64(1.0)).unwrap();
        for _ in 0..7 {
            h.step().unwrap();
        }
        let saved = h.save_state().unwrap();
        let mut again = Harness::new(&crate::registry(), "first_order_lag", "(tau_s: 0.3)", 50.0).unwrap();
        again.load_state(&saved).unwrap();
        again.set_input("u", Value::F64(1.0)).unwrap();
        for _ in 0..5 {
            h.step().unwrap();
            again.step().unwrap();
            assert_eq!(h.f64("y").unwrap().to_bits(), again.f64("y").unwrap().to_bits());
        }
    }

    #[test]
    fn refuses_a_time_constant_that_is_not_positive() {
        let err = Harness::new(&crate::registry(), "first_order_lag", "(tau_s: -1.0)", 10.0)
            .err()
            .unwrap();
        assert_eq!(err, "tau_s must be > 0 s (got -1); the lag's time constant τ");
        let err = Harness::new(&crate::registry(), "first_order_lag", "(tau_s: 0.0)", 10.0)
            .err()
            .unwrap();
        assert_eq!(err, "tau_s must be > 0 s (got 0); the lag's time constant τ");
    }
}

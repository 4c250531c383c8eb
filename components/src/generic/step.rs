//! `step`: a source that switches from one value to another at a given time.
//!
//! Calls: `output` compares the step's time (integer nanoseconds) with the switch
//! time and writes `initial` or `final`; there is no state to advance.

use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, OutputCtx, OutputPort, StepError};
use shipland_framework::registry::Kind;
use shipland_framework::time::Time;

/// Parameters of [`Step`].
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct StepParams {
    /// The output before `time_s`, in `unit`.
    pub initial: f64,
    /// The output from `time_s` on, in `unit` (written `final` in RON).
    #[serde(rename = "final")]
    pub final_value: f64,
    /// The switch time, rounded to the nearest nanosecond.
    #[schemars(extend("unit" = "s", "range" = "[0, inf)"))]
    pub time_s: f64,
    /// The unit of `y`; `"1"`: dimensionless.
    pub unit: String,
}

impl Default for StepParams {
    fn default() -> Self {
        StepParams {
            initial: 0.0,
            final_value: 1.0,
            time_s: 1.0,
            unit: "1".to_string(),
        }
    }
}

/// Kind `step`: `y = initial` for `t < time_s`, `y = final` for `t ≥ time_s`.
///
/// The comparison is made in integer nanoseconds, so a switch time that falls on a
/// step switches exactly at that step; one between steps switches at the next step.
///
/// | port    | type  | unit   | rate             | feedthrough |
/// |---------|-------|--------|------------------|-------------|
/// | out `y` | `f64` | `unit` | the block's rate | —           |
///
/// ```
/// # use shipland_framework::harness::Harness;
/// # let registry = shipland_components::registry();
/// let mut h = Harness::new(&registry, "step", "(initial: 0.0, final: 5.0, time_s: 0.1)", 10.0)?;
/// h.step()?; // t = 0 s
/// assert_eq!(h.f64("y")?, 0.0);
/// h.step()?; // t = 0.1 s
/// assert_eq!(h.f64("y")?, 5.0);
/// # Ok::<(), String>(())
/// ```
pub struct Step {
    initial: f64,
    final_value: f64,
    switch: Time,
    y: OutputPort<f64>,
}

impl Kind for Step {
    const NAME: &'static str = "step";
    const SUMMARY: &'static str = "Step source: y = initial before time_s, final from then on";
    type Params = StepParams;
    fn defaults() -> String {
        shipland_framework::registry::defaults_of::<StepParams>()
    }

    fn build(p: StepParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        // The schema checked every number (finite; time_s ≥ 0).
        let (initial, final_value, time_s) = (p.initial, p.final_value, p.time_s);
        let switch = Time::from_secs_f64(time_s).ok_or_else(|| {
            format!("time_s is too large (got {time_s}); the time at which y switches from initial to final")
        })?;
        let y = b.output::<f64>("y", &p.unit, "initial before time_s, final from then on");
        Ok(Box::new(Step {
            initial,
            final_value,
            switch,
            y,
        }))
    }
}

impl Component for Step {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let y = if ctx.time() >= self.switch {
            self.final_value
        } else {
            self.initial
        };
        ctx.set(self.y, y);
        Ok(())
    }

    // Stateless: the output is a function of time alone.
    shipland_framework::stateless!();
}

#[cfg(test)]
mod tests {
    use shipland_framework::harness::Harness;

    /// The outputs of the first `n` steps.
    fn run(params: &str, rate_hz: f64, n: usize) -> Vec<f64> {
        let mut h = Harness::new(&crate::registry(), "step", params, rate_hz).unwrap();
        (0..n)
            .map(|_| {
                h.step().unwrap();
                h.f64("y").unwrap()
            })
            .collect()
    }

    #[test]
    fn switches_exactly_at_its_time() {
        // 0.3 s is not exact in binary; at 100 Hz it is step 30 all the same.
        let y = run("(initial: 1.0, final: -3.0, time_s: 0.3)", 100.0, 40);
        assert!(y[..30].iter().all(|&v| v == 1.0), "{y:?}");
        assert!(y[30..].iter().all(|&v| v == -3.0), "{y:?}");
    }

    #[test]
    fn a_time_between_steps_switches_at_the_next_step() {
        let y = run("(initial: 0.0, final: 1.0, time_s: 0.305)", 100.0, 40);
        assert_eq!(y.iter().position(|&v| v == 1.0), Some(31));
    }

    #[test]
    fn a_step_at_zero_is_final_from_the_start() {
        assert_eq!(run("(initial: 0.0, final: 2.0, time_s: 0.0)", 10.0, 2), [2.0, 2.0]);
    }

    #[test]
    fn refuses_a_negative_time() {
        let err = Harness::new(&crate::registry(), "step", "(time_s: -1.0)", 10.0)
            .err()
            .unwrap();
        assert_eq!(
            err,
            "time_s must be ≥ 0 s (got -1); the switch time, rounded to the nearest nanosecond"
        );
        let err = Harness::new(&crate::registry(), "step", "(final: NaN)", 10.0)
            .err()
            .unwrap();
        assert_eq!(
            err,
            "final must be a finite number (got NaN); the output from `time_s` on, in `unit` (written `final` in RON)"
        );
    }
}

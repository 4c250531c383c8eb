//! `constant`: a source that holds one value.
//!
//! Calls: `output` writes `value` at every step; there is no state to advance.

use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, OutputCtx, OutputPort, StepError};
use shipland_framework::registry::Kind;

/// Parameters of [`Constant`].
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ConstantParams {
    /// The value of `y`, in `unit`.
    pub value: f64,
    /// The unit of `y` (`"1"`: dimensionless).
    pub unit: String,
}

impl Default for ConstantParams {
    fn default() -> Self {
        ConstantParams {
            value: 0.0,
            unit: "1".to_string(),
        }
    }
}

/// Kind `constant`: `y = value` at every step.
///
/// | port    | type  | unit   | rate             | feedthrough |
/// |---------|-------|--------|------------------|-------------|
/// | out `y` | `f64` | `unit` | the block's rate | —           |
///
/// ```
/// # use shipland_framework::harness::Harness;
/// # let registry = shipland_components::registry();
/// let mut h = Harness::new(&registry, "constant", "(value: 9.81, unit: \"m/s^2\")", 100.0)?;
/// h.step()?;
/// assert_eq!(h.f64("y")?, 9.81);
/// # Ok::<(), String>(())
/// ```
pub struct Constant {
    value: f64,
    y: OutputPort<f64>,
}

impl Kind for Constant {
    const NAME: &'static str = "constant";
    const SUMMARY: &'static str = "Constant source: y = value";
    type Params = ConstantParams;
    fn defaults() -> String {
        shipland_framework::registry::defaults_of::<ConstantParams>()
    }

    fn build(p: ConstantParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let value = p.value; // finite: the schema checked it
        let y = b.output::<f64>("y", &p.unit, "the constant value");
        Ok(Box::new(Constant { value, y }))
    }
}

impl Component for Constant {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        ctx.set(self.y, self.value);
        Ok(())
    }

    // Stateless: the state is `()`, which saves as no bytes.
    shipland_framework::stateless!();
}

#[cfg(test)]
mod tests {
    use shipland_framework::harness::Harness;
    use shipland_framework::value::Unit;

    #[test]
    fn holds_its_value_in_its_unit() {
        let mut h = Harness::new(&crate::registry(), "constant", "(value: -2.5, unit: \"m\")", 10.0).unwrap();
        for _ in 0..3 {
            h.step().unwrap();
            assert_eq!(h.f64("y").unwrap(), -2.5);
        }
        assert_eq!(h.declaration().outputs[0].unit, Unit::new("m"));
        assert!(h.declaration().inputs.is_empty());
    }

    #[test]
    fn refuses_a_non_finite_value() {
        let err = Harness::new(&crate::registry(), "constant", "(value: inf)", 10.0)
            .err()
            .unwrap();
        assert_eq!(
            err,
            "value must be a finite number (got inf); the value of `y`, in `unit`"
        );
    }
}

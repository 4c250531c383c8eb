//! `sum`: a weighted sum of N inputs.
//!
//! Calls: `output` reads every input (all feedthrough) and writes
//! `y = Σ signs[i] · u(i+1)`, summed in input order; there is no state.

use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, InputPort, OutputCtx, OutputPort, StepError};
use shipland_framework::registry::Kind;

/// Parameters of [`Sum`].
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SumParams {
    /// The factors of the inputs, usually `1.0` or `-1.0`: entry `i` multiplies input
    /// `u{i+1}`, and the length is the number of inputs (`[1.0, 1.0]`: `y = u1 + u2`).
    pub signs: Vec<f64>,
}

impl Default for SumParams {
    fn default() -> Self {
        SumParams { signs: vec![1.0, 1.0] }
    }
}

/// Kind `sum`: `y = signs[0]·u1 + signs[1]·u2 + … + signs[N−1]·uN`.
///
/// All ports share the unit variable `$u`, bound by the first connection that
/// reaches any of them.
///
/// | port                | type  | unit | rate             | feedthrough |
/// |---------------------|-------|------|------------------|-------------|
/// | in `u1` … `uN`      | `f64` | `$u` | the block's rate | → `y`       |
/// | out `y`             | `f64` | `$u` | the block's rate | from all    |
///
/// ```
/// # use shipland_framework::{harness::Harness, value::Value};
/// # let registry = shipland_components::registry();
/// // An error signal: reference minus measurement.
/// let mut h = Harness::new(&registry, "sum", "(signs: [1.0, -1.0])", 100.0)?;
/// h.set_input("u1", Value::F64(10.0))?;
/// h.set_input("u2", Value::F64(7.0))?;
/// h.step()?;
/// assert_eq!(h.f64("y")?, 3.0);
/// # Ok::<(), String>(())
/// ```
pub struct Sum {
    terms: Vec<(f64, InputPort<f64>)>,
    y: OutputPort<f64>,
}

impl Kind for Sum {
    const NAME: &'static str = "sum";
    const SUMMARY: &'static str = "Weighted sum: y = Σ signs[i] u(i+1)";
    type Params = SumParams;
    fn defaults() -> String {
        shipland_framework::registry::defaults_of::<SumParams>()
    }

    fn build(p: SumParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        if p.signs.is_empty() {
            return Err(
                "signs must list at least one factor (got []); one per input u1, u2, …, \
                        e.g. [1.0, -1.0] for y = u1 − u2"
                    .to_string(),
            );
        }
        let y = b.output::<f64>("y", "$u", "the weighted sum of the inputs");
        let mut terms = Vec::with_capacity(p.signs.len());
        for (i, &sign) in p.signs.iter().enumerate() {
            let name = format!("u{}", i + 1);
            let u = b.input::<f64>(&name, "$u", &format!("term {} of the sum, times {sign}", i + 1));
            b.feedthrough(u, y);
            terms.push((sign, u));
        }
        Ok(Box::new(Sum { terms, y }))
    }
}

impl Component for Sum {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let y = self.terms.iter().fold(0.0, |acc, &(sign, u)| acc + sign * ctx.input(u));
        ctx.set(self.y, y);
        Ok(())
    }

    // Stateless: the output is a function of the inputs alone.
    shipland_framework::stateless!();
}

#[cfg(test)]
mod tests {
    use shipland_framework::harness::Harness;
    use shipland_framework::value::{Unit, Value};

    #[test]
    fn sums_its_inputs_with_their_signs() {
        let mut h = Harness::new(&crate::registry(), "sum", "(signs: [1.0, -1.0, 0.5])", 10.0).unwrap();
        for (name, u) in [("u1", 3.0), ("u2", 2.0), ("u3", 4.0)] {
            h.set_input(name, Value::F64(u)).unwrap();
        }
        h.step().unwrap();
        // 3 − 2 + 0.5·4, exact in binary.
        assert_eq!(h.f64("y").unwrap(), 3.0);
        let d = h.declaration();
        let names: Vec<&str> = d.inputs.iter().map(|i| i.port.name.as_str()).collect();
        assert_eq!(names, ["u1", "u2", "u3"]);
        assert_eq!(d.feedthrough, [(0, 0), (1, 0), (2, 0)]);
        assert!(d.inputs.iter().all(|i| i.port.unit == Unit::new("$u")));
        assert_eq!(d.outputs[0].unit, Unit::new("$u"));
    }

    #[test]
    fn defaults_to_the_sum_of_two() {
        let mut h = Harness::new(&crate::registry(), "sum", "()", 10.0).unwrap();
        h.set_input("u1", Value::F64(1.25)).unwrap();
        h.set_input("u2", Value::F64(2.5)).unwrap();
        h.step().unwrap();
        assert_eq!(h.f64("y").unwrap(), 3.75);
    }

    #[test]
    fn refuses_no_inputs_and_non_finite_signs() {
        let err = Harness::new(&crate::registry(), "sum", "(signs: [])", 10.0)
            .err()
            .unwrap();
        assert_eq!(
            err,
            "signs must list at least one factor (got []); one per input u1, u2, …, e.g. [1.0, -1.0] for y = u1 − u2"
        );
        let err = Harness::new(&crate::registry(), "sum", "(signs: [1.0, NaN])", 10.0)
            .err()
            .unwrap();
        assert_eq!(
            err,
            "signs[1] must be a finite number (got NaN); the factors of the inputs, usually `1.0` or `-1.0`"
        );
    }
}

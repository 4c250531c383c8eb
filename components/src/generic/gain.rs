//! `gain`: multiplies its input by a constant.
//!
//! Calls: `output` reads `u` (feedthrough) and writes `y = k u`; there is no state.

use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, InputPort, OutputCtx, OutputPort, StepError};
use shipland_framework::registry::Kind;

/// Parameters of [`Gain`].
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct GainParams {
    /// The gain factor, in `unit_out` per `unit_in`.
    pub k: f64,
    /// The unit of `u`, e.g. `Some("m")`; `None`: `u` takes the unit it is wired to
    /// (`$u`), or `unit_out` when only that is given.
    pub unit_in: Option<String>,
    /// The unit of `y`, e.g. `Some("m/s")`; `None`: `y` has the unit of `u`. (To change
    /// units of one dimension, use `unit_convert`: a gain only relabels.)
    pub unit_out: Option<String>,
}

impl Default for GainParams {
    fn default() -> Self {
        GainParams {
            k: 1.0,
            unit_in: None,
            unit_out: None,
        }
    }
}

/// Kind `gain`: `y = k · u`.
///
/// With neither unit given, `u` and `y` share the unit variable `$u`, bound by the
/// first connection that reaches either; with one given, both have it; with both,
/// `k` converts between them (e.g. `k: 3.28084, unit_in: Some("m"), unit_out: Some("ft")`).
///
/// | port    | type  | unit                      | rate             | feedthrough |
/// |---------|-------|---------------------------|------------------|-------------|
/// | in `u`  | `f64` | `unit_in` (default `$u`)  | the block's rate | → `y`       |
/// | out `y` | `f64` | `unit_out` (default `$u`) | the block's rate | from `u`    |
///
/// ```
/// # use shipland_framework::{harness::Harness, value::Value};
/// # let registry = shipland_components::registry();
/// let mut h = Harness::new(&registry, "gain", "(k: 2.0)", 100.0)?;
/// h.set_input("u", Value::F64(3.0))?;
/// h.step()?;
/// assert_eq!(h.f64("y")?, 6.0);
/// # Ok::<(), String>(())
/// ```
pub struct Gain {
    k: f64,
    u: InputPort<f64>,
    y: OutputPort<f64>,
}

impl Kind for Gain {
    const NAME: &'static str = "gain";
    const SUMMARY: &'static str = "Gain: y = k u";
    type Params = GainParams;
    fn defaults() -> String {
        shipland_framework::registry::defaults_of::<GainParams>()
    }

    fn build(p: GainParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let k = p.k; // finite: the schema checked it
        let (unit_in, unit_out) = match (p.unit_in, p.unit_out) {
            (None, None) => ("$u".to_string(), "$u".to_string()),
            (Some(a), None) => (a.clone(), a),
            (None, Some(b)) => (b.clone(), b),
            (Some(a), Some(b)) => (a, b),
        };
        let u = b.input::<f64>("u", &unit_in, "the signal to scale");
        let y = b.output::<f64>("y", &unit_out, "k times u");
        b.feedthrough(u, y);
        Ok(Box::new(Gain { k, u, y }))
    }
}

impl Component for Gain {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let y = self.k * ctx.input(self.u);
        ctx.set(self.y, y);
        Ok(())
    }

    // Stateless: the output is a function of the input alone.
    shipland_framework::stateless!();
}

#[cfg(test)]
mod tests {
    use shipland_framework::harness::Harness;
    use shipland_framework::value::{Unit, Value};

    fn units(params: &str) -> (Unit, Unit) {
        let h = Harness::new(&crate::registry(), "gain", params, 10.0).unwrap();
        let d = h.declaration();
        (d.inputs[0].port.unit.clone(), d.outputs[0].unit.clone())
    }

    #[test]
    fn scales_its_input_within_the_same_step() {
        let mut h = Harness::new(&crate::registry(), "gain", "(k: -2.5)", 10.0).unwrap();
        for u in [4.0, -0.5, 0.0] {
            h.set_input("u", Value::F64(u)).unwrap();
            h.step().unwrap();
            // -2.5 · u is exact for these u.
            assert_eq!(h.f64("y").unwrap(), -2.5 * u);
        }
        assert_eq!(h.declaration().feedthrough, [(0, 0)]);
    }

    #[test]
    fn units_follow_the_connection_unless_given() {
        assert_eq!(units("()"), (Unit::new("$u"), Unit::new("$u")));
        assert_eq!(units("(unit_in: Some(\"m\"))"), (Unit::new("m"), Unit::new("m")));
        assert_eq!(units("(unit_out: Some(\"rad\"))"), (Unit::new("rad"), Unit::new("rad")));
        assert_eq!(
            units("(k: 3.28084, unit_in: Some(\"m\"), unit_out: Some(\"ft\"))"),
            (Unit::new("m"), Unit::new("ft"))
        );
    }

    #[test]
    fn refuses_a_non_finite_factor() {
        let err = Harness::new(&crate::registry(), "gain", "(k: -inf)", 10.0)
            .err()
            .unwrap();
        assert_eq!(
            err,
            "k must be a finite number (got -inf); the gain factor, in `unit_out` per `unit_in`"
        );
    }
}

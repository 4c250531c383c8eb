//! `split_vec3` and `join_vec3`: between a 3-vector and its three components.
//!
//! Calls: `output` reads the input(s) (feedthrough) and writes the other form; there
//! is no state. A typical use: the altitude `z` of a `position` for a barometer.

use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, InputPort, OutputCtx, OutputPort, StepError, Vec3};
use shipland_framework::registry::Kind;

/// Parameters of [`SplitVec3`] and [`JoinVec3`]: none.
#[derive(Serialize, Deserialize, Clone, Debug, Default, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct NoParams {}

/// Kind `split_vec3`: `x, y, z` of `u`. All ports share the unit `$u`.
///
/// | port              | type   | unit | rate             | feedthrough |
/// |-------------------|--------|------|------------------|-------------|
/// | in `u`            | `Vec3` | `$u` | the block's rate | → all       |
/// | out `x`, `y`, `z` | `f64`  | `$u` | the block's rate | from `u`    |
///
/// ```
/// # use shipland_framework::{harness::Harness, value::Value};
/// # let registry = shipland_components::registry();
/// let mut h = Harness::new(&registry, "split_vec3", "()", 100.0)?;
/// h.set_input("u", Value::Vec3([1.0, 2.0, 3.0]))?;
/// h.step()?;
/// assert_eq!(h.f64("z")?, 3.0);
/// # Ok::<(), String>(())
/// ```
pub struct SplitVec3 {
    u: InputPort<Vec3>,
    out: [OutputPort<f64>; 3],
}

impl Kind for SplitVec3 {
    const NAME: &'static str = "split_vec3";
    const SUMMARY: &'static str = "Components of a 3-vector: x, y, z = u";
    type Params = NoParams;
    fn defaults() -> String {
        "()".into()
    }
    fn build(_: NoParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let u = b.input::<Vec3>("u", "$u", "the vector");
        let out = ["x", "y", "z"].map(|n| b.output::<f64>(n, "$u", "one component of u"));
        for o in out {
            b.feedthrough(u, o);
        }
        Ok(Box::new(SplitVec3 { u, out }))
    }
}

impl Component for SplitVec3 {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let v = ctx.input(self.u);
        for (o, x) in self.out.into_iter().zip(v) {
            ctx.set(o, x);
        }
        Ok(())
    }
    shipland_framework::stateless!();
}

/// Kind `join_vec3`: `y = (x, y, z)`. All ports share the unit `$u`.
///
/// | port                   | type   | unit | rate             | feedthrough |
/// |------------------------|--------|------|------------------|-------------|
/// | in `x`, `y`, `z`       | `f64`  | `$u` | the block's rate | → `v`       |
/// | out `v`                | `Vec3` | `$u` | the block's rate | from all    |
///
/// ```
/// # use shipland_framework::{harness::Harness, value::Value};
/// # let registry = shipland_components::registry();
/// let mut h = Harness::new(&registry, "join_vec3", "()", 100.0)?;
/// h.set_input("x", Value::F64(1.0))?;
/// h.set_input("z", Value::F64(3.0))?;
/// h.step()?;
/// assert_eq!(h.output("v")?, &Value::Vec3([1.0, 0.0, 3.0]));
/// # Ok::<(), String>(())
/// ```
pub struct JoinVec3 {
    inputs: [InputPort<f64>; 3],
    v: OutputPort<Vec3>,
}

impl Kind for JoinVec3 {
    const NAME: &'static str = "join_vec3";
    const SUMMARY: &'static str = "A 3-vector from components: v = (x, y, z)";
    type Params = NoParams;
    fn defaults() -> String {
        "()".into()
    }
    fn build(_: NoParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let inputs = ["x", "y", "z"].map(|n| b.input::<f64>(n, "$u", "one component of v"));
        let v = b.output::<Vec3>("v", "$u", "the vector");
        for i in inputs {
            b.feedthrough(i, v);
        }
        Ok(Box::new(JoinVec3 { inputs, v }))
    }
}

impl Component for JoinVec3 {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let v = self.inputs.map(|i| ctx.input(i));
        ctx.set(self.v, v);
        Ok(())
    }
    shipland_framework::stateless!();
}

//! Helpers of the end-to-end tests: a registry with this crate's kinds plus two
//! tiny test-only blocks (a constant source and a difference), since the generic
//! blocks live in `shipland-components`, which depends on this crate.

#![allow(dead_code, reason = "each test file uses a part of this module")]

use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, InputPort, OutputCtx, OutputPort, StepError};
use shipland_framework::registry::{Kind, Registry};
use shipland_framework::value::Value;

#[derive(Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ConstParams {
    pub value: [f64; 3],
}

/// `test_const`: outputs `y` (Vec3, m) = `value`, and `z` (f64, m) = `value[2]`.
pub struct TestConst {
    value: [f64; 3],
    y: OutputPort<[f64; 3]>,
    z: OutputPort<f64>,
}

impl Kind for TestConst {
    const NAME: &'static str = "test_const";
    const SUMMARY: &'static str = "test only: a constant position";
    type Params = ConstParams;
    fn defaults() -> String {
        "(value: (0.0, 0.0, 0.0))".to_string()
    }
    fn build(p: ConstParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let y = b.output::<[f64; 3]>("y", "m", "the constant");
        let z = b.output::<f64>("z", "m", "its third component");
        Ok(Box::new(TestConst { value: p.value, y, z }))
    }
}

impl Component for TestConst {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        ctx.set(self.y, self.value);
        ctx.set(self.z, self.value[2]);
        Ok(())
    }
    shipland_framework::stateless!();
}

#[derive(Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct NoParams {}

/// `test_difference`: `y = u1 − u2` (f64, m), feedthrough: what `sum` with signs
/// `[1.0, -1.0]` does in a real graph.
pub struct TestDifference {
    u1: InputPort<f64>,
    u2: InputPort<f64>,
    y: OutputPort<f64>,
}

impl Kind for TestDifference {
    const NAME: &'static str = "test_difference";
    const SUMMARY: &'static str = "test only: y = u1 - u2";
    type Params = NoParams;
    fn defaults() -> String {
        "()".to_string()
    }
    fn build(_: NoParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let u1 = b.input::<f64>("u1", "m", "minuend");
        let u2 = b.input::<f64>("u2", "m", "subtrahend");
        let y = b.output::<f64>("y", "m", "u1 - u2");
        b.feedthrough(u1, y);
        b.feedthrough(u2, y);
        Ok(Box::new(TestDifference { u1, u2, y }))
    }
}

impl Component for TestDifference {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let y = ctx.input(self.u1) - ctx.input(self.u2);
        ctx.set(self.y, y);
        Ok(())
    }
    shipland_framework::stateless!();
}

/// This crate's kinds and the two test blocks.
pub fn registry() -> Registry {
    let mut r = shipland_sensors::registry();
    r.register::<TestConst>().register::<TestDifference>();
    r
}

/// The current value of signal `name` (`path.port`) of a running simulation.
pub fn signal<'a>(sim: &'a shipland_framework::exec::Simulation, name: &str) -> &'a Value {
    let i = sim.model().signal(name).unwrap_or_else(|| panic!("no signal {name}"));
    &sim.signals()[i]
}

pub fn vec3(v: &Value) -> [f64; 3] {
    match v {
        Value::Vec3(x) => *x,
        other => panic!("{other} is not a Vec3"),
    }
}

pub fn f64_of(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a scalar"))
}

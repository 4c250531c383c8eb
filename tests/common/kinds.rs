//! Test-only kinds that exercise what the built-in ones do not: byte packets, a
//! default rate that follows the parameters, a data file, a state that cannot be saved.

use serde::{Deserialize, Serialize};
use shipland_framework::component::{
    Builder, Bytes, Component, InputPort, OutputCtx, OutputPort, StepError, UpdateCtx,
};
use shipland_framework::registry::{Kind, Registry};
use shipland_framework::state::StateError;
use shipland_framework::value::ValueType;

#[derive(Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct NoParams {}

/// `test_packet_source`: at each of its steps, a packet holding its step count.
pub struct PacketSource {
    y: OutputPort<Bytes>,
    n: u8,
}

impl Kind for PacketSource {
    const NAME: &'static str = "test_packet_source";
    const SUMMARY: &'static str = "test only: one byte packet per step";
    type Params = NoParams;
    fn defaults() -> String {
        "()".into()
    }
    fn build(_: NoParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let y = b.output_of::<Bytes>("y", ValueType::Bytes { max_len: 8 }, "1", "a packet");
        Ok(Box::new(PacketSource { y, n: 0 }))
    }
}

impl Component for PacketSource {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        ctx.set(self.y, &[self.n]);
        Ok(())
    }
    fn update(&mut self, _: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        self.n = self.n.wrapping_add(1);
        Ok(())
    }
    shipland_framework::state_in_field!(n);
}

/// `test_packet_count`: counts the packets it receives and the steps at which its
/// scalar input `x` is fresh; reports both.
pub struct PacketCount {
    u: InputPort<Bytes>,
    x: InputPort<f64>,
    state: (u64, u64, u64),
}

impl Kind for PacketCount {
    const NAME: &'static str = "test_packet_count";
    const SUMMARY: &'static str = "test only: counts packets and fresh values";
    type Params = NoParams;
    fn defaults() -> String {
        "()".into()
    }
    fn build(_: NoParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let u = b.input_of::<Bytes>("u", ValueType::Bytes { max_len: 8 }, "1", "packets");
        let x = b.optional_input::<f64>("x", "1", "any scalar", shipland_framework::value::Value::F64(0.0));
        Ok(Box::new(PacketCount { u, x, state: (0, 0, 0) }))
    }
}

impl Component for PacketCount {
    fn output(&mut self, _: &mut OutputCtx<'_>) -> Result<(), StepError> {
        Ok(())
    }
    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        if !ctx.input(self.u).is_empty() {
            self.state.0 += 1;
        }
        if ctx.is_fresh(self.x) {
            self.state.1 += 1;
        }
        self.state.2 += 1;
        ctx.report("packets", self.state.0);
        ctx.report("fresh_x", self.state.1);
        ctx.report("steps", self.state.2);
        Ok(())
    }
    shipland_framework::state_in_field!(state);
}

/// `test_stepper`: its default rate is `1 / step_s`.
#[derive(Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct StepperParams {
    /// Its step.
    #[schemars(extend("unit" = "s", "range" = "(0, 10]"))]
    pub step_s: f64,
}

impl Default for StepperParams {
    fn default() -> Self {
        StepperParams { step_s: 0.1 }
    }
}

pub struct Stepper {
    y: OutputPort<f64>,
}

impl Kind for Stepper {
    const NAME: &'static str = "test_stepper";
    const SUMMARY: &'static str = "test only: a default rate from its parameters";
    type Params = StepperParams;
    fn defaults() -> String {
        shipland_framework::registry::defaults_of::<StepperParams>()
    }
    fn default_rate_hz(p: &StepperParams) -> Option<f64> {
        Some(1.0 / p.step_s)
    }
    fn build(_: StepperParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let y = b.output::<f64>("y", "s", "its time");
        Ok(Box::new(Stepper { y }))
    }
}

impl Component for Stepper {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let t = ctx.time_s();
        ctx.set(self.y, t);
        Ok(())
    }
    shipland_framework::stateless!();
}

/// `test_table`: reads a data file through the model's loader; its output is the
/// file's length in bytes.
#[derive(Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct TableParams {
    /// The data file, relative to the graph.
    pub file: String,
}

pub struct Table {
    y: OutputPort<f64>,
    len: f64,
}

impl Kind for Table {
    const NAME: &'static str = "test_table";
    const SUMMARY: &'static str = "test only: reads a data file";
    type Params = TableParams;
    fn defaults() -> String {
        shipland_framework::registry::defaults_of::<TableParams>()
    }
    fn build(p: TableParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let bytes = b.read_file("file", &p.file)?;
        let y = b.output::<f64>("y", "1", "the file's length");
        Ok(Box::new(Table {
            y,
            len: bytes.len() as f64,
        }))
    }
}

impl Component for Table {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        ctx.set(self.y, self.len);
        Ok(())
    }
    shipland_framework::stateless!();
}

/// `test_unsaveable`: a state it cannot save (as an FMU without state saving).
pub struct Unsaveable {
    y: OutputPort<f64>,
}

impl Kind for Unsaveable {
    const NAME: &'static str = "test_unsaveable";
    const SUMMARY: &'static str = "test only: cannot save its state";
    type Params = NoParams;
    fn defaults() -> String {
        "()".into()
    }
    fn build(_: NoParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let y = b.output::<f64>("y", "1", "zero");
        Ok(Box::new(Unsaveable { y }))
    }
}

impl Component for Unsaveable {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        ctx.set(self.y, 0.0);
        Ok(())
    }
    fn save_state(&self, _: &mut Vec<u8>) -> Result<(), StateError> {
        Err(StateError("its library offers no way to save it".into()))
    }
    fn load_state(&mut self, _: &[u8]) -> Result<(), StateError> {
        Err(StateError("its library offers no way to restore it".into()))
    }
}

/// `test_panic`: panics in `update` from `at_s` on (a bug in a block).
#[derive(Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct PanicParams {
    /// When it panics.
    #[schemars(extend("unit" = "s", "range" = "[0, inf)"))]
    pub at_s: f64,
}

pub struct Panics {
    at_s: f64,
    y: OutputPort<f64>,
}

impl Kind for Panics {
    const NAME: &'static str = "test_panic";
    const SUMMARY: &'static str = "test only: panics";
    type Params = PanicParams;
    fn defaults() -> String {
        shipland_framework::registry::defaults_of::<PanicParams>()
    }
    fn build(p: PanicParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let y = b.output::<f64>("y", "1", "zero");
        Ok(Box::new(Panics { at_s: p.at_s, y }))
    }
}

impl Component for Panics {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        ctx.set(self.y, 0.0);
        Ok(())
    }
    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        let v: Vec<f64> = Vec::new();
        if ctx.time_s() >= self.at_s {
            // An out-of-bounds index: the kind of bug a model may hide.
            let _ = v[ctx.step() as usize];
        }
        Ok(())
    }
    shipland_framework::stateless!();
}

/// Registers the test kinds.
pub fn register(r: &mut Registry) {
    r.register::<PacketSource>()
        .register::<PacketCount>()
        .register::<Stepper>()
        .register::<Table>()
        .register::<Unsaveable>()
        .register::<Panics>();
}

//! Kinds that cross the plugin boundary in every way a kind can, for the workspace's
//! tests (`tests/plugins_load_run_and_fail_clearly.rs`):
//!
//! - `kit_scale`: `y = k u`, feedthrough, with units like the built-in `gain`;
//! - `kit_accumulate`: state (the sums of its inputs, a random stream), every value
//!   type, reports during the run and at its end, and, on request, a panic or a
//!   failure at a given step.

use serde::{Deserialize, Serialize};
use shipland_plugin::framework::component::{
    Builder, Bytes, Component, FinishCtx, InputPort, LogLevel, Message, OutputCtx, OutputPort, StepError, UpdateCtx,
    Vec3,
};
use shipland_plugin::framework::registry::{Kind, defaults_of};
use shipland_plugin::framework::rng::RngStream;
use shipland_plugin::framework::state::{self, StateError};
use shipland_plugin::framework::value::{Field, MessageType, Unit, Value, ValueType};
use std::sync::Arc;

/// Parameters of [`Scale`].
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ScaleParams {
    /// The factor.
    #[schemars(extend("range" = "[-1e6, 1e6]"))]
    pub k: f64,
    /// The unit of `u` and `y`.
    pub unit: String,
}

impl Default for ScaleParams {
    fn default() -> Self {
        ScaleParams {
            k: 2.0,
            unit: "$u".into(),
        }
    }
}

/// `y = k u` within the step.
pub struct Scale {
    k: f64,
    u: InputPort<f64>,
    y: OutputPort<f64>,
}

impl Kind for Scale {
    const NAME: &'static str = "kit_scale";
    const SUMMARY: &'static str = "Test kit: y = k u, feedthrough";
    type Params = ScaleParams;
    fn defaults() -> String {
        defaults_of::<ScaleParams>()
    }
    fn build(p: ScaleParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let u = b.input::<f64>("u", &p.unit, "the signal to scale");
        let y = b.output::<f64>("y", &p.unit, "k times u");
        b.feedthrough(u, y);
        Ok(Box::new(Scale { k: p.k, u, y }))
    }
}

impl Component for Scale {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let y = self.k * ctx.input(self.u);
        ctx.set(self.y, y);
        Ok(())
    }
    shipland_plugin::framework::stateless!();
}

/// Parameters of [`Accumulate`].
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct AccumulateParams {
    /// Standard deviation of the noise added to the sum at each update.
    #[schemars(extend("unit" = "m", "range" = "[0, inf)"))]
    pub noise_sigma_m: f64,
    /// Panic in this call (`"output"`, `"update"`, `"build"`, `"finish"`) …
    pub panic_in: Option<String>,
    /// … at this step (a base step; the build and finish ignore it).
    pub panic_at_step: u64,
    /// Return an error from update at this step.
    pub fail_at_step: Option<u64>,
    /// The rate when the graph gives none.
    #[schemars(extend("unit" = "Hz"))]
    pub default_rate_hz: Option<f64>,
}

impl Default for AccumulateParams {
    fn default() -> Self {
        AccumulateParams {
            noise_sigma_m: 0.0,
            panic_in: None,
            panic_at_step: 0,
            fail_at_step: None,
            default_rate_hz: None,
        }
    }
}

/// Sums its inputs, with noise; echoes packets; counts steps.
pub struct Accumulate {
    p: AccumulateParams,
    x: InputPort<f64>,
    x_max: InputPort<f64>,
    v: InputPort<Vec3>,
    packet: InputPort<Bytes>,
    flag: InputPort<bool>,
    sum: OutputPort<f64>,
    v_sum: OutputPort<Vec3>,
    count: OutputPort<i64>,
    echo: OutputPort<Bytes>,
    status: OutputPort<Message>,
    state: AccState,
    rng: RngStream,
}

#[derive(Serialize, Deserialize, Clone, Default)]
struct AccState {
    sum: f64,
    v_sum: [f64; 3],
    count: i64,
    last_packet: Vec<u8>,
    flags_seen: i64,
}

fn status_type() -> ValueType {
    ValueType::Message(Arc::new(MessageType {
        name: "KitStatus".into(),
        fields: vec![
            Field {
                name: "count".into(),
                ty: ValueType::I64,
                unit: Unit::new("1"),
            },
            Field {
                name: "mean".into(),
                ty: ValueType::F64,
                unit: Unit::new("m"),
            },
        ],
    }))
}

impl Kind for Accumulate {
    const NAME: &'static str = "kit_accumulate";
    const SUMMARY: &'static str = "Test kit: sums its inputs (state, noise, reports, every value type)";
    type Params = AccumulateParams;
    fn default_rate_hz(p: &AccumulateParams) -> Option<f64> {
        p.default_rate_hz
    }
    fn defaults() -> String {
        defaults_of::<AccumulateParams>()
    }
    fn build(p: AccumulateParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        if p.panic_in.as_deref() == Some("build") {
            panic!("kit_accumulate was asked to panic while building");
        }
        if let Some(other) = p
            .panic_in
            .as_deref()
            .filter(|c| !["output", "update", "finish"].contains(c))
        {
            return Err(format!(
                "panic_in: no call `{other}`; the calls are output, update, build, finish"
            ));
        }
        let x = b.input::<f64>("x", "m", "what is summed");
        // A default that JSON cannot hold: the declaration must cross all the same.
        let x_max = b.optional_input::<f64>(
            "x_max",
            "m",
            "x is summed up to this (no bound when left unconnected)",
            Value::F64(f64::INFINITY),
        );
        let v = b.optional_input::<Vec3>("v", "m", "summed componentwise", Value::Vec3([0.0; 3]));
        let packet = b.optional_input_of::<Bytes>(
            "packet",
            ValueType::Bytes { max_len: 16 },
            "1",
            "echoed on `echo` when fresh",
            Value::Bytes(Vec::new()),
        );
        let flag = b.optional_input::<bool>("flag", "1", "counted when true", Value::Bool(false));
        let sum = b.output::<f64>("sum", "m", "the sum of x so far, with noise");
        let v_sum = b.output::<Vec3>("v_sum", "m", "the sum of v so far");
        let count = b.output::<i64>("count", "1", "updates so far");
        let echo = b.output_of::<Bytes>("echo", ValueType::Bytes { max_len: 16 }, "1", "the last fresh packet");
        let status = b.output_of::<Message>("status", status_type(), "1", "count and mean");
        let rng = b.rng("noise");
        Ok(Box::new(Accumulate {
            p,
            x,
            x_max,
            v,
            packet,
            flag,
            sum,
            v_sum,
            count,
            echo,
            status,
            state: AccState::default(),
            rng,
        }))
    }
}

impl Component for Accumulate {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        if self.p.panic_in.as_deref() == Some("output") && ctx.step() == self.p.panic_at_step {
            panic!("kit_accumulate was asked to panic at step {}", ctx.step());
        }
        let s = self.state.clone();
        ctx.set(self.sum, s.sum);
        ctx.set(self.v_sum, s.v_sum);
        ctx.set(self.count, s.count);
        // The echo is written only when a packet came in: the host sees its freshness.
        if !s.last_packet.is_empty() {
            ctx.set(self.echo, &s.last_packet);
            self.state.last_packet.clear();
        }
        let mean = if s.count > 0 { s.sum / s.count as f64 } else { 0.0 };
        ctx.set(self.status, &[Value::I64(s.count), Value::F64(mean)]);
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        if self.p.panic_in.as_deref() == Some("update") && ctx.step() == self.p.panic_at_step {
            panic!("kit_accumulate was asked to panic at step {}", ctx.step());
        }
        if self.p.fail_at_step == Some(ctx.step()) {
            return Err(StepError(format!(
                "kit_accumulate was asked to fail at step {}",
                ctx.step()
            )));
        }
        let noise = self.rng.gaussian(0.0, self.p.noise_sigma_m);
        self.state.sum += ctx.input(self.x).min(ctx.input(self.x_max)) + noise;
        let v = ctx.input(self.v);
        for (s, x) in self.state.v_sum.iter_mut().zip(v) {
            *s += x;
        }
        if ctx.is_fresh(self.packet) && !ctx.input(self.packet).is_empty() {
            self.state.last_packet = ctx.input(self.packet).to_vec();
        }
        if ctx.input(self.flag) {
            self.state.flags_seen += 1;
        }
        self.state.count += 1;
        if self.state.count == 10 {
            ctx.report("kit.tenth_update_step", ctx.step());
            ctx.log(LogLevel::Warning, format!("tenth update, at step {}", ctx.step()));
        }
        Ok(())
    }

    fn finish(&mut self, ctx: &mut FinishCtx<'_>) {
        if self.p.panic_in.as_deref() == Some("finish") {
            panic!("kit_accumulate was asked to panic in finish");
        }
        ctx.report("kit.count", self.state.count);
        ctx.report("kit.flags_seen", self.state.flags_seen);
    }

    fn save_state(&self, out: &mut Vec<u8>) -> Result<(), StateError> {
        let mut rng = Vec::new();
        self.rng.save(&mut rng);
        state::save(&(&self.state, rng), out)
    }

    fn load_state(&mut self, bytes: &[u8]) -> Result<(), StateError> {
        let (s, rng): (AccState, Vec<u8>) = state::load(bytes)?;
        self.rng = RngStream::load(&rng).ok_or_else(|| StateError("bad random stream state".into()))?;
        self.state = s;
        Ok(())
    }
}

shipland_plugin::export_plugin!(Scale, Accumulate);

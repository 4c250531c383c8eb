//! `packet_mux`: several senders' frames onto one port, as the ground station's
//! several path-following loops share its one modem.
//!
//! `out` is the packets of `in1`, `in2`, … `inN` written at this instant, one after
//! another in port order (feedthrough, no state). The channel splits it back into
//! frames by their headers.

use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Bytes, Component, InputPort, OutputCtx, OutputPort, StepError};
use shipland_framework::registry::Kind;
use shipland_framework::value::{Value, ValueType};

use crate::channel::PORT_BYTES;

/// Parameters of [`PacketMux`].
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PacketMuxParams {
    /// Inputs `in1` … `inN`.
    #[schemars(extend("unit" = "1", "range" = "[1, 64]"))]
    pub inputs: u32,
}

/// Kind `packet_mux`; see the module doc.
///
/// | port | type | unit | feedthrough |
/// |---|---|---|---|
/// | in `in1` … `inN` | bytes (≤ 4096) | `1` | → `out` |
/// | out `out` | bytes (≤ 4096) | `1` | |
pub struct PacketMux {
    inputs: Vec<InputPort<Bytes>>,
    out: OutputPort<Bytes>,
}

impl Kind for PacketMux {
    const NAME: &'static str = "packet_mux";
    const SUMMARY: &'static str = "Concatenates byte packets from several senders onto one port, in port order";
    type Params = PacketMuxParams;
    fn defaults() -> String {
        "(inputs: 2)".into()
    }

    fn build(p: PacketMuxParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        if !(1..=64).contains(&p.inputs) {
            return Err(format!("inputs must be within [1, 64] (got {})", p.inputs));
        }
        let ty = ValueType::Bytes { max_len: PORT_BYTES };
        let inputs: Vec<_> = (1..=p.inputs)
            .map(|k| b.input_of::<Bytes>(&format!("in{k}"), ty.clone(), "1", "packets of one sender"))
            .collect();
        let out = b.output_of::<Bytes>("out", ty, "1", "the inputs' packets, in port order");
        for &i in &inputs {
            b.feedthrough(i, out);
        }
        Ok(Box::new(PacketMux { inputs, out }))
    }
}

impl Component for PacketMux {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let mut all = Vec::new();
        for &i in &self.inputs {
            all.extend_from_slice(ctx.input(i));
        }
        if all.len() > PORT_BYTES {
            return Err(StepError(format!(
                "{} bytes at one instant, more than a port carries ({PORT_BYTES}); send fewer or smaller frames",
                all.len()
            )));
        }
        if let Value::Bytes(out) = ctx.output_mut(self.out) {
            out.clear();
            out.extend_from_slice(&all);
        }
        Ok(())
    }

    shipland_framework::stateless!();
}

//! `air_link`: a UAV's end of the link.
//!
//! Down: every `1 / telemetry_rate_hz` it sends one telemetry frame of what its
//! inputs hold at that instant (the DGPS fix and its time, the barometric
//! altitude, the airspeed, the autopilot's lost-link flag); feedthrough from those
//! inputs to `tx`. Up: command frames from `rx` are decoded in `update`; the
//! command outputs hold the newest command (by its `cmd_seq`; an older one
//! arriving late is dropped), so the autopilot sees a new command when `cmd_seq`
//! changes, and its lost-link timer runs when none arrives. `cut` stays true once
//! a command said so (the engine's cut is latched on board too).

use serde::{Deserialize, Serialize};
use shipland_framework::component::{
    Builder, Bytes, Component, FinishCtx, InputPort, Inputs, OutputCtx, OutputPort, StepError, UpdateCtx, Vec3,
};
use shipland_framework::registry::Kind;
use shipland_framework::value::{Value, ValueType};

use crate::channel::PORT_BYTES;
use crate::codec::Frame;
use crate::end::{Addressing, End, Taken};
use crate::payload::{Command, STREAM_COMMAND, STREAM_TELEMETRY, Telemetry, ms_of_s};

/// Parameters of [`AirLink`]; defaults in `models/link/air_link.ron`.
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AirLinkParams {
    /// This UAV's address.
    pub address: u16,
    /// The ground station's address.
    pub ground_address: u16,
    /// Telemetry frames per second (the block's rate divided by a whole number).
    #[schemars(extend("unit" = "Hz", "range" = "(0, 1000]"))]
    pub telemetry_rate_hz: f64,
}

#[derive(Serialize, Deserialize, Clone, Debug)]
struct AirState {
    end: End,
    /// The newest command received.
    command: Option<Command>,
    cut: bool,
}

/// Kind `air_link`; see the module doc.
///
/// | port | type | unit | feedthrough |
/// |---|---|---|---|
/// | in `rx` | bytes | `1` | no |
/// | in `gps_position`, `gps_valid`, `gps_measured_at`, `baro_altitude`, `airspeed` | as the sensors' | | → `tx` |
/// | in `lost_link` (optional, false) | `bool` | `1` | → `tx` |
/// | out `tx` | bytes | `1` | |
/// | out `turn_rate_cmd`, `climb_rate_cmd`, `airspeed_cmd`, `cmd_seq`, `cut` | as the ground station's | | from the state |
pub struct AirLink {
    p: AirLinkParams,
    /// Telemetry every this many steps of the block.
    every: u64,
    rx: InputPort<Bytes>,
    gps_position: InputPort<Vec3>,
    gps_valid: InputPort<bool>,
    gps_measured_at: InputPort<f64>,
    baro_altitude: InputPort<f64>,
    airspeed: InputPort<f64>,
    lost_link: InputPort<bool>,
    tx: OutputPort<Bytes>,
    turn_rate: OutputPort<f64>,
    climb_rate: OutputPort<f64>,
    airspeed_cmd: OutputPort<f64>,
    cmd_seq: OutputPort<i64>,
    cut: OutputPort<bool>,
    /// The block's period \[ns\].
    period_ns: u64,
    state: AirState,
}

impl Kind for AirLink {
    const NAME: &'static str = "air_link";
    const SUMMARY: &'static str = "A UAV's end of the radio link: telemetry down, commands up";
    const DEFAULT_RATE_HZ: Option<f64> = Some(100.0);
    type Params = AirLinkParams;
    fn defaults() -> String {
        include_str!("../../../models/link/air_link.ron").to_string()
    }

    fn build(p: AirLinkParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let hz = b.rate().hz();
        let every = (hz / p.telemetry_rate_hz).round();
        if every < 1.0 || (every * p.telemetry_rate_hz - hz).abs() > 1e-9 * hz {
            return Err(format!(
                "telemetry_rate_hz {} does not divide the block's rate ({hz} Hz); use {hz} Hz divided by a whole number",
                p.telemetry_rate_hz
            ));
        }
        let bytes = ValueType::Bytes { max_len: PORT_BYTES };
        let rx = b.input_of::<Bytes>("rx", bytes.clone(), "1", "frames from the channel");
        let gps_position = b.input::<Vec3>("gps_position", "m", "the DGPS fix");
        let gps_valid = b.input::<bool>("gps_valid", "1", "the fix is valid");
        let gps_measured_at = b.input::<f64>("gps_measured_at", "s", "instant of validity of the fix");
        let baro_altitude = b.input::<f64>("baro_altitude", "m", "barometric altitude");
        let airspeed = b.input::<f64>("airspeed", "m/s", "airspeed");
        let lost_link = b.optional_input::<bool>(
            "lost_link",
            "1",
            "the autopilot is in lost-link mode",
            Value::Bool(false),
        );
        let tx = b.output_of::<Bytes>("tx", bytes, "1", "telemetry frames to the channel");
        let turn_rate = b.output::<f64>("turn_rate_cmd", "rad/s", "commanded turn rate, as received");
        let climb_rate = b.output::<f64>("climb_rate_cmd", "m/s", "commanded climb rate, as received");
        let airspeed_cmd = b.output::<f64>("airspeed_cmd", "m/s", "commanded airspeed, as received");
        let cmd_seq = b.output::<i64>("cmd_seq", "1", "counter of the newest command (0 before the first)");
        let cut = b.output::<bool>("cut", "1", "engine cut, latched");
        b.feedthrough(gps_position, tx);
        b.feedthrough(gps_valid, tx);
        b.feedthrough(gps_measured_at, tx);
        b.feedthrough(baro_altitude, tx);
        b.feedthrough(airspeed, tx);
        b.feedthrough(lost_link, tx);
        Ok(Box::new(AirLink {
            p,
            every: every as u64,
            rx,
            gps_position,
            gps_valid,
            gps_measured_at,
            baro_altitude,
            airspeed,
            lost_link,
            tx,
            turn_rate,
            climb_rate,
            airspeed_cmd,
            cmd_seq,
            cut,
            period_ns: b.rate().period_ns(),
            state: AirState {
                end: End::default(),
                command: None,
                cut: false,
            },
        }))
    }
}

impl AirLink {
    fn due(&self, ctx: &Inputs<'_>) -> bool {
        (ctx.time().nanos() / self.period_ns).is_multiple_of(self.every)
    }

    fn frame_now(&self, ctx: &Inputs<'_>) -> Frame {
        let p = ctx.input(self.gps_position);
        let t = Telemetry {
            gps_position: [p[0] as f32, p[1] as f32, p[2] as f32],
            gps_measured_at_ms: ms_of_s(ctx.input(self.gps_measured_at)),
            gps_valid: ctx.input(self.gps_valid),
            baro_altitude: ctx.input(self.baro_altitude) as f32,
            airspeed: ctx.input(self.airspeed) as f32,
            lost_link: ctx.input(self.lost_link),
            sampled_at_ms: ms_of_s(ctx.time_s()),
        };
        self.state.end.frame(&self.addressing(), STREAM_TELEMETRY, t.encode())
    }

    fn addressing(&self) -> Addressing {
        Addressing {
            me: self.p.address,
            peer: self.p.ground_address,
            takes: STREAM_COMMAND,
        }
    }
}

impl Component for AirLink {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let frame = self.due(ctx).then(|| self.frame_now(ctx));
        if let Value::Bytes(out) = ctx.output_mut(self.tx) {
            out.clear();
            if let Some(f) = frame {
                f.encode_into(out).map_err(|e| StepError(e.to_string()))?;
            }
        }
        let c = self.state.command.unwrap_or_default();
        ctx.set(self.turn_rate, c.turn_rate as f64);
        ctx.set(self.climb_rate, c.climb_rate as f64);
        ctx.set(self.airspeed_cmd, c.airspeed as f64);
        ctx.set(self.cmd_seq, c.cmd_seq as i64);
        ctx.set(self.cut, self.state.cut);
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        if self.due(ctx) {
            self.state.end.sent();
        }
        let a = self.addressing();
        let state = &mut self.state;
        let mut end = std::mem::take(&mut state.end);
        end.receive(&a, ctx.input(self.rx), &mut |p| {
            let Ok(cmd) = Command::decode(p) else {
                return Taken::BadPayload;
            };
            // An older command arriving late: keep the newer.
            if state.command.is_some_and(|h| h.cmd_seq >= cmd.cmd_seq) {
                return Taken::Stale;
            }
            state.cut |= cmd.cut;
            state.command = Some(cmd);
            Taken::Used
        });
        state.end = end;
        Ok(())
    }

    fn finish(&mut self, ctx: &mut FinishCtx<'_>) {
        self.state.end.report(ctx);
    }

    shipland_framework::state_in_field!(state);
}

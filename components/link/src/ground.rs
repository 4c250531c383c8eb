//! `ground_link`: the ground station's end of the link to one UAV.
//!
//! Up: each new command of the path follower (its `cmd_seq` changed) goes out as
//! one command frame, at the instant it is made (feedthrough from the command
//! inputs to `tx`). The frame carries the whole command, the engine cut included,
//! so a lost frame is made good by the next one. Down: the UAV's telemetry frames
//! are decoded from `rx` in `update`; the telemetry outputs hold the newest one
//! (a frame older than the one held, by its fix's time, is dropped), and
//! `telemetry_age` says how long ago it arrived.
//!
//! Frames not addressed to this end (another UAV's, another ground station's),
//! damaged ones (counted by the decoder) and payloads of the wrong length are
//! dropped and counted; the figures go into `summary.json` at the end.

use serde::{Deserialize, Serialize};
use shipland_framework::component::{
    Builder, Bytes, Component, FinishCtx, InputPort, OutputCtx, OutputPort, StepError, UpdateCtx, Vec3,
};
use shipland_framework::registry::Kind;
use shipland_framework::value::{Value, ValueType};

use crate::channel::PORT_BYTES;
use crate::codec::Frame;
use crate::end::{Addressing, End, Taken};
use crate::payload::{Command, STREAM_COMMAND, STREAM_TELEMETRY, Telemetry};

/// Parameters of [`GroundLink`]; defaults in `models/link/ground_link.ron`.
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GroundLinkParams {
    /// The ground station's address.
    pub ground_address: u16,
    /// The UAV's address.
    pub uav_address: u16,
}

#[derive(Serialize, Deserialize, Clone, Debug)]
struct GroundState {
    end: End,
    /// `cmd_seq` of the last command sent.
    last_cmd_seq: i64,
    telemetry: Option<Telemetry>,
    /// When the newest telemetry arrived \[ns\].
    telemetry_at_ns: u64,
}

/// Kind `ground_link`; see the module doc.
///
/// | port | type | unit | feedthrough |
/// |---|---|---|---|
/// | in `rx` | bytes | `1` | no |
/// | in `turn_rate_cmd`, `climb_rate_cmd`, `airspeed_cmd` | `f64` | `rad/s`, `m/s`, `m/s` | → `tx` |
/// | in `cmd_seq` | `i64` | `1` | → `tx` |
/// | in `cut` | `bool` | `1` | → `tx` |
/// | out `tx` | bytes | `1` | |
/// | out `gps_position`, `gps_valid`, `gps_measured_at`, `baro_altitude`, `airspeed`, `uav_lost_link` | as the UAV's | | from the state |
/// | out `baro_valid` | `bool` | `1` | from the state (false before the first telemetry) |
/// | out `baro_age` | `f64` | `s` | from the state: since the newest telemetry was sampled |
/// | out `telemetry_age` | `f64` | `s` | from the state (since the start, before the first) |
pub struct GroundLink {
    p: GroundLinkParams,
    rx: InputPort<Bytes>,
    turn_rate: InputPort<f64>,
    climb_rate: InputPort<f64>,
    airspeed_cmd: InputPort<f64>,
    cmd_seq: InputPort<i64>,
    cut: InputPort<bool>,
    tx: OutputPort<Bytes>,
    gps_position: OutputPort<Vec3>,
    gps_valid: OutputPort<bool>,
    gps_measured_at: OutputPort<f64>,
    baro_altitude: OutputPort<f64>,
    airspeed: OutputPort<f64>,
    uav_lost_link: OutputPort<bool>,
    baro_valid: OutputPort<bool>,
    baro_age: OutputPort<f64>,
    telemetry_age: OutputPort<f64>,
    state: GroundState,
}

impl Kind for GroundLink {
    const NAME: &'static str = "ground_link";
    const SUMMARY: &'static str = "Ground station's end of the radio link to one UAV: commands up, telemetry down";
    const DEFAULT_RATE_HZ: Option<f64> = Some(100.0);
    type Params = GroundLinkParams;
    fn defaults() -> String {
        include_str!("../../../models/link/ground_link.ron").to_string()
    }

    fn build(p: GroundLinkParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let bytes = ValueType::Bytes { max_len: PORT_BYTES };
        let rx = b.input_of::<Bytes>("rx", bytes.clone(), "1", "frames from the channel");
        let turn_rate = b.input::<f64>("turn_rate_cmd", "rad/s", "commanded turn rate");
        let climb_rate = b.input::<f64>("climb_rate_cmd", "m/s", "commanded climb rate");
        let airspeed_cmd = b.input::<f64>("airspeed_cmd", "m/s", "commanded airspeed");
        let cmd_seq = b.input::<i64>("cmd_seq", "1", "command counter: a new command when it changes");
        let cut = b.input::<bool>("cut", "1", "stop the engine");
        let tx = b.output_of::<Bytes>("tx", bytes, "1", "command frames to the channel");
        let gps_position = b.output::<Vec3>("gps_position", "m", "the UAV's DGPS fix, as received");
        let gps_valid = b.output::<bool>("gps_valid", "1", "the fix is valid");
        let gps_measured_at = b.output::<f64>("gps_measured_at", "s", "instant of validity of the fix");
        let baro_altitude = b.output::<f64>("baro_altitude", "m", "the UAV's barometric altitude");
        let airspeed = b.output::<f64>("airspeed", "m/s", "the UAV's airspeed");
        let uav_lost_link = b.output::<bool>("uav_lost_link", "1", "the UAV says it is in lost-link mode");
        let baro_valid = b.output::<bool>("baro_valid", "1", "telemetry has arrived (baro_altitude holds one)");
        let baro_age = b.output::<f64>(
            "baro_age",
            "s",
            "how old baro_altitude is: since its telemetry was sampled",
        );
        let telemetry_age = b.output::<f64>(
            "telemetry_age",
            "s",
            "time since the newest telemetry arrived (since the start, before the first)",
        );
        for i in [turn_rate, climb_rate, airspeed_cmd] {
            b.feedthrough(i, tx);
        }
        b.feedthrough(cmd_seq, tx);
        b.feedthrough(cut, tx);
        Ok(Box::new(GroundLink {
            p,
            rx,
            turn_rate,
            climb_rate,
            airspeed_cmd,
            cmd_seq,
            cut,
            tx,
            gps_position,
            gps_valid,
            gps_measured_at,
            baro_altitude,
            airspeed,
            uav_lost_link,
            baro_valid,
            baro_age,
            telemetry_age,
            state: GroundState {
                end: End::default(),
                last_cmd_seq: 0,
                telemetry: None,
                telemetry_at_ns: 0,
            },
        }))
    }
}

impl GroundLink {
    /// The command frame to send at this instant, if the command is new.
    fn frame_now(&self, ctx: &shipland_framework::component::Inputs<'_>) -> Option<Frame> {
        let seq = ctx.input(self.cmd_seq);
        (seq != self.state.last_cmd_seq && seq != 0).then(|| {
            let c = Command {
                turn_rate: ctx.input(self.turn_rate) as f32,
                climb_rate: ctx.input(self.climb_rate) as f32,
                airspeed: ctx.input(self.airspeed_cmd) as f32,
                cmd_seq: seq as u32,
                cut: ctx.input(self.cut),
            };
            self.state.end.frame(&self.addressing(), STREAM_COMMAND, c.encode())
        })
    }

    fn addressing(&self) -> Addressing {
        Addressing {
            me: self.p.ground_address,
            peer: self.p.uav_address,
            takes: STREAM_TELEMETRY,
        }
    }
}

impl Component for GroundLink {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let frame = self.frame_now(ctx);
        if let Value::Bytes(out) = ctx.output_mut(self.tx) {
            out.clear();
            if let Some(f) = frame {
                f.encode_into(out).map_err(|e| StepError(e.to_string()))?;
            }
        }
        let t = self.state.telemetry.unwrap_or_default();
        let p = t.gps_position;
        ctx.set(self.gps_position, [p[0] as f64, p[1] as f64, p[2] as f64]);
        ctx.set(self.gps_valid, self.state.telemetry.is_some() && t.gps_valid);
        ctx.set(self.gps_measured_at, t.gps_measured_at_ms as f64 / 1000.0);
        ctx.set(self.baro_altitude, t.baro_altitude as f64);
        ctx.set(self.airspeed, t.airspeed as f64);
        ctx.set(self.uav_lost_link, t.lost_link);
        ctx.set(self.baro_valid, self.state.telemetry.is_some());
        let now_s = ctx.time_s();
        let sampled_s = t.sampled_at_ms as f64 / 1000.0;
        ctx.set(
            self.baro_age,
            if self.state.telemetry.is_some() {
                (now_s - sampled_s).max(0.0)
            } else {
                0.0
            },
        );
        ctx.set(
            self.telemetry_age,
            (ctx.time().nanos() - self.state.telemetry_at_ns) as f64 / 1e9,
        );
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        let now = ctx.time().nanos();
        if self.frame_now(ctx).is_some() {
            self.state.last_cmd_seq = ctx.input(self.cmd_seq);
            self.state.end.sent();
        }
        let a = self.addressing();
        let state = &mut self.state;
        let mut end = std::mem::take(&mut state.end);
        end.receive(&a, ctx.input(self.rx), &mut |p| {
            let Ok(t) = Telemetry::decode(p) else {
                return Taken::BadPayload;
            };
            // A fix older than the one held arrived late: keep the newer.
            if state
                .telemetry
                .is_some_and(|h| h.gps_measured_at_ms > t.gps_measured_at_ms)
            {
                return Taken::Stale;
            }
            state.telemetry = Some(t);
            state.telemetry_at_ns = now;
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

//! `radio_channel`: one radio channel shared by a ground station and up to five UAVs.
//!
//! Every node hands the channel whole frames (as the link ends
//! [`crate::ground::GroundLink`] and [`crate::air::AirLink`] write them, several
//! in one packet through a [`crate::mux::PacketMux`]; the channel cuts a packet
//! into frames by their headers). The
//! channel is half duplex and shared: frames go on air one after another in the
//! order they were handed over (within one step: the ground station first, then
//! UAV 1, 2, …), each taking `bytes · bits_per_byte / baud` seconds, so five UAVs
//! load one 40 kbaud channel together. A frame that would wait longer than
//! `max_queue_s` for the air is dropped (the modem's buffer is full). After its
//! time on air, a frame reaches its destination (the address in its header: the
//! ground station or one UAV; 0xFFFF reaches every other node) after the modem's
//! latency, drawn uniformly in `[latency_min_s, latency_max_s]` per frame, never
//! before an earlier frame of the same sender (the modem is first in, first out).
//! Each delivery is lost with probability `loss_probability` and, if not, has
//! 1 to 3 of its bits flipped with probability `corrupt_probability` (the
//! receiver's CRC then rejects it); in an outage (`outages`) every frame handed
//! over is lost. A frame arrives at the first step of the
//! channel at or after its arrival time.
//!
//! Calls: `output` writes what arrives at this instant (from the state: the
//! channel is not feedthrough, so links through it never form an algebraic loop);
//! `update` drops what was delivered and takes the frames handed over at this
//! instant. `finish` reports the channel's figures (frames sent, delivered, lost,
//! corrupted, dropped; channel use; latency percentiles) into `summary.json`.

use serde::{Deserialize, Serialize};
use shipland_framework::component::{
    Builder, Bytes, Component, FinishCtx, InputPort, OutputCtx, OutputPort, StepError, UpdateCtx,
};
use shipland_framework::registry::Kind;
use shipland_framework::rng::RngStream;
use shipland_framework::value::ValueType;

use crate::codec::{HEADER_LEN, SYNC};

/// Largest packet a link port carries in one step.
pub const PORT_BYTES: usize = 4096;
/// The broadcast address.
pub const BROADCAST: u16 = 0xFFFF;
/// Latency histogram: 1 ms bins up to this many.
const HIST_BINS: usize = 5000;

/// Parameters of [`RadioChannel`]; defaults in `models/link/radio_channel.ron`.
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RadioChannelParams {
    /// UAVs on the channel (ports `uav1_tx`, `uav1_rx`, … `uavN_*`).
    #[schemars(extend("unit" = "1", "range" = "[1, 5]"))]
    pub uavs: u32,
    /// The ground station's address.
    pub ground_address: u16,
    /// The UAVs' addresses, UAV 1 first (at least `uavs` of them).
    pub uav_addresses: Vec<u16>,
    /// Bit rate of the channel, shared by every node.
    #[schemars(extend("unit" = "1/s", "range" = "[300, 1e9]"))]
    pub baud: f64,
    /// Bits on air per byte (8 data bits, plus start and stop bits).
    #[schemars(extend("unit" = "1", "range" = "[8, 16]"))]
    pub bits_per_byte: f64,
    /// Least latency of the modems, after the frame's time on air.
    #[schemars(extend("unit" = "s", "range" = "[0, 10]"))]
    pub latency_min_s: f64,
    /// Greatest latency (jitter: uniform between the two).
    #[schemars(extend("unit" = "s", "range" = "[0, 10]"))]
    pub latency_max_s: f64,
    /// Probability that a frame is lost.
    #[schemars(extend("unit" = "1", "range" = "[0, 1]"))]
    pub loss_probability: f64,
    /// Probability that a frame not lost arrives with flipped bits.
    #[schemars(extend("unit" = "1", "range" = "[0, 1]"))]
    pub corrupt_probability: f64,
    /// Longest wait for the air before a frame is dropped.
    #[schemars(extend("unit" = "s", "range" = "[0, 60]"))]
    pub max_queue_s: f64,
    /// Outages: `(start_s, duration_s)` windows in which every frame handed over
    /// is lost (a shadowed antenna, a jammer, a modem reset). Default none.
    #[serde(default)]
    pub outages: Vec<(f64, f64)>,
    /// One UAV's outages: `(uav, start_s, duration_s)` (uav 1 … uavs), in which
    /// every frame from or to it is lost (out of radio range, not yet launched, its
    /// modem off). Default none.
    #[serde(default)]
    pub uav_outages: Vec<(usize, f64, f64)>,
}

/// A frame on its way.
#[derive(Serialize, Deserialize, Clone, Debug)]
struct InFlight {
    to: usize,
    arrival_ns: u64,
    sent_ns: u64,
    bytes: Vec<u8>,
}

/// The channel's figures so far.
#[derive(Serialize, Deserialize, Clone, Debug, Default)]
struct Stats {
    frames_sent: u64,
    uplink_frames: u64,
    downlink_frames: u64,
    bytes_sent: u64,
    delivered: u64,
    lost: u64,
    corrupted: u64,
    dropped_queue: u64,
    busy_ns: u64,
    /// Latency (handed over → arrived at its step) in 1 ms bins.
    latency_hist: Vec<u32>,
    latency_max_ns: u64,
}

#[derive(Serialize, Deserialize, Clone, Debug)]
struct ChannelState {
    /// The air is free from this instant.
    free_at_ns: u64,
    /// Per sender: the arrival of its last frame (first in, first out).
    last_arrival_ns: Vec<u64>,
    flight: Vec<InFlight>,
    stats: Stats,
    loss_rng: RngStream,
    corrupt_rng: RngStream,
    latency_rng: RngStream,
}

/// Kind `radio_channel`; see the module doc.
///
/// | port | type | unit | rate | feedthrough |
/// |---|---|---|---|---|
/// | in `ground_tx`, `uavK_tx` | bytes (≤ 4096) | `1` | the block's | no |
/// | out `ground_rx`, `uavK_rx` | bytes (≤ 4096) | `1` | the block's | from the state |
pub struct RadioChannel {
    p: RadioChannelParams,
    /// Node addresses: the ground station, then the UAVs.
    addresses: Vec<u16>,
    tx: Vec<InputPort<Bytes>>,
    rx: Vec<OutputPort<Bytes>>,
    ns_per_byte: f64,
    state: ChannelState,
}

impl Kind for RadioChannel {
    const NAME: &'static str = "radio_channel";
    const SUMMARY: &'static str =
        "Shared half-duplex radio channel: time on air at a bit rate, latency and jitter, seeded loss and corruption";
    const DEFAULT_RATE_HZ: Option<f64> = Some(100.0);
    type Params = RadioChannelParams;
    fn defaults() -> String {
        include_str!("../../../models/link/radio_channel.ron").to_string()
    }

    fn build(p: RadioChannelParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let n = p.uavs as usize;
        if !(1..=5).contains(&n) {
            return Err(format!(
                "uavs must be within [1, 5] (got {n}): one ground station controls up to five UAVs"
            ));
        }
        if p.uav_addresses.len() < n {
            return Err(format!(
                "uav_addresses has {} addresses for {n} UAVs; give one per UAV",
                p.uav_addresses.len()
            ));
        }
        if p.latency_max_s < p.latency_min_s {
            return Err(format!(
                "latency_max_s ({}) is below latency_min_s ({}); the jitter is drawn between them",
                p.latency_max_s, p.latency_min_s
            ));
        }
        for &(start, len) in &p.outages {
            if !(start.is_finite() && len.is_finite() && start >= 0.0 && len >= 0.0) {
                return Err(format!(
                    "outage ({start}, {len}) is not a (start_s, duration_s) pair of finite, non-negative seconds"
                ));
            }
        }
        for &(uav, start, len) in &p.uav_outages {
            if !((1..=n).contains(&uav) && start.is_finite() && len.is_finite() && start >= 0.0 && len >= 0.0) {
                return Err(format!(
                    "uav_outages ({uav}, {start}, {len}) is not a (uav, start_s, duration_s) triple of a UAV \
                     1…{n} and finite, non-negative seconds"
                ));
            }
        }
        let mut addresses = vec![p.ground_address];
        addresses.extend_from_slice(&p.uav_addresses[..n]);
        for (i, a) in addresses.iter().enumerate() {
            if *a == BROADCAST || addresses[..i].contains(a) {
                return Err(format!(
                    "address {a} is used twice or is the broadcast address 65535; give every node its own"
                ));
            }
        }
        let ty = ValueType::Bytes { max_len: PORT_BYTES };
        let names: Vec<String> = std::iter::once("ground".to_string())
            .chain((1..=n).map(|k| format!("uav{k}")))
            .collect();
        let tx = names
            .iter()
            .map(|s| b.input_of::<Bytes>(&format!("{s}_tx"), ty.clone(), "1", "frames this node sends"))
            .collect();
        let rx = names
            .iter()
            .map(|s| b.output_of::<Bytes>(&format!("{s}_rx"), ty.clone(), "1", "frames reaching this node"))
            .collect();
        let state = ChannelState {
            free_at_ns: 0,
            last_arrival_ns: vec![0; n + 1],
            flight: Vec::new(),
            stats: Stats {
                latency_hist: vec![0; HIST_BINS],
                ..Stats::default()
            },
            loss_rng: b.rng("loss"),
            corrupt_rng: b.rng("corrupt"),
            latency_rng: b.rng("latency"),
        };
        Ok(Box::new(RadioChannel {
            ns_per_byte: p.bits_per_byte / p.baud * 1e9,
            p,
            addresses,
            tx,
            rx,
            state,
        }))
    }
}

/// A packet cut into its frames by their headers' sizes (bytes that do not start
/// a frame go on air as one piece with whatever follows them).
fn frames_of(mut bytes: &[u8]) -> impl Iterator<Item = &[u8]> {
    std::iter::from_fn(move || {
        if bytes.is_empty() {
            return None;
        }
        let len = if bytes.len() >= HEADER_LEN && bytes[..2] == SYNC {
            (HEADER_LEN + bytes[12] as usize + crate::codec::CRC_LEN).min(bytes.len())
        } else {
            bytes.len()
        };
        let (frame, rest) = bytes.split_at(len);
        bytes = rest;
        Some(frame)
    })
}

/// The destination address in a frame's header, if it starts with one.
fn dest_of(frame: &[u8]) -> Option<u16> {
    (frame.len() >= HEADER_LEN && frame[..2] == SYNC).then(|| u16::from_be_bytes([frame[2], frame[3]]))
}

impl RadioChannel {
    fn send(&mut self, from: usize, now_ns: u64, bytes: &[u8]) {
        let s = &mut self.state;
        s.stats.frames_sent += 1;
        s.stats.bytes_sent += bytes.len() as u64;
        if from == 0 {
            s.stats.uplink_frames += 1;
        } else {
            s.stats.downlink_frames += 1;
        }
        let start = s.free_at_ns.max(now_ns);
        if (start - now_ns) as f64 > self.p.max_queue_s * 1e9 {
            s.stats.dropped_queue += 1;
            return;
        }
        let air = (bytes.len() as f64 * self.ns_per_byte).ceil() as u64;
        s.free_at_ns = start + air;
        s.stats.busy_ns += air;
        let (lo, hi) = (self.p.latency_min_s, self.p.latency_max_s);
        let latency = if hi > lo {
            s.latency_rng.uniform_range(lo, hi)
        } else {
            lo
        };
        let arrival = (s.free_at_ns + (latency * 1e9).round() as u64).max(s.last_arrival_ns[from]);
        s.last_arrival_ns[from] = arrival;
        let dest = dest_of(bytes);
        let t = now_ns as f64 / 1e9;
        let out = self.p.outages.iter().any(|&(a, d)| t >= a && t < a + d);
        // Node 0 is the ground station, node k UAV k.
        let out_of_range = |node: usize| {
            self.p
                .uav_outages
                .iter()
                .any(|&(u, a, d)| u == node && t >= a && t < a + d)
        };
        for to in 0..self.addresses.len() {
            let addressed = match dest {
                Some(BROADCAST) => to != from,
                Some(d) => self.addresses[to] == d && to != from,
                None => to != from,
            };
            if !addressed {
                continue;
            }
            // One draw of each stream per delivery, whatever the probabilities, so
            // that changing one leaves the other's sequence as it was.
            let lost = s.loss_rng.uniform() < self.p.loss_probability;
            let corrupt = s.corrupt_rng.uniform() < self.p.corrupt_probability;
            let flips = 1 + (s.corrupt_rng.next_u64() % 3) as usize;
            let mut frame = bytes.to_vec();
            if lost || out || out_of_range(from) || out_of_range(to) {
                s.stats.lost += 1;
                continue;
            }
            if corrupt && !frame.is_empty() {
                s.stats.corrupted += 1;
                for _ in 0..flips {
                    let bit = (s.corrupt_rng.next_u64() % (frame.len() as u64 * 8)) as usize;
                    frame[bit / 8] ^= 1 << (bit % 8);
                }
            }
            s.flight.push(InFlight {
                to,
                arrival_ns: arrival,
                sent_ns: now_ns,
                bytes: frame,
            });
        }
    }
}

impl Component for RadioChannel {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let now = ctx.time().nanos();
        for (k, &port) in self.rx.iter().enumerate() {
            let v = ctx.output_mut(port);
            if let shipland_framework::value::Value::Bytes(out) = v {
                out.clear();
                for f in self.state.flight.iter().filter(|f| f.to == k && f.arrival_ns <= now) {
                    if out.len() + f.bytes.len() <= PORT_BYTES {
                        out.extend_from_slice(&f.bytes);
                    }
                }
            }
        }
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        let now = ctx.time().nanos();
        let s = &mut self.state;
        let mut kept = Vec::with_capacity(s.flight.len());
        for f in s.flight.drain(..) {
            if f.arrival_ns <= now {
                s.stats.delivered += 1;
                let lat = now - f.sent_ns;
                s.stats.latency_max_ns = s.stats.latency_max_ns.max(lat);
                s.stats.latency_hist[((lat / 1_000_000) as usize).min(HIST_BINS - 1)] += 1;
            } else {
                kept.push(f);
            }
        }
        s.flight = kept;
        for k in 0..self.tx.len() {
            let bytes = ctx.input(self.tx[k]).to_vec();
            for frame in frames_of(&bytes) {
                self.send(k, now, frame);
            }
        }
        Ok(())
    }

    fn finish(&mut self, ctx: &mut FinishCtx<'_>) {
        let s = &self.state.stats;
        let elapsed = ctx.time().nanos().max(1);
        ctx.report("frames_sent", s.frames_sent);
        ctx.report("uplink_frames", s.uplink_frames);
        ctx.report("downlink_frames", s.downlink_frames);
        ctx.report("bytes_sent", s.bytes_sent);
        ctx.report("frames_delivered", s.delivered);
        ctx.report("frames_lost", s.lost);
        ctx.report("frames_corrupted", s.corrupted);
        ctx.report("frames_dropped_queue", s.dropped_queue);
        ctx.report("channel_use", s.busy_ns as f64 / elapsed as f64);
        for (name, q) in [
            ("latency_ms_p50", 0.50),
            ("latency_ms_p95", 0.95),
            ("latency_ms_p99", 0.99),
        ] {
            if let Some(v) = percentile_ms(&s.latency_hist, q) {
                ctx.report(name, v);
            }
        }
        if s.delivered > 0 {
            ctx.report("latency_ms_max", s.latency_max_ns as f64 / 1e6);
        }
    }

    shipland_framework::state_in_field!(state);
}

/// The `q` quantile of a 1 ms histogram, as the lower edge of its bin \[ms\]: exact
/// when the channel's period is whole milliseconds, as every latency then is.
fn percentile_ms(hist: &[u32], q: f64) -> Option<f64> {
    let total: u64 = hist.iter().map(|&c| c as u64).sum();
    if total == 0 {
        return None;
    }
    let want = (q * total as f64).ceil().max(1.0) as u64;
    let mut seen = 0;
    for (i, &c) in hist.iter().enumerate() {
        seen += c as u64;
        if seen >= want {
            return Some(i as f64);
        }
    }
    Some(hist.len() as f64)
}

#[cfg(test)]
mod tests {
    use crate::codec::Frame;
    use shipland_framework::harness::Harness;
    use shipland_framework::value::Value;

    fn frame_to(dest: u16, source: u16, n: usize) -> Vec<u8> {
        Frame {
            dest,
            source,
            sequence: 0,
            ack: 0,
            stream: 1,
            flags: 0,
            payload: vec![7; n],
        }
        .encode()
        .unwrap()
    }

    fn bench(params: &str) -> Harness {
        Harness::new(&crate::registry(), "radio_channel", params, 1000.0).unwrap()
    }

    /// Steps at 1 kHz until `port` receives something; the step it arrived at.
    fn arrival(h: &mut Harness, port: &str, within: u64) -> Option<(u64, Vec<u8>)> {
        for k in 1..=within {
            h.step().unwrap();
            h.output_only().unwrap();
            if let Value::Bytes(b) = h.output(port).unwrap()
                && !b.is_empty()
            {
                return Some((k, b.clone()));
            }
        }
        None
    }

    const EXACT: &str = "(latency_min_s: 0.05, latency_max_s: 0.05, loss_probability: 0.0, corrupt_probability: 0.0)";

    #[test]
    fn a_frame_takes_its_time_on_air_then_the_latency() {
        let mut h = bench(EXACT);
        let f = frame_to(101, 1, 17); // 33 bytes: 33 · 10 / 40000 = 8.25 ms on air
        h.set_input("ground_tx", Value::Bytes(f.clone())).unwrap();
        // 58.25 ms after it was handed over: at the 59th millisecond step.
        assert_eq!(arrival(&mut h, "uav1_rx", 100), Some((59, f)));
        h.step().unwrap();
        let r = h.finish();
        assert_eq!(r["frames_delivered"], 1);
        assert_eq!(r["latency_ms_p50"], 59.0);
    }

    #[test]
    fn the_channel_is_shared_one_frame_after_the_other() {
        let mut h = bench(&EXACT.replace("(", "(uavs: 2, "));
        let (a, b) = (frame_to(1, 101, 200), frame_to(1, 102, 200)); // 216 B: 54 ms each
        h.set_input("uav1_tx", Value::Bytes(a.clone())).unwrap();
        h.set_input("uav2_tx", Value::Bytes(b.clone())).unwrap();
        // UAV 1's frame first (port order), at 54 + 50 ms; UAV 2's after it, at 108 + 50.
        assert_eq!(arrival(&mut h, "ground_rx", 200), Some((104, a)));
        assert_eq!(arrival(&mut h, "ground_rx", 200), Some((158 - 104, b)));
    }

    #[test]
    fn frames_go_to_their_address_only_and_broadcasts_to_all_others() {
        let mut h = bench(&EXACT.replace("(", "(uavs: 2, "));
        h.set_input("ground_tx", Value::Bytes(frame_to(102, 1, 4))).unwrap();
        assert!(arrival(&mut h, "uav2_rx", 100).is_some());
        let mut h = bench(&EXACT.replace("(", "(uavs: 2, "));
        h.set_input("ground_tx", Value::Bytes(frame_to(102, 1, 4))).unwrap();
        assert_eq!(arrival(&mut h, "uav1_rx", 100), None);
        let mut h = bench(&EXACT.replace("(", "(uavs: 2, "));
        h.set_input("uav1_tx", Value::Bytes(frame_to(0xFFFF, 101, 4))).unwrap();
        assert!(arrival(&mut h, "uav2_rx", 100).is_some());
        h.step().unwrap();
        assert_eq!(
            h.finish()["frames_delivered"],
            2,
            "one copy to the ground station, one to UAV 2"
        );
    }

    #[test]
    fn a_uav_out_of_range_neither_hears_nor_is_heard_and_the_others_are() {
        let two = EXACT.replace("(", "(uavs: 2, uav_outages: [(2, 0.0, 1.0)], ");
        // To and from UAV 2 inside its outage: lost; UAV 1 as before.
        let mut h = bench(&two);
        h.set_input("ground_tx", Value::Bytes(frame_to(102, 1, 4))).unwrap();
        assert_eq!(arrival(&mut h, "uav2_rx", 200), None);
        let mut h = bench(&two);
        h.set_input("uav2_tx", Value::Bytes(frame_to(1, 102, 4))).unwrap();
        assert_eq!(arrival(&mut h, "ground_rx", 200), None);
        let mut h = bench(&two);
        h.set_input("ground_tx", Value::Bytes(frame_to(101, 1, 4))).unwrap();
        assert!(arrival(&mut h, "uav1_rx", 200).is_some());
        // After it: heard.
        let mut h = bench(&two.replace("(2, 0.0, 1.0)", "(2, 0.0, 0.0)"));
        h.set_input("uav2_tx", Value::Bytes(frame_to(1, 102, 4))).unwrap();
        assert!(arrival(&mut h, "ground_rx", 200).is_some());
        // A UAV the channel does not have: refused.
        let e = Harness::new(
            &crate::registry(),
            "radio_channel",
            &EXACT.replace("(", "(uav_outages: [(2, 0.0, 1.0)], "),
            1000.0,
        )
        .err()
        .unwrap();
        assert!(
            e.contains("uav_outages (2, 0, 1) is not a (uav, start_s, duration_s) triple of a UAV 1…1"),
            "{e}"
        );
    }

    #[test]
    fn an_overloaded_channel_drops_what_waits_too_long() {
        // 300 baud: a 33-byte frame takes 1.1 s, longer than the 0.5 s queue.
        let mut h = bench(&EXACT.replace("(", "(baud: 300.0, "));
        for _ in 0..3 {
            h.set_input("ground_tx", Value::Bytes(frame_to(101, 1, 17))).unwrap();
            h.step().unwrap();
        }
        let r = h.finish();
        assert_eq!(
            (r["frames_sent"].as_u64(), r["frames_dropped_queue"].as_u64()),
            (Some(3), Some(2))
        );
    }

    #[test]
    fn loss_and_corruption_come_at_their_rates_from_the_seed() {
        let run = |seed: u64| {
            let p = "(loss_probability: 0.2, corrupt_probability: 0.1, latency_min_s: 0.0, latency_max_s: 0.0)";
            let mut h = Harness::with_seed(&crate::registry(), "radio_channel", p, 100.0, seed).unwrap();
            let mut received = Vec::new();
            for k in 0..10_001 {
                if k < 10_000 {
                    h.set_input("ground_tx", Value::Bytes(frame_to(101, 1, 17))).unwrap();
                }
                h.step().unwrap();
                h.output_only().unwrap();
                if let Value::Bytes(b) = h.output("uav1_rx").unwrap() {
                    received.extend_from_slice(b);
                }
            }
            h.step().unwrap();
            let r = h.finish().clone();
            (r, received)
        };
        let (r, bytes) = run(5);
        let lost = r["frames_lost"].as_f64().unwrap() / 10_000.0;
        let corrupt = r["frames_corrupted"].as_f64().unwrap() / r["frames_delivered"].as_f64().unwrap();
        assert!((lost - 0.2).abs() < 0.02, "lost {lost}");
        assert!((corrupt - 0.1).abs() < 0.02, "corrupted {corrupt}");
        // What the decoder makes of it: every undamaged frame, intact. (Two flips
        // in one bit of two header bytes pass the header's XOR, so a few damaged
        // ones decode with other header fields; the receivers' address checks and
        // the payload's CRC are what stand behind it.)
        let mut d = crate::codec::Decoder::new();
        let sent = crate::codec::Decoder::new().push_collect(&frame_to(101, 1, 17)).pop();
        let good = d
            .push_collect(&bytes)
            .into_iter()
            .filter(|f| Some(f) == sent.as_ref())
            .count() as u64;
        let delivered = r["frames_delivered"].as_u64().unwrap();
        assert_eq!(good, delivered - r["frames_corrupted"].as_u64().unwrap());
        // The same seed, the same losses; another seed, others.
        assert_eq!(run(5).1, bytes);
        assert_ne!(run(6).1, bytes);
    }

    #[test]
    fn bad_parameters_are_refused_with_the_fix() {
        let err = |p: &str| {
            Harness::new(&crate::registry(), "radio_channel", p, 100.0)
                .err()
                .unwrap()
        };
        assert_eq!(
            err("(uavs: 3, uav_addresses: [101, 102])"),
            "uav_addresses has 2 addresses for 3 UAVs; give one per UAV"
        );
        assert_eq!(
            err("(latency_min_s: 0.2, latency_max_s: 0.1)"),
            "latency_max_s (0.1) is below latency_min_s (0.2); the jitter is drawn between them"
        );
        assert_eq!(
            err("(uav_addresses: [1, 102])"),
            "address 1 is used twice or is the broadcast address 65535; give every node its own"
        );
        let e = err("(uavs: 6)");
        assert!(e.starts_with("uavs must be within [1, 5]"), "{e}");
    }
}

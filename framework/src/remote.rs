//! A model stepped in lockstep with a peer process over UDP: the two sides of one
//! experiment ([`crate::graph::split`]), the ground station in one process and the
//! vehicles in another (hardware in the loop), exchanging their boundary values at
//! every base step.
//!
//! # One step `n`, on each side
//! 1. (real time) wait for the step's wall-clock instant, `start + n · step / factor`;
//! 2. the output pass at `t_n` of the blocks the exposed outputs need ([`feeders`]);
//! 3. send the exposed outputs at `t_n` to the peer, and receive the peer's;
//! 4. set them as this side's exposed inputs at `t_n`;
//! 5. the update pass (`Simulation::update`: the output pass again, with the inputs
//!    set, then the record, the update, the stop check).
//!
//! Both sides send before they receive, so the exchange costs one trip, not two. It
//! gives the single-process run's values exactly when no exposed output depends,
//! within a step, on an exposed input (the outputs sent in 3 are then those of the
//! output pass in 5): [`Session::start`] checks this on both models and refuses a
//! split through a feedthrough path, naming it. The autoland's cut, at the radio
//! channel (which holds every frame for its time on air) and at the measurements
//! the ground station's filters take in their update, has none, so the two
//! processes' records are the single process's, bit for bit.
//!
//! # The datagrams
//! `SHL1`, a kind byte, the session token (u64) and a step number (u64), big-endian,
//! then: `Hello` (role, seed, base step, and the name and type of every exposed
//! output and input), `Step` (the values at step n and at n − 1), `Bye` (the last
//! values, and why the side ended). A side that misses the peer's `Step` resends
//! its own every 20 ms: the peer then takes what it missed from the `n − 1` part.
//! A datagram from another address, with another token, or that does not parse is
//! refused and counted, never taken. No message from the peer for `peer_timeout`
//! (1 s at most by default) ends the run as "peer lost", record and summary intact.

use crate::error::Error;
use crate::exec::{Simulation, StopReason};
use crate::graph::build::Model;
use crate::value::Value;
use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

const MAGIC: &[u8; 4] = b"SHL1";
const HELLO: u8 = 1;
const STEP: u8 = 2;
const BYE: u8 = 3;
/// The largest datagram UDP carries over IPv4.
const MAX_DATAGRAM: usize = 65_507;
/// How often a side repeats its message while it waits for the peer's.
const RESEND: Duration = Duration::from_millis(20);

/// How a side joins its peer.
#[derive(Clone, Debug)]
pub struct SessionOptions {
    /// This side's name (`ground`, `vehicles`), and the peer's.
    pub role: String,
    pub peer_role: String,
    /// Where this side listens.
    pub listen: SocketAddr,
    /// Where the peer listens; when `None`, the first sender of a valid `Hello`
    /// with the token.
    pub peer: Option<SocketAddr>,
    /// The session token both sides were given: datagrams without it are refused.
    pub token: u64,
    /// Pace the steps by the wall clock at this factor (1.0: real time).
    pub realtime: Option<f64>,
    /// Silence from the peer that ends the run.
    pub peer_timeout: Duration,
    /// How long to wait for the peer to appear.
    pub connect_timeout: Duration,
}

/// What a session counted, for the run's folder (`hil.json`).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct SessionStats {
    pub role: String,
    pub peer: String,
    pub steps: u64,
    pub datagrams_sent: u64,
    pub datagrams_received: u64,
    pub resent: u64,
    /// Datagrams refused: another sender, another token, or not a message.
    pub refused: u64,
    /// Why the run ended, as this side saw it.
    pub ended: String,
    /// Real time only: how late each step started after its wall-clock instant.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lateness: Option<Lateness>,
    pub realtime_factor: Option<f64>,
}

/// Percentiles of the steps' lateness, in µs.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Lateness {
    pub steps: u64,
    pub p50_us: f64,
    pub p95_us: f64,
    pub p99_us: f64,
    pub max_us: f64,
    pub mean_us: f64,
    /// Standard deviation of the lateness: the jitter.
    pub jitter_us: f64,
}

/// A side's connection to its peer.
pub struct Session {
    socket: UdpSocket,
    peer: Option<SocketAddr>,
    opts: SessionOptions,
    /// Peer output k feeds this model's external input `map[k]`.
    map: Vec<usize>,
    /// This side's last `Step` (what a resend repeats) and the values in it.
    last: Vec<u8>,
    prev_values: Vec<Value>,
    /// The peer ended after this step, with this reason.
    peer_ended: Option<(u64, String)>,
    hello: Vec<u8>,
    /// The same, saying that the peer's `Hello` has arrived.
    hello_ack: Vec<u8>,
    base_ns: u64,
    /// The blocks the exposed outputs need ([`feeders`]).
    feeders: Vec<bool>,
    start: Option<Instant>,
    late_ns: Vec<u64>,
    pub stats: SessionStats,
}

/// What the exchange at one step gave.
pub enum Exchanged {
    /// The peer's values are set; take the step.
    Go,
    /// The peer ended after the previous step: end here too.
    PeerEnded(String),
}

fn err(message: impl Into<String>) -> Error {
    Error::invalid(None, message)
}

/// The blocks whose output pass the exposed outputs need at an instant: the
/// blocks of those outputs, and recursively the producers of their feedthrough
/// inputs.
pub fn feeders(model: &Model) -> Vec<bool> {
    let mut mark = vec![false; model.blocks.len()];
    let mut stack: Vec<usize> = model.outputs.iter().map(|o| model.signals[o.signal].block).collect();
    while let Some(b) = stack.pop() {
        if std::mem::replace(&mut mark[b], true) {
            continue;
        }
        for w in model.wires.iter().filter(|w| w.to_block == b) {
            if model.blocks[b].decl.is_feedthrough(w.to_input) {
                stack.push(model.signals[w.signal].block);
            }
        }
    }
    mark
}

/// The exposed outputs of `model` that depend, within one step, on one of its
/// exposed inputs: `(input, output)` names.
pub fn feedthrough_paths(model: &Model) -> Vec<(String, String)> {
    let mut found = Vec::new();
    for input in &model.inputs {
        let mut seen = vec![false; model.signals.len()];
        let mut stack: Vec<(usize, usize)> = input.consumers.clone();
        while let Some((b, i)) = stack.pop() {
            let block = &model.blocks[b];
            for &(fi, fo) in &block.decl.feedthrough {
                if fi != i {
                    continue;
                }
                let s = block.out_start + fo;
                if std::mem::replace(&mut seen[s], true) {
                    continue;
                }
                for w in model.wires.iter().filter(|w| w.signal == s) {
                    stack.push((w.to_block, w.to_input));
                }
            }
        }
        for o in &model.outputs {
            if seen[o.signal] {
                found.push((input.name.clone(), o.name.clone()));
            }
        }
    }
    found
}

// ---------------------------------------------------------------------------
// The wire

fn put_str(out: &mut Vec<u8>, s: &str) {
    let b = s.as_bytes();
    let n = b.len().min(u16::MAX as usize);
    out.extend_from_slice(&(n as u16).to_be_bytes());
    out.extend_from_slice(&b[..n]);
}

fn put_value(out: &mut Vec<u8>, v: &Value) {
    match v {
        Value::F64(x) => {
            out.push(0);
            out.extend_from_slice(&x.to_bits().to_be_bytes());
        }
        Value::I64(x) => {
            out.push(1);
            out.extend_from_slice(&x.to_be_bytes());
        }
        Value::Bool(x) => {
            out.push(2);
            out.push(u8::from(*x));
        }
        Value::Vec3(x) => {
            out.push(3);
            for c in x {
                out.extend_from_slice(&c.to_bits().to_be_bytes());
            }
        }
        Value::Array(x) => {
            out.push(4);
            out.extend_from_slice(&(x.len() as u32).to_be_bytes());
            for c in x.iter() {
                out.extend_from_slice(&c.to_bits().to_be_bytes());
            }
        }
        Value::Bytes(x) => {
            out.push(5);
            out.extend_from_slice(&(x.len() as u32).to_be_bytes());
            out.extend_from_slice(x);
        }
        Value::Message(x) => {
            out.push(6);
            out.extend_from_slice(&(x.len() as u32).to_be_bytes());
            for f in x.iter() {
                put_value(out, f);
            }
        }
    }
}

/// A cursor over a datagram; every read checks the length.
struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let end = self.at.checked_add(n)?;
        let s = self.b.get(self.at..end)?;
        self.at = end;
        Some(s)
    }
    fn u8(&mut self) -> Option<u8> {
        self.take(1).map(|s| s[0])
    }
    fn u16(&mut self) -> Option<u16> {
        self.take(2).map(|s| u16::from_be_bytes([s[0], s[1]]))
    }
    fn u32(&mut self) -> Option<u32> {
        self.take(4).map(|s| u32::from_be_bytes(s.try_into().unwrap_or([0; 4])))
    }
    fn u64(&mut self) -> Option<u64> {
        self.take(8).map(|s| u64::from_be_bytes(s.try_into().unwrap_or([0; 8])))
    }
    fn f64(&mut self) -> Option<f64> {
        self.u64().map(f64::from_bits)
    }
    fn str(&mut self) -> Option<String> {
        let n = self.u16()? as usize;
        String::from_utf8(self.take(n)?.to_vec()).ok()
    }
    fn value(&mut self, depth: u32) -> Option<Value> {
        if depth > 8 {
            return None;
        }
        Some(match self.u8()? {
            0 => Value::F64(self.f64()?),
            1 => Value::I64(self.u64()? as i64),
            2 => Value::Bool(self.u8()? != 0),
            3 => Value::Vec3([self.f64()?, self.f64()?, self.f64()?]),
            4 => {
                let n = self.u32()? as usize;
                if n > self.b.len() / 8 {
                    return None;
                }
                let mut v = Vec::with_capacity(n);
                for _ in 0..n {
                    v.push(self.f64()?);
                }
                Value::Array(v)
            }
            5 => {
                let n = self.u32()? as usize;
                Value::Bytes(self.take(n)?.to_vec())
            }
            6 => {
                let n = self.u32()? as usize;
                if n > self.b.len() {
                    return None;
                }
                let mut v = Vec::with_capacity(n);
                for _ in 0..n {
                    v.push(self.value(depth + 1)?);
                }
                Value::Message(v)
            }
            _ => return None,
        })
    }
    fn values(&mut self) -> Option<Vec<Value>> {
        let n = self.u16()? as usize;
        (0..n).map(|_| self.value(0)).collect()
    }
}

fn header(kind: u8, token: u64, step: u64) -> Vec<u8> {
    let mut m = Vec::with_capacity(64);
    m.extend_from_slice(MAGIC);
    m.push(kind);
    m.extend_from_slice(&token.to_be_bytes());
    m.extend_from_slice(&step.to_be_bytes());
    m
}

fn put_values(m: &mut Vec<u8>, values: &[Value]) {
    m.extend_from_slice(&(values.len() as u16).to_be_bytes());
    for v in values {
        put_value(m, v);
    }
}

/// A datagram's parts, once its magic and token are checked.
enum Msg {
    Hello {
        /// The sender has the receiver's `Hello` already (no answer needed).
        has_yours: bool,
        role: String,
        seed: u64,
        base_ns: u64,
        outputs: Vec<(String, String)>,
        inputs: Vec<(String, String)>,
    },
    Step {
        n: u64,
        now: Vec<Value>,
        prev: Vec<Value>,
    },
    Bye {
        n: u64,
        last: Vec<Value>,
        reason: String,
    },
}

fn parse(b: &[u8], token: u64) -> Option<Msg> {
    let mut r = Reader { b, at: 0 };
    if r.take(4)? != MAGIC {
        return None;
    }
    let kind = r.u8()?;
    if r.u64()? != token {
        return None;
    }
    let n = r.u64()?;
    let msg = match kind {
        HELLO => {
            let role = r.str()?;
            let (seed, base_ns) = (r.u64()?, r.u64()?);
            let mut list = || -> Option<Vec<(String, String)>> {
                let k = r.u16()? as usize;
                (0..k).map(|_| Some((r.str()?, r.str()?))).collect()
            };
            let outputs = list()?;
            let inputs = list()?;
            Msg::Hello {
                has_yours: n == 1,
                role,
                seed,
                base_ns,
                outputs,
                inputs,
            }
        }
        STEP => Msg::Step {
            n,
            now: r.values()?,
            prev: r.values()?,
        },
        BYE => Msg::Bye {
            n,
            last: r.values()?,
            reason: r.str()?,
        },
        _ => return None,
    };
    (r.at == b.len()).then_some(msg)
}

fn hello_of(model: &Model, opts: &SessionOptions, has_yours: bool) -> Vec<u8> {
    let mut m = header(HELLO, opts.token, u64::from(has_yours));
    put_str(&mut m, &opts.role);
    m.extend_from_slice(&model.seed.to_be_bytes());
    m.extend_from_slice(&model.base_ns.to_be_bytes());
    m.extend_from_slice(&(model.outputs.len() as u16).to_be_bytes());
    for o in &model.outputs {
        put_str(&mut m, &o.name);
        put_str(&mut m, &model.signals[o.signal].ty.to_string());
    }
    m.extend_from_slice(&(model.inputs.len() as u16).to_be_bytes());
    for i in &model.inputs {
        put_str(&mut m, &i.name);
        put_str(&mut m, &i.ty.to_string());
    }
    m
}

impl Session {
    /// Binds `opts.listen`, finds the peer and checks that the two sides fit: the
    /// same seed and base step, every exposed input of each fed by an exposed
    /// output of the other of the same name and type, and no exposed output that
    /// depends on an exposed input within a step.
    pub fn start(model: &Model, opts: SessionOptions) -> Result<Session, Error> {
        let mut s = Session::bind(model, opts)?;
        s.connect(model)?;
        Ok(s)
    }

    /// [`Session::start`] in two halves: bind (so that [`Session::local_addr`] can
    /// be handed to the peer before it starts), then [`Session::connect`].
    pub fn bind(model: &Model, opts: SessionOptions) -> Result<Session, Error> {
        if let Some((i, o)) = feedthrough_paths(model).first() {
            return Err(err(format!(
                "the {} side's output {o} depends on its input {i} within a step, so the two processes could not step at once; cut the graph where a block holds its output (a state), e.g. at the radio channel",
                opts.role
            )));
        }
        let socket = UdpSocket::bind(opts.listen)
            .map_err(|e| err(format!("{}: cannot listen on {}: {e}", opts.role, opts.listen)))?;
        let s = Session {
            hello: hello_of(model, &opts, false),
            hello_ack: hello_of(model, &opts, true),
            base_ns: model.base_ns,
            feeders: Vec::new(),
            socket,
            peer: opts.peer,
            map: Vec::new(),
            last: Vec::new(),
            prev_values: model
                .outputs
                .iter()
                .map(|o| model.signals[o.signal].ty.zero())
                .collect(),
            peer_ended: None,
            start: None,
            late_ns: Vec::new(),
            stats: SessionStats {
                role: opts.role.clone(),
                realtime_factor: opts.realtime,
                ..SessionStats::default()
            },
            opts,
        };
        Ok(s)
    }

    /// The address this side listens on (with the port the system chose for `:0`).
    pub fn local_addr(&self) -> Option<SocketAddr> {
        self.socket.local_addr().ok()
    }

    fn send(&mut self, m: &[u8]) {
        if let Some(p) = self.peer
            && self.socket.send_to(m, p).is_ok()
        {
            self.stats.datagrams_sent += 1;
        }
    }

    /// Waits up to `wait` for a datagram from the peer with the token; `None` on
    /// silence. Refused datagrams are counted and skipped.
    fn recv(&mut self, wait: Duration) -> Result<Option<Msg>, Error> {
        let until = Instant::now() + wait;
        let mut buf = vec![0u8; MAX_DATAGRAM + 1];
        loop {
            let left = until.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(None);
            }
            self.socket
                .set_read_timeout(Some(left.max(Duration::from_micros(100))))
                .map_err(|e| err(format!("{}: {e}", self.opts.role)))?;
            let (n, from) = match self.socket.recv_from(&mut buf) {
                Ok(x) => x,
                Err(e) if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => {
                    return Ok(None);
                }
                // An ICMP "port unreachable" of an earlier send: the peer is not
                // there (yet); keep listening until the timeout says otherwise.
                Err(e) if e.kind() == std::io::ErrorKind::ConnectionRefused => continue,
                Err(e) => return Err(err(format!("{}: receiving from the peer: {e}", self.opts.role))),
            };
            if self.peer.is_some_and(|p| p != from) {
                self.stats.refused += 1;
                continue;
            }
            match parse(&buf[..n], self.opts.token) {
                Some(m) => {
                    if self.peer.is_none() {
                        self.peer = Some(from);
                    }
                    self.stats.datagrams_received += 1;
                    return Ok(Some(m));
                }
                None => self.stats.refused += 1,
            }
        }
    }

    /// The handshake: `Hello` every 50 ms until the peer's arrives and fits.
    pub fn connect(&mut self, model: &Model) -> Result<(), Error> {
        let until = Instant::now() + self.opts.connect_timeout;
        let hello = self.hello.clone();
        let mut last_hello = Instant::now() - Duration::from_secs(1);
        loop {
            if last_hello.elapsed() >= Duration::from_millis(50) {
                self.send(&hello);
                last_hello = Instant::now();
            }
            if Instant::now() >= until {
                return Err(err(format!(
                    "{}: no {} side answered within {:.0} s{} (start it with the same graph and --token)",
                    self.opts.role,
                    self.opts.peer_role,
                    self.opts.connect_timeout.as_secs_f64(),
                    self.peer.map_or(String::new(), |p| format!(" at {p}")),
                )));
            }
            let Some(m) = self.recv(Duration::from_millis(50))? else {
                continue;
            };
            // A `Step` before the peer's `Hello`: it took ours and waits at step 0,
            // and its `Hello` was lost; it sends it again.
            let Msg::Hello {
                has_yours,
                role,
                seed,
                base_ns,
                outputs,
                inputs,
            } = m
            else {
                continue;
            };
            if !has_yours {
                let ack = self.hello_ack.clone();
                self.send(&ack);
            }
            self.fit(model, &role, seed, base_ns, &outputs, &inputs)?;
            self.stats.peer = format!("{role} at {}", self.peer.map_or("?".into(), |p| p.to_string()));
            return Ok(());
        }
    }

    fn fit(
        &mut self,
        model: &Model,
        role: &str,
        seed: u64,
        base_ns: u64,
        outputs: &[(String, String)],
        inputs: &[(String, String)],
    ) -> Result<(), Error> {
        let me = &self.opts.role;
        if role != self.opts.peer_role {
            return Err(err(format!(
                "{me}: the peer is a `{role}` side, not `{}`; start one ground and one vehicles side",
                self.opts.peer_role
            )));
        }
        if seed != model.seed || base_ns != model.base_ns {
            return Err(err(format!(
                "{me}: the {role} side runs seed {seed} at a {base_ns} ns step, this side seed {} at {} ns; give both the same graph, --seed and --set",
                model.seed, model.base_ns
            )));
        }
        let mut map = Vec::with_capacity(outputs.len());
        for (name, ty) in outputs {
            let Some(i) = model.input(name) else {
                return Err(err(format!(
                    "{me}: the {role} side sends `{name}`, which this side does not take; split both from the same graph"
                )));
            };
            let mine = model.inputs[i].ty.to_string();
            if *ty != mine {
                return Err(err(format!(
                    "{me}: `{name}` comes from the {role} side as {ty}, this side takes {mine}"
                )));
            }
            map.push(i);
        }
        for i in &model.inputs {
            if !outputs.iter().any(|(n, _)| *n == i.name) {
                return Err(err(format!(
                    "{me}: this side takes `{}`, which the {role} side does not send; split both from the same graph",
                    i.name
                )));
            }
        }
        let _ = inputs;
        self.map = map;
        Ok(())
    }

    /// Before the output pass of step `n` in real time: waits for its instant.
    pub fn pace(&mut self, n: u64) {
        let base_ns = self.base_ns;
        let Some(factor) = self.opts.realtime else {
            return;
        };
        let start = *self.start.get_or_insert_with(Instant::now);
        let due = start + Duration::from_secs_f64(n as f64 * base_ns as f64 / 1e9 / factor);
        loop {
            let now = Instant::now();
            if now >= due {
                self.late_ns.push((now - due).as_nanos() as u64);
                return;
            }
            let left = due - now;
            // Sleep most of the way, then spin the last 200 µs.
            if left > Duration::from_micros(300) {
                std::thread::sleep(left - Duration::from_micros(200));
            } else {
                std::hint::spin_loop();
            }
        }
    }

    /// Step `n`'s exchange: computes and sends this side's exposed outputs,
    /// receives the peer's and sets them as this side's inputs.
    pub fn exchange(&mut self, sim: &mut Simulation) -> Result<Exchanged, Error> {
        let n = sim.step_index();
        if self.feeders.is_empty() {
            self.feeders = feeders(sim.model());
        }
        let feeders = std::mem::take(&mut self.feeders);
        let r = sim.output_some(&feeders);
        self.feeders = feeders;
        r?;
        if let Some((m, reason)) = &self.peer_ended
            && *m < n
        {
            return Ok(Exchanged::PeerEnded(reason.clone()));
        }
        let model = sim.model();
        let now: Vec<Value> = model.outputs.iter().map(|o| sim.read(o.signal).clone()).collect();
        let mut m = header(STEP, self.opts.token, n);
        put_values(&mut m, &now);
        put_values(&mut m, &self.prev_values);
        if m.len() > MAX_DATAGRAM {
            return Err(err(format!(
                "{}: the boundary's values at step {n} take {} bytes, more than a datagram carries ({MAX_DATAGRAM})",
                self.opts.role,
                m.len()
            )));
        }
        self.last = m;
        let last = self.last.clone();
        self.send(&last);
        self.prev_values = now;
        let values = match self.wait_for(n)? {
            Some(v) => v,
            None => {
                let reason = self.peer_ended.as_ref().map_or(String::new(), |(_, r)| r.clone());
                return Ok(Exchanged::PeerEnded(reason));
            }
        };
        if values.len() != self.map.len() {
            return Err(err(format!(
                "{}: the peer sent {} values at step {n}, not {}",
                self.opts.role,
                values.len(),
                self.map.len()
            )));
        }
        for (k, v) in values.iter().enumerate() {
            sim.set_input(self.map[k], v)?;
        }
        self.stats.steps += 1;
        Ok(Exchanged::Go)
    }

    /// The peer's values at step `n` (`None`: it ended before it).
    fn wait_for(&mut self, n: u64) -> Result<Option<Vec<Value>>, Error> {
        let lost_at = Instant::now() + self.opts.peer_timeout;
        loop {
            let left = lost_at.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Err(err(format!(
                    "link to the {} side lost: no message for {:.1} s at step {n} (t = {} s); it stopped or died, this side ends here",
                    self.opts.peer_role,
                    self.opts.peer_timeout.as_secs_f64(),
                    crate::check::short_number(n as f64 * self.base_ns as f64 / 1e9)
                )));
            }
            let Some(m) = self.recv(left.min(RESEND))? else {
                let last = self.last.clone();
                self.send(&last);
                self.stats.resent += 1;
                continue;
            };
            match m {
                Msg::Step { n: k, now, .. } if k == n => return Ok(Some(now)),
                Msg::Step { n: k, prev, .. } if k == n + 1 => return Ok(Some(prev)),
                // The peer still waits for our previous step: repeat ours (it
                // holds that step's values too).
                Msg::Step { n: k, .. } if k + 1 == n => {
                    let last = self.last.clone();
                    self.send(&last);
                    self.stats.resent += 1;
                }
                Msg::Step { .. } => {}
                Msg::Bye { n: k, last, reason } => {
                    self.peer_ended = Some((k, reason));
                    if k == n {
                        return Ok(Some(last));
                    }
                    if k < n {
                        return Ok(None);
                    }
                }
                // A `Hello` that lacks ours: our answer was lost.
                Msg::Hello { has_yours: false, .. } => {
                    let ack = self.hello_ack.clone();
                    self.send(&ack);
                }
                Msg::Hello { .. } => {}
            }
        }
    }

    /// Tells the peer this side ended after its last step (sent three times: the
    /// peer times out if all are lost), and closes the figures.
    pub fn finish(&mut self, last_step: u64, reason: &StopReason) {
        let mut m = header(BYE, self.opts.token, last_step);
        put_values(&mut m, &self.prev_values);
        put_str(&mut m, &reason.to_string());
        for _ in 0..3 {
            self.send(&m);
        }
        self.stats.ended = reason.to_string();
        if self.opts.realtime.is_some() && !self.late_ns.is_empty() {
            let mut v = self.late_ns.clone();
            v.sort_unstable();
            let q = |p: f64| v[((p * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1] as f64 / 1e3;
            let mean = v.iter().map(|&x| x as f64).sum::<f64>() / v.len() as f64;
            let var = v.iter().map(|&x| (x as f64 - mean).powi(2)).sum::<f64>() / v.len() as f64;
            self.stats.lateness = Some(Lateness {
                steps: v.len() as u64,
                p50_us: q(0.50),
                p95_us: q(0.95),
                p99_us: q(0.99),
                max_us: v[v.len() - 1] as f64 / 1e3,
                mean_us: mean / 1e3,
                jitter_us: var.sqrt() / 1e3,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_round_trip_and_garbage_is_refused() {
        let vals = vec![
            Value::F64(-1.5),
            Value::I64(-7),
            Value::Bool(true),
            Value::Vec3([1.0, f64::MIN_POSITIVE, -0.0]),
            Value::Array(vec![1.0, 2.0]),
            Value::Bytes(vec![0x5A, 0xA5, 0]),
            Value::Message(vec![Value::F64(3.0), Value::Bytes(vec![])]),
        ];
        let mut m = header(STEP, 42, 9);
        put_values(&mut m, &vals);
        put_values(&mut m, &vals[..1]);
        match parse(&m, 42) {
            Some(Msg::Step { n, now, prev }) => {
                assert_eq!((n, now, prev), (9, vals.clone(), vals[..1].to_vec()));
            }
            _ => panic!("did not parse"),
        }
        assert!(parse(&m, 41).is_none(), "another token");
        for cut in 0..m.len() {
            assert!(parse(&m[..cut], 42).is_none(), "cut at {cut}");
        }
        let mut longer = m.clone();
        longer.push(0);
        assert!(parse(&longer, 42).is_none(), "trailing bytes");
    }
}

//! `shipland hil …`: one experiment in two processes, the ground station and the
//! vehicles, joined by UDP (hardware in the loop: the vehicles' process stands in
//! for the aircraft a simulator computer flies, the link between them is the same).

use clap::{Args, Subcommand};
use shipland_framework::Error;
use shipland_framework::exec::{Simulation, StopReason};
use shipland_framework::graph::build::{LoadOptions, Model, build_with, load_flat};
use shipland_framework::graph::split::{Side, side};
use shipland_framework::remote::{Exchanged, Session, SessionOptions};
use shipland_framework::run::{Feed, run_driven};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

/// The ground station's default address, and the vehicles'.
const GROUND_ADDR: &str = "127.0.0.1:47101";
const VEHICLES_ADDR: &str = "127.0.0.1:47102";

#[derive(Subcommand)]
pub enum HilCommand {
    /// Run the ground station's side of GRAPH (the components its `split.ground`
    /// names), stepping in lockstep with a `hil vehicles` process.
    Ground(SideArgs),
    /// Run the vehicles' side of GRAPH (every other component), stepping in
    /// lockstep with a `hil ground` process.
    Vehicles(SideArgs),
    /// Run both sides: the ground station here, the vehicles in a child process,
    /// over loopback with a fresh session token. Writes OUT/ground and OUT/vehicles.
    Run {
        /// The graph file (RON), with a `split` section.
        graph: PathBuf,
        /// Output folder [default: runs/hil/<graph name>].
        #[arg(long)]
        out: Option<PathBuf>,
        #[command(flatten)]
        common: CommonArgs,
    },
}

/// What both sides take.
#[derive(Args, Clone)]
pub struct CommonArgs {
    /// Replace the graph's master seed (give both sides the same).
    #[arg(long)]
    seed: Option<u64>,
    /// Override a parameter: `component.parameter=value` (RON value); repeatable.
    #[arg(long = "set", value_name = "K=V")]
    sets: Vec<String>,
    /// Stop at this time, in seconds, instead of the graph's stop time.
    #[arg(long)]
    stop: Option<f64>,
    /// Pace the steps by the wall clock: 1.0 is real time, 2.0 twice as fast.
    /// Without it the two processes step as fast as they can (lockstep).
    #[arg(long, value_name = "FACTOR")]
    realtime: Option<f64>,
    /// Silence from the peer, in seconds, after which this side ends ("peer lost").
    #[arg(long, default_value_t = 0.5)]
    peer_timeout: f64,
    /// How long to wait, in seconds, for the peer to appear.
    #[arg(long, default_value_t = 30.0)]
    connect_timeout: f64,
    /// Write into the output folder even if it holds other files.
    #[arg(long)]
    force: bool,
}

/// One side's own arguments.
#[derive(Args, Clone)]
pub struct SideArgs {
    /// The graph file (RON), with a `split` section; both sides load the same.
    graph: PathBuf,
    /// Where this side listens [default: ground 127.0.0.1:47101, vehicles 127.0.0.1:47102].
    #[arg(long)]
    listen: Option<SocketAddr>,
    /// Where the peer listens [default for the vehicles: 127.0.0.1:47101; the ground
    /// station takes the first peer that says hello with the token].
    #[arg(long)]
    peer: Option<SocketAddr>,
    /// The session token (decimal, or hex with 0x), the same on both sides: a
    /// datagram without it is refused.
    #[arg(long)]
    token: String,
    /// Output folder [default: runs/hil/<graph name>/<side>].
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    common: CommonArgs,
}

fn invalid(message: impl Into<String>) -> Error {
    Error::invalid(None, message)
}

fn parse_token(t: &str) -> Result<u64, Error> {
    let parsed = match t.strip_prefix("0x").or_else(|| t.strip_prefix("0X")) {
        Some(h) => u64::from_str_radix(h, 16),
        None => t.parse(),
    };
    parsed.map_err(|_| invalid(format!("--token {t}: not a number (decimal, or hex with 0x)")))
}

/// A fresh token from the system's random source (not part of any result).
fn fresh_token() -> u64 {
    let mut b = [0u8; 8];
    if let Ok(mut f) = std::fs::File::open("/dev/urandom") {
        let _ = std::io::Read::read_exact(&mut f, &mut b);
    }
    let t = u64::from_le_bytes(b);
    if t != 0 {
        t
    } else {
        std::process::id() as u64 ^ 0x9E37_79B9_7F4A_7C15
    }
}

/// The model of one side of `graph`.
fn side_model(graph: &Path, which: Side, c: &CommonArgs) -> Result<Model, Error> {
    let registry = crate::registry();
    let opts = LoadOptions::with_sets(c.seed, c.sets.clone());
    let flat = load_flat(graph, &registry, &opts)?;
    let mut part = side(&flat, which)?;
    // What crosses the cut keeps the unit it has in the whole graph (a sum's output
    // follows its inputs, which on one side alone come from outside).
    let whole = build_with(flat, &registry, &opts)?;
    let mut opts = opts;
    for e in &part.inputs {
        if let Some(s) = whole.signal(&e.name) {
            opts.input_units
                .insert(e.name.clone(), whole.signals[s].unit.to_string());
        }
    }
    if let Some(t) = c.stop {
        let mut stop = part.stop.clone().unwrap_or_default();
        stop.time_s = Some(t);
        part.stop = Some(stop);
    }
    build_with(part, &registry, &opts)
}

fn seconds(what: &str, s: f64) -> Result<Duration, Error> {
    Duration::try_from_secs_f64(s).map_err(|_| invalid(format!("--{what} {s}: not a number of seconds")))
}

fn session_options(which: Side, a: &SideArgs) -> Result<SessionOptions, Error> {
    let (listen, peer) = match which {
        Side::Ground => (GROUND_ADDR, None),
        Side::Vehicles => (VEHICLES_ADDR, Some(GROUND_ADDR)),
    };
    let parse = |s: &str| s.parse::<SocketAddr>().map_err(|e| invalid(format!("{s}: {e}")));
    if let Some(f) = a.common.realtime
        && !(f.is_finite() && f > 0.0)
    {
        return Err(invalid(format!(
            "--realtime {f}: give a factor above 0 (1.0: real time)"
        )));
    }
    Ok(SessionOptions {
        role: which.name().into(),
        peer_role: which.other().name().into(),
        listen: a.listen.map_or_else(|| parse(listen), Ok)?,
        peer: match a.peer {
            Some(p) => Some(p),
            None => peer.map(parse).transpose()?,
        },
        token: parse_token(&a.token)?,
        realtime: a.common.realtime,
        peer_timeout: seconds("peer-timeout", a.common.peer_timeout)?,
        connect_timeout: seconds("connect-timeout", a.common.connect_timeout)?,
    })
}

/// Runs one side to its end; the exit code says how it ended.
fn run_side(which: Side, a: &SideArgs, bound: Option<(Model, Session)>) -> Result<ExitCode, Error> {
    let (model, mut session) = match bound {
        Some(b) => b,
        None => {
            let model = side_model(&a.graph, which, &a.common)?;
            let session = Session::bind(&model, session_options(which, a)?)?;
            (model, session)
        }
    };
    let dir = a.out.clone().unwrap_or_else(|| {
        let stem = model.name.rsplit_once('.').map_or(model.name.as_str(), |(g, _)| g);
        Path::new("runs").join("hil").join(stem).join(which.name())
    });
    shipland_framework::output::claim_run_dir(&dir, &model.name, a.common.force)?;
    session.connect(&model)?;
    let mut sim = Simulation::new(model);
    let r = run_driven(
        which.name().into(),
        &a.graph,
        &dir,
        &mut sim,
        &mut |sim: &mut Simulation| {
            session.pace(sim.step_index());
            Ok(match session.exchange(sim)? {
                Exchanged::Go => Feed::Go,
                Exchanged::PeerEnded(why) => Feed::End(StopReason::Ended(format!(
                    "the {} side ended: {why}",
                    which.other().name()
                ))),
            })
        },
    )?;
    session.finish(sim.step_index().saturating_sub(1), &r.outcome.reason);
    let stats = serde_json::to_string_pretty(&session.stats).map_err(|e| invalid(e.to_string()))?;
    shipland_framework::output::write_atomic(&dir.join("hil.json"), (stats + "\n").as_bytes())?;
    let s = &r.summary;
    println!(
        "{} side of {}: stopped at t = {} ({})",
        which.name(),
        a.graph.display(),
        shipland_framework::time::Time(s.stop.time_ns),
        s.stop.reason
    );
    let st = &session.stats;
    println!(
        "  {} steps in lockstep with {}: {:.3} s wall; {} datagrams sent, {} received, {} resent, {} refused",
        st.steps, st.peer, s.wall_time_s, st.datagrams_sent, st.datagrams_received, st.resent, st.refused
    );
    if let Some(l) = &st.lateness {
        println!(
            "  real time ×{}: lateness p50 {:.0} µs, p95 {:.0} µs, p99 {:.0} µs, max {:.0} µs, jitter {:.0} µs over {} steps",
            st.realtime_factor.unwrap_or(1.0),
            l.p50_us,
            l.p95_us,
            l.p99_us,
            l.max_us,
            l.jitter_us,
            l.steps
        );
    }
    crate::print_record_line(&r);
    for (path, res) in &s.results {
        for (k, v) in res {
            println!("  {path}.{k} = {v}");
        }
    }
    println!(
        "  summary: {}  session: {}",
        dir.join("summary.json").display(),
        dir.join("hil.json").display()
    );
    if let Some(e) = &r.outcome.error {
        eprintln!("error: {}", shipland_framework::check::shorten_words(&e.to_string()));
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

pub fn dispatch(command: HilCommand) -> Result<ExitCode, Error> {
    match command {
        HilCommand::Ground(a) => run_side(Side::Ground, &a, None),
        HilCommand::Vehicles(a) => run_side(Side::Vehicles, &a, None),
        HilCommand::Run { graph, out, common } => {
            let token = format!("{:#x}", fresh_token());
            let ground_model = side_model(&graph, Side::Ground, &common)?;
            // Both sides are loaded before either starts: a graph that does not
            // split fails here, not in the child.
            side_model(&graph, Side::Vehicles, &common)?;
            let name = ground_model
                .name
                .rsplit_once('.')
                .map_or(ground_model.name.clone(), |(g, _)| g.into());
            let out = out.unwrap_or_else(|| Path::new("runs").join("hil").join(name));
            let args = SideArgs {
                graph: graph.clone(),
                listen: Some("127.0.0.1:0".parse().map_err(|_| invalid("loopback"))?),
                peer: None,
                token,
                out: Some(out.join("ground")),
                common: common.clone(),
            };
            let session = Session::bind(&ground_model, session_options(Side::Ground, &args)?)?;
            let addr = session
                .local_addr()
                .ok_or_else(|| invalid("the ground station's socket has no address"))?;
            let exe = std::env::current_exe().map_err(|e| invalid(format!("cannot find this program: {e}")))?;
            let mut cmd = std::process::Command::new(exe);
            cmd.args(["hil", "vehicles"])
                .arg(&graph)
                .args([
                    "--listen",
                    "127.0.0.1:0",
                    "--peer",
                    &addr.to_string(),
                    "--token",
                    &args.token,
                ])
                .arg("--out")
                .arg(out.join("vehicles"))
                .args(["--peer-timeout", &common.peer_timeout.to_string()]);
            if let Some(s) = common.seed {
                cmd.args(["--seed", &s.to_string()]);
            }
            for s in &common.sets {
                cmd.args(["--set", s]);
            }
            if let Some(s) = common.stop {
                cmd.args(["--stop", &s.to_string()]);
            }
            if let Some(f) = common.realtime {
                cmd.args(["--realtime", &f.to_string()]);
            }
            if common.force {
                cmd.arg("--force");
            }
            let mut child = cmd
                .spawn()
                .map_err(|e| invalid(format!("cannot start the vehicles' process: {e}")))?;
            let ground = run_side(Side::Ground, &args, Some((ground_model, session)));
            if ground.is_err() {
                let _ = child.kill();
            }
            let vehicles = child
                .wait()
                .map_err(|e| invalid(format!("the vehicles' process: {e}")))?;
            let ground = ground?;
            if !vehicles.success() {
                eprintln!("error: the vehicles' process ended with {vehicles}");
                return Ok(ExitCode::from(1));
            }
            Ok(ground)
        }
    }
}

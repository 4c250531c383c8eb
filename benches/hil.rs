//! The cost of running one experiment as two lockstep sides over UDP: a datagram's
//! round trip on loopback, and the calm autoland stepped as its ground station and
//! vehicles sides (two threads, two sockets, the same protocol `shipland hil` runs
//! between two processes) against the same graph in one simulation (the baseline,
//! measured in the same run).
//!
//! Run: `cargo bench --bench hil`.

use criterion::{Criterion, criterion_group, criterion_main};
use shipland_framework::exec::{NoObserver, Simulation};
use shipland_framework::graph::build::{LoadOptions, Model, build_with, load, load_flat};
use shipland_framework::graph::split::{Side, side};
use shipland_framework::remote::{Exchanged, Session, SessionOptions};
use std::net::UdpSocket;
use std::path::Path;
use std::time::Duration;

const GRAPH: &str = "models/autoland_calm.ron";

fn path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(GRAPH)
}

fn side_model(which: Side) -> Model {
    let registry = shipland_components::registry();
    let opts = LoadOptions::default();
    let flat = load_flat(&path(), &registry, &opts).expect("graph loads");
    build_with(side(&flat, which).expect("graph splits"), &registry, &opts).expect("side builds")
}

fn single() -> u64 {
    let model = load(&path(), &shipland_components::registry(), &LoadOptions::default()).expect("graph loads");
    let mut sim = Simulation::new(model);
    sim.run(&mut NoObserver).steps
}

/// One side to its end (or its peer's).
fn run_side(model: Model, mut session: Session) -> u64 {
    session.connect(&model).expect("peer");
    let mut sim = Simulation::new(model);
    while let Exchanged::Go = session.exchange(&mut sim).expect("exchange") {
        if let Some(reason) = sim.update(&mut NoObserver).expect("step") {
            session.finish(sim.step_index() - 1, &reason);
            break;
        }
    }
    sim.step_index()
}

fn split() -> u64 {
    let (g, v) = (side_model(Side::Ground), side_model(Side::Vehicles));
    let opts = |role: &str, peer: &str, at| SessionOptions {
        role: role.into(),
        peer_role: peer.into(),
        listen: "127.0.0.1:0".parse().unwrap(),
        peer: at,
        token: 7,
        realtime: None,
        peer_timeout: Duration::from_secs(2),
        connect_timeout: Duration::from_secs(5),
    };
    let gs = Session::bind(&g, opts("ground", "vehicles", None)).unwrap();
    let addr = gs.local_addr();
    let vs = Session::bind(&v, opts("vehicles", "ground", addr)).unwrap();
    let ground = std::thread::spawn(move || run_side(g, gs));
    let steps = run_side(v, vs);
    ground.join().unwrap();
    steps
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("hil");
    g.sample_size(10);
    // A 200-byte datagram there and back between two sockets on loopback.
    let a = UdpSocket::bind("127.0.0.1:0").unwrap();
    let b = UdpSocket::bind("127.0.0.1:0").unwrap();
    let (aa, ba) = (a.local_addr().unwrap(), b.local_addr().unwrap());
    let echo = std::thread::spawn(move || {
        let mut buf = [0u8; 512];
        while let Ok((n, from)) = b.recv_from(&mut buf) {
            if n == 1 {
                break;
            }
            let _ = b.send_to(&buf[..n], from);
        }
    });
    let msg = [0x5Au8; 200];
    let mut buf = [0u8; 512];
    g.bench_function("loopback round trip (200 B)", |bench| {
        bench.iter(|| {
            a.send_to(&msg, ba).unwrap();
            a.recv_from(&mut buf).unwrap()
        })
    });
    a.send_to(&[0], ba).unwrap();
    echo.join().unwrap();
    let _ = aa;
    g.bench_function("calm autoland, one simulation (baseline)", |bench| bench.iter(single));
    g.bench_function("calm autoland, ground + vehicles in lockstep over UDP", |bench| {
        bench.iter(split)
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

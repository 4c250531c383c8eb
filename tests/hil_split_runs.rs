//! Hardware in the loop: the autoland's ground station and vehicles in two
//! `shipland` processes joined by UDP on loopback (`shipland hil`). Checked with real
//! processes and sockets: the lockstep split gives the single process's records bit
//! for bit; killing either process ends the other within a second with a readable
//! record; a stray sender is refused; a real-time run reports its lateness; sides
//! that do not fit are refused naming why.

mod common;
use common::*;

use serde_json::Value as Json;
use shipland_framework::record::Record;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The signals of each side of the autoland graphs (what the two records hold).
const GROUND: &str = "glideslope.*,guidance.*";
const VEHICLES: &str = "uav/*,ship.*,net.*,wind.*,uav_link.*,gps_common.*";

fn json(path: &std::path::Path) -> Json {
    serde_json::from_slice(&std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap()
}

fn same(signals: &str, a: &std::path::Path, b: &std::path::Path) {
    let r = shipland(&[
        "compare",
        "--signals",
        signals,
        a.to_str().unwrap(),
        b.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{signals}: {}{}", text(&r.stdout), text(&r.stderr));
    assert!(text(&r.stdout).starts_with("identical"), "{}", text(&r.stdout));
}

#[test]
fn a_lockstep_split_run_is_the_single_process_run_bit_for_bit() {
    for graph in ["models/autoland_calm.ron", "models/autoland_sea_state_3.ron"] {
        let name = graph.trim_start_matches("models/").trim_end_matches(".ron");
        let single = scratch(&format!("hil_single_{name}"));
        let r = shipland(&["run", graph, "--out", single.to_str().unwrap()]);
        assert!(r.status.success(), "{}", text(&r.stderr));
        let split = scratch(&format!("hil_split_{name}"));
        let r = shipland(&["hil", "run", graph, "--out", split.to_str().unwrap(), "--force"]);
        assert!(r.status.success(), "{graph}: {}{}", text(&r.stdout), text(&r.stderr));
        same(GROUND, &single, &split.join("ground"));
        same(VEHICLES, &single, &split.join("vehicles"));
        // The vehicles' side ended it at the net; the ground station followed.
        let g = json(&split.join("ground/summary.json"));
        assert_eq!(g["stop"]["reason"], "the vehicles side ended: net.impact became true");
        assert_eq!(
            json(&split.join("vehicles/summary.json"))["results"]["net"]["impact.captured"],
            json(&single.join("summary.json"))["results"]["net"]["impact.captured"]
        );
        let s = json(&split.join("ground/hil.json"));
        assert_eq!(s["refused"], 0);
        assert!(s["steps"].as_u64().unwrap() > 5000, "{s}");
    }
}

/// Starts one side on fixed loopback ports (each test its own pair).
fn side(which: &str, port: u16, extra: &[&str], out: &std::path::Path) -> Child {
    let (listen, peer) = match which {
        "ground" => (port, port + 1),
        _ => (port + 1, port),
    };
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_shipland"));
    cmd.args(["hil", which, "models/autoland_calm.ron", "--token", "0x5eed"])
        .args(["--listen", &format!("127.0.0.1:{listen}")])
        .args(["--out", out.to_str().unwrap(), "--force"])
        .args(extra)
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    if which == "vehicles" {
        cmd.args(["--peer", &format!("127.0.0.1:{peer}")]);
    }
    cmd.spawn().expect("start shipland hil")
}

#[test]
fn killing_either_process_ends_the_other_within_a_second_with_its_record() {
    for (victim, port) in [("vehicles", 47311u16), ("ground", 47321)] {
        let dir = scratch(&format!("hil_kill_{victim}"));
        let slow = ["--realtime", "1.0"];
        let mut g = side("ground", port, &slow, &dir.join("ground"));
        let mut v = side("vehicles", port, &slow, &dir.join("vehicles"));
        std::thread::sleep(Duration::from_millis(1500));
        let (dead, alive, alive_name) = match victim {
            "vehicles" => (&mut v, &mut g, "ground"),
            _ => (&mut g, &mut v, "vehicles"),
        };
        assert!(alive.try_wait().unwrap().is_none(), "{alive_name} ended early");
        dead.kill().unwrap();
        let killed = Instant::now();
        let _ = dead.wait();
        let status = loop {
            if let Some(s) = alive.try_wait().unwrap() {
                break s;
            }
            assert!(
                killed.elapsed() < Duration::from_secs(5),
                "{alive_name} hangs after {victim} died"
            );
            std::thread::sleep(Duration::from_millis(10));
        };
        let took = killed.elapsed();
        // Detection within the 0.5 s peer timeout, the record and summary written after.
        assert!(took < Duration::from_secs(1), "{alive_name} took {took:?} to end");
        assert_eq!(
            status.code(),
            Some(1),
            "a lost peer ends the run as stopped by an error"
        );
        let summary = json(&dir.join(alive_name).join("summary.json"));
        let reason = summary["stop"]["reason"].as_str().unwrap();
        assert!(reason.contains(&format!("link to the {victim} side lost")), "{reason}");
        let t = summary["stop"]["time_s"].as_f64().unwrap();
        assert!((0.5..3.0).contains(&t), "stopped at {t} s");
        // The record is whole: it opens, and holds the samples up to the loss.
        let rec = Record::open(&dir.join(alive_name).join("record")).unwrap();
        assert!(rec.end().stop_time.as_secs_f64() > 0.5);
    }
}

#[test]
fn a_stray_sender_is_refused_and_changes_nothing() {
    let dir = scratch("hil_stray");
    let port = 47331u16;
    let mut g = side(
        "ground",
        port,
        &["--realtime", "4.0", "--stop", "3"],
        &dir.join("ground"),
    );
    let mut v = side(
        "vehicles",
        port,
        &["--realtime", "4.0", "--stop", "3"],
        &dir.join("vehicles"),
    );
    std::thread::sleep(Duration::from_millis(300));
    let stray = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    for garbage in [&b"SHL1\x02 not the token"[..], &[0u8; 40][..], &b"\x5a\xa5 hello"[..]] {
        for p in [port, port + 1] {
            stray.send_to(garbage, ("127.0.0.1", p)).unwrap();
        }
    }
    assert!(g.wait().unwrap().success());
    assert!(v.wait().unwrap().success());
    let refused = json(&dir.join("ground/hil.json"))["refused"].as_u64().unwrap()
        + json(&dir.join("vehicles/hil.json"))["refused"].as_u64().unwrap();
    assert_eq!(refused, 6, "every stray datagram refused");
    // The same run as without them.
    let clean = scratch("hil_stray_clean");
    let r = shipland(&[
        "hil",
        "run",
        "models/autoland_calm.ron",
        "--stop",
        "3",
        "--out",
        clean.to_str().unwrap(),
        "--force",
    ]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    same(GROUND, &clean.join("ground"), &dir.join("ground"));
    same(VEHICLES, &clean.join("vehicles"), &dir.join("vehicles"));
}

#[test]
fn a_real_time_run_reports_its_lateness() {
    // 60 s of the sea-state-3 autoland (its UAV reaches the net at about 61 s), in
    // real time: a minute of wall clock. The lateness figures are for the benchmark
    // and the note; here only that they are there.
    let dir = scratch("hil_realtime");
    let r = shipland(&[
        "hil",
        "run",
        "models/autoland_sea_state_3.ron",
        "--realtime",
        "1.0",
        "--stop",
        "60",
        "--out",
        dir.to_str().unwrap(),
        "--force",
    ]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    for s in ["ground", "vehicles"] {
        let h = json(&dir.join(s).join("hil.json"));
        let l = &h["lateness"];
        for k in ["p50_us", "p95_us", "p99_us", "max_us", "jitter_us"] {
            assert!(l[k].as_f64().is_some_and(|x| x >= 0.0), "{s}: {k} in {h}");
        }
        assert_eq!(l["steps"], 6001, "{s}");
        // Paced: 60 s of simulated time took about 60 s.
        let wall = json(&dir.join(s).join("summary.json"))["wall_time_s"].as_f64().unwrap();
        assert!((59.9..70.0).contains(&wall), "{s}: {wall} s wall");
    }
    assert!(text(&r.stdout).contains("lateness p50"), "{}", text(&r.stdout));
}

#[test]
fn sides_that_do_not_fit_are_refused_naming_why() {
    // Another seed on one side.
    let dir = scratch("hil_misfit");
    let port = 47341u16;
    let mut g = side("ground", port, &["--connect-timeout", "5"], &dir.join("ground"));
    let v = side(
        "vehicles",
        port,
        &["--seed", "2", "--connect-timeout", "5"],
        &dir.join("vehicles"),
    );
    let out = v.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let e = text(&out.stderr);
    assert!(
        e.contains("the ground side runs seed 1 at a 10000000 ns step, this side seed 2"),
        "{e}"
    );
    let _ = g.kill();
    let _ = g.wait();
    // A graph that does not say how it splits.
    let r = shipland(&["hil", "run", "models/flight_past_ship.ron"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(
        text(&r.stderr).contains("the graph does not say how it splits; add `split: (ground: [\"…\"])`"),
        "{}",
        text(&r.stderr)
    );
    // A wrong token: nobody answers.
    let dir = scratch("hil_token");
    let port = 47351u16;
    let mut g = side("ground", port, &["--connect-timeout", "2"], &dir.join("ground"));
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_shipland"));
    let v = cmd
        .args([
            "hil",
            "vehicles",
            "models/autoland_calm.ron",
            "--token",
            "0xbad",
            "--connect-timeout",
            "1",
        ])
        .args([
            "--listen",
            &format!("127.0.0.1:{}", port + 1),
            "--peer",
            &format!("127.0.0.1:{port}"),
        ])
        .args(["--out", dir.join("vehicles").to_str().unwrap(), "--force"])
        .current_dir(root())
        .output()
        .unwrap();
    assert_eq!(v.status.code(), Some(2));
    assert!(
        text(&v.stderr).contains("vehicles: no ground side answered within 1 s at 127.0.0.1:47351"),
        "{}",
        text(&v.stderr)
    );
    let g_out = g.wait().unwrap();
    assert_eq!(g_out.code(), Some(2), "the ground station gave up too");
    let _ = &mut g;
}

#[test]
fn any_graph_splits_where_a_state_cuts_it_and_nowhere_else() {
    // The example signal chain cut after the sum: bit for bit the single run.
    let g = "tests/graphs/good/split_signal_chain.ron";
    let single = scratch("hil_chain_single");
    assert!(
        shipland(&["run", g, "--out", single.to_str().unwrap()])
            .status
            .success()
    );
    let split = scratch("hil_chain_split");
    let r = shipland(&["hil", "run", g, "--out", split.to_str().unwrap(), "--force"]);
    assert!(r.status.success(), "{}{}", text(&r.stdout), text(&r.stderr));
    same("smooth.*,area.*", &single, &split.join("ground"));
    same("wave.*,scale.*,jitter.*,mix.*", &single, &split.join("vehicles"));
    // Cut through a feedthrough path: refused before anything runs, naming it.
    let r = shipland(&["hil", "run", "tests/graphs/bad_split_through_feedthrough.ron"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(
        text(&r.stderr).contains(
            "the ground side's output mix.y depends on its input jitter.y within a step, so the two processes could not step at once; cut the graph where a block holds its output (a state), e.g. at the radio channel"
        ),
        "{}",
        text(&r.stderr)
    );
}

//! A record is a function of the graph and its seed alone: the same graph and seed
//! give the same bytes run after run, on several threads at once, from a debug
//! and a release build, and across a checkpoint and restore; another seed changes
//! the noise and nothing else; adding a component changes no other component's
//! noise (each stream is keyed by the master seed and its component's path).

mod common;

use shipland_framework::Error;
use shipland_framework::exec::{Observer, Simulation};
use shipland_framework::graph::build::{LoadOptions, Model, load};
use shipland_framework::math;
use shipland_framework::record::{Comparison, Divergence, Record, compare};
use shipland_framework::rng::RngStream;
use shipland_framework::run::run_to_dir;
use shipland_framework::time::Time;
use shipland_framework::value::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

const SIGNAL_CHAIN: &str = "models/examples/signal_chain.ron";
const SENSOR_FLEET: &str = "models/examples/sensor_fleet.ron";

fn model(graph: &Path, opts: &LoadOptions) -> Model {
    load(graph, &common::registry(), opts).unwrap_or_else(|e| panic!("{}: {e}", graph.display()))
}

/// Runs `graph` into `dir` and gives the record's bytes.
fn run(graph: &Path, opts: &LoadOptions, dir: &Path) -> Vec<u8> {
    let r = run_to_dir(model(graph, opts), graph, dir, &mut |_| {}).unwrap();
    assert!(r.outcome.error.is_none(), "{:?}", r.outcome.error);
    std::fs::read(dir.join("record")).unwrap()
}

fn f64_of(v: &Value) -> f64 {
    match v {
        Value::F64(x) => *x,
        other => panic!("not an f64 signal: {other:?}"),
    }
}

/// The bits of one recorded f64 signal, sample by sample.
fn series_bits(r: &Record, name: &str) -> Vec<(Time, u64)> {
    let s = r
        .series(name)
        .unwrap_or_else(|| panic!("{}: no signal {name}", r.file()));
    s.into_iter().map(|(t, v)| (t, f64_of(v).to_bits())).collect()
}

#[test]
fn the_same_graph_and_seed_give_byte_identical_records() {
    let dir = common::scratch("determinism_same_seed");
    let graph = Path::new(SIGNAL_CHAIN);
    let a = run(graph, &LoadOptions::default(), &dir.join("a"));
    let b = run(graph, &LoadOptions::default(), &dir.join("b"));
    assert!(a == b, "two runs of {SIGNAL_CHAIN} wrote different bytes");
    let (ra, rb) = (
        Record::open(&dir.join("a/record")).unwrap(),
        Record::open(&dir.join("b/record")).unwrap(),
    );
    // 20 s at 100 Hz, both ends included; six outputs (the probe has none).
    assert_eq!(
        compare(&ra, &rb),
        Comparison::Identical {
            samples: 20 * 100 + 1,
            signals: 6
        }
    );
    assert_eq!(ra.sha256(), rb.sha256());
}

#[test]
fn another_seed_changes_the_noise_and_nothing_else() {
    let dir = common::scratch("determinism_other_seed");
    let graph = Path::new(SIGNAL_CHAIN);
    run(graph, &LoadOptions::default(), &dir.join("a"));
    run(
        graph,
        &LoadOptions {
            seed: Some(43),
            ..LoadOptions::default()
        },
        &dir.join("b"),
    );
    let (ra, rb) = (
        Record::open(&dir.join("a/record")).unwrap(),
        Record::open(&dir.join("b/record")).unwrap(),
    );
    assert_eq!((ra.header().master_seed, rb.header().master_seed), (42, 43));

    // Deterministic signals: the sine and its gain are the same bit for bit.
    for name in ["wave.y", "scale.y"] {
        assert_eq!(
            series_bits(&ra, name),
            series_bits(&rb, name),
            "{name} depends on the seed"
        );
    }
    // The noise is a fresh draw at each of its steps, so every sample differs; so do
    // the signals downstream of it, from its first sample (mix) or a step later.
    let differing = |name: &str| {
        series_bits(&ra, name)
            .iter()
            .zip(series_bits(&rb, name))
            .filter(|(a, b)| **a != *b)
            .count()
    };
    assert_eq!(
        differing("jitter.y"),
        2001,
        "some noise samples do not depend on the seed"
    );
    assert_eq!(differing("mix.y"), 2001);
    for name in ["smooth.y", "area.y"] {
        assert!(differing(name) > 1900, "{name} does not follow the noise");
    }
    // Each seed's noise is its stream's draws, keyed by the seed and the block's path.
    for (r, seed) in [(&ra, 42), (&rb, 43)] {
        let mut rng = RngStream::new(seed, "jitter", "noise");
        let noise = series_bits(r, "jitter.y");
        for (k, (t, bits)) in noise.iter().enumerate() {
            // 50 Hz noise recorded at 100 Hz: a new draw at every other sample.
            assert_eq!(*t, Time(k as u64 * 10_000_000));
            if k % 2 == 0 {
                let want = rng.gaussian(0.0, 0.1);
                assert_eq!(*bits, want.to_bits(), "seed {seed}: noise at t = {t}");
            } else {
                assert_eq!(*bits, noise[k - 1].1, "seed {seed}: noise not held at t = {t}");
            }
        }
    }
    // The first divergence is the noise at t = 0 (area.y comes first but starts at 0).
    match compare(&ra, &rb) {
        Comparison::Differs(Divergence::Value { time, signal, .. }) => {
            assert_eq!((time, signal.as_str()), (Time::ZERO, "jitter.y"));
        }
        other => panic!("{other:?}"),
    }
}

/// Writes a copy of the sensor fleet with four sensors instead of three.
fn fleet_of_four(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(SENSOR_FLEET).unwrap();
    let three = ["count: 3,", r#"per_copy: [{}, {}, {"lag.tau_s": 1.0}]"#];
    let four = ["count: 4,", r#"per_copy: [{}, {}, {"lag.tau_s": 1.0}, {}]"#];
    let mut copy = text.clone();
    for (from, to) in three.iter().zip(four) {
        assert_eq!(copy.matches(from).count(), 1, "{SENSOR_FLEET} no longer holds `{from}`");
        copy = copy.replace(from, to);
    }
    std::fs::write(dir.join("sensor_fleet.ron"), copy).unwrap();
    std::fs::copy("models/examples/noisy_sensor.ron", dir.join("noisy_sensor.ron")).unwrap();
    dir.join("sensor_fleet.ron")
}

#[test]
fn adding_a_component_never_changes_another_ones_noise() {
    let dir = common::scratch("determinism_fleet");
    std::fs::create_dir_all(dir.join("four")).unwrap();
    let four = fleet_of_four(&dir.join("four"));
    run(Path::new(SENSOR_FLEET), &LoadOptions::default(), &dir.join("run3"));
    run(&four, &LoadOptions::default(), &dir.join("run4"));
    let (r3, r4) = (
        Record::open(&dir.join("run3/record")).unwrap(),
        Record::open(&dir.join("run4/record")).unwrap(),
    );
    assert!(r3.find_signal("sensor4/add.y").is_none());

    for s in 1..=3 {
        for port in ["add.y", "lag.y"] {
            let name = format!("sensor{s}/{port}");
            assert_eq!(
                series_bits(&r3, &name),
                series_bits(&r4, &name),
                "{name} changed when sensor4 was added"
            );
        }
    }
    // The noise each sensor adds is its own stream's draws: `add.y = lag.y + noise.y`
    // at every step (the sum folds from 0.0 in input order), the noise a fresh draw
    // keyed by the seed (7) and the path `sensor<i>/noise`, so copies differ.
    for s in 1..=4 {
        let measured = series_bits(&r4, &format!("sensor{s}/add.y"));
        let lagged = series_bits(&r4, &format!("sensor{s}/lag.y"));
        let mut rng = RngStream::new(7, &format!("sensor{s}/noise"), "noise");
        for ((t, m), (_, l)) in measured.iter().zip(&lagged) {
            let noise = rng.gaussian(0.0, 0.02);
            let want = (0.0 + f64::from_bits(*l)) + noise;
            assert_eq!(*m, want.to_bits(), "sensor{s} at t = {t}");
        }
    }
    assert_ne!(series_bits(&r4, "sensor1/add.y"), series_bits(&r4, "sensor2/add.y"));
}

#[test]
fn runs_on_four_threads_at_once_give_byte_identical_records() {
    let dir = common::scratch("determinism_threads");
    let graph = Path::new(SIGNAL_CHAIN);
    let alone = run(graph, &LoadOptions::default(), &dir.join("alone"));
    let records: Vec<Vec<u8>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..4)
            .map(|i| {
                let out = dir.join(format!("thread{i}"));
                s.spawn(move || run(graph, &LoadOptions::default(), &out))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (i, r) in records.iter().enumerate() {
        assert!(*r == alone, "the record of thread {i} differs from a run alone");
    }
}

/// Builds the `shipland` binary of the profile this test was not built with.
fn other_profile_binary() -> PathBuf {
    let mut cmd = Command::new(env!("CARGO"));
    cmd.args(["build", "--bin", "shipland", "--message-format=json-render-diagnostics"])
        .current_dir(common::root());
    if cfg!(debug_assertions) {
        cmd.arg("--release");
    }
    let out = cmd.output().expect("run cargo build");
    assert!(
        out.status.success(),
        "cargo build of the other profile failed:\n{}",
        common::text(&out.stderr)
    );
    // The last `compiler-artifact` message for the binary names its executable.
    common::text(&out.stdout)
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter(|m| m["reason"] == "compiler-artifact" && m["target"]["name"] == "shipland")
        .filter_map(|m| m["executable"].as_str().map(PathBuf::from))
        .next_back()
        .expect("cargo build named no shipland executable")
}

#[test]
fn debug_and_release_builds_write_identical_bytes() {
    let dir = common::scratch("determinism_profiles");
    let this = PathBuf::from(env!("CARGO_BIN_EXE_shipland"));
    let other = other_profile_binary();
    assert_ne!(this, other);
    for graph in [SIGNAL_CHAIN, SENSOR_FLEET] {
        let mut records = Vec::new();
        for (label, bin) in [("this", &this), ("other", &other)] {
            let out_dir = dir.join(format!(
                "{label}-{}",
                Path::new(graph).file_stem().unwrap().to_string_lossy()
            ));
            let out = Command::new(bin)
                .args(["run", graph, "--out"])
                .arg(&out_dir)
                .current_dir(common::root())
                .output()
                .unwrap();
            assert!(
                out.status.success(),
                "{} run {graph}: {}",
                bin.display(),
                common::text(&out.stderr)
            );
            records.push(std::fs::read(out_dir.join("record")).unwrap());
        }
        let profile = if cfg!(debug_assertions) { "debug" } else { "release" };
        assert!(
            records[0] == records[1],
            "{graph}: the {profile} build and the other one wrote different records"
        );
    }
}

/// Keeps the bits of every sample of every group.
#[derive(Default)]
struct Samples(Vec<(usize, Time, Vec<u64>)>);

impl Observer for Samples {
    fn sample(&mut self, _: &Model, group: usize, time: Time, values: &[&Value]) -> Result<(), Error> {
        self.0
            .push((group, time, values.iter().map(|v| f64_of(v).to_bits()).collect()));
        Ok(())
    }
}

/// `m` more steps of `sim`: what was recorded, and the bits of every signal after each step.
fn continue_for(sim: &mut Simulation, m: usize) -> (Samples, Vec<Vec<u64>>) {
    let mut seen = Samples::default();
    let mut signals = Vec::new();
    for _ in 0..m {
        assert_eq!(sim.step_once(&mut seen).unwrap(), None, "the run ended early");
        signals.push(sim.signals().iter().map(|v| f64_of(v).to_bits()).collect());
    }
    (seen, signals)
}

#[test]
fn a_restored_checkpoint_continues_bit_for_bit() {
    let graph = Path::new(SIGNAL_CHAIN);
    // 437 steps: not a multiple of the noise's (2) or the lag's (10) decimation, so
    // the checkpoint falls between their steps, with held values in flight.
    let (n, m) = (437, 600);
    let mut first = Simulation::new(model(graph, &LoadOptions::default()));
    continue_for(&mut first, n);
    let saved = first.save_state().unwrap();
    let (went_on, signals_on) = continue_for(&mut first, m);

    let mut restored = Simulation::new(model(graph, &LoadOptions::default()));
    restored.load_state(&saved).unwrap();
    assert_eq!(restored.time(), Time(n as u64 * 10_000_000));
    let (again, signals_again) = continue_for(&mut restored, m);
    assert_eq!(again.0.len(), m);
    assert_eq!(went_on.0, again.0, "the recorded samples after the restore differ");
    assert_eq!(signals_on, signals_again, "the signals after the restore differ");
    assert_eq!(first.save_state().unwrap(), restored.save_state().unwrap());

    // The noise after the restore goes on with its stream: draw k at step 2k.
    let jitter = first.model().record[0]
        .signals
        .iter()
        .position(|&s| first.model().signals[s].name == "jitter.y")
        .unwrap();
    let mut rng = RngStream::new(42, "jitter", "noise");
    let draws: Vec<u64> = (0..(n + m) / 2 + 1).map(|_| rng.gaussian(0.0, 0.1).to_bits()).collect();
    for (_, t, v) in &again.0 {
        let step = (t.0 / 10_000_000) as usize;
        assert_eq!(v[jitter], draws[step / 2], "noise at t = {t}");
    }
    // And the sine is the formula at each step's time.
    let wave = first.model().record[0]
        .signals
        .iter()
        .position(|&s| first.model().signals[s].name == "wave.y")
        .unwrap();
    for (_, t, v) in &again.0 {
        let want = 0.0 + 2.0 * math::sin(math::TAU * 0.25 * t.as_secs_f64() + 0.0);
        assert_eq!(v[wave], want.to_bits(), "wave at t = {t}");
    }
}

/// The refusal of a state saved from `from` by a simulation of `here`: it names the
/// first 12 hex digits of each graph's fingerprint.
fn refusal(here: &Model, from: &Model) -> String {
    format!(
        "simulation state: saved from a different graph (fingerprint {} here, {} in the state); restore it into the graph, parameters and rates it was saved from",
        &here.fingerprint[..12],
        &from.fingerprint[..12]
    )
}

/// Saves signal_chain after 25 steps and restores it into `other`: the error, after
/// checking that the refused restore left `other` as it was.
fn restore_chain_into(other: Model) -> String {
    let chain = model(Path::new(SIGNAL_CHAIN), &LoadOptions::default());
    let want = refusal(&other, &chain);
    let mut sim = Simulation::new(chain);
    continue_for(&mut sim, 25);
    let saved = sim.save_state().unwrap();
    let mut other = Simulation::new(other);
    let before = other.save_state().unwrap();
    let e = other
        .load_state(&saved)
        .expect_err("a signal_chain state was restored into another graph");
    assert_eq!(other.time(), Time::ZERO);
    assert!(
        other.save_state().unwrap() == before,
        "a refused restore changed the simulation"
    );
    assert_eq!(e.to_string(), want);
    want
}

#[test]
fn a_checkpoint_is_refused_by_a_graph_with_other_components() {
    restore_chain_into(model(Path::new(SENSOR_FLEET), &LoadOptions::default()));
}

#[test]
fn a_checkpoint_is_refused_by_a_graph_of_the_same_shape_with_other_components() {
    // Same number of components and outputs as signal_chain, with states that decode
    // in the same path order, but other components: the sine is a constant named
    // `wave`, and the sum is renamed `mixer` (still between `jitter` and `scale`).
    let dir = common::scratch("determinism_same_shape");
    let text = std::fs::read_to_string(SIGNAL_CHAIN).unwrap();
    let sine = r#"(name: "wave", kind: "sine", rate_hz: 100,
         params: (amplitude: 2.0, frequency_hz: 0.25, unit: "m")),"#;
    assert!(text.contains(sine), "{SIGNAL_CHAIN} changed");
    let other = text
        .replace(
            sine,
            r#"(name: "wave", kind: "constant", rate_hz: 100, params: (value: 5.0, unit: "m")),"#,
        )
        .replace("\"mix\"", "\"mixer\"")
        .replace("mix.", "mixer.")
        .replace("name: \"signal_chain\"", "name: \"other_chain\"");
    let path = dir.join("other_chain.ron");
    std::fs::write(&path, other).unwrap();
    let other = model(&path, &LoadOptions::default());
    let base = model(Path::new(SIGNAL_CHAIN), &LoadOptions::default());
    assert_eq!(
        (other.blocks.len(), other.signals.len()),
        (base.blocks.len(), base.signals.len())
    );
    restore_chain_into(other);
}

#[test]
fn a_checkpoint_is_refused_by_the_same_graph_with_other_parameters() {
    let sets = vec!["jitter.sigma=0.5".to_string()];
    restore_chain_into(model(
        Path::new(SIGNAL_CHAIN),
        &LoadOptions {
            sets,
            ..LoadOptions::default()
        },
    ));
}

/// A checkpoint of the sea-state-3 autoland taken mid-approach, restored into a new
/// model, ends the run exactly as the original: the same record samples from there,
/// the same final state and the same reported results (the reports so far are part
/// of the saved state).
#[test]
fn a_checkpoint_mid_approach_gives_the_same_results() {
    let graph = Path::new("models/autoland_sea_state_3.ron");
    let mut first = Simulation::new(model(graph, &LoadOptions::default()));
    for _ in 0..3000 {
        assert_eq!(first.update(&mut shipland_framework::exec::NoObserver).unwrap(), None);
    }
    let saved = first.save_state().unwrap();
    let end_first = first.run(&mut shipland_framework::exec::NoObserver);
    let mut restored = Simulation::new(model(graph, &LoadOptions::default()));
    restored.load_state(&saved).unwrap();
    let end_restored = restored.run(&mut shipland_framework::exec::NoObserver);
    assert_eq!(end_first.stop_time, end_restored.stop_time);
    assert_eq!(end_first.reason, end_restored.reason);
    assert_eq!(first.reports(), restored.reports());
    assert!(first.reports()["net"].contains_key("impact.error_m"));
    assert_eq!(first.state_hash().unwrap(), restored.state_hash().unwrap());
}

//! A model driven from outside: a subgraph file as the top of a model, its exposed
//! ports as external inputs and outputs, the driver calls (set inputs, output,
//! update, advance), and the contract that a part driven with the values it saw in
//! its parent reproduces its outputs bit for bit (replay). Also graphs built in Rust,
//! models loaded from memory, freshness of byte packets, and what the fingerprint
//! covers.

mod common;

use shipland_framework::Error;
use shipland_framework::exec::{NoObserver, Simulation, StopReason};
use shipland_framework::graph::build::{LoadOptions, StopChoice, load, load_def};
use shipland_framework::graph::def::GraphDef;
use shipland_framework::graph::file::{RecordSpec, StopSpec};
use shipland_framework::graph::loader::{Loader, MemoryLoader};
use shipland_framework::record::{Comparison, Record, compare, compare_signals};
use shipland_framework::replay::{ReplayOptions, replay};
use shipland_framework::run::run_to_dir;
use shipland_framework::value::Value;
use std::path::Path;
use std::sync::Arc;

const UAV: &str = "models/uav/silver_fox_uav.ron";

fn driven(path: &str, prefix: Option<&str>) -> Simulation {
    let model = load(
        Path::new(path),
        &common::registry(),
        &LoadOptions {
            base_rate_hz: Some(100.0),
            stop: StopChoice::None,
            prefix: prefix.map(str::to_string),
            seed: Some(1),
            ..LoadOptions::default()
        },
    )
    .unwrap();
    Simulation::new(model)
}

#[test]
fn a_subgraph_file_is_a_model_with_its_exposed_ports() {
    let sim = driven(UAV, None);
    let m = sim.model();
    let inputs: Vec<String> = m
        .inputs
        .iter()
        .map(|i| format!("{} {} [{}]", i.name, i.ty, i.unit))
        .collect();
    assert_eq!(
        inputs,
        [
            "airspeed_cmd f64 [m/s]",
            "climb_rate_cmd f64 [m/s]",
            "cmd_seq i64 [1]",
            "cut bool [1]",
            "gps_common_error Vec3 [m]",
            "turn_rate_cmd f64 [rad/s]",
            "wind Vec3 [m/s]",
        ]
    );
    let outputs: Vec<&str> = m.outputs.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(
        outputs,
        [
            "airspeed",
            "approach_airspeed",
            "baro_altitude",
            "euler",
            "gps_measured_at",
            "gps_position",
            "gps_valid",
            "measured_airspeed",
            "position",
            "velocity",
            "wing_span",
        ]
    );
    // Without a prefix the leaves are named as in the file; with one, as in a parent.
    assert!(m.block("airframe").is_some());
    let prefixed = driven(UAV, Some("uav"));
    assert!(prefixed.model().block("uav/airframe").is_some());
    let position = prefixed.model().output("position").unwrap();
    assert_eq!(
        prefixed.model().signals[prefixed.model().outputs[position].signal].name,
        "uav/airframe.position"
    );
}

#[test]
fn a_model_needs_a_base_rate_and_a_stop_only_when_run_alone() {
    let e = load(Path::new(UAV), &common::registry(), &LoadOptions::default())
        .err()
        .unwrap();
    assert_eq!(
        e.to_string(),
        "models/uav/silver_fox_uav.ron: the graph has no `base_rate_hz`; add e.g. `base_rate_hz: 1000` (a model driven from outside may be given one instead)"
    );
    let e = load(
        Path::new(UAV),
        &common::registry(),
        &LoadOptions {
            base_rate_hz: Some(100.0),
            ..LoadOptions::default()
        },
    )
    .err()
    .unwrap();
    assert_eq!(
        e.to_string(),
        "models/uav/silver_fox_uav.ron: the graph has no `stop`; add e.g. `stop: (time_s: 60.0)` or `stop: (when: [\"net.impact\"])`"
    );
    // A stop given by the caller ends a driven run like a graph's own.
    let mut sim = Simulation::new(
        load(
            Path::new(UAV),
            &common::registry(),
            &LoadOptions {
                base_rate_hz: Some(100.0),
                stop: StopChoice::Given(StopSpec {
                    time_s: Some(0.5),
                    when: vec![],
                }),
                ..LoadOptions::default()
            },
        )
        .unwrap(),
    );
    let out = sim.run(&mut NoObserver);
    assert_eq!((out.reason, out.steps), (StopReason::Time, 51));
}

#[test]
fn inputs_are_checked_by_type_value_and_name() {
    let mut sim = driven(UAV, None);
    let wind = sim.model().input("wind").unwrap();
    assert_eq!(
        sim.set_input(wind, &Value::F64(1.0)).unwrap_err().to_string(),
        "at t = 0 s: input `wind` of the model is Vec3 [m/s]; it cannot take 1"
    );
    assert_eq!(
        sim.set_input(wind, &Value::Vec3([0.0, f64::NAN, 0.0]))
            .unwrap_err()
            .to_string(),
        "at t = 0 s: input `wind`[1] of the model is NaN; give it a finite number"
    );
    assert_eq!(
        sim.set_input_named("wnd", &Value::Vec3([0.0; 3]))
            .unwrap_err()
            .to_string(),
        "the model has no input `wnd`; did you mean `wind`?"
    );
}

/// The output pass may run again at the same instant, before or after inputs change,
/// with the same result for the same inputs; the update pass then goes on as if it
/// had run once. Checked over every kind the sea-state-3 autoland uses, at each step.
#[test]
fn output_may_be_called_again_at_one_instant_with_the_same_result() {
    for graph in ["models/autoland_sea_state_3.ron", "models/examples/signal_chain.ron"] {
        let opts = LoadOptions {
            stop: StopChoice::Given(StopSpec {
                time_s: Some(20.0),
                when: vec![],
            }),
            ..LoadOptions::default()
        };
        let mut once = Simulation::new(load(Path::new(graph), &common::registry(), &opts).unwrap());
        let mut thrice = Simulation::new(load(Path::new(graph), &common::registry(), &opts).unwrap());
        loop {
            once.output().unwrap();
            thrice.output().unwrap();
            let first = thrice.signals().to_vec();
            let state = thrice.state_hash().unwrap();
            thrice.output().unwrap();
            thrice.output().unwrap();
            assert_eq!(thrice.signals(), &first[..], "{graph} at t = {}", thrice.time());
            assert_eq!(thrice.state_hash().unwrap(), state, "{graph} at t = {}", thrice.time());
            assert_eq!(once.signals(), thrice.signals());
            let (a, b) = (
                once.update(&mut NoObserver).unwrap(),
                thrice.update(&mut NoObserver).unwrap(),
            );
            assert_eq!(a, b);
            if a.is_some() {
                break;
            }
        }
        assert_eq!(once.state_hash().unwrap(), thrice.state_hash().unwrap(), "{graph}");
    }
}

/// `advance(k)` is `k` updates; stepping a model in communication steps of several
/// base steps gives the same states as stepping it one base step at a time.
#[test]
fn a_communication_step_is_a_whole_number_of_base_steps() {
    let mut a = driven(UAV, Some("uav"));
    let mut b = driven(UAV, Some("uav"));
    for sim in [&mut a, &mut b] {
        sim.set_input_named("airspeed_cmd", &Value::F64(22.0)).unwrap();
        sim.set_input_named("turn_rate_cmd", &Value::F64(0.05)).unwrap();
    }
    for _ in 0..40 {
        a.advance(5, &mut NoObserver).unwrap();
        for _ in 0..5 {
            b.update(&mut NoObserver).unwrap();
        }
    }
    assert_eq!(a.time(), b.time());
    assert_eq!(a.state_hash().unwrap(), b.state_hash().unwrap());
}

/// The UAV subgraph replayed from the sea-state-3 autoland's record (which records
/// its boundary at every step of what writes it) reproduces the UAV's recorded
/// outputs bit for bit; replayed into a heavier airframe it differs.
#[test]
fn a_part_replayed_from_its_recorded_boundary_is_identical() {
    let d = common::scratch("replay_uav");
    let (run, rep, heavy) = (d.join("run"), d.join("replay"), d.join("heavy"));
    let model = load(
        Path::new("models/autoland_sea_state_3.ron"),
        &common::registry(),
        &LoadOptions::default(),
    )
    .unwrap();
    run_to_dir(model, Path::new("models/autoland_sea_state_3.ron"), &run, &mut |_| {}).unwrap();
    let r = replay(
        Path::new(UAV),
        &run,
        &rep,
        &common::registry(),
        &ReplayOptions::default(),
    )
    .unwrap();
    assert_eq!(r.prefix, "uav");
    let (a, b) = (
        Record::open(&run.join("record")).unwrap(),
        Record::open(&rep.join("record")).unwrap(),
    );
    match compare_signals(&a, &b, &["uav/*".to_string()]).unwrap() {
        Comparison::Identical { signals, samples } => {
            assert_eq!(signals, 8);
            assert!(samples > 8 * 1000, "{samples}");
        }
        other => panic!("the replay differs: {other}"),
    }
    // The part's record ends where the run's did.
    assert_eq!(a.end().stop_time, b.end().stop_time);

    replay(
        Path::new(UAV),
        &run,
        &heavy,
        &common::registry(),
        &ReplayOptions {
            prefix: Some("uav".into()),
            sets: vec!["uav/airframe.mass_kg=11.0".into()],
            force: false,
        },
    )
    .unwrap();
    let c = Record::open(&heavy.join("record")).unwrap();
    assert!(matches!(
        compare_signals(&a, &c, &["uav/airframe.position".to_string()]).unwrap(),
        Comparison::Differs(_)
    ));
}

#[test]
fn a_replay_names_the_boundary_signals_its_record_lacks() {
    let d = common::scratch("replay_lacks");
    let run = d.join("run");
    // The calm autoland recording only what its plots need, at 20 Hz.
    let model = load(
        Path::new("models/autoland_calm.ron"),
        &common::registry(),
        &LoadOptions {
            record: Some(vec![RecordSpec {
                signals: vec!["uav/*".into(), "guidance.*".into(), "wind.*".into()],
                rate_hz: Some(20.0),
            }]),
            ..LoadOptions::default()
        },
    )
    .unwrap();
    run_to_dir(model, Path::new("models/autoland_calm.ron"), &run, &mut |_| {}).unwrap();
    let e = replay(
        Path::new(UAV),
        &run,
        &d.join("rep"),
        &common::registry(),
        &ReplayOptions::default(),
    )
    .err()
    .unwrap()
    .to_string();
    let want = format!(
        "{}: cannot replay `uav`: the record lacks its boundary at every step:\n  \
         `uav_link.airspeed_cmd` (feeding uav.airspeed_cmd): not in the record\n  \
         `uav_link.climb_rate_cmd` (feeding uav.climb_rate_cmd): not in the record\n  \
         `uav_link.cmd_seq` (feeding uav.cmd_seq): not in the record\n  \
         `uav_link.cut` (feeding uav.cut): not in the record\n  \
         `gps_common.error` (feeding uav.gps_common_error): not in the record\n  \
         `uav_link.turn_rate_cmd` (feeding uav.turn_rate_cmd): not in the record\n  \
         `wind.wind` (feeding uav.wind): recorded every 0.05 s, but written every 0.01 s: record it at 100 Hz\n\
         add the signals to the graph's record, e.g. `(signals: [\"…\"], rate_hz: …)`, and run it again",
        run.join("record").display()
    );
    assert_eq!(e, want);
}

/// The same graph built in Rust and read from its file gives the same record, byte for byte.
#[test]
fn a_graph_built_in_rust_runs_as_its_file_does() {
    let mut g = GraphDef::new("signal_chain");
    g.set_base_rate_hz(100.0).set_seed(42).set_stop(StopSpec {
        time_s: Some(20.0),
        when: vec![],
    });
    let file = std::fs::read_to_string("models/examples/signal_chain.ron").unwrap();
    assert!(
        file.contains("name: \"signal_chain\""),
        "the example changed: update this test"
    );
    g.add("wave", "sine", "(amplitude: 2.0, frequency_hz: 0.25, unit: \"m\")")
        .rate_hz(100.0);
    g.add("scale", "gain", "(k: 0.5)").rate_hz(100.0);
    g.add("jitter", "gaussian_noise", "(sigma: 0.1, unit: \"m\")")
        .rate_hz(50.0);
    g.add("mix", "sum", "(signs: [1.0, 1.0])").rate_hz(100.0);
    g.add("smooth", "first_order_lag", "(tau_s: 0.5)").rate_hz(10.0);
    g.add("area", "integrator", "(unit_in: \"m\", unit_out: \"m s\")")
        .rate_hz(100.0);
    g.add("watch", "probe", "()").rate_hz(10.0);
    for c in [
        "wave.y -> scale.u",
        "scale.y -> mix.u1",
        "jitter.y -> mix.u2",
        "mix.y -> smooth.u",
        "smooth.y -> area.u",
        "area.y -> watch.u",
    ] {
        g.connect(c);
    }
    g.record(&["*"], Some(100.0));
    let d = common::scratch("graph_in_rust");
    let built = load_def(&g, &common::registry(), &LoadOptions::default());
    let Ok(built) = built else {
        panic!("{}", built.err().unwrap());
    };
    let from_file = load(
        Path::new("models/examples/signal_chain.ron"),
        &common::registry(),
        &LoadOptions::default(),
    )
    .unwrap();
    if built.fingerprint != from_file.fingerprint {
        // The example's wiring differs from the one written here: say how.
        let listing = |m: &shipland_framework::graph::build::Model| shipland_framework::graph::describe::listing(m);
        panic!("built:\n{}\nfile:\n{}", listing(&built), listing(&from_file));
    }
    run_to_dir(built, Path::new("(built in Rust)"), &d.join("rust"), &mut |_| {}).unwrap();
    run_to_dir(
        from_file,
        Path::new("models/examples/signal_chain.ron"),
        &d.join("file"),
        &mut |_| {},
    )
    .unwrap();
    let (a, b) = (
        Record::open(&d.join("rust/record")).unwrap(),
        Record::open(&d.join("file/record")).unwrap(),
    );
    assert!(
        matches!(compare(&a, &b), Comparison::Identical { .. }),
        "{}",
        compare(&a, &b)
    );
    assert_eq!(
        std::fs::read(d.join("rust/record")).unwrap(),
        std::fs::read(d.join("file/record")).unwrap()
    );
}

/// A model's files, held in memory, build it again with no file on disk.
#[test]
fn a_model_loads_again_from_memory_without_its_files() {
    let d = common::scratch("from_memory");
    let src = d.join("models");
    // A copy of the graph and of every file it reads.
    for f in ["autoland_calm.ron", "uav/silver_fox_uav.ron"] {
        let to = src.join(f);
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        std::fs::copy(Path::new("models").join(f), &to).unwrap();
    }
    for dir in ["environment", "guidance", "sensors", "ships", "vehicles"] {
        std::fs::create_dir_all(src.join(dir)).unwrap();
        for e in std::fs::read_dir(Path::new("models").join(dir)).unwrap() {
            let e = e.unwrap();
            std::fs::copy(e.path(), src.join(dir).join(e.file_name())).unwrap();
        }
    }
    let graph = src.join("autoland_calm.ron");
    let first = load(&graph, &common::registry(), &LoadOptions::default()).unwrap();
    let memory: MemoryLoader = first
        .memory_loader(&shipland_framework::graph::loader::FileLoader)
        .unwrap();
    std::fs::remove_dir_all(&src).unwrap();
    assert!(memory.read_text(&graph).is_ok());
    let again = load(
        &graph,
        &common::registry(),
        &LoadOptions {
            loader: Some(Arc::new(memory)),
            ..LoadOptions::default()
        },
    )
    .unwrap();
    assert_eq!(again.fingerprint, first.fingerprint);
    let e = load(&graph, &common::registry(), &LoadOptions::default())
        .err()
        .unwrap();
    assert!(matches!(e, Error::MissingFile { .. }), "{e}");
}

/// `*` on both sides pairs copies: `src*.y -> mix.u*` wires src2 to mix.u2.
#[test]
fn wildcards_pair_copies_into_numbered_ports() {
    let mut g = GraphDef::new("pairs");
    g.set_base_rate_hz(10.0).set_stop(StopSpec {
        time_s: Some(0.0),
        when: vec![],
    });
    g.add("src", "constant", "(value: 1.0)").count(3);
    g.add("mix", "sum", "(signs: [1.0, 10.0, 100.0])");
    g.connect("src*.y -> mix.u*");
    let m = load_def(&g, &common::registry(), &LoadOptions::default()).unwrap();
    let wires: Vec<String> = m
        .wires
        .iter()
        .map(|w| {
            format!(
                "{} -> {}",
                m.signals[w.signal].name, m.blocks[w.to_block].decl.inputs[w.to_input].port.name
            )
        })
        .collect();
    assert_eq!(wires, ["src1.y -> u1", "src2.y -> u2", "src3.y -> u3"]);
    let mut sim = Simulation::new(m);
    sim.output().unwrap();
    let y = sim.model().signal("mix.y").unwrap();
    assert_eq!(sim.read(y), &Value::F64(111.0));
}

/// A byte packet is delivered once, at the step it is written; a scalar held between
/// its producer's steps is not fresh.
#[test]
fn packets_are_delivered_once_and_held_values_are_not_fresh() {
    let mut g = GraphDef::new("packets");
    g.set_base_rate_hz(100.0).set_stop(StopSpec {
        time_s: Some(0.99),
        when: vec![],
    });
    g.add("tx", "test_packet_source", "()").rate_hz(10.0);
    g.add("slow", "constant", "(value: 2.0)").rate_hz(10.0);
    g.add("rx", "test_packet_count", "()").rate_hz(100.0);
    g.connect("tx.y -> rx.u").connect("slow.y -> rx.x");
    let mut sim = Simulation::new(load_def(&g, &common::registry(), &LoadOptions::default()).unwrap());
    let out = sim.run(&mut NoObserver);
    assert_eq!(out.reason, StopReason::Time);
    let r = &sim.reports()["rx"];
    assert_eq!(
        (r["steps"].as_u64(), r["packets"].as_u64(), r["fresh_x"].as_u64()),
        (Some(100), Some(10), Some(10))
    );
}

#[test]
fn a_default_rate_may_follow_the_parameters() {
    let mut g = GraphDef::new("rates");
    g.set_base_rate_hz(100.0).set_stop(StopSpec {
        time_s: Some(1.0),
        when: vec![],
    });
    g.add("a", "test_stepper", "(step_s: 0.25)");
    g.add("b", "test_stepper", "()");
    let m = load_def(&g, &common::registry(), &LoadOptions::default()).unwrap();
    let periods: Vec<u64> = m.blocks.iter().map(|b| b.rate.period_ns()).collect();
    assert_eq!(periods, [250_000_000, 100_000_000]);
}

/// A data file a kind reads is part of the fingerprint, and a missing one is refused
/// with the parameter that named it.
#[test]
fn the_fingerprint_covers_the_files_kinds_read() {
    let d = common::scratch("fingerprint_files");
    std::fs::write(d.join("table.csv"), "1,2\n").unwrap();
    let graph = d.join("g.ron");
    std::fs::write(
        &graph,
        "Graph(base_rate_hz: 10, stop: (time_s: 1.0), components: [(name: \"t\", kind: \"test_table\", params: (file: \"table.csv\"))])",
    )
    .unwrap();
    let a = load(&graph, &common::registry(), &LoadOptions::default()).unwrap();
    assert_eq!(a.files.len(), 1);
    std::fs::write(d.join("table.csv"), "1,3\n").unwrap();
    let b = load(&graph, &common::registry(), &LoadOptions::default()).unwrap();
    assert_ne!(a.fingerprint, b.fingerprint, "the same fingerprint for another file");
    std::fs::remove_file(d.join("table.csv")).unwrap();
    let e = load(&graph, &common::registry(), &LoadOptions::default())
        .err()
        .unwrap()
        .to_string();
    assert_eq!(
        e,
        format!(
            "{}:1:66: component t: file: cannot read {}: no such file",
            graph.display(),
            d.join("table.csv").display()
        )
    );
}

/// A component that cannot save its state makes the state of its model unsavable,
/// with the reason; the run goes on and its summary says so.
#[test]
fn a_state_that_cannot_be_saved_is_refused_with_its_reason() {
    let mut g = GraphDef::new("unsaveable");
    g.set_base_rate_hz(10.0).set_stop(StopSpec {
        time_s: Some(0.5),
        when: vec![],
    });
    g.add("fmu", "test_unsaveable", "()");
    g.record(&["*"], None);
    let m = load_def(&g, &common::registry(), &LoadOptions::default()).unwrap();
    let sim = Simulation::new(load_def(&g, &common::registry(), &LoadOptions::default()).unwrap());
    assert_eq!(
        sim.save_state().unwrap_err().to_string(),
        "the state of fmu cannot be saved: its library offers no way to save it"
    );
    let d = common::scratch("unsaveable");
    let r = run_to_dir(m, Path::new("(built in Rust)"), &d, &mut |_| {}).unwrap();
    assert_eq!(r.summary.final_state_sha256, None);
    assert!(r.outcome.error.is_none());
}

/// A component added with typed parameters is the same as one added with their RON text.
#[test]
fn typed_parameters_build_the_same_component_as_their_text() {
    use shipland_components::generic::{FirstOrderLag, FirstOrderLagParams};
    let build = |typed: bool| {
        let mut g = GraphDef::new("typed");
        g.set_base_rate_hz(10.0).set_stop(StopSpec {
            time_s: Some(1.0),
            when: vec![],
        });
        g.add("src", "constant", "(value: 1.0, unit: \"m\")");
        if typed {
            g.add_typed::<FirstOrderLag>("lag", &FirstOrderLagParams { tau_s: 0.25, y0: 0.5 })
                .unwrap();
        } else {
            g.add("lag", "first_order_lag", "(tau_s: 0.25, y0: 0.5)");
        }
        g.connect("src.y -> lag.u");
        let mut sim = Simulation::new(load_def(&g, &common::registry(), &LoadOptions::default()).unwrap());
        sim.run(&mut NoObserver);
        (sim.model().blocks[1].params.clone(), sim.state_hash().unwrap())
    };
    let (typed, text) = (build(true), build(false));
    assert_eq!(typed.1, text.1, "typed {} vs text {}", typed.0, text.0);
}

//! FMI import: co-simulation FMUs of both standards as components.
//!
//! The FMUs are those of `tests/fmu/` (C, compiled by the test through
//! `tests/fmu/build.py`; their variables and behaviour are tabled in
//! `tests/fmu/README.md`), and one PythonFMU builds in the test when the venv has it.
//! Expected values follow from those tables and from the importer's documented
//! rule: an imported co-simulation FMU is not feedthrough, so what it outputs at step
//! n is what its doStep over step n − 1 made of the inputs set then (y(0) is what
//! the FMU gives after initialisation, from its start values).

mod common;

use shipland_fmi::FmuLoader;
use shipland_framework::Error;
use shipland_framework::exec::{NoObserver, Simulation, StopReason};
use shipland_framework::graph::build::{LoadOptions, Model, load};
use shipland_framework::registry::Registry;
use shipland_framework::value::{Value, ValueType};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The test FMUs' folder, or return from the test (with the note `test_fmus` printed).
macro_rules! fmus {
    () => {
        match common::test_fmus() {
            Some(d) => d,
            None => return,
        }
    };
}

fn registry() -> Registry {
    let mut r = common::registry();
    r.set_file_kind("fmu", Arc::new(FmuLoader));
    r
}

/// Writes graph `text` (with `FMUS` replaced by the FMUs' folder) as `name.ron` in a
/// scratch folder and gives its path.
fn graph_file(name: &str, fmus: &Path, text: &str) -> PathBuf {
    let dir = common::scratch(&format!("fmi-{name}"));
    let path = dir.join(format!("{name}.ron"));
    std::fs::write(&path, text.replace("FMUS", &fmus.display().to_string())).unwrap();
    path
}

#[expect(clippy::result_large_err, reason = "the framework's Error, as the tests compare it")]
fn load_graph(path: &Path) -> Result<Model, Error> {
    load(path, &registry(), &LoadOptions::default())
}

fn f64_of(sim: &Simulation, signal: &str) -> f64 {
    let i = sim
        .model()
        .signal(signal)
        .unwrap_or_else(|| panic!("no signal {signal}"));
    match sim.read(i) {
        Value::F64(x) => *x,
        other => panic!("{signal} is {other:?}"),
    }
}

fn value_of(sim: &Simulation, signal: &str) -> Value {
    let i = sim
        .model()
        .signal(signal)
        .unwrap_or_else(|| panic!("no signal {signal}"));
    sim.read(i).clone()
}

/// A graph of one source and FMUs; `stop` in seconds.
fn with_fmus(name: &str, stop: f64, components: &str, connections: &str) -> String {
    format!(
        "Graph(name: \"{name}\", base_rate_hz: 100, stop: (time_s: {stop}),\n components: [\n{components}\n ],\n connections: [{connections}])\n"
    )
}

#[test]
fn gain_fmus_of_both_standards_and_several_instances_give_k_times_the_last_input() {
    let fmus = fmus!();
    let text = with_fmus(
        "gains",
        1.0,
        r#"  (name: "src", kind: "sine", params: (amplitude: 2.0, frequency_hz: 1.0, unit: "m")),
  (name: "a", kind: "fmu", path: "FMUS/gain_fmi2.fmu", params: (k: 3.0)),
  (name: "b", kind: "fmu", path: "FMUS/gain_fmi2.fmu", params: (k: -5.5)),
  (name: "c", kind: "fmu", path: "FMUS/gain_fmi3.fmu"),
  (name: "d", kind: "fmu", path: "FMUS/gain_fmi3.fmu", params: (k: 0.25)),"#,
        r#""src.y -> a.u", "src.y -> b.u", "src.y -> c.u", "src.y -> d.u""#,
    );
    let model = load_graph(&graph_file("gains", &fmus, &text)).unwrap();
    // The ports are the FMU's variables by causality, with their units.
    let y = &model.signals[model.signal("a.y").unwrap()];
    assert_eq!((y.ty.clone(), y.unit.to_string()), (ValueType::F64, "m".to_string()));
    let mut sim = Simulation::new(model);
    let mut u_before: f64 = 0.0; // the FMU's start value of u
    for step in 0..=100 {
        sim.output().unwrap();
        for (port, k) in [("a.y", 3.0), ("b.y", -5.5), ("c.y", 2.0), ("d.y", 0.25)] {
            let got = f64_of(&sim, port);
            assert_eq!(got.to_bits(), (k * u_before).to_bits(), "{port} at step {step}");
        }
        u_before = f64_of(&sim, "src.y");
        if step > 0 {
            assert_ne!(u_before, 0.0, "the sine is not zero at step {step}");
        }
        if sim.update(&mut NoObserver).unwrap().is_some() {
            break;
        }
    }
}

#[test]
fn counter_fmus_integrate_count_take_every_input_type_and_give_vector_outputs() {
    let fmus = fmus!();
    let text = with_fmus(
        "counters",
        0.1,
        r#"  (name: "x", kind: "constant", params: (value: 2.0, unit: "m")),
  (name: "c2", kind: "fmu", path: "FMUS/counter_fmi2.fmu", params: (gain: 0.5, offset_m: 1.0, label: "two")),
  (name: "c3", kind: "fmu", path: "FMUS/counter_fmi3.fmu", params: (gain: 0.5, offset_m: 1.0, label: "three")),"#,
        r#""x.y -> c2.x", "x.y -> c3.x""#,
    );
    // Only x is wired: n_in and flag keep their start values (0, false), FMU inputs
    // being optional.
    let mut sim = Simulation::new(load_graph(&graph_file("counters", &fmus, &text)).unwrap());
    for step in 0..=10i64 {
        sim.output().unwrap();
        // After `step` doSteps of h = 0.01 s with x = 2 m: sum = 1 + step · 0.5 · 2 · 0.01.
        let mut sum: f64 = 1.0;
        for _ in 0..step {
            sum += 0.5 * 2.0 * 0.01;
        }
        for c in ["c2", "c3"] {
            assert_eq!(value_of(&sim, &format!("{c}.steps")), Value::I64(step), "{c} at {step}");
            assert_eq!(value_of(&sim, &format!("{c}.flag_count")), Value::I64(0));
            assert_eq!(value_of(&sim, &format!("{c}.n_total")), Value::I64(0));
            assert_eq!(
                f64_of(&sim, &format!("{c}.sum")).to_bits(),
                sum.to_bits(),
                "{c}.sum at {step}"
            );
        }
        // FMI 3.0's array is one port; FMI 2.0's indexed scalars are three.
        assert_eq!(
            value_of(&sim, "c3.v"),
            Value::Array(vec![sum, 2.0 * sum, 3.0 * sum]),
            "step {step}"
        );
        for (i, m) in [(1, 1.0), (2, 2.0), (3, 3.0)] {
            assert_eq!(f64_of(&sim, &format!("c2.v_{i}")).to_bits(), (m * sum).to_bits());
        }
        sim.update(&mut NoObserver).unwrap();
    }
}

#[test]
fn the_fmu_default_step_sets_the_rate_and_a_rate_given_wins() {
    let fmus = fmus!();
    // The test FMUs' DefaultExperiment stepSize is 0.01 s: 100 Hz on a 1 kHz base.
    let text = r#"Graph(name: "rates", base_rate_hz: 1000, stop: (time_s: 0.05),
 components: [
  (name: "x", kind: "constant", params: (value: 1.0, unit: "m")),
  (name: "own", kind: "fmu", path: "FMUS/counter_fmi2.fmu"),
  (name: "given", kind: "fmu", path: "FMUS/counter_fmi3.fmu", rate_hz: 500),
 ],
 connections: ["x.y -> own.x", "x.y -> given.x"])"#;
    let model = load_graph(&graph_file("rates", &fmus, text)).unwrap();
    let period = |name: &str| model.blocks[model.block(name).unwrap()].rate.decimation;
    assert_eq!((period("own"), period("given")), (10, 2));
    let mut sim = Simulation::new(model);
    while sim.step_once(&mut NoObserver).unwrap().is_none() {}
    sim.output().unwrap();
    // 50 base steps: 5 doSteps at 100 Hz, 25 at 500 Hz.
    assert_eq!(value_of(&sim, "own.steps"), Value::I64(5));
    assert_eq!(value_of(&sim, "given.steps"), Value::I64(25));
}

#[test]
fn fmu_log_lines_and_warnings_reach_the_run_log_with_time_and_component() {
    let fmus = fmus!();
    let text = with_fmus(
        "warns",
        0.05,
        r#"  (name: "x", kind: "constant", params: (value: 1.0, unit: "m")),
  (name: "c", kind: "fmu", path: "FMUS/counter_fmi2.fmu", params: (warn_at_step: 3)),"#,
        r#""x.y -> c.x""#,
    );
    let graph = graph_file("warns", &fmus, &text);
    let out_dir = graph.parent().unwrap().join("run");
    let out = common::shipland(&[
        "run",
        &graph.display().to_string(),
        "--out",
        &out_dir.display().to_string(),
    ]);
    assert!(out.status.success(), "{}", common::text(&out.stderr));
    let log = std::fs::read_to_string(out_dir.join("log.txt")).unwrap();
    assert_eq!(
        log,
        "t = 0 s  c  info: [logStatusOK] counter instantiated\n\
         t = 0.02 s  c  warning: [logStatusWarning] asked to warn at step 3\n"
    );
    // The terminal sums the log up and shows the warning.
    let stderr = common::text(&out.stderr);
    assert!(stderr.contains("asked to warn at step 3"), "{stderr}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["log"]["warnings"], 1, "{summary}");
}

/// Runs `graph` to its end and gives the error that stopped it.
fn run_error(graph: &Path) -> Error {
    let mut sim = Simulation::new(load_graph(graph).unwrap());
    let outcome = sim.run(&mut NoObserver);
    assert!(matches!(outcome.reason, StopReason::Error(_)), "{:?}", outcome.reason);
    outcome.error.expect("the error")
}

#[test]
fn error_discard_and_fatal_stop_the_run_naming_the_fmu_the_function_and_the_time() {
    let fmus = fmus!();
    for (fmu, param, function, said) in [
        (
            "counter_fmi2",
            "fail_at_step",
            "fmi2DoStep failed (error): [logStatusError] asked to fail at step 3",
            "error: [logStatusError] asked to fail at step 3",
        ),
        (
            "counter_fmi3",
            "fail_at_step",
            "fmi3DoStep failed (error): [logStatusError] asked to fail at step 3",
            "error: [logStatusError] asked to fail at step 3",
        ),
        (
            "counter_fmi2",
            "discard_at_step",
            "fmi2DoStep discarded the call: [logStatusDiscard] asked to discard at step 3",
            "warning: [logStatusDiscard] asked to discard at step 3",
        ),
        (
            "counter_fmi3",
            "discard_at_step",
            "fmi3DoStep discarded the call: [logStatusDiscard] asked to discard at step 3",
            "warning: [logStatusDiscard] asked to discard at step 3",
        ),
    ] {
        let text = with_fmus(
            "fails",
            0.1,
            &format!(
                "  (name: \"x\", kind: \"constant\", params: (value: 1.0, unit: \"m\")),\n  (name: \"c\", kind: \"fmu\", path: \"FMUS/{fmu}.fmu\", params: ({param}: 3)),"
            ),
            r#""x.y -> c.x""#,
        );
        let graph = graph_file("fails", &fmus, &text);
        let e = run_error(&graph);
        // Step 3 is the doStep from t = 0.02 s.
        assert_eq!(
            e.to_string(),
            format!("at t = 0.02 s: component c: FMU {fmu}.fmu: {function}"),
            "{fmu} {param}"
        );
        // The CLI closes the run as for any error, with the FMU's message in the log.
        let out_dir = graph.parent().unwrap().join("run");
        let out = common::shipland(&[
            "run",
            &graph.display().to_string(),
            "--out",
            &out_dir.display().to_string(),
        ]);
        let stdout = common::text(&out.stdout);
        assert!(stdout.contains("stopped at t = 0.02 s (error:"), "{stdout}");
        let log = std::fs::read_to_string(out_dir.join("log.txt")).unwrap();
        assert!(log.ends_with(&format!("t = 0.02 s  c  {said}\n")), "{log}");
        assert!(out_dir.join("summary.json").is_file());
    }
}

#[test]
fn fmu_state_is_saved_and_restored_and_a_checkpoint_of_an_fmu_that_cannot_is_refused() {
    let fmus = fmus!();
    let text = with_fmus(
        "state",
        10.0,
        r#"  (name: "src", kind: "sine", params: (amplitude: 2.0, frequency_hz: 3.0, unit: "m")),
  (name: "c2", kind: "fmu", path: "FMUS/counter_fmi2.fmu", params: (gain: 0.5)),
  (name: "c3", kind: "fmu", path: "FMUS/counter_fmi3.fmu"),
  (name: "g", kind: "fmu", path: "FMUS/gain_fmi3.fmu"),"#,
        r#""src.y -> c2.x", "src.y -> c3.x", "src.y -> g.u""#,
    );
    let mut sim = Simulation::new(load_graph(&graph_file("state", &fmus, &text)).unwrap());
    sim.advance(37, &mut NoObserver).unwrap();
    let saved = sim.save_state().unwrap();
    let hash = sim.state_hash().unwrap();
    let trace = |sim: &mut Simulation| -> Vec<u64> {
        let mut out = Vec::new();
        for _ in 0..25 {
            sim.output().unwrap();
            for s in ["c2.sum", "c3.sum", "g.y"] {
                out.push(f64_of(sim, s).to_bits());
            }
            sim.update(&mut NoObserver).unwrap();
        }
        out
    };
    let first = trace(&mut sim);
    assert_ne!(sim.state_hash().unwrap(), hash);
    sim.load_state(&saved).unwrap();
    assert_eq!(sim.state_hash().unwrap(), hash);
    assert_eq!(trace(&mut sim), first, "the FMUs go on from their restored state");

    // plain_gain says it cannot (canGetAndSetFMUstate false): the checkpoint is refused.
    for (fmu, flag, ser) in [
        ("plain_gain_fmi2", "canGetAndSetFMUstate", "canSerializeFMUstate"),
        ("plain_gain_fmi3", "canGetAndSetFMUState", "canSerializeFMUState"),
    ] {
        let text = with_fmus(
            "plain",
            1.0,
            &format!(
                "  (name: \"src\", kind: \"constant\", params: (value: 1.0, unit: \"m\")),\n  (name: \"p\", kind: \"fmu\", path: \"FMUS/{fmu}.fmu\"),"
            ),
            r#""src.y -> p.u""#,
        );
        let mut sim = Simulation::new(load_graph(&graph_file("plain", &fmus, &text)).unwrap());
        sim.advance(3, &mut NoObserver).unwrap();
        let e = sim.save_state().unwrap_err().to_string();
        assert_eq!(
            e,
            format!(
                "the state of p cannot be saved: FMU {fmu}.fmu: it cannot save or restore its state: its <CoSimulation> does not say {flag}=\"true\" and {ser}=\"true\""
            )
        );
    }
}

/// The error of building a graph with one FMU entry `(name: "f", kind: "fmu", path: …, REST)`.
fn build_error(fmus: &Path, file: &str, rest: &str, connections: &str) -> String {
    let text = with_fmus(
        "bad",
        1.0,
        &format!(
            "  (name: \"src\", kind: \"constant\", params: (value: 1.0, unit: \"m\")),\n  (name: \"f\", kind: \"fmu\"{rest}, path: \"{file}\"),"
        ),
        connections,
    );
    let graph = graph_file("bad", fmus, &text);
    let e = load_graph(&graph).err().expect("an error").to_string();
    e.replace(&graph.display().to_string(), "bad.ron")
        .replace(&fmus.display().to_string(), "FMUS")
}

#[test]
fn every_broken_archive_is_refused_with_what_is_wrong_and_what_to_do() {
    let fmus = fmus!();
    let at = "bad.ron:4:34: ";
    for (file, message) in [
        (
            "absolute_path",
            "its entry `/tmp/evil.txt` has an absolute path; refusing to unpack it",
        ),
        (
            "zip_slip",
            "its entry `../evil.txt` climbs out of the archive with `..`; refusing to unpack it",
        ),
        (
            "not_a_zip",
            "it is not a readable zip archive (invalid Zip archive: Could not find EOCD)",
        ),
        (
            "no_model_description",
            "it holds no modelDescription.xml at its top level; an FMU is a zip archive with modelDescription.xml, binaries/ and resources/",
        ),
        (
            "bad_xml",
            "modelDescription.xml:49: not well-formed XML: expected 'ModelVariables' tag, not 'ModelVariable' at 49:3",
        ),
        (
            "fmi1",
            "modelDescription.xml:3: fmiVersion=\"1.0\": shipland imports FMI 2.0 and FMI 3.0 co-simulation FMUs; export this one as FMI 2.0 or 3.0",
        ),
        (
            "model_exchange_only",
            "it is a model-exchange FMU only (no <CoSimulation> in its modelDescription.xml); shipland imports co-simulation FMUs: export it for co-simulation",
        ),
        (
            "model_exchange_only_fmi3",
            "it is a model-exchange FMU only (no <CoSimulation> in its modelDescription.xml); shipland imports co-simulation FMUs: export it for co-simulation",
        ),
        (
            "no_binary",
            "it holds no binary for this platform (binaries/linux64/gain.so); it has no binaries at all (a source-only FMU: build it for this platform first)",
        ),
        (
            "missing_symbol",
            "its binary binaries/linux64/gain.so lacks a function the standard requires: fmi2DoStep",
        ),
        (
            "missing_symbol_fmi3",
            "its binary binaries/x86_64-linux/gain.so lacks a function the standard requires: fmi3DoStep",
        ),
        ("nonexistent", "cannot read it: No such file or directory (os error 2)"),
    ] {
        let e = build_error(&fmus, &format!("FMUS/{file}.fmu"), "", "\"src.y -> f.u\"");
        assert_eq!(e, format!("{at}fmu FMUS/{file}.fmu: {message}"), "{file}");
    }
    // The token the modelDescription gives is not the binary's: the FMU says so.
    for (file, function, token, binary) in [
        (
            "guid_mismatch",
            "fmi2Instantiate",
            "guid",
            "{a6f9c1d2-5b3e-4c7a-9e21-0d4b8f3a6c02}",
        ),
        (
            "guid_mismatch_fmi3",
            "fmi3InstantiateCoSimulation",
            "instantiationToken",
            "{a6f9c1d2-5b3e-4c7a-9e21-0d4b8f3a6c03}",
        ),
    ] {
        let e = build_error(&fmus, &format!("FMUS/{file}.fmu"), "", "\"src.y -> f.u\"");
        assert_eq!(
            e,
            format!(
                "bad.ron:4:10: component f: FMU {file}.fmu: {function} failed: [logStatusError] {function}: {token} \"{{00000000-0000-4000-8000-000000000000}}\" does not match the binary's \"{binary}\""
            )
        );
    }
}

#[test]
fn names_units_and_values_the_fmu_does_not_have_are_refused_at_their_place() {
    let fmus = fmus!();
    let gain = "FMUS/gain_fmi2.fmu";
    assert_eq!(
        build_error(&fmus, gain, ", params: (kk: 3.0)", "\"src.y -> f.u\""),
        "bad.ron:4:37: component f: unknown parameter `kk`; did you mean `k`?"
    );
    assert_eq!(
        build_error(&fmus, gain, "", "\"src.y -> f.uu\""),
        "bad.ron:6:16: connection src.y -> f.uu: component f has no input `uu`; did you mean `u`?"
    );
    let counter = "FMUS/counter_fmi3.fmu";
    assert_eq!(
        build_error(&fmus, counter, ", params: (label: 3.0)", "\"src.y -> f.x\""),
        "bad.ron:4:44: component f: parameter `label`: expected string, found `3.0`"
    );
    assert_eq!(
        build_error(&fmus, counter, ", params: (gain: \"x\")", "\"src.y -> f.x\""),
        "bad.ron:4:43: component f: parameter `gain`: expected float, found `\"x\"`"
    );
    // A unit the FMU defines otherwise than its name says.
    for (file, line) in [("unit_mismatch", 19), ("unit_mismatch_fmi3", 18)] {
        assert_eq!(
            build_error(&fmus, &format!("FMUS/{file}.fmu"), "", "\"src.y -> f.u\""),
            format!(
                "bad.ron:4:10: component f: variable `u`: its unit `m` is defined at modelDescription.xml:{line} as 1000·m, but `m` is m; the FMU's numbers would be read in the wrong unit: fix its UnitDefinitions, or name the unit otherwise"
            )
        );
    }
    // A unit that does not match the connection: the framework's own refusal.
    let e = build_error(&fmus, counter, "", "\"src.y -> f.gain\"");
    assert!(e.contains("component f has no input `gain`"), "{e}");
    let text = with_fmus(
        "unit",
        1.0,
        r#"  (name: "src", kind: "constant", params: (value: 1.0, unit: "s")),
  (name: "f", kind: "fmu", path: "FMUS/gain_fmi3.fmu"),"#,
        r#""src.y -> f.u""#,
    );
    let e = load_graph(&graph_file("unit", &fmus, &text)).err().unwrap().to_string();
    assert!(
        e.ends_with(
            "unit.ron:6:16: connection src.y -> f.u: unit s does not match m; s is a time (s) and m is a length (m): they cannot be connected; fix the unit of one side"
        ),
        "{e}"
    );
}

#[test]
fn shipland_kinds_and_fmu_info_show_what_each_variable_became() {
    let fmus = fmus!();
    let fmu = fmus.join("counter_fmi3.fmu").display().to_string();
    let out = common::shipland(&["fmu", "info", &fmu]);
    let text = common::text(&out.stdout);
    assert!(out.status.success(), "{}", common::text(&out.stderr));
    for line in [
        "input x f64 [m]",
        "input n_in i64 [1]",
        "input flag bool [1]",
        "output v [f64; 3] [m]",
        "parameter gain f64",
        "parameter label string",
    ] {
        assert!(text.contains(line), "no `{line}` in:\n{text}");
    }
}

#[test]
fn an_fmu_pythonfmu_builds_in_the_test_is_imported() {
    let Some(python) = std::env::var_os("SHIPLAND_PYTHON") else {
        println!("note: SHIPLAND_PYTHON is not set; skipping the PythonFMU import");
        return;
    };
    let dir = common::scratch("fmi-pythonfmu");
    let pythonfmu = Path::new(&python).with_file_name("pythonfmu");
    let out = std::process::Command::new(&pythonfmu)
        .args(["build", "-f"])
        .arg(common::root().join("tests/fmu/pythonfmu_gain.py"))
        .arg("-d")
        .arg(&dir)
        .output()
        .unwrap_or_else(|e| panic!("run {}: {e}", pythonfmu.display()));
    assert!(out.status.success(), "pythonfmu build: {}", common::text(&out.stderr));
    let fmu = dir.join("pythonfmu_gain.fmu");
    assert!(fmu.is_file());
    // PythonFMU's binary needs libpython loaded with its symbols global: the `shipland`
    // process gets it preloaded, as a user running a PythonFMU does.
    let libpython = python_lib(Path::new(&python));
    let graph = dir.join("g.ron");
    std::fs::write(
        &graph,
        format!(
            r#"Graph(name: "py", base_rate_hz: 100, stop: (time_s: 0.1),
 components: [
  (name: "src", kind: "sine", params: (amplitude: 2.0, frequency_hz: 1.0)),
  (name: "g", kind: "fmu", path: "{}"),
 ],
 connections: ["src.y -> g.u"],
 record: [(signals: ["*"])])"#,
            fmu.display()
        ),
    )
    .unwrap();
    let run = dir.join("run");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_shipland"))
        .args(["run", &graph.display().to_string(), "--out", &run.display().to_string()])
        .env("LD_PRELOAD", &libpython)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}{}",
        common::text(&out.stdout),
        common::text(&out.stderr)
    );
    let csv = common::shipland(&["export-csv", &run.display().to_string()]);
    let csv = common::text(&csv.stdout);
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let (iy, iu) = (
        header.iter().position(|h| h.starts_with("g.y")).unwrap(),
        header.iter().position(|h| h.starts_with("src.y")).unwrap(),
    );
    assert_eq!(rows.len(), 11);
    for n in 1..rows.len() {
        // pythonfmu_gain.py: y = k·u with k = 2, from its doStep.
        assert_eq!(rows[n][iy], 2.0 * rows[n - 1][iu], "row {n}");
    }
}

/// The shared libpython of `python`, for LD_PRELOAD.
fn python_lib(python: &Path) -> String {
    let out = std::process::Command::new(python)
        .args([
            "-c",
            "import sysconfig, os; print(os.path.join(sysconfig.get_config_var('LIBDIR'), sysconfig.get_config_var('LDLIBRARY')))",
        ])
        .output()
        .unwrap();
    common::text(&out.stdout).trim().to_string()
}

#[test]
fn a_string_output_is_refused_with_what_to_do() {
    let fmus = fmus!();
    // The gain with a String output added to its modelDescription.xml (Python's zipfile).
    let dir = common::scratch("fmi-string-output");
    let fmu = dir.join("str.fmu");
    let script = r#"
import sys, zipfile
src, dst = sys.argv[1], sys.argv[2]
with zipfile.ZipFile(src) as a, zipfile.ZipFile(dst, "w") as b:
    for e in a.infolist():
        data = a.read(e.filename)
        if e.filename == "modelDescription.xml":
            data = data.decode().replace('<ScalarVariable name="k"',
                '<ScalarVariable name="label" valueReference="9" causality="output" variability="discrete"><String/></ScalarVariable>\n    <ScalarVariable name="k"', 1).encode()
        b.writestr(e, data)
"#;
    let out = std::process::Command::new("python3")
        .args(["-c", script])
        .arg(fmus.join("gain_fmi2.fmu"))
        .arg(&fmu)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", common::text(&out.stderr));
    let e = build_error(&dir, "FMUS/str.fmu", "", "\"src.y -> f.u\"");
    assert_eq!(
        e,
        "bad.ron:4:10: component f: output `label` is of type String, which cannot be a port (shipland ports carry numbers and booleans): export the FMU without it, or as a parameter"
    );
}

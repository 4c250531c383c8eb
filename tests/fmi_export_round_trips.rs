//! FMU export: `shipland fmu export`, the archives it writes, and the FMUs run by
//! shipland's importer and by FMPy.
//!
//! The central check: the UAV subgraph exported (FMI 2.0 and 3.0) and imported back
//! into the autoland in place of the native subgraph gives the native run's record
//! bit for bit, in calm air and in sea state 3 (turbulence and sensor noise drawn
//! inside the FMU from the same streams), and for the Aerosonde, whose plugin
//! library the FMU carries. FMPy checks are skipped (with a note) when
//! `SHIPLAND_PYTHON` is not set; the README's test command sets it.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn export(graph: &str, part: Option<&str>, fmi: &str, out: &Path) -> std::process::Output {
    common::plugin_dir(); // builds the FMU runtime beside the shipland binary
    let out = out.display().to_string();
    let mut args = vec!["fmu", "export", graph, "-o", &out, "--fmi", fmi, "--force"];
    if let Some(p) = part {
        args.extend(["--part", p]);
    }
    common::shipland(&args)
}

fn exported(graph: &str, part: Option<&str>, fmi: &str, out: &Path) -> PathBuf {
    let o = export(graph, part, fmi, out);
    assert!(o.status.success(), "export failed: {}", common::text(&o.stderr));
    out.to_path_buf()
}

/// `graph`'s text with its files named absolutely, one record group of the signals
/// both runs have, and (when given) the UAV replaced by the FMU at `fmu`.
fn variant(graph: &str, fmu: Option<&Path>) -> String {
    let mut s = std::fs::read_to_string(common::root().join(graph)).unwrap();
    let models = common::root().join("models");
    s = s.replace("params_file: \"", &format!("params_file: \"{}/", models.display()));
    s = s.replace("graph: \"", &format!("graph: \"{}/", models.display()));
    let r = s.find("    record: [").expect("a record section");
    let e = r + s[r..].find("\n    ],").expect("its end") + "\n    ],".len();
    s.replace_range(
        r..e,
        "    record: [\n        (signals: [\"net.*\", \"guidance.*\", \"glideslope.*\", \"ship.net_center\"], rate_hz: 20),\n        (signals: [\"wind.wind\"], rate_hz: 100),\n    ],",
    );
    if let Some(fmu) = fmu {
        let a = s.find("        (name: \"uav\", graph:").expect("the uav entry");
        let b = a + s[a..].find("}),").expect("its end") + "}),".len();
        s.replace_range(
            a..b,
            &format!("        (name: \"uav\", kind: \"fmu\", path: \"{}\"),", fmu.display()),
        );
    }
    s
}

fn run(dir: &Path, name: &str, text: &str) -> PathBuf {
    let graph = dir.join(format!("{name}.ron"));
    std::fs::write(&graph, text).unwrap();
    let out = dir.join(name);
    let o = common::shipland(&["run", &graph.display().to_string(), "--out", &out.display().to_string()]);
    assert!(
        o.status.success(),
        "{name}: {}{}",
        common::text(&o.stdout),
        common::text(&o.stderr)
    );
    out
}

#[test]
fn the_uav_exported_and_imported_back_flies_the_autoland_bit_for_bit() {
    let dir = common::scratch("fmi-export-autoland");
    for (g, (graph, fmis)) in [
        ("models/autoland_calm.ron", &["2", "3"][..]),
        ("models/autoland_sea_state_3.ron", &["3"][..]),
        // The Aerosonde: its plugin library travels inside the FMU.
        ("models/autoland_calm_aerosonde.ron", &["3"][..]),
    ]
    .into_iter()
    .enumerate()
    {
        let native = run(&dir, &format!("native{g}"), &variant(graph, None));
        for fmi in fmis {
            let fmu = exported(graph, Some("uav"), fmi, &dir.join(format!("uav{g}_{fmi}.fmu")));
            let through = run(&dir, &format!("fmu{g}_{fmi}"), &variant(graph, Some(&fmu)));
            // The samples (the headers describe two different models).
            let cmp = common::shipland(&[
                "compare",
                &native.display().to_string(),
                &through.display().to_string(),
                "--signals",
                "*",
            ]);
            let said = common::text(&cmp.stdout);
            assert!(cmp.status.success(), "{graph} through FMI {fmi}: {said}");
            assert!(said.starts_with("identical ("), "{said}");
            // The run reached the net (the comparison is of a whole approach).
            let summary = std::fs::read_to_string(through.join("summary.json")).unwrap();
            assert!(summary.contains("\"reason\": \"net.impact became true\""), "{summary}");
        }
    }
}

#[test]
fn exported_archives_are_the_same_bytes_each_time_and_hold_what_the_part_needs() {
    let dir = common::scratch("fmi-export-archive");
    let a = exported("models/autoland_calm.ron", Some("uav"), "3", &dir.join("a.fmu"));
    let b = exported("models/autoland_calm.ron", Some("uav"), "3", &dir.join("b.fmu"));
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    // Another FMI version, another part: another token.
    let c = exported("models/autoland_calm.ron", Some("uav"), "2", &dir.join("c.fmu"));
    let info = |f: &Path| common::text(&common::shipland(&["fmu", "info", &f.display().to_string()]).stdout);
    let (ia, ic) = (info(&a), info(&c));
    assert!(ia.contains("FMI 3.0 co-simulation FMU `uav`"), "{ia}");
    assert!(ic.contains("FMI 2.0 co-simulation FMU `uav`"), "{ic}");
    for i in [&ia, &ic] {
        // The ports as in the subgraph, Vec3 again on import; parameters with units.
        for line in [
            "input wind Vec3 [m/s]",
            "input cmd_seq i64 [1]",
            "input cut bool [1]",
            "output position Vec3 [m]",
            "output gps_valid bool [1]",
            "parameter airframe_mass_kg f64 [kg] = 10.0 (fixed)",
            "state: get and set yes, serialise yes",
            "default step: 0.01 s",
        ] {
            assert!(i.contains(line), "no `{line}` in\n{i}");
        }
    }
    let token = |i: &str| i.lines().find(|l| l.starts_with("token: ")).unwrap().to_string();
    assert_ne!(token(&ia), token(&ic));
    // A component alone, and a whole graph (its recorded signals as outputs).
    let lag = exported(
        "models/examples/signal_chain.ron",
        Some("smooth"),
        "3",
        &dir.join("lag.fmu"),
    );
    let i = info(&lag);
    assert!(i.contains("input u f64") && i.contains("output y f64"), "{i}");
    let whole = exported("models/examples/signal_chain.ron", None, "2", &dir.join("chain.fmu"));
    let i = info(&whole);
    assert!(
        i.contains("output smooth.y f64") || i.contains("output smooth_y f64"),
        "{i}"
    );
}

#[test]
fn a_part_that_is_not_there_or_a_runtime_that_is_missing_is_refused_clearly() {
    let dir = common::scratch("fmi-export-bad");
    // A port of a type FMI cannot carry.
    let o = export("models/autoland_calm.ron", Some("gcs_link"), "3", &dir.join("x.fmu"));
    assert_eq!(
        common::text(&o.stderr),
        "error: port `rx` carries bytes (≤ 4096), which an exported FMU cannot carry yet (numbers, booleans, Vec3, arrays and messages of them can); leave it out of the part\n"
    );
    // The path follower: its message input as fields, its parameter `cut` (a port's
    // name too) after the component.
    let g = exported(
        "models/autoland_calm.ron",
        Some("guidance"),
        "3",
        &dir.join("guidance.fmu"),
    );
    let info = common::text(&common::shipland(&["fmu", "info", &g.display().to_string()]).stdout);
    for line in [
        "input reference_valid bool [1]",
        "output cut bool [1]",
        "parameter guidance_cut ",
    ] {
        assert!(info.contains(line), "no `{line}` in\n{info}");
    }
    let o = export("models/autoland_calm.ron", Some("uva"), "3", &dir.join("x.fmu"));
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        common::text(&o.stderr),
        "error: --part uva: the graph has no component or subgraph `uva`; did you mean `uav`?\n"
    );
    std::fs::write(dir.join("x.fmu"), "mine").unwrap();
    let out = dir.join("x.fmu").display().to_string();
    let o = common::shipland(&["fmu", "export", "models/autoland_calm.ron", "--part", "uav", "-o", &out]);
    assert_eq!(
        common::text(&o.stderr),
        format!("error: {out} exists; give --force to replace it\n")
    );
    assert_eq!(std::fs::read_to_string(dir.join("x.fmu")).unwrap(), "mine");
    let o = Command::new(env!("CARGO_BIN_EXE_shipland"))
        .args([
            "fmu",
            "export",
            "models/autoland_calm.ron",
            "--part",
            "uav",
            "-o",
            &out,
            "--force",
        ])
        .env("SHIPLAND_FMU_RUNTIME", "/nonexistent/libshipland_fmu.so")
        .current_dir(common::root())
        .output()
        .unwrap();
    let e = common::text(&o.stderr);
    assert!(
        e.starts_with("error: the FMU runtime library /nonexistent/libshipland_fmu.so cannot be read"),
        "{e}"
    );
    assert!(e.contains("cargo build --release -p shipland-fmu-runtime"), "{e}");
}

#[test]
fn a_communication_step_that_is_not_whole_base_steps_is_an_error_of_the_fmu_naming_why() {
    let dir = common::scratch("fmi-export-step");
    let fmu = exported(
        "models/examples/signal_chain.ron",
        Some("smooth"),
        "3",
        &dir.join("lag.fmu"),
    );
    // The lag runs at its graph's base step, 100 Hz, inside; imported at 400 Hz, h = 0.0025 s.
    let graph = dir.join("g.ron");
    std::fs::write(
        &graph,
        format!(
            "Graph(name: \"g\", base_rate_hz: 400, stop: (time_s: 0.1),\n components: [\n  (name: \"src\", kind: \"constant\", params: (value: 1.0, unit: \"m\")),\n  (name: \"f\", kind: \"fmu\", path: \"{}\", rate_hz: 400),\n ],\n connections: [\"src.y -> f.u\"])\n",
            fmu.display()
        ),
    )
    .unwrap();
    let out = dir.join("run");
    let o = common::shipland(&["run", &graph.display().to_string(), "--out", &out.display().to_string()]);
    let said = common::text(&o.stdout);
    assert!(
        said.contains("fmi3DoStep failed (error)") && said.contains("is not a whole number of the FMU's base step"),
        "{said}"
    );
}

#[test]
fn fmpy_validates_exported_fmus_and_flies_the_exported_uav_as_the_native_model() {
    // Validated: the UAV subgraph, a whole graph, a component, and one with message
    // ports (the formation's planner), each in both standards.
    let Some(python) = std::env::var_os("SHIPLAND_PYTHON") else {
        println!("note: SHIPLAND_PYTHON is not set; skipping the FMPy checks of exported FMUs");
        return;
    };
    let dir = common::scratch("fmi-export-fmpy");
    let mut fmus = Vec::new();
    for fmi in ["2", "3"] {
        fmus.push(exported(
            "models/autoland_calm.ron",
            Some("uav"),
            fmi,
            &dir.join(format!("uav{fmi}.fmu")),
        ));
        fmus.push(exported(
            "models/examples/signal_chain.ron",
            None,
            fmi,
            &dir.join(format!("chain{fmi}.fmu")),
        ));
        fmus.push(exported(
            "models/autoland_calm.ron",
            Some("wind"),
            fmi,
            &dir.join(format!("wind{fmi}.fmu")),
        ));
        // Message ports: one variable per field.
        fmus.push(exported(
            "models/formation_3uav.ron",
            Some("planner"),
            fmi,
            &dir.join(format!("planner{fmi}.fmu")),
        ));
    }
    // The native UAV model alone, driven with its inputs at their start values and a
    // heavier airframe, 10 s: positions at every step.
    let native = native_uav_positions(1000, 11.0);
    let script = r#"
import json, sys
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu
out = {"problems": {}, "positions": {}}
for f in sys.argv[1:]:
    out["problems"][f] = validate_fmu(f)
for f in [a for a in sys.argv[1:] if "uav" in a]:
    names = ["position"] if f.endswith("3.fmu") else ["position[1]", "position[2]", "position[3]"]
    r = simulate_fmu(f, stop_time=10.0, step_size=0.01, output_interval=0.01, output=names,
                     start_values={"airframe.mass_kg": 11.0})
    rows = []
    for row in r:
        if f.endswith("3.fmu"):
            rows.append([float(x) for x in row["position"]])
        else:
            rows.append([float(row[n]) for n in names])
    out["positions"][f] = [[x.hex() for x in p] for p in rows]
print(json.dumps(out))
"#;
    let o = Command::new(&python)
        .arg("-c")
        .arg(script)
        .args(&fmus)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", common::text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for f in &fmus {
        let p = &v["problems"][f.display().to_string()];
        assert_eq!(p, &serde_json::json!([]), "fmpy validate {}: {p}", f.display());
    }
    for fmi in ["2", "3"] {
        let f = dir.join(format!("uav{fmi}.fmu")).display().to_string();
        let rows = v["positions"][&f].as_array().unwrap();
        assert_eq!(rows.len(), native.len(), "{f}");
        for (n, (row, want)) in rows.iter().zip(&native).enumerate() {
            let got: Vec<f64> = row
                .as_array()
                .unwrap()
                .iter()
                .map(|x| hexf(x.as_str().unwrap()))
                .collect();
            assert_eq!(
                got.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                want.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                "FMI {fmi}, sample {n} (t = {} s)",
                n as f64 / 100.0
            );
        }
    }
}

/// Python's `float.hex()` back to `f64`.
fn hexf(s: &str) -> f64 {
    let (neg, s) = match s.strip_prefix('-') {
        Some(r) => (true, r),
        None => (false, s),
    };
    let s = s.strip_prefix("0x").unwrap();
    let (mant, exp) = s.split_once('p').unwrap();
    let (int, frac) = mant.split_once('.').unwrap_or((mant, ""));
    let mut m = u64::from_str_radix(int, 16).unwrap() as f64;
    let mut scale = 1.0 / 16.0;
    for c in frac.chars() {
        m += c.to_digit(16).unwrap() as f64 * scale;
        scale /= 16.0;
    }
    let x = m * 2f64.powi(exp.parse().unwrap());
    if neg { -x } else { x }
}

/// The UAV subgraph as its export loads it (prefix `uav`, the calm graph's seed, base
/// step and overrides, mass set), inputs left at their start values, for `steps`
/// steps: its position after initialisation and after each step.
fn native_uav_positions(steps: usize, mass_kg: f64) -> Vec<[f64; 3]> {
    use shipland_framework::exec::{NoObserver, Simulation};
    use shipland_framework::graph::build::{LoadOptions, StopChoice, load};
    let reg = common::registry();
    let whole = load(
        &common::root().join("models/autoland_calm.ron"),
        &reg,
        &LoadOptions {
            stop: StopChoice::None,
            ..LoadOptions::default()
        },
    )
    .unwrap();
    let mut sets: Vec<String> = whole
        .blocks
        .iter()
        .filter(|b| b.path.starts_with("uav/"))
        .flat_map(|b| b.inherited.iter().map(move |(k, v)| format!("{}.{k}={v}", b.path)))
        .collect();
    sets.push(format!("uav/airframe.mass_kg={mass_kg:?}"));
    let model = load(
        &common::root().join("models/uav/silver_fox_uav.ron"),
        &reg,
        &LoadOptions {
            seed: Some(whole.seed),
            base_step_ns: Some(whole.base_ns),
            stop: StopChoice::None,
            prefix: Some("uav".into()),
            sets,
            ..LoadOptions::default()
        },
    )
    .unwrap();
    let out = model.outputs.iter().find(|o| o.name == "position").unwrap().signal;
    let mut sim = Simulation::new(model);
    let mut v = Vec::new();
    for n in 0..=steps {
        sim.output().unwrap();
        match sim.read(out) {
            shipland_framework::value::Value::Vec3(p) => v.push(*p),
            other => panic!("{other:?}"),
        }
        if n < steps {
            sim.update(&mut NoObserver).unwrap();
        }
    }
    v
}

#[test]
fn several_instances_of_an_exported_fmu_run_apart_and_their_state_is_saved_and_restored() {
    use shipland_framework::exec::{NoObserver, Simulation};
    use shipland_framework::graph::build::{LoadOptions, load};
    use shipland_framework::value::Value;
    let dir = common::scratch("fmi-export-instances");
    let fmu = exported(
        "models/examples/signal_chain.ron",
        Some("smooth"),
        "3",
        &dir.join("lag.fmu"),
    );
    let fmu2 = exported(
        "models/examples/signal_chain.ron",
        Some("smooth"),
        "2",
        &dir.join("lag2.fmu"),
    );
    let graph = dir.join("g.ron");
    std::fs::write(
        &graph,
        format!(
            "Graph(name: \"g\", base_rate_hz: 100, stop: (time_s: 5.0),\n components: [\n  (name: \"src\", kind: \"constant\", params: (value: 1.0, unit: \"m\")),\n  (name: \"fast\", kind: \"fmu\", path: \"{0}\", params: (tau_s: 0.1)),\n  (name: \"slow\", kind: \"fmu\", path: \"{0}\", params: (tau_s: 2.0)),\n  (name: \"two\", kind: \"fmu\", path: \"{1}\", params: (tau_s: 2.0)),\n  (name: \"native\", kind: \"first_order_lag\", rate_hz: 10, params: (tau_s: 2.0)),\n ],\n connections: [\"src.y -> fast.u\", \"src.y -> slow.u\", \"src.y -> two.u\", \"src.y -> native.u\"])\n",
            fmu.display(),
            fmu2.display()
        ),
    )
    .unwrap();
    let mut reg = common::registry();
    reg.set_file_kind("fmu", std::sync::Arc::new(shipland_fmi::FmuLoader));
    let mut sim = Simulation::new(load(&graph, &reg, &LoadOptions::default()).unwrap());
    let get = |sim: &Simulation, s: &str| match sim.read(sim.model().signal(s).unwrap()) {
        Value::F64(x) => *x,
        other => panic!("{other:?}"),
    };
    for n in 0..200 {
        sim.output().unwrap();
        let (fast, slow, two) = (get(&sim, "fast.y"), get(&sim, "slow.y"), get(&sim, "two.y"));
        // The exported lag (at its own 10 Hz inside) steps as the native one at 10 Hz:
        // its output is its state, so not even the import's step of delay shows.
        assert_eq!(slow.to_bits(), get(&sim, "native.y").to_bits(), "step {n}");
        assert_eq!(two.to_bits(), slow.to_bits(), "FMI 2.0 and 3.0 at step {n}");
        if n >= 10 {
            assert!(fast > slow, "step {n}: {fast} {slow}");
        }
        sim.update(&mut NoObserver).unwrap();
    }
    let saved = sim.save_state().unwrap();
    let trace = |sim: &mut Simulation| -> Vec<u64> {
        let mut v = Vec::new();
        for _ in 0..50 {
            sim.output().unwrap();
            v.extend(["fast.y", "slow.y", "two.y"].map(|s| get(sim, s).to_bits()));
            sim.update(&mut NoObserver).unwrap();
        }
        v
    };
    let first = trace(&mut sim);
    sim.load_state(&saved).unwrap();
    assert_eq!(trace(&mut sim), first);
}

/// The formation's planner, whose outputs `referenceK` are messages, exported: one
/// variable per field (`reference1.position`, `reference1.valid`, …), which the FMU
/// computes as the native block does. The graph runs the FMU beside the native
/// planner, fed by the same signals, and the record holds both: every field of
/// every reference, at every one of the planner's 20 Hz steps, is the same bits.
#[test]
fn a_part_with_message_ports_exports_each_field_and_computes_it_as_the_native_part() {
    let dir = common::scratch("fmi-export-messages");
    let graph = "models/formation_3uav.ron";
    for fmi in ["3", "2"] {
        let fmu = exported(graph, Some("planner"), fmi, &dir.join(format!("planner_{fmi}.fmu")));
        // As the importer sees it: a variable per field, with the field's type and unit.
        let info = common::text(&common::shipland(&["fmu", "info", &fmu.display().to_string()]).stdout);
        for line in [
            "output reference1_position Vec3 [m]",
            "output reference1_valid bool [1]",
            "output reference3_airspeed f64 [m/s]",
            "output plan_valid bool [1]",
            "input position1 Vec3 [m]",
        ] {
            assert!(info.contains(line), "FMI {fmi}: no `{line}` in\n{info}");
        }
        // The planner and its FMU side by side.
        let mut s = std::fs::read_to_string(common::root().join(graph)).unwrap();
        let models = common::root().join("models");
        for key in ["params_file: \"", "graph: \"", "problem_file: \""] {
            s = s.replace(key, &format!("{key}{}/", models.display()));
        }
        let feeds: Vec<String> = s
            .lines()
            .filter_map(|l| {
                let l = l.trim().trim_end_matches(',');
                let (from, to) = l.trim_matches('"').split_once(" -> ")?;
                to.strip_prefix("planner.").map(|p| format!("\"{from} -> twin.{p}\","))
            })
            .collect();
        assert!(feeds.len() > 20, "{feeds:?}");
        let at = s.find("    connections: [\n").unwrap() + "    connections: [\n".len();
        s.insert_str(at, &format!("        {}\n", feeds.join(" ")));
        let at = s.find("        (name: \"planner\"").unwrap();
        s.insert_str(
            at,
            &format!(
                "        (name: \"twin\", kind: \"fmu\", path: \"{}\"),\n",
                fmu.display()
            ),
        );
        let r = s.find("    record: [").unwrap();
        let e = r + s[r..].find("\n    ],").unwrap() + "\n    ],".len();
        s.replace_range(
            r..e,
            "    record: [(signals: [\"planner.*\", \"twin.*\"], rate_hz: 20)],",
        );
        let out = run(&dir, &format!("twin_{fmi}"), &s);
        let rec = shipland_framework::record::Record::open(&out.join("record")).unwrap();
        let mut compared = 0;
        for k in 1..=3 {
            let native = rec.series(&format!("planner.reference{k}")).unwrap();
            let names = ["position", "velocity", "time", "valid", "airspeed"];
            let twin: Vec<_> = names
                .iter()
                .map(|f| {
                    rec.series(&format!("twin.reference{k}_{f}"))
                        .unwrap_or_else(|| panic!("no twin.reference{k}_{f}"))
                })
                .collect();
            let mut valid = 0;
            for (n, (t, v)) in native.iter().enumerate() {
                let shipland_framework::value::Value::Message(fields) = v else {
                    panic!("not a message")
                };
                for (f, name) in names.iter().enumerate() {
                    let (tt, w) = &twin[f][n];
                    assert_eq!(tt, t);
                    let bits = |v: &shipland_framework::value::Value| match v {
                        shipland_framework::value::Value::F64(x) => vec![x.to_bits()],
                        shipland_framework::value::Value::Vec3(a) => a.iter().map(|x| x.to_bits()).collect(),
                        shipland_framework::value::Value::Array(a) => a.iter().map(|x| x.to_bits()).collect(),
                        shipland_framework::value::Value::Bool(b) => vec![u64::from(*b)],
                        other => panic!("{other:?}"),
                    };
                    assert_eq!(bits(&fields[f]), bits(w), "FMI {fmi}: reference{k}.{name} at {t:?}");
                    compared += 1;
                }
                valid += usize::from(matches!(fields[3], shipland_framework::value::Value::Bool(true)));
            }
            // The plan was flown: the reference was valid for minutes.
            assert!(valid > 1000, "reference{k} valid at {valid} samples");
        }
        assert!(compared > 10_000, "{compared}");
    }
}

/// A master's step loop sets the same inputs at every step: the exported FMU then
/// takes them by the plan of the last list. A changed value still reaches the model
/// at once, an unchanged one is not set again, and a NaN is refused with the
/// variable's name, exactly as on the first set (FMI 2.0 and 3.0).
#[test]
fn inputs_set_at_every_step_reach_the_model_and_a_nan_among_them_is_refused() {
    use shipland_fmi::fmu::{Fmu, Instance, Scalars};
    use shipland_fmi::md::VarType;
    let dir = common::scratch("fmi-export-step-sets");
    for fmi in ["2", "3"] {
        let path = exported(
            "models/examples/signal_chain.ron",
            Some("smooth"),
            fmi,
            &dir.join(format!("lag{fmi}.fmu")),
        );
        let bytes = std::fs::read(&path).unwrap();
        let fmu = std::sync::Arc::new(Fmu::load(&path, &bytes, String::new()).unwrap());
        let vr = |name: &str| {
            fmu.md
                .variables
                .iter()
                .find(|v| v.name == name)
                .unwrap_or_else(|| panic!("FMI {fmi}: no variable {name}"))
                .value_reference
        };
        let (u, y) = (vr("u"), vr("y"));
        let mut inst = Instance::new(fmu.clone(), "lag").unwrap();
        inst.enter_initialisation(0.0).unwrap();
        inst.set(VarType::Float64, &[u], &Scalars::F64(vec![1.0])).unwrap();
        inst.exit_initialisation().unwrap();
        let mut out = Scalars::F64(vec![0.0]);
        let mut read = |inst: &mut Instance| {
            inst.get(VarType::Float64, &[y], &mut out).unwrap();
            match &out {
                Scalars::F64(v) => v[0],
                _ => unreachable!(),
            }
        };
        let mut t = 0.0;
        let mut ys = Vec::new();
        for k in 0..20 {
            let value = if k < 10 { 1.0 } else { 3.0 };
            inst.set(VarType::Float64, &[u], &Scalars::F64(vec![value])).unwrap();
            inst.do_step(t, 0.1).unwrap();
            t += 0.1;
            ys.push(read(&mut inst));
        }
        // A lag of 0.5 s towards 1, then towards 3 from the step the input changed.
        assert!(ys[9] > 0.8 && ys[9] < 1.0, "FMI {fmi}: {ys:?}");
        assert!(ys[10] > ys[9] + 0.1 && ys[19] > 2.5, "FMI {fmi}: {ys:?}");
        let err = inst
            .set(VarType::Float64, &[u], &Scalars::F64(vec![f64::NAN]))
            .unwrap_err();
        assert!(err.contains("`u` set to NaN: only finite numbers"), "FMI {fmi}: {err}");
    }
}

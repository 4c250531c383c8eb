//! Plugins: kinds from shared libraries a graph names (`plugins: [...]`), used like
//! built-in ones. The test kit (plugins/testkit) crosses the boundary in every way a
//! kind can; the Silver Fox plugin (plugins/silver_fox) flies the autoland bit for bit
//! as the built-in kinds do. Broken libraries are small C files compiled here.

mod common;
use common::*;

use shipland_framework::exec::{NoObserver, Simulation};
use shipland_framework::graph::build::{LoadOptions, StopChoice, load};
use shipland_framework::registry::Registry;
use shipland_framework::value::Value;
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn registry_with_plugins() -> Registry {
    plugin_dir();
    let mut r = shipland_components::registry();
    r.set_plugin_loader(Arc::new(shipland_plugin::host::Loader::new()));
    r
}

/// A graph of the test kit's kinds, fed by built-in sources.
const KIT: &str = r#"Graph(
    name: "kit",
    base_rate_hz: 100,
    seed: 7,
    stop: (time_s: 1.0),
    plugins: ["shipland_plugin_testkit"],
    components: [
        (name: "src", kind: "sine", params: (amplitude: 2.0, frequency_hz: 1.0, unit: "m")),
        (name: "scale", kind: "kit_scale", params: (k: -3.0)),
        (name: "acc", kind: "kit_accumulate", rate_hz: 50, params: (noise_sigma_m: 0.5)),
        (name: "px", kind: "constant", params: (value: 1.0, unit: "m")),
        (name: "py", kind: "constant", params: (value: 2.0, unit: "m")),
        (name: "pz", kind: "constant", params: (value: 3.0, unit: "m")),
        (name: "pos", kind: "join_vec3"),
    ],
    connections: [
        "src.y -> scale.u",
        "scale.y -> acc.x",
        "px.y -> pos.x",
        "py.y -> pos.y",
        "pz.y -> pos.z",
        "pos.v -> acc.v",
    ],
)
"#;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn sim_of(path: &Path) -> Simulation {
    let model = load(path, &registry_with_plugins(), &LoadOptions::default()).unwrap();
    Simulation::new(model)
}

fn signal(sim: &Simulation, name: &str) -> Value {
    let i = sim.model().signals.iter().position(|s| s.name == name).unwrap();
    sim.read(i).clone()
}

#[test]
fn plugin_kinds_are_listed_with_their_origin() {
    let lib = plugin_lib("shipland_plugin_testkit");
    let out = shipland(&["kinds", "--plugin", lib.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let listing = text(&out.stdout);
    let canon = lib.canonicalize().unwrap();
    for kind in ["kit_accumulate", "kit_scale"] {
        let line = listing.lines().find(|l| l.starts_with(kind)).unwrap();
        assert!(line.ends_with(&format!("(plugin {})", canon.display())), "{line}");
    }
    assert!(
        listing
            .lines()
            .any(|l| l.starts_with("gain ") && l.ends_with("(built in)"))
    );
    // A plugin's kind is described like a built-in one: schema, ports, units.
    let out = shipland(&["kinds", "kit_accumulate", "--plugin", "shipland_plugin_testkit"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let d = text(&out.stdout);
    assert!(d.contains("noise_sigma_m"), "{d}");
    assert!(d.contains("[0, inf)"), "{d}");
    assert!(d.contains("echo"), "{d}");
}

#[test]
fn a_plugins_kinds_run_like_built_in_ones() {
    let dir = scratch("plugin_kinds_run");
    let g = write(&dir, "kit.ron", KIT);
    let mut sim = sim_of(&g);
    // An input's default that JSON cannot hold (+∞) crosses as it is.
    let acc = sim.model().blocks.iter().find(|b| b.path == "acc").unwrap();
    let x_max = &acc.decl.inputs[acc.decl.input_index("x_max").unwrap()];
    assert_eq!(x_max.default, Some(Value::F64(f64::INFINITY)));
    let mut seen_echo = 0;
    for step in 0..100u64 {
        sim.step_once(&mut NoObserver).unwrap();
        // y = k u within the step (feedthrough crosses).
        let (Value::F64(u), Value::F64(y)) = (signal(&sim, "src.y"), signal(&sim, "scale.y")) else {
            panic!()
        };
        assert_eq!(y, -3.0 * u, "step {step}");
        if let Value::Bytes(b) = signal(&sim, "acc.echo") {
            seen_echo += b.len();
        }
    }
    // 50 Hz: 50 updates in a second; the Vec3 summed componentwise; the message built.
    let count = signal(&sim, "acc.count");
    assert_eq!(count, Value::I64(49));
    assert_eq!(signal(&sim, "acc.v_sum"), Value::Vec3([49.0, 98.0, 147.0]));
    let Value::Message(status) = signal(&sim, "acc.status") else {
        panic!()
    };
    assert_eq!(status[0], Value::I64(49));
    assert_eq!(seen_echo, 0, "no packet came in, so echo is never written");
    sim.finish();
    let reports = sim.reports();
    let acc = &reports["acc"];
    assert_eq!(acc["kit.count"], 50);
    // Reported during the run, at the tenth update (base step 18, at 50 Hz), and
    // logged then, with the time and the component.
    assert_eq!(acc["kit.tenth_update_step"], 18);
    let log: Vec<String> = sim.log().iter().map(|l| l.to_string()).collect();
    assert_eq!(log, ["t = 0.18 s  acc  warning: tenth update, at step 18"]);
    // The rate the kind asks for applies when the graph gives none.
    let g2 = write(
        &dir,
        "rate.ron",
        &KIT.replace(
            "rate_hz: 50, params: (noise_sigma_m: 0.5)",
            "params: (default_rate_hz: Some(25.0))",
        ),
    );
    let m = load(&g2, &registry_with_plugins(), &LoadOptions::default()).unwrap();
    let acc = m.blocks.iter().find(|b| b.path == "acc").unwrap();
    assert_eq!(acc.rate.hz(), 25.0);
}

#[test]
fn state_and_random_streams_cross_the_boundary_exactly() {
    let dir = scratch("plugin_state");
    let g = write(&dir, "kit.ron", KIT);
    let mut a = sim_of(&g);
    a.advance(40, &mut NoObserver).unwrap();
    let saved = a.save_state().unwrap();
    a.advance(40, &mut NoObserver).unwrap();
    let end_a = signal(&a, "acc.sum");
    // Another model from the same graph, restored mid-run, ends on the same bits.
    let mut b = sim_of(&g);
    b.load_state(&saved).unwrap();
    b.advance(40, &mut NoObserver).unwrap();
    assert_eq!(format!("{:?}", signal(&b, "acc.sum")), format!("{end_a:?}"));
    assert_eq!(a.state_hash().unwrap(), b.state_hash().unwrap());
    // The noise is the kind's own seeded stream: another seed, another sum.
    let mut c = Simulation::new(
        load(
            &g,
            &registry_with_plugins(),
            &LoadOptions {
                seed: Some(8),
                ..LoadOptions::default()
            },
        )
        .unwrap(),
    );
    c.advance(80, &mut NoObserver).unwrap();
    assert_ne!(format!("{:?}", signal(&c, "acc.sum")), format!("{end_a:?}"));
}

#[test]
fn the_autoland_with_the_plugin_uav_is_bit_identical_to_the_native_one() {
    plugin_dir();
    let dir = scratch("plugin_autoland");
    let models = root().join("models");
    let graph = std::fs::read_to_string(models.join("autoland_calm.ron")).unwrap();
    let swapped = graph
        .replace(
            "\"uav/silver_fox_uav.ron\"",
            &format!("\"{}\"", models.join("uav/silver_fox_uav_plugin.ron").display()),
        )
        .replace("\"environment/", &format!("\"{}/environment/", models.display()));
    assert_ne!(swapped, graph);
    let g = write(&dir, "autoland_calm_plugin.ron", &swapped);
    let native = dir.join("native");
    let plugin = dir.join("plugin");
    for (graph, out) in [(models.join("autoland_calm.ron"), &native), (g, &plugin)] {
        let r = shipland(&["run", graph.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert!(r.status.success(), "{}", text(&r.stderr));
    }
    // Every sample of every signal, bit for bit (the headers differ: other kinds).
    let r = shipland(&[
        "compare",
        "--signals",
        "*",
        native.to_str().unwrap(),
        plugin.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}{}", text(&r.stdout), text(&r.stderr));
    let a: serde_json::Value = serde_json::from_slice(&std::fs::read(native.join("summary.json")).unwrap()).unwrap();
    let b: serde_json::Value = serde_json::from_slice(&std::fs::read(plugin.join("summary.json")).unwrap()).unwrap();
    assert!(a["results"]["net"]["impact.error_m"].is_number(), "{a}");
    assert_eq!(a["results"], b["results"]);
}

/// Compiles C source into a shared library in `dir`.
fn c_library(dir: &Path, name: &str, source: &str) -> PathBuf {
    let src = write(dir, &format!("{name}.c"), source);
    let lib = dir.join(format!("lib{name}.so"));
    let out = std::process::Command::new("cc")
        .args(["-shared", "-fPIC", "-o"])
        .arg(&lib)
        .arg(&src)
        .output()
        .expect("run cc");
    assert!(out.status.success(), "{}", text(&out.stderr));
    lib
}

/// Runs `shipland check` on a graph naming `plugin`, and gives its error output.
fn check_error(dir: &Path, plugin: &str, components: &str) -> String {
    let g = write(
        dir,
        "g.ron",
        &format!("Graph(\n    name: \"g\",\n    plugins: [\"{plugin}\"],\n    components: [{components}],\n)\n"),
    );
    let out = shipland(&["check", g.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stdout));
    text(&out.stderr)
}

#[test]
fn broken_or_missing_libraries_are_refused_before_any_parameter_is_read() {
    plugin_dir();
    let dir = scratch("plugin_broken");
    let here = |e: &str| e.replace(&format!("{}/", dir.display()), "");
    // A path that is not there.
    assert_eq!(
        here(&check_error(&dir, "./libnothing.so", "")),
        "error: g.ron:3:15: plugin `./libnothing.so`: no library at libnothing.so; build it (`cargo build --release` builds the workspace's plugins) or fix the path, which is relative to the graph file\n"
    );
    // A bare name found nowhere.
    let e = here(&check_error(&dir, "no_such_plugin", ""));
    assert!(
        e.starts_with("error: g.ron:3:15: plugin `no_such_plugin`: no libno_such_plugin.so in "),
        "{e}"
    );
    assert!(e.contains("add its folder to SHIPLAND_PLUGIN_PATH"), "{e}");
    // A library that is not a plugin.
    c_library(&dir, "plain", "int nothing(void) { return 0; }\n");
    assert_eq!(
        here(&check_error(&dir, "./libplain.so", "")),
        "error: g.ron:3:15: plugin libplain.so: it is not a shipland plugin: it has no `shipland_plugin_v1` symbol (a plugin crate exports its kinds with `shipland_plugin::export_plugin!`, and is built as a `cdylib`)\n"
    );
    // Another ABI version: refused from the table's head alone.
    c_library(
        &dir,
        "future",
        "#include <stdint.h>\n\
         struct head { uint64_t magic; uint32_t abi_version, table_size, call_args_size, kind_count; };\n\
         static const struct head t = { 0x31474c5050494853ULL, 3, sizeof(struct head), 0, 0 };\n\
         const void *shipland_plugin_v1(void) { return &t; }\n",
    );
    assert_eq!(
        here(&check_error(&dir, "./libfuture.so", "")),
        "error: g.ron:3:15: plugin libfuture.so: it is built for plugin ABI version 3, and this program speaks version 2; rebuild the plugin against this shipland\n"
    );
    // Not a library at all.
    write(&dir, "libgarbage.so", "not an ELF file");
    let e = here(&check_error(&dir, "./libgarbage.so", ""));
    assert!(
        e.starts_with("error: g.ron:3:15: plugin libgarbage.so: cannot load it: "),
        "{e}"
    );
}

#[test]
fn a_kind_name_taken_twice_is_refused_naming_both() {
    let lib = plugin_lib("shipland_plugin_testkit");
    let dir = scratch("plugin_clash");
    let copy = dir.join("libcopy.so");
    std::fs::copy(&lib, &copy).unwrap();
    let g = write(
        &dir,
        "g.ron",
        "Graph(\n    name: \"g\",\n    plugins: [\"shipland_plugin_testkit\", \"./libcopy.so\"],\n    components: [],\n)\n",
    );
    let out = shipland(&["check", g.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        text(&out.stderr).replace(&format!("{}/", dir.display()), ""),
        format!(
            "error: g.ron:3:42: plugin libcopy.so: its kind `kit_scale` is already defined (plugin {}); rename one of them\n",
            lib.canonicalize().unwrap().display()
        )
    );
    // The same library named twice (by name and by path) is loaded once: no clash.
    let g = write(
        &dir,
        "twice.ron",
        &format!(
            "Graph(\n    name: \"g\",\n    base_rate_hz: 100,\n    stop: (time_s: 1.0),\n    plugins: [\"shipland_plugin_testkit\", \"{}\"],\n    components: [],\n)\n",
            lib.display()
        ),
    );
    let out = shipland(&["check", g.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
}

#[test]
fn a_panic_or_failure_inside_a_plugin_stops_the_run_with_its_place() {
    plugin_dir();
    let dir = scratch("plugin_panic");
    let lib = plugin_lib("shipland_plugin_testkit").canonicalize().unwrap();
    let run = |name: &str, params: &str| {
        let g = write(
            &dir,
            &format!("{name}.ron"),
            &KIT.replace("params: (noise_sigma_m: 0.5)", &format!("params: ({params})")),
        );
        let out = shipland(&["run", g.to_str().unwrap(), "--out", dir.join(name).to_str().unwrap()]);
        (out.status.code(), text(&out.stderr), dir.join(name))
    };
    let (code, e, out) = run("update", "panic_in: Some(\"update\"), panic_at_step: 10");
    assert_eq!(code, Some(1));
    assert!(
        e.contains(&format!(
            "at t = 0.1 s: component acc: panicked in update() (plugin kind `kit_accumulate`, {}): kit_accumulate was asked to panic at step 10",
            lib.display()
        )),
        "{e}"
    );
    // The record up to the failure is kept, and readable.
    shipland_framework::record::Record::open(&out.join("record")).unwrap();
    let (code, e, _) = run("output", "panic_in: Some(\"output\"), panic_at_step: 4");
    assert_eq!(code, Some(1));
    assert!(
        e.contains("at t = 0.04 s: component acc: panicked in output() (plugin kind"),
        "{e}"
    );
    let (code, e, _) = run("fail", "fail_at_step: Some(6)");
    assert_eq!(code, Some(1));
    assert!(
        e.contains("at t = 0.06 s: component acc: kit_accumulate was asked to fail at step 6"),
        "{e}"
    );
    // While building: an error of the component, before the run.
    let (code, e, _) = run("build", "panic_in: Some(\"build\")");
    assert_eq!(code, Some(2));
    assert!(
        e.contains(
            "component acc: the plugin panicked while building it: kit_accumulate was asked to panic while building"
        ),
        "{e}"
    );
}

#[test]
fn a_plugin_kinds_parameters_are_checked_with_their_places() {
    plugin_dir();
    let dir = scratch("plugin_params");
    let check = |name: &str, params: &str| {
        let g = write(
            &dir,
            &format!("{name}.ron"),
            &KIT.replace("params: (noise_sigma_m: 0.5)", &format!("params: ({params})")),
        );
        let out = shipland(&["check", g.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2), "{}", text(&out.stdout));
        text(&out.stderr).replace(&format!("{}/", dir.display()), "")
    };
    assert_eq!(
        check("unknown", "noise_sigma: 0.5"),
        "error: unknown.ron:10:69: component acc: unknown parameter `noise_sigma`; did you mean `noise_sigma_m`?\n"
    );
    assert_eq!(
        check("range", "noise_sigma_m: -1.0"),
        "error: range.ron:10:84: component acc: noise_sigma_m must be ≥ 0 m (got -1); standard deviation of the noise added to the sum at each update\n"
    );
    assert_eq!(
        check("invalid", "panic_in: Some(\"sideways\")"),
        "error: invalid.ron:10:16: component acc: panic_in: no call `sideways`; the calls are output, update, build, finish\n"
    );
}

#[test]
fn the_librarys_bytes_are_part_of_the_models_fingerprint() {
    let lib = plugin_lib("shipland_plugin_testkit");
    let dir = scratch("plugin_fingerprint");
    std::fs::copy(&lib, dir.join("libkit.so")).unwrap();
    let g = write(
        &dir,
        "kit.ron",
        &KIT.replace("\"shipland_plugin_testkit\"", "\"./libkit.so\""),
    );
    let run = |out: &str| {
        let r = shipland(&["run", g.to_str().unwrap(), "--out", dir.join(out).to_str().unwrap()]);
        assert!(r.status.success(), "{}", text(&r.stderr));
    };
    run("a");
    run("b");
    // The plugin's log line is in the run's log.
    assert_eq!(
        std::fs::read_to_string(dir.join("a/log.txt")).unwrap(),
        "t = 0.18 s  acc  warning: tenth update, at step 18\n"
    );
    let same = shipland(&[
        "compare",
        dir.join("a").to_str().unwrap(),
        dir.join("b").to_str().unwrap(),
    ]);
    assert!(same.status.success(), "{}", text(&same.stdout));
    // Another build of the library (here: a byte appended, which the loader ignores).
    let mut bytes = std::fs::read(dir.join("libkit.so")).unwrap();
    bytes.push(0);
    std::fs::write(dir.join("libkit.so"), bytes).unwrap();
    run("c");
    let other = shipland(&[
        "compare",
        dir.join("a").to_str().unwrap(),
        dir.join("c").to_str().unwrap(),
    ]);
    assert_eq!(other.status.code(), Some(1));
    let says = text(&other.stdout);
    assert!(says.contains("the files the models read differ (libkit.so "), "{says}");
}

#[test]
fn a_program_without_a_plugin_loader_says_so() {
    let dir = scratch("plugin_no_loader");
    let g = write(&dir, "kit.ron", KIT);
    let e = load(
        &g,
        &shipland_components::registry(),
        &LoadOptions {
            stop: StopChoice::None,
            ..LoadOptions::default()
        },
    )
    .err()
    .unwrap()
    .to_string();
    assert_eq!(
        e.replace(&format!("{}/", dir.display()), ""),
        "kit.ron:6:15: plugin `shipland_plugin_testkit`: this program loads no plugins"
    );
}

#[test]
fn byte_packets_and_flags_cross_with_their_freshness() {
    let lib = plugin_lib("shipland_plugin_testkit");
    let loc = shipland_framework::graph::source::Loc::whole("test");
    let reg = registry_with_plugins().with_plugins(&[(lib, loc)]).unwrap();
    let mut h = shipland_framework::harness::Harness::new(&reg, "kit_accumulate", "()", 100.0).unwrap();
    h.set_input("x", Value::F64(0.0)).unwrap();
    for step in 0..8 {
        if step == 3 {
            h.set_input("packet", Value::Bytes(vec![0xde, 0xad, 0xbe, 0xef]))
                .unwrap();
        }
        h.set_input("flag", Value::Bool((2..5).contains(&step))).unwrap();
        h.output_only().unwrap();
        // Written by the output call after the update that saw the fresh packet, once.
        let sim = h.simulation();
        let s = sim
            .model()
            .signals
            .iter()
            .position(|s| s.name.ends_with(".echo"))
            .unwrap();
        assert_eq!(sim.is_fresh(s), step == 4, "step {step}");
        if step >= 4 {
            assert_eq!(*sim.read(s), Value::Bytes(vec![0xde, 0xad, 0xbe, 0xef]), "step {step}");
        }
        h.step().unwrap();
    }
    assert_eq!(h.finish()["kit.flags_seen"], 3);
}

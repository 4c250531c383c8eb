//! What a block costs across each boundary, against the same block built in, measured
//! in the same run:
//! - the point-mass aircraft (`point_mass_aircraft`) native, as a plugin (the Silver
//!   Fox plugin's `plugin_point_mass_aircraft`, the same code) and as an FMU (the
//!   native block exported with `shipland fmu export --part a`, FMI 3.0 and 2.0, run by
//!   shipland's importer), fed by the same constant commands, 100 Hz;
//! - a gain-sized block: `gain` native, the test kit plugin's `kit_scale`, and `gain`
//!   exported as an FMU, fed by a sine.
//!
//! Each variant is a whole graph (the sources are the same in all), so the ratio's
//! numerator and denominator carry the same fixed costs; the step cost of the block
//! itself is the difference to the `sources only` graph.
//!
//! Run: `cargo build --release` (the plugins and the FMU runtime), then
//! `cargo bench --bench boundaries`. It prints ns per step and the ratios to native
//! (targets: plugin ≤ 1.1, FMU ≤ 1.5 for the aircraft).

use criterion::{Criterion, criterion_group, criterion_main};
use shipland_framework::exec::{NoObserver, Simulation};
use shipland_framework::graph::build::{LoadOptions, StopChoice, load};
use shipland_framework::registry::Registry;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

const STEPS: u64 = 2000;

fn release_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("target/release")
}

fn registry() -> Registry {
    let mut r = shipland_components::registry();
    r.set_plugin_loader(Arc::new(shipland_plugin::host::Loader::with_search(
        vec![release_dir()],
    )));
    r.set_file_kind("fmu", Arc::new(shipland_fmi::FmuLoader));
    r
}

fn dir() -> PathBuf {
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench-boundaries");
    std::fs::create_dir_all(&d).expect("bench folder");
    d
}

const AIRCRAFT_SOURCES: &str = r#"
        (name: "nz", kind: "constant", params: (value: 1.0)),
        (name: "phi", kind: "constant", params: (value: 0.0, unit: "rad")),
        (name: "thrust", kind: "constant", params: (value: 7.657, unit: "N")),
        (name: "fuel", kind: "constant", params: (value: 0.0, unit: "kg/s")),"#;
const AIRCRAFT_WIRES: &str = r#""nz.y -> a.n_z", "phi.y -> a.phi", "thrust.y -> a.thrust", "fuel.y -> a.fuel_flow""#;
const GAIN_SOURCES: &str = r#"
        (name: "src", kind: "sine", params: (amplitude: 1.0, frequency_hz: 1.0, unit: "m")),"#;
const GAIN_WIRES: &str = r#""src.y -> a.u""#;

/// Writes a graph of `sources` and block `a` (its entry text), wired by `wires`.
fn graph(name: &str, plugins: &str, sources: &str, block: Option<&str>, wires: &str) -> PathBuf {
    let path = dir().join(format!("{name}.ron"));
    let text = format!(
        "Graph(name: \"{name}\", base_rate_hz: 100, plugins: [{plugins}],\n    components: [{sources}\n        {}\n    ],\n    connections: [{}],\n)\n",
        block.unwrap_or(""),
        if block.is_some() { wires } else { "" }
    );
    std::fs::write(&path, text).expect("write graph");
    path
}

fn export(graph: &Path, name: &str, fmi: shipland_fmi::md::FmiVersion) -> PathBuf {
    let out = dir().join(format!("{name}.fmu"));
    let bytes = shipland_fmi::export::export(
        graph,
        &registry(),
        &shipland_fmi::export::ExportOptions {
            part: Some("a".into()),
            fmi,
            runtime: release_dir().join(shipland_fmi::export::runtime_file_name()),
            model_identifier: None,
        },
    )
    .unwrap_or_else(|e| panic!("export {name} (run `cargo build --release` first): {e}"));
    std::fs::write(&out, bytes).expect("write fmu");
    out
}

fn sim(path: &Path) -> Simulation {
    let model = load(
        path,
        &registry(),
        &LoadOptions {
            stop: StopChoice::None,
            ..LoadOptions::default()
        },
    )
    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    Simulation::new(model)
}

/// Seconds per base step of each graph: the best of `rounds` runs of STEPS steps on a
/// fresh model, the graphs taking turns within each round so that a slow spell of
/// the machine falls on all of them alike.
fn per_step(paths: &[&Path], rounds: usize) -> Vec<f64> {
    let mut best = vec![f64::INFINITY; paths.len()];
    for _ in 0..rounds {
        for (b, path) in best.iter_mut().zip(paths) {
            let mut s = sim(path);
            let t = Instant::now();
            s.advance(STEPS, &mut NoObserver).expect("steps");
            *b = b.min(t.elapsed().as_secs_f64());
            black_box(s.step_index());
        }
    }
    best.iter().map(|b| b / STEPS as f64).collect()
}

struct Variants {
    family: &'static str,
    graphs: Vec<(&'static str, PathBuf)>,
}

/// One block's variants: its sources alone, then native, plugin, FMU 3.0 and 2.0
/// (the native graph exported), each graph the sources and that block.
fn family(
    family: &'static str,
    tag: &str,
    sources: &str,
    wires: &str,
    native: &str,
    (plugin_lib, plugin_block): (&str, &str),
) -> Variants {
    use shipland_fmi::md::FmiVersion::{V2, V3};
    let name = |v: &str| format!("{tag}_{v}");
    let native = graph(&name("native"), "", sources, Some(native), wires);
    let fmu = |fmi, v: &str| {
        let f = export(&native, &name(v), fmi);
        let entry = format!("(name: \"a\", kind: \"fmu\", path: {:?}),", f.display().to_string());
        graph(&name(&format!("{v}_graph")), "", sources, Some(&entry), wires)
    };
    let (fmu3, fmu2) = (fmu(V3, "fmu3"), fmu(V2, "fmu2"));
    Variants {
        family,
        graphs: vec![
            ("sources only", graph(&name("sources"), "", sources, None, "")),
            ("native", native),
            (
                "plugin",
                graph(
                    &name("plugin"),
                    &format!("{plugin_lib:?}"),
                    sources,
                    Some(plugin_block),
                    wires,
                ),
            ),
            ("FMU 3.0", fmu3),
            ("FMU 2.0", fmu2),
        ],
    }
}

fn variants() -> Vec<Variants> {
    vec![
        family(
            "point-mass aircraft",
            "aircraft",
            AIRCRAFT_SOURCES,
            AIRCRAFT_WIRES,
            r#"(name: "a", kind: "point_mass_aircraft"),"#,
            (
                "shipland_silver_fox",
                r#"(name: "a", kind: "plugin_point_mass_aircraft"),"#,
            ),
        ),
        family(
            "gain",
            "gain",
            GAIN_SOURCES,
            GAIN_WIRES,
            r#"(name: "a", kind: "gain", params: (k: 2.0)),"#,
            (
                "shipland_plugin_testkit",
                r#"(name: "a", kind: "kit_scale", params: (k: 2.0)),"#,
            ),
        ),
    ]
}

fn bench(c: &mut Criterion) {
    let all = variants();
    for v in &all {
        let mut g = c.benchmark_group(format!("boundaries_{}", v.family.replace(' ', "_")));
        g.sample_size(20);
        for (name, path) in &v.graphs {
            g.bench_function(name.replace(' ', "_"), |b| {
                b.iter_batched(
                    || sim(path),
                    |mut s| {
                        s.advance(STEPS, &mut NoObserver).expect("steps");
                        s
                    },
                    criterion::BatchSize::LargeInput,
                )
            });
        }
        g.finish();
    }
    for v in &all {
        let paths: Vec<&Path> = v.graphs.iter().map(|(_, p)| p.as_path()).collect();
        let t: Vec<(&str, f64)> = v.graphs.iter().map(|(n, _)| *n).zip(per_step(&paths, 40)).collect();
        let base = t[0].1;
        let native = t[1].1 - base;
        let line: Vec<String> = t[1..]
            .iter()
            .map(|(n, x)| {
                format!(
                    "{n} {:.0} ns/step (block {:.0} ns, {:.2}× native)",
                    x * 1e9,
                    (x - base) * 1e9,
                    (x - base) / native
                )
            })
            .collect();
        println!(
            "boundaries, {}: sources alone {:.0} ns/step; {}; whole-graph ratios plugin {:.3}, FMU 3.0 {:.3}",
            v.family,
            base * 1e9,
            line.join("; "),
            t[2].1 / t[1].1,
            t[3].1 / t[1].1
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! A campaign's cost per run besides the simulation: building each run's model.
//! Before model reuse every run read, parsed, flattened and built its graph from the
//! files (`load` with the run's drawn values as `--set`); now the campaign reads and
//! flattens once and each run only applies its draws and builds from memory
//! (`Prepared::model`). Both are measured in the same run, on a small graph and on
//! the sea-state-3 autoland.
//!
//! Run: `cargo bench --bench campaign`.

use criterion::{Criterion, criterion_group, criterion_main};
use shipland_framework::campaign::runner::{Options, Prepared};
use shipland_framework::campaign::spec::{self, Campaign, draw};
use shipland_framework::graph::build::{LoadOptions, load};
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

const GRAPHS: [&str; 2] = [
    concat!(env!("CARGO_MANIFEST_DIR"), "/models/examples/lag_campaign.ron"),
    concat!(env!("CARGO_MANIFEST_DIR"), "/models/autoland_sea_state_3.ron"),
];

/// The old way: the model of run `i` loaded from the files.
fn from_files(c: &Campaign, i: usize) -> usize {
    let sets = c
        .vary
        .iter()
        .map(|v| format!("{}={}", v.set, draw(c.seed, i, v)))
        .collect();
    let m = load(
        &c.graph,
        &shipland_components::registry(),
        &LoadOptions::with_sets(Some(spec::run_seed(c.seed, i)), sets),
    )
    .expect("loads");
    m.blocks.len()
}

fn bench(cr: &mut Criterion) {
    let registry = shipland_components::registry();
    for graph in GRAPHS {
        let c = spec::read(Path::new(graph), Some(100), None).expect("campaign");
        let opts = Options {
            threads: 1,
            shard: (0, 1),
            out: std::env::temp_dir(),
            extra_sets: vec![],
        };
        let prepared = Prepared::new(&c, &registry, &opts).expect("prepared");
        let name = Path::new(graph).file_stem().unwrap().to_string_lossy().into_owned();
        let mut g = cr.benchmark_group(format!("model_per_run_{name}"));
        g.sample_size(20);
        let mut i = 0;
        g.bench_function("load_from_files", |b| {
            b.iter(|| {
                i += 1;
                black_box(from_files(&c, i % 100))
            })
        });
        g.bench_function("build_from_memory", |b| {
            b.iter(|| {
                i += 1;
                black_box(prepared.model(&c, &registry, i % 100).expect("builds").2.blocks.len())
            })
        });
        g.finish();
        let n = 50;
        let t = Instant::now();
        for i in 0..n {
            black_box(from_files(&c, i));
        }
        let files = t.elapsed().as_secs_f64() / n as f64;
        let t = Instant::now();
        for i in 0..n {
            black_box(prepared.model(&c, &registry, i).expect("builds"));
        }
        let memory = t.elapsed().as_secs_f64() / n as f64;
        println!(
            "campaign {name}: model per run {:.3} ms from the files, {:.3} ms from memory ({:.1}× less)",
            files * 1e3,
            memory * 1e3,
            files / memory
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);

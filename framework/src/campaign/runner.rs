//! Running a campaign's runs on worker threads, with resume and shards.
//!
//! `DIR/meta.json` names the campaign (graph, its SHA-256, runs, seed, what varies,
//! extra overrides, shard); `DIR/rows.jsonl` gets one JSON line per finished run, in
//! the order runs finish, flushed at once. Restarting with the same `DIR` reads both,
//! refuses a different campaign, drops a half-written last line, and runs only what
//! is missing.

use super::spec::{Campaign, draw, run_seed};
use crate::error::Error;
use crate::exec::{NoObserver, Simulation, StopReason};
use crate::graph::build::{LoadOptions, Model, build_with, load, load_flat};
use crate::graph::flatten::{Flat, SetArg};
use crate::graph::loader::FileLoader;
use crate::registry::Registry;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, mpsc};

pub use super::rows::Row;

/// What identifies a campaign's output folder.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Meta {
    pub graph: String,
    pub graph_sha256: String,
    /// [`crate::graph::build::Model::fingerprint`] of the graph as loaded with the
    /// extra overrides and no drawn values: it changes with any file the graph reads
    /// (subgraphs, parameter files) and with the kinds' shipped defaults, so that a
    /// folder made before such a change is not silently resumed.
    pub model_fingerprint: String,
    pub runs: usize,
    pub seed: u64,
    pub vary: Vec<String>,
    pub extra_sets: Vec<String>,
    /// (index, count); (0, 1) for the whole campaign.
    pub shard: (usize, usize),
}

impl Meta {
    /// Whether two folders hold the same campaign: the same model (by fingerprint,
    /// whatever the graph's path is spelled), runs, seed, draws, overrides and shard.
    pub fn same_campaign(&self, other: &Meta) -> bool {
        self.model_fingerprint == other.model_fingerprint
            && self.graph_sha256 == other.graph_sha256
            && self.runs == other.runs
            && self.seed == other.seed
            && self.vary == other.vary
            && self.extra_sets == other.extra_sets
            && self.shard == other.shard
    }
}

/// How to run a campaign.
#[derive(Clone, Debug)]
pub struct Options {
    /// Worker threads (at least 1).
    pub threads: usize,
    /// This process's shard, (index, count).
    pub shard: (usize, usize),
    pub out: PathBuf,
    /// Overrides added to every run (e.g. an error source switched off).
    pub extra_sets: Vec<String>,
}

/// The run indices of shard `i` of `n`: a contiguous block.
pub fn shard_range(runs: usize, (i, n): (usize, usize)) -> std::ops::Range<usize> {
    (i * runs / n)..((i + 1) * runs / n)
}

/// Parses `I/N` (0-based shard I of N).
pub fn parse_shard(text: &str) -> Result<(usize, usize), Error> {
    let bad = || {
        Error::invalid(
            None,
            format!("--shard {text}: expected I/N with 0 ≤ I < N, e.g. --shard 0/4"),
        )
    };
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

/// A campaign's model, read once: every run is built from it in memory.
pub struct Prepared {
    /// The graph flattened with the extra overrides and no drawn values.
    flat: Flat,
    /// The files the model reads (graphs, parameter files, kinds' data files).
    opts: LoadOptions,
    pub meta: Meta,
}

impl Prepared {
    /// Reads the campaign's graph and every file it names once, builds the model once
    /// (its fingerprint names the campaign) and keeps what each run needs.
    pub fn new(c: &Campaign, registry: &Registry, opts: &Options) -> Result<Prepared, Error> {
        let base_opts = LoadOptions::with_sets(None, opts.extra_sets.clone());
        let base = load(&c.graph, registry, &base_opts)?;
        let memory = base.memory_loader(&FileLoader)?;
        let text = std::fs::read(&c.graph).map_err(Error::io("read", &c.graph))?;
        let meta = Meta {
            graph: c.graph.display().to_string(),
            graph_sha256: crate::state::hex(&Sha256::digest(&text)),
            model_fingerprint: base.fingerprint.clone(),
            runs: c.runs,
            seed: c.seed,
            vary: c.vary.iter().map(|v| v.set.clone()).collect(),
            extra_sets: opts.extra_sets.clone(),
            shard: opts.shard,
        };
        let opts = LoadOptions {
            loader: Some(Arc::new(memory)),
            ..base_opts
        };
        let flat = load_flat(&c.graph, registry, &opts)?;
        Ok(Prepared { flat, opts, meta })
    }

    /// Builds the model of run `index` from memory: the drawn values as overrides, the
    /// run's seed. Returns the seed, the drawn values and the model.
    pub fn model(&self, c: &Campaign, registry: &Registry, index: usize) -> Result<(u64, Vec<String>, Model), Error> {
        let seed = run_seed(c.seed, index);
        let varied: Vec<String> = c.vary.iter().map(|v| draw(c.seed, index, v)).collect();
        let sets: Vec<SetArg> = c
            .vary
            .iter()
            .zip(&varied)
            .map(|(v, x)| SetArg {
                text: format!("{}={x}", v.set),
            })
            .collect();
        let mut flat = self.flat.clone();
        flat.apply_sets(&sets)?;
        let opts = LoadOptions {
            seed: Some(seed),
            ..self.opts.clone()
        };
        Ok((seed, varied, build_with(flat, registry, &opts)?))
    }
}

pub fn read_meta(dir: &Path) -> Result<Option<Meta>, Error> {
    let path = dir.join("meta.json");
    match std::fs::read_to_string(&path) {
        Ok(t) => serde_json::from_str(&t)
            .map(Some)
            .map_err(|e| Error::invalid(None, format!("{}: {e}", path.display()))),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(Error::io("read", &path)(e)),
    }
}

/// Locks campaign folder `dir` for this process (the lock goes when the file does):
/// a second process on the same folder is refused instead of adding every run twice.
pub fn lock_folder(dir: &Path) -> Result<std::fs::File, Error> {
    let path = dir.join(".lock");
    let f = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(Error::io("open", &path))?;
    match f.try_lock() {
        Ok(()) => Ok(f),
        Err(std::fs::TryLockError::WouldBlock) => Err(Error::invalid(
            None,
            format!(
                "{} is in use by another shipland process (it holds {}); wait for it to finish, or give another --out",
                dir.display(),
                path.display()
            ),
        )),
        Err(std::fs::TryLockError::Error(e)) => Err(Error::io("lock", &path)(e)),
    }
}

/// The message of a panic's payload.
fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".into())
}

/// Runs run `index` of the campaign, in this thread. A run whose drawn values are
/// refused, that stops on an error or that panics still gives a row: its `stop` says
/// which (`refused`, `error`) and `reason` why.
pub fn run_one(c: &Campaign, registry: &Registry, prepared: &Prepared, index: usize) -> Row {
    let seed = run_seed(c.seed, index);
    let attempt = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| -> Result<Row, (Vec<String>, Error)> {
        let (seed, varied, model) = prepared
            .model(c, registry, index)
            .map_err(|e| (c.vary.iter().map(|v| draw(c.seed, index, v)).collect(), e))?;
        let mut sim = Simulation::new(model);
        let out = sim.run(&mut NoObserver);
        let (stop, reason) = match &out.reason {
            StopReason::Time => ("time", out.reason.to_string()),
            StopReason::Signal(_) => ("signal", out.reason.to_string()),
            StopReason::Ended(_) => ("ended", out.reason.to_string()),
            StopReason::Error(e) => ("error", e.clone()),
        };
        let mut results = BTreeMap::new();
        for (path, reports) in sim.reports() {
            for (k, v) in reports {
                results.insert(format!("{path}.{k}"), v);
            }
        }
        Ok(Row {
            run: index,
            seed,
            varied,
            stop: stop.into(),
            stop_time_s: out.stop_time.as_secs_f64(),
            reason,
            results,
        })
    }));
    let varied = || c.vary.iter().map(|v| draw(c.seed, index, v)).collect();
    match attempt {
        Ok(Ok(row)) => row,
        Ok(Err((varied, e))) => Row {
            run: index,
            seed,
            varied,
            stop: "refused".into(),
            stop_time_s: 0.0,
            reason: e.to_string(),
            results: BTreeMap::new(),
        },
        Err(p) => Row {
            run: index,
            seed,
            varied: varied(),
            stop: "error".into(),
            stop_time_s: 0.0,
            reason: format!("panicked: {}", panic_message(p.as_ref())),
            results: BTreeMap::new(),
        },
    }
}

/// What [`run`] did. The rows are in the folder's `rows.jsonl`.
#[derive(Debug)]
pub struct Ran {
    /// Runs found already done in the folder (not run again).
    pub resumed: usize,
    /// Runs made now.
    pub ran: usize,
    /// What names the campaign (as written to `meta.json`).
    pub meta: Meta,
    /// The folder's lock, held while this lives (the outputs are written under it).
    _lock: std::fs::File,
}

/// Runs the campaign's missing runs of this shard, appending each finished run to
/// `rows.jsonl` at once. `progress(done, total)` is called after each run.
pub fn run(
    c: &Campaign,
    registry: &Registry,
    opts: &Options,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Ran, Error> {
    std::fs::create_dir_all(&opts.out).map_err(Error::io("create the folder", &opts.out))?;
    // One process at a time in a campaign folder: held until this function returns.
    let lock = lock_folder(&opts.out)?;
    let prepared = Prepared::new(c, registry, opts)?;
    let meta = prepared.meta.clone();
    let meta_path = opts.out.join("meta.json");
    match read_meta(&opts.out)? {
        Some(old) if !old.same_campaign(&meta) => {
            return Err(Error::invalid(
                None,
                format!(
                    "{} holds another campaign (graph {}, {} runs, seed {}, shard {}/{}, or the graph, its files or the models changed since); give another --out or delete that folder",
                    opts.out.display(),
                    old.graph,
                    old.runs,
                    old.seed,
                    old.shard.0,
                    old.shard.1
                ),
            ));
        }
        Some(_) => {}
        None => std::fs::write(
            &meta_path,
            serde_json::to_string_pretty(&meta).unwrap_or_default() + "\n",
        )
        .map_err(Error::io("write", &meta_path))?,
    }
    let rows_path = opts.out.join("rows.jsonl");
    let range = shard_range(c.runs, opts.shard);
    // The rows already there: each must be one of this shard's runs, with its seed.
    let mut stray = None;
    let index = super::rows::scan(std::slice::from_ref(&rows_path), |r| {
        if stray.is_none() && (!range.contains(&r.run) || r.seed != run_seed(c.seed, r.run)) {
            stray = Some((r.run, r.seed));
        }
    })?;
    if let Some((run, seed)) = stray {
        return Err(Error::invalid(
            None,
            format!(
                "{}: run {run} (seed {seed}) does not belong to this campaign's shard {}/{} (runs {}–{}, seeds from campaign seed {}); the folder is damaged or holds another campaign: delete it",
                rows_path.display(),
                opts.shard.0,
                opts.shard.1,
                range.start,
                range.end.saturating_sub(1),
                c.seed
            ),
        ));
    }
    if !index.torn.is_empty() {
        super::rows::drop_torn_line(&rows_path)?;
    }
    // The runs done, one bit each over the shard's range.
    let mut done = vec![0u64; range.len().div_ceil(64)];
    let mut done_count = 0;
    for r in index.runs() {
        let k = r - range.start;
        done[k / 64] |= 1 << (k % 64);
        done_count += 1;
    }
    let is_done = |i: usize| done[(i - range.start) / 64] >> ((i - range.start) % 64) & 1 == 1;
    drop(index);
    // The runs to make are the range less those done, taken in order as workers come
    // free: nothing is allocated per run to make.
    let total = range.len();
    let to_make = total - done_count;
    progress(done_count, total);

    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&rows_path)
        .map_err(Error::io("open for appending", &rows_path))?;
    let next = AtomicUsize::new(range.start);
    let (tx, rx) = mpsc::channel::<Row>();
    let threads = opts.threads.max(1).min(to_make.max(1));
    let mut first_error = None;
    let mut finished = done_count;
    std::thread::scope(|s| {
        for _ in 0..threads {
            let tx = tx.clone();
            let (next, is_done, prepared, end) = (&next, &is_done, &prepared, range.end);
            s.spawn(move || {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= end {
                        break;
                    }
                    if is_done(i) {
                        continue;
                    }
                    if tx.send(run_one(c, registry, prepared, i)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        for row in rx {
            let line = serde_json::to_string(&row).unwrap_or_default() + "\n";
            if let Err(e) = file.write_all(line.as_bytes()).and_then(|_| file.flush()) {
                first_error.get_or_insert(Error::io("append to", &rows_path)(e));
                next.store(range.end, Ordering::Relaxed);
            }
            finished += 1;
            progress(finished, total);
        }
    });
    if let Some(e) = first_error {
        return Err(e);
    }
    Ok(Ran {
        resumed: done_count,
        ran: to_make,
        meta,
        _lock: lock,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_every_run_once() {
        for runs in [1, 7, 100, 1001] {
            for n in 1..6 {
                let all: Vec<usize> = (0..n).flat_map(|i| shard_range(runs, (i, n))).collect();
                assert_eq!(all, (0..runs).collect::<Vec<_>>());
            }
        }
    }

    proptest::proptest! {
        /// Rows go through rows.jsonl and back exactly (serde_json's `float_roundtrip`):
        /// a merged or resumed campaign must print the same floats as a fresh one.
        #[test]
        fn rows_round_trip_through_json_exactly(x in proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO) {
            let row = Row {
                run: 1,
                seed: u64::MAX,
                varied: vec![format!("{x:?}")],
                stop: "time".into(),
                stop_time_s: x,
                reason: String::new(),
                results: BTreeMap::from([("a.b".to_string(), serde_json::json!(x))]),
            };
            let back: Row = serde_json::from_str(&serde_json::to_string(&row).unwrap()).unwrap();
            proptest::prop_assert_eq!(back.stop_time_s.to_bits(), x.to_bits());
            proptest::prop_assert_eq!(back.results["a.b"].as_f64().unwrap().to_bits(), x.to_bits());
            proptest::prop_assert_eq!(back, row);
        }
    }

    #[test]
    fn shard_text_is_checked() {
        assert_eq!(parse_shard("1/4").unwrap(), (1, 4));
        assert_eq!(
            parse_shard("4/4").unwrap_err().to_string(),
            "--shard 4/4: expected I/N with 0 ≤ I < N, e.g. --shard 0/4"
        );
    }
}

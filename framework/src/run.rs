//! A recorded run: execute a model, write `DIR/record` and `DIR/summary.json`.
//!
//! Order: create `DIR` → write the record header → run, sampling each record group
//! as it falls due → write the record's end block (completed, or the error that
//! stopped it: the samples before it stay readable) → write `summary.json`.
//! `summary.json` is the only file with a wall-clock figure in it; the record holds
//! nothing that is not a function of the graph and its seed.

use crate::error::Error;
use crate::exec::{Observer, Outcome, Simulation, StopReason};
use crate::graph::build::Model;
use crate::record::{
    BlockInfo, EndStatus, FileInfo, GroupInfo, OverrideInfo, RecordEnd, RecordHeader, RecordWriter, SignalInfo,
    WireInfo,
};
use crate::time::Time;
use crate::value::Value;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The record header of a model: its groups and their signals, and the model's
/// components, wiring and outside overrides (what a replay of one part needs).
pub fn header_of(model: &Model) -> RecordHeader {
    let port = |b: usize, i: usize| format!("{}.{}", model.blocks[b].path, model.blocks[b].decl.inputs[i].port.name);
    let mut wiring: Vec<WireInfo> = model
        .wires
        .iter()
        .map(|w| WireInfo {
            input: port(w.to_block, w.to_input),
            source: model.signals[w.signal].name.clone(),
        })
        .collect();
    for ext in &model.inputs {
        for &(b, i) in &ext.consumers {
            wiring.push(WireInfo {
                input: port(b, i),
                source: format!("(input) {}", ext.name),
            });
        }
    }
    wiring.sort_by(|a, b| a.input.cmp(&b.input));
    RecordHeader {
        graph_name: model.name.clone(),
        master_seed: model.seed,
        base_step_ns: model.base_ns,
        groups: model
            .record
            .iter()
            .map(|g| GroupInfo {
                period_ns: g.rate.period_ns(),
                signals: g
                    .signals
                    .iter()
                    .map(|&s| SignalInfo {
                        name: model.signals[s].name.clone(),
                        ty: model.signals[s].ty.clone(),
                        unit: model.signals[s].unit.clone(),
                    })
                    .collect(),
            })
            .collect(),
        blocks: model
            .blocks
            .iter()
            .map(|b| BlockInfo {
                path: b.path.clone(),
                kind: b.kind.clone(),
                period_ns: b.rate.period_ns(),
            })
            .collect(),
        wiring,
        overrides: model
            .blocks
            .iter()
            .flat_map(|b| {
                b.inherited.iter().map(|(k, v)| OverrideInfo {
                    component: b.path.clone(),
                    key: k.clone(),
                    value: v.clone(),
                })
            })
            .collect(),
        files: {
            let mut files: Vec<FileInfo> = model
                .files
                .iter()
                .map(|f| FileInfo {
                    name: f
                        .path
                        .file_name()
                        .map_or_else(|| f.path.display().to_string(), |n| n.to_string_lossy().into_owned()),
                    sha256: f.sha256.clone(),
                })
                .collect();
            files.sort();
            files.dedup();
            files
        },
    }
}

/// Bytes one value of type `ty` takes in a record (the most, for byte packets).
fn value_bytes(ty: &crate::value::ValueType) -> u64 {
    use crate::value::ValueType as T;
    match ty {
        T::F64 | T::I64 => 8,
        T::Bool => 1,
        T::Vec3 => 24,
        T::Array(n) => 8 * *n as u64,
        T::Message(m) => m.fields.iter().map(|f| value_bytes(&f.ty)).sum(),
        T::Bytes { max_len } => 4 + *max_len as u64,
        T::Any => 8,
    }
}

/// The most bytes the model's record can take, when it has a stop time (a run that
/// stops on a signal may end sooner): every group sampled at each of its steps up to
/// the stop, plus the header.
pub fn record_size_estimate(model: &Model) -> Option<u64> {
    let stop = model.stop_time?;
    let header = serde_json::to_vec(&header_of(model)).map_or(0, |h| h.len() as u64);
    let mut total = 16 + header + 54;
    for g in &model.record {
        let samples = stop.0 / g.rate.period_ns() + 1;
        let per: u64 = 11
            + g.signals
                .iter()
                .map(|&s| value_bytes(&model.signals[s].ty))
                .sum::<u64>();
        total = total.saturating_add(samples.saturating_mul(per));
    }
    Some(total)
}

/// A record larger than this is refused unless the caller insists (`--force`).
pub const RECORD_SIZE_LIMIT: u64 = 10 << 30;

/// Writes every sample to a record file: a temporary file beside it, renamed into
/// place when the record ends (see [`crate::output`]).
pub struct Recorder {
    writer: RecordWriter<std::io::BufWriter<std::fs::File>>,
    pending: crate::output::PendingFile,
}

impl Recorder {
    pub fn create(path: &Path, model: &Model) -> Result<Recorder, Error> {
        let pending = crate::output::PendingFile::create(path)?;
        let file = pending
            .file
            .try_clone()
            .map_err(Error::io("open", pending.temp_path()))?;
        let writer = RecordWriter::new(
            std::io::BufWriter::new(file),
            path.display().to_string(),
            header_of(model),
        )
        .map_err(|e| Error::Record(e.to_string()))?;
        Ok(Recorder { writer, pending })
    }

    pub fn sample_count(&self) -> u64 {
        self.writer.sample_count()
    }

    /// Writes the end block and renames the record into place; returns its SHA-256.
    pub fn finish(self, stop_time: Time, reason: &StopReason) -> Result<String, Error> {
        let (status, text) = match reason {
            StopReason::Error(e) => (EndStatus::Error, e.clone()),
            other => (EndStatus::Completed, other.to_string()),
        };
        let done = self.writer.finish_into_inner(RecordEnd {
            stop_time,
            status,
            reason: text,
        });
        match done {
            Ok((sha, mut out)) => {
                use std::io::Write;
                out.flush().map_err(Error::io("write", self.pending.temp_path()))?;
                self.pending.commit()?;
                Ok(sha)
            }
            Err(e) => {
                self.pending.abandon();
                Err(Error::Record(e.to_string()))
            }
        }
    }
}

impl Observer for Recorder {
    fn sample(&mut self, _: &Model, group: usize, time: Time, values: &[&Value]) -> Result<(), Error> {
        self.writer
            .write_sample(group, time, values)
            .map_err(|e| Error::Record(e.to_string()))
    }
}

/// `summary.json`.
#[derive(Debug, Serialize)]
pub struct Summary {
    pub graph: String,
    pub graph_file: String,
    pub seed: u64,
    pub stop: StopSummary,
    pub steps: u64,
    pub component_steps: u64,
    pub wall_time_s: f64,
    pub record: RecordSummary,
    /// SHA-256 of the whole simulation state at the end (every component's state,
    /// every signal): two runs that end in the same state have the same hash; `null`
    /// when a component cannot save its state.
    pub final_state_sha256: Option<String>,
    /// Scalar results reported by components, by component path.
    pub results: BTreeMap<String, BTreeMap<String, serde_json::Value>>,
    pub error: Option<String>,
    /// What components wrote to the run's log (`log.txt`), when they wrote anything.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub log: Option<LogSummary>,
}

/// The run's log file and what is in it.
#[derive(Debug, Serialize)]
pub struct LogSummary {
    pub file: String,
    pub lines: usize,
    pub warnings: usize,
    pub errors: usize,
    /// The first warning or error lines, as written in the file.
    pub first: Vec<String>,
}

/// Writes the run's log lines to `DIR/log.txt`, one per line; `None` when there are none.
fn write_log(dir: &Path, lines: &[crate::component::LogLine]) -> Result<Option<LogSummary>, Error> {
    use crate::component::LogLevel;
    if lines.is_empty() {
        // Not a log of an earlier run of the graph in the same folder.
        let old = dir.join("log.txt");
        match std::fs::remove_file(&old) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(Error::io("remove", &old)(e)),
            _ => {}
        }
        return Ok(None);
    }
    let mut text = String::new();
    for l in lines {
        // One line each: a message's own line breaks are shown as `⏎`.
        text.push_str(&l.to_string().replace('\n', " ⏎ "));
        text.push('\n');
    }
    if lines.len() >= crate::component::Log::MAX_LINES {
        text.push_str(&format!(
            "(the log holds at most {} lines; later ones were not kept)\n",
            crate::component::Log::MAX_LINES
        ));
    }
    crate::output::write_atomic(&dir.join("log.txt"), text.as_bytes())?;
    let count = |lv: LogLevel| lines.iter().filter(|l| l.level == lv).count();
    Ok(Some(LogSummary {
        file: "log.txt".into(),
        lines: lines.len(),
        warnings: count(LogLevel::Warning),
        errors: count(LogLevel::Error),
        first: lines
            .iter()
            .filter(|l| l.level >= LogLevel::Warning)
            .take(5)
            .map(|l| l.to_string().replace('\n', " ⏎ "))
            .collect(),
    }))
}

#[derive(Debug, Serialize)]
pub struct StopSummary {
    pub time_s: f64,
    pub time_ns: u64,
    /// `time`, `signal` or `error`.
    pub kind: String,
    pub reason: String,
}

#[derive(Debug, Serialize)]
pub struct RecordSummary {
    pub file: String,
    pub sha256: String,
    pub samples: u64,
    pub signals: usize,
}

/// What [`run_to_dir`] gives.
pub struct RunResult {
    pub summary: Summary,
    pub outcome: Outcome,
    pub dir: PathBuf,
}

/// Runs `model` and writes `dir/record` and `dir/summary.json`.
/// `progress` is called with the simulated time now and then.
pub fn run_to_dir(
    model: Model,
    graph_file: &Path,
    dir: &Path,
    progress: &mut dyn FnMut(Time),
) -> Result<RunResult, Error> {
    let mut sim = Simulation::new(model);
    record_run(&mut sim, graph_file, dir, &mut |sim, recorder| {
        sim.run_with_progress(recorder, progress)
    })
}

/// What a driver's `feed` says before a base step.
pub enum Feed {
    /// Take the step.
    Go,
    /// End the run here, after the last step taken, for this reason (a replay past
    /// its record's end: [`StopReason::Time`]; a peer that ended: its reason).
    End(StopReason),
}

/// Runs `sim` driven from outside and writes `dir/record` and `dir/summary.json`:
/// before each base step, `feed` sets the inputs it wants to and says whether the
/// run goes on. The run also ends at the model's own stop or on an error.
pub fn run_driven(
    _name: String,
    graph_file: &Path,
    dir: &Path,
    sim: &mut Simulation,
    feed: &mut dyn FnMut(&mut Simulation) -> Result<Feed, Error>,
) -> Result<RunResult, Error> {
    record_run(sim, graph_file, dir, &mut |sim, recorder| loop {
        match feed(sim) {
            Ok(Feed::Go) => {}
            Ok(Feed::End(reason)) => return sim.end(reason, None),
            Err(e) => return sim.end(StopReason::Error(e.to_string()), Some(e)),
        }
        match sim.update(recorder) {
            Ok(Some(reason)) => return sim.end(reason, None),
            Ok(None) => {}
            Err(e) => return sim.end(StopReason::Error(e.to_string()), Some(e)),
        }
    })
}

type Body<'a> = dyn FnMut(&mut Simulation, &mut Recorder) -> Outcome + 'a;

fn record_run(sim: &mut Simulation, graph_file: &Path, dir: &Path, body: &mut Body) -> Result<RunResult, Error> {
    std::fs::create_dir_all(dir).map_err(Error::io("create the folder", dir))?;
    let record_path = dir.join("record");
    let mut recorder = Recorder::create(&record_path, sim.model())?;
    let model = sim.model();
    let signals: usize = model.record.iter().map(|g| g.signals.len()).sum();
    let (name, seed) = (model.name.clone(), model.seed);
    let wall = std::time::Instant::now();
    let outcome = body(sim, &mut recorder);
    let wall_time_s = wall.elapsed().as_secs_f64();
    let samples = recorder.sample_count();
    let sha256 = recorder.finish(outcome.stop_time, &outcome.reason)?;
    let kind = match outcome.reason {
        StopReason::Time => "time",
        StopReason::Signal(_) => "signal",
        StopReason::Ended(_) => "ended",
        StopReason::Error(_) => "error",
    };
    let log = write_log(dir, &sim.take_log())?;
    let summary = Summary {
        log,
        graph: name,
        graph_file: graph_file.display().to_string(),
        seed,
        stop: StopSummary {
            time_s: outcome.stop_time.as_secs_f64(),
            time_ns: outcome.stop_time.0,
            kind: kind.into(),
            reason: outcome.reason.to_string(),
        },
        steps: outcome.steps,
        component_steps: outcome.component_steps,
        wall_time_s,
        record: RecordSummary {
            file: "record".into(),
            sha256,
            samples,
            signals,
        },
        final_state_sha256: sim.state_hash().ok(),
        results: sim.reports(),
        error: outcome.error.as_ref().map(|e| e.to_string()),
    };
    let json =
        serde_json::to_string_pretty(&summary).map_err(|e| Error::invalid(None, format!("summary.json: {e}")))?;
    let summary_path = dir.join("summary.json");
    crate::output::write_atomic(&summary_path, (json + "\n").as_bytes())?;
    Ok(RunResult {
        summary,
        outcome,
        dir: dir.to_path_buf(),
    })
}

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
use crate::record::{EndStatus, GroupInfo, RecordEnd, RecordHeader, RecordWriter, SignalInfo};
use crate::time::Time;
use crate::value::Value;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The record header of a model: its groups and their signals.
pub fn header_of(model: &Model) -> RecordHeader {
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
    }
}

/// Writes every sample to a record file.
pub struct Recorder {
    writer: RecordWriter,
}

impl Recorder {
    pub fn create(path: &Path, model: &Model) -> Result<Recorder, Error> {
        let writer = RecordWriter::create(path, header_of(model)).map_err(|e| Error::Record(e.to_string()))?;
        Ok(Recorder { writer })
    }

    pub fn sample_count(&self) -> u64 {
        self.writer.sample_count()
    }

    /// Writes the end block; returns the file's SHA-256.
    pub fn finish(self, stop_time: Time, reason: &StopReason) -> Result<String, Error> {
        let (status, text) = match reason {
            StopReason::Error(e) => (EndStatus::Error, e.clone()),
            other => (EndStatus::Completed, other.to_string()),
        };
        self.writer
            .finish(RecordEnd {
                stop_time,
                status,
                reason: text,
            })
            .map_err(|e| Error::Record(e.to_string()))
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
    std::fs::create_dir_all(dir).map_err(|e| Error::Io {
        file: dir.display().to_string(),
        source: e,
    })?;
    let record_path = dir.join("record");
    let mut recorder = Recorder::create(&record_path, &model)?;
    let signals: usize = model.record.iter().map(|g| g.signals.len()).sum();
    let (name, seed) = (model.name.clone(), model.seed);
    let mut sim = Simulation::new(model);
    let wall = std::time::Instant::now();
    let outcome = sim.run_with_progress(&mut recorder, progress);
    let wall_time_s = wall.elapsed().as_secs_f64();
    let samples = recorder.sample_count();
    let sha256 = recorder.finish(outcome.stop_time, &outcome.reason)?;
    let kind = match outcome.reason {
        StopReason::Time => "time",
        StopReason::Signal(_) => "signal",
        StopReason::Error(_) => "error",
    };
    let summary = Summary {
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
    std::fs::write(&summary_path, json + "\n").map_err(|e| Error::Io {
        file: summary_path.display().to_string(),
        source: e,
    })?;
    Ok(RunResult {
        summary,
        outcome,
        dir: dir.to_path_buf(),
    })
}

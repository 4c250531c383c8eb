//! Replaying one part of a recorded run: re-simulate a subgraph (`uav`) alone, its
//! external inputs fed with the values the record holds at its boundary.
//!
//! Order of work: open the record → find where the part sat in the run (the
//! `prefix`, given or found from the components the record lists) → load the part
//! with that prefix, the run's seed and base step, the overrides the run applied to
//! it from outside, and the caller's `--set` → for each external input of the part,
//! find in the record's wiring what fed it and check that the record holds that
//! signal at every step where it matters → step the part through the run's steps
//! with the driver calls, setting each input when the record has a new value for it
//! → write the part's record (its signals that the original record holds, at the
//! same rates) and summary.
//!
//! # When the replay is exact
//! An input is fed at the recorded sample times of its source. When the source was
//! sampled at every step of the component that wrote it (the record's period divides
//! the producer's), the part sees exactly the values, and the freshness, it saw in
//! its parent, and with the same parameters, seed and base step its outputs are
//! identical bit for bit. When instead the record samples the source at every step
//! of each component that reads it, the values are the same (so are the outputs,
//! unless a component asks [`crate::component::Inputs::is_fresh`]). Anything less is
//! refused, naming the signals to record.

use crate::error::Error;
use crate::exec::Simulation;
use crate::graph::build::{LoadOptions, StopChoice, load, load_flat};
use crate::graph::file::RecordSpec;
use crate::record::Record;
use crate::registry::Registry;
use crate::run::{Feed as Step, RunResult, run_driven};
use crate::time::{NANOS_PER_SEC, Time};
use crate::value::Value;
use std::path::Path;

/// What [`replay`] is asked to do.
#[derive(Clone, Debug, Default)]
pub struct ReplayOptions {
    /// Where the part sat in the run (`uav`); found from the record when `None`.
    pub prefix: Option<String>,
    /// Overrides applied after the run's own: a replay into a changed part.
    pub sets: Vec<String>,
    /// Write into `out` even if it holds other files or another graph's run.
    pub force: bool,
}

/// One external input of the part and the recorded values that feed it.
struct Feed {
    input: usize,
    /// Sample times and values, in time order.
    samples: Vec<(Time, Value)>,
    /// Set only at multiples of this period (the producer's), or at every sample.
    period_ns: Option<u64>,
}

/// Finds where a part with these (relative path, kind) leaves sat in the recorded run.
fn find_prefix(record: &Record, leaves: &[(String, String)]) -> Result<String, Error> {
    let blocks = &record.header().blocks;
    let Some((first, kind)) = leaves.first() else {
        return Err(Error::invalid(None, "the part has no components"));
    };
    let mut found = Vec::new();
    for b in blocks.iter().filter(|b| b.kind == *kind) {
        let Some(prefix) = b.path.strip_suffix(&format!("/{first}")) else {
            continue;
        };
        let all = leaves.iter().all(|(p, k)| {
            let full = format!("{prefix}/{p}");
            blocks.iter().any(|b| b.path == full && b.kind == *k)
        });
        if all {
            found.push(prefix.to_string());
        }
    }
    match found.len() {
        1 => Ok(found.swap_remove(0)),
        0 => Err(Error::invalid(
            None,
            format!(
                "{}: no part of the recorded run has this part's components ({}); give the part's place with --prefix",
                record.file(),
                leaves
                    .iter()
                    .map(|(p, k)| format!("{p}: {k}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )),
        _ => Err(Error::invalid(
            None,
            format!(
                "{}: the part sat in several places of the run ({}); choose one with --prefix",
                record.file(),
                found.join(", ")
            ),
        )),
    }
}

/// What [`replay`] gives.
pub struct Replayed {
    /// Where the part sat in the run.
    pub prefix: String,
    pub run: RunResult,
}

/// Replays `part` (a subgraph file) from the record of run folder (or record file)
/// `from`, writing its record and summary to `out`.
pub fn replay(
    part: &Path,
    from: &Path,
    out: &Path,
    registry: &Registry,
    opts: &ReplayOptions,
) -> Result<Replayed, Error> {
    let record_path = if from.is_dir() {
        from.join("record")
    } else {
        from.to_path_buf()
    };
    let record = Record::open(&record_path).map_err(|e| Error::Record(e.to_string()))?;
    let header = record.header().clone();
    if header.blocks.is_empty() {
        return Err(Error::invalid(
            None,
            format!(
                "{}: the record has no description of its model (format version 1); run the graph again to replay a part of it",
                record.file()
            ),
        ));
    }
    let base = LoadOptions {
        seed: Some(header.master_seed),
        base_step_ns: Some(header.base_step_ns),
        stop: StopChoice::None,
        ..LoadOptions::default()
    };
    let prefix = match &opts.prefix {
        Some(p) => p.trim_end_matches('/').to_string(),
        None => {
            let flat = load_flat(part, registry, &base)?;
            let leaves: Vec<(String, String)> = flat.leaves.iter().map(|l| (l.path.clone(), l.kind.clone())).collect();
            find_prefix(&record, &leaves)?
        }
    };
    let under = format!("{prefix}/");
    // The run's overrides from outside the part, then the caller's.
    let mut sets: Vec<String> = header
        .overrides
        .iter()
        .filter(|o| o.component.starts_with(&under))
        .map(|o| format!("{}.{}={}", o.component, o.key, o.value))
        .collect();
    sets.extend(opts.sets.iter().cloned());
    // The part's signals that the run recorded, at the same periods.
    let record_specs: Vec<RecordSpec> = header
        .groups
        .iter()
        .filter_map(|g| {
            let signals: Vec<String> = g
                .signals
                .iter()
                .filter(|s| s.name.starts_with(&under))
                .map(|s| s.name.clone())
                .collect();
            (!signals.is_empty()).then(|| RecordSpec {
                signals,
                rate_hz: Some(NANOS_PER_SEC as f64 / g.period_ns as f64),
            })
        })
        .collect();
    let model = load(
        part,
        registry,
        &LoadOptions {
            sets,
            prefix: Some(prefix.clone()),
            record: Some(record_specs),
            ..base
        },
    )?;

    // The boundary: what fed each input of the part in the run.
    let mut feeds = Vec::new();
    let mut missing = Vec::new();
    for (k, ext) in model.inputs.iter().enumerate() {
        let inputs: Vec<String> = ext
            .consumers
            .iter()
            .map(|&(b, i)| format!("{}.{}", model.blocks[b].path, model.blocks[b].decl.inputs[i].port.name))
            .collect();
        let sources: Vec<&str> = inputs
            .iter()
            .filter_map(|i| header.wiring.iter().find(|w| w.input == *i).map(|w| w.source.as_str()))
            .collect();
        let Some(&source) = sources.first() else {
            missing.push(format!(
                "input `{}` ({}): the run does not say what fed it; is the prefix `{prefix}` right?",
                ext.name,
                inputs.join(", ")
            ));
            continue;
        };
        if sources.iter().any(|s| *s != source) {
            missing.push(format!(
                "input `{}`: its inputs were fed by different signals in the run ({})",
                ext.name,
                sources.join(", ")
            ));
            continue;
        }
        let Some((g, _)) = record.find_signal(source) else {
            missing.push(format!("`{source}` (feeding {prefix}.{}): not in the record", ext.name));
            continue;
        };
        let group_period = header.groups[g].period_ns;
        let producer = source.rsplit_once('.').map(|(p, _)| p).unwrap_or(source);
        let producer_period = header.blocks.iter().find(|b| b.path == producer).map(|b| b.period_ns);
        let consumers_period_ok = ext
            .consumers
            .iter()
            .all(|&(b, _)| model.blocks[b].rate.period_ns().is_multiple_of(group_period));
        let period_ns = match producer_period {
            Some(p) if p.is_multiple_of(group_period) => Some(p),
            _ if consumers_period_ok => None,
            _ => {
                let need = producer_period.unwrap_or(model.base_ns);
                missing.push(format!(
                    "`{source}` (feeding {prefix}.{}): recorded every {}, but written every {}: record it at {} Hz",
                    ext.name,
                    Time(group_period),
                    Time(need),
                    crate::time::fmt_hz(NANOS_PER_SEC as f64 / need as f64).trim_end_matches(" Hz")
                ));
                continue;
            }
        };
        let samples = record
            .series(source)
            .unwrap_or_default()
            .into_iter()
            .map(|(t, v)| (t, v.clone()))
            .collect();
        feeds.push(Feed {
            input: k,
            samples,
            period_ns,
        });
    }
    if !missing.is_empty() {
        return Err(Error::invalid(
            None,
            format!(
                "{}: cannot replay `{prefix}`: the record lacks its boundary at every step:\n  {}\nadd the signals to the graph's record, e.g. `(signals: [\"…\"], rate_hz: …)`, and run it again",
                record.file(),
                missing.join("\n  ")
            ),
        ));
    }
    crate::output::refuse_same_file(out, &[from], "replay")?;
    crate::output::claim_run_dir(out, &model.name, opts.force)?;
    let end = record.end().stop_time;
    let mut sim = Simulation::new(model);
    let mut next = vec![0usize; feeds.len()];
    let run = run_driven(
        part.display().to_string(),
        part,
        out,
        &mut sim,
        &mut |sim: &mut Simulation| {
            let t = sim.time();
            if t > end {
                return Ok(Step::End(crate::exec::StopReason::Time));
            }
            for (f, i) in feeds.iter().zip(next.iter_mut()) {
                while f.samples.get(*i).is_some_and(|(ts, _)| *ts < t) {
                    *i += 1;
                }
                if let Some((ts, v)) = f.samples.get(*i)
                    && *ts == t
                    && f.period_ns.is_none_or(|p| t.0.is_multiple_of(p))
                {
                    sim.set_input(f.input, v)?;
                }
            }
            Ok(Step::Go)
        },
    )?;
    Ok(Replayed { prefix, run })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::{BlockInfo, GroupInfo, RecordHeader, RecordWriter, SignalInfo};
    use crate::value::{Unit, ValueType};

    fn record_with(blocks: &[(&str, &str)]) -> Record {
        let header = RecordHeader {
            graph_name: "g".into(),
            master_seed: 1,
            base_step_ns: 10_000_000,
            groups: vec![GroupInfo {
                period_ns: 10_000_000,
                signals: vec![SignalInfo {
                    name: "x.y".into(),
                    ty: ValueType::F64,
                    unit: Unit::new("1"),
                }],
            }],
            blocks: blocks
                .iter()
                .map(|(p, k)| BlockInfo {
                    path: p.to_string(),
                    kind: k.to_string(),
                    period_ns: 10_000_000,
                })
                .collect(),
            wiring: Vec::new(),
            overrides: Vec::new(),
            files: Vec::new(),
        };
        let dir = std::env::temp_dir().join(format!("shipland-replay-{}-{}", std::process::id(), blocks.len()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("record");
        let w = RecordWriter::create(&path, header).unwrap();
        w.finish(crate::record::RecordEnd {
            stop_time: Time(0),
            status: crate::record::EndStatus::Completed,
            reason: String::new(),
        })
        .unwrap();
        Record::open(&path).unwrap()
    }

    #[test]
    fn the_part_is_found_where_its_components_sat() {
        let r = record_with(&[("uav1/air", "a"), ("uav1/ap", "b"), ("uav2/air", "a"), ("x", "a")]);
        let leaves = |v: &[(&str, &str)]| {
            v.iter()
                .map(|(p, k)| (p.to_string(), k.to_string()))
                .collect::<Vec<_>>()
        };
        assert!(
            find_prefix(&r, &leaves(&[("air", "a"), ("ap", "b")]))
                .unwrap()
                .eq("uav1")
        );
        let e = find_prefix(&r, &leaves(&[("air", "a")])).unwrap_err().to_string();
        assert!(
            e.ends_with("the part sat in several places of the run (uav1, uav2); choose one with --prefix"),
            "{e}"
        );
        let e = find_prefix(&r, &leaves(&[("gps", "c")])).unwrap_err().to_string();
        assert!(
            e.contains("no part of the recorded run has this part's components (gps: c)"),
            "{e}"
        );
    }
}

//! A campaign folder's outputs from its rows, and the merge of shard folders: both
//! stream the rows ([`super::rows`]), so memory stays bounded however many runs.
//!
//! Order of work: scan `rows.jsonl` (the result columns, an index by run) → one pass
//! over the rows in run order, writing each `runs.csv` line and adding it to the
//! statistics ([`super::stats`]) → `campaign.json`. Because that pass is in run
//! order, both files are byte-identical for any number of threads and for merged
//! shards versus one process.

use super::rows::{self, Index};
use super::runner::{Meta, read_meta};
use super::stats::{Accumulator, CampaignStats, PoolSpec};
use super::table::{csv_header, csv_line};
use crate::error::Error;
use serde::Serialize;
use std::collections::BTreeSet;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// `campaign.json`.
#[derive(Clone, Debug, Serialize)]
pub struct CampaignSummary {
    pub graph: String,
    pub seed: u64,
    /// Runs with a row.
    pub runs: u64,
    pub runs_planned: usize,
    pub shard: (usize, usize),
    /// Runs stopped by an error (a component's, or a panic caught).
    pub runs_stopped_by_error: u64,
    /// Runs whose drawn values were refused when their model was built.
    pub runs_refused: u64,
    #[serde(flatten)]
    pub stats: CampaignStats,
}

/// Writes `runs.csv` and `campaign.json` of folder `dir` from the rows of `files`
/// (its own `rows.jsonl`, or the shards' for a merge).
pub fn write_outputs(dir: &Path, files: &[PathBuf], meta: &Meta, pools: &[PoolSpec]) -> Result<CampaignSummary, Error> {
    let mut columns = BTreeSet::new();
    let index = rows::scan(files, |r| columns.extend(r.results.keys().cloned()))?;
    write_from_index(dir, &index, columns.into_iter().collect(), meta, pools)
}

fn write_from_index(
    dir: &Path,
    index: &Index,
    columns: Vec<String>,
    meta: &Meta,
    pools: &[PoolSpec],
) -> Result<CampaignSummary, Error> {
    let csv_path = dir.join("runs.csv");
    let tmp = dir.join(".runs.csv.partial");
    let mut csv = BufWriter::new(std::fs::File::create(&tmp).map_err(Error::io("create", &tmp))?);
    csv.write_all(csv_header(&meta.vary, &columns).as_bytes())
        .map_err(Error::io("write", &tmp))?;
    let mut acc = Accumulator::new(&dir.join(".stats-spill"), pools)?;
    index.for_each_in_order(|row| {
        csv.write_all(csv_line(&row, &columns).as_bytes())
            .map_err(Error::io("write", &tmp))?;
        acc.add(&row)
    })?;
    csv.flush().map_err(Error::io("write", &tmp))?;
    drop(csv);
    std::fs::rename(&tmp, &csv_path).map_err(Error::io("rename into place", &csv_path))?;
    let stats = acc.finish()?;
    let summary = CampaignSummary {
        graph: meta.graph.clone(),
        seed: meta.seed,
        runs: stats.runs,
        runs_planned: meta.runs,
        shard: meta.shard,
        runs_stopped_by_error: stats.stops.get("error").copied().unwrap_or(0),
        runs_refused: stats.stops.get("refused").copied().unwrap_or(0),
        stats,
    };
    let js = dir.join("campaign.json");
    let text =
        serde_json::to_string_pretty(&summary).map_err(|e| Error::invalid(None, format!("campaign.json: {e}")))?;
    std::fs::write(&js, text + "\n").map_err(Error::io("write", &js))?;
    Ok(summary)
}

/// Merges the folders of a campaign's shards into `out`: checks that they are one
/// campaign and that every run is there once, writes the merged `meta.json` and
/// `rows.jsonl` (in run order), then the outputs as one process would.
pub fn merge(dirs: &[PathBuf], out: &Path, pools: &[PoolSpec]) -> Result<CampaignSummary, Error> {
    let mut metas = Vec::new();
    for d in dirs {
        let m = read_meta(d)?
            .ok_or_else(|| Error::invalid(None, format!("{}: no meta.json: not a campaign folder", d.display())))?;
        metas.push((d.clone(), m));
    }
    let Some((_, first)) = metas.first().cloned() else {
        return Err(Error::invalid(None, "merge needs at least one campaign folder"));
    };
    for (d, m) in &metas {
        let whole = Meta {
            shard: (0, 1),
            ..m.clone()
        };
        if !whole.same_campaign(&Meta {
            shard: (0, 1),
            ..first.clone()
        }) {
            return Err(Error::invalid(
                None,
                format!(
                    "{} is another campaign than {} (graph, its files, runs, seed or what varies differ)",
                    d.display(),
                    metas[0].0.display()
                ),
            ));
        }
    }
    let files: Vec<PathBuf> = dirs.iter().map(|d| d.join("rows.jsonl")).collect();
    let mut columns = BTreeSet::new();
    let index = rows::scan(&files, |r| columns.extend(r.results.keys().cloned()))?;
    if let Some(t) = index.torn.first() {
        return Err(Error::invalid(
            None,
            format!(
                "{}: its last row is half-written: resume that shard before merging",
                t.display()
            ),
        ));
    }
    let have: BTreeSet<usize> = index.runs().collect();
    let missing: Vec<usize> = (0..first.runs).filter(|i| !have.contains(i)).collect();
    if !missing.is_empty() {
        let list: Vec<String> = missing.iter().take(10).map(usize::to_string).collect();
        return Err(Error::invalid(
            None,
            format!(
                "{} of {} runs are missing (runs {}{}); finish their shards first",
                missing.len(),
                first.runs,
                list.join(", "),
                if missing.len() > 10 { ", …" } else { "" }
            ),
        ));
    }
    if let Some(extra) = have.iter().find(|&&i| i >= first.runs) {
        return Err(Error::invalid(
            None,
            format!("run {extra} is not one of the campaign's {} runs", first.runs),
        ));
    }
    std::fs::create_dir_all(out).map_err(Error::io("create the folder", out))?;
    let _lock = super::runner::lock_folder(out)?;
    let meta = Meta { shard: (0, 1), ..first };
    let meta_path = out.join("meta.json");
    std::fs::write(
        &meta_path,
        serde_json::to_string_pretty(&meta).unwrap_or_default() + "\n",
    )
    .map_err(Error::io("write", &meta_path))?;
    // The merged rows, in run order, written as they are read.
    let rows_path = out.join("rows.jsonl");
    let tmp = out.join(".rows.jsonl.partial");
    let mut w = BufWriter::new(std::fs::File::create(&tmp).map_err(Error::io("create", &tmp))?);
    index.for_each_in_order(|row| {
        let line = serde_json::to_string(&row).map_err(|e| Error::invalid(None, format!("a row: {e}")))?;
        w.write_all(line.as_bytes())
            .and_then(|_| w.write_all(b"\n"))
            .map_err(Error::io("write", &tmp))
    })?;
    w.flush().map_err(Error::io("write", &tmp))?;
    drop(w);
    std::fs::rename(&tmp, &rows_path).map_err(Error::io("rename into place", &rows_path))?;
    write_outputs(out, &[rows_path], &meta, pools)
}

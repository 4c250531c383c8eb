//! `shipland montecarlo`, `merge` and `budget`: campaigns on the command line.
//!
//! The framework runs the campaign, writes `rows.jsonl`, `runs.csv` and
//! `campaign.json` and computes the statistics as the rows stream by
//! (`shipland_framework::campaign`). Here the autoland's results are named for it
//! (the `impacts` pool: each UAV's `impact.*` results), the impact plot is drawn and
//! the error budget is assembled; the rest is printing.

use crate::plot::figure::{Figure, Legend, Panel, Series, Style};
use serde_json::json;
use shipland_framework::Error;
use shipland_framework::campaign::output::{self, CampaignSummary};
use shipland_framework::campaign::rows;
use shipland_framework::campaign::runner::{self, Options, Row};
use shipland_framework::campaign::spec::{Campaign, read};
use shipland_framework::campaign::stats::PoolSpec;
use shipland_framework::registry::Registry;
use std::path::{Path, PathBuf};

/// The autoland's pooled impacts: every `<net_impact component>.impact.*`. A UAV that
/// never crossed the net's plane (`impact.missed_plane`) is left out of the figures
/// that need an impact point and counts in those over all with its closest approach.
pub fn impact_pool() -> PoolSpec {
    PoolSpec {
        name: "impacts".into(),
        value: "impact.error_m".into(),
        excluded: Some("impact.missed_plane".into()),
        excluded_means: "never crossed the net's plane (their value is their closest approach to the net's centre)"
            .into(),
        point: Some(("impact.lateral_m".into(), "impact.vertical_m".into())),
        success: Some("impact.captured".into()),
    }
}

/// Most impact points drawn on the plot (every k-th in run order beyond that).
const MAX_PLOTTED: usize = 20_000;

/// Draws `impacts.{png,svg}` from the rows: the net's outline, the capture region,
/// the impacts captured and not.
/// How many times the path follower of the UAV that net evaluation `who` judged
/// waved off: the one whose name ends in the same number (`net3` → `guidance3`),
/// or the only one.
fn wave_offs_of(results: &std::collections::BTreeMap<String, serde_json::Value>, who: &str) -> f64 {
    let digits = |s: &str| s.chars().rev().take_while(char::is_ascii_digit).collect::<String>();
    let keys: Vec<(&String, &serde_json::Value)> = results
        .iter()
        .filter(|(k, _)| k.ends_with(".approach.wave_offs"))
        .collect();
    let pick = if keys.len() == 1 {
        keys.first()
    } else {
        keys.iter()
            .find(|(k, _)| digits(k.trim_end_matches(".approach.wave_offs")) == digits(who))
    };
    pick.and_then(|(_, v)| v.as_f64()).unwrap_or(0.0)
}

fn plot_impacts(dir: &Path, files: &[PathBuf]) -> Result<(), Error> {
    let index = rows::scan(files, |_| {})?;
    let n = index.len();
    let step = n.div_ceil(MAX_PLOTTED).max(1);
    // Captured on the first approach, after a go-around; missed with no wave-off,
    // missed after one (the UAV went around and still missed).
    let (mut caught, mut caught_late, mut missed, mut missed_waved) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut w, mut h, mut b) = (None, None, None);
    let mut k = 0usize;
    index.for_each_in_order(|r: Row| {
        k += 1;
        if !(k - 1).is_multiple_of(step) {
            return Ok(());
        }
        for (key, v) in &r.results {
            let Some(who) = key.strip_suffix(".impact.lateral_m") else {
                continue;
            };
            let get = |name: &str| r.results.get(&format!("{who}.impact.{name}"));
            let (Some(x), Some(y)) = (v.as_f64(), get("vertical_m").and_then(|v| v.as_f64())) else {
                continue;
            };
            w = w.or(get("net_width_m").and_then(|v| v.as_f64()));
            h = h.or(get("net_height_m").and_then(|v| v.as_f64()));
            b = b.or(get("wing_span_m").and_then(|v| v.as_f64()));
            let waved = wave_offs_of(&r.results, who) > 0.0;
            match (get("captured").and_then(|v| v.as_bool()) == Some(true), waved) {
                (true, false) => caught.push((x, y)),
                (true, true) => caught_late.push((x, y)),
                (false, false) => missed.push((x, y)),
                (false, true) => missed_waved.push((x, y)),
            }
        }
        Ok(())
    })?;
    if caught.is_empty() && caught_late.is_empty() && missed.is_empty() && missed_waved.is_empty() {
        return Ok(());
    }
    let (w, h) = (w.unwrap_or(6.0), h.unwrap_or(4.0));
    let rect = |hw: f64, hh: f64| vec![(-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh), (-hw, -hh)];
    let mut series = vec![Series {
        name: format!("net outline {w} m × {h} m"),
        points: rect(w / 2.0, h / 2.0),
        style: Style::Line,
    }];
    if let Some(b) = b {
        series.push(Series {
            name: format!("captured: centre within ±(W − b)/2 = ±{} m", (w - b) / 2.0),
            points: rect((w - b) / 2.0, h / 2.0),
            style: Style::Line,
        });
    }
    let shown = caught.len() + caught_late.len() + missed.len() + missed_waved.len();
    for (name, points) in [
        ("captured on the first approach", caught),
        ("captured after a go-around", caught_late),
        ("missed, no wave-off", missed),
        ("missed after a wave-off", missed_waved),
    ] {
        if !points.is_empty() || name.starts_with("captured on") || name.starts_with("missed, no") {
            series.push(Series {
                name: format!("{name} ({})", points.len()),
                points,
                style: Style::Points,
            });
        }
    }
    let thinned = if step > 1 {
        format!(", every {step}th run drawn")
    } else {
        String::new()
    };
    let fig = Figure {
        name: "impacts".into(),
        title: format!("Impact points on the net ({shown} that crossed its plane{thinned})"),
        columns: 1,
        legend: Legend::Right,
        panels: vec![Panel {
            title: "net, seen from the approaching UAV".into(),
            x_label: "lateral [m]".into(),
            y_label: "vertical [m]".into(),
            series,
        }],
    };
    crate::plot::figure::render(&fig, dir).map_err(|m| Error::invalid(None, m))?;
    Ok(())
}

fn progress_bar(total: usize, label: &str) -> indicatif::ProgressBar {
    let pb = indicatif::ProgressBar::new(total as u64);
    pb.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} runs, {elapsed} elapsed, eta {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    pb.set_message(label.to_string());
    pb
}

pub struct McArgs {
    pub graph: PathBuf,
    pub runs: Option<usize>,
    pub threads: Option<usize>,
    pub seed: Option<u64>,
    pub shard: Option<String>,
    pub out: Option<PathBuf>,
    /// Overrides applied to every run, as `--set` on `shipland run`.
    pub sets: Vec<String>,
}

pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Runs (or resumes) a campaign and writes its outputs; returns the folder and summary.
pub fn montecarlo(registry: &Registry, a: McArgs) -> Result<(PathBuf, CampaignSummary), Error> {
    let c = read(&a.graph, a.runs, a.seed)?;
    let shard = a
        .shard
        .as_deref()
        .map(runner::parse_shard)
        .transpose()?
        .unwrap_or((0, 1));
    let stem = c
        .graph
        .file_stem()
        .map_or("campaign".into(), |s| s.to_string_lossy().into_owned());
    let out = a.out.unwrap_or_else(|| {
        let name = if shard.1 > 1 {
            format!("{stem}-shard{}of{}", shard.0, shard.1)
        } else {
            stem.clone()
        };
        Path::new("runs").join("campaigns").join(name)
    });
    let opts = Options {
        threads: a.threads.unwrap_or_else(default_threads),
        shard,
        out: out.clone(),
        extra_sets: a.sets,
    };
    let ran = run_with_bar(&c, registry, &opts, &stem)?;
    if ran.resumed > 0 {
        println!(
            "resumed {}: {} runs were already done, {} run now",
            out.display(),
            ran.resumed,
            ran.ran
        );
    }
    let files = [out.join("rows.jsonl")];
    let s = output::write_outputs(&out, &files, &ran.meta, &[impact_pool()])?;
    plot_impacts(&out, &files)?;
    Ok((out, s))
}

fn run_with_bar(c: &Campaign, registry: &Registry, opts: &Options, label: &str) -> Result<runner::Ran, Error> {
    let range = runner::shard_range(c.runs, opts.shard);
    let pb = progress_bar(range.len(), label);
    let ran = runner::run(c, registry, opts, &|done, _| pb.set_position(done as u64));
    pb.finish_and_clear();
    ran
}

/// Merges shard folders into one campaign folder.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<CampaignSummary, Error> {
    let s = output::merge(dirs, out, &[impact_pool()])?;
    plot_impacts(out, &[out.join("rows.jsonl")])?;
    Ok(s)
}

/// One line of the error budget.
#[derive(Clone, Debug, serde::Serialize)]
pub struct BudgetLine {
    pub source: String,
    /// Mean squared metric with this source switched off.
    pub mean_square_off: f64,
    /// (all on − this off) / all on.
    pub share_of_mean_square: f64,
}

/// The mean square of every result matching `metric` in a campaign folder, streamed.
fn mean_square(dir: &Path, metric: &str) -> Result<f64, Error> {
    let (mut sum, mut n) = (0.0, 0u64);
    let index = rows::scan(&[dir.join("rows.jsonl")], |_| {})?;
    index.for_each_in_order(|r| {
        for (_, v) in r
            .results
            .iter()
            .filter(|(k, _)| shipland_framework::record::glob_match(metric, k))
        {
            if let Some(x) = v.as_f64().filter(|_| !v.is_boolean()) {
                sum += x * x;
                n += 1;
            }
        }
        Ok(())
    })?;
    if n == 0 {
        return Err(Error::invalid(
            None,
            format!("no result matches the metric `{metric}`; name one with --metric (e.g. `*.impact.error_m`)"),
        ));
    }
    Ok(sum / n as f64)
}

/// Reruns the campaign with each error source off in turn.
pub fn budget(
    registry: &Registry,
    graph: &Path,
    runs: Option<usize>,
    threads: Option<usize>,
    metric: &str,
    out: Option<PathBuf>,
    sets: &[String],
) -> Result<(PathBuf, serde_json::Value), Error> {
    let c = read(graph, runs, None)?;
    if c.error_sources.is_empty() {
        return Err(Error::invalid(
            None,
            format!(
                "{}: no error sources; declare them in `campaign: (error_sources: [(name: \"DGPS\", off: [\"gps.sigma_m=0.0\"]), …])`",
                c.graph.display()
            ),
        ));
    }
    let stem = c
        .graph
        .file_stem()
        .map_or("campaign".into(), |s| s.to_string_lossy().into_owned());
    let out = out.unwrap_or_else(|| Path::new("runs").join("budgets").join(&stem));
    let threads = threads.unwrap_or_else(default_threads);
    let base_opts = Options {
        threads,
        shard: (0, 1),
        out: out.join("all_sources"),
        extra_sets: sets.to_vec(),
    };
    run_with_bar(&c, registry, &base_opts, "all sources")?;
    let base = mean_square(&base_opts.out, metric)?;
    let mut lines = Vec::new();
    for s in &c.error_sources {
        let dir = out.join(
            s.name
                .replace(|ch: char| !ch.is_ascii_alphanumeric(), "_")
                .to_lowercase()
                + "_off",
        );
        let opts = Options {
            threads,
            shard: (0, 1),
            out: dir,
            extra_sets: sets.iter().chain(&s.off).cloned().collect(),
        };
        run_with_bar(&c, registry, &opts, &format!("{} off", s.name))?;
        let ms = mean_square(&opts.out, metric)?;
        lines.push(BudgetLine {
            source: s.name.clone(),
            mean_square_off: ms,
            share_of_mean_square: if base > 0.0 { (base - ms) / base } else { 0.0 },
        });
    }
    let fig = Figure {
        name: "budget".into(),
        title: format!("Error budget: share of the mean squared {metric}"),
        columns: 1,
        legend: Legend::Inside,
        panels: vec![Panel {
            title: format!("all sources on: mean square {base:.4}"),
            x_label: "source".into(),
            y_label: "share of the mean square [%]".into(),
            series: lines
                .iter()
                .enumerate()
                .map(|(i, l)| Series {
                    name: l.source.clone(),
                    points: vec![(i as f64, 0.0), (i as f64, 100.0 * l.share_of_mean_square)],
                    style: Style::Bar,
                })
                .collect(),
        }],
    };
    crate::plot::figure::render(&fig, &out).map_err(|m| Error::invalid(None, m))?;
    let v = json!({"metric": metric, "runs": c.runs, "mean_square_all_on": base, "sources": lines});
    let p = out.join("budget.json");
    std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap_or_default() + "\n").map_err(Error::io("write", &p))?;
    Ok((out, v))
}

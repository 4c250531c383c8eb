//! `shipland`: run, check, draw, compare and export co-simulation graphs.
//!
//! Exit codes: 0 success; 1 a run stopped by an error, records that differ, or a
//! plan that cannot meet its constraints; 2 bad input (a graph, parameter or record that cannot be used).

// The doc comments of the commands are their `--help` text (clap), where `<name>`
// placeholders are meant, not HTML.
#![allow(rustdoc::invalid_html_tags)]
#![expect(
    clippy::result_large_err,
    reason = "the framework's Error carries its places by value; it is built once per failed command"
)]

mod campaign;
mod envelope;
mod fmu;
mod hil;
mod plan;
mod plot;

use clap::{Parser, Subcommand};
use shipland_framework::Error;
use shipland_framework::graph::build::{LoadOptions, load};
use shipland_framework::graph::describe;
use shipland_framework::record::{Comparison, Record, compare, compare_signals, export_csv};
use shipland_framework::registry::Registry;
use shipland_framework::run::run_to_dir;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "shipland", version, about = "Deterministic co-simulation of a shipboard UAV autoland", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a graph; write DIR/record and DIR/summary.json and print a summary.
    Run {
        /// The graph file (RON).
        graph: PathBuf,
        /// Output folder [default: runs/<graph name>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Replace the graph's master seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Override a parameter: `component.parameter=value` (RON value); repeatable.
        #[arg(long = "set", value_name = "K=V")]
        sets: Vec<String>,
        /// Run even if the record would be larger than 10 GiB, or into a folder that
        /// holds other files or a run of another graph.
        #[arg(long)]
        force: bool,
    },
    /// Validate a graph; print each component, its rate and its place in the tick.
    Check {
        /// The graph file (RON).
        graph: PathBuf,
        /// Override a parameter: `component.parameter=value` (RON value); repeatable.
        #[arg(long = "set", value_name = "K=V")]
        sets: Vec<String>,
    },
    /// Print a graph in Graphviz DOT, ports labelled (pipe into `dot -Tsvg`).
    Graph {
        /// The graph file (RON).
        graph: PathBuf,
        /// Override a parameter: `component.parameter=value` (RON value); repeatable.
        #[arg(long = "set", value_name = "K=V")]
        sets: Vec<String>,
    },
    /// Compare two records (or run folders) bit for bit.
    Compare {
        /// A record file or a run folder.
        a: PathBuf,
        /// The record file or run folder to compare it with.
        b: PathBuf,
        /// Compare only these signals (comma-separated patterns with `*` and `?`),
        /// sample by sample: the records may hold other signals and end otherwise.
        #[arg(long)]
        signals: Option<String>,
    },
    /// Re-simulate one part of a recorded run from the values recorded at its boundary.
    ///
    /// PART is a subgraph file (e.g. models/uav/silver_fox_uav.ron). It is loaded
    /// where it sat in the run (--prefix, or found from the record), with the run's
    /// seed, base step and the overrides the run gave it; its inputs are fed what the
    /// record holds for the signals that fed them. With those recorded at every step
    /// of their producers, the part's outputs are those of the run, bit for bit:
    /// check with `shipland compare --signals 'PREFIX/*' RUN_DIR OUT`. With --set, the
    /// recorded flight is replayed into a changed part.
    Replay {
        /// The subgraph file to re-simulate.
        part: PathBuf,
        /// The run folder (or record file) to replay from.
        #[arg(long)]
        from: PathBuf,
        /// Where the part sat in the run, e.g. `uav` or `uav2` [default: found from the record].
        #[arg(long)]
        prefix: Option<String>,
        /// Output folder [default: runs/replay-<part file name>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a parameter of the part (full path, e.g. `uav/airframe.mass_kg=11`); repeatable.
        #[arg(long = "set", value_name = "K=V")]
        sets: Vec<String>,
        /// Write into DIR even if it holds other files or a run of another graph.
        #[arg(long)]
        force: bool,
    },
    /// Write a record as CSV (pandas reads it; units in the header).
    ExportCsv {
        /// A record file or a run folder.
        record: PathBuf,
        /// Comma-separated signal patterns with `*` and `?` [default: all].
        #[arg(long)]
        signals: Option<String>,
        /// Output file [default: standard output].
        #[arg(long, short)]
        out: Option<PathBuf>,
    },
    /// Solve a planning problem: near-optimal, deconflicted, scheduled paths of M UAVs.
    ///
    /// The problem (RON; a sample: models/planning/formation_3uav_problem.ron) gives
    /// the vehicle and its limits, the starts, the glideslope top or a coordinated
    /// point, the slot interval Δ, the separation E, the wind, in the ship's frame.
    /// Writes the plan as JSON (per UAV each node's time, position, velocity, γ, μ, φ,
    /// n_z, thrust; the cost, the penalty, every violated constraint, the solver's
    /// statistics) and prints a summary. Exit 0 for a feasible plan, 1 for an
    /// infeasible one (written, marked `feasible: false`), 2 for bad input.
    Plan {
        /// The problem file (RON).
        problem: PathBuf,
        /// The plan file to write [default: runs/plans/<problem file stem>.json].
        #[arg(long)]
        out: Option<PathBuf>,
        /// The search method [default: the problem's `solver.method`].
        #[arg(long, value_enum)]
        solver: Option<plan::SolverChoice>,
    },
    /// Plot a run: trajectories in three projections, Euler angles, controls (PNG and
    /// SVG); or a plan file (`shipland plan`'s .json): the planned trajectories in
    /// three projections with the glideslope top, arrivals against slots, and each
    /// UAV's bank φ, n_z and thrust.
    Plot {
        /// A run folder (or a record file), or a plan file (.json).
        run: PathBuf,
        /// Where to write the figures [default: the run folder].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run a Monte Carlo campaign: many runs with their own seeds and drawn parameters.
    ///
    /// What varies is declared in the graph (`campaign: (vary: [...])`) or in a
    /// campaign file (`Campaign(graph: "...", vary: [...])`). Writes DIR/runs.csv,
    /// DIR/campaign.json and, for an autoland, DIR/impacts.{png,svg}. Interrupted, it
    /// resumes when run again with the same DIR.
    Montecarlo {
        /// A graph with a `campaign` section, or a campaign file.
        graph: PathBuf,
        /// Number of runs [default: the campaign's `runs`].
        #[arg(long)]
        runs: Option<usize>,
        /// Worker threads [default: all cores].
        #[arg(long)]
        threads: Option<usize>,
        /// Campaign seed [default: the campaign's, else the graph's].
        #[arg(long)]
        seed: Option<u64>,
        /// Run only shard I of N (0-based), e.g. `--shard 3/16`; merge the shards after.
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
        /// Output folder [default: runs/campaigns/<graph name>[-shardIofN]].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a parameter in every run: `component.parameter=value`; repeatable.
        #[arg(long = "set", value_name = "K=V")]
        sets: Vec<String>,
    },
    /// Merge the folders of a campaign's shards into one.
    Merge {
        /// Shard folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// The merged campaign's folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Error budget: rerun a campaign with each declared error source off in turn.
    Budget {
        /// A graph with a `campaign` section declaring `error_sources`, or a campaign file.
        graph: PathBuf,
        /// Runs per configuration [default: the campaign's `runs`].
        #[arg(long)]
        runs: Option<usize>,
        /// Worker threads [default: all cores].
        #[arg(long)]
        threads: Option<usize>,
        /// The results whose mean square is shared out (a pattern over `component.key`).
        #[arg(long, default_value = "*.impact.error_m")]
        metric: String,
        /// Output folder [default: runs/budgets/<graph name>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a parameter in every run: `component.parameter=value`; repeatable.
        #[arg(long = "set", value_name = "K=V")]
        sets: Vec<String>,
    },
    /// List the component kinds, or describe one: ports, parameters and defaults.
    ///
    /// Each kind shows where it comes from: `built in`, or the plugin library it is
    /// in. A graph's plugins (`plugins: [...]`) are loaded with it; name libraries
    /// here with --plugin to list their kinds.
    Kinds {
        /// A kind to describe.
        kind: Option<String>,
        /// Load this plugin library first (a path, or a bare name searched in
        /// SHIPLAND_PLUGIN_PATH and beside this program); repeatable.
        #[arg(long = "plugin", value_name = "LIB")]
        plugins: Vec<String>,
    },
    /// FMUs (FMI 2.0 and 3.0 co-simulation): what an FMU becomes when a graph imports it.
    Fmu {
        #[command(subcommand)]
        command: fmu::FmuCommand,
    },
    /// A campaign over the operating envelope, cell by cell: capture rate (within the
    /// allowed approaches, and on the first), wave-offs and median miss per wind
    /// direction, wind speed and sea state, as a table, DIR/envelope.{csv,json} and
    /// polar figures DIR/envelope.{png,svg}.
    ///
    /// The cells are the values the campaign drew for the parameters named by
    /// --direction, --speed and --sea (see models/autoland_envelope.ron).
    Envelope(envelope::EnvelopeArgs),
    /// Hardware in the loop: a graph's ground station and vehicles in two processes
    /// joined by UDP, in lockstep (the same records as one process) or paced by the
    /// wall clock.
    ///
    /// The graph's `split: (ground: [...])` names the ground station's components;
    /// every connection across the cut is carried each base step. `hil run` starts
    /// both sides on loopback; `hil ground` and `hil vehicles` start one each (on two
    /// machines: give --listen and --peer, and the same --token).
    Hil {
        #[command(subcommand)]
        command: hil::HilCommand,
    },
}

/// The built-in kinds, and the loader for the plugin libraries graphs name.
pub(crate) fn registry() -> Registry {
    let mut r = shipland_components::registry();
    r.set_plugin_loader(std::sync::Arc::new(shipland_plugin::host::Loader::new()));
    r.set_file_kind("fmu", std::sync::Arc::new(shipland_fmi::FmuLoader));
    r
}

fn main() -> ExitCode {
    // Like other Unix tools, end quietly when the reader of our output goes away
    // (`shipland kinds | head`), instead of panicking in `println!`.
    #[cfg(unix)]
    // SAFETY: called first thing, before any other thread exists; SIG_DFL is a valid
    // disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    match dispatch(cli.command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", shipland_framework::check::shorten_words(&e.to_string()));
            ExitCode::from(2)
        }
    }
}

fn print_campaign(dir: &Path, s: &shipland_framework::campaign::output::CampaignSummary) {
    println!(
        "campaign {}: {} runs ({} stopped by an error, {} refused)",
        s.graph, s.runs, s.runs_stopped_by_error, s.runs_refused
    );
    if let Some(p) = s.stats.pools.get("impacts").filter(|p| p.members > 0) {
        let f = |x: Option<f64>| x.map_or("—".to_string(), |v| format!("{v:.3}"));
        println!(
            "  {} UAV approaches: {} crossed the net's plane, {} did not; captured {} ({})",
            p.members,
            p.included,
            p.excluded,
            p.successes,
            p.success_rate.map_or("—".into(), |r| format!("{:.1} %", 100.0 * r))
        );
        let i = &p.over_included;
        println!(
            "  over the {} that crossed: miss mean {} m, median {} m, CEP50 {} m, R95 {} m",
            i.n,
            f(i.mean),
            f(i.median),
            f(i.cep50),
            f(i.r95)
        );
        if p.excluded > 0 {
            println!(
                "  over all {} (closest approach for those that did not cross): median {} m, R95 {} m",
                p.over_all.n,
                f(p.over_all.median),
                f(p.over_all.r95)
            );
        }
    }
    println!("  {}", dir.join("runs.csv").display());
    println!("  {}", dir.join("campaign.json").display());
}

/// What an autoland run's results say in words: for each net evaluation, whether
/// the UAV landed; for each path follower, its approaches and wave-offs. A run
/// that ends without a landing says so here (its exit code stays 0: the run
/// itself went well).
fn outcome_lines(results: &BTreeMap<String, BTreeMap<String, serde_json::Value>>) -> Vec<String> {
    let mut lines = Vec::new();
    for (path, res) in results {
        let num = |k: &str| res.get(k).and_then(serde_json::Value::as_f64);
        let yes = |k: &str| res.get(k).and_then(serde_json::Value::as_bool) == Some(true);
        if res.contains_key("impact.captured") {
            let m = |x: Option<f64>| x.map_or("?".into(), |v| format!("{v:.2}"));
            lines.push(if yes("impact.captured") {
                format!(
                    "{path}: landed: captured {} m from the net's centre at t = {} s",
                    m(num("impact.error_m")),
                    m(num("impact.time_s"))
                )
            } else if yes("impact.crashed") {
                format!("{path}: NOT landed: the UAV went into the sea")
            } else if yes("impact.missed_plane") {
                format!(
                    "{path}: NOT landed: the UAV never reached the net (closest {} m)",
                    m(num("impact.closest_approach_m"))
                )
            } else {
                format!(
                    "{path}: NOT landed: it met the net's plane {} m from its centre, outside the capture region",
                    m(num("impact.error_m"))
                )
            });
        }
        if let Some(n) = num("approach.attempts") {
            let waved = num("approach.wave_offs").unwrap_or(0.0);
            let mut line = format!(
                "{path}: {n} approach{}, {waved} wave-off{}",
                plural(n, "es"),
                plural(waved, "s")
            );
            if let Some(why) = res.get("approach.wave_off_reasons").and_then(serde_json::Value::as_str) {
                line.push_str(&format!(" ({why})"));
            }
            if yes("approach.sent_away") {
                line.push_str("; sent away after the last");
            }
            lines.push(line);
        }
    }
    lines
}

fn plural(n: f64, ending: &str) -> &str {
    if n == 1.0 { "" } else { ending }
}

/// `  record: DIR/record (N samples × M signals, sha256 …)`.
fn print_record_line(r: &shipland_framework::run::RunResult) {
    let s = &r.summary;
    println!(
        "  record: {} ({} samples × {} signals, sha256 {})",
        r.dir.join("record").display(),
        s.record.samples,
        s.record.signals,
        &s.record.sha256[..16]
    );
    if let Some(log) = &s.log {
        println!(
            "  log: {} ({} lines, {} warnings, {} errors)",
            r.dir.join(&log.file).display(),
            log.lines,
            log.warnings,
            log.errors
        );
        for l in &log.first {
            eprintln!("  {l}");
        }
    }
}

fn record_path(p: &Path) -> PathBuf {
    if p.is_dir() { p.join("record") } else { p.to_path_buf() }
}

fn dispatch(cmd: Command) -> Result<ExitCode, Error> {
    match cmd {
        Command::Run {
            graph,
            out,
            seed,
            sets,
            force,
        } => {
            let model = load(&graph, &registry(), &LoadOptions::with_sets(seed, sets))?;
            if let Some(bytes) = shipland_framework::run::record_size_estimate(&model)
                && bytes > shipland_framework::run::RECORD_SIZE_LIMIT
                && !force
            {
                return Err(Error::invalid(
                    None,
                    format!(
                        "{}: its record would take up to {:.1} GB (its groups' rates up to the stop at {}); record fewer signals or at lower rates, stop sooner, or give --force",
                        graph.display(),
                        bytes as f64 / 1e9,
                        model.stop_time.unwrap_or_default()
                    ),
                ));
            }
            let dir = out.unwrap_or_else(|| Path::new("runs").join(&model.name));
            shipland_framework::output::claim_run_dir(&dir, &model.name, force)?;
            let r = run_to_dir(model, &graph, &dir, &mut |_| {})?;
            let s = &r.summary;
            println!(
                "{}: stopped at t = {} ({})",
                s.graph,
                shipland_framework::time::Time(s.stop.time_ns),
                s.stop.reason
            );
            println!(
                "  {} steps, {} component steps, {:.3} s wall ({:.1}× real time)",
                s.steps,
                s.component_steps,
                s.wall_time_s,
                s.stop.time_s / s.wall_time_s.max(1e-9)
            );
            for line in outcome_lines(&s.results) {
                println!("  {line}");
            }
            print_record_line(&r);
            for (path, res) in &s.results {
                for (k, v) in res {
                    println!("  {path}.{k} = {v}");
                }
            }
            println!("  summary: {}", r.dir.join("summary.json").display());
            if let Some(e) = &r.outcome.error {
                eprintln!("error: {}", shipland_framework::check::shorten_words(&e.to_string()));
                return Ok(ExitCode::from(1));
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Check { graph, sets } => {
            let model = load(&graph, &registry(), &LoadOptions::with_sets(None, sets))?;
            print!("{}", describe::listing(&model));
            println!("ok");
            Ok(ExitCode::SUCCESS)
        }
        Command::Graph { graph, sets } => {
            let model = load(&graph, &registry(), &LoadOptions::with_sets(None, sets))?;
            print!("{}", describe::dot(&model));
            Ok(ExitCode::SUCCESS)
        }
        Command::Compare { a, b, signals } => {
            let ra = Record::open(&record_path(&a)).map_err(|e| Error::Record(e.to_string()))?;
            let rb = Record::open(&record_path(&b)).map_err(|e| Error::Record(e.to_string()))?;
            let c = match signals {
                None => compare(&ra, &rb),
                Some(p) => {
                    let patterns: Vec<String> = p.split(',').map(|s| s.trim().to_string()).collect();
                    compare_signals(&ra, &rb, &patterns).map_err(Error::Record)?
                }
            };
            println!("{c}");
            Ok(if matches!(c, Comparison::Identical { .. }) {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            })
        }
        Command::Replay {
            part,
            from,
            prefix,
            out,
            sets,
            force,
        } => {
            let opts = shipland_framework::replay::ReplayOptions {
                prefix: prefix.clone(),
                sets,
                force,
            };
            let out = out.unwrap_or_else(|| {
                let stem = part
                    .file_stem()
                    .map_or("part".into(), |s| s.to_string_lossy().into_owned());
                Path::new("runs").join(format!("replay-{stem}"))
            });
            let replayed = shipland_framework::replay::replay(&part, &from, &out, &registry(), &opts)?;
            let r = &replayed.run;
            let s = &r.summary;
            println!(
                "replayed {} as `{}` from {}: stopped at t = {} ({})",
                part.display(),
                replayed.prefix,
                from.display(),
                shipland_framework::time::Time(s.stop.time_ns),
                s.stop.reason
            );
            print_record_line(r);
            println!(
                "  compare: shipland compare --signals '{}/*' {} {}",
                replayed.prefix,
                from.display(),
                r.dir.display()
            );
            if let Some(e) = &r.outcome.error {
                eprintln!("error: {}", shipland_framework::check::shorten_words(&e.to_string()));
                return Ok(ExitCode::from(1));
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::ExportCsv { record, signals, out } => {
            let r = Record::open(&record_path(&record)).map_err(|e| Error::Record(e.to_string()))?;
            let mut buf: Vec<u8> = Vec::new();
            export_csv(&r, signals.as_deref(), &mut buf).map_err(|e| Error::Record(e.to_string()))?;
            match out {
                Some(p) => {
                    shipland_framework::output::refuse_same_file(&p, &[&record_path(&record)], "CSV")?;
                    shipland_framework::output::write_atomic(&p, &buf)?;
                }
                None => {
                    use std::io::Write;
                    let _ = std::io::stdout().write_all(&buf);
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Plot { run, out } => {
            let out = out.unwrap_or_else(|| {
                if run.is_dir() {
                    run.clone()
                } else {
                    run.parent().map(Path::to_path_buf).unwrap_or_default()
                }
            });
            let files = plot::plot_run(&run, &out).map_err(|m| Error::invalid(None, m))?;
            for f in files {
                println!("{}", f.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Plan { problem, out, solver } => plan::run(&problem, out, solver),
        Command::Montecarlo {
            graph,
            runs,
            threads,
            seed,
            shard,
            out,
            sets,
        } => {
            let (dir, s) = campaign::montecarlo(
                &registry(),
                campaign::McArgs {
                    graph,
                    runs,
                    threads,
                    seed,
                    shard,
                    out,
                    sets,
                },
            )?;
            print_campaign(&dir, &s);
            Ok(ExitCode::SUCCESS)
        }
        Command::Merge { dirs, out } => {
            let inputs: Vec<&Path> = dirs.iter().map(PathBuf::as_path).collect();
            shipland_framework::output::refuse_same_file(&out, &inputs, "merged campaign")?;
            let s = campaign::merge(&dirs, &out)?;
            print_campaign(&out, &s);
            Ok(ExitCode::SUCCESS)
        }
        Command::Budget {
            graph,
            runs,
            threads,
            metric,
            out,
            sets,
        } => {
            let (dir, v) = campaign::budget(&registry(), &graph, runs, threads, &metric, out, &sets)?;
            println!(
                "error budget of the mean squared {metric} over {} runs (all sources on: {:.6})",
                v["runs"],
                v["mean_square_all_on"].as_f64().unwrap_or(f64::NAN)
            );
            println!("  {:<24} {:>16} {:>10}", "source off", "mean square", "share");
            for l in v["sources"].as_array().into_iter().flatten() {
                println!(
                    "  {:<24} {:>16.6} {:>9.1}%",
                    l["source"].as_str().unwrap_or(""),
                    l["mean_square_off"].as_f64().unwrap_or(f64::NAN),
                    100.0 * l["share_of_mean_square"].as_f64().unwrap_or(f64::NAN)
                );
            }
            println!("  {}", dir.join("budget.json").display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Fmu { command } => fmu::dispatch(command),
        Command::Hil { command } => hil::dispatch(command),
        Command::Envelope(a) => {
            envelope::run(&a)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Kinds { kind, plugins } => {
            let mut reg = registry();
            let here = std::env::current_dir().unwrap_or_default();
            for name in &plugins {
                let loc = shipland_framework::graph::source::Loc::whole(format!("--plugin {name}"));
                let path = reg.resolve_plugin(name, &here, &loc)?;
                reg = reg.with_plugins(&[(path, loc)])?;
            }
            match kind {
                None => {
                    // One sorted list: kinds, and the kinds made from a file.
                    let mut lines = std::collections::BTreeMap::new();
                    for name in reg.names() {
                        if let Some(k) = reg.get(name) {
                            lines.insert(name.to_string(), format!("{} ({})", k.summary(), k.origin()));
                        }
                    }
                    for (name, l) in reg.file_kinds() {
                        lines.insert(
                            name.to_string(),
                            format!("{} (built in; one kind per file)", l.summary()),
                        );
                    }
                    for (name, line) in lines {
                        println!("{name:<20} {line}");
                    }
                }
                Some(name) => {
                    let k = reg.get(&name).ok_or_else(|| Error::UnknownName {
                        loc: None,
                        message: format!(
                            "unknown kind `{name}`{}",
                            shipland_framework::registry::did_you_mean(&reg.closest(&name))
                        ),
                    })?;
                    println!("{name}: {} ({})", k.summary(), k.origin());
                    match k.schema() {
                        Ok(schema) if schema.fields.is_empty() => println!("parameters: none"),
                        Ok(schema) => print!("parameters (name, type [unit] = default, range):\n{}", schema.table()),
                        Err(e) => println!(
                            "parameters (defaults; the schema is broken: {e}):\n{}",
                            k.default_params()
                        ),
                    }
                    match describe::describe_kind(&reg, &name) {
                        Ok(text) => print!("{text}"),
                        Err(e) => println!("(ports depend on parameters: {e})"),
                    }
                }
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

//! `shipland fmu …`: FMUs seen from the command line.

use clap::Subcommand;
use shipland_framework::Error;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Subcommand)]
pub enum FmuCommand {
    /// What a graph importing this FMU gets: its standard, model, capabilities, and
    /// each variable as the input, output or parameter it becomes (name, type, unit).
    Info {
        /// The FMU file (.fmu).
        fmu: PathBuf,
    },
    /// Run an FMU alone at a fixed step and print its outputs at the end (a quick
    /// look at an FMU, and the bench against other masters).
    ///
    /// Its inputs hold their start values, or the constants given with --input.
    Run {
        /// The FMU file (.fmu).
        fmu: PathBuf,
        /// The communication step, in seconds.
        #[arg(long)]
        step: f64,
        /// The stop time, in seconds.
        #[arg(long)]
        stop: f64,
        /// A constant for a real input: `NAME=VALUE` (in the input's unit); repeatable.
        #[arg(long = "input", value_name = "NAME=VALUE")]
        inputs: Vec<String>,
        /// A parameter: `NAME=VALUE` (RON); repeatable.
        #[arg(long = "set", value_name = "NAME=VALUE")]
        sets: Vec<String>,
        /// Record every output at every step into DIR (record, summary.json).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Export a graph, or one component or subgraph of it, as a co-simulation FMU.
    ///
    /// The FMU's inputs and outputs are the part's exposed ports (every port of a
    /// component; for the whole graph its exposed outputs, or every signal it
    /// records), its parameters every parameter of its components, at the values the
    /// graph gives them. It steps as the part steps in its graph: doStep(t, h) takes
    /// h / base step steps, then its outputs are those at t + h. Its binary is the
    /// FMU runtime library beside this program (`cargo build --release` builds it).
    Export {
        /// The graph file (RON).
        graph: PathBuf,
        /// A component or subgraph of the graph, by its path (`uav`, `uav/airframe`).
        #[arg(long)]
        part: Option<String>,
        /// The FMU file to write.
        #[arg(short, long)]
        out: PathBuf,
        /// The FMI version: 2 or 3.
        #[arg(long, default_value = "3", value_parser = ["2", "3"])]
        fmi: String,
        /// The model identifier (the binary's name) [default: from the part's name].
        #[arg(long)]
        model_identifier: Option<String>,
        /// Replace OUT if it exists.
        #[arg(long)]
        force: bool,
    },
}

/// Where the FMU runtime library is: SHIPLAND_FMU_RUNTIME, else beside this program
/// (or its parent folder, for test binaries under `deps/`).
fn runtime() -> Result<PathBuf, Error> {
    let name = shipland_fmi::export::runtime_file_name();
    if let Some(p) = std::env::var_os("SHIPLAND_FMU_RUNTIME") {
        return Ok(PathBuf::from(p));
    }
    let exe = std::env::current_exe().map_err(|e| Error::invalid(None, format!("where is this program? {e}")))?;
    let dir = exe.parent().map(PathBuf::from).unwrap_or_default();
    for d in [Some(dir.clone()), dir.parent().map(PathBuf::from)]
        .into_iter()
        .flatten()
    {
        if d.join(&name).is_file() {
            return Ok(d.join(&name));
        }
    }
    Err(Error::invalid(
        None,
        format!(
            "the FMU runtime library {name} is not beside this program ({}): build it with `cargo build --release`, or name it in SHIPLAND_FMU_RUNTIME",
            dir.display()
        ),
    ))
}

pub fn dispatch(command: FmuCommand) -> Result<ExitCode, Error> {
    match command {
        FmuCommand::Info { fmu } => {
            let kind =
                shipland_fmi::load(&fmu).map_err(|m| Error::invalid(None, format!("fmu {}: {m}", fmu.display())))?;
            for line in kind.describe() {
                println!("{line}");
            }
            Ok(ExitCode::SUCCESS)
        }
        FmuCommand::Run {
            fmu,
            step,
            stop,
            inputs,
            sets,
            out,
        } => run_fmu(&fmu, step, stop, &inputs, &sets, out.as_deref()),
        FmuCommand::Export {
            graph,
            part,
            out,
            fmi,
            model_identifier,
            force,
        } => {
            if out.exists() && !force {
                return Err(Error::invalid(
                    None,
                    format!("{} exists; give --force to replace it", out.display()),
                ));
            }
            let opts = shipland_fmi::export::ExportOptions {
                part,
                fmi: if fmi == "2" {
                    shipland_fmi::md::FmiVersion::V2
                } else {
                    shipland_fmi::md::FmiVersion::V3
                },
                runtime: runtime()?,
                model_identifier,
            };
            let bytes = shipland_fmi::export::export(&graph, &crate::registry(), &opts)?;
            shipland_framework::output::write_atomic(&out, &bytes)?;
            println!(
                "wrote {} ({} bytes, FMI {fmi}.0 co-simulation)",
                out.display(),
                bytes.len()
            );
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// `shipland fmu run`: a graph of the FMU and constants for the inputs given.
fn run_fmu(
    fmu: &Path,
    step: f64,
    stop: f64,
    inputs: &[String],
    sets: &[String],
    out: Option<&Path>,
) -> Result<ExitCode, Error> {
    use shipland_framework::exec::{NoObserver, Simulation};
    use shipland_framework::graph::build::{LoadOptions, load};
    use shipland_framework::value::ValueType;
    let bad = |m: String| Error::invalid(None, m);
    if !(step > 0.0 && step.is_finite() && stop > 0.0 && stop.is_finite()) {
        return Err(bad(format!("--step {step} and --stop {stop} must be positive")));
    }
    let kind = shipland_fmi::load(fmu).map_err(|m| bad(format!("fmu {}: {m}", fmu.display())))?;
    let abs = std::fs::canonicalize(fmu).map_err(|e| bad(format!("fmu {}: {e}", fmu.display())))?;
    let rate = 1.0 / step;
    let mut components = vec![format!(
        "(name: \"fmu\", kind: \"fmu\", path: {:?}, rate_hz: {rate:?})",
        abs.display().to_string()
    )];
    let mut connections = Vec::new();
    let ports = kind.input_ports();
    for i in inputs {
        let (name, value) = i
            .split_once('=')
            .ok_or_else(|| bad(format!("--input {i}: write NAME=VALUE")))?;
        let (_, ty, unit) = ports.iter().find(|(n, _, _)| n == name).ok_or_else(|| {
            bad(format!(
                "--input {i}: the FMU has no input `{name}`{}",
                shipland_framework::registry::did_you_mean(&shipland_framework::registry::closest(
                    name,
                    ports.iter().map(|(n, _, _)| n.as_str())
                ))
            ))
        })?;
        if *ty != ValueType::F64 {
            return Err(bad(format!(
                "--input {i}: `{name}` is {ty}; --input sets real inputs only"
            )));
        }
        let v: f64 = value
            .trim()
            .parse()
            .map_err(|_| bad(format!("--input {i}: `{value}` is not a number")))?;
        components.push(format!(
            "(name: \"in_{name}\", kind: \"constant\", rate_hz: {rate:?}, params: (value: {v:?}, unit: {unit:?}))"
        ));
        connections.push(format!("\"in_{name}.y -> fmu.{name}\""));
    }
    let name = fmu
        .file_stem()
        .map_or("fmu".into(), |n| n.to_string_lossy().into_owned());
    let text = format!(
        "Graph(name: {name:?}, base_rate_hz: {rate:?}, stop: (time_s: {stop:?}),\n components: [{}],\n connections: [{}],\n record: [{}])\n",
        components.join(", "),
        connections.join(", "),
        if out.is_some() { "(signals: [\"fmu.*\"])" } else { "" }
    );
    let graph = PathBuf::from(format!("(shipland fmu run {})", fmu.display()));
    let mut mem = shipland_framework::graph::loader::MemoryLoader::new();
    mem.insert(&graph, text.into_bytes());
    let opts = LoadOptions {
        sets: sets.iter().map(|s| format!("fmu.{s}")).collect(),
        loader: Some(std::sync::Arc::new(mem)),
        ..LoadOptions::default()
    };
    let reg = crate::registry();
    let model = load(&graph, &reg, &opts)?;
    if let Some(dir) = out {
        shipland_framework::output::claim_run_dir(dir, &model.name, false)?;
        let r = shipland_framework::run::run_to_dir(model, &graph, dir, &mut |_| {})?;
        println!("{name}: stopped at t = {} ({})", r.outcome.stop_time, r.outcome.reason);
        println!("  record: {}", dir.join("record").display());
        return Ok(ExitCode::from(u8::from(r.outcome.error.is_some())));
    }
    let outputs: Vec<(String, usize)> = model
        .signals
        .iter()
        .enumerate()
        .filter(|(_, s)| s.name.starts_with("fmu."))
        .map(|(i, s)| (s.name["fmu.".len()..].to_string(), i))
        .collect();
    let mut sim = Simulation::new(model);
    let t0 = std::time::Instant::now();
    let outcome = sim.run(&mut NoObserver);
    let wall = t0.elapsed().as_secs_f64();
    if let Some(e) = outcome.error {
        println!("{name}: stopped at t = {} ({e})", outcome.stop_time);
        return Ok(ExitCode::from(1));
    }
    for (n, i) in &outputs {
        println!("{n}={}", sim.read(*i));
    }
    eprintln!(
        "{name}: {} steps to t = {} in {:.1} ms ({:.2} M steps/s)",
        outcome.steps,
        outcome.stop_time,
        wall * 1e3,
        outcome.steps as f64 / wall / 1e6
    );
    Ok(ExitCode::SUCCESS)
}

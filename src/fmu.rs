//! `shipland fmu …`: FMUs seen from the command line.

use clap::Subcommand;
use shipland_framework::Error;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Subcommand)]
pub enum FmuCommand {
    /// What a graph importing this FMU gets: its standard, model, capabilities, and
    /// each variable as the input, output or parameter it becomes (name, type, unit).
    Info {
        /// The FMU file (.fmu).
        fmu: PathBuf,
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

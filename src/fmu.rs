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
    }
}

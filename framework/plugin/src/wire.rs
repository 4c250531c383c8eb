//! The JSON messages of the calls that are not per step: a kind's description,
//! and building an instance.

use serde::{Deserialize, Serialize};
use shipland_framework::graph::build::ExternalFile;
use shipland_framework::registry::ParamsError;
use shipland_framework::schema::ParamSchema;
use std::path::PathBuf;

/// What `describe` gives for one kind.
#[derive(Serialize, Deserialize)]
pub struct KindInfo {
    pub name: String,
    pub summary: String,
    /// Its default parameters, as RON text.
    pub defaults: String,
    pub param_names: Vec<String>,
    pub schema: Result<ParamSchema, String>,
}

/// What `build` is asked: the instance's place, rate, seed and merged parameters.
#[derive(Serialize, Deserialize)]
pub struct BuildRequest {
    pub path: String,
    pub base_ns: u64,
    pub decimation: u64,
    pub master_seed: u64,
    pub index: Option<usize>,
    pub base_dir: PathBuf,
    pub params: String,
}

/// What a call said besides its outputs: reports, and lines for the run's log
/// (`take_reports` and `finish` give it).
#[derive(Serialize, Deserialize, Default)]
pub struct Said {
    pub reports: shipland_framework::component::Reports,
    pub log: Vec<(shipland_framework::component::LogLevel, String)>,
}

/// Why a kind refused to build (the framework's `KindError`, as data).
#[derive(Serialize, Deserialize)]
pub enum WireKindError {
    Params(ParamsError),
    Param { parameter: String, message: String },
    Invalid(String),
}

/// What `build` answers.
#[derive(Serialize, Deserialize)]
pub enum BuildReply {
    /// The instance is made: what it declared, the problems its builder recorded,
    /// and the files it read (for the model's fingerprint).
    Built {
        /// The [`shipland_framework::component::Declaration`] in the framework's
        /// state encoding (postcard): an
        /// input's default may be any number, and JSON holds no NaN or infinity.
        declaration: Vec<u8>,
        problems: Vec<String>,
        files: Vec<ExternalFile>,
    },
    Refused(WireKindError),
}

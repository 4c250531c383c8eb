//! What an exported FMU's runtime reads from `resources/shipland.ron`: which graph to
//! load and how, and what each value reference is.

use serde::{Deserialize, Serialize};

/// The file in `resources/` that describes the exported model.
pub const FILE: &str = "shipland.ron";

/// The exported model.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Manifest {
    /// The shipland version that wrote it.
    pub shipland: String,
    /// 2 or 3.
    pub fmi: u8,
    pub model_identifier: String,
    /// The guid (FMI 2.0) or instantiation token (FMI 3.0); instantiation checks it.
    pub token: String,
    /// What was exported: `the subgraph uav of autoland_calm.ron`.
    pub what: String,
    /// The graph to load, relative to `resources/model/`.
    pub graph: String,
    /// Where the part sat in its graph (`uav`): names and random streams as there.
    pub prefix: Option<String>,
    pub seed: u64,
    pub base_step_ns: u64,
    /// Overrides that reached the part from the graph around it, in `--set` form.
    pub sets: Vec<String>,
    /// Units of inputs that would follow the wiring (a component exported alone).
    pub input_units: std::collections::BTreeMap<String, String>,
    /// The external inputs, by name, in value-reference order.
    pub inputs: Vec<Port>,
    /// The outputs: an exposed output's name, or a signal's (`uav/airframe.position`).
    pub outputs: Vec<Port>,
    pub params: Vec<Param>,
    /// Every FMI variable, by value reference.
    pub vars: Vec<Var>,
}

/// A port's value type, as the FMU carries it.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
pub enum Ty {
    Float64,
    Int64,
    Bool,
    String,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Port {
    /// The FMI variable's name (FMI 2.0 scalars add `[k]`).
    pub name: String,
    /// The model's name for it: an external input, an exposed output or a signal.
    pub source: String,
    pub ty: Ty,
    /// Numbers it carries (3 for a `Vec3`).
    pub len: usize,
    /// `Vec3` or `Array(n)` when it is one, for the annotation.
    pub shape: Option<String>,
    pub unit: String,
    pub description: String,
    /// The field of the message `source` that this variable carries: a message
    /// port is one variable per field, named `port.field`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub field: Option<usize>,
}

/// A parameter of one component of the part.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Param {
    /// The FMI variable's name: `airframe.mass_kg` (the component inside the part,
    /// the parameter, nested fields with `.`).
    pub name: String,
    /// The component's path in the model (`uav/airframe`).
    pub component: String,
    /// The parameter (`mass_kg`, `center_filter.tau_s`).
    pub key: String,
    pub ty: Ty,
    pub len: usize,
    /// RON text of a value that is not a number, bool or string (a choice, a list):
    /// the string parameter holds the RON text.
    pub ron: bool,
    /// `(`…`)` or `[`…`]` around several numbers, as the kind writes them.
    pub brackets: (char, char),
    /// The value the part was exported with, as RON text.
    pub start: String,
    pub unit: Option<String>,
    pub description: String,
}

/// What a value reference is.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
pub enum Target {
    /// FMI 3.0's independent variable.
    Time,
    Input(usize),
    Output(usize),
    Param(usize),
}

/// One FMI variable: a whole port or parameter, or (FMI 2.0) one element of one.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
pub struct Var {
    pub vr: u32,
    pub target: Target,
    /// The element, for FMI 2.0's scalars of a vector; `None` for all of it.
    pub element: Option<usize>,
}

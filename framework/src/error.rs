//! The framework's one error type.
//!
//! Every variant names the place (a [`Loc`] in a file, a component path, a
//! `component.port`, a time) and its message says how to fix the problem. Tests
//! pin these messages.

use crate::graph::source::Loc;
use crate::time::Time;

/// `"graph.ron:3:5: "` or nothing.
fn at(loc: &Option<Loc>) -> String {
    loc.as_ref().map(|l| format!("{l}: ")).unwrap_or_default()
}

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file operation failed: which (`read`, `write`, `create`, …), on what, and
    /// the system's reason (`No space left on device`).
    #[error("{file}: cannot {op}: {source}")]
    Io {
        op: &'static str,
        file: String,
        source: std::io::Error,
    },

    #[error("{loc}: {message}")]
    Syntax { loc: Loc, message: String },

    #[error("{loc}: component {component}: unknown kind `{kind}`{hint}")]
    UnknownKind {
        loc: Loc,
        component: String,
        kind: String,
        hint: String,
    },

    #[error("{}{message}", at(.loc))]
    UnknownName { loc: Option<Loc>, message: String },

    #[error("{loc}: component {component}: unknown parameter `{parameter}`{hint}")]
    UnknownParameter {
        loc: Loc,
        component: String,
        parameter: String,
        hint: String,
    },

    #[error("{loc}: component {component}: {message}")]
    BadParameter {
        loc: Loc,
        component: String,
        message: String,
    },

    #[error("{loc}: connection {connection}: type {from} does not match {to}")]
    TypeMismatch {
        loc: Loc,
        connection: String,
        from: String,
        to: String,
    },

    #[error("{loc}: connection {connection}: unit {from} does not match {to}{hint}")]
    UnitMismatch {
        loc: Loc,
        connection: String,
        from: String,
        to: String,
        hint: String,
    },

    #[error(
        "{loc}: input {input} is connected twice: from {first} and from {second}; an input takes one source (use a `sum` block to add signals)"
    )]
    InputConnectedTwice {
        loc: Loc,
        input: String,
        first: String,
        second: String,
    },

    #[error(
        "{loc}: input {input} ({ty} [{unit}]) is not connected and has no default; connect it, e.g. `\"<component>.<output> -> {input}\"`"
    )]
    InputOpen {
        loc: Loc,
        input: String,
        ty: String,
        unit: String,
    },

    #[error("{loc}: component {component}: {message}")]
    BadRate {
        loc: Loc,
        component: String,
        message: String,
    },

    #[error(
        "{}algebraic loop through direct-feedthrough connections: {cycle}. Break it by making one block in the loop non-feedthrough (a `first_order_lag`, an `integrator` or another block whose output depends only on its state), or by delaying one signal",
        at(.loc)
    )]
    AlgebraicLoop { loc: Option<Loc>, cycle: String },

    #[error("{}cannot read {file}: {reason}", at(.loc))]
    MissingFile {
        loc: Option<Loc>,
        file: String,
        reason: String,
    },

    #[error("{loc}: subgraphs include each other: {chain}; a graph cannot contain itself")]
    SubgraphCycle { loc: Loc, chain: String },

    #[error("{}{message}", at(.loc))]
    Invalid { loc: Option<Loc>, message: String },

    #[error(
        "at t = {time}: output {port}{index} of component {component} is {value}; the run stopped here (the record up to this step is kept)"
    )]
    NonFinite {
        time: Time,
        component: String,
        port: String,
        index: String,
        value: f64,
    },

    #[error("at t = {time}: component {component}: {message}")]
    Component {
        time: Time,
        component: String,
        message: String,
    },

    #[error("{0}")]
    Record(String),
}

impl Error {
    /// The error of operation `op` on `path`, for `map_err`.
    pub fn io<'a>(op: &'static str, path: &'a std::path::Path) -> impl Fn(std::io::Error) -> Error + 'a {
        move |source| Error::Io {
            op,
            file: path.display().to_string(),
            source,
        }
    }

    pub fn invalid(loc: Option<Loc>, message: impl Into<String>) -> Error {
        Error::Invalid {
            loc,
            message: message.into(),
        }
    }
}

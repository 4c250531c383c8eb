//! The planner's one error type.
//!
//! An infeasible plan is **not** an error: [`crate::solve`] returns it with its
//! violations listed ([`crate::plan::Plan::feasible`] false). Errors are for input
//! the planner cannot work with at all.

use thiserror::Error;

/// What can go wrong before or while planning.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum PlanError {
    /// A reference function of too high a degree was asked for.
    #[error("reference function: degree {degree} exceeds the largest supported, {max}")]
    Degree {
        /// Degree asked for.
        degree: usize,
        /// Largest supported.
        max: usize,
    },
    /// Boundary conditions that do not match the basis.
    #[error(
        "reference function: {start} start, {end} end and {free} free values given; this basis needs {want_start} \
         start, {want_end} end and {want_free} free"
    )]
    BoundaryConditions {
        /// Start values given.
        start: usize,
        /// End values given.
        end: usize,
        /// Free coefficients given.
        free: usize,
        /// Start values needed.
        want_start: usize,
        /// End values needed.
        want_end: usize,
        /// Free coefficients needed.
        want_free: usize,
    },
    /// A virtual arc that is not positive.
    #[error("reference function: arc length τf = {tau_f} must be positive and finite")]
    ArcLength {
        /// The arc's end given.
        tau_f: f64,
    },
    /// The problem file is not valid RON for a [`crate::problem::Problem`].
    #[error("{file}:{line}:{column}: {message}")]
    Syntax {
        /// File name as given.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser says.
        message: String,
    },
    /// The problem file could not be read.
    #[error("{file}: cannot read the problem file: {message}")]
    Io {
        /// File name as given.
        file: String,
        /// The system's message.
        message: String,
    },
    /// A parameter of the problem out of its range, or inconsistent with another.
    #[error("problem: {field}: {message}")]
    Invalid {
        /// The parameter's path in the problem, e.g. `uavs[2].airspeed_mps`.
        field: String,
        /// What is wrong and how to fix it.
        message: String,
    },
    /// The plan could not be written as JSON.
    #[error("plan: cannot write JSON: {0}")]
    Json(String),
}

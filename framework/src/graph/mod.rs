//! Graphs: define, read, flatten, check and schedule.
//!
//! [`def`] is a graph as data, built in code or read from a file; [`mod@file`] is the RON
//! schema of a graph file; [`loader`] is where files come from; [`flatten`] turns a
//! graph and its subgraphs into leaf components and connections; [`params`]
//! assembles each leaf's parameter text; [`build`] instantiates the leaves, checks
//! every connection and orders the tick; [`split`] cuts a graph into the two sides
//! of a run in two processes.
pub mod build;
pub mod def;
pub mod describe;
pub mod file;
pub mod flatten;
pub mod loader;
pub mod params;
pub mod source;
pub mod split;

//! shipland's co-simulation core: typed multi-rate components wired into a
//! dataflow graph read from RON, run by a deterministic scheduler, recorded and
//! compared bit for bit. It knows nothing of aircraft or ships.
//!
//! Modules, in the order a run uses them: [`registry`] (kinds by name) →
//! [`graph`] (read, flatten and check a graph file; schedule it) → [`exec`] (run it)
//! → [`record`] (write, read, compare, export). [`component`] is the interface every
//! block implements; [`value`], [`time`], [`rng`], [`math`] and [`state`] are its
//! vocabulary.

#![forbid(unsafe_code)]
#![expect(
    clippy::result_large_err,
    reason = "an Error is built once, when a load or run fails; it carries names and places by value so that its message needs nothing else"
)]

pub mod campaign;
pub mod check;
pub mod component;
pub mod error;
pub mod exec;
pub mod harness;
pub mod math;
pub mod output;
pub mod record;
pub mod registry;
pub mod remote;
pub mod replay;
pub mod rng;
pub mod run;
pub mod schema;
pub mod standalone;
pub mod state;
pub mod time;
pub mod unit;
pub mod value;

pub mod graph;

pub use error::Error;

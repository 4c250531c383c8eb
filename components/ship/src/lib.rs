//! shipland ship models: a ship under way in a seaway, and the recovery net on
//! its deck.
//!
//! One kind, [`ship::Ship`] (`ship`), built from files of one idea each, in the
//! order a build uses them:
//! [`spectrum`] (the sea's variance density S(ω)) → [`seaway`] (a random sea
//! synthesised from it, fixed in {U}) → [`rao`] (the hull's heave, roll and pitch
//! per metre of wave) → [`response`] (the motions as sums over the seaway, and
//! their theoretical statistics) → [`phasor`] (stepping those sums cheaply) →
//! [`frame`] (the deck's attitude) → [`net`] (the net's points on the deck).
//! [`ship::theoretical_moments`] gives the variances a record should have, for
//! tests and documentation.
//!
//! Parameters: the defaults are `models/ships/frigate.ron` (calm water); the sea
//! states `models/environment/sea_state_*.ron` replace its `sea` field when given
//! as a component's `params_file`.

#![forbid(unsafe_code)]
pub mod frame;
pub mod net;
pub mod phasor;
pub mod quadrature;
pub mod rao;
pub mod response;
pub mod seaway;
pub mod ship;
pub mod spectrum;

pub use ship::{Ship, ShipParams, theoretical_moments};

use shipland_framework::registry::Registry;

/// Registers this crate's kinds (`ship`).
pub fn register(registry: &mut Registry) {
    registry.register::<Ship>();
}

/// A registry holding just this crate's kinds, for tests and doc examples.
///
/// ```
/// assert!(shipland_ship::registry().get("ship").is_some());
/// ```
pub fn registry() -> Registry {
    let mut r = Registry::new();
    register(&mut r);
    r
}

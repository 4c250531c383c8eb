//! shipland aircraft models: the point-mass airframe of the paper's eq. 1, its
//! engine, and a Piccolo-like autopilot, for a small UAV of the ACR Silver Fox class.
//!
//! - [`point_mass`]: kind `point_mass_aircraft` (100 Hz): states x, y, z, V, γ, μ, m;
//!   aerodynamic forces from the air-relative velocity, inertial momentum in wind.
//! - [`engine`]: kind `engine` (100 Hz): first-order spool lag, thrust, fuel flow,
//!   engine cut.
//! - [`autopilot`]: kind `autopilot` (50 Hz): turn-rate, climb-rate (or pitch-rate)
//!   and airspeed loops with their limits, lost-link behaviour.
//! - [`aero`]: the polar, the lift limit and the ISA atmosphere they share;
//!   [`trim`]: steady level flight, turns and glides, and the shipped parameter files.
//!
//! A typical wiring: autopilot.{phi, n_z} → aircraft, autopilot.delta_t → engine,
//! engine.{thrust, fuel_flow} → aircraft, aircraft.{airspeed, gamma, position} →
//! autopilot. The aircraft's and the engine's outputs are their state, so none of
//! these loops is algebraic.
//!
//! Use: [`register`] adds the kinds to a registry (the workspace's
//! `register_all` calls it); [`registry`] holds just these kinds, for tests and doc
//! examples.

#![forbid(unsafe_code)]
pub mod aero;
pub mod autopilot;
pub mod engine;
pub mod point_mass;
pub mod trim;
pub mod vehicle;

use shipland_framework::registry::Registry;

/// Registers this crate's kinds.
pub fn register(registry: &mut Registry) {
    registry
        .register::<point_mass::PointMassAircraft>()
        .register::<engine::Engine>()
        .register::<autopilot::Autopilot>();
}

/// A registry holding this crate's kinds only.
///
/// ```
/// let registry = shipland_aircraft::registry();
/// let names: Vec<&str> = registry.names().collect();
/// assert_eq!(names, ["autopilot", "engine", "point_mass_aircraft"]);
/// ```
pub fn registry() -> Registry {
    let mut r = Registry::new();
    register(&mut r);
    r
}

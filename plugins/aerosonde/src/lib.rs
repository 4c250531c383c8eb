//! shipland's second UAV: the Aerosonde with six degrees of freedom and its
//! successive-loop-closure autopilot, from Beard & McLain, *Small Unmanned Aircraft:
//! Theory and Practice* (Princeton, 2012), chapters 3–6 and appendix E.
//!
//! - [`airframe`]: kind `aerosonde_airframe` (100 Hz): the rigid body (position,
//!   quaternion attitude, body velocity and rates), the forces and moments of
//!   chapter 4, servos with lag, rate and deflection limits, the engine, the stall flag.
//! - [`autopilot`]: kind `aerosonde_autopilot` (100 Hz): roll, yaw damper, pitch,
//!   climb rate and airspeed loops (chapter 6) behind the commands the point-mass
//!   autopilot takes (turn rate, climb rate, airspeed, `cmd_seq`, engine cut), with its
//!   lost-link behaviour.
//!
//! A typical wiring (`models/uav/aerosonde_uav.ron`): autopilot.{delta_e, delta_a,
//! delta_r, delta_t} → airframe, airframe.{airspeed, euler, body_rates, alpha,
//! velocity, position, surfaces, throttle} → autopilot. The airframe's outputs are its
//! state, so the loop is not algebraic.
//!
//! Use: `plugins/aerosonde/plugin` exports the two kinds as the plugin library
//! `libshipland_aerosonde_plugin.so` (built by `cargo build --release`), which
//! `models/uav/aerosonde_uav.ron` names. Linked into a program instead, [`link`]
//! makes graphs that name that plugin find its kinds, and [`register`] adds them to
//! a registry.

#![forbid(unsafe_code)]
pub mod airframe;
pub mod autopilot;
mod forces;
pub mod params;
mod rigid_body;
mod trim;

#[cfg(test)]
mod tests;

use shipland_framework::registry::Registry;

/// Registers `aerosonde_airframe` and `aerosonde_autopilot`.
///
/// ```
/// let mut registry = shipland_framework::registry::Registry::new();
/// shipland_aerosonde::register(&mut registry);
/// let names: Vec<&str> = registry.names().collect();
/// assert_eq!(names, ["aerosonde_airframe", "aerosonde_autopilot"]);
/// ```
pub fn register(registry: &mut Registry) {
    registry
        .register::<airframe::AerosondeAirframe>()
        .register::<autopilot::AerosondeAutopilot>();
}

/// Links this crate into a registry as the plugin `shipland_aerosonde_plugin`, so that graphs
/// naming it (`plugins: ["shipland_aerosonde_plugin"]`) find its kinds without a library:
/// for tests, and programs built with the crate.
pub fn link(registry: &mut Registry) {
    registry.link_plugin("shipland_aerosonde_plugin", register);
}

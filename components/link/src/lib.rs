//! shipland's radio link between a ground station and its UAVs (the Piccolo
//! autopilot's link: Cloud Cap Technology, *Piccolo System User's Guide*, and the
//! architecture of Kaminer et al., *Cooperative Control of Small UAVs for Naval
//! Applications*, fig. 11: the path-following controllers run on the ground
//! station and talk to each UAV's autopilot over the radio).
//!
//! - [`codec`]: Piccolo-like frames, and a streaming decoder that resynchronises
//!   after garbage, counts what it drops and never panics.
//! - [`payload`]: commands (up) and telemetry (down).
//! - [`channel`] (kind `radio_channel`): one shared half-duplex channel: time on
//!   air at its bit rate, latency with jitter, seeded loss and corruption.
//! - [`ground`] (kind `ground_link`, one per UAV) and [`air`] (kind `air_link`, on
//!   each UAV): the two ends, turning signals into frames and frames into signals.
//! - [`mux`] (kind `packet_mux`): several ground-side ends onto the one modem.
//!
//! In a graph, the ground station's blocks and the UAV's talk only through
//! `ground_link → radio_channel → air_link` and back; the channel holds every
//! frame for at least its time on air, so the link is never an algebraic loop.

#![forbid(unsafe_code)]
pub mod air;
pub mod channel;
pub mod codec;
mod end;
pub mod ground;
pub mod mux;
pub mod payload;

pub use air::{AirLink, AirLinkParams};
pub use channel::{RadioChannel, RadioChannelParams};
pub use ground::{GroundLink, GroundLinkParams};
pub use mux::{PacketMux, PacketMuxParams};

use shipland_framework::registry::Registry;

/// Registers this crate's kinds: `air_link`, `ground_link`, `packet_mux`,
/// `radio_channel`.
pub fn register(registry: &mut Registry) {
    registry
        .register::<AirLink>()
        .register::<GroundLink>()
        .register::<PacketMux>()
        .register::<RadioChannel>();
}

/// A registry holding only this crate's kinds.
pub fn registry() -> Registry {
    let mut r = Registry::new();
    register(&mut r);
    r
}

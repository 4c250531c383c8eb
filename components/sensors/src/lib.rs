//! shipland's sensor models: the DGPS receivers of the UAVs and the net, their
//! shared common-mode error, and the barometric altimeters.
//!
//! - [`gauss_markov`]: the first-order Gauss–Markov process, updated exactly for
//!   any step, that every slowly wandering error here is made of.
//! - [`gps_error_source`] (kind `gps_error_source`, one per fleet): the error every
//!   receiver using the same differential corrections shares.
//! - [`dgps_receiver`] (kind `dgps_receiver`, one per UAV and two at the net's
//!   corners): truth + common-mode + own error, measured at 5 Hz and published
//!   0.12 s later.
//! - [`barometer`] (kind `barometer`, on every UAV and in the net).
//!
//! Use: the workspace calls [`register`] once with its registry; [`registry`] is a
//! registry with only these kinds, for tests and doc examples. Every kind's
//! defaults are its parameter file under `models/sensors/`, each number with its
//! source. Every random draw comes from the block's own named streams
//! (`Builder::rng`), kept in its saved state: one stream per error part, so that
//! switching one part off (σ = 0) leaves the others' sequences unchanged.

#![forbid(unsafe_code)]
pub mod ahrs;
pub mod barometer;
pub mod dgps_receiver;
pub mod gauss_markov;
pub mod gps_error_source;
pub mod pitot;

pub use ahrs::{Ahrs, AhrsParams};
pub use barometer::{Barometer, BarometerParams};
pub use dgps_receiver::{DgpsReceiver, DgpsReceiverParams};
pub use gauss_markov::{GaussMarkov, GmStep};
pub use gps_error_source::{GpsErrorSource, GpsErrorSourceParams};
pub use pitot::{Pitot, PitotParams};

use shipland_framework::component::Vec3;
use shipland_framework::harness::Harness;
use shipland_framework::registry::Registry;

/// Registers this crate's kinds: `barometer`, `dgps_receiver`, `gps_error_source`.
pub fn register(registry: &mut Registry) {
    registry
        .register::<Ahrs>()
        .register::<Barometer>()
        .register::<DgpsReceiver>()
        .register::<GpsErrorSource>()
        .register::<Pitot>();
}

/// A registry holding only this crate's kinds.
///
/// ```
/// let registry = shipland_sensors::registry();
/// let names: Vec<&str> = registry.names().collect();
/// assert_eq!(names, ["ahrs", "barometer", "dgps_receiver", "gps_error_source", "pitot"]);
/// ```
pub fn registry() -> Registry {
    let mut r = Registry::new();
    register(&mut r);
    r
}

/// Output `port` of a bench as a `Vec3` (for examples and tests).
pub fn vec3(h: &Harness, port: &str) -> Result<Vec3, String> {
    h.vec3(port)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_parameter_file_parses_into_its_params() {
        use shipland_framework::registry::Kind;
        fn parses<K: Kind>() {
            let text = K::defaults();
            if let Err(e) = ron::from_str::<K::Params>(&text) {
                panic!("{}: {e}", K::NAME);
            }
        }
        parses::<Barometer>();
        parses::<DgpsReceiver>();
        parses::<GpsErrorSource>();
        // The numbers the files hold, each with its source there (a typo would
        // shift every result, so pin them).
        let d: DgpsReceiverParams = ron::from_str(&DgpsReceiver::defaults()).unwrap();
        assert_eq!(
            (
                d.measurement_rate_hz,
                d.latency_s,
                d.receiver_horizontal_sigma_m,
                d.receiver_vertical_sigma_m
            ),
            (5.0, 0.12, 0.8, 2.5)
        );
        assert_eq!(
            (d.receiver_tau_s, d.white_horizontal_sigma_m, d.white_vertical_sigma_m),
            (60.0, 0.3, 0.6)
        );
        let c: GpsErrorSourceParams = ron::from_str(&GpsErrorSource::defaults()).unwrap();
        assert_eq!((c.horizontal_sigma_m, c.vertical_sigma_m, c.tau_s), (0.5, 1.5, 1100.0));
        let b: BarometerParams = ron::from_str(&Barometer::defaults()).unwrap();
        assert_eq!(
            (b.bias_sigma_m, b.drift_sigma_m, b.drift_tau_s, b.noise_sigma_m),
            (0.55, 0.3, 300.0, 0.3)
        );
    }

    #[test]
    fn every_kind_builds_from_its_defaults_and_restores_its_state() {
        let reg = registry();
        for kind in ["ahrs", "barometer", "dgps_receiver", "gps_error_source", "pitot"] {
            let mut h = Harness::new(&reg, kind, "()", 100.0).unwrap_or_else(|e| panic!("{kind}: {e}"));
            for _ in 0..30 {
                h.step().unwrap();
            }
            let saved = h.save_state().unwrap();
            // A restored block resumes at the same time (in a graph the run's clock
            // is restored with it), so bring the second bench to t = 0.3 s first.
            let mut again = Harness::new(&reg, kind, "()", 100.0).unwrap();
            for _ in 0..30 {
                again.step().unwrap();
            }
            again.load_state(&saved).unwrap_or_else(|e| panic!("{kind}: {e}"));
            assert_eq!(again.save_state().unwrap(), saved, "{kind}");
            for _ in 0..30 {
                h.step().unwrap();
                again.step().unwrap();
                for o in &h.declaration().outputs {
                    assert_eq!(
                        h.output(&o.name).unwrap(),
                        again.output(&o.name).unwrap(),
                        "{kind}.{}",
                        o.name
                    );
                }
            }
            let mut extra = saved.clone();
            extra.push(0);
            assert!(h.load_state(&extra).is_err(), "{kind} accepted trailing bytes");
            let err = Harness::new(&reg, kind, "(no_such_param: 1.0)", 100.0).err().unwrap();
            assert_eq!(err, "unknown parameter `no_such_param`", "{kind}");
        }
    }
}

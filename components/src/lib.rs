//! shipland's built-in components.
//!
//! [`generic`] holds the blocks any graph can use: sources (`constant`, `step`,
//! `sine`, `gaussian_noise`), signal blocks (`gain`, `sum`, `unit_convert`, `split_vec3`,
//! `join_vec3`), dynamics
//! (`first_order_lag`, `integrator`) and the `probe` sink.
//!
//! Use: [`register_all`] adds every kind to a registry (the CLI does this once,
//! before reading a graph); [`registry`] is a registry holding just the built-ins,
//! for tests and doc examples.

#![forbid(unsafe_code)]
pub mod generic;

/// The README's Rust examples, compiled and run as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../../README.md")]
struct ReadmeDoctests;

use shipland_framework::registry::Registry;

/// Registers every built-in kind in `registry` (replacing kinds of the same name).
pub fn register_all(registry: &mut Registry) {
    generic::register(registry);
    shipland_aircraft::register(registry);
    shipland_ship::register(registry);
    shipland_wind::register(registry);
    shipland_sensors::register(registry);
    shipland_link::register(registry);
    shipland_planner::register(registry);
    shipland_guidance::register(registry);
}

/// A registry holding every built-in kind.
///
/// ```
/// let registry = shipland_components::registry();
/// assert!(registry.get("first_order_lag").is_some());
/// ```
pub fn registry() -> Registry {
    let mut r = Registry::new();
    register_all(&mut r);
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use shipland_framework::harness::Harness;

    const KINDS: [&str; 12] = [
        "constant",
        "first_order_lag",
        "gain",
        "gaussian_noise",
        "integrator",
        "join_vec3",
        "probe",
        "sine",
        "split_vec3",
        "step",
        "sum",
        "unit_convert",
    ];

    #[test]
    fn every_generic_kind_is_registered_under_its_name() {
        let mut reg = Registry::new();
        generic::register(&mut reg);
        let names: Vec<&str> = reg.names().collect();
        assert_eq!(names, KINDS);
        // And the full registry holds them too, beside the model kinds.
        let all = registry();
        assert!(KINDS.iter().all(|k| all.get(k).is_some()));
    }

    #[test]
    fn every_kind_builds_from_empty_and_from_its_printed_defaults() {
        let reg = registry();
        for kind in KINDS {
            Harness::new(&reg, kind, "()", 100.0).unwrap_or_else(|e| panic!("{kind} from (): {e}"));
            let defaults = reg.get(kind).unwrap().default_params();
            Harness::new(&reg, kind, &defaults, 100.0).unwrap_or_else(|e| panic!("{kind} from {defaults}: {e}"));
        }
    }

    /// Every registered kind, generic and model: its schema reads, names each default,
    /// describes each parameter, gives units that parse and ranges that hold its own
    /// defaults.
    #[test]
    fn every_kind_has_a_schema_whose_defaults_are_in_range() {
        let reg = registry();
        let kinds: Vec<&str> = reg.names().collect();
        assert!(
            kinds.len() > KINDS.len(),
            "the model kinds are registered too: {kinds:?}"
        );
        for kind in kinds {
            let k = reg.get(kind).unwrap();
            let schema = k.schema().unwrap_or_else(|e| panic!("{kind}: {e}"));
            for f in &schema.fields {
                if let Some(u) = &f.unit {
                    shipland_framework::unit::Unit::parse(u).unwrap_or_else(|e| panic!("{kind}.{}: {e}", f.name));
                }
                assert!(f.default.is_some(), "{kind}.{} has no default", f.name);
                assert!(!f.description.trim().is_empty(), "{kind}.{} has no description", f.name);
            }
            // The defaults build (so they pass the range checks).
            let mut b = shipland_framework::component::Builder::new(
                "x",
                shipland_framework::time::fit_rate(100.0, 10_000_000).unwrap(),
                0,
                None,
                std::path::Path::new("."),
            );
            if let Err(e) = k.build(&k.default_params(), &mut b) {
                panic!("{kind}: its defaults are refused: {e:?}");
            }
        }
    }

    #[test]
    fn every_kind_refuses_an_unknown_parameter() {
        let reg = registry();
        for kind in KINDS {
            let err = Harness::new(&reg, kind, "(no_such_param: 1.0)", 100.0)
                .err()
                .unwrap_or_else(|| panic!("{kind} accepted an unknown parameter"));
            assert_eq!(err, "unknown parameter `no_such_param`", "{kind}");
        }
    }

    #[test]
    fn every_kind_restores_its_own_saved_state() {
        let reg = registry();
        for kind in KINDS {
            let mut h = Harness::new(&reg, kind, "()", 100.0).unwrap();
            h.step().unwrap();
            let saved = h.save_state().unwrap();
            h.load_state(&saved).unwrap_or_else(|e| panic!("{kind}: {e}"));
            assert_eq!(h.save_state().unwrap(), saved, "{kind}");
            let mut extra = saved.clone();
            extra.push(0);
            assert!(h.load_state(&extra).is_err(), "{kind} accepted trailing bytes");
        }
    }
}

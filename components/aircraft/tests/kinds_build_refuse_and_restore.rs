//! Every kind of the crate: registered under its name with its default rate, builds
//! from its shipped parameter file alone, refuses an unknown parameter by name, and
//! restores its own saved state (and refuses trailing bytes).

use shipland_framework::harness::Harness;

const KINDS: [(&str, f64); 3] = [("autopilot", 50.0), ("engine", 100.0), ("point_mass_aircraft", 100.0)];

#[test]
fn every_kind_is_registered_with_its_default_rate() {
    let reg = shipland_aircraft::registry();
    let names: Vec<&str> = reg.names().collect();
    assert_eq!(names, KINDS.map(|k| k.0));
    for (kind, rate) in KINDS {
        let k = reg.get(kind).unwrap();
        assert_eq!(k.default_rate_hz(&k.default_params()), Some(rate), "{kind}");
    }
}

#[test]
fn every_kind_builds_from_its_shipped_file_and_from_empty() {
    let reg = shipland_aircraft::registry();
    for (kind, rate) in KINDS {
        Harness::new(&reg, kind, "()", rate).unwrap_or_else(|e| panic!("{kind} from (): {e}"));
        let defaults = reg.get(kind).unwrap().default_params();
        Harness::new(&reg, kind, &defaults, rate).unwrap_or_else(|e| panic!("{kind} from its file: {e}"));
    }
}

#[test]
fn every_kind_refuses_an_unknown_parameter() {
    let reg = shipland_aircraft::registry();
    for (kind, rate) in KINDS {
        let err = Harness::new(&reg, kind, "(no_such_param: 1.0)", rate).err().unwrap();
        assert_eq!(err, "unknown parameter `no_such_param`", "{kind}");
    }
}

#[test]
fn every_kind_restores_its_own_saved_state() {
    let reg = shipland_aircraft::registry();
    for (kind, rate) in KINDS {
        let mut h = Harness::new(&reg, kind, "()", rate).unwrap();
        if kind != "engine" {
            h.set_input("airspeed", shipland_framework::value::Value::F64(25.0))
                .ok();
            h.set_input("n_z", shipland_framework::value::Value::F64(1.0)).ok();
        }
        h.step().unwrap();
        let saved = h.save_state().unwrap();
        h.load_state(&saved).unwrap_or_else(|e| panic!("{kind}: {e}"));
        assert_eq!(h.save_state().unwrap(), saved, "{kind}");
        let mut extra = saved.clone();
        extra.push(0);
        assert!(h.load_state(&extra).is_err(), "{kind} accepted trailing bytes");
    }
}

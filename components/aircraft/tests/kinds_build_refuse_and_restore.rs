//! Every kind of the crate: registered under its name with its default rate, builds
//! from its shipped parameter file alone, refuses an unknown parameter by name and
//! a value outside the model's range, and restores its own saved state (and refuses
//! trailing bytes).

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

/// Values an adversarial review found to crash or panic a simulation (a NaN in the
/// lift's clamp, an overflow of the drag or the speed): each is refused when the
/// kind is built, naming its rule and what it is.
#[test]
fn values_that_would_break_the_model_are_refused_at_build() {
    let reg = shipland_aircraft::registry();
    let cases = [
        (
            "point_mass_aircraft",
            "(k_induced: 1e308)",
            "k_induced must be within [0, 1] (got 1e308); induced-drag factor k of the polar C_D = C_D0 + k C_L²",
        ),
        (
            "point_mass_aircraft",
            "(airspeed_mps: 1e80)",
            "airspeed_mps must be within [1, 150] m/s (got 1e80); airspeed at t = 0",
        ),
        (
            "point_mass_aircraft",
            "(mass_kg: 1e-320)",
            "mass_kg must be within [0.01, 1000] kg (got 1e-320); mass at t = 0, airframe and fuel",
        ),
        (
            "point_mass_aircraft",
            "(cd0: 1e308)",
            "cd0 must be within [0, 1] (got 1e308); zero-lift drag coefficient C_D0",
        ),
        (
            "engine",
            "(thrust_max_n: 1e308)",
            "thrust_max_n must be within (0, 20000] N (got 1e308); thrust at full throttle and full shaft speed",
        ),
    ];
    for (kind, params, want) in cases {
        let rate = KINDS.iter().find(|k| k.0 == kind).unwrap().1;
        let err = Harness::new(&reg, kind, params, rate).err();
        assert_eq!(err.as_deref(), Some(want), "{kind} {params}");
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
        } else {
            h.set_input("trim_thrust", shipland_framework::value::Value::F64(9.5))
                .unwrap();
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

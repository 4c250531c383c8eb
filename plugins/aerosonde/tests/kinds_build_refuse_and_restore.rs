//! Every kind of the crate: registered under its name with its default rate, builds
//! from its shipped parameter file alone, refuses an unknown parameter by name and
//! values outside the model's range or that break it, and restores its own saved
//! state (and refuses trailing bytes).

use shipland_framework::harness::Harness;
use shipland_framework::registry::Registry;
use shipland_framework::value::Value;

const KINDS: [(&str, f64); 2] = [("aerosonde_airframe", 100.0), ("aerosonde_autopilot", 100.0)];

fn registry() -> Registry {
    let mut r = Registry::new();
    shipland_aerosonde::register(&mut r);
    shipland_aerosonde::link(&mut r);
    r
}

#[test]
fn every_kind_is_registered_with_its_default_rate() {
    let reg = registry();
    let names: Vec<&str> = reg.names().collect();
    assert_eq!(names, KINDS.map(|k| k.0));
    for (kind, rate) in KINDS {
        let k = reg.get(kind).unwrap();
        assert_eq!(k.default_rate_hz(&k.default_params()), Some(rate), "{kind}");
        // Every parameter has a description, and every number a range or none.
        let schema = k.schema().unwrap();
        assert!(!schema.fields.is_empty(), "{kind}");
        for f in &schema.fields {
            assert!(!f.description.is_empty(), "{kind}: {} has no description", f.name);
        }
    }
}

#[test]
fn every_kind_builds_from_its_shipped_file_and_from_empty() {
    let reg = registry();
    for (kind, rate) in KINDS {
        Harness::new(&reg, kind, "()", rate).unwrap_or_else(|e| panic!("{kind} from (): {e}"));
        let defaults = reg.get(kind).unwrap().default_params();
        Harness::new(&reg, kind, &defaults, rate).unwrap_or_else(|e| panic!("{kind} from its file: {e}"));
    }
}

#[test]
fn every_kind_refuses_an_unknown_parameter() {
    let reg = registry();
    for (kind, rate) in KINDS {
        let err = Harness::new(&reg, kind, "(no_such_param: 1.0)", rate).err().unwrap();
        assert_eq!(err, "unknown parameter `no_such_param`", "{kind}");
    }
    let err = Harness::new(&reg, "aerosonde_airframe", "(mass: 13.5)", 100.0)
        .err()
        .unwrap();
    assert_eq!(err, "unknown parameter `mass`; did you mean `mass_kg`?");
}

#[test]
fn values_that_would_break_the_model_are_refused_at_build() {
    let reg = registry();
    let cases = [
        (
            "aerosonde_airframe",
            "(mass_kg: 1e-320)",
            "mass_kg must be within [0.01, 1000] kg (got 1e-320); mass m",
        ),
        (
            "aerosonde_airframe",
            "(alpha_max_deg: 90.0)",
            "alpha_max_deg must be within [1, 40] deg (got 90); largest angle of attack of the model's validity",
        ),
        (
            "aerosonde_airframe",
            "(jxz_kg_m2: 2.0)",
            "jx_kg_m2 · jz_kg_m2 − jxz_kg_m2² must be positive (got 0.8244 · 1.759 − 2² = -2.5498804): the inertia \
             tensor of a rigid body is positive definite",
        ),
        (
            "aerosonde_airframe",
            "(airspeed_mps: 15.0)",
            "airspeed_mps 15, gamma_deg 0: no trim at 15 m/s and γ 0.0°: it needs α beyond alpha_max_deg (15°); the \
             stall speed at 100 m is 17.52 m/s, so fly faster",
        ),
        (
            "aerosonde_autopilot",
            "(theta_min_deg: 30.0)",
            "theta_min_deg (30) must be below theta_max_deg (25); swap them or widen the range",
        ),
        (
            "aerosonde_autopilot",
            "(airspeed_ki_per_m: 0.0)",
            "airspeed_ki_per_m must be within (0, 10] 1/m (got 0); integral gain k_iV of the airspeed loop, İ_V = k_iV \
             (V_r − V), positive",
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
    let reg = registry();
    for (kind, rate) in KINDS {
        let mut h = Harness::new(&reg, kind, "()", rate).unwrap();
        if kind == "aerosonde_autopilot" {
            h.set_input("airspeed", Value::F64(25.0)).unwrap();
            h.set_input("position", Value::Vec3([0.0, 0.0, 100.0])).unwrap();
        }
        for _ in 0..10 {
            h.step().unwrap();
        }
        let saved = h.save_state().unwrap();
        h.load_state(&saved).unwrap_or_else(|e| panic!("{kind}: {e}"));
        assert_eq!(h.save_state().unwrap(), saved, "{kind}");
        let mut extra = saved.clone();
        extra.push(0);
        assert!(h.load_state(&extra).is_err(), "{kind} accepted trailing bytes");
    }
}

#[test]
fn a_restored_airframe_resumes_bit_for_bit() {
    let reg = registry();
    let set = |h: &mut Harness| {
        h.set_input("delta_a", Value::F64(0.02)).unwrap();
        h.set_input("delta_t", Value::F64(0.5)).unwrap();
        h.set_input("wind", Value::Vec3([1.0, 2.0, 0.5])).unwrap();
    };
    let mut a = Harness::new(&reg, "aerosonde_airframe", "()", 100.0).unwrap();
    set(&mut a);
    for _ in 0..37 {
        a.step().unwrap();
    }
    let mut b = Harness::new(&reg, "aerosonde_airframe", "()", 100.0).unwrap();
    b.load_state(&a.save_state().unwrap()).unwrap();
    set(&mut b);
    for _ in 0..50 {
        a.step().unwrap();
        b.step().unwrap();
    }
    assert_eq!(a.component_state().unwrap(), b.component_state().unwrap());
    assert_eq!(a.vec3("euler").unwrap(), b.vec3("euler").unwrap());
}

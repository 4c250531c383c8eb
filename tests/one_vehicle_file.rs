//! One vehicle file that every consumer reads (`models/vehicles/silver_fox.ron`):
//! the airframe, the engine and the autopilot of the UAV subgraph each take their
//! section of it, the autopilot's model of the aircraft the airframe's and the
//! engine's numbers; the engine starts at the trim of whatever initial flight the
//! scenario gives; another airframe is one file and one line of the include
//! (`files: {"vehicle": …}`); and every way of naming a section wrongly is refused
//! at its place.

mod common;
use common::*;

use shipland_framework::exec::Simulation;
use shipland_framework::graph::build::{LoadOptions, Model, load};
use shipland_framework::value::Value;
use std::path::Path;

fn model(path: &Path) -> Result<Model, String> {
    load(path, &registry(), &LoadOptions::default()).map_err(|e| e.to_string())
}

fn refused(path: &Path) -> String {
    match model(path) {
        Ok(_) => panic!("{} loads", path.display()),
        Err(e) => e,
    }
}

/// `field` (a number) of the merged parameters of block `path`.
fn param(m: &Model, path: &str, field: &str) -> f64 {
    let p = &m.blocks[m.block(path).unwrap_or_else(|| panic!("no block {path}"))].params;
    let at = p
        .find(&format!("{field}:"))
        .unwrap_or_else(|| panic!("no {field} in {p}"));
    let rest = &p[at + field.len() + 1..];
    let end = rest.find([',', ')']).unwrap();
    rest[..end]
        .trim()
        .parse()
        .unwrap_or_else(|e| panic!("{field}: {e} in {p}"))
}

/// The first output of the scenario: the engine's thrust at t = 0.
fn thrust_at_start(m: Model) -> f64 {
    let i = m.signal("uav/engine.thrust").unwrap();
    let mut sim = Simulation::new(m);
    sim.output().unwrap();
    match sim.read(i) {
        Value::F64(t) => *t,
        v => panic!("{v:?}"),
    }
}

#[test]
fn the_uav_reads_its_one_file_and_starts_trimmed_at_the_scenarios_conditions() {
    let m = model(&root().join("models/autoland_calm.ron")).unwrap();
    let v = shipland_aircraft::vehicle::Vehicle::silver_fox().unwrap();
    assert_eq!(param(&m, "uav/airframe", "mass_kg"), v.airframe.mass_kg);
    assert_eq!(param(&m, "uav/engine", "thrust_max_n"), v.engine.thrust_max_n);
    // The autopilot's model: the airframe's and the engine's numbers.
    let ap = &m.blocks[m.block("uav/autopilot").unwrap()].params;
    let model = &ap[ap.find("model:").unwrap()..];
    for (field, want) in [
        ("mass_kg", v.airframe.mass_kg),
        ("wing_area_m2", v.airframe.wing_area_m2),
        ("cd0", v.airframe.cd0),
        ("k_induced", v.airframe.k_induced),
        ("thrust_max_n", v.engine.thrust_max_n),
    ] {
        assert!(
            model.contains(&format!("{field}: {want:?}")),
            "{field} {want} in {model}"
        );
    }
    // The engine starts at the drag of the scenario's initial flight (20 m/s at
    // 109 m, not the file's 25 m/s at 100 m), computed at start.
    let drag = shipland_aircraft::trim::level(&v.airframe, 20.0, 109.0, 10.0, 1.0)
        .unwrap()
        .drag_n;
    let t = thrust_at_start(m);
    assert!((t - drag).abs() < 1e-12, "thrust {t} N at t = 0, trim {drag} N");
}

/// A copy of the shipped vehicle file with `edits`, and a scenario that includes
/// the UAV subgraph with it (`files`), in a scratch folder.
fn heavier(name: &str, edits: &[(&str, &str)], include: &str) -> std::path::PathBuf {
    let d = scratch(name);
    std::fs::create_dir_all(d.join("vehicles")).unwrap();
    let mut v = std::fs::read_to_string(root().join("models/vehicles/silver_fox.ron")).unwrap();
    for (a, b) in edits {
        assert!(v.contains(a), "{a}");
        v = v.replacen(a, b, 1);
    }
    std::fs::write(d.join("vehicles/heavy.ron"), v).unwrap();
    let graph = std::fs::read_to_string(root().join("models/autoland_calm.ron"))
        .unwrap()
        .replace(
            "\"uav/silver_fox_uav.ron\"",
            &format!("{:?}, {include}", root().join("models/uav/silver_fox_uav.ron")),
        )
        .replace(
            "params_file: \"",
            &format!("params_file: \"{}/", root().join("models").display()),
        );
    std::fs::write(d.join("scenario.ron"), graph).unwrap();
    d.join("scenario.ron")
}

#[test]
fn another_airframe_is_one_file_and_one_line_of_the_include() {
    let g = heavier(
        "one_vehicle_heavier",
        &[
            ("mass_kg: 10.0", "mass_kg: 12.0"),
            ("thrust_max_n: 40.0", "thrust_max_n: 48.0"),
        ],
        r#"files: {"vehicle": "vehicles/heavy.ron"}"#,
    );
    let m = model(&g).unwrap();
    assert_eq!(param(&m, "uav/airframe", "mass_kg"), 12.0);
    // Named relative to the working folder too (the include's file is resolved
    // against the including graph's folder, not the subgraph's).
    let rel = g.strip_prefix(root()).unwrap();
    assert!(rel.is_relative());
    assert_eq!(param(&model(rel).unwrap(), "uav/engine", "thrust_max_n"), 48.0);
    assert_eq!(param(&m, "uav/engine", "thrust_max_n"), 48.0);
    let ap = &m.blocks[m.block("uav/autopilot").unwrap()].params;
    let model_part = &ap[ap.find("model:").unwrap()..];
    assert!(
        model_part.contains("mass_kg: 12.0") && model_part.contains("thrust_max_n: 48.0"),
        "{model_part}"
    );
    let mut af = shipland_aircraft::vehicle::Vehicle::silver_fox().unwrap().airframe;
    af.mass_kg = 12.0;
    let drag = shipland_aircraft::trim::level(&af, 20.0, 109.0, 12.0, 1.0)
        .unwrap()
        .drag_n;
    assert!((thrust_at_start(m) - drag).abs() < 1e-12);

    // An airframe that cannot hold its initial flight is refused at t = 0 with
    // the figures (it used to run away on whatever throttle was typed).
    let g = heavier(
        "one_vehicle_weak",
        &[("thrust_max_n: 40.0", "thrust_max_n: 5.0")],
        r#"files: {"vehicle": "vehicles/heavy.ron"}"#,
    );
    let m = model(&g).unwrap();
    let mut sim = Simulation::new(m);
    let e = sim.output().unwrap_err().to_string();
    assert!(
        e.contains("uav/engine")
            && e.contains("the initial flight needs 7.66 N of thrust (trim_thrust), outside the engine's [0, 5] N"),
        "{e}"
    );
}

/// A refusal case: its name, replacements in the vehicle file, the include's
/// files, what the message must say.
type Refusal = (
    &'static str,
    &'static [(&'static str, &'static str)],
    &'static str,
    &'static [&'static str],
);

#[test]
fn a_file_or_a_section_named_wrongly_is_refused_at_its_place() {
    let cases: [Refusal; 2] = [
        (
            "one_vehicle_unknown_name",
            &[],
            r#"files: {"vehicel": "vehicles/heavy.ron"}"#,
            &[
                "scenario.ron:",
                "subgraph `uav` names no file `vehicel` in its `files`; it names: vehicle",
            ],
        ),
        (
            "one_vehicle_no_section",
            &[("    engine: (", "    motor: (")],
            r#"files: {"vehicle": "vehicles/heavy.ron"}"#,
            &[
                "silver_fox_uav.ron:",
                "params_file `@vehicle#engine`: ",
                "heavy.ron has no section `engine`; its sections: airframe, motor, autopilot",
            ],
        ),
    ];
    for (case, replacements, files, expected) in cases {
        let e = refused(&heavier(case, replacements, files));
        for x in expected {
            assert!(e.contains(x), "{case}: no `{x}` in: {e}");
        }
    }
    // A typo inside a section: at its line and column in the vehicle file.
    let g = heavier(
        "one_vehicle_typo",
        &[("        cl_max: 1.2,", "        cl_mx: 1.2,")],
        r#"files: {"vehicle": "vehicles/heavy.ron"}"#,
    );
    let e = refused(&g);
    let line = std::fs::read_to_string(g.parent().unwrap().join("vehicles/heavy.ron"))
        .unwrap()
        .lines()
        .position(|l| l.contains("cl_mx"))
        .unwrap()
        + 1;
    assert!(e.contains(&format!("heavy.ron:{line}:9")) && e.contains("cl_mx"), "{e}");

    // In a graph of its own: an `@name` it does not declare, a field to apply a
    // section to that the kind lacks.
    let d = scratch("one_vehicle_bad_refs");
    std::fs::write(d.join("v.ron"), shipland_aircraft::vehicle::SILVER_FOX).unwrap();
    let write = |params_file: &str| {
        let p = d.join("g.ron");
        std::fs::write(
            &p,
            format!(
                "Graph(base_rate_hz: 100, stop: (time_s: 1.0), files: {{\"vehicle\": \"v.ron\"}},\n  components: [(name: \"e\", kind: \"engine\", params_file: {params_file})])"
            ),
        )
        .unwrap();
        p
    };
    let e = refused(&write(r#""@vehicles#engine""#));
    assert!(
        e.contains("g.ron:2:")
            && e.contains(
                "params_file `@vehicles#engine`: this graph names no file `vehicles`; its `files` name: vehicle"
            ),
        "{e}"
    );
    let e = refused(&write(r#"["@vehicle#engine", "@vehicle#airframe -> model"]"#));
    assert!(
        e.contains(
            "params_file `@vehicle#airframe -> model`: the component has no struct parameter `model` to apply it to"
        ),
        "{e}"
    );
    // Named right, the section is the engine's parameters.
    let flat = shipland_framework::graph::build::load_flat(
        &write(r#""@vehicle#engine""#),
        &registry(),
        &LoadOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let leaf = flat.leaves.iter().find(|l| l.path == "e").unwrap();
    assert!(leaf.params.text.contains("t_delta_s: 0.3"), "{:?}", leaf.params);
}

//! A component's parameters in a graph are layered over its kind's defaults field by
//! field, down into nested structs: `vertical: (derivative_gain: 0.0)` changes that
//! one gain and keeps the defaults file's others; a named value (an enum variant
//! such as `cut: TimeToGo(1.2)`), a tuple or a list replaces the whole value; a
//! nested field the kind lacks is refused at its place.

mod common;
use common::*;

use shipland_framework::graph::build::{LoadOptions, load_def};
use shipland_framework::graph::def::GraphDef;
use shipland_framework::graph::file::StopSpec;

fn params_of(params: &str) -> Result<String, String> {
    let mut g = GraphDef::new("nested");
    g.set_base_rate_hz(20.0).set_stop(StopSpec {
        time_s: Some(1.0),
        when: vec![],
    });
    g.add("guidance", "path_follower", params);
    for i in [
        "p_t",
        "p0",
        "tangent",
        "net_velocity",
        "glideslope_valid",
        "v_c",
        "gps_position",
        "gps_valid",
        "gps_measured_at",
        "baro_altitude",
    ] {
        g.expose_input(i, &[&format!("guidance.{i}")]);
    }
    let m = load_def(&g, &registry(), &LoadOptions::default()).map_err(|e| e.to_string())?;
    Ok(m.blocks[m.block("guidance").unwrap()].params.clone())
}

#[test]
fn a_nested_struct_sets_only_the_fields_it_names() {
    let p = params_of("(vertical: (derivative_gain: 0.0), cut: TimeToGo(1.2))").unwrap();
    let vertical = &p[p.find("vertical:").unwrap()..];
    let vertical = &vertical[..vertical.find(')').unwrap()];
    assert!(vertical.contains("derivative_gain: 0.0"), "{vertical}");
    // The others from models/guidance/path_follower.ron.
    assert!(
        vertical.contains("bandwidth_rad_s: 0.2") && vertical.contains("damping: 0.9"),
        "{vertical}"
    );
    assert!(p.contains("cut: TimeToGo(1.2)"), "{p}");
}

#[test]
fn a_nested_field_the_kind_lacks_is_refused() {
    let e = params_of("(vertical: (derivative_gian: 0.0))").unwrap_err();
    assert!(e.contains("derivative_gian"), "{e}");
    assert!(params_of("()").is_ok());
}

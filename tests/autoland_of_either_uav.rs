//! The autoland flies either UAV with the same ground station: the Silver Fox (point
//! mass, `models/autoland_calm.ron`) and the Aerosonde (six degrees of freedom, a
//! plugin, `models/autoland_calm_aerosonde.ron`), each bringing its own approach
//! airspeed and wing span. Pinned here: the Silver Fox's calm results, bit for bit
//! (`tests/golden/autoland_calm.results.json`; `SHIPLAND_BLESS=1` rewrites it for
//! review); that both Aerosonde graphs load and differ from the Silver Fox's only in
//! the UAV; that the Aerosonde's figures reach the glideslope and the net; and the
//! Aerosonde's calm capture.

mod common;
use common::*;

use serde_json::Value as Json;

/// Runs `graph` with the `shipland` binary (plugins beside it) into a scratch folder
/// and gives its `summary.json` results and the folder.
fn run(graph: &str, name: &str) -> (Json, std::path::PathBuf) {
    plugin_dir();
    let dir = scratch(name);
    let r = shipland(&["run", graph, "--out", dir.to_str().unwrap()]);
    assert!(r.status.success(), "{graph}: {}{}", text(&r.stdout), text(&r.stderr));
    let summary: Json = serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    (summary["results"].clone(), dir)
}

fn f64_of(results: &Json, key: &str) -> f64 {
    results["net"][key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key}: {results}"))
}

#[test]
fn the_silver_fox_calm_results_are_unchanged_bit_for_bit() {
    let (results, _) = run("models/autoland_calm.ron", "either_uav_silver_fox");
    let golden = root().join("tests/golden/autoland_calm.results.json");
    let got = format!("{}\n", serde_json::to_string_pretty(&results).unwrap());
    if std::env::var_os("SHIPLAND_BLESS").is_some() {
        std::fs::write(&golden, &got).unwrap();
        return;
    }
    // serde_json writes the shortest text that reads back as the same f64.
    assert_eq!(got, std::fs::read_to_string(&golden).unwrap());
    // And the README's row is these numbers, rounded.
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let row = format!(
        "**{:.3} m** (lateral {:.3}, vertical {:.3}), captured, closure {:.1} m/s",
        f64_of(&results, "impact.error_m"),
        f64_of(&results, "impact.lateral_m"),
        f64_of(&results, "impact.vertical_m"),
        f64_of(&results, "impact.closure_speed_mps")
    )
    .replace("-", "−");
    assert!(readme.contains(&row), "README lacks {row}");
}

#[test]
fn the_aerosonde_graphs_load_and_differ_from_the_silver_fox_s_only_in_the_uav() {
    plugin_dir();
    for (aerosonde, silver_fox) in [
        ("models/autoland_calm_aerosonde.ron", "models/autoland_calm.ron"),
        (
            "models/autoland_sea_state_3_aerosonde.ron",
            "models/autoland_sea_state_3.ron",
        ),
    ] {
        let r = shipland(&["check", aerosonde]);
        assert!(r.status.success(), "{aerosonde}: {}", text(&r.stderr));
        // Outside the header, the `uav` entry, the record's names inside the UAV
        // (its controls), the AHRS's errors in the budget (the Aerosonde has none)
        // and the ground station's vertical law for this vehicle (a PI: the graph
        // says why), the two graphs are the same lines.
        let body = |f: &str| -> Vec<String> {
            let text = std::fs::read_to_string(root().join(f)).unwrap();
            let start = text.find("Graph(").unwrap();
            let (before_uav, rest) = text[start..].split_once("        (name: \"uav\"").unwrap();
            let after_uav = &rest[rest.find("         }),\n").unwrap()..];
            before_uav
                .lines()
                .chain(after_uav.lines())
                .filter(|l| {
                    !l.contains("uav/autopilot.")
                        && !l.contains("uav/airframe.s")
                        && !l.contains("uav/ahrs.")
                        && !l.trim().starts_with("//")
                })
                .map(|l| {
                    l.replace("_aerosonde\"", "\"")
                        .replace("aerosonde_uav", "silver_fox_uav")
                        .replace(
                            r#"kind: "path_follower", params: (vertical: (derivative_gain: 0.0))),"#,
                            r#"kind: "path_follower"),"#,
                        )
                })
                .collect()
        };
        assert_eq!(body(aerosonde), body(silver_fox), "{aerosonde}");
    }
}

#[test]
fn the_aerosonde_brings_its_own_approach_airspeed_and_span() {
    let (results, dir) = run("models/autoland_calm_aerosonde.ron", "either_uav_aerosonde_figures");
    // The net judged the crossing with the Aerosonde's span (models/vehicles/aerosonde.ron).
    assert_eq!(f64_of(&results, "impact.wing_span_m"), 2.8956);
    // The glideslope asked for its approach airspeed, which is also where it started.
    let csv = dir.join("v_c.csv");
    let r = shipland(&[
        "export-csv",
        dir.join("record").to_str().unwrap(),
        "--signals",
        "glideslope.v_c,uav/airframe.airspeed",
        "-o",
        csv.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| h.starts_with(name)).unwrap();
    let (v_c, airspeed) = (col("glideslope.v_c"), col("uav/airframe.airspeed"));
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert!(rows.iter().all(|r| r[v_c] == 22.8), "v_c is the vehicle's constant");
    assert!(
        (rows[0][airspeed] - 22.8).abs() < 1e-9,
        "start airspeed {}",
        rows[0][airspeed]
    );
}

/// The calm Aerosonde autoland is captured: inside the capture region the net and the
/// UAV's span define, |lateral| ≤ (W − b)/2 and |vertical| ≤ H/2.
///
/// After the 25 m engine cut its propeller is stopped and drags with its blades
/// (≈ 6 N at 22.8 m/s); it crosses 0.42 m below the centre (README, "The Aerosonde in
/// the autoland").
#[test]
fn the_calm_aerosonde_autoland_is_captured() {
    let (results, _) = run("models/autoland_calm_aerosonde.ron", "either_uav_aerosonde_calm");
    let (w, h, b) = (
        f64_of(&results, "impact.net_width_m"),
        f64_of(&results, "impact.net_height_m"),
        f64_of(&results, "impact.wing_span_m"),
    );
    let (lateral, vertical) = (
        f64_of(&results, "impact.lateral_m"),
        f64_of(&results, "impact.vertical_m"),
    );
    assert_eq!(results["net"]["impact.missed_plane"], false);
    assert!(lateral.abs() <= (w - b) / 2.0, "lateral {lateral} m");
    assert!(vertical.abs() <= h / 2.0, "vertical {vertical} m");
    assert_eq!(results["net"]["impact.captured"], true);
}

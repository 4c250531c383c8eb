//! A small sea-state-3 autoland campaign through the CLI: every run reports its impact,
//! `campaign.json` carries the impact statistics, and the impact plot is drawn.

mod common;

#[test]
fn a_sea_state_3_campaign_reports_impact_statistics_and_plots_them() {
    let d = common::scratch("autoland_campaign").join("c");
    let out = common::shipland(&[
        "montecarlo",
        "models/autoland_sea_state_3.ron",
        "--runs",
        "4",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", common::text(&out.stderr));
    let printed = common::text(&out.stdout);
    assert!(printed.contains("4 UAV approaches: "), "{printed}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("campaign.json")).unwrap()).unwrap();
    assert_eq!(s["runs"], 4);
    let p = &s["pools"]["impacts"];
    assert_eq!(p["members"], 4, "one approach per run and UAV: {s}");
    assert_eq!(
        p["included"].as_u64().unwrap() + p["excluded"].as_u64().unwrap(),
        4,
        "crossed and not crossed are counted apart: {p}"
    );
    let rate = p["success_rate"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&rate));
    assert_eq!(p["successes"].as_f64().unwrap() / 4.0, rate);
    // Every figure exists where approaches exist, and none is 0: these are distances.
    for k in ["mean", "median", "r95", "cep50"] {
        let v = p["over_included"][k]
            .as_f64()
            .unwrap_or_else(|| panic!("{k} missing: {p}"));
        assert!(v > 0.0, "{k} = {v}");
    }
    for k in ["median", "r95"] {
        assert!(p["over_all"][k].as_f64().unwrap() > 0.0, "over_all {k}: {p}");
    }
    assert!(
        p["definitions"]
            .as_str()
            .unwrap()
            .contains("never crossed the net's plane")
    );
    // Every miss is a distance: non-negative, and the median lies between min and max.
    let col = &s["results"]["net.impact.error_m"];
    let median = p["over_all"]["median"].as_f64();
    assert!(col["min"].as_f64().unwrap() >= 0.0);
    assert!(col["min"].as_f64() <= median && median <= col["max"].as_f64());
    assert_eq!(s["runs_refused"], 0);
    assert_eq!(s["runs_stopped_by_error"], 0);
    let csv = std::fs::read_to_string(d.join("runs.csv")).unwrap();
    let head = csv.lines().next().unwrap();
    for c in [
        "uav/airframe.position_m",
        "uav/airframe.mu_deg",
        "net.impact.error_m",
        "net.impact.captured",
        "net.impact.lateral_m",
    ] {
        assert!(head.split(',').any(|h| h == c), "runs.csv lacks column {c}: {head}");
    }
    for ext in ["png", "svg"] {
        assert!(d.join(format!("impacts.{ext}")).is_file(), "no impacts.{ext}");
    }
}

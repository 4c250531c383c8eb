//! `shipland plot RUN_DIR` draws the run's figures as PNG and SVG.

mod common;

#[test]
fn plot_writes_png_and_svg_of_a_run() {
    let dir = common::scratch("plot_command");
    let run = dir.join("run");
    let out = common::shipland(&[
        "run",
        "models/examples/signal_chain.ron",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", common::text(&out.stderr));
    let out = common::shipland(&["plot", run.to_str().unwrap()]);
    assert!(out.status.success(), "{}", common::text(&out.stderr));
    let listed = common::text(&out.stdout);
    let png = run.join("signals.png");
    let svg = run.join("signals.svg");
    assert!(
        listed.contains("signals.png") && listed.contains("signals.svg"),
        "{listed}"
    );
    let png_bytes = std::fs::read(&png).unwrap();
    assert_eq!(&png_bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
    assert!(png_bytes.len() > 10_000, "the PNG is nearly empty");
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        svg_text.contains("<svg") && svg_text.contains("wave.y"),
        "the SVG lacks its panels"
    );
}

#[test]
fn plot_of_a_missing_run_is_a_clear_error() {
    let out = common::shipland(&["plot", "target/no-such-run"]);
    assert_eq!(out.status.code(), Some(2));
    let err = common::text(&out.stderr);
    assert!(err.starts_with("error: target/no-such-run"), "{err}");
}

#[test]
fn an_autoland_run_gets_its_approach_in_the_nets_frame_and_the_net_at_impact() {
    let dir = common::scratch("plot_autoland");
    let run = dir.join("run");
    let out = common::shipland(&["run", "models/autoland_calm.ron", "--out", run.to_str().unwrap()]);
    assert!(out.status.success(), "{}", common::text(&out.stderr));
    let out = common::shipland(&["plot", run.to_str().unwrap()]);
    assert!(out.status.success(), "{}", common::text(&out.stderr));
    let svg = |name: &str| std::fs::read_to_string(run.join(format!("{name}.svg"))).unwrap();
    // The last 150 m: both errors, the capture region from summary.json (net 6 m
    // wide, span 2.4 m: ±1.8 m; 4 m high: ±2 m) and the engine cut, 1.2 s of
    // ≈ 9.8 m/s before the net.
    let a = svg("approach");
    for text in [
        "lateral (starboard +) error",
        "vertical, from the glideslope (up +) error",
        "captured within ±1.8 m",
        "captured within ±2 m",
        "engine cut, 1",
    ] {
        assert!(a.contains(text), "approach.svg lacks `{text}`");
    }
    // The trajectory figure draws the net where the UAV met it.
    assert!(
        svg("trajectory").contains("net at impact, t = 57.5"),
        "no net outline at the impact"
    );
}

#[test]
fn a_formation_run_gets_its_planned_and_flown_paths_and_its_arrivals() {
    let dir = common::scratch("plot_formation");
    let run = dir.join("run");
    let out = common::shipland(&["run", "models/formation_3uav.ron", "--out", run.to_str().unwrap()]);
    assert!(out.status.success(), "{}", common::text(&out.stderr));
    let out = common::shipland(&["plot", run.to_str().unwrap()]);
    assert!(out.status.success(), "{}", common::text(&out.stderr));
    let svg = |name: &str| std::fs::read_to_string(run.join(format!("{name}.svg"))).unwrap();
    let p = svg("plan_vs_flown");
    for k in 1..=3 {
        for text in [format!("uav{k} planned (every 5 s)"), format!("uav{k} flown")] {
            assert!(p.contains(&text), "plan_vs_flown.svg lacks `{text}`");
        }
    }
    for view in ["top view", "side view", "front view"] {
        assert!(p.contains(view), "plan_vs_flown.svg lacks its {view}");
    }
    let a = svg("arrivals");
    for text in ["uav1 arrives", "uav2 arrives", "uav3 arrives", "slot", "arrival − slot"] {
        assert!(a.contains(text), "arrivals.svg lacks `{text}`");
    }
}

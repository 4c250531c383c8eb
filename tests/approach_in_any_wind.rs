//! The approach in any wind, end to end through the shipped graphs and the
//! `shipland` binary: steaming into a 10 m/s headwind the ground station raises
//! the airspeed and every run reaches the net; a lost UAV fix on the glideslope
//! waves the approach off, and the go-around brings the UAV back to land; after
//! the last attempt the UAV is sent away, and the run says it did not land.

mod common;
use common::*;

#[test]
fn into_a_headwind_the_uav_reaches_the_net_closing_inside_the_band() {
    // The shipped headwind graph: 10 m/s from dead ahead, sea state 3, against the
    // ship's 10 m/s. At a fixed 20 m/s it would close on the net at 0 m/s.
    let dir = scratch("approach_headwind_run");
    let r = shipland(&["run", "models/autoland_headwind.ron", "--out", dir.to_str().unwrap()]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    let res = &summary["results"];
    assert_eq!(res["net"]["impact.missed_plane"], false, "{}", res["net"]);
    let closure = result_num(res, "net", "impact.closure_speed_mps");
    // The band is 6–12 m/s; the 1.2 s glide after the cut and the gusts take a
    // little of it.
    assert!((4.0..12.0).contains(&closure), "closed at {closure} m/s");
    // What the ground station commanded on the glideslope: well above 20 m/s.
    let csv = dir.join("airspeed.csv");
    let r = shipland(&[
        "export-csv",
        dir.join("record").to_str().unwrap(),
        "--signals",
        "guidance.airspeed_cmd,guidance.segment,guidance.wind_along",
        "-o",
        csv.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let on_slope: Vec<(f64, f64)> = text
        .lines()
        .skip(1)
        .filter_map(|l| {
            let f: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (f[2] == 2.0).then_some((f[1], f[3]))
        })
        .collect();
    assert!(!on_slope.is_empty());
    let mean = |k: usize| on_slope.iter().map(|p| if k == 0 { p.0 } else { p.1 }).sum::<f64>() / on_slope.len() as f64;
    let (v, w) = (mean(0), mean(1));
    eprintln!(
        "headwind: on the glideslope airspeed {v:.2} m/s, wind along {w:.2} m/s, closure at the net {closure:.2}"
    );
    assert!(v > 24.0, "commanded {v} m/s on the glideslope");
    assert!(
        (-12.5..-8.5).contains(&w),
        "estimated the wind along the glideslope as {w} m/s"
    );
}

#[test]
fn no_headwind_run_drifts_back_or_times_out() {
    // Twenty runs of the headwind campaign (starts and seeds drawn as the graph
    // says): each meets the net's plane, or was waved off naming why.
    let dir = scratch("approach_headwind_campaign");
    let r = shipland(&[
        "montecarlo",
        "models/autoland_headwind.ron",
        "--runs",
        "20",
        "--seed",
        "7",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    let csv = std::fs::read_to_string(dir.join("runs.csv")).unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| {
        head.iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no {name}"))
    };
    let (missed, stop, waved) = (
        col("net.impact.missed_plane"),
        col("stop"),
        col("guidance.approach.wave_offs"),
    );
    let mut n = 0;
    for l in lines {
        // The start position is quoted and holds commas: split outside quotes.
        let mut cells = Vec::new();
        let (mut cur, mut quoted) = (String::new(), false);
        for ch in l.chars() {
            match ch {
                '"' => quoted = !quoted,
                ',' if !quoted => cells.push(std::mem::take(&mut cur)),
                c => cur.push(c),
            }
        }
        cells.push(cur);
        n += 1;
        assert!(
            cells[missed] == "false" || cells[waved] != "0",
            "a run neither reached the net nor was waved off (stopped by {}): {l}",
            cells[stop]
        );
    }
    assert_eq!(n, 20);
}

#[test]
fn a_lost_fix_on_the_glideslope_waves_off_and_the_go_around_lands() {
    // Calm air; a 3 s radio outage at t = 40 s, while the UAV is on the glideslope
    // ≈ 175 m from the net: the ground station's fix of it grows older than
    // 1.5 s, it waves the approach off, the UAV goes around and lands on the
    // second approach.
    let res = run_results(
        "models/autoland_calm.ron",
        "approach_outage_go_around",
        &["radio.outages=[(40.0, 3.0)]"],
    );
    assert_eq!(res["net"]["impact.captured"], true, "{}", res["net"]);
    let g = &res["guidance"];
    assert_eq!(g["approach.attempts"], 2, "{g}");
    assert_eq!(g["approach.wave_offs"], 1, "{g}");
    let why = g["approach.wave_off_reasons"].as_str().unwrap();
    assert!(
        why.starts_with("approach 1 at 41.")
            && why.contains(": the UAV's DGPS fix is 1.")
            && why.ends_with(" s old, beyond 1.5 s"),
        "{why}"
    );
    assert_eq!(g["approach.sent_away"], false);
    // The go-around took its time: the landing is minutes after the calm run's 58 s.
    assert!(result_num(&res, "net", "impact.time_s") > 120.0);
}

#[test]
fn after_the_last_attempt_the_uav_is_sent_away_and_the_run_says_it_did_not_land() {
    // Gates no approach can pass (1 mm at 150 m to go): three approaches, three
    // wave-offs, sent away; the run ends at its stop time, exit code 0, and its
    // outcome line says the UAV did not land.
    let dir = scratch("approach_sent_away");
    let r = shipland(&[
        "run",
        "models/autoland_calm.ron",
        "--out",
        dir.to_str().unwrap(),
        "--set",
        "guidance.approach.gates=[(to_go_m: 150.0, lateral_m: 0.001, vertical_m: 0.001)]",
    ]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    let out = text(&r.stdout);
    assert!(out.contains("net: NOT landed: the UAV never reached the net"), "{out}");
    assert!(
        out.contains("guidance: 3 approaches, 3 wave-offs (approach 1 at "),
        "{out}"
    );
    assert!(out.contains("; sent away after the last"), "{out}");
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    let g = &summary["results"]["guidance"];
    assert_eq!(g["approach.sent_away"], true);
    assert_eq!(summary["results"]["net"]["impact.crashed"], false);
    assert_eq!(summary["stop"]["reason"], "stop time reached", "{}", summary["stop"]);
}

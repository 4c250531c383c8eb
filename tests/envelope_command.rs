//! `shipland envelope`: a campaign of the envelope graph, cell by cell, as a table,
//! files and figures; and a clear refusal for a campaign that does not vary what
//! it is asked to group by.

mod common;
use common::*;

#[test]
fn an_envelope_campaign_is_tabled_cell_by_cell() {
    let dir = scratch("envelope_campaign");
    let r = shipland(&[
        "montecarlo",
        "models/autoland_envelope.ron",
        "--runs",
        "36",
        "--seed",
        "5",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    // The campaign's impact plot tells captures, misses and wave-offs apart.
    let impacts = std::fs::read_to_string(dir.join("impacts.svg")).unwrap();
    for legend in ["captured on the first approach (", "missed, no wave-off ("] {
        assert!(impacts.contains(legend), "impacts.svg lacks `{legend}`");
    }
    let r = shipland(&["envelope", dir.to_str().unwrap()]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    let out = text(&r.stdout);
    assert!(
        out.starts_with("captured % (runs) by the bearing the wind comes from, off the bow:"),
        "{out}"
    );
    assert!(out.contains("36 runs in "), "{out}");
    for f in ["envelope.csv", "envelope.json", "envelope.png", "envelope.svg"] {
        assert!(dir.join(f).is_file(), "no {f}");
    }
    // The cells add up to the campaign, each in one of the graph's 12 × 3 × 3.
    let csv = std::fs::read_to_string(dir.join("envelope.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "sea,wind_mps,bearing_deg,runs,captured,captured_first_attempt,runs_waved_off,sent_away,unexplained_misses,stopped_by_error,captured_pct,first_attempt_pct,median_miss_m"
    );
    let mut runs = 0;
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        assert!(["Hs 0 m", "Hs 1.25 m", "Hs 2.5 m"].contains(&f[0]), "{l}");
        assert!(["0", "5", "10"].contains(&f[1]), "{l}");
        let b: f64 = f[2].parse().unwrap();
        assert!(b % 30.0 == 0.0 && (0.0..360.0).contains(&b), "{l}");
        let (n, captured): (usize, usize) = (f[3].parse().unwrap(), f[4].parse().unwrap());
        assert!(captured <= n);
        runs += n;
    }
    assert_eq!(runs, 36);
}

#[test]
fn a_campaign_that_does_not_vary_the_wind_is_refused_naming_what_it_varies() {
    let dir = scratch("envelope_not_varied");
    let r = shipland(&[
        "montecarlo",
        "models/autoland_sea_state_3.ron",
        "--runs",
        "2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    let r = shipland(&["envelope", dir.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2));
    assert!(
        text(&r.stderr).contains(
            "the campaign does not vary `wind.from` (it varies: uav/airframe.position_m, uav/airframe.mu_deg); name the parameter with --direction, --speed or --sea"
        ),
        "{}",
        text(&r.stderr)
    );
}

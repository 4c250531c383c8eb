//! The ground station's heading of the net, against a ship that yaws: in the
//! sea-state-3 graph the ship's course keeping swings its yaw by ±1.5° over 9 s
//! and the waves sway and yaw it; the glideslope's heading estimate (the net
//! corners' DGPS track fused with their diagonal) follows the mean course, not the
//! oscillation, so the glideslope does not swing with the ship.

mod common;
use common::*;

#[test]
fn the_heading_estimate_holds_the_mean_course_while_the_ship_yaws() {
    let dir = scratch("heading_under_yaw");
    let r = shipland(&["run", "models/autoland_sea_state_3.ron", "--out", dir.to_str().unwrap()]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    let csv = dir.join("heading.csv");
    let r = shipland(&[
        "export-csv",
        dir.join("record").to_str().unwrap(),
        "--signals",
        "glideslope.heading,ship.euler",
        "-o",
        csv.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let (t, h, yaw) = (
        col("time_s"),
        col("glideslope.heading [rad]"),
        col("ship.euler.z [rad]"),
    );
    let (mut n, mut err2, mut yaw2, mut worst) = (0.0, 0.0, 0.0, 0.0f64);
    for l in lines {
        let f: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        if f[t] < 15.0 {
            continue;
        }
        // The ship's course is 0 (East).
        n += 1.0;
        err2 += f[h] * f[h];
        yaw2 += f[yaw] * f[yaw];
        worst = worst.max(f[h].abs());
    }
    let (err, yaw) = ((err2 / n).sqrt().to_degrees(), (yaw2 / n).sqrt().to_degrees());
    eprintln!(
        "heading error from the course: rms {err:.3}°, worst {:.3}°; the ship's yaw rms {yaw:.3}°",
        worst.to_degrees()
    );
    assert!(yaw > 0.7, "the ship hardly yawed ({yaw}° rms)");
    assert!(
        err < 0.3 && worst.to_degrees() < 1.0,
        "heading error rms {err}°, worst {}°",
        worst.to_degrees()
    );
}

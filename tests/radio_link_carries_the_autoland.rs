//! The autoland over the radio link (components/link): the ground station and the
//! UAV talk only through `ground_link → radio_channel → air_link`. Checked here, on
//! the shipped graphs, with the `shipland` binary: five UAVs share one channel and
//! all land; one UAV still lands in calm air with 20 % of frames lost; an outage
//! puts the autopilot in its lost-link mode, and it comes back when the commands
//! do; the link's figures reach `summary.json`.

mod common;
use common::*;

#[test]
fn five_uavs_share_one_channel_and_all_land() {
    let r = run_results("models/five_uavs_one_link.ron", "link_five_uavs", &[]);
    for k in 1..=5 {
        assert_eq!(
            r[format!("net{k}")]["impact.captured"],
            true,
            "UAV {k}: {}",
            r[format!("net{k}")]
        );
        assert_eq!(
            result_num(&r, &format!("uav{k}/autopilot"), "lost_link_events"),
            0.0,
            "UAV {k}"
        );
        // Each end heard the other: commands up, telemetry down.
        assert!(
            result_num(&r, &format!("uav{k}_link"), "frames_received") > 500.0,
            "UAV {k}"
        );
        assert!(
            result_num(&r, &format!("gcs_link{k}"), "frames_received") > 250.0,
            "UAV {k}"
        );
    }
    // Five UAVs' traffic on one 40 kbaud channel: about two thirds of it (the
    // graph's comment works the figure out), and nothing dropped for want of air.
    let use_ = result_num(&r, "radio", "channel_use");
    assert!((0.55..0.8).contains(&use_), "channel use {use_}");
    assert_eq!(result_num(&r, "radio", "frames_dropped_queue"), 0.0);
}

#[test]
fn one_uav_lands_in_calm_air_with_a_fifth_of_the_frames_lost() {
    let r = run_results(
        "models/autoland_calm.ron",
        "link_loss_20",
        &["radio.loss_probability=0.2"],
    );
    assert_eq!(r["net"]["impact.captured"], true, "{}", r["net"]);
    let (sent, lost) = (
        result_num(&r, "radio", "frames_sent"),
        result_num(&r, "radio", "frames_lost"),
    );
    assert!((lost / sent - 0.2).abs() < 0.03, "{lost} of {sent} lost");
    // The lost commands show as gaps in the sequence the UAV received.
    assert!(result_num(&r, "uav_link", "sequence_gaps") > 100.0);
}

#[test]
fn an_outage_triggers_lost_link_and_the_uav_recovers_when_commands_return() {
    let r = run_results(
        "models/autoland_calm.ron",
        "link_outage",
        &["radio.outages=[(20.0, 6.0)]"],
    );
    let ap = "uav/autopilot";
    assert_eq!(result_num(&r, ap, "lost_link_events"), 1.0, "{}", r[ap]);
    // Lost 2 s (the timeout) after the last command that got through, back at the
    // first one after the outage: about 6 − 2 s.
    let lost_s = result_num(&r, ap, "lost_link_s");
    assert!((3.5..4.5).contains(&lost_s), "lost link for {lost_s} s");
    assert_eq!(r["net"]["impact.captured"], true, "{}", r["net"]);
    // Without the outage: never lost.
    let r = run_results("models/autoland_calm.ron", "link_no_outage", &[]);
    assert_eq!(result_num(&r, ap, "lost_link_events"), 0.0);
}

#[test]
fn the_link_figures_are_in_the_summary() {
    let r = run_results("models/autoland_sea_state_3.ron", "link_summary", &[]);
    for key in [
        "frames_sent",
        "frames_delivered",
        "frames_lost",
        "frames_corrupted",
        "frames_dropped_queue",
        "channel_use",
        "latency_ms_p50",
        "latency_ms_p95",
        "latency_ms_p99",
        "latency_ms_max",
    ] {
        result_num(&r, "radio", key);
    }
    for end in ["gcs_link", "uav_link"] {
        for key in [
            "frames_sent",
            "frames_received",
            "sequence_gaps",
            "bad_crc",
            "bad_header",
            "resyncs",
        ] {
            result_num(&r, end, key);
        }
    }
    // Latency: 50–200 ms after the time on air, counted at the channel's 100 Hz.
    let (p50, max) = (
        result_num(&r, "radio", "latency_ms_p50"),
        result_num(&r, "radio", "latency_ms_max"),
    );
    assert!((100.0..=160.0).contains(&p50) && max <= 230.0, "p50 {p50}, max {max}");
}

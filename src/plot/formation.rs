//! Figures of a formation's run (a `formation_planner` block in the graph, its
//! `referenceK` outputs recorded):
//! - `plan_vs_flown`: each UAV's planned path (its reference point while valid,
//!   dots every 5 s, every plan and re-plan it flew) and its flown path (its
//!   aircraft's `position`, the truth) in {U}, in the top, side and front views
//!   (figures 2 and 4 of Kaminer et al.; there in the ship's frame, here in the
//!   earth's, where the net moves at the ship's speed);
//! - `arrivals`: each UAV's arrival at the glideslope's top against the last slot
//!   it was given, and the error, from the run's `summary.json`.
//!
//! The flown paths end at their net's impact (`netK.impact`) where the record has it.

use super::figure::{Figure, Legend, Panel, Series, Style};
use shipland_framework::record::Record;
use shipland_framework::value::Value;
use std::path::Path;

/// The planned points are drawn this far apart in time.
const EVERY_S: f64 = 5.0;

/// The planned points of a recorded `referenceK`: (time, position) where valid.
fn planned(record: &Record, name: &str) -> Vec<(f64, [f64; 3])> {
    record
        .series(name)
        .unwrap_or_default()
        .into_iter()
        .filter_map(|(t, v)| match v {
            Value::Message(f) => match (f.first(), f.get(3)) {
                (Some(Value::Vec3(p)), Some(Value::Bool(true))) => Some((t.as_secs_f64(), *p)),
                _ => None,
            },
            _ => None,
        })
        .collect()
}

/// Every `every_s` seconds of `points` (by time), the first always.
fn thinned(points: &[(f64, [f64; 3])], every_s: f64) -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    let mut next = f64::NEG_INFINITY;
    for &(t, p) in points {
        if t + 1e-9 >= next {
            out.push(p);
            next = t + every_s;
        }
    }
    out
}

/// The planner's block name and its UAVs (K, flown position signal), when the
/// record holds a formation.
fn formation(record: &Record) -> Option<(String, Vec<(usize, String)>)> {
    let names: Vec<String> = record.signals().map(|(_, s)| s.name.clone()).collect();
    let planner = names.iter().find_map(|n| n.strip_suffix(".reference1"))?.to_string();
    let uavs = (1..=9)
        .filter(|k| names.iter().any(|n| *n == format!("{planner}.reference{k}")))
        .filter_map(|k| {
            let flown = [format!("uav{k}/airframe.position"), format!("uav{k}.position")];
            flown.into_iter().find(|f| names.contains(f)).map(|f| (k, f))
        })
        .collect::<Vec<_>>();
    (!uavs.is_empty()).then_some((planner, uavs))
}

/// The formation's figures, or none when the record holds no planner's references.
pub fn figures(record: &Record, run_dir: Option<&Path>) -> Vec<Figure> {
    let Some((planner, uavs)) = formation(record) else {
        return Vec::new();
    };
    // Per UAV: K, its planned points, its flown path.
    type Track = (usize, Vec<[f64; 3]>, Vec<[f64; 3]>);
    let tracks: Vec<Track> = uavs
        .iter()
        .map(|(k, flown)| {
            let plan = thinned(&planned(record, &format!("{planner}.reference{k}")), EVERY_S);
            // Up to its net's impact, where the record holds it.
            let impact = record
                .series(&format!("net{k}.impact"))
                .unwrap_or_default()
                .into_iter()
                .find(|(_, v)| matches!(v, Value::Bool(true)))
                .map(|(t, _)| t);
            let flown = record
                .series(flown)
                .unwrap_or_default()
                .into_iter()
                .take_while(|(t, _)| impact.is_none_or(|i| *t <= i))
                .filter_map(|(_, v)| match v {
                    Value::Vec3(p) => Some(*p),
                    _ => None,
                })
                .collect();
            (*k, plan, flown)
        })
        .collect();
    let panels = super::projections(|a, b| {
        tracks
            .iter()
            .flat_map(|(k, plan, flown)| {
                [
                    Series {
                        name: format!("uav{k} planned (every {EVERY_S} s)"),
                        points: plan.iter().map(|p| (p[a], p[b])).collect(),
                        style: Style::Points,
                    },
                    Series {
                        name: format!("uav{k} flown"),
                        points: flown.iter().map(|p| (p[a], p[b])).collect(),
                        style: Style::Line,
                    },
                ]
            })
            .collect()
    });
    let mut figs = vec![Figure {
        name: "plan_vs_flown".into(),
        title: "Planned and flown trajectories".into(),
        columns: 3,
        legend: Legend::Right,
        panels,
    }];
    figs.extend(run_dir.and_then(|d| arrivals(d, &planner, &uavs)));
    figs
}

/// Arrivals against slots, from `summary.json`'s `PLANNER.uavK.slot_time_s` and
/// `arrived_s`.
fn arrivals(run_dir: &Path, planner: &str, uavs: &[(usize, String)]) -> Option<Figure> {
    let text = std::fs::read_to_string(run_dir.join("summary.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let res = &v["results"][planner];
    let mut times = Vec::new();
    let mut errors = Vec::new();
    let mut slots = Vec::new();
    for (k, _) in uavs {
        let x = *k as f64;
        let get = |key: &str| res[format!("uav{k}.{key}")].as_f64();
        let Some(slot) = get("slot_time_s") else { continue };
        slots.push((x, slot));
        if let Some(arrived) = get("arrived_s") {
            times.push(Series {
                name: format!("uav{k} arrives"),
                points: vec![(x, 0.0), (x, arrived)],
                style: Style::Bar,
            });
            errors.push(Series {
                name: format!("uav{k}"),
                points: vec![(x, 0.0), (x, arrived - slot)],
                style: Style::Bar,
            });
        }
    }
    if slots.is_empty() {
        return None;
    }
    times.push(Series {
        name: "slot".into(),
        points: slots,
        style: Style::Mark,
    });
    Some(Figure {
        name: "arrivals".into(),
        title: "Arrivals at the glideslope's top against the slots (the last slot each was given)".into(),
        columns: 2,
        legend: Legend::Right,
        panels: vec![
            Panel {
                title: "arrival time and slot".into(),
                x_label: "UAV".into(),
                y_label: "t [s]".into(),
                series: times,
            },
            Panel {
                title: "arrival − slot".into(),
                x_label: "UAV".into(),
                y_label: "error [s]".into(),
                series: errors,
            },
        ],
    })
}

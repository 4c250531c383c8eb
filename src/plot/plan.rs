//! `shipland plot PLAN.json`: figures of a plan file (what `shipland plan` writes).
//!
//! Order: read the file → check it is a plan → lay out the figures → draw each as
//! PNG and SVG, named `<plan stem>_<figure>` so that several plans share a folder:
//! - `trajectory`: every UAV's planned path in the ship's frame in three
//!   projections, top (x–y), side (x–z) and front (y–z), with the glideslope (the
//!   follow-on) and its top marked, like figures 2 and 4 of Kaminer et al.;
//! - `arrivals`: each UAV's arrival time against its slot, and the error;
//! - `controls`: each UAV's bank φ, normal load factor n_z and thrust against time.
//!
//! An infeasible plan says so in every title. Legends sit right of the data.

use super::figure::{Figure, Legend, Panel, Series, Style};
use shipland_planner::Plan;
use std::path::Path;

fn infeasible_tag(plan: &Plan) -> &'static str {
    if plan.feasible {
        ""
    } else {
        " — INFEASIBLE: violates its constraints"
    }
}

/// The figures of `plan`, named `<stem>_<figure>`.
pub fn figures_of_plan(plan: &Plan, stem: &str) -> Vec<Figure> {
    let tag = infeasible_tag(plan);
    let mut figs = Vec::new();

    // Where the paths end, and the straight follow-on down the glideslope after it.
    let end = plan.uavs.iter().find_map(|u| u.nodes.last().map(|n| (u, n.position_m)));
    let panels = super::projections(|a, b| {
        let mut series: Vec<Series> = plan
            .uavs
            .iter()
            .map(|u| Series {
                name: u.name.clone(),
                points: u.nodes.iter().map(|n| (n.position_m[a], n.position_m[b])).collect(),
                style: Style::Line,
            })
            .collect();
        if let Some((u, top)) = end {
            let glideslope = u.follow_on_m > 0.0;
            if glideslope {
                let bottom: [f64; 3] = std::array::from_fn(|i| top[i] + u.follow_on_direction[i] * u.follow_on_m);
                series.push(Series {
                    name: "glideslope".into(),
                    points: vec![(top[a], top[b]), (bottom[a], bottom[b])],
                    style: Style::Line,
                });
            }
            series.push(Series {
                name: if glideslope { "glideslope top" } else { "arrival point" }.into(),
                points: vec![(top[a], top[b])],
                style: Style::Mark,
            });
        }
        series
    });
    figs.push(Figure {
        name: format!("{stem}_trajectory"),
        title: format!("Planned trajectories, ship's frame{tag}"),
        columns: 3,
        panels,
        legend: Legend::Right,
    });

    let slot_x = |u: &shipland_planner::UavPlan| (u.landing_slot + 1) as f64;
    let mut arrivals: Vec<Series> = plan
        .uavs
        .iter()
        .map(|u| Series {
            name: format!("{} arrives", u.name),
            points: vec![(slot_x(u), 0.0), (slot_x(u), u.arrival_time_s)],
            style: Style::Bar,
        })
        .collect();
    arrivals.push(Series {
        name: "slot".into(),
        points: plan.uavs.iter().map(|u| (slot_x(u), u.slot_time_s)).collect(),
        style: Style::Mark,
    });
    let errors = plan
        .uavs
        .iter()
        .map(|u| Series {
            name: u.name.clone(),
            points: vec![(slot_x(u), 0.0), (slot_x(u), u.arrival_time_s - u.slot_time_s)],
            style: Style::Bar,
        })
        .collect();
    figs.push(Figure {
        name: format!("{stem}_arrivals"),
        title: format!("Arrivals against slots{tag}"),
        columns: 2,
        panels: vec![
            Panel {
                title: "arrival time and slot".into(),
                x_label: "landing order".into(),
                y_label: "t [s]".into(),
                series: arrivals,
            },
            Panel {
                title: "arrival − slot".into(),
                x_label: "landing order".into(),
                y_label: "error [s]".into(),
                series: errors,
            },
        ],
        legend: Legend::Right,
    });

    type Pick = fn(&shipland_planner::Node) -> f64;
    let controls: [(&str, &str, Pick); 3] = [
        ("bank φ", "φ [deg]", |n| n.phi_rad.to_degrees()),
        ("normal load factor n_z", "n_z [1]", |n| n.n_z),
        ("thrust", "thrust [N]", |n| n.thrust_n),
    ];
    let panels = controls
        .iter()
        .map(|(title, label, pick)| Panel {
            title: title.to_string(),
            x_label: "t [s]".into(),
            y_label: label.to_string(),
            series: plan
                .uavs
                .iter()
                .map(|u| Series {
                    name: u.name.clone(),
                    points: u.nodes.iter().map(|n| (n.time_s, pick(n))).collect(),
                    style: Style::Line,
                })
                .collect(),
        })
        .collect();
    figs.push(Figure {
        name: format!("{stem}_controls"),
        title: format!("Planned bank, load factor and thrust{tag}"),
        columns: 1,
        panels,
        legend: Legend::Right,
    });
    figs
}

/// Reads the plan file at `path`; refuses a .json that is not a plan.
pub fn read(path: &Path) -> Result<Plan, String> {
    let text =
        std::fs::read_to_string(path).map_err(|e| format!("{}: cannot read the plan file: {e}", path.display()))?;
    let plan = crate::plan::read_plan(&text)
        .map_err(|e| format!("{}: not a plan file (`shipland plan` writes them): {e}", path.display()))?;
    if plan.uavs.iter().all(|u| u.nodes.is_empty()) {
        return Err(format!("{}: the plan has no UAV with nodes to plot", path.display()));
    }
    Ok(plan)
}

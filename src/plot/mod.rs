//! `shipland plot`: figures of a recorded run, as PNG and SVG (plotters).
//!
//! Order: open the record → pick the signals each figure wants by name and type →
//! lay the figure out as panels → draw it once per backend. Figures:
//! - `trajectory`: every `*.position` and `*.net_center` (Vec3 \[m\]) in three projections — top view
//!   (East–North), side view (East–Up) and front view (North–Up) — like the paper's
//!   figure 8; with the net's outline at the impact where the record holds its
//!   corners (`*.net_p1`, `*.net_p2`), legends beside the panels;
//! - `approach`: the last 150 m before the net in the net's own frame, from a
//!   `net_impact` block's `plane_distance`, `lateral` and `vertical` (the truth):
//!   lateral and vertical error against the distance to go, with the capture region
//!   at the net (from the run's `summary.json`) and the engine cut (`*.cut`) marked;
//! - `attitude`: every `*.euler` (Vec3 \[rad\]) in degrees against time;
//! - `controls`: bank `*.phi`, load factor `*.n_z`, throttle `*.delta_t` and thrust
//!   `*.thrust` against time (figure 9);
//! - `signals`: every scalar signal against time, when none of the above applies;
//! - `plan_vs_flown` and `arrivals`, for a formation's run: see [`formation`].
//!
//! A plan file (`.json`, what `shipland plan` writes) is drawn by [`plan`] instead.
//!
//! A font is embedded (DejaVu Sans, `assets/fonts/`), so plotting needs no system
//! font libraries.

pub mod figure;
pub mod formation;
pub mod plan;

use figure::{Figure, Legend, Panel, Series, Style};
use shipland_framework::record::{Record, SignalInfo};
use shipland_framework::value::{Value, ValueType};
use std::path::{Path, PathBuf};

/// The three projections of a path in {U}: (title, axis a, axis b, a's label,
/// b's label).
pub const VIEWS: [(&str, usize, usize, &str, &str); 3] = [
    ("top view", 0, 1, "East x [m]", "North y [m]"),
    ("side view", 0, 2, "East x [m]", "Up z [m]"),
    ("front view", 1, 2, "North y [m]", "Up z [m]"),
];

/// One panel per projection of [`VIEWS`], its series made by `series(a, b)` from
/// the two axes it shows.
pub fn projections(mut series: impl FnMut(usize, usize) -> Vec<Series>) -> Vec<Panel> {
    VIEWS
        .iter()
        .map(|&(title, a, b, xl, yl)| Panel {
            title: title.to_string(),
            x_label: xl.to_string(),
            y_label: yl.to_string(),
            series: series(a, b),
        })
        .collect()
}

/// The figures drawn from one record, before rendering.
pub fn figures_of(record: &Record) -> Vec<Figure> {
    let signals: Vec<&SignalInfo> = record.signals().map(|(_, s)| s).collect();
    let named = |suffix: &str, ty: &ValueType| -> Vec<&SignalInfo> {
        signals
            .iter()
            .copied()
            .filter(|s| s.name.ends_with(suffix) && s.ty == *ty)
            .collect()
    };
    let mut figs = Vec::new();

    // Positions, and the net's centre where a ship records it (the net's motion).
    let mut positions = named(".position", &ValueType::Vec3);
    positions.extend(named(".net_center", &ValueType::Vec3));
    if !positions.is_empty() {
        let views = VIEWS;
        let panels = projections(|a, b| {
            positions
                .iter()
                .map(|s| Series {
                    name: if s.name.ends_with(".position") {
                        owner(&s.name)
                    } else {
                        s.name.clone()
                    },
                    points: vec3_pairs(record, &s.name, a, b),
                    style: Style::Line,
                })
                .collect()
        });
        let mut panels: Vec<Panel> = panels;
        if let Some((t, p1, p2)) = net_at_impact(record) {
            for (panel, (_, a, b, _, _)) in panels.iter_mut().zip(views.iter()) {
                // A vertical net's projection: the box its diagonal corners span
                // (exact for a net square to the view, close under roll).
                let (x0, x1, y0, y1) = (p1[*a], p2[*a], p1[*b], p2[*b]);
                panel.series.push(Series {
                    name: format!("net at impact, t = {t:.2} s"),
                    points: vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)],
                    style: Style::Line,
                });
            }
        }
        figs.push(Figure {
            name: "trajectory".into(),
            title: "Trajectories".into(),
            columns: 3,
            legend: Legend::Right,
            panels,
        });
    }

    let eulers = named(".euler", &ValueType::Vec3);
    if !eulers.is_empty() {
        let panels = ["roll", "pitch", "yaw"]
            .iter()
            .enumerate()
            .map(|(i, what)| Panel {
                title: what.to_string(),
                x_label: "t [s]".into(),
                y_label: format!("{what} [deg]"),
                series: eulers
                    .iter()
                    .map(|s| Series {
                        name: owner(&s.name),
                        points: component_vs_time(record, &s.name, i)
                            .into_iter()
                            .map(|(t, v)| (t, v.to_degrees()))
                            .collect(),
                        style: Style::Line,
                    })
                    .collect(),
            })
            .collect();
        figs.push(Figure {
            name: "attitude".into(),
            title: "Euler angles".into(),
            columns: 1,
            legend: Legend::Inside,
            panels,
        });
    }

    let controls: Vec<(&str, &str, f64)> = vec![
        (".phi", "bank φ [deg]", 180.0 / std::f64::consts::PI),
        (".n_z", "load factor n_z [1]", 1.0),
        (".delta_t", "throttle δT [1]", 1.0),
        (".thrust", "thrust [N]", 1.0),
    ];
    let mut panels = Vec::new();
    for (suffix, label, scale) in controls {
        let found = named(suffix, &ValueType::F64);
        if found.is_empty() {
            continue;
        }
        panels.push(Panel {
            title: label.split(' ').next().unwrap_or(label).to_string(),
            x_label: "t [s]".into(),
            y_label: label.to_string(),
            series: found
                .iter()
                .map(|s| Series {
                    name: s.name.clone(),
                    points: scalar_vs_time(record, &s.name)
                        .into_iter()
                        .map(|(t, v)| (t, v * scale))
                        .collect(),
                    style: Style::Line,
                })
                .collect(),
        });
    }
    if !panels.is_empty() {
        figs.push(Figure {
            name: "controls".into(),
            title: "Controls".into(),
            columns: 1,
            legend: Legend::Inside,
            panels,
        });
    }

    if figs.is_empty() {
        let scalars: Vec<&SignalInfo> = signals
            .iter()
            .copied()
            .filter(|s| matches!(s.ty, ValueType::F64 | ValueType::I64 | ValueType::Bool))
            .collect();
        let panels: Vec<Panel> = scalars
            .iter()
            .map(|s| Panel {
                title: s.name.clone(),
                x_label: "t [s]".into(),
                y_label: format!("[{}]", s.unit),
                series: vec![Series {
                    name: s.name.clone(),
                    points: scalar_vs_time(record, &s.name),
                    style: Style::Line,
                }],
            })
            .collect();
        if !panels.is_empty() {
            figs.push(Figure {
                name: "signals".into(),
                title: "Signals".into(),
                columns: if panels.len() > 4 { 2 } else { 1 },
                legend: Legend::Inside,
                panels,
            });
        }
    }
    figs
}

/// The instant of the impact (the first sample where a `*.impact` is true, else
/// the record's last) and the net's diagonal corners then.
fn net_at_impact(record: &Record) -> Option<(f64, [f64; 3], [f64; 3])> {
    let name = |suffix: &str| {
        record
            .signals()
            .map(|(_, s)| s)
            .find(|s| s.name.ends_with(suffix) && s.ty == ValueType::Vec3)
            .map(|s| s.name.clone())
    };
    let (n1, n2) = (name(".net_p1")?, name(".net_p2")?);
    let (c1, c2) = (record.series(&n1)?, record.series(&n2)?);
    let impact = record
        .signals()
        .map(|(_, s)| s)
        .find(|s| s.name.ends_with(".impact") && s.ty == ValueType::Bool)
        .and_then(|s| record.series(&s.name))
        .and_then(|v| {
            v.into_iter()
                .find(|(_, x)| matches!(x, Value::Bool(true)))
                .map(|(t, _)| t)
        });
    let t = impact.or_else(|| c1.last().map(|(t, _)| *t))?;
    let at = |c: &[(shipland_framework::time::Time, &Value)]| {
        c.iter().rev().find(|(ti, _)| *ti <= t).and_then(|(_, v)| match v {
            Value::Vec3(p) => Some(*p),
            _ => None,
        })
    };
    Some((t.as_secs_f64(), at(&c1)?, at(&c2)?))
}

/// What the approach figure needs from a run's results: the capture region's
/// half-width and half-height \[m\].
pub struct CaptureRegion {
    pub half_width_m: f64,
    pub half_height_m: f64,
}

/// The capture region from a run's `summary.json`, when it has a net's results.
pub fn capture_region(run_dir: &Path) -> Option<CaptureRegion> {
    let text = std::fs::read_to_string(run_dir.join("summary.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let res = v["results"].as_object()?;
    res.values().find_map(|r| {
        let g = |k: &str| r.get(k).and_then(|x| x.as_f64());
        let (w, h) = (g("impact.net_width_m")?, g("impact.net_height_m")?);
        let b = g("impact.wing_span_m").unwrap_or(0.0);
        Some(CaptureRegion {
            half_width_m: 0.5 * (w - b),
            half_height_m: 0.5 * h,
        })
    })
}

/// The last 150 m before the net, in its frame (module doc).
pub fn approach_figure(record: &Record, region: Option<&CaptureRegion>) -> Option<Figure> {
    let net = record
        .signals()
        .map(|(_, s)| s)
        .find(|s| s.name.ends_with(".plane_distance") && s.ty == ValueType::F64)
        .map(|s| owner(&s.name))?;
    let d = scalar_vs_time(record, &format!("{net}.plane_distance"));
    let lat = scalar_vs_time(record, &format!("{net}.lateral"));
    let mut ver = scalar_vs_time(record, &format!("{net}.vertical"));
    // Vertically, the error from the glideslope the ground station flew (its
    // `*.tangent`, recorded with the net's samples), where there is one: the height
    // above the net's centre less d tan γ.
    let tangent = record
        .signals()
        .map(|(_, s)| s)
        .find(|s| s.name.ends_with(".tangent") && s.ty == ValueType::Vec3)
        .and_then(|s| record.series(&s.name))
        .filter(|t| t.len() == d.len());
    let from_slope = tangent.is_some();
    if let Some(t) = tangent {
        for (k, (_, v)) in t.iter().enumerate() {
            if let Value::Vec3(u) = v {
                let h = u[0].hypot(u[1]);
                if h > 1e-9 {
                    ver[k].1 -= d[k].1 * (-u[2] / h);
                }
            }
        }
    }
    if d.len() != lat.len() || d.len() != ver.len() || d.is_empty() {
        return None;
    }
    // The final stretch within 150 m: from the end back while in [−0.5, 150] m.
    let end = d.len();
    let mut start = end;
    while start > 0 && (-0.5..=150.0).contains(&d[start - 1].1) {
        start -= 1;
    }
    if end - start < 2 {
        return None;
    }
    let cut_at = record
        .signals()
        .map(|(_, s)| s)
        .find(|s| s.name.ends_with(".cut") && s.ty == ValueType::Bool)
        .and_then(|s| record.series(&s.name))
        .and_then(|v| {
            v.into_iter()
                .find(|(_, x)| matches!(x, Value::Bool(true)))
                .map(|(t, _)| t.as_secs_f64())
        });
    let panel = |what: &str, values: &[(f64, f64)], half: Option<f64>| {
        // Left to right into the net: x = −(distance to go).
        let points: Vec<(f64, f64)> = (start..end).map(|k| (-d[k].1, values[k].1)).collect();
        let mut series = vec![Series {
            name: "the UAV (truth)".into(),
            points,
            style: Style::Line,
        }];
        if let Some(h) = half {
            series.push(Series {
                name: format!("captured within ±{h} m"),
                points: vec![(0.0, -h), (0.0, h)],
                style: Style::Bar,
            });
        }
        if let Some(tc) = cut_at
            && let Some(k) = (start..end).find(|&k| d[k].0 >= tc - 1e-9)
        {
            series.push(Series {
                name: format!("engine cut, {:.1} m to go", d[k].1),
                points: vec![(-d[k].1, values[k].1)],
                style: Style::Mark,
            });
        }
        Panel {
            title: format!("{what} error"),
            x_label: "along the approach [m], the net's plane at 0".into(),
            y_label: format!("{what} [m]"),
            series,
        }
    };
    Some(Figure {
        name: "approach".into(),
        title: format!("The last 150 m, in the net's frame ({net})"),
        columns: 1,
        legend: Legend::Right,
        panels: vec![
            panel("lateral (starboard +)", &lat, region.map(|r| r.half_width_m)),
            panel(
                if from_slope {
                    "vertical, from the glideslope (up +)"
                } else {
                    "vertical, above the net's centre"
                },
                &ver,
                region.map(|r| r.half_height_m),
            ),
        ],
    })
}

/// `uav1/airframe.position` → `uav1/airframe`.
fn owner(name: &str) -> String {
    name.rsplit_once('.').map_or(name, |(a, _)| a).to_string()
}

fn scalar_vs_time(record: &Record, name: &str) -> Vec<(f64, f64)> {
    record
        .series(name)
        .unwrap_or_default()
        .into_iter()
        .filter_map(|(t, v)| v.as_f64().map(|x| (t.as_secs_f64(), x)))
        .collect()
}

fn component_vs_time(record: &Record, name: &str, i: usize) -> Vec<(f64, f64)> {
    record
        .series(name)
        .unwrap_or_default()
        .into_iter()
        .filter_map(|(t, v)| match v {
            Value::Vec3(p) => Some((t.as_secs_f64(), p[i])),
            _ => None,
        })
        .collect()
}

/// Components `a` and `b` of a Vec3 signal. A sensor's samples from before it was
/// valid (its sibling `valid` is false, e.g. a DGPS receiver before its first fix)
/// are left out.
fn vec3_pairs(record: &Record, name: &str, a: usize, b: usize) -> Vec<(f64, f64)> {
    let valid: Option<std::collections::BTreeMap<u64, bool>> =
        record.series(&format!("{}.valid", owner(name))).map(|s| {
            s.into_iter()
                .map(|(t, v)| (t.0, matches!(v, Value::Bool(true))))
                .collect()
        });
    record
        .series(name)
        .unwrap_or_default()
        .into_iter()
        .filter(|(t, _)| valid.as_ref().is_none_or(|m| m.get(&t.0).copied().unwrap_or(true)))
        .filter_map(|(_, v)| match v {
            Value::Vec3(p) => Some((p[a], p[b])),
            _ => None,
        })
        .collect()
}

/// Draws every figure of the record at `run` (a run folder or record file), or of
/// the plan file at `run` (`.json`), into `out` as `NAME.png` and `NAME.svg`;
/// returns the files written.
pub fn plot_run(run: &Path, out: &Path) -> Result<Vec<PathBuf>, String> {
    if run.is_file() && run.extension().is_some_and(|e| e == "json") {
        let p = plan::read(run)?;
        let stem = run
            .file_stem()
            .map_or("plan".into(), |s| s.to_string_lossy().into_owned());
        std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
        let mut written = Vec::new();
        for f in &plan::figures_of_plan(&p, &stem) {
            written.extend(figure::render(f, out)?);
        }
        return Ok(written);
    }
    let record_path = if run.is_dir() {
        run.join("record")
    } else {
        run.to_path_buf()
    };
    let record = Record::open(&record_path).map_err(|e| e.to_string())?;
    let mut figs = figures_of(&record);
    let region = record_path.parent().and_then(capture_region);
    figs.extend(approach_figure(&record, region.as_ref()));
    figs.extend(formation::figures(&record, record_path.parent()));
    if figs.is_empty() {
        return Err(format!(
            "{}: the record holds no signal to plot; record some with `record: [(signals: [\"*\"])]`",
            record_path.display()
        ));
    }
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut written = Vec::new();
    for f in &figs {
        written.extend(figure::render(f, out)?);
    }
    Ok(written)
}

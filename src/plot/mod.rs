//! `shipland plot`: figures of a recorded run, as PNG and SVG (plotters).
//!
//! Order: open the record → pick the signals each figure wants by name and type →
//! lay the figure out as panels → draw it once per backend. Figures:
//! - `trajectory`: every `*.position` and `*.net_center` (Vec3 \[m\]) in three projections — top view
//!   (East–North), side view (East–Up) and front view (North–Up) — like the paper's
//!   figure 8;
//! - `attitude`: every `*.euler` (Vec3 \[rad\]) in degrees against time;
//! - `controls`: bank `*.phi`, load factor `*.n_z`, throttle `*.delta_t` and thrust
//!   `*.thrust` against time (figure 9);
//! - `signals`: every scalar signal against time, when none of the above applies.
//!
//! A plan file (`.json`, what `shipland plan` writes) is drawn by [`plan`] instead.
//!
//! A font is embedded (DejaVu Sans, `assets/fonts/`), so plotting needs no system
//! font libraries.

pub mod figure;
pub mod plan;

use figure::{Figure, Legend, Panel, Series, Style};
use shipland_framework::record::{Record, SignalInfo};
use shipland_framework::value::{Value, ValueType};
use std::path::{Path, PathBuf};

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
        let views = [
            ("top view", 0, 1, "East x [m]", "North y [m]"),
            ("side view", 0, 2, "East x [m]", "Up z [m]"),
            ("front view", 1, 2, "North y [m]", "Up z [m]"),
        ];
        let panels = views
            .iter()
            .map(|(title, a, b, xl, yl)| Panel {
                title: title.to_string(),
                x_label: xl.to_string(),
                y_label: yl.to_string(),
                series: positions
                    .iter()
                    .map(|s| Series {
                        name: if s.name.ends_with(".position") {
                            owner(&s.name)
                        } else {
                            s.name.clone()
                        },
                        points: vec3_pairs(record, &s.name, *a, *b),
                        style: Style::Line,
                    })
                    .collect(),
            })
            .collect();
        figs.push(Figure {
            name: "trajectory".into(),
            title: "Trajectories".into(),
            columns: 3,
            legend: Legend::Inside,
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
    let figs = figures_of(&record);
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

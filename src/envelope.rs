//! `shipland envelope RUN_DIR`: a campaign's outcomes cell by cell over the
//! operating envelope (wind direction × wind speed × sea state, the parameters it
//! varied), as a table, `envelope.csv`, `envelope.json` and polar figures.
//!
//! Order of work: `meta.json` (which parameters the campaign varied, in which
//! order) → `rows.jsonl` (each run's drawn values and results) → the cells →
//! the outputs.
//!
//! A run counts as **captured** when it ended in the net within the approaches
//! its path follower allowed; **first attempt** when on its first approach. A miss
//! is *explained* when the run was waved off at least once (the reasons are in its
//! results), *unexplained* when it ended outside the net with no wave-off.

use crate::plot::figure::{Figure, Legend, Panel, Series, Style, render_sized};
use clap::Args;
use serde::Serialize;
use shipland_framework::Error;
use shipland_framework::math;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// `shipland envelope`'s arguments.
#[derive(Args, Debug)]
pub struct EnvelopeArgs {
    /// The campaign's folder (what `shipland montecarlo` wrote).
    pub dir: PathBuf,
    /// The varied parameter that is the wind's direction (its value's last number is
    /// the bearing from the bow, in degrees).
    #[arg(long, default_value = "wind.from")]
    pub direction: String,
    /// The varied parameter that is the wind's speed (in kn if its name ends in
    /// `_kn`, else in m/s).
    #[arg(long, default_value = "wind.mean_speed_kn")]
    pub speed: String,
    /// The varied parameter that is the sea (its `hs_m` names the cell); `none` for
    /// a campaign that does not vary it.
    #[arg(long, default_value = "ship.sea")]
    pub sea: String,
    /// The capture rate to draw as the goal circle, in per cent.
    #[arg(long, default_value_t = 80.0)]
    pub goal: f64,
    /// Output folder [default: the campaign's folder].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// One cell's figures.
#[derive(Serialize, Debug, Default, Clone)]
pub struct Cell {
    pub sea: String,
    pub speed_mps: f64,
    pub bearing_deg: f64,
    pub runs: usize,
    pub captured: usize,
    pub captured_first_attempt: usize,
    pub runs_waved_off: usize,
    pub sent_away: usize,
    /// Ended outside the net with no wave-off.
    pub unexplained_misses: usize,
    pub stopped_by_error: usize,
    /// Median distance from the net's centre of those that met its plane, m.
    pub median_miss_m: Option<f64>,
    #[serde(skip)]
    misses: Vec<f64>,
}

impl Cell {
    fn rate(&self, k: usize) -> f64 {
        if self.runs == 0 {
            0.0
        } else {
            100.0 * k as f64 / self.runs as f64
        }
    }
}

fn invalid(msg: String) -> Error {
    Error::invalid(None, msg)
}

/// The last number in `s` (`ShipRelative(ship_course_deg: 0.0, bearing_deg: 30.0)` → 30).
fn last_number(s: &str) -> Option<f64> {
    let mut best = None;
    let mut cur = String::new();
    for ch in s.chars().chain(std::iter::once(' ')) {
        if ch.is_ascii_digit() || ch == '.' || ch == '-' || ch == 'e' && !cur.is_empty() {
            cur.push(ch);
        } else if !cur.is_empty() {
            if let Ok(x) = cur.parse::<f64>() {
                best = Some(x);
            }
            cur.clear();
        }
    }
    best
}

/// The label of a sea value: `Hs 1.25 m` from its `hs_m`, else the value itself.
fn sea_label(s: &str) -> String {
    match s
        .find("hs_m:")
        .and_then(|i| last_number(s[i + 5..].split(',').next().unwrap_or("")))
    {
        Some(hs) => format!("Hs {hs} m"),
        None => s.to_string(),
    }
}

fn read_json(path: &Path) -> Result<serde_json::Value, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| invalid(format!("{}: {e}", path.display())))?;
    serde_json::from_str(&text).map_err(|e| invalid(format!("{}: not JSON ({e})", path.display())))
}

/// The cells of the campaign in `a.dir`.
pub fn cells(a: &EnvelopeArgs) -> Result<Vec<Cell>, Error> {
    let meta = read_json(&a.dir.join("meta.json"))?;
    let vary: Vec<String> = meta["vary"]
        .as_array()
        .map(|v| v.iter().filter_map(|x| x.as_str().map(String::from)).collect())
        .unwrap_or_default();
    let index = |name: &str| -> Result<Option<usize>, Error> {
        if name == "none" {
            return Ok(None);
        }
        vary.iter().position(|v| v == name).map(Some).ok_or_else(|| {
            invalid(format!(
                "{}: the campaign does not vary `{name}` (it varies: {}); name the parameter with --direction, --speed or --sea",
                a.dir.display(),
                vary.join(", ")
            ))
        })
    };
    let (di, si, ei) = (index(&a.direction)?, index(&a.speed)?, index(&a.sea)?);
    let knots = a.speed.ends_with("_kn");
    let rows_path = a.dir.join("rows.jsonl");
    let text = std::fs::read_to_string(&rows_path).map_err(|e| invalid(format!("{}: {e}", rows_path.display())))?;
    let mut cells: BTreeMap<(String, i64, i64), Cell> = BTreeMap::new();
    for (n, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let at = || format!("{}:{}", rows_path.display(), n + 1);
        let row: serde_json::Value =
            serde_json::from_str(line).map_err(|e| invalid(format!("{}: not a run's row ({e})", at())))?;
        let varied = row["varied"].as_array().cloned().unwrap_or_default();
        let value = |i: Option<usize>| i.and_then(|i| varied.get(i)).and_then(|v| v.as_str()).unwrap_or("");
        let number = |i: Option<usize>, what: &str| -> Result<f64, Error> {
            last_number(value(i)).ok_or_else(|| invalid(format!("{}: the {what} `{}` has no number", at(), value(i))))
        };
        let bearing = number(di, "wind direction")?.rem_euclid(360.0);
        let speed = number(si, "wind speed")? * if knots { 1852.0 / 3600.0 } else { 1.0 };
        let sea = if ei.is_some() {
            sea_label(value(ei))
        } else {
            "as shipped".into()
        };
        // Keys rounded to 0.01 for grouping.
        let key = (
            sea.clone(),
            (speed * 100.0).round() as i64,
            (bearing * 100.0).round() as i64,
        );
        let cell = cells.entry(key).or_insert_with(|| Cell {
            sea,
            speed_mps: (speed * 100.0).round() / 100.0,
            bearing_deg: (bearing * 100.0).round() / 100.0,
            ..Cell::default()
        });
        cell.runs += 1;
        let res = &row["results"];
        let stop = row["stop"].as_str().unwrap_or("");
        if stop == "error" || stop == "refused" {
            cell.stopped_by_error += 1;
            continue;
        }
        let get = |suffix: &str| -> Option<&serde_json::Value> {
            res.as_object()
                .and_then(|m| m.iter().find(|(k, _)| k.ends_with(suffix)).map(|(_, v)| v))
        };
        let captured = get("impact.captured").and_then(|v| v.as_bool()) == Some(true);
        let attempts = get("approach.attempts").and_then(|v| v.as_f64()).unwrap_or(1.0);
        let waved = get("approach.wave_offs").and_then(|v| v.as_f64()).unwrap_or(0.0);
        if captured {
            cell.captured += 1;
            if attempts == 1.0 {
                cell.captured_first_attempt += 1;
            }
        } else if waved == 0.0 {
            cell.unexplained_misses += 1;
        }
        if waved > 0.0 {
            cell.runs_waved_off += 1;
        }
        if get("approach.sent_away").and_then(|v| v.as_bool()) == Some(true) {
            cell.sent_away += 1;
        }
        if get("impact.missed_plane").and_then(|v| v.as_bool()) == Some(false)
            && let Some(m) = get("impact.error_m").and_then(|v| v.as_f64())
        {
            cell.misses.push(m);
        }
    }
    let mut out: Vec<Cell> = cells.into_values().collect();
    for c in &mut out {
        c.misses.sort_by(f64::total_cmp);
        c.median_miss_m = (!c.misses.is_empty()).then(|| {
            let n = c.misses.len();
            if n % 2 == 1 {
                c.misses[n / 2]
            } else {
                0.5 * (c.misses[n / 2 - 1] + c.misses[n / 2])
            }
        });
    }
    if out.is_empty() {
        return Err(invalid(format!("{}: no runs", rows_path.display())));
    }
    Ok(out)
}

/// The polar figure: per sea state a panel, per wind speed a closed line of the
/// capture rate against the bearing the wind comes from (the bow up, starboard
/// right), and the goal's circle.
fn figure(cells: &[Cell], goal: f64) -> Figure {
    let mut seas: Vec<&str> = cells.iter().map(|c| c.sea.as_str()).collect();
    seas.dedup();
    let polar = |rate: f64, bearing: f64| {
        let (s, c) = math::sin_cos(bearing.to_radians());
        (rate * s, rate * c)
    };
    let circle = |r: f64| (0..=72).map(|k| polar(r, 5.0 * k as f64)).collect::<Vec<_>>();
    let panels = seas
        .iter()
        .map(|sea| {
            let mut series = vec![
                Series {
                    name: "100 %".into(),
                    points: circle(100.0),
                    style: Style::Line,
                },
                Series {
                    name: format!("goal {goal} %"),
                    points: circle(goal),
                    style: Style::Line,
                },
            ];
            let mut speeds: Vec<f64> = cells.iter().filter(|c| c.sea == *sea).map(|c| c.speed_mps).collect();
            speeds.sort_by(f64::total_cmp);
            speeds.dedup();
            for v in speeds {
                let mut ring: Vec<&Cell> = cells.iter().filter(|c| c.sea == *sea && c.speed_mps == v).collect();
                ring.sort_by(|a, b| a.bearing_deg.total_cmp(&b.bearing_deg));
                let mut points: Vec<(f64, f64)> =
                    ring.iter().map(|c| polar(c.rate(c.captured), c.bearing_deg)).collect();
                if let Some(first) = points.first().copied() {
                    points.push(first);
                }
                series.push(Series {
                    name: format!("wind {v:.0} m/s"),
                    points,
                    style: Style::Line,
                });
            }
            Panel {
                title: format!("{sea}: captured [%] by where the wind comes from"),
                x_label: "starboard →".into(),
                y_label: "bow ↑".into(),
                series,
            }
        })
        .collect();
    Figure {
        name: "envelope".into(),
        title: "Capture rate over the envelope (within the allowed approaches)".into(),
        columns: seas.len().clamp(1, 3),
        panels,
        legend: Legend::Right,
    }
}

/// Runs `shipland envelope`: prints the table, writes the files.
pub fn run(a: &EnvelopeArgs) -> Result<(), Error> {
    let cells = cells(a)?;
    let out = a.out.clone().unwrap_or_else(|| a.dir.clone());
    std::fs::create_dir_all(&out).map_err(|e| invalid(format!("{}: {e}", out.display())))?;
    // The table: per sea state and speed a row, per bearing a column.
    let mut bearings: Vec<f64> = cells.iter().map(|c| c.bearing_deg).collect();
    bearings.sort_by(f64::total_cmp);
    bearings.dedup();
    let mut seas: Vec<&str> = cells.iter().map(|c| c.sea.as_str()).collect();
    seas.dedup();
    println!("captured % (runs) by the bearing the wind comes from, off the bow:");
    let head: Vec<String> = bearings.iter().map(|b| format!("{b:>10.0}°")).collect();
    println!("{:<12} {:>8} {}", "sea", "wind", head.join(""));
    for sea in &seas {
        let mut speeds: Vec<f64> = cells.iter().filter(|c| c.sea == *sea).map(|c| c.speed_mps).collect();
        speeds.sort_by(f64::total_cmp);
        speeds.dedup();
        for v in speeds {
            let row: Vec<String> = bearings
                .iter()
                .map(|b| {
                    match cells
                        .iter()
                        .find(|c| c.sea == *sea && c.speed_mps == v && c.bearing_deg == *b)
                    {
                        Some(c) => format!("{:>6.0} ({:>2})", c.rate(c.captured), c.runs),
                        None => format!("{:>11}", "—"),
                    }
                })
                .collect();
            println!("{:<12} {:>6.1} m/s {}", sea, v, row.join(""));
        }
    }
    let total: usize = cells.iter().map(|c| c.runs).sum();
    let sum = |f: fn(&Cell) -> usize| cells.iter().map(f).sum::<usize>();
    println!(
        "{} runs in {} cells: captured {:.1} % ({:.1} % on the first approach); {} waved off at least once, {} sent away; {} ended outside the net with no wave-off; {} stopped by an error",
        total,
        cells.len(),
        100.0 * sum(|c| c.captured) as f64 / total as f64,
        100.0 * sum(|c| c.captured_first_attempt) as f64 / total as f64,
        sum(|c| c.runs_waved_off),
        sum(|c| c.sent_away),
        sum(|c| c.unexplained_misses),
        sum(|c| c.stopped_by_error),
    );
    let below: Vec<&Cell> = cells.iter().filter(|c| c.rate(c.captured) < a.goal).collect();
    println!(
        "{} of {} cells below the goal of {} % captured",
        below.len(),
        cells.len(),
        a.goal
    );
    // The files.
    let mut csv = String::from(
        "sea,wind_mps,bearing_deg,runs,captured,captured_first_attempt,runs_waved_off,sent_away,unexplained_misses,stopped_by_error,captured_pct,first_attempt_pct,median_miss_m\n",
    );
    for c in &cells {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{:.1},{:.1},{}\n",
            c.sea,
            c.speed_mps,
            c.bearing_deg,
            c.runs,
            c.captured,
            c.captured_first_attempt,
            c.runs_waved_off,
            c.sent_away,
            c.unexplained_misses,
            c.stopped_by_error,
            c.rate(c.captured),
            c.rate(c.captured_first_attempt),
            c.median_miss_m.map_or(String::new(), |m| format!("{m:.3}"))
        ));
    }
    let write = |name: &str, text: &str| -> Result<PathBuf, Error> {
        let p = out.join(name);
        std::fs::write(&p, text).map_err(|e| invalid(format!("{}: {e}", p.display())))?;
        Ok(p)
    };
    let csv_path = write("envelope.csv", &csv)?;
    let json = serde_json::to_string_pretty(&cells).map_err(|e| invalid(e.to_string()))?;
    let json_path = write("envelope.json", &json)?;
    // Panels about square in their plotting area, beside the legend.
    let figs = render_sized(&figure(&cells, a.goal), &out, (660, 500)).map_err(invalid)?;
    for p in [csv_path, json_path].iter().chain(figs.iter()) {
        println!("  {}", p.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_numbers_of_the_varied_values_are_read() {
        assert_eq!(
            last_number("ShipRelative(ship_course_deg: 0.0, bearing_deg: 30.0)"),
            Some(30.0)
        );
        assert_eq!(last_number("19.438444924406046"), Some(19.438444924406046));
        assert_eq!(last_number("-12.5"), Some(-12.5));
        assert_eq!(last_number("Calm"), None);
        assert_eq!(
            sea_label("(hs_m: 1.25, t0_s: 7.5, spectrum: PiersonMoskowitz, wave_from_deg: 90.0)"),
            "Hs 1.25 m"
        );
    }
}

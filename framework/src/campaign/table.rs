//! `runs.csv`: one row per run, sorted by run index, written a line at a time
//! ([`super::output`] streams the rows).
//!
//! Columns: `run`, `seed`, one per varied parameter (its `set` name), `stop`,
//! `stop_time_s`, then every reported result (`component.key`) that any run has,
//! in name order. Floats are printed to round-trip exactly; a result a run did not
//! report is an empty cell.

use super::rows::Row;

fn cell(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// A JSON result as a CSV cell.
pub fn json_cell(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Null => String::new(),
        serde_json::Value::Bool(b) => b.to_string(),
        serde_json::Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) if !n.is_f64() => i.to_string(),
            (_, Some(f)) => format!("{f:?}"),
            _ => n.to_string(),
        },
        serde_json::Value::String(s) => cell(s),
        other => cell(&other.to_string()),
    }
}

/// The header line of `runs.csv`: `vary` names the varied parameters in order,
/// `columns` the result columns.
pub fn csv_header(vary: &[String], columns: &[String]) -> String {
    let mut head = vec!["run".to_string(), "seed".to_string()];
    head.extend(vary.iter().map(|v| cell(v)));
    head.extend(["stop".to_string(), "stop_time_s".to_string()]);
    head.extend(columns.iter().map(|c| cell(c)));
    head.join(",") + "\n"
}

/// One line of `runs.csv`.
pub fn csv_line(r: &Row, columns: &[String]) -> String {
    let mut line = vec![r.run.to_string(), r.seed.to_string()];
    line.extend(r.varied.iter().map(|v| cell(v)));
    line.extend([cell(&r.stop), format!("{:?}", r.stop_time_s)]);
    line.extend(
        columns
            .iter()
            .map(|c| r.results.get(c).map(json_cell).unwrap_or_default()),
    );
    line.join(",") + "\n"
}

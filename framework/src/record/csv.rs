//! Exporting a record, or some of its signals, as a CSV table that
//! `pandas.read_csv` reads as it is.
//!
//! The first column is `time_s`, the sample time in seconds written exactly from
//! the integer nanoseconds (always with a decimal point, so it reads as a float).
//! Then one column per scalar component of each selected signal, in header order,
//! named as in [`scalar`](super::scalar) with the unit in brackets:
//! `uav1/gps.position.x [m]`, `w[3] [rad/s]`, `ref.valid [1]`.
//!
//! Rows are the union of the sample times of the groups the selected signals
//! belong to. Each cell holds the latest sample of its signal at or before the
//! row's time (sample and hold), and is empty before the signal's first sample.
//!
//! Cells: an `f64` in the shortest form that parses back to the same bits, always
//! with a decimal point or an exponent so it reads as a float (`3.0`, `-0.0`,
//! `0.1`, `1e-7`, `1e16`; `NaN`, `inf`, `-inf`), as Rust's `{:?}` prints it; an
//! `i64` in decimal; a bool as `true` or `false`; bytes as
//! `0x` and lowercase hex (`0x` alone for an empty packet, so it is not mistaken
//! for a missing value, and hex digits are never read as a number). A cell holding
//! a comma, quote or line break is quoted as RFC 4180 says. Lines end with `\n`.

use super::error::{RecordError, list_names};
use super::glob::glob_match;
use super::reader::Record;
use super::scalar::{component_names, components};
use crate::time::{NANOS_PER_SEC, Time};
use crate::value::Value;
use std::io::Write;

/// One selected signal: where its samples are and how many columns it spans.
struct Column {
    group: usize,
    index: usize,
    width: usize,
}

/// Writes `record` as CSV to `out`; returns the number of data rows.
///
/// `pattern` selects signals by name: comma-separated [glob](super::glob_match)
/// patterns, each trimmed, a signal kept if any matches; `None` keeps them all.
/// A pattern that matches no signal is an error naming it and some signals that
/// exist.
pub fn export_csv(record: &Record, pattern: Option<&str>, out: &mut dyn Write) -> Result<usize, RecordError> {
    let columns = select(record, pattern)?;
    let io = |source| RecordError::Io {
        op: "write",
        file: "CSV output".to_string(),
        source,
    };

    let mut line = String::from("time_s");
    for c in &columns {
        let s = &record.header().groups[c.group].signals[c.index];
        for (name, unit) in component_names(&s.name, &s.ty, &s.unit) {
            line.push(',');
            push_cell(&mut line, &format!("{name} [{unit}]"));
        }
    }
    line.push('\n');
    out.write_all(line.as_bytes()).map_err(io)?;

    // Merge the sample times of the groups in use; `latest[g]` is the index of the
    // latest sample of group g at or before the current row.
    let groups = record.header().groups.len();
    let mut used = vec![false; groups];
    for c in &columns {
        used[c.group] = true;
    }
    let samples: Vec<&[(Time, Vec<Value>)]> = (0..groups)
        .map(|g| if used[g] { record.samples(g).unwrap_or(&[]) } else { &[] })
        .collect();
    let mut next = vec![0usize; groups];
    let mut latest: Vec<Option<usize>> = vec![None; groups];
    let mut rows = 0;
    while let Some(t) = (0..groups).filter_map(|g| samples[g].get(next[g]).map(|s| s.0)).min() {
        for g in 0..groups {
            if samples[g].get(next[g]).is_some_and(|s| s.0 == t) {
                latest[g] = Some(next[g]);
                next[g] += 1;
            }
        }
        line.clear();
        push_time(&mut line, t);
        for c in &columns {
            match latest[c.group] {
                Some(i) => {
                    for v in components(&samples[c.group][i].1[c.index]) {
                        line.push(',');
                        push_scalar(&mut line, &v);
                    }
                }
                None => (0..c.width).for_each(|_| line.push(',')),
            }
        }
        line.push('\n');
        out.write_all(line.as_bytes()).map_err(io)?;
        rows += 1;
    }
    out.flush().map_err(io)?;
    Ok(rows)
}

/// The signals `pattern` selects, in header order.
fn select(record: &Record, pattern: Option<&str>) -> Result<Vec<Column>, RecordError> {
    let patterns: Option<Vec<&str>> = pattern.map(|p| p.split(',').map(str::trim).filter(|p| !p.is_empty()).collect());
    let no_match = |p: &str| RecordError::NoSignalMatches {
        file: record.file().to_string(),
        pattern: p.to_string(),
        available: list_names(record.signals().map(|(_, s)| s.name.as_str()), 5),
        count: record.signals().count(),
    };
    if let (Some(p), Some(list)) = (pattern, &patterns) {
        if list.is_empty() {
            return Err(no_match(p));
        }
        if let Some(unused) = list
            .iter()
            .find(|p| !record.signals().any(|(_, s)| glob_match(p, &s.name)))
        {
            return Err(no_match(unused));
        }
    }
    let mut columns = Vec::new();
    for (g, gi) in record.header().groups.iter().enumerate() {
        for (i, s) in gi.signals.iter().enumerate() {
            if patterns
                .as_ref()
                .is_none_or(|list| list.iter().any(|p| glob_match(p, &s.name)))
            {
                let width = component_names(&s.name, &s.ty, &s.unit).len();
                columns.push(Column {
                    group: g,
                    index: i,
                    width,
                });
            }
        }
    }
    Ok(columns)
}

/// Seconds, exactly, with at least one decimal: `0.0`, `12.34`, `0.000000001`.
fn push_time(line: &mut String, t: Time) {
    let (secs, frac) = (t.nanos() / NANOS_PER_SEC, t.nanos() % NANOS_PER_SEC);
    let digits = format!("{frac:09}");
    let digits = digits.trim_end_matches('0');
    line.push_str(&format!("{secs}.{}", if digits.is_empty() { "0" } else { digits }));
}

fn push_scalar(line: &mut String, v: &Value) {
    match v {
        Value::F64(x) => line.push_str(&fmt_f64(*x)),
        Value::Bytes(_) => {
            line.push_str("0x");
            line.push_str(&v.to_string());
        }
        // Scalars only: I64 and Bool print as they are.
        _ => line.push_str(&v.to_string()),
    }
}

/// The shortest text that parses back to the same `f64`, always with a decimal
/// point or an exponent so that pandas reads a float (Rust's `{:?}` for `f64`).
pub(crate) fn fmt_f64(x: f64) -> String {
    format!("{x:?}")
}

/// Appends one cell, quoted if it must be.
fn push_cell(line: &mut String, cell: &str) {
    if cell.contains([',', '"', '\n', '\r']) {
        line.push('"');
        line.push_str(&cell.replace('"', "\"\""));
        line.push('"');
    } else {
        line.push_str(cell);
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixture::{all_types_header, all_types_values, completed, record_of, sig};
    use super::super::{GroupInfo, RecordHeader};
    use super::*;
    use crate::value::ValueType;
    use proptest::prelude::*;

    /// Group 0: a Vec3 every 20 ms from 0 s; group 1: an f64 every 30 ms from 30 ms.
    fn two_rates() -> Record {
        let header = RecordHeader {
            graph_name: "two_rates".into(),
            master_seed: 1,
            base_step_ns: 10_000_000,
            groups: vec![
                GroupInfo {
                    period_ns: 20_000_000,
                    signals: vec![sig("uav1/gps.position", ValueType::Vec3, "m")],
                },
                GroupInfo {
                    period_ns: 30_000_000,
                    signals: vec![sig("ship/deck.z", ValueType::F64, "m")],
                },
            ],
            blocks: Vec::new(),
            wiring: Vec::new(),
            overrides: Vec::new(),
            files: Vec::new(),
        };
        let mut samples = Vec::new();
        for step in 0..7u64 {
            let t = step * 10_000_000;
            if step % 2 == 0 {
                samples.push((0, t, vec![Value::Vec3([(step / 2) as f64, 0.1, -1e-7])]));
            }
            if step % 3 == 0 && step > 0 {
                samples.push((1, t, vec![Value::F64((step / 3) as f64 / 3.0)]));
            }
        }
        record_of(header, &samples, completed(60_000_000))
    }

    fn csv(r: &Record, pattern: Option<&str>) -> (String, usize) {
        let mut out = Vec::new();
        let rows = export_csv(r, pattern, &mut out).unwrap();
        (String::from_utf8(out).unwrap(), rows)
    }

    #[test]
    fn two_rates_give_the_union_of_times_with_sample_and_hold() {
        let (text, rows) = csv(&two_rates(), None);
        assert_eq!(
            text,
            "time_s,uav1/gps.position.x [m],uav1/gps.position.y [m],uav1/gps.position.z [m],ship/deck.z [m]\n\
             0.0,0.0,0.1,-1e-7,\n\
             0.02,1.0,0.1,-1e-7,\n\
             0.03,1.0,0.1,-1e-7,0.3333333333333333\n\
             0.04,2.0,0.1,-1e-7,0.3333333333333333\n\
             0.06,3.0,0.1,-1e-7,0.6666666666666666\n"
        );
        assert_eq!(rows, 5);
    }

    #[test]
    fn patterns_select_signals_and_their_times() {
        let r = two_rates();
        assert_eq!(
            csv(&r, Some("ship/*")),
            (
                "time_s,ship/deck.z [m]\n0.03,0.3333333333333333\n0.06,0.6666666666666666\n".into(),
                2
            )
        );
        assert_eq!(csv(&r, Some(" *deck* , uav?/gps.position ")).1, 5);
        let mut out = Vec::new();
        assert_eq!(
            export_csv(&r, Some("uav1/*,uav2/*"), &mut out).unwrap_err().to_string(),
            "mem: no signal matches \"uav2/*\"; signals in this record include: uav1/gps.position, ship/deck.z (2 in all)"
        );
        assert_eq!(
            export_csv(&r, Some(" , "), &mut out).unwrap_err().to_string(),
            "mem: no signal matches \" , \"; signals in this record include: uav1/gps.position, ship/deck.z (2 in all)"
        );
    }

    #[test]
    fn every_type_spreads_over_named_columns() {
        let r = record_of(
            all_types_header(),
            &[(0, 0, all_types_values(0)), (0, 10_000_000, all_types_values(3))],
            completed(10_000_000),
        );
        let (text, rows) = csv(&r, None);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines[0],
            "time_s,uav1/gps.position.x [m],uav1/gps.position.y [m],uav1/gps.position.z [m],uav1/ctl.gain [1],\
             uav1/ctl.mode [1],uav1/ctl.armed [1],uav1/imu.w[0] [rad/s],uav1/imu.w[1] [rad/s],uav1/imu.w[2] [rad/s],\
             uav1/imu.w[3] [rad/s],ref.p.x [m],ref.p.y [m],ref.p.z [m],ref.mode [1],ref.valid [1],radio.tx [1],ship/deck.z [m]"
        );
        assert_eq!(
            lines[1],
            "0.0,0.0,-0.0,NaN,NaN,-9223372036854775808,false,0.0,0.3333333333333333,-1e-300,1e300,1.5,0.0,-2.5,0,true,0x,"
        );
        assert_eq!(
            lines[2],
            "0.01,3.0,-0.30000000000000004,inf,NaN,-9223372036854775805,true,3.0,0.3333333333333333,-1e-300,1e300,1.5,3.0,-2.5,-3,false,0x000102,"
        );
        assert_eq!(rows, 2);
    }

    #[test]
    fn cells_with_commas_or_quotes_are_quoted() {
        let header = RecordHeader {
            graph_name: "q".into(),
            master_seed: 0,
            base_step_ns: 1,
            groups: vec![GroupInfo {
                period_ns: 1,
                signals: vec![sig("a,b \"c\"", ValueType::I64, "m")],
            }],
            blocks: Vec::new(),
            wiring: Vec::new(),
            overrides: Vec::new(),
            files: Vec::new(),
        };
        let r = record_of(header, &[(0, 1, vec![Value::I64(-1)])], completed(1));
        assert_eq!(csv(&r, None).0, "time_s,\"a,b \"\"c\"\" [m]\"\n0.000000001,-1\n");
    }

    #[test]
    fn times_are_exact_decimals() {
        let mut s = String::new();
        for (ns, text) in [
            (0, "0.0"),
            (12_340_000_000, "12.34"),
            (5_000_000_000, "5.0"),
            (1, "0.000000001"),
        ] {
            s.clear();
            push_time(&mut s, Time(ns));
            assert_eq!(s, text);
        }
    }

    proptest! {
        #[test]
        fn floats_print_so_they_parse_back_to_the_same_bits(bits in any::<u64>()) {
            let x = f64::from_bits(bits);
            let text = fmt_f64(x);
            let back: f64 = text.parse().unwrap();
            prop_assert!(back.to_bits() == bits || (x.is_nan() && back.is_nan()), "{} -> {}", x, text);
        }
    }
}

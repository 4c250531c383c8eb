//! Comparing two records bit for bit, and naming the first difference.
//!
//! [`compare`] returns [`Comparison::Identical`] exactly when the two files are
//! byte-identical (the format has one encoding per content), and otherwise the
//! first [`Divergence`], looked for in this order:
//!
//! 1. the shape of the headers: the set of signal names, then each signal's type,
//!    unit and period (in `a`'s header order), then how signals are grouped and
//!    ordered, then the base step;
//! 2. the samples, in time order: the earliest sample time at which the two differ
//!    (a value, a sample time, or a sample one record has and the other lacks);
//!    within one time, the group first in the header, and within a sample the
//!    first signal and component that differ;
//! 3. the end blocks: stop time, status, reason;
//! 4. the run's identity: master seed, then graph name. These come last so that
//!    two seeds, or two copies of a graph, can be compared for where their values
//!    part.
//!
//! Values are compared by their bits: `0.0` and `-0.0` differ, and two NaNs are
//! equal only with the same payload. A component is named as in
//! [`scalar`](super::scalar) (`uav1/gps.position.z`, `ref.w[2]`, `ref.p.x`), the
//! same name as its CSV column. Floats that differ also get their distance in
//! units in the last place ([`ulp_distance`]). In messages, `a` is the first
//! record given and `b` the second.

use super::error::list_names;
use super::format::SignalInfo;
use super::reader::{Record, Sample};
use super::scalar::{component_names, components};
use crate::time::Time;
use crate::value::Value;
use std::collections::BTreeMap;
use std::fmt;

/// The outcome of [`compare`].
#[derive(Clone, Debug, PartialEq)]
pub enum Comparison {
    /// The records are the same bit for bit.
    Identical {
        samples: usize,
        signals: usize,
    },
    Differs(Divergence),
}

/// The first difference between two records (see the module doc for the order).
#[derive(Clone, Debug, PartialEq)]
pub enum Divergence {
    /// The headers differ: different signals, types, units, rates, grouping, base
    /// step, seed or graph name.
    Header { what: String },
    /// One scalar component differs at `time`; `a` and `b` are `F64`, `I64`, `Bool`
    /// or `Bytes` values; `ulps` is set for two floats that are not NaN.
    Value {
        time: Time,
        signal: String,
        a: Value,
        b: Value,
        ulps: Option<u64>,
    },
    /// The records sample a group at different times, or one has a sample the other
    /// lacks.
    Sample { time: Time, what: String },
    /// The end blocks differ.
    End { what: String },
}

/// Distance between two floats in units in the last place: how many `f64` values
/// lie between them, plus one, counted on the line of all floats ordered by value.
///
/// The bit patterns are mapped to integers that keep the float order (positive
/// floats get the sign bit set; negative ones have all bits inverted), and the
/// distance is the difference of those integers. So `1.0` and `1.0.next_up()` are
/// 1 apart, `-0.0` and `0.0` are also 1 apart (they are different bit patterns,
/// and a bit-for-bit comparison must not call them 0 apart), and the smallest
/// positive and negative subnormals are 3 apart (−min, −0, +0, +min). Equal bits
/// give `Some(0)`, NaN included; otherwise a NaN gives `None`.
pub fn ulp_distance(a: f64, b: f64) -> Option<u64> {
    if a.to_bits() == b.to_bits() {
        return Some(0);
    }
    if a.is_nan() || b.is_nan() {
        return None;
    }
    Some(ordered(a).abs_diff(ordered(b)))
}

fn ordered(x: f64) -> u64 {
    let bits = x.to_bits();
    if bits >> 63 == 1 { !bits } else { bits | 1 << 63 }
}

/// Compares two records; see the module doc.
pub fn compare(a: &Record, b: &Record) -> Comparison {
    match first_divergence(a, b) {
        Some(d) => Comparison::Differs(d),
        None => Comparison::Identical {
            samples: a.sample_count(),
            signals: a.signals().count(),
        },
    }
}

fn first_divergence(a: &Record, b: &Record) -> Option<Divergence> {
    let header = |what: String| Some(Divergence::Header { what });
    let (ha, hb) = (a.header(), b.header());

    // 1. Shape of the headers.
    let by_name = |r: &Record| -> BTreeMap<String, (u64, SignalInfo)> {
        r.signals()
            .map(|(g, s)| (s.name.clone(), (r.header().groups[g].period_ns, s.clone())))
            .collect()
    };
    let (na, nb) = (by_name(a), by_name(b));
    let only_a: Vec<&str> = na.keys().filter(|k| !nb.contains_key(*k)).map(String::as_str).collect();
    let only_b: Vec<&str> = nb.keys().filter(|k| !na.contains_key(*k)).map(String::as_str).collect();
    if !only_a.is_empty() || !only_b.is_empty() {
        let side = |label: &str, names: &[&str]| match names {
            [] => format!("none only in {label}"),
            _ => format!("only in {label}: {}", list_names(names.iter().copied(), 5)),
        };
        return header(format!(
            "the signals differ: {}; {}",
            side("a", &only_a),
            side("b", &only_b)
        ));
    }
    for (_, s) in a.signals() {
        let ((pa, sa), (pb, sb)) = (&na[&s.name], &nb[&s.name]);
        if sa.ty != sb.ty {
            return header(format!("signal {}: type {} vs {}", s.name, sa.ty, sb.ty));
        }
        // By the text as written: records that spell a unit differently are not the same bytes.
        if sa.unit.as_str() != sb.unit.as_str() {
            return header(format!("signal {}: unit {} vs {}", s.name, sa.unit, sb.unit));
        }
        if pa != pb {
            return header(format!("signal {}: period {} vs {}", s.name, Time(*pa), Time(*pb)));
        }
    }
    // Same signals with the same periods: what is left is how they are grouped.
    let prefix = "the signals are grouped or ordered differently";
    for g in 0..ha.groups.len().max(hb.groups.len()) {
        let (Some(ga), Some(gb)) = (ha.groups.get(g), hb.groups.get(g)) else {
            let side = if g < ha.groups.len() { "a" } else { "b" };
            return header(format!("{prefix}: only {side} has a group {g}"));
        };
        let mismatch = ga.signals.iter().zip(&gb.signals).position(|(x, y)| x.name != y.name);
        if let Some(i) = mismatch {
            return header(format!(
                "{prefix}: signal {} of group {g} is {} in a but {} in b",
                i + 1,
                ga.signals[i].name,
                gb.signals[i].name
            ));
        }
        if ga.signals.len() != gb.signals.len() {
            return header(format!(
                "{prefix}: group {g} has {} signals in a but {} in b",
                ga.signals.len(),
                gb.signals.len()
            ));
        }
    }
    if ha.base_step_ns != hb.base_step_ns {
        return header(format!(
            "base step {} vs {}",
            Time(ha.base_step_ns),
            Time(hb.base_step_ns)
        ));
    }

    // 2. Samples: the groups are now the same, so compare them group by group and
    // keep the earliest divergence (ties go to the group first in the header).
    let mut first: Option<Divergence> = None;
    for (g, gi) in ha.groups.iter().enumerate() {
        let (sa, sb) = (a.samples(g).unwrap_or(&[]), b.samples(g).unwrap_or(&[]));
        if let Some(d) = group_divergence(g, &gi.signals, sa, sb) {
            let earlier = match (&first, &d) {
                (None, _) => true,
                (Some(f), d) => time_of(d) < time_of(f),
            };
            if earlier {
                first = Some(d);
            }
        }
    }
    if first.is_some() {
        return first;
    }

    // 3. End blocks.
    let (ea, eb) = (a.end(), b.end());
    let end = |what: String| Some(Divergence::End { what });
    if ea.stop_time != eb.stop_time {
        return end(format!("stop time t = {} vs t = {}", ea.stop_time, eb.stop_time));
    }
    if ea.status != eb.status {
        return end(format!("status {} vs {}", ea.status, eb.status));
    }
    if ea.reason != eb.reason {
        return end(format!("reason {:?} vs {:?}", ea.reason, eb.reason));
    }

    // 4. Identity of the run.
    if ha.master_seed != hb.master_seed {
        return header(format!("master seed {} vs {}", ha.master_seed, hb.master_seed));
    }
    if ha.graph_name != hb.graph_name {
        return header(format!("graph name {:?} vs {:?}", ha.graph_name, hb.graph_name));
    }
    if ha.blocks != hb.blocks || ha.wiring != hb.wiring || ha.overrides != hb.overrides {
        return header(
            "the models' descriptions differ (components, their rates, wiring or outside overrides), though every sample is the same".into(),
        );
    }
    if ha.files != hb.files {
        let show = |f: &[super::format::FileInfo]| {
            let v: Vec<String> = f
                .iter()
                .map(|f| format!("{} {}", f.name, &f.sha256[..f.sha256.len().min(12)]))
                .collect();
            if v.is_empty() { "none".to_string() } else { v.join(", ") }
        };
        return header(format!(
            "the files the models read differ ({} vs {}: another build of a plugin, another FMU or table), though every sample is the same",
            show(&ha.files),
            show(&hb.files)
        ));
    }
    None
}

/// Compares only the signals of `a` matching any of `patterns` (`*` and `?`) with the
/// same signals of `b`, sample by sample: what a replay of one part is checked with.
/// The two records may hold other signals, group them otherwise and end otherwise.
/// `Err` when a pattern matches no signal of `a`, or `b` lacks one that matches.
pub fn compare_signals(a: &Record, b: &Record, patterns: &[String]) -> Result<Comparison, String> {
    let mut names: Vec<&SignalInfo> = Vec::new();
    for p in patterns {
        let matched: Vec<&SignalInfo> = a
            .signals()
            .map(|(_, s)| s)
            .filter(|s| super::glob_match(p, &s.name))
            .collect();
        if matched.is_empty() {
            return Err(format!(
                "{}: no signal matches `{p}`; its signals are {}",
                a.file(),
                list_names(a.signals().map(|(_, s)| s.name.as_str()), 8)
            ));
        }
        for s in matched {
            if !names.iter().any(|n| n.name == s.name) {
                names.push(s);
            }
        }
    }
    let mut first: Option<Divergence> = None;
    let mut samples = 0;
    for s in &names {
        let Some((gb, ib)) = b.find_signal(&s.name) else {
            return Err(format!("{}: no signal {} (it is in {})", b.file(), s.name, a.file()));
        };
        let sb = &b.header().groups[gb].signals[ib];
        if sb.ty != s.ty || sb.unit.as_str() != s.unit.as_str() {
            return Ok(Comparison::Differs(Divergence::Header {
                what: format!(
                    "signal {}: {} [{}] in a, {} [{}] in b",
                    s.name, s.ty, s.unit, sb.ty, sb.unit
                ),
            }));
        }
        let (xa, xb) = (
            a.series(&s.name).unwrap_or_default(),
            b.series(&s.name).unwrap_or_default(),
        );
        samples += xa.len();
        for i in 0..xa.len().max(xb.len()) {
            let d = match (xa.get(i), xb.get(i)) {
                (Some((ta, va)), Some((tb, vb))) if ta == tb => {
                    if same_bits(va, vb) {
                        continue;
                    }
                    value_divergence(*ta, s, va, vb)
                }
                (Some((ta, _)), Some((tb, _))) => Divergence::Sample {
                    time: (*ta).min(*tb),
                    what: format!(
                        "signal {}: sample {} is at t = {ta} in a but at t = {tb} in b",
                        s.name,
                        i + 1
                    ),
                },
                (Some((t, _)), None) => Divergence::Sample {
                    time: *t,
                    what: format!("signal {}: a has a sample at t = {t} that b lacks", s.name),
                },
                (None, Some((t, _))) => Divergence::Sample {
                    time: *t,
                    what: format!("signal {}: b has a sample at t = {t} that a lacks", s.name),
                },
                (None, None) => break,
            };
            if first.as_ref().is_none_or(|f| time_of(&d) < time_of(f)) {
                first = Some(d);
            }
            break;
        }
    }
    Ok(match first {
        Some(d) => Comparison::Differs(d),
        None => Comparison::Identical {
            samples,
            signals: names.len(),
        },
    })
}

fn time_of(d: &Divergence) -> Time {
    match d {
        Divergence::Value { time, .. } | Divergence::Sample { time, .. } => *time,
        // Only sample divergences are ranked by time.
        Divergence::Header { .. } | Divergence::End { .. } => Time(u64::MAX),
    }
}

/// The first difference between the samples of one group in `a` and in `b`.
fn group_divergence(g: usize, signals: &[SignalInfo], sa: &[Sample], sb: &[Sample]) -> Option<Divergence> {
    let label = || match signals {
        [one] => format!("group {g} ({})", one.name),
        _ => format!("group {g} ({}, …)", signals[0].name),
    };
    let last = |s: &[Sample]| match s.last() {
        Some((t, _)) => format!("{} samples of it, the last at t = {t}", s.len()),
        None => "no samples of it".to_string(),
    };
    for i in 0..sa.len().max(sb.len()) {
        match (sa.get(i), sb.get(i)) {
            (Some((ta, va)), Some((tb, vb))) => {
                if ta != tb {
                    return Some(Divergence::Sample {
                        time: (*ta).min(*tb),
                        what: format!("{}: sample {} is at t = {ta} in a but at t = {tb} in b", label(), i + 1),
                    });
                }
                for (s, (x, y)) in signals.iter().zip(va.iter().zip(vb)) {
                    if !same_bits(x, y) {
                        return Some(value_divergence(*ta, s, x, y));
                    }
                }
            }
            (Some((t, _)), None) => {
                return Some(Divergence::Sample {
                    time: *t,
                    what: format!(
                        "{}: a has a sample at t = {t} that b lacks (b has {})",
                        label(),
                        last(sb)
                    ),
                });
            }
            (None, Some((t, _))) => {
                return Some(Divergence::Sample {
                    time: *t,
                    what: format!(
                        "{}: b has a sample at t = {t} that a lacks (a has {})",
                        label(),
                        last(sa)
                    ),
                });
            }
            (None, None) => break,
        }
    }
    None
}

fn value_divergence(time: Time, s: &SignalInfo, x: &Value, y: &Value) -> Divergence {
    let names = component_names(&s.name, &s.ty, &s.unit);
    let (cx, cy) = (components(x), components(y));
    // Same type, so the same components; fall back to the whole value if a record
    // ever broke that.
    let found = cx.iter().zip(&cy).position(|(p, q)| !same_bits(p, q));
    let (signal, a, b) = match found {
        Some(k) if names.len() == cx.len() && cx.len() == cy.len() => {
            (names[k].0.clone(), cx[k].clone(), cy[k].clone())
        }
        _ => (s.name.clone(), x.clone(), y.clone()),
    };
    let ulps = match (&a, &b) {
        (Value::F64(p), Value::F64(q)) => ulp_distance(*p, *q),
        _ => None,
    };
    Divergence::Value {
        time,
        signal,
        a,
        b,
        ulps,
    }
}

/// Equality of values by their bits.
pub(crate) fn same_bits(a: &Value, b: &Value) -> bool {
    let floats = |p: &[f64], q: &[f64]| p.len() == q.len() && p.iter().zip(q).all(|(x, y)| x.to_bits() == y.to_bits());
    match (a, b) {
        (Value::F64(x), Value::F64(y)) => x.to_bits() == y.to_bits(),
        (Value::I64(x), Value::I64(y)) => x == y,
        (Value::Bool(x), Value::Bool(y)) => x == y,
        (Value::Vec3(x), Value::Vec3(y)) => floats(x, y),
        (Value::Array(x), Value::Array(y)) => floats(x, y),
        (Value::Message(x), Value::Message(y)) => x.len() == y.len() && x.iter().zip(y).all(|(p, q)| same_bits(p, q)),
        (Value::Bytes(x), Value::Bytes(y)) => x == y,
        _ => false,
    }
}

/// A scalar for a message: floats as in the CSV (shortest round-trip form, never
/// hundreds of digits), bytes cut after 32.
fn show(v: &Value) -> String {
    match v {
        Value::F64(x) => format!("{x:?}"),
        Value::Bytes(b) if b.len() > 32 => {
            format!("{}… ({} bytes)", Value::Bytes(b[..32].to_vec()), b.len())
        }
        Value::Bytes(b) if b.is_empty() => "(no bytes)".to_string(),
        _ => v.to_string(),
    }
}

impl fmt::Display for Divergence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Divergence::Header { what } => write!(f, "differ in their headers: {what}"),
            Divergence::Value {
                time,
                signal,
                a,
                b,
                ulps,
            } => {
                write!(f, "differ at t = {time}: signal {signal}: {} vs {}", show(a), show(b))?;
                match (ulps, a, b) {
                    (Some(1), ..) => write!(f, " (1 ulp)"),
                    // Close floats: how many apart in the last place says how close.
                    (Some(n), ..) if *n <= 1 << 20 => write!(f, " ({n} ulps)"),
                    // Far apart (or of opposite signs, where ulps run to 10¹⁹): the
                    // differences themselves.
                    (_, Value::F64(x), Value::F64(y)) if x.is_finite() && y.is_finite() => {
                        let d = y - x;
                        let scale = x.abs().max(y.abs());
                        write!(
                            f,
                            " (b − a = {}, relative {})",
                            crate::check::short_number(d),
                            crate::check::short_number(if scale > 0.0 { d.abs() / scale } else { 0.0 })
                        )
                    }
                    _ => Ok(()),
                }
            }
            Divergence::Sample { time, what } => write!(f, "differ at t = {time}: {what}"),
            Divergence::End { what } => write!(f, "differ at the end: {what}"),
        }
    }
}

impl fmt::Display for Comparison {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Comparison::Identical { samples, signals } => {
                write!(f, "identical ({samples} samples × {signals} signals)")
            }
            Comparison::Differs(d) => d.fmt(f),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixture::{all_types_header, all_types_values, completed, record_of, sig};
    use super::super::{EndStatus, GroupInfo, RecordEnd, RecordHeader};
    use super::*;
    use crate::value::ValueType;

    #[test]
    fn ulp_distance_counts_floats_between() {
        assert_eq!(ulp_distance(1.0, 1.0_f64.next_up()), Some(1));
        assert_eq!(ulp_distance(1.0_f64.next_up(), 1.0), Some(1));
        assert_eq!(ulp_distance(1.0, 1.0), Some(0));
        assert_eq!(ulp_distance(-0.0, 0.0), Some(1));
        assert_eq!(ulp_distance(0.0, f64::from_bits(1)), Some(1));
        assert_eq!(ulp_distance(-f64::from_bits(1), f64::from_bits(1)), Some(3));
        assert_eq!(ulp_distance(-1.0, 1.0), Some(2 * 1.0_f64.to_bits() + 1));
        assert_eq!(ulp_distance(f64::MAX, f64::INFINITY), Some(1));
        assert_eq!(ulp_distance(-2.0, -2.0_f64.next_down()), Some(1));
        assert_eq!(ulp_distance(f64::NAN, 1.0), None);
        assert_eq!(ulp_distance(f64::NAN, f64::from_bits(f64::NAN.to_bits() | 1)), None);
        assert_eq!(ulp_distance(f64::NAN, f64::NAN), Some(0));
    }

    /// The fixture's samples: group 0 every 10 ms, group 1 every 20 ms, for `steps`.
    fn samples(steps: u64) -> Vec<(usize, u64, Vec<Value>)> {
        let mut s = Vec::new();
        for k in 0..steps {
            s.push((0, k * 10_000_000, all_types_values(k)));
            if k % 2 == 0 {
                s.push((1, k * 10_000_000, vec![Value::F64(k as f64)]));
            }
        }
        s
    }

    fn differ(a: &[(usize, u64, Vec<Value>)], b: &[(usize, u64, Vec<Value>)]) -> String {
        let ra = record_of(all_types_header(), a, completed(100_000_000));
        let rb = record_of(all_types_header(), b, completed(100_000_000));
        let c = compare(&ra, &rb);
        assert!(matches!(c, Comparison::Differs(_)));
        assert_ne!(ra.sha256(), rb.sha256());
        c.to_string()
    }

    #[test]
    fn equal_records_are_identical_and_have_equal_hashes() {
        let a = record_of(all_types_header(), &samples(6), completed(60_000_000));
        let b = record_of(all_types_header(), &samples(6), completed(60_000_000));
        assert_eq!(compare(&a, &b), Comparison::Identical { samples: 9, signals: 8 });
        assert_eq!(compare(&a, &b).to_string(), "identical (9 samples × 8 signals)");
        assert_eq!(a.sha256(), b.sha256());
    }

    #[test]
    fn the_first_differing_value_is_named_with_its_component_and_ulps() {
        // File order: g0@0, g1@0, g0@10ms, g0@20ms, g1@20ms, g0@30ms, g0@40ms, g1@40ms, g0@50ms.
        let (mut a, mut b) = (samples(6), samples(6));
        a[5].2[0] = Value::Vec3([1.0, 2.0, 101.5]);
        b[5].2[0] = Value::Vec3([1.0, 2.0, 101.5_f64.next_up()]);
        assert_eq!(
            differ(&a, &b),
            "differ at t = 0.03 s: signal uav1/gps.position.z: 101.5 vs 101.50000000000001 (1 ulp)"
        );

        // A difference in group 1 at 40 ms and one in group 0 at 10 ms: the earlier wins,
        // whatever the group order.
        let a = samples(6);
        let mut b = a.clone();
        b[7].2[0] = Value::F64(4.5);
        // Far apart in the last place (2⁴⁹ ulps): the differences instead.
        assert_eq!(
            differ(&a, &b),
            "differ at t = 0.04 s: signal ship/deck.z: 4.0 vs 4.5 (b − a = 0.5, relative 0.1111111111111111)"
        );
        // Across a sign change the ulps run to 10¹⁹; the differences say what happened.
        let mut c = a.clone();
        c[7].2[0] = Value::F64(-4.0);
        assert_eq!(
            differ(&a, &c),
            "differ at t = 0.04 s: signal ship/deck.z: 4.0 vs -4.0 (b − a = -8, relative 2)"
        );
        b[2].2[4] = Value::Array(vec![1.0, 1.0 / 3.0, -1e-300, 1e300_f64.next_up().next_up()]);
        let (ra, rb) = (
            record_of(all_types_header(), &a, completed(60_000_000)),
            record_of(all_types_header(), &b, completed(60_000_000)),
        );
        match compare(&ra, &rb) {
            Comparison::Differs(Divergence::Value { time, signal, ulps, .. }) => {
                assert_eq!(
                    (time, signal.as_str(), ulps),
                    (Time(10_000_000), "uav1/imu.w[3]", Some(2))
                );
            }
            c => panic!("{c}"),
        }
    }

    #[test]
    fn non_float_and_signed_zero_differences() {
        let a = samples(3);
        let mut b = a.clone();
        b[0].2[2] = Value::I64(5);
        assert_eq!(
            differ(&a, &b),
            "differ at t = 0 s: signal uav1/ctl.mode: -9223372036854775808 vs 5"
        );
        let mut b = a.clone();
        b[0].2[5] = Value::Message(vec![Value::Vec3([1.5, 0.0, -2.5]), Value::I64(0), Value::Bool(false)]);
        assert_eq!(differ(&a, &b), "differ at t = 0 s: signal ref.valid: true vs false");
        let mut b = a.clone();
        b[0].2[0] = Value::Vec3([-0.0, -0.0, f64::NAN]);
        assert_eq!(
            differ(&a, &b),
            "differ at t = 0 s: signal uav1/gps.position.x: 0.0 vs -0.0 (1 ulp)"
        );
        let mut b = a.clone();
        b[0].2[1] = Value::F64(1.0);
        assert_eq!(differ(&a, &b), "differ at t = 0 s: signal uav1/ctl.gain: NaN vs 1.0");
        let mut b = a.clone();
        b[2].2[6] = Value::Bytes(vec![0, 9]);
        assert_eq!(differ(&a, &b), "differ at t = 0.01 s: signal radio.tx: 00 vs 0009");
        let mut b = a.clone();
        b[0].2[6] = Value::Bytes(vec![1]);
        assert_eq!(differ(&a, &b), "differ at t = 0 s: signal radio.tx: (no bytes) vs 01");
    }

    #[test]
    fn missing_and_shifted_samples_are_divergences() {
        let a = samples(4);
        let b = samples(3);
        assert_eq!(
            differ(&a, &b),
            "differ at t = 0.03 s: group 0 (uav1/gps.position, …): a has a sample at t = 0.03 s that b lacks (b has 3 samples of it, the last at t = 0.02 s)"
        );
        assert_eq!(
            differ(&b, &a),
            "differ at t = 0.03 s: group 0 (uav1/gps.position, …): b has a sample at t = 0.03 s that a lacks (a has 3 samples of it, the last at t = 0.02 s)"
        );
        // Group 1's first sample moved from 0 s to 5 ms (still before g0@10ms in the file).
        let mut c = a.clone();
        c[1].1 = 5_000_000;
        assert_eq!(
            differ(&a, &c),
            "differ at t = 0 s: group 1 (ship/deck.z): sample 1 is at t = 0 s in a but at t = 0.005 s in b"
        );
    }

    #[test]
    fn header_and_end_differences_are_divergences() {
        let h = all_types_header;
        let end = completed(10_000_000);
        let rec = |h: RecordHeader, end: &RecordEnd| record_of(h, &[], end.clone());
        let base = rec(h(), &end);
        let cases: Vec<(RecordHeader, RecordEnd, &str)> = vec![
            (
                {
                    let mut x = h();
                    x.groups[1].signals[0].name = "ship/deck.h".into();
                    x
                },
                end.clone(),
                "differ in their headers: the signals differ: only in a: ship/deck.z; only in b: ship/deck.h",
            ),
            (
                {
                    let mut x = h();
                    x.groups[1].signals.push(sig("ship/deck.roll", ValueType::F64, "rad"));
                    x
                },
                end.clone(),
                "differ in their headers: the signals differ: none only in a; only in b: ship/deck.roll",
            ),
            (
                {
                    let mut x = h();
                    x.groups[1].signals[0].ty = ValueType::I64;
                    x
                },
                end.clone(),
                "differ in their headers: signal ship/deck.z: type f64 vs i64",
            ),
            (
                {
                    let mut x = h();
                    x.groups[1].signals[0].unit = "ft".into();
                    x
                },
                end.clone(),
                "differ in their headers: signal ship/deck.z: unit m vs ft",
            ),
            (
                {
                    let mut x = h();
                    x.groups[1].period_ns = 30_000_000;
                    x
                },
                end.clone(),
                "differ in their headers: signal ship/deck.z: period 0.02 s vs 0.03 s",
            ),
            (
                {
                    let mut x = h();
                    x.groups.swap(0, 1);
                    x.groups[0].period_ns = 10_000_000;
                    x.groups[1].period_ns = 10_000_000;
                    x
                },
                end.clone(),
                "differ in their headers: signal ship/deck.z: period 0.02 s vs 0.01 s",
            ),
            (
                {
                    let mut x = h();
                    x.groups[0].signals.swap(1, 2);
                    x
                },
                end.clone(),
                "differ in their headers: the signals are grouped or ordered differently: signal 2 of group 0 is uav1/ctl.gain in a but uav1/ctl.mode in b",
            ),
            (
                {
                    let mut x = h();
                    let moved = x.groups[0].signals.pop().unwrap();
                    x.groups.push(GroupInfo {
                        period_ns: 10_000_000,
                        signals: vec![moved],
                    });
                    x
                },
                end.clone(),
                "differ in their headers: the signals are grouped or ordered differently: group 0 has 7 signals in a but 6 in b",
            ),
            (
                {
                    let mut x = h();
                    x.base_step_ns = 5_000_000;
                    x
                },
                end.clone(),
                "differ in their headers: base step 0.01 s vs 0.005 s",
            ),
            (
                h(),
                completed(20_000_000),
                "differ at the end: stop time t = 0.01 s vs t = 0.02 s",
            ),
            (
                h(),
                RecordEnd {
                    stop_time: Time(10_000_000),
                    status: EndStatus::Error,
                    reason: "boom".into(),
                },
                "differ at the end: status completed vs stopped by an error",
            ),
            (
                {
                    let mut x = h();
                    x.master_seed = 43;
                    x
                },
                end.clone(),
                "differ in their headers: master seed 42 vs 43",
            ),
            (
                {
                    let mut x = h();
                    x.graph_name = "other".into();
                    x
                },
                end.clone(),
                "differ in their headers: graph name \"all_types\" vs \"other\"",
            ),
        ];
        for (hb, eb, msg) in cases {
            let b = rec(hb, &eb);
            assert_eq!(compare(&base, &b).to_string(), msg);
            assert_ne!(base.sha256(), b.sha256());
        }
    }
}

//! Records for the tests of this module: a header with every value type, and
//! helpers that write records into memory.

use super::{EndStatus, GroupInfo, Record, RecordEnd, RecordHeader, RecordWriter, SignalInfo};
use crate::time::Time;
use crate::value::{Field, MessageType, Unit, Value, ValueType};
use std::sync::Arc;

pub fn sig(name: &str, ty: ValueType, unit: &str) -> SignalInfo {
    SignalInfo {
        name: name.into(),
        ty,
        unit: Unit::new(unit),
    }
}

pub fn ref_type() -> ValueType {
    ValueType::Message(Arc::new(MessageType {
        name: "Ref".into(),
        fields: vec![
            Field {
                name: "p".into(),
                ty: ValueType::Vec3,
                unit: "m".into(),
            },
            Field {
                name: "mode".into(),
                ty: ValueType::I64,
                unit: "1".into(),
            },
            Field {
                name: "valid".into(),
                ty: ValueType::Bool,
                unit: "1".into(),
            },
        ],
    }))
}

/// Group 0 (10 ms): every value type. Group 1 (20 ms): one `f64`.
pub fn all_types_header() -> RecordHeader {
    RecordHeader {
        graph_name: "all_types".into(),
        master_seed: 42,
        base_step_ns: 10_000_000,
        groups: vec![
            GroupInfo {
                period_ns: 10_000_000,
                signals: vec![
                    sig("uav1/gps.position", ValueType::Vec3, "m"),
                    sig("uav1/ctl.gain", ValueType::F64, "1"),
                    sig("uav1/ctl.mode", ValueType::I64, "1"),
                    sig("uav1/ctl.armed", ValueType::Bool, "1"),
                    sig("uav1/imu.w", ValueType::Array(4), "rad/s"),
                    sig("ref", ref_type(), "1"),
                    sig("radio.tx", ValueType::Bytes { max_len: 64 }, "1"),
                ],
            },
            GroupInfo {
                period_ns: 20_000_000,
                signals: vec![sig("ship/deck.z", ValueType::F64, "m")],
            },
        ],
        blocks: Vec::new(),
        wiring: Vec::new(),
        overrides: Vec::new(),
        files: Vec::new(),
    }
}

/// The values of group 0 at step `k`, with awkward floats at some steps.
pub fn all_types_values(k: u64) -> Vec<Value> {
    let x = k as f64;
    let odd = [
        f64::NAN,
        -0.0,
        f64::from_bits(1),
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MAX,
    ];
    vec![
        Value::Vec3([x, -x * 0.1, odd[(k % 6) as usize]]),
        Value::F64(f64::from_bits(0x7ff8_dead_beef_0001)), // a NaN with a payload
        Value::I64(i64::MIN + k as i64),
        Value::Bool(k % 2 == 1),
        Value::Array(vec![x, 1.0 / 3.0, -1e-300, 1e300]),
        Value::Message(vec![
            Value::Vec3([1.5, x, -2.5]),
            Value::I64(-(k as i64)),
            Value::Bool(k == 0),
        ]),
        Value::Bytes((0..(k % 5) as u8).collect()),
    ]
}

/// Writes a record of `steps` base steps into memory: group 0 every step, group 1
/// every other step. Returns the bytes and the SHA-256 `finish` gave.
pub fn write_all_types(steps: u64, end: RecordEnd) -> (Vec<u8>, String) {
    let mut w = RecordWriter::new(Vec::new(), "mem", all_types_header()).unwrap();
    for k in 0..steps {
        let t = Time(k * 10_000_000);
        let v = all_types_values(k);
        w.write_sample(0, t, &v.iter().collect::<Vec<_>>()).unwrap();
        if k % 2 == 0 {
            w.write_sample(1, t, &[&Value::F64(0.25 * x_of(k))]).unwrap();
        }
    }
    let (sha, bytes) = w.finish_into_inner(end).unwrap();
    (bytes, sha)
}

fn x_of(k: u64) -> f64 {
    k as f64
}

pub fn completed(stop_ns: u64) -> RecordEnd {
    RecordEnd {
        stop_time: Time(stop_ns),
        status: EndStatus::Completed,
        reason: String::new(),
    }
}

pub fn open_mem(name: &str, bytes: &[u8]) -> Record {
    Record::from_bytes(name, bytes).unwrap()
}

/// A record of the given samples `(group, time in ns, values)`, through the writer.
pub fn record_of(header: RecordHeader, samples: &[(usize, u64, Vec<Value>)], end: RecordEnd) -> Record {
    let mut w = RecordWriter::new(Vec::new(), "mem", header).unwrap();
    for (g, t, v) in samples {
        w.write_sample(*g, Time(*t), &v.iter().collect::<Vec<_>>()).unwrap();
    }
    let (_, bytes) = w.finish_into_inner(end).unwrap();
    open_mem("mem", &bytes)
}

//! The two ends of the link wired back to back (no channel): commands go up and
//! telemetry comes down intact; garbage, other nodes' frames and damaged frames on
//! the way are dropped and counted, never taken.

use shipland_framework::harness::Harness;
use shipland_framework::value::Value;
use shipland_link::codec::Frame;
use shipland_link::payload::{STREAM_TELEMETRY, Telemetry};

fn bytes(h: &Harness, port: &str) -> Vec<u8> {
    match h.output(port).unwrap() {
        Value::Bytes(b) => b.clone(),
        v => panic!("{port} is {v:?}"),
    }
}

#[test]
fn a_command_goes_up_and_telemetry_comes_down() {
    let reg = shipland_link::registry();
    let mut ground = Harness::new(&reg, "ground_link", "()", 100.0).unwrap();
    let mut air = Harness::new(&reg, "air_link", "()", 100.0).unwrap();
    for (k, v) in [
        ("turn_rate_cmd", Value::F64(-0.05)),
        ("climb_rate_cmd", Value::F64(1.25)),
        ("airspeed_cmd", Value::F64(20.0)),
        ("cmd_seq", Value::I64(3)),
        ("cut", Value::Bool(true)),
    ] {
        ground.set_input(k, v).unwrap();
    }
    for (k, v) in [
        ("gps_position", Value::Vec3([-700.25, 12.5, 108.75])),
        ("gps_valid", Value::Bool(true)),
        ("gps_measured_at", Value::F64(0.32)),
        ("baro_altitude", Value::F64(109.5)),
        ("airspeed", Value::F64(19.5)),
    ] {
        air.set_input(k, v).unwrap();
    }
    ground.output_only().unwrap();
    air.output_only().unwrap();
    let (up, down) = (bytes(&ground, "tx"), bytes(&air, "tx"));
    assert_eq!((up.len(), down.len()), (33, 45));
    ground.step().unwrap();
    air.step().unwrap();
    // Delivered at the next step, with garbage before each.
    let mut up_garbled = vec![0x5A, 0x00, 0xA5, 0x5A];
    up_garbled.extend_from_slice(&up);
    let mut down_garbled = vec![0xFF; 7];
    down_garbled.extend_from_slice(&down);
    air.set_input("rx", Value::Bytes(up_garbled)).unwrap();
    ground.set_input("rx", Value::Bytes(down_garbled)).unwrap();
    ground.step().unwrap();
    air.step().unwrap();
    ground.output_only().unwrap();
    air.output_only().unwrap();
    assert_eq!(air.f64("turn_rate_cmd").unwrap(), -0.05f32 as f64);
    assert_eq!(air.f64("climb_rate_cmd").unwrap(), 1.25);
    assert_eq!(air.f64("airspeed_cmd").unwrap(), 20.0);
    assert_eq!(air.output("cmd_seq").unwrap(), &Value::I64(3));
    assert_eq!(air.output("cut").unwrap(), &Value::Bool(true));
    assert_eq!(ground.vec3("gps_position").unwrap(), [-700.25, 12.5, 108.75]);
    assert_eq!(ground.output("gps_valid").unwrap(), &Value::Bool(true));
    assert_eq!(ground.f64("gps_measured_at").unwrap(), 0.32);
    assert_eq!(ground.f64("baro_altitude").unwrap(), 109.5);
    assert_eq!(ground.output("baro_valid").unwrap(), &Value::Bool(true));
    assert_eq!(ground.f64("telemetry_age").unwrap(), 0.01);
    // Sampled at 0 s, taken at 0.01 s, read at 0.02 s.
    assert_eq!(ground.f64("baro_age").unwrap(), 0.02);
    // The same command is not sent twice; a new one is.
    assert!(bytes(&ground, "tx").is_empty());
    ground.set_input("cmd_seq", Value::I64(4)).unwrap();
    ground.output_only().unwrap();
    assert_eq!(bytes(&ground, "tx").len(), 33);
    let r = ground.finish().clone();
    assert_eq!(
        (r["frames_received"].as_u64(), r["resyncs"].as_u64()),
        (Some(1), Some(1))
    );
    assert_eq!(r["garbage_bytes"], 7);
    let r = air.finish();
    assert_eq!(r["frames_received"], 1);
}

#[test]
fn frames_for_others_damaged_or_stale_are_dropped_and_counted() {
    let reg = shipland_link::registry();
    let mut ground = Harness::new(&reg, "ground_link", "()", 100.0).unwrap();
    let telemetry = |source: u16, sequence: u16, at_ms: u32| {
        Frame {
            dest: 1,
            source,
            sequence,
            ack: 0,
            stream: STREAM_TELEMETRY,
            flags: 0,
            payload: Telemetry {
                gps_position: [at_ms as f32, 0.0, 0.0],
                gps_measured_at_ms: at_ms,
                gps_valid: true,
                ..Default::default()
            }
            .encode(),
        }
        .encode()
        .unwrap()
    };
    let mut rx = telemetry(102, 0, 100); // another UAV's
    rx.extend(telemetry(101, 5, 400)); // ours
    let mut damaged = telemetry(101, 6, 500);
    damaged[20] ^= 4;
    rx.extend(damaged);
    rx.extend(telemetry(101, 7, 300)); // ours, but older than what is held
    ground.set_input("rx", Value::Bytes(rx)).unwrap();
    ground.step().unwrap();
    ground.output_only().unwrap();
    assert_eq!(ground.vec3("gps_position").unwrap(), [400.0, 0.0, 0.0]);
    let r = ground.finish();
    assert_eq!(r["frames_received"], 1);
    assert_eq!(r["frames_not_ours"], 1);
    assert_eq!(r["bad_crc"], 1);
    assert_eq!(r["frames_stale"], 1);
    assert_eq!(r["sequence_gaps"], 1, "sequence 6 never arrived whole");
}

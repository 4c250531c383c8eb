//! What the frames carry: commands up to a UAV, telemetry down from it.
//!
//! Payloads are big-endian like the frame. Reals are IEEE 754 single precision
//! (what the autopilot's own messages use; 0.5 mm at 4 km, 1e-7 of a rate), times
//! are whole milliseconds of simulated time. A payload of the wrong length for its
//! stream is refused by [`Command::decode`] / [`Telemetry::decode`], never read
//! short.

use thiserror::Error;

/// Stream of a command frame (ground station → UAV).
pub const STREAM_COMMAND: u8 = 1;
/// Stream of a telemetry frame (UAV → ground station).
pub const STREAM_TELEMETRY: u8 = 2;

/// A payload that does not fit its stream.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{what} payload of {got} bytes (expected {expected})")]
pub struct PayloadError {
    pub what: &'static str,
    pub got: usize,
    pub expected: usize,
}

/// The ground station's command to one autopilot.
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Command {
    /// Turn rate \[rad/s\].
    pub turn_rate: f32,
    /// Climb rate \[m/s\].
    pub climb_rate: f32,
    /// Airspeed \[m/s\].
    pub airspeed: f32,
    /// The path follower's command counter (a new command when it changes).
    pub cmd_seq: u32,
    /// Stop the engine (latched on board).
    pub cut: bool,
}

impl Command {
    /// Bytes of the payload.
    pub const LEN: usize = 17;

    pub fn encode(&self) -> Vec<u8> {
        let mut v = Vec::with_capacity(Self::LEN);
        v.extend_from_slice(&self.turn_rate.to_be_bytes());
        v.extend_from_slice(&self.climb_rate.to_be_bytes());
        v.extend_from_slice(&self.airspeed.to_be_bytes());
        v.extend_from_slice(&self.cmd_seq.to_be_bytes());
        v.push(u8::from(self.cut));
        v
    }

    pub fn decode(p: &[u8]) -> Result<Command, PayloadError> {
        check(p, Self::LEN, "command")?;
        Ok(Command {
            turn_rate: f32_at(p, 0),
            climb_rate: f32_at(p, 4),
            airspeed: f32_at(p, 8),
            cmd_seq: u32_at(p, 12),
            cut: p[16] & 1 != 0,
        })
    }
}

/// One UAV's measurements and status, for the ground station.
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Telemetry {
    /// The DGPS fix in {U} \[m\].
    pub gps_position: [f32; 3],
    /// Instant of validity of the fix \[ms\].
    pub gps_measured_at_ms: u32,
    /// The fix is valid.
    pub gps_valid: bool,
    /// Barometric altitude \[m\].
    pub baro_altitude: f32,
    /// Measured airspeed \[m/s\].
    pub airspeed: f32,
    /// The autopilot is in its lost-link mode.
    pub lost_link: bool,
    /// When this telemetry was sampled (the barometric altitude's and the
    /// airspeed's instant) \[ms\].
    pub sampled_at_ms: u32,
}

impl Telemetry {
    /// Bytes of the payload.
    pub const LEN: usize = 29;

    pub fn encode(&self) -> Vec<u8> {
        let mut v = Vec::with_capacity(Self::LEN);
        for x in self.gps_position {
            v.extend_from_slice(&x.to_be_bytes());
        }
        v.extend_from_slice(&self.gps_measured_at_ms.to_be_bytes());
        v.extend_from_slice(&self.baro_altitude.to_be_bytes());
        v.extend_from_slice(&self.airspeed.to_be_bytes());
        v.push(u8::from(self.gps_valid) | (u8::from(self.lost_link) << 1));
        v.extend_from_slice(&self.sampled_at_ms.to_be_bytes());
        v
    }

    pub fn decode(p: &[u8]) -> Result<Telemetry, PayloadError> {
        check(p, Self::LEN, "telemetry")?;
        Ok(Telemetry {
            gps_position: [f32_at(p, 0), f32_at(p, 4), f32_at(p, 8)],
            gps_measured_at_ms: u32_at(p, 12),
            baro_altitude: f32_at(p, 16),
            airspeed: f32_at(p, 20),
            gps_valid: p[24] & 1 != 0,
            lost_link: p[24] & 2 != 0,
            sampled_at_ms: u32_at(p, 25),
        })
    }
}

fn check(p: &[u8], expected: usize, what: &'static str) -> Result<(), PayloadError> {
    if p.len() == expected {
        Ok(())
    } else {
        Err(PayloadError {
            what,
            got: p.len(),
            expected,
        })
    }
}

fn f32_at(p: &[u8], i: usize) -> f32 {
    f32::from_be_bytes([p[i], p[i + 1], p[i + 2], p[i + 3]])
}

fn u32_at(p: &[u8], i: usize) -> u32 {
    u32::from_be_bytes([p[i], p[i + 1], p[i + 2], p[i + 3]])
}

/// Simulated seconds as whole milliseconds (rounded; negative and NaN give 0,
/// beyond 49 days saturates).
pub fn ms_of_s(s: f64) -> u32 {
    let ms = (s * 1000.0).round();
    if ms.is_nan() || ms <= 0.0 {
        0
    } else if ms >= u32::MAX as f64 {
        u32::MAX
    } else {
        ms as u32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_wrong_lengths() {
        let c = Command {
            turn_rate: -0.1,
            climb_rate: 1.5,
            airspeed: 20.0,
            cmd_seq: 77,
            cut: true,
        };
        assert_eq!(c.encode().len(), Command::LEN);
        assert_eq!(Command::decode(&c.encode()).unwrap(), c);
        let t = Telemetry {
            gps_position: [-700.5, 3.25, 109.0],
            gps_measured_at_ms: 5120,
            gps_valid: true,
            baro_altitude: 108.2,
            airspeed: 19.9,
            lost_link: true,
            sampled_at_ms: 5150,
        };
        assert_eq!(t.encode().len(), Telemetry::LEN);
        assert_eq!(Telemetry::decode(&t.encode()).unwrap(), t);
        assert_eq!(
            Telemetry::decode(&[0; 3]).unwrap_err().to_string(),
            "telemetry payload of 3 bytes (expected 29)"
        );
        assert_eq!(ms_of_s(5.12), 5120);
        assert_eq!(ms_of_s(f64::NAN), 0);
    }
}

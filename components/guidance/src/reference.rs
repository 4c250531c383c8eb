//! The reference trajectory message: how a planner (the direct method of section II
//! of Kaminer et al., *Cooperative Control of Small UAVs for Naval Applications*, a
//! later issue) hands segment 1 to the path follower.
//!
//! One message is one point of the planned trajectory: where the UAV should be,
//! how fast it should be moving, and the instant both are valid for. The path
//! follower propagates it to its own time with the velocity, as it does for a
//! DGPS fix, so a planner may publish at any rate and with any delay. `valid`
//! false (the value of an unconnected port) means "no plan": the path follower
//! then flies its own straight line to the glideslope's top.
//!
//! Message type `ReferencePoint`, fields in this order:
//!
//! | field | type | unit | meaning |
//! |---|---|---|---|
//! | `position` | `Vec3` | `m` | planned position in {U} at `time` |
//! | `velocity` | `Vec3` | `m/s` | planned ground velocity in {U} at `time` |
//! | `time` | `f64` | `s` | instant of validity (simulation time) |
//! | `valid` | `bool` | `1` | whether this is a plan to follow |
//! | `airspeed` | `f64` | `m/s` | planned airspeed at `time` (0: not given; the path follower then flies v_c) |

use nalgebra::Vector3;
use shipland_framework::component::Vec3;
use shipland_framework::value::{Field, MessageType, Value, ValueType};
use std::sync::Arc;

/// The message type's name.
pub const NAME: &str = "ReferencePoint";

/// The `ReferencePoint` message type (see the module doc).
pub fn message_type() -> Arc<MessageType> {
    let field = |name: &str, ty: ValueType, unit: &str| Field {
        name: name.to_string(),
        ty,
        unit: unit.into(),
    };
    Arc::new(MessageType {
        name: NAME.to_string(),
        fields: vec![
            field("position", ValueType::Vec3, "m"),
            field("velocity", ValueType::Vec3, "m/s"),
            field("time", ValueType::F64, "s"),
            field("valid", ValueType::Bool, "1"),
            field("airspeed", ValueType::F64, "m/s"),
        ],
    })
}

/// One point of a planned trajectory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferencePoint {
    pub position: Vec3,
    pub velocity: Vec3,
    pub time_s: f64,
    pub valid: bool,
    /// Planned airspeed [m/s]; 0 when the plan does not give one.
    pub airspeed: f64,
}

impl ReferencePoint {
    /// The point as the fields of a message of [`message_type`].
    pub fn to_value(&self) -> Value {
        Value::Message(vec![
            Value::Vec3(self.position),
            Value::Vec3(self.velocity),
            Value::F64(self.time_s),
            Value::Bool(self.valid),
            Value::F64(self.airspeed),
        ])
    }

    /// Reads the fields of a message of [`message_type`]; anything else (which a
    /// port of that type never holds) reads as "no plan".
    pub fn from_fields(fields: &[Value]) -> ReferencePoint {
        match fields {
            [
                Value::Vec3(position),
                Value::Vec3(velocity),
                Value::F64(time_s),
                Value::Bool(valid),
                Value::F64(airspeed),
            ] => ReferencePoint {
                position: *position,
                velocity: *velocity,
                time_s: *time_s,
                valid: *valid,
                airspeed: *airspeed,
            },
            _ => ReferencePoint {
                position: [0.0; 3],
                velocity: [0.0; 3],
                time_s: 0.0,
                valid: false,
                airspeed: 0.0,
            },
        }
    }

    /// The planned position at `t_s`, propagated with the planned velocity.
    pub fn position_at(&self, t_s: f64) -> Vector3<f64> {
        Vector3::from(self.position) + Vector3::from(self.velocity) * (t_s - self.time_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_round_trips_through_its_message_and_an_empty_port_is_no_plan() {
        let p = ReferencePoint {
            position: [1.0, 2.0, 3.0],
            velocity: [20.0, 0.0, -1.0],
            time_s: 4.5,
            valid: true,
            airspeed: 21.0,
        };
        let Value::Message(fields) = p.to_value() else {
            unreachable!()
        };
        assert_eq!(ReferencePoint::from_fields(&fields), p);
        assert_eq!(p.position_at(5.0), Vector3::new(11.0, 2.0, 2.5));
        // What an unconnected input of this type holds: its zero value.
        let Value::Message(zero) = ValueType::Message(message_type()).zero() else {
            unreachable!()
        };
        assert!(!ReferencePoint::from_fields(&zero).valid);
        assert_eq!(ValueType::Message(message_type()).width(), 9);
    }
}

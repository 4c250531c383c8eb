//! Value types, values and units of ports.
//!
//! Every port carries one [`ValueType`] and one [`Unit`] (see [`crate::unit`]), fixed
//! when the graph is built. A connection is allowed only when both agree; a unit
//! written `$name` is a variable local to its component, bound by the first connection
//! that reaches it (generic blocks such as `gain` take the unit of what they are wired to).
//!
//! A [`Value`] is what one port holds at one instant. Its variant always matches the
//! port's type: the builder checks this, so the typed accessors in
//! [`crate::component`] never meet a mismatch.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::sync::Arc;

pub use crate::unit::Unit;

/// One field of a message type.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Field {
    pub name: String,
    pub ty: ValueType,
    pub unit: Unit,
}

/// A named, ordered set of fields: the type of a structured message such as a
/// reference trajectory. Two message types are the same when their names and fields
/// are equal.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct MessageType {
    pub name: String,
    pub fields: Vec<Field>,
}

impl MessageType {
    pub fn field_index(&self, name: &str) -> Option<usize> {
        self.fields.iter().position(|f| f.name == name)
    }
}

/// The type of a port.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ValueType {
    F64,
    I64,
    Bool,
    /// Three `f64`, e.g. a position in {U}.
    Vec3,
    /// A fixed number of `f64`.
    Array(usize),
    /// A message of fields, each of a non-message type.
    Message(Arc<MessageType>),
    /// A byte packet of any length up to `max_len` (a radio frame, or several).
    Bytes {
        max_len: usize,
    },
    /// Accepts any type (inputs of sinks such as `probe` only).
    Any,
}

impl ValueType {
    /// The value a port of this type holds before it is first written.
    pub fn zero(&self) -> Value {
        match self {
            ValueType::F64 => Value::F64(0.0),
            ValueType::I64 => Value::I64(0),
            ValueType::Bool => Value::Bool(false),
            ValueType::Vec3 => Value::Vec3([0.0; 3]),
            ValueType::Array(n) => Value::Array(vec![0.0; *n]),
            ValueType::Message(m) => Value::Message(m.fields.iter().map(|f| f.ty.zero()).collect()),
            ValueType::Bytes { .. } => Value::Bytes(Vec::new()),
            ValueType::Any => Value::F64(0.0),
        }
    }

    /// Whether a value of type `from` may flow into a port of this type.
    pub fn accepts(&self, from: &ValueType) -> bool {
        match (self, from) {
            (ValueType::Any, _) => true,
            (ValueType::Bytes { max_len: a }, ValueType::Bytes { max_len: b }) => b <= a,
            (a, b) => a == b,
        }
    }

    /// Number of scalar columns this type spreads over in a table (CSV).
    pub fn width(&self) -> usize {
        match self {
            ValueType::F64 | ValueType::I64 | ValueType::Bool | ValueType::Bytes { .. } | ValueType::Any => 1,
            ValueType::Vec3 => 3,
            ValueType::Array(n) => *n,
            ValueType::Message(m) => m.fields.iter().map(|f| f.ty.width()).sum(),
        }
    }
}

impl fmt::Display for ValueType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ValueType::F64 => write!(f, "f64"),
            ValueType::I64 => write!(f, "i64"),
            ValueType::Bool => write!(f, "bool"),
            ValueType::Vec3 => write!(f, "Vec3"),
            ValueType::Array(n) => write!(f, "[f64; {n}]"),
            ValueType::Message(m) => write!(f, "message {}", m.name),
            ValueType::Bytes { max_len } => write!(f, "bytes (≤ {max_len})"),
            ValueType::Any => write!(f, "any"),
        }
    }
}

/// The value of a port at one instant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Value {
    F64(f64),
    I64(i64),
    Bool(bool),
    Vec3([f64; 3]),
    Array(Vec<f64>),
    Message(Vec<Value>),
    Bytes(Vec<u8>),
}

impl Value {
    /// The first non-finite float inside this value, as (index within the value, value).
    pub fn first_non_finite(&self) -> Option<(usize, f64)> {
        match self {
            Value::F64(x) => (!x.is_finite()).then_some((0, *x)),
            Value::Vec3(v) => v.iter().position(|x| !x.is_finite()).map(|i| (i, v[i])),
            Value::Array(v) => v.iter().position(|x| !x.is_finite()).map(|i| (i, v[i])),
            Value::Message(fields) => {
                let mut offset = 0;
                for f in fields {
                    if let Some((i, x)) = f.first_non_finite() {
                        return Some((offset + i, x));
                    }
                    offset += f.scalar_count();
                }
                None
            }
            Value::I64(_) | Value::Bool(_) | Value::Bytes(_) => None,
        }
    }

    fn scalar_count(&self) -> usize {
        match self {
            Value::Vec3(_) => 3,
            Value::Array(v) => v.len(),
            Value::Message(f) => f.iter().map(Value::scalar_count).sum(),
            _ => 1,
        }
    }

    /// The value as `f64` if it is a scalar number or bool.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::F64(x) => Some(*x),
            Value::I64(x) => Some(*x as f64),
            Value::Bool(b) => Some(if *b { 1.0 } else { 0.0 }),
            _ => None,
        }
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::F64(x) => write!(f, "{x}"),
            Value::I64(x) => write!(f, "{x}"),
            Value::Bool(x) => write!(f, "{x}"),
            Value::Vec3([a, b, c]) => write!(f, "({a}, {b}, {c})"),
            Value::Array(v) => {
                write!(f, "[")?;
                for (i, x) in v.iter().enumerate() {
                    if i > 0 {
                        write!(f, ", ")?;
                    }
                    write!(f, "{x}")?;
                }
                write!(f, "]")
            }
            Value::Message(v) => {
                write!(f, "{{")?;
                for (i, x) in v.iter().enumerate() {
                    if i > 0 {
                        write!(f, ", ")?;
                    }
                    write!(f, "{x}")?;
                }
                write!(f, "}}")
            }
            Value::Bytes(b) => {
                for x in b {
                    write!(f, "{x:02x}")?;
                }
                Ok(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_values_have_the_port_type() {
        let msg = Arc::new(MessageType {
            name: "Ref".into(),
            fields: vec![
                Field {
                    name: "p".into(),
                    ty: ValueType::Vec3,
                    unit: "m".into(),
                },
                Field {
                    name: "valid".into(),
                    ty: ValueType::Bool,
                    unit: "1".into(),
                },
            ],
        });
        assert_eq!(ValueType::Array(2).zero(), Value::Array(vec![0.0, 0.0]));
        assert_eq!(
            ValueType::Message(msg.clone()).zero(),
            Value::Message(vec![Value::Vec3([0.0; 3]), Value::Bool(false)])
        );
        assert_eq!(ValueType::Message(msg).width(), 4);
    }

    #[test]
    fn non_finite_values_are_found_by_position() {
        assert_eq!(
            Value::Vec3([0.0, f64::NAN, 1.0]).first_non_finite().map(|x| x.0),
            Some(1)
        );
        let m = Value::Message(vec![Value::Vec3([0.0; 3]), Value::F64(f64::INFINITY)]);
        assert_eq!(m.first_non_finite(), Some((3, f64::INFINITY)));
        assert_eq!(Value::F64(1.0).first_non_finite(), None);
    }

    #[test]
    fn units_compare_by_meaning() {
        assert_eq!(Unit::new(" m/s "), Unit::new("m.s-1"));
        assert_eq!(Unit::new(""), Unit::dimensionless());
        assert_eq!(Unit::new("$u").variable(), Some("u"));
    }
}

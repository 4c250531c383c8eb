//! Saved component state: bytes that restore a component exactly.
//!
//! A component keeps its state in one `serde` struct and saves it with [`save`]
//! (postcard: compact, and every `f64` stored as its exact bits). The same bytes
//! are hashed ([`hash`]) for checkpoints and compared across runs, so they must not
//! depend on anything but the state itself (no `HashMap`).

use serde::{Serialize, de::DeserializeOwned};
use sha2::{Digest, Sha256};
use std::fmt;

/// A saved state that could not be restored.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StateError(pub String);

impl fmt::Display for StateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for StateError {}

/// Appends the encoding of `state` to `out`. Plain data always encodes; for a state
/// type postcard cannot encode (a sequence of unknown length, say) it gives the
/// reason, and `out` is left empty.
pub fn save<T: Serialize>(state: &T, out: &mut Vec<u8>) -> Result<(), StateError> {
    match postcard::to_extend(state, std::mem::take(out)) {
        Ok(v) => {
            *out = v;
            Ok(())
        }
        Err(e) => Err(StateError(format!("the state does not encode: {e}"))),
    }
}

/// Decodes a state written by [`save`]; refuses trailing bytes.
pub fn load<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, StateError> {
    let (v, rest) =
        postcard::take_from_bytes(bytes).map_err(|e| StateError(format!("saved state does not decode: {e}")))?;
    if !rest.is_empty() {
        return Err(StateError(format!(
            "saved state has {} unexpected trailing bytes",
            rest.len()
        )));
    }
    Ok(v)
}

/// Implements [`crate::component::Component::save_state`] and `load_state` for a
/// component whose whole state is the `serde` field `$field`. Write it inside the
/// `impl Component for …` block: `shipland_framework::state_in_field!(state);`.
#[macro_export]
macro_rules! state_in_field {
    ($field:ident) => {
        fn save_state(&self, out: &mut Vec<u8>) -> Result<(), $crate::state::StateError> {
            $crate::state::save(&self.$field, out)
        }

        fn load_state(&mut self, bytes: &[u8]) -> Result<(), $crate::state::StateError> {
            self.$field = $crate::state::load(bytes)?;
            Ok(())
        }
    };
}

/// Implements [`crate::component::Component::save_state`] and `load_state` for a
/// component without state (its outputs are functions of its inputs): it saves
/// nothing and refuses any bytes. Write `shipland_framework::stateless!();` inside
/// the `impl Component for …` block.
#[macro_export]
macro_rules! stateless {
    () => {
        fn save_state(&self, _out: &mut Vec<u8>) -> Result<(), $crate::state::StateError> {
            Ok(())
        }

        fn load_state(&mut self, bytes: &[u8]) -> Result<(), $crate::state::StateError> {
            if bytes.is_empty() {
                Ok(())
            } else {
                Err($crate::state::StateError(format!(
                    "this block has no state, but got {} bytes",
                    bytes.len()
                )))
            }
        }
    };
}

/// SHA-256 of saved state bytes, as lowercase hex.
pub fn hash(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

/// Lowercase hex of bytes.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
    struct S {
        x: f64,
        n: u32,
        v: Vec<f64>,
    }

    #[test]
    fn state_round_trips_exactly() {
        let s = S {
            x: 0.1 + 0.2,
            n: 7,
            v: vec![f64::MIN_POSITIVE, -0.0],
        };
        let mut b = Vec::new();
        save(&s, &mut b).unwrap();
        let back: S = load(&b).unwrap();
        assert_eq!(back.x.to_bits(), s.x.to_bits());
        assert_eq!(back.v[1].to_bits(), (-0.0f64).to_bits());
        assert_eq!(hash(&b).len(), 64);
        b.push(0);
        assert_eq!(
            load::<S>(&b).unwrap_err().0,
            "saved state has 1 unexpected trailing bytes"
        );
    }
}

//! Port values as flat scalar buffers, the same on both sides of the boundary.
//!
//! Each port's value goes, in port order, to one of three buffers by its scalars:
//! `f64` for `F64`, `Vec3` (3), `Array(n)` (n) and the float fields of messages;
//! `i64` for `I64` and `Bool` (0 or 1) and the integer fields of messages; bytes for
//! `Bytes` (concatenated, with one length per byte port). A message's fields follow
//! in declared order. So a layout is a function of the port types alone.

use shipland_framework::value::{Value, ValueType};

/// How many scalars a list of ports takes in each buffer.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Layout {
    pub f64s: usize,
    pub i64s: usize,
    /// Byte ports, and their room at most.
    pub bytes_ports: usize,
    pub bytes_cap: usize,
}

fn add(ty: &ValueType, l: &mut Layout) -> Result<(), String> {
    match ty {
        ValueType::F64 => l.f64s += 1,
        ValueType::Vec3 => l.f64s += 3,
        ValueType::Array(n) => l.f64s += n,
        ValueType::I64 | ValueType::Bool => l.i64s += 1,
        ValueType::Bytes { max_len } => {
            l.bytes_ports += 1;
            l.bytes_cap += max_len;
        }
        ValueType::Message(m) => {
            for f in &m.fields {
                add(&f.ty, l)?;
            }
        }
        ValueType::Any => return Err("a plugin's ports need concrete types, not `any`".into()),
    }
    Ok(())
}

/// The layout of ports of these types.
pub fn layout<'a>(types: impl IntoIterator<Item = &'a ValueType>) -> Result<Layout, String> {
    let mut l = Layout::default();
    for t in types {
        add(t, &mut l)?;
    }
    Ok(l)
}

/// Where one port's scalars sit in the flat buffers, for ports that are plain numbers
/// or vectors: the fast path of the crossing, which writes and reads each value in
/// place instead of appending and parsing (byte packets and messages take the general
/// path of [`Buffers`] and [`Reader`]). The positions are those the general path gives,
/// so both sides may use either.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Slot {
    F64(usize),
    Vec3(usize),
    Array { at: usize, n: usize },
    I64(usize),
    Bool(usize),
}

/// The slots of ports of these types, with the layout they fill; `None` when a port
/// carries bytes, a message or `any`.
pub fn slots<'a>(types: impl IntoIterator<Item = &'a ValueType>) -> Option<(Vec<Slot>, Layout)> {
    let mut l = Layout::default();
    let mut out = Vec::new();
    for t in types {
        out.push(match t {
            ValueType::F64 => Slot::F64(l.f64s),
            ValueType::Vec3 => Slot::Vec3(l.f64s),
            ValueType::Array(n) => Slot::Array { at: l.f64s, n: *n },
            ValueType::I64 => Slot::I64(l.i64s),
            ValueType::Bool => Slot::Bool(l.i64s),
            _ => return None,
        });
        add(t, &mut l).ok()?;
    }
    Some((out, l))
}

impl Slot {
    /// Writes `v` into its place (a value of another variant as zeros, as
    /// [`Buffers::push`] does). The buffers hold the whole layout.
    #[inline(always)]
    pub fn put(self, v: &Value, f64s: &mut [f64], i64s: &mut [i64]) {
        match (self, v) {
            (Slot::F64(at), Value::F64(x)) => {
                if let Some(d) = f64s.get_mut(at) {
                    *d = *x;
                    return;
                }
            }
            (Slot::Vec3(at), Value::Vec3(x)) => {
                if let Some(d) = f64s.get_mut(at..at + 3) {
                    d.copy_from_slice(x);
                    return;
                }
            }
            _ => {}
        }
        self.put_any(v, f64s, i64s);
    }

    fn put_any(self, v: &Value, f64s: &mut [f64], i64s: &mut [i64]) {
        match (self, v) {
            (Slot::F64(at), Value::F64(x)) => f64s[at] = *x,
            (Slot::Vec3(at), Value::Vec3(x)) => f64s[at..at + 3].copy_from_slice(x),
            (Slot::Array { at, n }, Value::Array(x)) => {
                let dst = &mut f64s[at..at + n];
                let k = x.len().min(n);
                dst[..k].copy_from_slice(&x[..k]);
                dst[k..].fill(0.0);
            }
            (Slot::I64(at), Value::I64(x)) => i64s[at] = *x,
            (Slot::Bool(at), Value::Bool(x)) => i64s[at] = i64::from(*x),
            (Slot::F64(at), _) => f64s[at] = 0.0,
            (Slot::Vec3(at), _) => f64s[at..at + 3].fill(0.0),
            (Slot::Array { at, n }, _) => f64s[at..at + n].fill(0.0),
            (Slot::I64(at) | Slot::Bool(at), _) => i64s[at] = 0,
        }
    }

    /// Reads its value into `slot`, reusing the slot's allocation when it already
    /// holds that type.
    #[inline(always)]
    pub fn get(self, f64s: &[f64], i64s: &[i64], slot: &mut Value) {
        match (self, &mut *slot) {
            (Slot::F64(at), Value::F64(x)) => {
                if let Some(v) = f64s.get(at) {
                    *x = *v;
                    return;
                }
            }
            (Slot::Vec3(at), Value::Vec3(x)) => {
                if let Some(v) = f64s.get(at..at + 3) {
                    x.copy_from_slice(v);
                    return;
                }
            }
            _ => {}
        }
        self.get_any(f64s, i64s, slot);
    }

    fn get_any(self, f64s: &[f64], i64s: &[i64], slot: &mut Value) {
        match (self, &mut *slot) {
            (Slot::F64(at), Value::F64(x)) => *x = f64s[at],
            (Slot::Vec3(at), Value::Vec3(x)) => x.copy_from_slice(&f64s[at..at + 3]),
            (Slot::Array { at, n }, Value::Array(x)) if x.len() == n => x.copy_from_slice(&f64s[at..at + n]),
            (Slot::I64(at), Value::I64(x)) => *x = i64s[at],
            (Slot::Bool(at), Value::Bool(x)) => *x = i64s[at] != 0,
            (Slot::F64(at), _) => *slot = Value::F64(f64s[at]),
            (Slot::Vec3(at), _) => {
                let mut v = [0.0; 3];
                v.copy_from_slice(&f64s[at..at + 3]);
                *slot = Value::Vec3(v);
            }
            (Slot::Array { at, n }, _) => *slot = Value::Array(f64s[at..at + n].to_vec()),
            (Slot::I64(at), _) => *slot = Value::I64(i64s[at]),
            (Slot::Bool(at), _) => *slot = Value::Bool(i64s[at] != 0),
        }
    }
}

/// Buffers being filled.
#[derive(Default, Debug)]
pub struct Buffers {
    pub f64s: Vec<f64>,
    pub i64s: Vec<i64>,
    pub bytes: Vec<u8>,
    pub bytes_lens: Vec<u32>,
}

impl Buffers {
    pub fn clear(&mut self) {
        self.f64s.clear();
        self.i64s.clear();
        self.bytes.clear();
        self.bytes_lens.clear();
    }

    /// Appends `v` (of type `ty`; a value of another variant is written as zeros).
    pub fn push(&mut self, ty: &ValueType, v: &Value) {
        match (ty, v) {
            (ValueType::F64, Value::F64(x)) => self.f64s.push(*x),
            (ValueType::Vec3, Value::Vec3(x)) => self.f64s.extend_from_slice(x),
            (ValueType::Array(n), Value::Array(x)) => {
                self.f64s
                    .extend(x.iter().copied().chain(std::iter::repeat(0.0)).take(*n));
            }
            (ValueType::I64, Value::I64(x)) => self.i64s.push(*x),
            (ValueType::Bool, Value::Bool(x)) => self.i64s.push(i64::from(*x)),
            (ValueType::Bytes { max_len }, Value::Bytes(b)) => {
                let b = &b[..b.len().min(*max_len)];
                self.bytes.extend_from_slice(b);
                self.bytes_lens.push(b.len() as u32);
            }
            (ValueType::Message(m), Value::Message(fields)) => {
                for (f, x) in m.fields.iter().zip(fields) {
                    self.push(&f.ty, x);
                }
            }
            (ty, _) => self.push(ty, &ty.zero()),
        }
    }
}

/// Reads values back from buffers, in the order they were written.
pub struct Reader<'a> {
    pub f64s: &'a [f64],
    pub i64s: &'a [i64],
    pub bytes: &'a [u8],
    pub bytes_lens: &'a [u32],
}

impl Reader<'_> {
    /// Reads the next value of type `ty` into `slot`, reusing its allocation when
    /// it already holds that type.
    pub fn read_into(&mut self, ty: &ValueType, slot: &mut Value) {
        match (ty, &mut *slot) {
            (ValueType::F64, Value::F64(x)) => {
                if let Some((v, rest)) = self.f64s.split_first() {
                    *x = *v;
                    self.f64s = rest;
                }
            }
            (ValueType::Vec3, Value::Vec3(x)) if self.f64s.len() >= 3 => {
                x.copy_from_slice(&self.f64s[..3]);
                self.f64s = &self.f64s[3..];
            }
            (ValueType::Array(n), Value::Array(x)) if self.f64s.len() >= *n && x.len() == *n => {
                x.copy_from_slice(&self.f64s[..*n]);
                self.f64s = &self.f64s[*n..];
            }
            (ValueType::I64, Value::I64(x)) => {
                if let Some((v, rest)) = self.i64s.split_first() {
                    *x = *v;
                    self.i64s = rest;
                }
            }
            (ValueType::Bool, Value::Bool(x)) => {
                if let Some((v, rest)) = self.i64s.split_first() {
                    *x = *v != 0;
                    self.i64s = rest;
                }
            }
            (ValueType::Message(m), Value::Message(fields)) if fields.len() == m.fields.len() => {
                for (f, x) in m.fields.iter().zip(fields.iter_mut()) {
                    self.read_into(&f.ty, x);
                }
            }
            _ => *slot = self.next(ty),
        }
    }

    /// Passes over the next value of type `ty`.
    pub fn skip(&mut self, ty: &ValueType) {
        fn drop_n<T>(buf: &mut &[T], n: usize) {
            *buf = &buf[n.min(buf.len())..];
        }
        match ty {
            ValueType::F64 => drop_n(&mut self.f64s, 1),
            ValueType::Vec3 => drop_n(&mut self.f64s, 3),
            ValueType::Array(n) => drop_n(&mut self.f64s, *n),
            ValueType::I64 | ValueType::Bool => drop_n(&mut self.i64s, 1),
            ValueType::Bytes { max_len } => {
                let len = self.bytes_lens.first().copied().unwrap_or(0) as usize;
                drop_n(&mut self.bytes_lens, 1);
                drop_n(&mut self.bytes, len.min(*max_len));
            }
            ValueType::Message(m) => m.fields.iter().for_each(|f| self.skip(&f.ty)),
            ValueType::Any => {}
        }
    }

    /// The next value of type `ty` (zeros where the buffers run short).
    pub fn next(&mut self, ty: &ValueType) -> Value {
        fn take<'b, T: Copy + Default>(buf: &mut &'b [T], n: usize) -> &'b [T] {
            let k = n.min(buf.len());
            let (a, b) = buf.split_at(k);
            *buf = b;
            a
        }
        match ty {
            ValueType::F64 => Value::F64(take(&mut self.f64s, 1).first().copied().unwrap_or(0.0)),
            ValueType::Vec3 => {
                let s = take(&mut self.f64s, 3);
                let mut v = [0.0; 3];
                v[..s.len()].copy_from_slice(s);
                Value::Vec3(v)
            }
            ValueType::Array(n) => {
                let s = take(&mut self.f64s, *n);
                let mut v = s.to_vec();
                v.resize(*n, 0.0);
                Value::Array(v)
            }
            ValueType::I64 => Value::I64(take(&mut self.i64s, 1).first().copied().unwrap_or(0)),
            ValueType::Bool => Value::Bool(take(&mut self.i64s, 1).first().copied().unwrap_or(0) != 0),
            ValueType::Bytes { max_len } => {
                let len = take(&mut self.bytes_lens, 1).first().copied().unwrap_or(0) as usize;
                Value::Bytes(take(&mut self.bytes, len.min(*max_len)).to_vec())
            }
            ValueType::Message(m) => Value::Message(m.fields.iter().map(|f| self.next(&f.ty)).collect()),
            ValueType::Any => Value::F64(0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use shipland_framework::value::{Field, MessageType, Unit};
    use std::sync::Arc;

    #[test]
    fn values_go_through_the_buffers_and_back_exactly() {
        let msg = ValueType::Message(Arc::new(MessageType {
            name: "Ref".into(),
            fields: vec![
                Field {
                    name: "p".into(),
                    ty: ValueType::Vec3,
                    unit: Unit::new("m"),
                },
                Field {
                    name: "ok".into(),
                    ty: ValueType::Bool,
                    unit: Unit::new("1"),
                },
            ],
        }));
        let types = [
            ValueType::F64,
            ValueType::I64,
            ValueType::Bytes { max_len: 4 },
            ValueType::Array(2),
            msg,
            ValueType::Bytes { max_len: 8 },
        ];
        let values = [
            Value::F64(-0.0),
            Value::I64(i64::MIN),
            Value::Bytes(vec![1, 2, 3]),
            Value::Array(vec![f64::MIN_POSITIVE, 1e308]),
            Value::Message(vec![Value::Vec3([1.0, 2.0, 3.0]), Value::Bool(true)]),
            Value::Bytes(vec![]),
        ];
        let mut b = Buffers::default();
        for (t, v) in types.iter().zip(&values) {
            b.push(t, v);
        }
        let l = layout(&types).unwrap();
        assert_eq!((l.f64s, l.i64s, l.bytes_ports, l.bytes_cap), (6, 2, 2, 12));
        assert_eq!((b.f64s.len(), b.i64s.len(), b.bytes_lens.len()), (6, 2, 2));
        let mut r = Reader {
            f64s: &b.f64s,
            i64s: &b.i64s,
            bytes: &b.bytes,
            bytes_lens: &b.bytes_lens,
        };
        for (t, v) in types.iter().zip(&values) {
            let back = r.next(t);
            assert_eq!(format!("{back:?}"), format!("{v:?}"));
        }
        assert!(layout(&[ValueType::Any]).is_err());
    }

    #[test]
    fn slots_put_values_where_the_general_path_does() {
        let types = [
            ValueType::Vec3,
            ValueType::I64,
            ValueType::F64,
            ValueType::Bool,
            ValueType::Array(2),
        ];
        let values = [
            Value::Vec3([1.0, -2.0, 3.5]),
            Value::I64(-7),
            Value::F64(f64::MIN_POSITIVE),
            Value::Bool(true),
            Value::Array(vec![4.0, 5.0]),
        ];
        let mut general = Buffers::default();
        for (t, v) in types.iter().zip(&values) {
            general.push(t, v);
        }
        let (slots, l) = slots(&types).unwrap();
        assert_eq!(l, layout(&types).unwrap());
        let (mut f, mut i) = (vec![f64::NAN; l.f64s], vec![99; l.i64s]);
        for (s, v) in slots.iter().zip(&values) {
            s.put(v, &mut f, &mut i);
        }
        assert_eq!(format!("{f:?} {i:?}"), format!("{:?} {:?}", general.f64s, general.i64s));
        // Back into slots of the right type, and of another (replaced).
        for (s, v) in slots.iter().zip(&values) {
            let mut same = v.clone();
            s.get(&f, &i, &mut same);
            assert_eq!(&same, v);
            let mut other = Value::Bytes(vec![1]);
            s.get(&f, &i, &mut other);
            assert_eq!(&other, v);
        }
        // A value of another variant goes as zeros, as in the general path.
        slots[0].put(&Value::F64(1.0), &mut f, &mut i);
        assert_eq!(&f[..3], &[0.0; 3]);
        assert!(super::slots(&[ValueType::Bytes { max_len: 4 }]).is_none());
    }
}

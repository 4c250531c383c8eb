//! Every floating-point number inside a `serde` value, with its path: what the range
//! checks of [`super::ParamSchema::check`] read. (`serde_json` would turn NaN and ±∞
//! into `null`, which is why this is a serializer of its own.)
//!
//! Paths are field names joined by `.`, elements as `[i]` and enum payloads by the
//! variant's name: `sea.hs_m`, `position_m[2]`, `cut.TimeToGo`.

use serde::ser::{self, Serialize};
use std::fmt;

/// The floats in `value`, in serialisation order.
pub fn floats<T: Serialize + ?Sized>(value: &T) -> Vec<(String, f64)> {
    let mut c = Collector {
        path: String::new(),
        out: Vec::new(),
    };
    // The collector itself never fails; a failing `Serialize` impl only cuts the list short.
    let _ = value.serialize(&mut c);
    c.out
}

struct Collector {
    path: String,
    out: Vec<(String, f64)>,
}

#[derive(Debug)]
struct Never;

impl fmt::Display for Never {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("value not collectable")
    }
}

impl std::error::Error for Never {}

impl ser::Error for Never {
    fn custom<T: fmt::Display>(_: T) -> Self {
        Never
    }
}

impl Collector {
    fn with<F: FnOnce(&mut Collector) -> Result<(), Never>>(&mut self, seg: &str, f: F) -> Result<(), Never> {
        let len = self.path.len();
        if seg.starts_with('[') || self.path.is_empty() {
            self.path.push_str(seg);
        } else {
            self.path.push('.');
            self.path.push_str(seg);
        }
        let r = f(self);
        self.path.truncate(len);
        r
    }
}

/// Sequence, tuple and map state: counts elements for their `[i]`.
struct Seq<'a> {
    c: &'a mut Collector,
    i: usize,
}

macro_rules! ignore {
    ($($f:ident: $t:ty),*) => {
        $(fn $f(self, _: $t) -> Result<(), Never> { Ok(()) })*
    };
}

impl<'a> ser::Serializer for &'a mut Collector {
    type Ok = ();
    type Error = Never;
    type SerializeSeq = Seq<'a>;
    type SerializeTuple = Seq<'a>;
    type SerializeTupleStruct = Seq<'a>;
    type SerializeTupleVariant = Seq<'a>;
    type SerializeMap = Seq<'a>;
    type SerializeStruct = Seq<'a>;
    type SerializeStructVariant = Seq<'a>;

    ignore!(serialize_bool: bool, serialize_i8: i8, serialize_i16: i16, serialize_i32: i32, serialize_i64: i64,
        serialize_u8: u8, serialize_u16: u16, serialize_u32: u32, serialize_u64: u64, serialize_char: char,
        serialize_str: &str, serialize_bytes: &[u8]);

    fn serialize_f32(self, v: f32) -> Result<(), Never> {
        self.serialize_f64(f64::from(v))
    }
    fn serialize_f64(self, v: f64) -> Result<(), Never> {
        self.out.push((self.path.clone(), v));
        Ok(())
    }
    fn serialize_none(self) -> Result<(), Never> {
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<(), Never> {
        v.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), Never> {
        Ok(())
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<(), Never> {
        Ok(())
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> Result<(), Never> {
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, _: &'static str, v: &T) -> Result<(), Never> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        v: &T,
    ) -> Result<(), Never> {
        self.with(variant, |c| v.serialize(c))
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Seq<'a>, Never> {
        Ok(Seq { c: self, i: 0 })
    }
    fn serialize_tuple(self, _: usize) -> Result<Seq<'a>, Never> {
        Ok(Seq { c: self, i: 0 })
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Seq<'a>, Never> {
        Ok(Seq { c: self, i: 0 })
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _: usize,
    ) -> Result<Seq<'a>, Never> {
        push_segment(&mut self.path, variant);
        Ok(Seq { c: self, i: 0 })
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Seq<'a>, Never> {
        Ok(Seq { c: self, i: 0 })
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Seq<'a>, Never> {
        Ok(Seq { c: self, i: 0 })
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _: usize,
    ) -> Result<Seq<'a>, Never> {
        push_segment(&mut self.path, variant);
        Ok(Seq { c: self, i: 0 })
    }
}

fn push_segment(path: &mut String, seg: &str) {
    if !path.is_empty() {
        path.push('.');
    }
    path.push_str(seg);
}

/// Takes the last segment (a variant name) off the path when a variant's body ends.
fn pop_segment(path: &mut String) {
    match path.rfind('.') {
        Some(i) => path.truncate(i),
        None => path.clear(),
    }
}

impl Seq<'_> {
    fn element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Never> {
        let seg = format!("[{}]", self.i);
        self.i += 1;
        self.c.with(&seg, |c| v.serialize(c))
    }
}

/// The element-wise serializer traits: each element gets its `[i]`.
macro_rules! elements {
    ($($tr:ident :: $f:ident),*) => {
        $(impl ser::$tr for Seq<'_> {
            type Ok = ();
            type Error = Never;
            fn $f<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Never> {
                self.element(v)
            }
            fn end(self) -> Result<(), Never> {
                Ok(())
            }
        })*
    };
}

elements!(
    SerializeSeq::serialize_element,
    SerializeTuple::serialize_element,
    SerializeTupleStruct::serialize_field
);

impl ser::SerializeTupleVariant for Seq<'_> {
    type Ok = ();
    type Error = Never;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Never> {
        self.element(v)
    }
    fn end(self) -> Result<(), Never> {
        pop_segment(&mut self.c.path);
        Ok(())
    }
}

impl ser::SerializeMap for Seq<'_> {
    type Ok = ();
    type Error = Never;
    // Map keys are not fields of the schema: their values are checked for being finite only.
    fn serialize_key<T: Serialize + ?Sized>(&mut self, _: &T) -> Result<(), Never> {
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Never> {
        self.element(v)
    }
    fn end(self) -> Result<(), Never> {
        Ok(())
    }
}

impl ser::SerializeStruct for Seq<'_> {
    type Ok = ();
    type Error = Never;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, key: &'static str, v: &T) -> Result<(), Never> {
        self.c.with(key, |c| v.serialize(c))
    }
    fn end(self) -> Result<(), Never> {
        Ok(())
    }
}

impl ser::SerializeStructVariant for Seq<'_> {
    type Ok = ();
    type Error = Never;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, key: &'static str, v: &T) -> Result<(), Never> {
        self.c.with(key, |c| v.serialize(c))
    }
    fn end(self) -> Result<(), Never> {
        pop_segment(&mut self.c.path);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(serde::Serialize)]
    enum Cut {
        TimeToGo(f64),
        Never,
    }

    #[derive(serde::Serialize)]
    struct Sea {
        hs_m: f64,
    }

    #[derive(serde::Serialize)]
    struct P {
        mass_kg: f64,
        position_m: [f64; 3],
        sea: Sea,
        cut: Cut,
        never: Cut,
        maybe: Option<f64>,
        n: u32,
    }

    #[test]
    fn every_float_comes_with_its_path_and_exact_value() {
        let p = P {
            mass_kg: f64::NAN,
            position_m: [1.0, -0.0, f64::INFINITY],
            sea: Sea { hs_m: 2.0 },
            cut: Cut::TimeToGo(1.5),
            never: Cut::Never,
            maybe: Some(3.0),
            n: 7,
        };
        let got = floats(&p);
        let names: Vec<&str> = got.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "mass_kg",
                "position_m[0]",
                "position_m[1]",
                "position_m[2]",
                "sea.hs_m",
                "cut.TimeToGo",
                "maybe"
            ]
        );
        assert!(got[0].1.is_nan());
        assert_eq!(got[2].1.to_bits(), (-0.0f64).to_bits());
        assert_eq!(got[3].1, f64::INFINITY);
    }
}

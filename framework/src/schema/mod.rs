//! Parameter schemas: every parameter of a kind, with its type, unit, default, allowed
//! range and description, from one declaration.
//!
//! A Rust kind's `Params` struct derives `schemars::JsonSchema` next to serde's
//! traits; doc comments become descriptions, and each physical parameter names its
//! unit and range in one attribute:
//!
//! ```ignore
//! /// Mass at t = 0 (airframe and fuel).
//! #[schemars(extend("unit" = "kg", "range" = "(0, 1000]"))]
//! pub mass_kg: f64,
//! ```
//!
//! A range is an interval, `[` and `]` closed, `(` and `)` open, `inf` for no bound:
//! `(0, inf)`, `[-80, 80]`, `[0, 1]`. [`ParamSchema::of`] reads the JSON schema
//! `schemars` derives into a flat list of [`ParamField`]s (nested structs as dotted
//! names, `sea.hs_m`, in the order of the kind's defaults), and
//! [`ParamSchema::check`] refuses a parameter value outside its range, and any
//! NaN or infinite number whose range does not include it, before the kind sees it.
//! Plugins and FMU importers build a [`ParamSchema`] directly.

mod numbers;

pub use numbers::floats;

use crate::graph::params::split;
use serde_json::Value as Json;
use std::fmt;

/// An interval of allowed values (serialised as its text, `(0, inf)`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub lo: f64,
    pub lo_closed: bool,
    pub hi: f64,
    pub hi_closed: bool,
}

impl Range {
    /// Parses `(0, inf)`, `[-80, 80]`, `[0, 1e4)`.
    pub fn parse(text: &str) -> Result<Range, String> {
        let t = text.trim();
        let bad = || format!("range `{text}`: write an interval such as `(0, inf)` or `[-80, 80]`");
        let lo_closed = match t.chars().next() {
            Some('[') => true,
            Some('(') => false,
            _ => return Err(bad()),
        };
        let hi_closed = match t.chars().last() {
            Some(']') => true,
            Some(')') => false,
            _ => return Err(bad()),
        };
        let inner = &t[1..t.len() - 1];
        let (a, b) = inner.split_once(',').ok_or_else(bad)?;
        let num = |s: &str| -> Result<f64, String> {
            match s.trim() {
                "inf" | "+inf" => Ok(f64::INFINITY),
                "-inf" => Ok(f64::NEG_INFINITY),
                x => x.parse::<f64>().map_err(|_| bad()),
            }
        };
        let (lo, hi) = (num(a)?, num(b)?);
        if lo.is_nan() || hi.is_nan() || lo > hi {
            return Err(bad());
        }
        Ok(Range {
            lo,
            lo_closed,
            hi,
            hi_closed,
        })
    }

    pub fn contains(&self, x: f64) -> bool {
        let above = if self.lo_closed { x >= self.lo } else { x > self.lo };
        let below = if self.hi_closed { x <= self.hi } else { x < self.hi };
        above && below
    }

    /// `> 0`, `≥ 0`, `within [−80, 80]`, with the unit after the numbers.
    pub fn rule(&self, unit: &str) -> String {
        let u = match unit.trim() {
            "" | "1" => String::new(),
            u => format!(" {u}"),
        };
        let lo_open_end = self.lo == f64::NEG_INFINITY;
        let hi_open_end = self.hi == f64::INFINITY;
        match (lo_open_end, hi_open_end) {
            (true, true) => "a number".to_string(),
            (false, true) if !self.hi_closed => {
                format!("{} {}{u}", if self.lo_closed { "≥" } else { ">" }, self.lo)
            }
            (true, false) if !self.lo_closed => {
                format!("{} {}{u}", if self.hi_closed { "≤" } else { "<" }, self.hi)
            }
            _ => format!("within {self}{u}"),
        }
    }
}

impl serde::Serialize for Range {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

impl<'de> serde::Deserialize<'de> for Range {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Range, D::Error> {
        let t = String::deserialize(d)?;
        Range::parse(&t).map_err(serde::de::Error::custom)
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = |x: f64| {
            if x == f64::INFINITY {
                "inf".to_string()
            } else if x == f64::NEG_INFINITY {
                "-inf".to_string()
            } else {
                format!("{x}")
            }
        };
        write!(
            f,
            "{}{}, {}{}",
            if self.lo_closed { '[' } else { '(' },
            n(self.lo),
            n(self.hi),
            if self.hi_closed { ']' } else { ')' }
        )
    }
}

/// The type of a parameter, as far as a user or an FMU sees it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum ParamType {
    Real,
    Integer,
    Bool,
    Text,
    /// A fixed number of reals, e.g. a position `(x, y, z)`.
    Reals(usize),
    /// A list of any length (its element type written out).
    List(String),
    /// One of named choices (an enum without data).
    Choice(Vec<String>),
    /// One of variants, some with data: `Distance(f64) | TimeToGo(f64) | Never`.
    Variant(Vec<String>),
    /// `Some(…)` or `None`.
    Optional(Box<ParamType>),
    /// Anything else, described.
    Other(String),
}

impl fmt::Display for ParamType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamType::Real => f.write_str("f64"),
            ParamType::Integer => f.write_str("integer"),
            ParamType::Bool => f.write_str("bool"),
            ParamType::Text => f.write_str("string"),
            ParamType::Reals(n) => write!(f, "({})", vec!["f64"; *n].join(", ")),
            ParamType::List(e) => write!(f, "[{e}]"),
            ParamType::Choice(v) | ParamType::Variant(v) => f.write_str(&v.join(" | ")),
            ParamType::Optional(t) => write!(f, "Option<{t}>"),
            ParamType::Other(s) => f.write_str(s),
        }
    }
}

/// One parameter of a kind.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ParamField {
    /// The name, with `.` between nested struct fields (`sea.hs_m`).
    pub name: String,
    pub ty: ParamType,
    /// The unit's text (parse it with [`crate::unit::Unit::parse`]); `None` for none.
    pub unit: Option<String>,
    pub range: Option<Range>,
    /// The default as RON text, from the kind's defaults.
    pub default: Option<String>,
    /// What it is (the doc comment).
    pub description: String,
}

impl ParamField {
    /// The description's first sentence, lower-cased, for messages (`; the lag's time constant`).
    pub fn role(&self) -> String {
        let d = self.description.trim();
        let first = d
            .split("\n\n")
            .next()
            .unwrap_or(d)
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ");
        // A sentence ends at a full stop followed by a capital (not at `e.g.`) or a colon.
        let b = first.as_bytes();
        let end = (0..b.len())
            .find(|&i| {
                (b[i] == b'.' && b.get(i + 1) == Some(&b' ') && b.get(i + 2).is_some_and(|c| c.is_ascii_uppercase()))
                    || (matches!(b[i], b':' | b';') && b.get(i + 1) == Some(&b' '))
            })
            .unwrap_or(first.len());
        let s = first[..end].trim_end_matches('.');
        // Lower-case the first letter: it follows "; " in a message.
        let mut c = s.chars();
        match c.next() {
            Some(f) if !c.as_str().starts_with(|x: char| x.is_uppercase()) => f.to_lowercase().chain(c).collect(),
            Some(f) => std::iter::once(f).chain(c).collect(),
            None => String::new(),
        }
    }
}

/// Every parameter of a kind.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ParamSchema {
    pub fields: Vec<ParamField>,
}

/// A parameter value refused by its schema.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Refusal {
    /// The top-level parameter it is in (for locating it in the file).
    pub parameter: String,
    pub message: String,
}

impl ParamSchema {
    /// The schema of `P`, with defaults and field order from `defaults` (RON text).
    pub fn of<P: schemars::JsonSchema>(defaults: &str) -> Result<ParamSchema, String> {
        let root = schemars::schema_for!(P);
        ParamSchema::from_json(root.as_value(), defaults)
    }

    /// Reads a JSON schema as `schemars` writes it (draft 2020-12, `$defs`).
    pub fn from_json(root: &Json, defaults: &str) -> Result<ParamSchema, String> {
        let mut fields = Vec::new();
        walk(root, root, "", Some(defaults), &mut fields)?;
        Ok(ParamSchema { fields })
    }

    pub fn field(&self, name: &str) -> Option<&ParamField> {
        self.fields.iter().find(|f| f.name == name)
    }

    /// The field a number at `path` (as [`floats`] names it) belongs to: `position_m[2]`
    /// is in `position_m`, `cut.TimeToGo` in `cut`.
    fn field_of(&self, path: &str) -> Option<&ParamField> {
        let mut p = path;
        loop {
            let base = p.split('[').next().unwrap_or(p);
            if let Some(f) = self.field(base) {
                return Some(f);
            }
            match base.rfind('.') {
                Some(i) => p = &base[..i],
                None => return None,
            }
        }
    }

    /// Refuses any number outside its parameter's range, and any NaN or infinity that
    /// the range does not allow (a parameter without a range must be finite).
    pub fn check<P: serde::Serialize>(&self, params: &P) -> Result<(), Refusal> {
        for (path, x) in floats(params) {
            let field = self.field_of(&path);
            let ok = match field.and_then(|f| f.range) {
                Some(r) => r.contains(x),
                None => x.is_finite(),
            };
            if ok {
                continue;
            }
            let parameter = path.split(['.', '[']).next().unwrap_or(&path).to_string();
            let (rule, role) = match field {
                Some(f) => (
                    match f.range {
                        Some(r) if x.is_finite() || r.lo.is_finite() || r.hi.is_finite() => {
                            r.rule(f.unit.as_deref().unwrap_or(""))
                        }
                        _ => "a finite number".to_string(),
                    },
                    if f.role().is_empty() {
                        String::new()
                    } else {
                        format!("; {}", f.role())
                    },
                ),
                None => ("a finite number".to_string(), String::new()),
            };
            let rule = if x.is_nan() && !rule.starts_with("a ") {
                format!("{rule} (and not NaN)")
            } else {
                rule
            };
            return Err(Refusal {
                parameter,
                message: format!("{path} must be {rule} (got {}){role}", crate::check::short_number(x)),
            });
        }
        Ok(())
    }

    /// A table: name, type, unit, default, range, description.
    pub fn table(&self) -> String {
        use std::fmt::Write;
        let w = self.fields.iter().map(|f| f.name.len()).max().unwrap_or(4).max(4);
        let mut s = String::new();
        for f in &self.fields {
            let _ = writeln!(
                s,
                "  {:<w$}  {}{}{}{}",
                f.name,
                f.ty,
                f.unit.as_ref().map(|u| format!(" [{u}]")).unwrap_or_default(),
                f.default.as_ref().map(|d| format!(" = {d}")).unwrap_or_default(),
                f.range.map(|r| format!(", in {r}")).unwrap_or_default(),
            );
            let role = f.description.trim();
            if !role.is_empty() {
                for line in role.lines() {
                    let _ = writeln!(s, "  {:<w$}    {}", "", line.trim());
                }
            }
        }
        s
    }
}

/// Follows a `$ref` into `$defs`.
fn resolve<'a>(root: &'a Json, node: &'a Json) -> &'a Json {
    match node.get("$ref").and_then(Json::as_str) {
        Some(r) => r
            .strip_prefix("#/$defs/")
            .and_then(|name| root.get("$defs").and_then(|d| d.get(name)))
            .unwrap_or(node),
        None => node,
    }
}

fn is_struct(node: &Json) -> bool {
    node.get("type").and_then(Json::as_str) == Some("object") && node.get("properties").is_some()
}

fn walk(
    root: &Json,
    node: &Json,
    prefix: &str,
    defaults: Option<&str>,
    out: &mut Vec<ParamField>,
) -> Result<(), String> {
    let node = resolve(root, node);
    let Some(props) = node.get("properties").and_then(Json::as_object) else {
        return Ok(());
    };
    // Order: as in the defaults (the struct's declaration order), then the rest by name.
    let split = defaults.and_then(|d| split(d).ok());
    let mut names: Vec<String> = split
        .as_ref()
        .map(|s| s.entries.iter().map(|e| e.key.to_string()).collect())
        .unwrap_or_default();
    names.retain(|n| props.contains_key(n));
    for k in props.keys() {
        if !names.contains(k) {
            names.push(k.clone());
        }
    }
    for name in names {
        let prop = &props[&name];
        let target = resolve(root, prop);
        let default = split
            .as_ref()
            .and_then(|s| s.entries.iter().find(|e| e.key == name))
            .map(|e| e.value.to_string());
        let full = if prefix.is_empty() {
            name.clone()
        } else {
            format!("{prefix}.{name}")
        };
        if is_struct(target) {
            walk(root, target, &full, default.as_deref(), out)?;
            continue;
        }
        let description = prop
            .get("description")
            .or_else(|| target.get("description"))
            .and_then(Json::as_str)
            .unwrap_or("")
            .to_string();
        let unit = prop.get("unit").and_then(Json::as_str).map(str::to_string);
        let range = match prop.get("range").and_then(Json::as_str) {
            Some(r) => Some(Range::parse(r).map_err(|e| format!("parameter {full}: {e}"))?),
            None => json_range(prop),
        };
        out.push(ParamField {
            name: full,
            ty: type_of(root, prop),
            unit,
            range,
            default,
            description,
        });
    }
    Ok(())
}

/// A range from JSON Schema's `minimum`/`maximum` (`schemars(range(…))`, unsigned integers).
fn json_range(prop: &Json) -> Option<Range> {
    let lo = prop.get("minimum").and_then(Json::as_f64);
    let hi = prop.get("maximum").and_then(Json::as_f64);
    let xlo = prop.get("exclusiveMinimum").and_then(Json::as_f64);
    let xhi = prop.get("exclusiveMaximum").and_then(Json::as_f64);
    if lo.is_none() && hi.is_none() && xlo.is_none() && xhi.is_none() {
        return None;
    }
    Some(Range {
        lo: xlo.or(lo).unwrap_or(f64::NEG_INFINITY),
        lo_closed: xlo.is_none() && lo.is_some(),
        hi: xhi.or(hi).unwrap_or(f64::INFINITY),
        hi_closed: xhi.is_none() && hi.is_some(),
    })
}

fn type_of(root: &Json, prop: &Json) -> ParamType {
    let node = resolve(root, prop);
    if let Some(any) = node.get("anyOf").and_then(Json::as_array) {
        let not_null: Vec<&Json> = any
            .iter()
            .filter(|s| s.get("type").and_then(Json::as_str) != Some("null"))
            .collect();
        if not_null.len() == 1 && any.len() == 2 {
            return ParamType::Optional(Box::new(type_of(root, not_null[0])));
        }
    }
    if let Some(one) = node.get("oneOf").and_then(Json::as_array) {
        let mut names = Vec::new();
        let mut data = false;
        for v in one {
            if let Some(e) = v.get("enum").and_then(Json::as_array) {
                names.extend(e.iter().filter_map(Json::as_str).map(str::to_string));
            } else if let Some(p) = v.get("properties").and_then(Json::as_object) {
                data = true;
                for (k, inner) in p {
                    names.push(format!("{k}({})", type_of(root, inner)));
                }
            } else if let Some(c) = v.get("const").and_then(Json::as_str) {
                names.push(c.to_string());
            }
        }
        return if data {
            ParamType::Variant(names)
        } else {
            ParamType::Choice(names)
        };
    }
    if let Some(e) = node.get("enum").and_then(Json::as_array) {
        return ParamType::Choice(e.iter().filter_map(Json::as_str).map(str::to_string).collect());
    }
    let ty = node.get("type");
    if let Some(list) = ty.and_then(Json::as_array) {
        let not_null: Vec<&str> = list.iter().filter_map(Json::as_str).filter(|t| *t != "null").collect();
        if not_null.len() == 1 && list.len() == 2 {
            let mut inner = node.clone();
            inner["type"] = Json::String(not_null[0].to_string());
            return ParamType::Optional(Box::new(type_of(root, &inner)));
        }
    }
    match ty.and_then(Json::as_str) {
        Some("number") => ParamType::Real,
        Some("integer") => ParamType::Integer,
        Some("boolean") => ParamType::Bool,
        Some("string") => ParamType::Text,
        Some("array") => {
            let items = node.get("items").map(|i| type_of(root, i));
            let (min, max) = (
                node.get("minItems").and_then(Json::as_u64),
                node.get("maxItems").and_then(Json::as_u64),
            );
            match (items, min, max) {
                (Some(ParamType::Real), Some(a), Some(b)) if a == b => ParamType::Reals(a as usize),
                (Some(t), _, _) => ParamType::List(t.to_string()),
                (None, _, _) => ParamType::List("any".into()),
            }
        }
        Some("object") => ParamType::Other("struct".into()),
        Some(t) => ParamType::Other(t.into()),
        None => ParamType::Other("any".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use schemars::JsonSchema;
    use serde::{Deserialize, Serialize};

    /// The sea.
    #[derive(Serialize, Deserialize, JsonSchema)]
    struct Sea {
        /// Significant wave height. Of the seaway.
        #[schemars(extend("unit" = "m", "range" = "[0, 20]"))]
        hs_m: f64,
    }

    #[derive(Serialize, Deserialize, JsonSchema)]
    enum Cut {
        Distance(f64),
        Never,
    }

    #[derive(Serialize, Deserialize, JsonSchema)]
    enum Shape {
        Scalar,
        Vec3,
    }

    #[derive(Serialize, Deserialize, JsonSchema)]
    #[serde(deny_unknown_fields)]
    struct P {
        /// Mass at t = 0.
        #[schemars(extend("unit" = "kg", "range" = "(0, 1000]"))]
        mass_kg: f64,
        /// Where it starts.
        #[schemars(extend("unit" = "m"))]
        position_m: [f64; 3],
        sea: Sea,
        /// When to cut the engine.
        cut: Cut,
        shape: Shape,
        label: Option<String>,
        #[schemars(extend("range" = "[1, inf]"))]
        stop_s: f64,
        count: u32,
    }

    const DEFAULTS: &str = "(mass_kg: 10.0, position_m: (0.0, 0.0, 100.0), sea: (hs_m: 1.0), cut: Distance(25.0), shape: Scalar, label: None, stop_s: inf, count: 3)";

    fn p() -> P {
        P {
            mass_kg: 10.0,
            position_m: [0.0, 0.0, 100.0],
            sea: Sea { hs_m: 1.0 },
            cut: Cut::Distance(25.0),
            shape: Shape::Scalar,
            label: None,
            stop_s: f64::INFINITY,
            count: 3,
        }
    }

    #[test]
    fn fields_come_flat_in_declaration_order_with_units_ranges_and_defaults() {
        let s = ParamSchema::of::<P>(DEFAULTS).unwrap();
        let names: Vec<&str> = s.fields.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "mass_kg",
                "position_m",
                "sea.hs_m",
                "cut",
                "shape",
                "label",
                "stop_s",
                "count"
            ]
        );
        let m = s.field("mass_kg").unwrap();
        assert_eq!(m.ty, ParamType::Real);
        assert_eq!(m.unit.as_deref(), Some("kg"));
        assert_eq!(m.range.unwrap().to_string(), "(0, 1000]");
        assert_eq!(m.default.as_deref(), Some("10.0"));
        assert_eq!(m.description, "Mass at t = 0.");
        assert_eq!(s.field("position_m").unwrap().ty, ParamType::Reals(3));
        assert_eq!(s.field("sea.hs_m").unwrap().default.as_deref(), Some("1.0"));
        assert_eq!(s.field("sea.hs_m").unwrap().role(), "significant wave height");
        // schemars lists the variants without data first.
        assert_eq!(s.field("cut").unwrap().ty.to_string(), "Never | Distance(f64)");
        assert_eq!(s.field("shape").unwrap().ty.to_string(), "Scalar | Vec3");
        assert_eq!(s.field("label").unwrap().ty.to_string(), "Option<string>");
        assert_eq!(s.field("count").unwrap().range.unwrap().to_string(), "[0, inf)");
        assert!(s.table().contains("mass_kg     f64 [kg] = 10.0, in (0, 1000]"));
    }

    #[test]
    fn values_outside_their_range_are_refused_with_the_rule() {
        let s = ParamSchema::of::<P>(DEFAULTS).unwrap();
        assert_eq!(s.check(&p()), Ok(()));
        let refuse = |f: &dyn Fn(&mut P)| {
            let mut v = p();
            f(&mut v);
            s.check(&v).unwrap_err()
        };
        assert_eq!(
            refuse(&|v| v.mass_kg = -1.0),
            Refusal {
                parameter: "mass_kg".into(),
                message: "mass_kg must be within (0, 1000] kg (got -1); mass at t = 0".into()
            }
        );
        assert_eq!(
            refuse(&|v| v.mass_kg = f64::NAN).message,
            "mass_kg must be within (0, 1000] kg (and not NaN) (got NaN); mass at t = 0"
        );
        assert_eq!(
            refuse(&|v| v.position_m[2] = f64::INFINITY).message,
            "position_m[2] must be a finite number (got inf); where it starts"
        );
        assert_eq!(
            refuse(&|v| v.sea.hs_m = 1e308).message,
            "sea.hs_m must be within [0, 20] m (got 1e308); significant wave height"
        );
        assert_eq!(refuse(&|v| v.sea.hs_m = 1e308).parameter, "sea");
        assert_eq!(
            refuse(&|v| v.cut = Cut::Distance(f64::NEG_INFINITY)).message,
            "cut.Distance must be a finite number (got -inf); when to cut the engine"
        );
        assert_eq!(
            refuse(&|v| v.stop_s = 0.5).message,
            "stop_s must be within [1, inf] (got 0.5)"
        );
    }

    #[test]
    fn ranges_parse_and_print_as_rules() {
        assert_eq!(Range::parse("(0, inf)").unwrap().rule("s"), "> 0 s");
        assert_eq!(Range::parse("[0,inf)").unwrap().rule("1"), "≥ 0");
        assert_eq!(Range::parse("(-inf, 5]").unwrap().rule("m"), "≤ 5 m");
        assert_eq!(Range::parse("[-80, 80]").unwrap().rule("deg"), "within [-80, 80] deg");
        assert!(Range::parse("0, 1").is_err());
        assert!(Range::parse("[2, 1]").is_err());
    }
}

//! Physical units: parsed into powers of the SI base units with a factor and an offset.
//!
//! A unit is what the FMI standard's `UnitDefinitions` hold: the exponents of the
//! seven SI base units (kg, m, s, A, K, mol, cd) and of `rad` (which FMI counts as a
//! base unit of its own), a `factor` and an `offset`, such that a value `x` in the
//! unit is `factor · x + offset` in SI. So `m/s`, `m.s-1` and `m s^-1` are one unit,
//! and `kn` is the same dimension as `m/s` with the factor 1852/3600.
//!
//! # Syntax
//! A product of symbols, each with an optional integer exponent, separated by `.`,
//! `*`, `·` or a blank; `/` divides by the term that follows (`kg/m/s2` is kg·m⁻¹·s⁻²);
//! parentheses group (`kg/(m.s2)`). An exponent is written `s2`, `s^2`, `s-1`,
//! `s^-1`, `s²` or `s⁻¹`. `1` (or nothing) is the dimensionless unit. A unit with an
//! offset (`degC`, `degF`) stands alone. Known symbols: [`KNOWN`]; a plural or a
//! spelled-out name (`meters`, `knots`) is refused with the symbol to write.
//!
//! # Connections
//! Two ports connect when their units are [`Relation::Same`]: the same dimension,
//! factor and offset, however they are spelled. The same dimension with another
//! factor or offset is a [`Relation::Convertible`], refused with the exact
//! conversion; a different dimension is [`Relation::Incompatible`]. A unit written
//! `$name` is a variable local to one component, bound by what it is connected to.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

/// The base units, in the order of FMI's `BaseUnit` attributes.
pub const BASE: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

/// Powers of the base units ([`BASE`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Dimension(pub [i8; 8]);

const KG: usize = 0;
const M: usize = 1;
const S: usize = 2;
const AMP: usize = 3;
const KELVIN: usize = 4;
const MOL: usize = 5;
const CD: usize = 6;
const RAD: usize = 7;

impl Dimension {
    pub const NONE: Dimension = Dimension([0; 8]);

    const fn of(pairs: &[(usize, i8)]) -> Dimension {
        let mut d = [0i8; 8];
        let mut i = 0;
        while i < pairs.len() {
            d[pairs[i].0] = pairs[i].1;
            i += 1;
        }
        Dimension(d)
    }

    fn pow(self, e: i32) -> Option<Dimension> {
        let mut d = [0i8; 8];
        for (o, x) in d.iter_mut().zip(self.0) {
            *o = i8::try_from(i32::from(x).checked_mul(e)?).ok()?;
        }
        Some(Dimension(d))
    }

    fn mul(self, other: Dimension) -> Option<Dimension> {
        let mut d = [0i8; 8];
        for (i, o) in d.iter_mut().enumerate() {
            *o = self.0[i].checked_add(other.0[i])?;
        }
        Some(Dimension(d))
    }

    /// The dimension in base units, e.g. `m·s⁻¹`; `1` for none.
    pub fn base_units(self) -> String {
        let parts: Vec<String> = BASE
            .iter()
            .zip(self.0)
            .filter(|(_, e)| *e != 0)
            .map(|(b, e)| {
                if e == 1 {
                    b.to_string()
                } else {
                    format!("{b}{}", superscript(e))
                }
            })
            .collect();
        if parts.is_empty() { "1".into() } else { parts.join("·") }
    }

    /// A name for common dimensions (`a speed`), else the base units.
    pub fn describe(self) -> String {
        let named = [
            (Dimension::NONE, "dimensionless"),
            (Dimension::of(&[(M, 1)]), "a length"),
            (Dimension::of(&[(S, 1)]), "a time"),
            (Dimension::of(&[(KG, 1)]), "a mass"),
            (Dimension::of(&[(RAD, 1)]), "an angle"),
            (Dimension::of(&[(M, 1), (S, -1)]), "a speed"),
            (Dimension::of(&[(M, 1), (S, -2)]), "an acceleration"),
            (Dimension::of(&[(RAD, 1), (S, -1)]), "an angular rate"),
            (Dimension::of(&[(S, -1)]), "a frequency"),
            (Dimension::of(&[(KG, 1), (M, 1), (S, -2)]), "a force"),
            (Dimension::of(&[(KG, 1), (M, -1), (S, -2)]), "a pressure"),
            (Dimension::of(&[(KG, 1), (S, -1)]), "a mass flow"),
            (Dimension::of(&[(KELVIN, 1)]), "a temperature"),
            (Dimension::of(&[(M, 2)]), "an area"),
        ];
        match named.iter().find(|(d, _)| *d == self) {
            Some((_, n)) => format!("{n} ({})", self.base_units()),
            None => self.base_units(),
        }
    }
}

fn superscript(e: i8) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if e < 0 {
        s.push('⁻');
    }
    for c in e.unsigned_abs().to_string().chars() {
        s.push(DIGITS[c as usize - '0' as usize]);
    }
    s
}

/// A parsed unit: `factor · x + offset` in SI units of `dim`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitDef {
    pub dim: Dimension,
    pub factor: f64,
    pub offset: f64,
}

/// One known symbol.
pub struct Known {
    pub symbol: &'static str,
    pub name: &'static str,
    pub dim: Dimension,
    pub factor: f64,
    pub offset: f64,
}

const fn k(symbol: &'static str, name: &'static str, dim: Dimension, factor: f64) -> Known {
    Known {
        symbol,
        name,
        dim,
        factor,
        offset: 0.0,
    }
}

const D_M: Dimension = Dimension::of(&[(M, 1)]);
const D_S: Dimension = Dimension::of(&[(S, 1)]);
const D_KG: Dimension = Dimension::of(&[(KG, 1)]);
const D_RAD: Dimension = Dimension::of(&[(RAD, 1)]);
const D_HZ: Dimension = Dimension::of(&[(S, -1)]);
const D_N: Dimension = Dimension::of(&[(KG, 1), (M, 1), (S, -2)]);
const D_PA: Dimension = Dimension::of(&[(KG, 1), (M, -1), (S, -2)]);
const D_J: Dimension = Dimension::of(&[(KG, 1), (M, 2), (S, -2)]);
const D_W: Dimension = Dimension::of(&[(KG, 1), (M, 2), (S, -3)]);
const D_V: Dimension = Dimension::of(&[(KG, 1), (M, 2), (S, -3), (AMP, -1)]);
const D_OHM: Dimension = Dimension::of(&[(KG, 1), (M, 2), (S, -3), (AMP, -2)]);
const D_K: Dimension = Dimension::of(&[(KELVIN, 1)]);
const D_MPS: Dimension = Dimension::of(&[(M, 1), (S, -1)]);
const D_RADPS: Dimension = Dimension::of(&[(RAD, 1), (S, -1)]);

const PI: f64 = std::f64::consts::PI;

/// The symbols a unit may be built of.
pub const KNOWN: &[Known] = &[
    k("kg", "kilogram", D_KG, 1.0),
    k("g", "gram", D_KG, 1e-3),
    k("lb", "pound (avoirdupois)", D_KG, 0.453_592_37),
    k("m", "metre", D_M, 1.0),
    k("km", "kilometre", D_M, 1e3),
    k("cm", "centimetre", D_M, 1e-2),
    k("mm", "millimetre", D_M, 1e-3),
    k("ft", "foot", D_M, 0.3048),
    k("nmi", "nautical mile", D_M, 1852.0),
    k("s", "second", D_S, 1.0),
    k("ms", "millisecond", D_S, 1e-3),
    k("us", "microsecond", D_S, 1e-6),
    k("µs", "microsecond", D_S, 1e-6),
    k("ns", "nanosecond", D_S, 1e-9),
    k("min", "minute", D_S, 60.0),
    k("h", "hour", D_S, 3600.0),
    k("A", "ampere", Dimension::of(&[(AMP, 1)]), 1.0),
    k("K", "kelvin", D_K, 1.0),
    k("mol", "mole", Dimension::of(&[(MOL, 1)]), 1.0),
    k("cd", "candela", Dimension::of(&[(CD, 1)]), 1.0),
    k("rad", "radian", D_RAD, 1.0),
    k("deg", "degree (of angle)", D_RAD, PI / 180.0),
    k("rev", "revolution", D_RAD, 2.0 * PI),
    k("sr", "steradian", Dimension::of(&[(RAD, 2)]), 1.0),
    k("Hz", "hertz", D_HZ, 1.0),
    k("kHz", "kilohertz", D_HZ, 1e3),
    k("MHz", "megahertz", D_HZ, 1e6),
    k("rpm", "revolution per minute", D_RADPS, 2.0 * PI / 60.0),
    k("N", "newton", D_N, 1.0),
    k("kN", "kilonewton", D_N, 1e3),
    k("Pa", "pascal", D_PA, 1.0),
    k("hPa", "hectopascal", D_PA, 1e2),
    k("kPa", "kilopascal", D_PA, 1e3),
    k("bar", "bar", D_PA, 1e5),
    k("mbar", "millibar", D_PA, 1e2),
    k("J", "joule", D_J, 1.0),
    k("W", "watt", D_W, 1.0),
    k("kW", "kilowatt", D_W, 1e3),
    k("V", "volt", D_V, 1.0),
    k("Ohm", "ohm", D_OHM, 1.0),
    k("kn", "knot (nautical mile per hour)", D_MPS, 1852.0 / 3600.0),
    k("%", "percent", Dimension::NONE, 1e-2),
    k("ppm", "part per million", Dimension::NONE, 1e-6),
    Known {
        symbol: "degC",
        name: "degree Celsius",
        dim: D_K,
        factor: 1.0,
        offset: 273.15,
    },
    Known {
        symbol: "degF",
        name: "degree Fahrenheit",
        dim: D_K,
        factor: 5.0 / 9.0,
        offset: 459.67 * 5.0 / 9.0,
    },
];

/// Words people write for a unit, and the symbol to write instead.
const SPELLED: &[(&str, &str)] = &[
    ("meter", "m"),
    ("meters", "m"),
    ("metre", "m"),
    ("metres", "m"),
    ("second", "s"),
    ("seconds", "s"),
    ("sec", "s"),
    ("secs", "s"),
    ("kilogram", "kg"),
    ("kilograms", "kg"),
    ("kgs", "kg"),
    ("gram", "g"),
    ("grams", "g"),
    ("feet", "ft"),
    ("foot", "ft"),
    ("knot", "kn"),
    ("knots", "kn"),
    ("kt", "kn"),
    ("kts", "kn"),
    ("degree", "deg"),
    ("degrees", "deg"),
    ("°", "deg"),
    ("radian", "rad"),
    ("radians", "rad"),
    ("hertz", "Hz"),
    ("hz", "Hz"),
    ("newton", "N"),
    ("newtons", "N"),
    ("percent", "%"),
    ("hour", "h"),
    ("hours", "h"),
    ("hr", "h"),
    ("minute", "min"),
    ("minutes", "min"),
    ("kph", "km/h"),
    ("kmh", "km/h"),
    ("mps", "m/s"),
    ("°C", "degC"),
    ("°F", "degF"),
    ("celsius", "degC"),
];

/// Why a unit's text could not be parsed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum UnitError {
    #[error("unknown unit symbol `{symbol}` in `{text}`{hint}")]
    Unknown { text: String, symbol: String, hint: String },
    #[error("unit `{text}`: {message}")]
    Malformed { text: String, message: String },
}

struct Parser<'a> {
    text: &'a str,
    chars: Vec<char>,
    i: usize,
}

const SEPARATORS: [char; 4] = ['.', '*', '·', ' '];

impl Parser<'_> {
    fn malformed<T>(&self, message: impl Into<String>) -> Result<T, UnitError> {
        Err(UnitError::Malformed {
            text: self.text.to_string(),
            message: message.into(),
        })
    }

    fn peek(&self) -> Option<char> {
        self.chars.get(self.i).copied()
    }

    fn skip_blanks(&mut self) {
        while self.peek() == Some(' ') {
            self.i += 1;
        }
    }

    /// product := factor (('/' | sep) factor)*
    fn product(&mut self) -> Result<UnitDef, UnitError> {
        let mut acc = self.factor()?;
        loop {
            self.skip_blanks();
            let divide = match self.peek() {
                None | Some(')') => return Ok(acc),
                Some('/') => {
                    self.i += 1;
                    true
                }
                Some(c) if SEPARATORS.contains(&c) => {
                    self.i += 1;
                    false
                }
                // Blanks were skipped: a symbol right after one is a product.
                Some(_) if self.chars.get(self.i.wrapping_sub(1)) == Some(&' ') => false,
                Some(c) => return self.malformed(format!("unexpected `{c}`")),
            };
            self.skip_blanks();
            let f = self.factor()?;
            let f = if divide { self.power(f, -1)? } else { f };
            acc = self.combine(acc, f)?;
        }
    }

    fn combine(&self, a: UnitDef, b: UnitDef) -> Result<UnitDef, UnitError> {
        if a.offset != 0.0 || b.offset != 0.0 {
            return self.malformed("a unit with an offset (degC, degF) cannot be part of a product");
        }
        match a.dim.mul(b.dim) {
            Some(dim) => Ok(UnitDef {
                dim,
                factor: a.factor * b.factor,
                offset: 0.0,
            }),
            None => self.malformed("exponent out of range"),
        }
    }

    fn power(&self, u: UnitDef, e: i32) -> Result<UnitDef, UnitError> {
        if e == 1 {
            return Ok(u);
        }
        if u.offset != 0.0 {
            return self.malformed("a unit with an offset (degC, degF) cannot take an exponent");
        }
        match u.dim.pow(e) {
            Some(dim) => Ok(UnitDef {
                dim,
                factor: u.factor.powi(e),
                offset: 0.0,
            }),
            None => self.malformed("exponent out of range"),
        }
    }

    /// factor := ( '(' product ')' | symbol | '1' ) exponent?
    fn factor(&mut self) -> Result<UnitDef, UnitError> {
        self.skip_blanks();
        let base = match self.peek() {
            Some('(') => {
                self.i += 1;
                let inner = self.product()?;
                if self.peek() != Some(')') {
                    return self.malformed("`(` is not closed");
                }
                self.i += 1;
                inner
            }
            Some('1') => {
                self.i += 1;
                UnitDef {
                    dim: Dimension::NONE,
                    factor: 1.0,
                    offset: 0.0,
                }
            }
            Some(c) if c.is_alphabetic() || c == '%' || c == 'µ' || c == '°' => {
                let start = self.i;
                while let Some(c) = self.peek() {
                    if c.is_alphabetic() || c == '%' || c == 'µ' || c == '°' {
                        self.i += 1;
                    } else {
                        break;
                    }
                }
                let symbol: String = self.chars[start..self.i].iter().collect();
                lookup(&symbol).ok_or_else(|| UnitError::Unknown {
                    text: self.text.to_string(),
                    hint: hint_for(&symbol),
                    symbol,
                })?
            }
            Some(c) => return self.malformed(format!("unexpected `{c}`")),
            None => return self.malformed("a unit symbol is missing"),
        };
        let e = self.exponent()?;
        self.power(base, e)
    }

    fn exponent(&mut self) -> Result<i32, UnitError> {
        const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
        let mut caret = false;
        if self.peek() == Some('^') {
            self.i += 1;
            caret = true;
        }
        let mut negative = false;
        if matches!(self.peek(), Some('-' | '⁻')) {
            self.i += 1;
            negative = true;
        } else if self.peek() == Some('+') {
            self.i += 1;
        }
        let mut digits = String::new();
        while let Some(c) = self.peek() {
            if c.is_ascii_digit() {
                digits.push(c);
            } else if let Some(d) = SUP.iter().position(|s| *s == c) {
                digits.push(char::from(b'0' + d as u8));
            } else {
                break;
            }
            self.i += 1;
        }
        if digits.is_empty() {
            if caret || negative {
                return self.malformed("an exponent needs digits, e.g. `s^-2`");
            }
            return Ok(1);
        }
        let e: i32 = digits.parse().map_err(|_| UnitError::Malformed {
            text: self.text.to_string(),
            message: "exponent out of range".into(),
        })?;
        if e > 20 {
            return self.malformed("exponent out of range");
        }
        Ok(if negative { -e } else { e })
    }
}

fn lookup(symbol: &str) -> Option<UnitDef> {
    KNOWN.iter().find(|k| k.symbol == symbol).map(|k| UnitDef {
        dim: k.dim,
        factor: k.factor,
        offset: k.offset,
    })
}

fn hint_for(symbol: &str) -> String {
    if let Some((_, s)) = SPELLED.iter().find(|(w, _)| w.eq_ignore_ascii_case(symbol)) {
        return format!("; write `{s}`");
    }
    // Symbols are short: only one edit away counts as a likely typo (case matters: `K` is not `k`).
    let mut scored: Vec<(usize, usize, &str)> = KNOWN
        .iter()
        .map(|k| {
            let d = strsim::damerau_levenshtein(symbol, k.symbol);
            (d, symbol.len().abs_diff(k.symbol.len()), k.symbol)
        })
        .filter(|(d, _, _)| *d <= 1.max(symbol.chars().count() / 3))
        .collect();
    scored.sort();
    let close: Vec<String> = scored.into_iter().take(3).map(|(_, _, s)| s.to_string()).collect();
    if close.is_empty() {
        "; see `shipland units` for the symbols known".into()
    } else {
        crate::registry::did_you_mean(&close)
    }
}

/// Whether two factors (or offsets) are the same up to the rounding of the products
/// that made them: the same unit spelled in another order (`km/h`, `h-1.km`) may
/// differ in its last bits.
fn close(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

/// Parses the text of a unit (not a `$variable`).
pub fn parse(text: &str) -> Result<UnitDef, UnitError> {
    let t = text.trim();
    if t.is_empty() || t == "1" {
        return Ok(UnitDef {
            dim: Dimension::NONE,
            factor: 1.0,
            offset: 0.0,
        });
    }
    let mut p = Parser {
        text: t,
        chars: t.chars().collect(),
        i: 0,
    };
    let u = p.product()?;
    if p.i != p.chars.len() {
        return p.malformed(format!("unexpected `{}`", p.chars[p.i]));
    }
    Ok(u)
}

#[derive(Clone, Debug)]
enum Repr {
    /// `$name`: bound by a connection.
    Var,
    Known(UnitDef),
    /// Text that did not parse (only from records written elsewhere: ports refuse it).
    Unparsed,
}

/// The unit of a port or a parameter: its text as written and what it means.
///
/// Equality is by meaning: `Unit::parse("m/s") == Unit::parse("m.s-1")`.
#[derive(Clone, Debug)]
pub struct Unit {
    text: String,
    repr: Repr,
}

/// How two units relate, for a connection from `from` to `to`.
#[derive(Clone, Debug, PartialEq)]
pub enum Relation {
    Same,
    /// The same dimension: `to = factor · from + offset`.
    Convertible {
        factor: f64,
        offset: f64,
    },
    Incompatible,
}

impl Unit {
    /// A unit from its text; a `$name` is a variable. Refuses unknown symbols.
    pub fn parse(text: &str) -> Result<Unit, UnitError> {
        let t = normalise(text);
        if t.starts_with('$') {
            return Ok(Unit {
                text: t,
                repr: Repr::Var,
            });
        }
        let def = parse(&t)?;
        Ok(Unit {
            text: t,
            repr: Repr::Known(def),
        })
    }

    /// A unit from its text, keeping text that does not parse as it is (for records
    /// and tables written elsewhere). Ports and parameters use [`Unit::parse`].
    pub fn new(text: &str) -> Unit {
        Unit::parse(text).unwrap_or_else(|_| Unit {
            text: normalise(text),
            repr: Repr::Unparsed,
        })
    }

    pub fn dimensionless() -> Unit {
        Unit::new("1")
    }

    pub fn as_str(&self) -> &str {
        &self.text
    }

    /// The variable name if this unit is a `$variable`.
    pub fn variable(&self) -> Option<&str> {
        match self.repr {
            Repr::Var => self.text.strip_prefix('$'),
            _ => None,
        }
    }

    /// What the unit means, unless it is a variable or did not parse.
    pub fn def(&self) -> Option<&UnitDef> {
        match &self.repr {
            Repr::Known(d) => Some(d),
            _ => None,
        }
    }

    /// How a value in `self` relates to one in `to`.
    pub fn relation_to(&self, to: &Unit) -> Relation {
        match (self.def(), to.def()) {
            (Some(a), Some(b)) if a.dim == b.dim => {
                if close(a.factor, b.factor) && close(a.offset, b.offset) {
                    Relation::Same
                } else {
                    // SI = fa·x + oa = fb·y + ob  ⇒  y = (fa/fb)·x + (oa − ob)/fb.
                    Relation::Convertible {
                        factor: a.factor / b.factor,
                        offset: (a.offset - b.offset) / b.factor,
                    }
                }
            }
            (Some(_), Some(_)) => Relation::Incompatible,
            _ if self.text == to.text => Relation::Same,
            _ => Relation::Incompatible,
        }
    }

    /// Why a connection from a port in `self` to one in `to` is refused, and how to
    /// fix it; `None` when the units are the same.
    pub fn mismatch(&self, to: &Unit) -> Option<String> {
        match self.relation_to(to) {
            Relation::Same => None,
            Relation::Convertible { factor, offset } => {
                let how = if offset == 0.0 {
                    format!("1 {} = {} {}", self.text, fmt_number(factor), to.text)
                } else {
                    format!(
                        "x {} = ({} · x + {}) {}",
                        self.text,
                        fmt_number(factor),
                        fmt_number(offset),
                        to.text
                    )
                };
                let dim = self.def().map(|d| d.dim.describe()).unwrap_or_default();
                Some(format!(
                    "both are {dim}, but {how}; convert with a `unit_convert` block (`kind: \"unit_convert\", params: (from: \"{}\", to: \"{}\")`)",
                    self.text, to.text
                ))
            }
            Relation::Incompatible => Some(match (self.def(), to.def()) {
                (Some(a), Some(b)) => format!(
                    "{} is {} and {} is {}: they cannot be connected; fix the unit of one side",
                    self.text,
                    a.dim.describe(),
                    to.text,
                    b.dim.describe()
                ),
                _ => "fix the unit of one side".to_string(),
            }),
        }
    }
}

/// Shortest text that parses back to `x`.
fn fmt_number(x: f64) -> String {
    format!("{x}")
}

fn normalise(text: &str) -> String {
    let t = text.trim();
    if t.is_empty() {
        "1".into()
    } else {
        t.split_whitespace().collect::<Vec<_>>().join(" ")
    }
}

impl PartialEq for Unit {
    fn eq(&self, other: &Unit) -> bool {
        match (&self.repr, &other.repr) {
            (Repr::Known(a), Repr::Known(b)) => {
                a.dim == b.dim && close(a.factor, b.factor) && close(a.offset, b.offset)
            }
            (Repr::Known(_), _) | (_, Repr::Known(_)) => false,
            _ => self.text == other.text,
        }
    }
}

impl Eq for Unit {}

impl std::hash::Hash for Unit {
    fn hash<H: std::hash::Hasher>(&self, h: &mut H) {
        match &self.repr {
            // Factors are equal up to rounding (see `close`), so only the dimension is hashed.
            Repr::Known(d) => d.dim.hash(h),
            _ => self.text.hash(h),
        }
    }
}

impl From<&str> for Unit {
    fn from(s: &str) -> Unit {
        Unit::new(s)
    }
}

impl fmt::Display for Unit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

impl Serialize for Unit {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.text)
    }
}

impl<'de> Deserialize<'de> for Unit {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Unit, D::Error> {
        let text = String::deserialize(d)?;
        Ok(Unit::new(&text))
    }
}

/// The table of known symbols, for `shipland units` and the docs.
pub fn table() -> String {
    let mut s = String::new();
    for k in KNOWN {
        let def = format!(
            "{}{}",
            if k.factor == 1.0 {
                String::new()
            } else {
                format!("{} ", fmt_number(k.factor))
            },
            k.dim.base_units()
        );
        let off = if k.offset != 0.0 {
            format!(" + {}", fmt_number(k.offset))
        } else {
            String::new()
        };
        s.push_str(&format!("{:<6} {:<32} = {def}{off}\n", k.symbol, k.name));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn u(t: &str) -> Unit {
        Unit::parse(t).unwrap_or_else(|e| panic!("{t}: {e}"))
    }

    #[test]
    fn one_unit_many_spellings() {
        for t in ["m/s", "m.s-1", "m s^-1", "m*s^-1", "m·s⁻¹", "s-1.m", "m/(s)", " m / s "] {
            assert_eq!(u(t), u("m/s"), "{t}");
        }
        assert_eq!(u("kg.m/s2"), u("N"));
        assert_eq!(u("kg/(m.s2)"), u("Pa"));
        assert_eq!(u("kg/m/s2"), u("Pa"));
        assert_eq!(u("km/h"), u("h-1.km"));
        assert_eq!(u("1/s"), u("Hz"));
        assert_eq!(u(""), u("1"));
        assert_ne!(u("rad"), u("1"), "FMI counts rad as a base unit");
        assert_eq!(u("m s").def().unwrap().dim, Dimension::of(&[(M, 1), (S, 1)]));
    }

    #[test]
    fn factors_and_offsets_convert_exactly() {
        let conv = |a: &str, b: &str| match u(a).relation_to(&u(b)) {
            Relation::Convertible { factor, offset } => (factor, offset),
            other => panic!("{a} → {b}: {other:?}"),
        };
        assert_eq!(conv("ft", "m"), (0.3048, 0.0));
        assert_eq!(conv("kn", "m/s").0, 1852.0 / 3600.0);
        assert_eq!(conv("deg", "rad").0, PI / 180.0);
        assert_eq!(conv("km/h", "m/s").0, 1000.0 / 3600.0);
        assert_eq!(conv("%", "1").0, 0.01);
        let (f, o) = conv("degC", "K");
        assert_eq!((f, o), (1.0, 273.15));
        assert_eq!(
            u("rev/s").relation_to(&u("rad/s")),
            Relation::Convertible {
                factor: 2.0 * PI,
                offset: 0.0
            }
        );
        assert_eq!(u("m").relation_to(&u("s")), Relation::Incompatible);
    }

    #[test]
    fn messages_name_the_conversion_or_the_dimensions() {
        assert_eq!(
            u("ft").mismatch(&u("m")).unwrap(),
            "both are a length (m), but 1 ft = 0.3048 m; convert with a `unit_convert` block (`kind: \"unit_convert\", params: (from: \"ft\", to: \"m\")`)"
        );
        assert_eq!(
            u("m").mismatch(&u("m/s")).unwrap(),
            "m is a length (m) and m/s is a speed (m·s⁻¹): they cannot be connected; fix the unit of one side"
        );
        assert_eq!(u("m.s-1").mismatch(&u("m/s")), None);
    }

    #[test]
    fn unknown_symbols_are_refused_with_the_symbol_to_write() {
        assert_eq!(
            Unit::parse("meters").unwrap_err().to_string(),
            "unknown unit symbol `meters` in `meters`; write `m`"
        );
        assert_eq!(
            Unit::parse("m/sec").unwrap_err().to_string(),
            "unknown unit symbol `sec` in `m/sec`; write `s`"
        );
        assert_eq!(
            Unit::parse("kgg").unwrap_err().to_string(),
            "unknown unit symbol `kgg` in `kgg`; did you mean `kg`?"
        );
        assert_eq!(
            Unit::parse("m^").unwrap_err().to_string(),
            "unit `m^`: an exponent needs digits, e.g. `s^-2`"
        );
        assert_eq!(
            Unit::parse("degC/s").unwrap_err().to_string(),
            "unit `degC/s`: a unit with an offset (degC, degF) cannot be part of a product"
        );
        assert!(Unit::parse("(m").is_err());
        assert!(Unit::parse("m//s").is_err());
    }

    #[test]
    fn variables_and_unparsed_text() {
        assert_eq!(u("$u").variable(), Some("u"));
        let odd = Unit::new("furlong/fortnight");
        assert_eq!(odd.as_str(), "furlong/fortnight");
        assert!(odd.def().is_none());
        assert_eq!(odd, Unit::new("furlong/fortnight"));
        assert_ne!(odd, u("m/s"));
    }

    #[test]
    fn every_known_symbol_parses_to_itself() {
        for k in KNOWN {
            let d = parse(k.symbol).unwrap();
            assert_eq!((d.dim, d.factor, d.offset), (k.dim, k.factor, k.offset));
        }
        assert!(table().contains("kn     knot (nautical mile per hour)"));
    }

    proptest! {
        /// Any text: a unit or an error, never a panic.
        #[test]
        fn any_text_parses_or_is_refused(t in "\\PC{0,12}") {
            let _ = Unit::parse(&t);
        }

        /// A product of powers, written in either order, is one unit.
        #[test]
        fn products_commute(a in 0usize..12, b in 0usize..12, ea in -3i32..4, eb in -3i32..4) {
            let syms = ["kg", "m", "s", "A", "K", "rad", "ft", "min", "N", "Pa", "kn", "deg"];
            let term = |s: &str, e: i32| if e == 1 { s.to_string() } else { format!("{s}^{e}") };
            prop_assume!(ea != 0 && eb != 0);
            let x = format!("{}.{}", term(syms[a], ea), term(syms[b], eb));
            let y = format!("{} {}", term(syms[b], eb), term(syms[a], ea));
            prop_assert_eq!(u(&x), u(&y));
        }
    }
}

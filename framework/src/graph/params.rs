//! Parameter text: split a RON struct into its fields, merge overrides, and map a
//! deserialisation error back to the file (or command-line argument) it came from.
//!
//! Parameters stay RON text until the kind deserialises them into its own typed
//! struct, so enums such as `cut: TimeToGo(1.5)` keep their tags. A component's
//! parameters are assembled, later entries winning, from: its kind's defaults, its
//! parameter file
//! (`params_file`), its `params` in the graph, the overrides of each enclosing
//! subgraph (innermost first), its `per_copy` entry, and `--set` on the command line.
//! A key `a.b` sets field `b` inside struct field `a`.
//!
//! The merged text remembers where every value came from ([`Segment`]), so an error
//! in `mass_kg: "heavy"` points at `"heavy"` in the file that said it.

use std::fmt;

/// Where a piece of parameter text came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Origin {
    /// Byte `offset` in source file number `file` (see [`crate::graph::flatten::Sources`]).
    File { file: usize, offset: usize },
    /// Byte `offset` in a command-line argument such as `--set uav1.mass_kg=11`.
    Arg { arg: String, offset: usize },
    /// Byte `offset` in the defaults of kind `kind` ([`crate::registry::Kind::defaults`]).
    Defaults { kind: String, offset: usize },
    /// Text made by the framework itself.
    Generated,
}

impl Origin {
    /// The same origin moved `delta` bytes on.
    pub fn shifted(&self, delta: usize) -> Origin {
        match self {
            Origin::File { file, offset } => Origin::File {
                file: *file,
                offset: offset + delta,
            },
            Origin::Arg { arg, offset } => Origin::Arg {
                arg: arg.clone(),
                offset: offset + delta,
            },
            Origin::Defaults { kind, offset } => Origin::Defaults {
                kind: kind.clone(),
                offset: offset + delta,
            },
            Origin::Generated => Origin::Generated,
        }
    }
}

/// One `key: value` of a RON struct or map, as slices of the text it was split from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Entry<'a> {
    pub key: &'a str,
    pub key_start: usize,
    pub value: &'a str,
    pub value_start: usize,
}

/// A RON struct or map split into entries.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Split<'a> {
    /// A leading name such as `Pid` in `Pid(kp: 1.0)`.
    pub name: Option<&'a str>,
    /// `(` for a struct, `{` for a map.
    pub open: char,
    pub entries: Vec<Entry<'a>>,
}

/// Text that is not a RON struct or map: byte offset and what was expected.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SplitError {
    pub offset: usize,
    pub message: String,
}

impl fmt::Display for SplitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

struct Scanner<'a> {
    s: &'a str,
    b: &'a [u8],
    i: usize,
}

impl<'a> Scanner<'a> {
    fn err<T>(&self, message: impl Into<String>) -> Result<T, SplitError> {
        Err(SplitError {
            offset: self.i,
            message: message.into(),
        })
    }

    fn peek(&self) -> Option<u8> {
        self.b.get(self.i).copied()
    }

    fn skip_trivia(&mut self) -> Result<(), SplitError> {
        loop {
            match (self.peek(), self.b.get(self.i + 1).copied()) {
                (Some(c), _) if c.is_ascii_whitespace() => self.i += 1,
                (Some(b'/'), Some(b'/')) => {
                    while let Some(c) = self.peek() {
                        if c == b'\n' {
                            break;
                        }
                        self.i += 1;
                    }
                }
                (Some(b'/'), Some(b'*')) => {
                    let start = self.i;
                    self.i += 2;
                    let mut depth = 1;
                    while depth > 0 {
                        match (self.peek(), self.b.get(self.i + 1).copied()) {
                            (None, _) => {
                                self.i = start;
                                return self.err("unclosed block comment");
                            }
                            (Some(b'*'), Some(b'/')) => {
                                depth -= 1;
                                self.i += 2;
                            }
                            (Some(b'/'), Some(b'*')) => {
                                depth += 1;
                                self.i += 2;
                            }
                            _ => self.i += 1,
                        }
                    }
                }
                _ => return Ok(()),
            }
        }
    }

    fn ident(&mut self) -> Option<&'a str> {
        let start = self.i;
        if self.s[self.i..].starts_with("r#") {
            self.i += 2;
        }
        let first = self.i;
        while let Some(c) = self.peek() {
            if c.is_ascii_alphanumeric() || c == b'_' {
                self.i += 1;
            } else {
                break;
            }
        }
        if self.i == first || self.b[first].is_ascii_digit() {
            self.i = start;
            return None;
        }
        Some(&self.s[first..self.i])
    }

    /// A quoted string starting at the current `"`; returns its contents.
    fn string(&mut self) -> Result<&'a str, SplitError> {
        let start = self.i;
        self.i += 1;
        while let Some(c) = self.peek() {
            match c {
                b'\\' => self.i += 2,
                b'"' => {
                    self.i += 1;
                    return Ok(&self.s[start + 1..self.i - 1]);
                }
                _ => self.i += 1,
            }
        }
        self.i = start;
        self.err("unclosed string")
    }

    /// One token of a value: a string, raw string, char, bracket or other character.
    fn token(&mut self, depth: &mut i32) -> Result<(), SplitError> {
        let rest = &self.s[self.i..];
        let hashes = rest
            .strip_prefix('r')
            .map(|r| r.len() - r.trim_start_matches('#').len());
        match self.peek() {
            Some(b'"') => {
                self.string()?;
            }
            Some(b'r') if hashes.is_some_and(|h| rest[1 + h..].starts_with('"')) => {
                let h = hashes.unwrap_or(0);
                let close = format!("\"{}", "#".repeat(h));
                let body = self.i + 2 + h;
                match self.s[body..].find(&close) {
                    Some(end) => self.i = body + end + close.len(),
                    None => return self.err("unclosed raw string"),
                }
            }
            Some(b'\'') => {
                let start = self.i;
                self.i += 1;
                if self.peek() == Some(b'\\') {
                    self.i += 1;
                }
                // Skip one character (possibly multi-byte) and the closing quote.
                let ch_len = self.s[self.i..].chars().next().map_or(1, char::len_utf8);
                self.i += ch_len;
                if self.peek() != Some(b'\'') {
                    self.i = start;
                    return self.err("unclosed character literal");
                }
                self.i += 1;
            }
            Some(b'(' | b'[' | b'{') => {
                *depth += 1;
                self.i += 1;
            }
            Some(b')' | b']' | b'}') => {
                *depth -= 1;
                self.i += 1;
            }
            Some(_) => {
                self.i += self.s[self.i..].chars().next().map_or(1, char::len_utf8);
            }
            None => {}
        }
        Ok(())
    }
}

/// Splits `text`, a RON struct `(a: 1, b: X(2))`, named struct `Name(..)` or map
/// `{"a": 1}`, into its entries. Values are left as text.
pub fn split(text: &str) -> Result<Split<'_>, SplitError> {
    split_until(text, None)
}

/// The entry `key` of a RON struct or map `text`, read up to it only: text after
/// it need not be valid (a file whose later part holds a syntax error still gives
/// its earlier entries). None if the text is not a struct or map up to there, or
/// has no such entry.
pub fn find_entry<'a>(text: &'a str, key: &str) -> Option<Entry<'a>> {
    let split = split_until(text, Some(key)).ok()?;
    split.entries.into_iter().find(|e| e.key == key)
}

/// [`split`], stopping after the entry `stop_at` when there is one.
fn split_until<'a>(text: &'a str, stop_at: Option<&str>) -> Result<Split<'a>, SplitError> {
    let mut sc = Scanner {
        s: text,
        b: text.as_bytes(),
        i: 0,
    };
    sc.skip_trivia()?;
    let name = sc.ident();
    sc.skip_trivia()?;
    let (open, close) = match sc.peek() {
        Some(b'(') => ('(', b')'),
        Some(b'{') => ('{', b'}'),
        _ => return sc.err("expected parameters as a struct `(name: value, …)`"),
    };
    sc.i += 1;
    let mut entries = Vec::new();
    loop {
        sc.skip_trivia()?;
        match sc.peek() {
            None => return sc.err(format!("expected `{}` to close the parameters", close as char)),
            Some(c) if c == close => {
                sc.i += 1;
                break;
            }
            _ => {}
        }
        let key_start = sc.i;
        let key = if open == '{' {
            if sc.peek() != Some(b'"') {
                return sc.err("expected a quoted key such as \"airframe.mass_kg\"");
            }
            sc.string()?
        } else {
            match sc.ident() {
                Some(k) => k,
                None => return sc.err("expected a parameter name"),
            }
        };
        sc.skip_trivia()?;
        if sc.peek() != Some(b':') {
            return sc.err(format!("expected `:` after `{key}`"));
        }
        sc.i += 1;
        sc.skip_trivia()?;
        let value_start = sc.i;
        let mut value_end = sc.i;
        let mut depth = 0;
        loop {
            sc.skip_trivia()?;
            match sc.peek() {
                None => return sc.err(format!("expected `{}` to close the parameters", close as char)),
                Some(b',') if depth == 0 => break,
                Some(c) if c == close && depth == 0 => break,
                _ => {
                    sc.token(&mut depth)?;
                    value_end = sc.i;
                }
            }
        }
        if value_end == value_start {
            return sc.err(format!("expected a value for `{key}`"));
        }
        entries.push(Entry {
            key,
            key_start,
            value: &text[value_start..value_end],
            value_start,
        });
        if stop_at == Some(key) {
            return Ok(Split { name, open, entries });
        }
        if sc.peek() == Some(b',') {
            sc.i += 1;
        }
    }
    sc.skip_trivia()?;
    if sc.i != text.len() {
        return sc.err("unexpected text after the parameters");
    }
    Ok(Split { name, open, entries })
}

/// The top-level parameter names of a struct text (empty if it is not one).
pub fn top_level_names(text: &str) -> Vec<String> {
    split(text)
        .map(|s| s.entries.iter().map(|e| e.key.to_string()).collect())
        .unwrap_or_default()
}

/// One override: set `key` (a path of field names) to RON `value`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Override {
    pub key: Vec<String>,
    /// Where the key was written.
    pub key_origin: Origin,
    pub value: String,
    /// Where the value was written.
    pub origin: Origin,
}

/// A run of merged text and where it came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Segment {
    pub start: usize,
    pub len: usize,
    pub origin: Origin,
}

/// Merged parameter text with the origin of each value in it.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ParamText {
    pub text: String,
    pub segments: Vec<Segment>,
}

impl ParamText {
    /// The origin of byte `offset` of the merged text, if it lies in a value.
    pub fn origin_at(&self, offset: usize) -> Option<Origin> {
        let offset = self.value_start_at(offset);
        self.segments
            .iter()
            .find(|s| offset >= s.start && offset <= s.start + s.len)
            .map(|s| s.origin.shifted(offset - s.start))
    }

    /// `ron` reports a bad value at the blank before it: move past blanks to the value.
    pub fn value_start_at(&self, offset: usize) -> usize {
        let rest = self.text.get(offset..).unwrap_or("");
        offset + (rest.len() - rest.trim_start().len())
    }

    /// The top-level parameter whose value holds byte `offset`, and that value's text.
    pub fn entry_at(&self, offset: usize) -> Option<(&str, &str)> {
        let offset = self.value_start_at(offset);
        let s = split(&self.text).ok()?;
        s.entries
            .into_iter()
            .find(|e| offset >= e.value_start && offset <= e.value_start + e.value.len())
            .map(|e| (e.key, e.value))
    }

    /// Byte offset of a 1-based line and column in the merged text.
    pub fn offset_of(&self, line: usize, col: usize) -> usize {
        let mut off = 0;
        for (i, l) in self.text.split_inclusive('\n').enumerate() {
            if i + 1 == line {
                return off + l.char_indices().nth(col.saturating_sub(1)).map_or(l.len(), |(j, _)| j);
            }
            off += l.len();
        }
        self.text.len()
    }
}

/// A parameter tree: either a value kept as text or a struct of named children.
#[derive(Clone, Debug)]
enum Node {
    Leaf {
        text: String,
        origin: Origin,
    },
    Struct {
        name: Option<String>,
        open: char,
        entries: Vec<(String, Origin, Node)>,
    },
}

impl Node {
    fn parse_struct(text: &str, origin: &Origin) -> Result<Node, (Origin, String)> {
        let s = split(text).map_err(|e| (origin.shifted(e.offset), e.message))?;
        let entries = s
            .entries
            .iter()
            .map(|e| {
                (
                    e.key.to_string(),
                    origin.shifted(e.key_start),
                    Node::Leaf {
                        text: e.value.to_string(),
                        origin: origin.shifted(e.value_start),
                    },
                )
            })
            .collect();
        Ok(Node::Struct {
            name: s.name.map(str::to_string),
            open: s.open,
            entries,
        })
    }

    fn set(
        &mut self,
        key: &[String],
        key_origin: &Origin,
        value: &str,
        origin: &Origin,
        full_key: &str,
    ) -> Result<(), (Origin, String)> {
        if let Node::Leaf { text, origin: o } = self {
            let (text, o) = (text.clone(), o.clone());
            *self = Node::parse_struct(&text, &o).map_err(|_| {
                (
                    origin.clone(),
                    format!("cannot set `{full_key}`: the value it is inside is not a struct"),
                )
            })?;
        }
        let Node::Struct { entries, .. } = self else {
            unreachable!("made a struct just above")
        };
        let (head, rest) = key
            .split_first()
            .ok_or_else(|| (origin.clone(), "empty parameter name".to_string()))?;
        let pos = entries.iter().position(|(k, _, _)| k == head);
        if rest.is_empty() {
            let leaf = Node::Leaf {
                text: value.to_string(),
                origin: origin.clone(),
            };
            match pos {
                Some(p) => {
                    entries[p].1 = key_origin.clone();
                    entries[p].2 = leaf;
                }
                None => entries.push((head.clone(), key_origin.clone(), leaf)),
            }
            return Ok(());
        }
        let p = match pos {
            Some(p) => p,
            None => {
                entries.push((
                    head.clone(),
                    key_origin.clone(),
                    Node::Struct {
                        name: None,
                        open: '(',
                        entries: Vec::new(),
                    },
                ));
                entries.len() - 1
            }
        };
        entries[p].2.set(rest, key_origin, value, origin, full_key)
    }

    fn render(&self, out: &mut ParamText) {
        match self {
            Node::Leaf { text, origin } => {
                out.segments.push(Segment {
                    start: out.text.len(),
                    len: text.len(),
                    origin: origin.clone(),
                });
                out.text.push_str(text);
            }
            Node::Struct { name, open, entries } => {
                if let Some(n) = name {
                    out.text.push_str(n);
                }
                out.text.push(*open);
                for (i, (k, key_origin, v)) in entries.iter().enumerate() {
                    if i > 0 {
                        out.text.push_str(", ");
                    }
                    out.segments.push(Segment {
                        start: out.text.len(),
                        len: k.len(),
                        origin: key_origin.clone(),
                    });
                    if *open == '{' {
                        out.text.push('"');
                        out.text.push_str(k);
                        out.text.push('"');
                    } else {
                        out.text.push_str(k);
                    }
                    out.text.push_str(": ");
                    v.render(out);
                }
                out.text.push(if *open == '{' { '}' } else { ')' });
            }
        }
    }
}

/// Merges `overrides`, in order, into the struct `base` (from `origin`).
/// An error carries the origin of the text at fault.
pub fn merge(base: &str, origin: &Origin, overrides: &[Override]) -> Result<ParamText, (Origin, String)> {
    let mut root = Node::parse_struct(base, origin)?;
    for o in overrides {
        root.set(&o.key, &o.key_origin, &o.value, &o.origin, &o.key.join("."))?;
    }
    let mut out = ParamText::default();
    root.render(&mut out);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_entry_is_found_without_the_text_after_it() {
        let text = "(a: 1, vehicle: Definition(file: \"x.ron\"), b: (2, c: 3)";
        assert!(split(text).is_err(), "b's bracket is not closed");
        let e = find_entry(text, "vehicle").unwrap();
        assert_eq!(e.value, "Definition(file: \"x.ron\")");
        assert_eq!(&text[e.value_start..e.value_start + e.value.len()], e.value);
        assert!(find_entry(text, "b").is_none(), "at the error");
        assert!(find_entry("(a: 1)", "b").is_none());
    }
    use proptest::prelude::*;

    fn keys<'a>(s: &Split<'a>) -> Vec<(&'a str, &'a str)> {
        s.entries.iter().map(|e| (e.key, e.value)).collect()
    }

    #[test]
    fn splits_structs_maps_and_nesting() {
        let t = r##"( a: 1.0, // one
            b: Pid(kp: 1.0, ki: [1, 2]), c: "x, y)", d: 'x', e: r#"q"# /* c */ , )"##;
        let s = split(t).unwrap();
        assert_eq!(
            keys(&s),
            vec![
                ("a", "1.0"),
                ("b", "Pid(kp: 1.0, ki: [1, 2])"),
                ("c", "\"x, y)\""),
                ("d", "'x'"),
                ("e", "r#\"q\"#")
            ]
        );
        let m = split(r#"{"air.mass_kg": 11.0, "x": ()}"#).unwrap();
        assert_eq!(keys(&m), vec![("air.mass_kg", "11.0"), ("x", "()")]);
        assert_eq!(split("Gains(kp: 2)").unwrap().name, Some("Gains"));
        assert_eq!(split("()").unwrap().entries, vec![]);
    }

    #[test]
    fn split_errors_name_what_was_expected() {
        assert_eq!(
            split("(a 1)").unwrap_err(),
            SplitError {
                offset: 3,
                message: "expected `:` after `a`".into()
            }
        );
        assert_eq!(split("(a: )").unwrap_err().message, "expected a value for `a`");
        assert_eq!(
            split("(a: 1").unwrap_err().message,
            "expected `)` to close the parameters"
        );
        assert_eq!(
            split("5").unwrap_err().message,
            "expected parameters as a struct `(name: value, …)`"
        );
    }

    #[test]
    fn overrides_replace_add_and_nest_with_origins() {
        let base = "(mass_kg: 10.0, drag: (cd0: 0.035, k: 0.04), cut: Distance(25.0))";
        let origin = Origin::File { file: 0, offset: 100 };
        let ov = |k: &str, v: &str| Override {
            key: k.split('.').map(str::to_string).collect(),
            key_origin: Origin::Generated,
            value: v.into(),
            origin: Origin::Arg {
                arg: format!("--set x.{k}={v}"),
                offset: 0,
            },
        };
        let m = merge(
            base,
            &origin,
            &[
                ov("mass_kg", "11.0"),
                ov("drag.k", "0.05"),
                ov("cut", "TimeToGo(1.5)"),
                ov("new", "1"),
            ],
        )
        .unwrap();
        assert_eq!(
            m.text,
            "(mass_kg: 11.0, drag: (cd0: 0.035, k: 0.05), cut: TimeToGo(1.5), new: 1)"
        );
        // cd0 still points into the file, at its own byte.
        let cd0 = m.text.find("0.035").unwrap();
        assert_eq!(
            m.origin_at(cd0),
            Some(Origin::File {
                file: 0,
                offset: 100 + base.find("0.035").unwrap()
            })
        );
        let e = merge(base, &origin, &[ov("mass_kg.x", "1")]).unwrap_err();
        assert_eq!(e.1, "cannot set `mass_kg.x`: the value it is inside is not a struct");
    }

    proptest! {
        /// Rendering a split struct and splitting it again gives the same entries.
        #[test]
        fn merge_round_trips(vals in prop::collection::vec((("[a-z][a-z0-9_]{0,6}"), prop_oneof![
            Just("1.5".to_string()), Just("\"s,)\"".to_string()), Just("[1, 2]".to_string()),
            Just("Some((x: 1))".to_string()), Just("Off".to_string())]), 0..6)) {
            let mut seen = std::collections::BTreeSet::new();
            let vals: Vec<_> = vals.into_iter().filter(|(k, _)| seen.insert(k.clone())).collect();
            let text = format!("({})", vals.iter().map(|(k, v)| format!("{k}: {v}")).collect::<Vec<_>>().join(", "));
            let m = merge(&text, &Origin::Generated, &[]).unwrap();
            prop_assert_eq!(&m.text, &text);
            let s = split(&m.text).unwrap();
            let got: Vec<(String, String)> = s.entries.iter().map(|e| (e.key.to_string(), e.value.to_string())).collect();
            prop_assert_eq!(got, vals);
        }
    }
}

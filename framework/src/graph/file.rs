//! The RON schema of a graph file.
//!
//! ```ron
//! Graph(
//!     name: "demo",
//!     base_rate_hz: 1000,            // the base step: every rate is a whole divisor of it
//!     seed: 42,                      // master seed of every random stream
//!     stop: (time_s: 60.0, when: ["net.impact"]),   // a time and/or boolean outputs
//!     components: [
//!         (name: "wave", kind: "sine", rate_hz: 100, params: (amplitude: 2.0)),
//!         (name: "uav", graph: "uav.ron", count: 3,               // a fleet of subgraphs
//!          params: {"airframe.mass_kg": 11.0},                    // overrides inside it
//!          per_copy: [{}, {"airframe.mass_kg": 9.0}, {}]),
//!     ],
//!     connections: ["wave.y -> uav*.wind_u"],
//!     record: [(signals: ["uav*/airframe.*"], rate_hz: 50)],
//!     // In a subgraph file: its exposed ports.
//!     inputs: {"wind_u": ["airframe.wind_u"]},
//!     outputs: {"position": "airframe.position"},
//! )
//! ```
//!
//! Options may be written bare (`rate_hz: 100`, not `Some(100)`): files are read with
//! RON's `implicit_some` extension.

use super::def::{EntryDef, EntryWhat, GraphDef, GraphRef, Located, ParamSrc};
use super::flatten::Sources;
use super::params::Origin;
use super::source::Loc;
use super::source::SourceFile;
use crate::error::Error;
use crate::registry::{closest, did_you_mean};
use ron::value::RawValue;
use serde::Deserialize;
use std::collections::BTreeMap;

fn empty_params() -> &'static RawValue {
    // "()" is valid RON; from_ron only fails on invalid text.
    RawValue::from_ron("()").unwrap_or_else(|_| unreachable!("\"()\" is valid RON"))
}

#[derive(Debug, Deserialize)]
#[serde(rename = "Graph", deny_unknown_fields)]
pub struct GraphFile<'a> {
    #[serde(default)]
    pub name: Option<String>,
    #[serde(default)]
    pub description: Option<String>,
    /// The base rate; required in the top-level graph, ignored in subgraphs.
    #[serde(default)]
    pub base_rate_hz: Option<f64>,
    #[serde(default)]
    pub seed: Option<u64>,
    #[serde(default)]
    pub stop: Option<StopSpec>,
    #[serde(borrow, default)]
    pub components: Vec<EntrySpec<'a>>,
    /// `"from.port -> to.port"`; `*` in the first path segment fans out over names.
    #[serde(default)]
    pub connections: Vec<String>,
    #[serde(default)]
    pub record: Vec<RecordSpec>,
    /// Exposed inputs of a subgraph: name → the inner inputs it feeds.
    #[serde(default)]
    pub inputs: BTreeMap<String, Vec<String>>,
    /// Exposed outputs of a subgraph: name → the inner output it shows.
    #[serde(default)]
    pub outputs: BTreeMap<String, String>,
    /// What a Monte Carlo campaign varies (top-level graph only; see [`crate::campaign`]).
    #[serde(default)]
    pub campaign: Option<crate::campaign::spec::CampaignSpec>,
    /// Plugin libraries whose kinds the graph uses: paths relative to this file, or
    /// bare names searched for (next to the program, and in `SHIPLAND_PLUGIN_PATH`).
    #[serde(default)]
    pub plugins: Vec<String>,
    /// How the experiment splits into two processes (top-level graph only; see
    /// [`super::split`]).
    #[serde(default)]
    pub split: Option<SplitSpec>,
    /// Named files that parameter files refer to as `@name` (paths relative to this
    /// file); a graph including this one may point a name at another file. See
    /// [`ParamsFiles`].
    #[serde(default)]
    pub files: BTreeMap<String, String>,
}

/// `params_file`: one parameter file or several, applied in order (later ones win).
///
/// Each is `PATH[#SECTION][ -> FIELD]`:
/// - `PATH` is relative to the graph's file, or `@name`, a file the graph names in
///   its `files` (which a graph including it may replace: one vehicle file read by
///   every component of a UAV subgraph, swapped by one line of the include);
/// - `#SECTION` takes one field of the file's top-level struct (a file of several
///   components' parameters);
/// - `-> FIELD` applies it to the struct parameter `FIELD` of the component, keeping
///   only the fields that parameter has (the autopilot's model of its aircraft, from
///   the airframe's and the engine's sections).
#[derive(Debug, Deserialize, Clone, PartialEq)]
#[serde(untagged)]
pub enum ParamsFiles {
    One(String),
    Many(Vec<String>),
}

impl ParamsFiles {
    pub fn as_slice(&self) -> &[String] {
        match self {
            ParamsFiles::One(s) => std::slice::from_ref(s),
            ParamsFiles::Many(v) => v,
        }
    }
}

/// The two sides of a split run: the components of the ground station (paths,
/// `*` allowed); every other component is on the vehicles' side.
#[derive(Debug, Deserialize, Clone, Default, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SplitSpec {
    pub ground: Vec<String>,
}

#[derive(Debug, Deserialize, Clone, Default, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StopSpec {
    #[serde(default)]
    pub time_s: Option<f64>,
    /// Boolean outputs; the run ends after the first step at which one is true.
    #[serde(default)]
    pub when: Vec<String>,
}

#[derive(Debug, Deserialize, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RecordSpec {
    /// Output names with wildcards, e.g. `"uav*/gps.*"`.
    pub signals: Vec<String>,
    /// Sampling rate; the base rate when absent.
    #[serde(default)]
    pub rate_hz: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EntrySpec<'a> {
    pub name: String,
    /// A registered kind (exactly one of `kind` and `graph`).
    #[serde(default)]
    pub kind: Option<String>,
    /// A subgraph file, relative to this file.
    #[serde(default)]
    pub graph: Option<String>,
    /// The file a file kind is made of (`kind: "fmu", path: "gain.fmu"`), relative
    /// to this file.
    #[serde(default)]
    pub path: Option<String>,
    #[serde(default)]
    pub rate_hz: Option<f64>,
    /// RON files of parameters under `params` (see [`ParamsFiles`]).
    #[serde(default)]
    pub params_file: Option<ParamsFiles>,
    /// For a subgraph: its named files replaced (`{"vehicle": "vehicles/x.ron"}`,
    /// relative to this file).
    #[serde(default)]
    pub files: BTreeMap<String, String>,
    /// For a kind: its parameters `(a: 1.0)`. For a subgraph: overrides `{"inner.a": 1.0}`.
    #[serde(borrow, default = "empty_params")]
    pub params: &'a RawValue,
    /// Replicate into `name1 … nameN`.
    #[serde(default)]
    pub count: Option<usize>,
    /// Per-copy parameter overrides, one per copy.
    #[serde(borrow, default)]
    pub per_copy: Vec<&'a RawValue>,
}

/// RON options used for every graph and parameter file.
pub fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

/// Byte offset of `slice` within `text`, when it borrows from it.
pub(crate) fn offset_in(text: &str, slice: &str) -> Option<usize> {
    let base = text.as_ptr() as usize;
    let p = slice.as_ptr() as usize;
    (p >= base && p + slice.len() <= base + text.len()).then(|| p - base)
}

/// Parses source file `file_idx` of `sources` into a [`GraphDef`], every name located
/// in the file.
pub fn read_def(sources: &Sources, file_idx: usize) -> Result<GraphDef, Error> {
    let src = &sources.files[file_idx];
    let text = src.text.as_str();
    let file = ron_options().from_str::<GraphFile>(text).map_err(|e| Error::Syntax {
        loc: Loc {
            file: src.display_path(),
            line: e.span.start.line,
            col: e.span.start.col,
        },
        message: ron_message(src, &e),
    })?;
    let param = |raw: &RawValue| {
        let t = raw.get_ron();
        ParamSrc {
            text: t.to_string(),
            origin: Origin::File {
                file: file_idx,
                offset: offset_in(text, t).unwrap_or(0),
            },
        }
    };
    let mut components = Vec::with_capacity(file.components.len());
    for e in &file.components {
        let loc = src.find_quoted(&e.name, 0);
        let what = match (&e.kind, &e.graph) {
            (Some(kind), None) if e.files.is_empty() => EntryWhat::Kind {
                kind: kind.clone(),
                params_file: e
                    .params_file
                    .iter()
                    .flat_map(ParamsFiles::as_slice)
                    .map(|p| Located {
                        value: p.clone(),
                        loc: src.find_quoted(p, 0),
                    })
                    .collect(),
                file: e.path.as_ref().map(|p| Located {
                    value: p.clone(),
                    loc: src.find_quoted(p, 0),
                }),
            },
            (None, Some(graph)) => {
                if e.rate_hz.is_some() || e.params_file.is_some() || e.path.is_some() {
                    return Err(Error::invalid(
                        Some(loc),
                        format!(
                            "subgraph `{}`: `rate_hz`, `params_file` and `path` belong to its components; set them inside {graph}",
                            e.name
                        ),
                    ));
                }
                EntryWhat::Graph(Located {
                    value: GraphRef::File(graph.clone()),
                    loc: src.find_quoted(graph, 0),
                })
            }
            (Some(kind), None) => {
                return Err(Error::invalid(
                    Some(loc),
                    format!(
                        "component `{}` of kind `{kind}`: `files` names the files of a subgraph; a component takes its files in `params_file`",
                        e.name
                    ),
                ));
            }
            _ => {
                return Err(Error::invalid(
                    Some(loc),
                    format!(
                        "component `{}` needs exactly one of `kind` (a registered kind) and `graph` (a subgraph file)",
                        e.name
                    ),
                ));
            }
        };
        components.push(EntryDef {
            name: e.name.clone(),
            loc,
            what,
            rate_hz: e.rate_hz,
            params: param(e.params),
            count: e.count,
            per_copy: e.per_copy.iter().map(|r| param(r)).collect(),
            files: located_files(src, &e.files),
        });
    }
    let mut seen: BTreeMap<&str, usize> = BTreeMap::new();
    let connections = file
        .connections
        .iter()
        .map(|c| {
            let nth = seen.entry(c.as_str()).or_insert(0);
            let loc = src.find_quoted(c, *nth);
            *nth += 1;
            Located { value: c.clone(), loc }
        })
        .collect();
    let record = file
        .record
        .iter()
        .map(|r| Located {
            value: r.clone(),
            loc: src.find_quoted(r.signals.first().map_or("", String::as_str), 0),
        })
        .collect();
    let inputs = file
        .inputs
        .iter()
        .map(|(k, v)| {
            (
                k.clone(),
                v.iter()
                    .map(|t| Located {
                        value: t.clone(),
                        loc: src.find_quoted(t, 0),
                    })
                    .collect(),
            )
        })
        .collect();
    let outputs = file
        .outputs
        .iter()
        .map(|(k, t)| {
            (
                k.clone(),
                Located {
                    value: t.clone(),
                    loc: src.find_quoted(t, 0),
                },
            )
        })
        .collect();
    let stop_locs = file
        .stop
        .iter()
        .flat_map(|s| s.when.iter().map(|w| src.find_quoted(w, 0)))
        .collect();
    Ok(GraphDef {
        name: file.name.clone(),
        description: file.description.clone(),
        base_rate_hz: file.base_rate_hz,
        seed: file.seed,
        stop: file.stop.clone(),
        stop_locs,
        components,
        connections,
        record,
        inputs,
        outputs,
        campaign: file.campaign.clone(),
        split: file.split.clone(),
        plugins: file
            .plugins
            .iter()
            .map(|p| Located {
                value: p.clone(),
                loc: src.find_quoted(p, 0),
            })
            .collect(),
        files: located_files(src, &file.files),
        replaced_files: BTreeMap::new(),
        base_dir: src.path.parent().map(std::path::Path::to_path_buf).unwrap_or_default(),
        place: src.display_path(),
    })
}

fn located_files(src: &SourceFile, files: &BTreeMap<String, String>) -> BTreeMap<String, Located<String>> {
    files
        .iter()
        .map(|(k, v)| {
            (
                k.clone(),
                Located {
                    value: v.clone(),
                    loc: src.find_quoted(v, 0),
                },
            )
        })
        .collect()
}

/// What `ron` reports, said for a user: the nesting limit as a rule (not the library's
/// options), unknown fields with the closest names, and, after any syntax error, the
/// bracket the error is inside (`inside the `[` opened at 2:15`), or at the end of
/// the text the bracket that is not closed.
pub fn ron_message(src: &SourceFile, e: &ron::error::SpannedError) -> String {
    let offset = src.offset_of(e.span.start.line, e.span.start.col);
    let base = match &e.code {
        ron::error::Error::NoSuchStructField { expected, found, .. } => {
            return format!(
                "unknown field `{found}`{}",
                did_you_mean(&closest(found, expected.iter().copied()))
            );
        }
        ron::error::Error::ExceededRecursionLimit => {
            return "values nest deeper than 128 levels here; no graph or parameter file needs that many: look for brackets opened and never closed".into();
        }
        ron::error::Error::Eof => "unexpected end of the file".to_string(),
        code => code.to_string(),
    };
    match open_bracket_before(&src.text, offset) {
        Some((c, at)) => {
            let (l, col) = src.line_col(at);
            if offset >= src.text.trim_end().len() {
                format!("{base}: the `{c}` opened at {l}:{col} is not closed")
            } else {
                format!("{base} (inside the `{c}` opened at {l}:{col})")
            }
        }
        None => base,
    }
}

/// The innermost bracket still open at byte `upto` of RON `text` (strings, characters
/// and comments skipped), with its offset.
fn open_bracket_before(text: &str, upto: usize) -> Option<(char, usize)> {
    let b = text.as_bytes();
    let upto = upto.min(b.len());
    let mut stack: Vec<(char, usize)> = Vec::new();
    let mut i = 0;
    while i < upto {
        match b[i] {
            b'"' => {
                i += 1;
                while i < upto && b[i] != b'"' {
                    if b[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
            }
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < upto && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                i += 2;
                while i + 1 < upto && !(b[i] == b'*' && b[i + 1] == b'/') {
                    i += 1;
                }
                i += 1;
            }
            c @ (b'(' | b'[' | b'{') => stack.push((c as char, i)),
            b')' | b']' | b'}' => {
                stack.pop();
            }
            _ => {}
        }
        i += 1;
    }
    stack.pop()
}

//! A graph as data: what a graph file says, or what Rust code built.
//!
//! [`GraphDef`] is the one form [`super::flatten`] reads. A graph file becomes one
//! through [`super::file::read_def`] (keeping every name's place in the file, for
//! messages); code builds one directly:
//!
//! ```
//! # use shipland_framework::graph::def::GraphDef;
//! let mut g = GraphDef::new("chain");
//! g.add("wave", "sine", "(amplitude: 2.0, unit: \"m\")").rate_hz(100.0);
//! g.add("lag", "first_order_lag", "(tau_s: 0.5)");
//! g.connect("wave.y -> lag.u");
//! g.expose_output("y", "lag.y");
//! ```
//!
//! A subgraph is another `GraphDef` or a file ([`GraphDef::add_graph`],
//! [`GraphDef::add_graph_file`]); exposed inputs ([`GraphDef::expose_input`]) are
//! what a parent connects, or what a driver sets when the graph is the top of a
//! model ([`crate::exec`]).

use super::file::{RecordSpec, StopSpec};
use super::params::Origin;
use super::source::Loc;
use crate::campaign::spec::CampaignSpec;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Text with the place it was written.
#[derive(Clone, Debug, PartialEq)]
pub struct Located<T> {
    pub value: T,
    pub loc: Loc,
}

/// RON parameter text and where it starts.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamSrc {
    pub text: String,
    pub origin: Origin,
}

impl ParamSrc {
    pub fn generated(text: impl Into<String>) -> ParamSrc {
        ParamSrc {
            text: text.into(),
            origin: Origin::Generated,
        }
    }

    fn empty() -> ParamSrc {
        ParamSrc::generated("()")
    }
}

/// A subgraph: a file (relative to the including graph's folder) or a definition.
#[derive(Clone, Debug, PartialEq)]
pub enum GraphRef {
    File(String),
    Def(Box<GraphDef>),
}

/// What an entry instantiates.
#[derive(Clone, Debug, PartialEq)]
pub enum EntryWhat {
    /// A registered kind, with parameter files under its `params`
    /// ([`super::file::ParamsFiles`]), and for a file kind (`fmu`) the file it is
    /// made of.
    Kind {
        kind: String,
        params_file: Vec<Located<String>>,
        file: Option<Located<String>>,
    },
    /// A subgraph; `params` are then overrides inside it (`{"inner.param": value}`).
    Graph(Located<GraphRef>),
}

/// One entry of a graph's `components`.
#[derive(Clone, Debug, PartialEq)]
pub struct EntryDef {
    pub name: String,
    pub loc: Loc,
    pub what: EntryWhat,
    pub rate_hz: Option<f64>,
    /// For a kind: `(a: 1.0)`. For a subgraph: `{"inner.a": 1.0}`.
    pub params: ParamSrc,
    /// Replicate into `name1 … nameN`.
    pub count: Option<usize>,
    /// One override set per copy.
    pub per_copy: Vec<ParamSrc>,
    /// For a subgraph: its named files replaced, relative to this graph's folder.
    pub files: BTreeMap<String, Located<String>>,
}

impl EntryDef {
    pub fn rate_hz(&mut self, hz: f64) -> &mut Self {
        self.rate_hz = Some(hz);
        self
    }

    pub fn count(&mut self, n: usize) -> &mut Self {
        self.count = Some(n);
        self
    }

    pub fn per_copy(&mut self, overrides: Vec<String>) -> &mut Self {
        self.per_copy = overrides.into_iter().map(ParamSrc::generated).collect();
        self
    }

    /// The file a file kind is made of (`fmu`: the FMU), relative to the graph's folder.
    pub fn path(&mut self, path: &str) -> &mut Self {
        if let EntryWhat::Kind { file, .. } = &mut self.what {
            *file = Some(Located {
                value: path.to_string(),
                loc: self.loc.clone(),
            });
        }
        self
    }

    /// A parameter file under the entry's `params` (a kind entry only); called
    /// again, another one after it ([`super::file::ParamsFiles`]).
    pub fn params_file(&mut self, path: &str) -> &mut Self {
        if let EntryWhat::Kind { params_file, .. } = &mut self.what {
            params_file.push(Located {
                value: path.to_string(),
                loc: self.loc.clone(),
            });
        }
        self
    }

    /// For a subgraph: its named file `name` replaced by `path` (relative to this
    /// graph's folder).
    pub fn file(&mut self, name: &str, path: &str) -> &mut Self {
        self.files.insert(
            name.to_string(),
            Located {
                value: path.to_string(),
                loc: self.loc.clone(),
            },
        );
        self
    }
}

/// A graph: components, connections, exposed ports, and (at the top) run settings.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct GraphDef {
    pub name: Option<String>,
    pub description: Option<String>,
    pub base_rate_hz: Option<f64>,
    pub seed: Option<u64>,
    pub stop: Option<StopSpec>,
    /// Where each `stop.when` name is written.
    pub stop_locs: Vec<Loc>,
    pub components: Vec<EntryDef>,
    /// `"from.port -> to.port"`; `*` pairs or fans out copies.
    pub connections: Vec<Located<String>>,
    pub record: Vec<Located<RecordSpec>>,
    /// Exposed inputs: name → the inner inputs it feeds.
    pub inputs: BTreeMap<String, Vec<Located<String>>>,
    /// Exposed outputs: name → the inner output it shows.
    pub outputs: BTreeMap<String, Located<String>>,
    pub campaign: Option<CampaignSpec>,
    /// How the experiment splits into two processes ([`super::split`]).
    pub split: Option<super::file::SplitSpec>,
    /// Plugin libraries whose kinds the graph uses (see [`super::file::GraphFile::plugins`]).
    pub plugins: Vec<Located<String>>,
    /// Named files its parameter files refer to as `@name`, relative to `base_dir`
    /// ([`super::file::ParamsFiles`]).
    pub files: BTreeMap<String, Located<String>>,
    /// Named files an including graph pointed elsewhere: already resolved
    /// against that graph's folder (they win over `files`).
    pub replaced_files: BTreeMap<String, PathBuf>,
    /// The folder relative paths in this graph are resolved against.
    pub base_dir: PathBuf,
    /// Where this graph was written, for messages: a file, or `(built in Rust)`.
    pub place: String,
}

impl GraphDef {
    /// An empty graph built in code.
    pub fn new(name: &str) -> GraphDef {
        GraphDef {
            name: Some(name.to_string()),
            place: format!("graph `{name}` (built in Rust)"),
            ..GraphDef::default()
        }
    }

    fn here(&self, what: &str) -> Loc {
        Loc::whole(format!("{}, {what}", self.place))
    }

    fn entry(&mut self, name: &str, what: EntryWhat, params: ParamSrc) -> &mut EntryDef {
        let loc = self.here(&format!("component `{name}`"));
        self.components.push(EntryDef {
            name: name.to_string(),
            loc,
            what,
            rate_hz: None,
            params,
            count: None,
            per_copy: Vec::new(),
            files: BTreeMap::new(),
        });
        self.components
            .last_mut()
            .unwrap_or_else(|| unreachable!("just pushed"))
    }

    /// Adds a component of a registered kind with RON parameters (`"(tau_s: 0.5)"`,
    /// fields left out take the kind's defaults).
    pub fn add(&mut self, name: &str, kind: &str, params: &str) -> &mut EntryDef {
        self.entry(
            name,
            EntryWhat::Kind {
                kind: kind.to_string(),
                params_file: Vec::new(),
                file: None,
            },
            ParamSrc::generated(params),
        )
    }

    /// Adds a component of Rust kind `K` with typed parameters.
    pub fn add_typed<K: crate::registry::Kind>(
        &mut self,
        name: &str,
        params: &K::Params,
    ) -> Result<&mut EntryDef, crate::Error> {
        let text = ron::ser::to_string(params).map_err(|e| {
            crate::Error::invalid(
                Some(self.here(&format!("component `{name}`"))),
                format!("parameters do not serialise to RON: {e}"),
            )
        })?;
        Ok(self.add(name, K::NAME, &text))
    }

    /// Adds a subgraph built in code; `overrides` as `{"inner.param": value}` (or `{}`).
    pub fn add_graph(&mut self, name: &str, graph: GraphDef, overrides: &str) -> &mut EntryDef {
        let loc = self.here(&format!("subgraph `{name}`"));
        self.entry(
            name,
            EntryWhat::Graph(Located {
                value: GraphRef::Def(Box::new(graph)),
                loc,
            }),
            ParamSrc::generated(overrides),
        )
    }

    /// Adds a subgraph read from a file (relative to [`GraphDef::base_dir`]).
    pub fn add_graph_file(&mut self, name: &str, path: &str, overrides: &str) -> &mut EntryDef {
        let loc = self.here(&format!("subgraph `{name}`"));
        self.entry(
            name,
            EntryWhat::Graph(Located {
                value: GraphRef::File(path.to_string()),
                loc,
            }),
            ParamSrc::generated(overrides),
        )
    }

    /// Connects `"from.port -> to.port"`.
    pub fn connect(&mut self, connection: &str) -> &mut Self {
        let loc = self.here(&format!("connection `{connection}`"));
        self.connections.push(Located {
            value: connection.to_string(),
            loc,
        });
        self
    }

    /// Exposes input `name`, feeding the inner inputs `targets` (`"lag.u"`).
    pub fn expose_input(&mut self, name: &str, targets: &[&str]) -> &mut Self {
        let v = targets
            .iter()
            .map(|t| Located {
                value: t.to_string(),
                loc: self.here(&format!("exposed input `{name}`")),
            })
            .collect();
        self.inputs.insert(name.to_string(), v);
        self
    }

    /// Exposes output `name`, showing the inner output `source` (`"lag.y"`).
    pub fn expose_output(&mut self, name: &str, source: &str) -> &mut Self {
        let loc = self.here(&format!("exposed output `{name}`"));
        self.outputs.insert(
            name.to_string(),
            Located {
                value: source.to_string(),
                loc,
            },
        );
        self
    }

    /// Records the signals matching `patterns` at `rate_hz` (the base rate if `None`).
    pub fn record(&mut self, patterns: &[&str], rate_hz: Option<f64>) -> &mut Self {
        let loc = self.here("record");
        self.record.push(Located {
            value: RecordSpec {
                signals: patterns.iter().map(|p| p.to_string()).collect(),
                rate_hz,
            },
            loc,
        });
        self
    }

    pub fn set_base_rate_hz(&mut self, hz: f64) -> &mut Self {
        self.base_rate_hz = Some(hz);
        self
    }

    pub fn set_seed(&mut self, seed: u64) -> &mut Self {
        self.seed = Some(seed);
        self
    }

    pub fn set_stop(&mut self, stop: StopSpec) -> &mut Self {
        self.stop_locs = stop.when.iter().map(|_| self.here("stop")).collect();
        self.stop = Some(stop);
        self
    }
}

impl Default for ParamSrc {
    fn default() -> Self {
        ParamSrc::empty()
    }
}

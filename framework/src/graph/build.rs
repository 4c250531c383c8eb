//! Building: instantiate the leaves of a flattened graph, check every connection,
//! and order the tick.
//!
//! Order of work: kinds and parameters → rates → ports of each connection → types →
//! units (binding `$` unit variables) → inputs left open → byte-packet rates →
//! feedthrough loops and the output order → stop signals → record groups. The first
//! problem found stops the build with an [`Error`] naming its place.
//!
//! # Order within a tick
//! The output pass runs components in a topological order of their direct-
//! feedthrough connections (producer before consumer), ties broken by component
//! path; a connection into an input that is not feedthrough adds no ordering. A
//! cycle of feedthrough connections is an algebraic loop and is refused, port by port.

use super::def::GraphDef;
use super::file::{RecordSpec, StopSpec};
use super::flatten::{Flat, FlattenOptions, PortRef, SetArg, Sources, flatten, read_graph};
use super::loader::{FileLoader, Loader, MemoryLoader};
use super::source::Loc;
use crate::component::{Builder, Component, Declaration, EXTERNAL, InputMap};
use crate::error::Error;
use crate::registry::{KindError, Registry, closest, did_you_mean};
use crate::time::{Rate, Time, fit_rate, period_ns_of_hz};
use crate::value::{Unit, Value, ValueType};
use petgraph::graph::{DiGraph, NodeIndex};
use std::cmp::Reverse;
use std::collections::{BTreeMap, BTreeSet, BinaryHeap};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What stops a run of the model.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum StopChoice {
    /// The graph's own `stop`, which it must have (a graph run on its own).
    #[default]
    Required,
    /// The graph's own `stop` if it has one (a model driven from outside).
    FromGraph,
    /// No stop: the driver decides when to end.
    None,
    /// This stop instead of the graph's (`when` names full signal names).
    Given(StopSpec),
}

/// How to load a graph: what the caller supplies or replaces.
#[derive(Clone, Default)]
pub struct LoadOptions {
    /// Replaces the graph's master seed.
    pub seed: Option<u64>,
    /// `component.parameter=value` overrides, applied last.
    pub sets: Vec<String>,
    /// Replaces the graph's base rate (required when the graph has none).
    pub base_rate_hz: Option<f64>,
    /// The base step exactly, in nanoseconds (wins over `base_rate_hz`): a replay
    /// takes the recorded run's.
    pub base_step_ns: Option<u64>,
    pub stop: StopChoice,
    /// A path to put the whole graph under, e.g. `uav`: leaves are named, and draw
    /// their random streams, as inside a parent that names the graph `uav`.
    pub prefix: Option<String>,
    /// Record groups instead of the graph's own.
    pub record: Option<Vec<RecordSpec>>,
    /// Every input left unconnected becomes an external input named `path.port`
    /// (the bench [`crate::harness::Harness`]).
    pub expose_open_inputs: bool,
    /// Where files are read from; the file system when `None`.
    pub loader: Option<Arc<dyn Loader>>,
    /// Units of exposed inputs by name, for inputs whose unit would otherwise follow
    /// what they feed (an exported component alone takes the unit its graph gave it).
    pub input_units: BTreeMap<String, String>,
}

impl std::fmt::Debug for LoadOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LoadOptions")
            .field("seed", &self.seed)
            .field("sets", &self.sets)
            .field("base_rate_hz", &self.base_rate_hz)
            .field("base_step_ns", &self.base_step_ns)
            .field("stop", &self.stop)
            .field("prefix", &self.prefix)
            .field("record", &self.record)
            .field("expose_open_inputs", &self.expose_open_inputs)
            .field("loader", &self.loader.as_ref().map(|_| "…"))
            .field("input_units", &self.input_units)
            .finish()
    }
}

impl LoadOptions {
    /// Options with a seed and `--set` overrides, everything else as the graph says.
    pub fn with_sets(seed: Option<u64>, sets: Vec<String>) -> LoadOptions {
        LoadOptions {
            seed,
            sets,
            ..LoadOptions::default()
        }
    }

    fn loader(&self) -> Arc<dyn Loader> {
        self.loader.clone().unwrap_or_else(|| Arc::new(FileLoader))
    }
}

/// One instantiated component.
pub struct Block {
    pub path: String,
    pub kind: String,
    pub rate: Rate,
    pub decl: Declaration,
    pub comp: Box<dyn Component>,
    pub(crate) inputs: InputMap,
    /// Index of its first output in the signal store.
    pub out_start: usize,
    pub loc: Loc,
    /// The merged parameter text it was built from.
    pub params: String,
    /// Overrides that reached it from outside the graph that declares it (see
    /// [`super::flatten::Leaf::inherited`]).
    pub inherited: Vec<(String, String)>,
}

/// One output port's slot in the signal store.
#[derive(Clone, Debug)]
pub struct SignalInfo {
    /// `path.port`.
    pub name: String,
    pub block: usize,
    pub port: usize,
    pub ty: ValueType,
    pub unit: Unit,
}

/// A resolved connection, for listings and DOT.
#[derive(Clone, Debug)]
pub struct Wire {
    pub signal: usize,
    pub to_block: usize,
    pub to_input: usize,
    pub feedthrough: bool,
}

/// Signals sampled together at one rate.
#[derive(Clone, Debug)]
pub struct RecordGroup {
    pub rate: Rate,
    pub signals: Vec<usize>,
}

/// An input of the model that its driver sets ([`crate::exec::Simulation::set_input`]).
#[derive(Clone, Debug)]
pub struct ExternalInput {
    /// The exposed name, e.g. `wind`.
    pub name: String,
    pub ty: ValueType,
    pub unit: Unit,
    /// Its slot in the signal store.
    pub slot: usize,
    /// The leaf inputs it feeds: (block, input).
    pub consumers: Vec<(usize, usize)>,
}

/// An output of the model its driver reads.
#[derive(Clone, Debug)]
pub struct ExternalOutput {
    /// The exposed name, e.g. `position`.
    pub name: String,
    /// The signal it shows.
    pub signal: usize,
}

/// A file a kind loaded while building (an FMU, a table): part of the fingerprint.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ExternalFile {
    pub path: PathBuf,
    pub sha256: String,
}

/// A built graph, ready to run.
pub struct Model {
    pub name: String,
    pub seed: u64,
    pub base_ns: u64,
    pub stop_time: Option<Time>,
    /// Boolean signals that end the run, with their names.
    pub stop_when: Vec<(usize, String)>,
    /// Sorted by path.
    pub blocks: Vec<Block>,
    /// The output pass: block indices in feedthrough order.
    pub order: Vec<usize>,
    /// Output slots first (one per output port), then external inputs, then constant
    /// slots of inputs left open.
    pub initial: Vec<Value>,
    pub signals: Vec<SignalInfo>,
    pub wires: Vec<Wire>,
    pub record: Vec<RecordGroup>,
    pub inputs: Vec<ExternalInput>,
    pub outputs: Vec<ExternalOutput>,
    pub files: Vec<ExternalFile>,
    pub sources: Sources,
    /// SHA-256 over the base step and every block's path, kind, rate, parameters and
    /// ports, the wiring, the external ports and the files kinds loaded: what a saved
    /// state must match to be restored here.
    pub fingerprint: String,
}

impl Model {
    /// Index of the block at `path`.
    pub fn block(&self, path: &str) -> Option<usize> {
        self.blocks.binary_search_by(|b| b.path.as_str().cmp(path)).ok()
    }

    /// Index of signal `path.port`.
    pub fn signal(&self, name: &str) -> Option<usize> {
        // Signals are in block (path) order, then port order: find the block, then the port.
        let (path, port) = name.rsplit_once('.')?;
        let b = self.block(path)?;
        let j = self.blocks[b].decl.output_index(port)?;
        Some(self.blocks[b].out_start + j)
    }

    /// Index of the external input `name`.
    pub fn input(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|i| i.name == name)
    }

    /// Index of the external output `name`.
    pub fn output(&self, name: &str) -> Option<usize> {
        self.outputs.iter().position(|o| o.name == name)
    }

    /// Every file the model was read from (graphs, parameter files) and every file its
    /// kinds loaded, in memory: load the same graph again from it without touching
    /// the file system (a campaign's runs).
    pub fn memory_loader(&self, loader: &dyn Loader) -> Result<MemoryLoader, Error> {
        let mut m = MemoryLoader::new();
        for f in &self.sources.files {
            m.insert(&f.path, f.text.as_bytes().to_vec());
        }
        for f in &self.files {
            let bytes = loader
                .read(&f.path, super::loader::MAX_DATA_BYTES)
                .map_err(|e| super::flatten::read_error(&f.path, e, None))?;
            m.insert(&f.path, bytes);
        }
        Ok(m)
    }
}

/// Reads, flattens and builds the graph at `path`.
pub fn load(path: &Path, registry: &Registry, opts: &LoadOptions) -> Result<Model, Error> {
    let flat = load_flat(path, registry, opts)?;
    build_with(flat, registry, opts)
}

/// Reads and flattens the graph at `path` (what a campaign keeps and reuses).
pub fn load_flat(path: &Path, registry: &Registry, opts: &LoadOptions) -> Result<Flat, Error> {
    let loader = opts.loader();
    let mut sources = Sources::default();
    let def = read_graph(path, loader.as_ref(), &mut sources)?;
    flatten_with(&def, sources, registry, opts)
}

/// Builds a model from a graph defined in code (or read elsewhere).
pub fn load_def(def: &GraphDef, registry: &Registry, opts: &LoadOptions) -> Result<Model, Error> {
    let flat = flatten_with(def, Sources::default(), registry, opts)?;
    build_with(flat, registry, opts)
}

fn flatten_with(def: &GraphDef, sources: Sources, registry: &Registry, opts: &LoadOptions) -> Result<Flat, Error> {
    let sets: Vec<SetArg> = opts.sets.iter().map(|s| SetArg { text: s.clone() }).collect();
    // Plugins a graph names join the registry as flattening meets them.
    let reg = std::cell::RefCell::new(registry.clone());
    let defaults = |kind: &str| reg.borrow().get(kind).map(|k| k.default_params());
    let plugins = |name: &super::def::Located<String>, base: &Path| -> Result<PathBuf, Error> {
        let path = registry.resolve_plugin(&name.value, base, &name.loc)?;
        let next = reg.borrow().with_plugins(&[(path.clone(), name.loc.clone())])?;
        *reg.borrow_mut() = next;
        Ok(path)
    };
    let file_kinds = |kind: &str,
                      file: Option<&super::def::Located<String>>,
                      base: &Path,
                      loc: &Loc|
     -> Result<Option<(String, PathBuf)>, Error> {
        let Some(f) = file else {
            if reg.borrow().is_file_kind(kind) {
                return Err(Error::invalid(
                    Some(loc.clone()),
                    format!("kind `{kind}` is made from a file: add `path: \"…\"`, the file relative to this graph"),
                ));
            }
            return Ok(None);
        };
        let path = super::loader::normalise(&base.join(&f.value));
        let k = reg.borrow().load_file_kind(kind, &path, &f.loc)?;
        let name = k.name().to_string();
        reg.borrow_mut().register_factory(k);
        Ok(Some((name, path)))
    };
    let loader = opts.loader();
    flatten(
        def,
        sources,
        &FlattenOptions {
            sets: &sets,
            defaults: &defaults,
            loader: loader.as_ref(),
            prefix: opts.prefix.as_deref(),
            plugins: &plugins,
            file_kinds: &file_kinds,
        },
    )
}

/// Builds a flattened graph as the graph itself says (base rate, stop, seed).
pub fn build(flat: Flat, registry: &Registry) -> Result<Model, Error> {
    build_with(flat, registry, &LoadOptions::default())
}

/// Builds a flattened graph with the caller's base rate, stop, seed and record.
pub fn build_with(flat: Flat, registry: &Registry, opts: &LoadOptions) -> Result<Model, Error> {
    let registry = &registry
        .with_plugins(&flat.plugins)?
        .with_file_kinds(&flat.file_kinds)?;
    let top_loc = Loc::whole(flat.place.clone());
    let base_ns = match (opts.base_step_ns, opts.base_rate_hz.or(flat.base_rate_hz)) {
        (Some(ns), _) if ns > 0 => ns,
        (Some(_), _) => {
            return Err(Error::BadRate {
                loc: top_loc,
                component: "(graph)".into(),
                message: "the base step must be at least 1 ns".into(),
            });
        }
        (None, Some(hz)) => period_ns_of_hz(hz).map_err(|e| Error::BadRate {
            loc: top_loc.clone(),
            component: "(graph)".into(),
            message: format!("base_rate_hz: {e}"),
        })?,
        (None, None) => {
            return Err(Error::invalid(
                Some(top_loc),
                "the graph has no `base_rate_hz`; add e.g. `base_rate_hz: 1000` (a model driven from outside may be given one instead)",
            ));
        }
    };
    let base_hz = crate::time::NANOS_PER_SEC as f64 / base_ns as f64;
    let seed = opts.seed.or(flat.seed).unwrap_or(0);
    let loader = opts.loader();

    // 1. Instantiate every leaf.
    let mut files = Vec::new();
    let mut blocks = Vec::with_capacity(flat.leaves.len());
    let mut initial = Vec::new();
    let mut signals = Vec::new();
    for leaf in &flat.leaves {
        let factory = registry.get(&leaf.kind).ok_or_else(|| Error::UnknownKind {
            loc: leaf.loc.clone(),
            component: leaf.path.clone(),
            kind: leaf.kind.clone(),
            hint: did_you_mean(&registry.closest(&leaf.kind)),
        })?;
        let hz = leaf
            .rate_hz
            .or_else(|| factory.default_rate_hz(&leaf.params.text))
            .unwrap_or(base_hz);
        let rate = fit_rate(hz, base_ns).map_err(|e| Error::BadRate {
            loc: leaf.rate_loc.clone().unwrap_or_else(|| leaf.loc.clone()),
            component: leaf.path.clone(),
            message: e.to_string(),
        })?;
        let mut b = Builder::new(&leaf.path, rate, seed, leaf.index, &leaf.base_dir);
        b.set_loader(loader.clone());
        let comp = factory.build(&leaf.params.text, &mut b).map_err(|e| match e {
            KindError::Params(e) => {
                let off = leaf.params.offset_of(e.line, e.col);
                let loc = leaf
                    .params
                    .origin_at(off)
                    .map_or(leaf.loc.clone(), |o| flat.sources.loc_of(&o));
                match &e.unknown {
                    Some((found, expected)) => Error::UnknownParameter {
                        // Point at the name itself, not at its value.
                        loc: super::params::split(&leaf.params.text)
                            .ok()
                            .and_then(|sp| {
                                sp.entries
                                    .iter()
                                    .find(|en| en.key == found.as_str())
                                    .map(|en| en.key_start)
                            })
                            .and_then(|k| leaf.params.origin_at(k))
                            .map_or(loc, |o| flat.sources.loc_of(&o)),
                        component: leaf.path.clone(),
                        parameter: found.clone(),
                        hint: did_you_mean(&closest(found, expected.iter().map(String::as_str))),
                    },
                    None => {
                        let what = if e.too_deep {
                            "values nest deeper than 128 levels".to_string()
                        } else {
                            lowercase_first(&e.message)
                        };
                        let message = match leaf.params.entry_at(off) {
                            Some((name, value)) => format!("parameter `{name}`: {what}, found `{value}`"),
                            None => format!("parameters: {what}"),
                        };
                        Error::BadParameter {
                            loc,
                            component: leaf.path.clone(),
                            message,
                        }
                    }
                }
            }
            KindError::Param { parameter, message } => Error::BadParameter {
                // Point at the value that is refused, wherever it was written.
                loc: super::params::split(&leaf.params.text)
                    .ok()
                    .and_then(|sp| {
                        sp.entries
                            .iter()
                            .find(|en| en.key == parameter)
                            .map(|en| en.value_start)
                    })
                    .and_then(|k| leaf.params.origin_at(k))
                    .map_or(leaf.loc.clone(), |o| flat.sources.loc_of(&o)),
                component: leaf.path.clone(),
                message,
            },
            KindError::Invalid(m) => Error::BadParameter {
                loc: leaf.loc.clone(),
                component: leaf.path.clone(),
                message: m,
            },
        })?;
        let (decl, problems, read) = b.finish_with_files();
        files.extend(read);
        if !problems.is_empty() {
            return Err(Error::BadParameter {
                loc: leaf.loc.clone(),
                component: leaf.path.clone(),
                message: problems.join("; "),
            });
        }
        let out_start = initial.len();
        for (j, o) in decl.outputs.iter().enumerate() {
            initial.push(o.ty.zero());
            signals.push(SignalInfo {
                name: format!("{}.{}", leaf.path, o.name),
                block: blocks.len(),
                port: j,
                ty: o.ty.clone(),
                unit: o.unit.clone(),
            });
        }
        let n_in = decl.inputs.len();
        let ft = (0..n_in).map(|i| decl.is_feedthrough(i)).collect();
        blocks.push(Block {
            path: leaf.path.clone(),
            kind: leaf.kind.clone(),
            rate,
            decl,
            comp,
            inputs: InputMap {
                signal: vec![u32::MAX; n_in],
                producer: vec![u32::MAX; n_in],
                feedthrough: ft,
            },
            out_start,
            loc: leaf.loc.clone(),
            params: leaf.params.text.clone(),
            inherited: leaf.inherited.clone(),
        });
    }
    let paths: Vec<String> = blocks.iter().map(|b: &Block| b.path.clone()).collect();
    let block_of = |path: &str| paths.binary_search_by(|p| p.as_str().cmp(path)).ok();

    // 2. Resolve ports, check types and that no input has two sources.
    let mut wires = Vec::new();
    let mut first_source: BTreeMap<(usize, usize), String> = BTreeMap::new();
    let mut wire_conn = Vec::new();
    for c in &flat.conns {
        let fb = block_of(&c.from.path).ok_or_else(|| unknown_leaf(&c.from, c))?;
        let tb = block_of(&c.to.path).ok_or_else(|| unknown_leaf(&c.to, c))?;
        let fdecl = &blocks[fb].decl;
        let out = fdecl.output_index(&c.from.port).ok_or_else(|| {
            let hint = if fdecl.input_index(&c.from.port).is_some() {
                format!(
                    "; `{}` is an input: a connection goes from an output to an input",
                    c.from
                )
            } else {
                port_hint(&c.from.port, fdecl.outputs.iter().map(|p| p.name.as_str()), "outputs")
            };
            Error::UnknownName {
                loc: Some(c.loc.clone()),
                message: format!(
                    "connection {}: component {} has no output `{}`{hint}",
                    c.text, c.from.path, c.from.port
                ),
            }
        })?;
        let tdecl = &blocks[tb].decl;
        let inp = tdecl.input_index(&c.to.port).ok_or_else(|| {
            let hint = if tdecl.output_index(&c.to.port).is_some() {
                format!(
                    "; `{}` is an output: a connection goes from an output to an input",
                    c.to
                )
            } else {
                port_hint(&c.to.port, tdecl.inputs.iter().map(|p| p.port.name.as_str()), "inputs")
            };
            Error::UnknownName {
                loc: Some(c.loc.clone()),
                message: format!(
                    "connection {}: component {} has no input `{}`{hint}",
                    c.text, c.to.path, c.to.port
                ),
            }
        })?;
        if let Some(first) = first_source.insert((tb, inp), c.from.to_string()) {
            return Err(Error::InputConnectedTwice {
                loc: c.loc.clone(),
                input: c.to.to_string(),
                first,
                second: c.from.to_string(),
            });
        }
        let (fty, tty) = (&fdecl.outputs[out].ty, &tdecl.inputs[inp].port.ty);
        if !tty.accepts(fty) {
            return Err(Error::TypeMismatch {
                loc: c.loc.clone(),
                connection: c.text.clone(),
                from: typed(fty, &fdecl.outputs[out].unit),
                to: typed(tty, &tdecl.inputs[inp].port.unit),
            });
        }
        let signal = blocks[fb].out_start + out;
        let feedthrough = blocks[tb].inputs.feedthrough[inp];
        wires.push(Wire {
            signal,
            to_block: tb,
            to_input: inp,
            feedthrough,
        });
        wire_conn.push(c);
        blocks[tb].inputs.signal[inp] = signal as u32;
        blocks[tb].inputs.producer[inp] = fb as u32;
    }

    // 3. External inputs: the top graph's exposed inputs (and, on a bench, every input
    // left open) get a slot of their own, which the driver sets.
    let mut inputs: Vec<ExternalInput> = Vec::new();
    let mut ext_locs = Vec::new();
    for ex in &flat.inputs {
        let mut consumers = Vec::new();
        for port in &ex.ports {
            let what = format!("exposed input `{}` -> {port}", ex.name);
            let b = block_of(&port.path).ok_or_else(|| Error::UnknownName {
                loc: Some(ex.loc.clone()),
                message: format!("{what}: no component `{}`", port.path),
            })?;
            let decl = &blocks[b].decl;
            let i = decl.input_index(&port.port).ok_or_else(|| Error::UnknownName {
                loc: Some(ex.loc.clone()),
                message: format!(
                    "{what}: component {} has no input `{}`{}",
                    port.path,
                    port.port,
                    port_hint(&port.port, decl.inputs.iter().map(|p| p.port.name.as_str()), "inputs")
                ),
            })?;
            if let Some(first) = first_source.insert((b, i), format!("exposed input `{}`", ex.name)) {
                return Err(Error::InputConnectedTwice {
                    loc: ex.loc.clone(),
                    input: port.to_string(),
                    first,
                    second: format!("exposed input `{}`", ex.name),
                });
            }
            consumers.push((b, i));
        }
        let Some(&(b0, i0)) = consumers.first() else {
            return Err(Error::invalid(
                Some(ex.loc.clone()),
                format!("exposed input `{}` feeds no input; list at least one", ex.name),
            ));
        };
        let ty = blocks[b0].decl.inputs[i0].port.ty.clone();
        for &(b, i) in &consumers[1..] {
            let other = &blocks[b].decl.inputs[i].port.ty;
            if *other != ty {
                return Err(Error::TypeMismatch {
                    loc: ex.loc.clone(),
                    connection: format!(
                        "exposed input `{}` -> {}.{} and {}.{}",
                        ex.name,
                        blocks[b0].path,
                        blocks[b0].decl.inputs[i0].port.name,
                        blocks[b].path,
                        blocks[b].decl.inputs[i].port.name
                    ),
                    from: ty.to_string(),
                    to: other.to_string(),
                });
            }
        }
        inputs.push(ExternalInput {
            name: ex.name.clone(),
            ty,
            unit: Unit::dimensionless(),
            slot: 0,
            consumers,
        });
        ext_locs.push(ex.loc.clone());
    }
    if opts.expose_open_inputs {
        for (bi, b) in blocks.iter().enumerate() {
            for (i, spec) in b.decl.inputs.iter().enumerate() {
                if b.inputs.signal[i] == u32::MAX && !first_source.contains_key(&(bi, i)) {
                    inputs.push(ExternalInput {
                        name: format!("{}.{}", b.path, spec.port.name),
                        ty: spec.port.ty.clone(),
                        unit: Unit::dimensionless(),
                        slot: 0,
                        consumers: vec![(bi, i)],
                    });
                    ext_locs.push(b.loc.clone());
                }
            }
        }
    }
    for ext in &mut inputs {
        ext.slot = initial.len();
        let (b0, i0) = ext.consumers[0];
        // The first consumer's default, if any, is the value before the driver sets one.
        let start = blocks[b0].decl.inputs[i0]
            .default
            .clone()
            .unwrap_or_else(|| ext.ty.zero());
        initial.push(if ext.ty == ValueType::Any {
            Value::F64(0.0)
        } else {
            start
        });
        for &(b, i) in &ext.consumers {
            blocks[b].inputs.signal[i] = ext.slot as u32;
            blocks[b].inputs.producer[i] = EXTERNAL;
        }
    }

    // 4. Inputs left open: a default becomes a constant slot; no default is an error.
    for b in &mut blocks {
        for (i, spec) in b.decl.inputs.iter().enumerate() {
            if b.inputs.signal[i] != u32::MAX {
                continue;
            }
            match &spec.default {
                Some(v) => {
                    b.inputs.signal[i] = initial.len() as u32;
                    initial.push(v.clone());
                }
                None => {
                    return Err(Error::InputOpen {
                        loc: b.loc.clone(),
                        input: format!("{}.{}", b.path, spec.port.name),
                        ty: spec.port.ty.to_string(),
                        unit: spec.port.unit.to_string(),
                    });
                }
            }
        }
    }

    // 5. Units, binding `$` variables to what they are connected to.
    infer_units(
        &mut blocks,
        &mut signals,
        &wires,
        &wire_conn,
        &mut inputs,
        &ext_locs,
        opts,
    )?;

    // 6. A packet consumer must run at every step of its producer, or it would drop packets.
    for (w, c) in wires.iter().zip(&wire_conn) {
        let from = &blocks[signals[w.signal].block];
        let to = &blocks[w.to_block];
        if matches!(signals[w.signal].ty, ValueType::Bytes { .. }) && from.rate.decimation % to.rate.decimation != 0 {
            return Err(Error::BadRate {
                loc: c.loc.clone(),
                component: to.path.clone(),
                message: format!(
                    "it reads byte packets from {} at {} but runs at {}, so it would miss packets; run it at a rate that divides evenly into its producer's (e.g. {})",
                    from.path,
                    crate::time::fmt_hz(from.rate.hz()),
                    crate::time::fmt_hz(to.rate.hz()),
                    crate::time::fmt_hz(from.rate.hz())
                ),
            });
        }
    }

    // 7. Feedthrough loops and the output order.
    let wire_locs: Vec<&Loc> = wire_conn.iter().map(|c| &c.loc).collect();
    let order = schedule(&blocks, &signals, &wires, &wire_locs)?;

    // 8. External outputs.
    let mut outputs = Vec::new();
    for ex in &flat.outputs {
        let port = &ex.ports[0];
        let name = port.to_string();
        let signal = signal_index(&blocks, &name).ok_or_else(|| Error::UnknownName {
            loc: Some(ex.loc.clone()),
            message: format!(
                "exposed output `{}`: no output `{name}`{}",
                ex.name,
                did_you_mean(&closest(&name, signals.iter().map(|s| s.name.as_str())))
            ),
        })?;
        outputs.push(ExternalOutput {
            name: ex.name.clone(),
            signal,
        });
    }

    // 9. Stop: the graph's, or the caller's.
    let (stop, stop_refs): (StopSpec, Vec<(String, Loc)>) = match &opts.stop {
        StopChoice::Required => {
            let stop = flat.stop.clone().ok_or_else(|| {
                Error::invalid(
                    Some(top_loc.clone()),
                    "the graph has no `stop`; add e.g. `stop: (time_s: 60.0)` or `stop: (when: [\"net.impact\"])`",
                )
            })?;
            if stop.time_s.is_none() && stop.when.is_empty() {
                return Err(Error::invalid(
                    Some(top_loc.clone()),
                    "`stop` needs a `time_s`, a `when` list, or both",
                ));
            }
            let refs = flat.stop_when.iter().map(|(r, l)| (r.to_string(), l.clone())).collect();
            (stop, refs)
        }
        StopChoice::FromGraph => {
            let stop = flat.stop.clone().unwrap_or_default();
            let refs = flat.stop_when.iter().map(|(r, l)| (r.to_string(), l.clone())).collect();
            (stop, refs)
        }
        StopChoice::None => (StopSpec::default(), Vec::new()),
        StopChoice::Given(s) => {
            let refs = s
                .when
                .iter()
                .map(|w| (w.clone(), Loc::whole("the stop given to the model")))
                .collect();
            (s.clone(), refs)
        }
    };
    // The last step's time must be counted in `u64` nanoseconds, with a step to spare.
    let longest_ns = u64::MAX - 2 * base_ns;
    let stop_time = match stop.time_s {
        Some(t) if !t.is_finite() || t < 0.0 => {
            return Err(Error::invalid(
                Some(top_loc.clone()),
                format!(
                    "stop time_s {} is not a number of seconds ≥ 0",
                    crate::check::short_number(t)
                ),
            ));
        }
        Some(t) => match Time::from_secs_f64(t).filter(|s| s.0 <= longest_ns) {
            Some(s) => Some(s),
            None => {
                return Err(Error::invalid(
                    Some(top_loc.clone()),
                    format!(
                        "stop time_s {} is beyond what the time counter holds: at most {:.4e} s (2⁶⁴ ns); stop sooner",
                        crate::check::short_number(t),
                        longest_ns as f64 / 1e9
                    ),
                ));
            }
        },
        None => None,
    };
    let mut stop_when = Vec::new();
    for (name, loc) in &stop_refs {
        let name = name.clone();
        let s = signal_index(&blocks, &name).ok_or_else(|| Error::UnknownName {
            loc: Some(loc.clone()),
            message: format!(
                "stop when `{name}`: no such output{}",
                did_you_mean(&closest(&name, signals.iter().map(|s| s.name.as_str())))
            ),
        })?;
        if signals[s].ty != ValueType::Bool {
            return Err(Error::invalid(
                Some(loc.clone()),
                format!(
                    "stop when `{name}`: it is {}, not bool; stop conditions are boolean outputs",
                    signals[s].ty
                ),
            ));
        }
        stop_when.push((s, name));
    }

    // 10. Record groups.
    let record_specs: Vec<(RecordSpec, Loc)> = match &opts.record {
        Some(r) => r
            .iter()
            .map(|s| (s.clone(), Loc::whole("the record given to the model")))
            .collect(),
        None => flat.record.clone(),
    };
    let mut record = Vec::new();
    for (spec, loc) in &record_specs {
        let hz = spec.rate_hz.unwrap_or(base_hz);
        let rate = fit_rate(hz, base_ns).map_err(|e| Error::BadRate {
            loc: loc.clone(),
            component: "(record)".into(),
            message: e.to_string(),
        })?;
        let mut chosen = BTreeSet::new();
        for pat in &spec.signals {
            let matched: Vec<usize> = (0..signals.len())
                .filter(|&i| crate::record::glob_match(pat, &signals[i].name))
                .collect();
            if matched.is_empty() {
                return Err(Error::UnknownName {
                    loc: Some(loc.clone()),
                    message: format!(
                        "record pattern `{pat}` matches no output{}",
                        did_you_mean(&closest(pat, signals.iter().map(|s| s.name.as_str())))
                    ),
                });
            }
            chosen.extend(matched);
        }
        record.push(RecordGroup {
            rate,
            signals: chosen.into_iter().collect(),
        });
    }

    let fingerprint = fingerprint(base_ns, &blocks, &wires, &inputs, &outputs, &signals, &files);
    Ok(Model {
        fingerprint,
        name: flat.name,
        seed,
        base_ns,
        stop_time,
        stop_when,
        blocks,
        order,
        initial,
        signals,
        wires,
        record,
        inputs,
        outputs,
        files,
        sources: flat.sources,
    })
}

/// Index of signal `path.port` among the blocks' outputs.
fn signal_index(blocks: &[Block], name: &str) -> Option<usize> {
    let (path, port) = name.rsplit_once('.')?;
    let b = blocks.binary_search_by(|b| b.path.as_str().cmp(path)).ok()?;
    let j = blocks[b].decl.output_index(port)?;
    Some(blocks[b].out_start + j)
}

fn fingerprint(
    base_ns: u64,
    blocks: &[Block],
    wires: &[Wire],
    inputs: &[ExternalInput],
    outputs: &[ExternalOutput],
    signals: &[SignalInfo],
    files: &[ExternalFile],
) -> String {
    use sha2::{Digest, Sha256};
    let mut h = Sha256::new();
    h.update(base_ns.to_le_bytes());
    for b in blocks {
        for part in [b.path.as_str(), b.kind.as_str(), b.params.as_str()] {
            h.update((part.len() as u64).to_le_bytes());
            h.update(part.as_bytes());
        }
        h.update(b.rate.decimation.to_le_bytes());
        for p in &b.decl.outputs {
            h.update(format!("{}:{}:{};", p.name, p.ty, p.unit).as_bytes());
        }
    }
    for w in wires {
        h.update(format!("{}>{}.{};", w.signal, w.to_block, w.to_input).as_bytes());
    }
    for i in inputs {
        h.update(format!("in {}:{}:{}>{:?};", i.name, i.ty, i.unit, i.consumers).as_bytes());
    }
    for o in outputs {
        h.update(format!("out {}<{};", o.name, signals[o.signal].name).as_bytes());
    }
    for f in files {
        h.update(format!("file {}:{};", f.path.display(), f.sha256).as_bytes());
    }
    crate::state::hex(&h.finalize())
}

/// `Vec3 [m]`, or just `f64` when the unit is still a variable.
fn typed(ty: &ValueType, unit: &Unit) -> String {
    if unit.variable().is_some() {
        ty.to_string()
    } else {
        format!("{ty} [{unit}]")
    }
}

fn lowercase_first(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map(|f| f.to_lowercase().collect::<String>() + c.as_str())
        .unwrap_or_default()
}

fn unknown_leaf(r: &PortRef, c: &super::flatten::Conn) -> Error {
    Error::UnknownName {
        loc: Some(c.loc.clone()),
        message: format!("connection {}: no component `{}`", c.text, r.path),
    }
}

fn port_hint<'a>(port: &str, names: impl Iterator<Item = &'a str> + Clone, what: &str) -> String {
    let close = closest(port, names.clone());
    if !close.is_empty() {
        return did_you_mean(&close);
    }
    let all: Vec<String> = names.map(|n| format!("`{n}`")).collect();
    if all.is_empty() {
        format!("; it has no {what}")
    } else {
        format!("; its {what} are {}", all.join(", "))
    }
}

/// One end of a connection, for unit inference: whose unit variables it uses (a
/// block, or external input `k` as owner `blocks.len() + k`) and its declared unit.
struct UnitEnd {
    owner: usize,
    unit: Unit,
}

/// A connection between two units: a wire, or an external input to one consumer.
struct UnitEdge<'a> {
    from: UnitEnd,
    to: UnitEnd,
    /// The consumer accepts any type (and so any unit).
    any: bool,
    loc: &'a Loc,
    text: String,
}

/// Binds unit variables by propagation along connections until nothing changes,
/// checking every connection whose two units are known.
fn infer_units(
    blocks: &mut [Block],
    signals: &mut [SignalInfo],
    wires: &[Wire],
    conns: &[&super::flatten::Conn],
    inputs: &mut [ExternalInput],
    ext_locs: &[Loc],
    opts: &LoadOptions,
) -> Result<(), Error> {
    // On a bench (every input open), units that follow the wiring stay unbound.
    let lenient = opts.expose_open_inputs;
    let input_units = &opts.input_units;
    let nb = blocks.len();
    let mut edges = Vec::new();
    for (w, c) in wires.iter().zip(conns) {
        let s = &signals[w.signal];
        let to = &blocks[w.to_block].decl.inputs[w.to_input].port;
        edges.push(UnitEdge {
            from: UnitEnd {
                owner: s.block,
                unit: blocks[s.block].decl.outputs[s.port].unit.clone(),
            },
            to: UnitEnd {
                owner: w.to_block,
                unit: to.unit.clone(),
            },
            any: to.ty == ValueType::Any,
            loc: &c.loc,
            text: c.text.clone(),
        });
    }
    // An external input is a producer whose unit is a variable of its own, `$ext`.
    let ext_var = Unit::parse("$ext").unwrap_or_else(|_| unreachable!("`$ext` is a variable"));
    for (k, ext) in inputs.iter().enumerate() {
        for &(b, i) in &ext.consumers {
            let to = &blocks[b].decl.inputs[i].port;
            edges.push(UnitEdge {
                from: UnitEnd {
                    owner: nb + k,
                    unit: ext_var.clone(),
                },
                to: UnitEnd {
                    owner: b,
                    unit: to.unit.clone(),
                },
                any: to.ty == ValueType::Any,
                loc: &ext_locs[k],
                text: format!("exposed input `{}` -> {}.{}", ext.name, blocks[b].path, to.name),
            });
        }
    }
    let mut bound: BTreeMap<(usize, String), Unit> = BTreeMap::new();
    for (k, ext) in inputs.iter().enumerate() {
        if let Some(u) = input_units.get(&ext.name) {
            let u = Unit::parse(u).map_err(|e| {
                Error::invalid(
                    Some(ext_locs[k].clone()),
                    format!("the unit given to input `{}`: {e}", ext.name),
                )
            })?;
            bound.insert((nb + k, "ext".to_string()), u);
        }
    }
    let eff = |bound: &BTreeMap<(usize, String), Unit>, e: &UnitEnd| -> Option<Unit> {
        match e.unit.variable() {
            Some(v) => bound.get(&(e.owner, v.to_string())).cloned(),
            None => Some(e.unit.clone()),
        }
    };
    loop {
        let mut changed = false;
        for e in &edges {
            match (eff(&bound, &e.from), eff(&bound, &e.to)) {
                (Some(a), Some(b)) => {
                    if !e.any
                        && let Some(why) = a.mismatch(&b)
                    {
                        return Err(Error::UnitMismatch {
                            loc: e.loc.clone(),
                            connection: e.text.clone(),
                            from: a.to_string(),
                            to: b.to_string(),
                            hint: format!("; {why}"),
                        });
                    }
                }
                (Some(a), None) if !e.any => {
                    if let Some(v) = e.to.unit.variable() {
                        bound.insert((e.to.owner, v.to_string()), a);
                        changed = true;
                    }
                }
                (None, Some(b)) if !e.any => {
                    if let Some(v) = e.from.unit.variable() {
                        bound.insert((e.from.owner, v.to_string()), b);
                        changed = true;
                    }
                }
                _ => {}
            }
        }
        if !changed {
            break;
        }
    }
    // Write the bound units back; an output whose unit could not be inferred is refused.
    for (bi, b) in blocks.iter_mut().enumerate() {
        for p in &mut b.decl.inputs {
            if let Some(u) = p.port.unit.variable().and_then(|v| bound.get(&(bi, v.to_string()))) {
                p.port.unit = u.clone();
            }
        }
        for (j, p) in b.decl.outputs.iter_mut().enumerate() {
            if let Some(v) = p.unit.variable() {
                match bound.get(&(bi, v.to_string())) {
                    Some(u) => {
                        p.unit = u.clone();
                        signals[b.out_start + j].unit = u.clone();
                    }
                    None if lenient => {}
                    None => {
                        return Err(Error::invalid(
                            Some(b.loc.clone()),
                            format!(
                                "the unit of {}.{} cannot be inferred: it follows its inputs, and none is connected to a port with a unit; connect one or give the unit as a parameter",
                                b.path, p.name
                            ),
                        ));
                    }
                }
            }
        }
    }
    for (k, ext) in inputs.iter_mut().enumerate() {
        let any = ext.ty == ValueType::Any;
        match bound.get(&(nb + k, "ext".to_string())) {
            Some(u) => ext.unit = u.clone(),
            None if any => ext.unit = Unit::dimensionless(),
            None if lenient => ext.unit = ext_var.clone(),
            None => {
                return Err(Error::invalid(
                    Some(ext_locs[k].clone()),
                    format!(
                        "the unit of exposed input `{}` cannot be inferred: every input it feeds takes the unit of what it is wired to; give one of them a unit",
                        ext.name
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The output pass order: Kahn's algorithm over feedthrough edges, smallest path first.
/// Blocks left over are in or behind an algebraic loop: the strongly connected sets
/// among them (Kosaraju's algorithm, iterative, so that a graph of 10⁵ blocks does not
/// exhaust the stack) name one, port by port.
fn schedule(blocks: &[Block], signals: &[SignalInfo], wires: &[Wire], locs: &[&Loc]) -> Result<Vec<usize>, Error> {
    let mut edges = BTreeSet::new();
    for w in wires.iter().filter(|w| w.feedthrough) {
        edges.insert((signals[w.signal].block, w.to_block));
    }
    let mut indeg = vec![0usize; blocks.len()];
    for &(_, b) in &edges {
        indeg[b] += 1;
    }
    let mut ready: BinaryHeap<Reverse<usize>> = (0..blocks.len()).filter(|&i| indeg[i] == 0).map(Reverse).collect();
    let mut order = Vec::with_capacity(blocks.len());
    while let Some(Reverse(i)) = ready.pop() {
        order.push(i);
        for &(a, b) in edges.range((i, 0)..=(i, usize::MAX)) {
            debug_assert_eq!(a, i);
            indeg[b] -= 1;
            if indeg[b] == 0 {
                ready.push(Reverse(b));
            }
        }
    }
    if order.len() == blocks.len() {
        return Ok(order);
    }
    let mut g: DiGraph<usize, ()> = DiGraph::new();
    let nodes: Vec<NodeIndex> = (0..blocks.len()).map(|i| g.add_node(i)).collect();
    for &(a, b) in &edges {
        g.add_edge(nodes[a], nodes[b], ());
    }
    let mut loops: Vec<BTreeSet<usize>> = petgraph::algo::kosaraju_scc(&g)
        .into_iter()
        .map(|scc| scc.iter().map(|n| g[*n]).collect::<BTreeSet<usize>>())
        .filter(|m| m.len() > 1 || m.iter().any(|&x| edges.contains(&(x, x))))
        .collect();
    // The loop whose first block comes first by path, so that the message is stable.
    loops.sort();
    let members = loops.into_iter().next().unwrap_or_default();
    let (cycle, first) = describe_cycle(blocks, signals, wires, locs, &members);
    Err(Error::AlgebraicLoop { loc: first, cycle })
}

/// One cycle inside a strongly connected set, port by port, each connection with
/// where it is written: `a.y -> b.u (g.ron:9:9), b.y -> a.u (g.ron:10:9)`, and the
/// place of the first. Breadth-first from the set's first block back to it, so the
/// cycle named is a shortest one through that block.
fn describe_cycle(
    blocks: &[Block],
    signals: &[SignalInfo],
    wires: &[Wire],
    locs: &[&Loc],
    members: &BTreeSet<usize>,
) -> (String, Option<Loc>) {
    // Edges inside the set, with the wire that makes them, in a fixed order.
    let inside: Vec<(usize, &Wire)> = wires
        .iter()
        .enumerate()
        .filter(|(_, w)| w.feedthrough && members.contains(&signals[w.signal].block) && members.contains(&w.to_block))
        .collect();
    let Some(&start) = members.iter().next() else {
        return (String::new(), None);
    };
    let mut from: BTreeMap<usize, (usize, &Wire)> = BTreeMap::new();
    let mut queue = std::collections::VecDeque::from([start]);
    let mut closing = None;
    'search: while let Some(at) = queue.pop_front() {
        for &(k, w) in inside.iter().filter(|(_, w)| signals[w.signal].block == at) {
            if w.to_block == start {
                closing = Some((k, w));
                break 'search;
            }
            if let std::collections::btree_map::Entry::Vacant(e) = from.entry(w.to_block) {
                e.insert((k, w));
                queue.push_back(w.to_block);
            }
        }
    }
    let Some(last) = closing else {
        return (String::new(), None);
    };
    // Walk back from the wire that closes the cycle to the start.
    let mut path = vec![last];
    let mut at = signals[last.1.signal].block;
    while at != start {
        let Some(&w) = from.get(&at) else { break };
        path.push(w);
        at = signals[w.1.signal].block;
    }
    path.reverse();
    let first = path.first().map(|(k, _)| locs[*k].clone());
    // Each connection's place: `line:col` in the first one's file, else in full.
    let place = |l: &Loc| match &first {
        Some(f) if f.file == l.file && l.line > 0 => format!("{}:{}", l.line, l.col),
        _ => l.to_string(),
    };
    let text = path
        .iter()
        .map(|(k, w)| {
            format!(
                "{} -> {}.{} ({})",
                signals[w.signal].name,
                blocks[w.to_block].path,
                blocks[w.to_block].decl.inputs[w.to_input].port.name,
                place(locs[*k])
            )
        })
        .collect::<Vec<_>>()
        .join(", ");
    (text, first)
}

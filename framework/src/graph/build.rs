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

use super::flatten::{Flat, PortRef, SetArg, Sources, flatten};
use super::source::Loc;
use crate::component::{Builder, Component, Declaration, InputMap};
use crate::error::Error;
use crate::registry::{KindError, Registry, closest, did_you_mean};
use crate::time::{Rate, Time, fit_rate, period_ns_of_hz};
use crate::value::{Unit, Value, ValueType};
use petgraph::graph::{DiGraph, NodeIndex};
use std::cmp::Reverse;
use std::collections::{BTreeMap, BTreeSet, BinaryHeap};
use std::path::Path;

/// How to load a graph: overrides from the command line.
#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    /// Replaces the graph's master seed.
    pub seed: Option<u64>,
    /// `component.parameter=value` overrides, applied last.
    pub sets: Vec<String>,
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
    /// Output slots first (one per output port), then constant slots of open inputs.
    pub initial: Vec<Value>,
    pub signals: Vec<SignalInfo>,
    pub wires: Vec<Wire>,
    pub record: Vec<RecordGroup>,
    pub sources: Sources,
    /// SHA-256 over the base step and every block's path, kind, rate, parameters and
    /// ports: what a saved state must match to be restored here.
    pub fingerprint: String,
}

impl Model {
    /// Index of the block at `path`.
    pub fn block(&self, path: &str) -> Option<usize> {
        self.blocks.binary_search_by(|b| b.path.as_str().cmp(path)).ok()
    }

    /// Index of signal `path.port`.
    pub fn signal(&self, name: &str) -> Option<usize> {
        self.signals.iter().position(|s| s.name == name)
    }
}

/// Reads, flattens and builds the graph at `path`.
pub fn load(path: &Path, registry: &Registry, opts: &LoadOptions) -> Result<Model, Error> {
    let sets: Vec<SetArg> = opts.sets.iter().map(|s| SetArg { text: s.clone() }).collect();
    let defaults = |kind: &str| registry.get(kind).map(|k| k.default_params());
    let mut flat = flatten(path, &sets, &defaults)?;
    if let Some(s) = opts.seed {
        flat.seed = s;
    }
    build(flat, registry)
}

/// Builds a flattened graph.
pub fn build(flat: Flat, registry: &Registry) -> Result<Model, Error> {
    let top_loc = Loc::whole(flat.sources.files[0].display_path());
    let base_ns = period_ns_of_hz(flat.base_rate_hz).map_err(|e| Error::BadRate {
        loc: top_loc.clone(),
        component: "(graph)".into(),
        message: format!("base_rate_hz: {e}"),
    })?;

    // 1. Instantiate every leaf.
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
            .unwrap_or(flat.base_rate_hz);
        let rate = fit_rate(hz, base_ns).map_err(|e| Error::BadRate {
            loc: leaf.loc.clone(),
            component: leaf.path.clone(),
            message: e.to_string(),
        })?;
        let mut b = Builder::new(&leaf.path, rate, flat.seed, leaf.index, &leaf.base_dir);
        let comp = factory.build(&leaf.params.text, &mut b).map_err(|e| match e {
            KindError::Params(e) => {
                let off = leaf.params.offset_of(e.span.start.line, e.span.start.col);
                let loc = leaf
                    .params
                    .origin_at(off)
                    .map_or(leaf.loc.clone(), |o| flat.sources.loc_of(&o));
                match &e.code {
                    ron::error::Error::NoSuchStructField { expected, found, .. } => Error::UnknownParameter {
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
                        hint: did_you_mean(&closest(found, expected.iter().copied())),
                    },
                    code => {
                        let what = lowercase_first(&code.to_string());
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
        let (decl, problems) = b.finish();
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

    // 3. Inputs left open: a default becomes a constant slot; no default is an error.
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

    // 4. Units, binding `$` variables to what they are connected to.
    infer_units(&mut blocks, &mut signals, &wires, &wire_conn)?;

    // 5. A packet consumer must run at every step of its producer, or it would drop packets.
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

    // 6. Feedthrough loops and the output order.
    let order = schedule(&blocks, &signals, &wires)?;

    // 7. Stop signals.
    let stop_time = match flat.stop.time_s {
        Some(t) => Some(Time::from_secs_f64(t).ok_or_else(|| {
            Error::invalid(
                Some(top_loc.clone()),
                format!("stop time_s {t} is not a non-negative number of seconds"),
            )
        })?),
        None => None,
    };
    let mut stop_when = Vec::new();
    for (r, loc) in &flat.stop_when {
        let name = r.to_string();
        let s = signals
            .iter()
            .position(|s| s.name == name)
            .ok_or_else(|| Error::UnknownName {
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

    // 8. Record groups.
    let mut record = Vec::new();
    for (spec, loc) in &flat.record {
        let hz = spec.rate_hz.unwrap_or(flat.base_rate_hz);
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

    let fingerprint = fingerprint(base_ns, &blocks, &wires);
    Ok(Model {
        fingerprint,
        name: flat.name,
        seed: flat.seed,
        base_ns,
        stop_time,
        stop_when,
        blocks,
        order,
        initial,
        signals,
        wires,
        record,
        sources: flat.sources,
    })
}

fn fingerprint(base_ns: u64, blocks: &[Block], wires: &[Wire]) -> String {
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

/// Binds unit variables by propagation along connections until nothing changes.
fn infer_units(
    blocks: &mut [Block],
    signals: &mut [SignalInfo],
    wires: &[Wire],
    conns: &[&super::flatten::Conn],
) -> Result<(), Error> {
    let mut bound: BTreeMap<(usize, String), Unit> = BTreeMap::new();
    let eff = |bound: &BTreeMap<(usize, String), Unit>, block: usize, u: &Unit| -> Option<Unit> {
        match u.variable() {
            Some(v) => bound.get(&(block, v.to_string())).cloned(),
            None => Some(u.clone()),
        }
    };
    loop {
        let mut changed = false;
        for (w, c) in wires.iter().zip(conns) {
            let s = &signals[w.signal];
            let from_u = &blocks[s.block].decl.outputs[s.port].unit;
            let to_u = &blocks[w.to_block].decl.inputs[w.to_input].port.unit;
            let (fe, te) = (eff(&bound, s.block, from_u), eff(&bound, w.to_block, to_u));
            match (fe, te) {
                (Some(a), Some(b)) => {
                    if blocks[w.to_block].decl.inputs[w.to_input].port.ty != ValueType::Any
                        && let Some(why) = a.mismatch(&b)
                    {
                        return Err(Error::UnitMismatch {
                            loc: c.loc.clone(),
                            connection: c.text.clone(),
                            from: a.to_string(),
                            to: b.to_string(),
                            hint: format!("; {why}"),
                        });
                    }
                }
                (Some(a), None) => {
                    if let Some(v) = to_u.variable() {
                        bound.insert((w.to_block, v.to_string()), a);
                        changed = true;
                    }
                }
                (None, Some(b)) => {
                    if let Some(v) = from_u.variable() {
                        bound.insert((s.block, v.to_string()), b);
                        changed = true;
                    }
                }
                (None, None) => {}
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
    Ok(())
}

/// The output pass order: Kahn's algorithm over feedthrough edges, smallest path first.
fn schedule(blocks: &[Block], signals: &[SignalInfo], wires: &[Wire]) -> Result<Vec<usize>, Error> {
    let mut g: DiGraph<usize, ()> = DiGraph::new();
    let nodes: Vec<NodeIndex> = (0..blocks.len()).map(|i| g.add_node(i)).collect();
    let mut edges = BTreeSet::new();
    for w in wires.iter().filter(|w| w.feedthrough) {
        edges.insert((signals[w.signal].block, w.to_block));
    }
    for &(a, b) in &edges {
        g.add_edge(nodes[a], nodes[b], ());
    }
    for scc in petgraph::algo::tarjan_scc(&g) {
        let members: BTreeSet<usize> = scc.iter().map(|n| g[*n]).collect();
        let is_loop = members.len() > 1 || members.iter().any(|&m| edges.contains(&(m, m)));
        if is_loop {
            return Err(Error::AlgebraicLoop {
                cycle: describe_cycle(blocks, signals, wires, &members),
            });
        }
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
    Ok(order)
}

/// One cycle inside a strongly connected set, port by port:
/// `a.y -> b.u, b.y -> a.u`.
fn describe_cycle(blocks: &[Block], signals: &[SignalInfo], wires: &[Wire], members: &BTreeSet<usize>) -> String {
    // Edges inside the set, with the wire that makes them, in a fixed order.
    let inside: Vec<&Wire> = wires
        .iter()
        .filter(|w| w.feedthrough && members.contains(&signals[w.signal].block) && members.contains(&w.to_block))
        .collect();
    let start = *members.iter().next().unwrap_or(&0);
    // Depth-first search for a path back to `start`.
    let mut path: Vec<&Wire> = Vec::new();
    let mut visited = BTreeSet::new();
    fn dfs<'w>(
        at: usize,
        start: usize,
        inside: &[&'w Wire],
        signals: &[SignalInfo],
        visited: &mut BTreeSet<usize>,
        path: &mut Vec<&'w Wire>,
    ) -> bool {
        for w in inside.iter().filter(|w| signals[w.signal].block == at) {
            path.push(w);
            if w.to_block == start {
                return true;
            }
            if visited.insert(w.to_block) && dfs(w.to_block, start, inside, signals, visited, path) {
                return true;
            }
            path.pop();
        }
        false
    }
    dfs(start, start, &inside, signals, &mut visited, &mut path);
    path.iter()
        .map(|w| {
            format!(
                "{} -> {}.{}",
                signals[w.signal].name, blocks[w.to_block].path, blocks[w.to_block].decl.inputs[w.to_input].port.name
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

//! Flattening: a graph and its subgraphs into one list of leaf components and one
//! list of leaf-to-leaf connections.
//!
//! Order of work: for each entry of the [`GraphDef`], expand replication (`count: N`
//! gives `name1 … nameN`) → recurse into subgraphs (read through the [`Loader`],
//! detecting files that include each other) → resolve every connection, through
//! exposed ports, to leaf ports → assemble each leaf's parameter text from its
//! layers (see [`crate::graph::params`]) → resolve the top graph's own exposed ports,
//! which become the model's external inputs and outputs. Leaves come out sorted by
//! path, connections in file order (outer graph first).
//!
//! A `prefix` puts the whole graph under a path (`uav`): its leaves are
//! `uav/airframe`, … exactly as inside a parent that names it `uav`, so that a part
//! run alone draws the same random streams as in its parent.

use super::def::{EntryDef, EntryWhat, GraphDef, GraphRef, Located, ParamSrc};
use super::file::{RecordSpec, StopSpec, read_def};
use super::loader::{Loader, ReadError, normalise};
use super::params::{self, Origin, Override, ParamText};
use super::source::{Loc, SourceFile};
use crate::campaign::spec::CampaignSpec;
use crate::error::Error;
use crate::registry::{closest, did_you_mean};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// How deep subgraphs may nest: deeper is a chain of files including each other by
/// mistake more likely than a model (and would exhaust the stack).
pub const MAX_DEPTH: usize = 64;

/// The most copies one entry's `count` may make.
pub const MAX_COUNT: usize = 100_000;

/// The most leaf components a graph may flatten into.
pub const MAX_LEAVES: usize = 1_000_000;

/// All files read for one graph, by index.
#[derive(Debug, Default, Clone)]
pub struct Sources {
    pub files: Vec<SourceFile>,
}

impl Sources {
    /// The location an [`Origin`] points at.
    pub fn loc_of(&self, origin: &Origin) -> Loc {
        match origin {
            Origin::File { file, offset } => self.files[*file].loc(*offset),
            Origin::Arg { arg, offset } => Loc::whole(format!("command line `{arg}` (at character {})", offset + 1)),
            Origin::Defaults { kind, .. } => Loc::whole(format!("the defaults of kind `{kind}`")),
            Origin::Generated => Loc::whole("(generated parameters)"),
        }
    }

    /// Reads `path` through `loader` and keeps it; `from` is where it was named.
    pub fn read(&mut self, loader: &dyn Loader, path: &Path, from: Option<Loc>) -> Result<usize, Error> {
        let path = normalise(path);
        let text = loader.read_text(&path).map_err(|e| read_error(&path, e, from))?;
        self.files.push(SourceFile::new(&path, text));
        Ok(self.files.len() - 1)
    }
}

/// A file that could not be read, as an [`Error`] at the place that named it.
pub fn read_error(path: &Path, e: ReadError, from: Option<Loc>) -> Error {
    let reason = match (&e, &from) {
        (ReadError::NotFound, Some(_)) => format!("{e} (paths are relative to the file that names them)"),
        _ => e.to_string(),
    };
    Error::MissingFile {
        loc: from,
        file: path.display().to_string(),
        reason,
    }
}

/// How a leaf's parameters were assembled: re-merged when a campaign adds overrides.
#[derive(Debug, Clone)]
pub struct Layers {
    /// The kind's defaults (or `()` for an unknown kind).
    pub base: String,
    pub base_origin: Origin,
    /// Every override on top, in the order applied.
    pub overrides: Vec<Override>,
}

impl Layers {
    fn merge(&self) -> Result<ParamText, (Origin, String)> {
        params::merge(&self.base, &self.base_origin, &self.overrides)
    }
}

/// A leaf component of the flattened graph.
#[derive(Debug, Clone)]
pub struct Leaf {
    /// `uav2/gps`: subgraph names and the entry name, joined by `/`.
    pub path: String,
    pub kind: String,
    pub rate_hz: Option<f64>,
    /// Where a `rate_hz` override came from (`--set x.rate_hz=3`), to blame it.
    pub rate_loc: Option<Loc>,
    pub params: ParamText,
    pub layers: Layers,
    /// Overrides that reached it from outside the graph that declares it (enclosing
    /// subgraphs' entries, `--set`), in the order applied: (`key`, RON value). The key
    /// `rate_hz` is a rate. A replay applies them again to the part it re-simulates.
    pub inherited: Vec<(String, String)>,
    /// Where the entry is declared.
    pub loc: Loc,
    /// Replica index (0-based) of the nearest replicated entry on its path.
    pub index: Option<usize>,
    /// Folder of the graph that declares it.
    pub base_dir: PathBuf,
}

/// A port of a leaf.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct PortRef {
    pub path: String,
    pub port: String,
}

impl std::fmt::Display for PortRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}.{}", self.path, self.port)
    }
}

/// A connection between leaf ports.
#[derive(Debug, Clone)]
pub struct Conn {
    pub from: PortRef,
    pub to: PortRef,
    /// The connection as written, e.g. `wave.y -> uav*.wind_u`.
    pub text: String,
    pub loc: Loc,
}

/// An exposed port of the top graph: the leaf ports it feeds (an input) or shows
/// (an output, one port).
#[derive(Debug, Clone)]
pub struct Exposed {
    pub name: String,
    pub ports: Vec<PortRef>,
    pub loc: Loc,
}

/// The top-level graph, flattened.
#[derive(Debug, Clone)]
pub struct Flat {
    pub name: String,
    /// The graph's own settings, which the caller may replace ([`super::build::LoadOptions`]).
    pub base_rate_hz: Option<f64>,
    pub seed: Option<u64>,
    pub stop: Option<StopSpec>,
    pub stop_when: Vec<(PortRef, Loc)>,
    pub record: Vec<(RecordSpec, Loc)>,
    pub leaves: Vec<Leaf>,
    pub conns: Vec<Conn>,
    /// The top graph's exposed inputs: the model's external inputs.
    pub inputs: Vec<Exposed>,
    /// The top graph's exposed outputs.
    pub outputs: Vec<Exposed>,
    pub campaign: Option<CampaignSpec>,
    /// How the experiment splits into two processes ([`super::split`]).
    pub split: Option<super::file::SplitSpec>,
    pub sources: Sources,
    /// Where the top graph was written (a file, or "built in Rust").
    pub place: String,
    /// The plugin libraries the graphs named, resolved, with where each was named.
    pub plugins: Vec<(PathBuf, Loc)>,
    /// The files file kinds are made of: (entry kind, file, where named).
    pub file_kinds: Vec<(String, PathBuf, Loc)>,
}

/// An override of parameters of the leaves matching `pattern` (a full path, `*` allowed).
#[derive(Debug, Clone)]
struct Targeted {
    pattern: String,
    ov: Override,
    loc: Loc,
    id: usize,
}

/// A parameter override given on the command line: `path.param=value`.
#[derive(Debug, Clone)]
pub struct SetArg {
    pub text: String,
}

enum Item {
    Leaf(String),
    Sub(Box<Scope>),
}

/// What one (sub)graph instance holds, for resolving names in it.
struct Scope {
    items: BTreeMap<String, Item>,
    exposed_in: BTreeMap<String, Vec<Located<String>>>,
    exposed_out: BTreeMap<String, Located<String>>,
}

/// The defaults of a kind by name (`None` for an unknown kind, refused later).
pub type DefaultsOf<'r> = &'r dyn Fn(&str) -> Option<String>;

/// Resolves and loads a plugin library a graph names (relative to the graph's folder),
/// so that its kinds are known before any parameter is read; gives its path.
pub type PluginsOf<'r> = &'r dyn Fn(&Located<String>, &Path) -> Result<PathBuf, Error>;

/// For an entry of kind `kind` with file `file` (relative to the graph's folder),
/// written at `loc`: the name of the kind made from the file (loaded, so that its
/// defaults are known), or `None` for an ordinary kind without a file.
pub type FileKindsOf<'r> =
    &'r dyn Fn(&str, Option<&Located<String>>, &Path, &Loc) -> Result<Option<(String, PathBuf)>, Error>;

/// What flattening needs besides the graph.
pub struct FlattenOptions<'a> {
    /// `--set` overrides, applied last.
    pub sets: &'a [SetArg],
    pub defaults: DefaultsOf<'a>,
    pub loader: &'a dyn Loader,
    /// A path to put the whole graph under (`uav`), or none.
    pub prefix: Option<&'a str>,
    pub plugins: PluginsOf<'a>,
    pub file_kinds: FileKindsOf<'a>,
}

struct Ctx<'s> {
    defaults: DefaultsOf<'s>,
    plugins: PluginsOf<'s>,
    loaded: Vec<(PathBuf, Loc)>,
    file_kinds: FileKindsOf<'s>,
    files: Vec<(String, PathBuf, Loc)>,
    loader: &'s dyn Loader,
    sources: Sources,
    leaves: Vec<Leaf>,
    conns: Vec<Conn>,
    used: Vec<bool>,
}

/// Reads the graph file at `path` through `loader`.
pub fn read_graph(path: &Path, loader: &dyn Loader, sources: &mut Sources) -> Result<GraphDef, Error> {
    let idx = sources.read(loader, path, None).map_err(|e| match e {
        // The top file: no place named it, so say just what failed.
        Error::MissingFile { file, reason, .. } => Error::MissingFile {
            loc: None,
            file,
            reason,
        },
        other => other,
    })?;
    read_def(sources, idx)
}

/// Flattens `def` and everything it includes, applying `opts.sets` last; each leaf's
/// parameters start from `opts.defaults(kind)`. `sources` holds the files already
/// read (the top file when `def` came from one).
pub fn flatten(def: &GraphDef, sources: Sources, opts: &FlattenOptions) -> Result<Flat, Error> {
    let mut cli = Vec::new();
    for (i, s) in opts.sets.iter().enumerate() {
        cli.push(parse_set(&s.text, i)?);
    }
    // Ids 0..sets.len() are the `--set` overrides; subgraph overrides take the next ones.
    let mut ctx = Ctx {
        defaults: opts.defaults,
        plugins: opts.plugins,
        loaded: Vec::new(),
        file_kinds: opts.file_kinds,
        files: Vec::new(),
        loader: opts.loader,
        sources,
        leaves: Vec::new(),
        conns: Vec::new(),
        used: vec![false; opts.sets.len()],
    };
    let prefix = opts.prefix.unwrap_or("");
    let mut stack = Vec::new();
    if let Some(f) = ctx.sources.files.last() {
        stack.push((opts.loader.identity(&f.path), f.display_path()));
    }
    let scope = flatten_def(&mut ctx, def, prefix, &cli, &mut stack, None, 0)?;

    if let Some(t) = cli.iter().find(|t| !ctx.used[t.id]) {
        return Err(names_no_component(t, &ctx.leaves));
    }
    let mut stop_when = Vec::new();
    if let Some(stop) = &def.stop {
        for (i, w) in stop.when.iter().enumerate() {
            let loc = def
                .stop_locs
                .get(i)
                .cloned()
                .unwrap_or_else(|| Loc::whole(def.place.clone()));
            let r = resolve_output(&scope, w, &loc)?;
            stop_when.push((r, loc));
        }
    }
    let mut inputs = Vec::new();
    for (name, targets) in &def.inputs {
        let mut ports = Vec::new();
        for t in targets {
            ports.extend(resolve_inputs(&scope, &t.value, &t.loc)?);
        }
        let loc = targets
            .first()
            .map_or_else(|| Loc::whole(def.place.clone()), |t| t.loc.clone());
        inputs.push(Exposed {
            name: name.clone(),
            ports,
            loc,
        });
    }
    let mut outputs = Vec::new();
    for (name, source) in &def.outputs {
        outputs.push(Exposed {
            name: name.clone(),
            ports: vec![resolve_output(&scope, &source.value, &source.loc)?],
            loc: source.loc.clone(),
        });
    }
    let name = def.name.clone().unwrap_or_else(|| {
        Path::new(&def.place)
            .file_stem()
            .map_or("graph".into(), |s| s.to_string_lossy().into_owned())
    });
    let mut leaves = std::mem::take(&mut ctx.leaves);
    let conns = std::mem::take(&mut ctx.conns);
    leaves.sort_by(|a, b| a.path.cmp(&b.path));
    Ok(Flat {
        name,
        base_rate_hz: def.base_rate_hz,
        seed: def.seed,
        stop: def.stop.clone(),
        stop_when,
        record: def.record.iter().map(|r| (r.value.clone(), r.loc.clone())).collect(),
        leaves,
        conns,
        inputs,
        outputs,
        campaign: def.campaign.clone(),
        split: def.split.clone(),
        sources: ctx.sources,
        place: def.place.clone(),
        plugins: ctx.loaded,
        file_kinds: ctx.files,
    })
}

impl Flat {
    /// Applies `--set` overrides to an already flattened graph, as if given when it
    /// was flattened (a campaign flattens once and adds each run's drawn values).
    pub fn apply_sets(&mut self, sets: &[SetArg]) -> Result<(), Error> {
        for (i, s) in sets.iter().enumerate() {
            let t = parse_set(&s.text, i)?;
            let mut used = false;
            for leaf in self.leaves.iter_mut().filter(|l| path_matches(&t.pattern, &l.path)) {
                used = true;
                leaf.inherited.push((t.ov.key.join("."), t.ov.value.clone()));
                if t.ov.key == ["rate_hz"] {
                    leaf.rate_hz = Some(parse_rate(&t, &leaf.path)?);
                    leaf.rate_loc = Some(t.loc.clone());
                    continue;
                }
                leaf.layers.overrides.push(t.ov.clone());
                leaf.params = leaf.layers.merge().map_err(|(origin, message)| Error::BadParameter {
                    loc: if origin == Origin::Generated {
                        leaf.loc.clone()
                    } else {
                        self.sources.loc_of(&origin)
                    },
                    component: leaf.path.clone(),
                    message,
                })?;
            }
            if !used {
                return Err(names_no_component(&t, &self.leaves));
            }
        }
        Ok(())
    }
}

/// A `--set` that matched no leaf, with the closest paths.
fn names_no_component(t: &Targeted, leaves: &[Leaf]) -> Error {
    let names: Vec<&str> = leaves.iter().map(|l| l.path.as_str()).collect();
    Error::UnknownName {
        loc: Some(t.loc.clone()),
        message: format!(
            "`--set` names no component `{}`{}",
            t.pattern,
            did_you_mean(&closest(&t.pattern, names))
        ),
    }
}

/// `uav1/airframe.mass_kg=11` → target `uav1/airframe`, key `mass_kg`, value `11`.
fn parse_set(text: &str, id: usize) -> Result<Targeted, Error> {
    let loc = Loc::whole(format!("command line `--set {text}`"));
    let usage = || {
        Error::invalid(
            Some(loc.clone()),
            "expected `component.parameter=value`, e.g. `--set uav1.mass_kg=11`",
        )
    };
    let (lhs, value) = text.split_once('=').ok_or_else(usage)?;
    let (path, key) = lhs.split_once('.').ok_or_else(usage)?;
    if value.trim().is_empty() || key.is_empty() {
        return Err(usage());
    }
    let arg = format!("--set {text}");
    let offset = "--set ".len() + lhs.len() + 1;
    Ok(Targeted {
        pattern: path.to_string(),
        ov: Override {
            key: key.split('.').map(str::to_string).collect(),
            key_origin: Origin::Arg {
                arg: arg.clone(),
                offset: "--set ".len() + path.len() + 1,
            },
            value: value.to_string(),
            origin: Origin::Arg { arg, offset },
        },
        loc,
        id,
    })
}

fn parse_rate(t: &Targeted, path: &str) -> Result<f64, Error> {
    t.ov.value.trim().parse().map_err(|_| Error::BadRate {
        loc: t.loc.clone(),
        component: path.to_string(),
        message: format!("rate_hz `{}` is not a number of hertz", t.ov.value.trim()),
    })
}

/// `*` (one, anywhere) matches any run of characters; the run is returned.
fn capture<'a>(pattern: &str, name: &'a str) -> Option<&'a str> {
    match pattern.split_once('*') {
        None => (pattern == name).then_some(""),
        Some((pre, post)) => {
            if post.contains('*') {
                return None;
            }
            (name.len() >= pre.len() + post.len() && name.starts_with(pre) && name.ends_with(post))
                .then(|| &name[pre.len()..name.len() - post.len()])
        }
    }
}

fn path_matches(pattern: &str, path: &str) -> bool {
    if let Some((pre, post)) = pattern.split_once('*') {
        if post.contains('*') {
            // Several stars: fall back to a general matcher over the whole path.
            return crate::record::glob_match(pattern, path);
        }
        path.len() >= pre.len() + post.len() && path.starts_with(pre) && path.ends_with(post)
    } else {
        pattern == path
    }
}

fn flatten_def(
    ctx: &mut Ctx,
    def: &GraphDef,
    prefix: &str,
    inherited: &[Targeted],
    stack: &mut Vec<(PathBuf, String)>,
    index: Option<usize>,
    depth: usize,
) -> Result<Scope, Error> {
    let mut scope = Scope {
        items: BTreeMap::new(),
        exposed_in: def.inputs.clone(),
        exposed_out: def.outputs.clone(),
    };
    // The graph's plugins first: their kinds' defaults are the first layer of parameters.
    for p in &def.plugins {
        let path = (ctx.plugins)(p, &def.base_dir)?;
        if !ctx.loaded.iter().any(|(q, _)| *q == path) {
            ctx.loaded.push((path, p.loc.clone()));
        }
    }
    let mut seen_names: BTreeMap<String, Loc> = BTreeMap::new();

    for entry in &def.components {
        let loc = entry.loc.clone();
        check_name(&entry.name, &loc)?;
        if let Some(first) = seen_names.insert(entry.name.clone(), loc.clone()) {
            return Err(Error::invalid(
                Some(loc),
                format!(
                    "component `{}` is declared twice (first at {first}); names must be unique",
                    entry.name
                ),
            ));
        }
        let copies: Vec<(String, Option<usize>)> = match entry.count {
            None => vec![(entry.name.clone(), index)],
            Some(0) => {
                return Err(Error::invalid(
                    Some(loc),
                    format!("component `{}`: `count` must be at least 1", entry.name),
                ));
            }
            Some(n) if n > MAX_COUNT => {
                return Err(Error::invalid(
                    Some(loc),
                    format!(
                        "component `{}`: `count` is {n}; at most {MAX_COUNT} copies of one entry",
                        entry.name
                    ),
                ));
            }
            Some(n) => (1..=n).map(|i| (format!("{}{i}", entry.name), Some(i - 1))).collect(),
        };
        if ctx.leaves.len().saturating_add(copies.len()) > MAX_LEAVES {
            return Err(Error::invalid(
                Some(loc),
                format!(
                    "component `{}`: the graph grows past {MAX_LEAVES} components here; split the study into several graphs",
                    entry.name
                ),
            ));
        }
        if !entry.per_copy.is_empty() && entry.per_copy.len() != copies.len() {
            return Err(Error::invalid(
                Some(loc),
                format!(
                    "component `{}`: `per_copy` has {} entries for {} copies; give one per copy (`{{}}` for none)",
                    entry.name,
                    entry.per_copy.len(),
                    copies.len()
                ),
            ));
        }
        for (ci, (local, copy_index)) in copies.iter().enumerate() {
            let path = if prefix.is_empty() {
                local.clone()
            } else {
                format!("{prefix}/{local}")
            };
            let per_copy = entry.per_copy.get(ci);
            let item = match &entry.what {
                EntryWhat::Kind {
                    kind,
                    params_file,
                    file,
                } => {
                    let made = (ctx.file_kinds)(kind, file.as_ref(), &def.base_dir, &entry.loc)?;
                    if let (Some((_, path)), Some(f)) = (&made, file)
                        && !ctx.files.iter().any(|(_, p, _)| p == path)
                    {
                        ctx.files.push((kind.clone(), path.clone(), f.loc.clone()));
                    }
                    let kind = made.as_ref().map_or(kind.as_str(), |(name, _)| name.as_str());
                    let leaf = leaf_of(
                        ctx,
                        def,
                        entry,
                        kind,
                        params_file,
                        per_copy,
                        &path,
                        inherited,
                        *copy_index,
                    )?;
                    ctx.leaves.push(leaf);
                    Item::Leaf(path)
                }
                EntryWhat::Graph(graph) => {
                    let (sub_def, identity) = match &graph.value {
                        GraphRef::File(rel) => {
                            let sub_path = normalise(&def.base_dir.join(rel));
                            let identity = ctx.loader.identity(&sub_path);
                            if let Some(pos) = stack.iter().position(|(p, _)| *p == identity) {
                                let chain: Vec<String> = stack[pos..]
                                    .iter()
                                    .map(|(_, shown)| shown.clone())
                                    .chain([sub_path.display().to_string()])
                                    .collect();
                                return Err(Error::SubgraphCycle {
                                    loc,
                                    chain: chain.join(" → "),
                                });
                            }
                            let idx = ctx.sources.read(ctx.loader, &sub_path, Some(graph.loc.clone()))?;
                            (
                                read_def(&ctx.sources, idx)?,
                                Some((identity, sub_path.display().to_string())),
                            )
                        }
                        GraphRef::Def(d) => ((**d).clone(), None),
                    };
                    let sub_def = with_files(sub_def, entry, def, &path)?;
                    // Innermost overrides first: this entry's, its copy's, then the outer ones.
                    let mut mine = targeted_map(ctx, &entry.params, &loc, &path)?;
                    if let Some(pc) = per_copy {
                        mine.extend(targeted_map(ctx, pc, &loc, &path)?);
                    }
                    let mine_ids: Vec<(usize, Loc, String)> =
                        mine.iter().map(|t| (t.id, t.loc.clone(), t.pattern.clone())).collect();
                    mine.extend(inherited.iter().cloned());
                    let pushed = identity.is_some();
                    if let Some(id) = identity {
                        stack.push(id);
                    }
                    if depth + 1 > MAX_DEPTH {
                        return Err(Error::invalid(
                            Some(loc),
                            format!(
                                "subgraph `{path}`: subgraphs nest more than {MAX_DEPTH} deep here; is a file including a chain of others by mistake?"
                            ),
                        ));
                    }
                    let sub = flatten_def(ctx, &sub_def, &path, &mine, stack, *copy_index, depth + 1)?;
                    if pushed {
                        stack.pop();
                    }
                    for (id, loc, pattern) in mine_ids {
                        if !ctx.used[id] {
                            return Err(Error::UnknownName {
                                loc: Some(loc),
                                message: format!("override names no component `{pattern}` inside subgraph `{path}`"),
                            });
                        }
                    }
                    Item::Sub(Box::new(sub))
                }
            };
            scope.items.insert(local.clone(), item);
        }
    }

    // Connections, resolved in this scope.
    for c in &def.connections {
        let (text, loc) = (&c.value, &c.loc);
        let (from, to) = text.split_once("->").ok_or_else(|| {
            Error::invalid(
                Some(loc.clone()),
                format!("connection `{text}`: expected `component.output -> component.input`"),
            )
        })?;
        let (from, to) = (from.trim(), to.trim());
        for (f, t) in expand_wildcards(&scope, from, to, loc, text)? {
            let src_ref = resolve_output(&scope, &f, loc).map_err(|e| in_connection(e, text))?;
            for dst in resolve_inputs(&scope, &t, loc).map_err(|e| in_connection(e, text))? {
                ctx.conns.push(Conn {
                    from: src_ref.clone(),
                    to: dst,
                    text: text.clone(),
                    loc: loc.clone(),
                });
            }
        }
    }
    Ok(scope)
}

fn in_connection(e: Error, conn: &str) -> Error {
    match e {
        Error::UnknownName { loc, message } => Error::UnknownName {
            loc,
            message: format!("connection {conn}: {message}"),
        },
        other => other,
    }
}

fn check_name(name: &str, loc: &Loc) -> Result<(), Error> {
    let ok = !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if ok {
        Ok(())
    } else {
        Err(Error::invalid(
            Some(loc.clone()),
            format!(
                "component name `{name}`: use letters, digits, `_` and `-` only (`/`, `.` and `*` separate paths, ports and patterns)"
            ),
        ))
    }
}

/// Expands a connection with `*`:
/// - a `*` in the first component name of the destination fans a source out over
///   the matching components (`"truth.y -> sensor*.truth"`), or pairs copies when the
///   source has one too (`"uav*.position -> gps*.truth"`: `uav2` with `gps2`);
/// - a `*` in the first component name of the source, with one anywhere in the
///   destination, pairs each matching source with the destination named by what
///   the `*` stood for (`"uav*.position -> planner.position*"`: `uav2.position` into
///   `planner.position2`).
fn expand_wildcards(
    scope: &Scope,
    from: &str,
    to: &str,
    loc: &Loc,
    text: &str,
) -> Result<Vec<(String, String)>, Error> {
    let head_of = |s: &str| s.split(['/', '.']).next().unwrap_or(s).to_string();
    let (from_head, to_head) = (head_of(from), head_of(to));
    let stars = |s: &str| s.matches('*').count();
    match (stars(from), stars(to)) {
        (0, 0) => return Ok(vec![(from.to_string(), to.to_string())]),
        (_, 0) => {
            return Err(Error::invalid(
                Some(loc.clone()),
                format!("connection `{text}`: a `*` in the source needs one in the destination too"),
            ));
        }
        (a, b) if a > 1 || b > 1 => {
            return Err(Error::invalid(
                Some(loc.clone()),
                format!("connection `{text}`: use one `*` on each side"),
            ));
        }
        _ => {}
    }
    let mut out = Vec::new();
    if to_head.contains('*') {
        if stars(from) == 1 && !from_head.contains('*') {
            return Err(Error::invalid(
                Some(loc.clone()),
                format!("connection `{text}`: a `*` in the source goes in its first component name"),
            ));
        }
        let rest = &to[to_head.len()..];
        for name in scope.items.keys() {
            if let Some(cap) = capture(&to_head, name) {
                out.push((from.replacen('*', cap, 1), format!("{name}{rest}")));
            }
        }
        if out.is_empty() {
            return Err(Error::UnknownName {
                loc: Some(loc.clone()),
                message: format!("connection {text}: `{to_head}` matches no component"),
            });
        }
    } else {
        if !from_head.contains('*') {
            return Err(Error::invalid(
                Some(loc.clone()),
                format!(
                    "connection `{text}`: put the `*` in the first component name of the destination (fan out) or of the source (pair copies)"
                ),
            ));
        }
        let rest = &from[from_head.len()..];
        for name in scope.items.keys() {
            if let Some(cap) = capture(&from_head, name) {
                out.push((format!("{name}{rest}"), to.replacen('*', cap, 1)));
            }
        }
        if out.is_empty() {
            return Err(Error::UnknownName {
                loc: Some(loc.clone()),
                message: format!("connection {text}: `{from_head}` matches no component"),
            });
        }
    }
    Ok(out)
}

/// Splits `a/b.port` into (["a", "b"], "port").
fn split_ref<'r>(r: &'r str, loc: &Loc) -> Result<(Vec<&'r str>, &'r str), Error> {
    let (path, port) = r.split_once('.').ok_or_else(|| {
        Error::invalid(
            Some(loc.clone()),
            format!("`{r}` is not a port; write `component.port`"),
        )
    })?;
    Ok((path.split('/').collect(), port))
}

fn lookup<'s>(scope: &'s Scope, seg: &str, loc: &Loc) -> Result<&'s Item, Error> {
    scope.items.get(seg).ok_or_else(|| Error::UnknownName {
        loc: Some(loc.clone()),
        message: format!(
            "no component `{seg}`{}",
            did_you_mean(&closest(seg, scope.items.keys().map(String::as_str)))
        ),
    })
}

/// Which side of a connection a name is resolved for.
#[derive(Clone, Copy, PartialEq)]
enum Side {
    Output,
    Input,
}

fn resolve_output(scope: &Scope, r: &str, loc: &Loc) -> Result<PortRef, Error> {
    // An exposed output names exactly one inner output, so this gives one port.
    let mut v = resolve(scope, r, loc, Side::Output)?;
    Ok(v.swap_remove(0))
}

fn resolve_inputs(scope: &Scope, r: &str, loc: &Loc) -> Result<Vec<PortRef>, Error> {
    resolve(scope, r, loc, Side::Input)
}

/// Resolves `a/b.port` in `scope` to leaf ports, through the exposed ports of subgraphs.
fn resolve(scope: &Scope, r: &str, loc: &Loc, side: Side) -> Result<Vec<PortRef>, Error> {
    let (segs, port) = split_ref(r, loc)?;
    let mut s = scope;
    for (i, seg) in segs.iter().enumerate() {
        match lookup(s, seg, loc)? {
            Item::Leaf(path) if i + 1 == segs.len() => {
                return Ok(vec![PortRef {
                    path: path.clone(),
                    port: port.to_string(),
                }]);
            }
            Item::Leaf(path) => {
                return Err(Error::UnknownName {
                    loc: Some(loc.clone()),
                    message: format!("`{path}` is a component, not a subgraph"),
                });
            }
            Item::Sub(sub) if i + 1 == segs.len() => {
                let (inner, names, what): (Option<Vec<&Located<String>>>, Vec<&str>, &str) = match side {
                    Side::Output => (
                        sub.exposed_out.get(port).map(|t| vec![t]),
                        sub.exposed_out.keys().map(String::as_str).collect(),
                        "output",
                    ),
                    Side::Input => (
                        sub.exposed_in.get(port).map(|v| v.iter().collect()),
                        sub.exposed_in.keys().map(String::as_str).collect(),
                        "input",
                    ),
                };
                let inner = inner.ok_or_else(|| Error::UnknownName {
                    loc: Some(loc.clone()),
                    message: format!(
                        "subgraph `{seg}` exposes no {what} `{port}`{}",
                        did_you_mean(&closest(port, names))
                    ),
                })?;
                let mut out = Vec::new();
                for t in inner {
                    out.extend(resolve(sub, &t.value, &t.loc, side)?);
                }
                return Ok(out);
            }
            Item::Sub(sub) => s = sub,
        }
    }
    unreachable!("split_ref gives at least one segment")
}

/// A subgraph's `params: {"inner/path.param": value}` as targeted overrides.
fn targeted_map(ctx: &mut Ctx, raw: &ParamSrc, entry_loc: &Loc, prefix: &str) -> Result<Vec<Targeted>, Error> {
    let split = params::split(&raw.text).map_err(|e| Error::Syntax {
        loc: loc_or(&ctx.sources, &raw.origin.shifted(e.offset), entry_loc),
        message: e.message,
    })?;
    if split.open != '{' && !split.entries.is_empty() {
        return Err(Error::Syntax {
            loc: loc_or(&ctx.sources, &raw.origin, entry_loc),
            message: "overrides of a subgraph are a map of quoted keys: `{\"component.parameter\": value}`".into(),
        });
    }
    let mut out = Vec::new();
    for e in split.entries {
        let loc = loc_or(&ctx.sources, &raw.origin.shifted(e.key_start), entry_loc);
        let (path, key) = e.key.split_once('.').ok_or_else(|| {
            Error::invalid(
                Some(loc.clone()),
                format!(
                    "override `{}`: expected `component.parameter` (e.g. `airframe.mass_kg`)",
                    e.key
                ),
            )
        })?;
        let id = ctx.used.len();
        ctx.used.push(false);
        out.push(Targeted {
            pattern: format!("{prefix}/{path}"),
            ov: Override {
                key: key.split('.').map(str::to_string).collect(),
                key_origin: raw.origin.shifted(e.key_start),
                value: e.value.to_string(),
                origin: raw.origin.shifted(e.value_start),
            },
            loc,
            id,
        });
    }
    Ok(out)
}

/// The place of `origin`, or `fallback` for generated text.
fn loc_or(sources: &Sources, origin: &Origin, fallback: &Loc) -> Loc {
    if *origin == Origin::Generated {
        fallback.clone()
    } else {
        sources.loc_of(origin)
    }
}

/// The overrides of one RON struct of parameters, each keeping its place. A value
/// that is itself an anonymous struct, `vertical: (derivative_gain: 0.0)`, sets
/// only the fields it names (as `vertical.derivative_gain` would); anything else,
/// a named struct or enum variant such as `cut: Distance(25.0)`, a tuple, a list,
/// replaces the whole value.
fn overrides_of(sources: &Sources, src: &ParamSrc, fallback: &Loc) -> Result<Vec<Override>, Error> {
    let split = params::split(&src.text).map_err(|e| Error::Syntax {
        loc: loc_or(sources, &src.origin.shifted(e.offset), fallback),
        message: e.message,
    })?;
    let mut out = Vec::new();
    for e in &split.entries {
        nested_overrides(
            src,
            vec![e.key.to_string()],
            e.key_start,
            e.value,
            e.value_start,
            &mut out,
        );
    }
    Ok(out)
}

/// One entry's overrides: the fields of an anonymous struct one by one, else itself.
fn nested_overrides(
    src: &ParamSrc,
    key: Vec<String>,
    key_start: usize,
    value: &str,
    value_start: usize,
    out: &mut Vec<Override>,
) {
    if value.trim_start().starts_with('(')
        && let Ok(inner) = params::split(value)
        && inner.name.is_none()
        && inner.open == '('
        && !inner.entries.is_empty()
    {
        for e in &inner.entries {
            let mut k = key.clone();
            k.push(e.key.to_string());
            nested_overrides(
                src,
                k,
                value_start + e.key_start,
                e.value,
                value_start + e.value_start,
                out,
            );
        }
        return;
    }
    out.push(Override {
        key,
        key_origin: src.origin.shifted(key_start),
        value: value.to_string(),
        origin: src.origin.shifted(value_start),
    });
}

/// A leaf: its merged parameters and the rate an override gave it (`rate_hz`).
#[expect(clippy::too_many_arguments, reason = "all layers of a leaf's parameters")]
fn leaf_of(
    ctx: &mut Ctx,
    def: &GraphDef,
    entry: &EntryDef,
    kind: &str,
    params_file: &[Located<String>],
    per_copy: Option<&ParamSrc>,
    path: &str,
    inherited: &[Targeted],
    index: Option<usize>,
) -> Result<Leaf, Error> {
    let loc = &entry.loc;
    // Layer 0: the kind's defaults (complete), or nothing for an unknown kind.
    let (base, base_origin) = match (ctx.defaults)(kind) {
        Some(text) => (
            text,
            Origin::Defaults {
                kind: kind.to_string(),
                offset: 0,
            },
        ),
        None => ("()".to_string(), Origin::Generated),
    };
    let mut overrides: Vec<Override> = Vec::new();
    // Layer 1: the parameter files, in order.
    for pf in params_file {
        overrides.extend(params_file_layer(ctx, def, pf, &base, loc)?);
    }
    // Layers 2 and 3: the entry's own params, then its copy's.
    for src in std::iter::once(&entry.params).chain(per_copy) {
        overrides.extend(overrides_of(&ctx.sources, src, loc)?);
    }
    // Layer 4: enclosing subgraphs' overrides (innermost first) and `--set` (last).
    // The key `rate_hz` sets the component's rate rather than a parameter.
    let mut rate = entry.rate_hz;
    let mut rate_loc = None;
    let mut from_outside = Vec::new();
    for t in inherited {
        if path_matches(&t.pattern, path) {
            ctx.used[t.id] = true;
            from_outside.push((t.ov.key.join("."), t.ov.value.clone()));
            if t.ov.key == ["rate_hz"] {
                rate = Some(parse_rate(t, path)?);
                rate_loc = Some(t.loc.clone());
            } else {
                overrides.push(t.ov.clone());
            }
        }
    }
    let layers = Layers {
        base,
        base_origin,
        overrides,
    };
    let params = layers.merge().map_err(|(origin, message)| Error::BadParameter {
        loc: loc_or(&ctx.sources, &origin, loc),
        component: path.to_string(),
        message,
    })?;
    Ok(Leaf {
        path: path.to_string(),
        kind: kind.to_string(),
        rate_hz: rate,
        rate_loc,
        params,
        layers,
        inherited: from_outside,
        loc: loc.clone(),
        index,
        base_dir: def.base_dir.clone(),
    })
}

/// A subgraph with the named files its include replaces (`files: {"vehicle": …}`),
/// each resolved against the including graph's folder.
fn with_files(mut sub: GraphDef, entry: &EntryDef, def: &GraphDef, path: &str) -> Result<GraphDef, Error> {
    for (name, f) in &entry.files {
        if !sub.files.contains_key(name) {
            let declared: Vec<&str> = sub.files.keys().map(String::as_str).collect();
            return Err(Error::UnknownName {
                loc: Some(f.loc.clone()),
                message: format!(
                    "subgraph `{path}` names no file `{name}` in its `files`{}",
                    if declared.is_empty() {
                        "; it names none".to_string()
                    } else {
                        format!("; it names: {}", declared.join(", "))
                    }
                ),
            });
        }
        sub.replaced_files
            .insert(name.clone(), normalise(&def.base_dir.join(&f.value)));
    }
    Ok(sub)
}

/// One `params_file` entry (`PATH[#SECTION][ -> FIELD]`, see
/// [`super::file::ParamsFiles`]) as overrides on the kind's defaults `base`.
fn params_file_layer(
    ctx: &mut Ctx,
    def: &GraphDef,
    pf: &Located<String>,
    base: &str,
    entry_loc: &Loc,
) -> Result<Vec<Override>, Error> {
    let bad = |message: String| Error::invalid(Some(pf.loc.clone()), message);
    let (spec, field) = match pf.value.split_once("->") {
        Some((s, f)) => (s.trim(), Some(f.trim())),
        None => (pf.value.trim(), None),
    };
    let (file, section) = match spec.split_once('#') {
        Some((f, s)) => (f.trim(), Some(s.trim())),
        None => (spec, None),
    };
    let path = match file.strip_prefix('@') {
        Some(name) => {
            let Some(f) = def.files.get(name) else {
                let declared: Vec<&str> = def.files.keys().map(String::as_str).collect();
                return Err(Error::UnknownName {
                    loc: Some(pf.loc.clone()),
                    message: format!(
                        "params_file `{}`: this graph names no file `{name}`; {}",
                        pf.value,
                        if declared.is_empty() {
                            "declare it in the graph's `files: {\"name\": \"path.ron\"}`".to_string()
                        } else {
                            format!("its `files` name: {}", declared.join(", "))
                        }
                    ),
                });
            };
            def.replaced_files
                .get(name)
                .cloned()
                .unwrap_or_else(|| def.base_dir.join(&f.value))
        }
        None => def.base_dir.join(file),
    };
    let idx = ctx.sources.read(ctx.loader, &path, Some(pf.loc.clone()))?;
    let text = ctx.sources.files[idx].text.clone();
    let whole = ParamSrc {
        text: text.clone(),
        origin: Origin::File { file: idx, offset: 0 },
    };
    let src = match section {
        None => whole,
        Some(name) => {
            let Some(e) = params::find_entry(&text, name) else {
                let split = params::split(&text).map_err(|e| Error::Syntax {
                    loc: ctx.sources.loc_of(&whole.origin.shifted(e.offset)),
                    message: e.message,
                })?;
                let have: Vec<&str> = split.entries.iter().map(|e| e.key).collect();
                return Err(bad(format!(
                    "params_file `{}`: {} has no section `{name}`{}; its sections: {}",
                    pf.value,
                    path.display(),
                    did_you_mean(&closest(name, have.iter().copied())),
                    have.join(", ")
                )));
            };
            ParamSrc {
                text: e.value.to_string(),
                origin: Origin::File {
                    file: idx,
                    offset: e.value_start,
                },
            }
        }
    };
    let mut out = overrides_of(&ctx.sources, &src, entry_loc)?;
    if let Some(field) = field {
        // The fields the kind's parameter `field` has: only those are taken.
        let fields: Vec<String> = params::split(base)
            .ok()
            .and_then(|b| b.entries.iter().find(|e| e.key == field).map(|e| e.value.to_string()))
            .and_then(|v| {
                params::split(&v)
                    .ok()
                    .map(|s| s.entries.iter().map(|e| e.key.to_string()).collect())
            })
            .unwrap_or_default();
        if fields.is_empty() && base.trim() == "()" {
            // An unknown kind: its own error comes when it is built.
        } else if fields.is_empty() {
            return Err(bad(format!(
                "params_file `{}`: the component has no struct parameter `{field}` to apply it to",
                pf.value
            )));
        }
        if !fields.is_empty() {
            out.retain(|o| o.key.first().is_some_and(|k| fields.contains(k)));
        }
        if out.is_empty() {
            return Err(bad(format!(
                "params_file `{}`: none of its fields is a field of `{field}` ({})",
                pf.value,
                fields.join(", ")
            )));
        }
        for o in &mut out {
            o.key.insert(0, field.to_string());
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn captures_and_paths() {
        assert_eq!(capture("uav*", "uav12"), Some("12"));
        assert_eq!(capture("uav*", "gps1"), None);
        assert!(path_matches("uav*/airframe", "uav3/airframe"));
        assert!(path_matches("uav*/a*", "uav3/airframe"));
        assert!(!path_matches("uav*/airframe", "uav3/gps"));
    }
}

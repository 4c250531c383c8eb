//! FMU export: a graph, or one component or subgraph in it, as an FMI 2.0 or 3.0
//! co-simulation FMU.
//!
//! The archive holds
//! - `modelDescription.xml`, written from the part's ports (inputs, outputs) and
//!   every parameter of its components (from their schemas: type, unit, range,
//!   description, the value the part was exported with), with `UnitDefinitions` for
//!   every unit, the capability flags that are true and no others, and a guid or
//!   instantiation token that is the SHA-256 of everything else in the archive;
//! - `binaries/<platform>/<modelIdentifier>.so`: the FMU runtime library
//!   (`shipland-fmu-runtime`), which loads the part on the driver API of
//!   [`shipland_framework::exec::Simulation`] and steps it;
//! - `resources/model/…`: the graph and parameter files the part reads, in their
//!   folders relative to one another, `resources/plugins/…` the plugin libraries it
//!   names, and `resources/shipland.ron` ([`manifest::Manifest`]) saying how to load it.
//!
//! The same graph, part, options and runtime library give the same archive bytes:
//! entries in a fixed order, dated 1980-01-01, with fixed modes.
//!
//! # What a part is, and how it steps
//! `--part uav` names a subgraph entry (its exposed inputs and outputs become the
//! FMU's) or a component (every input and output). The part is loaded alone with
//! its place as prefix, the graph's seed and base step and the overrides the graph
//! around it applied, so it is the same model as inside its graph and draws the same
//! random numbers. Without a part the whole graph is exported; its exposed outputs,
//! or when it has none every signal it records, are the outputs.
//!
//! `doStep(t, h)` takes h / base step steps (h must be a whole number of base steps)
//! with the inputs as last set, then runs the output pass at the new time: the
//! outputs read after a doStep are those of the part at t + h from the inputs set
//! before it. An output that depends on an input within a step inside the part
//! (feedthrough) therefore sees that input one communication step late, as with any
//! co-simulation FMU; parts without feedthrough from inputs to outputs (the UAV)
//! step exactly as in their graph.

#![expect(
    clippy::result_large_err,
    reason = "the framework's Error carries its places by value; an export builds one at most"
)]

pub mod manifest;

use crate::md::FmiVersion;
use manifest::{Manifest, Param, Port, Target, Ty, Var};
use shipland_framework::Error;
use shipland_framework::graph::build::{LoadOptions, Model, StopChoice, build_with, load, load_flat};
use shipland_framework::graph::file::GraphFile;
use shipland_framework::registry::Registry;
use shipland_framework::schema::ParamType;
use shipland_framework::unit::{BASE, Unit};
use shipland_framework::value::{Value, ValueType};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What to export, and how.
#[derive(Clone, Debug)]
pub struct ExportOptions {
    /// A component or subgraph of the graph (`uav`, `uav/airframe`); `None` for all.
    pub part: Option<String>,
    pub fmi: FmiVersion,
    /// The FMU runtime library to pack as the binary.
    pub runtime: PathBuf,
    /// The model identifier (and binary name); from the part's name when `None`.
    pub model_identifier: Option<String>,
}

/// The runtime library's file name (`libshipland_fmu.so`).
pub fn runtime_file_name() -> String {
    format!(
        "{}shipland_fmu{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    )
}

/// The FMI platform folder of this machine (`linux64` / `x86_64-linux`).
pub fn platform(version: FmiVersion) -> Result<&'static str, String> {
    use std::env::consts::{ARCH, OS};
    Ok(match (version, ARCH, OS) {
        (FmiVersion::V2, "x86_64", "linux") => "linux64",
        (FmiVersion::V2, "x86_64", "macos") => "darwin64",
        (FmiVersion::V2, "x86_64", "windows") => "win64",
        (FmiVersion::V3, "x86_64", "linux") => "x86_64-linux",
        (FmiVersion::V3, "aarch64", "linux") => "aarch64-linux",
        (FmiVersion::V3, "x86_64", "macos") => "x86_64-darwin",
        (FmiVersion::V3, "aarch64", "macos") => "aarch64-darwin",
        (FmiVersion::V3, "x86_64", "windows") => "x86_64-windows",
        _ => return Err(format!("FMI {version} names no platform folder for {ARCH}-{OS}")),
    })
}

fn invalid(message: impl Into<String>) -> Error {
    Error::invalid(None, message.into())
}

/// The part: the file to load, where it sat, the overrides from around it.
struct Part {
    file: PathBuf,
    /// A graph text made for a single component (then `file` is its name under the graph's folder).
    synthetic: Option<String>,
    prefix: Option<String>,
    sets: Vec<String>,
    name: String,
    /// Units of the exposed inputs of a component alone.
    input_units: BTreeMap<String, String>,
}

/// Finds the file of subgraph entry `path` (`uav`, `a/b`) starting from `graph`.
fn subgraph_file(graph: &Path, path: &str, model: &Model) -> Result<Option<PathBuf>, Error> {
    let mut file = graph.to_path_buf();
    for seg in path.split('/') {
        let text = model
            .sources
            .files
            .iter()
            .find(|f| f.path == file)
            .map(|f| f.text.clone())
            .ok_or_else(|| invalid(format!("{}: not among the files the graph read", file.display())))?;
        let g: GraphFile = shipland_framework::graph::file::ron_options()
            .from_str(&text)
            .map_err(|e| invalid(format!("{}: {e}", file.display())))?;
        let Some(entry) = g.components.iter().find(|e| e.name == seg) else {
            return Ok(None);
        };
        let Some(sub) = &entry.graph else {
            return Ok(None);
        };
        file = shipland_framework::graph::loader::normalise(&file.parent().unwrap_or(Path::new("")).join(sub));
    }
    Ok(Some(file))
}

fn find_part(graph: &Path, whole: &Model, part: Option<&str>) -> Result<Part, Error> {
    let Some(p) = part.map(|p| p.trim_matches('/')) else {
        let name = whole.name.clone();
        return Ok(Part {
            file: graph.to_path_buf(),
            synthetic: None,
            prefix: None,
            sets: Vec::new(),
            name,
            input_units: BTreeMap::new(),
        });
    };
    let under = format!("{p}/");
    let inherited = |b: &shipland_framework::graph::build::Block| {
        b.inherited
            .iter()
            .map(|(k, v)| format!("{}.{k}={v}", b.path))
            .collect::<Vec<_>>()
    };
    let leaf_name = p.rsplit('/').next().unwrap_or(p).to_string();
    if let Some(b) = whole.blocks.iter().find(|b| b.path == p) {
        // One component: a graph of it alone, every port exposed.
        let inputs: Vec<String> = b
            .decl
            .inputs
            .iter()
            .map(|i| format!("\"{0}\": [\"{leaf_name}.{0}\"]", i.port.name))
            .collect();
        let outputs: Vec<String> = b
            .decl
            .outputs
            .iter()
            .map(|o| format!("\"{0}\": \"{leaf_name}.{0}\"", o.name))
            .collect();
        let params = if b.params.trim().is_empty() {
            "()".to_string()
        } else {
            b.params.trim().to_string()
        };
        // Units that follow the wiring: those the component had in its graph.
        let input_units = b
            .decl
            .inputs
            .iter()
            .filter(|i| i.port.unit.variable().is_none())
            .map(|i| (i.port.name.clone(), i.port.unit.to_string()))
            .collect();
        let text = format!(
            "// The component `{p}` of {graph}, alone, exported as an FMU by shipland.\nGraph(\n    name: \"{leaf_name}\",\n    components: [\n        (name: \"{leaf_name}\", kind: \"{kind}\", rate_hz: {rate:?}, params: {params}),\n    ],\n    inputs: {{ {inputs} }},\n    outputs: {{ {outputs} }},\n)\n",
            graph = graph
                .file_name()
                .map_or(String::new(), |n| n.to_string_lossy().into_owned()),
            kind = b.kind,
            rate = 1e9 / b.rate.period_ns() as f64,
            inputs = inputs.join(", "),
            outputs = outputs.join(", "),
        );
        let parent = p.rsplit_once('/').map(|(a, _)| a.to_string());
        return Ok(Part {
            file: graph.with_file_name(format!("{leaf_name}.part.ron")),
            synthetic: Some(text),
            prefix: parent,
            sets: Vec::new(),
            name: leaf_name,
            input_units,
        });
    }
    if !whole.blocks.iter().any(|b| b.path.starts_with(&under)) {
        let mut names: Vec<String> = whole.blocks.iter().map(|b| b.path.clone()).collect();
        for b in &whole.blocks {
            let mut s = b.path.as_str();
            while let Some((a, _)) = s.rsplit_once('/') {
                names.push(a.to_string());
                s = a;
            }
        }
        names.sort();
        names.dedup();
        return Err(invalid(format!(
            "--part {p}: the graph has no component or subgraph `{p}`{}",
            shipland_framework::registry::did_you_mean(&shipland_framework::registry::closest(
                p,
                names.iter().map(String::as_str)
            ))
        )));
    }
    let file = subgraph_file(graph, p, whole)?.ok_or_else(|| {
        invalid(format!(
            "--part {p}: `{p}` is made by `count` copies or nested inside one; export the subgraph file itself"
        ))
    })?;
    Ok(Part {
        file,
        synthetic: None,
        prefix: Some(p.to_string()),
        sets: whole
            .blocks
            .iter()
            .filter(|b| b.path.starts_with(&under))
            .flat_map(inherited)
            .collect(),
        name: leaf_name,
        input_units: BTreeMap::new(),
    })
}

/// A port as variables: itself, or each field of a message (`name.field`, the
/// field's index), with its type, unit and start value.
fn fields_of(
    name: &str,
    ty: &ValueType,
    unit: &str,
    start: &Value,
) -> Vec<(Option<usize>, String, ValueType, String, Value)> {
    match ty {
        ValueType::Message(m) => m
            .fields
            .iter()
            .enumerate()
            .map(|(k, f)| {
                let start = match start {
                    Value::Message(v) => v.get(k).cloned().unwrap_or_else(|| f.ty.zero()),
                    _ => f.ty.zero(),
                };
                (
                    Some(k),
                    format!("{name}.{}", f.name),
                    f.ty.clone(),
                    f.unit.to_string(),
                    start,
                )
            })
            .collect(),
        _ => vec![(None, name.to_string(), ty.clone(), unit.to_string(), start.clone())],
    }
}

/// A port's FMI type and length.
fn port_ty(name: &str, ty: &ValueType) -> Result<(Ty, usize, Option<String>), Error> {
    Ok(match ty {
        ValueType::F64 => (Ty::Float64, 1, None),
        ValueType::I64 => (Ty::Int64, 1, None),
        ValueType::Bool => (Ty::Bool, 1, None),
        ValueType::Vec3 => (Ty::Float64, 3, Some("Vec3".into())),
        ValueType::Array(n) => (Ty::Float64, *n, Some(format!("Array({n})"))),
        other => {
            return Err(invalid(format!(
                "port `{name}` carries {other}, which an exported FMU cannot carry yet (numbers, booleans, Vec3, arrays and messages of them can); leave it out of the part"
            )));
        }
    })
}

/// The value of `key` (`a` or `a.b`) in a parameter text `(a: 1, b: (c: 2))`.
fn lookup(text: &str, key: &str) -> Option<String> {
    let (first, rest) = match key.split_once('.') {
        Some((a, b)) => (a, Some(b)),
        None => (key, None),
    };
    let split = shipland_framework::graph::params::split(text).ok()?;
    let e = split.entries.iter().find(|e| e.key == first)?;
    match rest {
        None => Some(e.value.trim().to_string()),
        Some(r) => {
            let v = e.value.trim();
            let inner = &v[v.find('(')?..];
            lookup(inner, r)
        }
    }
}

/// Parameter `field` of component `component`, named `name` in the FMU.
fn param_of(name: String, component: &str, field: &shipland_framework::schema::ParamField, merged: &str) -> Param {
    let start = lookup(merged, &field.name)
        .or_else(|| field.default.clone())
        .unwrap_or_default();
    let (ty, len, ron) = match &field.ty {
        ParamType::Real => (Ty::Float64, 1, false),
        ParamType::Integer => (Ty::Int64, 1, false),
        ParamType::Bool => (Ty::Bool, 1, false),
        ParamType::Text => (Ty::String, 1, false),
        ParamType::Reals(n) => (Ty::Float64, *n, false),
        _ => (Ty::String, 1, true),
    };
    // Numbers as FMI writes them (RON allows `1_000.5`, FMI's xs:double does not).
    let real = |t: &str| ron::from_str::<f64>(t.trim()).ok().map(num);
    let start = match &field.ty {
        ParamType::Real => real(&start).unwrap_or(start),
        ParamType::Integer => ron::from_str::<i64>(start.trim()).map_or(start, |x| x.to_string()),
        ParamType::Reals(_) => {
            let t = start.trim();
            let (open, close) = if t.starts_with('[') { ('[', ']') } else { ('(', ')') };
            let inner = t.trim_start_matches(['(', '[']).trim_end_matches([')', ']']);
            let xs: Option<Vec<String>> = inner.split(',').filter(|x| !x.trim().is_empty()).map(real).collect();
            xs.map_or(start.clone(), |xs| format!("{open}{}{close}", xs.join(", ")))
        }
        _ => start,
    };
    let brackets = if start.trim_start().starts_with('[') {
        ('[', ']')
    } else {
        ('(', ')')
    };
    Param {
        name,
        component: component.to_string(),
        key: field.name.clone(),
        ty,
        len,
        ron,
        brackets,
        start,
        unit: field.unit.clone().filter(|u| u != "1"),
        description: field.description.lines().next().unwrap_or("").trim().to_string(),
    }
}

/// Exports per `opts`; gives the archive's bytes.
pub fn export(graph: &Path, registry: &Registry, opts: &ExportOptions) -> Result<Vec<u8>, Error> {
    let whole = load(
        graph,
        registry,
        &LoadOptions {
            stop: StopChoice::None,
            ..LoadOptions::default()
        },
    )?;
    let part = find_part(graph, &whole, opts.part.as_deref())?;
    let mut load_opts = LoadOptions {
        seed: Some(whole.seed),
        base_step_ns: Some(whole.base_ns),
        stop: StopChoice::None,
        prefix: part.prefix.clone(),
        sets: part.sets.clone(),
        input_units: part.input_units.clone(),
        ..LoadOptions::default()
    };
    let mut memory = None;
    if let Some(text) = &part.synthetic {
        let mut m = whole.memory_loader(&shipland_framework::graph::loader::FileLoader)?;
        m.insert(&part.file, text.as_bytes().to_vec());
        let m: std::sync::Arc<dyn shipland_framework::graph::loader::Loader> = std::sync::Arc::new(m);
        memory = Some(m.clone());
        load_opts.loader = Some(m);
    }
    // Read once: the plugins it names give the kinds' schemas, then it is built.
    let flat = load_flat(&part.file, registry, &load_opts)?;
    let kinds = registry.with_plugins(&flat.plugins)?;
    let model = build_with(flat, registry, &load_opts)?;

    // Ports: one variable per port, or per field of a message port (`port.field`).
    let mut inputs = Vec::new();
    for i in &model.inputs {
        let consumers: Vec<String> = i
            .consumers
            .iter()
            .map(|&(b, k)| {
                let blk = &model.blocks[b];
                format!("{}.{}", blk.path, blk.decl.inputs[k].port.name)
            })
            .collect();
        let description = i
            .consumers
            .first()
            .map(|&(b, k)| model.blocks[b].decl.inputs[k].port.description.clone())
            .unwrap_or_default();
        let description = if description.is_empty() {
            format!("feeds {}", consumers.join(", "))
        } else {
            description
        };
        for (field, name, ty, unit, start) in fields_of(&i.name, &i.ty, &i.unit.to_string(), &model.initial[i.slot]) {
            let (ty, len, shape) = port_ty(&name, &ty)?;
            inputs.push((
                Port {
                    description: match field {
                        Some(_) => format!("{description}: its field {}", name.rsplit('.').next().unwrap_or("")),
                        None => description.clone(),
                    },
                    name,
                    source: i.name.clone(),
                    ty,
                    len,
                    shape,
                    unit,
                    field,
                },
                start,
            ));
        }
    }
    let mut outputs = Vec::new();
    let signal_port = |name: &str, source: &str, s: usize| -> Result<Vec<Port>, Error> {
        let info = &model.signals[s];
        let blk = &model.blocks[info.block];
        let description = blk.decl.outputs[info.port].description.clone();
        let zero = info.ty.zero();
        fields_of(name, &info.ty, &info.unit.to_string(), &zero)
            .into_iter()
            .map(|(field, name, ty, unit, _)| {
                let (ty, len, shape) = port_ty(&name, &ty)?;
                Ok(Port {
                    description: match field {
                        Some(_) => format!("{description}: its field {}", name.rsplit('.').next().unwrap_or("")),
                        None => description.clone(),
                    },
                    name,
                    source: source.to_string(),
                    ty,
                    len,
                    shape,
                    unit,
                    field,
                })
            })
            .collect()
    };
    if model.outputs.is_empty() {
        let mut seen = BTreeSet::new();
        for g in &model.record {
            for &s in &g.signals {
                if seen.insert(s) {
                    let n = model.signals[s].name.clone();
                    outputs.extend(signal_port(&n, &n, s)?);
                }
            }
        }
    } else {
        for o in &model.outputs {
            // A component's output named as one of its inputs (`n_z` in and out): `n_z_out`.
            let name = if inputs.iter().any(|(p, _)| p.name == o.name) {
                format!("{}_out", o.name)
            } else {
                o.name.clone()
            };
            outputs.extend(signal_port(&name, &o.name, o.signal)?);
        }
    }
    if inputs.is_empty() && outputs.is_empty() {
        return Err(invalid(
            "the part has no inputs and no outputs (a closed graph records nothing): expose ports, record signals, or choose a part with --part",
        ));
    }

    // Parameters: every field of every component's schema.
    let mut params = Vec::new();
    for b in &model.blocks {
        let Some(k) = kinds.get(&b.kind) else { continue };
        let schema = k
            .schema()
            .map_err(|e| invalid(format!("component {}: its parameters have no schema: {e}", b.path)))?;
        // Named as inside the part: `airframe.mass_kg` in `uav`, `mass_kg` for a component.
        let rel = match (&part.synthetic, &part.prefix) {
            (Some(_), _) => None,
            (None, Some(p)) => Some(b.path.strip_prefix(&format!("{p}/")).unwrap_or(&b.path).to_string()),
            (None, None) => Some(b.path.clone()),
        };
        for f in &schema.fields {
            let name = match &rel {
                Some(r) => format!("{r}.{}", f.name),
                None => f.name.clone(),
            };
            params.push(param_of(name, &b.path, f, &b.params));
        }
    }
    let mut names = BTreeSet::new();
    for n in inputs
        .iter()
        .map(|(p, _)| &p.name)
        .chain(outputs.iter().map(|p| &p.name))
    {
        if !names.insert(n.clone()) {
            return Err(invalid(format!("two ports are both named `{n}`")));
        }
    }
    for p in &mut params {
        // A parameter named as a port (the path follower's `cut`, in and out): named
        // after its component, `guidance.cut`.
        if names.contains(&p.name) {
            p.name = format!("{}.{}", part.name, p.name);
        }
        if !names.insert(p.name.clone()) {
            return Err(invalid(format!(
                "parameter `{}` has the name of a port; rename the port",
                p.name
            )));
        }
    }

    // Can it save its state?
    let sim = shipland_framework::exec::Simulation::new(model);
    let can_state = sim.save_state().err().map(|e| e.to_string());
    let model = sim.model();

    // Files: graph and parameter files under one root; plugins apart.
    let mut files: BTreeMap<String, Vec<u8>> = BTreeMap::new();
    let mut texts: Vec<(PathBuf, Vec<u8>)> = model
        .sources
        .files
        .iter()
        .map(|f| (abs(&f.path), f.text.as_bytes().to_vec()))
        .collect();
    if let Some(m) = &memory
        && let Ok(b) = m.read(&part.file, shipland_framework::graph::loader::MAX_DATA_BYTES)
    {
        texts.retain(|(p, _)| *p != abs(&part.file));
        texts.push((abs(&part.file), b.to_vec()));
    }
    let mut plugins = Vec::new();
    for f in &model.files {
        let name = f
            .path
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned());
        if name.ends_with(std::env::consts::DLL_SUFFIX) {
            let bytes = std::fs::read(&f.path).map_err(|e| invalid(format!("plugin {}: {e}", f.path.display())))?;
            plugins.push((name, bytes));
        } else if name.ends_with(".fmu") {
            return Err(invalid(format!(
                "the part imports the FMU {}; an exported FMU cannot hold an imported one yet: export the part around it",
                f.path.display()
            )));
        } else {
            let bytes = std::fs::read(&f.path).map_err(|e| invalid(format!("{}: {e}", f.path.display())))?;
            texts.push((abs(&f.path), bytes));
        }
    }
    let root = common_root(texts.iter().map(|(p, _)| p.as_path()));
    for (p, b) in texts {
        let rel = p.strip_prefix(&root).unwrap_or(&p).to_string_lossy().replace('\\', "/");
        files.insert(format!("resources/model/{rel}"), b);
    }
    for (name, b) in plugins {
        files.insert(format!("resources/plugins/{name}"), b);
    }
    let graph_rel = abs(&part.file)
        .strip_prefix(&root)
        .map(|p| p.to_string_lossy().replace('\\', "/"))
        .map_err(|_| invalid("the part's file is outside the files' common folder"))?;

    let model_identifier = match &opts.model_identifier {
        Some(m) => m.clone(),
        None => identifier(&part.name),
    };
    // Value references: 0 is time (FMI 3.0), then inputs, outputs, parameters.
    let mut vars = vec![];
    let mut vr = 1u32;
    let v2 = opts.fmi == FmiVersion::V2;
    let mut add = |target: Target, len: usize, vars: &mut Vec<Var>| {
        if v2 && len > 1 {
            for k in 0..len {
                vars.push(Var {
                    vr,
                    target,
                    element: Some(k),
                });
                vr += 1;
            }
        } else {
            vars.push(Var {
                vr,
                target,
                element: None,
            });
            vr += 1;
        }
    };
    if !v2 {
        vars.push(Var {
            vr: 0,
            target: Target::Time,
            element: None,
        });
    }
    for (i, (p, _)) in inputs.iter().enumerate() {
        add(Target::Input(i), p.len, &mut vars);
    }
    for (i, p) in outputs.iter().enumerate() {
        add(Target::Output(i), p.len, &mut vars);
    }
    for (i, p) in params.iter().enumerate() {
        add(Target::Param(i), p.len, &mut vars);
    }
    let mut manifest = Manifest {
        shipland: env!("CARGO_PKG_VERSION").to_string(),
        fmi: if v2 { 2 } else { 3 },
        model_identifier: model_identifier.clone(),
        token: String::new(),
        what: {
            let file = graph
                .file_name()
                .map_or(String::new(), |n| n.to_string_lossy().into_owned());
            match (&opts.part, &part.synthetic) {
                (None, _) => format!("the graph {file}"),
                (Some(p), Some(_)) => format!("the component {p} of {file}"),
                (Some(p), None) => format!("the subgraph {p} of {file}"),
            }
        },
        graph: graph_rel,
        prefix: part.prefix.clone(),
        seed: model.seed,
        base_step_ns: model.base_ns,
        sets: part.sets.clone(),
        input_units: part.input_units.clone(),
        inputs: inputs.iter().map(|(p, _)| p.clone()).collect(),
        outputs: outputs.clone(),
        params,
        vars,
    };
    let runtime = std::fs::read(&opts.runtime).map_err(|e| {
        invalid(format!(
            "the FMU runtime library {} cannot be read ({e}): build it with `cargo build --release -p shipland-fmu-runtime`",
            opts.runtime.display()
        ))
    })?;
    let bin = format!(
        "binaries/{}/{model_identifier}{}",
        platform(opts.fmi).map_err(invalid)?,
        std::env::consts::DLL_SUFFIX
    );
    files.insert(bin, runtime);

    // The token: SHA-256 of the description written with an empty token, and of every file.
    let starts: Vec<Value> = inputs.iter().map(|(_, v)| v.clone()).collect();
    let description = |m: &Manifest| model_description(m, model, &starts, can_state.is_none(), &part.name);
    let mut h = sha2::Sha256::new();
    use sha2::Digest;
    h.update(description(&manifest).as_bytes());
    for (n, b) in &files {
        h.update(n.as_bytes());
        h.update((b.len() as u64).to_le_bytes());
        h.update(b);
    }
    let d = h.finalize();
    let hex = shipland_framework::state::hex(&d);
    manifest.token = format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    );
    files.insert("modelDescription.xml".into(), description(&manifest).into_bytes());
    let man = ron::ser::to_string_pretty(&manifest, ron::ser::PrettyConfig::default())
        .map_err(|e| invalid(format!("the manifest: {e}")))?;
    files.insert(format!("resources/{}", manifest::FILE), man.into_bytes());
    if let Some(reason) = &can_state {
        files.insert(
            "documentation/state.txt".into(),
            format!("This FMU cannot save its state: {reason}\n").into_bytes(),
        );
    }
    zip_files(&files)
}

fn abs(p: &Path) -> PathBuf {
    let p = if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_default().join(p)
    };
    shipland_framework::graph::loader::normalise(&p)
}

fn common_root<'a>(paths: impl Iterator<Item = &'a Path>) -> PathBuf {
    let mut root: Option<PathBuf> = None;
    for p in paths {
        let dir = p.parent().unwrap_or(Path::new("/")).to_path_buf();
        root = Some(match root {
            None => dir,
            Some(r) => {
                let mut out = PathBuf::new();
                for (a, b) in r.components().zip(dir.components()) {
                    if a != b {
                        break;
                    }
                    out.push(a);
                }
                out
            }
        });
    }
    root.unwrap_or_default()
}

/// A C identifier from a name (`silver_fox_uav`).
fn identifier(name: &str) -> String {
    let mut s: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert(0, '_');
    }
    s
}

fn xml_escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            c if (c as u32) < 0x20 && c != '\n' && c != '\t' => o.push(' '),
            c => o.push(c),
        }
    }
    o
}

/// `f64` as FMI writes it: shortest round-trip text.
fn num(x: f64) -> String {
    format!("{x:?}")
}

/// The start values of a parameter, one text per element, from its RON start.
pub fn param_numbers(p: &Param) -> Vec<String> {
    let t = p.start.trim();
    match p.ty {
        Ty::Float64 if p.len > 1 => t
            .trim_start_matches(['(', '['])
            .trim_end_matches([')', ']'])
            .split(',')
            .map(|x| x.trim().to_string())
            .filter(|x| !x.is_empty())
            .collect(),
        _ => vec![t.to_string()],
    }
}

fn unit_definitions(units: &BTreeSet<String>) -> String {
    let mut s = String::new();
    if units.is_empty() {
        return s;
    }
    s.push_str("  <UnitDefinitions>\n");
    for u in units {
        let Ok(parsed) = Unit::parse(u) else { continue };
        let Some(def) = parsed.def() else { continue };
        let mut attrs = String::new();
        for (b, e) in BASE.iter().zip(def.dim.0) {
            if e != 0 {
                let _ = write!(attrs, " {b}=\"{e}\"");
            }
        }
        if def.factor != 1.0 {
            let _ = write!(attrs, " factor=\"{}\"", num(def.factor));
        }
        if def.offset != 0.0 {
            let _ = write!(attrs, " offset=\"{}\"", num(def.offset));
        }
        let _ = writeln!(s, "    <Unit name=\"{}\"><BaseUnit{attrs}/></Unit>", xml_escape(u));
    }
    s.push_str("  </UnitDefinitions>\n");
    s
}

fn model_description(m: &Manifest, model: &Model, input_starts: &[Value], can_state: bool, name: &str) -> String {
    let v2 = m.fmi == 2;
    let mut units = BTreeSet::new();
    for p in m.inputs.iter().chain(&m.outputs) {
        if p.unit != "1" {
            units.insert(p.unit.clone());
        }
    }
    for p in &m.params {
        if let Some(u) = &p.unit {
            units.insert(u.clone());
        }
    }
    let step = model.base_ns as f64 / 1e9;
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let desc = format!(
        "{name}, exported by shipland {} ({}; base step {} s)",
        m.shipland,
        m.prefix.as_ref().map_or("the whole graph".to_string(), |p| format!(
            "the part `{p}` of its graph"
        )),
        num(step)
    );
    let id = xml_escape(&m.model_identifier);
    let flags = if can_state {
        if v2 {
            " canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\""
        } else {
            " canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\""
        }
    } else {
        ""
    };
    if v2 {
        let _ = writeln!(
            s,
            "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{}\" guid=\"{}\" description=\"{}\" generationTool=\"shipland\" variableNamingConvention=\"flat\" numberOfEventIndicators=\"0\">",
            xml_escape(name),
            m.token,
            xml_escape(&desc)
        );
        let _ = writeln!(
            s,
            "  <CoSimulation modelIdentifier=\"{id}\" canHandleVariableCommunicationStepSize=\"true\"{flags}/>"
        );
    } else {
        let _ = writeln!(
            s,
            "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"{}\" instantiationToken=\"{}\" description=\"{}\" generationTool=\"shipland\" variableNamingConvention=\"flat\">",
            xml_escape(name),
            m.token,
            xml_escape(&desc)
        );
        let _ = writeln!(
            s,
            "  <CoSimulation modelIdentifier=\"{id}\" canHandleVariableCommunicationStepSize=\"true\" fixedInternalStepSize=\"{}\"{flags}/>",
            num(step)
        );
    }
    s.push_str(&unit_definitions(&units));
    s.push_str("  <LogCategories>\n");
    for c in ["logStatusWarning", "logStatusError", "logEvents"] {
        let _ = writeln!(s, "    <Category name=\"{c}\"/>");
    }
    s.push_str("  </LogCategories>\n");
    let _ = writeln!(
        s,
        "  <DefaultExperiment startTime=\"0.0\"{} stepSize=\"{}\"/>",
        model
            .stop_time
            .map_or(String::new(), |t| format!(" stopTime=\"{}\"", num(t.0 as f64 / 1e9))),
        num(step)
    );
    s.push_str("  <ModelVariables>\n");
    let mut index = BTreeMap::new(); // FMI 2.0: vr → 1-based index in ModelVariables
    for (i, v) in m.vars.iter().enumerate() {
        index.insert(v.vr, i + 1);
        s.push_str(&variable(m, v, input_starts));
    }
    s.push_str("  </ModelVariables>\n");
    s.push_str("  <ModelStructure>\n");
    let outs: Vec<&Var> = m
        .vars
        .iter()
        .filter(|v| matches!(v.target, Target::Output(_)))
        .collect();
    if v2 {
        if !outs.is_empty() {
            s.push_str("    <Outputs>\n");
            for v in &outs {
                let _ = writeln!(s, "      <Unknown index=\"{}\" dependencies=\"\"/>", index[&v.vr]);
            }
            s.push_str("    </Outputs>\n");
            s.push_str("    <InitialUnknowns>\n");
            for v in &outs {
                let _ = writeln!(s, "      <Unknown index=\"{}\"/>", index[&v.vr]);
            }
            s.push_str("    </InitialUnknowns>\n");
        }
    } else {
        for v in &outs {
            let _ = writeln!(s, "    <Output valueReference=\"{}\" dependencies=\"\"/>", v.vr);
        }
        for v in &outs {
            let _ = writeln!(s, "    <InitialUnknown valueReference=\"{}\"/>", v.vr);
        }
    }
    s.push_str("  </ModelStructure>\n");
    s.push_str("</fmiModelDescription>\n");
    s
}

fn start_numbers(v: &Value) -> Vec<String> {
    match v {
        Value::F64(x) => vec![num(*x)],
        Value::I64(x) => vec![x.to_string()],
        Value::Bool(b) => vec![b.to_string()],
        Value::Vec3(a) => a.iter().map(|x| num(*x)).collect(),
        Value::Array(a) => a.iter().map(|x| num(*x)).collect(),
        _ => vec![],
    }
}

/// A variable's name, type, length, shape, unit, description, causality and start values.
type VarFacts<'a> = (
    String,
    Ty,
    usize,
    Option<String>,
    Option<String>,
    String,
    &'a str,
    Option<Vec<String>>,
);

fn variable(m: &Manifest, v: &Var, input_starts: &[Value]) -> String {
    let v2 = m.fmi == 2;
    let mut s = String::new();
    let (name, ty, len, shape, unit, description, causality, start): VarFacts = match v.target {
        Target::Time => {
            let _ = writeln!(
                s,
                "    <Float64 name=\"time\" valueReference=\"0\" causality=\"independent\" variability=\"continuous\" description=\"simulation time\"/>"
            );
            return s;
        }
        Target::Input(i) => {
            let p = &m.inputs[i];
            (
                p.name.clone(),
                p.ty,
                p.len,
                p.shape.clone(),
                Some(p.unit.clone()),
                p.description.clone(),
                "input",
                Some(start_numbers(&input_starts[i])),
            )
        }
        Target::Output(i) => {
            let p = &m.outputs[i];
            (
                p.name.clone(),
                p.ty,
                p.len,
                p.shape.clone(),
                Some(p.unit.clone()),
                p.description.clone(),
                "output",
                None,
            )
        }
        Target::Param(i) => {
            let p = &m.params[i];
            let start = match p.ty {
                Ty::String => {
                    let t = p.start.trim();
                    // A string parameter's start is the string; a RON value's is its text.
                    let text = if p.ron {
                        t.to_string()
                    } else {
                        ron::from_str::<String>(t).unwrap_or_else(|_| t.to_string())
                    };
                    vec![text]
                }
                _ => param_numbers(p),
            };
            (
                p.name.clone(),
                p.ty,
                p.len,
                (p.len > 1).then(|| format!("Array({})", p.len)),
                p.unit.clone(),
                if p.ron {
                    format!("{} (RON text)", p.description)
                } else {
                    p.description.clone()
                },
                "parameter",
                Some(start),
            )
        }
    };
    let unit = unit.filter(|u| u != "1");
    let variability = match (causality, ty) {
        ("parameter", _) => "fixed",
        (_, Ty::Float64) => "continuous",
        _ => "discrete",
    };
    let initial = match causality {
        "parameter" => " initial=\"exact\"",
        _ => "",
    };
    let fix = |x: &str| -> String {
        if ty == Ty::Bool {
            match x {
                "true" | "1" => "true".into(),
                _ => "false".into(),
            }
        } else {
            x.to_string()
        }
    };
    let annotation = |v2: bool, shape: &Option<String>| -> String {
        match shape {
            Some(t) if v2 => format!(
                "<Annotations><Tool name=\"{}\"><Port type=\"{t}\"/></Tool></Annotations>",
                crate::ANNOTATION
            ),
            Some(t) => format!(
                "<Annotations><Annotation type=\"{}\"><Port type=\"{t}\"/></Annotation></Annotations>",
                crate::ANNOTATION
            ),
            None => String::new(),
        }
    };
    if v2 {
        let ty2 = match ty {
            Ty::Float64 => "Real",
            Ty::Int64 => "Integer",
            Ty::Bool => "Boolean",
            Ty::String => "String",
        };
        let k = v.element;
        let vname = match k {
            Some(k) => format!("{name}[{}]", k + 1),
            None => name.clone(),
        };
        let start_attr = start
            .as_ref()
            .and_then(|st| st.get(k.unwrap_or(0)).cloned())
            .map_or(String::new(), |x| format!(" start=\"{}\"", xml_escape(&fix(&x))));
        let unit_attr = match (&unit, ty) {
            (Some(u), Ty::Float64) => format!(" unit=\"{}\"", xml_escape(u)),
            _ => String::new(),
        };
        let _ = writeln!(
            s,
            "    <ScalarVariable name=\"{}\" valueReference=\"{}\" causality=\"{causality}\" variability=\"{variability}\"{initial} description=\"{}\"><{ty2}{unit_attr}{start_attr}/>{}</ScalarVariable>",
            xml_escape(&vname),
            v.vr,
            xml_escape(&description),
            if k.is_some() {
                annotation(true, &shape)
            } else {
                String::new()
            }
        );
    } else {
        let ty3 = match ty {
            Ty::Float64 => "Float64",
            Ty::Int64 => "Int64",
            Ty::Bool => "Boolean",
            Ty::String => "String",
        };
        let unit_attr = match (&unit, ty) {
            (Some(u), Ty::Float64) => format!(" unit=\"{}\"", xml_escape(u)),
            _ => String::new(),
        };
        let (start_attr, start_child) = match (&start, ty) {
            (Some(st), Ty::String) => (String::new(), format!("<Start value=\"{}\"/>", xml_escape(&st[0]))),
            (Some(st), _) => (
                format!(" start=\"{}\"", st.iter().map(|x| fix(x)).collect::<Vec<_>>().join(" ")),
                String::new(),
            ),
            (None, _) => (String::new(), String::new()),
        };
        let dims = if len > 1 {
            format!("<Dimension start=\"{len}\"/>")
        } else {
            String::new()
        };
        let body = format!("{}{dims}{start_child}", annotation(false, &shape));
        let head = format!(
            "    <{ty3} name=\"{}\" valueReference=\"{}\" causality=\"{causality}\" variability=\"{variability}\"{initial} description=\"{}\"{unit_attr}{start_attr}",
            xml_escape(&name),
            v.vr,
            xml_escape(&description)
        );
        if body.is_empty() {
            let _ = writeln!(s, "{head}/>");
        } else {
            let _ = writeln!(s, "{head}>{body}</{ty3}>");
        }
    }
    s
}

fn zip_files(files: &BTreeMap<String, Vec<u8>>) -> Result<Vec<u8>, Error> {
    use std::io::Write;
    let mut out = std::io::Cursor::new(Vec::new());
    {
        let mut w = zip::ZipWriter::new(&mut out);
        // modelDescription.xml first, then the rest in name order.
        let mut names: Vec<&String> = files.keys().collect();
        names.sort_by_key(|n| (n.as_str() != "modelDescription.xml", n.as_str()));
        for n in names {
            let exec = n.starts_with("binaries/") || n.starts_with("resources/plugins/");
            let o = zip::write::SimpleFileOptions::default()
                .compression_method(zip::CompressionMethod::Deflated)
                .last_modified_time(zip::DateTime::default())
                .unix_permissions(if exec { 0o755 } else { 0o644 });
            w.start_file(n.as_str(), o).map_err(|e| invalid(format!("zip: {e}")))?;
            w.write_all(&files[n]).map_err(|e| invalid(format!("zip: {e}")))?;
        }
        w.finish().map_err(|e| invalid(format!("zip: {e}")))?;
    }
    Ok(out.into_inner())
}

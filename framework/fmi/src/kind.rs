//! An FMU as a component kind: its inputs and outputs become ports (typed, with units
//! from its `UnitDefinitions`), its parameters the kind's parameters (with their
//! start values as defaults and their `min`/`max` as ranges), its default step the
//! kind's default rate.
//!
//! # Timing
//! An imported co-simulation FMU is not feedthrough: at base step n its outputs are
//! those of its last `doStep` (after initialisation at t = 0). Its update at step n
//! sets its inputs to the values they hold at step n, then calls
//! `doStep(t_n, h)` with `t_n = n·period_ns / 10⁹` and `h = period_ns / 10⁹` (each
//! one IEEE division of integers, so every master that forms times this way passes
//! the FMU the same bits), then reads its outputs for step n + 1.

use crate::fmu::{Fmu, Instance, Scalars};
use crate::md::{Causality, FmiVersion, ModelDescription, VarType, Variability, Variable};
use shipland_framework::component::{
    AnyValue, Builder, Component, FinishCtx, InputPort, OutputCtx, OutputPort, StepError, UpdateCtx,
};
use shipland_framework::graph::build::ExternalFile;
use shipland_framework::registry::{KindError, KindFactory, ParamsError};
use shipland_framework::schema::{ParamField, ParamSchema, ParamType, Range};
use shipland_framework::state::StateError;
use shipland_framework::unit::Unit;
use shipland_framework::value::{Value, ValueType};
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::sync::Arc;

/// How a port maps to FMU variables.
#[derive(Clone, Debug)]
struct PortMap {
    name: String,
    ty: ValueType,
    unit: String,
    description: String,
    /// (type, value reference, values) of each variable, in the port's order.
    vars: Vec<(VarType, u32, usize)>,
    start: Value,
}

/// A parameter of the FMU.
#[derive(Clone, Debug)]
struct Param {
    name: String,
    var: Variable,
    ty: ParamType,
    default: String,
}

/// The kind made of one FMU file.
pub struct FmuKind {
    fmu: Arc<Fmu>,
    name: String,
    summary: String,
    inputs: Result<Vec<PortMap>, String>,
    outputs: Result<Vec<PortMap>, String>,
    params: Vec<Param>,
    schema: ParamSchema,
}

/// A variable's name as a port or parameter name: itself when it is an identifier,
/// else with every run of other characters made one `_` (`body.r[1]` → `body_r_1`).
pub fn port_name(name: &str) -> String {
    let mut out = String::new();
    let mut gap = false;
    for c in name.chars() {
        if c.is_ascii_alphanumeric() || c == '_' {
            if gap && !out.is_empty() {
                out.push('_');
            }
            gap = false;
            out.push(c);
        } else {
            gap = true;
        }
    }
    if out.starts_with(|c: char| c.is_ascii_digit()) || out.is_empty() {
        out.insert(0, 'v');
    }
    out
}

/// The project unit of variable `v`, or why it has none.
fn unit_of(md: &ModelDescription, v: &Variable, port: &str) -> Result<String, String> {
    let _ = port;
    let Some(name) = &v.unit else {
        // No unit declared: a pure number.
        return Ok("1".into());
    };
    let def = md.units.get(name);
    let ours = Unit::parse(name).ok().filter(|u| u.def().is_some());
    match (ours, def) {
        (Some(u), Some(d)) => {
            let o = u.def().ok_or("unreachable")?;
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0);
            if o.dim.0 == d.base && close(o.factor, d.factor) && close(o.offset, d.offset) {
                Ok(u.as_str().to_string())
            } else {
                Err(format!(
                    "variable `{}`: its unit `{name}` is defined at modelDescription.xml:{} as {}, but `{name}` is {}; the FMU's numbers would be read in the wrong unit: fix its UnitDefinitions, or name the unit otherwise",
                    v.name,
                    d.line,
                    show_def(d.factor, d.offset, d.base),
                    show_def(o.factor, o.offset, o.dim.0)
                ))
            }
        }
        (Some(u), None) => Ok(u.as_str().to_string()),
        (None, Some(d)) if d.factor == 1.0 && d.offset == 0.0 => {
            let text = base_text(d.base);
            Unit::parse(&text)
                .map(|u| u.as_str().to_string())
                .map_err(|e| format!("variable `{}`: unit `{name}` ({text}): {e}", v.name))
        }
        (None, Some(d)) => Err(format!(
            "variable `{}`: unit `{name}` ({}) has no equivalent among shipland's units; give the variable a unit shipland knows (`shipland kinds` lists units in its ports)",
            v.name,
            show_def(d.factor, d.offset, d.base)
        )),
        (None, None) => Err(format!(
            "variable `{}`: unit `{name}` is neither one shipland knows nor defined in the FMU's UnitDefinitions",
            v.name
        )),
    }
}

fn base_text(base: [i8; 8]) -> String {
    let parts: Vec<String> = shipland_framework::unit::BASE
        .iter()
        .zip(base)
        .filter(|(_, e)| *e != 0)
        .map(|(b, e)| if e == 1 { b.to_string() } else { format!("{b}{e}") })
        .collect();
    if parts.is_empty() { "1".into() } else { parts.join(".") }
}

fn show_def(factor: f64, offset: f64, base: [i8; 8]) -> String {
    let mut s = if factor == 1.0 {
        base_text(base)
    } else {
        format!("{factor}·{}", base_text(base))
    };
    if offset != 0.0 {
        s.push_str(&format!(" + {offset}"));
    }
    s
}

/// The start value of a port of type `ty` from variable starts.
fn start_of(ty: &ValueType, starts: &[Option<&str>]) -> Value {
    let nums: Vec<f64> = starts
        .iter()
        .flat_map(|s| {
            s.unwrap_or("0")
                .split_whitespace()
                .map(|t| t.parse::<f64>().unwrap_or(0.0))
                .collect::<Vec<_>>()
        })
        .collect();
    let first = || nums.first().copied().unwrap_or(0.0);
    let first_text = || starts.first().copied().flatten().unwrap_or("0").trim().to_string();
    match ty {
        ValueType::F64 => Value::F64(first()),
        ValueType::Vec3 => Value::Vec3([0, 1, 2].map(|i| nums.get(i).copied().unwrap_or(0.0))),
        ValueType::Array(n) => Value::Array((0..*n).map(|i| nums.get(i).copied().unwrap_or(0.0)).collect()),
        ValueType::I64 => Value::I64(first_text().parse().unwrap_or(0)),
        ValueType::Bool => Value::Bool(matches!(first_text().as_str(), "true" | "1")),
        t => t.zero(),
    }
}

/// The ports of one causality: FMI 3.0 arrays and (when shipland wrote the FMU) FMI
/// 2.0 indexed scalars `p[1]`, `p[2]`, `p[3]` become one port.
fn ports(md: &ModelDescription, causality: Causality) -> Result<Vec<PortMap>, String> {
    let mut out: Vec<PortMap> = Vec::new();
    let vars: Vec<&Variable> = md.variables.iter().filter(|v| v.causality == causality).collect();
    let mut i = 0;
    while i < vars.len() {
        let v = vars[i];
        let what = if causality == Causality::Input {
            "input"
        } else {
            "output"
        };
        if v.variable_dims.is_some() {
            return Err(format!(
                "{what} `{}` is an array sized by a structural parameter; shipland needs fixed sizes",
                v.name
            ));
        }
        let base_ty = match v.ty {
            t if t.is_float() => ValueType::F64,
            t if t.is_integer() => ValueType::I64,
            VarType::Boolean => ValueType::Bool,
            other => {
                return Err(format!(
                    "{what} `{}` is of type {:?}, which cannot be a port (shipland ports carry numbers and booleans): export the FMU without it, or as a parameter",
                    v.name, other
                ));
            }
        };
        // FMI 2.0 indexed scalars shipland exported from a Vec3 or array port.
        let group = v.shipland_type.as_deref().and_then(|t| {
            let base = v.name.strip_suffix("[1]")?;
            let n = if t == "Vec3" {
                3
            } else {
                t.strip_prefix("Array(")?.strip_suffix(')')?.parse().ok()?
            };
            let members: Vec<&Variable> = (0..n)
                .map_while(|k| {
                    vars.get(i + k)
                        .copied()
                        .filter(|m| m.name == format!("{base}[{}]", k + 1) && m.ty == v.ty)
                })
                .collect();
            (members.len() == n && md.version == FmiVersion::V2).then(|| (base.to_string(), t.to_string(), members))
        });
        let (name, ty, members): (String, ValueType, Vec<&Variable>) = match group {
            Some((base, t, members)) => (
                port_name(&base),
                if t == "Vec3" {
                    ValueType::Vec3
                } else {
                    ValueType::Array(members.len())
                },
                members,
            ),
            None if !v.dims.is_empty() => {
                if base_ty != ValueType::F64 {
                    return Err(format!(
                        "{what} `{}`: arrays of integers or booleans cannot be ports",
                        v.name
                    ));
                }
                let n = v.len();
                let ty = if v.shipland_type.as_deref() == Some("Vec3") && n == 3 {
                    ValueType::Vec3
                } else {
                    ValueType::Array(n)
                };
                (port_name(&v.name), ty, vec![v])
            }
            None => (port_name(&v.name), base_ty, vec![v]),
        };
        let unit = unit_of(md, v, &name)?;
        if out.iter().any(|p| p.name == name) {
            return Err(format!(
                "two {what}s are both named `{name}` as ports (names other than identifiers lose their other characters); rename one in the FMU"
            ));
        }
        let start = start_of(&ty, &members.iter().map(|m| m.start.as_deref()).collect::<Vec<_>>());
        out.push(PortMap {
            description: if v.description.is_empty() {
                format!("FMU variable `{}`", v.name)
            } else {
                format!("{} (FMU variable `{}`)", v.description, v.name)
            },
            vars: members
                .iter()
                .map(|m| (m.ty, m.value_reference, m.len().max(1)))
                .collect(),
            name,
            ty,
            unit,
            start,
        });
        i += members.len();
    }
    Ok(out)
}

/// The settable parameters: causality `parameter`, variability fixed or tunable.
fn params(md: &ModelDescription) -> Vec<Param> {
    md.variables
        .iter()
        .filter(|v| {
            v.causality == Causality::Parameter && matches!(v.variability, Variability::Fixed | Variability::Tunable)
        })
        .filter_map(|v| {
            let n = v.len().max(1);
            let (ty, default) = match v.ty {
                t if t.is_float() && v.dims.is_empty() => (ParamType::Real, ron_f64(v.start.as_deref().unwrap_or("0"))),
                t if t.is_float() => {
                    let vals: Vec<String> = v
                        .start
                        .as_deref()
                        .unwrap_or("")
                        .split_whitespace()
                        .map(ron_f64)
                        .chain(std::iter::repeat("0.0".to_string()))
                        .take(n)
                        .collect();
                    (ParamType::Reals(n), format!("[{}]", vals.join(", ")))
                }
                t if t.is_integer() && v.dims.is_empty() => {
                    (ParamType::Integer, v.start.as_deref().unwrap_or("0").trim().to_string())
                }
                VarType::Boolean if v.dims.is_empty() => (
                    ParamType::Bool,
                    matches!(v.start.as_deref().map(str::trim), Some("true" | "1")).to_string(),
                ),
                VarType::String if v.dims.is_empty() => {
                    (ParamType::Text, format!("{:?}", v.start.clone().unwrap_or_default()))
                }
                _ => return None,
            };
            Some(Param {
                name: port_name(&v.name),
                var: v.clone(),
                ty,
                default,
            })
        })
        .collect()
}

/// A number as RON text that reads back as a float (`2` → `2.0`).
fn ron_f64(t: &str) -> String {
    match t.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => {
            let s = format!("{x:?}");
            if s.contains(['.', 'e', 'E']) {
                s
            } else {
                format!("{s}.0")
            }
        }
        Ok(x) if x.is_nan() => "NaN".into(),
        Ok(x) if x > 0.0 => "inf".into(),
        Ok(_) => "-inf".into(),
        Err(_) => "0.0".into(),
    }
}

impl FmuKind {
    pub fn new(fmu: Arc<Fmu>) -> FmuKind {
        let md = &fmu.md;
        let params = params(md);
        let schema = ParamSchema {
            fields: params
                .iter()
                .map(|p| ParamField {
                    name: p.name.clone(),
                    ty: p.ty.clone(),
                    unit: p
                        .var
                        .unit
                        .clone()
                        .and_then(|u| unit_of(md, &p.var, &p.name).ok().or(Some(u))),
                    range: match (p.var.min, p.var.max) {
                        (None, None) => None,
                        (lo, hi) => Some(Range {
                            lo: lo.unwrap_or(f64::NEG_INFINITY),
                            lo_closed: lo.is_some(),
                            hi: hi.unwrap_or(f64::INFINITY),
                            hi_closed: hi.is_some(),
                        }),
                    },
                    default: Some(p.default.clone()),
                    description: if p.var.description.is_empty() {
                        format!("FMU variable `{}`", p.var.name)
                    } else {
                        format!("{} (FMU variable `{}`)", p.var.description, p.var.name)
                    },
                })
                .collect(),
        };
        FmuKind {
            name: format!("fmu:{}@{}", fmu.file_name, &fmu.sha256[..8]),
            summary: format!(
                "{} co-simulation FMU `{}` ({}){}",
                md.version,
                md.model_name,
                fmu.file_name,
                if md.description.is_empty() {
                    String::new()
                } else {
                    format!(": {}", md.description)
                }
            ),
            inputs: ports(md, Causality::Input),
            outputs: ports(md, Causality::Output),
            params,
            schema,
            fmu,
        }
    }

    /// What a graph importing the FMU gets, for `shipland fmu info`: the FMU, its
    /// capabilities, and what each variable became (port or parameter, type, unit).
    pub fn describe(&self) -> Vec<String> {
        let md = &self.fmu.md;
        let mut out = vec![
            format!("{}: {}", self.fmu.file_name, self.summary),
            format!("kind name in a run: {}", self.name),
            format!("token: {}", md.token),
        ];
        if let Some(cs) = &md.co_simulation {
            let yes = |b: bool| if b { "yes" } else { "no" };
            out.push(format!("model identifier: {}", cs.model_identifier));
            out.push(format!(
                "state: get and set {}, serialise {} (a checkpoint of a graph holding it {})",
                yes(cs.can_get_and_set_state),
                yes(cs.can_serialize_state),
                if cs.can_get_and_set_state && cs.can_serialize_state {
                    "works"
                } else {
                    "is refused"
                }
            ));
        }
        out.push(match md.default_step {
            Some(h) if h > 0.0 => format!("default step: {h} s (the component's rate unless the graph gives rate_hz)"),
            _ => "default step: none (the component runs at the base rate unless the graph gives rate_hz)".into(),
        });
        out.extend(self.mapping());
        out
    }

    /// The inputs: (port name, type, unit).
    pub fn input_ports(&self) -> Vec<(String, ValueType, String)> {
        match &self.inputs {
            Ok(ps) => ps
                .iter()
                .map(|p| (p.name.clone(), p.ty.clone(), p.unit.clone()))
                .collect(),
            Err(_) => Vec::new(),
        }
    }

    fn mapping(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (what, ports) in [("input", &self.inputs), ("output", &self.outputs)] {
            match ports {
                Ok(ps) => {
                    for p in ps {
                        out.push(format!("{what} {} {} [{}]: {}", p.name, p.ty, p.unit, p.description));
                    }
                }
                Err(e) => out.push(format!("{what}s: {e}")),
            }
        }
        for (p, f) in self.params.iter().zip(&self.schema.fields) {
            let unit = f.unit.as_ref().map_or(String::new(), |u| format!(" [{u}]"));
            let when = if p.var.variability == Variability::Tunable {
                "tunable"
            } else {
                "fixed"
            };
            out.push(format!(
                "parameter {} {}{unit} = {} ({when}): {}",
                p.name, p.ty, p.default, f.description
            ));
        }
        out
    }
}

/// (1-based line, column) of byte `offset` in `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before
        .rfind('\n')
        .map_or(before.chars().count(), |i| before[i + 1..].chars().count())
        + 1;
    (line, col)
}

fn params_error(text: &str, offset: usize, message: String, unknown: Option<(String, Vec<String>)>) -> KindError {
    let (line, col) = line_col(text, offset);
    KindError::Params(ParamsError {
        line,
        col,
        message,
        unknown,
        too_deep: false,
    })
}

/// A parameter's value, parsed.
enum ParamValue {
    Reals(Vec<f64>),
    Integer(i64),
    Bool(bool),
    Text(String),
}

impl FmuKind {
    fn parse(&self, text: &str) -> Result<Vec<(usize, ParamValue)>, KindError> {
        let split = shipland_framework::graph::params::split(text)
            .map_err(|e| params_error(text, e.offset, e.message, None))?;
        let mut out = Vec::new();
        for e in &split.entries {
            let Some(i) = self.params.iter().position(|p| p.name == e.key) else {
                return Err(params_error(
                    text,
                    e.key_start,
                    format!("no parameter `{}`", e.key),
                    Some((e.key.to_string(), self.params.iter().map(|p| p.name.clone()).collect())),
                ));
            };
            let opts = shipland_framework::graph::file::ron_options();
            let bad = |err: ron::error::SpannedError| params_error(text, e.value_start, err.code.to_string(), None);
            let v = match &self.params[i].ty {
                ParamType::Real => ParamValue::Reals(vec![opts.from_str::<f64>(e.value).map_err(bad)?]),
                ParamType::Reals(_) => ParamValue::Reals(opts.from_str::<Vec<f64>>(e.value).map_err(bad)?),
                ParamType::Integer => ParamValue::Integer(opts.from_str::<i64>(e.value).map_err(bad)?),
                ParamType::Bool => ParamValue::Bool(opts.from_str::<bool>(e.value).map_err(bad)?),
                _ => ParamValue::Text(opts.from_str::<String>(e.value).map_err(bad)?),
            };
            if let (ParamType::Reals(n), ParamValue::Reals(v)) = (&self.params[i].ty, &v)
                && v.len() != *n
            {
                return Err(KindError::Param {
                    parameter: e.key.to_string(),
                    message: format!("{} needs {n} numbers, got {}", e.key, v.len()),
                });
            }
            out.push((i, v));
        }
        // Ranges, as for every kind: the schema's rule and message.
        let floats: BTreeMap<String, f64> = out
            .iter()
            .filter_map(|(i, v)| match v {
                ParamValue::Reals(x) if x.len() == 1 => Some((self.params[*i].name.clone(), x[0])),
                _ => None,
            })
            .collect();
        self.schema.check(&floats).map_err(|r| KindError::Param {
            parameter: r.parameter,
            message: r.message,
        })?;
        Ok(out)
    }
}

impl KindFactory for FmuKind {
    fn name(&self) -> &str {
        &self.name
    }
    fn summary(&self) -> &str {
        &self.summary
    }
    fn default_params(&self) -> String {
        let fields: Vec<String> = self
            .params
            .iter()
            .map(|p| format!("{}: {}", p.name, p.default))
            .collect();
        format!("({})", fields.join(", "))
    }
    fn param_names(&self) -> Vec<String> {
        self.params.iter().map(|p| p.name.clone()).collect()
    }
    fn schema(&self) -> Result<ParamSchema, String> {
        Ok(self.schema.clone())
    }
    fn default_rate_hz(&self, _params: &str) -> Option<f64> {
        self.fmu
            .md
            .default_step
            .filter(|h| *h > 0.0 && h.is_finite())
            .map(|h| 1.0 / h)
    }
    fn origin(&self) -> String {
        format!("FMU {}", self.fmu.path.display())
    }
    fn build(&self, params: &str, b: &mut Builder) -> Result<Box<dyn Component>, KindError> {
        let values = self.parse(params)?;
        let inputs = self.inputs.clone().map_err(KindError::Invalid)?;
        let outputs = self.outputs.clone().map_err(KindError::Invalid)?;
        b.add_file(ExternalFile {
            path: self.fmu.path.clone(),
            sha256: self.fmu.sha256.clone(),
        });
        let fmu = &self.fmu.file_name;
        let in_ports: Vec<InputPort<AnyValue>> = inputs
            .iter()
            .map(|p| b.optional_input_of::<AnyValue>(&p.name, p.ty.clone(), &p.unit, &p.description, p.start.clone()))
            .collect();
        let out_ports: Vec<OutputPort<AnyValue>> = outputs
            .iter()
            .map(|p| b.output_of::<AnyValue>(&p.name, p.ty.clone(), &p.unit, &p.description))
            .collect();
        let fail = |m: String| KindError::Invalid(format!("FMU {fmu}: {m}"));
        let mut inst = Instance::new(self.fmu.clone(), b.path()).map_err(fail)?;
        // Parameters before initialisation, then the start time.
        for (i, v) in &values {
            let p = &self.params[*i];
            let vr = [p.var.value_reference];
            let r = match v {
                ParamValue::Reals(x) => inst.set(p.var.ty, &vr, &Scalars::F64(x.clone())),
                ParamValue::Integer(x) => inst.set(p.var.ty, &vr, &Scalars::I64(vec![*x])),
                ParamValue::Bool(x) => inst.set(p.var.ty, &vr, &Scalars::Bool(vec![*x])),
                ParamValue::Text(x) => inst.set_string(p.var.value_reference, x),
            };
            r.map_err(|m| fail(format!("setting parameter {}: {m}", p.name)))?;
        }
        inst.enter_initialisation(0.0).map_err(fail)?;
        inst.exit_initialisation().map_err(fail)?;
        let mut comp = FmuComponent {
            in_groups: groups(&inputs),
            out_groups: groups(&outputs),
            zeros: outputs.iter().map(|p| p.ty.zero()).collect(),
            inputs: inputs.into_iter().zip(in_ports).collect(),
            outputs: outputs.into_iter().zip(out_ports).collect(),
            h: b.rate().period_s(),
            file: fmu.clone(),
            inst: RefCell::new(inst),
        };
        comp.read_outputs().map_err(|e| fail(e.0))?;
        Ok(Box::new(comp))
    }
}

/// Values of one type, exchanged in one call.
struct Group {
    ty: VarType,
    vrs: Vec<u32>,
    buf: Scalars,
    /// For each value: (port, element).
    slots: Vec<(usize, usize)>,
}

fn groups(ports: &[PortMap]) -> Vec<Group> {
    let mut gs: Vec<Group> = Vec::new();
    for (pi, p) in ports.iter().enumerate() {
        let mut elem = 0;
        for &(ty, vr, n) in &p.vars {
            let g = match gs.iter().position(|g| g.ty == ty) {
                Some(i) => &mut gs[i],
                None => {
                    gs.push(Group {
                        ty,
                        vrs: Vec::new(),
                        buf: if ty.is_float() {
                            Scalars::F64(Vec::new())
                        } else if ty == VarType::Boolean {
                            Scalars::Bool(Vec::new())
                        } else {
                            Scalars::I64(Vec::new())
                        },
                        slots: Vec::new(),
                    });
                    gs.last_mut().unwrap_or_else(|| unreachable!())
                }
            };
            g.vrs.push(vr);
            for _ in 0..n {
                match &mut g.buf {
                    Scalars::F64(v) => v.push(0.0),
                    Scalars::I64(v) => v.push(0),
                    Scalars::Bool(v) => v.push(false),
                }
                g.slots.push((pi, elem));
                elem += 1;
            }
        }
    }
    gs
}

/// An instance of an FMU in a graph.
struct FmuComponent {
    inst: RefCell<Instance>,
    inputs: Vec<(PortMap, InputPort<AnyValue>)>,
    outputs: Vec<(PortMap, OutputPort<AnyValue>)>,
    in_groups: Vec<Group>,
    out_groups: Vec<Group>,
    /// Each output's zero value, the shape of its saved value.
    zeros: Vec<Value>,
    h: f64,
    file: String,
}

fn scalar_in(v: &Value, elem: usize) -> (f64, i64, bool) {
    match v {
        Value::F64(x) => (*x, 0, false),
        Value::Vec3(x) => (x[elem], 0, false),
        Value::Array(x) => (x.get(elem).copied().unwrap_or(0.0), 0, false),
        Value::I64(x) => (0.0, *x, false),
        Value::Bool(b) => (0.0, 0, *b),
        _ => (0.0, 0, false),
    }
}

/// Puts number `x` into element `e` of `d` (a value of the number's port).
#[inline]
fn put_f64(d: &mut Value, e: usize, x: f64) {
    match d {
        Value::F64(d) => *d = x,
        Value::Vec3(d) => d[e] = x,
        Value::Array(d) => {
            if d.len() <= e {
                d.resize(e + 1, 0.0);
            }
            d[e] = x;
        }
        _ => {}
    }
}

/// Puts scalar `k` of `buf` into element `e` of `d` (a value of the scalar's port).
fn put_scalar(d: &mut Value, e: usize, buf: &Scalars, k: usize) {
    match (d, buf) {
        (d, Scalars::F64(b)) => put_f64(d, e, b[k]),
        (Value::I64(x), Scalars::I64(b)) => *x = b[k],
        (Value::Bool(x), Scalars::Bool(b)) => *x = b[k],
        _ => {}
    }
}

impl FmuComponent {
    /// Reads the outputs of the last `doStep` into the groups' buffers, where the
    /// output pass takes them.
    fn read_outputs(&mut self) -> Result<(), StepError> {
        let inst = self.inst.get_mut();
        for g in &mut self.out_groups {
            inst.get(g.ty, &g.vrs, &mut g.buf)
                .map_err(|m| StepError(format!("FMU {}: {m}", self.file)))?;
        }
        Ok(())
    }

    /// The outputs of the last `doStep` as the ports' values (for a saved state).
    fn output_values(&self) -> Vec<Value> {
        let mut v = self.zeros.clone();
        for g in &self.out_groups {
            for (k, &(p, e)) in g.slots.iter().enumerate() {
                put_scalar(&mut v[p], e, &g.buf, k);
            }
        }
        v
    }

    fn drain_log(&self, mut log: impl FnMut(shipland_framework::component::LogLevel, String)) {
        for (level, m) in self.inst.borrow().take_log() {
            log(level, m);
        }
    }
}

impl Component for FmuComponent {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        for g in &self.out_groups {
            // Numbers, the common case, by a loop of their own (no match on the
            // buffer's type per number).
            if let Scalars::F64(b) = &g.buf {
                for (&x, &(p, e)) in b.iter().zip(&g.slots) {
                    put_f64(ctx.output_mut(self.outputs[p].1), e, x);
                }
                continue;
            }
            for (k, &(p, e)) in g.slots.iter().enumerate() {
                put_scalar(ctx.output_mut(self.outputs[p].1), e, &g.buf, k);
            }
        }
        self.drain_log(|l, m| ctx.log(l, m));
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        for g in &mut self.in_groups {
            if let Scalars::F64(b) = &mut g.buf {
                for (d, &(p, e)) in b.iter_mut().zip(&g.slots) {
                    *d = match ctx.input(self.inputs[p].1) {
                        Value::F64(x) => *x,
                        Value::Vec3(x) => x[e],
                        v => scalar_in(v, e).0,
                    };
                }
                continue;
            }
            for (k, &(p, e)) in g.slots.iter().enumerate() {
                let (f, i, b) = scalar_in(ctx.input(self.inputs[p].1), e);
                match &mut g.buf {
                    Scalars::F64(v) => v[k] = f,
                    Scalars::I64(v) => v[k] = i,
                    Scalars::Bool(v) => v[k] = b,
                }
            }
        }
        let t = ctx.time().as_secs_f64();
        let r = (|| -> Result<(), String> {
            let inst = self.inst.get_mut();
            for g in &self.in_groups {
                inst.set(g.ty, &g.vrs, &g.buf)?;
            }
            inst.do_step(t, self.h)
        })();
        self.drain_log(|l, m| ctx.log(l, m));
        r.map_err(|m| StepError(format!("FMU {}: {m}", self.file)))?;
        self.read_outputs()
    }

    fn finish(&mut self, ctx: &mut FinishCtx<'_>) {
        self.drain_log(|l, m| ctx.log(l, m));
    }

    fn save_state(&self, out: &mut Vec<u8>) -> Result<(), StateError> {
        let fmu = self
            .inst
            .borrow_mut()
            .save_state()
            .map_err(|m| StateError(format!("FMU {}: {m}", self.file)))?;
        shipland_framework::state::save(&(fmu, self.output_values()), out)
    }

    fn load_state(&mut self, bytes: &[u8]) -> Result<(), StateError> {
        let (fmu, cache): (Vec<u8>, Vec<Value>) = shipland_framework::state::load(bytes)?;
        if cache.len() != self.zeros.len() {
            return Err(StateError("the saved state holds another number of outputs".into()));
        }
        self.inst
            .get_mut()
            .load_state(&fmu)
            .map_err(|m| StateError(format!("FMU {}: {m}", self.file)))?;
        for g in &mut self.out_groups {
            for (k, &(p, e)) in g.slots.iter().enumerate() {
                let (f, i, b) = scalar_in(&cache[p], e);
                match &mut g.buf {
                    Scalars::F64(v) => v[k] = f,
                    Scalars::I64(v) => v[k] = i,
                    Scalars::Bool(v) => v[k] = b,
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variable_names_become_identifiers() {
        assert_eq!(port_name("u"), "u");
        assert_eq!(port_name("body.frame_a.r_0[1]"), "body_frame_a_r_0_1");
        assert_eq!(port_name("der(x)"), "der_x");
        assert_eq!(port_name("1st"), "v1st");
        assert_eq!(ron_f64("2"), "2.0");
        assert_eq!(ron_f64("1e-3"), "0.001");
        assert_eq!(line_col("(a: 1,\n b: x)", 11), (2, 5));
    }
}

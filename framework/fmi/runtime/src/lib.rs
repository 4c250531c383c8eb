//! The binary inside every FMU shipland exports (`libshipland_fmu.so`, packed as
//! `binaries/<platform>/<modelIdentifier>.so`): the FMI 2.0 ([`fmi2`]) and FMI 3.0
//! ([`fmi3`]) co-simulation functions over one [`Instance`] each.
//!
//! An instance reads `resources/shipland.ron` (see
//! [`shipland_fmi::export::manifest`]), keeps the parameters and inputs the importer
//! sets, and loads the part (`resources/model/…`, its plugins from
//! `resources/plugins/`) when initialisation ends, with the parameters changed from
//! their exported values as overrides. `doStep(t, h)` is `h / base step` base steps
//! of [`Simulation::advance`] followed by the output pass at t + h, whose outputs the
//! getters return (see [`shipland_fmi::export`] for what that means for timing).
//! Every call is guarded: a panic becomes an error of that call, logged.
//!
//! The kinds an exported model can use are the built-in ones and those of the
//! plugins it names (packed with it).

mod cabi;
pub mod fmi2;
pub mod fmi3;

use serde::{Deserialize, Serialize};
use shipland_fmi::export::manifest::{Manifest, Param, Target, Ty};
use shipland_framework::exec::{NoObserver, Simulation};
use shipland_framework::graph::build::{LoadOptions, StopChoice, load};
use shipland_framework::value::Value;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A call's status, numbered as both standards number them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

/// Where an instance is in the co-simulation state machine.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Mode {
    Instantiated,
    Initialization,
    Step,
    Terminated,
    /// After an error: only gets, state restore, reset and free.
    Error,
}

/// A parameter's value.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum PValue {
    Reals(Vec<f64>),
    Int(i64),
    Bool(bool),
    Text(String),
}

/// Where log lines go: (status, category, message).
pub type Sink = std::rc::Rc<dyn Fn(Status, &str, &str)>;

/// One instance of the exported model.
pub struct Instance {
    pub name: String,
    pub manifest: Manifest,
    resources: PathBuf,
    sink: Sink,
    pub logging_on: bool,
    params: Vec<PValue>,
    changed: Vec<bool>,
    changed_since_build: bool,
    inputs: Vec<Value>,
    /// The model, once initialisation built it; the outputs are read from it.
    sim: Option<Simulation>,
    /// The model's index of each input, the signal of each output.
    input_ix: Vec<usize>,
    output_sig: Vec<usize>,
    pub mode: Mode,
    /// Each value reference's variable and type (indexed by the reference).
    vars: Vec<Option<(shipland_fmi::export::manifest::Var, Ty)>>,
    scratch: [f64; 1],
    /// The last list of outputs read as numbers, resolved to (signal, element): a
    /// master asks for the same list at every step.
    get_plan: Option<GetPlan>,
    /// The last list of inputs set as numbers in step mode, when each is a number, a
    /// vector or one element of one: its references and each one's place (a master
    /// sets the same list at every step).
    set_plan: Option<(Vec<u32>, Vec<SetEntry>)>,
    /// Time of the last successful step's end, seconds.
    pub last_successful_time: f64,
}

/// What a saved FMU state holds.
#[derive(Serialize, Deserialize)]
struct Saved {
    token: String,
    sim: Vec<u8>,
    params: Vec<PValue>,
    changed: Vec<bool>,
    inputs: Vec<Value>,
    mode: Mode,
    last: f64,
}

const STATE_MAGIC: &[u8] = b"shipland-fmu-state 1\n";

fn parse_start(p: &Param) -> PValue {
    match p.ty {
        Ty::Float64 => PValue::Reals(
            shipland_fmi::export::param_numbers(p)
                .iter()
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect(),
        ),
        Ty::Int64 => PValue::Int(p.start.trim().parse().unwrap_or(0)),
        Ty::Bool => PValue::Bool(p.start.trim() == "true"),
        Ty::String if p.ron => PValue::Text(p.start.trim().to_string()),
        Ty::String => PValue::Text(ron::from_str::<String>(p.start.trim()).unwrap_or_else(|_| p.start.clone())),
    }
}

fn zero_of(ty: Ty, len: usize) -> Value {
    match (ty, len) {
        (Ty::Float64, 1) => Value::F64(0.0),
        (Ty::Float64, 3) => Value::Vec3([0.0; 3]),
        (Ty::Float64, n) => Value::Array(vec![0.0; n]),
        (Ty::Int64, _) => Value::I64(0),
        (Ty::Bool, _) => Value::Bool(false),
        (Ty::String, _) => Value::F64(0.0),
    }
}

/// The numbers of a value, flat (`scratch` holds those of an integer or a boolean).
fn flat<'a>(v: &'a Value, scratch: &'a mut [f64; 1]) -> &'a [f64] {
    match v {
        Value::F64(x) => std::slice::from_ref(x),
        Value::Vec3(a) => a,
        Value::Array(a) => a,
        Value::I64(x) => {
            scratch[0] = *x as f64;
            &scratch[..]
        }
        Value::Bool(b) => {
            scratch[0] = f64::from(u8::from(*b));
            &scratch[..]
        }
        _ => &[],
    }
}

/// The value a variable reads from its model's value: itself, or its message field.
fn field_of(v: &Value, field: Option<usize>) -> &Value {
    match (field, v) {
        (Some(k), Value::Message(fields)) => fields.get(k).unwrap_or(v),
        _ => v,
    }
}

/// The value of the model's input that manifest input `k` feeds: its own value, or
/// (a message field) the message of every field variable of that input.
fn model_input(ports: &[shipland_fmi::export::manifest::Port], values: &[Value], k: usize) -> Value {
    if ports[k].field.is_none() {
        return values[k].clone();
    }
    let mut fields: Vec<(usize, Value)> = ports
        .iter()
        .zip(values)
        .filter(|(p, _)| p.source == ports[k].source)
        .filter_map(|(p, v)| p.field.map(|f| (f, v.clone())))
        .collect();
    fields.sort_by_key(|(f, _)| *f);
    Value::Message(fields.into_iter().map(|(_, v)| v).collect())
}

/// Where a set value goes: the input's index, its element (none: the whole
/// input), and how many numbers it takes.
type SetEntry = (usize, Option<usize>, usize);

/// A list of value references (of one type), and each one's signal and element.
type GetPlan = (Vec<u32>, Ty, Vec<(usize, Option<usize>, Option<usize>)>);

/// Reads the outputs of `plan` (signal, message field, element) into `out`, which
/// must hold exactly their numbers; false (and `out` partly written) when it does
/// not, or a signal holds no number: the general path then says why.
fn read_plan(sim: &Simulation, plan: &[(usize, Option<usize>, Option<usize>)], out: &mut [f64]) -> bool {
    let mut at = 0;
    for &(sig, field, elem) in plan {
        let v = sim.read(sig);
        let v = if field.is_some() { field_of(v, field) } else { v };
        // The cases a step loop reads (a number, a vector, one element of one), each
        // written in place; anything else is refused, and the general path says why.
        let one = |x: f64, out: &mut [f64], at: &mut usize| match out.get_mut(*at) {
            Some(d) => {
                *d = x;
                *at += 1;
                true
            }
            None => false,
        };
        let ok = match (v, elem) {
            (Value::F64(x), None | Some(0)) => one(*x, out, &mut at),
            (Value::Vec3(a), Some(k)) if k < 3 => one(a[k], out, &mut at),
            (Value::Array(a), Some(k)) if k < a.len() => one(a[k], out, &mut at),
            (Value::Vec3(a), None) => match out.get_mut(at..at + 3) {
                Some(d) => {
                    d.copy_from_slice(a);
                    at += 3;
                    true
                }
                None => false,
            },
            (Value::Array(a), None) => match out.get_mut(at..at + a.len()) {
                Some(d) => {
                    d.copy_from_slice(a);
                    at += a.len();
                    true
                }
                None => false,
            },
            _ => false,
        };
        if !ok {
            return false;
        }
    }
    at == out.len()
}

impl Instance {
    /// Reads the manifest in `resources` and checks the token the importer gives.
    pub fn new(name: &str, token: &str, resources: &Path, sink: Sink, logging_on: bool) -> Result<Instance, String> {
        let path = resources.join(shipland_fmi::export::manifest::FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let manifest: Manifest = ron::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        if manifest.token != token {
            return Err(format!(
                "the token given, {token:?}, is not this FMU's ({:?}): the modelDescription.xml belongs to another FMU",
                manifest.token
            ));
        }
        let params: Vec<PValue> = manifest.params.iter().map(parse_start).collect();
        let inputs = manifest.inputs.iter().map(|p| zero_of(p.ty, p.len)).collect();
        let top = manifest.vars.iter().map(|v| v.vr as usize + 1).max().unwrap_or(0);
        let mut vars = vec![None; top];
        for v in &manifest.vars {
            let ty = match v.target {
                Target::Time => Ty::Float64,
                Target::Input(i) => manifest.inputs[i].ty,
                Target::Output(i) => manifest.outputs[i].ty,
                Target::Param(i) => manifest.params[i].ty,
            };
            vars[v.vr as usize] = Some((*v, ty));
        }
        Ok(Instance {
            name: name.to_string(),
            changed: vec![false; params.len()],
            changed_since_build: false,
            params,
            inputs,
            resources: resources.to_path_buf(),
            sink,
            logging_on,
            sim: None,
            input_ix: Vec::new(),
            output_sig: Vec::new(),
            mode: Mode::Instantiated,
            vars,
            scratch: [0.0],
            get_plan: None,
            set_plan: None,
            manifest,
            last_successful_time: 0.0,
        })
    }

    /// Logs a line (errors always, others when logging is on).
    pub fn log(&self, status: Status, message: &str) {
        if self.logging_on || status >= Status::Error {
            let category = match status {
                Status::Ok => "logEvents",
                Status::Warning | Status::Discard => "logStatusWarning",
                _ => "logStatusError",
            };
            (self.sink)(status, category, message);
        }
    }

    /// Loads the part with the parameters as set (again, if one changed since).
    fn build(&mut self) -> Result<(), String> {
        let m = &self.manifest;
        let mut sets = m.sets.clone();
        for (i, p) in m.params.iter().enumerate() {
            if self.changed[i] {
                sets.push(format!("{}.{}={}", p.component, p.key, ron_text(p, &self.params[i])));
            }
        }
        let mut reg = shipland_components::registry();
        reg.set_plugin_loader(Arc::new(shipland_plugin::host::Loader::with_search(vec![
            self.resources.join("plugins"),
        ])));
        reg.set_file_kind("fmu", Arc::new(shipland_fmi::FmuLoader));
        let model = load(
            &self.resources.join("model").join(&m.graph),
            &reg,
            &LoadOptions {
                seed: Some(m.seed),
                base_step_ns: Some(m.base_step_ns),
                stop: StopChoice::None,
                prefix: m.prefix.clone(),
                sets,
                input_units: m.input_units.clone(),
                ..LoadOptions::default()
            },
        )
        .map_err(|e| e.to_string())?;
        let mut input_ix = Vec::new();
        for p in &m.inputs {
            input_ix.push(
                model
                    .inputs
                    .iter()
                    .position(|i| i.name == p.source)
                    .ok_or_else(|| format!("the model has no input `{}`", p.source))?,
            );
        }
        let mut output_sig = Vec::new();
        for p in &m.outputs {
            let s = model
                .outputs
                .iter()
                .find(|o| o.name == p.source)
                .map(|o| o.signal)
                .or_else(|| model.signal(&p.source))
                .ok_or_else(|| format!("the model has no output `{}`", p.source))?;
            output_sig.push(s);
        }
        let mut sim = Simulation::new(model);
        for (k, &i) in input_ix.iter().enumerate() {
            let v = model_input(&self.manifest.inputs, &self.inputs, k);
            sim.set_input(i, &v).map_err(|e| e.to_string())?;
        }
        sim.output().map_err(|e| e.to_string())?;
        self.input_ix = input_ix;
        self.output_sig = output_sig;
        self.sim = Some(sim);
        self.get_plan = None;
        self.set_plan = None;
        self.changed_since_build = false;
        Ok(())
    }

    /// The model, built if it is not yet (or a parameter changed since, before stepping).
    fn ensure_built(&mut self) -> Result<(), String> {
        if self.sim.is_none() || (self.changed_since_build && self.mode != Mode::Step) {
            self.build()?;
        }
        Ok(())
    }

    pub fn enter_initialization(&mut self, start_time: f64) -> Result<(), String> {
        if self.mode != Mode::Instantiated {
            return Err(format!(
                "initialisation must start right after instantiation, not in {:?} mode",
                self.mode
            ));
        }
        if start_time != 0.0 {
            return Err(format!(
                "the start time is {start_time} s; a shipland model starts at 0 s (shift the master's time instead)"
            ));
        }
        self.mode = Mode::Initialization;
        Ok(())
    }

    pub fn exit_initialization(&mut self) -> Result<(), String> {
        if self.mode != Mode::Initialization {
            return Err(format!("not in initialisation mode but {:?}", self.mode));
        }
        self.ensure_built()?;
        self.mode = Mode::Step;
        Ok(())
    }

    /// One communication step from `t` of `h` seconds.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<Status, String> {
        if self.mode != Mode::Step {
            return Err(format!(
                "doStep is allowed in step mode only, not in {:?} mode",
                self.mode
            ));
        }
        let base = self.manifest.base_step_ns as f64;
        let sim = self.sim.as_mut().ok_or("the model is not built")?;
        let now = sim.time().0 as f64 / 1e9;
        if (t - now).abs() > 1e-9 * now.abs().max(1.0) {
            return Err(format!(
                "doStep from t = {t} s, but the FMU is at t = {now} s: steps must follow one another (restore a saved state to go back)"
            ));
        }
        let ns = h * 1e9;
        let k = (ns / base).round();
        if k.is_nan() || k < 1.0 || (k * base - ns).abs() > 1e-6 * ns.abs().max(1.0) {
            return Err(format!(
                "a communication step of {h} s is not a whole number of the FMU's base step {} s",
                base / 1e9
            ));
        }
        let r = match sim.advance(k as u64, &mut NoObserver) {
            Ok(_) => sim.output(),
            Err(e) => Err(e),
        };
        let lines = sim.take_log();
        let mut status = Status::Ok;
        for l in &lines {
            let st = match l.level {
                shipland_framework::component::LogLevel::Info => Status::Ok,
                shipland_framework::component::LogLevel::Warning => Status::Warning,
                shipland_framework::component::LogLevel::Error => Status::Error,
            };
            if st == Status::Warning {
                status = Status::Warning;
            }
            self.log(st, &l.to_string());
        }
        r.map_err(|e| e.to_string())?;
        let now = self.sim.as_ref().map_or(0.0, |s| s.time().0 as f64 / 1e9);
        self.last_successful_time = now;
        Ok(status)
    }

    pub fn terminate(&mut self) -> Result<(), String> {
        if let Some(sim) = &mut self.sim {
            sim.finish();
        }
        self.mode = Mode::Terminated;
        Ok(())
    }

    /// Back to just instantiated, with the exported parameter values.
    pub fn reset(&mut self) {
        self.params = self.manifest.params.iter().map(parse_start).collect();
        self.changed = vec![false; self.params.len()];
        self.inputs = self.manifest.inputs.iter().map(|p| zero_of(p.ty, p.len)).collect();
        self.sim = None;
        self.get_plan = None;
        self.set_plan = None;
        self.mode = Mode::Instantiated;
        self.last_successful_time = 0.0;
    }

    pub fn time(&self) -> f64 {
        self.sim.as_ref().map_or(0.0, |s| s.time().0 as f64 / 1e9)
    }

    fn var(&self, vr: u32) -> Result<shipland_fmi::export::manifest::Var, String> {
        self.vars
            .get(vr as usize)
            .copied()
            .flatten()
            .map(|(v, _)| v)
            .ok_or_else(|| format!("no variable has value reference {vr}"))
    }

    fn var_name(&self, v: &shipland_fmi::export::manifest::Var) -> String {
        match v.target {
            Target::Time => "time".into(),
            Target::Input(i) => self.manifest.inputs[i].name.clone(),
            Target::Output(i) => self.manifest.outputs[i].name.clone(),
            Target::Param(i) => self.manifest.params[i].name.clone(),
        }
    }

    fn ty_of(&self, t: Target) -> Ty {
        match t {
            Target::Time => Ty::Float64,
            Target::Input(i) => self.manifest.inputs[i].ty,
            Target::Output(i) => self.manifest.outputs[i].ty,
            Target::Param(i) => self.manifest.params[i].ty,
        }
    }

    /// A value reference's variable and type, or why there is none.
    fn var_ty(&self, vr: u32) -> Result<(shipland_fmi::export::manifest::Var, Ty), String> {
        self.vars
            .get(vr as usize)
            .copied()
            .flatten()
            .ok_or_else(|| format!("no variable has value reference {vr}"))
    }

    /// Gets the values of `vrs` of type `ty` as numbers (booleans 0/1), FMI 3.0 arrays
    /// flattened, in order, into `out`, which must hold exactly that many.
    pub fn get_numbers(&mut self, vrs: &[u32], ty: Ty, out: &mut [f64]) -> Result<(), String> {
        if (self.sim.is_none() || self.mode == Mode::Instantiated || self.mode == Mode::Initialization)
            && vrs
                .iter()
                .any(|&vr| matches!(self.var(vr).map(|v| v.target), Ok(Target::Output(_))))
        {
            self.ensure_built()?;
        }
        if let (Some(sim), Some((list, pty, plan))) = (&self.sim, &self.get_plan)
            && *pty == ty
            && list.as_slice() == vrs
            && read_plan(sim, plan, out)
        {
            return Ok(());
        }
        let mut at = 0usize;
        let time = self.time();
        let mut plan = Vec::with_capacity(vrs.len());
        for &vr in vrs {
            let (v, vty) = self.var_ty(vr)?;
            if let (Target::Output(i), true) = (v.target, vty == ty) {
                plan.push((self.output_sig[i], self.manifest.outputs[i].field, v.element));
            }
            if vty != ty {
                return Err(format!(
                    "variable `{}` (vr {vr}) is not of this type",
                    self.var_name(&v)
                ));
            }
            let one;
            let all: &[f64] = match v.target {
                Target::Time => {
                    one = [time];
                    &one
                }
                Target::Input(i) => flat(&self.inputs[i], &mut self.scratch),
                Target::Output(i) => {
                    let sim = self.sim.as_ref().ok_or("the model is not built")?;
                    flat(
                        field_of(sim.read(self.output_sig[i]), self.manifest.outputs[i].field),
                        &mut self.scratch,
                    )
                }
                Target::Param(i) => match &self.params[i] {
                    PValue::Reals(x) => x,
                    PValue::Int(x) => {
                        one = [*x as f64];
                        &one
                    }
                    PValue::Bool(b) => {
                        one = [f64::from(u8::from(*b))];
                        &one
                    }
                    PValue::Text(_) => &[],
                },
            };
            let part = match v.element {
                Some(k) => all.get(k..k + 1).ok_or("an element past the end of its vector")?,
                None => all,
            };
            let room = out.len();
            let dst = out
                .get_mut(at..at + part.len())
                .ok_or_else(|| format!("{room} values asked for, the variables have more"))?;
            for (d, x) in dst.iter_mut().zip(part) {
                *d = *x;
            }
            at += part.len();
        }
        if at != out.len() {
            return Err(format!("{} values asked for, the variables have {at}", out.len()));
        }
        if plan.len() == vrs.len() && ty == Ty::Float64 && self.sim.is_some() {
            self.get_plan = Some((vrs.to_vec(), ty, plan));
        }
        Ok(())
    }

    /// Gets integers exactly (`i64`).
    pub fn get_ints(&mut self, vrs: &[u32]) -> Result<Vec<i64>, String> {
        if self.sim.is_none() || self.mode == Mode::Instantiated || self.mode == Mode::Initialization {
            self.ensure_built()?;
        }
        let mut out = Vec::new();
        for &vr in vrs {
            let v = self.var(vr)?;
            let x = match v.target {
                Target::Input(i) => &self.inputs[i],
                Target::Output(i) => field_of(
                    self.sim
                        .as_ref()
                        .ok_or("the model is not built")?
                        .read(self.output_sig[i]),
                    self.manifest.outputs[i].field,
                ),
                Target::Param(i) => match &self.params[i] {
                    PValue::Int(x) => {
                        out.push(*x);
                        continue;
                    }
                    _ => return Err(format!("variable `{}` (vr {vr}) is not an integer", self.var_name(&v))),
                },
                Target::Time => return Err("time is not an integer".into()),
            };
            match x {
                Value::I64(x) => out.push(*x),
                _ => return Err(format!("variable `{}` (vr {vr}) is not an integer", self.var_name(&v))),
            }
        }
        Ok(out)
    }

    fn settable(&self, v: &shipland_fmi::export::manifest::Var) -> Result<(), String> {
        match (v.target, self.mode) {
            (_, Mode::Terminated | Mode::Error) => Err(format!("no variable can be set in {:?} mode", self.mode)),
            (Target::Param(_), Mode::Instantiated | Mode::Initialization) => Ok(()),
            (Target::Param(_), _) => Err(format!(
                "parameter `{}` is fixed: set it before initialisation ends",
                self.var_name(v)
            )),
            (Target::Input(_), _) => Ok(()),
            _ => Err(format!("`{}` is not an input or a parameter", self.var_name(v))),
        }
    }

    /// Sets `vrs` of type `ty` from numbers (FMI 3.0 arrays flattened).
    pub fn set_numbers(&mut self, vrs: &[u32], ty: Ty, values: &[f64], ints: Option<&[i64]>) -> Result<(), String> {
        if self.set_by_plan(vrs, ty, values, ints)? {
            return Ok(());
        }
        // Each input's place, when none is a message field: the plan of this list.
        let mut plan: Option<Vec<SetEntry>> = Some(Vec::with_capacity(vrs.len()));
        let mut at = 0usize;
        for &vr in vrs {
            let v = self.var(vr)?;
            self.settable(&v)?;
            if self.ty_of(v.target) != ty {
                return Err(format!(
                    "variable `{}` (vr {vr}) is not of this type",
                    self.var_name(&v)
                ));
            }
            let len = match v.target {
                Target::Input(i) => self.manifest.inputs[i].len,
                Target::Param(i) => self.manifest.params[i].len,
                _ => 1,
            };
            let n = if v.element.is_some() { 1 } else { len };
            let xs = values.get(at..at + n).ok_or("fewer values than the variables need")?;
            let int = ints.and_then(|i| i.get(at).copied());
            at += n;
            if let Some(bad) = xs.iter().find(|x| !x.is_finite()) {
                return Err(format!("`{}` set to {bad}: only finite numbers", self.var_name(&v)));
            }
            match v.target {
                Target::Input(i) => {
                    let new = match (&self.inputs[i], v.element) {
                        (Value::F64(_), _) => Value::F64(xs[0]),
                        (Value::Vec3(a), Some(k)) => {
                            let mut a = *a;
                            a[k] = xs[0];
                            Value::Vec3(a)
                        }
                        (Value::Vec3(_), None) => Value::Vec3([xs[0], xs[1], xs[2]]),
                        (Value::Array(a), Some(k)) => {
                            let mut a = a.clone();
                            a[k] = xs[0];
                            Value::Array(a)
                        }
                        (Value::Array(_), None) => Value::Array(xs.to_vec()),
                        (Value::I64(_), _) => Value::I64(int.unwrap_or(xs[0] as i64)),
                        (Value::Bool(_), _) => Value::Bool(xs[0] != 0.0),
                        (other, _) => other.clone(),
                    };
                    match (&mut plan, &self.inputs[i], self.manifest.inputs[i].field) {
                        (Some(p), Value::F64(_) | Value::Vec3(_) | Value::Array(_), None) => p.push((i, v.element, n)),
                        _ => plan = None,
                    }
                    // An unchanged value is not set again: the next step's output pass
                    // is then the one already made (inputs count as fresh when they change).
                    if new != self.inputs[i] || self.sim.is_none() {
                        self.inputs[i] = new;
                        if let Some(sim) = &mut self.sim {
                            let v = model_input(&self.manifest.inputs, &self.inputs, i);
                            sim.set_input(self.input_ix[i], &v).map_err(|e| e.to_string())?;
                        }
                    }
                }
                Target::Param(i) => {
                    plan = None;
                    let new = match (&self.params[i], v.element) {
                        (PValue::Reals(a), Some(k)) => {
                            let mut a = a.clone();
                            a[k] = xs[0];
                            PValue::Reals(a)
                        }
                        (PValue::Reals(_), None) => PValue::Reals(xs.to_vec()),
                        (PValue::Int(_), _) => PValue::Int(int.unwrap_or(xs[0] as i64)),
                        (PValue::Bool(_), _) => PValue::Bool(xs[0] != 0.0),
                        (other, _) => other.clone(),
                    };
                    if new != self.params[i] {
                        self.params[i] = new;
                        self.changed[i] = true;
                        self.changed_since_build = true;
                    }
                }
                _ => unreachable!("settable refused it"),
            }
        }
        if let (Some(ix), Mode::Step, Ty::Float64, None, true) = (plan, self.mode, ty, ints, self.sim.is_some())
            && at == values.len()
        {
            self.set_plan = Some((vrs.to_vec(), ix));
        }
        Ok(())
    }

    /// Sets `vrs` by the plan of the last list, when it is this one (the step loop's
    /// case): true when done so. The same checks as the general path, in place.
    fn set_by_plan(&mut self, vrs: &[u32], ty: Ty, values: &[f64], ints: Option<&[i64]>) -> Result<bool, String> {
        let (Some((list, ix)), Some(sim), Mode::Step, Ty::Float64, None) =
            (&self.set_plan, &mut self.sim, self.mode, ty, ints)
        else {
            return Ok(false);
        };
        if list.as_slice() != vrs {
            return Ok(false);
        }
        let mut at = 0;
        for &(i, elem, n) in ix {
            let Some(xs) = values.get(at..at + n) else {
                return Err("fewer values than the variables need".into());
            };
            at += n;
            let all: &mut [f64] = match &mut self.inputs[i] {
                Value::F64(x) => std::slice::from_mut(x),
                Value::Vec3(a) => a,
                Value::Array(a) => a,
                _ => return Ok(false),
            };
            let held = match elem {
                Some(k) => &mut all[k..k + 1],
                None => all,
            };
            if held == xs {
                continue;
            }
            if let Some(bad) = xs.iter().find(|x| !x.is_finite()) {
                return Err(format!(
                    "`{}` set to {bad}: only finite numbers",
                    self.manifest.inputs[i].name
                ));
            }
            held.copy_from_slice(xs);
            sim.set_input(self.input_ix[i], &self.inputs[i])
                .map_err(|e| e.to_string())?;
        }
        if at != values.len() {
            return Err(format!("{} values given, the variables take {at}", values.len()));
        }
        Ok(true)
    }

    pub fn get_strings(&mut self, vrs: &[u32]) -> Result<Vec<String>, String> {
        let mut out = Vec::new();
        for &vr in vrs {
            let v = self.var(vr)?;
            match v.target {
                Target::Param(i) => match &self.params[i] {
                    PValue::Text(t) => out.push(t.clone()),
                    _ => return Err(format!("variable `{}` (vr {vr}) is not a string", self.var_name(&v))),
                },
                _ => return Err(format!("variable `{}` (vr {vr}) is not a string", self.var_name(&v))),
            }
        }
        Ok(out)
    }

    pub fn set_strings(&mut self, vrs: &[u32], values: &[String]) -> Result<(), String> {
        for (&vr, s) in vrs.iter().zip(values) {
            let v = self.var(vr)?;
            self.settable(&v)?;
            match v.target {
                Target::Param(i) if matches!(self.params[i], PValue::Text(_)) => {
                    let new = PValue::Text(s.clone());
                    if new != self.params[i] {
                        self.params[i] = new;
                        self.changed[i] = true;
                        self.changed_since_build = true;
                    }
                }
                _ => return Err(format!("variable `{}` (vr {vr}) is not a string", self.var_name(&v))),
            }
        }
        Ok(())
    }

    /// The whole instance state, as bytes (serialised form too).
    pub fn save_state(&self) -> Result<Vec<u8>, String> {
        let sim = self
            .sim
            .as_ref()
            .ok_or("the FMU state can be taken once initialisation has built the model")?;
        let saved = Saved {
            token: self.manifest.token.clone(),
            sim: sim.save_state().map_err(|e| e.to_string())?,
            params: self.params.clone(),
            changed: self.changed.clone(),
            inputs: self.inputs.clone(),
            mode: self.mode,
            last: self.last_successful_time,
        };
        let mut out = STATE_MAGIC.to_vec();
        shipland_framework::state::save(&saved, &mut out).map_err(|e| e.to_string())?;
        Ok(out)
    }

    pub fn load_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        let body = bytes
            .strip_prefix(STATE_MAGIC)
            .ok_or("not an FMU state of a shipland FMU")?;
        let s: Saved = shipland_framework::state::load(body).map_err(|e| e.to_string())?;
        if s.token != self.manifest.token {
            return Err("the state is another FMU's".into());
        }
        if self.sim.is_none() || self.changed != s.changed || self.params != s.params {
            self.params = s.params.clone();
            self.changed = s.changed.clone();
            self.build()?;
        }
        let sim = self.sim.as_mut().ok_or("the model is not built")?;
        sim.load_state(&s.sim).map_err(|e| e.to_string())?;
        self.inputs = s.inputs;
        self.mode = s.mode;
        self.last_successful_time = s.last;
        Ok(())
    }
}

/// A parameter value as RON text for an override.
fn ron_text(p: &Param, v: &PValue) -> String {
    match v {
        PValue::Reals(x) if p.len == 1 => format!("{:?}", x.first().copied().unwrap_or(0.0)),
        PValue::Reals(x) => {
            let inner: Vec<String> = x.iter().map(|x| format!("{x:?}")).collect();
            format!("{}{}{}", p.brackets.0, inner.join(", "), p.brackets.1)
        }
        PValue::Int(x) => x.to_string(),
        PValue::Bool(b) => b.to_string(),
        PValue::Text(t) if p.ron => t.clone(),
        PValue::Text(t) => format!("{t:?}"),
    }
}

/// Runs `f`, turning a panic into an error.
pub fn guarded<T>(f: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic".into());
            Err(format!(
                "internal error (a panic in shipland: {what}); please report it"
            ))
        }
    }
}

//! Components: what one block declares, and the calls it receives.
//!
//! # Declaring
//! A component kind ([`crate::registry::Kind`]) builds an instance from its
//! parameters and a [`Builder`]. Through the builder it declares, once, its input
//! and output ports (name, [`ValueType`], [`Unit`], description), which inputs feed
//! straight through to which outputs, and the random streams it draws from. Each
//! declaration returns a typed handle ([`InputPort`], [`OutputPort`]) that the
//! component keeps and later uses to read and write.
//!
//! # The calls, in order
//! At every base step `n` at which a component is due (`n` a multiple of its
//! decimation), the scheduler makes two passes over all due components:
//!
//! 1. [`Component::output`], in feedthrough order: the component writes its outputs
//!    for time `t_n`. It may read only inputs it declared as feedthrough; reading
//!    another input here is an error reported with the port's name.
//! 2. [`Component::update`], in path order: the component advances its state from
//!    `t_n` to `t_n + period`, reading any input as of `t_n`.
//!
//! Every input reads the latest value its producer wrote (sample and hold across
//! rates). So a non-feedthrough input never needs its producer to run first, and
//! the order of the update pass cannot change a result. After the run,
//! [`Component::finish`] lets the component report scalar results.
//!
//! State is explicit: [`Component::save_state`] and [`Component::load_state`] give
//! bytes that restore the component exactly (FMU state, checkpoints, replays).

use crate::graph::build::ExternalFile;
use crate::graph::loader::{FileLoader, Loader};
use crate::rng::RngStream;
use crate::state::StateError;
use crate::time::{Rate, Time};
use crate::value::{Unit, Value, ValueType};
use std::cell::Cell;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// An error raised by a component while stepping; the scheduler adds its path and time.
#[derive(Clone, Debug, PartialEq)]
pub struct StepError(pub String);

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for StepError {}

impl From<String> for StepError {
    fn from(s: String) -> Self {
        StepError(s)
    }
}

/// Scalar results a component reports into `summary.json` (e.g. `impact.error_m`).
pub type Reports = BTreeMap<String, serde_json::Value>;

/// How much a log line matters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub enum LogLevel {
    Info,
    Warning,
    Error,
}

impl fmt::Display for LogLevel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            LogLevel::Info => "info",
            LogLevel::Warning => "warning",
            LogLevel::Error => "error",
        })
    }
}

/// One line of a run's log: what a component said (an FMU's logger, say), when.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LogLine {
    pub time: Time,
    pub component: String,
    pub level: LogLevel,
    pub message: String,
}

impl fmt::Display for LogLine {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "t = {}  {}  {}: {}",
            self.time, self.component, self.level, self.message
        )
    }
}

/// Where a call's log lines go: the run's log, with the component's path and time.
pub struct Log<'a> {
    pub(crate) lines: &'a mut Vec<LogLine>,
    pub(crate) component: &'a str,
    pub(crate) time: Time,
}

impl Log<'_> {
    /// Lines kept in memory at most; later ones are counted, not kept.
    pub const MAX_LINES: usize = 100_000;

    pub fn push(&mut self, level: LogLevel, message: impl Into<String>) {
        if self.lines.len() < Self::MAX_LINES {
            self.lines.push(LogLine {
                time: self.time,
                component: self.component.to_string(),
                level,
                message: message.into(),
            });
        }
    }
}

/// One block of a graph. See the module doc for the order of calls.
pub trait Component: Send {
    /// Writes the outputs for the current time. Reads only feedthrough inputs.
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError>;

    /// Advances the state by one period, from the inputs at the current time.
    fn update(&mut self, _ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        Ok(())
    }

    /// Called once after the last step, to report results.
    fn finish(&mut self, _ctx: &mut FinishCtx<'_>) {}

    /// Appends the component's whole state to `out`, or says why it cannot (an FMU
    /// without state saving, say: a checkpoint of its graph is then refused).
    fn save_state(&self, out: &mut Vec<u8>) -> Result<(), StateError>;

    /// Restores a state written by `save_state` of the same kind and parameters.
    fn load_state(&mut self, bytes: &[u8]) -> Result<(), StateError>;
}

// ---------------------------------------------------------------------------
// Port types and handles

/// The Rust side of a port's value type: how a handle reads and writes its slot.
pub trait PortType: 'static {
    /// What reading gives.
    type Read<'a>;
    /// What writing takes.
    type Write<'a>;
    /// The value type when it follows from the Rust type alone (`f64`, `Vec3`, …).
    fn fixed_type() -> Option<ValueType>;
    /// Whether a declared value type belongs to this Rust type.
    fn matches(ty: &ValueType) -> bool;
    fn read(v: &Value) -> Self::Read<'_>;
    fn write(slot: &mut Value, v: Self::Write<'_>);
    /// What an input of this type reads at a step its producer did not write it:
    /// `None` to hold the last value (every type but byte packets, which are
    /// delivered once).
    #[inline]
    fn not_fresh<'a>() -> Option<Self::Read<'a>> {
        None
    }
}

/// A 3-vector port value, e.g. a position in {U}.
pub type Vec3 = [f64; 3];

/// Marker: a fixed-length `f64` array port.
pub struct Array;
/// Marker: a message port (fields in declaration order).
pub struct Message;
/// Marker: a byte packet port.
pub struct Bytes;
/// Marker: an input that accepts any type (sinks only).
pub struct AnyValue;

// Every `read` below falls back to a neutral value on a variant mismatch. That
// branch is unreachable: the builder gives each slot the variant of its port's type
// and writers replace it only with the same variant.
/// `PortType` for a `Copy` value held in one `Value` variant.
macro_rules! copy_port_type {
    ($t:ty, $variant:ident, $ty:expr, $neutral:expr) => {
        impl PortType for $t {
            type Read<'a> = $t;
            type Write<'a> = $t;
            fn fixed_type() -> Option<ValueType> {
                Some($ty)
            }
            fn matches(ty: &ValueType) -> bool {
                *ty == $ty
            }
            #[inline]
            fn read(v: &Value) -> $t {
                match v {
                    Value::$variant(x) => *x,
                    _ => $neutral,
                }
            }
            #[inline]
            fn write(slot: &mut Value, v: $t) {
                if let Value::$variant(x) = slot {
                    *x = v;
                }
            }
        }
    };
}

copy_port_type!(f64, F64, ValueType::F64, 0.0);
copy_port_type!(i64, I64, ValueType::I64, 0);
copy_port_type!(bool, Bool, ValueType::Bool, false);
copy_port_type!(Vec3, Vec3, ValueType::Vec3, [0.0; 3]);

impl PortType for Array {
    type Read<'a> = &'a [f64];
    type Write<'a> = &'a [f64];
    fn fixed_type() -> Option<ValueType> {
        None
    }
    fn matches(ty: &ValueType) -> bool {
        matches!(ty, ValueType::Array(_))
    }
    #[inline]
    fn read(v: &Value) -> &[f64] {
        match v {
            Value::Array(x) => x,
            _ => &[],
        }
    }
    /// Copies as many elements as the port holds; the length is fixed by its type.
    #[inline]
    fn write(slot: &mut Value, v: &[f64]) {
        if let Value::Array(x) = slot {
            let n = x.len().min(v.len());
            x[..n].copy_from_slice(&v[..n]);
        }
    }
}

impl PortType for Message {
    type Read<'a> = &'a [Value];
    type Write<'a> = &'a [Value];
    fn fixed_type() -> Option<ValueType> {
        None
    }
    fn matches(ty: &ValueType) -> bool {
        matches!(ty, ValueType::Message(_))
    }
    #[inline]
    fn read(v: &Value) -> &[Value] {
        match v {
            Value::Message(x) => x,
            _ => &[],
        }
    }
    /// Writes field by field; a field whose variant differs from the port's is skipped.
    fn write(slot: &mut Value, v: &[Value]) {
        if let Value::Message(x) = slot {
            for (dst, src) in x.iter_mut().zip(v) {
                if std::mem::discriminant(dst) == std::mem::discriminant(src) {
                    dst.clone_from(src);
                }
            }
        }
    }
}

impl PortType for Bytes {
    type Read<'a> = &'a [u8];
    type Write<'a> = &'a [u8];
    #[inline]
    fn not_fresh<'a>() -> Option<&'a [u8]> {
        Some(&[])
    }
    fn fixed_type() -> Option<ValueType> {
        None
    }
    fn matches(ty: &ValueType) -> bool {
        matches!(ty, ValueType::Bytes { .. })
    }
    #[inline]
    fn read(v: &Value) -> &[u8] {
        match v {
            Value::Bytes(x) => x,
            _ => &[],
        }
    }
    fn write(slot: &mut Value, v: &[u8]) {
        if let Value::Bytes(x) = slot {
            x.clear();
            x.extend_from_slice(v);
        }
    }
}

impl PortType for AnyValue {
    type Read<'a> = &'a Value;
    type Write<'a> = &'a Value;
    fn fixed_type() -> Option<ValueType> {
        Some(ValueType::Any)
    }
    fn matches(_: &ValueType) -> bool {
        true
    }
    fn read(v: &Value) -> &Value {
        v
    }
    fn write(slot: &mut Value, v: &Value) {
        if std::mem::discriminant(slot) == std::mem::discriminant(v) {
            slot.clone_from(v);
        }
    }
}

/// Handle of a declared input port.
pub struct InputPort<T> {
    index: u32,
    _t: PhantomData<fn() -> T>,
}

/// Handle of a declared output port.
pub struct OutputPort<T> {
    index: u32,
    _t: PhantomData<fn() -> T>,
}

impl<T> Clone for InputPort<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for InputPort<T> {}
impl<T> Clone for OutputPort<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for OutputPort<T> {}
impl<T> fmt::Debug for InputPort<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "InputPort({})", self.index)
    }
}
impl<T> fmt::Debug for OutputPort<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "OutputPort({})", self.index)
    }
}

impl<T> InputPort<T> {
    pub fn index(self) -> usize {
        self.index as usize
    }
}
impl<T> OutputPort<T> {
    pub fn index(self) -> usize {
        self.index as usize
    }
}

/// What a port is: the part of a declaration the graph and the docs see.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PortSpec {
    pub name: String,
    pub ty: ValueType,
    pub unit: Unit,
    pub description: String,
}

/// An input's declaration: its port, and the value it holds when left unconnected
/// (`None`: it must be connected).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct InputSpec {
    pub port: PortSpec,
    pub default: Option<Value>,
}

/// Everything a component declared, as the graph builder sees it.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Declaration {
    pub inputs: Vec<InputSpec>,
    pub outputs: Vec<PortSpec>,
    /// (input index, output index) pairs: the output depends on the input within one step.
    pub feedthrough: Vec<(usize, usize)>,
    /// Names of the random streams the component asked for, sorted.
    pub streams: BTreeSet<String>,
}

impl Declaration {
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|p| p.port.name == name)
    }
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.outputs.iter().position(|p| p.name == name)
    }
    /// Whether input `i` feeds straight through to any output.
    pub fn is_feedthrough(&self, i: usize) -> bool {
        self.feedthrough.iter().any(|&(a, _)| a == i)
    }
}

/// Given to a kind's `build`: where the instance sits, and how it declares itself.
pub struct Builder {
    path: String,
    rate: Rate,
    master_seed: u64,
    index: Option<usize>,
    base_dir: PathBuf,
    decl: Declaration,
    problems: Vec<String>,
    loader: Arc<dyn Loader>,
    files: Vec<ExternalFile>,
}

impl Builder {
    /// A builder for the component at `path` (e.g. `uav2/gps`), running at `rate`.
    /// `index` is the replica index of the nearest replicated enclosing block;
    /// `base_dir` resolves relative file parameters (the graph file's folder).
    pub fn new(path: &str, rate: Rate, master_seed: u64, index: Option<usize>, base_dir: &Path) -> Builder {
        Builder {
            path: path.to_string(),
            rate,
            master_seed,
            index,
            base_dir: base_dir.to_path_buf(),
            decl: Declaration::default(),
            problems: Vec::new(),
            loader: Arc::new(FileLoader),
            files: Vec::new(),
        }
    }

    /// Reads files through `loader` (the model's) instead of the file system.
    pub fn set_loader(&mut self, loader: Arc<dyn Loader>) {
        self.loader = loader;
    }

    /// The component's path in the flattened graph, e.g. `uav2/gps`.
    pub fn path(&self) -> &str {
        &self.path
    }

    pub fn rate(&self) -> Rate {
        self.rate
    }

    /// The component's period in seconds.
    pub fn dt_s(&self) -> f64 {
        self.rate.period_s()
    }

    /// Index (0-based) of this copy when it, or a subgraph holding it, is replicated.
    pub fn index(&self) -> Option<usize> {
        self.index
    }

    /// Resolves a file named in a parameter against the graph file's folder.
    pub fn resolve_path(&self, p: &str) -> PathBuf {
        crate::graph::loader::normalise(&self.base_dir.join(p))
    }

    /// Reads a file the kind needs (an FMU, a table) named in parameter `param`,
    /// relative to the graph file's folder, through the model's loader. Its SHA-256
    /// becomes part of the model's fingerprint, so that a saved state or a campaign
    /// folder is not reused with another file of the same name.
    pub fn read_file(&mut self, param: &str, p: &str) -> Result<Arc<[u8]>, String> {
        use sha2::{Digest, Sha256};
        let path = self.resolve_path(p);
        let bytes = self
            .loader
            .read(&path, crate::graph::loader::MAX_DATA_BYTES)
            .map_err(|e| format!("{param}: cannot read {}: {e}", path.display()))?;
        let sha256 = crate::state::hex(&Sha256::digest(&bytes));
        if !self.files.iter().any(|f| f.path == path) {
            self.files.push(ExternalFile { path, sha256 });
        }
        Ok(bytes)
    }

    /// Declares an input of a type fixed by `T` (`f64`, `i64`, `bool`, [`Vec3`], [`AnyValue`]).
    pub fn input<T: PortType>(&mut self, name: &str, unit: &str, description: &str) -> InputPort<T> {
        let ty = T::fixed_type().unwrap_or_else(|| {
            self.problems.push(format!(
                "input {name}: this Rust type needs input_of with an explicit value type"
            ));
            ValueType::F64
        });
        self.input_of::<T>(name, ty, unit, description)
    }

    /// Declares an input of an explicit value type (arrays, messages, byte packets).
    pub fn input_of<T: PortType>(&mut self, name: &str, ty: ValueType, unit: &str, description: &str) -> InputPort<T> {
        self.add_input::<T>(name, ty, unit, description, None)
    }

    /// Declares an input that may be left unconnected, holding `default` then.
    pub fn optional_input<T: PortType>(
        &mut self,
        name: &str,
        unit: &str,
        description: &str,
        default: Value,
    ) -> InputPort<T> {
        let ty = T::fixed_type().unwrap_or_else(|| {
            self.problems.push(format!(
                "input {name}: this Rust type needs optional_input_of with an explicit value type"
            ));
            ValueType::F64
        });
        self.add_input::<T>(name, ty, unit, description, Some(default))
    }

    /// Declares an optional input of an explicit value type.
    pub fn optional_input_of<T: PortType>(
        &mut self,
        name: &str,
        ty: ValueType,
        unit: &str,
        description: &str,
        default: Value,
    ) -> InputPort<T> {
        self.add_input::<T>(name, ty, unit, description, Some(default))
    }

    fn add_input<T: PortType>(
        &mut self,
        name: &str,
        ty: ValueType,
        unit: &str,
        description: &str,
        default: Option<Value>,
    ) -> InputPort<T> {
        if !T::matches(&ty) {
            self.problems
                .push(format!("input {name}: declared type {ty} does not match its handle"));
        }
        if self.decl.input_index(name).is_some() {
            self.problems.push(format!("input {name} is declared twice"));
        }
        if let Some(d) = default
            .as_ref()
            .filter(|d| ty != ValueType::Any && std::mem::discriminant(*d) != std::mem::discriminant(&ty.zero()))
        {
            self.problems
                .push(format!("input {name}: default value {d} is not of type {ty}"));
        }
        let unit = self.unit_of(&format!("input {name}"), unit);
        self.decl.inputs.push(InputSpec {
            port: PortSpec {
                name: name.to_string(),
                ty,
                unit,
                description: description.to_string(),
            },
            default,
        });
        InputPort {
            index: (self.decl.inputs.len() - 1) as u32,
            _t: PhantomData,
        }
    }

    /// Declares an output of a type fixed by `T`.
    pub fn output<T: PortType>(&mut self, name: &str, unit: &str, description: &str) -> OutputPort<T> {
        let ty = match T::fixed_type() {
            Some(ValueType::Any) | None => {
                self.problems
                    .push(format!("output {name}: outputs need a concrete type; use output_of"));
                ValueType::F64
            }
            Some(t) => t,
        };
        self.output_of::<T>(name, ty, unit, description)
    }

    /// Declares an output of an explicit value type.
    pub fn output_of<T: PortType>(
        &mut self,
        name: &str,
        ty: ValueType,
        unit: &str,
        description: &str,
    ) -> OutputPort<T> {
        if !T::matches(&ty) || ty == ValueType::Any {
            self.problems
                .push(format!("output {name}: declared type {ty} does not match its handle"));
        }
        if self.decl.output_index(name).is_some() {
            self.problems.push(format!("output {name} is declared twice"));
        }
        let unit = self.unit_of(&format!("output {name}"), unit);
        self.decl.outputs.push(PortSpec {
            name: name.to_string(),
            ty,
            unit,
            description: description.to_string(),
        });
        OutputPort {
            index: (self.decl.outputs.len() - 1) as u32,
            _t: PhantomData,
        }
    }

    /// Parses a port's unit; an unknown one is a problem reported with the component.
    fn unit_of(&mut self, what: &str, text: &str) -> Unit {
        Unit::parse(text).unwrap_or_else(|e| {
            self.problems.push(format!("{what}: {e}"));
            Unit::new(text)
        })
    }

    /// Declares that `output` depends on `input` within one step (direct feedthrough).
    pub fn feedthrough<A, B>(&mut self, input: InputPort<A>, output: OutputPort<B>) {
        let pair = (input.index(), output.index());
        if !self.decl.feedthrough.contains(&pair) {
            self.decl.feedthrough.push(pair);
        }
    }

    /// The component's random stream named `name` (see [`crate::rng`] for how it is derived).
    pub fn rng(&mut self, name: &str) -> RngStream {
        if !self.decl.streams.insert(name.to_string()) {
            self.problems.push(format!("random stream {name} is asked for twice"));
        }
        RngStream::new(self.master_seed, &self.path, name)
    }

    /// Records a problem with the parameters, reported with the component's path.
    pub fn refuse(&mut self, message: impl Into<String>) {
        self.problems.push(message.into());
    }

    pub(crate) fn finish(self) -> (Declaration, Vec<String>) {
        (self.decl, self.problems)
    }

    pub(crate) fn finish_with_files(self) -> (Declaration, Vec<String>, Vec<ExternalFile>) {
        (self.decl, self.problems, self.files)
    }

    /// What the component declared, the problems recorded and the files read: for a
    /// plugin's side of the boundary, which builds on a builder of its own.
    pub fn into_parts(self) -> (Declaration, Vec<String>, Vec<ExternalFile>) {
        self.finish_with_files()
    }

    /// Counts a data file read elsewhere (by a plugin) into the model's fingerprint.
    pub fn add_file(&mut self, file: ExternalFile) {
        if !self.files.iter().any(|f| f.path == file.path) {
            self.files.push(file);
        }
    }

    /// The master seed of the model's random streams.
    pub fn master_seed(&self) -> u64 {
        self.master_seed
    }

    /// The folder relative file parameters resolve against.
    pub fn base_dir(&self) -> &Path {
        &self.base_dir
    }
}

// ---------------------------------------------------------------------------
// Contexts of the calls

/// The producer of an input fed by the model's driver ([`InputMap::producer`]).
pub(crate) const EXTERNAL: u32 = u32::MAX - 1;

/// Where each input of one component reads from.
#[derive(Clone, Debug, Default)]
pub(crate) struct InputMap {
    /// Index of the signal slot each input reads.
    pub signal: Vec<u32>,
    /// Index of the component that writes that slot ([`EXTERNAL`] for the driver,
    /// `u32::MAX` for a constant default).
    pub producer: Vec<u32>,
    /// Whether each input is declared feedthrough.
    pub feedthrough: Vec<bool>,
}

/// What a read of a component's own output during `output()` sees (it is flagged too).
static HOLE: Value = Value::F64(0.0);

/// A slice of the signal store with a hole where the running component's own outputs
/// are (borrowed mutably by it for the call).
#[derive(Clone, Copy)]
pub(crate) struct Around<'a, T> {
    pub lo: &'a [T],
    pub hi: &'a [T],
    pub hole_start: usize,
    pub hole_len: usize,
}

impl<'a, T> Around<'a, T> {
    /// The whole store, no hole.
    pub fn all(v: &'a [T]) -> Around<'a, T> {
        Around {
            lo: v,
            hi: &[],
            hole_start: v.len(),
            hole_len: 0,
        }
    }

    #[inline]
    fn get(&self, s: usize) -> Option<&'a T> {
        if s < self.hole_start {
            self.lo.get(s)
        } else if s >= self.hole_start + self.hole_len {
            self.hi.get(s - self.hole_start - self.hole_len)
        } else {
            None
        }
    }
}

/// Read access to inputs, shared by the output and update calls.
pub struct Inputs<'a> {
    signals: Around<'a, Value>,
    /// The base step at which each slot was last written.
    written: Around<'a, u64>,
    map: &'a InputMap,
    step: u64,
    time: Time,
    rate: Rate,
    output_phase: bool,
    violation: Cell<Option<u32>>,
}

impl<'a> Inputs<'a> {
    pub(crate) fn new(
        signals: Around<'a, Value>,
        written: Around<'a, u64>,
        map: &'a InputMap,
        step: u64,
        time: Time,
        rate: Rate,
        output_phase: bool,
    ) -> Inputs<'a> {
        Inputs {
            signals,
            written,
            map,
            step,
            time,
            rate,
            output_phase,
            violation: Cell::new(None),
        }
    }

    #[inline]
    fn slot(&self, input: u32) -> &Value {
        let i = input as usize;
        if self.output_phase && !self.map.feedthrough[i] {
            self.violation.set(Some(input));
        }
        // Only a component's own output lands in the hole, and an input wired to its
        // own component's output is refused as a loop if it is feedthrough; reading
        // it in output() is flagged as a violation just above.
        self.signals.get(self.map.signal[i] as usize).unwrap_or(&HOLE)
    }

    /// The latest value written to `port`'s producer (sample and hold). A byte packet
    /// is delivered once: at a step its producer did not write it, it reads empty.
    #[inline]
    pub fn input<T: PortType>(&self, port: InputPort<T>) -> T::Read<'_> {
        if let Some(empty) = T::not_fresh()
            && !self.is_fresh(port)
        {
            // Mark the read for the feedthrough check all the same.
            let _ = self.slot(port.index);
            return empty;
        }
        T::read(self.slot(port.index))
    }

    /// Whether `port`'s value was written at the current step (by its producer, or by
    /// the driver for an external input): new data, not a held value.
    pub fn is_fresh<T>(&self, port: InputPort<T>) -> bool {
        let s = self.map.signal[port.index()] as usize;
        self.written.get(s).is_some_and(|&w| w == self.step)
    }

    /// The current time.
    pub fn time(&self) -> Time {
        self.time
    }

    /// The current time in seconds.
    pub fn time_s(&self) -> f64 {
        self.time.as_secs_f64()
    }

    /// This component's period in seconds.
    pub fn dt_s(&self) -> f64 {
        self.rate.period_s()
    }

    /// The base step index.
    pub fn step(&self) -> u64 {
        self.step
    }

    pub(crate) fn violation(&self) -> Option<u32> {
        self.violation.get()
    }
}

/// Given to [`Component::output`].
pub struct OutputCtx<'a> {
    pub(crate) inputs: Inputs<'a>,
    pub(crate) outputs: &'a mut [Value],
    /// The step each output was last written at.
    pub(crate) written: &'a mut [u64],
    pub(crate) reports: &'a mut Reports,
    pub(crate) log: Log<'a>,
}

impl<'a> std::ops::Deref for OutputCtx<'a> {
    type Target = Inputs<'a>;
    fn deref(&self) -> &Inputs<'a> {
        &self.inputs
    }
}

impl OutputCtx<'_> {
    /// Writes output `port`.
    #[inline]
    pub fn set<T: PortType>(&mut self, port: OutputPort<T>, v: T::Write<'_>) {
        T::write(&mut self.outputs[port.index()], v);
        self.written[port.index()] = self.inputs.step;
    }

    /// Direct access to an output's value (for in-place edits of large values); it
    /// counts as written at this step.
    pub fn output_mut<T>(&mut self, port: OutputPort<T>) -> &mut Value {
        self.written[port.index()] = self.inputs.step;
        &mut self.outputs[port.index()]
    }

    /// Reports a scalar result (kept until the end of the run; a later report of the same key wins).
    pub fn report(&mut self, key: &str, v: impl Into<serde_json::Value>) {
        self.reports.insert(key.to_string(), v.into());
    }

    /// Writes a line to the run's log (`DIR/log.txt`), with the time and the component.
    pub fn log(&mut self, level: LogLevel, message: impl Into<String>) {
        self.log.push(level, message);
    }
}

/// Given to [`Component::update`].
pub struct UpdateCtx<'a> {
    pub(crate) inputs: Inputs<'a>,
    pub(crate) reports: &'a mut Reports,
    pub(crate) log: Log<'a>,
}

impl<'a> std::ops::Deref for UpdateCtx<'a> {
    type Target = Inputs<'a>;
    fn deref(&self) -> &Inputs<'a> {
        &self.inputs
    }
}

impl UpdateCtx<'_> {
    /// Reports a scalar result.
    pub fn report(&mut self, key: &str, v: impl Into<serde_json::Value>) {
        self.reports.insert(key.to_string(), v.into());
    }

    /// Writes a line to the run's log.
    pub fn log(&mut self, level: LogLevel, message: impl Into<String>) {
        self.log.push(level, message);
    }
}

/// Given to [`Component::finish`].
pub struct FinishCtx<'a> {
    pub(crate) time: Time,
    pub(crate) reports: &'a mut Reports,
    pub(crate) log: Log<'a>,
}

impl FinishCtx<'_> {
    /// The time of the last step.
    pub fn time(&self) -> Time {
        self.time
    }

    /// Reports a scalar result.
    pub fn report(&mut self, key: &str, v: impl Into<serde_json::Value>) {
        self.reports.insert(key.to_string(), v.into());
    }

    /// Writes a line to the run's log.
    pub fn log(&mut self, level: LogLevel, message: impl Into<String>) {
        self.log.push(level, message);
    }
}

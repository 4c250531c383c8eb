//! The host's side: loads plugin libraries with `libloading`, checks their table,
//! and wraps each kind they offer as a [`KindFactory`] whose instances are
//! [`Component`]s like any other.
//!
//! A library is loaded once per process (by its canonical path) and stays loaded
//! until the process exits: its kinds' instances may live in any model built later.
//! Its SHA-256 joins the fingerprint of every model that uses one of its kinds, so a
//! saved state or a campaign folder is not reused with another build of the library.

use crate::abi::{self, CallArgs, Entry, PluginTable, RBuf};
use crate::codec::{self, Buffers, Layout, Reader, Slot};
use crate::wire::{BuildReply, BuildRequest, KindInfo, Said, WireKindError};
use shipland_framework::component::{
    AnyValue, Builder, Component, Declaration, FinishCtx, InputPort, OutputCtx, OutputPort, StepError, UpdateCtx,
};
use shipland_framework::graph::build::ExternalFile;
use shipland_framework::registry::{KindError, KindFactory, PluginLoader};
use shipland_framework::schema::ParamSchema;
use shipland_framework::state::StateError;
use shipland_framework::value::ValueType;
use std::collections::BTreeMap;
use std::ffi::c_void;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// The environment variable holding extra folders (`:`-separated) searched for
/// plugins named without a path.
pub const PATH_VAR: &str = "SHIPLAND_PLUGIN_PATH";

/// A loaded library: its table, and the library itself, never unloaded.
struct Library {
    path: PathBuf,
    sha256: String,
    table: &'static PluginTable,
}

// SAFETY: the table holds plain function pointers into a library that stays loaded;
// the ABI requires its functions to be callable from any thread.
unsafe impl Send for Library {}
// SAFETY: as above; the table itself is immutable.
unsafe impl Sync for Library {}

impl Library {
    /// Takes a buffer the plugin handed out, and gives it back to the plugin.
    fn take(&self, buf: RBuf) -> Vec<u8> {
        if buf.ptr.is_null() {
            return Vec::new();
        }
        // SAFETY: the plugin filled `buf` with `len` initialised bytes.
        let v = unsafe { std::slice::from_raw_parts(buf.ptr, buf.len) }.to_vec();
        // SAFETY: the buffer came from this library and is freed once.
        unsafe { (self.table.free_buf)(buf) };
        v
    }

    fn take_text(&self, buf: RBuf) -> String {
        String::from_utf8_lossy(&self.take(buf)).into_owned()
    }
}

/// Loads libraries, and finds those a graph names without a path: in the folders of
/// [`PATH_VAR`], then beside the running program (and in its parent folder, where
/// Cargo puts libraries when the program is a test).
pub struct Loader {
    search: Vec<PathBuf>,
}

/// Every library loaded in this process, by canonical path, with its kinds.
type Loaded = BTreeMap<PathBuf, Result<Vec<Arc<dyn KindFactory>>, String>>;
static LOADED: Mutex<Loaded> = Mutex::new(BTreeMap::new());

impl Default for Loader {
    fn default() -> Loader {
        Loader::new()
    }
}

impl Loader {
    /// A loader searching [`PATH_VAR`] and the program's folder.
    pub fn new() -> Loader {
        let mut search: Vec<PathBuf> = std::env::var_os(PATH_VAR)
            .map(|v| {
                std::env::split_paths(&v)
                    .filter(|p| !p.as_os_str().is_empty())
                    .collect()
            })
            .unwrap_or_default();
        if let Some(dir) = std::env::current_exe()
            .ok()
            .and_then(|e| e.parent().map(Path::to_path_buf))
        {
            if let Some(up) = dir.parent().filter(|_| dir.ends_with("deps")) {
                search.push(up.to_path_buf());
            }
            search.push(dir);
        }
        Loader { search }
    }

    /// A loader searching exactly these folders for bare names.
    pub fn with_search(search: Vec<PathBuf>) -> Loader {
        Loader { search }
    }

    /// The file name of plugin `name` on this platform: `libname.so`, `libname.dylib`
    /// or `name.dll` (dashes become underscores, as Cargo names libraries).
    pub fn file_name(name: &str) -> String {
        let stem = name.replace('-', "_");
        format!("{}{stem}{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX)
    }
}

impl PluginLoader for Loader {
    fn resolve(&self, name: &str, base_dir: &Path) -> Result<PathBuf, String> {
        let is_path = name.contains('/') || name.contains('\\') || name.ends_with(std::env::consts::DLL_SUFFIX);
        if is_path {
            let p = shipland_framework::graph::loader::normalise(&base_dir.join(name));
            return if p.is_file() {
                Ok(p)
            } else {
                Err(format!(
                    "no library at {}; build it (`cargo build --release` builds the workspace's plugins) or fix the path, which is relative to the graph file",
                    p.display()
                ))
            };
        }
        let file = Loader::file_name(name);
        for dir in &self.search {
            let p = dir.join(&file);
            if p.is_file() {
                return Ok(p);
            }
        }
        let looked: Vec<String> = self.search.iter().map(|d| d.display().to_string()).collect();
        Err(format!(
            "no {file} in {}; build it (`cargo build --release` builds the workspace's plugins), add its folder to {PATH_VAR}, or name the library by its path",
            if looked.is_empty() {
                "(no folder to search)".into()
            } else {
                looked.join(", ")
            }
        ))
    }

    fn load(&self, path: &Path) -> Result<Vec<Arc<dyn KindFactory>>, String> {
        let canon = path.canonicalize().map_err(|e| format!("cannot open: {}", e))?;
        let mut loaded = LOADED.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(r) = loaded.get(&canon) {
            return r.clone();
        }
        let r = open(&canon);
        loaded.insert(canon, r.clone());
        r
    }
}

/// Opens a library and reads its kinds.
fn open(path: &Path) -> Result<Vec<Arc<dyn KindFactory>>, String> {
    use sha2::{Digest, Sha256};
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read: {}", e))?;
    let sha256 = shipland_framework::state::hex(&Sha256::digest(&bytes));
    // SAFETY: loading a library runs its initialisers; the graph asked for this one.
    let lib = unsafe { libloading::Library::new(path) }.map_err(|e| format!("cannot load it: {e}"))?;
    let name = String::from_utf8_lossy(&abi::ENTRY_SYMBOL[..abi::ENTRY_SYMBOL.len() - 1]).into_owned();
    // SAFETY: the symbol, if present, has the signature of the ABI's entry.
    let entry: Entry = match unsafe { lib.get::<Entry>(abi::ENTRY_SYMBOL) } {
        Ok(s) => *s,
        Err(_) => {
            return Err(format!(
                "it is not a shipland plugin: it has no `{name}` symbol (a plugin crate exports its kinds with `shipland_plugin::export_plugin!`, and is built as a `cdylib`)"
            ));
        }
    };
    // Kept loaded for the life of the process: instances and tables point into it.
    std::mem::forget(lib);
    // SAFETY: the entry takes nothing and returns a pointer to a static table (or null).
    let table = unsafe { entry() };
    if table.is_null() {
        return Err(format!("its `{name}` returned no table (its kinds failed to register)"));
    }
    // Read the head alone first: a table of another version may be shorter.
    // SAFETY: every version of the ABI starts with these three fields.
    let (magic, version, size, args) = unsafe {
        let t = &*table;
        (t.magic, t.abi_version, t.table_size, t.call_args_size)
    };
    if magic != abi::MAGIC {
        return Err(format!("its `{name}` does not return a shipland plugin table"));
    }
    if version != abi::ABI_VERSION {
        return Err(format!(
            "it is built for plugin ABI version {version}, and this program speaks version {}; rebuild the plugin against this shipland",
            abi::ABI_VERSION
        ));
    }
    if size as usize != size_of::<PluginTable>() || args as usize != size_of::<CallArgs>() {
        return Err(format!(
            "its plugin table has another layout ({size} and {args} bytes, here {} and {}), though it says ABI version {version}; rebuild the plugin against this shipland",
            size_of::<PluginTable>(),
            size_of::<CallArgs>()
        ));
    }
    // SAFETY: checked above: the table is of this version and layout, and static.
    let table: &'static PluginTable = unsafe { &*table };
    let lib = Arc::new(Library {
        path: path.to_path_buf(),
        sha256,
        table,
    });
    let mut kinds: Vec<Arc<dyn KindFactory>> = Vec::new();
    for k in 0..table.kind_count {
        let mut out = RBuf::EMPTY;
        // SAFETY: `k` is below the table's kind count; `out` is writable.
        let code = unsafe { (table.describe)(k, &mut out) };
        let text = lib.take(out);
        if code != abi::OK {
            return Err(format!(
                "describing its kind number {k} failed: {}",
                String::from_utf8_lossy(&text)
            ));
        }
        let info: KindInfo = serde_json::from_slice(&text)
            .map_err(|e| format!("its description of kind number {k} does not parse: {e}"))?;
        if kinds.iter().any(|o| o.name() == info.name) {
            return Err(format!("it defines kind `{}` twice", info.name));
        }
        kinds.push(Arc::new(PluginKind {
            lib: lib.clone(),
            index: k,
            origin: format!("plugin {}", path.display()),
            info,
        }));
    }
    Ok(kinds)
}

/// A kind offered by a plugin library.
struct PluginKind {
    lib: Arc<Library>,
    index: u32,
    origin: String,
    info: KindInfo,
}

impl KindFactory for PluginKind {
    fn name(&self) -> &str {
        &self.info.name
    }
    fn summary(&self) -> &str {
        &self.info.summary
    }
    fn default_params(&self) -> String {
        self.info.defaults.clone()
    }
    fn param_names(&self) -> Vec<String> {
        self.info.param_names.clone()
    }
    fn schema(&self) -> Result<ParamSchema, String> {
        self.info.schema.clone()
    }
    fn origin(&self) -> String {
        self.origin.clone()
    }
    fn default_rate_hz(&self, params: &str) -> Option<f64> {
        let mut hz = f64::NAN;
        // SAFETY: `params` is `len` bytes; `hz` is writable.
        let code = unsafe { (self.lib.table.default_rate)(self.index, params.as_ptr(), params.len(), &mut hz) };
        (code == abi::OK && hz.is_finite() && hz > 0.0).then_some(hz)
    }
    fn build(&self, params: &str, b: &mut Builder) -> Result<Box<dyn Component>, KindError> {
        let rate = b.rate();
        let request = BuildRequest {
            path: b.path().to_string(),
            base_ns: rate.base_ns,
            decimation: rate.decimation,
            master_seed: b.master_seed(),
            index: b.index(),
            base_dir: b.base_dir().to_path_buf(),
            params: params.to_string(),
        };
        let request = serde_json::to_vec(&request).map_err(|e| KindError::Invalid(e.to_string()))?;
        let mut out = RBuf::EMPTY;
        let mut inst: *mut c_void = std::ptr::null_mut();
        // SAFETY: the request is `len` bytes; `out` and `inst` are writable.
        let code = unsafe { (self.lib.table.build)(self.index, request.as_ptr(), request.len(), &mut out, &mut inst) };
        let text = self.lib.take(out);
        // Owns the instance from here on, so that every return below drops it.
        let mut comp = PluginComponent {
            lib: self.lib.clone(),
            inst,
            kind: self.info.name.clone(),
            inputs: Vec::new(),
            in_types: Vec::new(),
            ft_inputs: Vec::new(),
            outputs: Vec::new(),
            out_types: Vec::new(),
            in_buf: Buffers::default(),
            fresh: Vec::new(),
            out: OutBufs::default(),
            fast: None,
            out_slots: Vec::new(),
        };
        match code {
            abi::OK => {}
            abi::PANICKED => {
                return Err(KindError::Invalid(format!(
                    "the plugin panicked while building it: {}",
                    String::from_utf8_lossy(&text)
                )));
            }
            _ => {
                return Err(KindError::Invalid(format!(
                    "the plugin failed to build it: {}",
                    String::from_utf8_lossy(&text)
                )));
            }
        }
        let reply: BuildReply = serde_json::from_slice(&text)
            .map_err(|e| KindError::Invalid(format!("the plugin's answer to build does not parse: {e}")))?;
        let (decl, problems, files) = match reply {
            BuildReply::Refused(WireKindError::Params(p)) => return Err(KindError::Params(p)),
            BuildReply::Refused(WireKindError::Param { parameter, message }) => {
                return Err(KindError::Param { parameter, message });
            }
            BuildReply::Refused(WireKindError::Invalid(m)) => return Err(KindError::Invalid(m)),
            BuildReply::Built {
                declaration,
                problems,
                files,
            } => {
                let decl: Declaration = shipland_framework::state::load(&declaration).map_err(|e| {
                    KindError::Invalid(format!(
                        "the plugin's declaration of its ports does not decode: {}",
                        e.0
                    ))
                })?;
                (decl, problems, files)
            }
        };
        if comp.inst.is_null() {
            return Err(KindError::Invalid("the plugin built no instance".into()));
        }
        for p in problems {
            b.refuse(p);
        }
        for f in files {
            b.add_file(f);
        }
        b.add_file(ExternalFile {
            path: self.lib.path.clone(),
            sha256: self.lib.sha256.clone(),
        });
        for i in &decl.inputs {
            let p = &i.port;
            let h = match &i.default {
                Some(d) => {
                    b.optional_input_of::<AnyValue>(&p.name, p.ty.clone(), p.unit.as_str(), &p.description, d.clone())
                }
                None => b.input_of::<AnyValue>(&p.name, p.ty.clone(), p.unit.as_str(), &p.description),
            };
            comp.inputs.push(h);
            comp.in_types.push(p.ty.clone());
        }
        for o in &decl.outputs {
            comp.outputs
                .push(b.output_of::<AnyValue>(&o.name, o.ty.clone(), o.unit.as_str(), &o.description));
            comp.out_types.push(o.ty.clone());
        }
        for &(i, o) in &decl.feedthrough {
            match (comp.inputs.get(i), comp.outputs.get(o)) {
                (Some(&i), Some(&o)) => b.feedthrough(i, o),
                _ => {
                    return Err(KindError::Invalid(
                        "the plugin declares feedthrough between ports it lacks".into(),
                    ));
                }
            }
        }
        for s in &decl.streams {
            let _ = b.rng(s);
        }
        comp.ft_inputs = (0..decl.inputs.len()).filter(|&i| decl.is_feedthrough(i)).collect();
        codec::layout(&comp.in_types).map_err(KindError::Invalid)?;
        let layout = codec::layout(&comp.out_types).map_err(KindError::Invalid)?;
        comp.out = OutBufs::of(layout, comp.out_types.len());
        if let (Some(ft), Some(all), Some((out, _))) = (
            codec::slots(comp.ft_inputs.iter().map(|&i| &comp.in_types[i])),
            codec::slots(&comp.in_types),
            codec::slots(&comp.out_types),
        ) {
            comp.fast = Some(Fast {
                ft: FastInputs::of(ft),
                all: FastInputs::of(all),
            });
            comp.out_slots = out;
        }
        Ok(Box::new(comp))
    }
}

/// Room for one call's outputs.
#[derive(Default)]
struct OutBufs {
    f64s: Vec<f64>,
    i64s: Vec<i64>,
    bytes: Vec<u8>,
    bytes_lens: Vec<u32>,
    written: Vec<u8>,
}

impl OutBufs {
    fn of(l: Layout, outputs: usize) -> OutBufs {
        OutBufs {
            f64s: vec![0.0; l.f64s],
            i64s: vec![0; l.i64s],
            bytes: vec![0; l.bytes_cap],
            bytes_lens: vec![0; l.bytes_ports],
            written: vec![0; outputs],
        }
    }
}

/// The arguments of one call over these buffers.
fn call_args(step: u64, time_ns: u64, i: &Buffers, fresh: &[u8], o: &mut OutBufs) -> CallArgs {
    CallArgs {
        step,
        time_ns,
        in_f64: i.f64s.as_ptr(),
        n_in_f64: i.f64s.len(),
        in_i64: i.i64s.as_ptr(),
        n_in_i64: i.i64s.len(),
        in_bytes: i.bytes.as_ptr(),
        n_in_bytes: i.bytes.len(),
        in_bytes_lens: i.bytes_lens.as_ptr(),
        n_in_bytes_ports: i.bytes_lens.len(),
        in_fresh: fresh.as_ptr(),
        n_inputs: fresh.len(),
        out_f64: o.f64s.as_mut_ptr(),
        n_out_f64: o.f64s.len(),
        out_i64: o.i64s.as_mut_ptr(),
        n_out_i64: o.i64s.len(),
        out_bytes: o.bytes.as_mut_ptr(),
        n_out_bytes: o.bytes.len(),
        out_bytes_lens: o.bytes_lens.as_mut_ptr(),
        n_out_bytes_ports: o.bytes_lens.len(),
        out_written: o.written.as_mut_ptr(),
        n_outputs: o.written.len(),
    }
}

/// One call's inputs on the fast path: their slots and buffers of the layout's size.
struct FastInputs {
    slots: Vec<Slot>,
    buf: Buffers,
    fresh: Vec<u8>,
}

impl FastInputs {
    fn of((slots, l): (Vec<Slot>, Layout)) -> FastInputs {
        FastInputs {
            buf: Buffers {
                f64s: vec![0.0; l.f64s],
                i64s: vec![0; l.i64s],
                ..Buffers::default()
            },
            fresh: vec![0; slots.len()],
            slots,
        }
    }
}

/// The fast path of a component whose ports are all numbers or vectors (see
/// [`codec::Slot`]): the output call's inputs (the feedthrough ones) and the update
/// call's (all); the outputs' slots are [`PluginComponent::out_slots`].
struct Fast {
    ft: FastInputs,
    all: FastInputs,
}

/// An instance of a plugin's kind, in a host graph.
struct PluginComponent {
    lib: Arc<Library>,
    inst: *mut c_void,
    kind: String,
    inputs: Vec<InputPort<AnyValue>>,
    in_types: Vec<ValueType>,
    ft_inputs: Vec<usize>,
    outputs: Vec<OutputPort<AnyValue>>,
    out_types: Vec<ValueType>,
    in_buf: Buffers,
    fresh: Vec<u8>,
    out: OutBufs,
    /// `Some` when every port is a number or a vector; then the outputs cross by
    /// `out_slots`.
    fast: Option<Fast>,
    out_slots: Vec<Slot>,
}

// SAFETY: the instance is a `Component` (hence `Send`) on the plugin's side, and only
// this wrapper reaches it.
unsafe impl Send for PluginComponent {}

impl Drop for PluginComponent {
    fn drop(&mut self) {
        if !self.inst.is_null() {
            // SAFETY: the instance came from `build` and is dropped once.
            unsafe { (self.lib.table.drop_instance)(self.inst) };
        }
    }
}

impl PluginComponent {
    /// The error of a failed call, or the reports of a call that made some.
    fn status(&self, code: i32, err: RBuf, call: &str) -> Result<Option<Said>, StepError> {
        match code {
            abi::OK => Ok(None),
            abi::OK_REPORTS => {
                let mut out = RBuf::EMPTY;
                // SAFETY: the instance is live; `out` is writable.
                let code = unsafe { (self.lib.table.take_reports)(self.inst, &mut out) };
                let text = self.lib.take(out);
                if code != abi::OK {
                    return Err(StepError(format!(
                        "taking its reports failed: {}",
                        String::from_utf8_lossy(&text)
                    )));
                }
                serde_json::from_slice(&text)
                    .map(Some)
                    .map_err(|e| StepError(format!("its reports and log lines do not parse: {e}")))
            }
            abi::PANICKED => Err(StepError(format!(
                "panicked in {call}() (plugin kind `{}`, {}): {}",
                self.kind,
                self.lib.path.display(),
                self.lib.take_text(err)
            ))),
            _ => Err(StepError(self.lib.take_text(err))),
        }
    }
}

impl Component for PluginComponent {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        if let Some(fast) = &mut self.fast {
            let f = &mut fast.ft;
            for (k, (&i, slot)) in self.ft_inputs.iter().zip(&f.slots).enumerate() {
                let port = self.inputs[i];
                slot.put(ctx.input(port), &mut f.buf.f64s, &mut f.buf.i64s);
                f.fresh[k] = u8::from(ctx.is_fresh(port));
            }
            let mut args = call_args(ctx.step(), ctx.time().nanos(), &f.buf, &f.fresh, &mut self.out);
            let mut err = RBuf::EMPTY;
            // SAFETY: the instance is live; the buffers in `args` outlive the call.
            let code = unsafe { (self.lib.table.output)(self.inst, &mut args, &mut err) };
            let reports = self.status(code, err, "output")?;
            let o = &self.out;
            for (j, slot) in self.out_slots.iter().enumerate() {
                if o.written[j] == 1 {
                    slot.get(&o.f64s, &o.i64s, ctx.output_mut(self.outputs[j]));
                }
            }
            if let Some(said) = reports {
                for (k, v) in said.reports {
                    ctx.report(&k, v);
                }
                for (level, m) in said.log {
                    ctx.log(level, m);
                }
            }
            return Ok(());
        }
        self.in_buf.clear();
        self.fresh.clear();
        for &i in &self.ft_inputs {
            let port = self.inputs[i];
            self.in_buf.push(&self.in_types[i], ctx.input(port));
            self.fresh.push(u8::from(ctx.is_fresh(port)));
        }
        let mut args = call_args(ctx.step(), ctx.time().nanos(), &self.in_buf, &self.fresh, &mut self.out);
        let mut err = RBuf::EMPTY;
        // SAFETY: the instance is live; the buffers in `args` outlive the call.
        let code = unsafe { (self.lib.table.output)(self.inst, &mut args, &mut err) };
        let reports = self.status(code, err, "output")?;
        let o = &self.out;
        let mut r = Reader {
            f64s: &o.f64s,
            i64s: &o.i64s,
            bytes: &o.bytes,
            bytes_lens: &o.bytes_lens,
        };
        for (j, ty) in self.out_types.iter().enumerate() {
            if o.written[j] == 1 {
                r.read_into(ty, ctx.output_mut(self.outputs[j]));
            } else {
                r.skip(ty);
            }
        }
        if let Some(said) = reports {
            for (k, v) in said.reports {
                ctx.report(&k, v);
            }
            for (level, m) in said.log {
                ctx.log(level, m);
            }
        }
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        let mut args = match &mut self.fast {
            Some(fast) => {
                let f = &mut fast.all;
                for (k, (&port, slot)) in self.inputs.iter().zip(&f.slots).enumerate() {
                    slot.put(ctx.input(port), &mut f.buf.f64s, &mut f.buf.i64s);
                    f.fresh[k] = u8::from(ctx.is_fresh(port));
                }
                call_args(ctx.step(), ctx.time().nanos(), &f.buf, &f.fresh, &mut self.out)
            }
            None => {
                self.in_buf.clear();
                self.fresh.clear();
                for (i, &port) in self.inputs.iter().enumerate() {
                    self.in_buf.push(&self.in_types[i], ctx.input(port));
                    self.fresh.push(u8::from(ctx.is_fresh(port)));
                }
                call_args(ctx.step(), ctx.time().nanos(), &self.in_buf, &self.fresh, &mut self.out)
            }
        };
        let mut err = RBuf::EMPTY;
        // SAFETY: the instance is live; the buffers in `args` outlive the call.
        let code = unsafe { (self.lib.table.update)(self.inst, &mut args, &mut err) };
        if let Some(said) = self.status(code, err, "update")? {
            for (k, v) in said.reports {
                ctx.report(&k, v);
            }
            for (level, m) in said.log {
                ctx.log(level, m);
            }
        }
        Ok(())
    }

    fn finish(&mut self, ctx: &mut FinishCtx<'_>) {
        let mut out = RBuf::EMPTY;
        // SAFETY: the instance is live; `out` is writable.
        let code = unsafe { (self.lib.table.finish)(self.inst, ctx.time().nanos(), &mut out) };
        let text = self.lib.take(out);
        let reports: Result<Said, String> = if code == abi::OK {
            serde_json::from_slice(&text).map_err(|e| format!("its final reports do not parse: {e}"))
        } else {
            Err(format!("finish() failed: {}", String::from_utf8_lossy(&text)))
        };
        match reports {
            Ok(said) => {
                for (k, v) in said.reports {
                    ctx.report(&k, v);
                }
                for (level, m) in said.log {
                    ctx.log(level, m);
                }
            }
            // FinishCtx cannot fail: the failure goes to the run's log, not lost.
            Err(m) => ctx.log(shipland_framework::component::LogLevel::Error, m),
        }
    }

    fn save_state(&self, out: &mut Vec<u8>) -> Result<(), StateError> {
        let mut buf = RBuf::EMPTY;
        // SAFETY: the instance is live; `buf` is writable.
        let code = unsafe { (self.lib.table.save_state)(self.inst, &mut buf) };
        let bytes = self.lib.take(buf);
        if code != abi::OK {
            return Err(StateError(String::from_utf8_lossy(&bytes).into_owned()));
        }
        out.extend_from_slice(&bytes);
        Ok(())
    }

    fn load_state(&mut self, bytes: &[u8]) -> Result<(), StateError> {
        let mut err = RBuf::EMPTY;
        // SAFETY: the instance is live; `bytes` outlives the call.
        let code = unsafe { (self.lib.table.load_state)(self.inst, bytes.as_ptr(), bytes.len(), &mut err) };
        if code != abi::OK {
            return Err(StateError(self.lib.take_text(err)));
        }
        Ok(())
    }
}

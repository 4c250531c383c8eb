//! The plugin's side of the boundary: the function table [`crate::export_plugin!`]
//! hands to the host, over the kinds the library registers. Every call catches
//! panics, so that a bug in a plugin becomes an error of its component, never an
//! unwind across the C boundary.

use crate::abi::{self, CallArgs, PluginTable, RBuf};
use crate::codec::{self, Buffers, Layout, Reader, Slot};
use crate::wire::{BuildReply, BuildRequest, KindInfo, Said, WireKindError};
use shipland_framework::component::Builder;
use shipland_framework::registry::{KindError, KindFactory, Registry};
use shipland_framework::standalone::Standalone;
use shipland_framework::time::{Rate, Time};
use shipland_framework::value::{Value, ValueType};
use std::ffi::c_void;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::{Arc, OnceLock};

static KINDS: OnceLock<Vec<Arc<dyn KindFactory>>> = OnceLock::new();

/// A kind under another name (`export_plugin!(Kind as "name")`).
pub struct Renamed {
    pub name: &'static str,
    pub inner: Arc<dyn KindFactory>,
}

impl KindFactory for Renamed {
    fn name(&self) -> &str {
        self.name
    }
    fn summary(&self) -> &str {
        self.inner.summary()
    }
    fn default_params(&self) -> String {
        self.inner.default_params()
    }
    fn param_names(&self) -> Vec<String> {
        self.inner.param_names()
    }
    fn schema(&self) -> Result<shipland_framework::schema::ParamSchema, String> {
        self.inner.schema()
    }
    fn default_rate_hz(&self, params: &str) -> Option<f64> {
        self.inner.default_rate_hz(params)
    }
    fn build(
        &self,
        params: &str,
        b: &mut Builder,
    ) -> Result<Box<dyn shipland_framework::component::Component>, KindError> {
        self.inner.build(params, b)
    }
}

/// The kinds of `registry`, each under the name `names` gives it (`None`: its own).
pub fn kinds_of(registry: &Registry, names: &[(&str, Option<&'static str>)]) -> Vec<Arc<dyn KindFactory>> {
    let mut out: Vec<Arc<dyn KindFactory>> = Vec::new();
    for (kind, rename) in names {
        let Some(k) = registry.get(kind) else { continue };
        out.push(match rename {
            Some(name) => Arc::new(Renamed { name, inner: k.clone() }),
            None => k.clone(),
        });
    }
    out
}

/// The table the entry symbol returns; `init` gives the library's kinds on the
/// first call.
pub fn table(init: fn() -> Vec<Arc<dyn KindFactory>>) -> *const PluginTable {
    static TABLE: OnceLock<PluginTable> = OnceLock::new();
    let caught = catch_unwind(|| {
        let kinds = KINDS.get_or_init(init);
        TABLE.get_or_init(|| PluginTable {
            magic: abi::MAGIC,
            abi_version: abi::ABI_VERSION,
            table_size: size_of::<PluginTable>() as u32,
            call_args_size: size_of::<CallArgs>() as u32,
            kind_count: kinds.len() as u32,
            describe,
            default_rate,
            build,
            output,
            update,
            finish,
            take_reports,
            save_state,
            load_state,
            drop_instance,
            free_buf,
        }) as *const PluginTable
    });
    caught.unwrap_or(std::ptr::null())
}

fn kind(k: u32) -> Result<&'static Arc<dyn KindFactory>, String> {
    KINDS
        .get()
        .and_then(|ks| ks.get(k as usize))
        .ok_or_else(|| format!("no kind number {k} in this library"))
}

fn panic_text(p: Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".into())
}

/// Runs `f`, putting its error or panic text in `out`.
fn guarded(out: *mut RBuf, f: impl FnOnce() -> Result<i32, String>) -> i32 {
    let (code, text) = match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(code)) => return code,
        Ok(Err(e)) => (abi::FAILED, e),
        Err(p) => (abi::PANICKED, panic_text(p)),
    };
    if !out.is_null() {
        // SAFETY: the host passes a valid, writable RBuf.
        unsafe { *out = RBuf::from_vec(text.into_bytes()) };
    }
    code
}

/// # Safety
/// `ptr` points at `len` readable bytes (or `len` is 0).
unsafe fn bytes<'a>(ptr: *const u8, len: usize) -> &'a [u8] {
    if len == 0 || ptr.is_null() {
        &[]
    } else {
        // SAFETY: per the function's contract.
        unsafe { std::slice::from_raw_parts(ptr, len) }
    }
}

fn put(out: *mut RBuf, v: Vec<u8>) {
    // SAFETY: the host passes a valid, writable RBuf.
    unsafe { *out = RBuf::from_vec(v) };
}

unsafe extern "C" fn describe(k: u32, out: *mut RBuf) -> i32 {
    guarded(out, || {
        let k = kind(k)?;
        let info = KindInfo {
            name: k.name().to_string(),
            summary: k.summary().to_string(),
            defaults: k.default_params(),
            param_names: k.param_names(),
            schema: k.schema(),
        };
        put(out, serde_json::to_vec(&info).map_err(|e| e.to_string())?);
        Ok(abi::OK)
    })
}

unsafe extern "C" fn default_rate(k: u32, params: *const u8, len: usize, hz: *mut f64) -> i32 {
    guarded(std::ptr::null_mut(), || {
        // SAFETY: the host passes `len` bytes of parameter text.
        let text = std::str::from_utf8(unsafe { bytes(params, len) }).map_err(|e| e.to_string())?;
        let r = kind(k)?.default_rate_hz(text).unwrap_or(f64::NAN);
        // SAFETY: the host passes a writable f64.
        unsafe { *hz = r };
        Ok(abi::OK)
    })
}

/// An instance: the component, stepped alone, and the layouts of its calls.
struct Instance {
    sa: Standalone,
    in_types: Vec<ValueType>,
    /// The inputs the output call carries (the feedthrough ones), in order.
    ft_inputs: Vec<usize>,
    out_types: Vec<ValueType>,
    out_buf: Buffers,
    /// The fast path, when every port is a number or a vector.
    fast: Option<Fast>,
}

/// The slots of a component whose ports are all numbers or vectors: of the
/// feedthrough inputs (the output call's), of all inputs (the update call's) and of the
/// outputs, each with its layout.
struct Fast {
    ft: (Vec<Slot>, Layout),
    all: (Vec<Slot>, Layout),
    out: (Vec<Slot>, Layout),
}

impl Fast {
    fn of(in_types: &[ValueType], ft_inputs: &[usize], out_types: &[ValueType]) -> Option<Fast> {
        Some(Fast {
            ft: codec::slots(ft_inputs.iter().map(|&i| &in_types[i]))?,
            all: codec::slots(in_types)?,
            out: codec::slots(out_types)?,
        })
    }
}

const LAYOUT_MISMATCH: &str =
    "the host's buffers do not match the declaration (host and plugin disagree on the layout)";

/// Sets the inputs `which` (all when `None`) from the call's buffers, by their slots.
fn read_fast(
    sa: &mut Standalone,
    (slots, l): &(Vec<Slot>, Layout),
    which: Option<&[usize]>,
    a: &CallArgs,
) -> Result<(), String> {
    if (a.n_in_f64, a.n_in_i64, a.n_inputs) != (l.f64s, l.i64s, slots.len()) {
        return Err(LAYOUT_MISMATCH.into());
    }
    // SAFETY: the host gives buffers of the lengths it states, checked above.
    let (f, i, fresh) = unsafe {
        (
            slice(a.in_f64, a.n_in_f64),
            slice(a.in_i64, a.n_in_i64),
            slice(a.in_fresh, a.n_inputs),
        )
    };
    for (k, slot) in slots.iter().enumerate() {
        let port = which.map_or(k, |w| w[k]);
        slot.get(f, i, sa.input_mut(port));
        if fresh[k] == 1 {
            sa.mark_input(port, Some(a.step));
        }
    }
    Ok(())
}

/// Puts the outputs written at this step in the call's buffers, by their slots.
fn write_fast(sa: &Standalone, (slots, l): &(Vec<Slot>, Layout), a: &mut CallArgs) -> Result<(), String> {
    if (a.n_out_f64, a.n_out_i64, a.n_outputs) != (l.f64s, l.i64s, slots.len()) {
        return Err(LAYOUT_MISMATCH.into());
    }
    // SAFETY: the host gives buffers of the lengths it states, checked above.
    let (f, i, written) = unsafe {
        (
            slice_mut(a.out_f64, a.n_out_f64),
            slice_mut(a.out_i64, a.n_out_i64),
            slice_mut(a.out_written, a.n_outputs),
        )
    };
    for (j, slot) in slots.iter().enumerate() {
        let w = sa.output_written_at(j) == a.step;
        written[j] = u8::from(w);
        if w {
            slot.put(sa.output_value(j), f, i);
        }
    }
    Ok(())
}

unsafe extern "C" fn build(k: u32, request: *const u8, len: usize, out: *mut RBuf, inst: *mut *mut c_void) -> i32 {
    guarded(out, || {
        let factory = kind(k)?;
        // SAFETY: the host passes `len` bytes of JSON.
        let req: BuildRequest =
            serde_json::from_slice(unsafe { bytes(request, len) }).map_err(|e| format!("bad build request: {e}"))?;
        let rate = Rate {
            base_ns: req.base_ns,
            decimation: req.decimation,
        };
        let mut b = Builder::new(&req.path, rate, req.master_seed, req.index, &req.base_dir);
        let reply = match factory.build(&req.params, &mut b) {
            Err(e) => BuildReply::Refused(match e {
                KindError::Params(p) => WireKindError::Params(p),
                KindError::Param { parameter, message } => WireKindError::Param { parameter, message },
                KindError::Invalid(m) => WireKindError::Invalid(m),
            }),
            Ok(comp) => {
                let (decl, problems, files) = b.into_parts();
                let in_types: Vec<ValueType> = decl.inputs.iter().map(|i| i.port.ty.clone()).collect();
                let out_types: Vec<ValueType> = decl.outputs.iter().map(|o| o.ty.clone()).collect();
                // Any-typed ports cannot cross: the host checks the layouts too.
                let problems = match (codec::layout(&in_types), codec::layout(&out_types)) {
                    (Ok(_), Ok(_)) => problems,
                    (Err(e), _) | (_, Err(e)) => vec![e],
                };
                let ft_inputs: Vec<usize> = (0..decl.inputs.len()).filter(|&i| decl.is_feedthrough(i)).collect();
                let fast = Fast::of(&in_types, &ft_inputs, &out_types);
                let mut declaration = Vec::new();
                shipland_framework::state::save(&decl, &mut declaration).map_err(|e| e.0)?;
                let reply = BuildReply::Built {
                    declaration,
                    problems,
                    files,
                };
                let instance = Box::new(Instance {
                    sa: Standalone::new(comp, decl, rate).with_path(&req.path),
                    in_types,
                    ft_inputs,
                    out_types,
                    out_buf: Buffers::default(),
                    fast,
                });
                // SAFETY: the host passes a writable pointer slot.
                unsafe { *inst = Box::into_raw(instance).cast() };
                reply
            }
        };
        put(out, serde_json::to_vec(&reply).map_err(|e| e.to_string())?);
        Ok(abi::OK)
    })
}

/// # Safety
/// `inst` came from `build` and is not dropped; `args` is valid for the call.
unsafe fn parts<'a>(inst: *mut c_void, args: *mut CallArgs) -> (&'a mut Instance, &'a mut CallArgs) {
    // SAFETY: per the function's contract.
    unsafe { (&mut *inst.cast::<Instance>(), &mut *args) }
}

/// Sets the inputs `which` from the call's buffers.
fn read_inputs(it: &mut Instance, a: &CallArgs, which: Option<&[usize]>) {
    // SAFETY: the host lays the buffers out as `which` says, with these lengths.
    let mut r = unsafe {
        Reader {
            f64s: slice(a.in_f64, a.n_in_f64),
            i64s: slice(a.in_i64, a.n_in_i64),
            bytes: slice(a.in_bytes, a.n_in_bytes),
            bytes_lens: slice(a.in_bytes_lens, a.n_in_bytes_ports),
        }
    };
    // SAFETY: as above.
    let fresh = unsafe { slice(a.in_fresh, a.n_inputs) };
    let n = which.map_or(it.in_types.len(), <[usize]>::len);
    for k in 0..n {
        let i = which.map_or(k, |w| w[k]);
        r.read_into(&it.in_types[i], it.sa.input_mut(i));
        if fresh.get(k) == Some(&1) {
            it.sa.mark_input(i, Some(a.step));
        }
    }
}

/// # Safety
/// `ptr` points at `len` readable values (or `len` is 0).
unsafe fn slice<'a, T>(ptr: *const T, len: usize) -> &'a [T] {
    if len == 0 || ptr.is_null() {
        &[]
    } else {
        // SAFETY: per the function's contract.
        unsafe { std::slice::from_raw_parts(ptr, len) }
    }
}

/// # Safety
/// `ptr` points at `len` writable values (or `len` is 0).
unsafe fn slice_mut<'a, T>(ptr: *mut T, len: usize) -> &'a mut [T] {
    if len == 0 || ptr.is_null() {
        &mut []
    } else {
        // SAFETY: per the function's contract.
        unsafe { std::slice::from_raw_parts_mut(ptr, len) }
    }
}

/// Copies the outputs written at this step into the call's buffers.
fn write_outputs(it: &mut Instance, a: &mut CallArgs) -> Result<(), String> {
    it.out_buf.clear();
    for (j, ty) in it.out_types.iter().enumerate() {
        it.out_buf.push(ty, it.sa.output_value(j));
    }
    let b = &it.out_buf;
    let room = (a.n_out_f64, a.n_out_i64, a.n_out_bytes_ports, a.n_outputs);
    if room != (b.f64s.len(), b.i64s.len(), b.bytes_lens.len(), it.out_types.len()) || b.bytes.len() > a.n_out_bytes {
        return Err(
            "the host's output buffers do not match the declaration (host and plugin disagree on the layout)".into(),
        );
    }
    // SAFETY: the host gives buffers of the lengths it states, checked above.
    unsafe {
        slice_mut(a.out_f64, a.n_out_f64).copy_from_slice(&b.f64s);
        slice_mut(a.out_i64, a.n_out_i64).copy_from_slice(&b.i64s);
        slice_mut(a.out_bytes, a.n_out_bytes)[..b.bytes.len()].copy_from_slice(&b.bytes);
        slice_mut(a.out_bytes_lens, a.n_out_bytes_ports).copy_from_slice(&b.bytes_lens);
        let written = slice_mut(a.out_written, a.n_outputs);
        for (j, w) in written.iter_mut().enumerate() {
            *w = u8::from(it.sa.output_written_at(j) == a.step);
        }
    }
    Ok(())
}

fn status(it: &mut Instance) -> i32 {
    if it.sa.has_reports() || it.sa.has_log() {
        abi::OK_REPORTS
    } else {
        abi::OK
    }
}

/// The reports and log lines made since the last take, as JSON.
fn said(it: &mut Instance) -> Result<Vec<u8>, String> {
    let said = Said {
        reports: it.sa.take_reports(),
        log: it.sa.take_log().into_iter().map(|l| (l.level, l.message)).collect(),
    };
    serde_json::to_vec(&said).map_err(|e| e.to_string())
}

unsafe extern "C" fn output(inst: *mut c_void, args: *mut CallArgs, err: *mut RBuf) -> i32 {
    guarded(err, || {
        // SAFETY: per the ABI, `inst` is live and `args` valid for the call.
        let (it, a) = unsafe { parts(inst, args) };
        if let Some(fast) = &it.fast {
            read_fast(&mut it.sa, &fast.ft, Some(&it.ft_inputs), a)?;
            it.sa.output(a.step, Time(a.time_ns)).map_err(|e| e.0)?;
            write_fast(&it.sa, &fast.out, a)?;
            return Ok(status(it));
        }
        let ft = std::mem::take(&mut it.ft_inputs);
        read_inputs(it, a, Some(&ft));
        it.ft_inputs = ft;
        it.sa.output(a.step, Time(a.time_ns)).map_err(|e| e.0)?;
        write_outputs(it, a)?;
        Ok(status(it))
    })
}

unsafe extern "C" fn update(inst: *mut c_void, args: *mut CallArgs, err: *mut RBuf) -> i32 {
    guarded(err, || {
        // SAFETY: per the ABI, `inst` is live and `args` valid for the call.
        let (it, a) = unsafe { parts(inst, args) };
        match &it.fast {
            Some(fast) => read_fast(&mut it.sa, &fast.all, None, a)?,
            None => read_inputs(it, a, None),
        }
        it.sa.update(a.step, Time(a.time_ns)).map_err(|e| e.0)?;
        Ok(status(it))
    })
}

unsafe extern "C" fn finish(inst: *mut c_void, time_ns: u64, out: *mut RBuf) -> i32 {
    guarded(out, || {
        // SAFETY: per the ABI, `inst` is live.
        let it = unsafe { &mut *inst.cast::<Instance>() };
        it.sa.finish(Time(time_ns));
        put(out, said(it)?);
        Ok(abi::OK)
    })
}

unsafe extern "C" fn take_reports(inst: *mut c_void, out: *mut RBuf) -> i32 {
    guarded(out, || {
        // SAFETY: per the ABI, `inst` is live.
        let it = unsafe { &mut *inst.cast::<Instance>() };
        put(out, said(it)?);
        Ok(abi::OK)
    })
}

/// The instance's state: the component's own, and the outputs it holds (a component
/// may read back what it wrote).
#[derive(serde::Serialize, serde::Deserialize)]
struct Saved {
    component: Vec<u8>,
    outputs: Vec<Value>,
}

unsafe extern "C" fn save_state(inst: *mut c_void, out: *mut RBuf) -> i32 {
    guarded(out, || {
        // SAFETY: per the ABI, `inst` is live.
        let it = unsafe { &*inst.cast::<Instance>() };
        let mut component = Vec::new();
        it.sa.component().save_state(&mut component).map_err(|e| e.0)?;
        let saved = Saved {
            component,
            outputs: (0..it.out_types.len()).map(|j| it.sa.output_value(j).clone()).collect(),
        };
        let mut bytes = Vec::new();
        shipland_framework::state::save(&saved, &mut bytes).map_err(|e| e.0)?;
        put(out, bytes);
        Ok(abi::OK)
    })
}

unsafe extern "C" fn load_state(inst: *mut c_void, data: *const u8, len: usize, err: *mut RBuf) -> i32 {
    guarded(err, || {
        // SAFETY: per the ABI, `inst` is live and `data` holds `len` bytes.
        let (it, data) = unsafe { (&mut *inst.cast::<Instance>(), bytes(data, len)) };
        let saved: Saved = shipland_framework::state::load(data).map_err(|e| e.0)?;
        if saved.outputs.len() != it.out_types.len() {
            return Err("the saved state holds another number of outputs".into());
        }
        it.sa.component_mut().load_state(&saved.component).map_err(|e| e.0)?;
        for (j, v) in saved.outputs.into_iter().enumerate() {
            it.sa.set_output(j, v);
        }
        Ok(abi::OK)
    })
}

unsafe extern "C" fn drop_instance(inst: *mut c_void) {
    if inst.is_null() {
        return;
    }
    // A panic in a component's Drop must not unwind into the host.
    let _ = catch_unwind(|| {
        // SAFETY: `inst` came from `build` and the host drops it once.
        drop(unsafe { Box::from_raw(inst.cast::<Instance>()) });
    });
}

unsafe extern "C" fn free_buf(buf: RBuf) {
    if !buf.ptr.is_null() {
        // SAFETY: the buffer came from `RBuf::from_vec` in this library.
        drop(unsafe { Vec::from_raw_parts(buf.ptr, buf.len, buf.cap) });
    }
}

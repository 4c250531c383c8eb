//! A loaded FMU (its description, its unpacked folder, its binary's functions) and
//! its instances, with every status the standard defines turned into a result and
//! every message of its logger kept for the run's log.

use crate::archive;
use crate::ffi::{self, Fmi2, Fmi3};
use crate::md::{self, CoSimulation, FmiVersion, ModelDescription, VarType};
use shipland_framework::component::LogLevel;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The functions of one standard.
#[derive(Clone, Copy)]
pub enum Api {
    V2(Fmi2),
    V3(Fmi3),
}

/// An FMU ready to instantiate.
pub struct Fmu {
    pub md: ModelDescription,
    pub cs: CoSimulation,
    /// The archive's file name, for messages (`gain.fmu`).
    pub file_name: String,
    pub path: PathBuf,
    pub sha256: String,
    pub api: Api,
    /// Whether state can be saved and restored (the flags and the functions).
    pub can_save_state: Result<(), String>,
    /// The unpacked archive, kept until the process exits.
    dir: PathBuf,
    live: AtomicUsize,
}

/// The folder of this platform's binaries, and the library suffix, per standard.
fn platform(v: FmiVersion) -> Option<(&'static str, &'static str)> {
    let dir = match (v, std::env::consts::OS, std::env::consts::ARCH) {
        (FmiVersion::V2, "linux", "x86_64") => "linux64",
        (FmiVersion::V2, "linux", "x86") => "linux32",
        (FmiVersion::V2, "macos", _) => "darwin64",
        (FmiVersion::V2, "windows", "x86_64") => "win64",
        (FmiVersion::V3, "linux", "x86_64") => "x86_64-linux",
        (FmiVersion::V3, "linux", "aarch64") => "aarch64-linux",
        (FmiVersion::V3, "macos", "x86_64") => "x86_64-darwin",
        (FmiVersion::V3, "macos", "aarch64") => "aarch64-darwin",
        (FmiVersion::V3, "windows", "x86_64") => "x86_64-windows",
        _ => return None,
    };
    Some((dir, std::env::consts::DLL_SUFFIX))
}

/// Names the binary folder an FMI 2.0/3.0 FMU needs on this machine.
pub fn binary_path(v: FmiVersion, model_identifier: &str) -> Option<String> {
    platform(v).map(|(dir, suffix)| format!("binaries/{dir}/{model_identifier}{suffix}"))
}

impl Fmu {
    /// Reads an FMU archive: its description, then its binary for this platform.
    pub fn load(path: &Path, bytes: &[u8], sha256: String) -> Result<Fmu, String> {
        let xml = archive::model_description(bytes)?;
        let md = md::parse(&xml).map_err(|e| e.to_string())?;
        let cs = match (&md.co_simulation, md.has_model_exchange) {
            (Some(cs), _) => cs.clone(),
            (None, true) => {
                return Err(
                    "it is a model-exchange FMU only (no <CoSimulation> in its modelDescription.xml); shipland imports co-simulation FMUs: export it for co-simulation".into(),
                );
            }
            (None, false) => return Err("its modelDescription.xml declares no <CoSimulation> interface".into()),
        };
        let unpacked = archive::unpack(bytes)?;
        let rel = binary_path(md.version, &cs.model_identifier)
            .ok_or_else(|| format!("{} has no binary folder for this platform", md.version))?;
        let lib_path = unpacked.dir().join(&rel);
        if !lib_path.is_file() {
            let built: Vec<String> = std::fs::read_dir(unpacked.dir().join("binaries"))
                .map(|d| {
                    let mut v: Vec<String> = d
                        .filter_map(|e| e.ok())
                        .map(|e| e.file_name().to_string_lossy().into_owned())
                        .collect();
                    v.sort();
                    v
                })
                .unwrap_or_default();
            return Err(format!(
                "it holds no binary for this platform ({rel}); {}",
                if built.is_empty() {
                    "it has no binaries at all (a source-only FMU: build it for this platform first)".to_string()
                } else {
                    format!("it has binaries for: {}", built.join(", "))
                }
            ));
        }
        // SAFETY: loading the FMU's binary runs its initialisers; the graph asked for it.
        let lib = unsafe { libloading::Library::new(&lib_path) }
            .map_err(|e| format!("its binary {rel} cannot be loaded: {e}"))?;
        let state_flags = cs.can_get_and_set_state && cs.can_serialize_state;
        let types: Vec<&str> = md.variables.iter().map(|v| v.ty.xml_name(FmiVersion::V3)).collect();
        // SAFETY: the binary is of the standard its description says.
        let api = unsafe {
            match md.version {
                FmiVersion::V2 => ffi::load_fmi2(&lib, state_flags).map(Api::V2),
                FmiVersion::V3 => ffi::load_fmi3(&lib, state_flags, &types).map(Api::V3),
            }
        }
        .map_err(|missing| {
            format!(
                "its binary {rel} lacks {} the standard requires: {}",
                if missing.len() == 1 { "a function" } else { "functions" },
                missing.join(", ")
            )
        })?;
        // Never unloaded: instances and their callbacks point into it.
        std::mem::forget(lib);
        let can_save_state = if state_flags {
            Ok(())
        } else {
            let (get, ser) = match md.version {
                FmiVersion::V2 => ("canGetAndSetFMUstate", "canSerializeFMUstate"),
                FmiVersion::V3 => ("canGetAndSetFMUState", "canSerializeFMUState"),
            };
            let lacking: Vec<String> = [(cs.can_get_and_set_state, get), (cs.can_serialize_state, ser)]
                .into_iter()
                .filter(|(can, _)| !can)
                .map(|(_, flag)| format!("{flag}=\"true\""))
                .collect();
            Err(format!(
                "it cannot save or restore its state: its <CoSimulation> does not say {}",
                lacking.join(" and ")
            ))
        };
        Ok(Fmu {
            file_name: path
                .file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
            path: path.to_path_buf(),
            sha256,
            md,
            cs,
            api,
            can_save_state,
            dir: unpacked.keep_until_exit(),
            live: AtomicUsize::new(0),
        })
    }

    pub fn resources_dir(&self) -> PathBuf {
        self.dir.join("resources")
    }
}

/// Where an instance's logger writes: lines kept until the component takes them.
#[derive(Default)]
pub struct LogSink {
    lines: Mutex<Vec<(LogLevel, String)>>,
    /// How many lines `lines` holds, read without the lock (a step checks it twice).
    count: AtomicUsize,
}

impl LogSink {
    pub fn take(&self) -> Vec<(LogLevel, String)> {
        if self.count.load(Ordering::Acquire) == 0 {
            return Vec::new();
        }
        let mut l = self.lines.lock().unwrap_or_else(|p| p.into_inner());
        self.count.store(0, Ordering::Release);
        std::mem::take(&mut *l)
    }

    fn push(&self, level: LogLevel, message: String) {
        let mut l = self.lines.lock().unwrap_or_else(|p| p.into_inner());
        if l.len() < 10_000 {
            l.push((level, message));
            self.count.store(l.len(), Ordering::Release);
        }
    }

    /// The error lines logged since `from` lines in, joined, for a failure's message.
    fn errors_since(&self, from: usize) -> String {
        let l = self.lines.lock().unwrap_or_else(|p| p.into_inner());
        let e: Vec<&str> = l
            .iter()
            .skip(from)
            .filter(|(lv, _)| *lv >= LogLevel::Warning)
            .map(|(_, m)| m.as_str())
            .collect();
        e.join("; ")
    }

    fn len(&self) -> usize {
        self.count.load(Ordering::Acquire)
    }
}

/// # Safety
/// `p` is null or a NUL-terminated string.
unsafe fn text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: per the function's contract.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

fn level_of(status: c_int) -> LogLevel {
    match status {
        0 => LogLevel::Info,
        1 | 2 => LogLevel::Warning,
        3 | 4 => LogLevel::Error,
        _ => LogLevel::Info,
    }
}

/// Takes a formatted line into the sink `sink` (a [`LogSink`]): FMI 3.0's logger,
/// and the end of FMI 2.0's (`logger2.c`, which formats the message first).
unsafe extern "C" fn take_line(sink: *mut c_void, status: c_int, category: *const c_char, text_: *const c_char) {
    if sink.is_null() {
        return;
    }
    // SAFETY: `sink` is the instance's LogSink, alive while the instance is; the
    // strings are NUL-terminated (the FMU's, or formatted by logger2.c).
    let (sink, cat, msg) = unsafe { (&*sink.cast::<LogSink>(), text(category), text(text_)) };
    sink.push(
        level_of(status),
        if cat.is_empty() { msg } else { format!("[{cat}] {msg}") },
    );
}

unsafe extern "C" fn logger3(env: *mut c_void, status: c_int, category: *const c_char, message: *const c_char) {
    // SAFETY: as for `take_line`: FMI 3.0's message is plain text.
    unsafe { take_line(env, status, category, message) }
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    // SAFETY: calloc is safe to call with any sizes.
    unsafe { libc::calloc(n, size) }
}

unsafe extern "C" fn free(p: *mut c_void) {
    // SAFETY: `p` came from `allocate` (or is null).
    unsafe { libc::free(p) }
}

/// A value type as the instance reads and writes it.
#[derive(Clone, Debug, PartialEq)]
pub enum Scalars {
    F64(Vec<f64>),
    I64(Vec<i64>),
    Bool(Vec<bool>),
}

/// One live instance of an FMU.
pub struct Instance {
    pub fmu: std::sync::Arc<Fmu>,
    raw: *mut c_void,
    sink: Box<LogSink>,
    /// The FMI 2.0 callbacks and the logger's environment, which must outlive the
    /// instance.
    _callbacks: Option<(Box<ffi::fmi2CallbackFunctions>, Box<ffi::fmi2Env>)>,
    fatal: bool,
    initialised: bool,
}

// SAFETY: an FMU instance may be used from any one thread at a time (the standard
// forbids concurrent calls on one instance, which `&mut self` ensures).
unsafe impl Send for Instance {}

/// A failed call: the function, what went wrong, and what the FMU logged about it.
pub type CallError = String;

impl Instance {
    /// Instantiates `fmu` as `name` (the component's path).
    pub fn new(fmu: std::sync::Arc<Fmu>, name: &str) -> Result<Instance, CallError> {
        if fmu.cs.can_be_instantiated_only_once_per_process && fmu.live.load(Ordering::SeqCst) > 0 {
            return Err(format!(
                "FMU {} can be instantiated only once per process (canBeInstantiatedOnlyOncePerProcess), and an instance is alive; use one instance, or run each in its own process",
                fmu.file_name
            ));
        }
        let cname = CString::new(name).map_err(|_| "the instance name holds a NUL byte".to_string())?;
        let token = CString::new(fmu.md.token.as_str()).map_err(|_| "the FMU's token holds a NUL byte".to_string())?;
        let sink = Box::new(LogSink::default());
        let env = (&*sink as *const LogSink).cast_mut().cast::<c_void>();
        let res = fmu.resources_dir();
        let (raw, callbacks) = match fmu.api {
            Api::V2(f) => {
                let uri = CString::new(file_uri(&res)).map_err(|_| "resource path holds a NUL byte".to_string())?;
                let env2 = Box::new(ffi::fmi2Env {
                    take: take_line,
                    sink: env,
                });
                let cb = Box::new(ffi::fmi2CallbackFunctions {
                    logger: ffi::shipland_fmi2_logger,
                    allocate_memory: allocate,
                    free_memory: free,
                    step_finished: None,
                    component_environment: (&*env2 as *const ffi::fmi2Env).cast_mut().cast::<c_void>(),
                });
                // SAFETY: every pointer is valid for the call; the callbacks and the
                // sink outlive the instance.
                let raw = unsafe {
                    (f.instantiate)(
                        cname.as_ptr(),
                        ffi::FMI2_CO_SIMULATION,
                        token.as_ptr(),
                        uri.as_ptr(),
                        &*cb,
                        0,
                        1,
                    )
                };
                (raw, Some((cb, env2)))
            }
            Api::V3(f) => {
                let mut p = res.display().to_string();
                p.push(std::path::MAIN_SEPARATOR);
                let path = CString::new(p).map_err(|_| "resource path holds a NUL byte".to_string())?;
                // SAFETY: as above.
                let raw = unsafe {
                    (f.instantiate)(
                        cname.as_ptr(),
                        token.as_ptr(),
                        path.as_ptr(),
                        false,
                        true,
                        false,
                        false,
                        std::ptr::null(),
                        0,
                        env,
                        Some(logger3),
                        None,
                    )
                };
                (raw, None)
            }
        };
        if raw.is_null() {
            let said = sink.errors_since(0);
            let f = match fmu.api {
                Api::V2(_) => "fmi2Instantiate",
                Api::V3(_) => "fmi3InstantiateCoSimulation",
            };
            return Err(format!(
                "{f} failed{}",
                if said.is_empty() {
                    " (the FMU logged nothing; a GUID that does not match its modelDescription.xml is a common cause)"
                        .to_string()
                } else {
                    format!(": {said}")
                }
            ));
        }
        fmu.live.fetch_add(1, Ordering::SeqCst);
        Ok(Instance {
            fmu,
            raw,
            sink,
            _callbacks: callbacks,
            fatal: false,
            initialised: false,
        })
    }

    /// The lines the FMU logged since the last take.
    pub fn take_log(&self) -> Vec<(LogLevel, String)> {
        self.sink.take()
    }

    fn name(&self, v2: &'static str, v3: &'static str) -> &'static str {
        match self.fmu.api {
            Api::V2(_) => v2,
            Api::V3(_) => v3,
        }
    }

    /// Turns a status into a result; a warning goes to the log.
    fn check(&mut self, function: &str, status: c_int, from: usize) -> Result<(), CallError> {
        let said = || {
            let s = self.sink.errors_since(from);
            if s.is_empty() { String::new() } else { format!(": {s}") }
        };
        match status {
            0 => Ok(()),
            1 => {
                if self.sink.len() == from {
                    self.sink
                        .push(LogLevel::Warning, format!("{function} returned a warning"));
                }
                Ok(())
            }
            2 => Err(format!("{function} discarded the call{}", said())),
            3 => Err(format!("{function} failed (error){}", said())),
            4 => {
                self.fatal = true;
                Err(format!(
                    "{function} failed fatally (the FMU can no longer be used){}",
                    said()
                ))
            }
            5 => Err(format!(
                "{function} returned pending: asynchronous FMUs are not supported"
            )),
            s => Err(format!(
                "{function} returned status {s}, which the standard does not define"
            )),
        }
    }

    fn usable(&self) -> Result<(), CallError> {
        if self.fatal {
            Err("the FMU failed fatally before; it can no longer be used".into())
        } else {
            Ok(())
        }
    }

    /// Sets values of type `ty` (all of one type) at `vrs`.
    pub fn set(&mut self, ty: VarType, vrs: &[u32], values: &Scalars) -> Result<(), CallError> {
        self.usable()?;
        if vrs.is_empty() {
            return Ok(());
        }
        let from = self.sink.len();
        let (name, status) = match (self.fmu.api, values) {
            (Api::V2(f), Scalars::F64(v)) => ("fmi2SetReal", unsafe {
                (f.set_real)(self.raw, vrs.as_ptr(), vrs.len(), v.as_ptr())
            }),
            (Api::V2(f), Scalars::I64(v)) => {
                let w: Vec<c_int> = v.iter().map(|&x| x as c_int).collect();
                ("fmi2SetInteger", unsafe {
                    (f.set_integer)(self.raw, vrs.as_ptr(), vrs.len(), w.as_ptr())
                })
            }
            (Api::V2(f), Scalars::Bool(v)) => {
                let w: Vec<c_int> = v.iter().map(|&x| c_int::from(x)).collect();
                ("fmi2SetBoolean", unsafe {
                    (f.set_boolean)(self.raw, vrs.as_ptr(), vrs.len(), w.as_ptr())
                })
            }
            (Api::V3(f), v) => set3(&f, self.raw, ty, vrs, v)?,
        };
        self.check(name, status, from)
    }

    /// Gets values of type `ty` at `vrs` into `out` (its length: how many values).
    pub fn get(&mut self, ty: VarType, vrs: &[u32], out: &mut Scalars) -> Result<(), CallError> {
        self.usable()?;
        if vrs.is_empty() {
            return Ok(());
        }
        let from = self.sink.len();
        let (name, status) = match (self.fmu.api, &mut *out) {
            (Api::V2(f), Scalars::F64(v)) => ("fmi2GetReal", unsafe {
                (f.get_real)(self.raw, vrs.as_ptr(), vrs.len(), v.as_mut_ptr())
            }),
            (Api::V2(f), Scalars::I64(v)) => {
                let mut w = vec![0 as c_int; v.len()];
                let s = unsafe { (f.get_integer)(self.raw, vrs.as_ptr(), vrs.len(), w.as_mut_ptr()) };
                for (o, x) in v.iter_mut().zip(w) {
                    *o = i64::from(x);
                }
                ("fmi2GetInteger", s)
            }
            (Api::V2(f), Scalars::Bool(v)) => {
                let mut w = vec![0 as c_int; v.len()];
                let s = unsafe { (f.get_boolean)(self.raw, vrs.as_ptr(), vrs.len(), w.as_mut_ptr()) };
                for (o, x) in v.iter_mut().zip(w) {
                    *o = x != 0;
                }
                ("fmi2GetBoolean", s)
            }
            (Api::V3(f), v) => get3(&f, self.raw, ty, vrs, v)?,
        };
        self.check(name, status, from)
    }

    /// Sets a string parameter.
    pub fn set_string(&mut self, vr: u32, value: &str) -> Result<(), CallError> {
        self.usable()?;
        let c = CString::new(value).map_err(|_| "a string parameter holds a NUL byte".to_string())?;
        let p = c.as_ptr();
        let from = self.sink.len();
        let (name, status) = match self.fmu.api {
            // SAFETY: one value reference, one valid string pointer.
            Api::V2(f) => ("fmi2SetString", unsafe { (f.set_string)(self.raw, &vr, 1, &p) }),
            Api::V3(f) => match f.set_string {
                // SAFETY: as above.
                Some(s) => ("fmi3SetString", unsafe { s(self.raw, &vr, 1, &p, 1) }),
                None => return Err("the FMU has no fmi3SetString".into()),
            },
        };
        self.check(name, status, from)
    }

    /// Enters initialisation at `start` (no stop time, no tolerance): parameters and
    /// inputs may then be set, before [`Instance::exit_initialisation`].
    pub fn enter_initialisation(&mut self, start: f64) -> Result<(), CallError> {
        self.usable()?;
        let from = self.sink.len();
        match self.fmu.api {
            Api::V2(f) => {
                // SAFETY: the instance is live.
                let s = unsafe { (f.setup_experiment)(self.raw, 0, 0.0, start, 0, 0.0) };
                self.check("fmi2SetupExperiment", s, from)?;
                // SAFETY: as above.
                let s = unsafe { (f.enter_initialization_mode)(self.raw) };
                self.check("fmi2EnterInitializationMode", s, from)
            }
            Api::V3(f) => {
                // SAFETY: as above.
                let s = unsafe { (f.enter_initialization_mode)(self.raw, false, 0.0, start, false, 0.0) };
                self.check("fmi3EnterInitializationMode", s, from)
            }
        }
    }

    pub fn exit_initialisation(&mut self) -> Result<(), CallError> {
        self.usable()?;
        let from = self.sink.len();
        let (name, s) = match self.fmu.api {
            // SAFETY: the instance is live.
            Api::V2(f) => ("fmi2ExitInitializationMode", unsafe {
                (f.exit_initialization_mode)(self.raw)
            }),
            // SAFETY: as above.
            Api::V3(f) => ("fmi3ExitInitializationMode", unsafe {
                (f.exit_initialization_mode)(self.raw)
            }),
        };
        self.check(name, s, from)?;
        self.initialised = true;
        Ok(())
    }

    /// One communication step from `t` of length `h`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
        self.usable()?;
        let from = self.sink.len();
        match self.fmu.api {
            Api::V2(f) => {
                // SAFETY: the instance is live.
                let s = unsafe { (f.do_step)(self.raw, t, h, 1) };
                self.check("fmi2DoStep", s, from)
            }
            Api::V3(f) => {
                let (mut event, mut terminate, mut early, mut last) = (false, false, false, t);
                // SAFETY: the instance is live; the out-pointers are valid.
                let s = unsafe { (f.do_step)(self.raw, t, h, true, &mut event, &mut terminate, &mut early, &mut last) };
                self.check("fmi3DoStep", s, from)?;
                if terminate {
                    return Err("fmi3DoStep asked to terminate the simulation (terminateSimulation)".into());
                }
                if early {
                    return Err(format!(
                        "fmi3DoStep returned early, at t = {last} s instead of {} s; shipland does not allow early return",
                        t + h
                    ));
                }
                Ok(())
            }
        }
    }

    /// The FMU's whole state, serialised.
    pub fn save_state(&mut self) -> Result<Vec<u8>, CallError> {
        self.fmu.can_save_state.clone()?;
        self.usable()?;
        let from = self.sink.len();
        let (get, size, ser, freef): (&str, &str, &str, &str) = (
            self.name("fmi2GetFMUstate", "fmi3GetFMUState"),
            self.name("fmi2SerializedFMUstateSize", "fmi3SerializedFMUStateSize"),
            self.name("fmi2SerializeFMUstate", "fmi3SerializeFMUState"),
            self.name("fmi2FreeFMUstate", "fmi3FreeFMUState"),
        );
        let mut state: *mut c_void = std::ptr::null_mut();
        let mut n = 0usize;
        // SAFETY: the state functions exist (can_save_state); pointers are valid.
        let (s1, s2) = unsafe {
            match self.fmu.api {
                Api::V2(f) => {
                    let st = f.state.ok_or("the FMU lacks its state functions")?;
                    let s1 = (st.get)(self.raw, &mut state);
                    (s1, if s1 <= 1 { (st.size)(self.raw, state, &mut n) } else { 0 })
                }
                Api::V3(f) => {
                    let st = f.state.ok_or("the FMU lacks its state functions")?;
                    let s1 = (st.get)(self.raw, &mut state);
                    (s1, if s1 <= 1 { (st.size)(self.raw, state, &mut n) } else { 0 })
                }
            }
        };
        self.check(get, s1, from)?;
        let mut bytes = vec![0u8; n];
        // SAFETY: as above; `bytes` has the size the FMU asked for.
        let (r2, s3, s4) = unsafe {
            match self.fmu.api {
                Api::V2(f) => {
                    let st = f.state.ok_or("the FMU lacks its state functions")?;
                    let s3 = if s2 <= 1 {
                        (st.serialize)(self.raw, state, bytes.as_mut_ptr().cast(), n)
                    } else {
                        0
                    };
                    (s2, s3, (st.free)(self.raw, &mut state))
                }
                Api::V3(f) => {
                    let st = f.state.ok_or("the FMU lacks its state functions")?;
                    let s3 = if s2 <= 1 {
                        (st.serialize)(self.raw, state, bytes.as_mut_ptr(), n)
                    } else {
                        0
                    };
                    (s2, s3, (st.free)(self.raw, &mut state))
                }
            }
        };
        self.check(size, r2, from)?;
        self.check(ser, s3, from)?;
        self.check(freef, s4, from)?;
        Ok(bytes)
    }

    /// Restores a state written by [`Instance::save_state`].
    pub fn load_state(&mut self, bytes: &[u8]) -> Result<(), CallError> {
        self.fmu.can_save_state.clone()?;
        self.usable()?;
        let from = self.sink.len();
        let (des, set, freef) = (
            self.name("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState"),
            self.name("fmi2SetFMUstate", "fmi3SetFMUState"),
            self.name("fmi2FreeFMUstate", "fmi3FreeFMUState"),
        );
        let mut state: *mut c_void = std::ptr::null_mut();
        // SAFETY: the state functions exist; pointers and lengths are valid.
        let (s1, s2, s3) = unsafe {
            match self.fmu.api {
                Api::V2(f) => {
                    let st = f.state.ok_or("the FMU lacks its state functions")?;
                    let s1 = (st.deserialize)(self.raw, bytes.as_ptr().cast(), bytes.len(), &mut state);
                    let s2 = if s1 <= 1 { (st.set)(self.raw, state) } else { 0 };
                    (s1, s2, if s1 <= 1 { (st.free)(self.raw, &mut state) } else { 0 })
                }
                Api::V3(f) => {
                    let st = f.state.ok_or("the FMU lacks its state functions")?;
                    let s1 = (st.deserialize)(self.raw, bytes.as_ptr(), bytes.len(), &mut state);
                    let s2 = if s1 <= 1 { (st.set)(self.raw, state) } else { 0 };
                    (s1, s2, if s1 <= 1 { (st.free)(self.raw, &mut state) } else { 0 })
                }
            }
        };
        self.check(des, s1, from)?;
        self.check(set, s2, from)?;
        self.check(freef, s3, from)
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // After a fatal error the standard allows no further call, not even to free.
        if !self.fatal {
            // SAFETY: the instance is live and dropped once.
            unsafe {
                match self.fmu.api {
                    Api::V2(f) => {
                        if self.initialised {
                            (f.terminate)(self.raw);
                        }
                        (f.free_instance)(self.raw);
                    }
                    Api::V3(f) => {
                        if self.initialised {
                            (f.terminate)(self.raw);
                        }
                        (f.free_instance)(self.raw);
                    }
                }
            }
        }
        self.fmu.live.fetch_sub(1, Ordering::SeqCst);
    }
}

/// `file:///…` for a folder, as FMI 2.0 wants its resource location.
fn file_uri(p: &Path) -> String {
    let mut s = String::from("file://");
    for b in p.display().to_string().bytes() {
        match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'/' | b'-' | b'_' | b'.' | b'~' => s.push(b as char),
            _ => s.push_str(&format!("%{b:02X}")),
        }
    }
    s
}

macro_rules! narrow3 {
    ($f:expr, $field:ident, $t:ty, $name:literal, $raw:expr, $vrs:expr, $v:expr, set) => {{
        let acc = $f.$field.ok_or(concat!("the FMU has no fmi3Set", $name))?;
        let w: Vec<$t> = $v.iter().map(|&x| x as $t).collect();
        // SAFETY: `w` holds as many values as stated.
        (concat!("fmi3Set", $name), unsafe {
            (acc.set)($raw, $vrs.as_ptr(), $vrs.len(), w.as_ptr(), w.len())
        })
    }};
    ($f:expr, $field:ident, $t:ty, $name:literal, $raw:expr, $vrs:expr, $v:expr, get) => {{
        let acc = $f.$field.ok_or(concat!("the FMU has no fmi3Get", $name))?;
        let mut w: Vec<$t> = vec![Default::default(); $v.len()];
        // SAFETY: `w` has room for as many values as stated.
        let s = unsafe { (acc.get)($raw, $vrs.as_ptr(), $vrs.len(), w.as_mut_ptr(), w.len()) };
        for (o, x) in $v.iter_mut().zip(w) {
            *o = x as _;
        }
        (concat!("fmi3Get", $name), s)
    }};
}

fn set3(f: &Fmi3, raw: *mut c_void, ty: VarType, vrs: &[u32], v: &Scalars) -> Result<(&'static str, c_int), CallError> {
    Ok(match (ty, v) {
        // SAFETY: `v` holds as many values as stated.
        (VarType::Float64, Scalars::F64(v)) => ("fmi3SetFloat64", unsafe {
            (f.float64.set)(raw, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len())
        }),
        (VarType::Float32, Scalars::F64(v)) => narrow3!(f, float32, f32, "Float32", raw, vrs, v, set),
        (VarType::Int8, Scalars::I64(v)) => narrow3!(f, int8, i8, "Int8", raw, vrs, v, set),
        (VarType::UInt8, Scalars::I64(v)) => narrow3!(f, uint8, u8, "UInt8", raw, vrs, v, set),
        (VarType::Int16, Scalars::I64(v)) => narrow3!(f, int16, i16, "Int16", raw, vrs, v, set),
        (VarType::UInt16, Scalars::I64(v)) => narrow3!(f, uint16, u16, "UInt16", raw, vrs, v, set),
        (VarType::Int32, Scalars::I64(v)) => narrow3!(f, int32, i32, "Int32", raw, vrs, v, set),
        (VarType::UInt32, Scalars::I64(v)) => narrow3!(f, uint32, u32, "UInt32", raw, vrs, v, set),
        (VarType::Int64 | VarType::Enumeration, Scalars::I64(v)) => narrow3!(f, int64, i64, "Int64", raw, vrs, v, set),
        (VarType::UInt64, Scalars::I64(v)) => narrow3!(f, uint64, u64, "UInt64", raw, vrs, v, set),
        (VarType::Boolean, Scalars::Bool(v)) => {
            let acc = f.boolean.ok_or("the FMU has no fmi3SetBoolean")?;
            // SAFETY: `v` holds as many values as stated.
            ("fmi3SetBoolean", unsafe {
                (acc.set)(raw, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len())
            })
        }
        (ty, _) => return Err(format!("values of type {ty:?} cannot be set this way")),
    })
}

fn get3(
    f: &Fmi3,
    raw: *mut c_void,
    ty: VarType,
    vrs: &[u32],
    v: &mut Scalars,
) -> Result<(&'static str, c_int), CallError> {
    Ok(match (ty, v) {
        // SAFETY: `v` has room for as many values as stated.
        (VarType::Float64, Scalars::F64(v)) => ("fmi3GetFloat64", unsafe {
            (f.float64.get)(raw, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len())
        }),
        (VarType::Float32, Scalars::F64(v)) => narrow3!(f, float32, f32, "Float32", raw, vrs, v, get),
        (VarType::Int8, Scalars::I64(v)) => narrow3!(f, int8, i8, "Int8", raw, vrs, v, get),
        (VarType::UInt8, Scalars::I64(v)) => narrow3!(f, uint8, u8, "UInt8", raw, vrs, v, get),
        (VarType::Int16, Scalars::I64(v)) => narrow3!(f, int16, i16, "Int16", raw, vrs, v, get),
        (VarType::UInt16, Scalars::I64(v)) => narrow3!(f, uint16, u16, "UInt16", raw, vrs, v, get),
        (VarType::Int32, Scalars::I64(v)) => narrow3!(f, int32, i32, "Int32", raw, vrs, v, get),
        (VarType::UInt32, Scalars::I64(v)) => narrow3!(f, uint32, u32, "UInt32", raw, vrs, v, get),
        (VarType::Int64 | VarType::Enumeration, Scalars::I64(v)) => narrow3!(f, int64, i64, "Int64", raw, vrs, v, get),
        (VarType::UInt64, Scalars::I64(v)) => narrow3!(f, uint64, u64, "UInt64", raw, vrs, v, get),
        (VarType::Boolean, Scalars::Bool(v)) => {
            let acc = f.boolean.ok_or("the FMU has no fmi3GetBoolean")?;
            // SAFETY: `v` has room for as many values as stated.
            ("fmi3GetBoolean", unsafe {
                (acc.get)(raw, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len())
            })
        }
        (ty, _) => return Err(format!("values of type {ty:?} cannot be read this way")),
    })
}

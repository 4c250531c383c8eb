//! The C API of FMI 2.0 and FMI 3.0 co-simulation, loaded with `libloading` (no
//! bindings generated at build time). Only the functions shipland calls are looked
//! up; those an FMU lacks are named when it is loaded, before any is called.
//!
//! FMI 2.0's logger is a C variadic function, which stable Rust cannot define: ours
//! is written in C (`logger2.c`, compiled by the build script), formats the message
//! with `vsnprintf` and hands the text to the instance's log sink.

#![allow(non_camel_case_types, reason = "the standard's C names")]

use std::ffi::{c_char, c_double, c_int, c_uint, c_void};

// ---------------------------------------------------------------------------
// FMI 2.0

pub type fmi2Component = *mut c_void;
pub type fmi2Status = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2ValueReference = c_uint;
pub type fmi2FMUstate = *mut c_void;

pub const FMI2_OK: fmi2Status = 0;
pub const FMI2_WARNING: fmi2Status = 1;
pub const FMI2_DISCARD: fmi2Status = 2;
pub const FMI2_ERROR: fmi2Status = 3;
pub const FMI2_FATAL: fmi2Status = 4;
pub const FMI2_PENDING: fmi2Status = 5;
pub const FMI2_CO_SIMULATION: c_int = 1;

/// `fmi2CallbackLogger`: a printf-like format and its arguments.
pub type fmi2Logger = unsafe extern "C" fn(
    env: *mut c_void,
    instance: *const c_char,
    status: fmi2Status,
    category: *const c_char,
    message: *const c_char,
    ...
);

/// What takes a formatted line into a sink: `(sink, status, category, text)`.
pub type fmi2Take =
    unsafe extern "C" fn(sink: *mut c_void, status: fmi2Status, category: *const c_char, text: *const c_char);

/// The component environment `shipland_fmi2_logger` expects (as in `logger2.c`).
#[repr(C)]
pub struct fmi2Env {
    pub take: fmi2Take,
    pub sink: *mut c_void,
}

unsafe extern "C" {
    /// The logger of `logger2.c`; its environment is an [`fmi2Env`].
    pub fn shipland_fmi2_logger(
        env: *mut c_void,
        instance: *const c_char,
        status: fmi2Status,
        category: *const c_char,
        message: *const c_char,
        ...
    );
}

#[repr(C)]
pub struct fmi2CallbackFunctions {
    pub logger: fmi2Logger,
    pub allocate_memory: unsafe extern "C" fn(usize, usize) -> *mut c_void,
    pub free_memory: unsafe extern "C" fn(*mut c_void),
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, fmi2Status)>,
    pub component_environment: *mut c_void,
}

type Get2<T> = unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut T) -> fmi2Status;
type Set2<T> = unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *const T) -> fmi2Status;

/// The FMI 2.0 functions shipland calls.
#[derive(Clone, Copy)]
pub struct Fmi2 {
    pub instantiate: unsafe extern "C" fn(
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const fmi2CallbackFunctions,
        fmi2Boolean,
        fmi2Boolean,
    ) -> fmi2Component,
    pub free_instance: unsafe extern "C" fn(fmi2Component),
    pub setup_experiment:
        unsafe extern "C" fn(fmi2Component, fmi2Boolean, c_double, c_double, fmi2Boolean, c_double) -> fmi2Status,
    pub enter_initialization_mode: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub exit_initialization_mode: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub terminate: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub get_real: Get2<c_double>,
    pub get_integer: Get2<c_int>,
    pub get_boolean: Get2<fmi2Boolean>,
    pub set_real: Set2<c_double>,
    pub set_integer: Set2<c_int>,
    pub set_boolean: Set2<fmi2Boolean>,
    pub set_string: Set2<*const c_char>,
    pub do_step: unsafe extern "C" fn(fmi2Component, c_double, c_double, fmi2Boolean) -> fmi2Status,
    pub state: Option<Fmi2State>,
}

/// FMI 2.0 state functions (present when the FMU says it can save and serialise).
#[derive(Clone, Copy)]
pub struct Fmi2State {
    pub get: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status,
    pub set: unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status,
    pub free: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status,
    pub size: unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status,
    pub serialize: unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut c_char, usize) -> fmi2Status,
    pub deserialize: unsafe extern "C" fn(fmi2Component, *const c_char, usize, *mut fmi2FMUstate) -> fmi2Status,
}

// ---------------------------------------------------------------------------
// FMI 3.0

pub type fmi3Instance = *mut c_void;
pub type fmi3Status = c_int;
pub type fmi3ValueReference = u32;
pub type fmi3FMUState = *mut c_void;

pub const FMI3_OK: fmi3Status = 0;
pub const FMI3_WARNING: fmi3Status = 1;
pub const FMI3_DISCARD: fmi3Status = 2;
pub const FMI3_ERROR: fmi3Status = 3;
pub const FMI3_FATAL: fmi3Status = 4;

pub type fmi3LogMessageCallback =
    unsafe extern "C" fn(env: *mut c_void, status: fmi3Status, category: *const c_char, message: *const c_char);

type Get3<T> = unsafe extern "C" fn(fmi3Instance, *const fmi3ValueReference, usize, *mut T, usize) -> fmi3Status;
type Set3<T> = unsafe extern "C" fn(fmi3Instance, *const fmi3ValueReference, usize, *const T, usize) -> fmi3Status;

/// Get and set of one FMI 3.0 value type.
#[derive(Clone, Copy)]
pub struct Access3<T> {
    pub get: Get3<T>,
    pub set: Set3<T>,
}

/// The FMI 3.0 functions shipland calls.
#[derive(Clone, Copy)]
pub struct Fmi3 {
    #[allow(clippy::type_complexity, reason = "the standard's signature")]
    pub instantiate: unsafe extern "C" fn(
        *const c_char,
        *const c_char,
        *const c_char,
        bool,
        bool,
        bool,
        bool,
        *const fmi3ValueReference,
        usize,
        *mut c_void,
        Option<fmi3LogMessageCallback>,
        Option<unsafe extern "C" fn()>,
    ) -> fmi3Instance,
    pub free_instance: unsafe extern "C" fn(fmi3Instance),
    pub enter_initialization_mode: unsafe extern "C" fn(fmi3Instance, bool, f64, f64, bool, f64) -> fmi3Status,
    pub exit_initialization_mode: unsafe extern "C" fn(fmi3Instance) -> fmi3Status,
    pub terminate: unsafe extern "C" fn(fmi3Instance) -> fmi3Status,
    pub float64: Access3<f64>,
    pub float32: Option<Access3<f32>>,
    pub int8: Option<Access3<i8>>,
    pub uint8: Option<Access3<u8>>,
    pub int16: Option<Access3<i16>>,
    pub uint16: Option<Access3<u16>>,
    pub int32: Option<Access3<i32>>,
    pub uint32: Option<Access3<u32>>,
    pub int64: Option<Access3<i64>>,
    pub uint64: Option<Access3<u64>>,
    pub boolean: Option<Access3<bool>>,
    pub set_string: Option<Set3<*const c_char>>,
    #[allow(clippy::type_complexity, reason = "the standard's signature")]
    pub do_step:
        unsafe extern "C" fn(fmi3Instance, f64, f64, bool, *mut bool, *mut bool, *mut bool, *mut f64) -> fmi3Status,
    pub state: Option<Fmi3State>,
}

/// FMI 3.0 state functions.
#[derive(Clone, Copy)]
pub struct Fmi3State {
    pub get: unsafe extern "C" fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status,
    pub set: unsafe extern "C" fn(fmi3Instance, fmi3FMUState) -> fmi3Status,
    pub free: unsafe extern "C" fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status,
    pub size: unsafe extern "C" fn(fmi3Instance, fmi3FMUState, *mut usize) -> fmi3Status,
    pub serialize: unsafe extern "C" fn(fmi3Instance, fmi3FMUState, *mut u8, usize) -> fmi3Status,
    pub deserialize: unsafe extern "C" fn(fmi3Instance, *const u8, usize, *mut fmi3FMUState) -> fmi3Status,
}

// ---------------------------------------------------------------------------
// Loading

/// Looks symbols up, noting the names of those missing.
pub struct Symbols<'a> {
    lib: &'a libloading::Library,
    pub missing: Vec<String>,
}

impl<'a> Symbols<'a> {
    pub fn new(lib: &'a libloading::Library) -> Symbols<'a> {
        Symbols {
            lib,
            missing: Vec::new(),
        }
    }

    /// The function `name`, if the library has it.
    ///
    /// # Safety
    /// `T` must be the function's true signature.
    pub unsafe fn optional<T: Copy>(&self, name: &str) -> Option<T> {
        let mut sym = name.as_bytes().to_vec();
        sym.push(0);
        // SAFETY: per the function's contract.
        unsafe { self.lib.get::<T>(sym.as_slice()).ok().map(|s| *s) }
    }

    /// The function `name`; when missing, noted (and a placeholder that is never
    /// called, since loading fails when anything is missing).
    ///
    /// # Safety
    /// `T` must be the function's true signature.
    pub unsafe fn required<T: Copy>(&mut self, name: &str) -> Option<T> {
        // SAFETY: per the function's contract.
        let f = unsafe { self.optional::<T>(name) };
        if f.is_none() {
            self.missing.push(name.to_string());
        }
        f
    }
}

/// Loads the FMI 2.0 functions; `state` asks for the state ones too.
///
/// # Safety
/// The library must be an FMI 2.0 binary (its functions have the standard's types).
pub unsafe fn load_fmi2(lib: &libloading::Library, state: bool) -> Result<Fmi2, Vec<String>> {
    let mut s = Symbols::new(lib);
    // SAFETY (for every call below): the names are the standard's, with its types.
    unsafe {
        let f = (
            s.required("fmi2Instantiate"),
            s.required("fmi2FreeInstance"),
            s.required("fmi2SetupExperiment"),
            s.required("fmi2EnterInitializationMode"),
            s.required("fmi2ExitInitializationMode"),
            s.required("fmi2Terminate"),
            s.required("fmi2GetReal"),
            s.required("fmi2GetInteger"),
            s.required("fmi2GetBoolean"),
            s.required("fmi2SetReal"),
            s.required("fmi2SetInteger"),
            s.required("fmi2SetBoolean"),
            s.required("fmi2SetString"),
            s.required("fmi2DoStep"),
        );
        let st = if state {
            match (
                s.required("fmi2GetFMUstate"),
                s.required("fmi2SetFMUstate"),
                s.required("fmi2FreeFMUstate"),
                s.required("fmi2SerializedFMUstateSize"),
                s.required("fmi2SerializeFMUstate"),
                s.required("fmi2DeSerializeFMUstate"),
            ) {
                (Some(get), Some(set), Some(free), Some(size), Some(serialize), Some(deserialize)) => Some(Fmi2State {
                    get,
                    set,
                    free,
                    size,
                    serialize,
                    deserialize,
                }),
                _ => None,
            }
        } else {
            None
        };
        match f {
            (
                Some(instantiate),
                Some(free_instance),
                Some(setup_experiment),
                Some(enter_initialization_mode),
                Some(exit_initialization_mode),
                Some(terminate),
                Some(get_real),
                Some(get_integer),
                Some(get_boolean),
                Some(set_real),
                Some(set_integer),
                Some(set_boolean),
                Some(set_string),
                Some(do_step),
            ) if s.missing.is_empty() => Ok(Fmi2 {
                instantiate,
                free_instance,
                setup_experiment,
                enter_initialization_mode,
                exit_initialization_mode,
                terminate,
                get_real,
                get_integer,
                get_boolean,
                set_real,
                set_integer,
                set_boolean,
                set_string,
                do_step,
                state: st,
            }),
            _ => Err(s.missing),
        }
    }
}

/// # Safety
/// As for [`Symbols::optional`].
unsafe fn access3<T>(s: &mut Symbols, ty: &str, needed: bool) -> Option<Access3<T>> {
    let (g, st) = (format!("fmi3Get{ty}"), format!("fmi3Set{ty}"));
    // SAFETY: per the function's contract.
    unsafe {
        if needed {
            match (s.required(&g), s.required(&st)) {
                (Some(get), Some(set)) => Some(Access3 { get, set }),
                _ => None,
            }
        } else {
            match (s.optional(&g), s.optional(&st)) {
                (Some(get), Some(set)) => Some(Access3 { get, set }),
                _ => None,
            }
        }
    }
}

/// Loads the FMI 3.0 functions; `types` names the value types the FMU's variables
/// use (`Float64`, `Int32`, …), whose functions are then required.
///
/// # Safety
/// The library must be an FMI 3.0 binary.
pub unsafe fn load_fmi3(lib: &libloading::Library, state: bool, types: &[&str]) -> Result<Fmi3, Vec<String>> {
    let mut s = Symbols::new(lib);
    let need = |t: &str| types.contains(&t);
    // SAFETY (for every call below): the names are the standard's, with its types.
    unsafe {
        let instantiate = s.required("fmi3InstantiateCoSimulation");
        let free_instance = s.required("fmi3FreeInstance");
        let enter = s.required("fmi3EnterInitializationMode");
        let exit = s.required("fmi3ExitInitializationMode");
        let terminate = s.required("fmi3Terminate");
        let do_step = s.required("fmi3DoStep");
        let float64 = access3::<f64>(&mut s, "Float64", true);
        let float32 = access3::<f32>(&mut s, "Float32", need("Float32"));
        let int8 = access3::<i8>(&mut s, "Int8", need("Int8"));
        let uint8 = access3::<u8>(&mut s, "UInt8", need("UInt8"));
        let int16 = access3::<i16>(&mut s, "Int16", need("Int16"));
        let uint16 = access3::<u16>(&mut s, "UInt16", need("UInt16"));
        let int32 = access3::<i32>(&mut s, "Int32", need("Int32"));
        let uint32 = access3::<u32>(&mut s, "UInt32", need("UInt32"));
        let int64 = access3::<i64>(&mut s, "Int64", need("Int64") || need("Enumeration"));
        let uint64 = access3::<u64>(&mut s, "UInt64", need("UInt64"));
        let boolean = access3::<bool>(&mut s, "Boolean", need("Boolean"));
        let set_string = if need("String") {
            s.required("fmi3SetString")
        } else {
            s.optional("fmi3SetString")
        };
        let st = if state {
            match (
                s.required("fmi3GetFMUState"),
                s.required("fmi3SetFMUState"),
                s.required("fmi3FreeFMUState"),
                s.required("fmi3SerializedFMUStateSize"),
                s.required("fmi3SerializeFMUState"),
                s.required("fmi3DeserializeFMUState"),
            ) {
                (Some(get), Some(set), Some(free), Some(size), Some(serialize), Some(deserialize)) => Some(Fmi3State {
                    get,
                    set,
                    free,
                    size,
                    serialize,
                    deserialize,
                }),
                _ => None,
            }
        } else {
            None
        };
        match (instantiate, free_instance, enter, exit, terminate, do_step, float64) {
            (
                Some(instantiate),
                Some(free_instance),
                Some(enter_initialization_mode),
                Some(exit_initialization_mode),
                Some(terminate),
                Some(do_step),
                Some(float64),
            ) if s.missing.is_empty() => Ok(Fmi3 {
                instantiate,
                free_instance,
                enter_initialization_mode,
                exit_initialization_mode,
                terminate,
                float64,
                float32,
                int8,
                uint8,
                int16,
                uint16,
                int32,
                uint32,
                int64,
                uint64,
                boolean,
                set_string,
                do_step,
                state: st,
            }),
            _ => Err(s.missing),
        }
    }
}

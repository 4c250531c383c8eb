//! The FMI 3.0 co-simulation functions (FMI 3.0.1, chapters 2 and 4), and the
//! others of the standard's API, which answer with an error saying why (model
//! exchange, scheduled execution, clocks, the types this FMU has no variables of).

#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

use crate::cabi::{
    Component, deserialize, free_state, get_state, serialize, set_state, slice, slice_mut, state_size, text, with,
};
use crate::{Instance, Status, guarded};
use shipland_fmi::export::manifest::Ty;
use std::ffi::{CString, c_char, c_int, c_void};

type LogMessage = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);
type Inst = *mut c_void;
type Vr = u32;

#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: *const c_char,
    token: *const c_char,
    resource_path: *const c_char,
    _visible: bool,
    logging_on: bool,
    event_mode_used: bool,
    _early_return_allowed: bool,
    _required: *const Vr,
    n_required: usize,
    env: *mut c_void,
    log_message: Option<LogMessage>,
    _intermediate_update: *mut c_void,
) -> Inst {
    // SAFETY: NUL-terminated strings from the importer.
    let (name, token, resources) = unsafe { (text(instance_name), text(token), text(resource_path)) };
    let sink: crate::Sink = std::rc::Rc::new(move |status, category, message| {
        if let Some(log) = log_message {
            let cat = CString::new(category).unwrap_or_default();
            let msg = CString::new(message.replace('\0', " ")).unwrap_or_default();
            // SAFETY: the importer's callback with its environment.
            unsafe { log(env, status as c_int, cat.as_ptr(), msg.as_ptr()) };
        }
    });
    let fail = |m: String| {
        sink(
            Status::Error,
            "logStatusError",
            &format!("fmi3InstantiateCoSimulation: {m}"),
        );
        std::ptr::null_mut()
    };
    if event_mode_used {
        return fail(
            "this FMU has no event mode (hasEventMode is not set): instantiate it with eventModeUsed false".into(),
        );
    }
    if n_required > 0 {
        return fail("this FMU gives no intermediate variables".into());
    }
    match guarded(|| {
        Instance::new(
            &name,
            &token,
            std::path::Path::new(&resources),
            sink.clone(),
            logging_on,
        )
    }) {
        Ok(inst) => Box::into_raw(Box::new(Component {
            inst,
            strings: Vec::new(),
        })) as Inst,
        Err(e) => fail(e),
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    _name: *const c_char,
    _token: *const c_char,
    _resources: *const c_char,
    _visible: bool,
    _logging_on: bool,
    _env: *mut c_void,
    _log: Option<LogMessage>,
) -> Inst {
    std::ptr::null_mut()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _name: *const c_char,
    _token: *const c_char,
    _resources: *const c_char,
    _visible: bool,
    _logging_on: bool,
    _env: *mut c_void,
    _log: Option<LogMessage>,
    _clock_update: *mut c_void,
    _lock: *mut c_void,
    _unlock: *mut c_void,
) -> Inst {
    std::ptr::null_mut()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeInstance(c: Inst) {
    if !c.is_null() {
        // SAFETY: made by Box::into_raw in fmi3InstantiateCoSimulation, freed once.
        drop(unsafe { Box::from_raw(c as *mut Component) });
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    c: Inst,
    logging_on: bool,
    _n: usize,
    _cats: *const *const c_char,
) -> c_int {
    // SAFETY: see `with`.
    unsafe {
        with(c, "fmi3SetDebugLogging", |comp| {
            comp.inst.logging_on = logging_on;
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    c: Inst,
    _tolerance_defined: bool,
    _tolerance: f64,
    start_time: f64,
    _stop_time_defined: bool,
    _stop_time: f64,
) -> c_int {
    // SAFETY: see `with`.
    unsafe {
        with(c, "fmi3EnterInitializationMode", |comp| {
            comp.inst.enter_initialization(start_time).map(|_| Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ExitInitializationMode(c: Inst) -> c_int {
    // SAFETY: see `with`.
    unsafe {
        with(c, "fmi3ExitInitializationMode", |comp| {
            comp.inst.exit_initialization().map(|_| Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterStepMode(c: Inst) -> c_int {
    // SAFETY: see `with`.
    unsafe {
        with(c, "fmi3EnterStepMode", |comp| {
            if comp.inst.mode == crate::Mode::Step {
                Ok(Status::Ok)
            } else {
                Err("step mode follows initialisation (this FMU has no event mode)".into())
            }
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Terminate(c: Inst) -> c_int {
    // SAFETY: see `with`.
    unsafe { with(c, "fmi3Terminate", |comp| comp.inst.terminate().map(|_| Status::Ok)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Reset(c: Inst) -> c_int {
    // SAFETY: see `with`.
    unsafe {
        with(c, "fmi3Reset", |comp| {
            comp.inst.reset();
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DoStep(
    c: Inst,
    t: f64,
    h: f64,
    _no_set_prior: bool,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> c_int {
    // SAFETY: see `with`; the out-pointers are the importer's.
    unsafe {
        with(c, "fmi3DoStep", |comp| {
            let s = comp.inst.do_step(t, h)?;
            for p in [event_handling_needed, terminate_simulation, early_return] {
                if !p.is_null() {
                    *p = false;
                }
            }
            if !last_successful_time.is_null() {
                *last_successful_time = comp.inst.last_successful_time;
            }
            Ok(s)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat64(c: Inst, vr: *const Vr, nvr: usize, values: *mut f64, n: usize) -> c_int {
    // SAFETY: see `with` and `slice`.
    unsafe {
        with(c, "fmi3GetFloat64", |comp| {
            comp.inst
                .get_numbers(slice(vr, nvr), Ty::Float64, slice_mut(values, n))?;
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat64(c: Inst, vr: *const Vr, nvr: usize, values: *const f64, n: usize) -> c_int {
    // SAFETY: see `with` and `slice`.
    unsafe {
        with(c, "fmi3SetFloat64", |comp| {
            comp.inst
                .set_numbers(slice(vr, nvr), Ty::Float64, slice(values, n), None)?;
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt64(c: Inst, vr: *const Vr, nvr: usize, values: *mut i64, n: usize) -> c_int {
    // SAFETY: see `with` and `slice`.
    unsafe {
        with(c, "fmi3GetInt64", |comp| {
            let x = comp.inst.get_ints(slice(vr, nvr))?;
            if x.len() != n {
                return Err(format!("{n} values asked for, the variables have {}", x.len()));
            }
            slice_mut(values, n).copy_from_slice(&x);
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt64(c: Inst, vr: *const Vr, nvr: usize, values: *const i64, n: usize) -> c_int {
    // SAFETY: see `with` and `slice`.
    unsafe {
        with(c, "fmi3SetInt64", |comp| {
            let ints = slice(values, n);
            let nums: Vec<f64> = ints.iter().map(|&v| v as f64).collect();
            comp.inst.set_numbers(slice(vr, nvr), Ty::Int64, &nums, Some(ints))?;
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBoolean(c: Inst, vr: *const Vr, nvr: usize, values: *mut bool, n: usize) -> c_int {
    // SAFETY: see `with` and `slice`.
    unsafe {
        with(c, "fmi3GetBoolean", |comp| {
            let mut x = vec![0.0; n];
            comp.inst.get_numbers(slice(vr, nvr), Ty::Bool, &mut x)?;
            for (o, v) in slice_mut(values, n).iter_mut().zip(x) {
                *o = v != 0.0;
            }
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBoolean(c: Inst, vr: *const Vr, nvr: usize, values: *const bool, n: usize) -> c_int {
    // SAFETY: see `with` and `slice`.
    unsafe {
        with(c, "fmi3SetBoolean", |comp| {
            let nums: Vec<f64> = slice(values, n).iter().map(|&v| f64::from(u8::from(v))).collect();
            comp.inst.set_numbers(slice(vr, nvr), Ty::Bool, &nums, None)?;
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetString(
    c: Inst,
    vr: *const Vr,
    nvr: usize,
    values: *mut *const c_char,
    n: usize,
) -> c_int {
    // SAFETY: see `with` and `slice`.
    unsafe {
        with(c, "fmi3GetString", |comp| {
            let x = comp.inst.get_strings(slice(vr, nvr))?;
            comp.strings = x.into_iter().map(|s| CString::new(s).unwrap_or_default()).collect();
            for (o, s) in slice_mut(values, n).iter_mut().zip(&comp.strings) {
                *o = s.as_ptr();
            }
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetString(
    c: Inst,
    vr: *const Vr,
    nvr: usize,
    values: *const *const c_char,
    n: usize,
) -> c_int {
    // SAFETY: see `with` and `slice`.
    unsafe {
        with(c, "fmi3SetString", |comp| {
            let vals: Vec<String> = slice(values, n).iter().map(|&p| text(p)).collect();
            comp.inst.set_strings(slice(vr, nvr), &vals)?;
            Ok(Status::Ok)
        })
    }
}

/// Get and set functions of types this FMU has no variables of: fine for none, else an error.
macro_rules! no_vars_of {
    ($($get:ident, $set:ident: $t:ty;)*) => {$(
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $get(c: Inst, _vr: *const Vr, nvr: usize, _values: *mut $t, _n: usize) -> c_int {
            // SAFETY: see `with`.
            unsafe { with(c, stringify!($get), |_| if nvr == 0 { Ok(Status::Ok) } else {
                Err(concat!("this FMU has no variables of this type (", stringify!($t), ")").into())
            }) }
        }
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $set(c: Inst, _vr: *const Vr, nvr: usize, _values: *const $t, _n: usize) -> c_int {
            // SAFETY: see `with`.
            unsafe { with(c, stringify!($set), |_| if nvr == 0 { Ok(Status::Ok) } else {
                Err(concat!("this FMU has no variables of this type (", stringify!($t), ")").into())
            }) }
        }
    )*};
}

no_vars_of! {
    fmi3GetFloat32, fmi3SetFloat32: f32;
    fmi3GetInt8, fmi3SetInt8: i8;
    fmi3GetUInt8, fmi3SetUInt8: u8;
    fmi3GetInt16, fmi3SetInt16: i16;
    fmi3GetUInt16, fmi3SetUInt16: u16;
    fmi3GetInt32, fmi3SetInt32: i32;
    fmi3GetUInt32, fmi3SetUInt32: u32;
    fmi3GetUInt64, fmi3SetUInt64: u64;
    fmi3GetClock, fmi3SetClock: bool;
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBinary(
    c: Inst,
    _vr: *const Vr,
    nvr: usize,
    _sizes: *mut usize,
    _values: *mut *const u8,
    _n: usize,
) -> c_int {
    // SAFETY: see `with`.
    unsafe {
        with(c, "fmi3GetBinary", |_| {
            if nvr == 0 {
                Ok(Status::Ok)
            } else {
                Err("this FMU has no Binary variables".into())
            }
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBinary(
    c: Inst,
    _vr: *const Vr,
    nvr: usize,
    _sizes: *const usize,
    _values: *const *const u8,
    _n: usize,
) -> c_int {
    // SAFETY: see `with`.
    unsafe {
        with(c, "fmi3SetBinary", |_| {
            if nvr == 0 {
                Ok(Status::Ok)
            } else {
                Err("this FMU has no Binary variables".into())
            }
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFMUState(c: Inst, state: *mut *mut c_void) -> c_int {
    // SAFETY: see `with`; `state` is the importer's out-pointer.
    unsafe { with(c, "fmi3GetFMUState", |comp| get_state(comp, state)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFMUState(c: Inst, state: *mut c_void) -> c_int {
    // SAFETY: see `with`.
    unsafe { with(c, "fmi3SetFMUState", |comp| set_state(comp, state)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeFMUState(c: Inst, state: *mut *mut c_void) -> c_int {
    // SAFETY: see `with`.
    unsafe { with(c, "fmi3FreeFMUState", |_| free_state(state)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(c: Inst, state: *mut c_void, size: *mut usize) -> c_int {
    // SAFETY: see `with`.
    unsafe { with(c, "fmi3SerializedFMUStateSize", |_| state_size(state, size)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializeFMUState(c: Inst, state: *mut c_void, out: *mut u8, size: usize) -> c_int {
    // SAFETY: see `with`.
    unsafe { with(c, "fmi3SerializeFMUState", |_| serialize(state, out, size)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    c: Inst,
    bytes: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> c_int {
    // SAFETY: see `with`.
    unsafe { with(c, "fmi3DeserializeFMUState", |_| deserialize(bytes, size, state)) }
}

/// Functions of the API this FMU does not provide: an error saying why.
macro_rules! refused {
    ($($name:ident($($arg:ident: $t:ty),*) => $why:literal;)*) => {$(
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(instance: Inst, $($arg: $t),*) -> c_int {
            $(let _ = $arg;)*
            // SAFETY: see `with`.
            unsafe { with(instance, stringify!($name), |_| Err($why.into())) }
        }
    )*};
}

refused! {
    fmi3GetNumberOfVariableDependencies(_vr: Vr, _n: *mut usize) =>
        "dependencies are in the modelDescription.xml (outputs depend on no input within a step)";
    fmi3GetVariableDependencies(_vr: Vr, _ed: *mut usize, _ind: *mut Vr, _ei: *mut usize, _kinds: *mut c_int, _n: usize) =>
        "dependencies are in the modelDescription.xml (outputs depend on no input within a step)";
    fmi3GetDirectionalDerivative(_u: *const Vr, _nu: usize, _k: *const Vr, _nk: usize, _s: *const f64, _ns: usize, _o: *mut f64, _no: usize) =>
        "this FMU provides no directional derivatives (providesDirectionalDerivatives is not set)";
    fmi3GetAdjointDerivative(_u: *const Vr, _nu: usize, _k: *const Vr, _nk: usize, _s: *const f64, _ns: usize, _o: *mut f64, _no: usize) =>
        "this FMU provides no adjoint derivatives (providesAdjointDerivatives is not set)";
    fmi3EnterConfigurationMode() => "this FMU has no structural parameters";
    fmi3ExitConfigurationMode() => "this FMU has no structural parameters";
    fmi3GetIntervalDecimal(_vr: *const Vr, _n: usize, _i: *mut f64, _q: *mut c_int) => "this FMU has no clocks";
    fmi3GetIntervalFraction(_vr: *const Vr, _n: usize, _c: *mut u64, _r: *mut u64, _q: *mut c_int) => "this FMU has no clocks";
    fmi3GetShiftDecimal(_vr: *const Vr, _n: usize, _s: *mut f64) => "this FMU has no clocks";
    fmi3GetShiftFraction(_vr: *const Vr, _n: usize, _c: *mut u64, _r: *mut u64) => "this FMU has no clocks";
    fmi3SetIntervalDecimal(_vr: *const Vr, _n: usize, _i: *const f64) => "this FMU has no clocks";
    fmi3SetIntervalFraction(_vr: *const Vr, _n: usize, _c: *const u64, _r: *const u64) => "this FMU has no clocks";
    fmi3SetShiftDecimal(_vr: *const Vr, _n: usize, _s: *const f64) => "this FMU has no clocks";
    fmi3SetShiftFraction(_vr: *const Vr, _n: usize, _c: *const u64, _r: *const u64) => "this FMU has no clocks";
    fmi3EvaluateDiscreteStates() => "this FMU has no event mode";
    fmi3UpdateDiscreteStates(_a: *mut bool, _b: *mut bool, _c2: *mut bool, _d: *mut bool, _e: *mut bool, _f: *mut f64) => "this FMU has no event mode";
    fmi3EnterEventMode() => "this FMU has no event mode (hasEventMode is not set)";
    fmi3GetOutputDerivatives(_vr: *const Vr, _n: usize, _o: *const c_int, _v: *mut f64, _nv: usize) =>
        "this FMU gives no output derivatives (maxOutputDerivativeOrder is 0)";
    fmi3ActivateModelPartition(_clock: Vr, _t: f64) => "this FMU is not for scheduled execution";
    fmi3EnterContinuousTimeMode() => "this FMU is not for model exchange";
    fmi3CompletedIntegratorStep(_a: bool, _b: *mut bool, _c2: *mut bool) => "this FMU is not for model exchange";
    fmi3SetTime(_t: f64) => "this FMU is not for model exchange";
    fmi3SetContinuousStates(_x: *const f64, _n: usize) => "this FMU is not for model exchange";
    fmi3GetContinuousStateDerivatives(_x: *mut f64, _n: usize) => "this FMU is not for model exchange";
    fmi3GetEventIndicators(_x: *mut f64, _n: usize) => "this FMU is not for model exchange";
    fmi3GetContinuousStates(_x: *mut f64, _n: usize) => "this FMU is not for model exchange";
    fmi3GetNominalsOfContinuousStates(_x: *mut f64, _n: usize) => "this FMU is not for model exchange";
    fmi3GetNumberOfEventIndicators(_n: *mut usize) => "this FMU is not for model exchange";
    fmi3GetNumberOfContinuousStates(_n: *mut usize) => "this FMU is not for model exchange";
}

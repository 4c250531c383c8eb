//! The FMI 2.0 co-simulation functions (FMI 2.0.4, sections 2.1 and 4).
//!
//! Every function checks its instance pointer, runs [`crate::guarded`], and logs the
//! reason of any error through the importer's logger before returning the status.

#![allow(non_snake_case, clippy::missing_safety_doc)]

use crate::cabi::{
    Component, deserialize, free_state, get_state, serialize, set_state, slice, slice_mut, state_size, text, with,
};
use crate::{Instance, Status, guarded};
use shipland_fmi::export::manifest::Ty;
use std::ffi::{CString, c_char, c_int, c_uint, c_void};
use std::path::PathBuf;

type Logger = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

#[repr(C)]
#[derive(Clone, Copy)]
pub struct CallbackFunctions {
    pub logger: Option<Logger>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    pub component_environment: *mut c_void,
}

/// The folder of a `file:` URI (`file:///a/b`, `file:/a/b`, `file://localhost/a/b`).
pub fn uri_to_path(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file://localhost")
        .or_else(|| uri.strip_prefix("file://"))
        .or_else(|| uri.strip_prefix("file:"))
        .ok_or_else(|| format!("the resource location {uri:?} is not a file: URI"))?;
    let mut bytes = Vec::new();
    let b = rest.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            let h = std::str::from_utf8(&b[i + 1..i + 3])
                .ok()
                .and_then(|h| u8::from_str_radix(h, 16).ok());
            if let Some(h) = h {
                bytes.push(h);
                i += 3;
                continue;
            }
        }
        bytes.push(b[i]);
        i += 1;
    }
    Ok(PathBuf::from(String::from_utf8_lossy(&bytes).into_owned()))
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: c_int,
    logging_on: c_int,
) -> *mut c_void {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    // SAFETY: the importer's callbacks, valid for the instance's life; copied.
    let cb = unsafe { *functions };
    // SAFETY: NUL-terminated strings from the importer.
    let (name, guid, location) = unsafe { (text(instance_name), text(guid), text(resource_location)) };
    let cname = CString::new(name.clone()).unwrap_or_default();
    let sink_cb = cb;
    let sink_name = cname.clone();
    let sink: crate::Sink = std::rc::Rc::new(move |status, category, message| {
        if let Some(log) = sink_cb.logger {
            let cat = CString::new(category).unwrap_or_default();
            let msg = CString::new(message.replace('\0', " ")).unwrap_or_default();
            // SAFETY: the importer's logger, called with its environment, our name,
            // and a "%s" format with one string, as FMI 2.0 asks.
            unsafe {
                log(
                    sink_cb.component_environment,
                    sink_name.as_ptr(),
                    status as c_int,
                    cat.as_ptr(),
                    c"%s".as_ptr(),
                    msg.as_ptr(),
                )
            };
        }
    });
    let fail = |sink: &crate::Sink, m: String| {
        sink(Status::Error, "logStatusError", &format!("fmi2Instantiate: {m}"));
        std::ptr::null_mut()
    };
    if fmu_type != 1 {
        return fail(
            &sink,
            "this FMU is for co-simulation only (fmuType must be fmi2CoSimulation)".into(),
        );
    }
    let path = match uri_to_path(&location) {
        Ok(p) => p,
        Err(e) => return fail(&sink, e),
    };
    let r = guarded(|| Instance::new(&name, &guid, &path, sink.clone(), logging_on != 0));
    match r {
        Ok(inst) => Box::into_raw(Box::new(Component {
            inst,
            strings: Vec::new(),
        })) as *mut c_void,
        Err(e) => fail(&sink, e),
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) {
    if !c.is_null() {
        // SAFETY: a pointer fmi2Instantiate made with Box::into_raw, freed once.
        drop(unsafe { Box::from_raw(c as *mut Component) });
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: *mut c_void,
    logging_on: c_int,
    _n: usize,
    _categories: *const *const c_char,
) -> c_int {
    // SAFETY: see `with`.
    unsafe {
        with(c, "fmi2SetDebugLogging", |comp| {
            comp.inst.logging_on = logging_on != 0;
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: *mut c_void,
    _tolerance_defined: c_int,
    _tolerance: f64,
    start_time: f64,
    _stop_time_defined: c_int,
    _stop_time: f64,
) -> c_int {
    // SAFETY: see `with`.
    unsafe {
        with(c, "fmi2SetupExperiment", |_| {
            if start_time != 0.0 {
                return Err(format!(
                    "the start time is {start_time} s; a shipland model starts at 0 s"
                ));
            }
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: *mut c_void) -> c_int {
    // SAFETY: see `with`.
    unsafe {
        with(c, "fmi2EnterInitializationMode", |comp| {
            comp.inst.enter_initialization(0.0).map(|_| Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: *mut c_void) -> c_int {
    // SAFETY: see `with`.
    unsafe {
        with(c, "fmi2ExitInitializationMode", |comp| {
            comp.inst.exit_initialization().map(|_| Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: *mut c_void) -> c_int {
    // SAFETY: see `with`.
    unsafe { with(c, "fmi2Terminate", |comp| comp.inst.terminate().map(|_| Status::Ok)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: *mut c_void) -> c_int {
    // SAFETY: see `with`.
    unsafe {
        with(c, "fmi2Reset", |comp| {
            comp.inst.reset();
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(c: *mut c_void, vr: *const c_uint, nvr: usize, value: *mut f64) -> c_int {
    // SAFETY: see `with` and `slice`.
    unsafe {
        with(c, "fmi2GetReal", |comp| {
            comp.inst
                .get_numbers(slice(vr, nvr), Ty::Float64, slice_mut(value, nvr))?;
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(c: *mut c_void, vr: *const c_uint, nvr: usize, value: *mut c_int) -> c_int {
    // SAFETY: see `with` and `slice`.
    unsafe {
        with(c, "fmi2GetInteger", |comp| {
            let x = comp.inst.get_ints(slice(vr, nvr))?;
            for (o, (v, r)) in slice_mut(value, nvr).iter_mut().zip(x.iter().zip(slice(vr, nvr))) {
                *o = c_int::try_from(*v)
                    .map_err(|_| format!("vr {r}: {v} does not fit fmi2Integer (32 bits); export as FMI 3.0"))?;
            }
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(c: *mut c_void, vr: *const c_uint, nvr: usize, value: *mut c_int) -> c_int {
    // SAFETY: see `with` and `slice`.
    unsafe {
        with(c, "fmi2GetBoolean", |comp| {
            let mut x = vec![0.0; nvr];
            comp.inst.get_numbers(slice(vr, nvr), Ty::Bool, &mut x)?;
            for (o, v) in slice_mut(value, nvr).iter_mut().zip(x) {
                *o = c_int::from(v != 0.0);
            }
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: *mut c_void,
    vr: *const c_uint,
    nvr: usize,
    value: *mut *const c_char,
) -> c_int {
    // SAFETY: see `with` and `slice`.
    unsafe {
        with(c, "fmi2GetString", |comp| {
            let x = comp.inst.get_strings(slice(vr, nvr))?;
            comp.strings = x.into_iter().map(|s| CString::new(s).unwrap_or_default()).collect();
            for (o, s) in slice_mut(value, nvr).iter_mut().zip(&comp.strings) {
                *o = s.as_ptr();
            }
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(c: *mut c_void, vr: *const c_uint, nvr: usize, value: *const f64) -> c_int {
    // SAFETY: see `with` and `slice`.
    unsafe {
        with(c, "fmi2SetReal", |comp| {
            comp.inst
                .set_numbers(slice(vr, nvr), Ty::Float64, slice(value, nvr), None)?;
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(c: *mut c_void, vr: *const c_uint, nvr: usize, value: *const c_int) -> c_int {
    // SAFETY: see `with` and `slice`.
    unsafe {
        with(c, "fmi2SetInteger", |comp| {
            let ints: Vec<i64> = slice(value, nvr).iter().map(|&v| i64::from(v)).collect();
            let nums: Vec<f64> = ints.iter().map(|&v| v as f64).collect();
            comp.inst.set_numbers(slice(vr, nvr), Ty::Int64, &nums, Some(&ints))?;
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(c: *mut c_void, vr: *const c_uint, nvr: usize, value: *const c_int) -> c_int {
    // SAFETY: see `with` and `slice`.
    unsafe {
        with(c, "fmi2SetBoolean", |comp| {
            let nums: Vec<f64> = slice(value, nvr).iter().map(|&v| f64::from(u8::from(v != 0))).collect();
            comp.inst.set_numbers(slice(vr, nvr), Ty::Bool, &nums, None)?;
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: *mut c_void,
    vr: *const c_uint,
    nvr: usize,
    value: *const *const c_char,
) -> c_int {
    // SAFETY: see `with` and `slice`.
    unsafe {
        with(c, "fmi2SetString", |comp| {
            let vals: Vec<String> = slice(value, nvr).iter().map(|&p| text(p)).collect();
            comp.inst.set_strings(slice(vr, nvr), &vals)?;
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(c: *mut c_void, t: f64, h: f64, _no_set_prior: c_int) -> c_int {
    // SAFETY: see `with`.
    unsafe { with(c, "fmi2DoStep", |comp| comp.inst.do_step(t, h)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: *mut c_void) -> c_int {
    // SAFETY: see `with`.
    unsafe {
        with(c, "fmi2CancelStep", |_| {
            Err("doStep never runs asynchronously here; nothing to cancel".into())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: *mut c_void, state: *mut *mut c_void) -> c_int {
    // SAFETY: see `with`; `state` is the importer's out-pointer.
    unsafe { with(c, "fmi2GetFMUstate", |comp| get_state(comp, state)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: *mut c_void, state: *mut c_void) -> c_int {
    // SAFETY: see `with`.
    unsafe { with(c, "fmi2SetFMUstate", |comp| set_state(comp, state)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: *mut c_void, state: *mut *mut c_void) -> c_int {
    // SAFETY: see `with`.
    unsafe { with(c, "fmi2FreeFMUstate", |_| free_state(state)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: *mut c_void, state: *mut c_void, size: *mut usize) -> c_int {
    // SAFETY: see `with`.
    unsafe { with(c, "fmi2SerializedFMUstateSize", |_| state_size(state, size)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(c: *mut c_void, state: *mut c_void, out: *mut u8, size: usize) -> c_int {
    // SAFETY: see `with`.
    unsafe { with(c, "fmi2SerializeFMUstate", |_| serialize(state, out, size)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: *mut c_void,
    bytes: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> c_int {
    // SAFETY: see `with`.
    unsafe { with(c, "fmi2DeSerializeFMUstate", |_| deserialize(bytes, size, state)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: *mut c_void,
    _unknown: *const c_uint,
    _n_unknown: usize,
    _known: *const c_uint,
    _n_known: usize,
    _dv_known: *const f64,
    _dv_unknown: *mut f64,
) -> c_int {
    // SAFETY: see `with`.
    unsafe {
        with(c, "fmi2GetDirectionalDerivative", |_| {
            Err("this FMU provides no directional derivatives (providesDirectionalDerivative is not set)".into())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: *mut c_void,
    _vr: *const c_uint,
    _nvr: usize,
    _order: *const c_int,
    _value: *const f64,
) -> c_int {
    // SAFETY: see `with`.
    unsafe {
        with(c, "fmi2SetRealInputDerivatives", |_| {
            Err("this FMU does not interpolate inputs (canInterpolateInputs is not set)".into())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: *mut c_void,
    _vr: *const c_uint,
    _nvr: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> c_int {
    // SAFETY: see `with`.
    unsafe {
        with(c, "fmi2GetRealOutputDerivatives", |_| {
            Err("this FMU gives no output derivatives (maxOutputDerivativeOrder is 0)".into())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: *mut c_void, _kind: c_int, _value: *mut c_int) -> c_int {
    // SAFETY: see `with`.
    unsafe {
        with(c, "fmi2GetStatus", |_| {
            Err("doStep never returns fmi2Pending here".into())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: *mut c_void, kind: c_int, value: *mut f64) -> c_int {
    // SAFETY: see `with`.
    unsafe {
        with(c, "fmi2GetRealStatus", |comp| {
            if kind != 2 || value.is_null() {
                return Err("only fmi2LastSuccessfulTime is a real status".into());
            }
            *value = comp.inst.last_successful_time;
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(c: *mut c_void, _kind: c_int, _value: *mut c_int) -> c_int {
    // SAFETY: see `with`.
    unsafe { with(c, "fmi2GetIntegerStatus", |_| Err("there is no integer status".into())) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: *mut c_void, kind: c_int, value: *mut c_int) -> c_int {
    // SAFETY: see `with`.
    unsafe {
        with(c, "fmi2GetBooleanStatus", |_| {
            if kind != 3 || value.is_null() {
                return Err("only fmi2Terminated is a boolean status".into());
            }
            *value = 0;
            Ok(Status::Ok)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(c: *mut c_void, _kind: c_int, _value: *mut *const c_char) -> c_int {
    // SAFETY: see `with`.
    unsafe { with(c, "fmi2GetStringStatus", |_| Err("there is no string status".into())) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_uris_become_paths() {
        for (uri, path) in [
            ("file:///tmp/a%20b/resources", "/tmp/a b/resources"),
            ("file:/tmp/x/resources/", "/tmp/x/resources/"),
            ("file://localhost/tmp/y", "/tmp/y"),
        ] {
            assert_eq!(uri_to_path(uri).unwrap(), PathBuf::from(path), "{uri}");
        }
        assert!(uri_to_path("http://x/y").is_err());
    }
}

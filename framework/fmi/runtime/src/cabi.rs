//! What the FMI 2.0 and 3.0 functions share at the C boundary: the instance behind
//! a pointer, guarded calls, arrays and strings from the importer, FMU states.

use crate::{Instance, Status, guarded};
use std::ffi::{CStr, CString, c_char, c_int, c_void};

/// What an instance pointer (`fmi2Component`, `fmi3Instance`) points to.
pub struct Component {
    pub inst: Instance,
    /// Strings handed out by the string getters, valid until the next call.
    pub strings: Vec<CString>,
}

pub const ERROR: c_int = 3;

/// A NUL-terminated string from the importer (empty for null).
pub unsafe fn text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: the importer passes NUL-terminated strings.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// Runs `f` on the instance behind `c`, logging an error as `what: why`; gives the
/// status. An error in a doStep puts the instance in its error mode.
pub unsafe fn with(c: *mut c_void, what: &str, f: impl FnOnce(&mut Component) -> Result<Status, String>) -> c_int {
    if c.is_null() {
        return ERROR;
    }
    // SAFETY: `c` is a pointer an instantiate function returned, not yet freed.
    let comp = unsafe { &mut *(c as *mut Component) };
    match guarded(|| f(comp)) {
        Ok(s) => s as c_int,
        Err(e) => {
            comp.inst.log(Status::Error, &format!("{what}: {e}"));
            if what.ends_with("DoStep") {
                comp.inst.mode = crate::Mode::Error;
            }
            ERROR
        }
    }
}

/// An array of `n` elements from the importer (empty for null or 0).
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> &'a [T] {
    if n == 0 || p.is_null() {
        &[]
    } else {
        // SAFETY: the importer passes arrays of n elements.
        unsafe { std::slice::from_raw_parts(p, n) }
    }
}

/// An array of `n` elements the importer gives to be filled.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> &'a mut [T] {
    if n == 0 || p.is_null() {
        &mut []
    } else {
        // SAFETY: the importer passes arrays of n elements.
        unsafe { std::slice::from_raw_parts_mut(p, n) }
    }
}

/// An FMU state as handed out: the serialised instance state.
type State = Vec<u8>;

/// getFMUState: a new state, or the one `*state` holds overwritten.
pub unsafe fn get_state(comp: &mut Component, state: *mut *mut c_void) -> Result<Status, String> {
    if state.is_null() {
        return Err("a null FMU state pointer".into());
    }
    let bytes = comp.inst.save_state()?;
    // SAFETY: `*state` is null or a state made here.
    unsafe {
        if (*state).is_null() {
            *state = Box::into_raw(Box::new(bytes)) as *mut c_void;
        } else {
            *(*state as *mut State) = bytes;
        }
    }
    Ok(Status::Ok)
}

/// setFMUState.
pub unsafe fn set_state(comp: &mut Component, state: *mut c_void) -> Result<Status, String> {
    if state.is_null() {
        return Err("a null FMU state".into());
    }
    // SAFETY: a state made by get_state or deserialize.
    comp.inst.load_state(unsafe { &*(state as *const State) })?;
    Ok(Status::Ok)
}

/// freeFMUState.
pub unsafe fn free_state(state: *mut *mut c_void) -> Result<Status, String> {
    // SAFETY: a state made by Box::into_raw here, freed once.
    unsafe {
        if !state.is_null() && !(*state).is_null() {
            drop(Box::from_raw(*state as *mut State));
            *state = std::ptr::null_mut();
        }
    }
    Ok(Status::Ok)
}

/// serializedFMUStateSize.
pub unsafe fn state_size(state: *mut c_void, size: *mut usize) -> Result<Status, String> {
    if state.is_null() || size.is_null() {
        return Err("a null pointer".into());
    }
    // SAFETY: a state made here; `size` the importer's out-pointer.
    unsafe { *size = (*(state as *const State)).len() };
    Ok(Status::Ok)
}

/// serializeFMUState.
pub unsafe fn serialize(state: *mut c_void, out: *mut u8, size: usize) -> Result<Status, String> {
    if state.is_null() {
        return Err("a null FMU state".into());
    }
    // SAFETY: a state made here; `out` has `size` bytes.
    unsafe {
        let s = &*(state as *const State);
        if size < s.len() {
            return Err(format!("the buffer has {size} bytes; the state needs {}", s.len()));
        }
        slice_mut(out, s.len()).copy_from_slice(s);
    }
    Ok(Status::Ok)
}

/// deserializeFMUState.
pub unsafe fn deserialize(bytes: *const u8, size: usize, state: *mut *mut c_void) -> Result<Status, String> {
    if state.is_null() {
        return Err("a null FMU state pointer".into());
    }
    // SAFETY: `bytes` has `size` bytes; `*state` is null or a state made here.
    unsafe {
        let b = slice(bytes, size).to_vec();
        if !b.starts_with(crate::STATE_MAGIC) {
            return Err("these bytes are not a serialised state of a shipland FMU".into());
        }
        if !(*state).is_null() {
            drop(Box::from_raw(*state as *mut State));
        }
        *state = Box::into_raw(Box::new(b)) as *mut c_void;
    }
    Ok(Status::Ok)
}

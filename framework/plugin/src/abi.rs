//! The C ABI between the host (shipland) and a plugin library: one versioned
//! `#[repr(C)]` function table, returned by the library's entry symbol
//! [`ENTRY_SYMBOL`]. Nothing but this table, plain integers, pointers to plain
//! buffers and UTF-8 JSON text crosses the boundary, so host and plugin may be built
//! by different compilers (of the same ABI version).
//!
//! # Handshake
//! The host calls the entry, then checks [`PluginTable::magic`], the
//! [`PluginTable::abi_version`] and that the table and [`CallArgs`] have the sizes it
//! was built with ([`PluginTable::table_size`], [`PluginTable::call_args_size`]);
//! any mismatch refuses the library before a kind is used.
//!
//! # The calls, in order
//! `describe(k)` for each kind (JSON: name, summary, defaults, schema, default rate)
//! → per instance: `build(k, request JSON)` (the instance and its declaration JSON)
//! → at each of its steps `output` then `update`, values crossing as flat buffers
//! laid out by the declaration (see [`crate::codec`]) → `finish` (reports JSON) →
//! `drop_instance`. `save_state` and `load_state` at any time between steps. Every
//! buffer the plugin hands out is an [`RBuf`] the host gives back to `free_buf`.
//!
//! # Status codes
//! [`OK`], [`OK_REPORTS`] (the call made reports: the host fetches them with
//! `take_reports`), [`FAILED`] (the message is in the `err` buffer), [`PANICKED`]
//! (a panic was caught on the plugin's side; the message is in `err`).

use std::ffi::c_void;

/// The entry symbol every plugin library exports.
pub const ENTRY_SYMBOL: &[u8] = b"shipland_plugin_v1\0";

/// The first field of the table: `SHIPPLG1`.
pub const MAGIC: u64 = u64::from_le_bytes(*b"SHIPPLG1");

/// The version of this ABI (the table, and the messages of [`crate::wire`]). A
/// host refuses a library of another. Version 2: `build` answers with the
/// declaration in the framework's state encoding, not JSON (an input's default may
/// be NaN or infinite).
pub const ABI_VERSION: u32 = 2;

pub const OK: i32 = 0;
pub const OK_REPORTS: i32 = 1;
pub const FAILED: i32 = 2;
pub const PANICKED: i32 = 3;

/// Bytes handed from the plugin to the host (a `Vec<u8>` taken apart), given back
/// to the plugin's `free_buf`.
#[repr(C)]
pub struct RBuf {
    pub ptr: *mut u8,
    pub len: usize,
    pub cap: usize,
}

impl RBuf {
    pub const EMPTY: RBuf = RBuf {
        ptr: std::ptr::null_mut(),
        len: 0,
        cap: 0,
    };

    /// Takes a vector apart into a buffer.
    pub fn from_vec(v: Vec<u8>) -> RBuf {
        let mut v = std::mem::ManuallyDrop::new(v);
        RBuf {
            ptr: v.as_mut_ptr(),
            len: v.len(),
            cap: v.capacity(),
        }
    }
}

/// The values of one call: inputs in, outputs out, as flat buffers laid out by the
/// instance's declaration ([`crate::codec::Layout`]).
#[repr(C)]
pub struct CallArgs {
    pub step: u64,
    pub time_ns: u64,
    pub in_f64: *const f64,
    pub n_in_f64: usize,
    pub in_i64: *const i64,
    pub n_in_i64: usize,
    pub in_bytes: *const u8,
    pub n_in_bytes: usize,
    pub in_bytes_lens: *const u32,
    pub n_in_bytes_ports: usize,
    /// One byte per input: 1 when fresh (written at this step).
    pub in_fresh: *const u8,
    pub n_inputs: usize,
    pub out_f64: *mut f64,
    pub n_out_f64: usize,
    pub out_i64: *mut i64,
    pub n_out_i64: usize,
    /// Room for every byte output at its largest.
    pub out_bytes: *mut u8,
    pub n_out_bytes: usize,
    pub out_bytes_lens: *mut u32,
    pub n_out_bytes_ports: usize,
    /// One byte per output, set to 1 by the plugin when it wrote that output.
    pub out_written: *mut u8,
    pub n_outputs: usize,
}

/// What a plugin library offers.
#[repr(C)]
pub struct PluginTable {
    pub magic: u64,
    pub abi_version: u32,
    /// `size_of::<PluginTable>()` as the plugin was built.
    pub table_size: u32,
    /// `size_of::<CallArgs>()` as the plugin was built.
    pub call_args_size: u32,
    pub kind_count: u32,
    /// JSON of kind `kind`: `{name, summary, defaults, schema, origin}`.
    pub describe: unsafe extern "C" fn(kind: u32, out: *mut RBuf) -> i32,
    /// The default rate for these parameters; NaN for none.
    pub default_rate: unsafe extern "C" fn(kind: u32, params: *const u8, len: usize, hz: *mut f64) -> i32,
    /// Builds an instance from a JSON request; `out` gets the declaration (or the
    /// refusal) as JSON, `inst` the instance.
    pub build:
        unsafe extern "C" fn(kind: u32, request: *const u8, len: usize, out: *mut RBuf, inst: *mut *mut c_void) -> i32,
    pub output: unsafe extern "C" fn(inst: *mut c_void, args: *mut CallArgs, err: *mut RBuf) -> i32,
    pub update: unsafe extern "C" fn(inst: *mut c_void, args: *mut CallArgs, err: *mut RBuf) -> i32,
    /// The end of the run; `out` gets every report as JSON.
    pub finish: unsafe extern "C" fn(inst: *mut c_void, time_ns: u64, out: *mut RBuf) -> i32,
    /// Reports made since the last take, as JSON.
    pub take_reports: unsafe extern "C" fn(inst: *mut c_void, out: *mut RBuf) -> i32,
    /// The instance's state; on failure `out` holds the reason.
    pub save_state: unsafe extern "C" fn(inst: *mut c_void, out: *mut RBuf) -> i32,
    pub load_state: unsafe extern "C" fn(inst: *mut c_void, bytes: *const u8, len: usize, err: *mut RBuf) -> i32,
    pub drop_instance: unsafe extern "C" fn(inst: *mut c_void),
    pub free_buf: unsafe extern "C" fn(buf: RBuf),
}

/// The signature of [`ENTRY_SYMBOL`].
pub type Entry = unsafe extern "C" fn() -> *const PluginTable;

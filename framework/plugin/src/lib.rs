//! Run-time plugins for shipland: component kinds compiled into a shared library
//! that a graph names (`plugins: ["…"]`) and then uses by name like built-in kinds.
//!
//! A plugin author depends on this crate alone (it re-exports the framework as
//! [`framework`]), writes kinds as for the framework ([`framework::registry::Kind`]),
//! and exports them:
//!
//! ```ignore
//! // Cargo.toml: [lib] crate-type = ["cdylib"]
//! shipland_plugin::export_plugin!(my_uav::Airframe, my_uav::Autopilot as "my_autopilot");
//! ```
//!
//! Everything a kind declares crosses: its ports with their types and units, its
//! parameters with their defaults and schema, its default rate, its feedthrough and
//! random streams, its reports and its state. The boundary is a C ABI ([`abi`]): one
//! versioned `#[repr(C)]` function table with a layout handshake, port values as flat
//! scalar buffers ([`codec`]), descriptions as JSON ([`wire`]). A panic inside the
//! plugin is caught on its side and becomes an error of its component, with the
//! call, the kind and the library (so build plugins with `panic = "unwind"`, Cargo's
//! default).
//!
//! The host side ([`host::Loader`]) is what the `shipland` program registers; a
//! program of your own that loads plugins does the same with
//! `Registry::set_plugin_loader`.

pub mod abi;
pub mod codec;
pub mod guest;
pub mod host;
pub mod wire;

pub use shipland_framework as framework;

/// Exports component kinds as this library's plugin: writes its entry symbol.
///
/// Each kind is a type implementing [`framework::registry::Kind`], optionally
/// renamed with `as "name"` (for a kind that also exists built in, say).
#[macro_export]
macro_rules! export_plugin {
    (@name $name:literal) => { ::std::option::Option::Some($name) };
    (@name) => { ::std::option::Option::None };
    ($($kind:ty $(as $name:literal)?),+ $(,)?) => {
        /// The entry point the shipland host looks for.
        #[unsafe(no_mangle)]
        pub extern "C" fn shipland_plugin_v1() -> *const $crate::abi::PluginTable {
            fn kinds() -> ::std::vec::Vec<::std::sync::Arc<dyn $crate::framework::registry::KindFactory>> {
                let mut registry = $crate::framework::registry::Registry::new();
                let mut names: ::std::vec::Vec<(&'static str, ::std::option::Option<&'static str>)> =
                    ::std::vec::Vec::new();
                $(
                    registry.register::<$kind>();
                    names.push((
                        <$kind as $crate::framework::registry::Kind>::NAME,
                        $crate::export_plugin!(@name $($name)?),
                    ));
                )+
                $crate::guest::kinds_of(&registry, &names)
            }
            $crate::guest::table(kinds)
        }
    };
}

//! The Silver Fox point-mass aircraft, its engine and its autopilot
//! (`shipland-aircraft`), exported as a plugin under the names
//! `plugin_point_mass_aircraft`, `plugin_engine` and `plugin_autopilot`.
//!
//! The same code as the built-in kinds, on the other side of the plugin boundary:
//! `models/uav/silver_fox_uav_plugin.ron` flies it, a run with it is bit-identical
//! to the native one, and the benchmarks measure what the boundary costs.

shipland_plugin::export_plugin!(
    shipland_aircraft::point_mass::PointMassAircraft as "plugin_point_mass_aircraft",
    shipland_aircraft::engine::Engine as "plugin_engine",
    shipland_aircraft::autopilot::Autopilot as "plugin_autopilot",
);

//! The Aerosonde's kinds (`aerosonde_airframe`, `aerosonde_autopilot`, crate
//! `shipland-aerosonde`) exported as a run-time plugin: `libshipland_aerosonde_plugin.so`,
//! which `models/uav/aerosonde_uav.ron` names (`plugins: ["shipland_aerosonde_plugin"]`).

shipland_plugin::export_plugin!(
    shipland_aerosonde::airframe::AerosondeAirframe,
    shipland_aerosonde::autopilot::AerosondeAutopilot,
);

//! A vehicle's one definition file: the sections every consumer reads.
//!
//! `models/vehicles/silver_fox.ron` holds the whole Silver Fox class UAV in three
//! sections, `airframe` ([`crate::point_mass`]), `engine` ([`crate::engine`]) and
//! `autopilot` ([`crate::autopilot`], whose model of the aircraft is the
//! airframe's and the engine's numbers). In a graph a component takes one with
//! `params_file: "@vehicle#airframe"` (see
//! [`shipland_framework::graph::file::ParamsFiles`]); the kinds' defaults are the
//! same sections of the shipped file, and the planner reads them too
//! (`shipland_planner::problem`).

use crate::autopilot::{AutopilotModel, AutopilotParams};
use crate::engine::EngineParams;
use crate::point_mass::PointMassParams;
use serde::de::DeserializeOwned;
use shipland_framework::graph::params;

/// The shipped Silver Fox class UAV (`models/vehicles/silver_fox.ron`).
pub const SILVER_FOX: &str = include_str!("../../../models/vehicles/silver_fox.ron");

/// The text of section `name` of a vehicle file `text` (a field of its top-level
/// struct).
pub fn section<'a>(text: &'a str, name: &str) -> Result<&'a str, String> {
    if let Some(e) = params::find_entry(text, name) {
        return Ok(e.value);
    }
    let split = params::split(text).map_err(|e| format!("a vehicle file: {e} (at byte {})", e.offset))?;
    let have: Vec<&str> = split.entries.iter().map(|e| e.key).collect();
    Err(format!(
        "a vehicle file has no section `{name}`; its sections: {}",
        have.join(", ")
    ))
}

fn parse<T: DeserializeOwned>(text: &str, name: &str) -> Result<T, String> {
    shipland_framework::graph::file::ron_options()
        .from_str(section(text, name)?)
        .map_err(|e| format!("section `{name}` of a vehicle file: {e}"))
}

/// A vehicle file's sections, parsed.
#[derive(Clone, Debug)]
pub struct Vehicle {
    pub airframe: PointMassParams,
    pub engine: EngineParams,
    pub autopilot: AutopilotParams,
}

impl Vehicle {
    /// Parses a vehicle file (its text).
    pub fn parse(text: &str) -> Result<Vehicle, String> {
        let airframe: PointMassParams = parse(text, "airframe")?;
        let engine: EngineParams = parse(text, "engine")?;
        let autopilot = with_model(text, &airframe, &engine)?;
        let autopilot = shipland_framework::graph::file::ron_options()
            .from_str(&autopilot)
            .map_err(|e| format!("section `autopilot` of a vehicle file: {e}"))?;
        Ok(Vehicle {
            airframe,
            engine,
            autopilot,
        })
    }

    /// The shipped Silver Fox.
    pub fn silver_fox() -> Result<Vehicle, String> {
        Vehicle::parse(SILVER_FOX)
    }
}

/// The autopilot's model of its aircraft: the airframe's and the engine's numbers.
pub fn model_of(airframe: &PointMassParams, engine: &EngineParams) -> AutopilotModel {
    AutopilotModel {
        mass_kg: airframe.mass_kg,
        wing_area_m2: airframe.wing_area_m2,
        cd0: airframe.cd0,
        k_induced: airframe.k_induced,
        thrust_max_n: engine.thrust_max_n,
    }
}

/// The complete parameters of the autopilot of vehicle file `text`: its `autopilot`
/// section with `model` from the `airframe` and `engine` sections (as the UAV
/// subgraph binds them).
pub fn autopilot_text(text: &str) -> Result<String, String> {
    let airframe: PointMassParams = parse(text, "airframe")?;
    let engine: EngineParams = parse(text, "engine")?;
    with_model(text, &airframe, &engine)
}

/// The `autopilot` section of vehicle file `text` with `model` from `airframe`
/// and `engine` (its parsed sections).
fn with_model(text: &str, airframe: &PointMassParams, engine: &EngineParams) -> Result<String, String> {
    let m = model_of(airframe, engine);
    let loops = section(text, "autopilot")?.trim_end();
    let inner = loops
        .strip_suffix(')')
        .ok_or_else(|| "section `autopilot` of a vehicle file is not a struct `( … )`".to_string())?
        .trim_end()
        .trim_end_matches(',');
    Ok(format!(
        "{inner},\n    model: (mass_kg: {:?}, wing_area_m2: {:?}, cd0: {:?}, k_induced: {:?}, thrust_max_n: {:?}),\n)",
        m.mass_kg, m.wing_area_m2, m.cd0, m.k_induced, m.thrust_max_n
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_vehicle_parses_and_its_autopilot_models_it() {
        let v = Vehicle::silver_fox().unwrap();
        assert_eq!(v.autopilot.model.mass_kg, v.airframe.mass_kg);
        assert_eq!(v.autopilot.model.thrust_max_n, v.engine.thrust_max_n);
        assert_eq!(v.autopilot.model.cd0, v.airframe.cd0);
        let e = section(SILVER_FOX, "airfram").unwrap_err();
        assert_eq!(
            e,
            "a vehicle file has no section `airfram`; its sections: airframe, engine, autopilot"
        );
    }
}

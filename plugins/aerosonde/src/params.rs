//! The parameters of the Aerosonde airframe: mass and inertia, geometry, the
//! aerodynamic coefficients of Beard & McLain (*Small Unmanned Aircraft*, 2012,
//! app. E), the propeller, the servos, the stall limit and the initial conditions.
//!
//! Plain data: the kind's schema (doc comments, units, ranges) is derived from these
//! structs, and the shipped defaults are `models/vehicles/aerosonde.ron`. Every
//! coefficient is per radian (angles, and dimensionless rates p b/(2Va), q c/(2Va),
//! r b/(2Va), in rad); ranges are an order of magnitude beyond any small airframe's,
//! to refuse typing errors, not to judge the design.

use serde::{Deserialize, Serialize};
use shipland_framework::component::Vec3;

/// The aerodynamic coefficients of the book's chapter 4 (stability axes for lift and
/// drag, body axes for the rest).
///
/// Roll-moment coefficients C_ℓ are spelled `cell_…` ("ell"), apart from the lift's
/// `cl_…`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AeroCoefficients {
    /// Lift coefficient at zero angle of attack C_L0.
    #[schemars(extend("range" = "[-2, 2]"))]
    pub cl_0: f64,
    /// Lift-curve slope C_Lα.
    ///
    /// 2π for a thin airfoil; a finite wing has less.
    #[schemars(extend("unit" = "1/rad", "range" = "[0.5, 8]"))]
    pub cl_alpha: f64,
    /// Lift per dimensionless pitch rate q c/(2Va), C_Lq.
    #[schemars(extend("unit" = "1/rad", "range" = "[-50, 50]"))]
    pub cl_q: f64,
    /// Lift per elevator deflection C_Lδe.
    #[schemars(extend("unit" = "1/rad", "range" = "[-5, 5]"))]
    pub cl_delta_e: f64,
    /// Sharpness M of the blend between the linear and the flat-plate lift (eq. 4.9).
    ///
    /// At most 150: the blend's exponentials stay finite for any α in (−π, π].
    #[schemars(extend("unit" = "1/rad", "range" = "[1, 150]"))]
    pub blend_m: f64,
    /// Angle α0 at which the blend is half-way from the linear to the flat-plate lift (eq. 4.9).
    #[schemars(extend("unit" = "rad", "range" = "(0, 1.5]"))]
    pub blend_alpha_0: f64,
    /// Parasitic drag coefficient C_Dp of the quadratic drag (eq. 4.11).
    #[schemars(extend("range" = "[0, 1]"))]
    pub cd_p: f64,
    /// Oswald efficiency e of the induced drag (eq. 4.11).
    #[schemars(extend("range" = "(0, 1]"))]
    pub oswald_e: f64,
    /// Zero-α drag C_D0 of the book's *linear* drag model C_D0 + C_Dα α.
    ///
    /// Used only by the linear models (the autopilot's design, the mode checks);
    /// the simulation uses the quadratic drag of eq. 4.11.
    #[schemars(extend("range" = "[0, 1]"))]
    pub cd_0: f64,
    /// Drag slope C_Dα of the book's linear drag model (linear models only, as `cd_0`).
    #[schemars(extend("unit" = "1/rad", "range" = "[-5, 5]"))]
    pub cd_alpha: f64,
    /// Drag per dimensionless pitch rate, C_Dq.
    #[schemars(extend("unit" = "1/rad", "range" = "[-50, 50]"))]
    pub cd_q: f64,
    /// Drag per elevator deflection, C_Dδe.
    #[schemars(extend("unit" = "1/rad", "range" = "[-5, 5]"))]
    pub cd_delta_e: f64,
    /// Pitching moment at zero α, C_m0.
    #[schemars(extend("range" = "[-2, 2]"))]
    pub cm_0: f64,
    /// Pitch stiffness C_mα (negative: statically stable).
    #[schemars(extend("unit" = "1/rad", "range" = "[-20, 20]"))]
    pub cm_alpha: f64,
    /// Pitch damping C_mq.
    #[schemars(extend("unit" = "1/rad", "range" = "[-100, 100]"))]
    pub cm_q: f64,
    /// Elevator power C_mδe (must not be 0: the trim needs it).
    #[schemars(extend("unit" = "1/rad", "range" = "[-20, 20]"))]
    pub cm_delta_e: f64,
    /// Side force at zero sideslip C_Y0.
    #[schemars(extend("range" = "[-2, 2]"))]
    pub cy_0: f64,
    /// Side force per sideslip C_Yβ.
    #[schemars(extend("unit" = "1/rad", "range" = "[-20, 20]"))]
    pub cy_beta: f64,
    /// Side force per dimensionless roll rate, C_Yp.
    #[schemars(extend("unit" = "1/rad", "range" = "[-50, 50]"))]
    pub cy_p: f64,
    /// Side force per dimensionless yaw rate, C_Yr.
    #[schemars(extend("unit" = "1/rad", "range" = "[-50, 50]"))]
    pub cy_r: f64,
    /// Side force per aileron deflection, C_Yδa.
    #[schemars(extend("unit" = "1/rad", "range" = "[-5, 5]"))]
    pub cy_delta_a: f64,
    /// Side force per rudder deflection, C_Yδr.
    #[schemars(extend("unit" = "1/rad", "range" = "[-5, 5]"))]
    pub cy_delta_r: f64,
    /// Rolling moment at zero sideslip, C_ℓ0.
    #[schemars(extend("range" = "[-2, 2]"))]
    pub cell_0: f64,
    /// Dihedral effect C_ℓβ.
    #[schemars(extend("unit" = "1/rad", "range" = "[-20, 20]"))]
    pub cell_beta: f64,
    /// Roll damping C_ℓp.
    #[schemars(extend("unit" = "1/rad", "range" = "[-50, 50]"))]
    pub cell_p: f64,
    /// Rolling moment per dimensionless yaw rate, C_ℓr.
    #[schemars(extend("unit" = "1/rad", "range" = "[-50, 50]"))]
    pub cell_r: f64,
    /// Aileron power C_ℓδa (positive: a positive δa rolls right wing down).
    #[schemars(extend("unit" = "1/rad", "range" = "[-5, 5]"))]
    pub cell_delta_a: f64,
    /// Rolling moment per rudder deflection, C_ℓδr.
    #[schemars(extend("unit" = "1/rad", "range" = "[-5, 5]"))]
    pub cell_delta_r: f64,
    /// Yawing moment at zero sideslip, C_n0.
    #[schemars(extend("range" = "[-2, 2]"))]
    pub cn_0: f64,
    /// Weathercock stability C_nβ.
    #[schemars(extend("unit" = "1/rad", "range" = "[-20, 20]"))]
    pub cn_beta: f64,
    /// Yawing moment per dimensionless roll rate, C_np.
    #[schemars(extend("unit" = "1/rad", "range" = "[-50, 50]"))]
    pub cn_p: f64,
    /// Yaw damping C_nr.
    #[schemars(extend("unit" = "1/rad", "range" = "[-50, 50]"))]
    pub cn_r: f64,
    /// Yawing moment per aileron deflection, C_nδa.
    #[schemars(extend("unit" = "1/rad", "range" = "[-5, 5]"))]
    pub cn_delta_a: f64,
    /// Rudder power C_nδr.
    #[schemars(extend("unit" = "1/rad", "range" = "[-5, 5]"))]
    pub cn_delta_r: f64,
}

/// The propeller. With the engine running (any δt ≥ 0, idle included) the book's
/// simple model: F = ½ ρ S_prop C_prop ((k_motor δt)² − Va²), along the body x axis
/// through the centre of gravity, its torque neglected. After the engine cut the
/// propeller is stopped: the drag of its blades, D = ½ ρ Va² C_D,blade A_blades,
/// along −(air-relative velocity).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Propeller {
    /// Propeller disc area S_prop.
    #[schemars(extend("unit" = "m²", "range" = "(0, 10]"))]
    pub area_m2: f64,
    /// Propeller efficiency coefficient C_prop.
    #[schemars(extend("range" = "(0, 2]"))]
    pub c_prop: f64,
    /// Motor constant k_motor: the slipstream speed at full throttle.
    #[schemars(extend("unit" = "m/s", "range" = "(0, 300]"))]
    pub k_motor_mps: f64,
    /// Planform area of all the blades together, A_blades (blade count × ∫ chord dr,
    /// hub to tip): the reference area of the stopped propeller's drag.
    ///
    /// Used only after the engine cut; the powered model above does not see it.
    #[schemars(extend("unit" = "m²", "range" = "(0, 10]"))]
    pub blade_area_m2: f64,
    /// Drag coefficient C_D,blade of a stopped blade on `blade_area_m2`: a plate
    /// (nearly) normal to the flow, ≈ 1.2 (Hoerner, *Fluid-Dynamic Drag*, 1965).
    ///
    /// Used only after the engine cut.
    #[schemars(extend("range" = "[0, 3]"))]
    pub cd_blade_stopped: f64,
}

/// The servos of the surfaces and the engine's response to the throttle.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Servos {
    /// Deflection limit of the elevator, aileron and rudder, both ways.
    #[schemars(extend("unit" = "deg", "range" = "[1, 60]"))]
    pub limit_deg: f64,
    /// Time constant of the surface servos' first-order lag.
    #[schemars(extend("unit" = "s", "range" = "(0, 2]"))]
    pub tau_s: f64,
    /// Largest rate of a surface servo.
    #[schemars(extend("unit" = "deg/s", "range" = "(0, 5000]"))]
    pub rate_max_deg_s: f64,
    /// Time constant of the engine's first-order lag from the throttle command.
    #[schemars(extend("unit" = "s", "range" = "(0, 10]"))]
    pub throttle_tau_s: f64,
}

/// What the airframe does when the angle of attack passes `alpha_max_deg`.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, schemars::JsonSchema)]
pub enum StallResponse {
    /// Fly on with the book's lift curve; `stalled` is true and the run's summary
    /// reports the time spent beyond the limit and the largest α reached.
    Flag,
    /// Stop the run with an error: the model is not valid beyond the limit.
    Stop,
}

/// Parameters of [`crate::airframe::AerosondeAirframe`]. Defaults:
/// `models/vehicles/aerosonde.ron` (Beard & McLain, app. E).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AerosondeAirframeParams {
    /// Mass m.
    #[schemars(extend("unit" = "kg", "range" = "[0.01, 1000]"))]
    pub mass_kg: f64,
    /// Moment of inertia about the body x axis, J_x.
    #[schemars(extend("unit" = "kg.m2", "range" = "(0, 10000]"))]
    pub jx_kg_m2: f64,
    /// Moment of inertia about the body y axis, J_y.
    #[schemars(extend("unit" = "kg.m2", "range" = "(0, 10000]"))]
    pub jy_kg_m2: f64,
    /// Moment of inertia about the body z axis, J_z.
    #[schemars(extend("unit" = "kg.m2", "range" = "(0, 10000]"))]
    pub jz_kg_m2: f64,
    /// Product of inertia J_xz (J_x J_z − J_xz² must be positive: checked in `build`).
    #[schemars(extend("unit" = "kg.m2", "range" = "[-10000, 10000]"))]
    pub jxz_kg_m2: f64,
    /// Wing area S.
    #[schemars(extend("unit" = "m²", "range" = "[0.001, 100]"))]
    pub wing_area_m2: f64,
    /// Wing span b, also published as `wing_span` (the net's capture region).
    #[schemars(extend("unit" = "m", "range" = "[0.01, 100]"))]
    pub span_m: f64,
    /// Mean aerodynamic chord c.
    #[schemars(extend("unit" = "m", "range" = "[0.001, 20]"))]
    pub chord_m: f64,
    /// The aerodynamic coefficients.
    pub aero: AeroCoefficients,
    /// The propeller.
    pub propeller: Propeller,
    /// The servos and the engine lag.
    pub servos: Servos,
    /// Largest angle of attack of the model's validity: the stall of a real wing of
    /// this kind (the book's blended lift keeps rising to ≈ 24°).
    #[schemars(extend("unit" = "deg", "range" = "[1, 40]"))]
    pub alpha_max_deg: f64,
    /// What happens beyond `alpha_max_deg`.
    pub stall_response: StallResponse,
    /// Approach airspeed, published as `approach_airspeed`: the speed the ground
    /// station asks along the glideslope.
    ///
    /// Above the level stall speed at sea level at `alpha_max_deg` (checked in `build`).
    #[schemars(extend("unit" = "m/s", "range" = "[1, 150]"))]
    pub approach_airspeed_mps: f64,
    /// Position at t = 0 in {U}.
    #[schemars(extend("unit" = "m", "range" = "[-1e7, 1e7]"))]
    pub position_m: Vec3,
    /// Airspeed at t = 0, trimmed (refused below the stall speed at that height).
    #[schemars(extend("unit" = "m/s", "range" = "[1, 150]"))]
    pub airspeed_mps: f64,
    /// Air-relative flight-path angle γ at t = 0, trimmed (refused where the
    /// throttle cannot hold it).
    #[schemars(extend("unit" = "deg", "range" = "[-45, 45]"))]
    pub gamma_deg: f64,
    /// Air-relative heading μ at t = 0, counter-clockwise from East.
    #[schemars(extend("unit" = "deg", "range" = "[-360, 360]"))]
    pub mu_deg: f64,
}

/// The shipped vehicle file, `models/vehicles/aerosonde.ron`: its sections
/// `airframe` and `autopilot` are the kinds' defaults.
pub const AEROSONDE: &str = include_str!("../../../models/vehicles/aerosonde.ron");

/// Section `name` of the shipped vehicle file (a field of its top-level struct).
pub fn shipped_section(name: &str) -> String {
    shipland_framework::graph::params::find_entry(AEROSONDE, name)
        .map(|e| e.value.to_string())
        .unwrap_or_else(|| unreachable!("the shipped models/vehicles/aerosonde.ron has a section `{name}`"))
}

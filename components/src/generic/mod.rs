//! Generic blocks any graph can use, one file per kind.
//!
//! Every kind follows the same pattern: a `…Params` struct (plain data,
//! `deny_unknown_fields`, documented defaults) checked once in `build`, which
//! declares the ports and returns the block; then, at each of the block's steps,
//! `output` writes its outputs from its state (and feedthrough inputs), and `update`
//! advances its state from its inputs. State is one `serde` struct saved with
//! [`shipland_framework::state`].

pub mod constant;
pub mod first_order_lag;
pub mod gain;
pub mod gaussian_noise;
pub mod integrator;
pub mod probe;
pub mod sine;
pub mod step;
pub mod sum;
pub mod unit_convert;
pub mod vec3;

pub use constant::{Constant, ConstantParams};
pub use first_order_lag::{FirstOrderLag, FirstOrderLagParams};
pub use gain::{Gain, GainParams};
pub use gaussian_noise::{GaussianNoise, GaussianNoiseParams};
pub use integrator::{Integrator, IntegratorParams};
pub use probe::{Probe, ProbeParams};
pub use sine::{Sine, SineParams};
pub use step::{Step, StepParams};
pub use sum::{Sum, SumParams};
pub use unit_convert::{UnitConvert, UnitConvertParams};
pub use vec3::{JoinVec3, SplitVec3};

use shipland_framework::registry::Registry;

/// Registers every generic kind.
pub fn register(registry: &mut Registry) {
    registry
        .register::<Constant>()
        .register::<FirstOrderLag>()
        .register::<Gain>()
        .register::<GaussianNoise>()
        .register::<Integrator>()
        .register::<Probe>()
        .register::<Sine>()
        .register::<Step>()
        .register::<Sum>()
        .register::<UnitConvert>()
        .register::<SplitVec3>()
        .register::<JoinVec3>();
}

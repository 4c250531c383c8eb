//! `integrator`: `ẏ = u`, optionally held within limits.
//!
//! Calls: `output` writes the state `y` (it does not read `u`, so the integrator
//! breaks algebraic loops); `update` takes one forward-Euler step on the held
//! input, `y ← clamp(y + dt · u, lower, upper)`. Clamping the state itself means
//! the integrator never winds up: it leaves a limit as soon as `u` turns back.

use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, InputPort, OutputCtx, OutputPort, StepError, UpdateCtx};
use shipland_framework::registry::Kind;

/// Parameters of [`Integrator`].
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct IntegratorParams {
    /// The output `y` at t = 0, in `unit_out`, within the limits.
    pub y0: f64,
    /// The integrator's lowest output, in `unit_out`, e.g. `Some(-1.0)`; `None`: unbounded.
    pub lower: Option<f64>,
    /// The integrator's highest output, in `unit_out`, e.g. `Some(1.0)`; `None`: unbounded.
    pub upper: Option<f64>,
    /// The unit of `u`, e.g. `"m/s"`.
    pub unit_in: String,
    /// The unit of `y`: `unit_in` times seconds, e.g. `"m"`.
    pub unit_out: String,
}

impl Default for IntegratorParams {
    fn default() -> Self {
        IntegratorParams {
            y0: 0.0,
            lower: None,
            upper: None,
            unit_in: "1".to_string(),
            unit_out: "1".to_string(),
        }
    }
}

/// What the integrator remembers between steps.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
struct IntegratorState {
    /// The integral so far, in `unit_out`.
    y: f64,
}

/// Kind `integrator`: `ẏ = u` by forward Euler, `y_{k+1} = y_k + dt · u_k`,
/// clamped to `[lower, upper]`.
///
/// The units are parameters because the output's unit is the input's times a
/// second, which a unit variable cannot express.
///
/// | port    | type  | unit       | rate             | feedthrough         |
/// |---------|-------|------------|------------------|---------------------|
/// | in `u`  | `f64` | `unit_in`  | the block's rate | no (read in update) |
/// | out `y` | `f64` | `unit_out` | the block's rate | no (the state)      |
///
/// ```
/// # use shipland_framework::{harness::Harness, value::Value};
/// # let registry = shipland_components::registry();
/// // Speed to distance: 2 m/s for 1 s.
/// let params = r#"(unit_in: "m/s", unit_out: "m")"#;
/// let mut h = Harness::new(&registry, "integrator", params, 4.0)?;
/// h.set_input("u", Value::F64(2.0))?;
/// for _ in 0..4 {
///     h.step()?;
/// }
/// h.output_only()?; // y at t = 1 s
/// assert_eq!(h.f64("y")?, 2.0);
/// # Ok::<(), String>(())
/// ```
pub struct Integrator {
    dt_s: f64,
    lower: f64,
    upper: f64,
    state: IntegratorState,
    u: InputPort<f64>,
    y: OutputPort<f64>,
}

impl Kind for Integrator {
    const NAME: &'static str = "integrator";
    const SUMMARY: &'static str = "Integrator: dy/dt = u, forward Euler, optional limits";
    type Params = IntegratorParams;
    fn defaults() -> String {
        shipland_framework::registry::defaults_of::<IntegratorParams>()
    }

    fn build(p: IntegratorParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        // Every number is finite: the schema checked it.
        let y0 = p.y0;
        let lower = p.lower.unwrap_or(f64::NEG_INFINITY);
        let upper = p.upper.unwrap_or(f64::INFINITY);
        if lower >= upper {
            return Err(format!(
                "lower must be < upper (got lower = {lower}, upper = {upper}); the range of the integrator's output"
            ));
        }
        if y0 < lower {
            return Err(format!(
                "y0 must be ≥ lower = {lower} (got {y0}); the integrator starts within its limits"
            ));
        }
        if y0 > upper {
            return Err(format!(
                "y0 must be ≤ upper = {upper} (got {y0}); the integrator starts within its limits"
            ));
        }
        let u = b.input::<f64>("u", &p.unit_in, "the rate of change of y");
        let y = b.output::<f64>("y", &p.unit_out, "the integral of u");
        Ok(Box::new(Integrator {
            dt_s: b.dt_s(),
            lower,
            upper,
            state: IntegratorState { y: y0 },
            u,
            y,
        }))
    }
}

impl Component for Integrator {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        ctx.set(self.y, self.state.y);
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        let y = self.state.y + self.dt_s * ctx.input(self.u);
        self.state.y = y.clamp(self.lower, self.upper);
        Ok(())
    }

    shipland_framework::state_in_field!(state);
}

#[cfg(test)]
mod tests {
    use shipland_framework::harness::Harness;
    use shipland_framework::value::{Unit, Value};

    fn bench(params: &str, rate_hz: f64) -> Harness {
        Harness::new(&crate::registry(), "integrator", params, rate_hz).unwrap()
    }

    #[test]
    fn integrates_a_constant_into_a_ramp() {
        let (y0, u, dt) = (1.0, -0.7, 0.01);
        let mut h = bench(&format!("(y0: {y0:?})"), 100.0);
        h.set_input("u", Value::F64(u)).unwrap();
        for n in 0..=300 {
            h.step().unwrap();
            let want = y0 + n as f64 * dt * u;
            // n additions, each rounding by ≤ ε·|y| with |y| ≤ 1.1, plus the same
            // for the reference's own product: well within 2nε·1.1.
            let tol = 2.0 * n as f64 * f64::EPSILON * 1.1;
            let got = h.f64("y").unwrap();
            assert!(
                (got - want).abs() <= tol,
                "t = {} s: y = {got}, want {want} ± {tol:e}",
                n as f64 * dt
            );
        }
    }

    #[test]
    fn holds_at_its_limits_without_winding_up() {
        let mut h = bench("(lower: Some(-0.5), upper: Some(0.25))", 10.0);
        h.set_input("u", Value::F64(1.0)).unwrap();
        let mut ys = Vec::new();
        for _ in 0..6 {
            h.step().unwrap();
            ys.push(h.f64("y").unwrap());
        }
        h.set_input("u", Value::F64(-1.0)).unwrap();
        for _ in 0..10 {
            h.step().unwrap();
            ys.push(h.f64("y").unwrap());
        }
        // Up at 0.1 per step to the upper limit, held there, then down from the limit
        // at once (no stored excess) to the lower limit.
        let max = ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let min = ys.iter().cloned().fold(f64::INFINITY, f64::min);
        assert_eq!((min, max), (-0.5, 0.25));
        assert_eq!(&ys[3..7], [0.25; 4]);
        assert!(ys[7] < 0.25 && (ys[7] - 0.15).abs() < 1e-15, "{ys:?}");
        assert_eq!(*ys.last().unwrap(), -0.5);
    }

    #[test]
    fn its_output_is_the_state_and_its_units_are_parameters() {
        let mut h = bench(r#"(y0: 4.0, unit_in: "m/s", unit_out: "m")"#, 10.0);
        h.set_input("u", Value::F64(100.0)).unwrap();
        h.step().unwrap();
        assert_eq!(h.f64("y").unwrap(), 4.0);
        let d = h.declaration();
        assert!(d.feedthrough.is_empty());
        assert_eq!(
            (&d.inputs[0].port.unit, &d.outputs[0].unit),
            (&Unit::new("m/s"), &Unit::new("m"))
        );
    }

    #[test]
    fn refuses_limits_that_exclude_the_start_or_each_other() {
        let err = |p: &str| Harness::new(&crate::registry(), "integrator", p, 10.0).err().unwrap();
        assert_eq!(
            err("(lower: Some(1.0), upper: Some(1.0))"),
            "lower must be < upper (got lower = 1, upper = 1); the range of the integrator's output"
        );
        assert_eq!(
            err("(y0: -2.0, lower: Some(-1.0))"),
            "y0 must be ≥ lower = -1 (got -2); the integrator starts within its limits"
        );
        assert_eq!(
            err("(y0: 2.0, upper: Some(1.5))"),
            "y0 must be ≤ upper = 1.5 (got 2); the integrator starts within its limits"
        );
        assert_eq!(
            err("(upper: Some(inf))"),
            "upper must be a finite number (got inf); the integrator's highest output, in `unit_out`, e.g. `Some(1.0)`"
        );
    }
}

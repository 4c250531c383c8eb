//! `engine`: a model engine and propeller with first-order spool lag.
//!
//! Calls: `output` writes thrust, shaft speed and fuel flow from the state `n` at
//! `t_n` (it reads no input); `update` reads the throttle and the cut at `t_n` and
//! advances `n` over the period with the throttle held, by the exact solution of
//! the lag.

use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, InputPort, OutputCtx, OutputPort, StepError, UpdateCtx};
use shipland_framework::math;
use shipland_framework::registry::Kind;
use shipland_framework::value::Value;

/// Parameters of [`Engine`]. Defaults: section `engine` of `models/vehicles/silver_fox.ron`.
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EngineParams {
    /// Thrust at full throttle and full shaft speed.
    ///
    /// Up to 20 kN: twice the weight of the heaviest aircraft the airframe takes (1 t).
    #[schemars(extend("unit" = "N", "range" = "(0, 20000]"))]
    pub thrust_max_n: f64,
    /// Engine lag t_δ.
    ///
    /// 0.2–0.5 s for a model engine, a few seconds for a small turbine.
    #[schemars(extend("unit" = "s", "range" = "(0, 10]"))]
    pub t_delta_s: f64,
    /// Shaft speed per unit throttle k_δ, the full-throttle speed n_max.
    ///
    /// Up to 2000 rev/s (120 000 rpm, a small turbine's spool).
    #[schemars(extend("unit" = "rev/s", "range" = "(0, 2000]"))]
    pub k_delta_rev_s: f64,
    /// Fuel flow C_s at full throttle (full power).
    ///
    /// Up to 1 kg/s, ten times what a small turbojet for a 1 t aircraft burns.
    #[schemars(extend("unit" = "kg/s", "range" = "[0, 1]"))]
    pub fuel_flow_max_kg_s: f64,
    /// How the engine runs before t = 0: `Trim`, at the throttle that gives the
    /// thrust its `trim_thrust` input asks at the first step (the airframe's
    /// `trim_thrust`: the thrust that holds its initial flight), or `Given(δT)`.
    ///
    /// It starts in steady state at that throttle.
    pub initial_delta_t: InitialThrottle,
}

/// The throttle the engine has been running at before t = 0.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, schemars::JsonSchema)]
pub enum InitialThrottle {
    /// The steady throttle of the thrust `trim_thrust` gives at the first step.
    Trim,
    /// This throttle, in [0, 1].
    Given(f64),
}

/// What the engine remembers between steps.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
struct EngineState {
    /// Shaft speed, rev/s.
    n: f64,
    /// Whether the engine has been cut (it does not restart).
    stopped: bool,
    /// Whether `n` holds a shaft speed yet (`Trim` sets it at the first output).
    started: bool,
}

/// Kind `engine`: shaft speed with a first-order lag, thrust and fuel flow from it.
///
/// # Model
/// ```text
/// ṅ = (k_δ δT − n) / t_δ                    (paper eq. 1, rev/s)
/// T = T_max (n / n_max)²,  n_max = k_δ       (propeller thrust ∝ n²)
/// fuel_flow = C_s (n / n_max)³               (fuel ∝ shaft power ∝ n³)
/// ```
/// A fixed-pitch propeller's thrust goes with the square of its speed (T = C_T ρ n²
/// D⁴) and the power it absorbs with the cube (P = C_P ρ n³ D⁵); at a constant
/// specific fuel consumption the fuel flow is proportional to that power. So at full
/// throttle, in steady state, T = T_max = 40 N and fuel_flow = C_s = 0.5 g/s
/// (both est.); at throttle δT the steady thrust is T_max δT². The thrust's
/// fall-off with airspeed is not modelled: T_max is read as the thrust available
/// over the approach-to-cruise range (20–25 m/s), not the static thrust.
///
/// δT is clamped to [0, 1]. The lag is discretised exactly for a throttle held over
/// the period (zero-order hold): `n ← n_ss + (n − n_ss) e^(−dt/t_δ)`, `n_ss = k_δ δT`,
/// so a throttle step reaches 1 − e⁻¹ = 63.2 % of its change of **shaft speed** at
/// t = t_δ at any rate (thrust, ∝ n², is then at 40 % of its change from 0).
///
/// **Cut.** When `cut` is true at an update the engine stops for good (an ignition
/// cut; it does not restart in flight, even if `cut` falls again): from then on the
/// throttle is taken as 0 over that very period, the fuel flow is 0 from the next
/// output on (one period later, as every output here is the state), and the shaft
/// speed, with it the thrust, runs down with the engine lag t_δ (the propeller
/// spins down; its windmilling drag is not modelled).
///
/// **Start.** The engine starts in steady state. With `initial_delta_t: Trim` (the
/// shipped default) its throttle is the one whose steady thrust is what the input
/// `trim_thrust` asks at the first step, `δT = √(T_trim / T_max)`
/// ([`crate::trim::throttle_for`]): wired from the airframe's `trim_thrust` (the
/// thrust that holds its initial flight), the aircraft starts trimmed at whatever
/// initial conditions the scenario gives, and an airframe whose initial flight
/// needs more than full thrust is refused at t = 0 with the two figures. That
/// input is direct feedthrough in this mode only (the airframe's output is its
/// state: no loop). `Given(δT)` starts at throttle δT and reads no input.
///
/// # Ports
/// | port | type | unit | rate | feedthrough |
/// |---|---|---|---|---|
/// | in `delta_t` | `f64` | `1` | the block's | no (read in update; clamped to [0, 1]) |
/// | in `cut` (optional, default false) | `bool` | `1` | the block's | no |
/// | in `trim_thrust` (optional, −1: not connected) | `f64` | `N` | the block's | yes with `Trim` (read at the first output only) |
/// | out `thrust` | `f64` | `N` | the block's | no (from the state n) |
/// | out `n` | `f64` | `rev/s` | the block's | no (the state) |
/// | out `fuel_flow` | `f64` | `kg/s` | the block's | no |
///
/// # Example
/// ```
/// # use shipland_framework::{harness::Harness, value::Value};
/// # let registry = shipland_aircraft::registry();
/// let mut h = Harness::new(&registry, "engine", "(initial_delta_t: Given(0.0))", 100.0)?;
/// h.set_input("delta_t", Value::F64(1.0))?;
/// for _ in 0..30 {
///     h.step()?;
/// }
/// h.output_only()?; // t = t_δ = 0.3 s: 63.2 % of full shaft speed
/// let n_max = 7000.0 / 60.0;
/// assert!((h.f64("n")? / n_max - 0.632).abs() < 1e-3);
/// # Ok::<(), String>(())
/// ```
pub struct Engine {
    thrust_max_n: f64,
    n_max: f64,
    fuel_flow_max: f64,
    /// e^(−dt/t_δ): the fraction of n − n_ss left after one period.
    decay: f64,
    state: EngineState,
    delta_t: InputPort<f64>,
    cut: InputPort<bool>,
    /// `Some` in `Trim` mode.
    trim_thrust: Option<InputPort<f64>>,
    thrust: OutputPort<f64>,
    n: OutputPort<f64>,
    fuel_flow: OutputPort<f64>,
}

impl Kind for Engine {
    const NAME: &'static str = "engine";
    const SUMMARY: &'static str = "Model engine: first-order spool lag, thrust ~ n^2, fuel ~ n^3, engine cut";
    const DEFAULT_RATE_HZ: Option<f64> = Some(100.0);
    type Params = EngineParams;
    fn defaults() -> String {
        crate::vehicle::section(crate::vehicle::SILVER_FOX, "engine")
            .unwrap_or_else(|e| unreachable!("the shipped vehicle file: {e}"))
            .to_string()
    }

    fn build(p: EngineParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        // The schema checked every number against its range.
        let delta_t = b.input::<f64>("delta_t", "1", "throttle, 0…1");
        let cut = b.optional_input::<bool>("cut", "1", "engine cut: stops the engine for good", Value::Bool(false));
        let thrust = b.output::<f64>("thrust", "N", "propeller thrust");
        let n = b.output::<f64>("n", "rev/s", "shaft speed");
        let fuel_flow = b.output::<f64>("fuel_flow", "kg/s", "fuel burnt per second");
        let trim = b.optional_input::<f64>(
            "trim_thrust",
            "N",
            "the thrust to start at in steady state (initial_delta_t: Trim): the airframe's trim_thrust",
            // Not connected: a thrust no airframe asks (a NaN default would not
            // cross a plugin's declaration, which is JSON).
            Value::F64(-1.0),
        );
        let (n0, trim_thrust) = match p.initial_delta_t {
            InitialThrottle::Given(d) if (0.0..=1.0).contains(&d) => (p.k_delta_rev_s * d, None),
            InitialThrottle::Given(d) => {
                return Err(format!("initial_delta_t: Given({d}) must be a throttle within [0, 1]"));
            }
            InitialThrottle::Trim => {
                for o in [thrust, n, fuel_flow] {
                    b.feedthrough(trim, o);
                }
                (f64::NAN, Some(trim))
            }
        };
        Ok(Box::new(Engine {
            thrust_max_n: p.thrust_max_n,
            n_max: p.k_delta_rev_s,
            fuel_flow_max: p.fuel_flow_max_kg_s,
            decay: math::exp(-b.dt_s() / p.t_delta_s),
            state: EngineState {
                n: n0,
                stopped: false,
                started: trim_thrust.is_none(),
            },
            delta_t,
            cut,
            trim_thrust,
            thrust,
            n,
            fuel_flow,
        }))
    }
}

impl Component for Engine {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        if !self.state.started
            && let Some(port) = self.trim_thrust
        {
            let t = ctx.input(port);
            if t.is_nan() || t < 0.0 {
                return Err(StepError(format!(
                    "trim_thrust is {t} N (not connected, or not a thrust) and initial_delta_t is Trim: wire the \
                     airframe's trim_thrust to it, or give initial_delta_t: Given(x)"
                )));
            }
            if !(0.0..=self.thrust_max_n).contains(&t) {
                return Err(StepError(format!(
                    "the initial flight needs {t:.2} N of thrust (trim_thrust), outside the engine's [0, {}] N at \
                     full throttle: the aircraft cannot hold its initial airspeed and flight-path angle; start it \
                     slower, level, or with a stronger engine (thrust_max_n)",
                    self.thrust_max_n
                )));
            }
            self.state.n = self.n_max * math::sqrt(t / self.thrust_max_n);
            self.state.started = true;
        }
        let r = self.state.n / self.n_max;
        ctx.set(self.thrust, self.thrust_max_n * r * r);
        ctx.set(self.n, self.state.n);
        let fuel = if self.state.stopped {
            0.0
        } else {
            self.fuel_flow_max * r * r * r
        };
        ctx.set(self.fuel_flow, fuel);
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        if ctx.input(self.cut) {
            self.state.stopped = true;
        }
        let delta_t = ctx.input(self.delta_t);
        if delta_t.is_nan() {
            return Err(StepError(
                "delta_t is NaN: the throttle must be a number in [0, 1]".into(),
            ));
        }
        let throttle = if self.state.stopped {
            0.0
        } else {
            delta_t.clamp(0.0, 1.0)
        };
        let n_ss = self.n_max * throttle;
        self.state.n = n_ss + (self.state.n - n_ss) * self.decay;
        Ok(())
    }

    shipland_framework::state_in_field!(state);
}

#[cfg(test)]
mod tests {
    use super::*;
    use shipland_framework::harness::Harness;

    fn bench(params: &str, rate_hz: f64) -> Harness {
        Harness::new(&crate::registry(), "engine", params, rate_hz).unwrap()
    }

    /// Steps `n` times, then refreshes the outputs (they then show t = n · dt).
    fn run(h: &mut Harness, n: usize) {
        for _ in 0..n {
            h.step().unwrap();
        }
        h.output_only().unwrap();
    }

    const N_MAX: f64 = 116.666_666_666_666_67;

    #[test]
    fn a_throttle_step_reaches_63_percent_of_its_shaft_speed_in_t_delta() {
        // The exact discretisation makes n(t_δ) = n_ss (1 − e⁻¹) at any rate that
        // fits t_δ = 0.3 s in whole steps; only rounding remains (n steps of a few ulp).
        for (rate_hz, steps) in [(100.0, 30), (10.0, 3), (1000.0, 300)] {
            let mut h = bench("(initial_delta_t: Given(0.2))", rate_hz);
            h.set_input("delta_t", Value::F64(0.9)).unwrap();
            run(&mut h, steps);
            let n = h.f64("n").unwrap();
            let (n0, n1) = (0.2 * N_MAX, 0.9 * N_MAX);
            let fraction = (n - n0) / (n1 - n0);
            let want = 1.0 - math::exp(-1.0);
            assert!(
                (fraction - want).abs() < 8.0 * steps as f64 * f64::EPSILON,
                "{rate_hz} Hz: {fraction}, want {want}"
            );
        }
    }

    #[test]
    fn trim_starts_at_the_throttle_of_the_thrust_asked_and_refuses_what_it_cannot_give() {
        // The shipped default: Trim, its trim_thrust feedthrough (read at the first
        // output, before any update).
        let mut h = bench("()", 100.0);
        assert_eq!(h.declaration().feedthrough.len(), 3);
        h.set_input("trim_thrust", Value::F64(9.446)).unwrap();
        h.set_input("delta_t", Value::F64(math::sqrt(9.446 / 40.0))).unwrap();
        h.output_only().unwrap();
        assert!((h.f64("thrust").unwrap() - 9.446).abs() < 1e-12);
        // Steady: the throttle that gives it holds it.
        run(&mut h, 100);
        assert!((h.f64("thrust").unwrap() - 9.446).abs() < 1e-12);
        // Later values of trim_thrust change nothing.
        h.set_input("trim_thrust", Value::F64(30.0)).unwrap();
        run(&mut h, 1);
        assert!((h.f64("thrust").unwrap() - 9.446).abs() < 1e-12);

        let mut h = bench("()", 100.0);
        h.set_input("delta_t", Value::F64(0.5)).unwrap();
        h.set_input("trim_thrust", Value::F64(52.5)).unwrap();
        let e = h.output_only().unwrap_err();
        assert!(
            e.contains(
                "the initial flight needs 52.50 N of thrust (trim_thrust), outside the engine's [0, 40] N at full \
                 throttle: the aircraft cannot hold its initial airspeed and flight-path angle"
            ),
            "{e}"
        );
        let mut h = bench("()", 100.0);
        h.set_input("delta_t", Value::F64(0.5)).unwrap();
        let e = h.output_only().unwrap_err();
        assert!(
            e.contains(
                "trim_thrust is -1 N (not connected, or not a thrust) and initial_delta_t is Trim: wire the airframe's \
                 trim_thrust to it"
            ),
            "{e}"
        );
    }

    #[test]
    fn full_throttle_gives_the_rated_thrust_and_fuel_flow() {
        // 10 s = 33 t_δ: e^(−33) = 5e-15 of the step is left.
        let mut h = bench("(initial_delta_t: Given(0.0))", 100.0);
        assert_eq!(h.declaration().feedthrough, vec![]);
        h.set_input("delta_t", Value::F64(1.0)).unwrap();
        run(&mut h, 1000);
        assert!((h.f64("thrust").unwrap() - 40.0).abs() < 1e-9);
        assert!((h.f64("fuel_flow").unwrap() - 0.0005).abs() < 1e-15);
        // Half throttle: a quarter of the thrust, an eighth of the fuel.
        h.set_input("delta_t", Value::F64(0.5)).unwrap();
        run(&mut h, 1000);
        assert!((h.f64("thrust").unwrap() - 10.0).abs() < 1e-9);
        assert!((h.f64("fuel_flow").unwrap() - 0.0005 / 8.0).abs() < 1e-15);
        // Out-of-range throttles are clamped.
        h.set_input("delta_t", Value::F64(3.0)).unwrap();
        run(&mut h, 1000);
        assert!((h.f64("thrust").unwrap() - 40.0).abs() < 1e-9);
    }

    #[test]
    fn a_cut_stops_the_fuel_at_once_and_the_thrust_with_the_lag_for_good() {
        let mut h = bench("(initial_delta_t: Given(1.0))", 100.0);
        h.set_input("delta_t", Value::F64(1.0)).unwrap();
        h.set_input("cut", Value::Bool(true)).unwrap();
        run(&mut h, 1);
        assert_eq!(h.f64("fuel_flow").unwrap(), 0.0);
        // n decays as e^(−t/t_δ) from n_max, T as its square: at t = t_δ, T = 40 e⁻².
        run(&mut h, 29);
        let t = h.f64("thrust").unwrap();
        let want = 40.0 * math::exp(-2.0);
        assert!((t - want).abs() < 1e-12, "T(t_δ) = {t}, want {want}");
        // Releasing the cut does not restart it.
        h.set_input("cut", Value::Bool(false)).unwrap();
        run(&mut h, 100);
        assert!(h.f64("thrust").unwrap() < 40.0 * math::exp(-2.0 * 130.0 / 30.0) * 1.000_001);
        assert_eq!(h.f64("fuel_flow").unwrap(), 0.0);
    }

    #[test]
    fn bad_parameters_are_refused_by_name() {
        let reg = crate::registry();
        let cases = [
            (
                "(t_delta_s: 0.0)",
                "t_delta_s must be within (0, 10] s (got 0); engine lag t_δ",
            ),
            (
                "(initial_delta_t: Given(1.5))",
                "initial_delta_t: Given(1.5) must be a throttle within [0, 1]",
            ),
            (
                "(fuel_flow_max_kg_s: -0.1)",
                "fuel_flow_max_kg_s must be within [0, 1] kg/s (got -0.1); fuel flow C_s at full throttle (full power)",
            ),
        ];
        for (params, want) in cases {
            assert_eq!(Harness::new(&reg, "engine", params, 100.0).err().unwrap(), want);
        }
    }

    #[test]
    fn a_restored_state_resumes_bit_for_bit() {
        let mut a = bench("()", 100.0);
        a.set_input("trim_thrust", Value::F64(12.0)).unwrap();
        a.set_input("delta_t", Value::F64(0.8)).unwrap();
        run(&mut a, 13);
        a.set_input("cut", Value::Bool(true)).unwrap();
        run(&mut a, 1);
        let mut b = bench("()", 100.0);
        b.load_state(&a.save_state().unwrap()).unwrap();
        b.set_input("delta_t", Value::F64(0.8)).unwrap();
        run(&mut a, 20);
        run(&mut b, 20);
        assert_eq!(a.f64("thrust").unwrap().to_bits(), b.f64("thrust").unwrap().to_bits());
        assert_eq!(b.f64("fuel_flow").unwrap(), 0.0);
    }
}

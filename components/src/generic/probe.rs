//! `probe`: a sink that watches one signal of any type.
//!
//! Calls: `output` does nothing (a probe has no outputs, so it can declare no
//! feedthrough, and must not read its input there); `update` reads `u` as of the
//! step's time, prints `t=… path.u = value` when `print` is on, and folds the value
//! into running statistics; `finish` reports them into the run summary: `last`
//! (any type) and, for scalars, `min`, `max` and `mean` over every step. A graph
//! run makes the update pass at its last step too, so the value at the stop time is
//! included.

use serde::{Deserialize, Serialize};
use shipland_framework::component::{
    AnyValue, Builder, Component, FinishCtx, InputPort, OutputCtx, StepError, UpdateCtx,
};
use shipland_framework::registry::Kind;
use shipland_framework::state::hex;
use shipland_framework::time::Time;
use shipland_framework::value::Value;
use std::io::Write;

/// Parameters of [`Probe`].
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ProbeParams {
    /// Print one line per step to stdout.
    pub print: bool,
}

// Written out, like every kind's, so the default is stated where it is chosen.
#[expect(clippy::derivable_impls, reason = "every Params writes its defaults out")]
impl Default for ProbeParams {
    fn default() -> Self {
        ProbeParams { print: false }
    }
}

/// What the probe has seen so far.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
struct ProbeState {
    /// The latest value read; `None` before the first step.
    last: Option<Value>,
    /// How many scalar values were read (`f64`, `i64` or `bool`).
    count: u64,
    /// Their sum, minimum and maximum (±∞ before the first).
    sum: f64,
    min: f64,
    max: f64,
}

/// Scalar statistics of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Stats {
    min: f64,
    max: f64,
    mean: f64,
}

impl ProbeState {
    fn new() -> ProbeState {
        ProbeState {
            last: None,
            count: 0,
            sum: 0.0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        }
    }

    fn add(&mut self, v: &Value) {
        if let Some(x) = v.as_f64() {
            self.count += 1;
            self.sum += x;
            self.min = self.min.min(x);
            self.max = self.max.max(x);
        }
        match &mut self.last {
            Some(last) => last.clone_from(v),
            None => self.last = Some(v.clone()),
        }
    }

    /// `None` when no scalar was seen.
    fn stats(&self) -> Option<Stats> {
        (self.count > 0).then(|| Stats {
            min: self.min,
            max: self.max,
            mean: self.sum / self.count as f64,
        })
    }
}

/// The printed line for `value` of `path`'s input at `time`.
fn line(time: Time, path: &str, value: &Value) -> String {
    format!("t={time} {path}.u = {value}")
}

/// Kind `probe`: watches `u`, prints it if asked, and reports `last`, `min`,
/// `max` and `mean` at the end of the run.
///
/// `last` is reported as a number or bool for scalars, a list of numbers for
/// `Vec3` and arrays, and text for messages and byte packets (hex).
///
/// | port   | type | unit | rate             | feedthrough         |
/// |--------|------|------|------------------|---------------------|
/// | in `u` | any  | `$u` | the block's rate | no (read in update) |
///
/// ```
/// # use shipland_framework::{harness::Harness, value::Value};
/// # let registry = shipland_components::registry();
/// let mut h = Harness::new(&registry, "probe", "(print: true)", 10.0)?;
/// h.set_input("u", Value::F64(1.5))?;
/// h.step()?; // prints `t=0 s bench.u = 1.5`
/// # Ok::<(), String>(())
/// ```
pub struct Probe {
    print: bool,
    path: String,
    state: ProbeState,
    u: InputPort<AnyValue>,
}

impl Kind for Probe {
    const NAME: &'static str = "probe";
    const SUMMARY: &'static str = "Sink: prints its input and reports its last value, min, max and mean";
    type Params = ProbeParams;
    fn defaults() -> String {
        shipland_framework::registry::defaults_of::<ProbeParams>()
    }

    fn build(p: ProbeParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let u = b.input::<AnyValue>("u", "$u", "the signal to watch");
        Ok(Box::new(Probe {
            print: p.print,
            path: b.path().to_string(),
            state: ProbeState::new(),
            u,
        }))
    }
}

impl Component for Probe {
    fn output(&mut self, _ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        let v = ctx.input(self.u);
        if self.print {
            // A closed stdout (e.g. piped into `head`) must not stop the run.
            let _ = writeln!(std::io::stdout().lock(), "{}", line(ctx.time(), &self.path, v));
        }
        self.state.add(v);
        Ok(())
    }

    fn finish(&mut self, ctx: &mut FinishCtx<'_>) {
        match &self.state.last {
            None => {}
            Some(Value::F64(x)) => ctx.report("last", *x),
            Some(Value::I64(x)) => ctx.report("last", *x),
            Some(Value::Bool(x)) => ctx.report("last", *x),
            Some(Value::Vec3(x)) => ctx.report("last", x.to_vec()),
            Some(Value::Array(x)) => ctx.report("last", x.clone()),
            Some(m @ Value::Message(_)) => ctx.report("last", m.to_string()),
            Some(Value::Bytes(b)) => ctx.report("last", hex(b)),
        }
        if let Some(s) = self.state.stats() {
            ctx.report("min", s.min);
            ctx.report("max", s.max);
            ctx.report("mean", s.mean);
        }
    }

    shipland_framework::state_in_field!(state);
}

#[cfg(test)]
mod tests {
    use super::*;
    use shipland_framework::harness::Harness;

    // The harness has no finish call, so these tests read the statistics `finish`
    // reports from the probe's saved state.
    fn state_after(values: &[Value]) -> ProbeState {
        let mut h = Harness::new(&crate::registry(), "probe", "()", 10.0).unwrap();
        for v in values {
            h.set_input("u", v.clone()).unwrap();
            h.step().unwrap();
        }
        shipland_framework::state::load(&h.component_state().unwrap()).unwrap()
    }

    #[test]
    fn reports_the_min_max_and_mean_of_a_scalar() {
        let values = [1.0, 5.0, -2.0, 4.0].map(Value::F64);
        let s = state_after(&values);
        // Sum 8 over 4 values: every figure exact in binary.
        assert_eq!(
            s.stats(),
            Some(Stats {
                min: -2.0,
                max: 5.0,
                mean: 2.0
            })
        );
        assert_eq!(s.last, Some(Value::F64(4.0)));
    }

    #[test]
    fn non_scalars_have_a_last_value_and_no_statistics() {
        let mut s = ProbeState::new();
        s.add(&Value::Vec3([1.0, 2.0, 3.0]));
        s.add(&Value::Vec3([4.0, 5.0, 6.0]));
        assert_eq!(s.stats(), None);
        assert_eq!(s.last, Some(Value::Vec3([4.0, 5.0, 6.0])));
        assert_eq!(state_after(&[]), ProbeState::new());
    }

    #[test]
    fn reads_its_input_only_in_update() {
        let mut h = Harness::new(&crate::registry(), "probe", "(print: true)", 10.0).unwrap();
        assert!(h.declaration().outputs.is_empty() && h.declaration().feedthrough.is_empty());
        h.set_input("u", Value::F64(2.0)).unwrap();
        h.output_only().unwrap();
        h.step().unwrap();
    }

    #[test]
    fn prints_time_path_and_value() {
        assert_eq!(
            line(Time(250_000_000), "uav1/probe", &Value::F64(-1.5)),
            "t=0.25 s uav1/probe.u = -1.5"
        );
        assert_eq!(
            line(Time(0), "p", &Value::Vec3([1.0, 0.5, 0.0])),
            "t=0 s p.u = (1, 0.5, 0)"
        );
    }
}

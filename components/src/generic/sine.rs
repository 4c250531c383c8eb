//! `sine`: a sinusoidal source.
//!
//! Calls: `output` evaluates the wave at the step's time; there is no state to
//! advance. The sine is `shipland_framework::math::sin` (libm), the same bits on
//! every machine.

use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, OutputCtx, OutputPort, StepError};
use shipland_framework::math;
use shipland_framework::registry::Kind;

/// Parameters of [`Sine`].
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SineParams {
    /// The wave's peak deviation from `offset`, in `unit`.
    pub amplitude: f64,
    /// The wave's frequency.
    #[schemars(extend("unit" = "Hz", "range" = "[0, inf)"))]
    pub frequency_hz: f64,
    /// The wave's phase at t = 0.
    #[schemars(extend("unit" = "rad"))]
    pub phase_rad: f64,
    /// The wave's mean value, in `unit`.
    pub offset: f64,
    /// The unit of `y` (and of `amplitude` and `offset`); `"1"`: dimensionless.
    pub unit: String,
}

impl Default for SineParams {
    fn default() -> Self {
        SineParams {
            amplitude: 1.0,
            frequency_hz: 1.0,
            phase_rad: 0.0,
            offset: 0.0,
            unit: "1".to_string(),
        }
    }
}

/// Kind `sine`: `y = offset + amplitude · sin(2π · frequency_hz · t + phase_rad)`.
///
/// | port    | type  | unit   | rate             | feedthrough |
/// |---------|-------|--------|------------------|-------------|
/// | out `y` | `f64` | `unit` | the block's rate | —           |
///
/// ```
/// # use shipland_framework::harness::Harness;
/// # let registry = shipland_components::registry();
/// let params = "(amplitude: 2.0, frequency_hz: 0.25, offset: 1.0)";
/// let mut h = Harness::new(&registry, "sine", params, 1.0)?;
/// h.step()?; // t = 0 s: at the offset
/// assert_eq!(h.f64("y")?, 1.0);
/// h.step()?; // t = 1 s: a quarter period, at the crest
/// assert_eq!(h.f64("y")?, 3.0);
/// # Ok::<(), String>(())
/// ```
pub struct Sine {
    amplitude: f64,
    /// 2π · frequency_hz, in rad/s.
    omega_rad_s: f64,
    phase_rad: f64,
    offset: f64,
    y: OutputPort<f64>,
}

impl Kind for Sine {
    const NAME: &'static str = "sine";
    const SUMMARY: &'static str = "Sine source: y = offset + amplitude sin(2π f t + phase)";
    type Params = SineParams;
    fn defaults() -> String {
        shipland_framework::registry::defaults_of::<SineParams>()
    }

    fn build(p: SineParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        // The schema checked every number (finite; frequency ≥ 0).
        let (amplitude, frequency_hz, phase_rad, offset) = (p.amplitude, p.frequency_hz, p.phase_rad, p.offset);
        let y = b.output::<f64>("y", &p.unit, "the sine wave");
        Ok(Box::new(Sine {
            amplitude,
            omega_rad_s: math::TAU * frequency_hz,
            phase_rad,
            offset,
            y,
        }))
    }
}

impl Component for Sine {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let arg = self.omega_rad_s * ctx.time_s() + self.phase_rad;
        ctx.set(self.y, self.offset + self.amplitude * math::sin(arg));
        Ok(())
    }

    // Stateless: the output is a function of time alone.
    shipland_framework::stateless!();
}

#[cfg(test)]
mod tests {
    use shipland_framework::harness::Harness;
    use shipland_framework::math::{FRAC_PI_2, PI};

    #[test]
    fn passes_through_its_offset_crest_and_trough_at_known_times() {
        let (a, f, offset) = (2.0, 0.5, 1.0);
        let params = format!("(amplitude: {a:?}, frequency_hz: {f:?}, offset: {offset:?}, unit: \"m\")");
        let mut h = Harness::new(&crate::registry(), "sine", &params, 100.0).unwrap();
        // Zero crossings, crest and trough, by the step at which they fall (t = n / 100 s).
        let expect = [
            (0, offset),
            (50, offset + a),
            (100, offset),
            (150, offset - a),
            (200, offset),
        ];
        let mut n = 0;
        for (at, want) in expect {
            while n <= at {
                h.step().unwrap();
                n += 1;
            }
            let arg = 2.0 * PI * f * (at as f64 / 100.0);
            // The argument carries ~2 rounding errors (2ε·arg); sin adds < 1 ulp, so
            // y is within amplitude · (2ε·arg + ε) + ε·|y| of the exact value.
            let tol = f64::EPSILON * (a * (2.0 * arg + 1.0) + want.abs()) * 2.0;
            let got = h.f64("y").unwrap();
            assert!(
                (got - want).abs() <= tol,
                "t = {} s: y = {got}, want {want} ± {tol:e}",
                at as f64 / 100.0
            );
        }
    }

    #[test]
    fn its_phase_shifts_the_wave() {
        // A phase of π/2 turns the sine into a cosine: at t = 0 it is at its crest.
        let params = format!("(amplitude: 3.0, frequency_hz: 2.0, phase_rad: {FRAC_PI_2:?})");
        let mut h = Harness::new(&crate::registry(), "sine", &params, 8.0).unwrap();
        let cosine = [3.0, 0.0, -3.0, 0.0, 3.0];
        for want in cosine {
            h.step().unwrap();
            let got = h.f64("y").unwrap();
            // Argument ≤ 2π·2·0.5 + π/2 ≈ 8: well within 3 · 8 · 4ε.
            assert!(
                (got - want).abs() < 3.0 * 8.0 * 4.0 * f64::EPSILON,
                "y = {got}, want {want}"
            );
        }
    }

    #[test]
    fn refuses_a_negative_frequency() {
        let err = Harness::new(&crate::registry(), "sine", "(frequency_hz: -1.0)", 10.0)
            .err()
            .unwrap();
        assert_eq!(err, "frequency_hz must be ≥ 0 Hz (got -1); the wave's frequency");
        let err = Harness::new(&crate::registry(), "sine", "(amplitude: NaN)", 10.0)
            .err()
            .unwrap();
        assert_eq!(
            err,
            "amplitude must be a finite number (got NaN); the wave's peak deviation from `offset`, in `unit`"
        );
    }
}

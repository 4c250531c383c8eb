//! `dgps_receiver`: a differential GPS receiver with its own errors, a measurement
//! rate and a latency.
//!
//! The receiver runs at its graph rate (default 100 Hz), faster than it measures
//! (default 5 Hz), so that it can publish each measurement exactly `latency_s`
//! after its instant of validity. Both the measurement period and the latency must
//! be whole numbers of the receiver's period; anything else is refused in `build`
//! with the nearest values that work (never rounded silently).
//!
//! Calls, at each of the receiver's steps at time t:
//! - `output`: publishes every pending measurement whose publication time has come
//!   (t ≥ t_meas + latency) and writes the latest one. With `latency_s = 0` the
//!   measurement is made right here, from `truth` and `common_error` at t, which are
//!   then declared feedthrough; with a latency they are read only in `update`.
//! - `update`: at a measurement instant (t a whole multiple of the measurement
//!   period, counted from t = 0), samples `truth` and `common_error` at t and
//!   queues the measurement (with a latency), then advances the receiver's own
//!   Gauss–Markov error over one measurement period and draws the next white noise.
//!
//! The receiver's own error at the next measurement is kept in the state, drawn in
//! advance, so `output` never draws and gives the same value if called twice.

use crate::gauss_markov::{GaussMarkov, GmStep};
use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, InputPort, OutputCtx, OutputPort, StepError, UpdateCtx, Vec3};
use shipland_framework::registry::Kind;
use shipland_framework::rng::RngStream;
use shipland_framework::time::{Time, fmt_hz, period_ns_of_hz};
use shipland_framework::value::Value;
use std::collections::VecDeque;

/// Parameters of [`DgpsReceiver`]; defaults in `models/sensors/dgps.ron`.
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DgpsReceiverParams {
    /// Measurements per second.
    ///
    /// From one per 1000 s to 1000 Hz; the period must be a whole number of the
    /// receiver's own periods (checked in `build`).
    #[schemars(extend("unit" = "Hz", "range" = "[0.001, 1000]"))]
    pub measurement_rate_hz: f64,
    /// Delay from a measurement's instant of validity to its publication.
    ///
    /// A whole number of the receiver's own periods (checked in `build`).
    #[schemars(extend("unit" = "s", "range" = "[0, 10]"))]
    pub latency_s: f64,
    /// σ per horizontal axis of the receiver's own Gauss–Markov error.
    #[schemars(extend("unit" = "m", "range" = "[0, 100]"))]
    pub receiver_horizontal_sigma_m: f64,
    /// Vertical σ of the receiver's own Gauss–Markov error.
    #[schemars(extend("unit" = "m", "range" = "[0, 100]"))]
    pub receiver_vertical_sigma_m: f64,
    /// Correlation time of the receiver's own error, every axis.
    #[schemars(extend("unit" = "s", "range" = "(0, 1e5]"))]
    pub receiver_tau_s: f64,
    /// σ per horizontal axis of the white noise, fresh at each measurement.
    #[schemars(extend("unit" = "m", "range" = "[0, 100]"))]
    pub white_horizontal_sigma_m: f64,
    /// Vertical σ of the white noise.
    #[schemars(extend("unit" = "m", "range" = "[0, 100]"))]
    pub white_vertical_sigma_m: f64,
}

/// One measurement, from its instant of validity on.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
struct Measurement {
    /// Instant of validity, ns since the start of the run.
    measured_at_ns: u64,
    /// Measured position, {U} [m].
    position: Vec3,
    /// Its total error (common + own + white), {U} [m].
    error: Vec3,
}

/// What the receiver remembers between steps.
#[derive(Serialize, Deserialize, Clone, Debug)]
struct ReceiverState {
    /// The receiver's own Gauss–Markov error at the next measurement instant [m].
    own: Vec3,
    /// The white noise of the next measurement [m].
    white: Vec3,
    /// Measurements made but not yet published, oldest first, with their
    /// publication times (ns).
    pending: VecDeque<(u64, Measurement)>,
    /// The latest published measurement.
    published: Option<Measurement>,
    /// Where stream `receiver` (own Gauss–Markov error) stands.
    own_rng: RngStream,
    /// Where stream `white` stands.
    white_rng: RngStream,
}

/// Kind `dgps_receiver`: a DGPS position fix every measurement period, published
/// `latency_s` later.
///
/// A measurement made at instant t_k = k · T_meas is, per axis i,
///
/// ```text
/// p_i(t_k) = truth_i(t_k) + c_i(t_k) + g_i(t_k) + n_i(t_k)
/// ```
///
/// with `c` the common-mode error on input `common_error` (a `gps_error_source`,
/// shared by every receiver using the same corrections), `g` the receiver's own
/// first-order Gauss–Markov error, updated exactly from one measurement to the next,
/// `g ← e^(−T_meas/τ) g + σ_g √(1 − e^(−2 T_meas/τ)) w`, started stationary, and
/// `n` white noise, independent at each measurement. Horizontal axes (x East,
/// y North) share σ_h, the vertical z Up has σ_v. It is published at t_k + latency:
/// `position` then holds it until the next publication and `measured_at` gives t_k,
/// so a user can compensate the latency (e.g. propagate by the velocity).
///
/// | port                 | type   | unit | rate              | feedthrough |
/// |----------------------|--------|------|-------------------|-------------|
/// | in `truth`           | `Vec3` | `m`  | the block's       | → `position` only when `latency_s = 0` |
/// | in `common_error`    | `Vec3` | `m`  | any (held); optional, default 0 | → `position`, `error` only when `latency_s = 0` |
/// | out `position`       | `Vec3` | `m`  | changes at each publication | — |
/// | out `valid`          | `bool` | `1`  | false until the first publication | — |
/// | out `measured_at`    | `f64`  | `s`  | instant of validity of `position` (0 before the first) | — |
/// | out `error`          | `Vec3` | `m`  | `position − truth(measured_at)`, for analysis | — |
///
/// ```
/// # use shipland_framework::{harness::Harness, value::Value};
/// # let registry = shipland_sensors::registry();
/// // 5 Hz fixes published 0.12 s late, on a receiver stepped at 100 Hz.
/// let mut h = Harness::new(&registry, "dgps_receiver", "()", 100.0)?;
/// h.set_input("truth", Value::Vec3([100.0, 200.0, 30.0]))?;
/// for _ in 0..12 {
///     h.step()?; // t = 0 … 0.11 s: the fix made at t = 0 is not out yet
///     assert_eq!(h.output("valid")?, &Value::Bool(false));
/// }
/// h.step()?; // t = 0.12 s
/// assert_eq!(h.output("valid")?, &Value::Bool(true));
/// assert_eq!(h.f64("measured_at")?, 0.0);
/// let p = shipland_sensors::vec3(&h, "position")?;
/// assert!((p[0] - 100.0).abs() < 5.0 && (p[2] - 30.0).abs() < 15.0);
/// # Ok::<(), String>(())
/// ```
pub struct DgpsReceiver {
    /// Measurement period, ns (a whole number of the block's periods).
    meas_ns: u64,
    /// Latency, ns (a whole number of the block's periods).
    latency_ns: u64,
    /// The own error's transition over one measurement period, per axis.
    own_steps: [GmStep; 3],
    /// White noise σ per axis [m].
    white_sigma: Vec3,
    state: ReceiverState,
    truth: InputPort<Vec3>,
    common: InputPort<Vec3>,
    position: OutputPort<Vec3>,
    valid: OutputPort<bool>,
    measured_at: OutputPort<f64>,
    error: OutputPort<Vec3>,
}

/// The block's period, as people read it: `0.01 s at 100 Hz`.
fn period_text(period_ns: u64) -> String {
    format!("{} at {}", Time(period_ns), fmt_hz(1e9 / period_ns as f64))
}

/// The measurement period, refused unless it is a whole number (≥ 1) of the block's.
fn measurement_period_ns(hz: f64, period_ns: u64) -> Result<u64, String> {
    if let Ok(ns) = period_ns_of_hz(hz)
        && ns >= period_ns
        && ns.is_multiple_of(period_ns)
    {
        return Ok(ns);
    }
    let ratio = 1e9 / hz / period_ns as f64;
    let rate_of = |k: u64| fmt_hz(1e9 / (k * period_ns) as f64);
    let head = format!(
        "measurement_rate_hz must give a period that is a whole number of the receiver's periods ({}; got {}, {ratio:.3} periods)",
        period_text(period_ns),
        fmt_hz(hz)
    );
    if ratio < 1.0 {
        Err(format!(
            "{head}; the nearest that works is {} (1 period), or raise the receiver's rate_hz",
            rate_of(1)
        ))
    } else {
        let k = ratio.floor() as u64;
        Err(format!(
            "{head}; the nearest that work are {} ({k} periods) and {} ({} periods), or change the receiver's rate_hz",
            rate_of(k),
            rate_of(k + 1),
            k + 1
        ))
    }
}

/// The latency, refused unless it is a whole number (≥ 0) of the block's periods.
fn latency_ns(latency_s: f64, period_ns: u64) -> Result<u64, String> {
    let role = "the delay from a measurement's instant of validity to its publication";
    let ns =
        Time::from_secs_f64(latency_s).ok_or_else(|| format!("latency_s is out of range (got {latency_s}); {role}"))?;
    // Rounded to the nanosecond, as every time in a run is (0.12 s is 120 000 000 ns).
    if ns.0.is_multiple_of(period_ns) {
        return Ok(ns.0);
    }
    let ratio = latency_s * 1e9 / period_ns as f64;
    let k = ratio.floor() as u64;
    Err(format!(
        "latency_s must be a whole number of the receiver's periods ({}; got {latency_s} s, {ratio:.3} periods); \
         the nearest that work are {} and {}, or change the receiver's rate_hz",
        period_text(period_ns),
        Time(k * period_ns),
        Time((k + 1) * period_ns)
    ))
}

impl Kind for DgpsReceiver {
    const NAME: &'static str = "dgps_receiver";
    const SUMMARY: &'static str =
        "DGPS receiver: truth + common-mode + own Gauss-Markov + white error, measured at 5 Hz, published with latency";
    const DEFAULT_RATE_HZ: Option<f64> = Some(100.0);
    type Params = DgpsReceiverParams;
    fn defaults() -> String {
        include_str!("../../../models/sensors/dgps.ron").to_string()
    }

    fn build(p: DgpsReceiverParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let period_ns = b.rate().period_ns();
        let meas_ns = measurement_period_ns(p.measurement_rate_hz, period_ns)?;
        let latency_ns = latency_ns(p.latency_s, period_ns)?;
        // The schema checked every number against its range.
        let (own_h, own_v, tau_s) = (
            p.receiver_horizontal_sigma_m,
            p.receiver_vertical_sigma_m,
            p.receiver_tau_s,
        );
        let (white_h, white_v) = (p.white_horizontal_sigma_m, p.white_vertical_sigma_m);

        let zero = Value::Vec3([0.0; 3]);
        let truth = b.input::<Vec3>("truth", "m", "true antenna position in {U}");
        let common = b.optional_input::<Vec3>(
            "common_error",
            "m",
            "common-mode error from a gps_error_source (zero when unconnected)",
            zero,
        );
        let position = b.output::<Vec3>("position", "m", "latest published measurement in {U}");
        let valid = b.output::<bool>("valid", "1", "false until the first measurement is published");
        let measured_at = b.output::<f64>("measured_at", "s", "instant of validity of `position`");
        let error = b.output::<Vec3>("error", "m", "total error of `position` (common + own + white)");
        if latency_ns == 0 {
            b.feedthrough(truth, position);
            b.feedthrough(common, position);
            b.feedthrough(common, error);
        }

        let gms = [
            GaussMarkov::new(own_h, tau_s),
            GaussMarkov::new(own_h, tau_s),
            GaussMarkov::new(own_v, tau_s),
        ];
        let white_sigma = [white_h, white_h, white_v];
        let mut own_rng = b.rng("receiver");
        let mut white_rng = b.rng("white");
        let own = gms.map(|g| g.stationary(&mut own_rng));
        let white = white_sigma.map(|s| s * white_rng.normal());
        let meas_s = Time(meas_ns).as_secs_f64();
        Ok(Box::new(DgpsReceiver {
            meas_ns,
            latency_ns,
            own_steps: gms.map(|g| g.step(meas_s)),
            white_sigma,
            state: ReceiverState {
                own,
                white,
                pending: VecDeque::new(),
                published: None,
                own_rng,
                white_rng,
            },
            truth,
            common,
            position,
            valid,
            measured_at,
            error,
        }))
    }
}

impl DgpsReceiver {
    /// The measurement valid at `t_ns` of a receiver at `truth` with common-mode
    /// error `common`, from the own error and white noise held in the state.
    fn measure(&self, truth: Vec3, common: Vec3, t_ns: u64) -> Measurement {
        let s = &self.state;
        let error: Vec3 = std::array::from_fn(|i| common[i] + (s.own[i] + s.white[i]));
        Measurement {
            measured_at_ns: t_ns,
            position: std::array::from_fn(|i| truth[i] + error[i]),
            error,
        }
    }
}

impl Component for DgpsReceiver {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let t = ctx.time().nanos();
        if self.latency_ns == 0 {
            if t.is_multiple_of(self.meas_ns) {
                let m = self.measure(ctx.input(self.truth), ctx.input(self.common), t);
                self.state.published = Some(m);
            }
        } else {
            while let Some((due, _)) = self.state.pending.front()
                && *due <= t
            {
                self.state.published = self.state.pending.pop_front().map(|(_, m)| m);
            }
        }
        match &self.state.published {
            Some(m) => {
                let (position, error, at) = (m.position, m.error, Time(m.measured_at_ns).as_secs_f64());
                ctx.set(self.position, position);
                ctx.set(self.valid, true);
                ctx.set(self.measured_at, at);
                ctx.set(self.error, error);
            }
            None => {
                ctx.set(self.position, [0.0; 3]);
                ctx.set(self.valid, false);
                ctx.set(self.measured_at, 0.0);
                ctx.set(self.error, [0.0; 3]);
            }
        }
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        let t = ctx.time().nanos();
        if !t.is_multiple_of(self.meas_ns) {
            return Ok(());
        }
        if self.latency_ns > 0 {
            let m = self.measure(ctx.input(self.truth), ctx.input(self.common), t);
            self.state.pending.push_back((t + self.latency_ns, m));
        }
        let s = &mut self.state;
        for i in 0..3 {
            s.own[i] = self.own_steps[i].advance(s.own[i], &mut s.own_rng);
            s.white[i] = self.white_sigma[i] * s.white_rng.normal();
        }
        Ok(())
    }

    shipland_framework::state_in_field!(state);
}

#[cfg(test)]
mod tests {
    use shipland_framework::harness::Harness;

    fn refusal(params: &str, rate_hz: f64) -> String {
        Harness::new(&crate::registry(), "dgps_receiver", params, rate_hz)
            .err()
            .expect("accepted")
    }

    #[test]
    fn refuses_a_latency_that_is_not_a_whole_number_of_periods() {
        assert_eq!(
            refusal("(latency_s: 0.125)", 100.0),
            "latency_s must be a whole number of the receiver's periods (0.01 s at 100 Hz; got 0.125 s, 12.500 periods); \
             the nearest that work are 0.12 s and 0.13 s, or change the receiver's rate_hz"
        );
        assert_eq!(
            refusal("(latency_s: -0.1)", 100.0),
            "latency_s must be within [0, 10] s (got -0.1); delay from a measurement's instant of validity to its \
             publication"
        );
        // 0.12 s is 6 periods at 50 Hz but not a whole number at 40 Hz.
        assert!(Harness::new(&crate::registry(), "dgps_receiver", "()", 50.0).is_ok());
        assert_eq!(
            refusal("()", 40.0),
            "latency_s must be a whole number of the receiver's periods (0.025 s at 40 Hz; got 0.12 s, 4.800 periods); \
             the nearest that work are 0.1 s and 0.125 s, or change the receiver's rate_hz"
        );
    }

    #[test]
    fn refuses_a_measurement_period_that_is_not_a_whole_number_of_periods() {
        assert_eq!(
            refusal("(measurement_rate_hz: 30.0)", 100.0),
            "measurement_rate_hz must give a period that is a whole number of the receiver's periods \
             (0.01 s at 100 Hz; got 30 Hz, 3.333 periods); the nearest that work are 33.333333 Hz (3 periods) \
             and 25 Hz (4 periods), or change the receiver's rate_hz"
        );
        assert_eq!(
            refusal("(measurement_rate_hz: 200.0, latency_s: 0.0)", 100.0),
            "measurement_rate_hz must give a period that is a whole number of the receiver's periods \
             (0.01 s at 100 Hz; got 200 Hz, 0.500 periods); the nearest that works is 100 Hz (1 period), \
             or raise the receiver's rate_hz"
        );
        assert_eq!(
            refusal("(measurement_rate_hz: 0.0)", 100.0),
            "measurement_rate_hz must be within [0.001, 1000] Hz (got 0); measurements per second"
        );
        // A period too long for the nanosecond clock would overflow the nearest-rate search.
        assert_eq!(
            refusal("(measurement_rate_hz: 1e-12)", 100.0),
            "measurement_rate_hz must be within [0.001, 1000] Hz (got 1e-12); measurements per second"
        );
    }

    #[test]
    fn refuses_bad_noise_parameters_naming_them() {
        assert_eq!(
            refusal("(receiver_tau_s: -60.0)", 100.0),
            "receiver_tau_s must be within (0, 100000] s (got -60); correlation time of the receiver's own error, \
             every axis"
        );
        assert_eq!(
            refusal("(white_vertical_sigma_m: -0.6)", 100.0),
            "white_vertical_sigma_m must be within [0, 100] m (got -0.6); vertical σ of the white noise"
        );
    }

    #[test]
    fn latency_zero_makes_truth_feedthrough_and_a_latency_does_not() {
        let reg = crate::registry();
        let h = Harness::new(&reg, "dgps_receiver", "(latency_s: 0.0)", 100.0).unwrap();
        assert_eq!(h.declaration().feedthrough.len(), 3);
        let h = Harness::new(&reg, "dgps_receiver", "()", 100.0).unwrap();
        assert!(h.declaration().feedthrough.is_empty());
    }
}

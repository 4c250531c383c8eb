//! A horizontal tracker for a UAV whose turn rate the tracker knows: a Kalman
//! filter on position, ground velocity and wind whose prediction turns the
//! UAV's **air** velocity at the turn rate the ground station has commanded
//! (through a model of the autopilot's turn-rate loop), so that it does not lag
//! the UAV in its turns.
//!
//! Why: a constant-velocity filter tracking a UAV that turns at rate r, speed V,
//! lags its velocity by about √2 r V / ω (ω its bandwidth): 2 m/s in a 3 m/s²
//! turn with ω = 2 rad/s, which costs the lateral loop its damping. The ground
//! station knows what it asked for, so it can predict the turn instead. What
//! turns at rate r is the air velocity v − W (the autopilot turns the heading);
//! turning the ground velocity instead would be wrong by r‖W‖ (0.3 m/s² in a
//! 7 m/s wind at 0.05 rad/s), so the wind W is a state too. It is observable
//! only while the UAV turns, and it matters only then.
//!
//! Model (per step of constant modelled rate r, length dt; R the rotation by
//! r dt, S = ∫₀^dt R(r τ) dτ):
//!
//! ```text
//! p ← p + S v + (dt I − S) W,    v ← R v + (I − R) W,    W ← W
//! ```
//!
//! with white acceleration noise of density q on p, v (as a constant-velocity
//! model) and a random walk of density q_W on W.
//!
//! Order of calls: [`TurnTracker::start`] at the first fix; at each guidance
//! step [`TurnRateModel::advance`] with the command then published (this records
//! the modelled turn rate over the step); [`TurnTracker::measure`] for each new
//! fix, at its instant of validity (it predicts from the previous fix through the
//! recorded turn rates); and [`TurnTracker::at`] to propagate to now.

use crate::estimation::TrackerParams;
use nalgebra::{Matrix2, Matrix6, Vector2, Vector6};
use serde::{Deserialize, Serialize};
use shipland_framework::math;
use std::collections::VecDeque;

/// The ground station's model of the autopilot's turn-rate loop: the turn rate
/// follows the command with a first-order lag τ (exact for a command held over
/// the step), and the history of the modelled rate, piecewise constant.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct TurnRateModel {
    /// The modelled turn rate now, rad/s.
    pub rate: f64,
    /// (start time \[s\], turn rate over the interval from it to the next start
    /// [rad/s]), oldest first; before the first, 0.
    pub history: VecDeque<(f64, f64)>,
}

impl TurnRateModel {
    pub fn new() -> TurnRateModel {
        TurnRateModel {
            rate: 0.0,
            history: VecDeque::new(),
        }
    }

    /// The command `command` [rad/s] acts from `t_s` for `dt` s, through the lag
    /// with decay `decay` = e^(−dt/τ): records the mean modelled rate over the
    /// interval, r_c + (r − r_c)(1 − e^(−dt/τ)) τ/dt, and moves the rate on.
    pub fn advance(&mut self, t_s: f64, dt: f64, tau: f64, command: f64) {
        let decay = math::exp(-dt / tau);
        let mean = command + (self.rate - command) * (1.0 - decay) * tau / dt;
        self.history.push_back((t_s, mean));
        self.rate = command + (self.rate - command) * decay;
    }

    /// The modelled rate in effect at `t_s`, and when it ends (`None`: it is the last).
    fn segment_at(&self, t_s: f64) -> (f64, Option<f64>) {
        let i = self.history.partition_point(|&(start, _)| start <= t_s);
        let rate = if i == 0 { 0.0 } else { self.history[i - 1].1 };
        (rate, self.history.get(i).map(|&(start, _)| start))
    }

    /// Forgets what lies wholly before `t_s`.
    pub fn forget_before(&mut self, t_s: f64) {
        while self.history.len() > 1 && self.history[1].0 <= t_s {
            self.history.pop_front();
        }
    }
}

impl Default for TurnRateModel {
    fn default() -> Self {
        TurnRateModel::new()
    }
}

/// The horizontal tracker: state (x, y, v_x, v_y, W_x, W_y) at the instant of
/// validity of the latest fix (position \[m\], ground velocity and wind \[m/s\]),
/// and its covariance.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct TurnTracker {
    pub x: Vector6<f64>,
    pub p: Matrix6<f64>,
    pub t_s: f64,
}

/// The tracker's wind: its prior and how fast it may wander.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WindModel {
    /// Standard deviation of each wind component before any turn.
    #[schemars(extend("unit" = "m/s", "range" = "(0, 100]"))]
    pub initial_sigma_mps: f64,
    /// Density q_W of the wind's random walk (how fast it may wander).
    #[schemars(extend("unit" = "m²/s³", "range" = "[0, 100]"))]
    pub walk_psd_m2_s3: f64,
}

/// Φ of a turn at rate `r` over `dt` (module doc), by blocks of (p, v, W):
///
/// ```text
/// Φ = [[I, S, dt I − S], [0, R, I − R], [0, 0, I]]
/// ```
///
/// with R the rotation by r dt and S its integral, both from `math::sin_cos`.
fn transition(r: f64, dt: f64) -> Matrix6<f64> {
    let a = r * dt;
    let (s, c) = math::sin_cos(a);
    // sin(a)/r and (1 − cos a)/r, by series for small a (no 0/0).
    let (si, ci) = if a.abs() < 1e-4 {
        (dt * (1.0 - a * a / 6.0), dt * a * (0.5 - a * a / 24.0))
    } else {
        (s / r, (1.0 - c) / r)
    };
    let (rotation, integral) = (Matrix2::new(c, -s, s, c), Matrix2::new(si, -ci, ci, si));
    let eye = Matrix2::identity();
    let mut f = Matrix6::identity();
    f.fixed_view_mut::<2, 2>(0, 2).copy_from(&integral);
    f.fixed_view_mut::<2, 2>(0, 4).copy_from(&(eye * dt - integral));
    f.fixed_view_mut::<2, 2>(2, 2).copy_from(&rotation);
    f.fixed_view_mut::<2, 2>(2, 4).copy_from(&(eye - rotation));
    f
}

impl TurnTracker {
    /// After the first fix `z` at `t_s`: position z (variance R each axis),
    /// velocity 0 (variance σ_v0² each axis), wind 0 (variance σ_W0²).
    pub fn start(z: Vector2<f64>, t_s: f64, tp: &TrackerParams, wind: &WindModel) -> TurnTracker {
        let r = tp.measurement_sigma_m * tp.measurement_sigma_m;
        let v = tp.initial_velocity_sigma_mps * tp.initial_velocity_sigma_mps;
        let w = wind.initial_sigma_mps * wind.initial_sigma_mps;
        TurnTracker {
            x: Vector6::new(z.x, z.y, 0.0, 0.0, 0.0, 0.0),
            p: Matrix6::from_diagonal(&Vector6::new(r, r, v, v, w, w)),
            t_s,
        }
    }

    /// Prediction over `dt` at turn rate `r`; the covariance too when `noise`
    /// gives (q, q_W).
    fn predict(&mut self, r: f64, dt: f64, noise: Option<(f64, f64)>) {
        let f = transition(r, dt);
        self.x = f * self.x;
        if let Some((q, q_w)) = noise {
            let mut p = f * self.p * f.transpose();
            // Q: white acceleration on each axis's (p, v), a random walk on W.
            let (q11, q12, q22) = (q * dt * dt * dt / 3.0, q * dt * dt / 2.0, q * dt);
            for a in 0..2 {
                p[(a, a)] += q11;
                p[(a, a + 2)] += q12;
                p[(a + 2, a)] += q12;
                p[(a + 2, a + 2)] += q22;
                p[(a + 4, a + 4)] += q_w * dt;
            }
            self.p = p;
        }
    }

    /// Predicts from `self.t_s` to `t_s` through the modelled turn rates.
    fn predict_to(&mut self, t_s: f64, turns: &TurnRateModel, noise: Option<(f64, f64)>) {
        while self.t_s < t_s {
            let (r, end) = turns.segment_at(self.t_s);
            let next = end.map_or(t_s, |e| e.min(t_s));
            self.predict(r, next - self.t_s, noise);
            self.t_s = next;
        }
    }

    /// A fix `z` valid at `t_s` (not before the previous one).
    pub fn measure(&mut self, z: Vector2<f64>, t_s: f64, turns: &TurnRateModel, tp: &TrackerParams, wind: &WindModel) {
        self.predict_to(t_s, turns, Some((tp.accel_psd_m2_s3, wind.walk_psd_m2_s3)));
        let rv = tp.measurement_sigma_m * tp.measurement_sigma_m;
        // H = [I 0 0] picks the position: S = H P Hᵀ + R (2 × 2), K = P Hᵀ S⁻¹ (6 × 2).
        let s = self.p.fixed_view::<2, 2>(0, 0) + Matrix2::from_diagonal_element(rv);
        // S ≥ R I with R > 0 (σ ≥ 1 mm by the schema): invertible unless P has
        // already overflowed; NaNs then reach the outputs, where the run stops.
        let s_inv = s.try_inverse().unwrap_or(Matrix2::repeat(f64::NAN));
        let k = self.p.fixed_columns::<2>(0) * s_inv;
        let innovation = z - self.x.fixed_rows::<2>(0);
        self.x += k * innovation;
        // P ← (I − K H) P = P − K (H P), symmetrised.
        let p = self.p - k * self.p.fixed_rows::<2>(0);
        self.p = (p + p.transpose()) * 0.5;
    }

    /// Position and ground velocity at `t_s`, propagated through the modelled turn rates.
    pub fn at(&self, t_s: f64, turns: &TurnRateModel) -> (Vector2<f64>, Vector2<f64>) {
        let mut copy = *self;
        copy.predict_to(t_s, turns, None);
        (
            copy.x.fixed_rows::<2>(0).into_owned(),
            copy.x.fixed_rows::<2>(2).into_owned(),
        )
    }

    /// The wind estimate [m/s].
    pub fn wind(&self) -> Vector2<f64> {
        self.x.fixed_rows::<2>(4).into_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tuning() -> TrackerParams {
        TrackerParams {
            measurement_sigma_m: 0.3,
            accel_psd_m2_s3: 0.3,
            initial_velocity_sigma_mps: 30.0,
        }
    }

    fn wind_model() -> WindModel {
        WindModel {
            initial_sigma_mps: 10.0,
            walk_psd_m2_s3: 0.01,
        }
    }

    /// Largest position and velocity errors, after 40 s, of a tracker with
    /// `wind` following a UAV at 20 m/s air speed in a wind of 6.5 m/s from the
    /// South, turning at 0.15 rad/s from t = 10 s on (a 3 m/s² turn); and its
    /// final wind estimate's error. The ground station's turn model is exact (τ
    /// = 0.7 s lag of a step command, as the truth has it), fixes every 0.2 s
    /// exact and 0.12 s old.
    fn turning_in_wind(wind: &WindModel) -> (f64, f64, f64) {
        let (tau, dt, v0, w) = (0.7, 0.05, 20.0, [0.0, 6.5]);
        let mut turns = TurnRateModel::new();
        // Truth, integrated finely with the same lag.
        let (mut p, mut mu, mut r, mut history) = ([0.0, 0.0], 0.0f64, 0.0, Vec::new());
        let h = 0.001;
        let mut tracker: Option<TurnTracker> = None;
        let mut worst = (0.0f64, 0.0f64);
        for k in 0..1200 {
            let t = k as f64 * dt;
            let cmd = if t >= 10.0 { 0.15 } else { 0.0 };
            // The fix made at the latest multiple of 0.2 s at least 0.12 s ago.
            let t_m = ((t - 0.12 + 1e-9) / 0.2).floor() * 0.2;
            if t_m >= 0.0 {
                let z = Vector2::from(history[(t_m / h).round() as usize]);
                match &mut tracker {
                    Some(tr) if t_m > tr.t_s + 1e-9 => tr.measure(z, t_m, &turns, &tuning(), wind),
                    Some(_) => {}
                    None => tracker = Some(TurnTracker::start(z, t_m, &tuning(), wind)),
                }
            }
            if let Some(tr) = tracker.filter(|_| t > 40.0) {
                let (pe, ve) = tr.at(t, &turns);
                assert!(
                    pe.iter().chain(ve.iter()).all(|x| x.is_finite()),
                    "{pe:?} {ve:?} at {t}"
                );
                let vt = [v0 * math::cos(mu) + w[0], v0 * math::sin(mu) + w[1]];
                worst.0 = worst.0.max(math::hypot(pe[0] - p[0], pe[1] - p[1]));
                worst.1 = worst.1.max(math::hypot(ve[0] - vt[0], ve[1] - vt[1]));
            }
            turns.advance(t, dt, tau, cmd);
            // The truth over [t, t + dt): the rate lags the command exactly; each
            // 1 ms sub-step turns by the rate's exact mean and moves along the
            // mid-step heading (second order: ≈ 1e-6 m over the run).
            for _ in 0..50 {
                history.push(p);
                let decay = math::exp(-h / tau);
                let turn = h * (cmd + (r - cmd) * (1.0 - decay) * tau / h);
                let mid = mu + 0.5 * turn;
                p = [
                    p[0] + h * (v0 * math::cos(mid) + w[0]),
                    p[1] + h * (v0 * math::sin(mid) + w[1]),
                ];
                mu += turn;
                r = cmd + (r - cmd) * decay;
            }
        }
        let we = tracker.unwrap().wind();
        (worst.0, worst.1, math::hypot(we[0] - w[0], we[1] - w[1]))
    }

    #[test]
    fn a_turn_in_wind_at_the_modelled_rate_is_tracked_without_lag() {
        // With the wind a state, the air velocity turns at the modelled rate and
        // the tracker follows the truth to within the model's piecewise-constant
        // rate over 50 ms steps (≈ 1e-3 m); it has found the wind by turning.
        let (dp, dv, dw) = turning_in_wind(&wind_model());
        // The wind is the least observable state (only the turn shows it, and the
        // model's piecewise-constant rate is what it absorbs): within 5 cm/s.
        assert!(
            dp < 0.01 && dv < 0.01 && dw < 0.05,
            "position {dp} m, velocity {dv} m/s, wind {dw} m/s"
        );
        // Turning the ground velocity instead (the wind held at 0) leaves a
        // prediction error of r‖W‖ ≈ 1 m/s² for the measurements to correct: a lag
        // of the order of √2 r‖W‖/ω ≈ 0.7 m/s at the tracker's ω ≈ 2 rad/s.
        let pinned = WindModel {
            initial_sigma_mps: 1e-9,
            walk_psd_m2_s3: 0.0,
        };
        let (_, dv0, _) = turning_in_wind(&pinned);
        assert!(dv0 > 0.3, "velocity error with the wind pinned at 0: {dv0} m/s");
        eprintln!("turning in wind: {dp} m, {dv} m/s, wind {dw} m/s; wind pinned at 0: {dv0} m/s");
    }

    #[test]
    fn without_a_turn_it_is_the_constant_velocity_filter() {
        // With no turn the transition is [[I, dt I, 0], [0, I, 0], [0, 0, I]]: the
        // wind is decoupled, and the rest is the same as two CvFilters on the
        // same fixes.
        use crate::estimation::Track;
        let turns = TurnRateModel::new();
        let mut a = TurnTracker::start(Vector2::new(1.0, 2.0), 0.0, &tuning(), &wind_model());
        let mut b = Track::start(Vector2::new(1.0, 2.0), 0.0, &tuning());
        for k in 1..50 {
            let t = 0.2 * k as f64;
            let z = Vector2::new(1.0 + 3.0 * t + 0.1 * math::sin(t), 2.0 - t);
            a.measure(z, t, &turns, &tuning(), &wind_model());
            b.measure(z, t, &tuning());
        }
        let (pa, va) = a.at(10.1, &turns);
        let (pb, vb) = b.at(10.1);
        assert!((pa - pb).amax() < 1e-9 && (va - vb).amax() < 1e-9);
    }

    #[test]
    fn the_modelled_rate_is_the_exact_lag_and_its_mean_over_each_step() {
        let mut m = TurnRateModel::new();
        let (tau, dt) = (0.7, 0.05);
        for k in 0..20 {
            m.advance(k as f64 * dt, dt, tau, 0.2);
        }
        // After 1 s: 0.2 (1 − e^(−1/0.7)).
        assert!((m.rate - 0.2 * (1.0 - math::exp(-1.0 / 0.7))).abs() < 1e-15);
        // The first interval's mean: 0.2 (1 − τ/dt (1 − e^(−dt/τ))).
        let want = 0.2 * (1.0 - tau / dt * (1.0 - math::exp(-dt / tau)));
        assert!((m.history[0].1 - want).abs() < 1e-15);
        assert_eq!(m.segment_at(-1.0).0, 0.0);
        m.forget_before(0.5);
        assert_eq!(m.history.front().unwrap().0, 0.5);
    }
}

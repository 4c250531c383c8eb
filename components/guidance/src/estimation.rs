//! The estimators the ground station runs on its measurements: a constant-velocity
//! Kalman filter per axis ([`CvFilter`]), two of them for a horizontal track with
//! the measurements' instants of validity ([`Track`]), and the parameters they
//! share ([`TrackerParams`]).
//!
//! Order of calls: [`Track::start`] at the first measurement; then for each new
//! measurement (valid at `measured_at`, published later) [`Track::measure`], which
//! predicts from the previous instant of validity to this one and updates; and at
//! any time [`Track::at`], which propagates the latest estimate to the time asked
//! for (this is how the DGPS latency is compensated) without changing the filter.
//!
//! States and covariances are `nalgebra` vectors and matrices, written as the
//! textbook's equations.

use nalgebra::{Matrix2, Vector2};
use serde::{Deserialize, Serialize};

/// A constant-velocity tracker's tuning (per axis, every axis alike).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TrackerParams {
    /// Standard deviation of one position measurement.
    ///
    /// The filter takes it as white: slowly wandering errors pass through it as
    /// a bias.
    #[schemars(extend("unit" = "m", "range" = "[0.001, 100]"))]
    pub measurement_sigma_m: f64,
    /// Power spectral density q of the white acceleration the model allows.
    ///
    /// Larger follows manoeuvres faster. With measurements every T s of variance
    /// R, the filter's steady-state bandwidth is about ω = (q / (R T))^¼ rad/s.
    #[schemars(extend("unit" = "m²/s³", "range" = "(0, 10000]"))]
    pub accel_psd_m2_s3: f64,
    /// Standard deviation of the velocity before the first measurements.
    #[schemars(extend("unit" = "m/s", "range" = "(0, 1000]"))]
    pub initial_velocity_sigma_mps: f64,
}

impl TrackerParams {
    fn r(&self) -> f64 {
        self.measurement_sigma_m * self.measurement_sigma_m
    }
}

/// One axis: state x = (position, velocity) and its covariance P.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct CvFilter {
    pub x: Vector2<f64>,
    pub p: Matrix2<f64>,
}

/// F = [[1, dt], [0, 1]]: constant velocity over `dt`.
fn transition(dt: f64) -> Matrix2<f64> {
    Matrix2::new(1.0, dt, 0.0, 1.0)
}

impl CvFilter {
    /// The filter after its first measurement `z`: position z (variance R),
    /// velocity 0 (variance σ_v0²).
    pub fn start(z: f64, tp: &TrackerParams) -> CvFilter {
        let sv = tp.initial_velocity_sigma_mps;
        CvFilter {
            x: Vector2::new(z, 0.0),
            p: Matrix2::from_diagonal(&Vector2::new(tp.r(), sv * sv)),
        }
    }

    /// Prediction over `dt` ≥ 0 s: x ← F x, P ← F P Fᵀ + Q with F = [[1, dt], [0, 1]]
    /// and Q = q [[dt³/3, dt²/2], [dt²/2, dt]] (white acceleration, exact).
    pub fn predict(&mut self, dt: f64, q: f64) {
        let f = transition(dt);
        let dt2 = dt * dt;
        let noise = Matrix2::new(q * dt2 * dt / 3.0, q * dt2 / 2.0, q * dt2 / 2.0, q * dt);
        self.x = f * self.x;
        self.p = f * self.p * f.transpose() + noise;
    }

    /// Measurement update with a position `z` of variance `r`: H = [1, 0],
    /// S = H P Hᵀ + r, K = P Hᵀ / S.
    pub fn update(&mut self, z: f64, r: f64) {
        let s = self.p[(0, 0)] + r;
        let k = self.p.column(0) / s;
        let innovation = z - self.x[0];
        self.x += k * innovation;
        // P ← (I − K H) P = P − K S Kᵀ: this form is exactly symmetric.
        self.p -= k * k.transpose() * s;
    }

    /// Position and velocity propagated `dt` s ahead (the state is not changed).
    pub fn at(&self, dt: f64) -> Vector2<f64> {
        transition(dt) * self.x
    }
}

/// A horizontal track (x East, y North): two [`CvFilter`]s and the instant of
/// validity of their latest measurement.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct Track {
    pub axes: [CvFilter; 2],
    /// Instant of validity of the latest measurement, s.
    pub t_s: f64,
}

impl Track {
    pub fn start(z: Vector2<f64>, t_s: f64, tp: &TrackerParams) -> Track {
        Track {
            axes: [CvFilter::start(z.x, tp), CvFilter::start(z.y, tp)],
            t_s,
        }
    }

    /// A measurement `z` valid at `t_s` (not before the previous one).
    pub fn measure(&mut self, z: Vector2<f64>, t_s: f64, tp: &TrackerParams) {
        let dt = (t_s - self.t_s).max(0.0);
        for (f, &z) in self.axes.iter_mut().zip(z.iter()) {
            f.predict(dt, tp.accel_psd_m2_s3);
            f.update(z, tp.r());
        }
        self.t_s = self.t_s.max(t_s);
    }

    /// Position and velocity at time `t_s`, propagated from the latest instant of
    /// validity with the estimated velocity.
    pub fn at(&self, t_s: f64) -> (Vector2<f64>, Vector2<f64>) {
        let dt = t_s - self.t_s;
        // Each axis's (position, velocity).
        let (x, y) = (self.axes[0].at(dt), self.axes[1].at(dt));
        (Vector2::new(x[0], y[0]), Vector2::new(x[1], y[1]))
    }

    /// Variance of one velocity component (both axes have the same, since they
    /// see the same measurement times and tuning), (m/s)².
    pub fn velocity_variance(&self) -> f64 {
        self.axes[0].p[(1, 1)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use shipland_framework::rng::RngStream;

    fn tuning(sigma: f64, q: f64) -> TrackerParams {
        TrackerParams {
            measurement_sigma_m: sigma,
            accel_psd_m2_s3: q,
            initial_velocity_sigma_mps: 20.0,
        }
    }

    #[test]
    fn exact_measurements_of_a_constant_velocity_give_it_exactly() {
        // Noise-free fixes of x = 3 + 10 t every 0.2 s: after the transient the
        // filter holds the line (a CV filter has no lag on a constant velocity),
        // and propagating 0.12 s of latency lands on the truth at the later time.
        let tp = tuning(0.6, 1e-5);
        let mut tr = Track::start(Vector2::new(3.0, -1.0), 0.0, &tp);
        for k in 1..=300 {
            let t = 0.2 * k as f64;
            tr.measure(Vector2::new(3.0 + 10.0 * t, -1.0 - 2.0 * t), t, &tp);
        }
        let (p, v) = tr.at(60.12);
        // Only the start's transient is left, decaying with the filter's bandwidth
        // (q / (R T))^¼ ≈ 0.05 rad/s over 60 s, and rounding.
        assert!((v[0] - 10.0).abs() < 1e-6 && (v[1] + 2.0).abs() < 1e-6, "{v:?}");
        assert!((p[0] - (3.0 + 10.0 * 60.12)).abs() < 1e-5, "{p:?}");
        assert!((p[1] - (-1.0 - 2.0 * 60.12)).abs() < 1e-5, "{p:?}");
    }

    #[test]
    fn the_velocity_error_has_the_spread_the_filter_claims() {
        // A matched case: the truth is the filter's own model (a random
        // acceleration of density q, an initial velocity of σ_v0, white fixes of
        // σ = 0.6 m at 5 Hz), sampled exactly. The filter is then the optimal one
        // and P22 is the variance of its velocity error. 400 runs: the sample
        // standard deviation has a relative standard error of 1/√(2·400) = 3.5 %;
        // the test allows 15 % (> 4 standard errors).
        let (sigma, q, dt) = (0.6, 1e-3, 0.2);
        let tp = tuning(sigma, q);
        let mut rng = RngStream::new(5, "tracker", "noise");
        let (mut sum, mut sum2, runs) = (0.0, 0.0, 400);
        let mut p22 = 0.0;
        for _ in 0..runs {
            let (mut x, mut v) = (0.0, 20.0 * rng.normal());
            let mut tr = Track::start(Vector2::new(x + sigma * rng.normal(), 0.0), 0.0, &tp);
            for k in 1..=200 {
                // Integrated white acceleration over dt, exactly: Var(w1) = q dt³/3,
                // Var(w2) = q dt, Cov = q dt²/2.
                let w2 = (q * dt).sqrt() * rng.normal();
                let w1 = 0.5 * dt * w2 + (q * dt * dt * dt / 12.0).sqrt() * rng.normal();
                x += v * dt + w1;
                v += w2;
                tr.measure(Vector2::new(x + sigma * rng.normal(), 0.0), 0.2 * k as f64, &tp);
            }
            let e = tr.at(40.0).1[0] - v;
            sum += e;
            sum2 += e * e;
            p22 = tr.velocity_variance();
        }
        let mean = sum / runs as f64;
        let sd = (sum2 / runs as f64 - mean * mean).sqrt();
        let want = p22.sqrt();
        eprintln!("velocity error spread {sd} m/s, filter's σ {want} m/s, mean {mean} m/s");
        assert!(
            (sd / want - 1.0).abs() < 0.15,
            "spread {sd} m/s, filter says {want} m/s"
        );
        // The mean error has standard error sd/√400: within 4 of them of zero.
        assert!(mean.abs() < 4.0 * sd / (runs as f64).sqrt(), "bias {mean} m/s");
    }

    #[test]
    fn a_bad_tuning_is_refused_by_name() {
        // The tuning is checked by the schema of the kind that holds it.
        let params =
            "(center_filter: (measurement_sigma_m: 0.6, accel_psd_m2_s3: 0.0, initial_velocity_sigma_mps: 20.0))";
        let err = shipland_framework::harness::Harness::new(&crate::registry(), "glideslope", params, 20.0)
            .err()
            .unwrap();
        assert_eq!(
            err,
            "center_filter.accel_psd_m2_s3 must be within (0, 10000] m²/s³ (got 0); power spectral density q of the \
             white acceleration the model allows"
        );
    }
}

//! The DGPS error has the paper's size (Kaminer et al., *Cooperative Control of Small
//! UAVs for Naval Applications*, section III) and the structure of Beard & McLain's
//! GPS model (*Small Unmanned Aircraft*, 2012; the split into parts is an est.):
//! per axis σ ≈ 1 m horizontally and ≈ 3 m vertically (common-mode + own + white),
//! and the receiver's own part decorrelates with τ = 60 s.
//!
//! With τ = 1100 s, one record's sample σ is dominated by a handful of independent
//! values of the common-mode part, so σ is checked on an ensemble: one fix from
//! each of many seeds, every part started from its stationary distribution.

use shipland_framework::harness::Harness;
use shipland_framework::math;
use shipland_framework::value::Value;

/// The first published total error of a receiver fed by its own common-mode source,
/// under master seed `seed` (source and receiver stepped together at 100 Hz).
fn first_fix_error(seed: u64) -> [f64; 3] {
    let reg = shipland_sensors::registry();
    let mut src = Harness::with_seed(&reg, "gps_error_source", "()", 100.0, seed).unwrap();
    // Another path's streams would differ anyway; a different seed keeps the
    // receiver independent of the source under the Harness' fixed path.
    let mut rx = Harness::with_seed(&reg, "dgps_receiver", "()", 100.0, seed ^ (1 << 40)).unwrap();
    rx.set_input("truth", Value::Vec3([0.0; 3])).unwrap();
    loop {
        src.step().unwrap();
        rx.set_input("common_error", src.output("error").unwrap().clone())
            .unwrap();
        rx.step().unwrap();
        if rx.output("valid").unwrap() == &Value::Bool(true) {
            return shipland_sensors::vec3(&rx, "error").unwrap();
        }
    }
}

#[test]
fn total_error_is_one_metre_horizontally_and_three_vertically() {
    let n = 4000;
    let (mut sh2, mut sv2) = (0.0, 0.0);
    for seed in 0..n {
        let e = first_fix_error(seed);
        sh2 += e[0] * e[0] + e[1] * e[1];
        sv2 += e[2] * e[2];
    }
    // The mean is known to be zero, so σ̂² = Σe²/N, whose relative standard error
    // for Gaussian data is √(2/N); σ̂'s is half that: 1/√(2N). N = 8000 horizontal
    // samples (x and y are independent) and 4000 vertical: SE 0.79 % and 1.1 %,
    // so the 5 % tolerance is ≥ 4.4 standard errors.
    let sigma_h = (sh2 / (2 * n) as f64).sqrt();
    let sigma_v = (sv2 / n as f64).sqrt();
    let want_h = (0.5f64 * 0.5 + 0.8 * 0.8 + 0.3 * 0.3).sqrt(); // 0.99 m
    let want_v = (1.5f64 * 1.5 + 2.5 * 2.5 + 0.6 * 0.6).sqrt(); // 2.97 m
    let se_v = 1.0 / (2.0 * n as f64).sqrt();
    assert!(0.05 >= 4.0 * se_v);
    assert!(
        (sigma_h / want_h - 1.0).abs() < 0.05,
        "horizontal σ {sigma_h} m, want {want_h} m"
    );
    assert!(
        (sigma_v / want_v - 1.0).abs() < 0.05,
        "vertical σ {sigma_v} m, want {want_v} m"
    );
    eprintln!("DGPS σ: horizontal {sigma_h:.4} m (want {want_h:.4}), vertical {sigma_v:.4} m (want {want_v:.4})");
}

/// Bartlett's variance of the sample autocorrelation at lag k of an AR(1) process
/// with coefficient φ, from n samples.
fn bartlett_var_ar1(phi: f64, k: usize, n: usize) -> f64 {
    let p2 = phi * phi;
    let p2k = p2.powi(k as i32);
    ((1.0 + p2) * (1.0 - p2k) / (1.0 - p2) - 2.0 * k as f64 * p2k) / n as f64
}

#[test]
fn the_receivers_own_error_decorrelates_to_one_over_e_at_sixty_seconds() {
    // The own part alone: no common-mode input, no white noise. Stepped at its
    // measurement rate, 5 Hz, with no latency (0.12 s is not a whole number of
    // 0.2 s periods, and the latency does not change the error's statistics).
    let reg = shipland_sensors::registry();
    let mut h = Harness::with_seed(
        &reg,
        "dgps_receiver",
        "(latency_s: 0.0, white_horizontal_sigma_m: 0.0, white_vertical_sigma_m: 0.0)",
        5.0,
        21,
    )
    .unwrap();
    h.set_input("truth", Value::Vec3([0.0; 3])).unwrap();
    let dt = 0.2;
    let n = 860_000; // 172 000 s: 2870 τ
    let mut rec: [Vec<f64>; 3] = [vec![], vec![], vec![]];
    for _ in 0..n {
        h.step().unwrap();
        let e = shipland_sensors::vec3(&h, "error").unwrap();
        for i in 0..3 {
            rec[i].push(e[i]);
        }
    }
    // Sample autocorrelation ρ̂(k) = c_k / c_0, pooled over the three independent
    // axes (each normalised by its own c_0), at lags 50 … 70 s: the 10 % band
    // around 60 s lies inside, so a crossing outside it fails either way.
    let lag_of = |s: f64| (s / dt).round() as usize;
    let c0: Vec<f64> = rec
        .iter()
        .map(|x| x.iter().map(|v| v * v).sum::<f64>() / n as f64)
        .collect();
    let rho = |k: usize| -> f64 {
        rec.iter()
            .zip(&c0)
            .map(|(x, c0)| x.iter().zip(&x[k..]).map(|(a, b)| a * b).sum::<f64>() / n as f64 / c0)
            .sum::<f64>()
            / 3.0
    };
    let target = math::exp(-1.0);
    let (mut k_prev, mut r_prev) = (lag_of(50.0), rho(lag_of(50.0)));
    assert!(r_prev > target, "ρ(50 s) = {r_prev} already below 1/e");
    let mut crossing = None;
    for s in 51..=70 {
        let k = lag_of(s as f64);
        let r = rho(k);
        if r <= target {
            // Linear interpolation of ln ρ between the two lags around 1/e.
            let (l0, l1) = (math::ln(r_prev), math::ln(r));
            let frac = (-1.0 - l0) / (l1 - l0);
            crossing = Some((k_prev as f64 + frac * (k - k_prev) as f64) * dt);
            break;
        }
        (k_prev, r_prev) = (k, r);
    }
    let tau_hat = crossing.expect("ρ stayed above 1/e up to 70 s");
    // Standard error: Bartlett's formula at lag τ (300 samples, φ = e^(−0.2/60)),
    // pooled over 3 axes, gives SE(ρ̂) = 0.0083; near the crossing
    // |dρ/dlag| = ρ/τ, so SE(τ̂)/τ = e · SE(ρ̂) = 2.3 %: 10 % is 4.4 SE.
    let phi = math::exp(-dt / 60.0);
    let se_rho = (bartlett_var_ar1(phi, lag_of(60.0), n) / 3.0).sqrt();
    let se_tau_rel = math::E * se_rho;
    assert!(0.10 >= 4.0 * se_tau_rel, "too few samples: SE {se_tau_rel}");
    assert!(
        (tau_hat / 60.0 - 1.0).abs() < 0.10,
        "ρ falls to 1/e at {tau_hat} s, want 60 s"
    );
    eprintln!(
        "own error: ρ = 1/e at {tau_hat:.2} s (want 60 s, SE {:.2} %)",
        100.0 * se_tau_rel
    );
}

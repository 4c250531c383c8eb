//! `gaussian_noise`: white Gaussian noise from the block's own random stream.
//!
//! Calls: `output` writes the current sample; `update` draws the next one from
//! stream `noise` (see [`shipland_framework::rng`]: it depends only on the master
//! seed and the block's path). The first sample is drawn in `build`, so `output`
//! never draws and calling it twice at one time gives the same value. The state
//! holds the sample and the stream's position, so a restored state resumes the
//! same sequence.

use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, OutputCtx, OutputPort, StepError, UpdateCtx};
use shipland_framework::registry::Kind;
use shipland_framework::rng::RngStream;

/// Parameters of [`GaussianNoise`].
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct GaussianNoiseParams {
    /// The noise's mean, in `unit`.
    pub mean: f64,
    /// The noise's standard deviation, in `unit`.
    #[schemars(extend("range" = "[0, inf)"))]
    pub sigma: f64,
    /// The unit of `y` (and of `mean` and `sigma`); `"1"`: dimensionless.
    pub unit: String,
}

impl Default for GaussianNoiseParams {
    fn default() -> Self {
        GaussianNoiseParams {
            mean: 0.0,
            sigma: 1.0,
            unit: "1".to_string(),
        }
    }
}

/// What the noise source remembers between steps.
#[derive(Serialize, Deserialize, Clone, Debug)]
struct NoiseState {
    /// The sample `output` writes, in `unit`.
    y: f64,
    /// Where stream `noise` stands.
    rng: RngStream,
}

/// Kind `gaussian_noise`: `y = mean + sigma · N(0, 1)`, a fresh, independent
/// sample at each of the block's steps (so its bandwidth is half its rate).
///
/// | port    | type  | unit   | rate             | feedthrough |
/// |---------|-------|--------|------------------|-------------|
/// | out `y` | `f64` | `unit` | the block's rate | —           |
///
/// ```
/// # use shipland_framework::harness::Harness;
/// # let registry = shipland_components::registry();
/// let params = r#"(mean: 0.0, sigma: 0.5, unit: "m")"#;
/// let mut a = Harness::with_seed(&registry, "gaussian_noise", params, 100.0, 7)?;
/// let mut b = Harness::with_seed(&registry, "gaussian_noise", params, 100.0, 7)?;
/// for _ in 0..10 {
///     a.step()?;
///     b.step()?;
///     assert_eq!(a.f64("y")?.to_bits(), b.f64("y")?.to_bits()); // same seed, same bits
/// }
/// # Ok::<(), String>(())
/// ```
pub struct GaussianNoise {
    mean: f64,
    sigma: f64,
    state: NoiseState,
    y: OutputPort<f64>,
}

impl Kind for GaussianNoise {
    const NAME: &'static str = "gaussian_noise";
    const SUMMARY: &'static str = "White Gaussian noise: y = mean + sigma N(0, 1), a new sample each step";
    type Params = GaussianNoiseParams;
    fn defaults() -> String {
        shipland_framework::registry::defaults_of::<GaussianNoiseParams>()
    }

    fn build(p: GaussianNoiseParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        // The schema checked both: mean finite, sigma ≥ 0.
        let (mean, sigma) = (p.mean, p.sigma);
        let y = b.output::<f64>("y", &p.unit, "mean + sigma · N(0, 1)");
        let mut rng = b.rng("noise");
        let first = rng.gaussian(mean, sigma);
        Ok(Box::new(GaussianNoise {
            mean,
            sigma,
            state: NoiseState { y: first, rng },
            y,
        }))
    }
}

impl Component for GaussianNoise {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        ctx.set(self.y, self.state.y);
        Ok(())
    }

    fn update(&mut self, _ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        self.state.y = self.state.rng.gaussian(self.mean, self.sigma);
        Ok(())
    }

    shipland_framework::state_in_field!(state);
}

#[cfg(test)]
mod tests {
    use shipland_framework::harness::Harness;

    fn bench(params: &str, seed: u64) -> Harness {
        Harness::with_seed(&crate::registry(), "gaussian_noise", params, 100.0, seed).unwrap()
    }

    /// The next `n` samples, as bits.
    fn samples(h: &mut Harness, n: usize) -> Vec<u64> {
        (0..n)
            .map(|_| {
                h.step().unwrap();
                h.f64("y").unwrap().to_bits()
            })
            .collect()
    }

    #[test]
    fn has_the_mean_and_sigma_it_was_given() {
        let (mean, sigma, n) = (3.0, 0.25, 100_000);
        let mut h = bench(&format!("(mean: {mean:?}, sigma: {sigma:?})"), 11);
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            h.step().unwrap();
            let x = h.f64("y").unwrap() - mean;
            s += x;
            s2 += x * x;
        }
        let nf = n as f64;
        let sample_mean = s / nf;
        let sample_sigma = (s2 / nf - sample_mean * sample_mean).sqrt();
        // Standard errors: of the mean σ/√n, of the standard deviation σ/√(2n).
        // Five of them: a correct source fails with probability < 1e-6.
        let se_mean = sigma / nf.sqrt();
        let se_sigma = sigma / (2.0 * nf).sqrt();
        assert!(
            sample_mean.abs() < 5.0 * se_mean,
            "mean off by {sample_mean} (5 SE = {})",
            5.0 * se_mean
        );
        assert!(
            (sample_sigma - sigma).abs() < 5.0 * se_sigma,
            "sigma {sample_sigma}, want {sigma} ± {}",
            5.0 * se_sigma
        );
    }

    #[test]
    fn the_same_seed_gives_the_same_bits_and_another_seed_others() {
        let a = samples(&mut bench("()", 5), 50);
        assert_eq!(a, samples(&mut bench("()", 5), 50));
        let b = samples(&mut bench("()", 6), 50);
        assert!(a.iter().zip(&b).all(|(x, y)| x != y), "seeds 5 and 6 share a sample");
    }

    #[test]
    fn a_sample_is_fresh_at_each_step_and_stable_within_one() {
        let mut h = bench("()", 1);
        h.output_only().unwrap();
        let first = h.f64("y").unwrap();
        h.output_only().unwrap();
        assert_eq!(h.f64("y").unwrap().to_bits(), first.to_bits());
        let next = samples(&mut h, 3);
        assert_eq!(next[0], first.to_bits());
        assert!(next[0] != next[1] && next[1] != next[2]);
    }

    #[test]
    fn a_restored_state_resumes_the_identical_sequence() {
        let mut h = bench("(sigma: 2.0)", 9);
        samples(&mut h, 10);
        let saved = h.save_state().unwrap();
        let expected = samples(&mut h, 20);
        // Another seed: everything the sequence depends on must come from the state.
        let mut back = bench("(sigma: 2.0)", 1234);
        back.load_state(&saved).unwrap();
        assert_eq!(samples(&mut back, 20), expected);
    }

    #[test]
    fn sigma_zero_is_the_mean_and_a_negative_sigma_is_refused() {
        let mut h = bench("(mean: 1.5, sigma: 0.0)", 3);
        assert!(samples(&mut h, 5).iter().all(|&b| f64::from_bits(b) == 1.5));
        let err = Harness::new(
            &crate::registry(),
            "gaussian_noise",
            r#"(sigma: -1.0, unit: "m")"#,
            10.0,
        )
        .err()
        .unwrap();
        assert_eq!(
            err,
            "sigma must be ≥ 0 (got -1); the noise's standard deviation, in `unit`"
        );
    }
}

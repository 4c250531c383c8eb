//! The nonlinear airframe's longitudinal modes against the book's linear model
//! (ch. 5, table 5.2) at the 25 m/s cruise trim: the short period after an elevator
//! doublet, the phugoid after a 1 m/s tailwind gust, the controls held at the trim.
//!
//! The modes are measured on the simulated response by Prony's method (a linear
//! recurrence fitted to evenly spaced samples; its characteristic roots are the
//! poles e^(s T)), which separates a well-damped oscillation from the other modes
//! better than zero crossings do: the phugoid here is damped ζ ≈ 0.46, and a slow
//! real mode (the density's change with height) bends its crossings.

use super::design::{self, DESIGN_AIRSPEED_MPS, DESIGN_HEIGHT_M, Mode};
use super::*;
use crate::forces::G;
use nalgebra::{Complex, Matrix3, Vector3};
use shipland_framework::harness::Harness;
use shipland_framework::math;

/// Prony's method, order 3: the continuous-time poles of the samples of `series`
/// taken every `every` seconds from `t0` to `t1`: the least-squares fit of x[n] =
/// a1 x[n−1] + a2 x[n−2] + a3 x[n−3], whose characteristic roots z give s = ln z / T.
fn prony3(series: &[(f64, f64)], t0: f64, t1: f64, every: f64) -> Vec<Complex<f64>> {
    let x: Vec<f64> = series
        .iter()
        .filter(|(t, _)| *t >= t0 - 1e-9 && *t <= t1 + 1e-9)
        .step_by((every / 0.01).round() as usize)
        .map(|s| s.1)
        .collect();
    let mut ata = Matrix3::<f64>::zeros();
    let mut atb = Vector3::<f64>::zeros();
    for n in 3..x.len() {
        let row = Vector3::new(x[n - 1], x[n - 2], x[n - 3]);
        ata += row * row.transpose();
        atb += row * x[n];
    }
    let a = ata.lu().solve(&atb).unwrap();
    let companion = Matrix3::new(a[0], a[1], a[2], 1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
    companion
        .complex_eigenvalues()
        .iter()
        .map(|z| Complex::new(math::ln(z.norm()), math::atan2(z.im, z.re)) / every)
        .collect()
}

/// The oscillatory pair among `poles`.
fn oscillation(poles: &[Complex<f64>]) -> Mode {
    let z = poles.iter().find(|z| z.im > 1e-6).expect("no oscillatory pole");
    Mode {
        omega_n: z.norm(),
        zeta: -z.re / z.norm(),
    }
}

/// The airframe trimmed at 25 m/s for `duration_s`, `disturb(h, t)` setting its
/// inputs before each step; returns (t, α − α*) and (t, V − 25).
type Series = Vec<(f64, f64)>;
fn response(duration_s: f64, mut disturb: impl FnMut(&mut Harness, f64, f64)) -> (Series, Series) {
    let mut h = Harness::new(&registry(), "aerosonde_airframe", "(airspeed_mps: 25.0)", 100.0).unwrap();
    h.output_only().unwrap();
    let trim_e = h.vec3("surfaces").unwrap()[0];
    let alpha_trim = h.f64("alpha").unwrap();
    let (mut alpha, mut v) = (vec![], vec![]);
    for k in 0..(duration_s * 100.0).round() as usize {
        let t = k as f64 * 0.01;
        disturb(&mut h, t, trim_e);
        h.step().unwrap();
        h.output_only().unwrap();
        alpha.push((t + 0.01, h.f64("alpha").unwrap() - alpha_trim));
        v.push((t + 0.01, h.f64("airspeed").unwrap() - DESIGN_AIRSPEED_MPS));
    }
    (alpha, v)
}

fn book_modes() -> (Mode, Mode) {
    let l = design::linearise(&shipped_airframe(), DESIGN_AIRSPEED_MPS, DESIGN_HEIGHT_M);
    let m = design::oscillatory_modes(&l.a_lon);
    (m[1], m[0])
}

#[test]
fn the_book_s_linear_model_has_its_short_period_and_phugoid() {
    // Table 5.2 at the trim: short period ω_n = 3.74 rad/s, ζ = 0.355; phugoid
    // 0.524 rad/s, ζ = 0.457, well damped by the propeller's speed damping
    // ρ S_prop C_prop Va / m = 0.45 /s.
    let (short, phugoid) = book_modes();
    assert!(
        (short.omega_n - 3.74).abs() < 0.01 && (short.zeta - 0.355).abs() < 0.005,
        "{short:?}"
    );
    assert!(
        (phugoid.omega_n - 0.524).abs() < 0.005 && (phugoid.zeta - 0.457).abs() < 0.005,
        "{phugoid:?}"
    );
}

#[test]
fn the_short_period_is_the_book_s_within_5_percent() {
    // A ±2° elevator doublet of 2 × 0.15 s excites the short period and hardly the
    // phugoid; α rings at the short period. Measured 3.80 rad/s, ζ 0.357 (the
    // quadratic drag and the lift of the elevator's trim are the differences to
    // the linear model).
    let (short, _) = book_modes();
    let pulse = 2.0_f64.to_radians();
    let (alpha, _) = response(4.0, |h, t, trim_e| {
        let de = if t < 0.15 {
            trim_e + pulse
        } else if t < 0.3 {
            trim_e - pulse
        } else {
            trim_e
        };
        h.set_input("delta_e", Value::F64(de)).unwrap();
    });
    let got = oscillation(&prony3(&alpha, 0.5, 3.5, 0.05));
    assert!(
        ((got.omega_n - short.omega_n) / short.omega_n).abs() < 0.05,
        "short period {got:?}, book {short:?}"
    );
    assert!(
        (got.zeta - short.zeta).abs() < 0.03,
        "short period {got:?}, book {short:?}"
    );
}

#[test]
fn the_phugoid_is_the_book_s_within_5_percent_and_near_lanchester_s() {
    // A 1 m/s tailwind from t = 1 s takes 1 m/s of airspeed at once: the phugoid,
    // barely the short period. Measured 0.521 rad/s, ζ 0.456; Lanchester's √2 g / V
    // = 0.555 rad/s ignores the damping and the propeller.
    let (_, phugoid) = book_modes();
    let (_, v) = response(40.0, |h, t, _| {
        if (t - 1.0).abs() < 1e-9 {
            h.set_input("wind", Value::Vec3([1.0, 0.0, 0.0])).unwrap();
        }
    });
    let got = oscillation(&prony3(&v, 4.0, 30.0, 0.25));
    assert!(
        ((got.omega_n - phugoid.omega_n) / phugoid.omega_n).abs() < 0.05,
        "phugoid {got:?}, book {phugoid:?}"
    );
    assert!(
        (got.zeta - phugoid.zeta).abs() < 0.03,
        "phugoid {got:?}, book {phugoid:?}"
    );
    let lanchester = math::sqrt(2.0) * G / DESIGN_AIRSPEED_MPS;
    assert!(
        ((got.omega_n - lanchester) / lanchester).abs() < 0.10,
        "{got:?} vs {lanchester}"
    );
}

//! The one place for math whose last bits could differ between machines.
//!
//! `f64::sin`, `exp`, `atan2` and friends call the platform's C library, whose
//! results can differ in the last bit between systems and versions. Everything a
//! component computes that ends up in a record goes through these functions, which
//! are the pure-Rust `libm` crate: the same bits on every machine. `sqrt`, `+ − × ÷`
//! and `abs` are exact in IEEE 754 and may be used directly.

pub use core::f64::consts::{E, FRAC_PI_2, FRAC_PI_4, PI, TAU};

#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}
#[inline]
pub fn tan(x: f64) -> f64 {
    libm::tan(x)
}
#[inline]
pub fn asin(x: f64) -> f64 {
    libm::asin(x)
}
#[inline]
pub fn acos(x: f64) -> f64 {
    libm::acos(x)
}
#[inline]
pub fn atan(x: f64) -> f64 {
    libm::atan(x)
}
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}
#[inline]
pub fn expm1(x: f64) -> f64 {
    libm::expm1(x)
}
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}
#[inline]
pub fn log10(x: f64) -> f64 {
    libm::log10(x)
}
#[inline]
pub fn pow(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    libm::hypot(x, y)
}
#[inline]
pub fn sinh(x: f64) -> f64 {
    libm::sinh(x)
}
#[inline]
pub fn cosh(x: f64) -> f64 {
    libm::cosh(x)
}
#[inline]
pub fn tanh(x: f64) -> f64 {
    libm::tanh(x)
}
/// Exact in IEEE 754; here so that code can use one module for all of it.
#[inline]
pub fn sqrt(x: f64) -> f64 {
    x.sqrt()
}
/// Sine and cosine of one angle.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// Wraps an angle to (−π, π].
pub fn wrap_pi(a: f64) -> f64 {
    // Inside (−π, π) the remainder is `a` itself (the nearest multiple of 2π is 0
    // and the remainder is exact): the same bits, without the call.
    if a > -PI && a < PI {
        return a;
    }
    let r = libm::remainder(a, TAU);
    if r <= -PI { r + TAU } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pins a few results bit for bit: a change of `libm` that moved them would
    /// change every record made before it.
    #[test]
    fn results_are_pinned_bit_for_bit() {
        assert_eq!(sin(1.0).to_bits(), 0x3feaed548f090cee);
        assert_eq!(exp(1.0).to_bits(), 0x4005bf0a8b14576a);
        assert_eq!(atan2(1.0, 2.0).to_bits(), 0x3fddac670561bb4f);
    }

    #[test]
    fn wrap_pi_lands_in_range() {
        assert!((wrap_pi(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_pi(-3.5 * PI) - 0.5 * PI).abs() < 1e-12);
        assert_eq!(wrap_pi(0.25), 0.25);
    }
}

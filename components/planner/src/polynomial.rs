//! Reference functions of the virtual arc τ: eq. 2 of Kaminer et al., *Cooperative
//! Control of Small UAVs for Naval Applications*, after Yakimenko (2000).
//!
//! One polynomial per coordinate,
//!
//! ```text
//! x(τ) = Σ_{k=0..n} a_k · (max(1, k−2))! · τ^k / k!  = a0 + a1 τ + a2 τ²/2 + a3 τ³/6 + a4 τ⁴/12 + a5 τ⁵/20 + …
//! ```
//!
//! whose coefficients come from the boundary conditions: the value and the
//! derivatives (with respect to τ) of orders 1..=d0 at τ = 0 and 1..=df at τ = τf.
//! The least degree that meets them is n* = d0 + df + 1; a degree n > n* leaves
//! n − n* free coefficients ℵ (the highest ones), which the search may vary.
//!
//! **Numerics.** τ of a 3 km leg is ~3 000, so τ⁵ ~ 10¹⁷: the coefficients a_k are
//! badly scaled. Internally the polynomial is kept in the normalised arc s = τ/τf ∈
//! [0, 1], `x = Σ b_k s^k`, with b_k = a_k c_k τf^k (c_k = max(1, k−2)!/k!): every b_k
//! is in the coordinate's unit (metres for a position) and is its contribution at
//! s = 1. The start conditions give b_0..=b_d0 directly (b_r = τf^r x^(r)(0) / r!);
//! the end conditions give the next df + 1 by a small linear system whose matrix
//! depends only on (d0, df, n), so [`ReferenceBasis`] factors it once. The free
//! coefficients ℵ are given as normalised b_k (metres for a position), so that the
//! search varies numbers of one scale. [`ReferenceFunction::coefficients`] returns the
//! paper's a_k.
//!
//! Calls: build a [`ReferenceBasis`] once for (d0, df, number of free coefficients),
//! then [`ReferenceBasis::fit`] per coordinate and τf, then
//! [`ReferenceFunction::eval`] at any τ.

use crate::error::PlanError;
use nalgebra::{DMatrix, DVector};

/// Highest degree a reference function may have (12 coefficients).
pub const MAX_DEGREE: usize = 11;

/// k! as f64 (exact for k ≤ 18).
fn factorial(k: usize) -> f64 {
    (1..=k).fold(1.0, |p, i| p * i as f64)
}

/// c_k = max(1, k−2)! / k!, the factor of a_k τ^k in eq. 2.
pub fn eq2_factor(k: usize) -> f64 {
    factorial(k.saturating_sub(2).max(1)) / factorial(k)
}

/// The solved part of the boundary-value problem for one (d0, df, number of free
/// coefficients): the LU factors of the end-condition matrix.
#[derive(Clone, Debug)]
pub struct ReferenceBasis {
    d0: usize,
    df: usize,
    degree: usize,
    /// Inverse of the (df+1)×(df+1) matrix M[r][i] = d^r/ds^r s^(d0+1+i) at s = 1.
    end_inverse: DMatrix<f64>,
}

impl ReferenceBasis {
    /// The basis matching derivatives up to order `d0` at the start and `df` at the
    /// end, with `free` extra coefficients ℵ: degree n = d0 + df + 1 + free.
    pub fn new(d0: usize, df: usize, free: usize) -> Result<Self, PlanError> {
        let degree = d0 + df + 1 + free;
        if degree > MAX_DEGREE {
            return Err(PlanError::Degree {
                degree,
                max: MAX_DEGREE,
            });
        }
        let m = DMatrix::from_fn(df + 1, df + 1, |r, i| falling(d0 + 1 + i, r));
        // The matrix is a confluent Vandermonde matrix at s = 1 of the distinct
        // powers d0+1..=d0+df+1: always invertible.
        let end_inverse = m.try_inverse().ok_or(PlanError::Degree {
            degree,
            max: MAX_DEGREE,
        })?;
        Ok(Self {
            d0,
            df,
            degree,
            end_inverse,
        })
    }

    /// The degree n of the functions this basis fits.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// Number of free coefficients ℵ.
    pub fn free(&self) -> usize {
        self.degree - (self.d0 + self.df + 1)
    }

    /// Fits one coordinate: `start[r]` = x^(r)(0) for r = 0..=d0, `end[r]` = x^(r)(τf)
    /// for r = 0..=df (derivatives with respect to τ), `free` the normalised free
    /// coefficients b_(n*+1..=n). Lengths must match the basis; τf > 0.
    pub fn fit(&self, start: &[f64], end: &[f64], tau_f: f64, free: &[f64]) -> Result<ReferenceFunction, PlanError> {
        if start.len() != self.d0 + 1 || end.len() != self.df + 1 || free.len() != self.free() {
            return Err(PlanError::BoundaryConditions {
                start: start.len(),
                end: end.len(),
                free: free.len(),
                want_start: self.d0 + 1,
                want_end: self.df + 1,
                want_free: self.free(),
            });
        }
        if !(tau_f > 0.0 && tau_f.is_finite()) {
            return Err(PlanError::ArcLength { tau_f });
        }
        let mut b = [0.0; MAX_DEGREE + 1];
        let mut scale = 1.0;
        for (r, &x) in start.iter().enumerate() {
            b[r] = scale * x / factorial(r);
            scale *= tau_f;
        }
        let n_star = self.d0 + self.df + 1;
        b[n_star + 1..=self.degree].copy_from_slice(free);
        // End conditions: Σ_k b_k k!/(k−r)! = τf^r x^(r)(τf); move the known terms right.
        let mut rhs = DVector::zeros(self.df + 1);
        let mut scale = 1.0;
        for (r, &x) in end.iter().enumerate() {
            let known: f64 = (0..=self.degree)
                .filter(|k| *k <= self.d0 || *k > n_star)
                .map(|k| b[k] * falling(k, r))
                .sum();
            rhs[r] = scale * x - known;
            scale *= tau_f;
        }
        let solved = &self.end_inverse * rhs;
        for i in 0..=self.df {
            b[self.d0 + 1 + i] = solved[i];
        }
        Ok(ReferenceFunction {
            tau_f,
            degree: self.degree,
            b,
        })
    }
}

/// k!/(k−r)! (the r-th derivative of s^k at s = 1); 0 when r > k.
fn falling(k: usize, r: usize) -> f64 {
    if r > k {
        0.0
    } else {
        ((k - r + 1)..=k).fold(1.0, |p, i| p * i as f64)
    }
}

/// One reference function x(τ), τ ∈ [0, τf] (eq. 2), kept in the normalised arc.
#[derive(Clone, Debug, PartialEq)]
pub struct ReferenceFunction {
    tau_f: f64,
    degree: usize,
    /// b_k, coefficients of s^k, s = τ/τf.
    b: [f64; MAX_DEGREE + 1],
}

impl ReferenceFunction {
    /// The function of the paper's coefficients `a` (a_0..=a_n of eq. 2) on [0, τf].
    pub fn from_coefficients(a: &[f64], tau_f: f64) -> Result<Self, PlanError> {
        if a.is_empty() || a.len() > MAX_DEGREE + 1 {
            return Err(PlanError::Degree {
                degree: a.len().saturating_sub(1),
                max: MAX_DEGREE,
            });
        }
        if !(tau_f > 0.0 && tau_f.is_finite()) {
            return Err(PlanError::ArcLength { tau_f });
        }
        let mut b = [0.0; MAX_DEGREE + 1];
        let mut scale = 1.0;
        for (k, &ak) in a.iter().enumerate() {
            b[k] = ak * eq2_factor(k) * scale;
            scale *= tau_f;
        }
        Ok(Self {
            tau_f,
            degree: a.len() - 1,
            b,
        })
    }

    /// The arc's end τf.
    pub fn tau_f(&self) -> f64 {
        self.tau_f
    }

    /// Degree n.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The paper's coefficients a_0..=a_n (eq. 2).
    pub fn coefficients(&self) -> Vec<f64> {
        let mut scale = 1.0;
        (0..=self.degree)
            .map(|k| {
                let a = self.b[k] / (eq2_factor(k) * scale);
                scale *= self.tau_f;
                a
            })
            .collect()
    }

    /// (x, x′, x″) at τ (derivatives with respect to τ), by Horner's rule in s.
    #[inline]
    pub fn eval2(&self, tau: f64) -> [f64; 3] {
        let s = tau / self.tau_f;
        let (mut p0, mut p1, mut p2) = (0.0, 0.0, 0.0);
        for &b in self.b[..=self.degree].iter().rev() {
            p2 = p2 * s + p1;
            p1 = p1 * s + p0;
            p0 = p0 * s + b;
        }
        let inv = 1.0 / self.tau_f;
        [p0, p1 * inv, 2.0 * p2 * inv * inv]
    }

    /// (x, x′) at τ.
    #[inline]
    pub fn eval1(&self, tau: f64) -> [f64; 2] {
        let s = tau / self.tau_f;
        let (mut p0, mut p1) = (0.0, 0.0);
        for &b in self.b[..=self.degree].iter().rev() {
            p1 = p1 * s + p0;
            p0 = p0 * s + b;
        }
        [p0, p1 * (1.0 / self.tau_f)]
    }

    /// (x, x′, x″, x‴) at τ (derivatives with respect to τ), by Horner's rule in s.
    #[inline]
    pub fn eval(&self, tau: f64) -> [f64; 4] {
        let s = tau / self.tau_f;
        let (mut p0, mut p1, mut p2, mut p3) = (0.0, 0.0, 0.0, 0.0);
        for &b in self.b[..=self.degree].iter().rev() {
            p3 = p3 * s + p2;
            p2 = p2 * s + p1;
            p1 = p1 * s + p0;
            p0 = p0 * s + b;
        }
        // After the loop p1 = p′(s), p2 = p″(s)/2!, p3 = p‴(s)/3! (the Taylor coefficients at s).
        let inv = 1.0 / self.tau_f;
        [p0, p1 * inv, 2.0 * p2 * inv * inv, 6.0 * p3 * inv * inv * inv]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq2_factors_match_the_paper() {
        // a0 + a1 τ + a2 τ²/2 + a3 τ³/6 + a4 τ⁴/12 + a5 τ⁵/20 + a6 τ⁶/30.
        let want = [1.0, 1.0, 0.5, 1.0 / 6.0, 1.0 / 12.0, 1.0 / 20.0, 1.0 / 30.0];
        for (k, w) in want.iter().enumerate() {
            assert!((eq2_factor(k) - w).abs() < 1e-15, "k = {k}");
        }
    }

    #[test]
    fn a_quintic_meets_its_six_conditions() {
        let basis = ReferenceBasis::new(2, 2, 0).unwrap();
        assert_eq!(basis.degree(), 5);
        let tau_f = 2_500.0;
        let f = basis
            .fit(&[100.0, 0.8, 1e-3], &[-40.0, -0.3, -2e-4], tau_f, &[])
            .unwrap();
        let s = f.eval(0.0);
        let e = f.eval(tau_f);
        for (got, want) in [
            (s[0], 100.0),
            (s[1], 0.8),
            (s[2], 1e-3),
            (e[0], -40.0),
            (e[1], -0.3),
            (e[2], -2e-4),
        ] {
            assert!((got - want).abs() < 1e-9 * (1.0 + want.abs()), "{got} vs {want}");
        }
    }

    #[test]
    fn free_coefficients_keep_the_conditions_and_change_the_middle() {
        let basis = ReferenceBasis::new(2, 2, 2).unwrap();
        assert_eq!((basis.degree(), basis.free()), (7, 2));
        let f0 = basis
            .fit(&[0.0, 1.0, 0.0], &[500.0, 1.0, 0.0], 600.0, &[0.0, 0.0])
            .unwrap();
        let f1 = basis
            .fit(&[0.0, 1.0, 0.0], &[500.0, 1.0, 0.0], 600.0, &[50.0, -20.0])
            .unwrap();
        for tau in [0.0, 600.0] {
            let (a, b) = (f0.eval(tau), f1.eval(tau));
            for r in 0..3 {
                assert!((a[r] - b[r]).abs() < 1e-9, "τ {tau}, order {r}");
            }
        }
        assert!((f0.eval(300.0)[0] - f1.eval(300.0)[0]).abs() > 0.1);
    }

    #[test]
    fn derivatives_agree_with_finite_differences_and_coefficients_round_trip() {
        let basis = ReferenceBasis::new(2, 2, 1).unwrap();
        let f = basis.fit(&[3.0, 0.5, 0.01], &[-7.0, 1.0, 0.0], 80.0, &[4.0]).unwrap();
        let h = 1e-4;
        for tau in [5.0, 33.0, 71.0] {
            let (m, c, p) = (f.eval(tau - h), f.eval(tau), f.eval(tau + h));
            for r in 0..3 {
                let fd = (p[r] - m[r]) / (2.0 * h);
                assert!(
                    (fd - c[r + 1]).abs() < 1e-6 * (1.0 + fd.abs()),
                    "τ {tau} order {}",
                    r + 1
                );
            }
            assert_eq!(f.eval2(tau), [c[0], c[1], c[2]]);
            assert_eq!(f.eval1(tau), [c[0], c[1]]);
        }
        let g = ReferenceFunction::from_coefficients(&f.coefficients(), 80.0).unwrap();
        for tau in [0.0, 12.5, 80.0] {
            assert!((g.eval(tau)[0] - f.eval(tau)[0]).abs() < 1e-10);
        }
        // Eq. 2 summed term by term from a_k gives the same value.
        let a = f.coefficients();
        let tau: f64 = 47.0;
        let direct: f64 = a
            .iter()
            .enumerate()
            .map(|(k, ak)| ak * eq2_factor(k) * tau.powi(k as i32))
            .sum();
        assert!((direct - f.eval(tau)[0]).abs() < 1e-9);
    }

    #[test]
    fn bad_conditions_are_refused() {
        let basis = ReferenceBasis::new(2, 2, 0).unwrap();
        let e = basis.fit(&[0.0, 1.0], &[0.0, 1.0, 0.0], 10.0, &[]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "reference function: 2 start, 3 end and 0 free values given; this basis needs 3 start, 3 end and 0 free"
        );
        let e = basis.fit(&[0.0, 1.0, 0.0], &[0.0, 1.0, 0.0], 0.0, &[]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "reference function: arc length τf = 0 must be positive and finite"
        );
        let e = ReferenceBasis::new(2, 2, 9).unwrap_err();
        assert_eq!(
            e.to_string(),
            "reference function: degree 14 exceeds the largest supported, 11"
        );
    }
}

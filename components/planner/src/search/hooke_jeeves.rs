//! Hooke–Jeeves pattern search, feasible-first ([`Score::better_than`]).
//!
//! From a base point b with step h: an *exploratory move* tries, axis by axis in
//! index order, x + h e_i and (if that is not better) x − h e_i, keeping whichever
//! is better. When it improves on b, a *pattern move* jumps to x + (x − b) and
//! explores there, and keeps doing so while that improves; otherwise h is halved.
//! It stops when h falls below the tolerance or the budget is spent.

use super::{Counted, Score, SearchResult, SearchSettings};

/// Hooke–Jeeves from `x0`; see the module doc.
pub fn minimize(f: &mut dyn FnMut(&[f64]) -> Score, x0: &[f64], s: &SearchSettings) -> SearchResult {
    let eps = s.epsilon;
    let mut obj = Counted::new(f, s);
    let mut base = x0.to_vec();
    let mut f_base = obj.eval(&base);
    let mut h = s.initial_step;
    let mut iterations = 0;
    while h >= s.tolerance && !obj.exhausted() {
        iterations += 1;
        let (mut x, mut fx) = explore(&mut obj, &base, f_base, h, eps);
        if !fx.better_than(&f_base, eps) {
            h *= 0.5;
            continue;
        }
        loop {
            let xp: Vec<f64> = x.iter().zip(&base).map(|(xi, bi)| 2.0 * xi - bi).collect();
            base = x;
            f_base = fx;
            if obj.exhausted() {
                break;
            }
            let fp = obj.eval(&xp);
            let (x2, f2) = explore(&mut obj, &xp, fp, h, eps);
            if f2.better_than(&f_base, eps) {
                x = x2;
                fx = f2;
            } else {
                break;
            }
        }
    }
    SearchResult {
        x: base,
        score: f_base,
        iterations,
        evaluations: obj.evaluations,
        converged: h < s.tolerance,
    }
}

/// One exploratory move around `x` (scored `fx`) with step `h`.
fn explore(obj: &mut Counted<'_>, x: &[f64], fx: Score, h: f64, eps: f64) -> (Vec<f64>, Score) {
    let mut x = x.to_vec();
    let mut fx = fx;
    for i in 0..x.len() {
        for sign in [1.0, -1.0] {
            let keep = x[i];
            x[i] = keep + sign * h;
            let ft = obj.eval(&x);
            if ft.better_than(&fx, eps) {
                fx = ft;
                break;
            }
            x[i] = keep;
        }
    }
    (x, fx)
}

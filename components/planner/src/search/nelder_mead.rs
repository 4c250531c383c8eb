//! Nelder–Mead downhill simplex, feasible-first ([`Score::better_than`]).
//!
//! Coefficients of Gao and Han (2012), *Implementing the Nelder–Mead simplex
//! algorithm with adaptive parameters*: reflection α = 1, expansion β = 1 + 2/n,
//! contraction γ = 0.75 − 1/(2n), shrink δ = 1 − 1/n (n ≥ 2; n = 1 uses n = 2's, the
//! classic 1, 2, ½, ½). The initial simplex is x0 and x0 + h e_i. Each iteration
//! sorts the vertices (stable, feasible-first), reflects the worst through the
//! centroid of the others, then expands, contracts (outside or inside) or shrinks
//! as the classic rules say, every "f(a) < f(b)" read as "a better than b". It
//! stops when every vertex is within the tolerance of the best (∞-norm) or the
//! budget is spent; then restarts a fresh simplex around the best, up to
//! `restarts` times, stopping early when a restart finds nothing better.

use super::{Counted, Score, SearchResult, SearchSettings};
use std::cmp::Ordering;

/// Nelder–Mead from `x0`; see the module doc.
pub fn minimize(f: &mut dyn FnMut(&[f64]) -> Score, x0: &[f64], s: &SearchSettings) -> SearchResult {
    let mut obj = Counted::new(f, s);
    let mut best_x = x0.to_vec();
    let mut best = obj.eval(x0);
    let mut iterations = 0;
    let mut converged = false;
    for round in 0..=s.restarts {
        let (x, score, its, conv) = run(&mut obj, &best_x, best, s);
        iterations += its;
        converged = conv;
        let improved = score.better_than(&best, s.epsilon);
        if improved || round == 0 {
            best_x = x;
            best = score;
        }
        if !improved && round > 0 || obj.exhausted() {
            break;
        }
    }
    SearchResult {
        x: best_x,
        score: best,
        iterations,
        evaluations: obj.evaluations,
        converged,
    }
}

fn order(a: &Score, b: &Score, eps: f64) -> Ordering {
    if a.better_than(b, eps) {
        Ordering::Less
    } else if b.better_than(a, eps) {
        Ordering::Greater
    } else {
        Ordering::Equal
    }
}

/// One simplex run from `x0` (already scored `f0`): (best, its score, iterations, converged).
fn run(obj: &mut Counted<'_>, x0: &[f64], f0: Score, s: &SearchSettings) -> (Vec<f64>, Score, usize, bool) {
    let n = x0.len();
    let dim = n.max(2) as f64;
    let (alpha, beta, gamma, delta) = (1.0, 1.0 + 2.0 / dim, 0.75 - 0.5 / dim, 1.0 - 1.0 / dim);
    let eps = s.epsilon;
    let mut simplex: Vec<(Vec<f64>, Score)> = Vec::with_capacity(n + 1);
    simplex.push((x0.to_vec(), f0));
    for i in 0..n {
        let mut x = x0.to_vec();
        x[i] += s.initial_step;
        let fx = obj.eval(&x);
        simplex.push((x, fx));
    }
    let mut iterations = 0;
    let point = |c: &[f64], toward: &[f64], t: f64| -> Vec<f64> {
        c.iter().zip(toward).map(|(ci, wi)| ci + t * (wi - ci)).collect()
    };
    loop {
        simplex.sort_by(|a, b| order(&a.1, &b.1, eps));
        let size = simplex[1..]
            .iter()
            .flat_map(|(x, _)| x.iter().zip(&simplex[0].0).map(|(a, b)| (a - b).abs()))
            .fold(0.0, f64::max);
        if size < s.tolerance {
            let (x, f) = simplex.swap_remove(0);
            return (x, f, iterations, true);
        }
        if obj.exhausted() {
            let (x, f) = simplex.swap_remove(0);
            return (x, f, iterations, false);
        }
        iterations += 1;
        let mut c = vec![0.0; n];
        for (x, _) in &simplex[..n] {
            for (ci, xi) in c.iter_mut().zip(x) {
                *ci += xi / n as f64;
            }
        }
        let worst = simplex[n].clone();
        let xr = point(&c, &worst.0, -alpha);
        let fr = obj.eval(&xr);
        if fr.better_than(&simplex[0].1, eps) {
            let xe = point(&c, &xr, beta);
            let fe = obj.eval(&xe);
            simplex[n] = if fe.better_than(&fr, eps) { (xe, fe) } else { (xr, fr) };
            continue;
        }
        if fr.better_than(&simplex[n - 1].1, eps) {
            simplex[n] = (xr, fr);
            continue;
        }
        let (xc, fc, accept) = if fr.better_than(&worst.1, eps) {
            let xc = point(&c, &xr, gamma);
            let fc = obj.eval(&xc);
            let ok = !fr.better_than(&fc, eps);
            (xc, fc, ok)
        } else {
            let xc = point(&c, &worst.0, gamma);
            let fc = obj.eval(&xc);
            let ok = fc.better_than(&worst.1, eps);
            (xc, fc, ok)
        };
        if accept {
            simplex[n] = (xc, fc);
            continue;
        }
        let best = simplex[0].0.clone();
        for v in simplex.iter_mut().skip(1) {
            let x = point(&best, &v.0, delta);
            let fx = obj.eval(&x);
            *v = (x, fx);
        }
    }
}

//! A bounded derivative-free optimiser whose evaluations come in parallel batches: compass
//! (pattern) search on the box of the parameters' bounds.
//!
//! In the box scaled to [0, 1]^d, from the start x with step h (initially 1/4):
//!
//! 1. poll the 2d points x ± h·e_i (clipped to the box, duplicates and x itself dropped), all
//!    evaluated in one batch, so the simulations behind them run side by side;
//! 2. if the best poll point is lower than f(x), move there; otherwise halve h;
//! 3. stop when the next batch would exceed the evaluation budget or h < 1/64.
//!
//! Compass search converges to a stationary point of a smooth function (Kolda, Lewis & Torczon
//! 2003); on a noisy objective it is robust because it only compares values. Points already
//! evaluated are not evaluated again.
//!
//! The box maps to the parameters by x = lo + u ⊙ (hi − lo) (⊙: component by component), and
//! back by u = clamp((x − lo) ⊘ (hi − lo), 0, 1), with u_i = 0 where hi_i = lo_i.

use nalgebra::DVector;

/// One evaluated point.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Parameters (in their own units).
    pub x: DVector<f64>,
    /// Objective (infinite where the evaluation failed).
    pub f: f64,
}

/// Result of a search.
#[derive(Debug, Clone, PartialEq)]
pub struct Search {
    /// The best point found.
    pub best: Evaluation,
    /// Every evaluation, in order.
    pub trace: Vec<Evaluation>,
}

/// Smallest step, relative to the box.
const MIN_STEP: f64 = 1.0 / 64.0;

/// The box of the parameters' bounds and its scaling to [0, 1]^d.
struct UnitBox {
    /// Lower bounds.
    lo: DVector<f64>,
    /// hi − lo.
    span: DVector<f64>,
}

impl UnitBox {
    fn new(bounds: &[(f64, f64)]) -> UnitBox {
        let d = bounds.len();
        UnitBox {
            lo: DVector::from_iterator(d, bounds.iter().map(|b| b.0)),
            span: DVector::from_iterator(d, bounds.iter().map(|(lo, hi)| hi - lo)),
        }
    }

    /// The parameters at the scaled point `u`.
    fn to_x(&self, u: &DVector<f64>) -> DVector<f64> {
        &self.lo + u.component_mul(&self.span)
    }

    /// The scaled point of the parameters `x`, clamped into the box (0 along a flat bound).
    fn to_u(&self, x: &[f64]) -> DVector<f64> {
        DVector::from_fn(x.len(), |i, _| {
            if self.span[i] > 0.0 {
                ((x[i] - self.lo[i]) / self.span[i]).clamp(0.0, 1.0)
            } else {
                0.0
            }
        })
    }
}

/// A scaled point's identity for "already evaluated": its coordinates to 1e-9.
fn key(u: &DVector<f64>) -> Vec<i64> {
    u.iter().map(|v| (v * 1e9).round() as i64).collect()
}

/// The poll points u ± h·e_i, clipped to the box, without those in `seen` or repeated.
fn poll(u: &DVector<f64>, h: f64, seen: &[Vec<i64>]) -> Vec<DVector<f64>> {
    let mut poll: Vec<DVector<f64>> = Vec::new();
    for i in 0..u.len() {
        for s in [1.0, -1.0] {
            let mut p = u.clone();
            p[i] = (p[i] + s * h).clamp(0.0, 1.0);
            let k = key(&p);
            if !seen.contains(&k) && !poll.iter().any(|q| key(q) == k) {
                poll.push(p);
            }
        }
    }
    poll
}

/// Minimises over the box `bounds` from `start`, with at most `budget` evaluations (at least 1).
/// `evaluate` receives a batch of points and returns their objective values in order.
pub fn compass_search(
    bounds: &[(f64, f64)],
    start: &[f64],
    budget: usize,
    evaluate: &mut dyn FnMut(&[DVector<f64>]) -> Vec<f64>,
) -> Search {
    let unit = UnitBox::new(bounds);
    let mut u = unit.to_u(start);
    let mut trace: Vec<Evaluation> = Vec::new();
    let f0 = evaluate(&[unit.to_x(&u)])[0];
    trace.push(Evaluation {
        x: unit.to_x(&u),
        f: f0,
    });
    let mut fu = f0;
    let mut h = 0.25;
    let mut seen = vec![key(&u)];
    while h >= MIN_STEP {
        let poll = poll(&u, h, &seen);
        if poll.is_empty() {
            h *= 0.5;
            continue;
        }
        if trace.len() + poll.len() > budget {
            break;
        }
        let xs: Vec<DVector<f64>> = poll.iter().map(|p| unit.to_x(p)).collect();
        let fs = evaluate(&xs);
        let mut moved = false;
        for ((p, x), f) in poll.iter().zip(xs).zip(fs) {
            seen.push(key(p));
            trace.push(Evaluation { x, f });
            if f < fu {
                fu = f;
                u = p.clone();
                moved = true;
            }
        }
        if !moved {
            h *= 0.5;
        }
    }
    let x_best = unit.to_x(&u);
    let best = trace
        .iter()
        .filter(|e| e.f == fu)
        .find(|e| e.x == x_best)
        .cloned()
        .unwrap_or_else(|| trace[0].clone());
    Search { best, trace }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_minimum_of_a_bounded_quadratic_within_its_budget() {
        // f = (x − 0.37)² on [0, 1] from 0.2: to within the final step 1/64 of the box
        let mut calls = 0;
        let s = compass_search(&[(0.0, 1.0)], &[0.2], 20, &mut |xs| {
            calls += xs.len();
            xs.iter().map(|x| (x[0] - 0.37).powi(2)).collect()
        });
        assert!(calls <= 20 && s.trace.len() == calls);
        assert!((s.best.x[0] - 0.37).abs() <= 1.0 / 64.0, "{:?}", s.best);
    }

    #[test]
    fn two_parameters_and_a_minimum_on_the_bound() {
        // f = (a − 3)² + (b + 2)² on [0, 10] × [−1, 1]: minimum at (3, −1) on b's lower bound
        let s = compass_search(&[(0.0, 10.0), (-1.0, 1.0)], &[5.0, 0.0], 40, &mut |xs| {
            xs.iter()
                .map(|x| (x[0] - 3.0).powi(2) + (x[1] + 2.0).powi(2))
                .collect()
        });
        assert!((s.best.x[0] - 3.0).abs() <= 10.0 / 32.0, "{:?}", s.best);
        assert!((s.best.x[1] + 1.0).abs() < 1e-9, "{:?}", s.best);
        assert!(s.trace.len() <= 40);
    }

    #[test]
    fn failed_evaluations_are_never_chosen() {
        let s = compass_search(&[(0.0, 1.0)], &[0.5], 9, &mut |xs| {
            xs.iter()
                .map(|x| if x[0] > 0.6 { f64::INFINITY } else { -x[0] })
                .collect()
        });
        assert!(s.best.x[0] <= 0.6 && s.best.f.is_finite());
    }
}

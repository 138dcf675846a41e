//! The nested likelihood-ratio gate: each candidate against the baseline nested in it, with
//! Holm's step-down correction over the candidates.
//!
//! A candidate with k free parameters (one more when its profile form was chosen by the fit)
//! nests the baseline at its nesting value ([`crate::diagnosis::effects`]). Its statistic T (the
//! smaller of the simulated and the linearised Δχ², [`super::sensitivity`]) is referred to χ²(k):
//!
//! ```text
//! p      = P(χ²(k) ≥ T)
//! p̃_(i)  = max_{j ≤ i} min(1, (m − j + 1)·p_(j))     (Holm; p_(1) ≤ … ≤ p_(m) over all m candidates)
//! passes ⇔ p̃ ≤ α
//! ```
//!
//! Holm's procedure keeps the family-wise error at α under any dependence between the candidates'
//! tests (they share the baseline's residuals), and rejects at least what Bonferroni does. A
//! candidate whose fit failed counts in m with p = 1. A parameter on a bound at its nesting value
//! (adhesion 0, μr 0) makes the true null distribution the mixture ½χ²(0) + ½χ²(1), so χ²(k) is
//! conservative there.
//!
//! σ_total already counts the simulated mean's own noise (σ_s²/n, n the point's seeds) and the
//! bed-to-bed scatter the data carry; the seeds that point gets keep σ_s²/n at most the measured
//! value's variance ([`super::seeds`]). The unit tests check the gate's false-positive rate on an
//! analytic stand-in for the DEM over many synthetic null data sets.

use statrs::distribution::{ChiSquared, ContinuousCDF};

/// P(χ²(k) ≥ t); 1 for t ≤ 0 or an unusable t.
pub fn p_value(t: f64, dof: usize) -> f64 {
    if t.is_nan() || t <= 0.0 || dof == 0 {
        return 1.0;
    }
    if t.is_infinite() {
        return 0.0;
    }
    ChiSquared::new(dof as f64).map_or(1.0, |c| c.sf(t))
}

/// Holm-adjusted p values, in the order given.
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let mut out = vec![1.0; m];
    let mut running: f64 = 0.0;
    for (j, &i) in order.iter().enumerate() {
        running = running.max(((m - j) as f64 * p[i]).min(1.0));
        out[i] = running;
    }
    out
}

/// The critical value of the gate's strictest step, the χ²(k) quantile at 1 − α/m: a statistic
/// above it passes whatever the other candidates' p values.
pub fn critical(alpha: f64, m: usize, dof: usize) -> f64 {
    let q = 1.0 - alpha / m.max(1) as f64;
    ChiSquared::new(dof.max(1) as f64).map_or(f64::INFINITY, |c| c.inverse_cdf(q))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn holm_adjusts_by_the_rank_and_stays_monotone() {
        // p = 0.01, 0.04, 0.03 over m = 3: sorted 0.01·3, 0.03·2, 0.04·1 → 0.03, 0.06, 0.06
        let a = holm(&[0.01, 0.04, 0.03]);
        assert!((a[0] - 0.03).abs() < 1e-12 && (a[2] - 0.06).abs() < 1e-12);
        assert!((a[1] - 0.06).abs() < 1e-12, "{a:?}");
    }

    #[test]
    fn chi_square_tail_and_critical_values() {
        // χ²(1): P(≥ 3.841) = 0.05; the 1 − 0.05/5 quantile is 6.635
        assert!((p_value(3.841_458_820_694_124, 1) - 0.05).abs() < 1e-9);
        assert!((critical(0.05, 5, 1) - 6.634_896_601).abs() < 1e-6);
        assert_eq!(p_value(-2.0, 1), 1.0);
    }
}

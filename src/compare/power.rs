//! Replicates to resolve a difference: how many beds per lug a two-sided t test at level α' needs
//! to detect the observed difference |d| with power 1 − β, given the spread s the pair showed.
//!
//! The smallest n in 2…1000 with
//!
//! ```text
//! n ≥ ((t_{1−α'/2, n−1} + t_{1−β, n−1}) · s / |d|)²
//! ```
//!
//! (the t form of the normal-theory sample size, solved for n; the right side falls as n grows, so
//! the smallest such n is found by bisection). For a paired design s = s_d, the sd of the paired
//! differences, and n is the number of common beds; unpaired, s = sqrt(s_a² + s_b²) and n is per
//! lug. The comparison uses 1 − β = 0.80 and α' = α/m, Bonferroni over the m pairs of the
//! condition: conservative against Holm, whose level for one pair lies between α/m and α.

use super::interval::t_quantile;

/// The largest replicate count reported; beyond it the difference is, for a designer, no difference.
pub const MAX_REPLICATES: usize = 1000;

/// The power that "resolve" means.
pub const POWER: f64 = 0.80;

/// Smallest n per lug that resolves `difference` with spread `sd` at two-sided level
/// `alpha_prime` and power `power`; None when the difference is zero or not finite, or n > 1000.
pub fn replicates_to_resolve(
    difference: f64,
    sd: f64,
    alpha_prime: f64,
    power: f64,
) -> Option<usize> {
    if !(difference.is_finite() && difference != 0.0 && sd.is_finite() && sd >= 0.0) {
        return None;
    }
    if !(alpha_prime > 0.0 && alpha_prime < 1.0 && power > 0.0 && power < 1.0) {
        return None;
    }
    let enough = |n: usize| {
        let df = (n - 1) as f64;
        let k = (t_quantile(1.0 - alpha_prime / 2.0, df) + t_quantile(power, df)) * sd
            / difference.abs();
        n as f64 >= k * k
    };
    if !enough(MAX_REPLICATES) {
        return None;
    }
    let (mut lo, mut hi) = (2, MAX_REPLICATES); // enough(hi) holds
    if enough(lo) {
        return Some(lo);
    }
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if enough(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The classic answer: a paired t test (two-sided 5 %, 80 % power) needs n = 10 pairs for an
    /// effect of one sd (d = 1, s_d = 1): n = 9 gives (2.306 + 0.889)² = 10.2 > 9, n = 10 gives
    /// (2.262 + 0.883)² = 9.89 ≤ 10.
    #[test]
    fn one_sd_difference_needs_ten_paired_replicates_at_5_percent_and_80_percent_power() {
        let n = replicates_to_resolve(1.0, 1.0, 0.05, POWER).unwrap();
        assert!((9..=11).contains(&n), "n = {n}");
        assert_eq!(n, 10);
        assert_eq!(replicates_to_resolve(-1.0, 1.0, 0.05, POWER), Some(10));
    }

    #[test]
    fn half_the_difference_needs_about_four_times_the_replicates() {
        // Normal theory: (1.96 + 0.84)²·4 = 31.4; the t form adds about two.
        let n = replicates_to_resolve(0.5, 1.0, 0.05, POWER).unwrap();
        assert!((33..=35).contains(&n), "n = {n}");
    }

    #[test]
    fn a_stricter_level_needs_more_replicates() {
        let one = replicates_to_resolve(1.0, 1.0, 0.05, POWER).unwrap();
        let six = replicates_to_resolve(1.0, 1.0, 0.05 / 6.0, POWER).unwrap();
        assert!(six > one + 3, "{six} vs {one}");
    }

    #[test]
    fn no_answer_for_zero_tiny_or_unknown_differences() {
        assert_eq!(replicates_to_resolve(0.0, 1.0, 0.05, POWER), None);
        assert_eq!(replicates_to_resolve(0.01, 1.0, 0.05, POWER), None); // ~78,500
        assert_eq!(replicates_to_resolve(f64::NAN, 1.0, 0.05, POWER), None);
        assert_eq!(replicates_to_resolve(1.0, f64::NAN, 0.05, POWER), None);
        assert_eq!(replicates_to_resolve(1.0, 0.0, 0.05, POWER), Some(2));
    }
}

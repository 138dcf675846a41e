//! A lug's replicates of one figure: mean, sample standard deviation and the 95 % t interval.
//!
//! For n values x_i (one per soil bed):
//!
//! ```text
//! x̄ = Σ x_i / n,   s² = Σ (x_i − x̄)² / (n − 1),   h = t_{0.975, n−1} · s / √n
//! ```
//!
//! h is the half-width of the 95 % Student interval x̄ ± h of the mean over beds: the beds are
//! independent draws of the soil's random packing, and a figure averaged over a steady window is
//! close to normal over beds. There is no s and no interval for n < 2.

use statrs::distribution::{ContinuousCDF, StudentsT};

/// The level of every interval of the comparison.
pub const LEVEL: f64 = 0.95;

/// Summary of n values of one figure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Number of values.
    pub n: usize,
    /// Their mean (NaN when n = 0).
    pub mean: f64,
    /// Their sample standard deviation, divisor n − 1 (None when n < 2).
    pub sd: Option<f64>,
}

impl Sample {
    /// Summarises `values` (two passes). A constant sample has its value as the mean and s = 0
    /// exactly, so "no spread" is decided on equality, not on rounding (0.1 + 0.1 + 0.1 ≠ 0.3).
    pub fn of(values: &[f64]) -> Sample {
        let n = values.len();
        if n == 0 {
            return Sample {
                n,
                mean: f64::NAN,
                sd: None,
            };
        }
        if values.iter().all(|&x| x == values[0]) {
            return Sample {
                n,
                mean: values[0],
                sd: (n >= 2).then_some(0.0),
            };
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let sd = (n >= 2).then(|| {
            let ss: f64 = values.iter().map(|x| (x - mean) * (x - mean)).sum();
            (ss / (n - 1) as f64).sqrt()
        });
        Sample { n, mean, sd }
    }

    /// s², when there is an s.
    pub fn variance(&self) -> Option<f64> {
        self.sd.map(|s| s * s)
    }

    /// Half-width h = t_{0.975, n−1}·s/√n of the 95 % interval of the mean (None when n < 2).
    pub fn ci95(&self) -> Option<f64> {
        let s = self.sd?;
        Some(t_quantile(0.5 + LEVEL / 2.0, (self.n - 1) as f64) * s / (self.n as f64).sqrt())
    }
}

/// The p-quantile of Student's t with `df` degrees of freedom (NaN when df is not > 0 or p is
/// outside (0, 1): the callers pass df ≥ 1 and fixed levels).
pub fn t_quantile(p: f64, df: f64) -> f64 {
    match StudentsT::new(0.0, 1.0, df) {
        Ok(t) if p > 0.0 && p < 1.0 => t.inverse_cdf(p),
        _ => f64::NAN,
    }
}

/// Two-sided p value P(|T| ≥ |t|) of Student's t with `df` degrees of freedom.
pub fn two_sided_p(t: f64, df: f64) -> f64 {
    match StudentsT::new(0.0, 1.0, df) {
        Ok(dist) => (2.0 * dist.sf(t.abs())).min(1.0),
        Err(_) => f64::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    #[test]
    fn t_quantile_0975_with_4_df_is_2_776() {
        assert!((t_quantile(0.975, 4.0) - 2.776_445).abs() < 1e-3);
        // Large df tends to the normal quantile 1.960.
        assert!((t_quantile(0.975, 1e6) - 1.959_96).abs() < 1e-3);
        // One-sided 80 % point with 9 df (tables: 0.883).
        assert!((t_quantile(0.80, 9.0) - 0.883).abs() < 1e-3);
    }

    #[test]
    fn two_sided_p_of_the_0975_quantile_is_005() {
        let t = t_quantile(0.975, 7.0);
        assert!((two_sided_p(t, 7.0) - 0.05).abs() < 1e-9);
        assert!((two_sided_p(-t, 7.0) - 0.05).abs() < 1e-9);
        assert_eq!(two_sided_p(0.0, 7.0), 1.0);
    }

    #[test]
    fn sample_mean_sd_and_interval_of_a_hand_computed_sample() {
        // 1..5: mean 3, s² = 10/4 = 2.5, h = 2.776445·sqrt(2.5/5).
        let s = Sample::of(&[1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(s.n, 5);
        assert!((s.mean - 3.0).abs() < 1e-15);
        assert!((s.sd.unwrap() - 2.5_f64.sqrt()).abs() < 1e-15);
        assert!((s.ci95().unwrap() - 2.776_445 * 0.5_f64.sqrt()).abs() < 1e-5);
    }

    #[test]
    fn no_interval_below_two_values() {
        assert_eq!(Sample::of(&[4.0]).ci95(), None);
        assert_eq!(Sample::of(&[4.0]).mean, 4.0);
        assert!(Sample::of(&[]).mean.is_nan());
        assert_eq!(Sample::of(&[]).sd, None);
    }

    #[test]
    fn constant_sample_has_zero_sd_exactly() {
        assert_eq!(Sample::of(&[0.1, 0.1, 0.1]).sd, Some(0.0));
    }

    /// The 95 % t interval covers the true mean in 95 % of samples: 4,000 normal samples of n = 5
    /// (μ = 10, σ = 2); the binomial sd of the coverage is 0.34 %, so ±1.5 % is over 4 sd.
    #[test]
    fn t_interval_covers_a_known_mean_in_95_percent_of_samples_of_five() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let normal = Normal::new(10.0, 2.0).unwrap();
        let trials = 4000;
        let covered = (0..trials)
            .filter(|_| {
                let xs: Vec<f64> = (0..5).map(|_| normal.sample(&mut rng)).collect();
                let s = Sample::of(&xs);
                (s.mean - 10.0).abs() <= s.ci95().unwrap()
            })
            .count();
        let coverage = covered as f64 / trials as f64;
        eprintln!("95 % t interval, n = 5: coverage {coverage:.4} over {trials} samples");
        assert!((coverage - 0.95).abs() <= 0.015, "coverage {coverage}");
    }
}

//! The difference a − b of one figure between two lugs: a paired t test over their common beds, or
//! Welch's t test when they share fewer than two.
//!
//! **Paired** (the two lugs share n ≥ 2 bed seeds; replicate k of every lug runs on bed k, so the
//! bed's own packing cancels in the difference): d_i = a_i − b_i over the common beds,
//!
//! ```text
//! d̄ = Σ d_i / n,   s_d² = Σ (d_i − d̄)² / (n − 1),   t = d̄ / (s_d/√n),   df = n − 1,
//! h = t_{0.975, df} · s_d / √n
//! ```
//!
//! **Welch** (fewer than two common beds, both lugs n ≥ 2):
//!
//! ```text
//! d = ā − b̄,   se² = s_a²/n_a + s_b²/n_b,   t = d / se,
//! df = se⁴ / ((s_a²/n_a)²/(n_a − 1) + (s_b²/n_b)²/(n_b − 1))   (Welch–Satterthwaite),
//! h = t_{0.975, df} · se
//! ```
//!
//! p = P(|T_df| ≥ |t|), two-sided. A zero spread (s_d = 0, or se = 0) with a nonzero difference is
//! certain (p = 0); a zero spread with a zero difference is no difference (p = 1). With fewer data
//! there is no test: p is None and the difference is ā − b̄ as far as it goes.

use std::collections::BTreeMap;

use super::interval::{t_quantile, two_sided_p, Sample, LEVEL};

/// One figure of one lug: its value on each bed seed (one per seed, sorted by seed).
pub type ByBed = [(u64, f64)];

/// The outcome of comparing two lugs on one figure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairTest {
    /// a − b: d̄ over the common beds when paired, else ā − b̄.
    pub mean: f64,
    /// Half-width of its 95 % interval (per comparison, not adjusted for multiplicity).
    pub ci95: Option<f64>,
    /// Two-sided p value (None when there is no test).
    pub p_value: Option<f64>,
    /// Beds the two lugs share.
    pub common_beds: usize,
    /// Whether the paired test was used.
    pub paired: bool,
    /// s_d of the paired differences (paired only).
    pub sd_paired: Option<f64>,
    /// sqrt(s_a² + s_b²): over the common beds when paired, else over each lug's beds.
    pub sd_unpaired: Option<f64>,
    /// The s that a planned study of this pair would face: s_d when paired, else sqrt(s_a² + s_b²).
    pub sd_planning: Option<f64>,
}

/// Compares `a` and `b` (each one value per bed seed, sorted by seed).
pub fn test_pair(a: &ByBed, b: &ByBed) -> PairTest {
    let b_by_seed: BTreeMap<u64, f64> = b.iter().copied().collect();
    let common: Vec<(f64, f64)> = a
        .iter()
        .filter_map(|&(seed, x)| b_by_seed.get(&seed).map(|&y| (x, y)))
        .collect();
    if common.len() >= 2 {
        return paired(&common);
    }
    let sa = Sample::of(&a.iter().map(|p| p.1).collect::<Vec<_>>());
    let sb = Sample::of(&b.iter().map(|p| p.1).collect::<Vec<_>>());
    let mut test = welch(&sa, &sb).unwrap_or(PairTest {
        mean: sa.mean - sb.mean,
        ci95: None,
        p_value: None,
        common_beds: 0,
        paired: false,
        sd_paired: None,
        sd_unpaired: None,
        sd_planning: None,
    });
    test.common_beds = common.len();
    test
}

/// The paired t test over `common` (a_i, b_i), n ≥ 2.
fn paired(common: &[(f64, f64)]) -> PairTest {
    let d: Vec<f64> = common.iter().map(|(x, y)| x - y).collect();
    let sd = Sample::of(&d);
    let s_d = sd.sd.unwrap_or(0.0);
    let n = d.len() as f64;
    let df = n - 1.0;
    let (p, ci95) = if s_d == 0.0 {
        (if sd.mean == 0.0 { 1.0 } else { 0.0 }, 0.0)
    } else {
        let se = s_d / n.sqrt();
        (
            two_sided_p(sd.mean / se, df),
            t_quantile(0.5 + LEVEL / 2.0, df) * se,
        )
    };
    let va = Sample::of(&common.iter().map(|c| c.0).collect::<Vec<_>>()).variance();
    let vb = Sample::of(&common.iter().map(|c| c.1).collect::<Vec<_>>()).variance();
    PairTest {
        mean: sd.mean,
        ci95: Some(ci95),
        p_value: Some(p),
        common_beds: d.len(),
        paired: true,
        sd_paired: Some(s_d),
        sd_unpaired: va.zip(vb).map(|(va, vb)| (va + vb).sqrt()),
        sd_planning: Some(s_d),
    }
}

/// Welch's t test of two independent samples, both n ≥ 2 (else None).
fn welch(a: &Sample, b: &Sample) -> Option<PairTest> {
    let (va, vb) = (a.variance()?, b.variance()?);
    let (ua, ub) = (va / a.n as f64, vb / b.n as f64);
    let se = (ua + ub).sqrt();
    let mean = a.mean - b.mean;
    let (p, ci95) = if se == 0.0 {
        (if mean == 0.0 { 1.0 } else { 0.0 }, 0.0)
    } else {
        let df = welch_df(ua, a.n, ub, b.n);
        (
            two_sided_p(mean / se, df),
            t_quantile(0.5 + LEVEL / 2.0, df) * se,
        )
    };
    Some(PairTest {
        mean,
        ci95: Some(ci95),
        p_value: Some(p),
        common_beds: 0,
        paired: false,
        sd_paired: None,
        sd_unpaired: Some((va + vb).sqrt()),
        sd_planning: Some((va + vb).sqrt()),
    })
}

/// Welch–Satterthwaite degrees of freedom from u = s²/n of each sample (not both zero).
pub fn welch_df(ua: f64, na: usize, ub: f64, nb: usize) -> f64 {
    (ua + ub).powi(2) / (ua * ua / (na - 1) as f64 + ub * ub / (nb - 1) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn beds(values: &[f64]) -> Vec<(u64, f64)> {
        values
            .iter()
            .enumerate()
            .map(|(i, &v)| (i as u64, v))
            .collect()
    }

    fn shifted(values: &[f64], first_seed: u64) -> Vec<(u64, f64)> {
        values
            .iter()
            .enumerate()
            .map(|(i, &v)| (first_seed + i as u64, v))
            .collect()
    }

    /// Welch's df by the Welch–Satterthwaite formula, on a sample worked by hand:
    /// a = 1..5 (s² = 2.5, n = 5), b = 2, 4, …, 14 (s² = 56/3, n = 7):
    /// u_a = 0.5, u_b = 8/3, df = (19/6)² / (0.25/4 + (64/9)/6) = 8.0371, t = −5/sqrt(19/6) = −2.8098.
    #[test]
    fn welch_satterthwaite_df_of_a_hand_worked_example() {
        let a = beds(&[1.0, 2.0, 3.0, 4.0, 5.0]);
        let b = shifted(&[2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0], 100);
        let test = test_pair(&a, &b);
        assert!(!test.paired);
        assert_eq!(test.common_beds, 0);
        let df = (19.0_f64 / 6.0).powi(2) / (0.25 / 4.0 + (64.0 / 9.0) / 6.0);
        assert!((df - 8.0371).abs() < 1e-4);
        assert!((welch_df(0.5, 5, 8.0 / 3.0, 7) - df).abs() < 1e-12);
        assert!((test.mean + 5.0).abs() < 1e-12);
        let t = -5.0 / (19.0_f64 / 6.0).sqrt();
        assert!((test.p_value.unwrap() - two_sided_p(t, df)).abs() < 1e-12);
        // p of t = −2.81 with 8.04 df lies between the table's 0.025 (t = 2.75, df 8) and 0.02.
        assert!((0.02..0.025).contains(&test.p_value.unwrap()));
        let h = t_quantile(0.975, df) * (19.0_f64 / 6.0).sqrt();
        assert!((test.ci95.unwrap() - h).abs() < 1e-12);
    }

    /// A common bed effect cancels in the paired difference: a = bed + 1, b = bed, the bed effect
    /// large, so the paired test sees d = 1 exactly and no spread.
    #[test]
    fn paired_test_cancels_a_common_bed_effect() {
        let bed = [3.0, -7.0, 12.0, 0.5, -4.0];
        let a = beds(&bed.map(|x| x + 1.0));
        let b = beds(&bed);
        let test = test_pair(&a, &b);
        assert!(test.paired);
        assert_eq!(test.common_beds, 5);
        assert!((test.mean - 1.0).abs() < 1e-12);
        assert!(test.sd_paired.unwrap() < 1e-12);
        assert!(test.sd_unpaired.unwrap() > 10.0);
        assert!(test.p_value.unwrap() < 1e-9);
    }

    #[test]
    fn paired_t_test_of_a_hand_worked_example() {
        // d = 1, 2, 3, 4: d̄ = 2.5, s_d² = 5/3, t = 2.5/sqrt(5/12) = 3.873, df = 3.
        let a = beds(&[11.0, 12.0, 13.0, 14.0]);
        let b = beds(&[10.0, 10.0, 10.0, 10.0]);
        let test = test_pair(&a, &b);
        assert!(test.paired);
        assert!((test.mean - 2.5).abs() < 1e-12);
        assert!((test.sd_paired.unwrap() - (5.0_f64 / 3.0).sqrt()).abs() < 1e-12);
        let t = 2.5 / (5.0_f64 / 12.0).sqrt();
        assert!((test.p_value.unwrap() - two_sided_p(t, 3.0)).abs() < 1e-12);
        // Tables: t = 3.182 at p = 0.05 and 4.541 at p = 0.02 with 3 df.
        assert!((0.02..0.05).contains(&test.p_value.unwrap()));
        let h = 3.182_446 * (5.0_f64 / 12.0).sqrt();
        assert!((test.ci95.unwrap() - h).abs() < 1e-5);
    }

    #[test]
    fn identical_lugs_have_no_difference_and_p_one() {
        let a = beds(&[9.1, 9.7, 8.8]);
        let test = test_pair(&a, &a.clone());
        assert_eq!(test.mean, 0.0);
        assert_eq!(test.p_value, Some(1.0));
        assert_eq!(test.ci95, Some(0.0));
    }

    #[test]
    fn a_constant_nonzero_paired_difference_is_certain() {
        let test = test_pair(&beds(&[2.0, 3.0, 4.0]), &beds(&[1.5, 2.5, 3.5]));
        assert_eq!(test.p_value, Some(0.0));
    }

    #[test]
    fn one_common_bed_falls_back_to_welch_and_a_single_replicate_to_no_test() {
        let a = beds(&[1.0, 2.0, 3.0]);
        let b = shifted(&[2.0, 3.0, 5.0], 2); // shares seed 2 only
        let welch = test_pair(&a, &b);
        assert!(!welch.paired);
        assert_eq!(welch.common_beds, 1);
        assert!(welch.p_value.is_some());
        let single = test_pair(&a, &beds(&[0.0]));
        assert_eq!(single.p_value, None);
        assert_eq!(single.ci95, None);
        assert_eq!(single.mean, 2.0);
        assert_eq!(single.sd_planning, None);
    }
}

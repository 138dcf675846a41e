//! Does sleeping soil change the answer? The sleeping comparison against the awake one on the
//! same beds (`lugdem bench --scenario comparison --sleep both`), figure by figure and lug by lug.
//!
//! For a lug and a figure with awake values a_k and sleeping values s_k on beds k = 1…n, the
//! paired differences d_k = s_k − a_k give
//!
//! d̄ ± t(0.975, n−1)·s_d/√n   (the difference's 95 % interval),
//!
//! and the awake bed-to-bed scatter gives the awake mean's half-width h = t(0.975, n−1)·s_a/√n.
//! A figure is *within the scatter* when |d̄| ≤ h (sleeping moves it less than the beds' own
//! spread makes its mean uncertain), and its interval *holds zero* when the 95 % interval of d̄
//! contains 0 (no difference the beds can show). The lug force distribution is checked bin by bin
//! (radial and tangential force of each angle band) by the first rule. The groups (letters by
//! F/T) must be the same.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::artefacts::sweep::Row;
use crate::cli::sweep_cmd::comparison_of;
use crate::compare::interval::Sample;
use crate::figures::{Figure, FIGURES};
use crate::wheel::run::RunOutput;

/// One figure of one lug, sleeping against awake.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Paired {
    /// Beds paired.
    pub beds: usize,
    /// Mean of the awake values.
    pub awake_mean: f64,
    /// Mean of the sleeping values.
    pub asleep_mean: f64,
    /// d̄ (sleeping − awake).
    pub mean_difference: f64,
    /// The 95 % interval of d̄.
    pub difference_ci95: [f64; 2],
    /// h: the awake mean's 95 % half-width.
    pub awake_half_width: f64,
    /// |d̄| ≤ h.
    pub within_scatter: bool,
    /// The interval of d̄ holds 0.
    pub ci_holds_zero: bool,
}

/// The paired check of `asleep` against `awake` (same beds, same order); `None` with fewer than
/// two finite pairs.
pub fn paired(awake: &[f64], asleep: &[f64]) -> Option<Paired> {
    let pairs: Vec<(f64, f64)> = awake
        .iter()
        .zip(asleep)
        .filter(|(a, s)| a.is_finite() && s.is_finite())
        .map(|(&a, &s)| (a, s))
        .collect();
    let n = pairs.len();
    if n < 2 {
        return None;
    }
    let a = Sample::of(&pairs.iter().map(|p| p.0).collect::<Vec<_>>());
    let d = Sample::of(&pairs.iter().map(|p| p.1 - p.0).collect::<Vec<_>>());
    let (a_mean, d_mean) = (a.mean, d.mean);
    let (a_half, d_half) = (a.ci95()?, d.ci95()?);
    let ci = [d_mean - d_half, d_mean + d_half];
    Some(Paired {
        beds: n,
        awake_mean: a_mean,
        asleep_mean: a_mean + d_mean,
        mean_difference: d_mean,
        difference_ci95: ci,
        awake_half_width: a_half,
        within_scatter: d_mean.abs() <= a_half,
        ci_holds_zero: ci[0] <= 0.0 && 0.0 <= ci[1],
    })
}

/// A figure's check for one lug.
#[derive(Debug, Clone, Serialize)]
pub struct FigureCheck {
    /// The lug.
    pub lug: String,
    /// The figure's key.
    pub figure: &'static str,
    /// The check.
    #[serde(flatten)]
    pub paired: Paired,
}

/// What `--sleep both` found on one preset.
#[derive(Debug, Serialize)]
pub struct Checks {
    /// Always "comparison-sleep-check".
    pub scenario: &'static str,
    /// The preset.
    pub preset: String,
    /// Groups by F/T, awake and sleeping, and whether they are the same.
    pub groups_awake: Vec<(String, String)>,
    /// See `groups_awake`.
    pub groups_asleep: Vec<(String, String)>,
    /// See `groups_awake`.
    pub groups_equal: bool,
    /// Lug × figure checks, those within the scatter, those whose interval holds zero.
    pub figures: usize,
    /// See `figures`.
    pub figures_within_scatter: usize,
    /// See `figures`.
    pub figures_ci_holds_zero: usize,
    /// Lug × angle band × (radial, tangential) checks of the lug force distribution, and those
    /// within the scatter.
    pub lug_force_bins: usize,
    /// See `lug_force_bins`.
    pub lug_force_bins_within_scatter: usize,
    /// Every figure's check.
    pub checks: Vec<FigureCheck>,
}

/// The checks of the sleeping outputs against the awake ones (module docs), paired by lug and
/// bed seed.
pub fn check(preset: &str, awake: &[RunOutput], asleep: &[RunOutput]) -> Checks {
    let key = |o: &RunOutput| (o.shape.lug.name().to_string(), o.result.inputs.run.seed);
    let sleeping: BTreeMap<_, &RunOutput> = asleep.iter().map(|o| (key(o), o)).collect();
    // lug → the (awake, sleeping) outputs of its beds, in seed order
    let mut by_lug: BTreeMap<String, Vec<(&RunOutput, &RunOutput)>> = BTreeMap::new();
    let mut sorted: Vec<&RunOutput> = awake.iter().collect();
    sorted.sort_by_key(|o| key(o));
    for a in sorted {
        if let Some(s) = sleeping.get(&key(a)) {
            by_lug.entry(key(a).0).or_default().push((a, s));
        }
    }
    let mut checks = Vec::new();
    let (mut bins, mut bins_within) = (0, 0);
    for (lug, pairs) in &by_lug {
        let rows: Vec<(Row, Row)> = pairs
            .iter()
            .map(|(a, s)| (Row::of(a), Row::of(s)))
            .collect();
        for e in &FIGURES {
            let f: Figure = e.figure;
            let a: Vec<f64> = rows.iter().map(|r| r.0.value(f)).collect();
            let s: Vec<f64> = rows.iter().map(|r| r.1.value(f)).collect();
            if let Some(p) = paired(&a, &s) {
                checks.push(FigureCheck {
                    lug: lug.clone(),
                    figure: f.key(),
                    paired: p,
                });
            }
        }
        let n_bins = pairs
            .iter()
            .map(|(a, s)| a.result.lug_forces.len().min(s.result.lug_forces.len()))
            .min()
            .unwrap_or(0);
        for b in 0..n_bins {
            for read in [
                |x: &crate::wheel::measure::LugForceBin| x.radial_n,
                |x: &crate::wheel::measure::LugForceBin| x.tangential_n,
            ] {
                let a: Vec<f64> = pairs
                    .iter()
                    .map(|p| read(&p.0.result.lug_forces[b]))
                    .collect();
                let s: Vec<f64> = pairs
                    .iter()
                    .map(|p| read(&p.1.result.lug_forces[b]))
                    .collect();
                if let Some(p) = paired(&a, &s) {
                    bins += 1;
                    bins_within += usize::from(p.within_scatter);
                }
            }
        }
    }
    let groups = |outs: &[RunOutput]| -> Vec<(String, String)> {
        let rows: Vec<Row> = outs.iter().map(Row::of).collect();
        comparison_of(&rows, Figure::TractiveEfficiency)
            .rows
            .iter()
            .map(|r| (r.lug.clone(), r.group.clone()))
            .collect()
    };
    let (groups_awake, groups_asleep) = (groups(awake), groups(asleep));
    Checks {
        scenario: "comparison-sleep-check",
        preset: preset.to_string(),
        groups_equal: groups_awake == groups_asleep,
        groups_awake,
        groups_asleep,
        figures: checks.len(),
        figures_within_scatter: checks.iter().filter(|c| c.paired.within_scatter).count(),
        figures_ci_holds_zero: checks.iter().filter(|c| c.paired.ci_holds_zero).count(),
        lug_force_bins: bins,
        lug_force_bins_within_scatter: bins_within,
        checks,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_shift_smaller_than_the_beds_scatter_is_within_it_but_a_constant_shift_is_a_difference() {
        let awake = [1.0, 2.0, 3.0, 4.0, 5.0];
        let shifted: Vec<f64> = awake.iter().map(|a| a + 0.1).collect();
        let p = paired(&awake, &shifted).unwrap();
        // s_a = 1.5811, t(0.975, 4) = 2.7764: h = 2.7764 · 1.5811 / √5 = 1.9632
        assert!(
            (p.awake_half_width - 1.9632).abs() < 1e-3,
            "{}",
            p.awake_half_width
        );
        assert!((p.mean_difference - 0.1).abs() < 1e-12);
        assert!(p.within_scatter);
        assert!(
            !p.ci_holds_zero,
            "the same shift on every bed is a difference"
        );
        // a shift of 3 is outside the scatter
        let far: Vec<f64> = awake.iter().map(|a| a + 3.0).collect();
        assert!(!paired(&awake, &far).unwrap().within_scatter);
        // noise around zero: within, and the interval holds zero
        let noisy = [1.1, 1.9, 3.05, 3.9, 5.0];
        let p = paired(&awake, &noisy).unwrap();
        assert!(p.within_scatter && p.ci_holds_zero, "{p:?}");
    }

    #[test]
    fn non_finite_pairs_are_left_out_and_one_pair_is_no_check() {
        let p = paired(&[1.0, f64::NAN, 3.0], &[1.0, 2.0, 3.5]).unwrap();
        assert_eq!(p.beds, 2);
        assert!(paired(&[1.0, f64::NAN], &[1.0, 2.0]).is_none());
    }
}

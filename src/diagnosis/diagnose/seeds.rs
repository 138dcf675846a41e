//! More bed seeds where the simulation's own scatter dominates a residual's variance.
//!
//! A residual's variance is σ_m² + b·σ_s² (the measured value's own: the instrument's, and the
//! bed-to-bed scatter its b = 1/k tests carry when the data's uncertainties leave it out) plus
//! σ_s²/n (the simulated mean over n seeds). Where the simulated mean's part is the larger, the
//! gate's power goes to the simulation's noise rather than the data's, so after the baseline's first
//! runs each point p gets
//!
//! ```text
//! n_p = clamp( max_o ceil( σ_s,o² / (σ_m,o² + b·σ_s,o²) ),  seeds,  max(seeds, max_seeds) )
//! ```
//!
//! seeds (o over the point's observations, σ_s from the baseline's runs), so that σ_s²/n_p is no
//! larger than the measured value's variance wherever the cap allows. With b = 1/k the ratio is
//! below k, so a point never needs more seeds than the tests its values average. The baseline is
//! run on the added seeds at once, and every candidate runs on all of them (common random
//! numbers, [`super::runner`]).

use super::super::gap::Scatter;
use super::super::report_schema::Settings;
use super::super::DiagnosisError;
use super::baseline::Baseline;
use super::plan::Plan;
use super::runner::{Model, Runner};

/// The seeds each point needs, by the rule of the module docs.
pub fn seed_counts(plan: &Plan, scatter: &Scatter, settings: &Settings) -> Vec<usize> {
    let mut counts = vec![settings.seeds; plan.withheld.len()];
    for o in &plan.obs {
        let ss = scatter.of(o.observable).powi(2);
        let b = if plan.bed_in_data {
            0.0
        } else {
            1.0 / o.repeats.max(1) as f64
        };
        let own = o.sigma.powi(2) + b * ss;
        let need = if own > 0.0 {
            (ss / own).ceil()
        } else if ss > 0.0 {
            f64::INFINITY
        } else {
            0.0
        };
        let need = need.min(settings.seed_cap() as f64) as usize;
        counts[o.point] = counts[o.point].max(need);
    }
    counts
}

/// Sets the seeds of each point from the baseline's scatter, runs the baseline on the added ones
/// and re-pools its scatter; returns the seeds of each point.
pub fn add_seeds(
    runner: &mut Runner,
    plan: &Plan,
    baseline: &mut Baseline,
    settings: &Settings,
) -> Result<Vec<usize>, DiagnosisError> {
    let from = runner.counts.clone();
    let counts = seed_counts(plan, &baseline.prelim, settings);
    let grown: Vec<usize> = plan
        .all
        .iter()
        .copied()
        .filter(|&p| counts[p] > from[p])
        .collect();
    runner.counts = counts.clone();
    runner.total.store(
        plan.planned(settings, &counts),
        std::sync::atomic::Ordering::Relaxed,
    );
    if grown.is_empty() {
        return Ok(counts);
    }
    let extra = runner
        .run_seeds(&[Model::BASELINE], &grown, &|p| from[p]..counts[p])?
        .pop()
        .expect("one model")
        .map_err(|e| DiagnosisError::Baseline(e.to_string()))?;
    for (mine, more) in baseline.sims.iter_mut().zip(extra) {
        mine.extend(more);
    }
    baseline.prelim = Scatter::pooled(&plan.obs, &baseline.sims);
    Ok(counts)
}

//! The diagnosis itself: gap, cause, shrink.
//!
//! 1. **Gap.** The baseline is simulated at every point with `seeds` bed seeds; the seed-to-seed
//!    scatter is pooled ([`Scatter`](super::gap::Scatter)), first over the baseline's runs (to weight the fits), and for
//!    the reported figures over every run of the diagnosis (each parameter set runs on all seeds,
//!    so the estimate gains degrees of freedom at no cost); residuals, gap and breakdown follow
//!    ([`super::gap`]).
//! 2. **Cause.** Each candidate effect's parameters are fitted to the calibration points by
//!    [`compass_search`](super::optimise::compass_search), minimising χ²_cal; every batch of parameter sets × points × seeds runs in
//!    parallel. Its score is BIC-style, S = χ²_cal + k·ln N_cal (k parameters, N_cal residuals);
//!    the baseline's is χ²_cal,0 (k = 0). Candidates are ranked by S.
//! 3. **Shrink.** The best candidate is simulated at the withheld points with its fitted
//!    parameters; shrink = 1 − gap_withheld,after / gap_withheld,before.
//!
//! The verdict names an effect only when all of these hold:
//! * the baseline misses the data by more than the noise: gap > [`noise_gap`](super::gap::noise_gap)\(N);
//! * the best candidate beats the baseline's score by at least `min_score_gain` (default 6);
//! * on the withheld points its gap shrinks by at least `min_withheld_shrink` (default 10%);
//!   otherwise it is reported as `overfitting` and no effect is named.
//!
//! The withheld points play no part in fitting or ranking; they only confirm or refute the winner.
//!
//! One file per part, in the order [`diagnose`] calls them:
//! * [`plan`]: the scenario of each point, the bed seeds, the split and the planned total;
//! * [`runner`]: models × points × seeds simulated in parallel;
//! * [`baseline`]: step 1, the baseline's runs, the pooled scatter and the gap figures;
//! * [`fit`]: step 2, each candidate fitted on the calibration points, then run at the withheld;
//! * [`rank`]: the scores S and the ranking;
//! * [`verdict`]: step 3, the shrink and the verdict;
//! * [`pattern`]: whether the winner removes the χ² where the breakdown put it;
//! * [`points`]: the point-by-point table.

use std::time::Instant;

use super::data::MeasuredData;
use super::gap::breakdown;
use super::observe::Simulator;
use super::report_schema::{DiagnosisReport, Settings, REPORT_SCHEMA};
use super::DiagnosisError;

pub mod baseline;
pub mod fit;
pub mod pattern;
pub mod plan;
pub mod points;
pub mod rank;
pub mod runner;
#[cfg(test)]
mod tests;
pub mod verdict;

pub use runner::{Model, PointSims, Runner};

use baseline::{measure_gap, pooled_scatter, simulate_baseline};
use fit::fit_candidates;
use pattern::pattern;
use plan::{point_scenarios, Plan};
use points::point_reports;
use rank::rank;
use verdict::verdict;

/// Runs the diagnosis of `data` with `settings` on `sim`. `progress(f)` receives the fraction of
/// the planned simulations done; `cancelled()` turning true stops it with
/// [`DiagnosisError::Cancelled`].
pub fn diagnose(
    data: &MeasuredData,
    settings: &Settings,
    sim: &dyn Simulator,
    progress: &(dyn Fn(f64) + Sync),
    cancelled: &(dyn Fn() -> bool + Sync),
) -> Result<DiagnosisReport, DiagnosisError> {
    let started = Instant::now();
    settings.validate()?;
    data.validate()?;
    let scenarios = point_scenarios(data)?;
    let plan = Plan::new(data)?;
    let runner = plan.runner(settings, scenarios, sim, progress, cancelled);

    // 1. the baseline (its runs give a first estimate of the seed-to-seed scatter, which weights
    // the fits; the final figures use the scatter pooled over every run of the diagnosis)
    let baseline = simulate_baseline(&runner, &plan)?;
    // 2. the candidates, fitted on the calibration points and then run at the withheld ones
    let fits = fit_candidates(&runner, &plan, settings, &baseline.prelim)?;
    let scatter = pooled_scatter(&plan, &baseline, &fits);
    let gap = measure_gap(&plan, &baseline.sims, &scatter);
    let mut ranked = rank(fits, &plan, &scatter, &gap);
    // 3. the verdict, confirmed or refuted on the withheld points
    let (mut verdict, winner) = verdict(&mut ranked, &gap, settings);
    let winner_res = winner.map(|s| plan.residuals(&plan.obs, &s, &scatter));
    if let Some(w) = &winner_res {
        verdict.pattern = Some(pattern(&gap.res_all, w, &plan.ranges));
    }

    Ok(DiagnosisReport {
        schema: REPORT_SCHEMA.into(),
        description: data.description.clone(),
        baseline_gap: gap.all,
        baseline_gap_calibration: gap.calibration,
        baseline_gap_withheld: gap.withheld,
        noise_gap: gap.noise,
        residual_count: gap.res_all.len(),
        breakdown: breakdown(&gap.res_all, &plan.ranges),
        points: point_reports(data, &plan, &gap.res_all, winner_res.as_deref()),
        scatter,
        candidates: ranked.into_iter().map(|f| f.result).collect(),
        verdict,
        settings: settings.clone(),
        simulations: runner.simulations(),
        wall_s: started.elapsed().as_secs_f64(),
    })
}

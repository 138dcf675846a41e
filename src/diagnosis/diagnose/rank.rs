//! Step 3a, the ranking: each fitted candidate scored on the calibration points with the final
//! scatter, best first.
//!
//! With k parameters, N_cal calibration residuals and χ²_cal at the fitted parameters,
//!
//! ```text
//! gap_cal = sqrt(χ²_cal / N_cal)
//! S       = χ²_cal + k · ln N_cal       (BIC-style; lower is better)
//! gain    = S₀ − S                      (S₀ = χ²_cal,0, the baseline's score)
//! ```
//!
//! A candidate without simulations at both the calibration and the withheld points is `failed`
//! and scores +∞, so it ranks last.

use std::collections::BTreeMap;

use nalgebra::DVector;

use super::super::effects::Effect;
use super::super::gap::{chi2, gap, Scatter};
use super::super::report_schema::{CandidateResult, TraceRow};
use super::baseline::Gap;
use super::fit::CandidateFit;
use super::plan::Plan;
use super::runner::PointSims;

/// A scored candidate, with the simulations of its best parameters at every point.
pub struct Ranked {
    /// What the report says of it.
    pub result: CandidateResult,
    /// Its best parameters' simulations at every point (calibration and withheld); None if failed.
    pub sims: Option<PointSims>,
}

/// Scores every fit and sorts them by score, lowest first.
pub fn rank(fits: Vec<CandidateFit>, plan: &Plan, scatter: &Scatter, base: &Gap) -> Vec<Ranked> {
    let mut ranked: Vec<Ranked> = fits
        .into_iter()
        .map(|f| score(f, plan, scatter, base))
        .collect();
    ranked.sort_by(|a, b| a.result.score.total_cmp(&b.result.score));
    ranked
}

/// Scores one fit.
fn score(fit: CandidateFit, plan: &Plan, scatter: &Scatter, base: &Gap) -> Ranked {
    let chi2_cal = |sims: &PointSims| chi2(&plan.residuals(&plan.cal_obs, sims, scatter));
    let n_cal = base.n_cal;
    let k = fit.effect.params().len() as f64;
    let mut result = CandidateResult {
        effect: fit.effect,
        form: (fit.effect == Effect::DepthProfile).then_some(fit.form),
        params: fit
            .best
            .as_ref()
            .map(|b| named(fit.effect, b))
            .unwrap_or_default(),
        gap_calibration: f64::NAN,
        gap_withheld: f64::NAN,
        score: f64::INFINITY,
        score_gain: f64::NEG_INFINITY,
        evaluations: fit.trace.len(),
        status: "failed".into(),
        note: fit.error.clone().unwrap_or_default(),
        trace: trace_rows(&fit, &chi2_cal, n_cal),
    };
    let best_sims = fit.best.as_ref().and_then(|b| fit.sims_of(b));
    let mut sims = None;
    if let (Some(cal_sims), Some(wh_sims)) = (best_sims, &fit.withheld) {
        let c = chi2_cal(cal_sims);
        result.gap_calibration = (c / n_cal).sqrt();
        result.gap_withheld = gap(&plan.residuals(&plan.wh_obs, wh_sims, scatter));
        result.score = c + k * n_cal.ln();
        result.score_gain = base.score - result.score;
        result.status = "fitted".into();
        sims = Some(merged(cal_sims, wh_sims));
    }
    Ranked { result, sims }
}

/// The fit's trace with each parameter set's calibration gap under the final scatter (a set
/// whose simulations failed keeps its objective, +∞, as the square root).
fn trace_rows(
    fit: &CandidateFit,
    chi2_cal: &dyn Fn(&PointSims) -> f64,
    n_cal: f64,
) -> Vec<TraceRow> {
    fit.trace
        .iter()
        .map(|(x, f)| TraceRow {
            params: named(fit.effect, x),
            gap_calibration: match fit.sims_of(x) {
                Some(sims) => (chi2_cal(sims) / n_cal).sqrt(),
                None => f.sqrt(),
            },
        })
        .collect()
}

/// Parameters by name.
fn named(effect: Effect, x: &DVector<f64>) -> BTreeMap<String, f64> {
    effect
        .params()
        .iter()
        .zip(x.iter())
        .map(|(d, &v)| (d.name.to_string(), v))
        .collect()
}

/// Merges the simulations of two disjoint point sets.
fn merged(a: &PointSims, b: &PointSims) -> PointSims {
    a.iter()
        .zip(b)
        .map(|(x, y)| if x.is_empty() { y.clone() } else { x.clone() })
        .collect()
}

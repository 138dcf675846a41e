//! The point-by-point table of the report: each observation with the baseline's simulated mean
//! and residual, and the winner's where an effect was named.

use super::super::data::MeasuredData;
use super::super::gap::Residual;
use super::super::report_schema::{ObservationRow, PointReport};
use super::plan::Plan;

/// One row per point; `base` and `winner` are residuals over every observation, in the same
/// order; `seeds[p]` the bed seeds point p ran on.
pub fn point_reports(
    data: &MeasuredData,
    plan: &Plan,
    base: &[Residual],
    winner: Option<&[Residual]>,
    seeds: &[usize],
) -> Vec<PointReport> {
    data.points
        .iter()
        .enumerate()
        .map(|(i, p)| PointReport {
            id: p.id.clone(),
            split: if plan.withheld[i] {
                "withheld"
            } else {
                "calibration"
            }
            .into(),
            range: plan.ranges[i].name().into(),
            lug: p.lug_name(&data.baseline),
            vertical_load_n: p.vertical_load_n,
            mode: p.mode.name().into(),
            pull_n: p.pull_n,
            slip: p.prescribed_slip(),
            seeds: seeds[i],
            observations: observation_rows(base, winner, i),
        })
        .collect()
}

/// The rows of point `i`.
fn observation_rows(
    base: &[Residual],
    winner: Option<&[Residual]>,
    i: usize,
) -> Vec<ObservationRow> {
    base.iter()
        .enumerate()
        .filter(|(_, r)| r.obs.point == i)
        .map(|(k, r)| {
            let w = winner.map(|w| w[k]);
            ObservationRow {
                observable: r.obs.observable.name().into(),
                at: r.obs.at,
                measured: r.obs.measured,
                sigma: r.obs.sigma,
                baseline: r.simulated,
                residual_baseline: r.r,
                winner: w.map(|w| w.simulated),
                residual_winner: w.map(|w| w.r),
            }
        })
        .collect()
}

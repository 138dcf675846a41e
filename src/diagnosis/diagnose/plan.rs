//! What a diagnosis will simulate and compare, fixed before the first simulation: the scenario of
//! each point, the bed seeds, the calibration/withheld split and the observations on each side.
//!
//! With S seeds, P points, C candidates, an evaluation budget E and P_cal, P_wh calibration and
//! withheld points, the planned number of simulations (the progress's denominator, an upper
//! bound: a fit may stop before its budget) is
//!
//! ```text
//! total = S · (P + C · (E · P_cal + P_wh))
//! ```

use std::sync::atomic::AtomicUsize;

use crate::wheel::spec::Scenario;

use super::super::data::MeasuredData;
use super::super::gap::{observations, residuals, Observation, Range, Residual, Scatter};
use super::super::observe::{SimObservables, Simulator};
use super::super::report_schema::Settings;
use super::super::DiagnosisError;
use super::runner::Runner;

/// The split of the points and the observations on each side of it.
pub struct Plan {
    /// For each point, whether it is withheld from the fits.
    pub withheld: Vec<bool>,
    /// For each point, its operating range (control above the median of its mode's points).
    pub ranges: Vec<Range>,
    /// Every point.
    pub all: Vec<usize>,
    /// The calibration points.
    pub cal: Vec<usize>,
    /// The withheld points.
    pub wh: Vec<usize>,
    /// Every observation.
    pub obs: Vec<Observation>,
    /// The observations at the calibration points.
    pub cal_obs: Vec<Observation>,
    /// The observations at the withheld points.
    pub wh_obs: Vec<Observation>,
    /// Whether the data's uncertainties already include the bed-to-bed scatter.
    pub bed_in_data: bool,
}

impl Plan {
    /// The split and observations of `data`.
    pub fn new(data: &MeasuredData) -> Result<Plan, DiagnosisError> {
        let withheld = data.withheld()?;
        let obs = observations(data);
        Ok(Plan {
            ranges: data.ranges(),
            all: (0..data.points.len()).collect(),
            cal: indices(&withheld, false),
            wh: indices(&withheld, true),
            cal_obs: obs.iter().copied().filter(|o| !withheld[o.point]).collect(),
            wh_obs: obs.iter().copied().filter(|o| withheld[o.point]).collect(),
            obs,
            withheld,
            bed_in_data: data.uncertainty.includes_bed_scatter,
        })
    }

    /// The residuals of `obs` (one of this plan's observation lists) against `sims`.
    pub fn residuals(
        &self,
        obs: &[Observation],
        sims: &[Vec<SimObservables>],
        scatter: &Scatter,
    ) -> Vec<Residual> {
        residuals(obs, sims, scatter, self.bed_in_data)
    }

    /// The runner of the diagnosis: the scenario of every point, the bed seeds
    /// `first_seed, first_seed + 1, …` (default: the first point's seed) and the planned total.
    pub fn runner<'a>(
        &self,
        settings: &Settings,
        base: Vec<Scenario>,
        sim: &'a dyn Simulator,
        progress: &'a (dyn Fn(f64) + Sync),
        cancelled: &'a (dyn Fn() -> bool + Sync),
    ) -> Runner<'a> {
        let first = settings.first_seed.unwrap_or(base[0].run.seed);
        let seeds: Vec<u64> = (0..settings.seeds as u64).map(|k| first + k).collect();
        let per_candidate = settings.evaluations * self.cal.len() + self.wh.len();
        let total = seeds.len() * (base.len() + settings.candidates.len() * per_candidate);
        Runner {
            sim,
            base,
            seeds,
            total,
            done: AtomicUsize::new(0),
            progress,
            cancelled,
        }
    }
}

/// The baseline scenario of every point of `data` (its lug, load, control, pull or slip, and
/// conditions over the data's baseline).
pub fn point_scenarios(data: &MeasuredData) -> Result<Vec<Scenario>, DiagnosisError> {
    data.points
        .iter()
        .enumerate()
        .map(|(i, p)| p.scenario(&data.baseline, &format!("points[{i}]")))
        .collect()
}

/// Indices where `mask` is `want`.
fn indices(mask: &[bool], want: bool) -> Vec<usize> {
    (0..mask.len()).filter(|&i| mask[i] == want).collect()
}

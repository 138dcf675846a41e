//! A rig's figures predicted with 95 % prediction intervals over beds.
//!
//! Every scenario of a [`RigSlice`] runs on n beds (seeds `seed`, …, `seed + n − 1`, the same
//! for every point and both wheels, so their differences pair). Over the n sound passes of a
//! point, with x̄ and s the mean and standard deviation of a figure, the interval a new bed — one
//! more run of the rig — falls in with 95 % probability is
//!
//! ```text
//! x̄ ± t_{0.975, n−1} · s · sqrt(1 + 1/n)
//! ```
//!
//! (no interval for n < 2). It covers the bed-to-bed scatter; a soil read from a calibration
//! adds the uncertainty of its parameters when their intervals are given ([`super::propagate`]:
//! `lugdem predict --calibration calibration.json`). Forces and torques are reported at rig scale, the
//! slice's ×b/t ([`super::slice`]); a pass flagged unsound ([`crate::wheel::soundness`]: the wheel
//! near the floor, discs stopped at a wall) is left out and named.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::compare::interval::{t_quantile, Sample};
use crate::wheel::spec::Scenario;

use super::error::RigError;
use super::scenario::{RigSlice, WheelKind};
use super::spec::Operating;

/// What one pass of a slice measured, at the slice's scale.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PassFigures {
    /// Drawbar pull (N), the prescribed pull in a pull-controlled run.
    pub drawbar_pull_n: f64,
    /// Drive torque (N·m).
    pub torque_nm: f64,
    /// Sinkage (m).
    pub sinkage_m: f64,
    /// Slip.
    pub slip: f64,
}

/// The outcome of one pass.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// A measurement.
    Sound(PassFigures),
    /// Not a measurement, and why.
    Unsound(String),
}

/// Runs a slice scenario (the DEM wheel pass on a settled bed, or a stand-in in tests).
pub trait Simulator: Sync {
    /// One pass of `scenario` (its bed is its `run.seed`'s).
    fn simulate(&self, scenario: &Scenario) -> Result<Outcome, String>;
}

/// A figure over beds with its 95 % prediction interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Band {
    /// Mean over the sound beds.
    pub mean: f64,
    /// Half-width of the 95 % prediction interval (None with fewer than 2 beds).
    pub half_width: Option<f64>,
    /// Bed-to-bed standard deviation (None with fewer than 2 beds).
    pub sd: Option<f64>,
    /// Sound beds.
    pub n: usize,
    /// The part of `half_width` that the calibration's parameter intervals add, h_cal
    /// ([`super::propagate`]): then `half_width` is sqrt(h_bed² + h_cal²). None when no
    /// uncertainty was propagated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibration_half_width: Option<f64>,
}

impl Band {
    /// The band of `values` (module docs).
    pub fn of(values: &[f64]) -> Band {
        let s = Sample::of(values);
        let half_width = s.sd.map(|sd| {
            let n = s.n as f64;
            t_quantile(0.975, n - 1.0) * sd * (1.0 + 1.0 / n).sqrt()
        });
        Band {
            mean: s.mean,
            half_width,
            sd: s.sd,
            n: s.n,
            calibration_half_width: None,
        }
    }

    /// Whether `x` lies in the interval (never without one).
    pub fn covers(&self, x: f64) -> bool {
        self.half_width.is_some_and(|h| (x - self.mean).abs() <= h)
    }

    /// The band ×`k` (a scale change).
    pub fn scaled(&self, k: f64) -> Band {
        Band {
            mean: self.mean * k,
            half_width: self.half_width.map(|h| h * k.abs()),
            sd: self.sd.map(|s| s * k.abs()),
            n: self.n,
            calibration_half_width: self.calibration_half_width.map(|h| h * k.abs()),
        }
    }

    /// The band of the bed-to-bed scatter alone, with the calibration's part `h_cal` added in
    /// quadrature: half-width sqrt(h_bed² + h_cal²) ([`super::propagate`]). Without a bed
    /// interval (n < 2) there is none, and `h_cal` is only recorded.
    pub fn with_calibration(&self, h_cal: f64) -> Band {
        Band {
            half_width: self.half_width.map(|h| h.hypot(h_cal)),
            calibration_half_width: Some(h_cal),
            ..*self
        }
    }
}

/// The prediction at one point of one wheel, at rig scale.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Predicted {
    /// The wheel.
    pub wheel: WheelKind,
    /// The operating point.
    pub operating: Operating,
    /// Drawbar pull at rig scale (N).
    pub drawbar_pull_n: Band,
    /// Drawbar pull per metre of width (N/m).
    pub drawbar_pull_n_per_m: Band,
    /// Drive torque at rig scale (N·m).
    pub torque_nm: Band,
    /// Sinkage (m).
    pub sinkage_m: Band,
    /// Slip.
    pub slip: Band,
    /// Why beds were left out (unsound passes).
    pub left_out: Vec<String>,
}

impl Predicted {
    /// The prescribed slip, if slip-controlled.
    pub fn prescribed_slip(&self) -> Option<f64> {
        match self.operating {
            Operating::Slip(s) => Some(s),
            Operating::PullN(_) => None,
        }
    }
}

/// One point's passes: by bed (in seed order), the figures of a sound pass or None, and why
/// beds were left out.
#[derive(Debug, Clone, PartialEq)]
pub struct PointRuns {
    /// By bed, the figures of a sound pass (None: unsound, see `left_out`).
    pub by_bed: Vec<Option<PassFigures>>,
    /// Why beds were left out (unsound passes).
    pub left_out: Vec<String>,
}

/// Runs every point of `slice` on `beds` beds (seeds `rig.seed`, …), in parallel: per point its
/// passes by bed. A pass that fails is an error naming the point and the bed.
pub fn run_points(
    slice: &RigSlice,
    beds: usize,
    sim: &dyn Simulator,
) -> Result<Vec<PointRuns>, RigError> {
    if beds == 0 {
        return Err(RigError::new("beds", "at least one bed"));
    }
    let seed = slice.rig.seed;
    let jobs: Vec<(usize, Scenario)> = slice
        .points
        .iter()
        .enumerate()
        .flat_map(|(i, p)| (0..beds as u64).map(move |k| (i, p.scenario.with_seed(seed + k))))
        .collect();
    let outcomes: Vec<(usize, Result<Outcome, String>)> = crate::dem::on_pool(|| {
        jobs.par_iter()
            .map(|(i, s)| (*i, sim.simulate(s)))
            .collect()
    });
    slice
        .points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut runs = PointRuns {
                by_bed: Vec::with_capacity(beds),
                left_out: Vec::new(),
            };
            for (j, o) in outcomes.iter().filter(|(j, _)| *j == i).enumerate() {
                let bed = seed + j as u64;
                match &o.1 {
                    Ok(Outcome::Sound(f)) => runs.by_bed.push(Some(*f)),
                    Ok(Outcome::Unsound(why)) => {
                        runs.by_bed.push(None);
                        runs.left_out.push(format!("bed {bed}: {why}"));
                    }
                    Err(e) => {
                        return Err(RigError::new("", format!("{} on bed {bed}: {e}", p.label)))
                    }
                }
            }
            Ok(runs)
        })
        .collect()
}

/// The prediction of point `i` of `slice` from its runs: each figure's band over the sound beds,
/// forces and torques at rig scale.
pub fn bands(slice: &RigSlice, i: usize, runs: &PointRuns) -> Predicted {
    let p = &slice.points[i];
    let s = &slice.slice;
    let sound: Vec<PassFigures> = runs.by_bed.iter().flatten().copied().collect();
    let band = |f: fn(&PassFigures) -> f64| Band::of(&sound.iter().map(f).collect::<Vec<_>>());
    let dp = band(|f| f.drawbar_pull_n);
    Predicted {
        wheel: p.wheel,
        operating: p.operating,
        drawbar_pull_n: dp.scaled(s.rig_per_slice()),
        drawbar_pull_n_per_m: dp.scaled(1.0 / s.thickness_m),
        torque_nm: band(|f| f.torque_nm).scaled(s.rig_per_slice()),
        sinkage_m: band(|f| f.sinkage_m),
        slip: band(|f| f.slip),
        left_out: runs.left_out.clone(),
    }
}

/// Predicts every point of `slice` on `beds` beds, in parallel (module docs).
pub fn predict(
    slice: &RigSlice,
    beds: usize,
    sim: &dyn Simulator,
) -> Result<Vec<Predicted>, RigError> {
    let runs = run_points(slice, beds, sim)?;
    Ok(runs
        .iter()
        .enumerate()
        .map(|(i, r)| bands(slice, i, r))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_prediction_interval_is_t_times_s_times_sqrt_one_plus_one_over_n() {
        // 1, 2, 3: x̄ 2, s 1; t_{0.975, 2} = 4.302653; sqrt(4/3)
        let b = Band::of(&[1.0, 2.0, 3.0]);
        assert_eq!(b.mean, 2.0);
        let h = b.half_width.unwrap();
        assert!((h - 4.302_653 * (4.0f64 / 3.0).sqrt()).abs() < 1e-5, "{h}");
        assert!(b.covers(2.0 + h) && !b.covers(2.0 + h * 1.001));
        assert!(Band::of(&[5.0]).half_width.is_none());
        assert!(!Band::of(&[5.0]).covers(5.0), "no interval covers nothing");
        let k = b.scaled(16.5);
        assert!((k.mean - 33.0).abs() < 1e-12 && (k.half_width.unwrap() - 16.5 * h).abs() < 1e-9);
    }
}

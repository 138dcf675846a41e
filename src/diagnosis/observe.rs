//! What a simulation shows of the observables a soil bin measures, and how a simulated run is read
//! at the measured angles and positions.
//!
//! * slip and sinkage: the run's steady means;
//! * drawbar pull and drive torque: the steady means of result.json's `wheel.pull_n` (in slip mode
//!   the net traction, the pull the wheel develops; in pull mode the applied pull) and
//!   `wheel.drive_torque_nm`;
//! * a lug force at angle φ: the sample-weighted mean of the run's 2° bins within ±[`FORCE_WINDOW_DEG`]
//!   of φ (a load cell on a lug averages over its passages too);
//! * the rut depth at x: the highest disc top in the [`RUT_COLUMN_M`] column around x before the
//!   pass minus the same after it, linearly interpolated between column centres.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use crate::dem::{Disc, World};
use crate::wheel::measure::LugForceBin;
use crate::wheel::run::RunOutput;
use crate::wheel::spec::Scenario;

use super::DiagnosisError;

/// Half-width of the angle window read for one measured lug force (°).
pub const FORCE_WINDOW_DEG: f64 = 5.0;
/// Column width of the rut profile (m).
pub const RUT_COLUMN_M: f64 = 0.005;

/// The observables of one simulated test. Serde, so that a simulation run by another worker comes
/// back through the store (`diagnosis_sims.result`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SimObservables {
    /// Steady slip.
    pub slip: f64,
    /// Steady sinkage (m).
    pub sinkage_m: f64,
    /// Steady drawbar pull (N): the net traction in slip mode, the applied pull in pull mode.
    pub drawbar_pull_n: f64,
    /// Steady drive torque (N·m).
    pub torque_nm: f64,
    /// Lug force distribution in 2° bins.
    pub lug_forces: Vec<LugForceBin>,
    /// Column centres of the rut profile (m).
    pub rut_x_m: Vec<f64>,
    /// Rut depth at those centres (m): surface before minus after the pass.
    pub rut_depth_m: Vec<f64>,
}

impl SimObservables {
    /// Reads a finished run.
    pub fn from_run(out: &RunOutput, width_m: f64) -> SimObservables {
        let before = surface(&out.initial.discs, width_m);
        let after = surface(&out.last.discs, width_m);
        let rut_x_m = (0..before.len())
            .map(|c| (c as f64 + 0.5) * RUT_COLUMN_M)
            .collect();
        let rut_depth_m = before
            .iter()
            .zip(&after)
            .map(|(b, a)| match (b, a) {
                (Some(b), Some(a)) => b - a,
                (Some(b), None) => *b,
                _ => 0.0,
            })
            .collect();
        SimObservables {
            slip: out.result.slip,
            sinkage_m: out.result.sinkage_m,
            drawbar_pull_n: out.result.wheel.pull_n,
            torque_nm: out.result.wheel.drive_torque_nm,
            lug_forces: out.result.lug_forces.clone(),
            rut_x_m,
            rut_depth_m,
        }
    }

    /// The mean (horizontal, vertical) lug force at `angle_deg`.
    pub fn force_at(&self, angle_deg: f64) -> (f64, f64) {
        let (mut h, mut v, mut w) = (0.0, 0.0, 0.0);
        for b in &self.lug_forces {
            if (b.angle_deg - angle_deg).abs() <= FORCE_WINDOW_DEG && b.samples > 0 {
                let s = b.samples as f64;
                h += s * b.horizontal_n;
                v += s * b.vertical_n;
                w += s;
            }
        }
        if w > 0.0 {
            (h / w, v / w)
        } else {
            (0.0, 0.0)
        }
    }

    /// The rut depth at `x_m`, interpolated between column centres (clamped at the ends).
    pub fn rut_at(&self, x_m: f64) -> f64 {
        let n = self.rut_x_m.len();
        if n == 0 {
            return 0.0;
        }
        let f = (x_m / RUT_COLUMN_M - 0.5).clamp(0.0, (n - 1) as f64);
        let i = (f.floor() as usize).min(n - 1);
        let j = (i + 1).min(n - 1);
        let t = f - i as f64;
        self.rut_depth_m[i] * (1.0 - t) + self.rut_depth_m[j] * t
    }
}

/// The highest disc top in each column of the bin (None where empty).
fn surface(discs: &[Disc], width_m: f64) -> Vec<Option<f64>> {
    let cols = ((width_m / RUT_COLUMN_M).ceil() as usize).max(1);
    let mut top: Vec<Option<f64>> = vec![None; cols];
    for d in discs {
        let c = ((d.x / RUT_COLUMN_M).floor().max(0.0) as usize).min(cols - 1);
        let y = d.y + d.r;
        top[c] = Some(top[c].map_or(y, |t: f64| t.max(y)));
    }
    top
}

/// Runs a scenario and reads its observables. Implementations must be callable from many threads
/// at once (the diagnosis runs its simulations in parallel).
pub trait Simulator: Sync {
    /// Called, off the parallel part, with every scenario of a batch before any of them is
    /// simulated: the place to fetch or settle their beds. A simulator whose beds come through
    /// locks or async calls must not take them inside the parallel part, whose threads the
    /// settling of a bed needs too. Failures are left for [`Simulator::simulate`] to report.
    fn prepare(&self, _scenarios: &[&Scenario], _cancelled: &(dyn Fn() -> bool + Sync)) {}

    /// Simulates `scenario`; `cancelled()` turning true should stop it early with
    /// [`DiagnosisError::Cancelled`].
    fn simulate(
        &self,
        scenario: &Scenario,
        cancelled: &(dyn Fn() -> bool + Sync),
    ) -> Result<SimObservables, DiagnosisError>;
}

/// The DEM: gets the settled bed through `beds` (e.g. a cache), runs the wheel pass.
///
/// Beds are fetched in [`Simulator::prepare`], one distinct bed after the other on the calling
/// thread, and kept for the simulations of the batch (a bed is ~100 bytes a disc).
pub struct DemSimulator<F> {
    /// Gives the settled bed of a scenario.
    beds: F,
    /// Beds fetched by `prepare`, by the bed spec's JSON.
    ready: Mutex<HashMap<String, Result<Arc<World>, String>>>,
}

impl<F> DemSimulator<F>
where
    F: Fn(&Scenario) -> Result<World, String> + Sync,
{
    /// A simulator taking its beds from `beds`.
    pub fn new(beds: F) -> DemSimulator<F> {
        DemSimulator {
            beds,
            ready: Mutex::new(HashMap::new()),
        }
    }

    fn bed(&self, scenario: &Scenario) -> Result<Arc<World>, String> {
        let key = serde_json::to_string(&scenario.bed_spec()).expect("bed spec serialises");
        if let Some(r) = self.ready.lock().expect("bed map").get(&key) {
            return r.clone();
        }
        let r = (self.beds)(scenario).map(Arc::new);
        self.ready.lock().expect("bed map").insert(key, r.clone());
        r
    }
}

impl<F> Simulator for DemSimulator<F>
where
    F: Fn(&Scenario) -> Result<World, String> + Sync,
{
    fn prepare(&self, scenarios: &[&Scenario], cancelled: &(dyn Fn() -> bool + Sync)) {
        for sc in scenarios {
            if cancelled() {
                return;
            }
            let _ = self.bed(sc);
        }
    }

    fn simulate(
        &self,
        scenario: &Scenario,
        cancelled: &(dyn Fn() -> bool + Sync),
    ) -> Result<SimObservables, DiagnosisError> {
        let bed = self.bed(scenario).map_err(DiagnosisError::Simulation)?;
        let out =
            crate::wheel::run::run(scenario, &bed, &mut |_| !cancelled()).map_err(|e| match e {
                crate::wheel::run::RunError::Cancelled => DiagnosisError::Cancelled,
                e => DiagnosisError::Simulation(e.to_string()),
            })?;
        Ok(SimObservables::from_run(&out, scenario.soil.width_m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bin(angle: f64, h: f64, samples: u64) -> LugForceBin {
        LugForceBin {
            angle_deg: angle,
            radial_n: 0.0,
            tangential_n: 0.0,
            horizontal_n: h,
            vertical_n: 2.0 * h,
            thrust_n: 0.0,
            rolling_resistance_n: 0.0,
            samples,
        }
    }

    #[test]
    fn force_window_is_sample_weighted_and_rut_interpolates() {
        let o = SimObservables {
            slip: 0.0,
            sinkage_m: 0.0,
            drawbar_pull_n: 0.0,
            torque_nm: 0.0,
            lug_forces: vec![bin(-7.0, 9.0, 5), bin(1.0, 1.0, 1), bin(3.0, 4.0, 3)],
            rut_x_m: vec![0.0025, 0.0075, 0.0125],
            rut_depth_m: vec![0.0, 0.01, 0.02],
        };
        // bins at 1° and 3° are within 5° of 2°; (1·1 + 3·4)/4 = 3.25
        let (h, v) = o.force_at(2.0);
        assert!((h - 3.25).abs() < 1e-12 && (v - 6.5).abs() < 1e-12);
        assert_eq!(o.force_at(40.0), (0.0, 0.0));
        assert!((o.rut_at(0.01) - 0.015).abs() < 1e-12);
        assert!((o.rut_at(1.0) - 0.02).abs() < 1e-12);
        assert!((o.rut_at(0.0)).abs() < 1e-12);
    }
}

//! Sweeps: one base scenario run for every (lug section, pull) pair, in parallel, on one bed.

use rayon::prelude::*;
use serde::Serialize;

use crate::dem::World;

use super::run::{run, RunError, RunOutput};
use super::spec::{LugSpec, Mode, Scenario, SpecError};

/// One point of a sweep.
#[derive(Debug, Clone)]
pub struct Point {
    /// The scenario run.
    pub scenario: Scenario,
    /// Its label, `<lug>_<pull>N`.
    pub label: String,
}

/// The scenarios of a sweep, lug-major: each lug section at each pull, every one checked. A sweep
/// over pulls needs a pull-mode base (in slip mode the pull is the result, not an input).
pub fn points(base: &Scenario, lugs: &[LugSpec], pulls_n: &[f64]) -> Result<Vec<Point>, SpecError> {
    if base.wheel.mode != Mode::Pull {
        return Err(SpecError::Field {
            path: "wheel.mode".into(),
            message: "a sweep over pulls needs `\"mode\": \"pull\"`".into(),
        });
    }
    let mut out = Vec::new();
    for lug in lugs {
        for &pull in pulls_n {
            let scenario = base.modified(|s| {
                s.lug = lug.clone();
                s.wheel.pull_n = pull;
            })?;
            let label = format!("{}_{pull}N", scenario.lug_shape().name());
            out.push(Point { scenario, label });
        }
    }
    Ok(out)
}

/// Runs every point on `settled` (all points must share the base's bed), in parallel; `done()` is
/// called after each.
pub fn run_all(
    points: &[Point],
    settled: &World,
    done: &(dyn Fn() + Sync),
) -> Vec<Result<RunOutput, RunError>> {
    crate::dem::on_pool(|| {
        points
            .par_iter()
            .map(|p| {
                let r = run(&p.scenario, settled, &mut |_| true);
                done();
                r
            })
            .collect()
    })
}

/// One row of the pull–slip and sinkage–pull tables.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Lug section.
    pub lug: String,
    /// Pull (N).
    pub pull_n: f64,
    /// Steady slip and its standard deviation.
    pub slip: f64,
    /// See `slip`.
    pub slip_std: f64,
    /// Steady sinkage (m) and its standard deviation.
    pub sinkage_m: f64,
    /// See `sinkage_m`.
    pub sinkage_std_m: f64,
    /// A single lug's thrust (N).
    pub thrust_n: f64,
    /// A single lug's rolling resistance (N).
    pub rolling_resistance_n: f64,
    /// A single lug's tractive force (N).
    pub tractive_force_n: f64,
    /// Tractive force over thrust.
    pub tractive_efficiency: f64,
    /// Wheel net traction (N).
    pub net_traction_n: f64,
}

impl Row {
    /// The row of a finished run.
    pub fn of(out: &RunOutput) -> Row {
        let r = &out.result;
        Row {
            lug: out.shape.lug.name().to_string(),
            pull_n: r.inputs.wheel.pull_n,
            slip: r.slip,
            slip_std: r.slip_std,
            sinkage_m: r.sinkage_m,
            sinkage_std_m: r.sinkage_std_m,
            thrust_n: r.lug.thrust_n,
            rolling_resistance_n: r.lug.rolling_resistance_n,
            tractive_force_n: r.lug.tractive_force_n,
            tractive_efficiency: r.lug.tractive_efficiency,
            net_traction_n: r.wheel.net_traction_n,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_cover_every_lug_and_pull_once() {
        let base = crate::wheel::spec::preset("quick-standard").unwrap();
        let lugs = [
            LugSpec::Builtin("type-1".into()),
            LugSpec::Builtin("type-3".into()),
        ];
        let p = points(&base, &lugs, &[1.69, 7.4, 11.1]).unwrap();
        assert_eq!(p.len(), 6);
        assert_eq!(p[4].label, "type-3_7.4N");
        assert_eq!(p[4].scenario.wheel.pull_n, 7.4);
        assert_eq!(p[0].scenario.soil, base.soil, "one bed for all");
    }
}

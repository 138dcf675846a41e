//! Sweeps: one base scenario run for every (lug section, pull) pair, in parallel, on one bed, or
//! on `replicates` beds: replicate k of every lug and pull runs on the bed of seed
//! `run.seed + k`, so the lugs' figures pair by bed (common random numbers) and the scatter of a
//! lug-to-lug difference loses the bed-to-bed part.
//!
//! A point whose wheel could not hold its pull (`pull_held: false`, [`super::hold`]) is a result
//! of the sweep, not a failure: its row says so, and [`held_pulls`] gives per lug the largest pull
//! it held and the smallest it did not.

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
    /// Its label: `<lug>_<pull>N`, and `<lug>_<pull>N_bed<seed>` in a sweep of several replicates.
    pub label: String,
    /// Which replicate it is, 0 to `replicates - 1`: it runs on the bed of seed
    /// `base.run.seed + replicate`.
    pub replicate: usize,
}

/// The scenarios of a sweep, lug-major, then by pull, then by replicate: each lug section at each
/// pull on each of `replicates` beds (seeds `base.run.seed`, `base.run.seed + 1`, …), every one
/// checked. A sweep over pulls needs a pull-mode base (in slip mode the pull is the result, not an
/// input); `replicates` is at least 1, and the last seed must fit a u64.
pub fn points(
    base: &Scenario,
    lugs: &[LugSpec],
    pulls_n: &[f64],
    replicates: usize,
) -> Result<Vec<Point>, SpecError> {
    if base.wheel.mode != Mode::Pull {
        return Err(SpecError::Field {
            path: "wheel.mode".into(),
            message: "a sweep over pulls needs `\"mode\": \"pull\"`".into(),
        });
    }
    let seeds = replicate_seeds(base.run.seed, replicates)?;
    let mut out = Vec::with_capacity(lugs.len() * pulls_n.len() * replicates);
    for lug in lugs {
        for &pull in pulls_n {
            let scenario = base.modified(|s| {
                s.lug = lug.clone();
                s.wheel.pull_n = pull;
            })?;
            let label = format!("{}_{pull}N", scenario.lug_shape().name());
            for (replicate, &seed) in seeds.iter().enumerate() {
                let label = if replicates > 1 {
                    format!("{label}_bed{seed}")
                } else {
                    label.clone()
                };
                out.push(Point {
                    scenario: scenario.with_seed(seed),
                    label,
                    replicate,
                });
            }
        }
    }
    Ok(out)
}

/// The bed seeds of `replicates` replicates from `seed`: `seed`, `seed + 1`, …; an error on
/// `replicates` when it is 0, on `run.seed` when the last one would pass `u64::MAX`.
pub fn replicate_seeds(seed: u64, replicates: usize) -> Result<Vec<u64>, SpecError> {
    if replicates == 0 {
        return Err(SpecError::Field {
            path: "replicates".into(),
            message: "at least one replicate".into(),
        });
    }
    (0..replicates as u64)
        .map(|k| {
            seed.checked_add(k).ok_or_else(|| SpecError::Field {
                path: "run.seed".into(),
                message: format!(
                    "the seed {seed} leaves no room for {replicates} replicate beds \
                     (seed + {k} passes 2^64 - 1)"
                ),
            })
        })
        .collect()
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

/// Runs every point on its own bed (`bed_of(point)`: the settled bed of its seed), in parallel,
/// `done()` called after each: the runner of a sweep over several replicate beds. Each run is
/// deterministic given its bed, so the order the pool picks them in does not change a result.
pub fn run_on_beds<'b>(
    points: &[Point],
    bed_of: &(dyn Fn(&Point) -> &'b World + Sync),
    done: &(dyn Fn() + Sync),
) -> Vec<Result<RunOutput, RunError>> {
    crate::dem::on_pool(|| {
        points
            .par_iter()
            .map(|p| {
                let r = run(&p.scenario, bed_of(p), &mut |_| true);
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
    /// Vertical load (N).
    pub vertical_load_n: f64,
    /// Pull (N).
    pub pull_n: f64,
    /// The fill seed of the bed it ran on (`run.seed`): rows of one bed are paired.
    pub bed_seed: u64,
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
    /// Whether the wheel held the pull; when not, the figures are those of the short pass that
    /// stopped it (slip above 1) and the lug's figures are partial.
    pub pull_held: bool,
    /// How far the wheel was dragged back (m); only when it did not hold.
    pub dragged_back_m: Option<f64>,
}

/// Per lug, the pulls it held and did not hold.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HeldPulls {
    /// Lug section.
    pub lug: String,
    /// The largest pull it held (N); `None` when it held none of the sweep's pulls.
    pub largest_held_n: Option<f64>,
    /// The smallest pull it did not hold (N); `None` when it held them all.
    pub smallest_not_held_n: Option<f64>,
}

/// Per lug, in the rows' order of first appearance: the largest pull held and the smallest not
/// held.
pub fn held_pulls(rows: &[Row]) -> Vec<HeldPulls> {
    let mut out: Vec<HeldPulls> = Vec::new();
    for r in rows {
        let i = match out.iter().position(|h| h.lug == r.lug) {
            Some(i) => i,
            None => {
                out.push(HeldPulls {
                    lug: r.lug.clone(),
                    largest_held_n: None,
                    smallest_not_held_n: None,
                });
                out.len() - 1
            }
        };
        let h = &mut out[i];
        if r.pull_held {
            h.largest_held_n = Some(h.largest_held_n.map_or(r.pull_n, |p| p.max(r.pull_n)));
        } else {
            h.smallest_not_held_n =
                Some(h.smallest_not_held_n.map_or(r.pull_n, |p| p.min(r.pull_n)));
        }
    }
    out
}

impl Row {
    /// The row of a finished run.
    pub fn of(out: &RunOutput) -> Row {
        let r = &out.result;
        Row {
            lug: out.shape.lug.name().to_string(),
            vertical_load_n: r.inputs.wheel.vertical_load_n,
            pull_n: r.inputs.wheel.pull_n,
            bed_seed: r.inputs.run.seed,
            slip: r.slip,
            slip_std: r.slip_std,
            sinkage_m: r.sinkage_m,
            sinkage_std_m: r.sinkage_std_m,
            thrust_n: r.lug.thrust_n,
            rolling_resistance_n: r.lug.rolling_resistance_n,
            tractive_force_n: r.lug.tractive_force_n,
            tractive_efficiency: r.lug.tractive_efficiency,
            net_traction_n: r.wheel.net_traction_n,
            pull_held: r.pull_held,
            dragged_back_m: r.dragged_back_m,
        }
    }

    /// The row as a replicate of the lug comparison ([`crate::compare`]).
    pub fn replicate(&self) -> crate::compare::Replicate {
        crate::compare::Replicate {
            lug: self.lug.clone(),
            vertical_load_n: self.vertical_load_n,
            pull_n: self.pull_n,
            bed_seed: self.bed_seed,
            pull_held: self.pull_held,
            thrust_n: self.thrust_n,
            rolling_resistance_n: self.rolling_resistance_n,
            tractive_force_n: self.tractive_force_n,
            tractive_efficiency: self.tractive_efficiency,
            slip: self.slip,
            sinkage_m: self.sinkage_m,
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
        let p = points(&base, &lugs, &[1.69, 7.4, 11.1], 1).unwrap();
        assert_eq!(p.len(), 6);
        assert_eq!(p[4].label, "type-3_7.4N");
        assert_eq!(p[4].scenario.wheel.pull_n, 7.4);
        assert_eq!(p[0].scenario.soil, base.soil, "one bed for all");
        assert!(p
            .iter()
            .all(|p| p.replicate == 0 && p.scenario.run.seed == base.run.seed));
    }

    #[test]
    fn replicate_k_of_every_lug_and_pull_runs_on_the_bed_of_seed_plus_k() {
        let base = crate::wheel::spec::preset("quick-standard")
            .unwrap()
            .with_seed(40);
        let lugs = [
            LugSpec::Builtin("type-1".into()),
            LugSpec::Builtin("type-3".into()),
        ];
        let p = points(&base, &lugs, &[3.0, 6.0], 3).unwrap();
        assert_eq!(p.len(), 2 * 2 * 3);
        let got: Vec<(&str, usize, u64)> = p
            .iter()
            .map(|p| (p.label.as_str(), p.replicate, p.scenario.run.seed))
            .collect();
        assert_eq!(
            got[..3],
            [
                ("type-1_3N_bed40", 0, 40),
                ("type-1_3N_bed41", 1, 41),
                ("type-1_3N_bed42", 2, 42)
            ]
        );
        assert_eq!(got[11], ("type-3_6N_bed42", 2, 42));
        // the pairing: the same replicate of two lugs is one condition on one bed
        for k in 0..3 {
            let (a, b) = (&p[k].scenario, &p[6 + k].scenario);
            assert_eq!(a.run, b.run);
            assert_eq!(
                crate::wheel::condition::condition_key(a),
                crate::wheel::condition::condition_key(b)
            );
        }
    }

    #[test]
    fn zero_replicates_and_a_seed_without_room_are_refused_naming_the_field() {
        let base = crate::wheel::spec::preset("quick-standard").unwrap();
        let lugs = [LugSpec::Builtin("type-1".into())];
        let e = points(&base, &lugs, &[3.0], 0).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("replicates"));
        let e = points(&base.with_seed(u64::MAX - 1), &lugs, &[3.0], 3).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("run.seed"));
        assert_eq!(
            points(&base.with_seed(u64::MAX - 2), &lugs, &[3.0], 3)
                .unwrap()
                .len(),
            3
        );
    }

    fn row(lug: &str, pull_n: f64, pull_held: bool) -> Row {
        Row {
            lug: lug.into(),
            vertical_load_n: 40.0,
            pull_n,
            bed_seed: 1,
            slip: if pull_held { 0.3 } else { 2.0 },
            slip_std: 0.1,
            sinkage_m: 0.01,
            sinkage_std_m: 0.001,
            thrust_n: 1.0,
            rolling_resistance_n: 0.1,
            tractive_force_n: 0.9,
            tractive_efficiency: 0.9,
            net_traction_n: pull_n,
            pull_held,
            dragged_back_m: (!pull_held).then_some(0.04),
        }
    }

    #[test]
    fn held_pulls_give_per_lug_the_largest_pull_held_and_the_smallest_not_held() {
        let rows = [
            row("type-1", 3.0, true),
            row("type-1", 12.0, false),
            row("type-1", 6.0, true),
            row("type-1", 9.0, false),
            row("type-3", 3.0, false),
            row("type-4", 3.0, true),
        ];
        let h = held_pulls(&rows);
        let got: Vec<(&str, Option<f64>, Option<f64>)> = h
            .iter()
            .map(|h| (h.lug.as_str(), h.largest_held_n, h.smallest_not_held_n))
            .collect();
        assert_eq!(
            got,
            [
                ("type-1", Some(6.0), Some(9.0)),
                ("type-3", None, Some(3.0)),
                ("type-4", Some(3.0), None)
            ]
        );
    }
}

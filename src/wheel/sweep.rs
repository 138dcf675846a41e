//! Sweeps: one base scenario run for every (lug section, pull) pair, in parallel, on one bed, or
//! on `replicates` beds: replicate k of every lug and pull runs on the bed of seed
//! `run.seed + k`, so the lugs' figures pair by bed (common random numbers) and the scatter of a
//! lug-to-lug difference loses the bed-to-bed part.
//!
//! A point whose wheel could not hold its pull (`pull_held: false`, [`super::hold`]) is a result
//! of the sweep, not a failure (its row, `crate::artefacts::sweep`, says so).

use rayon::prelude::*;

use crate::dem::{DiscSteps, World};

use super::pass;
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
    on_beds(points, bed_of, done, &|p, bed| {
        run(&p.scenario, bed, &mut |_| true)
    })
}

/// [`run_on_beds`] with each pass's disc-steps integrated and run ([`pass::run_counted`]): the
/// benchmark's runner of beds with a sleep rule.
pub fn run_on_beds_counted<'b>(
    points: &[Point],
    bed_of: &(dyn Fn(&Point) -> &'b World + Sync),
    done: &(dyn Fn() + Sync),
) -> Vec<Result<(RunOutput, DiscSteps), RunError>> {
    on_beds(points, bed_of, done, &|p, bed| {
        pass::run_counted(&p.scenario, bed)
    })
}

fn on_beds<'b, T: Send>(
    points: &[Point],
    bed_of: &(dyn Fn(&Point) -> &'b World + Sync),
    done: &(dyn Fn() + Sync),
    run_one: &(dyn Fn(&Point, &World) -> T + Sync),
) -> Vec<T> {
    crate::dem::on_pool(|| {
        points
            .par_iter()
            .map(|p| {
                let r = run_one(p, bed_of(p));
                done();
                r
            })
            .collect()
    })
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
}

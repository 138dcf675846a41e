//! A lug study run one look at a time ([`crate::compare::sequential`]): every lug under every
//! condition on the plan's first beds, then one more bed at a time only for the lugs of a
//! condition that still have an undecided pair, until none has or the plan's beds run out.
//!
//! The points are those of the fixed study of `max_beds` replicates (replicate k on the bed of
//! seed `run.seed + k`, the same for every lug): a look runs the subset it asks for, so a lug's
//! beds are always its first ones, paired with every other lug's.

use std::path::Path;

use anyhow::{anyhow, Result};

use super::sweep_cmd::{run_study, study_points, Study, StudyRuns};
use crate::artefacts::sweep::Row;
use crate::compare::sequential::{Plan, Request, Sequential, SequentialCondition};
use crate::compare::Replicate;

/// The runs of a sequential study and what they decided.
pub struct SequentialRuns {
    /// Every point run, with its outcome, look after look.
    pub runs: StudyRuns,
    /// Per condition the lugs, pairs and looks.
    pub conditions: Vec<SequentialCondition>,
    /// The plan.
    pub plan: Plan,
    /// Points the fixed study of `max_beds` would have run.
    pub planned: usize,
}

/// Runs `study` (its `replicates` ignored: the plan sets the beds) sequentially under `plan`.
pub fn run_sequential(study: &Study, plan: Plan, cache: &Path) -> Result<SequentialRuns> {
    let all = study_points(&Study {
        replicates: plan.max_beds,
        ..*study
    })?;
    let planned = all.len();
    let key = |lug: &str, load: f64, pull: f64, replicate: usize| {
        format!("{lug}\u{0}{load}\u{0}{pull}\u{0}{replicate}")
    };
    let mut by_key = std::collections::HashMap::new();
    let mut lugs: Vec<String> = Vec::new();
    let mut conditions: Vec<(f64, f64)> = Vec::new();
    for p in &all {
        let lug = p.scenario.lug_shape().name().to_string();
        let (load, pull) = (p.scenario.wheel.vertical_load_n, p.scenario.wheel.pull_n);
        if !lugs.contains(&lug) {
            lugs.push(lug.clone());
        }
        if !conditions.contains(&(load, pull)) {
            conditions.push((load, pull));
        }
        by_key.insert(key(&lug, load, pull, p.replicate), p.clone());
    }
    let mut seq = Sequential::new(plan, &lugs, &conditions)?;
    let mut requests: Vec<Request> = seq.first_requests();
    let mut done = StudyRuns {
        points: Vec::new(),
        outcomes: Vec::new(),
        settle_wall_s: 0.0,
        run_wall_s: 0.0,
    };
    let mut replicates: Vec<Replicate> = Vec::new();
    while !requests.is_empty() {
        let points = requests
            .iter()
            .map(|r| {
                let (load, pull) = r.condition;
                by_key
                    .get(&key(&r.lug, load, pull, r.replicate))
                    .cloned()
                    .ok_or_else(|| anyhow!("no planned point for {r:?}"))
            })
            .collect::<Result<Vec<_>>>()?;
        let look = run_study(points, cache)?;
        for out in look.outcomes.iter().flatten() {
            replicates.push(Row::of(out).replicate());
        }
        done.settle_wall_s += look.settle_wall_s;
        done.run_wall_s += look.run_wall_s;
        done.points.extend(look.points);
        done.outcomes.extend(look.outcomes);
        requests = seq.look(&replicates);
    }
    Ok(SequentialRuns {
        conditions: seq.result(&replicates),
        runs: done,
        plan,
        planned,
    })
}

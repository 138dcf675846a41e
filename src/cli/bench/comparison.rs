//! `lugdem bench --scenario comparison`: the wall time of a 4-lug × 1-pull × N-replicate lug
//! comparison (the four built-in sections at the preset's own load and pull, replicate k of every
//! lug on the bed of seed `run.seed + k`), on `quick-linear` and on `seed-linear`: the cost of the
//! product's main answer. Beds come from the cache when there (`settle_wall_s` says how long they
//! took); the runs are timed apart from them. With `--sequential MAX_BEDS`, the same lugs again
//! as a sequential comparison from 3 beds up to MAX_BEDS ([`crate::compare::sequential`]), beside
//! the fixed one in the same run: its runs, wall time and groups, and whether they are the fixed
//! comparison's.

use std::path::Path;

use anyhow::Result;
use serde::Serialize;

use crate::artefacts::sweep::Row;
use crate::cli::sweep_cmd::{comparison_of, run_study, study_points, Study};
use crate::cli::sweep_sequential::run_sequential;
use crate::compare::power::POWER;
use crate::compare::sequential::{verdict, Plan};
use crate::compare::ALPHA;
use crate::figures::Figure;
use crate::wheel::spec::{preset, LugSpec};

/// One line of the benchmark.
#[derive(Debug, Serialize)]
pub struct Line {
    /// Always "comparison".
    pub scenario: &'static str,
    /// The preset.
    pub preset: String,
    /// Discs of its bed.
    pub particles: usize,
    /// Lugs, pulls and beds per lug.
    pub lugs: usize,
    /// See `lugs`.
    pub pulls: usize,
    /// See `lugs`.
    pub replicates: usize,
    /// Runs done (lugs × pulls × replicates), and those that failed.
    pub runs: usize,
    /// See `runs`.
    pub failed: usize,
    /// Wall time of settling or loading the beds (s).
    pub settle_wall_s: f64,
    /// Wall time of the runs (s): the benchmark's figure.
    pub run_wall_s: f64,
    /// Simulated particle-steps per second of wall time over the runs.
    pub particle_steps_per_s: f64,
    /// The comparison's groups by tractive efficiency, lug by lug.
    pub groups: Vec<(String, String)>,
    /// The median ratio of paired to unpaired scatter of lug-to-lug differences.
    pub pairing_median_sd_ratio: Option<f64>,
    /// The sequential comparison beside it, with `--sequential`.
    pub sequential: Option<SequentialLine>,
}

/// The sequential comparison of the same lugs in the same run.
#[derive(Debug, Serialize)]
pub struct SequentialLine {
    /// Beds of the first look, and the most a lug runs on.
    pub first_beds: usize,
    /// See `first_beds`.
    pub max_beds: usize,
    /// Runs done, and those the fixed study of `max_beds` would have done.
    pub runs: usize,
    /// See `runs`.
    pub planned: usize,
    /// Wall time of its runs (s).
    pub run_wall_s: f64,
    /// Its wall time over the fixed comparison's.
    pub wall_ratio: f64,
    /// Its groups, lug by lug.
    pub groups: Vec<(String, String)>,
    /// Whether every lug's group letters are the fixed comparison's.
    pub same_groups: bool,
    /// Its verdict.
    pub verdict: String,
}

/// Runs the comparison on each preset and returns one line per preset.
pub fn comparison(
    presets: &[&str],
    replicates: usize,
    sequential: Option<usize>,
    cache: &Path,
) -> Result<Vec<Line>> {
    let lugs: Vec<LugSpec> = ["type-1", "type-2", "type-3", "type-4"]
        .iter()
        .map(|l| LugSpec::Builtin(l.to_string()))
        .collect();
    let mut lines = Vec::new();
    for name in presets {
        let base = preset(name)?;
        let pulls = [base.wheel.pull_n];
        let study = Study {
            base: &base,
            lugs: &lugs,
            loads_n: &[],
            pulls_n: &pulls,
            replicates,
        };
        let points = study_points(&study)?;
        let runs = run_study(points, cache)?;
        let rows: Vec<Row> = runs.outcomes.iter().flatten().map(Row::of).collect();
        let particle_steps: f64 = runs
            .outcomes
            .iter()
            .flatten()
            .map(|o| o.result.performance.particles as f64 * o.result.performance.steps as f64)
            .sum();
        let c = comparison_of(&rows, Figure::TractiveEfficiency);
        let groups: Vec<(String, String)> = c
            .rows
            .iter()
            .map(|r| (r.lug.clone(), r.group.clone()))
            .collect();
        let sequential = match sequential {
            Some(max_beds) => {
                let plan = Plan::new(3, max_beds, ALPHA, POWER, Figure::TractiveEfficiency)?;
                let s = run_sequential(&study, plan, cache)?;
                let cond = &s.conditions[0];
                let seq_groups: Vec<(String, String)> = cond
                    .lugs
                    .iter()
                    .map(|l| (l.lug.clone(), l.group.clone()))
                    .collect();
                let mut a = groups.clone();
                let mut b = seq_groups.clone();
                a.sort();
                b.sort();
                Some(SequentialLine {
                    first_beds: plan.first_beds,
                    max_beds,
                    runs: s.runs.points.len(),
                    planned: s.planned,
                    run_wall_s: s.runs.run_wall_s,
                    wall_ratio: s.runs.run_wall_s / runs.run_wall_s.max(1e-9),
                    groups: seq_groups,
                    same_groups: a == b,
                    verdict: verdict(cond, plan),
                })
            }
            None => None,
        };
        lines.push(Line {
            scenario: "comparison",
            preset: name.to_string(),
            particles: runs
                .outcomes
                .iter()
                .flatten()
                .map(|o| o.result.performance.particles)
                .next()
                .unwrap_or(0),
            lugs: lugs.len(),
            pulls: pulls.len(),
            replicates,
            runs: runs.points.len(),
            failed: runs.outcomes.iter().filter(|o| o.is_err()).count(),
            settle_wall_s: runs.settle_wall_s,
            run_wall_s: runs.run_wall_s,
            particle_steps_per_s: particle_steps / runs.run_wall_s.max(1e-9),
            groups,
            pairing_median_sd_ratio: c.pairing.as_ref().map(|p| p.median_sd_ratio),
            sequential,
        });
    }
    Ok(lines)
}

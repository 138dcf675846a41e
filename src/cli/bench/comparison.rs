//! `lugdem bench --scenario comparison`: the wall time of a 4-lug × 1-pull × N-replicate lug
//! comparison (the four built-in sections at the preset's own load and pull, replicate k of every
//! lug on the bed of seed `run.seed + k`), on `quick-linear` and on `seed-linear`: the cost of the
//! product's main answer. Beds come from the cache when there (`settle_wall_s` says how long they
//! took); the runs are timed apart from them. With `--sequential MAX_BEDS`, the same lugs again
//! as a sequential comparison from 3 beds up to MAX_BEDS ([`crate::compare::sequential`]), beside
//! the fixed one in the same run: its runs, wall time and groups, and whether they are the fixed
//! comparison's.
//!
//! `--sleep on` runs the beds with the default sleep rule ([`crate::dem::sleep`]), `--sleep both`
//! the awake and the sleeping comparison one after the other on the same beds, and then checks
//! the sleeping one against the awake one figure by figure ([`super::sleep_proof`]).

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Mutex;
use std::time::Instant;

use anyhow::Result;
use serde::Serialize;

use super::cores::{CoreUse, Used};
use super::sleep_proof::{check, Checks};
use super::SleepMode;
use crate::artefacts::sweep::Row;
use crate::cli::progress;
use crate::cli::sweep_cmd::{beds_of, comparison_of, study_points, Study};
use crate::cli::sweep_sequential::run_sequential;
use crate::compare::power::POWER;
use crate::compare::sequential::{verdict, Plan};
use crate::compare::ALPHA;
use crate::dem::{DiscSteps, SleepRule, World};
use crate::figures::Figure;
use crate::wheel::run::RunOutput;
use crate::wheel::spec::{preset, LugSpec};
use crate::wheel::sweep::{run_on_beds_counted, Point};

/// One line of the benchmark.
#[derive(Debug, Serialize)]
pub struct Line {
    /// Always "comparison".
    pub scenario: &'static str,
    /// The preset.
    pub preset: String,
    /// Whether the beds' discs could sleep.
    pub sleep: bool,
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
    /// The share of the runs' disc-steps that were integrated (1 awake).
    pub integrated_share: f64,
    /// The cores' use during the runs.
    pub cores: Used,
    /// The comparison's groups by tractive efficiency, lug by lug.
    pub groups: Vec<(String, String)>,
    /// The median ratio of paired to unpaired scatter of lug-to-lug differences.
    pub pairing_median_sd_ratio: Option<f64>,
    /// The sequential comparison beside it, with `--sequential` (on the first mode's line).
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

/// Runs the comparison on each preset and returns its lines: one per preset and mode, and with
/// `--sleep both` the checks of the sleeping comparison against the awake one.
pub fn comparison(
    presets: &[&str],
    replicates: usize,
    sequential: Option<usize>,
    sleep: SleepMode,
    rule: SleepRule,
    cache: &Path,
) -> Result<Vec<serde_json::Value>> {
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
        let started = Instant::now();
        let beds = beds_of(&points, cache)?;
        let settle_wall_s = started.elapsed().as_secs_f64();
        let modes = sleep.asleep();
        let mut outputs: Vec<Vec<RunOutput>> = Vec::new();
        for (m, &asleep) in modes.iter().enumerate() {
            let (mut line, outs) = one_mode(
                name,
                &points,
                &beds,
                asleep.then_some(rule),
                settle_wall_s,
                &lugs,
            )?;
            if let (0, Some(max_beds)) = (m, sequential) {
                line.sequential = Some(sequential_beside(&study, max_beds, &line, cache)?);
            }
            lines.push(serde_json::to_value(&line)?);
            outputs.push(outs);
        }
        if let [awake, asleep] = outputs.as_slice() {
            let checks: Checks = check(name, awake, asleep);
            lines.push(serde_json::to_value(&checks)?);
        }
    }
    Ok(lines)
}

/// The sequential comparison of `study` from 3 beds up to `max_beds`, against the fixed `line`.
fn sequential_beside(
    study: &Study,
    max_beds: usize,
    line: &Line,
    cache: &Path,
) -> Result<SequentialLine> {
    let plan = Plan::new(3, max_beds, ALPHA, POWER, Figure::TractiveEfficiency)?;
    let s = run_sequential(study, plan, cache)?;
    let cond = &s.conditions[0];
    let groups: Vec<(String, String)> = cond
        .lugs
        .iter()
        .map(|l| (l.lug.clone(), l.group.clone()))
        .collect();
    let mut a = line.groups.clone();
    let mut b = groups.clone();
    a.sort();
    b.sort();
    Ok(SequentialLine {
        first_beds: plan.first_beds,
        max_beds,
        runs: s.runs.points.len(),
        planned: s.planned,
        run_wall_s: s.runs.run_wall_s,
        wall_ratio: s.runs.run_wall_s / line.run_wall_s.max(1e-9),
        groups,
        same_groups: a == b,
        verdict: verdict(cond, plan),
    })
}

/// The comparison on `beds` awake or with the default sleep rule: its line and its outputs.
fn one_mode(
    name: &str,
    points: &[Point],
    beds: &BTreeMap<u64, World>,
    rule: Option<SleepRule>,
    settle_wall_s: f64,
    lugs: &[LugSpec],
) -> Result<(Line, Vec<RunOutput>)> {
    let mut beds = beds.clone();
    for bed in beds.values_mut() {
        bed.set_sleep(rule)?;
    }
    let pb = Mutex::new(progress::bar(points.len() as u64, "runs"));
    let cores = CoreUse::start();
    let started = Instant::now();
    let outcomes = run_on_beds_counted(points, &|p: &Point| &beds[&p.scenario.run.seed], &|| {
        if let Ok(pb) = pb.lock() {
            pb.inc(1);
        }
    });
    let run_wall_s = started.elapsed().as_secs_f64();
    let cores = cores.stop();
    if let Ok(pb) = pb.lock() {
        pb.finish_and_clear();
    }
    let failed = outcomes.iter().filter(|o| o.is_err()).count();
    let mut steps = DiscSteps::default();
    let mut outs = Vec::new();
    for (out, s) in outcomes.into_iter().flatten() {
        steps.integrated += s.integrated;
        steps.total += s.total;
        outs.push(out);
    }
    let rows: Vec<Row> = outs.iter().map(Row::of).collect();
    let particle_steps: f64 = outs
        .iter()
        .map(|o| o.result.performance.particles as f64 * o.result.performance.steps as f64)
        .sum();
    let c = comparison_of(&rows, Figure::TractiveEfficiency);
    let line = Line {
        scenario: "comparison",
        preset: name.to_string(),
        sleep: rule.is_some(),
        particles: outs
            .first()
            .map(|o| o.result.performance.particles)
            .unwrap_or(0),
        lugs: lugs.len(),
        pulls: 1,
        replicates: points.len() / lugs.len().max(1),
        runs: points.len(),
        failed,
        settle_wall_s,
        run_wall_s,
        particle_steps_per_s: particle_steps / run_wall_s.max(1e-9),
        integrated_share: steps.share(),
        cores,
        groups: c
            .rows
            .iter()
            .map(|r| (r.lug.clone(), r.group.clone()))
            .collect(),
        pairing_median_sd_ratio: c.pairing.as_ref().map(|p| p.median_sd_ratio),
        sequential: None,
    };
    Ok((line, outs))
}
